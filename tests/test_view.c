/*
 * view — `illum view` end to end (issue 17), headless (SDL's offscreen
 * video driver): a script switches every mode, specular model, precision
 * class, ISA, SSAA and thread count, orbits, dollies, pans, fits and
 * resets the camera, splits the window and drags the divider, overlays
 * the error and resizes, saving after each step. Every EXR it saves must
 * be the bits `illum render` writes with the options the view printed for
 * it; a PNG that shows one side's image alone, illum render's preview
 * byte for byte; the figures of an overlay, those of `illum compare` on
 * the saved pair; the overlay's pixels, the heatmap of `illum compare`.
 * The program is $ILLUM, run through the shell in a fresh folder.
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

#include <cmocka.h>
#include <png.h>

#include "support.h"

static char dir[256];
static char prog[1024];

static int setup(void **state) {
    (void)state;
    return support_cli_open("view", dir, prog);
}

static int teardown(void **state) {
    (void)state;
    return support_cli_close(dir);
}

/* A shell command in dir; its exit status. */
static int sh(const char *fmt, ...) {
    char cmd[8192];
    int n = snprintf(cmd, sizeof cmd, "cd %s && ", dir);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd + n, sizeof cmd - (size_t)n, fmt, ap);
    va_end(ap);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 255;
}

/* `illum view ARGS` with the script text as dir/NAME.txt, the saves into
 * dir, stdout to dir/NAME.out and stderr to dir/NAME.err. */
static int run_view(const char *name, const char *script, const char *args) {
    char path[512];
    snprintf(path, sizeof path, "%s/%s.txt", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(script, f);
    fclose(f);
    return sh("SDL_VIDEODRIVER=offscreen %s view %s --script %s.txt --out %s/ >%s.out 2>%s.err", prog,
              args, name, dir, name, name);
}

static char *read_text(const char *name) {
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    size_t n;
    char *s = (char *)support_read_file(path, &n);
    s[n] = '\0';
    return s;
}

static bool same_files(const char *a, const char *b) {
    size_t na, nb;
    unsigned char *x = support_read_file(a, &na), *y = support_read_file(b, &nb);
    bool same = na == nb && memcmp(x, y, na) == 0;
    free(x);
    free(y);
    return same;
}

/* The render command of a line with the file after --out (and --png)
 * replaced by repro.exr (repro.png), run in dir. */
static void run_repro(const char *args) {
    char buf[4096], cmd[4096] = "";
    snprintf(buf, sizeof buf, "%s", args);
    bool out = false, png = false;
    for (char *t = strtok(buf, " "); t; t = strtok(NULL, " ")) {
        const char *tok = out ? "repro.exr" : png ? "repro.png" : t;
        strncat(cmd, " ", sizeof cmd - strlen(cmd) - 1);
        strncat(cmd, tok, sizeof cmd - strlen(cmd) - 1);
        out = !strcmp(t, "--out"), png = !strcmp(t, "--png");
    }
    assert_int_equal(sh("rm -f repro.exr repro.png && %s %s >/dev/null", prog, cmd), 0);
}

typedef struct saves {
    int exr, png, png_render, compare;
    char all[65536]; /* every exr line's arguments, one a line */
} saves;

/* Checks every line the view printed for its saves in dir/NAME.out. */
static void check_saves(const char *name, saves *sv) {
    char *text = read_text(name);
    memset(sv, 0, sizeof *sv);
    for (char *line = text, *next; *line; line = next) {
        char *end = strchr(line, '\n');
        next = end ? end + 1 : line + strlen(line);
        if (end) *end = '\0';
        char path[1024], ref[1024], repro[512];
        int off = 0;
        if (sscanf(line, "view: exr %1023s %n", path, &off) == 1 && off > 0) {
            strncat(sv->all, line + off, sizeof sv->all - strlen(sv->all) - 2);
            strcat(sv->all, "\n");
            run_repro(line + off);
            snprintf(repro, sizeof repro, "%s/repro.exr", dir);
            if (!same_files(path, repro)) fail_msg("%s: not the bits of illum %s", path, line + off);
            sv->exr++;
        } else if (sscanf(line, "view: png %1023s %n", path, &off) == 1 && off > 0) {
            sv->png++;
            if (line[off]) {
                run_repro(line + off);
                snprintf(repro, sizeof repro, "%s/repro.png", dir);
                if (!same_files(path, repro)) fail_msg("%s: not the preview of illum %s", path, line + off);
                sv->png_render++;
            }
        } else if (sscanf(line, "view: compare %1023s %1023s %n", ref, path, &off) == 2 && off > 0) {
            char max[64], rms[64], psnr[64], mismatch[64], want[512];
            assert_int_equal(sscanf(line + off, "max %63s rms %63s psnr %63s coverage_mismatch %63s", max,
                                    rms, psnr, mismatch), 4);
            assert_int_equal(sh("%s compare %s %s --json >compare.json", prog, ref, path), 0);
            char *json = read_text("compare.json");
            snprintf(want, sizeof want, "\"max\":%s,\"rms\":%s,\"psnr\":%s,\"coverage_mismatch\":%s,", max,
                     rms, psnr, mismatch);
            if (!strstr(json, want)) fail_msg("%s: the overlay showed %s, illum compare says %s", path, want, json);
            free(json);
            sv->compare++;
        }
    }
    free(text);
}

/* The options that must appear among the saves' render commands. */
static void check_has(const saves *sv, const char *const *want, size_t n) {
    for (size_t k = 0; k < n; k++)
        if (!strstr(sv->all, want[k])) fail_msg("no save with \"%s\" among:\n%s", want[k], sv->all);
}

static void every_mode(void **state) {
    (void)state;
    static const char script[] =
        "# every mode, each saved\n"
        "wait 1\n"
        "key 1\nsave\nkey 2\nsave\nkey 3\nsave\nkey 0\nsave\n"
        "key 3 b\nsave\n"           /* Blinn-Phong */
        "key p\nsave\nkey p\nsave\n" /* fast, exact */
        "key p b\n"                  /* half, Phong */
        "key i\nsave\nkey i\nsave\nkey i\nsave\n"
        "key x\nsave\nkey x x x t\nsave\n" /* SSAA 2; SSAA 1 and one thread */
        "# the camera\n"
        "drag left 160 90 200 110 4\nsave\n"
        "wheel 3\ndrag right 160 90 150 80\nsave\n"
        "key f\nsave\n"
        "key r\nsave\n"
        "# split: Phong | Gouraud, the divider dragged, the overlay on each side\n"
        "key v 2 tab e\nsave\n"
        "drag left 160 90 100 90\nsave\n"
        "key tab e\nsave\n"
        "resize 400 200\nwait 2\nsave\n"
        "drag left 10 10 -30 60 2\nsave\n"
        "key u\nsave\n"
        "quit\n";
    assert_int_equal(run_view("modes", script, "spheres-8 --size 320x180"), 0);
    saves sv;
    check_saves("modes.out", &sv);
    /* 16 saves of one side; 6 of two sides, 2 of them with an overlay on the left (its
     * reference saved too), 4 with one on either side */
    assert_int_equal(sv.exr, 16 + 6 * 2 + 2 * 1 + 4 * 2);
    assert_int_equal(sv.png, 16 + 6);
    assert_int_equal(sv.compare, 2 * 1 + 4 * 2);
    assert_int_equal(sv.png_render, 0); /* the numbers are on every one of them */
    static const char *const want[] = {
        "--mode flat", "--mode gouraud", "--mode phong", "--mode phong --reference", "--spec blinn",
        "--precision exact", "--precision fast", "--isa scalar", "--ssaa 2", "--threads 1",
        "--look-from", "--analytic", "--size 400x200", "-left.exr", "-right.exr",
    };
    check_has(&sv, want, sizeof want / sizeof want[0]);
    char *out = read_text("modes.out");
    assert_non_null(strstr(out, "view: left "));
    assert_non_null(strstr(out, "view: right "));
    free(out);
}

/* The HUD off and one side: the PNG is illum render's preview, here at an
 * exposure of +1 and after auto exposure. */
static void preview_png(void **state) {
    (void)state;
    static const char script[] = "key u 2\nsave\nkey plus plus\ndrag left 100 60 40 80\nsave\nkey a\nsave\nquit\n";
    assert_int_equal(run_view("png", script, "spheres-6 --size 200x120 --exposure -1"), 0);
    saves sv;
    check_saves("png.out", &sv);
    assert_int_equal(sv.png_render, 3);
    assert_int_equal(sv.exr, 3);
}

/* A scene not made of spheres: the overlay's reference is the reference
 * path (Phong, double), with the side's SSAA and specular model. */
static void reference_path(void **state) {
    (void)state;
    char scene[1024];
    support_need("scenes/lights.gltf", SUPPORT_COMMITTED, NULL);
    assert_non_null(realpath("scenes/lights.gltf", scene));
    static const char script[] = "key e\nsave\nkey 2\nsave\nkey x\nsave\nkey b 1\nsave\nquit\n";
    char args[1200];
    snprintf(args, sizeof args, "%s --size 160x120", scene);
    assert_int_equal(run_view("ref", script, args), 0);
    saves sv;
    check_saves("ref.out", &sv);
    assert_int_equal(sv.exr, 8);
    assert_int_equal(sv.compare, 4);
    static const char *const want[] = {"--mode phong --reference --spec phong", "--reference --spec blinn",
                                       "--reference --spec phong --precision half --ssaa 2"};
    check_has(&sv, want, sizeof want / sizeof want[0]);
    assert_null(strstr(sv.all, "--analytic"));
}

static unsigned char *read_png(const char *path, int *w, int *h) {
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path)) fail_msg("%s: %s", path, img.message);
    img.format = PNG_FORMAT_RGB;
    unsigned char *px = malloc(PNG_IMAGE_SIZE(img));
    assert_non_null(px);
    if (!png_image_finish_read(&img, NULL, px, 0, NULL)) fail_msg("%s: %s", path, img.message);
    *w = (int)img.width, *h = (int)img.height;
    return px;
}

/* The overlay's pixels are the heatmap of illum compare on the same pair
 * (above the legend, which the window draws over the bottom rows). */
static void overlay_colours(void **state) {
    (void)state;
    static const char script[] = "key u e\nsave\nquit\n";
    assert_int_equal(run_view("heat", script, "spheres-8 --size 320x180"), 0);
    char *out = read_text("heat.out");
    char ref[1024], side[1024], png[1024];
    char *c = strstr(out, "view: compare "), *p = strstr(out, "view: png ");
    assert_non_null(c);
    assert_non_null(p);
    assert_int_equal(sscanf(c, "view: compare %1023s %1023s", ref, side), 2);
    assert_int_equal(sscanf(p, "view: png %1023s", png), 1);
    free(out);
    assert_int_equal(sh("%s compare %s %s --heatmap heat.png >/dev/null", prog, ref, side), 0);
    char heat[512];
    snprintf(heat, sizeof heat, "%s/heat.png", dir);
    int vw, vh, hw, hh;
    unsigned char *a = read_png(png, &vw, &vh), *b = read_png(heat, &hw, &hh);
    assert_int_equal(vw, 320);
    assert_int_equal(vh, 180);
    /* compare_write_heatmap below 1280 pixels: margin 4, a title line of 9, the map at (4, 17) */
    const int mx = 4, my = 4 + 9 + 4, rows = 100;
    assert_true(hw >= vw + mx && hh >= rows + my);
    long differ = 0, coloured = 0;
    for (int y = 0; y < rows; y++)
        for (int x = 0; x < vw; x++) {
            const unsigned char *pa = a + 3 * ((size_t)y * (size_t)vw + (size_t)x);
            const unsigned char *pb = b + 3 * ((size_t)(y + my) * (size_t)hw + (size_t)(x + mx));
            differ += memcmp(pa, pb, 3) != 0;
            coloured += pa[0] != pa[1] || pa[1] != pa[2];
        }
    assert_int_equal(differ, 0);
    assert_true(coloured > 1000); /* the map, not an empty picture */
    free(a);
    free(b);
}

/* Bad input: one line naming the problem, status 2, nothing saved. */
static void errors(void **state) {
    (void)state;
    static const struct {
        const char *script, *args, *message;
    } bad[] = {
        {"key 1\njump 3\n", "spheres-4", "bad.txt:2: unknown command"},
        {"key F13\n", "spheres-4", "bad.txt:1: unknown key"},
        {"drag up 1 2 3 4\n", "spheres-4", "bad.txt:1: drag takes"},
        {"resize 10 x\n", "spheres-4", "bad.txt:1: resize takes"},
        {"quit\n", "spheres-4 --png a.png", "does not apply to illum view"},
        {"quit\n", "spheres-4 --frames 0", "--frames takes"},
        {"quit\n", "spheres-4 --bogus 3", "unknown option: --bogus"},
        {"quit\n", "spheres-4 --mode wobbly", "--mode takes"},
        {"quit\n", "spheres-4 --out here", "--out takes a folder"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        assert_int_equal(sh("rm -f *.png *.exr"), 0);
        int st = run_view("bad", bad[k].script, bad[k].args);
        char *err = read_text("bad.err");
        if (st != 2 || !strstr(err, bad[k].message))
            fail_msg("view %s with \"%s\": status %d, stderr %s", bad[k].args, bad[k].script, st, err);
        free(err);
        assert_int_equal(sh("ls *.png *.exr >/dev/null 2>&1"), 2);
    }
    assert_int_equal(sh("SDL_VIDEODRIVER=offscreen %s view spheres-4 --script missing.txt 2>bad.err", prog), 2);
    /* --frames: so many frames, then status 0 */
    assert_int_equal(sh("SDL_VIDEODRIVER=offscreen %s view spheres-4 --size 64x48 --frames 3 >frames.out", prog), 0);
    char *out = read_text("frames.out");
    assert_non_null(strstr(out, ": 3 frames,"));
    free(out);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(errors, setup, teardown),
        cmocka_unit_test_setup_teardown(every_mode, setup, teardown),
        cmocka_unit_test_setup_teardown(preview_png, setup, teardown),
        cmocka_unit_test_setup_teardown(reference_path, setup, teardown),
        cmocka_unit_test_setup_teardown(overlay_colours, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
