/*
 * cli_commands — the subcommands of the illum program, called by main.c.
 * Each takes the arguments after the program name (argv[0] is the
 * subcommand) and returns the exit status; messages go to stderr, one line
 * per problem. Each lives in its own cli_*.c and uses cli.h.
 */
#ifndef ILLUM_CLI_COMMANDS_H
#define ILLUM_CLI_COMMANDS_H

#include "illum/illum.h"

#include <stdbool.h>

int cli_render(int argc, char **argv);  /* cli_render.c: illum render [SCENE] */
int cli_info(int argc, char **argv);   /* cli_scene.c: illum info SCENE */
int cli_gen(int argc, char **argv);    /* cli_scene.c: illum gen NAME OUT.gltf */
int cli_bench(int argc, char **argv);  /* cli_bench.c: illum bench SCENE … */
int cli_compare(int argc, char **argv); /* cli_compare.c: illum compare A.exr B.exr */
int cli_modes(int argc, char **argv);   /* cli_modes.c: illum modes SCENE --out DIR */
int cli_view(int argc, char **argv);    /* cli_view.c: illum view SCENE (an SDL2 window) */

/* cli_render.c: the options of illum render, which illum view takes too. */
typedef struct cli_camera_opts { /* each only where given */
    bool fit, has_from, has_at, has_up;
    float from[3], at[3], up[3];
    float fov_deg;      /* 0: keep */
    float ortho_height; /* 0: keep the projection */
} cli_camera_opts;

typedef struct cli_render_opts {
    const char *scene, *out, *png;
    illum_renderer_desc desc;
    illum_output_options output;
    bool auto_exposure, verbose, analytic, no_stream, no_textures;
    long scene_index, camera_index, orbit; /* the indices + 1 (0: not given) */
    cli_camera_opts cam;
} cli_render_opts;

/* The option of illum render at argv[*i] (or the scene, when it is no
 * option) into o, *i moved past its value: 1, or 0 when argv[*i] is no
 * option of illum render (*i unchanged), or 2 when its value is bad (one
 * line printed). -h is not among them. */
int cli_render_option(int argc, char **argv, int *i, cli_render_opts *o);

/* The camera options applied to scene for an image of the given aspect
 * (width / height), as illum render applies them: --fit clears the
 * scene's camera, --look-from/--look-at/--up aim the camera (near and far
 * around the scene's bounding sphere), --fov and --ortho set the
 * projection. 0, or 2 with one line printed. */
int cli_render_camera(illum_scene *scene, const cli_camera_opts *c, float aspect);

/* The eye of a rigid view matrix (world → view): −Rᵀ t. */
void cli_camera_eye(const float view[16], float eye[3]);

/* cli_analytic.c: the --analytic branch of illum render (exit status). */
int cli_render_analytic(const struct illum_scene *scene, const char *name,
                        const illum_renderer_desc *desc, const illum_output_options *output,
                        bool auto_exposure, const char *out, const char *png, bool verbose);

#endif
