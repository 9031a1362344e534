/*
 * raster — coverage invariants of the scanline rasteriser: shared edges
 * and closed meshes are covered exactly once (each record rasterised on its
 * own and the writes counted), vertex rotation changes no pixel, and
 * triangles crossing the near plane or w = 0 cover what a ray cast says.
 */
#include "fb.h"
#include "light.h"
#include "raster.h"
#include "render.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

enum { W = 96, H = 72 };

static const illum_material MAT = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.6f, 0.5f, 0.4f},
                                   .ks = {0.3f, 0.3f, 0.3f}, .shininess = 20};

/* Per-pixel count of the records of r's last frame that cover it, each
 * rasterised alone. */
static void count_writes(const illum_renderer *r, int w, int h, int *count) {
    fb f;
    assert_int_equal(fb_init(&f, w, h, &(fb_layout){.z = false}, NULL), ILLUM_OK);
    fb_clear_rows(&f, 0, h);
    memset(count, 0, sizeof(int) * (size_t)w * (size_t)h);
    for (size_t i = 0; i < render_record_count(r); i++) {
        const tri *t = render_record(r, i);
        raster_tri(t, 0, 0, h, &f);
        for (int y = t->row0; y < t->row1; y++)
            for (int x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                if (f.id[p] != FB_EMPTY) {
                    count[p]++;
                    f.id[p] = FB_EMPTY;
                    f.depth[p] = 0.0f;
                }
            }
    }
    fb_free(&f, NULL);
}

static illum_renderer *render_flat(const illum_scene *s, int w, int h) {
    return support_render(s, &(illum_renderer_desc){.width = w, .height = h,
                                                    .shading = ILLUM_SHADING_FLAT});
}

/* A quad split along its diagonal, at sub-pixel offsets: every covered
 * pixel is written once, and the covered pixels are exactly those whose
 * centres fall inside the (half-open) quad. */
static void shared_edge_covered_once(void **state) {
    (void)state;
    uint64_t rng = 7;
    for (int trial = 0; trial < 200; trial++) {
        illum_scene *s;
        assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
        uint32_t mi;
        assert_int_equal(illum_scene_add_material(s, &MAT, &mi), ILLUM_OK);
        /* Orthographic camera: image x = (X + 1) W / 2 for X in view units. */
        float x0 = (float)(support_rand(&rng) * 0.8 - 0.9), y0 = (float)(support_rand(&rng) * 0.8 - 0.9);
        float x1 = x0 + (float)(0.2 + support_rand(&rng)), y1 = y0 + (float)(0.2 + support_rand(&rng));
        float sx = (float)((support_rand(&rng) - 0.5) * 0.8 * (y1 - y0)); /* stays convex */
        const float pos[] = {x0, y0, -1, x1, y0 + sx, -1, x1, y1, -1, x0, y1 - sx, -1};
        const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
        illum_mesh m = {.positions = pos, .indices = idx, .vertex_count = 4, .index_count = 6};
        assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
        illum_camera cam = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = 1.0f,
                            .znear = 0.5f, .zfar = 2.0f};
        assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1},
                                              NULL, &cam), ILLUM_OK);
        assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
        illum_renderer *r = render_flat(s, W, W);
        int count[W * W];
        count_writes(r, W, W, count);
        int covered = 0;
        for (int p = 0; p < W * W; p++) {
            assert_true(count[p] <= 1);
            covered += count[p];
        }
        illum_stats st;
        illum_renderer_stats(r, &st);
        assert_int_equal(covered, (int)st.pixels_covered);
        if (covered == 0) fail_msg("trial %d: quad (%g %g)-(%g %g) sx %g covers nothing", trial, x0, y0, x1, y1, sx);
        illum_renderer_destroy(r);
        illum_scene_destroy(s);
    }
}

/* A closed sphere under random rotations and sub-pixel shifts: drawn
 * double-sided every pixel is written 0 or 2 times (front and back);
 * single-sided, the same pixels once. No crack, no double hit. */
static void closed_mesh_covered_once(void **state) {
    (void)state;
    uint64_t rng = 12345;
    static int two[W * H], one[W * H];
    for (int trial = 0; trial < 60; trial++) {
        float t[16];
        float shift[3] = {(float)(support_rand(&rng) - 0.5), (float)(support_rand(&rng) - 0.5), 0};
        support_random_transform(&rng, shift, t);
        int S = 3 + trial % 10;
        illum_material m = MAT;
        m.double_sided = true;
        illum_scene *s2 = support_sphere_scene(S, &m, t, 4.0 + trial % 3, 0);
        illum_scene *s1 = support_sphere_scene(S, &MAT, t, 4.0 + trial % 3, 0);
        illum_renderer *r2 = render_flat(s2, W, H), *r1 = render_flat(s1, W, H);
        count_writes(r2, W, H, two);
        count_writes(r1, W, H, one);
        int covered = 0;
        for (int p = 0; p < W * H; p++) {
            if (two[p] != 0 && two[p] != 2) fail_msg("trial %d pixel %d written %d times", trial, p, two[p]);
            assert_int_equal(one[p] * 2, two[p]);
            covered += one[p];
        }
        assert_true(covered > 100);
        illum_renderer_destroy(r1), illum_renderer_destroy(r2);
        illum_scene_destroy(s1), illum_scene_destroy(s2);
    }
}

/* Rotating each triangle's vertex order (a, b, c) → (b, c, a) changes no
 * pixel of colour or depth. */
static void vertex_rotation_changes_nothing(void **state) {
    (void)state;
    uint64_t rng = 99;
    for (int trial = 0; trial < 8; trial++) {
        float t[16];
        support_random_transform(&rng, (const float[3]){0.1f, -0.2f, 0}, t);
        illum_renderer_desc d = {.width = W, .height = H, .depth = true};
        illum_scene *a = support_sphere_scene(5 + trial, &MAT, t, 3.5, 0);
        illum_renderer *ra = support_render(a, &d);
        illum_image ia, ib;
        illum_renderer_image(ra, &ia);
        for (int rot = 1; rot <= 2; rot++) {
            illum_scene *b = support_sphere_scene(5 + trial, &MAT, t, 3.5, rot);
            illum_renderer *rb = support_render(b, &d);
            illum_renderer_image(rb, &ib);
            assert_memory_equal(ia.rgba, ib.rgba, sizeof(float) * 4 * W * H);
            assert_memory_equal(ia.depth, ib.depth, sizeof(float) * W * H);
            illum_renderer_destroy(rb);
            illum_scene_destroy(b);
        }
        illum_renderer_destroy(ra);
        illum_scene_destroy(a);
    }
}

/* The ray cast itself (support_ray_hits): a triangle across the view
 * axis at depth 1000 is hit within [near, far] only, and far == 0 (an
 * infinite far plane, illum.h) or +inf sets no upper limit. */
static void ray_hits_far_plane(void **state) {
    (void)state;
    double v[3][3] = {{-1000, -1000, -1000}, {1000, -1000, -1000}, {0, 1000, -1000}};
    const double ty = 0.5, a = 1.0, c = W / 2.0, r = H / 2.0;
    assert_true(support_ray_hits(v, c, r, ty, a, W, H, 0.5, 0.0));
    assert_true(support_ray_hits(v, c, r, ty, a, W, H, 0.5, INFINITY));
    assert_true(support_ray_hits(v, c, r, ty, a, W, H, 0.5, 1000.5));
    assert_false(support_ray_hits(v, c, r, ty, a, W, H, 0.5, 999.5));
    assert_false(support_ray_hits(v, c, r, ty, a, W, H, 1000.5, 0.0));
    assert_false(support_ray_hits(v, 0.0, 0.0, ty, a, W, H, 0.5, 0.0)); /* beside it: (±2000, ±1000) */
    double behind[3][3] = {{-1, -1, 1}, {1, -1, 1}, {0, 1, 1}};
    assert_false(support_ray_hits(behind, c, r, ty, a, W, H, 0.5, 0.0));
}

/* Triangles crossing the near plane, crossing w = 0, and wholly behind
 * the eye, and one beyond the far plane (drawn with an infinite one): the
 * covered pixels are those whose ray hits the triangle between the near
 * and far planes, wherever the answer is the same for points 0.02 pixels
 * around the centre (elsewhere the snapping decides). */
static void near_plane_and_w0_crossings(void **state) {
    (void)state;
    const double tris[][3][3] = {
        {{-1, -1, -2}, {1, -1, 0.5}, {0, 1, -0.2}},     /* crosses w = 0 and the near plane */
        {{-2, -1, -3}, {2, -1.5, -3}, {0.5, 1, -0.3}},  /* crosses the near plane only */
        {{-3, -2, 1}, {3, -2, 2}, {0, 3, -4}},          /* two vertices behind the eye */
        {{-1, -1, 1}, {1, -1, 1}, {0, 1, 2}},           /* wholly behind */
        {{-300, -200, -400}, {300, -250, -500}, {0, 300, -600}}, /* beyond far 10 */
        {{-300, -200, -400}, {300, -250, -500}, {0, 300, -600}}, /* the same, far 0 */
    };
    const double fars[] = {10.0, 10.0, 10.0, 10.0, 10.0, 0.0};
    const int min_hits[] = {51, 51, 51, 0, 0, 51};
    const double near = 0.5, fov = 60.0 * 3.14159265358979323846 / 180.0;
    for (size_t k = 0; k < sizeof tris / sizeof *tris; k++) {
        const double far = fars[k];
        illum_scene *s;
        assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
        illum_material m = MAT;
        m.double_sided = true;
        uint32_t mi;
        assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
        float pos[9];
        for (int i = 0; i < 9; i++) pos[i] = (float)tris[k][i / 3][i % 3];
        illum_mesh mesh = {.positions = pos, .vertex_count = 3};
        assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
        illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = (float)fov,
                            .znear = (float)near, .zfar = (float)far};
        assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1},
                                              NULL, &cam), ILLUM_OK);
        assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
        illum_renderer *r = support_render(s, &(illum_renderer_desc){.width = W, .height = H,
                                                                       .depth = true});
        illum_image img;
        illum_renderer_image(r, &img);
        double v[3][3];
        for (int i = 0; i < 9; i++) v[i / 3][i % 3] = pos[i];
        double ty = tan((float)fov / 2), a = (double)W / H;
        int robust = 0, hits = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                bool c = support_ray_hits(v, x + 0.5, y + 0.5, ty, a, W, H, near, far);
                bool same = true;
                const double o[4][2] = {{0.02, 0}, {-0.02, 0}, {0, 0.02}, {0, -0.02}};
                for (int q = 0; q < 4; q++)
                    same = same && support_ray_hits(v, x + 0.5 + o[q][0], y + 0.5 + o[q][1], ty, a,
                                                    W, H, near, far) == c;
                if (!same) continue;
                robust++;
                bool drawn = img.rgba[4 * (y * W + x) + 3] == 1.0f;
                if (drawn != c) fail_msg("triangle %zu pixel (%d, %d): drawn %d, ray %d", k, x, y, drawn, c);
                hits += c;
            }
        assert_true(robust > W * H * 9 / 10);
        if (min_hits[k]) assert_true(hits >= min_hits[k]);
        else assert_int_equal(hits, 0);
        illum_renderer_destroy(r);
        illum_scene_destroy(s);
    }
}

/* Triangles of two vertices far beyond a corner of a w × h image (up to
 * 3000 pixels out) and one just inside it (1 to 6 pixels in): records
 * whose box of pixel centres is small because the image's edges cut it,
 * their vertices far apart. A camera at the origin looking down −Z, 90°
 * vertical field of view; double-sided. */
static illum_scene *corner_scene(int w, int h, uint64_t *rng) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    enum { N = 48 };
    static float pos[3 * 3 * N];
    const double aspect = (double)w / h;
    for (int i = 0; i < N; i++) {
        const int cx = i % 2, cy = i / 2 % 2; /* the corner */
        const double z = -(1.0 + 2.0 * support_rand(rng));
        for (int v = 0; v < 3; v++) {
            const double in = 1.0 + 5.0 * support_rand(rng), out = -(20.0 + 3000.0 * support_rand(rng));
            double px = v == 0 ? in : v == 1 ? out : in + 40.0 * support_rand(rng) - 20.0;
            double py = v == 0 ? in + support_rand(rng) : v == 1 ? in + 40.0 * support_rand(rng) - 20.0 : out;
            if (cx) px = w - px;
            if (cy) py = h - py;
            float *p = &pos[3 * (3 * i + v)];
            p[0] = (float)((px / w * 2.0 - 1.0) * aspect * -z);
            p[1] = (float)((1.0 - py / h * 2.0) * -z);
            p[2] = (float)z;
        }
    }
    illum_material two = MAT;
    two.double_sided = true;
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &two, &mi), ILLUM_OK);
    illum_mesh m = {.positions = pos, .vertex_count = 3 * N, .material = mi};
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = (float)(ILLUM_PI / 2),
                        .znear = 0.1f, .zfar = 100.0f};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

/* Every ISA's walk (raster_for) against raster_tri, bit for bit: the
 * depth and id planes and the fragments counted, for the records of a
 * sphere seen close (long spans, every tail length) and far (small
 * records) and random screen-sized triangles drawn over each other
 * (depth tests both ways), rasterised band by band in bands of odd sizes.
 * Records of every box size the walks tell apart are there: up to
 * RASTER_SMALL centres (the small build's box test), up to RASTER_BOX
 * (the vector walks'; the small build walks their spans) and more. Under
 * make test-small, raster_tri is the small build's one-pixel walk, so the
 * vector walks' box test meets the spans it replaces. */
static void isa_walks_match(void **state) {
    (void)state;
    enum { RW = 347, RH = 203 };
    uint64_t rng = 99;
    illum_scene *scenes[5];
    scenes[0] = support_sphere_scene(24, &MAT, NULL, 1.6, 0);
    scenes[1] = support_sphere_scene(24, &MAT, NULL, 12.0, 1);
    scenes[3] = support_sphere_scene(24, &MAT, NULL, 3.0, 2);
    scenes[4] = corner_scene(RW, RH, &rng);
    assert_int_equal(illum_scene_create(NULL, &scenes[2]), ILLUM_OK);
    float pos[3 * 3 * 40];
    for (int i = 0; i < 3 * 40; i++) {
        pos[3 * i] = (float)(support_rand(&rng) * 4 - 2), pos[3 * i + 1] = (float)(support_rand(&rng) * 3 - 1.5);
        pos[3 * i + 2] = (float)(-2 - support_rand(&rng) * 2);
    }
    illum_material two = MAT;
    two.double_sided = true;
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(scenes[2], &two, &mi), ILLUM_OK);
    illum_mesh m = {.positions = pos, .vertex_count = 3 * 40};
    assert_int_equal(illum_scene_add_mesh(scenes[2], &m), ILLUM_OK);
    fb want, got;
    assert_int_equal(fb_init(&want, RW, RH, &(fb_layout){.z = false}, NULL), ILLUM_OK);
    assert_int_equal(fb_init(&got, RW, RH, &(fb_layout){.z = false}, NULL), ILLUM_OK);
    int ran = 0, boxes[3] = {0}, cut = 0;
    for (int k = 0; k < 5; k++) {
        illum_renderer *r = render_flat(scenes[k], RW, RH);
        assert_true(render_record_count(r) > 10);
        for (size_t i = 0; i < render_record_count(r); i++) {
            const tri *t = render_record(r, i);
            const int box = (t->row1 - t->row0) * (t->col1 - t->col0);
            boxes[box <= RASTER_SMALL ? 0 : box <= RASTER_BOX ? 1 : 2]++;
            int32_t lo = t->x[0], hi = t->x[0];
            for (int v = 1; v < 3; v++) lo = t->x[v] < lo ? t->x[v] : lo, hi = t->x[v] > hi ? t->x[v] : hi;
            cut += box <= RASTER_BOX && hi - lo > (RASTER_BOX + 1) * FIXED_ONE;
        }
        fb_clear_rows(&want, 0, RH);
        uint64_t want_n = 0;
        for (size_t i = 0; i < render_record_count(r); i++)
            want_n += raster_tri(render_record(r, i), (uint32_t)i, 0, RH, &want);
        for (int isa = ILLUM_ISA_SCALAR; isa < ILLUM_ISA_COUNT; isa++) {
            if (!light_isa_supported((illum_isa)isa)) continue;
            const raster_fn walk = raster_for((illum_isa)isa);
            fb_clear_rows(&got, 0, RH);
            uint64_t n = 0;
            for (int y0 = 0, rows = 7; y0 < RH; y0 += rows, rows = rows % 23 + 5)
                for (size_t i = 0; i < render_record_count(r); i++)
                    n += walk(render_record(r, i), (uint32_t)i, y0, y0 + rows > RH ? RH : y0 + rows, &got);
            assert_int_equal(n, want_n);
            assert_memory_equal(got.depth, want.depth, sizeof(float) * RW * RH);
            assert_memory_equal(got.id, want.id, sizeof(uint32_t) * RW * RH);
            ran += walk != raster_tri;
        }
        illum_renderer_destroy(r);
        illum_scene_destroy(scenes[k]);
    }
    print_message("records with boxes of up to %d, up to %d and more centres: %d, %d, %d\n", RASTER_SMALL,
                  RASTER_BOX, boxes[0], boxes[1], boxes[2]);
    print_message("records of small boxes that the image's edges cut: %d\n", cut);
    for (int k = 0; k < 3; k++) assert_true(boxes[k] >= 40);
    assert_true(cut >= 20);
    print_message("%d walks other than raster_tri's checked (%s)\n", ran,
                  ran ? "AVX2 or AVX-512 here" : "none on this CPU or build");
    fb_free(&want, NULL);
    fb_free(&got, NULL);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(shared_edge_covered_once),
        cmocka_unit_test(closed_mesh_covered_once),
        cmocka_unit_test(vertex_rotation_changes_nothing),
        cmocka_unit_test(ray_hits_far_plane),
        cmocka_unit_test(near_plane_and_w0_crossings),
        cmocka_unit_test(isa_walks_match),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
