/*
 * detmath — sin, cos and tan from IEEE basic operations against libm:
 * NaN, ±inf and ±0 first, then the error in ulps over many arguments —
 * random ones in [−2π, 2π] and [−2^20, 2^20], tiny ones, neighbours of
 * multiples of π/4, and the angles the scene generator and the camera use —
 * measured against long double libm where long double is wider than
 * double (x86-64: 64 bits; aarch64: 113), against double libm otherwise.
 * The bound is 1 ulp (faithful rounding); the test prints the largest
 * error it met. Beyond 2^20 only determinism and range are promised.
 */
#include "detmath.h"

#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#define PI 3.14159265358979323846

typedef double (*fn_d)(double);
typedef long double (*fn_ref)(long double);

#if LDBL_MANT_DIG > DBL_MANT_DIG
static long double ref_sin(long double x) { return sinl(x); }
static long double ref_cos(long double x) { return cosl(x); }
static long double ref_tan(long double x) { return tanl(x); }
#else
static long double ref_sin(long double x) { return sin((double)x); }
static long double ref_cos(long double x) { return cos((double)x); }
static long double ref_tan(long double x) { return tan((double)x); }
#endif

static const struct {
    const char *name;
    fn_d f;
    fn_ref ref;
} fns[] = {
    {"sin", detmath_sin, ref_sin},
    {"cos", detmath_cos, ref_cos},
    {"tan", detmath_tan, ref_tan},
};

/* The error of got in ulps of the reference value (the ulp of the double
 * nearest it). */
static double ulps(double got, long double ref) {
    double r = (double)ref;
    if (r == 0.0) return got == 0.0 ? 0.0 : INFINITY;
    int e;
    frexp(r, &e);
    double ulp = ldexp(1.0, e - DBL_MANT_DIG);
    if (ulp < DBL_TRUE_MIN) ulp = DBL_TRUE_MIN;
    return (double)(fabsl((long double)got - ref) / ulp);
}

static uint64_t rng = 0x9e3779b97f4a7c15u;
static double uniform(double lo, double hi) {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return lo + (hi - lo) * ((double)(rng >> 11) * 0x1p-53);
}

static double next(double x, int steps) {
    for (int i = 0; i < steps; i++) x = nextafter(x, INFINITY);
    for (int i = 0; i > steps; i--) x = nextafter(x, -INFINITY);
    return x;
}

static void special_values(void **state) {
    (void)state;
    for (size_t f = 0; f < 3; f++) {
        assert_true(isnan(fns[f].f(NAN)));
        assert_true(isnan(fns[f].f(INFINITY)));
        assert_true(isnan(fns[f].f(-INFINITY)));
    }
    assert_true(detmath_sin(0.0) == 0.0 && !signbit(detmath_sin(0.0)));
    assert_true(detmath_sin(-0.0) == 0.0 && signbit(detmath_sin(-0.0)));
    assert_true(detmath_tan(-0.0) == 0.0 && signbit(detmath_tan(-0.0)));
    assert_true(detmath_cos(0.0) == 1.0 && detmath_cos(-0.0) == 1.0);
    assert_true(detmath_sin(DBL_TRUE_MIN) == DBL_TRUE_MIN);
    assert_true(detmath_tan(-1e-300) == -1e-300);
    assert_true(detmath_cos(1e-300) == 1.0);
    /* odd and even, beyond the accurate range too */
    static const double xs[] = {0.3, 1.0, 2.5, 100.0, 1e6, 3e6, 1e22, 1e300, DBL_MAX};
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        assert_true(detmath_sin(-xs[i]) == -detmath_sin(xs[i]));
        assert_true(detmath_tan(-xs[i]) == -detmath_tan(xs[i]));
        assert_true(detmath_cos(-xs[i]) == detmath_cos(xs[i]));
        assert_true(fabs(detmath_sin(xs[i])) <= 1.0 && fabs(detmath_cos(xs[i])) <= 1.0);
    }
}

typedef struct worst {
    double ulps, x;
    long count;
} worst;

static void check(size_t f, double x, worst *w) {
    double got = fns[f].f(x);
    double e = ulps(got, fns[f].ref(x));
    if (e > w->ulps) w->ulps = e, w->x = x;
    w->count++;
    if (!(e <= 1.0))
        fail_msg("%s(%a) = %a (%.17g), %.3f ulp from libm's %.17Lg", fns[f].name, x, got, got, e,
                 fns[f].ref(x));
}

static void accuracy(void **state) {
    (void)state;
    for (size_t f = 0; f < 3; f++) {
        worst w = {0, 0, 0};
        for (int i = 0; i < 200000; i++) check(f, uniform(-2 * PI, 2 * PI), &w);
        for (int i = 0; i < 100000; i++) check(f, uniform(-0x1p20, 0x1p20), &w);
        for (int i = 0; i < 20000; i++) check(f, ldexp(uniform(-1, 1), -(i % 60)), &w);
        /* around multiples of π/4 (the reduction's seams, tan's poles) */
        for (int k = -4000; k <= 4000; k++)
            for (int s = -3; s <= 3; s++) check(f, next(k * (PI / 4), s), &w);
        /* what the frame computes: the generator's angles π·k/S and
         * 2π·l/(2S), half a float field of view, spot cones in float */
        for (int S = 2; S <= 256; S++)
            for (int k = 0; k <= 2 * S; k++) {
                check(f, PI * k / S, &w);
                check(f, 2.0 * PI * k / (2 * S), &w);
            }
        for (int d = 1; d < 180; d++) {
            check(f, 0.5 * (double)(float)(d * (PI / 180)), &w);
            check(f, (double)(float)(d * (PI / 360)), &w);
        }
        print_message("detmath_%s: %ld arguments, largest error %.3f ulp (at %a)\n", fns[f].name,
                      w.count, w.ulps, w.x);
    }
}

/* Beyond 2^20: bounded and deterministic (the same bits as the reduction
 * modulo TWO_PI computed here gives), not accurate. */
static void large_arguments(void **state) {
    (void)state;
    for (int i = 0; i < 20000; i++) {
        double x = ldexp(uniform(1, 2), 20 + i % 1000);
        double s = detmath_sin(x), c = detmath_cos(x), t = detmath_tan(x);
        assert_true(fabs(s) <= 1.0 && fabs(c) <= 1.0 && !isnan(t));
        assert_true(detmath_sin(x) == s && detmath_cos(x) == c);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(special_values),
        cmocka_unit_test(accuracy),
        cmocka_unit_test(large_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
