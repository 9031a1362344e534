/*
 * light — the one lighting kernel of SHADING.md §1 and §3, called by every
 * shading mode: flat once per triangle, Gouraud once per vertex, Phong once
 * per visible pixel. The modes differ only in what they put in the batch.
 *
 * In:  a light_env (the frame's lights in view space, ambient, specular
 *      model, projection) and a light_batch of up to LIGHT_BATCH points in
 *      SoA form: normal N (any non-zero length: the kernel normalises it),
 *      view-space position P and the material of each point.
 * Out: the batch's out[3][] — the unclamped linear colour C per point.
 *
 * A kernel may compute every lane up to n rounded up to its lane count
 * (the arrays are LIGHT_BATCH long, 64-byte aligned), so the lanes past n
 * hold anything and their results are ignored.
 *
 * The double-precision reference (light_ref) evaluates the same formula on
 * double inputs with exact pow; it defines C_ref of the accuracy classes
 * (SHADING.md §8) and serves the --reference render path.
 */
#ifndef ILLUM_LIGHT_H
#define ILLUM_LIGHT_H

#include "common.h"

#define LIGHT_BATCH 64 /* a multiple of every ISA's lane count */

#define LIGHT_MAX_SHININESS 16384.0f

/* A light as the kernel sees it: view space, intensity folded into rgb. */
typedef struct light_src {
    int type;          /* ILLUM_LIGHT_DIRECTIONAL, _POINT or _SPOT */
    float pos[3];      /* point, spot: position */
    float dir[3];      /* directional: unit L (toward the light); spot: unit axis (the way light travels) */
    float rgb[3];      /* colour × intensity */
    float inv_range;   /* 1 / range; 0 = no range */
    float cos_outer;   /* spot */
    float inv_cone;    /* spot: 1 / max(cos inner − cos outer, 1e-3) */
} light_src;

/* The same light in double, for the reference path (built from the same
 * world-space values, not from the rounded floats). */
typedef struct light_src_d {
    int type;
    double pos[3], dir[3], rgb[3];
    double inv_range, cos_outer, inv_cone;
} light_src_d;

typedef struct light_env {
    float ambient[3];
    bool blinn;  /* Blinn-Phong specular instead of Phong */
    bool ortho;  /* V = (0, 0, 1) instead of normalize(−P) */
    int count;
    const light_src *lights;
    const light_src_d *lights_d;
    double ambient_d[3];
} light_env;

typedef struct light_batch {
    _Alignas(ILLUM_ALIGN) float nx[LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float ny[LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float nz[LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float px[LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float py[LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float pz[LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float ka[3][LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float kd[3][LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float ks[3][LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float shininess[LIGHT_BATCH];
    _Alignas(ILLUM_ALIGN) float out[3][LIGHT_BATCH];
} light_batch;

/* What a batch function ran, as a bit set, for the frame's statistics
 * (counted where the work happens): the specular term (some k_s ≠ 0 in the
 * batch), the spot-light path (the frame has a spot light). */
enum { LIGHT_RAN_SPECULAR = 1u, LIGHT_RAN_SPOT = 2u };

typedef unsigned (*light_batch_fn)(const light_env *env, light_batch *batch, int n);

/* The kernel a frame uses: the ISA (min of requested and detected), the
 * accuracy class, and the variant specialised to what env holds. */
typedef struct light_kernel {
    light_batch_fn fn;
    illum_isa isa;
    illum_precision precision;
    char variant[96]; /* printable: isa/precision/lights/specular */
} light_kernel;

/* The best ISA this CPU runs (detected once per call; no global state). */
illum_isa light_isa_detect(void);

/* Picks the kernel for env: isa DEFAULT means ILLUM_ISA from the
 * environment, else the detected best; precision DEFAULT means HALF. */
void light_kernel_select(illum_isa isa, illum_precision precision, const light_env *env,
                         light_kernel *out);

/* ---- The kernels (light_kernel.h, one light_<isa>.c per ISA) -----------
 * The scalar kernel is the same body at one lane (light_scalar.c). Each
 * ISA file exports one selector; light_dispatch.c calls the one the CPU
 * runs. The path is the light-type specialisation
 * the frame's env allows; whether a batch needs the specular term (any
 * k_s ≠ 0) is decided per batch inside the returned function. */
typedef enum light_path {
    LIGHT_PATH_DIR,   /* every light directional */
    LIGHT_PATH_POINT, /* directional and point lights, no spot */
    LIGHT_PATH_ANY,
    LIGHT_PATH_COUNT
} light_path;

light_batch_fn light_select_scalar(illum_precision precision, light_path path, bool blinn,
                                   bool ambient);
light_batch_fn light_select_sse2(illum_precision precision, light_path path, bool blinn,
                                 bool ambient);
light_batch_fn light_select_avx2(illum_precision precision, light_path path, bool blinn,
                                 bool ambient);
light_batch_fn light_select_avx512(illum_precision precision, light_path path, bool blinn,
                                   bool ambient);
light_batch_fn light_select_neon(illum_precision precision, light_path path, bool blinn,
                                 bool ambient);
light_batch_fn light_select_mve(illum_precision precision, light_path path, bool blinn,
                                bool ambient);

/* Whether this CPU (and OS) runs isa; SCALAR always. */
bool light_isa_supported(illum_isa isa);

/* Whether isa's kernel fuses vf_fmadd (AVX2, AVX-512, NEON). The kernels
 * of one answer give the same bits for a class (light_kernel.h,
 * Determinism): one image per class for the fused ISAs, one for scalar and
 * SSE2. */
bool light_isa_fused(illum_isa isa);
/* ---- end of the kernel block ----------------------------------------- */

/* One point in double precision with exact pow: C_ref of SHADING.md §8. */
typedef struct light_point_d {
    double n[3], p[3];
    double ka[3], kd[3], ks[3];
    double shininess;
} light_point_d;

void light_ref(const light_env *env, const light_point_d *point, double out[3]);

/* The bound quantities of SHADING.md §8 at a point: per channel
 * M = k_a I_a + Σ I_i (k_d + k_s) and Σ_s = Σ I_i k_s, attenuation
 * included, n the clamped shininess. */
void light_ref_bounds(const light_env *env, const light_point_d *point, double m[3],
                      double sigma_s[3], double *n);

/* Puts a batch lane's inputs into a light_point_d. */
void light_point_from_batch(const light_batch *batch, int lane, light_point_d *point);

/* Writes the lights of scene, seen through the view matrix (world → view),
 * into lights / lights_d (capacity scene light count, or 1 for the default
 * light of SHADING.md §5 when the scene has none) and fills env. */
struct illum_scene;
void light_env_build(const struct illum_scene *scene, const double view[16], bool blinn,
                     bool ortho, light_src *lights, light_src_d *lights_d, light_env *env);

/* How many light_src a scene needs for light_env_build. */
size_t light_env_count(const struct illum_scene *scene);

#endif
