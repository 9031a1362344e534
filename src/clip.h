/*
 * clip — homogeneous clipping of one triangle before the divide.
 *
 * In:  three clip-space vertices (x, y, z, w).
 * Out: a convex polygon (0, or 3 … CLIP_MAX_VERTS vertices), each with its
 *      clip position and its barycentric weights in the input triangle, so
 *      that attributes follow exactly (they are linear in clip space).
 *
 * Planes: near and far always (xform_near_dist, xform_far_dist: in
 * perspective w − z ≥ 0 and z ≥ 0, the depth being reversed, SHADING.md §6;
 * ortho keeps z the other way, xform.h); this also removes all of w ≤ 0, so
 * triangles crossing w = 0 or behind the eye come out right. The four guard
 * planes |x| ≤ gx·w, |y| ≤ gy·w only when a vertex is beyond the guard band
 * (setup.h states its size). A triangle wholly outside one frustum plane is
 * rejected before any clipping.
 *
 * An edge shared by two triangles is cut at the same point in both: the
 * intersection is computed from the edge's end nearer the plane (which
 * also keeps it accurate when the other end is very far away).
 */
#ifndef ILLUM_CLIP_H
#define ILLUM_CLIP_H

#include <stdbool.h>

#define CLIP_MAX_VERTS 9 /* 3 + one per plane that cuts: near, far, 4 guard */

typedef struct clip_vert {
    double c[4]; /* x, y, z, w */
    double b[3]; /* barycentric weights in the input triangle */
} clip_vert;

/* Returns the vertex count of out (0: nothing left). gx, gy: the guard
 * band in NDC units (≥ 1); ortho: 0 in perspective, f − n for the clip z of
 * an orthographic camera (xform_ortho_range). */
int clip_triangle(double in[3][4], double gx, double gy, double ortho,
                  clip_vert out[CLIP_MAX_VERTS]);

#endif
