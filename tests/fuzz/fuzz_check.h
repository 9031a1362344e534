/*
 * fuzz_check — what both fuzz targets check of a frame (issue 7): A is 0
 * or 1, RGB is 0 and Z is +inf where nothing is drawn, Z is finite and not
 * negative where something is, no NaN in RGB unless the scene itself holds
 * a non-finite light or material value, no −inf ever, and the covered
 * count is the renderer's own.
 *
 * FUZZ_FAIL reports a broken invariant: abort() under libFuzzer (the input
 * becomes a crash artifact), cmocka's fail_msg in test_fuzz_regress.c,
 * which defines it before including the targets.
 */
#ifndef ILLUM_FUZZ_CHECK_H
#define ILLUM_FUZZ_CHECK_H

#include "illum/illum.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#ifndef FUZZ_FAIL
#define FUZZ_FAIL(...) (fprintf(stderr, "fuzz: " __VA_ARGS__), fputc('\n', stderr), abort())
#endif

/* nan_ok: NaN and −inf are let through — only for a scene that itself
 * holds a non-finite light or material value (inf · 0 has no exact value);
 * never for finite inputs, however far their products overflow (SHADING.md
 * §8: an output channel is NaN only where an input is NaN; a term whose
 * exact value is 0 adds exactly 0). z_any: any Z where covered (was for
 * B5, fixed; no caller passes true). */
static inline void fuzz_check_frame_z(const illum_renderer *r, bool nan_ok, bool z_any) {
    illum_image im;
    illum_renderer_image(r, &im);
    uint64_t covered = 0;
    for (size_t i = 0; i < (size_t)im.width * (size_t)im.height; i++) {
        const float *p = &im.rgba[4 * i];
        if (p[3] != 0.0f && p[3] != 1.0f) FUZZ_FAIL("pixel %zu: A = %g", i, (double)p[3]);
        for (int c = 0; c < 3; c++) {
            if (isnan(p[c]) && !nan_ok) FUZZ_FAIL("pixel %zu channel %d is NaN", i, c);
            if (isinf(p[c]) && p[c] < 0 && !nan_ok) FUZZ_FAIL("pixel %zu channel %d is -inf", i, c);
            if (p[3] == 0.0f && p[c] != 0.0f) FUZZ_FAIL("empty pixel %zu has colour %g", i, (double)p[c]);
        }
        if (im.depth) {
            float z = im.depth[i];
            if (p[3] == 0.0f && !(isinf(z) && z > 0)) FUZZ_FAIL("empty pixel %zu: Z = %g", i, (double)z);
            if (p[3] == 1.0f && !z_any && !(isfinite(z) && z >= 0.0f)) FUZZ_FAIL("covered pixel %zu: Z = %g", i, (double)z);
        }
        covered += p[3] == 1.0f;
    }
    illum_stats st;
    illum_renderer_stats(r, &st);
    if (st.pixels_covered != covered)
        FUZZ_FAIL("%llu pixels covered, the stats say %llu", (unsigned long long)covered,
                  (unsigned long long)st.pixels_covered);
}

static inline void fuzz_check_frame(const illum_renderer *r, bool nan_ok) {
    fuzz_check_frame_z(r, nan_ok, false);
}

#endif
