/*
 * scene_gen — the procedural scenes of BENCH.md, built through the scene C
 * API: spheres-S (the 8 × 8 "Phong examples" board) and overdraw-L.
 * Every number is computed in double and rounded once to float32, as the
 * peers' generator does, so the same triangles reach every renderer.
 */
#include "scene.h"
#include "detmath.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define IMAGE_ASPECT (16.0 / 9.0)

static const float BOARD_KD[3] = {0.60f, 0.25f, 0.20f};

static void board_material(int i, int j, illum_material *m) {
    float ks = (float)((j + 1) / 10.0); /* 0.1 + 0.1 j, as a clean decimal */
    *m = (illum_material){.shininess = (float)ldexp(1.0, i + 1)};
    for (int c = 0; c < 3; c++) {
        m->ka[c] = m->kd[c] = BOARD_KD[c];
        m->ks[c] = ks;
    }
}

/* The three lights and the ambient of BENCH.md. */
static illum_result add_bench_lights(illum_scene *s) {
    double to_light[3] = {-1.0, 1.0, 1.0}, len = sqrt(3.0);
    illum_light sun = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 0.8f};
    for (int c = 0; c < 3; c++) sun.direction[c] = (float)(-to_light[c] / len);
    illum_light key = {.type = ILLUM_LIGHT_POINT, .color = {1.0f, 0.9f, 0.8f},
                       .intensity = 60.0f, .position = {4, 4, 6}};
    illum_light fill = {.type = ILLUM_LIGHT_POINT, .color = {0.3f, 0.4f, 1.0f},
                        .intensity = 20.0f, .position = {-5, -2, 5}};
    illum_result r = illum_scene_add_light(s, &sun);
    if (r == ILLUM_OK) r = illum_scene_add_light(s, &key);
    if (r == ILLUM_OK) r = illum_scene_add_light(s, &fill);
    illum_scene_set_ambient(s, (const float[3]){0.05f, 0.05f, 0.05f});
    return r;
}

static illum_result set_camera(illum_scene *s, double yfov_deg, float z_eye, float znear,
                               float zfar) {
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE,
                        .yfov = (float)(yfov_deg * (ILLUM_PI / 180.0)),
                        .znear = znear, .zfar = zfar};
    for (int i = 0; i < 16; i++) cam.view[i] = (i % 5 == 0) ? 1.0f : 0.0f;
    cam.view[14] = -z_eye;
    return illum_scene_set_camera(s, &cam);
}

static illum_result gen_spheres(illum_scene *s, int S) {
    const double r = 0.45;
    uint32_t row = (uint32_t)(2 * S + 1), nv = (uint32_t)(S + 1) * row;
    uint32_t ntri = 4u * (uint32_t)S * (uint32_t)(S - 1);
    double *dirs = malloc(sizeof(double) * 3 * nv);
    float *pos = malloc(sizeof(float) * 3 * nv), *nrm = malloc(sizeof(float) * 3 * nv);
    uint32_t *idx = malloc(sizeof(uint32_t) * 3 * ntri);
    illum_result res = ILLUM_OUT_OF_MEMORY;
    if (!dirs || !pos || !nrm || !idx) goto done;

    for (int k = 0, v = 0; k <= S; k++) {
        double t = ILLUM_PI * k / S, st = detmath_sin(t), ct = detmath_cos(t);
        for (int l = 0; l <= 2 * S; l++, v++) {
            double p = 2.0 * ILLUM_PI * l / (2 * S);
            double *u = &dirs[3 * v];
            u[0] = st * detmath_cos(p), u[1] = ct, u[2] = -st * detmath_sin(p);
            for (int c = 0; c < 3; c++) nrm[3 * v + c] = (float)u[c];
        }
    }
    uint32_t n = 0;
    for (uint32_t k = 0; k < (uint32_t)S; k++)
        for (uint32_t l = 0; l < 2 * (uint32_t)S; l++) {
            uint32_t a = k * row + l, b = (k + 1) * row + l, c = b + 1, d = a + 1;
            if (k != (uint32_t)S - 1) idx[n++] = a, idx[n++] = b, idx[n++] = c;
            if (k != 0) idx[n++] = a, idx[n++] = c, idx[n++] = d;
        }

    for (int j = 0; j < 8; j++)
        for (int i = 0; i < 8; i++) {
            double centre[3] = {(i - 3.5) * 1.0, (j - 3.5) * 1.0, 0.0};
            for (uint32_t v = 0; v < nv; v++)
                for (int c = 0; c < 3; c++)
                    pos[3 * v + c] = (float)(centre[c] + r * dirs[3 * v + c]);
            illum_material m;
            board_material(i, j, &m);
            uint32_t mi;
            if ((res = illum_scene_add_material(s, &m, &mi)) != ILLUM_OK) goto done;
            illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx,
                               .vertex_count = nv, .index_count = n, .material = mi};
            if ((res = illum_scene_add_mesh(s, &mesh)) != ILLUM_OK) goto done;
        }
    if ((res = add_bench_lights(s)) == ILLUM_OK) res = set_camera(s, 40.0, 14.0f, 0.1f, 100.0f);
done:
    free(dirs), free(pos), free(nrm), free(idx);
    return res;
}

static illum_result gen_overdraw(illum_scene *s, int L) {
    uint32_t nv = 4u * (uint32_t)L, ni = 6u * (uint32_t)L;
    float *pos = malloc(sizeof(float) * 3 * nv), *nrm = malloc(sizeof(float) * 3 * nv);
    uint32_t *idx = malloc(sizeof(uint32_t) * ni);
    illum_result res = ILLUM_OUT_OF_MEMORY;
    if (!pos || !nrm || !idx) goto done;
    uint32_t v = 0, n = 0;
    for (int m = L - 1; m >= 0; m--) { /* farthest first */
        double z = -1.0 - 0.01 * m, h = -z, a = h * IMAGE_ASPECT;
        const double corner[4][2] = {{-a, -h}, {a, -h}, {a, h}, {-a, h}};
        for (int q = 0; q < 4; q++) {
            float *p = &pos[3 * (v + (uint32_t)q)], *nn = &nrm[3 * (v + (uint32_t)q)];
            p[0] = (float)corner[q][0], p[1] = (float)corner[q][1], p[2] = (float)z;
            nn[0] = 0.0f, nn[1] = 0.0f, nn[2] = 1.0f;
        }
        const uint32_t quad[6] = {0, 1, 2, 0, 2, 3};
        for (int q = 0; q < 6; q++) idx[n++] = v + quad[q];
        v += 4;
    }
    illum_material mat;
    board_material(7, 7, &mat);
    uint32_t mi;
    if ((res = illum_scene_add_material(s, &mat, &mi)) != ILLUM_OK) goto done;
    illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx,
                       .vertex_count = nv, .index_count = ni, .material = mi};
    if ((res = illum_scene_add_mesh(s, &mesh)) != ILLUM_OK) goto done;
    if ((res = add_bench_lights(s)) == ILLUM_OK) res = set_camera(s, 90.0, 0.0f, 0.5f, 100.0f);
done:
    free(pos), free(nrm), free(idx);
    return res;
}

/* "prefix-N" with N a decimal in [lo, hi]: N, else 0. */
static int parse_name(const char *name, const char *prefix, int lo, int hi) {
    size_t len = strlen(prefix);
    if (strncmp(name, prefix, len) != 0 || name[len] != '-') return 0;
    const char *digits = name + len + 1;
    if (*digits < '1' || *digits > '9') return 0;
    char *end;
    long v = strtol(digits, &end, 10);
    return (*end == '\0' && v >= lo && v <= hi) ? (int)v : 0;
}

illum_result illum_scene_generate(const char *name, const illum_scene_desc *desc,
                                  illum_scene **out) {
    assert(name && out); /* desc may be NULL */
    *out = NULL;
    int S = parse_name(name, "spheres", 2, 1024), L = parse_name(name, "overdraw", 1, 4096);
    if (!S && !L) {
        illum_log(desc ? &desc->logger : NULL, ILLUM_LOG_ERROR,
                  "%s: no such built-in scene (spheres-S with S = 2 … 1024, "
                  "overdraw-L with L = 1 … 4096)", name);
        return ILLUM_NOT_FOUND;
    }
    illum_scene *s;
    illum_result r = illum_scene_create(desc, &s);
    if (r != ILLUM_OK) return r;
    r = S ? gen_spheres(s, S) : gen_overdraw(s, L);
    if (r != ILLUM_OK) {
        illum_scene_destroy(s);
        return r;
    }
    *out = s;
    return ILLUM_OK;
}
