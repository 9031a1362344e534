/*
 * count — the Helium kernel against the scalar one on a Cortex-M55
 * (make test-helium, qemu-system-arm -M mps3-an547 -icount shift=0):
 * for each light set and class, both kernels (light_select_scalar,
 * light_select_mve) light the same batches — ordinary points and hostile
 * ones (tiny, huge and zero normals, k_s = 0 lanes, a light behind) — and
 * must give the same bits; then the instructions per lit point of each.
 *
 * Counting: under -icount shift=0 qemu advances its virtual clock by 1 ns
 * an instruction, and SysTick (processor clock) counts that clock. The
 * ticks per instruction are measured on a loop of known length (two
 * instructions an iteration), so the count needs no clock frequency:
 * instructions = ticks / (ticks per instruction). Without -icount the
 * counts mean nothing (the line says so) but the check stands.
 */
#if !defined(__ARM_FEATURE_MVE)
#error "a Cortex-M55 program (make test-helium): SysTick, Thumb assembly, light_select_mve"
#endif

#include "light.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

enum { REPS = 200 };

/* SysTick counts down from 2^24 − 1; intervals stay below one wrap. */
static uint32_t ticks(void) { return SYST_CVR; }
static uint32_t since(uint32_t t0) { return (t0 - ticks()) & 0xffffffu; }

static double ticks_per_insn(void) {
    uint32_t n = 100000, t0 = ticks();
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
    return since(t0) / 200000.0;
}

static void fill(light_batch *b, int hostile) {
    memset(b, 0, sizeof *b);
    for (int i = 0; i < LIGHT_BATCH; i++) {
        float u = (float)(i % 8) / 7.0f - 0.5f, v = (float)(i / 8) / 7.0f - 0.5f;
        b->nx[i] = 0.6f * u, b->ny[i] = 0.6f * v, b->nz[i] = 1.0f;
        b->px[i] = 2.0f * u, b->py[i] = 1.5f * v, b->pz[i] = -3.0f - u * v;
        for (int c = 0; c < 3; c++) {
            b->ka[c][i] = 0.2f + 0.1f * (float)c;
            b->kd[c][i] = 0.8f - 0.2f * (float)c;
            b->ks[c][i] = 0.4f;
        }
        b->shininess[i] = (float)(4 + 8 * (i % 5));
        if (!hostile) continue;
        switch (i % 6) {
        case 0: b->nx[i] *= 1e-30f, b->ny[i] *= 1e-30f, b->nz[i] = 1e-30f; break;
        case 1: b->nx[i] *= 1e30f, b->ny[i] *= 1e30f, b->nz[i] = 1e30f; break;
        case 2: b->nx[i] = b->ny[i] = b->nz[i] = 0.0f; break;
        case 3: b->ks[0][i] = b->ks[1][i] = b->ks[2][i] = 0.0f; break;
        case 4: b->nz[i] = -1.0f; break; /* facing away */
        default: b->shininess[i] = 0.0f; break;
        }
    }
}

int main(void) {
    SYST_RVR = 0xffffffu, SYST_CVR = 0, SYST_CSR = 5; /* processor clock, no interrupt */
    double tpi = ticks_per_insn();
    /* View space: a directional fill, two point lights (the board's set),
     * or a spot with a range and the fill (the spot-lit room's). */
    static const light_src board[3] = {
        {.type = ILLUM_LIGHT_DIRECTIONAL, .dir = {0.267f, 0.535f, 0.802f}, .rgb = {0.8f, 0.8f, 0.75f}},
        {.type = ILLUM_LIGHT_POINT, .pos = {-2, 2, 1}, .rgb = {3, 2.5f, 2}},
        {.type = ILLUM_LIGHT_POINT, .pos = {2, 1, -1}, .rgb = {1, 1.5f, 3}, .inv_range = 0.1f}};
    static const light_src spot[2] = {
        {.type = ILLUM_LIGHT_SPOT, .pos = {-0.5f, 2, 0}, .dir = {0.2f, -0.7f, -0.68f},
         .rgb = {6, 5.5f, 4.8f}, .inv_range = 0.11f, .cos_outer = 0.852f, .inv_cone = 9.6f},
        {.type = ILLUM_LIGHT_DIRECTIONAL, .dir = {-0.4f, 0.3f, 0.866f}, .rgb = {0.15f, 0.17f, 0.25f}}};
    static const struct {
        const char *name;
        const light_src *lights;
        int count;
        light_path path;
    } sets[] = {{"1dir+2point", board, 3, LIGHT_PATH_POINT}, {"1spot+1dir", spot, 2, LIGHT_PATH_ANY}};
    static const struct {
        const char *name;
        illum_precision p;
    } classes[] = {{"exact", ILLUM_PRECISION_EXACT}, {"half", ILLUM_PRECISION_HALF},
                   {"fast", ILLUM_PRECISION_FAST}};
    static light_batch a, b;
    int ok = tpi > 0.0;
    printf("# ticks per instruction %.4f%s\n", tpi,
           tpi > 0.0 ? "" : " (no SysTick: counts meaningless)");
    for (size_t s = 0; s < sizeof sets / sizeof *sets; s++)
        for (size_t c = 0; c < sizeof classes / sizeof *classes; c++) {
            light_env env = {.ambient = {0.03f, 0.03f, 0.04f}, .count = sets[s].count,
                             .lights = sets[s].lights};
            light_batch_fn fs = light_select_scalar(classes[c].p, sets[s].path, false, true);
            light_batch_fn fm = light_select_mve(classes[c].p, sets[s].path, false, true);
            int same = 1;
            for (int h = 0; h < 2; h++) {
                fill(&a, h), fill(&b, h);
                fs(&env, &a, LIGHT_BATCH), fm(&env, &b, LIGHT_BATCH);
                same = same && memcmp(a.out, b.out, sizeof a.out) == 0;
            }
            double n[2];
            for (int k = 0; k < 2; k++) {
                light_batch_fn f = k ? fm : fs;
                light_batch *x = k ? &b : &a;
                fill(x, 0);
                uint32_t t0 = ticks();
                for (int r = 0; r < REPS; r++) f(&env, x, LIGHT_BATCH);
                n[k] = since(t0) / tpi / (REPS * LIGHT_BATCH);
            }
            printf("%-12s %-5s mve %s scalar; instructions per lit point: scalar %.0f, mve %.0f "
                   "(%.2fx fewer)\n", sets[s].name, classes[c].name,
                   same ? "same bits as" : "DIFFERS FROM", n[0], n[1], n[0] / n[1]);
            ok = ok && same;
        }
    printf("%s\n", ok ? "done" : "FAILED");
    return ok ? 0 : 1;
}
