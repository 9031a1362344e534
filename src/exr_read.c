/*
 * exr_read — the OpenEXR reader, through OpenEXRCore's C API: the input of
 * `illum compare` (issue 6), symmetric to exr.c.
 *
 * in:  a single-part scan-line OpenEXR file (this writer's, glpeer's, or
 *      any other) with channels R, G, B in half or float, optionally A and
 *      Z (half or float), any compression OpenEXRCore decodes
 * out: an illum_image whose planes the caller owns (illum_image_release):
 *      RGBA float, row 0 = the data window's top row; A = 1 everywhere when
 *      the file has no A; depth only when the file has Z.
 *
 * Invariants: half values are widened exactly (every half is a float);
 * channels are found by name (EXR sorts them), never by position; tiled,
 * deep, multi-part files and subsampled or UINT channels are refused with
 * ILLUM_UNSUPPORTED rather than misread. Nothing is left allocated on an
 * error.
 */
#include "image.h"

#include <assert.h>
#include <openexr.h>
#include <stdlib.h>
#include <string.h>

enum { P_R, P_G, P_B, P_A, P_Z, P_COUNT };

static int plane_of(const char *name) {
    static const char *const names[P_COUNT] = {"R", "G", "B", "A", "Z"};
    for (int p = 0; p < P_COUNT; p++)
        if (!strcmp(name, names[p])) return p;
    return -1;
}

static void quiet_errors(exr_const_context_t ctxt, exr_result_t code, const char *msg) {
    (void)ctxt, (void)code, (void)msg; /* reported once, through the logger */
}

/* What an OpenEXRCore code means for the caller. */
static illum_result from_exr(exr_result_t rv) {
    switch (rv) {
    case EXR_ERR_SUCCESS: return ILLUM_OK;
    case EXR_ERR_OUT_OF_MEMORY: return ILLUM_OUT_OF_MEMORY;
    case EXR_ERR_FILE_ACCESS:
    case EXR_ERR_READ_IO: return ILLUM_IO_ERROR;
    default: return ILLUM_PARSE_ERROR;
    }
}

typedef struct reader {
    exr_context_t ctx;
    int width, height, lines;
    int bytes[P_COUNT];        /* 0: channel absent; 2 half, 4 float */
    unsigned char *raw[P_COUNT]; /* the file's values, plane by plane */
} reader;

static illum_result fail(const illum_logger *log, const char *path, illum_result r,
                         const char *what) {
    illum_log(log, ILLUM_LOG_ERROR, "%s: %s", path, what);
    return r;
}

/* Header checks and the planes. */
static illum_result open_file(reader *rd, const char *path, const illum_logger *log) {
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet_errors;
    exr_result_t rv = exr_start_read(&rd->ctx, path, &init);
    if (rv != EXR_ERR_SUCCESS)
        return fail(log, path, from_exr(rv), exr_get_default_error_message(rv));
    int parts = 0;
    exr_storage_t storage;
    if (exr_get_count(rd->ctx, &parts) != EXR_ERR_SUCCESS || parts != 1)
        return fail(log, path, ILLUM_UNSUPPORTED, "not a single-part file");
    if (exr_get_storage(rd->ctx, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE)
        return fail(log, path, ILLUM_UNSUPPORTED, "tiled or deep images are not read");
    exr_attr_box2i_t dw;
    if ((rv = exr_get_data_window(rd->ctx, 0, &dw)) != EXR_ERR_SUCCESS)
        return fail(log, path, from_exr(rv), "no data window");
    int64_t w = (int64_t)dw.max.x - dw.min.x + 1, h = (int64_t)dw.max.y - dw.min.y + 1;
    if (w < 1 || h < 1 || w > (1 << 24) || h > (1 << 24) || w * h > ((int64_t)1 << 31))
        return fail(log, path, ILLUM_TOO_LARGE, "data window empty or too large");
    rd->width = (int)w, rd->height = (int)h;
    if ((rv = exr_get_scanlines_per_chunk(rd->ctx, 0, &rd->lines)) != EXR_ERR_SUCCESS || rd->lines < 1)
        return fail(log, path, ILLUM_PARSE_ERROR, "bad scan lines per chunk");

    const exr_attr_chlist_t *cl = NULL;
    if ((rv = exr_get_channels(rd->ctx, 0, &cl)) != EXR_ERR_SUCCESS)
        return fail(log, path, from_exr(rv), "no channel list");
    for (int i = 0; i < cl->num_channels; i++) {
        const exr_attr_chlist_entry_t *e = &cl->entries[i];
        int p = plane_of(e->name.str);
        if (p < 0) continue; /* other channels are skipped */
        if (e->x_sampling != 1 || e->y_sampling != 1)
            return fail(log, path, ILLUM_UNSUPPORTED, "subsampled channels are not read");
        if (e->pixel_type != EXR_PIXEL_HALF && e->pixel_type != EXR_PIXEL_FLOAT)
            return fail(log, path, ILLUM_UNSUPPORTED, "UINT channels are not read");
        rd->bytes[p] = e->pixel_type == EXR_PIXEL_HALF ? 2 : 4;
    }
    if (!rd->bytes[P_R] || !rd->bytes[P_G] || !rd->bytes[P_B])
        return fail(log, path, ILLUM_UNSUPPORTED, "no R, G and B channels");
    size_t n = (size_t)w * (size_t)h;
    for (int p = 0; p < P_COUNT; p++)
        if (rd->bytes[p] && !(rd->raw[p] = malloc(n * (size_t)rd->bytes[p])))
            return fail(log, path, ILLUM_OUT_OF_MEMORY, "out of memory");
    return ILLUM_OK;
}

/* Every chunk, decoded into the raw planes in the file's own types. */
static illum_result decode_all(reader *rd, const char *path, const illum_logger *log) {
    exr_attr_box2i_t dw;
    exr_get_data_window(rd->ctx, 0, &dw);
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    bool started = false;
    exr_result_t rv = EXR_ERR_SUCCESS;
    for (int64_t y = dw.min.y; y <= dw.max.y && rv == EXR_ERR_SUCCESS; y += rd->lines) {
        exr_chunk_info_t ci;
        if ((rv = exr_read_scanline_chunk_info(rd->ctx, 0, (int)y, &ci)) != EXR_ERR_SUCCESS) break;
        rv = started ? exr_decoding_update(rd->ctx, 0, &ci, &dec)
                     : exr_decoding_initialize(rd->ctx, 0, &ci, &dec);
        if (rv != EXR_ERR_SUCCESS) break;
        int64_t first = ci.start_y - dw.min.y; /* row of the chunk's first line */
        if (first < 0 || first + ci.height > rd->height) {
            rv = EXR_ERR_CORRUPT_CHUNK;
            break;
        }
        for (int c = 0; c < dec.channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            int p = plane_of(ch->channel_name);
            if (p < 0 || !rd->bytes[p]) {
                ch->decode_to_ptr = NULL; /* skipped by the decoder */
                continue;
            }
            int b = rd->bytes[p];
            ch->decode_to_ptr = rd->raw[p] + (size_t)first * (size_t)rd->width * (size_t)b;
            ch->user_pixel_stride = b;
            ch->user_line_stride = b * rd->width;
            ch->user_bytes_per_element = (int16_t)b;
            ch->user_data_type = (uint16_t)(b == 2 ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT);
        }
        if (!started) {
            started = true;
            if ((rv = exr_decoding_choose_default_routines(rd->ctx, 0, &dec)) != EXR_ERR_SUCCESS) break;
        }
        rv = exr_decoding_run(rd->ctx, 0, &dec);
    }
    if (started) exr_decoding_destroy(rd->ctx, &dec);
    if (rv != EXR_ERR_SUCCESS)
        return fail(log, path, from_exr(rv), exr_get_default_error_message(rv));
    return ILLUM_OK;
}

static float value(const unsigned char *raw, int bytes, size_t i) {
    if (bytes == 2) {
        uint16_t h;
        memcpy(&h, raw + 2 * i, 2);
        return image_half_to_float(h);
    }
    float f;
    memcpy(&f, raw + 4 * i, 4);
    return f;
}

illum_result illum_image_read_exr(const char *path, const illum_logger *logger, illum_image *out) {
    assert(path && out); /* logger may be NULL */
    *out = (illum_image){0};
    if (!*path) {
        illum_log(logger, ILLUM_LOG_ERROR, "EXR reader: the path is empty");
        return ILLUM_INVALID_ARGUMENT;
    }
    reader rd = {0};
    illum_result r = open_file(&rd, path, logger);
    if (r == ILLUM_OK) r = decode_all(&rd, path, logger);
    float *rgba = NULL, *depth = NULL;
    size_t n = (size_t)rd.width * (size_t)rd.height;
    if (r == ILLUM_OK) {
        rgba = malloc(n * 4 * sizeof(float));
        if (rd.bytes[P_Z]) depth = malloc(n * sizeof(float));
        if (!rgba || (rd.bytes[P_Z] && !depth)) r = fail(logger, path, ILLUM_OUT_OF_MEMORY, "out of memory");
    }
    if (r == ILLUM_OK) {
        for (size_t i = 0; i < n; i++) {
            for (int c = 0; c < 3; c++) rgba[4 * i + (size_t)c] = value(rd.raw[c], rd.bytes[c], i);
            rgba[4 * i + 3] = rd.bytes[P_A] ? value(rd.raw[P_A], rd.bytes[P_A], i) : 1.0f;
            if (depth) depth[i] = value(rd.raw[P_Z], rd.bytes[P_Z], i);
        }
        *out = (illum_image){.width = rd.width, .height = rd.height, .rgba = rgba, .depth = depth};
    } else {
        free(rgba), free(depth);
    }
    for (int p = 0; p < P_COUNT; p++) free(rd.raw[p]);
    if (rd.ctx) exr_finish(&rd.ctx);
    return r;
}

void illum_image_release(illum_image *image) {
    if (!image) return;
    /* The planes were allocated by illum_image_read_exr (or
     * compare/analytic code using the same rule) as writable memory. */
    free((void *)(uintptr_t)image->rgba);
    free((void *)(uintptr_t)image->depth);
    *image = (illum_image){0};
}
