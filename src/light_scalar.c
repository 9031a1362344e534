/*
 * light_scalar — the lighting kernel (light_kernel.h) at one lane: the
 * vocabulary on plain float, so the fallback on any CPU (a microcontroller
 * included) runs the same body, variants and classes as the SIMD kernels —
 * the same sequence of IEEE-754 operations per lane. No FMA (vf_fmadd
 * rounds twice, as on SSE2, whose bits it gives) and no libm beyond sqrtf,
 * which IEEE-754 requires correctly rounded.
 *
 * In: light_env, light_batch (view space). Out: batch->out.
 */
#include "light.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#if FLT_EVAL_METHOD != 0
#error "the kernel needs float arithmetic evaluated in float (no x87 excess precision)"
#endif

#define LK_ISA scalar
#define VF_LANES 1

typedef float vf;
typedef int32_t vi;
typedef bool vm;

static inline vf vf_load(const float *p) { return *p; }
static inline void vf_store(float *p, vf a) { *p = a; }
static inline vf vf_set1(float x) { return x; }
static inline vf vf_add(vf a, vf b) { return a + b; }
static inline vf vf_sub(vf a, vf b) { return a - b; }
static inline vf vf_mul(vf a, vf b) { return a * b; }
static inline vf vf_div(vf a, vf b) { return a / b; }
static inline vf vf_sqrt(vf a) { return sqrtf(a); }
/* Two roundings: -ffp-contract=off (Makefile) keeps them two. */
static inline vf vf_fmadd(vf a, vf b, vf c) { return a * b + c; }
static inline vf vf_fmsub(vf a, vf b, vf c) { return a * b - c; }
static inline vf vf_fnmadd(vf a, vf b, vf c) { return c - a * b; }
/* x86's minps / maxps: the second operand unless the first is smaller
 * (larger) — the same for the ordered operands the body gives them. */
static inline vf vf_min(vf a, vf b) { return a < b ? a : b; }
static inline vf vf_max(vf a, vf b) { return a > b ? a : b; }
static inline vf vf_abs(vf a) { return fabsf(a); }
static inline vm vf_gt(vf a, vf b) { return a > b; }
static inline vm vf_ge(vf a, vf b) { return a >= b; }
static inline vm vf_lt(vf a, vf b) { return a < b; }
static inline vm vf_le(vf a, vf b) { return a <= b; }
static inline vm vf_eq(vf a, vf b) { return a == b; }
static inline vm vm_and(vm a, vm b) { return a && b; }
static inline vm vm_or(vm a, vm b) { return a || b; }
static inline bool vm_any(vm m) { return m; }
static inline vf vf_select(vm m, vf a, vf b) { return m ? a : b; }
static inline vf vf_mask(vf a, vm m) { return m ? a : 0.0f; }
static inline vi vf_bits(vf a) {
    vi i;
    memcpy(&i, &a, sizeof i);
    return i;
}
static inline vf vf_from_bits(vi a) {
    vf f;
    memcpy(&f, &a, sizeof f);
    return f;
}
static inline vi vi_set1(int x) { return x; }
/* Integer lanes wrap like the SIMD ones: arithmetic on uint32_t. */
static inline vi vi_add(vi a, vi b) { return (vi)((uint32_t)a + (uint32_t)b); }
static inline vi vi_sub(vi a, vi b) { return (vi)((uint32_t)a - (uint32_t)b); }
static inline vi vi_and(vi a, vi b) { return a & b; }
/* Arithmetic shift right without the implementation-defined >> of a
 * negative int: for a < 0, ~a ≥ 0 and ~(~a >> s) = ⌊a / 2^s⌋. */
static inline vi vi_sra(vi a, int s) { return a >= 0 ? a >> s : ~(~a >> s); }
static inline vi vi_sll(vi a, int s) { return (vi)((uint32_t)a << s); }
/* Nearest, ties to even, for |a| < 2²²: adding 1.5·2²³ leaves no fraction
 * bit, so the default rounding mode rounds a there (as cvtps2dq does). */
static inline vi vf_round_vi(vf a) {
    const float big = 0x1.8p23f;
    return (vi)((a + big) - big);
}
static inline vf vi_to_vf(vi a) { return (vf)a; }

#include "light_kernel.h"
