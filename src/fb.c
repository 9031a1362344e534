/*
 * fb — framebuffer planes (see fb.h).
 */
#include "fb.h"

#include <math.h>
#include <string.h>

illum_result fb_init(fb *f, int width, int height, bool z, bool gbuffer,
                     const illum_allocator *a) {
    memset(f, 0, sizeof *f);
    size_t n = (size_t)width * (size_t)height;
    f->width = width, f->height = height;
    f->depth = illum_alloc(a, n * sizeof(float));
    f->id = illum_alloc(a, n * sizeof(uint32_t));
    f->rgba = illum_alloc(a, n * 4 * sizeof(float));
    f->z = z ? illum_alloc(a, n * sizeof(float)) : NULL;
    bool ok = f->depth && f->id && f->rgba && (!z || f->z);
    if (gbuffer) {
        for (int c = 0; c < 3; c++) {
            ok = (f->gn[c] = illum_alloc(a, n * sizeof(float))) && ok;
            ok = (f->gp[c] = illum_alloc(a, n * sizeof(float))) && ok;
        }
        ok = (f->gmat = illum_alloc(a, n * sizeof(uint32_t))) && ok;
    }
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
    for (int c = 0; c < 3; c++) {
        illum_free(a, f->gn[c]);
        illum_free(a, f->gp[c]);
    }
    illum_free(a, f->gmat);
    memset(f, 0, sizeof *f);
}

void fb_clear_rows(fb *f, int y0, int y1) {
    size_t i0 = (size_t)y0 * (size_t)f->width, n = (size_t)(y1 - y0) * (size_t)f->width;
    memset(f->depth + i0, 0, n * sizeof(float));
    memset(f->id + i0, 0xff, n * sizeof(uint32_t));
    memset(f->rgba + 4 * i0, 0, 4 * n * sizeof(float));
    if (f->z)
        for (size_t i = 0; i < n; i++) f->z[i0 + i] = INFINITY;
}

void fb_clear_visibility(fb *f, int y0, int y1) {
    size_t i0 = (size_t)y0 * (size_t)f->width, n = (size_t)(y1 - y0) * (size_t)f->width;
    memset(f->depth + i0, 0, n * sizeof(float));
    memset(f->id + i0, 0xff, n * sizeof(uint32_t));
}
