/*
 * render_plan — the memory plan, validation and defaults, and the
 * renderer's lifetime (see render_frame.h).
 *
 * illum_renderer_create allocates everything whose size follows from the
 * descriptor; illum_renderer_reserve what a scene adds (its largest mesh's
 * vertices, its lights). A reserved scene renders without allocating.
 */
#include "render_frame.h"

#include <math.h>
#include <string.h>

static int band_rows_of(int height, int n);

static sizes sizes_of(const illum_renderer_desc *d) {
    sizes z;
    z.arena = d->arena_records ? d->arena_records : ARENA_RECORDS;
    size_t tris = z.arena / (4 * SETUP_MAX_RECORDS_PER_TRIANGLE);
    z.chunk_tris = (uint32_t)(tris > CHUNK_TRIS ? CHUNK_TRIS : tris < 32 ? 32 : tris);
    z.chunk_records = (size_t)z.chunk_tris * SETUP_MAX_RECORDS_PER_TRIANGLE;
    int h = d->height * d->ssaa;
    z.band_rows = band_rows_of(h, d->ssaa);
    z.nbands = (h + z.band_rows - 1) / z.band_rows;
    z.bins = 2 * z.chunk_records * (size_t)z.nbands;
    z.small_verts = 2 * z.chunk_tris;
    return z;
}

void illum_renderer_desc_defaults(illum_renderer_desc *d) {
    if (!d->width) d->width = 1920;
    if (!d->height) d->height = 1080;
    if (!d->shading) d->shading = ILLUM_SHADING_PHONG;
    if (!d->specular) d->specular = ILLUM_SPECULAR_PHONG;
    if (!d->precision) d->precision = ILLUM_PRECISION_HALF;
    if (!d->threads) d->threads = pool_cpus();
    if (!d->ssaa) d->ssaa = 1;
}

/* ---- Sizes -------------------------------------------------------------- */

static bool desc_valid(const illum_renderer_desc *d) {
    return d->width >= 1 && d->height >= 1 && d->ssaa >= 1 && d->ssaa <= 8 &&
           (long)d->width * d->ssaa <= MAX_SIZE && (long)d->height * d->ssaa <= MAX_SIZE &&
           d->threads >= 1 && d->threads <= POOL_MAX_WORKERS &&
           (d->arena_records == 0 || (d->arena_records >= 1024 && d->arena_records <= RECORD_MAX)) &&
           (unsigned)d->shading < ILLUM_SHADING_COUNT && (unsigned)d->specular < ILLUM_SPECULAR_COUNT &&
           (unsigned)d->precision < ILLUM_PRECISION_COUNT && (unsigned)d->isa < ILLUM_ISA_COUNT;
}

static fb_layout layout_of(const illum_renderer_desc *d) {
    return (fb_layout){.g_planes = mode_of(d->shading, d->reference)->g_planes,
                       .rgba = d->band_fn == NULL, .z = d->depth};
}

/* Rows of a band of the sample grid: at least 16, few enough bands, and a
 * multiple of the SSAA factor n (a band makes whole pixel rows). */
static int band_rows_of(int height, int n) {
    int rows = (height + MAX_BANDS - 1) / MAX_BANDS;
    rows = rows < 16 ? 16 : rows;
    return (rows + n - 1) / n * n;
}

/* Bytes a transformed vertex (xform_verts planes for mode s). */
static size_t bytes_per_vertex(const mode_row *m) {
    return 8 * sizeof(float) + 2 * sizeof(int32_t) + 2 + (size_t)m->vertex_colour_planes * sizeof(float);
}

/* The largest vertex count of the meshes that are set up from the shared
 * vertex planes (the others fit a worker's own). */
static size_t shared_vertices(const sizes *z, const illum_scene *s) {
    size_t n = 0;
    for (size_t i = 0; s && i < s->mesh_count; i++)
        if (!render_small_mesh(z, &s->meshes[i]) && s->meshes[i].vertex_count > n) n = s->meshes[i].vertex_count;
    return n;
}

static void footprint(const illum_renderer_desc *d, int nworkers, const illum_scene *s,
                      illum_footprint *f) {
    fb_layout l = layout_of(d);
    const size_t n = (size_t)d->ssaa, W = (size_t)d->width, H = (size_t)d->height;
    if (n > 1) l.rgba = false; /* samples' colour only band by band */
    const sizes z = sizes_of(d);
    int rows = z.band_rows, nbands = z.nbands;
    bool band_buffers = d->band_fn || n > 1;
    *f = (illum_footprint){0};
    f->bytes_per_pixel = n * n * fb_bytes_per_pixel(&l) +
                         (n > 1 ? (d->band_fn ? 0 : 4 * sizeof(float)) + (d->depth ? sizeof(float) : 0) : 0);
    f->records = (size_t)nworkers * z.arena;
    const mode_row *mode = mode_of(d->shading, d->reference);
    bool tints = mode_tints(mode, s && scene_has_colors(s));
    if (tints) f->bytes_per_pixel += n * n * (size_t)mode->g_tint_planes * sizeof(float);
    f->bytes_per_record = sizeof(tri) + mode_attr_size(mode, tints) +
                          (z.bins * sizeof(uint32_t) + z.arena - 1) / z.arena;
    f->bytes_per_vertex = bytes_per_vertex(mode);
    f->vertices = shared_vertices(&z, s);
    f->fixed = sizeof(struct illum_renderer) + MAX_CHUNKS * sizeof(chunk) +
               (size_t)nworkers * (sizeof(worker) + sizeof(light_queue) +
                                   z.small_verts * f->bytes_per_vertex +
                                   MAX_CHUNKS * (size_t)(nbands + 1) * sizeof(uint32_t) +
                                   (band_buffers ? (size_t)rows * W * n * 4 * sizeof(float) : 0) +
                                   (d->band_fn && n > 1 ? (size_t)rows / n * W * 4 * sizeof(float) : 0)) +
               (s ? light_env_count(s) * (sizeof(light_src) + sizeof(light_src_d)) : 0);
    f->total = f->bytes_per_pixel * W * H + f->bytes_per_record * f->records +
               f->bytes_per_vertex * f->vertices + f->fixed;
}

illum_result illum_renderer_footprint(const illum_renderer_desc *desc, const illum_scene *scene,
                                      illum_footprint *out) {
    illum_renderer_desc d = desc ? *desc : (illum_renderer_desc){0};
    illum_renderer_desc_defaults(&d);
    if (!desc_valid(&d) || !out) return ILLUM_INVALID_ARGUMENT;
    footprint(&d, d.threads, scene, out);
    return ILLUM_OK;
}

/* ---- Lifetime ----------------------------------------------------------- */

static bool worker_init(illum_renderer *r, worker *wk) {
    const illum_allocator *a = &r->desc.allocator;
    size_t attr = mode_attr_size(r->mode, false);
    wk->queue = illum_alloc(a, sizeof(light_queue));
    wk->arena.tris = illum_alloc(a, r->sz.arena * sizeof(tri));
    wk->arena.attrs = illum_alloc(a, r->sz.arena * attr);
    wk->arena.cap = r->sz.arena;
    wk->bins.cap = r->sz.bins;
    wk->bins.index = illum_alloc(a, wk->bins.cap * sizeof(uint32_t));
    wk->offs = illum_alloc(a, MAX_CHUNKS * (size_t)(r->nbands + 1) * sizeof(uint32_t));
    bool band_buffers = r->desc.band_fn || r->n > 1, band_out = r->desc.band_fn && r->n > 1;
    if (band_buffers) wk->band_rgba = illum_alloc(a, (size_t)r->band_rows * r->w * 4 * sizeof(float));
    if (band_out)
        wk->band_out = illum_alloc(a, (size_t)(r->band_rows / r->n) * r->desc.width * 4 * sizeof(float));
    return wk->queue && wk->arena.tris && wk->arena.attrs && wk->bins.index && wk->offs &&
           (!band_buffers || wk->band_rgba) && (!band_out || wk->band_out) &&
           xform_verts_reserve(&wk->verts, r->sz.small_verts, r->mode->vertex_colour_planes > 0, a);
}

void render_clear_image(illum_renderer *r) {
    fb_clear_rows(&r->fb, 0, r->h);
    size_t pixels = (size_t)r->desc.width * (size_t)r->desc.height;
    if (r->out_rgba) memset(r->out_rgba, 0, pixels * 4 * sizeof(float));
    for (size_t i = 0; r->out_z && i < pixels; i++) r->out_z[i] = INFINITY;
}

illum_result illum_renderer_create(const illum_renderer_desc *desc, illum_renderer **out) {
    *out = NULL;
    illum_renderer_desc d = desc ? *desc : (illum_renderer_desc){0};
    illum_renderer_desc_defaults(&d);
    if (!desc_valid(&d)) {
        illum_log(&d.logger, ILLUM_LOG_ERROR,
                  "renderer: size %d x %d out of 1 … %d, threads %d out of 1 … %d, or an unknown "
                  "mode, specular model, precision or ISA",
                  d.width, d.height, MAX_SIZE, d.threads, POOL_MAX_WORKERS);
        return ILLUM_INVALID_ARGUMENT;
    }
    illum_footprint fp;
    footprint(&d, d.threads, NULL, &fp);
    if (d.memory_budget && fp.total > d.memory_budget) {
        illum_log(&d.logger, ILLUM_LOG_ERROR, "renderer: needs %zu bytes, the budget is %zu",
                  fp.total, d.memory_budget);
        return ILLUM_TOO_LARGE;
    }
    const illum_allocator *a = &d.allocator;
    illum_renderer *r = illum_alloc(a, sizeof *r);
    if (!r) return ILLUM_OUT_OF_MEMORY;
    memset(r, 0, sizeof *r);
    r->desc = d;
    r->mode = mode_of(d.shading, d.reference);
    r->n = d.ssaa, r->w = d.width * d.ssaa, r->h = d.height * d.ssaa;
    r->sz = sizes_of(&d);
    r->band_rows = r->sz.band_rows;
    r->nbands = r->sz.nbands;
    r->flush_records = r->sz.arena * (size_t)d.threads;
    r->job_chunks = JOB_CHUNKS;
    fb_layout l = layout_of(&d);
    if (r->n > 1) l.rgba = false;
    size_t pixels = (size_t)d.width * (size_t)d.height;
    bool ok = pool_create(d.threads, a, &r->pool) == ILLUM_OK &&
              fb_init(&r->fb, r->w, r->h, &l, a) == ILLUM_OK &&
              (r->chunks = illum_alloc(a, MAX_CHUNKS * sizeof(chunk))) != NULL;
    if (ok && r->n > 1 && !d.band_fn) ok = (r->out_rgba = illum_alloc(a, pixels * 4 * sizeof(float))) != NULL;
    if (ok && r->n > 1 && d.depth) ok = (r->out_z = illum_alloc(a, pixels * sizeof(float))) != NULL;
    if (ok) {
        r->nworkers = pool_workers(r->pool);
        ok = (r->workers = illum_alloc(a, sizeof(worker) * (size_t)r->nworkers)) != NULL;
    }
    if (ok) {
        memset(r->workers, 0, sizeof(worker) * (size_t)r->nworkers);
        for (int w = 0; w < r->nworkers; w++) ok = worker_init(r, &r->workers[w]) && ok;
    }
    if (!ok) {
        illum_renderer_destroy(r);
        return ILLUM_OUT_OF_MEMORY;
    }
    render_clear_image(r);
    *out = r;
    return ILLUM_OK;
}

void illum_renderer_destroy(illum_renderer *r) {
    if (!r) return;
    const illum_allocator a = r->desc.allocator;
    pool_destroy(r->pool, &a);
    for (int w = 0; r->workers && w < r->nworkers; w++) {
        worker *wk = &r->workers[w];
        illum_free(&a, wk->queue);
        xform_verts_free(&wk->verts, &a);
        tri_arena_free(&wk->arena, &a);
        illum_free(&a, wk->bins.index);
        illum_free(&a, wk->offs);
        illum_free(&a, wk->band_rgba);
        illum_free(&a, wk->band_out);
    }
    illum_free(&a, r->out_rgba);
    illum_free(&a, r->out_z);
    illum_free(&a, r->workers);
    xform_verts_free(&r->shared, &a);
    fb_free(&r->fb, &a);
    illum_free(&a, r->lights);
    illum_free(&a, r->lights_d);
    illum_free(&a, r->chunks);
    illum_free(&a, r->ids);
    illum_free(&a, r);
}

illum_result illum_renderer_reserve(illum_renderer *r, const illum_scene *scene) {
    if (!r || !scene) return ILLUM_INVALID_ARGUMENT;
    const illum_allocator *a = &r->desc.allocator;
    illum_footprint fp;
    footprint(&r->desc, r->nworkers, scene, &fp);
    if (r->desc.memory_budget && fp.total > r->desc.memory_budget) {
        illum_log(&r->desc.logger, ILLUM_LOG_ERROR,
                  "render: the scene needs %zu bytes (%zu vertices of its largest mesh), "
                  "the budget is %zu", fp.total, fp.vertices, r->desc.memory_budget);
        return ILLUM_TOO_LARGE;
    }
    if (!xform_verts_reserve(&r->shared, shared_vertices(&r->sz, scene), r->mode->vertex_colour_planes > 0, a))
        return ILLUM_OUT_OF_MEMORY;
    bool tints = mode_tints(r->mode, scene_has_colors(scene));
    /* An arena of capacity 0 is one a failed reserve left in neither
     * layout: every arena is made again. */
    bool lost = false;
    for (int w = 0; w < r->nworkers; w++) lost = lost || r->workers[w].arena.cap == 0;
    if (tints != r->tints || lost) { /* the records' layout changes: new arenas */
        size_t size = r->sz.arena * mode_attr_size(r->mode, tints);
        bool ok = true;
        for (int w = 0; w < r->nworkers; w++) {
            illum_free(a, r->workers[w].arena.attrs);
            r->workers[w].arena.attrs = ok ? illum_alloc(a, size) : NULL;
            ok = ok && r->workers[w].arena.attrs;
        }
        ok = ok && (r->mode->g_tint_planes == 0 || fb_tints(&r->fb, tints, a));
        for (int w = 0; w < r->nworkers; w++) r->workers[w].arena.cap = ok ? r->sz.arena : 0;
        if (!ok) return ILLUM_OUT_OF_MEMORY;
        r->tints = tints;
    }
    size_t n = light_env_count(scene);
    if (n > r->light_cap) {
        illum_free(a, r->lights);
        illum_free(a, r->lights_d);
        r->lights = illum_alloc(a, n * sizeof *r->lights);
        r->lights_d = illum_alloc(a, n * sizeof *r->lights_d);
        r->light_cap = r->lights && r->lights_d ? n : 0;
        if (!r->light_cap) return ILLUM_OUT_OF_MEMORY;
    }
    return ILLUM_OK;
}

