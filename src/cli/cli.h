/*
 * cli — what the commands of the illum program share (cli.c): the logger,
 * loading a scene, option values, the renderer options, a clock. The
 * commands are declared in cli_commands.h; this file knows none of them.
 */
#ifndef ILLUM_CLI_H
#define ILLUM_CLI_H

#include "illum/illum.h"

/* Loads SCENE: a .gltf/.glb path, else a built-in name (spheres-S,
 * overdraw-L). scene_index / camera_index as illum_gltf_options, textures
 * false its no_textures. Prints the error itself; returns NULL on failure. */
struct illum_scene *cli_load_scene(const char *scene, unsigned scene_index, unsigned camera_index,
                                   bool textures, bool verbose);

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
bool cli_parse_float(const char *s, float *out);              /* a finite number */
bool cli_ends_with(const char *s, const char *suffix);

/* Milliseconds of CLOCK_MONOTONIC. */
double cli_now_ms(void);

/* The renderer options every rendering command takes: --mode, --spec,
 * --precision, --isa, --threads, --size, --ssaa. Returns 1 when opt is one
 * and val is good (d set), 0 when opt is none of them, −1 when val is bad
 * (one line printed, naming the command for its --help). */
int cli_renderer_option(const char *command, const char *opt, const char *val,
                        illum_renderer_desc *d);

/* A logger writing through cli_log into state. */
illum_logger cli_logger(cli_log_state *state);

#endif
