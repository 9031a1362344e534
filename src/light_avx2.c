/*
 * light_avx2 — the lighting kernel (light_kernel.h) for AVX2 + FMA:
 * 8 lanes of float, masks as all-ones float lanes.
 *
 * In: light_env, light_batch (view space). Out: batch->out.
 * Built with -mavx2 -mfma (Makefile); chosen at run time only when the CPU
 * and OS support both (light_dispatch.c).
 */
#ifndef __AVX2__
#error "build with -mavx2 -mfma"
#endif
#ifndef __FMA__
#error "build with -mavx2 -mfma"
#endif

#include "light.h"

#include <immintrin.h>

#ifndef LIGHT_UNFUSED
#define LK_ISA avx2
#else /* light_avx2_unfused.o, for make bench-fma only */
#define LK_ISA avx2_unfused
light_batch_fn light_select_avx2_unfused(illum_precision precision, light_path path,
                                bool blinn, bool ambient);
#endif
#define VF_LANES 8

typedef __m256 vf;
typedef __m256i vi;
typedef __m256 vm;

static inline vf vf_load(const float *p) { return _mm256_load_ps(p); }
static inline void vf_store(float *p, vf a) { _mm256_store_ps(p, a); }
static inline vf vf_set1(float x) { return _mm256_set1_ps(x); }
static inline vf vf_add(vf a, vf b) { return _mm256_add_ps(a, b); }
static inline vf vf_sub(vf a, vf b) { return _mm256_sub_ps(a, b); }
static inline vf vf_mul(vf a, vf b) { return _mm256_mul_ps(a, b); }
static inline vf vf_div(vf a, vf b) { return _mm256_div_ps(a, b); }
static inline vf vf_sqrt(vf a) { return _mm256_sqrt_ps(a); }
#ifndef LIGHT_UNFUSED
static inline vf vf_fmadd(vf a, vf b, vf c) { return _mm256_fmadd_ps(a, b, c); }
static inline vf vf_fmsub(vf a, vf b, vf c) { return _mm256_fmsub_ps(a, b, c); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return _mm256_fnmadd_ps(a, b, c); }
#else /* the FMA-free body, only to measure what FMA is worth (make bench-fma) */
static inline vf vf_fmadd(vf a, vf b, vf c) { return vf_add(vf_mul(a, b), c); }
static inline vf vf_fmsub(vf a, vf b, vf c) { return vf_sub(vf_mul(a, b), c); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return vf_sub(c, vf_mul(a, b)); }
#endif
#define VF_HAVE_MUL_ERR 1
static inline vf vf_mul_err(vf a, vf b, vf p) { return _mm256_fmsub_ps(a, b, p); }
static inline vf vf_min(vf a, vf b) { return _mm256_min_ps(a, b); }
static inline vf vf_max(vf a, vf b) { return _mm256_max_ps(a, b); }
static inline vf vf_abs(vf a) {
    return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
}
static inline vm vf_gt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
static inline vm vf_ge(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
static inline vm vf_lt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
static inline vm vf_le(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
static inline vm vf_eq(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
static inline vm vm_and(vm a, vm b) { return _mm256_and_ps(a, b); }
static inline vm vm_or(vm a, vm b) { return _mm256_or_ps(a, b); }
static inline bool vm_any(vm m) { return _mm256_movemask_ps(m) != 0; }
static inline vf vf_select(vm m, vf a, vf b) { return _mm256_blendv_ps(b, a, m); }
static inline vf vf_mask(vf a, vm m) { return _mm256_and_ps(a, m); }
static inline vi vf_bits(vf a) { return _mm256_castps_si256(a); }
static inline vf vf_from_bits(vi a) { return _mm256_castsi256_ps(a); }
static inline vi vi_set1(int x) { return _mm256_set1_epi32(x); }
static inline vi vi_add(vi a, vi b) { return _mm256_add_epi32(a, b); }
static inline vi vi_sub(vi a, vi b) { return _mm256_sub_epi32(a, b); }
static inline vi vi_and(vi a, vi b) { return _mm256_and_si256(a, b); }
#define vi_sra(a, imm) _mm256_srai_epi32((a), (imm))
#define vi_sll(a, imm) _mm256_slli_epi32((a), (imm))
static inline vi vf_round_vi(vf a) { return _mm256_cvtps_epi32(a); } /* MXCSR: nearest */
static inline vf vi_to_vf(vi a) { return _mm256_cvtepi32_ps(a); }

#include "light_kernel.h"
