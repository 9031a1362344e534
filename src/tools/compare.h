/*
 * compare — image error of one image against another (issue 6; SHADING.md
 * §8 "image error"): what `illum compare`, `illum modes` and the
 * bench-error script report.
 *
 * in:  two illum_image of the same size (linear RGBA float, A = coverage)
 * out: maximum and RMS absolute error and PSNR per channel (R, G, B), for
 *      the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B and for R, G, B
 *      together, over the pixels covered (A > 0) in either image; the same
 *      for RGB over the pixels covered in both; the count of pixels
 *      covered in one image only; a per-pixel error map; the heatmap PNG.
 *
 * Conventions: an uncovered pixel counts with its RGB as stored (0, the
 * background), so a silhouette that moves shows up as error. The error
 * of a value pair is 0 when the two are equal (also +inf against +inf),
 * +inf when they differ and one is NaN or infinite, |a − b| in double
 * otherwise. PSNR = 10 log10(peak² / MSE) with peak 1 (linear white at EV
 * 0), +inf for MSE 0; an image with nothing covered has max = RMS = 0.
 */
#ifndef ILLUM_COMPARE_H
#define ILLUM_COMPARE_H

#include "common.h"

enum { COMPARE_R, COMPARE_G, COMPARE_B, COMPARE_Y, COMPARE_CHANNELS };

typedef struct compare_stats {
    double max, rms, psnr;
} compare_stats;

typedef struct compare_result {
    int width, height;
    uint64_t covered_a, covered_b; /* A > 0 in each image */
    uint64_t covered;              /* in either: the pixels the figures are over */
    uint64_t both;                 /* in both */
    uint64_t mismatch;             /* in one only (covered − both) */
    compare_stats channel[COMPARE_CHANNELS];
    compare_stats rgb;      /* max over R, G, B; RMS over the 3 · covered values */
    compare_stats rgb_both; /* the same over the pixels covered in both */
    int max_x, max_y;       /* first pixel (row-major) where rgb.max is reached; −1 if none */
} compare_result;

/* ILLUM_INVALID_ARGUMENT for an empty image (no pixels, a size < 1) or
 * sizes that differ. The tools follow illum.h's rule: a pointer argument
 * not said to take NULL is asserted. */
illum_result compare_images(const illum_image *a, const illum_image *b, compare_result *out);

/* 10 log10(1 / mse); +inf for mse 0. */
double compare_psnr(double mse);

/* err[y · width + x] = max over RGB of the error where both images cover
 * the pixel, SHEET_ERR_MISMATCH (−1) where one does, SHEET_ERR_EMPTY (−2)
 * where neither does. err holds width · height floats. Sizes as above. */
illum_result compare_error_map(const illum_image *a, const illum_image *b, float *err);

/* A pixel of the comparison, for listing the worst ones. */
typedef struct compare_pixel {
    int x, y;
    double error;  /* max over RGB */
    float a[4], b[4]; /* the two RGBA values */
} compare_pixel;

/* The n pixels (covered in either image) of largest error, largest first,
 * ties in row-major order, into out[0 … returned count − 1] (out may be
 * NULL when n is 0); *above (may be NULL) the count of pixels whose error exceeds threshold and
 * *above_mismatch how many of those are covered in one image only.
 * Returns 0 for images of different sizes. */
size_t compare_worst(const illum_image *a, const illum_image *b, size_t n, double threshold,
                     compare_pixel *out, uint64_t *above, uint64_t *above_mismatch);

/* The heatmap PNG: the error map on a log2 colour scale ending at the
 * power of 2 at or above the largest error (12 stops), the figures as a
 * title line, the legend below. Written to a temporary file and renamed.
 * ILLUM_INVALID_ARGUMENT, ILLUM_OUT_OF_MEMORY, ILLUM_IO_ERROR (logged). */
illum_result compare_write_heatmap(const illum_image *a, const illum_image *b,
                                   const compare_result *res, const char *path,
                                   const illum_logger *logger);

/* Stops (powers of 2) of the heatmap scale. */
#define COMPARE_HEATMAP_STOPS 12

#endif
