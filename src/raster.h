/*
 * raster — the scanline walk of triangle records into the visibility
 * buffer, one band of rows at a time.
 *
 * In:  tri records (setup.h), in draw order; a band [y0, y1) of rows.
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

/* Rasterises records [0, count) into rows [y0, y1); returns the number of
 * fragments that passed the depth test. */
uint64_t raster_band(const tri_list *l, int y0, int y1, fb *f);

#endif
