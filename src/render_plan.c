/*
 * render_plan — the memory plan, validation and defaults, and the
 * renderer's lifetime (see render_frame.h).
 *
 * illum_renderer_create allocates everything whose size follows from the
 * descriptor; illum_renderer_reserve what a scene adds (its largest mesh's
 * vertices, its lights). A reserved scene renders without allocating.
 */
#include "render_frame.h"

#include <assert.h>
#include <math.h>
#include <string.h>

static int band_rows_of(int height, int n, int least);

static sizes sizes_of(const illum_renderer_desc *d) {
    sizes z;
    z.arena = d->arena_records ? d->arena_records : ARENA_RECORDS;
    size_t tris = z.arena / (4 * SETUP_MAX_RECORDS_PER_TRIANGLE);
    z.chunk_tris = (uint32_t)(tris > CHUNK_TRIS ? CHUNK_TRIS : tris < 32 ? 32 : tris);
    z.chunk_records = (size_t)z.chunk_tris * SETUP_MAX_RECORDS_PER_TRIANGLE;
    int h = d->height * d->ssaa;
    z.band_rows = band_rows_of(h, d->ssaa, d->band_local ? 8 : 16);
    z.nbands = (h + z.band_rows - 1) / z.band_rows;
    /* band_local: a record is cut to the band drawn (render_jobs.c), and a
     * small device flushes a short chunk table */
    z.bands_binned = d->band_local ? 1 : z.nbands;
    z.bins = 2 * z.chunk_records * (size_t)z.bands_binned;
    z.max_chunks = d->band_local ? 64 : MAX_CHUNKS;
    z.job_chunks = d->band_local ? 16 : JOB_CHUNKS;
    z.small_verts = 2 * z.chunk_tris;
    return z;
}

void illum_renderer_desc_defaults(illum_renderer_desc *d) {
    assert(d);
    if (!d->width) d->width = 1920;
    if (!d->height) d->height = 1080;
    if (!d->shading) d->shading = ILLUM_SHADING_PHONG;
    if (!d->specular) d->specular = ILLUM_SPECULAR_PHONG;
    if (!d->precision) d->precision = ILLUM_PRECISION_HALF;
    if (!d->threads) d->threads = pool_cpus();
    if (!d->ssaa) d->ssaa = 1;
}

/* ---- Sizes -------------------------------------------------------------- */

/* One check of a descriptor: a failed one logs a message naming the field. */
static bool check(const illum_logger *log, bool ok, const char *field, long value, long lo, long hi) {
    if (!ok) illum_log(log, ILLUM_LOG_ERROR, "renderer: %s %ld out of range %ld … %ld", field, value, lo, hi);
    return ok;
}

/* Every check of a descriptor (defaults applied), each logged when it
 * fails (log may be NULL: quiet). */
static bool desc_valid(const illum_renderer_desc *d, const illum_logger *log) {
    const bool w = check(log, d->width >= 1 && d->width <= MAX_SIZE, "width", d->width, 1, MAX_SIZE);
    const bool h = check(log, d->height >= 1 && d->height <= MAX_SIZE, "height", d->height, 1, MAX_SIZE);
    const bool n = check(log, d->ssaa >= 1 && d->ssaa <= 8, "ssaa", d->ssaa, 1, 8);
    bool ok = w && h && n;
    /* the sample grid, when its factors are in range */
    if (w && n)
        ok = check(log, (long)d->width * d->ssaa <= MAX_SIZE, "width × ssaa", (long)d->width * d->ssaa, 1,
                   MAX_SIZE) && ok;
    if (h && n)
        ok = check(log, (long)d->height * d->ssaa <= MAX_SIZE, "height × ssaa", (long)d->height * d->ssaa,
                   1, MAX_SIZE) && ok;
    ok = check(log, d->threads >= 1 && d->threads <= POOL_MAX_WORKERS, "threads", d->threads, 1,
               POOL_MAX_WORKERS) && ok;
    const size_t least = d->band_local ? 256 : 1024;
    if (d->arena_records != 0 && (d->arena_records < least || d->arena_records > RECORD_MAX)) {
        illum_log(log, ILLUM_LOG_ERROR, "renderer: arena_records %zu out of range %zu … %u (or 0)",
                  d->arena_records, least, RECORD_MAX);
        ok = false;
    }
    ok = check(log, (unsigned)d->shading < ILLUM_SHADING_COUNT, "shading", (long)(int)d->shading, 0,
               ILLUM_SHADING_COUNT - 1) && ok;
    ok = check(log, (unsigned)d->specular < ILLUM_SPECULAR_COUNT, "specular", (long)(int)d->specular, 0,
               ILLUM_SPECULAR_COUNT - 1) && ok;
    ok = check(log, (unsigned)d->precision < ILLUM_PRECISION_COUNT, "precision", (long)(int)d->precision, 0,
               ILLUM_PRECISION_COUNT - 1) && ok;
    ok = check(log, (unsigned)d->isa < ILLUM_ISA_COUNT, "isa", (long)(int)d->isa, 0, ILLUM_ISA_COUNT - 1) && ok;
    if (d->band_local && (!d->band_fn || d->ssaa > 1)) {
        illum_log(log, ILLUM_LOG_ERROR, "renderer: band_local needs band_fn and no ssaa");
        ok = false;
    }
    return ok;
}

/* The framebuffer's planes: visibility, the samples' colour, and Z when asked for. */
static fb_layout layout_of(const illum_renderer_desc *d) {
    return (fb_layout){.z = d->depth};
}

/* Rows of a band of the sample grid: at least least (16; band_local 8),
 * few enough bands, and a multiple of the SSAA factor n (a band makes
 * whole pixel rows). */
static int band_rows_of(int height, int n, int least) {
    int rows = (height + MAX_BANDS - 1) / MAX_BANDS;
    rows = rows < least ? least : rows;
    return (rows + n - 1) / n * n;
}

/* The shared vertex planes: BIG_BATCH_SIZE times the largest vertex count
 * of the meshes set up from them (the big ones; the others fit a worker's
 * own), or all of those meshes' vertices if that is less. */
static size_t shared_vertices(const sizes *z, const illum_scene *s) {
    size_t largest = 0, all = 0;
    for (size_t i = 0; s && i < s->mesh_count; i++) {
        const scene_mesh *m = &s->meshes[i];
        if (render_small_mesh(z, m)) continue;
        largest = m->vertex_count > largest ? m->vertex_count : largest;
        all += m->vertex_count;
    }
    return all < BIG_BATCH_SIZE * largest ? all : BIG_BATCH_SIZE * largest;
}

/* ---- The memory plan ---------------------------------------------------- */

/* Names, owners, lifetimes and footprint terms; the sizes follow in
 * render_plan(). */
#define ROW(id, nm, own, lf, tm) [id] = {.name = ILLUM_TEXT(nm), .owner = PLAN_OWNER_##own, .life = PLAN_LIFE_##lf, .term = PLAN_TERM_##tm}
static const plan_row rows[PLAN_COUNT] = {
    ROW(PLAN_RENDERER, "renderer", RENDERER, CREATE, FIXED),
    ROW(PLAN_POOL, "worker pool", RENDERER, CREATE, FIXED),
    ROW(PLAN_DEPTH, "depth (samples)", RENDERER, CREATE, PIXEL),
    ROW(PLAN_ID, "record ids (samples)", RENDERER, CREATE, PIXEL),
    ROW(PLAN_RGBA, "colour (samples)", RENDERER, CREATE, PIXEL),
    ROW(PLAN_Z, "Z (samples)", RENDERER, CREATE, PIXEL),
    ROW(PLAN_CHUNKS, "chunk table", RENDERER, CREATE, FIXED),
    ROW(PLAN_OUT_RGBA, "SSAA colour (pixels)", RENDERER, CREATE, PIXEL),
    ROW(PLAN_OUT_Z, "SSAA Z (pixels)", RENDERER, CREATE, PIXEL),
    ROW(PLAN_BG_RGBA, "background band (pixels)", RENDERER, CREATE, FIXED),
    ROW(PLAN_BG_Z, "background band Z (pixels)", RENDERER, CREATE, FIXED),
    ROW(PLAN_WORKERS, "workers", RENDERER, CREATE, FIXED),
    ROW(PLAN_QUEUE, "light queue", WORKER, CREATE, FIXED),
    ROW(PLAN_TRIS, "records", WORKER, CREATE, RECORD),
    ROW(PLAN_ATTRS, "record attributes", WORKER, CREATE, RECORD), /* remade by reserve for vertex colours */
    ROW(PLAN_BINS, "bins", WORKER, CREATE, RECORD),
    ROW(PLAN_OFFS, "bin offsets", WORKER, CREATE, FIXED),
    ROW(PLAN_BAND_OUT, "band colour (pixels)", WORKER, CREATE, FIXED),
#ifndef ILLUM_SMALL
    ROW(PLAN_BAND_VIS, "band visibility (samples)", WORKER, CREATE, FIXED),
#endif
    ROW(PLAN_VERTS_FLOAT, "small mesh vertices: float planes", WORKER, CREATE, FIXED),
    ROW(PLAN_VERTS_COLOUR, "small mesh vertices: colour planes", WORKER, CREATE, FIXED),
    ROW(PLAN_VERTS_INT, "small mesh vertices: int planes", WORKER, CREATE, FIXED),
    ROW(PLAN_VERTS_BYTE, "small mesh vertices: byte planes", WORKER, CREATE, FIXED),
    ROW(PLAN_SHARED_FLOAT, "big mesh vertices: float planes", RENDERER, RESERVE, VERTEX),
    ROW(PLAN_SHARED_COLOUR, "big mesh vertices: colour planes", RENDERER, RESERVE, VERTEX),
    ROW(PLAN_SHARED_INT, "big mesh vertices: int planes", RENDERER, RESERVE, VERTEX),
    ROW(PLAN_SHARED_BYTE, "big mesh vertices: byte planes", RENDERER, RESERVE, VERTEX),
    ROW(PLAN_LIGHTS, "lights", RENDERER, RESERVE, FIXED),
    ROW(PLAN_LIGHTS_D, "lights (double)", RENDERER, RESERVE, FIXED),
};
#undef ROW

static void size(plan *p, plan_id id, size_t units, size_t unit_bytes, size_t blocks) {
    p->row[id].units = units, p->row[id].unit_bytes = unit_bytes, p->row[id].blocks = blocks;
}

/* xform_verts' planes for n vertices (xform.h), from row first on. */
static void vertex_planes(plan *p, plan_id first, size_t n, size_t colour_planes) {
    size(p, first, n, sizeof(float), XFORM_FLOAT_PLANES);
    size(p, first + 1, n, XFORM_COLOUR_BYTES, colour_planes);
    size(p, first + 2, n, sizeof(int32_t), XFORM_INT_PLANES);
    size(p, first + 3, n, sizeof(uint8_t), XFORM_BYTE_PLANES);
}

void render_plan(const illum_renderer_desc *d, int nworkers, const illum_scene *s, plan *p) {
    const mode_row *mode = mode_of(d->shading, d->reference);
    const sizes z = sizes_of(d);
    const size_t n = (size_t)d->ssaa, W = (size_t)d->width, H = (size_t)d->height;
    const size_t pixels = W * H;
    /* the planes: the samples of the frame, or of one band (band_local) */
    const size_t samples = d->band_local ? W * (size_t)z.band_rows : n * n * W * H;
    const bool ssaa = n > 1, bands = d->band_fn != NULL;
    const size_t colours = (size_t)mode->vertex_colour_planes;
    memcpy(p->row, rows, sizeof rows);
    if (d->band_local) /* one band's planes, whatever the image's height */
        for (plan_id id = PLAN_DEPTH; id <= PLAN_Z; id++) p->row[id].term = PLAN_TERM_FIXED;
    p->workers = nworkers;
    p->pixels = pixels;
    p->records = (size_t)nworkers * z.arena;
    p->vertices = shared_vertices(&z, s);
    p->tints = mode_tints(mode, s && scene_has_colors(s));
    p->tex = s && scene_has_textures(s);
    const size_t lights = s ? light_env_count(s) : 0;
    fb_layout l = layout_of(d); /* fb.h */
    size(p, PLAN_RENDERER, 1, sizeof(struct illum_renderer), 1);
    size(p, PLAN_POOL, 1, pool_bytes(), 1);
    size(p, PLAN_DEPTH, samples, sizeof(float), 1);
    size(p, PLAN_ID, samples, sizeof(uint32_t), 1);
    size(p, PLAN_RGBA, samples, 4 * sizeof(float), 1);
    size(p, PLAN_Z, samples, sizeof(float), l.z);
    size(p, PLAN_CHUNKS, z.max_chunks, sizeof(chunk), 1);
    size(p, PLAN_OUT_RGBA, pixels, 4 * sizeof(float), ssaa && !bands);
    size(p, PLAN_OUT_Z, pixels, sizeof(float), ssaa && d->depth);
    /* band_local writes an empty band's background into its planes */
    size(p, PLAN_BG_RGBA, (size_t)z.band_rows / n * W, 4 * sizeof(float), bands && !d->band_local);
    size(p, PLAN_BG_Z, (size_t)z.band_rows / n * W, sizeof(float), bands && !d->band_local && d->depth);
    size(p, PLAN_WORKERS, (size_t)nworkers, sizeof(worker), 1);
    size(p, PLAN_QUEUE, 1, sizeof(light_queue), 1);
    size(p, PLAN_TRIS, z.arena, sizeof(tri), 1);
    size(p, PLAN_ATTRS, z.arena, mode_attr_size(mode, p->tints, p->tex), 1);
    size(p, PLAN_BINS, z.bins, sizeof(uint32_t), 1);
    size(p, PLAN_OFFS, z.max_chunks * (size_t)(z.nbands + 1), sizeof(uint32_t), 1);
    size(p, PLAN_BAND_OUT, (size_t)z.band_rows / n * W, 4 * sizeof(float), bands && ssaa);
#ifndef ILLUM_SMALL
    size(p, PLAN_BAND_VIS, (size_t)z.band_rows * n * W, sizeof(float) + sizeof(uint32_t), !d->band_local);
#endif
    vertex_planes(p, PLAN_VERTS_FLOAT, z.small_verts, colours);
    vertex_planes(p, PLAN_SHARED_FLOAT, p->vertices, colours);
    size(p, PLAN_LIGHTS, lights, sizeof(light_src), 1);
    size(p, PLAN_LIGHTS_D, lights, sizeof(light_src_d), 1);
}

/* Bytes of row id in all (every worker's for a worker's row). */
static size_t row_bytes(const plan *p, plan_id id) {
    const plan_row *r = &p->row[id];
    return plan_block(p, id) * r->blocks * (r->owner == PLAN_OWNER_WORKER ? (size_t)p->workers : 1);
}

/* The footprint: the rows summed by term; total is their exact sum, fixed
 * what the per-unit terms (rounded up) leave. */
static void footprint(const illum_renderer_desc *d, int nworkers, const illum_scene *s,
                      illum_footprint *f) {
    plan p;
    render_plan(d, nworkers, s, &p);
    size_t term[4] = {0, 0, 0, 0}, per_vertex = 0;
    *f = (illum_footprint){0};
    for (int id = 0; id < PLAN_COUNT; id++) {
        term[p.row[id].term] += row_bytes(&p, (plan_id)id);
        f->total += row_bytes(&p, (plan_id)id);
        if (p.row[id].term == PLAN_TERM_VERTEX) per_vertex += p.row[id].unit_bytes * p.row[id].blocks;
    }
    f->bytes_per_pixel = term[PLAN_TERM_PIXEL] / p.pixels;
    f->records = p.records;
    f->bytes_per_record = (term[PLAN_TERM_RECORD] + p.records - 1) / p.records;
    f->vertices = p.vertices;
    f->bytes_per_vertex = per_vertex;
    f->fixed = f->total - f->bytes_per_pixel * p.pixels - f->bytes_per_record * f->records -
               f->bytes_per_vertex * f->vertices;
}

illum_result illum_renderer_footprint(const illum_renderer_desc *desc, const illum_scene *scene,
                                      illum_footprint *out) {
    assert(out);
    illum_renderer_desc d = desc ? *desc : (illum_renderer_desc){0};
    illum_renderer_desc_defaults(&d);
    if (!desc_valid(&d, &d.logger)) return ILLUM_INVALID_ARGUMENT;
    footprint(&d, d.threads, scene, out);
    return ILLUM_OK;
}

size_t render_plan_blocks(const illum_renderer_desc *desc, const illum_scene *scene,
                          render_block *out, size_t cap) {
    illum_renderer_desc d = desc ? *desc : (illum_renderer_desc){0};
    illum_renderer_desc_defaults(&d);
    if (!desc_valid(&d, NULL)) return 0;
    plan p;
    render_plan(&d, d.threads, scene, &p);
    size_t k = 0;
    for (int id = 0; id < PLAN_COUNT; id++) {
        const plan_row *r = &p.row[id];
        size_t bytes = plan_block(&p, (plan_id)id);
        size_t blocks = bytes ? r->blocks * (r->owner == PLAN_OWNER_WORKER ? (size_t)p.workers : 1) : 0;
        for (size_t b = 0; b < blocks; b++, k++)
            if (k < cap) out[k] = (render_block){r->name, bytes};
    }
    return k;
}

/* ---- Lifetime ----------------------------------------------------------- */

/* One block of row id, or NULL when the plan needs none; got() tells a
 * failure from that. */
static void *take(const plan *p, plan_id id, const illum_allocator *a) {
    return p->row[id].blocks && plan_block(p, id) ? illum_alloc(a, plan_block(p, id)) : NULL;
}

static bool got(const plan *p, plan_id id, const void *block) {
    return block || !p->row[id].blocks || !plan_block(p, id);
}

static bool worker_init(illum_renderer *r, const plan *p, worker *wk) {
    const illum_allocator *a = &r->desc.allocator;
    wk->queue = take(p, PLAN_QUEUE, a);
    wk->arena.tris = take(p, PLAN_TRIS, a);
    wk->arena.attrs = take(p, PLAN_ATTRS, a);
    wk->arena.cap = p->row[PLAN_TRIS].units;
    wk->bins.cap = p->row[PLAN_BINS].units;
    wk->bins.index = take(p, PLAN_BINS, a);
    wk->offs = take(p, PLAN_OFFS, a);
    wk->band_out = take(p, PLAN_BAND_OUT, a);
    bool ok = true;
#ifndef ILLUM_SMALL
    wk->band_vis = take(p, PLAN_BAND_VIS, a);
    ok = got(p, PLAN_BAND_VIS, wk->band_vis);
#endif
    return ok && got(p, PLAN_QUEUE, wk->queue) && got(p, PLAN_TRIS, wk->arena.tris) &&
           got(p, PLAN_ATTRS, wk->arena.attrs) && got(p, PLAN_BINS, wk->bins.index) &&
           got(p, PLAN_OFFS, wk->offs) &&
           got(p, PLAN_BAND_OUT, wk->band_out) &&
           xform_verts_reserve(&wk->verts, p->row[PLAN_VERTS_FLOAT].units,
                               p->row[PLAN_VERTS_COLOUR].blocks > 0, a);
}

void render_clear_image(illum_renderer *r) {
    fb_clear_rows(&r->fb, r->fb.y0, r->fb.y0 + r->fb.height);
    memset(r->band_bg, 0, sizeof r->band_bg);
    memset(r->band_coloured, 0xff, sizeof r->band_coloured);
    size_t pixels = (size_t)r->desc.width * (size_t)r->desc.height;
    if (r->out_rgba) memset(r->out_rgba, 0, pixels * 4 * sizeof(float));
    for (size_t i = 0; r->out_z && i < pixels; i++) r->out_z[i] = INFINITY;
}

illum_result illum_renderer_create(const illum_renderer_desc *desc, illum_renderer **out) {
    assert(out);
    *out = NULL;
    illum_renderer_desc d = desc ? *desc : (illum_renderer_desc){0};
    illum_renderer_desc_defaults(&d);
    if (!desc_valid(&d, &d.logger)) return ILLUM_INVALID_ARGUMENT;
    if (!ILLUM_WITH_REFERENCE && d.reference) {
        illum_log(&d.logger, ILLUM_LOG_ERROR,
                  "renderer: no reference path in this build (ILLUM_NO_REFERENCE)");
        return ILLUM_UNSUPPORTED;
    }
    illum_footprint fp;
    footprint(&d, d.threads, NULL, &fp);
    if (d.memory_budget && fp.total > d.memory_budget) {
        illum_log(&d.logger, ILLUM_LOG_ERROR, "renderer: needs %zu bytes, the budget is %zu",
                  fp.total, d.memory_budget);
        return ILLUM_TOO_LARGE;
    }
    plan p;
    render_plan(&d, d.threads, NULL, &p);
    const illum_allocator *a = &d.allocator;
    illum_renderer *r = take(&p, PLAN_RENDERER, a);
    if (!r) return ILLUM_OUT_OF_MEMORY;
    memset(r, 0, sizeof *r);
    r->desc = d;
    r->mode = mode_of(d.shading, d.reference);
    r->n = d.ssaa, r->w = d.width * d.ssaa, r->h = d.height * d.ssaa;
    r->sz = sizes_of(&d);
    r->band_rows = r->sz.band_rows;
    for (r->tile_shift = 6; (r->w - 1) >> r->tile_shift >= 64;) r->tile_shift++;
    r->stream = FB_STREAM && r->n == 1 && !d.band_fn && !d.band_local &&
                (size_t)r->w * (size_t)r->h * 4 * sizeof(float) >= STREAM_BYTES;
    r->nbands = r->sz.nbands;
    r->flush_records = r->sz.arena * (size_t)d.threads;
    r->job_chunks = r->sz.job_chunks;
    fb_layout l = layout_of(&d);
    bool ok = pool_create(d.threads, a, &r->pool) == ILLUM_OK &&
              fb_init(&r->fb, r->w, d.band_local ? r->band_rows : r->h, &l, a) == ILLUM_OK &&
              got(&p, PLAN_CHUNKS, r->chunks = take(&p, PLAN_CHUNKS, a));
    if (ok) ok = got(&p, PLAN_OUT_RGBA, r->out_rgba = take(&p, PLAN_OUT_RGBA, a));
    if (ok) ok = got(&p, PLAN_OUT_Z, r->out_z = take(&p, PLAN_OUT_Z, a));
    if (ok) ok = got(&p, PLAN_BG_RGBA, r->bg_rgba = take(&p, PLAN_BG_RGBA, a));
    if (ok) ok = got(&p, PLAN_BG_Z, r->bg_z = take(&p, PLAN_BG_Z, a));
    if (ok) {
        r->nworkers = pool_workers(r->pool);
        ok = got(&p, PLAN_WORKERS, r->workers = take(&p, PLAN_WORKERS, a));
    }
    if (ok) {
        memset(r->workers, 0, sizeof(worker) * (size_t)r->nworkers);
        for (int w = 0; w < r->nworkers; w++) ok = worker_init(r, &p, &r->workers[w]) && ok;
    }
    if (!ok) {
        illum_renderer_destroy(r);
        return ILLUM_OUT_OF_MEMORY;
    }
    render_clear_image(r);
    if (r->bg_rgba) render_background(r, r->bg_rgba, r->bg_z, p.row[PLAN_BG_RGBA].units, false);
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
        illum_free(&a, wk->band_out);
#ifndef ILLUM_SMALL
        illum_free(&a, wk->band_vis);
#endif
    }
    illum_free(&a, r->out_rgba);
    illum_free(&a, r->out_z);
    illum_free(&a, r->bg_rgba);
    illum_free(&a, r->bg_z);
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
    assert(r);
    assert(scene);
    const illum_allocator *a = &r->desc.allocator;
    illum_footprint fp;
    footprint(&r->desc, r->nworkers, scene, &fp);
    if (r->desc.memory_budget && fp.total > r->desc.memory_budget) {
        illum_log(&r->desc.logger, ILLUM_LOG_ERROR,
                  "render: the scene needs %zu bytes (%zu vertices of its largest mesh), "
                  "the budget is %zu", fp.total, fp.vertices, r->desc.memory_budget);
        return ILLUM_TOO_LARGE;
    }
    plan p;
    render_plan(&r->desc, r->nworkers, scene, &p);
    if (!xform_verts_reserve(&r->shared, p.row[PLAN_SHARED_FLOAT].units,
                             p.row[PLAN_SHARED_COLOUR].blocks > 0, a))
        return ILLUM_OUT_OF_MEMORY;
    /* An arena of capacity 0 is one a failed reserve left in neither
     * layout: every arena is made again. */
    bool lost = false;
    for (int w = 0; w < r->nworkers; w++) lost = lost || r->workers[w].arena.cap == 0;
    if (p.tints != r->tints || p.tex != r->tex || lost) { /* the records' layout changes: new arenas */
        bool ok = true;
        for (int w = 0; w < r->nworkers; w++) {
            illum_free(a, r->workers[w].arena.attrs);
            r->workers[w].arena.attrs = ok ? take(&p, PLAN_ATTRS, a) : NULL;
            ok = ok && r->workers[w].arena.attrs;
        }
        for (int w = 0; w < r->nworkers; w++) r->workers[w].arena.cap = ok ? r->sz.arena : 0;
        if (!ok) return ILLUM_OUT_OF_MEMORY;
        r->tints = p.tints;
        r->tex = p.tex;
    }
    size_t n = p.row[PLAN_LIGHTS].units;
    if (n > r->light_cap) {
        illum_free(a, r->lights);
        illum_free(a, r->lights_d);
        r->lights = take(&p, PLAN_LIGHTS, a);
        r->lights_d = take(&p, PLAN_LIGHTS_D, a);
        r->light_cap = r->lights && r->lights_d ? n : 0;
        if (!r->light_cap) return ILLUM_OUT_OF_MEMORY;
    }
    return ILLUM_OK;
}

