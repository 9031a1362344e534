/*
 * light_ref — the double-precision reference of the lighting model: the
 * formula of SHADING.md §1 and §3 with N, L, V and H normalised in double
 * and exact pow. It defines C_ref of the accuracy classes (§8) and shades
 * the --reference render path.
 */
#include "light.h"

#include <math.h>

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double clampd(double x, double lo, double hi) {
    return x < lo ? lo : (x > hi ? hi : x);
}

/* As incoming() of light_scalar.c, in double. */
static bool incoming(const light_src_d *l, const double p[3], double L[3], double I[3]) {
    if (l->type == ILLUM_LIGHT_DIRECTIONAL) {
        for (int c = 0; c < 3; c++) {
            L[c] = l->dir[c];
            I[c] = l->rgb[c];
        }
        return true;
    }
    double D[3] = {l->pos[0] - p[0], l->pos[1] - p[1], l->pos[2] - p[2]};
    double d2 = dot3(D, D);
    if (!(d2 >= 1e-16)) return false;
    double d = sqrt(d2);
    for (int c = 0; c < 3; c++) L[c] = D[c] / d;
    double att = 1.0 / fmax(d2, 1e-8);
    if (l->inv_range > 0.0) {
        double q = d * l->inv_range;
        att *= clampd(1.0 - q * q * q * q, 0.0, 1.0);
    }
    if (l->type == ILLUM_LIGHT_SPOT) {
        double t = clampd((-dot3(L, l->dir) - l->cos_outer) * l->inv_cone, 0.0, 1.0);
        att *= t * t;
    }
    for (int c = 0; c < 3; c++) I[c] = l->rgb[c] * att;
    return true;
}

static void unit_v(const light_env *env, const double p[3], double V[3]) {
    V[0] = 0.0, V[1] = 0.0, V[2] = 1.0;
    if (!env->ortho) {
        double len = sqrt(dot3(p, p));
        for (int c = 0; c < 3; c++) V[c] = -p[c] / len;
    }
}

void light_ref(const light_env *env, const light_point_d *pt, double out[3]) {
    double len = sqrt(dot3(pt->n, pt->n));
    double N[3] = {pt->n[0] / len, pt->n[1] / len, pt->n[2] / len};
    double V[3];
    unit_v(env, pt->p, V);
    double shin = clampd(pt->shininess, 0.0, LIGHT_MAX_SHININESS);
    for (int c = 0; c < 3; c++) out[c] = pt->ka[c] * env->ambient_d[c];
    for (int k = 0; k < env->count; k++) {
        double L[3], I[3];
        if (!incoming(&env->lights_d[k], pt->p, L, I)) continue;
        double ndl = dot3(N, L);
        if (!(ndl > 0.0)) continue;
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
        for (int c = 0; c < 3; c++) out[c] += I[c] * (pt->kd[c] * ndl + pt->ks[c] * S);
    }
}

void light_ref_bounds(const light_env *env, const light_point_d *pt, double m[3],
                      double sigma_s[3], double *n) {
    *n = clampd(pt->shininess, 0.0, LIGHT_MAX_SHININESS);
    for (int c = 0; c < 3; c++) {
        m[c] = fabs(pt->ka[c] * env->ambient_d[c]);
        sigma_s[c] = 0.0;
    }
    for (int k = 0; k < env->count; k++) {
        double L[3], I[3];
        if (!incoming(&env->lights_d[k], pt->p, L, I)) continue;
        for (int c = 0; c < 3; c++) {
            m[c] += fabs(I[c]) * (fabs(pt->kd[c]) + fabs(pt->ks[c]));
            sigma_s[c] += fabs(I[c] * pt->ks[c]);
        }
    }
}

void light_point_from_batch(const light_batch *b, int i, light_point_d *pt) {
    pt->n[0] = b->nx[i], pt->n[1] = b->ny[i], pt->n[2] = b->nz[i];
    pt->p[0] = b->px[i], pt->p[1] = b->py[i], pt->p[2] = b->pz[i];
    for (int c = 0; c < 3; c++) {
        pt->ka[c] = b->ka[c][i];
        pt->kd[c] = b->kd[c][i];
        pt->ks[c] = b->ks[c][i];
    }
    pt->shininess = b->shininess[i];
}
