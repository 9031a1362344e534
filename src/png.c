/*
 * png — output stage: the PNG preview, through libpng (SHADING.md §7).
 *
 * in:  illum_image (linear RGBA float, row 0 at the top) and
 *      illum_output_options (exposure; the clamp is always applied here)
 * out: an 8-bit RGB, non-interlaced PNG with an sRGB chunk: each channel
 *      exposed (× 2^EV), clamped to [0, 1], encoded with the sRGB transfer
 *      function of IEC 61966-2-1 and rounded to the nearest code. NaN
 *      gives 0. A is not written (the background is already in RGB).
 *
 * Invariants: libpng reports errors by longjmp; everything it could leak
 * (its structs, the row buffer, the temporary file) is owned outside the
 * setjmp frame and released on both paths. Bytes reach the disk through
 * image_file, so a failure leaves no file.
 */
#include "image.h"

#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct png_sink {
    image_file *file;
    const illum_logger *logger;
    const char *path;
    char message[200]; /* libpng's error message, when it gave one */
} png_sink;

static void on_error(png_structp png, png_const_charp msg) {
    png_sink *s = png_get_error_ptr(png);
    snprintf(s->message, sizeof s->message, "libpng: %s", msg ? msg : "error");
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg) {
    png_sink *s = png_get_error_ptr(png);
    illum_log(s->logger, ILLUM_LOG_WARNING, "%s: libpng: %s", s->path, msg ? msg : "warning");
}

static void on_write(png_structp png, png_bytep data, size_t size) {
    png_sink *s = png_get_io_ptr(png);
    if (!image_file_write(s->file, data, size)) png_error(png, "write failed");
}

static void on_flush(png_structp png) {
    (void)png; /* image_file has no buffer of its own; commit does the fsync */
}

static void convert_row(const illum_image *image, const image_exposure *ex,
                        const image_srgb8_table *srgb, int y, unsigned char *row) {
    const float *src = image->rgba + (size_t)y * (size_t)image->width * 4;
    for (size_t x = 0; x < (size_t)image->width; x++)
        for (int c = 0; c < 3; c++)
            row[3 * x + (size_t)c] = image_srgb8_lookup(srgb, image_expose(src[4 * x + (size_t)c], ex));
}

/* The libpng part. png and info live only in here; on a longjmp back to
 * the setjmp they are destroyed there and nothing else is held. */
static illum_result encode(const illum_image *image, const image_exposure *ex,
                           const image_srgb8_table *srgb, png_sink *sink, unsigned char *row) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, sink, on_error, on_warning);
    if (!png) return ILLUM_OUT_OF_MEMORY;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return ILLUM_OUT_OF_MEMORY;
    }
    /* png and info are not changed after this point, so their values are
     * still defined after a longjmp (C11 7.13.2.1). */
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return ILLUM_IO_ERROR;
    }
    png_set_write_fn(png, sink, on_write, on_flush);
    png_set_IHDR(png, info, (png_uint_32)image->width, (png_uint_32)image->height, 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    for (int y = 0; y < image->height; y++) {
        convert_row(image, ex, srgb, y, row);
        png_write_row(png, row);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return ILLUM_OK;
}

illum_result illum_image_write_png(const illum_image *image, const char *path,
                                   const illum_output_options *options) {
    static const illum_output_options defaults = {0};
    if (!options) options = &defaults;
    illum_result result = image_check_write_args(image, path, options, "PNG");
    if (result != ILLUM_OK) return result;
    const illum_logger *logger = &options->logger;

    image_exposure ex;
    image_exposure_init(options->exposure, true, &ex);
    image_srgb8_table srgb;
    image_srgb8_table_init(&srgb);

    /* width ≤ 2^24 (image_check_write_args), so 3 · width fits. */
    unsigned char *row = malloc((size_t)image->width * 3);
    if (!row) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
        return ILLUM_OUT_OF_MEMORY;
    }

    image_file file;
    result = image_file_create(path, logger, &file);
    if (result != ILLUM_OK) {
        free(row);
        return result;
    }

    png_sink sink = {.file = &file, .logger = logger, .path = path, .message = ""};
    result = encode(image, &ex, &srgb, &sink, row);
    free(row);

    if (result != ILLUM_OK || file.error) {
        if (file.error) image_log_write_error(logger, path, file.error, NULL);
        else if (result == ILLUM_OUT_OF_MEMORY)
            illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
        else
            image_log_write_error(logger, path, 0, sink.message[0] ? sink.message : NULL);
        image_file_discard(&file);
        return result == ILLUM_OUT_OF_MEMORY ? result : ILLUM_IO_ERROR;
    }
    return image_file_commit(&file, logger);
}
