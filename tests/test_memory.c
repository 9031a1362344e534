/*
 * memory — the renderer's memory contract (illum.h "Memory"): everything
 * through the allocator hooks, nothing allocated while a reserved scene
 * renders, the footprint query against what is really allocated, the
 * budget refused before a frame starts, and band output equal to the full
 * image without a full-frame colour plane.
 */
#include "render.h"
#include "support.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

/* A counting allocator: a header before each block holds its size. */
typedef struct counter {
    size_t allocs, frees, live, peak;
} counter;

static void *count_alloc(void *user, size_t size) {
    counter *c = user;
    unsigned char *p = aligned_alloc(64, (size + 64 + 63) / 64 * 64);
    if (!p) return NULL;
    memcpy(p, &size, sizeof size);
    c->allocs++;
    c->live += size;
    if (c->live > c->peak) c->peak = c->live;
    return p + 64;
}

static void count_free(void *user, void *ptr) {
    counter *c = user;
    unsigned char *p = (unsigned char *)ptr - 64;
    size_t size;
    memcpy(&size, p, sizeof size);
    c->frees++;
    c->live -= size;
    free(p);
}

static illum_allocator hooks(counter *c) {
    return (illum_allocator){.alloc = count_alloc, .free = count_free, .user = c};
}

static void reserved_scene_renders_without_allocating(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-40", NULL, &s), ILLUM_OK); /* big meshes */
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
        counter c = {0};
        illum_renderer *r;
        illum_renderer_desc d = {.width = 320, .height = 180, .shading = (illum_shading)mode,
                                 .depth = true, .threads = 2, .allocator = hooks(&c)};
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
        assert_int_equal(illum_renderer_reserve(r, s), ILLUM_OK);
        illum_footprint fp;
        assert_int_equal(illum_renderer_footprint(&d, s, &fp), ILLUM_OK);
        /* the footprint is what was allocated, within the small change of
         * the pool and the allocator's rounding */
        if (c.live > fp.total) fail_msg("allocated %zu, footprint %zu (pixel %zu record %zu x %zu vertex %zu x %zu fixed %zu)", c.live, fp.total, fp.bytes_per_pixel, fp.bytes_per_record, fp.records, fp.bytes_per_vertex, fp.vertices, fp.fixed);
        assert_true(c.live >= fp.total / 10 * 9);
        size_t before = c.allocs;
        render_set_flush(r, 1000, 2); /* flushes too allocate nothing */
        for (int f = 0; f < 3; f++) assert_int_equal(illum_render(r, s), ILLUM_OK);
        assert_int_equal(c.allocs, before);
        illum_stats st;
        illum_renderer_stats(r, &st);
        assert_true(st.flushes > 2 && st.pixels_covered > 1000);
        illum_renderer_destroy(r);
        assert_int_equal(c.live, 0);
        assert_int_equal(c.allocs, c.frees);
    }
    illum_scene_destroy(s);
}

static void budget_is_refused_before_the_frame(void **state) {
    (void)state;
    illum_renderer_desc d = {.width = 64, .height = 48, .threads = 1};
    illum_footprint none, with;
    assert_int_equal(illum_renderer_footprint(&d, NULL, &none), ILLUM_OK);
    assert_int_equal(none.bytes_per_pixel, 4 + 4 + 16); /* visibility and colour: no G-buffer */
    illum_renderer *r;
    d.memory_budget = none.total - 1;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_TOO_LARGE);
    assert_null(r);
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-64", NULL, &s), ILLUM_OK);
    assert_int_equal(illum_renderer_footprint(&d, s, &with), ILLUM_OK);
    assert_int_equal(with.vertices, 4 * 65 * 129); /* BIG_BATCH_SIZE of its meshes */
    assert_true(with.total > none.total);
    d.memory_budget = with.total - 1;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_TOO_LARGE);
    illum_renderer_destroy(r);
    d.memory_budget = with.total;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
    assert_int_equal(illum_renderer_footprint(&(illum_renderer_desc){.width = -3}, NULL, &none),
                     ILLUM_INVALID_ARGUMENT);
}

/* Bands collected into a full image. The callback runs on the workers, at
 * once for separate bands: each writes its own rows, the count is atomic. */
typedef struct collect {
    float *rgba, *depth;
    int width, height;
    atomic_int calls;
    unsigned char *seen;
} collect;

static void on_band(void *user, const illum_image *band, int y0, int y1) {
    collect *c = user;
    assert_int_equal(band->width, c->width);
    assert_int_equal(band->height, y1 - y0);
    for (int y = y0; y < y1; y++) {
        assert_int_equal(c->seen[y], 0);
        c->seen[y] = 1;
    }
    size_t n = (size_t)(y1 - y0) * c->width;
    memcpy(c->rgba + (size_t)y0 * c->width * 4, band->rgba, n * 4 * sizeof(float));
    memcpy(c->depth + (size_t)y0 * c->width, band->depth, n * sizeof(float));
    c->calls++;
}

static void bands_equal_the_full_image(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-10", NULL, &s), ILLUM_OK);
    enum { W = 200, H = 150 };
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG + 1; mode++) {
        /* the last round: Phong with 2 × 2 supersampling */
        int ssaa = mode > ILLUM_SHADING_PHONG ? 2 : 1;
        illum_renderer_desc d = {.width = W, .height = H, .depth = true, .ssaa = ssaa,
                                 .shading = (illum_shading)(mode > ILLUM_SHADING_PHONG ? ILLUM_SHADING_PHONG : mode)};
        illum_renderer *full = support_render(s, &d);
        illum_image a;
        illum_renderer_image(full, &a);
        collect c = {.rgba = calloc(W * H * 4, sizeof(float)), .depth = calloc(W * H, sizeof(float)),
                     .width = W, .height = H, .seen = calloc(H, 1)};
        d.band_fn = on_band, d.band_user = &c, d.threads = 2;
        illum_renderer *banded;
        assert_int_equal(illum_renderer_create(&d, &banded), ILLUM_OK);
        assert_int_equal(illum_render(banded, s), ILLUM_OK);
        illum_image b;
        illum_renderer_image(banded, &b);
        assert_null(b.rgba);
        for (int y = 0; y < H; y++) assert_int_equal(c.seen[y], 1);
        assert_true(c.calls >= H / 16 / ssaa);
        assert_memory_equal(a.rgba, c.rgba, sizeof(float) * W * H * 4);
        assert_memory_equal(a.depth, c.depth, sizeof(float) * W * H);
        illum_footprint f1, f2;
        illum_renderer_desc plain = d;
        plain.band_fn = NULL;
        assert_int_equal(illum_renderer_footprint(&d, s, &f1), ILLUM_OK);
        assert_int_equal(illum_renderer_footprint(&plain, s, &f2), ILLUM_OK);
        /* the samples' colour plane stays (records may flush before the
         * frame is done); SSAA's plane of pixels goes */
        assert_int_equal(f2.bytes_per_pixel - f1.bytes_per_pixel, ssaa > 1 ? 16 : 0);

        free(c.rgba), free(c.depth), free(c.seen);
        illum_renderer_destroy(full);
        illum_renderer_destroy(banded);
    }
    illum_scene_destroy(s);
}

/* A small record arena (a small device): far less memory, more flushes,
 * the same image. */
static void small_arena_same_image(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_generate("spheres-20", NULL, &s), ILLUM_OK);
    illum_renderer_desc big = {.width = 320, .height = 240, .threads = 2};
    illum_renderer_desc small = big;
    small.arena_records = 1024;
    illum_footprint fb_, fs;
    assert_int_equal(illum_renderer_footprint(&big, s, &fb_), ILLUM_OK);
    assert_int_equal(illum_renderer_footprint(&small, s, &fs), ILLUM_OK);
    assert_true(fs.total < fb_.total / 4);
    illum_renderer *rb = support_render(s, &big), *rs = support_render(s, &small);
    illum_image a, b;
    illum_renderer_image(rb, &a);
    illum_renderer_image(rs, &b);
    assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * 320 * 240);
    illum_stats st;
    illum_renderer_stats(rs, &st);
    assert_true(st.flushes > 10);
    illum_renderer_destroy(rb), illum_renderer_destroy(rs);
    small.arena_records = 1000;
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&small, &r), ILLUM_INVALID_ARGUMENT);
    illum_scene_destroy(s);
}

/* A ledger allocator: every live block with its size, to hold against the
 * memory plan block by block. */
enum { LEDGER_MAX = 4096 };
typedef struct ledger {
    size_t n;
    void *ptr[LEDGER_MAX];
    size_t bytes[LEDGER_MAX];
} ledger;

static void *ledger_alloc(void *user, size_t size) {
    ledger *l = user;
    if (l->n == LEDGER_MAX) return NULL;
    void *p = aligned_alloc(64, (size + 63) / 64 * 64);
    if (!p) return NULL;
    l->ptr[l->n] = p, l->bytes[l->n] = size, l->n++;
    return p;
}

static void ledger_free(void *user, void *ptr) {
    ledger *l = user;
    for (size_t i = 0; i < l->n; i++)
        if (l->ptr[i] == ptr) {
            l->n--;
            l->ptr[i] = l->ptr[l->n], l->bytes[i] = l->bytes[l->n];
            free(ptr);
            return;
        }
    fail_msg("freed a block the allocator never gave");
}

static int by_size(const void *a, const void *b) {
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

static int block_by_size(const void *a, const void *b) {
    return by_size(&((const render_block *)a)->bytes, &((const render_block *)b)->bytes);
}

static void no_band(void *user, const illum_image *band, int y0, int y1) {
    (void)user, (void)band, (void)y0, (void)y1;
}

/* The live blocks equal the plan of (d, s), block by block. */
static void holds_the_plan(const ledger *l, const illum_renderer_desc *d, const illum_scene *s,
                           const char *what) {
    static render_block plan[LEDGER_MAX];
    static size_t live[LEDGER_MAX];
    size_t n = render_plan_blocks(d, s, plan, LEDGER_MAX), total = 0, planned = 0;
    assert_true(n > 0 && n <= LEDGER_MAX);
    memcpy(live, l->bytes, l->n * sizeof *live);
    qsort(live, l->n, sizeof *live, by_size);
    qsort(plan, n, sizeof *plan, block_by_size);
    for (size_t i = 0; i < l->n; i++) total += live[i];
    for (size_t i = 0; i < n; i++) planned += plan[i].bytes;
    for (size_t i = 0; i < n && i < l->n; i++)
        if (plan[i].bytes != live[i])
            fail_msg("%s: block %zu of %zu: the plan has %zu bytes (%s), the allocator %zu", what, i, n,
                     plan[i].bytes, plan[i].name, live[i]);
    if (n != l->n) fail_msg("%s: the plan has %zu blocks, the allocator %zu", what, n, l->n);
    assert_int_equal(total, planned);
    illum_footprint fp;
    assert_int_equal(illum_renderer_footprint(d, s, &fp), ILLUM_OK);
    if (fp.total != total) fail_msg("%s: footprint %zu, allocated %zu", what, fp.total, total);
    assert_int_equal(fp.total, fp.bytes_per_pixel * (size_t)d->width * (size_t)d->height +
                                   fp.bytes_per_record * fp.records + fp.bytes_per_vertex * fp.vertices +
                                   fp.fixed);
}

/* What the allocator holds after create, and after reserve, is the memory
 * plan buffer by buffer: every mode, the reference rows, SSAA, band output,
 * Z, threads, a small arena, and a scene with vertex colours. */
static void allocations_are_the_plan(void **state) {
    (void)state;
    illum_scene *plain, *coloured;
    assert_int_equal(illum_scene_generate("spheres-40", NULL, &plain), ILLUM_OK);
    assert_int_equal(illum_scene_generate("spheres-40", NULL, &coloured), ILLUM_OK);
    enum { S = 48 };
    static float pos[(S + 1) * (2 * S + 1) * 3], nrm[(S + 1) * (2 * S + 1) * 3], col[(S + 1) * (2 * S + 1) * 3];
    static uint32_t idx[12 * S * (S - 1)];
    uint32_t ni = support_uv_sphere(S, (const double[3]){0, 0, 0}, 1.0, pos, nrm, idx);
    for (size_t i = 0; i < sizeof col / sizeof *col; i++) col[i] = (float)(i % 3) * 0.5f;
    illum_mesh mesh = {.positions = pos, .normals = nrm, .colors = col, .indices = idx,
                       .vertex_count = (S + 1) * (2 * S + 1), .index_count = ni};
    assert_int_equal(illum_scene_add_mesh(coloured, &mesh), ILLUM_OK);
    const struct {
        illum_shading shading;
        bool reference, depth, bands;
        int ssaa, threads;
        size_t arena;
        bool band_local;
    } cases[] = {
        {ILLUM_SHADING_FLAT, false, false, false, 1, 1, 0, false},
        {ILLUM_SHADING_FLAT, true, true, false, 1, 2, 0, false},
        {ILLUM_SHADING_GOURAUD, false, true, false, 1, 2, 0, false},
        {ILLUM_SHADING_GOURAUD, true, false, false, 2, 1, 0, false},
        {ILLUM_SHADING_PHONG, false, false, false, 1, 1, 0, false},
        {ILLUM_SHADING_PHONG, false, true, false, 1, 3, 1024, false},
        {ILLUM_SHADING_PHONG, true, true, false, 1, 2, 0, false},
        {ILLUM_SHADING_PHONG, false, true, false, 2, 2, 0, false},
        {ILLUM_SHADING_PHONG, false, false, false, 3, 1, 0, false},
        {ILLUM_SHADING_PHONG, false, true, true, 1, 2, 0, false},
        {ILLUM_SHADING_PHONG, false, true, true, 2, 2, 0, false},
        {ILLUM_SHADING_GOURAUD, false, false, true, 2, 1, 4096, false},
        {ILLUM_SHADING_PHONG, false, true, true, 1, 1, 256, true},
        {ILLUM_SHADING_GOURAUD, true, false, true, 1, 2, 0, true},
    };
    ledger *l = calloc(1, sizeof *l);
    assert_non_null(l);
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++)
        for (int sc = 0; sc < 2; sc++) {
            const illum_scene *s = sc ? coloured : plain;
            illum_renderer_desc d = {.width = 96, .height = 64, .shading = cases[c].shading,
                                     .reference = cases[c].reference, .depth = cases[c].depth,
                                     .ssaa = cases[c].ssaa, .threads = cases[c].threads,
                                     .arena_records = cases[c].arena,
                                     .band_fn = cases[c].bands ? no_band : NULL,
                                     .band_local = cases[c].band_local,
                                     .allocator = {.alloc = ledger_alloc, .free = ledger_free, .user = l}};
            char what[64];
            snprintf(what, sizeof what, "case %zu, %s scene", c, sc ? "coloured" : "plain");
            illum_renderer *r;
            assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
            holds_the_plan(l, &d, NULL, what);
            assert_int_equal(illum_renderer_reserve(r, s), ILLUM_OK);
            holds_the_plan(l, &d, s, what);
            illum_renderer_destroy(r);
            assert_int_equal(l->n, 0);
        }
    free(l);
    illum_scene_destroy(plain);
    illum_scene_destroy(coloured);
}

/* Issue 16's small device: a 320 × 240 RGB565 frame of a 2,024-triangle
 * sphere, Phong, one band's planes at a time (band_local, 256 records):
 * the renderer never holds more than 192 KiB through the allocator hooks
 * (the scene and the caller's framebuffer aside), exactly the footprint
 * it reports, and the frame is the full-frame renderer's, code for code. */
typedef struct rgb565_fb {
    uint16_t px[320 * 240];
} rgb565_fb;

static void to_rgb565(void *user, const illum_image *band, int y0, int y1) {
    rgb565_fb *f = user;
    assert_int_equal(illum_image_convert(band, 0, y1 - y0, ILLUM_PIXEL_FORMAT_RGB565, NULL, false,
                                         f->px + (size_t)y0 * 320, 320 * sizeof(uint16_t)),
                     ILLUM_OK);
}

static void band_local_fits_a_microcontroller(void **state) {
    (void)state;
    enum { S = 23 }; /* 12 S (S − 1) / 3 = 2,024 triangles */
    illum_scene *s = support_sphere_scene(S, &(illum_material){.ka = {0.1f, 0.1f, 0.1f},
                                                               .kd = {0.6f, 0.5f, 0.4f},
                                                               .ks = {0.3f, 0.3f, 0.3f},
                                                               .shininess = 20},
                                          NULL, 3.0, 0);
    static rgb565_fb got, want;
    counter c = {0};
    illum_renderer_desc d = {.width = 320, .height = 240, .threads = 1, .shading = ILLUM_SHADING_PHONG,
                             .band_fn = to_rgb565, .band_user = &got, .band_local = true,
                             .arena_records = 256, .allocator = hooks(&c)};
    illum_footprint fp;
    assert_int_equal(illum_renderer_footprint(&d, s, &fp), ILLUM_OK);
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_stats st;
    illum_renderer_stats(r, &st);
    illum_renderer_destroy(r);
    print_message("band_local 320 x 240 Phong, %llu triangles: footprint %zu bytes, peak %zu "
                  "(%.1f KiB), %llu flushes\n", (unsigned long long)st.triangles, fp.total, c.peak,
                  c.peak / 1024.0, (unsigned long long)st.flushes);
    assert_int_equal(st.triangles, 2024);
    assert_true(c.peak <= fp.total);
    assert_true(c.peak >= fp.total / 10 * 9); /* the pool's thread and rounding aside */
    assert_true(fp.total <= 192 * 1024);
    d.band_user = &want, d.band_local = false, d.arena_records = 0, d.allocator = (illum_allocator){0};
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_renderer_destroy(r);
    assert_memory_equal(got.px, want.px, sizeof got.px);
    illum_scene_destroy(s);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(budget_is_refused_before_the_frame),
        cmocka_unit_test(reserved_scene_renders_without_allocating),
        cmocka_unit_test(bands_equal_the_full_image),
        cmocka_unit_test(small_arena_same_image),
        cmocka_unit_test(allocations_are_the_plan),
        cmocka_unit_test(band_local_fits_a_microcontroller),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
