/*
 * fb_format — display pixel formats (illum_image_convert): argument errors
 * first, then known values per format against the definitions of
 * SHADING.md §7 and IEC 61966-2-1 (evaluated here independently, in
 * double), the stride contract (padding untouched, any alignment), bands,
 * and the ordered dither: deterministic, mean-preserving over flat fields,
 * band-split equal to one call over the image.
 *
 * Needs only the embedded core (libillum-core.a): `make test-core-aarch64`
 * runs it under qemu as well.
 */
#include "fb_format.h"
#include "image.h"
#include "support.h" /* support_rand only (inline: no support.c in the core build) */

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

/* ---- Helpers -------------------------------------------------------------- */

/* The sRGB curve of IEC 61966-2-1, written out here so that the tests do
 * not check the library against itself. */
static double srgb_encode(double v) {
    if (!(v > 0.0)) return 0.0;
    if (v >= 1.0) return 1.0;
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

static double srgb_decode(double s) {
    return s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4);
}

static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static double urand(void) { return support_rand(&rng_state); }

typedef struct test_image {
    illum_image img;
    float *px;
} test_image;

static test_image image_new(int w, int h) {
    test_image t;
    t.px = calloc((size_t)w * (size_t)h * 4, sizeof(float));
    assert_non_null(t.px);
    t.img = (illum_image){.width = w, .height = h, .rgba = t.px};
    return t;
}

static void set_px(test_image *t, int x, int y, float r, float g, float b, float a) {
    float *p = t->px + 4 * ((size_t)y * (size_t)t->img.width + (size_t)x);
    p[0] = r, p[1] = g, p[2] = b, p[3] = a;
}

static uint16_t u16_at(const unsigned char *p) {
    uint16_t v;
    memcpy(&v, p, sizeof v);
    return v;
}

static float f32_at(const unsigned char *p) {
    float v;
    memcpy(&v, p, sizeof v);
    return v;
}

static int logged;
static void count_log(void *user, illum_log_level level, const char *msg) {
    (void)user, (void)level;
    assert_non_null(msg);
    assert_true(msg[0] != '\0');
    logged++;
}

/* One pixel, one call: the bytes of (r, g, b, a) in format fmt. */
static void convert1(float r, float g, float b, float a, illum_pixel_format fmt,
                     const illum_output_options *opt, unsigned char out[16]) {
    float px[4] = {r, g, b, a};
    illum_image img = {.width = 1, .height = 1, .rgba = px};
    assert_int_equal(illum_image_convert(&img, 0, 1, fmt, opt, false, out, 16), ILLUM_OK);
}

/* ---- Argument errors -------------------------------------------------------- */

static void errors(void **state) {
    (void)state;
    test_image t = image_new(4, 3);
    unsigned char buf[4 * 3 * 16], ref[sizeof buf];
    memset(buf, 0x5a, sizeof buf);
    memcpy(ref, buf, sizeof buf);
    illum_output_options opt = {.logger = {count_log, NULL}};
    const size_t s = 4 * 16;
    const illum_pixel_format F = ILLUM_PIXEL_FORMAT_RGBA32F;
    logged = 0;

    /* a NULL image or dst is asserted (tests/test_api.c) */
    illum_image bad = t.img;
    bad.rgba = NULL;
    assert_int_equal(illum_image_convert(&bad, 0, 3, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    bad = t.img, bad.width = 0;
    assert_int_equal(illum_image_convert(&bad, 0, 3, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    bad = t.img, bad.height = -1;
    assert_int_equal(illum_image_convert(&bad, 0, 0, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    bad = t.img, bad.width = (1 << 24) + 1;
    assert_int_equal(illum_image_convert(&bad, 0, 1, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    /* rows */
    assert_int_equal(illum_image_convert(&t.img, -1, 2, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_image_convert(&t.img, 0, 4, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_image_convert(&t.img, 2, 1, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    /* format */
    assert_int_equal(illum_image_convert(&t.img, 0, 3, ILLUM_PIXEL_FORMAT_COUNT, &opt, false, buf, s),
                     ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_image_convert(&t.img, 0, 3, (illum_pixel_format)-1, &opt, false, buf, s),
                     ILLUM_INVALID_ARGUMENT);
    /* exposure */
    opt.exposure = NAN;
    assert_int_equal(illum_image_convert(&t.img, 0, 3, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    opt.exposure = INFINITY;
    assert_int_equal(illum_image_convert(&t.img, 0, 3, F, &opt, false, buf, s), ILLUM_INVALID_ARGUMENT);
    opt.exposure = 0;
    /* destination and stride */
    assert_int_equal(illum_image_convert(&t.img, 0, 3, F, &opt, false, buf, s - 1), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_image_convert(&t.img, 0, 3, ILLUM_PIXEL_FORMAT_RGB565, &opt, false, buf, 7),
                     ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_image_convert(&t.img, 0, 3, F, &opt, false, buf, SIZE_MAX / 2),
                     ILLUM_INVALID_ARGUMENT);
    assert_int_equal(logged, 14);
    assert_memory_equal(buf, ref, sizeof buf); /* nothing written on failure */

    /* The boundaries that are fine: no rows, a tight stride, no options. */
    assert_int_equal(illum_image_convert(&t.img, 3, 3, F, NULL, false, buf, s), ILLUM_OK);
    assert_int_equal(illum_image_convert(&t.img, 0, 0, F, NULL, true, buf, s), ILLUM_OK);
    assert_memory_equal(buf, ref, sizeof buf);
    assert_int_equal(illum_image_convert(&t.img, 0, 3, ILLUM_PIXEL_FORMAT_RGB565, NULL, false, buf, 8),
                     ILLUM_OK);
    assert_int_equal(logged, 14);

    assert_int_equal(illum_pixel_format_size(ILLUM_PIXEL_FORMAT_DEFAULT), 16);
    assert_int_equal(illum_pixel_format_size(ILLUM_PIXEL_FORMAT_RGBA32F), 16);
    assert_int_equal(illum_pixel_format_size(ILLUM_PIXEL_FORMAT_RGBA16F), 8);
    assert_int_equal(illum_pixel_format_size(ILLUM_PIXEL_FORMAT_RGBA8_SRGB), 4);
    assert_int_equal(illum_pixel_format_size(ILLUM_PIXEL_FORMAT_RGB565), 2);
    assert_int_equal(illum_pixel_format_size(ILLUM_PIXEL_FORMAT_COUNT), 0);
    free(t.px);
}

/* ---- Known values ------------------------------------------------------------ */

static void rgba32f_values(void **state) {
    (void)state;
    unsigned char o[16];
    /* DEFAULT is RGBA32F; EV 1 doubles RGB, never A. */
    illum_output_options opt = {.exposure = 1.0f};
    convert1(0.25f, 3.0f, -0.5f, 0.5f, ILLUM_PIXEL_FORMAT_DEFAULT, &opt, o);
    assert_true(f32_at(o) == 0.5f && f32_at(o + 4) == 6.0f && f32_at(o + 8) == -1.0f);
    assert_true(f32_at(o + 12) == 0.5f);
    /* the clamp comes after the exposure */
    opt.clamp = true;
    convert1(0.25f, 3.0f, -0.5f, 0.5f, ILLUM_PIXEL_FORMAT_RGBA32F, &opt, o);
    assert_true(f32_at(o) == 0.5f && f32_at(o + 4) == 1.0f && f32_at(o + 8) == 0.0f);
    /* NaN stays NaN, also clamped; +inf clamps to 1 */
    convert1(NAN, INFINITY, 0.0f, 1.0f, ILLUM_PIXEL_FORMAT_RGBA32F, &opt, o);
    assert_true(isnan(f32_at(o)) && f32_at(o + 4) == 1.0f && f32_at(o + 8) == 0.0f);
    /* one rounding: 2^-1 · x is exact; EV −0.5 is not, and must equal the
     * double product rounded to float */
    opt = (illum_output_options){.exposure = -0.5f};
    for (int i = 0; i < 1000; i++) {
        float v = (float)(urand() * 100.0);
        convert1(v, v, v, 1.0f, ILLUM_PIXEL_FORMAT_RGBA32F, &opt, o);
        assert_true(f32_at(o) == (float)((double)v * exp2(-0.5)));
    }
}

static void rgba16f_values(void **state) {
    (void)state;
    unsigned char o[16];
    convert1(1.0f, 0.5f, 65520.0f, 1.0f, ILLUM_PIXEL_FORMAT_RGBA16F, NULL, o);
    assert_int_equal(u16_at(o), 0x3c00);
    assert_int_equal(u16_at(o + 2), 0x3800);
    assert_int_equal(u16_at(o + 4), 0x7c00); /* overflow → +inf */
    assert_int_equal(u16_at(o + 6), 0x3c00);
    /* 65504 is the largest half; 2^-24 the smallest subnormal */
    convert1(65504.0f, 0x1p-24f, -2.0f, 0.25f, ILLUM_PIXEL_FORMAT_RGBA16F, NULL, o);
    assert_int_equal(u16_at(o), 0x7bff);
    assert_int_equal(u16_at(o + 2), 0x0001);
    assert_int_equal(u16_at(o + 4), 0xc000);
    assert_int_equal(u16_at(o + 6), 0x3400);
    /* EV 2 and the clamp: 0.3 · 4 = 1.2 → 1; A 0.25 kept */
    illum_output_options opt = {.exposure = 2.0f, .clamp = true};
    convert1(0.3f, 0.125f, 0.0f, 0.25f, ILLUM_PIXEL_FORMAT_RGBA16F, &opt, o);
    assert_int_equal(u16_at(o), 0x3c00);
    assert_int_equal(u16_at(o + 2), 0x3800);
    assert_int_equal(u16_at(o + 4), 0x0000);
    assert_int_equal(u16_at(o + 6), 0x3400);
    /* rounded once from the exposed double: the same as the EXR path */
    opt = (illum_output_options){.exposure = 0.3f};
    for (int i = 0; i < 1000; i++) {
        float v = (float)(urand() * 10.0);
        convert1(v, 0, 0, 1, ILLUM_PIXEL_FORMAT_RGBA16F, &opt, o);
        assert_int_equal(u16_at(o), image_double_to_half((double)v * exp2((double)0.3f)));
    }
}

static void rgba8_values(void **state) {
    (void)state;
    unsigned char o[16];
    /* linear 0.5 → sRGB 0.7354 → 188; 0.18 → 118; 0.001 → 3 (linear segment) */
    convert1(0.5f, 0.18f, 0.001f, 0.5f, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, NULL, o);
    assert_int_equal(o[0], 188);
    assert_int_equal(o[1], 118);
    assert_int_equal(o[2], 3);
    assert_int_equal(o[3], 128); /* 127.5 rounds up */
    convert1(1.0f, 0.0f, 7.0f, 1.0f, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, NULL, o);
    assert_int_equal(o[0], 255);
    assert_int_equal(o[1], 0);
    assert_int_equal(o[2], 255); /* > 1 saturates, clamp or not */
    assert_int_equal(o[3], 255);
    convert1(NAN, -1.0f, INFINITY, NAN, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, NULL, o);
    assert_int_equal(o[0], 0);
    assert_int_equal(o[1], 0);
    assert_int_equal(o[2], 255);
    assert_int_equal(o[3], 0);
    /* EV −1: 1.0 → 0.5 → 188; A = 0.25 → 64 untouched by the exposure */
    illum_output_options opt = {.exposure = -1.0f};
    convert1(1.0f, 1.0f, 1.0f, 0.25f, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, &opt, o);
    assert_int_equal(o[0], 188);
    assert_int_equal(o[3], 64);

    /* The same codes as the PNG preview (image_linear_to_srgb8), at random
     * values and on either side of every threshold. */
    double t[256];
    fb_srgb_thresholds(8, t);
    image_srgb8_table ref;
    image_srgb8_table_init(&ref);
    for (int k = 0; k < 256; k++) assert_true(t[k] == ref.t[k]);
    test_image img = image_new(256, 3);
    for (int k = 1; k < 256; k++) {
        set_px(&img, k, 0, (float)t[k], (float)nextafter(t[k], 0.0), (float)t[k], 1.0f);
        set_px(&img, k, 1, (float)urand(), (float)urand(), (float)(urand() * 1e-2), 1.0f);
        set_px(&img, k, 2, (float)(urand() * 1e-4), (float)urand(), (float)urand(), 1.0f);
    }
    unsigned char buf[256 * 3 * 4];
    assert_int_equal(illum_image_convert(&img.img, 0, 3, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, NULL,
                                         false, buf, 256 * 4),
                     ILLUM_OK);
    for (int i = 0; i < 256 * 3; i++)
        for (int c = 0; c < 3; c++)
            assert_int_equal(buf[4 * i + c], image_linear_to_srgb8((double)img.px[4 * i + c]));
    free(img.px);
}

static unsigned code_ref(double v, unsigned top) {
    double s = srgb_encode(v) * top;
    return (unsigned)floor(s + 0.5);
}

static void rgb565_values(void **state) {
    (void)state;
    unsigned char o[16];
    convert1(1, 1, 1, 1, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 0xffff);
    convert1(0, 0, 0, 1, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 0x0000);
    convert1(1, 0, 0, 1, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 0xf800);
    convert1(0, 1, 0, 1, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 0x07e0);
    convert1(0, 0, 1, 0, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 0x001f);
    /* grey 0.5: sRGB 0.73536 → 22.80 → 23 of 31, 46.33 → 46 of 63; 0.22:
     * sRGB 0.50643 → 15.70 → 16, 31.90 → 32 */
    convert1(0.5f, 0.5f, 0.5f, 1, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 23u << 11 | 46u << 5 | 23u);
    convert1(0.22f, 0.22f, 0.22f, 1, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 16u << 11 | 32u << 5 | 16u);
    /* rounded once, not through the 8-bit code: linear 0.0013 is sRGB
     * 0.016796, 0.52 of a 5-bit step (→ 1); its 8-bit code 4 would give
     * 4 · 31 / 255 = 0.49 (→ 0) */
    convert1(0.0013f, 0.0013f, 0.0013f, 1, ILLUM_PIXEL_FORMAT_RGB565, NULL, o);
    assert_int_equal(u16_at(o), 1u << 11 | 1u << 5 | 1u);
    assert_int_equal(image_linear_to_srgb8(0.0013), 4);
    /* NaN → 0, +inf → top, EV and the clamp as for the other formats */
    illum_output_options opt = {.exposure = 1.0f, .clamp = true};
    convert1(NAN, INFINITY, 0.25f, 1, ILLUM_PIXEL_FORMAT_RGB565, &opt, o);
    assert_int_equal(u16_at(o), 0u << 11 | 63u << 5 | code_ref(0.5, 31));

    /* Random values against round(sRGB · (2^b − 1)), away from the ties
     * where the inverse curve decides (1e-9 of a step). */
    test_image img = image_new(64, 64);
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 64; x++) {
            double r = urand(), g = urand() * urand(), b = urand() * 1e-2;
            set_px(&img, x, y, (float)r, (float)g, (float)b, 1.0f);
        }
    unsigned char buf[64 * 64 * 2];
    assert_int_equal(illum_image_convert(&img.img, 0, 64, ILLUM_PIXEL_FORMAT_RGB565, NULL, false,
                                         buf, 128),
                     ILLUM_OK);
    int checked = 0;
    for (int i = 0; i < 64 * 64; i++) {
        uint16_t px = u16_at(buf + 2 * i);
        unsigned got[3] = {px >> 11, (px >> 5) & 63u, px & 31u}, top[3] = {31, 63, 31};
        for (int c = 0; c < 3; c++) {
            double v = (double)img.px[4 * i + c], s = srgb_encode(v) * top[c];
            if (fabs(s - floor(s) - 0.5) < 1e-9) continue;
            assert_int_equal(got[c], code_ref(v, top[c]));
            checked++;
        }
    }
    assert_true(checked > 3 * 64 * 64 - 10);
    free(img.px);
}

/* ---- Stride and bands ---------------------------------------------------------- */

static void stride_and_bands(void **state) {
    (void)state;
    enum { W = 13, H = 11 };
    test_image img = image_new(W, H);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            set_px(&img, x, y, (float)urand(), (float)urand() * 2.0f, (float)urand(),
                   (float)(x + y) / (W + H));
    for (int f = ILLUM_PIXEL_FORMAT_RGBA32F; f < ILLUM_PIXEL_FORMAT_COUNT; f++) {
        size_t bpp = illum_pixel_format_size((illum_pixel_format)f), row = W * bpp;
        unsigned char *tight = malloc(H * row);
        assert_non_null(tight);
        assert_int_equal(illum_image_convert(&img.img, 0, H, (illum_pixel_format)f, NULL, false,
                                             tight, row),
                         ILLUM_OK);
        /* a wider stride, an odd one and an unaligned start: the same rows,
         * the padding and the bytes before and after untouched */
        size_t stride = row + 13, size = 1 + H * stride + 7;
        unsigned char *wide = malloc(size);
        assert_non_null(wide);
        memset(wide, 0xa5, size);
        assert_int_equal(illum_image_convert(&img.img, 0, H, (illum_pixel_format)f, NULL, false,
                                             wide + 1, stride),
                         ILLUM_OK);
        assert_int_equal(wide[0], 0xa5);
        for (int y = 0; y < H; y++) {
            assert_memory_equal(wide + 1 + y * stride, tight + y * row, row);
            for (size_t i = row; i < stride; i++) assert_int_equal(wide[1 + y * stride + i], 0xa5);
        }
        for (size_t i = 1 + H * stride; i < size; i++) assert_int_equal(wide[i], 0xa5);
        /* a band [3, 8) lands at dst row 0 and goes no further */
        memset(wide, 0xa5, size);
        assert_int_equal(illum_image_convert(&img.img, 3, 8, (illum_pixel_format)f, NULL, false,
                                             wide, stride),
                         ILLUM_OK);
        for (int y = 0; y < 5; y++) assert_memory_equal(wide + y * stride, tight + (y + 3) * row, row);
        for (size_t i = 4 * stride + row; i < size; i++) assert_int_equal(wide[i], 0xa5);
        free(wide);
        free(tight);
    }
    free(img.px);
}

/* ---- Dither -------------------------------------------------------------------- */

static void bayer(void **state) {
    (void)state;
    /* the classic first row, and a permutation of 0 … 63 in every aligned
     * 8 × 8 block, each 2 × 2 block holding one index of each quarter
     * (m / 16 ∈ {0, 1, 2, 3}) and each 4 × 4 block one of each sixteenth */
    static const unsigned row0[8] = {0, 32, 8, 40, 2, 34, 10, 42};
    for (unsigned x = 0; x < 8; x++) assert_int_equal(fb_bayer8(x, 0), row0[x]);
    assert_int_equal(fb_bayer8(0, 1), 48);
    assert_int_equal(fb_bayer8(1, 1), 16);
    for (unsigned by = 0; by < 24; by += 8)
        for (unsigned bx = 0; bx < 24; bx += 8) {
            unsigned seen = 0;
            uint64_t bits = 0;
            for (unsigned y = 0; y < 8; y++)
                for (unsigned x = 0; x < 8; x++) {
                    unsigned m = fb_bayer8(bx + x, by + y);
                    assert_true(m < 64);
                    assert_true(m == fb_bayer8(x, y));
                    bits |= (uint64_t)1 << m;
                    seen++;
                }
            assert_int_equal(seen, 64);
            assert_true(bits == UINT64_MAX);
        }
    for (unsigned y = 0; y < 8; y += 2)
        for (unsigned x = 0; x < 8; x += 2) {
            unsigned q = 0;
            for (unsigned j = 0; j < 2; j++)
                for (unsigned i = 0; i < 2; i++) q |= 1u << (fb_bayer8(x + i, y + j) / 16);
            assert_int_equal(q, 15);
        }
    for (unsigned y = 0; y < 8; y += 4)
        for (unsigned x = 0; x < 8; x += 4) {
            unsigned q = 0;
            for (unsigned j = 0; j < 4; j++)
                for (unsigned i = 0; i < 4; i++) q |= 1u << (fb_bayer8(x + i, y + j) / 4);
            assert_int_equal(q, 0xffff);
        }
}

/* A flat field at v, dithered: the mean code within 1/2 LSB of the exact
 * sRGB value (in fact within the curve's chord error, < 0.06), the mean
 * light within 1/128 of a step, and both neighbours present. */
static void dither_flat_field(void **state) {
    (void)state;
    enum { W = 16, H = 16 }; /* four whole 8 × 8 tiles */
    test_image img = image_new(W, H);
    unsigned char *buf = malloc(W * H * 4);
    assert_non_null(buf);
    double worst_code = 0, worst_light = 0;
    for (int trial = 0; trial < 600; trial++) {
        double u = urand();
        double v = trial < 300 ? u : u * u * u * 0.05; /* the shadows too */
        for (int i = 0; i < W * H; i++)
            img.px[4 * i] = img.px[4 * i + 1] = img.px[4 * i + 2] = (float)v, img.px[4 * i + 3] = 1;
        v = (double)(float)v;
        for (int f = 0; f < 2; f++) {
            illum_pixel_format fmt = f ? ILLUM_PIXEL_FORMAT_RGB565 : ILLUM_PIXEL_FORMAT_RGBA8_SRGB;
            size_t bpp = illum_pixel_format_size(fmt);
            assert_int_equal(illum_image_convert(&img.img, 0, H, fmt, NULL, true, buf, W * bpp),
                             ILLUM_OK);
            unsigned tops[3] = {255, 255, 255};
            if (f) tops[0] = 31, tops[1] = 63, tops[2] = 31;
            for (int c = 0; c < 3; c++) {
                double sum = 0, light = 0;
                unsigned lo = 1000, hi = 0;
                for (int i = 0; i < W * H; i++) {
                    unsigned code;
                    if (f) {
                        uint16_t px = u16_at(buf + 2 * i);
                        code = c == 0 ? px >> 11 : c == 1 ? (px >> 5) & 63u : px & 31u;
                    } else {
                        code = buf[4 * i + c];
                    }
                    sum += code;
                    light += srgb_decode((double)code / tops[c]);
                    lo = code < lo ? code : lo;
                    hi = code > hi ? code : hi;
                }
                double exact = srgb_encode(v) * tops[c];
                double mean = sum / (W * H), err = fabs(mean - exact);
                assert_true(err <= 0.5);
                assert_true(hi - lo <= 1); /* only the two neighbours */
                worst_code = err > worst_code ? err : worst_code;
                /* mean light: within 1/128 of the step around v */
                unsigned k = (unsigned)floor(exact);
                double step = k < tops[c] ? srgb_decode((k + 1.0) / tops[c]) - srgb_decode((double)k / tops[c]) : 0;
                double lerr = fabs(light / (W * H) - v);
                assert_true(lerr <= step / 128 + 1e-12);
                worst_light = step > 0 && lerr / step > worst_light ? lerr / step : worst_light;
                /* a fraction well inside (0, 1) must use both codes */
                double frac = exact - floor(exact);
                if (frac > 0.05 && frac < 0.95) assert_int_equal(hi - lo, 1);
            }
        }
    }
    print_message("dither: worst |mean code − sRGB| %.4f LSB, worst |mean light − v| %.5f step\n",
                  worst_code, worst_light);
    assert_true(worst_code < 0.1);
    free(buf);
    free(img.px);
}

/* Values on a code level, black and white: no dither noise at all. */
static void dither_exact_levels(void **state) {
    (void)state;
    enum { W = 8, H = 8 };
    double l5[32], l6[64], l8[256];
    fb_srgb_levels(5, l5);
    fb_srgb_levels(6, l6);
    fb_srgb_levels(8, l8);
    assert_true(l5[0] == 0.0 && l5[31] == 1.0 && l6[63] == 1.0 && l8[255] == 1.0);
    for (int k = 1; k < 256; k++) assert_true(l8[k] > l8[k - 1]);
    test_image img = image_new(W, H);
    unsigned char buf[W * H * 4];
    for (int k = 0; k < 32; k++) {
        /* a value exactly on a 5-bit level: float-representable? Use the
         * float just above the level (the fraction is then tiny) */
        float v = (float)l5[k];
        if ((double)v < l5[k]) v = nextafterf(v, 2.0f);
        for (int i = 0; i < W * H; i++) img.px[4 * i] = v, img.px[4 * i + 1] = img.px[4 * i + 2] = 0, img.px[4 * i + 3] = 1;
        assert_int_equal(illum_image_convert(&img.img, 0, H, ILLUM_PIXEL_FORMAT_RGB565, NULL, true,
                                             buf, W * 2),
                         ILLUM_OK);
        for (int i = 0; i < W * H; i++) assert_int_equal(u16_at(buf + 2 * i), (unsigned)k << 11);
    }
    free(img.px);
}

/* Deterministic, and any split into bands gives the bytes of one call. */
static void dither_bands_tile(void **state) {
    (void)state;
    enum { W = 37, H = 29 };
    test_image img = image_new(W, H);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) /* a gentle gradient: what banding shows on */
            set_px(&img, x, y, (float)(0.02 + 0.3 * x / W), (float)(0.5 * y / H),
                   (float)(0.1 + 0.01 * (x + y)), 1.0f);
    illum_output_options opt = {.exposure = 0.5f};
    for (int f = 0; f < 2; f++) {
        illum_pixel_format fmt = f ? ILLUM_PIXEL_FORMAT_RGB565 : ILLUM_PIXEL_FORMAT_RGBA8_SRGB;
        size_t row = W * illum_pixel_format_size(fmt);
        unsigned char *full = malloc(H * row), *again = malloc(H * row), *bands = malloc(H * row),
                      *plain = malloc(H * row);
        assert_non_null(full);
        assert_non_null(again);
        assert_non_null(bands);
        assert_non_null(plain);
        assert_int_equal(illum_image_convert(&img.img, 0, H, fmt, &opt, true, full, row), ILLUM_OK);
        assert_int_equal(illum_image_convert(&img.img, 0, H, fmt, &opt, true, again, row), ILLUM_OK);
        assert_memory_equal(full, again, H * row);
        assert_int_equal(illum_image_convert(&img.img, 0, H, fmt, &opt, false, plain, row), ILLUM_OK);
        assert_true(memcmp(full, plain, H * row) != 0); /* the dither did something */
        static const int cuts[][6] = {{0, 1, 2, 3, 29, -1}, {0, 5, 13, 16, 29, -1}, {0, 8, 16, 24, 29, -1},
                                      {0, 7, 14, 21, 28, 29}};
        for (size_t s = 0; s < sizeof cuts / sizeof cuts[0]; s++) {
            memset(bands, 0, H * row);
            for (int i = 0; i < 5 && cuts[s][i + 1] >= 0; i++) {
                int y0 = cuts[s][i], y1 = cuts[s][i + 1];
                assert_int_equal(illum_image_convert(&img.img, y0, y1, fmt, &opt, true,
                                                     bands + y0 * row, row),
                                 ILLUM_OK);
            }
            assert_memory_equal(full, bands, H * row);
        }
        free(full), free(again), free(bands), free(plain);
    }
    free(img.px);
}

/* The float formats ignore the dither flag. */
static void dither_ignored_for_float(void **state) {
    (void)state;
    test_image img = image_new(9, 9);
    for (int i = 0; i < 81; i++) img.px[4 * i] = img.px[4 * i + 1] = img.px[4 * i + 2] = (float)urand(), img.px[4 * i + 3] = 1;
    for (int f = ILLUM_PIXEL_FORMAT_RGBA32F; f <= ILLUM_PIXEL_FORMAT_RGBA16F; f++) {
        unsigned char a[81 * 16], b[81 * 16];
        size_t row = 9 * illum_pixel_format_size((illum_pixel_format)f);
        assert_int_equal(illum_image_convert(&img.img, 0, 9, (illum_pixel_format)f, NULL, false, a, row), ILLUM_OK);
        assert_int_equal(illum_image_convert(&img.img, 0, 9, (illum_pixel_format)f, NULL, true, b, row), ILLUM_OK);
        assert_memory_equal(a, b, 9 * row);
    }
    free(img.px);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(errors),
        cmocka_unit_test(rgba32f_values),
        cmocka_unit_test(rgba16f_values),
        cmocka_unit_test(rgba8_values),
        cmocka_unit_test(rgb565_values),
        cmocka_unit_test(stride_and_bands),
        cmocka_unit_test(bayer),
        cmocka_unit_test(dither_flat_field),
        cmocka_unit_test(dither_exact_levels),
        cmocka_unit_test(dither_bands_tile),
        cmocka_unit_test(dither_ignored_for_float),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
