/*
 * fixed — the snapped image coordinates and the guard band, the one place
 * that xform (projection, outcodes) and setup (records, clipping) take them
 * from.
 *
 * Fixed point: image coordinates with FIXED_ORDER fractional bits, rounded
 * to nearest. Guard-band clipping keeps every snapped vertex within
 * ±GUARD_PIXELS, so |X|, |Y| ≤ 2^15 · 2^8 = 2^23, edge deltas ≤ 2^24, and
 * every edge function or scanline numerator — a sum of two products of
 * deltas — stays below 2^49: exact in int64. Images up to 16384 × 16384
 * fit inside the band with room on every side (≥ 16384 pixels).
 */
#ifndef ILLUM_FIXED_H
#define ILLUM_FIXED_H

#define FIXED_ORDER 8
#define FIXED_ONE (1 << FIXED_ORDER)
#define FIXED_HALF (FIXED_ONE / 2)
#define GUARD_PIXELS 32768

/* The guard band in NDC for an image size: x_img = (x_ndc + 1) · W / 2
 * stays within ±(GUARD_PIXELS − 1) when |x_ndc| ≤ 2 (GUARD_PIXELS − 1) / W
 * − 1; likewise y. */
static inline void fixed_guard_band(int width, int height, double *gx, double *gy) {
    *gx = 2.0 * (GUARD_PIXELS - 1) / width - 1.0;
    *gy = 2.0 * (GUARD_PIXELS - 1) / height - 1.0;
}

#endif
