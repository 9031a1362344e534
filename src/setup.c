/*
 * setup — triangle setup (see setup.h for what comes in and goes out).
 */
#include "setup.h"
#include "clip.h"
#include "mode.h"
#include "raster.h"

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
    int e;
    frexp(fmax(v[0]->inv_w, fmax(v[1]->inv_w, v[2]->inv_w)), &e);
    for (int j = 0; j < 3; j++) out[j] = (float)ldexp(v[j]->inv_w, 1 - e);
}

/* The attribute writers of the mode rows (mode.h). */
void setup_write_flat(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv, source *s,
                      const illum_material *mat, uint32_t material, bool back,
                      const svert *const v[3], void *out) {
    (void)material;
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
    light_queue_push(ctx->queue, nf, pf, mat, s->colors ? mean : NULL, a->col);
}

void setup_write_gouraud(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv, source *s,
                         const illum_material *mat, uint32_t material, bool back,
                         const svert *const v[3], void *out) {
    (void)material;
    float flip = back ? -1.0f : 1.0f;
    attr_gouraud *a = out;
    record_inv_w(v, a->inv_w);
    for (int j = 0; j < 3; j++) {
        float p[3];
        position(xv, s, v[j], p);
        a->zv[j] = -p[2];
    }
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
    (void)mat;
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
            static const float white[3] = {1.0f, 1.0f, 1.0f};
            if (s->colors) at3(s->colors, s, v[j], attr_tints(a)[j]);
            else memcpy(attr_tints(a)[j], white, sizeof white);
        }
    }
}

static illum_result emit(setup_ctx *ctx, const xform_mesh *xm, const xform_verts *xv, source *s,
                         const illum_material *mat, uint32_t material, const svert *const in[3],
                         bool fast) {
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
    /* Orient (edge(v0, v1, v2) < 0), then rotate: least (y, x) first. */
    const svert *o3[3] = {in[0], back ? in[2] : in[1], back ? in[1] : in[2]};
    int r = 0;
    for (int k = 1; k < 3; k++)
        if (o3[k]->y < o3[r]->y || (o3[k]->y == o3[r]->y && o3[k]->x < o3[r]->x)) r = k;
    const svert *v[3] = {o3[r], o3[(r + 1) % 3], o3[(r + 2) % 3]};

    tri t;
    int32_t ylo = v[0]->y, yhi = v[0]->y, xlo = v[0]->x, xhi = v[0]->x;
    for (int k = 0; k < 3; k++) {
        t.x[k] = v[k]->x, t.y[k] = v[k]->y;
        ylo = v[k]->y < ylo ? v[k]->y : ylo, yhi = v[k]->y > yhi ? v[k]->y : yhi;
        xlo = v[k]->x < xlo ? v[k]->x : xlo, xhi = v[k]->x > xhi ? v[k]->x : xhi;
    }
    const int W = ctx->view->width, H = ctx->view->height;
    t.row0 = clamp32(ceil_div((int64_t)ylo - FIXED_HALF, FIXED_ONE), 0, H);
    t.row1 = clamp32(ceil_div((int64_t)yhi - FIXED_HALF, FIXED_ONE), 0, H);
    t.col0 = clamp32(ceil_div((int64_t)xlo - FIXED_HALF, FIXED_ONE), 0, W);
    t.col1 = clamp32(ceil_div((int64_t)xhi - FIXED_HALF, FIXED_ONE), 0, W);
    /* No pixel centre: an empty box, or a small one whose centres all miss
     * (a one-pixel box of the fast path was tested there already). */
    bool one = (t.row1 - t.row0) * (t.col1 - t.col0) == 1;
    if (t.row0 >= t.row1 || t.col0 >= t.col1 ||
        (!(one && fast) && raster_is_small(&t) && !raster_covers_any(&t))) {
        ctx->stats.empty++;
        return ILLUM_OK;
    }
    /* Depth plane from the canonical vertices, in pixels. */
    double dx1 = (double)(t.x[1] - t.x[0]), dy1 = (double)(t.y[1] - t.y[0]);
    double dx2 = (double)(t.x[2] - t.x[0]), dy2 = (double)(t.y[2] - t.y[0]);
    double dd1 = v[1]->d - v[0]->d, dd2 = v[2]->d - v[0]->d;
    double inv_det = FIXED_ONE / (dx1 * dy2 - dx2 * dy1); /* the fixed-point deltas, in pixels */
    t.z0 = (float)v[0]->d;
    t.zdx = (float)((dd1 * dy2 - dd2 * dy1) * inv_det);
    t.zdy = (float)((dx1 * dd2 - dx2 * dd1) * inv_det);

    if (!reserve(ctx)) return ILLUM_OUT_OF_MEMORY;
    tri_arena *a = ctx->out;
    a->tris[a->count] = t;
    void *attrs = a->attrs + a->count * mode_attr_size(ctx->mode, ctx->tints);
    a->count++;
    ctx->stats.front++;
    ctx->mode->write(ctx, xm, xv, s, mat, material, back, v, attrs);
    return ILLUM_OK;
}

/* The pixel-centre rows or columns a span [lo, hi] of fixed-point
 * coordinates covers, clamped to [0, n): the first and one past the last. */
static void centre_range(int32_t lo, int32_t hi, int n, int32_t *first, int32_t *end) {
    *first = clamp32(ceil_div((int64_t)lo - FIXED_HALF, FIXED_ONE), 0, n);
    *end = clamp32(ceil_div((int64_t)hi - FIXED_HALF, FIXED_ONE), 0, n);
}

/* The sub-pixel fast path: does a triangle (not zero area) surely cover no
 * pixel centre — an empty box, or a box of one pixel whose centre the edge
 * functions put outside (the tie rule of raster.h, edges taken in the
 * record's orientation: reversed for a back face)? Larger boxes: false. */
static bool misses_every_centre(const int32_t X[3], const int32_t Y[3], bool back, int W, int H) {
    int32_t xlo = X[0], xhi = X[0], ylo = Y[0], yhi = Y[0];
    for (int k = 1; k < 3; k++) {
        xlo = X[k] < xlo ? X[k] : xlo, xhi = X[k] > xhi ? X[k] : xhi;
        ylo = Y[k] < ylo ? Y[k] : ylo, yhi = Y[k] > yhi ? Y[k] : yhi;
    }
    int32_t c0, c1, r0, r1;
    centre_range(xlo, xhi, W, &c0, &c1);
    centre_range(ylo, yhi, H, &r0, &r1);
    if (c0 >= c1 || r0 >= r1) return true;
    if (c1 - c0 != 1 || r1 - r0 != 1) return false;
    int64_t px = (int64_t)c0 * FIXED_ONE + FIXED_HALF, py = (int64_t)r0 * FIXED_ONE + FIXED_HALF;
    const int order[2][3] = {{0, 1, 2}, {0, 2, 1}};
    const int *o = order[back];
    for (int k = 0; k < 3; k++) {
        int a = o[k], b = o[(k + 1) % 3];
        int64_t ey = (int64_t)Y[b] - Y[a];
        if (ey == 0) continue; /* horizontal: the rows decided */
        int64_t e = ((int64_t)X[b] - X[a]) * (py - Y[a]) - ey * (px - X[a]);
        if (e > 0 || (e == 0 && ey < 0)) return true;
    }
    return false;
}

illum_result setup_triangles(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                             const xform_verts *xv, uint32_t first, uint32_t end) {
    const illum_material *mat = &ctx->materials[m->material];
    const xform_view *view = ctx->view;
    for (uint32_t t = first; t < end; t++) {
        const uint32_t *idx = &m->indices[3 * t];
        unsigned c0 = xv->code[idx[0]], c1 = xv->code[idx[1]], c2 = xv->code[idx[2]];
        if ((c0 | c1 | c2) & XFORM_NONFINITE) {
            ctx->stats.nonfinite++;
            continue;
        }
        if (c0 & c1 & c2 & XFORM_FRUSTUM) {
            ctx->stats.outside++;
            continue;
        }
        bool fast = !((c0 | c1 | c2) & XFORM_NEEDS_CLIP);
        if (fast) { /* cull before anything else is gathered */
            const int32_t X[3] = {xv->sx[idx[0]], xv->sx[idx[1]], xv->sx[idx[2]]};
            const int32_t Y[3] = {xv->sy[idx[0]], xv->sy[idx[1]], xv->sy[idx[2]]};
            int64_t area = ((int64_t)X[1] - X[0]) * ((int64_t)Y[2] - Y[0]) -
                           ((int64_t)X[2] - X[0]) * ((int64_t)Y[1] - Y[0]);
            if (area > 0 && !mat->double_sided) {
                ctx->stats.back++;
                continue;
            }
            if (area == 0 || misses_every_centre(X, Y, area > 0, view->width, view->height)) {
                ctx->stats.empty++;
                continue;
            }
        }
        source s = {.idx = {idx[0], idx[1], idx[2]}, .colors = m->colors,
                    .vn_ok = xv->normal_ok[idx[0]] && xv->normal_ok[idx[1]] && xv->normal_ok[idx[2]]};
        for (int k = 0; k < 3; k++) s.model[k] = &m->positions[3 * idx[k]];
        illum_result r = ILLUM_OK;
        if (fast) {
            svert v[3];
            for (int k = 0; k < 3; k++) {
                uint32_t i = idx[k];
                v[k].x = xv->sx[i], v[k].y = xv->sy[i], v[k].d = xv->d[i], v[k].inv_w = 1.0 / xv->w[i];
                v[k].k = k; /* b unused: the vertex is the source's own */
            }
            r = emit(ctx, xm, xv, &s, mat, m->material, (const svert *const[3]){&v[0], &v[1], &v[2]}, true);
        } else {
            ctx->stats.clipped++;
            s.clipped = true;
            double in[3][4];
            for (int k = 0; k < 3; k++) {
                uint32_t i = idx[k];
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
            for (int k = 1; k + 1 < n && r == ILLUM_OK; k++)
                r = emit(ctx, xm, xv, &s, mat, m->material,
                         (const svert *const[3]){&v[0], &v[k], &v[k + 1]}, false);
        }
        if (r != ILLUM_OK) return r;
    }
    return ILLUM_OK;
}

bool setup_bin(const tri_arena *a, size_t first, size_t end, int band_rows, int nbands,
               uint32_t *offs, tri_bins *bins) {
    for (int b = 0; b <= nbands; b++) offs[b] = 0;
    size_t total = 0;
    for (size_t i = first; i < end; i++) {
        const tri *t = &a->tris[i];
        int b0 = t->row0 / band_rows, b1 = (t->row1 - 1) / band_rows;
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
        int b0 = t->row0 / band_rows, b1 = (t->row1 - 1) / band_rows;
        for (int b = b0; b <= b1; b++) bins->index[offs[b]++] = (uint32_t)i;
    }
    /* the cursors now sit at each band's end: shift back */
    for (int b = nbands; b > 0; b--) offs[b] = offs[b - 1];
    offs[0] = base;
    bins->count += total;
    return true;
}
