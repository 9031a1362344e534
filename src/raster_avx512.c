/*
 * raster_avx512 — the scanline walk (raster_kernel.h) 16 pixels a step.
 * Built with the AVX512 flags (Makefile, as light_avx512.c); chosen only
 * where the light kernel's dispatch runs AVX512 (raster_for).
 */
#ifndef __AVX512F__
#error "build with the AVX512 flags"
#endif

#include "raster_common.h"

#define RK_LANES 16
#define RK_NAME(name) name##_avx512
#include "raster_kernel.h"
