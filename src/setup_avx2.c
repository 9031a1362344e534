/*
 * setup_avx2 — the batched front end of setup (setup_kernel.h) for AVX2:
 * 8 triangles a step, masks as all-ones int32 lanes, the vertices loaded
 * lane by lane, the exact products of vi_cross in int64 (vpmuldq).
 *
 * In: a mesh's triangles and transformed vertices. Out: setup.h's records
 * and counters.
 * Built with -mavx2 -mfma (Makefile); chosen at run time only when the CPU
 * and OS support both (light_isa_supported).
 */
#ifndef __AVX2__
#error "build with -mavx2 -mfma"
#endif

#include <immintrin.h>
#include <stdbool.h>
#include <stdint.h>

#define SK_ISA avx2
#define VI_LANES 8

typedef __m256i vi;
typedef __m256i vm;

static inline vi vi_set1(int32_t x) { return _mm256_set1_epi32(x); }
static inline vi vi_loadu(const int32_t *p) { return _mm256_loadu_si256((const __m256i *)p); }
static inline void vi_store(int32_t *p, vi a) { _mm256_storeu_si256((__m256i *)p, a); }
static inline vi vi_add(vi a, vi b) { return _mm256_add_epi32(a, b); }
static inline vi vi_sub(vi a, vi b) { return _mm256_sub_epi32(a, b); }
static inline vi vi_and(vi a, vi b) { return _mm256_and_si256(a, b); }
static inline vi vi_mul(vi a, vi b) { return _mm256_mullo_epi32(a, b); }
static inline vi vi_or(vi a, vi b) { return _mm256_or_si256(a, b); }
static inline vi vi_min(vi a, vi b) { return _mm256_min_epi32(a, b); }
static inline vi vi_max(vi a, vi b) { return _mm256_max_epi32(a, b); }
#define vi_sra(a, imm) _mm256_srai_epi32((a), (imm))
#define vi_sll(a, imm) _mm256_slli_epi32((a), (imm))
static inline vm vi_gt(vi a, vi b) { return _mm256_cmpgt_epi32(a, b); }
static inline vm vi_eq(vi a, vi b) { return _mm256_cmpeq_epi32(a, b); }
static inline vm vm_and(vm a, vm b) { return _mm256_and_si256(a, b); }
static inline vm vm_or(vm a, vm b) { return _mm256_or_si256(a, b); }
static inline vm vm_andnot(vm a, vm b) { return _mm256_andnot_si256(b, a); }
static inline vm vm_select(vm m, vm a, vm b) { return _mm256_blendv_epi8(b, a, m); }
static inline vi vi_select(vm m, vi a, vi b) { return _mm256_blendv_epi8(b, a, m); }
static inline vm vm_none(void) { return _mm256_setzero_si256(); }
static inline vm vm_all(void) { return _mm256_set1_epi32(-1); }
static inline unsigned vm_bits(vm m) { return (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(m)); }
static inline vi vi_count(vi acc, vm m) { return _mm256_sub_epi32(acc, m); } /* m: −1 */

/* Element by element: on Zen 3 eight loads and inserts take less time
 * than vpgatherdd (setup_triangles alone on spheres-256, one core: 7.6
 * against 9.6 ns a triangle). */
#define GATHER_LANES(base, p) (base)[(p)[0]], (base)[(p)[3]], (base)[(p)[6]], (base)[(p)[9]], \
    (base)[(p)[12]], (base)[(p)[15]], (base)[(p)[18]], (base)[(p)[21]]
static inline vi vi_gather(const int32_t *base, const uint32_t *p) {
    return _mm256_setr_epi32(GATHER_LANES(base, p));
}
static inline vi vi_gather_u8(const uint8_t *base, const uint32_t *p) {
    return _mm256_setr_epi32(GATHER_LANES(base, p));
}

/* vpmuldq multiplies the even lanes' int32 into int64; the odd ones are
 * shifted down first. A 64-bit compare's all-ones covers both its lanes,
 * so a blend takes each lane's from its own product. */
static inline void vi_cross(vi a, vi b, vi c, vi d, vm *gt, vm *eq) {
    vi even = _mm256_sub_epi64(_mm256_mul_epi32(a, b), _mm256_mul_epi32(c, d));
    vi odd = _mm256_sub_epi64(_mm256_mul_epi32(_mm256_srli_epi64(a, 32), _mm256_srli_epi64(b, 32)),
                              _mm256_mul_epi32(_mm256_srli_epi64(c, 32), _mm256_srli_epi64(d, 32)));
    vi zero = _mm256_setzero_si256();
    *gt = _mm256_blend_epi32(_mm256_cmpgt_epi64(even, zero), _mm256_cmpgt_epi64(odd, zero), 0xaa);
    *eq = _mm256_blend_epi32(_mm256_cmpeq_epi64(even, zero), _mm256_cmpeq_epi64(odd, zero), 0xaa);
}

#include "setup_kernel.h"
