/*
 * light_queue — points waiting for the lighting kernel. Every mode fills
 * one: flat with face centroids, Gouraud with vertices, Phong with visible
 * pixels. When LIGHT_BATCH points are queued (or on flush) the kernel runs
 * and each colour is written to the place its point named.
 *
 * The reference path (env in double, light_ref) evaluates each point as it
 * is pushed. Destinations must stay valid until the next flush.
 */
#ifndef ILLUM_LIGHT_QUEUE_H
#define ILLUM_LIGHT_QUEUE_H

#include "light.h"

typedef struct light_queue {
    light_batch batch;
    float emissive[LIGHT_BATCH][3]; /* added after the kernel (SHADING.md §9) */
    bool any_emissive;
    /* Where the colours go (light_queue_dst): lanes [span[s].lane, the next
     * span's lane or n) to consecutive RGBA pixels from span[s].rgba on,
     * with A = 1 — a run's pixels, stored four at a time — or, where
     * span[s].rgba is NULL, each lane i to its own dst[i] (3 floats). The
     * small build (ILLUM_SMALL) fills no spans: every lane its dst[i]
     * (the same layout: make test-small links small objects with the
     * library's). */
    struct light_span {
        int lane;
        float *rgba;
    } span[LIGHT_BATCH];
    int spans;
    bool stream; /* the RGBA pixels with streaming stores (fb.h) */
    float *dst[LIGHT_BATCH];
    int n;
    /* Lanes [0, same_end) hold material same's k_a, k_d, k_s, shininess and
     * emission, untinted: light_queue_lanes need not write them again. */
    const illum_material *same;
    int same_end;
    const light_env *env;
    light_batch_fn fn;
    bool reference;
    /* What the queue handed on since init: its owner's alone (one queue a
     * worker), summed by render.c at the end of the frame. Own cache line,
     * so no other worker's writes share it. */
    _Alignas(ILLUM_ALIGN) uint64_t evaluated; /* points lit: lanes given to the kernel, or light_ref calls */
    uint64_t batches;          /* kernel calls (the reference path makes none) */
    uint64_t batches_specular; /* … that reported LIGHT_RAN_SPECULAR */
    uint64_t batches_spot;     /* … that reported LIGHT_RAN_SPOT */
    uint64_t batches_emissive; /* … with emission added after them (the others skip that pass) */
} light_queue;

void light_queue_init(light_queue *q, const light_env *env, light_batch_fn fn, bool reference);

/* Queues the point (normal n, view-space position p, material m, vertex
 * colour tint multiplying k_d and k_a, or NULL); its colour C (with the
 * material's emission added) goes to dst[0..2] by the next flush at the
 * latest. */
void light_queue_push(light_queue *q, const float n[3], const float p[3],
                      const illum_material *m, const float *tint, float *dst);

/* Points of one material straight into the batch (not on the reference
 * path): light_queue_lanes takes the next k lanes, k = min(n, the room
 * left), sets their material m and returns the first, i0; the caller
 * writes each lane's normal and position into q->batch (and, when tinted,
 * multiplies the lane's k_a and k_d by its vertex colour, as
 * light_queue_push does), then light_queue_commit(q, k) queues them. The
 * same lanes, bit for bit, as k calls of light_queue_push. Their colours
 * go to the RGBA pixels rgba[0 … 4k), A = 1 with them; or, rgba NULL, to
 * the destinations the caller sets in q->dst[i0 … i0 + k). */
int light_queue_lanes(light_queue *q, const illum_material *m, bool tinted, int n, float *rgba, int *k);
void light_queue_commit(light_queue *q, int k);

/* Where lane i's colour goes (lane i < n): its R, G, B. */
float *light_queue_dst(const light_queue *q, int i);

void light_queue_flush(light_queue *q);

#endif
