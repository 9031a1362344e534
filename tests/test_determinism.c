/*
 * determinism — the same `illum render` command gives a bit-identical EXR
 * (and PNG) across runs and for 1 and 2 threads (issue 7, DESIGN.md:
 * "results are bit-identical for any thread count"): built-in scenes and
 * the glTF files of scenes/, every mode, both specular models, half and
 * float channels, with Z. The program is $ILLUM (the Makefile sets it);
 * run from the repository's root.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "support.h"

static char dir[256];
static char prog[1024];

static int setup(void **state) {
    (void)state;
    return support_cli_open("det", dir, prog);
}

static int teardown(void **state) {
    (void)state;
    return support_cli_close(dir);
}

/* Renders `scene opts` to dir/NAME.exr and .png with the given threads. */
static void render(const char *scene, const char *opts, int threads, const char *name) {
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s render %s %s --threads %d --out %s/%s.exr --png %s/%s.png >/dev/null",
             prog, scene, opts, threads, dir, name, dir, name);
    int st = system(cmd);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) fail_msg("`%s` failed", cmd);
}

static void same_file(const char *a, const char *b, const char *what) {
    char pa[512], pb[512];
    snprintf(pa, sizeof pa, "%s/%s", dir, a);
    snprintf(pb, sizeof pb, "%s/%s", dir, b);
    size_t na, nb;
    unsigned char *x = support_read_file(pa, &na), *y = support_read_file(pb, &nb);
    if (na != nb || memcmp(x, y, na) != 0) fail_msg("%s: %s and %s differ (%zu, %zu bytes)", what, a, b, na, nb);
    assert_true(na > 100);
    free(x), free(y);
}

static void same_bits_runs_and_threads(void **state) {
    (void)state;
    static const struct {
        const char *scene, *opts;
    } cases[] = {
        {"spheres-32", "--size 200x150 --mode phong --depth"},
        {"spheres-32", "--size 200x150 --mode gouraud --spec blinn --float --depth"},
        {"spheres-16", "--size 173x97 --mode flat --exposure auto"},
        {"overdraw-64", "--size 160x120 --mode phong --precision exact --float"},
        {"spheres-24", "--size 128x96 --mode phong --precision fast --spec blinn --depth --float"},
        {"spheres-12", "--size 96x64 --mode phong --reference --float"},
        {"scenes/lights.gltf", "--size 160x120 --depth --float"},
        {"scenes/double-sided.gltf", "--size 160x120 --mode gouraud"},
        {"scenes/mirrored.glb", "--size 120x90 --mode flat --depth"},
        {"scenes/ortho.gltf", "--size 120x90 --spec blinn --float"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        if (access(cases[k].scene, R_OK) != 0 && strchr(cases[k].scene, '/'))
            fail_msg("%s not found: run from the repository's root", cases[k].scene);
        render(cases[k].scene, cases[k].opts, 1, "a");
        render(cases[k].scene, cases[k].opts, 1, "b");
        render(cases[k].scene, cases[k].opts, 2, "c");
        render(cases[k].scene, cases[k].opts, 2, "d");
        char what[256];
        snprintf(what, sizeof what, "%s %s", cases[k].scene, cases[k].opts);
        same_file("a.exr", "b.exr", what);
        same_file("a.exr", "c.exr", what);
        same_file("c.exr", "d.exr", what);
        same_file("a.png", "c.png", what);
        printf("determinism: %s: the same bits for runs and 1 / 2 threads\n", what);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_bits_runs_and_threads),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
