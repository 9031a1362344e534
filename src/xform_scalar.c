/*
 * xform_scalar — the vertex transform (xform_kernel.h) at one lane: the
 * vocabulary on plain float and double, the fallback on any CPU (a
 * microcontroller included) and the per-vertex code the SIMD files are
 * tested against, operation for operation.
 *
 * In: view, mesh matrices, AoS positions and normals. Out: xform_verts.
 */
#include "xform.h"

#include <float.h>
#include <math.h>
#include <stdint.h>

#if FLT_EVAL_METHOD != 0
#error "the transform needs float arithmetic evaluated in float (no x87 excess precision)"
#endif

#define XK_ISA scalar
#define VF_LANES 1

typedef float vf;
typedef int32_t vi;
typedef bool vm;
typedef double vd;
typedef bool vdm;

static inline vf vf_set1(float x) { return x; }
static inline vf vf_add(vf a, vf b) { return a + b; }
static inline vf vf_sub(vf a, vf b) { return a - b; }
static inline vf vf_mul(vf a, vf b) { return a * b; }
static inline vf vf_div(vf a, vf b) { return a / b; }
static inline vf vf_sqrt(vf a) { return sqrtf(a); }
static inline vf vf_neg(vf a) { return -a; }
static inline vf vf_abs(vf a) { return fabsf(a); }
static inline vm vf_lt(vf a, vf b) { return a < b; }
static inline vm vf_gt(vf a, vf b) { return a > b; }
static inline vm vf_ge(vf a, vf b) { return a >= b; }
static inline vm vf_le(vf a, vf b) { return a <= b; }
static inline vm vf_eq(vf a, vf b) { return a == b; }
static inline vm vm_and(vm a, vm b) { return a && b; }
static inline bool vm_all(vm m) { return m; }
static inline vf vf_select(vm m, vf a, vf b) { return m ? a : b; }
static inline vf vf_mask(vf a, vm m) { return m ? a : 0.0f; }
static inline vf vf_loadu(const float *p) { return *p; }
static inline void vf_storeu(float *p, vf a) { *p = a; }
static inline void vf_load3(const float *p, vf *x, vf *y, vf *z) { *x = p[0], *y = p[1], *z = p[2]; }
static inline vi vi_set1(int x) { return x; }
static inline vi vi_and(vi a, vi b) { return a & b; }
static inline vi vi_or(vi a, vi b) { return a | b; }
static inline vm vi_eq(vi a, vi b) { return a == b; }
static inline vi vi_select(vm m, vi a, vi b) { return m ? a : b; }
static inline vi vi_mask(vi a, vm m) { return m ? a : 0; }
static inline void vi_storeu(int32_t *p, vi a) { *p = a; }
static inline void vi_store_u8(uint8_t *p, vi a) { *p = (uint8_t)a; }

static inline vd vd_set1(double x) { return x; }
static inline vd vd_add(vd a, vd b) { return a + b; }
static inline vd vd_sub(vd a, vd b) { return a - b; }
static inline vd vd_mul(vd a, vd b) { return a * b; }
static inline vd vd_div(vd a, vd b) { return a / b; }
static inline vd vd_neg(vd a) { return -a; }
static inline vd vd_abs(vd a) { return fabs(a); }
static inline vdm vd_lt(vd a, vd b) { return a < b; }
static inline vdm vd_gt(vd a, vd b) { return a > b; }
static inline vdm vdm_or(vdm a, vdm b) { return a || b; }
static inline vd vd_from_vf(vf a) { return a; }
static inline vf vf_from_vd(vd a) { return (float)a; }
static inline vm vm_from_vdm(vdm m) { return m; }
/* llrint: the current rounding mode, nearest even by default (NaN: 0,
 * which x86 and AArch64 give too, and C leaves unspecified). */
static inline vi vi_round_vd(vd a) { return a == a ? (int32_t)llrint(a) : 0; }

#include "xform_kernel.h"
