/*
 * badinput — the illum program on truncated, corrupt and hostile files
 * and arguments (issue 7): each answers with a message ("illum: error:
 * …" on stderr), a non-zero status (1 or 2, never a signal or a sanitizer
 * report), writes nothing (the folder holds the same files after), and,
 * in the ASan build, leaks nothing (LeakSanitizer would report on stderr).
 * Corrupted copies of good files may still load: they must then render
 * and write both images (all or nothing). The program is $ILLUM, run in a
 * fresh temporary folder; the good inputs come from scenes/ (the tests run
 * from the repository's root, as make check does).
 *
 * The read-only folder and unreadable file cases are skipped when running
 * as root (CI does), who may write and read anywhere.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <dirent.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "support.h"

static char dir[256];
static char prog[1024];
static char scenes[1024];
static int cases;

static int setup(void **state) {
    (void)state;
    if (!realpath("scenes", scenes)) {
        fprintf(stderr, "test_badinput: run from the repository's root (scenes/ not found)\n");
        return -1;
    }
    return support_cli_open("bad", dir, prog);
}

static int teardown(void **state) {
    (void)state;
    printf("badinput: %d cases\n", cases);
    return support_cli_close(dir);
}

static void path_in(char *out, size_t n, const char *name) {
    snprintf(out, n, "%s/%s", dir, name);
}

static void write_file(const char *name, const void *data, size_t n) {
    char p[512];
    path_in(p, sizeof p, name);
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}


/* Sorted names in dir but the captured output, joined by '\n'. */
static void listing(char *out, size_t n) {
    struct dirent **list;
    int k = scandir(dir, &list, NULL, alphasort);
    assert_true(k >= 0);
    out[0] = '\0';
    for (int i = 0; i < k; i++) {
        const char *e = list[i]->d_name;
        if (strcmp(e, ".") && strcmp(e, "..") && strcmp(e, "stdout.txt") && strcmp(e, "stderr.txt")) {
            strncat(out, e, n - strlen(out) - 2);
            strcat(out, "\n");
        }
        free(list[i]);
    }
    free(list);
}

typedef struct outcome {
    int status;       /* exit status, or 128 + signal */
    int error_lines;  /* lines starting "illum: error:" */
    bool sanitizer;   /* a sanitizer's report on stderr */
    char first[256];  /* the first line of stderr */
} outcome;

static outcome run(const char *args) {
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd %s && %s %s >stdout.txt 2>stderr.txt", dir, prog, args);
    int st = system(cmd);
    outcome o = {.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0)};
    char p[512];
    path_in(p, sizeof p, "stderr.txt");
    FILE *f = fopen(p, "r");
    assert_non_null(f);
    char line[4096];
    bool first = true;
    while (fgets(line, sizeof line, f)) {
        if (first) {
            size_t k = strcspn(line, "\n");
            memcpy(o.first, line, k < sizeof o.first - 1 ? k : sizeof o.first - 1);
            o.first[k < sizeof o.first - 1 ? k : sizeof o.first - 1] = 0;
            first = false;
        }
        o.error_lines += strncmp(line, "illum: error:", 13) == 0;
        o.sanitizer = o.sanitizer || strstr(line, "Sanitizer") || strstr(line, "runtime error:");
    }
    fclose(f);
    return o;
}

/* `illum ARGS` must fail cleanly: status 1 or 2, an error message, no
 * sanitizer report, and the folder unchanged. */
static void must_fail(const char *args) {
    char before[8192], after[8192];
    listing(before, sizeof before);
    outcome o = run(args);
    listing(after, sizeof after);
    cases++;
    if (o.sanitizer) fail_msg("`illum %s`: sanitizer report: %s", args, o.first);
    if (o.status != 1 && o.status != 2) fail_msg("`illum %s` exited %d (%s)", args, o.status, o.first);
    if (o.error_lines < 1) fail_msg("`illum %s`: no error message (%s)", args, o.first);
    if (strcmp(before, after)) fail_msg("`illum %s` left files: before\n%safter\n%s", args, before, after);
}

/* A corrupt copy: either a clean failure, or a success that wrote both
 * images; never a crash or a sanitizer report. */
static bool all_or_nothing(const char *scene) {
    char args[1024], before[8192], after[8192];
    snprintf(args, sizeof args, "render %s --size 24x16 --out o.exr --png o.png", scene);
    listing(before, sizeof before);
    outcome o = run(args);
    listing(after, sizeof after);
    cases++;
    if (o.sanitizer) fail_msg("`illum %s`: sanitizer report: %s", args, o.first);
    if (o.status == 0) {
        char p[512];
        path_in(p, sizeof p, "o.exr");
        struct stat sb;
        if (stat(p, &sb) != 0 || sb.st_size < 100) fail_msg("`illum %s` succeeded without o.exr", args);
        unlink(p);
        path_in(p, sizeof p, "o.png");
        if (stat(p, &sb) != 0 || sb.st_size < 50) fail_msg("`illum %s` succeeded without o.png", args);
        unlink(p);
        listing(after, sizeof after);
        if (strcmp(before, after)) fail_msg("`illum %s` left other files: before\n%safter\n%s", args, before, after);
        return true;
    }
    if (o.status != 1 && o.status != 2) fail_msg("`illum %s` exited %d (%s)", args, o.status, o.first);
    if (o.error_lines < 1) fail_msg("`illum %s`: no error message", args);
    if (strcmp(before, after)) fail_msg("`illum %s` left files", args);
    return false;
}

/* ---- glTF documents ------------------------------------------------------ */

static void base64(const unsigned char *in, size_t n, char *out) {
    static const char a[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)in[i] << 16 | (i + 1 < n ? (uint32_t)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
        out[o++] = a[v >> 18 & 63], out[o++] = a[v >> 12 & 63];
        out[o++] = i + 1 < n ? a[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? a[v & 63] : '=';
    }
    out[o] = '\0';
}

/* One triangle: 3 float positions (36 bytes), 3 uint32 indices (12). */
static void triangle_buffer(uint32_t last_index, char *b64) {
    unsigned char buf[48];
    const float pos[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
    const uint32_t idx[3] = {0, 1, last_index};
    memcpy(buf, pos, 36);
    memcpy(buf + 36, idx, 12);
    base64(buf, 48, b64);
}

/* The parts of a small glTF; NULL takes the good default. */
typedef struct doc {
    const char *scenes, *nodes, *meshes, *buffers, *views, *accessors, *extra;
    uint32_t last_index;
} doc;

static void write_doc(const char *name, const doc *d) {
    char b64[128], buffers[512], text[16384];
    triangle_buffer(d->last_index ? d->last_index : 2, b64);
    snprintf(buffers, sizeof buffers, "[{\"byteLength\":48,\"uri\":\"data:application/octet-stream;base64,%s\"}]", b64);
    int n = snprintf(text, sizeof text,
             "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":%s,\"nodes\":%s,\"meshes\":%s,"
             "\"buffers\":%s,\"bufferViews\":%s,\"accessors\":%s%s}",
             d->scenes ? d->scenes : "[{\"nodes\":[0]}]",
             d->nodes ? d->nodes : "[{\"mesh\":0,\"translation\":[0,0,-3]}]",
             d->meshes ? d->meshes : "[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}]",
             d->buffers ? d->buffers : buffers,
             d->views ? d->views : "[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},"
                                   "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]",
             d->accessors ? d->accessors
                          : "[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
                            "\"min\":[-1,-1,0],\"max\":[1,1,0]},"
                            "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]",
             d->extra ? d->extra : "");
    assert_true(n > 0 && (size_t)n < sizeof text);
    write_file(name, text, (size_t)n);
}

/* Removes what a failed earlier case may have left. */
static void clean_outputs(void) {
    char cmd[600];
    snprintf(cmd, sizeof cmd, "cd %s && rm -f o.exr o.png bad.gltf", dir);
    assert_int_equal(system(cmd), 0);
}

static void render_must_fail(const char *scene) {
    char args[1024];
    snprintf(args, sizeof args, "render %s --size 32x24 --out o.exr --png o.png", scene);
    must_fail(args);
}

/* The good document renders (so the hostile ones fail for their own
 * reason), then each hostile variant fails cleanly. */
static void hostile_gltf(void **state) {
    (void)state;
    clean_outputs();
    write_doc("good.gltf", &(doc){0});
    assert_true(all_or_nothing("good.gltf"));
    static const doc bad[] = {
        /* huge counts */
        {.accessors = "[{\"bufferView\":0,\"componentType\":5126,\"count\":4294967295,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"bufferView\":0,\"componentType\":5126,\"count\":4294967296,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"bufferView\":0,\"componentType\":5126,\"count\":1000000000000,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"componentType\":5126,\"count\":4000000000,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":4294967295,\"type\":\"SCALAR\"}]"},
        {.buffers = "[{\"byteLength\":18446744073709551615,\"uri\":\"data:application/octet-stream;base64,AAAA\"}]"},
        {.buffers = "[{\"byteLength\":1e300}]"},
        /* 2^32 − 1 as an index, and indices past the vertices */
        {.last_index = 4294967295u},
        {.last_index = 3},
        {.last_index = 2147483648u},
        /* cyclic node graphs */
        {.nodes = "[{\"mesh\":0,\"children\":[1]},{\"children\":[0]}]"},
        {.nodes = "[{\"mesh\":0,\"children\":[0]}]"},
        {.nodes = "[{\"mesh\":0,\"children\":[1]},{\"children\":[2]},{\"children\":[1]}]"},
        {.nodes = "[{\"mesh\":0,\"children\":[1]},{\"mesh\":0},{\"children\":[1]}]",
         .scenes = "[{\"nodes\":[0,2]}]"},
        /* negative and absurd sizes, indices and references */
        {.views = "[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":-36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]"},
        {.views = "[{\"buffer\":0,\"byteOffset\":-4,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]"},
        /* B1 (tests/BUGS-found.md): a negative byteStride was taken as none */
        {.views = "[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36,\"byteStride\":-12},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]"},
        {.views = "[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36,\"byteStride\":2147483648},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]"},
        {.views = "[{\"buffer\":0,\"byteOffset\":4294967280,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]"},
        {.views = "[{\"buffer\":7,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]"},
        {.views = "[{\"buffer\":-1,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}]"},
        {.accessors = "[{\"bufferView\":0,\"componentType\":5126,\"count\":-3,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"bufferView\":0,\"byteOffset\":-12,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"bufferView\":0,\"componentType\":9999,\"count\":3,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC7\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.accessors = "[{\"bufferView\":99,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.meshes = "[{\"primitives\":[{\"attributes\":{\"POSITION\":-1},\"indices\":1}]}]"},
        {.meshes = "[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":4294967295}]}]"},
        {.nodes = "[{\"mesh\":4294967296}]"},
        /* B2 (tests/BUGS-found.md): a node's mesh -1 was taken as no mesh */
        {.nodes = "[{\"mesh\":-1}]"},
        /* and B2's other indices that an absent one stores as -1 */
        {.nodes = "[{\"mesh\":0,\"camera\":-1}]"},
        {.nodes = "[{\"mesh\":0,\"children\":[-1]}]"},
        {.extra = ",\"scene\":-1"},
        {.meshes = "[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":-1}]}]"},
        {.meshes = "[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":-1}]}]"},
        {.accessors = "[{\"bufferView\":-1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                      "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}]"},
        {.scenes = "[{\"nodes\":[5]}]"},
        {.scenes = "[{\"nodes\":[-1]}]"},
        /* malformed data */
        {.buffers = "[{\"byteLength\":48,\"uri\":\"data:application/octet-stream;base64,!!!!\"}]"},
        {.buffers = "[{\"byteLength\":48,\"uri\":\"../../../../../../../../etc/passwd\"}]"},
        {.buffers = "[{\"byteLength\":48,\"uri\":\".\"}]"},
        {.buffers = "[{\"byteLength\":48,\"uri\":\"missing.bin\"}]"},
        {.buffers = "[{\"byteLength\":48}]"},
        {.extra = ",\"extensionsRequired\":[\"KHR_draco_mesh_compression\"]"},
        {.extra = ",\"scene\":3"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        write_doc("bad.gltf", &bad[i]);
        render_must_fail("bad.gltf");
        must_fail("info bad.gltf");
    }
    /* a camera out of range, an index out of range on the command line */
    must_fail("render good.gltf --camera 0 --out o.exr");
    must_fail("render good.gltf --scene 5 --out o.exr");
    char p[512];
    path_in(p, sizeof p, "bad.gltf"), unlink(p);
    path_in(p, sizeof p, "good.gltf"), unlink(p);
}

/* Not JSON, empty, deep nesting, a GLB with lying lengths. */
static void malformed_files(void **state) {
    (void)state;
    clean_outputs();
    write_file("empty.gltf", "", 0);
    render_must_fail("empty.gltf");
    write_file("text.gltf", "hello, world", 12);
    render_must_fail("text.gltf");
    write_file("null.gltf", "null", 4);
    render_must_fail("null.gltf");
    write_file("array.gltf", "[1,2,3]", 7);
    render_must_fail("array.gltf");
    write_file("bom.gltf", "\xef\xbb\xbf{", 4);
    render_must_fail("bom.gltf");
    static char deep[200002];
    for (int i = 0; i < 100000; i++) deep[i] = '[';
    for (int i = 0; i < 100000; i++) deep[100000 + i] = ']';
    write_file("deep.gltf", deep, 200000);
    render_must_fail("deep.gltf");
    deep[0] = '{', deep[1] = '"', deep[2] = 'a', deep[3] = '"', deep[4] = ':';
    write_file("deep2.gltf", deep, 100000);
    render_must_fail("deep2.gltf");
    unsigned char noise[4096];
    uint64_t s = 0x5eed;
    for (size_t i = 0; i < sizeof noise; i++) noise[i] = (unsigned char)(support_rand_u64(&s) >> 56);
    write_file("noise.glb", noise, sizeof noise);
    render_must_fail("noise.glb");
    memcpy(noise, "glTF", 4);
    write_file("noise2.glb", noise, sizeof noise);
    render_must_fail("noise2.glb");
    /* GLB headers that lie */
    const uint32_t hdrs[][5] = {
        {0x46546c67, 2, 0xFFFFFFF0u, 0, 0x4E4F534A},       /* total length past the file */
        {0x46546c67, 2, 28, 0xFFFFFFF0u, 0x4E4F534A},      /* chunk length past the file */
        {0x46546c67, 1, 28, 8, 0x4E4F534A},                /* version 1 */
        {0x46546c67, 2, 28, 8, 0x12345678},                /* first chunk not JSON */
        {0x46546c67, 2, 8, 8, 0x4E4F534A},                 /* length smaller than the header */
    };
    for (size_t i = 0; i < sizeof hdrs / sizeof *hdrs; i++) {
        unsigned char g[28] = {0};
        memcpy(g, hdrs[i], 20);
        memcpy(g + 20, "{}      ", 8);
        write_file("lie.glb", g, sizeof g);
        render_must_fail("lie.glb");
    }
}

/* Truncations of every good file of scenes/ (a GLB and the JSON of each
 * .gltf beside its .bin), at the lengths that cut a header, a chunk, a
 * token: a clean failure, or (a .gltf cut after its closing brace) a
 * render. Then single-byte corruptions at fixed pseudo-random places:
 * all or nothing. */
static void truncated_and_corrupt(void **state) {
    (void)state;
    clean_outputs();
    const char *names[] = {"mirrored.glb", "ortho.gltf", "lambert-sphere.gltf"};
    const char *bins[] = {NULL, "ortho.bin", "lambert-sphere.bin"};
    int loaded_corrupt = 0, failed_corrupt = 0;
    for (size_t k = 0; k < 3; k++) {
        char p[1400];
        snprintf(p, sizeof p, "%s/%s", scenes, names[k]);
        size_t n;
        unsigned char *b = support_read_file(p, &n);
        if (bins[k]) {
            size_t nb;
            snprintf(p, sizeof p, "%s/%s", scenes, bins[k]);
            unsigned char *bb = support_read_file(p, &nb);
            write_file(bins[k], bb, nb);
            /* the .bin truncated: the buffer is short */
            char cut[64];
            snprintf(cut, sizeof cut, "cut-%s", bins[k]);
            write_file(cut, bb, nb / 2);
            free(bb);
        }
        const char *ext = strrchr(names[k], '.');
        char tname[64];
        snprintf(tname, sizeof tname, "t%s", ext);
        const size_t cuts[] = {0, 1, 4, 11, 12, 19, 20, 21, 64, n / 3, n / 2, n - 2};
        for (size_t c = 0; c < sizeof cuts / sizeof *cuts; c++) {
            if (cuts[c] >= n) continue;
            write_file(tname, b, cuts[c]);
            render_must_fail(tname);
        }
        if (bins[k]) { /* the JSON pointing at the short .bin */
            char *j = malloc(n + 64), cut[64];
            snprintf(cut, sizeof cut, "cut-%s", bins[k]);
            const char *at = strstr((const char *)b, bins[k]);
            assert_non_null(at);
            size_t pre = (size_t)(at - (const char *)b);
            memcpy(j, b, pre);
            memcpy(j + pre, cut, strlen(cut));
            memcpy(j + pre + strlen(cut), at + strlen(bins[k]), n - pre - strlen(bins[k]));
            write_file(tname, j, n + strlen(cut) - strlen(bins[k]));
            render_must_fail(tname);
            free(j);
        }
        uint64_t s = 0xc0 + k;
        for (int t = 0; t < 24; t++) {
            unsigned char *c = malloc(n);
            memcpy(c, b, n);
            for (int f = 0; f < 1 + t % 3; f++) {
                uint64_t r = support_rand_u64(&s);
                size_t at = (size_t)(r % n);
                c[at] = (unsigned char)(c[at] ^ (1u << (r >> 40) % 8));
            }
            write_file(tname, c, n);
            if (all_or_nothing(tname)) loaded_corrupt++;
            else failed_corrupt++;
            free(c);
        }
        free(b);
        snprintf(p, sizeof p, "%s/%s", dir, tname), unlink(p);
        if (bins[k]) {
            snprintf(p, sizeof p, "%s/%s", dir, bins[k]), unlink(p);
            snprintf(p, sizeof p, "%s/cut-%s", dir, bins[k]), unlink(p);
        }
    }
    printf("badinput: corrupt copies: %d loaded and rendered, %d refused\n", loaded_corrupt, failed_corrupt);
    assert_true(failed_corrupt > 0);
}

/* Paths and arguments: a scene that is a directory, missing, unreadable;
 * outputs into a directory, a missing folder, a read-only folder; sizes,
 * thread counts and indices negative or absurd. */
static void hostile_paths_and_arguments(void **state) {
    (void)state;
    clean_outputs();
    char p[512];
    path_in(p, sizeof p, "dir.gltf");
    assert_int_equal(mkdir(p, 0755), 0);
    path_in(p, sizeof p, "dir.glb");
    assert_int_equal(mkdir(p, 0755), 0);
    path_in(p, sizeof p, "out.exr");
    assert_int_equal(mkdir(p, 0755), 0);
    path_in(p, sizeof p, "ro");
    assert_int_equal(mkdir(p, 0555), 0);
    write_file("plain", "x", 1);
    bool root = geteuid() == 0;
    render_must_fail("dir.gltf");
    render_must_fail("dir.glb");
    must_fail("info dir.gltf");
    render_must_fail("missing.gltf");
    render_must_fail("/dev/null/x.glb");
    must_fail("render spheres-4 --size 32x24 --out out.exr");
    must_fail("render spheres-4 --size 32x24 --out o.exr --png out.exr/");
    must_fail("render spheres-4 --size 32x24 --out no/such/o.exr");
    must_fail("render spheres-4 --size 32x24 --out ''");
    must_fail("render spheres-4 --size 32x24 --out .exr/");
    if (!root) {
        must_fail("render spheres-4 --size 32x24 --out ro/o.exr");
        must_fail("render spheres-4 --size 32x24 --out o.exr --png ro/o.png");
        write_doc("secret.gltf", &(doc){0});
        path_in(p, sizeof p, "secret.gltf");
        assert_int_equal(chmod(p, 0), 0);
        render_must_fail("secret.gltf");
        chmod(p, 0644);
        unlink(p);
    } else {
        printf("badinput: running as root: the read-only folder and unreadable file cases are skipped\n");
    }
    static const char *const args[] = {
        "render spheres-4 --size -5x10 --out o.exr",
        "render spheres-4 --size 10x-5 --out o.exr",
        "render spheres-4 --size 0x0 --out o.exr",
        "render spheres-4 --size 99999999999x1 --out o.exr",
        "render spheres-4 --size 4294967297x4294967297 --out o.exr",
        "render spheres-4 --size 16385x1 --out o.exr",
        "render spheres-4 --size 1e3x10 --out o.exr",
        "render spheres-4 --size 0x10x10 --out o.exr",
        "render spheres-4 --size x --out o.exr",
        "render spheres-4 --threads -1 --out o.exr",
        "render spheres-4 --threads 0 --out o.exr",
        "render spheres-4 --threads 33 --out o.exr",
        "render spheres-4 --threads 99999999999999999999 --out o.exr",
        "render spheres-4 --exposure 1e999 --out o.exr",
        "render spheres-4 --exposure -nan --out o.exr",
        "render spheres-4 --exposure inf --out o.exr",
        "render spheres-4 --scene -1 --out o.exr",
        "render spheres-4 --camera 4294967296 --out o.exr",
        "render spheres-0 --out o.exr",
        "render spheres-99999999999 --out o.exr",
        "render spheres--3 --out o.exr",
        "render overdraw-0 --out o.exr",
        "render overdraw-4097 --out o.exr",
        "info spheres-1",
        "info missing.glb",
        "gen spheres-4 plain/x.gltf",
        "gen spheres-4 no/such/x.gltf",
        "gen spheres-99999 x.gltf",
    };
    for (size_t i = 0; i < sizeof args / sizeof *args; i++) must_fail(args[i]);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(hostile_gltf),
        cmocka_unit_test(malformed_files),
        cmocka_unit_test(truncated_and_corrupt),
        cmocka_unit_test(hostile_paths_and_arguments),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
