/*
 * setup — from clipped triangles to self-contained triangle records, the
 * seam between setup and raster.
 *
 * In:  one mesh's transformed vertices (xform.h) and its triangles.
 * Out: tri records appended to the frame (raster reads only these) and,
 *      beside each, a tri_shade record (what the shading pass reads).
 *
 * Per triangle: reject non-finite positions (SHADING.md §6), clip (clip.h),
 * divide, viewport, snap to fixed point, cull (back face of a single-sided
 * material, zero area, no pixel row or column), orient every record the
 * same way, rotate it canonically (the vertex of least (y, x) first), set up
 * the depth plane, and gather the attributes the mode reads. Flat colours
 * and the Gouraud colours of triangles without usable vertex normals are
 * queued to the lighting kernel here.
 */
#ifndef ILLUM_SETUP_H
#define ILLUM_SETUP_H

#include "light_queue.h"
#include "xform.h"

/* Fixed point: image coordinates with FIXED_ORDER fractional bits, rounded
 * to nearest. Guard-band clipping keeps every snapped vertex within
 * ±GUARD_PIXELS, so |X|, |Y| ≤ 2^15 · 2^8 = 2^23, edge deltas ≤ 2^24, and
 * every edge function or scanline numerator — a sum of two products of
 * deltas — stays below 2^49: exact in int64. Images up to 16384 × 16384
 * fit inside the band with room on every side (≥ 16384 pixels). */
#define FIXED_ORDER 8
#define FIXED_ONE (1 << FIXED_ORDER)
#define FIXED_HALF (FIXED_ONE / 2)
#define GUARD_PIXELS 32768

/* What raster needs, and nothing else. Counter-clockwise in NDC, that is
 * edge(v0, v1, v2) < 0 in image coordinates; v0 has the least (y, x). */
typedef struct tri {
    int32_t x[3], y[3];    /* snapped image coordinates, fixed point */
    int32_t row0, row1;    /* pixel rows [row0, row1) it may cover, inside the image */
    float z0, zdx, zdy;    /* depth d = z0 + zdx·(px − x0) + zdy·(py − y0), pixels */
} tri;

/* What the shading pass needs, per vertex of the record (same order). */
typedef struct tri_shade {
    float inv_w[3];     /* 1 / w_clip, for perspective-correct interpolation */
    float pos[3][3];    /* view-space position (Phong; Z output: −pos.z) */
    float nrm[3][3];    /* view-space unit normal, flipped on a back face (Phong) */
    float nf[3];        /* face normal, flipped likewise (zero-length fallback) */
    float col[3][3];    /* Gouraud: vertex colours; flat: col[0] */
    uint32_t material;
} tri_shade;

/* The frame's records, grown between batches. */
typedef struct tri_list {
    tri *tris;
    tri_shade *shades;
    size_t count, cap;
} tri_list;

typedef struct setup_ctx {
    int width, height;
    double gx, gy;               /* guard band in NDC */
    illum_shading shading;
    const illum_material *materials;
    light_queue *queue;
    const illum_allocator *alloc;
    tri_list *out;
    uint64_t front;              /* records written */
    uint64_t nonfinite;          /* triangles dropped for non-finite positions */
} setup_ctx;

/* The guard band for an image size (filled into ctx by the caller). */
void setup_guard_band(int width, int height, double *gx, double *gy);

/* Sets up every triangle of mesh m. ILLUM_OUT_OF_MEMORY when the records
 * cannot grow (what was appended stays valid). */
illum_result setup_mesh(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                        const xform_verts *xv);

#endif
