/*
 * setup — triangle setup (see setup.h for what comes in and goes out).
 */
#include "setup.h"
#include "clip.h"

#include <math.h>
#include <string.h>

void setup_guard_band(int width, int height, double *gx, double *gy) {
    /* x_img = (x_ndc + 1) · W / 2 stays within ±(GUARD_PIXELS − 1) when
     * |x_ndc| ≤ 2 (GUARD_PIXELS − 1) / W − 1; likewise y. */
    *gx = 2.0 * (GUARD_PIXELS - 1) / width - 1.0;
    *gy = 2.0 * (GUARD_PIXELS - 1) / height - 1.0;
}

/* ⌈a / b⌉ for b > 0. */
static int64_t ceil_div(int64_t a, int64_t b) {
    int64_t q = a / b;
    return q + (q * b < a);
}

static int32_t clamp32(int64_t v, int32_t lo, int32_t hi) {
    return v < lo ? lo : (v > hi ? hi : (int32_t)v);
}

/* Weighted sum of a per-vertex attribute: Σ b_k · a[idx_k]. */
static float combine(const double b[3], const float *a, const uint32_t idx[3]) {
    return (float)(b[0] * a[idx[0]] + b[1] * a[idx[1]] + b[2] * a[idx[2]]);
}

static bool is_unit(const double b[3], int k) {
    return b[k] == 1.0 && b[(k + 1) % 3] == 0.0 && b[(k + 2) % 3] == 0.0;
}

static bool reserve(setup_ctx *ctx) {
    tri_list *l = ctx->out;
    if (l->count < l->cap) return true;
    /* Queued colours point into the records: write them before moving. */
    light_queue_flush(ctx->queue);
    /* Both arrays grow alike; if only the first could, the smaller capacity
     * is kept, which stays true of both. */
    size_t cap_t = l->cap, cap_s = l->cap;
    bool ok = illum_grow(ctx->alloc, (void **)&l->tris, &cap_t, l->count + 1, sizeof(tri)) &&
              illum_grow(ctx->alloc, (void **)&l->shades, &cap_s, l->count + 1, sizeof(tri_shade));
    if (ok) l->cap = cap_t < cap_s ? cap_t : cap_s;
    return ok;
}

/* What one source triangle brings to each of its records. */
typedef struct source {
    uint32_t idx[3];
    float nf[3];   /* face normal, front side */
    float pf[3];   /* centroid, view space */
    bool vn_ok;    /* all three vertex normals usable */
    bool clipped;
} source;

/* Gouraud colours at the three source vertices with the face normal,
 * evaluated now (for a clipped triangle, whose records interpolate them). */
static void face_lit_vertices(setup_ctx *ctx, const xform_verts *xv, const source *s,
                              const float n[3], const illum_material *mat, float out[3][3]) {
    for (int k = 0; k < 3; k++) {
        uint32_t i = s->idx[k];
        float p[3] = {xv->vx[i], xv->vy[i], xv->vz[i]};
        light_queue_push(ctx->queue, n, p, mat, out[k]);
    }
    light_queue_flush(ctx->queue);
}

static illum_result emit(setup_ctx *ctx, const xform_verts *xv, const source *s,
                         const illum_material *mat, uint32_t material,
                         const clip_vert *sv[3]) {
    int64_t X[3], Y[3];
    double d[3], inv_w[3];
    for (int k = 0; k < 3; k++) {
        const double *c = sv[k]->c;
        inv_w[k] = 1.0 / c[3];
        double xi = (c[0] * inv_w[k] + 1.0) * 0.5 * ctx->width;
        double yi = (1.0 - c[1] * inv_w[k]) * 0.5 * ctx->height;
        X[k] = llrint(xi * FIXED_ONE);
        Y[k] = llrint(yi * FIXED_ONE);
        d[k] = c[2] * inv_w[k];
    }
    int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area == 0) return ILLUM_OK;
    bool back = area > 0;
    if (back && !mat->double_sided) return ILLUM_OK;

    /* Orient (edge(v0, v1, v2) < 0), then rotate: least (y, x) first. */
    int ord[3] = {0, back ? 2 : 1, back ? 1 : 2};
    int r = 0;
    for (int k = 1; k < 3; k++)
        if (Y[ord[k]] < Y[ord[r]] || (Y[ord[k]] == Y[ord[r]] && X[ord[k]] < X[ord[r]])) r = k;
    int o[3] = {ord[r], ord[(r + 1) % 3], ord[(r + 2) % 3]};

    /* Row and column ranges of the pixel centres it can cover. */
    int64_t ylo = Y[0], yhi = Y[0], xlo = X[0], xhi = X[0];
    for (int k = 1; k < 3; k++) {
        ylo = Y[k] < ylo ? Y[k] : ylo, yhi = Y[k] > yhi ? Y[k] : yhi;
        xlo = X[k] < xlo ? X[k] : xlo, xhi = X[k] > xhi ? X[k] : xhi;
    }
    int32_t row0 = clamp32(ceil_div(ylo - FIXED_HALF, FIXED_ONE), 0, ctx->height);
    int32_t row1 = clamp32(ceil_div(yhi - FIXED_HALF, FIXED_ONE), 0, ctx->height);
    int32_t col0 = clamp32(ceil_div(xlo - FIXED_HALF, FIXED_ONE), 0, ctx->width);
    int32_t col1 = clamp32(ceil_div(xhi - FIXED_HALF, FIXED_ONE), 0, ctx->width);
    if (row0 >= row1 || col0 >= col1) return ILLUM_OK;

    if (!reserve(ctx)) return ILLUM_OUT_OF_MEMORY;
    tri *t = &ctx->out->tris[ctx->out->count];
    tri_shade *sh = &ctx->out->shades[ctx->out->count];
    ctx->out->count++;
    ctx->front++;

    for (int j = 0; j < 3; j++) t->x[j] = (int32_t)X[o[j]], t->y[j] = (int32_t)Y[o[j]];
    t->row0 = row0, t->row1 = row1;
    /* Depth plane from the canonical vertices, in pixels. */
    double dx1 = (double)(X[o[1]] - X[o[0]]) / FIXED_ONE, dy1 = (double)(Y[o[1]] - Y[o[0]]) / FIXED_ONE;
    double dx2 = (double)(X[o[2]] - X[o[0]]) / FIXED_ONE, dy2 = (double)(Y[o[2]] - Y[o[0]]) / FIXED_ONE;
    double dd1 = d[o[1]] - d[o[0]], dd2 = d[o[2]] - d[o[0]];
    double det = dx1 * dy2 - dx2 * dy1;
    t->z0 = (float)d[o[0]];
    t->zdx = (float)((dd1 * dy2 - dd2 * dy1) / det);
    t->zdy = (float)((dx1 * dd2 - dx2 * dd1) / det);

    /* Attributes at the record's vertices. */
    float flip = back ? -1.0f : 1.0f;
    for (int c = 0; c < 3; c++) sh->nf[c] = flip * s->nf[c];
    sh->material = material;
    for (int j = 0; j < 3; j++) {
        const double *b = sv[o[j]]->b;
        sh->inv_w[j] = (float)inv_w[o[j]];
        sh->pos[j][0] = combine(b, xv->vx, s->idx);
        sh->pos[j][1] = combine(b, xv->vy, s->idx);
        sh->pos[j][2] = combine(b, xv->vz, s->idx);
        if (ctx->shading == ILLUM_SHADING_PHONG) {
            if (s->vn_ok) {
                sh->nrm[j][0] = flip * combine(b, xv->nx, s->idx);
                sh->nrm[j][1] = flip * combine(b, xv->ny, s->idx);
                sh->nrm[j][2] = flip * combine(b, xv->nz, s->idx);
            } else {
                memcpy(sh->nrm[j], sh->nf, sizeof sh->nf);
            }
        } else if (ctx->shading == ILLUM_SHADING_GOURAUD && s->vn_ok) {
            const float *col = xv->col[back];
            for (int c = 0; c < 3; c++)
                sh->col[j][c] = (float)(b[0] * col[3 * s->idx[0] + c] + b[1] * col[3 * s->idx[1] + c] +
                                        b[2] * col[3 * s->idx[2] + c]);
        }
    }
    if (ctx->shading == ILLUM_SHADING_FLAT) {
        light_queue_push(ctx->queue, sh->nf, s->pf, mat, sh->col[0]);
    } else if (ctx->shading == ILLUM_SHADING_GOURAUD && !s->vn_ok) {
        if (!s->clipped) {
            for (int j = 0; j < 3; j++) light_queue_push(ctx->queue, sh->nf, sh->pos[j], mat, sh->col[j]);
        } else {
            float lit[3][3];
            face_lit_vertices(ctx, xv, s, sh->nf, mat, lit);
            for (int j = 0; j < 3; j++) {
                const double *b = sv[o[j]]->b;
                for (int c = 0; c < 3; c++)
                    sh->col[j][c] = (float)(b[0] * lit[0][c] + b[1] * lit[1][c] + b[2] * lit[2][c]);
            }
        }
    }
    return ILLUM_OK;
}

static bool finite4(const xform_verts *xv, uint32_t i) {
    return isfinite(xv->cx[i]) && isfinite(xv->cy[i]) && isfinite(xv->cz[i]) &&
           isfinite(xv->cw[i]) && isfinite(xv->vz[i]);
}

illum_result setup_mesh(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                        const xform_verts *xv) {
    const illum_material *mat = &ctx->materials[m->material];
    for (uint32_t t = 0; t < m->triangle_count; t++) {
        source s = {.idx = {m->indices[3 * t], m->indices[3 * t + 1], m->indices[3 * t + 2]}};
        if (!finite4(xv, s.idx[0]) || !finite4(xv, s.idx[1]) || !finite4(xv, s.idx[2])) {
            ctx->nonfinite++;
            continue;
        }
        double in[3][4];
        for (int k = 0; k < 3; k++) {
            uint32_t i = s.idx[k];
            in[k][0] = xv->cx[i], in[k][1] = xv->cy[i], in[k][2] = xv->cz[i], in[k][3] = xv->cw[i];
        }
        clip_vert poly[CLIP_MAX_VERTS];
        int n = clip_triangle(in, ctx->gx, ctx->gy, poly);
        if (n == 0) continue;
        s.clipped = !(n == 3 && is_unit(poly[0].b, 0) && is_unit(poly[1].b, 1) && is_unit(poly[2].b, 2));
        if (!xform_face_normal(xm, &m->positions[3 * s.idx[0]], &m->positions[3 * s.idx[1]],
                               &m->positions[3 * s.idx[2]], s.nf)) {
            /* No direction in model space: face the viewer. */
            s.nf[0] = 0.0f, s.nf[1] = 0.0f, s.nf[2] = 1.0f;
        }
        s.vn_ok = xv->normal_ok[s.idx[0]] && xv->normal_ok[s.idx[1]] && xv->normal_ok[s.idx[2]];
        for (int c = 0; c < 3; c++) {
            const float *v = c == 0 ? xv->vx : c == 1 ? xv->vy : xv->vz;
            s.pf[c] = (float)(((double)v[s.idx[0]] + v[s.idx[1]] + v[s.idx[2]]) / 3.0);
        }
        for (int k = 1; k + 1 < n; k++) {
            const clip_vert *sv[3] = {&poly[0], &poly[k], &poly[k + 1]};
            illum_result r = emit(ctx, xv, &s, mat, m->material, sv);
            if (r != ILLUM_OK) return r;
        }
    }
    return ILLUM_OK;
}
