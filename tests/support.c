/* Helpers shared by the tests (support.h). */
#define _XOPEN_SOURCE 700 /* realpath, mkdtemp */
#include "support.h"
#include "light.h"
#include "render.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

uint32_t support_uv_sphere(int S, const double c[3], double r, float *pos, float *nrm,
                           uint32_t *idx) {
    const double pi = 3.14159265358979323846;
    uint32_t row = (uint32_t)(2 * S + 1), v = 0, n = 0;
    for (int k = 0; k <= S; k++) {
        double t = pi * k / S;
        for (int l = 0; l <= 2 * S; l++, v++) {
            double p = 2.0 * pi * l / (2 * S);
            double u[3] = {sin(t) * cos(p), cos(t), -sin(t) * sin(p)};
            for (int a = 0; a < 3; a++) {
                pos[3 * v + a] = (float)(c[a] + r * u[a]);
                nrm[3 * v + a] = (float)u[a];
            }
        }
    }
    for (uint32_t k = 0; k < (uint32_t)S; k++)
        for (uint32_t l = 0; l < 2 * (uint32_t)S; l++) {
            uint32_t a = k * row + l, b = (k + 1) * row + l, cc = b + 1, d = a + 1;
            if (k != (uint32_t)S - 1) idx[n++] = a, idx[n++] = b, idx[n++] = cc;
            if (k != 0) idx[n++] = a, idx[n++] = cc, idx[n++] = d;
        }
    return n;
}

illum_scene *support_sphere_scene(int S, const illum_material *m, const float transform[16],
                                  double dist, int rotate) {
    illum_scene *s;
    assert_int_equal(illum_scene_create(NULL, &s), ILLUM_OK);
    size_t nv = (size_t)(S + 1) * (2 * S + 1);
    float *pos = malloc(nv * 3 * sizeof(float)), *nrm = malloc(nv * 3 * sizeof(float));
    uint32_t *idx = malloc((size_t)12 * S * S * sizeof(uint32_t));
    assert_non_null(pos), assert_non_null(nrm), assert_non_null(idx);
    uint32_t ni = support_uv_sphere(S, (const double[3]){0, 0, 0}, 1.0, pos, nrm, idx);
    for (uint32_t i = 0; i < ni; i += 3)
        for (int k = 0; k < rotate; k++) {
            uint32_t first = idx[i];
            idx[i] = idx[i + 1], idx[i + 1] = idx[i + 2], idx[i + 2] = first;
        }
    uint32_t mi;
    assert_int_equal(illum_scene_add_material(s, m, &mi), ILLUM_OK);
    illum_mesh mesh = {.positions = pos, .normals = nrm, .indices = idx,
                       .vertex_count = (uint32_t)nv, .index_count = ni, .material = mi};
    if (transform) memcpy(mesh.transform, transform, sizeof mesh.transform);
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    free(pos), free(nrm), free(idx);

    illum_light sun = {.type = ILLUM_LIGHT_DIRECTIONAL, .color = {1, 1, 1}, .intensity = 0.8f,
                       .direction = {0.57735027f, -0.57735027f, -0.57735027f}};
    illum_light key = {.type = ILLUM_LIGHT_POINT, .color = {1.0f, 0.9f, 0.8f}, .intensity = 60,
                       .position = {4, 4, 6}};
    illum_light spot = {.type = ILLUM_LIGHT_SPOT, .color = {0.3f, 0.4f, 1.0f}, .intensity = 20,
                        .position = {-5, -2, 5}, .direction = {0.6f, 0.24f, -0.6f},
                        .inner_cone = 0.2f, .outer_cone = 0.5f, .range = 30.0f};
    assert_int_equal(illum_scene_add_light(s, &sun), ILLUM_OK);
    assert_int_equal(illum_scene_add_light(s, &key), ILLUM_OK);
    assert_int_equal(illum_scene_add_light(s, &spot), ILLUM_OK);
    illum_camera cam = {.projection = ILLUM_PROJECTION_PERSPECTIVE,
                        .yfov = (float)(40.0 * 3.14159265358979323846 / 180.0), .znear = 0.1f, .zfar = 100.0f};
    assert_int_equal(illum_camera_look_at((const float[3]){0, 0, (float)dist},
                                          (const float[3]){0, 0, 0}, NULL, &cam), ILLUM_OK);
    assert_int_equal(illum_scene_set_camera(s, &cam), ILLUM_OK);
    return s;
}

illum_renderer *support_render(const illum_scene *scene, const illum_renderer_desc *desc) {
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(desc, &r), ILLUM_OK);
    assert_int_equal(render_keep_ids(r), ILLUM_OK);
    assert_int_equal(illum_render(r, scene), ILLUM_OK);
    return r;
}

void support_log_fn(void *user, illum_log_level level, const char *message) {
    support_log *l = user;
    assert_non_null(l);
    assert_non_null(message);
    if (!message[0] || strchr(message, '\n')) fail_msg("log message not one non-empty line: \"%s\"", message);
    l->count++;
    if (level == ILLUM_LOG_ERROR || level == ILLUM_LOG_DEFAULT) {
        l->errors++;
        snprintf(l->last_error, sizeof l->last_error, "%s", message);
    } else if (level == ILLUM_LOG_WARNING) {
        l->warnings++;
    } else {
        l->infos++;
    }
    l->level = level;
    snprintf(l->last, sizeof l->last, "%s", message);
    size_t n = strlen(l->text);
    snprintf(l->text + n, sizeof l->text - n, "%s\n", message);
}

bool support_ray_hits(double v[3][3], double px, double py, double ty, double a, int w,
                      int h, double near, double far) {
    /* Möller–Trumbore with the ray direction d (d.z = −1, so t = −z) */
    double d[3] = {(2.0 * px / w - 1.0) * ty * a, (1.0 - 2.0 * py / h) * ty, -1.0};
    double e1[3], e2[3], pv[3], tv[3], qv[3];
    for (int k = 0; k < 3; k++) e1[k] = v[1][k] - v[0][k], e2[k] = v[2][k] - v[0][k];
    pv[0] = d[1] * e2[2] - d[2] * e2[1], pv[1] = d[2] * e2[0] - d[0] * e2[2], pv[2] = d[0] * e2[1] - d[1] * e2[0];
    double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
    if (fabs(det) < 1e-12) return false;
    for (int k = 0; k < 3; k++) tv[k] = -v[0][k];
    double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
    qv[0] = tv[1] * e1[2] - tv[2] * e1[1], qv[1] = tv[2] * e1[0] - tv[0] * e1[2], qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
    double vv = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
    double t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
    return u >= 0 && vv >= 0 && u + vv <= 1 && t >= near && (far == 0.0 || t <= far);
}

void support_random_transform(uint64_t *rng, const float t[3], float out[16]) {
    double q[4], len = 0.0;
    do {
        len = 0.0;
        for (int i = 0; i < 4; i++) {
            q[i] = 2.0 * support_rand(rng) - 1.0;
            len += q[i] * q[i];
        }
    } while (len > 1.0 || len < 1e-3);
    len = sqrt(len);
    double w = q[0] / len, x = q[1] / len, y = q[2] / len, z = q[3] / len;
    double m[16] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y), 0,
                    2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x), 0,
                    2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y), 0,
                    t[0], t[1], t[2], 1};
    for (int i = 0; i < 16; i++) out[i] = (float)m[i];
}

int support_cli_open(const char *tag, char dir[256], char prog[1024]) {
    const char *p = getenv("ILLUM");
    if (!p) p = "build/illum";
    if (!realpath(p, prog)) {
        fprintf(stderr, "test: %s not found (set ILLUM)\n", p);
        return -1;
    }
    snprintf(dir, 256, "/tmp/illum-%s-XXXXXX", tag);
    return mkdtemp(dir) ? 0 : -1;
}

int support_cli_close(const char *dir) {
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "chmod -R u+rwx %s; rm -rf %s", dir, dir);
    return system(cmd) == 0 ? 0 : -1;
}

unsigned char *support_read_file(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) fail_msg("cannot read %s", path);
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)len + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)len, f), (size_t)len);
    fclose(f);
    *n = (size_t)len;
    return b;
}

void support_temp_dir(const char *tag, char *buf, size_t size) {
    snprintf(buf, size, "/tmp/illum_test_%s_XXXXXX", tag);
    assert_non_null(mkdtemp(buf));
}

int support_count_entries(const char *dir) {
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

void support_remove_dir(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    char path[4096];
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (rmdir(path) != 0) unlink(path);
    }
    closedir(d);
    rmdir(dir);
}

bool support_exists(const char *path) {
    struct stat st;
    return stat(path, &st) == 0;
}

const char *support_input_path(const char *env, const char *fallback) {
    const char *v = getenv(env);
    return v && *v ? v : fallback;
}

bool support_require_ext(void) {
    const char *v = getenv("ILLUM_REQUIRE_EXT");
    return v && !strcmp(v, "1");
}

void support_need(const char *path, support_input kind, const char *hint) {
    if (support_exists(path)) return;
    const char *h = hint ? hint : "";
    if (kind == SUPPORT_COMMITTED)
        fail_msg("%s not found: a file of the repository (run from its root) %s", path, h);
    if (support_require_ext())
        fail_msg("%s not found, and ILLUM_REQUIRE_EXT=1 requires it %s", path, h);
    printf("SKIPPED: %s not found %s; with ILLUM_REQUIRE_EXT=1 this fails\n", path, h);
    fflush(stdout);
    skip();
}

void support_program(char prog[1024]) {
    const char *p = support_input_path("ILLUM", "build/illum");
    support_need(p, SUPPORT_EXTERNAL, "(set ILLUM, as make check does)");
    if (!realpath(p, prog)) fail_msg("%s: cannot resolve the path", p);
}

void support_bound(const light_env *env, const light_point_d *pt, illum_precision cls, double out[3]) {
    double eM = 0x1p-12, eS = 0x1p-18;
    if (cls == ILLUM_PRECISION_EXACT) eM = 0x1p-20, eS = 0x1p-20;
    if (cls == ILLUM_PRECISION_FAST) eM = 0x1p-8, eS = 0x1p-14;
    double M[3], S[3], n;
    light_ref_bounds(env, pt, M, S, &n);
    double extra[3] = {0, 0, 0}; /* Σ_i I_i (k_d + k_s) · (cone and window factors) */
    for (int k = 0; k < env->count; k++) {
        const light_src_d *l = &env->lights_d[k];
        if (l->type == ILLUM_LIGHT_DIRECTIONAL || (l->inv_range <= 0.0 && l->type != ILLUM_LIGHT_SPOT))
            continue;
        /* I_i as light_ref.c has it (SHADING.md §3) */
        double D[3] = {l->pos[0] - pt->p[0], l->pos[1] - pt->p[1], l->pos[2] - pt->p[2]};
        double d2 = D[0] * D[0] + D[1] * D[1] + D[2] * D[2];
        if (!(d2 >= 1e-16)) continue;
        double d = sqrt(d2), att = 1.0 / fmax(d2, 1e-8), f = 0.0;
        if (l->inv_range > 0.0) {
            double q = d * l->inv_range, q4 = q * q * q * q;
            att *= fmin(fmax(1.0 - q4, 0.0), 1.0);
            f += 4.0 * q4;
        }
        if (l->type == ILLUM_LIGHT_SPOT) {
            double cos_t = -(D[0] * l->dir[0] + D[1] * l->dir[1] + D[2] * l->dir[2]) / d;
            double t = fmin(fmax((cos_t - l->cos_outer) * l->inv_cone, 0.0), 1.0);
            att *= t * t;
            f += l->inv_cone; /* 1 / max(cos i − cos o, 1e-3) */
        }
        for (int c = 0; c < 3; c++)
            extra[c] += fabs(l->rgb[c] * att) * (fabs(pt->kd[c]) + fabs(pt->ks[c])) * f;
    }
    for (int c = 0; c < 3; c++) out[c] = eM * (M[c] + extra[c]) + eS * n * S[c];
}
