/*
 * shade — resolve and light (see shade.h). Compiled twice: here at the
 * baseline ISA, and by shade_avx2.c (SHADE_ISA = avx2) for the resolvers'
 * AVX2 twins, every function of its copy named with the suffix.
 */
#ifdef SHADE_ISA
#define SHADE_CAT2(name, isa) name##_##isa
#define SHADE_CAT(name, isa) SHADE_CAT2(name, isa)
#define shade_resolve_flat SHADE_CAT(shade_resolve_flat, SHADE_ISA)
#define shade_resolve_gouraud SHADE_CAT(shade_resolve_gouraud, SHADE_ISA)
#define shade_resolve_gouraud_ref SHADE_CAT(shade_resolve_gouraud_ref, SHADE_ISA)
#define shade_resolve_phong SHADE_CAT(shade_resolve_phong, SHADE_ISA)
#define shade_resolve_phong_ref SHADE_CAT(shade_resolve_phong_ref, SHADE_ISA)
#define shade_resolve_record SHADE_CAT(shade_resolve_record, SHADE_ISA)
#define shade_resolve SHADE_CAT(shade_resolve, SHADE_ISA)
#define shade_background SHADE_CAT(shade_background, SHADE_ISA)
#define shade_finish SHADE_CAT(shade_finish, SHADE_ISA)
#define shade_resolver SHADE_CAT(shade_resolver, SHADE_ISA)
#define shade_record_resolver SHADE_CAT(shade_record_resolver, SHADE_ISA)
#define shade_tex_sample SHADE_CAT(shade_tex_sample, SHADE_ISA)
#define shade_tex_material SHADE_CAT(shade_tex_material, SHADE_ISA)
#endif

#include "shade.h"
#include "interp.h"
#include "light.h"

#include <math.h>
#include <string.h>

#if defined(SHADE_TWINS) && !defined(SHADE_ISA)
_Thread_local void (*shade_pending)(void);
#endif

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

/* ---- Textured materials (SHADING.md §10) -------------------------------- */

/* Out of line: the untextured resolvers stay as they were. */
#if defined(__GNUC__) || defined(__clang__)
#define SHADE_COLD __attribute__((noinline))
#else
#define SHADE_COLD
#endif

/* Inlined at every call (GCC otherwise keeps one copy of a function called
 * twice, a call a pixel). */
#if defined(__GNUC__) || defined(__clang__)
#define SHADE_INLINE static inline __attribute__((always_inline))
#else
#define SHADE_INLINE static inline
#endif

/* The record's attr_tex when its material is textured, else NULL. */
static inline const attr_tex *textured(const shade_ctx *ctx, const void *a) {
    if (!ILLUM_WITH_TEXTURES || !ctx->tex) return NULL;
    const attr_tex *t = attr_tex_at(a, mode_attr_size(ctx->mode, ctx->tints, false));
    return t->material == ATTR_UNTEXTURED ? NULL : t;
}

/* The material of a textured record at the pixel of edge functions e
 * (stepping de in x), tint its vertex colour there or NULL. */
static void pixel_material(const shade_ctx *ctx, const attr_tex *t, const float inv_w[3],
                           const int64_t e[3], const int64_t de[3], const float *tint,
                           tex_material *out) {
    const float dex[3] = {(float)de[0], (float)de[1], (float)de[2]};
    const illum_material *m = &ctx->materials[t->material];
    float uv[2][6];
    tex_uv(e, dex, t->dey, inv_w, t->uv[0], uv[0]);
    if (tex_material_set1(m)) tex_uv(e, dex, t->dey, inv_w, t->uv[1], uv[1]);
    tex_material_at(ctx->textures, m, (const float(*)[6])uv, tint, out);
}

/* The normal texture's N = T n.x + B n.y + N n.z, B = w (N × T), N and T
 * the interpolated ones normalised (weights l); the kernel (and
 * light_ref) normalises the result, as §10's normalize; n unchanged when
 * the record has no tangent or a length is 0. */
static void bend_normal(const attr_tex *t, const tex_material *tm, const float l[3], float n[3]) {
    if (!tm->bent || !t->phong.has_tan) return;
    float T[4];
    for (int c = 0; c < 4; c++)
        T[c] = l[0] * t->phong.tan[0][c] + l[1] * t->phong.tan[1][c] + l[2] * t->phong.tan[2][c];
    const float ln = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const float lt = sqrtf(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]);
    if (!(ln > 0.0f) || !(lt > 0.0f) || !isfinite(ln) || !isfinite(lt)) return;
    float N[3], U[3], B[3], out[3];
    const float rn = 1.0f / ln, rt = 1.0f / lt;
    for (int c = 0; c < 3; c++) N[c] = n[c] * rn, U[c] = T[c] * rt;
    const float w = T[3] < 0.0f ? -1.0f : 1.0f;
    B[0] = w * (N[1] * U[2] - N[2] * U[1]);
    B[1] = w * (N[2] * U[0] - N[0] * U[2]);
    B[2] = w * (N[0] * U[1] - N[1] * U[0]);
    for (int c = 0; c < 3; c++) out[c] = U[c] * tm->nmap[0] + B[c] * tm->nmap[1] + N[c] * tm->nmap[2];
    const float lo = out[0] * out[0] + out[1] * out[1] + out[2] * out[2];
    if (!(lo > 0.0f) || !isfinite(lo)) return;
    for (int c = 0; c < 3; c++) n[c] = out[c];
}

#ifndef SHADE_ISA /* the twins run texture_kernel.h's lanes instead */
/* Phong lanes [i0, i0 + k) of a textured record (already holding its
 * normals and positions): the material per pixel and the bent normal. */
static SHADE_COLD void phong_textured(const shade_ctx *ctx, const attr_phong *ap,
                                      const attr_tex *t, const int64_t e[3], const int64_t de[3],
                                      light_queue *q, int i0, int k) {
    light_batch *b = &q->batch;
    const float(*tv)[3] = ctx->tints ? (const float(*)[3])attr_tints((void *)ap) : NULL;
    for (int j = 0; j < k; j++) {
        const int64_t ej[3] = {e[0] + j * de[0], e[1] + j * de[1], e[2] + j * de[2]};
        float l[3], tint[3];
        interp_weights(ej, ap->inv_w, l);
        if (tv) interp3(l, tv, tint);
        tex_material tm;
        pixel_material(ctx, t, ap->inv_w, ej, de, tv ? tint : NULL, &tm);
        const int i = i0 + j;
        for (int c = 0; c < 3; c++) {
            b->ka[c][i] = tm.ka[c], b->kd[c][i] = tm.kd[c], b->ks[c][i] = tm.ks[c];
            q->emissive[i][c] = tm.emissive[c];
        }
        q->any_emissive |= tm.emissive[0] != 0.0f || tm.emissive[1] != 0.0f || tm.emissive[2] != 0.0f;
        b->shininess[i] = tm.shininess;
        if (tm.bent) {
            float n[3] = {b->nx[i], b->ny[i], b->nz[i]};
            bend_normal(t, &tm, l, n);
            b->nx[i] = n[0], b->ny[i] = n[1], b->nz[i] = n[2];
        }
    }
}
#endif

/* k · x, exactly 0 when k is 0 (SHADING.md §8: an overflowed factor
 * makes no NaN through a zero reflectance). */
static inline float term(float k, float x) {
    return k == 0.0f ? 0.0f : k * x;
}

/* Flat and Gouraud, textured: C = k_a I_a + k_d Σ D + k_s Σ S + emission,
 * the material at the pixel, the light (d, s) interpolated by the caller. */
static void split_pixel(const shade_ctx *ctx, const attr_tex *t, const float inv_w[3],
                        const int64_t e[3], const int64_t de[3], const float d[3], const float s[3],
                        const float tint[3], float rgb[3]) {
    tex_material tm;
    pixel_material(ctx, t, inv_w, e, de, tint, &tm);
    const float *ia = ctx->env->ambient;
    for (int c = 0; c < 3; c++)
        rgb[c] = term(tm.ka[c], ia[c]) + term(tm.kd[c], d[c]) + term(tm.ks[c], s[c]) + tm.emissive[c];
}

static void resolve_gouraud_tex(const shade_ctx *ctx, const attr_tex *t, const attr_gouraud *a,
                                const int64_t e[3], const int64_t de[3], bool ref, float rgb[3],
                                float *z) {
    float d[3], s[3], tint[3];
    if (ref) {
        double l[3], dd[3], sd[3], td[3];
        interp_weights_d(e, a->inv_w, l);
        interp_colour_d(l, t->split.d, dd);
        interp_colour_d(l, t->split.s, sd);
        interp_colour_d(l, t->split.tint, td);
        for (int c = 0; c < 3; c++) d[c] = (float)dd[c], s[c] = (float)sd[c], tint[c] = (float)td[c];
        if (z) *z = (float)(l[0] * a->zv[0] + l[1] * a->zv[1] + l[2] * a->zv[2]);
    } else {
        float l[3];
        interp_weights(e, a->inv_w, l);
        interp_colour(l, t->split.d, d);
        interp_colour(l, t->split.s, s);
        interp_colour(l, t->split.tint, tint);
        if (z) *z = l[0] * a->zv[0] + l[1] * a->zv[1] + l[2] * a->zv[2];
    }
    split_pixel(ctx, t, a->inv_w, e, de, d, s, tint, rgb);
}

static void resolve_phong_ref(const shade_ctx *ctx, const attr_phong *a, const int64_t e[3],
                              const int64_t de[3], float rgb[3], float *z) {
    double l[3];
    interp_weights_d(e, a->inv_w, l);
    const illum_material *m = &ctx->materials[a->material];
    light_point_d pt = {.shininess = m->shininess};
    interp3_d(l, a->nrm, pt.n);
    interp3_d(l, a->pos, pt.p);
    if (!usable_normal(pt.n[0] * pt.n[0] + pt.n[1] * pt.n[1] + pt.n[2] * pt.n[2])) record_normal(a, pt.n);
    double tint[3] = {1.0, 1.0, 1.0};
    if (ctx->tints) interp3_d(l, (const float (*)[3])attr_tints((void *)a), tint);
    const attr_tex *t = textured(ctx, a);
    if (t) { /* the material sampled as the fast path does (float), lit in double */
        const float tf[3] = {(float)tint[0], (float)tint[1], (float)tint[2]};
        const float lf[3] = {(float)l[0], (float)l[1], (float)l[2]};
        tex_material tm;
        pixel_material(ctx, t, a->inv_w, e, de, ctx->tints ? tf : NULL, &tm);
        float n[3] = {(float)pt.n[0], (float)pt.n[1], (float)pt.n[2]};
        bend_normal(t, &tm, lf, n);
        for (int k = 0; k < 3; k++) {
            if (tm.bent) pt.n[k] = n[k];
            pt.ka[k] = tm.ka[k], pt.kd[k] = tm.kd[k], pt.ks[k] = tm.ks[k];
        }
        pt.shininess = tm.shininess;
        double c[3];
        light_ref(ctx->env, &pt, c);
        for (int k = 0; k < 3; k++) rgb[k] = (float)(c[k] + tm.emissive[k]);
        if (z) *z = (float)-pt.p[2];
        return;
    }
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

/* Phong's fast path, RUN_LANES pixels a step (GCC/clang vector extensions:
 * whole vectors on any ISA), each lane the operations of interp_weights
 * and interp3 in their order, so every pixel has the bits the one-pixel
 * code gives it. The edge functions are carried in double: they are
 * integers below 2^50 (fixed.h), exact there, and (float)E rounds them as
 * the int64 conversion does. */
#ifdef SHADE_ISA
#define RUN_LANES 8 /* AVX2: the floats of a vector in one register, its doubles in two */
#else
#define RUN_LANES 4
#endif
/* The small build (ILLUM_SMALL, issue 16) leaves the vectors out: every
 * pixel the one-pixel way, the same bits in less code (and no record's
 * pixels gathered: run by run). */
#ifdef ILLUM_SMALL
#define SHADE_SMALL 1
#else
#define SHADE_SMALL 0
#endif
typedef float run_vf __attribute__((vector_size(4 * RUN_LANES)));
typedef double run_vd __attribute__((vector_size(8 * RUN_LANES)));
typedef int32_t run_vi __attribute__((vector_size(4 * RUN_LANES)));

static inline run_vf lerp_v(const run_vf l[3], const float a[3][3], int c) {
    return l[0] * a[0][c] + l[1] * a[1][c] + l[2] * a[2][c];
}

/* One lane of phong_lanes the one-pixel way (interp.h), with the same bits:
 * cheaper for the runs of one or two pixels that small records make. */
SHADE_INLINE void phong_lane(const attr_phong *a, const float (*tv)[3], const int64_t e[3], light_batch *b,
                       int i) {
    float l[3], n[3], p[3];
    interp_weights(e, a->inv_w, l);
    interp3(l, a->nrm, n);
    interp3(l, a->pos, p);
    b->nx[i] = n[0], b->ny[i] = n[1], b->nz[i] = n[2];
    b->px[i] = p[0], b->py[i] = p[1], b->pz[i] = p[2];
    if (tv) {
        float t[3];
        interp3(l, tv, t);
        for (int c = 0; c < 3; c++) b->ka[c][i] *= t[c], b->kd[c][i] *= t[c];
    }
}

/* The edge functions of a run's first RUN_LANES pixels, and their step to
 * the next RUN_LANES, in double (exact: integers below 2^50). */
static inline void edges_v(const int64_t e[3], const int64_t de[3], run_vd ev[3], run_vd step[3]) {
    run_vd lane;
    for (int j = 0; j < RUN_LANES; j++) lane[j] = j;
    for (int c = 0; c < 3; c++) {
        ev[c] = (double)e[c] + lane * (double)de[c];
        step[c] = (run_vd){0} + (double)RUN_LANES * (double)de[c];
    }
}

/* interp_weights lane by lane, from the edge functions ev. */
static inline void weights_of(const run_vd ev[3], const float inv_w[3], run_vf l[3]) {
    run_vf w[3];
    for (int c = 0; c < 3; c++) w[c] = __builtin_convertvector(ev[c], run_vf) * inv_w[c];
    run_vf inv = 1.0f / (w[0] + w[1] + w[2]);
    for (int c = 0; c < 3; c++) l[c] = w[c] * inv;
}

/* weights_of, and ev steps on. */
static inline void weights_v(run_vd ev[3], const run_vd step[3], const float inv_w[3], run_vf l[3]) {
    weights_of(ev, inv_w, l);
    for (int c = 0; c < 3; c++) ev[c] += step[c];
}

/* The pixels of a small record that it won, gathered from its box
 * (shade_resolve_record): their indices in the planes and their columns
 * and rows (x | y << 16), RUN_LANES entries of padding so that a last
 * partial vector reads within the arrays; and the record's edge functions
 * as E_i = a_i·X + b_i·Y + c_i at the fixed-point centre (X, Y): every
 * product and sum an integer below 2^50 (fixed.h), exact in double, so
 * E_i is interp_edges' to the bit. */
typedef struct points {
    int n;
    double a[3], b[3], c[3];
    uint32_t at[SHADE_RECORD_PIXELS];
    uint32_t xy[SHADE_RECORD_PIXELS + RUN_LANES];
} points;

/* Lanes i … i + RUN_LANES of a run (p NULL: weights from ev, stepped) or
 * of points from + i (their edge functions from p's planes). */
static inline void weights_next(const points *p, int i, run_vd ev[3], const run_vd step[3],
                                const float inv_w[3], run_vf l[3]) {
    if (!p) {
        weights_v(ev, step, inv_w, l);
        return;
    }
    run_vi xy;
    memcpy(&xy, p->xy + i, sizeof xy);
    const run_vd X = __builtin_convertvector(xy & 0xffff, run_vd) * (double)FIXED_ONE + FIXED_HALF;
    const run_vd Y = __builtin_convertvector(xy >> 16, run_vd) * (double)FIXED_ONE + FIXED_HALF;
    run_vd e[3];
    for (int c = 0; c < 3; c++) e[c] = p->a[c] * X + p->b[c] * Y + p->c[c];
    weights_of(e, inv_w, l);
}

/* phong_lanes' k pixels RUN_LANES at a time, the last vector perhaps partial
 * (its lanes past k are not stored), the view depth −p_z into z (unless
 * NULL): a run's pixels from edge functions e stepping de, z[0 … k); or
 * (p not NULL) points from … from + k, z at their indices. Returns false
 * when some normal may have no length: a float
 * N · N in [1e-20, 1e30] makes usable_normal's double sum ≥ 1e-24 and
 * finite (float rounds it by far less than the margin, and a component
 * that underflowed only lowers it), so only lanes outside need the exact
 * test. */
static inline bool phong_vectors(const attr_phong *a, const float (*tv)[3], const int64_t e[3],
                                 const int64_t de[3], const points *p, int from, light_batch *b,
                                 int i0, int k, float *z) {
    float *const nv[3] = {b->nx + i0, b->ny + i0, b->nz + i0};
    float *const pv[3] = {b->px + i0, b->py + i0, b->pz + i0};
    run_vd ev[3], step[3];
    if (!p) edges_v(e, de, ev, step);
    run_vi sure = (run_vi){0} - 1;
    for (int i = 0; i < k; i += RUN_LANES) {
        run_vf l[3], v[10];
        weights_next(p, from + i, ev, step, a->inv_w, l);
        for (int c = 0; c < 3; c++) {
            v[c] = lerp_v(l, a->nrm, c), v[3 + c] = lerp_v(l, a->pos, c);
            if (tv) v[6 + c] = lerp_v(l, tv, c);
        }
        v[9] = -v[5];
        const run_vf len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        const int m = k - i < RUN_LANES ? k - i : RUN_LANES;
        if (m == RUN_LANES) {
            sure &= (len2 >= 1e-20f) & (len2 <= 1e30f);
            for (int c = 0; c < 3; c++) {
                memcpy(nv[c] + i, &v[c], sizeof v[c]);
                memcpy(pv[c] + i, &v[3 + c], sizeof v[c]);
                if (!tv) continue;
                run_vf ka, kd;
                memcpy(&ka, b->ka[c] + i0 + i, sizeof ka);
                memcpy(&kd, b->kd[c] + i0 + i, sizeof kd);
                ka *= v[6 + c], kd *= v[6 + c];
                memcpy(b->ka[c] + i0 + i, &ka, sizeof ka);
                memcpy(b->kd[c] + i0 + i, &kd, sizeof kd);
            }
            if (z && !p) memcpy(z + i, &v[9], sizeof v[9]);
            if (z && p)
                for (int j = 0; j < RUN_LANES; j++) z[p->at[from + i + j]] = v[9][j];
            continue;
        }
        for (int j = 0; j < m; j++) {
            sure[0] &= len2[j] >= 1e-20f && len2[j] <= 1e30f ? -1 : 0;
            for (int c = 0; c < 3; c++) {
                nv[c][i + j] = v[c][j], pv[c][i + j] = v[3 + c][j];
                if (tv) b->ka[c][i0 + i + j] *= v[6 + c][j], b->kd[c][i0 + i + j] *= v[6 + c][j];
            }
            if (z) z[p ? p->at[from + i + j] : (uint32_t)(i + j)] = v[9][j];
        }
    }
    bool all = true;
    for (int j = 0; j < RUN_LANES; j++) all = all && sure[j];
    return all;
}

/* Lanes [i0, i0 + k) whose interpolated normal has no length: the
 * record's plane normal instead (rare). */
SHADE_INLINE void phong_fix_normals(const attr_phong *a, light_batch *b, int i0, int k) {
    for (int i = i0; i < i0 + k; i++) {
        const float f2 = b->nx[i] * b->nx[i] + b->ny[i] * b->ny[i] + b->nz[i] * b->nz[i];
        if (f2 >= 1e-20f && f2 <= 1e30f) continue; /* usable for sure (phong_vectors) */
        const double x = b->nx[i], y = b->ny[i], zz = b->nz[i];
        if (!usable_normal(x * x + y * y + zz * zz)) {
            double nd[3];
            record_normal(a, nd);
            b->nx[i] = (float)nd[0], b->ny[i] = (float)nd[1], b->nz[i] = (float)nd[2];
        }
    }
}

/* Interpolates the k pixels of a run from edge functions e (stepping de)
 * into lanes [i0, i0 + k) of the queue's batch (light_queue_lanes):
 * normal, position, and the tint multiplied into k_a and k_d; the view
 * depth −p_z into z (unless NULL). */
static void phong_lanes(const attr_phong *a, bool tints, const int64_t e[3], const int64_t de[3],
                        light_batch *b, int i0, int k, float *z) {
    const float(*tv)[3] = tints ? (const float(*)[3])attr_tints((void *)a) : NULL;
    if (!SHADE_SMALL && k >= RUN_LANES / 2 && phong_vectors(a, tv, e, de, NULL, 0, b, i0, k, z))
        return;
    if (SHADE_SMALL || k < RUN_LANES / 2) {
        for (int i = 0; i < k; i++) {
            const int64_t ei[3] = {e[0] + i * de[0], e[1] + i * de[1], e[2] + i * de[2]};
            phong_lane(a, tv, ei, b, i0 + i);
            if (z) z[i] = -b->pz[i0 + i];
        }
    }
    phong_fix_normals(a, b, i0, k);
}

static inline void resolve_gouraud(const attr_gouraud *a, const int64_t e[3], float rgb[3], float *z) {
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

static inline void resolve_flat(const attr_flat *a, const int64_t e[3], float rgb[3], float *z) {
    for (int k = 0; k < 3; k++) rgb[k] = a->col[k];
    if (z) {
        double l[3];
        interp_weights_d(e, a->inv_w, l);
        *z = (float)(l[0] * a->zv[0] + l[1] * a->zv[1] + l[2] * a->zv[2]);
    }
}

/* The resolvers of the mode rows (mode.h): a run of n pixels, the edge
 * functions stepped exactly (integers) from one pixel to the next. */
#define RUN(body)                                                                                  \
    do {                                                                                           \
        int64_t e_[3] = {e[0], e[1], e[2]};                                                        \
        for (int k = 0; k < n; k++, e_[0] += de[0], e_[1] += de[1], e_[2] += de[2]) {             \
            float *px = rgba + 4 * k, *pz = z ? z + k : NULL;                                      \
            body;                                                                                  \
            px[3] = 1.0f;                                                                          \
        }                                                                                          \
    } while (0)

/* The runs of textured flat and Gouraud records (the twins: split_run_v). */
#ifndef SHADE_ISA
static SHADE_COLD void run_flat_tex(const shade_ctx *ctx, const attr_tex *t, const void *a,
                                    const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                    float *z) {
    const attr_flat *f = a;
    RUN(resolve_flat(a, e_, px, pz);
        split_pixel(ctx, t, f->inv_w, e_, de, t->split.d[0], t->split.s[0], t->split.tint[0], px));
}
#endif

static SHADE_COLD void run_gouraud_tex(const shade_ctx *ctx, const attr_tex *t, const void *a,
                                       const int64_t e[3], const int64_t de[3], bool ref, int n,
                                       float *rgba, float *z) {
    RUN(resolve_gouraud_tex(ctx, t, a, e_, de, ref, px, pz));
}

#ifdef SHADE_ISA
/* ---- Textured records, TEX_LANES pixels a step (texture_kernel.h) ------- */

#include "texture_kernel.h"

/* Runs are short (FlightHelmet at 1920 × 1080: half of Phong's runs are
 * one pixel), so a run's textured pixels are staged — their uv sets,
 * tint, tangent and split light, computed as the one-pixel code does —
 * and sampled later, TEX_LANES of one material at a time, across runs and
 * records: before the light queue flushes (Phong's lanes must hold their
 * material by then), when the stage is full, and at the end of
 * shade_resolve (shade_pending). */
enum { STAGE = LIGHT_BATCH, STAGE_PAD = STAGE + TEX_LANES };
typedef struct tex_stage {
    int n;
    const shade_ctx *ctx;
    uint32_t material[STAGE];
    int32_t has_tan[STAGE_PAD];/* Phong: −1 where the record has TANGENT */
    int lane[STAGE];          /* Phong: the queue's lane */
    float *dst[STAGE];        /* flat, Gouraud: the pixel */
    _Alignas(64) float uv[2][6][STAGE_PAD];
    _Alignas(64) float tint[3][STAGE_PAD];
    _Alignas(64) float tan[4][STAGE_PAD];     /* Phong: the interpolated T */
    _Alignas(64) float light[2][3][STAGE_PAD]; /* flat, Gouraud: Σ D, Σ S */
} tex_stage;

static _Thread_local tex_stage stage;

/* n ≤ TEX_LANES floats to and from a vector (the lanes past n untouched). */
static inline void tv_store(float *dst, tex_vf v, int n) {
    if (n == TEX_LANES) {
        memcpy(dst, &v, sizeof v);
        return;
    }
    for (int k = 0; k < n; k++) dst[k] = v[k];
}

static inline tex_vf tv_load(const float *src, int n) {
    tex_vf v = {0};
    if (n == TEX_LANES) memcpy(&v, src, sizeof v);
    else
        for (int k = 0; k < n; k++) v[k] = src[k];
    return v;
}

/* term, lane by lane. */
static inline tex_vf term_v(tex_vf k, tex_vf x) {
    return tv_sel(k == 0.0f, (tex_vf){0}, k * x);
}

/* bend_normal, lane by lane, T the interpolated tangent; only the lanes of
 * has_tan. */
static void bend_normal_v(const tex_material_v *tm, const tex_vf T[4], tex_vi has_tan, tex_vf n[3]) {
    const tex_vf ln = tv_sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const tex_vf lt = tv_sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]);
    tex_vi ok = has_tan & (ln > 0.0f) & (lt > 0.0f) & (ln <= FLT_MAX) & (lt <= FLT_MAX);
    tex_vf N[3], U[3], B[3], out[3];
    const tex_vf rn = 1.0f / ln, rt = 1.0f / lt, zero = {0};
    for (int c = 0; c < 3; c++) N[c] = n[c] * rn, U[c] = T[c] * rt;
    const tex_vf w = tv_sel(T[3] < 0.0f, zero - 1.0f, zero + 1.0f);
    B[0] = w * (N[1] * U[2] - N[2] * U[1]);
    B[1] = w * (N[2] * U[0] - N[0] * U[2]);
    B[2] = w * (N[0] * U[1] - N[1] * U[0]);
    for (int c = 0; c < 3; c++) out[c] = U[c] * tm->nmap[0] + B[c] * tm->nmap[1] + N[c] * tm->nmap[2];
    const tex_vf lo = out[0] * out[0] + out[1] * out[1] + out[2] * out[2];
    ok &= (lo > 0.0f) & (lo <= FLT_MAX);
    for (int c = 0; c < 3; c++) n[c] = tv_sel(ok, out[c], n[c]);
}

/* Staged lanes [i, i + m) of one material: sampled, and their results
 * where they go. */
static void stage_finish_lanes(const shade_ctx *ctx, int i, int m) {
    tex_stage *s = &stage;
    const illum_material *mat = &ctx->materials[s->material[i]];
    const bool phong = ctx->mode->light_at == MODE_LIGHT_PIXEL;
    tex_vf uv[2][6], tint[3];
    for (int k = 0; k < 2; k++)
        for (int c = 0; c < 6; c++) memcpy(&uv[k][c], s->uv[k][c] + i, sizeof uv[k][c]);
    for (int c = 0; c < 3; c++) memcpy(&tint[c], s->tint[c] + i, sizeof tint[c]);
    tex_material_v tm;
    tv_material(ctx->textures, mat, (const tex_vf(*)[6])uv, !phong || ctx->tints ? tint : NULL, &tm);
    if (!phong) {
        const float *ia = ctx->env->ambient;
        const tex_vf zero = {0};
        tex_vf rgb[3];
        for (int c = 0; c < 3; c++) {
            tex_vf d, sp;
            memcpy(&d, s->light[0][c] + i, sizeof d), memcpy(&sp, s->light[1][c] + i, sizeof sp);
            rgb[c] = term_v(tm.ka[c], zero + ia[c]) + term_v(tm.kd[c], d) + term_v(tm.ks[c], sp) +
                     tm.emissive[c];
        }
        for (int k = 0; k < m; k++) {
            float *px = s->dst[i + k];
            px[0] = rgb[0][k], px[1] = rgb[1][k], px[2] = rgb[2][k];
        }
        return;
    }
    light_queue *q = ctx->queue;
    light_batch *b = &q->batch;
    for (int k = 0; k < m; k++) {
        const int j = s->lane[i + k];
        for (int c = 0; c < 3; c++) {
            b->ka[c][j] = tm.ka[c][k], b->kd[c][j] = tm.kd[c][k], b->ks[c][j] = tm.ks[c][k];
            q->emissive[j][c] = tm.emissive[c][k];
        }
        b->shininess[j] = tm.shininess[k];
        q->any_emissive |= tm.emissive[0][k] != 0.0f || tm.emissive[1][k] != 0.0f ||
                           tm.emissive[2][k] != 0.0f;
    }
    if (!tm.bent) return;
    tex_vf n[3] = {{0}}, T[4];
    tex_vi has_tan;
    memcpy(&has_tan, s->has_tan + i, sizeof has_tan);
    for (int c = 0; c < 4; c++) memcpy(&T[c], s->tan[c] + i, sizeof T[c]);
    for (int k = 0; k < m; k++) {
        const int j = s->lane[i + k];
        n[0][k] = b->nx[j], n[1][k] = b->ny[j], n[2][k] = b->nz[j];
    }
    bend_normal_v(&tm, T, has_tan, n);
    for (int k = 0; k < m; k++) {
        const int j = s->lane[i + k];
        b->nx[j] = n[0][k], b->ny[j] = n[1][k], b->nz[j] = n[2][k];
    }
}

/* Every staged lane, TEX_LANES (or up to a change of material) at a time. */
static void stage_finish(void) {
    tex_stage *s = &stage;
    for (int i = 0; i < s->n;) {
        int m = 1;
        while (m < TEX_LANES && i + m < s->n && s->material[i + m] == s->material[i]) m++;
        stage_finish_lanes(s->ctx, i, m);
        i += m;
    }
    s->n = 0;
    shade_pending = NULL;
}

/* Room for n more lanes of ctx's (what is staged for another context is
 * finished first). */
static void stage_room(const shade_ctx *ctx, int n) {
    if (stage.n && (stage.ctx != ctx || stage.n + n > STAGE)) stage_finish();
    stage.ctx = ctx;
    shade_pending = stage_finish;
}

/* Stages the k pixels of a textured record's run from e (stepping de),
 * TEX_LANES a step: the weights (interp_weights), tex_uv's uv sets, the
 * vertex colour (Phong: interp3 when tinted; flat, Gouraud: the split
 * light and tint, interp_colour's terms of weights > 0, flat its
 * record's), the tangent (Phong); lane i0 + j of the queue, or pixel
 * rgba + 4 j. */
static void stage_run(const shade_ctx *ctx, const attr_tex *t, const void *a, const int64_t e[3],
                      const int64_t de[3], int k, int i0, float *rgba) {
    const mode_light lit = ctx->mode->light_at;
    const int kind = lit == MODE_LIGHT_PIXEL ? 0 : (lit == MODE_LIGHT_FACE ? 1 : 2); /* Phong, flat, Gouraud */
    const float *inv_w = a; /* every attr_* starts with inv_w[3] */
    const float(*tv)[3] = kind == 0 && ctx->tints ? (const float(*)[3])attr_tints((void *)a) : NULL;
    const bool set1 = tex_material_set1(&ctx->materials[t->material]);
    tex_vd lane, ev[3];
    float gx[3], gy[3];
    for (int j = 0; j < TEX_LANES; j++) lane[j] = j;
    for (int c = 0; c < 3; c++) {
        ev[c] = (double)e[c] + lane * (double)de[c];
        gx[c] = (float)de[c] * inv_w[c], gy[c] = t->dey[c] * inv_w[c];
    }
    const tex_vf zero = {0};
    for (int j = 0; j < k; j += TEX_LANES) {
        const int m = k - j < TEX_LANES ? k - j : TEX_LANES;
        stage_room(ctx, m);
        tex_stage *s = &stage;
        const int at = s->n;
        tex_weights_v p;
        tv_weights(ev, inv_w, &p);
        for (int c = 0; c < 3; c++) ev[c] += (double)TEX_LANES * (double)de[c];
        tex_vf uv[6];
        for (int set = 0; set < (set1 ? 2 : 1); set++) {
            tv_uv(&p, gx, gy, t->uv[set], uv);
            for (int c = 0; c < 6; c++) tv_store(s->uv[set][c] + at, uv[c], m);
        }
        if (kind == 0) {
            if (tv)
                for (int c = 0; c < 3; c++)
                    tv_store(s->tint[c] + at, p.l[0] * tv[0][c] + p.l[1] * tv[1][c] + p.l[2] * tv[2][c], m);
            const float(*tan)[4] = t->phong.tan;
            for (int c = 0; c < 4 && t->phong.has_tan; c++)
                tv_store(s->tan[c] + at, p.l[0] * tan[0][c] + p.l[1] * tan[1][c] + p.l[2] * tan[2][c], m);
            for (int q = 0; q < m; q++) s->lane[at + q] = i0 + j + q, s->has_tan[at + q] = -t->phong.has_tan;
        } else {
            const float(*split[3])[3] = {t->split.d, t->split.s, t->split.tint};
            float *out[3][3] = {{s->light[0][0], s->light[0][1], s->light[0][2]},
                                {s->light[1][0], s->light[1][1], s->light[1][2]},
                                {s->tint[0], s->tint[1], s->tint[2]}};
            const tex_vi pos[3] = {p.l[0] > 0.0f, p.l[1] > 0.0f, p.l[2] > 0.0f};
            for (int v = 0; v < 3; v++)
                for (int c = 0; c < 3; c++)
                    tv_store(out[v][c] + at,
                             kind == 1 ? zero + split[v][0][c]
                                       : tv_sel(pos[0], p.l[0] * split[v][0][c], zero) +
                                             tv_sel(pos[1], p.l[1] * split[v][1][c], zero) +
                                             tv_sel(pos[2], p.l[2] * split[v][2][c], zero),
                             m);
            for (int q = 0; q < m; q++) s->dst[at + q] = rgba + 4 * (j + q);
        }
        for (int q = 0; q < m; q++) s->material[at + q] = t->material;
        s->n += m;
    }
}

/* Textured flat and Gouraud runs: Z now (resolve_flat's, or Gouraud's
 * l · zv), A = 1, the colour staged. */
static SHADE_COLD void split_run_v(const shade_ctx *ctx, const attr_tex *t, const void *a, bool gouraud,
                                   const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                   float *z) {
    for (int k = 0; k < n; k++) {
        const int64_t ek[3] = {e[0] + k * de[0], e[1] + k * de[1], e[2] + k * de[2]};
        if (z && gouraud) {
            const attr_gouraud *g = a;
            float l[3];
            interp_weights(ek, g->inv_w, l);
            z[k] = l[0] * g->zv[0] + l[1] * g->zv[1] + l[2] * g->zv[2];
        } else if (z) {
            float unused[3];
            resolve_flat(a, ek, unused, z + k);
        }
        rgba[4 * k + 3] = 1.0f;
    }
    stage_run(ctx, t, a, e, de, n, 0, rgba);
}

void shade_tex_sample(const scene_texture *t, const float *u, const float *v, const float *lambda,
                      int n, float (*rgb)[3]) {
    for (int i = 0; i < n; i += TEX_LANES) {
        const int m = n - i < TEX_LANES ? n - i : TEX_LANES;
        tex_vf c[3];
        tv_sample(t, tv_load(u + i, m), tv_load(v + i, m), tv_load(lambda + i, m), c);
        for (int k = 0; k < m; k++)
            for (int ch = 0; ch < 3; ch++) rgb[i + k][ch] = c[ch][k];
    }
}

void shade_tex_material(const scene_texture *textures, const illum_material *m,
                        const float (*uv)[2][6], const float (*tint)[3], int n, tex_material *out) {
    for (int i = 0; i < n; i += TEX_LANES) {
        const int lanes = n - i < TEX_LANES ? n - i : TEX_LANES;
        tex_vf uvv[2][6] = {{{0}}}, tv[3] = {{0}};
        for (int k = 0; k < lanes; k++)
            for (int c = 0; c < 3; c++) {
                for (int s = 0; s < 2; s++)
                    uvv[s][c][k] = uv[i + k][s][c], uvv[s][c + 3][k] = uv[i + k][s][c + 3];
                if (tint) tv[c][k] = tint[i + k][c];
            }
        tex_material_v tm;
        tv_material(textures, m, (const tex_vf(*)[6])uvv, tint ? tv : NULL, &tm);
        for (int k = 0; k < lanes; k++) {
            tex_material *o = &out[i + k];
            for (int c = 0; c < 3; c++) {
                o->ka[c] = tm.ka[c][k], o->kd[c] = tm.kd[c][k], o->ks[c] = tm.ks[c][k];
                o->emissive[c] = tm.emissive[c][k];
                o->nmap[c] = tm.bent ? tm.nmap[c][k] : 0.0f;
            }
            o->shininess = tm.shininess[k];
            o->bent = tm.bent;
        }
    }
}
#endif

uint64_t shade_resolve_flat(const shade_ctx *ctx, light_queue *q, const void *a, const int64_t e[3],
                            const int64_t de[3], int n, float *rgba, float *z) {
    (void)q;
    const attr_tex *t = textured(ctx, a);
#ifdef SHADE_UNTEXTURED_AVX2 /* untextured records: the AVX2 twin, unchanged */
    if (!t) return shade_resolve_flat_avx2(ctx, q, a, e, de, n, rgba, z);
#endif
    if (t) {
#ifdef SHADE_ISA
        split_run_v(ctx, t, a, false, e, de, n, rgba, z);
#else
        run_flat_tex(ctx, t, a, e, de, n, rgba, z);
#endif
        return 0;
    }
    if (SHADE_SMALL || z) {
        RUN(resolve_flat(a, e_, px, pz));
        return 0;
    }
    const attr_flat *f = a; /* one colour: one 16-byte store a pixel */
    fb_fill(rgba, (size_t)n, (fb_quad){f->col[0], f->col[1], f->col[2], 1.0f}, ctx->stream);
    return 0;
}

/* RUN_LANES pixels from rgba on := R, G, B, A = 1; streamed, four a line,
 * as far as the first nt of them (fb_stream_lines). */
static inline void store_rgb1(const run_vf rgb[3], float *rgba, int nt) {
    for (int q = 0; q < RUN_LANES / 4; q++) {
        fb_quad c[3];
        for (int k = 0; k < 3; k++) memcpy(&c[k], (const float *)&rgb[k] + 4 * q, sizeof c[k]);
        fb_store_rgb1_quad(c[0], c[1], c[2], rgba + 16 * q, 4 * q + 4 <= nt);
    }
}

/* interp_colour at the weights l of a vector into rgb (the terms of
 * weights > 0 only); returns resolve_gouraud's Z. */
static inline run_vf gouraud_vector(const attr_gouraud *g, const run_vf l[3], run_vf rgb[3]) {
    const run_vi pos[3] = {l[0] > 0.0f, l[1] > 0.0f, l[2] > 0.0f};
    for (int c = 0; c < 3; c++) {
        const run_vf t0 = (run_vf)((run_vi)(l[0] * g->col[0][c]) & pos[0]);
        const run_vf t1 = (run_vf)((run_vi)(l[1] * g->col[1][c]) & pos[1]);
        const run_vf t2 = (run_vf)((run_vi)(l[2] * g->col[2][c]) & pos[2]);
        rgb[c] = t0 + t1 + t2;
    }
    return l[0] * g->zv[0] + l[1] * g->zv[1] + l[2] * g->zv[2];
}

/* Gouraud: interp_colour and the Z of resolve_gouraud, RUN_LANES pixels a
 * vector (runs of one pixel the one-pixel way). */
uint64_t shade_resolve_gouraud(const shade_ctx *ctx, light_queue *q, const void *a,
                               const int64_t e[3], const int64_t de[3], int n, float *rgba, float *z) {
    (void)q;
    const attr_tex *tx = textured(ctx, a);
#ifdef SHADE_UNTEXTURED_AVX2
    if (!tx) return shade_resolve_gouraud_avx2(ctx, q, a, e, de, n, rgba, z);
#endif
    if (tx) {
#ifdef SHADE_ISA
        split_run_v(ctx, tx, a, true, e, de, n, rgba, z);
#else
        run_gouraud_tex(ctx, tx, a, e, de, false, n, rgba, z);
#endif
        return 0;
    }
    if (SHADE_SMALL || n < RUN_LANES / 2) {
        RUN(resolve_gouraud(a, e_, px, pz));
        return 0;
    }
    const attr_gouraud *g = a;
    /* streamed: a first vector up to the first whole line, the others from it */
    const fb_lines lines = fb_stream_lines(rgba, (size_t)n, ctx->stream);
    run_vd ev[3], step[3];
    edges_v(e, de, ev, step);
    for (int i = 0, m; i < n; i += m) {
        m = i == 0 && lines.from ? (int)lines.from : n - i < RUN_LANES ? n - i : RUN_LANES;
        run_vf l[3], rgb[3];
        weights_of(ev, g->inv_w, l);
        for (int c = 0; c < 3; c++) ev[c] += (double)m * (double)de[c]; /* exact, as step */
        const run_vf zv = gouraud_vector(g, l, rgb);
        if (m == RUN_LANES) {
            store_rgb1(rgb, rgba + 4 * i, (int)lines.to - i);
            if (z) memcpy(z + i, &zv, sizeof zv);
            continue;
        }
        for (int j = 0; j < m; j++) {
            fb_put(rgba + 4 * (i + j), (fb_quad){rgb[0][j], rgb[1][j], rgb[2][j], 1.0f}, false);
            if (z) z[i + j] = zv[j];
        }
    }
    return 0;
}

uint64_t shade_resolve_gouraud_ref(const shade_ctx *ctx, light_queue *q, const void *a,
                                   const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                   float *z) {
    (void)q;
    const attr_tex *t = textured(ctx, a);
    if (t) {
        run_gouraud_tex(ctx, t, a, e, de, true, n, rgba, z);
        return 0;
    }
    RUN(resolve_gouraud_ref(a, e_, px, pz));
    return 0;
}

/* light_queue_commit of k lanes; when that flushes the queue, the staged
 * textured lanes (the twins') are finished first: they must hold their
 * material by then. */
static inline void commit_lanes(const shade_ctx *ctx, light_queue *q, int k) {
#ifdef SHADE_ISA
    if (ctx->tex && shade_pending && q->n + k == LIGHT_BATCH) shade_pending();
#else
    (void)ctx;
#endif
    light_queue_commit(q, k);
}

uint64_t shade_resolve_phong(const shade_ctx *ctx, light_queue *q, const void *a, const int64_t e[3],
                             const int64_t de[3], int n, float *rgba, float *z) {
    const attr_phong *ap = a;
    const illum_material *m = &ctx->materials[ap->material];
    const attr_tex *t = textured(ctx, a);
#ifdef SHADE_UNTEXTURED_AVX2
    if (!t) return shade_resolve_phong_avx2(ctx, q, a, e, de, n, rgba, z);
#endif
    int64_t ek[3] = {e[0], e[1], e[2]};
    for (int done = 0, k; done < n; done += k) {
        /* textured lanes are rewritten: not the queue's untinted material */
        int i0 = light_queue_lanes(q, m, ctx->tints || t, n - done, rgba + 4 * done, &k);
        phong_lanes(ap, ctx->tints, ek, de, &q->batch, i0, k, z ? z + done : NULL);
#ifdef SHADE_ISA
        if (t) stage_run(ctx, t, a, ek, de, k, i0, NULL);
#else
        if (t) phong_textured(ctx, ap, t, ek, de, q, i0, k);
#endif
        commit_lanes(ctx, q, k);
        for (int c = 0; c < 3; c++) ek[c] += (int64_t)k * de[c];
    }
    return 0;
}

uint64_t shade_resolve_phong_ref(const shade_ctx *ctx, light_queue *q, const void *a,
                                 const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                 float *z) {
    (void)q;
    RUN(resolve_phong_ref(ctx, a, e_, de, px, pz));
    return (uint64_t)n;
}
#undef RUN

/* ---- A small record's pixels together ------------------------------------ */

/* The pixels of rows [r0, r1) of t's box that record id won, into p, and
 * marked resolved. */
static void gather_points(const tri *t, uint32_t id, int r0, int r1, fb *f, points *p) {
    static const int from[3] = {1, 2, 0}, to[3] = {2, 0, 1}; /* the edge opposite vertex i */
    for (int i = 0; i < 3; i++) {
        const int64_t xa = t->x[from[i]], ya = t->y[from[i]], xb = t->x[to[i]], yb = t->y[to[i]];
        p->a[i] = (double)-(yb - ya), p->b[i] = (double)(xb - xa);
        p->c[i] = (double)((yb - ya) * xa - (xb - xa) * ya);
    }
    int n = 0;
    for (int y = r0; y < r1; y++) {
        const size_t row = fb_row(f, y);
        const uint32_t *ids = f->id + row;
        for (int x = t->col0; x < t->col1; x++) { /* written always, kept where won */
            p->at[n] = (uint32_t)(row + (size_t)x);
            p->xy[n] = (uint32_t)x | (uint32_t)y << 16;
            n += ids[x] == id;
        }
    }
    for (int i = n; i < n + RUN_LANES; i++) p->xy[i] = 0;
    for (int i = 0; i < n; i++) f->id[p->at[i]] = FB_RESOLVED;
    p->n = n;
}

/* The edge functions at point i, as interp_edges gives them. */
static inline void point_edges(const points *p, int i, int64_t e[3]) {
    const double X = (double)(p->xy[i] & 0xffff) * FIXED_ONE + FIXED_HALF;
    const double Y = (double)(p->xy[i] >> 16) * FIXED_ONE + FIXED_HALF;
    for (int c = 0; c < 3; c++) e[c] = (int64_t)(p->a[c] * X + p->b[c] * Y + p->c[c]);
}

/* Phong: the points into the light queue, as many lanes a time as it has
 * room for, each lane's colour to its pixel. */
static void phong_points(const shade_ctx *ctx, const attr_phong *a, const points *p, fb *f) {
    light_queue *q = ctx->queue;
    const illum_material *m = &ctx->materials[a->material];
    const float(*tv)[3] = ctx->tints ? (const float(*)[3])attr_tints((void *)a) : NULL;
    for (int done = 0, k; done < p->n; done += k) {
        const int i0 = light_queue_lanes(q, m, ctx->tints, p->n - done, NULL, &k);
        for (int j = 0; j < k; j++) q->dst[i0 + j] = f->rgba + 4 * (size_t)p->at[done + j];
        if (k < RUN_LANES / 2) { /* the one-pixel way, as phong_lanes */
            for (int j = 0; j < k; j++) {
                int64_t e[3];
                point_edges(p, done + j, e);
                phong_lane(a, tv, e, &q->batch, i0 + j);
                if (f->z) f->z[p->at[done + j]] = -q->batch.pz[i0 + j];
            }
            phong_fix_normals(a, &q->batch, i0, k);
        } else if (!phong_vectors(a, tv, NULL, NULL, p, done, &q->batch, i0, k, f->z)) {
            phong_fix_normals(a, &q->batch, i0, k);
        }
        commit_lanes(ctx, q, k);
    }
    for (int i = 0; i < p->n; i++) f->rgba[4 * (size_t)p->at[i] + 3] = 1.0f;
}

/* Gouraud: shade_resolve_gouraud's vectors at the points (one point the
 * one-pixel way). */
static void gouraud_points(const attr_gouraud *g, const points *p, fb *f) {
    if (p->n < RUN_LANES / 2) {
        for (int i = 0; i < p->n; i++) {
            int64_t e[3];
            point_edges(p, i, e);
            float *px = f->rgba + 4 * (size_t)p->at[i];
            resolve_gouraud(g, e, px, f->z ? f->z + p->at[i] : NULL);
            px[3] = 1.0f;
        }
        return;
    }
    for (int i = 0; i < p->n; i += RUN_LANES) {
        run_vf l[3], rgb[3];
        weights_next(p, i, NULL, NULL, g->inv_w, l);
        const run_vf zv = gouraud_vector(g, l, rgb);
        float px[4 * RUN_LANES];
        store_rgb1(rgb, px, 0);
        const int m = p->n - i < RUN_LANES ? p->n - i : RUN_LANES;
        for (int j = 0; j < m; j++) {
            const size_t at = p->at[i + j];
            memcpy(f->rgba + 4 * at, px + 4 * j, 4 * sizeof(float));
            if (f->z) f->z[at] = zv[j];
        }
    }
}

/* Flat without Z: the record's colour where it won columns [x0, x1) of
 * rows [r0, r1), in one pass over them. */
static void flat_box(const attr_flat *a, uint32_t id, int x0, int x1, int r0, int r1, fb *f) {
    const float px[4] = {a->col[0], a->col[1], a->col[2], 1.0f};
    for (int y = r0; y < r1; y++) {
        const size_t row = fb_row(f, y);
        uint32_t *ids = f->id + row;
        for (int x = x0; x < x1; x++)
            if (ids[x] == id) {
                ids[x] = FB_RESOLVED;
                memcpy(f->rgba + 4 * (row + (size_t)x), px, sizeof px);
            }
    }
}

/* Flat: the record's colour at every point, Z as resolve_flat. */
static void flat_points(const attr_flat *a, const points *p, fb *f) {
    const float px[4] = {a->col[0], a->col[1], a->col[2], 1.0f};
    for (int i = 0; i < p->n; i++) memcpy(f->rgba + 4 * (size_t)p->at[i], px, sizeof px);
    for (int i = 0; f->z && i < p->n; i++) {
        int64_t e[3];
        point_edges(p, i, e);
        float rgb[3];
        resolve_flat(a, e, rgb, f->z + p->at[i]);
    }
}

/* Does the record resolve by points (an untextured record of flat,
 * Gouraud or Phong on the fast path, whose box holds more than the few
 * pixels that runs of one or two resolve as cheaply), or run by run? */
static bool by_points(const shade_ctx *ctx, const tri *t, const void *a) {
    const int box = (t->col1 - t->col0) * (t->row1 - t->row0);
    return !SHADE_SMALL && !ctx->by_runs && box > 8 && box <= SHADE_RECORD_PIXELS &&
           (ctx->mode->light_at == MODE_LIGHT_FACE || !ctx->mode->reference) && !textured(ctx, a);
}

/* Are the eight ids from ids on all id? Are none of them a record's
 * (all FB_RESOLVED or FB_EMPTY)? (A vector compare each.) */
static inline bool all_id8(const uint32_t *ids, uint32_t id) {
    uint32_t differ = 0;
    for (int j = 0; j < 8; j++) differ |= ids[j] ^ id;
    return differ == 0;
}
static inline bool none_to_resolve8(const uint32_t *ids) {
    uint32_t all = FB_RESOLVED;
    for (int j = 0; j < 8; j++) all &= ids[j]; /* FB_RESOLVED & FB_EMPTY = FB_RESOLVED */
    return all == FB_RESOLVED;
}

/* A run [x, x + n) of row `row` won by one record: its resolver, and the
 * pixels marked resolved. */
static inline uint64_t resolve_run(const shade_ctx *ctx, fb *f, const void *a, const int64_t e[3],
                                   const int64_t de[3], size_t i, int n) {
    uint64_t lit = ctx->resolve(ctx, ctx->queue, a, e, de, n, f->rgba + 4 * i, f->z ? f->z + i : NULL);
    for (int k = 0; k < n; k++) f->id[i + (size_t)k] = FB_RESOLVED;
    return lit;
}

uint64_t shade_resolve_record(const shade_ctx *ctx, fb *f, const tri *t, const void *attrs,
                              uint32_t id, int y0, int y1) {
    uint64_t lit = 0;
    int r0 = t->row0 > y0 ? t->row0 : y0, r1 = t->row1 < y1 ? t->row1 : y1;
    if (!SHADE_SMALL && r0 < r1 && !ctx->by_runs && ctx->mode->light_at == MODE_LIGHT_FACE && !f->z &&
        !textured(ctx, attrs)) {
        flat_box(attrs, id, t->col0, t->col1, r0, r1, f); /* no Z: the colour alone */
        return 0;
    }
    if (r0 < r1 && by_points(ctx, t, attrs)) {
        points p;
        gather_points(t, id, r0, r1, f, &p);
        switch (ctx->mode->light_at) {
        case MODE_LIGHT_FACE: flat_points(attrs, &p, f); break;
        case MODE_LIGHT_VERTEX: gouraud_points(attrs, &p, f); break;
        default: phong_points(ctx, attrs, &p, f); break;
        }
        return 0;
    }
    int64_t de[3];
    interp_edge_steps(t, de);
    for (int y = r0; y < r1; y++) {
        const size_t row = fb_row(f, y);
        const uint32_t *ids = f->id + row;
        for (int x = t->col0; x < t->col1;) {
            if (ids[x] != id) {
                x++;
                continue;
            }
            int end = x + 1;
            while (end < t->col1 && ids[end] == id) end++;
            int64_t e[3];
            interp_edges(t, x, y, e);
            lit += resolve_run(ctx, f, attrs, e, de, row + (size_t)x, end - x);
            x = end;
        }
    }
    return lit;
}

/* shade_resolve but for the lanes staged. */
static uint64_t resolve_rows(const shade_ctx *ctx, fb *f, int y0, int y1, int x0, int x1) {
    const size_t stride = mode_attr_size(ctx->mode, ctx->tints, ctx->tex);
    uint64_t lit = 0;
    for (int y = y0; y < y1; y++) {
        const size_t row = fb_row(f, y);
        const uint32_t *ids = f->id + row;
        for (int x = x0; x < x1;) {
            uint32_t id = ids[x];
            if (id >= FB_RESOLVED) {
                x++;
                while (!SHADE_SMALL && x + 8 <= x1 && none_to_resolve8(ids + x)) x += 8;
                continue;
            }
            int end = x + 1;
            while (!SHADE_SMALL && end + 8 <= x1 && all_id8(ids + end, id)) end += 8;
            while (end < x1 && ids[end] == id) end++;
            const tri_arena *ar = &ctx->arenas[id >> RECORD_INDEX_BITS];
            const size_t k = id & RECORD_MAX;
            const tri *t = &ar->tris[k];
            int64_t e[3], de[3];
            interp_edges(t, x, y, e);
            interp_edge_steps(t, de);
            lit += resolve_run(ctx, f, ar->attrs + k * stride, e, de, row + (size_t)x, end - x);
            x = end;
        }
    }
    return lit;
}

uint64_t shade_resolve(const shade_ctx *ctx, fb *f, int y0, int y1, int x0, int x1) {
    const uint64_t lit = resolve_rows(ctx, f, y0, y1, x0, x1);
#ifdef SHADE_TWINS
    if (shade_pending) shade_pending();
#endif
    return lit;
}

void shade_background(const float background[3], float *rgba, float *z, size_t n, bool stream) {
    fb_fill(rgba, n, (fb_quad){background[0], background[1], background[2], 0.0f}, stream);
    for (size_t i = 0; z && i < n; i++) z[i] = INFINITY;
}

uint64_t shade_finish(fb *f, const float background[3], int y0, int y1, int x0, int x1, bool stream) {
    uint64_t covered = 0;
    for (int y = y0; y < y1; y++) {
        const size_t i1 = fb_row(f, y) + (size_t)x1;
        for (size_t i = fb_row(f, y) + (size_t)x0; i < i1;) {
            if (f->id[i] == FB_RESOLVED) { /* eight at a time while all are */
                size_t k = i + 1;
                while (!SHADE_SMALL && k + 8 <= i1 && all_id8(f->id + k, FB_RESOLVED)) k += 8;
                while (k < i1 && f->id[k] == FB_RESOLVED) k++;
                covered += k - i, i = k;
                continue;
            }
            size_t end = i + 1;
            while (end < i1 && f->id[end] != FB_RESOLVED) end++;
            shade_background(background, f->rgba + 4 * i, f->z ? f->z + i : NULL, end - i, stream);
            i = end;
        }
    }
    return covered;
}

#if defined(__x86_64__) && !defined(LIGHT_NO_AVX2) && !defined(SHADE_ISA)
#define SHADE_DISPATCH
/* Does isa take the AVX2 twins (or, where they differ, the AVX-512 ones)? */
static bool twins(illum_isa isa) {
    if (isa == ILLUM_ISA_DEFAULT) isa = light_isa_detect();
    return (isa == ILLUM_ISA_AVX2 || isa == ILLUM_ISA_AVX512) && light_isa_supported(isa);
}
#endif

shade_record_fn shade_record_resolver(illum_isa isa) {
#ifdef SHADE_DISPATCH
    if (twins(isa)) return shade_resolve_record_avx2;
#endif
    (void)isa;
    return shade_resolve_record;
}

mode_resolver shade_resolver(const mode_row *m, illum_isa isa) {
#ifdef SHADE_DISPATCH
    if (isa == ILLUM_ISA_DEFAULT) isa = light_isa_detect();
#ifndef LIGHT_NO_AVX512
    if (isa == ILLUM_ISA_AVX512 && light_isa_supported(isa)) {
        if (m->resolve == shade_resolve_flat) return shade_resolve_flat_avx512;
        if (m->resolve == shade_resolve_gouraud) return shade_resolve_gouraud_avx512;
        if (m->resolve == shade_resolve_phong) return shade_resolve_phong_avx512;
    }
#endif
    if (twins(isa)) {
        if (m->resolve == shade_resolve_flat) return shade_resolve_flat_avx2;
        if (m->resolve == shade_resolve_gouraud) return shade_resolve_gouraud_avx2;
        if (m->resolve == shade_resolve_phong) return shade_resolve_phong_avx2;
    }
#endif
    (void)isa;
    return m->resolve;
}
