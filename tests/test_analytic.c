/*
 * analytic — the exact-sphere reference (analytic.c) against closed-form
 * values: the centre pixel of a sphere facing the light (N = L = V, so
 * C = k_a I_a + I (k_d + k_s)), the terminator of a light from the side
 * (ambient only up to the centre column, Lambert beyond, with the hit point
 * solved here independently), an orthographic camera; the sphere fit on
 * the built-in board and on a transformed mesh; the error paths; and the
 * whole board against the rasteriser's Phong image.
 */
#include "tools/analytic.h"
#include "tools/compare.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#define PI 3.14159265358979323846
#define SIZE 33 /* odd: the centre pixel's ray is the optical axis */

static const illum_material MAT = {.ka = {0.1f, 0.2f, 0.3f}, .kd = {0.5f, 0.4f, 0.3f},
                                   .ks = {0.25f, 0.25f, 0.25f}, .shininess = 8.0f};

/* One sphere of radius r (S stacks) at centre c, seen from (0, 0, dist). */
static illum_scene *one_sphere(int S, double r, const double c[3], const illum_material *m,
                               const illum_light *light, double dist, bool ortho,
                               const float transform[16], bool normals) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    size_t nv = (size_t)(S + 1) * (2 * S + 1);
    float *pos = malloc(nv * 3 * sizeof(float)), *nrm = malloc(nv * 3 * sizeof(float));
    uint32_t *idx = malloc((size_t)12 * S * S * sizeof(uint32_t));
    assert_non_null(pos), assert_non_null(nrm), assert_non_null(idx);
    uint32_t ni = support_uv_sphere(S, c, r, pos, nrm, idx);
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, m, &mi), ILLUM_OK);
    illum_mesh mesh = {.positions = pos, .normals = normals ? nrm : NULL, .indices = idx,
                       .vertex_count = (uint32_t)nv, .index_count = ni, .material = mi};
    if (transform) memcpy(mesh.transform, transform, sizeof mesh.transform);
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    free(pos), free(nrm), free(idx);
    if (light) assert_int_equal(illum_scene_add_light(s, light), ILLUM_OK);
    illum_scene_set_ambient(s, (const float[3]){0.05f, 0.05f, 0.05f});
    illum_camera cam = {.projection = ortho ? ILLUM_PROJECTION_ORTHOGRAPHIC : ILLUM_PROJECTION_PERSPECTIVE,
                        .yfov = (float)(40.0 * PI / 180.0), .ymag = 1.5f, .znear = 0.1f, .zfar = 100.0f};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, (float)dist}, (const float[3]){0, 0, 0},
                                          NULL, &cam), ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

static const float *pixel(const illum_image *img, int x, int y) {
    return img->rgba + 4 * ((size_t)y * (size_t)img->width + (size_t)x);
}

static void test_error_paths(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    analytic_sphere *sp;
    size_t n;
    illum_image img;
    assert_int_equal(analytic_find_spheres(s, NULL, &sp, &n), ILLUM_UNSUPPORTED); /* no meshes */
    assert_null(sp);
    assert_int_equal(analytic_render(s, &(analytic_desc){.width = 8, .height = 8}, &img), ILLUM_UNSUPPORTED);
    assert_null(img.rgba);
    illum_scene_destroy(s);

    /* overdraw: quads, not spheres */
    assert_int_equal(illum_scene_generate("overdraw-1", NULL, &s), ILLUM_OK);
    assert_int_equal(analytic_find_spheres(s, NULL, &sp, &n), ILLUM_UNSUPPORTED);
    illum_scene_destroy(s);

    /* a sphere without normals, and one squashed into an ellipsoid */
    s = one_sphere(8, 1.0, (const double[3]){0, 0, 0}, &MAT, NULL, 5.0, false, NULL, false);
    assert_int_equal(analytic_find_spheres(s, NULL, &sp, &n), ILLUM_UNSUPPORTED);
    illum_scene_destroy(s);
    const float squash[16] = {1, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    s = one_sphere(8, 1.0, (const double[3]){0, 0, 0}, &MAT, NULL, 5.0, false, squash, true);
    assert_int_equal(analytic_find_spheres(s, NULL, &sp, &n), ILLUM_UNSUPPORTED);
    illum_scene_destroy(s);

    s = one_sphere(8, 1.0, (const double[3]){0, 0, 0}, &MAT, NULL, 5.0, false, NULL, true);
    assert_int_equal(analytic_render(s, &(analytic_desc){.width = -1}, &img), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(analytic_render(s, &(analytic_desc){.width = 20000, .height = 8}, &img),
                     ILLUM_INVALID_ARGUMENT);
    illum_scene_destroy(s);
}

/* The board's spheres come back as BENCH.md defines them. */
static void test_fit_board(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-8", NULL, &s), ILLUM_OK);
    analytic_sphere *sp;
    size_t n;
    assert_int_equal(analytic_find_spheres(s, NULL, &sp, &n), ILLUM_OK);
    assert_int_equal(n, 64);
    double worst = 0.0;
    for (int j = 0; j < 8; j++)
        for (int i = 0; i < 8; i++) {
            const analytic_sphere *a = &sp[8 * j + i];
            const double c[3] = {i - 3.5, j - 3.5, 0.0};
            for (int k = 0; k < 3; k++) worst = fmax(worst, fabs(a->centre[k] - c[k]));
            worst = fmax(worst, fabs(a->radius - 0.45));
            assert_int_equal(a->material, 8 * j + i);
        }
    assert_true(worst < 1e-7);
    free(sp);
    illum_scene_destroy(s);

    /* a scaled, rotated and moved sphere: centre and radius in world space */
    float t[16];
    uint64_t rng = 7;
    support_random_transform(&rng, (const float[3]){0.5f, -1.0f, 2.0f}, t);
    for (int k = 0; k < 12; k++)
        if (k % 4 != 3) t[k] *= 2.0f;
    s = one_sphere(12, 0.75, (const double[3]){0.25, 0, 0}, &MAT, NULL, 5.0, false, t, true);
    assert_int_equal(analytic_find_spheres(s, NULL, &sp, &n), ILLUM_OK);
    double c[3];
    for (int k = 0; k < 3; k++) c[k] = t[12 + k] + t[k] * 0.25; /* model (0.25, 0, 0) */
    for (int k = 0; k < 3; k++) assert_true(fabs(sp[0].centre[k] - c[k]) < 1e-5);
    assert_true(fabs(sp[0].radius - 1.5) < 1e-5);
    free(sp);
    illum_scene_destroy(s);
}

/* Light from the eye: N = L = V = (0, 0, 1) at the centre, R·V = 1. */
static void test_centre_facing_light(void **state) {
    (void)state;
    const illum_light head_on = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 2.0f,
                                 .direction = {0, 0, -1}};
    for (int ortho = 0; ortho < 2; ortho++) {
        illum_scene *s = one_sphere(16, 1.0, (const double[3]){0, 0, 0}, &MAT, &head_on, 5.0, ortho, NULL, true);
        illum_image img;
        assert_int_equal(analytic_render(s, &(analytic_desc){.width = SIZE, .height = SIZE, .depth = true},
                                         &img), ILLUM_OK);
        const float *px = pixel(&img, SIZE / 2, SIZE / 2);
        for (int c = 0; c < 3; c++) {
            double want = (double)MAT.ka[c] * (double)0.05f + 2.0 * ((double)MAT.kd[c] + (double)MAT.ks[c]);
            assert_true(fabs(px[c] - want) <= want * 0x1p-23);
        }
        assert_true(px[3] == 1.0f);
        assert_true(fabsf(img.depth[(SIZE / 2) * SIZE + SIZE / 2] - 4.0f) < 1e-6f);
        /* a corner misses the sphere: empty, depth +inf */
        assert_true(pixel(&img, 0, 0)[3] == 0.0f && pixel(&img, 0, 0)[0] == 0.0f);
        assert_true(isinf(img.depth[0]));
        illum_image_release(&img);
        illum_scene_destroy(s);
    }
}

/* Light from +X, no specular: the centre column is the terminator
 * (N·L = 0: ambient only), the left half ambient only, the right half
 * k_a I_a + k_d N_x with the hit point solved here. */
static void test_terminator(void **state) {
    (void)state;
    illum_material m = MAT;
    m.ks[0] = m.ks[1] = m.ks[2] = 0.0f;
    const illum_light side = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 1.0f,
                              .direction = {-1, 0, 0}};
    illum_scene *s = one_sphere(16, 1.0, (const double[3]){0, 0, 0}, &m, &side, 5.0, false, NULL, true);
    illum_image img;
    assert_int_equal(analytic_render(s, &(analytic_desc){.width = SIZE, .height = SIZE}, &img), ILLUM_OK);
    const int y = SIZE / 2;
    const double sx = 1.0 / tan(0.5 * (double)(float)(40.0 * PI / 180.0)); /* aspect 1 */
    int lit = 0, dark = 0;
    for (int x = 0; x < SIZE; x++) {
        const float *px = pixel(&img, x, y);
        double d[3] = {((x + 0.5) * 2.0 / SIZE - 1.0) / sx, 0.0, -1.0};
        /* |t d − (0, 0, −5)|² = 1 */
        double a = d[0] * d[0] + 1.0, b = 5.0, k = 25.0 - 1.0, disc = b * b - a * k;
        if (disc < 0.0) {
            assert_true(px[3] == 0.0f);
            continue;
        }
        double t = (b - sqrt(disc)) / a, nx = t * d[0]; /* N = P − c, r = 1 */
        assert_true(px[3] == 1.0f);
        for (int c = 0; c < 3; c++) {
            double want = (double)m.ka[c] * (double)0.05f + (double)m.kd[c] * fmax(nx, 0.0);
            assert_true(fabs(px[c] - want) <= 1e-6);
        }
        if (x <= SIZE / 2) {
            dark++;
            for (int c = 0; c < 3; c++) assert_true(px[c] == (float)((double)m.ka[c] * (double)0.05f));
        } else {
            lit++;
            assert_true(px[0] > (float)(m.ka[0] * 0.05f));
        }
    }
    assert_true(lit > 3 && dark > 3);
    illum_image_release(&img);
    illum_scene_destroy(s);
}

/* The board: the rasteriser's Phong image of spheres-64 approximates the
 * analytic one — coverage nearly the same, errors in the covered pixels
 * small — so both use the same camera, projection and pixel centres. */
static void test_board_against_raster(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-64", NULL, &s), ILLUM_OK);
    illum_image ana, ras;
    assert_int_equal(analytic_render(s, &(analytic_desc){.width = 320, .height = 180}, &ana), ILLUM_OK);
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = 320, .height = 180,
                                                                  .precision = ILLUM_PRECISION_EXACT,
                                                                  .threads = 2}, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_renderer_image(r, &ras);
    compare_result c;
    assert_int_equal(compare_images(&ana, &ras, &c), ILLUM_OK);
    assert_true(c.covered > 10000);
    assert_true(c.mismatch * 100 < c.covered); /* < 1 % on the silhouettes */
    assert_true(c.rgb_both.rms < 2e-3);
    assert_true(c.rgb_both.max < 0.1);
    illum_renderer_destroy(r);
    illum_image_release(&ana);
    illum_scene_destroy(s);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_paths),
        cmocka_unit_test(test_fit_board),
        cmocka_unit_test(test_centre_facing_light),
        cmocka_unit_test(test_terminator),
        cmocka_unit_test(test_board_against_raster),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
