/*
 * setup — triangle setup (see setup.h for what comes in and goes out).
 */
#include "setup.h"
#include "clip.h"
#include "mode.h"
#include "light.h"
#include "raster.h"
#include "texture.h"

#include <math.h>
#include <string.h>

_Static_assert(SETUP_MAX_RECORDS_PER_TRIANGLE == CLIP_MAX_VERTS - 2, "a fan of the clipped polygon");

void tri_arena_free(tri_arena *a, const illum_allocator *al) {
    illum_free(al, a->tris);
    illum_free(al, a->attrs);
    memset(a, 0, sizeof *a);
}

/* ⌈a / b⌉ for b > 0. */
static int64_t ceil_div(int64_t a, int64_t b) {
    int64_t q = a / b;
    return q + (q * b < a);
}

static int32_t clamp32(int64_t v, int32_t lo, int32_t hi) {
    return v < lo ? lo : (v > hi ? hi : (int32_t)v);
}

/* Room for one more record: the arena has a fixed capacity, which render.c
 * checks before handing a worker a chunk (setup_chunk_max_records). */
static bool reserve(setup_ctx *ctx) {
    return ctx->out->count < ctx->out->cap;
}

/* What one source triangle brings to each of its records; the face
 * normal and centroid are computed when first needed. */
typedef struct setup_source {
    uint32_t idx[3];
    const float *colors; /* the mesh's vertex colours, or NULL */
    const scene_mesh *mesh;  /* its texture coordinates and tangents (textured materials) */
    bool clipped;
    bool vn_ok;     /* all three vertex normals usable */
    bool nf_done;
    float nf[3];    /* face normal, front side (SHADING.md §2) */
    const float *model[3];
} source;

/* A vertex of a record before orientation. */
typedef struct setup_vert {
    int32_t x, y;
    double d, inv_w;
    int k;          /* the source vertex it is, or −1 for a clipped one */
    double b[3];    /* barycentric weights in the source triangle (clipped) */
    double p[3];    /* view-space position (clipped): from the clip position */
} svert;

static const float *face_normal(source *s, const xform_mesh *xm) {
    if (!s->nf_done) {
        /* No direction in model space: face the viewer. */
        if (!xform_face_normal(xm, s->model[0], s->model[1], s->model[2], s->nf))
            s->nf[0] = 0.0f, s->nf[1] = 0.0f, s->nf[2] = 1.0f;
        s->nf_done = true;
    }
    return s->nf;
}

/* A per-vertex attribute plane at a record vertex: a copy, or the weighted
 * sum for a clipped vertex. */
static inline float at(const float *plane, const source *s, const svert *v) {
    if (v->k >= 0) return plane[s->idx[v->k]];
    return (float)(v->b[0] * plane[s->idx[0]] + v->b[1] * plane[s->idx[1]] + v->b[2] * plane[s->idx[2]]);
}

/* A colour stored 3 floats a vertex, at a record vertex: a copy, or the
 * weighted sum over the weights > 0 only (interp.h: an overflowed colour
 * stays +inf, and 0 · inf makes no NaN). */
static void at3(const float *aos, const source *s, const svert *v, float out[3]) {
    for (int c = 0; c < 3; c++) {
        if (v->k >= 0) {
            out[c] = aos[3 * s->idx[v->k] + c];
            continue;
        }
        double sum = 0.0;
        for (int i = 0; i < 3; i++)
            if (v->b[i] > 0.0) sum += v->b[i] * aos[3 * s->idx[i] + c];
        out[c] = (float)sum;
    }
}

/* The view-space position of a record vertex. A clipped one's comes from
 * its clip position, which the clipper cut from the edge's end nearer the
 * plane: Σ b·p would cancel a far vertex's huge coordinates against
 * themselves (a vertex 1e30 away put a point at the near plane 1e10 behind
 * the eye; found by fuzz_render, bug B8). */
static void position(const xform_verts *xv, const source *s, const svert *v, float p[3]) {
    if (v->k >= 0) {
        uint32_t i = s->idx[v->k];
        p[0] = xv->vx[i], p[1] = xv->vy[i], p[2] = xv->vz[i];
        return;
    }
    for (int c = 0; c < 3; c++) p[c] = (float)v->p[c];
}

/* The vertex colour of source vertex k, or NULL. */
static const float *tint_of(const source *s, int k) {
    return s->colors ? &s->colors[3 * s->idx[k]] : NULL;
}

/* Gouraud with the face normal: the colours at the three source vertices,
 * evaluated now, then interpolated to the record's (clipped) vertices. */
static void face_lit(setup_ctx *ctx, const xform_verts *xv, const source *s, const float n[3],
                     const illum_material *mat, const svert *const v[3], float col[3][3]) {
    float lit[3][3];
    for (int k = 0; k < 3; k++) {
        uint32_t i = s->idx[k];
        float p[3] = {xv->vx[i], xv->vy[i], xv->vz[i]};
        light_queue_push(ctx->queue, n, p, mat, tint_of(s, k), lit[k]);
    }
    light_queue_flush(ctx->queue);
    for (int j = 0; j < 3; j++)
        for (int c = 0; c < 3; c++) {
            if (v[j]->k >= 0) {
                col[j][c] = lit[v[j]->k][c];
                continue;
            }
            double sum = 0.0; /* the weights > 0 only, as at3 */
            for (int i = 0; i < 3; i++)
                if (v[j]->b[i] > 0.0) sum += v[j]->b[i] * lit[i][c];
            col[j][c] = (float)sum;
        }
}

/* A record's three 1/w, scaled by the power of two that brings the largest
 * to [1, 2). Perspective-correct weights are ratios of them, so the scale
 * changes no weight's bits; but a w beyond 2¹²⁶ (a vertex 1e38 away) no
 * longer makes 1/w subnormal, flushed to 0 and the weights 0/0 (bug B9). */
static void record_inv_w(const svert *const v[3], float out[3]) {
    /* The usual case without libm: three positive normal doubles within
     * 2¹⁰⁰⁰ of each other (1/w of finite float w are within 2³⁰⁰), whose
     * largest m = f · 2^e (f ∈ [½, 1)) has the exponent field e + 1022;
     * 2^(1 − e) is then the normal double of field 2046 − field(m), and
     * each product is exact, the bits of ldexp. */
    uint64_t bits[3];
    for (int j = 0; j < 3; j++) memcpy(&bits[j], &v[j]->inv_w, sizeof bits[j]);
    uint64_t top = bits[0] > bits[1] ? bits[0] : bits[1]; /* positive: as integers, as doubles */
    top = top > bits[2] ? top : bits[2];
    int field = (int)(top >> 52), lo = field;
    for (int j = 0; j < 3; j++) {
        int f = (int)(bits[j] >> 52);
        lo = f < lo ? f : lo;
    }
    if (lo >= 1 && field <= 2045 && field - lo < 1000) {
        double scale;
        uint64_t sb = (uint64_t)(2046 - field) << 52;
        memcpy(&scale, &sb, sizeof scale);
        for (int j = 0; j < 3; j++) out[j] = (float)(v[j]->inv_w * scale);
        return;
    }
    int e;
    frexp(fmax(v[0]->inv_w, fmax(v[1]->inv_w, v[2]->inv_w)), &e);
    for (int j = 0; j < 3; j++) out[j] = (float)ldexp(v[j]->inv_w, 1 - e);
}

/* ---- Textured materials (SHADING.md §10): attr_tex ----------------------- */

/* A per-vertex attribute of `width` floats a vertex at a record vertex: a
 * copy, or the weighted sum for a clipped vertex (as at). */
static void at_n(const float *aos, int width, const source *s, const svert *v, float *out) {
    for (int c = 0; c < width; c++) {
        if (v->k >= 0) {
            out[c] = aos[(size_t)width * s->idx[v->k] + (size_t)c];
            continue;
        }
        double sum = 0.0;
        for (int i = 0; i < 3; i++) sum += v->b[i] * aos[(size_t)width * s->idx[i] + (size_t)c];
        out[c] = (float)sum;
    }
}

/* The attr_tex of a record: its material (or ATTR_UNTEXTURED), the edge
 * steps in y and the uv sets; NULL for an untextured material. */
static attr_tex *tex_common(const setup_ctx *ctx, const source *s, const illum_material *mat,
                            uint32_t material, const svert *const v[3], void *out) {
    attr_tex *t = attr_tex_at(out, mode_attr_size(ctx->mode, ctx->tints, false));
    if (!tex_material_textured(mat)) {
        t->material = ATTR_UNTEXTURED;
        return NULL;
    }
    t->material = material;
    /* ∂E_i/∂y by one pixel (interp_edges: E_0 = (x2 − x1)(Y − y1) − …) */
    t->dey[0] = (float)((double)(v[2]->x - v[1]->x) * FIXED_ONE);
    t->dey[1] = (float)((double)(v[0]->x - v[2]->x) * FIXED_ONE);
    t->dey[2] = (float)((double)(v[1]->x - v[0]->x) * FIXED_ONE);
    for (int set = 0; set < 2; set++)
        for (int j = 0; j < 3; j++) {
            if (s->mesh->texcoords[set]) at_n(s->mesh->texcoords[set], 2, s, v[j], t->uv[set][j]);
            else t->uv[set][j][0] = t->uv[set][j][1] = 0.0f;
        }
    return t;
}

/* The light of a point split from its material: Σ D_i into d, Σ S_i into
 * s (SHADING.md §10), through the kernel with k_d = 1 and then k_s = 1
 * (the other reflectances 0; × 1 and + 0 are exact), the untextured n. */
static void push_split(light_queue *q, const float n[3], const float p[3], const illum_material *mat,
                       float *d, float *s) {
    illum_material md = {.kd = {1.0f, 1.0f, 1.0f}, .shininess = mat->shininess};
    illum_material ms = {.ks = {1.0f, 1.0f, 1.0f}, .shininess = mat->shininess};
    light_queue_push(q, n, p, &md, NULL, d);
    light_queue_push(q, n, p, &ms, NULL, s);
}

static const float white[3] = {1.0f, 1.0f, 1.0f};

/* The writers' part for scenes with textured materials, out of line (the
 * untextured path stays as it was): each stamps the record's attr_tex and,
 * for a textured material, fills it and returns true. */
#if defined(__GNUC__) || defined(__clang__)
#define SETUP_COLD __attribute__((noinline))
#else
#define SETUP_COLD
#endif

/* Flat: the light once at P_f, split; the tint the mean COLOR_0. */
static SETUP_COLD bool tex_flat(setup_ctx *ctx, const source *s, const illum_material *mat,
                                uint32_t material, const svert *const v[3], const float nf[3],
                                const float pf[3], const float tint[3], void *out) {
    attr_tex *t = tex_common(ctx, s, mat, material, v, out);
    if (!t) return false;
    memcpy(t->split.tint[0], tint, sizeof t->split.tint[0]);
    push_split(ctx->queue, nf, pf, mat, t->split.d[0], t->split.s[0]);
    return true;
}

/* Gouraud: the split light at each record vertex, with the vertex normal
 * (or the face normal without usable ones), evaluated at the source
 * vertices and, for a clipped record, interpolated as face_lit does. */
static SETUP_COLD bool tex_gouraud(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv,
                                   source *s, const illum_material *mat, uint32_t material, bool back,
                                   const svert *const v[3], void *out) {
    attr_tex *t = tex_common(ctx, s, mat, material, v, out);
    if (!t) return false;
    const float flip = back ? -1.0f : 1.0f;
    const float *nf = s->vn_ok ? NULL : face_normal(s, xm);
    float nrm[3][3], pos[3][3];
    for (int k = 0; k < 3; k++) {
        uint32_t i = s->idx[k];
        pos[k][0] = xv->vx[i], pos[k][1] = xv->vy[i], pos[k][2] = xv->vz[i];
        nrm[k][0] = flip * (nf ? nf[0] : xv->nx[i]);
        nrm[k][1] = flip * (nf ? nf[1] : xv->ny[i]);
        nrm[k][2] = flip * (nf ? nf[2] : xv->nz[i]);
    }
    for (int j = 0; j < 3; j++) {
        if (s->colors) at3(s->colors, s, v[j], t->split.tint[j]);
        else memcpy(t->split.tint[j], white, sizeof white);
    }
    if (!s->clipped) {
        for (int j = 0; j < 3; j++)
            push_split(ctx->queue, nrm[v[j]->k], pos[v[j]->k], mat, t->split.d[j], t->split.s[j]);
        return true;
    }
    float d[3][3], sp[3][3];
    for (int k = 0; k < 3; k++) push_split(ctx->queue, nrm[k], pos[k], mat, d[k], sp[k]);
    light_queue_flush(ctx->queue);
    for (int j = 0; j < 3; j++)
        for (int c = 0; c < 3; c++) {
            double sd = 0.0, ss = 0.0; /* the weights > 0 only, as at3 */
            for (int i = 0; i < 3; i++)
                if (v[j]->b[i] > 0.0) sd += v[j]->b[i] * d[i][c], ss += v[j]->b[i] * sp[i][c];
            t->split.d[j][c] = (float)sd, t->split.s[j][c] = (float)ss;
        }
    return true;
}

/* Phong: the view-space tangent at each record vertex (model-view, no
 * normalisation: the resolver normalises). */
static SETUP_COLD void tex_phong(const setup_ctx *ctx, const xform_mesh *xm, const source *s,
                                 const illum_material *mat, uint32_t material, const svert *const v[3],
                                 void *out) {
    attr_tex *t = tex_common(ctx, s, mat, material, v, out);
    if (!t) return;
    const float *tangents = s->mesh->tangents;
    t->phong.has_tan = tangents != NULL;
    if (!tangents) return;
    for (int j = 0; j < 3; j++) {
        float m[4];
        at_n(tangents, 4, s, v[j], m);
        for (int r = 0; r < 3; r++)
            t->phong.tan[j][r] = (float)(xm->mv[r] * m[0] + xm->mv[4 + r] * m[1] + xm->mv[8 + r] * m[2]);
        t->phong.tan[j][3] = m[3] < 0.0f ? -1.0f : 1.0f;
    }
}

/* The attribute writers of the mode rows (mode.h). */
void setup_write_flat(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv, source *s,
                      const illum_material *mat, uint32_t material, bool back,
                      const svert *const v[3], void *out) {
    float flip = back ? -1.0f : 1.0f;
    attr_flat *a = out;
    record_inv_w(v, a->inv_w);
    float p[3][3], pf[3], nf[3];
    const float *n = face_normal(s, xm);
    for (int j = 0; j < 3; j++) {
        position(xv, s, v[j], p[j]);
        a->zv[j] = -p[j][2];
    }
    for (int c = 0; c < 3; c++) {
        uint32_t i0 = s->idx[0], i1 = s->idx[1], i2 = s->idx[2];
        const float *plane = c == 0 ? xv->vx : c == 1 ? xv->vy : xv->vz;
        pf[c] = (float)(((double)plane[i0] + plane[i1] + plane[i2]) / 3.0);
        nf[c] = flip * n[c];
    }
    float mean[3];
    if (s->colors)
        for (int c = 0; c < 3; c++)
            mean[c] = (float)(((double)s->colors[3 * s->idx[0] + c] + s->colors[3 * s->idx[1] + c] +
                               s->colors[3 * s->idx[2] + c]) / 3.0);
    if (ILLUM_WITH_TEXTURES && ctx->tex &&
        tex_flat(ctx, s, mat, material, v, nf, pf, s->colors ? mean : white, out))
        return;
    light_queue_push(ctx->queue, nf, pf, mat, s->colors ? mean : NULL, a->col);
}

void setup_write_gouraud(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv, source *s,
                         const illum_material *mat, uint32_t material, bool back,
                         const svert *const v[3], void *out) {
    float flip = back ? -1.0f : 1.0f;
    attr_gouraud *a = out;
    record_inv_w(v, a->inv_w);
    for (int j = 0; j < 3; j++) {
        float p[3];
        position(xv, s, v[j], p);
        a->zv[j] = -p[2];
    }
    if (ILLUM_WITH_TEXTURES && ctx->tex && tex_gouraud(ctx, xm, xv, s, mat, material, back, v, out))
        return;
    if (s->vn_ok) {
        for (int j = 0; j < 3; j++) at3(xv->col[back], s, v[j], a->col[j]);
    } else {
        const float *n = face_normal(s, xm);
        float nf[3] = {flip * n[0], flip * n[1], flip * n[2]};
        if (!s->clipped) {
            for (int j = 0; j < 3; j++) {
                float p[3];
                position(xv, s, v[j], p);
                light_queue_push(ctx->queue, nf, p, mat, tint_of(s, v[j]->k), a->col[j]);
            }
        } else {
            face_lit(ctx, xv, s, nf, mat, v, a->col);
        }
    }
}

void setup_write_phong(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv, source *s,
                       const illum_material *mat, uint32_t material, bool back,
                       const svert *const v[3], void *out) {
    float flip = back ? -1.0f : 1.0f;
    attr_phong *a = out;
    record_inv_w(v, a->inv_w);
    a->material = material;
    const float *n = s->vn_ok ? NULL : face_normal(s, xm);
    for (int j = 0; j < 3; j++) {
        position(xv, s, v[j], a->pos[j]);
        if (n) {
            for (int c = 0; c < 3; c++) a->nrm[j][c] = flip * n[c];
        } else {
            a->nrm[j][0] = flip * at(xv->nx, s, v[j]);
            a->nrm[j][1] = flip * at(xv->ny, s, v[j]);
            a->nrm[j][2] = flip * at(xv->nz, s, v[j]);
        }
        if (ctx->tints) {
            if (s->colors) at3(s->colors, s, v[j], attr_tints(a)[j]);
            else memcpy(attr_tints(a)[j], white, sizeof white);
        }
    }
    if (ILLUM_WITH_TEXTURES && ctx->tex) tex_phong(ctx, xm, s, mat, material, v, out);
}

/* The first pixel centre at or after a fixed-point coordinate, clamped to
 * [0, n]: ⌈(v − ½) / 1⌉ in pixels. */
static int32_t centre_at(int32_t v, int n) {
    return clamp32(ceil_div((int64_t)v - FIXED_HALF, FIXED_ONE), 0, n);
}

/* The record of a triangle that is not culled by its area or orientation,
 * from its vertices in the record's order (setup.h: oriented, least (y, x)
 * first; back: the source triangle is clockwise on the screen): its box
 * (row0, row1, col0, col1) tested for a pixel centre (empty, or small and
 * every centre missed — unless the batched front end tested it already:
 * centre_tested), its depth plane set up, then written with its
 * attributes. Inlined in both callers: the compiler then keeps the vertex
 * pointers in registers (an array of them, stored and reloaded as one
 * vector, stalls store-to-load forwarding). The small build (ILLUM_SMALL)
 * keeps one copy. */
#if defined(ILLUM_SMALL) && (defined(__GNUC__) || defined(__clang__))
#define SETUP_RECORD static __attribute__((noinline))
#elif defined(__GNUC__) || defined(__clang__)
#define SETUP_RECORD static inline __attribute__((always_inline))
#else
#define SETUP_RECORD static inline
#endif
SETUP_RECORD illum_result record(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv, source *s,
                                 const illum_material *mat, uint32_t material, const svert *const v[3],
                                 bool back, const int32_t box[4], bool centre_tested) {
    /* Built in place, in the arena's next slot (or, when the arena is
     * full, aside: a culled record is counted whether it would fit or not). */
    tri_arena *a = ctx->out;
    tri aside, *t = reserve(ctx) ? &a->tris[a->count] : &aside;
    for (int k = 0; k < 3; k++) t->x[k] = v[k]->x, t->y[k] = v[k]->y;
    t->row0 = box[0], t->row1 = box[1], t->col0 = box[2], t->col1 = box[3];
    if (t->row0 >= t->row1 || t->col0 >= t->col1 ||
        (!centre_tested && raster_is_small(t) && !raster_covers_any(t))) {
        ctx->stats.empty++;
        return ILLUM_OK;
    }
    if (t == &aside) return ILLUM_OUT_OF_MEMORY;
    /* Depth plane from the canonical vertices, in pixels. */
    double dx1 = (double)(v[1]->x - v[0]->x), dy1 = (double)(v[1]->y - v[0]->y);
    double dx2 = (double)(v[2]->x - v[0]->x), dy2 = (double)(v[2]->y - v[0]->y);
    double dd1 = v[1]->d - v[0]->d, dd2 = v[2]->d - v[0]->d;
    double inv_det = FIXED_ONE / (dx1 * dy2 - dx2 * dy1); /* the fixed-point deltas, in pixels */
    t->z0 = (float)v[0]->d;
    t->zdx = (float)((dd1 * dy2 - dd2 * dy1) * inv_det);
    t->zdy = (float)((dx1 * dd2 - dx2 * dd1) * inv_det);

    void *attrs = a->attrs + a->count * mode_attr_size(ctx->mode, ctx->tints, ctx->tex);
    a->count++;
    ctx->stats.front++;
    ctx->mode->write(ctx, xm, xv, s, mat, material, back, v, attrs);
    return ILLUM_OK;
}

/* One record of a clipped polygon's fan: culled by its area and
 * orientation, oriented and rotated, then as every record. */
static illum_result emit_clipped(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv,
                                 source *s, const illum_material *mat, uint32_t material,
                                 const svert *const in[3]) {
    int64_t area = ((int64_t)in[1]->x - in[0]->x) * ((int64_t)in[2]->y - in[0]->y) -
                   ((int64_t)in[2]->x - in[0]->x) * ((int64_t)in[1]->y - in[0]->y);
    if (area == 0) {
        ctx->stats.empty++;
        return ILLUM_OK;
    }
    bool back = area > 0;
    if (back && !mat->double_sided) {
        ctx->stats.back++;
        return ILLUM_OK;
    }
    int32_t ylo = in[0]->y, yhi = in[0]->y, xlo = in[0]->x, xhi = in[0]->x;
    for (int k = 1; k < 3; k++) {
        ylo = in[k]->y < ylo ? in[k]->y : ylo, yhi = in[k]->y > yhi ? in[k]->y : yhi;
        xlo = in[k]->x < xlo ? in[k]->x : xlo, xhi = in[k]->x > xhi ? in[k]->x : xhi;
    }
    const int W = ctx->view->width, H = ctx->view->height;
    const int32_t box[4] = {centre_at(ylo, H), centre_at(yhi, H), centre_at(xlo, W), centre_at(xhi, W)};

    /* Orient (edge(v0, v1, v2) < 0), then rotate: least (y, x) first. */
    const svert *o3[3] = {in[0], back ? in[2] : in[1], back ? in[1] : in[2]};
    int r = 0;
    for (int k = 1; k < 3; k++)
        if (o3[k]->y < o3[r]->y || (o3[k]->y == o3[r]->y && o3[k]->x < o3[r]->x)) r = k;
    return record(ctx, xm, xv, s, mat, material,
                  (const svert *const[3]){o3[r], o3[(r + 1) % 3], o3[(r + 2) % 3]}, back, box, false);
}

/* ---- What the batched front end hands back (setup_kernel.h) ----------- */

/* What a source triangle brings, with nothing computed yet. */
static void source_init(source *s, const setup_ctx *ctx, const scene_mesh *m, const xform_verts *xv,
                        uint32_t t) {
    const uint32_t *idx = &m->indices[3 * (size_t)t];
    for (int k = 0; k < 3; k++) s->idx[k] = idx[k], s->model[k] = &m->positions[3 * (size_t)idx[k]];
    s->colors = m->colors;
    s->mesh = m;
    s->clipped = false, s->nf_done = false;
    s->vn_ok = !ctx->view->skip_normals && /* flat: not written (xform.h) */
               (xv->normal_ok[idx[0]] != 0) & (xv->normal_ok[idx[1]] != 0) & (xv->normal_ok[idx[2]] != 0);
}

static illum_result clip_triangle_of(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                     const xform_verts *xv, uint32_t t) {
    const xform_view *view = ctx->view;
    source s;
    source_init(&s, ctx, m, xv, t);
    s.clipped = true;
    ctx->stats.clipped++;
    double in[3][4];
    for (int k = 0; k < 3; k++) {
        uint32_t i = s.idx[k];
        xform_clip(view, xv->vx[i], xv->vy[i], xv->vz[i], in[k]);
    }
    clip_vert poly[CLIP_MAX_VERTS];
    int n = clip_triangle(in, view->gx, view->gy, xform_ortho_range(view), poly);
    if (n == 0) ctx->stats.outside++;
    svert v[CLIP_MAX_VERTS];
    for (int k = 0; k < n; k++) {
        xform_project(view, poly[k].c, &v[k].x, &v[k].y, &v[k].d, &v[k].inv_w);
        xform_unclip(view, poly[k].c, v[k].p);
        v[k].k = -1;
        memcpy(v[k].b, poly[k].b, sizeof v[k].b);
    }
    illum_result r = ILLUM_OK;
    for (int k = 1; k + 1 < n && r == ILLUM_OK; k++)
        r = emit_clipped(ctx, xm, xv, &s, &ctx->materials[m->material], m->material,
                         (const svert *const[3]){&v[0], &v[k], &v[k + 1]});
    return r;
}

/* The source vertex at each place of a record: oriented (back: the second
 * and third swapped), then rotated by rot. */
static const uint8_t record_order[2][3][3] = {{{0, 1, 2}, {1, 2, 0}, {2, 0, 1}},
                                              {{0, 2, 1}, {2, 1, 0}, {1, 0, 2}}};

/* ---- Gouraud: the vertices the items use, lit once (setup.h) ---------- */

_Static_assert(XFORM_LIGHTING + ILLUM_MAX_THREADS <= 255, "a claim in a state byte");

/* The sides of its vertices a triangle's records read: its own, or, for a
 * clipped one (whose pieces' orientation clipping decides), the front and,
 * double-sided, the back. Bit k: side k. 0: its records light themselves
 * (a vertex without a usable normal). */
static unsigned item_sides(const scene_mesh *m, const xform_verts *xv, const illum_material *mat,
                           const setup_item *it) {
    const uint32_t *idx = &m->indices[3 * (size_t)it->t];
    if (!xv->normal_ok[idx[0]] || !xv->normal_ok[idx[1]] || !xv->normal_ok[idx[2]]) return 0;
    if (!it->clip) return 1u << it->back;
    return mat->double_sided ? 3u : 1u;
}

/* Claims vertex i's side if nobody has (into claimed, as side · 2³¹ + i);
 * true when another worker claimed it first and has yet to mark it lit. A
 * chunk's own vertices are nobody else's: no lock. */
static bool claim_vertex(const setup_ctx *ctx, const xform_verts *xv, int side, uint32_t i,
                         uint32_t *claimed, int *nclaimed) {
    const uint8_t mine = (uint8_t)(XFORM_LIGHTING + ctx->worker);
    _Atomic uint8_t *st = &xv->lit[side][i];
    uint8_t state = atomic_load_explicit(st, memory_order_acquire);
    if (state != XFORM_UNLIT) return state != XFORM_LIT && state != mine;
    if (!ctx->shared_vertices) atomic_store_explicit(st, mine, memory_order_relaxed);
    else if (!atomic_compare_exchange_strong_explicit(st, &state, mine, memory_order_acquire,
                                                      memory_order_acquire))
        return state != XFORM_LIT;
    claimed[(*nclaimed)++] = (uint32_t)side << 31 | i;
    return false;
}

/* The claimed vertex sides through the light queue: gathered straight into
 * the kernel's lanes (the reference path: pushed), each colour to its own
 * place in col. */
static void light_claimed(setup_ctx *ctx, const xform_verts *xv, const illum_material *mat,
                          const float *colors, const uint32_t *claimed, int n) {
    light_queue *q = ctx->queue;
    light_batch *b = &q->batch;
    for (int c = 0; c < n;) {
        const uint32_t side = claimed[c] >> 31, i = claimed[c] & 0x7fffffffu;
        const float f = side ? -1.0f : 1.0f;
        if (q->reference) {
            float nrm[3] = {f * xv->nx[i], f * xv->ny[i], f * xv->nz[i]}, p[3] = {xv->vx[i], xv->vy[i], xv->vz[i]};
            light_queue_push(q, nrm, p, mat, colors ? &colors[3 * (size_t)i] : NULL, &xv->col[side][3 * (size_t)i]);
            c++;
            continue;
        }
        int k;
        const int i0 = light_queue_lanes(q, mat, colors != NULL, n - c, NULL, &k);
        for (int j = 0; j < k; j++) {
            const uint32_t sj = claimed[c + j] >> 31, v = claimed[c + j] & 0x7fffffffu, l = (uint32_t)(i0 + j);
            const float fj = sj ? -1.0f : 1.0f;
            b->nx[l] = fj * xv->nx[v], b->ny[l] = fj * xv->ny[v], b->nz[l] = fj * xv->nz[v];
            b->px[l] = xv->vx[v], b->py[l] = xv->vy[v], b->pz[l] = xv->vz[v];
            if (colors)
                for (int ch = 0; ch < 3; ch++) {
                    b->ka[ch][l] *= colors[3 * (size_t)v + ch];
                    b->kd[ch][l] *= colors[3 * (size_t)v + ch];
                }
            q->dst[l] = &xv->col[sj][3 * (size_t)v];
        }
        light_queue_commit(q, k);
        c += k;
    }
}

/* The vertices the items read, lit: claimed, lit, the queue flushed and
 * they marked lit; then those of other workers awaited. */
static void light_item_vertices(setup_ctx *ctx, const scene_mesh *m, const xform_verts *xv,
                                const setup_item *items, int n) {
    enum { MOST = 6 * SETUP_MAX_ITEMS }; /* three vertices, two sides an item */
    const illum_material *mat = &ctx->materials[m->material];
    unsigned char sides[SETUP_MAX_ITEMS];
    uint32_t claimed[MOST];
    int nclaimed = 0;
    bool foreign = false;
    for (int i = 0; i < n; i++) {
        sides[i] = (unsigned char)item_sides(m, xv, mat, &items[i]);
        const uint32_t *idx = &m->indices[3 * (size_t)items[i].t];
        for (int side = 0; side < 2; side++)
            for (int k = 0; k < 3 && (sides[i] >> side & 1u); k++)
                foreign |= claim_vertex(ctx, xv, side, idx[k], claimed, &nclaimed);
    }
    light_claimed(ctx, xv, mat, m->colors, claimed, nclaimed);
    light_queue_flush(ctx->queue);
    for (int c = 0; c < nclaimed; c++)
        atomic_store_explicit(&xv->lit[claimed[c] >> 31][claimed[c] & 0x7fffffffu], XFORM_LIT,
                              memory_order_release);
    for (int i = 0; foreign && i < n; i++) {
        const uint32_t *idx = &m->indices[3 * (size_t)items[i].t];
        for (int side = 0; side < 2; side++)
            for (int k = 0; k < 3 && (sides[i] >> side & 1u); k++)
                while (atomic_load_explicit(&xv->lit[side][idx[k]], memory_order_acquire) != XFORM_LIT) {
                    /* the other worker is between its claim and its flush */
                }
    }
}

illum_result setup_items(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                         const xform_verts *xv, const setup_item *items, int n, int *stop) {
    const illum_material *mat = &ctx->materials[m->material];
    /* (a textured material's records light their own vertices, split) */
    if (ctx->light_vertices && !(ctx->tex && tex_material_textured(&ctx->materials[m->material])))
        light_item_vertices(ctx, m, xv, items, n);
    enum { AHEAD = 8 };
    source s[AHEAD];
    svert v[AHEAD][3];
    for (int first = 0; first < n; first += AHEAD) {
        const int end = n - first > AHEAD ? first + AHEAD : n;
        /* the vertices of the next few, read and divided before any record
         * is written: independent of each other, their loads and divisions
         * overlap (one record's would each wait for the last) */
        for (int i = first; i < end; i++) {
            if (items[i].clip) continue;
            source *si = &s[i - first];
            source_init(si, ctx, m, xv, items[i].t);
            for (int k = 0; k < 3; k++) {
                uint32_t j = si->idx[k];
                svert *vk = &v[i - first][k];
                vk->x = xv->sx[j], vk->y = xv->sy[j], vk->d = xv->d[j], vk->inv_w = 1.0 / xv->w[j];
                vk->k = k; /* b unused: the vertex is the source's own */
            }
        }
        for (int i = first; i < end; i++) {
            const setup_item *it = &items[i];
            illum_result r;
            if (it->clip) {
                r = clip_triangle_of(ctx, m, xm, xv, it->t);
            } else {
                const svert *vi = v[i - first];
                const uint8_t *o = record_order[it->back][it->rot];
                r = record(ctx, xm, xv, &s[i - first], mat, m->material,
                           (const svert *const[3]){&vi[o[0]], &vi[o[1]], &vi[o[2]]}, it->back, it->box,
                           true);
            }
            if (r != ILLUM_OK) {
                *stop = i;
                return r;
            }
        }
    }
    return ILLUM_OK;
}

/* ---- Which batched front end ----------------------------------------------
 * The kernels a build leaves out are those the lighting kernel's dispatch
 * leaves out (LIGHT_NO_SSE2, LIGHT_NO_AVX2, LIGHT_NO_AVX512: light_dispatch.c),
 * and light_isa_supported says what this CPU runs. */

typedef illum_result (*batch_fn)(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                 const xform_verts *xv, uint32_t first, uint32_t end);

static batch_fn batch_for(illum_isa isa) {
    if (isa == ILLUM_ISA_DEFAULT) isa = light_isa_detect();
    else if (!light_isa_supported(isa)) isa = ILLUM_ISA_SCALAR;
    switch (isa) {
#if defined(__x86_64__) || defined(__i386__)
#ifndef LIGHT_NO_SSE2
    case ILLUM_ISA_SSE2: return setup_triangles_sse2;
#endif
#ifndef LIGHT_NO_AVX2
    case ILLUM_ISA_AVX2: return setup_triangles_avx2;
#endif
#ifndef LIGHT_NO_AVX512
    case ILLUM_ISA_AVX512: return setup_triangles_avx512;
#endif
#elif defined(__aarch64__)
    case ILLUM_ISA_NEON: return setup_triangles_neon;
#endif
    default: return setup_triangles_scalar;
    }
}

illum_result setup_triangles(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                             const xform_verts *xv, uint32_t first, uint32_t end) {
    if (first >= end) return ILLUM_OK;
    return batch_for(ctx->isa)(ctx, m, xm, xv, first, end);
}

/* The band of a row n without a division (two a record, which took half
 * of setup_bin's time): ⌊n / d⌋ = ⌊n · M / 2⁴⁰⌋ for M = ⌈2⁴⁰ / d⌉. With
 * M · d = 2⁴⁰ + e, 0 ≤ e < d, n · M / 2⁴⁰ exceeds n / d by n · e / (d · 2⁴⁰),
 * less than the 1 / d that would carry it past the next integer while
 * n · d < 2⁴⁰ — rows and bands are below MAX_SIZE (2¹⁴) here. */
typedef struct band_div {
    uint64_t m;
} band_div;

static band_div band_div_of(int band_rows) {
    return (band_div){((UINT64_C(1) << 40) + (uint64_t)band_rows - 1) / (uint64_t)band_rows};
}

static int band_of(band_div d, int32_t row) {
    return (int)(((uint64_t)row * d.m) >> 40);
}

bool setup_bin(const tri_arena *a, size_t first, size_t end, int band_rows, int nbands,
               uint32_t *offs, tri_bins *bins) {
    const band_div d = band_div_of(band_rows);
    for (int b = 0; b <= nbands; b++) offs[b] = 0;
    size_t total = 0;
    for (size_t i = first; i < end; i++) {
        const tri *t = &a->tris[i];
        int b0 = band_of(d, t->row0), b1 = band_of(d, t->row1 - 1);
        for (int b = b0; b <= b1; b++) offs[b + 1]++;
        total += (size_t)(b1 - b0 + 1);
    }
    if (bins->count + total > bins->cap) return false;
    uint32_t base = (uint32_t)bins->count;
    offs[0] = base;
    for (int b = 0; b < nbands; b++) offs[b + 1] += offs[b];
    /* fill: a cursor per band, kept in the band's own start slot */
    for (size_t i = first; i < end; i++) {
        const tri *t = &a->tris[i];
        int b0 = band_of(d, t->row0), b1 = band_of(d, t->row1 - 1);
        for (int b = b0; b <= b1; b++) bins->index[offs[b]++] = (uint32_t)i;
    }
    /* the cursors now sit at each band's end: shift back */
    for (int b = nbands; b > 0; b--) offs[b] = offs[b - 1];
    offs[0] = base;
    bins->count += total;
    return true;
}
