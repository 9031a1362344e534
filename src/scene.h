/*
 * scene — what a frame draws: meshes (each with its own model → world
 * transform and material), materials, world-space lights, an optional
 * camera and the ambient intensity. Built by the C API (scene.c), the
 * generators (scene_gen.c) and the glTF importer (scene_gltf.cpp).
 *
 * Invariants: every mesh's indices are < its vertex_count, its material
 * index < material_count; triangle_count = index_count / 3. Arrays are
 * owned by the scene. Nothing here changes while a frame renders.
 */
#ifndef ILLUM_SCENE_H
#define ILLUM_SCENE_H

#include "common.h"
#include "texture.h"

typedef struct scene_mesh {
    float *positions;   /* 3 per vertex, model space */
    float *normals;     /* 3 per vertex, or NULL */
    float *colors;      /* 3 per vertex (COLOR_0), or NULL */
    float *texcoords[2]; /* 2 per vertex (TEXCOORD_0, _1), or NULL */
    float *tangents;    /* 4 per vertex (TANGENT), or NULL */
    uint32_t *indices;  /* 3 per triangle */
    uint32_t vertex_count;
    uint32_t triangle_count;
    uint32_t material;
    float transform[16]; /* model → world, column-major */
    float centre[3];     /* model-space bounding sphere (frustum culling) */
    float radius;
} scene_mesh;

struct illum_scene {
    illum_logger logger;
    scene_mesh *meshes;
    size_t mesh_count, mesh_cap;
    illum_material *materials;
    size_t material_count, material_cap;
    illum_light *lights;
    size_t light_count, light_cap;
    scene_texture *textures; /* SHADING.md §10, in the stored format (texture.h) */
    size_t texture_count, texture_cap;
    bool has_camera;
    illum_camera camera;
    float ambient[3];
    /* Which scene and which state of its meshes: a renderer keeps the
     * bounds (scene_bounds walks every drawn vertex) until either changes. */
    unsigned id, version;
};

/* Does any mesh carry vertex colours? */
bool scene_has_colors(const illum_scene *scene);

/* Does any material name a texture (texture.h)? Records then carry
 * attr_tex (setup.h). */
bool scene_has_textures(const illum_scene *scene);

/* The world-space bounding sphere of every drawn vertex (SHADING.md §5):
 * centre of the bounding box, radius the largest distance to a vertex;
 * the origin and radius 1 when nothing is drawn or the radius is 0. */
void scene_bounds(const illum_scene *scene, double centre[3], double *radius);

/* The camera of a frame of the given aspect (SHADING.md §5: the scene's,
 * or the default one aimed at the bounding sphere centre, radius). */
void scene_camera_at(const illum_scene *scene, double aspect, const double centre[3], double radius,
                     illum_camera *camera);

/* The camera a frame uses: the scene's, or the default of SHADING.md §5
 * for an image of the given aspect (width / height). */
void scene_camera(const illum_scene *scene, double aspect, illum_camera *cam);

#endif
