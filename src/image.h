/*
 * image — the output stage's shared pieces (SHADING.md §7), free of any
 * file-format library so that an embedded core can keep them:
 *
 *   in:  illum_image (linear, unexposed RGBA float, optional Z) and
 *        illum_output_options
 *   out: exposed / clamped pixel values, half floats, 8-bit sRGB codes,
 *        the automatic exposure, and files that appear under their name
 *        only when they are complete (temporary file + rename).
 *
 * Invariants: RGB is multiplied by 2^EV, A and Z never are; the clamp
 * (when asked) comes after the exposure and before any conversion; NaN
 * stays NaN through exposure, clamp and the half conversion (the 8-bit
 * sRGB encoding is the one place where NaN becomes 0). A failed write
 * leaves neither the target nor the temporary file behind.
 *
 * exr.c and png.c are the only users of image_file; they add the format.
 */
#ifndef ILLUM_IMAGE_H
#define ILLUM_IMAGE_H

#include "common.h"

#include <stdint.h>
#include <string.h>

/* ---- Argument checks --------------------------------------------------- */

/* The checks both writers share: image, its pixels and size, path (not
 * NULL, not empty), a finite exposure, depth asked only when the image has
 * it. format ("EXR", "PNG") names the writer in the logged message.
 * ILLUM_OK or ILLUM_INVALID_ARGUMENT. */
illum_result image_check_write_args(const illum_image *image, const char *path,
                                    const illum_output_options *options, const char *format);

/* The same checks for a stream of an image of width × height (no pixels
 * yet), and the options' compression, zip level and threads in range. */
illum_result image_check_stream_args(const char *path, int width, int height,
                                     const illum_output_options *options, const char *format);

/* ---- Streams (exr.c, png.c) ---------------------------------------------- */

/* What illum_image_stream_band / _close / _discard call: the stream of
 * each format starts with this. finish commits (commit) or discards the
 * file and releases the stream. */
struct illum_image_stream {
    void (*band)(illum_image_stream *s, const illum_image *band, int y0, int y1);
    illum_result (*finish)(illum_image_stream *s, bool commit);
};

/* The PNG stream with another zlib level and libpng filter mask
 * (PNG_FILTER_*): the benchmark compares them. */
illum_result png_stream_open(const char *path, int width, int height,
                             const illum_output_options *options, int level, int filters,
                             illum_image_stream **out);

/* Hands the whole image to stream s in bands of rows rows (the last one
 * shorter), on threads threads (0: the online CPUs; fewer when there are
 * fewer bands; the caller alone when the threads cannot be had): the
 * whole-image writers (in exr.c, outside the embedded core). */
void image_feed_stream(const illum_image *image, illum_image_stream *s, int rows, int threads);

/* The first failure of a stream's bands, kept for close to log (a band
 * runs on a worker, where the logger must not be called). */
typedef struct image_failure {
    illum_result result; /* ILLUM_OK: none */
    char message[240];
} image_failure;

/* Records result and the formatted message unless a failure is already
 * kept. Not thread-safe: call under the stream's lock. */
void image_fail(image_failure *f, illum_result result, const char *fmt, ...) ILLUM_PRINTF(3, 4);

/* A band's own checks against a stream of width × height: rows within the
 * image, y0 < y1, the band's size, its pixels (and depth when asked). NULL
 * when good, else what is wrong. */
const char *image_band_problem(const illum_image *band, int y0, int y1, int width, int height,
                               bool depth);

/* ---- The per-pixel transform -------------------------------------------- */

/* RGB × 2^EV, then the optional clamp to [0, 1], in double: the exposed
 * value is rounded once, to half or float32 (or to an sRGB code), not
 * first to float and then again to half. scale is 2^EV; EV is limited to
 * ±300 beforehand, where every float already goes to 0 or inf, so that
 * 0 × 2^EV stays 0. */
typedef struct image_exposure {
    double scale;
    bool clamp;
} image_exposure;

void image_exposure_init(float ev, bool clamp, image_exposure *out);

/* One exposed RGB channel value (NaN stays NaN, also when clamped; the
 * clamp sends +inf to 1 and −inf to 0). */
static inline double image_expose(float v, const image_exposure *e) {
    double x = (double)v * e->scale;
    if (e->clamp) {
        if (x < 0.0) x = 0.0;
        else if (x > 1.0) x = 1.0;
    }
    return x;
}

/* ---- Number formats ------------------------------------------------------ */

/* IEEE 754 binary16 by round-to-nearest-even, straight from double (one
 * rounding): subnormal halves are rounded correctly, values ≥ 65520 in
 * magnitude go to ±inf, NaN stays NaN (quiet, sign and the top payload
 * bits kept). */
uint16_t image_double_to_half(double d);

/* The same for a float (exact in double, so the same rounding), in
 * integers alone: the writers' fast path (EV 0), whatever the FP mode. */
static inline uint16_t image_float_to_half(float f) {
    uint32_t x;
    memcpy(&x, &f, sizeof x);
    uint32_t sign = (x >> 16) & 0x8000u, ax = x & 0x7fffffffu;
    if (ax >= 0x47800000u) { /* ≥ 2^16, inf, NaN */
        if (ax > 0x7f800000u) return (uint16_t)(sign | 0x7e00u | ((ax >> 13) & 0x3ffu));
        return (uint16_t)(sign | 0x7c00u);
    }
    if (ax >= 0x38800000u) {
        /* Normal half (≥ 2^-14): rebias the exponent (127 → 15) and round
         * the 13 dropped bits to nearest even; a carry into the exponent
         * is right, up to 65520 → inf. */
        uint32_t r = ax - 0x38000000u + 0xfffu + ((ax >> 13) & 1u);
        return (uint16_t)(sign | (r >> 13));
    }
    if (ax <= 0x33000000u) return (uint16_t)sign; /* ≤ 2^-25: 0 (2^-25 is the tie) */
    /* Subnormal half m · 2^-24: the float M · 2^(E−150) (M with its
     * implicit bit) shifted right by 126 − E ∈ [14, 24], rounded. */
    uint32_t shift = 126u - (ax >> 23), m = (ax & 0x7fffffu) | 0x800000u;
    uint32_t h = m >> shift, rest = m & ((1u << shift) - 1u), half = 1u << (shift - 1u);
    if (rest > half || (rest == half && (h & 1u))) h++;
    return (uint16_t)(sign | h);
}

/* Exact: every half is a float. */
float image_half_to_float(uint16_t h);

/* The sRGB transfer function of IEC 61966-2-1 applied to linear v clamped
 * to [0, 1], as an 8-bit code rounded to nearest, evaluated in double.
 * NaN gives 0. */
uint8_t image_linear_to_srgb8(double v);

/* The same codes from a table: t[k] is the smallest double whose code is
 * ≥ k (t[0] = 0), found by bisection over the doubles with
 * image_linear_to_srgb8 itself, so the lookup gives exactly its codes
 * (the curve is monotonic) at the cost of 8 comparisons instead of a pow.
 * Built per write (about 16 000 evaluations); no global table. */
typedef struct image_srgb8_table {
    double t[256];
} image_srgb8_table;

void image_srgb8_table_init(image_srgb8_table *table);

static inline uint8_t image_srgb8_lookup(const image_srgb8_table *table, double v) {
    if (!(v > 0.0)) return 0; /* also NaN */
    unsigned k = 0;
    for (unsigned step = 128; step; step >>= 1)
        if (table->t[k + step] <= v) k += step;
    return (uint8_t)k;
}

/* ---- Auto exposure ------------------------------------------------------- */

/* Luminance of one linear RGB pixel, Y = 0.2126 R + 0.7152 G + 0.0722 B,
 * in double. */
static inline double image_luminance(const float *rgb) {
    return 0.2126 * (double)rgb[0] + 0.7152 * (double)rgb[1] + 0.0722 * (double)rgb[2];
}

/* The (k+1)-th smallest of v[0 … n−1] (k < n, no NaN in v); v is
 * reordered. Quickselect with three-way partitioning (many equal values
 * are the common case: a flat background, a clamped highlight) and a
 * sort of what is left when the partitions stop shrinking fast enough,
 * so the worst case stays O(n log n). */
double image_select(double *v, size_t n, size_t k);

/* The same order statistic over the luminance of the covered pixels
 * (A > 0; a NaN Y counts as 0) without any memory: bisection over the ordering of
 * the doubles' bit patterns, 64 passes over the image. The fallback of
 * illum_image_auto_exposure when the selection buffer cannot be
 * allocated. */
double image_select_luminance_bisect(const illum_image *image, size_t k);

/* ---- Files that appear complete or not at all --------------------------- */

/* A temporary file beside the target (same folder: target name + ".tmp"
 * + 6 random characters, created with O_EXCL and mode 0666 so the umask
 * applies as it would to the target), renamed over the target by
 * image_file_commit. */
typedef struct image_file {
    const char *path; /* the target, as given (not owned) */
    char *tmp_path;   /* the temporary file (owned), NULL when none */
    int fd;           /* -1 when closed */
    int error;        /* errno of the first failed write, 0 when none */
    uint64_t offset;  /* end of the sequential writes (image_file_write) */
} image_file;

/* Creates the temporary file. A target that is a folder or exists and is
 * not a regular file is refused (a rename would replace a device node).
 * ILLUM_IO_ERROR (logged, naming path and the problem) or
 * ILLUM_OUT_OF_MEMORY; on failure nothing is left and f needs no discard. */
illum_result image_file_create(const char *path, const illum_logger *logger, image_file *f);

/* Writes all of data at offset (pwrite, retried on short writes and
 * EINTR). false on failure, with f->error set (the first error is kept). */
bool image_file_pwrite(image_file *f, const void *data, size_t size, uint64_t offset);

/* Appends at f->offset. */
bool image_file_write(image_file *f, const void *data, size_t size);

/* fsync, close and rename over the target. On failure the temporary file
 * is removed and the problem logged: ILLUM_IO_ERROR. Either way f is
 * released. */
illum_result image_file_commit(image_file *f, const illum_logger *logger);

/* Closes and removes the temporary file; f is released. Safe to call on a
 * released image_file. */
void image_file_discard(image_file *f);

/* Logs "cannot write <path>: <problem>" at error level; problem is the
 * text of errnum when errnum ≠ 0, else detail (which may be NULL). */
void image_log_write_error(const illum_logger *logger, const char *path, int errnum,
                           const char *detail);

#endif
