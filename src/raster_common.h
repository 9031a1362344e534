/*
 * raster_common — what raster.c and the per-ISA walks (raster_kernel.h)
 * share: integer division that rounds one way, the edge functions of a
 * small record.
 */
#ifndef ILLUM_RASTER_COMMON_H
#define ILLUM_RASTER_COMMON_H

#include "raster.h"

#include <stdbool.h>
#include <string.h>

/* ⌈a / b⌉ and ⌊a / b⌋ for b > 0. */
static inline int64_t ceil_div(int64_t a, int64_t b) {
    int64_t q = a / b;
    return q + (q * b < a);
}

static inline int64_t floor_div(int64_t a, int64_t b) {
    int64_t q = a / b;
    return q - (q * b > a);
}

static inline int64_t row_centre(int y) {
    return (int64_t)y * FIXED_ONE + FIXED_HALF;
}

static inline int max_int(int a, int b) { return a > b ? a : b; }
static inline int min_int(int a, int b) { return a < b ? a : b; }

/* The edge functions of a small record at the centre of pixel (col0, row0),
 * biased so that "covered" is e < 0 for all three, and their steps. */
typedef struct edge_fns {
    int64_t e[3], dx[3], dy[3];
} edge_fns;

static inline void edge_fns_init(const tri *t, edge_fns *f) {
    int64_t px = (int64_t)t->col0 * FIXED_ONE + FIXED_HALF, py = row_centre(t->row0);
    for (int k = 0; k < 3; k++) {
        int a = k, b = (k + 1) % 3;
        int64_t ex = (int64_t)t->x[b] - t->x[a], ey = (int64_t)t->y[b] - t->y[a];
        if (ey == 0) { /* horizontal: the rows decide */
            f->e[k] = -1, f->dx[k] = 0, f->dy[k] = 0;
            continue;
        }
        int64_t e = ex * (py - t->y[a]) - ey * (px - t->x[a]);
        f->e[k] = ey > 0 ? e - 1 : e; /* a left edge covers E = 0 */
        f->dx[k] = -ey * FIXED_ONE;
        f->dy[k] = ex * FIXED_ONE;
    }
}

#endif
