/*
 * render_jobs — the frame's work on the workers (see render_frame.h):
 *
 *   vertices  a big mesh's vertices, split evenly;
 *   setup     chunks of triangles in draw order → records in each worker's
 *             fixed arena, binned to bands of rows (flat: face lighting;
 *             Gouraud: the vertices the records use);
 *   flush     band by band, chunks in draw order → the worker's own
 *             visibility planes of a band (in cache from raster to finish),
 *             then resolve: interpolation and (Phong) lighting of each
 *             visible pixel straight into the colour plane (a small
 *             record's pixels together, the others run by run; the frame's
 *             plane with streaming stores, fb.h); a band no record touches
 *             is not visited, and within a band only the tiles of 64
 *             columns that records reach are cleared (as they are first
 *             reached) and resolved; a band drawn in more than one flush
 *             of a frame keeps its visibility in the frame's planes;
 *             … setup and flush repeat whenever an arena fills, so memory
 *             does not grow with the scene (llvmpipe flushes its bins
 *             alike) …
 *   finish    in the last flush, band by band: the background where nothing
 *             is drawn; the band goes to the image or to the band callback
 *             (SSAA: downsampled first). An empty band whose output rows
 *             hold the background from the last frame costs nothing, and
 *             so does a tile of a drawn band that neither this frame nor
 *             the last drew in.
 */
#include "render_frame.h"
#include "raster.h"
#include "shade.h"

#include <math.h>
#include <string.h>


/* Transforms vertices [first, end) of mesh m; Gouraud lights them in setup,
 * as records need them (setup.h). */
static void vertex_work(illum_renderer *r, const scene_mesh *m, const xform_mesh *xm, xform_verts *v,
                        uint32_t first, uint32_t end) {
    xform_vertices(&r->view, xm, m, first, end, v);
    if (r->mode->light_at == MODE_LIGHT_VERTEX) /* plain bytes until setup shares them */
        for (int k = 0; k < XFORM_COLOUR_PLANES; k++)
            memset((void *)(v->lit[k] + first), XFORM_UNLIT, end - first);
}

/* The shared planes from vertex base on: a big mesh's own view of them. */
static xform_verts planes_from(const xform_verts *v, size_t base) {
    xform_verts s = *v;
    float **f[XFORM_FLOAT_PLANES] = {&s.vx, &s.vy, &s.vz, &s.nx, &s.ny, &s.nz, &s.d, &s.w};
    for (int k = 0; k < XFORM_FLOAT_PLANES; k++) *f[k] += base;
    for (int k = 0; k < XFORM_COLOUR_PLANES; k++)
        if (s.col[k]) s.col[k] += 3 * base, s.lit[k] += base;
    s.sx += base, s.sy += base, s.code += base, s.normal_ok += base;
    s.cap -= base;
    return s;
}

/* The vertices of the batch's big meshes not yet transformed, as one range
 * split evenly over the workers. */
static void job_vertices(void *arg, int w) {
    illum_renderer *r = arg;
    worker *wk = &r->workers[w];
    const size_t from = r->big[r->big_done].base, n = r->big_vertices - from;
    const size_t lo = from + n * (size_t)w / (size_t)r->nworkers;
    const size_t hi = from + n * (size_t)(w + 1) / (size_t)r->nworkers;
    double t0 = now_ms();
    for (int k = r->big_done; k < r->big_count; k++) {
        const struct big_mesh *b = &r->big[k];
        const scene_mesh *m = &r->scene->meshes[b->mesh];
        size_t first = lo > b->base ? lo - b->base : 0, end = hi - b->base;
        if (hi <= b->base) break;
        if (end > m->vertex_count) end = m->vertex_count;
        if (first >= end) continue;
        xform_verts v = planes_from(&r->shared, b->base);
        vertex_work(r, m, &b->xm, &v, (uint32_t)first, (uint32_t)end);
    }
    wk->t_xform += now_ms() - t0;
}

static int band_end(const illum_renderer *r, int y0) {
    int y1 = y0 + r->band_rows;
    return y1 > r->h ? r->h : y1;
}

/* band_local: of the records from first on, those touching the rows of
 * the bands drawn (band_lo … band_hi), cut to those rows and moved up in
 * order; the others dropped. A record cut to fewer rows covers the same
 * pixels of them (raster.h: the rows are the walk's bounds). */
static void keep_window(const illum_renderer *r, tri_arena *a, size_t first) {
    const int32_t y0 = r->band_lo * r->band_rows, y1 = band_end(r, (r->band_hi - 1) * r->band_rows);
    const size_t stride = mode_attr_size(r->mode, r->tints, r->tex);
    size_t k = first;
    for (size_t i = first; i < a->count; i++) {
        tri t = a->tris[i];
        t.row0 = t.row0 > y0 ? t.row0 : y0, t.row1 = t.row1 < y1 ? t.row1 : y1;
        if (t.row0 >= t.row1) continue;
        a->tris[k] = t;
        if (k != i) memcpy(a->attrs + k * stride, a->attrs + i * stride, stride);
        k++;
    }
    a->count = k;
}

static illum_result setup_chunk(illum_renderer *r, int w, chunk *c) {
    worker *wk = &r->workers[w];
    const scene_mesh *m = &r->scene->meshes[c->mesh];
    xform_mesh own;
    const xform_mesh *xm;
    xform_verts big;
    const xform_verts *v;
    double t0 = now_ms();
    if (c->own_vertices) {
        xform_mesh_init(&r->view, m, &own);
        vertex_work(r, m, &own, &wk->verts, 0, m->vertex_count);
        xm = &own, v = &wk->verts;
    } else {
        big = planes_from(&r->shared, r->big[c->big].base);
        xm = &r->big[c->big].xm, v = &big;
    }
    double t1 = now_ms();
    setup_ctx sc = {.view = &r->view, .mode = r->mode, .tints = r->tints, .tex = r->tex,
                    .materials = r->scene->materials,
                    .queue = wk->queue, .alloc = &r->desc.allocator, .out = &wk->arena,
                    .isa = r->kernel.isa, .light_vertices = r->mode->light_at == MODE_LIGHT_VERTEX,
                    .worker = w, .shared_vertices = !c->own_vertices};
    c->worker = w;
    c->rec_first = wk->arena.count;
    const uint64_t before = wk->queue->evaluated;
    illum_result res = setup_triangles(&sc, m, xm, v, c->first, c->end);
    light_queue_flush(wk->queue);
    /* the points setup lit: flat, one a record; Gouraud, the vertices its
     * records use (those without vertex normals, a record's own three) */
    uint64_t lit = wk->queue->evaluated - before;
    if (r->mode->light_at == MODE_LIGHT_FACE) wk->triangles_lit += lit;
    else wk->vertices_lit += lit;
    if (r->desc.band_local) keep_window(r, &wk->arena, c->rec_first);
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
           wk->bins.cap - wk->bins.count >= r->sz.chunk_records * (size_t)r->sz.bands_binned;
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

/* Calls visit for every record binned to band b, chunk by chunk in draw
 * order (chunks [0, job_first) are set up). */
typedef void (*record_visit)(void *ctx, const tri *t, const void *attrs, uint32_t id);

static void band_records(const illum_renderer *r, size_t b, record_visit visit, void *ctx) {
    const size_t stride = mode_attr_size(r->mode, r->tints, r->tex);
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
    const illum_renderer *r;
    uint64_t *used; /* the band's used tiles (render_frame.h) */
    fb *fb;
    raster_fn raster; /* the walk on the kernel's ISA */
    int y0, y1;
    uint64_t fragments;
    uint64_t lit; /* reference Phong: pixels lit in double at resolve */
    const shade_ctx *sc;
    shade_record_fn resolve_record; /* shade_resolve_record on the kernel's ISA */
} band_pass;

/* ---- Tiles (render_frame.h: band_used, band_coloured) ---- */

#ifndef ILLUM_SMALL
/* The first column of tile k (past the last tile: the width). */
static int tile_x(const illum_renderer *r, int k) {
    const int x = k << r->tile_shift;
    return x < r->w ? x : r->w;
}

/* The tiles columns [c0, c1) reach (c0 < c1). */
static uint64_t tiles_of(const illum_renderer *r, int c0, int c1) {
    return (~0ull >> (63 - ((c1 - 1) >> r->tile_shift))) & (~0ull << (c0 >> r->tile_shift));
}

/* The lowest set bit of m ≠ 0. */
static int lowest_bit(uint64_t m) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(m);
#else
    int n = 0;
    for (; !(m & 1u); m >>= 1) n++;
    return n;
#endif
}

/* The next run of tiles of mask from tile *k on, as columns [*x0, *x1);
 * false when there is none. */
static bool next_run(const illum_renderer *r, uint64_t mask, int *k, int *x0, int *x1) {
    const uint64_t rest = *k < 64 ? mask >> *k : 0;
    if (!rest) return false;
    const int lo = *k + lowest_bit(rest);
    const uint64_t gap = ~(mask >> lo); /* its lowest bit: the end of the run */
    *k = gap ? lo + lowest_bit(gap) : 64;
    *x0 = tile_x(r, lo), *x1 = tile_x(r, *k);
    return true;
}
#define TILED 1
#else
/* The small build (issue 16): one tile the whole width, in less code (a
 * drawn band's one tile is used, so no tile is ever coloured and unused). */
#define TILED 0
static uint64_t tiles_of(const illum_renderer *r, int c0, int c1) {
    (void)r, (void)c0, (void)c1;
    return 1;
}

static bool next_run(const illum_renderer *r, uint64_t mask, int *k, int *x0, int *x1) {
    if (*k || !(mask & 1)) return false;
    *k = 1, *x0 = 0, *x1 = r->w;
    return true;
}
#endif

/* A record's tiles are cleared before it is walked, the first time one is
 * reached this frame. */
static void raster_record(void *ctx, const tri *t, const void *attrs, uint32_t id) {
    band_pass *p = ctx;
    (void)attrs;
    if (t->col0 >= t->col1) return;
    const uint64_t fresh = tiles_of(p->r, t->col0, t->col1) & ~*p->used;
    if (fresh) {
        for (int k = 0, x0, x1; next_run(p->r, fresh, &k, &x0, &x1);)
            fb_clear_visibility(p->fb, p->y0, p->y1, x0, x1);
        *p->used |= fresh;
    }
    p->fragments += p->raster(t, id, p->y0, p->y1, p->fb);
}

/* Small records resolve in record order (their boxes are cheap to walk);
 * what is left, shade_resolve takes row by row. */
static void resolve_record(void *ctx, const tri *t, const void *attrs, uint32_t id) {
    band_pass *p = ctx;
    if ((t->col1 - t->col0) * (t->row1 - t->row0) <= SHADE_RECORD_PIXELS)
        p->lit += p->resolve_record(p->sc, p->fb, t, attrs, id, p->y0, p->y1);
}

/* Does any chunk set up since the last flush have a record in band b? */
static bool band_has_records(const illum_renderer *r, size_t b) {
    for (size_t c = 0; c < r->job_first; c++) {
        const chunk *ch = &r->chunks[c];
        const uint32_t *offs = r->workers[ch->worker].offs + ch->offs;
        if (offs[b] < offs[b + 1]) return true;
    }
    return false;
}

#ifndef ILLUM_SMALL /* render_keep_ids: not in the small build */
/* For tests (render_keep_ids): band b's record ids before resolve. */
static void keep_ids(illum_renderer *r, const fb *f, int b, int y0, int y1) {
    size_t i0 = (size_t)y0 * (size_t)r->w, n = (size_t)(y1 - y0) * (size_t)r->w;
    memset(r->ids + i0, 0xff, sizeof(uint32_t) * n); /* FB_EMPTY */
    if (!r->band_drawn[b]) return;
    for (int k = 0, x0, x1; next_run(r, r->band_used[b], &k, &x0, &x1);)
        for (int y = y0; y < y1; y++)
            memcpy(r->ids + (size_t)y * (size_t)r->w + (size_t)x0, f->id + fb_row(f, y) + x0,
                   sizeof(uint32_t) * (size_t)(x1 - x0));
}
#endif

/* r->stream, known false where there are no streaming stores (fb.h). */
#define STREAM(r) (FB_STREAM && (r)->stream)

/* The planes band b (rows [y0, y1)) is drawn in: the frame's colour and Z,
 * with the worker's own visibility of a band (band_vis) — kept in cache
 * from raster to finish instead of streaming a frame-sized depth and id
 * through memory — when the band is drawn in one flush, the frame's last;
 * else the frame's visibility, which holds a band from flush to flush. */
static fb *band_planes(illum_renderer *r, const worker *wk, bool last, int b, int y0, int y1, fb *own) {
#ifdef ILLUM_SMALL /* the frame's */
    (void)wk, (void)last, (void)b, (void)y0, (void)y1, (void)own;
    return &r->fb;
#else
    if (!wk->band_vis || !last || r->band_drawn[b]) return &r->fb;
    const size_t row = fb_row(&r->fb, y0), n = (size_t)r->w * (size_t)r->band_rows;
    *own = r->fb;
    own->height = y1 - y0, own->y0 = y0;
    own->depth = wk->band_vis, own->id = (uint32_t *)(own->depth + n);
    own->rgba += 4 * row;
    if (own->z) own->z += row;
    return own;
#endif
}

/* Band b of this flush in the planes f (band_planes): raster its records,
 * then resolve and light them. */
static void draw_band(illum_renderer *r, worker *wk, const shade_ctx *sc, fb *f, int b, int y0, int y1) {
    band_pass p = {.r = r, .used = &r->band_used[b], .fb = f, .raster = raster_for(r->kernel.isa),
                   .y0 = y0, .y1 = y1, .sc = sc, .resolve_record = shade_record_resolver(r->kernel.isa)};
    double t0 = now_ms();
    const bool any = band_has_records(r, (size_t)b);
    if (any && !r->band_drawn[b]) {
        r->band_used[b] = 0; /* its tiles cleared as records reach them */
        r->band_drawn[b] = true;
        r->band_bg[b] = false;
    }
    if (any) band_records(r, (size_t)b, raster_record, &p);
    double t1 = now_ms();
#ifndef ILLUM_SMALL
    if (r->ids) keep_ids(r, f, b, y0, y1);
#endif
    if (any) {
        const uint64_t before = wk->queue->evaluated;
        band_records(r, (size_t)b, resolve_record, &p);
        for (int k = 0, x0, x1; next_run(r, r->band_used[b], &k, &x0, &x1);)
            p.lit += shade_resolve(sc, f, y0, y1, x0, x1);
        light_queue_flush(wk->queue);
        wk->lit += p.lit + (wk->queue->evaluated - before);
    }
    wk->fragments += p.fragments;
    wk->t_raster += t1 - t0;
    wk->t_resolve += now_ms() - t1;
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
                    const float *zr = r->fb.z + fb_row(&r->fb, y0 + py * n + j) + (size_t)px * n;
                    for (int i = 0; i < n; i++) near = zr[i] < near ? zr[i] : near;
                }
            }
            float *o = rgba + ((size_t)py * W + px) * 4;
            for (int c = 0; c < 4; c++) o[c] = sum[c] * inv;
            if (z) z[(size_t)py * W + px] = near;
        }
}

/* Downsample's mean of n × n samples of background, so that an empty band
 * of an SSAA image has the bits a drawn band's background has. */
void render_background(const illum_renderer *r, float *rgba, float *z, size_t n, bool stream) {
    const float *bg = r->desc.background, inv = 1.0f / (float)(r->n * r->n);
    float px[3]; /* A: the mean of zeros, 0 */
    for (int c = 0; c < 3; c++) {
        float sum = 0.0f;
        for (int k = 0; k < r->n * r->n; k++) sum += bg[c];
        px[c] = r->n > 1 ? sum * inv : sum;
    }
    shade_background(px, rgba, z, n, stream);
}

/* The end of band b in the last flush (drawn in the planes f): the
 * background where nothing is drawn, SSAA's downsampling, the band
 * callback. */
static void finish_band(illum_renderer *r, worker *wk, fb *f, int b, int y0, int y1) {
    const illum_renderer_desc *d = &r->desc;
    const size_t W = (size_t)d->width, row0 = fb_row(&r->fb, y0);
    const int p0 = y0 / r->n, p1 = y1 / r->n; /* the band's pixels: rows [p0, p1) */
    const size_t pixels = (size_t)(p1 - p0) * W;
    const float *pix, *pz;
    if (r->band_drawn[b]) {
        /* used tiles finished, the other coloured ones made background */
        const uint64_t used = r->band_used[b];
        uint64_t covered = 0;
        for (int k = 0, x0, x1; next_run(r, used, &k, &x0, &x1);)
            covered += shade_finish(f, d->background, y0, y1, x0, x1, STREAM(r));
        for (int k = 0, x0, x1; TILED && next_run(r, r->band_coloured[b] & ~used, &k, &x0, &x1);)
            for (int y = y0; y < y1; y++) {
                const size_t i = fb_row(&r->fb, y) + (size_t)x0;
                shade_background(d->background, r->fb.rgba + 4 * i, r->fb.z ? r->fb.z + i : NULL,
                                 (size_t)(x1 - x0), STREAM(r));
            }
        if (TILED) r->band_coloured[b] = d->band_local ? ~0ull : used; /* band_local: the next band's rows */
        wk->covered += covered;
        wk->bands_empty += covered == 0;
        pix = r->fb.rgba + 4 * row0, pz = r->fb.z ? r->fb.z + row0 : NULL;
        if (r->n > 1) {
            float *dst = d->band_fn ? wk->band_out : r->out_rgba + (size_t)p0 * W * 4;
            float *zdst = r->out_z ? r->out_z + (size_t)p0 * W : NULL;
            downsample(r, y0, y1, pix, dst, zdst);
            pix = dst, pz = zdst;
        }
    } else {
        wk->bands_empty++;
        if (r->bg_rgba) { /* band output: the prepared band */
            pix = r->bg_rgba, pz = r->bg_z;
        } else {
            float *rgba = r->n > 1 ? r->out_rgba + (size_t)p0 * W * 4 : r->fb.rgba + 4 * row0;
            float *z = r->n > 1 ? r->out_z : r->fb.z;
            if (z) z += r->n > 1 ? (size_t)p0 * W : row0;
            if (!r->band_bg[b]) {
                render_background(r, rgba, z, pixels, STREAM(r));
                r->band_bg[b] = !d->band_local; /* its planes hold the next band's rows */
            }
            if (TILED && r->n == 1 && !d->band_local) r->band_coloured[b] = 0; /* rgba: the planes' rows */
            pix = rgba, pz = z;
        }
    }
    if (d->band_fn) {
        illum_image band = {.width = d->width, .height = p1 - p0, .rgba = pix, .depth = pz};
        d->band_fn(d->band_user, &band, p0, p1);
    }
}

/* Bands taken in turn: draw what this flush binned to each; the last flush
 * also finishes it. */
static void job_bands(illum_renderer *r, int w, bool last) {
    worker *wk = &r->workers[w];
    shade_ctx sc = {.mode = r->mode, .resolve = shade_resolver(r->mode, r->kernel.isa),
                    .tints = r->tints, .tex = r->tex, .materials = r->scene->materials,
                    .textures = r->scene->textures, .env = &r->env, .queue = wk->queue,
                    .stream = STREAM(r)};
    wk->queue->stream = STREAM(r);
    tri_arena arenas[POOL_MAX_WORKERS];
    for (int k = 0; k < r->nworkers; k++) arenas[k] = r->workers[k].arena;
    sc.arenas = arenas;
    for (;;) {
        size_t b = (size_t)r->band_lo + atomic_fetch_add(&r->next, 1);
        if (b >= (size_t)r->band_hi) break;
        int y0 = (int)b * r->band_rows, y1 = band_end(r, y0);
        fb own, *f = band_planes(r, wk, last, (int)b, y0, y1, &own);
        draw_band(r, wk, &sc, f, (int)b, y0, y1);
        if (last) {
            double t0 = now_ms();
            finish_band(r, wk, f, (int)b, y0, y1);
            wk->t_finish += now_ms() - t0;
        }
    }
    fb_stream_fence(); /* the bands' pixels, before another thread reads them */
}

static void job_flush(void *arg, int w) { job_bands(arg, w, false); }
static void job_last_flush(void *arg, int w) { job_bands(arg, w, true); }

static void run(illum_renderer *r, pool_job job) {
    atomic_store(&r->next, 0);
    pool_run(r->pool, job, r);
}

static illum_result worker_errors(illum_renderer *r) {
    for (int w = 0; w < r->nworkers; w++)
        if (r->workers[w].error != ILLUM_OK) return r->workers[w].error;
    return ILLUM_OK;
}


size_t render_pending_records(const illum_renderer *r) {
    size_t n = 0;
    for (int w = 0; w < r->nworkers; w++) n += r->workers[w].arena.count;
    return n;
}

/* The chunks queued but not set up move to the front. */
void render_flush(illum_renderer *r, bool last) {
    run(r, last ? job_last_flush : job_flush);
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

void render_drop_records(illum_renderer *r) {
    for (int w = 0; w < r->nworkers; w++) {
        worker *wk = &r->workers[w];
        wk->arena.count = wk->bins.count = wk->offs_count = 0;
    }
    r->stale = false;
}

illum_result render_setup_queued(illum_renderer *r) {
    if (r->big_done < r->big_count) { /* the queued big chunks' vertices first */
        run(r, job_vertices);
        r->big_done = r->big_count;
    }
    while (r->job_first < r->chunk_count) {
        if (r->stale) render_drop_records(r);
        run(r, job_setup);
        size_t taken = atomic_load(&r->next), left = r->chunk_count - r->job_first;
        r->job_first += taken < left ? taken : left;
        illum_result res = worker_errors(r);
        if (res != ILLUM_OK) return res;
        if (r->job_first < r->chunk_count || any_worker_full(r) ||
            render_pending_records(r) >= r->flush_records)
            render_flush(r, false);
    }
    return ILLUM_OK;
}

illum_result render_queue_chunk(illum_renderer *r, uint32_t mesh, uint32_t first, uint32_t end,
                                bool own) {
    r->chunks[r->chunk_count++] = (chunk){.mesh = mesh, .first = first, .end = end, .own_vertices = own,
                                          .big = own ? -1 : r->big_count - 1};
    illum_result res = ILLUM_OK;
    if (r->chunk_count - r->job_first >= r->job_chunks) res = render_setup_queued(r);
    if (res == ILLUM_OK && r->chunk_count >= r->sz.max_chunks - r->job_chunks) render_flush(r, false);
    return res;
}


illum_result render_queue_big(illum_renderer *r, uint32_t i, const xform_mesh *xm) {
    const scene_mesh *m = &r->scene->meshes[i];
    if (r->big_count == BIG_BATCH || r->big_vertices + m->vertex_count > r->shared.cap) {
        /* the batch is full: set up what uses it, then start another */
        illum_result res = render_setup_queued(r);
        if (res != ILLUM_OK) return res;
        r->big_count = r->big_done = 0;
        r->big_vertices = 0;
    }
    r->big[r->big_count++] = (struct big_mesh){.mesh = i, .base = r->big_vertices, .xm = *xm};
    r->big_vertices += m->vertex_count;
    const uint32_t ct = r->sz.chunk_tris;
    illum_result res = ILLUM_OK;
    for (uint32_t t = 0; t < m->triangle_count && res == ILLUM_OK; t += ct)
        res = render_queue_chunk(r, i, t, m->triangle_count - t > ct ? t + ct : m->triangle_count, false);
    return res;
}
