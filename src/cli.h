/*
 * cli — the subcommands of the illum program. Each takes the arguments
 * after the program name (argv[0] is the subcommand) and returns the exit
 * status; messages go to stderr, one line per problem.
 */
#ifndef ILLUM_CLI_H
#define ILLUM_CLI_H

#include "illum/illum.h"

int cli_render(int argc, char **argv); /* main.c */
int cli_info(int argc, char **argv);   /* cli_scene.c: illum info SCENE */
int cli_gen(int argc, char **argv);    /* cli_scene.c: illum gen NAME OUT.gltf */
int cli_bench(int argc, char **argv);  /* cli_bench.c: illum bench SCENE … */
int cli_compare(int argc, char **argv); /* cli_compare.c: illum compare A.exr B.exr */
int cli_modes(int argc, char **argv);   /* cli_modes.c: illum modes SCENE --out DIR */

/* cli_analytic.c: the --analytic branch of illum render (exit status). */
int cli_render_analytic(const struct illum_scene *scene, const char *name,
                        const illum_renderer_desc *desc, const illum_output_options *output,
                        bool auto_exposure, const char *out, const char *png, bool verbose);

/* Loads SCENE: a .gltf/.glb path, else a built-in name (spheres-S,
 * overdraw-L). scene_index / camera_index as illum_gltf_options. Prints
 * the error itself; returns NULL on failure. */
struct illum_scene *cli_load_scene(const char *scene, unsigned scene_index, unsigned camera_index,
                                   bool verbose);

/* The CLI's logger: "illum: error: …" on stderr, infos only when verbose;
 * its user pointer is a cli_log_state, which counts the errors printed so
 * that a caller adds its own line only when the library said nothing. */
typedef struct cli_log_state {
    bool verbose;
    int errors;
} cli_log_state;

void cli_log(void *user, illum_log_level level, const char *message);

/* Option values, shared by the commands. */
bool cli_parse_int(const char *s, long lo, long hi, long *out); /* a whole number in [lo, hi] */
bool cli_parse_size(const char *s, int *w, int *h);            /* WxH, each 1 … 16384 */
int cli_pick(const char *s, const char *const *names);        /* index in a NULL-ended list, or −1 */

/* The renderer options every rendering command takes: --mode, --spec,
 * --precision, --isa, --threads, --size, --ssaa. Returns 1 when opt is one
 * and val is good (d set), 0 when opt is none of them, −1 when val is bad
 * (one line printed, naming the command for its --help). */
int cli_renderer_option(const char *command, const char *opt, const char *val,
                        illum_renderer_desc *d);

/* A logger writing through cli_log into state. */
illum_logger cli_logger(cli_log_state *state);

#endif
