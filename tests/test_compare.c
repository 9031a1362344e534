/*
 * compare — the image-error metrics (compare.c), the EXR reader
 * (exr_read.c), the heatmap and the `illum compare` program: crafted image
 * pairs whose errors are known in closed form, PSNR, coverage mismatches,
 * the conventions for inf and NaN, the reader against the writer, and the
 * exit status of --tolerance through $ILLUM.
 */
#define _XOPEN_SOURCE 700 /* realpath, mkdtemp */
#include "tools/compare.h"
#include "tools/sheet.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

static char dir[256], prog[1024];

static int setup(void **state) {
    (void)state;
    strcpy(dir, "/tmp/illum-compare-XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state) {
    (void)state;
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static void path_in(char *buf, size_t size, const char *name) {
    snprintf(buf, size, "%s/%s", dir, name);
}

/* An image of w × h pixels, every pixel (v, v, v, 1). */
static float *flat_image(int w, int h, float v, illum_image *img) {
    float *p = malloc(sizeof(float) * 4 * (size_t)w * (size_t)h);
    assert_non_null(p);
    for (int i = 0; i < w * h; i++) p[4 * i] = p[4 * i + 1] = p[4 * i + 2] = v, p[4 * i + 3] = 1.0f;
    *img = (illum_image){.width = w, .height = h, .rgba = p};
    return p;
}

static void test_error_paths(void **state) {
    (void)state;
    compare_result r;
    illum_image a, b, c;
    float *pa = flat_image(4, 3, 0.5f, &a), *pb = flat_image(4, 3, 0.5f, &b), *pc = flat_image(3, 4, 0.5f, &c);
    /* NULL pointers are asserted (tests/test_api.c) */
    assert_int_equal(compare_images(&a, &c, &r), ILLUM_INVALID_ARGUMENT); /* 4x3 vs 3x4 */
    illum_image empty = {0};
    assert_int_equal(compare_images(&empty, &empty, &r), ILLUM_INVALID_ARGUMENT);
    float map[12];
    assert_int_equal(compare_error_map(&a, &c, map), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(compare_write_heatmap(&a, &c, &r, "/tmp/x.png", NULL), ILLUM_INVALID_ARGUMENT);

    illum_image img;
    char p[512];
    assert_int_equal(illum_image_read_exr("", NULL, &img), ILLUM_INVALID_ARGUMENT);
    path_in(p, sizeof p, "missing.exr");
    assert_int_equal(illum_image_read_exr(p, NULL, &img), ILLUM_IO_ERROR);
    assert_null(img.rgba);
    path_in(p, sizeof p, "not.exr");
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    fputs("this is not an OpenEXR file, whatever its name says\n", f);
    fclose(f);
    assert_int_equal(illum_image_read_exr(p, NULL, &img), ILLUM_PARSE_ERROR);
    assert_null(img.rgba);
    illum_image_release(NULL);
    illum_image_release(&img); /* zeroed: nothing to do */
    free(pa), free(pb), free(pc);
}

/* 4 × 3 pixels of 0.5 grey; B differs in three places:
 *   (1, 0): R + 0.25      (2, 1): G − 0.125 and B + 0.0625
 *   (3, 2): not covered in B (RGB 0, A 0): error 0.5 in each channel
 *   (0, 2): not covered in either (grey in A with A = 0 too): ignored */
static void crafted_pair(illum_image *a, illum_image *b, float **pa, float **pb) {
    *pa = flat_image(4, 3, 0.5f, a);
    *pb = flat_image(4, 3, 0.5f, b);
    float *A = *pa, *B = *pb;
    B[4 * 1 + 0] += 0.25f;
    B[4 * 6 + 1] -= 0.125f;
    B[4 * 6 + 2] += 0.0625f;
    B[4 * 11 + 0] = B[4 * 11 + 1] = B[4 * 11 + 2] = B[4 * 11 + 3] = 0.0f;
    A[4 * 8 + 3] = 0.0f, B[4 * 8 + 3] = 0.0f;
}

static void test_known_errors(void **state) {
    (void)state;
    illum_image a, b;
    float *pa, *pb;
    crafted_pair(&a, &b, &pa, &pb);
    compare_result r;
    assert_int_equal(compare_images(&a, &b, &r), ILLUM_OK);
    assert_int_equal(r.covered_a, 11);
    assert_int_equal(r.covered_b, 10);
    assert_int_equal(r.covered, 11);
    assert_int_equal(r.both, 10);
    assert_int_equal(r.mismatch, 1);
    /* per channel over the 11 covered pixels */
    const double n = 11.0;
    double e2[3] = {0.25 * 0.25 + 0.25, 0.125 * 0.125 + 0.25, 0.0625 * 0.0625 + 0.25};
    for (int c = 0; c < 3; c++) {
        assert_true(r.channel[c].max == 0.5);
        assert_true(fabs(r.channel[c].rms - sqrt(e2[c] / n)) < 1e-15);
        assert_true(fabs(r.channel[c].psnr - (-10.0 * log10(e2[c] / n))) < 1e-12);
    }
    /* luminance: pixel (1, 0) 0.2126 · 0.25; (2, 1) |−0.7152 · 0.125 + 0.0722 · 0.0625|; (3, 2) 0.5 */
    double y1 = 0.2126 * 0.25, y2 = fabs(-0.7152 * 0.125 + 0.0722 * 0.0625), y3 = 0.5;
    assert_true(fabs(r.channel[COMPARE_Y].max - 0.5) < 1e-15);
    assert_true(fabs(r.channel[COMPARE_Y].rms - sqrt((y1 * y1 + y2 * y2 + y3 * y3) / n)) < 1e-15);
    /* RGB together: 33 values */
    double all = e2[0] + e2[1] + e2[2];
    assert_true(r.rgb.max == 0.5);
    assert_true(fabs(r.rgb.rms - sqrt(all / (3 * n))) < 1e-15);
    assert_true(fabs(r.rgb.psnr - 10.0 * log10(3 * n / all)) < 1e-12);
    assert_int_equal(r.max_x, 3);
    assert_int_equal(r.max_y, 2);
    /* over the 10 pixels covered in both */
    double both = 0.25 * 0.25 + 0.125 * 0.125 + 0.0625 * 0.0625;
    assert_true(r.rgb_both.max == 0.25);
    assert_true(fabs(r.rgb_both.rms - sqrt(both / 30.0)) < 1e-15);

    /* the error map: max over RGB, the two special values */
    float map[12];
    assert_int_equal(compare_error_map(&a, &b, map), ILLUM_OK);
    assert_true(map[1] == 0.25f);
    assert_true(map[6] == 0.125f);
    assert_true(map[11] == SHEET_ERR_MISMATCH);
    assert_true(map[8] == SHEET_ERR_EMPTY);
    assert_true(map[0] == 0.0f);

    /* symmetric in A and B except for which image covers */
    compare_result s;
    assert_int_equal(compare_images(&b, &a, &s), ILLUM_OK);
    assert_true(s.rgb.max == r.rgb.max && s.rgb.rms == r.rgb.rms);
    assert_int_equal(s.covered_a, 10);
    free(pa), free(pb);
}

static void test_worst_pixels(void **state) {
    (void)state;
    illum_image a, b, c;
    float *pa, *pb;
    crafted_pair(&a, &b, &pa, &pb);
    compare_pixel w[4];
    uint64_t above = 99, above_mismatch = 99;
    assert_int_equal(compare_worst(&a, &b, 2, 0.1, w, &above, &above_mismatch), 2);
    assert_int_equal(above, 3); /* 0.5, 0.25 and 0.125 */
    assert_int_equal(above_mismatch, 1);
    assert_true(w[0].x == 3 && w[0].y == 2 && w[0].error == 0.5);
    assert_true(w[0].a[3] == 1.0f && w[0].b[3] == 0.0f);
    assert_true(w[1].x == 1 && w[1].y == 0 && w[1].error == 0.25);
    assert_true(w[1].b[0] == 0.75f);
    /* more room than pixels above 0: all 11 covered ones come back, sorted,
     * equal errors in row-major order */
    compare_pixel all[16];
    assert_int_equal(compare_worst(&a, &b, 16, 0.25, all, &above, NULL), 11);
    assert_int_equal(above, 1);
    for (int k = 1; k < 11; k++) assert_true(all[k - 1].error >= all[k].error);
    assert_true(all[2].error == 0.125 && all[3].error == 0.0 && all[3].x == 0 && all[3].y == 0);
    assert_true(all[4].x == 2 && all[4].y == 0);
    /* nothing listed, still counted; other sizes give nothing */
    assert_int_equal(compare_worst(&a, &b, 0, 0.0, NULL, &above, &above_mismatch), 0);
    assert_int_equal(above, 3);
    float *pc = flat_image(3, 4, 0.5f, &c);
    assert_int_equal(compare_worst(&a, &c, 4, 0.0, w, &above, NULL), 0);
    assert_int_equal(above, 0);
    free(pa), free(pb), free(pc);
}

static void test_identical_and_empty(void **state) {
    (void)state;
    illum_image a, b;
    float *pa = flat_image(5, 2, 0.3f, &a), *pb = flat_image(5, 2, 0.3f, &b);
    compare_result r;
    assert_int_equal(compare_images(&a, &b, &r), ILLUM_OK);
    assert_true(r.rgb.max == 0.0 && r.rgb.rms == 0.0 && isinf(r.rgb.psnr) && r.rgb.psnr > 0);
    assert_int_equal(r.covered, 10);
    assert_int_equal(r.mismatch, 0);
    assert_int_equal(r.max_x, 0); /* the first pixel reaches the maximum 0 */
    for (int i = 0; i < 10; i++) pa[4 * i + 3] = pb[4 * i + 3] = 0.0f;
    pb[0] = 7.0f; /* differs, but covered in neither */
    assert_int_equal(compare_images(&a, &b, &r), ILLUM_OK);
    assert_int_equal(r.covered, 0);
    assert_true(r.rgb.max == 0.0 && r.rgb.rms == 0.0);
    assert_int_equal(r.max_x, -1);
    assert_true(compare_psnr(0.01) == 20.0);
    assert_true(fabs(compare_psnr(1e-4) - 40.0) < 1e-12);
    free(pa), free(pb);
}

static void test_inf_and_nan(void **state) {
    (void)state;
    illum_image a, b;
    float *pa = flat_image(3, 1, 1.0f, &a), *pb = flat_image(3, 1, 1.0f, &b);
    pa[0] = pb[0] = INFINITY; /* equal: no error */
    compare_result r;
    assert_int_equal(compare_images(&a, &b, &r), ILLUM_OK);
    assert_true(r.rgb.max == 0.0);
    pa[4] = NAN; /* NaN against 1: infinite */
    assert_int_equal(compare_images(&a, &b, &r), ILLUM_OK);
    assert_true(isinf(r.rgb.max) && isinf(r.channel[COMPARE_R].max) && r.channel[COMPARE_G].max == 0.0);
    assert_int_equal(r.max_x, 1);
    pa[4] = 1.0f, pb[9] = -INFINITY; /* inf against a number */
    assert_int_equal(compare_images(&a, &b, &r), ILLUM_OK);
    assert_true(isinf(r.channel[COMPARE_G].max) && r.channel[COMPARE_R].max == 0.0);
    pa[11] = NAN; /* NaN coverage: not covered */
    assert_int_equal(compare_images(&a, &b, &r), ILLUM_OK);
    assert_int_equal(r.covered_a, 2);
    assert_int_equal(r.mismatch, 1);
    free(pa), free(pb);
}

/* The reader gives back what the writer wrote: float bit-exact, half the
 * nearest half, A, and Z when present. */
static void test_exr_round_trip(void **state) {
    (void)state;
    const int w = 37, h = 21; /* more than one ZIP chunk of 16 lines */
    float *rgba = malloc(sizeof(float) * 4 * w * h), *z = malloc(sizeof(float) * w * h);
    assert_non_null(rgba), assert_non_null(z);
    for (int i = 0; i < w * h; i++) {
        for (int c = 0; c < 3; c++) rgba[4 * i + c] = (float)(0.001 * i + 0.37 * c) + 1e-5f;
        rgba[4 * i + 3] = (i % 7) ? 1.0f : 0.0f;
        z[i] = (i % 7) ? 10.0f + 0.25f * (float)i : INFINITY;
    }
    rgba[0] = 70000.0f; /* beyond half: +inf in the half file */
    illum_image img = {.width = w, .height = h, .rgba = rgba, .depth = z};
    char p[512];
    path_in(p, sizeof p, "float.exr");
    assert_int_equal(illum_image_write_exr(&img, p, &(illum_output_options){.float32 = true, .depth = true}),
                     ILLUM_OK);
    illum_image back;
    assert_int_equal(illum_image_read_exr(p, NULL, &back), ILLUM_OK);
    assert_int_equal(back.width, w);
    assert_int_equal(back.height, h);
    assert_non_null(back.depth);
    assert_memory_equal(back.rgba, rgba, sizeof(float) * 4 * w * h);
    assert_memory_equal(back.depth, z, sizeof(float) * w * h);
    illum_image_release(&back);
    assert_null(back.rgba);

    path_in(p, sizeof p, "half.exr");
    assert_int_equal(illum_image_write_exr(&img, p, NULL), ILLUM_OK);
    assert_int_equal(illum_image_read_exr(p, NULL, &back), ILLUM_OK);
    assert_null(back.depth);
    assert_true(isinf(back.rgba[0]));
    for (int i = 1; i < 4 * w * h; i++) {
        float v = rgba[i], got = back.rgba[i];
        /* nearest half: within half an ulp of half precision (2^-11 relative) */
        assert_true(fabsf(got - v) <= fabsf(v) * 0x1p-11f);
    }
    illum_image_release(&back);
    free(rgba), free(z);
}

static bool png_size(const char *path, unsigned *w, unsigned *h) {
    unsigned char b[24];
    FILE *f = fopen(path, "rb");
    if (!f) return false;
    size_t n = fread(b, 1, sizeof b, f);
    fclose(f);
    if (n != sizeof b || memcmp(b, "\x89PNG\r\n\x1a\n", 8) || memcmp(b + 12, "IHDR", 4)) return false;
    *w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
    *h = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
    return true;
}

static void test_heatmap_file(void **state) {
    (void)state;
    illum_image a, b;
    float *pa, *pb;
    crafted_pair(&a, &b, &pa, &pb);
    compare_result r;
    compare_images(&a, &b, &r);
    char p[512];
    path_in(p, sizeof p, "heat.png");
    assert_int_equal(compare_write_heatmap(&a, &b, &r, p, NULL), ILLUM_OK);
    unsigned w, h;
    assert_true(png_size(p, &w, &h));
    assert_true(w >= 4 && h > 3 + (unsigned)sheet_legend_height(1)); /* the image, title and legend */
    /* a folder that does not exist: an error, no file */
    assert_int_equal(compare_write_heatmap(&a, &b, &r, "/nonexistent-dir/h.png", NULL), ILLUM_IO_ERROR);
    free(pa), free(pb);
}

/* ---- The program ------------------------------------------------------- */

static int run(const char *args) {
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cd %s && %s %s >out.txt 2>err.txt", dir, prog, args);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 255;
}

static void read_file(const char *name, char *buf, size_t size) {
    char p[512];
    path_in(p, sizeof p, name);
    FILE *f = fopen(p, "r");
    assert_non_null(f);
    size_t n = fread(buf, 1, size - 1, f);
    buf[n] = '\0';
    fclose(f);
}

static bool exists(const char *name) {
    char p[512];
    path_in(p, sizeof p, name);
    return access(p, F_OK) == 0;
}

static void test_cli(void **state) {
    (void)state;
    support_program(prog); /* skipped (or failed, ILLUM_REQUIRE_EXT=1) without it */
    illum_image a, b;
    float *pa, *pb;
    crafted_pair(&a, &b, &pa, &pb);
    char p[512];
    path_in(p, sizeof p, "a.exr");
    assert_int_equal(illum_image_write_exr(&a, p, &(illum_output_options){.float32 = true}), ILLUM_OK);
    path_in(p, sizeof p, "b.exr");
    assert_int_equal(illum_image_write_exr(&b, p, &(illum_output_options){.float32 = true}), ILLUM_OK);

    /* the maximum is 0.5: the tolerance decides the status */
    assert_int_equal(run("compare a.exr b.exr"), 0);
    assert_int_equal(run("compare a.exr b.exr --tolerance 0.5"), 0);
    assert_int_equal(run("compare a.exr b.exr --tolerance 0.4999"), 1);
    assert_int_equal(run("compare a.exr a.exr --tolerance 0"), 0);

    char buf[4096];
    assert_int_equal(run("compare a.exr b.exr --json --tolerance 0.25 --heatmap h.png"), 1);
    read_file("out.txt", buf, sizeof buf);
    assert_non_null(strstr(buf, "\"max\":0.5,"));
    assert_non_null(strstr(buf, "\"coverage_mismatch\":1,"));
    assert_non_null(strstr(buf, "\"max_both\":0.25,"));
    assert_non_null(strstr(buf, "\"pass\":false"));
    assert_non_null(strstr(buf, "\"psnr\":"));
    assert_non_null(strstr(buf, "\"rms\":"));
    assert_true(strchr(buf, '\n') == buf + strlen(buf) - 1); /* one line */
    unsigned w, h;
    path_in(p, sizeof p, "h.png");
    assert_true(png_size(p, &w, &h));
    assert_int_equal(run("compare a.exr b.exr --json --tolerance 0.1 --list 2"), 1);
    read_file("out.txt", buf, sizeof buf);
    assert_non_null(strstr(buf, "\"over_tolerance\":3,\"over_tolerance_mismatch\":1,"));
    assert_non_null(strstr(buf, "\"worst\":[{\"x\":3,\"y\":2,\"error\":0.5,\"a\":[0.5,0.5,0.5,1],\"b\":[0,0,0,0]},"
                                "{\"x\":1,\"y\":0,\"error\":0.25,"));
    assert_int_equal(run("compare a.exr b.exr --list 3"), 0);
    read_file("out.txt", buf, sizeof buf);
    assert_non_null(strstr(buf, "(   3,    2) error 0.5"));
    assert_int_equal(run("compare a.exr a.exr --json"), 0);
    read_file("out.txt", buf, sizeof buf);
    assert_non_null(strstr(buf, "\"psnr\":null")); /* +inf is not JSON */

    /* usage and file errors: status 2, one line, no heatmap */
    static const char *const bad[] = {
        "compare a.exr",
        "compare a.exr b.exr b.exr",
        "compare a.exr b.exr --tolerance -1 --heatmap x.png",
        "compare a.exr b.exr --tolerance abc --heatmap x.png",
        "compare a.exr b.exr --heatmap x.jpg",
        "compare a.exr b.exr --bogus",
        "compare a.exr b.exr --list 1001 --heatmap x.png",
        "compare a.exr b.exr --list -1 --heatmap x.png",
        "compare a.exr missing.exr --heatmap x.png",
        "compare out.txt b.exr --heatmap x.png",
        "compare a.exr b.exr --heatmap /nonexistent-dir/x.png",
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        assert_int_equal(run(bad[k]), 2);
        read_file("err.txt", buf, sizeof buf);
        assert_true(strlen(buf) > 0);
        assert_true(strchr(buf, '\n') == buf + strlen(buf) - 1);
        assert_false(exists("x.png"));
    }
    /* images of different sizes */
    illum_image c;
    float *pc = flat_image(3, 4, 0.5f, &c);
    path_in(p, sizeof p, "c.exr");
    assert_int_equal(illum_image_write_exr(&c, p, NULL), ILLUM_OK);
    assert_int_equal(run("compare a.exr c.exr"), 2);
    free(pa), free(pb), free(pc);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_paths),
        cmocka_unit_test(test_known_errors),
        cmocka_unit_test(test_worst_pixels),
        cmocka_unit_test(test_identical_and_empty),
        cmocka_unit_test(test_inf_and_nan),
        cmocka_unit_test(test_exr_round_trip),
        cmocka_unit_test(test_heatmap_file),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
