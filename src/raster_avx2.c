/*
 * raster_avx2 — the scanline walk (raster_kernel.h) 8 pixels a step.
 * Built with the AVX2 flags (Makefile, as light_avx2.c); chosen only
 * where the light kernel's dispatch runs AVX2 (raster_for).
 */
#ifndef __AVX2__
#error "build with the AVX2 flags"
#endif

#include "raster_common.h"

#define RK_LANES 8
#define RK_NAME(name) name##_avx2
#include "raster_kernel.h"
