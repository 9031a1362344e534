/*
 * test_exr — illum_image_write_exr, checked by reading the file back with
 * OpenEXRCore's reading API: channel list and types, compression (ZIP,
 * 16 lines a chunk, chunks actually compressed), windows, line order,
 * pixels bit for bit (float) or as our half conversion of them (half), the
 * Z channel, exposure and clamp; failed writes leave no file. Error paths
 * first. Then every compression, read back by OpenEXRCore (this test's
 * reader and illum_image_read_exr) and by OpenEXR's C++ library (its C
 * API, ImfCRgbaFile.h: a reader of its own, which in OpenEXR 3.1 does not
 * go through OpenEXRCore), and the same bytes whatever the thread count.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "support.h"

#include "illum/illum.h"
#include "image.h"

#include <ImfCRgbaFile.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <openexr.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- Helpers ------------------------------------------------------------- */

static uint64_t rng_state = 0x9e3779b97f4a7c15u;

static uint64_t rng(void) { return support_rand_u64(&rng_state); }

/* Any float: random bit patterns, with the special values mixed in. */
static float any_float(void) {
    static const uint32_t specials[] = {0x7fc00000u, 0xffc00001u, 0x7f800001u, 0x7f800000u,
                                        0xff800000u, 0x00000001u, 0x80000000u, 0x477ff000u,
                                        0x33000000u, 0x3f800000u};
    uint64_t r = rng();
    uint32_t bits = (r % 8 == 0) ? specials[(r >> 8) % (sizeof specials / sizeof specials[0])]
                                 : (uint32_t)(r >> 32);
    float f;
    memcpy(&f, &bits, sizeof f);
    return f;
}

typedef struct pixels {
    illum_image image;
    float *rgba, *depth;
} pixels;

static pixels make_pixels(int w, int h, bool with_depth) {
    pixels p;
    size_t n = (size_t)w * (size_t)h;
    p.rgba = malloc(n * 4 * sizeof(float));
    p.depth = with_depth ? malloc(n * sizeof(float)) : NULL;
    assert_non_null(p.rgba);
    if (with_depth) assert_non_null(p.depth);
    p.image = (illum_image){.width = w, .height = h, .rgba = p.rgba, .depth = p.depth};
    return p;
}

static void free_pixels(pixels *p) {
    free(p->rgba);
    free(p->depth);
}

/* What reading the file back gives. Planes are in R G B A Z order, each
 * w · h values of the channel's file type (2 or 4 bytes). */
enum { R_, G_, B_, A_, Z_, NCH };

typedef struct readback {
    int parts;
    exr_storage_t storage;
    int channels;
    char names[8][8];
    exr_pixel_type_t types[8];
    int x_sampling[8], y_sampling[8];
    exr_compression_t compression;
    exr_lineorder_t lineorder;
    exr_attr_box2i_t data_window, display_window;
    int32_t lines_per_chunk, chunk_count;
    int chunks_compressed, chunks_total; /* packed < unpacked */
    int width, height;
    unsigned char *plane[NCH];
    int bytes[NCH];
} readback;

static int plane_of(const char *name) {
    static const char *const names[NCH] = {"R", "G", "B", "A", "Z"};
    for (int i = 0; i < NCH; i++)
        if (!strcmp(name, names[i])) return i;
    return -1;
}

static void read_exr(const char *path, readback *rb) {
    memset(rb, 0, sizeof *rb);
    exr_context_t ctx = NULL;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    assert_int_equal(exr_start_read(&ctx, path, &init), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_count(ctx, &rb->parts), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_storage(ctx, 0, &rb->storage), EXR_ERR_SUCCESS);

    const exr_attr_chlist_t *cl = NULL;
    assert_int_equal(exr_get_channels(ctx, 0, &cl), EXR_ERR_SUCCESS);
    assert_true(cl->num_channels <= 8);
    rb->channels = cl->num_channels;
    for (int i = 0; i < cl->num_channels; i++) {
        snprintf(rb->names[i], sizeof rb->names[i], "%s", cl->entries[i].name.str);
        rb->types[i] = cl->entries[i].pixel_type;
        rb->x_sampling[i] = cl->entries[i].x_sampling;
        rb->y_sampling[i] = cl->entries[i].y_sampling;
    }
    assert_int_equal(exr_get_compression(ctx, 0, &rb->compression), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_lineorder(ctx, 0, &rb->lineorder), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_data_window(ctx, 0, &rb->data_window), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_display_window(ctx, 0, &rb->display_window), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_scanlines_per_chunk(ctx, 0, &rb->lines_per_chunk), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_chunk_count(ctx, 0, &rb->chunk_count), EXR_ERR_SUCCESS);

    exr_attr_box2i_t dw = rb->data_window;
    rb->width = dw.max.x - dw.min.x + 1;
    rb->height = dw.max.y - dw.min.y + 1;
    size_t n = (size_t)rb->width * (size_t)rb->height;
    for (int i = 0; i < cl->num_channels; i++) {
        int p = plane_of(cl->entries[i].name.str);
        assert_true(p >= 0);
        rb->bytes[p] = cl->entries[i].pixel_type == EXR_PIXEL_HALF ? 2 : 4;
        rb->plane[p] = calloc(n, (size_t)rb->bytes[p]);
        assert_non_null(rb->plane[p]);
    }

    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    bool started = false;
    for (int y = dw.min.y; y <= dw.max.y; y += rb->lines_per_chunk) {
        exr_chunk_info_t ci;
        assert_int_equal(exr_read_scanline_chunk_info(ctx, 0, y, &ci), EXR_ERR_SUCCESS);
        rb->chunks_total++;
        if (ci.packed_size < ci.unpacked_size) rb->chunks_compressed++;
        if (!started) {
            assert_int_equal(exr_decoding_initialize(ctx, 0, &ci, &dec), EXR_ERR_SUCCESS);
        } else {
            assert_int_equal(exr_decoding_update(ctx, 0, &ci, &dec), EXR_ERR_SUCCESS);
        }
        for (int c = 0; c < dec.channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            int p = plane_of(ch->channel_name);
            assert_true(p >= 0);
            int b = rb->bytes[p];
            ch->decode_to_ptr = rb->plane[p] + (size_t)(y - dw.min.y) * (size_t)rb->width * (size_t)b;
            ch->user_pixel_stride = b;
            ch->user_line_stride = b * rb->width;
            ch->user_bytes_per_element = (int16_t)b;
            ch->user_data_type = (uint16_t)(b == 2 ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT);
        }
        if (!started) {
            assert_int_equal(exr_decoding_choose_default_routines(ctx, 0, &dec), EXR_ERR_SUCCESS);
            started = true;
        }
        assert_int_equal(exr_decoding_run(ctx, 0, &dec), EXR_ERR_SUCCESS);
    }
    if (started) exr_decoding_destroy(ctx, &dec);
    assert_int_equal(exr_finish(&ctx), EXR_ERR_SUCCESS);
}

static void free_readback(readback *rb) {
    for (int i = 0; i < NCH; i++) free(rb->plane[i]);
}

static uint32_t f32_at(const readback *rb, int p, size_t i) {
    uint32_t u;
    assert_int_equal(rb->bytes[p], 4);
    memcpy(&u, rb->plane[p] + 4 * i, 4);
    return u;
}

static uint16_t f16_at(const readback *rb, int p, size_t i) {
    uint16_t u;
    assert_int_equal(rb->bytes[p], 2);
    memcpy(&u, rb->plane[p] + 2 * i, 2);
    return u;
}

static uint32_t bits(float f) {
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* Each compression: OpenEXRCore's value (the C++ library's is the same
 * number) and the lines of a chunk the format gives it. */
static const struct {
    illum_compression compression;
    exr_compression_t exr;
    int lines;
} compressions[] = {
    {ILLUM_COMPRESSION_NONE, EXR_COMPRESSION_NONE, 1}, {ILLUM_COMPRESSION_RLE, EXR_COMPRESSION_RLE, 1},
    {ILLUM_COMPRESSION_ZIPS, EXR_COMPRESSION_ZIPS, 1}, {ILLUM_COMPRESSION_ZIP, EXR_COMPRESSION_ZIP, 16},
    {ILLUM_COMPRESSION_PIZ, EXR_COMPRESSION_PIZ, 32},
};
enum { NCOMP = sizeof compressions / sizeof compressions[0] };

static void check_layout_of(const readback *rb, int w, int h, bool depth, exr_pixel_type_t colour,
                            exr_compression_t compression, int lines) {
    assert_int_equal(rb->parts, 1);
    assert_int_equal(rb->storage, EXR_STORAGE_SCANLINE);
    assert_int_equal(rb->compression, compression);
    assert_int_equal(rb->lineorder, EXR_LINEORDER_INCREASING_Y);
    assert_int_equal(rb->lines_per_chunk, lines);
    assert_int_equal(rb->chunk_count, (h + lines - 1) / lines);
    assert_int_equal(rb->chunks_total, (h + lines - 1) / lines);
    assert_int_equal(rb->data_window.min.x, 0);
    assert_int_equal(rb->data_window.min.y, 0);
    assert_int_equal(rb->data_window.max.x, w - 1);
    assert_int_equal(rb->data_window.max.y, h - 1);
    assert_int_equal(rb->display_window.max.x, w - 1);
    assert_int_equal(rb->display_window.max.y, h - 1);
    /* Sorted in the file: A B G R (Z). */
    static const char *const order[5] = {"A", "B", "G", "R", "Z"};
    assert_int_equal(rb->channels, depth ? 5 : 4);
    for (int i = 0; i < rb->channels; i++) {
        assert_string_equal(rb->names[i], order[i]);
        assert_int_equal(rb->types[i], i == 4 ? EXR_PIXEL_FLOAT : colour);
        assert_int_equal(rb->x_sampling[i], 1);
        assert_int_equal(rb->y_sampling[i], 1);
    }
}

/* The default: ZIP, 16 lines. */
static void check_layout(const readback *rb, int w, int h, bool depth, exr_pixel_type_t colour) {
    check_layout_of(rb, w, h, depth, colour, EXR_COMPRESSION_ZIP, 16);
}

/* ---- Error paths --------------------------------------------------------- */

static void test_exr_invalid_arguments(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/out.exr", dir);
    pixels p = make_pixels(4, 4, false);
    for (int i = 0; i < 16 * 4; i++) p.rgba[i] = 0.5f;
    support_log log = {0};
    illum_output_options opt = {.logger = {support_log_fn, &log}};

    /* a NULL image or path is asserted (tests/test_api.c); an image without pixels is not */
    illum_image nopix = {.width = 4, .height = 4};
    assert_int_equal(illum_image_write_exr(&nopix, path, &opt), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(log.count, 1);
    assert_int_equal(illum_image_write_exr(&p.image, "", &opt), ILLUM_INVALID_ARGUMENT);

    /* Depth asked for, none in the image. */
    opt.depth = true;
    assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last, path));
    opt.depth = false;

    illum_image bad = p.image;
    bad.width = 0;
    assert_int_equal(illum_image_write_exr(&bad, path, &opt), ILLUM_INVALID_ARGUMENT);
    bad = p.image;
    bad.rgba = NULL;
    assert_int_equal(illum_image_write_exr(&bad, path, &opt), ILLUM_INVALID_ARGUMENT);
    opt.exposure = NAN;
    assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_INVALID_ARGUMENT);

    assert_int_equal(support_count_entries(dir), 0);
    free_pixels(&p);
    support_remove_dir(dir);
}

static void expect_io_error(const illum_image *image, const char *path, const char *dir) {
    support_log log = {0};
    illum_output_options opt = {.logger = {support_log_fn, &log}};
    int before = dir ? support_count_entries(dir) : 0;
    assert_int_equal(illum_image_write_exr(image, path, &opt), ILLUM_IO_ERROR);
    assert_int_equal(log.count, 1);
    assert_non_null(strstr(log.last, path));
    assert_null(strchr(log.last, '\n'));
    if (dir) assert_int_equal(support_count_entries(dir), before);
    /* And quietly without a logger. */
    assert_int_equal(illum_image_write_exr(image, path, NULL), ILLUM_IO_ERROR);
    if (dir) assert_int_equal(support_count_entries(dir), before);
}

static void test_exr_io_errors(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    pixels p = make_pixels(8, 8, false);
    for (int i = 0; i < 64 * 4; i++) p.rgba[i] = 0.25f;

    /* The path is a folder. */
    snprintf(path, sizeof path, "%s/sub", dir);
    assert_int_equal(mkdir(path, 0755), 0);
    expect_io_error(&p.image, path, dir);
    assert_int_equal(support_count_entries(path), 0);

    /* A folder that does not exist. */
    snprintf(path, sizeof path, "%s/missing/out.exr", dir);
    expect_io_error(&p.image, path, dir);
    assert_false(support_exists(path));

    /* Nothing can be created under /proc, even by root. */
    expect_io_error(&p.image, "/proc/illum_test_out.exr", NULL);
    assert_false(support_exists("/proc/illum_test_out.exr"));

    /* A read-only folder (permissions do not stop root). */
    if (geteuid() != 0) {
        char ro[128];
        snprintf(ro, sizeof ro, "%s/ro", dir);
        assert_int_equal(mkdir(ro, 0555), 0);
        snprintf(path, sizeof path, "%s/out.exr", ro);
        expect_io_error(&p.image, path, ro);
        assert_int_equal(support_count_entries(ro), 0);
        rmdir(ro);
    }

    free_pixels(&p);
    support_remove_dir(dir);
}

/* The disk fills up half way: RLIMIT_FSIZE makes writes beyond a size
 * fail (EFBIG), as a full disk does (ENOSPC). */
static void test_exr_write_fails_midway(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/big.exr", dir);
    pixels p = make_pixels(256, 256, true);
    for (size_t i = 0; i < 256 * 256 * 4; i++) p.rgba[i] = any_float();
    for (size_t i = 0; i < 256 * 256; i++) p.depth[i] = any_float();

    struct rlimit old;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    if (old.rlim_max != RLIM_INFINITY && old.rlim_max < 64 * 1024) skip();
    void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = old;
    small.rlim_cur = 64 * 1024;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);

    support_log log = {0};
    illum_output_options opt = {.float32 = true, .depth = true, .logger = {support_log_fn, &log}};
    illum_result r = illum_image_write_exr(&p.image, path, &opt);

    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, old_handler);

    assert_int_equal(r, ILLUM_IO_ERROR);
    assert_int_equal(log.count, 1);
    assert_non_null(strstr(log.last, path));
    assert_non_null(strstr(log.last, "large")); /* "File too large" */
    assert_int_equal(support_count_entries(dir), 0);

    /* With the limit lifted the same image writes. */
    assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
    assert_int_equal(support_count_entries(dir), 1);

    /* A failed write over an existing file leaves that file as it was
     * (the new one never got its name). */
    struct stat before;
    assert_int_equal(stat(path, &before), 0);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    old_handler = signal(SIGXFSZ, SIG_IGN);
    opt.float32 = false;
    r = illum_image_write_exr(&p.image, path, &opt);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, old_handler);
    assert_int_equal(r, ILLUM_IO_ERROR);
    assert_int_equal(support_count_entries(dir), 1);
    struct stat after;
    assert_int_equal(stat(path, &after), 0);
    assert_int_equal(after.st_size, before.st_size);
    assert_int_equal(after.st_ino, before.st_ino);
    readback rb;
    read_exr(path, &rb);
    check_layout(&rb, 256, 256, true, EXR_PIXEL_FLOAT); /* still the float file */
    free_readback(&rb);

    free_pixels(&p);
    support_remove_dir(dir);
}

/* ---- Round trips ----------------------------------------------------------- */

/* float32: every value comes back bit for bit, NaN payloads included;
 * rows are where they were (row 0 first); Z too. Sizes that do not fill
 * the last chunk. */
static void test_exr_float_bit_exact(void **state) {
    (void)state;
    static const int sizes[][2] = {{13, 37}, {1, 1}, {5, 16}, {64, 17}, {3, 33}};
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/float.exr", dir);
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        int w = sizes[s][0], h = sizes[s][1];
        pixels p = make_pixels(w, h, true);
        size_t n = (size_t)w * (size_t)h;
        for (size_t i = 0; i < n * 4; i++) p.rgba[i] = any_float();
        for (size_t i = 0; i < n; i++) p.depth[i] = (i % 5 == 0) ? INFINITY : any_float();
        p.rgba[0] = 1.0f; /* marks the top-left pixel */

        illum_output_options opt = {.float32 = true, .depth = true};
        assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
        assert_int_equal(support_count_entries(dir), 1);

        readback rb;
        read_exr(path, &rb);
        check_layout(&rb, w, h, true, EXR_PIXEL_FLOAT);
        for (size_t i = 0; i < n; i++) {
            for (int c = 0; c < 4; c++)
                if (f32_at(&rb, c, i) != bits(p.rgba[4 * i + (size_t)c]))
                    fail_msg("%dx%d pixel %zu channel %d: 0x%08x, wrote 0x%08x", w, h, i, c,
                             f32_at(&rb, c, i), bits(p.rgba[4 * i + (size_t)c]));
            assert_int_equal(f32_at(&rb, Z_, i), bits(p.depth[i]));
        }
        assert_int_equal(f32_at(&rb, R_, 0), 0x3f800000u);
        free_readback(&rb);
        free_pixels(&p);
    }
    support_remove_dir(dir);
}

/* Chunks whose deflated size comes out exactly as long as the raw one
 * must still read back (OpenEXRCore 3.1.5 stores such chunks corrupt,
 * see exr.c): many small float images with more and more repetition, so
 * that the deflated size sweeps across the raw size. */
static void test_exr_incompressible_chunks(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/noise.exr", dir);
    static const uint32_t common[] = {0x3f800000u, 0x00000000u, 0x7f800000u, 0x3f000000u};
    int raw_chunks = 0;
    for (int trial = 0; trial < 400; trial++) {
        int w = 5 + trial % 11, h = 16;
        size_t n = (size_t)w * (size_t)h;
        pixels p = make_pixels(w, h, false);
        uint64_t repeat = (uint64_t)(trial % 40); /* in 1/128 */
        for (size_t i = 0; i < n * 4; i++) {
            uint64_t r = rng();
            uint32_t b = (r % 128 < repeat) ? common[(r >> 8) % 4] : (uint32_t)(r >> 32);
            memcpy(&p.rgba[i], &b, 4);
        }
        illum_output_options opt = {.float32 = true};
        assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
        readback rb;
        read_exr(path, &rb);
        raw_chunks += rb.chunks_total - rb.chunks_compressed;
        for (size_t i = 0; i < n; i++)
            for (int c = 0; c < 4; c++)
                if (f32_at(&rb, c, i) != bits(p.rgba[4 * i + (size_t)c]))
                    fail_msg("trial %d (%dx%d): pixel %zu channel %d differs", trial, w, h, i, c);
        free_readback(&rb);
        free_pixels(&p);
    }
    assert_true(raw_chunks > 0); /* the sweep did reach incompressible chunks */
    support_remove_dir(dir);
}

/* Default options (NULL): half RGBA, no Z, EV 0, no clamp; each value is
 * our round-to-nearest-even half of the float. */
static void test_exr_half_default(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/half.exr", dir);
    int w = 19, h = 21;
    pixels p = make_pixels(w, h, true); /* depth present but not asked for */
    size_t n = (size_t)w * (size_t)h;
    for (size_t i = 0; i < n * 4; i++) p.rgba[i] = any_float();
    for (size_t i = 0; i < n; i++) p.depth[i] = 1.0f;
    /* Known values in the first pixels. */
    const float known[] = {1.0f, 65504.0f, 65520.0f, 0x1p-24f, 0x1p-25f, 0x3p-25f, -0.0f, NAN,
                           70000.0f, -1e6f, 2.0f, 0.5f};
    const uint16_t expect[] = {0x3c00, 0x7bff, 0x7c00, 0x0001, 0x0000, 0x0002, 0x8000, 0,
                               0x7c00, 0xfc00, 0x4000, 0x3800};
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) p.rgba[i] = known[i];

    assert_int_equal(illum_image_write_exr(&p.image, path, NULL), ILLUM_OK);
    readback rb;
    read_exr(path, &rb);
    check_layout(&rb, w, h, false, EXR_PIXEL_HALF);
    assert_null(rb.plane[Z_]);
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 4; c++) {
            float v = p.rgba[4 * i + (size_t)c];
            uint16_t got = f16_at(&rb, c, i);
            if (isnan(v)) {
                assert_int_equal(got & 0x7c00, 0x7c00);
                assert_true((got & 0x3ff) != 0);
            } else if (got != image_float_to_half(v)) {
                fail_msg("pixel %zu channel %d: 0x%04x for %a, expected 0x%04x", i, c, got,
                         (double)v, image_float_to_half(v));
            }
        }
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) {
        uint16_t got = f16_at(&rb, (int)(i % 4), i / 4);
        if (isnan(known[i])) assert_true((got & 0x7c00) == 0x7c00 && (got & 0x3ff));
        else assert_int_equal(got, expect[i]);
    }
    free_readback(&rb);
    free_pixels(&p);
    support_remove_dir(dir);
}

/* Half colour with the Z channel: Z stays 32-bit float. */
static void test_exr_half_with_depth(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/z.exr", dir);
    int w = 7, h = 18;
    pixels p = make_pixels(w, h, true);
    size_t n = (size_t)w * (size_t)h;
    for (size_t i = 0; i < n; i++) {
        for (int c = 0; c < 3; c++) p.rgba[4 * i + (size_t)c] = (float)i / (float)n;
        p.rgba[4 * i + 3] = (i % 3) ? 1.0f : 0.0f;
        p.depth[i] = (i % 3) ? 1.0f + (float)i * 0.001953125f : INFINITY;
    }
    p.depth[1] = 1.0000001f; /* not representable in half */
    illum_output_options opt = {.depth = true};
    assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
    readback rb;
    read_exr(path, &rb);
    check_layout(&rb, w, h, true, EXR_PIXEL_HALF);
    for (size_t i = 0; i < n; i++) {
        assert_int_equal(f32_at(&rb, Z_, i), bits(p.depth[i]));
        assert_int_equal(f16_at(&rb, A_, i), (i % 3) ? 0x3c00 : 0x0000);
        assert_int_equal(f16_at(&rb, G_, i), image_float_to_half(p.rgba[4 * i + 1]));
    }
    free_readback(&rb);
    free_pixels(&p);
    support_remove_dir(dir);
}

/* Exposure multiplies RGB only; the clamp comes after it; A and Z are
 * untouched by both. NaN stays NaN under the clamp. */
static void test_exr_exposure_and_clamp(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/ev.exr", dir);
    int w = 6, h = 3;
    pixels p = make_pixels(w, h, true);
    const float vals[] = {0.0f, 0.1f, 0.2f, 0.25f, 0.3f, 1.0f, 2.0f, -0.5f, 1e30f, INFINITY,
                          -INFINITY, NAN, 0.125f, 0.24f, 0.26f, 3.0f, 0.01f, 0.2499f};
    for (size_t i = 0; i < 18; i++) {
        for (int c = 0; c < 3; c++) p.rgba[4 * i + (size_t)c] = vals[(i + (size_t)c) % 18];
        p.rgba[4 * i + 3] = 1.5f; /* A beyond 1: neither exposed nor clamped */
        p.depth[i] = 7.0f + (float)i;
    }
    for (int clamp = 0; clamp < 2; clamp++) {
        illum_output_options opt = {.exposure = 2.0f, .clamp = clamp, .float32 = true, .depth = true};
        assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
        readback rb;
        read_exr(path, &rb);
        for (size_t i = 0; i < 18; i++) {
            for (int c = 0; c < 3; c++) {
                float v = p.rgba[4 * i + (size_t)c] * 4.0f; /* × 2^2, exact */
                if (clamp && v < 0.0f) v = 0.0f;
                if (clamp && v > 1.0f) v = 1.0f;
                uint32_t got = f32_at(&rb, c, i);
                if (isnan(v)) {
                    float g;
                    memcpy(&g, &got, 4);
                    assert_true(isnan(g));
                } else {
                    assert_int_equal(got, bits(v));
                }
            }
            assert_int_equal(f32_at(&rb, A_, i), bits(1.5f));
            assert_int_equal(f32_at(&rb, Z_, i), bits(7.0f + (float)i));
        }
        free_readback(&rb);
    }

    /* A fractional EV in half: the exposed value is rounded once, from
     * double. */
    illum_output_options frac = {.exposure = 0.37f};
    assert_int_equal(illum_image_write_exr(&p.image, path, &frac), ILLUM_OK);
    readback rf;
    read_exr(path, &rf);
    for (size_t i = 0; i < 18; i++)
        for (int c = 0; c < 3; c++) {
            float v = p.rgba[4 * i + (size_t)c];
            if (isnan(v)) continue;
            assert_int_equal(f16_at(&rf, c, i), image_double_to_half((double)v * exp2(0.37f)));
        }
    free_readback(&rf);

    /* In half: the conversion comes after exposure and clamp. */
    illum_output_options opt = {.exposure = -1.0f, .clamp = true};
    assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
    readback rb;
    read_exr(path, &rb);
    for (size_t i = 0; i < 18; i++) {
        float v = p.rgba[4 * i] * 0.5f;
        if (v < 0.0f) v = 0.0f;
        if (v > 1.0f) v = 1.0f;
        if (!isnan(v)) assert_int_equal(f16_at(&rb, R_, i), image_float_to_half(v));
        assert_int_equal(f16_at(&rb, A_, i), 0x3e00); /* 1.5 */
    }
    free_readback(&rb);
    free_pixels(&p);
    support_remove_dir(dir);
}

/* ZIP is really applied: a smooth image compresses in every chunk. An
 * existing file is replaced, and no temporary is left. */
static void test_exr_zip_and_replace(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/smooth.exr", dir);
    FILE *old = fopen(path, "wb");
    assert_non_null(old);
    fputs("not an exr", old);
    fclose(old);

    int w = 64, h = 64;
    pixels p = make_pixels(w, h, false);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float *px = p.rgba + 4 * ((size_t)y * (size_t)w + (size_t)x);
            px[0] = (float)x / 64.0f;
            px[1] = (float)y / 64.0f;
            px[2] = 0.5f;
            px[3] = 1.0f;
        }
    assert_int_equal(illum_image_write_exr(&p.image, path, NULL), ILLUM_OK);
    assert_int_equal(support_count_entries(dir), 1);
    readback rb;
    read_exr(path, &rb);
    check_layout(&rb, w, h, false, EXR_PIXEL_HALF);
    assert_int_equal(rb.chunks_total, 4);
    assert_int_equal(rb.chunks_compressed, 4);
    /* Row 0 is the top: G = y / 64 row by row. */
    for (int y = 0; y < h; y++)
        assert_int_equal(f16_at(&rb, G_, (size_t)y * (size_t)w + 5),
                         image_float_to_half((float)y / 64.0f));
    free_readback(&rb);
    free_pixels(&p);
    support_remove_dir(dir);
}

/* ---- Every compression, two readers, any thread count ---------------------- */

/* OpenEXR's C++ library reading the file: the compression its header
 * names, the data window, and RGBA as half (w · h · 4 values). */
static void read_imf(const char *path, int w, int h, int compression, uint16_t *rgba) {
    ImfInputFile *f = ImfOpenInputFile(path);
    if (!f) fail_msg("libOpenEXR cannot open %s: %s", path, ImfErrorMessage());
    const ImfHeader *hd = ImfInputHeader(f);
    int x0, y0, x1, y1;
    ImfHeaderDataWindow(hd, &x0, &y0, &x1, &y1);
    assert_int_equal(x0, 0), assert_int_equal(y0, 0);
    assert_int_equal(x1, w - 1), assert_int_equal(y1, h - 1);
    assert_int_equal(ImfHeaderCompression(hd), compression);
    assert_int_equal(ImfHeaderLineOrder(hd), IMF_INCREASING_Y);
    ImfRgba *px = calloc((size_t)w * (size_t)h, sizeof *px);
    assert_non_null(px);
    if (!ImfInputSetFrameBuffer(f, px, 1, (size_t)w) || !ImfInputReadPixels(f, 0, h - 1))
        fail_msg("libOpenEXR cannot read %s: %s", path, ImfErrorMessage());
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++) {
        rgba[4 * i] = px[i].r, rgba[4 * i + 1] = px[i].g;
        rgba[4 * i + 2] = px[i].b, rgba[4 * i + 3] = px[i].a;
    }
    free(px);
    assert_int_equal(ImfCloseInputFile(f), 1);
}

/* An image for the compressions: smooth areas (what the compressors are
 * for), runs of one value (RLE's case) and some random values with the
 * specials. Half of the pixels hold values a half represents exactly. */
static pixels compression_pixels(int w, int h) {
    pixels p = make_pixels(w, h, true);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * (size_t)w + (size_t)x;
            float *px = p.rgba + 4 * i;
            int kind = (x / 8 + y / 5) % 6; /* 2 … 5: smooth */
            for (int c = 0; c < 4; c++) {
                if (kind == 0) px[c] = any_float();
                else if (kind == 1) px[c] = c == 3 ? 1.0f : 0.25f * (float)c;
                else px[c] = (float)(x + c) / (float)w + (float)y * 0.01f;
                if ((x + y) % 2) px[c] = image_half_to_float(image_float_to_half(px[c]));
            }
            p.depth[i] = kind == 0 ? any_float() : kind == 1 ? INFINITY : 2.0f + (float)x * 0.125f;
        }
    return p;
}

/* Every compression, half and float, with and without Z: OpenEXRCore
 * (this test's reader, bit for bit, and illum_image_read_exr) and the C++
 * library read the same pixels. */
static void test_exr_every_compression(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/c.exr", dir);
    const int w = 67, h = 45; /* PIZ's 32-line chunks: one whole, one short */
    pixels p = compression_pixels(w, h);
    size_t n = (size_t)w * (size_t)h;
    uint16_t *imf = malloc(n * 4 * sizeof *imf);
    assert_non_null(imf);
    for (int k = 0; k < NCOMP; k++)
        for (int variant = 0; variant < 3; variant++) {
            bool float32 = variant == 2, depth = variant != 0;
            illum_output_options opt = {.compression = compressions[k].compression,
                                        .float32 = float32, .depth = depth, .threads = 2};
            assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
            readback rb;
            read_exr(path, &rb);
            check_layout_of(&rb, w, h, depth, float32 ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF,
                            compressions[k].exr, compressions[k].lines);
            illum_image back;
            assert_int_equal(illum_image_read_exr(path, NULL, &back), ILLUM_OK);
            read_imf(path, w, h, (int)compressions[k].exr, imf);
            for (size_t i = 0; i < n; i++) {
                for (int c = 0; c < 4; c++) {
                    float v = p.rgba[4 * i + (size_t)c];
                    uint16_t half = image_float_to_half(v);
                    float expect = float32 ? v : image_half_to_float(half);
                    if (float32) assert_int_equal(f32_at(&rb, c, i), bits(v));
                    else assert_int_equal(f16_at(&rb, c, i), half);
                    if (bits(back.rgba[4 * i + (size_t)c]) != bits(expect))
                        fail_msg("%s, variant %d: illum_image_read_exr pixel %zu channel %d",
                                 illum_compression_name(compressions[k].compression), variant, i, c);
                    /* the C++ reader converts float to half itself: only
                     * where that is exact */
                    if ((!float32 || image_half_to_float(half) == v) && imf[4 * i + (size_t)c] != half)
                        fail_msg("%s, variant %d: libOpenEXR pixel %zu channel %d: 0x%04x, wrote 0x%04x",
                                 illum_compression_name(compressions[k].compression), variant, i, c,
                                 imf[4 * i + (size_t)c], half);
                }
                if (depth) {
                    assert_int_equal(f32_at(&rb, Z_, i), bits(p.depth[i]));
                    assert_int_equal(bits(back.depth[i]), bits(p.depth[i]));
                }
            }
            if (!depth) assert_null(back.depth);
            /* the compressors did compress (the raw chunks of none aside) */
            if (compressions[k].compression != ILLUM_COMPRESSION_NONE && rb.chunks_compressed == 0)
                fail_msg("%s, variant %d: no chunk compressed",
                         illum_compression_name(compressions[k].compression), variant);
            illum_image_release(&back);
            free_readback(&rb);
        }
    free(imf);
    free_pixels(&p);
    support_remove_dir(dir);
}

/* The bytes of a file do not depend on the threads that compressed it;
 * threads and zip_level out of range are refused. */
static void test_exr_threads_same_bytes(void **state) {
    (void)state;
    char dir[64], path[256];
    support_temp_dir("exr", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/t.exr", dir);
    pixels p = compression_pixels(131, 150);
    for (int k = 0; k < NCOMP; k++)
        for (int variant = 0; variant < 2; variant++) {
            illum_output_options opt = {.compression = compressions[k].compression,
                                        .float32 = variant, .depth = variant, .zip_level = 3 * variant,
                                        .threads = 1};
            assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
            size_t n1 = 0, nk = 0;
            unsigned char *one = support_read_file(path, &n1);
            static const int threads[] = {2, 3, 5, 8, 0};
            for (size_t t = 0; t < sizeof threads / sizeof threads[0]; t++) {
                opt.threads = threads[t];
                assert_int_equal(illum_image_write_exr(&p.image, path, &opt), ILLUM_OK);
                unsigned char *many = support_read_file(path, &nk);
                if (nk != n1 || memcmp(one, many, n1) != 0)
                    fail_msg("%s: %d threads give other bytes than 1",
                             illum_compression_name(compressions[k].compression), threads[t]);
                free(many);
            }
            free(one);
        }
    /* a zlib level changes ZIP's bytes (so the option is applied) */
    illum_output_options a = {.zip_level = 1}, b = {.zip_level = 9};
    size_t na, nb;
    assert_int_equal(illum_image_write_exr(&p.image, path, &a), ILLUM_OK);
    unsigned char *fa = support_read_file(path, &na);
    assert_int_equal(illum_image_write_exr(&p.image, path, &b), ILLUM_OK);
    unsigned char *fb = support_read_file(path, &nb);
    assert_true(na != nb || memcmp(fa, fb, na) != 0);
    free(fa), free(fb);

    support_log log = {0};
    illum_output_options bad[] = {{.threads = -1}, {.threads = 33}, {.zip_level = 10},
                                  {.compression = ILLUM_COMPRESSION_COUNT}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        bad[i].logger = support_logger(&log);
        assert_int_equal(illum_image_write_exr(&p.image, path, &bad[i]), ILLUM_INVALID_ARGUMENT);
    }
    assert_int_equal(log.count, 4);
    free_pixels(&p);
    support_remove_dir(dir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exr_invalid_arguments),
        cmocka_unit_test(test_exr_io_errors),
        cmocka_unit_test(test_exr_write_fails_midway),
        cmocka_unit_test(test_exr_float_bit_exact),
        cmocka_unit_test(test_exr_incompressible_chunks),
        cmocka_unit_test(test_exr_half_default),
        cmocka_unit_test(test_exr_half_with_depth),
        cmocka_unit_test(test_exr_exposure_and_clamp),
        cmocka_unit_test(test_exr_zip_and_replace),
        cmocka_unit_test(test_exr_every_compression),
        cmocka_unit_test(test_exr_threads_same_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
