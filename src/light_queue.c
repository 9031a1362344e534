/*
 * light_queue — batching points for the lighting kernel (light_queue.h).
 */
#include "light_queue.h"

#include <string.h>

void light_queue_init(light_queue *q, const light_env *env, light_batch_fn fn, bool reference) {
    q->n = 0;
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

void light_queue_flush(light_queue *q) {
    if (q->n == 0) return;
    pad_lanes(&q->batch, q->n);
    unsigned ran = q->fn(q->env, &q->batch, q->n);
    q->batches++;
    q->batches_specular += (ran & LIGHT_RAN_SPECULAR) != 0;
    q->batches_spot += (ran & LIGHT_RAN_SPOT) != 0;
    for (int i = 0; i < q->n; i++)
        for (int c = 0; c < 3; c++) q->dst[i][c] = q->batch.out[c][i];
    if (q->any_emissive) {
        for (int i = 0; i < q->n; i++)
            for (int c = 0; c < 3; c++) q->dst[i][c] += q->emissive[i][c];
        q->batches_emissive++;
    }
    q->any_emissive = false;
    q->evaluated += (uint64_t)q->n;
    q->n = 0;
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
    q->dst[i] = dst;
    if (++q->n == LIGHT_BATCH) light_queue_flush(q);
}

int light_queue_lanes(light_queue *q, const illum_material *m, bool tinted, int n, float *dst,
                      size_t stride, int *k) {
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
    for (int i = i0; i < end; i++) q->dst[i] = dst + (size_t)(i - i0) * stride;
    q->any_emissive |= m->emissive[0] != 0.0f || m->emissive[1] != 0.0f || m->emissive[2] != 0.0f;
    *k = end - i0;
    return i0;
}

void light_queue_commit(light_queue *q, int k) {
    q->n += k;
    if (q->n == LIGHT_BATCH) light_queue_flush(q);
}
