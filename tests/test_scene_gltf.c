/*
 * test_scene_gltf — the glTF importer (src/scene_gltf.cpp).
 *
 * Error paths first (NULL, missing file, broken JSON, truncated GLB, every
 * kind of out-of-bounds reference), then what a file means (transforms,
 * winding, primitive modes, accessor layouts, cameras, lights, materials),
 * then the committed scenes of scenes/ (ILLUM_SCENES; missing: a failure)
 * against the reference path, and the external models of
 * ../shared/scenes/ext (ILLUM_EXT_SCENES) against their index.json —
 * skipped, listed as SKIPPED, where they are absent, a failure when
 * ILLUM_REQUIRE_EXT=1 (CI) requires them (support_need).
 *
 * Files are built here in memory: a binary buffer, base64 as a data URI,
 * and a JSON template whose @BUF@ becomes that buffer.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "light.h"
#include "scene.h"
#include "support.h"

#include <dirent.h>
#include <png.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- Building files ---------------------------------------------------- */

typedef struct bin {
    unsigned char data[8192];
    size_t len;
} bin;

/* Appends n bytes at a 4-byte boundary; returns their offset. */
static size_t put(bin *b, const void *p, size_t n) {
    while (b->len % 4) b->data[b->len++] = 0;
    assert_true(b->len + n <= sizeof b->data);
    size_t off = b->len;
    memcpy(b->data + off, p, n);
    b->len += n;
    return off;
}

static char *base64(const unsigned char *p, size_t n) {
    static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *out = malloc(4 * (n / 3 + 1) + 1), *o = out;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)p[i] << 16 | (i + 1 < n ? (uint32_t)p[i + 1] << 8 : 0) |
                     (i + 2 < n ? p[i + 2] : 0);
        *o++ = tab[v >> 18 & 63];
        *o++ = tab[v >> 12 & 63];
        *o++ = i + 1 < n ? tab[v >> 6 & 63] : '=';
        *o++ = i + 2 < n ? tab[v & 63] : '=';
    }
    *o = 0;
    return out;
}

/* The template with every @BUF@ replaced by a data-URI buffer of b. */
static char *make_json(const char *tmpl, const bin *b) {
    char *uri = base64(b ? b->data : (const unsigned char *)"", b ? b->len : 0);
    size_t cap = strlen(tmpl) + 4 * (strlen(uri) + 128) + 1;
    char *out = malloc(cap), *o = out;
    for (const char *t = tmpl; *t;) {
        if (strncmp(t, "@BUF@", 5) == 0) {
            o += sprintf(o, "{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}",
                         b ? b->len : 0, uri);
            t += 5;
        } else {
            *o++ = *t++;
        }
    }
    *o = 0;
    free(uri);
    return out;
}

static illum_result load_opts(const char *tmpl, const bin *b, unsigned scene, unsigned camera,
                              support_log *cap, illum_scene **s) {
    char *json = make_json(tmpl, b);
    illum_gltf_options o = {.scene = scene, .camera = camera, .logger = {support_log_fn, cap}};
    illum_result r = illum_scene_load_gltf_memory(json, strlen(json), NULL, "test.gltf", &o, s);
    free(json);
    return r;
}

static illum_result load(const char *tmpl, const bin *b, support_log *cap, illum_scene **s) {
    return load_opts(tmpl, b, 0, 0, cap, s);
}

/* Expects failure with result r and an error naming the file and holding
 * the fragment what. */
static void expect_fail(const char *tmpl, const bin *b, illum_result r, const char *what) {
    support_log cap = {0};
    illum_scene *s = (illum_scene *)1;
    illum_result got = load(tmpl, b, &cap, &s);
    if (got != r || !strstr(cap.text, what)) print_error("log: %s", cap.text);
    assert_int_equal(got, r);
    assert_null(s);
    assert_true(cap.errors >= 1);
    assert_non_null(strstr(cap.text, "test.gltf"));
    assert_non_null(strstr(cap.text, what));
}

#define ASSET "\"asset\":{\"version\":\"2.0\"}"

/* A unit right triangle in z = 0 and its normals (+Z). */
static const float TRI_POS[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
static const float TRI_NRM[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};

static bin tri_bin(void) {
    bin b = {0};
    put(&b, TRI_POS, sizeof TRI_POS);
    put(&b, TRI_NRM, sizeof TRI_NRM);
    return b;
}

/* Two accessors (0 POSITION, 1 NORMAL) over tri_bin; MESH is one mesh of
 * one triangle primitive, PRIM its fields to extend. */
#define TRI_VIEWS                                                                      \
    "\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},"            \
    "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36}],"                              \
    "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}," \
    "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}]"
#define TRI_MESH "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1}}]}]"

static void assert_near(double a, double b, double tol) {
    if (fabs(a - b) > tol) print_error("%.9g != %.9g\n", a, b);
    assert_true(fabs(a - b) <= tol);
}

/* ---- Error paths ------------------------------------------------------ */

static void test_null_arguments(void **state) {
    (void)state;
    illum_scene *s = (illum_scene *)1;
    /* a NULL path, out or data (with a size) is asserted (tests/test_api.c) */
    /* No logger, no options: still a clean result. */
    assert_int_equal(illum_scene_load_gltf_memory("", 0, NULL, NULL, NULL, &s), ILLUM_PARSE_ERROR);
}

static void test_missing_file(void **state) {
    (void)state;
    support_log cap = {0};
    illum_gltf_options o = {.logger = {support_log_fn, &cap}};
    illum_scene *s;
    assert_int_equal(illum_scene_load_gltf("/nonexistent/dir/scene.gltf", &o, &s), ILLUM_IO_ERROR);
    assert_null(s);
    assert_non_null(strstr(cap.text, "/nonexistent/dir/scene.gltf"));
    /* A folder is no file either. */
    assert_int_equal(illum_scene_load_gltf("/tmp", &o, &s), ILLUM_IO_ERROR);
}

static void test_broken_json(void **state) {
    (void)state;
    expect_fail("{" ASSET ",\"nodes\":[{]}", NULL, ILLUM_PARSE_ERROR, "JSON");
    expect_fail("[1,2,3]", NULL, ILLUM_PARSE_ERROR, "not an object");
    expect_fail("{\"nodes\":[]}", NULL, ILLUM_PARSE_ERROR, "asset");
    expect_fail("{\"asset\":{\"version\":\"1.0\"}}", NULL, ILLUM_UNSUPPORTED, "version");
    /* Nesting deep enough to overflow a recursive parser: refused. */
    size_t depth = 100000;
    char *deep = malloc(2 * depth + 64);
    char *o = deep + sprintf(deep, "{" ASSET ",\"extras\":");
    for (size_t i = 0; i < depth; i++) *o++ = '[';
    for (size_t i = 0; i < depth; i++) *o++ = ']';
    strcpy(o, "}");
    expect_fail(deep, NULL, ILLUM_PARSE_ERROR, "nested");
    free(deep);
}

static void test_bad_references(void **state) {
    (void)state;
    bin b = tri_bin();
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":3}]}", &b,
                ILLUM_PARSE_ERROR, "node 0: mesh 3 does not exist");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":-2}]}", &b,
                ILLUM_PARSE_ERROR, "mesh -2");
    /* 2^32 would be truncated to 0 by an int cast. */
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":4294967296}]}", &b,
                ILLUM_PARSE_ERROR, "out of range");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":0.5}]}", &b,
                ILLUM_PARSE_ERROR, "must be an integer");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":0,\"children\":[7]}]}",
                &b, ILLUM_PARSE_ERROR, "child 7 does not exist");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH
                ",\"scenes\":[{\"nodes\":[5]}],\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "node 5 does not exist");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scene\":2,\"scenes\":[{\"nodes\":[0]}],"
                "\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "default scene 2");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scene\":-4,\"scenes\":[{\"nodes\":[0]}],"
                "\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "default scene -4");
    expect_fail("{" ASSET "," TRI_VIEWS
                ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":9}}]}],"
                "\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "POSITION accessor 9");
    expect_fail("{" ASSET "," TRI_VIEWS
                ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"material\":4}]}],"
                "\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "material 4");
    expect_fail("{" ASSET "," TRI_VIEWS
                ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"mode\":9}]}],"
                "\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "mode 9");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":0,\"camera\":0}]}", &b,
                ILLUM_PARSE_ERROR, "camera 0 does not exist");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":0,\"extensions\":"
                "{\"KHR_lights_punctual\":{\"light\":0}}}]}",
                &b, ILLUM_PARSE_ERROR, "light");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":0,\"matrix\":[1,0,0]}]}",
                &b, ILLUM_PARSE_ERROR, "matrix has 3 numbers");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH
                ",\"nodes\":[{\"mesh\":0,\"rotation\":[0,0,0,0]}]}",
                &b, ILLUM_PARSE_ERROR, "quaternion");
}

static void test_node_graph(void **state) {
    (void)state;
    bin b = tri_bin();
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH
                ",\"nodes\":[{\"children\":[1]},{\"children\":[2]},{\"children\":[1]}]}",
                &b, ILLUM_PARSE_ERROR, "two parents");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH
                ",\"nodes\":[{\"children\":[1]},{\"children\":[0]}]}",
                &b, ILLUM_PARSE_ERROR, "cycle");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"children\":[0]}]}", &b,
                ILLUM_PARSE_ERROR, "own child");
    /* A cycle of one-parent nodes out of reach of every scene: still found. */
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scenes\":[{\"nodes\":[0]}],"
                "\"nodes\":[{\"mesh\":0},{\"children\":[2]},{\"children\":[3]},{\"children\":[1]}]}",
                &b, ILLUM_PARSE_ERROR, "cycle");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scenes\":[{\"nodes\":[0,1]}],"
                "\"nodes\":[{\"children\":[1]},{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "not a root");
    expect_fail("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scenes\":[{\"nodes\":[0,0]}],"
                "\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_PARSE_ERROR, "twice");

    /* A chain of 20000 nodes: fine, and no recursion trouble. */
    size_t n = 20000;
    char *j = malloc(n * 24 + 4096), *o = j;
    o += sprintf(o, "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
                    "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
                    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                    "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[");
    for (size_t i = 0; i + 1 < n; i++) o += sprintf(o, "{\"children\":[%zu]},", i + 1);
    strcpy(o, "{\"mesh\":0,\"translation\":[1,2,3]}]}");
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(s->mesh_count, 1);
    assert_true(s->meshes[0].transform[12] == 1.0f && s->meshes[0].transform[14] == 3.0f);
    illum_scene_destroy(s);
    free(j);
}

static void test_accessor_bounds(void **state) {
    (void)state;
    bin b = tri_bin();
    const char *mesh = ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                       "\"nodes\":[{\"mesh\":0}]}";
    char j[4096];
#define ACC(views, acc)                                                                     \
    (snprintf(j, sizeof j, "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[%s],"             \
                           "\"accessors\":[%s]%s",                                          \
              views, acc, mesh),                                                            \
     j)
    /* A bufferView beyond its buffer (72 bytes). */
    expect_fail(ACC("{\"buffer\":0,\"byteOffset\":40,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "runs past buffer 0");
    expect_fail(ACC("{\"buffer\":3,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "buffer 3 does not exist");
    /* An accessor beyond its view: by count, by offset, by stride. */
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "runs past bufferView 0");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"byteOffset\":4,\"componentType\":5126,\"count\":3,"
                    "\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "runs past bufferView 0");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36,\"byteStride\":16}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "runs past bufferView 0");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36,\"byteStride\":8}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "byteStride 8");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":5,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "bufferView 5 does not exist");
    /* Absurd and negative counts and offsets. */
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":18446744073709551615,"
                    "\"type\":\"VEC3\"}"),
                &b, ILLUM_TOO_LARGE, "count");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":1431655766,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "runs past bufferView 0");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":-3,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "count");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"byteOffset\":-4,\"componentType\":5126,\"count\":3,"
                    "\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "byteOffset");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":0,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "count is 0");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"componentType\":5126,\"count\":100000000,\"type\":\"VEC3\"}"),
                &b, ILLUM_TOO_LARGE, "without a bufferView");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"}"),
                &b, ILLUM_PARSE_ERROR, "must be VEC3");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5125,\"count\":3,\"type\":\"VEC3\"}"),
                &b, ILLUM_PARSE_ERROR, "componentType 5125");
    /* Sparse: out of the view, and an index past the accessor. */
    uint8_t sp[4] = {7, 0, 0, 0};
    bin bs = tri_bin();
    put(&bs, sp, 4);
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":72,\"byteLength\":4}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
                    "\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":1,\"componentType\":5121},"
                    "\"values\":{\"bufferView\":1}}}"),
                &bs, ILLUM_PARSE_ERROR, "sparse values");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":72,\"byteLength\":4}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
                    "\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":1,\"componentType\":5121},"
                    "\"values\":{\"bufferView\":0}}}"),
                &bs, ILLUM_PARSE_ERROR, "sparse index 7");
    expect_fail(ACC("{\"buffer\":0,\"byteLength\":36}",
                    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
                    "\"sparse\":{\"count\":4,\"indices\":{\"bufferView\":0,\"componentType\":5121},"
                    "\"values\":{\"bufferView\":0}}}"),
                &b, ILLUM_PARSE_ERROR, "sparse count 4");
    /* The buffer itself: wrong length for its data. */
    expect_fail("{" ASSET ",\"buffers\":[{\"byteLength\":10,\"uri\":\"data:application/octet-stream;"
                "base64,AAAA\"}]}",
                NULL, ILLUM_PARSE_ERROR, "uri");
    /* An image whose bufferView runs past its buffer (tinygltf would read it). */
    expect_fail("{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteOffset\":"
                "1000000000,\"byteLength\":8}],\"images\":[{\"bufferView\":0,\"mimeType\":\"image/png\"}]}",
                &b, ILLUM_PARSE_ERROR, "runs past buffer 0");
#undef ACC
}

static void test_index_out_of_range(void **state) {
    (void)state;
    bin b = tri_bin();
    uint16_t idx[3] = {0, 1, 3};
    size_t off = put(&b, idx, sizeof idx);
    char j[2048];
    snprintf(j, sizeof j,
             "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":6}],\"accessors\":["
             "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
             "\"nodes\":[{\"mesh\":0}]}",
             off);
    expect_fail(j, &b, ILLUM_PARSE_ERROR, "index 3 (element 2) beyond 3 vertices");
}

static void test_external_buffer_from_memory(void **state) {
    (void)state;
    expect_fail("{" ASSET ",\"buffers\":[{\"byteLength\":72,\"uri\":\"tri.bin\"}]}", NULL,
                ILLUM_IO_ERROR, "not allowed");
}

static void test_unsupported_required_extension(void **state) {
    (void)state;
    bin b = tri_bin();
    expect_fail("{" ASSET ",\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],"
                "\"extensionsRequired\":[\"KHR_draco_mesh_compression\"]," TRI_VIEWS "," TRI_MESH
                ",\"nodes\":[{\"mesh\":0}]}",
                &b, ILLUM_UNSUPPORTED, "KHR_draco_mesh_compression");
    /* Used but not required: loads. A required extension illum has: loads. */
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load("{" ASSET ",\"extensionsUsed\":[\"EXT_whatever\",\"KHR_mesh_quantization\"],"
                          "\"extensionsRequired\":[\"KHR_mesh_quantization\"]," TRI_VIEWS "," TRI_MESH
                          ",\"nodes\":[{\"mesh\":0}]}",
                          &b, &cap, &s),
                     ILLUM_OK);
    illum_scene_destroy(s);
}

/* A GLB of the triangle; then every truncation of it and broken headers. */
static size_t make_glb(unsigned char *out, const char *json, const bin *b) {
    size_t jl = strlen(json), jp = (jl + 3) & ~(size_t)3, bp = (b->len + 3) & ~(size_t)3;
    uint32_t total = (uint32_t)(12 + 8 + jp + 8 + bp), v;
    memcpy(out, "glTF", 4);
    v = 2, memcpy(out + 4, &v, 4);
    memcpy(out + 8, &total, 4);
    v = (uint32_t)jp, memcpy(out + 12, &v, 4);
    memcpy(out + 16, "JSON", 4);
    memset(out + 20, ' ', jp);
    memcpy(out + 20, json, jl);
    unsigned char *c = out + 20 + jp;
    v = (uint32_t)bp, memcpy(c, &v, 4);
    memcpy(c + 4, "BIN\0", 4);
    memset(c + 8, 0, bp);
    memcpy(c + 8, b->data, b->len);
    return total;
}

static void test_glb(void **state) {
    (void)state;
    bin b = tri_bin();
    const char *json = "{" ASSET ",\"buffers\":[{\"byteLength\":72}],"
                       "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},"
                       "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36}],"
                       "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                       "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
                       TRI_MESH ",\"nodes\":[{\"mesh\":0}]}";
    unsigned char glb[4096];
    size_t n = make_glb(glb, json, &b);
    illum_scene *s;
    support_log cap = {0};
    illum_gltf_options o = {.logger = {support_log_fn, &cap}};
    assert_int_equal(illum_scene_load_gltf_memory(glb, n, NULL, "t.glb", &o, &s), ILLUM_OK);
    assert_int_equal(s->mesh_count, 1);
    assert_memory_equal(s->meshes[0].positions, TRI_POS, sizeof TRI_POS);
    assert_memory_equal(s->meshes[0].normals, TRI_NRM, sizeof TRI_NRM);
    illum_scene_destroy(s);

    /* Every prefix: an error, never a crash or a read past the end (ASan). */
    for (size_t len = 0; len < n; len++) {
        unsigned char *copy = malloc(len ? len : 1);
        memcpy(copy, glb, len);
        cap = (support_log){0};
        s = (illum_scene *)1;
        illum_result r = illum_scene_load_gltf_memory(copy, len, NULL, "t.glb", &o, &s);
        assert_int_not_equal(r, ILLUM_OK);
        assert_null(s);
        assert_non_null(strstr(cap.text, "t.glb"));
        free(copy);
    }
    cap = (support_log){0};
    assert_int_equal(illum_scene_load_gltf_memory(glb, n - 4, NULL, "t.glb", &o, &s),
                     ILLUM_PARSE_ERROR);
    assert_non_null(strstr(cap.text, "truncated"));

    /* A BIN chunk whose length reaches past the end by a few bytes. */
    unsigned char bad[4096];
    memcpy(bad, glb, n);
    size_t jp = (strlen(json) + 3) & ~(size_t)3;
    uint32_t over = 76;
    memcpy(bad + 20 + jp, &over, 4);
    assert_int_equal(illum_scene_load_gltf_memory(bad, n, NULL, "t.glb", &o, &s), ILLUM_PARSE_ERROR);
    /* Version 1. */
    memcpy(bad, glb, n);
    bad[4] = 1;
    assert_int_equal(illum_scene_load_gltf_memory(bad, n, NULL, "t.glb", &o, &s), ILLUM_UNSUPPORTED);
    /* Random bytes over the whole file, one at a time. */
    srand(7);
    for (int k = 0; k < 2000; k++) {
        memcpy(bad, glb, n);
        bad[(size_t)rand() % n] = (unsigned char)rand();
        s = NULL;
        if (illum_scene_load_gltf_memory(bad, n, NULL, "t.glb", NULL, &s) == ILLUM_OK)
            illum_scene_destroy(s);
    }
}

/* Random bytes over a JSON file with a bit of everything: an error or a
 * scene, never a crash or a read out of bounds (ASan). */
static void test_json_mutations(void **state) {
    (void)state;
    bin b = tri_bin();
    uint16_t idx[3] = {0, 1, 2};
    put(&b, idx, sizeof idx);
    char *json = make_json(
        "{" ASSET ",\"scene\":0,\"scenes\":[{\"nodes\":[0,2],\"extras\":{\"illum\":{\"ambient\":[1,1,1]}}}],"
        "\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},"
        "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36,\"byteStride\":12},"
        "{\"buffer\":0,\"byteOffset\":72,\"byteLength\":6}],\"accessors\":["
        "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
        "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"sparse\":{\"count\":1,"
        "\"indices\":{\"bufferView\":2,\"componentType\":5123},\"values\":{\"bufferView\":0}}},"
        "{\"bufferView\":2,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
        "\"materials\":[{\"extras\":{\"illum\":{\"kd\":[1,0,0],\"shininess\":3}}}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},\"indices\":2,"
        "\"material\":0,\"mode\":5}]}],"
        "\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":1,\"znear\":0.1}}],"
        "\"extensions\":{\"KHR_lights_punctual\":{\"lights\":[{\"type\":\"spot\",\"range\":3,\"spot\":{}}]}},"
        "\"nodes\":[{\"mesh\":0,\"children\":[1],\"scale\":[1,-1,1]},{\"camera\":0,\"translation\":[0,0,3]},"
        "{\"rotation\":[0,0,0,1],\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}}]}",
        &b);
    size_t n = strlen(json);
    illum_scene *s;
    assert_int_equal(illum_scene_load_gltf_memory(json, n, NULL, "m.gltf", NULL, &s), ILLUM_OK);
    assert_int_equal(s->light_count, 1);
    assert_true(s->has_camera);
    illum_scene_destroy(s);
    char *copy = malloc(n);
    static const char alphabet[] = "0123456789-.e[]{}\",:\"9";
    srand(11);
    int ok = 0;
    for (int k = 0; k < 4000; k++) {
        memcpy(copy, json, n);
        for (int m = 1 + rand() % 3; m-- > 0;) {
            size_t at = (size_t)rand() % n;
            copy[at] = rand() % 2 ? alphabet[rand() % (int)(sizeof alphabet - 1)] : (char)rand();
        }
        s = NULL;
        if (illum_scene_load_gltf_memory(copy, n, NULL, "m.gltf", NULL, &s) == ILLUM_OK) {
            ok++;
            illum_scene_destroy(s);
        } else {
            assert_null(s);
        }
    }
    printf("  %d of 4000 mutated files still loaded\n", ok);
    free(copy);
    free(json);
}

/* ---- What a file means ------------------------------------------------- */

static void test_minimal_triangle(void **state) {
    (void)state;
    bin b = tri_bin();
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load("{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
                          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
                          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                          "\"nodes\":[{\"mesh\":0}]}",
                          &b, &cap, &s),
                     ILLUM_OK);
    assert_int_equal(cap.errors + cap.warnings, 0);
    assert_int_equal(s->mesh_count, 1);
    const scene_mesh *m = &s->meshes[0];
    assert_int_equal(m->vertex_count, 3);
    assert_int_equal(m->triangle_count, 1);
    assert_null(m->normals); /* faceted, SHADING.md §2 */
    assert_int_equal(m->indices[0], 0);
    assert_int_equal(m->indices[2], 2);
    for (int i = 0; i < 16; i++) assert_true(m->transform[i] == ((i % 5 == 0) ? 1.0f : 0.0f));
    /* The default material of §4, single-sided; the default ambient; no
     * light, no camera. */
    assert_int_equal(s->material_count, 1);
    const illum_material *mat = &s->materials[m->material];
    assert_true(mat->kd[0] == 0.8f && mat->ka[1] == 0.8f && mat->ks[2] == 0.04f);
    assert_true(mat->shininess == 32.0f && !mat->double_sided);
    assert_true(s->ambient[0] == 0.05f);
    assert_int_equal(s->light_count, 0);
    assert_false(s->has_camera);
    illum_scene_destroy(s);
}

static void test_index_types_and_modes(void **state) {
    (void)state;
    /* Five vertices; the same sequence 0..4 as u8, u16 and u32. */
    float pos[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0};
    uint8_t i8[5] = {0, 1, 2, 3, 4};
    uint16_t i16[5] = {0, 1, 2, 3, 4};
    uint32_t i32[5] = {0, 1, 2, 3, 4};
    bin b = {0};
    put(&b, pos, sizeof pos);
    size_t o8 = put(&b, i8, 5), o16 = put(&b, i16, 10), o32 = put(&b, i32, 20);
    static const int modes[3] = {4, 5, 6};
    static const uint32_t expect[3][9] = {
        {0, 1, 2, 0, 0, 0, 0, 0, 0},          /* list: one triangle, 2 indices left */
        {0, 1, 2, 1, 3, 2, 2, 3, 4},          /* strip: odd triangles reversed */
        {1, 2, 0, 2, 3, 0, 3, 4, 0},          /* fan: {v_i+1, v_i+2, v_0} */
    };
    static const uint32_t ntri[3] = {1, 3, 3};
    for (int mode = 0; mode < 3; mode++)
        for (int t = 0; t < 4; t++) {
            char j[2048];
            size_t off = t == 0 ? o8 : t == 1 ? o16 : o32;
            int ct = t == 0 ? 5121 : t == 1 ? 5123 : 5125;
            size_t len = t == 0 ? 5 : t == 1 ? 10 : 20;
            if (t < 3)
                snprintf(j, sizeof j,
                         "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":60},"
                         "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}],\"accessors\":["
                         "{\"bufferView\":0,\"componentType\":5126,\"count\":5,\"type\":\"VEC3\"},"
                         "{\"bufferView\":1,\"componentType\":%d,\"count\":5,\"type\":\"SCALAR\"}],"
                         "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,"
                         "\"mode\":%d}]}],\"nodes\":[{\"mesh\":0}]}",
                         off, len, ct, modes[mode]);
            else /* not indexed */
                snprintf(j, sizeof j,
                         "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":60}],"
                         "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":5,\"type\":\"VEC3\"}],"
                         "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"mode\":%d}]}],"
                         "\"nodes\":[{\"mesh\":0}]}",
                         modes[mode]);
            support_log cap = {0};
            illum_scene *s;
            assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
            assert_int_equal(s->meshes[0].triangle_count, ntri[mode]);
            assert_memory_equal(s->meshes[0].indices, expect[mode], ntri[mode] * 3 * sizeof(uint32_t));
            /* The list's two trailing indices: one warning. */
            assert_int_equal(cap.warnings, mode == 0 ? 1 : 0);
            illum_scene_destroy(s);
        }
}

/* Two primitives that share one vertex accessor of 8 vertices, each using
 * 3 of them: each mesh keeps only its own, in their order. */
static void test_shared_vertices_compacted(void **state) {
    (void)state;
    float pos[24];
    for (int i = 0; i < 24; i++) pos[i] = (float)i;
    uint8_t idx[6] = {6, 1, 3, 7, 0, 5};
    bin b = {0};
    put(&b, pos, sizeof pos);
    size_t off = put(&b, idx, sizeof idx);
    char j[2048];
    snprintf(j, sizeof j,
             "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":96},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":6}],\"accessors\":["
             "{\"bufferView\":0,\"componentType\":5126,\"count\":8,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5121,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":1,\"byteOffset\":3,\"componentType\":5121,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1},"
             "{\"attributes\":{\"POSITION\":0},\"indices\":2}]}],\"nodes\":[{\"mesh\":0}]}",
             off);
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(s->mesh_count, 2);
    const scene_mesh *m = &s->meshes[0];
    assert_int_equal(m->vertex_count, 3);
    const float p0[9] = {3, 4, 5, 9, 10, 11, 18, 19, 20}; /* vertices 1, 3, 6 */
    const uint32_t i0[3] = {2, 0, 1};
    assert_memory_equal(m->positions, p0, sizeof p0);
    assert_memory_equal(m->indices, i0, sizeof i0);
    m = &s->meshes[1];
    const float p1[9] = {0, 1, 2, 15, 16, 17, 21, 22, 23}; /* vertices 0, 5, 7 */
    const uint32_t i1[3] = {2, 0, 1};
    assert_int_equal(m->vertex_count, 3);
    assert_memory_equal(m->positions, p1, sizeof p1);
    assert_memory_equal(m->indices, i1, sizeof i1);
    illum_scene_destroy(s);
}

/* COLOR_0: VEC4 of normalised u8 (alpha dropped), and VEC3 float. */
static void test_vertex_colors(void **state) {
    (void)state;
    bin b = tri_bin();
    uint8_t c8[12] = {255, 0, 0, 7, 0, 255, 0, 7, 51, 102, 255, 7};
    float c32[9] = {0.5f, 0.25f, 2.0f, 0, 0, 0, 1, 1, 1};
    size_t o8 = put(&b, c8, sizeof c8), o32 = put(&b, c32, sizeof c32);
    char j[4096];
    snprintf(j, sizeof j,
             "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36}],\"accessors\":["
             "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5121,\"normalized\":true,\"count\":3,\"type\":\"VEC4\"},"
             "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5121,\"count\":3,\"type\":\"VEC4\"}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"COLOR_0\":1}},"
             "{\"attributes\":{\"POSITION\":0,\"COLOR_0\":2}}]},"
             "{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"COLOR_0\":3}}]}],"
             "\"scenes\":[{\"nodes\":[0]},{\"nodes\":[1]}],\"nodes\":[{\"mesh\":0},{\"mesh\":1}]}",
             o8, o32);
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(cap.warnings, 0);
    const float want8[9] = {1, 0, 0, 0, 1, 0, 0.2f, 0.4f, 1};
    assert_memory_equal(s->meshes[0].colors, want8, sizeof want8);
    assert_memory_equal(s->meshes[1].colors, c32, sizeof c32);
    illum_scene_destroy(s);
    /* u8 colours that are not normalised: no glTF. */
    cap = (support_log){0};
    assert_int_equal(load_opts(j, &b, 2, 0, &cap, &s), ILLUM_PARSE_ERROR);
    assert_non_null(strstr(cap.text, "COLOR_0"));
}

static void test_interleaved_sparse_normalized(void **state) {
    (void)state;
    /* Interleaved position + normal, stride 24; then a sparse override of
     * vertex 1's position, then a normalised i8 normal accessor and a
     * u16 normalised position accessor, then plain i16 positions. */
    bin b = {0};
    float inter[18];
    for (int v = 0; v < 3; v++)
        for (int c = 0; c < 3; c++) {
            inter[6 * v + c] = TRI_POS[3 * v + c];
            inter[6 * v + 3 + c] = TRI_NRM[3 * v + c];
        }
    size_t oi = put(&b, inter, sizeof inter);
    uint8_t sidx[1] = {1};
    float sval[3] = {5, 6, 7};
    size_t os = put(&b, sidx, 1), ov = put(&b, sval, 12);
    int8_t n8[12] = {0, 0, 127, 0, 0, 0, -128, 0, 0, 127, 0, 0}; /* stride 4 */
    size_t on = put(&b, n8, 12);
    uint16_t p16[9] = {0, 0, 0, 65535, 0, 0, 0, 32768, 0};
    size_t op = put(&b, p16, 18);
    int16_t q16[9] = {0, 0, 0, -3, 0, 0, 0, 300, 0};
    size_t oq = put(&b, q16, 18);
    char j[4096];
    snprintf(j, sizeof j,
             "{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":["
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":72,\"byteStride\":24},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":1},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12,\"byteStride\":4},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":18},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":18}],"
             "\"accessors\":["
             "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":0,\"byteOffset\":12,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             " \"sparse\":{\"count\":1,\"indices\":{\"bufferView\":1,\"componentType\":5121},"
             " \"values\":{\"bufferView\":2}}},"
             "{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             " \"sparse\":{\"count\":1,\"indices\":{\"bufferView\":1,\"componentType\":5121},"
             " \"values\":{\"bufferView\":2}}},"
             "{\"bufferView\":3,\"componentType\":5120,\"normalized\":true,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":4,\"componentType\":5123,\"normalized\":true,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":5,\"componentType\":5122,\"count\":3,\"type\":\"VEC3\"}],"
             "\"meshes\":[{\"primitives\":["
             "{\"attributes\":{\"POSITION\":0,\"NORMAL\":1}},"
             "{\"attributes\":{\"POSITION\":2}},"
             "{\"attributes\":{\"POSITION\":3,\"NORMAL\":4}},"
             "{\"attributes\":{\"POSITION\":5}},"
             "{\"attributes\":{\"POSITION\":6}}]}],"
             "\"nodes\":[{\"mesh\":0}]}",
             oi, os, ov, on, op, oq);
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(s->mesh_count, 5);
    assert_memory_equal(s->meshes[0].positions, TRI_POS, sizeof TRI_POS);
    assert_memory_equal(s->meshes[0].normals, TRI_NRM, sizeof TRI_NRM);
    const float sp[9] = {0, 0, 0, 5, 6, 7, 0, 1, 0};
    assert_memory_equal(s->meshes[1].positions, sp, sizeof sp);
    const float zs[9] = {0, 0, 0, 5, 6, 7, 0, 0, 0}; /* no bufferView: zeros + sparse */
    assert_memory_equal(s->meshes[2].positions, zs, sizeof zs);
    const float *n = s->meshes[2].normals;
    assert_true(n[2] == 1.0f && n[5] == -1.0f && n[7] == 1.0f && n[8] == 0.0f);
    const float *p = s->meshes[3].positions;
    assert_true(p[3] == 1.0f && p[0] == 0.0f);
    assert_near(p[7], 32768.0 / 65535.0, 1e-7);
    const float *q = s->meshes[4].positions;
    assert_true(q[3] == -3.0f && q[7] == 300.0f);
    illum_scene_destroy(s);
}

static void test_transforms_and_winding(void **state) {
    (void)state;
    bin b = tri_bin();
    /* Node 0 translates (1, 2, 3) and has child 1: rotation 90° about Z,
     * scale 2; node 2 a matrix; node 3 mirrors x. */
    support_log cap = {0};
    illum_scene *s;
    double h = sqrt(0.5);
    char j[4096];
    snprintf(j, sizeof j,
             "{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scenes\":[{\"nodes\":[0,2,3]}],\"nodes\":["
             "{\"translation\":[1,2,3],\"children\":[1]},"
             "{\"mesh\":0,\"rotation\":[0,0,%.17g,%.17g],\"scale\":[2,2,2]},"
             "{\"mesh\":0,\"matrix\":[1,0,0,0, 0,1,0,0, 0,0,1,0, 7,8,9,1]},"
             "{\"mesh\":0,\"scale\":[-1,1,1]}]}",
             h, h);
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(s->mesh_count, 3);
    const float *t = s->meshes[0].transform;
    /* x axis → (0, 2, 0), y axis → (−2, 0, 0), translation (1, 2, 3). */
    assert_near(t[0], 0, 1e-6);
    assert_near(t[1], 2, 1e-6);
    assert_near(t[4], -2, 1e-6);
    assert_near(t[5], 0, 1e-6);
    assert_near(t[10], 2, 1e-6);
    assert_true(t[12] == 1.0f && t[13] == 2.0f && t[14] == 3.0f && t[15] == 1.0f);
    assert_true(s->meshes[1].transform[12] == 7.0f && s->meshes[1].transform[14] == 9.0f);
    /* Winding: unchanged for a rotation, swapped for the mirror. */
    const uint32_t same[3] = {0, 1, 2}, swapped[3] = {0, 2, 1};
    assert_memory_equal(s->meshes[0].indices, same, sizeof same);
    assert_memory_equal(s->meshes[1].indices, same, sizeof same);
    assert_memory_equal(s->meshes[2].indices, swapped, sizeof swapped);
    assert_true(s->meshes[2].transform[0] == -1.0f);
    illum_scene_destroy(s);

    /* Draw order: depth first, children in listed order. */
    float tag[3] = {0, 0, 0};
    (void)tag;
    assert_int_equal(load("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scenes\":[{\"nodes\":[3,0]}],\"nodes\":["
                          "{\"mesh\":0,\"translation\":[0,0,1],\"children\":[2,1]},"
                          "{\"mesh\":0,\"translation\":[0,0,2]},"
                          "{\"mesh\":0,\"translation\":[0,0,3]},"
                          "{\"mesh\":0,\"translation\":[0,0,4]}]}",
                          &b, &cap, &s),
                     ILLUM_OK);
    assert_int_equal(s->mesh_count, 4);
    const float order[4] = {4, 1, 4, 3}; /* node 3, node 0, node 2 (1 + 3), node 1 (1 + 2) */
    for (int i = 0; i < 4; i++) assert_true(s->meshes[i].transform[14] == order[i]);
    illum_scene_destroy(s);
}

static void test_scenes(void **state) {
    (void)state;
    bin b = tri_bin();
    const char *j = "{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"scene\":1,\"scenes\":["
                    "{\"nodes\":[0]},{\"nodes\":[1,2]},{\"nodes\":[],"
                    "\"extras\":{\"illum\":{\"ambient\":[0.25,0.5,1]}}}],"
                    "\"nodes\":[{\"mesh\":0},{\"mesh\":0},{\"mesh\":0}]}";
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load_opts(j, &b, 0, 0, &cap, &s), ILLUM_OK); /* default: scene 1 */
    assert_int_equal(s->mesh_count, 2);
    illum_scene_destroy(s);
    assert_int_equal(load_opts(j, &b, 1, 0, &cap, &s), ILLUM_OK); /* --scene 1 → scene 0 */
    assert_int_equal(s->mesh_count, 1);
    assert_true(s->ambient[0] == 0.05f);
    illum_scene_destroy(s);
    assert_int_equal(load_opts(j, &b, 3, 0, &cap, &s), ILLUM_OK);
    assert_int_equal(s->mesh_count, 0);
    assert_true(s->ambient[0] == 0.25f && s->ambient[1] == 0.5f && s->ambient[2] == 1.0f);
    illum_scene_destroy(s);
    cap = (support_log){0};
    assert_int_equal(load_opts(j, &b, 4, 0, &cap, &s), ILLUM_NOT_FOUND);
    assert_non_null(strstr(cap.text, "no scene 3"));
    /* No scenes at all: every root node. */
    assert_int_equal(load("{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"nodes\":[{\"mesh\":0,\"children\":[1]},"
                          "{\"mesh\":0},{\"mesh\":0}]}",
                          &b, &cap, &s),
                     ILLUM_OK);
    assert_int_equal(s->mesh_count, 3);
    illum_scene_destroy(s);
}

static void test_cameras(void **state) {
    (void)state;
    bin b = tri_bin();
    /* Camera nodes 1 (ortho, child of 3), 2 (perspective, infinite), 4
     * (perspective, finite); scene roots in the order 3, 2, 4, 0. */
    const char *j = "{" ASSET "," TRI_VIEWS "," TRI_MESH ",\"cameras\":["
                    "{\"type\":\"orthographic\",\"orthographic\":{\"xmag\":3,\"ymag\":2,\"znear\":0.5,\"zfar\":50}},"
                    "{\"type\":\"perspective\",\"perspective\":{\"yfov\":0.7,\"znear\":0.1}},"
                    "{\"type\":\"perspective\",\"perspective\":{\"yfov\":1.0,\"znear\":0.2,\"zfar\":20,"
                    "\"aspectRatio\":1.5}}],"
                    "\"scenes\":[{\"nodes\":[3,2,4,0]}],\"nodes\":["
                    "{\"mesh\":0},"
                    "{\"camera\":0,\"translation\":[0,0,5]},"
                    "{\"camera\":1,\"translation\":[1,2,3],\"scale\":[3,3,3]},"
                    "{\"translation\":[10,0,0],\"children\":[1]},"
                    "{\"camera\":2,\"rotation\":[0,0.70710678118654752,0,0.70710678118654752]}]}";
    support_log cap = {0};
    illum_scene *s;
    /* Default: node 1, the lowest camera node index. */
    assert_int_equal(load_opts(j, &b, 0, 0, &cap, &s), ILLUM_OK);
    assert_true(s->has_camera);
    assert_int_equal(s->camera.projection, ILLUM_PROJECTION_ORTHOGRAPHIC);
    assert_true(s->camera.ymag == 2.0f && s->camera.znear == 0.5f && s->camera.zfar == 50.0f);
    /* Eye at (10, 0, 5): view translates by minus that. */
    assert_true(s->camera.view[12] == -10.0f && s->camera.view[14] == -5.0f && s->camera.view[0] == 1.0f);
    illum_scene_destroy(s);
    /* --camera 2: node 2, scale removed, infinite far plane. */
    assert_int_equal(load_opts(j, &b, 0, 2, &cap, &s), ILLUM_OK);
    assert_int_equal(s->camera.projection, ILLUM_PROJECTION_PERSPECTIVE);
    assert_true(s->camera.yfov == 0.7f && s->camera.znear == 0.1f && s->camera.zfar == 0.0f);
    assert_true(s->camera.view[0] == 1.0f && s->camera.view[5] == 1.0f && s->camera.view[10] == 1.0f);
    assert_true(s->camera.view[12] == -1.0f && s->camera.view[13] == -2.0f &&
                s->camera.view[14] == -3.0f);
    illum_scene_destroy(s);
    /* --camera 3: node 4, turned 90° about +Y: it looks down world −X, so
     * the world point (−1, 0, 0) is at view (0, 0, −1). */
    assert_int_equal(load_opts(j, &b, 0, 3, &cap, &s), ILLUM_OK);
    assert_true(s->camera.zfar == 20.0f);
    const float *v = s->camera.view;
    double p[3] = {-1, 0, 0}, q[3];
    for (int r = 0; r < 3; r++) q[r] = v[r] * p[0] + v[4 + r] * p[1] + v[8 + r] * p[2] + v[12 + r];
    assert_near(q[0], 0, 1e-6);
    assert_near(q[1], 0, 1e-6);
    assert_near(q[2], -1, 1e-6);
    illum_scene_destroy(s);
    /* extras.illum.view (as the writer stores it) wins while it matches the
     * node, and is ignored once it does not. */
    const char *jv = "{" ASSET ",\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":1,"
                     "\"znear\":0.1}}],\"nodes\":[{\"camera\":0,\"translation\":[%s,0,0],\"extras\":"
                     "{\"illum\":{\"view\":[1,0,0,0, 0,1,0,0, 0,0,1,0, -2.0000001,0,0,1]}}}]}";
    char jj[1024];
    snprintf(jj, sizeof jj, jv, "2");
    assert_int_equal(load(jj, NULL, &cap, &s), ILLUM_OK);
    assert_true(s->camera.view[12] == -2.0000001f);
    illum_scene_destroy(s);
    snprintf(jj, sizeof jj, jv, "3");
    assert_int_equal(load(jj, NULL, &cap, &s), ILLUM_OK);
    assert_true(s->camera.view[12] == -3.0f);
    illum_scene_destroy(s);
    cap = (support_log){0};
    assert_int_equal(load_opts(j, &b, 0, 4, &cap, &s), ILLUM_NOT_FOUND);
    assert_non_null(strstr(cap.text, "camera"));
    /* A camera that is no camera. */
    expect_fail("{" ASSET ",\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":0,"
                "\"znear\":0.1}}],\"nodes\":[{\"camera\":0}]}",
                NULL, ILLUM_PARSE_ERROR, "camera 0");
    expect_fail("{" ASSET ",\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":1,"
                "\"znear\":0.1}}],\"nodes\":[{\"camera\":0,\"scale\":[0,1,1]}]}",
                NULL, ILLUM_PARSE_ERROR, "singular");
}

static void test_lights(void **state) {
    (void)state;
    bin b = tri_bin();
    double h = sqrt(0.5);
    char j[4096];
    /* Directional turned −90° about X (it shines down −Y), point in a
     * translated parent with range, spot with cone angles, default colour. */
    snprintf(j, sizeof j,
             "{" ASSET ",\"extensionsUsed\":[\"KHR_lights_punctual\"],\"extensions\":{\"KHR_lights_punctual\":"
             "{\"lights\":[{\"type\":\"directional\",\"color\":[1,0.5,0.25],\"intensity\":3},"
             "{\"type\":\"point\",\"intensity\":100,\"range\":7},"
             "{\"type\":\"spot\",\"intensity\":5,\"spot\":{\"innerConeAngle\":0.2,\"outerConeAngle\":0.6}}]}},"
             TRI_VIEWS "," TRI_MESH ",\"scenes\":[{\"nodes\":[0,1,3]}],\"nodes\":["
             "{\"rotation\":[%.17g,0,0,%.17g],\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}},"
             "{\"translation\":[1,1,1],\"children\":[2]},"
             "{\"translation\":[2,3,4],\"extensions\":{\"KHR_lights_punctual\":{\"light\":1}}},"
             "{\"translation\":[0,5,0],\"scale\":[4,4,4],\"extensions\":{\"KHR_lights_punctual\":{\"light\":2}}},"
             "{\"extensions\":{\"KHR_lights_punctual\":{\"light\":2}}}]}",
             -h, h);
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(s->light_count, 3); /* node 4 is in no scene */
    const illum_light *l = s->lights;
    assert_int_equal(l[0].type, ILLUM_LIGHT_DIRECTIONAL);
    assert_true(l[0].color[1] == 0.5f && l[0].intensity == 3.0f);
    assert_near(l[0].direction[0], 0, 1e-6);
    assert_near(l[0].direction[1], -1, 1e-6);
    assert_near(l[0].direction[2], 0, 1e-6);
    assert_int_equal(l[1].type, ILLUM_LIGHT_POINT);
    assert_true(l[1].position[0] == 3.0f && l[1].position[1] == 4.0f && l[1].position[2] == 5.0f);
    assert_true(l[1].range == 7.0f && l[1].color[0] == 1.0f && l[1].intensity == 100.0f);
    assert_int_equal(l[2].type, ILLUM_LIGHT_SPOT);
    assert_true(l[2].inner_cone == 0.2f && l[2].outer_cone == 0.6f && l[2].range == 0.0f);
    assert_true(l[2].position[1] == 5.0f);
    /* Scaled node: the direction is still a unit −Z. */
    assert_true(l[2].direction[0] == 0.0f && l[2].direction[2] == -1.0f);
    illum_scene_destroy(s);
    expect_fail("{" ASSET ",\"extensions\":{\"KHR_lights_punctual\":{\"lights\":[{\"type\":\"spot\","
                "\"spot\":{\"innerConeAngle\":0.8,\"outerConeAngle\":0.6}}]}},"
                "\"nodes\":[{\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}}]}",
                NULL, ILLUM_PARSE_ERROR, "cone");
    expect_fail("{" ASSET ",\"extensions\":{\"KHR_lights_punctual\":{\"lights\":[{\"type\":\"point\","
                "\"range\":-1}]}},\"nodes\":[{\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}}]}",
                NULL, ILLUM_PARSE_ERROR, "range");
}

static void test_materials(void **state) {
    (void)state;
    bin b = tri_bin();
    const char *j =
        "{" ASSET "," TRI_VIEWS ",\"materials\":["
        /* 0: defaults: base 1, metallic 1, roughness 1. */
        "{},"
        /* 1: dielectric, roughness 0.5: n = 2/0.0625 − 2 = 30. */
        "{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,0.25,1,1],\"metallicFactor\":0,"
        "\"roughnessFactor\":0.5},\"doubleSided\":true},"
        /* 2: half metallic, roughness 0 → 0.01 → n clamped to 16384. */
        "{\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,0.5,0,1],\"metallicFactor\":0.5,"
        "\"roughnessFactor\":0}},"
        /* 3: extras override kd and shininess only: ka follows the new kd. */
        "{\"pbrMetallicRoughness\":{\"metallicFactor\":0},\"extras\":{\"illum\":{\"kd\":[0.1,0.2,0.3],"
        "\"shininess\":7}}},"
        /* 4: every field given. */
        "{\"extras\":{\"illum\":{\"ka\":[0.01,0.02,0.03],\"kd\":[0.1,0.2,0.3],\"ks\":[0.4,0.5,0.6],"
        "\"shininess\":0}},\"emissiveFactor\":[0.5,0.25,1],"
        "\"extensions\":{\"KHR_materials_emissive_strength\":{\"emissiveStrength\":4}}}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"material\":4},"
        "{\"attributes\":{\"POSITION\":0}}]}],\"nodes\":[{\"mesh\":0}]}";
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(s->material_count, 6); /* five + the default one */
    const illum_material *m = s->materials;
    assert_true(m[0].kd[0] == 0.0f && m[0].ks[0] == 1.0f && m[0].ka[0] == 0.0f);
    assert_true(m[0].shininess == 1.0f); /* 2/1 − 2 = 0 → clamped to 1 */
    assert_true(m[1].kd[0] == 0.5f && m[1].kd[1] == 0.25f && m[1].kd[2] == 1.0f);
    assert_true(m[1].ks[0] == 0.04f && m[1].ka[1] == 0.25f && m[1].shininess == 30.0f);
    assert_true(m[1].double_sided && !m[0].double_sided);
    assert_true(m[2].kd[0] == 0.5f && m[2].kd[1] == 0.25f && m[2].kd[2] == 0.0f);
    assert_near(m[2].ks[0], 0.02 + 0.5, 1e-7);
    assert_near(m[2].ks[2], 0.02, 1e-7);
    assert_true(m[2].shininess == 16384.0f);
    assert_true(m[3].kd[1] == 0.2f && m[3].ka[1] == 0.2f && m[3].ks[0] == 0.04f &&
                m[3].shininess == 7.0f);
    assert_true(m[4].ka[2] == 0.03f && m[4].kd[2] == 0.3f && m[4].ks[2] == 0.6f &&
                m[4].shininess == 0.0f);
    /* Emission: emissiveFactor × KHR_materials_emissive_strength. */
    assert_true(m[4].emissive[0] == 2.0f && m[4].emissive[1] == 1.0f && m[4].emissive[2] == 4.0f);
    assert_true(m[0].emissive[0] == 0.0f && m[5].emissive[2] == 0.0f);
    assert_int_equal(s->meshes[0].material, 4);
    assert_int_equal(s->meshes[1].material, 5);
    assert_true(m[5].kd[0] == 0.8f);
    illum_scene_destroy(s);
}

static void test_skipped_with_one_warning(void **state) {
    (void)state;
    bin b = tri_bin();
    /* Three point/line primitives, two materials textured by a missing
     * image, a skin, morph targets: one warning each (the image's once), no
     * error, the triangles still drawn. */
    const char *j =
        "{" ASSET "," TRI_VIEWS ",\"images\":[{\"uri\":\"missing.png\"}],"
        "\"textures\":[{\"source\":0}],"
        "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}},"
        "{\"normalTexture\":{\"index\":0}}],"
        "\"skins\":[{\"joints\":[1]}],"
        "\"meshes\":[{\"primitives\":["
        "{\"attributes\":{\"POSITION\":0},\"mode\":0},{\"attributes\":{\"POSITION\":0},\"mode\":1},"
        "{\"attributes\":{\"POSITION\":0},\"material\":0,\"targets\":[{\"POSITION\":1}]},"
        "{\"attributes\":{\"POSITION\":0},\"mode\":3},"
        "{\"attributes\":{\"POSITION\":0},\"material\":1,\"targets\":[{\"POSITION\":1}]}]}],"
        "\"nodes\":[{\"mesh\":0,\"skin\":0},{\"mesh\":0}]}";
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    assert_int_equal(cap.errors, 0);
    assert_int_equal(s->mesh_count, 4);
    if (cap.warnings != 4) print_error("%s", cap.text);
    assert_int_equal(cap.warnings, 4);
    assert_non_null(strstr(cap.text, "image 0: an external file"));
    assert_non_null(strstr(cap.text, "its textures are dropped"));
    assert_int_equal(s->texture_count, 0);
    assert_non_null(strstr(cap.text, "3 point and line primitives skipped"));
    assert_non_null(strstr(cap.text, "skins ignored"));
    assert_non_null(strstr(cap.text, "morph targets ignored"));
    illum_scene_destroy(s);
}

static void test_nonfinite_positions_warn_once(void **state) {
    (void)state;
    bin b = {0};
    float pos[9] = {0, 0, 0, INFINITY, 0, 0, 0, NAN, 0};
    put(&b, pos, sizeof pos);
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load("{" ASSET ",\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
                          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
                          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]},"
                          "{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                          "\"nodes\":[{\"mesh\":0},{\"mesh\":1},{\"mesh\":0}]}",
                          &b, &cap, &s),
                     ILLUM_OK);
    assert_int_equal(s->mesh_count, 3);
    assert_int_equal(cap.warnings, 1);
    assert_non_null(strstr(cap.text, "non-finite"));
    assert_true(isinf(s->meshes[0].positions[3]));
    illum_scene_destroy(s);
}

/* A .gltf with an external .bin, by path; then the .bin missing. */
static void test_external_files(void **state) {
    (void)state;
    char dir[] = "/tmp/illum_gltf_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char gltf[256], binp[256];
    snprintf(gltf, sizeof gltf, "%s/tri.gltf", dir);
    snprintf(binp, sizeof binp, "%s/tri data.bin", dir);
    bin b = tri_bin();
    FILE *f = fopen(binp, "wb");
    fwrite(b.data, 1, b.len, f);
    fclose(f);
    f = fopen(gltf, "w");
    fputs("{" ASSET ",\"buffers\":[{\"byteLength\":72,\"uri\":\"tri%20data.bin\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
          "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
          TRI_MESH ",\"nodes\":[{\"mesh\":0}]}",
          f);
    fclose(f);
    support_log cap = {0};
    illum_gltf_options o = {.logger = {support_log_fn, &cap}};
    illum_scene *s;
    assert_int_equal(illum_scene_load_gltf(gltf, &o, &s), ILLUM_OK);
    assert_memory_equal(s->meshes[0].normals, TRI_NRM, sizeof TRI_NRM);
    illum_scene_destroy(s);
    unlink(binp);
    cap = (support_log){0};
    assert_int_equal(illum_scene_load_gltf(gltf, &o, &s), ILLUM_IO_ERROR);
    assert_non_null(strstr(cap.text, gltf));
    assert_non_null(strstr(cap.text, "tri data.bin"));
    unlink(gltf);
    rmdir(dir);
}

/* ---- Rendering ---------------------------------------------------------- */

static const illum_shading MODES[3] = {ILLUM_SHADING_FLAT, ILLUM_SHADING_GOURAUD,
                                       ILLUM_SHADING_PHONG};
static const char *const MODE_NAMES[3] = {"flat", "gouraud", "phong"};

/* Renders s; returns a copy of the RGBA floats (caller frees) and, when
 * depth is not NULL, of the Z plane into *depth. */
static float *render_z(const illum_scene *s, int w, int h, illum_shading mode, bool reference, float **depth) {
    illum_renderer *r;
    illum_renderer_desc d = {.width = w, .height = h, .shading = mode, .reference = reference,
                             .depth = depth != NULL};
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, s), ILLUM_OK);
    illum_image img;
    illum_renderer_image(r, &img);
    assert_int_equal(img.width, w);
    assert_int_equal(img.height, h);
    size_t n = (size_t)w * (size_t)h * 4;
    float *copy = malloc(n * sizeof(float));
    assert_non_null(copy);
    memcpy(copy, img.rgba, n * sizeof(float));
    if (depth) {
        *depth = malloc(n / 4 * sizeof(float));
        assert_non_null(*depth);
        memcpy(*depth, img.depth, n / 4 * sizeof(float));
    }
    illum_renderer_destroy(r);
    return copy;
}

static float *render(const illum_scene *s, int w, int h, illum_shading mode, bool reference) {
    return render_z(s, w, h, mode, reference, NULL);
}

/* The inputs of each pixel's own bound (SHADING.md §8), through the public
 * API alone: the same geometry drawn with other materials covers the same
 * pixels with the same winners, so
 *   - the material: each material k made black (k_a = k_d = k_s = 0) and
 *     emitting (k + 1, 0, 0), rendered flat — the colour is the emission
 *     exactly, C = 0 + E (§9);
 *   - the vertex-colour tint (COLOR_0, multiplying k_a and k_d; only when
 *     a mesh has one): k_a = 1, k_d = k_s = 0, ambient 1, the Gouraud
 *     reference — the colour is the interpolated tint;
 *   - the position: the reference's Z at the pixel centre, back through
 *     the camera's projection (scene_camera, as the renderer has it).
 * mat[p] is the material index, UINT32_MAX where nothing is covered. */
typedef struct pixel_inputs {
    uint32_t *mat;
    float *tint; /* 3 a pixel, or NULL: no vertex colours */
} pixel_inputs;

static pixel_inputs find_pixel_inputs(illum_scene *s, int w, int h) {
    size_t n = (size_t)w * (size_t)h, nm = s->material_count;
    illum_material *saved = malloc(nm * sizeof *saved);
    assert_true(nm == 0 || saved);
    if (nm) memcpy(saved, s->materials, nm * sizeof *saved);
    pixel_inputs in = {.mat = malloc(n * sizeof(uint32_t))};
    assert_non_null(in.mat);
    for (size_t k = 0; k < nm; k++)
        s->materials[k] = (illum_material){.shininess = saved[k].shininess, .double_sided = saved[k].double_sided,
                                           .emissive = {(float)(k + 1), 0, 0}};
    float *ids = render(s, w, h, ILLUM_SHADING_FLAT, false);
    for (size_t p = 0; p < n; p++) {
        const float *px = &ids[4 * p];
        in.mat[p] = UINT32_MAX;
        if (px[3] == 0.0f) continue;
        float id = px[0] - 1.0f;
        if (!(id >= 0.0f && id < (float)nm && id == floorf(id)))
            fail_msg("pixel %zu: material id %g of %zu", p, (double)px[0], nm);
        in.mat[p] = (uint32_t)id;
    }
    free(ids);
    bool colours = false;
    for (size_t k = 0; k < s->mesh_count; k++) colours = colours || s->meshes[k].colors;
    if (colours) {
        float ambient[3];
        memcpy(ambient, s->ambient, sizeof ambient);
        for (int c = 0; c < 3; c++) s->ambient[c] = 1.0f;
        for (size_t k = 0; k < nm; k++)
            s->materials[k] = (illum_material){.ka = {1, 1, 1}, .double_sided = saved[k].double_sided};
        float *t = render(s, w, h, ILLUM_SHADING_GOURAUD, true);
        in.tint = malloc(3 * n * sizeof(float));
        assert_non_null(in.tint);
        for (size_t p = 0; p < n; p++)
            for (int c = 0; c < 3; c++) in.tint[3 * p + c] = t[4 * p + c];
        free(t);
        memcpy(s->ambient, ambient, sizeof ambient);
    }
    if (nm) memcpy(s->materials, saved, nm * sizeof *saved);
    free(saved);
    return in;
}

/* Renders s in every mode, normal and reference path: no NaN, identical
 * coverage; Phong within the half bound of each pixel's own M and Σ_s
 * (support_bound). Returns the covered fraction. */
static double check_against_reference(illum_scene *s, const char *what, int w, int h) {
    size_t n = (size_t)w * (size_t)h;
    pixel_inputs in = find_pixel_inputs(s, w, h);
    illum_camera cam;
    scene_camera(s, (double)w / h, &cam);
    bool ortho = cam.projection == ILLUM_PROJECTION_ORTHOGRAPHIC;
    double view[16], sy = ortho ? 1.0 / cam.ymag : 1.0 / tan(0.5 * cam.yfov), sx = sy / ((double)w / h);
    for (int i = 0; i < 16; i++) view[i] = cam.view[i];
    size_t nl = light_env_count(s);
    light_src *ls = malloc(nl * sizeof *ls);
    light_src_d *lds = malloc(nl * sizeof *lds);
    assert_true(ls && lds);
    light_env env;
    light_env_build(s, view, false, ortho, ls, lds, &env);
    double covered = 0.0;
    for (int m = 0; m < 3; m++) {
        float *z = NULL;
        float *img = render(s, w, h, MODES[m], false), *ref = render_z(s, w, h, MODES[m], true, &z);
        double max_err = 0.0, sum2 = 0.0, cov = 0.0, worst = 0.0, tight = INFINITY;
        size_t over = 0;
        for (size_t p = 0; p < n; p++) {
            const float *a = &img[4 * p], *b = &ref[4 * p];
            for (int c = 0; c < 4; c++) {
                if (isnan(a[c]) || isnan(b[c])) print_error("%s %s: NaN at pixel %zu\n", what, MODE_NAMES[m], p);
                assert_false(isnan(a[c]) || isnan(b[c]));
            }
            if (a[3] != b[3]) print_error("%s %s: coverage differs at pixel %zu\n", what, MODE_NAMES[m], p);
            assert_true(a[3] == b[3]);
            if (a[3] == 0.0f) continue;
            cov += a[3];
            assert_true(in.mat[p] != UINT32_MAX);
            double bound[3] = {0, 0, 0};
            if (MODES[m] == ILLUM_SHADING_PHONG) {
                const illum_material *mt = &s->materials[in.mat[p]];
                int x = (int)(p % (size_t)w), y = (int)(p / (size_t)w);
                double xn = (x + 0.5) * 2.0 / w - 1.0, yn = 1.0 - (y + 0.5) * 2.0 / h, zv = z[p];
                light_point_d pt = {.p = {xn / sx * (ortho ? 1.0 : zv), yn / sy * (ortho ? 1.0 : zv), -zv},
                                    .shininess = mt->shininess};
                for (int c = 0; c < 3; c++) {
                    double t = in.tint ? in.tint[3 * p + c] : 1.0;
                    pt.ka[c] = mt->ka[c] * t, pt.kd[c] = mt->kd[c] * t, pt.ks[c] = mt->ks[c];
                }
                support_bound(&env, &pt, ILLUM_PRECISION_HALF, bound);
                /* the inputs are the pixel's: C_ref − E ≤ M ≤ 2¹² · bound */
                for (int c = 0; c < 3; c++)
                    if (!((double)b[c] - mt->emissive[c] <= 0x1p12 * bound[c] * (1.0 + 0x1p-20) + 1e-30))
                        fail_msg("%s: pixel %zu channel %d: C_ref %.9g beyond M %.9g: wrong inputs", what, p, c,
                                 (double)b[c], 0x1p12 * bound[c]);
            }
            for (int c = 0; c < 3; c++) {
                double e = fabs((double)a[c] - b[c]);
                max_err = fmax(max_err, e);
                sum2 += e * e;
                if (MODES[m] != ILLUM_SHADING_PHONG) continue;
                tight = fmin(tight, bound[c]);
                worst = fmax(worst, e / bound[c]);
                if (!(e <= bound[c])) {
                    if (over < 5)
                        print_error("%s phong: pixel (%zu, %zu) channel %d: |%.9g - %.9g| = %.3g > bound %.3g\n",
                                    what, p % (size_t)w, p / (size_t)w, c, (double)a[c], (double)b[c], e, bound[c]);
                    over++;
                }
            }
        }
        printf("  %-28s %-8s covered %5.1f%%  max |C - C_ref| %.3g  rms %.3g", what, MODE_NAMES[m],
               100.0 * cov / (double)n, max_err, cov > 0 ? sqrt(sum2 / (3 * cov)) : 0.0);
        if (MODES[m] == ILLUM_SHADING_PHONG)
            printf("  (worst %.3f of the pixel's half bound, smallest bound %.3g)", worst, tight);
        printf("\n");
        if (over) print_error("%s: %zu Phong channels beyond their pixel's half bound\n", what, over);
        assert_int_equal(over, 0);
        covered = cov / (double)n;
        free(img);
        free(ref);
        free(z);
    }
    free(ls), free(lds);
    free(in.mat), free(in.tint);
    return covered;
}

/* Each committed scene of scenes/ (ILLUM_SCENES), each of its glTF scenes. */
static void check_committed(const char *dir, const char *name, void *count) {
    char path[2048];
    snprintf(path, sizeof path, "%.1000s/%.1000s", dir, name);
    for (unsigned sc = 1;; sc++) {
        support_log cap = {0};
        illum_gltf_options o = {.scene = sc, .logger = {support_log_fn, &cap}};
        illum_scene *s;
        illum_result r = illum_scene_load_gltf(path, &o, &s);
        if (r == ILLUM_NOT_FOUND && sc > 1) break;
        if (r != ILLUM_OK || cap.warnings) print_error("%s: %s\n%s", name, illum_result_str(r), cap.text);
        assert_int_equal(r, ILLUM_OK);
        assert_int_equal(cap.warnings, 0);
        assert_true(s->has_camera);
        char what[256];
        snprintf(what, sizeof what, "%.200s #%u", name, sc - 1);
        double cov = check_against_reference(s, what, 320, 180);
        assert_true(cov > 0.05); /* the camera sees the scene */
        illum_scene_destroy(s);
        ++*(int *)count;
    }
}

/* mirrored.glb, scene 1: a shape and its mirror image about x = 0, the eye
 * and a light on that plane. Right must be left mirrored — in coverage and
 * colour — which holds only when the mirrored node's winding is flipped and
 * its normals point outward (faceted: face normals). */
static void test_mirror_symmetry(void **state) {
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s/mirrored.glb", support_input_path("ILLUM_SCENES", "scenes"));
    support_need(path, SUPPORT_COMMITTED, "(or set ILLUM_SCENES)");
    illum_gltf_options o = {.scene = 2};
    illum_scene *s;
    assert_int_equal(illum_scene_load_gltf(path, &o, &s), ILLUM_OK);
    const int w = 320, h = 180;
    for (int m = 0; m < 3; m++) {
        float *img = render(s, w, h, MODES[m], false);
        size_t both = 0, one = 0, bad = 0;
        double peak = 0.0;
        for (int i = 0; i < w * h * 4; i++) peak = fmax(peak, img[i]);
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w / 2; x++) {
                const float *a = &img[4 * (y * w + x)], *b = &img[4 * (y * w + w - 1 - x)];
                if (a[3] != b[3]) {
                    one++;
                    continue;
                }
                if (a[3] == 0.0f) continue;
                both++;
                for (int c = 0; c < 3; c++)
                    if (fabs(a[c] - b[c]) > 1e-4 * peak) bad++;
            }
        printf("  mirror %-8s %zu pixel pairs covered, %zu covered on one side only, %zu "
               "colours differ\n", MODE_NAMES[m], both, one, bad);
        assert_true(both > 1000);
        assert_true(one * 100 <= both); /* ties of the top-left rule only */
        assert_true(bad * 100 <= both);
        free(img);
    }
    illum_scene_destroy(s);
}

static void test_committed_scenes(void **state) {
    (void)state;
    const char *dir = support_input_path("ILLUM_SCENES", "scenes");
    support_need(dir, SUPPORT_COMMITTED, "(or set ILLUM_SCENES)");
    DIR *d = opendir(dir);
    if (!d) fail_msg("%s: cannot open the folder", dir);
    struct dirent *e;
    char names[64][256];
    int n = 0, rendered = 0;
    while ((e = readdir(d)) && n < 64) {
        size_t len = strlen(e->d_name);
        if ((len > 5 && !strcmp(e->d_name + len - 5, ".gltf")) ||
            (len > 4 && !strcmp(e->d_name + len - 4, ".glb")))
            snprintf(names[n++], sizeof names[0], "%s", e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], (int (*)(const void *, const void *))strcmp);
    for (int i = 0; i < n; i++) check_committed(dir, names[i], &rendered);
    assert_true(n >= 5);
    assert_true(rendered >= n);
}

/* ---- Textures (SHADING.md §10) ------------------------------------------ */

static const uint8_t TEX_PX[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 10, 20, 30, 40};

/* A 2 × 2 RGBA PNG of TEX_PX in memory (libpng's simplified API). */
static unsigned char *tex_png(size_t *n) {
    png_image img = {.version = PNG_IMAGE_VERSION, .width = 2, .height = 2, .format = PNG_FORMAT_RGBA};
    png_alloc_size_t size = 0;
    assert_true(png_image_write_to_memory(&img, NULL, &size, 0, TEX_PX, 0, NULL));
    unsigned char *buf = malloc(size);
    assert_true(png_image_write_to_memory(&img, buf, &size, 0, TEX_PX, 0, NULL));
    *n = size;
    return buf;
}

/* The triangle with TEXCOORD_0 (accessor 2) and material 0, whose base
 * colour is texture 0 (KHR_texture_transform: offset (0.5, 0), scale
 * (2, 3)) and whose occlusion (strength 0.25) and normal (scale 0.5)
 * textures are texture 1; images is the images array. */
static char *textured_json(const char *images, bin *b) {
    static const float uv[6] = {0, 0, 1, 0, 0, 1};
    *b = tri_bin();
    put(b, uv, sizeof uv);
    char *j = malloc(8192 + strlen(images));
    sprintf(j,
            "{" ASSET ",\"extensionsUsed\":[\"KHR_texture_transform\"],"
            "\"buffers\":[@BUF@],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},"
            "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":72,\"byteLength\":24}],"
            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"}],"
            "\"images\":%s,"
            "\"samplers\":[{\"wrapS\":33648,\"wrapT\":33071,\"magFilter\":9728,\"minFilter\":9985}],"
            "\"textures\":[{\"source\":0,\"sampler\":0},{\"source\":0}],"
            "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,0.6,0.7,1],"
            "\"metallicFactor\":0.3,\"roughnessFactor\":0.4,\"baseColorTexture\":{\"index\":0,"
            "\"extensions\":{\"KHR_texture_transform\":{\"offset\":[0.5,0],\"scale\":[2,3]}}}},"
            "\"occlusionTexture\":{\"index\":1,\"strength\":0.25},\"normalTexture\":{\"index\":1,\"scale\":0.5}}],"
            "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2},"
            "\"material\":0}]}],\"nodes\":[{\"mesh\":0}]}",
            images);
    return j;
}

/* The one warning of a good textured file: its normal texture lacks TANGENT. */
static void expect_tangent_warning(const support_log *cap) {
    if (cap->warnings != 1) print_error("%s", cap->text);
    assert_int_equal(cap->warnings, 1);
    assert_non_null(strstr(cap->text, "without TANGENT"));
}

static void check_textured(const illum_scene *s) {
    assert_int_equal(s->texture_count, 2); /* texture 0 sRGB; texture 1 linear (one image) */
    const scene_texture *t = &s->textures[0];
    assert_int_equal(t->w[0], 2);
    assert_int_equal(t->h[0], 2);
    assert_memory_equal(t->texels, TEX_PX, sizeof TEX_PX);
    assert_true(t->srgb && !s->textures[1].srgb);
    assert_int_equal(t->sampler.wrap_s, ILLUM_WRAP_MIRRORED_REPEAT);
    assert_int_equal(t->sampler.wrap_t, ILLUM_WRAP_CLAMP);
    assert_int_equal(t->sampler.mag_filter, ILLUM_FILTER_NEAREST);
    assert_int_equal(t->sampler.min_filter, ILLUM_FILTER_LINEAR_MIPMAP_NEAREST);
    assert_int_equal(s->textures[1].sampler.min_filter, ILLUM_FILTER_LINEAR_MIPMAP_LINEAR);
    const illum_material *m = &s->materials[0];
    assert_int_equal(m->base_color_texture.texture, 1);
    assert_int_equal(m->occlusion_texture.texture, 2);
    assert_int_equal(m->normal_texture.texture, 2);
    assert_true(m->occlusion_texture.scale == 0.25f && m->normal_texture.scale == 0.5f);
    const float want[6] = {2, 0, 0, 3, 0.5f, 0};
    for (int k = 0; k < 6; k++) assert_true(m->base_color_texture.transform[k] == want[k]);
    assert_true(m->base_color[1] == 0.6f && m->metallic == 0.3f && m->roughness == 0.4f);
    assert_non_null(s->meshes[0].texcoords[0]);
    assert_true(s->meshes[0].texcoords[0][2] == 1.0f);
}

/* The image as a data: URI, through a bufferView, and as a file beside
 * the glTF: the same texels, sampler and material. */
static void test_texture_sources(void **state) {
    (void)state;
    size_t n;
    unsigned char *png = tex_png(&n);
    char *b64 = base64(png, n);
    char images[4096];
    bin b;
    /* data: URI */
    snprintf(images, sizeof images, "[{\"uri\":\"data:image/png;base64,%s\"}]", b64);
    char *j = textured_json(images, &b);
    support_log cap = {0};
    illum_scene *s;
    assert_int_equal(load(j, &b, &cap, &s), ILLUM_OK);
    expect_tangent_warning(&cap);
    check_textured(s);
    illum_scene_destroy(s);
    free(j);
    /* bufferView: the PNG after the geometry, in the same buffer */
    j = textured_json("[{\"bufferView\":3,\"mimeType\":\"image/png\"}]", &b);
    size_t off = put(&b, png, n);
    char *j2 = malloc(strlen(j) + 128), *at = strstr(j, "\"accessors\"");
    sprintf(j2, "%.*s,{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}],%s", (int)(at - j - 2), j, off, n, at);
    memset(&cap, 0, sizeof cap);
    assert_int_equal(load(j2, &b, &cap, &s), ILLUM_OK);
    expect_tangent_warning(&cap);
    check_textured(s);
    illum_scene_destroy(s);
    free(j), free(j2);
    /* a file beside the glTF (its name with a %20 escape) */
    char dir[256], path[512];
    support_temp_dir("gltf_tex", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/t x.png", dir);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(png, 1, n, f), n);
    fclose(f);
    j = textured_json("[{\"uri\":\"t%20x.png\"}]", &b);
    char *json = make_json(j, &b);
    snprintf(path, sizeof path, "%s/m.gltf", dir);
    f = fopen(path, "wb");
    assert_non_null(f);
    fputs(json, f);
    fclose(f);
    memset(&cap, 0, sizeof cap);
    illum_gltf_options o = {.logger = {support_log_fn, &cap}};
    assert_int_equal(illum_scene_load_gltf(path, &o, &s), ILLUM_OK);
    expect_tangent_warning(&cap);
    check_textured(s);
    illum_scene_destroy(s);
    /* the same file with the image gone: one warning, textures dropped */
    snprintf(path, sizeof path, "%s/t x.png", dir);
    assert_int_equal(remove(path), 0);
    snprintf(path, sizeof path, "%s/m.gltf", dir);
    memset(&cap, 0, sizeof cap);
    assert_int_equal(illum_scene_load_gltf(path, &o, &s), ILLUM_OK);
    assert_int_equal(cap.warnings, 1);
    assert_non_null(strstr(cap.text, "t x.png"));
    assert_int_equal(s->texture_count, 0);
    assert_int_equal(s->materials[0].base_color_texture.texture, 0);
    illum_scene_destroy(s);
    support_remove_dir(dir);
    free(j), free(json), free(b64), free(png);
}

/* Images that are no image, or a path out of the folder: one warning
 * each, the file still loads, the textures are dropped. */
static void test_bad_images_warn(void **state) {
    (void)state;
    const char *cases[] = {"[{\"uri\":\"data:image/png;base64,AAAAAAAA\"}]",
                           "[{\"uri\":\"../secret.png\"}]", "[{\"uri\":\"/etc/passwd\"}]"};
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        bin b;
        char *j = textured_json(cases[k], &b);
        support_log cap = {0};
        illum_scene *s;
        illum_result r = load(j, &b, &cap, &s);
        if (r != ILLUM_OK || cap.warnings != 1) print_error("case %zu: %s", k, cap.text);
        assert_int_equal(r, ILLUM_OK);
        assert_int_equal(cap.warnings, 1);
        assert_int_equal(cap.errors, 0);
        assert_int_equal(s->texture_count, 0);
        illum_scene_destroy(s);
        free(j);
    }
}

/* ---- External models --------------------------------------------------- */

/* The folder of the external models; the test skips (or, with
 * ILLUM_REQUIRE_EXT=1, fails) when it is absent (support_need). */
static const char *ext_dir(void) {
    const char *d = support_input_path("ILLUM_EXT_SCENES", "../shared/scenes/ext");
    support_need(d, SUPPORT_EXTERNAL, "(set ILLUM_EXT_SCENES)");
    struct stat st;
    if (stat(d, &st) != 0 || !S_ISDIR(st.st_mode)) fail_msg("%s: not a folder", d);
    return d;
}

static char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    s[fread(s, 1, (size_t)n, f)] = 0;
    fclose(f);
    return s;
}

/* index.json's "triangles" for the entry whose "file" is file; −1 if none. */
static long index_triangles(const char *index, const char *file) {
    char key[512];
    snprintf(key, sizeof key, "\"file\": \"%s\"", file);
    const char *p = index ? strstr(index, key) : NULL;
    if (!p) return -1;
    const char *t = strstr(p, "\"triangles\":");
    return t ? strtol(t + 12, NULL, 10) : -1;
}

/* Calls fn for every .gltf / .glb one folder below dir (sorted), with the
 * path relative to dir; returns how many. */
static int each_model(const char *dir, void (*fn)(const char *dir, const char *rel, void *), void *u) {
    struct dirent **sub;
    int n = scandir(dir, &sub, NULL, alphasort), found = 0;
    for (int i = 0; i < n; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, sub[i]->d_name);
        struct stat st;
        if (sub[i]->d_name[0] != '.' && stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
            struct dirent **files;
            int m = scandir(path, &files, NULL, alphasort);
            for (int k = 0; k < m; k++) {
                const char *name = files[k]->d_name;
                size_t len = strlen(name);
                if ((len > 5 && strcmp(name + len - 5, ".gltf") == 0) ||
                    (len > 4 && strcmp(name + len - 4, ".glb") == 0)) {
                    char rel[1024];
                    snprintf(rel, sizeof rel, "%s/%s", sub[i]->d_name, name);
                    fn(dir, rel, u);
                    found++;
                }
                free(files[k]);
            }
            free(files);
        }
        free(sub[i]);
    }
    if (n > 0) free(sub);
    return found;
}

static void check_model(const char *dir, const char *rel, void *index) {
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    support_log cap = {0};
    illum_gltf_options o = {.logger = {support_log_fn, &cap}};
    illum_scene *s;
    illum_result r = illum_scene_load_gltf(path, &o, &s);
    if (r != ILLUM_OK) print_error("%s: %s\n%s", rel, illum_result_str(r), cap.text);
    assert_int_equal(r, ILLUM_OK);
    assert_int_equal(cap.errors, 0);
    illum_scene_info info;
    illum_scene_get_info(s, &info);
    long want = index_triangles(index, rel);
    printf("  %-64s %9llu triangles (index.json: %ld), %d warnings\n", rel,
           (unsigned long long)info.triangles, want, cap.warnings);
    if (want < 0 && support_require_ext())
        fail_msg("%s has no entry in index.json, and ILLUM_REQUIRE_EXT=1 requires one", rel);
    if (want < 0) printf("  note: %s has no entry in index.json\n", rel);
    else assert_int_equal(info.triangles, (uint64_t)want);
    /* Renders in every mode, small: no error, no NaN. */
    for (int m = 0; m < 3; m++) {
        float *img = render(s, 160, 90, MODES[m], false);
        double cov = 0.0;
        for (size_t p = 0; p < 160 * 90 * 4; p++) {
            if (isnan(img[p])) print_error("%s %s: NaN\n", rel, MODE_NAMES[m]);
            assert_false(isnan(img[p]));
            if (p % 4 == 3) cov += img[p];
        }
        if (m == 0) printf("  %-64s covers %.1f%% of 160 x 90\n", "", 100.0 * cov / (160 * 90));
        free(img);
    }
    illum_scene_destroy(s);
    /* no_textures (what the llvmpipe peer draws): the same geometry, no texture */
    o.no_textures = true;
    assert_int_equal(illum_scene_load_gltf(path, &o, &s), ILLUM_OK);
    illum_scene_info plain;
    illum_scene_get_info(s, &plain);
    assert_int_equal(plain.triangles, info.triangles);
    assert_int_equal(plain.textures, 0);
    illum_scene_destroy(s);
}

static void test_ext_models(void **state) {
    (void)state;
    const char *dir = ext_dir();
    char ip[1024];
    snprintf(ip, sizeof ip, "%s/index.json", dir);
    char *index = slurp(ip);
    if (!index && support_require_ext()) fail_msg("%s not found, and ILLUM_REQUIRE_EXT=1 requires it", ip);
    if (!index) printf("  note: no %s, triangle counts not checked\n", ip);
    int n = each_model(dir, check_model, index);
    free(index);
    assert_true(n > 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_null_arguments),
        cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_broken_json),
        cmocka_unit_test(test_bad_references),
        cmocka_unit_test(test_node_graph),
        cmocka_unit_test(test_accessor_bounds),
        cmocka_unit_test(test_index_out_of_range),
        cmocka_unit_test(test_external_buffer_from_memory),
        cmocka_unit_test(test_unsupported_required_extension),
        cmocka_unit_test(test_glb),
        cmocka_unit_test(test_json_mutations),
        cmocka_unit_test(test_minimal_triangle),
        cmocka_unit_test(test_index_types_and_modes),
        cmocka_unit_test(test_shared_vertices_compacted),
        cmocka_unit_test(test_vertex_colors),
        cmocka_unit_test(test_interleaved_sparse_normalized),
        cmocka_unit_test(test_transforms_and_winding),
        cmocka_unit_test(test_scenes),
        cmocka_unit_test(test_cameras),
        cmocka_unit_test(test_lights),
        cmocka_unit_test(test_materials),
        cmocka_unit_test(test_skipped_with_one_warning),
        cmocka_unit_test(test_texture_sources),
        cmocka_unit_test(test_bad_images_warn),
        cmocka_unit_test(test_nonfinite_positions_warn_once),
        cmocka_unit_test(test_external_files),
        cmocka_unit_test(test_committed_scenes),
        cmocka_unit_test(test_mirror_symmetry),
        cmocka_unit_test(test_ext_models),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
