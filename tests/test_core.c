/*
 * core — the embedded profile end to end, through the public API alone
 * (include/illum/illum.h, nothing from src/): a scene built in C, no
 * files, rendered in each shading mode and converted into an RGB565
 * framebuffer with a padded stride, every pixel checked against the
 * model of SHADING.md §1 evaluated here in double and the coverage that
 * §6 gives the two quads.
 *
 * Linked against libillum-core.a alone (`make core-check`,
 * `make test-core-aarch64`: natively, without threads, and under
 * qemu-aarch64 with the NEON kernel); `make check` runs it against the
 * full library too.
 */
#include "illum/illum.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

enum { W = 64, H = 48, PAD = 8 };

/* Orthographic, ymag 1, looking down −Z from z = 5: x_img = (x / (4/3) + 1) · 32,
 * y_img = (1 − y) · 24. Quad A (z = 0): x ∈ [−1, 1], y ∈ [−0.75, 0.75] →
 * columns 8 … 55, rows 6 … 41. Quad B (z = 1, nearer, drawn first):
 * x ∈ [0, 1.2], y ∈ [0, 0.9] → columns 32 … 60, rows 2 … 23 (edges at
 * 60.8 and 2.4, away from pixel centres even after the 1/256 snap). */
typedef struct quad {
    float x0, x1, y0, y1, z;
    illum_material m;
} quad;

static const quad QA = {-1.0f, 1.0f, -0.75f, 0.75f, 0.0f,
                        {.ka = {0.6f, 0.3f, 0.1f}, .kd = {0.6f, 0.3f, 0.1f},
                         .ks = {0.2f, 0.2f, 0.2f}, .shininess = 16}};
static const quad QB = {0.0f, 1.2f, 0.0f, 0.9f, 1.0f,
                        {.ka = {0.05f, 0.25f, 0.7f}, .kd = {0.05f, 0.25f, 0.7f}}};
static const float AMBIENT = 0.05f;

static bool in_a(int x, int y) { return x >= 8 && x <= 55 && y >= 6 && y <= 41; }
static bool in_b(int x, int y) { return x >= 32 && x <= 60 && y >= 2 && y <= 23; }

static void add_quad(illum_scene *s, const quad *q) {
    const float pos[12] = {q->x0, q->y0, q->z, q->x1, q->y0, q->z,
                           q->x1, q->y1, q->z, q->x0, q->y1, q->z};
    const float nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3}; /* counter-clockwise seen from +Z */
    uint32_t mat;
    assert_int_equal(illum_scene_add_material(s, &q->m, &mat), ILLUM_OK);
    illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = 4,
                       .index_count = 6, .material = mat};
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
}

static illum_scene *make_scene(void) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(&(illum_scene_desc){0}, &s), ILLUM_OK);
    add_quad(s, &QB);
    add_quad(s, &QA);
    illum_scene_set_ambient(s, (const float[3]){AMBIENT, AMBIENT, AMBIENT});
    /* travelling along −Z: L = N = V = (0, 0, 1), so N·L = R·V = 1 */
    illum_light l = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 1,
                     .direction = {0, 0, -1}};
    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
    illum_camera cam = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = 1, .znear = 0.1f,
                        .zfar = 10};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 5}, (const float[3]){0, 0, 0},
                                          NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

/* IEC 61966-2-1, written out here (not the library's). */
static double srgb(double v) {
    if (v <= 0.0) return 0.0;
    if (v >= 1.0) return 1.0;
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

/* The expected RGB565 of a quad: C = k_a I_a + k_d + k_s (N·L = S = 1),
 * each channel's sRGB value rounded to 5 / 6 bits. The colours are chosen
 * at least 0.05 of a step away from a rounding boundary (checked), far
 * beyond the kernel's half-class error (2⁻¹² · M, under 0.01 of a step). */
static uint16_t expected565(const illum_material *m) {
    unsigned code[3], top[3] = {31, 63, 31};
    for (int c = 0; c < 3; c++) {
        double C = (double)m->ka[c] * AMBIENT + m->kd[c] + m->ks[c];
        double s = srgb(C) * top[c];
        assert_true(fabs(s - floor(s) - 0.5) > 0.05);
        code[c] = (unsigned)floor(s + 0.5);
    }
    return (uint16_t)(code[0] << 11 | code[1] << 5 | code[2]);
}

/* Every pixel of a W × H RGB565 frame at stride (bytes): B where B covers,
 * else A, else black; the padding after each row untouched (0xee). */
static void check_frame(const unsigned char *fb, size_t stride) {
    uint16_t a = expected565(&QA.m), b = expected565(&QB.m);
    int na = 0, nb = 0;
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++) {
            uint16_t px;
            memcpy(&px, fb + (size_t)y * stride + 2 * (size_t)x, 2);
            uint16_t want = in_b(x, y) ? b : in_a(x, y) ? a : 0;
            if (px != want) fail_msg("pixel (%d, %d): 0x%04x, expected 0x%04x", x, y, px, want);
            na += px == a, nb += px == b;
        }
        for (size_t i = 2 * W; i < stride; i++) assert_int_equal(fb[(size_t)y * stride + i], 0xee);
    }
    assert_int_equal(nb, 29 * 22);
    assert_int_equal(na, 48 * 36 - 24 * 18); /* A less what B hides of it */
}

static void rgb565_every_mode(void **state) {
    (void)state;
    illum_scene *s = make_scene();
    size_t stride = 2 * W + PAD;
    unsigned char *fb = malloc(stride * H);
    assert_non_null(fb);
    static const illum_shading modes[] = {ILLUM_SHADING_FLAT, ILLUM_SHADING_GOURAUD,
                                          ILLUM_SHADING_PHONG};
    for (size_t i = 0; i < 3; i++)
        for (int threads = 1; threads <= 2; threads++) {
            illum_renderer *r;
            illum_renderer_desc d = {.width = W, .height = H, .shading = modes[i],
                                     .threads = threads};
            assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
            assert_int_equal(illum_render(r, s), ILLUM_OK);
            illum_image img;
            illum_renderer_image(r, &img);
            assert_int_equal(img.width, W);
            assert_int_equal(img.height, H);
            memset(fb, 0xee, stride * H);
            assert_int_equal(illum_image_convert(&img, 0, H, ILLUM_PIXEL_FORMAT_RGB565, NULL,
                                                 false, fb, stride),
                             ILLUM_OK);
            check_frame(fb, stride);
            if (i == 0 && threads == 1) {
                illum_stats st;
                illum_renderer_stats(r, &st);
                print_message("kernel %s, %d thread(s)\n", st.kernel ? st.kernel : "?", st.threads);
            }
            illum_renderer_destroy(r);
        }
    free(fb);
    illum_scene_destroy(s);
}

/* The frame converted band by band (as a band callback would) equals one
 * conversion, dithered or not, and the dithered quads keep their colour on
 * average: within half a step of the exact sRGB value per channel. */
static void rgb565_bands_and_dither(void **state) {
    (void)state;
    illum_scene *s = make_scene();
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = W, .height = H}, &r),
                     ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_image img;
    illum_renderer_image(r, &img);
    size_t stride = 2 * W;
    unsigned char *full = malloc(stride * H), *band = malloc(stride * H);
    assert_non_null(full);
    assert_non_null(band);
    for (int dither = 0; dither < 2; dither++) {
        assert_int_equal(illum_image_convert(&img, 0, H, ILLUM_PIXEL_FORMAT_RGB565, NULL, dither,
                                             full, stride),
                         ILLUM_OK);
        memset(band, 0, stride * H);
        for (int y0 = 0; y0 < H; y0 += 7) {
            int y1 = y0 + 7 < H ? y0 + 7 : H;
            assert_int_equal(illum_image_convert(&img, y0, y1, ILLUM_PIXEL_FORMAT_RGB565, NULL,
                                                 dither, band + (size_t)y0 * stride, stride),
                             ILLUM_OK);
        }
        assert_memory_equal(full, band, stride * H);
    }
    /* dithered: the mean code over the 16 × 16 block at (12, 24) … (27, 39),
     * inside A and outside B */
    const quad *q = &QA;
    unsigned top[3] = {31, 63, 31};
    for (int c = 0; c < 3; c++) {
        double sum = 0;
        for (int y = 24; y < 40; y++)
            for (int x = 12; x < 28; x++) {
                uint16_t px;
                memcpy(&px, full + (size_t)y * stride + 2 * (size_t)x, 2);
                sum += c == 0 ? px >> 11 : c == 1 ? (px >> 5) & 63u : px & 31u;
            }
        double C = (double)q->m.ka[c] * AMBIENT + q->m.kd[c] + q->m.ks[c];
        assert_true(fabs(sum / 256 - srgb(C) * top[c]) <= 0.5);
    }
    free(full);
    free(band);
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rgb565_every_mode),
        cmocka_unit_test(rgb565_bands_and_dither),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
