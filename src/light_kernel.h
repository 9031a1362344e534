/*
 * light_kernel — the one body of the lighting kernel (SHADING.md §1, §3),
 * written once against a small vector vocabulary and compiled per ISA by
 * light_scalar.c (one lane of plain float), light_sse2.c, light_avx2.c,
 * light_avx512.c, light_neon.c and light_mve.c (Helium, Cortex-M55), each
 * of which defines the vocabulary
 * below and then includes this file (the template-header pattern of
 * llvmpipe and of Intel's Masked Occlusion Culling). light_ref.c is the
 * independent statement of the model, in double; this file is that model
 * lane-wise, with masks where light_ref.c branches.
 *
 * In:  light_env (view space), light_batch (SoA, LIGHT_BATCH lanes).
 * Out: batch->out, unclamped linear RGB. Lanes from n up to the next
 *      multiple of VF_LANES are computed too and their results ignored.
 *
 * ---- The vocabulary (what an ISA file defines before including this) ----
 *
 *   LK_ISA              the ISA suffix token (sse2, avx2, …)
 *   VF_LANES            floats per vector
 *   vf, vi, vm          float vector, int32 vector, lane mask
 *   vf_load vf_store vf_set1             aligned load / store, broadcast
 *   vf_add vf_sub vf_mul vf_div vf_sqrt  IEEE, correctly rounded
 *   vf_fmadd(a,b,c) = a·b+c   vf_fmsub(a,b,c) = a·b−c   vf_fnmadd(a,b,c) = c−a·b
 *                       fused (one rounding) where the ISA has FMA (AVX2,
 *                       AVX-512, NEON), two roundings where it has none
 *                       (scalar, SSE2) and on MVE (whose images are thereby
 *                       the scalar ones); an exact zero is +0 either way
 *   vf_mul_err(a,b,p)   optional (VF_HAVE_MUL_ERR): a·b − p exactly for
 *                       p = fl(a·b), an FMA; the generic one below is
 *                       Dekker's product — the same exact value
 *   vf_min vf_max       x86's minps / maxps: a < b ? a : b, a > b ? a : b
 *                       (a NaN operand gives the second one)
 *   vf_abs
 *   vf_gt vf_ge vf_lt vf_le vf_eq → vm   ordered compares (false on NaN)
 *   vm_and vm_or, vm_any(m) → bool
 *   vf_select(m, a, b)  a where m, else b;  vf_mask(a, m): a where m, else +0
 *   vf_bits(vf) → vi, vf_from_bits(vi) → vf     reinterpretation
 *   vi_set1 vi_add vi_sub vi_and, vi_sra(v, imm), vi_sll(v, imm)
 *   vf_round_vi(x)      nearest integer (ties to even), |x| < 2²²
 *   vi_to_vf
 *
 * ---- Determinism (SHADING.md §8) ----
 *
 * Every result is a fixed sequence of IEEE-754 basic operations per lane
 * (+ − × ÷ √, FMA where vf_fmadd is fused, exact integer and bit
 * operations): no estimate instruction (rcpps, rsqrtps, rsqrt14, vrsqrte —
 * their bits differ between vendors, and x^n multiplies the difference by
 * n), no libm, contraction off (-ffp-contract=off, Makefile). So a lane's
 * bits depend on its inputs alone, not on the lane count, the CPU or the
 * compiler; the ISAs with FMA give one image and those without another
 * (make bench-fma: an FMA-free body on AVX2 is 16–25 % slower in the half
 * class, so FMA stays where the ISA has it). make test disassembles every
 * object and fails on an estimate instruction (check-estimates, Makefile).
 *
 * ---- Accuracy classes (SHADING.md §8) ----
 *
 * Normalisation: 1/sqrt(x) by IEEE sqrt and division (≤ 1.5 ulp) in every
 * class. It may not be much coarser: an error ε in a unit vector moves
 * s = R·V (or N·H) by up to 4ε, and x^n turns that into n·4ε — the fast
 * bound's n·Σ_s term allows only 2⁻¹⁴ there. (An estimate refined by
 * Newton steps was no faster on AVX2 — make bench-kernel — and its bits
 * were the vendor's.)
 *
 * pow(s, n) = exp2(n · log2 s), with the error analysis that decides how
 * good log2 and exp2 must be. Let log2 have relative error ε_l, the
 * product y = n·log2 s a further 2⁻²⁴, exp2 relative error ε_e. Then
 *     |S̃ − S| ≤ S·(ε_e + ln2·|y|·(ε_l + 2⁻²⁴))   (first order),
 * and because S·|y| = 2^y·|y| ≤ 1/(e·ln 2) for every y ≤ 0,
 *     |S̃ − S| ≤ ε_e + (ε_l + 2⁻²⁴)/e                                (*)
 * — an absolute error independent of n. (s ≤ 1 up to rounding, so y ≤ 0
 * up to n·2⁻²² and S ≤ 1.004.) S enters C as I·k_s·S, and I·k_s is part of
 * the class's M, so (*) must stay below that class's M coefficient:
 *
 *   class  log2                             exp2 (r ∈ [−½, ½])     (*) ≤
 *   half   f·q₅(f), f = m − 1: ε_l ≤ 2⁻¹⁴·³  1 + r·q₄(r): 2⁻¹⁸·⁴    2⁻¹⁵·⁶ (M coef 2⁻¹²)
 *   fast   f·q₄(f):           ε_l ≤ 2⁻¹¹·⁵  1 + r·q₃(r): 2⁻¹³·³    2⁻¹²·⁶ (M coef 2⁻⁸)
 *
 * (minimax relative errors of the fits — Lawson iterations on Chebyshev
 * nodes — before rounding the coefficients to float; test_pow measures
 * max |S̃ − S| = 2⁻¹⁵·⁶ and 2⁻¹²·⁶, as predicted.) The relative error of
 * these two grows with |y| (up to ~2⁻⁸ at y ≈ −125 for half); only the
 * absolute error (*) matters to §8.
 *
 *   exact  log2 and n·log2 s as float pairs (lk_pow_exact), so that the
 *          relative error is ≤ 2 ulp for every unflushed result whatever
 *          |y| — a ULP-bounded pow, derivation beside lk_pow_exact.
 *
 * The mantissa m ∈ [√½, √2) comes from lk_frexp_sqrt2 (subnormal s
 * included), the result 2^k·p from lk_ldexp; S below 2⁻¹²⁵ is
 * flushed to 0 (no subnormal arithmetic, an absolute error < 2⁻¹²⁵).
 * 0^0 = 1, s ≤ 0 with n > 0 gives 0 (SHADING.md §1).
 *
 * ---- Variants ----
 *
 * Compile-time: the precision class; the light path (LK_PATH_DIR: every
 * light directional — L and I are constants, nothing per light but two
 * dot products and the specular; LK_PATH_POINT: directional and point
 * lights, no spot code; LK_PATH_ANY); specular or not (chosen per batch:
 * all k_s of the batch zero → no pow at all); Blinn-Phong or Phong;
 * ambient or not. Uniform per-light branches (light type, range window)
 * and per-group early-outs (no lane lit) are cheap and predictable; none
 * changes a lane's bits (test_light's test_lane_local checks every lane
 * alone against the same lane among others).
 *
 * ILLUM_SMALL (the size build of the embedded core, make core-size): the
 * variants keep their names and their table, but they all call one body
 * that tests at run time what they fix at compile time (the same IEEE
 * operations in the same order, so the same bits: make test-small runs
 * test_light and test_golden on it, make test-cortexm compares the
 * Cortex-M frames with the specialised host build) — one body instead of
 * 72 (36 variants, each with and without the specular term).
 */
#ifndef LK_ISA
#error "define the vector vocabulary and LK_ISA before including light_kernel.h"
#endif

#include <float.h>

#define LK_CAT2(a, b) a##b
#define LK_CAT(a, b) LK_CAT2(a, b)
#define LK_NAME(base) LK_CAT(base, LK_ISA)

#if defined(__GNUC__) || defined(__clang__)
#define LK_INLINE static inline __attribute__((always_inline))
#else
#define LK_INLINE static inline
#endif

enum { LK_EXACT, LK_HALF, LK_FAST, LK_PREC_COUNT };

/* ---- Elementary functions --------------------------------------------- */

/* 1 / sqrt(x), IEEE (see Normalisation above). */
LK_INLINE vf lk_rsqrt(vf x) { return vf_div(vf_set1(1.0f), vf_sqrt(x)); }

LK_INLINE vf lk_dot(vf ax, vf ay, vf az, vf bx, vf by, vf bz) {
    return vf_fmadd(az, bz, vf_fmadd(ay, by, vf_mul(ax, bx)));
}

#ifndef VF_HAVE_MUL_ERR
/* a·b − p exactly, p = fl(a·b), without FMA: Dekker's product, each factor
 * split by Veltkamp (× 4097) into 12-bit halves whose partial products are
 * exact. Valid for |a|, |b| < 2¹¹⁴ and partial products above 2⁻¹²⁶ (the
 * kernel's operands are below 2¹⁵, its products above 2⁻⁶⁰). */
LK_INLINE vf vf_mul_err(vf a, vf b, vf p) {
    const vf split = vf_set1(4097.0f);
    vf ca = vf_mul(a, split), cb = vf_mul(b, split);
    vf ah = vf_sub(ca, vf_sub(ca, a)), al = vf_sub(a, ah);
    vf bh = vf_sub(cb, vf_sub(cb, b)), bl = vf_sub(b, bh);
    vf e = vf_sub(vf_mul(ah, bh), p);
    e = vf_add(e, vf_mul(ah, bl));
    e = vf_add(e, vf_mul(al, bh));
    return vf_add(e, vf_mul(al, bl));
}
#endif

/* p · 2^k for k ∈ [−126, 127] (int lanes) with a normal or overflowing
 * result: times the float whose exponent field is k, an exact scaling. */
LK_INLINE vf lk_ldexp(vf p, vi k) {
    return vf_mul(p, vf_from_bits(vi_sll(vi_add(k, vi_set1(127)), 23)));
}

/* x = 2^k·m, m ∈ [√½, √2), for finite x > 0, subnormals included: k from
 * the exponent bits relative to √½ (a subnormal x is scaled by 2²⁴ first). */
LK_INLINE void lk_frexp_sqrt2(vf x, vf *m, vf *kf) {
    vm sub = vf_lt(x, vf_set1(FLT_MIN));
    x = vf_select(sub, vf_mul(x, vf_set1(16777216.0f)), x);
    vi bits = vf_bits(x);
    vi k = vi_sra(vi_sub(bits, vi_set1(0x3f3504f3)), 23);
    *m = vf_from_bits(vi_sub(bits, vi_sll(k, 23)));
    *kf = vf_add(vi_to_vf(k), vf_mask(vf_set1(-24.0f), sub));
}

/* log2 x for finite x > 0 (subnormals included); half and fast. */
LK_INLINE vf lk_log2(vf x, int prec) {
    /* Subnormal x: scale into the normal range, take 24 off the exponent. */
    vf m, kf;
    lk_frexp_sqrt2(x, &m, &kf);
    vf f = vf_sub(m, vf_set1(1.0f)); /* exact (Sterbenz) */
    /* log2(1 + f) = f·q(f), f ∈ [√½ − 1, √2 − 1], minimax relative. */
    vf q;
    if (prec == LK_HALF) { /* 2⁻¹⁴·³ */
        q = vf_set1(2.547518883e-01f);
        q = vf_fmadd(q, f, vf_set1(-3.908925464e-01f));
        q = vf_fmadd(q, f, vf_set1(4.853065344e-01f));
        q = vf_fmadd(q, f, vf_set1(-7.205549673e-01f));
        q = vf_fmadd(q, f, vf_set1(1.442646250e+00f));
    } else { /* 2⁻¹¹·⁵ */
        q = vf_set1(-3.277707900e-01f);
        q = vf_fmadd(q, f, vf_set1(5.112728682e-01f));
        q = vf_fmadd(q, f, vf_set1(-7.242969705e-01f));
        q = vf_fmadd(q, f, vf_set1(1.442270429e+00f));
    }
    return vf_fmadd(f, q, kf);
}

/* 2^y for y ∈ [−125, 127] (a normal result); half and fast. */
LK_INLINE vf lk_exp2(vf y, int prec) {
    vi k = vf_round_vi(y);
    vf kf = vi_to_vf(k);
    vf r = vf_sub(y, kf); /* exact, |r| ≤ ½ */
    /* 2^r = 1 + r·q(r), minimax relative (the constant 1 kept exact so
     * that 2^0 = 1 exactly, which n = 0 relies on). */
    vf q;
    if (prec == LK_HALF) { /* 2⁻¹⁸·⁴ */
        q = vf_set1(9.582853236e-03f);
        q = vf_fmadd(q, r, vf_set1(5.590642594e-02f));
        q = vf_fmadd(q, r, vf_set1(2.402409862e-01f));
        q = vf_fmadd(q, r, vf_set1(6.931241933e-01f));
    } else { /* 2⁻¹³·³ */
        q = vf_set1(5.500893126e-02f);
        q = vf_fmadd(q, r, vf_set1(2.422109678e-01f));
        q = vf_fmadd(q, r, vf_set1(6.932829281e-01f));
    }
    vf p = vf_fmadd(r, q, vf_set1(1.0f));
    return lk_ldexp(p, k);
}

/* exact: S = x^n = 2^(n·log2 x) with log2 x and the product carried as
 * float pairs (hi + lo), so that the result is within 2 ulp for every
 * result above the flush threshold, whatever |y|.
 *
 *   x = 2^k·m, m ∈ [√½, √2);  log2 m = C·(t + t³/3 + t⁵/5 + …), C = 2/ln 2,
 *   t = (m − 1)/(m + 1), |t| ≤ 0.1716, u = t² ≤ 0.02944.
 * t = t_h + t_l: t_h = f·(1/d), d = m + 1 = d_h + d_l (d_h − 1 is exact,
 * so d_l = m − (d_h − 1) is exact), t_l = (f − t_h·d_h − t_h·d_l)/d with
 * t_h·d_h − p taken exactly (vf_mul_err). C·t_h exactly as a pair, C =
 * C_h + C_l; the tail C·t³·(1/3 + u/5 + … + u⁵/13), Taylor, is ≤ 1 % of
 * log2 m, so its float rounding costs ≤ 2⁻³⁰·⁶ of log2 m, and its
 * truncation u⁶/15 ≤ 2⁻³⁴·⁶ of log2 m. Two Fast2Sums (|C·t_h| ≥ |tail|;
 * |k| ≥ 1 > |log2 m| or k = 0) give L = k + log2 m = L_h + L_l with
 * |L_l| ≤ 2⁻²⁴|L_h|: relative error of L ≤ 2⁻³⁰.
 *   y = n·L = y_h + y_l, y_h = fl(n·L_h) and its error exactly.
 * Flushed unless y_h > −125, so |y| ≤ 125 and y's absolute error is
 * ≤ 125·2⁻³⁰ ≈ 2⁻²³: ≤ 2⁻²³·⁵ relative in 2^y, where |y| is largest.
 *   2^y: k' = round(y_h), r = (y_h − k') + y_l (one rounding, ≤ 2⁻²⁵ abs),
 * 2^r = 1 + r·q₆(r) (minimax 2⁻²⁸·⁹, Horner in float ≈ 2⁻²⁴), times 2^k'.
 * In all ≤ 2⁻²³·⁵ (y) + 2⁻²⁵·ln2 (r) + 2⁻²⁸·⁹ (poly) + 2⁻²⁴ (Horner)
 * + 2⁻²⁴ (final rounding) ≈ 3.9·2⁻²⁴ relative: ≤ 2 ulp of the exact x^n
 * (test_light's test_pow measures ≤ 1.7 and asserts ≤ 2). */
LK_INLINE vf lk_pow_exact(vf x, vf n) {
    vf m, kf;
    lk_frexp_sqrt2(x, &m, &kf);
    const vf one = vf_set1(1.0f);
    vf f = vf_sub(m, one);                   /* exact */
    vf d = vf_add(m, one);
    vf dl = vf_sub(m, vf_sub(d, one));       /* exact */
    vf q = vf_div(one, d);
    vf th = vf_mul(f, q);
    vf p = vf_mul(th, d);
    vf res = vf_sub(vf_sub(vf_sub(f, p), vf_mul_err(th, d, p)), vf_mul(th, dl));
    vf tl = vf_mul(res, q);
    vf u = vf_mul(th, th);
    vf tail = vf_set1(0.22195308f);          /* C/13 */
    tail = vf_fmadd(tail, u, vf_set1(0.26230818033f)); /* C/11 */
    tail = vf_fmadd(tail, u, vf_set1(0.32059890032f)); /* C/9 */
    tail = vf_fmadd(tail, u, vf_set1(0.41219857335f)); /* C/7 */
    tail = vf_fmadd(tail, u, vf_set1(0.57707804441f)); /* C/5 */
    tail = vf_fmadd(tail, u, vf_set1(0.96179670095f)); /* C/3 */
    const vf ch = vf_set1(2.885390043258667f), cl = vf_set1(3.851926067e-08f);
    vf ph = vf_mul(ch, th);
    vf lo = vf_add(vf_mul_err(ch, th, ph), vf_fmadd(ch, tl, vf_mul(cl, th)));
    /* the tail at t = t_h + t_l: t³ ≈ t_h·u + 3u·t_l (t_h = f·(1/d) may be
     * 1.5 ulp off, which t³ would triple) */
    vf t3 = vf_fmadd(vf_mul(vf_set1(3.0f), u), tl, vf_mul(th, u));
    lo = vf_fmadd(t3, tail, lo); /* |lo| ≤ 1 % of |ph| */
    vf sh = vf_add(ph, lo);                  /* Fast2Sum: log2 m = sh + sl */
    vf sl = vf_add(vf_sub(ph, sh), lo);
    vf lh = vf_add(kf, sh);                  /* Fast2Sum: L = lh + ll */
    vf ll = vf_add(vf_add(vf_sub(kf, lh), sh), sl);
    vf yh = vf_mul(n, lh);
    vf yl = vf_fmadd(n, ll, vf_mul_err(n, lh, yh));
    vm big = vf_gt(yh, vf_set1(-125.0f));
    yh = vf_min(vf_max(yh, vf_set1(-125.0f)), vf_set1(127.0f));
    vi k2 = vf_round_vi(yh);
    vf r = vf_add(vf_sub(yh, vi_to_vf(k2)), yl);
    vf e = vf_set1(1.535336207e-04f); /* 2^r = 1 + r·q₆(r), minimax 2⁻²⁸·⁹ */
    e = vf_fmadd(e, r, vf_set1(1.339887456e-03f));
    e = vf_fmadd(e, r, vf_set1(9.618437358e-03f));
    e = vf_fmadd(e, r, vf_set1(5.550332471e-02f));
    e = vf_fmadd(e, r, vf_set1(2.402264791e-01f));
    e = vf_fmadd(e, r, vf_set1(6.931472029e-01f));
    vf S = lk_ldexp(vf_fmadd(r, e, one), k2);
    return vf_mask(S, big);
}

/* S = max(s, 0)^n with n ∈ [0, 16384] (SHADING.md §1): 0 where s ≤ 0 or
 * s is NaN, except 1 where n = 0. */
LK_INLINE vf lk_pow(vf s, vf n, vm n0, int prec) {
    vm pos = vf_gt(s, vf_set1(0.0f));
    vf s1 = vf_select(pos, s, vf_set1(1.0f));
    if (prec == LK_EXACT) return vf_mask(lk_pow_exact(s1, n), vm_or(pos, n0));
    vf y = vf_mul(n, lk_log2(s1, prec));
    /* S < 2⁻¹²⁵ is flushed to 0 — an absolute error below 2⁻¹²⁵, nothing
     * against any class's bound — so that no subnormal is ever produced
     * (x86 cores take a microcode assist on each, which made the shininess
     * of a real board cost 2–3× in time). */
    vm big = vf_gt(y, vf_set1(-125.0f));
    y = vf_min(vf_max(y, vf_set1(-125.0f)), vf_set1(127.0f));
    return vf_mask(lk_exp2(y, prec), vm_or(vm_and(pos, big), n0));
}

/* ---- The kernel body -------------------------------------------------- */

/* c + I·e in the lanes lit by the light; the others keep c, bit for bit
 * (so whether the group ran the light at all — it skips it when no lane is
 * lit — changes no lane: a lane's bits never depend on its neighbours).
 * A reflection e that is exactly 0 adds exactly 0 even when the intensity
 * I overflowed to +inf, and an intensity that is exactly 0 (a light of
 * intensity 0) adds exactly 0 even when e overflowed (k_d, k_s near
 * FLT_MAX): inf · 0 would be NaN (SHADING.md §8; fuzz_render found the
 * second). A NaN e or I still gives NaN: it came from a NaN input. */
LK_INLINE vf lk_add_term(vm lit, vf I, vf e, vf c) {
    const vf zero = vf_set1(0.0f);
    const vm zero_e = vf_eq(e, zero), zero_i = vf_eq(I, zero);
    return vf_select(lit, vf_fmadd(vf_select(zero_e, e, I), vf_select(zero_i, I, e), c), c);
}

/* light_path of light.h */
#define LK_PATH_DIR LIGHT_PATH_DIR
#define LK_PATH_POINT LIGHT_PATH_POINT
#define LK_PATH_ANY LIGHT_PATH_ANY

#if !defined(ILLUM_SMALL)
#define LK_BODY LK_INLINE
#elif defined(__clang__)
#define LK_BODY static __attribute__((noinline))
#elif defined(__GNUC__)
#define LK_BODY static __attribute__((noinline, noclone)) /* no constant-propagated copies */
#else
#define LK_BODY static
#endif

LK_BODY unsigned lk_body(const light_env *env, light_batch *b, int n, const int prec,
                         const int path, const int spec, const int blinn, const int amb) {
    const vf one = vf_set1(1.0f), zero = vf_set1(0.0f);
    for (int i = 0; i < n; i += VF_LANES) {
        /* N, normalised; a normal whose squared length leaves float's
         * comfortable range (subnormal or huge components) is first scaled
         * by a power of two that brings its largest component to [1, 2). */
        vf nx = vf_load(b->nx + i), ny = vf_load(b->ny + i), nz = vf_load(b->nz + i);
        vf nn = lk_dot(nx, ny, nz, nx, ny, nz);
        vm odd = vm_or(vf_lt(nn, vf_set1(0x1p-100f)), vf_gt(nn, vf_set1(0x1p100f)));
        if (vm_any(odd)) {
            vf big = vf_max(vf_abs(nx), vf_max(vf_abs(ny), vf_abs(nz)));
            vi e = vi_and(vi_sra(vf_bits(big), 23), vi_set1(0xff));
            vf scale = vf_from_bits(vi_sll(vi_sub(vi_set1(254), e), 23)); /* 2^(127−e) */
            scale = vf_select(vf_gt(big, zero), scale, one);
            scale = vf_select(vf_le(big, vf_set1(FLT_MAX)), scale, one);
            scale = vf_select(odd, scale, one); /* the other lanes untouched */
            nx = vf_mul(nx, scale), ny = vf_mul(ny, scale), nz = vf_mul(nz, scale);
            nn = lk_dot(nx, ny, nz, nx, ny, nz);
        }
        vf inv = lk_rsqrt(nn);
        nx = vf_mul(nx, inv), ny = vf_mul(ny, inv), nz = vf_mul(nz, inv);

        vf px = vf_load(b->px + i), py = vf_load(b->py + i), pz = vf_load(b->pz + i);
        vf vx = zero, vy = zero, vz = one, ndv = nz;
        if (spec && !env->ortho) {
            vf iv = vf_sub(zero, lk_rsqrt(lk_dot(px, py, pz, px, py, pz)));
            vx = vf_mul(px, iv), vy = vf_mul(py, iv), vz = vf_mul(pz, iv);
            ndv = lk_dot(nx, ny, nz, vx, vy, vz);
        }
        vf shin = zero;
        vm n0 = vf_eq(zero, zero);
        if (spec) {
            shin = vf_min(vf_max(vf_load(b->shininess + i), zero), vf_set1(LIGHT_MAX_SHININESS));
            n0 = vf_eq(shin, zero);
        }

        vf cr = zero, cg = zero, cb = zero;
        if (amb) {
            cr = vf_mul(vf_load(b->ka[0] + i), vf_set1(env->ambient[0]));
            cg = vf_mul(vf_load(b->ka[1] + i), vf_set1(env->ambient[1]));
            cb = vf_mul(vf_load(b->ka[2] + i), vf_set1(env->ambient[2]));
        }

        for (int k = 0; k < env->count; k++) {
            const light_src *l = &env->lights[k];
            vf lx, ly, lz, ir, ig, ib;
            vm valid = vf_eq(zero, zero);
            if (path == LK_PATH_DIR || l->type == ILLUM_LIGHT_DIRECTIONAL) {
                lx = vf_set1(l->dir[0]), ly = vf_set1(l->dir[1]), lz = vf_set1(l->dir[2]);
                ir = vf_set1(l->rgb[0]), ig = vf_set1(l->rgb[1]), ib = vf_set1(l->rgb[2]);
            } else {
                vf dx = vf_sub(vf_set1(l->pos[0]), px);
                vf dy = vf_sub(vf_set1(l->pos[1]), py);
                vf dz = vf_sub(vf_set1(l->pos[2]), pz);
                vf d2 = lk_dot(dx, dy, dz, dx, dy, dz);
                /* d² < 1e-16 contributes nothing (§1); d² beyond float
                 * (d > 1.8e19) is treated alike. Masked lanes get d² = 1
                 * so that everything below stays finite. */
                valid = vm_and(vf_ge(d2, vf_set1(1e-16f)), vf_le(d2, vf_set1(FLT_MAX)));
                d2 = vf_select(valid, d2, one);
                vf inv_d = lk_rsqrt(d2);
                lx = vf_mul(dx, inv_d), ly = vf_mul(dy, inv_d), lz = vf_mul(dz, inv_d);
                vf att = vf_min(vf_mul(inv_d, inv_d), vf_set1(1e8f)); /* 1/max(d², 1e-8) */
                if (l->inv_range > 0.0f) {
                    /* window = clamp(1 − (d/range)⁴, 0, 1), (d/range)² = d²/range² */
                    vf q2 = vf_mul(d2, vf_set1(l->inv_range * l->inv_range));
                    att = vf_mul(att, vf_max(vf_fnmadd(q2, q2, one), zero));
                }
                if (path == LK_PATH_ANY && l->type == ILLUM_LIGHT_SPOT) {
                    vf cos_t = vf_sub(zero, lk_dot(lx, ly, lz, vf_set1(l->dir[0]),
                                                   vf_set1(l->dir[1]), vf_set1(l->dir[2])));
                    vf t = vf_mul(vf_sub(cos_t, vf_set1(l->cos_outer)), vf_set1(l->inv_cone));
                    t = vf_mask(vf_min(t, one), vf_gt(t, zero));
                    att = vf_mul(att, vf_mul(t, t));
                }
                ir = vf_mul(vf_set1(l->rgb[0]), att);
                ig = vf_mul(vf_set1(l->rgb[1]), att);
                ib = vf_mul(vf_set1(l->rgb[2]), att);
            }
            vf ndl = lk_dot(nx, ny, nz, lx, ly, lz);
            vm lit = vm_and(valid, vf_gt(ndl, zero));
            if (!vm_any(lit)) continue;
            if (spec) {
                vf s;
                if (blinn) {
                    /* s = N·H, H = (L + V)/|L + V|; N·(L + V) = N·L + N·V. */
                    vf hx = vf_add(lx, vx), hy = vf_add(ly, vy), hz = vf_add(lz, vz);
                    vf h2 = lk_dot(hx, hy, hz, hx, hy, hz);
                    vm hok = vf_gt(h2, vf_set1(0x1p-100f)); /* |L + V| = 0: S = 0 */
                    h2 = vf_select(hok, h2, one);
                    s = vf_mask(vf_mul(vf_add(ndl, ndv), lk_rsqrt(h2)), hok);
                } else {
                    /* s = R·V, R = 2(N·L)N − L: R·V = 2(N·L)(N·V) − L·V. */
                    vf ldv = lk_dot(lx, ly, lz, vx, vy, vz);
                    s = vf_fmsub(vf_add(ndl, ndl), ndv, ldv);
                }
                vf S = lk_pow(s, shin, n0, prec);
                vf er = vf_fmadd(vf_load(b->ks[0] + i), S, vf_mul(vf_load(b->kd[0] + i), ndl));
                vf eg = vf_fmadd(vf_load(b->ks[1] + i), S, vf_mul(vf_load(b->kd[1] + i), ndl));
                vf eb = vf_fmadd(vf_load(b->ks[2] + i), S, vf_mul(vf_load(b->kd[2] + i), ndl));
                cr = lk_add_term(lit, ir, er, cr), cg = lk_add_term(lit, ig, eg, cg);
                cb = lk_add_term(lit, ib, eb, cb);
            } else {
                cr = lk_add_term(lit, ir, vf_mul(vf_load(b->kd[0] + i), ndl), cr);
                cg = lk_add_term(lit, ig, vf_mul(vf_load(b->kd[1] + i), ndl), cg);
                cb = lk_add_term(lit, ib, vf_mul(vf_load(b->kd[2] + i), ndl), cb);
            }
        }
        vf_store(b->out[0] + i, cr);
        vf_store(b->out[1] + i, cg);
        vf_store(b->out[2] + i, cb);
    }
    return (spec ? LIGHT_RAN_SPECULAR : 0u) | (path == LK_PATH_ANY ? LIGHT_RAN_SPOT : 0u);
}

/* Does any of the batch's n points have a k_s that is not zero (NaN
 * included)? One test for every lane, whatever the lane count, so that the
 * answer is the same on every ISA; a lane whose k_s is 0 gets the same bits
 * either way (k_s·S + k_d·(N·L) = k_d·(N·L) exactly). */
static bool lk_any_specular(const light_batch *b, int n) {
    for (int i = 0; i < n; i++)
        if (!(b->ks[0][i] == 0.0f && b->ks[1][i] == 0.0f && b->ks[2][i] == 0.0f)) return true;
    return false;
}

/* One function per (class, path, model, ambient), deciding per batch
 * whether the specular term is needed; it returns what it ran (light.h). */
#define LK_FN(p, pa, bl, am) LK_NAME(LK_CAT(LK_CAT(LK_CAT(LK_CAT(lk_fn_, p), pa), bl), am))
#ifndef ILLUM_SMALL
#define LK_DEF(p, pa, bl, am)                                                         \
    static unsigned LK_FN(p, pa, bl, am)(const light_env *env, light_batch *b, int n) { \
        if (lk_any_specular(b, n)) return lk_body(env, b, n, p, pa, 1, bl, am);       \
        return lk_body(env, b, n, p, pa, 0, bl, am);                                  \
    }
#else
/* ILLUM_SMALL: each variant a tail call with its constants in one word. */
LK_BODY unsigned lk_run(const light_env *env, light_batch *b, int n, unsigned v) {
    return lk_body(env, b, n, (int)(v & 3u), (int)(v >> 2 & 3u), lk_any_specular(b, n),
                   (int)(v >> 4 & 1u), (int)(v >> 5));
}
#define LK_DEF(p, pa, bl, am)                                                         \
    static unsigned LK_FN(p, pa, bl, am)(const light_env *env, light_batch *b, int n) { \
        return lk_run(env, b, n, (p) | (pa) << 2 | (bl) << 4 | (am) << 5);            \
    }
#endif
#define LK_DEF_AM(p, pa, bl) LK_DEF(p, pa, bl, 0) LK_DEF(p, pa, bl, 1)
#define LK_DEF_BL(p, pa) LK_DEF_AM(p, pa, 0) LK_DEF_AM(p, pa, 1)
#define LK_DEF_PA(p) LK_DEF_BL(p, LK_PATH_DIR) LK_DEF_BL(p, LK_PATH_POINT) LK_DEF_BL(p, LK_PATH_ANY)
LK_DEF_PA(LK_EXACT)
LK_DEF_PA(LK_HALF)
LK_DEF_PA(LK_FAST)

#define LK_ROW_AM(p, pa, bl) {LK_FN(p, pa, bl, 0), LK_FN(p, pa, bl, 1)}
#define LK_ROW_BL(p, pa) {LK_ROW_AM(p, pa, 0), LK_ROW_AM(p, pa, 1)}
#define LK_ROW_PA(p) {LK_ROW_BL(p, LK_PATH_DIR), LK_ROW_BL(p, LK_PATH_POINT), LK_ROW_BL(p, LK_PATH_ANY)}

light_batch_fn LK_NAME(light_select_)(illum_precision precision, light_path path, bool blinn,
                                      bool ambient) {
    static const light_batch_fn table[LK_PREC_COUNT][3][2][2] = {
        LK_ROW_PA(LK_EXACT), LK_ROW_PA(LK_HALF), LK_ROW_PA(LK_FAST)};
    int p = precision == ILLUM_PRECISION_EXACT ? LK_EXACT
            : precision == ILLUM_PRECISION_FAST ? LK_FAST
                                                : LK_HALF;
    if ((unsigned)path >= LIGHT_PATH_COUNT) path = LIGHT_PATH_ANY;
    return table[p][path][blinn ? 1 : 0][ambient ? 1 : 0];
}
