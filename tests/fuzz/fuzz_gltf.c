/*
 * fuzz_gltf — libFuzzer target for the glTF loader: the input bytes are a
 * .glb or .gltf JSON file (illum_scene_load_gltf_memory tells them apart),
 * external buffers looked up in scenes/ (ILLUM_FUZZ_BASE overrides), so
 * that the seeds of scenes/ load with their .bin files.
 *
 * Invariants: no crash, no leak, no sanitizer report; a result of the
 * documented set; a loaded scene of up to a million triangles renders
 * (24 × 16, the mode picked by the input) and its frame keeps
 * fuzz_check.h's invariants. Built by `make fuzz` (clang, -fsanitize=
 * fuzzer,address,undefined); test_fuzz_regress.c runs the same function
 * on the committed inputs of tests/fuzz/regress/.
 */
#include "fuzz_check.h"
#include "scene.h"

#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static bool gltf_finite3(const float *v) {
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* Does the scene hold a non-finite light or material value (which may
 * rightly give NaN: inf · 0)? */
static bool gltf_nonfinite_shading(const illum_scene *s) {
    for (size_t i = 0; i < s->material_count; i++) {
        const illum_material *m = &s->materials[i];
        if (!gltf_finite3(m->ka) || !gltf_finite3(m->kd) || !gltf_finite3(m->ks) || isnan(m->shininess))
            return true;
    }
    for (size_t i = 0; i < s->light_count; i++) {
        const illum_light *l = &s->lights[i];
        if (!gltf_finite3(l->color) || !isfinite(l->intensity) || !gltf_finite3(l->position) ||
            !gltf_finite3(l->direction) || !isfinite(l->range) || !isfinite(l->inner_cone) ||
            !isfinite(l->outer_cone))
            return true;
    }
    return !gltf_finite3(s->ambient);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *base = getenv("ILLUM_FUZZ_BASE");
    illum_scene *scene = NULL;
    illum_gltf_options opt = {0};
    illum_result res = illum_scene_load_gltf_memory(data, size, base ? base : "scenes", "fuzz", &opt, &scene);
    if (res < ILLUM_OK || res >= ILLUM_RESULT_COUNT) FUZZ_FAIL("result %d out of the list", (int)res);
    if (res != ILLUM_OK) {
        if (scene) FUZZ_FAIL("a scene returned with result %d", (int)res);
        return 0;
    }
    if (!scene) FUZZ_FAIL("ILLUM_OK without a scene");
    illum_scene_info info;
    illum_scene_get_info(scene, &info);
    if (info.triangles <= 1000000) {
        illum_shading mode = (illum_shading)(ILLUM_SHADING_FLAT + (size ? data[size / 2] % 3 : 0));
        illum_renderer *r = NULL;
        /* The smallest arena (1024 records): under ASan the default 2^18
         * (38 MB) costs more than the frame; and a mesh of more than 36
         * triangles now takes the chunked big-mesh path, a scene whose
         * records fill the arena flushes the frame: both covered here. */
        illum_renderer_desc d = {.width = 24, .height = 16, .shading = mode, .depth = true, .threads = 1,
                                 .arena_records = 1024};
        if (illum_renderer_create(&d, &r) != ILLUM_OK) FUZZ_FAIL("renderer_create failed");
        res = illum_render(r, scene);
        if (res != ILLUM_OK) FUZZ_FAIL("render failed: %s", illum_result_str(res));
        fuzz_check_frame(r, gltf_nonfinite_shading(scene));
        illum_renderer_destroy(r);
    }
    illum_scene_destroy(scene);
    return 0;
}
