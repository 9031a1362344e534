/*
 * texture — SHADING.md §10's sampling against a double-precision
 * reference written here from the spec's words (texture.h's definitions):
 * the decode tables against the exact curve, every mip level against a
 * double box filter of the decoded level above, every wrap mode with
 * nearest and bilinear filtering (odd sizes, negative and far
 * coordinates), every minification filter across its LOD boundaries and
 * magnification, log2 and λ, the exact uv derivatives from the attribute
 * planes against the derivative of the interpolation formula in double.
 * Then renders: a textured quad whose pixels must be the texels its uv
 * names (Phong, Gouraud, flat), and a checkerboard plane at a grazing
 * angle against the checkerboard's integral over each pixel (the error of
 * trilinear filtering is printed, not hidden; it must beat unfiltered
 * sampling).
 */
#include "texture.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#define ILLUM_TEST_PI 3.14159265358979323846

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static double rnd(void) { /* [0, 1), support.h's generator */
    return support_rand(&rng_state);
}

/* ---- The reference ------------------------------------------------------ */

static double ref_decode(int c, bool srgb) {
    double x = c / 255.0;
    if (!srgb) return x;
    return x <= 0.04045 ? x / 12.92 : pow((x + 0.055) / 1.055, 2.4);
}

/* Level l of a texture in double, every level from the one above. */
typedef struct ref_tex {
    int levels, w[TEX_MAX_LEVELS], h[TEX_MAX_LEVELS];
    double *rgb[TEX_MAX_LEVELS];
} ref_tex;

static void ref_build(const illum_texture *d, ref_tex *r) {
    int w = d->width, h = d->height, l = 0;
    for (;;) {
        r->w[l] = w, r->h[l] = h;
        r->rgb[l] = malloc(3 * sizeof(double) * (size_t)(w * h));
        for (int j = 0; j < h; j++)
            for (int i = 0; i < w; i++)
                for (int k = 0; k < 3; k++) {
                    double v;
                    if (l == 0) {
                        v = ref_decode(d->rgba[4 * (j * w + i) + k], d->srgb);
                    } else {
                        const int pw = r->w[l - 1], ph = r->h[l - 1];
                        int i0 = 2 * i, i1 = 2 * i + 1 < pw ? 2 * i + 1 : pw - 1;
                        int j0 = 2 * j, j1 = 2 * j + 1 < ph ? 2 * j + 1 : ph - 1;
                        if (i0 >= pw) i0 = pw - 1;
                        if (j0 >= ph) j0 = ph - 1;
                        const double *p = r->rgb[l - 1];
                        v = (p[3 * (j0 * pw + i0) + k] + p[3 * (j0 * pw + i1) + k] +
                             p[3 * (j1 * pw + i0) + k] + p[3 * (j1 * pw + i1) + k]) / 4.0;
                    }
                    r->rgb[l][3 * (j * w + i) + k] = v;
                }
        l++;
        if (w == 1 && h == 1) break;
        w = w > 1 ? w / 2 : 1, h = h > 1 ? h / 2 : 1;
    }
    r->levels = l;
}

static void ref_free(ref_tex *r) {
    for (int l = 0; l < r->levels; l++) free(r->rgb[l]);
}

static int ref_wrap(long long i, int n, illum_wrap m) {
    if (m == ILLUM_WRAP_CLAMP) return i < 0 ? 0 : (i >= n ? n - 1 : (int)i);
    if (m == ILLUM_WRAP_MIRRORED_REPEAT) {
        long long p = ((i % (2 * n)) + 2 * n) % (2 * n);
        return (int)(p < n ? p : 2 * n - 1 - p);
    }
    return (int)(((i % n) + n) % n);
}

/* The distance of x from the nearest integer: how close to a texel
 * boundary (where float and double may pick different texels). */
static double frac_dist(double x) {
    return fabs(x - floor(x + 0.5));
}

/* Filtered at level l; *near: the coordinate was within eps of a boundary. */
static void ref_level(const ref_tex *r, const illum_sampler *s, int l, bool linear, double u, double v,
                      double out[3], bool *near) {
    const int w = r->w[l], h = r->h[l];
    double x = u * w, y = v * h;
    /* float rounds u · w by up to half an ulp of the product */
    const double eps = fmax(1e-4, ldexp(fmax(fabs(x), fabs(y)), -21));
    if (!linear) {
        *near = *near || frac_dist(x) < eps || frac_dist(y) < eps;
        int i = ref_wrap((long long)floor(x), w, s->wrap_s), j = ref_wrap((long long)floor(y), h, s->wrap_t);
        for (int k = 0; k < 3; k++) out[k] = r->rgb[l][3 * (j * w + i) + k];
        return;
    }
    double a = x - 0.5, b = y - 0.5, fa = floor(a), fb = floor(b), al = a - fa, be = b - fb;
    int i0 = ref_wrap((long long)fa, w, s->wrap_s), i1 = ref_wrap((long long)fa + 1, w, s->wrap_s);
    int j0 = ref_wrap((long long)fb, h, s->wrap_t), j1 = ref_wrap((long long)fb + 1, h, s->wrap_t);
    const double *p = r->rgb[l];
    for (int k = 0; k < 3; k++)
        out[k] = (1 - al) * (1 - be) * p[3 * (j0 * w + i0) + k] + al * (1 - be) * p[3 * (j0 * w + i1) + k] +
                 (1 - al) * be * p[3 * (j1 * w + i0) + k] + al * be * p[3 * (j1 * w + i1) + k];
}

static void ref_sample(const ref_tex *r, const illum_sampler *s, double u, double v, double lambda,
                       double out[3], bool *near) {
    const int q = r->levels - 1;
    illum_filter min = s->min_filter;
    if (lambda <= 0.0) {
        ref_level(r, s, 0, s->mag_filter == ILLUM_FILTER_LINEAR, u, v, out, near);
        return;
    }
    if (min == ILLUM_FILTER_NEAREST || min == ILLUM_FILTER_LINEAR) {
        ref_level(r, s, 0, min == ILLUM_FILTER_LINEAR, u, v, out, near);
        return;
    }
    bool lin = min == ILLUM_FILTER_LINEAR_MIPMAP_NEAREST || min == ILLUM_FILTER_LINEAR_MIPMAP_LINEAR;
    if (min == ILLUM_FILTER_NEAREST_MIPMAP_NEAREST || min == ILLUM_FILTER_LINEAR_MIPMAP_NEAREST) {
        int d = lambda <= 0.5 ? 0 : (int)ceil(lambda + 0.5) - 1;
        ref_level(r, s, d > q ? q : d, lin, u, v, out, near);
        return;
    }
    if (lambda >= q) {
        ref_level(r, s, q, lin, u, v, out, near);
        return;
    }
    int d = (int)floor(lambda);
    double f = lambda - d, a[3], b[3];
    ref_level(r, s, d, lin, u, v, a, near);
    ref_level(r, s, d + 1, lin, u, v, b, near);
    for (int k = 0; k < 3; k++) out[k] = (1 - f) * a[k] + f * b[k];
}

/* ---- Fixtures ------------------------------------------------------------ */

static uint8_t *random_rgba(int w, int h) {
    uint8_t *p = malloc(4 * (size_t)(w * h));
    for (int i = 0; i < 4 * w * h; i++) p[i] = (uint8_t)(rnd() * 256.0);
    return p;
}

static void test_decode_tables(void **state) {
    (void)state;
    for (int srgb = 0; srgb < 2; srgb++) {
        const float *t = tex_decode_table(srgb);
        for (int c = 0; c < 256; c++) {
            double exact = ref_decode(c, srgb);
            /* correctly rounded: within half an ulp of float */
            assert_true(fabs(t[c] - exact) <= ldexp(fabs(exact), -24) * 1.0000001);
        }
    }
}

static void test_mip_levels(void **state) {
    (void)state;
    const int sizes[][2] = {{1, 1}, {2, 1}, {5, 3}, {16, 16}, {37, 8}, {1, 9}};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; k++)
        for (int srgb = 0; srgb < 2; srgb++) {
            illum_texture d = {.width = sizes[k][0], .height = sizes[k][1], .srgb = srgb};
            uint8_t *px = random_rgba(d.width, d.height);
            d.rgba = px;
            scene_texture t;
            const char *why;
            assert_int_equal(tex_create(&t, &d, &why), ILLUM_OK);
            ref_tex r;
            ref_build(&d, &r);
            assert_int_equal(t.levels, r.levels);
            for (int l = 1; l < t.levels; l++) {
                assert_int_equal(t.w[l], r.w[l]);
                assert_int_equal(t.h[l], r.h[l]);
                for (int i = 0; i < 3 * t.w[l] * t.h[l]; i++) {
                    double e = r.rgb[l][i], g = t.mips[t.mip_off[l] + (size_t)i];
                    /* each level rounds once; the errors of the levels above
                     * are averaged, never grown: 2⁻²³ relative per level */
                    assert_true(fabs(g - e) <= ldexp(1.0, -23) * l * (fabs(e) + 1e-30));
                }
            }
            ref_free(&r);
            tex_free(&t);
            free(px);
        }
}

static void check_samples(const illum_texture *d, int count, double umin, double umax,
                          const double *lambdas, int nl) {
    scene_texture t;
    const char *why;
    assert_int_equal(tex_create(&t, d, &why), ILLUM_OK);
    ref_tex r;
    ref_build(d, &r);
    int compared = 0;
    for (int n = 0; n < count; n++) {
        float u = (float)(umin + rnd() * (umax - umin)), v = (float)(umin + rnd() * (umax - umin));
        for (int k = 0; k < nl; k++) {
            float got[3];
            double want[3];
            bool near = false;
            tex_sample(&t, u, v, (float)lambdas[k], got);
            ref_sample(&r, &t.sampler, u, v, (float)lambdas[k], want, &near);
            if (near) continue;
            compared++;
            for (int c = 0; c < 3; c++)
                if (fabs(got[c] - want[c]) > 4e-6 * (fabs(umax) + 1.0)) {
                    fail_msg("%dx%d wrap %d/%d mag %d min %d: (%.9g, %.9g) λ %g ch %d: %.9g, want %.9g",
                             d->width, d->height, d->sampler.wrap_s, d->sampler.wrap_t,
                             d->sampler.mag_filter, d->sampler.min_filter, u, v, lambdas[k], c,
                             got[c], want[c]);
                }
        }
    }
    assert_true(compared > count * nl / 2);
    ref_free(&r);
    tex_free(&t);
}

/* Every wrap on both axes, nearest and bilinear, magnified (λ ≤ 0). */
static void test_wrap_modes(void **state) {
    (void)state;
    const int sizes[][2] = {{5, 3}, {1, 4}, {8, 8}};
    const double mag[] = {-3.0, 0.0};
    for (size_t z = 0; z < sizeof sizes / sizeof *sizes; z++) {
        uint8_t *px = random_rgba(sizes[z][0], sizes[z][1]);
        for (int ws = ILLUM_WRAP_REPEAT; ws < ILLUM_WRAP_COUNT; ws++)
            for (int wt = ILLUM_WRAP_REPEAT; wt < ILLUM_WRAP_COUNT; wt++)
                for (int f = ILLUM_FILTER_NEAREST; f <= ILLUM_FILTER_LINEAR; f++) {
                    illum_texture d = {.width = sizes[z][0], .height = sizes[z][1], .rgba = px,
                                       .srgb = true,
                                       .sampler = {.wrap_s = ws, .wrap_t = wt, .mag_filter = f,
                                                   .min_filter = ILLUM_FILTER_NEAREST}};
                    check_samples(&d, 300, -3.0, 4.0, mag, 2);
                    check_samples(&d, 50, -3000.5, 3000.5, mag, 2); /* far from [0, 1] */
                }
        free(px);
    }
}

/* Every minification filter, at and around each LOD boundary: 0 (the
 * switch to magnification), ½ (MIPMAP_NEAREST's first switch), integers,
 * half-integers, the last level and beyond. */
static void test_min_filters(void **state) {
    (void)state;
    const double lambdas[] = {-1.0, 0.0, 1e-7, 0.25, 0.5, 0.5000001, 0.75, 1.0, 1.0000001,
                              1.4999999, 1.5, 1.5000001, 2.0, 2.7, 3.0, 3.0000002, 5.5, 7.0, 40.0};
    const int nl = (int)(sizeof lambdas / sizeof *lambdas);
    uint8_t *px = random_rgba(13, 6);
    for (int f = ILLUM_FILTER_NEAREST; f < ILLUM_FILTER_COUNT; f++)
        for (int mag = ILLUM_FILTER_NEAREST; mag <= ILLUM_FILTER_LINEAR; mag++)
            for (int w = ILLUM_WRAP_REPEAT; w < ILLUM_WRAP_COUNT; w++) {
                illum_texture d = {.width = 13, .height = 6, .rgba = px,
                                   .sampler = {.wrap_s = w, .wrap_t = ILLUM_WRAP_REPEAT, .mag_filter = mag,
                                               .min_filter = f}};
                check_samples(&d, 200, -2.0, 3.0, lambdas, nl);
            }
    free(px);
}

/* At LOD boundaries the level must be exactly the one the definition
 * names: a texture whose every level has its own colour. */
static void test_lod_levels_exact(void **state) {
    (void)state;
    /* 8 × 8, all one colour: every level is that colour, so levels are told
     * apart by a texture whose level 0 differs from the mean: a checker of
     * 0 and 255 gives 0/1 at level 0 and 0.5 from level 1 on */
    uint8_t px[4 * 8 * 8];
    for (int j = 0; j < 8; j++)
        for (int i = 0; i < 8; i++)
            for (int c = 0; c < 4; c++) px[4 * (j * 8 + i) + c] = ((i + j) & 1) ? 255 : 0;
    illum_texture d = {.width = 8, .height = 8, .rgba = px,
                       .sampler = {.mag_filter = ILLUM_FILTER_NEAREST,
                                   .min_filter = ILLUM_FILTER_NEAREST_MIPMAP_NEAREST}};
    scene_texture t;
    const char *why;
    assert_int_equal(tex_create(&t, &d, &why), ILLUM_OK);
    float rgb[3];
    const float u = 1.5f / 8.0f, v = 0.5f / 8.0f; /* texel (1, 0): 1 at level 0 */
    tex_sample(&t, u, v, 0.5f, rgb);
    assert_true(rgb[0] == 1.0f); /* λ = ½: still level 0 */
    tex_sample(&t, u, v, nextafterf(0.5f, 1.0f), rgb);
    assert_true(rgb[0] == 0.5f); /* just above: level 1 */
    t.sampler.min_filter = ILLUM_FILTER_NEAREST_MIPMAP_LINEAR;
    tex_sample(&t, u, v, 0.25f, rgb);
    assert_true(rgb[0] == 0.875f); /* ¾ · 1 + ¼ · ½ */
    tex_sample(&t, u, v, 1.0f, rgb);
    assert_true(rgb[0] == 0.5f);
    tex_sample(&t, u, v, 0.0f, rgb); /* magnification: mag filter, level 0 */
    assert_true(rgb[0] == 1.0f);
    tex_free(&t);
}

static void test_log2_and_lambda(void **state) {
    (void)state;
    for (int e = -126; e <= 127; e++) assert_true(tex_log2(ldexpf(1.0f, e)) == (float)e);
    double worst = 0.0;
    for (int n = 0; n < 200000; n++) {
        float x = (float)ldexp(1.0 + rnd(), (int)(rnd() * 200) - 100);
        /* a few float ulps of the result, or of 1 near 0 */
        double err = fabs(tex_log2(x) - log2(x)) / fmax(fabs(log2(x)), 1.0);
        worst = err > worst ? err : worst;
    }
    print_message("tex_log2: worst relative error %.3g against log2\n", worst);
    assert_true(worst < 4 * 0x1p-24);
    illum_texture d = {.width = 64, .height = 16, .rgba = (uint8_t[4 * 64 * 16]){0}};
    scene_texture t;
    const char *why;
    assert_int_equal(tex_create(&t, &d, &why), ILLUM_OK);
    for (int n = 0; n < 10000; n++) {
        float dd[4];
        for (int k = 0; k < 4; k++) dd[k] = (float)((rnd() - 0.5) * ldexp(1.0, (int)(rnd() * 20) - 15));
        double rx = pow(dd[0] * 64.0, 2) + pow(dd[1] * 16.0, 2), ry = pow(dd[2] * 64.0, 2) + pow(dd[3] * 16.0, 2);
        double want = 0.5 * log2(fmax(rx, ry));
        assert_true(fabs(tex_lambda(&t, dd) - want) < 1e-5 * (1.0 + fabs(want)));
    }
    float zero[4] = {0, 0, 0, 0};
    assert_true(tex_lambda(&t, zero) <= 0.0f); /* no change across the pixel: magnified */
    float two[4] = {2.0f / 64.0f, 0.0f, 0.0f, 1.0f / 16.0f};
    assert_true(tex_lambda(&t, two) == 1.0f); /* a power of two: exactly 1 */
    tex_free(&t);
}

/* The derivatives from the planes against the derivative, in double, of
 * u(x) = Σ E_i(x) q_i u_i / Σ E_i(x) q_i. */
static void test_uv_derivatives(void **state) {
    (void)state;
    for (int n = 0; n < 20000; n++) {
        int64_t e[3];
        float dex[3], dey[3], q[3], uv[3][2];
        for (int i = 0; i < 3; i++) {
            e[i] = (int64_t)(rnd() * 1e9) + 1;
            dex[i] = (float)((rnd() - 0.5) * 1e7);
            dey[i] = (float)((rnd() - 0.5) * 1e7);
            q[i] = (float)(0.1 + rnd());
            uv[i][0] = (float)(rnd() * 4 - 2), uv[i][1] = (float)(rnd() * 4 - 2);
        }
        float out[6];
        tex_uv(e, dex, dey, q, (const float(*)[2])uv, out);
        double B = 0, Bx = 0, By = 0;
        for (int i = 0; i < 3; i++) B += (double)e[i] * q[i], Bx += (double)dex[i] * q[i], By += (double)dey[i] * q[i];
        for (int c = 0; c < 2; c++) {
            double A = 0, Ax = 0, Ay = 0;
            for (int i = 0; i < 3; i++) {
                A += (double)e[i] * q[i] * uv[i][c];
                Ax += (double)dex[i] * q[i] * uv[i][c];
                Ay += (double)dey[i] * q[i] * uv[i][c];
            }
            double u = A / B, ux = (Ax * B - A * Bx) / (B * B), uy = (Ay * B - A * By) / (B * B);
            /* scale of the terms summed: the error float can make */
            double sx = 0, sy = 0;
            for (int i = 0; i < 3; i++) {
                sx += fabs((double)dex[i] * q[i] / B) * (fabs(uv[i][c]) + fabs(u));
                sy += fabs((double)dey[i] * q[i] / B) * (fabs(uv[i][c]) + fabs(u));
            }
            assert_true(fabs(out[c] - u) < 1e-6 * 4);
            assert_true(fabs(out[2 + c] - ux) <= 1e-6 * sx + 1e-30);
            assert_true(fabs(out[4 + c] - uy) <= 1e-6 * sy + 1e-30);
        }
    }
}

static void test_bad_textures(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    uint8_t px[16] = {0};
    illum_texture ok = {.width = 2, .height = 2, .rgba = px};
    illum_texture bad[] = {ok, ok, ok, ok, ok};
    bad[0].width = 0;
    bad[1].rgba = NULL;
    bad[2].sampler.mag_filter = ILLUM_FILTER_LINEAR_MIPMAP_LINEAR;
    bad[3].sampler.wrap_s = ILLUM_WRAP_COUNT;
    bad[4].height = 16385;
    for (int k = 0; k < 5; k++) assert_int_equal(illum_scene_add_texture(s, &bad[k], NULL), ILLUM_INVALID_ARGUMENT);
    uint32_t idx = 7;
    assert_int_equal(illum_scene_add_texture(s, &ok, &idx), ILLUM_OK);
    assert_int_equal(idx, 0);
    illum_material m = {.base_color_texture = {.texture = 2}};
    assert_int_equal(illum_scene_add_material(s, &m, NULL), ILLUM_INVALID_ARGUMENT);
    m.base_color_texture = (illum_texture_ref){.texture = 1, .texcoord = 2};
    assert_int_equal(illum_scene_add_material(s, &m, NULL), ILLUM_INVALID_ARGUMENT);
    m.base_color_texture.texcoord = 1;
    assert_int_equal(illum_scene_add_material(s, &m, NULL), ILLUM_OK);
    illum_scene_info info;
    illum_scene_get_info(s, &info);
    assert_int_equal(info.textures, 1);
    illum_scene_destroy(s);
    assert_int_equal(illum_wrap_parse("mirrored-repeat"), ILLUM_WRAP_MIRRORED_REPEAT);
    assert_string_equal(illum_filter_name(ILLUM_FILTER_LINEAR_MIPMAP_NEAREST), "linear-mipmap-nearest");
}

/* Hostile coordinates and derivatives: NaN, ±inf, huge, subnormal — every
 * filter and wrap gives a texel mix (finite, within the texels' range),
 * never an out-of-bounds read (ASan) or a trap. */
static void test_hostile_inputs(void **state) {
    (void)state;
    uint8_t *px = random_rgba(7, 5);
    const float bad[] = {NAN, INFINITY, -INFINITY, 3e38f, -3e38f, 1e-40f, -1e-40f, 0.0f, -0.0f,
                         2147483648.0f, -2147483904.0f, 1073741824.0f};
    const int nb = (int)(sizeof bad / sizeof *bad);
    for (int f = ILLUM_FILTER_NEAREST; f < ILLUM_FILTER_COUNT; f++)
        for (int w = ILLUM_WRAP_REPEAT; w < ILLUM_WRAP_COUNT; w++) {
            illum_texture d = {.width = 7, .height = 5, .rgba = px,
                               .sampler = {.wrap_s = w, .wrap_t = w, .min_filter = f}};
            scene_texture t;
            const char *why;
            assert_int_equal(tex_create(&t, &d, &why), ILLUM_OK);
            for (int i = 0; i < nb; i++)
                for (int j = 0; j < nb; j++) {
                    float dd[4] = {bad[i], bad[j], bad[j], bad[i]}, rgb[3];
                    tex_sample(&t, bad[i], bad[j], tex_lambda(&t, dd), rgb);
                    for (int c = 0; c < 3; c++) assert_true(rgb[c] >= 0.0f && rgb[c] <= 1.0f);
                    tex_sample(&t, 0.3f, 0.6f, bad[i], rgb);
                    for (int c = 0; c < 3; c++) assert_true(rgb[c] >= 0.0f && rgb[c] <= 1.0f);
                }
            tex_free(&t);
        }
    free(px);
}

/* ---- Renders ------------------------------------------------------------- */

/* One frame of scene; the caller frees the returned RGBA copy. */
static float *render(const illum_scene *scene, illum_shading mode, bool reference, int w, int h) {
    illum_renderer_desc d = {.width = w, .height = h, .shading = mode, .reference = reference,
                             .threads = 2};
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, scene), ILLUM_OK);
    illum_image img;
    illum_renderer_image(r, &img);
    float *out = malloc(sizeof(float) * 4 * (size_t)(w * h));
    memcpy(out, img.rgba, sizeof(float) * 4 * (size_t)(w * h));
    illum_renderer_destroy(r);
    return out;
}

/* A camera at the origin looking down −Z. */
static void set_camera(illum_scene *s, float yfov) {
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = yfov, .znear = 0.1f,
                        .zfar = 1000.0f};
    for (int i = 0; i < 16; i++) cam.view[i] = i % 5 == 0 ? 1.0f : 0.0f;
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
}

/* The view-space ray of pixel centre (px + ox, py + oy) for set_camera. */
static void pixel_ray(int w, int h, double yfov, double px, double py, double dir[3]) {
    const double t = tan(yfov / 2.0), aspect = (double)w / h;
    dir[0] = (px * 2.0 / w - 1.0) * t * aspect;
    dir[1] = (1.0 - py * 2.0 / h) * t;
    dir[2] = -1.0;
}

/* A base-colour texture (sRGB, nearest) on a quad facing the camera, lit by
 * the ambient alone (a light of intensity 0): every covered pixel is the
 * decoded texel its uv names, in every mode and on the reference path. */
static void test_render_texels(void **state) {
    (void)state;
    enum { TW = 8, TH = 6, W = 96, H = 72 };
    uint8_t *px = random_rgba(TW, TH);
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    illum_texture tex = {.width = TW, .height = TH, .rgba = px, .srgb = true,
                         .sampler = {.mag_filter = ILLUM_FILTER_NEAREST, .min_filter = ILLUM_FILTER_NEAREST}};
    assert_int_equal(illum_scene_add_texture(s, &tex, NULL), ILLUM_OK);
    illum_material m = {.base_color_texture = {.texture = 1}, .base_color = {1, 1, 1}, .roughness = 1};
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
    const float pos[12] = {-1, -1, -2, 1, -1, -2, 1, 1, -2, -1, 1, -2};
    const float nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 4,
                       .index_count = 6, .material = mi, .texcoords = {uv}};
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    illum_light l = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 0,
                     .direction = {0, 0, -1}};
    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
    illum_scene_set_ambient(s, (const float[3]){1, 1, 1});
    const float yfov = 1.2f;
    set_camera(s, yfov);
    for (int mode = ILLUM_SHADING_FLAT; mode < ILLUM_SHADING_COUNT; mode++)
        for (int ref = 0; ref < 2; ref++) {
            float *img = render(s, mode, ref, W, H);
            int compared = 0;
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++) {
                    const float *p = img + 4 * (y * W + x);
                    if (p[3] != 1.0f) continue;
                    double dir[3];
                    pixel_ray(W, H, yfov, x + 0.5, y + 0.5, dir);
                    const double X = dir[0] * 2.0, Y = dir[1] * 2.0; /* at z = −2 */
                    const double u = (X + 1.0) / 2.0 * TW, v = (1.0 - Y) / 2.0 * TH;
                    if (frac_dist(u) < 1e-3 || frac_dist(v) < 1e-3 || u < 0 || v < 0 || u >= TW || v >= TH)
                        continue;
                    const uint8_t *t = px + 4 * ((int)v * TW + (int)u);
                    for (int c = 0; c < 3; c++)
                        if (fabs(p[c] - ref_decode(t[c], true)) > 2e-6)
                            fail_msg("%s%s pixel (%d, %d) channel %d: %.9g, texel %.9g",
                                     illum_shading_name(mode), ref ? " (reference)" : "", x, y, c,
                                     p[c], ref_decode(t[c], true));
                    compared++;
                }
            assert_true(compared > W * H / 3);
            free(img);
        }
    illum_scene_destroy(s);
    free(px);
}

/* A scene whose records carry attr_tex (a textured material exists) draws
 * its untextured meshes with the same bits as without it. */
static void test_untextured_bits(void **state) {
    (void)state;
    illum_material m = {.ka = {0.1f, 0.2f, 0.3f}, .kd = {0.5f, 0.4f, 0.3f}, .ks = {0.2f, 0.2f, 0.2f},
                        .shininess = 40};
    for (int mode = ILLUM_SHADING_FLAT; mode < ILLUM_SHADING_COUNT; mode++) {
        illum_scene *a = support_sphere_scene(12, &m, NULL, 3.0, 0);
        illum_scene *b = support_sphere_scene(12, &m, NULL, 3.0, 0);
        uint8_t px[4] = {200, 100, 50, 255};
        assert_int_equal(illum_scene_add_texture(b, &(illum_texture){.width = 1, .height = 1, .rgba = px}, NULL),
                         ILLUM_OK);
        assert_int_equal(illum_scene_add_material(b, &(illum_material){.emissive_texture = {.texture = 1}}, NULL),
                         ILLUM_OK);
        float *ia = render(a, mode, false, 64, 48), *ib = render(b, mode, false, 64, 48);
        assert_memory_equal(ia, ib, sizeof(float) * 4 * 64 * 48);
        free(ia), free(ib);
        illum_scene_destroy(a), illum_scene_destroy(b);
    }
}

/* The checker of squares 1/8 of the texture's side: 0 or 1. */
static double checker(double u, double v) {
    return (double)(((long long)floor(8.0 * u) + (long long)floor(8.0 * v)) & 1);
}

/* A checkerboard on the plane y = −1 seen at grazing angles, as emission
 * (k_a = k_d = k_s = 0): each pixel against the checkerboard's mean over
 * the pixel's square (integrated numerically: 24 × 24 points of the exact
 * function). Trilinear blurs along the axis of least change (λ from the
 * larger derivative) and aliases nothing; level 0 alone aliases. The
 * errors are printed; trilinear's must be the smaller, and small. */
static void test_checker_grazing(void **state) {
    (void)state;
    enum { TS = 64, W = 160, H = 120, N = 24 };
    static uint8_t px[4 * TS * TS];
    for (int j = 0; j < TS; j++)
        for (int i = 0; i < TS; i++)
            for (int c = 0; c < 4; c++) px[4 * (j * TS + i) + c] = (((i / 8) + (j / 8)) & 1) ? 255 : 0;
    const float yfov = 0.9f;
    const double near_z = -0.6, far_z = -400.0, half = 200.0, scale = 0.5; /* uv = (X, −Z) / 2 */
    const illum_filter filters[] = {ILLUM_FILTER_LINEAR_MIPMAP_LINEAR, ILLUM_FILTER_LINEAR_MIPMAP_NEAREST,
                                    ILLUM_FILTER_LINEAR};
    double rms[3];
    for (int f = 0; f < 3; f++) {
        illum_scene *s;
        assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
        illum_texture tex = {.width = TS, .height = TS, .rgba = px,
                             .sampler = {.min_filter = filters[f]}};
        assert_int_equal(illum_scene_add_texture(s, &tex, NULL), ILLUM_OK);
        illum_material m = {.emissive = {1, 1, 1}, .emissive_texture = {.texture = 1}};
        uint32_t mi;
        assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
        const float pos[12] = {(float)-half, -1, (float)near_z, (float)half, -1, (float)near_z,
                               (float)half,  -1, (float)far_z,  (float)-half, -1, (float)far_z};
        float uv[8];
        for (int k = 0; k < 4; k++) uv[2 * k] = (float)(pos[3 * k] * scale), uv[2 * k + 1] = (float)(-pos[3 * k + 2] * scale);
        const float nrm[12] = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
        const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
        illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 4,
                           .index_count = 6, .material = mi, .texcoords = {uv}};
        assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
        illum_scene_set_ambient(s, (const float[3]){0, 0, 0});
        set_camera(s, yfov);
        float *img = render(s, ILLUM_SHADING_PHONG, false, W, H);
        double sum2 = 0.0, worst = 0.0;
        int n = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                const float *p = img + 4 * (y * W + x);
                if (p[3] != 1.0f) continue;
                double mean = 0.0;
                bool inside = true;
                for (int j = 0; j < N && inside; j++)
                    for (int i = 0; i < N && inside; i++) {
                        double dir[3];
                        pixel_ray(W, H, yfov, x + (i + 0.5) / N, y + (j + 0.5) / N, dir);
                        if (!(dir[1] < 0.0)) {
                            inside = false;
                            break;
                        }
                        const double t = -1.0 / dir[1], X = t * dir[0], Z = t * dir[2];
                        inside = fabs(X) < half && Z < near_z && Z > far_z;
                        mean += checker(X * scale, -Z * scale);
                    }
                if (!inside) continue;
                mean /= N * N;
                const double err = fabs(p[0] - mean);
                sum2 += err * err, worst = err > worst ? err : worst, n++;
            }
        rms[f] = sqrt(sum2 / n);
        print_message("checker at grazing angles, %s: %d pixels, RMS error %.4f, max %.4f\n",
                      illum_filter_name(filters[f]), n, rms[f], worst);
        assert_true(n > W * H / 4);
        free(img);
        illum_scene_destroy(s);
    }
    assert_true(rms[0] < rms[2]); /* trilinear beats level 0 alone */
    assert_true(rms[0] < 0.12);
}

/* A unit sphere with uv and tangents and a material with all five random
 * textures (scale and strength not 1, a texture transform): every mode
 * against its reference path, no NaN; the normal texture bends Phong's
 * image and is ignored by Gouraud and flat (the same bits without it). */
static illum_scene *textured_sphere(bool normal_map) {
    enum { S = 12, V = (S + 1) * (2 * S + 1) };
    static float pos[3 * V], nrm[3 * V], uv[2 * V], tan4[4 * V];
    static uint32_t idx[12 * S * (S - 1)];
    const double centre[3] = {0, 0, 0};
    uint32_t ni = support_uv_sphere(S, centre, 1.0, pos, nrm, idx);
    for (int k = 0; k < V; k++) {
        const double x = pos[3 * k], y = pos[3 * k + 1], z = pos[3 * k + 2];
        uv[2 * k] = (float)(atan2(z, x) / (2 * ILLUM_TEST_PI) + 0.5);
        uv[2 * k + 1] = (float)(acos(fmax(-1.0, fmin(1.0, y))) / ILLUM_TEST_PI);
        const double r = sqrt(x * x + z * z);
        tan4[4 * k] = r > 0 ? (float)(-z / r) : 1.0f, tan4[4 * k + 1] = 0.0f;
        tan4[4 * k + 2] = r > 0 ? (float)(x / r) : 0.0f, tan4[4 * k + 3] = 1.0f;
    }
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    rng_state = 12345;
    for (int k = 0; k < 5; k++) {
        uint8_t *px = random_rgba(16, 16);
        illum_texture t = {.width = 16, .height = 16, .rgba = px, .srgb = k == 0 || k == 3};
        assert_int_equal(illum_scene_add_texture(s, &t, NULL), ILLUM_OK);
        free(px);
    }
    illum_material m = {.base_color = {0.9f, 0.8f, 0.7f}, .metallic = 0.6f, .roughness = 0.5f,
                        .emissive = {0.2f, 0.1f, 0.05f}, .ks = {0.3f, 0.3f, 0.3f}, .shininess = 20,
                        .fixed = ILLUM_FIXED_KS,
                        .base_color_texture = {.texture = 1, .transform = {2, 0, 0, 1, 0.25f, 0}},
                        .metallic_roughness_texture = {.texture = 2},
                        .occlusion_texture = {.texture = 3, .scale = 0.7f},
                        .emissive_texture = {.texture = 4},
                        .normal_texture = {.texture = normal_map ? 5 : 0, .scale = 1.3f}};
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
    illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = V,
                       .index_count = ni, .material = mi, .texcoords = {uv}, .tangents = tan4};
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    illum_light l = {.type = ILLUM_LIGHT_POINT, .color = {1, 1, 1}, .intensity = 8,
                     .position = {2, 2, 3}};
    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 0.8f, .znear = 0.1f, .zfar = 20};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0.5f, 3.5f}, (const float[3]){0, 0, 0}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

static void test_every_texture_every_mode(void **state) {
    (void)state;
    enum { W = 80, H = 60 };
    illum_scene *s = textured_sphere(true), *flat_n = textured_sphere(false);
    for (int mode = ILLUM_SHADING_FLAT; mode < ILLUM_SHADING_COUNT; mode++) {
        float *fast = render(s, mode, false, W, H), *ref = render(s, mode, true, W, H);
        float *plain = render(flat_n, mode, false, W, H);
        double worst = 0.0, peak = 0.0;
        int covered = 0;
        for (int i = 0; i < W * H; i++) {
            if (fast[4 * i + 3] != 1.0f) continue;
            covered++;
            for (int c = 0; c < 3; c++) {
                assert_true(isfinite(fast[4 * i + c]) && isfinite(ref[4 * i + c]));
                worst = fmax(worst, fabs(fast[4 * i + c] - ref[4 * i + c]));
                peak = fmax(peak, fabs(ref[4 * i + c]));
            }
        }
        print_message("%s, every texture: %d pixels, max |fast − reference| %.3g (peak %.3g)\n",
                      illum_shading_name(mode), covered, worst, peak);
        assert_true(covered > W * H / 5);
        assert_true(worst <= 1e-3 * peak);
        bool same = memcmp(fast, plain, sizeof(float) * 4 * W * H) == 0;
        assert_true(mode == ILLUM_SHADING_PHONG ? !same : same);
        free(fast), free(ref), free(plain);
    }
    illum_scene_destroy(s), illum_scene_destroy(flat_n);
}

/* SHADING.md §8 with textures: the same bits for 1 and 2 threads and on
 * every ISA of a kernel family this CPU runs (unfused: scalar, SSE2;
 * fused: AVX2, AVX-512, NEON — golden.txt's two families), every mode. */
static void test_textured_same_bits(void **state) {
    (void)state;
    enum { W = 64, H = 48 };
    illum_scene *s = textured_sphere(true);
    const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2, ILLUM_ISA_AVX512,
                              ILLUM_ISA_NEON};
    const int family[] = {0, 0, 1, 1, 1};
    int compared = 0;
    for (int mode = ILLUM_SHADING_FLAT; mode < ILLUM_SHADING_COUNT; mode++) {
        float *first[2] = {NULL, NULL};
        for (size_t k = 0; k < sizeof isas / sizeof *isas; k++)
            for (int threads = 1; threads <= 2; threads++) {
                illum_renderer_desc d = {.width = W, .height = H, .shading = mode, .isa = isas[k],
                                         .threads = threads};
                illum_renderer *r;
                assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
                assert_int_equal(illum_render(r, s), ILLUM_OK);
                illum_stats st;
                illum_renderer_stats(r, &st);
                illum_image img;
                illum_renderer_image(r, &img);
                float **f = &first[family[k]];
                if (st.isa != isas[k]) {
                    /* an ISA the CPU lacks falls back: not compared */
                } else if (!*f) {
                    *f = malloc(sizeof(float) * 4 * W * H);
                    memcpy(*f, img.rgba, sizeof(float) * 4 * W * H);
                } else {
                    if (memcmp(*f, img.rgba, sizeof(float) * 4 * W * H) != 0)
                        fail_msg("%s, %s, %d threads: not the bits of its family's first",
                                 illum_shading_name(mode), illum_isa_name(isas[k]), threads);
                    compared++;
                }
                illum_renderer_destroy(r);
            }
        free(first[0]), free(first[1]);
    }
    assert_true(compared >= 3); /* at least scalar: 2 threads, in each mode */
    illum_scene_destroy(s);
}

/* The textured models of ../shared/scenes/ext (ILLUM_EXT_SCENES; skipped,
 * or failed with ILLUM_REQUIRE_EXT=1, when absent): each loads its
 * textures and renders in every mode with no NaN or infinity. */
static void test_ext_models(void **state) {
    (void)state;
    const char *dir = support_input_path("ILLUM_EXT_SCENES", "../shared/scenes/ext");
    support_need(dir, SUPPORT_EXTERNAL, "(set ILLUM_EXT_SCENES)");
    const char *models[] = {"FlightHelmet/FlightHelmet.gltf", "CesiumMilkTruck/CesiumMilkTruck.glb",
                            "Fox/Fox.glb", "Suzanne/Suzanne.gltf",
                            "DepthOfFieldExample/DepthOfFieldExample.glb"};
    for (size_t k = 0; k < sizeof models / sizeof *models; k++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, models[k]);
        support_need(path, SUPPORT_EXTERNAL, "(set ILLUM_EXT_SCENES)");
        support_log log = {0};
        illum_gltf_options opt = {.logger = {support_log_fn, &log}};
        illum_scene *s;
        assert_int_equal(illum_scene_load_gltf(path, &opt, &s), ILLUM_OK);
        illum_scene_info info;
        illum_scene_get_info(s, &info);
        if (info.textures == 0) fail_msg("%s: no texture loaded\n%s", models[k], log.text);
        for (int mode = ILLUM_SHADING_FLAT; mode < ILLUM_SHADING_COUNT; mode++) {
            float *img = render(s, mode, false, 96, 96);
            int covered = 0;
            for (int i = 0; i < 96 * 96; i++) {
                if (img[4 * i + 3] != 1.0f) continue;
                covered++;
                for (int c = 0; c < 3; c++)
                    if (!isfinite(img[4 * i + c]))
                        fail_msg("%s, %s: pixel %d channel %d is %g", models[k], illum_shading_name(mode),
                                 i, c, img[4 * i + c]);
            }
            assert_true(covered > 0);
            free(img);
        }
        print_message("%s: %u textures, every mode finite\n", models[k], info.textures);
        illum_scene_destroy(s);
    }
}

/* The normal texture against its formula: a quad facing the camera (N =
 * +Z, T = +X, w = ±1, so B = ±Y), a 1 × 1 normal texture, k_d = 1 and one
 * directional light: Phong's C is max(N'·L, 0) with N' = normalize((2t − 1)
 * (s, s, 1)) in (T, B, N); Gouraud ignores the texture (N·L). */
static void test_normal_map_formula(void **state) {
    (void)state;
    const uint8_t px[4] = {200, 90, 230, 255};
    const float scale = 0.8f;
    const double L[3] = {0.3, -0.5, 0.81};
    const double ll = sqrt(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
    for (int hand = -1; hand <= 1; hand += 2)
        for (int mode = ILLUM_SHADING_GOURAUD; mode <= ILLUM_SHADING_PHONG; mode++) {
            illum_scene *s;
            assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
            assert_int_equal(illum_scene_add_texture(s, &(illum_texture){.width = 1, .height = 1, .rgba = px}, NULL),
                             ILLUM_OK);
            illum_material m = {.kd = {1, 1, 1}, .normal_texture = {.texture = 1, .scale = scale}};
            uint32_t mi;
            assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
            const float pos[12] = {-1, -1, -2, 1, -1, -2, 1, 1, -2, -1, 1, -2};
            const float nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
            const float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
            const float tg[16] = {1, 0, 0, (float)hand, 1, 0, 0, (float)hand,
                                  1, 0, 0, (float)hand, 1, 0, 0, (float)hand};
            const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
            illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 4,
                               .index_count = 6, .material = mi, .texcoords = {uv}, .tangents = tg};
            assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
            illum_light l = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 1,
                             .direction = {(float)-L[0], (float)-L[1], (float)-L[2]}};
            assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
            illum_scene_set_ambient(s, (const float[3]){0, 0, 0});
            set_camera(s, 1.2f);
            double n[3] = {(2 * px[0] / 255.0 - 1) * scale, hand * (2 * px[1] / 255.0 - 1) * scale,
                           2 * px[2] / 255.0 - 1};
            if (mode != ILLUM_SHADING_PHONG) n[0] = 0, n[1] = 0, n[2] = 1;
            const double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            const double want = fmax((n[0] * L[0] + n[1] * L[1] + n[2] * L[2]) / (nl * ll), 0.0);
            float *img = render(s, mode, false, 32, 24);
            int covered = 0;
            for (int i = 0; i < 32 * 24; i++) {
                if (img[4 * i + 3] != 1.0f) continue;
                covered++;
                if (fabs(img[4 * i] - want) > 1e-3 * want + 1e-6)
                    fail_msg("%s, w = %d: %.9g, want %.9g", illum_shading_name(mode), hand, img[4 * i], want);
            }
            assert_true(covered > 100);
            free(img);
            illum_scene_destroy(s);
        }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_decode_tables),
        cmocka_unit_test(test_mip_levels),
        cmocka_unit_test(test_wrap_modes),
        cmocka_unit_test(test_min_filters),
        cmocka_unit_test(test_lod_levels_exact),
        cmocka_unit_test(test_log2_and_lambda),
        cmocka_unit_test(test_uv_derivatives),
        cmocka_unit_test(test_bad_textures),
        cmocka_unit_test(test_hostile_inputs),
        cmocka_unit_test(test_render_texels),
        cmocka_unit_test(test_untextured_bits),
        cmocka_unit_test(test_checker_grazing),
        cmocka_unit_test(test_every_texture_every_mode),
        cmocka_unit_test(test_normal_map_formula),
        cmocka_unit_test(test_textured_same_bits),
        cmocka_unit_test(test_ext_models),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
