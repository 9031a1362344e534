/*
 * raster — the scanline walk of triangle records into the visibility
 * buffer, one band of rows at a time.
 *
 * In:  tri records (setup.h), in draw order, each for a band [y0, y1).
 * Out: fb depth and id for those rows: for each pixel, the nearest
 *      fragment (d_new > d_old; equal depths keep the first drawn).
 *
 * Each row's span comes from the edges walked in exact fixed point: the
 * first covered column of an edge at the row's centre line is
 * ⌈(X − ½) ⌉ in pixels, for the left edge (centres on it covered) and, as
 * the end of the span, for the right edge (centres on it not covered) —
 * the top-left rule. Rows [row0, row1) already take the top edge in and
 * the bottom edge out. Two triangles sharing an edge compute the same
 * column there, so a watertight mesh is covered once, without cracks.
 */
#ifndef ILLUM_RASTER_H
#define ILLUM_RASTER_H

#include "fb.h"
#include "setup.h"

/* Rasterises one record, rows [y0, y1) of it, as record id; returns the
 * number of fragments that passed the depth test. */
uint64_t raster_tri(const tri *t, uint32_t id, int y0, int y1, fb *f);

/* The same walk on an ISA's vectors (raster_kernel.h): raster_tri 4 pixels
 * a step, the AVX2 walk 8, AVX-512 16 — the same planes, bit for bit.
 * raster_for gives isa's when the build has it and the CPU runs it
 * (light_isa_supported), else raster_tri's; DEFAULT: the best. */
typedef uint64_t (*raster_fn)(const tri *t, uint32_t id, int y0, int y1, fb *f);
raster_fn raster_for(illum_isa isa);
uint64_t raster_tri_avx2(const tri *t, uint32_t id, int y0, int y1, fb *f);
uint64_t raster_tri_avx512(const tri *t, uint32_t id, int y0, int y1, fb *f);

/* Small records (a box of at most RASTER_SMALL pixels; the vector walks
 * take boxes of up to RASTER_BOX of a record whose vertices are near each
 * other, raster_kernel.h) are not walked: each pixel centre of the box is
 * tested against the three edge functions
 * E(a→b, p) = (xb − xa)(py − ya) − (yb − ya)(px − xa), which are negative
 * inside. The tie rule is the walk's: an edge going down the image is a left
 * edge (E ≤ 0 covers), one going up a right edge (E < 0), a horizontal one
 * is left to the rows [row0, row1). The two ways cover the same pixels. */
#define RASTER_SMALL 16
#define RASTER_BOX 64

static inline bool raster_is_small(const tri *t) {
    return (t->row1 - t->row0) * (t->col1 - t->col0) <= RASTER_SMALL;
}

/* Does a small record cover any pixel centre? */
bool raster_covers_any(const tri *t);

#endif
