/*
 * shade — resolve's runs against the one-pixel definitions of interp.h:
 * a Phong run (vectors of 4, partial last vectors, one-pixel runs) hands
 * the kernel exactly the lanes — normal, position, tinted k_a and k_d —
 * and writes exactly the Z that the per-pixel formulas give, for random
 * records and hostile ones (normals cancelling to zero, tiny, huge, not
 * finite); the colour modes write exactly interp_colour's colour. The
 * kernel here is a recorder: it writes each lane's inputs to its output.
 */
#include "interp.h"
#include "light_queue.h"
#include "light.h"
#include "shade.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

enum { RUN_MAX = 150 };

/* What the "kernel" saw of each lane of the run, by destination pixel
 * (the queue's dst: the run's pixels in rgba; other lanes elsewhere). */
typedef struct seen {
    float n[3], p[3], ka[3], kd[3];
} seen;

static seen lanes[RUN_MAX];
static float rgba[4 * RUN_MAX];
static const light_queue *hooked;

static unsigned record_lanes(const light_env *env, light_batch *b, int n) {
    (void)env;
    for (int i = 0; i < n; i++) {
        b->out[0][i] = b->out[1][i] = b->out[2][i] = 0.0f;
        const float *dst = light_queue_dst(hooked, i);
        if (dst < rgba || dst >= rgba + 4 * RUN_MAX) continue;
        seen *s = &lanes[(dst - rgba) / 4];
        s->n[0] = b->nx[i], s->n[1] = b->ny[i], s->n[2] = b->nz[i];
        s->p[0] = b->px[i], s->p[1] = b->py[i], s->p[2] = b->pz[i];
        for (int c = 0; c < 3; c++) s->ka[c] = b->ka[c][i], s->kd[c] = b->kd[c][i];
    }
    return 0;
}

/* shade.c's record_normal, written again: the record's plane normal. */
static void plane_normal(const attr_phong *a, float out[3]) {
    double e1[3], e2[3], n[3];
    for (int c = 0; c < 3; c++) {
        e1[c] = (double)a->pos[1][c] - a->pos[0][c];
        e2[c] = (double)a->pos[2][c] - a->pos[0][c];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0) || !isfinite(len)) n[0] = 0.0, n[1] = 0.0, n[2] = 1.0, len = 1.0;
    for (int c = 0; c < 3; c++) out[c] = (float)(n[c] / len);
}

static float pick(uint64_t *rng, float scale) {
    return (float)((support_rand(rng) * 2.0 - 1.0) * scale);
}

/* A random record's Phong attributes; kind > 0 makes the normals hostile. */
static void random_attrs(uint64_t *rng, int kind, unsigned char *buf) {
    attr_phong *a = (attr_phong *)buf;
    for (int v = 0; v < 3; v++) {
        a->inv_w[v] = (float)(0.01 + support_rand(rng));
        for (int c = 0; c < 3; c++) {
            a->pos[v][c] = pick(rng, 10.0f);
            a->nrm[v][c] = pick(rng, 1.0f);
            attr_tints(a)[v][c] = (float)support_rand(rng);
        }
    }
    a->material = 0;
    switch (kind) {
    case 1: /* opposite normals: N passes through 0 inside */
        for (int c = 0; c < 3; c++) a->nrm[1][c] = -a->nrm[0][c], a->nrm[2][c] = -a->nrm[0][c];
        break;
    case 2: /* all tiny: N · N below 1e-20 */
        for (int v = 0; v < 3; v++)
            for (int c = 0; c < 3; c++) a->nrm[v][c] *= 1e-12f;
        break;
    case 3: /* huge: beyond 1e15 */
        for (int v = 0; v < 3; v++)
            for (int c = 0; c < 3; c++) a->nrm[v][c] *= 3e18f;
        break;
    case 4: /* one not finite */
        a->nrm[2][1] = NAN;
        break;
    case 5: /* a degenerate record: no plane normal either */
        for (int v = 0; v < 3; v++)
            for (int c = 0; c < 3; c++) a->nrm[v][c] = 0.0f, a->pos[v][c] = 1.0f;
        break;
    default:
        break;
    }
}

static void phong_runs_are_the_one_pixel_formulas(void **state) {
    (void)state;
    static const illum_material mat = {.ka = {0.1f, 0.2f, 0.3f}, .kd = {0.7f, 0.6f, 0.5f},
                                       .ks = {0.5f, 0.5f, 0.5f}, .shininess = 20};
    light_queue *q = aligned_alloc(64, (sizeof *q + 63) / 64 * 64);
    light_env env = {0};
    uint64_t rng = 0x5eedull;
    _Alignas(16) unsigned char buf[sizeof(attr_phong) + 9 * sizeof(float)];
    static float z[RUN_MAX], sink[3];
    long checked = 0;
    const mode_row *row = mode_of(ILLUM_SHADING_PHONG, false);
    const bool twin = shade_resolver(row, ILLUM_ISA_AVX2) != row->resolve;
    if (light_isa_supported(ILLUM_ISA_AVX2)) assert_true(twin);
    print_message("resolvers: the baseline build%s\n", twin ? " and its AVX2 twin" : " alone (no AVX2 here)");
    for (int trial = 0; trial < 6000; trial++) {
        /* every other trial on the AVX2 twin, where the CPU runs it */
        const mode_resolver resolve = shade_resolver(row, trial % 2 ? ILLUM_ISA_AVX2 : ILLUM_ISA_SCALAR);
        const int kind = trial / 2 % 6;
        const bool tints = (trial / 12) % 2;
        random_attrs(&rng, kind, buf);
        const attr_phong *a = (const attr_phong *)buf;
        /* the run: edge functions of some pixel and their steps, as interp.h
         * makes them (integers below 2^49) */
        int64_t e[3], de[3];
        for (int k = 0; k < 3; k++) {
            e[k] = (int64_t)(support_rand(&rng) * 4e12) + 1;
            de[k] = (int64_t)((support_rand(&rng) * 2.0 - 1.0) * 2e9);
        }
        const int n = 1 + (int)(support_rand(&rng) * (trial / 2 % 3 == 0 ? 9 : RUN_MAX - 1));
        light_queue_init(q, &env, record_lanes, false);
        hooked = q;
        memset(lanes, 0, sizeof lanes);
        /* start the run part-way into a batch, as a band's later runs do */
        const int offset = (int)(support_rand(&rng) * 63);
        for (int k = 0; k < offset; k++)
            light_queue_push(q, (const float[3]){0, 0, 1}, (const float[3]){0, 0, -1}, &mat, NULL, sink);
        shade_ctx ctx = {.mode = row, .resolve = resolve, .tints = tints, .materials = &mat, .queue = q};
        resolve(&ctx, q, a, e, de, n, rgba, z);
        light_queue_flush(q);
        for (int i = 0; i < n; i++) {
            const int64_t ei[3] = {e[0] + i * de[0], e[1] + i * de[1], e[2] + i * de[2]};
            float l[3], nn[3], pp[3], t[3] = {1, 1, 1};
            interp_weights(ei, a->inv_w, l);
            interp3(l, a->nrm, nn);
            interp3(l, a->pos, pp);
            double len2 = (double)nn[0] * nn[0] + (double)nn[1] * nn[1] + (double)nn[2] * nn[2];
            if (!(len2 >= 1e-24 && isfinite(len2))) plane_normal(a, nn);
            if (tints) interp3(l, (const float(*)[3])attr_tints((void *)a), t);
            const seen *s = &lanes[i];
            assert_memory_equal(s->n, nn, sizeof nn);
            assert_memory_equal(s->p, pp, sizeof pp);
            for (int c = 0; c < 3; c++) {
                float ka = tints ? mat.ka[c] * t[c] : mat.ka[c], kd = tints ? mat.kd[c] * t[c] : mat.kd[c];
                assert_memory_equal(&s->ka[c], &ka, sizeof ka);
                assert_memory_equal(&s->kd[c], &kd, sizeof kd);
            }
            float zz = -pp[2];
            assert_memory_equal(&z[i], &zz, sizeof zz);
            assert_true(rgba[4 * i + 3] == 1.0f);
            checked++;
        }
    }
    assert_true(checked > 100000);
    free(q);
}

static void colour_runs_are_the_one_pixel_formulas(void **state) {
    (void)state;
    uint64_t rng = 0xc0105ull;
    static float z[RUN_MAX];
    const mode_row *row = mode_of(ILLUM_SHADING_GOURAUD, false);
    for (int trial = 0; trial < 1000; trial++) {
        const mode_resolver resolve = shade_resolver(row, trial % 2 ? ILLUM_ISA_AVX2 : ILLUM_ISA_SCALAR);
        attr_gouraud a;
        for (int v = 0; v < 3; v++) {
            a.inv_w[v] = (float)(0.01 + support_rand(&rng));
            a.zv[v] = (float)(1.0 + 10.0 * support_rand(&rng));
            for (int c = 0; c < 3; c++) a.col[v][c] = trial % 7 == 0 && v == 1 ? INFINITY : (float)support_rand(&rng);
        }
        int64_t e[3], de[3];
        for (int k = 0; k < 3; k++) {
            e[k] = (int64_t)(support_rand(&rng) * 4e12) + 1;
            de[k] = (int64_t)((support_rand(&rng) * 2.0 - 1.0) * 2e9);
        }
        const int n = 1 + (int)(support_rand(&rng) * (RUN_MAX - 1));
        resolve(&(shade_ctx){0}, NULL, &a, e, de, n, rgba, z);
        for (int i = 0; i < n; i++) {
            const int64_t ei[3] = {e[0] + i * de[0], e[1] + i * de[1], e[2] + i * de[2]};
            float l[3], c[3];
            interp_weights(ei, a.inv_w, l);
            interp_colour(l, (const float(*)[3])a.col, c);
            float zz = l[0] * a.zv[0] + l[1] * a.zv[1] + l[2] * a.zv[2];
            assert_memory_equal(&rgba[4 * i], c, sizeof c);
            assert_memory_equal(&z[i], &zz, sizeof zz);
            assert_true(rgba[4 * i + 3] == 1.0f);
        }
    }
}

/* Flat: every pixel of a run the record's colour and A = 1, with the Z
 * plane asked for and without (one store a pixel), on every resolver. */
static void flat_runs_are_the_record_colour(void **state) {
    (void)state;
    uint64_t rng = 0xf1a7ull;
    static float z[RUN_MAX], other[4 * RUN_MAX];
    const mode_row *row = mode_of(ILLUM_SHADING_FLAT, false);
    for (int trial = 0; trial < 400; trial++) {
        const mode_resolver resolve = shade_resolver(row, trial % 2 ? ILLUM_ISA_AVX2 : ILLUM_ISA_SCALAR);
        attr_flat a;
        for (int v = 0; v < 3; v++) a.inv_w[v] = (float)(0.01 + support_rand(&rng)), a.zv[v] = 1.0f + v;
        for (int c = 0; c < 3; c++) a.col[c] = (float)support_rand(&rng);
        int64_t e[3], de[3];
        for (int k = 0; k < 3; k++) {
            e[k] = (int64_t)(support_rand(&rng) * 4e12) + 1;
            de[k] = (int64_t)((support_rand(&rng) * 2.0 - 1.0) * 2e9);
        }
        const int n = 1 + (int)(support_rand(&rng) * (RUN_MAX - 1));
        memset(rgba, 0, sizeof(float) * 4 * (size_t)n);
        resolve(&(shade_ctx){0}, NULL, &a, e, de, n, rgba, NULL);
        resolve(&(shade_ctx){0}, NULL, &a, e, de, n, other, z);
        for (int i = 0; i < n; i++) {
            const float want[4] = {a.col[0], a.col[1], a.col[2], 1.0f};
            assert_memory_equal(&rgba[4 * i], want, sizeof want);
            assert_memory_equal(&other[4 * i], want, sizeof want);
        }
    }
}

/* A small record resolves its pixels together (gathered from its box,
 * edge functions from their own formula) with the bits a run-by-run
 * resolve gives them, in every fast mode, on every resolver build, with Z
 * and without: the pixels it won and only those (ids, colours, A, Z), and
 * in Phong exactly the kernel's lanes. Vertices anywhere in the guard
 * band, so the edge functions reach 2^49. */
enum { FB_W = 15, FB_H = RUN_MAX / FB_W };

typedef struct record_out {
    uint32_t id[RUN_MAX];
    float rgba[4 * RUN_MAX], z[RUN_MAX];
    seen lanes[RUN_MAX];
} record_out;

static void resolve_once(const shade_ctx *ctx, shade_record_fn fn, const tri *t, const void *a,
                         const uint32_t *ids, bool with_z, record_out *out) {
    static float z[RUN_MAX];
    fb f = {.width = FB_W, .height = FB_H, .id = out->id, .rgba = rgba, .z = with_z ? z : NULL};
    memcpy(out->id, ids, sizeof out->id);
    for (int i = 0; i < 4 * RUN_MAX; i++) rgba[i] = -1.0f;
    for (int i = 0; i < RUN_MAX; i++) z[i] = -2.0f;
    memset(lanes, 0, sizeof lanes);
    if (ctx->queue) light_queue_init(ctx->queue, &(light_env){0}, record_lanes, false);
    hooked = ctx->queue;
    fn(ctx, &f, t, a, 7, 0, FB_H);
    if (ctx->queue) light_queue_flush(ctx->queue);
    memcpy(out->rgba, rgba, sizeof out->rgba);
    memcpy(out->z, z, sizeof out->z);
    memcpy(out->lanes, lanes, sizeof lanes);
}

static void records_resolve_as_runs_do(void **state) {
    (void)state;
    static const illum_material mat = {.ka = {0.1f, 0.2f, 0.3f}, .kd = {0.7f, 0.6f, 0.5f},
                                       .ks = {0.5f, 0.5f, 0.5f}, .shininess = 20};
    light_queue *q = aligned_alloc(64, (sizeof *q + 63) / 64 * 64);
    static record_out by_points, by_runs;
    uint64_t rng = 0x9a7e5ull;
    long won = 0;
    for (int trial = 0; trial < 3000; trial++) {
        const illum_shading modes[3] = {ILLUM_SHADING_FLAT, ILLUM_SHADING_GOURAUD, ILLUM_SHADING_PHONG};
        const mode_row *row = mode_of(modes[trial % 3], false);
        const illum_isa isa = trial / 3 % 2 ? ILLUM_ISA_AVX2 : ILLUM_ISA_SCALAR;
        const bool with_z = trial / 6 % 2, tints = trial / 12 % 2;
        tri t = {0};
        for (int v = 0; v < 3; v++) { /* anywhere in the guard band, or near the planes */
            const double span = trial % 4 == 0 ? (double)(1 << 23) : 40.0 * FIXED_ONE;
            t.x[v] = (int32_t)((support_rand(&rng) * 2.0 - 1.0) * span);
            t.y[v] = (int32_t)((support_rand(&rng) * 2.0 - 1.0) * span);
        }
        t.col0 = (int32_t)(support_rand(&rng) * FB_W), t.row0 = (int32_t)(support_rand(&rng) * FB_H);
        t.col1 = t.col0 + 1 + (int32_t)(support_rand(&rng) * (FB_W - t.col0));
        t.row1 = t.row0 + 1 + (int32_t)(support_rand(&rng) * (FB_H - t.row0));
        _Alignas(16) unsigned char buf[sizeof(attr_phong) + 9 * sizeof(float)];
        if (row->light_at == MODE_LIGHT_PIXEL) {
            random_attrs(&rng, trial / 24 % 6, buf);
        } else {
            float *f = (float *)buf; /* inv_w, then colours and Z at random */
            for (int k = 0; k < (int)(sizeof buf / sizeof *f); k++)
                f[k] = (float)(0.01 + support_rand(&rng));
        }
        uint32_t ids[RUN_MAX];
        for (int i = 0; i < RUN_MAX; i++) { /* won, lost to another, or empty */
            const double u = support_rand(&rng);
            ids[i] = u < 0.6 ? 7u : u < 0.8 ? 3u : FB_EMPTY;
        }
        shade_ctx ctx = {.mode = row, .resolve = shade_resolver(row, isa), .tints = tints,
                         .materials = &mat, .queue = row->light_at == MODE_LIGHT_PIXEL ? q : NULL};
        resolve_once(&ctx, shade_record_resolver(isa), &t, buf, ids, with_z, &by_points);
        ctx.by_runs = true;
        resolve_once(&ctx, shade_record_resolver(isa), &t, buf, ids, with_z, &by_runs);
        assert_memory_equal(by_points.id, by_runs.id, sizeof by_runs.id);
        assert_memory_equal(by_points.rgba, by_runs.rgba, sizeof by_runs.rgba);
        assert_memory_equal(by_points.z, by_runs.z, sizeof by_runs.z);
        assert_memory_equal(by_points.lanes, by_runs.lanes, sizeof by_runs.lanes);
        for (int i = 0; i < RUN_MAX; i++) won += by_runs.id[i] == FB_RESOLVED;
    }
    print_message("%ld pixels won by records\n", won);
    assert_true(won > 20000);
    free(q);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(phong_runs_are_the_one_pixel_formulas),
        cmocka_unit_test(colour_runs_are_the_one_pixel_formulas),
        cmocka_unit_test(flat_runs_are_the_record_colour),
        cmocka_unit_test(records_resolve_as_runs_do),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
