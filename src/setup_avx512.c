/*
 * setup_avx512 — the batched front end of setup (setup_kernel.h) for
 * AVX-512F: 16 triangles a step, masks in mask registers, the vertices
 * loaded lane by lane, the exact products of vi_cross in int64 (vpmuldq).
 *
 * In: a mesh's triangles and transformed vertices. Out: setup.h's records
 * and counters.
 * Built with -mavx512f -mavx2 -mfma (Makefile); chosen at run time only
 * when the CPU and OS support AVX-512F (light_isa_supported).
 */
#ifndef __AVX512F__
#error "build with -mavx512f -mavx2 -mfma"
#endif

#include <immintrin.h>
#include <stdbool.h>
#include <stdint.h>

#define SK_ISA avx512
#define VI_LANES 16

typedef __m512i vi;
typedef __mmask16 vm;

static inline vi vi_set1(int32_t x) { return _mm512_set1_epi32(x); }
static inline vi vi_loadu(const int32_t *p) { return _mm512_loadu_si512(p); }
static inline void vi_store(int32_t *p, vi a) { _mm512_storeu_si512(p, a); }
static inline vi vi_add(vi a, vi b) { return _mm512_add_epi32(a, b); }
static inline vi vi_sub(vi a, vi b) { return _mm512_sub_epi32(a, b); }
static inline vi vi_and(vi a, vi b) { return _mm512_and_si512(a, b); }
static inline vi vi_mul(vi a, vi b) { return _mm512_mullo_epi32(a, b); }
static inline vi vi_or(vi a, vi b) { return _mm512_or_si512(a, b); }
static inline vi vi_min(vi a, vi b) { return _mm512_min_epi32(a, b); }
static inline vi vi_max(vi a, vi b) { return _mm512_max_epi32(a, b); }
#define vi_sra(a, imm) _mm512_srai_epi32((a), (imm))
#define vi_sll(a, imm) _mm512_slli_epi32((a), (imm))
static inline vm vi_gt(vi a, vi b) { return _mm512_cmpgt_epi32_mask(a, b); }
static inline vm vi_eq(vi a, vi b) { return _mm512_cmpeq_epi32_mask(a, b); }
static inline vm vm_and(vm a, vm b) { return (vm)(a & b); }
static inline vm vm_or(vm a, vm b) { return (vm)(a | b); }
static inline vm vm_andnot(vm a, vm b) { return (vm)(a & ~b); }
static inline vm vm_select(vm m, vm a, vm b) { return (vm)((m & a) | (~m & b)); }
static inline vi vi_select(vm m, vi a, vi b) { return _mm512_mask_blend_epi32(m, b, a); }
static inline vm vm_none(void) { return 0; }
static inline vm vm_all(void) { return 0xffff; }
static inline unsigned vm_bits(vm m) { return m; }
static inline vi vi_count(vi acc, vm m) { return _mm512_mask_add_epi32(acc, m, acc, _mm512_set1_epi32(1)); }

/* Element by element, as setup_avx2.c (where it beats vpgatherdd), and
 * clear of the microcode that slows gathers on Intel CPUs since 2023
 * (Gather Data Sampling). */
#define GATHER_LANES(base, p) (base)[(p)[0]], (base)[(p)[3]], (base)[(p)[6]], (base)[(p)[9]], \
    (base)[(p)[12]], (base)[(p)[15]], (base)[(p)[18]], (base)[(p)[21]], (base)[(p)[24]], \
    (base)[(p)[27]], (base)[(p)[30]], (base)[(p)[33]], (base)[(p)[36]], (base)[(p)[39]], \
    (base)[(p)[42]], (base)[(p)[45]]
#define SETR(...) _mm512_setr_epi32(__VA_ARGS__) /* gcc's is a macro of 16 arguments */
static inline vi vi_gather(const int32_t *base, const uint32_t *p) {
    return SETR(GATHER_LANES(base, p));
}
static inline vi vi_gather_u8(const uint8_t *base, const uint32_t *p) {
    return SETR(GATHER_LANES(base, p));
}

/* Bit k of an 8-bit mask to bit 2k. */
static inline unsigned spread8(unsigned m) {
    m = (m | m << 4) & 0x0f0fu;
    m = (m | m << 2) & 0x3333u;
    return (m | m << 1) & 0x5555u;
}
/* vpmuldq multiplies the even lanes' int32 into int64; the odd ones are
 * shifted down first; the two 8-lane masks interleave into the 16 lanes. */
static inline void vi_cross(vi a, vi b, vi c, vi d, vm *gt, vm *eq) {
    vi even = _mm512_sub_epi64(_mm512_mul_epi32(a, b), _mm512_mul_epi32(c, d));
    vi odd = _mm512_sub_epi64(_mm512_mul_epi32(_mm512_srli_epi64(a, 32), _mm512_srli_epi64(b, 32)),
                              _mm512_mul_epi32(_mm512_srli_epi64(c, 32), _mm512_srli_epi64(d, 32)));
    vi zero = _mm512_setzero_si512();
    *gt = (vm)(spread8(_mm512_cmpgt_epi64_mask(even, zero)) |
               spread8(_mm512_cmpgt_epi64_mask(odd, zero)) << 1);
    *eq = (vm)(spread8(_mm512_cmpeq_epi64_mask(even, zero)) |
               spread8(_mm512_cmpeq_epi64_mask(odd, zero)) << 1);
}

#include "setup_kernel.h"
