/*
 * xform_avx512 — the vertex transform (xform_kernel.h) for AVX-512F: 16
 * vertices a step, doubles as two halves of 8, __mmask16 lane masks; only
 * AVX-512F instructions, so any AVX-512 CPU runs it. No FMA.
 *
 * In: view, mesh matrices, AoS positions and normals. Out: xform_verts.
 * Built with -mavx512f -mavx2 -mfma (Makefile, as light_avx512.c); chosen
 * only where the light kernel's dispatch runs AVX-512 (light_isa_supported).
 */
#ifndef __AVX512F__
#error "build with -mavx512f -mavx2 -mfma"
#endif

#include "xform.h"

#include <immintrin.h>

#define XK_ISA avx512
#define VF_LANES 16
#define XK_PAIRS 1

typedef __m512 vf;
typedef __m512i vi;
typedef __mmask16 vm;
typedef __m512d vdh;
typedef __mmask8 vdhm;

static inline vf vf_set1(float x) { return _mm512_set1_ps(x); }
static inline vf vf_add(vf a, vf b) { return _mm512_add_ps(a, b); }
static inline vf vf_sub(vf a, vf b) { return _mm512_sub_ps(a, b); }
static inline vf vf_mul(vf a, vf b) { return _mm512_mul_ps(a, b); }
static inline vf vf_div(vf a, vf b) { return _mm512_div_ps(a, b); }
static inline vf vf_sqrt(vf a) { return _mm512_sqrt_ps(a); }
static inline vf vf_neg(vf a) {
    return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a), _mm512_set1_epi32(INT32_MIN)));
}
static inline vf vf_abs(vf a) {
    return _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(INT32_MAX)));
}
static inline vm vf_lt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
static inline vm vf_gt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
static inline vm vf_ge(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
static inline vm vf_le(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
static inline vm vf_eq(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
static inline vm vm_and(vm a, vm b) { return (vm)(a & b); }
static inline bool vm_all(vm m) { return m == 0xffff; }
static inline vf vf_select(vm m, vf a, vf b) { return _mm512_mask_blend_ps(m, b, a); }
static inline vf vf_mask(vf a, vm m) { return _mm512_maskz_mov_ps(m, a); }
static inline vf vf_loadu(const float *p) { return _mm512_loadu_ps(p); }
static inline void vf_storeu(float *p, vf a) { _mm512_storeu_ps(p, a); }
/* The 128-bit lanes hold vertices 0–3, 4–7, 8–11, 12–15: xform_sse2.c's
 * shuffles, lane by lane. */
static inline __m512 load4x4(const float *p) {
    __m512 r = _mm512_castps128_ps512(_mm_loadu_ps(p));
    r = _mm512_insertf32x4(r, _mm_loadu_ps(p + 12), 1);
    r = _mm512_insertf32x4(r, _mm_loadu_ps(p + 24), 2);
    return _mm512_insertf32x4(r, _mm_loadu_ps(p + 36), 3);
}
static inline void vf_load3(const float *p, vf *x, vf *y, vf *z) {
    vf a = load4x4(p), b = load4x4(p + 4), c = load4x4(p + 8);
    *x = _mm512_shuffle_ps(a, _mm512_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 3, 2)), _MM_SHUFFLE(3, 0, 3, 0));
    *y = _mm512_shuffle_ps(_mm512_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)),
                           _mm512_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
    *z = _mm512_shuffle_ps(_mm512_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)),
                           _mm512_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0));
}
static inline vi vi_set1(int x) { return _mm512_set1_epi32(x); }
static inline vi vi_and(vi a, vi b) { return _mm512_and_si512(a, b); }
static inline vi vi_or(vi a, vi b) { return _mm512_or_si512(a, b); }
static inline vm vi_eq(vi a, vi b) { return _mm512_cmpeq_epi32_mask(a, b); }
static inline vi vi_select(vm m, vi a, vi b) { return _mm512_mask_blend_epi32(m, b, a); }
static inline vi vi_mask(vi a, vm m) { return _mm512_maskz_mov_epi32(m, a); }
static inline void vi_storeu(int32_t *p, vi a) { _mm512_storeu_si512(p, a); }
static inline void vi_store_u8(uint8_t *p, vi a) { _mm_storeu_si128((__m128i *)p, _mm512_cvtepi32_epi8(a)); }

static inline vdh vdh_set1(double x) { return _mm512_set1_pd(x); }
static inline vdh vdh_add(vdh a, vdh b) { return _mm512_add_pd(a, b); }
static inline vdh vdh_sub(vdh a, vdh b) { return _mm512_sub_pd(a, b); }
static inline vdh vdh_mul(vdh a, vdh b) { return _mm512_mul_pd(a, b); }
static inline vdh vdh_div(vdh a, vdh b) { return _mm512_div_pd(a, b); }
static inline vdh vdh_neg(vdh a) {
    return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(INT64_MIN)));
}
static inline vdh vdh_abs(vdh a) {
    return _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(INT64_MAX)));
}
static inline vdhm vdh_lt(vdh a, vdh b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
static inline vdhm vdh_gt(vdh a, vdh b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
static inline vdhm vdhm_or(vdhm a, vdhm b) { return (vdhm)(a | b); }
static inline vdh vdh_lo_from_vf(vf a) { return _mm512_cvtps_pd(_mm512_castps512_ps256(a)); }
static inline vdh vdh_hi_from_vf(vf a) {
    return _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(a), 1)));
}
static inline vf vf_from_vdh(vdh lo, vdh hi) {
    __m512d r = _mm512_castpd256_pd512(_mm256_castps_pd(_mm512_cvtpd_ps(lo)));
    return _mm512_castpd_ps(_mm512_insertf64x4(r, _mm256_castps_pd(_mm512_cvtpd_ps(hi)), 1));
}
/* vcvtpd2dq rounds by MXCSR (nearest even); its NaN answer 0x80000000 → 0 */
static inline vi vi_round_vdh(vdh lo, vdh hi) {
    __m512i r = _mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvtpd_epi32(lo)),
                                   _mm512_cvtpd_epi32(hi), 1);
    return _mm512_mask_mov_epi32(r, _mm512_cmpeq_epi32_mask(r, _mm512_set1_epi32(INT32_MIN)),
                                 _mm512_setzero_si512());
}
static inline vm vm_from_vdhm(vdhm lo, vdhm hi) { return (vm)((unsigned)hi << 8 | lo); }

#include "xform_kernel.h"
