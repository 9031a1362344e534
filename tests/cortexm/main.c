/*
 * cortexm — the embedded core on a bare-metal Cortex-M4F (issue 16), and
 * the same program on the host: scenes given in C (the board, spheres-8,
 * and a spot-lit room with vertex colours built through the public API)
 * rendered at 320 × 240 in the three shading modes by the scalar kernel on
 * one thread, each frame converted into an RGB565 framebuffer, and one
 * line per frame with the FNV-1a 64 hashes of the float RGBA plane and of
 * the framebuffer (the Phong frames also as raw files, see dump()).
 * `make test-cortexm` runs it under qemu-system-arm
 * (startup.c, link.ld: no OS, output through semihosting) and natively,
 * and fails unless the lines are the same (SHADING.md §8, Determinism).
 * A last line hashes detmath's sin, cos and tan (src/detmath.h, which
 * the camera, the spot cone and the generator use instead of libm) over
 * many arguments, so a difference there shows on its own; the '#' line
 * under it counts the arguments where this platform's libm (newlib's,
 * glibc's) gives other bits. Lines starting with '#' (memory, time, those
 * counts) are information, not compared.
 *
 * The frames through the public API (include/illum/illum.h) alone, with
 * the kernel CORTEXM_ISA: scalar, or MVE for the Cortex-M55 of
 * `make test-helium` (the same bits: light_mve.c is unfused).
 *
 * First, what the build leaves out (illum.h, "Build options": the
 * Cortex-M core has ILLUM_NO_TEXTURES, ILLUM_NO_REFERENCE and
 * ILLUM_NO_MESSAGES, this program is compiled with the same): asked for,
 * ILLUM_UNSUPPORTED, and no message; what it has, ILLUM_OK and messages.
 */
#include "illum/illum.h"

#include "detmath.h"

#include <math.h>

#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef CORTEXM_ISA
#define CORTEXM_ISA ILLUM_ISA_SCALAR
#endif

enum { W = 320, H = 240, FLOOR_N = 24 };

/* FNV-1a, 64 bits, over n bytes. */
/* FNV-1a of n bytes, going on from h (0xcbf29ce484222325 to start). */
static uint64_t fnv1a_from(uint64_t h, const void *p, size_t n) {
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 0x100000001b3u;
    return h;
}

static uint64_t fnv1a(const void *p, size_t n) {
    return fnv1a_from(0xcbf29ce484222325u, p, n);
}

/* newlib's printf: no %a, and 64-bit integers only in some builds. */
static void print_hash(uint64_t h) {
    printf("%08" PRIx32 "%08" PRIx32, (uint32_t)(h >> 32), (uint32_t)h);
}

static int check(illum_result r, const char *what) {
    if (r != ILLUM_OK) printf("FAIL %s: %s\n", what, illum_result_str(r));
    return r == ILLUM_OK;
}

static void count_message(void *user, illum_log_level level, const char *message) {
    (void)level, (void)message;
    ++*(int *)user;
}

/* The build options' line: fails (false, a FAIL line) unless a texture and
 * a reference renderer are what the options say, and a bad renderer
 * descriptor (width −1) is ILLUM_INVALID_ARGUMENT with one message or,
 * ILLUM_NO_MESSAGES, none. */
static bool options_line(void) {
#ifdef ILLUM_NO_TEXTURES
    const illum_result texture_want = ILLUM_UNSUPPORTED;
#else
    const illum_result texture_want = ILLUM_OK;
#endif
#ifdef ILLUM_NO_REFERENCE
    const illum_result reference_want = ILLUM_UNSUPPORTED;
#else
    const illum_result reference_want = ILLUM_OK;
#endif
#ifdef ILLUM_NO_MESSAGES
    const int messages_want = 0;
#else
    const int messages_want = 1;
#endif
    int messages = 0;
    const illum_logger log = {.fn = count_message, .user = &messages};
    static const uint8_t texel[4] = {255, 128, 0, 255};
    illum_scene *s;
    if (!check(illum_scene_create(&(illum_scene_desc){.logger = log}, &s), "scene")) return false;
    const illum_result texture = illum_scene_add_texture(s, &(illum_texture){.width = 1, .height = 1,
                                                                              .rgba = texel}, NULL);
    illum_scene_destroy(s);
    illum_renderer *r = NULL;
    const illum_result reference = illum_renderer_create(
        &(illum_renderer_desc){.width = 8, .height = 8, .threads = 1, .arena_records = 1024,
                               .reference = true},
        &r);
    illum_renderer_destroy(r);
    messages = 0;
    const illum_result bad = illum_renderer_create(
        &(illum_renderer_desc){.width = -1, .height = 8, .threads = 1, .logger = log}, &r);
    const bool ok = texture == texture_want && reference == reference_want &&
                    bad == ILLUM_INVALID_ARGUMENT && r == NULL && messages == messages_want;
    if (!ok)
        printf("FAIL build options: texture %s, reference %s, width -1 %s with %d messages\n",
               illum_result_str(texture), illum_result_str(reference), illum_result_str(bad),
               messages);
    printf("# build options: textures %s, reference path %s, messages %s\n",
           texture == ILLUM_OK ? "built in" : "left out", reference == ILLUM_OK ? "built in" : "left out",
           messages ? "built in" : "left out");
    return ok;
}

/* A floor of FLOOR_N × FLOOR_N quads at y = 0, x and z in [−2, 2], with a
 * vertex colour that runs from warm (back left) to cool (front right), and
 * a cube of side 1 turned about Y by atan(3/4) (the matrix holds the
 * floats 0.8 and 0.6, no libm), each face its own normal and a colour per
 * corner. A spot light from above and in front,
 * with a soft edge (inner 0.30, outer 0.55 rad) and a range, and a dim
 * directional fill. */
static illum_scene *spot_scene(void) {
    illum_scene *s;
    if (!check(illum_scene_create(&(illum_scene_desc){0}, &s), "scene")) return NULL;
    enum { NV = (FLOOR_N + 1) * (FLOOR_N + 1), NI = 6 * FLOOR_N * FLOOR_N };
    static float pos[3 * NV], nrm[3 * NV], col[3 * NV];
    static uint32_t idx[NI];
    for (int j = 0, v = 0; j <= FLOOR_N; j++)
        for (int i = 0; i <= FLOOR_N; i++, v++) {
            float u = (float)i / FLOOR_N, w = (float)j / FLOOR_N;
            pos[3 * v] = -2.0f + 4.0f * u, pos[3 * v + 1] = 0.0f, pos[3 * v + 2] = -2.0f + 4.0f * w;
            nrm[3 * v] = 0.0f, nrm[3 * v + 1] = 1.0f, nrm[3 * v + 2] = 0.0f;
            col[3 * v] = 1.0f - 0.6f * u, col[3 * v + 1] = 0.5f + 0.4f * w;
            col[3 * v + 2] = 0.3f + 0.7f * u * w;
        }
    for (int j = 0, n = 0; j < FLOOR_N; j++)
        for (int i = 0; i < FLOOR_N; i++) {
            uint32_t a = (uint32_t)(j * (FLOOR_N + 1) + i), b = a + FLOOR_N + 1;
            /* counter-clockwise seen from +Y: a, b, b+1 and a, b+1, a+1 */
            idx[n++] = a, idx[n++] = b, idx[n++] = b + 1;
            idx[n++] = a, idx[n++] = b + 1, idx[n++] = a + 1;
        }
    uint32_t floor_m, cube_m;
    illum_material fm = {.ka = {0.8f, 0.8f, 0.8f}, .kd = {0.8f, 0.8f, 0.8f},
                         .ks = {0.25f, 0.25f, 0.25f}, .shininess = 24};
    illum_material cm = {.ka = {0.9f, 0.9f, 0.9f}, .kd = {0.9f, 0.9f, 0.9f},
                         .ks = {0.5f, 0.5f, 0.5f}, .shininess = 64};
    if (!check(illum_scene_add_material(s, &fm, &floor_m), "material") ||
        !check(illum_scene_add_material(s, &cm, &cube_m), "material"))
        goto fail;
    illum_mesh floor = {.positions = pos, .normals = nrm, .colors = col, .indices = idx,
                        .vertex_count = NV, .index_count = NI, .material = floor_m};
    if (!check(illum_scene_add_mesh(s, &floor), "floor")) goto fail;

    /* The cube: 6 faces × 4 corners, corners counter-clockwise seen from
     * outside (axis a, the other two b, c with b × c = a). */
    static float cp[72], cn[72], cc[72];
    static uint32_t ci[36];
    for (int f = 0; f < 6; f++) {
        int a = f % 3, b = (a + 1) % 3, c = (a + 2) % 3;
        float sgn = f < 3 ? 1.0f : -1.0f;
        static const float corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (int k = 0; k < 4; k++) {
            int v = 4 * f + k;
            float q[3];
            q[a] = 0.5f * sgn;
            q[b] = 0.5f * corner[k][0] * sgn, q[c] = 0.5f * corner[k][1];
            for (int e = 0; e < 3; e++) {
                cp[3 * v + e] = q[e];
                cn[3 * v + e] = e == a ? sgn : 0.0f;
                cc[3 * v + e] = 0.35f + 0.6f * (float)((v * (e + 2) + f) % 5) / 4.0f;
            }
        }
        uint32_t o = (uint32_t)(4 * f);
        uint32_t t[6] = {o, o + 1, o + 2, o, o + 2, o + 3};
        memcpy(&ci[6 * f], t, sizeof t);
    }
    illum_mesh cube = {.positions = cp, .normals = cn, .colors = cc, .indices = ci,
                       .vertex_count = 24, .index_count = 36, .material = cube_m,
                       /* column-major: turn about Y (c 0.8, s 0.6), lift to y = 0.5 */
                       .transform = {0.8f, 0, -0.6f, 0, 0, 1, 0, 0, 0.6f, 0, 0.8f, 0,
                                     0.2f, 0.5f, -0.3f, 1}};
    if (!check(illum_scene_add_mesh(s, &cube), "cube")) goto fail;

    illum_light spot = {.type = ILLUM_LIGHT_SPOT, .color = {1.0f, 0.92f, 0.8f}, .intensity = 6,
                        .position = {-0.8f, 3.0f, 1.6f}, .direction = {0.3f, -1.0f, -0.55f},
                        .range = 9.0f, .inner_cone = 0.30f, .outer_cone = 0.55f};
    illum_light fill = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {0.3f, 0.35f, 0.5f},
                        .intensity = 0.5f, .direction = {0.5f, -0.4f, -1.0f}};
    if (!check(illum_scene_add_light(s, &spot), "spot") ||
        !check(illum_scene_add_light(s, &fill), "fill"))
        goto fail;
    illum_scene_set_ambient(s, (const float[3]){0.03f, 0.03f, 0.04f});
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE, .yfov = 0.9f,
                        .znear = 0.1f, .zfar = 20.0f};
    if (!check(illum_camera_look_at((const float[3]){0.6f, 2.4f, 4.2f},
                                    (const float[3]){0.0f, 0.3f, 0.0f}, NULL, &cam),
               "look_at") ||
        !check(illum_scene_set_camera(s, &cam), "camera"))
        goto fail;
    return s;
fail:
    illum_scene_destroy(s);
    return NULL;
}

typedef struct frame {
    const char *name;
    int scene; /* 0: the board, 1: the spot-lit room */
    illum_shading shading;
    illum_precision precision;
    bool band_local; /* one band's planes at a time: the frame before's bits */
} frame;

static const frame frames[] = {
    {"board-flat-half", 0, ILLUM_SHADING_FLAT, ILLUM_PRECISION_HALF, false},
    {"board-gouraud-half", 0, ILLUM_SHADING_GOURAUD, ILLUM_PRECISION_HALF, false},
    {"board-phong-half", 0, ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF, false},
    {"board-phong-half-bands", 0, ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF, true},
    {"board-phong-exact", 0, ILLUM_SHADING_PHONG, ILLUM_PRECISION_EXACT, false},
    {"spot-flat-half", 1, ILLUM_SHADING_FLAT, ILLUM_PRECISION_HALF, false},
    {"spot-gouraud-half", 1, ILLUM_SHADING_GOURAUD, ILLUM_PRECISION_HALF, false},
    {"spot-phong-half", 1, ILLUM_SHADING_PHONG, ILLUM_PRECISION_HALF, false},
};

/* detmath over N arguments of each kind: uniform in [−2π, 2π] and in
 * [−2^20, 2^20] (a fixed xorshift sequence), and beyond. */
static void detmath_line(void) {
    enum { N = 4000 };
    static double (*const det[3])(double) = {detmath_sin, detmath_cos, detmath_tan};
    static double (*const lib[3])(double) = {sin, cos, tan};
    uint64_t h = 0xcbf29ce484222325u, x = 0x9e3779b97f4a7c15u;
    long differ[3] = {0, 0, 0}, n = 0;
    for (int i = 0; i < 3 * N; i++, n++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double u = (double)(x >> 11) * 0x1p-53 * 2.0 - 1.0;
        double a = i < N ? u * 6.283185307179586 : i < 2 * N ? u * 0x1p20 : u * 0x1p40;
        for (int f = 0; f < 3; f++) {
            double v = det[f](a), w = lib[f](a);
            h = (h ^ fnv1a(&v, sizeof v)) * 0x100000001b3u;
            differ[f] += i < 2 * N && memcmp(&v, &w, sizeof v) != 0;
        }
    }
    printf("%-20s sin,cos,tan ", "detmath");
    print_hash(h);
    printf(" over %ld arguments\n# libm here gives other bits than detmath for %ld, %ld, %ld "
           "of the %d arguments below 2^20 (sin, cos, tan)\n",
           n, differ[0], differ[1], differ[2], 2 * N);
}

/* The framebuffer as raw RGB565 (the host's byte order) in the current
 * folder — through semihosting on the board — for rgb565_png.py. */
static void dump(const char *name, const uint16_t *fb) {
#if defined(__arm__)
    const char *who = "cortexm";
#else
    const char *who = "host";
#endif
    char path[96];
    snprintf(path, sizeof path, "%s-%s.rgb565", who, name);
    FILE *f = fopen(path, "wb");
    if (!f) return;
    fwrite(fb, sizeof *fb, (size_t)W * H, f);
    fclose(f);
}

/* band_local's bands, top to bottom: into the framebuffer, and hashed as
 * the whole float image is. */
typedef struct band_sink {
    uint16_t *fb;
    uint64_t h;
    bool ok;
} band_sink;

static void to_display(void *user, const illum_image *band, int y0, int y1) {
    band_sink *s = user;
    s->h = fnv1a_from(s->h, band->rgba, sizeof(float) * 4 * (size_t)W * (size_t)(y1 - y0));
    s->ok = s->ok && check(illum_image_convert(band, 0, y1 - y0, ILLUM_PIXEL_FORMAT_RGB565, NULL,
                                               false, s->fb + (size_t)y0 * W, 2 * W),
                           "convert");
}

static unsigned long ms_since(clock_t t0) {
    return (unsigned long)((clock() - t0) * 1000 / CLOCKS_PER_SEC);
}

int main(void) {
    static uint16_t fb[W * H]; /* the display's framebuffer */
    illum_scene *scenes[2] = {NULL, NULL};
    int ok = options_line() && check(illum_scene_generate("spheres-8", &(illum_scene_desc){0}, &scenes[0]),
                   "spheres-8") &&
             (scenes[1] = spot_scene()) != NULL;
    uint64_t last[2] = {0, 0}; /* the frame before's hashes */
    for (size_t i = 0; ok && i < sizeof frames / sizeof frames[0]; i++) {
        const frame *f = &frames[i];
        band_sink sink = {.fb = fb, .h = 0xcbf29ce484222325u, .ok = true};
        illum_renderer_desc d = {.width = W, .height = H, .shading = f->shading,
                                 .precision = f->precision, .isa = CORTEXM_ISA,
                                 .threads = 1, .arena_records = f->band_local ? 256 : 4096,
                                 .band_fn = f->band_local ? to_display : NULL, .band_user = &sink,
                                 .band_local = f->band_local};
        illum_footprint fp;
        illum_renderer *r;
        if (!(ok = check(illum_renderer_footprint(&d, scenes[f->scene], &fp), "footprint") &&
                   check(illum_renderer_create(&d, &r), "renderer")))
            break;
        clock_t t0 = clock();
        ok = check(illum_render(r, scenes[f->scene]), f->name);
        unsigned long ms = ms_since(t0);
        illum_image img;
        illum_renderer_image(r, &img);
        if (!f->band_local)
            ok = ok && check(illum_image_convert(&img, 0, H, ILLUM_PIXEL_FORMAT_RGB565, NULL, false,
                                                 fb, 2 * W),
                             "convert");
        ok = ok && sink.ok;
        if (ok) {
            illum_stats st;
            illum_renderer_stats(r, &st);
            const uint64_t h[2] = {f->band_local ? sink.h : fnv1a(img.rgba, sizeof(float) * 4 * W * H),
                                   fnv1a(fb, sizeof fb)};
            printf("%-20s rgba32f ", f->name);
            print_hash(h[0]);
            printf(" rgb565 ");
            print_hash(h[1]);
            if (f->band_local && (h[0] != last[0] || h[1] != last[1])) {
                printf("\n%s: not the bits of the frame before\n", f->name);
                ok = false;
            }
            last[0] = h[0], last[1] = h[1];
            if (f->shading == ILLUM_SHADING_PHONG && f->precision == ILLUM_PRECISION_HALF)
                dump(f->name, fb);
            printf("\n# %s: kernel %s, %lu ms, renderer %lu bytes (%lu per pixel)\n", f->name,
                   st.kernel ? st.kernel : "?", ms, (unsigned long)fp.total,
                   (unsigned long)fp.bytes_per_pixel);
        }
        illum_renderer_destroy(r);
    }
    if (ok) detmath_line();
    illum_scene_destroy(scenes[0]);
    illum_scene_destroy(scenes[1]);
#if defined(__arm__)
    size_t cortexm_heap_used(void); /* startup.c */
    printf("# heap (sbrk) high-water mark: %lu bytes, all frames\n", (unsigned long)cortexm_heap_used());
#endif
    printf("%s\n", ok ? "done" : "FAILED");
    return ok ? 0 : 1;
}
