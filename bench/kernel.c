/*
 * bench/kernel — the lighting kernel alone: ns per shaded pixel for every
 * ISA this CPU runs (scalar included) × accuracy class × light count (1, 3,
 * 8), one thread, with the speed-up over the scalar kernel of the same
 * class, GFLOP/s and the fraction of
 * the core's peak. A table on stdout, rows as a JSON array in the file
 * given by --json (make bench-kernel: build/bench/kernel.json).
 *
 * Workload: 64 Ki points of an 8 × 8 "spheres" board seen head-on (the
 * pixels a Phong-mode frame shades: normals facing the eye, positions on
 * the spheres, the board's materials, n = 2 … 256), Phong specular,
 * perspective, ambient 0.05. Lights: 1 = the board's directional light;
 * 3 = the board's directional + two point lights (BENCH.md); 8 = those
 * and five more point lights, one of them with a range.
 *
 * Timing: every (ISA, class, lights) is run in turn, round after round
 * (interleaved, so that a noisy neighbour hits all alike); each figure is
 * the median over the rounds.
 *
 * Flops: the kernel body (light_kernel.h) is compiled once more here with
 * a one-lane counting vocabulary, and run on the same points: add, sub,
 * mul, div and sqrt count 1, FMA 2 (the FMA ISAs' count; SSE2 and scalar
 * run the same flops as separate operations); compares, selects, logic and
 * integer ops 0. Flops per pixel / ns per pixel = GFLOP/s.
 *
 * make bench-fma builds this with BENCH_UNFUSED and AVX2 / AVX-512 kernels
 * compiled once more with -DLIGHT_UNFUSED (vf_fmadd as a multiply and an
 * add; light_select_avx2_unfused, …): their rows ("avx2-nofma") run
 * interleaved with the others, and the ratio to the FMA kernel is printed —
 * what an FMA-free body, one image on every ISA, would cost (issue 19).
 *
 * Peak: clock × lanes × 2 (FMA) × 2 FMA ports — the clock from
 * /proc/cpuinfo ("cpu MHz", nominal; --ghz overrides), two FMA pipes as
 * on every x86 core since Haswell/Zen 1 and on Neoverse. SSE2 has no FMA
 * but Zen and Intel cores issue 2 FP multiplies + 2 adds per cycle, so 4
 * lanes × 4 = 16 flops/cycle; AVX-512 on AMD (family 0x19, Zen 4) runs
 * 512-bit ops on the 256-bit pipes in two halves: 32 flops/cycle like AVX2;
 * elsewhere 64. Scalar: 1 lane × 2 × 2 = 4.
 */
#include "light.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- The counting vocabulary ------------------------------------------- */

static uint64_t g_flops;

#define LK_ISA count
#define VF_LANES 1
typedef float vf;
typedef int32_t vi;
typedef int vm;

static inline vf vf_load(const float *p) { return *p; }
static inline void vf_store(float *p, vf a) { *p = a; }
static inline vf vf_set1(float x) { return x; }
static inline vf vf_add(vf a, vf b) { g_flops += 1; return a + b; }
static inline vf vf_sub(vf a, vf b) { g_flops += 1; return a - b; }
static inline vf vf_mul(vf a, vf b) { g_flops += 1; return a * b; }
static inline vf vf_div(vf a, vf b) { g_flops += 1; return a / b; }
static inline vf vf_sqrt(vf a) { g_flops += 1; return sqrtf(a); }
static inline vf vf_fmadd(vf a, vf b, vf c) { g_flops += 2; return fmaf(a, b, c); }
static inline vf vf_fmsub(vf a, vf b, vf c) { g_flops += 2; return fmaf(a, b, -c); }
static inline vf vf_fnmadd(vf a, vf b, vf c) { g_flops += 2; return fmaf(-a, b, c); }
#define VF_HAVE_MUL_ERR 1
static inline vf vf_mul_err(vf a, vf b, vf p) { g_flops += 2; return fmaf(a, b, -p); }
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
static inline bool vm_any(vm m) { return m != 0; }
static inline vf vf_select(vm m, vf a, vf b) { return m ? a : b; }
static inline vf vf_mask(vf a, vm m) { return m ? a : 0.0f; }
static inline vi vf_bits(vf a) { vi i; memcpy(&i, &a, sizeof i); return i; }
static inline vf vf_from_bits(vi a) { vf f; memcpy(&f, &a, sizeof f); return f; }
static inline vi vi_set1(int x) { return x; }
static inline vi vi_add(vi a, vi b) { return (vi)((uint32_t)a + (uint32_t)b); }
static inline vi vi_sub(vi a, vi b) { return (vi)((uint32_t)a - (uint32_t)b); }
static inline vi vi_and(vi a, vi b) { return a & b; }
static inline vi vi_sra(vi a, int s) { return a >= 0 ? a >> s : -(vi)((-(int64_t)a + (1 << s) - 1) >> s); }
static inline vi vi_sll(vi a, int s) { return (vi)((uint32_t)a << s); }
static inline vi vf_round_vi(vf a) { return (vi)lrintf(a); }
static inline vf vi_to_vf(vi a) { return (vf)a; }

#ifdef BENCH_UNFUSED
#define BENCH_COMMAND "make bench-fma"
#else
#define BENCH_COMMAND "make bench-kernel"
#endif
#ifdef BENCH_UNFUSED
light_batch_fn light_select_avx2_unfused(illum_precision precision, light_path path, bool blinn,
                                         bool ambient);
light_batch_fn light_select_avx512_unfused(illum_precision precision, light_path path,
                                           bool blinn, bool ambient);
#endif
light_batch_fn light_select_count(illum_precision precision, light_path path, bool blinn,
                                  bool ambient);
#include "light_kernel.h"

/* ---- Workload ---------------------------------------------------------- */

#define NBATCH 1024 /* 64 Ki points */

static uint64_t rng = 12345;
static double rnd(void) {
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng >> 11) * 0x1p-53;
}

static void make_points(light_batch *b) {
    for (int k = 0; k < NBATCH; k++)
        for (int i = 0; i < LIGHT_BATCH; i++) {
            int si = (int)(rnd() * 8), sj = (int)(rnd() * 8);
            double cx = (si - 3.5), cy = (sj - 3.5), cz = -14.0;
            /* a point on the visible hemisphere (facing +Z) */
            double u = rnd() * 2 - 1, v = rnd() * 2 - 1;
            if (u * u + v * v > 1) u *= 0.7, v *= 0.7;
            double w = sqrt(fmax(1 - u * u - v * v, 0.0));
            b[k].nx[i] = (float)u, b[k].ny[i] = (float)v, b[k].nz[i] = (float)w;
            b[k].px[i] = (float)(cx + 0.45 * u);
            b[k].py[i] = (float)(cy + 0.45 * v);
            b[k].pz[i] = (float)(cz + 0.45 * w);
            static const float kd[3] = {0.60f, 0.25f, 0.20f};
            for (int c = 0; c < 3; c++) {
                b[k].kd[c][i] = b[k].ka[c][i] = kd[c];
                b[k].ks[c][i] = 0.1f + 0.1f * (float)sj;
            }
            b[k].shininess[i] = (float)(2 << si);
        }
}

static void norm3(float v[3]) {
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int c = 0; c < 3; c++) v[c] /= l;
}

static void make_lights(light_src *l) {
    memset(l, 0, 8 * sizeof *l);
    l[0].type = ILLUM_LIGHT_DIRECTIONAL;
    l[0].dir[0] = -1, l[0].dir[1] = 1, l[0].dir[2] = 1;
    norm3(l[0].dir);
    l[0].rgb[0] = l[0].rgb[1] = l[0].rgb[2] = 0.8f;
    static const float pos[7][3] = {{4, 4, 6},   {-5, -2, 5}, {0, 6, 3},  {6, -4, 2},
                                    {-6, 5, 4}, {2, -6, 8},  {-1, 1, 4}};
    static const float rgb[7][3] = {{60, 54, 48}, {6, 8, 20},  {10, 10, 10}, {20, 5, 5},
                                    {5, 20, 5},   {5, 5, 20},  {30, 30, 30}};
    for (int k = 1; k < 8; k++) {
        l[k].type = ILLUM_LIGHT_POINT;
        for (int c = 0; c < 3; c++) {
            l[k].pos[c] = pos[k - 1][c] - (c == 2 ? 14.0f : 0.0f); /* world → view: eye at (0, 0, 14) */
            l[k].rgb[c] = rgb[k - 1][c];
        }
    }
    l[7].inv_range = 1.0f / 30.0f;
}

/* ---- Timing ------------------------------------------------------------ */

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

typedef struct config {
    illum_isa isa;
    illum_precision prec;
    int lights;
    bool nofma; /* the LIGHT_UNFUSED build of the ISA's kernel (BENCH_UNFUSED) */
    light_kernel k;
    light_env env;
    int reps;
    double *samples;
    double ns, flops_pp;
} config;

static double run_once(config *c, light_batch *b) {
    double t0 = now_ns();
    for (int r = 0; r < c->reps; r++)
        for (int k = 0; k < NBATCH; k++) c->k.fn(&c->env, &b[k], LIGHT_BATCH);
    return (now_ns() - t0) / ((double)c->reps * NBATCH * LIGHT_BATCH);
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double cpu_ghz(void) {
    FILE *f = fopen("/proc/cpuinfo", "r");
    double mhz = 0;
    char line[256];
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "cpu MHz : %lf", &mhz) == 1) break;
    if (f) fclose(f);
    return mhz > 0 ? mhz / 1000.0 : 0.0;
}

static bool amd_zen4_like(void) {
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[256];
    bool amd = false;
    int fam = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (strstr(line, "AuthenticAMD")) amd = true;
        if (sscanf(line, "cpu family : %d", &fam) == 1) break;
    }
    if (f) fclose(f);
    return amd && fam == 0x19;
}

static double flops_per_cycle(illum_isa isa) {
    switch (isa) {
    case ILLUM_ISA_SSE2: return 16;
    case ILLUM_ISA_AVX2: return 32;
    case ILLUM_ISA_AVX512: return amd_zen4_like() ? 32 : 64;
    case ILLUM_ISA_NEON: return 16;
    default: return 4;
    }
}

static const char *pname(illum_precision p) {
    return p == ILLUM_PRECISION_EXACT ? "exact" : p == ILLUM_PRECISION_FAST ? "fast" : "half";
}

int main(int argc, char **argv) {
    const char *json = NULL, *md = NULL;
    int rounds = 21;
    double ghz = cpu_ghz();
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--json") && i + 1 < argc) json = argv[++i];
        else if (!strcmp(argv[i], "--md") && i + 1 < argc) md = argv[++i];
        else if (!strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--ghz") && i + 1 < argc) ghz = atof(argv[++i]);
        else {
            fprintf(stderr, "usage: %s [--json FILE] [--md FILE] [--rounds N] [--ghz CLOCK]\n", argv[0]);
            return 2;
        }
    }
    if (rounds < 1) rounds = 1;
    light_batch *b = aligned_alloc(ILLUM_ALIGN, NBATCH * sizeof *b);
    if (!b) return 1;
    make_points(b);
    light_src lights[8];
    make_lights(lights);

    static const int counts[] = {1, 3, 8};
    static const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                     ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
    static const illum_precision precs[] = {ILLUM_PRECISION_EXACT, ILLUM_PRECISION_HALF,
                                            ILLUM_PRECISION_FAST};
    config cfg[3 * 7 * 3];
    int nc = 0;
    for (int li = 0; li < 3; li++) {
        for (int ii = 0; ii < 5; ii++) {
            if (!light_isa_supported(isas[ii])) continue;
            for (int pi = 0; pi < 3; pi++)
                cfg[nc++] = (config){.isa = isas[ii], .prec = precs[pi], .lights = counts[li]};
#ifdef BENCH_UNFUSED
            if (isas[ii] == ILLUM_ISA_AVX2 || isas[ii] == ILLUM_ISA_AVX512)
                for (int pi = 0; pi < 3; pi++)
                    cfg[nc++] = (config){.isa = isas[ii], .prec = precs[pi],
                                         .lights = counts[li], .nofma = true};
#endif
        }
    }
    for (int i = 0; i < nc; i++) {
        config *c = &cfg[i];
        c->env = (light_env){.ambient = {0.05f, 0.05f, 0.05f}, .count = c->lights,
                             .lights = lights};
        light_kernel_select(c->isa, c->prec, &c->env, &c->k);
        if (c->k.isa != c->isa) {
            fprintf(stderr, "kernel_select gave %s for %s\n", illum_isa_name(c->k.isa),
                    illum_isa_name(c->isa));
            return 1;
        }
#ifdef BENCH_UNFUSED
        if (c->nofma) {
            light_path path = c->lights == 1 ? LIGHT_PATH_DIR : LIGHT_PATH_POINT;
            c->k.fn = c->isa == ILLUM_ISA_AVX2 ? light_select_avx2_unfused(c->prec, path, false, true)
                                               : light_select_avx512_unfused(c->prec, path, false, true);
            snprintf(c->k.variant, sizeof c->k.variant, "%s-nofma/%s/%s", illum_isa_name(c->isa),
                     pname(c->prec), path == LIGHT_PATH_DIR ? "dir-path" : "point-path");
        }
#endif
        /* flops per pixel, counted on the same points by the one-lane body */
        light_batch_fn count = light_select_count(
            c->prec, c->lights == 1 ? LIGHT_PATH_DIR : LIGHT_PATH_POINT, false, true);
        light_batch *tmp = aligned_alloc(ILLUM_ALIGN, sizeof *tmp);
        if (!tmp) return 1;
        g_flops = 0;
        for (int k = 0; k < NBATCH; k += 16) {
            memcpy(tmp, &b[k], sizeof *tmp);
            count(&c->env, tmp, LIGHT_BATCH);
        }
        free(tmp);
        c->flops_pp = (double)g_flops / ((NBATCH / 16) * LIGHT_BATCH);
        /* reps: about 3 ms a run */
        c->reps = 1;
        double t = run_once(c, b) * NBATCH * LIGHT_BATCH;
        c->reps = t > 0 ? (int)fmax(1.0, 3e6 / t) : 1;
        c->samples = calloc((size_t)rounds, sizeof(double));
        if (!c->samples) return 1;
    }
    for (int r = 0; r < rounds; r++)
        for (int i = 0; i < nc; i++) cfg[i].samples[r] = run_once(&cfg[i], b);
#ifdef BENCH_UNFUSED
    /* per round, the FMA-free kernel's time over its FMA twin's (measured
     * a few ms apart), and the median of those pair ratios */
    double nofma_ratio[3 * 7 * 3];
    double *pr = calloc((size_t)rounds, sizeof(double));
    if (!pr) return 1;
    for (int i = 0; i < nc; i++) {
        nofma_ratio[i] = 0;
        if (!cfg[i].nofma) continue;
        for (int j = 0; j < nc; j++)
            if (!cfg[j].nofma && cfg[j].isa == cfg[i].isa && cfg[j].prec == cfg[i].prec &&
                cfg[j].lights == cfg[i].lights) {
                for (int r = 0; r < rounds; r++) pr[r] = cfg[i].samples[r] / cfg[j].samples[r];
                qsort(pr, (size_t)rounds, sizeof(double), cmp_d);
                nofma_ratio[i] = pr[rounds / 2];
            }
    }
    free(pr);
#endif
    for (int i = 0; i < nc; i++) {
        qsort(cfg[i].samples, (size_t)rounds, sizeof(double), cmp_d);
        cfg[i].ns = cfg[i].samples[rounds / 2];
    }

    FILE *jf = json ? fopen(json, "w") : NULL;
    if (json && !jf) {
        perror(json);
        return 1;
    }
    printf("lighting kernel, one thread, %d rounds interleaved, medians; Phong, perspective\n"
           "peak = %.3f GHz (/proc/cpuinfo) x flops/cycle (2 FMA ports x lanes x 2)\n\n",
           rounds, ghz);
    printf("%-12s %-6s %6s %9s %8s %9s %9s %8s %6s  %s\n", "isa", "class", "lights", "ns/pixel",
           "min-max", "speed-up", "flop/px", "GFLOP/s", "peak", "variant");
    if (jf) fprintf(jf, "[\n");
    for (int i = 0; i < nc; i++) {
        config *c = &cfg[i];
        double scalar_ns = 0; /* the scalar kernel of the same class */
        for (int j = 0; j < nc; j++)
            if (cfg[j].isa == ILLUM_ISA_SCALAR && cfg[j].lights == c->lights &&
                cfg[j].prec == c->prec)
                scalar_ns = cfg[j].ns;
        double speed = scalar_ns / c->ns;
        double gflops = c->flops_pp / c->ns;
        double peak = ghz > 0 ? ghz * flops_per_cycle(c->isa) : NAN;
        const char *pn = pname(c->prec);
        char range[32];
        snprintf(range, sizeof range, "%.2f-%.2f", c->samples[0], c->samples[rounds - 1]);
        char isa_label[16];
        snprintf(isa_label, sizeof isa_label, "%s%s", illum_isa_name(c->isa), c->nofma ? "-nofma" : "");
        printf("%-12s %-6s %6d %9.3f %8s %8.2fx %9.1f %8.2f %5.1f%%  %s\n", isa_label,
               pn, c->lights, c->ns, range, speed, c->flops_pp, gflops, 100 * gflops / peak,
               c->k.variant);
        if (jf)
            fprintf(jf,
                    "  {\"isa\": \"%s\", \"precision\": \"%s\", \"lights\": %d, "
                    "\"ns_per_pixel\": %.4f, \"ns_min\": %.4f, \"ns_max\": %.4f, "
                    "\"speedup_vs_scalar\": %.3f, \"flops_per_pixel\": %.1f, \"gflops\": %.3f, "
                    "\"peak_gflops\": %.2f, \"peak_fraction\": %.4f, \"variant\": \"%s\"}%s\n",
                    isa_label, pn,
                    c->lights, c->ns, c->samples[0],
                    c->samples[rounds - 1], speed, c->flops_pp, gflops, peak, gflops / peak,
                    c->k.variant, i + 1 < nc ? "," : "");
    }
    if (jf) {
        fprintf(jf, "]\n");
        fclose(jf);
    }
    /* the targets, at 3 lights */
    double avx2_half = 0, avx512_half = 0, half3[ILLUM_ISA_COUNT] = {0}, fast3[ILLUM_ISA_COUNT] = {0},
           exact3[ILLUM_ISA_COUNT] = {0};
    for (int i = 0; i < nc; i++) {
        config *c = &cfg[i];
        if (c->lights != 3) continue;
        if (c->prec == ILLUM_PRECISION_HALF) half3[c->isa] = c->ns;
        else if (c->prec == ILLUM_PRECISION_FAST) fast3[c->isa] = c->ns;
        else exact3[c->isa] = c->ns;
    }
    avx2_half = half3[ILLUM_ISA_AVX2], avx512_half = half3[ILLUM_ISA_AVX512];
    printf("\ntargets at 3 lights:\n");
    if (avx2_half > 0)
        printf("  AVX2 half vs scalar half %6.2fx (target >= 6)\n", half3[ILLUM_ISA_SCALAR] / avx2_half);
    if (avx2_half > 0 && avx512_half > 0)
        printf("  AVX-512 vs AVX2 half  %6.2fx (target >= 1.5)\n", avx2_half / avx512_half);
    for (int isa = ILLUM_ISA_SCALAR; isa < ILLUM_ISA_COUNT; isa++)
        if (half3[isa] > 0)
            printf("  %-7s half/fast %5.2f (target <= 1.5), exact/half %5.2f (target <= 3)\n",
                   illum_isa_name((illum_isa)isa), half3[isa] / fast3[isa],
                   exact3[isa] / half3[isa]);
#ifdef BENCH_UNFUSED
#endif
    /* The Markdown table of the README: ns per pixel by ISA and class (and,
     * with BENCH_UNFUSED, the FMA-free kernels against the FMA ones). */
    FILE *mf = md ? fopen(md, "w") : NULL;
    if (md && !mf) {
        perror(md);
        return 1;
    }
    FILE *outs[2] = {stdout, mf};
    for (int o = 0; o < 2; o++) {
        FILE *f = outs[o];
        if (!f) continue;
        fprintf(f, "\n| ISA | class | 1 light | 3 lights | 8 lights | vs scalar (3 lights) |\n"
                   "|---|---|---:|---:|---:|---:|\n");
        for (int i = 0; i < nc; i++) {
            if (cfg[i].lights != 1 || cfg[i].nofma) continue;
            double ns[3] = {0}, sc3 = 0;
            for (int j = 0; j < nc; j++) {
                if (cfg[j].isa == ILLUM_ISA_SCALAR && cfg[j].prec == cfg[i].prec &&
                    cfg[j].lights == 3)
                    sc3 = cfg[j].ns;
                if (cfg[j].isa != cfg[i].isa || cfg[j].prec != cfg[i].prec || cfg[j].nofma) continue;
                for (int li = 0; li < 3; li++)
                    if (cfg[j].lights == counts[li]) ns[li] = cfg[j].ns;
            }
            fprintf(f, "| %s | %s | %.2f | %.2f | %.2f | %.1f× |\n", illum_isa_name(cfg[i].isa),
                    pname(cfg[i].prec), ns[0], ns[1], ns[2], sc3 / ns[1]);
        }
        fprintf(f, "\nns per shaded pixel, one thread, medians of %d interleaved rounds (%s)\n",
                rounds, BENCH_COMMAND);
#ifdef BENCH_UNFUSED
        fprintf(f, "\n| ISA | class | lights | with FMA ns/pixel | without ns/pixel | without / with |\n"
                   "|---|---|---:|---:|---:|---:|\n");
        for (int i = 0; i < nc; i++) {
            if (!cfg[i].nofma) continue;
            for (int j = 0; j < nc; j++)
                if (!cfg[j].nofma && cfg[j].isa == cfg[i].isa && cfg[j].prec == cfg[i].prec &&
                    cfg[j].lights == cfg[i].lights)
                    fprintf(f, "| %s | %s | %d | %.2f | %.2f | %.2f |\n", illum_isa_name(cfg[i].isa),
                            pname(cfg[i].prec), cfg[i].lights, cfg[j].ns, cfg[i].ns, nofma_ratio[i]);
        }
        fprintf(f, "\nFMA against multiply + add, median over rounds of the pair ratio (%s)\n",
                BENCH_COMMAND);
#endif
    }
    if (mf) fclose(mf);
    for (int i = 0; i < nc; i++) free(cfg[i].samples);
    free(b);
    return 0;
}
