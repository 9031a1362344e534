/*
 * light_mve — the lighting kernel (light_kernel.h) for the Arm M-profile
 * vector extension (Helium, MVE with floating point: Cortex-M55, M85):
 * 4 lanes of float, masks as MVE predicates (mve_pred16_t, 4 bits a lane).
 * Unfused: vf_fmadd rounds twice (a multiply, then an add), so that the
 * images are the scalar kernel's and SSE2's, bit for bit — the same frame
 * as on a Cortex-M4F (make test-helium). MVE has no vector divide or
 * square root: those two go lane by lane through the FPU's VDIV.F32 and
 * VSQRT.F32, IEEE and correctly rounded like every other operation here.
 *
 * In: light_env, light_batch (view space). Out: batch->out.
 * Built only for a CPU with MVE-F (the Makefile's Cortex-M55 core).
 */
#if !defined(__ARM_FEATURE_MVE) || !(__ARM_FEATURE_MVE & 2)
#error "build for a CPU with MVE floating point (-mcpu=cortex-m55)"
#endif

#include "light.h"

#include <arm_mve.h>
#include <math.h>

#define LK_ISA mve
#define VF_LANES 4

typedef float32x4_t vf;
typedef int32x4_t vi;
typedef mve_pred16_t vm;

static inline vf vf_load(const float *p) { return vld1q_f32(p); }
static inline void vf_store(float *p, vf a) { vst1q_f32(p, a); }
static inline vf vf_set1(float x) { return vdupq_n_f32(x); }
static inline vf vf_add(vf a, vf b) { return vaddq_f32(a, b); }
static inline vf vf_sub(vf a, vf b) { return vsubq_f32(a, b); }
static inline vf vf_mul(vf a, vf b) { return vmulq_f32(a, b); }
/* Lane by lane: the lanes of a Q register are S registers of the FPU. */
static inline vf vf_div(vf a, vf b) {
    vf r = a;
    r = vsetq_lane_f32(vgetq_lane_f32(a, 0) / vgetq_lane_f32(b, 0), r, 0);
    r = vsetq_lane_f32(vgetq_lane_f32(a, 1) / vgetq_lane_f32(b, 1), r, 1);
    r = vsetq_lane_f32(vgetq_lane_f32(a, 2) / vgetq_lane_f32(b, 2), r, 2);
    return vsetq_lane_f32(vgetq_lane_f32(a, 3) / vgetq_lane_f32(b, 3), r, 3);
}
static inline vf vf_sqrt(vf a) {
    vf r = a;
    r = vsetq_lane_f32(sqrtf(vgetq_lane_f32(a, 0)), r, 0);
    r = vsetq_lane_f32(sqrtf(vgetq_lane_f32(a, 1)), r, 1);
    r = vsetq_lane_f32(sqrtf(vgetq_lane_f32(a, 2)), r, 2);
    return vsetq_lane_f32(sqrtf(vgetq_lane_f32(a, 3)), r, 3);
}
/* Two roundings, as in light_scalar.c (an exact zero is +0 either way). */
static inline vf vf_fmadd(vf a, vf b, vf c) { return vaddq_f32(vmulq_f32(a, b), c); }
static inline vf vf_fmsub(vf a, vf b, vf c) { return vsubq_f32(vmulq_f32(a, b), c); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return vsubq_f32(c, vmulq_f32(a, b)); }
/* x86's rule (the second operand unless the first is smaller / larger),
 * not vminnm/vmaxnm's: the same bits for a NaN operand. */
static inline vf vf_min(vf a, vf b) { return vpselq_f32(a, b, vcmpltq_f32(a, b)); }
static inline vf vf_max(vf a, vf b) { return vpselq_f32(a, b, vcmpgtq_f32(a, b)); }
static inline vf vf_abs(vf a) { return vabsq_f32(a); }
static inline vm vf_gt(vf a, vf b) { return vcmpgtq_f32(a, b); }
static inline vm vf_ge(vf a, vf b) { return vcmpgeq_f32(a, b); }
static inline vm vf_lt(vf a, vf b) { return vcmpltq_f32(a, b); }
static inline vm vf_le(vf a, vf b) { return vcmpleq_f32(a, b); }
static inline vm vf_eq(vf a, vf b) { return vcmpeqq_f32(a, b); }
static inline vm vm_and(vm a, vm b) { return (vm)(a & b); }
static inline vm vm_or(vm a, vm b) { return (vm)(a | b); }
static inline bool vm_any(vm m) { return m != 0; }
static inline vf vf_select(vm m, vf a, vf b) { return vpselq_f32(a, b, m); }
static inline vf vf_mask(vf a, vm m) { return vpselq_f32(a, vdupq_n_f32(0.0f), m); }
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
