/*
 * render — the three shading modes against the double-precision reference
 * path (SHADING.md §2, §8): Phong per pixel within the half bound of the
 * pixel's own M and Σ_s with identical coverage; Gouraud equal to the
 * reference where pixel centres are projected vertices; flat constant over
 * each triangle. Then the frame's edge cases: empty scenes, 1 × 1 images,
 * the default camera and light, bad arguments.
 */
#include "fb.h"
#include "light.h"
#include "render.h"
#include "render_frame.h"
#include "scene.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

enum { W = 160, H = 120 };

static const illum_material MAT = {.ka = {0.2f, 0.1f, 0.1f}, .kd = {0.6f, 0.25f, 0.2f},
                                   .ks = {0.5f, 0.5f, 0.5f}, .shininess = 64};

/* The light environment of scene seen from its camera, for bounds. */
static void scene_env(const illum_scene *s, bool blinn, light_src *l, light_src_d *ld,
                      light_env *env) {
    double view[16];
    for (int i = 0; i < 16; i++) view[i] = s->camera.view[i];
    light_env_build(s, view, blinn, false, l, ld, env);
}

/* The half bound of SHADING.md §8 at view-space point p, material m
 * (support_bound: M and Σ_s there, the spot-cone and range-window terms). */
static double half_bound(const light_env *env, const double p[3], const illum_material *m, int c) {
    light_point_d pt = {.n = {0, 0, 1}, .p = {p[0], p[1], p[2]}, .shininess = m->shininess};
    for (int k = 0; k < 3; k++) pt.ka[k] = m->ka[k], pt.kd[k] = m->kd[k], pt.ks[k] = m->ks[k];
    double b[3];
    support_bound(env, &pt, ILLUM_PRECISION_HALF, b);
    return b[c];
}

static void phong_matches_reference(void **state) {
    (void)state;
    uint64_t rng = 5;
    for (int spec = 0; spec < 2; spec++) {
        float t[16];
        support_random_transform(&rng, (const float[3]){0, 0, 0}, t);
        illum_scene *s = support_sphere_scene(24, &MAT, t, 3.0, 0);
        illum_renderer_desc d = {.width = W, .height = H, .depth = true,
                                 .specular = spec ? ILLUM_SPECULAR_BLINN : ILLUM_SPECULAR_PHONG};
        illum_renderer *rf = support_render(s, &d);
        d.reference = true;
        illum_renderer *rr = support_render(s, &d);
        illum_image a, b;
        illum_renderer_image(rf, &a);
        illum_renderer_image(rr, &b);
        /* the same triangle record at every pixel (ids name a worker's slot, so
         * compare what they name) */
        const uint32_t *ia = render_ids(rf), *ib = render_ids(rr);
        for (size_t p = 0; p < (size_t)W * H; p++) {
            assert_true((ia[p] == FB_EMPTY) == (ib[p] == FB_EMPTY));
            if (ia[p] != FB_EMPTY)
                assert_memory_equal(render_record_by_id(rf, ia[p]), render_record_by_id(rr, ib[p]), sizeof(tri));
        }
        light_src l[3];
        light_src_d ld[3];
        light_env env;
        scene_env(s, spec, l, ld, &env);
        double ty = tan(s->camera.yfov / 2), asp = (double)W / H, worst = 0.0;
        int covered = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                size_t i = (size_t)y * W + x;
                assert_true(a.rgba[4 * i + 3] == b.rgba[4 * i + 3]);
                if (b.rgba[4 * i + 3] == 0.0f) continue;
                covered++;
                double z = b.depth[i];
                double p[3] = {(2.0 * (x + 0.5) / W - 1.0) * ty * asp * z,
                               (1.0 - 2.0 * (y + 0.5) / H) * ty * z, -z};
                for (int c = 0; c < 3; c++) {
                    double err = fabs((double)a.rgba[4 * i + c] - b.rgba[4 * i + c]);
                    double bound = half_bound(&env, p, &MAT, c);
                    if (!(err <= bound)) fail_msg("pixel (%d, %d) channel %d: error %g > bound %g", x, y, c, err, bound);
                    worst = fmax(worst, err / bound);
                }
            }
        assert_true(covered > W * H / 4);
        print_message("phong (%s): worst error %.3f of the half bound over %d pixels\n",
                      spec ? "blinn" : "phong", worst, covered);
        illum_renderer_destroy(rf), illum_renderer_destroy(rr);
        illum_scene_destroy(s);
    }
}

/* A height field whose vertices project exactly onto pixel centres (every
 * STEP pixels), with smooth normals. */
enum { STEP = 8, GX = W / STEP, GY = H / STEP };

static illum_scene *vertex_grid_scene(void) {
    illum_scene *s = support_sphere_scene(2, &MAT, NULL, 3.0, 0);
    /* keep its lights and camera, replace the mesh */
    s->mesh_count = 0;
    free(s->meshes[0].positions), free(s->meshes[0].normals), free(s->meshes[0].indices);
    double ty = tan(s->camera.yfov / 2), asp = (double)W / H;
    static float pos[GX * GY * 3], nrm[GX * GY * 3];
    static uint32_t idx[(GX - 1) * (GY - 1) * 6];
    for (int j = 0; j < GY; j++)
        for (int i = 0; i < GX; i++) {
            int v = j * GX + i;
            double px = i * STEP + 4.5, py = j * STEP + 4.5;
            double z = 3.0 + 0.4 * sin(0.3 * i) * cos(0.25 * j);
            double eye[3] = {(2.0 * px / W - 1.0) * ty * asp * z, (1.0 - 2.0 * py / H) * ty * z, -z};
            /* the camera is at (0, 0, 3): world = view + (0, 0, 3) */
            double n[3] = {0.3 * sin(0.5 * i), 0.2 * cos(0.4 * j), 1.0}, len = sqrt(n[0] * n[0] + n[1] * n[1] + 1.0);
            for (int c = 0; c < 3; c++) {
                pos[3 * v + c] = (float)(eye[c] + (c == 2 ? 3.0 : 0.0));
                nrm[3 * v + c] = (float)(n[c] / len);
            }
        }
    int n = 0;
    for (int j = 0; j + 1 < GY; j++)
        for (int i = 0; i + 1 < GX; i++) {
            uint32_t a = (uint32_t)(j * GX + i), b = a + 1, c = a + GX, d = c + 1;
            /* counter-clockwise seen from +Z (image rows go down) */
            idx[n++] = a, idx[n++] = c, idx[n++] = b;
            idx[n++] = b, idx[n++] = c, idx[n++] = d;
        }
    illum_mesh m = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = GX * GY,
                    .index_count = (uint32_t)n};
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
    return s;
}

static void gouraud_matches_reference_at_vertices(void **state) {
    (void)state;
    illum_scene *s = vertex_grid_scene();
    illum_renderer_desc d = {.width = W, .height = H, .shading = ILLUM_SHADING_GOURAUD};
    illum_renderer *rf = support_render(s, &d);
    d.reference = true;
    illum_renderer *rr = support_render(s, &d);
    illum_image a, b;
    illum_renderer_image(rf, &a);
    illum_renderer_image(rr, &b);
    light_src l[3];
    light_src_d ld[3];
    light_env env;
    scene_env(s, false, l, ld, &env);
    int checked = 0;
    for (int j = 0; j < GY; j++)
        for (int i = 0; i < GX; i++) {
            int x = i * STEP + 4, y = j * STEP + 4;
            size_t p = (size_t)y * W + x;
            if (a.rgba[4 * p + 3] == 0.0f) continue; /* the grid's right and bottom edges */
            const float *v = &s->meshes[0].positions[3 * (j * GX + i)];
            double pv[3] = {v[0], v[1], v[2] - 3.0};
            for (int c = 0; c < 3; c++) {
                double err = fabs((double)a.rgba[4 * p + c] - b.rgba[4 * p + c]);
                assert_true(err <= half_bound(&env, pv, &MAT, c));
            }
            /* and exactly the vertex's own colour: the reference lit there */
            light_point_d pt = {.p = {pv[0], pv[1], pv[2]}, .shininess = MAT.shininess};
            const float *n = &s->meshes[0].normals[3 * (j * GX + i)];
            for (int c = 0; c < 3; c++) {
                pt.n[c] = n[c];
                pt.ka[c] = MAT.ka[c], pt.kd[c] = MAT.kd[c], pt.ks[c] = MAT.ks[c];
            }
            double ref[3];
            light_ref(&env, &pt, ref);
            for (int c = 0; c < 3; c++) assert_true(fabs(ref[c] - b.rgba[4 * p + c]) <= 1e-5 * (1 + fabs(ref[c])));
            checked++;
        }
    assert_true(checked >= (GX - 1) * (GY - 1));
    illum_renderer_destroy(rf), illum_renderer_destroy(rr);
    illum_scene_destroy(s);
}

static void flat_constant_per_triangle(void **state) {
    (void)state;
    illum_scene *s = support_sphere_scene(10, &MAT, NULL, 3.0, 0);
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = W, .height = H,
                                                                   .shading = ILLUM_SHADING_FLAT}, &r),
                     ILLUM_OK);
    assert_int_equal(render_keep_ids(r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_image img;
    illum_renderer_image(r, &img);
    const uint32_t *ids = render_ids(r);
    /* pixels of one record (one triangle) all have its colour */
    int multi = 0;
    for (size_t p = 0; p < (size_t)W * H; p++) {
        if (ids[p] == FB_EMPTY) continue;
        for (size_t q = p + 1; q < (size_t)W * H && q < p + 4 * W; q++)
            if (ids[q] == ids[p]) {
                assert_memory_equal(&img.rgba[4 * q], &img.rgba[4 * p], 3 * sizeof(float));
                multi++;
            }
    }
    assert_true(multi > 1000);
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
}

/* Each failed check of a descriptor is one message naming its field, for
 * create and the footprint alike; the result is ILLUM_INVALID_ARGUMENT and
 * *out stays NULL. */
static void each_bad_field_is_named(void **state) {
    (void)state;
    const struct {
        illum_renderer_desc d;
        int messages;
        const char *text;
    } cases[] = {
        {{.width = -1}, 1, "renderer: width -1 out of range 1 … 16384"},
        {{.width = 16385}, 1, "renderer: width 16385 out of range 1 … 16384"},
        {{.height = 20000}, 1, "renderer: height 20000 out of range 1 … 16384"},
        {{.width = 4000, .ssaa = 5}, 1, "renderer: width × ssaa 20000 out of range 1 … 16384"},
        {{.width = 64, .height = 9000, .ssaa = 2}, 1, "renderer: height × ssaa 18000 out of range 1 … 16384"},
        {{.ssaa = 9}, 1, "renderer: ssaa 9 out of range 1 … 8"},
        {{.threads = 33}, 1, "renderer: threads 33 out of range 1 … 32"},
        {{.threads = -2}, 1, "renderer: threads -2 out of range 1 … 32"},
        {{.arena_records = 1000}, 1, "renderer: arena_records 1000 out of range 1024 … 134217727 (or 0)"},
        {{.shading = ILLUM_SHADING_COUNT}, 1, "renderer: shading 4 out of range 0 … 3"},
        {{.specular = (illum_specular)-1}, 1, "renderer: specular -1 out of range 0 …"},
        {{.precision = ILLUM_PRECISION_COUNT}, 1, "renderer: precision"},
        {{.isa = ILLUM_ISA_COUNT}, 1, "renderer: isa"},
        {{.width = 0, .height = -5, .ssaa = 10, .isa = (illum_isa)99}, 3, "renderer: height -5"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        support_log log = {0};
        illum_renderer_desc d = cases[i].d;
        d.logger = support_logger(&log);
        illum_renderer *r = (illum_renderer *)&log; /* not NULL: create must clear it */
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_INVALID_ARGUMENT);
        assert_null(r);
        if (log.errors != cases[i].messages || !strstr(log.text, cases[i].text))
            fail_msg("case %zu: %d messages, wanted %d with \"%s\":\n%s", i, log.errors,
                     cases[i].messages, cases[i].text, log.text);
        support_log again = {0};
        d.logger = support_logger(&again);
        illum_footprint fp;
        assert_int_equal(illum_renderer_footprint(&d, NULL, &fp), ILLUM_INVALID_ARGUMENT);
        assert_string_equal(again.text, log.text);
    }
    /* NULL descriptors are the defaults (illum.h) */
    illum_footprint fp;
    assert_int_equal(illum_renderer_footprint(NULL, NULL, &fp), ILLUM_OK);
    assert_true(fp.total > 0);
}

static void edge_cases(void **state) {
    (void)state;
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = -1}, &r), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = 16385}, &r), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.shading = ILLUM_SHADING_COUNT}, &r),
                     ILLUM_INVALID_ARGUMENT);
    assert_null(r);
    illum_renderer_destroy(NULL);

    /* An empty scene: nothing covered, depth +inf. */
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    r = support_render(s, &(illum_renderer_desc){.width = 8, .height = 4, .depth = true});
    illum_image img;
    illum_renderer_image(r, &img);
    for (int p = 0; p < 32; p++) {
        assert_true(img.rgba[4 * p + 3] == 0.0f && img.rgba[4 * p] == 0.0f);
        assert_true(isinf(img.depth[p]));
    }
    /* illum_render(r, NULL) is a programmer error: an assert (test_api.c) */
    illum_renderer_destroy(r);
    illum_scene_destroy(s);

    /* No camera, no light: the defaults of §5 frame the sphere; 1 × 1 too. */
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    float pos[(5 * 9) * 3], nrm[(5 * 9) * 3];
    uint32_t idx[12 * 4 * 4];
    uint32_t ni = support_uv_sphere(4, (const double[3]){10, 20, 30}, 5.0, pos, nrm, idx);
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &MAT, &mi), ILLUM_OK);
    illum_mesh m = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 45, .index_count = ni};
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
    r = support_render(s, &(illum_renderer_desc){.width = 64, .height = 48});
    illum_renderer_image(r, &img);
    int covered = 0;
    for (int p = 0; p < 64 * 48; p++) covered += img.rgba[4 * p + 3] == 1.0f;
    /* the sphere fills about (1 / 1.1)² of the shorter side's disc */
    if (!(covered > 900 && covered < 1500)) fail_msg("covered %d", covered);
    assert_true(img.rgba[4 * (24 * 64 + 32)] > 0.0f); /* lit at the centre */
    illum_renderer_destroy(r);
    r = support_render(s, &(illum_renderer_desc){.width = 1, .height = 1});
    illum_renderer_image(r, &img);
    assert_true(img.rgba[3] == 1.0f);
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
}

/* The same image, bit for bit, for any number of threads and however often
 * the records are flushed; in every mode, with depth. */
static void threads_and_flushes_change_nothing(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-12", NULL, &s), ILLUM_OK);
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
        illum_renderer_desc d = {.width = 200, .height = 120, .depth = true,
                                 .shading = (illum_shading)mode, .threads = 1};
        illum_renderer *base = support_render(s, &d);
        illum_image a, b;
        illum_renderer_image(base, &a);
        illum_stats sa, sb;
        illum_renderer_stats(base, &sa);
        assert_int_equal(sa.flushes, 1);
        for (int threads = 1; threads <= 4; threads++)
            for (size_t flush = 0; flush < 2; flush++) {
                d.threads = threads;
                illum_renderer *r;
                assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
                if (flush) render_set_flush(r, 500, 2);
                assert_int_equal(illum_render(r, s), ILLUM_OK);
                illum_renderer_image(r, &b);
                illum_renderer_stats(r, &sb);
                if (flush) assert_true(sb.flushes > 3);
                assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * 200 * 120);
                assert_memory_equal(a.depth, b.depth, sizeof(float) * 200 * 120);
                assert_int_equal(sa.fragments, sb.fragments);
                assert_int_equal(sa.triangles_front, sb.triangles_front);
                illum_renderer_destroy(r);
            }
        illum_renderer_destroy(base);
    }
    illum_scene_destroy(s);
}

/* SSAA N × N equals the box filter of the image rendered N times larger
 * (same camera: the samples are that image's pixel centres): the mean
 * colour with the background where a sample is empty, A the covered
 * fraction, Z the nearest sample; with band output too. */
static void ssaa_is_the_box_filter_of_a_larger_render(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-8", NULL, &s), ILLUM_OK);
    enum { PW = 48, PH = 27 };
    const float bg[3] = {0.25f, 0.5f, 0.75f};
    for (int n = 2; n <= 4; n += 2) {
        illum_renderer_desc big = {.width = PW * n, .height = PH * n, .depth = true,
                                   .background = {bg[0], bg[1], bg[2]}};
        illum_renderer *rb = support_render(s, &big);
        illum_renderer_desc small = {.width = PW, .height = PH, .depth = true, .ssaa = n,
                                     .background = {bg[0], bg[1], bg[2]}};
        illum_renderer *rs = support_render(s, &small);
        illum_image a, b;
        illum_renderer_image(rb, &a);
        illum_renderer_image(rs, &b);
        assert_int_equal(b.width, PW);
        int partial = 0;
        for (int y = 0; y < PH; y++)
            for (int x = 0; x < PW; x++) {
                double sum[4] = {0, 0, 0, 0}, near = INFINITY;
                for (int j = 0; j < n; j++)
                    for (int i = 0; i < n; i++) {
                        size_t q = (size_t)(y * n + j) * PW * n + (size_t)(x * n + i);
                        for (int c = 0; c < 4; c++) sum[c] += a.rgba[4 * q + c];
                        near = fmin(near, a.depth[q]);
                    }
                const float *p = &b.rgba[4 * ((size_t)y * PW + x)];
                for (int c = 0; c < 4; c++)
                    assert_true(fabs(p[c] - sum[c] / (n * n)) <= 1e-6 * (1.0 + fabs(sum[c])));
                assert_true(b.depth[(size_t)y * PW + x] == (float)near);
                partial += p[3] > 0.0f && p[3] < 1.0f;
                if (p[3] == 0.0f)
                    for (int c = 0; c < 3; c++) assert_true(p[c] == bg[c]);
            }
        assert_true(partial > 50); /* edges are antialiased */
        illum_renderer_destroy(rb), illum_renderer_destroy(rs);
    }
    illum_renderer_desc bad = {.width = 5000, .ssaa = 4};
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&bad, &r), ILLUM_INVALID_ARGUMENT); /* 20000 samples wide */
    bad = (illum_renderer_desc){.ssaa = 9};
    assert_int_equal(illum_renderer_create(&bad, &r), ILLUM_INVALID_ARGUMENT);
    illum_scene_destroy(s);
}

/* Re-rendering: one loaded scene, two cameras, against a scene per camera;
 * and lights changed between frames. */
static void rerender_matches_separate_scenes(void **state) {
    (void)state;
    illum_camera cams[2] = {{.yfov = 0.6f, .znear = 0.5f, .zfar = 50.0f},
                            {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = 3.0f, .znear = 0.5f, .zfar = 50.0f}};
    assert_int_equal(illum_camera_look_at((const float[3]){2, 3, 12}, (const float[3]){0, 0, 0}, NULL, &cams[0]), ILLUM_OK);
    assert_int_equal(illum_camera_look_at((const float[3]){-8, 1, 6}, (const float[3]){0, 0.5f, 0}, NULL, &cams[1]), ILLUM_OK);
    illum_scene *shared;
    assert_int_equal(illum_scene_generate("spheres-6", NULL, &shared), ILLUM_OK);
    illum_renderer_desc d = {.width = 96, .height = 64, .depth = true};
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    for (int k = 0; k < 2; k++) {
        assert_int_equal(illum_scene_set_camera(shared, &cams[k]), ILLUM_OK);
        assert_int_equal(illum_render(r, shared), ILLUM_OK);
        illum_scene *own;
        assert_int_equal(illum_scene_generate("spheres-6", NULL, &own), ILLUM_OK);
        assert_int_equal(illum_scene_set_camera(own, &cams[k]), ILLUM_OK);
        illum_renderer *ro = support_render(own, &d);
        illum_image a, b;
        illum_renderer_image(r, &a);
        illum_renderer_image(ro, &b);
        assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * 96 * 64);
        assert_memory_equal(a.depth, b.depth, sizeof(float) * 96 * 64);
        illum_renderer_destroy(ro);
        illum_scene_destroy(own);
    }
    /* the default camera and light, then back */
    illum_scene_clear_camera(shared);
    illum_scene_clear_lights(shared);
    assert_int_equal(illum_render(r, shared), ILLUM_OK);
    illum_scene_info info;
    illum_scene_get_info(shared, &info);
    assert_false(info.has_camera);
    assert_int_equal(info.lights, 0);
    illum_renderer_destroy(r);
    illum_scene_destroy(shared);
}

/* Emission and vertex colours (SHADING.md §9) against hand-computed pixels:
 * a quad facing an orthographic camera, one directional light straight on
 * (N·L = 1), k_s = 0, so C = tint · k_a I_a + tint · k_d + E exactly, with
 * the tint interpolated across the quad (flat: the mean of the triangle).
 * Within the pixel's own §8 bound, M = tint (k_a I_a + k_d): half class for
 * the kernel, exact for the reference path; plus the float32 rounding of
 * what follows the kernel — adding E, and Gouraud's interpolation of the
 * vertex colours (weights from 1/w in float) — 4 half-units in the last
 * place of C, 2⁻²² |C|. */
static void emission_and_vertex_colours(void **state) {
    (void)state;
    enum { QW = 64, QH = 32 };
    const float pos[12] = {-2, -1, -1, 2, -1, -1, 2, 1, -1, -2, 1, -1};
    const float nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float col[12] = {1, 0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 0}; /* red left, blue right */
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++)
        for (int ref = 0; ref < 2; ref++) {
            illum_scene *s;
            assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
            illum_material m = {.ka = {0.5f, 0.5f, 0.5f}, .kd = {0.5f, 0.5f, 0.5f}, .shininess = 8,
                                .emissive = {0.1f, 0.2f, 0.3f}};
            uint32_t mi;
            assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
            illum_mesh mesh = {.positions = pos, .normals = nrm, .colors = col, .indices = idx,
                               .vertex_count = 4, .index_count = 6};
            assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
            illum_light l = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 1,
                             .direction = {0, 0, -1}};
            assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
            illum_scene_set_ambient(s, (const float[3]){0.1f, 0.1f, 0.1f});
            illum_camera cam = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = 1.0f, .znear = 0.5f,
                                .zfar = 2.0f};
            assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1},
                                                  NULL, &cam), ILLUM_OK);
            assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
            illum_renderer *r = support_render(s, &(illum_renderer_desc){
                .width = QW, .height = QH, .shading = (illum_shading)mode, .reference = ref});
            illum_image img;
            illum_renderer_image(r, &img);
            double worst = 0.0;
            for (int y = 0; y < QH; y++)
                for (int x = 0; x < QW; x++) {
                    const float *p = &img.rgba[4 * (y * QW + x)];
                    assert_true(p[3] == 1.0f); /* the quad fills the view */
                    double t = (x + 0.5) / QW; /* 0 at the left edge, 1 at the right */
                    double tint[3] = {1 - t, 0, t};
                    if (mode == ILLUM_SHADING_FLAT) {
                        /* the triangle's mean: (0,1,2) below the diagonal has 1 red, 2 blue */
                        bool lower = (double)(QH - y - 0.5) / QH < (x + 0.5) / QW; /* under (0,0)-(1,1) */
                        double red = lower ? 1.0 / 3 : 2.0 / 3;
                        tint[0] = red, tint[2] = 1 - red;
                        if (fabs((double)(QH - y - 0.5) / QH - (x + 0.5) / QW) < 0.04) continue; /* the seam */
                    }
                    for (int c = 0; c < 3; c++) {
                        double M = tint[c] * 0.5 * 0.1 + tint[c] * 0.5, want = M + m.emissive[c];
                        double bound = ldexp(M, ref ? -20 : -12) + ldexp(fabs(want), -22);
                        if (!(fabs(p[c] - want) <= bound))
                            fail_msg("mode %d ref %d pixel (%d, %d) channel %d: %.9g, want %.9g (bound %.3g)", mode,
                                     ref, x, y, c, p[c], want, bound);
                        worst = fmax(worst, fabs(p[c] - want) / bound);
                    }
                }
            print_message("emission, vertex colours: mode %d%s: worst error %.3f of the pixel's bound\n", mode,
                          ref ? " reference" : "", worst);
            illum_renderer_destroy(r);
            illum_scene_destroy(s);
        }
}

/* ---- Statistics: counted where the work happens ------------------------- */

/* A frame of desc (threads and forced flushes as given: flush_records 0 =
 * the default) and its statistics. */
static void stats_of(const illum_scene *s, const illum_renderer_desc *d, size_t flush_records,
                     illum_stats *st) {
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(d, &r), ILLUM_OK);
    if (flush_records) render_set_flush(r, flush_records, 1);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_renderer_stats(r, st);
    illum_renderer_destroy(r);
}

/* A k × k grid of quads over [−1.6, 1.6] × [−1.2, 1.2] at z (shifted by dx),
 * each quad its own 4 vertices with normal +Z (none when !normals); wound
 * counter-clockwise seen from +Z, or clockwise when reversed. */
static void add_grid(illum_scene *s, uint32_t material, int k, float z, float dx, bool reversed,
                     bool normals) {
    enum { KMAX = 4 };
    float pos[KMAX * KMAX * 4 * 3], nrm[KMAX * KMAX * 4 * 3];
    uint32_t idx[KMAX * KMAX * 6];
    assert_true(k >= 1 && k <= KMAX);
    uint32_t v = 0, n = 0;
    for (int j = 0; j < k; j++)
        for (int i = 0; i < k; i++) {
            float x0 = dx - 1.6f + 3.2f * i / k, x1 = dx - 1.6f + 3.2f * (i + 1) / k;
            float y0 = -1.2f + 2.4f * j / k, y1 = -1.2f + 2.4f * (j + 1) / k;
            const float c[4][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
            for (int q = 0; q < 4; q++) {
                float *p = &pos[3 * (v + (uint32_t)q)], *nn = &nrm[3 * (v + (uint32_t)q)];
                p[0] = c[q][0], p[1] = c[q][1], p[2] = z;
                nn[0] = 0.0f, nn[1] = 0.0f, nn[2] = 1.0f;
            }
            const uint32_t ccw[6] = {0, 1, 2, 0, 2, 3}, cw[6] = {0, 2, 1, 0, 3, 2};
            for (int q = 0; q < 6; q++) idx[n++] = v + (reversed ? cw : ccw)[q];
            v += 4;
        }
    illum_mesh m = {.positions = pos, .normals = normals ? nrm : NULL, .indices = idx,
                    .vertex_count = v, .index_count = n, .material = material};
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
}

static illum_scene *stats_scene(const illum_material *mat) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    illum_light sun = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 1,
                       .direction = {0.3f, -0.3f, -0.9f}};
    assert_int_equal(illum_scene_add_light(s, &sun), ILLUM_OK);
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE,
                        .yfov = (float)(40.0 * 3.14159265358979323846 / 180.0), .znear = 0.1f, .zfar = 100.0f};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 5}, (const float[3]){0, 0, 0}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, mat, &mi), ILLUM_OK);
    assert_int_equal(mi, 0);
    return s;
}

/* overdraw-8: eight screen-filling layers, drawn farthest first so that
 * every fragment passes the depth test; Phong lights each pixel once
 * (visibility before shading): W × H lanes, or (nW)(nH) with SSAA n. Each
 * flush resolves and lights what its records won, so when each layer is
 * flushed on its own every layer's pixels are lit: then 8 W H. */
static void stats_overdraw_shades_each_pixel_once(void **state) {
    (void)state;
    enum { L = 8 };
    illum_scene *s;
    assert_int_equal(illum_scene_generate("overdraw-8", NULL, &s), ILLUM_OK);
    for (int n = 1; n <= 2; n++)
        for (int threads = 1; threads <= 3; threads += 2) {
            illum_stats st;
            stats_of(s, &(illum_renderer_desc){.width = W, .height = H, .ssaa = n, .threads = threads}, 0, &st);
            const uint64_t samples = (uint64_t)W * H * (uint64_t)(n * n);
            assert_int_equal(st.fragments, L * samples);
            assert_int_equal(st.pixels_covered, samples);
            assert_int_equal(st.pixels_shaded, samples);
            assert_int_equal(st.vertices_lit, 0);
            assert_int_equal(st.triangles_lit, 0);
            /* batches of 64 within each band's rows, so at least samples / 64 */
            assert_true(st.kernel_batches >= (samples + 63) / 64 && st.kernel_batches <= samples);
        }
    illum_scene_destroy(s);

    /* the same layers as meshes of their own, a flush after each */
    s = stats_scene(&MAT);
    for (int m = L - 1; m >= 0; m--) {
        float pos[12], nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
        const float c[4][2] = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
        for (int q = 0; q < 4; q++) pos[3 * q] = c[q][0], pos[3 * q + 1] = c[q][1], pos[3 * q + 2] = -0.1f * m;
        const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
        illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 4, .index_count = 6};
        assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    }
    for (int ref = 0; ref < 2; ref++) {
        illum_stats st;
        stats_of(s, &(illum_renderer_desc){.width = W, .height = H, .threads = 2, .reference = ref}, 1, &st);
        assert_true(st.flushes >= L);
        assert_int_equal(st.fragments, (uint64_t)L * W * H);
        assert_int_equal(st.pixels_covered, (uint64_t)W * H);
        /* each flush resolves and lights what it won: every layer */
        assert_int_equal(st.pixels_shaded, (uint64_t)L * W * H);
        if (ref) assert_int_equal(st.kernel_batches, 0);
    }
    illum_scene_destroy(s);
}

/* Flat lights each record setup writes, once, hidden or not; nothing that
 * setup drops. Gouraud lights each vertex (each side of it: the back, for
 * a double-sided back face) that a record uses, once, and for a mesh
 * without normals the three vertices of each record. The counts come from
 * the scene as built, not from the renderer's other counters. */
static void stats_lit_where_lit(void **state) {
    (void)state;
    illum_material two = MAT;
    two.double_sided = true;
    illum_scene *s = stats_scene(&MAT);
    uint32_t m2;
    assert_int_equal(illum_scene_add_material(s, &two, &m2), ILLUM_OK);
    add_grid(s, 0, 4, 0.0f, 0, false, true);    /* A: 32 front triangles */
    add_grid(s, 0, 4, -0.5f, 0, false, true);   /* B: 32 front, hidden behind A */
    add_grid(s, 0, 4, 0.5f, 0, true, true);     /* C: 32 back faces, culled */
    add_grid(s, m2, 1, 0.3f, 0, true, true);    /* D: 2 back faces, double-sided: drawn */
    add_grid(s, 0, 4, 0.0f, 100.0f, false, true); /* E: outside the frustum */
    add_grid(s, 0, 1, 0.4f, 0, false, false);   /* G: 2 front, no normals */
    const float line[9] = {-1, 0, 0, 0, 0, 0, 1, 0, 0}, up[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    const uint32_t tri3[3] = {0, 1, 2};
    illum_mesh f = {.positions = line, .normals = up, .indices = tri3, .vertex_count = 3, .index_count = 3};
    assert_int_equal(illum_scene_add_mesh(s, &f), ILLUM_OK); /* F: zero area */
    const uint64_t records = 32 + 32 + 2 + 2;
    const uint64_t vertices = 64 + 64 /* A, B: each vertex once */ + 4 /* D: the back side */ +
                              3 * 2 /* G: a record's three */;

    for (int ref = 0; ref < 2; ref++)
        for (int threads = 1; threads <= 3; threads += 2)
            for (size_t flush = 0; flush <= 1; flush++) {
                illum_stats st;
                illum_renderer_desc d = {.width = W, .height = H, .threads = threads, .reference = ref,
                                         .shading = ILLUM_SHADING_FLAT};
                stats_of(s, &d, flush, &st);
                assert_int_equal(st.instances_culled, 1);
                assert_int_equal(st.triangles_back, 32);
                assert_int_equal(st.triangles_empty, 1);
                assert_int_equal(st.triangles_front, records);
                assert_int_equal(st.triangles_lit, records);
                assert_int_equal(st.vertices_lit, 0);
                assert_int_equal(st.pixels_shaded, 0);
                if (ref) assert_int_equal(st.kernel_batches, 0);
                else assert_true(st.kernel_batches >= 2 && st.kernel_batches <= records);

                d.shading = ILLUM_SHADING_GOURAUD;
                stats_of(s, &d, flush, &st);
                assert_int_equal(st.triangles_front, records);
                assert_int_equal(st.vertices_lit, vertices);
                assert_int_equal(st.triangles_lit, 0);
                assert_int_equal(st.pixels_shaded, 0);

                d.shading = ILLUM_SHADING_PHONG;
                stats_of(s, &d, flush, &st);
                assert_int_equal(st.vertices_lit, 0);
                assert_int_equal(st.triangles_lit, 0);
                assert_true(st.pixels_covered > W * H / 2);
                if (flush) /* D and G, flushed after A, are lit again where they cover it */
                    assert_true(st.pixels_shaded > st.pixels_covered + W * H / 2);
                else
                    assert_int_equal(st.pixels_shaded, st.pixels_covered); /* lit once */
            }
    illum_scene_destroy(s);
}

/* A k × k grid of quads over [−1.6, 1.6] × [−1.2, 1.2] at z sharing its
 * (k + 1)² vertices (normal +Z), counter-clockwise seen from +Z unless
 * reversed. */
static void add_shared_grid(illum_scene *s, int k, float z, bool reversed) {
    const uint32_t side = (uint32_t)k + 1, nv = side * side;
    float *pos = malloc(3 * sizeof(float) * nv), *nrm = malloc(3 * sizeof(float) * nv);
    uint32_t *idx = malloc(6 * sizeof(uint32_t) * (size_t)k * (size_t)k), n = 0;
    for (uint32_t j = 0; j < side; j++)
        for (uint32_t i = 0; i < side; i++) {
            float *p = &pos[3 * (j * side + i)], *nn = &nrm[3 * (j * side + i)];
            p[0] = -1.6f + 3.2f * (float)i / (float)k, p[1] = -1.2f + 2.4f * (float)j / (float)k, p[2] = z;
            nn[0] = 0.0f, nn[1] = 0.0f, nn[2] = 1.0f;
        }
    for (uint32_t j = 0; j < (uint32_t)k; j++)
        for (uint32_t i = 0; i < (uint32_t)k; i++) {
            const uint32_t a = j * side + i, q[4] = {a, a + 1, a + side + 1, a + side};
            const uint32_t ccw[6] = {0, 1, 2, 0, 2, 3}, cw[6] = {0, 2, 1, 0, 3, 2};
            for (int t = 0; t < 6; t++) idx[n++] = q[(reversed ? cw : ccw)[t]];
        }
    illum_mesh m = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = nv, .index_count = n};
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
    free(pos), free(nrm), free(idx);
}

/* Gouraud lights a vertex when a record first needs it: a grid of 8192
 * triangles is set up in chunks on every worker at once, sharing the rows
 * of vertices between chunks, and each vertex that a record uses is lit
 * once however many workers claim it — the same image, and exactly the
 * grid's vertex count, for every thread count and flush. The grid behind
 * it makes records too (hidden is not culled); the reversed one none. */
static void gouraud_lights_each_used_vertex_once(void **state) {
    (void)state;
    enum { K = 64, GW = 512, GH = 384 };
    illum_scene *s = stats_scene(&MAT);
    add_shared_grid(s, K, 0.0f, false);
    add_shared_grid(s, K, -0.5f, false);
    add_shared_grid(s, K, 0.5f, true);
    const uint64_t vertices = 2 * (K + 1) * (K + 1);
    float *first = NULL;
    for (int threads = 1; threads <= 3; threads++)
        for (size_t flush = 0; flush <= 1; flush++) {
            illum_renderer_desc d = {.width = GW, .height = GH, .threads = threads,
                                     .shading = ILLUM_SHADING_GOURAUD};
            illum_renderer *r;
            assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
            if (flush) render_set_flush(r, 3000, 1);
            assert_int_equal(illum_render(r, s), ILLUM_OK);
            illum_stats st;
            illum_renderer_stats(r, &st);
            assert_int_equal(st.triangles_front, 2 * 2 * K * K);
            assert_int_equal(st.vertices_lit, vertices);
            illum_image img;
            illum_renderer_image(r, &img);
            const size_t bytes = (size_t)GW * GH * 4 * sizeof(float);
            if (!first) first = malloc(bytes), memcpy(first, img.rgba, bytes);
            else assert_memory_equal(img.rgba, first, bytes);
            illum_renderer_destroy(r);
        }
    free(first);
    illum_scene_destroy(s);
}

/* The kernel's optional work, batch by batch as the kernel reports it:
 * k_s = 0 everywhere runs no specular batch, k_s > 0 on every point runs
 * it in every batch; the spot path in every batch of a frame with a spot
 * light and in none without; emission added to every batch of an emitting
 * material and to none otherwise. Every ISA this CPU runs, every mode. */
static void stats_kernel_work_skipped(void **state) {
    (void)state;
    illum_material dull = MAT, glow = MAT;
    for (int c = 0; c < 3; c++) dull.ks[c] = 0.0f, glow.emissive[c] = 0.25f;
    const illum_material *mats[3] = {&dull, &MAT, &glow};
    illum_scene *spheres[3], *overdraw;
    for (int k = 0; k < 3; k++) spheres[k] = support_sphere_scene(16, mats[k], NULL, 3.0, 0);
    assert_int_equal(illum_scene_generate("overdraw-8", NULL, &overdraw), ILLUM_OK);
    /* two meshes of one chunk each, k_s = 0 and k_s > 0 (behind, seen to
     * the right of the first): flat lights each in a batch of its own
     * (setup flushes the queue after a chunk) */
    illum_scene *mixed = stats_scene(&dull);
    uint32_t shiny;
    assert_int_equal(illum_scene_add_material(mixed, &MAT, &shiny), ILLUM_OK);
    add_grid(mixed, 0, 4, 0.0f, 0, false, true);
    add_grid(mixed, shiny, 4, -0.5f, 2.0f, false, true);
    int isas = 0;
    for (int isa = ILLUM_ISA_SCALAR; isa < ILLUM_ISA_COUNT; isa++) {
        if (!light_isa_supported((illum_isa)isa)) continue;
        isas++;
        for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
            illum_renderer_desc d = {.width = W, .height = H, .threads = 2, .isa = (illum_isa)isa,
                                     .shading = (illum_shading)mode};
            illum_stats st[3], so, sm;
            for (int k = 0; k < 3; k++) {
                stats_of(spheres[k], &d, 0, &st[k]);
                assert_true(st[k].kernel_batches > 0);
                assert_int_equal(st[k].batches_spot, st[k].kernel_batches); /* a spot light */
                assert_int_equal(st[k].batches_emissive, k == 2 ? st[k].kernel_batches : 0);
                assert_int_equal(st[k].kernel_batches, st[0].kernel_batches);
            }
            assert_int_equal(st[0].batches_specular, 0);
            assert_int_equal(st[1].batches_specular, st[1].kernel_batches);
            stats_of(overdraw, &d, 0, &so);
            assert_true(so.kernel_batches > 0);
            assert_int_equal(so.batches_spot, 0); /* a sun and two point lights */
            assert_int_equal(so.batches_specular, so.kernel_batches);
            d.threads = 1;
            stats_of(mixed, &d, 0, &sm);
            if (mode == ILLUM_SHADING_FLAT) {
                assert_int_equal(sm.kernel_batches, 2);
                assert_int_equal(sm.batches_specular, 1);
            }
            assert_true(sm.batches_specular > 0 && sm.batches_specular < sm.kernel_batches);
            assert_int_equal(sm.batches_spot, 0);
        }
    }
    assert_true(isas >= 1);
    /* the reference path runs no kernel batch */
    illum_stats sr;
    stats_of(spheres[1], &(illum_renderer_desc){.width = W, .height = H, .reference = true}, 0, &sr);
    assert_int_equal(sr.kernel_batches, 0);
    assert_int_equal(sr.batches_specular, 0);
    assert_int_equal(sr.pixels_shaded, sr.pixels_covered);
    for (int k = 0; k < 3; k++) illum_scene_destroy(spheres[k]);
    illum_scene_destroy(overdraw);
    illum_scene_destroy(mixed);
}

/* Band output collected into a whole image (the callback runs on the
 * workers, each band on one of them). */
typedef struct collected {
    float *rgba, *depth;
    int width;
} collected;

static void collect_band(void *user, const illum_image *band, int y0, int y1) {
    collected *c = user;
    size_t n = (size_t)(y1 - y0) * (size_t)c->width;
    memcpy(c->rgba + (size_t)y0 * c->width * 4, band->rgba, n * 4 * sizeof(float));
    memcpy(c->depth + (size_t)y0 * c->width, band->depth, n * sizeof(float));
}

static void *refusing_alloc(void *user, size_t size) {
    return *(bool *)user ? NULL : aligned_alloc(64, (size + 63) / 64 * 64); /* illum.h: 64 */
}

static void refusing_free(void *user, void *ptr) {
    (void)user;
    free(ptr);
}

/* band_local holds one band's planes and walks the scene once a band: its
 * bands, collected, are the full-frame image bit for bit — every mode and
 * the reference path, 1 to 3 threads, a mesh of several chunks, overdraw,
 * empty bands, and records flushed within a band — while its pixel
 * planes are one band's: the footprint's per-pixel term 0, its total below
 * the full frame's by at least the other rows' 24 bytes a pixel. */
static void band_local_is_the_frame(void **state) {
    (void)state;
    enum { BW = 200, BH = 150 };
    illum_scene *scenes[3] = {support_sphere_scene(48, &MAT, NULL, 2.5, 0), NULL,
                              support_sphere_scene(12, &MAT, NULL, 12.0, 0)}; /* empty bands */
    assert_int_equal(illum_scene_generate("overdraw-8", NULL, &scenes[1]), ILLUM_OK);
    /* and a column of small spheres, each its own mesh, their tops and
     * bottoms at every offset within a band (culled by the band's rows) */
    enum { SS = 6, SPH = 29 };
    static float spos[(SS + 1) * (2 * SS + 1) * 3], snrm[(SS + 1) * (2 * SS + 1) * 3];
    static uint32_t sidx[12 * SS * (SS - 1)];
    for (int i = 0; i < SPH; i++) {
        const double c[3] = {-2.5 + 0.18 * i, -2.6 + 0.1871 * i, 0.0};
        uint32_t ni = support_uv_sphere(SS, c, 0.09 + 0.004 * i, spos, snrm, sidx);
        illum_mesh m = {.positions = spos, .normals = snrm, .indices = sidx,
                        .vertex_count = (SS + 1) * (2 * SS + 1), .index_count = ni};
        assert_int_equal(illum_scene_add_mesh(scenes[2], &m), ILLUM_OK);
    }
    const size_t n = (size_t)BW * BH;
    float *want = malloc(n * 4 * sizeof(float)), *wantz = malloc(n * sizeof(float));
    collected c = {.rgba = malloc(n * 4 * sizeof(float)), .depth = malloc(n * sizeof(float)), .width = BW};
    for (int k = 0; k < 3; k++)
        for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++)
            for (int ref = 0; ref < 2; ref++)
                for (int threads = 1; threads <= 3; threads++) {
                    illum_renderer_desc d = {.width = BW, .height = BH, .depth = true, .threads = threads,
                                             .shading = (illum_shading)mode, .reference = ref};
                    illum_renderer *full;
                    assert_int_equal(illum_renderer_create(&d, &full), ILLUM_OK);
                    assert_int_equal(illum_render(full, scenes[k]), ILLUM_OK);
                    illum_image img;
                    illum_renderer_image(full, &img);
                    memcpy(want, img.rgba, n * 4 * sizeof(float));
                    memcpy(wantz, img.depth, n * sizeof(float));
                    illum_renderer_destroy(full);
                    d.band_fn = collect_band, d.band_user = &c, d.band_local = true;
                    memset(c.rgba, 0xff, n * 4 * sizeof(float));
                    memset(c.depth, 0xff, n * sizeof(float));
                    illum_renderer *banded;
                    assert_int_equal(illum_renderer_create(&d, &banded), ILLUM_OK);
                    if (threads == 2) render_set_flush(banded, 4, 1); /* flushes within bands too */
                    assert_int_equal(illum_render(banded, scenes[k]), ILLUM_OK);
                    illum_stats st;
                    illum_renderer_stats(banded, &st);
                    assert_true(st.flushes >= (BH + 15) / 16 + (threads == 2 ? 10 : 0));
                    illum_renderer_destroy(banded);
                    assert_memory_equal(c.rgba, want, n * 4 * sizeof(float));
                    assert_memory_equal(c.depth, wantz, n * sizeof(float));
                }
    illum_renderer_desc d = {.width = 320, .height = 240, .band_fn = collect_band, .threads = 1};
    illum_footprint whole, band;
    assert_int_equal(illum_renderer_footprint(&d, scenes[0], &whole), ILLUM_OK);
    d.band_local = true;
    assert_int_equal(illum_renderer_footprint(&d, scenes[0], &band), ILLUM_OK);
    assert_int_equal(band.bytes_per_pixel, 0);
    /* one band of 8 rows; smaller tables besides */
    assert_true(band.total + whole.bytes_per_pixel * 320 * (240 - 8) <= whole.total);
    /* band_local needs the band callback and no SSAA */
    d.ssaa = 2;
    assert_int_equal(illum_renderer_footprint(&d, NULL, &band), ILLUM_INVALID_ARGUMENT);
    d.ssaa = 1, d.band_fn = NULL;
    assert_int_equal(illum_renderer_footprint(&d, NULL, &band), ILLUM_INVALID_ARGUMENT);
    free(want), free(wantz), free(c.rgba), free(c.depth);
    for (int k = 0; k < 3; k++) illum_scene_destroy(scenes[k]);
}

/* Streaming stores of the colour plane (fb.h) give the same image, bit for
 * bit: in every mode, with and without Z, on 1 and 2 threads, for small
 * records and full-screen layers, on a width whose rows begin anywhere in
 * a cache line. And the renderer streams only a frame-sized colour plane
 * larger than STREAM_BYTES (no band output, no SSAA), where there are
 * streaming stores at all. */
static void streaming_stores_change_nothing(void **state) {
    (void)state;
    enum { SW = 203, SH = 97 };
    const char *names[] = {"spheres-12", "overdraw-2"};
    for (int k = 0; k < 2; k++) {
        illum_scene *s;
        assert_int_equal(illum_scene_generate(names[k], NULL, &s), ILLUM_OK);
        for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++)
            for (int cfg = 0; cfg < 4; cfg++) {
                illum_renderer_desc d = {.width = SW, .height = SH, .depth = cfg & 1,
                                         .shading = (illum_shading)mode, .threads = cfg & 2 ? 2 : 1};
                illum_renderer *base = support_render(s, &d), *r;
                assert_false(base->stream);
                assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
                render_set_stream(r, true);
                assert_true(r->stream == FB_STREAM);
                for (int frame = 0; frame < 2; frame++) { /* the second over the first's planes */
                    assert_int_equal(illum_render(r, s), ILLUM_OK);
                    illum_image a, b;
                    illum_renderer_image(base, &a);
                    illum_renderer_image(r, &b);
                    assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * SW * SH);
                    if (d.depth) assert_memory_equal(a.depth, b.depth, sizeof(float) * SW * SH);
                }
                illum_renderer_destroy(r);
                illum_renderer_destroy(base);
            }
        illum_scene_destroy(s);
    }
    const struct {
        int width, height, ssaa;
        bool bands, stream;
    } when[] = {{1920, 1080, 1, false, FB_STREAM}, {1920, 1080, 1, true, false},
                {1920, 1080, 2, false, false}, {640, 480, 1, false, false}};
    for (size_t k = 0; k < sizeof when / sizeof *when; k++) {
        illum_renderer_desc d = {.width = when[k].width, .height = when[k].height, .ssaa = when[k].ssaa,
                                 .threads = 1};
        collected c = {0};
        if (when[k].bands) d.band_fn = collect_band, d.band_user = &c;
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
        assert_true(r->stream == when[k].stream);
        illum_renderer_destroy(r);
    }
}

/* r's last image of scene s (through the band callback into c, when d has
 * one) equals a fresh renderer's of the same descriptor. */
static void assert_image_is_fresh(const illum_renderer_desc *d, const illum_renderer *r,
                                  const collected *c, const illum_scene *s) {
    illum_renderer_desc fresh_d = *d;
    fresh_d.allocator = (illum_allocator){0};
    collected fc = {.rgba = calloc(W * H * 4, sizeof(float)), .depth = calloc(W * H, sizeof(float)),
                    .width = W};
    if (d->band_fn) fresh_d.band_user = &fc;
    illum_renderer *fresh;
    assert_int_equal(illum_renderer_create(&fresh_d, &fresh), ILLUM_OK);
    assert_int_equal(illum_render(fresh, s), ILLUM_OK);
    illum_image a, b;
    illum_renderer_image(r, &a);
    illum_renderer_image(fresh, &b);
    if (d->band_fn) {
        assert_null(a.rgba);
        a.rgba = c->rgba, a.depth = c->depth, b.rgba = fc.rgba, b.depth = fc.depth;
    }
    assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * W * H);
    assert_memory_equal(a.depth, b.depth, sizeof(float) * W * H);
    illum_renderer_destroy(fresh);
    free(fc.rgba), free(fc.depth);
}

/* A band nothing is drawn in is not visited, and one whose output already
 * holds the background from the last frame is not written: frame after
 * frame — a small sphere leaving most bands empty, an empty scene, a
 * full-screen layer, the sphere again, the empty scene again — each image
 * (and the band callback's) equals a fresh renderer's, with and without
 * SSAA, and after a failed frame cleared the image. */
static void empty_bands_across_frames(void **state) {
    (void)state;
    enum { FRAMES = 6 };
    illum_scene *empty, *sphere = support_sphere_scene(12, &MAT, NULL, 12.0, 0), *layer;
    assert_int_equal(illum_scene_create(NULL, &empty), ILLUM_OK);
    assert_int_equal(illum_scene_generate("overdraw-1", NULL, &layer), ILLUM_OK);
    illum_scene *big = support_sphere_scene(160, &MAT, NULL, 12.0, 0); /* > 4096 triangles */
    const illum_scene *seq[FRAMES] = {sphere, empty, layer, sphere, empty, empty};
    bool refuse = false;
    for (int cfg = 0; cfg < 4; cfg++) {
        const bool bands = cfg & 1;
        illum_renderer_desc d = {.width = W, .height = H, .depth = true, .threads = 2,
                                 .ssaa = cfg & 2 ? 2 : 1, .background = {0.25f, 0.5f, 0.125f}};
        collected c = {.rgba = calloc(W * H * 4, sizeof(float)), .depth = calloc(W * H, sizeof(float)),
                       .width = W};
        if (bands) d.band_fn = collect_band, d.band_user = &c;
        d.allocator = (illum_allocator){refusing_alloc, refusing_free, &refuse};
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
        for (int f = 0; f < FRAMES; f++) {
            if (f == FRAMES - 1) { /* a failed frame between the two empty ones */
                refuse = true; /* the big mesh's vertex planes cannot be had */
                assert_int_equal(illum_render(r, big), ILLUM_OUT_OF_MEMORY);
                refuse = false;
            }
            assert_int_equal(illum_render(r, seq[f]), ILLUM_OK);
            assert_image_is_fresh(&d, r, &c, seq[f]);
            illum_stats st;
            illum_renderer_stats(r, &st);
            if (seq[f] == empty) assert_int_equal(st.bands_empty, st.bands);
            if (seq[f] == sphere) assert_true(st.bands_empty > 0 && st.bands_empty < st.bands);
        }
        illum_renderer_destroy(r);
        free(c.rgba), free(c.depth);
    }
    illum_scene_destroy(empty);
    illum_scene_destroy(sphere);
    illum_scene_destroy(layer);
    illum_scene_destroy(big);
}

/* A sphere moving across the image, frame after frame: each frame has the
 * bits a fresh renderer gives it, whichever tiles (64 columns) the last
 * frame drew in and this one does not (they must go back to background),
 * with and without SSAA, band output and band_local. */
static void tiles_across_frames(void **state) {
    (void)state;
    enum { FRAMES = 7 };
    const float xs[FRAMES] = {-4.0f, 4.0f, 0.0f, -4.0f, 40.0f, 4.0f, -1.5f}; /* 40: off the image */
    illum_scene *seq[FRAMES];
    for (int f = 0; f < FRAMES; f++) {
        const float move[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, xs[f], 0.5f * (f % 3) - 0.5f, 0, 1};
        seq[f] = support_sphere_scene(24, &MAT, move, 12.0, 0);
    }
    for (int cfg = 0; cfg < 5; cfg++) {
        const bool bands = cfg & 1, local = cfg == 4;
        illum_renderer_desc d = {.width = W, .height = H, .depth = true, .threads = 2,
                                 .ssaa = cfg & 2 ? 2 : 1, .band_local = local,
                                 .background = {0.25f, 0.5f, 0.125f}};
        collected c = {.rgba = calloc(W * H * 4, sizeof(float)), .depth = calloc(W * H, sizeof(float)),
                       .width = W};
        if (bands || local) d.band_fn = collect_band, d.band_user = &c;
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
        for (int f = 0; f < FRAMES; f++) {
            assert_int_equal(illum_render(r, seq[f]), ILLUM_OK);
            assert_image_is_fresh(&d, r, &c, seq[f]);
        }
        illum_renderer_destroy(r);
        free(c.rgba), free(c.depth);
    }
    for (int f = 0; f < FRAMES; f++) illum_scene_destroy(seq[f]);
}

/* Each thread's stage times and idle time add up to the same wall time,
 * and the work shows where it was done. */
static void thread_times_add_up(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-8", NULL, &s), ILLUM_OK);
    illum_stats st;
    stats_of(s, &(illum_renderer_desc){.width = W, .height = H, .threads = 2}, 0, &st);
    double total[2], resolve = 0.0;
    for (int w = 0; w < 2; w++) {
        const illum_thread_ms *t = &st.thread_ms[w];
        const double parts[6] = {t->transform, t->setup, t->raster, t->resolve, t->shade, t->idle};
        total[w] = 0.0;
        for (int k = 0; k < 6; k++) {
            assert_true(parts[k] >= 0.0);
            total[w] += parts[k];
        }
        resolve += t->resolve;
    }
    assert_true(total[0] > 0.0);
    assert_true(fabs(total[0] - total[1]) <= 1e-9 * total[0] + 1e-9);
    assert_true(total[0] <= st.total_ms);
    assert_true(resolve > 0.0);
    for (int w = 2; w < ILLUM_MAX_THREADS; w++) assert_true(st.thread_ms[w].idle == 0.0);
    illum_scene_destroy(s);
}

/* Big meshes (more triangles than a chunk) are transformed in batches that
 * share the vertex planes — by vertex count and by number of meshes. A
 * scene of 6 spheres (the planes hold 4 of them: the batch fills by
 * vertices) and 70 fans of 4100 triangles over 9 vertices each (it fills
 * by count, BIG_BATCH), drawn as 76 meshes, gives the image of the same triangles as one mesh, in every mode
 * and for 1 and 2 threads, with and without forced flushes. */
static void big_mesh_batches_are_one_mesh(void **state) {
    (void)state;
    enum { SPHERES = 6, FANS = 70, FAN_TRIS = 4100, S = 40 };
    const size_t sv = (size_t)(S + 1) * (2 * S + 1), si = (size_t)12 * S * S;
    const size_t nv = SPHERES * sv + FANS * 9, ni = SPHERES * si + (size_t)FANS * FAN_TRIS * 3;
    float *pos = malloc(nv * 3 * sizeof(float)), *nrm = malloc(nv * 3 * sizeof(float));
    uint32_t *idx = malloc(ni * sizeof(uint32_t));
    uint32_t mesh_v[SPHERES + FANS], mesh_i[SPHERES + FANS];
    size_t v = 0, k = 0;
    for (int m = 0; m < SPHERES + FANS; m++) {
        mesh_v[m] = (uint32_t)v, mesh_i[m] = (uint32_t)k;
        if (m < SPHERES) {
            const double c[3] = {-1.5 + 0.6 * m, 0.6, -0.5 * (m % 2)};
            k += support_uv_sphere(S, c, 0.55, pos + 3 * v, nrm + 3 * v, idx + k);
            v += sv;
            continue;
        }
        const int f = m - SPHERES;
        const float cx = -1.8f + 0.36f * (float)(f % 10), cy = -1.0f + 0.3f * (float)(f / 10) * 0.5f;
        for (int j = 0; j < 9; j++) { /* a centre and 8 rim vertices */
            const double a = 6.283185307179586 * (j - 1) / 8.0;
            float *p = pos + 3 * (v + j), *n = nrm + 3 * (v + j);
            p[0] = cx + (j ? 0.15f * (float)cos(a) : 0.0f), p[1] = cy + (j ? 0.15f * (float)sin(a) : 0.0f);
            p[2] = 0.3f - 0.01f * (float)f;
            n[0] = j ? 0.3f * (float)cos(a) : 0.0f, n[1] = j ? 0.3f * (float)sin(a) : 0.0f, n[2] = 1.0f;
        }
        for (int t = 0; t < FAN_TRIS; t++, k += 3) { /* the 8 wedges, over and over */
            idx[k] = 0, idx[k + 1] = (uint32_t)(1 + t % 8), idx[k + 2] = (uint32_t)(1 + (t + 1) % 8);
        }
        v += 9;
    }
    const size_t used = k; /* the spheres' index counts are 12 S (S − 1), below si */
    illum_scene *many = support_sphere_scene(2, &MAT, NULL, 6.0, 0), *one = support_sphere_scene(2, &MAT, NULL, 6.0, 0);
    /* the helper's own small sphere is drawn first in both */
    for (int m = 0; m < SPHERES + FANS; m++) {
        const uint32_t vend = m + 1 < SPHERES + FANS ? mesh_v[m + 1] : (uint32_t)nv;
        const uint32_t iend = m + 1 < SPHERES + FANS ? mesh_i[m + 1] : (uint32_t)used;
        uint32_t *local = malloc((iend - mesh_i[m]) * sizeof(uint32_t));
        memcpy(local, idx + mesh_i[m], (iend - mesh_i[m]) * sizeof(uint32_t));
        illum_mesh mesh = {.positions = pos + 3 * mesh_v[m], .normals = nrm + 3 * mesh_v[m],
                           .indices = local, .vertex_count = vend - mesh_v[m],
                           .index_count = iend - mesh_i[m]};
        assert_int_equal(illum_scene_add_mesh(many, &mesh), ILLUM_OK);
        free(local);
    }
    /* one mesh: the indices offset to the concatenated vertices */
    for (int m = 0; m < SPHERES + FANS; m++) {
        const uint32_t iend = m + 1 < SPHERES + FANS ? mesh_i[m + 1] : (uint32_t)used;
        for (uint32_t i = mesh_i[m]; i < iend; i++) idx[i] += mesh_v[m];
    }
    illum_mesh all = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = (uint32_t)nv,
                      .index_count = (uint32_t)used};
    assert_int_equal(illum_scene_add_mesh(one, &all), ILLUM_OK);
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++)
        for (int threads = 1; threads <= 2; threads++)
            for (int flush = 0; flush < 2; flush++) {
                illum_renderer_desc d = {.width = W, .height = H, .depth = true, .threads = threads,
                                         .shading = (illum_shading)mode};
                illum_renderer *a, *b;
                assert_int_equal(illum_renderer_create(&d, &a), ILLUM_OK);
                assert_int_equal(illum_renderer_create(&d, &b), ILLUM_OK);
                if (flush) render_set_flush(a, 3000, 3), render_set_flush(b, 3000, 3);
                assert_int_equal(illum_render(a, many), ILLUM_OK);
                assert_int_equal(illum_render(b, one), ILLUM_OK);
                illum_image ia, ib;
                illum_renderer_image(a, &ia);
                illum_renderer_image(b, &ib);
                illum_stats st;
                illum_renderer_stats(a, &st);
                assert_true(st.pixels_covered > W * H / 20);
                assert_memory_equal(ia.rgba, ib.rgba, sizeof(float) * 4 * W * H);
                assert_memory_equal(ia.depth, ib.depth, sizeof(float) * W * H);
                illum_renderer_destroy(a);
                illum_renderer_destroy(b);
            }
    illum_scene_destroy(many);
    illum_scene_destroy(one);
    free(pos), free(nrm), free(idx);
}

/* The default camera (SHADING.md §5) follows the scene's bounds, which a
 * renderer keeps between frames: a mesh added between two frames moves the
 * camera as a fresh renderer's, and another scene's bounds are not kept. */
static void default_camera_follows_the_scene(void **state) {
    (void)state;
    illum_scene *a = support_sphere_scene(8, &MAT, NULL, 6.0, 0), *b = support_sphere_scene(8, &MAT, NULL, 6.0, 0);
    illum_scene_clear_camera(a);
    illum_scene_clear_camera(b);
    const float far[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 6, 1, -2, 1};
    illum_scene *moved = support_sphere_scene(8, &MAT, far, 6.0, 0);
    illum_renderer_desc d = {.width = 64, .height = 48, .threads = 1};
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    for (int step = 0; step < 3; step++) {
        const illum_scene *s = step == 2 ? b : a;
        if (step == 1) { /* a second mesh, far off: the bounds grow */
            const scene_mesh *m = &moved->meshes[0];
            illum_mesh mesh = {.positions = m->positions, .normals = m->normals, .indices = m->indices,
                               .vertex_count = m->vertex_count, .index_count = 3 * m->triangle_count};
            memcpy(mesh.transform, far, sizeof far);
            assert_int_equal(illum_scene_add_mesh(a, &mesh), ILLUM_OK);
        }
        assert_int_equal(illum_render(r, s), ILLUM_OK);
        illum_renderer *fresh = support_render(s, &d);
        illum_image x, y;
        illum_renderer_image(r, &x);
        illum_renderer_image(fresh, &y);
        assert_memory_equal(x.rgba, y.rgba, sizeof(float) * 4 * 64 * 48);
        illum_renderer_destroy(fresh);
    }
    illum_renderer_destroy(r);
    illum_scene_destroy(a);
    illum_scene_destroy(b);
    illum_scene_destroy(moved);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(edge_cases),
        cmocka_unit_test(each_bad_field_is_named),
        cmocka_unit_test(phong_matches_reference),
        cmocka_unit_test(gouraud_matches_reference_at_vertices),
        cmocka_unit_test(flat_constant_per_triangle),
        cmocka_unit_test(threads_and_flushes_change_nothing),
        cmocka_unit_test(streaming_stores_change_nothing),
        cmocka_unit_test(ssaa_is_the_box_filter_of_a_larger_render),
        cmocka_unit_test(rerender_matches_separate_scenes),
        cmocka_unit_test(emission_and_vertex_colours),
        cmocka_unit_test(stats_overdraw_shades_each_pixel_once),
        cmocka_unit_test(stats_lit_where_lit),
        cmocka_unit_test(stats_kernel_work_skipped),
        cmocka_unit_test(empty_bands_across_frames),
        cmocka_unit_test(tiles_across_frames),
        cmocka_unit_test(thread_times_add_up),
        cmocka_unit_test(big_mesh_batches_are_one_mesh),
        cmocka_unit_test(gouraud_lights_each_used_vertex_once),
        cmocka_unit_test(band_local_is_the_frame),
        cmocka_unit_test(default_camera_follows_the_scene),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
