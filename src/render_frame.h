/*
 * render_frame — the frame's private types and constants, shared by the
 * files of the frame stage:
 *
 *   render_plan.c  the memory plan (every buffer a renderer and a reserved
 *                  scene need), validation and defaults, create, reserve,
 *                  destroy;
 *   render_jobs.c  the work on the workers: vertex passes, setup chunks,
 *                  flushes (raster, resolve and lighting band by band; the
 *                  last one finishes each band: background, SSAA
 *                  downsampling, the band callback);
 *   render.c       the frame itself (illum_render), stage by stage.
 *
 * Work is split so that nothing depends on the number of workers: chunks
 * are fixed ranges of triangles, bands fixed ranges of rows, each band
 * takes the chunks in draw order, and a flush happens at the same chunk
 * whoever set it up. Images are bit-identical for any count.
 */
#ifndef ILLUM_RENDER_FRAME_H
#define ILLUM_RENDER_FRAME_H

#include "render.h"
#include "fb.h"
#include "light_queue.h"
#include "mode.h"
#include "pool.h"
#include "scene.h"
#include "setup.h"
#include "xform.h"

#include <stdatomic.h>
#include <time.h>

#define CHUNK_TRIS 4096          /* triangles a chunk (the unit of setup), at most */
#define JOB_CHUNKS 64            /* chunks a setup job */
#define ARENA_RECORDS (1u << 18) /* records a worker holds before a flush, by default */
#define MAX_CHUNKS 2048          /* chunks between flushes */
#define MAX_BANDS 128            /* bands are at least 16 rows, more on tall images */
#define STREAM_BYTES (8u << 20)  /* a colour plane this big is streamed (stream below) */
#define MAX_SIZE 16384
#define BIG_BATCH 64             /* big meshes whose vertices one pass transforms, at most */
#define BIG_BATCH_SIZE 4         /* the shared planes hold this many of the largest big
                                    mesh's vertices (or all big meshes', if fewer) */

/* The fixed sizes that follow from a descriptor. */
typedef struct sizes {
    size_t arena;         /* records a worker holds */
    uint32_t chunk_tris;  /* triangles a chunk: an arena holds four chunks' worst case */
    size_t chunk_records; /* the most records a chunk can make */
    size_t bins;          /* bins a worker holds: a chunk whose every record spans
                             every band, twice over */
    int band_rows, nbands;
    int bands_binned;     /* bands a record is binned to, at most: all, or (band_local) 1 */
    size_t max_chunks;    /* chunks between flushes (the chunk table) */
    size_t job_chunks;    /* chunks a setup job */
    uint32_t small_verts; /* a mesh up to chunk_tris triangles and this many
                             vertices is one chunk with its own vertices */
} sizes;

/* What each worker owns; each on its own cache lines (the counters below
 * are its alone, summed in gather_stats). */
typedef struct worker {
    _Alignas(ILLUM_ALIGN) light_queue *queue;
    xform_verts verts;   /* the vertices of the small mesh it is setting up */
    tri_arena arena;
    tri_bins bins;
    uint32_t *offs;      /* per chunk: nbands + 1 offsets into bins */
    size_t offs_count;
    float *band_out;     /* one band's pixels (band output with SSAA) */
#ifndef ILLUM_SMALL
    /* The visibility (depth, then id) of the band it draws, which stays in
     * cache from raster to finish (render_jobs.c's band_planes); NULL with
     * band_local, whose planes are one band's already. */
    void *band_vis;
#endif
    setup_stats setup;
    uint64_t fragments, covered, bands_empty;
    uint64_t lit;          /* Phong: pixels (samples) lit, at finish or, reference, at resolve */
    uint64_t vertices_lit; /* Gouraud: vertices lit in setup (those records use; face-lit ones) */
    uint64_t triangles_lit; /* flat: records lit in setup */
    double t_xform, t_setup, t_raster, t_resolve, t_finish;
    illum_result error;
} worker;

/* A chunk: triangles [first, end) of a mesh; a small mesh is one chunk
 * that transforms its own vertices, a big mesh's chunks read them from the
 * shared planes (big: its entry in the batch). */
typedef struct chunk {
    uint32_t mesh, first, end;
    bool own_vertices;
    int big;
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
    bool tints;          /* Phong with vertex colours: records carry them */
    bool tex;            /* textured materials: records carry attr_tex */
    sizes sz;
    float *out_rgba, *out_z; /* with SSAA: the pixels (rgba NULL with band output) */
    float *bg_rgba, *bg_z;   /* band output: a band of background pixels, handed
                                over for every band nothing is drawn in */
    worker *workers;
    xform_verts shared;  /* the vertices of the batch of big meshes being set up */
    light_src *lights;
    light_src_d *lights_d;
    size_t light_cap;
    light_kernel kernel;
    illum_stats stats;
    uint32_t *ids;       /* render_keep_ids: record ids before resolve */
    /* Resolve and finish write the colour plane with streaming stores
     * (fb.h): it is the frame's own (no SSAA, no band output) and at least
     * STREAM_BYTES, more than a cache keeps (render_set_stream in tests). */
    bool stream;
    size_t flush_records, job_chunks; /* FLUSH/JOB sizes, smaller in tests */
    /* the bounding sphere of scene bounds_id in state bounds_version (0: none) */
    unsigned bounds_id, bounds_version;
    double bounds_centre[3], bounds_radius;
    /* the frame in flight */
    const illum_scene *scene;
    xform_view view;
    light_env env;
    chunk *chunks;       /* since the last flush, in draw order */
    size_t chunk_count, job_first;
    /* The batch of big meshes whose vertices are in shared, one after the
     * other from base on; the first big_done of them are transformed. Big
     * meshes are batched so that one pass transforms many (a frame of many
     * big meshes made two short passes of each). */
    struct big_mesh {
        uint32_t mesh;
        size_t base;
        xform_mesh xm;
    } big[BIG_BATCH];
    int big_count, big_done;
    size_t big_vertices;
    atomic_size_t next;
    /* Per band: something is drawn in it this frame; its output rows hold
     * the background already (the last frame drew nothing there either),
     * so an empty band costs nothing. */
    bool band_drawn[MAX_BANDS], band_bg[MAX_BANDS];
    /* Per band, a bit a tile of 2^tile_shift columns of the planes (at
     * most 64 tiles a row): used, its visibility cleared this frame (a
     * record's box reaches it), and only those tiles are resolved and
     * finished; coloured, its colour planes may hold something other than
     * the background (from the last frame, or not written yet), so that a
     * tile neither drawn now nor coloured costs nothing. */
    uint64_t band_used[MAX_BANDS], band_coloured[MAX_BANDS];
    int tile_shift;
    /* The bands this frame's flushes draw: all, or (band_local) the one
     * whose rows the planes hold; setup keeps records touching them. */
    int band_lo, band_hi;
    bool stale;          /* the arenas hold flushed records, dropped before setup */
};

/* ---- The memory plan (render_plan.c) -------------------------------------
 *
 * Every buffer a renderer and a reserved scene hold, one row each: who owns
 * it (the renderer, or each worker one), when it is allocated (create, or
 * reserve for what a scene adds), the footprint term it counts in, and its
 * size — blocks of units × unit_bytes. illum_renderer_footprint sums the
 * rows; create and reserve allocate each block from its row; test_memory
 * checks the allocator hooks see exactly these blocks. A block of 0 bytes
 * is not allocated. */
typedef enum plan_id {
    /* create, the renderer's */
    PLAN_RENDERER, PLAN_POOL, PLAN_DEPTH, PLAN_ID, PLAN_RGBA, PLAN_Z,
    PLAN_CHUNKS, PLAN_OUT_RGBA, PLAN_OUT_Z, PLAN_BG_RGBA, PLAN_BG_Z, PLAN_WORKERS,
    /* create, each worker's */
    PLAN_QUEUE, PLAN_TRIS, PLAN_ATTRS, PLAN_BINS, PLAN_OFFS, PLAN_BAND_OUT,
#ifndef ILLUM_SMALL /* the small build draws in the frame's planes */
    PLAN_BAND_VIS,
#endif
    PLAN_VERTS_FLOAT, PLAN_VERTS_COLOUR, PLAN_VERTS_INT, PLAN_VERTS_BYTE,
    /* reserve: what a scene adds */
    PLAN_SHARED_FLOAT, PLAN_SHARED_COLOUR, PLAN_SHARED_INT, PLAN_SHARED_BYTE,
    PLAN_LIGHTS, PLAN_LIGHTS_D,
    PLAN_COUNT
} plan_id;

typedef enum plan_owner { PLAN_OWNER_RENDERER, PLAN_OWNER_WORKER } plan_owner;
typedef enum plan_life { PLAN_LIFE_CREATE, PLAN_LIFE_RESERVE } plan_life;
/* The illum_footprint term a buffer counts in. */
typedef enum plan_term { PLAN_TERM_PIXEL, PLAN_TERM_RECORD, PLAN_TERM_VERTEX, PLAN_TERM_FIXED } plan_term;

typedef struct plan_row {
    const char *name;
    plan_owner owner;
    plan_life life;
    plan_term term;
    size_t units, unit_bytes, blocks; /* a block is units × unit_bytes */
} plan_row;

typedef struct plan {
    plan_row row[PLAN_COUNT];
    int workers;
    size_t pixels, records, vertices; /* the footprint's units */
    bool tints;                       /* the scene's records carry vertex colours */
    bool tex;                         /* and attr_tex (textured materials) */
} plan;

/* The plan of desc (valid, defaults applied) with nworkers workers and
 * scene (NULL: what create allocates). */
void render_plan(const illum_renderer_desc *desc, int nworkers, const illum_scene *scene, plan *out);

static inline size_t plan_block(const plan *p, plan_id id) {
    return p->row[id].units * p->row[id].unit_bytes;
}

static inline double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* A mesh set up as one chunk with its own vertices (a worker's), rather
 * than from the shared vertex planes. */
static inline bool render_small_mesh(const sizes *z, const scene_mesh *m) {
    return m->triangle_count <= z->chunk_tris && m->vertex_count <= z->small_verts;
}

/* render_plan.c */
/* An empty image (after create, or a failed frame). */
void render_clear_image(illum_renderer *r);

/* render_jobs.c: the jobs, and the chunk queue that feeds them */
/* n pixels of background, as the finished image has it where nothing is
 * drawn (SSAA: the mean of samples of background), into rgba and z (+inf;
 * unless NULL). */
void render_background(const illum_renderer *r, float *rgba, float *z, size_t n, bool stream);
/* Adds big mesh i (matrices xm) to the batch, setting up what is queued
 * first when the batch is full; then queues its chunks. */
illum_result render_queue_big(illum_renderer *r, uint32_t i, const xform_mesh *xm);
/* Queues triangles [first, end) of mesh as a chunk (own: a small mesh with
 * its own vertices); sets up and flushes as the queue fills. */
illum_result render_queue_chunk(illum_renderer *r, uint32_t mesh, uint32_t first, uint32_t end,
                                bool own);
/* Sets up every queued chunk, flushing whenever a worker runs out of room. */
illum_result render_setup_queued(illum_renderer *r);
/* Rasterises, resolves and lights the chunks set up so far, then drops
 * them; the last flush of a frame also finishes every band (background,
 * SSAA, the band callback). */
void render_flush(illum_renderer *r, bool last);
/* Drops every record the arenas hold. */
void render_drop_records(illum_renderer *r);
size_t render_pending_records(const illum_renderer *r);

#endif
