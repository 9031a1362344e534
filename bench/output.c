/*
 * bench/output — the output stage on the built-in board (issue 15 part 4,
 * issue 18 part 2): `make bench-output` prints Markdown tables.
 *
 *   1. Each EXR compression (and zlib levels of ZIP): file size and the
 *      time of illum_image_write_exr on 1 and 2 threads, for the board's
 *      frame (spheres-64, 1920 × 1080, Phong, half, 2 render threads).
 *   2. PNG zlib levels × filters: size and time of the preview.
 *   3. The frame rendered alone, with the streamed EXR (band callback),
 *      and with the streamed EXR + PNG: frame time, the close after it,
 *      and the renderer's footprint with and without the band callback.
 *
 * Every figure is the median of --rounds runs (default 7), the variants
 * interleaved round by round so that a noisy neighbour slows all of them
 * alike; the spread (min … max) is printed beside each median.
 */
#include "illum/illum.h"
#include "image.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define MAX_ROUNDS 51

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct series {
    double v[MAX_ROUNDS];
    int n;
} series;

static double median(series *s) {
    qsort(s->v, (size_t)s->n, sizeof s->v[0], cmp_d);
    return s->v[s->n / 2];
}

/* "median (min–max)" */
static const char *fmt(series *s, char *buf, size_t size) {
    double m = median(s);
    snprintf(buf, size, "%.1f (%.0f–%.0f)", m, s->v[0], s->v[s->n - 1]);
    return buf;
}

static long file_size(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static void die(const char *what, illum_result r) {
    fprintf(stderr, "bench/output: %s: %s\n", what, illum_result_str(r));
    exit(1);
}

/* The band callback of a renderer: whatever streams are current. */
typedef struct sinks {
    illum_image_stream *exr, *png;
} sinks;

static void to_sinks(void *user, const illum_image *band, int y0, int y1) {
    sinks *s = user;
    if (s->exr) illum_image_stream_band(s->exr, band, y0, y1);
    if (s->png) illum_image_stream_band(s->png, band, y0, y1);
}

typedef struct exr_case {
    const char *name;
    illum_compression compression;
    int zip_level; /* 0: illum's */
    series t1, t2;
    long size;
} exr_case;

/* One whole-image EXR write. */
static double write_exr(const illum_image *img, const char *path, exr_case *c, int threads) {
    illum_output_options o = {.compression = c->compression, .zip_level = c->zip_level,
                              .threads = threads};
    double t0 = now_ms();
    illum_result r = illum_image_write_exr(img, path, &o);
    double t = now_ms() - t0;
    if (r != ILLUM_OK) die(path, r);
    c->size = file_size(path);
    return t;
}

typedef struct png_case {
    int level, filters;
    const char *filter_name;
    series t;
    long size;
} png_case;

static double write_png(const illum_image *img, const char *path, png_case *c) {
    illum_image_stream *s = NULL;
    double t0 = now_ms();
    illum_result r = png_stream_open(path, img->width, img->height, NULL, c->level, c->filters, &s);
    for (int y = 0; r == ILLUM_OK && y < img->height; y += 16) {
        int y1 = y + 16 < img->height ? y + 16 : img->height;
        illum_image band = {.width = img->width, .height = y1 - y,
                            .rgba = img->rgba + (size_t)y * (size_t)img->width * 4};
        illum_image_stream_band(s, &band, y, y1);
    }
    if (r == ILLUM_OK) r = illum_image_stream_close(s);
    double t = now_ms() - t0;
    if (r != ILLUM_OK) die(path, r);
    c->size = file_size(path);
    return t;
}

int main(int argc, char **argv) {
    int rounds = 7;
    const char *dir = "build/bench";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--out") && i + 1 < argc) dir = argv[++i];
        else {
            fprintf(stderr, "usage: bench/output [--rounds N] [--out DIR]\n");
            return 2;
        }
    }
    if (rounds < 1) rounds = 1;
    if (rounds > MAX_ROUNDS) rounds = MAX_ROUNDS;
    mkdir(dir, 0777);
    char exr_path[512], png_path[512];
    snprintf(exr_path, sizeof exr_path, "%s/output-bench.exr", dir);
    snprintf(png_path, sizeof png_path, "%s/output-bench.png", dir);

    illum_scene *scene = NULL;
    illum_result r = illum_scene_generate("spheres-64", NULL, &scene);
    if (r != ILLUM_OK) die("spheres-64", r);

    /* The whole frame (no band callback), and one that streams. */
    illum_renderer_desc whole = {.threads = 2}, streamed = whole;
    sinks cur = {0};
    streamed.band_fn = to_sinks;
    streamed.band_user = &cur;
    illum_renderer *rw = NULL, *rs = NULL;
    if ((r = illum_renderer_create(&whole, &rw)) != ILLUM_OK) die("renderer", r);
    if ((r = illum_renderer_create(&streamed, &rs)) != ILLUM_OK) die("renderer", r);
    if ((r = illum_render(rw, scene)) != ILLUM_OK) die("render", r);
    illum_image img;
    illum_renderer_image(rw, &img);

    exr_case exr[] = {
        {.name = "none", .compression = ILLUM_COMPRESSION_NONE, .zip_level = 0},
        {.name = "rle", .compression = ILLUM_COMPRESSION_RLE, .zip_level = 0},
        {.name = "zips", .compression = ILLUM_COMPRESSION_ZIPS, .zip_level = 0},
        {.name = "zip", .compression = ILLUM_COMPRESSION_ZIP, .zip_level = 0},
        {.name = "piz", .compression = ILLUM_COMPRESSION_PIZ, .zip_level = 0},
    };
    const int nexr = (int)(sizeof exr / sizeof exr[0]);
    exr_case levels[] = {
        {.name = "zip, zlib level 1", .compression = ILLUM_COMPRESSION_ZIP, .zip_level = 1},
        {.name = "zip, zlib level 4", .compression = ILLUM_COMPRESSION_ZIP, .zip_level = 4},
        {.name = "zip, zlib level 6", .compression = ILLUM_COMPRESSION_ZIP, .zip_level = 6},
        {.name = "zip, zlib level 9", .compression = ILLUM_COMPRESSION_ZIP, .zip_level = 9},
    };
    const int nlevels = (int)(sizeof levels / sizeof levels[0]);
    png_case png[] = {
        {.level = 6, .filters = PNG_ALL_FILTERS, .filter_name = "adaptive (libpng's default)"},
        {.level = 1, .filters = PNG_ALL_FILTERS, .filter_name = "adaptive"},
        {.level = 1, .filters = PNG_FILTER_NONE, .filter_name = "none"},
        {.level = 1, .filters = PNG_FILTER_SUB, .filter_name = "sub"},
        {.level = 1, .filters = PNG_FILTER_UP, .filter_name = "up"},
        {.level = 1, .filters = PNG_FILTER_PAETH, .filter_name = "paeth"},
        {.level = 3, .filters = PNG_FILTER_UP, .filter_name = "up"},
        {.level = 6, .filters = PNG_FILTER_UP, .filter_name = "up"},
    };
    const int npng = (int)(sizeof png / sizeof png[0]);
    series render_whole = {.n = 0}, render_alone = {.n = 0}, render_exr = {.n = 0},
           close_exr = {.n = 0}, render_both = {.n = 0}, close_both = {.n = 0},
           whole_then_write = {.n = 0};

    for (int round = 0; round < rounds; round++) {
        fprintf(stderr, "\rbench/output: round %d/%d", round + 1, rounds);
        for (int i = 0; i < nexr; i++) {
            exr[i].t2.v[exr[i].t2.n++] = write_exr(&img, exr_path, &exr[i], 2);
            exr[i].t1.v[exr[i].t1.n++] = write_exr(&img, exr_path, &exr[i], 1);
        }
        for (int i = 0; i < nlevels; i++)
            levels[i].t2.v[levels[i].t2.n++] = write_exr(&img, exr_path, &levels[i], 2);
        for (int i = 0; i < npng; i++) png[i].t.v[png[i].t.n++] = write_png(&img, png_path, &png[i]);

        /* the frame alone (whole, then streamed with no sink), then the
         * whole frame followed by its write, and the streamed files */
        double t0 = now_ms();
        if ((r = illum_render(rw, scene)) != ILLUM_OK) die("render", r);
        render_whole.v[render_whole.n++] = now_ms() - t0;
        illum_renderer_image(rw, &img);
        if ((r = illum_image_write_exr(&img, exr_path, &(illum_output_options){.threads = 2})))
            die("write", r);
        whole_then_write.v[whole_then_write.n++] = now_ms() - t0;

        cur = (sinks){0};
        t0 = now_ms();
        if ((r = illum_render(rs, scene)) != ILLUM_OK) die("render", r);
        render_alone.v[render_alone.n++] = now_ms() - t0;

        if ((r = illum_image_stream_open_exr(exr_path, 1920, 1080, NULL, &cur.exr))) die("open", r);
        t0 = now_ms();
        if ((r = illum_render(rs, scene)) != ILLUM_OK) die("render", r);
        double t_frame = now_ms() - t0;
        if ((r = illum_image_stream_close(cur.exr))) die("close", r);
        render_exr.v[render_exr.n++] = t_frame;
        close_exr.v[close_exr.n++] = now_ms() - t0 - t_frame;

        if ((r = illum_image_stream_open_exr(exr_path, 1920, 1080, NULL, &cur.exr))) die("open", r);
        if ((r = illum_image_stream_open_png(png_path, 1920, 1080, NULL, &cur.png))) die("open", r);
        t0 = now_ms();
        if ((r = illum_render(rs, scene)) != ILLUM_OK) die("render", r);
        t_frame = now_ms() - t0;
        if ((r = illum_image_stream_close(cur.exr))) die("close", r);
        if ((r = illum_image_stream_close(cur.png))) die("close", r);
        render_both.v[render_both.n++] = t_frame;
        close_both.v[close_both.n++] = now_ms() - t0 - t_frame;
        cur = (sinks){0};
    }
    fprintf(stderr, "\n");

    char a[64], b[64];
    double frame = median(&render_whole);
    printf("spheres-64, 1920 x 1080, Phong, half float; median of %d rounds (min-max) in ms\n\n",
           rounds);
    printf("| EXR compression | size (bytes) | write, 2 threads | write, 1 thread | 2 threads / frame |\n");
    printf("|---|---:|---:|---:|---:|\n");
    for (int i = 0; i < nexr; i++)
        printf("| %s | %ld | %s | %s | %.2f |\n", exr[i].name, exr[i].size, fmt(&exr[i].t2, a, sizeof a),
               fmt(&exr[i].t1, b, sizeof b), median(&exr[i].t2) / frame);
    printf("\n| ZIP, zlib level | size (bytes) | write, 2 threads |\n|---|---:|---:|\n");
    for (int i = 0; i < nlevels; i++)
        printf("| %s | %ld | %s |\n", levels[i].name, levels[i].size, fmt(&levels[i].t2, a, sizeof a));
    printf("\n| PNG zlib level | filter | size (bytes) | write, 1 thread |\n|---:|---|---:|---:|\n");
    for (int i = 0; i < npng; i++)
        printf("| %d | %s | %ld | %s |\n", png[i].level, png[i].filter_name, png[i].size,
               fmt(&png[i].t, a, sizeof a));

    illum_footprint fw, fs;
    illum_renderer_footprint(&whole, scene, &fw);
    illum_renderer_footprint(&streamed, scene, &fs);
    printf("\n| 2 render threads | frame | after the frame (write or close) |\n|---|---:|---:|\n");
    printf("| whole frame, no file | %s | |\n", fmt(&render_whole, a, sizeof a));
    printf("| whole frame, then illum_image_write_exr (2 threads): frame + write | %s | |\n",
           fmt(&whole_then_write, a, sizeof a));
    printf("| band callback, no file | %s | |\n", fmt(&render_alone, a, sizeof a));
    printf("| band callback, streamed EXR | %s | %s |\n", fmt(&render_exr, a, sizeof a),
           fmt(&close_exr, b, sizeof b));
    printf("| band callback, streamed EXR + PNG | %s | %s |\n", fmt(&render_both, a, sizeof a),
           fmt(&close_both, b, sizeof b));
    printf("\nillum_renderer_footprint: whole frame %zu bytes (%zu a pixel), band callback %zu bytes "
           "(%zu a pixel)\n", fw.total, fw.bytes_per_pixel, fs.total, fs.bytes_per_pixel);

    illum_renderer_destroy(rw);
    illum_renderer_destroy(rs);
    illum_scene_destroy(scene);
    remove(exr_path);
    remove(png_path);
    return 0;
}
