/*
 * light_dispatch — which lighting kernel a frame runs: CPU detection, the
 * ILLUM_ISA override, and the variant for the frame's light environment
 * (light_kernel.h lists the variants). Built for the baseline ISA: nothing
 * here may execute an instruction the CPU might lack.
 *
 * In: the requested ISA and accuracy class, the frame's light_env.
 * Out: a light_kernel (function, effective ISA and class, printable name).
 * No state is kept between calls (DESIGN.md: no mutable globals).
 */
#include "light.h"

#include <stdio.h>
#include <stdlib.h>

#if defined(__x86_64__) || defined(__i386__)
#define LIGHT_X86 1
#elif defined(__aarch64__)
#define LIGHT_ARM64 1
#elif defined(__ARM_FEATURE_MVE) && (__ARM_FEATURE_MVE & 2)
#define LIGHT_MVE 1 /* Helium with floating point (Cortex-M55): light_mve.c */
#endif

/* A build may leave kernels out (the embedded core ships scalar + AVX2 on
 * x86-64: make core): -DLIGHT_NO_SSE2, -DLIGHT_NO_AVX2, -DLIGHT_NO_AVX512. */
#ifdef LIGHT_NO_SSE2
#define HAS_SSE2 0
#else
#define HAS_SSE2 1
#endif
#ifdef LIGHT_NO_AVX2
#define HAS_AVX2 0
#else
#define HAS_AVX2 1
#endif
#ifdef LIGHT_NO_AVX512
#define HAS_AVX512 0
#else
#define HAS_AVX512 1
#endif

/* x86: __builtin_cpu_supports reads cpuid and, for "avx2"/"avx512f", also
 * checks with xgetbv that the OS saves the YMM (XCR0 bits 1–2) and the
 * opmask/ZMM state (bits 5–7) — libgcc and compiler-rt both do — so a
 * kernel is never picked on an OS that would fault on its registers. */
bool light_isa_supported(illum_isa isa) {
    switch (isa) {
    case ILLUM_ISA_SCALAR: return true;
#if LIGHT_X86
    case ILLUM_ISA_SSE2: __builtin_cpu_init(); return HAS_SSE2 && __builtin_cpu_supports("sse2");
    case ILLUM_ISA_AVX2:
        __builtin_cpu_init();
        return HAS_AVX2 && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case ILLUM_ISA_AVX512:
        __builtin_cpu_init();
        return HAS_AVX512 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") &&
               __builtin_cpu_supports("fma");
#elif LIGHT_ARM64
    case ILLUM_ISA_NEON: return true; /* Advanced SIMD is part of AArch64 */
#elif LIGHT_MVE
    case ILLUM_ISA_MVE: return true; /* the build's -mcpu has it */
#endif
    default: return false;
    }
}

bool light_isa_fused(illum_isa isa) {
    return isa == ILLUM_ISA_AVX2 || isa == ILLUM_ISA_AVX512 || isa == ILLUM_ISA_NEON;
}

illum_isa light_isa_detect(void) {
    static const illum_isa best_first[] = {ILLUM_ISA_AVX512, ILLUM_ISA_AVX2, ILLUM_ISA_SSE2,
                                           ILLUM_ISA_NEON, ILLUM_ISA_MVE};
    for (size_t i = 0; i < sizeof best_first / sizeof best_first[0]; i++)
        if (light_isa_supported(best_first[i])) return best_first[i];
    return ILLUM_ISA_SCALAR;
}

/* ILLUM_ISA=scalar|sse2|avx2|avx512|neon|mve; anything else is ignored. */
static illum_isa isa_from_env(void) {
    const char *s = getenv("ILLUM_ISA");
    illum_isa isa = s ? illum_isa_parse(s) : ILLUM_ISA_DEFAULT;
    return isa == ILLUM_ISA_COUNT ? ILLUM_ISA_DEFAULT : isa;
}

/* min(requested, detected) within the CPU's family: x86 ISAs are ordered
 * SSE2 < AVX2 < AVX-512; a request from another family (NEON or MVE on
 * x86, x86 on ARM) gets the best the CPU has. */
static illum_isa effective_isa(illum_isa req) {
    illum_isa best = light_isa_detect();
    if (req == ILLUM_ISA_SCALAR) return ILLUM_ISA_SCALAR;
    if (req <= ILLUM_ISA_DEFAULT || req >= ILLUM_ISA_COUNT) return best;
    if (req >= ILLUM_ISA_NEON || best >= ILLUM_ISA_NEON) return best; /* NEON, MVE */
    if (best == ILLUM_ISA_SCALAR) return best;
    illum_isa isa = req < best ? req : best;
    while (isa > ILLUM_ISA_SCALAR && !light_isa_supported(isa)) isa--; /* left out of this build */
    return isa;
}

static light_batch_fn pick(illum_isa isa, illum_precision p, light_path path, bool blinn,
                           bool ambient) {
    switch (isa) {
#if LIGHT_X86
#if HAS_SSE2
    case ILLUM_ISA_SSE2: return light_select_sse2(p, path, blinn, ambient);
#endif
#if HAS_AVX2
    case ILLUM_ISA_AVX2: return light_select_avx2(p, path, blinn, ambient);
#endif
#if HAS_AVX512
    case ILLUM_ISA_AVX512: return light_select_avx512(p, path, blinn, ambient);
#endif
#elif LIGHT_ARM64
    case ILLUM_ISA_NEON: return light_select_neon(p, path, blinn, ambient);
#elif LIGHT_MVE
    case ILLUM_ISA_MVE: return light_select_mve(p, path, blinn, ambient);
#endif
    default: return light_select_scalar(p, path, blinn, ambient);
    }
}

void light_kernel_select(illum_isa isa, illum_precision precision, const light_env *env,
                         light_kernel *out) {
    if (isa == ILLUM_ISA_DEFAULT) isa = isa_from_env();
    isa = effective_isa(isa);
    if (precision <= ILLUM_PRECISION_DEFAULT || precision >= ILLUM_PRECISION_COUNT)
        precision = ILLUM_PRECISION_HALF;

    int ndir = 0, npoint = 0, nspot = 0;
    for (int k = 0; k < env->count; k++) {
        int t = env->lights[k].type;
        if (t == ILLUM_LIGHT_SPOT) nspot++;
        else if (t == ILLUM_LIGHT_POINT) npoint++;
        else ndir++;
    }
    light_path path = nspot ? LIGHT_PATH_ANY : npoint ? LIGHT_PATH_POINT : LIGHT_PATH_DIR;
    bool ambient = env->ambient[0] != 0.0f || env->ambient[1] != 0.0f || env->ambient[2] != 0.0f;

    out->fn = pick(isa, precision, path, env->blinn, ambient);
    out->isa = isa;
    out->precision = precision;
#ifdef ILLUM_NO_MESSAGES
    (void)ndir, (void)npoint, (void)nspot;
    out->variant[0] = '\0'; /* printable only: no text in this build (common.h) */
#else
    static const char *const path_names[LIGHT_PATH_COUNT] = {"dir", "point", "any"};
    snprintf(out->variant, sizeof out->variant, "%s/%s/%ddir+%dpoint+%dspot/%s/%s-path%s",
             illum_isa_name(isa), illum_precision_name(precision), ndir, npoint, nspot,
             illum_specular_name(env->blinn ? ILLUM_SPECULAR_BLINN : ILLUM_SPECULAR_PHONG),
             path_names[path], ambient ? "" : "/no-ambient");
#endif
}
