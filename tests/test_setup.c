/*
 * setup — the seam between setup and raster, tested directly: triangles
 * made by hand (and small random ones) go through xform_vertices and
 * setup_triangles, and their tri records are checked against what is
 * computed here independently, in exact integer (int64) edge functions or
 * in double — never with setup's own helpers:
 *   - error paths: non-finite vertices, a full arena, bins that overflow;
 *   - snapping: image positions rounded to 8 fractional bits, to nearest,
 *     ties to even (SHADING.md §6);
 *   - the top-left rule: a pixel centre exactly on a top, left, bottom or
 *     right edge (rows [row0, row1), columns, the cull and, rasterised, the
 *     pixels);
 *   - the canonical rotation: one record whatever the vertex order;
 *   - culling: back faces, zero area (also after snapping), no pixel centre;
 *   - the guard band (setup.h): its size, a triangle inside it takes the
 *     fast path, one beyond it goes to the clipper, records stay within
 *     ±GUARD_PIXELS;
 *   - the depth plane: reversed-Z d at the vertices (1 at near, 0 at far or
 *     at infinity), affine in the image;
 *   - setup_bin: each record once per band it touches, in order, for band
 *     heights of every kind up to the largest image;
 *   - the batched front end (setup_kernel.h) on every ISA this CPU runs
 *     (the others named and skipped): meshes of thousands of hostile
 *     triangles (sub-pixel, slivers, zero area, one-pixel boxes and pixel
 *     centres on edges, boxes about RASTER_SMALL, the guard band's edge,
 *     near and far planes, non-finite, beyond one plane; grids of shared
 *     vertices; perspective around the eye), single- and double-sided,
 *     with and without tints, in one call and cut into calls (every tail
 *     length), and into arenas too small — the same records, attributes,
 *     order and counters as the scalar path run on each triangle alone,
 *     whose fast-path triangles are classified here (int64, covers()).
 *
 * The camera is orthographic with an identity view, 64 × 64 pixels and
 * ymag 32, so a view-space (x, y) is the image point (x + 32, 32 − y)
 * exactly, and a position given in 1/256 pixels is the snapped one. The
 * shading mode is Phong (its attributes need no lighting).
 */
#include "fb.h"
#include "light.h"
#include "raster.h"
#include "setup.h"
#include "support.h"
#include "xform.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

enum { W = 64, H = 64 };
#define ZNEAR 1.0f
#define ZFAR 9.0f

static const illum_material MAT = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.6f, 0.5f, 0.4f},
                                   .ks = {0.3f, 0.3f, 0.3f}, .shininess = 20};

/* ---- Running setup ------------------------------------------------------ */

static illum_camera ortho_camera(void) {
    illum_camera c = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = H / 2.0f, .znear = ZNEAR,
                      .zfar = ZFAR};
    c.view[0] = c.view[5] = c.view[10] = c.view[15] = 1.0f;
    return c;
}

typedef struct frame {
    xform_view view;
    tri_arena arena;
    setup_stats stats;
    illum_result result;
    size_t attr_size;
} frame;

/* How a mesh is set up: ISA (DEFAULT: the best this CPU runs), vertex
 * normals (NULL: none), vertex colours carried as Phong tints, and the calls: cuts[0 … ncuts) are the
 * triangles where one call of setup_triangles ends and the next begins
 * (none: one call for all). */
typedef struct how {
    illum_isa isa;
    const float *normals, *colors;
    const uint32_t *cuts;
    int ncuts;
} how;

/* Sets up triangles idx (ntri) of view-space positions pos (nv) into a new
 * arena of cap records, as h says (NULL: one call, the best ISA); the
 * transformed vertices into xv when it is not NULL (the caller frees). */
static void frame_setup(frame *f, const illum_camera *cam, const float *pos, uint32_t nv,
                        const uint32_t *idx, uint32_t ntri, bool double_sided, size_t cap,
                        const how *h, xform_verts *xv_out) {
    static const how best = {0};
    if (!h) h = &best;
    memset(f, 0, sizeof *f);
    xform_view_init(cam, W, H, &f->view);
    scene_mesh m = {.positions = (float *)pos, .normals = (float *)h->normals, .colors = (float *)h->colors,
                    .indices = (uint32_t *)idx, .vertex_count = nv, .triangle_count = ntri};
    m.transform[0] = m.transform[5] = m.transform[10] = m.transform[15] = 1.0f;
    xform_mesh xm;
    xform_mesh_init(&f->view, &m, &xm);
    xform_verts xv = {0};
    assert_true(xform_verts_reserve(&xv, nv, false, NULL));
    xform_vertices(&f->view, &xm, &m, 0, nv, &xv);
    const mode_row *mode = mode_of(ILLUM_SHADING_PHONG, false);
    f->attr_size = mode_attr_size(mode, h->colors != NULL, false);
    f->arena.cap = cap;
    f->arena.tris = calloc(cap + 1, sizeof(tri));
    f->arena.attrs = calloc(cap + 1, f->attr_size);
    assert_non_null(f->arena.tris), assert_non_null(f->arena.attrs);
    illum_material mat = MAT;
    mat.double_sided = double_sided;
    setup_ctx ctx = {.view = &f->view, .mode = mode, .tints = h->colors != NULL, .materials = &mat,
                     .out = &f->arena, .isa = h->isa};
    uint32_t first = 0;
    f->result = ILLUM_OK;
    for (int c = 0; c <= h->ncuts && f->result == ILLUM_OK; c++) {
        uint32_t end = c < h->ncuts ? h->cuts[c] : ntri;
        f->result = setup_triangles(&ctx, &m, &xm, &xv, first, end);
        first = end;
    }
    f->stats = ctx.stats;
    if (xv_out) *xv_out = xv;
    else xform_verts_free(&xv, NULL);
}

static void frame_run(frame *f, const illum_camera *cam, float *pos, uint32_t nv, uint32_t *idx,
                      uint32_t ntri, bool double_sided, size_t cap) {
    frame_setup(f, cam, pos, nv, idx, ntri, double_sided, cap, NULL, NULL);
}

static void frame_free(frame *f) {
    free(f->arena.tris);
    free(f->arena.attrs);
}

static const attr_phong *phong(const frame *f, size_t i) {
    return (const attr_phong *)(f->arena.attrs + i * f->attr_size);
}

/* One triangle given in image coordinates, 1/256 pixels (X, Y), at view
 * depths z: the orthographic camera puts it there exactly. */
static void frame_image(frame *f, const int64_t X[3], const int64_t Y[3], const float z[3],
                        bool double_sided) {
    float pos[9];
    for (int k = 0; k < 3; k++) {
        pos[3 * k] = (float)((double)X[k] / 256.0 - W / 2.0);
        pos[3 * k + 1] = (float)(H / 2.0 - (double)Y[k] / 256.0);
        pos[3 * k + 2] = z ? z[k] : -5.0f;
        assert_true((double)pos[3 * k] == (double)X[k] / 256.0 - W / 2.0); /* exact */
    }
    uint32_t idx[3] = {0, 1, 2};
    illum_camera cam = ortho_camera();
    frame_run(f, &cam, pos, 3, idx, 1, double_sided, SETUP_MAX_RECORDS_PER_TRIANGLE);
}

/* ---- What the records must be, computed here ---------------------------- */

/* Twice the signed area in image coordinates (y down): > 0 clockwise on
 * the screen, which is a back face (counter-clockwise in NDC is front). */
static int64_t area2(const int64_t X[3], const int64_t Y[3]) {
    return (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
}

/* Is the centre (px, py) (1/256 pixels) covered, by SHADING.md §6 in
 * geometric terms: strictly inside every edge, or on an edge that is a top
 * edge (horizontal, the interior below it: larger y) or a left edge (the
 * interior to its right). n is each edge's normal towards the interior. */
static bool covers(const int64_t X[3], const int64_t Y[3], int64_t px, int64_t py) {
    if (area2(X, Y) == 0) return false;
    for (int k = 0; k < 3; k++) {
        int a = k, b = (k + 1) % 3, c = (k + 2) % 3;
        int64_t nx = -(Y[b] - Y[a]), ny = X[b] - X[a];
        if (nx * (X[c] - X[a]) + ny * (Y[c] - Y[a]) < 0) nx = -nx, ny = -ny;
        int64_t s = nx * (px - X[a]) + ny * (py - Y[a]);
        if (s < 0) return false;
        if (s == 0 && !(nx > 0 || (nx == 0 && ny > 0))) return false;
    }
    return true;
}

/* The covered pixel centres of a W × H image into mask (may be NULL);
 * their count. */
static int coverage(const int64_t X[3], const int64_t Y[3], unsigned char *mask) {
    int n = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            bool c = covers(X, Y, 256 * x + 128, 256 * y + 128);
            if (mask) mask[y * W + x] = c;
            n += c;
        }
    return n;
}

/* Rasterises records [first, end) of f alone, adding to count per pixel. */
static void raster_count(const frame *f, size_t first, size_t end, int *count) {
    fb b;
    assert_int_equal(fb_init(&b, W, H, &(fb_layout){.z = false}, NULL), ILLUM_OK);
    for (size_t i = first; i < end; i++) {
        fb_clear_rows(&b, 0, H);
        raster_tri(&f->arena.tris[i], 0, 0, H, &b);
        for (int p = 0; p < W * H; p++) count[p] += b.id[p] != FB_EMPTY;
    }
    fb_free(&b, NULL);
}

/* The pixel rows (or columns) whose centres lie in [lo, hi): a centre on
 * the top (left) of the box is in, on the bottom (right) out; clamped to
 * the image. */
static void centre_span(int64_t lo, int64_t hi, int n, int32_t *first, int32_t *end) {
    *first = *end = -1;
    for (int r = 0; r < n; r++) {
        int64_t c = 256 * (int64_t)r + 128;
        if (c >= lo && c < hi) {
            if (*first < 0) *first = r;
            *end = r + 1;
        }
    }
}

/* The centres' box of a triangle: rows [b[0], b[1]), columns [b[2], b[3])
 * (−1 where none). */
static void centre_box(const int64_t X[3], const int64_t Y[3], int32_t b[4]) {
    int64_t xlo = X[0], xhi = X[0], ylo = Y[0], yhi = Y[0];
    for (int k = 1; k < 3; k++) {
        xlo = X[k] < xlo ? X[k] : xlo, xhi = X[k] > xhi ? X[k] : xhi;
        ylo = Y[k] < ylo ? Y[k] : ylo, yhi = Y[k] > yhi ? Y[k] : yhi;
    }
    centre_span(ylo, yhi, H, &b[0], &b[1]);
    centre_span(xlo, xhi, W, &b[2], &b[3]);
}

/* A record of a triangle wholly on the fast path: its vertices are the
 * snapped X, Y, oriented (edge function < 0), least (y, x) first; its box
 * is the centres' rows and columns; rasterised, it covers exactly the
 * centres covers() says. */
static void check_record(const tri *t, const int64_t X[3], const int64_t Y[3]) {
    int64_t RX[3] = {t->x[0], t->x[1], t->x[2]}, RY[3] = {t->y[0], t->y[1], t->y[2]};
    assert_true(area2(RX, RY) < 0);
    for (int k = 1; k < 3; k++) assert_true(RY[0] < RY[k] || (RY[0] == RY[k] && RX[0] < RX[k]));
    for (int k = 0; k < 3; k++) { /* the same vertices */
        int found = 0;
        for (int j = 0; j < 3; j++) found += RX[j] == X[k] && RY[j] == Y[k];
        assert_int_equal(found, 1);
    }
    int32_t b[4];
    centre_box(X, Y, b);
    assert_true(b[0] >= 0 && b[2] >= 0);
    assert_int_equal(t->row0, b[0]), assert_int_equal(t->row1, b[1]);
    assert_int_equal(t->col0, b[2]), assert_int_equal(t->col1, b[3]);
}

/* One fast-path triangle given in image coordinates, single- and
 * double-sided and in every vertex order: a record exactly when it is
 * front-facing (or double-sided) and covers a centre — with its box no
 * more than RASTER_SMALL pixels; a larger one may be kept and cover
 * nothing — the same record for every order, and that record covering the
 * centres covers() says. Returns the number covered. */
static int check_triangle(const int64_t X[3], const int64_t Y[3]) {
    unsigned char want[W * H];
    int n = coverage(X, Y, want);
    int32_t box[4];
    centre_box(X, Y, box);
    bool small = (int64_t)(box[1] - box[0]) * (box[3] - box[2]) <= RASTER_SMALL;
    bool front = area2(X, Y) < 0;
    tri first;
    bool have = false;
    for (int order = 0; order < 6; order++) {
        static const int perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
        int64_t PX[3], PY[3];
        for (int k = 0; k < 3; k++) PX[k] = X[perm[order][k]], PY[k] = Y[perm[order][k]];
        bool pfront = order < 3 ? front : !front && area2(X, Y) != 0;
        for (int ds = 0; ds < 2; ds++) {
            frame f;
            frame_image(&f, PX, PY, NULL, ds);
            assert_int_equal(f.result, ILLUM_OK);
            assert_int_equal(f.stats.clipped, 0);
            bool faces = pfront || (ds && area2(X, Y) != 0);
            if (!faces || (n == 0 && small)) {
                if (f.arena.count) fail_msg("order %d ds %d: a record for %s", order, ds,
                                            faces ? "no covered centre" : "a back face");
                assert_int_equal(f.stats.front, 0);
                if (area2(X, Y) != 0 && !faces) assert_int_equal(f.stats.back, 1);
                else assert_int_equal(f.stats.empty, 1);
                frame_free(&f);
                continue;
            }
            if (n > 0 && f.arena.count != 1)
                fail_msg("order %d ds %d: %zu records for %d centres", order, ds, f.arena.count, n);
            if (f.arena.count == 0) { /* large and empty: setup may drop it */
                frame_free(&f);
                continue;
            }
            const tri *t = &f.arena.tris[0];
            check_record(t, X, Y);
            if (!have) first = *t, have = true;
            else assert_memory_equal(&first, t, sizeof first); /* canonical rotation */
            int count[W * H] = {0};
            raster_count(&f, 0, 1, count);
            for (int p = 0; p < W * H; p++)
                if (count[p] != want[p])
                    fail_msg("order %d ds %d: pixel (%d, %d) drawn %d, covered %d", order, ds, p % W,
                             p / W, count[p], want[p]);
            frame_free(&f);
        }
    }
    return n;
}

/* Pixels to 1/256 pixels. */
#define P(v) ((int64_t)llround((v) * 256.0))

/* ---- Error paths ---------------------------------------------------------- */

static void nonfinite_full_arena_and_full_bins(void **state) {
    (void)state;
    /* A non-finite vertex drops the triangle (stats.nonfinite), whatever
     * the other two. */
    const float bad[] = {NAN, INFINITY, -INFINITY};
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 3; c++) {
            float pos[9] = {-20, 20, -5, 20, 20, -5, 0, -20, -5};
            pos[3 * k + c] = bad[(k + c) % 3];
            uint32_t idx[3] = {0, 1, 2};
            frame f;
            illum_camera cam = ortho_camera();
            frame_run(&f, &cam, pos, 3, idx, 1, true, 4);
            assert_int_equal(f.result, ILLUM_OK);
            assert_int_equal(f.stats.nonfinite, 1);
            assert_int_equal(f.arena.count, 0);
            assert_int_equal(f.stats.front + f.stats.back + f.stats.empty + f.stats.outside, 0);
            frame_free(&f);
        }
    /* A full arena: ILLUM_OUT_OF_MEMORY, what was appended stays valid (the
     * record of the first triangle alone). */
    float pos[] = {-20, 20, -5, -20, -20, -5, 20, 20, -5, 20, -20, -5};
    uint32_t idx[] = {0, 1, 2, 2, 1, 3};
    illum_camera cam = ortho_camera();
    frame one, full;
    frame_run(&one, &cam, pos, 4, idx, 1, false, 4);
    frame_run(&full, &cam, pos, 4, idx, 2, false, 1);
    assert_int_equal(one.result, ILLUM_OK);
    assert_int_equal(one.arena.count, 1);
    assert_int_equal(full.result, ILLUM_OUT_OF_MEMORY);
    assert_int_equal(full.arena.count, 1);
    assert_memory_equal(&one.arena.tris[0], &full.arena.tris[0], sizeof(tri));
    assert_memory_equal(phong(&one, 0), phong(&full, 0), sizeof(attr_phong));
    /* Bins without room: false, nothing appended. */
    uint32_t offs[9], index[4] = {7, 7, 7, 7};
    tri_bins bins = {.index = index, .count = 0, .cap = 1};
    one.arena.tris[0].row0 = 0, one.arena.tris[0].row1 = 64; /* 8 bands of 8 */
    assert_false(setup_bin(&one.arena, 0, 1, 8, 8, offs, &bins));
    assert_int_equal(bins.count, 0);
    assert_int_equal(index[0], 7);
    bins.cap = 4; /* 4 bands of 16: it fits */
    assert_true(setup_bin(&one.arena, 0, 1, 16, 4, offs, &bins));
    assert_int_equal(bins.count, 4);
    frame_free(&one);
    frame_free(&full);
}

/* ---- Snapping --------------------------------------------------------------- */

/* Image positions at 1/512 and 1/1024 of a pixel: rounded to the nearest
 * 1/256, ties to even, in x and in y, on both sides of 0. */
static void snapping_to_nearest_even(void **state) {
    (void)state;
    /* n / 1024 pixels → the expected 1/256 units, computed in integers:
     * q = n / 4 rounded to nearest, ties (n ≡ 2 mod 4) to even. */
    const int64_t ns[] = {4 * 2560 + 2, 4 * 2561 + 2, 4 * 2560 + 1, 4 * 2560 + 3, 4 * 2561 + 1,
                          4 * 2561 + 3, -2, -6, -10, -4 * 300 - 2, -4 * 301 - 2, -4 * 300 - 1,
                          -4 * 300 - 3};
    for (size_t i = 0; i < sizeof ns / sizeof *ns; i++) {
        int64_t n = ns[i], q = n >= 0 ? n / 4 : -((-n) / 4), r = n - 4 * q; /* r in (−4, 4) */
        int64_t want = q;
        if (r == 2 || r == -2) want = q % 2 == 0 ? q : q + (r > 0 ? 1 : -1);
        else if (r == 3) want = q + 1;
        else if (r == -3) want = q - 1;
        for (int axis = 0; axis < 2; axis++) {
            /* one vertex at n/1024 pixels on this axis, the others well inside */
            double v = (double)n / 1024.0;
            float pos[9] = {0, 0, -5, 0, 0, -5, 0, 0, -5};
            double img[3][2] = {{10, 12}, {50, 20}, {30, 50}};
            img[0][axis] = v;
            for (int k = 0; k < 3; k++) {
                pos[3 * k] = (float)(img[k][0] - W / 2.0);
                pos[3 * k + 1] = (float)(H / 2.0 - img[k][1]);
                assert_true((double)pos[3 * k] + W / 2.0 == img[k][0]);
                assert_true(H / 2.0 - (double)pos[3 * k + 1] == img[k][1]);
            }
            uint32_t idx[3] = {0, 2, 1};
            illum_camera cam = ortho_camera();
            frame f;
            frame_run(&f, &cam, pos, 3, idx, 1, true, 4);
            assert_int_equal(f.arena.count, 1);
            assert_int_equal(f.stats.clipped, 0);
            const tri *t = &f.arena.tris[0];
            int found = 0;
            for (int k = 0; k < 3; k++) {
                int64_t got = axis ? t->y[k] : t->x[k], other = axis ? t->x[k] : t->y[k];
                if (other == P(img[0][1 - axis])) {
                    found++;
                    if (got != want)
                        fail_msg("%s = %lld/1024 px: snapped to %lld/256, want %lld", axis ? "y" : "x",
                                 (long long)n, (long long)got, (long long)want);
                }
            }
            assert_int_equal(found, 1);
            frame_free(&f);
        }
    }
}

/* ---- The top-left rule -------------------------------------------------- */

/* A pixel centre exactly on an edge of each kind: top and left edges take
 * it, bottom and right ones do not — in the box (rows [row0, row1),
 * columns), in the cull of one-pixel triangles, and rasterised. */
static void top_left_rule(void **state) {
    (void)state;
    struct {
        const char *what;
        double v[3][2];
        int row0, row1, col0, col1; /* the box (−1: not checked) */
        int covered;                /* −1: not checked */
    } cases[] = {
        {"top edge on centres of row 10", {{2, 10.5}, {20, 10.5}, {11, 20.2}}, 10, 20, 2, 20, -1},
        {"bottom edge on centres of row 20", {{11, 4.2}, {2, 20.5}, {20, 20.5}}, 4, 20, 2, 20, -1},
        {"left edge on centres of column 5", {{5.5, 2.2}, {5.5, 30.2}, {20.2, 16.2}}, 2, 30, 5, 20, -1},
        {"right edge on centres of column 25", {{25.5, 2.2}, {25.5, 30.2}, {10.2, 16.2}}, 2, 30, 10, 25, -1},
        /* the diagonal through the centres (k + ½, k + ½): the interior on
         * its right (a left edge), then on its left (a right edge) */
        {"diagonal left edge", {{0.5, 0.5}, {30.5, 0.5}, {30.5, 30.5}}, 0, 30, 0, 30, 30 * 31 / 2},
        {"diagonal right edge", {{0.5, 0.5}, {30.5, 30.5}, {0.5, 30.5}}, 0, 30, 0, 30, 30 * 29 / 2},
        /* one-pixel triangles about the centre (10.5, 10.5) */
        {"tiny, centre on its left edge", {{10.5, 10.25}, {10.5, 10.75}, {10.75, 10.5}}, 10, 11, 10, 11, 1},
        {"tiny, centre on its right edge", {{10.5, 10.25}, {10.5, 10.75}, {10.25, 10.5}}, -1, -1, -1, -1, 0},
        {"tiny, centre on its top edge", {{10.25, 10.5}, {10.75, 10.5}, {10.5, 10.75}}, 10, 11, 10, 11, 1},
        {"tiny, centre on its bottom edge", {{10.25, 10.5}, {10.75, 10.5}, {10.5, 10.25}}, -1, -1, -1, -1, 0},
        /* on the vertex joining a top and a left edge: in; a bottom and a right: out */
        {"tiny, centre on its top-left vertex", {{10.5, 10.5}, {10.9, 10.5}, {10.5, 10.9}}, 10, 11, 10, 11, 1},
        {"tiny, centre on its bottom-right vertex", {{10.5, 10.5}, {10.1, 10.5}, {10.5, 10.1}}, -1, -1, -1, -1, 0},
        /* a sliver beside the diagonal of centres, its box 3 × 3 pixels
         * (the cull through raster_covers_any) */
        {"sliver, no centre in a 3 x 3 box", {{10.3, 10.1}, {12.9, 12.7}, {12.95, 12.65}}, -1, -1, -1, -1, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        int64_t X[3], Y[3];
        for (int k = 0; k < 3; k++) X[k] = P(cases[i].v[k][0]), Y[k] = P(cases[i].v[k][1]);
        int n = check_triangle(X, Y);
        if (cases[i].covered >= 0 && n != cases[i].covered)
            fail_msg("%s: %d centres covered, want %d", cases[i].what, n, cases[i].covered);
        if (cases[i].row0 < 0) continue;
        frame f;
        frame_image(&f, X, Y, NULL, true);
        if (f.arena.count != 1) fail_msg("%s: %zu records", cases[i].what, f.arena.count);
        const tri *t = &f.arena.tris[0];
        if (t->row0 != cases[i].row0 || t->row1 != cases[i].row1 || t->col0 != cases[i].col0 ||
            t->col1 != cases[i].col1)
            fail_msg("%s: rows [%d, %d) columns [%d, %d)", cases[i].what, t->row0, t->row1, t->col0,
                     t->col1);
        frame_free(&f);
    }
    /* The centres on the shared diagonal belong to exactly one of the two. */
    int64_t AX[3] = {P(0.5), P(30.5), P(30.5)}, AY[3] = {P(0.5), P(0.5), P(30.5)};
    int64_t BX[3] = {P(0.5), P(30.5), P(0.5)}, BY[3] = {P(0.5), P(30.5), P(30.5)};
    for (int k = 0; k < 30; k++) {
        int64_t c = 256 * k + 128;
        assert_true(covers(AX, AY, c, c) != covers(BX, BY, c, c));
    }
}

/* The centres on an edge of a triangle (inside or on all three edges, on
 * one at least). */
static int on_edge(const int64_t X[3], const int64_t Y[3]) {
    if (area2(X, Y) == 0) return 0;
    int n = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int64_t px = 256 * x + 128, py = 256 * y + 128;
            bool in = true, on = false;
            for (int k = 0; k < 3; k++) {
                int a = k, b = (k + 1) % 3, c = (k + 2) % 3;
                int64_t e = (X[b] - X[a]) * (py - Y[a]) - (Y[b] - Y[a]) * (px - X[a]);
                int64_t ec = (X[b] - X[a]) * (Y[c] - Y[a]) - (Y[b] - Y[a]) * (X[c] - X[a]);
                in = in && (e == 0 || (e > 0) == (ec > 0));
                on = on || e == 0;
            }
            n += in && on;
        }
    return n;
}

/* Small random triangles on a grid of quarter pixels (centres and edges
 * meet often) and larger ones: check_triangle on each. */
static void random_small_triangles(void **state) {
    (void)state;
    uint64_t rng = 0x5e7u;
    int covered = 0, empty = 0, ties = 0;
    for (int i = 0; i < 400; i++) {
        int64_t X[3], Y[3];
        double ext = i % 4 == 3 ? 24.0 : 3.0, unit = i % 2 ? 64.0 : 1.0;
        for (int k = 0; k < 3; k++) {
            X[k] = (int64_t)(8 * 256 + floor(support_rand(&rng) * ext * 256 / unit) * unit);
            Y[k] = (int64_t)(8 * 256 + floor(support_rand(&rng) * ext * 256 / unit) * unit);
        }
        int n = check_triangle(X, Y);
        ties += on_edge(X, Y);
        covered += n > 0, empty += n == 0;
    }
    assert_true(covered > 100 && empty > 50 && ties > 50);
}

/* ---- Canonical rotation ----------------------------------------------------- */

/* Ties of the least vertex: two vertices on the top row — the one of least
 * x is v0; the record is the same for all six orders (double-sided). */
static void canonical_rotation(void **state) {
    (void)state;
    const double tris[][3][2] = {
        {{20, 5}, {8, 5}, {14, 30}},      /* flat top: (8, 5) first */
        {{8, 30}, {20, 30}, {14, 5}},     /* flat bottom */
        {{3.3, 7.7}, {40.1, 2.9}, {22.6, 50.05}},
        {{60, 60}, {1, 33}, {33, 1}},
    };
    for (size_t i = 0; i < sizeof tris / sizeof *tris; i++) {
        int64_t X[3], Y[3];
        for (int k = 0; k < 3; k++) X[k] = P(tris[i][k][0]), Y[k] = P(tris[i][k][1]);
        assert_true(check_triangle(X, Y) > 20);
        frame f;
        frame_image(&f, X, Y, NULL, true);
        const tri *t = &f.arena.tris[0];
        if (i == 0) assert_true(t->x[0] == P(8) && t->y[0] == P(5));
        frame_free(&f);
    }
}

/* ---- Culling ------------------------------------------------------------------ */

/* Back faces of a single-sided material go (stats.back); double-sided ones
 * make the record of the front face, their normal turned to the viewer.
 * Zero area goes (stats.empty): collinear, coincident, and distinct in view
 * space but one point once snapped. */
static void back_faces_and_zero_area(void **state) {
    (void)state;
    int64_t X[3] = {P(10), P(40), P(20)}, Y[3] = {P(10), P(15), P(40)}; /* clockwise on screen: back */
    int64_t FX[3] = {X[0], X[2], X[1]}, FY[3] = {Y[0], Y[2], Y[1]};
    assert_true(area2(X, Y) > 0 && area2(FX, FY) < 0);
    frame back, back2, front;
    frame_image(&back, X, Y, NULL, false);
    frame_image(&back2, X, Y, NULL, true);
    frame_image(&front, FX, FY, NULL, false);
    assert_int_equal(back.arena.count, 0);
    assert_int_equal(back.stats.back, 1);
    assert_int_equal(back2.arena.count, 1);
    assert_int_equal(front.arena.count, 1);
    assert_int_equal(front.stats.back + back2.stats.back, 0);
    assert_memory_equal(&back2.arena.tris[0], &front.arena.tris[0], sizeof(tri));
    for (int j = 0; j < 3; j++) { /* facing the viewer (+Z in view space) both */
        assert_true(phong(&front, 0)->nrm[j][2] > 0.999f);
        assert_true(phong(&back2, 0)->nrm[j][2] > 0.999f);
    }
    frame_free(&back), frame_free(&back2), frame_free(&front);

    const double degenerate[][3][2] = {
        {{10, 10}, {20, 20}, {40, 40}},          /* collinear */
        {{10, 10}, {10, 10}, {40, 12}},          /* two coincident */
        {{30, 30}, {30, 30}, {30, 30}},          /* one point */
        {{10, 10}, {10 + 1.0 / 1024, 40}, {10 - 1.0 / 1024, 25}}, /* collinear once snapped */
    };
    for (size_t i = 0; i < sizeof degenerate / sizeof *degenerate; i++)
        for (int ds = 0; ds < 2; ds++) {
            float pos[9];
            for (int k = 0; k < 3; k++) {
                pos[3 * k] = (float)(degenerate[i][k][0] - W / 2.0);
                pos[3 * k + 1] = (float)(H / 2.0 - degenerate[i][k][1]);
                pos[3 * k + 2] = -5.0f;
            }
            uint32_t idx[3] = {0, 1, 2};
            illum_camera cam = ortho_camera();
            frame f;
            frame_run(&f, &cam, pos, 3, idx, 1, ds, 4);
            if (f.arena.count || f.stats.empty != 1) fail_msg("degenerate %zu: %zu records", i, f.arena.count);
            frame_free(&f);
        }
}

/* ---- The guard band ----------------------------------------------------------- */

static void guard_band(void **state) {
    (void)state;
    /* Its size (setup.h): image points within ±(GUARD_PIXELS − 1), and an
     * image of 16384 pixels has ≥ 16384 pixels of band on every side. */
    double gx, gy;
    fixed_guard_band(W, H / 2, &gx, &gy);
    assert_true(gx == 2.0 * (GUARD_PIXELS - 1) / W - 1.0);
    assert_true(gy == 2.0 * (GUARD_PIXELS - 1) / (H / 2) - 1.0);
    assert_true((gx + 1.0) * W / 2 == GUARD_PIXELS - 1);
    fixed_guard_band(16384, 16384, &gx, &gy);
    assert_true((gx - 1.0) * 16384 / 2 >= 16383.0 && (gy - 1.0) * 16384 / 2 >= 16383.0);
    assert_true((int64_t)GUARD_PIXELS * FIXED_ONE <= (1 << 23)); /* |X|, |Y| ≤ 2^23 */

    /* A vertex on the band's edge takes the fast path, snapped where it is;
     * 1/256 pixel beyond it, the triangle goes to the clipper. */
    const double edge = GUARD_PIXELS - 1;
    for (int axis = 0; axis < 2; axis++)
        for (int beyond = 0; beyond < 2; beyond++) {
            int64_t X[3] = {P(10), P(50), P(30)}, Y[3] = {P(10), P(12), P(50)};
            int64_t far = P(edge) + beyond;
            if (axis == 0) X[1] = far;
            else Y[2] = far;
            if (area2(X, Y) > 0) { /* front-facing */
                int64_t t = X[1];
                X[1] = X[2], X[2] = t;
                t = Y[1], Y[1] = Y[2], Y[2] = t;
            }
            frame f;
            frame_image(&f, X, Y, NULL, false);
            assert_int_equal(f.result, ILLUM_OK);
            assert_int_equal(f.stats.clipped, (uint64_t)beyond);
            if (f.arena.count < 1) fail_msg("axis %d beyond %d: no record (back %llu empty %llu outside %llu front %llu)", axis, beyond, (unsigned long long)f.stats.back, (unsigned long long)f.stats.empty, (unsigned long long)f.stats.outside, (unsigned long long)f.stats.front);
            if (!beyond) check_record(&f.arena.tris[0], X, Y);
            for (size_t i = 0; i < f.arena.count; i++)
                for (int k = 0; k < 3; k++) {
                    const tri *t = &f.arena.tris[i];
                    if (llabs(t->x[k]) > P(edge) + 1 || llabs(t->y[k]) > P(edge) + 1)
                        fail_msg("axis %d beyond %d: record %zu vertex (%d, %d)", axis, beyond, i, t->x[k], t->y[k]);
                }
            frame_free(&f);
        }

    /* Far beyond the band on every side: clipped to it, every record inside
     * ±GUARD_PIXELS, and the fan covers each centre the original triangle
     * covers exactly once (where no rounding of the clipped vertices can
     * decide: centres 0.01 pixel or more from its edges). */
    const double big[][3][2] = {
        {{-1e6, -1e6}, {-1e6, 1e6}, {1e6, 0}},
        {{32, -3e5}, {-2e5, 2e5}, {4e5, 5e4}},
        {{20, 20}, {-1e5, 9e4}, {40, 9e5}}, /* one vertex in the image */
    };
    for (size_t i = 0; i < sizeof big / sizeof *big; i++) {
        int64_t X[3], Y[3];
        for (int k = 0; k < 3; k++) X[k] = P(big[i][k][0]), Y[k] = P(big[i][k][1]);
        if (area2(X, Y) > 0) {
            int64_t t = X[1];
            X[1] = X[2], X[2] = t;
            t = Y[1], Y[1] = Y[2], Y[2] = t;
        }
        frame f;
        frame_image(&f, X, Y, NULL, false);
        assert_int_equal(f.result, ILLUM_OK);
        assert_int_equal(f.stats.clipped, 1);
        assert_true(f.arena.count >= 1 && f.arena.count <= SETUP_MAX_RECORDS_PER_TRIANGLE);
        for (size_t r = 0; r < f.arena.count; r++)
            for (int k = 0; k < 3; k++)
                assert_true(llabs(f.arena.tris[r].x[k]) <= (int64_t)GUARD_PIXELS * FIXED_ONE &&
                            llabs(f.arena.tris[r].y[k]) <= (int64_t)GUARD_PIXELS * FIXED_ONE);
        int count[W * H] = {0};
        raster_count(&f, 0, f.arena.count, count);
        int robust = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                double px = 256.0 * x + 128, py = 256.0 * y + 128, dmin = INFINITY;
                for (int k = 0; k < 3; k++) {
                    int a = k, b = (k + 1) % 3;
                    double ex = (double)(X[b] - X[a]), ey = (double)(Y[b] - Y[a]);
                    double e = ex * (py - (double)Y[a]) - ey * (px - (double)X[a]);
                    dmin = fmin(dmin, fabs(e) / hypot(ex, ey) / 256.0);
                }
                if (dmin < 0.01) continue;
                robust++;
                int want = covers(X, Y, 256 * x + 128, 256 * y + 128);
                if (count[y * W + x] != want)
                    fail_msg("big %zu: pixel (%d, %d) drawn %d times, covered %d", i, x, y, count[y * W + x], want);
            }
        assert_true(robust > W * H / 2);
        frame_free(&f);
        /* Its back face, single-sided: clipped, then culled record by record. */
        int64_t BX[3] = {X[0], X[2], X[1]}, BY[3] = {Y[0], Y[2], Y[1]};
        frame_image(&f, BX, BY, NULL, false);
        assert_int_equal(f.stats.clipped, 1);
        assert_int_equal(f.arena.count, 0);
        assert_true(f.stats.back >= 1 && f.stats.front == 0);
        frame_free(&f);
    }

    /* Wholly beyond one frustum plane: rejected before the clipper. */
    int64_t X[3] = {P(70), P(80), P(75)}, Y[3] = {P(10), P(10), P(2e5)};
    frame f;
    frame_image(&f, X, Y, NULL, true);
    assert_int_equal(f.arena.count, 0);
    assert_int_equal(f.stats.outside, 1);
    assert_int_equal(f.stats.clipped, 0);
    frame_free(&f);
}

/* ---- The depth plane ---------------------------------------------------------- */

/* The plane d = z0 + zdx (px − x0) + zdy (py − y0) at a record's vertex k. */
static double plane_at(const tri *t, double px, double py) {
    return t->z0 + t->zdx * (px - t->x[0] / 256.0) + t->zdy * (py - t->y[0] / 256.0);
}

/* Orthographic: d = (z + f) / (f − n), 1 at the near plane and 0 at the
 * far one; the plane gives d at the three vertices (z0 exactly, the other
 * two within float rounding) whatever the vertex order. */
static void depth_plane_orthographic(void **state) {
    (void)state;
    int64_t X[3] = {P(5), P(30), P(58)}, Y[3] = {P(6), P(60), P(20)};
    const float z[3] = {-ZNEAR, -ZFAR, -5.0f};
    for (int rot = 0; rot < 3; rot++) {
        int64_t RX[3], RY[3];
        float rz[3];
        for (int k = 0; k < 3; k++) RX[k] = X[(k + rot) % 3], RY[k] = Y[(k + rot) % 3], rz[k] = z[(k + rot) % 3];
        frame f;
        frame_image(&f, RX, RY, rz, true);
        assert_int_equal(f.arena.count, 1);
        const tri *t = &f.arena.tris[0];
        for (int j = 0; j < 3; j++) {
            int src = -1;
            for (int k = 0; k < 3; k++)
                if (t->x[j] == X[k] && t->y[j] == Y[k]) src = k;
            assert_true(src >= 0);
            double want = ((double)z[src] + ZFAR) / (ZFAR - ZNEAR);
            double got = plane_at(t, t->x[j] / 256.0, t->y[j] / 256.0);
            if (j == 0) assert_true(t->z0 == (float)want);
            if (fabs(got - want) > 1e-6) fail_msg("vertex %d: d %.9g, want %.9g", j, got, want);
            assert_true(phong(&f, 0)->inv_w[j] == 1.0f);
        }
        frame_free(&f);
    }
}

/* Perspective, finite and infinite far planes: d = n (z + f) / ((f − n)(−z)),
 * or n / (−z) at infinity — reversed-Z: 1 at the near plane, falling to 0 —
 * at each vertex, 1 / w = 1 / (−z) there (up to a power of two a record), and d is affine in the image (its
 * value at the centroid is the mean of the vertices'). */
static void depth_plane_perspective(void **state) {
    (void)state;
    const double n = 0.5, fs[] = {100.0, 0.0}, ty = 0.5;
    float pos[9] = {-0.2f, 0.2f, -0.5f, 1.5f, 1.0f, -4.0f, -6.0f, -7.0f, -20.0f};
    for (size_t fi = 0; fi < 2; fi++) {
        const double f = fs[fi];
        illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = (float)(2.0 * atan(ty)),
                            .znear = (float)n, .zfar = (float)f};
        cam.view[0] = cam.view[5] = cam.view[10] = cam.view[15] = 1.0f;
        for (int order = 0; order < 2; order++) {
            uint32_t idx[2][3] = {{0, 1, 2}, {0, 2, 1}};
            frame fr;
            frame_run(&fr, &cam, pos, 3, idx[order], 1, true, 4);
            assert_int_equal(fr.arena.count, 1);
            assert_int_equal(fr.stats.clipped, 0);
            const tri *t = &fr.arena.tris[0];
            double dsum = 0.0, cx = 0.0, cy = 0.0, scale0 = 1.0;
            for (int j = 0; j < 3; j++) {
                /* which vertex: the nearest of the projections computed here */
                int src = -1;
                double best = INFINITY;
                for (int k = 0; k < 3; k++) {
                    double w = -pos[3 * k + 2], s = 1.0 / ty;
                    double xi = (pos[3 * k] * s / w + 1.0) * W / 2, yi = (1.0 - pos[3 * k + 1] * s / w) * H / 2;
                    double dist = hypot(xi - t->x[j] / 256.0, yi - t->y[j] / 256.0);
                    if (dist < best) best = dist, src = k;
                }
                assert_true(best < 1.0 / 256);
                double z = pos[3 * src + 2];
                double want = f > 0.0 ? n * (z + f) / ((f - n) * -z) : n / -z;
                double got = plane_at(t, t->x[j] / 256.0, t->y[j] / 256.0);
                if (fabs(got - want) > 1e-6 * fmax(1.0, want))
                    fail_msg("far %g vertex %d (z %g): d %.9g, want %.9g", f, j, z, got, want);
                /* 1/w up to one power of two per record (the weights are
                 * ratios; setup scales the largest into [1, 2)) */
                const attr_phong *a = phong(&fr, 0);
                double scale = a->inv_w[j] * -z;
                if (j == 0) scale0 = scale;
                assert_true(fabs(scale / scale0 - 1.0) < 1e-6);
                assert_true(fabs(log2(scale) - round(log2(scale))) < 1e-6);
                assert_true(a->inv_w[j] < 2.0f);
                dsum += want, cx += t->x[j] / 768.0, cy += t->y[j] / 768.0;
            }
            assert_true(fabs(plane_at(t, cx, cy) - dsum / 3.0) < 1e-6);
            if (f == 0.0) assert_true(fabs(t->z0 - 1.0) < 1e-6); /* v0 at the near plane here */
            frame_free(&fr);
        }
    }
}

/* ---- Bins ----------------------------------------------------------------------- */

/* setup_bin over records [first, end): band b lists, in order, each record
 * whose rows [row0, row1) meet [b·rows, (b + 1)·rows), after what the bins
 * already held; offsets as setup.h has them. Computed here by scanning. */
static void bins_per_band(void **state) {
    (void)state;
    enum { N = 40 };
    tri t[N];
    uint64_t rng = 0xb1;
    for (int i = 0; i < N; i++) {
        memset(&t[i], 0, sizeof t[i]);
        int r0 = (int)(support_rand(&rng) * H), r1 = r0 + 1 + (int)(support_rand(&rng) * (H - r0));
        if (i == 0) r0 = 0, r1 = H;     /* every band */
        if (i == 1) r0 = 7, r1 = 8;     /* the last row of band 0 (rows 8) */
        if (i == 2) r0 = 8, r1 = 9;     /* the first of band 1 */
        if (r1 > H) r1 = H;
        t[i].row0 = r0, t[i].row1 = r1;
    }
    tri_arena a = {.tris = t, .count = N, .cap = N};
    const int band_rows[] = {8, 10, 64, 1};
    for (size_t bi = 0; bi < sizeof band_rows / sizeof *band_rows; bi++) {
        int rows = band_rows[bi], nb = (H + rows - 1) / rows;
        for (size_t first = 0; first < N; first += 13) {
            uint32_t index[N * H + 5], offs[H + 1];
            tri_bins bins = {.index = index, .count = 5, .cap = sizeof index / sizeof *index};
            for (int k = 0; k < 5; k++) index[k] = 1000u + (uint32_t)k;
            assert_true(setup_bin(&a, first, N, rows, nb, offs, &bins));
            size_t at = 5;
            for (int b = 0; b < nb; b++) {
                assert_int_equal(offs[b], at);
                for (size_t i = first; i < N; i++)
                    if (t[i].row0 < (b + 1) * rows && t[i].row1 > b * rows) {
                        if (at >= offs[b + 1] || index[at] != i)
                            fail_msg("rows %d band %d: record %zu missing", rows, b, i);
                        at++;
                    }
                assert_int_equal(offs[b + 1], at);
            }
            assert_int_equal(bins.count, at);
            for (int k = 0; k < 5; k++) assert_int_equal(index[k], 1000u + (uint32_t)k);
        }
    }
    /* A record on every row of the largest image: row r in band
     * r / rows exactly, for band heights of every kind. */
    {
        enum { ROWS = 16384 };
        tri_arena big = {.tris = calloc(ROWS, sizeof(tri)), .count = ROWS, .cap = ROWS};
        uint32_t *bindex = malloc(ROWS * sizeof *bindex), *boffs = malloc((ROWS + 1) * sizeof *boffs);
        assert_true(big.tris && bindex && boffs);
        for (int r = 0; r < ROWS; r++) big.tris[r].row0 = r, big.tris[r].row1 = r + 1;
        const int heights[] = {1, 3, 7, 10, 13, 100, 127, 1000, 4097, 16383, 16384};
        for (size_t hi = 0; hi < sizeof heights / sizeof *heights; hi++) {
            int rows = heights[hi], nb = (ROWS + rows - 1) / rows;
            tri_bins bins = {.index = bindex, .cap = ROWS};
            assert_true(setup_bin(&big, 0, ROWS, rows, nb, boffs, &bins));
            for (int b = 0; b < nb; b++) {
                uint32_t lo = (uint32_t)(b * rows), hi_ = (uint32_t)(b + 1) * (uint32_t)rows;
                if (hi_ > ROWS) hi_ = ROWS;
                if (boffs[b] != lo || boffs[b + 1] != hi_)
                    fail_msg("rows %d band %d: [%u, %u), want [%u, %u)", rows, b, boffs[b], boffs[b + 1],
                             lo, hi_);
                for (uint32_t k = lo; k < hi_; k++) assert_int_equal(bindex[k], k);
            }
        }
        free(big.tris), free(bindex), free(boffs);
    }
    /* And records from setup itself: the band of each row. */
    float pos[] = {-30, 30, -5, -30, -30, -5, 30, 30, -5, 30, -30, -5, -10, 20, -5, -10, 15, -5, 10, 20, -5};
    uint32_t idx[] = {0, 1, 2, 2, 1, 3, 4, 5, 6};
    illum_camera cam = ortho_camera();
    frame f;
    frame_run(&f, &cam, pos, 7, idx, 3, true, 8);
    assert_int_equal(f.arena.count, 3);
    uint32_t index[64], offs[9];
    tri_bins bins = {.index = index, .cap = 64};
    assert_true(setup_bin(&f.arena, 0, 3, 8, 8, offs, &bins));
    /* the quad's two (rows 2…61) in bands 0–7, the small one (rows 12…16)
     * in bands 1 and 2 */
    const uint32_t want_offs[9] = {0, 2, 5, 8, 10, 12, 14, 16, 18};
    assert_memory_equal(offs, want_offs, sizeof want_offs);
    const uint32_t band1[3] = {0, 1, 2};
    assert_memory_equal(&index[offs[1]], band1, sizeof band1);
    frame_free(&f);
}

/* ---- The batched front end: every ISA against one triangle at a time ---- */

/* A mesh made here: positions from image coordinates (pixels, exact in
 * 1/256) and view depths, random vertex normals (one in eight missing, so
 * both ways of the Phong writer run) and colours. */
typedef struct mesh {
    float *pos, *nrm, *col;
    uint32_t *idx;
    uint32_t nv, ntri;
} mesh;

enum { MESH_MAX_VERTS = 60000, MESH_MAX_TRIS = 20000 };

static void mesh_init(mesh *m) {
    memset(m, 0, sizeof *m);
    m->pos = malloc(MESH_MAX_VERTS * 3 * sizeof(float));
    m->nrm = malloc(MESH_MAX_VERTS * 3 * sizeof(float));
    m->col = malloc(MESH_MAX_VERTS * 3 * sizeof(float));
    m->idx = malloc(MESH_MAX_TRIS * 3 * sizeof(uint32_t));
    assert_true(m->pos && m->nrm && m->col && m->idx);
}

static void mesh_free(mesh *m) {
    free(m->pos), free(m->nrm), free(m->col), free(m->idx);
}

/* A vertex at view-space (x, y, z). */
static uint32_t mesh_vertex_view(mesh *m, uint64_t *rng, double x, double y, double z) {
    assert_true(m->nv < MESH_MAX_VERTS);
    float *p = &m->pos[3 * m->nv], *n = &m->nrm[3 * m->nv], *c = &m->col[3 * m->nv];
    p[0] = (float)x, p[1] = (float)y, p[2] = (float)z;
    bool none = support_rand(rng) < 0.125;
    for (int k = 0; k < 3; k++) {
        n[k] = none ? 0.0f : (float)(2.0 * support_rand(rng) - 1.0);
        c[k] = (float)support_rand(rng);
    }
    return m->nv++;
}

/* A vertex at image point (x, y) of the orthographic camera (pixels, exact
 * in 1/256; NaN and ±inf allowed), view depth z. */
static uint32_t mesh_vertex(mesh *m, uint64_t *rng, double x, double y, double z) {
    if (isfinite(x) && isfinite(y))
        assert_true((float)(x - W / 2.0) == x - W / 2.0 && (float)(H / 2.0 - y) == H / 2.0 - y);
    return mesh_vertex_view(m, rng, x - W / 2.0, H / 2.0 - y, z);
}

static void mesh_tri(mesh *m, uint32_t a, uint32_t b, uint32_t c) {
    assert_true(m->ntri < MESH_MAX_TRIS);
    m->idx[3 * m->ntri] = a, m->idx[3 * m->ntri + 1] = b, m->idx[3 * m->ntri + 2] = c;
    m->ntri++;
}

/* A coordinate in [lo, hi] pixels on the lattice of 1/unit pixels. */
static double lattice(uint64_t *rng, double lo, double hi, double unit) {
    return floor((lo + support_rand(rng) * (hi - lo)) * unit) / unit;
}

/* One random triangle of a hostile family: sub-pixel, on the half-pixel
 * lattice (centres on edges and vertices), slivers, zero area, one-pixel
 * boxes, boxes about RASTER_SMALL, the guard band's edge and beyond,
 * across the near or far plane, wholly beyond one plane, non-finite. */
static void hostile_triangle(mesh *m, uint64_t *rng) {
    const double G = GUARD_PIXELS - 1;
    int kind = (int)(support_rand(rng) * 11);
    double cx = lattice(rng, -2, W + 2, 256), cy = lattice(rng, -2, H + 2, 256);
    double x[3], y[3], z[3];
    for (int k = 0; k < 3; k++) z[k] = lattice(rng, -8.5, -1.5, 64);
    double ext = 0, unit = 256;
    switch (kind) {
    case 0: ext = 1.0 / 64 + support_rand(rng) * 1.5; break;          /* sub-pixel */
    case 1: ext = 3, unit = 2; break;                                  /* half-pixel lattice */
    case 2: ext = 4 + support_rand(rng) * 26; break;                   /* medium and large */
    case 3: /* a one-pixel box about a centre, vertices often on its lines */
        cx = floor(cx) + 0.5, cy = floor(cy) + 0.5, ext = 0.5, unit = support_rand(rng) < 0.5 ? 4 : 256;
        break;
    default: ext = 2; break;
    }
    for (int k = 0; k < 3; k++) {
        x[k] = lattice(rng, cx - ext, cx + ext, unit);
        y[k] = lattice(rng, cy - ext, cy + ext, unit);
    }
    switch (kind) {
    case 4: { /* a sliver: the third vertex within 2/256 of the line of the others */
        double t = lattice(rng, 0, 1, 16), len = 1 + support_rand(rng) * 20;
        x[1] = x[0] + lattice(rng, -len, len, 256), y[1] = y[0] + lattice(rng, -len, len, 256);
        x[2] = x[0] + t * (x[1] - x[0]) + floor(support_rand(rng) * 5 - 2) / 256;
        y[2] = y[0] + t * (y[1] - y[0]);
        x[2] = floor(x[2] * 256) / 256, y[2] = floor(y[2] * 256) / 256;
        break;
    }
    case 5: /* zero area: a repeated vertex, or three on a line */
        if (support_rand(rng) < 0.5) x[2] = x[0], y[2] = y[0];
        else x[2] = 2 * x[1] - x[0], y[2] = 2 * y[1] - y[0];
        break;
    case 6: /* a box of 1 × 16 to 2 × 9 pixels: about RASTER_SMALL */
        x[1] = x[0] + (int)(support_rand(rng) * 18) + 0.5 * (support_rand(rng) < 0.5);
        y[1] = y[0] + (support_rand(rng) < 0.5 ? 0.25 : 1.5);
        x[2] = x[0] + lattice(rng, 0, x[1] - x[0], 4), y[2] = y[0] + lattice(rng, -0.5, 1.5, 4);
        break;
    case 7: { /* the guard band, image points [n − G, G] (fixed.h): a vertex on an
               * edge of it (fast path) or 1/256 beyond (clipped) */
        int k = (int)(support_rand(rng) * 3);
        bool low = support_rand(rng) < 0.5, beyond = support_rand(rng) < 0.5, in_x = support_rand(rng) < 0.5;
        double step = beyond ? 1.0 / 256 : 0, n = in_x ? W : H;
        double edge = low ? n - G - step : G + step;
        if (in_x) x[k] = edge;
        else y[k] = edge;
        break;
    }
    case 8: { /* across the near or the far plane, or wholly beyond the far one */
        double zs[3] = {-0.5, -9.5, -12.0};
        int which = (int)(support_rand(rng) * 3);
        if (which == 2) z[0] = z[1] = z[2] = -9.5;
        else z[(int)(support_rand(rng) * 3)] = zs[which];
        break;
    }
    case 9: /* wholly left of or below the image */
        for (int k = 0; k < 3; k++) {
            if (support_rand(rng) < 0.5) x[k] = -lattice(rng, 0.01, 6, 256);
            else x[k] = lattice(rng, 0.01, 6, 256), y[k] = H + lattice(rng, 0.01, 6, 256);
        }
        if (support_rand(rng) < 0.5) for (int k = 0; k < 3; k++) x[k] = -fabs(x[k]) - 1.0 / 256;
        break;
    case 10: { /* a non-finite coordinate */
        const double bad[3] = {NAN, INFINITY, -INFINITY};
        int k = (int)(support_rand(rng) * 3), c = (int)(support_rand(rng) * 3);
        double v = bad[(int)(support_rand(rng) * 3)];
        if (c == 0) x[k] = v;
        else if (c == 1) y[k] = v;
        else z[k] = v;
        break;
    }
    }
    uint32_t v[3];
    for (int k = 0; k < 3; k++) v[k] = mesh_vertex(m, rng, x[k], y[k], z[k]);
    mesh_tri(m, v[0], v[1], v[2]);
}

/* A jittered grid of nx × ny cells of h pixels from (x0, y0), vertices
 * shared between cells, a random diagonal a cell (test_stress's grids);
 * its triangles clockwise on the screen (back faces), or not (flip). */
static void grid_triangles(mesh *m, uint64_t *rng, double x0, double y0, int nx, int ny, double h,
                           bool flip) {
    uint32_t base = m->nv;
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            double jx = (i > 0 && i < nx) ? lattice(rng, -h / 5, h / 5, 256) : 0;
            double jy = (j > 0 && j < ny) ? lattice(rng, -h / 5, h / 5, 256) : 0;
            mesh_vertex(m, rng, floor((x0 + i * h) * 256) / 256 + jx, floor((y0 + j * h) * 256) / 256 + jy,
                        -5.0);
        }
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            uint32_t a = base + (uint32_t)(j * (nx + 1) + i), b = a + 1, c = a + (uint32_t)nx + 1, d = c + 1;
            if (flip) { uint32_t e = b; b = c, c = e; }
            if (support_rand(rng) < 0.5) mesh_tri(m, a, b, d), mesh_tri(m, a, d, c);
            else mesh_tri(m, a, b, c), mesh_tri(m, b, d, c);
        }
}

/* What a fast-path triangle must become, decided here: the counter of its
 * cull, or a record (SETUP_FRONT); from the outcodes and snapped positions
 * xform gave it, in int64 and by covers(). */
enum { SETUP_NONFINITE, SETUP_OUTSIDE, SETUP_CLIPPED, SETUP_BACK, SETUP_EMPTY, SETUP_FRONT };

static int classify(const uint8_t code[3], const int64_t X[3], const int64_t Y[3], bool double_sided) {
    if ((code[0] | code[1] | code[2]) & XFORM_NONFINITE) return SETUP_NONFINITE;
    if (code[0] & code[1] & code[2] & XFORM_FRUSTUM) return SETUP_OUTSIDE;
    if ((code[0] | code[1] | code[2]) & XFORM_NEEDS_CLIP) return SETUP_CLIPPED;
    int64_t a = area2(X, Y);
    if (a > 0 && !double_sided) return SETUP_BACK;
    if (a == 0) return SETUP_EMPTY;
    int32_t b[4];
    centre_box(X, Y, b);
    if (b[0] < 0 || b[2] < 0) return SETUP_EMPTY;
    if ((b[1] - b[0]) * (b[3] - b[2]) > RASTER_SMALL) return SETUP_FRONT; /* kept, covered or not */
    for (int r = b[0]; r < b[1]; r++)
        for (int c = b[2]; c < b[3]; c++)
            if (covers(X, Y, 256 * (int64_t)c + 128, 256 * (int64_t)r + 128)) return SETUP_FRONT;
    return SETUP_EMPTY;
}

static void stats_add(setup_stats *a, const setup_stats *b) {
    a->front += b->front, a->nonfinite += b->nonfinite, a->outside += b->outside;
    a->back += b->back, a->empty += b->empty, a->clipped += b->clipped;
}

/* Two runs wrote the same: result, counters, records and attributes, bit
 * for bit and in order. */
static void frames_equal(const frame *got, const frame *want, const char *what) {
    if (got->result != want->result) fail_msg("%s: result %d, want %d", what, got->result, want->result);
    const setup_stats *g = &got->stats, *w = &want->stats;
    if (memcmp(g, w, sizeof *g) != 0)
        fail_msg("%s: front %llu nonfinite %llu outside %llu back %llu empty %llu clipped %llu, want "
                 "%llu %llu %llu %llu %llu %llu",
                 what, (unsigned long long)g->front, (unsigned long long)g->nonfinite,
                 (unsigned long long)g->outside, (unsigned long long)g->back, (unsigned long long)g->empty,
                 (unsigned long long)g->clipped, (unsigned long long)w->front,
                 (unsigned long long)w->nonfinite, (unsigned long long)w->outside,
                 (unsigned long long)w->back, (unsigned long long)w->empty, (unsigned long long)w->clipped);
    if (got->arena.count != want->arena.count)
        fail_msg("%s: %zu records, want %zu", what, got->arena.count, want->arena.count);
    assert_int_equal(got->attr_size, want->attr_size);
    for (size_t i = 0; i < got->arena.count; i++) {
        if (memcmp(&got->arena.tris[i], &want->arena.tris[i], sizeof(tri)) != 0)
            fail_msg("%s: record %zu differs", what, i);
        if (memcmp(got->arena.attrs + i * got->attr_size, want->arena.attrs + i * want->attr_size,
                   got->attr_size) != 0)
            fail_msg("%s: attributes of record %zu differ", what, i);
    }
}

/* The records and counters of mesh m set up one triangle at a time on the
 * scalar path, each alone in a mesh of its own three vertices; each
 * fast-path triangle checked against classify() and check_record().
 * first_at[t]: the first record of triangle t (ntri + 1 entries); kinds[t]
 * what classify() says of it. */
static void one_at_a_time(const mesh *m, const illum_camera *cam, bool double_sided, const float *colors,
                          frame *out, size_t *first_at, int *kinds) {
    memset(out, 0, sizeof *out);
    size_t cap = (size_t)m->ntri * SETUP_MAX_RECORDS_PER_TRIANGLE;
    for (uint32_t t = 0; t < m->ntri; t++) {
        float pos[9], nrm[9], col[9];
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++) {
                uint32_t v = m->idx[3 * t + k];
                pos[3 * k + c] = m->pos[3 * v + c], nrm[3 * k + c] = m->nrm[3 * v + c];
                col[3 * k + c] = m->col[3 * v + c];
            }
        uint32_t idx[3] = {0, 1, 2};
        frame f;
        xform_verts xv;
        how h = {.isa = ILLUM_ISA_SCALAR, .normals = nrm, .colors = colors ? col : NULL};
        frame_setup(&f, cam, pos, 3, idx, 1, double_sided, SETUP_MAX_RECORDS_PER_TRIANGLE, &h, &xv);
        assert_int_equal(f.result, ILLUM_OK);
        if (t == 0) {
            *out = f;
            out->arena.tris = calloc(cap + 1, sizeof(tri));
            out->arena.attrs = calloc(cap + 1, f.attr_size);
            out->arena.cap = cap, out->arena.count = 0, out->stats = (setup_stats){0};
        }
        first_at[t] = out->arena.count;
        memcpy(&out->arena.tris[out->arena.count], f.arena.tris, f.arena.count * sizeof(tri));
        memcpy(out->arena.attrs + out->arena.count * f.attr_size, f.arena.attrs, f.arena.count * f.attr_size);
        out->arena.count += f.arena.count;
        stats_add(&out->stats, &f.stats);

        const int64_t X[3] = {xv.sx[0], xv.sx[1], xv.sx[2]}, Y[3] = {xv.sy[0], xv.sy[1], xv.sy[2]};
        int kind = kinds[t] = classify(xv.code, X, Y, double_sided);
        static const char *const names[6] = {"non-finite", "outside", "clipped", "back", "empty", "front"};
        const setup_stats *st = &f.stats;
        bool ok = kind == SETUP_CLIPPED ? st->clipped == 1 && st->nonfinite == 0
                                        : f.arena.count == (kind == SETUP_FRONT) &&
                                              st->front == (kind == SETUP_FRONT) &&
                                              st->nonfinite == (kind == SETUP_NONFINITE) &&
                                              st->outside == (kind == SETUP_OUTSIDE) &&
                                              st->back == (kind == SETUP_BACK) &&
                                              st->empty == (kind == SETUP_EMPTY) && st->clipped == 0;
        if (!ok)
            fail_msg("triangle %u (%s): %zu records, front %llu back %llu empty %llu", t, names[kind],
                     f.arena.count, (unsigned long long)st->front, (unsigned long long)st->back,
                     (unsigned long long)st->empty);
        if (kind == SETUP_FRONT) check_record(&f.arena.tris[0], X, Y);
        xform_verts_free(&xv, NULL);
        frame_free(&f);
    }
    first_at[m->ntri] = out->arena.count;
}

/* Every ISA this CPU runs (the others named, skipped), on the mesh as one
 * call and cut into calls at random triangles, single- and double-sided,
 * with and without tints; and with arenas too small, the records before
 * the one that does not fit and the counters of the triangles before it. */
static void batches_against_one_at_a_time(const mesh *m, const illum_camera *cam, const char *what) {
    uint64_t seed = 0xc075, *rng = &seed; /* the cuts: the same whichever ISAs run */
    for (int variant = 0; variant < 4; variant++) {
        bool ds = variant & 1;
        const float *colors = variant & 2 ? m->col : NULL;
        frame want;
        size_t *first_at = malloc((m->ntri + 1) * sizeof *first_at);
        int *kinds = malloc(m->ntri * sizeof *kinds), counts[6] = {0};
        assert_true(first_at && kinds);
        one_at_a_time(m, cam, ds, colors, &want, first_at, kinds);
        for (uint32_t t = 0; t < m->ntri; t++) counts[kinds[t]]++;
        if (variant == 0)
            print_message("%s: %u triangles: %d non-finite, %d outside, %d clipped, %d back, %d empty, "
                          "%d front\n", what, m->ntri, counts[0], counts[1], counts[2], counts[3],
                          counts[4], counts[5]);
        for (illum_isa isa = ILLUM_ISA_SCALAR; isa < ILLUM_ISA_COUNT; isa++) {
            if (!light_isa_supported(isa)) {
                if (variant == 0)
                    print_message("  %s: skipped (not on this CPU, or not in this build)\n",
                                  illum_isa_name(isa));
                continue;
            }
            char name[128];
            uint32_t cuts[64];
            int ncuts = 0;
            for (uint32_t c = 0; ncuts < 64; ncuts++) {
                c += 1 + (uint32_t)(support_rand(rng) * (support_rand(rng) < 0.5 ? 40 : 700));
                if (c >= m->ntri) break;
                cuts[ncuts] = c;
            }
            for (int cut = 0; cut < 2; cut++) {
                how h = {.isa = isa, .normals = m->nrm, .colors = colors, .cuts = cuts,
                         .ncuts = cut ? ncuts : 0};
                frame got;
                frame_setup(&got, cam, m->pos, m->nv, m->idx, m->ntri, ds, want.arena.cap, &h, NULL);
                snprintf(name, sizeof name, "%s, %s, %s%s%s", what, illum_isa_name(isa),
                         ds ? "double-sided" : "single-sided", colors ? ", tints" : "",
                         cut ? ", in calls" : "");
                frames_equal(&got, &want, name);
                frame_free(&got);
            }
            /* Arenas that fill up at the record of a fast-path triangle t:
             * the records before it, the counters of the triangles before it. */
            for (int k = 0; k < 3; k++) {
                uint32_t t = (uint32_t)(support_rand(rng) * m->ntri);
                while (t < m->ntri && kinds[t] != SETUP_FRONT) t++;
                if (t >= m->ntri) continue;
                frame full, before;
                how h = {.isa = isa, .normals = m->nrm, .colors = colors};
                frame_setup(&full, cam, m->pos, m->nv, m->idx, m->ntri, ds, first_at[t], &h, NULL);
                how hs = {.isa = ILLUM_ISA_SCALAR, .normals = m->nrm, .colors = colors};
                frame_setup(&before, cam, m->pos, m->nv, m->idx, t, ds, first_at[t], &hs, NULL);
                assert_int_equal(before.result, ILLUM_OK);
                before.result = ILLUM_OUT_OF_MEMORY;
                snprintf(name, sizeof name, "%s, %s, %s, an arena of %zu", what, illum_isa_name(isa),
                         ds ? "double-sided" : "single-sided", first_at[t]);
                frames_equal(&full, &before, name);
                frame_free(&full), frame_free(&before);
            }
        }
        free(first_at), free(kinds);
        frame_free(&want);
    }
}

static void batched_front_end(void **state) {
    (void)state;
    uint64_t rng = 0xba7c4ed;
    mesh m;
    /* hostile triangles, each alone: every lane mixes families */
    mesh_init(&m);
    for (int i = 0; i < 2500; i++) hostile_triangle(&m, &rng);
    const illum_camera ortho = ortho_camera();
    batches_against_one_at_a_time(&m, &ortho, "hostile");
    mesh_free(&m);
    /* shared vertices: grids of cells from 1/20 pixel to 3 pixels, and runs
     * of one family (whole batches alike), tails of every length */
    mesh_init(&m);
    const double cells[] = {0.05, 0.3, 0.7, 1.0, 3.0};
    for (size_t i = 0; i < sizeof cells / sizeof *cells; i++) {
        int n = (int)fmin(20.0, 40.0 / cells[i]);
        grid_triangles(&m, &rng, lattice(&rng, 0, 20, 256), lattice(&rng, 0, 20, 256), n, n / 2 + 1, cells[i],
                       i % 2 == 0);
    }
    grid_triangles(&m, &rng, 2.0, 2.0, 20, 20, 3.0, true); /* blocks of nothing but records */
    for (int i = 0; i < 700; i++) hostile_triangle(&m, &rng);
    batches_against_one_at_a_time(&m, &ortho, "grids");
    mesh_free(&m);
    /* perspective: triangles around the eye, across w = 0 and the near
     * plane, near and far, large and sub-pixel */
    mesh_init(&m);
    illum_camera persp = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 0.8f, .znear = 0.5f,
                          .zfar = 200.0f};
    persp.view[0] = persp.view[5] = persp.view[10] = persp.view[15] = 1.0f;
    for (int i = 0; i < 2000; i++) {
        double z = -0.2 - 150.0 * pow(support_rand(&rng), 3.0) + (support_rand(&rng) < 0.1 ? 2.0 : 0.0);
        double cx = (2 * support_rand(&rng) - 1) * 0.5 * fabs(z);
        double cy = (2 * support_rand(&rng) - 1) * 0.5 * fabs(z);
        double ext = pow(10.0, -3.0 + 3.5 * support_rand(&rng)) * fmax(fabs(z), 0.5);
        uint32_t v[3];
        for (int k = 0; k < 3; k++)
            v[k] = mesh_vertex_view(&m, &rng, cx + (2 * support_rand(&rng) - 1) * ext,
                                    cy + (2 * support_rand(&rng) - 1) * ext,
                                    z + (2 * support_rand(&rng) - 1) * ext);
        mesh_tri(&m, v[0], v[1], v[2]);
    }
    batches_against_one_at_a_time(&m, &persp, "perspective");
    mesh_free(&m);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(nonfinite_full_arena_and_full_bins),
        cmocka_unit_test(snapping_to_nearest_even),
        cmocka_unit_test(top_left_rule),
        cmocka_unit_test(random_small_triangles),
        cmocka_unit_test(canonical_rotation),
        cmocka_unit_test(back_faces_and_zero_area),
        cmocka_unit_test(guard_band),
        cmocka_unit_test(depth_plane_orthographic),
        cmocka_unit_test(depth_plane_perspective),
        cmocka_unit_test(bins_per_band),
        cmocka_unit_test(batched_front_end),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
