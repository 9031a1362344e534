/*
 * detmath — sin, cos and tan in double from IEEE-754 basic operations
 * alone (+ − × ÷, no libm, no FMA), so that the values a frame derives
 * from them (the camera's focal scale, the spot cone's cosines, the
 * sphere generator's vertices) have the same bits on every IEEE machine:
 * x86-64 with glibc (which picks FMA variants by CPU), aarch64, a
 * Cortex-M with newlib and software double (SHADING.md §8, Determinism).
 *
 * In: any double. Out: within 1 ulp of the exact value for
 * |x| ≤ 2^20 · π/2 (tests/test_detmath.c measures it against libm);
 * beyond, the argument is reduced modulo the double nearest 2π — still
 * deterministic, sin and cos still in [−1, 1], but no longer accurate.
 * NaN and ±inf give NaN; ±0 keeps its sign in sin and tan.
 */
#ifndef ILLUM_DETMATH_H
#define ILLUM_DETMATH_H

double detmath_sin(double x);
double detmath_cos(double x);
double detmath_tan(double x);

#endif
