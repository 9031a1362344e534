/*
 * render — the frame (render.c). What tests and tools may look at beyond
 * the public API.
 */
#ifndef ILLUM_RENDER_H
#define ILLUM_RENDER_H

#include "setup.h"

/* The visibility buffer of the last frame: the record id of each pixel's
 * nearest triangle, FB_EMPTY (fb.h) where nothing is drawn. */
const uint32_t *render_ids(const illum_renderer *r);

/* The triangle records of the last frame, in draw order. */
const tri_list *render_tris(const illum_renderer *r);

#endif
