/*
 * fb — framebuffer planes (see fb.h).
 */
#include "fb.h"

#include <math.h>
#include <string.h>

illum_result fb_init(fb *f, int width, int height, const fb_layout *l, const illum_allocator *a) {
    memset(f, 0, sizeof *f);
    size_t n = (size_t)width * (size_t)height;
    f->width = width, f->height = height;
    bool ok = (f->depth = illum_alloc(a, n * sizeof(float))) != NULL;
    ok = (f->id = illum_alloc(a, n * sizeof(uint32_t))) && ok;
    ok = (f->rgba = illum_alloc(a, n * 4 * sizeof(float))) && ok;
    if (l->z) ok = (f->z = illum_alloc(a, n * sizeof(float))) && ok;
    if (!ok) {
        fb_free(f, a);
        return ILLUM_OUT_OF_MEMORY;
    }
    return ILLUM_OK;
}

void fb_free(fb *f, const illum_allocator *a) {
    illum_free(a, f->depth);
    illum_free(a, f->id);
    illum_free(a, f->rgba);
    illum_free(a, f->z);
    memset(f, 0, sizeof *f);
}

void fb_clear_visibility(fb *f, int y0, int y1, int x0, int x1) {
    for (int y = y0; y < y1; y++) {
        const size_t i0 = fb_row(f, y) + (size_t)x0, n = (size_t)(x1 - x0);
        memset(f->depth + i0, 0, n * sizeof(float));
        memset(f->id + i0, 0xff, n * sizeof(uint32_t));
    }
}

void fb_clear_rows(fb *f, int y0, int y1) {
    fb_clear_visibility(f, y0, y1, 0, f->width);
    size_t i0 = fb_row(f, y0), n = (size_t)(y1 - y0) * (size_t)f->width;
    memset(f->rgba + 4 * i0, 0, 4 * n * sizeof(float));
    if (f->z)
        for (size_t i = 0; i < n; i++) f->z[i0 + i] = INFINITY;
}
