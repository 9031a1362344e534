/*
 * render — one frame, stage by stage, on the renderer's workers:
 *
 *   scene → xform (per mesh: view, clip, outcodes, projection; Gouraud:
 *           vertex lighting)
 *         → setup (chunks of triangles in draw order → records in each
 *           worker's fixed arena, binned to bands of rows; flat: face
 *           lighting)
 *         → raster (band by band, chunks in draw order → visibility buffer)
 *         → resolve (interpolation into the G-buffer)
 *           … setup, raster and resolve repeat whenever an arena fills, so
 *           memory does not grow with the scene (llvmpipe flushes its bins
 *           alike) …
 *         → finish (band by band: Phong lights each visible pixel once;
 *           the colour goes to the image or to the band callback)
 *
 * Work is split so that nothing depends on the number of workers: chunks
 * are fixed ranges of triangles, bands fixed ranges of rows, each band
 * takes the chunks in draw order, and a flush happens at the same chunk
 * whoever set it up. Images are bit-identical for any count.
 *
 * Memory: illum_renderer_create allocates everything whose size follows
 * from the descriptor; illum_renderer_reserve what a scene adds (its
 * largest mesh's vertices, its lights). A reserved scene renders without
 * allocating.
 */
#include "render.h"
#include "fb.h"
#include "light_queue.h"
#include "mode.h"
#include "pool.h"
#include "raster.h"
#include "scene.h"
#include "setup.h"
#include "shade.h"
#include "xform.h"

#include <math.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>

#define CHUNK_TRIS 4096          /* triangles a chunk (the unit of setup), at most */
#define JOB_CHUNKS 64            /* chunks a setup job */
#define ARENA_RECORDS (1u << 18) /* records a worker holds before a flush, by default */
#define MAX_CHUNKS 2048          /* chunks between flushes */
#define MAX_BANDS 128            /* bands are at least 16 rows, more on tall images */
#define RESOLVE_BY_RECORD 256    /* box size (pixels) up to which a record resolves itself */
#define MAX_SIZE 16384

/* The fixed sizes that follow from a descriptor. */
typedef struct sizes {
    size_t arena;         /* records a worker holds */
    uint32_t chunk_tris;  /* triangles a chunk: an arena holds four chunks' worst case */
    size_t chunk_records; /* the most records a chunk can make */
    size_t bins;          /* bins a worker holds: a chunk whose every record spans
                             every band, twice over */
    int band_rows, nbands;
    uint32_t small_verts; /* a mesh up to chunk_tris triangles and this many
                             vertices is one chunk with its own vertices */
} sizes;

static int band_rows_of(int height, int n);

static sizes sizes_of(const illum_renderer_desc *d) {
    sizes z;
    z.arena = d->arena_records ? d->arena_records : ARENA_RECORDS;
    size_t chunk = z.arena / (4 * SETUP_MAX_RECORDS_PER_TRIANGLE);
    z.chunk_tris = (uint32_t)(chunk > CHUNK_TRIS ? CHUNK_TRIS : chunk < 32 ? 32 : chunk);
    z.chunk_records = (size_t)z.chunk_tris * SETUP_MAX_RECORDS_PER_TRIANGLE;
    int h = d->height * d->ssaa;
    z.band_rows = band_rows_of(h, d->ssaa);
    z.nbands = (h + z.band_rows - 1) / z.band_rows;
    z.bins = 2 * z.chunk_records * (size_t)z.nbands;
    z.small_verts = 2 * z.chunk_tris;
    return z;
}

/* What each worker owns; each on its own cache lines (the counters below
 * are its alone, summed in gather_stats). */
typedef struct worker {
    _Alignas(ILLUM_ALIGN) light_queue *queue;
    xform_verts verts;   /* the vertices of the small mesh it is setting up */
    tri_arena arena;
    tri_bins bins;
    uint32_t *offs;      /* per chunk: nbands + 1 offsets into bins */
    size_t offs_count;
    float *band_rgba;    /* one band's samples' colour (band output or SSAA) */
    float *band_out;     /* one band's pixels (band output with SSAA) */
    setup_stats setup;
    uint64_t fragments, covered, bands_empty;
    uint64_t lit;          /* Phong: pixels (samples) lit, at finish or, reference, at resolve */
    uint64_t vertices_lit; /* Gouraud: vertices lit after transform and, face-lit, in setup */
    uint64_t triangles_lit; /* flat: records lit in setup */
    double t_xform, t_setup, t_raster, t_resolve;
    illum_result error;
} worker;

/* A chunk: triangles [first, end) of a mesh; a small mesh is one chunk
 * that transforms its own vertices. */
typedef struct chunk {
    uint32_t mesh, first, end;
    bool own_vertices;
    /* filled by the worker that set it up */
    int worker;
    size_t offs;         /* index of its offsets in the worker's offs */
    size_t rec_first, rec_end;
} chunk;

struct illum_renderer {
    illum_renderer_desc desc;
    const mode_row *mode; /* the shading mode's row (mode.h) */
    fb fb;
    pool *pool;
    int nworkers, nbands, band_rows;
    int n, w, h;         /* SSAA factor and the sample grid (n·width × n·height) */
    bool tints;          /* Phong with vertex colours: records and G-buffer carry them */
    sizes sz;
    float *out_rgba, *out_z; /* with SSAA: the pixels (rgba NULL with band output) */
    worker *workers;
    xform_verts shared;  /* the vertices of the big mesh being set up */
    light_src *lights;
    light_src_d *lights_d;
    size_t light_cap;
    light_kernel kernel;
    illum_stats stats;
    uint32_t *ids;       /* render_keep_ids: record ids before resolve */
    size_t flush_records, job_chunks; /* FLUSH/JOB sizes, smaller in tests */
    /* the frame in flight */
    const illum_scene *scene;
    xform_view view;
    light_env env;
    chunk *chunks;       /* since the last flush, in draw order */
    size_t chunk_count, job_first;
    uint32_t big_mesh;   /* the mesh whose vertices are in shared */
    xform_mesh big_xm;
    atomic_size_t next;
    bool cleared;        /* the visibility buffer was cleared this frame */
    bool stale;          /* the arenas hold flushed records, dropped before setup */
};

void illum_renderer_desc_defaults(illum_renderer_desc *d) {
    if (!d->width) d->width = 1920;
    if (!d->height) d->height = 1080;
    if (!d->shading) d->shading = ILLUM_SHADING_PHONG;
    if (!d->specular) d->specular = ILLUM_SPECULAR_PHONG;
    if (!d->precision) d->precision = ILLUM_PRECISION_HALF;
    if (!d->threads) d->threads = pool_cpus();
    if (!d->ssaa) d->ssaa = 1;
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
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
static bool small_mesh(const sizes *z, const scene_mesh *m) {
    return m->triangle_count <= z->chunk_tris && m->vertex_count <= z->small_verts;
}

static size_t shared_vertices(const sizes *z, const illum_scene *s) {
    size_t n = 0;
    for (size_t i = 0; s && i < s->mesh_count; i++)
        if (!small_mesh(z, &s->meshes[i]) && s->meshes[i].vertex_count > n) n = s->meshes[i].vertex_count;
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

/* An empty image (after create, or a failed frame). */
static void clear_image(illum_renderer *r) {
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
    clear_image(r);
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

/* ---- Jobs --------------------------------------------------------------- */

/* Gouraud: vertices [first, end) with a usable normal lit once (twice for a
 * double-sided material: with the normal flipped for its back faces). */
static void light_vertices(light_queue *q, xform_verts *v, const illum_material *mat,
                           const float *colors, uint32_t first, uint32_t end) {
    for (uint32_t i = first; i < end; i++) {
        if (!v->normal_ok[i]) continue;
        float n[3] = {v->nx[i], v->ny[i], v->nz[i]}, p[3] = {v->vx[i], v->vy[i], v->vz[i]};
        const float *tint = colors ? &colors[3 * i] : NULL;
        light_queue_push(q, n, p, mat, tint, &v->col[0][3 * i]);
        if (mat->double_sided) {
            float nb[3] = {-n[0], -n[1], -n[2]};
            light_queue_push(q, nb, p, mat, tint, &v->col[1][3 * i]);
        }
    }
    light_queue_flush(q);
}

/* Transforms (and for Gouraud lights) vertices [first, end) of mesh m. */
static void vertex_work(illum_renderer *r, worker *wk, const scene_mesh *m, const xform_mesh *xm,
                        xform_verts *v, uint32_t first, uint32_t end) {
    xform_vertices(&r->view, xm, m, first, end, v);
    if (r->mode->light_at == MODE_LIGHT_VERTEX) {
        uint64_t before = wk->queue->evaluated;
        light_vertices(wk->queue, v, &r->scene->materials[m->material], m->colors, first, end);
        wk->vertices_lit += wk->queue->evaluated - before;
    }
}

/* The vertices of one big mesh, split evenly over the workers. */
static void job_vertices(void *arg, int w) {
    illum_renderer *r = arg;
    worker *wk = &r->workers[w];
    const scene_mesh *m = &r->scene->meshes[r->big_mesh];
    uint64_t n = m->vertex_count;
    uint32_t first = (uint32_t)(n * (uint64_t)w / (uint64_t)r->nworkers);
    uint32_t end = (uint32_t)(n * (uint64_t)(w + 1) / (uint64_t)r->nworkers);
    double t0 = now_ms();
    vertex_work(r, wk, m, &r->big_xm, &r->shared, first, end);
    wk->t_xform += now_ms() - t0;
}

static illum_result setup_chunk(illum_renderer *r, int w, chunk *c) {
    worker *wk = &r->workers[w];
    const scene_mesh *m = &r->scene->meshes[c->mesh];
    xform_mesh own;
    const xform_mesh *xm = &r->big_xm;
    const xform_verts *v = &r->shared;
    double t0 = now_ms();
    if (c->own_vertices) {
        xform_mesh_init(&r->view, m, &own);
        vertex_work(r, wk, m, &own, &wk->verts, 0, m->vertex_count);
        xm = &own, v = &wk->verts;
    }
    double t1 = now_ms();
    setup_ctx sc = {.view = &r->view, .mode = r->mode, .tints = r->tints,
                    .materials = r->scene->materials,
                    .queue = wk->queue, .alloc = &r->desc.allocator, .out = &wk->arena};
    c->worker = w;
    c->rec_first = wk->arena.count;
    const uint64_t before = wk->queue->evaluated;
    illum_result res = setup_triangles(&sc, m, xm, v, c->first, c->end);
    light_queue_flush(wk->queue);
    /* the points setup lit: flat, one a record; Gouraud, the vertices of
     * the records without vertex normals */
    uint64_t lit = wk->queue->evaluated - before;
    if (r->mode->light_at == MODE_LIGHT_FACE) wk->triangles_lit += lit;
    else wk->vertices_lit += lit;
    c->rec_end = wk->arena.count;
    const setup_stats *s = &sc.stats;
    wk->setup.front += s->front, wk->setup.nonfinite += s->nonfinite;
    wk->setup.outside += s->outside, wk->setup.back += s->back;
    wk->setup.empty += s->empty, wk->setup.clipped += s->clipped;
    c->offs = wk->offs_count;
    if (res == ILLUM_OK && !setup_bin(&wk->arena, c->rec_first, c->rec_end, r->band_rows, r->nbands,
                                      wk->offs + c->offs, &wk->bins))
        res = ILLUM_OUT_OF_MEMORY; /* cannot happen: room was checked */
    wk->offs_count += (size_t)r->nbands + 1;
    double t2 = now_ms();
    wk->t_xform += t1 - t0;
    wk->t_setup += t2 - t1;
    return res;
}

/* Does a worker have room for one more chunk (records and bins)? */
static bool room(const illum_renderer *r, const worker *wk) {
    return wk->arena.cap - wk->arena.count >= r->sz.chunk_records &&
           wk->bins.cap - wk->bins.count >= r->sz.chunk_records * (size_t)r->nbands;
}

/* Chunks from job_first on, taken in turn by whichever worker is free; a
 * worker without room for another stops (the frame then flushes). */
static void job_setup(void *arg, int w) {
    illum_renderer *r = arg;
    worker *wk = &r->workers[w];
    while (room(r, wk)) {
        size_t k = r->job_first + atomic_fetch_add(&r->next, 1);
        if (k >= r->chunk_count) break;
        illum_result res = setup_chunk(r, w, &r->chunks[k]);
        if (res != ILLUM_OK) wk->error = res;
    }
}

static int band_end(const illum_renderer *r, int y0) {
    int y1 = y0 + r->band_rows;
    return y1 > r->h ? r->h : y1;
}

/* Calls visit for every record binned to band b, chunk by chunk in draw
 * order (chunks [0, job_first) are set up). */
typedef void (*record_visit)(void *ctx, const tri *t, const void *attrs, uint32_t id);

static void band_records(const illum_renderer *r, size_t b, record_visit visit, void *ctx) {
    const size_t stride = mode_attr_size(r->mode, r->tints);
    for (size_t c = 0; c < r->job_first; c++) {
        const chunk *ch = &r->chunks[c];
        const worker *owner = &r->workers[ch->worker];
        const uint32_t *offs = owner->offs + ch->offs;
        for (uint32_t k = offs[b]; k < offs[b + 1]; k++) {
            uint32_t idx = owner->bins.index[k];
            visit(ctx, &owner->arena.tris[idx], owner->arena.attrs + idx * stride,
                  record_id(ch->worker, idx));
        }
    }
}

typedef struct band_pass {
    fb *fb;
    int y0, y1;
    uint64_t fragments;
    uint64_t lit; /* reference Phong: pixels lit at resolve */
    const shade_ctx *sc;
} band_pass;

static void raster_record(void *ctx, const tri *t, const void *attrs, uint32_t id) {
    band_pass *p = ctx;
    (void)attrs;
    p->fragments += raster_tri(t, id, p->y0, p->y1, p->fb);
}

/* Small records resolve in record order (their boxes are cheap to walk);
 * what is left, shade_resolve takes pixel by pixel. */
static void resolve_record(void *ctx, const tri *t, const void *attrs, uint32_t id) {
    band_pass *p = ctx;
    if ((t->col1 - t->col0) * (t->row1 - t->row0) <= RESOLVE_BY_RECORD)
        p->lit += shade_resolve_record(p->sc, p->fb, t, attrs, id, p->y0, p->y1);
}

/* Bands taken in turn: raster every binned record, then resolve the band. */
static void job_raster(void *arg, int w) {
    illum_renderer *r = arg;
    worker *wk = &r->workers[w];
    shade_ctx sc = {.mode = r->mode, .tints = r->tints,
                    .materials = r->scene->materials, .env = &r->env};
    tri_arena arenas[POOL_MAX_WORKERS];
    for (int k = 0; k < r->nworkers; k++) arenas[k] = r->workers[k].arena;
    sc.arenas = arenas;
    for (;;) {
        size_t b = atomic_fetch_add(&r->next, 1);
        if (b >= (size_t)r->nbands) break;
        band_pass p = {.fb = &r->fb, .y0 = (int)b * r->band_rows, .sc = &sc};
        p.y1 = band_end(r, p.y0);
        double t0 = now_ms();
        if (!r->cleared) fb_clear_visibility(&r->fb, p.y0, p.y1);
        band_records(r, b, raster_record, &p);
        double t1 = now_ms();
        if (r->ids)
            memcpy(r->ids + (size_t)p.y0 * r->w, r->fb.id + (size_t)p.y0 * r->w,
                   sizeof(uint32_t) * (size_t)(p.y1 - p.y0) * r->w);
        band_records(r, b, resolve_record, &p);
        p.lit += shade_resolve(&sc, &r->fb, p.y0, p.y1);
        wk->fragments += p.fragments;
        wk->lit += p.lit;
        wk->t_raster += t1 - t0;
        wk->t_resolve += now_ms() - t1;
    }
}

/* SSAA: pixel rows [y0 / n, y1 / n) from the sample rows [y0, y1) — the
 * mean colour and coverage, the nearest Z — into rgba and z (those rows). */
static void downsample(const illum_renderer *r, int y0, int y1, const float *samples, float *rgba,
                       float *z) {
    const int n = r->n, W = r->desc.width;
    const float inv = 1.0f / (float)(n * n);
    for (int py = 0; py < (y1 - y0) / n; py++)
        for (int px = 0; px < W; px++) {
            float sum[4] = {0, 0, 0, 0}, near = INFINITY;
            for (int j = 0; j < n; j++) {
                const float *row = samples + ((size_t)(py * n + j) * r->w + (size_t)px * n) * 4;
                for (int i = 0; i < n; i++)
                    for (int c = 0; c < 4; c++) sum[c] += row[4 * i + c];
                if (z) {
                    const float *zr = r->fb.z + (size_t)(y0 + py * n + j) * r->w + (size_t)px * n;
                    for (int i = 0; i < n; i++) near = zr[i] < near ? zr[i] : near;
                }
            }
            float *o = rgba + ((size_t)py * W + px) * 4;
            for (int c = 0; c < 4; c++) o[c] = sum[c] * inv;
            if (z) z[(size_t)py * W + px] = near;
        }
}

/* The last pass, band by band: colours (Phong: the kernel, once a sample)
 * into the image, or into the worker's band buffer for SSAA and the band
 * callback. */
static void job_finish(void *arg, int w) {
    illum_renderer *r = arg;
    worker *wk = &r->workers[w];
    const illum_renderer_desc *d = &r->desc;
    shade_ctx sc = {.mode = r->mode, .tints = r->tints,
                    .materials = r->scene->materials,
                    .background = {d->background[0], d->background[1], d->background[2]}};
    for (;;) {
        size_t b = atomic_fetch_add(&r->next, 1);
        if (b >= (size_t)r->nbands) break;
        int y0 = (int)b * r->band_rows, y1 = band_end(r, y0);
        size_t row0 = (size_t)y0 * (size_t)r->w;
        float *out = wk->band_rgba ? wk->band_rgba : r->fb.rgba + 4 * row0;
        uint64_t lit, covered = shade_finish(&sc, wk->queue, &r->fb, y0, y1, out, &lit);
        wk->covered += covered;
        wk->lit += lit;
        wk->bands_empty += covered == 0;
        /* the band's pixels: rows [p0, p1) of the image */
        int p0 = y0 / r->n, p1 = y1 / r->n;
        const float *pix = out, *pz = r->fb.z ? r->fb.z + row0 : NULL;
        if (r->n > 1) {
            float *dst = d->band_fn ? wk->band_out : r->out_rgba + (size_t)p0 * d->width * 4;
            float *zdst = r->out_z ? r->out_z + (size_t)p0 * d->width : NULL;
            downsample(r, y0, y1, out, dst, zdst);
            pix = dst, pz = zdst;
        }
        if (d->band_fn) {
            illum_image band = {.width = d->width, .height = p1 - p0, .rgba = pix, .depth = pz};
            d->band_fn(d->band_user, &band, p0, p1);
        }
    }
}

static void run(illum_renderer *r, pool_job job) {
    atomic_store(&r->next, 0);
    pool_run(r->pool, job, r);
}

static illum_result worker_errors(illum_renderer *r) {
    for (int w = 0; w < r->nworkers; w++)
        if (r->workers[w].error != ILLUM_OK) return r->workers[w].error;
    return ILLUM_OK;
}

/* ---- The frame ---------------------------------------------------------- */

static size_t pending_records(const illum_renderer *r) {
    size_t n = 0;
    for (int w = 0; w < r->nworkers; w++) n += r->workers[w].arena.count;
    return n;
}

/* Rasterises and resolves the chunks set up so far, then drops them; the
 * chunks queued but not set up move to the front. */
static void flush(illum_renderer *r) {
    run(r, job_raster);
    r->cleared = true;
    r->stale = true; /* kept until more setup needs the room (tests read them) */
    r->stats.flushes++;
    memmove(r->chunks, r->chunks + r->job_first, (r->chunk_count - r->job_first) * sizeof(chunk));
    r->chunk_count -= r->job_first;
    r->job_first = 0;
}

static bool any_worker_full(const illum_renderer *r) {
    for (int w = 0; w < r->nworkers; w++)
        if (!room(r, &r->workers[w])) return true;
    return false;
}

static void drop_records(illum_renderer *r) {
    for (int w = 0; w < r->nworkers; w++) {
        worker *wk = &r->workers[w];
        wk->arena.count = wk->bins.count = wk->offs_count = 0;
    }
    r->stale = false;
}

/* Sets up every queued chunk, flushing whenever a worker runs out of room. */
static illum_result run_setup(illum_renderer *r) {
    while (r->job_first < r->chunk_count) {
        if (r->stale) drop_records(r);
        run(r, job_setup);
        size_t taken = atomic_load(&r->next), left = r->chunk_count - r->job_first;
        r->job_first += taken < left ? taken : left;
        illum_result res = worker_errors(r);
        if (res != ILLUM_OK) return res;
        if (r->job_first < r->chunk_count || any_worker_full(r) ||
            pending_records(r) >= r->flush_records)
            flush(r);
    }
    return ILLUM_OK;
}

static illum_result queue_chunk(illum_renderer *r, uint32_t mesh, uint32_t first, uint32_t end,
                                bool own) {
    r->chunks[r->chunk_count++] = (chunk){.mesh = mesh, .first = first, .end = end, .own_vertices = own};
    illum_result res = ILLUM_OK;
    if (r->chunk_count - r->job_first >= r->job_chunks) res = run_setup(r);
    if (res == ILLUM_OK && r->chunk_count >= MAX_CHUNKS - r->job_chunks) flush(r);
    return res;
}

static illum_result geometry(illum_renderer *r) {
    const illum_scene *s = r->scene;
    for (size_t i = 0; i < s->mesh_count; i++) {
        const scene_mesh *m = &s->meshes[i];
        r->stats.triangles += m->triangle_count;
        if (m->triangle_count == 0) continue;
        xform_mesh xm;
        xform_mesh_init(&r->view, m, &xm);
        if (xform_sphere_outside(&r->view, xm.mv, m->centre, m->radius)) {
            r->stats.instances_culled++;
            r->stats.triangles_culled += m->triangle_count;
            continue;
        }
        illum_result res;
        if (small_mesh(&r->sz, m)) {
            res = queue_chunk(r, (uint32_t)i, 0, m->triangle_count, true);
        } else {
            /* A big mesh: its chunks share one vertex pass, so set up what is
             * queued first, then transform it on every worker. */
            if ((res = run_setup(r)) != ILLUM_OK) return res;
            r->big_mesh = (uint32_t)i;
            r->big_xm = xm;
            run(r, job_vertices);
            const uint32_t ct = r->sz.chunk_tris;
            for (uint32_t t = 0; t < m->triangle_count && res == ILLUM_OK; t += ct) {
                uint32_t end = m->triangle_count - t > ct ? t + ct : m->triangle_count;
                res = queue_chunk(r, (uint32_t)i, t, end, false);
            }
            if (res == ILLUM_OK) res = run_setup(r);
        }
        if (res != ILLUM_OK) return res;
    }
    return run_setup(r);
}

static void gather_stats(illum_renderer *r, double t_frame0, double t_geom, double t_flush,
                         double t_finish) {
    illum_stats *st = &r->stats;
    double xf = 0, su = 0, ra = 0, re = 0;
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
    }
    /* Wall time of the interleaved stages, split by the workers' shares
     * (flushes inside the setup phase count as raster and resolve). */
    double geom = xf + su > 0 ? t_geom : 0;
    st->transform_ms = xf + su > 0 ? geom * xf / (xf + su + ra + re) : 0;
    st->setup_ms = xf + su > 0 ? geom * su / (xf + su + ra + re) : 0;
    double rr = t_flush + (t_geom - st->transform_ms - st->setup_ms);
    st->raster_ms = ra + re > 0 ? rr * ra / (ra + re) : 0;
    st->resolve_ms = ra + re > 0 ? rr - st->raster_ms : 0;
    st->shade_ms = t_finish;
    st->total_ms = now_ms() - t_frame0;
    st->bands = (uint64_t)r->nbands;
    st->threads = r->nworkers;
    st->isa = r->mode->reference ? ILLUM_ISA_SCALAR : r->kernel.isa;
    st->kernel = r->mode->reference ? "reference (double)" : r->kernel.variant;
}

illum_result illum_render(illum_renderer *r, const illum_scene *scene) {
    if (!r || !scene) return ILLUM_INVALID_ARGUMENT;
    const illum_renderer_desc *d = &r->desc;
    double t0 = now_ms();
    memset(&r->stats, 0, sizeof r->stats);
    illum_result res = illum_renderer_reserve(r, scene);
    if (res != ILLUM_OK) {
        if (res == ILLUM_OUT_OF_MEMORY) clear_image(r); /* as illum.h promises */
        return res;
    }
    for (int w = 0; w < r->nworkers; w++) {
        worker *wk = &r->workers[w];
        wk->setup = (setup_stats){0};
        wk->fragments = wk->covered = wk->bands_empty = 0;
        wk->lit = wk->vertices_lit = wk->triangles_lit = 0;
        wk->t_xform = wk->t_setup = wk->t_raster = wk->t_resolve = 0.0;
        wk->error = ILLUM_OK;
    }
    drop_records(r);
    r->chunk_count = r->job_first = 0;
    r->scene = scene;
    r->cleared = false;

    illum_camera cam;
    scene_camera(scene, (double)d->width / d->height, &cam);
    xform_view_init(&cam, r->w, r->h, &r->view);
    light_env_build(scene, r->view.view, d->specular == ILLUM_SPECULAR_BLINN, r->view.ortho,
                    r->lights, r->lights_d, &r->env);
    light_kernel_select(d->isa, d->precision, &r->env, &r->kernel);
    for (int w = 0; w < r->nworkers; w++)
        light_queue_init(r->workers[w].queue, &r->env, r->kernel.fn, r->mode->reference);

    res = geometry(r);
    double t1 = now_ms();
    uint64_t nonfinite = 0;
    for (int w = 0; w < r->nworkers; w++) nonfinite += r->workers[w].setup.nonfinite;
    if (nonfinite)
        illum_log(&d->logger, ILLUM_LOG_WARNING, "%llu triangles dropped: non-finite positions",
                  (unsigned long long)nonfinite);
    if (res != ILLUM_OK) {
        illum_log(&d->logger, ILLUM_LOG_ERROR, "render: %s", illum_result_str(res));
        clear_image(r);
        return res;
    }
    flush(r); /* the last chunks; also clears the visibility of an empty frame */
    double t2 = now_ms();
    run(r, job_finish);
    double t3 = now_ms();
    gather_stats(r, t0, t1 - t0, t2 - t1, t3 - t2);
    return ILLUM_OK;
}

void illum_renderer_image(const illum_renderer *r, illum_image *image) {
    *image = (illum_image){.width = r->desc.width, .height = r->desc.height,
                           .rgba = r->n > 1 ? r->out_rgba : r->fb.rgba,
                           .depth = r->n > 1 ? r->out_z : r->fb.z};
}

void illum_renderer_stats(const illum_renderer *r, illum_stats *stats) {
    *stats = r->stats;
}

/* ---- For tests (render.h) ----------------------------------------------- */

illum_result render_keep_ids(illum_renderer *r) {
    if (!r->ids)
        r->ids = illum_alloc(&r->desc.allocator,
                             sizeof(uint32_t) * (size_t)r->w * (size_t)r->h);
    return r->ids ? ILLUM_OK : ILLUM_OUT_OF_MEMORY;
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
    return pending_records(r);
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
