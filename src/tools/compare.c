/*
 * compare — error metrics between two images and the heatmap (compare.h).
 * One pass in double over the pixels; sums of squares in double (2^31
 * pixels × 3 values of at most ~2^128 each stay finite or go to +inf,
 * which is then the honest answer).
 */
#include "compare.h"
#include "image.h"
#include "sheet.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static bool covered(const float *px) {
    return px[3] > 0.0f; /* NaN is not covered */
}

static double err(float a, float b) {
    if (a == b) return 0.0;
    if (!isfinite(a) || !isfinite(b)) return INFINITY;
    return fabs((double)a - (double)b);
}

static double errd(double a, double b) {
    if (a == b) return 0.0;
    if (!isfinite(a) || !isfinite(b)) return INFINITY;
    return fabs(a - b);
}

static bool same_size(const illum_image *a, const illum_image *b) {
    return a->rgba && b->rgba && a->width > 0 && a->height > 0 &&
           a->width == b->width && a->height == b->height;
}

double compare_psnr(double mse) {
    return mse > 0.0 ? -10.0 * log10(mse) : INFINITY;
}

static void finish(compare_stats *s, double sum2, uint64_t n) {
    double mse = n ? sum2 / (double)n : 0.0;
    s->rms = sqrt(mse);
    s->psnr = compare_psnr(mse);
}

illum_result compare_images(const illum_image *a, const illum_image *b, compare_result *out) {
    assert(a && b && out);
    *out = (compare_result){.max_x = -1, .max_y = -1};
    if (!same_size(a, b)) return ILLUM_INVALID_ARGUMENT;
    out->width = a->width, out->height = a->height;
    double sum2[COMPARE_CHANNELS] = {0}, sum2_rgb = 0.0, sum2_both = 0.0;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < a->width; x++) {
            size_t i = 4 * ((size_t)y * (size_t)a->width + (size_t)x);
            const float *pa = a->rgba + i, *pb = b->rgba + i;
            bool ca = covered(pa), cb = covered(pb);
            out->covered_a += ca, out->covered_b += cb;
            if (!ca && !cb) continue;
            out->covered++;
            double e[COMPARE_CHANNELS], emax = 0.0;
            for (int c = 0; c < 3; c++) {
                e[c] = err(pa[c], pb[c]);
                if (!(e[c] <= emax)) emax = e[c];
            }
            e[COMPARE_Y] = errd(image_luminance(pa), image_luminance(pb));
            if (isnan(e[COMPARE_Y])) e[COMPARE_Y] = INFINITY;
            for (int c = 0; c < COMPARE_CHANNELS; c++) {
                if (e[c] > out->channel[c].max) out->channel[c].max = e[c];
                sum2[c] += e[c] * e[c];
            }
            double e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
            sum2_rgb += e2;
            if (emax > out->rgb.max || (out->max_x < 0 && emax >= out->rgb.max)) {
                out->rgb.max = emax;
                out->max_x = x, out->max_y = y;
            }
            if (ca && cb) {
                out->both++;
                sum2_both += e2;
                if (emax > out->rgb_both.max) out->rgb_both.max = emax;
            }
        }
    out->mismatch = out->covered - out->both;
    for (int c = 0; c < COMPARE_CHANNELS; c++) finish(&out->channel[c], sum2[c], out->covered);
    finish(&out->rgb, sum2_rgb, 3 * out->covered);
    finish(&out->rgb_both, sum2_both, 3 * out->both);
    return ILLUM_OK;
}

illum_result compare_error_map(const illum_image *a, const illum_image *b, float *map) {
    assert(a && b && map);
    if (!same_size(a, b)) return ILLUM_INVALID_ARGUMENT;
    size_t n = (size_t)a->width * (size_t)a->height;
    for (size_t i = 0; i < n; i++) {
        const float *pa = a->rgba + 4 * i, *pb = b->rgba + 4 * i;
        bool ca = covered(pa), cb = covered(pb);
        if (ca != cb) {
            map[i] = SHEET_ERR_MISMATCH;
        } else if (!ca) {
            map[i] = SHEET_ERR_EMPTY;
        } else {
            double m = 0.0;
            for (int c = 0; c < 3; c++) {
                double e = err(pa[c], pb[c]);
                if (!(e <= m)) m = e;
            }
            map[i] = (float)m; /* +inf stays +inf: the top of the ramp */
        }
    }
    return ILLUM_OK;
}

size_t compare_worst(const illum_image *a, const illum_image *b, size_t n, double threshold,
                     compare_pixel *out, uint64_t *above, uint64_t *above_mismatch) {
    assert(a && b && (out || !n)); /* above and above_mismatch may be NULL */
    uint64_t count = 0, count_mismatch = 0;
    size_t kept = 0;
    if (!same_size(a, b)) n = 0;
    size_t pixels = same_size(a, b) ? (size_t)a->width * (size_t)a->height : 0;
    for (size_t i = 0; i < pixels; i++) {
        const float *pa = a->rgba + 4 * i, *pb = b->rgba + 4 * i;
        bool ca = covered(pa), cb = covered(pb);
        if (!ca && !cb) continue;
        double e = 0.0;
        for (int c = 0; c < 3; c++) {
            double d = err(pa[c], pb[c]);
            if (!(d <= e)) e = d;
        }
        if (e > threshold) count++, count_mismatch += ca != cb;
        if (n == 0 || (kept == n && !(e > out[n - 1].error))) continue;
        /* insertion into the sorted list; an equal error stays behind the earlier pixel */
        size_t k = kept < n ? kept++ : n - 1;
        while (k > 0 && e > out[k - 1].error) {
            out[k] = out[k - 1];
            k--;
        }
        out[k] = (compare_pixel){.x = (int)(i % (size_t)a->width), .y = (int)(i / (size_t)a->width),
                                 .error = e};
        memcpy(out[k].a, pa, sizeof out[k].a);
        memcpy(out[k].b, pb, sizeof out[k].b);
    }
    if (above) *above = count;
    if (above_mismatch) *above_mismatch = count_mismatch;
    return kept;
}

illum_result compare_write_heatmap(const illum_image *a, const illum_image *b,
                                   const compare_result *res, const char *path,
                                   const illum_logger *logger) {
    assert(a && b && res && path); /* logger may be NULL */
    if (!same_size(a, b) || !*path) return ILLUM_INVALID_ARGUMENT;
    int w = a->width, h = a->height;
    int scale = w >= 1280 ? 2 : 1;
    int m = 4 * scale, line = SHEET_LINE * scale;
    int legend_h = sheet_legend_height(scale);
    int min_w = sheet_text_width("2^-20", scale) * 12 + 2 * m; /* the legend's labels */
    int cw = w + 2 * m < min_w ? min_w : w + 2 * m;
    int ch = m + line + m + h + m + legend_h + m;
    float *map = malloc(sizeof(float) * (size_t)w * (size_t)h);
    sheet_canvas c = {0};
    static const uint8_t bg[3] = {24, 24, 24}, ink[3] = {235, 235, 235};
    illum_result r = map ? sheet_canvas_init(&c, cw, ch, bg) : ILLUM_OUT_OF_MEMORY;
    if (r == ILLUM_INVALID_ARGUMENT)
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: heatmap too large", path);
    else if (r != ILLUM_OK)
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
    if (r == ILLUM_OK) {
        compare_error_map(a, b, map);
        sheet_scale s;
        sheet_scale_for(res->rgb_both.max, COMPARE_HEATMAP_STOPS, &s);
        char title[256];
        snprintf(title, sizeof title,
                 "max %.3g  rms %.3g  psnr %.2f dB  (both covered: max %.3g)  coverage mismatch %llu px",
                 res->rgb.max, res->rgb.rms, res->rgb.psnr, res->rgb_both.max,
                 (unsigned long long)res->mismatch);
        sheet_text(&c, m, m, scale, title, ink);
        sheet_blit_errors(&c, m, m + line + m, w, h, map, &s);
        sheet_legend(&c, (sheet_rect){m, m + line + m + h + m, cw - 2 * m, legend_h}, &s, scale);
        r = sheet_write_png(&c, path, logger);
    }
    sheet_canvas_free(&c);
    free(map);
    return r;
}
