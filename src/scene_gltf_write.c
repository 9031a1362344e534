/*
 * scene_gltf_write — a scene out as glTF 2.0 (.gltf JSON + one .bin), by
 * hand, in C. Stage: scene (the inverse of scene_gltf.cpp).
 *
 * In:  an illum_scene (scene.h). Out: PATH (JSON) and its buffer beside it
 *      (PATH with .gltf replaced by .bin), each written to a temporary file
 *      and renamed, so a failure leaves neither.
 *
 * What the importer reads back is the same scene, bit for bit:
 *   - every float is written with %.9g (enough to round-trip a float32) or
 *     kept in the .bin; the camera matrix, computed in double, with %.17g;
 *   - one root node per mesh, its transform as a matrix; a mesh whose
 *     transform mirrors (det < 0) gets two indices of each triangle swapped,
 *     which the importer swaps back (glTF's winding rule);
 *   - lights as KHR_lights_punctual nodes: the node's −Z column is the
 *     light's direction exactly (a matrix, not a quaternion, so no rounding),
 *     its translation the position;
 *   - the camera as a node whose matrix is the inverse of the (rigid) view,
 *     in double, and the view itself in the node's extras.illum.view (the
 *     importer uses it while it matches the node: inverting the inverse is
 *     not always the same floats);
 *   - materials as extras.illum {ka, kd, ks, shininess, emissive} (SHADING.md §4:
 *     they win over the PBR factors, which are only an approximation for
 *     other viewers); the ambient as the scene's extras.illum.ambient;
 *   - vertex colours as COLOR_0 (VEC3 float).
 * Identical normal and index arrays of different meshes share one accessor
 * (the 64 spheres of spheres-S share theirs), found by hash and compare.
 */
#include "scene.h"

#include <assert.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* One accessor of the .bin. */
typedef struct wr_array {
    const void *data;  /* the bytes to write (host floats / uint32) */
    uint64_t bytes, offset, hash;
    uint32_t count;    /* elements */
    int kind;          /* 0 positions, 1 normals, 2 indices, 3 colours */
    size_t mesh;       /* the mesh it came from (positions: min/max) */
} wr_array;

/* Per written mesh: its accessors. */
typedef struct wr_mesh {
    size_t mesh;
    size_t pos, nrm, idx, col; /* accessor indices; nrm, col = SIZE_MAX: none */
    uint32_t *swapped;    /* owned: mirrored meshes' indices */
} wr_mesh;

static uint64_t fnv1a(const void *p, uint64_t n) {
    const unsigned char *b = p;
    uint64_t h = 1469598103934665603ull;
    for (uint64_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

static bool finite_n(const float *v, int n) {
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return false;
    return true;
}

static double det3f(const float *m) {
    return (double)m[0] * ((double)m[5] * m[10] - (double)m[9] * m[6]) -
           (double)m[4] * ((double)m[1] * m[10] - (double)m[9] * m[2]) +
           (double)m[8] * ((double)m[1] * m[6] - (double)m[5] * m[2]);
}

static bool is_identity(const float *m) {
    for (int i = 0; i < 16; i++)
        if (m[i] != ((i % 5 == 0) ? 1.0f : 0.0f)) return false;
    return true;
}

/* Little-endian 32-bit words, whatever the host. */
static bool write_words(FILE *f, const void *src, uint64_t bytes) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    const unsigned char *s = src;
    unsigned char buf[65536];
    while (bytes) {
        size_t n = bytes < sizeof buf ? (size_t)bytes : sizeof buf;
        for (size_t i = 0; i < n; i += 4)
            for (int k = 0; k < 4; k++) buf[i + (size_t)k] = s[i + 3 - (size_t)k];
        if (fwrite(buf, 1, n, f) != n) return false;
        s += n;
        bytes -= n;
    }
    return true;
#else
    return fwrite(src, 1, (size_t)bytes, f) == bytes;
#endif
}

/* Opens a temporary file beside target (target.XXXXXX). */
static FILE *open_temp(const char *target, char **tmp_path) {
    size_t n = strlen(target);
    char *t = malloc(n + 8);
    if (!t) return NULL;
    memcpy(t, target, n);
    memcpy(t + n, ".XXXXXX", 8);
    int fd = mkstemp(t);
    if (fd < 0) {
        free(t);
        return NULL;
    }
    (void)fchmod(fd, 0644); /* mkstemp's 0600 would stay after the rename */
    FILE *f = fdopen(fd, "wb");
    if (!f) {
        close(fd);
        unlink(t);
        free(t);
        return NULL;
    }
    *tmp_path = t;
    return f;
}

/* The .bin beside path: "x.gltf" → "x.bin", anything else → "….bin" appended. */
static char *bin_path_for(const char *path) {
    size_t n = strlen(path);
    bool gltf = n >= 5 && strcmp(path + n - 5, ".gltf") == 0;
    size_t stem = gltf ? n - 5 : n;
    char *b = malloc(stem + 5);
    if (!b) return NULL;
    memcpy(b, path, stem);
    memcpy(b + stem, ".bin", 5);
    return b;
}

/* The file name of path as a URI reference (percent-encoded). */
static void write_uri(FILE *f, const char *path) {
    const char *name = strrchr(path, '/');
    name = name ? name + 1 : path;
    for (const unsigned char *c = (const unsigned char *)name; *c; c++) {
        bool plain = (*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') ||
                     (*c >= '0' && *c <= '9') || *c == '-' || *c == '.' || *c == '_' || *c == '~';
        if (plain) fputc(*c, f);
        else fprintf(f, "%%%02X", *c);
    }
}

/* A float that reads back as the same float: %.9g, and "-0.0" for −0 (a
 * JSON reader takes "-0" for the integer 0). */
static void write_vec(FILE *f, const float *v, int n) {
    fputc('[', f);
    for (int i = 0; i < n; i++) {
        if (i) fputc(',', f);
        if (v[i] == 0.0f && signbit(v[i])) fputs("-0.0", f);
        else fprintf(f, "%.9g", (double)v[i]);
    }
    fputc(']', f);
}

/* The accessors of the .bin, with a hash table (open addressing) to find
 * an identical normal or index array. */
typedef struct wr_plan {
    wr_array *arrays;
    size_t count;
    size_t *table; /* array index + 1, 0 = empty */
    size_t mask;
    uint64_t bin_len;
} wr_plan;

/* Adds an array, or finds an identical one; returns its accessor index. */
static size_t add_array(wr_plan *p, const void *data, uint64_t bytes, uint32_t elems, int kind,
                        size_t mesh) {
    uint64_t h = fnv1a(data, bytes) ^ (uint64_t)kind;
    size_t slot = (size_t)h & p->mask;
    if (kind != 0) /* positions differ from mesh to mesh: not shared */
        for (; p->table[slot]; slot = (slot + 1) & p->mask) {
            const wr_array *a = &p->arrays[p->table[slot] - 1];
            if (a->kind == kind && a->hash == h && a->bytes == bytes &&
                memcmp(a->data, data, (size_t)bytes) == 0)
                return p->table[slot] - 1;
        }
    p->arrays[p->count] = (wr_array){.data = data, .bytes = bytes, .offset = p->bin_len,
                                     .hash = h, .count = elems, .kind = kind, .mesh = mesh};
    p->bin_len += bytes; /* every array is a multiple of 4 bytes: all stay aligned */
    if (kind != 0) p->table[slot] = p->count + 1;
    return p->count++;
}

static bool scene_values_ok(const illum_scene *s, const illum_logger *log) {
    for (size_t i = 0; i < s->material_count; i++) {
        const illum_material *m = &s->materials[i];
        if (!finite_n(m->ka, 3) || !finite_n(m->kd, 3) || !finite_n(m->ks, 3) ||
            !finite_n(m->emissive, 3) || !isfinite(m->shininess)) {
            illum_log(log, ILLUM_LOG_ERROR, "write glTF: material %zu has a non-finite value", i);
            return false;
        }
    }
    for (size_t i = 0; i < s->light_count; i++) {
        const illum_light *l = &s->lights[i];
        if (!finite_n(l->color, 3) || !finite_n(l->position, 3) || !finite_n(l->direction, 3) ||
            !isfinite(l->intensity) || !isfinite(l->range) || !isfinite(l->inner_cone) ||
            !isfinite(l->outer_cone)) {
            illum_log(log, ILLUM_LOG_ERROR, "write glTF: light %zu has a non-finite value", i);
            return false;
        }
    }
    for (size_t i = 0; i < s->mesh_count; i++)
        if (!finite_n(s->meshes[i].transform, 16)) {
            illum_log(log, ILLUM_LOG_ERROR, "write glTF: mesh %zu has a non-finite transform", i);
            return false;
        }
    if (!finite_n(s->ambient, 3)) {
        illum_log(log, ILLUM_LOG_ERROR, "write glTF: the ambient is not finite");
        return false;
    }
    return true;
}

/* A light node: −Z along the light's direction, at its position. */
static void write_light_node(FILE *f, const illum_light *l, size_t index) {
    fprintf(f, "{\"name\":\"light %zu\",", index);
    double d[3] = {l->direction[0], l->direction[1], l->direction[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    bool oriented = l->type != ILLUM_LIGHT_POINT && len > 0.0;
    if (oriented) {
        /* z = −direction exactly (the importer negates it back); x, y a
         * right-handed basis around it, computed in double. */
        double z[3] = {-d[0] / len, -d[1] / len, -d[2] / len};
        double up[3] = {0, 1, 0};
        if (fabs(z[1]) > 0.9) up[0] = 1, up[1] = 0;
        double x[3] = {up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2],
                       up[0] * z[1] - up[1] * z[0]};
        double xl = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        for (int c = 0; c < 3; c++) x[c] /= xl;
        double y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2],
                       z[0] * x[1] - z[1] * x[0]};
        float m[16] = {(float)x[0], (float)x[1], (float)x[2], 0,
                       (float)y[0], (float)y[1], (float)y[2], 0,
                       -l->direction[0], -l->direction[1], -l->direction[2], 0,
                       l->type == ILLUM_LIGHT_SPOT ? l->position[0] : 0.0f,
                       l->type == ILLUM_LIGHT_SPOT ? l->position[1] : 0.0f,
                       l->type == ILLUM_LIGHT_SPOT ? l->position[2] : 0.0f, 1};
        fputs("\"matrix\":", f);
        write_vec(f, m, 16);
        fputc(',', f);
    } else if (l->type != ILLUM_LIGHT_DIRECTIONAL) {
        fputs("\"translation\":", f);
        write_vec(f, l->position, 3);
        fputc(',', f);
    }
    fprintf(f, "\"extensions\":{\"KHR_lights_punctual\":{\"light\":%zu}}}", index);
}

static void write_buffers(FILE *f, const char *bin_path, uint64_t bin_len, const wr_array *arrays,
                          size_t array_count);

static void write_json(FILE *f, const illum_scene *s, const char *bin_path, uint64_t bin_len,
                       const wr_array *arrays, size_t array_count, const wr_mesh *meshes,
                       size_t mesh_count) {
    /* Every section ends with a comma; asset comes last and closes. */
    fputs("{\n", f);
    bool strength = false;
    for (size_t i = 0; i < s->material_count; i++)
        for (int c = 0; c < 3; c++) strength = strength || s->materials[i].emissive[c] > 1.0f;
    if (s->light_count || strength)
        fprintf(f, "\"extensionsUsed\":[%s%s%s],\n", s->light_count ? "\"KHR_lights_punctual\"" : "",
                s->light_count && strength ? "," : "",
                strength ? "\"KHR_materials_emissive_strength\"" : "");
    if (s->light_count) {
        fputs("\"extensions\":{\"KHR_lights_punctual\":{\"lights\":[\n", f);
        for (size_t i = 0; i < s->light_count; i++) {
            const illum_light *l = &s->lights[i];
            const char *type = l->type == ILLUM_LIGHT_POINT  ? "point"
                               : l->type == ILLUM_LIGHT_SPOT ? "spot"
                                                             : "directional";
            fprintf(f, "%s{\"type\":\"%s\",\"color\":", i ? ",\n" : "", type);
            write_vec(f, l->color, 3);
            fprintf(f, ",\"intensity\":%.9g", (double)l->intensity);
            if (l->range > 0.0f && l->type != ILLUM_LIGHT_DIRECTIONAL)
                fprintf(f, ",\"range\":%.9g", (double)l->range);
            if (l->type == ILLUM_LIGHT_SPOT)
                fprintf(f, ",\"spot\":{\"innerConeAngle\":%.9g,\"outerConeAngle\":%.9g}",
                        (double)l->inner_cone, (double)l->outer_cone);
            fputc('}', f);
        }
        fputs("]}},\n", f);
    }

    /* Nodes: the meshes, the lights, the camera. */
    size_t node_count = mesh_count + s->light_count + (s->has_camera ? 1 : 0);
    fputs("\"scene\":0,\n\"scenes\":[{\"nodes\":[", f);
    for (size_t i = 0; i < node_count; i++) fprintf(f, "%s%zu", i ? "," : "", i);
    fputs("],\"extras\":{\"illum\":{\"ambient\":", f);
    write_vec(f, s->ambient, 3);
    fputs("}}}],\n\"nodes\":[\n", f);
    for (size_t i = 0; i < mesh_count; i++) {
        const float *t = s->meshes[meshes[i].mesh].transform;
        fprintf(f, "%s{\"name\":\"mesh %zu\",\"mesh\":%zu", i ? ",\n" : "", meshes[i].mesh, i);
        if (!is_identity(t)) {
            fputs(",\"matrix\":", f);
            write_vec(f, t, 16);
        }
        fputc('}', f);
    }
    for (size_t i = 0; i < s->light_count; i++) {
        fputs(mesh_count + i ? ",\n" : "", f);
        write_light_node(f, &s->lights[i], i);
    }
    if (s->has_camera) {
        /* The camera's world transform: the inverse of the rigid view
         * [R | t], that is [Rᵀ | −Rᵀ t], in double. */
        const float *v = s->camera.view;
        fputs(node_count > 1 ? ",\n" : "", f);
        fputs("{\"name\":\"camera\",\"camera\":0,\"matrix\":[", f);
        double m[16] = {0};
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) m[c * 4 + r] = v[r * 4 + c];
        for (int r = 0; r < 3; r++)
            m[12 + r] = -((double)v[r * 4 + 0] * v[12] + (double)v[r * 4 + 1] * v[13] +
                          (double)v[r * 4 + 2] * v[14]);
        m[15] = 1.0;
        for (int i = 0; i < 16; i++) fprintf(f, "%s%.17g", i ? "," : "", m[i] == 0.0 ? 0.0 : m[i]);
        /* The importer would invert again, which is not always the same
         * floats: the exact view goes beside it. */
        fputs("],\"extras\":{\"illum\":{\"view\":", f);
        write_vec(f, v, 16);
        fputs("}}}", f);
    }
    fputs("],\n", f);

    if (s->has_camera) {
        const illum_camera *c = &s->camera;
        if (c->projection == ILLUM_PROJECTION_ORTHOGRAPHIC)
            fprintf(f, "\"cameras\":[{\"type\":\"orthographic\",\"orthographic\":{\"xmag\":%.9g,"
                       "\"ymag\":%.9g,\"znear\":%.9g,\"zfar\":%.9g}}],\n",
                    (double)c->ymag, (double)c->ymag, (double)c->znear, (double)c->zfar);
        else {
            fprintf(f, "\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":%.9g,"
                       "\"znear\":%.9g",
                    (double)c->yfov, (double)c->znear);
            if (c->zfar > 0.0f) fprintf(f, ",\"zfar\":%.9g", (double)c->zfar);
            fputs("}}],\n", f);
        }
    }

    /* glTF arrays, when present, hold at least one element. */
    if (mesh_count) fputs("\"meshes\":[\n", f);
    for (size_t i = 0; i < mesh_count; i++) {
        const wr_mesh *w = &meshes[i];
        fprintf(f, "%s{\"primitives\":[{\"attributes\":{\"POSITION\":%zu", i ? ",\n" : "", w->pos);
        if (w->nrm != SIZE_MAX) fprintf(f, ",\"NORMAL\":%zu", w->nrm);
        if (w->col != SIZE_MAX) fprintf(f, ",\"COLOR_0\":%zu", w->col);
        fprintf(f, "},\"indices\":%zu,\"material\":%u,\"mode\":4}]}", w->idx,
                s->meshes[w->mesh].material);
    }
    if (mesh_count) fputs("],\n", f);
    if (s->material_count) fputs("\"materials\":[\n", f);
    for (size_t i = 0; i < s->material_count; i++) {
        const illum_material *m = &s->materials[i];
        float base[4] = {clampf(m->kd[0], 0, 1), clampf(m->kd[1], 0, 1), clampf(m->kd[2], 0, 1), 1};
        double n = m->shininess > 0.0f ? m->shininess : 0.0;
        double rough = pow(2.0 / (n + 2.0), 0.25); /* inverse of n = 2 / r⁴ − 2 */
        fprintf(f, "%s{\"name\":\"material %zu\",\"pbrMetallicRoughness\":{\"baseColorFactor\":",
                i ? ",\n" : "", i);
        write_vec(f, base, 4);
        fprintf(f, ",\"metallicFactor\":0,\"roughnessFactor\":%.9g},\"doubleSided\":%s,",
                rough > 1.0 ? 1.0 : rough, m->double_sided ? "true" : "false");
        /* Emission: emissiveFactor in [0, 1] (× KHR_materials_emissive_strength
         * beyond) for other viewers; the exact value in extras.illum. */
        float emax = fmaxf(m->emissive[0], fmaxf(m->emissive[1], m->emissive[2]));
        bool emissive = emax > 0.0f;
        if (emissive) {
            float scale = emax > 1.0f ? emax : 1.0f;
            float ef[3];
            for (int c = 0; c < 3; c++) ef[c] = clampf(m->emissive[c] / scale, 0.0f, 1.0f);
            fputs("\"emissiveFactor\":", f);
            write_vec(f, ef, 3);
            if (scale > 1.0f)
                fprintf(f, ",\"extensions\":{\"KHR_materials_emissive_strength\":"
                           "{\"emissiveStrength\":%.9g}}", (double)scale);
            fputc(',', f);
        }
        fputs("\"extras\":{\"illum\":{\"ka\":", f);
        write_vec(f, m->ka, 3);
        fputs(",\"kd\":", f);
        write_vec(f, m->kd, 3);
        fputs(",\"ks\":", f);
        write_vec(f, m->ks, 3);
        fprintf(f, ",\"shininess\":%.9g", (double)m->shininess);
        if (emissive) {
            fputs(",\"emissive\":", f);
            write_vec(f, m->emissive, 3);
        }
        fputs("}}}", f);
    }
    if (s->material_count) fputs("],\n", f);
    if (array_count) /* nothing drawn: no buffer (one of 0 bytes is no glTF) */
        write_buffers(f, bin_path, bin_len, arrays, array_count);
    fputs("\"asset\":{\"version\":\"2.0\",\"generator\":\"illum " ILLUM_VERSION_STRING "\"}\n}\n", f);
}

static void write_buffers(FILE *f, const char *bin_path, uint64_t bin_len, const wr_array *arrays,
                          size_t array_count) {
    fputs("\"buffers\":[{\"uri\":\"", f);
    write_uri(f, bin_path);
    fprintf(f, "\",\"byteLength\":%llu}],\n\"bufferViews\":[\n", (unsigned long long)bin_len);
    for (size_t i = 0; i < array_count; i++)
        fprintf(f, "%s{\"buffer\":0,\"byteOffset\":%llu,\"byteLength\":%llu,\"target\":%d}",
                i ? ",\n" : "", (unsigned long long)arrays[i].offset,
                (unsigned long long)arrays[i].bytes, arrays[i].kind == 2 ? 34963 : 34962);
    fputs("],\n\"accessors\":[\n", f);
    for (size_t i = 0; i < array_count; i++) {
        const wr_array *a = &arrays[i];
        fprintf(f, "%s{\"bufferView\":%zu,\"componentType\":%d,\"count\":%u,\"type\":\"%s\"",
                i ? ",\n" : "", i, a->kind == 2 ? 5125 : 5126, a->count,
                a->kind == 2 ? "SCALAR" : "VEC3");
        if (a->kind == 0) { /* POSITION needs min and max (finite values only) */
            float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
            const float *p = a->data;
            for (uint32_t v = 0; v < a->count; v++)
                for (int c = 0; c < 3; c++) {
                    float x = p[3 * v + (uint32_t)c];
                    if (isfinite(x)) lo[c] = fminf(lo[c], x), hi[c] = fmaxf(hi[c], x);
                }
            for (int c = 0; c < 3; c++)
                if (lo[c] > hi[c]) lo[c] = hi[c] = 0.0f;
            fputs(",\"min\":", f);
            write_vec(f, lo, 3);
            fputs(",\"max\":", f);
            write_vec(f, hi, 3);
        }
        fputc('}', f);
    }
    fputs("],\n", f);
}

illum_result illum_scene_write_gltf(const illum_scene *s, const char *path,
                                    const illum_logger *logger) {
    assert(s && path); /* logger may be NULL */
    if (!*path) {
        illum_log(logger, ILLUM_LOG_ERROR, "glTF writer: the path is empty");
        return ILLUM_INVALID_ARGUMENT;
    }
    if (!scene_values_ok(s, logger)) return ILLUM_INVALID_ARGUMENT;

    illum_result res = ILLUM_OUT_OF_MEMORY;
    char *bin_path = bin_path_for(path), *bin_tmp = NULL, *json_tmp = NULL;
    wr_plan plan = {.arrays = calloc(4 * s->mesh_count + 1, sizeof(wr_array))};
    size_t slots = 16;
    while (slots < 8 * s->mesh_count + 1) slots *= 2;
    plan.table = calloc(slots, sizeof(size_t));
    plan.mask = slots - 1;
    wr_mesh *meshes = calloc(s->mesh_count + 1, sizeof *meshes);
    FILE *fb = NULL, *fj = NULL;
    size_t mesh_count = 0;
    bool bin_renamed = false;
    if (!bin_path || !plan.arrays || !plan.table || !meshes) goto done;

    /* Plan the .bin: positions per mesh, normals and indices shared when equal. */
    for (size_t i = 0; i < s->mesh_count; i++) {
        const scene_mesh *m = &s->meshes[i];
        if (m->vertex_count == 0 || m->triangle_count == 0) continue; /* draws nothing */
        wr_mesh *w = &meshes[mesh_count++];
        w->mesh = i;
        uint64_t vb = (uint64_t)m->vertex_count * 12, ib = (uint64_t)m->triangle_count * 12;
        w->pos = add_array(&plan, m->positions, vb, m->vertex_count, 0, i);
        w->nrm = m->normals ? add_array(&plan, m->normals, vb, m->vertex_count, 1, i) : SIZE_MAX;
        w->col = m->colors ? add_array(&plan, m->colors, vb, m->vertex_count, 3, i) : SIZE_MAX;
        const uint32_t *idx = m->indices;
        if (det3f(m->transform) < 0.0) { /* the importer swaps these back */
            w->swapped = malloc((size_t)ib);
            if (!w->swapped) goto done;
            for (uint64_t t = 0; t < m->triangle_count; t++) {
                w->swapped[3 * t] = idx[3 * t];
                w->swapped[3 * t + 1] = idx[3 * t + 2];
                w->swapped[3 * t + 2] = idx[3 * t + 1];
            }
            idx = w->swapped;
        }
        w->idx = add_array(&plan, idx, ib, m->triangle_count * 3, 2, i);
    }
    if (s->texture_count)
        illum_log(logger, ILLUM_LOG_WARNING, "%s: %zu textures not written (the file is untextured)",
                  path, s->texture_count);
    if (plan.bin_len > 0xFFFFFFF0ull)
        illum_log(logger, ILLUM_LOG_WARNING,
                  "%s: a buffer of %llu bytes: more than illum's importer reads (4 GiB)", path,
                  (unsigned long long)plan.bin_len);

    res = ILLUM_IO_ERROR;
    fb = open_temp(bin_path, &bin_tmp);
    if (!fb) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s: cannot create: %s", bin_path, strerror(errno));
        goto done;
    }
    for (size_t i = 0; i < plan.count; i++)
        if (!write_words(fb, plan.arrays[i].data, plan.arrays[i].bytes)) break;
    if (fflush(fb) != 0 || ferror(fb) || fsync(fileno(fb)) != 0) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s: cannot write: %s", bin_path, strerror(errno));
        goto done;
    }
    fj = open_temp(path, &json_tmp);
    if (!fj) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s: cannot create: %s", path, strerror(errno));
        goto done;
    }
    write_json(fj, s, bin_path, plan.bin_len, plan.arrays, plan.count, meshes, mesh_count);
    if (fflush(fj) != 0 || ferror(fj) || fsync(fileno(fj)) != 0) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s: cannot write: %s", path, strerror(errno));
        goto done;
    }
    int eb = fclose(fb), ej = fclose(fj);
    fb = fj = NULL;
    if (eb != 0 || ej != 0) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s: cannot write: %s", path, strerror(errno));
        goto done;
    }
    if (rename(bin_tmp, bin_path) != 0) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s: cannot rename into place: %s", bin_path,
                  strerror(errno));
        goto done;
    }
    bin_renamed = true;
    if (rename(json_tmp, path) != 0) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s: cannot rename into place: %s", path,
                  strerror(errno));
        goto done;
    }
    free(json_tmp);
    json_tmp = NULL;
    illum_log(logger, ILLUM_LOG_INFO, "%s: %zu meshes, %zu accessors, %llu bytes of buffer", path,
              mesh_count, plan.count, (unsigned long long)plan.bin_len);
    res = ILLUM_OK;

done:
    if (fb) fclose(fb);
    if (fj) fclose(fj);
    if (res != ILLUM_OK) {
        if (bin_tmp && !bin_renamed) unlink(bin_tmp);
        if (bin_renamed) unlink(bin_path);
        if (json_tmp) unlink(json_tmp);
    }
    free(bin_tmp);
    free(json_tmp);
    if (meshes)
        for (size_t i = 0; i < mesh_count; i++) free(meshes[i].swapped);
    free(meshes);
    free(plan.arrays);
    free(plan.table);
    free(bin_path);
    return res;
}
