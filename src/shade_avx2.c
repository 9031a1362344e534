/*
 * shade_avx2 — shade.c again, built with -mavx2 (Makefile, as light_avx2.c):
 * the resolvers' AVX2 twins, which shade_resolver hands out where the
 * light kernel's dispatch runs AVX2. Every lane does the operations of the
 * baseline build in its order (no FMA: -ffp-contract=off), so the pixels
 * have the same bits (test_shade, test_golden).
 */
#ifndef __AVX2__
#error "build with -mavx2"
#endif

#define SHADE_ISA avx2
#include "shade.c"
