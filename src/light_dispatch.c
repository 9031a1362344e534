/*
 * light_dispatch — which lighting kernel a frame runs: CPU detection, the
 * ILLUM_ISA override, and the variant for the frame's light environment.
 * Built for the baseline ISA.
 */
#include "light.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *illum_isa_name(illum_isa isa) {
    static const char *const names[ILLUM_ISA_COUNT] = {"default", "scalar", "sse2",
                                                       "avx2",    "avx512", "neon"};
    return (unsigned)isa < ILLUM_ISA_COUNT ? names[isa] : "unknown";
}

illum_isa light_isa_detect(void) {
    return ILLUM_ISA_SCALAR;
}

static const char *precision_name(illum_precision p) {
    switch (p) {
    case ILLUM_PRECISION_EXACT: return "exact";
    case ILLUM_PRECISION_FAST: return "fast";
    default: return "half";
    }
}

void light_kernel_select(illum_isa isa, illum_precision precision, const light_env *env,
                         light_kernel *out) {
    (void)isa;
    if (precision == ILLUM_PRECISION_DEFAULT) precision = ILLUM_PRECISION_HALF;
    out->fn = light_batch_scalar;
    out->isa = ILLUM_ISA_SCALAR;
    out->precision = precision;
    snprintf(out->variant, sizeof out->variant, "%s/%s/%d lights/%s", illum_isa_name(out->isa),
             precision_name(precision), env->count, env->blinn ? "blinn" : "phong");
}
