/*
 * light_neon — the lighting kernel (light_kernel.h) for AArch64 Advanced
 * SIMD: 4 lanes of float, masks as uint32 lanes, fused multiply-add (the
 * same bits as light_avx2.c).
 *
 * In: light_env, light_batch (view space). Out: batch->out.
 * Built only for aarch64 (Makefile), where NEON is always present.
 */
#ifndef __ARM_NEON
#error "build for aarch64 (Advanced SIMD)"
#endif
#ifndef __aarch64__
#error "light_neon.c needs AArch64 (vdivq_f32, vsqrtq_f32, vcvtnq_s32_f32)"
#endif

#include "light.h"

#include <arm_neon.h>

#define LK_ISA neon
#define VF_LANES 4

typedef float32x4_t vf;
typedef int32x4_t vi;
typedef uint32x4_t vm;

static inline vf vf_load(const float *p) { return vld1q_f32(p); }
static inline void vf_store(float *p, vf a) { vst1q_f32(p, a); }
static inline vf vf_set1(float x) { return vdupq_n_f32(x); }
static inline vf vf_add(vf a, vf b) { return vaddq_f32(a, b); }
static inline vf vf_sub(vf a, vf b) { return vsubq_f32(a, b); }
static inline vf vf_mul(vf a, vf b) { return vmulq_f32(a, b); }
static inline vf vf_div(vf a, vf b) { return vdivq_f32(a, b); }
static inline vf vf_sqrt(vf a) { return vsqrtq_f32(a); }
static inline vf vf_fmadd(vf a, vf b, vf c) { return vfmaq_f32(c, a, b); }
/* a·b + (−c), not −(c − a·b): an exact zero is +0, as on x86. */
static inline vf vf_fmsub(vf a, vf b, vf c) { return vfmaq_f32(vnegq_f32(c), a, b); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return vfmsq_f32(c, a, b); }
#define VF_HAVE_MUL_ERR 1
static inline vf vf_mul_err(vf a, vf b, vf p) { return vfmaq_f32(vnegq_f32(p), a, b); }
/* x86's rule (the second operand unless the first is smaller / larger),
 * not vminq/vmaxq's NaN propagation: the same bits for a NaN operand. */
static inline vf vf_min(vf a, vf b) { return vbslq_f32(vcltq_f32(a, b), a, b); }
static inline vf vf_max(vf a, vf b) { return vbslq_f32(vcgtq_f32(a, b), a, b); }
static inline vf vf_abs(vf a) { return vabsq_f32(a); }
static inline vm vf_gt(vf a, vf b) { return vcgtq_f32(a, b); }
static inline vm vf_ge(vf a, vf b) { return vcgeq_f32(a, b); }
static inline vm vf_lt(vf a, vf b) { return vcltq_f32(a, b); }
static inline vm vf_le(vf a, vf b) { return vcleq_f32(a, b); }
static inline vm vf_eq(vf a, vf b) { return vceqq_f32(a, b); }
static inline vm vm_and(vm a, vm b) { return vandq_u32(a, b); }
static inline vm vm_or(vm a, vm b) { return vorrq_u32(a, b); }
static inline bool vm_any(vm m) { return vmaxvq_u32(m) != 0; }
static inline vf vf_select(vm m, vf a, vf b) { return vbslq_f32(m, a, b); }
static inline vf vf_mask(vf a, vm m) {
    return vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(a), m));
}
static inline vi vf_bits(vf a) { return vreinterpretq_s32_f32(a); }
static inline vf vf_from_bits(vi a) { return vreinterpretq_f32_s32(a); }
static inline vi vi_set1(int x) { return vdupq_n_s32(x); }
static inline vi vi_add(vi a, vi b) { return vaddq_s32(a, b); }
static inline vi vi_sub(vi a, vi b) { return vsubq_s32(a, b); }
static inline vi vi_and(vi a, vi b) { return vandq_s32(a, b); }
#define vi_sra(a, imm) vshrq_n_s32((a), (imm))
#define vi_sll(a, imm) vshlq_n_s32((a), (imm))
static inline vi vf_round_vi(vf a) { return vcvtnq_s32_f32(a); } /* nearest, ties even */
static inline vf vi_to_vf(vi a) { return vcvtq_f32_s32(a); }

#include "light_kernel.h"
