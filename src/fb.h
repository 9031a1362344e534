/*
 * fb — the framebuffer planes of a frame, or of one band of it at a time
 * (the renderer's band_local mode). Row 0 of the image is the top; pixel
 * (x, y) is at index fb_row(f, y) + x in every plane: rows from y0 on.
 *
 *   visibility  depth (reversed-Z d of the nearest fragment) and id (its
 *               record, or FB_RESOLVED once its colour is in rgba), written
 *               by raster band by band — cleared, and read, only in the
 *               columns a band's records reach (render_jobs.c's tiles). A
 *               band drawn in one flush is drawn in its worker's own
 *               visibility planes of a band, which an fb with y0 at the
 *               band's first row describes (render_jobs.c's band_planes);
 *               one drawn in several flushes of a frame, in the frame's;
 *   colour      rgba (A = coverage), written by resolve (which lights and
 *               interpolates straight into it) and, where nothing is drawn,
 *               by the frame's finish; the view-space depth z (NULL unless
 *               asked for).
 * There is no G-buffer: a pixel's colour is computed when its record is
 * resolved, in the same band pass that rasterised it, so a band's planes
 * stay in cache from raster to colour.
 */
#ifndef ILLUM_FB_H
#define ILLUM_FB_H

#include "common.h"

#include <string.h>

#define FB_EMPTY UINT32_MAX           /* nothing drawn */
#define FB_RESOLVED (UINT32_MAX - 1)  /* covered; its colour is in rgba */

typedef struct fb {
    int width, height; /* of the planes: height rows from image row y0 */
    int y0;
    float *depth;
    uint32_t *id;
    float *rgba;
    float *z;
} fb;

/* The index of pixel (0, y) in every plane. */
static inline size_t fb_row(const fb *f, int y) {
    return (size_t)(y - f->y0) * (size_t)f->width;
}

/* ---- Writing RGBA pixels ----
 *
 * A frame's colour plane is larger than the caches and is not read again
 * while the frame is drawn, so the renderer may write it with streaming
 * stores (x86's movntps: render_frame.h's stream), which skip reading each
 * line from memory before writing it — half the memory traffic of a normal
 * store. A streaming store that leaves part of a line unwritten costs more
 * than it saves, so a run streams only the pixels whose whole 64-byte line
 * it writes (fb_stream_lines); the others, and every pixel where there are
 * no streaming stores (ARM, the small build), get a normal store. The bits
 * are the same either way. fb_stream_fence orders a thread's streaming
 * stores before what it writes next: a band's, before another thread may
 * read it. */
typedef float fb_quad __attribute__((vector_size(16)));

#if defined(__SSE__) && !defined(ILLUM_SMALL)
#include <xmmintrin.h>
#define FB_STREAM 1
#else
#define FB_STREAM 0
#endif

/* The pixels [from, to) of a run of n pixels from rgba on that stream: the
 * lines it covers whole, four pixels each from `from` on; none (0, 0)
 * unless stream. */
typedef struct fb_lines {
    size_t from, to;
} fb_lines;

static inline fb_lines fb_stream_lines(const float *rgba, size_t n, bool stream) {
    fb_lines l = {0, 0};
    const uintptr_t at = (uintptr_t)rgba;
    if (!FB_STREAM || !stream || at % 16) return l;
    const size_t head = (64 - at % 64) % 64 / 16; /* pixels before the first line */
    if (n >= head + 4) l.from = head, l.to = head + (n - head) / 4 * 4;
    return l;
}

/* The pixel px (its 4 floats) := v, streamed if nt. */
static inline void fb_put(float *px, fb_quad v, bool nt) {
#if FB_STREAM
    if (nt) {
        _mm_stream_ps(px, (__m128)v);
        return;
    }
#else
    (void)nt;
#endif
    memcpy(px, &v, sizeof v);
}

static inline void fb_stream_fence(void) {
#if FB_STREAM
    _mm_sfence();
#endif
}

/* The pixels rgba[0 … 16) := R, G, B (a vector each) and A = 1: a 4 × 4
 * transpose in registers, one store a pixel, streamed if nt (a whole
 * line: fb_stream_lines). */
static inline void fb_store_rgb1_quad(fb_quad r, fb_quad g, fb_quad b, float *rgba, bool nt) {
#if defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 12)
    const fb_quad one = {1.0f, 1.0f, 1.0f, 1.0f};
    const fb_quad rg_lo = __builtin_shufflevector(r, g, 0, 4, 1, 5);
    const fb_quad b1_lo = __builtin_shufflevector(b, one, 0, 4, 1, 5);
    const fb_quad rg_hi = __builtin_shufflevector(r, g, 2, 6, 3, 7);
    const fb_quad b1_hi = __builtin_shufflevector(b, one, 2, 6, 3, 7);
    fb_put(rgba, __builtin_shufflevector(rg_lo, b1_lo, 0, 1, 4, 5), nt);
    fb_put(rgba + 4, __builtin_shufflevector(rg_lo, b1_lo, 2, 3, 6, 7), nt);
    fb_put(rgba + 8, __builtin_shufflevector(rg_hi, b1_hi, 0, 1, 4, 5), nt);
    fb_put(rgba + 12, __builtin_shufflevector(rg_hi, b1_hi, 2, 3, 6, 7), nt);
#else
    for (int k = 0; k < 4; k++) fb_put(rgba + 4 * k, (fb_quad){r[k], g[k], b[k], 1.0f}, nt);
#endif
}

/* n pixels from rgba on := px, streamed where the lines allow. */
static inline void fb_fill(float *rgba, size_t n, fb_quad px, bool stream) {
    const fb_lines l = fb_stream_lines(rgba, n, stream);
    size_t k = 0;
    for (; k < l.from; k++) fb_put(rgba + 4 * k, px, false);
    for (; k < l.to; k++) fb_put(rgba + 4 * k, px, true);
    for (; k < n; k++) fb_put(rgba + 4 * k, px, false);
}

/* The planes a frame needs beside visibility and colour: the Z plane or not. */
typedef struct fb_layout {
    bool z;
} fb_layout;

/* Planes of width × height pixels, from image row 0 (y0 may move them). */
illum_result fb_init(fb *f, int width, int height, const fb_layout *l, const illum_allocator *a);
void fb_free(fb *f, const illum_allocator *a);

/* Empties columns [x0, x1) of rows [y0, y1) of the visibility buffer. */
void fb_clear_visibility(fb *f, int y0, int y1, int x0, int x1);

/* Empties rows [y0, y1) of the output planes too (a failed frame). */
void fb_clear_rows(fb *f, int y0, int y1);

#endif
