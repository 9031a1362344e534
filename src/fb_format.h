/*
 * fb_format — display pixel formats (issue 8): rows of an illum_image
 * written into the caller's buffer as RGBA32F, RGBA16F, RGBA8 sRGB or
 * RGB565, with an optional ordered dither for the 8- and 5/6-bit codes.
 * Stage: framebuffer → display; part of the embedded core.
 *
 * in:  illum_image (linear RGBA float, row 0 at the top), rows [y0, y1),
 *      illum_output_options (exposure, clamp)
 * out: the caller's rows, `stride` bytes apart, nothing else touched
 *
 * Invariants: SHADING.md §7 order — RGB × 2^EV, then the clamp if asked,
 * then one rounding to the format (image.h does each step; this file only
 * chooses the codes). A is never exposed. The dither threshold of a pixel
 * depends on its absolute (x, y) only, so bands converted separately
 * tile into the image that one call over all rows gives. No allocation,
 * no global state: the code tables live on the stack of each call
 * (2 KiB), so calls on different threads never interfere.
 */
#ifndef ILLUM_FB_FORMAT_H
#define ILLUM_FB_FORMAT_H

#include "common.h"

#include <stdint.h>

/* ---- sRGB code tables (exported for the tests) -------------------------- */

/* Rounding thresholds of the b-bit sRGB code (b = 5, 6 or 8), n = 2^b
 * entries: t[0] = 0 and t[k] the smallest linear value whose code is ≥ k,
 * so the code of v is the number of k ≥ 1 with t[k] ≤ v.
 *
 * 8 bits: exactly the codes of image_linear_to_srgb8 (the PNG preview's):
 * each threshold starts from the inverse curve at (k − ½)/255 and moves by
 * single doubles until image_linear_to_srgb8 changes there — the table of
 * image_srgb8_table_init at about 3 instead of 62 evaluations a code.
 * 5 and 6 bits: t[k] = inverse sRGB of (k − ½)/(2^b − 1) in double, i.e. the
 * sRGB value rounded to nearest in b bits (not the 8-bit code truncated,
 * which would round twice). */
void fb_srgb_thresholds(int bits, double *t);

/* The linear value of each b-bit code: level[k] = inverse sRGB of
 * k/(2^b − 1); level[0] = 0 and level[2^b − 1] = 1 exactly. */
void fb_srgb_levels(int bits, double *level);

/* The inverse sRGB transfer function of IEC 61966-2-1 (code value s in
 * [0, 1] → linear), in double. */
double fb_srgb_decode(double s);

/* ---- Ordered dither ------------------------------------------------------ */

/* The 8 × 8 Bayer index of pixel (x, y): a permutation of 0 … 63 over every
 * aligned 8 × 8 block, built by bit interleaving (M(x, y) = reverse of the
 * bits of interleave(x ⊕ y, y)), so each 2^k × 2^k sub-block spreads its
 * indices evenly. Absolute coordinates: only x mod 8 and y mod 8 count. */
static inline unsigned fb_bayer8(unsigned x, unsigned y) {
    unsigned m = 0;
    for (unsigned b = 0; b < 3; b++)
        m |= ((((x ^ y) >> b) & 1u) << 1 | ((y >> b) & 1u)) << (2u * (2u - b));
    return m;
}

/* One b-bit code of an exposed linear value v.
 *
 * Without dither: the sRGB value rounded to nearest (the thresholds t).
 * With dither (levels table, Bayer index m): v lies between the linear
 * values of two neighbouring codes k and k + 1, at the fraction
 * f = (v − level[k]) / (level[k+1] − level[k]); the pixel gets k + 1 when
 * f > (m + ½)/64. Over any 8 × 8 block of a flat field the mean emitted
 * light is then v to within 1/128 of a code step, and the mean code is the
 * exact sRGB value to within the chord error of the curve over one step
 * (below 0.06 of a step at 5 bits, 0.01 at 8). Codes exactly on a level,
 * black and white among them, come out undithered.
 *
 * NaN and v ≤ 0 give 0; v ≥ 1 gives 2^b − 1. */
static inline unsigned fb_code(double v, const double *table, unsigned n, bool dither,
                               unsigned m) {
    if (!(v > 0.0)) return 0;
    if (v >= 1.0) return n - 1;
    unsigned k = 0;
    for (unsigned step = n / 2; step; step >>= 1)
        if (table[k + step] <= v) k += step;
    if (!dither) return k;
    /* table = levels: level[k] ≤ v < level[k + 1] (v < 1 = level[n − 1]);
     * f · 64 > m + ½ without the division (the step is positive). */
    return k + ((v - table[k]) * 64.0 > ((double)m + 0.5) * (table[k + 1] - table[k]));
}

#endif
