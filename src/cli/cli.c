/*
 * cli — what the commands of the illum program share (cli.h): the logger,
 * loading a scene by name, option values and the renderer options. It
 * calls the library only; the commands (cli_*.c) call it, and main.c calls
 * the commands, so the dependencies go one way.
 */
#include "cli.h"
#include "illum/illum.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void cli_log(void *user, illum_log_level level, const char *message) {
    cli_log_state *state = user;
    if (level == ILLUM_LOG_INFO && !(state && state->verbose)) return;
    if (state && level != ILLUM_LOG_WARNING && level != ILLUM_LOG_INFO) state->errors++;
    const char *kind = level == ILLUM_LOG_WARNING ? "warning: " : level == ILLUM_LOG_INFO ? "" : "error: ";
    fprintf(stderr, "illum: %s%s\n", kind, message);
}

illum_logger cli_logger(cli_log_state *state) {
    return (illum_logger){.fn = cli_log, .user = state};
}

bool cli_ends_with(const char *s, const char *suffix) {
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

illum_scene *cli_load_scene(const char *name, unsigned scene_index, unsigned camera_index,
                            bool textures, bool verbose) {
    cli_log_state state = {.verbose = verbose};
    illum_logger log = cli_logger(&state);
    illum_scene *scene = NULL;
    illum_result r;
    if (cli_ends_with(name, ".gltf") || cli_ends_with(name, ".glb")) {
        illum_gltf_options opt = {.scene = scene_index, .camera = camera_index,
                                  .no_textures = !textures, .logger = log};
        r = illum_scene_load_gltf(name, &opt, &scene);
    } else {
        if (scene_index || camera_index) {
            fprintf(stderr, "illum: error: %s: --scene and --camera apply to glTF files only\n", name);
            return NULL;
        }
        r = illum_scene_generate(name, &(illum_scene_desc){.logger = log}, &scene);
    }
    if (r != ILLUM_OK) {
        if (!state.errors)
            fprintf(stderr, "illum: error: %s: cannot load the scene (%s)\n", name, illum_result_str(r));
        return NULL;
    }
    return scene;
}

/* A whole decimal number in [lo, hi]. */
bool cli_parse_int(const char *s, long lo, long hi, long *out) {
    if (!s || !*s) return false;
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || *end || v < lo || v > hi) return false;
    *out = v;
    return true;
}

bool cli_parse_float(const char *s, float *out) {
    if (!s || !*s) return false;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || *end || !isfinite(v)) return false;
    *out = (float)v;
    return true;
}

bool cli_parse_size(const char *s, int *w, int *h) {
    const char *x = s ? strchr(s, 'x') : NULL;
    if (!x) return false;
    char width[32];
    size_t n = (size_t)(x - s);
    if (n == 0 || n >= sizeof width) return false;
    memcpy(width, s, n);
    width[n] = '\0';
    long a, b;
    if (!cli_parse_int(width, 1, 16384, &a) || !cli_parse_int(x + 1, 1, 16384, &b)) return false;
    *w = (int)a, *h = (int)b;
    return true;
}

/* Index of val among the names of an enum (name_of(1 … count − 1): not
 * "default"), or 0; *names gets "a, b or c" for the message. */
static int enum_value(const char *val, const char *(*name_of)(int), int count, char *names,
                      size_t size) {
    int found = 0;
    size_t n = 0;
    names[0] = '\0';
    for (int i = 1; i < count; i++) {
        const char *name = name_of(i);
        if (val && !strcmp(val, name)) found = i;
        n += (size_t)snprintf(names + n, n < size ? size - n : 0, "%s%s",
                              i == 1 ? "" : i == count - 1 ? " or " : ", ", name);
    }
    return found;
}

static const char *shading_name(int v) { return illum_shading_name((illum_shading)v); }
static const char *specular_name(int v) { return illum_specular_name((illum_specular)v); }
static const char *precision_name(int v) { return illum_precision_name((illum_precision)v); }
static const char *isa_name(int v) { return illum_isa_name((illum_isa)v); }

int cli_renderer_option(const char *command, const char *opt, const char *val,
                        illum_renderer_desc *d) {
    const char *problem = NULL;
    char names[128], message[160];
    int k;
    long n;
    if (!strcmp(opt, "--mode")) {
        if ((k = enum_value(val, shading_name, ILLUM_SHADING_COUNT, names, sizeof names))) d->shading = (illum_shading)k;
        else problem = names;
    } else if (!strcmp(opt, "--spec")) {
        if ((k = enum_value(val, specular_name, ILLUM_SPECULAR_COUNT, names, sizeof names))) d->specular = (illum_specular)k;
        else problem = names;
    } else if (!strcmp(opt, "--precision")) {
        if ((k = enum_value(val, precision_name, ILLUM_PRECISION_COUNT, names, sizeof names))) d->precision = (illum_precision)k;
        else problem = names;
    } else if (!strcmp(opt, "--isa")) {
        if ((k = enum_value(val, isa_name, ILLUM_ISA_COUNT, names, sizeof names))) d->isa = (illum_isa)k;
        else problem = names;
    } else if (!strcmp(opt, "--threads")) {
        if (cli_parse_int(val, 1, 32, &n)) d->threads = (int)n;
        else problem = "--threads takes 1 to 32";
    } else if (!strcmp(opt, "--size")) {
        if (!cli_parse_size(val, &d->width, &d->height)) problem = "--size takes WxH, each 1 to 16384";
    } else if (!strcmp(opt, "--ssaa")) {
        if (cli_parse_int(val, 1, 8, &n)) d->ssaa = (int)n;
        else problem = "--ssaa takes 1 to 8";
    } else if (!strcmp(opt, "--arena-records")) {
        /* from 1024, or 256 with band_local: the renderer says which */
        if (cli_parse_int(val, 256, 1L << 26, &n)) d->arena_records = (size_t)n;
        else problem = "--arena-records takes 256 to 67108864";
    } else {
        return 0;
    }
    if (!problem) return 1;
    if (problem == names) { /* "--mode takes flat, gouraud or phong" */
        snprintf(message, sizeof message, "%s takes %s", opt, names);
        problem = message;
    }
    fprintf(stderr, "illum: error: %s: %s (illum %s --help)\n", problem, val ? val : "", command);
    return -1;
}
double cli_now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
