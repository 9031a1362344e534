/*
 * png — output stage: the PNG preview, through libpng (SHADING.md §7),
 * whole images and streams of bands.
 *
 * in:  bands of an illum_image (linear RGBA float, row 0 at the top), in
 *      any order, from any threads, and illum_output_options (exposure;
 *      the clamp is always applied here)
 * out: an 8-bit RGB, non-interlaced PNG with an sRGB chunk: each channel
 *      exposed (× 2^EV), clamped to [0, 1], encoded with the sRGB transfer
 *      function of IEC 61966-2-1 and rounded to the nearest code. NaN
 *      gives 0. A is not written (the background is already in RGB).
 *      zlib level 1 and the Up filter unless the benchmark asks for
 *      others (a preview's speed: see the README's table).
 *
 * How: each band is converted to 8-bit rows on the thread that delivers
 * it and kept as such; the PNG's one zlib stream must take the rows in
 * order, so the thread that delivers the band at the encoding cursor (and
 * finds no other thread encoding) encodes it and every band after it that
 * is waiting. illum_image_write_png is the same stream fed 16 rows at a
 * time by a pool of threads.
 *
 * Invariants: libpng reports errors by longjmp; the setjmp is made by the
 * thread encoding, in the function that calls libpng, and one thread at a
 * time encodes. Everything libpng could leak (its structs, the temporary
 * file) is owned by the stream and released by close or discard. Bytes
 * reach the disk through image_file, so a failure leaves no file. The
 * logger is called only from open and close (warnings from libpng are
 * dropped when they come from a worker).
 */
#include "image.h"
#include "pool.h"

#include <assert.h>
#include <png.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { PNG_LEVEL = 1, PNG_FILTERS = PNG_FILTER_UP };

/* The rows of one band, converted, until they are encoded. */
typedef struct piece {
    int y1;
    unsigned char *rows; /* (y1 − y0) × width × 3 */
} piece;

typedef struct png_stream {
    illum_image_stream base;
    image_file file;
    char *path;
    illum_logger logger;
    int width, height;
    image_exposure ex;
    image_srgb8_table srgb;
    png_structp png;
    png_infop info;
    char message[200];      /* libpng's error message, when it gave one */

    pthread_mutex_t lock;   /* what follows */
    piece *pieces;          /* per row: the band that starts there, waiting */
    unsigned char *row_done;
    int cursor;             /* first row not encoded */
    bool busy;              /* a thread is encoding */
    bool on_caller;         /* open or close is running: warnings may be logged */
    image_failure failure;
} png_stream;

static void on_error(png_structp png, png_const_charp msg) {
    png_stream *s = png_get_error_ptr(png);
    snprintf(s->message, sizeof s->message, "libpng: %s", msg ? msg : "error");
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg) {
    png_stream *s = png_get_error_ptr(png);
    if (s->on_caller)
        illum_log(&s->logger, ILLUM_LOG_WARNING, "%s: libpng: %s", s->path, msg ? msg : "warning");
}

static void on_write(png_structp png, png_bytep data, size_t size) {
    png_stream *s = png_get_io_ptr(png);
    if (!image_file_write(&s->file, data, size)) png_error(png, "write failed");
}

static void on_flush(png_structp png) {
    (void)png; /* image_file has no buffer of its own; commit does the fsync */
}

static void convert_rows(const png_stream *s, const illum_image *band, unsigned char *dst) {
    size_t n = (size_t)band->width * (size_t)band->height;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++)
            dst[3 * i + (size_t)c] =
                image_srgb8_lookup(&s->srgb, image_expose(band->rgba[4 * i + (size_t)c], &s->ex));
}

/* libpng calls: the header, a band's rows, the end. false after a longjmp
 * (the message is in s->message). png is not changed after the setjmp, so
 * it is still defined after a longjmp (C11 7.13.2.1). */
static bool png_header(png_stream *s, int level, int filters) {
    png_structp png = s->png;
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_write_fn(png, s, on_write, on_flush);
    png_set_IHDR(png, s->info, (png_uint_32)s->width, (png_uint_32)s->height, 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, s->info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_set_compression_level(png, level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
    png_write_info(png, s->info);
    return true;
}

static bool png_rows(png_stream *s, const unsigned char *rows, int n) {
    png_structp png = s->png;
    if (setjmp(png_jmpbuf(png))) return false;
    for (int r = 0; r < n; r++) png_write_row(png, rows + (size_t)r * (size_t)s->width * 3);
    return true;
}

static bool png_end(png_stream *s) {
    png_structp png = s->png;
    if (setjmp(png_jmpbuf(png))) return false;
    png_write_end(png, s->info);
    return true;
}

/* Encodes the bands waiting at the cursor, until one is missing. Called
 * with the lock held and s->busy set by the caller; returns with the lock
 * held and s->busy cleared. */
static void encode_waiting(png_stream *s) {
    for (;;) {
        piece p = s->failure.result == ILLUM_OK && s->cursor < s->height
                      ? s->pieces[s->cursor]
                      : (piece){0};
        if (!p.rows) break;
        s->pieces[s->cursor] = (piece){0};
        int y0 = s->cursor;
        pthread_mutex_unlock(&s->lock);
        bool ok = png_rows(s, p.rows, p.y1 - y0);
        free(p.rows);
        pthread_mutex_lock(&s->lock);
        if (!ok) image_fail(&s->failure, ILLUM_IO_ERROR, "%s", s->message);
        s->cursor = p.y1;
    }
    s->busy = false;
}

static void png_band(illum_image_stream *base, const illum_image *band, int y0, int y1) {
    png_stream *s = (png_stream *)base;
    const char *problem = image_band_problem(band, y0, y1, s->width, s->height, false);
    unsigned char *rows = problem ? NULL : malloc((size_t)band->width * (size_t)band->height * 3);
    if (rows) {
        unsigned long mode = pool_fp_exact_enter();
        convert_rows(s, band, rows);
        pool_fp_leave(mode);
    }
    pthread_mutex_lock(&s->lock);
    if (problem) image_fail(&s->failure, ILLUM_INVALID_ARGUMENT, "%s (rows %d … %d)", problem, y0, y1);
    else if (!rows) image_fail(&s->failure, ILLUM_OUT_OF_MEMORY, "out of memory (band rows)");
    for (int y = y0; rows && y < y1; y++) {
        if (s->row_done[y]) {
            image_fail(&s->failure, ILLUM_INVALID_ARGUMENT, "row %d delivered twice", y);
            free(rows);
            rows = NULL;
        }
        s->row_done[y] = 1;
    }
    if (rows && s->failure.result == ILLUM_OK) {
        s->pieces[y0] = (piece){.y1 = y1, .rows = rows};
        if (!s->busy && y0 == s->cursor) {
            s->busy = true;
            encode_waiting(s);
        }
    } else {
        free(rows);
    }
    pthread_mutex_unlock(&s->lock);
}

static void release(png_stream *s) {
    if (s->png) png_destroy_write_struct(&s->png, &s->info);
    for (int y = 0; s->pieces && y < s->height; y++) free(s->pieces[y].rows);
    free(s->pieces);
    free(s->row_done);
    free(s->path);
    pthread_mutex_destroy(&s->lock);
    free(s);
}

static illum_result png_finish(illum_image_stream *base, bool commit) {
    png_stream *s = (png_stream *)base;
    s->on_caller = true;
    illum_result result = ILLUM_OK;
    if (commit) {
        if (s->failure.result == ILLUM_OK && s->cursor < s->height)
            image_fail(&s->failure, ILLUM_INVALID_ARGUMENT, "row %d was never delivered", s->cursor);
        if (s->failure.result == ILLUM_OK && !png_end(s))
            image_fail(&s->failure, ILLUM_IO_ERROR, "%s", s->message);
        result = s->failure.result;
        if (result != ILLUM_OK)
            image_log_write_error(&s->logger, s->path, s->file.error, s->failure.message);
    }
    if (commit && result == ILLUM_OK) {
        result = image_file_commit(&s->file, &s->logger);
    } else {
        image_file_discard(&s->file);
    }
    release(s);
    return result;
}

illum_result png_stream_open(const char *path, int width, int height,
                             const illum_output_options *options, int level, int filters,
                             illum_image_stream **out) {
    static const illum_output_options defaults = {0};
    assert(out);
    *out = NULL;
    if (!options) options = &defaults;
    illum_result result = image_check_stream_args(path, width, height, options, "PNG");
    if (result != ILLUM_OK) return result;
    const illum_logger *logger = &options->logger;

    png_stream *s = calloc(1, sizeof *s);
    if (s) {
        s->path = strdup(path);
        s->pieces = calloc((size_t)height, sizeof *s->pieces);
        s->row_done = calloc((size_t)height, 1);
        pthread_mutex_init(&s->lock, NULL);
        s->file = (image_file){.fd = -1};
    }
    if (!s || !s->path || !s->pieces || !s->row_done) {
        if (s) release(s);
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
        return ILLUM_OUT_OF_MEMORY;
    }
    s->base = (illum_image_stream){.band = png_band, .finish = png_finish};
    s->logger = *logger;
    s->on_caller = true;
    s->width = width, s->height = height;
    image_exposure_init(options->exposure, true, &s->ex);
    image_srgb8_table_init(&s->srgb);

    result = image_file_create(s->path, logger, &s->file);
    if (result != ILLUM_OK) {
        s->file = (image_file){.fd = -1};
        release(s);
        return result;
    }
    s->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, s, on_error, on_warning);
    s->info = s->png ? png_create_info_struct(s->png) : NULL;
    if (!s->png || !s->info) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
        image_file_discard(&s->file);
        release(s);
        return ILLUM_OUT_OF_MEMORY;
    }
    if (!png_header(s, level, filters) || s->file.error) {
        image_log_write_error(logger, path, s->file.error, s->message[0] ? s->message : NULL);
        image_file_discard(&s->file);
        release(s);
        return ILLUM_IO_ERROR;
    }
    s->on_caller = false;
    *out = &s->base;
    return ILLUM_OK;
}

illum_result illum_image_stream_open_png(const char *path, int width, int height,
                                         const illum_output_options *options,
                                         illum_image_stream **out) {
    return png_stream_open(path, width, height, options, PNG_LEVEL, PNG_FILTERS, out);
}

/* ---- The whole image ------------------------------------------------------------- */

illum_result illum_image_write_png(const illum_image *image, const char *path,
                                   const illum_output_options *options) {
    static const illum_output_options defaults = {0};
    if (!options) options = &defaults;
    illum_result result = image_check_write_args(image, path, options, "PNG");
    if (result != ILLUM_OK) return result;
    illum_image_stream *stream = NULL;
    result = illum_image_stream_open_png(path, image->width, image->height, options, &stream);
    if (result != ILLUM_OK) return result;
    /* PNG has no chunks: bands of 16 rows */
    image_feed_stream(image, stream, 16, options->threads);
    return illum_image_stream_close(stream);
}
