/*
 * light — the frame's light environment: the scene's world-space lights
 * (or the default light of SHADING.md §5) carried into view space, in
 * float for the kernels and in double for the reference path.
 */
#include "light.h"
#include "detmath.h"
#include "scene.h"

#include <float.h>
#include <math.h>

size_t light_env_count(const illum_scene *scene) {
    return scene->light_count ? scene->light_count : 1;
}

static void normalize3(double v[3]) {
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 0.0)
        for (int c = 0; c < 3; c++) v[c] /= len;
}

/* view · (v, w) for a column-major 4 × 4 matrix, xyz only. */
static void xform_point(const double m[16], const float v[3], double w, double out[3]) {
    for (int r = 0; r < 3; r++)
        out[r] = m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2] + m[12 + r] * w;
}

static void to_view(const illum_light *in, const double view[16], light_src_d *out) {
    out->type = in->type == ILLUM_LIGHT_DEFAULT ? ILLUM_LIGHT_DIRECTIONAL : (int)in->type;
    for (int c = 0; c < 3; c++) out->rgb[c] = (double)in->color[c] * in->intensity;
    xform_point(view, in->position, 1.0, out->pos);
    xform_point(view, in->direction, 0.0, out->dir);
    normalize3(out->dir);
    if (out->type == ILLUM_LIGHT_DIRECTIONAL)
        for (int c = 0; c < 3; c++) out->dir[c] = -out->dir[c];
    out->inv_range = in->range > 0.0f ? 1.0 / in->range : 0.0;
    /* detmath, not libm: the same cone on every machine (SHADING.md §8) */
    double cos_inner = detmath_cos(in->inner_cone), cos_outer = detmath_cos(in->outer_cone);
    out->cos_outer = cos_outer;
    out->inv_cone = 1.0 / fmax(cos_inner - cos_outer, 1e-3);
}

static void to_float(const light_src_d *in, light_src *out) {
    out->type = in->type;
    for (int c = 0; c < 3; c++) {
        out->pos[c] = (float)in->pos[c];
        out->dir[c] = (float)in->dir[c];
        /* colour × intensity beyond float: the largest float, not +inf,
         * which would make inf · 0 = NaN wherever the light adds nothing
         * (its cone, window or N·L is 0); what it does add still overflows
         * the half output, and float32 to within a factor of its scale. */
        out->rgb[c] = (float)fmin(fmax(in->rgb[c], -FLT_MAX), FLT_MAX);
    }
    out->inv_range = (float)in->inv_range;
    out->cos_outer = (float)in->cos_outer;
    out->inv_cone = (float)in->inv_cone;
}

void light_env_build(const illum_scene *scene, const double view[16], bool blinn, bool ortho,
                     light_src *lights, light_src_d *lights_d, light_env *env) {
    size_t count = light_env_count(scene);
    if (scene->light_count == 0) {
        /* SHADING.md §5: colour 1, intensity 1, from view-space (−0.3, 0.5, 1). */
        light_src_d *l = &lights_d[0];
        *l = (light_src_d){.type = ILLUM_LIGHT_DIRECTIONAL, .rgb = {1.0, 1.0, 1.0},
                           .dir = {-0.3, 0.5, 1.0}};
        normalize3(l->dir);
    } else {
        for (size_t i = 0; i < count; i++) to_view(&scene->lights[i], view, &lights_d[i]);
    }
    for (size_t i = 0; i < count; i++) to_float(&lights_d[i], &lights[i]);
    *env = (light_env){.blinn = blinn, .ortho = ortho, .count = (int)count,
                       .lights = lights, .lights_d = lights_d};
    for (int c = 0; c < 3; c++) {
        env->ambient[c] = scene->ambient[c];
        env->ambient_d[c] = scene->ambient[c];
    }
}
