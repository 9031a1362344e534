/*
 * setup_sse2 — the batched front end of setup (setup_kernel.h) for SSE2:
 * 4 triangles a step, masks as all-ones int32 lanes. SSE2 has no gather,
 * no signed 32 × 32 → 64 multiply and no 64-bit compare: the vertices are
 * loaded one by one, and vi_cross computes in double, which is exact here
 * (operands ≤ 2²⁴, so a·b ≤ 2⁴⁸ and a·b − c·d ≤ 2⁴⁹ < 2⁵³).
 *
 * In: a mesh's triangles and transformed vertices. Out: setup.h's records
 * and counters.
 * The x86-64 baseline; built with -msse2 (Makefile) for 32-bit x86 too.
 */
#ifndef __SSE2__
#error "build with -msse2"
#endif

#include <emmintrin.h>
#include <stdbool.h>
#include <stdint.h>

#define SK_ISA sse2
#define VI_LANES 4

typedef __m128i vi;
typedef __m128i vm;

static inline vi vi_set1(int32_t x) { return _mm_set1_epi32(x); }
static inline vi vi_loadu(const int32_t *p) { return _mm_loadu_si128((const __m128i *)p); }
static inline void vi_store(int32_t *p, vi a) { _mm_storeu_si128((__m128i *)p, a); }
static inline vi vi_add(vi a, vi b) { return _mm_add_epi32(a, b); }
static inline vi vi_sub(vi a, vi b) { return _mm_sub_epi32(a, b); }
static inline vi vi_and(vi a, vi b) { return _mm_and_si128(a, b); }
/* pmulld is SSE4.1: the even and the odd lanes' low products */
static inline vi vi_mul(vi a, vi b) {
    vi even = _mm_mul_epu32(a, b), odd = _mm_mul_epu32(_mm_srli_epi64(a, 32), _mm_srli_epi64(b, 32));
    return _mm_unpacklo_epi32(_mm_shuffle_epi32(even, _MM_SHUFFLE(0, 0, 2, 0)),
                              _mm_shuffle_epi32(odd, _MM_SHUFFLE(0, 0, 2, 0)));
}
static inline vi vi_or(vi a, vi b) { return _mm_or_si128(a, b); }
#define vi_sra(a, imm) _mm_srai_epi32((a), (imm))
#define vi_sll(a, imm) _mm_slli_epi32((a), (imm))
static inline vm vi_gt(vi a, vi b) { return _mm_cmpgt_epi32(a, b); }
static inline vm vi_eq(vi a, vi b) { return _mm_cmpeq_epi32(a, b); }
static inline vm vm_and(vm a, vm b) { return _mm_and_si128(a, b); }
static inline vm vm_or(vm a, vm b) { return _mm_or_si128(a, b); }
static inline vm vm_andnot(vm a, vm b) { return _mm_andnot_si128(b, a); }
static inline vm vm_select(vm m, vm a, vm b) {
    return _mm_or_si128(_mm_and_si128(m, a), _mm_andnot_si128(m, b));
}
static inline vm vm_none(void) { return _mm_setzero_si128(); }
static inline vi vi_select(vm m, vi a, vi b) { return vm_select(m, a, b); }
static inline vm vm_all(void) { return _mm_set1_epi32(-1); }
static inline unsigned vm_bits(vm m) { return (unsigned)_mm_movemask_ps(_mm_castsi128_ps(m)); }
static inline vi vi_count(vi acc, vm m) { return _mm_sub_epi32(acc, m); } /* m: −1 */
/* pminsd and pmaxsd are SSE4.1 */
static inline vi vi_min(vi a, vi b) { return vm_select(_mm_cmpgt_epi32(a, b), b, a); }
static inline vi vi_max(vi a, vi b) { return vm_select(_mm_cmpgt_epi32(a, b), a, b); }

static inline vi vi_gather(const int32_t *base, const uint32_t *p) {
    return _mm_setr_epi32(base[p[0]], base[p[3]], base[p[6]], base[p[9]]);
}
static inline vi vi_gather_u8(const uint8_t *base, const uint32_t *p) {
    return _mm_setr_epi32(base[p[0]], base[p[3]], base[p[6]], base[p[9]]);
}

static inline void vi_cross(vi a, vi b, vi c, vi d, vm *gt, vm *eq) {
    /* lanes 0, 1 and 2, 3 as doubles */
    __m128d e[2];
    for (int h = 0; h < 2; h++) {
        __m128d ad = _mm_cvtepi32_pd(a), bd = _mm_cvtepi32_pd(b);
        __m128d cd = _mm_cvtepi32_pd(c), dd = _mm_cvtepi32_pd(d);
        e[h] = _mm_sub_pd(_mm_mul_pd(ad, bd), _mm_mul_pd(cd, dd));
        a = _mm_shuffle_epi32(a, _MM_SHUFFLE(1, 0, 3, 2)), b = _mm_shuffle_epi32(b, _MM_SHUFFLE(1, 0, 3, 2));
        c = _mm_shuffle_epi32(c, _MM_SHUFFLE(1, 0, 3, 2)), d = _mm_shuffle_epi32(d, _MM_SHUFFLE(1, 0, 3, 2));
    }
    __m128d zero = _mm_setzero_pd();
    /* each 64-bit mask's low half, in lane order */
    *gt = _mm_castps_si128(_mm_shuffle_ps(_mm_castpd_ps(_mm_cmpgt_pd(e[0], zero)),
                                          _mm_castpd_ps(_mm_cmpgt_pd(e[1], zero)), _MM_SHUFFLE(2, 0, 2, 0)));
    *eq = _mm_castps_si128(_mm_shuffle_ps(_mm_castpd_ps(_mm_cmpeq_pd(e[0], zero)),
                                          _mm_castpd_ps(_mm_cmpeq_pd(e[1], zero)), _MM_SHUFFLE(2, 0, 2, 0)));
}

#include "setup_kernel.h"
