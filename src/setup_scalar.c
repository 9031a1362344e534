/*
 * setup_scalar — the batched front end of setup (setup_kernel.h) at one
 * lane: the vocabulary on plain int32_t, so that any CPU (a microcontroller
 * included) runs the same body as the SIMD ones, one triangle a step —
 * the per-triangle code, without branches on its tests.
 *
 * In: a mesh's triangles and transformed vertices. Out: setup.h's records
 * and counters.
 */
#include <stdbool.h>
#include <stdint.h>

#define SK_ISA scalar
#define VI_LANES 1

typedef int32_t vi;
typedef bool vm;

static inline vi vi_set1(int32_t x) { return x; }
static inline vi vi_loadu(const int32_t *p) { return *p; }
static inline void vi_store(int32_t *p, vi a) { *p = a; }
/* Lanes wrap like the SIMD ones: arithmetic on uint32_t. */
static inline vi vi_add(vi a, vi b) { return (vi)((uint32_t)a + (uint32_t)b); }
static inline vi vi_sub(vi a, vi b) { return (vi)((uint32_t)a - (uint32_t)b); }
static inline vi vi_and(vi a, vi b) { return a & b; }
static inline vi vi_mul(vi a, vi b) { return (vi)((uint32_t)a * (uint32_t)b); }
static inline vi vi_or(vi a, vi b) { return a | b; }
static inline vi vi_min(vi a, vi b) { return a < b ? a : b; }
static inline vi vi_max(vi a, vi b) { return a > b ? a : b; }
/* Arithmetic shift right without the implementation-defined >> of a
 * negative int: for a < 0, ~a ≥ 0 and ~(~a >> s) = ⌊a / 2^s⌋. */
static inline vi vi_sra(vi a, int s) { return a >= 0 ? a >> s : ~(~a >> s); }
static inline vi vi_sll(vi a, int s) { return (vi)((uint32_t)a << s); }
static inline vm vi_gt(vi a, vi b) { return a > b; }
static inline vm vi_eq(vi a, vi b) { return a == b; }
static inline vm vm_and(vm a, vm b) { return a & b; }
static inline vm vm_or(vm a, vm b) { return a | b; }
static inline vm vm_andnot(vm a, vm b) { return a & !b; }
static inline vm vm_select(vm m, vm a, vm b) { return m ? a : b; }
static inline vi vi_select(vm m, vi a, vi b) { return m ? a : b; }
static inline vm vm_none(void) { return false; }
static inline vm vm_all(void) { return true; }
static inline unsigned vm_bits(vm m) { return m; }
static inline vi vi_count(vi acc, vm m) { return vi_add(acc, m); }
static inline vi vi_gather(const int32_t *base, const uint32_t *p) { return base[p[0]]; }
static inline vi vi_gather_u8(const uint8_t *base, const uint32_t *p) { return base[p[0]]; }
static inline void vi_cross(vi a, vi b, vi c, vi d, vm *gt, vm *eq) {
    int64_t e = (int64_t)a * b - (int64_t)c * d;
    *gt = e > 0, *eq = e == 0;
}

#include "setup_kernel.h"
