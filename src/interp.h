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

/* λ from the edge functions at the pixel (exact: however they were got). */
static inline void interp_weights(const int64_t e[3], const float inv_w[3], float l[3]) {
    float w[3];
    for (int i = 0; i < 3; i++) w[i] = (float)e[i] * inv_w[i];
    float inv = 1.0f / (w[0] + w[1] + w[2]);
    for (int i = 0; i < 3; i++) l[i] = w[i] * inv;
}

static inline void interp_weights_d(const int64_t e[3], const float inv_w[3], double l[3]) {
    double w[3];
    for (int i = 0; i < 3; i++) w[i] = (double)e[i] * inv_w[i];
    double sum = w[0] + w[1] + w[2];
    for (int i = 0; i < 3; i++) l[i] = w[i] / sum;
}

/* Colours: Σ λ_i · c_i over the weights > 0 only, so that a colour that
 * overflowed to +inf at one vertex stays +inf where it weighs, and 0 · inf
 * (a pixel on the opposite edge) makes no NaN. */
static inline void interp_colour(const float l[3], const float c[3][3], float out[3]) {
    for (int k = 0; k < 3; k++) {
        float sum = 0.0f;
        for (int i = 0; i < 3; i++)
            if (l[i] > 0.0f) sum += l[i] * c[i][k];
        out[k] = sum;
    }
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
    for (int c = 0; c < 3; c++) out[c] = l[0] * a[0][c] + l[1] * a[1][c] + l[2] * a[2][c];
}

static inline void interp3_d(const double l[3], const float a[3][3], double out[3]) {
    for (int c = 0; c < 3; c++) out[c] = l[0] * a[0][c] + l[1] * a[1][c] + l[2] * a[2][c];
}

#endif
