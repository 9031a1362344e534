/*
 * render — one frame, stage by stage, on the renderer's workers (README
 * "How a frame flows"):
 *
 *   reserve    the scene's buffers (render_plan.c), before anything is drawn
 *   lights     the camera, the view, the light environment, the kernel
 *   geometry   per mesh: cull the instance, then transform and set up its
 *              chunks (render_jobs.c; Gouraud lights the vertices records
 *              use), flushing raster and resolve whenever an arena fills
 *   flush      the last chunks: raster, resolve and lighting band by band,
 *              then each band finished: background, SSAA, the image or
 *              the band callback
 *              (band_local: geometry and flush once a band, the planes
 *              holding that band's rows)
 *   stats      the workers' counters summed
 */
#include "render_frame.h"

#include <assert.h>

_Static_assert(ILLUM_MAX_THREADS == POOL_MAX_WORKERS, "illum.h: the thread limit");
#include <string.h>

/* The meshes in draw order (count: into the frame's triangle and
 * instance counters — once a frame, also when band_local walks the scene
 * once a band; rows: NULL, or the view narrowed to the band's rows, which
 * culls the meshes that cannot touch it). */
static illum_result geometry(illum_renderer *r, bool count, const xform_view *rows) {
    const illum_scene *s = r->scene;
    for (size_t i = 0; i < s->mesh_count; i++) {
        const scene_mesh *m = &s->meshes[i];
        if (count) r->stats.triangles += m->triangle_count;
        if (m->triangle_count == 0) continue;
        xform_mesh xm;
        xform_mesh_init(&r->view, m, &xm);
        if (xform_sphere_outside(&r->view, xm.mv, m->centre, m->radius)) {
            if (count) r->stats.instances_culled++, r->stats.triangles_culled += m->triangle_count;
            continue;
        }
        if (rows && xform_sphere_outside(rows, xm.mv, m->centre, m->radius)) continue;
        illum_result res = render_small_mesh(&r->sz, m)
                               ? render_queue_chunk(r, (uint32_t)i, 0, m->triangle_count, true)
                               : render_queue_big(r, (uint32_t)i, &xm);
        if (res != ILLUM_OK) return res;
    }
    return render_setup_queued(r);
}

static void gather_stats(illum_renderer *r, double t_frame0, double t_work) {
    illum_stats *st = &r->stats;
    double xf = 0, su = 0, ra = 0, re = 0, fi = 0;
    for (int w = 0; w < r->nworkers; w++) {
        const worker *wk = &r->workers[w];
        st->triangles_front += wk->setup.front;
        st->triangles_outside += wk->setup.outside;
        st->triangles_back += wk->setup.back;
        st->triangles_empty += wk->setup.empty;
        st->triangles_nonfinite += wk->setup.nonfinite;
        st->triangles_clipped += wk->setup.clipped;
        st->fragments += wk->fragments;
        st->pixels_covered += wk->covered;
        st->pixels_shaded += wk->lit;
        st->vertices_lit += wk->vertices_lit;
        st->triangles_lit += wk->triangles_lit;
        st->kernel_batches += wk->queue->batches;
        st->batches_specular += wk->queue->batches_specular;
        st->batches_spot += wk->queue->batches_spot;
        st->batches_emissive += wk->queue->batches_emissive;
        st->bands_empty += wk->bands_empty;
        xf += wk->t_xform, su += wk->t_setup, ra += wk->t_raster, re += wk->t_resolve;
        fi += wk->t_finish;
        const double own = wk->t_xform + wk->t_setup + wk->t_raster + wk->t_resolve + wk->t_finish;
        st->thread_ms[w] = (illum_thread_ms){.transform = wk->t_xform, .setup = wk->t_setup,
                                             .raster = wk->t_raster, .resolve = wk->t_resolve,
                                             .shade = wk->t_finish,
                                             .idle = t_work > own ? t_work - own : 0.0};
    }
    /* Wall time of the stages, which run interleaved on the workers (setup
     * flushes whenever an arena fills; the last flush rasterises, resolves
     * and finishes band by band): the frame's wall time after the lights,
     * split by the workers' shares. */
    const double busy = xf + su + ra + re + fi, wall = t_work;
    st->transform_ms = busy > 0 ? wall * xf / busy : 0;
    st->setup_ms = busy > 0 ? wall * su / busy : 0;
    st->raster_ms = busy > 0 ? wall * ra / busy : 0;
    st->resolve_ms = busy > 0 ? wall * re / busy : 0;
    st->shade_ms = busy > 0 ? wall * fi / busy : 0;
    st->total_ms = now_ms() - t_frame0;
    st->bands = (uint64_t)r->nbands;
    st->threads = r->nworkers;
    st->isa = r->mode->reference ? ILLUM_ISA_SCALAR : r->kernel.isa;
    st->kernel = r->mode->reference ? "reference (double)" : r->kernel.variant;
}

/* A new frame of scene: the workers' counters and the records of the last
 * frame dropped. */
static void begin(illum_renderer *r, const illum_scene *scene) {
    for (int w = 0; w < r->nworkers; w++) {
        worker *wk = &r->workers[w];
        wk->setup = (setup_stats){0};
        wk->fragments = wk->covered = wk->bands_empty = 0;
        wk->lit = wk->vertices_lit = wk->triangles_lit = 0;
        wk->t_xform = wk->t_setup = wk->t_raster = wk->t_resolve = wk->t_finish = 0.0;
        wk->error = ILLUM_OK;
    }
    r->scene = scene;
    memset(r->band_drawn, 0, sizeof r->band_drawn);
}

/* A walk of the scene that draws bands [lo, hi): nothing queued yet. */
static void begin_pass(illum_renderer *r, int lo, int hi) {
    render_drop_records(r);
    r->chunk_count = r->job_first = 0;
    r->big_count = r->big_done = 0;
    r->big_vertices = 0;
    r->band_lo = lo, r->band_hi = hi;
}

/* geometry (xform, setup, flushes) and the last flush, once — or, with
 * band_local, once a band, the planes moved to its rows. */
static illum_result passes(illum_renderer *r) {
    if (!r->desc.band_local) {
        begin_pass(r, 0, r->nbands);
        illum_result res = geometry(r, true, NULL);
        if (res == ILLUM_OK) render_flush(r, true); /* the last chunks, and every band finished */
        return res;
    }
    for (int b = 0; b < r->nbands; b++) {
        begin_pass(r, b, b + 1);
        r->fb.y0 = b * r->band_rows;
        xform_view rows = r->view;
        xform_view_rows(&rows, r->fb.y0, r->fb.y0 + r->band_rows);
        illum_result res = geometry(r, b == 0, &rows);
        if (res != ILLUM_OK) return res;
        render_flush(r, true);
    }
    return ILLUM_OK;
}

/* The camera and the view, the lights in view space, the kernel variant
 * they need, and each worker's light queue. */
static void view_and_lights(illum_renderer *r) {
    const illum_renderer_desc *d = &r->desc;
    const illum_scene *s = r->scene;
    if (!s->has_camera && (r->bounds_id != s->id || r->bounds_version != s->version)) {
        /* the default camera's bounds walk every drawn vertex: once a scene state */
        scene_bounds(s, r->bounds_centre, &r->bounds_radius);
        r->bounds_id = s->id, r->bounds_version = s->version;
    }
    illum_camera cam;
    scene_camera_at(s, (double)d->width / d->height, r->bounds_centre, r->bounds_radius, &cam);
    xform_view_init(&cam, r->w, r->h, &r->view);
    light_env_build(r->scene, r->view.view, d->specular == ILLUM_SPECULAR_BLINN, r->view.ortho,
                    r->lights, r->lights_d, &r->env);
    light_kernel_select(d->isa, d->precision, &r->env, &r->kernel);
    xform_view_set_isa(&r->view, r->kernel.isa);
    r->view.skip_normals = r->mode->light_at == MODE_LIGHT_FACE; /* flat: face normals (§2) */
    for (int w = 0; w < r->nworkers; w++)
        light_queue_init(r->workers[w].queue, &r->env, r->kernel.fn, r->mode->reference);
}

static void warn_nonfinite(const illum_renderer *r) {
    uint64_t nonfinite = 0;
    for (int w = 0; w < r->nworkers; w++) nonfinite += r->workers[w].setup.nonfinite;
    if (nonfinite)
        illum_log(&r->desc.logger, ILLUM_LOG_WARNING, "%llu triangles dropped: non-finite positions",
                  (unsigned long long)nonfinite);
}

illum_result illum_render(illum_renderer *r, const illum_scene *scene) {
    assert(r);
    assert(scene);
    double t0 = now_ms();
    memset(&r->stats, 0, sizeof r->stats);
    illum_result res = illum_renderer_reserve(r, scene);       /* reserve */
    if (res != ILLUM_OK) {
        if (res == ILLUM_OUT_OF_MEMORY) render_clear_image(r); /* as illum.h promises */
        return res;
    }
    begin(r, scene);
    view_and_lights(r);                                        /* lights */
    double t1 = now_ms();
    res = passes(r);                                           /* geometry and flush */
    warn_nonfinite(r);
    if (res != ILLUM_OK) {
        illum_log(&r->desc.logger, ILLUM_LOG_ERROR, "render: %s", illum_result_str(res));
        render_clear_image(r);
        return res;
    }
    gather_stats(r, t0, now_ms() - t1);                        /* stats */
    return ILLUM_OK;
}

void illum_renderer_image(const illum_renderer *r, illum_image *image) {
    assert(r);
    assert(image);
    const bool bands = r->desc.band_fn != NULL; /* the bands went to the callback */
    *image = (illum_image){.width = r->desc.width, .height = r->desc.height,
                           .rgba = bands ? NULL : r->n > 1 ? r->out_rgba : r->fb.rgba,
                           .depth = bands ? NULL : r->n > 1 ? r->out_z : r->fb.z};
}

void illum_renderer_stats(const illum_renderer *r, illum_stats *stats) {
    assert(r);
    assert(stats);
    *stats = r->stats;
}

/* ---- For tests (render.h) ----------------------------------------------- */

illum_result render_keep_ids(illum_renderer *r) {
#ifdef ILLUM_SMALL
    (void)r;
    return ILLUM_UNSUPPORTED; /* the small build keeps no ids (render_jobs.c) */
#else
    if (!r->ids)
        r->ids = illum_alloc(&r->desc.allocator,
                             sizeof(uint32_t) * (size_t)r->w * (size_t)r->h);
    return r->ids ? ILLUM_OK : ILLUM_OUT_OF_MEMORY;
#endif
}

void render_set_stream(illum_renderer *r, bool on) {
    r->stream = on && FB_STREAM;
}

void render_set_flush(illum_renderer *r, size_t records, size_t job_chunks) {
    r->flush_records = records;
    r->job_chunks = job_chunks;
}

const uint32_t *render_ids(const illum_renderer *r) {
    return r->ids;
}

/* The records of the last flush stay in the arenas until the next frame
 * (worker by worker, not in draw order). */
size_t render_record_count(const illum_renderer *r) {
    return render_pending_records(r);
}

const tri *render_record(const illum_renderer *r, size_t k) {
    for (int w = 0; w < r->nworkers; w++) {
        if (k < r->workers[w].arena.count) return &r->workers[w].arena.tris[k];
        k -= r->workers[w].arena.count;
    }
    return NULL;
}

const tri *render_record_by_id(const illum_renderer *r, uint32_t id) {
    return &r->workers[id >> RECORD_INDEX_BITS].arena.tris[id & RECORD_MAX];
}
