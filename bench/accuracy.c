/*
 * bench/accuracy — the lighting kernel's error against the double
 * reference (SHADING.md §8), per ISA × accuracy class, as the Markdown
 * table of the README's "Accuracy classes" (make accuracy:
 * build/accuracy.md and stdout).
 *
 * The inputs, the reference and the bound are those of tests/test_light.c,
 * which this file includes (its main renamed): the same generator and seed
 * (1,000,000 random points after the hostile cases, 100,000 under a
 * sanitizer), the same C_ref, M, n·Σ_s and the spot-cone, range-window and
 * cut-off terms of §8, and the same comparison (run_row: every case, then
 * the batch lengths 1 … 2·lanes+1). So a figure here is what the test
 * measures, never a copy of it; a change to the test's inputs or bound
 * changes the table the next time it is generated.
 *
 * A class's cell is the worst |C − C_ref| / bound over the channel values
 * whose bound is §8's M and n·Σ_s terms alone (no spot-cone, range-window
 * or cut-off term: test_light's "bare §8 bound"); "every lane" gives the
 * worst over all channel values with those terms, where a term dropped at
 * a cut-off is its own bound (a ratio of 1). Channel values whose C_ref
 * exceeds float must be +inf (counted; ratio 0); a non-finite C_ref is not
 * compared. A value beyond its bound makes the cell bold and the exit
 * status 1. "–" marks a class the ISA's kernel does not provide
 * (light_kernel_select gives another). Rows for ISAs this CPU lacks are left out; make accuracy
 * adds the NEON row from the same program cross-built for aarch64 and run
 * under qemu-aarch64.
 *
 *   accuracy [--isa NAME] [--no-header] [--qemu] [--out FILE]
 *
 * --isa: that ISA's row only; --no-header: rows without the table's head
 * (to append to a table); --qemu: label the rows as run under qemu;
 * --out: the table to FILE as well as stdout.
 * Progress and the suite's own messages go to stderr.
 */
#include <unistd.h>

/* tests/test_light.c, with its cmocka main out of the way. */
int test_light_main(void);
#define main test_light_main
#include "../tests/test_light.c"
#undef main

static const illum_isa acc_isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                     ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
static const illum_precision acc_precs[] = {ILLUM_PRECISION_EXACT, ILLUM_PRECISION_HALF,
                                            ILLUM_PRECISION_FAST};

static bool acc_qemu; /* --qemu: the rows say so */

static const char *acc_isa_label(illum_isa isa) {
    switch (isa) {
    case ILLUM_ISA_SCALAR: return "scalar";
    case ILLUM_ISA_SSE2: return "SSE2";
    case ILLUM_ISA_AVX2: return "AVX2";
    case ILLUM_ISA_AVX512: return "AVX-512";
    case ILLUM_ISA_NEON: return acc_qemu ? "NEON (qemu)" : "NEON";
    default: return illum_isa_name(isa);
    }
}

/* 1234567 → "1,234,567" */
static const char *acc_grouped(size_t v, char *buf, size_t size) {
    char digits[32];
    int n = snprintf(digits, sizeof digits, "%zu", v), o = 0;
    for (int i = 0; i < n && (size_t)o + 2 < size; i++) {
        if (i > 0 && (n - i) % 3 == 0) buf[o++] = ',';
        buf[o++] = digits[i];
    }
    buf[o] = '\0';
    return buf;
}

/* Does the kernel of isa provide class p (for the first case's env)? */
static bool acc_has_class(illum_isa isa, illum_precision p) {
    light_kernel k;
    light_kernel_select(isa, p, &g_suite.cases[0].env, &k);
    return k.isa == isa && k.precision == p;
}

int main(int argc, char **argv) {
    const char *out_path = NULL, *only = NULL;
    bool header = true;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--out") && i + 1 < argc) out_path = argv[++i];
        else if (!strcmp(argv[i], "--isa") && i + 1 < argc) only = argv[++i];
        else if (!strcmp(argv[i], "--no-header")) header = false;
        else if (!strcmp(argv[i], "--qemu")) acc_qemu = true;
        else {
            fprintf(stderr, "usage: %s [--isa NAME] [--no-header] [--qemu] [--out FILE]\n", argv[0]);
            return 2;
        }
    }
    unsetenv("ILLUM_TEST_QUICK"); /* the full set (a sanitizer build still takes the quick one) */
    unsetenv("ILLUM_ISA");

    /* The suite's messages (cmocka's print_message is stdout) to stderr. */
    fflush(stdout);
    int saved_stdout = dup(1);
    if (saved_stdout < 0 || dup2(2, 1) < 0) {
        perror("accuracy: dup");
        return 1;
    }
    setup_suite(NULL);
    size_t hostile = 0;
    for (size_t c = 0; c < g_suite.count; c++) hostile += g_suite.cases[c].hostile ? (size_t)g_suite.cases[c].n : 0;

    char lines[8][512];
    int nlines = 0, fails = 0;
    for (size_t ii = 0; ii < sizeof acc_isas / sizeof acc_isas[0]; ii++) {
        illum_isa isa = acc_isas[ii];
        if (only && strcmp(only, illum_isa_name(isa)) != 0) continue;
        if (!light_isa_supported(isa)) {
            /* an ISA of this CPU's family that it lacks: said in the table */
#if defined(__x86_64__) || defined(__i386__)
            bool family = isa != ILLUM_ISA_NEON;
#else
            bool family = isa == ILLUM_ISA_NEON;
#endif
            if (family || only)
                snprintf(lines[nlines++], sizeof lines[0], "| %s | not on this CPU | | | | | | |\n",
                         acc_isa_label(isa));
            continue;
        }
        char cells[3][32], all[3][32];
        size_t compared = 0, overflowed = 0;
        for (size_t pi = 0; pi < 3; pi++) {
            if (!acc_has_class(isa, acc_precs[pi])) {
                snprintf(cells[pi], sizeof cells[pi], "–");
                snprintf(all[pi], sizeof all[pi], "–");
                continue;
            }
            row r = {.isa = isa, .prec = acc_precs[pi]};
            int f = run_row(&r, g_suite.points);
            fails += f;
            fprintf(stderr, "accuracy: %-7s %-5s worst %.4f of the bound (bare §8 bound %.4f) over %zu "
                            "channel values, %zu of them +inf; %d beyond the bound\n",
                    illum_isa_name(isa), prec_name(acc_precs[pi]), r.worst, r.worst_plain,
                    r.compared, r.overflowed, f);
            snprintf(cells[pi], sizeof cells[pi], f ? "**%.3f**" : "%.3f", r.worst_plain);
            snprintf(all[pi], sizeof all[pi], f ? "**%.3f**" : "%.3f", r.worst);
            compared = r.compared, overflowed = r.overflowed;
        }
        char a[32], b[32], c[32];
        snprintf(lines[nlines++], sizeof lines[0], "| %s | %s | %s | %s | %s / %s / %s | %s | %s | %s |\n",
                 acc_isa_label(isa), cells[0], cells[1], cells[2], all[0], all[1], all[2],
                 acc_grouped(g_suite.points, a, sizeof a), acc_grouped(compared, b, sizeof b),
                 acc_grouped(overflowed, c, sizeof c));
    }
    teardown_suite(NULL);

    fflush(stdout);
    dup2(saved_stdout, 1);
    close(saved_stdout);
    FILE *files[2] = {stdout, out_path ? fopen(out_path, "w") : NULL};
    if (out_path && !files[1]) {
        perror(out_path);
        return 1;
    }
    for (int f = 0; f < 2; f++) {
        if (!files[f]) continue;
        if (header)
            fputs("| ISA | exact | half | fast | every lane (exact / half / fast) | inputs | channel values "
                  "compared | of them +inf |\n"
                  "|---|---:|---:|---:|---:|---:|---:|---:|\n",
                  files[f]);
        for (int i = 0; i < nlines; i++) fputs(lines[i], files[f]);
    }
    if (files[1] && fclose(files[1]) != 0) {
        perror(out_path);
        return 1;
    }
    {
        char a[32], b[32];
        fprintf(stderr, "accuracy: %s inputs (%s hostile, the rest random), seed of tests/test_light.c\n",
                acc_grouped(g_suite.points, a, sizeof a), acc_grouped(hostile, b, sizeof b));
    }
    if (fails) fprintf(stderr, "accuracy: %d channel values beyond the bound (in bold)\n", fails);
    return fails ? 1 : 0;
}
