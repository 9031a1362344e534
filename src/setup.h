/*
 * setup — from transformed triangles to self-contained triangle records,
 * the seam between setup and raster.
 *
 * In:  a range of one mesh's triangles and its transformed vertices
 *      (xform.h: view and clip positions, outcodes, and the snapped image
 *      position of every vertex that needs no clipping).
 * Out: tri records appended to an arena (raster reads only these) and,
 *      beside each, the attributes the shading mode reads — nothing else.
 *
 * Per triangle: reject it when a vertex is not finite (SHADING.md §6) or
 * all three are outside one frustum plane; a triangle inside the near and
 * far planes and the guard band takes the fast path (its vertices were
 * projected once, in xform); any other is clipped (clip.h). Then cull
 * (back face of a single-sided material, zero area, no pixel centre),
 * orient every record the same way, rotate it canonically (the vertex of
 * least (y, x) first), set up the depth plane and gather the attributes.
 * Rejection and the cull of the fast path run VI_LANES triangles at a
 * time on the renderer's ISA (setup_kernel.h); what they keep, one record
 * at a time, here.
 * Flat colours, the Gouraud colours of the vertices records use and those
 * of triangles without usable vertex normals are queued to the lighting
 * kernel here, and, for a textured material, the split light of SHADING.md
 * §10 (flat at P_f, Gouraud at each record vertex) with its uv planes (and
 * Phong's tangents) in attr_tex.
 */
#ifndef ILLUM_SETUP_H
#define ILLUM_SETUP_H

#include "fixed.h"
#include "light_queue.h"
#include "mode.h"
#include "xform.h"

/* Fixed point and the guard band: fixed.h (FIXED_ORDER, GUARD_PIXELS). */

/* What raster needs, and nothing else. Counter-clockwise in NDC, that is
 * edge(v0, v1, v2) < 0 in image coordinates; v0 has the least (y, x). */
typedef struct tri {
    int32_t x[3], y[3];    /* snapped image coordinates, fixed point */
    int32_t row0, row1;    /* pixel rows [row0, row1) it may cover, inside the image */
    int32_t col0, col1;    /* and columns [col0, col1) */
    float z0, zdx, zdy;    /* depth d = z0 + zdx·(px − x0) + zdy·(py − y0), pixels */
} tri;

/* The attributes of a record, per vertex in the record's order; one layout
 * a mode, holding only what that mode reads. 1 / w_clip gives the
 * perspective-correct weights; zv (positive view depth) the Z plane. */
typedef struct attr_phong {
    float inv_w[3];
    float pos[3][3];  /* view-space position (Z: −pos.z) */
    float nrm[3][3];  /* view-space unit normal, flipped on a back face */
    uint32_t material;
} attr_phong;

typedef struct attr_gouraud {
    float inv_w[3];
    float col[3][3];  /* vertex colours */
    float zv[3];
} attr_gouraud;

typedef struct attr_flat {
    float inv_w[3];
    float col[3];     /* the triangle's colour */
    float zv[3];
} attr_flat;

/* Phong with vertex colours: after the attr_phong of a record, the colour
 * (COLOR_0) at each of its vertices, float[3][3]. */
static inline float (*attr_tints(void *phong_attrs))[3] {
    return (float (*)[3])((unsigned char *)phong_attrs + sizeof(attr_phong));
}

/* What a record of a textured material carries besides its mode's
 * attributes (SHADING.md §10), after them and the tints, in every record
 * of a scene that has textured materials (mode_attr_size); a record of an
 * untextured material sets only material, to ATTR_UNTEXTURED, and is
 * resolved as in a scene without textures. */
#define ATTR_UNTEXTURED UINT32_MAX
typedef struct attr_tex {
    uint32_t material;   /* the record's material, or ATTR_UNTEXTURED */
    float dey[3];        /* the edge functions' steps by one pixel in y (interp.h) */
    float uv[2][3][2];   /* TEXCOORD_0, _1 at each vertex ((0, 0) where the mesh has none) */
    union {
        struct {         /* Phong */
            float tan[3][4]; /* view-space tangent (xyz) and handedness w */
            bool has_tan;    /* the mesh has TANGENT (else normal maps are ignored) */
        } phong;
        struct {         /* Gouraud at each vertex, flat in [0]: the light without the material */
            float d[3][3];    /* Σ_i D_i = Σ_i I_i max(N·L_i, 0) */
            float s[3][3];    /* Σ_i S_i = Σ_i I_i s_i^n, n untextured */
            float tint[3][3]; /* COLOR_0 (flat: the mean), or 1 */
        } split;
    };
} attr_tex;

/* The attr_tex of a record's attributes, offset bytes in (mode_attr_size
 * without it). */
static inline attr_tex *attr_tex_at(const void *attrs, size_t offset) {
    return (attr_tex *)((unsigned char *)attrs + offset);
}

/* A record's id in the visibility buffer: its worker and its index in
 * that worker's arena. Arenas are flushed long before 2^27 records. */
#define RECORD_INDEX_BITS 27
#define RECORD_MAX ((1u << RECORD_INDEX_BITS) - 1)

static inline uint32_t record_id(int worker, size_t index) {
    return ((uint32_t)worker << RECORD_INDEX_BITS) | (uint32_t)index;
}

/* Records of one worker, grown as needed (ids are indices, never pointers). */
typedef struct tri_arena {
    tri *tris;
    unsigned char *attrs; /* count × mode_attr_size(mode, tints, tex) */
    size_t count, cap;
} tri_arena;

void tri_arena_free(tri_arena *a, const illum_allocator *al);

/* What setup removed, per worker. */
typedef struct setup_stats {
    uint64_t front;      /* records written */
    uint64_t nonfinite;  /* triangles with a non-finite vertex */
    uint64_t outside;    /* wholly outside one frustum plane, or clipped away */
    uint64_t back;       /* back faces of single-sided materials */
    uint64_t empty;      /* zero area, or no pixel centre */
    uint64_t clipped;    /* triangles that went through the clipper */
} setup_stats;

typedef struct setup_ctx {
    const xform_view *view;
    const mode_row *mode;        /* the row whose writer fills the attributes */
    bool tints;                  /* Phong records carry vertex colours */
    bool tex;                    /* records carry attr_tex (the scene has textured materials) */
    const illum_material *materials;
    light_queue *queue;
    const illum_allocator *alloc;
    tri_arena *out;
    illum_isa isa;               /* the batched front end's (setup_kernel.h): the lighting
                                    kernel's effective ISA; DEFAULT: the best this CPU runs */
    bool light_vertices;         /* Gouraud: light the vertices records need (below) */
    int worker;                  /* … claiming them as this worker */
    bool shared_vertices;        /* … which other workers' chunks may claim too */
    setup_stats stats;
} setup_ctx;

/* Gouraud lights a vertex when the first record that needs it is set up,
 * not after transform: most vertices of a dense mesh belong only to culled
 * triangles. xform_verts.lit[side] says, a vertex, where its colour
 * col[side] stands; the transform sets XFORM_UNLIT. Chunks of one big mesh
 * share its vertices across workers: a worker claims the unlit ones its
 * triangles need (XFORM_LIGHTING + its index), lights them in one batch,
 * marks them XFORM_LIT, and only then waits for those another worker
 * claimed first — it never waits while it holds claims, so no two wait on
 * each other. Whoever lights a vertex, its colour has the same bits. */
enum { XFORM_UNLIT = 0, XFORM_LIT = 1, XFORM_LIGHTING = 2 };

/* Binning: the image is cut into bands of band_rows rows. For a run of
 * records [first, end) of one arena, setup_bin appends each record's index
 * once per band it touches, band by band, and writes nbands + 1 offsets:
 * band b's indices are index[offs[b] … offs[b + 1]). The bins have a fixed
 * capacity: false (nothing appended) when they would overflow. */
typedef struct tri_bins {
    uint32_t *index;
    size_t count, cap;
} tri_bins;

bool setup_bin(const tri_arena *a, size_t first, size_t end, int band_rows, int nbands,
               uint32_t *offs, tri_bins *bins);

/* The attribute writers of the mode rows (mode.h); source and vertex are
 * setup.c's own. */
void setup_write_flat(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv,
                      struct setup_source *s, const illum_material *mat, uint32_t material,
                      bool back, const struct setup_vert *const v[3], void *out);
void setup_write_gouraud(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv,
                         struct setup_source *s, const illum_material *mat, uint32_t material,
                         bool back, const struct setup_vert *const v[3], void *out);
void setup_write_phong(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv,
                       struct setup_source *s, const illum_material *mat, uint32_t material,
                       bool back, const struct setup_vert *const v[3], void *out);

/* A triangle makes at most this many records (a clipped polygon of
 * CLIP_MAX_VERTS vertices, fanned). */
#define SETUP_MAX_RECORDS_PER_TRIANGLE 7

/* Sets up triangles [first, end) of mesh m, VI_LANES at a time on ctx->isa
 * (setup_kernel.h); the records and the counters are the same on every
 * ISA. ILLUM_OUT_OF_MEMORY when the arena is full (what was appended stays
 * valid, the counters count the triangles before the one that did not
 * fit); a caller that leaves room for SETUP_MAX_RECORDS_PER_TRIANGLE
 * records a triangle never sees it. */
illum_result setup_triangles(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                             const xform_verts *xv, uint32_t first, uint32_t end);

/* ---- The batched front end (setup_kernel.h, one setup_<isa>.c an ISA) ----
 * Each gathers, rejects and culls its lanes' triangles a block at a time,
 * then hands the block's survivors to setup_items in order: fast-path ones
 * (no vertex needs clipping) with their orientation, rotation and box, the
 * others to the clipper. */
illum_result setup_triangles_scalar(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                    const xform_verts *xv, uint32_t first, uint32_t end);
illum_result setup_triangles_sse2(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                  const xform_verts *xv, uint32_t first, uint32_t end);
illum_result setup_triangles_avx2(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                  const xform_verts *xv, uint32_t first, uint32_t end);
illum_result setup_triangles_avx512(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                    const xform_verts *xv, uint32_t first, uint32_t end);
illum_result setup_triangles_neon(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                  const xform_verts *xv, uint32_t first, uint32_t end);

/* A triangle that is not culled, for its records. */
typedef struct setup_item {
    uint32_t t;       /* the triangle */
    bool clip;        /* to the clipper; else one fast-path record: */
    bool back;        /* clockwise on the screen (its record's order reversed) */
    uint8_t rot;      /* its least (y, x) vertex, once oriented, is the rot-th */
    int32_t box[4];   /* row0, row1, col0, col1; a pixel centre inside if raster_is_small */
} setup_item;

/* The most items a call of setup_items takes: a block of the front end. */
#define SETUP_MAX_ITEMS 128

/* The records of items [0, n ≤ SETUP_MAX_ITEMS), in order. ILLUM_OUT_OF_MEMORY when the
 * arena is full, *stop the item whose record did not fit. */
illum_result setup_items(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                         const xform_verts *xv, const setup_item *items, int n, int *stop);

#endif
