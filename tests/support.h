/* Helpers shared by the tests: meshes, scenes and renders made in C. */
#ifndef ILLUM_TEST_SUPPORT_H
#define ILLUM_TEST_SUPPORT_H

#include "illum/illum.h"

#include <stdbool.h>
#include <stdint.h>

/* A closed UV sphere of S stacks and 2S slices (as BENCH.md), positions and
 * unit normals into caller arrays of (S+1)(2S+1)·3 floats and 12 S (S−1)
 * indices. Returns the index count. */
uint32_t support_uv_sphere(int S, const double centre[3], double radius, float *pos, float *nrm,
                           uint32_t *idx);

/* A scene with one material and one unit sphere, a camera at (0, 0, dist)
 * looking down −Z (yfov 40°, near 0.1, far 100), a directional, a point and
 * a spot light. transform may be NULL; each triangle's vertex order is
 * rotated `rotate` times. */
illum_scene *support_sphere_scene(int S, const illum_material *m, const float transform[16],
                                  double dist, int rotate);

/* Renders scene with desc, keeping the record ids (render_ids); returns
 * the renderer (caller destroys). */
illum_renderer *support_render(const illum_scene *scene, const illum_renderer_desc *desc);

/* A 4 × 4 rotation (column-major) by a random unit quaternion and a
 * translation. */
void support_random_transform(uint64_t *rng, const float translate[3], float out[16]);

/* For the tests that drive the program: prog gets the absolute path of
 * $ILLUM (default build/illum) and dir a new folder /tmp/illum-TAG-XXXXXX.
 * 0, or −1 with a message. support_cli_close removes dir and all in it. */
int support_cli_open(const char *tag, char dir[256], char prog[1024]);
int support_cli_close(const char *dir);

/* A new folder /tmp/illum_test_TAG_XXXXXX into buf; its entries but . and
 * ..; removing it with the files (and empty folders) in it; a path exists. */
void support_temp_dir(const char *tag, char *buf, size_t size);
int support_count_entries(const char *dir);
void support_remove_dir(const char *dir);
bool support_exists(const char *path);

/* A whole file (fails the test when it cannot be read); the caller frees. */
unsigned char *support_read_file(const char *path, size_t *n);

/* ---- Inputs a test reads from the file system --------------------------
 * A committed input (scenes/, tests/fuzz/regress/: part of the repository)
 * that is missing always fails the test. An external one (the models of
 * ../shared/scenes/ext, the program $ILLUM) may be absent from a user's
 * clone: the test is then skipped with cmocka's skip() (listed as SKIPPED)
 * and the reason printed, naming the path — unless ILLUM_REQUIRE_EXT=1 is
 * set (CI, .ci/run), where a missing external input fails too. */
typedef enum support_input {
    SUPPORT_COMMITTED,
    SUPPORT_EXTERNAL
} support_input;

/* The value of the environment variable env when set and not empty, else
 * fallback. */
const char *support_input_path(const char *env, const char *fallback);

/* Whether ILLUM_REQUIRE_EXT=1 is set. */
bool support_require_ext(void);

/* Returns when path (a file or folder) exists; else fails or skips the test
 * as above and does not return. hint (may be NULL) tells how to provide it. */
void support_need(const char *path, support_input kind, const char *hint);

/* The program: the absolute path of $ILLUM (default build/illum) into
 * prog, an external input (support_need). */
void support_program(char prog[1024]);

/* ---- The accuracy bound of SHADING.md §8 -------------------------------
 * The bound of class cls (EXACT, HALF or FAST; DEFAULT is HALF) on
 * |C − C_ref| per channel at one point — its own position pt->p and
 * material pt->ka, kd, ks, shininess (pt->n is not read) — under the
 * lights of env:
 *   e_M · M + e_S · n · Σ_s,  M = k_a I_a + Σ_i I_i (k_d + k_s),
 *   Σ_s = Σ_i I_i k_s (light_ref_bounds), (e_M, e_S) = (2⁻²⁰, 2⁻²⁰),
 *   (2⁻¹², 2⁻¹⁸), (2⁻⁸, 2⁻¹⁴),
 * plus, per light, the spot-cone term e_M · I_i (k_d + k_s) / (cos i − cos o)
 * and the range-window term e_M · I_i (k_d + k_s) · 4 (d/r)⁴, with I_i the
 * light's intensity there, attenuation (window and cone) included, as §8
 * defines it. The image tests compute it pixel by pixel. */
struct light_env;
struct light_point_d;
void support_bound(const struct light_env *env, const struct light_point_d *pt, illum_precision cls,
                   double out[3]);

/* ---- Random numbers ------------------------------------------------------
 * One generator for every test: xorshift64* on the caller's state *rng
 * (any nonzero seed; a test keeps its own state, so its sequence is
 * deterministic and independent of the other tests). support_rand_u64 is
 * the next 64-bit output; support_rand its top 53 bits, uniform in [0, 1).
 * Inline: the core's tests (test_fb_format, built without support.c for
 * libillum-core.a) draw from it too. */
static inline uint64_t support_rand_u64(uint64_t *rng) {
    *rng ^= *rng >> 12, *rng ^= *rng << 25, *rng ^= *rng >> 27;
    return *rng * 2685821657736338717ull; /* 0x2545f4914f6cdd1d */
}

static inline double support_rand(uint64_t *rng) {
    return (double)(support_rand_u64(rng) >> 11) * (1.0 / 9007199254740992.0);
}

/* ---- A logger that keeps what it is told --------------------------------
 * support_log_fn as illum_logger.fn with user a support_log (zeroed to
 * start, or again to forget): every message is counted, by level too
 * (ILLUM_LOG_DEFAULT is an error, illum.h), kept as the last one (and the
 * last error) and appended to text, one a line, cut when text is full. A
 * message must be one non-empty line (illum.h): the test fails otherwise. */
typedef struct support_log {
    int count;
    int errors, warnings, infos;
    illum_log_level level;  /* of the last message */
    char last[1024];
    char last_error[1024];
    char text[16384];
} support_log;

void support_log_fn(void *user, illum_log_level level, const char *message);

static inline illum_logger support_logger(support_log *log) {
    return (illum_logger){support_log_fn, log};
}

/* ---- Ray casting: what a pixel must cover --------------------------------
 * Does the ray from the eye through image point (px, py) of a w × h image
 * hit triangle v (view space) at a view depth −z in [near, far]? A
 * perspective camera at the origin looking down −Z, tan(yfov / 2) = ty,
 * aspect a. far == 0 is an infinite far plane (illum.h, SHADING.md §6:
 * depth 0 at infinity), as is far = +inf: no upper limit. */
bool support_ray_hits(double v[3][3], double px, double py, double ty, double a, int w,
                      int h, double near, double far);

#endif
