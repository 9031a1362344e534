/*
 * shade — after visibility: resolve, then light.
 *
 * In:  fb depth and id (raster.h), the records and their attributes
 *      (setup.h), the materials.
 * Out: fb rgba (A = 1 where covered), fb z when asked for.
 *
 * resolve: every pixel whose id names a record has its attributes
 *   interpolated perspective-correctly (interp.h) into the G-buffer (fb.h)
 *   — Phong: the normal (renormalised later by the kernel), the position
 *   and the material; Gouraud: the colour; flat: the record's colour — and
 *   is marked FB_RESOLVED, so the records can be dropped (render.c flushes).
 * finish: the colour of every pixel, once per frame; Phong's resolved
 *   pixels go through the kernel here, once each, whatever the overdraw.
 * The reference path does each interpolation and the lighting in double at
 * resolve.
 */
#ifndef ILLUM_SHADE_H
#define ILLUM_SHADE_H

#include "fb.h"
#include "light_queue.h"
#include "mode.h"
#include "setup.h"

typedef struct shade_ctx {
    const mode_row *mode;    /* its resolver; finish lights where it says */
    bool tints;              /* Phong records carry vertex colours (setup.h) */
    float background[3];     /* finish: the colour of uncovered pixels */
    const illum_material *materials;
    const tri_arena *arenas; /* per worker, indexed by the record id's worker */
    const light_env *env;    /* reference Phong */
} shade_ctx;

/* The resolvers of the mode rows (mode.h). */
unsigned shade_resolve_flat(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3], size_t i);
unsigned shade_resolve_gouraud(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                               size_t i);
unsigned shade_resolve_gouraud_ref(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                                   size_t i);
unsigned shade_resolve_phong(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3], size_t i);
unsigned shade_resolve_phong_ref(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                                 size_t i);

/* Resolves rows [y0, y1): each pixel whose id names a record. Returns the
 * pixels the reference Phong lighting ran for (0 on the other paths): a
 * pixel resolved again after a flush, because a nearer record won it, is
 * lit again. */
uint64_t shade_resolve(const shade_ctx *ctx, fb *f, int y0, int y1);

/* Resolves the pixels of rows [y0, y1) that record id (t, its attributes)
 * won: the same work as shade_resolve, walking the record's box instead of
 * the image, so that records are read in order rather than at random. */
uint64_t shade_resolve_record(const shade_ctx *ctx, fb *f, const tri *t, const void *attrs,
                              uint32_t id, int y0, int y1);

/* The frame's last pass over rows [y0, y1): the colour of each resolved
 * pixel (Phong: the kernel, through q, from the G-buffer; otherwise the
 * resolved colour) with A = 1, and the background with A = 0 (Z +inf) where
 * nothing is drawn, into
 * rgba (rows y0 … y1 − 1, 4 floats a pixel). Returns the covered pixels;
 * *lit the points q lit meanwhile (the lanes it gave the kernel: one per
 * resolved pixel in Phong, 0 otherwise). */
uint64_t shade_finish(const shade_ctx *ctx, light_queue *q, fb *f, int y0, int y1, float *rgba,
                      uint64_t *lit);

#endif
