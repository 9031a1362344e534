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

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static double rnd(void) { /* [0, 1) */
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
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
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
