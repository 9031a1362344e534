/*
 * render — one frame, stage by stage:
 *
 *   scene → xform (per mesh: view, clip, normals; Gouraud: vertex lighting)
 *         → clip + setup (records; flat: face lighting)
 *         → raster (visibility buffer: depth + record id)
 *         → shade (interpolation; Phong: pixel lighting) → fb
 *
 * The renderer owns every buffer of the frame; they grow between frames
 * and are reused.
 */
#include "render.h"
#include "fb.h"
#include "light_queue.h"
#include "raster.h"
#include "scene.h"
#include "setup.h"
#include "shade.h"
#include "xform.h"

#include <string.h>
#include <time.h>

struct illum_renderer {
    illum_renderer_desc desc;
    fb fb;
    tri_list tris;
    xform_verts verts;
    light_src *lights;
    light_src_d *lights_d;
    size_t light_cap;
    light_queue *queue;
    light_kernel kernel;
    illum_stats stats;
};

void illum_renderer_desc_defaults(illum_renderer_desc *d) {
    if (!d->width) d->width = 1920;
    if (!d->height) d->height = 1080;
    if (!d->shading) d->shading = ILLUM_SHADING_PHONG;
    if (!d->specular) d->specular = ILLUM_SPECULAR_PHONG;
    if (!d->precision) d->precision = ILLUM_PRECISION_HALF;
}

#define MAX_SIZE 16384

illum_result illum_renderer_create(const illum_renderer_desc *desc, illum_renderer **out) {
    *out = NULL;
    illum_renderer_desc d = desc ? *desc : (illum_renderer_desc){0};
    illum_renderer_desc_defaults(&d);
    if (d.width < 1 || d.height < 1 || d.width > MAX_SIZE || d.height > MAX_SIZE ||
        (unsigned)d.shading >= ILLUM_SHADING_COUNT || (unsigned)d.specular >= ILLUM_SPECULAR_COUNT ||
        (unsigned)d.precision >= ILLUM_PRECISION_COUNT || (unsigned)d.isa >= ILLUM_ISA_COUNT) {
        illum_log(&d.logger, ILLUM_LOG_ERROR,
                  "renderer: size %d x %d out of 1 … %d, or an unknown mode, specular model, "
                  "precision or ISA", d.width, d.height, MAX_SIZE);
        return ILLUM_INVALID_ARGUMENT;
    }
    illum_renderer *r = illum_alloc(&d.allocator, sizeof *r);
    if (!r) return ILLUM_OUT_OF_MEMORY;
    memset(r, 0, sizeof *r);
    r->desc = d;
    r->queue = illum_alloc(&d.allocator, sizeof *r->queue);
    if (!r->queue || fb_init(&r->fb, d.width, d.height, d.depth, &d.allocator) != ILLUM_OK) {
        illum_renderer_destroy(r);
        return ILLUM_OUT_OF_MEMORY;
    }
    fb_clear_rows(&r->fb, 0, d.height);
    *out = r;
    return ILLUM_OK;
}

static void free_verts(illum_renderer *r) {
    const illum_allocator *a = &r->desc.allocator;
    xform_verts *v = &r->verts;
    float **planes[] = {&v->vx, &v->vy, &v->vz, &v->nx, &v->ny, &v->nz,
                        &v->cx, &v->cy, &v->cz, &v->cw, &v->col[0], &v->col[1]};
    for (size_t i = 0; i < sizeof planes / sizeof *planes; i++) illum_free(a, *planes[i]);
    illum_free(a, v->normal_ok);
    memset(v, 0, sizeof *v);
}

void illum_renderer_destroy(illum_renderer *r) {
    if (!r) return;
    const illum_allocator a = r->desc.allocator;
    fb_free(&r->fb, &a);
    free_verts(r);
    illum_free(&a, r->tris.tris);
    illum_free(&a, r->tris.shades);
    illum_free(&a, r->lights);
    illum_free(&a, r->lights_d);
    illum_free(&a, r->queue);
    illum_free(&a, r);
}

/* Room for n vertices in every plane (contents not kept). */
static bool reserve_verts(illum_renderer *r, size_t n) {
    xform_verts *v = &r->verts;
    if (n <= v->cap) return true;
    free_verts(r);
    const illum_allocator *a = &r->desc.allocator;
    float **planes[] = {&v->vx, &v->vy, &v->vz, &v->nx, &v->ny, &v->nz, &v->cx, &v->cy, &v->cz, &v->cw};
    bool ok = true;
    for (size_t i = 0; i < sizeof planes / sizeof *planes; i++)
        ok = (*planes[i] = illum_alloc(a, n * sizeof(float))) && ok;
    for (int k = 0; k < 2; k++) ok = (v->col[k] = illum_alloc(a, 3 * n * sizeof(float))) && ok;
    ok = (v->normal_ok = illum_alloc(a, n)) && ok;
    if (!ok) {
        free_verts(r);
        return false;
    }
    v->cap = n;
    return true;
}

static bool reserve_lights(illum_renderer *r, size_t n) {
    if (n <= r->light_cap) return true;
    const illum_allocator *a = &r->desc.allocator;
    illum_free(a, r->lights);
    illum_free(a, r->lights_d);
    r->lights = illum_alloc(a, n * sizeof *r->lights);
    r->lights_d = illum_alloc(a, n * sizeof *r->lights_d);
    r->light_cap = r->lights && r->lights_d ? n : 0;
    return r->light_cap != 0;
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* Gouraud: every vertex with a usable normal lit once (twice for a
 * double-sided material: with the normal flipped for its back faces). */
static void light_vertices(illum_renderer *r, const scene_mesh *m, const illum_material *mat) {
    xform_verts *v = &r->verts;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        if (!v->normal_ok[i]) continue;
        float n[3] = {v->nx[i], v->ny[i], v->nz[i]}, p[3] = {v->vx[i], v->vy[i], v->vz[i]};
        light_queue_push(r->queue, n, p, mat, &v->col[0][3 * i]);
        if (mat->double_sided) {
            float nb[3] = {-n[0], -n[1], -n[2]};
            light_queue_push(r->queue, nb, p, mat, &v->col[1][3 * i]);
        }
    }
    light_queue_flush(r->queue);
}

illum_result illum_render(illum_renderer *r, const illum_scene *scene) {
    if (!r || !scene) return ILLUM_INVALID_ARGUMENT;
    const illum_renderer_desc *d = &r->desc;
    double t0 = now_ms();
    memset(&r->stats, 0, sizeof r->stats);
    r->tris.count = 0;
    fb_clear_rows(&r->fb, 0, d->height);

    illum_camera cam;
    scene_camera(scene, (double)d->width / d->height, &cam);
    xform_view view;
    xform_view_init(&cam, (double)d->width / d->height, &view);
    if (!reserve_lights(r, light_env_count(scene))) return ILLUM_OUT_OF_MEMORY;
    light_env env;
    light_env_build(scene, view.view, d->specular == ILLUM_SPECULAR_BLINN, view.ortho, r->lights,
                    r->lights_d, &env);
    light_kernel_select(d->isa, d->precision, &env, &r->kernel);
    light_queue_init(r->queue, &env, r->kernel.fn, d->reference);

    setup_ctx sc = {.width = d->width, .height = d->height, .shading = d->shading,
                    .materials = scene->materials, .queue = r->queue,
                    .alloc = &d->allocator, .out = &r->tris};
    setup_guard_band(d->width, d->height, &sc.gx, &sc.gy);
    double t_xform = 0.0, t_setup = 0.0;
    illum_result res = ILLUM_OK;
    for (size_t i = 0; i < scene->mesh_count && res == ILLUM_OK; i++) {
        const scene_mesh *m = &scene->meshes[i];
        r->stats.triangles += m->triangle_count;
        if (m->triangle_count == 0) continue;
        double ta = now_ms();
        if (!reserve_verts(r, m->vertex_count)) {
            res = ILLUM_OUT_OF_MEMORY;
            break;
        }
        xform_mesh xm;
        xform_mesh_init(&view, m, &xm);
        xform_vertices(&view, &xm, m, &r->verts);
        if (d->shading == ILLUM_SHADING_GOURAUD) {
            uint64_t before = r->queue->evaluated;
            light_vertices(r, m, &scene->materials[m->material]);
            r->stats.vertices_lit += r->queue->evaluated - before;
        }
        double tb = now_ms();
        uint64_t before = r->queue->evaluated;
        res = setup_mesh(&sc, m, &xm, &r->verts);
        light_queue_flush(r->queue);
        uint64_t lit = r->queue->evaluated - before;
        if (d->shading == ILLUM_SHADING_FLAT) r->stats.triangles_lit += lit;
        else r->stats.vertices_lit += lit;
        t_xform += tb - ta;
        t_setup += now_ms() - tb;
    }
    if (sc.nonfinite)
        illum_log(&d->logger, ILLUM_LOG_WARNING,
                  "%llu triangles dropped: non-finite positions", (unsigned long long)sc.nonfinite);
    if (res != ILLUM_OK) {
        illum_log(&d->logger, ILLUM_LOG_ERROR, "render: out of memory for %zu triangle records",
                  r->tris.count);
        r->tris.count = 0;
        fb_clear_rows(&r->fb, 0, d->height);
        return res;
    }

    double t1 = now_ms();
    r->stats.fragments = raster_band(&r->tris, 0, d->height, &r->fb);
    double t2 = now_ms();
    shade_ctx shc = {.shading = d->shading, .reference = d->reference,
                     .materials = scene->materials, .tris = &r->tris,
                     .queue = d->shading == ILLUM_SHADING_PHONG && !d->reference ? r->queue : NULL,
                     .env = &env};
    shade_stats ss = {0};
    shade_rows(&shc, &r->fb, 0, d->height, &ss);
    double t3 = now_ms();

    r->stats.triangles_front = sc.front;
    r->stats.pixels_covered = ss.covered;
    r->stats.pixels_shaded = ss.shaded;
    r->stats.transform_ms = t_xform;
    r->stats.setup_ms = t_setup;
    r->stats.raster_ms = t2 - t1;
    r->stats.shade_ms = t3 - t2;
    r->stats.total_ms = t3 - t0;
    r->stats.isa = d->reference ? ILLUM_ISA_SCALAR : r->kernel.isa;
    r->stats.kernel = d->reference ? "reference (double)" : r->kernel.variant;
    return ILLUM_OK;
}

void illum_renderer_image(const illum_renderer *r, illum_image *image) {
    *image = (illum_image){.width = r->desc.width, .height = r->desc.height,
                           .rgba = r->fb.rgba, .depth = r->fb.z};
}

void illum_renderer_stats(const illum_renderer *r, illum_stats *stats) {
    *stats = r->stats;
}

const uint32_t *render_ids(const illum_renderer *r) {
    return r->fb.id;
}

const tri_list *render_tris(const illum_renderer *r) {
    return &r->tris;
}
