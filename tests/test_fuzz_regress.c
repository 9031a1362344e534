/*
 * fuzz_regress — the fuzz targets (tests/fuzz/) as ordinary tests, with
 * their invariants turned into cmocka failures:
 *
 *   - every committed finding in tests/fuzz/regress/ (gltf-* through the
 *     loader target, render-* through the renderer target);
 *   - every scene of scenes/ through the loader target, and 400 fixed
 *     mutations of them (bit flips, cuts, splices);
 *   - 3000 fixed pseudo-random inputs through the renderer target;
 *   - the minimal repro of each renderer bug of tests/BUGS-found.md (B3,
 *     B4, B5, B6): a failure, with what it found printed, whenever the bug
 *     reproduces;
 *   - B4's case of issue 12: a light overflowing float on a material with
 *     zero channels, in every mode, ISA and class.
 *
 * Run from the repository's root (make check does).
 */
#include <dirent.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "light.h"
#include "support.h"

#define FUZZ_FAIL(...) fail_msg(__VA_ARGS__)
#define LLVMFuzzerTestOneInput fuzz_gltf_one
#include "fuzz/fuzz_gltf.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_render_one
#include "fuzz/fuzz_render.c"
#undef LLVMFuzzerTestOneInput


static bool has_prefix(const char *s, const char *p) {
    return strncmp(s, p, strlen(p)) == 0;
}

static void committed_findings(void **state) {
    (void)state;
    const char *dirname = "tests/fuzz/regress";
    DIR *d = opendir(dirname);
    if (!d) fail_msg("%s not found: run from the repository's root", dirname);
    struct dirent *e;
    int gltf = 0, render = 0;
    while ((e = readdir(d))) {
        bool g = has_prefix(e->d_name, "gltf-"), r = has_prefix(e->d_name, "render-");
        if (!g && !r) continue;
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dirname, e->d_name);
        size_t n;
        unsigned char *b = support_read_file(path, &n);
        printf("fuzz_regress: %s\n", e->d_name);
        if (g) fuzz_gltf_one(b, n), gltf++;
        else fuzz_render_one(b, n), render++;
        free(b);
    }
    closedir(d);
    printf("fuzz_regress: %d glTF and %d render findings replayed\n", gltf, render);
    assert_true(gltf > 0 && render > 0); /* committed: an empty folder is a failure, not a pass */
}

static uint64_t rng = 0x5eedf00d;
static uint32_t next(void) { return (uint32_t)(support_rand_u64(&rng) >> 32); }

static void scenes_and_mutations(void **state) {
    (void)state;
    static const char *const files[] = {"scenes/double-sided.gltf", "scenes/lambert-sphere.gltf",
                                        "scenes/lights.gltf", "scenes/mirrored.glb", "scenes/ortho.gltf"};
    int runs = 0;
    for (size_t k = 0; k < sizeof files / sizeof *files; k++) {
        size_t n;
        unsigned char *b = support_read_file(files[k], &n);
        /* the scene itself loads through the target's own base folder */
        illum_scene *s = NULL;
        assert_int_equal(illum_scene_load_gltf_memory(b, n, "scenes", files[k], NULL, &s), ILLUM_OK);
        illum_scene_destroy(s);
        fuzz_gltf_one(b, n), runs++;
        unsigned char *m = malloc(n + 64);
        assert_non_null(m);
        for (int t = 0; t < 80; t++) {
            size_t len = n;
            memcpy(m, b, n);
            switch (t % 4) {
            case 0: /* bit flips */
                for (int f = 0; f < 1 + t % 7; f++) m[next() % n] ^= (unsigned char)(1u << next() % 8);
                break;
            case 1: len = next() % n; break; /* cut */
            case 2: { /* a run of bytes copied from elsewhere */
                size_t from = next() % n, to = next() % n, k2 = next() % 32;
                for (size_t i = 0; i < k2 && from + i < n && to + i < n; i++) m[to + i] = b[from + i];
                break;
            }
            default: /* digits changed: counts, offsets, indices */
                for (size_t i = 0, done = 0; i < n && done < 3; i++)
                    if (m[i] >= '0' && m[i] <= '9' && next() % 64 == 0) m[i] = (unsigned char)('0' + next() % 10), done++;
            }
            fuzz_gltf_one(m, len), runs++;
        }
        free(m);
        free(b);
    }
    printf("fuzz_regress: %d loader inputs\n", runs);
}

static void random_render_inputs(void **state) {
    (void)state;
    unsigned char buf[512];
    int runs = 0;
    memset(buf, 0, sizeof buf);
    fuzz_render_one(buf, sizeof buf), runs++;
    memset(buf, 0xff, sizeof buf);
    fuzz_render_one(buf, sizeof buf), runs++;
    fuzz_render_one(buf, 0), runs++;
    for (int t = 0; t < 3000; t++) {
        size_t n = next() % sizeof buf;
        for (size_t i = 0; i < n; i++) buf[i] = (unsigned char)next();
        fuzz_render_one(buf, n), runs++;
    }
    printf("fuzz_regress: %d renderer inputs\n", runs);
}

/* B3 (tests/BUGS-found.md): Gouraud vertex colours that overflow to +inf
 * (k_a · I_a > FLT_MAX: a true overflow) interpolate to NaN or −inf where
 * a weight is 0 (0 · inf), instead of +inf. Found by fuzz_render. */
static void b3_gouraud_overflow(void **state) {
    (void)state;
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    illum_material m = {.ka = {0.5f, 0.5f, FLT_MAX}, .kd = {0.5f, 0.5f, 0.5f}, .ks = {0.5f, 0.5f, 0.5f},
                        .shininess = 8};
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
    illum_scene_set_ambient(s, (const float[3]){0.5f, 0.5f, 14.0f});
    /* across the near plane: the clipped vertices' colours are weighted
     * sums of the three (with weights 0) */
    const float pos[] = {-1, -1, -3, 1, -1, -3, 0, 1, 0.2f};
    illum_mesh mesh = {.positions = pos, .vertex_count = 3, .material = mi};
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 1.0f, .znear = 0.5f, .zfar = 10};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = 47, .height = 33, .threads = 1,
                                                                   .shading = ILLUM_SHADING_GOURAUD}, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_image im;
    illum_renderer_image(r, &im);
    int bad = 0, covered = 0;
    for (int i = 0; i < im.width * im.height; i++) {
        if (im.rgba[4 * i + 3] != 1.0f) continue;
        covered++;
        float b = im.rgba[4 * i + 2];
        bad += isnan(b) || (isinf(b) && b < 0);
        assert_false(isnan(im.rgba[4 * i]) || isnan(im.rgba[4 * i + 1]));
    }
    illum_renderer_destroy(r);
    illum_scene_destroy(s);
    assert_true(covered > 100);
    if (bad)
        fail_msg("%d of %d covered pixels NaN or -inf where the true value overflows to +inf "
                 "(bug B3, tests/BUGS-found.md; shade.c resolve_gouraud / setup.c at3)", bad, covered);
}

/* B4 (tests/BUGS-found.md): a light whose colour × intensity overflows
 * float (3e38 × 27) gives NaN where its cone factor is 0 (inf · 0), though
 * the light then contributes nothing. Found by fuzz_render. */
static void b4_light_overflow(void **state) {
    (void)state;
    int bad = 0, covered = 0;
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
        illum_scene *s;
        assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
        uint32_t mi;
        illum_material m = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.5f, 0.5f, 0.5f}, .ks = {0.3f, 0.3f, 0.3f},
                            .shininess = 10};
        assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
        const float pos[] = {-1, -1, -3, 1, -1, -3, 0, 1, -3};
        illum_mesh mesh = {.positions = pos, .vertex_count = 3, .material = mi};
        assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
        illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 1.0f, .znear = 0.5f, .zfar = 10};
        assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1}, NULL, &cam),
                         ILLUM_OK);
        assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
        /* a spot aimed away from the triangle: cone factor 0 everywhere */
        illum_light l = {.type = ILLUM_LIGHT_SPOT, .color = {FLT_MAX, 1, 1}, .intensity = 27,
                         .position = {0, 0, 0}, .direction = {0, 0, 1}, .inner_cone = 0.2f, .outer_cone = 0.4f};
        assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = 32, .height = 24, .threads = 1,
                                                                       .shading = (illum_shading)mode}, &r), ILLUM_OK);
        assert_int_equal(illum_render(r, s), ILLUM_OK);
        illum_image im;
        illum_renderer_image(r, &im);
        for (int i = 0; i < im.width * im.height; i++) {
            if (im.rgba[4 * i + 3] != 1.0f) continue;
            covered++;
            bad += isnan(im.rgba[4 * i]);
            assert_true(im.rgba[4 * i + 1] == im.rgba[4 * i + 2]); /* G, B: the ambient term alone */
        }
        illum_renderer_destroy(r);
        illum_scene_destroy(s);
    }
    assert_true(covered > 150);
    if (bad)
        fail_msg("%d of %d covered pixels NaN where the light adds nothing "
                 "(bug B4, tests/BUGS-found.md; light.c to_float / light_kernel.h)", bad, covered);
}

/* B5 (tests/BUGS-found.md): one vertex of a triangle 1e20 or more from
 * the eye (orthographic camera, clipped at the far plane and the guard
 * band) — the covered pixels differ from the same triangle with the vertex
 * at 1e6 to 1e10 along the same direction (a sub-pixel change of the
 * clipped shape), and Z leaves [near, far]. Found by fuzz_render. */
static void b5_huge_vertex(void **state) {
    (void)state;
    const float view[16] = {-0.97107172f, -0.00380083616f, -0.238757864f, 0, 0, 0.9998734f, -0.0159171913f, 0,
                            0.238788113f, -0.0154567342f, -0.970948696f, 0, 0.350222528f, 0.443937719f,
                            -3.52565789f, 1};
    const float far[] = {1e6f, 1e10f, 1e20f, 1e34f};
    long cov[4];
    int outside = 0;
    for (int k = 0; k < 4; k++) {
        illum_scene *s;
        assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
        illum_material m = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.5f, 0.5f, 0.5f}, .double_sided = true};
        uint32_t mi;
        assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
        float B = far[k];
        const float pos[9] = {-0.5f, -0.5f, 13.066f, 14.386f, -0.5f, -27.243f, B, B, B};
        illum_mesh mesh = {.positions = pos, .vertex_count = 3, .material = mi};
        assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
        illum_camera cam = {.projection = ILLUM_PROJECTION_ORTHOGRAPHIC, .ymag = 0.5f, .znear = 0.5f, .zfar = 13.878f};
        memcpy(cam.view, view, sizeof view);
        assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = 2, .height = 16, .threads = 1,
                                                                       .shading = ILLUM_SHADING_FLAT,
                                                                       .depth = true}, &r), ILLUM_OK);
        assert_int_equal(illum_render(r, s), ILLUM_OK);
        illum_image im;
        illum_renderer_image(r, &im);
        cov[k] = 0;
        for (int i = 0; i < 32; i++) {
            if (im.rgba[4 * i + 3] != 1.0f) continue;
            cov[k]++;
            outside += !(im.depth[i] >= 0.5f * 0.999f && im.depth[i] <= 13.878f * 1.001f);
        }
        illum_renderer_destroy(r);
        illum_scene_destroy(s);
    }
    assert_true(cov[0] > 10);
    assert_int_equal(cov[0], cov[1]);
    if (cov[2] != cov[0] || cov[3] != cov[0] || outside)
        fail_msg("covered %ld, %ld, %ld, %ld pixels for the far vertex at 1e6, 1e10, 1e20, 1e34; %d pixels "
                 "with Z outside [near, far] (bug B5, tests/BUGS-found.md)", cov[0], cov[1], cov[2], cov[3], outside);
}

/* B4, second part (tests/BUGS-found.md): colour × intensity finite
 * (FLT_MAX × 1) but beyond float once attenuated (d < 1): a point light
 * just behind the surface gives NaN (inf · max(N·L, 0) = inf · 0) where it
 * adds nothing. Found by fuzz_render (render-b4-attenuated-overflow-nan). */
static void b4_attenuated_overflow(void **state) {
    (void)state;
    int bad = 0, covered = 0;
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++) {
        illum_scene *s;
        assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
        uint32_t mi;
        illum_material m = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.5f, 0.5f, 0.5f}, .ks = {0.3f, 0.3f, 0.3f},
                            .shininess = 10};
        assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
        /* left: a triangle just in front of the light (unlit: N·L < 0);
         * right, beside it on the same rows: one beyond it (lit), so that
         * the kernel's batches hold both */
        const float pos[] = {-1.2f, -1, -3, -0.1f, -1, -3, -0.6f, 1, -3,
                             0.1f * 1.4f, -1.4f, -4.2f, 1.2f * 1.4f, -1.4f, -4.2f, 0.6f * 1.4f, 1.4f, -4.2f};
        illum_mesh mesh = {.positions = pos, .vertex_count = 6, .material = mi};
        assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
        illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 1.0f, .znear = 0.5f, .zfar = 10};
        assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1}, NULL, &cam),
                         ILLUM_OK);
        assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
        illum_light l = {.type = ILLUM_LIGHT_POINT, .color = {FLT_MAX, 1, 1}, .intensity = 1,
                         .position = {0, 0, -3.2f}};
        assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&(illum_renderer_desc){.width = 32, .height = 24, .threads = 1,
                                                                       .shading = (illum_shading)mode}, &r), ILLUM_OK);
        assert_int_equal(illum_render(r, s), ILLUM_OK);
        illum_image im;
        illum_renderer_image(r, &im);
        for (int i = 0; i < im.width * im.height; i++) {
            if (im.rgba[4 * i + 3] != 1.0f) continue;
            covered++;
            bad += isnan(im.rgba[4 * i]);
        }
        illum_renderer_destroy(r);
        illum_scene_destroy(s);
    }
    assert_true(covered > 200);
    if (bad)
        fail_msg("%d of %d covered pixels NaN where the light adds nothing "
                 "(bug B4, second part, and B6, tests/BUGS-found.md; light_kernel.h)", bad, covered);
}

/* B4, issue 12 (tests/BUGS-found.md): a point light whose colour ×
 * intensity × attenuation overflows float (FLT_MAX × 1 at d < 1) on a
 * material with zero channels, k_a = k_d = k_s = (0.8, 0, 0): G and B gave
 * NaN (I_i = +inf times k = 0) in the SIMD and scalar kernels, while the
 * reference path is finite. SHADING.md §8: a term whose exact value is 0
 * adds exactly 0, even when another of its factors overflowed — so G and
 * B are exactly 0, and R is not NaN (it may be +inf where the kernel's
 * float I_i overflowed). The geometry keeps the true value finite: a strip
 * 0.5 below the light, x in [0.6, 1.6], so d ≥ 0.78 and
 * C_ref.R ≤ 0.84 · FLT_MAX (n = 32), while d < 1 (I_i beyond float) on about
 * a fifth of it. Every mode, specular model, ISA the CPU has and class;
 * the reference path once a mode. */
static illum_scene *zero_channel_scene(void) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    illum_material m = {.ka = {0.8f, 0, 0}, .kd = {0.8f, 0, 0}, .ks = {0.8f, 0, 0}, .shininess = 32};
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, &m, &mi), ILLUM_OK);
    enum { G = 8 };
    float pos[(G + 1) * (G + 1) * 3], nrm[(G + 1) * (G + 1) * 3];
    uint32_t idx[G * G * 6], n = 0;
    for (int j = 0; j <= G; j++)
        for (int i = 0; i <= G; i++) {
            int v = j * (G + 1) + i;
            pos[3 * v] = 0.6f + (float)i / G, pos[3 * v + 1] = -0.5f + (float)j / G, pos[3 * v + 2] = -3.0f;
            nrm[3 * v] = 0, nrm[3 * v + 1] = 0, nrm[3 * v + 2] = 1;
        }
    for (uint32_t j = 0; j < G; j++)
        for (uint32_t i = 0; i < G; i++) {
            uint32_t a = j * (G + 1) + i, b = a + 1, c = a + G + 1, d = c + 1;
            idx[n++] = a, idx[n++] = b, idx[n++] = d; /* counter-clockwise seen from +Z */
            idx[n++] = a, idx[n++] = d, idx[n++] = c;
        }
    illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx, .vertex_count = (G + 1) * (G + 1),
                       .index_count = n, .material = mi};
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 1.0f, .znear = 0.5f, .zfar = 10};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, 0}, (const float[3]){0, 0, -1}, NULL, &cam),
                     ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    illum_light l = {.type = ILLUM_LIGHT_POINT, .color = {1, 1, 1}, .intensity = FLT_MAX,
                     .position = {0, 0, -2.5f}};
    assert_int_equal(illum_scene_add_light(s, &l), ILLUM_OK);
    return s;
}

static void b4_zero_channel_overflow(void **state) {
    (void)state;
    static const char *const mode_name[] = {"", "flat", "gouraud", "phong"};
    static const char *const class_name[] = {"", "exact", "half", "fast"};
    illum_scene *s = zero_channel_scene();
    int frames = 0, failed = 0;
    for (int mode = ILLUM_SHADING_FLAT; mode <= ILLUM_SHADING_PHONG; mode++)
        for (int spec = ILLUM_SPECULAR_PHONG; spec <= ILLUM_SPECULAR_BLINN; spec++)
            for (int isa = ILLUM_ISA_SCALAR; isa <= ILLUM_ISA_COUNT; isa++) { /* COUNT: the reference */
                bool ref = isa == ILLUM_ISA_COUNT;
                if (ref ? spec != ILLUM_SPECULAR_PHONG : !light_isa_supported((illum_isa)isa)) continue;
                for (int cls = ILLUM_PRECISION_EXACT; cls <= (ref ? ILLUM_PRECISION_EXACT : ILLUM_PRECISION_FAST);
                     cls++) {
                    illum_renderer *r;
                    illum_renderer_desc d = {.width = 96, .height = 72, .threads = 1, .shading = (illum_shading)mode,
                                             .specular = (illum_specular)spec, .reference = ref,
                                             .isa = ref ? ILLUM_ISA_DEFAULT : (illum_isa)isa,
                                             .precision = (illum_precision)cls};
                    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
                    assert_int_equal(illum_render(r, s), ILLUM_OK);
                    illum_image im;
                    illum_renderer_image(r, &im);
                    illum_stats st;
                    illum_renderer_stats(r, &st);
                    int covered = 0, nan = 0, gb = 0, rbad = 0;
                    for (int i = 0; i < im.width * im.height; i++) {
                        const float *px = &im.rgba[4 * i];
                        nan += isnan(px[0]) || isnan(px[1]) || isnan(px[2]) || isnan(px[3]);
                        if (px[3] != 1.0f) continue;
                        covered++;
                        gb += px[1] != 0.0f || px[2] != 0.0f;             /* NaN included */
                        rbad += !(px[0] > 0.0f) || (ref && isinf(px[0])); /* NaN, ≤ 0; the reference finite */
                    }
                    illum_renderer_destroy(r);
                    assert_true(covered > 400);
                    if (!ref && st.isa != (illum_isa)isa)
                        fail_msg("asked for isa %s, the frame ran %s", illum_isa_name((illum_isa)isa),
                                 illum_isa_name(st.isa));
                    frames++;
                    if ((nan || gb || rbad) && ++failed <= 8)
                        printf("b4_zero_channel_overflow: %s %s %s %s: of %d covered pixels, %d with G or B not "
                               "exactly 0, %d with R NaN or not > 0%s; %d pixels with a NaN channel\n",
                               mode_name[mode], spec == ILLUM_SPECULAR_BLINN ? "blinn" : "phong",
                               ref ? "reference" : illum_isa_name((illum_isa)isa), ref ? "" : class_name[cls],
                               covered, gb, rbad, ref ? " or infinite" : "", nan);
                }
            }
    illum_scene_destroy(s);
    printf("b4_zero_channel_overflow: %d of %d frames wrong%s\n", failed, frames, failed > 8 ? " (8 shown)" : "");
    fflush(stdout);
    if (failed)
        fail_msg("%d of %d frames give NaN, or G, B not 0, for a light overflowing float on a material "
                 "(0.8, 0, 0) (bug B4, issue 12, tests/BUGS-found.md; light_kernel.h, light_scalar.c)",
                 failed, frames);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(committed_findings),
        cmocka_unit_test(scenes_and_mutations),
        cmocka_unit_test(random_render_inputs),
        cmocka_unit_test(b3_gouraud_overflow),
        cmocka_unit_test(b4_light_overflow),
        cmocka_unit_test(b5_huge_vertex),
        cmocka_unit_test(b4_attenuated_overflow),
        cmocka_unit_test(b4_zero_channel_overflow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
