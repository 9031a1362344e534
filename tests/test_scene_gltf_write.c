/*
 * test_scene_gltf_write — the glTF writer (src/scene_gltf_write.c), read
 * back by the importer (src/scene_gltf.cpp).
 *
 * Error paths first (NULL, non-finite values, a place that cannot be
 * written: no file left behind), then round trips: a hand-built scene with
 * every kind of light, a mirrored mesh and a mesh without normals comes back
 * field for field and bit for bit; the built-in BENCH.md scenes come back
 * with their triangle counts and render to the identical image.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "scene.h"
#include "support.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmpdir[64];

static int setup_dir(void **state) {
    (void)state;
    strcpy(tmpdir, "/tmp/illum_gltf_write_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_dir(void **state) {
    (void)state;
    DIR *d = opendir(tmpdir);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (e->d_name[0] == '.') continue;
            char p[512];
            snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
            if (unlink(p) != 0) rmdir(p);
        }
        closedir(d);
    }
    rmdir(tmpdir);
    return 0;
}

static int count_files(void) {
    DIR *d = opendir(tmpdir);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (e->d_name[0] != '.') n++;
    if (d) closedir(d);
    return n;
}

static void tmp_path(char *out, size_t n, const char *name) {
    snprintf(out, n, "%s/%s", tmpdir, name);
}

/* A small scene with a bit of everything. */
static illum_scene *make_scene(void) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    illum_material m0 = {.ka = {0.1f, 0.2f, 0.3f}, .kd = {0.7f, 0.6f, 0.5f},
                         .ks = {0.3f, 0.3f, 0.3f}, .shininess = 17.5f};
    illum_material m1 = {.kd = {1.0f / 3.0f, 0.25f, 2.0f}, .ks = {0.04f, 0.04f, 0.04f},
                         .double_sided = true, .emissive = {2.5f, 0.1f, 0.0f}};
    illum_material m2 = {.kd = {0.5f, 0.5f, 0.5f}, .emissive = {0.3f, 0.2f, 1.0f / 7.0f}};
    uint32_t i0, i1, i2;
    assert_int_equal(illum_scene_add_material(s, &m0, &i0), ILLUM_OK);
    assert_int_equal(illum_scene_add_material(s, &m1, &i1), ILLUM_OK);
    assert_int_equal(illum_scene_add_material(s, &m2, &i2), ILLUM_OK);
    /* A tetrahedron with normals; again mirrored and without normals. */
    const float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1.0f / 3.0f};
    const float nrm[12] = {-0.57735f, -0.57735f, -0.57735f, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const uint32_t idx[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    illum_mesh a = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 4,
                    .index_count = 12, .material = i0};
    assert_int_equal(illum_scene_add_mesh(s, &a), ILLUM_OK);
    illum_mesh b = a;
    b.normals = NULL;
    b.material = i1;
    const float mirror[16] = {-1, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0, 2, 0, 0.1f, 0.2f, -3, 1};
    memcpy(b.transform, mirror, sizeof mirror);
    assert_int_equal(illum_scene_add_mesh(s, &b), ILLUM_OK);
    illum_mesh empty = {.positions = pos, .vertex_count = 0, .material = i0};
    assert_int_equal(illum_scene_add_mesh(s, &empty), ILLUM_OK); /* draws nothing */
    const float col[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5f, 0.25f, 1.0f / 3.0f};
    illum_mesh colored = a;
    colored.colors = col;
    colored.material = i2;
    assert_int_equal(illum_scene_add_mesh(s, &colored), ILLUM_OK);
    illum_mesh c = a; /* shares normals and indices with a */
    const float shifted[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1};
    memcpy(c.transform, shifted, sizeof shifted);
    assert_int_equal(illum_scene_add_mesh(s, &c), ILLUM_OK);

    double d[3] = {0.3, -0.7, 0.2}, len = sqrt(0.62);
    illum_light sun = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 0.9f, 0.8f}, .intensity = 0.8f};
    for (int k = 0; k < 3; k++) sun.direction[k] = (float)(d[k] / len);
    illum_light pt = {.type = ILLUM_LIGHT_POINT, .color = {0.3f, 0.4f, 1}, .intensity = 20,
                      .position = {-5, -2, 5.1f}, .range = 12.5f};
    illum_light spot = {.type = ILLUM_LIGHT_SPOT, .color = {1, 1, 1}, .intensity = 7,
                        .position = {0.1f, 3, 0.2f}, .direction = {0, -1, 0},
                        .inner_cone = 0.1f, .outer_cone = 0.7f};
    illum_light spot2 = spot;
    for (int k = 0; k < 3; k++) spot2.direction[k] = (float)(-d[k] / len);
    assert_int_equal(illum_scene_add_light(s, &sun), ILLUM_OK);
    assert_int_equal(illum_scene_add_light(s, &pt), ILLUM_OK);
    assert_int_equal(illum_scene_add_light(s, &spot), ILLUM_OK);
    assert_int_equal(illum_scene_add_light(s, &spot2), ILLUM_OK);
    illum_scene_set_ambient(s, (const float[3]){0.05f, 0.1f, 0.125f});
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 0.6981317f,
                        .znear = 0.1f, .zfar = 0};
    for (int i = 0; i < 16; i++) cam.view[i] = i % 5 == 0 ? 1.0f : 0.0f;
    cam.view[12] = -0.5f, cam.view[14] = -14.0f;
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

static illum_scene *reload(const char *path) {
    support_log cap = {0};
    illum_gltf_options o = {.logger = {support_log_fn, &cap}};
    illum_scene *s = NULL;
    illum_result r = illum_scene_load_gltf(path, &o, &s);
    if (r != ILLUM_OK || cap.errors || cap.warnings) print_error("%s", cap.text);
    assert_int_equal(r, ILLUM_OK);
    assert_int_equal(cap.warnings, 0);
    return s;
}

/* Everything a frame reads, compared bit for bit (mesh by mesh: the writer
 * leaves out meshes that draw nothing). */
static void assert_same_scene(const illum_scene *a, const illum_scene *b) {
    size_t j = 0;
    for (size_t i = 0; i < a->mesh_count; i++) {
        const scene_mesh *x = &a->meshes[i];
        if (x->triangle_count == 0 || x->vertex_count == 0) continue;
        assert_true(j < b->mesh_count);
        const scene_mesh *y = &b->meshes[j++];
        assert_int_equal(x->vertex_count, y->vertex_count);
        assert_int_equal(x->triangle_count, y->triangle_count);
        assert_memory_equal(x->positions, y->positions, x->vertex_count * 12u);
        assert_int_equal(x->normals == NULL, y->normals == NULL);
        if (x->normals) assert_memory_equal(x->normals, y->normals, x->vertex_count * 12u);
        assert_int_equal(x->colors == NULL, y->colors == NULL);
        if (x->colors) assert_memory_equal(x->colors, y->colors, x->vertex_count * 12u);
        assert_memory_equal(x->indices, y->indices, x->triangle_count * 12u);
        assert_memory_equal(x->transform, y->transform, sizeof x->transform);
        assert_memory_equal(&a->materials[x->material], &b->materials[y->material],
                            offsetof(illum_material, double_sided));
        assert_int_equal(a->materials[x->material].double_sided,
                         b->materials[y->material].double_sided);
        assert_memory_equal(a->materials[x->material].emissive, b->materials[y->material].emissive,
                            sizeof(float[3]));
    }
    assert_int_equal(j, b->mesh_count);
    assert_int_equal(a->light_count, b->light_count);
    for (size_t i = 0; i < a->light_count; i++) {
        const illum_light *x = &a->lights[i], *y = &b->lights[i];
        assert_int_equal(x->type, y->type);
        assert_memory_equal(x->color, y->color, sizeof x->color);
        assert_true(x->intensity == y->intensity && x->range == y->range);
        if (x->type != ILLUM_LIGHT_DIRECTIONAL)
            assert_memory_equal(x->position, y->position, sizeof x->position);
        if (x->type != ILLUM_LIGHT_POINT)
            assert_memory_equal(x->direction, y->direction, sizeof x->direction);
        if (x->type == ILLUM_LIGHT_SPOT)
            assert_true(x->inner_cone == y->inner_cone && x->outer_cone == y->outer_cone);
    }
    assert_memory_equal(a->ambient, b->ambient, sizeof a->ambient);
    assert_int_equal(a->has_camera, b->has_camera);
    if (a->has_camera) {
        assert_int_equal(a->camera.projection, b->camera.projection);
        for (int i = 0; i < 16; i++) assert_true(a->camera.view[i] == b->camera.view[i]);
        assert_true(a->camera.znear == b->camera.znear && a->camera.zfar == b->camera.zfar);
        if (a->camera.projection == ILLUM_PROJECTION_ORTHOGRAPHIC)
            assert_true(a->camera.ymag == b->camera.ymag);
        else
            assert_true(a->camera.yfov == b->camera.yfov);
    }
}

/* ---- Error paths ------------------------------------------------------ */

static void test_null_arguments(void **state) {
    (void)state;
    illum_scene *s = make_scene();
    char p[256];
    tmp_path(p, sizeof p, "n.gltf");
    /* a NULL scene or path is asserted (tests/test_api.c) */
    assert_int_equal(illum_scene_write_gltf(s, "", NULL), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(count_files(), 0);
    illum_scene_destroy(s);
}

static void test_non_finite_refused(void **state) {
    (void)state;
    illum_scene *s = make_scene();
    s->materials[1].ks[1] = NAN; /* JSON cannot hold it */
    char p[256];
    tmp_path(p, sizeof p, "nan.gltf");
    support_log cap = {0};
    illum_logger log = {support_log_fn, &cap};
    assert_int_equal(illum_scene_write_gltf(s, p, &log), ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(cap.text, "material 1"));
    s->materials[1].ks[1] = 0.5f;
    s->lights[2].intensity = INFINITY;
    assert_int_equal(illum_scene_write_gltf(s, p, &log), ILLUM_INVALID_ARGUMENT);
    assert_int_equal(count_files(), 0);
    illum_scene_destroy(s);
}

static void test_failure_leaves_no_file(void **state) {
    (void)state;
    illum_scene *s = make_scene();
    support_log cap = {0};
    illum_logger log = {support_log_fn, &cap};
    assert_int_equal(illum_scene_write_gltf(s, "/nonexistent/dir/x.gltf", &log), ILLUM_IO_ERROR);
    assert_non_null(strstr(cap.text, "/nonexistent/dir/x.bin"));
    /* x.bin is a folder: the .bin cannot be renamed into place; then
     * neither x.gltf nor a temporary file may stay. */
    char p[256], b[256];
    tmp_path(p, sizeof p, "x.gltf");
    tmp_path(b, sizeof b, "x.bin");
    assert_int_equal(mkdir(b, 0755), 0);
    char inside[300];
    snprintf(inside, sizeof inside, "%s/keep", b);
    FILE *f = fopen(inside, "w");
    fclose(f);
    assert_int_equal(illum_scene_write_gltf(s, p, &log), ILLUM_IO_ERROR);
    assert_int_equal(count_files(), 1); /* only the folder */
    unlink(inside);
    rmdir(b);
    /* x.gltf is a folder: the .bin renamed already is taken back. */
    assert_int_equal(mkdir(p, 0755), 0);
    snprintf(inside, sizeof inside, "%s/keep", p);
    f = fopen(inside, "w");
    fclose(f);
    assert_int_equal(illum_scene_write_gltf(s, p, &log), ILLUM_IO_ERROR);
    assert_int_equal(count_files(), 1);
    unlink(inside);
    rmdir(p);
    illum_scene_destroy(s);
}

/* ---- Round trips ------------------------------------------------------- */

static void test_round_trip(void **state) {
    (void)state;
    illum_scene *s = make_scene();
    char p[256];
    tmp_path(p, sizeof p, "scene one.gltf"); /* a space: the URI is encoded */
    assert_int_equal(illum_scene_write_gltf(s, p, NULL), ILLUM_OK);
    assert_int_equal(count_files(), 2);
    illum_scene *t = reload(p);
    assert_int_equal(t->mesh_count, 4);
    assert_same_scene(s, t);
    /* The mirrored mesh came back with its own winding (the writer swapped,
     * the importer swapped back). */
    assert_int_equal(t->meshes[1].indices[1], 2);

    /* Written again from the loaded scene: the same bytes. */
    char q[256];
    tmp_path(q, sizeof q, "again.gltf");
    assert_int_equal(illum_scene_write_gltf(t, q, NULL), ILLUM_OK);
    illum_scene *u = reload(q);
    assert_same_scene(t, u);
    illum_scene_destroy(u);
    illum_scene_destroy(t);

    /* A rotated camera: its view comes back bit for bit too. */
    for (int k = 0; k < 20; k++) {
        float eye[3] = {(float)k * 0.37f - 3.0f, 1.0f + (float)(k % 3), 6.0f - (float)k * 0.2f};
        float at[3] = {0.1f, -0.2f, 0.3f};
        assert_int_equal(illum_camera_look_at(eye, at, NULL, &s->camera), ILLUM_OK);
        assert_int_equal(illum_scene_write_gltf(s, p, NULL), ILLUM_OK);
        t = reload(p);
        assert_same_scene(s, t);
        illum_scene_destroy(t);
    }

    /* Orthographic camera, no lights, no camera: each comes back. */
    s->camera.projection = ILLUM_PROJECTION_ORTHOGRAPHIC;
    s->camera.ymag = 2.5f;
    s->camera.zfar = 40.0f;
    s->light_count = 0;
    assert_int_equal(illum_scene_write_gltf(s, p, NULL), ILLUM_OK);
    t = reload(p);
    assert_same_scene(s, t);
    illum_scene_destroy(t);
    s->has_camera = false;
    assert_int_equal(illum_scene_write_gltf(s, p, NULL), ILLUM_OK);
    t = reload(p);
    assert_same_scene(s, t);
    illum_scene_destroy(t);
    illum_scene_destroy(s);

    /* An empty scene: valid glTF with no buffer. */
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    assert_int_equal(illum_scene_write_gltf(s, p, NULL), ILLUM_OK);
    t = reload(p);
    assert_int_equal(t->mesh_count, 0);
    illum_scene_destroy(t);
    illum_scene_destroy(s);
}

/* Renders a and b in every mode; the images must be identical. */
static void assert_same_image(const illum_scene *a, const illum_scene *b, int w, int h) {
    static const illum_shading modes[3] = {ILLUM_SHADING_FLAT, ILLUM_SHADING_GOURAUD,
                                           ILLUM_SHADING_PHONG};
    for (int m = 0; m < 3; m++) {
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = w, .height = h,
                                                                       .shading = modes[m]},
                                               &r),
                         ILLUM_OK);
        size_t n = (size_t)w * (size_t)h * 4;
        float *first = malloc(n * sizeof(float));
        illum_image img;
        assert_int_equal(illum_render(r, a), ILLUM_OK);
        illum_renderer_image(r, &img);
        memcpy(first, img.rgba, n * sizeof(float));
        assert_int_equal(illum_render(r, b), ILLUM_OK);
        illum_renderer_image(r, &img);
        double covered = 0.0;
        for (size_t i = 3; i < n; i += 4) covered += first[i];
        assert_true(covered > 0.0); /* something was drawn */
        assert_memory_equal(first, img.rgba, n * sizeof(float));
        free(first);
        illum_renderer_destroy(r);
    }
}

static void round_trip_builtin(const char *name, uint64_t triangles, int w, int h) {
    illum_scene *s;
    assert_int_equal(illum_scene_generate(name, NULL, &s), ILLUM_OK);
    char p[256];
    snprintf(p, sizeof p, "%s/%s.gltf", tmpdir, name);
    assert_int_equal(illum_scene_write_gltf(s, p, NULL), ILLUM_OK);
    illum_scene *t = reload(p);
    illum_scene_info info;
    illum_scene_get_info(t, &info);
    assert_int_equal(info.triangles, triangles);
    assert_same_scene(s, t);
    assert_same_image(s, t, w, h);
    illum_scene_destroy(t);
    illum_scene_destroy(s);
}

static void test_builtin_spheres(void **state) {
    (void)state;
    round_trip_builtin("spheres-4", 64ull * 4 * 4 * 3, 192, 108);
    round_trip_builtin("spheres-16", 61440, 320, 180);
    round_trip_builtin("spheres-64", 1032192, 480, 270); /* BENCH.md's count */
    /* The 64 spheres share one normal and one index accessor. */
    char p[256];
    snprintf(p, sizeof p, "%s/spheres-16.bin", tmpdir);
    struct stat st;
    assert_int_equal(stat(p, &st), 0);
    uint64_t verts = 17 * 33, expect = 64 * verts * 12 + verts * 12 + 4 * 16 * 15 * 12;
    assert_int_equal((uint64_t)st.st_size, expect);
}

static void test_builtin_overdraw(void **state) {
    (void)state;
    round_trip_builtin("overdraw-1", 2, 160, 90);
    round_trip_builtin("overdraw-8", 16, 160, 90);
}

/* The program (ILLUM, set by make check): illum gen and illum info. */
static int run(const char *cmd, char *out, size_t cap) {
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t n = fread(out, 1, cap - 1, p);
    out[n] = 0;
    return pclose(p);
}

static void test_cli(void **state) {
    (void)state;
    char illum[1024];
    support_program(illum); /* skipped (or failed, ILLUM_REQUIRE_EXT=1) without it */
    char cmd[2048], out[65536], p[256];
    tmp_path(p, sizeof p, "s8.gltf");
    snprintf(cmd, sizeof cmd, "%s gen spheres-8 %s 2>&1", illum, p);
    assert_int_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "14336 triangles")); /* 64 · 4 S (S − 1) */
    assert_int_equal(count_files(), 2);
    illum_scene *s = reload(p);
    illum_scene_info info;
    illum_scene_get_info(s, &info);
    assert_int_equal(info.triangles, 14336);
    assert_int_equal(info.lights, 3);
    illum_scene_destroy(s);

    snprintf(cmd, sizeof cmd, "%s info %s 2>&1", illum, p);
    assert_int_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "64 meshes, 14336 triangles"));
    assert_non_null(strstr(out, "perspective, vertical field of view 40°"));
    assert_non_null(strstr(out, "point       colour (1, 0.9, 0.8) × 60  at (4, 4, 6)"));
    assert_non_null(strstr(out, "(0.6, 0.25, 0.2)"));
    assert_non_null(strstr(out, "eye (0, 0, 14)"));
    snprintf(cmd, sizeof cmd, "%s info overdraw-3 --all 2>&1", illum);
    assert_int_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "1 meshes, 6 triangles"));
    snprintf(cmd, sizeof cmd, "%s info --help 2>&1", illum);
    assert_int_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "usage: illum info"));
    snprintf(cmd, sizeof cmd, "%s gen --help 2>&1", illum);
    assert_int_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "usage: illum gen"));

    /* Failures: a message, a non-zero status, no file. */
    tmp_path(p, sizeof p, "bad.gltf");
    snprintf(cmd, sizeof cmd, "%s gen spheres-1 %s 2>&1", illum, p);
    assert_int_not_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "spheres-1"));
    assert_int_equal(count_files(), 2);
    snprintf(cmd, sizeof cmd, "%s info %s/none.gltf 2>&1", illum, tmpdir);
    assert_int_not_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "none.gltf"));
    snprintf(cmd, sizeof cmd, "%s info %s/s8.gltf --scene 1 2>&1", illum, tmpdir);
    assert_int_not_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "no scene 1"));
    snprintf(cmd, sizeof cmd, "%s info 2>&1", illum);
    assert_int_not_equal(run(cmd, out, sizeof out), 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_null_arguments, setup_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_non_finite_refused, setup_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_failure_leaves_no_file, setup_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_round_trip, setup_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_builtin_spheres, setup_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_builtin_overdraw, setup_dir, remove_dir),
        cmocka_unit_test_setup_teardown(test_cli, setup_dir, remove_dir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
