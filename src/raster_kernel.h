/*
 * raster_kernel — the body of the scanline walk (raster.h), compiled once
 * an ISA: raster.c at 4 lanes (SSE2 on x86-64, NEON on aarch64, scalar
 * code where there are no vectors), raster_avx2.c at 8, raster_avx512.c
 * at 16. Every lane computes a pixel's depth with the operations of the
 * one-pixel code, so every width gives the same planes, bit for bit.
 *
 * The including file defines RK_LANES and RK_NAME(name) (name, or
 * name ## _isa) and includes raster_common.h first.
 */
#if defined(__SSE2__)
#include <immintrin.h>
#endif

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

/* The depth test along one span [x0, x1) of a row, RK_LANES pixels at a
 * time (GCC/clang vector extensions: one vector op per lane group on any
 * ISA), the tail one by one; both compute d exactly alike:
 * base + zdx · (x_centre − x0) with the same float operations. */
typedef float span_vf __attribute__((vector_size(4 * RK_LANES)));
typedef int32_t span_vi __attribute__((vector_size(4 * RK_LANES)));

/* The depth at the centre of column 0 … of row y: z0 + zdy · (y_centre − y0). */
static float row_base(const tri *t, int y) {
    return t->z0 + t->zdy * ((float)(row_centre(y) - t->y[0]) * (1.0f / FIXED_ONE));
}

static float depth_at(const tri *t, float base, int64_t x) {
    float fx = (float)(x * FIXED_ONE + FIXED_HALF - t->x[0]) * (1.0f / FIXED_ONE);
    return base + t->zdx * fx;
}

/* The depth test of one pixel: 1 when the fragment passed (and was written). */
static inline uint64_t depth_test(float dz, int64_t x, uint32_t id, float *depth, uint32_t *ids) {
    if (!(dz > depth[x])) return 0;
    depth[x] = dz;
    ids[x] = id;
    return 1;
}

/* RK_LANES pixels from x (those of lanes below live) against the depth
 * plane: the nearer written; returns the lanes that passed, as −1s. */
static inline span_vi span_step(const tri *t, float base, int64_t x, span_vi lane, span_vi idv,
                                span_vi live, float *depth, uint32_t *ids) {
    /* |x·256 + 128 − x0| < 2^24 (setup.h): exact in int32 and float */
    span_vi xi = (int32_t)(x * FIXED_ONE + FIXED_HALF - t->x[0]) + lane;
    span_vf dz = base + t->zdx * (__builtin_convertvector(xi, span_vf) * (1.0f / FIXED_ONE));
    span_vf old;
    span_vi oid;
    memcpy(&old, depth + x, sizeof old);
    memcpy(&oid, ids + x, sizeof oid);
    span_vi pass = (dz > old) & live; /* −1 where nearer */
    span_vi nd = ((span_vi)dz & pass) | ((span_vi)old & ~pass);
    span_vi ni = (idv & pass) | (oid & ~pass);
    memcpy(depth + x, &nd, sizeof nd);
    memcpy(ids + x, &ni, sizeof ni);
    return pass;
}

/* The span [x0, x1) of a row w pixels wide: whole vectors, then — on the
 * 8- and 16-lane walks, whose tails are long — the rest as one vector whose
 * lanes past x1 keep what they hold (when the vector stays inside the
 * row); else, and for a lone pixel, one by one. (The 4-lane walk keeps the
 * one-by-one tail: built for a Cortex-M55, GCC 12's MVE code for the masked
 * step gave other bits than the scalar tail — not understood, see the
 * closing note of issue 16 — and four lanes gain little from it.) The
 * small build (ILLUM_SMALL) walks pixel by pixel alone: the same bits. */
#ifdef ILLUM_SMALL
#define RK_VECTORS 0
#else
#define RK_VECTORS 1
#endif
static uint64_t span_depth(const tri *t, uint32_t id, float base, int64_t x0, int64_t x1, int64_t w,
                           float *depth, uint32_t *ids) {
    uint64_t passed = 0;
    int64_t x = x0;
    if (RK_VECTORS && x1 - x0 >= 2) {
        span_vi lane, index;
        for (int k = 0; k < RK_LANES; k++) lane[k] = k * FIXED_ONE, index[k] = k;
        const span_vi idv = (span_vi){0} + (int32_t)id, all = (span_vi){0} - 1;
        span_vi count = {0}; /* − the passes, lane by lane */
        for (; x + RK_LANES <= x1; x += RK_LANES) count += span_step(t, base, x, lane, idv, all, depth, ids);
        if (RK_LANES > 4 && x1 - x >= 2 && x + RK_LANES <= w) {
            count += span_step(t, base, x, lane, idv, index < (int32_t)(x1 - x), depth, ids);
            x = x1;
        }
        for (int k = 0; k < RK_LANES; k++) passed += (uint64_t)-(int64_t)count[k];
    }
    for (; x < x1; x++) passed += depth_test(depth_at(t, base, x), x, id, depth, ids);
    return passed;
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
        const float base = row_base(t, y);
        passed += span_depth(t, id, base, x0, x1, w, f->depth + fb_row(f, y), f->id + fb_row(f, y));
    }
    return passed;
}

/* The first row whose centre is at or below fixed-point y. */
static int first_row_at(int32_t y) {
    return (int)ceil_div((int64_t)y - FIXED_HALF, FIXED_ONE);
}

/* The rows of [y0, y1) a record covers, in two parts between a left edge
 * a→b and a right edge c→d: v0 is the top, v1 on the left chain, v2 on the
 * right (setup.h). Returns the number of parts (0 or 2; a part may be empty). */
typedef struct part {
    int a, b, c, d, r0, r1;
} part;

static int tri_parts(const tri *t, int y0, int y1, part p[2]) {
    int r0 = max_int(t->row0, y0), r1 = min_int(t->row1, y1);
    if (r0 >= r1) return 0;
    bool left_bends = t->y[1] <= t->y[2];
    int split = min_int(max_int(first_row_at(left_bends ? t->y[1] : t->y[2]), r0), r1);
    p[0] = (part){0, 1, 0, 2, r0, split};
    p[1] = left_bends ? (part){1, 2, 0, 2, split, r1} : (part){0, 1, 2, 1, split, r1};
    return 2;
}

/* A record whose box has at most RASTER_SMALL pixel centres is not walked:
 * its centres are tested against the edge functions of raster.h's small
 * records (the two ways cover the same pixels and give the same depths),
 * one by one. The vector walks test boxes of more than RK_TINY and up to
 * RASTER_BOX centres RK_LANES centres a vector op, in int32, when the
 * record lies within RASTER_BOX + 1 pixels each way (box_exact) — the
 * box alone does not say so when the image's edges cut it. */
static uint64_t raster_box(const tri *t, uint32_t id, int r0, int r1, fb *f) {
    edge_fns ef;
    edge_fns_init(t, &ef);
    uint64_t passed = 0;
    for (int y = t->row0; y < r1; y++) {
        int64_t e0 = ef.e[0], e1 = ef.e[1], e2 = ef.e[2];
        ef.e[0] += ef.dy[0], ef.e[1] += ef.dy[1], ef.e[2] += ef.dy[2];
        if (y < r0) continue;
        const float base = row_base(t, y);
        float *depth = f->depth + fb_row(f, y);
        uint32_t *ids = f->id + fb_row(f, y);
        for (int x = t->col0; x < t->col1; x++, e0 += ef.dx[0], e1 += ef.dx[1], e2 += ef.dx[2]) {
            if ((e0 & e1 & e2) < 0) /* all negative: inside */
                passed += depth_test(depth_at(t, base, x), x, id, depth, ids);
        }
    }
    return passed;
}

#if RK_VECTORS
#define RK_TINY 4 /* where the vectors' set-up costs more than they save */

/* Are the record's vertices within RASTER_BOX + 1 pixels of each other,
 * in x and in y? */
static inline bool box_exact(const tri *t) {
    const int32_t lim = (RASTER_BOX + 1) * FIXED_ONE;
    const int32_t x0 = min_int(min_int(t->x[0], t->x[1]), t->x[2]), x1 = max_int(max_int(t->x[0], t->x[1]), t->x[2]);
    const int32_t y0 = min_int(min_int(t->y[0], t->y[1]), t->y[2]), y1 = max_int(max_int(t->y[0], t->y[1]), t->y[2]);
    return x1 - x0 <= lim && y1 - y0 <= lim; /* |x| < 2²³ (fixed.h): no overflow */
}

/* k / c = (k · ⌈2¹⁶ / c⌉) >> 16 for k < 64 and c ≤ 64: the error, below
 * 64 / 2¹⁶, never reaches the next multiple of c, at least 1 / 64 away. */
#define RK_RECIP(c) ((65536 + (c) - 1) / (c))
#define RK_RECIP8(c) RK_RECIP(c), RK_RECIP(c + 1), RK_RECIP(c + 2), RK_RECIP(c + 3), \
    RK_RECIP(c + 4), RK_RECIP(c + 5), RK_RECIP(c + 6), RK_RECIP(c + 7)
static const int32_t box_recip[RASTER_BOX + 1] = {0, RK_RECIP8(1), RK_RECIP8(9), RK_RECIP8(17),
    RK_RECIP8(25), RK_RECIP8(33), RK_RECIP8(41), RK_RECIP8(49), RK_RECIP8(57)};

/* The sign bits of the lanes of m, lane k's at 2^k. */
static inline uint64_t lane_signs(span_vi m) {
#if RK_LANES == 16 && defined(__AVX512F__)
    return (uint64_t)_mm512_cmplt_epi32_mask((__m512i)m, _mm512_setzero_si512());
#elif RK_LANES == 8 && defined(__AVX2__)
    return (uint64_t)_mm256_movemask_ps((__m256)m);
#elif RK_LANES == 4 && defined(__SSE2__)
    return (uint64_t)_mm_movemask_ps((__m128)m);
#else
    uint64_t bits = 0;
    for (int k = 0; k < RK_LANES; k++) bits |= (uint64_t)(m[k] < 0) << k;
    return bits;
#endif
}

/* The centres of a box that its record covers, as bits: bit k is the
 * centre k % cols along and k / cols down from (col0, row0), in the rows
 * [r0, r1). Each lane evaluates the three edge functions of ef at its
 * centre, e + col · dx + row · dy, in int32. With box_exact, every |ex|
 * and |ey| of edge_fns_init is at most 65 · FIXED_ONE < 2¹⁵, and so is
 * every centre-to-vertex offset of the box (its centres lie between the
 * vertices), 129 · FIXED_ONE < 2¹⁶ for a lane past the box; so every
 * product is below 2²⁹·¹, every sum below 2³⁰·¹ — the int64 values of
 * the one-by-one test exactly. */
_Static_assert(RASTER_BOX == 64 && FIXED_ONE == 256, "box_recip, the int32 range above, the bits of a uint64_t");
static uint64_t box_covered(const tri *t, const edge_fns *ef, int r0, int r1) {
    const int32_t n = (t->col1 - t->col0) * (t->row1 - t->row0);
    const span_vi zero = {0}, cols = zero + (t->col1 - t->col0);
    const span_vi recip = zero + box_recip[t->col1 - t->col0];
    const span_vi lo = zero + (r0 - t->row0), hi = zero + (r1 - t->row0);
    span_vi e[3], dx[3], dy[3], k;
    for (int j = 0; j < 3; j++)
        e[j] = zero + (int32_t)ef->e[j], dx[j] = zero + (int32_t)ef->dx[j], dy[j] = zero + (int32_t)ef->dy[j];
    for (int j = 0; j < RK_LANES; j++) k[j] = j;
    uint64_t bits = 0;
    for (int c = 0; c < n; c += RK_LANES, k += RK_LANES) { /* lanes past n: rows ≥ r1 */
        const span_vi row = (k * recip) >> 16, col = k - row * cols;
        span_vi in = (row >= lo) & (row < hi);
        for (int j = 0; j < 3; j++) in &= e[j] + col * dx[j] + row * dy[j];
        bits |= lane_signs(in) << c;
    }
    return bits;
}

/* raster_box's test, the centres a vector at a time. */
static uint64_t raster_lanes(const tri *t, uint32_t id, int r0, int r1, fb *f) {
    edge_fns ef;
    edge_fns_init(t, &ef);
    uint64_t passed = 0;
    const int cols = t->col1 - t->col0;
    /* each centre its row's base again: cheaper than branching on a new row */
    for (uint64_t bits = box_covered(t, &ef, r0, r1); bits; bits &= bits - 1) {
        const int k = __builtin_ctzll(bits), dy = (k * box_recip[cols]) >> 16;
        const int y = t->row0 + dy, x = t->col0 + k - dy * cols;
        const size_t row = fb_row(f, y);
        passed += depth_test(depth_at(t, row_base(t, y), x), x, id, f->depth + row, f->id + row);
    }
    return passed;
}
#endif

uint64_t RK_NAME(raster_tri)(const tri *t, uint32_t id, int y0, int y1, fb *f) {
    const int box = (t->row1 - t->row0) * (t->col1 - t->col0);
#if RK_VECTORS
    const bool lanes = box > RK_TINY && box <= RASTER_BOX && box_exact(t);
#else
    const bool lanes = false;
#endif
    if (lanes || box <= RASTER_SMALL) {
        int r0 = max_int(t->row0, y0), r1 = min_int(t->row1, y1);
        if (r0 >= r1) return 0;
#if RK_VECTORS
        if (lanes) return raster_lanes(t, id, r0, r1, f);
#endif
        return raster_box(t, id, r0, r1, f);
    }
    part p[2];
    uint64_t passed = 0;
    for (int k = 0, n = tri_parts(t, y0, y1, p); k < n; k++)
        passed += span_rows(t, id, p[k].a, p[k].b, p[k].c, p[k].d, p[k].r0, p[k].r1, f);
    return passed;
}
