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

static double clock_ms(clockid_t id) {
    struct timespec ts;
    clock_gettime(id, &ts);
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

/* Wall-clock ms and the CPU ms of the whole process (every thread). */
typedef struct timing {
    series wall, cpu;
} timing;

typedef struct stopwatch {
    double wall, cpu;
} stopwatch;

static stopwatch start(void) {
    return (stopwatch){clock_ms(CLOCK_MONOTONIC), clock_ms(CLOCK_PROCESS_CPUTIME_ID)};
}

static void stop(const stopwatch *w, timing *t) {
    t->wall.v[t->wall.n++] = clock_ms(CLOCK_MONOTONIC) - w->wall;
    t->cpu.v[t->cpu.n++] = clock_ms(CLOCK_PROCESS_CPUTIME_ID) - w->cpu;
}

static double median(series *s) {
    qsort(s->v, (size_t)s->n, sizeof s->v[0], cmp_d);
    return s->v[s->n / 2];
}

/* "wall median (min–max), CPU median" */
static const char *fmt(timing *t, char *buf, size_t size) {
    double m = median(&t->wall);
    snprintf(buf, size, "%.0f (%.0f–%.0f), CPU %.0f", m, t->wall.v[0], t->wall.v[t->wall.n - 1],
             median(&t->cpu));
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
    timing t1, t2;
    long size;
} exr_case;

/* One whole-image EXR write. */
static void write_exr(const illum_image *img, const char *path, exr_case *c, int threads) {
    illum_output_options o = {.compression = c->compression, .zip_level = c->zip_level,
                              .threads = threads};
    stopwatch w = start();
    illum_result r = illum_image_write_exr(img, path, &o);
    stop(&w, threads == 1 ? &c->t1 : &c->t2);
    if (r != ILLUM_OK) die(path, r);
    c->size = file_size(path);
}

typedef struct png_case {
    int level, filters;
    const char *filter_name;
    timing t;
    long size;
} png_case;

/* One PNG, fed 16 rows at a time on the caller (the stream with the
 * case's settings). */
static void write_png(const illum_image *img, const char *path, png_case *c) {
    illum_image_stream *s = NULL;
    stopwatch w = start();
    illum_result r = png_stream_open(path, img->width, img->height, NULL, c->level, c->filters, &s);
    for (int y = 0; r == ILLUM_OK && y < img->height; y += 16) {
        int y1 = y + 16 < img->height ? y + 16 : img->height;
        illum_image band = {.width = img->width, .height = y1 - y,
                            .rgba = img->rgba + (size_t)y * (size_t)img->width * 4};
        illum_image_stream_band(s, &band, y, y1);
    }
    if (r == ILLUM_OK) r = illum_image_stream_close(s);
    stop(&w, &c->t);
    if (r != ILLUM_OK) die(path, r);
    c->size = file_size(path);
}

/* A frame of r, the files of cur (when open) finished after it: the
 * frame's time and the close's. */
static void frame(illum_renderer *r, const illum_scene *scene, sinks *cur, timing *t_frame,
                  timing *t_close) {
    stopwatch w = start();
    illum_result res = illum_render(r, scene);
    if (res != ILLUM_OK) die("render", res);
    stop(&w, t_frame);
    w = start();
    if (cur->exr && (res = illum_image_stream_close(cur->exr)) != ILLUM_OK) die("close", res);
    if (cur->png && (res = illum_image_stream_close(cur->png)) != ILLUM_OK) die("close", res);
    if (t_close) stop(&w, t_close);
    *cur = (sinks){0};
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
    timing t_whole = {0}, t_whole_write = {0}, t_band = {0}, t_exr = {0}, t_exr_close = {0},
           t_both = {0}, t_both_close = {0};

    for (int round = 0; round < rounds; round++) {
        fprintf(stderr, "\rbench/output: round %d/%d", round + 1, rounds);
        for (int i = 0; i < nexr; i++) {
            write_exr(&img, exr_path, &exr[i], 2);
            write_exr(&img, exr_path, &exr[i], 1);
        }
        for (int i = 0; i < nlevels; i++) write_exr(&img, exr_path, &levels[i], 2);
        for (int i = 0; i < npng; i++) write_png(&img, png_path, &png[i]);

        /* the whole frame, then its write; the band callback with no
         * file, with the EXR, with EXR and PNG */
        frame(rw, scene, &cur, &t_whole, NULL);
        illum_renderer_image(rw, &img);
        stopwatch w = start();
        if ((r = illum_image_write_exr(&img, exr_path, &(illum_output_options){.threads = 2})))
            die("write", r);
        stop(&w, &t_whole_write);
        frame(rs, scene, &cur, &t_band, NULL);
        if ((r = illum_image_stream_open_exr(exr_path, 1920, 1080, NULL, &cur.exr))) die("open", r);
        frame(rs, scene, &cur, &t_exr, &t_exr_close);
        if ((r = illum_image_stream_open_exr(exr_path, 1920, 1080, NULL, &cur.exr))) die("open", r);
        if ((r = illum_image_stream_open_png(png_path, 1920, 1080, NULL, &cur.png))) die("open", r);
        frame(rs, scene, &cur, &t_both, &t_both_close);
    }
    fprintf(stderr, "\n");

    char a[96], b[96];
    double fw = median(&t_whole.wall);
    printf("spheres-64, 1920 x 1080, Phong, half float. Times in ms: the median wall-clock time of "
           "%d rounds (min–max), and the median CPU time of all threads.\n\n", rounds);
    printf("| EXR compression | size (bytes) | write, 2 threads | write, 1 thread | 2 threads / frame |\n");
    printf("|---|---:|---:|---:|---:|\n");
    for (int i = 0; i < nexr; i++)
        printf("| %s | %ld | %s | %s | %.2f |\n", exr[i].name, exr[i].size,
               fmt(&exr[i].t2, a, sizeof a), fmt(&exr[i].t1, b, sizeof b), median(&exr[i].t2.wall) / fw);
    printf("\n| ZIP, zlib level | size (bytes) | write, 2 threads |\n|---|---:|---:|\n");
    for (int i = 0; i < nlevels; i++)
        printf("| %s | %ld | %s |\n", levels[i].name, levels[i].size, fmt(&levels[i].t2, a, sizeof a));
    printf("\n| PNG zlib level | filter | size (bytes) | write, 1 thread |\n|---:|---|---:|---:|\n");
    for (int i = 0; i < npng; i++)
        printf("| %d | %s | %ld | %s |\n", png[i].level, png[i].filter_name, png[i].size,
               fmt(&png[i].t, a, sizeof a));

    illum_footprint fpw, fps;
    illum_renderer_footprint(&whole, scene, &fpw);
    illum_renderer_footprint(&streamed, scene, &fps);
    printf("\n| 2 render threads, default EXR (zip) | frame | after the frame |\n|---|---:|---:|\n");
    printf("| whole frame, then illum_image_write_exr (2 threads) | %s | %s |\n",
           fmt(&t_whole, a, sizeof a), fmt(&t_whole_write, b, sizeof b));
    printf("| band callback, no file | %s | |\n", fmt(&t_band, a, sizeof a));
    printf("| band callback, streamed EXR | %s | %s |\n", fmt(&t_exr, a, sizeof a),
           fmt(&t_exr_close, b, sizeof b));
    printf("| band callback, streamed EXR + PNG | %s | %s |\n", fmt(&t_both, a, sizeof a),
           fmt(&t_both_close, b, sizeof b));
    printf("\nillum_renderer_footprint: whole frame %zu bytes (%zu a pixel), band callback %zu bytes "
           "(%zu a pixel)\n", fpw.total, fpw.bytes_per_pixel, fps.total, fps.bytes_per_pixel);

    illum_renderer_destroy(rw);
    illum_renderer_destroy(rs);
    illum_scene_destroy(scene);
    remove(exr_path);
    remove(png_path);
    return 0;
}
