/*
 * fb — the framebuffer planes of a frame, or of one band of it at a time
 * (the renderer's band_local mode). Row 0 of the image is the top; pixel
 * (x, y) is at index fb_row(f, y) + x in every plane: rows from y0 on.
 *
 *   visibility  depth (reversed-Z d of the nearest fragment) and id (its
 *               record, or FB_RESOLVED once its colour is in rgba), written
 *               by raster band by band — cleared, and read, only in the
 *               columns a band's records reach (render_jobs.c's tiles);
 *   colour      rgba (A = coverage), written by resolve (which lights and
 *               interpolates straight into it) and, where nothing is drawn,
 *               by the frame's finish; the view-space depth z (NULL unless
 *               asked for).
 * There is no G-buffer: a pixel's colour is computed when its record is
 * resolved, in the same band pass that rasterised it, so a band's planes
 * stay in cache from raster to colour.
 */
#ifndef ILLUM_FB_H
#define ILLUM_FB_H

#include "common.h"

#define FB_EMPTY UINT32_MAX           /* nothing drawn */
#define FB_RESOLVED (UINT32_MAX - 1)  /* covered; its colour is in rgba */

typedef struct fb {
    int width, height; /* of the planes: height rows from image row y0 */
    int y0;
    float *depth;
    uint32_t *id;
    float *rgba;
    float *z;
} fb;

/* The index of pixel (0, y) in every plane. */
static inline size_t fb_row(const fb *f, int y) {
    return (size_t)(y - f->y0) * (size_t)f->width;
}

/* The planes a frame needs beside visibility and colour: the Z plane or not. */
typedef struct fb_layout {
    bool z;
} fb_layout;

/* Planes of width × height pixels, from image row 0 (y0 may move them). */
illum_result fb_init(fb *f, int width, int height, const fb_layout *l, const illum_allocator *a);
void fb_free(fb *f, const illum_allocator *a);

/* Empties columns [x0, x1) of rows [y0, y1) of the visibility buffer. */
void fb_clear_visibility(fb *f, int y0, int y1, int x0, int x1);

/* Empties rows [y0, y1) of the output planes too (a failed frame). */
void fb_clear_rows(fb *f, int y0, int y1);

#endif
