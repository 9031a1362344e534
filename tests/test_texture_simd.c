/*
 * texture_simd — the vector sampling of shade.c's AVX2 and AVX-512 twins
 * (texture_kernel.h) against texture.c's one-pixel code, bit for bit
 * (SHADING.md §8):
 *   - tex_sample for every wrap on each axis, every mag and min filter,
 *     odd and non-power-of-two sizes, coordinates on texel centres and
 *     edges, far outside [0, 1], huge, NaN and infinite, λ at and beside
 *     every LOD boundary (0, ½, the integers, the last level), NaN and
 *     infinite, in calls of 1 … 37 values (partial vectors);
 *   - tex_material_at for materials of every texture, shared and unshared
 *     occlusion, TEXCOORD_1, transforms, fixed factors, tints, with uv
 *     derivatives from magnification to far minification;
 *   - the resolvers: runs of textured and untextured records of Phong,
 *     Gouraud and flat, one after another into one light queue (staged
 *     lanes across runs, across a flush), the kernel a recorder, against
 *     the baseline build's resolvers;
 *   - renders: a generated textured scene and FlightHelmet (when
 *     ../shared/scenes/ext is there) in every mode on every ISA, the lights
 *     at intensity 0 — what is left, ambient × the textured k_a plus the
 *     textured emission, has the same bits in both kernel families, so the
 *     scalar and AVX2 images must be equal.
 * Where the CPU lacks an ISA its comparisons are skipped (and said).
 */
#include "light.h"
#include "light_queue.h"
#include "mode.h"
#include "shade.h"
#include "support.h"
#include "texture.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#ifdef SHADE_TWINS

typedef void (*sample_fn)(const scene_texture *, const float *, const float *, const float *, int,
                          float (*)[3]);
typedef void (*material_fn)(const scene_texture *, const illum_material *, const float (*)[2][6],
                            const float (*)[3], int, tex_material *);
static const struct {
    illum_isa isa;
    sample_fn sample;
    material_fn material;
} twins[] = {{ILLUM_ISA_AVX2, shade_tex_sample_avx2, shade_tex_material_avx2},
             {ILLUM_ISA_AVX512, shade_tex_sample_avx512, shade_tex_material_avx512}};
enum { TWINS = sizeof twins / sizeof *twins };

static uint64_t rng = 0x7e57ull;

static double rnd(void) {
    return support_rand(&rng);
}

static int rndi(int n) { /* [0, n) */
    return (int)(rnd() * n);
}

static uint8_t *random_rgba(int w, int h) {
    uint8_t *p = malloc(4 * (size_t)(w * h));
    for (int i = 0; i < 4 * w * h; i++) p[i] = (uint8_t)rndi(256);
    return p;
}

static bool twin_runs(int k) {
    static bool said[TWINS];
    const bool ok = light_isa_supported(twins[k].isa);
    if (!ok && !said[k]) {
        print_message("%s: not on this CPU, skipped\n", illum_isa_name(twins[k].isa));
        said[k] = true;
    }
    return ok;
}

/* A texture coordinate for a level-0 size n: anywhere, on texel edges and
 * centres, far away, or not finite. */
static float pick_coord(int n) {
    switch (rndi(9)) {
    case 0:
    case 1:
    case 2: return (float)(rnd() * 7.0 - 3.0);
    case 3: return (float)((rnd() * 2.0 - 1.0) * 1e6);
    case 4: return (float)((rnd() * 2.0 - 1.0) * (rndi(2) ? 1e12 : 3e38));
    case 5: return (float)(rndi(5 * n) - 2 * n) / (float)n;
    case 6: return ((float)(rndi(5 * n) - 2 * n) + 0.5f) / (float)n;
    case 7: return (float)(rnd() * 1e-3);
    default: {
        const float special[] = {NAN, INFINITY, -INFINITY, 0.0f, -0.0f, 1.0f, 1e-42f, -1e-42f};
        return special[rndi(8)];
    }
    }
}

/* A λ for a texture of q + 1 levels: anywhere, at or one ulp beside a
 * boundary, or not finite. */
static float pick_lambda(int q) {
    switch (rndi(4)) {
    case 0: return (float)(rnd() * (q + 4) - 2.0);
    case 1: {
        const float b = rndi(3) == 0 ? 0.5f : (float)rndi(q + 2);
        const int side = rndi(3);
        return side == 0 ? b : nextafterf(b, side == 1 ? INFINITY : -INFINITY);
    }
    case 2: return (float)rndi(q + 2) + 0.5f;
    default: {
        const float special[] = {NAN, INFINITY, -INFINITY, -0.0f, 1e-7f, 128.0f, -150.0f, -1.0f};
        return special[rndi(8)];
    }
    }
}

static void test_sample_lanes(void **state) {
    (void)state;
    const int sizes[][2] = {{1, 1}, {1, 7}, {5, 3}, {16, 16}, {37, 19}, {64, 32}, {100, 1}, {3, 64}};
    enum { N = 240 };
    static float u[N], v[N], lambda[N], want[N][3], got[N][3];
    long compared[TWINS] = {0};
    for (size_t z = 0; z < sizeof sizes / sizeof *sizes; z++) {
        const int w = sizes[z][0], h = sizes[z][1];
        uint8_t *px = random_rgba(w, h);
        for (int ws = ILLUM_WRAP_REPEAT; ws < ILLUM_WRAP_COUNT; ws++)
            for (int wt = ILLUM_WRAP_REPEAT; wt < ILLUM_WRAP_COUNT; wt++)
                for (int mag = ILLUM_FILTER_NEAREST; mag <= ILLUM_FILTER_LINEAR; mag++)
                    for (int min = ILLUM_FILTER_NEAREST; min < ILLUM_FILTER_COUNT; min++) {
                        const illum_texture d = {.width = w, .height = h, .rgba = px, .srgb = (z + (size_t)min) % 2,
                                                 .sampler = {.wrap_s = ws, .wrap_t = wt, .mag_filter = mag,
                                                             .min_filter = min}};
                        scene_texture t;
                        const char *why;
                        assert_int_equal(tex_create(&t, &d, &why), ILLUM_OK);
                        for (int i = 0; i < N; i++) {
                            u[i] = pick_coord(w), v[i] = pick_coord(h), lambda[i] = pick_lambda(t.levels - 1);
                            tex_sample(&t, u[i], v[i], lambda[i], want[i]);
                        }
                        for (int k = 0; k < TWINS; k++) {
                            if (!twin_runs(k)) continue;
                            for (int i = 0, n; i < N; i += n) { /* calls of 1 … 37 values */
                                n = 1 + rndi(37);
                                if (n > N - i) n = N - i;
                                twins[k].sample(&t, u + i, v + i, lambda + i, n, got + i);
                            }
                            for (int i = 0; i < N; i++)
                                if (memcmp(got[i], want[i], sizeof want[i]) != 0)
                                    fail_msg("%s, %dx%d wrap %d/%d mag %d min %d, (%a, %a) λ %a: (%a %a %a), "
                                             "scalar (%a %a %a)",
                                             illum_isa_name(twins[k].isa), w, h, ws, wt, mag, min, u[i], v[i],
                                             lambda[i], got[i][0], got[i][1], got[i][2], want[i][0], want[i][1],
                                             want[i][2]);
                            compared[k] += N;
                        }
                        tex_free(&t);
                    }
        free(px);
    }
    for (int k = 0; k < TWINS; k++)
        if (compared[k])
            print_message("%s: %ld samples, the scalar bits\n", illum_isa_name(twins[k].isa),
                          compared[k]);
    assert_true(compared[0] > 0 || !light_isa_supported(ILLUM_ISA_AVX2));
}

/* The textures of the material tests: sizes, samplers and decodings mixed. */
enum { TEXTURES = 6 };
static void make_textures(scene_texture tex[TEXTURES]) {
    const int sizes[TEXTURES][2] = {{64, 64}, {37, 19}, {16, 8}, {1, 1}, {128, 3}, {9, 9}};
    const illum_sampler samplers[TEXTURES] = {
        {0},
        {.wrap_s = ILLUM_WRAP_MIRRORED_REPEAT, .wrap_t = ILLUM_WRAP_CLAMP, .mag_filter = ILLUM_FILTER_NEAREST},
        {.min_filter = ILLUM_FILTER_LINEAR_MIPMAP_NEAREST},
        {.min_filter = ILLUM_FILTER_NEAREST_MIPMAP_LINEAR},
        {.wrap_s = ILLUM_WRAP_CLAMP, .min_filter = ILLUM_FILTER_NEAREST_MIPMAP_NEAREST},
        {.wrap_t = ILLUM_WRAP_MIRRORED_REPEAT, .min_filter = ILLUM_FILTER_LINEAR}};
    for (int k = 0; k < TEXTURES; k++) {
        uint8_t *px = random_rgba(sizes[k][0], sizes[k][1]);
        const illum_texture d = {.width = sizes[k][0], .height = sizes[k][1], .rgba = px,
                                 .srgb = k % 2 == 0, .sampler = samplers[k]};
        const char *why;
        assert_int_equal(tex_create(&tex[k], &d, &why), ILLUM_OK);
        free(px);
    }
}

/* Materials naming the textures 1 … TEXTURES in several ways. */
enum { MATERIALS = 6 };
static void make_materials(illum_material m[MATERIALS]) {
    const illum_material base = {.ka = {0.1f, 0.2f, 0.3f}, .kd = {0.5f, 0.4f, 0.3f}, .ks = {0.2f, 0.2f, 0.2f},
                                 .shininess = 30, .base_color = {0.9f, 0.8f, 0.7f}, .metallic = 0.4f,
                                 .roughness = 0.6f, .emissive = {0.3f, 0.2f, 0.1f}};
    for (int k = 0; k < MATERIALS; k++) m[k] = base;
    /* all five, occlusion sharing the metal-roughness sample, the normal
     * texture on TEXCOORD_1, transforms */
    m[0].base_color_texture = (illum_texture_ref){.texture = 1, .transform = {2, 0.5f, -0.25f, 1.5f, 0.1f, -3}};
    m[0].metallic_roughness_texture = (illum_texture_ref){.texture = 2};
    m[0].occlusion_texture = (illum_texture_ref){.texture = 2, .scale = 0.8f};
    m[0].emissive_texture = (illum_texture_ref){.texture = 3, .transform = {0, 1, 1, 0, 0, 0}};
    m[0].normal_texture = (illum_texture_ref){.texture = 4, .texcoord = 1, .scale = 1.3f};
    /* occlusion on its own texture; fixed factors */
    m[1] = m[0];
    m[1].occlusion_texture = (illum_texture_ref){.texture = 5, .scale = 0.5f};
    m[1].fixed = ILLUM_FIXED_KD | ILLUM_FIXED_KA | ILLUM_FIXED_SHININESS;
    /* base colour alone */
    m[2].base_color_texture = (illum_texture_ref){.texture = 6};
    /* metal-roughness, occlusion on the same texture with another transform */
    m[3].metallic_roughness_texture = (illum_texture_ref){.texture = 1, .transform = {1, 0, 0, 1, 0.5f, 0}};
    m[3].occlusion_texture = (illum_texture_ref){.texture = 1, .scale = 1.0f};
    m[3].fixed = ILLUM_FIXED_KS;
    /* emission and normal only, on TEXCOORD_1 */
    m[4].emissive_texture = (illum_texture_ref){.texture = 6, .texcoord = 1};
    m[4].normal_texture = (illum_texture_ref){.texture = 3, .scale = 0.7f};
    /* every texture on TEXCOORD_1 but occlusion: the metal-roughness
     * texture on TEXCOORD_0 (not the same sample) */
    m[5] = m[1];
    m[5].base_color_texture.texcoord = m[5].metallic_roughness_texture.texcoord = 1;
    m[5].emissive_texture.texcoord = 1;
    m[5].occlusion_texture = (illum_texture_ref){.texture = 2, .scale = 0.6f};
}

/* A derivative: from magnification to far minification, now and then 0
 * or not finite. */
static float pick_derivative(void) {
    if (rndi(40) == 0) {
        const float special[] = {0.0f, NAN, INFINITY, -INFINITY, 3e38f};
        return special[rndi(5)];
    }
    return (float)((rndi(2) ? 1 : -1) * pow(10.0, rnd() * 9.0 - 7.0));
}

static void test_material_lanes(void **state) {
    (void)state;
    scene_texture tex[TEXTURES];
    illum_material mats[MATERIALS];
    make_textures(tex);
    make_materials(mats);
    enum { N = 200 };
    static float uv[N][2][6], tint[N][3];
    static tex_material want[N], got[N];
    long compared = 0;
    for (int trial = 0; trial < 60; trial++) {
        const illum_material *m = &mats[trial % MATERIALS];
        const bool tinted = trial / MATERIALS % 2;
        for (int i = 0; i < N; i++) {
            for (int s = 0; s < 2; s++) {
                uv[i][s][0] = pick_coord(37), uv[i][s][1] = pick_coord(19);
                for (int c = 2; c < 6; c++) uv[i][s][c] = pick_derivative();
            }
            for (int c = 0; c < 3; c++) tint[i][c] = (float)rnd();
            memset(&want[i], 0, sizeof want[i]);
            tex_material_at(tex, m, (const float(*)[6])uv[i], tinted ? tint[i] : NULL, &want[i]);
        }
        for (int k = 0; k < TWINS; k++) {
            if (!twin_runs(k)) continue;
            memset(got, 0, sizeof got);
            for (int i = 0, n; i < N; i += n) {
                n = 1 + rndi(37);
                if (n > N - i) n = N - i;
                twins[k].material(tex, m, (const float(*)[2][6])uv + i, tinted ? (const float(*)[3])tint + i : NULL,
                                  n, got + i);
            }
            for (int i = 0; i < N; i++) {
                const tex_material *a = &got[i], *b = &want[i];
                const bool same = !memcmp(a->ka, b->ka, sizeof a->ka) && !memcmp(a->kd, b->kd, sizeof a->kd) &&
                                  !memcmp(a->ks, b->ks, sizeof a->ks) &&
                                  !memcmp(&a->shininess, &b->shininess, sizeof a->shininess) &&
                                  !memcmp(a->emissive, b->emissive, sizeof a->emissive) && a->bent == b->bent &&
                                  (!a->bent || !memcmp(a->nmap, b->nmap, sizeof a->nmap));
                if (!same)
                    fail_msg("%s, material %d%s, pixel %d: kd (%a %a %a) ks (%a) n %a ka (%a) e (%a) nmap (%a), "
                             "scalar kd (%a %a %a) ks (%a) n %a ka (%a) e (%a) nmap (%a)",
                             illum_isa_name(twins[k].isa), trial % MATERIALS, tinted ? " tinted" : "", i, a->kd[0],
                             a->kd[1], a->kd[2], a->ks[0], a->shininess, a->ka[0], a->emissive[0], a->nmap[0],
                             b->kd[0], b->kd[1], b->kd[2], b->ks[0], b->shininess, b->ka[0], b->emissive[0],
                             b->nmap[0]);
            }
            compared += N;
        }
    }
    print_message("%ld textured materials, the scalar bits\n", compared);
    for (int k = 0; k < TEXTURES; k++) tex_free(&tex[k]);
}

/* ---- The resolvers ------------------------------------------------------ */

enum { RUN_MAX = 160, RECORDS = 4 };

/* What the "kernel" saw of each lane, by destination pixel. */
typedef struct seen {
    float n[3], p[3], ka[3], kd[3], ks[3], shininess;
} seen;

static seen lanes[RUN_MAX];
static float rgba[4 * RUN_MAX], zbuf[RUN_MAX];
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
        for (int c = 0; c < 3; c++) s->ka[c] = b->ka[c][i], s->kd[c] = b->kd[c][i], s->ks[c] = b->ks[c][i];
        s->shininess = b->shininess[i];
    }
    return 0;
}

static float pm(double scale) {
    return (float)((rnd() * 2.0 - 1.0) * scale);
}

/* A random record of the mode, its attr_tex naming material `material`
 * (or ATTR_UNTEXTURED). */
static void random_record(const mode_row *row, bool tints, uint32_t material, unsigned char *buf) {
    memset(buf, 0, mode_attr_size(row, tints, true));
    float *inv_w = (float *)buf; /* every attr_* starts with it */
    for (int v = 0; v < 3; v++) inv_w[v] = (float)(0.01 + rnd());
    if (row->light_at == MODE_LIGHT_PIXEL) {
        attr_phong *a = (attr_phong *)buf;
        for (int v = 0; v < 3; v++)
            for (int c = 0; c < 3; c++) {
                a->pos[v][c] = pm(10.0), a->nrm[v][c] = pm(1.0);
                if (tints) attr_tints(a)[v][c] = (float)rnd();
            }
        a->material = material == ATTR_UNTEXTURED ? 0 : material;
    } else if (row->light_at == MODE_LIGHT_VERTEX) {
        attr_gouraud *a = (attr_gouraud *)buf;
        for (int v = 0; v < 3; v++) {
            a->zv[v] = (float)(1.0 + 10.0 * rnd());
            for (int c = 0; c < 3; c++) a->col[v][c] = (float)rnd();
        }
    } else {
        attr_flat *a = (attr_flat *)buf;
        for (int v = 0; v < 3; v++) a->zv[v] = (float)(1.0 + 10.0 * rnd()), a->col[v] = (float)rnd();
    }
    attr_tex *t = attr_tex_at(buf, mode_attr_size(row, tints, false));
    t->material = material;
    for (int v = 0; v < 3; v++) {
        t->dey[v] = pm(2e9);
        for (int s = 0; s < 2; s++)
            for (int c = 0; c < 2; c++) t->uv[s][v][c] = pm(rndi(4) ? 2.0 : 300.0);
    }
    if (row->light_at == MODE_LIGHT_PIXEL) {
        t->phong.has_tan = rndi(4) != 0;
        for (int v = 0; v < 3; v++)
            for (int c = 0; c < 4; c++) t->phong.tan[v][c] = c == 3 ? (rndi(2) ? 1.0f : -1.0f) : pm(1.0);
    } else {
        for (int v = 0; v < 3; v++)
            for (int c = 0; c < 3; c++)
                t->split.d[v][c] = (float)rnd(), t->split.s[v][c] = (float)rnd(), t->split.tint[v][c] = (float)rnd();
    }
}

/* One sequence of runs through resolve into a fresh queue, then the
 * staged lanes completed and the queue flushed. */
static void resolve_runs(const shade_ctx *base, mode_resolver resolve, light_queue *q, int offset,
                         unsigned char recs[RECORDS][512], const int *which, const int64_t (*e)[3],
                         const int64_t (*de)[3], const int *len, int runs) {
    static const illum_material plain = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.5f, 0.5f, 0.5f}, .shininess = 8};
    static float sink[3];
    light_env env = {.ambient = {0.05f, 0.06f, 0.07f}};
    light_queue_init(q, &env, record_lanes, false);
    hooked = q;
    shade_ctx ctx = *base;
    ctx.resolve = resolve, ctx.queue = q, ctx.env = &env;
    memset(lanes, 0, sizeof lanes), memset(rgba, 0, sizeof rgba), memset(zbuf, 0, sizeof zbuf);
    for (int k = 0; k < offset; k++)
        light_queue_push(q, (const float[3]){0, 0, 1}, (const float[3]){0, 0, -1}, &plain, NULL, sink);
    for (int r = 0, at = 0; r < runs; at += len[r], r++)
        resolve(&ctx, q, recs[which[r]], e[r], de[r], len[r], rgba + 4 * at, zbuf + at);
    if (shade_pending) shade_pending();
    light_queue_flush(q);
}

static void test_resolver_runs(void **state) {
    (void)state;
    scene_texture tex[TEXTURES];
    illum_material mats[MATERIALS];
    make_textures(tex);
    make_materials(mats);
    light_queue *q = aligned_alloc(64, (sizeof *q + 63) / 64 * 64);
    static unsigned char recs[RECORDS][512];
    static seen want_lanes[RUN_MAX];
    static float want_rgba[4 * RUN_MAX], want_z[RUN_MAX];
    long compared[TWINS] = {0};
    for (int trial = 0; trial < 3000; trial++) {
        const illum_shading mode = (illum_shading)(ILLUM_SHADING_FLAT + trial % 3);
        const mode_row *row = mode_of(mode, false);
        const bool tints = trial / 3 % 2 && mode == ILLUM_SHADING_PHONG;
        assert_true(mode_attr_size(row, tints, true) <= sizeof recs[0]);
        for (int k = 0; k < RECORDS; k++) /* one untextured record among them */
            random_record(row, tints, k == RECORDS - 1 ? ATTR_UNTEXTURED : (uint32_t)rndi(MATERIALS), recs[k]);
        int which[32], len[32], runs = 0, total = 0;
        int64_t e[32][3], de[32][3];
        while (runs < 32) {
            const int n = 1 + (rndi(3) ? rndi(4) : rndi(30));
            if (total + n > RUN_MAX) break;
            which[runs] = rndi(RECORDS), len[runs] = n;
            for (int c = 0; c < 3; c++) {
                e[runs][c] = (int64_t)(rnd() * 4e12) + 1;
                de[runs][c] = (int64_t)((rnd() * 2.0 - 1.0) * 2e9);
            }
            total += n, runs++;
        }
        const shade_ctx base = {.mode = row, .tints = tints, .tex = true, .materials = mats, .textures = tex};
        const int offset = rndi(64);
        resolve_runs(&base, row->resolve, q, offset, recs, which, (const int64_t(*)[3])e,
                     (const int64_t(*)[3])de, len, runs);
        memcpy(want_lanes, lanes, sizeof lanes), memcpy(want_rgba, rgba, sizeof rgba);
        memcpy(want_z, zbuf, sizeof zbuf);
        for (int k = 0; k < TWINS; k++) {
            if (!twin_runs(k)) continue;
            const mode_resolver twin = shade_resolver(row, twins[k].isa);
            assert_true(twin != row->resolve);
            resolve_runs(&base, twin, q, offset, recs, which, (const int64_t(*)[3])e, (const int64_t(*)[3])de, len,
                         runs);
            for (int i = 0; i < total; i++) {
                if (memcmp(&lanes[i], &want_lanes[i], sizeof lanes[i]) ||
                    memcmp(rgba + 4 * i, want_rgba + 4 * i, 16) ||
                    memcmp(&zbuf[i], &want_z[i], sizeof zbuf[i]))
                    fail_msg("%s, %s%s, trial %d, pixel %d of %d: kd %a ks %a n %a N (%a %a %a) rgb (%a %a %a) "
                             "z %a; baseline kd %a ks %a n %a N (%a %a %a) rgb (%a %a %a) z %a",
                             illum_isa_name(twins[k].isa), illum_shading_name(mode), tints ? " tinted" : "", trial, i,
                             total, lanes[i].kd[0], lanes[i].ks[0], lanes[i].shininess, lanes[i].n[0], lanes[i].n[1],
                             lanes[i].n[2], rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2], zbuf[i],
                             want_lanes[i].kd[0], want_lanes[i].ks[0], want_lanes[i].shininess, want_lanes[i].n[0],
                             want_lanes[i].n[1], want_lanes[i].n[2], want_rgba[4 * i], want_rgba[4 * i + 1],
                             want_rgba[4 * i + 2], want_z[i]);
                assert_true(rgba[4 * i + 3] == 1.0f);
            }
            compared[k] += total;
        }
    }
    for (int k = 0; k < TWINS; k++)
        if (compared[k])
            print_message("%s: %ld resolved pixels, the baseline's bits\n",
                          illum_isa_name(twins[k].isa), compared[k]);
    free(q);
    for (int k = 0; k < TEXTURES; k++) tex_free(&tex[k]);
}

/* ---- Renders ------------------------------------------------------------ */

/* A 6 × 6 grid of quads, uv from −3 to 5 (repeat, mirror and clamp all
 * reached), tangents, two materials of every texture and one plain, a
 * camera at a slant so that the far quads are minified. */
static illum_scene *textured_grid(void) {
    enum { G = 6, V = (G + 1) * (G + 1) };
    static float pos[3 * V], nrm[3 * V], uv[2 * V], uv1[2 * V], tan4[4 * V];
    static uint32_t idx[6 * G * G];
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    for (int j = 0, k = 0; j <= G; j++)
        for (int i = 0; i <= G; i++, k++) {
            pos[3 * k] = (float)i - G / 2.0f, pos[3 * k + 1] = 0.0f, pos[3 * k + 2] = -(float)j * 2.0f;
            nrm[3 * k] = 0.1f * (float)(i % 2), nrm[3 * k + 1] = 1.0f, nrm[3 * k + 2] = 0.0f;
            uv[2 * k] = -3.0f + 8.0f * (float)i / G, uv[2 * k + 1] = -3.0f + 8.0f * (float)j / G;
            uv1[2 * k] = 0.3f * (float)j, uv1[2 * k + 1] = 0.7f * (float)i;
            tan4[4 * k] = 1.0f, tan4[4 * k + 1] = 0.0f, tan4[4 * k + 2] = 0.1f * (float)j;
            tan4[4 * k + 3] = j % 2 ? 1.0f : -1.0f;
        }
    uint32_t ni = 0;
    for (int j = 0; j < G; j++)
        for (int i = 0; i < G; i++) {
            const uint32_t a = (uint32_t)(j * (G + 1) + i), b = a + 1, c = a + G + 1, d = c + 1;
            const uint32_t t[6] = {a, b, d, a, d, c};
            memcpy(idx + ni, t, sizeof t), ni += 6;
        }
    const int sizes[5][2] = {{64, 64}, {37, 19}, {16, 8}, {128, 3}, {9, 9}};
    const illum_sampler smp[5] = {{0},
                                  {.wrap_s = ILLUM_WRAP_MIRRORED_REPEAT, .wrap_t = ILLUM_WRAP_CLAMP},
                                  {.min_filter = ILLUM_FILTER_LINEAR_MIPMAP_NEAREST,
                                   .mag_filter = ILLUM_FILTER_NEAREST},
                                  {.wrap_t = ILLUM_WRAP_MIRRORED_REPEAT,
                                   .min_filter = ILLUM_FILTER_NEAREST_MIPMAP_LINEAR},
                                  {.wrap_s = ILLUM_WRAP_CLAMP}};
    for (int k = 0; k < 5; k++) {
        uint8_t *px = random_rgba(sizes[k][0], sizes[k][1]);
        const illum_texture t = {.width = sizes[k][0], .height = sizes[k][1], .rgba = px, .srgb = k == 0 || k == 3,
                                 .sampler = smp[k]};
        assert_int_equal(illum_scene_add_texture(s, &t, NULL), ILLUM_OK);
        free(px);
    }
    illum_material m[3] = {
        {.base_color = {0.9f, 0.8f, 0.7f}, .metallic = 0.5f, .roughness = 0.5f, .emissive = {0.2f, 0.1f, 0.05f},
         .base_color_texture = {.texture = 1, .transform = {2, 0, 0, 1, 0.25f, 0}},
         .metallic_roughness_texture = {.texture = 2},
         .occlusion_texture = {.texture = 2, .scale = 0.7f},
         .emissive_texture = {.texture = 4},
         .normal_texture = {.texture = 5, .scale = 1.3f}},
        {.base_color = {0.5f, 0.9f, 0.7f}, .metallic = 0.1f, .roughness = 0.8f, .emissive = {0.1f, 0.3f, 0.2f},
         .base_color_texture = {.texture = 3, .texcoord = 1},
         .occlusion_texture = {.texture = 5, .scale = 0.4f},
         .emissive_texture = {.texture = 1, .transform = {0, 3, 3, 0, 0, 0}}},
        {.kd = {0.4f, 0.4f, 0.4f}, .ka = {0.4f, 0.4f, 0.4f}, .shininess = 10}};
    for (int k = 0; k < 3; k++) {
        uint32_t mi;
        assert_int_equal(illum_scene_add_material(s, &m[k], &mi), ILLUM_OK);
        /* the grid three times, one material each, side by side */
        static float moved[3][3 * V];
        for (int i = 0; i < V; i++)
            moved[k][3 * i] = pos[3 * i] + 7.0f * (float)(k - 1), moved[k][3 * i + 1] = pos[3 * i + 1],
                         moved[k][3 * i + 2] = pos[3 * i + 2];
        illum_mesh mesh = {.positions = moved[k], .normals = nrm, .indices = idx, .vertex_count = V,
                           .index_count = ni, .material = mi, .texcoords = {uv, uv1}, .tangents = tan4};
        assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    }
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 0.9f, .znear = 0.1f, .zfar = 100};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 2.5f, 3}, (const float[3]){0, 0, -6}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

/* Lights at intensity 0 (they add exactly 0: SHADING.md §8) and an
 * ambient: the image is k_a I_a + emission, with the same bits in both
 * kernel families. */
static void darken(illum_scene *s) {
    illum_scene_clear_lights(s);
    const illum_light l = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 0,
                           .direction = {0, -1, 0}};
    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
    illum_scene_set_ambient(s, (const float[3]){0.6f, 0.5f, 0.4f});
}

/* scene in every mode on scalar, SSE2 and the twins' ISAs: the same bits. */
static void same_bits_every_isa(const illum_scene *s, const char *name, int w, int h) {
    const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2, ILLUM_ISA_AVX512};
    for (int mode = ILLUM_SHADING_FLAT; mode < ILLUM_SHADING_COUNT; mode++) {
        float *first = NULL;
        int compared = 0, textured = 0;
        for (size_t k = 0; k < sizeof isas / sizeof *isas; k++) {
            const illum_renderer_desc d = {.width = w, .height = h, .shading = mode, .isa = isas[k], .threads = 2};
            illum_renderer *r;
            assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
            assert_int_equal(illum_render(r, s), ILLUM_OK);
            illum_stats st;
            illum_renderer_stats(r, &st);
            illum_image img;
            illum_renderer_image(r, &img);
            const size_t bytes = sizeof(float) * 4 * (size_t)w * (size_t)h;
            if (st.isa != isas[k]) {
                /* an ISA the CPU lacks falls back: not compared */
            } else if (!first) {
                first = malloc(bytes);
                memcpy(first, img.rgba, bytes);
                for (int i = 0; i < w * h; i++) textured += first[4 * i + 3] == 1.0f;
            } else {
                for (int i = 0; i < w * h; i++)
                    if (memcmp(first + 4 * i, img.rgba + 4 * i, 16))
                        fail_msg("%s, %s, %s: pixel (%d, %d) (%a %a %a), scalar (%a %a %a)", name,
                                 illum_shading_name(mode), illum_isa_name(isas[k]), i % w, i / w, img.rgba[4 * i],
                                 img.rgba[4 * i + 1], img.rgba[4 * i + 2], first[4 * i], first[4 * i + 1],
                                 first[4 * i + 2]);
                compared++;
            }
            illum_renderer_destroy(r);
        }
        print_message("%s, %s: %d covered pixels, %d ISAs with the scalar bits\n", name, illum_shading_name(mode),
                      textured, compared);
        assert_true(textured > w * h / 8);
        assert_true(compared >= 1); /* SSE2 at least */
        free(first);
    }
}

static void test_render_same_bits(void **state) {
    (void)state;
    illum_scene *s = textured_grid();
    darken(s);
    same_bits_every_isa(s, "textured grid", 160, 120);
    illum_scene_destroy(s);
}

static void test_ext_same_bits(void **state) {
    (void)state;
    const char *dir = support_input_path("ILLUM_EXT_SCENES", "../shared/scenes/ext");
    char path[1024];
    snprintf(path, sizeof path, "%s/FlightHelmet/FlightHelmet.gltf", dir);
    support_need(path, SUPPORT_EXTERNAL, "(set ILLUM_EXT_SCENES)");
    illum_scene *s;
    assert_int_equal(illum_scene_load_gltf(path, NULL, &s), ILLUM_OK);
    darken(s);
    same_bits_every_isa(s, "FlightHelmet", 240, 240);
    illum_scene_destroy(s);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sample_lanes),   cmocka_unit_test(test_material_lanes),
        cmocka_unit_test(test_resolver_runs),  cmocka_unit_test(test_render_same_bits),
        cmocka_unit_test(test_ext_same_bits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

#else /* no SIMD twins on this target */

static void test_no_twins(void **state) {
    (void)state;
    print_message("no AVX2 / AVX-512 twins in this build: nothing to compare\n");
}

int main(void) {
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_no_twins)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}

#endif
