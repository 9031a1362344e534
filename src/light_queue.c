/*
 * light_queue — batching points for the lighting kernel (light_queue.h).
 */
#include "light_queue.h"

#include "fb.h"

#include <string.h>

void light_queue_init(light_queue *q, const light_env *env, light_batch_fn fn, bool reference) {
    q->n = q->spans = 0;
    q->stream = false;
    q->any_emissive = false;
    q->same = NULL;
    q->same_end = 0;
    q->env = env;
    q->fn = fn;
    q->reference = reference;
    q->evaluated = q->batches = q->batches_specular = q->batches_spot = q->batches_emissive = 0;
}

/* The lanes past n up to the widest vector (16) get copies of the last
 * point: kernels compute whole vectors, and uninitialised lanes would make
 * their branches depend on garbage (valgrind; bug B6). */
static void pad_lanes(light_batch *b, int n) {
    float *planes[] = {b->nx, b->ny, b->nz, b->px, b->py, b->pz, b->ka[0], b->ka[1], b->ka[2],
                       b->kd[0], b->kd[1], b->kd[2], b->ks[0], b->ks[1], b->ks[2], b->shininess};
    int end = (n + 15) / 16 * 16;
    for (size_t k = 0; k < sizeof planes / sizeof *planes; k++)
        for (int i = n; i < end; i++) planes[k][i] = planes[k][n - 1];
}

#ifndef ILLUM_SMALL
/* Lanes [i, i + k) of the batch's colours to the RGBA pixels rgba, A = 1. */
static void store_rgba(const light_batch *b, int i, int k, float *rgba, bool stream) {
    const fb_lines l = fb_stream_lines(rgba, (size_t)k, stream);
    int j = 0;
    for (; j < (int)l.from; j++) /* up to the first whole line */
        fb_put(rgba + 4 * j, (fb_quad){b->out[0][i + j], b->out[1][i + j], b->out[2][i + j], 1.0f}, false);
    for (; j + 4 <= k; j += 4) {
        fb_quad c[3];
        for (int ch = 0; ch < 3; ch++) memcpy(&c[ch], b->out[ch] + i + j, sizeof c[ch]);
        fb_store_rgb1_quad(c[0], c[1], c[2], rgba + 4 * j, j < (int)l.to);
    }
    for (; j < k; j++)
        fb_put(rgba + 4 * j, (fb_quad){b->out[0][i + j], b->out[1][i + j], b->out[2][i + j], 1.0f}, false);
}
#endif

void light_queue_flush(light_queue *q) {
    if (q->n == 0) return;
    light_batch *b = &q->batch;
    pad_lanes(b, q->n);
    unsigned ran = q->fn(q->env, b, q->n);
    q->batches++;
    q->batches_specular += (ran & LIGHT_RAN_SPECULAR) != 0;
    q->batches_spot += (ran & LIGHT_RAN_SPOT) != 0;
    if (q->any_emissive) {
        for (int i = 0; i < q->n; i++)
            for (int c = 0; c < 3; c++) b->out[c][i] += q->emissive[i][c];
        q->batches_emissive++;
    }
#ifdef ILLUM_SMALL /* every lane its own destination (light_queue_lanes) */
    for (int i = 0; i < q->n; i++)
        for (int c = 0; c < 3; c++) q->dst[i][c] = b->out[c][i];
#else
    for (int s = 0; s < q->spans; s++) {
        const int i0 = q->span[s].lane, i1 = s + 1 < q->spans ? q->span[s + 1].lane : q->n;
        if (q->span[s].rgba) {
            store_rgba(b, i0, i1 - i0, q->span[s].rgba, q->stream);
            continue;
        }
        for (int i = i0; i < i1; i++)
            for (int c = 0; c < 3; c++) q->dst[i][c] = b->out[c][i];
    }
#endif
    q->any_emissive = false;
    q->evaluated += (uint64_t)q->n;
    q->n = q->spans = 0;
}

/* Lanes from i on go where rgba says (light_queue_lanes), unless the last
 * span already takes them: its pixels run on into rgba, or both are
 * NULL. */
static void span_from(light_queue *q, int i, float *rgba) {
#ifdef ILLUM_SMALL /* a pointer a lane */
    (void)q, (void)i, (void)rgba;
#else
    if (q->spans) {
        const struct light_span *s = &q->span[q->spans - 1];
        if (s->rgba ? rgba == s->rgba + 4 * (i - s->lane) : !rgba) return;
    }
    q->span[q->spans].lane = i, q->span[q->spans].rgba = rgba;
    q->spans++;
#endif
}

float *light_queue_dst(const light_queue *q, int i) {
#ifdef ILLUM_SMALL
    return q->dst[i];
#else
    int s = q->spans - 1;
    while (q->span[s].lane > i) s--;
    return q->span[s].rgba ? q->span[s].rgba + 4 * (i - q->span[s].lane) : q->dst[i];
#endif
}

void light_queue_push(light_queue *q, const float n[3], const float p[3],
                      const illum_material *m, const float *tint, float *dst) {
    static const float white[3] = {1.0f, 1.0f, 1.0f};
    if (!tint) tint = white;
    if (ILLUM_WITH_REFERENCE && q->reference) {
        light_point_d pt = {.n = {n[0], n[1], n[2]}, .p = {p[0], p[1], p[2]},
                            .shininess = m->shininess};
        for (int c = 0; c < 3; c++) {
            pt.ka[c] = (double)m->ka[c] * tint[c];
            pt.kd[c] = (double)m->kd[c] * tint[c];
            pt.ks[c] = m->ks[c];
        }
        double out[3];
        light_ref(q->env, &pt, out);
        for (int c = 0; c < 3; c++) dst[c] = (float)(out[c] + m->emissive[c]);
        q->evaluated++;
        return;
    }
    light_batch *b = &q->batch;
    int i = q->n;
    if (i < q->same_end) q->same_end = i;
    b->nx[i] = n[0], b->ny[i] = n[1], b->nz[i] = n[2];
    b->px[i] = p[0], b->py[i] = p[1], b->pz[i] = p[2];
    const bool tinted = tint != white; /* else k_a, k_d as they are (no × 1) */
    for (int c = 0; c < 3; c++) {
        b->ka[c][i] = tinted ? m->ka[c] * tint[c] : m->ka[c];
        b->kd[c][i] = tinted ? m->kd[c] * tint[c] : m->kd[c];
        b->ks[c][i] = m->ks[c];
        q->emissive[i][c] = m->emissive[c];
    }
    q->any_emissive |= m->emissive[0] != 0.0f || m->emissive[1] != 0.0f || m->emissive[2] != 0.0f;
    b->shininess[i] = m->shininess;
    span_from(q, i, NULL);
    q->dst[i] = dst;
    if (++q->n == LIGHT_BATCH) light_queue_flush(q);
}

int light_queue_lanes(light_queue *q, const illum_material *m, bool tinted, int n, float *rgba, int *k) {
    light_batch *b = &q->batch;
    const int i0 = q->n, end = n < LIGHT_BATCH - i0 ? i0 + n : LIGHT_BATCH;
    /* pad_lanes copies lane n − 1 past n: a prefix of one material stays one */
    if (tinted || m != q->same || end > q->same_end) {
        for (int c = 0; c < 3; c++) {
            const float ka = m->ka[c], kd = m->kd[c], ks = m->ks[c];
            for (int i = i0; i < end; i++) b->ka[c][i] = ka, b->kd[c][i] = kd, b->ks[c][i] = ks;
        }
        for (int i = i0; i < end; i++) {
            b->shininess[i] = m->shininess;
            memcpy(q->emissive[i], m->emissive, sizeof q->emissive[i]);
        }
        if (tinted) {
            if (q->same_end > i0) q->same_end = i0;
        } else if (m == q->same && i0 <= q->same_end) {
            q->same_end = end;
        } else if (i0 == 0) {
            q->same = m, q->same_end = end;
        } else if (q->same_end > i0) {
            q->same_end = i0;
        }
    }
#ifdef ILLUM_SMALL /* each lane's pixel now, and its A */
    for (int i = i0; rgba && i < end; i++) q->dst[i] = rgba + 4 * (i - i0), rgba[4 * (i - i0) + 3] = 1.0f;
#else
    span_from(q, i0, rgba);
#endif
    q->any_emissive |= m->emissive[0] != 0.0f || m->emissive[1] != 0.0f || m->emissive[2] != 0.0f;
    *k = end - i0;
    return i0;
}

void light_queue_commit(light_queue *q, int k) {
    q->n += k;
    if (q->n == LIGHT_BATCH) light_queue_flush(q);
}
