/*
 * scene — the builder's error paths, the built-in scenes of BENCH.md
 * (exact triangle counts, materials, lights, camera), the bounding sphere
 * and the default camera of SHADING.md §5.
 */
#include "scene.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

static void builder_errors(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint32_t bad_idx[3] = {0, 1, 3};
    illum_mesh m = {.positions = pos, .vertex_count = 3};
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_INVALID_ARGUMENT); /* no material 0 */
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &(illum_material){.kd = {1, 1, 1}}, &mi), ILLUM_OK);
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
    m.indices = bad_idx, m.index_count = 3;
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_INVALID_ARGUMENT); /* index 3 of 3 */
    m.index_count = 2;
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_INVALID_ARGUMENT); /* not 3k */
    /* a NULL scene or mesh is asserted (tests/test_api.c); NULL positions with vertices is not */
    illum_mesh nopos = {.vertex_count = 3};
    assert_int_equal(illum_scene_add_mesh(s, &nopos), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_scene_add_light(s, &(illum_light){.type = ILLUM_LIGHT_COUNT}),
                     ILLUM_INVALID_ARGUMENT);
    illum_camera c = {.yfov = 1.0f, .znear = 1.0f, .zfar = 0.5f};
    assert_int_equal(illum_scene_set_camera(s, &c), ILLUM_INVALID_ARGUMENT); /* far < near */
    c.zfar = 0.0f, c.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, c.ymag = 1.0f;
    assert_int_equal(illum_scene_set_camera(s, &c), ILLUM_INVALID_ARGUMENT); /* ortho, infinite */
    c.projection = ILLUM_PROJECTION_PERSPECTIVE, c.yfov = 4.0f;
    assert_int_equal(illum_scene_set_camera(s, &c), ILLUM_INVALID_ARGUMENT); /* fov ≥ π */
    assert_int_equal(illum_camera_look_at((const float[3]){1, 2, 3}, (const float[3]){1, 2, 3}, NULL, &c),
                     ILLUM_INVALID_ARGUMENT);
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 5, 0}, NULL, &c),
                     ILLUM_INVALID_ARGUMENT); /* up parallel to the view */
    illum_scene_info info;
    illum_scene_get_info(s, &info);
    assert_int_equal(info.meshes, 1);
    assert_int_equal(info.triangles, 1);
    illum_scene_destroy(s);
    illum_scene_destroy(NULL);
}

static void generated_scenes(void **state) {
    (void)state;
    static const struct { const char *name; uint64_t tris; uint32_t meshes; } cases[] = {
        {"spheres-16", 61440, 64}, {"spheres-64", 1032192, 64}, {"spheres-2", 64 * 8, 64},
        {"overdraw-8", 16, 1}, {"overdraw-1", 2, 1},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        illum_scene *s;
        assert_int_equal(illum_scene_generate(cases[k].name, NULL, &s), ILLUM_OK);
        illum_scene_info info;
        illum_scene_get_info(s, &info);
        assert_int_equal(info.triangles, cases[k].tris);
        assert_int_equal(info.meshes, cases[k].meshes);
        assert_int_equal(info.lights, 3);
        assert_true(info.has_camera);
        if (cases[k].meshes == 64) {
            /* sphere (i, j) = mesh 8 j + i: n = 2^(i+1), k_s = 0.1 + 0.1 j */
            const illum_material *m = &s->materials[s->meshes[8 * 5 + 3].material];
            assert_true(m->shininess == 16.0f && fabsf(m->ks[0] - 0.6f) < 1e-7f);
            assert_true(m->kd[0] == 0.60f && m->ka[2] == 0.20f && !m->double_sided);
            assert_true(fabs(s->camera.view[14] + 14.0f) < 1e-6);
        }
        illum_scene_destroy(s);
    }
    static const char *const bad[] = {"spheres-1", "spheres-0", "spheres-1025", "spheres-x", "spheres-",
                                      "spheres-08", "overdraw-0", "overdraw-4097", "cubes-3", ""};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        illum_scene *s = (illum_scene *)1;
        assert_int_equal(illum_scene_generate(bad[k], NULL, &s), ILLUM_NOT_FOUND);
        assert_null(s);
    }
}

static void bounds_and_default_camera(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    double c[3], r;
    scene_bounds(s, c, &r); /* nothing drawn: the origin and ρ = 1 */
    assert_true(c[0] == 0 && c[1] == 0 && c[2] == 0 && r == 1.0);
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &(illum_material){.kd = {1, 1, 1}}, &mi), ILLUM_OK);
    /* the fourth vertex is used by no triangle: not drawn, not counted */
    const float pos[12] = {1, 2, 3, 5, 2, 3, 1, 6, 3, 1000, 1000, 1000};
    const uint32_t idx[3] = {0, 1, 2};
    illum_mesh m = {.positions = pos, .indices = idx, .index_count = 3, .vertex_count = 4,
                    .transform = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}};
    assert_int_equal(illum_scene_add_mesh(s, &m), ILLUM_OK);
    scene_bounds(s, c, &r); /* box (11..15, 2..6, 3): centre (13, 4, 3), ρ = √8 */
    assert_true(fabs(c[0] - 13) < 1e-12 && fabs(c[1] - 4) < 1e-12 && fabs(c[2] - 3) < 1e-12);
    assert_true(fabs(r - sqrt(8.0)) < 1e-12);
    illum_camera cam;
    scene_camera(s, 16.0 / 9.0, &cam);
    double delta = 1.1 * sqrt(8.0) / sin(22.5 * 3.14159265358979323846 / 180.0);
    assert_true(fabs(cam.view[12] + 13) < 1e-5 && fabs(cam.view[13] + 4) < 1e-5);
    assert_true(fabs(cam.view[14] + (3 + delta)) < 1e-4);
    assert_true(fabs(cam.znear - (delta - 1.5 * sqrt(8.0))) < 1e-4);
    assert_true(fabs(cam.zfar - (delta + 1.5 * sqrt(8.0))) < 1e-4);
    assert_true(fabs(cam.yfov - 45.0 * 3.14159265358979323846 / 180.0) < 1e-6);
    illum_scene_destroy(s);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(builder_errors),
        cmocka_unit_test(generated_scenes),
        cmocka_unit_test(bounds_and_default_camera),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
