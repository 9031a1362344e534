/*
 * shade — resolve and light (see shade.h).
 */
#include "shade.h"
#include "interp.h"

#include <math.h>

static bool usable_normal(double len2) {
    return len2 >= 1e-24 && isfinite(len2);
}

/* The record's own plane normal in view space: it faces the viewer, as
 * every record is counter-clockwise in NDC — the face normal already
 * flipped for a back face. For an interpolated normal of zero length. */
static void record_normal(const attr_phong *a, double n[3]) {
    double e1[3], e2[3];
    for (int c = 0; c < 3; c++) {
        e1[c] = (double)a->pos[1][c] - a->pos[0][c];
        e2[c] = (double)a->pos[2][c] - a->pos[0][c];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0) || !isfinite(len)) n[0] = 0.0, n[1] = 0.0, n[2] = 1.0, len = 1.0;
    for (int c = 0; c < 3; c++) n[c] /= len;
}

static void resolve_phong_ref(const shade_ctx *ctx, const attr_phong *a, const int64_t e[3],
                              float rgb[3], float *z) {
    double l[3];
    interp_weights_d(e, a->inv_w, l);
    const illum_material *m = &ctx->materials[a->material];
    light_point_d pt = {.shininess = m->shininess};
    interp3_d(l, a->nrm, pt.n);
    interp3_d(l, a->pos, pt.p);
    if (!usable_normal(pt.n[0] * pt.n[0] + pt.n[1] * pt.n[1] + pt.n[2] * pt.n[2])) record_normal(a, pt.n);
    double tint[3] = {1.0, 1.0, 1.0};
    if (ctx->tints) interp3_d(l, (const float (*)[3])attr_tints((void *)a), tint);
    for (int k = 0; k < 3; k++) {
        pt.ka[k] = m->ka[k] * tint[k];
        pt.kd[k] = m->kd[k] * tint[k];
        pt.ks[k] = m->ks[k];
    }
    double c[3];
    light_ref(ctx->env, &pt, c);
    for (int k = 0; k < 3; k++) rgb[k] = (float)(c[k] + m->emissive[k]);
    if (z) *z = (float)-pt.p[2];
}

static void resolve_phong(const attr_phong *a, bool tints, const int64_t e[3], fb *f, size_t i) {
    float l[3], n[3], p[3];
    interp_weights(e, a->inv_w, l);
    interp3(l, a->nrm, n);
    interp3(l, a->pos, p);
    if (!usable_normal((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2])) {
        double nd[3];
        record_normal(a, nd);
        for (int k = 0; k < 3; k++) n[k] = (float)nd[k];
    }
    for (int k = 0; k < 3; k++) {
        f->g[k][i] = n[k];
        f->g[3 + k][i] = p[k];
    }
    f->gmat[i] = a->material;
    if (tints) {
        float c[3];
        interp3(l, (const float (*)[3])attr_tints((void *)a), c);
        for (int k = 0; k < 3; k++) f->g[6 + k][i] = c[k];
    }
    if (f->z) f->z[i] = -p[2];
}

static void resolve_gouraud(const attr_gouraud *a, const int64_t e[3], float rgb[3], float *z) {
    float l[3];
    interp_weights(e, a->inv_w, l);
    interp_colour(l, a->col, rgb);
    if (z) *z = l[0] * a->zv[0] + l[1] * a->zv[1] + l[2] * a->zv[2];
}

static void resolve_gouraud_ref(const attr_gouraud *a, const int64_t e[3], float rgb[3], float *z) {
    double l[3], c[3];
    interp_weights_d(e, a->inv_w, l);
    interp_colour_d(l, a->col, c);
    for (int k = 0; k < 3; k++) rgb[k] = (float)c[k];
    if (z) *z = (float)(l[0] * a->zv[0] + l[1] * a->zv[1] + l[2] * a->zv[2]);
}

static void resolve_flat(const attr_flat *a, const int64_t e[3], float rgb[3], float *z) {
    for (int k = 0; k < 3; k++) rgb[k] = a->col[k];
    if (z) {
        double l[3];
        interp_weights_d(e, a->inv_w, l);
        *z = (float)(l[0] * a->zv[0] + l[1] * a->zv[1] + l[2] * a->zv[2]);
    }
}

/* The resolvers of the mode rows (mode.h): pixel i, e its edge functions,
 * won by a record with attributes a. The colour modes write the colour
 * g[0..2]; Phong the G-buffer; each Z when asked for. */
static void store_rgb(fb *f, size_t i, const float rgb[3]) {
    for (int k = 0; k < 3; k++) f->g[k][i] = rgb[k];
}

unsigned shade_resolve_flat(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3], size_t i) {
    (void)ctx;
    float rgb[3];
    resolve_flat(a, e, rgb, f->z ? &f->z[i] : NULL);
    store_rgb(f, i, rgb);
    return 0;
}

unsigned shade_resolve_gouraud(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                               size_t i) {
    (void)ctx;
    float rgb[3];
    resolve_gouraud(a, e, rgb, f->z ? &f->z[i] : NULL);
    store_rgb(f, i, rgb);
    return 0;
}

unsigned shade_resolve_gouraud_ref(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                                   size_t i) {
    (void)ctx;
    float rgb[3];
    resolve_gouraud_ref(a, e, rgb, f->z ? &f->z[i] : NULL);
    store_rgb(f, i, rgb);
    return 0;
}

unsigned shade_resolve_phong(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3], size_t i) {
    resolve_phong(a, ctx->tints, e, f, i);
    return 0;
}

unsigned shade_resolve_phong_ref(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                                 size_t i) {
    float rgb[3];
    resolve_phong_ref(ctx, a, e, rgb, f->z ? &f->z[i] : NULL);
    store_rgb(f, i, rgb);
    return 1;
}

/* One pixel i won by a record: the row's resolver, and the pixel marked
 * resolved. Returns 1 when lighting ran for it (reference Phong), else 0. */
static inline unsigned resolve_pixel(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                                     size_t i) {
    unsigned lit = ctx->mode->resolve(ctx, f, a, e, i);
    f->id[i] = FB_RESOLVED;
    return lit;
}

/* The edge functions step exactly along a row (integers), so runs of a
 * record's pixels need one evaluation at their start. */
uint64_t shade_resolve_record(const shade_ctx *ctx, fb *f, const tri *t, const void *attrs,
                              uint32_t id, int y0, int y1) {
    uint64_t lit = 0;
    int r0 = t->row0 > y0 ? t->row0 : y0, r1 = t->row1 < y1 ? t->row1 : y1;
    int64_t de[3];
    interp_edge_steps(t, de);
    for (int y = r0; y < r1; y++) {
        size_t row = (size_t)y * (size_t)f->width;
        int64_t e[3];
        interp_edges(t, t->col0, y, e);
        for (int x = t->col0; x < t->col1; x++, e[0] += de[0], e[1] += de[1], e[2] += de[2])
            if (f->id[row + (size_t)x] == id) lit += resolve_pixel(ctx, f, attrs, e, row + (size_t)x);
    }
    return lit;
}

uint64_t shade_resolve(const shade_ctx *ctx, fb *f, int y0, int y1) {
    const size_t stride = mode_attr_size(ctx->mode, ctx->tints);
    uint64_t lit = 0;
    for (int y = y0; y < y1; y++) {
        size_t row = (size_t)y * (size_t)f->width;
        uint32_t run = FB_EMPTY; /* the record of the pixel before, with its edges */
        const void *a = NULL;
        int64_t e[3] = {0, 0, 0}, de[3] = {0, 0, 0};
        for (int x = 0; x < f->width; x++) {
            size_t i = row + (size_t)x;
            uint32_t id = f->id[i];
            if (id >= FB_RESOLVED) {
                run = FB_EMPTY;
                continue;
            }
            if (id != run) {
                const tri_arena *ar = &ctx->arenas[id >> RECORD_INDEX_BITS];
                size_t k = id & RECORD_MAX;
                const tri *t = &ar->tris[k];
                a = ar->attrs + k * stride;
                interp_edges(t, x, y, e);
                interp_edge_steps(t, de);
                run = id;
            }
            lit += resolve_pixel(ctx, f, a, e, i);
            e[0] += de[0], e[1] += de[1], e[2] += de[2];
        }
    }
    return lit;
}

uint64_t shade_finish(const shade_ctx *ctx, light_queue *q, fb *f, int y0, int y1, float *rgba,
                      uint64_t *lit) {
    const bool phong = ctx->mode->light_at == MODE_LIGHT_PIXEL;
    const uint64_t before = q->evaluated;
    uint64_t covered = 0;
    for (int y = y0; y < y1; y++) {
        size_t row = (size_t)y * (size_t)f->width;
        float *out = rgba + (size_t)(y - y0) * (size_t)f->width * 4;
        for (int x = 0; x < f->width; x++, out += 4) {
            size_t i = row + (size_t)x;
            if (f->id[i] != FB_RESOLVED) {
                out[0] = ctx->background[0], out[1] = ctx->background[1];
                out[2] = ctx->background[2], out[3] = 0.0f;
                if (f->z) f->z[i] = INFINITY;
                continue;
            }
            covered++;
            out[3] = 1.0f;
            if (phong) {
                float n[3] = {f->g[0][i], f->g[1][i], f->g[2][i]};
                float p[3] = {f->g[3][i], f->g[4][i], f->g[5][i]};
                float tint[3];
                if (ctx->tints) tint[0] = f->g[6][i], tint[1] = f->g[7][i], tint[2] = f->g[8][i];
                light_queue_push(q, n, p, &ctx->materials[f->gmat[i]], ctx->tints ? tint : NULL, out);
            } else {
                out[0] = f->g[0][i], out[1] = f->g[1][i], out[2] = f->g[2][i];
            }
        }
    }
    light_queue_flush(q);
    *lit = q->evaluated - before; /* the lanes the queue gave the kernel */
    return covered;
}
