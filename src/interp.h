/*
 * interp — perspective-correct interpolation at a pixel centre.
 *
 * The screen-space weight of vertex i is its edge function E_i (the
 * doubled signed area of the sub-triangle opposite it), exact in int64 at
 * the fixed-point centre; the perspective-correct weight is
 * λ_i = (E_i / w_i) / Σ_j (E_j / w_j). The three E_i have the sign of the
 * triangle's area, so the ratios are ≥ 0 inside.
 */
#ifndef ILLUM_INTERP_H
#define ILLUM_INTERP_H

#include "setup.h"

static inline void interp_edges(const tri *t, int px, int py, int64_t e[3]) {
    int64_t X = (int64_t)px * FIXED_ONE + FIXED_HALF, Y = (int64_t)py * FIXED_ONE + FIXED_HALF;
    int64_t x0 = t->x[0], y0 = t->y[0], x1 = t->x[1], y1 = t->y[1], x2 = t->x[2], y2 = t->y[2];
    e[0] = (x2 - x1) * (Y - y1) - (y2 - y1) * (X - x1); /* opposite v0 */
    e[1] = (x0 - x2) * (Y - y2) - (y0 - y2) * (X - x2); /* opposite v1 */
    e[2] = (x1 - x0) * (Y - y0) - (y1 - y0) * (X - x0); /* opposite v2 */
}

/* The edge functions' steps from one pixel to the next in x. */
static inline void interp_edge_steps(const tri *t, int64_t de[3]) {
    de[0] = -((int64_t)t->y[2] - t->y[1]) * FIXED_ONE;
    de[1] = -((int64_t)t->y[0] - t->y[2]) * FIXED_ONE;
    de[2] = -((int64_t)t->y[1] - t->y[0]) * FIXED_ONE;
}

/* λ from the edge functions at the pixel (exact: however they were got).
 * Written out, not looped: GCC at -O2 keeps the 3-element loops in memory
 * and stalls on the store-to-load forwarding of w[] (measured: 70 cycles a
 * pixel in Gouraud's resolve). */
static inline void interp_weights(const int64_t e[3], const float inv_w[3], float l[3]) {
    float w0 = (float)e[0] * inv_w[0], w1 = (float)e[1] * inv_w[1], w2 = (float)e[2] * inv_w[2];
    float inv = 1.0f / (w0 + w1 + w2);
    l[0] = w0 * inv, l[1] = w1 * inv, l[2] = w2 * inv;
}

static inline void interp_weights_d(const int64_t e[3], const float inv_w[3], double l[3]) {
    double w0 = (double)e[0] * inv_w[0], w1 = (double)e[1] * inv_w[1], w2 = (double)e[2] * inv_w[2];
    double sum = w0 + w1 + w2;
    l[0] = w0 / sum, l[1] = w1 / sum, l[2] = w2 / sum;
}

/* Colours: Σ λ_i · c_i over the weights > 0 only, so that a colour that
 * overflowed to +inf at one vertex stays +inf where it weighs, and 0 · inf
 * (a pixel on the opposite edge) makes no NaN. */
static inline void interp_colour(const float l[3], const float c[3][3], float out[3]) {
    const float l0 = l[0], l1 = l[1], l2 = l[2];
    for (int k = 0; k < 3; k++)
        out[k] = (l0 > 0.0f ? l0 * c[0][k] : 0.0f) + (l1 > 0.0f ? l1 * c[1][k] : 0.0f) +
                 (l2 > 0.0f ? l2 * c[2][k] : 0.0f);
}

static inline void interp_colour_d(const double l[3], const float c[3][3], double out[3]) {
    for (int k = 0; k < 3; k++) {
        double sum = 0.0;
        for (int i = 0; i < 3; i++)
            if (l[i] > 0.0) sum += l[i] * c[i][k];
        out[k] = sum;
    }
}

/* Σ λ_i · a[i][c] for a per-vertex 3-vector. */
static inline void interp3(const float l[3], const float a[3][3], float out[3]) {
    const float l0 = l[0], l1 = l[1], l2 = l[2];
    out[0] = l0 * a[0][0] + l1 * a[1][0] + l2 * a[2][0];
    out[1] = l0 * a[0][1] + l1 * a[1][1] + l2 * a[2][1];
    out[2] = l0 * a[0][2] + l1 * a[1][2] + l2 * a[2][2];
}

static inline void interp3_d(const double l[3], const float a[3][3], double out[3]) {
    for (int c = 0; c < 3; c++) out[c] = l[0] * a[0][c] + l[1] * a[1][c] + l[2] * a[2][c];
}

#endif
