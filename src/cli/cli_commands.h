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

/* cli_analytic.c: the --analytic branch of illum render (exit status). */
int cli_render_analytic(const struct illum_scene *scene, const char *name,
                        const illum_renderer_desc *desc, const illum_output_options *output,
                        bool auto_exposure, const char *out, const char *png, bool verbose);

#endif
