/*
 * exr — output stage: the OpenEXR writer, through OpenEXRCore's C API
 * (SHADING.md §7), whole images and streams of bands.
 *
 * in:  bands of an illum_image (linear RGBA float, row 0 at the top;
 *      optional Z), in any order, from any threads, and
 *      illum_output_options
 * out: a single-part scanline file, data window (0,0)–(w−1,h−1), line
 *      order increasing Y (row 0 first), the options' compression
 *      (default ZIP, 16 lines a chunk), channels R G B A in half (float on
 *      request) and optionally Z, always 32-bit float.
 *
 * How: a chunk is converted and compressed by the thread that delivers
 * its last row (each thread on an encoder of its own, taken from a free
 * list), then written in chunk order: the thread whose chunk is the next
 * one writes it and every later chunk already waiting; a chunk done
 * before its predecessors waits, compressed, in memory. Rows of a chunk
 * that arrive in several bands wait, converted, in a buffer of that chunk
 * alone. illum_image_write_exr is the same stream fed chunk by chunk by a
 * pool of threads. So the bytes of a file depend only on the pixels and
 * the options, never on the threads or the order of the bands.
 *
 * Invariants: the pixel values are converted here, not by OpenEXR: the
 * exposed value, in double, is rounded once, to half by round-to-nearest-
 * even (overflow to inf, NaN kept) or to float32, in the IEEE mode
 * whatever the calling thread's (the renderer's workers flush
 * subnormals); the library only packs and compresses. EXR keeps its
 * channel list sorted (A B G R Z), so each of the pipeline's channels is
 * bound by name, never by position. Bytes reach the disk through
 * image_file (a temporary file beside the target, renamed when complete),
 * so a failure at any step leaves no file. The logger is called only from
 * open and close, on the caller's thread.
 */
#include "image.h"
#include "pool.h"

#include <assert.h>
#include <errno.h>
#include <libdeflate.h>
#include <math.h>
#include <openexr.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

enum { CH_R, CH_G, CH_B, CH_A, CH_Z, CH_COUNT };

/* The deflate level of ZIP and ZIPS unless the options say: from the
 * measurement of `make bench-output` (README). */
enum { ZIP_LEVEL = 1 };

/* An encoder: OpenEXRCore's pipeline (its packed, compressed and scratch
 * buffers) and the planes of one chunk, used by one thread at a time. */
typedef struct encoder {
    exr_encode_pipeline_t enc;
    exr_result_t (*library_compress)(exr_encode_pipeline_t *enc);
    bool started;
    unsigned char *planes; /* a chunk's planes, when it converts whole chunks */
    /* ZIP and ZIPS: libdeflate's compressor, the predicted bytes, the
     * zlib stream */
    struct libdeflate_compressor *deflate;
    unsigned char *predicted, *zipped;
    size_t zipped_size;
    struct encoder *next;  /* in the free list */
    struct encoder *all;   /* every encoder of the stream */
} encoder;

typedef struct chunk_state {
    int rows;               /* rows delivered */
    unsigned char *stage;   /* the planes, while the rows come in several bands */
    unsigned char *bytes;   /* compressed, waiting for the chunks before it */
    size_t size;
} chunk_state;

typedef struct exr_stream {
    illum_image_stream base;
    image_file file;
    char *path;
    illum_logger logger;
    exr_context_t ctx;
    int width, height, lines, nchunks;
    bool depth, f16c;       /* f16c: the CPU converts to half (x86) */
    int zip_level;          /* > 0: ZIP or ZIPS, deflated here */
    image_exposure exposure;
    int bytes[CH_COUNT];    /* per value: 2 (half) or 4 (float); 0: no channel */
    size_t plane_offset[CH_COUNT], chunk_bytes;
    exr_chunk_info_t *info; /* per chunk, from exr_write_scanline_chunk_info */
    chunk_state *chunks;
    unsigned char *row_done; /* per row: delivered */

    pthread_mutex_t lock;   /* everything below, and the rows/stage fields */
    encoder *free_encoders, *encoders; /* free, and all (through ->all) */
    int next;               /* first chunk not written */
    image_failure failure;
} exr_stream;

static int64_t write_to_file(exr_const_context_t ctxt, void *user, const void *buffer,
                             uint64_t size, uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
    (void)ctxt;
    (void)error_cb;
    image_file *f = user;
    if (size > (uint64_t)INT64_MAX || size > (uint64_t)SIZE_MAX) {
        if (!f->error) f->error = EFBIG;
        return -1;
    }
    return image_file_pwrite(f, buffer, (size_t)size, offset) ? (int64_t)size : -1;
}

/* OpenEXRCore prints its messages to stderr unless given a handler; ours
 * stays quiet and the writer reports one line through the logger from the
 * result code (asking the context for its user data from inside the
 * handler could deadlock on the context's lock). */
static void quiet_errors(exr_const_context_t ctxt, exr_result_t code, const char *msg) {
    (void)ctxt;
    (void)code;
    (void)msg;
}

/* ---- Conversion ----------------------------------------------------------- */

/* The exposed value of an RGB channel in half, rounded once from the
 * exposed double, a NaN from the float itself so that its payload
 * survives. */
static inline uint16_t half_exposed(float v, const image_exposure *ex) {
    return isnan(v) ? image_float_to_half(v) : image_double_to_half(image_expose(v, ex));
}

/* The clamp of image_expose in float: at EV 0 the exposed value is the
 * float itself, so this is the same value (NaN kept). */
static inline float clamp01(float v) {
    return v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <cpuid.h>
#include <immintrin.h>
#define HAVE_F16C_ROW 1
/* F16C (cpuid 1, ECX bit 29) with the OS saving the AVX state that its
 * VEX encoding needs (__builtin_cpu_supports checks that for "avx"). */
static bool has_f16c(void) {
    unsigned a, b, c = 0, d;
    return __builtin_cpu_supports("avx") && __get_cpuid(1, &a, &b, &c, &d) && (c & bit_F16C);
}

/* The EV 0 row on F16C, four pixels at a time: VCVTPS2PH rounds to
 * nearest even (the immediate 0, whatever MXCSR says) and quiets a NaN
 * keeping the top of its payload — the bits of image_float_to_half for
 * every float (test_exr compares them). maxps/minps return their second
 * operand for a NaN, so the clamp keeps NaN and −0 as clamp01 does. */
__attribute__((target("sse2,f16c"))) static size_t half_row_f16c(const float *src, size_t w, bool clamp,
                                                                  uint16_t *r, uint16_t *g, uint16_t *b,
                                                                  uint16_t *a) {
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    size_t x = 0;
    for (; x + 4 <= w; x += 4, src += 16) {
        __m128 p0 = _mm_loadu_ps(src), p1 = _mm_loadu_ps(src + 4), p2 = _mm_loadu_ps(src + 8),
               p3 = _mm_loadu_ps(src + 12);
        _MM_TRANSPOSE4_PS(p0, p1, p2, p3); /* R, G, B, A of the four */
        if (clamp) {
            p0 = _mm_min_ps(one, _mm_max_ps(zero, p0));
            p1 = _mm_min_ps(one, _mm_max_ps(zero, p1));
            p2 = _mm_min_ps(one, _mm_max_ps(zero, p2));
        }
        _mm_storel_epi64((__m128i *)(void *)(r + x), _mm_cvtps_ph(p0, 0));
        _mm_storel_epi64((__m128i *)(void *)(g + x), _mm_cvtps_ph(p1, 0));
        _mm_storel_epi64((__m128i *)(void *)(b + x), _mm_cvtps_ph(p2, 0));
        _mm_storel_epi64((__m128i *)(void *)(a + x), _mm_cvtps_ph(p3, 0));
    }
    return x;
}
#endif

/* One row of pixels into the four half planes; A is never exposed. f16c:
 * the CPU has it. */
static void half_row(const float *restrict src, size_t w, const image_exposure *ex, bool f16c,
                     uint16_t *restrict r, uint16_t *restrict g, uint16_t *restrict b,
                     uint16_t *restrict a) {
    size_t x0 = 0;
#ifdef HAVE_F16C_ROW
    if (ex->scale == 1.0 && f16c) {
        x0 = half_row_f16c(src, w, ex->clamp, r, g, b, a);
        src += 4 * x0;
    }
#else
    (void)f16c;
#endif
    if (ex->scale == 1.0 && !ex->clamp) {
        for (size_t x = x0; x < w; x++, src += 4) {
            r[x] = image_float_to_half(src[0]), g[x] = image_float_to_half(src[1]);
            b[x] = image_float_to_half(src[2]), a[x] = image_float_to_half(src[3]);
        }
    } else if (ex->scale == 1.0) {
        for (size_t x = x0; x < w; x++, src += 4) {
            r[x] = image_float_to_half(clamp01(src[0])), g[x] = image_float_to_half(clamp01(src[1]));
            b[x] = image_float_to_half(clamp01(src[2])), a[x] = image_float_to_half(src[3]);
        }
    } else {
        for (size_t x = 0; x < w; x++, src += 4) {
            r[x] = half_exposed(src[0], ex), g[x] = half_exposed(src[1], ex);
            b[x] = half_exposed(src[2], ex), a[x] = image_float_to_half(src[3]);
        }
    }
}

/* The same in float (a float → double → float trip would quiet a
 * signalling NaN, so a NaN is copied). */
static void float_row(const float *restrict src, size_t w, const image_exposure *ex,
                      float *restrict r, float *restrict g, float *restrict b, float *restrict a) {
    for (size_t x = 0; x < w; x++, src += 4) {
        r[x] = isnan(src[0]) ? src[0] : (float)image_expose(src[0], ex);
        g[x] = isnan(src[1]) ? src[1] : (float)image_expose(src[1], ex);
        b[x] = isnan(src[2]) ? src[2] : (float)image_expose(src[2], ex);
        a[x] = src[3];
    }
}

/* Rows [a, b) of the image, from band (its first row is y0), into the
 * planes of the chunk starting at row cy0. */
static void convert_rows(const exr_stream *s, const illum_image *band, int y0, int a, int b,
                         int cy0, unsigned char *planes) {
    size_t w = (size_t)s->width;
    for (int y = a; y < b; y++) {
        const float *src = band->rgba + (size_t)(y - y0) * w * 4;
        size_t base = (size_t)(y - cy0) * w;
        unsigned char *p[CH_COUNT];
        for (int c = 0; c < CH_COUNT; c++)
            p[c] = planes + s->plane_offset[c] + base * (size_t)s->bytes[c];
        if (s->bytes[CH_R] == 2)
            half_row(src, w, &s->exposure, s->f16c, (uint16_t *)(void *)p[CH_R], (uint16_t *)(void *)p[CH_G],
                     (uint16_t *)(void *)p[CH_B], (uint16_t *)(void *)p[CH_A]);
        else
            float_row(src, w, &s->exposure, (float *)(void *)p[CH_R], (float *)(void *)p[CH_G],
                      (float *)(void *)p[CH_B], (float *)(void *)p[CH_A]);
        if (s->depth) memcpy(p[CH_Z], band->depth + (size_t)(y - y0) * w, w * sizeof(float));
    }
}

/* ---- Encoding --------------------------------------------------------------- */

static int channel_of(const char *name) {
    if (!name || !name[0] || name[1]) return -1;
    switch (name[0]) {
    case 'R': return CH_R;
    case 'G': return CH_G;
    case 'B': return CH_B;
    case 'A': return CH_A;
    case 'Z': return CH_Z;
    default: return -1;
    }
}

/* Points each of the pipeline's channels (in the file's sorted order) at
 * its plane. */
static exr_result_t bind_channels(const exr_stream *s, exr_encode_pipeline_t *enc,
                                  unsigned char *planes) {
    for (int i = 0; i < enc->channel_count; i++) {
        exr_coding_channel_info_t *ch = &enc->channels[i];
        int c = channel_of(ch->channel_name);
        if (c < 0 || !s->bytes[c]) return EXR_ERR_INVALID_ARGUMENT;
        int b = s->bytes[c];
        ch->encode_from_ptr = planes + s->plane_offset[c];
        ch->user_bytes_per_element = (int16_t)b;
        ch->user_data_type = (uint16_t)(b == 2 ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT);
        ch->user_pixel_stride = b;
        ch->user_line_stride = b * s->width;
    }
    return EXR_ERR_SUCCESS;
}

/* OpenEXRCore keeps the deflated bytes when they come out exactly as long
 * as the packed chunk (it falls back to the raw bytes only when they are
 * longer). A reader sees packed size = unpacked size and takes them as
 * raw pixels: a corrupt chunk. Seen here with Debian's 3.1.5 on random
 * float data (test_exr_incompressible_chunks), reported upstream for
 * 3.4.7 as issue #2306 and fixed by PR #2307. The wrapper stores the raw
 * chunk whenever compression did not make it smaller, as the file format
 * wants; with a fixed library it changes nothing. */
static exr_result_t compress_no_equal_size(exr_encode_pipeline_t *enc) {
    const encoder *e = enc->encoding_user_data;
    exr_result_t rv = e->library_compress(enc);
    if (rv == EXR_ERR_SUCCESS && enc->compressed_bytes >= enc->packed_bytes &&
        enc->compressed_buffer && enc->packed_buffer &&
        enc->compressed_buffer != enc->packed_buffer &&
        enc->compressed_alloc_size >= enc->packed_bytes) {
        memcpy(enc->compressed_buffer, enc->packed_buffer, enc->packed_bytes);
        enc->compressed_bytes = enc->packed_bytes;
    }
    return rv;
}

/* EXR's ZIP, done here with libdeflate (OpenEXRCore 3.1 deflates with
 * zlib: slower, for a larger file; README): the packed bytes split into
 * the even and the odd ones (each half in order), each byte replaced by
 * its difference from the one before + 128 (mod 256), and that deflated
 * into a zlib stream. A chunk that does not get smaller is stored raw, as
 * the format wants. The bytes to write: *out, *size. */
static exr_result_t zip_chunk(const exr_stream *s, encoder *e, const unsigned char *packed,
                              size_t n, const void **out, size_t *size) {
    if (!e->deflate && !(e->deflate = libdeflate_alloc_compressor(s->zip_level)))
        return EXR_ERR_OUT_OF_MEMORY;
    if (!e->predicted && !(e->predicted = malloc(s->chunk_bytes))) return EXR_ERR_OUT_OF_MEMORY;
    if (!e->zipped) {
        e->zipped_size = libdeflate_zlib_compress_bound(e->deflate, s->chunk_bytes);
        if (!(e->zipped = malloc(e->zipped_size))) return EXR_ERR_OUT_OF_MEMORY;
    }
    /* In one pass: byte i of the split sequence is packed[2i] (first
     * half) or packed[2(i − half) + 1], its predecessor the one before in
     * that sequence. */
    unsigned char *t = e->predicted;
    size_t half = (n + 1) / 2, odd = n / 2;
    t[0] = packed[0];
    for (size_t i = 1; i < half; i++) t[i] = (unsigned char)(packed[2 * i] - packed[2 * i - 2] + 128u);
    if (odd) t[half] = (unsigned char)(packed[1] - packed[2 * half - 2] + 128u);
    for (size_t i = 1; i < odd; i++)
        t[half + i] = (unsigned char)(packed[2 * i + 1] - packed[2 * i - 1] + 128u);
    size_t z = libdeflate_zlib_compress(e->deflate, t, n, e->zipped, e->zipped_size);
    if (z > 0 && z < n) {
        *out = e->zipped, *size = z;
    } else {
        *out = packed, *size = n;
    }
    return EXR_ERR_SUCCESS;
}

/* An encoder from the free list, or a new one; NULL when out of memory
 * (the failure is then recorded). Under the lock. */
static encoder *take_encoder(exr_stream *s) {
    encoder *e = s->free_encoders;
    if (e) {
        s->free_encoders = e->next;
        return e;
    }
    /* as many as threads deliver bands at once */
    if (!(e = calloc(1, sizeof *e))) {
        image_fail(&s->failure, ILLUM_OUT_OF_MEMORY, "out of memory (an encoder)");
        return NULL;
    }
    e->all = s->encoders;
    s->encoders = e;
    return e;
}

static void give_encoder(exr_stream *s, encoder *e) {
    pthread_mutex_lock(&s->lock);
    e->next = s->free_encoders;
    s->free_encoders = e;
    pthread_mutex_unlock(&s->lock);
}

/* Writes chunk k. Under the lock, k = s->next. */
static void write_chunk(exr_stream *s, int k, const void *data, size_t size) {
    exr_result_t rv = exr_write_scanline_chunk(s->ctx, 0, s->info[k].start_y, data, size);
    if (rv != EXR_ERR_SUCCESS)
        image_fail(&s->failure, ILLUM_IO_ERROR, "OpenEXR: %s (in exr_write_scanline_chunk)",
                   exr_get_default_error_message(rv));
    s->next++;
}

/* Chunk k compressed: written now with every later one waiting when it is
 * the next, else kept until it is. */
static void submit_chunk(exr_stream *s, int k, const void *data, size_t size) {
    pthread_mutex_lock(&s->lock);
    if (s->failure.result == ILLUM_OK) {
        if (k == s->next) {
            write_chunk(s, k, data, size);
            while (s->failure.result == ILLUM_OK && s->next < s->nchunks &&
                   s->chunks[s->next].bytes) {
                chunk_state *c = &s->chunks[s->next];
                write_chunk(s, s->next, c->bytes, c->size);
                free(c->bytes);
                c->bytes = NULL;
            }
        } else {
            unsigned char *copy = malloc(size);
            if (copy) {
                memcpy(copy, data, size);
                s->chunks[k].bytes = copy;
                s->chunks[k].size = size;
            } else {
                image_fail(&s->failure, ILLUM_OUT_OF_MEMORY, "out of memory (a chunk)");
            }
        }
    }
    pthread_mutex_unlock(&s->lock);
}

/* Compresses chunk k from planes on encoder e and submits it. */
static void encode_chunk(exr_stream *s, encoder *e, int k, unsigned char *planes) {
    exr_encode_pipeline_t *enc = &e->enc;
    const exr_chunk_info_t *ci = &s->info[k];
    const char *step = "exr_encoding_initialize";
    exr_result_t rv;
    if (!e->started) {
        rv = exr_encoding_initialize(s->ctx, 0, ci, enc);
        e->started = rv == EXR_ERR_SUCCESS;
        if (rv == EXR_ERR_SUCCESS) {
            step = "binding the channels";
            rv = bind_channels(s, enc, planes);
        }
        if (rv == EXR_ERR_SUCCESS) {
            step = "exr_encoding_choose_default_routines";
            rv = exr_encoding_choose_default_routines(s->ctx, 0, enc);
        }
        if (rv == EXR_ERR_SUCCESS) {
            if (s->zip_level) {
                enc->compress_fn = NULL; /* packing only: zip_chunk deflates */
            } else if (enc->compress_fn) {
                e->library_compress = enc->compress_fn;
                enc->encoding_user_data = e;
                enc->compress_fn = compress_no_equal_size;
            }
            /* this file writes the chunks itself, in order */
            enc->yield_until_ready_fn = NULL;
            enc->write_fn = NULL;
        }
    } else {
        step = "exr_encoding_update";
        rv = exr_encoding_update(s->ctx, 0, ci, enc);
        if (rv == EXR_ERR_SUCCESS) {
            step = "binding the channels";
            rv = bind_channels(s, enc, planes);
        }
    }
    if (rv == EXR_ERR_SUCCESS) {
        step = "exr_encoding_run";
        rv = exr_encoding_run(s->ctx, 0, enc);
    }
    const void *bytes = enc->compressed_buffer;
    size_t size = enc->compressed_bytes;
    if (rv == EXR_ERR_SUCCESS && s->zip_level) {
        step = "deflating the chunk";
        rv = zip_chunk(s, e, enc->packed_buffer, enc->packed_bytes, &bytes, &size);
    }
    if (rv == EXR_ERR_SUCCESS && (!bytes || size == 0)) rv = EXR_ERR_INCORRECT_CHUNK;
    if (rv != EXR_ERR_SUCCESS) {
        pthread_mutex_lock(&s->lock);
        image_fail(&s->failure, rv == EXR_ERR_OUT_OF_MEMORY ? ILLUM_OUT_OF_MEMORY : ILLUM_IO_ERROR,
                   "OpenEXR: %s (in %s)", exr_get_default_error_message(rv), step);
        pthread_mutex_unlock(&s->lock);
        return;
    }
    submit_chunk(s, k, bytes, size);
}

/* ---- Bands ------------------------------------------------------------------ */

/* Rows [a, b) of chunk k (rows [cy0, cy1)) from band: converted straight
 * into an encoder's planes when the band holds the whole chunk, else into
 * the chunk's own buffer until its last rows arrive. false once the
 * stream has failed. */
static bool band_chunk(exr_stream *s, const illum_image *band, int y0, int k, int a, int b) {
    int cy0 = k * s->lines, cy1 = cy0 + s->lines < s->height ? cy0 + s->lines : s->height;
    bool whole = a == cy0 && b == cy1;
    chunk_state *c = &s->chunks[k];
    encoder *e = NULL;
    unsigned char *planes = NULL;

    pthread_mutex_lock(&s->lock);
    bool ok = s->failure.result == ILLUM_OK;
    for (int y = a; ok && y < b; y++) {
        if (s->row_done[y]) {
            image_fail(&s->failure, ILLUM_INVALID_ARGUMENT, "row %d delivered twice", y);
            ok = false;
        }
        s->row_done[y] = 1;
    }
    if (ok && whole) {
        e = take_encoder(s);
        ok = e != NULL;
    } else if (ok && !c->stage) {
        if (!(c->stage = malloc(s->chunk_bytes))) {
            image_fail(&s->failure, ILLUM_OUT_OF_MEMORY, "out of memory (a chunk buffer)");
            ok = false;
        }
    }
    if (ok && !whole) planes = c->stage;
    pthread_mutex_unlock(&s->lock);
    if (!ok) return false;

    if (whole) {
        if (!e->planes && !(e->planes = malloc(s->chunk_bytes))) {
            pthread_mutex_lock(&s->lock);
            image_fail(&s->failure, ILLUM_OUT_OF_MEMORY, "out of memory (a chunk buffer)");
            pthread_mutex_unlock(&s->lock);
            give_encoder(s, e);
            return false;
        }
        convert_rows(s, band, y0, a, b, cy0, e->planes);
        encode_chunk(s, e, k, e->planes);
        give_encoder(s, e);
        return true;
    }

    /* Rows of different bands are different bytes of the buffer; the
     * count under the lock orders them before the thread that finds the
     * chunk complete. */
    convert_rows(s, band, y0, a, b, cy0, planes);
    pthread_mutex_lock(&s->lock);
    c->rows += b - a;
    bool complete = c->rows == cy1 - cy0 && s->failure.result == ILLUM_OK;
    if (complete) {
        e = take_encoder(s);
        c->stage = NULL; /* this thread's now */
        complete = e != NULL;
        if (!e) c->stage = planes;
    }
    pthread_mutex_unlock(&s->lock);
    if (complete) {
        encode_chunk(s, e, k, planes);
        free(planes);
        give_encoder(s, e);
    }
    return true;
}

static void exr_band(illum_image_stream *base, const illum_image *band, int y0, int y1) {
    exr_stream *s = (exr_stream *)base;
    const char *problem = image_band_problem(band, y0, y1, s->width, s->height, s->depth);
    if (problem) {
        pthread_mutex_lock(&s->lock);
        image_fail(&s->failure, ILLUM_INVALID_ARGUMENT, "%s (rows %d … %d)", problem, y0, y1);
        pthread_mutex_unlock(&s->lock);
        return;
    }
    unsigned long mode = pool_fp_exact_enter();
    for (int k = y0 / s->lines; k < s->nchunks && k * s->lines < y1; k++) {
        int a = k * s->lines > y0 ? k * s->lines : y0;
        int b = (k + 1) * s->lines < y1 ? (k + 1) * s->lines : y1;
        if (!band_chunk(s, band, y0, k, a, b)) break;
    }
    pool_fp_leave(mode);
}

/* ---- Open and close ----------------------------------------------------------- */

/* The encoders' buffers (exr_encoding_destroy needs the context). */
static void destroy_encoders(exr_stream *s) {
    for (encoder *e = s->encoders; e; e = e->all) {
        if (e->started && s->ctx) exr_encoding_destroy(s->ctx, &e->enc);
        e->started = false;
    }
}

static void release(exr_stream *s) {
    destroy_encoders(s);
    if (s->ctx) exr_finish(&s->ctx);
    for (encoder *e = s->encoders, *next; e; e = next) {
        next = e->all;
        libdeflate_free_compressor(e->deflate);
        free(e->predicted);
        free(e->zipped);
        free(e->planes);
        free(e);
    }
    for (int k = 0; s->chunks && k < s->nchunks; k++) {
        free(s->chunks[k].stage);
        free(s->chunks[k].bytes);
    }
    free(s->chunks);
    free(s->info);
    free(s->row_done);
    free(s->path);
    pthread_mutex_destroy(&s->lock);
    free(s);
}

static illum_result exr_finish_stream(illum_image_stream *base, bool commit) {
    exr_stream *s = (exr_stream *)base;
    const illum_logger *logger = &s->logger;
    destroy_encoders(s);
    illum_result result = ILLUM_OK;
    if (commit && s->failure.result == ILLUM_OK && s->next < s->nchunks) {
        int y = 0;
        while (y < s->height && s->row_done[y]) y++;
        image_fail(&s->failure, ILLUM_INVALID_ARGUMENT, "row %d was never delivered", y);
    }
    if (commit && s->failure.result != ILLUM_OK) {
        result = s->failure.result;
        if (s->file.error) image_log_write_error(logger, s->path, s->file.error, NULL);
        else image_log_write_error(logger, s->path, 0, s->failure.message);
    }
    if (commit && result == ILLUM_OK) {
        /* exr_finish writes what is still pending. */
        exr_result_t fin = exr_finish(&s->ctx);
        if (fin != EXR_ERR_SUCCESS || s->file.error) {
            if (s->file.error) image_log_write_error(logger, s->path, s->file.error, NULL);
            else
                illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: OpenEXR: %s (in exr_finish)",
                          s->path, exr_get_default_error_message(fin));
            result = ILLUM_IO_ERROR;
        }
    }
    if (commit && result == ILLUM_OK) {
        result = image_file_commit(&s->file, logger);
    } else {
        if (s->ctx) exr_finish(&s->ctx);
        image_file_discard(&s->file);
    }
    release(s);
    return result;
}

static const exr_compression_t compressions[ILLUM_COMPRESSION_COUNT] = {
    [ILLUM_COMPRESSION_DEFAULT] = EXR_COMPRESSION_ZIP, [ILLUM_COMPRESSION_NONE] = EXR_COMPRESSION_NONE,
    [ILLUM_COMPRESSION_RLE] = EXR_COMPRESSION_RLE,     [ILLUM_COMPRESSION_ZIPS] = EXR_COMPRESSION_ZIPS,
    [ILLUM_COMPRESSION_ZIP] = EXR_COMPRESSION_ZIP,     [ILLUM_COMPRESSION_PIZ] = EXR_COMPRESSION_PIZ,
};

/* Header and chunk table: everything before the first band. */
static exr_result_t start_file(exr_stream *s, const illum_output_options *o, const char **step) {
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet_errors;
    init.user_data = &s->file;
    init.write_fn = write_to_file;
    int part = 0;
    exr_result_t rv;

    *step = "exr_start_write";
    if ((rv = exr_start_write(&s->ctx, s->path, EXR_WRITE_FILE_DIRECTLY, &init))) return rv;
    *step = "exr_add_part";
    if ((rv = exr_add_part(s->ctx, NULL, EXR_STORAGE_SCANLINE, &part))) return rv;
    *step = "exr_initialize_required_attr_simple";
    if ((rv = exr_initialize_required_attr_simple(s->ctx, part, s->width, s->height,
                                                  compressions[o->compression])))
        return rv;
    *step = "exr_add_channel";
    static const char *const names[CH_COUNT] = {"R", "G", "B", "A", "Z"};
    for (int c = 0; c < CH_COUNT; c++) {
        if (!s->bytes[c]) continue;
        rv = exr_add_channel(s->ctx, part, names[c], s->bytes[c] == 2 ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
                             EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
        if (rv) return rv;
    }
    *step = "exr_write_header";
    if ((rv = exr_write_header(s->ctx))) return rv;
    *step = "exr_get_scanlines_per_chunk";
    if ((rv = exr_get_scanlines_per_chunk(s->ctx, part, &s->lines))) return rv;
    if (s->lines <= 0) return EXR_ERR_INVALID_ARGUMENT;
    s->nchunks = (s->height + s->lines - 1) / s->lines;

    size_t rows = (size_t)(s->lines < s->height ? s->lines : s->height);
    for (int c = 0; c < CH_COUNT; c++) {
        s->plane_offset[c] = s->chunk_bytes;
        s->chunk_bytes += rows * (size_t)s->width * (size_t)s->bytes[c];
    }
    s->info = calloc((size_t)s->nchunks, sizeof *s->info);
    s->chunks = calloc((size_t)s->nchunks, sizeof *s->chunks);
    s->row_done = calloc((size_t)s->height, 1);
    *step = "the chunk tables";
    if (!s->info || !s->chunks || !s->row_done) return EXR_ERR_OUT_OF_MEMORY;
    *step = "exr_write_scanline_chunk_info";
    for (int k = 0; k < s->nchunks; k++) {
        exr_chunk_info_t *ci = &s->info[k];
        if ((rv = exr_write_scanline_chunk_info(s->ctx, part, k * s->lines, ci))) return rv;
        if (ci->start_y != k * s->lines || ci->height <= 0 || (size_t)ci->height > rows ||
            ci->width != s->width)
            return EXR_ERR_INCORRECT_CHUNK;
    }
    return EXR_ERR_SUCCESS;
}

illum_result illum_image_stream_open_exr(const char *path, int width, int height,
                                         const illum_output_options *options,
                                         illum_image_stream **out) {
    static const illum_output_options defaults = {0};
    assert(out);
    *out = NULL;
    if (!options) options = &defaults;
    illum_result result = image_check_stream_args(path, width, height, options, "EXR");
    if (result != ILLUM_OK) return result;
    const illum_logger *logger = &options->logger;

    exr_stream *s = calloc(1, sizeof *s);
    char *name = strdup(path);
    if (!s || !name) {
        free(s), free(name);
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
        return ILLUM_OUT_OF_MEMORY;
    }
    s->base = (illum_image_stream){.band = exr_band, .finish = exr_finish_stream};
    s->path = name;
    s->logger = *logger;
    s->width = width, s->height = height;
    s->depth = options->depth;
    if (options->compression == ILLUM_COMPRESSION_ZIPS || options->compression == ILLUM_COMPRESSION_ZIP ||
        options->compression == ILLUM_COMPRESSION_DEFAULT)
        s->zip_level = options->zip_level ? options->zip_level : ZIP_LEVEL;
    image_exposure_init(options->exposure, options->clamp, &s->exposure);
#ifdef HAVE_F16C_ROW
    s->f16c = has_f16c();
#endif
    for (int c = 0; c < CH_COUNT; c++) s->bytes[c] = c == CH_Z || options->float32 ? 4 : 2;
    if (!s->depth) s->bytes[CH_Z] = 0;
    pthread_mutex_init(&s->lock, NULL);

    result = image_file_create(s->path, logger, &s->file);
    if (result != ILLUM_OK) {
        s->file = (image_file){.fd = -1};
        release(s);
        return result;
    }
    const char *step = "";
    exr_result_t rv = start_file(s, options, &step);
    if (rv != EXR_ERR_SUCCESS || s->file.error) {
        if (s->file.error) image_log_write_error(logger, path, s->file.error, NULL);
        else
            illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: OpenEXR: %s (in %s)", path,
                      exr_get_default_error_message(rv), step);
        if (s->ctx) exr_finish(&s->ctx);
        image_file_discard(&s->file);
        release(s);
        return rv == EXR_ERR_OUT_OF_MEMORY ? ILLUM_OUT_OF_MEMORY : ILLUM_IO_ERROR;
    }
    *out = &s->base;
    return ILLUM_OK;
}

/* ---- Every format's stream ----------------------------------------------------- */

void illum_image_stream_band(void *stream, const illum_image *band, int y0, int y1) {
    illum_image_stream *s = stream;
    assert(s && band);
    s->band(s, band, y0, y1);
}

illum_result illum_image_stream_close(illum_image_stream *stream) {
    return stream ? stream->finish(stream, true) : ILLUM_INVALID_ARGUMENT;
}

void illum_image_stream_discard(illum_image_stream *stream) {
    if (stream) stream->finish(stream, false);
}

typedef struct feed_job {
    const illum_image *image;
    illum_image_stream *stream;
    int rows, bands;
    atomic_int next;
} feed_job;

static void feed_bands(void *arg, int worker) {
    (void)worker;
    feed_job *j = arg;
    const illum_image *im = j->image;
    size_t w = (size_t)im->width;
    for (int k; (k = atomic_fetch_add(&j->next, 1)) < j->bands;) {
        int y0 = k * j->rows, y1 = y0 + j->rows < im->height ? y0 + j->rows : im->height;
        illum_image band = {.width = im->width, .height = y1 - y0,
                            .rgba = im->rgba + (size_t)y0 * w * 4,
                            .depth = im->depth ? im->depth + (size_t)y0 * w : NULL};
        j->stream->band(j->stream, &band, y0, y1);
    }
}

void image_feed_stream(const illum_image *image, illum_image_stream *s, int rows, int threads) {
    feed_job job = {.image = image, .stream = s, .rows = rows,
                    .bands = (image->height + rows - 1) / rows};
    atomic_init(&job.next, 0);
    if (threads == 0) threads = pool_cpus();
    if (threads > job.bands) threads = job.bands;
    pool *p = NULL;
    if (threads > 1 && pool_create(threads, NULL, &p) == ILLUM_OK) {
        pool_run(p, feed_bands, &job);
        pool_destroy(p, NULL);
    } else {
        feed_bands(&job, 0);
    }
}

/* ---- The whole image ------------------------------------------------------------- */

illum_result illum_image_write_exr(const illum_image *image, const char *path,
                                   const illum_output_options *options) {
    static const illum_output_options defaults = {0};
    if (!options) options = &defaults;
    illum_result result = image_check_write_args(image, path, options, "EXR");
    if (result != ILLUM_OK) return result;
    illum_image_stream *stream = NULL;
    result = illum_image_stream_open_exr(path, image->width, image->height, options, &stream);
    if (result != ILLUM_OK) return result;
    /* one chunk a band */
    image_feed_stream(image, stream, ((exr_stream *)stream)->lines, options->threads);
    return illum_image_stream_close(stream);
}
