/*
 * light_queue — batching points for the lighting kernel (light_queue.h).
 */
#include "light_queue.h"

void light_queue_init(light_queue *q, const light_env *env, light_batch_fn fn, bool reference) {
    q->n = 0;
    q->env = env;
    q->fn = fn;
    q->reference = reference;
    q->evaluated = 0;
}

void light_queue_flush(light_queue *q) {
    if (q->n == 0) return;
    q->fn(q->env, &q->batch, q->n);
    for (int i = 0; i < q->n; i++)
        for (int c = 0; c < 3; c++) q->dst[i][c] = q->batch.out[c][i];
    q->evaluated += (uint64_t)q->n;
    q->n = 0;
}

void light_queue_push(light_queue *q, const float n[3], const float p[3],
                      const illum_material *m, float *dst) {
    if (q->reference) {
        light_point_d pt = {.n = {n[0], n[1], n[2]}, .p = {p[0], p[1], p[2]},
                            .shininess = m->shininess};
        for (int c = 0; c < 3; c++) {
            pt.ka[c] = m->ka[c];
            pt.kd[c] = m->kd[c];
            pt.ks[c] = m->ks[c];
        }
        double out[3];
        light_ref(q->env, &pt, out);
        for (int c = 0; c < 3; c++) dst[c] = (float)out[c];
        q->evaluated++;
        return;
    }
    light_batch *b = &q->batch;
    int i = q->n;
    b->nx[i] = n[0], b->ny[i] = n[1], b->nz[i] = n[2];
    b->px[i] = p[0], b->py[i] = p[1], b->pz[i] = p[2];
    for (int c = 0; c < 3; c++) {
        b->ka[c][i] = m->ka[c];
        b->kd[c][i] = m->kd[c];
        b->ks[c][i] = m->ks[c];
    }
    b->shininess[i] = m->shininess;
    q->dst[i] = dst;
    if (++q->n == LIGHT_BATCH) light_queue_flush(q);
}
