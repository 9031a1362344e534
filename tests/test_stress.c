/*
 * stress — generated adversarial scenes, each checked against the
 * invariants of issue 7 and SHADING.md §6–§8:
 *
 *   every frame: no NaN in any pixel, A ∈ {0, 1}, RGB = 0 and Z = +inf
 *   where nothing is drawn, Z finite where something is, the covered count
 *   equal to the renderer's own; Inf only where the double reference
 *   overflows the format (float32, or half for the EXR default);
 *   coverage: the records of a frame rasterised one by one (as
 *   test_raster.c counts them) write every pixel as often as an exact
 *   top-left-rule reference says, a watertight mesh once (twice
 *   double-sided), never a crack; depth: the nearer surface wins, equal
 *   depths keep the first drawn, the same bits for 1 and 2 threads.
 *
 * Counts: ILLUM_STRESS_TRANSFORMS (closed mesh under random transforms)
 * and ILLUM_STRESS_SCALE (a factor on every other random family) from the
 * environment; the defaults keep `make check` well under a minute and the
 * ASan build lighter still. ILLUM_STRESS_BIG=1 (make stress) adds the
 * 16384 × 16384 frame and the 50-million-triangle mesh, with peak memory.
 * Each case prints one line: its name, how many cases, how long.
 */
#include "fb.h"
#include "image.h"
#include "light.h"
#include "pool.h"
#include "raster.h"
#include "render.h"
#include "scene.h"
#include "support.h"

#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include <cmocka.h>

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif
#ifndef UNDER_ASAN
#define UNDER_ASAN 0
#endif

static const double PI = 3.14159265358979323846;

/* ---- Counts and reporting ------------------------------------------------ */

static int n_transforms; /* closed mesh under random transforms */
static double scale;     /* factor on the other random families */
static bool big;         /* the make-stress-only sizes */

static double env_num(const char *name, double def) {
    const char *e = getenv(name);
    if (!e || !*e) return def;
    char *end;
    double v = strtod(e, &end);
    return *end || !(v >= 0) ? def : v;
}

static int family(int n) {
    int k = (int)(n * scale + 0.5);
    return k < 1 ? 1 : k;
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static void report(const char *name, long cases, double t0) {
    printf("stress: %-28s %8ld cases %9.0f ms\n", name, cases, now_ms() - t0);
    fflush(stdout);
}

/* ---- Scenes ---------------------------------------------------------------- */

static const illum_material MAT = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.6f, 0.5f, 0.4f},
                                   .ks = {0.3f, 0.3f, 0.3f}, .shininess = 20};

static illum_scene *scene_new(void) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    return s;
}

static uint32_t add_mat(illum_scene *s, const illum_material *m) {
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, m, &mi), ILLUM_OK);
    return mi;
}

static void add_mesh(illum_scene *s, const float *pos, const float *nrm, uint32_t nv,
                     const uint32_t *idx, uint32_t ni, uint32_t mat, const float *xf) {
    illum_mesh m = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = nv,
                    .index_count = ni, .material = mat};
    if (xf) memcpy(m.transform, xf, sizeof m.transform);
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
}

/* An orthographic camera for which view (X, Y) lands at image
 * (X + w/2, h/2 − Y): one view unit a pixel; geometry at z = −1. */
static void camera_pixels(illum_scene *s, int w, int h) {
    (void)w; /* xmag = ymag · aspect, the image's: w / 2 */
    illum_camera cam = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = (float)h / 2.0f,
                        .znear = 0.5f, .zfar = 2.0f};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1},
                                          NULL, &cam), ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
}

static void camera_persp(illum_scene *s, const float eye[3], const float target[3], double fov,
                         double near, double far) {
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = (float)fov,
                        .znear = (float)near, .zfar = (float)far};
    assert_int_equal(illum_camera_look_at(eye, target, NULL, &cam), ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
}

static void add_dir_light(illum_scene *s, const float travel[3], float intensity) {
    illum_light l = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1.0f, 0.9f, 0.8f},
                     .intensity = intensity, .direction = {travel[0], travel[1], travel[2]}};
    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
}

/* A UV sphere of S stacks (support.h) at centre c, radius r; the caller frees. */
typedef struct sphere {
    float *pos, *nrm;
    uint32_t *idx;
    uint32_t nv, ni;
} sphere;

static sphere sphere_make(int S, const double c[3], double r) {
    sphere sp;
    sp.nv = (uint32_t)((S + 1) * (2 * S + 1));
    sp.pos = malloc(sp.nv * 3 * sizeof(float));
    sp.nrm = malloc(sp.nv * 3 * sizeof(float));
    sp.idx = malloc((size_t)12 * S * S * sizeof(uint32_t));
    assert_non_null(sp.pos), assert_non_null(sp.nrm), assert_non_null(sp.idx);
    sp.ni = support_uv_sphere(S, c, r, sp.pos, sp.nrm, sp.idx);
    return sp;
}

static void sphere_free(sphere *sp) {
    free(sp->pos), free(sp->nrm), free(sp->idx);
}

/* ---- Frames and their invariants --------------------------------------------- */

static illum_renderer *render(const illum_scene *s, const illum_renderer_desc *d) {
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(d, &r), ILLUM_OK);
    assert_int_equal(render_keep_ids(r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    return r;
}

/* The invariants every frame keeps; inf_ok: RGB may hold +inf (the
 * overflow cases check where). Returns the covered pixel count. */
static long check_frame(const illum_renderer *r, bool inf_ok, const char *what) {
    illum_image im;
    illum_renderer_image(r, &im);
    long covered = 0;
    for (long i = 0; i < (long)im.width * im.height; i++) {
        const float *p = &im.rgba[4 * i];
        if (p[3] != 0.0f && p[3] != 1.0f) fail_msg("%s: pixel %ld has A = %g", what, i, (double)p[3]);
        for (int c = 0; c < 3; c++) {
            if (isnan(p[c])) fail_msg("%s: pixel %ld channel %d is NaN", what, i, c);
            if (isinf(p[c]) && !(inf_ok && p[c] > 0))
                fail_msg("%s: pixel %ld channel %d is %g", what, i, c, (double)p[c]);
            if (p[3] == 0.0f && p[c] != 0.0f)
                fail_msg("%s: empty pixel %ld has colour %g", what, i, (double)p[c]);
        }
        if (im.depth) {
            float z = im.depth[i];
            if (p[3] == 0.0f && !(isinf(z) && z > 0))
                fail_msg("%s: empty pixel %ld has Z %g", what, i, (double)z);
            if (p[3] == 1.0f && !(isfinite(z) && z >= 0.0f))
                fail_msg("%s: covered pixel %ld has Z %g", what, i, (double)z);
        }
        covered += p[3] == 1.0f;
    }
    illum_stats st;
    illum_renderer_stats(r, &st);
    if ((long)st.pixels_covered != covered)
        fail_msg("%s: %ld pixels covered, stats say %llu", what, covered,
                 (unsigned long long)st.pixels_covered);
    return covered;
}

/* Per pixel, how many of the last frame's records write it, each
 * rasterised alone into a scratch framebuffer (as test_raster.c). The
 * frame must have been one flush, so that the records are all of it. */
static void count_writes(const illum_renderer *r, int w, int h, int *count) {
    illum_stats st;
    illum_renderer_stats(r, &st);
    assert_int_equal(st.flushes, 1);
    fb f;
    assert_int_equal(fb_init(&f, w, h, &(fb_layout){.z = false}, NULL), ILLUM_OK);
    fb_clear_rows(&f, 0, h);
    memset(count, 0, sizeof(int) * (size_t)w * (size_t)h);
    for (size_t i = 0; i < render_record_count(r); i++) {
        const tri *t = render_record(r, i);
        raster_tri(t, 0, 0, h, &f);
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                if (f.id[p] == FB_EMPTY) continue;
                if (y < t->row0 || y >= t->row1 || x < t->col0 || x >= t->col1)
                    fail_msg("record %zu wrote pixel (%d, %d) outside its box", i, x, y);
                count[p]++;
                f.id[p] = FB_EMPTY;
                f.depth[p] = 0.0f;
            }
    }
    fb_free(&f, NULL);
}

/* ---- An exact reference for coverage (SHADING.md §6) --------------------------
 * Triangles in fixed-point image coordinates (1/256 pixel, as the renderer
 * snaps them); a point is covered when it is inside, or on an edge that is
 * a top edge (horizontal, interior below) or a left edge (interior to its
 * right). Zero area covers nothing. */

static bool ref_covered(const int64_t X[3], const int64_t Y[3], int64_t px, int64_t py) {
    int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area == 0) return false;
    int o[3] = {0, 1, 2};
    if (area > 0) o[1] = 2, o[2] = 1; /* interior where every edge function is < 0 */
    for (int k = 0; k < 3; k++) {
        int a = o[k], b = o[(k + 1) % 3];
        int64_t dx = X[b] - X[a], dy = Y[b] - Y[a];
        int64_t e = dx * (py - Y[a]) - dy * (px - X[a]);
        bool top_left = dy > 0 || (dy == 0 && dx < 0);
        if (!(e < 0 || (e == 0 && top_left))) return false;
    }
    return true;
}

/* A triangle soup in fixed-point image coordinates. */
typedef struct soup {
    int64_t *x, *y;
    uint32_t *idx;
    uint32_t nv, nt, capv, capt;
} soup;

static uint32_t soup_vertex(soup *s, int64_t x, int64_t y) {
    if (s->nv == s->capv) {
        s->capv = s->capv ? 2 * s->capv : 256;
        s->x = realloc(s->x, s->capv * sizeof(int64_t));
        s->y = realloc(s->y, s->capv * sizeof(int64_t));
        assert_non_null(s->x), assert_non_null(s->y);
    }
    s->x[s->nv] = x, s->y[s->nv] = y;
    return s->nv++;
}

static void soup_tri(soup *s, uint32_t a, uint32_t b, uint32_t c) {
    if (s->nt == s->capt) {
        s->capt = s->capt ? 2 * s->capt : 256;
        s->idx = realloc(s->idx, 3 * s->capt * sizeof(uint32_t));
        assert_non_null(s->idx);
    }
    s->idx[3 * s->nt] = a, s->idx[3 * s->nt + 1] = b, s->idx[3 * s->nt + 2] = c;
    s->nt++;
}

static void soup_free(soup *s) {
    free(s->x), free(s->y), free(s->idx);
    memset(s, 0, sizeof *s);
}

/* Per pixel of a w × h frame, how many of the soup's triangles cover the
 * point (dx, dy) (fixed point) off its centre: each triangle tried over
 * its own box only. */
static void soup_expected(const soup *s, int w, int h, int64_t dx, int64_t dy, int *out) {
    memset(out, 0, sizeof(int) * (size_t)w * (size_t)h);
    for (uint32_t t = 0; t < s->nt; t++) {
        int64_t X[3], Y[3], lo[2] = {INT64_MAX, INT64_MAX}, hi[2] = {INT64_MIN, INT64_MIN};
        for (int k = 0; k < 3; k++) {
            X[k] = s->x[s->idx[3 * t + k]], Y[k] = s->y[s->idx[3 * t + k]];
            lo[0] = X[k] < lo[0] ? X[k] : lo[0], hi[0] = X[k] > hi[0] ? X[k] : hi[0];
            lo[1] = Y[k] < lo[1] ? Y[k] : lo[1], hi[1] = Y[k] > hi[1] ? Y[k] : hi[1];
        }
        int64_t x0 = lo[0] / FIXED_ONE - 1, x1 = hi[0] / FIXED_ONE + 1;
        int64_t y0 = lo[1] / FIXED_ONE - 1, y1 = hi[1] / FIXED_ONE + 1;
        x0 = x0 < 0 ? 0 : x0, y0 = y0 < 0 ? 0 : y0;
        x1 = x1 > w - 1 ? w - 1 : x1, y1 = y1 > h - 1 ? h - 1 : y1;
        for (int64_t y = y0; y <= y1; y++)
            for (int64_t x = x0; x <= x1; x++)
                out[y * w + x] += ref_covered(X, Y, x * FIXED_ONE + FIXED_HALF + dx, y * FIXED_ONE + FIXED_HALF + dy);
    }
}

/* The soup as a double-sided mesh under camera_pixels: positions exact
 * in float (|x| < 2^23 / 256). */
static illum_scene *soup_scene(const soup *sp, int w, int h) {
    illum_scene *s = scene_new();
    illum_material m = MAT;
    m.double_sided = true;
    uint32_t mi = add_mat(s, &m);
    float *pos = malloc(sp->nv * 3 * sizeof(float));
    assert_non_null(pos);
    for (uint32_t v = 0; v < sp->nv; v++) {
        pos[3 * v] = (float)((double)sp->x[v] / FIXED_ONE - w / 2);
        pos[3 * v + 1] = (float)(h / 2 - (double)sp->y[v] / FIXED_ONE);
        pos[3 * v + 2] = -1.0f;
        if (llabs(sp->x[v]) < (1 << 23) && llabs(sp->y[v]) < (1 << 23)) /* else only rounded */
            assert_true((double)pos[3 * v] == (double)sp->x[v] / FIXED_ONE - w / 2);
    }
    add_mesh(s, pos, NULL, sp->nv, sp->idx, 3 * sp->nt, mi, NULL);
    free(pos);
    camera_pixels(s, w, h);
    return s;
}

enum { EXACT = 1, WATERTIGHT = 2 };

/* Renders the soup (flat, the given threads) and compares the per-record
 * write count of every pixel with the reference: EXACT, equal at each
 * pixel centre; otherwise equal wherever the reference is the same at
 * points 0.05 px around the centre (clipped geometry is re-snapped).
 * WATERTIGHT: no pixel written twice. Returns the pixels written. */
static long soup_check(const soup *sp, int w, int h, int threads, int flags, const char *what) {
    illum_scene *s = soup_scene(sp, w, h);
    illum_renderer *r = render(s, &(illum_renderer_desc){.width = w, .height = h, .threads = threads,
                                                         .shading = ILLUM_SHADING_FLAT, .depth = true});
    long covered = check_frame(r, false, what);
    int *count = malloc(sizeof(int) * (size_t)w * h);
    assert_non_null(count);
    count_writes(r, w, h, count);
    long written = 0;
    const int64_t d = (int64_t)(0.05 * FIXED_ONE);
    const int64_t o[5][2] = {{0, 0}, {d, 0}, {-d, 0}, {0, d}, {0, -d}};
    int *exp[5];
    for (int k = 0; k < 5; k++) {
        exp[k] = malloc(sizeof(int) * (size_t)w * h);
        assert_non_null(exp[k]);
        if (k == 0 || !(flags & EXACT)) soup_expected(sp, w, h, o[k][0], o[k][1], exp[k]);
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t p = (size_t)y * w + x;
            int c = count[p], e = exp[0][p];
            for (int k = 1; k < 5 && !(flags & EXACT); k++)
                if (exp[k][p] != exp[0][p]) e = -1; /* not robust: the snapping decides */
            if (e >= 0 && c != e)
                fail_msg("%s: pixel (%d, %d) written %d times, the top-left rule says %d", what, x, y, c, e);
            if ((flags & WATERTIGHT) && c > 1)
                fail_msg("%s: pixel (%d, %d) written %d times", what, x, y, c);
            written += c > 0;
        }
    for (int k = 0; k < 5; k++) free(exp[k]);
    if (written != covered) fail_msg("%s: %ld pixels written, %ld covered", what, written, covered);
    free(count);
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
    return written;
}

/* A random fixed-point coordinate: on the half-pixel lattice (edges and
 * vertices through pixel centres, horizontal and vertical edges), or on
 * the 1/256 lattice. */
static int64_t rand_coord(uint64_t *rng, double lo, double hi) {
    double u = lo + (hi - lo) * support_rand(rng);
    double q = support_rand(rng) < 0.6 ? FIXED_HALF : 1;
    return (int64_t)(floor(u * FIXED_ONE / q) * q);
}

/* ---- Geometry: the top-left rule on hostile small triangles ------------------ */

/* Random triangles on the half-pixel lattice: vertices on pixel centres,
 * horizontal and vertical edges, one-pixel-wide and sub-pixel triangles,
 * slivers, zero area — 40 a frame, each pixel's count exact. */
static void topleft_rule_exact(void **state) {
    (void)state;
    double t0 = now_ms();
    uint64_t rng = 0x70b1ef7;
    const int W = 32, H = 32;
    int frames = family(60);
    for (int f = 0; f < frames; f++) {
        soup sp = {0};
        for (int t = 0; t < 40; t++) {
            int kind = (int)(support_rand(&rng) * 5);
            double cx = support_rand(&rng) * W, cy = support_rand(&rng) * H;
            double ext = kind == 0 ? 0.7 : kind == 1 ? 3.0 : kind == 2 ? 12.0 : 40.0;
            uint32_t v[3];
            for (int k = 0; k < 3; k++)
                v[k] = soup_vertex(&sp, rand_coord(&rng, cx - ext, cx + ext), rand_coord(&rng, cy - ext, cy + ext));
            if (kind == 3) { /* one row: height of at most one pixel */
                sp.y[v[1]] = sp.y[v[0]] + (int64_t)(support_rand(&rng) * FIXED_ONE);
                sp.y[v[2]] = sp.y[v[0]] + (support_rand(&rng) < 0.5 ? 0 : FIXED_ONE);
            } else if (kind == 4) { /* axis-aligned right triangle */
                sp.x[v[1]] = sp.x[v[0]];
                sp.y[v[2]] = sp.y[v[support_rand(&rng) < 0.5 ? 0 : 1]];
            }
            soup_tri(&sp, v[0], v[1], v[2]);
        }
        char what[64];
        snprintf(what, sizeof what, "top-left frame %d", f);
        soup_check(&sp, W, H, 1 + f % 2, EXACT, what);
        soup_free(&sp);
    }
    report("top-left rule, exact", (long)frames * 40, t0);
}

/* A grid of nx × ny cells from (x0, y0), cells hx × hy (fixed point),
 * interior vertices jittered by up to ±jitter (below a quarter of a cell:
 * no triangle turns over), a random diagonal a cell. */
static void grid_soup(soup *sp, uint64_t *rng, int64_t x0, int64_t y0, int nx, int ny, int64_t hx,
                      int64_t hy, int64_t jitter) {
    uint32_t base = sp->nv;
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            int64_t jx = 0, jy = 0;
            if (jitter && i > 0 && i < nx && j > 0 && j < ny) {
                jx = (int64_t)((2 * support_rand(rng) - 1) * jitter);
                jy = (int64_t)((2 * support_rand(rng) - 1) * jitter);
            }
            soup_vertex(sp, x0 + i * hx + jx, y0 + j * hy + jy);
        }
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            uint32_t a = base + (uint32_t)(j * (nx + 1) + i), b = a + 1, c = a + (uint32_t)nx + 1, d = c + 1;
            if (support_rand(rng) < 0.5) soup_tri(sp, a, b, d), soup_tri(sp, a, d, c);
            else soup_tri(sp, a, b, c), soup_tri(sp, b, d, c);
        }
}

/* Watertight grids: cells from 1/20 pixel to several pixels, jittered or
 * not, vertices on pixel centres (exactly horizontal and vertical edges
 * through rows and columns of centres), strips one pixel high along a scan
 * line. Every pixel centre inside is written exactly once. */
static void grids_watertight(void **state) {
    (void)state;
    double t0 = now_ms();
    uint64_t rng = 0x6a1d;
    const int W = 48, H = 40;
    int frames = family(40);
    long tris = 0;
    for (int f = 0; f < frames; f++) {
        soup sp = {0};
        int kind = f % 5;
        int64_t x0 = rand_coord(&rng, 2, 10), y0 = rand_coord(&rng, 2, 10);
        int64_t hx, hy, jit = 0;
        int nx, ny;
        switch (kind) {
        case 0: /* vertices on pixel centres, one-pixel cells */
            x0 = x0 / FIXED_ONE * FIXED_ONE + FIXED_HALF, y0 = y0 / FIXED_ONE * FIXED_ONE + FIXED_HALF;
            hx = hy = FIXED_ONE, nx = 30, ny = 25;
            break;
        case 1: /* strips one pixel high along scan lines, cells of random width */
            y0 = y0 / FIXED_ONE * FIXED_ONE + FIXED_HALF;
            hx = 1 + (int64_t)(support_rand(&rng) * 5 * FIXED_ONE), hy = FIXED_ONE;
            nx = (int)(30 * FIXED_ONE / hx) + 1, ny = 1 + f % 3;
            break;
        case 2: /* sub-pixel cells, jittered */
            hx = hy = 13 + (int64_t)(support_rand(&rng) * 60), nx = (int)(30 * FIXED_ONE / hx);
            ny = (int)(25 * FIXED_ONE / hy), jit = hx / 5;
            break;
        case 3: /* anisotropic cells: one-pixel-wide columns, thin rows */
            hx = FIXED_ONE, hy = 3 + (int64_t)(support_rand(&rng) * 40);
            nx = 30, ny = (int)(20 * FIXED_ONE / hy);
            break;
        default: /* coarse cells, jittered */
            hx = hy = (int64_t)((1.5 + 6 * support_rand(&rng)) * FIXED_ONE);
            nx = (int)(34 * FIXED_ONE / hx), ny = (int)(28 * FIXED_ONE / hy), jit = hx / 5;
            break;
        }
        grid_soup(&sp, &rng, x0, y0, nx, ny, hx, hy, jit);
        tris += sp.nt;
        char what[64];
        snprintf(what, sizeof what, "grid %d (kind %d)", f, kind);
        long written = soup_check(&sp, W, H, 1 + f % 2, EXACT | WATERTIGHT, what);
        /* the grid's half-open box [x0, x0 + nx hx) × [y0, y0 + ny hy) holds
         * every centre written (jitter moves only interior vertices) */
        long inside = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int64_t px = (int64_t)x * FIXED_ONE + FIXED_HALF, py = (int64_t)y * FIXED_ONE + FIXED_HALF;
                inside += px >= x0 && px < x0 + nx * hx && py >= y0 && py < y0 + ny * hy;
            }
        if (written != inside) fail_msg("%s: %ld pixels written, %ld centres in the box", what, written, inside);
        soup_free(&sp);
    }
    report("grids watertight", tris, t0);
}

/* Fans around a centre: spokes to rim points at random angles, some
 * clustered 1e-6 rad apart (slivers of aspect up to ~1e6), rims from 10 to
 * 20000 pixels (inside the guard band: exact) and to 10^6 pixels (clipped
 * at the guard band: compared where the reference is robust). Every
 * pixel at most once, the interior once. */
static void fans_watertight(void **state) {
    (void)state;
    double t0 = now_ms();
    uint64_t rng = 0xfa45;
    const int W = 64, H = 48;
    int frames = family(36);
    long tris = 0;
    for (int f = 0; f < frames; f++) {
        double R = f % 4 == 0 ? 10 : f % 4 == 1 ? 300 : f % 4 == 2 ? 20000 : 1e6;
        int K = 16 + (int)(support_rand(&rng) * 300);
        double *ang = malloc(sizeof(double) * (size_t)K);
        assert_non_null(ang);
        for (int k = 0; k < K; k++) {
            bool cluster = k > 0 && support_rand(&rng) < 0.3;
            ang[k] = cluster ? ang[k - 1] + 1e-6 * (1 + support_rand(&rng)) : 2 * PI * support_rand(&rng);
        }
        double cx = W * (0.2 + 0.6 * support_rand(&rng)), cy = H * (0.2 + 0.6 * support_rand(&rng));
        soup sp = {0};
        uint32_t c = soup_vertex(&sp, rand_coord(&rng, cx, cx + 1), rand_coord(&rng, cy, cy + 1));
        /* rim points quantised, with 8 more every π/4 (no gap of π or more:
         * the fan closes around c), then ordered by their own angle about
         * c; equal or collinear neighbours give zero-area triangles */
        typedef struct rp {
            int64_t x, y;
            double a;
        } rp;
        int n = K + 8;
        rp *pts = malloc(sizeof(rp) * (size_t)n);
        assert_non_null(pts);
        for (int k = 0; k < n; k++) {
            double a = k < K ? ang[k] : -PI + (k - K) * PI / 4 + 1e-3;
            pts[k].x = sp.x[c] + (int64_t)llround(R * cos(a) * FIXED_ONE);
            pts[k].y = sp.y[c] + (int64_t)llround(R * sin(a) * FIXED_ONE);
            pts[k].a = atan2((double)(pts[k].y - sp.y[c]), (double)(pts[k].x - sp.x[c]));
        }
        for (int i = 1; i < n; i++) /* insertion sort by angle */
            for (int j = i; j > 0 && pts[j].a < pts[j - 1].a; j--) {
                rp t = pts[j];
                pts[j] = pts[j - 1], pts[j - 1] = t;
            }
        K = n;
        for (int k = 0; k < K; k++) soup_vertex(&sp, pts[k].x, pts[k].y);
        for (int k = 0; k < K; k++) soup_tri(&sp, c, 1 + (uint32_t)k, 1 + (uint32_t)((k + 1) % K));
        tris += sp.nt;
        char what[64];
        snprintf(what, sizeof what, "fan %d (rim %g px, %d spokes)", f, R, K);
        long written = soup_check(&sp, W, H, 1 + f % 2, (R < 30000 ? EXACT : 0) | WATERTIGHT, what);
        if (R >= 300 && written != (long)W * H) fail_msg("%s: %ld of %d pixels", what, written, W * H);
        soup_free(&sp);
        free(pts), free(ang);
    }
    report("fans and slivers watertight", tris, t0);
}

/* ---- Geometry: scale, distance, depth range ---------------------------------- */

/* Renders a double-sided sphere of radius s seen from 4 s (perspective,
 * near and far as given, Z on): the frame's invariants, every pixel written
 * 0 or 2 times, and Z of the winner in front of the centre (the near
 * hemisphere wins the depth test). Returns the covered count. */
static long sphere_check(double s, const double centre[3], const float eye[3], double near,
                         double far, int threads, const char *what) {
    const int W = 80, H = 60;
    illum_scene *sc = scene_new();
    illum_material m = MAT;
    m.double_sided = true;
    uint32_t mi = add_mat(sc, &m);
    sphere sp = sphere_make(10, centre, s);
    add_mesh(sc, sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, mi, NULL);
    sphere_free(&sp);
    camera_persp(sc, eye, (const float[3]){(float)centre[0], (float)centre[1], (float)centre[2]},
                 40.0 * PI / 180.0, near, far);
    add_dir_light(sc, (const float[3]){-0.3f, -0.5f, -1.0f}, 1.0f);
    illum_renderer *r = render(sc, &(illum_renderer_desc){.width = W, .height = H, .threads = threads,
                                                          .depth = true});
    long covered = check_frame(r, false, what);
    static int count[80 * 60];
    count_writes(r, W, H, count);
    illum_image im;
    illum_renderer_image(r, &im);
    double dist = 0;
    for (int k = 0; k < 3; k++) dist += ((double)eye[k] - centre[k]) * ((double)eye[k] - centre[k]);
    dist = sqrt(dist);
    /* vertices and eye rounded to float: up to an ulp of the largest
     * coordinate off the true sphere */
    double reach = fmax(fmax(fabs(centre[0]), fabs(centre[1])), fabs(centre[2])) + s;
    double slack = 1e-4 * dist + reach * FLT_EPSILON;
    /* Rounded that coarsely (1/16 unit at 1e6) the surface may fold near
     * the poles: still closed, so every pixel is written an even number
     * of times; else convex: 0 or 2. */
    bool rounded = reach * FLT_EPSILON > 1e-3 * s;
    for (int p = 0; p < W * H; p++) {
        if (rounded ? count[p] % 2 != 0 : count[p] != 0 && count[p] != 2)
            fail_msg("%s: pixel %d written %d times", what, p, count[p]);
        if (count[p] && im.rgba[4 * p + 3] != 1.0f) fail_msg("%s: pixel %d written, not covered", what, p);
        if (im.rgba[4 * p + 3] == 1.0f &&
            !(im.depth[p] <= dist + slack && im.depth[p] >= dist - s - slack))
            fail_msg("%s: pixel %d: Z %.9g outside the near hemisphere [%g, %g]", what, p,
                     (double)im.depth[p], dist - s, dist);
    }
    illum_renderer_destroy(r);
    illum_scene_destroy(sc);
    return covered;
}

/* Coordinates from 1e-6 to 1e7 units, near/far ratios down to 1e-7 and an
 * infinite far plane: the same sphere at every scale covers the same
 * pixels (within the rounding of the scaled vertices), watertight, the
 * near side in front. */
static void scales_and_depth_ranges(void **state) {
    (void)state;
    double t0 = now_ms();
    const double ratios[] = {1e-1, 1e-3, 1e-5, 1e-7, 0.0};
    long ref = sphere_check(1.0, (const double[3]){0, 0, 0}, (const float[3]){0, 0, 4}, 0.4, 40, 1,
                            "scale 1");
    assert_true(ref > 500);
    int cases = 0;
    for (int e = -6; e <= 7; e++) {
        double s = pow(10.0, e);
        for (size_t k = 0; k < sizeof ratios / sizeof *ratios; k++) {
            double far = 10 * s, near = ratios[k] ? ratios[k] * far : 1e-3 * s;
            if (ratios[k] == 0.0) far = 0.0;
            char what[96];
            snprintf(what, sizeof what, "scale 1e%d, near/far %g", e, ratios[k]);
            long c = sphere_check(s, (const double[3]){0, 0, 0}, (const float[3]){0, 0, (float)(4 * s)},
                                  near, far, 1 + cases % 2, what);
            if (labs(c - ref) > 8 + ref / 200) fail_msg("%s: %ld pixels, %ld at scale 1", what, c, ref);
            cases++;
        }
    }
    report("scales 1e-6..1e7 x depth ranges", cases, t0);
}

/* The camera 10^6 units from the origin. A mesh at the origin moved there
 * by its transform gives the same bits as at the origin (the view and
 * model translations cancel in double); a mesh whose vertices are there
 * (rounded to 1/16 unit) stays watertight; cameras in random directions. */
static void far_from_origin(void **state) {
    (void)state;
    double t0 = now_ms();
    const int W = 80, H = 60;
    illum_image a, b;
    illum_renderer *ra = NULL, *rb = NULL;
    illum_scene *sa = NULL, *sb = NULL;
    for (int k = 0; k < 2; k++) {
        illum_scene *s = scene_new();
        uint32_t mi = add_mat(s, &MAT);
        sphere sp = sphere_make(12, (const double[3]){0, 0, 0}, 1.0);
        float t[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        float off = k ? 1e6f : 0.0f;
        t[12] = t[13] = t[14] = off;
        add_mesh(s, sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, mi, t);
        sphere_free(&sp);
        camera_persp(s, (const float[3]){off, off, off + 4}, (const float[3]){off, off, off},
                     40.0 * PI / 180.0, 0.1, 100);
        illum_light pl = {.type = ILLUM_LIGHT_POINT, .color = {1, 1, 1}, .intensity = 30,
                          .position = {off + 2, off + 3, off + 4}};
        assert_int_equal(illum_scene_add_light(s, &pl), ILLUM_OK);
        illum_renderer *r = render(s, &(illum_renderer_desc){.width = W, .height = H, .threads = 1,
                                                             .depth = true});
        check_frame(r, false, k ? "moved 1e6" : "at the origin");
        if (k) rb = r, sb = s;
        else ra = r, sa = s;
    }
    illum_renderer_image(ra, &a);
    illum_renderer_image(rb, &b);
    assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * W * H);
    assert_memory_equal(a.depth, b.depth, sizeof(float) * W * H);
    illum_renderer_destroy(ra), illum_renderer_destroy(rb);
    illum_scene_destroy(sa), illum_scene_destroy(sb);
    /* vertices at 1e6, cameras around them */
    uint64_t rng = 0xfa2;
    int n = family(16);
    for (int i = 0; i < n; i++) {
        double c[3], dir[3], len = 0;
        for (int k = 0; k < 3; k++) dir[k] = 2 * support_rand(&rng) - 1, len += dir[k] * dir[k];
        len = sqrt(len);
        for (int k = 0; k < 3; k++) c[k] = 1e6 * dir[k] / len, dir[k] = 2 * support_rand(&rng) - 1;
        double dl = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        float eye[3];
        double r = 20.0; /* radius: vertices rounded to 1/16 still give a closed mesh */
        for (int k = 0; k < 3; k++) eye[k] = (float)(c[k] + 4 * r * dir[k] / dl);
        char what[64];
        snprintf(what, sizeof what, "vertices at 1e6, camera %d", i);
        long cov = sphere_check(r, c, eye, 0.1 * r, 40 * r, 1 + i % 2, what);
        if (cov < 500) fail_msg("%s: %ld pixels covered", what, cov);
    }
    report("camera 1e6 from the origin", n + 2, t0);
}

/* ---- Geometry: crossing w = 0, behind the eye --------------------------------- */

/* Random triangles around the eye — across w = 0, across the near plane,
 * wholly behind — with near planes from 1e-4 and infinite far planes: a
 * pixel is drawn exactly when its ray hits, wherever the answer is the
 * same 0.02 pixels around the centre. */
static void w0_and_behind_eye(void **state) {
    (void)state;
    double t0 = now_ms();
    const int W = 64, H = 48;
    const double fov = 60.0 * PI / 180.0, ty = tan((float)fov / 2), asp = (double)W / H;
    uint64_t rng = 0x3e0;
    int n = family(150), crossing = 0, behind = 0;
    for (int i = 0; i < n; i++) {
        double near = i % 3 == 0 ? 1e-4 : i % 3 == 1 ? 0.05 : 0.5, far = i % 4 == 0 ? 0.0 : 50.0;
        double v[3][3];
        int nbehind = 0;
        for (int k = 0; k < 3; k++) {
            v[k][0] = 6 * support_rand(&rng) - 3, v[k][1] = 6 * support_rand(&rng) - 3;
            v[k][2] = 5 * support_rand(&rng) - 3.5;
            if (i % 10 == 9) v[k][2] = 0.01 + 2 * support_rand(&rng); /* wholly behind */
            nbehind += v[k][2] > 0;
        }
        crossing += nbehind == 1 || nbehind == 2;
        behind += nbehind == 3;
        illum_scene *s = scene_new();
        illum_material m = MAT;
        m.double_sided = true;
        uint32_t mi = add_mat(s, &m);
        float pos[9];
        for (int k = 0; k < 9; k++) pos[k] = (float)v[k / 3][k % 3];
        for (int k = 0; k < 9; k++) v[k / 3][k % 3] = pos[k];
        add_mesh(s, pos, NULL, 3, NULL, 0, mi, NULL);
        camera_persp(s, (const float[3]){0, 0, 0}, (const float[3]){0, 0, -1}, fov, near, far);
        illum_renderer *r = render(s, &(illum_renderer_desc){.width = W, .height = H, .threads = 1,
                                                             .depth = true});
        char what[64];
        snprintf(what, sizeof what, "w0 triangle %d", i);
        check_frame(r, false, what);
        illum_image im;
        illum_renderer_image(r, &im);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                bool c = support_ray_hits(v, x + 0.5, y + 0.5, ty, asp, W, H, near, far), same = true;
                const double o[4][2] = {{0.02, 0}, {-0.02, 0}, {0, 0.02}, {0, -0.02}};
                for (int q = 0; q < 4 && same; q++)
                    same = support_ray_hits(v, x + 0.5 + o[q][0], y + 0.5 + o[q][1], ty, asp, W, H, near, far) == c;
                if (!same) continue;
                bool drawn = im.rgba[4 * (y * W + x) + 3] == 1.0f;
                if (drawn != c) { /* a hit within 1e-5 of the near plane is the depth's to decide */
                    bool near_edge = support_ray_hits(v, x + 0.5, y + 0.5, ty, asp, W, H, near * (1 - 1e-5), far) !=
                                     support_ray_hits(v, x + 0.5, y + 0.5, ty, asp, W, H, near * (1 + 1e-5), far);
                    if (!near_edge)
                        fail_msg("%s (near %g far %g, %d behind): pixel (%d, %d) drawn %d, ray %d", what,
                                 near, far, nbehind, x, y, drawn, c);
                }
            }
        illum_renderer_destroy(r);
        illum_scene_destroy(s);
    }
    assert_true(crossing > n / 4 && behind > 0);
    report("w = 0 and behind the eye", n, t0);
}

/* ---- Geometry: depth ----------------------------------------------------------- */

/* Coincident triangles: two copies of a mesh, the second with every
 * triangle's vertices rotated, in separate meshes of different colours and
 * within one mesh: the first drawn wins every pixel, the same bits for 1
 * and 2 threads and for a second run. */
static void zfighting_first_wins(void **state) {
    (void)state;
    double t0 = now_ms();
    const int W = 72, H = 56;
    uint64_t rng = 0x2f;
    int n = family(24);
    for (int i = 0; i < n; i++) {
        float t[16];
        support_random_transform(&rng, (const float[3]){(float)(support_rand(&rng) - 0.5), 0, 0}, t);
        illum_scene *s = scene_new();
        illum_material ma = MAT, mb = MAT;
        ma.double_sided = mb.double_sided = i % 2 == 0;
        mb.kd[0] = 0.05f, mb.kd[1] = 0.9f;
        uint32_t ia = add_mat(s, &ma), ib = add_mat(s, &mb);
        sphere sp = sphere_make(6 + i % 7, (const double[3]){0, 0, 0}, 1.0);
        uint32_t *rot = malloc(sp.ni * sizeof(uint32_t));
        assert_non_null(rot);
        for (uint32_t k = 0; k < sp.ni; k += 3) {
            rot[k] = sp.idx[k + 1], rot[k + 1] = sp.idx[k + 2], rot[k + 2] = sp.idx[k];
        }
        bool same_mesh = i % 3 == 2;
        if (same_mesh) {
            /* one mesh: each triangle, then its rotated copy */
            uint32_t *idx2 = malloc(sp.ni * 2 * sizeof(uint32_t));
            assert_non_null(idx2);
            for (uint32_t k = 0; k < sp.ni; k += 3) {
                memcpy(&idx2[2 * k], &sp.idx[k], 3 * sizeof(uint32_t));
                memcpy(&idx2[2 * k + 3], &rot[k], 3 * sizeof(uint32_t));
            }
            add_mesh(s, sp.pos, sp.nrm, sp.nv, idx2, 2 * sp.ni, ia, t);
            free(idx2);
        } else {
            add_mesh(s, sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, ia, t);
            add_mesh(s, sp.pos, sp.nrm, sp.nv, rot, sp.ni, ib, t);
        }
        camera_persp(s, (const float[3]){0, 0, 3.5f}, (const float[3]){0, 0, 0}, 0.8, 0.5, 10);
        illum_shading mode = (illum_shading)(ILLUM_SHADING_FLAT + i % 3);
        illum_renderer_desc d1 = {.width = W, .height = H, .threads = 1, .shading = mode, .depth = true};
        illum_renderer_desc d2 = d1;
        d2.threads = 2;
        illum_renderer *r1 = render(s, &d1), *r2 = render(s, &d2), *r3 = render(s, &d1);
        char what[64];
        snprintf(what, sizeof what, "z-fight %d%s", i, same_mesh ? " (one mesh)" : "");
        assert_true(check_frame(r1, false, what) > 300);
        illum_image a, b, c;
        illum_renderer_image(r1, &a), illum_renderer_image(r2, &b), illum_renderer_image(r3, &c);
        assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * W * H);
        assert_memory_equal(a.rgba, c.rgba, sizeof(float) * 4 * W * H);
        assert_memory_equal(a.depth, b.depth, sizeof(float) * W * H);
        /* the winner of every pixel is a record of the first copy */
        const uint32_t *ids = render_ids(r1);
        size_t nrec = render_record_count(r1);
        assert_true(nrec % 2 == 0);
        for (int p = 0; p < W * H; p++) {
            if (ids[p] == FB_EMPTY) continue;
            const tri *w = render_record_by_id(r1, ids[p]);
            /* records in draw order: find its position */
            size_t pos = nrec;
            for (size_t k = 0; k < nrec; k++)
                if (render_record(r1, k) == w) pos = k;
            assert_true(pos < nrec);
            bool first = same_mesh ? pos % 2 == 0 : pos < nrec / 2;
            if (!first) fail_msg("%s: pixel %d won by record %zu of %zu (the second copy)", what, p, pos, nrec);
        }
        illum_renderer_destroy(r1), illum_renderer_destroy(r2), illum_renderer_destroy(r3);
        illum_scene_destroy(s);
        free(rot);
        sphere_free(&sp);
    }
    report("z-fighting, first drawn wins", n, t0);
}

/* Two spheres at random places, drawn in either order: at every pixel
 * the frame's Z is that of one of the two frames of each sphere alone, and
 * the nearer one wherever they differ by more than 1e-5 (relative). */
static void depth_test_consistent(void **state) {
    (void)state;
    double t0 = now_ms();
    const int W = 64, H = 48;
    uint64_t rng = 0xde;
    int n = family(30);
    for (int i = 0; i < n; i++) {
        double c[2][3], rad[2];
        for (int k = 0; k < 2; k++) {
            for (int a = 0; a < 3; a++) c[k][a] = support_rand(&rng) * 1.6 - 0.8;
            rad[k] = 0.3 + 0.7 * support_rand(&rng);
        }
        double near = i % 2 ? 1e-4 : 0.5, far = i % 3 ? 100 : 0;
        illum_image im[3];
        illum_renderer *r[3];
        illum_scene *s[3];
        for (int which = 0; which < 3; which++) { /* A alone, B alone, B then A */
            s[which] = scene_new();
            uint32_t mi = add_mat(s[which], &MAT);
            for (int k = 0; k < 2; k++) {
                int kk = which == 2 ? 1 - k : which;
                if (which < 2 && k) break;
                sphere sp = sphere_make(9, c[kk], rad[kk]);
                add_mesh(s[which], sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, mi, NULL);
                sphere_free(&sp);
            }
            camera_persp(s[which], (const float[3]){0, 0, 4}, (const float[3]){0, 0, 0}, 0.9, near, far);
            r[which] = render(s[which], &(illum_renderer_desc){.width = W, .height = H, .threads = 1 + i % 2,
                                                               .depth = true, .shading = ILLUM_SHADING_GOURAUD});
            check_frame(r[which], false, "two spheres");
            illum_renderer_image(r[which], &im[which]);
        }
        for (int p = 0; p < W * H; p++) {
            float za = im[0].depth[p], zb = im[1].depth[p], z = im[2].depth[p];
            if (z != za && z != zb)
                fail_msg("pair %d pixel %d: Z %.9g is neither sphere's (%.9g, %.9g)", i, p, (double)z,
                         (double)za, (double)zb);
            float zmin = za < zb ? za : zb;
            if (fabsf(za - zb) > 1e-5f * zmin && z != zmin)
                fail_msg("pair %d pixel %d: Z %.9g, the nearer is %.9g", i, p, (double)z, (double)zmin);
            const float *src = z == za ? im[0].rgba : im[1].rgba;
            if (isfinite(z) && za != zb && memcmp(&im[2].rgba[4 * p], &src[4 * p], 4 * sizeof(float)) != 0)
                fail_msg("pair %d pixel %d: colour not the winner's", i, p);
        }
        for (int k = 0; k < 3; k++) illum_renderer_destroy(r[k]), illum_scene_destroy(s[k]);
    }
    report("depth test consistent", n, t0);
}

/* ---- Geometry: a closed mesh under random transforms ---------------------------- */

/* Random rotation, translation, uniform or anisotropic scale, sometimes a
 * mirror; spheres of 3 to 24 stacks; drawn double-sided every pixel is
 * written 0 or 2 times, single-sided (every fourth) the same pixels once. */
static void closed_mesh_random_transforms(void **state) {
    (void)state;
    double t0 = now_ms();
    enum { W = 96, H = 72 };
    static int two[W * H], one[W * H];
    uint64_t rng = 0xc105ed;
    sphere spheres[22];
    for (int S = 3; S <= 24; S++) spheres[S - 3] = sphere_make(S, (const double[3]){0, 0, 0}, 1.0);
    illum_renderer *r2 = NULL, *r1 = NULL;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = W, .height = H, .threads = 1,
                                                                   .shading = ILLUM_SHADING_FLAT}, &r2), ILLUM_OK);
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = W, .height = H, .threads = 1,
                                                                   .shading = ILLUM_SHADING_FLAT}, &r1), ILLUM_OK);
    assert_int_equal(render_keep_ids(r2), ILLUM_OK);
    assert_int_equal(render_keep_ids(r1), ILLUM_OK);
    for (int trial = 0; trial < n_transforms; trial++) {
        float t[16];
        float shift[3] = {(float)(support_rand(&rng) - 0.5), (float)(support_rand(&rng) - 0.5),
                          (float)(support_rand(&rng) - 0.5)};
        support_random_transform(&rng, shift, t);
        double sc[3], u = 0.3 + 1.2 * support_rand(&rng);
        for (int a = 0; a < 3; a++) sc[a] = trial % 3 == 0 ? u * (0.5 + support_rand(&rng)) : u;
        if (trial % 5 == 4) sc[trial % 3] = -sc[trial % 3]; /* mirror */
        for (int col = 0; col < 3; col++)
            for (int row = 0; row < 3; row++) t[4 * col + row] = (float)(t[4 * col + row] * sc[col]);
        const sphere *sp = &spheres[trial % 22];
        illum_material m = MAT;
        m.double_sided = true;
        illum_scene *s2 = scene_new();
        add_mesh(s2, sp->pos, NULL, sp->nv, sp->idx, sp->ni, add_mat(s2, &m), t);
        camera_persp(s2, (const float[3]){0, 0, 4.5f}, (const float[3]){0, 0, 0}, 0.75, 0.3, 20);
        assert_int_equal(illum_render(r2, s2), ILLUM_OK);
        count_writes(r2, W, H, two);
        bool single = trial % 4 == 0;
        illum_scene *s1 = NULL;
        if (single) {
            s1 = scene_new();
            add_mesh(s1, sp->pos, NULL, sp->nv, sp->idx, sp->ni, add_mat(s1, &MAT), t);
            camera_persp(s1, (const float[3]){0, 0, 4.5f}, (const float[3]){0, 0, 0}, 0.75, 0.3, 20);
            assert_int_equal(illum_render(r1, s1), ILLUM_OK);
            count_writes(r1, W, H, one);
        }
        long covered = 0;
        for (int p = 0; p < W * H; p++) {
            if (two[p] != 0 && two[p] != 2)
                fail_msg("transform %d (S %d): pixel (%d, %d) written %d times", trial, trial % 22 + 3,
                         p % W, p / W, two[p]);
            if (single && one[p] * 2 != two[p])
                fail_msg("transform %d: pixel %d written %d times single-sided, %d double-sided", trial, p,
                         one[p], two[p]);
            covered += two[p] / 2;
        }
        if (covered < 50) fail_msg("transform %d covers %ld pixels", trial, covered);
        if (covered != check_frame(r2, false, "closed mesh")) fail_msg("transform %d: coverage", trial);
        illum_scene_destroy(s2);
        illum_scene_destroy(s1);
    }
    illum_renderer_destroy(r2), illum_renderer_destroy(r1);
    for (int k = 0; k < 22; k++) sphere_free(&spheres[k]);
    report("closed mesh, random transforms", n_transforms, t0);
}

/* Positions not finite or absurdly large: those triangles are dropped, the
 * rest of the frame keeps its invariants. */
static void nonfinite_positions(void **state) {
    (void)state;
    double t0 = now_ms();
    const float bad[] = {NAN, INFINITY, -INFINITY, 1e38f, -3e38f, 1e-45f};
    uint64_t rng = 0xbad;
    int n = family(30);
    for (int i = 0; i < n; i++) {
        illum_scene *s = scene_new();
        uint32_t mi = add_mat(s, &MAT);
        sphere sp = sphere_make(8, (const double[3]){0, 0, 0}, 1.0);
        for (int k = 0; k < 1 + i % 5; k++) {
            uint32_t v = (uint32_t)(support_rand(&rng) * sp.nv);
            sp.pos[3 * v + k % 3] = bad[(i + k) % 6];
            if (i % 2) sp.nrm[3 * v + (k + 1) % 3] = bad[(i + 2 * k) % 6];
        }
        add_mesh(s, sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, mi, NULL);
        sphere_free(&sp);
        camera_persp(s, (const float[3]){0, 0, 4}, (const float[3]){0, 0, 0}, 0.8, 0.1, 100);
        illum_renderer *r = render(s, &(illum_renderer_desc){.width = 48, .height = 40, .threads = 1,
                                                             .depth = true,
                                                             .shading = (illum_shading)(1 + i % 3)});
        assert_true(check_frame(r, false, "non-finite positions") > 100);
        illum_renderer_destroy(r);
        illum_scene_destroy(s);
    }
    report("non-finite positions", n, t0);
}

/* ---- Shading: hostile values ---------------------------------------------------- */

/* A unit-square plane of two triangles facing +Z at z = −1 (normals
 * (0, 0, 1) when with_normals), seen by an orthographic camera from the
 * origin, in view space = world space. */
static illum_scene *plane_scene(const illum_material *m, bool with_normals) {
    static const float pos[] = {-1, -1, -1, 1, -1, -1, 1, 1, -1, -1, 1, -1};
    static const float nrm[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    static const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
    illum_scene *s = scene_new();
    add_mesh(s, pos, with_normals ? nrm : NULL, 4, idx, 6, add_mat(s, m), NULL);
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 1.2f, .znear = 0.1f, .zfar = 10};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

/* Zero, NaN, infinite, subnormal and tiny normals (all of a mesh's, or
 * some): the triangles they touch are faceted, bit for bit the frame of
 * the mesh without normals where all are bad. */
static void hostile_normals(void **state) {
    (void)state;
    double t0 = now_ms();
    const float bad[] = {0.0f, NAN, INFINITY, 1e-40f, 3e-7f, -0.0f};
    int cases = 0;
    for (size_t b = 0; b < sizeof bad / sizeof *bad; b++)
        for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
            sphere sp = sphere_make(9, (const double[3]){0, 0, 0}, 1.0);
            illum_scene *faceted = scene_new(), *hostile = scene_new(), *some = scene_new();
            add_mesh(faceted, sp.pos, NULL, sp.nv, sp.idx, sp.ni, add_mat(faceted, &MAT), NULL);
            float *n = malloc(sp.nv * 3 * sizeof(float));
            assert_non_null(n);
            for (uint32_t k = 0; k < sp.nv * 3; k++) n[k] = bad[b] * (k % 3 == 1 ? 1.0f : 0.5f);
            add_mesh(hostile, sp.pos, n, sp.nv, sp.idx, sp.ni, add_mat(hostile, &MAT), NULL);
            memcpy(n, sp.nrm, sp.nv * 3 * sizeof(float));
            for (uint32_t k = 0; k < sp.nv; k += 7) n[3 * k] = n[3 * k + 1] = n[3 * k + 2] = bad[b];
            add_mesh(some, sp.pos, n, sp.nv, sp.idx, sp.ni, add_mat(some, &MAT), NULL);
            illum_scene *sc[3] = {faceted, hostile, some};
            illum_renderer *r[3];
            for (int k = 0; k < 3; k++) {
                camera_persp(sc[k], (const float[3]){0.3f, 0.2f, 3}, (const float[3]){0, 0, 0}, 0.9, 0.1, 10);
                illum_light pl = {.type = ILLUM_LIGHT_POINT, .color = {1, 1, 1}, .intensity = 20,
                                  .position = {2, 3, 3}};
                assert_int_equal(illum_scene_add_light(sc[k], &pl), ILLUM_OK);
                r[k] = render(sc[k], &(illum_renderer_desc){.width = 48, .height = 40, .threads = 1,
                                                            .shading = (illum_shading)mode, .depth = true});
                assert_true(check_frame(r[k], false, "hostile normals") > 300);
            }
            illum_image a, h;
            illum_renderer_image(r[0], &a), illum_renderer_image(r[1], &h);
            if (memcmp(a.rgba, h.rgba, sizeof(float) * 4 * 48 * 40) != 0)
                fail_msg("normals all %g, mode %d: not the faceted frame", (double)bad[b], mode);
            for (int k = 0; k < 3; k++) illum_renderer_destroy(r[k]), illum_scene_destroy(sc[k]);
            free(n);
            sphere_free(&sp);
            cases++;
        }
    report("hostile normals", cases, t0);
}

/* The half bound of SHADING.md §8 at each pixel of a W × H frame of s
 * (material m everywhere): support_bound at the pixel's view-space
 * position, from the reference's Z through s's camera, with s's own lights
 * and ambient. out: 3 a pixel (0 where nothing is covered). */
static void half_bounds(const illum_scene *s, const illum_material *m, const illum_image *ref, double *out) {
    const int W = ref->width, H = ref->height;
    illum_camera cam;
    scene_camera(s, (double)W / H, &cam);
    bool ortho = cam.projection == ILLUM_PROJECTION_ORTHOGRAPHIC;
    double view[16], sy = ortho ? 1.0 / cam.ymag : 1.0 / tan(0.5 * cam.yfov), sx = sy / ((double)W / H);
    for (int i = 0; i < 16; i++) view[i] = cam.view[i];
    size_t nl = light_env_count(s);
    light_src *l = malloc(nl * sizeof *l);
    light_src_d *ld = malloc(nl * sizeof *ld);
    assert_true(l && ld);
    light_env env;
    light_env_build(s, view, false, ortho, l, ld, &env);
    for (int p = 0; p < W * H; p++) {
        out[3 * p] = out[3 * p + 1] = out[3 * p + 2] = 0.0;
        if (ref->rgba[4 * p + 3] == 0.0f) continue;
        double xn = (p % W + 0.5) * 2.0 / W - 1.0, yn = 1.0 - (p / W + 0.5) * 2.0 / H, z = ref->depth[p];
        light_point_d pt = {.p = {xn / sx * (ortho ? 1.0 : z), yn / sy * (ortho ? 1.0 : z), -z},
                            .shininess = m->shininess};
        for (int c = 0; c < 3; c++) pt.ka[c] = m->ka[c], pt.kd[c] = m->kd[c], pt.ks[c] = m->ks[c];
        support_bound(&env, &pt, ILLUM_PRECISION_HALF, &out[3 * p]);
    }
    free(l), free(ld);
}

/* Compares the Phong frame of s (default kernel) with the reference path:
 * within the half bound where the reference is finite; +inf exactly where
 * the reference overflows float32 (beyond the bound's slack) and, as half
 * floats for the EXR, where it reaches 65520. Returns covered pixels. */
static long phong_vs_reference(const illum_scene *s, illum_specular spec, const illum_material *m,
                               const char *what) {
    enum { W = 40, H = 32 };
    illum_renderer_desc d = {.width = W, .height = H, .threads = 1, .specular = spec, .depth = true};
    illum_renderer *r = render(s, &d);
    d.reference = true;
    illum_renderer *rr = render(s, &d);
    long cov = check_frame(r, true, what);
    check_frame(rr, true, what);
    illum_image a, b;
    illum_renderer_image(r, &a), illum_renderer_image(rr, &b);
    static double bounds[3 * W * H];
    half_bounds(s, m, &b, bounds);
    for (int p = 0; p < W * H; p++) {
        if (a.rgba[4 * p + 3] != b.rgba[4 * p + 3]) fail_msg("%s: pixel %d coverage differs", what, p);
        if (b.rgba[4 * p + 3] == 0.0f) continue;
        for (int c = 0; c < 3; c++) {
            double x = a.rgba[4 * p + c], ref = b.rgba[4 * p + c], bound = bounds[3 * p + c];
            if (isinf(ref) || isinf(x)) {
                /* true value beyond FLT_MAX (less the bound's slack): +inf */
                if (!(isinf(ref) ? x > FLT_MAX - bound || isinf(x) : ref > FLT_MAX - bound))
                    fail_msg("%s: pixel %d channel %d: %g, reference %g (bound %g)", what, p, c, x, ref, bound);
                continue;
            }
            if (fabs(x - ref) > bound)
                fail_msg("%s: pixel %d channel %d: %.9g, reference %.9g, bound %.3g", what, p, c, x, ref, bound);
            uint16_t h = image_float_to_half((float)x);
            bool hinf = (h & 0x7fff) == 0x7c00;
            if (hinf != (x >= 65520.0) || (hinf && !(ref >= 65520.0 - bound)) ||
                (!hinf && !(ref < 65520.0 + bound)))
                fail_msg("%s: pixel %d channel %d: half %04x for %.9g (reference %.9g)", what, p, c, h, x, ref);
        }
    }
    illum_renderer_destroy(r), illum_renderer_destroy(rr);
    return cov;
}

/* Shininess 0, 1, 16384 (and clamped values beyond), reflectances 0 and
 * above 1, intensities from 1e-30 to 1e38 (overflowing float32), both
 * specular models, against the reference. Shininess below 0 or above
 * 16384 is clamped: the same bits as 0 and 16384. */
static void hostile_materials_and_intensities(void **state) {
    (void)state;
    double t0 = now_ms();
    const float shin[] = {0.0f, 1.0f, 16384.0f};
    const float intens[] = {1e-30f, 1.0f, 1e30f, 1e38f};
    const float refl[] = {0.0f, 0.5f, 7.0f};
    int cases = 0;
    for (size_t a = 0; a < 3; a++)
        for (size_t b = 0; b < 4; b++)
            for (size_t c = 0; c < 3; c++)
                for (int spec = ILLUM_SPECULAR_PHONG; spec <= ILLUM_SPECULAR_BLINN; spec++) {
                    illum_material m = {.ka = {refl[c], refl[c], refl[c]},
                                        .kd = {refl[c], 0.5f * refl[c], 0.25f * refl[c]},
                                        .ks = {refl[c], refl[c], refl[c]}, .shininess = shin[a]};
                    sphere sp = sphere_make(10, (const double[3]){0, 0, 0}, 1.0);
                    illum_scene *s = scene_new();
                    add_mesh(s, sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, add_mat(s, &m), NULL);
                    sphere_free(&sp);
                    camera_persp(s, (const float[3]){0, 0, 3}, (const float[3]){0, 0, 0}, 0.9, 0.1, 10);
                    float li[2] = {intens[b], intens[(b + 1) % 4]};
                    add_dir_light(s, (const float[3]){-0.3f, -0.4f, -1.0f}, li[0]);
                    add_dir_light(s, (const float[3]){0.5f, 0.1f, -1.0f}, li[1]);
                    char what[96];
                    snprintf(what, sizeof what, "n %g, I %g/%g, k %g, %s", (double)shin[a], (double)li[0],
                             (double)li[1], (double)refl[c], spec == ILLUM_SPECULAR_BLINN ? "blinn" : "phong");
                    long cov = phong_vs_reference(s, (illum_specular)spec, &m, what);
                    assert_true(cov > 300);
                    if (refl[c] == 0.0f) { /* black: every covered pixel exactly 0 */
                        illum_renderer *r = render(s, &(illum_renderer_desc){.width = 40, .height = 32, .threads = 1});
                        illum_image im;
                        illum_renderer_image(r, &im);
                        for (int p = 0; p < 40 * 32; p++)
                            for (int k = 0; k < 3; k++)
                                if (im.rgba[4 * p + k] != 0.0f) fail_msg("%s: pixel %d not black", what, p);
                        illum_renderer_destroy(r);
                    }
                    illum_scene_destroy(s);
                    cases++;
                }
    /* clamped shininess: the same bits */
    const float pairs[][2] = {{-5.0f, 0.0f}, {1e9f, 16384.0f}, {-INFINITY, 0.0f}, {INFINITY, 16384.0f}};
    for (size_t k = 0; k < 4; k++) {
        illum_renderer *r[2];
        illum_scene *s[2];
        for (int j = 0; j < 2; j++) {
            illum_material m = MAT;
            m.shininess = pairs[k][j];
            sphere sp = sphere_make(10, (const double[3]){0, 0, 0}, 1.0);
            s[j] = scene_new();
            add_mesh(s[j], sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, add_mat(s[j], &m), NULL);
            sphere_free(&sp);
            camera_persp(s[j], (const float[3]){0, 0, 3}, (const float[3]){0, 0, 0}, 0.9, 0.1, 10);
            r[j] = render(s[j], &(illum_renderer_desc){.width = 40, .height = 32, .threads = 1});
            check_frame(r[j], false, "clamped shininess");
        }
        illum_image a, b;
        illum_renderer_image(r[0], &a), illum_renderer_image(r[1], &b);
        if (memcmp(a.rgba, b.rgba, sizeof(float) * 4 * 40 * 32) != 0)
            fail_msg("shininess %g does not render as %g", (double)pairs[k][0], (double)pairs[k][1]);
        for (int j = 0; j < 2; j++) illum_renderer_destroy(r[j]), illum_scene_destroy(s[j]);
        cases++;
    }
    report("materials and intensities", cases, t0);
}

/* Lights exactly behind the surface (directional, point, spot), and at
 * N·L = −1e-8: the colour is the ambient term exactly (k_a · I_a), in
 * every mode, whatever n (0 included: no 0^0 highlight through the
 * surface). N·L = +1e-8: within the half bound of the reference. */
static void lights_behind_and_grazing(void **state) {
    (void)state;
    double t0 = now_ms();
    int cases = 0;
    const float shin[] = {0.0f, 20.0f, 16384.0f};
    for (int kind = 0; kind < 4; kind++)
        for (size_t a = 0; a < 3; a++)
            for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++)
                for (int spec = ILLUM_SPECULAR_PHONG; spec <= ILLUM_SPECULAR_BLINN; spec++) {
                    illum_material m = MAT;
                    m.shininess = shin[a];
                    illum_scene *s = plane_scene(&m, mode != ILLUM_SHADING_FLAT);
                    illum_light l = {.color = {1, 1, 1}, .intensity = 3};
                    if (kind == 0) l.type = ILLUM_LIGHT_DIRECTIONAL, l.direction[2] = 1; /* travels +Z: from behind */
                    if (kind == 1) l.type = ILLUM_LIGHT_POINT, l.position[2] = -3;
                    if (kind == 2) {
                        l.type = ILLUM_LIGHT_SPOT, l.position[2] = -3, l.direction[2] = 1;
                        l.inner_cone = 0.5f, l.outer_cone = 1.0f;
                    }
                    if (kind == 3) { /* N·L = −1e-8: the light grazing from behind */
                        l.type = ILLUM_LIGHT_DIRECTIONAL;
                        l.direction[0] = -1.0f, l.direction[2] = 1e-8f;
                    }
                    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
                    illum_renderer *r = render(s, &(illum_renderer_desc){.width = 32, .height = 32, .threads = 1,
                                                                         .shading = (illum_shading)mode,
                                                                         .specular = (illum_specular)spec});
                    char what[96];
                    snprintf(what, sizeof what, "behind %d, n %g, mode %d, spec %d", kind, (double)shin[a], mode, spec);
                    assert_true(check_frame(r, false, what) > 500);
                    illum_image im;
                    illum_renderer_image(r, &im);
                    for (int p = 0; p < 32 * 32; p++) {
                        if (im.rgba[4 * p + 3] == 0.0f) continue;
                        for (int c = 0; c < 3; c++) {
                            float want = m.ka[c] * 0.05f;
                            if (fabsf(im.rgba[4 * p + c] - want) > ldexpf(want, -20))
                                fail_msg("%s: pixel %d channel %d = %.9g, ambient alone %.9g", what, p, c,
                                         (double)im.rgba[4 * p + c], (double)want);
                        }
                    }
                    illum_renderer_destroy(r);
                    illum_scene_destroy(s);
                    cases++;
                }
    /* N·L = +1e-8 (and the exact graze N·L = 0) against the reference */
    const float zs[] = {-1e-8f, 0.0f};
    for (size_t z = 0; z < 2; z++)
        for (size_t a = 0; a < 3; a++)
            for (int spec = ILLUM_SPECULAR_PHONG; spec <= ILLUM_SPECULAR_BLINN; spec++) {
                illum_material m = MAT;
                m.shininess = shin[a];
                illum_scene *s = plane_scene(&m, true);
                add_dir_light(s, (const float[3]){-1.0f, 0.0f, zs[z]}, 2.0f);
                phong_vs_reference(s, (illum_specular)spec, &m, "grazing light");
                illum_scene_destroy(s);
                cases++;
            }
    report("lights behind and grazing", cases, t0);
}

/* Point and spot lights exactly at a surface point (a vertex, d = 0) and
 * a hair from it: no NaN, no Inf, in every mode (d² < 1e-16 contributes
 * nothing; attenuation is capped by 1 / 1e-8). */
static void light_at_the_surface(void **state) {
    (void)state;
    double t0 = now_ms();
    int cases = 0;
    const float offs[] = {0.0f, 1e-7f, 1e-4f, 1e-2f};
    for (int type = ILLUM_LIGHT_POINT; type <= ILLUM_LIGHT_SPOT; type++)
        for (size_t o = 0; o < 4; o++)
            for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++)
                for (int vtx = 0; vtx < 2; vtx++) {
                    illum_scene *s = plane_scene(&MAT, true);
                    /* at vertex (1, 1, −1), or at the plane's centre (the
                     * centroid of neither triangle, a pixel corner) */
                    float p[3] = {vtx ? 1.0f : 0.0f, vtx ? 1.0f : 0.0f, -1.0f + offs[o]};
                    illum_light l = {.type = (illum_light_type)type, .color = {1, 1, 1}, .intensity = 5,
                                     .position = {p[0], p[1], p[2]}, .direction = {0, 0, -1},
                                     .inner_cone = 0.3f, .outer_cone = 0.6f};
                    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
                    for (int ref = 0; ref < 2; ref++) {
                        illum_renderer *r = render(s, &(illum_renderer_desc){.width = 32, .height = 32, .threads = 1,
                                                                             .shading = (illum_shading)mode,
                                                                             .reference = ref});
                        char what[80];
                        snprintf(what, sizeof what, "light type %d at +%g, mode %d%s", type, (double)offs[o], mode,
                                 ref ? " (reference)" : "");
                        assert_true(check_frame(r, false, what) > 500);
                        illum_renderer_destroy(r);
                    }
                    illum_scene_destroy(s);
                    cases++;
                }
    report("light at the surface", cases, t0);
}

/* ---- Shading: subnormals and flush-to-zero --------------------------------------- */

typedef struct ftz_probe {
    float out[POOL_MAX_WORKERS];
} ftz_probe;

static void ftz_job(void *arg, int worker) {
    ftz_probe *p = arg;
    volatile float a = 1e-30f, b = 1e-10f;
    p->out[worker] = a * b; /* 1e-40: subnormal unless flushed */
}

/* Every worker of a pool runs with subnormals flushed (the caller too,
 * during the job only); ILLUM_FTZ=0 leaves them. */
static void flush_to_zero_in_workers(void **state) {
    (void)state;
    for (int off = 0; off < 2; off++) {
        if (off) setenv("ILLUM_FTZ", "0", 1);
        pool *p;
        assert_int_equal(pool_create(2, NULL, &p), ILLUM_OK);
        ftz_probe pr;
        memset(&pr, 0xff, sizeof pr);
        pool_run(p, ftz_job, &pr);
        for (int w = 0; w < pool_workers(p); w++) {
            if (!off && pr.out[w] != 0.0f) fail_msg("worker %d: 1e-30 * 1e-10 = %g, not flushed", w, (double)pr.out[w]);
            if (off && pr.out[w] == 0.0f) fail_msg("worker %d flushes with ILLUM_FTZ=0", w);
        }
        volatile float a = 1e-30f, b = 1e-10f;
        assert_true(a * b != 0.0f); /* the caller's own mode is back */
        pool_destroy(p, NULL);
        unsetenv("ILLUM_FTZ");
    }
}

/* Subnormal reflectances, intensities, normal components and position
 * offsets, in every mode and for 1 and 2 threads: the frames with and
 * without the flush are the same — the same half floats everywhere (the
 * EXR default), the same float32 bits but where both values lie below
 * 2^-100 — and free of NaN. */
static void subnormals_same_with_and_without_flush(void **state) {
    (void)state;
    double t0 = now_ms();
    int cases = 0;
    const float tiny[] = {1e-40f, 1e-45f, 1.17e-38f};
    for (size_t t = 0; t < 3; t++)
        for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
            illum_material m = {.ka = {tiny[t], 0.1f, tiny[t]}, .kd = {tiny[t], 0.5f, 0.3f},
                                .ks = {tiny[t], tiny[t], 0.3f}, .shininess = 30};
            sphere sp = sphere_make(10, (const double[3]){0, 0, 0}, 1.0);
            for (uint32_t k = 0; k < sp.nv; k += 3) {
                sp.nrm[3 * k] *= tiny[t] * 1e30f; /* tiny but usable lengths … */
                sp.pos[3 * k + 1] += tiny[t];
            }
            for (uint32_t k = 1; k < sp.nv; k += 5) sp.nrm[3 * k + 2] = tiny[t]; /* … and subnormal parts */
            illum_scene *s = scene_new();
            add_mesh(s, sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, add_mat(s, &m), NULL);
            sphere_free(&sp);
            camera_persp(s, (const float[3]){0, 0, 3}, (const float[3]){0, 0, 0}, 0.9, 0.1, 10);
            add_dir_light(s, (const float[3]){-0.3f, -0.4f, -1.0f}, tiny[t]);
            add_dir_light(s, (const float[3]){0.2f, 0.1f, -1.0f}, 1.0f);
            illum_light pl = {.type = ILLUM_LIGHT_POINT, .color = {tiny[t], 1, 1}, .intensity = 1e-30f,
                              .position = {1, 1, 2}};
            assert_int_equal(illum_scene_add_light(s, &pl), ILLUM_OK);
            illum_renderer *r[4];
            for (int k = 0; k < 4; k++) {
                if (k >= 2) setenv("ILLUM_FTZ", "0", 1);
                r[k] = render(s, &(illum_renderer_desc){.width = 40, .height = 32, .threads = 1 + k % 2,
                                                        .shading = (illum_shading)mode, .depth = true});
                unsetenv("ILLUM_FTZ");
                assert_true(check_frame(r[k], false, "subnormals") > 300);
            }
            illum_image a, b;
            illum_renderer_image(r[0], &a);
            for (int k = 1; k < 4; k++) {
                illum_renderer_image(r[k], &b);
                for (int i = 0; i < 40 * 32 * 4; i++) {
                    float x = a.rgba[i], y = b.rgba[i];
                    if (image_float_to_half(x) != image_float_to_half(y))
                        fail_msg("tiny %g mode %d frame %d: value %d half differs (%g, %g)", (double)tiny[t], mode,
                                 k, i, (double)x, (double)y);
                    if (memcmp(&x, &y, sizeof x) != 0 && !(fabsf(x) < 0x1p-100f && fabsf(y) < 0x1p-100f))
                        fail_msg("tiny %g mode %d frame %d: value %d is %a with the flush, %a without",
                                 (double)tiny[t], mode, k, i, (double)x, (double)y);
                }
                assert_memory_equal(a.depth, b.depth, sizeof(float) * 40 * 32);
            }
            for (int k = 0; k < 4; k++) illum_renderer_destroy(r[k]);
            illum_scene_destroy(s);
            cases++;
        }
    report("subnormals, flush on and off", cases, t0);
}

/* ---- Sizes ----------------------------------------------------------------------- */

/* 1 × 1, 1 × N and N × 1 frames of a triangle over the centre, one beside
 * it, a scene without triangles, a mesh of zero-area triangles, one
 * without vertices, and a scene with no mesh at all; every mode. */
static void tiny_frames_and_empty_scenes(void **state) {
    (void)state;
    double t0 = now_ms();
    const int sizes[][2] = {{1, 1}, {1, 7}, {7, 1}, {2, 2}, {1, 16384}, {16384, 1}};
    int cases = 0;
    for (size_t z = 0; z < sizeof sizes / sizeof *sizes; z++)
        for (int kind = 0; kind < 5; kind++)
            for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
                int w = sizes[z][0], h = sizes[z][1];
                illum_scene *s = scene_new();
                uint32_t mi = add_mat(s, &MAT);
                /* camera_pixels for any size: view units = pixels */
                float cx = 0, cy = 0;
                const float big_tri[] = {cx - 4 * w, cy - 4 * h, -1, cx + 4 * w, cy - 4 * h, -1, cx, cy + 4 * h, -1};
                const float off_tri[] = {w + 1.0f, 0, -1, w + 3.0f, 0, -1, w + 2.0f, 1, -1};
                const float flat_tri[] = {0, 0, -1, 1, 1, -1, 2, 2, -1, -3, 0, -1, 3, 0, -1, 5, 0, -1};
                long want = 0;
                if (kind == 0) add_mesh(s, big_tri, NULL, 3, NULL, 0, mi, NULL), want = (long)w * h;
                if (kind == 1) add_mesh(s, off_tri, NULL, 3, NULL, 0, mi, NULL);
                if (kind == 2) add_mesh(s, flat_tri, NULL, 6, NULL, 0, mi, NULL);
                if (kind == 3) add_mesh(s, NULL, NULL, 0, NULL, 0, mi, NULL);
                if (kind == 4) { /* nothing at all */ }
                if (w % 2 == 0 && h % 2 == 0) camera_pixels(s, w, h);
                else {
                    illum_camera cam = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = (float)h / 2.0f,
                                        .znear = 0.5f, .zfar = 2.0f};
                    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1},
                                                          NULL, &cam), ILLUM_OK);
                    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
                }
                illum_renderer *r = render(s, &(illum_renderer_desc){.width = w, .height = h, .threads = 2,
                                                                     .shading = (illum_shading)mode, .depth = true});
                char what[64];
                snprintf(what, sizeof what, "%dx%d kind %d mode %d", w, h, kind, mode);
                long cov = check_frame(r, false, what);
                if (cov != want) fail_msg("%s: %ld pixels covered, want %ld", what, cov, want);
                illum_renderer_destroy(r);
                /* and without a camera: the default one of §5 */
                illum_scene *s2 = scene_new();
                uint32_t m2 = add_mat(s2, &MAT);
                if (kind == 0) add_mesh(s2, big_tri, NULL, 3, NULL, 0, m2, NULL);
                if (kind == 2) add_mesh(s2, flat_tri, NULL, 6, NULL, 0, m2, NULL);
                if (kind == 3) add_mesh(s2, NULL, NULL, 0, NULL, 0, m2, NULL);
                r = render(s2, &(illum_renderer_desc){.width = w, .height = h, .threads = 1,
                                                      .shading = (illum_shading)mode, .depth = true});
                check_frame(r, false, what);
                illum_renderer_destroy(r);
                illum_scene_destroy(s2);
                illum_scene_destroy(s);
                cases += 2;
            }
    report("tiny frames, empty scenes", cases, t0);
}

static double peak_mib(void) {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0; /* Linux: KiB */
}

/* make stress only: a 16384 × 16384 frame (flat, the default thread
 * count) of a sphere filling a known disc, with its peak memory. */
static void huge_frame(void **state) {
    (void)state;
    if (!big) {
        printf("stress: 16384x16384 frame: skipped (make stress, ILLUM_STRESS_BIG=1)\n");
        skip();
    }
    double t0 = now_ms();
    const int N = 16384;
    illum_scene *s = scene_new();
    sphere sp = sphere_make(64, (const double[3]){0, 0, 0}, 1.0);
    add_mesh(s, sp.pos, sp.nrm, sp.nv, sp.idx, sp.ni, add_mat(s, &MAT), NULL);
    sphere_free(&sp);
    illum_camera cam = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = 1.25f, .znear = 0.5f, .zfar = 4.0f};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 2}, (const float[3]){0, 0, 0}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = N, .height = N,
                                                                   .shading = ILLUM_SHADING_FLAT}, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    long cov = check_frame(r, false, "16384x16384");
    /* the silhouette: a 128-gon inscribed in the unit circle, of radius
     * N / 2.5 pixels */
    double rad = N / 2.5, area = 0.5 * 128 * rad * rad * sin(2 * PI / 128);
    if (fabs(cov - area) > 1e-3 * area) fail_msg("16384x16384: %ld pixels, the polygon has %.0f", cov, area);
    illum_stats st;
    illum_renderer_stats(r, &st);
    printf("stress: 16384x16384 frame: %ld pixels covered, %.0f ms render, peak memory %.0f MiB\n", cov,
           st.total_ms, peak_mib());
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
    report("16384x16384 frame", 1, t0);
}

/* make stress only: a watertight grid of 50 million triangles, most of
 * them sub-pixel (25 a pixel), over a box of the frame: every pixel centre
 * in the box covered, none outside; the peak memory. */
static void fifty_million_triangles(void **state) {
    (void)state;
    if (!big) {
        printf("stress: 50M triangles: skipped (make stress, ILLUM_STRESS_BIG=1)\n");
        skip();
    }
    double t0 = now_ms();
    const int W = 1920, H = 1080, NX = 5000, NY = 5000;
    const double x0 = 160.25, y0 = 40.5, x1 = 1760.25, y1 = 1040.5; /* image coordinates */
    size_t nv = (size_t)(NX + 1) * (NY + 1), nt = (size_t)2 * NX * NY;
    float *pos = malloc(nv * 3 * sizeof(float));
    uint32_t *idx = malloc(nt * 3 * sizeof(uint32_t));
    assert_non_null(pos), assert_non_null(idx);
    uint64_t rng = 5;
    for (int j = 0; j <= NY; j++)
        for (int i = 0; i <= NX; i++) {
            size_t v = (size_t)j * (NX + 1) + i;
            double x = x0 + (x1 - x0) * i / NX, y = y0 + (y1 - y0) * j / NY;
            if (i > 0 && i < NX && j > 0 && j < NY) { /* jitter below a third of a cell */
                x += (support_rand(&rng) - 0.5) * 0.6 * (x1 - x0) / NX;
                y += (support_rand(&rng) - 0.5) * 0.6 * (y1 - y0) / NY;
            }
            pos[3 * v] = (float)(x - W / 2), pos[3 * v + 1] = (float)(H / 2 - y), pos[3 * v + 2] = -1.0f;
        }
    size_t k = 0;
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            uint32_t a = (uint32_t)(j * (NX + 1) + i), b = a + 1, c = a + NX + 1, d = c + 1;
            idx[k++] = a, idx[k++] = c, idx[k++] = d, idx[k++] = a, idx[k++] = d, idx[k++] = b;
        }
    illum_scene *s = scene_new();
    illum_material m = MAT;
    m.double_sided = true;
    add_mesh(s, pos, NULL, (uint32_t)nv, idx, (uint32_t)(3 * nt), add_mat(s, &m), NULL);
    free(pos), free(idx);
    camera_pixels(s, W, H);
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = W, .height = H,
                                                                   .shading = ILLUM_SHADING_FLAT}, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    check_frame(r, false, "50M triangles");
    illum_image im;
    illum_renderer_image(r, &im);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            bool in = x + 0.5 >= x0 && x + 0.5 < x1 && y + 0.5 >= y0 && y + 0.5 < y1;
            if ((im.rgba[4 * ((size_t)y * W + x) + 3] == 1.0f) != in)
                fail_msg("50M triangles: pixel (%d, %d) covered %g, inside %d", x, y,
                         (double)im.rgba[4 * ((size_t)y * W + x) + 3], in);
        }
    illum_stats st;
    illum_renderer_stats(r, &st);
    assert_int_equal(st.triangles, nt);
    printf("stress: 50M triangles: %llu records, %llu flushes, %.0f ms render (%d threads), peak memory %.0f MiB\n",
           (unsigned long long)st.triangles_front, (unsigned long long)st.flushes, st.total_ms, st.threads,
           peak_mib());
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
    report("50M triangles", 1, t0);
}

int main(void) {
    n_transforms = (int)env_num("ILLUM_STRESS_TRANSFORMS", UNDER_ASAN ? 150 : 2000);
    scale = env_num("ILLUM_STRESS_SCALE", UNDER_ASAN ? 0.5 : 3.0);
    big = env_num("ILLUM_STRESS_BIG", 0) != 0;
    printf("stress: %d transforms, family scale %g%s%s\n", n_transforms, scale, UNDER_ASAN ? ", ASan" : "",
           big ? ", big cases" : "");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(topleft_rule_exact),
        cmocka_unit_test(grids_watertight),
        cmocka_unit_test(fans_watertight),
        cmocka_unit_test(scales_and_depth_ranges),
        cmocka_unit_test(far_from_origin),
        cmocka_unit_test(w0_and_behind_eye),
        cmocka_unit_test(zfighting_first_wins),
        cmocka_unit_test(depth_test_consistent),
        cmocka_unit_test(closed_mesh_random_transforms),
        cmocka_unit_test(nonfinite_positions),
        cmocka_unit_test(hostile_normals),
        cmocka_unit_test(hostile_materials_and_intensities),
        cmocka_unit_test(lights_behind_and_grazing),
        cmocka_unit_test(light_at_the_surface),
        cmocka_unit_test(flush_to_zero_in_workers),
        cmocka_unit_test(subnormals_same_with_and_without_flush),
        cmocka_unit_test(tiny_frames_and_empty_scenes),
        /* the 50M mesh before the big frame: each peak (the process's
         * high-water mark) is then its own */
        cmocka_unit_test(fifty_million_triangles),
        cmocka_unit_test(huge_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
