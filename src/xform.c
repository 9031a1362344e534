/*
 * xform — vertex transform (see xform.h). Matrices are composed in double;
 * vertices are transformed in double and rounded once to float.
 */
#include "xform.h"

#include <math.h>
#include <string.h>

void xform_view_init(const illum_camera *cam, double aspect, xform_view *out) {
    memset(out, 0, sizeof *out);
    for (int i = 0; i < 16; i++) out->view[i] = cam->view[i];
    double n = cam->znear, f = cam->zfar;
    out->ortho = cam->projection == ILLUM_PROJECTION_ORTHOGRAPHIC;
    if (out->ortho) {
        out->sy = 1.0 / cam->ymag;
        out->sx = out->sy / aspect;
        out->za = 1.0 / (f - n);
        out->zb = f / (f - n);
    } else {
        out->sy = 1.0 / tan(0.5 * cam->yfov);
        out->sx = out->sy / aspect;
        if (f > 0.0) {
            out->za = n / (f - n);
            out->zb = n * f / (f - n);
        } else {
            out->za = 0.0;
            out->zb = n;
        }
    }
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
                    xform_verts *out) {
    const double *mv = xm->mv;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        const float *p = &m->positions[3 * i];
        double q[3];
        for (int r = 0; r < 3; r++)
            q[r] = mv[r] * p[0] + mv[4 + r] * p[1] + mv[8 + r] * p[2] + mv[12 + r];
        out->vx[i] = (float)q[0], out->vy[i] = (float)q[1], out->vz[i] = (float)q[2];
        out->cx[i] = (float)(q[0] * v->sx);
        out->cy[i] = (float)(q[1] * v->sy);
        out->cz[i] = (float)(q[2] * v->za + v->zb);
        out->cw[i] = v->ortho ? 1.0f : (float)-q[2];

        bool ok = false;
        double n[3] = {0.0, 0.0, 0.0};
        if (m->normals) {
            const float *nn = &m->normals[3 * i];
            double in[3] = {nn[0], nn[1], nn[2]};
            double len2 = in[0] * in[0] + in[1] * in[1] + in[2] * in[2];
            if (isfinite(len2) && len2 >= 1e-12) {
                nm_apply(xm->nm, in, n);
                ok = unit3(n);
            }
        }
        if (!ok) n[0] = n[1] = n[2] = 0.0;
        out->nx[i] = (float)n[0], out->ny[i] = (float)n[1], out->nz[i] = (float)n[2];
        out->normal_ok[i] = ok;
    }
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
