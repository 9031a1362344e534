/*
 * light_scalar — the lighting kernel in plain C, float32, one point at a
 * time. It is the readable statement of SHADING.md §1 and §3 that the SIMD
 * kernels (light_kernel.h) implement lane-wise, and the fallback on any CPU.
 *
 * In: light_env, light_batch (view space). Out: batch->out, unclamped.
 */
#include "light.h"

#include <float.h>
#include <math.h>

static float dot3(const float a[3], const float b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Unit direction to the light and its incoming intensity (colour ×
 * intensity × attenuation) at p; false when the light contributes nothing
 * there (d² < 1e-16). */
static bool incoming(const light_src *l, const float p[3], float L[3], float I[3]) {
    if (l->type == ILLUM_LIGHT_DIRECTIONAL) {
        for (int c = 0; c < 3; c++) {
            L[c] = l->dir[c];
            I[c] = l->rgb[c];
        }
        return true;
    }
    float D[3] = {l->pos[0] - p[0], l->pos[1] - p[1], l->pos[2] - p[2]};
    float d2 = dot3(D, D);
    if (!(d2 >= 1e-16f)) return false;
    float d = sqrtf(d2);
    for (int c = 0; c < 3; c++) L[c] = D[c] / d;
    float att = 1.0f / fmaxf(d2, 1e-8f);
    if (l->inv_range > 0.0f) {
        float q = d * l->inv_range;
        float q2 = q * q;
        att *= clampf(1.0f - q2 * q2, 0.0f, 1.0f);
    }
    if (l->type == ILLUM_LIGHT_SPOT) {
        float cos_theta = -dot3(L, l->dir);
        float t = clampf((cos_theta - l->cos_outer) * l->inv_cone, 0.0f, 1.0f);
        att *= t * t;
    }
    for (int c = 0; c < 3; c++) I[c] = l->rgb[c] * att;
    return true;
}

void light_batch_scalar(const light_env *env, light_batch *b, int n) {
    for (int i = 0; i < n; i++) {
        float N[3] = {b->nx[i], b->ny[i], b->nz[i]};
        float nn = dot3(N, N);
        if (nn < 0x1p-100f || nn > 0x1p100f) {
            /* N·N under- or overflows float (subnormal or huge components):
             * scale by a power of two first, which changes no digit of N. */
            float big = fmaxf(fabsf(N[0]), fmaxf(fabsf(N[1]), fabsf(N[2])));
            if (big > 0.0f && big <= FLT_MAX) {
                int e;
                frexpf(big, &e);
                for (int c = 0; c < 3; c++) N[c] = ldexpf(N[c], -e);
                nn = dot3(N, N);
            }
        }
        float inv = 1.0f / sqrtf(nn);
        for (int c = 0; c < 3; c++) N[c] *= inv;
        float P[3] = {b->px[i], b->py[i], b->pz[i]};
        float V[3] = {0.0f, 0.0f, 1.0f};
        if (!env->ortho) {
            float inv_v = 1.0f / sqrtf(dot3(P, P));
            for (int c = 0; c < 3; c++) V[c] = -P[c] * inv_v;
        }
        float shin = clampf(b->shininess[i], 0.0f, LIGHT_MAX_SHININESS);
        float C[3];
        for (int c = 0; c < 3; c++) C[c] = b->ka[c][i] * env->ambient[c];
        for (int k = 0; k < env->count; k++) {
            float L[3], I[3];
            if (!incoming(&env->lights[k], P, L, I)) continue;
            float ndl = dot3(N, L);
            if (!(ndl > 0.0f)) continue;
            float s;
            if (env->blinn) {
                float H[3] = {L[0] + V[0], L[1] + V[1], L[2] + V[2]};
                float h2 = dot3(H, H);
                s = h2 > 0.0f ? dot3(N, H) / sqrtf(h2) : 0.0f;
            } else {
                float R[3];
                for (int c = 0; c < 3; c++) R[c] = 2.0f * ndl * N[c] - L[c];
                s = dot3(R, V);
            }
            float S = powf(fmaxf(s, 0.0f), shin);
            for (int c = 0; c < 3; c++) C[c] += I[c] * (b->kd[c][i] * ndl + b->ks[c][i] * S);
        }
        for (int c = 0; c < 3; c++) b->out[c][i] = C[c];
    }
}
