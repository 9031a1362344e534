/*
 * api — illum.h's rule for pointers and names, function by function.
 *
 * NULL: a pointer argument may be NULL only where illum.h says so; any
 * other NULL fails an assert(). Each such pointer has a death test: the call
 * runs in a child (fork), which must die of SIGABRT — not of SIGSEGV, not
 * return. The NULLs illum.h allows are called here too, and must work. A
 * value out of range is ILLUM_INVALID_ARGUMENT with a logger message naming
 * the field. The tools of the CLI (src/tools/) follow the same rule.
 *
 * Names: every value of every public enum has a name that parses back to
 * it; "default" is the DEFAULT value; an unknown name parses to _COUNT, a
 * value out of range is named "unknown".
 */
#include "illum/illum.h"
#include "support.h"
#include "tools/compare.h"
#include "tools/sheet.h"

#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

/* ---- Death tests ----------------------------------------------------------- */

/* What the fixtures of a death test hold: a scene with one material and a
 * mesh, a renderer, an image, paths in a temporary folder. Set up in the
 * parent so that only the call under test runs in the child. */
typedef struct fixture {
    illum_scene *scene;
    illum_renderer *renderer;
    illum_renderer_desc desc;
    illum_material material;
    illum_mesh mesh;
    illum_light light;
    illum_camera camera;
    illum_image image;
    illum_footprint footprint;
    illum_stats stats;
    illum_scene_info info;
    float rgba[4 * 4 * 4];
    unsigned char buf[4 * 4 * 16];
    char dir[512], exr[600], png[600], gltf[600];
} fixture;

static fixture fx;

static const float eye[3] = {0, 0, 5}, target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
static const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};

static void fixture_init(void) {
    memset(&fx, 0, sizeof fx);
    assert_int_equal(illum_scene_generate("spheres-4", NULL, &fx.scene), ILLUM_OK);
    fx.desc = (illum_renderer_desc){.width = 16, .height = 8, .threads = 1};
    assert_int_equal(illum_renderer_create(&fx.desc, &fx.renderer), ILLUM_OK);
    fx.material = (illum_material){.kd = {1, 1, 1}};
    fx.mesh = (illum_mesh){.positions = tri, .vertex_count = 3};
    fx.light = (illum_light){.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 1,
                             .direction = {0, 0, -1}};
    fx.camera = (illum_camera){.yfov = 1.0f, .znear = 0.1f, .zfar = 10.0f};
    for (int i = 0; i < 64; i++) fx.rgba[i] = 0.5f;
    fx.image = (illum_image){.width = 4, .height = 4, .rgba = fx.rgba};
    support_temp_dir("api", fx.dir, sizeof fx.dir);
    snprintf(fx.exr, sizeof fx.exr, "%s/a.exr", fx.dir);
    snprintf(fx.png, sizeof fx.png, "%s/a.png", fx.dir);
    snprintf(fx.gltf, sizeof fx.gltf, "%s/a.gltf", fx.dir);
}

static void fixture_free(void) {
    illum_renderer_destroy(fx.renderer);
    illum_scene_destroy(fx.scene);
    support_remove_dir(fx.dir);
}

/* Runs call in a child; the status it ended with. */
static int run_child(void (*call)(void)) {
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        /* cmocka catches these to report a crash; here a crash is a result */
        static const int sigs[] = {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGSYS};
        for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) signal(sigs[i], SIG_DFL);
        int null = open("/dev/null", O_WRONLY); /* the assertion's message */
        if (null >= 0) dup2(null, 2);
        call();
        _exit(0);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    return status;
}

typedef struct death {
    const char *what; /* the call, as written */
    void (*call)(void);
} death;

/* DEATH(name, statement): a function that makes the call, and its row. */
#define DEATH(name, ...) \
    static void name(void) { __VA_ARGS__; }

/* Scene. */
DEATH(d_scene_create_out, illum_scene_create(&(illum_scene_desc){0}, NULL))
DEATH(d_add_material_scene, illum_scene_add_material(NULL, &fx.material, NULL))
DEATH(d_add_material_material, illum_scene_add_material(fx.scene, NULL, NULL))
DEATH(d_add_mesh_scene, illum_scene_add_mesh(NULL, &fx.mesh))
DEATH(d_add_mesh_mesh, illum_scene_add_mesh(fx.scene, NULL))
DEATH(d_add_light_scene, illum_scene_add_light(NULL, &fx.light))
DEATH(d_add_light_light, illum_scene_add_light(fx.scene, NULL))
DEATH(d_set_camera_scene, illum_scene_set_camera(NULL, &fx.camera))
DEATH(d_set_camera_camera, illum_scene_set_camera(fx.scene, NULL))
DEATH(d_set_ambient_scene, illum_scene_set_ambient(NULL, eye))
DEATH(d_set_ambient_rgb, illum_scene_set_ambient(fx.scene, NULL))
DEATH(d_get_info_scene, illum_scene_get_info(NULL, &fx.info))
DEATH(d_get_info_info, illum_scene_get_info(fx.scene, NULL))
DEATH(d_get_camera_scene, illum_scene_get_camera(NULL, 1.0f, &fx.camera))
DEATH(d_get_camera_camera, illum_scene_get_camera(fx.scene, 1.0f, NULL))
DEATH(d_clear_camera, illum_scene_clear_camera(NULL))
DEATH(d_clear_lights, illum_scene_clear_lights(NULL))
DEATH(d_look_at_eye, illum_camera_look_at(NULL, target, up, &fx.camera))
DEATH(d_look_at_target, illum_camera_look_at(eye, NULL, up, &fx.camera))
DEATH(d_look_at_cam, illum_camera_look_at(eye, target, up, NULL))
DEATH(d_generate_name, illum_scene_generate(NULL, NULL, &fx.scene))
DEATH(d_generate_out, illum_scene_generate("spheres-4", NULL, NULL))
/* Renderer (render.c and the files split out of it). */
DEATH(d_desc_defaults, illum_renderer_desc_defaults(NULL))
DEATH(d_renderer_create_out, illum_renderer_create(&fx.desc, NULL))
DEATH(d_render_renderer, illum_render(NULL, fx.scene))
DEATH(d_render_scene, illum_render(fx.renderer, NULL))
DEATH(d_footprint_out, illum_renderer_footprint(&fx.desc, NULL, NULL))
DEATH(d_reserve_renderer, illum_renderer_reserve(NULL, fx.scene))
DEATH(d_reserve_scene, illum_renderer_reserve(fx.renderer, NULL))
DEATH(d_renderer_image_renderer, illum_renderer_image(NULL, &fx.image))
DEATH(d_renderer_image_image, illum_renderer_image(fx.renderer, NULL))
DEATH(d_stats_renderer, illum_renderer_stats(NULL, &fx.stats))
DEATH(d_stats_stats, illum_renderer_stats(fx.renderer, NULL))
/* Display formats and output. */
DEATH(d_convert_image, illum_image_convert(NULL, 0, 1, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, NULL, false,
                                           fx.buf, sizeof fx.buf))
DEATH(d_convert_dst, illum_image_convert(&fx.image, 0, 1, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, NULL, false,
                                         NULL, 64))
DEATH(d_auto_exposure, (void)illum_image_auto_exposure(NULL))
DEATH(d_write_exr_image, illum_image_write_exr(NULL, fx.exr, NULL))
DEATH(d_write_exr_path, illum_image_write_exr(&fx.image, NULL, NULL))
DEATH(d_write_png_image, illum_image_write_png(NULL, fx.png, NULL))
DEATH(d_write_png_path, illum_image_write_png(&fx.image, NULL, NULL))
DEATH(d_read_exr_path, illum_image_read_exr(NULL, NULL, &fx.image))
DEATH(d_read_exr_image, illum_image_read_exr(fx.exr, NULL, NULL))
/* glTF. */
DEATH(d_load_gltf_path, illum_scene_load_gltf(NULL, NULL, &fx.scene))
DEATH(d_load_gltf_out, illum_scene_load_gltf(fx.gltf, NULL, NULL))
DEATH(d_load_memory_data, illum_scene_load_gltf_memory(NULL, 10, NULL, NULL, NULL, &fx.scene))
DEATH(d_load_memory_out, illum_scene_load_gltf_memory("{}", 2, NULL, NULL, NULL, NULL))
DEATH(d_write_gltf_scene, illum_scene_write_gltf(NULL, fx.gltf, NULL))
DEATH(d_write_gltf_path, illum_scene_write_gltf(fx.scene, NULL, NULL))
/* Names. */
DEATH(d_parse_light_type, illum_light_type_parse(NULL))
DEATH(d_parse_projection, illum_projection_parse(NULL))
DEATH(d_parse_shading, illum_shading_parse(NULL))
DEATH(d_parse_specular, illum_specular_parse(NULL))
DEATH(d_parse_precision, illum_precision_parse(NULL))
DEATH(d_parse_isa, illum_isa_parse(NULL))
DEATH(d_parse_pixel_format, illum_pixel_format_parse(NULL))
/* The tools. */
DEATH(d_compare_a, compare_images(NULL, &fx.image, &(compare_result){0}))
DEATH(d_compare_out, compare_images(&fx.image, &fx.image, NULL))
DEATH(d_error_map_map, compare_error_map(&fx.image, &fx.image, NULL))
DEATH(d_heatmap_path, compare_write_heatmap(&fx.image, &fx.image, &(compare_result){0}, NULL, NULL))
DEATH(d_sheet_init, sheet_canvas_init(NULL, 4, 4, (const uint8_t[3]){0}))
DEATH(d_sheet_png, sheet_write_png(NULL, fx.png, NULL))

static const death deaths[] = {
    {"illum_scene_create(&desc, NULL)", d_scene_create_out},
    {"illum_scene_add_material(NULL, &m, NULL)", d_add_material_scene},
    {"illum_scene_add_material(s, NULL, NULL)", d_add_material_material},
    {"illum_scene_add_mesh(NULL, &m)", d_add_mesh_scene},
    {"illum_scene_add_mesh(s, NULL)", d_add_mesh_mesh},
    {"illum_scene_add_light(NULL, &l)", d_add_light_scene},
    {"illum_scene_add_light(s, NULL)", d_add_light_light},
    {"illum_scene_set_camera(NULL, &c)", d_set_camera_scene},
    {"illum_scene_set_camera(s, NULL)", d_set_camera_camera},
    {"illum_scene_set_ambient(NULL, rgb)", d_set_ambient_scene},
    {"illum_scene_set_ambient(s, NULL)", d_set_ambient_rgb},
    {"illum_scene_get_info(NULL, &info)", d_get_info_scene},
    {"illum_scene_get_info(s, NULL)", d_get_info_info},
    {"illum_scene_get_camera(NULL, 1, &c)", d_get_camera_scene},
    {"illum_scene_get_camera(s, 1, NULL)", d_get_camera_camera},
    {"illum_scene_clear_camera(NULL)", d_clear_camera},
    {"illum_scene_clear_lights(NULL)", d_clear_lights},
    {"illum_camera_look_at(NULL, target, up, &c)", d_look_at_eye},
    {"illum_camera_look_at(eye, NULL, up, &c)", d_look_at_target},
    {"illum_camera_look_at(eye, target, up, NULL)", d_look_at_cam},
    {"illum_scene_generate(NULL, NULL, &s)", d_generate_name},
    {"illum_scene_generate(\"spheres-4\", NULL, NULL)", d_generate_out},
    {"illum_image_convert(NULL, …, dst, stride)", d_convert_image},
    {"illum_image_convert(&img, …, NULL, stride)", d_convert_dst},
    {"illum_image_auto_exposure(NULL)", d_auto_exposure},
    {"illum_image_write_exr(NULL, path, NULL)", d_write_exr_image},
    {"illum_image_write_exr(&img, NULL, NULL)", d_write_exr_path},
    {"illum_image_write_png(NULL, path, NULL)", d_write_png_image},
    {"illum_image_write_png(&img, NULL, NULL)", d_write_png_path},
    {"illum_image_read_exr(NULL, NULL, &img)", d_read_exr_path},
    {"illum_image_read_exr(path, NULL, NULL)", d_read_exr_image},
    {"illum_scene_load_gltf(NULL, NULL, &s)", d_load_gltf_path},
    {"illum_scene_load_gltf(path, NULL, NULL)", d_load_gltf_out},
    {"illum_scene_load_gltf_memory(NULL, 10, …, &s)", d_load_memory_data},
    {"illum_scene_load_gltf_memory(\"{}\", 2, …, NULL)", d_load_memory_out},
    {"illum_scene_write_gltf(NULL, path, NULL)", d_write_gltf_scene},
    {"illum_scene_write_gltf(s, NULL, NULL)", d_write_gltf_path},
    {"illum_light_type_parse(NULL)", d_parse_light_type},
    {"illum_projection_parse(NULL)", d_parse_projection},
    {"illum_shading_parse(NULL)", d_parse_shading},
    {"illum_specular_parse(NULL)", d_parse_specular},
    {"illum_precision_parse(NULL)", d_parse_precision},
    {"illum_isa_parse(NULL)", d_parse_isa},
    {"illum_pixel_format_parse(NULL)", d_parse_pixel_format},
    {"compare_images(NULL, &b, &r)", d_compare_a},
    {"compare_images(&a, &b, NULL)", d_compare_out},
    {"compare_error_map(&a, &b, NULL)", d_error_map_map},
    {"compare_write_heatmap(&a, &b, &r, NULL, NULL)", d_heatmap_path},
    {"sheet_canvas_init(NULL, 4, 4, bg)", d_sheet_init},
    {"sheet_write_png(NULL, path, NULL)", d_sheet_png},
};

/* The renderer's functions (render.c and the files split out of it). */
static const death render_deaths[] = {
    {"illum_renderer_desc_defaults(NULL)", d_desc_defaults},
    {"illum_renderer_create(&desc, NULL)", d_renderer_create_out},
    {"illum_render(NULL, s)", d_render_renderer},
    {"illum_render(r, NULL)", d_render_scene},
    {"illum_renderer_footprint(&desc, NULL, NULL)", d_footprint_out},
    {"illum_renderer_reserve(NULL, s)", d_reserve_renderer},
    {"illum_renderer_reserve(r, NULL)", d_reserve_scene},
    {"illum_renderer_image(NULL, &img)", d_renderer_image_renderer},
    {"illum_renderer_image(r, NULL)", d_renderer_image_image},
    {"illum_renderer_stats(NULL, &st)", d_stats_renderer},
    {"illum_renderer_stats(r, NULL)", d_stats_stats},
};

/* Runs the rows of a table; how many did not die of SIGABRT (each listed). */
static int run_deaths(const death *rows, size_t n) {
    int failed = 0;
    for (size_t i = 0; i < n; i++) {
        int st = run_child(rows[i].call);
        if (WIFSIGNALED(st) && WTERMSIG(st) == SIGABRT) continue;
        failed++;
        if (WIFSIGNALED(st))
            printf("  no assert: %s died of signal %d (%s), not SIGABRT\n", rows[i].what,
                   WTERMSIG(st), strsignal(WTERMSIG(st)));
        else
            printf("  no assert: %s returned (exit status %d)\n", rows[i].what, WEXITSTATUS(st));
    }
    printf("  %zu death tests, %d without their assert\n", n, failed);
    return failed;
}

/* Every row dies of SIGABRT. */
static void test_null_asserted(void **state) {
    (void)state;
    fixture_init();
    int failed = run_deaths(deaths, sizeof deaths / sizeof deaths[0]);
    fixture_free();
    assert_int_equal(failed, 0);
}

/* The same for the renderer (render.c and the files split out of it). */
static void test_null_asserted_renderer(void **state) {
    (void)state;
    fixture_init();
    int failed = run_deaths(render_deaths, sizeof render_deaths / sizeof render_deaths[0]);
    fixture_free();
    assert_int_equal(failed, 0);
}

/* ---- The NULLs illum.h allows ----------------------------------------------- */

static void test_null_accepted(void **state) {
    (void)state;
    fixture_init();
    /* destroy and release */
    illum_scene_destroy(NULL);
    illum_renderer_destroy(NULL);
    illum_image_release(NULL);
    illum_image zero = {0};
    illum_image_release(&zero);
    sheet_canvas_free(NULL);
    /* descriptors, options, loggers and optional outputs */
    illum_scene *s = NULL;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    assert_int_equal(illum_scene_add_material(s, &fx.material, NULL), ILLUM_OK);
    fx.mesh.normals = NULL, fx.mesh.colors = NULL, fx.mesh.indices = NULL;
    assert_int_equal(illum_scene_add_mesh(s, &fx.mesh), ILLUM_OK);
    illum_camera cam = fx.camera;
    assert_int_equal(illum_camera_look_at(eye, target, NULL, &cam), ILLUM_OK);
    assert_int_equal(illum_scene_write_gltf(s, fx.gltf, NULL), ILLUM_OK);
    illum_scene_destroy(s);
    s = NULL;
    assert_int_equal(illum_scene_load_gltf(fx.gltf, NULL, &s), ILLUM_OK);
    illum_scene_destroy(s);
    assert_int_equal(illum_scene_load_gltf_memory(NULL, 0, NULL, NULL, NULL, &s), ILLUM_PARSE_ERROR);
    assert_null(s);
    assert_int_equal(illum_scene_generate("spheres-4", NULL, &s), ILLUM_OK);
    illum_scene_destroy(s);
    assert_int_equal(illum_renderer_footprint(&fx.desc, NULL, &fx.footprint), ILLUM_OK);
    assert_int_equal(illum_renderer_footprint(NULL, NULL, &fx.footprint), ILLUM_OK); /* defaults */
    illum_renderer *r = NULL;
    assert_int_equal(illum_renderer_create(NULL, &r), ILLUM_OK); /* the defaults: 1920 x 1080 */
    illum_renderer_destroy(r);
    assert_int_equal(illum_image_convert(&fx.image, 0, 4, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, NULL, false,
                                         fx.buf, 16),
                     ILLUM_OK);
    assert_int_equal(illum_image_write_exr(&fx.image, fx.exr, NULL), ILLUM_OK);
    assert_int_equal(illum_image_write_png(&fx.image, fx.png, NULL), ILLUM_OK);
    illum_image back;
    assert_int_equal(illum_image_read_exr(fx.exr, NULL, &back), ILLUM_OK);
    illum_image_release(&back);
    assert_null(back.rgba);
    fixture_free();
}

/* ---- Values out of range: ILLUM_INVALID_ARGUMENT, the field named ------------ */

static void test_values_name_the_field(void **state) {
    (void)state;
    support_log log = {0};
    illum_scene *s = NULL;
    assert_int_equal(illum_scene_create(&(illum_scene_desc){.logger = support_logger(&log)}, &s),
                     ILLUM_OK);
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &(illum_material){.kd = {1, 1, 1}}, &mi), ILLUM_OK);
    assert_int_equal(illum_scene_add_mesh(s, &(illum_mesh){.vertex_count = 3}), ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last_error, "positions"));
    assert_int_equal(illum_scene_add_light(s, &(illum_light){.type = ILLUM_LIGHT_COUNT}),
                     ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last_error, "type"));
    assert_int_equal(illum_scene_set_camera(s, &(illum_camera){.projection = ILLUM_PROJECTION_COUNT}),
                     ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last_error, "projection"));
    illum_logger lg = support_logger(&log);
    assert_int_equal(illum_scene_write_gltf(s, "", &lg), ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last_error, "path"));
    illum_image out;
    assert_int_equal(illum_image_read_exr("", &lg, &out), ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last_error, "path"));
    illum_output_options opt = {.logger = lg};
    unsigned char buf[64];
    assert_int_equal(illum_image_convert(&(illum_image){.width = 4, .height = 4}, 0, 1,
                                         ILLUM_PIXEL_FORMAT_RGBA8_SRGB, &opt, false, buf, 16),
                     ILLUM_INVALID_ARGUMENT);
    assert_non_null(strstr(log.last_error, "rgba"));
    assert_int_equal(log.errors, 6);
    illum_scene_destroy(s);
}

/* ---- Names ------------------------------------------------------------------ */

typedef struct enum_names {
    const char *enum_name;
    int count;
    const char *(*name)(int);
    int (*parse)(const char *);
    const char *first; /* the name of value 1 */
} enum_names;

/* The pair of illum_<type>, over int. */
#define NAMES(type)                                                                            \
    static const char *type##_name(int v) { return illum_##type##_name((illum_##type)v); }      \
    static int type##_parse(const char *s) { return (int)illum_##type##_parse(s); }
NAMES(light_type)
NAMES(projection)
NAMES(shading)
NAMES(specular)
NAMES(precision)
NAMES(isa)
NAMES(pixel_format)

static const enum_names enums[] = {
    {"illum_light_type", ILLUM_LIGHT_COUNT, light_type_name, light_type_parse, "directional"},
    {"illum_projection", ILLUM_PROJECTION_COUNT, projection_name, projection_parse, "perspective"},
    {"illum_shading", ILLUM_SHADING_COUNT, shading_name, shading_parse, "flat"},
    {"illum_specular", ILLUM_SPECULAR_COUNT, specular_name, specular_parse, "phong"},
    {"illum_precision", ILLUM_PRECISION_COUNT, precision_name, precision_parse, "exact"},
    {"illum_isa", ILLUM_ISA_COUNT, isa_name, isa_parse, "scalar"},
    {"illum_pixel_format", ILLUM_PIXEL_FORMAT_COUNT, pixel_format_name, pixel_format_parse,
     "rgba32f"},
};

static void test_names(void **state) {
    (void)state;
    for (size_t e = 0; e < sizeof enums / sizeof enums[0]; e++) {
        const enum_names *t = &enums[e];
        assert_string_equal(t->name(0), "default");
        assert_string_equal(t->name(1), t->first);
        for (int v = 0; v < t->count; v++) {
            const char *n = t->name(v);
            assert_non_null(n);
            assert_true(n[0] != '\0');
            assert_string_not_equal(n, "unknown");
            if (t->parse(n) != v)
                fail_msg("%s: %d is \"%s\", which parses to %d", t->enum_name, v, n, t->parse(n));
            for (int w = 0; w < v; w++) assert_string_not_equal(n, t->name(w)); /* names differ */
        }
        assert_string_equal(t->name(t->count), "unknown");
        assert_string_equal(t->name(-1), "unknown");
        assert_int_equal(t->parse("nonsense"), t->count);
        assert_int_equal(t->parse(""), t->count);
        assert_int_equal(t->parse("unknown"), t->count);
        char upper[64];
        snprintf(upper, sizeof upper, "%s", t->first);
        upper[0] = (char)(upper[0] - 'a' + 'A');
        assert_int_equal(t->parse(upper), t->count); /* names are case-sensitive */
        char longer[64];
        snprintf(longer, sizeof longer, "%s ", t->first);
        assert_int_equal(t->parse(longer), t->count);
    }
    /* the names the CLI and ILLUM_ISA take */
    assert_int_equal(illum_shading_parse("gouraud"), ILLUM_SHADING_GOURAUD);
    assert_int_equal(illum_specular_parse("blinn"), ILLUM_SPECULAR_BLINN);
    assert_int_equal(illum_precision_parse("fast"), ILLUM_PRECISION_FAST);
    assert_int_equal(illum_isa_parse("avx512"), ILLUM_ISA_AVX512);
    assert_int_equal(illum_light_type_parse("spot"), ILLUM_LIGHT_SPOT);
    assert_int_equal(illum_projection_parse("orthographic"), ILLUM_PROJECTION_ORTHOGRAPHIC);
    assert_int_equal(illum_pixel_format_parse("rgb565"), ILLUM_PIXEL_FORMAT_RGB565);
    /* results: one message each, and one for a code out of range */
    for (int r = 0; r < ILLUM_RESULT_COUNT; r++)
        assert_string_not_equal(illum_result_str((illum_result)r), "unknown result");
    assert_string_equal(illum_result_str(ILLUM_RESULT_COUNT), "unknown result");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_values_name_the_field),
        cmocka_unit_test(test_null_accepted),
        cmocka_unit_test(test_null_asserted),
        cmocka_unit_test(test_null_asserted_renderer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
