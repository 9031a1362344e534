/*
 * cli — the illum program end to end: every error path of `illum render`
 * answers with one line on stderr, a non-zero status and no output file;
 * the good paths write what they say. The program is $ILLUM (the Makefile
 * sets it), run through the shell in a fresh temporary folder.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <setjmp.h>
#include <stdbool.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <dirent.h>

#include <cmocka.h>

#include "support.h"

#include <openexr.h>

static char dir[256];
static char prog[1024];

static int setup(void **state) {
    (void)state;
    return support_cli_open("cli", dir, prog);
}

static int teardown(void **state) {
    (void)state;
    return support_cli_close(dir);
}

/* Runs `illum ARGS` in dir; returns the exit status, *lines the number of
 * lines it wrote to stderr. */
static int run(const char *args, int *lines) {
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cd %s && %s %s >stdout.txt 2>stderr.txt", dir, prog, args);
    int st = system(cmd);
    char path[512];
    snprintf(path, sizeof path, "%s/stderr.txt", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    int n = 0, c;
    while ((c = fgetc(f)) != EOF) n += c == '\n';
    fclose(f);
    *lines = n;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 255;
}

/* Files in dir other than the captured output. */
static int other_files(void) {
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && strcmp(e->d_name, "stdout.txt") &&
            strcmp(e->d_name, "stderr.txt") && strcmp(e->d_name, "x.exr") && strcmp(e->d_name, "ro"))
            n++;
    closedir(d);
    return n;
}

static void error_paths(void **state) {
    (void)state;
    static const char *const bad[] = {
        "render spheres-4 --mode bogus --out a.exr",
        "render spheres-4 --spec torrance --out a.exr",
        "render spheres-4 --size 0x10 --out a.exr",
        "render spheres-4 --size 20000x10 --out a.exr",
        "render spheres-4 --size 64 --out a.exr",
        "render spheres-4 --compression lzw --out a.exr",
        "render spheres-4 --size 64x48x --out a.exr",
        "render spheres-4 --exposure bright --out a.exr",
        "render spheres-4 --exposure nan --out a.exr",
        "render spheres-4 --precision exactish --out a.exr",
        "render spheres-4 --isa mmx --out a.exr",
        "render spheres-4 --frobnicate --out a.exr",
        "render spheres-4 --out",
        "render spheres-4 -q --out a.exr",
        "render spheres-4 --out a.tiff",
        "render spheres-4 --size 64x48 --out a.exr --png a.jpg",
        "render spheres-4 spheres-8 --out a.exr",
        "render nosuch-3 --out a.exr",
        "render spheres-1 --out a.exr",
        "render spheres-4 --scene 1 --out a.exr",
        "render missing.gltf --out a.exr",
        "render spheres-4 --size 64x48 --out no/such/dir/a.exr",
        "render spheres-4 --size 64x48 --out a.exr --png no/such/dir/a.png",
        "render spheres-4 --size 64x48 --out x.exr",        /* x.exr is a directory */
        "render spheres-4 --size 64x48 --out ro/a.exr",     /* read-only folder */
        "render spheres-4 --size 64x48 --out a.exr --png ro/a.png",
        "render spheres-4 --size 64x48 --band-local --no-stream --out a.exr",
        "render spheres-4 --size 64x48 --band-local --ssaa 2 --out a.exr",
        "frobnicate",
        "",
    };
    char path[512];
    snprintf(path, sizeof path, "%s/x.exr", dir);
    assert_int_equal(mkdir(path, 0755), 0);
    snprintf(path, sizeof path, "%s/ro", dir);
    assert_int_equal(mkdir(path, 0555), 0);
    bool root = geteuid() == 0;
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        if (root && strstr(bad[i], "ro/")) continue; /* root writes anywhere */
        int lines, st = run(bad[i], &lines);
        if (st == 0) fail_msg("`illum %s` exited 0", bad[i]);
        if (*bad[i] && lines != 1) fail_msg("`illum %s` wrote %d lines to stderr", bad[i], lines);
        if (other_files()) fail_msg("`illum %s` left a file behind", bad[i]);
    }
    struct stat sb;
    snprintf(path, sizeof path, "%s/x.exr", dir);
    assert_int_equal(stat(path, &sb), 0);
    assert_true(S_ISDIR(sb.st_mode));
}

static void good_paths(void **state) {
    (void)state;
    int lines;
    assert_int_equal(run("--version", &lines), 0);
    assert_int_equal(run("--help", &lines), 0);
    assert_int_equal(run("render --help", &lines), 0);
    assert_int_equal(run("render spheres-4 --size 64x36 --mode gouraud --out a.exr --png a.png "
                         "--depth --float --exposure auto -v", &lines), 0);
    assert_int_equal(lines, 0);
    char path[512];
    struct stat sb;
    snprintf(path, sizeof path, "%s/a.exr", dir);
    assert_int_equal(stat(path, &sb), 0);
    assert_true(sb.st_size > 100);
    snprintf(path, sizeof path, "%s/a.png", dir);
    assert_int_equal(stat(path, &sb), 0);
    assert_true(sb.st_size > 50);
    unlink(path);
    snprintf(path, sizeof path, "%s/a.exr", dir);
    unlink(path);
    assert_int_equal(other_files(), 0);
}

/* Camera options against a scene with a known camera: spheres-S sits at
 * (0, 0, 14) looking at the origin with a 40° field of view, so the same
 * camera given on the command line renders the same colour and coverage
 * (near and far differ, and with them only the depth values); another one
 * renders something else. Then --orbit writes its numbered frames. */
static void camera_options_and_orbit(void **state) {
    (void)state;
    int lines;
    assert_int_equal(run("render spheres-6 --size 96x54 --out own.exr", &lines), 0);
    assert_int_equal(run("render spheres-6 --size 96x54 --look-from 0,0,14 --look-at 0,0,0 --up 0,1,0 "
                         "--fov 40 --out given.exr", &lines), 0);
    assert_int_equal(run("compare own.exr given.exr --tolerance 0", &lines), 0);
    assert_int_equal(run("render spheres-6 --size 96x54 --look-from 3,2,12 --out moved.exr", &lines), 0);
    assert_int_equal(run("compare own.exr moved.exr --tolerance 0.001", &lines), 1);
    assert_int_equal(run("render spheres-6 --size 96x54 --fit --out fit.exr", &lines), 0);
    assert_int_equal(run("compare own.exr fit.exr --tolerance 0.001", &lines), 1);
    assert_int_equal(run("render spheres-6 --size 96x54 --ortho 9 --ssaa 2 --background 0.5,0.5,0.5 "
                         "--out ortho.exr", &lines), 0);
    assert_int_equal(run("render spheres-6 --size 48x27 --orbit 3 --out frames/", &lines), 0);
    char path[512];
    struct stat sb;
    for (int k = 0; k < 3; k++) {
        snprintf(path, sizeof path, "%s/frames/frame-%04d.exr", dir, k);
        assert_int_equal(stat(path, &sb), 0);
        unlink(path);
    }
    snprintf(path, sizeof path, "%s/frames/frame-0003.exr", dir);
    assert_int_not_equal(stat(path, &sb), 0);
    snprintf(path, sizeof path, "%s/frames", dir);
    rmdir(path);
    static const char *const outs[] = {"own", "given", "moved", "fit", "ortho"};
    for (size_t k = 0; k < sizeof outs / sizeof *outs; k++) {
        snprintf(path, sizeof path, "%s/%s.exr", dir, outs[k]);
        unlink(path);
    }
    /* bad camera options: one line, non-zero, nothing written */
    assert_int_not_equal(run("render spheres-6 --look-from 0,0,0 --look-at 0,0,0 --out x1.exr", &lines), 0);
    assert_int_equal(lines, 1);
    assert_int_not_equal(run("render spheres-6 --look-from 1,2 --out x1.exr", &lines), 0);
    assert_int_not_equal(run("render spheres-6 --fov 180 --out x1.exr", &lines), 0);
    assert_int_not_equal(run("render spheres-6 --orbit 3 --out x1.exr", &lines), 0);
    assert_int_not_equal(run("render spheres-6 --ssaa 9 --out x1.exr", &lines), 0);
    assert_int_equal(other_files(), 0);
}

/* The same bytes in dir's files a and b. */
static void same_files(const char *a, const char *b) {
    char pa[512], pb[512];
    snprintf(pa, sizeof pa, "%s/%s", dir, a);
    snprintf(pb, sizeof pb, "%s/%s", dir, b);
    size_t na = 0, nb = 0;
    unsigned char *fa = support_read_file(pa, &na), *fb = support_read_file(pb, &nb);
    if (na != nb || memcmp(fa, fb, na) != 0) fail_msg("%s and %s differ", a, b);
    free(fa);
    free(fb);
}

/* Streamed files (the default) are those of the whole frame
 * (--no-stream), for one frame with its preview and Z, with SSAA, band by
 * band in one band's memory (--band-local), and for
 * the frames of --orbit (finished while the next renders); --compression
 * reaches the file. */
static void streamed_output(void **state) {
    (void)state;
    int lines;
    assert_int_equal(run("render spheres-12 --size 96x64 --threads 2 --depth --ssaa 2 --out s.exr "
                         "--png s.png", &lines), 0);
    assert_int_equal(run("render spheres-12 --size 96x64 --threads 2 --depth --ssaa 2 --no-stream "
                         "--out w.exr --png w.png", &lines), 0);
    same_files("s.exr", "w.exr");
    same_files("s.png", "w.png");
    assert_int_equal(run("render spheres-12 --size 96x64 --threads 2 --depth --band-local --out l.exr "
                         "--png l.png", &lines), 0);
    assert_int_equal(run("render spheres-12 --size 96x64 --threads 2 --depth --out f.exr --png f.png",
                         &lines), 0);
    same_files("l.exr", "f.exr");
    same_files("l.png", "f.png");
    assert_int_equal(run("render spheres-12 --size 80x48 --threads 2 --orbit 3 --out a/", &lines), 0);
    assert_int_equal(run("render spheres-12 --size 80x48 --threads 2 --orbit 3 --no-stream --out b/",
                         &lines), 0);
    for (int k = 0; k < 3; k++) {
        char fa[64], fb[64];
        snprintf(fa, sizeof fa, "a/frame-%04d.exr", k);
        snprintf(fb, sizeof fb, "b/frame-%04d.exr", k);
        same_files(fa, fb);
    }
    static const char *const names[] = {"none", "rle", "zips", "zip", "piz"};
    for (int c = 0; c < 5; c++) {
        char args[256], path[512];
        snprintf(args, sizeof args, "render spheres-6 --size 40x40 --compression %s --out c.exr", names[c]);
        assert_int_equal(run(args, &lines), 0);
        snprintf(path, sizeof path, "%s/c.exr", dir);
        exr_context_t ctx = NULL;
        exr_compression_t got;
        assert_int_equal(exr_start_read(&ctx, path, NULL), EXR_ERR_SUCCESS);
        assert_int_equal(exr_get_compression(ctx, 0, &got), EXR_ERR_SUCCESS);
        exr_finish(&ctx);
        assert_int_equal(got, (exr_compression_t)c);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(error_paths),
        cmocka_unit_test(good_paths),
        cmocka_unit_test(camera_options_and_orbit),
        cmocka_unit_test(streamed_output),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
