/*
 * fuzz_render — libFuzzer target for the renderer: the input bytes are
 * read as a scene — image size (1 … 48 × 1 … 40), mode, specular model,
 * accuracy class, thread count, reference path, Z; a camera (none: the
 * default of §5; perspective or orthographic from an eye and a target,
 * with near and far, infinite far included); ambient; up to 3 materials,
 * 4 lights, 3 meshes of up to 24 vertices and 16 triangles, normals or
 * not, transforms. Values come from a mix of small decimals, the
 * half-pixel lattice, powers of ten from 1e-38 to 1e38, raw float bits
 * (NaN, ±inf, subnormals: positions, normals, transforms and the camera
 * only) and the extremes of float; colours, reflectances, intensities,
 * ranges and cones are finite and not negative.
 *
 * Invariants: no crash, no leak, no sanitizer report; illum_render
 * returns ILLUM_OK; the frame keeps fuzz_check.h's invariants (no NaN: the
 * lights and materials are finite); and the same bits come out for 1 and
 * 2 threads (determinism).
 */
#include "fuzz_check.h"

#include <float.h>
#include <stdint.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct render_reader {
    const uint8_t *p;
    size_t n;
} render_reader;

static uint8_t render_u8(render_reader *r) {
    if (!r->n) return 0;
    r->n--;
    return *r->p++;
}

static float render_value(render_reader *r, bool finite) {
    static const float special[] = {0.0f, -0.0f, 1e-45f, 1.17549435e-38f, FLT_MAX, -FLT_MAX, 0.5f, 1.0f};
    uint8_t k = render_u8(r);
    switch (k % 8) {
    case 4: {
        uint32_t bits = (uint32_t)render_u8(r) | (uint32_t)render_u8(r) << 8 |
                        (uint32_t)render_u8(r) << 16 | (uint32_t)render_u8(r) << 24;
        float f;
        memcpy(&f, &bits, sizeof f);
        return finite && !isfinite(f) ? 0.0f : f;
    }
    case 5: {
        uint8_t b = render_u8(r);
        return (k & 8 ? -1.0f : 1.0f) * (float)pow(10.0, (double)(b % 77) - 38.0);
    }
    case 6: return special[(k >> 3) % 8];
    case 7: return (float)(int8_t)render_u8(r) * 0.5f;
    default: {
        int16_t v = (int16_t)((uint16_t)render_u8(r) | (uint16_t)render_u8(r) << 8);
        return (float)v / 1000.0f;
    }
    }
}

static void render_vec(render_reader *r, bool finite, float *v, int n) {
    for (int i = 0; i < n; i++) v[i] = render_value(r, finite);
}

/* Colours, reflectances, intensities, ranges and cone angles: finite and
 * not negative (a negative reflectance may rightly give −inf). */
static void render_amount(render_reader *r, float *v, int n) {
    for (int i = 0; i < n; i++) v[i] = fabsf(render_value(r, true));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    render_reader rd = {data, size};
    illum_renderer_desc d = {.width = 1 + render_u8(&rd) % 48, .height = 1 + render_u8(&rd) % 40};
    uint8_t f = render_u8(&rd);
    d.shading = (illum_shading)(ILLUM_SHADING_FLAT + f % 3);
    d.specular = (illum_specular)(ILLUM_SPECULAR_PHONG + (f >> 2) % 2);
    d.precision = (illum_precision)(ILLUM_PRECISION_EXACT + (f >> 3) % 3);
    d.reference = (f >> 5) & 1;
    d.depth = (f >> 6) & 1;
    d.threads = 1;
    /* The smallest arena (1024 records): the two renderers of an input
     * hold 0.98 MB instead of the 114 MB of the default 2^18 records
     * (illum_renderer_footprint, 48 × 40 Phong), and under ASan every
     * allocation that large is mapped, poisoned and unmapped again, which
     * took 80 % of the time (memset and page faults: 78 inputs a second in
     * CI, 640 now). Nothing is lost: at most 3 meshes of 16 triangles (336
     * records after clipping) fit either arena without a flush, and each
     * mesh is one small-mesh chunk with either (a chunk holds 36 triangles
     * here, 4096 by default). */
    d.arena_records = 1024;

    illum_scene *s = NULL;
    if (illum_scene_create(NULL, &s) != ILLUM_OK) FUZZ_FAIL("scene_create failed");
    uint8_t cam = render_u8(&rd) % 3;
    if (cam) {
        float eye[3], target[3];
        render_vec(&rd, false, eye, 3);
        render_vec(&rd, false, target, 3);
        illum_camera c = {.projection = cam == 1 ? ILLUM_PROJECTION_PERSPECTIVE : ILLUM_PROJECTION_ORTHOGRAPHIC,
                          .yfov = render_value(&rd, false), .ymag = render_value(&rd, false),
                          .znear = render_value(&rd, false), .zfar = render_value(&rd, false)};
        if (render_u8(&rd) & 1) c.zfar = 0.0f;
        /* rejected cameras (bad look-at, near, far, fov) leave the default */
        if (illum_camera_look_at(eye, target, NULL, &c) == ILLUM_OK) (void)illum_scene_set_camera(s, &c);
    }
    float amb[3];
    render_amount(&rd, amb, 3);
    illum_scene_set_ambient(s, amb);
    int nmat = 1 + render_u8(&rd) % 3;
    for (int i = 0; i < nmat; i++) {
        illum_material m = {0};
        render_amount(&rd, m.ka, 3);
        render_amount(&rd, m.kd, 3);
        render_amount(&rd, m.ks, 3);
        m.shininess = render_value(&rd, true);
        m.double_sided = render_u8(&rd) & 1;
        if (illum_scene_add_material(s, &m, NULL) != ILLUM_OK) FUZZ_FAIL("add_material failed");
    }
    int nlights = render_u8(&rd) % 5;
    for (int i = 0; i < nlights; i++) {
        illum_light l = {.type = (illum_light_type)(ILLUM_LIGHT_DIRECTIONAL + render_u8(&rd) % 3)};
        render_amount(&rd, l.color, 3);
        render_amount(&rd, &l.intensity, 1);
        render_vec(&rd, true, l.position, 3);
        render_vec(&rd, true, l.direction, 3);
        render_amount(&rd, &l.range, 1);
        render_amount(&rd, &l.inner_cone, 1);
        render_amount(&rd, &l.outer_cone, 1);
        if (illum_scene_add_light(s, &l) != ILLUM_OK) FUZZ_FAIL("add_light failed");
    }
    int nmesh = 1 + render_u8(&rd) % 3;
    for (int i = 0; i < nmesh; i++) {
        float pos[24 * 3], nrm[24 * 3];
        uint32_t idx[16 * 3];
        uint8_t h = render_u8(&rd);
        uint32_t nv = (uint32_t)(h % 25), ni = nv ? 3u * (uint32_t)(render_u8(&rd) % 17) : 0;
        render_vec(&rd, false, pos, (int)nv * 3);
        bool normals = h & 0x80;
        if (normals) render_vec(&rd, false, nrm, (int)nv * 3);
        for (uint32_t k = 0; k < ni; k++) idx[k] = render_u8(&rd) % nv;
        illum_mesh m = {.positions = pos, .normals = normals ? nrm : NULL, .indices = ni ? idx : NULL,
                        .vertex_count = nv, .index_count = ni,
                        .material = render_u8(&rd) % (uint32_t)nmat};
        if (!ni) m.vertex_count = nv - nv % 3; /* no indices: vertices in threes */
        if (render_u8(&rd) & 1) render_vec(&rd, false, m.transform, 16);
        if (illum_scene_add_mesh(s, &m) != ILLUM_OK) FUZZ_FAIL("add_mesh failed");
    }

    illum_renderer *r[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        d.threads = 1 + k;
        if (illum_renderer_create(&d, &r[k]) != ILLUM_OK) FUZZ_FAIL("renderer_create failed");
        illum_result res = illum_render(r[k], s);
        if (res != ILLUM_OK) FUZZ_FAIL("render failed: %s", illum_result_str(res));
        /* Every light and material value is finite, so no NaN and no
         * −inf anywhere (SHADING.md §8: a term whose exact value is 0 adds
         * exactly 0 even when another of its factors overflowed). */
        fuzz_check_frame(r[k], false);
    }
    illum_image a, b;
    illum_renderer_image(r[0], &a);
    illum_renderer_image(r[1], &b);
    size_t n = (size_t)a.width * (size_t)a.height;
    if (memcmp(a.rgba, b.rgba, 4 * n * sizeof(float)) != 0) FUZZ_FAIL("1 and 2 threads: colours differ");
    if (a.depth && memcmp(a.depth, b.depth, n * sizeof(float)) != 0) FUZZ_FAIL("1 and 2 threads: Z differs");
    illum_renderer_destroy(r[0]);
    illum_renderer_destroy(r[1]);
    illum_scene_destroy(s);
    return 0;
}
