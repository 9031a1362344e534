/*
 * fb — the framebuffer planes of a frame. Row 0 is the top; pixel (x, y)
 * is at index y · width + x in every plane.
 *
 *   visibility  depth (reversed-Z d of the nearest fragment) and id (its
 *               record), written by raster;
 *   G-buffer    what resolve interpolated for each covered pixel, kept
 *               until the frame's last pass: Phong (fast path) the normal
 *               g[0..2], the position g[3..5], the material gmat and, with
 *               vertex colours, the colour tint g[6..8]; every other mode
 *               and the reference path the colour g[0..2];
 *   output      colour rgba (A = coverage; NULL when bands go to a
 *               callback) and the view-space depth z (NULL unless asked).
 */
#ifndef ILLUM_FB_H
#define ILLUM_FB_H

#include "common.h"

#define FB_EMPTY UINT32_MAX           /* nothing drawn */
#define FB_RESOLVED (UINT32_MAX - 1)  /* covered; attributes in the G-buffer */

typedef struct fb {
    int width, height;
    float *depth;
    uint32_t *id;
    float *g[9];
    uint32_t *gmat;
    float *rgba;
    float *z;
} fb;

/* The planes a frame needs: G-buffer planes (3, 6 or 9; gmat from 6 on),
 * the colour plane or not, the Z plane or not. */
typedef struct fb_layout {
    int g_planes;
    bool rgba, z;
} fb_layout;

/* Does layout l have the material plane gmat (Phong's 6-plane G-buffer)? */
static inline bool fb_has_gmat(const fb_layout *l) {
    return l->g_planes >= 6;
}

/* Bytes a pixel for layout l. */
size_t fb_bytes_per_pixel(const fb_layout *l);

illum_result fb_init(fb *f, int width, int height, const fb_layout *l, const illum_allocator *a);
void fb_free(fb *f, const illum_allocator *a);

/* Adds (on) or drops the tint planes g[6..8] of a 6-plane G-buffer. */
bool fb_tints(fb *f, bool on, const illum_allocator *a);

/* Empties rows [y0, y1) of the visibility buffer; the other planes of
 * those rows are written whole by the frame's last pass. */
void fb_clear_visibility(fb *f, int y0, int y1);

/* Empties rows [y0, y1) of the output planes too (a failed frame). */
void fb_clear_rows(fb *f, int y0, int y1);

#endif
