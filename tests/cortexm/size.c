/*
 * size — the smallest whole use of the embedded core, for make core-size
 * (issue 16): a scene built in C (a material, a mesh, a light, a camera),
 * one frame in the mode the caller picks, converted into an RGB565
 * framebuffer. What it links of libillum-core.a (-Os, --gc-sections) is the
 * figure an embedded program pays for the pipeline, the scalar kernel and
 * the RGB565 output; it is built, never run.
 */
#include "illum/illum.h"

#include <stdint.h>

enum { W = 320, H = 240 };

int main(void) {
    static uint16_t fb[W * H];
    static const float pos[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
    static const float nrm[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    /* the mode, as a program would take it from its settings */
    static volatile int mode = ILLUM_SHADING_PHONG;
    illum_scene *s = NULL;
    illum_renderer *r = NULL;
    illum_material m = {.kd = {0.8f, 0.8f, 0.8f}, .ks = {0.3f, 0.3f, 0.3f}, .shininess = 32};
    uint32_t mi;
    illum_light l = {.type = ILLUM_LIGHT_POINT, .color = {1, 1, 1}, .intensity = 4,
                     .position = {1, 2, 3}};
    illum_camera cam = {.yfov = 0.9f, .znear = 0.1f, .zfar = 20.0f};
    illum_renderer_desc d = {.width = W, .height = H, .shading = (illum_shading)mode,
                             .isa = ILLUM_ISA_SCALAR, .threads = 1};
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
    if (ok) {
        illum_renderer_image(r, &img);
        ok = illum_image_convert(&img, 0, H, ILLUM_PIXEL_FORMAT_RGB565, NULL, false, fb,
                                 2 * W) == ILLUM_OK;
    }
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
    return ok ? 0 : 1;
}
