/*
 * fb — the framebuffer planes of a frame: the visibility buffer (reversed-Z
 * depth and the record id of the nearest triangle, written by raster),
 * then colour RGBA (written by the shading pass; A = coverage) and the
 * optional view-space depth Z. Row 0 is the top; pixel (x, y) is at
 * index y · width + x in every plane.
 */
#ifndef ILLUM_FB_H
#define ILLUM_FB_H

#include "common.h"

#define FB_EMPTY UINT32_MAX           /* nothing drawn */
#define FB_RESOLVED (UINT32_MAX - 1)  /* covered; attributes already resolved */

typedef struct fb {
    int width, height;
    float *depth;  /* d of the nearest fragment; 0 (the far plane) where empty */
    uint32_t *id;  /* its record, FB_EMPTY or FB_RESOLVED */
    float *rgba;   /* 4 floats a pixel */
    float *z;      /* NULL unless asked for */
    /* The G-buffer of the Phong pass: interpolated normal and position, and
     * the material, per resolved pixel; NULL in other modes. */
    float *gn[3], *gp[3];
    uint32_t *gmat;
} fb;

illum_result fb_init(fb *f, int width, int height, bool z, bool gbuffer,
                     const illum_allocator *a);
void fb_free(fb *f, const illum_allocator *a);

/* Empties rows [y0, y1) of every plane. */
void fb_clear_rows(fb *f, int y0, int y1);

/* Empties rows [y0, y1) of the visibility buffer (depth, id) only: the
 * colour and Z of those rows are written whole by the last resolve. */
void fb_clear_visibility(fb *f, int y0, int y1);

#endif
