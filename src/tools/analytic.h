/*
 * analytic — the exact image of a scene made of spheres (issue 6): every
 * pixel centre ray-cast in double against the true spheres, the model
 * evaluated there by the double reference (light_ref) with the exact
 * position and the exact normal (P − c) / r. It is the image every
 * tessellation of the spheres approximates; `illum render --analytic`,
 * `illum modes` and bench-error compare against it.
 *
 * in:  an illum_scene whose every mesh is a tessellated sphere (the board
 *      spheres-S, built in or loaded from `illum gen` / the peers' glTF),
 *      the image size and specular model
 * out: an owned illum_image (illum_image_release): RGBA float, A = 1 where
 *      a sphere is hit, 0 elsewhere (colour 0); Z = positive view-space
 *      depth of the hit (+inf elsewhere) when asked.
 *
 * The spheres are recovered from the meshes, not from a name, so the same
 * code serves the built-in board and any file of it: a mesh is a sphere
 * when all its world-space vertices lie on one sphere and its normals
 * point along (p − c) (tolerances below). Centre and radius are fitted
 * from the positions and normals (rounded to float32 once by the
 * generator): for spheres-S the fit is within 1e-7 of BENCH.md's values
 * (test_analytic checks it).
 *
 * Rules shared with the rasteriser (SHADING.md §5, §6): the same camera
 * (scene_camera) and projection, pixel centres at (x + 0.5, y + 0.5), the
 * visible surface the one nearest to the eye between the near and the far
 * plane; a single-sided material shows only the outside of its sphere, a
 * double-sided one also the inside, with the normal flipped.
 */
#ifndef ILLUM_ANALYTIC_H
#define ILLUM_ANALYTIC_H

#include "common.h"

typedef struct analytic_sphere {
    double centre[3]; /* world space */
    double radius;
    uint32_t material;
} analytic_sphere;

/* A mesh is a sphere when every vertex is within ANALYTIC_TOL · r of the
 * fitted sphere and its unit normal within ANALYTIC_TOL (1 − cos) of the
 * radial direction. */
#define ANALYTIC_TOL 1e-5

/* The spheres of scene, one per mesh in mesh order (*out owned by the
 * caller, free()). ILLUM_UNSUPPORTED (logged, naming the first mesh that
 * is not a sphere, or the scene without meshes), ILLUM_OUT_OF_MEMORY. */
illum_result analytic_find_spheres(const illum_scene *scene, const illum_logger *logger,
                                   analytic_sphere **out, size_t *count);

typedef struct analytic_desc {
    int width, height;       /* 0 → 1920 × 1080 */
    illum_specular specular;
    bool depth;
    illum_logger logger;
} analytic_desc;

/* The analytic image of scene. ILLUM_INVALID_ARGUMENT (size), and the
 * results of analytic_find_spheres. */
illum_result analytic_render(const illum_scene *scene, const analytic_desc *desc,
                             illum_image *out);

#endif
