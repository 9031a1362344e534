/*
 * light_sse2 — the lighting kernel (light_kernel.h) for SSE2: 4 lanes of
 * float, masks as all-ones float lanes, no FMA (vf_fmadd rounds twice,
 * which the accuracy analysis of light_kernel.h allows: a few 2⁻²⁴ more;
 * the same bits as the scalar kernel, light_scalar.c).
 *
 * In: light_env, light_batch (view space). Out: batch->out.
 * The x86-64 baseline; built with -msse2 (Makefile) for 32-bit x86 too.
 */
#ifndef __SSE2__
#error "build with -msse2"
#endif

#include "light.h"

#include <emmintrin.h>

#define LK_ISA sse2
#define VF_LANES 4

typedef __m128 vf;
typedef __m128i vi;
typedef __m128 vm;

static inline vf vf_load(const float *p) { return _mm_load_ps(p); }
static inline void vf_store(float *p, vf a) { _mm_store_ps(p, a); }
static inline vf vf_set1(float x) { return _mm_set1_ps(x); }
static inline vf vf_add(vf a, vf b) { return _mm_add_ps(a, b); }
static inline vf vf_sub(vf a, vf b) { return _mm_sub_ps(a, b); }
static inline vf vf_mul(vf a, vf b) { return _mm_mul_ps(a, b); }
static inline vf vf_div(vf a, vf b) { return _mm_div_ps(a, b); }
static inline vf vf_sqrt(vf a) { return _mm_sqrt_ps(a); }
static inline vf vf_fmadd(vf a, vf b, vf c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }
static inline vf vf_fmsub(vf a, vf b, vf c) { return _mm_sub_ps(_mm_mul_ps(a, b), c); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return _mm_sub_ps(c, _mm_mul_ps(a, b)); }
static inline vf vf_min(vf a, vf b) { return _mm_min_ps(a, b); }
static inline vf vf_max(vf a, vf b) { return _mm_max_ps(a, b); }
static inline vf vf_abs(vf a) { return _mm_and_ps(a, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff))); }
static inline vm vf_gt(vf a, vf b) { return _mm_cmpgt_ps(a, b); }
static inline vm vf_ge(vf a, vf b) { return _mm_cmpge_ps(a, b); }
static inline vm vf_lt(vf a, vf b) { return _mm_cmplt_ps(a, b); }
static inline vm vf_le(vf a, vf b) { return _mm_cmple_ps(a, b); }
static inline vm vf_eq(vf a, vf b) { return _mm_cmpeq_ps(a, b); }
static inline vm vm_and(vm a, vm b) { return _mm_and_ps(a, b); }
static inline vm vm_or(vm a, vm b) { return _mm_or_ps(a, b); }
static inline bool vm_any(vm m) { return _mm_movemask_ps(m) != 0; }
static inline vf vf_select(vm m, vf a, vf b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); }
static inline vf vf_mask(vf a, vm m) { return _mm_and_ps(a, m); }
static inline vi vf_bits(vf a) { return _mm_castps_si128(a); }
static inline vf vf_from_bits(vi a) { return _mm_castsi128_ps(a); }
static inline vi vi_set1(int x) { return _mm_set1_epi32(x); }
static inline vi vi_add(vi a, vi b) { return _mm_add_epi32(a, b); }
static inline vi vi_sub(vi a, vi b) { return _mm_sub_epi32(a, b); }
static inline vi vi_and(vi a, vi b) { return _mm_and_si128(a, b); }
#define vi_sra(a, imm) _mm_srai_epi32((a), (imm))
#define vi_sll(a, imm) _mm_slli_epi32((a), (imm))
static inline vi vf_round_vi(vf a) { return _mm_cvtps_epi32(a); } /* MXCSR: nearest */
static inline vf vi_to_vf(vi a) { return _mm_cvtepi32_ps(a); }

#include "light_kernel.h"
