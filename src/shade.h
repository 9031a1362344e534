/*
 * shade — the pass after visibility: each covered pixel of the visibility
 * buffer is interpolated and shaded once, whatever the overdraw.
 *
 * In:  fb depth and id (raster.h), the records (setup.h), the materials.
 * Out: fb rgba (A = 1 where covered) and, when asked, fb z.
 *
 * Phong: the normal and position, interpolated perspective-correctly and
 * renormalised, go to the lighting kernel (through a light_queue). Gouraud:
 * the vertex colours interpolated. Flat: the record's colour. The
 * reference path does every interpolation and the lighting in double.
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
    const tri_list *tris;
    light_queue *queue;  /* Phong */
    const light_env *env; /* reference Phong */
} shade_ctx;

typedef struct shade_stats {
    uint64_t covered, shaded;
} shade_stats;

/* Shades rows [y0, y1). */
void shade_rows(const shade_ctx *ctx, fb *f, int y0, int y1, shade_stats *stats);

#endif
