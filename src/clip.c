/*
 * clip — Sutherland–Hodgman against the planes of clip.h, in double.
 */
#include "clip.h"
#include "xform.h"

#include <math.h>
#include <string.h>

enum { NEAR, FAR, LEFT, RIGHT, BOTTOM, TOP, PLANES };

/* Signed distance of a clip-space point to plane p (inside ≥ 0). */
static double dist(int p, const double c[4], double gx, double gy, double ortho) {
    switch (p) {
    case NEAR: return xform_near_dist(ortho, c);
    case FAR: return xform_far_dist(ortho, c);
    case LEFT: return c[0] + gx * c[3];
    case RIGHT: return gx * c[3] - c[0];
    case BOTTOM: return c[1] + gy * c[3];
    default: return gy * c[3] - c[1];
    }
}

/* The point where the plane cuts the edge in → out, computed from the end
 * nearer the plane: from a far end, t ≈ 1 would cancel the far end's huge
 * coordinates against themselves (a vertex 1e20 away). The choice depends
 * on the edge alone, so two triangles sharing it cut it alike. */
static clip_vert cut(const clip_vert *in, const clip_vert *out, double d_in, double d_out) {
    const clip_vert *a = in, *b = out;
    double da = d_in, db = d_out;
    if (fabs(d_out) < fabs(d_in)) a = out, b = in, da = d_out, db = d_in;
    double t = da / (da - db);
    clip_vert r;
    for (int k = 0; k < 4; k++) r.c[k] = a->c[k] + t * (b->c[k] - a->c[k]);
    for (int k = 0; k < 3; k++) r.b[k] = a->b[k] + t * (b->b[k] - a->b[k]);
    return r;
}

static int clip_plane(int p, const clip_vert *in, int n, double gx, double gy, double ortho,
                      clip_vert *out) {
    int m = 0;
    for (int i = 0; i < n; i++) {
        const clip_vert *a = &in[i], *b = &in[(i + 1) % n];
        double da = dist(p, a->c, gx, gy, ortho), db = dist(p, b->c, gx, gy, ortho);
        if (da >= 0.0) out[m++] = *a;
        if ((da >= 0.0) != (db >= 0.0))
            out[m++] = da >= 0.0 ? cut(a, b, da, db) : cut(b, a, db, da);
    }
    return m;
}

int clip_triangle(double in[3][4], double gx, double gy, double ortho,
                  clip_vert out[CLIP_MAX_VERTS]) {
    unsigned all_out = (1u << PLANES) - 1, any_out = 0;
    for (int v = 0; v < 3; v++) {
        unsigned code = 0;
        /* Trivial rejection against the frustum itself (guard 1); clipping
         * only against the guard band. */
        for (int p = 0; p < PLANES; p++)
            if (dist(p, in[v], 1.0, 1.0, ortho) < 0.0) code |= 1u << p;
        all_out &= code;
        for (int p = 0; p < PLANES; p++)
            if (dist(p, in[v], gx, gy, ortho) < 0.0) any_out |= 1u << p;
    }
    if (all_out) return 0;
    for (int v = 0; v < 3; v++) {
        memcpy(out[v].c, in[v], sizeof out[v].c);
        for (int k = 0; k < 3; k++) out[v].b[k] = k == v ? 1.0 : 0.0;
    }
    int n = 3;
    clip_vert tmp[CLIP_MAX_VERTS];
    for (int p = 0; p < PLANES && n > 0; p++) {
        if (!(any_out & (1u << p))) continue;
        n = clip_plane(p, out, n, gx, gy, ortho, tmp);
        memcpy(out, tmp, sizeof(clip_vert) * (size_t)n);
    }
    return n >= 3 ? n : 0;
}
