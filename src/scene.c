/*
 * scene — the C API that builds a scene, and what a frame asks of it: the
 * bounding sphere and the camera (the scene's or the default of §5).
 *
 * In: the caller's arrays (copied). Out: an illum_scene (scene.h).
 */
#include "scene.h"
#include "detmath.h"

#include <assert.h>
#include <cglm/cglm.h>
#include <inttypes.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

illum_result illum_scene_create(const illum_scene_desc *desc, illum_scene **out) {
    assert(out);
    *out = NULL;
    illum_scene *s = calloc(1, sizeof *s);
    if (!s) return ILLUM_OUT_OF_MEMORY;
    if (desc) s->logger = desc->logger;
    for (int c = 0; c < 3; c++) s->ambient[c] = 0.05f;
    static atomic_uint next_id = 1;
    s->id = atomic_fetch_add(&next_id, 1);
    *out = s;
    return ILLUM_OK;
}

void illum_scene_destroy(illum_scene *s) {
    if (!s) return;
    for (size_t i = 0; i < s->mesh_count; i++) {
        free(s->meshes[i].positions);
        free(s->meshes[i].normals);
        free(s->meshes[i].colors);
        free(s->meshes[i].texcoords[0]);
        free(s->meshes[i].texcoords[1]);
        free(s->meshes[i].tangents);
        free(s->meshes[i].indices);
    }
    for (size_t i = 0; ILLUM_WITH_TEXTURES && i < s->texture_count; i++) tex_free(&s->textures[i]);
    free(s->textures);
    free(s->meshes);
    free(s->materials);
    free(s->lights);
    free(s);
}

/* Makes room for one more element of a scene array. */
static bool reserve(void **ptr, size_t *cap, size_t count, size_t elem) {
    if (count < *cap) return true;
    size_t n = *cap ? *cap * 2 : 16;
    void *p = realloc(*ptr, n * elem);
    if (!p) return false;
    *ptr = p;
    *cap = n;
    return true;
}

illum_result illum_scene_add_texture(illum_scene *s, const illum_texture *t, uint32_t *index) {
    assert(s && t);
    if (!ILLUM_WITH_TEXTURES) {
        illum_log(&s->logger, ILLUM_LOG_ERROR, "texture: not in this build (ILLUM_NO_TEXTURES)");
        return ILLUM_UNSUPPORTED;
    }
    if (s->texture_count >= UINT32_MAX - 1) return ILLUM_TOO_LARGE;
    if (!reserve((void **)&s->textures, &s->texture_cap, s->texture_count, sizeof *s->textures))
        return ILLUM_OUT_OF_MEMORY;
    const char *why = "";
    illum_result r = tex_create(&s->textures[s->texture_count], t, &why);
    if (r == ILLUM_INVALID_ARGUMENT) illum_log(&s->logger, ILLUM_LOG_ERROR, "texture: %s", why);
    if (r != ILLUM_OK) return r;
    if (index) *index = (uint32_t)s->texture_count;
    s->texture_count++;
    return ILLUM_OK;
}

illum_result illum_scene_add_material(illum_scene *s, const illum_material *m, uint32_t *index) {
    assert(s && m);
    if (s->material_count >= UINT32_MAX) return ILLUM_TOO_LARGE;
    const illum_texture_ref *refs[] = {&m->base_color_texture, &m->metallic_roughness_texture,
                                       &m->occlusion_texture, &m->emissive_texture, &m->normal_texture};
    for (int k = 0; k < 5; k++)
        if (refs[k]->texture > s->texture_count || refs[k]->texcoord > 1) {
            illum_log(&s->logger, ILLUM_LOG_ERROR,
                      "material: texture %" PRIu32 " not added (%zu textures) or texcoord %" PRIu32
                      " not 0 or 1",
                      refs[k]->texture, s->texture_count, refs[k]->texcoord);
            return ILLUM_INVALID_ARGUMENT;
        }
    if (!reserve((void **)&s->materials, &s->material_cap, s->material_count, sizeof *m))
        return ILLUM_OUT_OF_MEMORY;
    s->materials[s->material_count] = *m;
    if (index) *index = (uint32_t)s->material_count;
    s->material_count++;
    return ILLUM_OK;
}

static bool all_zero(const float *v, int n) {
    for (int i = 0; i < n; i++)
        if (v[i] != 0.0f) return false;
    return true;
}

/* Not cglm's glm_mat4_identity: it needs 16-byte alignment, these floats
 * live in plain structs. */
static void identity(float m[16]) {
    for (int i = 0; i < 16; i++) m[i] = i % 5 == 0 ? 1.0f : 0.0f;
}

/* Centre of the box of the finite vertices, radius to the farthest one. */
static void bounding_sphere(scene_mesh *m) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const float *p = &m->positions[3 * v];
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) continue;
        for (int c = 0; c < 3; c++) lo[c] = fmin(lo[c], p[c]), hi[c] = fmax(hi[c], p[c]);
    }
    double c[3] = {0, 0, 0}, r2 = 0.0;
    if (lo[0] <= hi[0])
        for (int k = 0; k < 3; k++) c[k] = 0.5 * (lo[k] + hi[k]);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const float *p = &m->positions[3 * v];
        double d2 = 0.0;
        for (int k = 0; k < 3; k++) d2 += (p[k] - c[k]) * (p[k] - c[k]);
        if (isfinite(d2)) r2 = fmax(r2, d2);
    }
    for (int k = 0; k < 3; k++) m->centre[k] = (float)c[k];
    m->radius = (float)(sqrt(r2) * (1.0 + 1e-6));
}

static void *copy(const void *src, size_t bytes) {
    void *p = malloc(bytes ? bytes : 1);
    if (p && bytes) memcpy(p, src, bytes);
    return p;
}

illum_result illum_scene_add_mesh(illum_scene *s, const illum_mesh *m) {
    assert(s && m);
    if (!m->positions && m->vertex_count) {
        illum_log(&s->logger, ILLUM_LOG_ERROR, "mesh: positions is NULL with %" PRIu32 " vertices",
                  m->vertex_count);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (m->material >= s->material_count) {
        illum_log(&s->logger, ILLUM_LOG_ERROR,
                  "mesh: material %" PRIu32 " not added (%zu materials)", m->material,
                  s->material_count);
        return ILLUM_INVALID_ARGUMENT;
    }
    size_t index_count = m->indices ? m->index_count : m->vertex_count;
    if (index_count % 3) {
        illum_log(&s->logger, ILLUM_LOG_ERROR, "mesh: %zu indices, not a multiple of 3",
                  index_count);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (m->indices)
        for (size_t i = 0; i < index_count; i++)
            if (m->indices[i] >= m->vertex_count) {
                illum_log(&s->logger, ILLUM_LOG_ERROR,
                          "mesh: index %" PRIu32 " beyond %" PRIu32 " vertices", m->indices[i],
                          m->vertex_count);
                return ILLUM_INVALID_ARGUMENT;
            }
    if (!reserve((void **)&s->meshes, &s->mesh_cap, s->mesh_count, sizeof *s->meshes))
        return ILLUM_OUT_OF_MEMORY;
    scene_mesh mesh = {.vertex_count = m->vertex_count,
                       .triangle_count = (uint32_t)(index_count / 3),
                       .material = m->material};
    size_t vbytes = (size_t)m->vertex_count * 3 * sizeof(float);
    mesh.positions = copy(m->positions, vbytes);
    mesh.normals = m->normals ? copy(m->normals, vbytes) : NULL;
    mesh.colors = m->colors ? copy(m->colors, vbytes) : NULL;
    /* (what only textured materials read: not kept without textures) */
    for (int k = 0; k < 2 && ILLUM_WITH_TEXTURES; k++)
        mesh.texcoords[k] = m->texcoords[k] ? copy(m->texcoords[k], vbytes / 3 * 2) : NULL;
    if (ILLUM_WITH_TEXTURES) mesh.tangents = m->tangents ? copy(m->tangents, vbytes / 3 * 4) : NULL;
    mesh.indices = malloc(index_count * sizeof(uint32_t) + 1);
    if (!mesh.positions || (m->normals && !mesh.normals) || (m->colors && !mesh.colors) ||
        (ILLUM_WITH_TEXTURES && ((m->texcoords[0] && !mesh.texcoords[0]) ||
                                 (m->texcoords[1] && !mesh.texcoords[1]) ||
                                 (m->tangents && !mesh.tangents))) ||
        !mesh.indices) {
        free(mesh.positions);
        free(mesh.normals);
        free(mesh.colors);
        free(mesh.texcoords[0]);
        free(mesh.texcoords[1]);
        free(mesh.tangents);
        free(mesh.indices);
        return ILLUM_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < index_count; i++)
        mesh.indices[i] = m->indices ? m->indices[i] : (uint32_t)i;
    bounding_sphere(&mesh);
    if (all_zero(m->transform, 16)) identity(mesh.transform);
    else memcpy(mesh.transform, m->transform, sizeof mesh.transform);
    s->meshes[s->mesh_count++] = mesh;
    s->version++;
    return ILLUM_OK;
}

illum_result illum_scene_add_light(illum_scene *s, const illum_light *l) {
    assert(s && l);
    if ((unsigned)l->type >= ILLUM_LIGHT_COUNT) {
        illum_log(&s->logger, ILLUM_LOG_ERROR, "light: type %d out of range", (int)l->type);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (!reserve((void **)&s->lights, &s->light_cap, s->light_count, sizeof *l))
        return ILLUM_OUT_OF_MEMORY;
    s->lights[s->light_count++] = *l;
    return ILLUM_OK;
}

illum_result illum_scene_set_camera(illum_scene *s, const illum_camera *c) {
    assert(s && c);
    if ((unsigned)c->projection >= ILLUM_PROJECTION_COUNT) {
        illum_log(&s->logger, ILLUM_LOG_ERROR, "camera: projection %d out of range",
                  (int)c->projection);
        return ILLUM_INVALID_ARGUMENT;
    }
    bool ortho = c->projection == ILLUM_PROJECTION_ORTHOGRAPHIC;
    bool ok = c->znear > 0.0f && isfinite(c->znear) &&
              (c->zfar == 0.0f ? !ortho : (c->zfar > c->znear && isfinite(c->zfar))) &&
              (ortho ? c->ymag > 0.0f && isfinite(c->ymag)
                     : c->yfov > 0.0f && c->yfov < (float)ILLUM_PI);
    for (int i = 0; i < 16; i++) ok = ok && isfinite(c->view[i]);
    if (!ok) {
        illum_log(&s->logger, ILLUM_LOG_ERROR,
                  "camera: needs 0 < znear < zfar (or zfar = 0, perspective only), "
                  "0 < yfov < pi or ymag > 0, and a finite view matrix");
        return ILLUM_INVALID_ARGUMENT;
    }
    s->camera = *c;
    s->has_camera = true;
    return ILLUM_OK;
}

void illum_scene_set_ambient(illum_scene *s, const float rgb[3]) {
    assert(s && rgb);
    for (int c = 0; c < 3; c++) s->ambient[c] = rgb[c];
}

bool scene_has_colors(const illum_scene *s) {
    for (size_t i = 0; i < s->mesh_count; i++)
        if (s->meshes[i].colors) return true;
    return false;
}

bool scene_has_textures(const illum_scene *s) {
    if (!ILLUM_WITH_TEXTURES) return false; /* no texture was added */
    for (size_t i = 0; i < s->material_count; i++)
        if (tex_material_textured(&s->materials[i])) return true;
    return false;
}

void illum_scene_get_info(const illum_scene *s, illum_scene_info *info) {
    assert(s && info);
    *info = (illum_scene_info){.meshes = (uint32_t)s->mesh_count,
                               .materials = (uint32_t)s->material_count,
                               .lights = (uint32_t)s->light_count,
                               .textures = (uint32_t)s->texture_count,
                               .has_camera = s->has_camera};
    for (size_t i = 0; i < s->mesh_count; i++) {
        info->vertices += s->meshes[i].vertex_count;
        info->triangles += s->meshes[i].triangle_count;
    }
    double c[3], r;
    scene_bounds(s, c, &r);
    for (int k = 0; k < 3; k++) info->centre[k] = (float)c[k];
    info->radius = (float)r;
}

void illum_scene_get_camera(const illum_scene *s, float aspect, illum_camera *camera) {
    assert(s && camera);
    scene_camera(s, aspect, camera);
}

void illum_scene_clear_camera(illum_scene *s) {
    assert(s);
    s->has_camera = false;
}

void illum_scene_clear_lights(illum_scene *s) {
    assert(s);
    s->light_count = 0;
}

illum_result illum_camera_look_at(const float eye[3], const float target[3], const float up[3],
                                  illum_camera *cam) {
    assert(eye && target && cam); /* up may be NULL */
    vec3 e = {eye[0], eye[1], eye[2]}, t = {target[0], target[1], target[2]};
    vec3 u = {0.0f, 1.0f, 0.0f};
    if (up) glm_vec3_copy((float *)up, u);
    vec3 f, side;
    glm_vec3_sub(t, e, f);
    glm_vec3_cross(f, u, side);
    if (glm_vec3_norm(f) == 0.0f || glm_vec3_norm(side) <= 1e-6f * glm_vec3_norm(f) * glm_vec3_norm(u))
        return ILLUM_INVALID_ARGUMENT;
    mat4 view;
    glm_lookat(e, t, u, view);
    memcpy(cam->view, view, sizeof cam->view);
    return ILLUM_OK;
}

void scene_bounds(const illum_scene *s, double centre[3], double *radius) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    bool any = false;
    /* Two passes over the world-space vertices: the box, then the radius. */
    for (int pass = 0; pass < 2; pass++) {
        double r2 = 0.0;
        for (size_t i = 0; i < s->mesh_count; i++) {
            const scene_mesh *m = &s->meshes[i];
            if (m->triangle_count == 0) continue;
            const float *t = m->transform;
            /* the drawn vertices: those the triangles use (repeats do no harm) */
            for (uint64_t k = 0; k < 3 * (uint64_t)m->triangle_count; k++) {
                const float *p = &m->positions[3 * m->indices[k]];
                double w[3];
                for (int r = 0; r < 3; r++)
                    w[r] = (double)t[r] * p[0] + (double)t[4 + r] * p[1] +
                           (double)t[8 + r] * p[2] + t[12 + r];
                if (!isfinite(w[0]) || !isfinite(w[1]) || !isfinite(w[2])) continue;
                if (pass == 0) {
                    any = true;
                    for (int c = 0; c < 3; c++) {
                        lo[c] = fmin(lo[c], w[c]);
                        hi[c] = fmax(hi[c], w[c]);
                    }
                } else {
                    double d2 = 0.0;
                    for (int c = 0; c < 3; c++) d2 += (w[c] - centre[c]) * (w[c] - centre[c]);
                    r2 = fmax(r2, d2);
                }
            }
        }
        if (pass == 0) {
            if (!any) break;
            for (int c = 0; c < 3; c++) centre[c] = 0.5 * (lo[c] + hi[c]);
        } else {
            *radius = sqrt(r2);
        }
    }
    if (!any || !(*radius > 0.0)) {
        centre[0] = centre[1] = centre[2] = 0.0;
        *radius = 1.0;
    }
}

void scene_camera(const illum_scene *s, double aspect, illum_camera *cam) {
    double centre[3] = {0, 0, 0}, rho = 1.0;
    if (!s->has_camera) scene_bounds(s, centre, &rho);
    scene_camera_at(s, aspect, centre, rho, cam);
}

void scene_camera_at(const illum_scene *s, double aspect, const double centre[3], double rho,
                     illum_camera *cam) {
    if (s->has_camera) {
        *cam = s->camera;
        return;
    }
    /* SHADING.md §5: 45° vertical, world axes, aimed at the bounding sphere. */
    double fov_y = 45.0 * ILLUM_PI / 180.0;
    /* δ = 1.1 ρ / sin(min(fov_y, fov_x) / 2), fov_x = 2 atan(tan(fov_y / 2) ·
     * aspect); sin(atan u) = u / √(1 + u²) and both are monotonic, so with
     * u = tan(fov_y / 2) · min(1, aspect) no libm function but detmath's
     * tan is left (the same camera on every machine, SHADING.md §8). */
    double u = detmath_tan(fov_y / 2.0) * fmin(1.0, aspect);
    double delta = 1.1 * rho / (u / sqrt(1.0 + u * u));
    *cam = (illum_camera){.projection = ILLUM_PROJECTION_PERSPECTIVE,
                          .yfov = (float)fov_y,
                          .znear = (float)fmax(delta - 1.5 * rho, 0.001 * delta),
                          .zfar = (float)(delta + 1.5 * rho)};
    identity(cam->view);
    /* view = translate(−eye), eye = centre + (0, 0, δ) */
    cam->view[12] = (float)-centre[0];
    cam->view[13] = (float)-centre[1];
    cam->view[14] = (float)-(centre[2] + delta);
}
