/*
 * test_stream — the streamed writers (illum_image_stream_*): a file
 * streamed band by band is the file the whole-image writer makes, byte for
 * byte — bands of any height (not aligned to the chunks), delivered out of
 * order and from several threads at once, EXR in every compression, half
 * and float, with Z, and PNG; then through a renderer's band callback,
 * with SSAA and Z, on several thread counts, against the renderer's whole
 * image written afterwards. A stream that fails (a row missing or
 * delivered twice, a band of the wrong size, a full disk, discard) leaves
 * no file and says why.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "support.h"

#include "illum/illum.h"

#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

static uint64_t rng_state = 0x243f6a8885a308d3u;

static uint64_t rng(void) { return support_rand_u64(&rng_state); }

typedef struct frame {
    illum_image image;
    float *rgba, *depth;
} frame;

/* A picture with smooth parts, flat parts and noise, and Z. */
static frame make_frame(int w, int h) {
    frame f;
    size_t n = (size_t)w * (size_t)h;
    f.rgba = malloc(n * 4 * sizeof(float));
    f.depth = malloc(n * sizeof(float));
    assert_non_null(f.rgba);
    assert_non_null(f.depth);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * (size_t)w + (size_t)x;
            int kind = (x / 7 + y / 3) % 4;
            for (int c = 0; c < 4; c++) {
                float v = (float)(x * (c + 1)) / (float)w + (float)y / (float)h;
                if (kind == 0) v = (float)(rng() % 100000) / 25000.0f - 1.0f;
                if (kind == 1) v = c == 3 ? 0.0f : 0.125f;
                f.rgba[4 * i + (size_t)c] = v;
            }
            f.depth[i] = kind == 1 ? INFINITY : 1.0f + (float)(x + y) * 0.01f;
        }
    f.image = (illum_image){.width = w, .height = h, .rgba = f.rgba, .depth = f.depth};
    return f;
}

static void free_frame(frame *f) {
    free(f->rgba);
    free(f->depth);
}

/* Bands: rows [b[i], b[i+1]), heights 1 … max_rows, in a shuffled order. */
typedef struct bands {
    int count;
    int y0[4096], y1[4096];
} bands;

static void make_bands(int h, int max_rows, bool shuffle, bands *b) {
    b->count = 0;
    for (int y = 0; y < h;) {
        int rows = 1 + (int)(rng() % (uint64_t)max_rows);
        if (y + rows > h) rows = h - y;
        b->y0[b->count] = y, b->y1[b->count] = y + rows;
        b->count++;
        y += rows;
    }
    for (int i = b->count - 1; shuffle && i > 0; i--) {
        int j = (int)(rng() % (uint64_t)(i + 1));
        int t0 = b->y0[i], t1 = b->y1[i];
        b->y0[i] = b->y0[j], b->y1[i] = b->y1[j];
        b->y0[j] = t0, b->y1[j] = t1;
    }
}

static illum_image band_of(const illum_image *im, int y0, int y1) {
    size_t w = (size_t)im->width;
    return (illum_image){.width = im->width, .height = y1 - y0, .rgba = im->rgba + (size_t)y0 * w * 4,
                         .depth = im->depth ? im->depth + (size_t)y0 * w : NULL};
}

/* Several threads taking the bands in their order. */
typedef struct feed {
    const illum_image *image;
    const bands *b;
    illum_image_stream *streams[2];
    atomic_int next;
} feed;

static void *feeder(void *arg) {
    feed *f = arg;
    for (int k; (k = atomic_fetch_add(&f->next, 1)) < f->b->count;) {
        illum_image band = band_of(f->image, f->b->y0[k], f->b->y1[k]);
        for (int s = 0; s < 2; s++)
            if (f->streams[s]) illum_image_stream_band(f->streams[s], &band, f->b->y0[k], f->b->y1[k]);
    }
    return NULL;
}

static void feed_bands(const illum_image *image, const bands *b, illum_image_stream *a,
                       illum_image_stream *c, int threads) {
    feed f = {.image = image, .b = b, .streams = {a, c}};
    atomic_init(&f.next, 0);
    pthread_t t[8];
    for (int i = 0; i < threads; i++) assert_int_equal(pthread_create(&t[i], NULL, feeder, &f), 0);
    for (int i = 0; i < threads; i++) pthread_join(t[i], NULL);
}

static void assert_same_file(const char *a, const char *b, const char *what) {
    size_t na = 0, nb = 0;
    unsigned char *fa = support_read_file(a, &na), *fb = support_read_file(b, &nb);
    assert_non_null(fa);
    assert_non_null(fb);
    if (na != nb || memcmp(fa, fb, na) != 0)
        fail_msg("%s: %s (%zu bytes) and %s (%zu bytes) differ", what, a, na, b, nb);
    free(fa);
    free(fb);
}

/* ---- Streams against the whole-image writers --------------------------------- */

static void test_stream_exr_matches_whole(void **state) {
    (void)state;
    char dir[64], whole[256], streamed[256];
    support_temp_dir("stream", dir, sizeof dir);
    snprintf(whole, sizeof whole, "%s/whole.exr", dir);
    snprintf(streamed, sizeof streamed, "%s/streamed.exr", dir);
    const int w = 97, h = 203;
    frame f = make_frame(w, h);
    static const illum_compression comps[] = {ILLUM_COMPRESSION_NONE, ILLUM_COMPRESSION_RLE,
                                              ILLUM_COMPRESSION_ZIPS, ILLUM_COMPRESSION_ZIP,
                                              ILLUM_COMPRESSION_PIZ};
    for (size_t k = 0; k < sizeof comps / sizeof comps[0]; k++)
        for (int variant = 0; variant < 4; variant++) {
            illum_output_options o = {.compression = comps[k], .float32 = variant & 1,
                                      .depth = variant & 2, .exposure = variant == 3 ? -0.75f : 0.0f,
                                      .clamp = variant == 1, .threads = 1};
            assert_int_equal(illum_image_write_exr(&f.image, whole, &o), ILLUM_OK);
            /* shuffled bands of up to 37 rows on 4 threads; then in reverse
             * order, one thread, bands of 1 … 5 rows */
            for (int pass = 0; pass < 2; pass++) {
                bands b;
                make_bands(h, pass ? 5 : 37, pass == 0, &b);
                if (pass)
                    for (int i = 0; i < b.count / 2; i++) {
                        int j = b.count - 1 - i, t0 = b.y0[i], t1 = b.y1[i];
                        b.y0[i] = b.y0[j], b.y1[i] = b.y1[j], b.y0[j] = t0, b.y1[j] = t1;
                    }
                illum_image_stream *s = NULL;
                assert_int_equal(illum_image_stream_open_exr(streamed, w, h, &o, &s), ILLUM_OK);
                feed_bands(&f.image, &b, s, NULL, pass ? 1 : 4);
                assert_int_equal(illum_image_stream_close(s), ILLUM_OK);
                assert_same_file(whole, streamed, illum_compression_name(comps[k]));
            }
        }
    /* what it reads back as is the image (the whole writer's tests say the
     * rest) */
    illum_image back;
    assert_int_equal(illum_image_read_exr(streamed, NULL, &back), ILLUM_OK);
    assert_int_equal(back.width, w);
    assert_int_equal(back.height, h);
    illum_image_release(&back);
    free_frame(&f);
    support_remove_dir(dir);
}

static void test_stream_png_matches_whole(void **state) {
    (void)state;
    char dir[64], whole[256], streamed[256];
    support_temp_dir("stream", dir, sizeof dir);
    snprintf(whole, sizeof whole, "%s/whole.png", dir);
    snprintf(streamed, sizeof streamed, "%s/streamed.png", dir);
    const int w = 61, h = 150;
    frame f = make_frame(w, h);
    for (int variant = 0; variant < 2; variant++) {
        illum_output_options o = {.exposure = variant ? 1.5f : 0.0f, .threads = 1};
        assert_int_equal(illum_image_write_png(&f.image, whole, &o), ILLUM_OK);
        for (int threads = 1; threads <= 4; threads += 3) {
            bands b;
            make_bands(h, 23, true, &b);
            illum_image_stream *s = NULL;
            assert_int_equal(illum_image_stream_open_png(streamed, w, h, &o, &s), ILLUM_OK);
            feed_bands(&f.image, &b, s, NULL, threads);
            assert_int_equal(illum_image_stream_close(s), ILLUM_OK);
            assert_same_file(whole, streamed, "PNG");
        }
        o.threads = 3; /* the whole writer on threads: the same bytes */
        assert_int_equal(illum_image_write_png(&f.image, streamed, &o), ILLUM_OK);
        assert_same_file(whole, streamed, "PNG on 3 threads");
    }
    free_frame(&f);
    support_remove_dir(dir);
}

/* ---- Through a renderer's band callback ---------------------------------------- */

typedef struct sinks {
    illum_image_stream *exr, *png;
    atomic_int bands;
} sinks;

static void to_sinks(void *user, const illum_image *band, int y0, int y1) {
    sinks *s = user;
    atomic_fetch_add(&s->bands, 1);
    illum_image_stream_band(s->exr, band, y0, y1);
    illum_image_stream_band(s->png, band, y0, y1);
}

/* The renderer delivers the bands (its own order, its workers, SSAA and Z
 * as it does them); the files are those of its whole image written after
 * the frame. Nothing here depends on how the renderer cuts its bands. */
static void test_stream_from_renderer(void **state) {
    (void)state;
    char dir[64], we[256], wp[256], se[256], sp[256];
    support_temp_dir("stream", dir, sizeof dir);
    snprintf(we, sizeof we, "%s/whole.exr", dir);
    snprintf(wp, sizeof wp, "%s/whole.png", dir);
    snprintf(se, sizeof se, "%s/streamed.exr", dir);
    snprintf(sp, sizeof sp, "%s/streamed.png", dir);
    illum_scene *scene = NULL;
    assert_int_equal(illum_scene_generate("spheres-12", NULL, &scene), ILLUM_OK);
    static const struct { int ssaa, threads; bool depth; illum_compression c; } cases[] = {
        {1, 1, false, ILLUM_COMPRESSION_ZIP}, {1, 3, true, ILLUM_COMPRESSION_PIZ},
        {2, 2, true, ILLUM_COMPRESSION_ZIP},  {3, 4, true, ILLUM_COMPRESSION_RLE},
        {2, 1, false, ILLUM_COMPRESSION_NONE},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        illum_renderer_desc d = {.width = 173, .height = 131, .ssaa = cases[k].ssaa,
                                 .threads = cases[k].threads, .depth = cases[k].depth,
                                 .background = {0.1f, 0.2f, 0.3f}};
        illum_output_options o = {.compression = cases[k].c, .depth = cases[k].depth};
        illum_renderer *r = NULL;
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
        assert_int_equal(illum_render(r, scene), ILLUM_OK);
        illum_image img;
        illum_renderer_image(r, &img);
        assert_int_equal(illum_image_write_exr(&img, we, &o), ILLUM_OK);
        assert_int_equal(illum_image_write_png(&img, wp, &o), ILLUM_OK);
        illum_renderer_destroy(r);

        sinks s = {0};
        atomic_init(&s.bands, 0);
        d.band_fn = to_sinks;
        d.band_user = &s;
        assert_int_equal(illum_image_stream_open_exr(se, d.width, d.height, &o, &s.exr), ILLUM_OK);
        assert_int_equal(illum_image_stream_open_png(sp, d.width, d.height, &o, &s.png), ILLUM_OK);
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
        assert_int_equal(illum_render(r, scene), ILLUM_OK);
        illum_renderer_image(r, &img);
        assert_null(img.rgba); /* no frame-sized colour plane */
        illum_renderer_destroy(r);
        assert_true(atomic_load(&s.bands) > 0);
        assert_int_equal(illum_image_stream_close(s.exr), ILLUM_OK);
        assert_int_equal(illum_image_stream_close(s.png), ILLUM_OK);
        assert_same_file(we, se, "EXR from the band callback");
        assert_same_file(wp, sp, "PNG from the band callback");
    }
    illum_scene_destroy(scene);
    support_remove_dir(dir);
}

/* ---- Failures leave no file -------------------------------------------------------- */

static void test_stream_failures(void **state) {
    (void)state;
    char dir[64], path[2][256];
    support_temp_dir("stream", dir, sizeof dir);
    snprintf(path[0], sizeof path[0], "%s/f.exr", dir);
    snprintf(path[1], sizeof path[1], "%s/f.png", dir);
    const int w = 40, h = 70;
    frame f = make_frame(w, h);
    for (int fmt = 0; fmt < 2; fmt++) {
        for (int fault = 0; fault < 6; fault++) {
            support_log log = {0};
            illum_output_options o = {.depth = fmt == 0, .logger = support_logger(&log)};
            illum_image_stream *s = NULL;
            illum_result r = fmt ? illum_image_stream_open_png(path[fmt], w, h, &o, &s)
                                 : illum_image_stream_open_exr(path[fmt], w, h, &o, &s);
            assert_int_equal(r, ILLUM_OK);
            assert_int_equal(log.count, 0);
            illum_image all = band_of(&f.image, 0, h), top = band_of(&f.image, 0, 30),
                        rest = band_of(&f.image, 30, h);
            const char *expect = NULL;
            switch (fault) {
            case 0: /* a row never delivered */
                illum_image_stream_band(s, &top, 0, 30);
                expect = "never delivered";
                break;
            case 1: /* a row twice */
                illum_image_stream_band(s, &all, 0, h);
                illum_image_stream_band(s, &top, 0, 30);
                expect = "twice";
                break;
            case 2: { /* the wrong width */
                illum_image narrow = top;
                narrow.width = w - 1;
                illum_image_stream_band(s, &narrow, 0, 30);
                illum_image_stream_band(s, &rest, 30, h);
                expect = "size";
                break;
            }
            case 3: /* rows beyond the image */
                illum_image_stream_band(s, &rest, 30, h + 1);
                illum_image_stream_band(s, &top, 0, 30);
                expect = "range";
                break;
            case 4: { /* no depth for a Z channel (EXR), no pixels (PNG) */
                illum_image bad = top;
                if (fmt == 0) bad.depth = NULL;
                else bad.rgba = NULL;
                illum_image_stream_band(s, &bad, 0, 30);
                illum_image_stream_band(s, &rest, 30, h);
                expect = fmt == 0 ? "depth" : "pixels";
                break;
            }
            case 5: /* discarded: no message, no file */
                illum_image_stream_band(s, &all, 0, h);
                illum_image_stream_discard(s);
                s = NULL;
                break;
            }
            if (s) {
                assert_int_equal(illum_image_stream_close(s), ILLUM_INVALID_ARGUMENT);
                assert_int_equal(log.errors, 1);
                assert_non_null(strstr(log.last_error, path[fmt]));
                if (!strstr(log.last_error, expect))
                    fail_msg("format %d fault %d: \"%s\" does not say %s", fmt, fault, log.last_error,
                             expect);
            } else {
                assert_int_equal(log.count, 0);
            }
            assert_int_equal(support_count_entries(dir), 0);
        }
        /* A full disk during the bands (RLIMIT_FSIZE: EFBIG): close fails,
         * nothing is left. The noise of make_frame keeps the file large. */
        struct rlimit old;
        assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
        if (old.rlim_max != RLIM_INFINITY && old.rlim_max < 4096) continue;
        frame big = make_frame(512, 512);
        support_log log = {0};
        illum_output_options o = {.compression = ILLUM_COMPRESSION_NONE, .logger = support_logger(&log)};
        illum_image_stream *s = NULL;
        assert_int_equal(fmt ? illum_image_stream_open_png(path[fmt], 512, 512, &o, &s)
                             : illum_image_stream_open_exr(path[fmt], 512, 512, &o, &s),
                         ILLUM_OK);
        void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
        struct rlimit small = old;
        small.rlim_cur = 4096;
        assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
        bands b;
        make_bands(512, 50, true, &b);
        feed_bands(&big.image, &b, s, NULL, 3);
        assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
        signal(SIGXFSZ, old_handler);
        assert_int_equal(illum_image_stream_close(s), ILLUM_IO_ERROR);
        assert_int_equal(log.errors, 1);
        assert_non_null(strstr(log.last_error, path[fmt]));
        assert_int_equal(support_count_entries(dir), 0);
        free_frame(&big);
    }
    /* Open refuses what the writers refuse. */
    support_log log = {0};
    illum_output_options o = {.logger = support_logger(&log)};
    illum_image_stream *s = (illum_image_stream *)&o;
    assert_int_equal(illum_image_stream_open_exr(path[0], 0, 10, &o, &s), ILLUM_INVALID_ARGUMENT);
    assert_null(s);
    assert_int_equal(illum_image_stream_open_png("", 10, 10, &o, &s), ILLUM_INVALID_ARGUMENT);
    o.compression = ILLUM_COMPRESSION_COUNT;
    assert_int_equal(illum_image_stream_open_exr(path[0], 10, 10, &o, &s), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(log.errors, 3);
    assert_int_equal(illum_image_stream_close(NULL), ILLUM_INVALID_ARGUMENT);
    illum_image_stream_discard(NULL);
    assert_int_equal(support_count_entries(dir), 0);
    free_frame(&f);
    support_remove_dir(dir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stream_exr_matches_whole),
        cmocka_unit_test(test_stream_png_matches_whole),
        cmocka_unit_test(test_stream_from_renderer),
        cmocka_unit_test(test_stream_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
