/*
 * xform_avx2 — the vertex transform (xform_kernel.h) for AVX2: 8 vertices
 * a step, doubles as two halves of 4, masks as all-ones lanes. No FMA: the
 * per-vertex code rounds every product.
 *
 * In: view, mesh matrices, AoS positions and normals. Out: xform_verts.
 * Built with -mavx2 -mfma (Makefile, as light_avx2.c); chosen only where
 * the light kernel's dispatch runs AVX2 (light_isa_supported).
 */
#ifndef __AVX2__
#error "build with -mavx2 -mfma"
#endif

#include "xform.h"

#include <immintrin.h>

#define XK_ISA avx2
#define VF_LANES 8
#define XK_PAIRS 1

typedef __m256 vf;
typedef __m256i vi;
typedef __m256 vm;
typedef __m256d vdh;
typedef __m256d vdhm;

static inline vf vf_set1(float x) { return _mm256_set1_ps(x); }
static inline vf vf_add(vf a, vf b) { return _mm256_add_ps(a, b); }
static inline vf vf_sub(vf a, vf b) { return _mm256_sub_ps(a, b); }
static inline vf vf_mul(vf a, vf b) { return _mm256_mul_ps(a, b); }
static inline vf vf_div(vf a, vf b) { return _mm256_div_ps(a, b); }
static inline vf vf_sqrt(vf a) { return _mm256_sqrt_ps(a); }
static inline vf vf_neg(vf a) { return _mm256_xor_ps(a, _mm256_set1_ps(-0.0f)); }
static inline vf vf_abs(vf a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a); }
static inline vm vf_lt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
static inline vm vf_gt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
static inline vm vf_ge(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
static inline vm vf_le(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
static inline vm vf_eq(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
static inline vm vm_and(vm a, vm b) { return _mm256_and_ps(a, b); }
static inline bool vm_all(vm m) { return _mm256_movemask_ps(m) == 0xff; }
static inline vf vf_select(vm m, vf a, vf b) { return _mm256_blendv_ps(b, a, m); }
static inline vf vf_mask(vf a, vm m) { return _mm256_and_ps(a, m); }
static inline vf vf_loadu(const float *p) { return _mm256_loadu_ps(p); }
static inline void vf_storeu(float *p, vf a) { _mm256_storeu_ps(p, a); }
/* The 128-bit lanes hold vertices 0–3 and 4–7: xform_sse2.c's shuffles,
 * lane by lane. */
static inline __m256 load2x4(const float *lo, const float *hi) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(lo)), _mm_loadu_ps(hi), 1);
}
static inline void vf_load3(const float *p, vf *x, vf *y, vf *z) {
    vf a = load2x4(p, p + 12), b = load2x4(p + 4, p + 16), c = load2x4(p + 8, p + 20);
    *x = _mm256_shuffle_ps(a, _mm256_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 3, 2)), _MM_SHUFFLE(3, 0, 3, 0));
    *y = _mm256_shuffle_ps(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)),
                           _mm256_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
    *z = _mm256_shuffle_ps(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)),
                           _mm256_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0));
}
static inline vi vi_set1(int x) { return _mm256_set1_epi32(x); }
static inline vi vi_and(vi a, vi b) { return _mm256_and_si256(a, b); }
static inline vi vi_or(vi a, vi b) { return _mm256_or_si256(a, b); }
static inline vm vi_eq(vi a, vi b) { return _mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b)); }
static inline vi vi_select(vm m, vi a, vi b) {
    return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(b), _mm256_castsi256_ps(a), m));
}
static inline vi vi_mask(vi a, vm m) { return _mm256_and_si256(a, _mm256_castps_si256(m)); }
static inline void vi_storeu(int32_t *p, vi a) { _mm256_storeu_si256((__m256i *)p, a); }
static inline void vi_store_u8(uint8_t *p, vi a) {
    __m128i h = _mm_packs_epi32(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1));
    _mm_storel_epi64((__m128i *)p, _mm_packus_epi16(h, h));
}

static inline vdh vdh_set1(double x) { return _mm256_set1_pd(x); }
static inline vdh vdh_add(vdh a, vdh b) { return _mm256_add_pd(a, b); }
static inline vdh vdh_sub(vdh a, vdh b) { return _mm256_sub_pd(a, b); }
static inline vdh vdh_mul(vdh a, vdh b) { return _mm256_mul_pd(a, b); }
static inline vdh vdh_div(vdh a, vdh b) { return _mm256_div_pd(a, b); }
static inline vdh vdh_neg(vdh a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
static inline vdh vdh_abs(vdh a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
static inline vdhm vdh_lt(vdh a, vdh b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
static inline vdhm vdh_gt(vdh a, vdh b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
static inline vdhm vdhm_or(vdhm a, vdhm b) { return _mm256_or_pd(a, b); }
static inline vdh vdh_lo_from_vf(vf a) { return _mm256_cvtps_pd(_mm256_castps256_ps128(a)); }
static inline vdh vdh_hi_from_vf(vf a) { return _mm256_cvtps_pd(_mm256_extractf128_ps(a, 1)); }
static inline vf vf_from_vdh(vdh lo, vdh hi) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(lo)), _mm256_cvtpd_ps(hi), 1);
}
/* vcvtpd2dq rounds by MXCSR (nearest even); its NaN answer 0x80000000 → 0 */
static inline vi vi_round_vdh(vdh lo, vdh hi) {
    __m256i r = _mm256_inserti128_si256(_mm256_castsi128_si256(_mm256_cvtpd_epi32(lo)),
                                        _mm256_cvtpd_epi32(hi), 1);
    return _mm256_andnot_si256(_mm256_cmpeq_epi32(r, _mm256_set1_epi32(INT32_MIN)), r);
}
/* The low half of each 64-bit mask lane, in lane order: the shuffle gives
 * lo0 lo1 hi0 hi1 | lo2 lo3 hi2 hi3, the permute puts the quarters right. */
static inline vm vm_from_vdhm(vdhm lo, vdhm hi) {
    __m256 s = _mm256_shuffle_ps(_mm256_castpd_ps(lo), _mm256_castpd_ps(hi), _MM_SHUFFLE(2, 0, 2, 0));
    return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(s), _MM_SHUFFLE(3, 1, 2, 0)));
}

#include "xform_kernel.h"
