/*
 * light_avx512 — the lighting kernel (light_kernel.h) for AVX-512F: 16
 * lanes, __mmask16 lane masks — only AVX-512F instructions, so any AVX-512
 * CPU runs it. The same operations as light_avx2.c, lane for lane, so the
 * same bits: no rsqrt14, and the body's own ldexp and frexp instead of
 * vscalefps and vgetmantps.
 *
 * In: light_env, light_batch (view space). Out: batch->out.
 * Built with -mavx512f -mavx2 -mfma (Makefile); chosen at run time only
 * when the CPU has AVX-512F and the OS saves its state (light_dispatch.c).
 */
#ifndef __AVX512F__
#error "build with -mavx512f -mavx2 -mfma"
#endif

#include "light.h"

#include <immintrin.h>

#ifndef LIGHT_UNFUSED
#define LK_ISA avx512
#else /* light_avx512_unfused.o, for make bench-fma only */
#define LK_ISA avx512_unfused
light_batch_fn light_select_avx512_unfused(illum_precision precision, light_path path,
                                  bool blinn, bool ambient);
#endif
#define VF_LANES 16

typedef __m512 vf;
typedef __m512i vi;
typedef __mmask16 vm;

static inline vf vf_load(const float *p) { return _mm512_load_ps(p); }
static inline void vf_store(float *p, vf a) { _mm512_store_ps(p, a); }
static inline vf vf_set1(float x) { return _mm512_set1_ps(x); }
static inline vf vf_add(vf a, vf b) { return _mm512_add_ps(a, b); }
static inline vf vf_sub(vf a, vf b) { return _mm512_sub_ps(a, b); }
static inline vf vf_mul(vf a, vf b) { return _mm512_mul_ps(a, b); }
static inline vf vf_div(vf a, vf b) { return _mm512_div_ps(a, b); }
static inline vf vf_sqrt(vf a) { return _mm512_sqrt_ps(a); }
#ifndef LIGHT_UNFUSED
static inline vf vf_fmadd(vf a, vf b, vf c) { return _mm512_fmadd_ps(a, b, c); }
static inline vf vf_fmsub(vf a, vf b, vf c) { return _mm512_fmsub_ps(a, b, c); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return _mm512_fnmadd_ps(a, b, c); }
#else /* the FMA-free body, only to measure what FMA is worth (make bench-fma) */
static inline vf vf_fmadd(vf a, vf b, vf c) { return vf_add(vf_mul(a, b), c); }
static inline vf vf_fmsub(vf a, vf b, vf c) { return vf_sub(vf_mul(a, b), c); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return vf_sub(c, vf_mul(a, b)); }
#endif
#define VF_HAVE_MUL_ERR 1
static inline vf vf_mul_err(vf a, vf b, vf p) { return _mm512_fmsub_ps(a, b, p); }
static inline vf vf_min(vf a, vf b) { return _mm512_min_ps(a, b); }
static inline vf vf_max(vf a, vf b) { return _mm512_max_ps(a, b); }
static inline vf vf_abs(vf a) {
    return _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(0x7fffffff)));
}
static inline vm vf_gt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
static inline vm vf_ge(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
static inline vm vf_lt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
static inline vm vf_le(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
static inline vm vf_eq(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
static inline vm vm_and(vm a, vm b) { return (vm)(a & b); }
static inline vm vm_or(vm a, vm b) { return (vm)(a | b); }
static inline bool vm_any(vm m) { return m != 0; }
static inline vf vf_select(vm m, vf a, vf b) { return _mm512_mask_blend_ps(m, b, a); }
static inline vf vf_mask(vf a, vm m) { return _mm512_maskz_mov_ps(m, a); }
static inline vi vf_bits(vf a) { return _mm512_castps_si512(a); }
static inline vf vf_from_bits(vi a) { return _mm512_castsi512_ps(a); }
static inline vi vi_set1(int x) { return _mm512_set1_epi32(x); }
static inline vi vi_add(vi a, vi b) { return _mm512_add_epi32(a, b); }
static inline vi vi_sub(vi a, vi b) { return _mm512_sub_epi32(a, b); }
static inline vi vi_and(vi a, vi b) { return _mm512_and_si512(a, b); }
#define vi_sra(a, imm) _mm512_srai_epi32((a), (imm))
#define vi_sll(a, imm) _mm512_slli_epi32((a), (imm))
static inline vi vf_round_vi(vf a) { return _mm512_cvtps_epi32(a); } /* MXCSR: nearest */
static inline vf vi_to_vf(vi a) { return _mm512_cvtepi32_ps(a); }

#include "light_kernel.h"
