/*
 * xform_kernel — the one body of the vertex transform (xform.h), written
 * once against a small vector vocabulary and compiled per ISA by
 * xform_scalar.c (one lane), xform_sse2.c, xform_avx2.c, xform_avx512.c
 * and xform_neon.c, each of which defines the vocabulary below and then
 * includes this file — the pattern of light_kernel.h.
 *
 * In:  the view, the mesh's matrices, its AoS positions and normals (or no
 *      normals), vertices [first, end).
 * Out: every plane of xform_verts at [first, end): view position, normal
 *      and normal_ok, outcode; snapped position, d and w where the code has
 *      no XFORM_NEEDS_CLIP, +0 (all bits clear) where it has.
 * VF_LANES vertices a step; a tail of fewer goes through the same step on
 * a copy padded with zeros, and only its own lanes are copied out.
 *
 * ---- The vocabulary (what an ISA file defines before including this) ----
 *
 *   XK_ISA               the ISA suffix token
 *   VF_LANES             vertices a step: floats per vf
 *   vf, vi, vm           VF_LANES floats, int32s, and a mask over them
 *   vf_set1 vf_add vf_sub vf_mul vf_div vf_sqrt   IEEE, correctly rounded; no FMA
 *   vf_neg vf_abs        the sign bit flipped, cleared
 *   vf_lt vf_gt vf_ge vf_le vf_eq → vm     ordered (false on NaN)
 *   vm_and, vm_all(m) → bool   every lane set
 *   vf_select(m, a, b)   a where m, else b;   vf_mask(a, m): a where m, else +0
 *   vf_loadu(p) vf_storeu(p, a)  unaligned load, store
 *   vf_load3(p, x, y, z) VF_LANES AoS (x, y, z) triples from p, unaligned → SoA
 *   vi_set1 vi_and vi_or vi_eq(→ vm) vi_select(m, a, b) vi_mask(a, m)
 *   vi_storeu(p, a)      unaligned store of the int32 lanes
 *   vi_store_u8(p, a)    the lanes (each in [0, 255]) as VF_LANES bytes
 *
 *   Doubles. A SIMD ISA defines XK_PAIRS and a half vector of VF_LANES / 2
 *   doubles, from which this file builds vd (VF_LANES doubles as two
 *   halves, lanes [0, VF_LANES/2) in lo) and vdm (their mask):
 *     vdh, vdhm          half vector, its mask
 *     vdh_set1 vdh_add vdh_sub vdh_mul vdh_div vdh_neg vdh_abs
 *     vdh_lt vdh_gt → vdhm, vdhm_or
 *     vdh_lo_from_vf(a), vdh_hi_from_vf(a)   float lanes of a half, exact
 *     vf_from_vdh(lo, hi)                    rounded to float (nearest)
 *     vi_round_vdh(lo, hi)                   see vi_round_vd
 *     vm_from_vdhm(lo, hi)                   the double lanes' mask as vm
 *   The scalar ISA defines vd, vdm and the vd_ functions below directly.
 *
 *   vi_round_vd(x)       the nearest integer, ties to even (the default
 *                        rounding mode, which illum never changes), for
 *                        |x| < 2³¹; 0 for NaN, which is what (int32_t)
 *                        llrint(x) gives there: x86's cvtsd2si answers
 *                        INT64_MIN (low half 0), AArch64's conversions 0;
 *                        x86's cvtpd2dq answers 0x80000000, which the x86
 *                        files map to 0 (no x in range rounds to it here).
 *
 * ---- Determinism: the bits of the per-vertex code ------------------------
 *
 * A lane's result is that of xform_clip, xform_outcode and xform_project
 * (xform.h) on the float view position — the matrix in double rounded
 * once to float, clip coordinates rounded to float, 1/w and d by IEEE
 * division, normals in float by IEEE sqrt and division — with no FMA
 * (contraction is off, Makefile), no estimate instruction and no libm but
 * sqrtf and llrint; so it depends on the lane's inputs alone, not on the
 * ISA or the neighbours. Where the body computes a value otherwise than
 * those functions it is the same value, for these reasons:
 *   - c0 … c3 are floats converted exactly to double (under DAZ, with a
 *     subnormal made ±0 — which DAZ, or FZ on AArch64, does to a float
 *     compare's operands too): a compare of two of them, or of one with 0,
 *     is the compare of their floats, and isfinite is that of the float;
 *     the sign of fl(c3 − c2) is that of c3 − c2 (a non-zero difference
 *     of floats is ≥ 2⁻¹⁴⁹, far from double's underflow), so the near
 *     plane of w − z_c is c3f < c2f. The guard band (gx·c3 rounded in
 *     double) and the orthographic far plane (f − n, a double) are
 *     compared in double.
 *   - c3 = (double)(−vz) is −(double)vz, bit for bit (NaN included).
 *   - ((t·0.5)·W)·FIXED_ONE is fl(t·(0.5·FIXED_ONE·W)): multiplying by a
 *     power of two is exact and commutes with rounding while nothing
 *     under- or overflows, and t = fl(c0·(1/c3) + 1) is 0 or of size in
 *     [2⁻⁵³, 2¹⁷] (a sum with 1; below, the range), so every intermediate
 *     is a normal double.
 *   - x is finite when x − x = 0 (+0; NaN for ±∞ and NaN), and a sum of
 *     such differences is 0 when all are.
 * tests/test_xform.c compares every ISA with the per-vertex code bit for
 * bit, with and without the flush (pool.c), a NaN matching any NaN (IEEE
 * leaves the payload of an operation on two NaNs to the implementation,
 * and the compiler may swap a commutative operation's operands).
 *
 * ---- Projection: the range of the rounding --------------------------------
 *
 * A lane is projected only without NEAR, FAR and GUARD, with finite c.
 * Not GUARD: |c0| ≤ fl(gx·c3), |c1| ≤ fl(gy·c3). Perspective: not NEAR and
 * not FAR give c3 ≥ c2 ≥ 0; orthographic: c3 = 1. So c3 ≥ 0. For c3 > 0
 * (a float, ≥ 2⁻¹⁴⁹, so 1/c3 ≤ 2¹⁴⁹ is finite), |c0·(1/c3)| ≤ gx·(1 +
 * 2⁻⁵²)³ with gx = 2·(GUARD_PIXELS − 1)/W − 1 (fixed.h), and then
 * |(c0/c3 + 1)·0.5·W·FIXED_ONE| ≤ (GUARD_PIXELS − 1)·FIXED_ONE·(1 + 2⁻⁵⁰)
 * < 2²³ for every W ≤ 16384: far inside int32, where x86's cvtpd2dq,
 * NEON's fcvtns and llrint all round to nearest, ties to even. c3 = 0
 * passes only with c2 = c0 = c1 = 0, and c2 = 0 at w = 0 needs zb flushed
 * to 0 (a subnormal znear under FTZ): then c0·(1/c3) is 0·∞ = NaN, and
 * vi_round_vd gives llrint's 0 (tests/test_xform.c, kernels_at_the_eye).
 */
#ifndef XK_ISA
#error "define the vector vocabulary and XK_ISA before including xform_kernel.h"
#endif

#include "xform.h"

#include <float.h>
#include <string.h>

#define XK_CAT2(a, b) a##b
#define XK_CAT(a, b) XK_CAT2(a, b)
#define XK_NAME(base) XK_CAT(base, XK_ISA)

#if defined(__GNUC__) || defined(__clang__)
#define XK_INLINE static inline __attribute__((always_inline))
#else
#define XK_INLINE static inline
#endif

/* ---- Doubles as two halves (SIMD ISAs) ---------------------------------- */

#ifdef XK_PAIRS
typedef struct { vdh lo, hi; } vd;
typedef struct { vdhm lo, hi; } vdm;
#define XK_PAIR1(name, half) \
    XK_INLINE vd name(vd a) { return (vd){half(a.lo), half(a.hi)}; }
#define XK_PAIR2(name, type, half) \
    XK_INLINE type name(vd a, vd b) { return (type){half(a.lo, b.lo), half(a.hi, b.hi)}; }
XK_INLINE vd vd_set1(double x) { return (vd){vdh_set1(x), vdh_set1(x)}; }
XK_PAIR2(vd_add, vd, vdh_add)
XK_PAIR2(vd_sub, vd, vdh_sub)
XK_PAIR2(vd_mul, vd, vdh_mul)
XK_PAIR2(vd_div, vd, vdh_div)
XK_PAIR2(vd_lt, vdm, vdh_lt)
XK_PAIR2(vd_gt, vdm, vdh_gt)
XK_PAIR1(vd_neg, vdh_neg)
XK_PAIR1(vd_abs, vdh_abs)
XK_INLINE vdm vdm_or(vdm a, vdm b) { return (vdm){vdhm_or(a.lo, b.lo), vdhm_or(a.hi, b.hi)}; }
XK_INLINE vd vd_from_vf(vf a) { return (vd){vdh_lo_from_vf(a), vdh_hi_from_vf(a)}; }
XK_INLINE vf vf_from_vd(vd a) { return vf_from_vdh(a.lo, a.hi); }
XK_INLINE vi vi_round_vd(vd a) { return vi_round_vdh(a.lo, a.hi); }
XK_INLINE vm vm_from_vdm(vdm m) { return vm_from_vdhm(m.lo, m.hi); }
#endif

/* ---- The body ------------------------------------------------------------ */

/* What the steps read of the view and the mesh, broadcast once a call. */
typedef struct xk_uniform {
    vd m[12];                  /* mv: rows 0–2 of columns 0, 1, 2 and 3 */
    vd sx, sy, za, zb, gx, gy; /* xform_view */
    vd orange;                 /* xform_ortho_range */
    vd scale_x, scale_y;       /* 0.5·width·FIXED_ONE, 0.5·height·FIXED_ONE (exact) */
    vf a[9];                   /* nmf */
    /* gx·(1 − 2⁻²⁰) and gy·(1 − 2⁻²⁰) rounded to float (−1, never
     * inside, for a band below 1 — not an image up to 16384 wide, where
     * gx ≥ 3): for c3f ≥ 2⁻¹⁰⁰ the float product is normal and fl(gxf·c3f)
     * ≤ gx·c3·(1 − 2⁻²⁰)(1 + 2⁻²⁴)² < gx·c3·(1 − 2⁻⁵³) ≤ fl(gx·c3) — or,
     * overflowed to ∞, still below gx·c3 ≥ FLT_MAX ≥ |c0| — so |c0f| ≤
     * fl(gxf·c3f) means no GUARD (DAZ makes a subnormal c0f and c0 both 0). */
    vf gxf, gyf;
    bool ortho, orange_pos;    /* the view's; orange_pos: orange > 0 */
    bool normals;              /* not the view's skip_normals */
} xk_uniform;

/* A pass works on a block of XK_BLOCK vertices (a multiple of every
 * VF_LANES) at a time, so that what one pass writes the next reads from
 * L1, and each pass's loop is short enough for the out-of-order window to
 * overlap its steps. 32 rather than 256 interleaves the two input streams
 * (positions, normals) finely: 5–10 % faster on a mesh streamed from DRAM
 * (8.4 M vertices, AVX2), no different in cache. */
#define XK_BLOCK 32

/* View space: the matrix in double, m0·x + m4·y + m8·z + m12 left to
 * right, rounded once to float. */
XK_INLINE void xk_view(const xk_uniform *u, const float *p, xform_verts *o, size_t i) {
    vf fx, fy, fz;
    vf_load3(p, &fx, &fy, &fz);
    vd px = vd_from_vf(fx), py = vd_from_vf(fy), pz = vd_from_vf(fz);
    const vd *m = u->m;
    vd qx = vd_add(vd_add(vd_add(vd_mul(m[0], px), vd_mul(m[3], py)), vd_mul(m[6], pz)), m[9]);
    vd qy = vd_add(vd_add(vd_add(vd_mul(m[1], px), vd_mul(m[4], py)), vd_mul(m[7], pz)), m[10]);
    vd qz = vd_add(vd_add(vd_add(vd_mul(m[2], px), vd_mul(m[5], py)), vd_mul(m[8], pz)), m[11]);
    vf_storeu(o->vx + i, vf_from_vd(qx));
    vf_storeu(o->vy + i, vf_from_vd(qy));
    vf_storeu(o->vz + i, vf_from_vd(qz));
}

/* Are a, b, c and d all finite? x − x is +0 for a finite x and NaN for
 * ±∞ or NaN, and a sum with a NaN is NaN. */
XK_INLINE vm vf_finite4(vf a, vf b, vf c, vf d) {
    vf s = vf_add(vf_add(vf_sub(a, a), vf_sub(b, b)), vf_add(vf_sub(c, c), vf_sub(d, d)));
    return vf_eq(s, vf_set1(0.0f));
}

/* From the view position at index i of o: xform_clip, xform_outcode and,
 * where no clipping is needed, xform_project. ortho and orange_pos are
 * u's (constants in the SIMD instances).
 *
 * (The float compares, c3 and the viewport's single multiplication: see
 * Determinism above.) */
XK_INLINE void xk_clip(const xk_uniform *u, xform_verts *o, size_t i, const int ortho,
                       const int orange_pos) {
    const vd one = vd_set1(1.0);
    const vf zero = vf_set1(0.0f);
    vf vx = vf_loadu(o->vx + i), vy = vf_loadu(o->vy + i), vz = vf_loadu(o->vz + i);

    /* xform_clip */
    vd x = vd_from_vf(vx), y = vd_from_vf(vy), z = vd_from_vf(vz);
    vf c0f = vf_from_vd(vd_mul(x, u->sx));
    vf c1f = vf_from_vd(vd_mul(y, u->sy));
    vf c2f = vf_from_vd(ortho ? vd_sub(vd_neg(z), u->zb) : vd_add(vd_mul(z, u->za), u->zb));
    vf c3f = ortho ? vf_set1(1.0f) : vf_neg(vz);
    vd c0 = vd_from_vf(c0f), c1 = vd_from_vf(c1f), c2 = vd_from_vf(c2f);
    vd c3 = ortho ? one : vd_neg(z); /* (double)−vz = −(double)vz */

    /* xform_outcode */
    vm near_m, far_m;
    if (orange_pos) { /* orthographic: z_c, (f − n)·w − z_c */
        near_m = vf_lt(c2f, zero);
        far_m = vm_from_vdm(vd_lt(vd_sub(vd_mul(u->orange, c3), c2), vd_set1(0.0)));
    } else { /* w − z_c, z_c */
        near_m = vf_lt(c3f, c2f);
        far_m = vf_lt(c2f, zero);
    }
    vf neg_w = vf_neg(c3f);
    vi code = vi_mask(vi_set1(XFORM_NEAR), near_m);
    code = vi_or(code, vi_mask(vi_set1(XFORM_FAR), far_m));
    code = vi_or(code, vi_mask(vi_set1(XFORM_LEFT), vf_lt(c0f, neg_w)));
    code = vi_or(code, vi_mask(vi_set1(XFORM_RIGHT), vf_gt(c0f, c3f)));
    code = vi_or(code, vi_mask(vi_set1(XFORM_BOTTOM), vf_lt(c1f, neg_w)));
    code = vi_or(code, vi_mask(vi_set1(XFORM_TOP), vf_gt(c1f, c3f)));
    /* The guard band in double, unless every lane is well inside it by a
     * float test that implies the double one (xk_uniform's gxf, gyf). */
    vm inside = vm_and(vm_and(vf_le(vf_abs(c0f), vf_mul(u->gxf, c3f)), vf_le(vf_abs(c1f), vf_mul(u->gyf, c3f))),
                       vf_ge(c3f, vf_set1(0x1p-100f)));
    if (!vm_all(inside)) {
        vdm guard = vdm_or(vd_gt(vd_abs(c0), vd_mul(u->gx, c3)), vd_gt(vd_abs(c1), vd_mul(u->gy, c3)));
        code = vi_or(code, vi_mask(vi_set1(XFORM_GUARD), vm_from_vdm(guard)));
    }
    /* isfinite of each c is that of its float; then of the view position
     * (xform.c tested it after the outcode) */
    const vi bad = vi_set1(XFORM_NONFINITE | XFORM_NEEDS_CLIP);
    code = vi_select(vf_finite4(c0f, c1f, c2f, c3f), code, bad);
    code = vi_or(code, vi_select(vf_finite4(vx, vy, vz, zero), vi_set1(0), bad));
    vi_store_u8(o->code + i, code);

    /* xform_project, kept where no clipping is needed */
    vm keep = vi_eq(vi_and(code, vi_set1(XFORM_NEEDS_CLIP)), vi_set1(0));
    vd iw = vd_div(one, c3);
    vd sx = vd_mul(vd_add(vd_mul(c0, iw), one), u->scale_x);
    vd sy = vd_mul(vd_sub(one, vd_mul(c1, iw)), u->scale_y);
    vd d = ortho ? vd_sub(one, vd_div(c2, u->za)) : vd_mul(c2, iw);
    vi_storeu(o->sx + i, vi_mask(vi_round_vd(sx), keep));
    vi_storeu(o->sy + i, vi_mask(vi_round_vd(sy), keep));
    vf_storeu(o->d + i, vf_mask(vf_from_vd(d), keep));
    vf_storeu(o->w + i, vf_mask(vf_from_vd(c3), keep)); /* (float)c3: c3f, or DAZ's ±0 */
}

/* Normals from p (none: NULL): M_n scaled, normalised by 1/sqrt,
 * normal_ok; stored at index i of o. */
XK_INLINE void xk_normals(const xk_uniform *u, const float *p, xform_verts *o, size_t i) {
    const vf *a = u->a;
    const vf zero = vf_set1(0.0f);
    vf x = zero, y = zero, z = zero;
    if (p) vf_load3(p, &x, &y, &z);
    vf len2 = vf_add(vf_add(vf_mul(x, x), vf_mul(y, y)), vf_mul(z, z));
    vf tx = vf_add(vf_add(vf_mul(a[0], x), vf_mul(a[3], y)), vf_mul(a[6], z));
    vf ty = vf_add(vf_add(vf_mul(a[1], x), vf_mul(a[4], y)), vf_mul(a[7], z));
    vf tz = vf_add(vf_add(vf_mul(a[2], x), vf_mul(a[5], y)), vf_mul(a[8], z));
    vf t2 = vf_add(vf_add(vf_mul(tx, tx), vf_mul(ty, ty)), vf_mul(tz, tz));
    vm good = vm_and(vm_and(vf_ge(len2, vf_set1(1e-12f)), vf_le(len2, vf_set1(1e30f))),
                     vm_and(vf_gt(t2, zero), vf_le(t2, vf_set1(3e38f))));
    vf inv = vf_select(good, vf_div(vf_set1(1.0f), vf_sqrt(t2)), zero);
    vf_storeu(o->nx + i, vf_mul(tx, inv));
    vf_storeu(o->ny + i, vf_mul(ty, inv));
    vf_storeu(o->nz + i, vf_mul(tz, inv));
    vi_store_u8(o->normal_ok + i, vi_mask(vi_set1(1), good));
}

/* The three passes over vertices [i, end), end − i a multiple of VF_LANES:
 * pos and nrm point at vertex i. */
XK_INLINE void xk_run(const xk_uniform *u, const float *pos, const float *nrm, xform_verts *o,
                      size_t i, size_t end, const int ortho, const int orange_pos) {
    for (size_t b = i; b < end; b += XK_BLOCK) {
        size_t e = end - b < XK_BLOCK ? end : b + XK_BLOCK;
        for (size_t k = b; k < e; k += VF_LANES) xk_view(u, pos + 3 * (k - i), o, k);
        for (size_t k = b; k < e; k += VF_LANES) xk_clip(u, o, k, ortho, orange_pos);
        for (size_t k = b; k < e && u->normals; k += VF_LANES)
            xk_normals(u, nrm ? nrm + 3 * (k - i) : NULL, o, k);
    }
}

typedef void (*xk_run_fn)(const xk_uniform *u, const float *pos, const float *nrm, xform_verts *o,
                          size_t i, size_t end);

#if VF_LANES > 1
/* One instance per projection, whose flags are then constants
 * (orange_pos is only ever true of an orthographic view). */
static void XK_NAME(xk_persp_)(const xk_uniform *u, const float *pos, const float *nrm,
                               xform_verts *o, size_t i, size_t end) {
    xk_run(u, pos, nrm, o, i, end, 0, 0);
}
static void XK_NAME(xk_ortho_)(const xk_uniform *u, const float *pos, const float *nrm,
                               xform_verts *o, size_t i, size_t end) {
    xk_run(u, pos, nrm, o, i, end, 1, 1);
}
static void XK_NAME(xk_ortho_any_)(const xk_uniform *u, const float *pos, const float *nrm,
                                   xform_verts *o, size_t i, size_t end) {
    xk_run(u, pos, nrm, o, i, end, 1, 0);
}
static xk_run_fn xk_pick(const xk_uniform *u) {
    return !u->ortho ? XK_NAME(xk_persp_) : u->orange_pos ? XK_NAME(xk_ortho_) : XK_NAME(xk_ortho_any_);
}
#else
/* One lane: a single instance, the flags tested as it goes (the scalar
 * kernel is also the small one, for microcontrollers). */
static void xk_any(const xk_uniform *u, const float *pos, const float *nrm, xform_verts *o,
                   size_t i, size_t end) {
    xk_run(u, pos, nrm, o, i, end, u->ortho, u->orange_pos);
}
static xk_run_fn xk_pick(const xk_uniform *u) {
    (void)u;
    return xk_any;
}
#endif

/* ---- The kernel ----------------------------------------------------------- */

/* Vertices [first, end) of positions pos and normals nrm (NULL: none) into
 * out: xform_vertices (xform.h) for this ISA. */
void XK_NAME(xform_vertices_)(const xform_view *v, const xform_mesh *xm, const float *pos,
                              const float *nrm, uint32_t first, uint32_t end, xform_verts *out) {
    xk_uniform u;
    static const int col[12] = {0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14};
    for (int k = 0; k < 12; k++) u.m[k] = vd_set1(xm->mv[col[k]]);
    for (int k = 0; k < 9; k++) u.a[k] = vf_set1(xm->nmf[k]);
    u.sx = vd_set1(v->sx), u.sy = vd_set1(v->sy), u.za = vd_set1(v->za), u.zb = vd_set1(v->zb);
    u.gx = vd_set1(v->gx), u.gy = vd_set1(v->gy);
    u.orange = vd_set1(xform_ortho_range(v));
    u.scale_x = vd_set1(0.5 * FIXED_ONE * v->width), u.scale_y = vd_set1(0.5 * FIXED_ONE * v->height);
    u.gxf = vf_set1(v->gx >= 1.0 ? (float)(v->gx * (1.0 - 0x1p-20)) : -1.0f);
    u.gyf = vf_set1(v->gy >= 1.0 ? (float)(v->gy * (1.0 - 0x1p-20)) : -1.0f);
    u.ortho = v->ortho, u.orange_pos = xform_ortho_range(v) > 0.0, u.normals = !v->skip_normals;
    xk_run_fn run = xk_pick(&u);

    size_t whole = first + (end - first) / VF_LANES * VF_LANES;
    run(&u, pos + 3 * (size_t)first, nrm ? nrm + 3 * (size_t)first : NULL, out, first, whole);
#if VF_LANES > 1
    if (whole < end) { /* the tail: the same steps on a zero-padded copy */
        size_t n = end - whole;
        float p[3 * VF_LANES] = {0}, q[3 * VF_LANES] = {0};
        float vx[VF_LANES], vy[VF_LANES], vz[VF_LANES], nx[VF_LANES], ny[VF_LANES], nz[VF_LANES];
        float d[VF_LANES], w[VF_LANES];
        int32_t sx[VF_LANES], sy[VF_LANES];
        uint8_t code[VF_LANES], ok[VF_LANES];
        xform_verts t = {.vx = vx, .vy = vy, .vz = vz, .nx = nx, .ny = ny, .nz = nz, .normal_ok = ok,
                         .sx = sx, .sy = sy, .d = d, .w = w, .code = code};
        memcpy(p, pos + 3 * whole, 3 * n * sizeof *p);
        if (nrm) memcpy(q, nrm + 3 * whole, 3 * n * sizeof *q);
        run(&u, p, nrm ? q : NULL, &t, 0, VF_LANES);
        float *const fsrc[] = {vx, vy, vz, d, w, nx, ny, nz};
        float *const fdst[] = {out->vx, out->vy, out->vz, out->d, out->w, out->nx, out->ny, out->nz};
        const size_t planes = u.normals ? 8 : 5; /* the normals last */
        for (size_t k = 0; k < planes; k++) memcpy(fdst[k] + whole, fsrc[k], n * sizeof(float));
        memcpy(out->sx + whole, sx, n * sizeof *sx);
        memcpy(out->sy + whole, sy, n * sizeof *sy);
        memcpy(out->code + whole, code, n);
        if (u.normals) memcpy(out->normal_ok + whole, ok, n);
    }
#endif
}
