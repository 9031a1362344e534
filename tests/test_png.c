/*
 * test_png — illum_image_write_png, checked by reading the file back with
 * libpng: size, 8-bit RGB, no interlace, the sRGB chunk; each channel the
 * sRGB code of the exposed value clamped to [0, 1] (known values, then a
 * whole image against the curve computed here); failed writes leave no
 * file. Error paths first.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "support.h"

#include "illum/illum.h"

#include <dirent.h>
#include <math.h>
#include <png.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- Helpers ------------------------------------------------------------- */

static uint64_t rng_state = 0x13198a2e03707344u;

static uint64_t rng(void) { return support_rand_u64(&rng_state); }

/* The curve as IEC 61966-2-1 gives it, in double, and the 8-bit code
 * rounded to nearest. */
static int ref_code(double linear_exposed) {
    double x = linear_exposed;
    if (isnan(x) || x < 0.0) x = 0.0;
    if (x > 1.0) x = 1.0;
    double s = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
    return (int)lround(s * 255.0);
}

typedef struct png_read {
    png_uint_32 width, height;
    int bit_depth, color_type, interlace, channels;
    bool srgb;
    unsigned char *rgb; /* width · height · 3 */
} png_read;

static void on_read_error(png_structp png, png_const_charp msg) {
    (void)png;
    fail_msg("libpng: %s", msg);
}

static void read_png(const char *path, png_read *out) {
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    unsigned char sig[8];
    assert_int_equal(fread(sig, 1, 8, f), 8);
    assert_int_equal(png_sig_cmp(sig, 0, 8), 0);
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, on_read_error, NULL);
    assert_non_null(png);
    png_infop info = png_create_info_struct(png);
    assert_non_null(info);
    png_init_io(png, f);
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    png_get_IHDR(png, info, &out->width, &out->height, &out->bit_depth, &out->color_type,
                 &out->interlace, NULL, NULL);
    out->channels = png_get_channels(png, info);
    int intent;
    out->srgb = png_get_sRGB(png, info, &intent) != 0;
    size_t rowbytes = png_get_rowbytes(png, info);
    assert_int_equal(rowbytes, (size_t)out->width * 3);
    out->rgb = malloc(rowbytes * out->height);
    assert_non_null(out->rgb);
    for (png_uint_32 y = 0; y < out->height; y++) png_read_row(png, out->rgb + y * rowbytes, NULL);
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    fclose(f);
}

static void check_header(const png_read *r, int w, int h) {
    assert_int_equal(r->width, w);
    assert_int_equal(r->height, h);
    assert_int_equal(r->bit_depth, 8);
    assert_int_equal(r->color_type, PNG_COLOR_TYPE_RGB);
    assert_int_equal(r->interlace, PNG_INTERLACE_NONE);
    assert_int_equal(r->channels, 3);
    assert_true(r->srgb);
}

/* ---- Error paths --------------------------------------------------------- */

static void test_png_invalid_arguments(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("png", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/out.png", dir);
    float px[4 * 4];
    for (int i = 0; i < 16; i++) px[i] = 0.5f;
    illum_image img = {.width = 2, .height = 2, .rgba = px};
    support_log log = {0};
    illum_output_options opt = {.logger = {support_log_fn, &log}};

    /* a NULL image or path is asserted (tests/test_api.c); an image without pixels is not */
    illum_image nopix = {.width = 2, .height = 2};
    assert_int_equal(illum_image_write_png(&nopix, path, &opt), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(log.errors, 1);
    assert_int_equal(illum_image_write_png(&img, "", &opt), ILLUM_INVALID_ARGUMENT);
    opt.depth = true; /* the same options as for the EXR: no depth in the image */
    assert_int_equal(illum_image_write_png(&img, path, &opt), ILLUM_INVALID_ARGUMENT);
    opt.depth = false;
    illum_image bad = img;
    bad.height = 0;
    assert_int_equal(illum_image_write_png(&bad, path, &opt), ILLUM_INVALID_ARGUMENT);
    bad = img;
    bad.rgba = NULL;
    assert_int_equal(illum_image_write_png(&bad, path, &opt), ILLUM_INVALID_ARGUMENT);
    opt.exposure = -INFINITY;
    assert_int_equal(illum_image_write_png(&img, path, &opt), ILLUM_INVALID_ARGUMENT);

    assert_int_equal(support_count_entries(dir), 0);
    support_remove_dir(dir);
}

static void expect_io_error(const illum_image *image, const char *path, const char *dir) {
    support_log log = {0};
    illum_output_options opt = {.logger = {support_log_fn, &log}};
    int before = dir ? support_count_entries(dir) : 0;
    assert_int_equal(illum_image_write_png(image, path, &opt), ILLUM_IO_ERROR);
    assert_int_equal(log.errors, 1);
    assert_non_null(strstr(log.last_error, path));
    if (dir) assert_int_equal(support_count_entries(dir), before);
    assert_int_equal(illum_image_write_png(image, path, NULL), ILLUM_IO_ERROR);
    if (dir) assert_int_equal(support_count_entries(dir), before);
}

static void test_png_io_errors(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("png", dir, sizeof dir);
    float px[4 * 4] = {0};
    illum_image img = {.width = 2, .height = 2, .rgba = px};

    snprintf(path, sizeof path, "%s/sub", dir);
    assert_int_equal(mkdir(path, 0755), 0);
    expect_io_error(&img, path, dir);
    assert_int_equal(support_count_entries(path), 0);

    snprintf(path, sizeof path, "%s/missing/out.png", dir);
    expect_io_error(&img, path, dir);
    assert_false(support_exists(path));

    expect_io_error(&img, "/proc/illum_test_out.png", NULL);
    assert_false(support_exists("/proc/illum_test_out.png"));

    if (geteuid() != 0) { /* permissions do not stop root */
        char ro[128];
        snprintf(ro, sizeof ro, "%s/ro", dir);
        assert_int_equal(mkdir(ro, 0555), 0);
        snprintf(path, sizeof path, "%s/out.png", ro);
        expect_io_error(&img, path, ro);
        rmdir(ro);
    }
    support_remove_dir(dir);
}

/* A write that fails half way (RLIMIT_FSIZE, as a full disk would): the
 * libpng error path runs, the temporary file goes. */
static void test_png_write_fails_midway(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("png", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/noise.png", dir);
    enum { W = 300, H = 200 };
    float *px = malloc(W * H * 4 * sizeof(float));
    assert_non_null(px);
    for (size_t i = 0; i < W * H * 4; i++) px[i] = (float)(rng() >> 40) / (float)(1 << 24);
    illum_image img = {.width = W, .height = H, .rgba = px};

    struct rlimit old;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    if (old.rlim_max != RLIM_INFINITY && old.rlim_max < 16 * 1024) skip();
    void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = old;
    small.rlim_cur = 16 * 1024;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    support_log log = {0};
    illum_output_options opt = {.logger = {support_log_fn, &log}};
    illum_result r = illum_image_write_png(&img, path, &opt);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, old_handler);

    assert_int_equal(r, ILLUM_IO_ERROR);
    assert_int_equal(log.errors, 1);
    assert_non_null(strstr(log.last_error, path));
    assert_non_null(strstr(log.last_error, "large")); /* "File too large" */
    assert_int_equal(support_count_entries(dir), 0);

    assert_int_equal(illum_image_write_png(&img, path, &opt), ILLUM_OK);
    assert_int_equal(support_count_entries(dir), 1);
    free(px);
    support_remove_dir(dir);
}

/* ---- Values ---------------------------------------------------------------- */

static void test_png_known_values(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("png", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/known.png", dir);
    static const struct {
        float linear;
        int code;
    } known[] = {
        {0.0f, 0},       {1.0f, 255},       {0.5f, 188},     {0.0031308f, 10},
        {0.18f, 118},    {0.001f, 3},       {0.214041f, 127}, {0.214042f, 128},
        {NAN, 0},        {INFINITY, 255},   {-INFINITY, 0},  {-1.0f, 0},
        {2.0f, 255},     {1e30f, 255},      {-0.0f, 0},      {0x1p-149f, 0},
    };
    enum { N = sizeof known / sizeof known[0] };
    float px[(N + 1) * 4];
    for (int i = 0; i < N; i++) {
        for (int c = 0; c < 3; c++) px[4 * i + c] = known[i].linear;
        px[4 * i + 3] = (i % 2) ? 1.0f : 0.0f; /* A is not written */
    }
    /* Channel order: pure red. */
    px[4 * N + 0] = 1.0f;
    px[4 * N + 1] = 0.0f;
    px[4 * N + 2] = 0.5f;
    px[4 * N + 3] = 1.0f;
    illum_image img = {.width = N + 1, .height = 1, .rgba = px};

    assert_int_equal(illum_image_write_png(&img, path, NULL), ILLUM_OK);
    assert_int_equal(support_count_entries(dir), 1);
    png_read r;
    read_png(path, &r);
    check_header(&r, N + 1, 1);
    for (int i = 0; i < N; i++)
        for (int c = 0; c < 3; c++)
            if (r.rgb[3 * i + c] != known[i].code)
                fail_msg("%a: code %d, expected %d", (double)known[i].linear, r.rgb[3 * i + c],
                         known[i].code);
    assert_int_equal(r.rgb[3 * N + 0], 255);
    assert_int_equal(r.rgb[3 * N + 1], 0);
    assert_int_equal(r.rgb[3 * N + 2], 188);
    free(r.rgb);

    /* Exposure before the curve; the clamp is always there for PNG. */
    illum_output_options opt = {.exposure = 1.0f};
    float px2[4 * 3] = {0.25f, 0.6f, 0.0015654f, 1, 0.125f, 100.0f, -3.0f, 1, 0, 0, 0, 0};
    illum_image img2 = {.width = 3, .height = 1, .rgba = px2};
    assert_int_equal(illum_image_write_png(&img2, path, &opt), ILLUM_OK);
    read_png(path, &r);
    check_header(&r, 3, 1);
    assert_int_equal(r.rgb[0], 188);              /* 0.25 · 2 = 0.5 */
    assert_int_equal(r.rgb[1], 255);              /* 1.2 → 1 */
    assert_int_equal(r.rgb[2], ref_code(0.0031308)); /* just at the linear segment's end */
    assert_int_equal(r.rgb[3], ref_code(0.25));   /* 137 */
    assert_int_equal(r.rgb[4], 255);
    assert_int_equal(r.rgb[5], 0);
    free(r.rgb);

    opt.exposure = -2.0f;
    assert_int_equal(illum_image_write_png(&img2, path, &opt), ILLUM_OK);
    read_png(path, &r);
    assert_int_equal(r.rgb[0], ref_code(0.0625));
    assert_int_equal(r.rgb[4], 255); /* 100 / 4 = 25 → 1 */
    free(r.rgb);
    assert_int_equal(support_count_entries(dir), 1);
    support_remove_dir(dir);
}

/* A whole image (rows top first, odd sizes) against the curve computed
 * here, with and without exposure; the clamp option changes nothing. */
static void test_png_image_against_reference(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("png", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/ramp.png", dir);
    int w = 37, h = 23;
    size_t n = (size_t)w * (size_t)h;
    float *px = malloc(n * 4 * sizeof(float));
    assert_non_null(px);
    for (size_t i = 0; i < n * 4; i++) {
        uint64_t r = rng();
        px[i] = (r % 10 == 0) ? (float)(r >> 40) / (float)(1 << 22) /* up to 4 */
                              : (float)(r >> 40) / (float)(1 << 24);
    }
    for (int y = 0; y < h; y++) px[4 * (size_t)y * (size_t)w] = (float)y / (float)h; /* rows */
    illum_image img = {.width = w, .height = h, .rgba = px};
    const float evs[] = {0.0f, 0.5f, -1.25f, 3.0f};
    for (size_t e = 0; e < sizeof evs / sizeof evs[0]; e++) {
        for (int clamp = 0; clamp < 2; clamp++) {
            illum_output_options opt = {.exposure = evs[e], .clamp = clamp};
            assert_int_equal(illum_image_write_png(&img, path, &opt), ILLUM_OK);
            png_read r;
            read_png(path, &r);
            check_header(&r, w, h);
            double scale = exp2((double)evs[e]);
            for (size_t i = 0; i < n; i++)
                for (int c = 0; c < 3; c++) {
                    double v = (double)px[4 * i + (size_t)c] * scale;
                    int want = ref_code(v);
                    if (r.rgb[3 * i + (size_t)c] != want)
                        fail_msg("EV %g pixel %zu channel %d: %d, expected %d (linear %a)",
                                 (double)evs[e], i, c, r.rgb[3 * i + (size_t)c], want, v);
                }
            for (int y = 0; y < h; y++)
                assert_int_equal(r.rgb[3 * (size_t)y * (size_t)w],
                                 ref_code((double)px[4 * (size_t)y * (size_t)w] * scale));
            free(r.rgb);
        }
    }
    assert_int_equal(support_count_entries(dir), 1); /* no temporary left */
    free(px);
    support_remove_dir(dir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_png_invalid_arguments),
        cmocka_unit_test(test_png_io_errors),
        cmocka_unit_test(test_png_write_fails_midway),
        cmocka_unit_test(test_png_known_values),
        cmocka_unit_test(test_png_image_against_reference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
