/*
 * setup_kernel — the one body of the batched front end of setup (setup.h):
 * VI_LANES triangles a step, written once against a small vector
 * vocabulary of int32 lanes and compiled per ISA by setup_scalar.c (one
 * lane of plain int32_t, for any CPU), setup_sse2.c, setup_avx2.c,
 * setup_avx512.c and setup_neon.c, each of which defines the vocabulary
 * below and then includes this file (the pattern of light_kernel.h).
 *
 * In:  triangles [first, end) of a mesh, its transformed vertices
 *      (xform.h: outcodes, snapped positions sx, sy).
 * Out: per lane, in lane (= triangle) order: rejected (a non-finite
 *      vertex; all three outside one frustum plane), culled (back face of a
 *      single-sided material; zero area; no pixel centre: an empty box, or a
 *      small one — raster.h's RASTER_SMALL — whose centres all miss), or
 *      kept: a block's kept triangles go to setup_items in order, fast-path
 *      ones (no vertex needs clipping) with their orientation, rotation and
 *      box, the others to the clipper. Each is counted where it is decided,
 *      so that records, their order and setup_stats are the per-triangle
 *      code's on every ISA (test_setup runs each ISA against the scalar one
 *      triangle at a time).
 *
 * Everything is integer and exact: the snapped coordinates are within the
 * guard band, |X|, |Y| ≤ 2²³ (fixed.h), so every difference the body takes
 * fits an int32 lane (< 2²⁴), and every product of two — the area, the
 * edge functions at a pixel centre — is decided by vi_cross, the exact sign
 * of a·b − c·d (< 2⁴⁹).
 *
 * ---- The vocabulary (what an ISA file defines before including this) ----
 *
 *   SK_ISA            the ISA suffix token (sse2, avx2, …)
 *   VI_LANES          int32 lanes per vector (1, 4, 8, 16)
 *   vi, vm            int32 vector, lane mask
 *   vi_set1 vi_loadu vi_store              broadcast, unaligned load / store
 *   vi_add vi_sub vi_mul vi_and vi_or      wrapping (vi_mul: the low 32 bits), bitwise
 *   vi_min vi_max                          signed
 *   vi_sra(v, imm) vi_sll(v, imm)          arithmetic shift right, shift left
 *   vi_gt vi_eq → vm                       signed compares
 *   vm_and vm_or vm_andnot(a, b) = a ∧ ¬b, vm_select(m, a, b): a where m (masks)
 *   vi_select(m, a, b)                     a where m (int32 lanes)
 *   vm_none vm_all, vm_bits(m) → unsigned  no lane, every lane; lane k's bit at 2^k
 *   vi_count(acc, m)                       acc + 1 in the lanes of m (wrapping)
 *   vi_gather(base, p)                     lane k: base[p[3k]] (p: a triangle's indices)
 *   vi_gather_u8(base, p)                  the same from a byte array, zero-extended
 *   vi_cross(a, b, c, d, &gt, &eq)         a·b − c·d > 0, = 0, exactly, for |a|, |b|,
 *                                          |c|, |d| ≤ 2²⁴ (int64, or double where it is
 *                                          exact and the ISA has no signed 32 × 32 → 64)
 */
#ifndef SK_ISA
#error "define the vector vocabulary and SK_ISA before including setup_kernel.h"
#endif

#include "raster.h"
#include "setup.h"

#include <string.h>

#define SK_CAT2(a, b) a##b
#define SK_CAT(a, b) SK_CAT2(a, b)
#define SK_NAME(base) SK_CAT(base, SK_ISA)

_Static_assert(VI_LANES <= 16, "lane bits in an unsigned");
_Static_assert((int64_t)GUARD_PIXELS * FIXED_ONE <= (1 << 23), "vi_cross's operands below 2^24");

static inline unsigned sk_ctz(unsigned m) {
#if defined(__GNUC__) || defined(__clang__)
    return (unsigned)__builtin_ctz(m);
#else
    unsigned n = 0;
    for (; !(m & 1u); m >>= 1) n++;
    return n;
#endif
}

/* Lanes of m where v has a bit of k. */
static inline vm sk_has(vm m, vi v, int32_t k) {
    return vm_andnot(m, vi_eq(vi_and(v, vi_set1(k)), vi_set1(0)));
}

/* The first pixel centre at or after a fixed-point coordinate, clamped to
 * [0, n]: ⌈(v − ½) / 1⌉ pixels = ⌊(v + ½ − 2⁻⁸) / 1⌋ (setup.c's centre_at). */
static inline vi sk_centre(vi v, int n) {
    vi c = vi_sra(vi_add(v, vi_set1(FIXED_HALF - 1)), FIXED_ORDER);
    return vi_min(vi_max(c, vi_set1(0)), vi_set1(n));
}

/* Does the pixel centre (px, py) fall outside edge a → b by the tie rule
 * of raster.h (an edge going down covers a centre on it, one going up does
 * not, a horizontal one is left to the rows), the edge taken in the
 * record's orientation: reversed in the lanes rev? Reversing an edge
 * negates both its function and its direction. */
static inline vm sk_edge_misses(vi xa, vi ya, vi xb, vi yb, vi px, vi py, vm rev) {
    vi ex = vi_sub(xb, xa), ey = vi_sub(yb, ya), zero = vi_set1(0);
    vm gt, eq;
    vi_cross(ex, vi_sub(py, ya), ey, vi_sub(px, xa), &gt, &eq);
    vm lt = vm_andnot(vm_andnot(vm_all(), gt), eq);
    vm down = vi_gt(ey, zero), up = vi_gt(zero, ey);
    vm outside = vm_or(vm_select(rev, lt, gt), vm_and(eq, vm_select(rev, down, up)));
    return vm_and(vm_or(down, up), outside);
}

/* The rejected and culled, counted per lane (each lane counts at most
 * 2³² − 1 triangles of a call: the counts wrap as uint32). */
typedef struct sk_counts {
    vi nonfinite, outside, back, empty;
} sk_counts;

static inline uint64_t sk_sum(vi v) {
    int32_t lane[VI_LANES];
    vi_store(lane, v);
    uint64_t sum = 0;
    for (int l = 0; l < VI_LANES; l++) sum += (uint32_t)lane[l];
    return sum;
}

static inline void sk_add_counts(setup_stats *s, const sk_counts *c) {
    s->nonfinite += sk_sum(c->nonfinite), s->outside += sk_sum(c->outside);
    s->back += sk_sum(c->back), s->empty += sk_sum(c->empty);
}

static const int32_t sk_iota[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};

/* The lanes of small whose box (columns from col0, rows from row0) holds
 * no pixel centre inside the triangle, by the edge functions and the tie
 * rule of raster.h in the record's orientation (reversed where rev) — the
 * test raster_covers_any makes of a record. The centres are visited in
 * rows, every lane its own box, until each lane has found one inside or
 * run out (at most RASTER_SMALL steps). */
static inline vm sk_small_misses(vi X0, vi Y0, vi X1, vi Y1, vi X2, vi Y2, vi col0, vi row0, vi cols,
                                 vi rows, vm rev, vm small) {
    const vi zero = vi_set1(0);
    vm todo = small;
    vi cx = zero, cy = zero;
    while (vm_bits(todo)) {
        const vi px = vi_add(vi_sll(vi_add(col0, cx), FIXED_ORDER), vi_set1(FIXED_HALF));
        const vi py = vi_add(vi_sll(vi_add(row0, cy), FIXED_ORDER), vi_set1(FIXED_HALF));
        const vm out = vm_or(vm_or(sk_edge_misses(X0, Y0, X1, Y1, px, py, rev),
                                   sk_edge_misses(X1, Y1, X2, Y2, px, py, rev)),
                             sk_edge_misses(X2, Y2, X0, Y0, px, py, rev));
        const vm inside = vm_andnot(todo, out);
        small = vm_andnot(small, inside);
        todo = vm_andnot(todo, inside);
        /* the next centre: along the row, then down */
        cx = vi_add(cx, vi_set1(1));
        const vm wrap = vi_eq(cx, cols);
        cx = vi_select(wrap, zero, cx);
        cy = vi_count(cy, wrap);
        todo = vm_andnot(todo, vi_eq(cy, rows));
    }
    return small;
}

/* The rot-th of three vertices once oriented (reversed in the lanes rev):
 * the least in (y, x), where the record starts (setup.h). */
static inline vi sk_rotation(vi X0, vi Y0, vi X1, vi Y1, vi X2, vi Y2, vm rev) {
    const vi ax = vi_select(rev, X2, X1), ay = vi_select(rev, Y2, Y1);
    const vi bx = vi_select(rev, X1, X2), by = vi_select(rev, Y1, Y2);
    const vm a_least = vm_or(vi_gt(Y0, ay), vm_and(vi_eq(Y0, ay), vi_gt(X0, ax)));
    const vi lx = vi_select(a_least, ax, X0), ly = vi_select(a_least, ay, Y0);
    const vm b_least = vm_or(vi_gt(ly, by), vm_and(vi_eq(ly, by), vi_gt(lx, bx)));
    return vi_select(b_least, vi_set1(2), vi_select(a_least, vi_set1(1), vi_set1(0)));
}

/* Does every vertex that indices p[0 … n) name have the outcode 0 (finite,
 * inside every plane and the guard band)? Asked of the span [lo, hi] of
 * the indices when it is short (a mesh's neighbours are numbered near each
 * other), so that a block of such triangles gathers no outcodes; false
 * when the span is long, or a vertex in it has a bit. The scan is the
 * first to read the block's indices: it fetches the ahead indices after
 * them (the next block's), a line at a time. */
#define SK_SPAN_MAX 4096
static inline bool sk_codes_clear(const uint32_t *p, size_t n, size_t ahead, const xform_verts *xv) {
    vi lo = vi_set1(INT32_MAX), hi = vi_set1(-1);
    size_t i = 0;
    for (; i + VI_LANES <= n; i += VI_LANES) {
#if defined(__GNUC__) || defined(__clang__)
        if (i % 16 == 0 && i < ahead) __builtin_prefetch(p + n + i);
#endif
        const vi v = vi_loadu((const int32_t *)p + i); /* an index ≥ 2³¹ makes lo < 0: false */
        lo = vi_min(lo, v), hi = vi_max(hi, v);
    }
    int32_t l[VI_LANES], h[VI_LANES];
    vi_store(l, lo), vi_store(h, hi);
    int64_t a = INT32_MAX, b = -1;
    for (int k = 0; k < VI_LANES; k++) a = l[k] < a ? l[k] : a, b = h[k] > b ? h[k] : b;
    for (; i < n; i++) {
        const int32_t v = (int32_t)p[i];
        a = v < a ? v : a, b = v > b ? v : b;
    }
    if (a < 0 || b - a >= SK_SPAN_MAX) return false;
    const uint8_t *c = xv->code + a, *c_end = xv->code + b + 1;
    uint64_t any = 0;
    for (; c + 8 <= c_end; c += 8) {
        uint64_t w;
        memcpy(&w, c, sizeof w);
        any |= w;
    }
    for (; c < c_end; c++) any |= *c;
    return any == 0;
}

/* Triangles a block: culled first, then their records written. */
#define SK_BLOCK SETUP_MAX_ITEMS
_Static_assert(SK_BLOCK % VI_LANES == 0, "whole steps a block");

#if defined(__GNUC__) || defined(__clang__)
#define SK_INLINE static inline __attribute__((always_inline))
#else
#define SK_INLINE static inline
#endif
/* The cull: inlined in each of its three calls, or (the small build,
 * ILLUM_SMALL) one copy that tests clear at run time. */
#if defined(ILLUM_SMALL) && (defined(__GNUC__) || defined(__clang__))
#define SK_CULL static __attribute__((noinline, noclone))
#else
#define SK_CULL SK_INLINE
#endif

/* The cull of triangles [block, block_end): what is kept into items (its
 * count into *nitems), what is not counted into counts. clear: every
 * vertex the block uses has the outcode 0 — a constant in each of the two
 * copies the caller makes, so that the copy for clear blocks gathers no
 * outcodes and carries no masks of them. */
SK_CULL void sk_cull_block(const scene_mesh *m, const xform_verts *xv, uint32_t block,
                             uint32_t block_end, bool single, int W, int H, bool clear,
                             setup_item *items, int *nitems_out, sk_counts *counts) {
    int nitems = 0;
    for (uint32_t t = block; t < block_end; t += VI_LANES) {
        const uint32_t n = block_end - t < VI_LANES ? block_end - t : VI_LANES;
        const uint32_t *p = &m->indices[3 * (size_t)t];
        uint32_t pad[3 * VI_LANES];
        if (n < VI_LANES) { /* the tail: lanes past it take vertex 0 and are masked off */
            memset(pad, 0, sizeof pad);
            memcpy(pad, p, 3 * n * sizeof *p);
            p = pad;
        }
        const vm valid = vi_gt(vi_set1((int32_t)n), vi_loadu(sk_iota));
        vm nonfinite = vm_none(), outside = vm_none(), clip = vm_none(), fast = valid;
        if (!clear) {
            const vi c0 = vi_gather_u8(xv->code, p), c1 = vi_gather_u8(xv->code, p + 1);
            const vi c2 = vi_gather_u8(xv->code, p + 2);
            const vi any = vi_or(vi_or(c0, c1), c2), all = vi_and(vi_and(c0, c1), c2);
            nonfinite = sk_has(valid, any, XFORM_NONFINITE);
            const vm finite = vm_andnot(valid, nonfinite);
            outside = sk_has(finite, all, XFORM_FRUSTUM);
            const vm inside = vm_andnot(finite, outside);
            clip = sk_has(inside, any, XFORM_NEEDS_CLIP);
            fast = vm_andnot(inside, clip);
        }

        vm back = vm_none(), empty = vm_none(), keep = vm_none();
        int32_t lane_box[4][VI_LANES], lane_rot[VI_LANES] = {0}; /* read only where stored (-O1 cannot tell) */
#ifdef ILLUM_SMALL
        memset(lane_box, 0, sizeof lane_box); /* nor can -Os the one copy of the small build */
#endif
        unsigned cw_bits = 0;
        if (vm_bits(fast)) {
            const vi X0 = vi_gather(xv->sx, p), X1 = vi_gather(xv->sx, p + 1);
            const vi X2 = vi_gather(xv->sx, p + 2), Y0 = vi_gather(xv->sy, p);
            const vi Y1 = vi_gather(xv->sy, p + 1), Y2 = vi_gather(xv->sy, p + 2);
            /* twice the area, > 0 clockwise on the screen (a back face) */
            vm cw, flat;
            vi_cross(vi_sub(X1, X0), vi_sub(Y2, Y0), vi_sub(X2, X0), vi_sub(Y1, Y0), &cw, &flat);
            if (single) back = vm_and(fast, cw);
            const vm facing = vm_andnot(fast, back);
            if (vm_bits(facing)) {
                const vi col0 = sk_centre(vi_min(vi_min(X0, X1), X2), W);
                const vi col1 = sk_centre(vi_max(vi_max(X0, X1), X2), W);
                const vi row0 = sk_centre(vi_min(vi_min(Y0, Y1), Y2), H);
                const vi row1 = sk_centre(vi_max(vi_max(Y0, Y1), Y2), H);
                const vi cols = vi_sub(col1, col0), rows = vi_sub(row1, row0), zero = vi_set1(0);
                const vm open = vm_andnot(vm_and(facing, vm_and(vi_gt(cols, zero), vi_gt(rows, zero))),
                                          flat);
                /* a small box (raster.h) is kept only with a centre inside */
                const vm small = vm_andnot(open, vi_gt(vi_mul(cols, rows), vi_set1(RASTER_SMALL)));
                const vm miss = vm_bits(small) ? sk_small_misses(X0, Y0, X1, Y1, X2, Y2, col0, row0,
                                                                cols, rows, cw, small)
                                               : vm_none();
                keep = vm_andnot(open, miss);
                empty = vm_andnot(facing, keep);
                if (vm_bits(keep)) {
                    vi_store(lane_box[0], row0), vi_store(lane_box[1], row1);
                    vi_store(lane_box[2], col0), vi_store(lane_box[3], col1);
                    vi_store(lane_rot, sk_rotation(X0, Y0, X1, Y1, X2, Y2, cw));
                    cw_bits = vm_bits(cw);
                }
            }
        }

        /* the survivors and the clipped, in order */
        const unsigned keep_bits = vm_bits(keep);
        for (unsigned todo = keep_bits | vm_bits(clip); todo; todo &= todo - 1) {
            unsigned j = sk_ctz(todo);
            setup_item *it = &items[nitems++];
            it->t = t + j;
            it->clip = !(keep_bits >> j & 1u);
            if (!it->clip) {
                it->back = cw_bits >> j & 1u;
                it->rot = (uint8_t)lane_rot[j];
                for (int k = 0; k < 4; k++) it->box[k] = lane_box[k][j];
            }
        }
        counts->nonfinite = vi_count(counts->nonfinite, nonfinite);
        counts->outside = vi_count(counts->outside, outside);
        counts->back = vi_count(counts->back, back);
        counts->empty = vi_count(counts->empty, empty);
    }
    *nitems_out = nitems;
}

illum_result SK_NAME(setup_triangles_)(setup_ctx *ctx, const scene_mesh *m, const xform_mesh *xm,
                                       const xform_verts *xv, uint32_t first, uint32_t end) {
    const bool single = !ctx->materials[m->material].double_sided;
    const int W = ctx->view->width, H = ctx->view->height;
    sk_counts counts = {vi_set1(0), vi_set1(0), vi_set1(0), vi_set1(0)};
    setup_item items[SK_BLOCK];
    for (uint32_t block = first; block < end; block += SK_BLOCK) {
        const uint32_t block_end = end - block > SK_BLOCK ? block + SK_BLOCK : end;
        sk_counts block_counts = {vi_set1(0), vi_set1(0), vi_set1(0), vi_set1(0)};
        int nitems;
        const size_t ahead = 3 * (size_t)(end - block_end < SK_BLOCK ? end - block_end : SK_BLOCK);
        if (sk_codes_clear(&m->indices[3 * (size_t)block], 3 * (size_t)(block_end - block), ahead, xv))
            sk_cull_block(m, xv, block, block_end, single, W, H, true, items, &nitems, &block_counts);
        else
            sk_cull_block(m, xv, block, block_end, single, W, H, false, items, &nitems, &block_counts);

        int stop;
        illum_result r = setup_items(ctx, m, xm, xv, items, nitems, &stop);
        if (r != ILLUM_OK) {
            /* the counts of the triangles before the one that did not fit:
             * those of the block's cull again, up to it (the items are
             * done with) */
            const uint32_t t_stop = items[stop].t;
            sk_counts before = {vi_set1(0), vi_set1(0), vi_set1(0), vi_set1(0)};
            sk_cull_block(m, xv, block, t_stop, single, W, H, false, items, &nitems, &before);
            sk_add_counts(&ctx->stats, &counts);
            sk_add_counts(&ctx->stats, &before);
            return r;
        }
        counts.nonfinite = vi_add(counts.nonfinite, block_counts.nonfinite);
        counts.outside = vi_add(counts.outside, block_counts.outside);
        counts.back = vi_add(counts.back, block_counts.back);
        counts.empty = vi_add(counts.empty, block_counts.empty);
    }
    sk_add_counts(&ctx->stats, &counts);
    return ILLUM_OK;
}
