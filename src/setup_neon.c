/*
 * setup_neon — the batched front end of setup (setup_kernel.h) for AArch64
 * Advanced SIMD: 4 triangles a step, masks as all-ones uint32 lanes, the
 * vertices loaded lane by lane (NEON has no gather), the exact products of
 * vi_cross in int64 (smull, smlsl).
 *
 * In: a mesh's triangles and transformed vertices. Out: setup.h's records
 * and counters.
 * Built only for aarch64 (Makefile), where NEON is always present.
 */
#ifndef __ARM_NEON
#error "build for aarch64 (Advanced SIMD)"
#endif
#ifndef __aarch64__
#error "setup_neon.c needs AArch64 (vaddvq_u32, 64-bit compares)"
#endif

#include <arm_neon.h>
#include <stdbool.h>
#include <stdint.h>

#define SK_ISA neon
#define VI_LANES 4

typedef int32x4_t vi;
typedef uint32x4_t vm;

static inline vi vi_set1(int32_t x) { return vdupq_n_s32(x); }
static inline vi vi_loadu(const int32_t *p) { return vld1q_s32(p); }
static inline void vi_store(int32_t *p, vi a) { vst1q_s32(p, a); }
static inline vi vi_add(vi a, vi b) { return vaddq_s32(a, b); }
static inline vi vi_sub(vi a, vi b) { return vsubq_s32(a, b); }
static inline vi vi_and(vi a, vi b) { return vandq_s32(a, b); }
static inline vi vi_mul(vi a, vi b) { return vmulq_s32(a, b); }
static inline vi vi_or(vi a, vi b) { return vorrq_s32(a, b); }
static inline vi vi_min(vi a, vi b) { return vminq_s32(a, b); }
static inline vi vi_max(vi a, vi b) { return vmaxq_s32(a, b); }
#define vi_sra(a, imm) vshrq_n_s32((a), (imm))
#define vi_sll(a, imm) vshlq_n_s32((a), (imm))
static inline vm vi_gt(vi a, vi b) { return vcgtq_s32(a, b); }
static inline vm vi_eq(vi a, vi b) { return vceqq_s32(a, b); }
static inline vm vm_and(vm a, vm b) { return vandq_u32(a, b); }
static inline vm vm_or(vm a, vm b) { return vorrq_u32(a, b); }
static inline vm vm_andnot(vm a, vm b) { return vbicq_u32(a, b); }
static inline vm vm_select(vm m, vm a, vm b) { return vbslq_u32(m, a, b); }
static inline vi vi_select(vm m, vi a, vi b) { return vbslq_s32(m, a, b); }
static inline vm vm_none(void) { return vdupq_n_u32(0); }
static inline vm vm_all(void) { return vdupq_n_u32(0xffffffffu); }
static inline unsigned vm_bits(vm m) {
    static const uint32_t bit[4] = {1, 2, 4, 8};
    return vaddvq_u32(vandq_u32(m, vld1q_u32(bit)));
}
static inline vi vi_count(vi acc, vm m) { return vsubq_s32(acc, vreinterpretq_s32_u32(m)); } /* m: −1 */
static inline vi vi_gather(const int32_t *base, const uint32_t *p) {
    const int32_t v[4] = {base[p[0]], base[p[3]], base[p[6]], base[p[9]]};
    return vld1q_s32(v);
}
static inline vi vi_gather_u8(const uint8_t *base, const uint32_t *p) {
    const int32_t v[4] = {base[p[0]], base[p[3]], base[p[6]], base[p[9]]};
    return vld1q_s32(v);
}
static inline void vi_cross(vi a, vi b, vi c, vi d, vm *gt, vm *eq) {
    int64x2_t lo = vmlsl_s32(vmull_s32(vget_low_s32(a), vget_low_s32(b)), vget_low_s32(c), vget_low_s32(d));
    int64x2_t hi = vmlsl_high_s32(vmull_high_s32(a, b), c, d);
    *gt = vcombine_u32(vmovn_u64(vcgtzq_s64(lo)), vmovn_u64(vcgtzq_s64(hi)));
    *eq = vcombine_u32(vmovn_u64(vceqzq_s64(lo)), vmovn_u64(vceqzq_s64(hi)));
}

#include "setup_kernel.h"
