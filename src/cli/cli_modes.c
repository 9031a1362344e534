/*
 * cli_modes — `illum modes SCENE --out DIR`: flat, Gouraud and Phong
 * rendered side by side with the reference, and under each its error
 * against the reference as a heatmap on one shared scale, as one contact
 * sheet (DIR/modes.png), the figures as DIR/modes.csv and each image as
 * DIR/<column>.exr.
 *
 * The reference is the analytic spheres (analytic.h) when every mesh of
 * the scene is a sphere, else the double-precision reference path in Phong
 * mode. With the analytic reference, the fourth heatmap is the error of
 * the Phong reference path of the same triangles against it: what the
 * tessellation alone gives away.
 */
#include "tools/analytic.h"
#include "cli.h"
#include "cli_commands.h"
#include "tools/compare.h"
#include "image.h"
#include "tools/sheet.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const char USAGE[] =
    "usage: illum modes [SCENE] --out DIR [options]\n"
    "\n"
    "Renders flat, Gouraud and Phong and the reference (the analytic spheres\n"
    "when the scene is made of spheres, else the double-precision Phong\n"
    "reference path) and writes DIR/modes.png (the contact sheet: images,\n"
    "error heatmaps on one log2 scale, labels, legend), DIR/modes.csv and\n"
    "DIR/{flat,gouraud,phong,reference}.exr. SCENE as for illum render\n"
    "(default spheres-64).\n"
    "\n"
    "  --out DIR                   output folder (created when missing)\n"
    "  --size WxH                  size of each image (default 640x360)\n"
    "  --spec phong|blinn          specular model (default phong)\n"
    "  --precision exact|half|fast lighting kernel accuracy class (default half)\n"
    "  --threads N                 worker threads, 1..32\n"
    "  --exposure EV               exposure of the pictures in the sheet (default 0)\n"
    "  --compression none|rle|zips|zip|piz\n"
    "                              compression of the EXR files (default zip)\n"
    "  -h, --help                  this text\n";

enum { COL_FLAT, COL_GOURAUD, COL_PHONG, COL_REF, COLS };

static int bad(const char *what, const char *value) {
    fprintf(stderr, "illum: error: %s%s%s (illum modes --help)\n", what, value ? ": " : "",
            value ? value : "");
    return 2;
}


/* One frame of the rasteriser, copied out of the renderer (owned). */
static illum_result render_copy(const illum_scene *scene, illum_renderer_desc desc,
                                illum_image *out, double *ms) {
    illum_renderer *r = NULL;
    illum_result res = illum_renderer_create(&desc, &r);
    double t0 = cli_now_ms();
    if (res == ILLUM_OK) res = illum_render(r, scene);
    *ms = cli_now_ms() - t0;
    if (res == ILLUM_OK) {
        illum_image img;
        illum_renderer_image(r, &img);
        size_t n = (size_t)img.width * (size_t)img.height * 4;
        float *copy = malloc(n * sizeof(float));
        if (copy) {
            memcpy(copy, img.rgba, n * sizeof(float));
            *out = (illum_image){.width = img.width, .height = img.height, .rgba = copy};
        } else {
            res = ILLUM_OUT_OF_MEMORY;
        }
    }
    illum_renderer_destroy(r);
    return res;
}

static void csv_number(char *buf, size_t size, double v) {
    if (v == INFINITY) snprintf(buf, size, "inf");
    else snprintf(buf, size, "%.9g", v);
}

static illum_result write_csv(const char *path, const char *scene, const char *ref_name,
                              const char *const *names, const double *ms,
                              const compare_result *res, int count, const illum_logger *log) {
    image_file f;
    illum_result r = image_file_create(path, log, &f);
    if (r != ILLUM_OK) return r;
    char line[1024];
    int n = snprintf(line, sizeof line,
                     "scene,mode,reference,width,height,ms,max,rms,psnr,max_y,rms_y,psnr_y,"
                     "max_both,rms_both,coverage_mismatch,covered\n");
    bool ok = image_file_write(&f, line, (size_t)n);
    for (int k = 0; k < count && ok; k++) {
        const compare_result *c = &res[k];
        char v[8][32];
        csv_number(v[0], 32, c->rgb.max), csv_number(v[1], 32, c->rgb.rms);
        csv_number(v[2], 32, c->rgb.psnr), csv_number(v[3], 32, c->channel[COMPARE_Y].max);
        csv_number(v[4], 32, c->channel[COMPARE_Y].rms), csv_number(v[5], 32, c->channel[COMPARE_Y].psnr);
        csv_number(v[6], 32, c->rgb_both.max), csv_number(v[7], 32, c->rgb_both.rms);
        n = snprintf(line, sizeof line, "%s,%s,%s,%d,%d,%.3f,%s,%s,%s,%s,%s,%s,%s,%s,%llu,%llu\n",
                     scene, names[k], ref_name, c->width, c->height, ms[k], v[0], v[1], v[2], v[3],
                     v[4], v[5], v[6], v[7], (unsigned long long)c->mismatch,
                     (unsigned long long)c->covered);
        ok = n > 0 && (size_t)n < sizeof line && image_file_write(&f, line, (size_t)n);
    }
    if (!ok) {
        image_log_write_error(log, path, f.error, NULL);
        image_file_discard(&f);
        return ILLUM_IO_ERROR;
    }
    return image_file_commit(&f, log);
}

int cli_modes(int argc, char **argv) {
    const char *name = NULL, *dir = NULL;
    illum_renderer_desc desc = {.width = 640, .height = 360};
    float ev = 0.0f;
    illum_compression compression = ILLUM_COMPRESSION_DEFAULT;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int k;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(USAGE, stdout);
            return 0;
        }
        if (a[0] != '-') {
            if (name) return bad("more than one scene given", a);
            name = a;
            continue;
        }
        if (!v) return bad("missing value for", a);
        i++;
        if (!strcmp(a, "--out")) dir = v;
        else if (!strcmp(a, "--spec") && (k = illum_specular_parse(v)) != ILLUM_SPECULAR_DEFAULT &&
                 k != ILLUM_SPECULAR_COUNT)
            desc.specular = (illum_specular)k;
        else if (!strcmp(a, "--precision") && (k = illum_precision_parse(v)) != ILLUM_PRECISION_DEFAULT &&
                 k != ILLUM_PRECISION_COUNT)
            desc.precision = (illum_precision)k;
        else if (!strcmp(a, "--compression")) {
            compression = illum_compression_parse(v);
            if (compression == ILLUM_COMPRESSION_COUNT)
                return bad("--compression takes none, rle, zips, zip or piz", v);
        } else if (!strcmp(a, "--threads")) {
            char *end;
            long n = strtol(v, &end, 10);
            if (*end || n < 1 || n > 32) return bad("--threads takes 1 to 32", v);
            desc.threads = (int)n;
        } else if (!strcmp(a, "--exposure")) {
            char *end;
            double e = strtod(v, &end);
            if (end == v || *end || !(e >= -1000.0 && e <= 1000.0))
                return bad("--exposure takes a number of stops (|EV| <= 1000)", v);
            ev = (float)e;
        } else if (!strcmp(a, "--size")) {
            char *x = strchr(v, 'x'), *end;
            long w = x ? strtol(v, &end, 10) : 0;
            bool ok = x && end == x;
            long h = ok ? strtol(x + 1, &end, 10) : 0;
            if (!ok || *end || w < 16 || h < 16 || w > 4096 || h > 4096)
                return bad("--size takes WxH, each 16 to 4096", v);
            desc.width = (int)w, desc.height = (int)h;
        } else return bad("unknown option or bad value", a);
    }
    if (!dir) return bad("--out DIR is required", NULL);
    if (!name) name = "spheres-64";
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "illum: error: %s: cannot create the folder (%s)\n", dir, strerror(errno));
        return 1;
    }
    illum_scene *scene = cli_load_scene(name, 0, 0, true, false);
    if (!scene) return 1;

    cli_log_state state = {0};
    illum_logger log = cli_logger(&state);
    desc.logger = log;
    /* the three modes (illum_shading_name), then the reference */
    const char *const col_names[COLS] = {illum_shading_name(ILLUM_SHADING_FLAT),
                                         illum_shading_name(ILLUM_SHADING_GOURAUD),
                                         illum_shading_name(ILLUM_SHADING_PHONG), "reference"};
    static const char *const titles[COLS] = {"FLAT", "GOURAUD", "PHONG", "REFERENCE"};
    illum_image img[COLS + 1] = {{0}}; /* + the Phong reference path, with the analytic one */
    double ms[COLS + 1] = {0};
    illum_result res = ILLUM_OK;
    for (int m = 0; m < 3 && res == ILLUM_OK; m++) {
        illum_renderer_desc d = desc;
        d.shading = (illum_shading)(ILLUM_SHADING_FLAT + m);
        res = render_copy(scene, d, &img[m], &ms[m]);
    }
    /* the reference: analytic when the scene is made of spheres */
    analytic_sphere *sp = NULL;
    size_t nsp = 0;
    bool analytic = res == ILLUM_OK && analytic_find_spheres(scene, NULL, &sp, &nsp) == ILLUM_OK;
    free(sp);
    illum_renderer_desc rd = desc;
    rd.shading = ILLUM_SHADING_PHONG, rd.reference = true;
    if (res == ILLUM_OK && analytic) {
        analytic_desc ad = {.width = desc.width, .height = desc.height, .specular = desc.specular,
                            .logger = log};
        double t0 = cli_now_ms();
        res = analytic_render(scene, &ad, &img[COL_REF]);
        ms[COL_REF] = cli_now_ms() - t0;
        if (res == ILLUM_OK) res = render_copy(scene, rd, &img[COLS], &ms[COLS]);
    } else if (res == ILLUM_OK) {
        res = render_copy(scene, rd, &img[COL_REF], &ms[COL_REF]);
    }
    if (res != ILLUM_OK) {
        if (!state.errors) fprintf(stderr, "illum: error: %s: render failed (%s)\n", name, illum_result_str(res));
        for (int k = 0; k <= COLS; k++) illum_image_release(&img[k]);
        illum_scene_destroy(scene);
        return 1;
    }
    const char *ref_name = analytic ? "analytic" : "reference-path";

    /* errors against the reference; the fourth: reference path vs analytic */
    int ncmp = analytic ? COLS : 3;
    compare_result cmp[COLS];
    const illum_image *test_img[COLS] = {&img[0], &img[1], &img[2], &img[COLS]};
    double top = 0.0;
    for (int k = 0; k < ncmp; k++) {
        compare_images(&img[COL_REF], test_img[k], &cmp[k]);
        if (cmp[k].rgb_both.max > top) top = cmp[k].rgb_both.max;
    }
    sheet_scale scale;
    sheet_scale_for(top, 16, &scale); /* 16 stops: Gouraud's missed highlights and Phong's float noise on one scale */

    int w = desc.width, h = desc.height, ts = 4 * w >= 1920 ? 2 : 1;
    sheet_layout L;
    sheet_canvas c = {0};
    static const uint8_t bg[3] = {24, 24, 24}, ink[3] = {235, 235, 235}, dim[3] = {160, 160, 160};
    res = sheet_layout_grid(COLS, 2, w, h, 2, ts, &L);
    if (res == ILLUM_OK) res = sheet_canvas_init(&c, L.width, L.height, bg);
    float *map = res == ILLUM_OK ? malloc(sizeof(float) * (size_t)w * (size_t)h) : NULL;
    if (res == ILLUM_OK && !map) res = ILLUM_OUT_OF_MEMORY;
    char buf[256], path[4096];
    if (res == ILLUM_OK) {
        illum_renderer_desc dd = desc;
        illum_renderer_desc_defaults(&dd);
        snprintf(buf, sizeof buf, "ILLUM MODES  %s  %dx%d  spec %s  precision %s  threads %d  "
                 "reference: %s", name, w, h, illum_specular_name(dd.specular),
                 illum_precision_name(dd.precision), dd.threads,
                 analytic ? "analytic spheres (ray-cast, double)" : "reference path (Phong, double)");
        sheet_text(&c, L.title.x, L.title.y, ts, buf, ink);
        for (int k = 0; k < COLS; k++) {
            sheet_text(&c, L.label[k].x, L.label[k].y, ts, titles[k], ink);
            if (k < 3) snprintf(buf, sizeof buf, "%.1f ms", ms[k]);
            else snprintf(buf, sizeof buf, analytic ? "exact spheres, %.0f ms" : "phong, double, %.0f ms", ms[k]);
            sheet_text(&c, L.label[k].x, L.label[k].y + SHEET_LINE * ts, ts, buf, dim);
            sheet_blit_image(&c, L.cell[k].x, L.cell[k].y, &img[k], ev);
            const sheet_rect *lab = &L.label[COLS + k], *cell = &L.cell[COLS + k];
            if (k < ncmp) {
                snprintf(buf, sizeof buf, k < 3 ? "%s VS REFERENCE" : "TESSELLATION: PHONG REF. PATH VS ANALYTIC",
                         titles[k]);
                sheet_text(&c, lab->x, lab->y, ts, buf, ink);
                snprintf(buf, sizeof buf, "max %.3g  rms %.3g  psnr %.1f dB  mismatch %llu px",
                         cmp[k].rgb.max, cmp[k].rgb.rms, cmp[k].rgb.psnr,
                         (unsigned long long)cmp[k].mismatch);
                sheet_text(&c, lab->x, lab->y + SHEET_LINE * ts, ts, buf, dim);
                compare_error_map(&img[COL_REF], test_img[k], map);
                sheet_blit_errors(&c, cell->x, cell->y, w, h, map, &scale);
            } else {
                sheet_text(&c, lab->x, lab->y, ts, "(the reference itself)", dim);
            }
        }
        sheet_legend(&c, L.legend, &scale, ts);
        snprintf(path, sizeof path, "%s/modes.png", dir);
        res = sheet_write_png(&c, path, &log);
    }
    if (res == ILLUM_OK) {
        const char *names[COLS] = {col_names[0], col_names[1], col_names[2], "phong-reference-path"};
        snprintf(path, sizeof path, "%s/modes.csv", dir);
        res = write_csv(path, name, ref_name, names, ms, cmp, ncmp, &log);
    }
    for (int k = 0; k < COLS && res == ILLUM_OK; k++) {
        snprintf(path, sizeof path, "%s/%s.exr", dir, col_names[k]);
        res = illum_image_write_exr(&img[k], path,
                                    &(illum_output_options){.logger = log, .compression = compression});
    }
    if (res != ILLUM_OK) {
        if (!state.errors) fprintf(stderr, "illum: error: %s: cannot write the contact sheet (%s)\n", dir, illum_result_str(res));
    } else {
        printf("%s/modes.png, %s/modes.csv: %s, reference %s\n", dir, dir, name, ref_name);
        for (int k = 0; k < ncmp; k++)
            printf("  %-22s max %.4g  rms %.4g  psnr %.2f dB  coverage mismatch %llu  (%.1f ms)\n",
                   k < 3 ? col_names[k] : "phong reference path", cmp[k].rgb.max, cmp[k].rgb.rms,
                   cmp[k].rgb.psnr, (unsigned long long)cmp[k].mismatch, ms[k]);
    }
    free(map);
    sheet_canvas_free(&c);
    for (int k = 0; k <= COLS; k++) illum_image_release(&img[k]);
    illum_scene_destroy(scene);
    return res == ILLUM_OK ? 0 : 1;
}
