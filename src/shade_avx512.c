/*
 * shade_avx512 — shade.c again, built with -mavx512f (Makefile, as
 * light_avx512.c): the resolvers' AVX-512 twins, which shade_resolver
 * hands out where the light kernel's dispatch runs AVX-512. Textured
 * records sample 16 pixels a step (texture_kernel.h); untextured ones go
 * on to the AVX2 twins, the code they ran before (SHADE_UNTEXTURED_AVX2).
 * Lane for lane the operations of the baseline build, in its order (no
 * FMA: -ffp-contract=off), so the pixels have the same bits.
 */
#ifndef __AVX512F__
#error "build with -mavx512f"
#endif

#define SHADE_ISA avx512
#define SHADE_UNTEXTURED_AVX2 1
#include "shade.c"
