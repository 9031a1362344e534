/*
 * cli_compare — `illum compare A.exr B.exr`: the image error of B against
 * A (compare.h) as a table or one JSON object, an optional heatmap PNG,
 * and an exit status for scripts: 0 within the tolerance (or none given),
 * 1 when the maximum RGB error exceeds it, 2 for a usage error or a file
 * that cannot be read or written (as cmp and diff do).
 */
#include "cli.h"
#include "cli_commands.h"
#include "tools/compare.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char USAGE[] =
    "usage: illum compare A.exr B.exr [options]\n"
    "\n"
    "Maximum and RMS absolute error and PSNR (peak 1) of B against A, per\n"
    "channel, for luminance and for RGB together, over the pixels covered\n"
    "(A > 0) in either image; the pixels covered in one image only are\n"
    "counted as coverage mismatches.\n"
    "\n"
    "  --heatmap OUT.png   colour map of the error (log2 scale) with its legend\n"
    "  --tolerance T       exit status 1 when the maximum RGB error exceeds T\n"
    "  --json              one JSON object instead of the table\n"
    "  --list N            also the N pixels of largest error (0..1000): position,\n"
    "                      both RGBA values; with --tolerance, the count above it\n"
    "  -h, --help          this text\n"
    "\n"
    "Exit status: 0 within the tolerance, 1 beyond it, 2 usage or file errors.\n";

static int bad(const char *what, const char *value) {
    fprintf(stderr, "illum: error: %s%s%s (illum compare --help)\n", what, value ? ": " : "",
            value ? value : "");
    return 2;
}

static void json_string(const char *s) {
    putchar('"');
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\') printf("\\%c", ch);
        else if (ch < 0x20) printf("\\u%04x", ch);
        else putchar(ch);
    }
    putchar('"');
}

/* JSON has no infinity: +inf is written as null. */
static void json_number(double v) {
    if (isfinite(v)) printf("%.9g", v);
    else printf("null");
}

static void json_stats(const char *name, const compare_stats *s) {
    printf("\"%s\":{\"max\":", name);
    json_number(s->max);
    printf(",\"rms\":");
    json_number(s->rms);
    printf(",\"psnr\":");
    json_number(s->psnr);
    printf("}");
}

typedef struct worst_list {
    compare_pixel *px;
    size_t n;
    uint64_t above, above_mismatch;
} worst_list;

static void print_json(const char *pa, const char *pb, const compare_result *r, double tol,
                       bool has_tol, bool pass, const worst_list *wl) {
    printf("{\"a\":");
    json_string(pa);
    printf(",\"b\":");
    json_string(pb);
    printf(",\"width\":%d,\"height\":%d,\"max\":", r->width, r->height);
    json_number(r->rgb.max);
    printf(",\"rms\":");
    json_number(r->rgb.rms);
    printf(",\"psnr\":");
    json_number(r->rgb.psnr);
    printf(",\"coverage_mismatch\":%llu,\"covered\":%llu,\"covered_a\":%llu,\"covered_b\":%llu,"
           "\"both\":%llu,\"max_both\":",
           (unsigned long long)r->mismatch, (unsigned long long)r->covered,
           (unsigned long long)r->covered_a, (unsigned long long)r->covered_b,
           (unsigned long long)r->both);
    json_number(r->rgb_both.max);
    printf(",\"rms_both\":");
    json_number(r->rgb_both.rms);
    printf(",\"psnr_both\":");
    json_number(r->rgb_both.psnr);
    printf(",\"max_at\":[%d,%d],\"channels\":{", r->max_x, r->max_y);
    static const char *const names[COMPARE_CHANNELS] = {"R", "G", "B", "Y"};
    for (int c = 0; c < COMPARE_CHANNELS; c++) {
        if (c) putchar(',');
        json_stats(names[c], &r->channel[c]);
    }
    printf("},\"tolerance\":");
    if (has_tol) json_number(tol);
    else printf("null");
    printf(",\"pass\":%s", pass ? "true" : "false");
    if (has_tol)
        printf(",\"over_tolerance\":%llu,\"over_tolerance_mismatch\":%llu",
               (unsigned long long)wl->above, (unsigned long long)wl->above_mismatch);
    if (wl->px) {
        printf(",\"worst\":[");
        for (size_t k = 0; k < wl->n; k++) {
            const compare_pixel *p = &wl->px[k];
            printf("%s{\"x\":%d,\"y\":%d,\"error\":", k ? "," : "", p->x, p->y);
            json_number(p->error);
            for (int s = 0; s < 2; s++) {
                printf(",\"%c\":[", s ? 'b' : 'a');
                for (int c = 0; c < 4; c++) {
                    if (c) putchar(',');
                    json_number(s ? p->b[c] : p->a[c]);
                }
                putchar(']');
            }
            putchar('}');
        }
        putchar(']');
    }
    printf("}\n");
}

static void print_table(const char *pa, const char *pb, const compare_result *r) {
    printf("%s vs %s: %dx%d, covered %llu (A %llu, B %llu, both %llu), coverage mismatch %llu\n",
           pa, pb, r->width, r->height, (unsigned long long)r->covered,
           (unsigned long long)r->covered_a, (unsigned long long)r->covered_b,
           (unsigned long long)r->both, (unsigned long long)r->mismatch);
    printf("  %-10s %12s %12s %10s\n", "", "max", "rms", "psnr dB");
    static const char *const names[COMPARE_CHANNELS] = {"R", "G", "B", "Y (lum.)"};
    for (int c = 0; c < COMPARE_CHANNELS; c++)
        printf("  %-10s %12.6g %12.6g %10.2f\n", names[c], r->channel[c].max, r->channel[c].rms,
               r->channel[c].psnr);
    printf("  %-10s %12.6g %12.6g %10.2f   max at (%d, %d)\n", "RGB", r->rgb.max, r->rgb.rms,
           r->rgb.psnr, r->max_x, r->max_y);
    printf("  %-10s %12.6g %12.6g %10.2f\n", "RGB, both", r->rgb_both.max, r->rgb_both.rms,
           r->rgb_both.psnr);
}

int cli_compare(int argc, char **argv) {
    const char *paths[2] = {NULL, NULL}, *heatmap = NULL;
    double tol = 0.0;
    bool has_tol = false, json = false;
    long list = -1;
    int npaths = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(USAGE, stdout);
            return 0;
        } else if (!strcmp(a, "--json")) {
            json = true;
        } else if (!strcmp(a, "--heatmap")) {
            if (!v) return bad("missing value for", a);
            if (!cli_ends_with(v, ".png")) return bad("--heatmap must name a .png file", v);
            heatmap = v, i++;
        } else if (!strcmp(a, "--list")) {
            if (!v) return bad("missing value for", a);
            char *end;
            errno = 0;
            list = strtol(v, &end, 10);
            if (errno || end == v || *end || list < 0 || list > 1000)
                return bad("--list takes 0 to 1000", v);
            i++;
        } else if (!strcmp(a, "--tolerance")) {
            if (!v) return bad("missing value for", a);
            char *end;
            errno = 0;
            tol = strtod(v, &end);
            if (errno || end == v || *end || !(tol >= 0.0) || isinf(tol))
                return bad("--tolerance takes a finite number >= 0", v);
            has_tol = true, i++;
        } else if (a[0] == '-' && a[1]) {
            return bad("unknown option", a);
        } else if (npaths < 2) {
            paths[npaths++] = a;
        } else {
            return bad("more than two images given", a);
        }
    }
    if (npaths != 2) return bad("two EXR images are needed", NULL);

    cli_log_state state = {0};
    illum_logger log = cli_logger(&state);
    illum_image img[2] = {{0}, {0}};
    for (int k = 0; k < 2; k++) {
        illum_result r = illum_image_read_exr(paths[k], &log, &img[k]);
        if (r != ILLUM_OK) {
            if (!state.errors)
                fprintf(stderr, "illum: error: %s: cannot read (%s)\n", paths[k], illum_result_str(r));
            illum_image_release(&img[0]);
            return 2;
        }
    }
    int status = 0;
    compare_result res;
    if (img[0].width != img[1].width || img[0].height != img[1].height) {
        fprintf(stderr, "illum: error: %s: %dx%d, but %s is %dx%d\n", paths[1], img[1].width,
                img[1].height, paths[0], img[0].width, img[0].height);
        status = 2;
    } else {
        compare_images(&img[0], &img[1], &res);
        bool pass = !has_tol || res.rgb.max <= tol;
        if (heatmap) {
            illum_result r = compare_write_heatmap(&img[0], &img[1], &res, heatmap, &log);
            if (r != ILLUM_OK) {
                if (!state.errors)
                    fprintf(stderr, "illum: error: %s: cannot write (%s)\n", heatmap, illum_result_str(r));
                status = 2;
            }
        }
        worst_list wl = {0};
        if (status == 0 && (list >= 0 || has_tol)) {
            wl.px = list > 0 ? calloc((size_t)list, sizeof *wl.px) : NULL;
            if (list > 0 && !wl.px) {
                fprintf(stderr, "illum: error: %s: out of memory\n", paths[1]);
                status = 2;
            } else {
                wl.n = compare_worst(&img[0], &img[1], wl.px ? (size_t)list : 0, has_tol ? tol : INFINITY,
                                     wl.px, &wl.above, &wl.above_mismatch);
            }
        }
        if (status == 0) {
            if (json) print_json(paths[0], paths[1], &res, tol, has_tol, pass, &wl);
            else {
                print_table(paths[0], paths[1], &res);
                if (has_tol)
                    printf("  tolerance %g: %s, %llu pixels above it (%llu of them coverage mismatches)\n",
                           tol, pass ? "within" : "EXCEEDED", (unsigned long long)wl.above,
                           (unsigned long long)wl.above_mismatch);
                for (size_t k = 0; k < wl.n; k++)
                    printf("  (%4d, %4d) error %.6g  A (%.6g, %.6g, %.6g, %g)  B (%.6g, %.6g, %.6g, %g)\n",
                           wl.px[k].x, wl.px[k].y, wl.px[k].error, wl.px[k].a[0], wl.px[k].a[1],
                           wl.px[k].a[2], wl.px[k].a[3], wl.px[k].b[0], wl.px[k].b[1], wl.px[k].b[2],
                           wl.px[k].b[3]);
            }
            status = pass ? 0 : 1;
        }
        free(wl.px);
    }
    illum_image_release(&img[0]);
    illum_image_release(&img[1]);
    return status;
}
