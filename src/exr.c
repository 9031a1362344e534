/*
 * exr — output stage: the OpenEXR writer, through OpenEXRCore's C API
 * (SHADING.md §7).
 *
 * in:  illum_image (linear RGBA float, row 0 at the top; optional Z) and
 *      illum_output_options
 * out: a single-part scanline file, data window (0,0)–(w−1,h−1), line
 *      order increasing Y (row 0 first), ZIP compression (16 lines a
 *      chunk), channels R G B A in half (float on request) and optionally
 *      Z, always 32-bit float.
 *
 * Invariants: the pixel values are converted here, not by OpenEXR: the
 * exposed value, in double, is rounded once, to half by round-to-nearest-
 * even (overflow to inf, NaN kept) or to float32; the library only packs
 * and compresses. EXR keeps its channel list sorted
 * (A B G R Z), so each of the pipeline's channels is bound by name, never
 * by position. Bytes reach the disk through image_file (a temporary file
 * beside the target, renamed when complete), so a failure at any step
 * leaves no file.
 */
#include "image.h"

#include <errno.h>
#include <math.h>
#include <openexr.h>
#include <stdlib.h>
#include <string.h>

enum { CH_R, CH_G, CH_B, CH_A, CH_Z, CH_COUNT };

/* What one chunk of converted pixels looks like: CH_COUNT planes of
 * rows × width values, each plane contiguous (line stride = width). */
typedef struct chunk_planes {
    unsigned char *plane[CH_COUNT];
    int bytes[CH_COUNT]; /* per value: 2 (half) or 4 (float) */
} chunk_planes;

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

/* One rounding, from the exposed double to the file's type. A NaN is
 * written from the float itself, so that its bits survive (a float →
 * double → float trip would quiet a signalling NaN). */
static void store_value(unsigned char *dst, int bytes, float v, double exposed) {
    if (bytes == 2) {
        uint16_t h = isnan(v) ? image_float_to_half(v) : image_double_to_half(exposed);
        memcpy(dst, &h, sizeof h);
    } else {
        float f = isnan(v) ? v : (float)exposed;
        memcpy(dst, &f, sizeof f);
    }
}

/* Rows y0 … y0+rows−1 of the image, exposed, clamped and converted. */
static void fill_chunk(const illum_image *image, const image_exposure *ex, bool depth, int y0,
                       int rows, const chunk_planes *cp) {
    size_t w = (size_t)image->width;
    for (int r = 0; r < rows; r++) {
        const float *src = image->rgba + ((size_t)(y0 + r) * w) * 4;
        const float *z = depth ? image->depth + (size_t)(y0 + r) * w : NULL;
        size_t base = (size_t)r * w;
        for (size_t x = 0; x < w; x++) {
            const float *px = src + 4 * x;
            size_t i = base + x;
            for (int c = 0; c < 3; c++)
                store_value(cp->plane[c] + i * (size_t)cp->bytes[c], cp->bytes[c], px[c],
                            image_expose(px[c], ex));
            store_value(cp->plane[CH_A] + i * (size_t)cp->bytes[CH_A], cp->bytes[CH_A], px[3],
                        (double)px[3]);
            if (z) memcpy(cp->plane[CH_Z] + i * sizeof(float), &z[x], sizeof(float));
        }
    }
}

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
static exr_result_t bind_channels(exr_encode_pipeline_t *enc, const chunk_planes *cp,
                                  int width) {
    for (int i = 0; i < enc->channel_count; i++) {
        exr_coding_channel_info_t *ch = &enc->channels[i];
        int c = channel_of(ch->channel_name);
        if (c < 0 || !cp->plane[c]) return EXR_ERR_INVALID_ARGUMENT;
        ch->encode_from_ptr = cp->plane[c];
        ch->user_bytes_per_element = (int16_t)cp->bytes[c];
        ch->user_data_type = (uint16_t)(cp->bytes[c] == 2 ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT);
        ch->user_pixel_stride = cp->bytes[c];
        ch->user_line_stride = cp->bytes[c] * width;
    }
    return EXR_ERR_SUCCESS;
}

typedef struct exr_job {
    const illum_image *image;
    image_exposure exposure;
    bool float32, depth;
    const char *step; /* the OpenEXRCore call that failed, for the message */
    bool out_of_memory;
    exr_result_t (*library_compress)(exr_encode_pipeline_t *enc);
} exr_job;

/* OpenEXRCore keeps the deflated bytes when they come out exactly as long
 * as the packed chunk (it falls back to the raw bytes only when they are
 * longer). A reader sees packed size = unpacked size and takes them as
 * raw pixels: a corrupt chunk. Seen here with Debian's 3.1.5 on random
 * float data (test_exr_incompressible_chunks), reported upstream for
 * 3.4.7 as issue #2306 and fixed by PR #2307. The wrapper stores the raw
 * chunk whenever compression did not make it smaller, as the file format
 * wants; with a fixed library it changes nothing. */
static exr_result_t compress_no_equal_size(exr_encode_pipeline_t *enc) {
    const exr_job *job = enc->encoding_user_data;
    exr_result_t rv = job->library_compress(enc);
    if (rv == EXR_ERR_SUCCESS && enc->compressed_bytes >= enc->packed_bytes &&
        enc->compressed_buffer && enc->packed_buffer &&
        enc->compressed_buffer != enc->packed_buffer &&
        enc->compressed_alloc_size >= enc->packed_bytes) {
        memcpy(enc->compressed_buffer, enc->packed_buffer, enc->packed_bytes);
        enc->compressed_bytes = enc->packed_bytes;
    }
    return rv;
}

/* Header, then every chunk, into the open context. */
static exr_result_t write_part(exr_context_t ctx, exr_job *job) {
    const illum_image *image = job->image;
    exr_pixel_type_t colour = job->float32 ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
    int part = 0;
    exr_result_t rv;

    job->step = "exr_add_part";
    rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part);
    if (rv != EXR_ERR_SUCCESS) return rv;

    job->step = "exr_initialize_required_attr_simple";
    rv = exr_initialize_required_attr_simple(ctx, part, image->width, image->height,
                                             EXR_COMPRESSION_ZIP);
    if (rv != EXR_ERR_SUCCESS) return rv;

    job->step = "exr_add_channel";
    static const char *const names[CH_COUNT] = {"R", "G", "B", "A", "Z"};
    for (int c = 0; c < CH_COUNT; c++) {
        if (c == CH_Z && !job->depth) break;
        rv = exr_add_channel(ctx, part, names[c], c == CH_Z ? EXR_PIXEL_FLOAT : colour,
                             EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
        if (rv != EXR_ERR_SUCCESS) return rv;
    }

    job->step = "exr_write_header";
    rv = exr_write_header(ctx);
    if (rv != EXR_ERR_SUCCESS) return rv;

    int32_t lines = 0;
    job->step = "exr_get_scanlines_per_chunk";
    rv = exr_get_scanlines_per_chunk(ctx, part, &lines);
    if (rv != EXR_ERR_SUCCESS) return rv;
    if (lines <= 0) return EXR_ERR_INVALID_ARGUMENT;

    /* One buffer for the planes of a chunk. */
    size_t w = (size_t)image->width;
    size_t rows_max = (size_t)(lines < image->height ? lines : image->height);
    chunk_planes cp = {{NULL}, {0}};
    size_t total = 0, offset[CH_COUNT];
    for (int c = 0; c < CH_COUNT; c++) {
        cp.bytes[c] = c == CH_Z || job->float32 ? 4 : 2;
        offset[c] = total;
        if (c != CH_Z || job->depth) total += rows_max * w * (size_t)cp.bytes[c];
    }
    unsigned char *buffer = malloc(total);
    if (!buffer) {
        job->step = "the chunk buffer";
        job->out_of_memory = true;
        return EXR_ERR_OUT_OF_MEMORY;
    }
    for (int c = 0; c < CH_COUNT; c++)
        if (c != CH_Z || job->depth) cp.plane[c] = buffer + offset[c];

    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    bool started = false;
    for (int y = 0; y < image->height && rv == EXR_ERR_SUCCESS; y += lines) {
        exr_chunk_info_t ci;
        job->step = "exr_write_scanline_chunk_info";
        rv = exr_write_scanline_chunk_info(ctx, part, y, &ci);
        if (rv != EXR_ERR_SUCCESS) break;
        if (ci.start_y != y || ci.height <= 0 || (size_t)ci.height > rows_max ||
            ci.width != image->width) {
            rv = EXR_ERR_INCORRECT_CHUNK;
            break;
        }
        fill_chunk(image, &job->exposure, job->depth, y, ci.height, &cp);

        if (!started) {
            job->step = "exr_encoding_initialize";
            rv = exr_encoding_initialize(ctx, part, &ci, &enc);
            if (rv != EXR_ERR_SUCCESS) break;
            started = true;
        } else {
            job->step = "exr_encoding_update";
            rv = exr_encoding_update(ctx, part, &ci, &enc);
            if (rv != EXR_ERR_SUCCESS) break;
        }
        job->step = "binding the channels";
        rv = bind_channels(&enc, &cp, image->width);
        if (rv != EXR_ERR_SUCCESS) break;
        if (y == 0) {
            job->step = "exr_encoding_choose_default_routines";
            rv = exr_encoding_choose_default_routines(ctx, part, &enc);
            if (rv != EXR_ERR_SUCCESS) break;
            if (enc.compress_fn) {
                job->library_compress = enc.compress_fn;
                enc.encoding_user_data = job;
                enc.compress_fn = compress_no_equal_size;
            }
        }
        job->step = "exr_encoding_run";
        rv = exr_encoding_run(ctx, part, &enc);
    }
    if (started) exr_encoding_destroy(ctx, &enc);
    free(buffer);
    return rv;
}

illum_result illum_image_write_exr(const illum_image *image, const char *path,
                                   const illum_output_options *options) {
    static const illum_output_options defaults = {0};
    if (!options) options = &defaults;
    illum_result result = image_check_write_args(image, path, options, "EXR");
    if (result != ILLUM_OK) return result;
    const illum_logger *logger = &options->logger;

    exr_job job = {
        .image = image,
        .float32 = options->float32,
        .depth = options->depth,
        .step = "exr_start_write",
    };
    image_exposure_init(options->exposure, options->clamp, &job.exposure);

    image_file file;
    result = image_file_create(path, logger, &file);
    if (result != ILLUM_OK) return result;

    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet_errors;
    init.user_data = &file;
    init.write_fn = write_to_file;

    exr_context_t ctx = NULL;
    exr_result_t rv = exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv == EXR_ERR_SUCCESS) rv = write_part(ctx, &job);
    if (ctx) {
        /* exr_finish writes what is still pending; its result counts only
         * when everything before succeeded. */
        exr_result_t fin = exr_finish(&ctx);
        if (rv == EXR_ERR_SUCCESS && fin != EXR_ERR_SUCCESS) {
            job.step = "exr_finish";
            rv = fin;
        }
    }

    if (rv != EXR_ERR_SUCCESS || file.error) {
        if (file.error) {
            image_log_write_error(logger, path, file.error, NULL);
        } else {
            illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: OpenEXR: %s (in %s)", path,
                      exr_get_default_error_message(rv), job.step);
        }
        image_file_discard(&file);
        return rv == EXR_ERR_OUT_OF_MEMORY || job.out_of_memory ? ILLUM_OUT_OF_MEMORY
                                                                : ILLUM_IO_ERROR;
    }
    return image_file_commit(&file, logger);
}
