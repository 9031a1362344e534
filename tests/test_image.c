/*
 * test_image — the format-free output pieces (src/image.c): argument
 * checks, auto exposure (nearest-rank 99th percentile of Y over covered
 * pixels), the selection behind it, float ↔ half, the exposure/clamp
 * transform, the sRGB encoding, and the temporary-file-then-rename helper.
 * Error paths first.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "support.h"

#include "image.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- Helpers ------------------------------------------------------------- */

static uint64_t rng_state = 0x243f6a8885a308d3u;

static uint64_t rng(void) { return support_rand_u64(&rng_state); }

static float bits_to_float(uint32_t u) {
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t float_to_bits(float f) {
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* A scratch folder, removed (with what is left in it) by remove_dir. */
/* An image of n × 1 pixels with the given G values (R = B = 0, so
 * Y = 0.7152 G) and coverage. */
typedef struct test_image {
    illum_image image;
    float *rgba;
} test_image;

static test_image make_row(size_t n, const float *g, const float *a) {
    test_image t;
    t.rgba = calloc(n * 4, sizeof(float));
    assert_non_null(t.rgba);
    for (size_t i = 0; i < n; i++) {
        t.rgba[4 * i + 1] = g[i];
        t.rgba[4 * i + 3] = a ? a[i] : 1.0f;
    }
    t.image = (illum_image){.width = (int)n, .height = 1, .rgba = t.rgba, .depth = NULL};
    return t;
}

static float expected_ev(double y99) {
    return (float)-log2(y99);
}

/* ---- Argument checks (error paths first) --------------------------------- */

static void test_check_args_errors(void **state) {
    (void)state;
    float px[4] = {1, 1, 1, 1};
    float z[1] = {1};
    illum_image img = {.width = 1, .height = 1, .rgba = px, .depth = NULL};
    support_log log = {0};
    illum_output_options opt = {.logger = {support_log_fn, &log}};

    /* a NULL image or path is asserted (tests/test_api.c) */
    assert_int_equal(image_check_write_args(&img, "", &opt, "EXR"), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(log.count, 1);
    assert_int_equal(log.level, ILLUM_LOG_ERROR);

    illum_image bad = img;
    bad.width = 0;
    assert_int_equal(image_check_write_args(&bad, "x.exr", &opt, "EXR"), ILLUM_INVALID_ARGUMENT);
    bad = img;
    bad.height = -3;
    assert_int_equal(image_check_write_args(&bad, "x.exr", &opt, "EXR"), ILLUM_INVALID_ARGUMENT);
    bad = img;
    bad.rgba = NULL;
    assert_int_equal(image_check_write_args(&bad, "x.exr", &opt, "EXR"), ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last, "x.exr"));

    opt.exposure = NAN;
    assert_int_equal(image_check_write_args(&img, "x.exr", &opt, "EXR"), ILLUM_INVALID_ARGUMENT);
    opt.exposure = INFINITY;
    assert_int_equal(image_check_write_args(&img, "x.exr", &opt, "EXR"), ILLUM_INVALID_ARGUMENT);
    opt.exposure = 0;

    opt.depth = true;
    int before = log.count;
    assert_int_equal(image_check_write_args(&img, "x.exr", &opt, "EXR"), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(log.count, before + 1);
    assert_non_null(strstr(log.last, "depth"));
    img.depth = z;
    assert_int_equal(image_check_write_args(&img, "x.exr", &opt, "EXR"), ILLUM_OK);
    assert_int_equal(image_check_write_args(&img, "x.exr", NULL, "EXR"), ILLUM_OK);
}

/* ---- Auto exposure ------------------------------------------------------- */

static void test_auto_exposure_degenerate(void **state) {
    (void)state;
    /* a NULL image is asserted (tests/test_api.c) */
    illum_image none = {.width = 2, .height = 2, .rgba = NULL};
    assert_true(illum_image_auto_exposure(&none) == 0.0f);
    float px[4] = {1, 1, 1, 1};
    illum_image empty = {.width = 0, .height = 1, .rgba = px};
    assert_true(illum_image_auto_exposure(&empty) == 0.0f);

    /* Nothing covered: bright pixels with A = 0 (and NaN A) do not count. */
    float g[3] = {100, 1000, 5}, a[3] = {0, 0, NAN};
    test_image t = make_row(3, g, a);
    assert_true(illum_image_auto_exposure(&t.image) == 0.0f);
    free(t.rgba);

    /* Y₉₉ ≤ 0: black and negative covered pixels. */
    float g2[4] = {0, 0, -1, 0};
    t = make_row(4, g2, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == 0.0f);
    free(t.rgba);

    /* Only NaN luminance covered: NaN counts as 0, so Y₉₉ = 0. */
    float g3[2] = {NAN, NAN};
    t = make_row(2, g3, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == 0.0f);
    free(t.rgba);

    /* Y₉₉ = +inf: no exposure rather than −inf. */
    float g4[1] = {INFINITY};
    t = make_row(1, g4, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == 0.0f);
    free(t.rgba);
}

static void test_auto_exposure_single(void **state) {
    (void)state;
    /* n = 1: the pixel itself. G = 1 → Y = 0.7152. */
    float g[1] = {1.0f};
    test_image t = make_row(1, g, NULL);
    float ev = illum_image_auto_exposure(&t.image);
    assert_float_equal(ev, 0.483581, 1e-5); /* −log2(0.7152) */
    assert_true(ev == expected_ev(0.7152));
    free(t.rgba);

    /* A grey pixel of 0.25: Y = 0.25 (the weights sum to 1), EV = 2. */
    float px[4] = {0.25f, 0.25f, 0.25f, 1.0f};
    illum_image grey = {.width = 1, .height = 1, .rgba = px};
    assert_float_equal(illum_image_auto_exposure(&grey), 2.0f, 1e-6);

    /* Partial coverage counts (A = 0.5 > 0). */
    float a[1] = {0.5f};
    t = make_row(1, g, a);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152));
    free(t.rgba);
}

static void shuffle(float *v, size_t n) {
    for (size_t i = n - 1; i > 0; i--) {
        size_t j = (size_t)(rng() % (i + 1));
        float t = v[i];
        v[i] = v[j];
        v[j] = t;
    }
}

static void test_auto_exposure_percentile(void **state) {
    (void)state;
    /* n = 200 distinct values 1 … 200 in random order: rank ⌈198⌉ = 198. */
    float g[200];
    for (int i = 0; i < 200; i++) g[i] = (float)(i + 1);
    shuffle(g, 200);
    test_image t = make_row(200, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 198));
    free(t.rgba);

    /* n = 100: rank 99 (not 100: 0.99 · 100 must not round up). */
    for (int i = 0; i < 100; i++) g[i] = (float)(i + 1);
    shuffle(g, 100);
    t = make_row(100, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 99));
    free(t.rgba);

    /* n = 101: ⌈99.99⌉ = 100, the second largest. */
    for (int i = 0; i < 101; i++) g[i] = (float)(i + 1);
    shuffle(g, 101);
    t = make_row(101, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 100));
    free(t.rgba);

    /* n = 99: ⌈98.01⌉ = 99, the largest. */
    for (int i = 0; i < 99; i++) g[i] = (float)(i + 1);
    shuffle(g, 99);
    t = make_row(99, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 99));
    free(t.rgba);

    /* Uncovered pixels in between, far brighter, change nothing. A NaN
     * luminance counts as 0: 101 covered values 0, 1 … 100 → rank 100 → 99. */
    float g2[150], a2[150];
    for (int i = 0; i < 100; i++) {
        g2[i] = (float)(i + 1);
        a2[i] = 1.0f;
    }
    for (int i = 100; i < 149; i++) {
        g2[i] = 1e6f;
        a2[i] = 0.0f;
    }
    g2[149] = NAN;
    a2[149] = 1.0f;
    t = make_row(150, g2, a2);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 99));
    free(t.rgba);

    /* A NaN luminance is a covered 0, not a missing sample: 99 NaN and one
     * 5 → rank 99 → 0 → EV 0 (without the NaNs it would be 5). */
    for (int i = 0; i < 100; i++) g[i] = NAN;
    g[63] = 5.0f;
    t = make_row(100, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == 0.0f);
    free(t.rgba);
    for (int i = 0; i < 100; i++) g[i] = i < 98 ? NAN : 5.0f; /* rank 99 is a 5 */
    shuffle(g, 100);
    t = make_row(100, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 5));
    free(t.rgba);

    /* An infinite pixel is the largest; rank 99 of 100 is below it. */
    for (int i = 0; i < 100; i++) g[i] = (float)(i + 1);
    g[37] = INFINITY; /* replaces 38: values 1…37, 39…100, inf */
    shuffle(g, 100);
    t = make_row(100, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 100));
    free(t.rgba);
}

static void test_auto_exposure_ties(void **state) {
    (void)state;
    /* 300 pixels: 250 at 0.5, 50 at 4. Rank ⌈297⌉ = 297 falls in the
     * block of 4s. */
    float g[300];
    for (int i = 0; i < 300; i++) g[i] = i < 250 ? 0.5f : 4.0f;
    shuffle(g, 300);
    test_image t = make_row(300, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 4));
    free(t.rgba);

    /* 297 at 0.5 and 3 at 4: rank 297 is the last 0.5. */
    for (int i = 0; i < 300; i++) g[i] = i < 297 ? 0.5f : 4.0f;
    shuffle(g, 300);
    t = make_row(300, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 0.5));
    free(t.rgba);

    /* 296 at 0.5 and 4 at 4: rank 297 is the first 4. */
    for (int i = 0; i < 300; i++) g[i] = i < 296 ? 0.5f : 4.0f;
    shuffle(g, 300);
    t = make_row(300, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 4));
    free(t.rgba);

    /* All equal. */
    for (int i = 0; i < 300; i++) g[i] = 2.0f;
    t = make_row(300, g, NULL);
    assert_true(illum_image_auto_exposure(&t.image) == expected_ev(0.7152 * 2));
    free(t.rgba);
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* image_select against a full sort, over random sizes, duplicates and
 * the orderings that hurt a naive quickselect. */
static void test_select_against_sort(void **state) {
    (void)state;
    enum { MAXN = 5000 };
    double *v = malloc(MAXN * sizeof *v), *sorted = malloc(MAXN * sizeof *v);
    assert_non_null(v);
    assert_non_null(sorted);
    for (int trial = 0; trial < 3000; trial++) {
        size_t n = 1 + (size_t)(rng() % (trial < 2000 ? 64 : MAXN));
        int pattern = trial % 6;
        unsigned distinct = 1 + (unsigned)(rng() % 20);
        for (size_t i = 0; i < n; i++) {
            switch (pattern) {
            case 0: v[i] = (double)(rng() >> 11) / 9007199254740992.0; break;
            case 1: v[i] = (double)(rng() % distinct); break; /* heavy ties */
            case 2: v[i] = (double)i; break;                  /* sorted */
            case 3: v[i] = (double)(n - i); break;            /* reversed */
            case 4: v[i] = (double)(i < n / 2 ? i : n - i); break; /* organ pipe */
            default: v[i] = (i % 2) ? -0.0 : 0.0; break;      /* signed zeros */
            }
        }
        size_t k = (size_t)(rng() % n);
        memcpy(sorted, v, n * sizeof *v);
        qsort(sorted, n, sizeof *v, cmp_d);
        double got = image_select(v, n, k);
        assert_true(got == sorted[k]);
        /* v is a permutation with the order statistic in place. */
        assert_true(v[k] == sorted[k]);
        for (size_t i = 0; i < k; i++) assert_true(v[i] <= v[k]);
        for (size_t i = k + 1; i < n; i++) assert_true(v[i] >= v[k]);
    }
    free(v);
    free(sorted);
}

/* The allocation-free fallback gives the same order statistic. */
static void test_select_bisect_matches(void **state) {
    (void)state;
    enum { W = 37, H = 23 };
    float *px = malloc(W * H * 4 * sizeof(float));
    double *y = malloc(W * H * sizeof(double));
    assert_non_null(px);
    assert_non_null(y);
    for (int trial = 0; trial < 40; trial++) {
        size_t n = 0;
        for (size_t i = 0; i < W * H; i++) {
            float *p = px + 4 * i;
            for (int c = 0; c < 3; c++) {
                uint64_t r = rng();
                p[c] = trial % 2 ? (float)(r % 7) - 2.0f /* ties, negatives */
                                 : (float)((double)(r >> 11) / 9007199254740992.0 * 1e4);
            }
            p[3] = (rng() % 4) ? 1.0f : 0.0f;
            if (i % 97 == 5) p[1] = NAN;
            if (i % 89 == 3) p[0] = INFINITY;
            double yy = image_luminance(p);
            if (p[3] > 0.0f) y[n++] = isnan(yy) ? 0.0 : yy;
        }
        illum_image img = {.width = W, .height = H, .rgba = px};
        assert_true(n > 0);
        size_t k = (size_t)(rng() % n);
        double a = image_select_luminance_bisect(&img, k);
        double b = image_select(y, n, k);
        assert_true(a == b);
    }
    free(px);
    free(y);
}

/* ---- float ↔ half --------------------------------------------------------- */

static void test_half_table(void **state) {
    (void)state;
    static const struct {
        uint32_t f; /* float bits */
        uint16_t h;
    } table[] = {
        {0x3f800000u, 0x3c00}, /* 1 */
        {0xbf800000u, 0xbc00}, /* −1 */
        {0x00000000u, 0x0000}, /* +0 */
        {0x80000000u, 0x8000}, /* −0 */
        {0x40000000u, 0x4000}, /* 2 */
        {0x3f000000u, 0x3800}, /* 0.5 */
        {0x477fe000u, 0x7bff}, /* 65504, the largest half */
        {0x477fefffu, 0x7bff}, /* just below 65520: down */
        {0x477ff000u, 0x7c00}, /* 65520: tie to even = 2^16: inf */
        {0x47800000u, 0x7c00}, /* 65536 */
        {0xc77ff000u, 0xfc00}, /* −65520 → −inf */
        {0x7f7fffffu, 0x7c00}, /* FLT_MAX */
        {0x7f800000u, 0x7c00}, /* +inf */
        {0xff800000u, 0xfc00}, /* −inf */
        {0x38800000u, 0x0400}, /* 2^-14, the smallest normal */
        {0x387fc000u, 0x03ff}, /* the largest subnormal, 1023 · 2^-24 */
        {0x387fe000u, 0x0400}, /* 1023.5 · 2^-24: tie to even (1024) */
        {0x387fa000u, 0x03fe}, /* 1022.5 · 2^-24: tie to even (1022) */
        {0x33800000u, 0x0001}, /* 2^-24, the smallest subnormal */
        {0x33000000u, 0x0000}, /* 2^-25: tie, to even (0) */
        {0x33000001u, 0x0001}, /* just above 2^-25: up */
        {0x33c00000u, 0x0002}, /* 3 · 2^-25 = 1.5 · 2^-24: tie to even (2) */
        {0x33400000u, 0x0001}, /* 0.75 · 2^-24: up */
        {0x33a00000u, 0x0001}, /* 1.25 · 2^-24: down */
        {0xb3800000u, 0x8001}, /* −2^-24 */
        {0xb3000000u, 0x8000}, /* −2^-25 → −0 */
        {0x00000001u, 0x0000}, /* float subnormal → 0 */
        {0x3f801000u, 0x3c00}, /* 1 + 2^-11: tie, to even (1) */
        {0x3f803000u, 0x3c02}, /* 1 + 3 · 2^-11: tie, to even (1 + 2^-9) */
        {0x3f801001u, 0x3c01}, /* just above the tie: up */
        {0x3f7ff000u, 0x3c00}, /* 1 − 2^-12: tie between 1 − 2^-11 and 1: even (1) */
        {0x3eaaaaabu, 0x3555}, /* 1/3 */
        {0x42c80000u, 0x5640}, /* 100 */
    };
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
        uint16_t got = image_float_to_half(bits_to_float(table[i].f));
        if (got != table[i].h)
            fail_msg("float 0x%08x: half 0x%04x, expected 0x%04x", table[i].f, got, table[i].h);
    }

    /* NaN stays NaN, sign kept, quiet; also payloads that would truncate
     * to zero mantissa bits. */
    static const uint32_t nans[] = {0x7fc00000u, 0xffc00000u, 0x7f800001u, 0x7fbfffffu,
                                    0x7f802000u, 0xff800001u};
    for (size_t i = 0; i < sizeof nans / sizeof nans[0]; i++) {
        uint16_t h = image_float_to_half(bits_to_float(nans[i]));
        assert_int_equal(h & 0x7c00, 0x7c00);
        assert_true((h & 0x03ff) != 0);
        assert_int_equal(h & 0x8000, (nans[i] >> 16) & 0x8000);
        assert_true(isnan(image_half_to_float(h)));
    }
}

/* Every half value: half → float is exact (against ldexp), and the float
 * converts back to the same half (NaN: to a NaN of the same sign). */
static void test_half_exhaustive_roundtrip(void **state) {
    (void)state;
    for (uint32_t h = 0; h <= 0xffffu; h++) {
        float f = image_half_to_float((uint16_t)h);
        int e = (int)((h >> 10) & 0x1f);
        int m = (int)(h & 0x3ff);
        double sign = (h & 0x8000) ? -1.0 : 1.0;
        if (e == 31) {
            if (m == 0) assert_true(isinf(f) && (f < 0) == (sign < 0));
            else assert_true(isnan(f));
        } else {
            double ref = sign * (e == 0 ? ldexp(m, -24) : ldexp(1024 + m, e - 25));
            assert_true((double)f == ref);
            assert_true(!signbit(f) == !signbit(sign));
        }
        uint16_t back = image_float_to_half(f);
        if (e == 31 && m != 0) {
            assert_int_equal(back & 0x7c00, 0x7c00);
            assert_true((back & 0x3ff) != 0);
            assert_int_equal(back & 0x8000, h & 0x8000);
            /* Quiet NaNs come back bit for bit. */
            if (m & 0x200) assert_int_equal(back, h);
        } else if (back != h) {
            fail_msg("half 0x%04x → %a → 0x%04x", h, (double)f, back);
        }
    }
}

/* A reference rounding in double: nearbyint rounds to nearest even, and
 * the scalings by powers of two are exact. */
static uint16_t ref_half_d(double d) {
    uint16_t sign = signbit(d) ? 0x8000 : 0;
    double a = fabs(d);
    if (a >= 65520.0) return (uint16_t)(sign | 0x7c00);
    if (a < 0x1p-14) return (uint16_t)(sign | (uint16_t)nearbyint(a * 0x1p24));
    int e;
    frexp(a, &e); /* a ∈ [2^(e−1), 2^e) */
    double q = nearbyint(a / ldexp(1.0, e - 11)); /* 1024 … 2048 */
    return (uint16_t)(sign | (uint16_t)(((e - 1 + 15) << 10) + (int)q - 1024));
}

static uint16_t ref_half(float f) {
    return ref_half_d((double)f);
}

static void test_half_rounding_against_reference(void **state) {
    (void)state;
    /* Around every tie: the midpoint between neighbouring finite halves
     * (exact in float) and one float ulp either side of it. */
    for (uint32_t h = 0; h < 0x7bffu; h++) {
        float lo = image_half_to_float((uint16_t)h), hi = image_half_to_float((uint16_t)(h + 1));
        float mid = (lo + hi) / 2;
        assert_true((double)mid == ((double)lo + (double)hi) / 2);
        float probes[3] = {mid, nextafterf(mid, 0.0f), nextafterf(mid, INFINITY)};
        for (int p = 0; p < 3; p++)
            for (int s = 0; s < 2; s++) {
                float f = s ? -probes[p] : probes[p];
                if (image_float_to_half(f) != ref_half(f))
                    fail_msg("%a: 0x%04x, reference 0x%04x", (double)f, image_float_to_half(f),
                             ref_half(f));
            }
    }
    /* Random bit patterns (non-NaN). */
    for (int i = 0; i < 2000000; i++) {
        float f = bits_to_float((uint32_t)rng());
        if (isnan(f)) continue;
        if (image_float_to_half(f) != ref_half(f))
            fail_msg("%a (0x%08x): 0x%04x, reference 0x%04x", (double)f, float_to_bits(f),
                     image_float_to_half(f), ref_half(f));
    }
}

/* The float path (integers alone, the writers' fast path) and the double
 * path are the same rounding: every 257th float (both signs, every
 * exponent), NaN aside. */
static void test_half_float_path_is_double_path(void **state) {
    (void)state;
    for (uint64_t u = 0; u <= 0xffffffffu; u += 257) {
        float f = bits_to_float((uint32_t)u);
        if (isnan(f)) continue;
        if (image_float_to_half(f) != image_double_to_half((double)f))
            fail_msg("0x%08x: float path 0x%04x, double path 0x%04x", (unsigned)u,
                     image_float_to_half(f), image_double_to_half((double)f));
    }
}

/* Straight from double, one rounding: values that a float would first
 * round onto a tie. */
static void test_half_from_double(void **state) {
    (void)state;
    double above = 1.0 + 0x1p-11 + 0x1p-40; /* just above the tie 1 + 2^-11 */
    double below = 1.0 + 0x1p-11 - 0x1p-40;
    assert_int_equal(image_double_to_half(above), 0x3c01);
    assert_int_equal(image_double_to_half(below), 0x3c00);
    assert_int_equal(image_float_to_half((float)above), 0x3c00); /* float made it a tie */
    assert_int_equal(image_double_to_half(65520.0 - 0x1p-30), 0x7bff);
    assert_int_equal(image_double_to_half(65520.0), 0x7c00);
    assert_int_equal(image_double_to_half(0x1p-25), 0x0000);
    assert_int_equal(image_double_to_half(0x1p-25 + 0x1p-60), 0x0001);
    assert_int_equal(image_double_to_half(0x3p-25), 0x0002);
    assert_int_equal(image_double_to_half(-0x1p-24), 0x8001);
    assert_int_equal(image_double_to_half(0x1p-1074), 0x0000);
    assert_int_equal(image_double_to_half(-0.0), 0x8000);
    assert_int_equal(image_double_to_half(1e300), 0x7c00);
    assert_int_equal(image_double_to_half(-INFINITY), 0xfc00);
    uint16_t h = image_double_to_half(NAN);
    assert_true((h & 0x7c00) == 0x7c00 && (h & 0x3ff) != 0);

    /* Around every half tie, 1 and 2^20 double ulps either side. */
    for (uint32_t k = 0; k < 0x7bffu; k++) {
        double lo = image_half_to_float((uint16_t)k), hi = image_half_to_float((uint16_t)(k + 1));
        double mid = (lo + hi) / 2;
        double probes[5] = {mid, nextafter(mid, 0.0), nextafter(mid, INFINITY),
                            mid - mid * 0x1p-32, mid + mid * 0x1p-32};
        for (int p = 0; p < 5; p++)
            for (int s = 0; s < 2; s++) {
                double d = s ? -probes[p] : probes[p];
                if (image_double_to_half(d) != ref_half_d(d))
                    fail_msg("%a: 0x%04x, reference 0x%04x", d, image_double_to_half(d),
                             ref_half_d(d));
            }
    }
    /* Random doubles in and around the half range. */
    for (int i = 0; i < 1000000; i++) {
        double d = ldexp((double)(rng() >> 11) / 9007199254740992.0, (int)(rng() % 60) - 40);
        if (rng() % 2) d = -d;
        if (image_double_to_half(d) != ref_half_d(d))
            fail_msg("%a: 0x%04x, reference 0x%04x", d, image_double_to_half(d), ref_half_d(d));
    }
}

/* ---- Exposure and clamp --------------------------------------------------- */

static void test_exposure_transform(void **state) {
    (void)state;
    image_exposure e;
    image_exposure_init(0.0f, false, &e);
    assert_true(image_expose(0.3f, &e) == 0.3f);
    assert_true(image_expose(5e4f, &e) == 5e4f);
    assert_true(signbit(image_expose(-0.0f, &e)));

    image_exposure_init(1.0f, false, &e);
    assert_true(image_expose(0.25f, &e) == 0.5f);
    assert_true(image_expose(3.0f, &e) == 6.0f);
    assert_true(isnan(image_expose(NAN, &e)));
    assert_true(image_expose(INFINITY, &e) == INFINITY);
    assert_true(image_expose(-INFINITY, &e) == -INFINITY);

    image_exposure_init(-2.0f, false, &e);
    assert_true(image_expose(1.0f, &e) == 0.25f);

    /* Non-integer EV: RGB × 2^EV. */
    image_exposure_init(0.5f, false, &e);
    assert_float_equal(image_expose(1.0f, &e), 1.41421356f, 1e-6);

    /* Clamp after the exposure. */
    image_exposure_init(1.0f, true, &e);
    assert_true(image_expose(0.25f, &e) == 0.5f);
    assert_true(image_expose(0.6f, &e) == 1.0f);
    assert_true(image_expose(-0.1f, &e) == 0.0f);
    assert_true(image_expose(INFINITY, &e) == 1.0f);
    assert_true(image_expose(-INFINITY, &e) == 0.0f);
    assert_true(isnan(image_expose(NAN, &e)));

    /* Extreme EV: 0 stays 0 (no 0 · inf), the rest goes to 0 or inf. */
    image_exposure_init(1000.0f, false, &e);
    assert_true(image_expose(0.0f, &e) == 0.0);
    assert_true((float)image_expose(1e-30f, &e) == INFINITY);
    assert_true((float)image_expose(0x1p-149f, &e) == INFINITY);
    assert_int_equal(image_double_to_half(image_expose(0x1p-149f, &e)), 0x7c00);
    image_exposure_init(-1000.0f, false, &e);
    assert_true((float)image_expose(3e38f, &e) == 0.0f);
    assert_int_equal(image_double_to_half(image_expose(3e38f, &e)), 0x0000);
    assert_true(image_expose(0.0f, &e) == 0.0);

    /* The exposed value stays in double (the exact product rounded once)
     * until it is rounded to half, as the reference rounds it. */
    image_exposure_init(0.5f, false, &e);
    for (uint32_t h = 0x3c00; h < 0x3e00; h++) {
        float v = image_half_to_float((uint16_t)h);
        double x = image_expose(v, &e);
        assert_true(x == (double)v * exp2(0.5));
        assert_int_equal(image_double_to_half(x), ref_half_d(x));
    }
}

/* ---- sRGB ------------------------------------------------------------------ */

static double ref_srgb(double x) {
    return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

static void test_srgb_encoding(void **state) {
    (void)state;
    assert_int_equal(image_linear_to_srgb8(0.0f), 0);
    assert_int_equal(image_linear_to_srgb8(-0.0f), 0);
    assert_int_equal(image_linear_to_srgb8(1.0f), 255);
    assert_int_equal(image_linear_to_srgb8(0.5f), 188);       /* 0.7354 · 255 = 187.5 */
    assert_int_equal(image_linear_to_srgb8(0.0031308f), 10);  /* 12.92 · x · 255 = 10.3 */
    assert_int_equal(image_linear_to_srgb8(0.0031309f), 10);  /* the power segment meets it */
    assert_int_equal(image_linear_to_srgb8(0.18f), 118);      /* mid grey: 0.4614 · 255 */
    assert_int_equal(image_linear_to_srgb8(0.001f), 3);       /* 12.92e-3 · 255 = 3.29 */
    assert_int_equal(image_linear_to_srgb8(0.214041f), 127);  /* 127.49996: just below */
    assert_int_equal(image_linear_to_srgb8(0.214042f), 128);  /* 127.50023: just above */
    assert_int_equal(image_linear_to_srgb8(NAN), 0);
    assert_int_equal(image_linear_to_srgb8(-1.0f), 0);
    assert_int_equal(image_linear_to_srgb8(-INFINITY), 0);
    assert_int_equal(image_linear_to_srgb8(2.0f), 255);
    assert_int_equal(image_linear_to_srgb8(INFINITY), 255);

    /* Monotonic, every code reached, and each value within half a code of
     * the exact curve (rounding to nearest). */
    int last = 0;
    bool seen[256] = {false};
    for (int i = 0; i <= 1 << 20; i++) {
        float x = (float)i / (float)(1 << 20);
        int code = image_linear_to_srgb8(x);
        assert_true(code >= last);
        last = code;
        seen[code] = true;
        double exact = ref_srgb((double)x) * 255.0;
        assert_true(fabs(exact - code) <= 0.5 + 1e-9);
    }
    for (int c = 0; c < 256; c++) assert_true(seen[c]);
}

/* The table gives the very codes of image_linear_to_srgb8: its thresholds
 * are where the code steps up, and the lookup agrees around each of them
 * and everywhere else we look. (Checked once over every float in [0, 1]
 * as well; that takes a minute, too long for here.) */
static void test_srgb_table_matches(void **state) {
    (void)state;
    image_srgb8_table table;
    image_srgb8_table_init(&table);
    assert_true(table.t[0] == 0.0);
    for (int k = 1; k < 256; k++) {
        double t = table.t[k];
        assert_true(t > table.t[k - 1]);
        assert_int_equal(image_linear_to_srgb8(t), k);
        assert_int_equal(image_linear_to_srgb8(nextafter(t, 0.0)), k - 1);
        double probe = t;
        for (int i = 0; i < 3; i++) probe = nextafter(probe, 0.0);
        for (int i = 0; i < 7; i++, probe = nextafter(probe, 2.0))
            assert_int_equal(image_srgb8_lookup(&table, probe), image_linear_to_srgb8(probe));
        /* Floats near the threshold too. */
        float pf = nextafterf((float)t, 0.0f);
        for (int i = 0; i < 3; i++, pf = nextafterf(pf, 2.0f))
            assert_int_equal(image_srgb8_lookup(&table, pf), image_linear_to_srgb8(pf));
    }
    static const float specials[] = {0.0f, -0.0f, NAN, -NAN, INFINITY, -INFINITY, 1.0f,
                                     2.0f, -1.0f, 0x1p-149f, 0.0031308f, 0.5f, 0.99999994f};
    for (size_t i = 0; i < sizeof specials / sizeof specials[0]; i++)
        assert_int_equal(image_srgb8_lookup(&table, specials[i]),
                         image_linear_to_srgb8(specials[i]));
    for (int i = 0; i <= 1 << 20; i++) {
        float x = (float)i / (float)(1 << 20);
        assert_int_equal(image_srgb8_lookup(&table, x), image_linear_to_srgb8(x));
    }
    for (int i = 0; i < 1000000; i++) {
        float x = bits_to_float((uint32_t)(rng() % 0x3f800001u)); /* [0, 1] */
        if (image_srgb8_lookup(&table, x) != image_linear_to_srgb8(x))
            fail_msg("%a: table %d, direct %d", (double)x, image_srgb8_lookup(&table, x),
                     image_linear_to_srgb8(x));
        double d;
        uint64_t b = rng() % 0x3ff0000000000001u;
        memcpy(&d, &b, sizeof d);
        if (image_srgb8_lookup(&table, d) != image_linear_to_srgb8(d))
            fail_msg("%a: table %d, direct %d", d, image_srgb8_lookup(&table, d),
                     image_linear_to_srgb8(d));
    }
}

/* ---- The temporary file ---------------------------------------------------- */

static void test_file_errors(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("image", dir, sizeof dir);
    support_log log = {0};
    illum_logger logger = {support_log_fn, &log};
    image_file f;

    /* The target is a folder. */
    assert_int_equal(image_file_create(dir, &logger, &f), ILLUM_IO_ERROR);
    assert_int_equal(log.count, 1);
    assert_non_null(strstr(log.last, dir));
    assert_null(f.tmp_path);
    assert_int_equal(f.fd, -1);

    /* The target is a folder, given with a trailing slash. */
    snprintf(path, sizeof path, "%s/", dir);
    assert_int_equal(image_file_create(path, &logger, &f), ILLUM_IO_ERROR);

    /* A folder that does not exist. */
    snprintf(path, sizeof path, "%s/missing/out.bin", dir);
    assert_int_equal(image_file_create(path, &logger, &f), ILLUM_IO_ERROR);
    assert_non_null(strstr(log.last, path));
    assert_non_null(strstr(log.last, "No such file"));

    /* Not a regular file: a device is never replaced. */
    assert_int_equal(image_file_create("/dev/null", &logger, &f), ILLUM_IO_ERROR);
    assert_non_null(strstr(log.last, "/dev/null"));

    /* Below /proc nothing can be created, even by root. */
    assert_int_equal(image_file_create("/proc/illum_test.bin", &logger, &f), ILLUM_IO_ERROR);

    /* No logger: still the result, no crash. */
    assert_int_equal(image_file_create(dir, NULL, &f), ILLUM_IO_ERROR);

    assert_int_equal(support_count_entries(dir), 0);
    support_remove_dir(dir);
}

static void test_file_commit_and_discard(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("image", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/out.bin", dir);
    support_log log = {0};
    illum_logger logger = {support_log_fn, &log};
    mode_t old_mask = umask(022);

    /* Discard: nothing left. */
    image_file f;
    assert_int_equal(image_file_create(path, &logger, &f), ILLUM_OK);
    assert_non_null(f.tmp_path);
    assert_non_null(strstr(f.tmp_path, path));
    assert_int_equal(strncmp(f.tmp_path, path, strlen(path)), 0); /* same folder */
    assert_true(image_file_write(&f, "abc", 3));
    assert_int_equal(support_count_entries(dir), 1);
    image_file_discard(&f);
    image_file_discard(&f); /* twice is harmless */
    assert_int_equal(support_count_entries(dir), 0);

    /* Commit: the target appears with the bytes, nothing else. Positioned
     * writes land where asked. */
    assert_int_equal(image_file_create(path, &logger, &f), ILLUM_OK);
    assert_true(image_file_write(&f, "0123456789", 10));
    assert_true(image_file_pwrite(&f, "AB", 2, 3));
    assert_true(image_file_write(&f, "xy", 2));
    assert_int_equal(f.offset, 12);
    assert_int_equal(image_file_commit(&f, &logger), ILLUM_OK);
    assert_null(f.tmp_path);
    assert_int_equal(support_count_entries(dir), 1);
    FILE *in = fopen(path, "rb");
    assert_non_null(in);
    char buf[32] = {0};
    assert_int_equal(fread(buf, 1, sizeof buf, in), 12);
    fclose(in);
    assert_string_equal(buf, "012AB56789xy");
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0644); /* 0666 under the umask, not mkstemp's 0600 */

    /* Replacing an existing file. */
    assert_int_equal(image_file_create(path, &logger, &f), ILLUM_OK);
    assert_true(image_file_write(&f, "new", 3));
    assert_int_equal(image_file_commit(&f, &logger), ILLUM_OK);
    assert_int_equal(support_count_entries(dir), 1);
    in = fopen(path, "rb");
    assert_non_null(in);
    memset(buf, 0, sizeof buf);
    assert_int_equal(fread(buf, 1, sizeof buf, in), 3);
    fclose(in);
    assert_string_equal(buf, "new");

    /* A failed write makes the commit fail and removes the temporary. */
    assert_int_equal(image_file_create(path, &logger, &f), ILLUM_OK);
    close(f.fd);
    f.fd = open("/dev/null", O_RDONLY); /* writes now fail with EBADF */
    assert_false(image_file_write(&f, "zz", 2));
    assert_int_equal(f.error, EBADF);
    int before = log.count;
    assert_int_equal(image_file_commit(&f, &logger), ILLUM_IO_ERROR);
    assert_int_equal(log.count, before + 1);
    assert_non_null(strstr(log.last, path));
    assert_int_equal(support_count_entries(dir), 1); /* only the earlier target */
    in = fopen(path, "rb");
    assert_non_null(in);
    memset(buf, 0, sizeof buf);
    assert_int_equal(fread(buf, 1, sizeof buf, in), 3); /* untouched */
    fclose(in);

    umask(old_mask);
    support_remove_dir(dir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_check_args_errors),
        cmocka_unit_test(test_auto_exposure_degenerate),
        cmocka_unit_test(test_file_errors),
        cmocka_unit_test(test_auto_exposure_single),
        cmocka_unit_test(test_auto_exposure_percentile),
        cmocka_unit_test(test_auto_exposure_ties),
        cmocka_unit_test(test_select_against_sort),
        cmocka_unit_test(test_select_bisect_matches),
        cmocka_unit_test(test_half_table),
        cmocka_unit_test(test_half_exhaustive_roundtrip),
        cmocka_unit_test(test_half_rounding_against_reference),
        cmocka_unit_test(test_half_float_path_is_double_path),
        cmocka_unit_test(test_half_from_double),
        cmocka_unit_test(test_exposure_transform),
        cmocka_unit_test(test_srgb_encoding),
        cmocka_unit_test(test_srgb_table_matches),
        cmocka_unit_test(test_file_commit_and_discard),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
