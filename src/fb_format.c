/*
 * fb_format — display pixel formats (see fb_format.h): illum_image_convert.
 *
 * Why RGB565 carries sRGB codes too: a 565 framebuffer feeds a panel the
 * way an 8-bit one does, and the panel's response is close to the sRGB
 * curve, so linear codes would look dark; worse, in 5 linear bits the
 * first step above black is 1/31 ≈ 0.032 of white, sRGB code 50 of 255,
 * and every shadow collapses onto one or two codes. With the sRGB curve
 * the first step is at 0.0025 linear and the steps are perceptually even.
 * The 5- and 6-bit codes round the sRGB value itself, not the 8-bit code.
 */
#include "fb_format.h"
#include "image.h"

#include <assert.h>
#include <math.h>
#include <string.h>

/* ---- sRGB code tables ---------------------------------------------------- */

double fb_srgb_decode(double s) {
    if (!(s > 0.0)) return 0.0;
    if (s >= 1.0) return 1.0;
    return s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4);
}

/* The neighbouring doubles of a positive finite double (positive doubles
 * order as their bits). */
static double next_up(double d) {
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    u++;
    memcpy(&d, &u, sizeof d);
    return d;
}

static double next_down(double d) {
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    u--;
    memcpy(&d, &u, sizeof d);
    return d;
}

void fb_srgb_thresholds(int bits, double *t) {
    unsigned n = 1u << bits, top = n - 1;
    t[0] = 0.0;
    for (unsigned k = 1; k < n; k++) {
        double v = fb_srgb_decode(((double)k - 0.5) / top);
        if (bits == 8) {
            /* v is within a few doubles of the point where the 8-bit code
             * turns k (both curves are monotonic, and code(1) = 255 ≥ k
             * stops the first loop; code(0) = 0 < k the second). */
            while (image_linear_to_srgb8(v) < k) v = next_up(v);
            while (image_linear_to_srgb8(next_down(v)) >= k) v = next_down(v);
        }
        t[k] = v;
    }
}

void fb_srgb_levels(int bits, double *level) {
    unsigned n = 1u << bits, top = n - 1;
    for (unsigned k = 0; k < n; k++) level[k] = fb_srgb_decode((double)k / top);
}

/* ---- Formats -------------------------------------------------------------- */

size_t illum_pixel_format_size(illum_pixel_format format) {
    switch (format) {
    case ILLUM_PIXEL_FORMAT_DEFAULT:
    case ILLUM_PIXEL_FORMAT_RGBA32F: return 16;
    case ILLUM_PIXEL_FORMAT_RGBA16F: return 8;
    case ILLUM_PIXEL_FORMAT_RGBA8_SRGB: return 4;
    case ILLUM_PIXEL_FORMAT_RGB565: return 2;
    default: return 0;
    }
}

/* Coverage as an 8-bit code: round(A · 255) with A clamped to [0, 1], NaN
 * 0. A · 255 + 0.5 is exact in double (a float times 255 needs 32 bits),
 * so floor rounds once, halves up. */
static uint8_t alpha8(float a) {
    if (!(a > 0.0f)) return 0;
    if (a >= 1.0f) return 255;
    return (uint8_t)floor((double)a * 255.0 + 0.5);
}

/* What one call converts with: the exposure and the code tables of the
 * format (built only for the integer formats; levels when dithering,
 * rounding thresholds otherwise). */
typedef struct convert_ctx {
    image_exposure ex;
    bool dither;
    union {
        double t8[256]; /* RGBA8 */
        struct {
            double t5[32]; /* RGB565: red and blue */
            double t6[64]; /* RGB565: green */
        };
    };
} convert_ctx;

static void row_rgba32f(const float *src, int width, const convert_ctx *c, unsigned char *out) {
    for (int x = 0; x < width; x++, src += 4, out += 16) {
        float px[4];
        for (int k = 0; k < 3; k++) px[k] = (float)image_expose(src[k], &c->ex);
        px[3] = src[3];
        memcpy(out, px, sizeof px);
    }
}

static void row_rgba16f(const float *src, int width, const convert_ctx *c, unsigned char *out) {
    for (int x = 0; x < width; x++, src += 4, out += 8) {
        uint16_t px[4];
        for (int k = 0; k < 3; k++) px[k] = image_double_to_half(image_expose(src[k], &c->ex));
        px[3] = image_float_to_half(src[3]);
        memcpy(out, px, sizeof px);
    }
}

static void row_rgba8(const float *src, int width, int y, const convert_ctx *c,
                      unsigned char *out) {
    for (int x = 0; x < width; x++, src += 4, out += 4) {
        unsigned m = c->dither ? fb_bayer8((unsigned)x, (unsigned)y) : 0;
        for (int k = 0; k < 3; k++)
            out[k] = (uint8_t)fb_code(image_expose(src[k], &c->ex), c->t8, 256, c->dither, m);
        out[3] = alpha8(src[3]);
    }
}

static void row_rgb565(const float *src, int width, int y, const convert_ctx *c,
                       unsigned char *out) {
    for (int x = 0; x < width; x++, src += 4, out += 2) {
        unsigned m = c->dither ? fb_bayer8((unsigned)x, (unsigned)y) : 0;
        unsigned r = fb_code(image_expose(src[0], &c->ex), c->t5, 32, c->dither, m);
        unsigned g = fb_code(image_expose(src[1], &c->ex), c->t6, 64, c->dither, m);
        unsigned b = fb_code(image_expose(src[2], &c->ex), c->t5, 32, c->dither, m);
        uint16_t px = (uint16_t)(r << 11 | g << 5 | b);
        memcpy(out, &px, sizeof px);
    }
}

illum_result illum_image_convert(const illum_image *image, int y0, int y1,
                                 illum_pixel_format format,
                                 const struct illum_output_options *options, bool dither,
                                 void *dst, size_t stride) {
    assert(image && dst); /* options may be NULL */
    const illum_logger *logger = options ? &options->logger : NULL;
    if (!image->rgba) {
        illum_log(logger, ILLUM_LOG_ERROR, "image convert: image->rgba is NULL (no pixels)");
        return ILLUM_INVALID_ARGUMENT;
    }
    /* The writers' limit: every pixel index fits size_t with room to spare. */
    if (image->width <= 0 || image->height <= 0 || image->width > (1 << 24) ||
        image->height > (1 << 24) ||
        (size_t)image->width > SIZE_MAX / 16 / (size_t)image->height) {
        illum_log(logger, ILLUM_LOG_ERROR, "image convert: image size %d x %d out of range",
                  image->width, image->height);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (y0 < 0 || y1 > image->height || y0 > y1) {
        illum_log(logger, ILLUM_LOG_ERROR,
                  "image convert: rows [%d, %d) are not within the image's %d rows", y0, y1,
                  image->height);
        return ILLUM_INVALID_ARGUMENT;
    }
    size_t bpp = illum_pixel_format_size(format);
    if (bpp == 0) {
        illum_log(logger, ILLUM_LOG_ERROR, "image convert: unknown pixel format %d",
                  (int)format);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (options && !isfinite(options->exposure)) {
        illum_log(logger, ILLUM_LOG_ERROR, "image convert: exposure %g is not finite",
                  (double)options->exposure);
        return ILLUM_INVALID_ARGUMENT;
    }
    size_t row_bytes = (size_t)image->width * bpp, rows = (size_t)(y1 - y0);
    if (stride < row_bytes) {
        illum_log(logger, ILLUM_LOG_ERROR,
                  "image convert: stride %zu is less than a row (%d pixels x %zu bytes)",
                  stride, image->width, bpp);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (rows > 1 && rows - 1 > (SIZE_MAX - row_bytes) / stride) {
        illum_log(logger, ILLUM_LOG_ERROR, "image convert: %zu rows of stride %zu overflow",
                  rows, stride);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (rows == 0) return ILLUM_OK;

    convert_ctx c;
    image_exposure_init(options ? options->exposure : 0.0f, options && options->clamp, &c.ex);
    c.dither = dither && (format == ILLUM_PIXEL_FORMAT_RGBA8_SRGB ||
                          format == ILLUM_PIXEL_FORMAT_RGB565);
    if (format == ILLUM_PIXEL_FORMAT_RGBA8_SRGB) {
        if (c.dither) fb_srgb_levels(8, c.t8);
        else fb_srgb_thresholds(8, c.t8);
    } else if (format == ILLUM_PIXEL_FORMAT_RGB565) {
        if (c.dither) {
            fb_srgb_levels(5, c.t5);
            fb_srgb_levels(6, c.t6);
        } else {
            fb_srgb_thresholds(5, c.t5);
            fb_srgb_thresholds(6, c.t6);
        }
    }

    for (int y = y0; y < y1; y++) {
        unsigned char *out = (unsigned char *)dst + (size_t)(y - y0) * stride;
        const float *src = image->rgba + (size_t)4 * (size_t)image->width * (size_t)y;
        switch (format) {
        case ILLUM_PIXEL_FORMAT_RGBA16F: row_rgba16f(src, image->width, &c, out); break;
        case ILLUM_PIXEL_FORMAT_RGBA8_SRGB: row_rgba8(src, image->width, y, &c, out); break;
        case ILLUM_PIXEL_FORMAT_RGB565: row_rgb565(src, image->width, y, &c, out); break;
        default: row_rgba32f(src, image->width, &c, out); break;
        }
    }
    return ILLUM_OK;
}
