/*
 * shade — after visibility, band by band: resolve (and light), then finish.
 *
 * In:  fb depth and id of a band (raster.h), the records and their
 *      attributes (setup.h), the materials.
 * Out: fb rgba (A = 1 where covered), fb z when asked for.
 *
 * resolve: every pixel whose id names a record has its attributes
 *   interpolated perspective-correctly (interp.h), a run of a record's
 *   pixels at a time, and its colour written straight into rgba — Phong:
 *   the normal and position go to the light queue, whose kernel writes the
 *   colour; Gouraud: the interpolated colour; flat: the record's — and is
 *   marked FB_RESOLVED, so the records can be dropped (render.c flushes).
 *   A pixel that a later flush's record wins is resolved (and lit) again.
 * finish: the background, A = 0 and Z +inf where nothing was drawn.
 * The reference path does each interpolation and the lighting in double.
 * A record of a textured material (attr_tex, setup.h) has its material
 * made per pixel (texture.h) — Phong into the light queue's lanes, with
 * the normal texture's bent normal; flat and Gouraud from the split light
 * of SHADING.md §10 — out of line: untextured records run as before. The
 * reference path samples textures as the fast one does (float), and
 * lights in double.
 */
#ifndef ILLUM_SHADE_H
#define ILLUM_SHADE_H

#include "fb.h"
#include "light_queue.h"
#include "mode.h"
#include "setup.h"
#include "texture.h"

typedef struct shade_ctx {
    const mode_row *mode;    /* the mode's row */
    mode_resolver resolve;   /* its resolver on the renderer's ISA (shade_resolver) */
    bool tints;              /* Phong records carry vertex colours (setup.h) */
    bool tex;                /* records carry attr_tex (setup.h) */
    const illum_material *materials;
    const scene_texture *textures; /* the scene's, with tex */
    const tri_arena *arenas; /* per worker, indexed by the record id's worker */
    const light_env *env;    /* reference Phong */
    light_queue *queue;      /* Phong: the worker's */
    bool by_runs;            /* small records run by run too, as shade_resolve's (tests) */
    bool stream;             /* runs write rgba with streaming stores (fb.h; the queue's own flag) */
} shade_ctx;

/* Box size (pixels) up to which shade_resolve_record gathers the pixels a
 * record won and resolves them together, not run by run. */
#define SHADE_RECORD_PIXELS 256

/* The resolvers of the mode rows (mode.h). */
uint64_t shade_resolve_flat(const shade_ctx *ctx, light_queue *q, const void *a, const int64_t e[3],
                            const int64_t de[3], int n, float *rgba, float *z);
uint64_t shade_resolve_gouraud(const shade_ctx *ctx, light_queue *q, const void *a,
                               const int64_t e[3], const int64_t de[3], int n, float *rgba, float *z);
uint64_t shade_resolve_gouraud_ref(const shade_ctx *ctx, light_queue *q, const void *a,
                                   const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                   float *z);
uint64_t shade_resolve_phong(const shade_ctx *ctx, light_queue *q, const void *a, const int64_t e[3],
                             const int64_t de[3], int n, float *rgba, float *z);
uint64_t shade_resolve_phong_ref(const shade_ctx *ctx, light_queue *q, const void *a,
                                 const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                 float *z);

/* The fast resolvers again, compiled by shade_avx2.c with -mavx2 (the
 * same operations, lane for lane: the same bits; the 4-lane vectors of
 * doubles and floats in one register each, three-operand instructions). */
uint64_t shade_resolve_flat_avx2(const shade_ctx *ctx, light_queue *q, const void *a,
                                 const int64_t e[3], const int64_t de[3], int n, float *rgba, float *z);
uint64_t shade_resolve_gouraud_avx2(const shade_ctx *ctx, light_queue *q, const void *a,
                                    const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                    float *z);
uint64_t shade_resolve_phong_avx2(const shade_ctx *ctx, light_queue *q, const void *a,
                                  const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                  float *z);

/* The AVX-512 twins (shade_avx512.c, -mavx512f): textured records 16
 * pixels a step, untextured ones handed to the AVX2 twins. */
uint64_t shade_resolve_flat_avx512(const shade_ctx *ctx, light_queue *q, const void *a,
                                   const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                   float *z);
uint64_t shade_resolve_gouraud_avx512(const shade_ctx *ctx, light_queue *q, const void *a,
                                      const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                      float *z);
uint64_t shade_resolve_phong_avx512(const shade_ctx *ctx, light_queue *q, const void *a,
                                    const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                    float *z);

/* The twins' textured sampling (texture_kernel.h) for tests/test_texture.c,
 * n values a call, each the counterpart of a texture.c call:
 * tex_sample(t, u[i], v[i], lambda[i], rgb[i]), and
 * tex_material_at(textures, m, uv[i], tint ? tint[i] : NULL, out[i]). */
void shade_tex_sample_avx2(const scene_texture *t, const float *u, const float *v,
                           const float *lambda, int n, float (*rgb)[3]);
void shade_tex_material_avx2(const scene_texture *textures, const illum_material *m,
                             const float (*uv)[2][6], const float (*tint)[3], int n,
                             tex_material *out);
void shade_tex_sample_avx512(const scene_texture *t, const float *u, const float *v,
                             const float *lambda, int n, float (*rgb)[3]);
void shade_tex_material_avx512(const scene_texture *textures, const illum_material *m,
                               const float (*uv)[2][6], const float (*tint)[3], int n,
                               tex_material *out);

#if defined(__x86_64__) && !defined(LIGHT_NO_AVX2)
#define SHADE_TWINS 1
/* The twins stage textured pixels and sample them in vectors across runs
 * (shade.c): what completes those staged on this thread, or NULL. A twin
 * calls it before its light queue flushes, and shade_resolve at its end —
 * so the pixels that shade_resolve_record resolves are complete once the
 * band's shade_resolve has run (render_jobs.c's draw_band: records, then
 * rows, then the flush). */
extern _Thread_local void (*shade_pending)(void);
#endif

/* Mode m's resolver on isa (its AVX2 twin where the build has it and the
 * CPU runs AVX2; DEFAULT: the best): what shade_ctx.resolve holds. */
mode_resolver shade_resolver(const mode_row *m, illum_isa isa);

/* Resolves columns [x0, x1) of rows [y0, y1): each pixel whose id names a
 * record (a record's pixels all inside the columns). Returns the
 * pixels the reference Phong lighting ran for (0 on the other paths).
 * Phong's colours are complete once ctx->queue is flushed. */
uint64_t shade_resolve(const shade_ctx *ctx, fb *f, int y0, int y1, int x0, int x1);

/* Resolves the pixels of rows [y0, y1) that record id (t, its attributes)
 * won: the same work as shade_resolve, walking the record's box instead of
 * the image, so that records are read in order rather than at random. */
uint64_t shade_resolve_record(const shade_ctx *ctx, fb *f, const tri *t, const void *attrs,
                              uint32_t id, int y0, int y1);
uint64_t shade_resolve_record_avx2(const shade_ctx *ctx, fb *f, const tri *t, const void *attrs,
                                   uint32_t id, int y0, int y1);

/* shade_resolve_record on isa, as shade_resolver chooses. */
typedef uint64_t (*shade_record_fn)(const shade_ctx *ctx, fb *f, const tri *t, const void *attrs,
                                    uint32_t id, int y0, int y1);
shade_record_fn shade_record_resolver(illum_isa isa);

/* The frame's last pass over columns [x0, x1) of rows [y0, y1) of a band
 * that something was drawn in: the background (A = 0, Z +inf) where
 * nothing is (streamed where the lines allow, fb.h). Returns the covered
 * pixels. */
uint64_t shade_finish(fb *f, const float background[3], int y0, int y1, int x0, int x1, bool stream);

/* n pixels of background: rgba (A = 0; streaming stores where the lines
 * allow) and, unless NULL, z (+inf). */
void shade_background(const float background[3], float *rgba, float *z, size_t n, bool stream);

#endif
