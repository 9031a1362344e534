/*
 * modes — the contact sheet (sheet.c, cli_modes.c): the grid layout
 * (rectangles inside the sheet, never overlapping, labels right above their
 * cells, the legend below the last row), the font and the colour map, the
 * PNG codes surviving the linear round trip, and `illum modes` end to end
 * (the sheet's size is the layout's, the CSV has a row per comparison).
 */
#define _XOPEN_SOURCE 700 /* realpath, mkdtemp */
#include "tools/sheet.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "image.h"

static bool inside(sheet_rect r, int w, int h) {
    return r.x >= 0 && r.y >= 0 && r.w > 0 && r.h >= 0 && r.x + r.w <= w && r.y + r.h <= h;
}

static bool overlap(sheet_rect a, sheet_rect b) {
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

static void test_layout_errors(void **state) {
    (void)state;
    sheet_layout L;
    assert_int_equal(sheet_layout_grid(0, 2, 10, 10, 1, 1, &L), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(sheet_layout_grid(4, 0, 10, 10, 1, 1, &L), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(sheet_layout_grid(8, 5, 10, 10, 1, 1, &L), ILLUM_INVALID_ARGUMENT); /* 40 cells */
    assert_int_equal(sheet_layout_grid(4, 2, 0, 10, 1, 1, &L), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(sheet_layout_grid(4, 2, 10, 10, -1, 1, &L), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(sheet_layout_grid(4, 2, 10, 10, 1, 0, &L), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(sheet_layout_grid(4, 2, 16384, 10, 1, 1, &L), ILLUM_INVALID_ARGUMENT); /* > 2^15 wide */
    sheet_canvas c;
    const uint8_t bg[3] = {0, 0, 0};
    assert_int_equal(sheet_canvas_init(&c, 0, 5, bg), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(sheet_canvas_init(&c, 5, 1 << 16, bg), ILLUM_INVALID_ARGUMENT);
}

static void test_layout_grid(void **state) {
    (void)state;
    const int sizes[][4] = {{4, 2, 640, 360}, {4, 2, 64, 36}, {3, 1, 17, 5}, {1, 1, 1, 1}, {8, 4, 100, 50}};
    for (size_t t = 0; t < sizeof sizes / sizeof sizes[0]; t++)
        for (int scale = 1; scale <= 3; scale++) {
            int cols = sizes[t][0], rows = sizes[t][1], cw = sizes[t][2], ch = sizes[t][3];
            sheet_layout L;
            assert_int_equal(sheet_layout_grid(cols, rows, cw, ch, 2, scale, &L), ILLUM_OK);
            int m = 4 * scale, line = SHEET_LINE * scale;
            /* the arithmetic: margins around and between everything */
            assert_int_equal(L.width, cols * cw + (cols + 1) * m);
            assert_int_equal(L.height, m + line + m + rows * (2 * line + ch + m) + sheet_legend_height(scale) + m);
            assert_true(inside(L.title, L.width, L.height));
            assert_true(inside(L.legend, L.width, L.height));
            assert_false(overlap(L.title, L.legend));
            int n = cols * rows;
            for (int k = 0; k < n; k++) {
                assert_true(inside(L.cell[k], L.width, L.height));
                assert_true(inside(L.label[k], L.width, L.height));
                assert_int_equal(L.cell[k].w, cw);
                assert_int_equal(L.cell[k].h, ch);
                /* the label sits right above its cell, as wide */
                assert_int_equal(L.label[k].x, L.cell[k].x);
                assert_int_equal(L.label[k].y + L.label[k].h, L.cell[k].y);
                assert_int_equal(L.label[k].h, 2 * line);
                /* row-major order */
                assert_int_equal(L.cell[k].x, m + (k % cols) * (cw + m));
                assert_true(L.cell[k].y > L.title.y + L.title.h);
                assert_true(L.cell[k].y + L.cell[k].h < L.legend.y);
                assert_false(overlap(L.cell[k], L.title));
                for (int j = 0; j < n; j++) {
                    if (j != k) assert_false(overlap(L.cell[k], L.cell[j]));
                    if (j != k) assert_false(overlap(L.label[k], L.label[j]));
                    assert_false(overlap(L.cell[k], L.label[j]));
                }
            }
        }
}

static void test_font_and_text(void **state) {
    (void)state;
    /* a few glyphs dot by dot */
    static const char *const one[SHEET_GLYPH_H] = {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."};
    for (int r = 0; r < SHEET_GLYPH_H; r++)
        for (int c = 0; c < SHEET_GLYPH_W; c++) {
            assert_int_equal(sheet_glyph_dot('1', c, r), one[r][c] == '#');
            assert_false(sheet_glyph_dot(' ', c, r));
            assert_int_equal(sheet_glyph_dot('a', c, r), sheet_glyph_dot('A', c, r));
        }
    assert_false(sheet_glyph_dot('1', -1, 0));
    assert_false(sheet_glyph_dot('1', 0, SHEET_GLYPH_H));
    /* every glyph a distinct picture */
    const char *set = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.,-+:;=()/%^_<>#*'";
    for (const char *p = set; *p; p++)
        for (const char *q = p + 1; *q; q++) {
            bool same = true;
            for (int r = 0; r < SHEET_GLYPH_H && same; r++)
                for (int c = 0; c < SHEET_GLYPH_W && same; c++)
                    same = sheet_glyph_dot(*p, c, r) == sheet_glyph_dot(*q, c, r);
            assert_false(same);
        }
    assert_int_equal(sheet_text_width("", 2), 0);
    assert_int_equal(sheet_text_width("AB", 1), 11);
    assert_int_equal(sheet_text_width("AB", 3), 33);

    /* text is drawn where asked and clipped at the edges (ASan checks the rest) */
    sheet_canvas c;
    const uint8_t bg[3] = {0, 0, 0}, ink[3] = {255, 255, 255};
    assert_int_equal(sheet_canvas_init(&c, 40, 20, bg), ILLUM_OK);
    sheet_text(&c, 2, 3, 1, "1", ink);
    assert_int_equal(c.rgb[3 * (3 * 40 + 4)], 255);      /* top of the 1: dot (2, 0) */
    assert_int_equal(c.rgb[3 * (3 * 40 + 2)], 0);
    sheet_text(&c, -5, -3, 2, "WWW", ink);
    sheet_text(&c, 35, 15, 3, "888", ink);
    sheet_fill(&c, (sheet_rect){-10, -10, 100, 5}, ink); /* wholly above: nothing */
    assert_int_equal(c.rgb[0], 0);
    sheet_fill(&c, (sheet_rect){-10, -10, 100, 11}, ink); /* row 0 only */
    assert_int_equal(c.rgb[0], 255);
    sheet_canvas_free(&c);
}

static void test_colours(void **state) {
    (void)state;
    /* every sRGB code survives the trip through linear float and the PNG encoder */
    for (int k = 0; k < 256; k++)
        assert_int_equal(image_linear_to_srgb8((float)sheet_srgb8_to_linear((uint8_t)k)), k);
    /* the ramp grows in lightness, its ends are the anchors */
    double prev = -1.0;
    for (int i = 0; i <= 100; i++) {
        uint8_t rgb[3];
        sheet_ramp(i / 100.0, rgb);
        double y = 0.2126 * sheet_srgb8_to_linear(rgb[0]) + 0.7152 * sheet_srgb8_to_linear(rgb[1]) +
                   0.0722 * sheet_srgb8_to_linear(rgb[2]);
        assert_true(y >= prev);
        prev = y;
    }
    sheet_scale s;
    sheet_scale_for(0.3, 12, &s);
    assert_int_equal(s.hi, -1); /* 2^-1 = 0.5 >= 0.3 */
    assert_int_equal(s.lo, -13);
    sheet_scale_for(0.25, 12, &s);
    assert_int_equal(s.hi, -2);
    sheet_scale_for(0.0, 12, &s);
    assert_true(s.lo < s.hi);
    uint8_t a[3], b[3], top[3], bottom[3];
    sheet_ramp(1.0, top);
    sheet_ramp(0.0, bottom);
    sheet_scale_for(1.0, 10, &s);
    sheet_error_colour(1.0f, &s, a);
    assert_memory_equal(a, top, 3);
    sheet_error_colour(1e30f, &s, a);
    assert_memory_equal(a, top, 3);
    sheet_error_colour(INFINITY, &s, a);
    assert_memory_equal(a, top, 3);
    sheet_error_colour(0.0f, &s, a);
    assert_memory_equal(a, bottom, 3);
    sheet_error_colour(0x1p-10f, &s, b);
    assert_memory_equal(b, bottom, 3);
    sheet_error_colour(SHEET_ERR_MISMATCH, &s, a);
    assert_memory_equal(a, SHEET_MISMATCH, 3);
    sheet_error_colour(SHEET_ERR_EMPTY, &s, a);
    assert_memory_equal(a, SHEET_EMPTY, 3);
    assert_memory_not_equal(SHEET_MISMATCH, top, 3);
    assert_memory_not_equal(SHEET_EMPTY, bottom, 3);
}

/* ---- illum modes ---------------------------------------------------------- */

static bool png_size(const char *path, unsigned *w, unsigned *h) {
    unsigned char b[24];
    FILE *f = fopen(path, "rb");
    if (!f) return false;
    size_t n = fread(b, 1, sizeof b, f);
    fclose(f);
    if (n != sizeof b || memcmp(b, "\x89PNG\r\n\x1a\n", 8) || memcmp(b + 12, "IHDR", 4)) return false;
    *w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
    *h = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
    return true;
}

static void test_cli_modes(void **state) {
    (void)state;
    char prog[1024], dir[64] = "/tmp/illum-modes-XXXXXX", cmd[2048], path[512];
    support_program(prog); /* skipped (or failed, ILLUM_REQUIRE_EXT=1) without it */
    assert_non_null(mkdtemp(dir));
    snprintf(cmd, sizeof cmd, "%s modes spheres-6 --size 96x54 --threads 2 --out %s/sheet >%s/out.txt 2>&1",
             prog, dir, dir);
    assert_int_equal(system(cmd), 0);
    sheet_layout L;
    assert_int_equal(sheet_layout_grid(4, 2, 96, 54, 2, 1, &L), ILLUM_OK);
    unsigned w, h;
    snprintf(path, sizeof path, "%s/sheet/modes.png", dir);
    assert_true(png_size(path, &w, &h));
    assert_int_equal(w, L.width);
    assert_int_equal(h, L.height);
    snprintf(path, sizeof path, "%s/sheet/modes.csv", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[1024];
    int rows = 0;
    bool flat = false, phong = false;
    assert_non_null(fgets(line, sizeof line, f));
    assert_int_equal(strncmp(line, "scene,mode,reference,", 21), 0);
    while (fgets(line, sizeof line, f)) {
        rows++;
        flat |= strstr(line, "spheres-6,flat,analytic,96,54,") == line;
        phong |= strstr(line, "spheres-6,phong,analytic,96,54,") == line;
    }
    fclose(f);
    assert_int_equal(rows, 4); /* three modes and the reference path against the analytic */
    assert_true(flat && phong);
    static const char *const exr[] = {"flat", "gouraud", "phong", "reference"};
    for (int k = 0; k < 4; k++) {
        snprintf(path, sizeof path, "%s/sheet/%s.exr", dir, exr[k]);
        assert_int_equal(access(path, F_OK), 0);
    }
    /* a scene that is not made of spheres: the reference path, three rows */
    snprintf(cmd, sizeof cmd, "%s modes overdraw-2 --size 64x36 --out %s/od >%s/out.txt 2>&1", prog, dir, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(path, sizeof path, "%s/od/modes.csv", dir);
    f = fopen(path, "r");
    assert_non_null(f);
    rows = 0;
    while (fgets(line, sizeof line, f)) rows += strstr(line, ",reference-path,") != NULL;
    fclose(f);
    assert_int_equal(rows, 3);
    /* errors: no --out, a bad size; nothing written */
    snprintf(cmd, sizeof cmd, "%s modes spheres-4 >/dev/null 2>&1", prog);
    int st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
    snprintf(cmd, sizeof cmd, "%s modes spheres-4 --size 8x8 --out %s/bad >/dev/null 2>&1", prog, dir);
    st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
    snprintf(path, sizeof path, "%s/bad", dir);
    assert_int_not_equal(access(path, F_OK), 0);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_layout_errors),
        cmocka_unit_test(test_layout_grid),
        cmocka_unit_test(test_font_and_text),
        cmocka_unit_test(test_colours),
        cmocka_unit_test(test_cli_modes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
