/*
 * raster — scanline rasteriser (see raster.h): the 4-lane walk of
 * raster_kernel.h, the choice of an ISA's, and the centre test of small
 * records.
 */
#include "raster_common.h"
#include "light.h"

#define RK_LANES 4
#define RK_NAME(name) name
#include "raster_kernel.h"

/* The walks a build leaves out are those the lighting kernel's dispatch
 * leaves out (light_dispatch.c); light_isa_supported says what this CPU
 * runs. */
raster_fn raster_for(illum_isa isa) {
    if (isa == ILLUM_ISA_DEFAULT) isa = light_isa_detect();
    else if (!light_isa_supported(isa)) isa = ILLUM_ISA_SCALAR;
    switch (isa) {
#if defined(__x86_64__) || defined(__i386__)
#ifndef LIGHT_NO_AVX2
    case ILLUM_ISA_AVX2: return raster_tri_avx2;
#endif
#ifndef LIGHT_NO_AVX512
    case ILLUM_ISA_AVX512: return raster_tri_avx512;
#endif
#endif
    default: return raster_tri;
    }
}

bool raster_covers_any(const tri *t) {
    edge_fns ef;
    edge_fns_init(t, &ef);
    for (int y = t->row0; y < t->row1; y++) {
        int64_t e0 = ef.e[0], e1 = ef.e[1], e2 = ef.e[2];
        for (int x = t->col0; x < t->col1; x++, e0 += ef.dx[0], e1 += ef.dx[1], e2 += ef.dx[2])
            if ((e0 & e1 & e2) < 0) return true;
        ef.e[0] += ef.dy[0], ef.e[1] += ef.dy[1], ef.e[2] += ef.dy[2];
    }
    return false;
}
