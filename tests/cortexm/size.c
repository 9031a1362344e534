/*
 * size — the smallest whole use of the embedded core, for make core-size
 * (issue 16): a scene built in C (a material, a mesh, a light, a camera),
 * one frame in the mode the caller picks, converted into an RGB565
 * framebuffer. What it links of libillum-core.a (-Os, --gc-sections) is the
 * figure an embedded program pays for the pipeline, the scalar kernel and
 * the RGB565 output; it is built, never run. What tests/cortexm/main.c
 * chooses per frame — the shading mode, the precision, the whole frame or
 * band by band (band_local) — it reads at run time (volatile), so that
 * link-time optimisation keeps every path those frames take.
 */
#include "illum/illum.h"

#include <stdint.h>

enum { W = 320, H = 240 };

static uint16_t fb[W * H];

/* band_local's bands into the framebuffer */
static void to_display(void *user, const illum_image *band, int y0, int y1) {
    *(bool *)user &= illum_image_convert(band, 0, y1 - y0, ILLUM_PIXEL_FORMAT_RGB565, NULL, false,
                                         fb + (size_t)y0 * W, 2 * W) == ILLUM_OK;
}

int main(void) {
    static const float pos[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
    static const float nrm[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    /* the settings, as a program would take them from its own */
    static volatile int mode = ILLUM_SHADING_PHONG, precision = ILLUM_PRECISION_HALF;
    static volatile bool band_local = false;
    bool bands_ok = true;
    illum_scene *s = NULL;
    illum_renderer *r = NULL;
    illum_material m = {.kd = {0.8f, 0.8f, 0.8f}, .ks = {0.3f, 0.3f, 0.3f}, .shininess = 32};
    uint32_t mi;
    illum_light l = {.type = ILLUM_LIGHT_POINT, .color = {1, 1, 1}, .intensity = 4,
                     .position = {1, 2, 3}};
    illum_camera cam = {.yfov = 0.9f, .znear = 0.1f, .zfar = 20.0f};
    illum_renderer_desc d = {.width = W, .height = H, .shading = (illum_shading)mode,
                             .precision = (illum_precision)precision, .isa = ILLUM_ISA_SCALAR,
                             .threads = 1, .band_local = band_local,
                             .band_fn = band_local ? to_display : NULL, .band_user = &bands_ok};
    illum_image img;
    int ok = illum_scene_create(NULL, &s) == ILLUM_OK &&
             illum_scene_add_material(s, &m, &mi) == ILLUM_OK &&
             illum_scene_add_mesh(s, &(illum_mesh){.positions = pos, .normals = nrm,
                                                   .vertex_count = 3, .material = mi}) == ILLUM_OK &&
             illum_scene_add_light(s, &l) == ILLUM_OK &&
             illum_camera_look_at((const float[3]){0, 0, 3}, (const float[3]){0, 0, 0}, NULL,
                                  &cam) == ILLUM_OK &&
             illum_scene_set_camera(s, &cam) == ILLUM_OK &&
             illum_renderer_create(&d, &r) == ILLUM_OK && illum_render(r, s) == ILLUM_OK;
    if (ok && !d.band_fn) {
        illum_renderer_image(r, &img);
        ok = illum_image_convert(&img, 0, H, ILLUM_PIXEL_FORMAT_RGB565, NULL, false, fb,
                                 2 * W) == ILLUM_OK;
    }
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
    return ok && bands_ok ? 0 : 1;
}
