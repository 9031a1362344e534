/*
 * xform_sse2 — the vertex transform (xform_kernel.h) for SSE2: 4 vertices
 * a step, doubles as two halves of 2, masks as all-ones lanes.
 *
 * In: view, mesh matrices, AoS positions and normals. Out: xform_verts.
 * The x86-64 baseline; built with -msse2 (Makefile) for 32-bit x86 too.
 */
#ifndef __SSE2__
#error "build with -msse2"
#endif

#include "xform.h"

#include <emmintrin.h>
#include <string.h>

#define XK_ISA sse2
#define VF_LANES 4
#define XK_PAIRS 1

typedef __m128 vf;
typedef __m128i vi;
typedef __m128 vm;
typedef __m128d vdh;
typedef __m128d vdhm;

static inline vf vf_set1(float x) { return _mm_set1_ps(x); }
static inline vf vf_add(vf a, vf b) { return _mm_add_ps(a, b); }
static inline vf vf_sub(vf a, vf b) { return _mm_sub_ps(a, b); }
static inline vf vf_mul(vf a, vf b) { return _mm_mul_ps(a, b); }
static inline vf vf_div(vf a, vf b) { return _mm_div_ps(a, b); }
static inline vf vf_sqrt(vf a) { return _mm_sqrt_ps(a); }
static inline vf vf_neg(vf a) { return _mm_xor_ps(a, _mm_set1_ps(-0.0f)); }
static inline vf vf_abs(vf a) { return _mm_andnot_ps(_mm_set1_ps(-0.0f), a); }
static inline vm vf_lt(vf a, vf b) { return _mm_cmplt_ps(a, b); }
static inline vm vf_gt(vf a, vf b) { return _mm_cmpgt_ps(a, b); }
static inline vm vf_ge(vf a, vf b) { return _mm_cmpge_ps(a, b); }
static inline vm vf_le(vf a, vf b) { return _mm_cmple_ps(a, b); }
static inline vm vf_eq(vf a, vf b) { return _mm_cmpeq_ps(a, b); }
static inline vm vm_and(vm a, vm b) { return _mm_and_ps(a, b); }
static inline bool vm_all(vm m) { return _mm_movemask_ps(m) == 0xf; }
static inline vf vf_select(vm m, vf a, vf b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); }
static inline vf vf_mask(vf a, vm m) { return _mm_and_ps(a, m); }
static inline vf vf_loadu(const float *p) { return _mm_loadu_ps(p); }
static inline void vf_storeu(float *p, vf a) { _mm_storeu_ps(p, a); }
/* a = x0 y0 z0 x1, b = y1 z1 x2 y2, c = z2 x3 y3 z3 */
static inline void vf_load3(const float *p, vf *x, vf *y, vf *z) {
    vf a = _mm_loadu_ps(p), b = _mm_loadu_ps(p + 4), c = _mm_loadu_ps(p + 8);
    *x = _mm_shuffle_ps(a, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 3, 2)), _MM_SHUFFLE(3, 0, 3, 0));
    *y = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)),
                        _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
    *z = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)),
                        _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0));
}
static inline vi vi_set1(int x) { return _mm_set1_epi32(x); }
static inline vi vi_and(vi a, vi b) { return _mm_and_si128(a, b); }
static inline vi vi_or(vi a, vi b) { return _mm_or_si128(a, b); }
static inline vm vi_eq(vi a, vi b) { return _mm_castsi128_ps(_mm_cmpeq_epi32(a, b)); }
static inline vi vi_select(vm m, vi a, vi b) {
    __m128i mi = _mm_castps_si128(m);
    return _mm_or_si128(_mm_and_si128(mi, a), _mm_andnot_si128(mi, b));
}
static inline vi vi_mask(vi a, vm m) { return _mm_and_si128(a, _mm_castps_si128(m)); }
static inline void vi_storeu(int32_t *p, vi a) { _mm_storeu_si128((__m128i *)p, a); }
static inline void vi_store_u8(uint8_t *p, vi a) {
    __m128i h = _mm_packs_epi32(a, a);
    int32_t b = _mm_cvtsi128_si32(_mm_packus_epi16(h, h));
    memcpy(p, &b, sizeof b);
}

static inline vdh vdh_set1(double x) { return _mm_set1_pd(x); }
static inline vdh vdh_add(vdh a, vdh b) { return _mm_add_pd(a, b); }
static inline vdh vdh_sub(vdh a, vdh b) { return _mm_sub_pd(a, b); }
static inline vdh vdh_mul(vdh a, vdh b) { return _mm_mul_pd(a, b); }
static inline vdh vdh_div(vdh a, vdh b) { return _mm_div_pd(a, b); }
static inline vdh vdh_neg(vdh a) { return _mm_xor_pd(a, _mm_set1_pd(-0.0)); }
static inline vdh vdh_abs(vdh a) { return _mm_andnot_pd(_mm_set1_pd(-0.0), a); }
static inline vdhm vdh_lt(vdh a, vdh b) { return _mm_cmplt_pd(a, b); }
static inline vdhm vdh_gt(vdh a, vdh b) { return _mm_cmpgt_pd(a, b); }
static inline vdhm vdhm_or(vdhm a, vdhm b) { return _mm_or_pd(a, b); }
static inline vdh vdh_lo_from_vf(vf a) { return _mm_cvtps_pd(a); }
static inline vdh vdh_hi_from_vf(vf a) { return _mm_cvtps_pd(_mm_movehl_ps(a, a)); }
static inline vf vf_from_vdh(vdh lo, vdh hi) { return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi)); }
/* cvtpd2dq rounds by MXCSR (nearest even); its NaN answer 0x80000000 → 0 */
static inline vi vi_round_vdh(vdh lo, vdh hi) {
    __m128i r = _mm_unpacklo_epi64(_mm_cvtpd_epi32(lo), _mm_cvtpd_epi32(hi));
    return _mm_andnot_si128(_mm_cmpeq_epi32(r, _mm_set1_epi32(INT32_MIN)), r);
}
static inline vm vm_from_vdhm(vdhm lo, vdhm hi) {
    return _mm_shuffle_ps(_mm_castpd_ps(lo), _mm_castpd_ps(hi), _MM_SHUFFLE(2, 0, 2, 0));
}

#include "xform_kernel.h"
