/*
 * golden — the same bits on every CPU (SHADING.md §8, Determinism): a
 * fixed set of small frames, rendered on every ISA this CPU runs, hashed
 * (the float RGBA and Z planes, FNV-1a over their bits) and compared with
 * the hashes committed in tests/golden.txt.
 *
 * The set: the board (spheres-8) in the three modes × the three classes;
 * Blinn-Phong; SSAA 2; the reference path; the spot-lit scenes/lights.gltf
 * in Phong and Gouraud mode; a frame at 1 and at 2 threads. The kernels of
 * the ISAs with FMA (AVX2, AVX-512, NEON) give one image per frame, those
 * without (scalar, SSE2) another (light_isa_fused), so each frame has a
 * hash per family — "fused", "unfused", or "any" for the reference path,
 * which runs no kernel. A frame rendered here on every ISA must match its
 * family's hash; a hash written on one CPU holds on any other, with gcc
 * and with clang (make test-clang runs this too), natively and under qemu
 * (the aarch64 core: make test-core-aarch64).
 *
 * A change that alters images on purpose rewrites the file, in the same
 * commit, saying why:
 *     ILLUM_GOLDEN_UPDATE=1 build/tests/test_golden
 * keeps the lines of families this CPU cannot render and replaces the
 * rest. ILLUM_GOLDEN names another file. Run from the repository's root.
 * Built into the embedded core's tests too (-DILLUM_TEST_CORE), where the
 * glTF frames are left out (the core has no loader).
 */
#include "light.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <illum/illum.h>

#define W 80
#define H 60
#define MAX_LINES 256

typedef struct frame {
    const char *name;
    const char *scene; /* built-in name, or a path under scenes/ */
    illum_shading shading;
    illum_precision precision;
    illum_specular specular;
    int ssaa, threads;
    bool reference;
} frame;

static const frame frames[] = {
    {"board-flat-exact", "spheres-8", ILLUM_SHADING_FLAT, ILLUM_PRECISION_EXACT, 0, 1, 2, false},
    {"board-flat-half", "spheres-8", ILLUM_SHADING_FLAT, ILLUM_PRECISION_HALF, 0, 1, 2, false},
    {"board-flat-fast", "spheres-8", ILLUM_SHADING_FLAT, ILLUM_PRECISION_FAST, 0, 1, 2, false},
    {"board-gouraud-exact", "spheres-8", ILLUM_SHADING_GOURAUD, ILLUM_PRECISION_EXACT, 0, 1, 2, false},
    {"board-gouraud-half", "spheres-8", ILLUM_SHADING_GOURAUD, ILLUM_PRECISION_HALF, 0, 1, 2, false},
    {"board-gouraud-fast", "spheres-8", ILLUM_SHADING_GOURAUD, ILLUM_PRECISION_FAST, 0, 1, 2, false},
    {"board-phong-exact", "spheres-8", ILLUM_SHADING_PHONG, ILLUM_PRECISION_EXACT, 0, 1, 2, false},
    {"board-phong-half", "spheres-8", ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF, 0, 1, 2, false},
    {"board-phong-fast", "spheres-8", ILLUM_SHADING_PHONG, ILLUM_PRECISION_FAST, 0, 1, 2, false},
    {"board-phong-half-1thread", "spheres-8", ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF, 0, 1, 1, false},
    {"board-phong-half-blinn", "spheres-8", ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF,
     ILLUM_SPECULAR_BLINN, 1, 2, false},
    {"board-phong-half-ssaa2", "spheres-8", ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF, 0, 2, 2, false},
    {"board-phong-reference", "spheres-8", ILLUM_SHADING_PHONG, 0, 0, 1, 2, true},
#ifndef ILLUM_TEST_CORE
    {"lights-phong-half", "scenes/lights.gltf", ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF, 0, 1, 2, false},
    {"lights-gouraud-half", "scenes/lights.gltf", ILLUM_SHADING_GOURAUD, ILLUM_PRECISION_HALF, 0, 1, 2,
     false},
#endif
};
#define NFRAMES (sizeof frames / sizeof frames[0])

/* ---- The committed hashes ---------------------------------------------- */

typedef struct line {
    char name[64], family[16];
    uint64_t rgba, z;
    bool rendered; /* by this run (update mode) */
} line;

typedef struct table {
    line lines[MAX_LINES];
    int count;
} table;

static const char *golden_path(void) {
    const char *p = getenv("ILLUM_GOLDEN");
    return p && *p ? p : "tests/golden.txt";
}

/* Missing file: an empty table (every frame then fails as unknown). */
static void table_read(table *t) {
    t->count = 0;
    FILE *f = fopen(golden_path(), "r");
    if (!f) return;
    char buf[256];
    while (fgets(buf, sizeof buf, f) && t->count < MAX_LINES) {
        line *l = &t->lines[t->count];
        unsigned long long a, b;
        if (buf[0] == '#') continue;
        if (sscanf(buf, "%63s %15s %llx %llx", l->name, l->family, &a, &b) != 4) continue;
        l->rgba = a, l->z = b;
        t->count++;
    }
    fclose(f);
}

static line *table_find(table *t, const char *name, const char *family) {
    for (int i = 0; i < t->count; i++)
        if (!strcmp(t->lines[i].name, name) && !strcmp(t->lines[i].family, family))
            return &t->lines[i];
    return NULL;
}

static void table_write(const table *t) {
    FILE *f = fopen(golden_path(), "w");
    assert_non_null(f);
    fprintf(f, "# Golden image hashes of tests/test_golden.c: frame, kernel family, FNV-1a 64\n"
               "# of the float RGBA plane and of the Z plane (%dx%d). Rewritten by\n"
               "# ILLUM_GOLDEN_UPDATE=1 build/tests/test_golden when images change on purpose.\n",
            W, H);
    for (int i = 0; i < t->count; i++)
        fprintf(f, "%-28s %-8s %016llx %016llx\n", t->lines[i].name, t->lines[i].family,
                (unsigned long long)t->lines[i].rgba, (unsigned long long)t->lines[i].z);
    assert_int_equal(fclose(f), 0);
}

/* ---- Rendering --------------------------------------------------------- */

static uint64_t fnv1a(uint64_t h, const void *data, size_t size) {
    const unsigned char *p = data;
    for (size_t i = 0; i < size; i++) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

static illum_scene *load(const char *name) {
    illum_scene *s = NULL;
#ifndef ILLUM_TEST_CORE
    if (strchr(name, '/')) {
        illum_result r = illum_scene_load_gltf(name, NULL, &s);
        if (r != ILLUM_OK) fail_msg("%s: cannot load (%d); run from the repository's root", name, r);
        return s;
    }
#endif
    assert_int_equal(illum_scene_generate(name, NULL, &s), ILLUM_OK);
    return s;
}

/* Renders fr with isa; the hashes of its planes and the ISA that ran. */
static illum_isa render(const frame *fr, const illum_scene *scene, illum_isa isa, uint64_t *rgba,
                        uint64_t *z) {
    illum_renderer_desc d = {.width = W, .height = H, .shading = fr->shading,
                             .specular = fr->specular, .precision = fr->precision, .isa = isa,
                             .reference = fr->reference, .depth = true, .threads = fr->threads,
                             .ssaa = fr->ssaa};
    illum_renderer *r = NULL;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, scene), ILLUM_OK);
    illum_image im;
    illum_renderer_image(r, &im);
    assert_non_null(im.rgba);
    assert_non_null(im.depth);
    *rgba = fnv1a(0xcbf29ce484222325ull, im.rgba, (size_t)W * H * 4 * sizeof(float));
    *z = fnv1a(0xcbf29ce484222325ull, im.depth, (size_t)W * H * sizeof(float));
    illum_stats st;
    illum_renderer_stats(r, &st);
    illum_renderer_destroy(r);
    return st.isa;
}

static const char *family_of(const frame *fr, illum_isa isa) {
    if (fr->reference) return "any";
    return light_isa_fused(isa) ? "fused" : "unfused";
}

static void test_golden(void **state) {
    (void)state;
    static table t;
    table_read(&t);
    bool update = getenv("ILLUM_GOLDEN_UPDATE") != NULL;
    static const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                     ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
    int fails = 0, checked = 0;
    for (size_t f = 0; f < NFRAMES; f++) {
        const frame *fr = &frames[f];
        illum_scene *scene = load(fr->scene);
        for (size_t i = 0; i < sizeof isas / sizeof isas[0]; i++) {
            if (!light_isa_supported(isas[i])) continue;
            uint64_t h, hz;
            illum_isa ran = render(fr, scene, isas[i], &h, &hz);
            if (!fr->reference) assert_int_equal(ran, isas[i]);
            const char *fam = family_of(fr, isas[i]);
            line *l = table_find(&t, fr->name, fam);
            if (update) {
                if (!l) {
                    assert_true(t.count < MAX_LINES);
                    l = &t.lines[t.count++];
                    snprintf(l->name, sizeof l->name, "%s", fr->name);
                    snprintf(l->family, sizeof l->family, "%s", fam);
                } else if (l->rendered && (l->rgba != h || l->z != hz)) {
                    fail_msg("%s: %s differs from the other %s ISAs", fr->name,
                             illum_isa_name(isas[i]), fam);
                }
                l->rgba = h, l->z = hz, l->rendered = true;
                if (fr->reference) break;
                continue;
            }
            checked++;
            if (!l) {
                print_message("%s (%s, %s): no hash in %s; run ILLUM_GOLDEN_UPDATE=1 %s\n",
                              fr->name, illum_isa_name(isas[i]), fam, golden_path(),
                              "build/tests/test_golden");
                fails++;
            } else if (l->rgba != h || l->z != hz) {
                print_message("%s on %s (%s): rgba %016llx z %016llx, %s has %016llx %016llx\n",
                              fr->name, illum_isa_name(isas[i]), fam, (unsigned long long)h,
                              (unsigned long long)hz, golden_path(), (unsigned long long)l->rgba,
                              (unsigned long long)l->z);
                fails++;
            }
            if (fr->reference) break; /* no kernel: one ISA is enough */
        }
        illum_scene_destroy(scene);
    }
    if (update) {
        table_write(&t);
        print_message("%s written (%d lines)\n", golden_path(), t.count);
        return;
    }
    print_message("%d frames and ISAs checked against %s, %d differ\n", checked, golden_path(),
                  fails);
    assert_int_equal(fails, 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_golden)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
