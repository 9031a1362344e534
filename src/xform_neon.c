/*
 * xform_neon — the vertex transform (xform_kernel.h) for AArch64 Advanced
 * SIMD: 4 vertices a step, doubles as two halves of 2, masks as uint32 /
 * uint64 lanes. No FMA (vfmaq is never called).
 *
 * In: view, mesh matrices, AoS positions and normals. Out: xform_verts.
 * Built only for aarch64 (Makefile), where NEON is always present.
 */
#ifndef __ARM_NEON
#error "build for aarch64 (Advanced SIMD)"
#endif
#ifndef __aarch64__
#error "xform_neon.c needs AArch64 (float64x2_t, vcvtnq_s64_f64)"
#endif

#include "xform.h"

#include <arm_neon.h>
#include <string.h>

#define XK_ISA neon
#define VF_LANES 4
#define XK_PAIRS 1

typedef float32x4_t vf;
typedef int32x4_t vi;
typedef uint32x4_t vm;
typedef float64x2_t vdh;
typedef uint64x2_t vdhm;

static inline vf vf_set1(float x) { return vdupq_n_f32(x); }
static inline vf vf_add(vf a, vf b) { return vaddq_f32(a, b); }
static inline vf vf_sub(vf a, vf b) { return vsubq_f32(a, b); }
static inline vf vf_mul(vf a, vf b) { return vmulq_f32(a, b); }
static inline vf vf_div(vf a, vf b) { return vdivq_f32(a, b); }
static inline vf vf_sqrt(vf a) { return vsqrtq_f32(a); }
static inline vf vf_neg(vf a) { return vnegq_f32(a); }
static inline vf vf_abs(vf a) { return vabsq_f32(a); }
static inline vm vf_lt(vf a, vf b) { return vcltq_f32(a, b); }
static inline vm vf_gt(vf a, vf b) { return vcgtq_f32(a, b); }
static inline vm vf_ge(vf a, vf b) { return vcgeq_f32(a, b); }
static inline vm vf_le(vf a, vf b) { return vcleq_f32(a, b); }
static inline vm vf_eq(vf a, vf b) { return vceqq_f32(a, b); }
static inline vm vm_and(vm a, vm b) { return vandq_u32(a, b); }
static inline bool vm_all(vm m) { return vminvq_u32(m) == UINT32_MAX; }
static inline vf vf_select(vm m, vf a, vf b) { return vbslq_f32(m, a, b); }
static inline vf vf_mask(vf a, vm m) { return vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(a), m)); }
static inline vf vf_loadu(const float *p) { return vld1q_f32(p); }
static inline void vf_storeu(float *p, vf a) { vst1q_f32(p, a); }
static inline void vf_load3(const float *p, vf *x, vf *y, vf *z) {
    float32x4x3_t t = vld3q_f32(p);
    *x = t.val[0], *y = t.val[1], *z = t.val[2];
}
static inline vi vi_set1(int x) { return vdupq_n_s32(x); }
static inline vi vi_and(vi a, vi b) { return vandq_s32(a, b); }
static inline vi vi_or(vi a, vi b) { return vorrq_s32(a, b); }
static inline vm vi_eq(vi a, vi b) { return vceqq_s32(a, b); }
static inline vi vi_select(vm m, vi a, vi b) { return vbslq_s32(m, a, b); }
static inline vi vi_mask(vi a, vm m) { return vandq_s32(a, vreinterpretq_s32_u32(m)); }
static inline void vi_storeu(int32_t *p, vi a) { vst1q_s32(p, a); }
static inline void vi_store_u8(uint8_t *p, vi a) {
    uint16x4_t h = vmovn_u32(vreinterpretq_u32_s32(a));
    uint32_t b = vget_lane_u32(vreinterpret_u32_u8(vmovn_u16(vcombine_u16(h, h))), 0);
    memcpy(p, &b, sizeof b);
}

static inline vdh vdh_set1(double x) { return vdupq_n_f64(x); }
static inline vdh vdh_add(vdh a, vdh b) { return vaddq_f64(a, b); }
static inline vdh vdh_sub(vdh a, vdh b) { return vsubq_f64(a, b); }
static inline vdh vdh_mul(vdh a, vdh b) { return vmulq_f64(a, b); }
static inline vdh vdh_div(vdh a, vdh b) { return vdivq_f64(a, b); }
static inline vdh vdh_neg(vdh a) { return vnegq_f64(a); }
static inline vdh vdh_abs(vdh a) { return vabsq_f64(a); }
static inline vdhm vdh_lt(vdh a, vdh b) { return vcltq_f64(a, b); }
static inline vdhm vdh_gt(vdh a, vdh b) { return vcgtq_f64(a, b); }
static inline vdhm vdhm_or(vdhm a, vdhm b) { return vorrq_u64(a, b); }
static inline vdh vdh_lo_from_vf(vf a) { return vcvt_f64_f32(vget_low_f32(a)); }
static inline vdh vdh_hi_from_vf(vf a) { return vcvt_high_f64_f32(a); }
static inline vf vf_from_vdh(vdh lo, vdh hi) { return vcvt_high_f32_f64(vcvt_f32_f64(lo), hi); }
/* fcvtns: nearest even whatever FPCR says (llrint's mode by default), NaN
 * → 0; narrowed by truncation, as (int32_t) does */
static inline vi vi_round_vdh(vdh lo, vdh hi) {
    return vcombine_s32(vmovn_s64(vcvtnq_s64_f64(lo)), vmovn_s64(vcvtnq_s64_f64(hi)));
}
static inline vm vm_from_vdhm(vdhm lo, vdhm hi) { return vcombine_u32(vmovn_u64(lo), vmovn_u64(hi)); }

#include "xform_kernel.h"
