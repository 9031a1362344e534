/*
 * raster — scanline rasteriser (see raster.h).
 */
#include "raster.h"

/* ⌈a / b⌉ and ⌊a / b⌋ for b > 0. */
static int64_t ceil_div(int64_t a, int64_t b) {
    int64_t q = a / b;
    return q + (q * b < a);
}

static int64_t floor_div(int64_t a, int64_t b) {
    int64_t q = a / b;
    return q - (q * b > a);
}

/* An edge a → b (ya < yb) walked down the rows: col = ⌈num / den⌉ with
 * num = (xa − ½)(yb − ya) + (xb − xa)(yc − ya), den = (yb − ya) in pixels
 * (fixed point throughout); kept as num = col · den − rem, 0 ≤ rem < den. */
typedef struct edge {
    int64_t col, rem, den, step_col, step_rem;
} edge;

static void edge_start(edge *e, int32_t xa, int32_t ya, int32_t xb, int32_t yb, int64_t yc) {
    int64_t dy = (int64_t)yb - ya;
    int64_t num = ((int64_t)xa - FIXED_HALF) * dy + ((int64_t)xb - xa) * (yc - ya);
    e->den = dy * FIXED_ONE;
    e->col = ceil_div(num, e->den);
    e->rem = e->col * e->den - num;
    int64_t step = ((int64_t)xb - xa) * FIXED_ONE; /* one row: yc += FIXED_ONE */
    e->step_col = floor_div(step, e->den);
    e->step_rem = step - e->step_col * e->den;
}

static void edge_step(edge *e) {
    e->col += e->step_col;
    e->rem -= e->step_rem;
    if (e->rem < 0) {
        e->rem += e->den;
        e->col++;
    }
}

static int64_t row_centre(int y) {
    return (int64_t)y * FIXED_ONE + FIXED_HALF;
}

/* Rows [r0, r1) of one record along edges a→b (left) and c→d (right). */
static uint64_t span_rows(const tri *t, uint32_t id, int a, int b, int c, int d, int r0, int r1,
                          fb *f) {
    if (r0 >= r1) return 0;
    edge left, right;
    edge_start(&left, t->x[a], t->y[a], t->x[b], t->y[b], row_centre(r0));
    edge_start(&right, t->x[c], t->y[c], t->x[d], t->y[d], row_centre(r0));
    uint64_t passed = 0;
    const int w = f->width;
    for (int y = r0; y < r1; y++, edge_step(&left), edge_step(&right)) {
        int64_t x0 = left.col < 0 ? 0 : left.col, x1 = right.col > w ? w : right.col;
        if (x0 >= x1) continue;
        float fy = (float)(row_centre(y) - t->y[0]) * (1.0f / FIXED_ONE);
        float base = t->z0 + t->zdy * fy;
        float *depth = f->depth + (size_t)y * (size_t)w;
        uint32_t *ids = f->id + (size_t)y * (size_t)w;
        for (int64_t x = x0; x < x1; x++) {
            float fx = (float)(x * FIXED_ONE + FIXED_HALF - t->x[0]) * (1.0f / FIXED_ONE);
            float dz = base + t->zdx * fx;
            if (dz > depth[x]) {
                depth[x] = dz;
                ids[x] = id;
                passed++;
            }
        }
    }
    return passed;
}

static int max_int(int a, int b) { return a > b ? a : b; }
static int min_int(int a, int b) { return a < b ? a : b; }

/* The first row whose centre is at or below fixed-point y. */
static int first_row_at(int32_t y) {
    return (int)ceil_div((int64_t)y - FIXED_HALF, FIXED_ONE);
}

uint64_t raster_band(const tri_list *l, int y0, int y1, fb *f) {
    uint64_t passed = 0;
    for (size_t i = 0; i < l->count; i++) {
        const tri *t = &l->tris[i];
        int r0 = max_int(t->row0, y0), r1 = min_int(t->row1, y1);
        if (r0 >= r1) continue;
        uint32_t id = (uint32_t)i;
        /* v0 is the top; v1 on the left chain, v2 on the right (setup.h). */
        if (t->y[1] <= t->y[2]) {
            int split = min_int(max_int(first_row_at(t->y[1]), r0), r1);
            passed += span_rows(t, id, 0, 1, 0, 2, r0, split, f);
            passed += span_rows(t, id, 1, 2, 0, 2, split, r1, f);
        } else {
            int split = min_int(max_int(first_row_at(t->y[2]), r0), r1);
            passed += span_rows(t, id, 0, 1, 0, 2, r0, split, f);
            passed += span_rows(t, id, 0, 1, 2, 1, split, r1, f);
        }
    }
    return passed;
}
