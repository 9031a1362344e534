/*
 * test_light — the lighting kernels against the double reference
 * (SHADING.md §1, §3, §8), table-driven over every ISA this CPU has and
 * every accuracy class, in the manner of llvmpipe's lp_test_arit.c.
 *
 * One set of inputs (random scenes and hostile cases) is generated once,
 * its reference C_ref and bound quantities computed once, and every
 * (ISA, class) row then runs the kernel that light_kernel_select picks for
 * each case's env and compares channel by channel:
 *
 *   |C − C_ref| ≤ e_M·(M + X) + e_S·n·Σ_s + D
 *
 * with (e_M, e_S) = (2⁻²⁰, 2⁻²⁰) exact, (2⁻¹², 2⁻¹⁸) half, (2⁻⁸, 2⁻¹⁴) fast,
 * M, Σ_s, n from light_ref_bounds, and two terms for what §8 leaves out
 * (both documented at extra_terms() below):
 *   X — the magnification of input rounding by the spot cone and the range
 *       window (scaled like the M term);
 *   D — the cut-offs where the model itself is discontinuous: the specular
 *       of a light with N·L within 2⁻¹⁸ of 0, a light with d² within
 *       2⁻¹⁸ of 1e-16 (the kernel may fall on either side).
 * Where C_ref exceeds float the kernel must give +inf; non-finite C_ref is
 * not compared.
 *
 * Counts: 1,000,000 random points natively; 100,000 with ILLUM_TEST_QUICK
 * set or under a sanitizer. The scalar kernel is checked at the exact
 * class on the same inputs (at least 100,000) and on hand-computed cases.
 */
#include "light.h"

#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_UNDEFINED__)
#define UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define UNDER_SANITIZER 1
#endif
#endif
#ifndef UNDER_SANITIZER
#define UNDER_SANITIZER 0
#endif

#define MAX_LIGHTS 8
#define N_FULL 1000000
#define N_QUICK 100000

/* ---- Random numbers (splitmix64: deterministic, seedable) -------------- */

static uint64_t rng_state = 0x1llu;

static uint64_t rng_u64(void) {
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15llu);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9llu;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebllu;
    return z ^ (z >> 31);
}
static double rnd(void) { return (double)(rng_u64() >> 11) * 0x1p-53; }
static double rnd_in(double lo, double hi) { return lo + (hi - lo) * rnd(); }
static double rnd_log(double lo, double hi) { return exp(rnd_in(log(lo), log(hi))); }
static bool chance(double p) { return rnd() < p; }

static void rnd_unit(double v[3]) {
    double l2;
    do {
        for (int c = 0; c < 3; c++) v[c] = rnd_in(-1.0, 1.0);
        l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    } while (l2 > 1.0 || l2 < 1e-4);
    double l = sqrt(l2);
    for (int c = 0; c < 3; c++) v[c] /= l;
}

static void unit_f(const double v[3], float out[3]) {
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int c = 0; c < 3; c++) out[c] = (float)(v[c] / l);
}

/* ---- Test cases -------------------------------------------------------- */

/* What the comparison needs of one lane's reference, per channel. */
typedef struct lane_ref {
    double c[3];               /* C_ref */
    float m[3], ns[3], x[3], d[3]; /* M, n·Σ_s, X, D */
} lane_ref;

typedef struct tcase {
    light_batch b; /* first: 64-byte aligned through the allocation */
    light_src lights[MAX_LIGHTS];
    light_src_d lights_d[MAX_LIGHTS];
    light_env env;
    int n;
    bool hostile;
    lane_ref ref[LIGHT_BATCH];
} tcase;

typedef struct suite {
    tcase *cases;
    size_t count, cap;
    size_t points;
} suite;

static suite g_suite;

static tcase *new_case(suite *s) {
    if (s->count == s->cap) {
        size_t cap = s->cap ? s->cap * 2 : 1024;
        tcase *p = aligned_alloc(ILLUM_ALIGN, cap * sizeof *p);
        assert_non_null(p);
        if (s->count) memcpy(p, s->cases, s->count * sizeof *p);
        for (size_t i = 0; i < s->count; i++) { /* env points into its own case */
            p[i].env.lights = p[i].lights;
            p[i].env.lights_d = p[i].lights_d;
        }
        free(s->cases);
        s->cases = p;
        s->cap = cap;
    }
    tcase *t = &s->cases[s->count++];
    memset(t, 0, sizeof *t);
    t->env.lights = t->lights;
    t->env.lights_d = t->lights_d;
    return t;
}

/* The double light is the float light widened: §8 compares the kernel
 * with the formula on the same float inputs. */
static void widen_lights(tcase *t) {
    for (int k = 0; k < t->env.count; k++) {
        const light_src *l = &t->lights[k];
        light_src_d *d = &t->lights_d[k];
        d->type = l->type;
        for (int c = 0; c < 3; c++) {
            d->pos[c] = l->pos[c];
            d->dir[c] = l->dir[c];
            d->rgb[c] = l->rgb[c];
        }
        d->inv_range = l->inv_range;
        d->cos_outer = l->cos_outer;
        d->inv_cone = l->inv_cone;
    }
    for (int c = 0; c < 3; c++) t->env.ambient_d[c] = t->env.ambient[c];
}

static void set_light_common(light_src *l, int type, double intensity) {
    memset(l, 0, sizeof *l);
    l->type = type;
    for (int c = 0; c < 3; c++) l->rgb[c] = (float)(intensity * rnd_in(0.2, 1.0));
}

static void set_spot(light_src *l, double outer, double inner) {
    l->cos_outer = (float)cos(outer);
    l->inv_cone = (float)(1.0 / fmax(cos(inner) - cos(outer), 1e-3));
}

/* ---- The reference and the extra bound terms --------------------------- */

/*
 * What the §8 bounds leave out, per light (the kernel's float rounding of
 * its inputs, about 2⁻²³ relative in d and in cos θ, is magnified here):
 *
 * Spot cone. t = (cos θ − cos_o)·inv_cone; an error δ in cos θ moves t by
 * δ·inv_cone (inv_cone up to 1000) and t² by 2t·δ·inv_cone. With δ ≤ 2⁻²²
 * for the float kernels, the term X += 2t·inv_cone·I₀(k_d + k_s) (I₀ the
 * intensity without the cone factor) times the class's e_M (2⁻²⁰ for
 * exact) gives 4× headroom; it vanishes when t is clamped to 0.
 *
 * Range window. w = 1 − q⁴, q = d/range: a relative error δ in d moves w
 * by 4q⁴δ, not relative to w — near the range's edge w → 0 while the error
 * does not. X += 4q⁴·I_w(k_d + k_s) (I_w without the window), again times
 * e_M, while 0 < w < 1.
 *
 * Cut-offs (class-independent D): S_i = 0 whenever N·L ≤ 0, so where the
 * reference's N·L is within 2⁻¹⁸ of 0 (the float kernels' N·L is good to
 * ~2⁻²¹) the kernel may include or drop I·k_s·S of that light;
 * D += I·k_s·S_uncut (S evaluated ignoring the cut). Likewise a light with
 * d² within a factor 1 ± 2⁻¹⁸ of 1e-16: D += I(k_d + k_s).
 */
static void dot_unit(const double a[3], double out[3]) {
    double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int c = 0; c < 3; c++) out[c] = a[c] / l;
}
static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void extra_terms(const light_env *env, const light_point_d *pt, double x[3], double d[3]) {
    for (int c = 0; c < 3; c++) x[c] = d[c] = 0.0;
    double N[3];
    dot_unit(pt->n, N);
    double V[3] = {0.0, 0.0, 1.0};
    if (!env->ortho) {
        double mp[3] = {-pt->p[0], -pt->p[1], -pt->p[2]};
        dot_unit(mp, V);
    }
    double shin = fmin(fmax(pt->shininess, 0.0), LIGHT_MAX_SHININESS);
    for (int k = 0; k < env->count; k++) {
        const light_src_d *l = &env->lights_d[k];
        double L[3], base = 1.0, cone = 1.0, window = 1.0, xs = 0.0;
        if (l->type == ILLUM_LIGHT_DIRECTIONAL) {
            for (int c = 0; c < 3; c++) L[c] = l->dir[c];
        } else {
            double D[3] = {l->pos[0] - pt->p[0], l->pos[1] - pt->p[1], l->pos[2] - pt->p[2]};
            double d2 = dot3(D, D);
            if (fabs(d2 / 1e-16 - 1.0) <= 0x1p-18) {
                double a = 1.0 / fmax(d2, 1e-8);
                for (int c = 0; c < 3; c++)
                    d[c] += fabs(l->rgb[c]) * a * (fabs(pt->kd[c]) + fabs(pt->ks[c]));
            }
            if (!(d2 >= 1e-16)) continue;
            double dist = sqrt(d2);
            for (int c = 0; c < 3; c++) L[c] = D[c] / dist;
            base = 1.0 / fmax(d2, 1e-8);
            double dw = 0.0, dc = 0.0;
            if (l->inv_range > 0.0) {
                double q = dist * l->inv_range, q4 = q * q * q * q;
                window = fmin(fmax(1.0 - q4, 0.0), 1.0);
                if (window > 0.0 && window < 1.0) dw = 4.0 * q4;
            }
            if (l->type == ILLUM_LIGHT_SPOT) {
                double t = (-dot3(L, l->dir) - l->cos_outer) * l->inv_cone;
                double tc = fmin(fmax(t, 0.0), 1.0);
                cone = tc * tc;
                if (t > 0.0) dc = 2.0 * tc * l->inv_cone;
            }
            xs = base * (dw * cone + dc * window);
        }
        double I[3];
        for (int c = 0; c < 3; c++) {
            I[c] = l->rgb[c] * base * window * cone;
            x[c] += fabs(l->rgb[c]) * xs * (fabs(pt->kd[c]) + fabs(pt->ks[c]));
        }
        double ndl = dot3(N, L);
        if (fabs(ndl) <= 0x1p-18) {
            double s;
            if (env->blinn) {
                double H[3] = {L[0] + V[0], L[1] + V[1], L[2] + V[2]};
                double h = sqrt(dot3(H, H));
                s = h > 0.0 ? dot3(N, H) / h : 0.0;
            } else {
                double R[3];
                for (int c = 0; c < 3; c++) R[c] = 2.0 * ndl * N[c] - L[c];
                s = dot3(R, V);
            }
            double S = pow(fmax(s, 0.0), shin);
            for (int c = 0; c < 3; c++) d[c] += fabs(I[c] * pt->ks[c]) * S;
        }
    }
}

static void compute_refs(tcase *t) {
    widen_lights(t);
    for (int i = 0; i < t->n; i++) {
        light_point_d pt;
        light_point_from_batch(&t->b, i, &pt);
        double c[3], m[3], ss[3], n, x[3], d[3];
        light_ref(&t->env, &pt, c);
        light_ref_bounds(&t->env, &pt, m, ss, &n);
        extra_terms(&t->env, &pt, x, d);
        lane_ref *r = &t->ref[i];
        for (int ch = 0; ch < 3; ch++) {
            r->c[ch] = c[ch];
            r->m[ch] = (float)m[ch];
            r->ns[ch] = (float)(n * ss[ch]);
            r->x[ch] = (float)x[ch];
            r->d[ch] = (float)d[ch];
        }
    }
}

/* Lanes past n: anything, and hostile, to show they do not leak. */
static void poison_tail(light_batch *b, int n) {
    static const float junk[] = {NAN, INFINITY, -INFINITY, 0.0f, 1e-42f, 3e38f, -1.0f};
    float *fields[] = {b->nx, b->ny, b->nz, b->px, b->py, b->pz, b->ka[0], b->ka[1], b->ka[2],
                       b->kd[0], b->kd[1], b->kd[2], b->ks[0], b->ks[1], b->ks[2], b->shininess};
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; f++)
        for (int i = n; i < LIGHT_BATCH; i++) fields[f][i] = junk[(i + f) % 7];
}

/* ---- Random scenes ----------------------------------------------------- */

static void random_point(tcase *t, int i, bool facing) {
    light_batch *b = &t->b;
    double P[3] = {0, 0, 0};
    double z = rnd_log(0.2, 60.0);
    P[0] = rnd_in(-z, z), P[1] = rnd_in(-z, z), P[2] = -z;
    double N[3];
    rnd_unit(N);
    if (facing && !t->env.ortho) {
        /* mostly facing the eye, as visible surfaces do */
        double V[3] = {-P[0], -P[1], -P[2]};
        dot_unit(V, V);
        if (dot3(N, V) < -0.2)
            for (int c = 0; c < 3; c++) N[c] = -N[c];
    }
    double len = chance(0.5) ? 1.0 : rnd_log(1e-3, 1e3);
    b->nx[i] = (float)(N[0] * len), b->ny[i] = (float)(N[1] * len), b->nz[i] = (float)(N[2] * len);
    b->px[i] = (float)P[0], b->py[i] = (float)P[1], b->pz[i] = (float)P[2];
    for (int c = 0; c < 3; c++) {
        b->kd[c][i] = (float)rnd();
        b->ks[c][i] = (float)rnd();
        b->ka[c][i] = chance(0.8) ? b->kd[c][i] : (float)rnd();
    }
    double r = rnd();
    b->shininess[i] = r < 0.05 ? 0.0f : r < 0.1 ? 1.0f : r < 0.15 ? 16384.0f
                                                 : (float)rnd_log(1.0, 16384.0);
}

static void random_case(suite *s) {
    tcase *t = new_case(s);
    light_env *e = &t->env;
    e->blinn = chance(0.5);
    e->ortho = chance(0.2);
    if (chance(0.7))
        for (int c = 0; c < 3; c++) e->ambient[c] = (float)rnd_in(0.0, 0.2);
    double r = rnd();
    e->count = r < 0.03 ? 0 : r < 0.35 ? 1 : r < 0.85 ? 1 + (int)(rng_u64() % 4) : MAX_LIGHTS;
    int kinds = (int)(rng_u64() % 3); /* 0: directional only, 1: + point, 2: + spot */
    /* the scene's centre, for aiming lights */
    double ctr[3] = {rnd_in(-5, 5), rnd_in(-5, 5), -rnd_log(0.5, 40.0)};
    for (int k = 0; k < e->count; k++) {
        light_src *l = &t->lights[k];
        int type = kinds == 0 ? ILLUM_LIGHT_DIRECTIONAL : (int)(1 + rng_u64() % (unsigned)(kinds + 1));
        double big = chance(0.05) ? rnd_log(1.0, 1e30) : rnd_log(1e-2, 1e2);
        if (type == ILLUM_LIGHT_DIRECTIONAL) {
            set_light_common(l, type, big);
            double L[3];
            rnd_unit(L);
            unit_f(L, l->dir);
            continue;
        }
        double dist = rnd_log(0.05, 50.0);
        set_light_common(l, type, big * dist * dist);
        double dir[3];
        rnd_unit(dir);
        for (int c = 0; c < 3; c++) l->pos[c] = (float)(ctr[c] + dist * dir[c]);
        if (chance(0.4)) l->inv_range = (float)(1.0 / (dist * rnd_in(0.5, 4.0)));
        if (type == ILLUM_LIGHT_SPOT) {
            double axis[3] = {ctr[0] - l->pos[0], ctr[1] - l->pos[1], ctr[2] - l->pos[2]};
            double jit[3];
            rnd_unit(jit);
            for (int c = 0; c < 3; c++) axis[c] = axis[c] / dist + 0.3 * jit[c];
            unit_f(axis, l->dir);
            double outer = rnd_in(0.05, 1.5);
            double inner = chance(0.2) ? outer : rnd_in(0.0, outer);
            set_spot(l, outer, inner);
        }
    }
    t->n = chance(0.85) ? LIGHT_BATCH : 1 + (int)(rng_u64() % LIGHT_BATCH);
    bool no_spec = chance(0.15);
    for (int i = 0; i < t->n; i++) {
        random_point(t, i, chance(0.9));
        if (no_spec) t->b.ks[0][i] = t->b.ks[1][i] = t->b.ks[2][i] = 0.0f;
    }
    /* points near the scene's centre, where the lights aim */
    for (int i = 0; i < t->n; i++)
        if (chance(0.5)) {
            t->b.px[i] = (float)(ctr[0] + rnd_in(-3, 3));
            t->b.py[i] = (float)(ctr[1] + rnd_in(-3, 3));
            t->b.pz[i] = (float)(ctr[2] + rnd_in(-3, 3));
        }
    poison_tail(&t->b, t->n);
    compute_refs(t);
}

/* ---- Hostile cases ----------------------------------------------------- */

/* A case of one lane group filled with copies of a base point, varied per
 * lane by the caller. */
static tcase *hostile_case(suite *s, int count, bool blinn, bool ortho) {
    tcase *t = new_case(s);
    t->hostile = true;
    t->env.count = count;
    t->env.blinn = blinn;
    t->env.ortho = ortho;
    for (int c = 0; c < 3; c++) t->env.ambient[c] = 0.03f;
    t->n = LIGHT_BATCH;
    for (int i = 0; i < LIGHT_BATCH; i++) {
        t->b.nx[i] = 0.0f, t->b.ny[i] = 0.0f, t->b.nz[i] = 1.0f;
        t->b.px[i] = 0.1f, t->b.py[i] = -0.2f, t->b.pz[i] = -3.0f;
        for (int c = 0; c < 3; c++) {
            t->b.ka[c][i] = 0.2f;
            t->b.kd[c][i] = 0.5f + 0.1f * (float)c;
            t->b.ks[c][i] = 0.3f;
        }
        static const float shin[] = {0.0f, 1.0f, 16384.0f, 32.0f, 0.0f, 1.0f, 16384.0f, 500.0f};
        t->b.shininess[i] = shin[i % 8];
    }
    return t;
}

static float denormal_or(int i, float f) {
    static const float d[] = {1e-40f, -1e-41f, 1.4e-45f, -0.0f, 0.0f, 1e-38f, 3e-39f, -2e-42f};
    return (i & 1) ? d[(i / 2) % 8] : f;
}

static void hostile_cases(suite *s) {
    for (int rep = 0; rep < 4; rep++) {
        bool blinn = rep & 1, ortho = rep & 2;
        /* ±0 and subnormal normal components, NaN normals, grazing V, N·L
         * around 0 (both signs), subnormal P components. */
        tcase *t = hostile_case(s, 2, blinn, ortho);
        set_light_common(&t->lights[0], ILLUM_LIGHT_DIRECTIONAL, 1.0);
        double L0[3] = {0.3, 0.2, 0.9};
        unit_f(L0, t->lights[0].dir);
        set_light_common(&t->lights[1], ILLUM_LIGHT_POINT, 30.0);
        t->lights[1].pos[0] = 2.0f, t->lights[1].pos[1] = 1.0f, t->lights[1].pos[2] = 0.0f;
        for (int i = 0; i < LIGHT_BATCH; i++) {
            light_batch *b = &t->b;
            switch (i % 8) {
            case 0: b->nx[i] = -0.0f, b->ny[i] = 0.0f, b->nz[i] = 1.0f; break;
            case 1: b->nx[i] = denormal_or(1, 0), b->ny[i] = denormal_or(i, 0.5f), b->nz[i] = 1e-40f; break;
            case 2: b->nx[i] = 1e-40f, b->ny[i] = -3e-41f, b->nz[i] = 2e-40f; break; /* all subnormal */
            case 3: b->nx[i] = NAN, b->ny[i] = 0.0f, b->nz[i] = 1.0f; break;
            case 4: { /* N ⊥ L exactly-ish, then a hair either side */
                float e = (float)((i / 8) - 3) * 1e-7f;
                b->nx[i] = t->lights[0].dir[2], b->ny[i] = e, b->nz[i] = -t->lights[0].dir[0];
                break;
            }
            case 5: { /* grazing V: N ⊥ (−P) */
                b->nx[i] = 3.0f, b->ny[i] = 0.0f, b->nz[i] = 0.1f; /* P = (0.1, −0.2, −3) */
                break;
            }
            case 6: b->nx[i] = 1e30f, b->ny[i] = -2e30f, b->nz[i] = 3e30f; break; /* huge */
            default:
                b->nx[i] = (float)rnd_in(-1, 1), b->ny[i] = (float)rnd_in(-1, 1), b->nz[i] = -0.5f;
                b->px[i] = denormal_or(i, 0.0f), b->py[i] = -0.0f, b->pz[i] = -1.0f;
                break;
            }
        }
        poison_tail(&t->b, t->n);
        compute_refs(t);

        /* R = V exactly: a mirror arrangement about N = +Z; directional and
         * point light, perspective (V from P) and orthographic. */
        t = hostile_case(s, 2, blinn, ortho);
        set_light_common(&t->lights[0], ILLUM_LIGHT_DIRECTIONAL, 1.0);
        set_light_common(&t->lights[1], ILLUM_LIGHT_POINT, 10.0);
        for (int i = 0; i < LIGHT_BATCH; i++) {
            double a = 0.05 + 1.4 * (i / 8) / 8.0;
            float x = (float)sin(a), z = (float)cos(a);
            light_batch *b = &t->b;
            b->nx[i] = 0.0f, b->ny[i] = 0.0f, b->nz[i] = 1.0f;
            /* V = −P/|P| = (−x, 0, z)/|·|  and  L toward (x, 0, z) */
            b->px[i] = ortho ? 0.0f : x * 4.0f, b->py[i] = 0.0f, b->pz[i] = ortho ? -4.0f : -z * 4.0f;
            if (i == 0) {
                double L[3] = {ortho ? 0.0 : x, 0.0, z};
                unit_f(L, t->lights[0].dir);
                t->lights[1].pos[0] = b->px[0] + (ortho ? 0.0f : x * 2.0f);
                t->lights[1].pos[1] = 0.0f;
                t->lights[1].pos[2] = b->pz[0] + z * 2.0f;
            } else { /* same light, points along the mirror line */
                b->px[i] = b->px[0], b->pz[i] = b->pz[0];
                b->nx[i] = (float)(i % 8) * 1e-4f;
            }
        }
        poison_tail(&t->b, t->n);
        compute_refs(t);

        /* Distances: light at the surface point (d² = 0, d² < 1e-16), just
         * above the threshold and under the 1e-8 clamp, tiny and huge,
         * intensities up to 1e30 (C beyond float: +inf); a spot with the
         * 1e-3 cone clamp and a range window. */
        t = hostile_case(s, 4, blinn, ortho);
        set_light_common(&t->lights[0], ILLUM_LIGHT_POINT, 1.0);
        set_light_common(&t->lights[1], ILLUM_LIGHT_POINT, 1e30);
        set_light_common(&t->lights[2], ILLUM_LIGHT_SPOT, 5.0);
        set_light_common(&t->lights[3], ILLUM_LIGHT_POINT, 1e30);
        t->lights[0].pos[0] = 0.1f, t->lights[0].pos[1] = -0.2f, t->lights[0].pos[2] = -3.0f;
        t->lights[1].pos[0] = 0.1f, t->lights[1].pos[1] = -0.2f;
        t->lights[1].pos[2] = 1e18f;
        t->lights[2].pos[0] = 0.1f, t->lights[2].pos[1] = 1.0f, t->lights[2].pos[2] = -2.0f;
        t->lights[2].dir[0] = 0.0f, t->lights[2].dir[1] = -1.0f, t->lights[2].dir[2] = 0.0f;
        set_spot(&t->lights[2], 0.6, 0.6);
        t->lights[2].inv_range = 0.4f;
        t->lights[3].pos[0] = 0.1f, t->lights[3].pos[1] = -0.2f, t->lights[3].pos[2] = -3.0f;
        t->lights[3].inv_range = 1e-3f;
        for (int i = 0; i < LIGHT_BATCH; i++) {
            static const double off[] = {0.0,  1e-9, 5e-9, 2e-8,  1e-6, 1e-5, 1e-4, 1e-3,
                                         0.01, 0.1,  1.0,  10.0,  1e2,  1e4,  1e8,  1e12};
            float o = (float)off[i % 16];
            light_batch *b = &t->b;
            b->pz[i] = -3.0f - o * (i & 16 ? 1.0f : 0.7f);
            b->px[i] = 0.1f + (i & 32 ? o * 0.7f : 0.0f);
            if (i & 32) b->nx[i] = -0.5f;
        }
        poison_tail(&t->b, t->n);
        compute_refs(t);

        /* C beyond float: eight lights of 1e30 close to the points (the
         * 1e-8 clamp gives I = 1e38 each); by lane the distance grows, so
         * C goes from overflow (+inf required) through ~FLT_MAX to finite. */
        t = hostile_case(s, MAX_LIGHTS, blinn, ortho);
        for (int k = 0; k < MAX_LIGHTS; k++) {
            set_light_common(&t->lights[k], k == 5 ? ILLUM_LIGHT_DIRECTIONAL : ILLUM_LIGHT_POINT, 1.0);
            for (int c = 0; c < 3; c++) t->lights[k].rgb[c] = 1e30f;
            t->lights[k].pos[0] = 0.1f, t->lights[k].pos[1] = -0.2f, t->lights[k].pos[2] = -3.0f;
            t->lights[k].dir[2] = 1.0f;
        }
        for (int i = 0; i < LIGHT_BATCH; i++)
            t->b.pz[i] = -3.0f - (float)(1e-5 * pow(1.12, i));
        poison_tail(&t->b, t->n);
        compute_refs(t);

        /* An overflowing light on zero reflectance channels (issue 12):
         * a point light of 3e38 at distances 1e-4 … 1 from points with
         * k_a = k_d = k_s = (0.8, 0, 0). Red overflows (+inf required)
         * for the near lanes; green and blue are exactly 0 — inf · 0 must
         * not make them NaN (SHADING.md §8). */
        t = hostile_case(s, 2, blinn, ortho);
        set_light_common(&t->lights[0], ILLUM_LIGHT_POINT, 1.0);
        for (int c = 0; c < 3; c++) t->lights[0].rgb[c] = 3e38f;
        t->lights[0].pos[0] = 0.1f, t->lights[0].pos[1] = -0.2f, t->lights[0].pos[2] = -3.0f;
        set_light_common(&t->lights[1], ILLUM_LIGHT_DIRECTIONAL, 1.0);
        t->lights[1].dir[2] = 1.0f;
        for (int i = 0; i < LIGHT_BATCH; i++) {
            t->b.pz[i] = -3.0f - (float)(1e-4 * pow(1.16, i));
            for (int c = 0; c < 3; c++)
                t->b.ka[c][i] = t->b.kd[c][i] = t->b.ks[c][i] = c == 0 ? 0.8f : 0.0f;
        }
        poison_tail(&t->b, t->n);
        compute_refs(t);

        /* Neighbours that differ in everything a group decides on: lit and
         * unlit lanes (N toward and away from the light), −0 reflectances,
         * k_s zero, NaN or not, NaN k_d and shininess, odd normals — for
         * test_lane_local. */
        t = hostile_case(s, 1, blinn, ortho);
        set_light_common(&t->lights[0], ILLUM_LIGHT_DIRECTIONAL, 1.0);
        t->lights[0].dir[2] = 1.0f;
        for (int i = 0; i < LIGHT_BATCH; i++) {
            light_batch *b = &t->b;
            b->nz[i] = (i % 3 == 0) ? -1.0f : 1.0f; /* every third lane unlit */
            if (i % 11 == 4) b->nx[i] = 1e-30f, b->ny[i] = 0.0f, b->nz[i] = 2e-30f; /* odd */
            for (int c = 0; c < 3; c++) {
                b->ka[c][i] = (i % 5 == 1) ? -0.0f : 0.2f;
                b->ks[c][i] = (i % 4 == 0) ? 0.0f : (i % 13 == 7) ? NAN : 0.3f;
                if (i % 17 == 9) b->kd[c][i] = NAN;
            }
            if (i % 19 == 5) b->shininess[i] = NAN;
        }
        poison_tail(&t->b, t->n);
        compute_refs(t);
    }
}

/* ---- Running a row ----------------------------------------------------- */

typedef struct row {
    illum_isa isa;
    illum_precision prec;
    double worst;        /* max |C − C_ref| / bound */
    double worst_plain;  /* the same where X = D = 0: the bare §8 bound */
    size_t compared, cases_run;
    size_t overflowed; /* C_ref beyond float, kernel +inf as required */
    size_t worst_case;
    int worst_lane, worst_ch;
} row;

static void class_coefs(illum_precision p, double *em, double *es) {
    switch (p) {
    case ILLUM_PRECISION_EXACT: *em = 0x1p-20, *es = 0x1p-20; break;
    case ILLUM_PRECISION_FAST: *em = 0x1p-8, *es = 0x1p-14; break;
    default: *em = 0x1p-12, *es = 0x1p-18; break;
    }
}

/* Checks lanes [0, n) of b->out against t->ref; records the worst ratio.
 * Returns the number of failures (and prints the first few). */
static int compare_case(const tcase *t, const light_batch *b, int n, illum_precision p, row *r,
                        size_t idx, const char *label) {
    double em, es;
    class_coefs(p, &em, &es);
    int fails = 0;
    for (int i = 0; i < n; i++)
        for (int ch = 0; ch < 3; ch++) {
            const lane_ref *ref = &t->ref[i];
            double cref = ref->c[ch];
            if (!isfinite(cref)) continue;
            double out = b->out[ch][i];
            double tol = em * ((double)ref->m[ch] + ref->x[ch]) + es * ref->ns[ch] + ref->d[ch];
            if (isnan(tol)) continue; /* a NaN input that C_ref did not use: no bound */
            bool ok;
            double ratio = 0.0;
            if (cref > FLT_MAX || cref < -FLT_MAX) {
                ok = isinf(out) && (out > 0) == (cref > 0);
                r->overflowed += ok;
            } else if (isinf(out) && fabs(cref) + tol > FLT_MAX && (out > 0) == (cref > 0)) {
                ok = true;
            } else {
                double err = fabs(out - cref);
                ok = err <= tol; /* false for NaN */
                ratio = tol > 0.0 ? err / tol : (err > 0.0 ? INFINITY : 0.0);
                if (!isfinite(out)) ratio = INFINITY;
            }
            r->compared++;
            if (ref->x[ch] == 0.0f && ref->d[ch] == 0.0f && ratio > r->worst_plain)
                r->worst_plain = ratio;
            if (ratio > r->worst || !ok) {
                if (ratio > r->worst) r->worst = ratio;
                r->worst_case = idx, r->worst_lane = i, r->worst_ch = ch;
            }
            if (!ok && fails++ < 3)
                print_message("%s %s/%d case %zu%s lane %d ch %d: got %.9g want %.9g (tol %.3g; "
                              "M %.3g nS %.3g X %.3g D %.3g) lights %d %s %s n %g\n",
                              label, illum_isa_name(r->isa), (int)p, idx,
                              t->hostile ? " (hostile)" : "", i, ch, out, cref, tol,
                              (double)ref->m[ch], (double)ref->ns[ch], (double)ref->x[ch],
                              (double)ref->d[ch], t->env.count, t->env.blinn ? "blinn" : "phong",
                              t->env.ortho ? "ortho" : "persp", (double)t->b.shininess[i]);
        }
    return fails;
}

static const char *prec_name(illum_precision p) {
    return p == ILLUM_PRECISION_EXACT ? "exact" : p == ILLUM_PRECISION_FAST ? "fast" : "half";
}

static int run_row(row *r, size_t max_points) {
    int fails = 0;
    light_batch *out = aligned_alloc(ILLUM_ALIGN, sizeof *out);
    assert_non_null(out);
    size_t points = 0;
    for (size_t c = 0; c < g_suite.count; c++) {
        tcase *t = &g_suite.cases[c];
        if (!t->hostile && points >= max_points) continue;
        points += (size_t)t->n;
        light_kernel k;
        light_kernel_select(r->isa, r->prec, &t->env, &k);
        assert_int_equal(k.isa, r->isa);
        memcpy(out, &t->b, sizeof *out);
        k.fn(&t->env, out, t->n);
        /* inputs untouched */
        assert_memory_equal(out, &t->b, offsetof(light_batch, out));
        fails += compare_case(t, out, t->n, r->prec, r, c, k.variant);
        r->cases_run++;
    }
    /* Batch lengths 1 … 2·lanes+1 (and a full batch): the first n lanes of
     * a case, the rest poisoned. */
    int lanes = r->isa == ILLUM_ISA_AVX512 ? 16 : r->isa == ILLUM_ISA_AVX2 ? 8
              : r->isa == ILLUM_ISA_SCALAR ? 1 : 4;
    int lens[2 * 16 + 2], nlens = 0;
    for (int len = 1; len <= 2 * lanes + 1; len++) lens[nlens++] = len;
    lens[nlens++] = LIGHT_BATCH;
    for (int li = 0; li < nlens; li++) {
        int len = lens[li];
        for (size_t c = 0; c < g_suite.count && c < 64; c++) {
            size_t idx = (c * 37) % g_suite.count;
            tcase *t = &g_suite.cases[idx];
            if (t->n < len) continue;
            memcpy(out, &t->b, sizeof *out);
            poison_tail(out, len);
            light_kernel k;
            light_kernel_select(r->isa, r->prec, &t->env, &k);
            k.fn(&t->env, out, len);
            fails += compare_case(t, out, len, r->prec, r, idx, "len");
        }
    }
    free(out);
    return fails;
}

static void test_row(void **state) {
    row *r = *state;
    if (!light_isa_supported(r->isa)) {
        print_message("%s: not on this CPU, skipped\n", illum_isa_name(r->isa));
        skip();
    }
    int fails = run_row(r, g_suite.points);
    print_message("%-7s %-5s worst |C-C_ref|/bound = %.4f (bare §8 bound: %.4f) over %zu "
                  "channel values, %zu of them +inf (case %zu lane %d ch %d)\n",
                  illum_isa_name(r->isa), prec_name(r->prec), r->worst, r->worst_plain, r->compared,
                  r->overflowed,
                  r->worst_case, r->worst_lane, r->worst_ch);
    assert_int_equal(fails, 0);
}

/* ---- One image per class and FMA family (SHADING.md §8, Determinism) ---
 *
 * The ISAs whose vf_fmadd is fused (AVX2, AVX-512, NEON) give the same
 * bits as each other, and those without FMA (scalar, SSE2) the same bits
 * as each other, for every case of the suite and every class: the body is
 * one sequence of IEEE operations per lane, whatever the lane count. Each
 * available ISA is compared with the first available one of its family;
 * the comparison covers every lane's three channels, NaN bits included. */
static void test_same_bits(void **state) {
    (void)state;
    static const illum_isa order[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                      ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
    static const illum_precision precs[] = {ILLUM_PRECISION_EXACT, ILLUM_PRECISION_HALF,
                                            ILLUM_PRECISION_FAST};
    light_batch *first = aligned_alloc(ILLUM_ALIGN, sizeof *first);
    light_batch *out = aligned_alloc(ILLUM_ALIGN, sizeof *out);
    assert_non_null(first);
    assert_non_null(out);
    int pairs = 0;
    for (int fused = 0; fused < 2; fused++)
        for (size_t pi = 0; pi < 3; pi++) {
            illum_isa base = ILLUM_ISA_DEFAULT;
            for (size_t ii = 0; ii < sizeof order / sizeof order[0]; ii++) {
                illum_isa isa = order[ii];
                if (!light_isa_supported(isa) || light_isa_fused(isa) != (bool)fused) continue;
                if (base == ILLUM_ISA_DEFAULT) {
                    base = isa;
                    continue;
                }
                for (size_t c = 0; c < g_suite.count; c++) {
                    tcase *t = &g_suite.cases[c];
                    light_kernel kb, ki;
                    light_kernel_select(base, precs[pi], &t->env, &kb);
                    light_kernel_select(isa, precs[pi], &t->env, &ki);
                    memcpy(first, &t->b, sizeof *first);
                    memcpy(out, &t->b, sizeof *out);
                    kb.fn(&t->env, first, t->n);
                    ki.fn(&t->env, out, t->n);
                    for (int ch = 0; ch < 3; ch++)
                        if (memcmp(first->out[ch], out->out[ch], (size_t)t->n * sizeof(float)) != 0) {
                            int i = 0;
                            while (memcmp(&first->out[ch][i], &out->out[ch][i], sizeof(float)) == 0) i++;
                            fail_msg("%s and %s differ: case %zu%s lane %d channel %d: %a against %a",
                                     kb.variant, ki.variant, c, t->hostile ? " (hostile)" : "", i,
                                     ch, (double)first->out[ch][i], (double)out->out[ch][i]);
                        }
                }
                print_message("%s %s = %s %s, bit for bit, over %zu cases\n", illum_isa_name(isa),
                              prec_name(precs[pi]), illum_isa_name(base), prec_name(precs[pi]),
                              g_suite.count);
                pairs++;
            }
        }
    free(first);
    free(out);
    if (pairs == 0) {
        print_message("one ISA of each family on this CPU: nothing to compare\n");
        skip();
    }
}

/* A lane's bits depend on its own inputs alone (light_kernel.h,
 * Determinism): every lane of the hostile cases (where neighbours differ
 * most: lit and unlit, odd normals, zero and NaN k_s, −0 reflectances)
 * computed on its own — a batch of n copies of it, n = 1 and 5 — against
 * the same lane in its batch, bit for bit, on every ISA and class. Group
 * early-outs, the normal rescaling and the per-batch specular test must
 * not leak from one lane to another. */
static void test_lane_local(void **state) {
    (void)state;
    static const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                     ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
    static const illum_precision precs[] = {ILLUM_PRECISION_EXACT, ILLUM_PRECISION_HALF,
                                            ILLUM_PRECISION_FAST};
    light_batch *whole = aligned_alloc(ILLUM_ALIGN, sizeof *whole);
    light_batch *alone = aligned_alloc(ILLUM_ALIGN, sizeof *alone);
    assert_non_null(whole);
    assert_non_null(alone);
    size_t lanes = 0;
    for (size_t ii = 0; ii < sizeof isas / sizeof isas[0]; ii++) {
        if (!light_isa_supported(isas[ii])) continue;
        for (size_t pi = 0; pi < 3; pi++)
            for (size_t c = 0; c < g_suite.count; c++) {
                tcase *t = &g_suite.cases[c];
                if (!t->hostile) continue;
                light_kernel k;
                light_kernel_select(isas[ii], precs[pi], &t->env, &k);
                memcpy(whole, &t->b, sizeof *whole);
                k.fn(&t->env, whole, t->n);
                for (int i = 0; i < t->n; i++)
                    for (int reps = 1; reps <= 5; reps += 4) {
                        float *planes[] = {alone->nx, alone->ny, alone->nz, alone->px,
                                           alone->py, alone->pz, alone->ka[0], alone->ka[1],
                                           alone->ka[2], alone->kd[0], alone->kd[1], alone->kd[2],
                                           alone->ks[0], alone->ks[1], alone->ks[2],
                                           alone->shininess};
                        const float *from[] = {t->b.nx, t->b.ny, t->b.nz, t->b.px, t->b.py,
                                               t->b.pz, t->b.ka[0], t->b.ka[1], t->b.ka[2],
                                               t->b.kd[0], t->b.kd[1], t->b.kd[2], t->b.ks[0],
                                               t->b.ks[1], t->b.ks[2], t->b.shininess};
                        for (size_t q = 0; q < sizeof planes / sizeof planes[0]; q++)
                            for (int j = 0; j < LIGHT_BATCH; j++) planes[q][j] = from[q][i];
                        k.fn(&t->env, alone, reps);
                        for (int ch = 0; ch < 3; ch++)
                            if (memcmp(&alone->out[ch][0], &whole->out[ch][i], sizeof(float)))
                                fail_msg("%s: case %zu lane %d ch %d: %a alone (%d copies), %a "
                                         "among the batch",
                                         k.variant, c, i, ch, (double)alone->out[ch][0], reps,
                                         (double)whole->out[ch][i]);
                        lanes++;
                    }
            }
    }
    print_message("%zu lanes alone = among their batch, bit for bit\n", lanes);
    free(whole);
    free(alone);
}

/* ---- Dispatch and error paths ------------------------------------------ */

static light_src dir_light(float x, float y, float z, float rgb) {
    light_src l;
    memset(&l, 0, sizeof l);
    l.type = ILLUM_LIGHT_DIRECTIONAL;
    double d[3] = {x, y, z};
    unit_f(d, l.dir);
    l.rgb[0] = l.rgb[1] = l.rgb[2] = rgb;
    return l;
}

static void test_isa_names(void **state) {
    (void)state;
    assert_string_equal(illum_isa_name(ILLUM_ISA_DEFAULT), "default");
    assert_string_equal(illum_isa_name(ILLUM_ISA_SCALAR), "scalar");
    assert_string_equal(illum_isa_name(ILLUM_ISA_AVX512), "avx512");
    assert_string_equal(illum_isa_name(ILLUM_ISA_NEON), "neon");
    assert_string_equal(illum_isa_name(ILLUM_ISA_COUNT), "unknown");
    assert_string_equal(illum_isa_name((illum_isa)-1), "unknown");
    assert_true(light_isa_supported(ILLUM_ISA_SCALAR));
    assert_false(light_isa_supported(ILLUM_ISA_DEFAULT));
    assert_false(light_isa_supported(ILLUM_ISA_COUNT));
    assert_true(light_isa_supported(light_isa_detect()));
#if defined(__x86_64__)
    assert_true(light_isa_supported(ILLUM_ISA_SSE2));
    assert_false(light_isa_supported(ILLUM_ISA_NEON));
#elif defined(__aarch64__)
    assert_int_equal(light_isa_detect(), ILLUM_ISA_NEON);
    assert_false(light_isa_supported(ILLUM_ISA_AVX2));
#endif
}

static void test_select(void **state) {
    (void)state;
    light_src lights[3] = {dir_light(0, 0, 1, 1.0f), dir_light(1, 1, 1, 0.5f)};
    light_env env = {.count = 2, .lights = lights, .ambient = {0.1f, 0.1f, 0.1f}};
    light_kernel k;
    illum_isa best = light_isa_detect();

    unsetenv("ILLUM_ISA");
    light_kernel_select(ILLUM_ISA_DEFAULT, ILLUM_PRECISION_DEFAULT, &env, &k);
    assert_int_equal(k.isa, best);
    assert_int_equal(k.precision, ILLUM_PRECISION_HALF);
    assert_non_null(k.fn);
    assert_non_null(strstr(k.variant, illum_isa_name(best)));
    assert_non_null(strstr(k.variant, "2dir+0point+0spot"));
    if (best != ILLUM_ISA_SCALAR) assert_non_null(strstr(k.variant, "dir-path"));

    /* out of range: the defaults */
    light_kernel_select((illum_isa)99, (illum_precision)99, &env, &k);
    assert_int_equal(k.isa, best);
    assert_int_equal(k.precision, ILLUM_PRECISION_HALF);
    light_kernel_select((illum_isa)-3, ILLUM_PRECISION_FAST, &env, &k);
    assert_int_equal(k.isa, best);
    assert_int_equal(k.precision, ILLUM_PRECISION_FAST);

    /* scalar always available; a request beyond the CPU gets the best */
    light_kernel_select(ILLUM_ISA_SCALAR, ILLUM_PRECISION_EXACT, &env, &k);
    assert_int_equal(k.isa, ILLUM_ISA_SCALAR);
    assert_non_null(strstr(k.variant, "scalar/exact/"));
    for (int i = ILLUM_ISA_SCALAR; i < ILLUM_ISA_COUNT; i++) {
        light_kernel_select((illum_isa)i, ILLUM_PRECISION_HALF, &env, &k);
        assert_true(light_isa_supported(k.isa));
        if (light_isa_supported((illum_isa)i)) assert_int_equal(k.isa, i);
    }

    /* ILLUM_ISA: read only for DEFAULT; unknown names ignored */
    setenv("ILLUM_ISA", "scalar", 1);
    light_kernel_select(ILLUM_ISA_DEFAULT, ILLUM_PRECISION_HALF, &env, &k);
    assert_int_equal(k.isa, ILLUM_ISA_SCALAR);
    light_kernel_select(best, ILLUM_PRECISION_HALF, &env, &k);
    assert_int_equal(k.isa, best);
#if defined(__x86_64__)
    setenv("ILLUM_ISA", "sse2", 1);
    light_kernel_select(ILLUM_ISA_DEFAULT, ILLUM_PRECISION_HALF, &env, &k);
    assert_int_equal(k.isa, ILLUM_ISA_SSE2);
    setenv("ILLUM_ISA", "neon", 1); /* the other family: the best */
    light_kernel_select(ILLUM_ISA_DEFAULT, ILLUM_PRECISION_HALF, &env, &k);
    assert_int_equal(k.isa, best);
#endif
    setenv("ILLUM_ISA", "avx9000", 1);
    light_kernel_select(ILLUM_ISA_DEFAULT, ILLUM_PRECISION_HALF, &env, &k);
    assert_int_equal(k.isa, best);
    unsetenv("ILLUM_ISA");

    /* variants follow env, for the best ISA and for scalar */
    const illum_isa vis[2] = {best, ILLUM_ISA_SCALAR};
    for (int v = 0; v < 2; v++) {
        illum_isa isa = vis[v];
        env.count = 2;
        env.blinn = false;
        env.ambient[0] = env.ambient[1] = env.ambient[2] = 0.1f;
        light_kernel_select(isa, ILLUM_PRECISION_HALF, &env, &k);
        assert_non_null(strstr(k.variant, "dir-path"));
        light_batch_fn dir_fn = k.fn;
        lights[2] = lights[0];
        lights[2].type = ILLUM_LIGHT_SPOT;
        env.count = 3;
        light_kernel_select(isa, ILLUM_PRECISION_HALF, &env, &k);
        assert_non_null(strstr(k.variant, "any-path"));
        assert_ptr_not_equal(k.fn, dir_fn);
        lights[2].type = ILLUM_LIGHT_POINT;
        light_kernel_select(isa, ILLUM_PRECISION_HALF, &env, &k);
        assert_non_null(strstr(k.variant, "point-path"));
        env.ambient[0] = env.ambient[1] = env.ambient[2] = 0.0f;
        env.blinn = true;
        light_kernel_select(isa, ILLUM_PRECISION_HALF, &env, &k);
        assert_non_null(strstr(k.variant, "blinn"));
        assert_non_null(strstr(k.variant, "no-ambient"));
        light_batch_fn a = k.fn;
        light_kernel_select(isa, ILLUM_PRECISION_EXACT, &env, &k);
        assert_ptr_not_equal(k.fn, a);
    }
}

/* ---- Hand-computed cases (scalar kernel, then every SIMD kernel) ------- */

typedef struct hand {
    const char *what;
    light_src light;
    bool blinn, ortho;
    float n[3], p[3], kd, ks, shin;
    double want, rel; /* expected C (every channel), relative tolerance */
} hand;

static void run_hand(illum_isa isa, const hand *h) {
    light_env env = {.count = 1, .lights = &h->light, .blinn = h->blinn, .ortho = h->ortho};
    light_batch *b = aligned_alloc(ILLUM_ALIGN, sizeof *b);
    assert_non_null(b);
    memset(b, 0, sizeof *b);
    for (int i = 0; i < LIGHT_BATCH; i++) {
        b->nx[i] = h->n[0], b->ny[i] = h->n[1], b->nz[i] = h->n[2];
        b->px[i] = h->p[0], b->py[i] = h->p[1], b->pz[i] = h->p[2];
        for (int c = 0; c < 3; c++) b->kd[c][i] = h->kd, b->ks[c][i] = h->ks;
        b->shininess[i] = h->shin;
    }
    light_kernel k;
    light_kernel_select(isa, ILLUM_PRECISION_EXACT, &env, &k);
    k.fn(&env, b, LIGHT_BATCH);
    for (int i = 0; i < LIGHT_BATCH; i++)
        for (int c = 0; c < 3; c++) {
            double got = b->out[c][i];
            if (!(fabs(got - h->want) <= h->rel * fabs(h->want) + 1e-30))
                fail_msg("%s (%s): got %.9g, want %.9g", h->what, k.variant, got, h->want);
        }
    free(b);
}

static light_src point_light(float x, float y, float z, float rgb, float range) {
    light_src l;
    memset(&l, 0, sizeof l);
    l.type = ILLUM_LIGHT_POINT;
    l.pos[0] = x, l.pos[1] = y, l.pos[2] = z;
    l.rgb[0] = l.rgb[1] = l.rgb[2] = rgb;
    l.inv_range = range > 0 ? 1.0f / range : 0.0f;
    return l;
}

static void test_hand(void **state) {
    (void)state;
    const double s3 = sqrt(3.0) / 2.0;
    /* spot: light 2 above P, axis straight down; P moved sideways by x so
     * that cos θ = 2/√(4 + x²) sits half-way between cos 30° and cos 10° */
    double ci = cos(10.0 * ILLUM_PI / 180.0), co = cos(30.0 * ILLUM_PI / 180.0);
    double cmid = 0.5 * (ci + co), xoff = 2.0 * sqrt(1.0 / (cmid * cmid) - 1.0);
    light_src spot = point_light((float)xoff, 0.0f, 2.0f, 8.0f, 0.0f);
    spot.type = ILLUM_LIGHT_SPOT;
    spot.dir[2] = -1.0f;
    spot.cos_outer = (float)co;
    spot.inv_cone = (float)(1.0 / (ci - co));
    double d2s = 4.0 + xoff * xoff, ndl_s = 2.0 / sqrt(d2s);
    double tt = (2.0 / sqrt(d2s) - (double)spot.cos_outer) * (double)spot.inv_cone;

    const hand cases[] = {
        {"N·L = 0.5 gives k_d·I/2", dir_light((float)s3, 0, 0.5f, 3.0f), false, true,
         {0, 0, 1}, {0, 0, -1}, 0.6f, 0.0f, 10.0f, 0.6 * 3.0 / 2.0, 1e-6},
        {"N·L = 0.5, unnormalised N", dir_light((float)s3, 0, 0.5f, 3.0f), false, true,
         {0, 0, 250}, {0, 0, -1}, 0.6f, 0.0f, 10.0f, 0.9, 1e-6},
        /* R = 2(0.8)(0,0,1) − (0.6,0,0.8) = (−0.6,0,0.8) = V for P = 5(0.6,0,−0.8) */
        {"Phong peak at R = V", dir_light(0.6f, 0, 0.8f, 2.0f), false, false,
         {0, 0, 1}, {3.0f, 0, -4.0f}, 0.5f, 0.25f, 64.0f, 2.0 * (0.5 * 0.8 + 0.25), 2e-5},
        {"Phong peak at R = V, n = 0", dir_light(0.6f, 0, 0.8f, 2.0f), false, false,
         {0, 0, 1}, {3.0f, 0, -4.0f}, 0.5f, 0.25f, 0.0f, 2.0 * (0.5 * 0.8 + 0.25), 1e-6},
        /* L = V = +Z (ortho): H = V, N·H = N·V = 0.8, S = 0.8³ */
        {"Blinn H when L = V", dir_light(0, 0, 1, 1.0f), true, true,
         {0.6f, 0, 0.8f}, {0, 0, -2}, 0.5f, 0.5f, 3.0f, 0.5 * 0.8 + 0.5 * 0.512, 1e-5},
        /* N·L = −0.8 with R·V = 1 were the cut missing: C = 0 */
        {"S = 0 when N·L < 0", dir_light(0.6f, 0, -0.8f, 1.0f), false, false,
         {0, 0, 1}, {0.6f, 0, 0.8f}, 0.5f, 1.0f, 1.0f, 0.0, 0.0},
        {"S = 0 when N·L = 0", dir_light(1, 0, 0, 1.0f), false, false,
         {0, 0, 1}, {1.0f, 0, 0}, 0.5f, 1.0f, 1.0f, 0.0, 0.0},
        {"S = 0 when N·L = 0 (Blinn)", dir_light(1, 0, 0, 1.0f), true, false,
         {0, 0, 1}, {1.0f, 0, -1.0f}, 0.5f, 1.0f, 1.0f, 0.0, 0.0},
        /* point light 2 above: 8/d² = 2 */
        {"1/d²", point_light(0, 0, 2.0f, 8.0f, 0.0f), false, true,
         {0, 0, 1}, {0, 0, 0}, 1.0f, 0.0f, 1.0f, 2.0, 1e-6},
        {"range window 1 − (d/range)⁴", point_light(0, 0, 2.0f, 8.0f, 4.0f), false, true,
         {0, 0, 1}, {0, 0, 0}, 1.0f, 0.0f, 1.0f, 2.0 * 15.0 / 16.0, 1e-6},
        {"beyond the range", point_light(0, 0, 5.0f, 8.0f, 4.0f), false, true,
         {0, 0, 1}, {0, 0, 0}, 1.0f, 0.0f, 1.0f, 0.0, 0.0},
        {"1/max(d², 1e-8)", point_light(0, 0, 1e-5f, 1.0f, 0.0f), false, true,
         {0, 0, 1}, {0, 0, 0}, 1.0f, 0.0f, 1.0f, 1e8, 1e-6},
        {"d² < 1e-16 contributes nothing", point_light(0, 0, 5e-9f, 1.0f, 0.0f), false, true,
         {0, 0, 1}, {0, 0, 0}, 1.0f, 0.0f, 1.0f, 0.0, 0.0},
        {"spot cone t = ½ gives ¼", spot, false, true,
         {0, 0, 1}, {0, 0, 0}, 1.0f, 0.0f, 1.0f, 8.0 / d2s * tt * tt * ndl_s, 1e-4},
    };
    assert_true(fabs(tt - 0.5) < 1e-5); /* the arrangement is what it claims */
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        run_hand(ILLUM_ISA_SCALAR, &cases[i]);
        for (int isa = ILLUM_ISA_SSE2; isa < ILLUM_ISA_COUNT; isa++)
            if (light_isa_supported((illum_isa)isa)) run_hand((illum_isa)isa, &cases[i]);
    }
}

/* ---- pow on its own ---------------------------------------------------- */

/* With N = +Z, orthographic V = +Z, one directional light of intensity 1
 * whose (deliberately not unit) L is (0, 0, x), k_d = 0, k_s = 1, no
 * ambient: N·L = x, R·V = 2x − x = x exactly, so the kernel's output is its
 * pow(x, n) alone. Exact: in ulps of the float result (light_kernel.h
 * derives ≤ 2 ulp, asserted); half and fast: the absolute error against
 * the (*) bound of light_kernel.h, 2⁻¹⁵·⁶ and 2⁻¹²·⁵ (asserted at 2⁻¹⁵ and
 * 2⁻¹²). Results below 2⁻¹²⁵ may be flushed to 0. */
static double ulp_of(double v) {
    int e;
    frexp(v, &e); /* v = f·2^e, f ∈ [½, 1) */
    return ldexp(1.0, (e - 24 < -149 ? -149 : e - 24));
}

static void test_pow(void **state) {
    (void)state;
    light_batch *b = aligned_alloc(ILLUM_ALIGN, sizeof *b);
    assert_non_null(b);
    memset(b, 0, sizeof *b);
    float nval[LIGHT_BATCH];
    static const float fixed_n[] = {0.0f, 1.0f, 2.0f, 0.5f, 0.25f, 3.7f, 16384.0f, 100.0f,
                                    1000.0f, 7.0f, 64.0f, 4096.0f, 0.01f, 1.5f, 12.25f, 333.3f};
    uint64_t saved = rng_state;
    rng_state = 777;
    for (int i = 0; i < LIGHT_BATCH; i++)
        nval[i] = i < 16 ? fixed_n[i] : (float)rnd_log(0.01, 16384.0);
    int nx = 0;
    static float xs[4000];
    for (int j = 1; j <= 24; j++) xs[nx++] = 1.0f - ldexpf(1.0f, -j);
    for (int j = 1; j <= 149; j++) xs[nx++] = ldexpf(1.0f, -j);
    xs[nx++] = 1.0f, xs[nx++] = 1.0f + 0x1p-23f, xs[nx++] = 1.0f + 0x1p-21f;
    while (nx < 4000) {
        double r = rnd();
        xs[nx++] = r < 0.5 ? (float)rnd() : r < 0.8 ? (float)(1.0 - rnd_log(1e-7, 0.5))
                                          : (float)rnd_log(1e-45, 1.0);
    }
    rng_state = saved;
    for (int i = 0; i < LIGHT_BATCH; i++) {
        b->nz[i] = 1.0f;
        b->pz[i] = -1.0f;
        b->ks[0][i] = b->ks[1][i] = b->ks[2][i] = 1.0f;
        b->shininess[i] = nval[i];
    }
    light_src l = dir_light(0, 0, 1, 1.0f);
    light_env env = {.count = 1, .lights = &l, .ortho = true};
    static const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                     ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
    static const illum_precision precs[] = {ILLUM_PRECISION_EXACT, ILLUM_PRECISION_HALF,
                                            ILLUM_PRECISION_FAST};
    static const double abs_bound[] = {0.0, 0x1p-15, 0x1p-12};
    for (size_t ii = 0; ii < sizeof isas / sizeof isas[0]; ii++) {
        if (!light_isa_supported(isas[ii])) continue;
        for (size_t pi = 0; pi < 3; pi++) {
            light_kernel k;
            light_kernel_select(isas[ii], precs[pi], &env, &k);
            double worst_ulp = 0, worst_abs = 0, wx = 0, wn = 0;
            for (int xi = 0; xi < nx; xi++) {
                l.dir[2] = xs[xi];
                k.fn(&env, b, LIGHT_BATCH);
                for (int i = 0; i < LIGHT_BATCH; i++) {
                    double want = pow((double)xs[xi], (double)nval[i]);
                    double got = b->out[0][i];
                    if (want < 0x1p-124 && got == 0.0) continue; /* flushed */
                    double ulps = fabs(got - want) / ulp_of(want);
                    if (!(ulps <= worst_ulp)) worst_ulp = ulps, wx = xs[xi], wn = nval[i];
                    if (fabs(got - want) > worst_abs) worst_abs = fabs(got - want);
                }
            }
            print_message("pow %-7s %-5s max %.2f ulp (x = %.9g, n = %.9g), max abs error 2^%.1f\n",
                          illum_isa_name(isas[ii]), prec_name(precs[pi]), worst_ulp, wx, wn,
                          log2(worst_abs > 0 ? worst_abs : 0x1p-200));
            if (precs[pi] == ILLUM_PRECISION_EXACT) assert_true(worst_ulp <= 2.0);
            else assert_true(worst_abs <= abs_bound[pi]);
        }
    }
    free(b);
}

/* ---- Suite set-up ------------------------------------------------------ */

static int setup_suite(void **state) {
    (void)state;
    bool quick = UNDER_SANITIZER || getenv("ILLUM_TEST_QUICK");
    size_t target = quick ? N_QUICK : N_FULL;
    rng_state = 20261213;
    hostile_cases(&g_suite);
    size_t points = 0;
    for (size_t c = 0; c < g_suite.count; c++) points += (size_t)g_suite.cases[c].n;
    while (points < target) {
        random_case(&g_suite);
        points += (size_t)g_suite.cases[g_suite.count - 1].n;
    }
    g_suite.points = points;
    print_message("%zu cases, %zu points (%s)\n", g_suite.count, points, quick ? "quick" : "full");
    return 0;
}

static int teardown_suite(void **state) {
    (void)state;
    free(g_suite.cases);
    g_suite.cases = NULL;
    return 0;
}

int main(void) {
    static const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                     ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
    static const illum_precision precs[] = {ILLUM_PRECISION_EXACT, ILLUM_PRECISION_HALF,
                                            ILLUM_PRECISION_FAST};
    static row rows[5 * 3];
    static char names[5 * 3][32];
    struct CMUnitTest tests[6 + 5 * 3];
    int nt = 0;
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_isa_names);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_select);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_hand);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_pow);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_same_bits);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_lane_local);
    int nr = 0;
    for (size_t i = 0; i < 5; i++)
        for (size_t j = 0; j < 3; j++) {
            rows[nr] = (row){.isa = isas[i], .prec = precs[j]};
            snprintf(names[nr], sizeof names[nr], "reference/%s/%s", illum_isa_name(isas[i]),
                     prec_name(precs[j]));
            tests[nt++] = (struct CMUnitTest){names[nr], test_row, NULL, NULL, &rows[nr]};
            nr++;
        }
    return _cmocka_run_group_tests("test_light", tests, (size_t)nt, setup_suite, teardown_suite);
}
