/*
 * shade — the shading pass (see shade.h).
 */
#include "shade.h"
#include "interp.h"

#include <math.h>

static bool usable_normal(double len2) {
    return len2 >= 1e-24 && isfinite(len2);
}

static void shade_pixel_ref(const shade_ctx *ctx, const tri *t, const tri_shade *s, int x, int y,
                            float *rgba, float *z) {
    double l[3], c[3];
    interp_weights_d(t, s, x, y, l);
    if (ctx->shading == ILLUM_SHADING_PHONG) {
        const illum_material *m = &ctx->materials[s->material];
        light_point_d pt = {.shininess = m->shininess};
        interp3_d(l, s->nrm, pt.n);
        interp3_d(l, s->pos, pt.p);
        if (!usable_normal(pt.n[0] * pt.n[0] + pt.n[1] * pt.n[1] + pt.n[2] * pt.n[2]))
            for (int k = 0; k < 3; k++) pt.n[k] = s->nf[k];
        for (int k = 0; k < 3; k++) {
            pt.ka[k] = m->ka[k];
            pt.kd[k] = m->kd[k];
            pt.ks[k] = m->ks[k];
        }
        light_ref(ctx->env, &pt, c);
    } else if (ctx->shading == ILLUM_SHADING_GOURAUD) {
        interp3_d(l, s->col, c);
    } else {
        for (int k = 0; k < 3; k++) c[k] = s->col[0][k];
    }
    for (int k = 0; k < 3; k++) rgba[k] = (float)c[k];
    if (z) *z = (float)-(l[0] * s->pos[0][2] + l[1] * s->pos[1][2] + l[2] * s->pos[2][2]);
}

static void shade_pixel(const shade_ctx *ctx, const tri *t, const tri_shade *s, int x, int y,
                        float *rgba, float *z) {
    float l[3];
    interp_weights(t, s, x, y, l);
    if (ctx->shading == ILLUM_SHADING_PHONG) {
        float n[3], p[3];
        interp3(l, s->nrm, n);
        interp3(l, s->pos, p);
        if (!usable_normal((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]))
            for (int k = 0; k < 3; k++) n[k] = s->nf[k];
        light_queue_push(ctx->queue, n, p, &ctx->materials[s->material], rgba);
    } else if (ctx->shading == ILLUM_SHADING_GOURAUD) {
        interp3(l, s->col, rgba);
    } else {
        for (int k = 0; k < 3; k++) rgba[k] = s->col[0][k];
    }
    if (z) *z = -(l[0] * s->pos[0][2] + l[1] * s->pos[1][2] + l[2] * s->pos[2][2]);
}

void shade_rows(const shade_ctx *ctx, fb *f, int y0, int y1, shade_stats *stats) {
    const tri_list *tl = ctx->tris;
    uint64_t covered = 0;
    for (int y = y0; y < y1; y++) {
        for (int x = 0; x < f->width; x++) {
            size_t i = (size_t)y * (size_t)f->width + (size_t)x;
            uint32_t id = f->id[i];
            if (id == FB_EMPTY) continue;
            covered++;
            float *rgba = &f->rgba[4 * i], *z = f->z ? &f->z[i] : NULL;
            if (ctx->reference) shade_pixel_ref(ctx, &tl->tris[id], &tl->shades[id], x, y, rgba, z);
            else shade_pixel(ctx, &tl->tris[id], &tl->shades[id], x, y, rgba, z);
            rgba[3] = 1.0f;
        }
    }
    if (ctx->queue) light_queue_flush(ctx->queue);
    stats->covered += covered;
    stats->shaded += ctx->shading == ILLUM_SHADING_PHONG ? covered : 0;
}
