/*
 * clip — Sutherland–Hodgman against the planes of clip.h, in double.
 */
#include "clip.h"

#include <string.h>

enum { NEAR, FAR, LEFT, RIGHT, BOTTOM, TOP, PLANES };

/* Signed distance of a clip-space point to plane p (inside ≥ 0). */
static double dist(int p, const double c[4], double gx, double gy) {
    switch (p) {
    case NEAR: return c[3] - c[2];
    case FAR: return c[2];
    case LEFT: return c[0] + gx * c[3];
    case RIGHT: return gx * c[3] - c[0];
    case BOTTOM: return c[1] + gy * c[3];
    default: return gy * c[3] - c[1];
    }
}

static clip_vert lerp(const clip_vert *in, const clip_vert *out, double d_in, double d_out) {
    double t = d_in / (d_in - d_out);
    clip_vert r;
    for (int k = 0; k < 4; k++) r.c[k] = in->c[k] + t * (out->c[k] - in->c[k]);
    for (int k = 0; k < 3; k++) r.b[k] = in->b[k] + t * (out->b[k] - in->b[k]);
    return r;
}

static int clip_plane(int p, const clip_vert *in, int n, double gx, double gy, clip_vert *out) {
    int m = 0;
    for (int i = 0; i < n; i++) {
        const clip_vert *a = &in[i], *b = &in[(i + 1) % n];
        double da = dist(p, a->c, gx, gy), db = dist(p, b->c, gx, gy);
        if (da >= 0.0) out[m++] = *a;
        if ((da >= 0.0) != (db >= 0.0))
            out[m++] = da >= 0.0 ? lerp(a, b, da, db) : lerp(b, a, db, da);
    }
    return m;
}

int clip_triangle(double in[3][4], double gx, double gy, clip_vert out[CLIP_MAX_VERTS]) {
    unsigned all_out = (1u << PLANES) - 1, any_out = 0;
    for (int v = 0; v < 3; v++) {
        unsigned code = 0;
        /* Trivial rejection against the frustum itself (guard 1); clipping
         * only against the guard band. */
        for (int p = 0; p < PLANES; p++)
            if (dist(p, in[v], 1.0, 1.0) < 0.0) code |= 1u << p;
        all_out &= code;
        for (int p = 0; p < PLANES; p++)
            if (dist(p, in[v], gx, gy) < 0.0) any_out |= 1u << p;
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
        n = clip_plane(p, out, n, gx, gy, tmp);
        memcpy(out, tmp, sizeof(clip_vert) * (size_t)n);
    }
    return n >= 3 ? n : 0;
}
