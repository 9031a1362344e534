/*
 * shade — after visibility: resolve, then light.
 *
 * In:  fb depth and id (raster.h), the records and their attributes
 *      (setup.h), the materials.
 * Out: fb rgba (A = 1 where covered), fb z when asked for.
 *
 * resolve: every pixel whose id names a record has its attributes
 *   interpolated perspective-correctly (interp.h) — Phong: the normal,
 *   renormalised later by the kernel, the position and the material into the
 *   G-buffer; Gouraud: the colour; flat: the record's colour — and is marked
 *   FB_RESOLVED, so the records can be dropped (setup.h flushes in chunks).
 * light: Phong only; each resolved pixel goes once through the kernel from
 *   the G-buffer, whatever the overdraw was.
 * The reference path does each interpolation and the lighting in double at
 * resolve.
 */
#ifndef ILLUM_SHADE_H
#define ILLUM_SHADE_H

#include "fb.h"
#include "light_queue.h"
#include "setup.h"

typedef struct shade_ctx {
    illum_shading shading;
    bool reference;
    const illum_material *materials;
    const tri_arena *arenas; /* per worker, indexed by the record id's worker */
    const light_env *env;    /* reference Phong */
} shade_ctx;

/* Resolves rows [y0, y1); returns the pixels resolved. The last resolve of
 * a frame (final) also writes the colour (0) and Z (+inf) of the pixels
 * nothing covers, and counts in *covered the pixels covered in all. */
uint64_t shade_resolve(const shade_ctx *ctx, fb *f, int y0, int y1, bool final, uint64_t *covered);

/* Resolves the pixels of rows [y0, y1) that record id (t, its attributes)
 * won: the same work as shade_resolve, walking the record's box instead of
 * the image, so that records are read in order rather than at random. */
void shade_resolve_record(const shade_ctx *ctx, fb *f, const tri *t, const void *attrs,
                          uint32_t id, int y0, int y1);

/* Phong (fast path): lights the resolved pixels of rows [y0, y1) through q;
 * returns how many. */
uint64_t shade_light(const shade_ctx *ctx, light_queue *q, fb *f, int y0, int y1);

#endif
