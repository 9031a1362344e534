/*
 * xform — model space → view space → clip space for one mesh's vertices,
 * SoA. Positions in view space (float) and clip space; normals by the
 * normal matrix (inverse transpose of model-view), normalised; a flag per
 * vertex whose normal is missing, non-finite or shorter than 1e-6
 * (SHADING.md §2: its triangles use the face normal).
 *
 * The projection (reversed-Z, SHADING.md §6), for near n and far f:
 *   perspective  x_c = x·sx, y_c = y·sy, z_c = z·n/(f−n) + n·f/(f−n), w = −z
 *                (infinite far: z_c = n), so depth d = z_c / w is 1 at the
 *                near plane and 0 at the far plane (or at infinity);
 *   orthographic x_c = x/xmag, y_c = y/ymag, w = 1, and z_c = −z − n, the
 *                distance from the near plane (far at z_c = f − n), so
 *                that float keeps the near plane sharp and nothing is
 *                subnormal whatever f/n (a z_c of (z + f)/(f − n) put every
 *                point nearer than f·2⁻²⁴ on the near plane: points behind
 *                the eye were drawn); d = 1 − z_c/(f − n), in double.
 * xform_near_dist and xform_far_dist give the distances to both planes.
 */
#ifndef ILLUM_XFORM_H
#define ILLUM_XFORM_H

#include "fixed.h"
#include "scene.h"

#include <math.h>
#include <stdatomic.h>

struct xform_mesh;
struct xform_verts;
struct xform_view;

/* The vertex transform of one ISA (xform_kernel.h): xform_vertices of the
 * positions pos and normals nrm (NULL: none). */
typedef void (*xform_kernel_fn)(const struct xform_view *v, const struct xform_mesh *xm,
                                const float *pos, const float *nrm, uint32_t first, uint32_t end,
                                struct xform_verts *out);

typedef struct xform_view {
    double view[16];  /* world → view */
    double sx, sy;    /* projection scale of x and y */
    double za, zb;    /* perspective: z_c = za·z + zb, w = −z; ortho: z_c = −z − zb, w = 1, za = f − n */
    bool ortho;
    int width, height;
    double gx, gy;    /* guard band in NDC (fixed.h) */
    double planes[6][4]; /* view-space frustum planes (inside ≥ 0), for culling spheres */
    xform_kernel_fn kernel; /* xform_vertices' ISA: scalar, or xform_view_set_isa's */
    illum_isa isa;
    bool skip_normals; /* nothing reads vertex normals (flat): nx, ny, nz and normal_ok
                          are not written (false after xform_view_init) */
} xform_view;

/* From the camera of the frame and the image size; the scalar kernel. */
void xform_view_init(const illum_camera *cam, int width, int height, xform_view *out);

/* The kernel of isa when the CPU runs it and the build has it
 * (light_isa_supported), else the scalar one; v->isa says which. Every
 * kernel gives the same bits (xform_kernel.h). */
void xform_view_set_isa(xform_view *v, illum_isa isa);

/* Outcodes of a clip-space vertex: outside a frustum plane, beyond the
 * guard band, or not finite. */
enum {
    XFORM_NEAR = 1, XFORM_FAR = 2, XFORM_LEFT = 4, XFORM_RIGHT = 8, XFORM_BOTTOM = 16,
    XFORM_TOP = 32, XFORM_GUARD = 64, XFORM_NONFINITE = 128,
    XFORM_FRUSTUM = 63,             /* all six planes */
    XFORM_NEEDS_CLIP = XFORM_NEAR | XFORM_FAR | XFORM_GUARD
};

/* Clip space from a vertex's float view-space position (xform_verts keeps
 * only that: setup's clipper recomputes the same values from it). */
static inline void xform_clip(const xform_view *v, float x, float y, float z, double c[4]) {
    c[0] = (float)(x * v->sx);
    c[1] = (float)(y * v->sy);
    c[2] = (float)(v->ortho ? -(double)z - v->zb : z * v->za + v->zb);
    c[3] = v->ortho ? 1.0f : -z;
}

/* The view-space position of a clip-space point: xform_clip undone. */
static inline void xform_unclip(const xform_view *v, const double c[4], double p[3]) {
    p[0] = c[0] / v->sx;
    p[1] = c[1] / v->sy;
    p[2] = v->ortho ? -(c[2] + v->zb) : -c[3];
}

/* Signed distances (inside ≥ 0) of a clip-space vertex to the near and the
 * far plane, for ortho_range 0 (perspective: w − z_c and z_c) or f − n
 * (orthographic: z_c and (f − n)·w − z_c). */
static inline double xform_near_dist(double ortho_range, const double c[4]) {
    return ortho_range > 0.0 ? c[2] : c[3] - c[2];
}
static inline double xform_far_dist(double ortho_range, const double c[4]) {
    return ortho_range > 0.0 ? ortho_range * c[3] - c[2] : c[2];
}

/* The ortho_range of the two functions above for this view. */
static inline double xform_ortho_range(const xform_view *v) { return v->ortho ? v->za : 0.0; }

static inline unsigned xform_outcode(const xform_view *v, const double c[4]) {
    if (!isfinite(c[0]) || !isfinite(c[1]) || !isfinite(c[2]) || !isfinite(c[3]))
        return XFORM_NONFINITE | XFORM_NEEDS_CLIP;
    unsigned code = (xform_near_dist(xform_ortho_range(v), c) < 0.0 ? XFORM_NEAR : 0u) |
                    (xform_far_dist(xform_ortho_range(v), c) < 0.0 ? XFORM_FAR : 0u) |
                    (c[0] < -c[3] ? XFORM_LEFT : 0u) | (c[0] > c[3] ? XFORM_RIGHT : 0u) |
                    (c[1] < -c[3] ? XFORM_BOTTOM : 0u) | (c[1] > c[3] ? XFORM_TOP : 0u);
    if (fabs(c[0]) > v->gx * c[3] || fabs(c[1]) > v->gy * c[3]) code |= XFORM_GUARD;
    return code;
}

/* Divide and viewport: snapped fixed-point image position (FIXED_ORDER
 * fractional bits, fixed.h), depth d and 1 / w of a clip-space vertex with w > 0
 * inside the guard band. */
static inline void xform_project(const xform_view *v, const double c[4], int32_t *x, int32_t *y,
                                 double *d, double *inv_w) {
    double iw = 1.0 / c[3];
    *x = (int32_t)llrint((c[0] * iw + 1.0) * 0.5 * v->width * (double)FIXED_ONE);
    *y = (int32_t)llrint((1.0 - c[1] * iw) * 0.5 * v->height * (double)FIXED_ONE);
    *d = v->ortho ? 1.0 - c[2] / v->za : c[2] * iw;
    *inv_w = iw;
}

/* Is the world-space sphere (centre, radius) of a mesh with model-view mv
 * outside the frustum? */
bool xform_sphere_outside(const xform_view *v, const double mv[16], const float centre[3],
                          float radius);

/* Narrows v's bottom and top planes to image rows [y0, y1), and a row more
 * each side: xform_sphere_outside then tells what cannot touch them. */
void xform_view_rows(xform_view *v, int y0, int y1);

/* Per-mesh matrices: model-view, normal matrix, sign of the determinant. */
typedef struct xform_mesh {
    double mv[16];
    double nm[9];    /* column-major 3 × 3 */
    float nmf[9];    /* the same scaled to largest element 1, for vertex normals */
    double det_sign; /* +1, or −1 for a mirroring transform */
} xform_mesh;

void xform_mesh_init(const xform_view *v, const scene_mesh *m, xform_mesh *out);

/* A mesh's vertices after transform, SoA; capacity in vertices. */
typedef struct xform_verts {
    float *vx, *vy, *vz;         /* view space */
    float *nx, *ny, *nz;         /* view space, unit; 0 where bad */
    uint8_t *normal_ok;
    float *col[2];               /* Gouraud colour, 3 floats a vertex: [0] with the
                                    normal, [1] with it flipped (double-sided) */
    _Atomic uint8_t *lit[2];     /* col[k]'s state a vertex, lit by setup as records
                                    need it (setup.h: XFORM_UNLIT, …); in col[k]'s block */
    int32_t *sx, *sy;            /* snapped image position (without NEEDS_CLIP; else 0) */
    float *d, *w;                /* depth and w (likewise; setup takes 1/w in double) */
    uint8_t *code;               /* outcode */
    size_t cap;
} xform_verts;

/* The planes of xform_verts, in the order xform_verts_reserve allocates
 * them: the float planes vx … nz, d, w; the two colour planes (3 floats
 * and a state byte a vertex, only with colours); sx, sy; code, normal_ok. The memory plan
 * (render_plan.c) sums the same description. */
#define XFORM_FLOAT_PLANES 8
#define XFORM_COLOUR_PLANES 2
#define XFORM_COLOUR_BYTES (3 * sizeof(float) + 1)
#define XFORM_INT_PLANES 2
#define XFORM_BYTE_PLANES 2

/* Transforms vertices [first, end) of m into out (capacity reserved by
 * the caller) with v's kernel: per vertex, xform_clip, xform_outcode and,
 * without XFORM_NEEDS_CLIP, xform_project (sx, sy, d = (float)d, w = (float)
 * c[3]; with it those four are 0). */
void xform_vertices(const xform_view *v, const xform_mesh *xm, const scene_mesh *m,
                    uint32_t first, uint32_t end, xform_verts *out);

/* The kernels, one xform_<isa>.c each; xform_view_set_isa picks one. */
void xform_vertices_scalar(const xform_view *v, const xform_mesh *xm, const float *pos,
                           const float *nrm, uint32_t first, uint32_t end, xform_verts *out);
void xform_vertices_sse2(const xform_view *v, const xform_mesh *xm, const float *pos,
                         const float *nrm, uint32_t first, uint32_t end, xform_verts *out);
void xform_vertices_avx2(const xform_view *v, const xform_mesh *xm, const float *pos,
                         const float *nrm, uint32_t first, uint32_t end, xform_verts *out);
void xform_vertices_avx512(const xform_view *v, const xform_mesh *xm, const float *pos,
                           const float *nrm, uint32_t first, uint32_t end, xform_verts *out);
void xform_vertices_neon(const xform_view *v, const xform_mesh *xm, const float *pos,
                         const float *nrm, uint32_t first, uint32_t end, xform_verts *out);

/* Room for n vertices in every plane (contents not kept); the colour planes
 * only with colours (the Gouraud row of mode.h). */
bool xform_verts_reserve(xform_verts *v, size_t n, bool colours, const illum_allocator *a);
void xform_verts_free(xform_verts *v, const illum_allocator *a);

/* The face normal of SHADING.md §2 in view space, unit, oriented to the side
 * from which the triangle is counter-clockwise: sign(det) · M_n · ((p1 − p0)
 * × (p2 − p0)) with p in model space. false when it has no direction. */
bool xform_face_normal(const xform_mesh *xm, const float *p0, const float *p1, const float *p2,
                       float out[3]);

#endif
