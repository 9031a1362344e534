/*
 * detmath — deterministic sin, cos and tan (see detmath.h).
 *
 * In: a double. Out: the function's value, from + − × ÷ alone, each
 * rounded once by IEEE-754 round-to-nearest (no FMA: the build has
 * -ffp-contract=off; no x87 excess precision: FLT_EVAL_METHOD 0).
 *
 * Method. x is reduced to r + r_lo = x − k·π/2, |r| ≲ π/4, with π/2 in
 * three parts (Cody and Waite): the first two hold 33 bits each, so
 * k·PIO2_1 and k·PIO2_2 are exact for |k| < 2^20, and x − k·PIO2_1 is exact
 * (Sterbenz); the rest is summed with its rounding error kept (TwoSum).
 * On [−π/4, π/4] sin and cos are their Taylor series, cut where the next
 * term is below 2^−60 of the value (sin to r^19, cos to r^18); the
 * correction for r_lo is its first-order term. Each result is the large
 * part plus a small one whose own rounding hardly shows: tests/test_detmath.c
 * measures at most 0.75 ulp (sin), 0.78 (cos) and 0.90 (tan) over half a
 * million arguments below 2^20, against long double libm. tan is sin/cos (or −cos/sin in the odd quadrants) divided as
 * double-doubles (the exact product by Dekker's split), so that the
 * quotient rounds once more, not three times. Beyond 2^20 the argument
 * is first reduced exactly modulo TWO_PI (the double nearest 2π), which
 * keeps the results deterministic and bounded but not accurate.
 */
#include "detmath.h"

/* π/2 = PIO2_1 + PIO2_2 + PIO2_3 to about 2^−120. */
static const double PIO2_1 = 0x1.921fb544p+0;       /* 33 bits */
static const double PIO2_2 = 0x1.0b4611a6p-34;      /* 33 bits */
static const double PIO2_3 = 0x1.3198a2e037073p-69; /* rounded */
static const double PIO4 = 0x1.921fb54442d18p-1;
static const double TWO_OVER_PI = 0x1.45f306dc9c883p-1;
static const double TWO_PI = 0x1.921fb54442d18p+2;
/* Adding and subtracting 1.5 · 2^52 rounds a double of magnitude below
 * 2^51 to the nearest integer (ties to even). */
static const double ROUNDER = 0x1.8p52;
static const double REDUCE_MAX = 0x1p20;

/* Taylor coefficients, folded at compile time (correctly rounded):
 * sin r = r + r³ · Σ S[i] z^i, z = r², S[i] = (−1)^(i+1) / (2i + 3)!;
 * cos r = 1 − z/2 + z² · Σ C[i] z^i, C[i] = (−1)^i / (2i + 4)!. */
static const double S[9] = {
    -1.0 / 6.0,           1.0 / 120.0,           -1.0 / 5040.0,
    1.0 / 362880.0,       -1.0 / 39916800.0,     1.0 / 6227020800.0,
    -1.0 / 1307674368000.0, 1.0 / 355687428096000.0, -1.0 / 121645100408832000.0,
};
static const double C[8] = {
    1.0 / 24.0,           -1.0 / 720.0,           1.0 / 40320.0,
    -1.0 / 3628800.0,     1.0 / 479001600.0,      -1.0 / 87178291200.0,
    1.0 / 20922789888000.0, -1.0 / 6402373705728000.0,
};

/* A value as an unevaluated sum hi + lo, |lo| ≤ ½ ulp(hi). */
typedef struct dd {
    double hi, lo;
} dd;

/* a + b = s + the returned error, exactly (Knuth's TwoSum). */
static double two_sum_err(double a, double b, double s) {
    double bb = s - a;
    return (a - (s - bb)) + (b - bb);
}

/* hi + lo of a + b when |a| ≥ |b| (Dekker's Fast2Sum). */
static dd fast_two_sum(double a, double b) {
    double s = a + b;
    return (dd){s, (a - s) + b};
}

/* a · b = p + the returned error, exactly (Veltkamp's split, Dekker's
 * product; |a|, |b| well inside the range, as here). */
static double two_prod_err(double a, double b, double p) {
    double ta = 134217729.0 * a, tb = 134217729.0 * b; /* 2^27 + 1 */
    double ah = ta - (ta - a), al = a - ah, bh = tb - (tb - b), bl = b - bh;
    return ((ah * bh - p) + ah * bl + al * bh) + al * bl;
}

static double fabs_(double x) {
    return x < 0.0 ? -x : x;
}

/* a − m · TWO_PI in [0, TWO_PI) for a ≥ 0, exactly: each step subtracts
 * TWO_PI · 2^j from a value in [TWO_PI · 2^j, TWO_PI · 2^(j+1)), which
 * Sterbenz's lemma makes exact. */
static double mod_two_pi(double a) {
    double t = TWO_PI;
    while (t <= 0.5 * a) t *= 2.0;
    for (; t >= TWO_PI; t *= 0.5)
        if (a >= t) a -= t;
    return a;
}

/* x = k · π/2 + r.hi + r.lo, |x| < 2^20; the quadrant k mod 4. */
static dd reduce(double x, int *quadrant) {
    if (fabs_(x) <= PIO4) {
        *quadrant = 0;
        return (dd){x, 0.0};
    }
    double k = (x * TWO_OVER_PI + ROUNDER) - ROUNDER;
    double y = x - k * PIO2_1; /* exact */
    double w = k * PIO2_2;     /* exact */
    double r = y - w;
    double lo = two_sum_err(y, -w, r) - k * PIO2_3;
    double hi = r + lo;
    *quadrant = (int)k & 3; /* two's complement: −1 → 3 */
    return (dd){hi, two_sum_err(r, lo, hi)};
}

/* sin(r.hi + r.lo) and cos(r.hi + r.lo), |r| ≲ π/4, as double-doubles. */
static dd sin_dd(dd r) {
    double z = r.hi * r.hi, p = S[8];
    for (int i = 7; i >= 0; i--) p = p * z + S[i];
    return fast_two_sum(r.hi, r.hi * z * p + r.lo * (1.0 - 0.5 * z));
}

static dd cos_dd(dd r) {
    double z = r.hi * r.hi, z_lo = two_prod_err(r.hi, r.hi, z), hz = 0.5 * z, w = 1.0 - hz;
    double q = C[7];
    for (int i = 6; i >= 0; i--) q = q * z + C[i];
    /* (1 − w) − hz: the rounding error of w (1 − w is exact); z_lo that of z */
    return fast_two_sum(w, ((1.0 - w) - hz) + (z * z * q - (0.5 * z_lo + r.hi * r.lo)));
}

/* n / d for double-doubles, rounded once at the end. */
static double div_dd(dd n, dd d) {
    double q = n.hi / d.hi, p = q * d.hi;
    double rem = (((n.hi - p) - two_prod_err(q, d.hi, p)) + n.lo) - q * d.lo;
    return q + rem / d.hi;
}

/* NaN for NaN and ±inf; 0 for finite x. */
static int not_finite(double x) {
    return !(x - x == 0.0);
}

/* The reduced argument of |x| and the sign of x (odd functions). */
static dd reduce_abs(double x, int *quadrant, double *sign) {
    double a = fabs_(x);
    *sign = x < 0.0 ? -1.0 : 1.0;
    if (a >= REDUCE_MAX) a = mod_two_pi(a);
    return reduce(a, quadrant);
}

double detmath_sin(double x) {
    if (x == 0.0 || not_finite(x)) return x - x == 0.0 ? x : x - x;
    int q;
    double sign;
    dd r = reduce_abs(x, &q, &sign);
    dd v = (q & 1) ? cos_dd(r) : sin_dd(r);
    return (q & 2) ? -sign * v.hi : sign * v.hi;
}

double detmath_cos(double x) {
    if (not_finite(x)) return x - x;
    int q;
    double sign;
    dd r = reduce_abs(x, &q, &sign);
    dd v = (q & 1) ? sin_dd(r) : cos_dd(r);
    return (q == 1 || q == 2) ? -v.hi : v.hi;
}

double detmath_tan(double x) {
    if (x == 0.0 || not_finite(x)) return x - x == 0.0 ? x : x - x;
    int q;
    double sign;
    dd r = reduce_abs(x, &q, &sign);
    dd s = sin_dd(r), c = cos_dd(r);
    return (q & 1) ? -sign * div_dd(c, s) : sign * div_dd(s, c);
}
