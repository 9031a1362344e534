/*
 * xform — vertex transform (see xform.h). Matrices are composed in double;
 * vertices are transformed in double and rounded once to float, by the
 * kernel of xform_kernel.h the view holds.
 */
#include "xform.h"
#include "detmath.h"
#include "light.h"

#include <math.h>
#include <string.h>

void xform_view_init(const illum_camera *cam, int width, int height, xform_view *out) {
    memset(out, 0, sizeof *out);
    double aspect = (double)width / height;
    for (int i = 0; i < 16; i++) out->view[i] = cam->view[i];
    double n = cam->znear, f = cam->zfar;
    out->ortho = cam->projection == ILLUM_PROJECTION_ORTHOGRAPHIC;
    out->width = width, out->height = height;
    xform_view_set_isa(out, ILLUM_ISA_SCALAR);
    fixed_guard_band(width, height, &out->gx, &out->gy);
    if (out->ortho) {
        out->sy = 1.0 / cam->ymag;
        out->sx = out->sy / aspect;
        out->za = f - n;
        out->zb = n;
    } else {
        out->sy = 1.0 / detmath_tan(0.5 * cam->yfov); /* not libm: SHADING.md §8 */
        out->sx = out->sy / aspect;
        if (f > 0.0) {
            out->za = n / (f - n);
            out->zb = n * f / (f - n);
        } else {
            out->za = 0.0;
            out->zb = n;
        }
    }
    /* Clip-space planes p (inside p · c ≥ 0) pulled back to view space:
     * P^T p, with P the projection; normalised so that p · v is a distance. */
    static const double clip_planes[6][4] = {{0, 0, -1, 1}, {0, 0, 1, 0}, {1, 0, 0, 1},
                                             {-1, 0, 0, 1}, {0, 1, 0, 1}, {0, -1, 0, 1}};
    for (int k = 0; k < 6; k++) {
        const double *p = clip_planes[k];
        double *q = out->planes[k];
        q[0] = out->sx * p[0];
        q[1] = out->sy * p[1];
        if (out->ortho) { /* w = 1; near −z − n ≥ 0, far z + f ≥ 0 */
            q[2] = k == 0 ? -1.0 : k == 1 ? 1.0 : 0.0;
            q[3] = k == 0 ? -n : k == 1 ? f : p[3];
        } else {
            q[2] = out->za * p[2] - p[3];
            q[3] = out->zb * p[2];
        }
        double len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        for (int c = 0; c < 4; c++) q[c] = len > 0.0 ? q[c] / len : (c == 3 ? 1.0 : 0.0);
    }
}

void xform_view_rows(xform_view *v, int y0, int y1) {
    /* image row y is NDC 1 − 2y/height; bottom y_c − b·w ≥ 0, top t·w − y_c ≥ 0 */
    const double t = 1.0 - 2.0 * (y0 - 1) / v->height, b = 1.0 - 2.0 * (y1 + 1) / v->height;
    const double p[2][2] = {{1.0, -b}, {-1.0, t}}; /* y and w coefficients */
    for (int k = 0; k < 2; k++) {
        double *q = v->planes[4 + k];
        q[0] = 0.0, q[1] = v->sy * p[k][0];
        q[2] = v->ortho ? 0.0 : -p[k][1]; /* w = −z, or 1 */
        q[3] = v->ortho ? p[k][1] : 0.0;
        const double len = sqrt(q[1] * q[1] + q[2] * q[2]);
        for (int c = 0; c < 4; c++) q[c] /= len;
    }
}

bool xform_sphere_outside(const xform_view *v, const double mv[16], const float centre[3],
                          float radius) {
    double c[3], scale = 0.0;
    for (int r = 0; r < 3; r++)
        c[r] = mv[r] * centre[0] + mv[4 + r] * centre[1] + mv[8 + r] * centre[2] + mv[12 + r];
    for (int k = 0; k < 3; k++) {
        double s2 = mv[4 * k] * mv[4 * k] + mv[4 * k + 1] * mv[4 * k + 1] + mv[4 * k + 2] * mv[4 * k + 2];
        scale = fmax(scale, sqrt(s2));
    }
    double r = radius * scale * (1.0 + 1e-6) + 1e-30;
    if (!isfinite(r) || !isfinite(c[0]) || !isfinite(c[1]) || !isfinite(c[2])) return false;
    for (int k = 0; k < 6; k++) {
        const double *q = v->planes[k];
        if (q[0] * c[0] + q[1] * c[1] + q[2] * c[2] + q[3] < -r) return true;
    }
    return false;
}

static void mat4_mul(const double a[16], const double b[16], double out[16]) {
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++) s += a[4 * k + r] * b[4 * c + k];
            out[4 * c + r] = s;
        }
}

void xform_mesh_init(const xform_view *v, const scene_mesh *m, xform_mesh *out) {
    double model[16];
    for (int i = 0; i < 16; i++) model[i] = m->transform[i];
    mat4_mul(v->view, model, out->mv);
    /* Normal matrix: inverse transpose of the upper 3 × 3 = cofactor / det. */
    const double *a = out->mv;
#define A(r, c) a[4 * (c) + (r)]
    double cof[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[r][c] = A(r1, c1) * A(r2, c2) - A(r1, c2) * A(r2, c1);
        }
    double det = A(0, 0) * cof[0][0] + A(0, 1) * cof[0][1] + A(0, 2) * cof[0][2];
#undef A
    /* M_n = cofactor / det (a singular transform keeps the cofactor: its
     * normals are normalised anyway); the sign orients the face normal. */
    double s = det != 0.0 ? 1.0 / det : 1.0;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) out->nm[3 * c + r] = cof[r][c] * s;
    /* For the float transform of vertex normals: M_n scaled to unit largest
     * column (their length does not matter, overflow does). */
    double big = 0.0;
    for (int k = 0; k < 9; k++) big = fmax(big, fabs(out->nm[k]));
    for (int k = 0; k < 9; k++) out->nmf[k] = (float)(big > 0.0 ? out->nm[k] / big : out->nm[k]);
    out->det_sign = det < 0.0 ? -1.0 : 1.0;
}

static bool unit3(double v[3]) {
    double len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (!(len2 > 0.0) || !isfinite(len2)) return false;
    double inv = 1.0 / sqrt(len2);
    for (int c = 0; c < 3; c++) v[c] *= inv;
    return true;
}

static void nm_apply(const double nm[9], const double in[3], double out[3]) {
    for (int r = 0; r < 3; r++) out[r] = nm[r] * in[0] + nm[3 + r] * in[1] + nm[6 + r] * in[2];
}

void xform_vertices(const xform_view *v, const xform_mesh *xm, const scene_mesh *m,
                    uint32_t first, uint32_t end, xform_verts *out) {
    v->kernel(v, xm, m->positions, m->normals, first, end, out);
}

/* Which kernels this build has: those of the light kernel (light_dispatch.c
 * leaves out the same ones under the same -DLIGHT_NO_…). */
void xform_view_set_isa(xform_view *v, illum_isa isa) {
    xform_kernel_fn fn = NULL;
    if (light_isa_supported(isa)) {
        switch (isa) {
#if defined(__x86_64__) || defined(__i386__)
#ifndef LIGHT_NO_SSE2
        case ILLUM_ISA_SSE2: fn = xform_vertices_sse2; break;
#endif
#ifndef LIGHT_NO_AVX2
        case ILLUM_ISA_AVX2: fn = xform_vertices_avx2; break;
#endif
#ifndef LIGHT_NO_AVX512
        case ILLUM_ISA_AVX512: fn = xform_vertices_avx512; break;
#endif
#elif defined(__aarch64__)
        case ILLUM_ISA_NEON: fn = xform_vertices_neon; break;
#endif
        default: break;
        }
    }
    v->kernel = fn ? fn : xform_vertices_scalar;
    v->isa = fn ? isa : ILLUM_ISA_SCALAR;
}

void xform_verts_free(xform_verts *v, const illum_allocator *a) {
    float **planes[] = {&v->vx, &v->vy, &v->vz, &v->nx,    &v->ny,
                        &v->nz, &v->d,  &v->w, &v->col[0], &v->col[1]};
    for (size_t i = 0; i < sizeof planes / sizeof *planes; i++) illum_free(a, *planes[i]);
    illum_free(a, v->sx);
    illum_free(a, v->sy);
    illum_free(a, v->code);
    illum_free(a, v->normal_ok);
    memset(v, 0, sizeof *v);
}

bool xform_verts_reserve(xform_verts *v, size_t n, bool colours, const illum_allocator *a) {
    if (n <= v->cap) return true;
    xform_verts_free(v, a);
    float **planes[XFORM_FLOAT_PLANES] = {&v->vx, &v->vy, &v->vz, &v->nx, &v->ny, &v->nz,
                                          &v->d,  &v->w};
    int32_t **ints[XFORM_INT_PLANES] = {&v->sx, &v->sy};
    uint8_t **bytes[XFORM_BYTE_PLANES] = {&v->code, &v->normal_ok};
    _Static_assert(sizeof v->col / sizeof *v->col == XFORM_COLOUR_PLANES, "xform.h: the colour planes");
    bool ok = true;
    for (int i = 0; i < XFORM_FLOAT_PLANES; i++) ok = (*planes[i] = illum_alloc(a, n * sizeof(float))) && ok;
    for (int k = 0; colours && k < XFORM_COLOUR_PLANES; k++) {
        ok = (v->col[k] = illum_alloc(a, n * XFORM_COLOUR_BYTES)) && ok;
        v->lit[k] = v->col[k] ? (_Atomic uint8_t *)(v->col[k] + 3 * n) : NULL;
    }
    for (int i = 0; i < XFORM_INT_PLANES; i++) ok = (*ints[i] = illum_alloc(a, n * sizeof(int32_t))) && ok;
    for (int i = 0; i < XFORM_BYTE_PLANES; i++) ok = (*bytes[i] = illum_alloc(a, n * sizeof(uint8_t))) && ok;
    if (!ok) {
        xform_verts_free(v, a);
        return false;
    }
    v->cap = n;
    return true;
}

bool xform_face_normal(const xform_mesh *xm, const float *p0, const float *p1, const float *p2,
                       float out[3]) {
    double e1[3], e2[3], c[3], n[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = (double)p1[k] - p0[k];
        e2[k] = (double)p2[k] - p0[k];
    }
    c[0] = e1[1] * e2[2] - e1[2] * e2[1];
    c[1] = e1[2] * e2[0] - e1[0] * e2[2];
    c[2] = e1[0] * e2[1] - e1[1] * e2[0];
    nm_apply(xm->nm, c, n);
    for (int k = 0; k < 3; k++) n[k] *= xm->det_sign;
    bool ok = unit3(n);
    for (int k = 0; k < 3; k++) out[k] = ok ? (float)n[k] : 0.0f;
    return ok;
}
