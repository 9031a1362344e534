/*
 * faults — every allocation of an operation failed in turn (issue 12): the
 * k-th allocation fails for k = 1, 2, … until the operation completes
 * without asking for a k-th. Each failing run must return
 * ILLUM_OUT_OF_MEMORY (no crash, no other code) and leak nothing (the hooks
 * count the blocks held; LSan checks the rest in the ASan build), and
 * afterwards, with allocation working again, the renderer must give the
 * image of a fresh renderer, bit for bit.
 *
 * Swept: illum_renderer_create (each mode, 1 and 2 threads, SSAA, depth,
 * band output); the first frame of a scene in each mode and on the
 * reference path, with a small arena and small flushes (render_set_flush,
 * as test_memory does), so that it flushes several times — a frame
 * allocates only what illum_renderer_reserve allocates, before anything is
 * drawn; illum_renderer_reserve and a frame when vertex colours change the
 * records' layout, and back; and a glTF load. Only the calling thread
 * allocates (workers never do), so the k-th allocation is the same one for
 * any thread count; the sweeps run with 1 and with 2 threads.
 *
 * The renderer allocates through its hooks (illum_renderer_desc.allocator).
 * A scene has none (neither illum_scene_desc nor illum_gltf_options holds
 * an allocator), so the glTF load is failed at link time: the Makefile
 * links this test with ld's --wrap for malloc, calloc, realloc, free and
 * operator new / delete, which sends the library's own calls (scene.c, and
 * the importer with the tinygltf and nlohmann code it instantiates) through
 * the __wrap_ functions below. Allocations made inside libstdc++.so itself
 * (std::string's out-of-line members) do not pass through them. Two
 * allowances there: an operator new inside a destructor is not failed (a
 * throw out of a destructor is std::terminate; nlohmann::json's destructor
 * allocates), the next allocation fails instead; and a load may absorb a
 * failure (std::vector::shrink_to_fit keeps the longer buffer) when the
 * scene it returns draws as one loaded without failures.
 */
#include "render.h"
#include "support.h"

#include <elf.h>
#include <execinfo.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/auxv.h>

#include <cmocka.h>

enum { W = 96, H = 64 };

/* ---- The renderer's hooks: fail the k-th allocation ------------------- */

typedef struct faults {
    size_t calls;   /* allocations asked for */
    size_t fail_at; /* 0: none fails; k: the k-th returns NULL */
    bool hit;       /* the k-th was asked for */
    size_t live;    /* blocks held */
} faults;

static void *fault_alloc(void *user, size_t size) {
    faults *f = user;
    if (++f->calls == f->fail_at) {
        f->hit = true;
        return NULL;
    }
    void *p = aligned_alloc(64, (size + 63) / 64 * 64);
    if (p) f->live++;
    return p;
}

static void fault_free(void *user, void *ptr) {
    faults *f = user;
    assert_true(f->live > 0);
    f->live--;
    free(ptr);
}

/* From now on the k-th allocation fails (0: none). */
static void arm(faults *f, size_t k) {
    f->calls = 0;
    f->fail_at = k;
    f->hit = false;
}

/* No more failures; what was counted stays. */
static void disarm(faults *f) {
    f->fail_at = 0;
}

static illum_allocator hooks(faults *f) {
    return (illum_allocator){.alloc = fault_alloc, .free = fault_free, .user = f};
}

/* A logger that keeps the last message (shown when a check fails). */
static void keep_last(void *user, illum_log_level level, const char *message) {
    (void)level;
    snprintf(user, 512, "%s", message);
}

/* ---- Scenes and images ------------------------------------------------ */

static const char *scene_dir(void) {
    const char *dir = getenv("ILLUM_SCENES");
    return dir && *dir ? dir : "scenes";
}

static illum_scene *load_scene(const char *name) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", scene_dir(), name);
    illum_scene *s;
    illum_result r = illum_scene_load_gltf(path, NULL, &s);
    if (r != ILLUM_OK) fail_msg("%s: %s", path, illum_result_str(r));
    return s;
}

/* A sphere with a colour per vertex: Phong records and the G-buffer then
 * carry the colours (another record layout, more planes). */
static illum_scene *colour_scene(void) {
    const illum_material m = {.ka = {0.1f, 0.1f, 0.1f}, .kd = {0.7f, 0.7f, 0.7f},
                              .ks = {0.4f, 0.4f, 0.4f}, .shininess = 32};
    illum_scene *s = support_sphere_scene(12, &m, NULL, 3.0, 0);
    enum { S = 8 };
    size_t nv = (size_t)(S + 1) * (2 * S + 1);
    float *pos = malloc(nv * 3 * sizeof(float)), *nrm = malloc(nv * 3 * sizeof(float));
    float *col = malloc(nv * 3 * sizeof(float));
    uint32_t *idx = malloc((size_t)12 * S * S * sizeof(uint32_t));
    assert_non_null(pos), assert_non_null(nrm), assert_non_null(col), assert_non_null(idx);
    uint32_t ni = support_uv_sphere(S, (const double[3]){0.6, 0.4, 0.8}, 0.5, pos, nrm, idx);
    for (size_t i = 0; i < nv * 3; i++) col[i] = 0.25f + 0.75f * (float)((i * 7) % 11) / 10.0f;
    illum_mesh mesh = {.positions = pos, .normals = nrm, .colors = col, .indices = idx,
                       .vertex_count = (uint32_t)nv, .index_count = ni, .material = 0};
    assert_int_equal(illum_scene_add_mesh(s, &mesh), ILLUM_OK);
    free(pos), free(nrm), free(col), free(idx);
    return s;
}

/* A renderer of d with the default allocator that has drawn scene. */
static illum_renderer *fresh(const illum_scene *scene, illum_renderer_desc d) {
    d.allocator = (illum_allocator){0};
    illum_renderer *r;
    assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
    assert_int_equal(illum_render(r, scene), ILLUM_OK);
    return r;
}

/* The images of a and b, bit for bit (colour and, when kept, Z). */
static void same_image(const illum_renderer *a, const illum_renderer *b, const char *what, size_t k) {
    illum_image x, y;
    illum_renderer_image(a, &x);
    illum_renderer_image(b, &y);
    size_t n = (size_t)x.width * (size_t)x.height;
    assert_int_equal(x.width, y.width);
    assert_int_equal(x.height, y.height);
    assert_true((x.rgba == NULL) == (y.rgba == NULL));
    assert_true((x.depth == NULL) == (y.depth == NULL));
    if ((x.rgba && memcmp(x.rgba, y.rgba, n * 4 * sizeof(float))) ||
        (x.depth && memcmp(x.depth, y.depth, n * sizeof(float))))
        fail_msg("%s: after allocation %zu failed, the image differs from a fresh render", what, k);
}

/* Nothing covered: the image of a failed frame. */
static void image_cleared(const illum_renderer *r, const char *what, size_t k) {
    illum_image im;
    illum_renderer_image(r, &im);
    for (size_t i = 0; im.rgba && i < (size_t)im.width * (size_t)im.height * 4; i++)
        if (im.rgba[i] != 0.0f) fail_msg("%s: allocation %zu failed, the image is not cleared", what, k);
}

static void check_oom(illum_result r, const char *what, size_t k, const char *log) {
    if (r != ILLUM_OUT_OF_MEMORY)
        fail_msg("%s: allocation %zu failed, result %s, not out of memory (%s)", what, k,
                 illum_result_str(r), log);
}

static void report(const char *what, size_t points) {
    print_message("faults: %-40s %4zu allocations, each failed in turn\n", what, points);
}

/* ---- Renderer create -------------------------------------------------- */

static void drop_band(void *user, const illum_image *band, int y0, int y1) {
    (void)user, (void)band, (void)y0, (void)y1;
}

static void sweep_create(const illum_scene *scene, illum_renderer_desc d, const char *what) {
    illum_renderer *ref = fresh(scene, d);
    faults f = {0};
    char log[512] = "";
    d.allocator = hooks(&f);
    d.logger = (illum_logger){keep_last, log};
    for (size_t k = 1;; k++) {
        arm(&f, k);
        illum_renderer *r = (illum_renderer *)&f; /* set to NULL on failure */
        illum_result res = illum_renderer_create(&d, &r);
        disarm(&f);
        if (!f.hit) {
            assert_int_equal(res, ILLUM_OK);
            assert_int_equal(illum_render(r, scene), ILLUM_OK);
            same_image(ref, r, what, k);
            illum_renderer_destroy(r);
            assert_int_equal(f.live, 0);
            report(what, k - 1);
            break;
        }
        check_oom(res, what, k, log);
        assert_null(r);
        if (f.live) fail_msg("%s: allocation %zu failed, %zu blocks leak", what, k, f.live);
    }
    illum_renderer_destroy(ref);
}

static void create_fails_cleanly(void **state) {
    (void)state;
    illum_scene *s = load_scene("lights.gltf");
    static const struct {
        illum_shading shading;
        bool reference, depth, bands;
        int threads, ssaa;
        const char *what;
    } cases[] = {
        {ILLUM_SHADING_FLAT, false, false, false, 1, 1, "create: flat, 1 thread"},
        {ILLUM_SHADING_GOURAUD, false, true, false, 2, 1, "create: Gouraud, 2 threads, Z"},
        {ILLUM_SHADING_PHONG, false, true, false, 1, 1, "create: Phong, 1 thread, Z"},
        {ILLUM_SHADING_PHONG, false, true, false, 2, 2, "create: Phong, 2 threads, SSAA 2, Z"},
        {ILLUM_SHADING_PHONG, true, false, false, 2, 1, "create: reference, 2 threads"},
        {ILLUM_SHADING_PHONG, false, true, true, 2, 2, "create: Phong, bands, SSAA 2, Z"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        illum_renderer_desc d = {.width = W, .height = H, .shading = cases[i].shading,
                                 .reference = cases[i].reference, .depth = cases[i].depth,
                                 .threads = cases[i].threads, .ssaa = cases[i].ssaa,
                                 .arena_records = 1024};
        /* band output: the bands go nowhere; the renderer's image is then
         * only its Z plane, which same_image compares */
        if (cases[i].bands) d.band_fn = drop_band;
        sweep_create(s, d, cases[i].what);
    }
    illum_scene_destroy(s);
}

/* ---- A frame (and reserve) -------------------------------------------- */

/* The k-th allocation of illum_render(r, scene) fails, for every k, on a
 * renderer that drew `before` first (NULL: nothing); afterwards it draws
 * scene and then `before` again as fresh renderers do. */
static void sweep_frame(const illum_scene *scene, const illum_scene *before, illum_renderer_desc d,
                        bool reserve_only, const char *what) {
    illum_renderer *ref = fresh(scene, d), *ref_before = before ? fresh(before, d) : NULL;
    faults f = {0};
    char log[512] = "";
    d.allocator = hooks(&f);
    d.logger = (illum_logger){keep_last, log};
    for (size_t k = 1;; k++) {
        illum_renderer *r;
        assert_int_equal(illum_renderer_create(&d, &r), ILLUM_OK);
        render_set_flush(r, 100, 2); /* flush often; flushes allocate nothing */
        if (before) assert_int_equal(illum_render(r, before), ILLUM_OK);
        arm(&f, k);
        illum_result res = reserve_only ? illum_renderer_reserve(r, scene) : illum_render(r, scene);
        disarm(&f);
        if (!f.hit) {
            assert_int_equal(res, ILLUM_OK);
            if (reserve_only) {
                /* a reserved scene renders without allocating */
                size_t calls = f.calls;
                assert_int_equal(illum_render(r, scene), ILLUM_OK);
                assert_int_equal(f.calls, calls);
            }
            same_image(ref, r, what, k);
            illum_stats st;
            illum_renderer_stats(r, &st);
            if (st.flushes < 3)
                fail_msg("%s: %llu flushes, not several", what, (unsigned long long)st.flushes);
            illum_renderer_destroy(r);
            assert_int_equal(f.live, 0);
            report(what, k - 1);
            break;
        }
        check_oom(res, what, k, log);
        if (!reserve_only) image_cleared(r, what, k);
        /* the scene drawn before first: its layout is the one the renderer
         * had when the failed call began */
        if (before) {
            assert_int_equal(illum_render(r, before), ILLUM_OK);
            same_image(ref_before, r, what, k);
        }
        assert_int_equal(illum_render(r, scene), ILLUM_OK);
        same_image(ref, r, what, k);
        illum_renderer_destroy(r);
        if (f.live) fail_msg("%s: allocation %zu failed, %zu blocks leak", what, k, f.live);
    }
    illum_renderer_destroy(ref);
    illum_renderer_destroy(ref_before);
}

static void frame_fails_cleanly(void **state) {
    (void)state;
    illum_scene *s = load_scene("lights.gltf");
    static const struct {
        illum_shading shading;
        bool reference;
        const char *what;
    } modes[] = {
        {ILLUM_SHADING_FLAT, false, "flat"},
        {ILLUM_SHADING_GOURAUD, false, "Gouraud"},
        {ILLUM_SHADING_PHONG, false, "Phong"},
        {ILLUM_SHADING_PHONG, true, "reference"},
    };
    for (size_t i = 0; i < sizeof modes / sizeof *modes; i++)
        for (int threads = 1; threads <= 2; threads++) {
            illum_renderer_desc d = {.width = W, .height = H, .shading = modes[i].shading,
                                     .reference = modes[i].reference, .depth = true,
                                     .threads = threads, .arena_records = 1024};
            char what[128];
            snprintf(what, sizeof what, "frame: lights.gltf, %s, %d thread%s", modes[i].what,
                     threads, threads > 1 ? "s" : "");
            sweep_frame(s, NULL, d, false, what);
        }
    illum_scene_destroy(s);
}

/* Vertex colours change the Phong records' layout and add G-buffer
 * planes: reserve re-allocates the arenas of a renderer that drew a scene
 * without them; and back. */
static void reserve_fails_cleanly(void **state) {
    (void)state;
    illum_scene *plain = load_scene("lights.gltf"), *coloured = colour_scene();
    for (int threads = 1; threads <= 2; threads++)
        for (int reference = 0; reference <= 1; reference++) {
            illum_renderer_desc d = {.width = W, .height = H, .shading = ILLUM_SHADING_PHONG,
                                     .reference = reference, .depth = true, .threads = threads,
                                     .arena_records = 1024};
            char what[128];
            snprintf(what, sizeof what, "reserve: colours after none, %s, %d thread%s",
                     reference ? "reference" : "Phong", threads, threads > 1 ? "s" : "");
            sweep_frame(coloured, plain, d, true, what);
            snprintf(what, sizeof what, "frame: colours after none, %s, %d thread%s",
                     reference ? "reference" : "Phong", threads, threads > 1 ? "s" : "");
            sweep_frame(coloured, plain, d, false, what);
            snprintf(what, sizeof what, "frame: none after colours, %s, %d thread%s",
                     reference ? "reference" : "Phong", threads, threads > 1 ? "s" : "");
            sweep_frame(plain, coloured, d, false, what);
        }
    illum_scene_destroy(plain);
    illum_scene_destroy(coloured);
}

/* ---- The glTF load: malloc and operator new wrapped at link time ------- */

/* ld --wrap: the library's calls of X land in __wrap_X, which calls the
 * real one as __real_X (the names are the linker's, hence the
 * underscores). */
void *__real_malloc(size_t size);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *ptr, size_t size);
void __real_free(void *ptr);
void *__real__Znwm(size_t size);
void *__real__Znam(size_t size);
void __real__ZdlPv(void *ptr);
void __real__ZdaPv(void *ptr);
void __real__ZdlPvm(void *ptr, size_t size);
void __real__ZdaPvm(void *ptr, size_t size);
void *__wrap_malloc(size_t size);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *ptr, size_t size);
void __wrap_free(void *ptr);
void *__wrap__Znwm(size_t size);
void *__wrap__Znam(size_t size);
void __wrap__ZdlPv(void *ptr);
void __wrap__ZdaPv(void *ptr);
void __wrap__ZdlPvm(void *ptr, size_t size);
void __wrap__ZdaPvm(void *ptr, size_t size);
/* std::__throw_bad_alloc(): how operator new fails. */
_Noreturn void _ZSt17__throw_bad_allocv(void);

/* While armed, the blocks handed out are kept in an open-addressing set
 * (deleted slots marked), so that a block freed by code the wrappers do
 * not see is never mistaken for one of theirs, and what is left is what
 * leaked. */
enum { SET_BITS = 16, SET_SIZE = 1 << SET_BITS };
#define GONE ((void *)1)
static struct {
    bool armed;
    faults f;
    void *set[SET_SIZE];
    size_t used;     /* slots not empty (held or deleted) */
    size_t deferred; /* failures moved out of a destructor */
} heap;

static size_t slot_of(const void *p) {
    return (size_t)(((uintptr_t)p >> 4) * 0x9E3779B97F4A7C15ull >> (64 - SET_BITS));
}

static void track(void *p) {
    if (!p) return;
    if (heap.used >= SET_SIZE / 2) fail_msg("faults: more than %d blocks tracked", SET_SIZE / 2);
    size_t i = slot_of(p);
    while (heap.set[i] && heap.set[i] != GONE) i = (i + 1) & (SET_SIZE - 1);
    if (!heap.set[i]) heap.used++;
    heap.set[i] = p;
    heap.f.live++;
}

static void untrack(const void *p) {
    if (!p || !heap.used) return;
    for (size_t i = slot_of(p); heap.set[i]; i = (i + 1) & (SET_SIZE - 1))
        if (heap.set[i] == p) {
            heap.set[i] = GONE;
            heap.f.live--;
            return;
        }
}

/* Counts an allocation while armed; true when it is the one to fail. */
static bool heap_fails(void) {
    return heap.armed && ++heap.f.calls == heap.f.fail_at && (heap.f.hit = true);
}

/* The destructors linked into this program, as address ranges: a
 * destructor is noexcept, so operator new failing inside one is
 * std::terminate, whoever catches outside. nlohmann::json's destructor
 * allocates (it moves the children of an array or object to a heap stack
 * to free them without recursion), so such an allocation is let through
 * and the next one fails instead. Read from the program's own symbol table
 * (the template code is hidden: dladdr cannot name it). */
typedef struct range {
    uintptr_t lo, hi;
} range;
static range dtors[8192];
static size_t dtor_count;

static bool is_destructor(const char *name) {
    size_t n = strlen(name);
    return (n > 4 && name[n - 4] == 'D' && strchr("012", name[n - 3]) && !strcmp(name + n - 2, "Ev")) ||
           strstr(name, "json_value7destroy");
}

static void find_destructors(void) {
    size_t n;
    unsigned char *f = support_read_file("/proc/self/exe", &n);
    const Elf64_Ehdr *eh = (const Elf64_Ehdr *)f;
    assert_true(n > sizeof *eh && !memcmp(eh->e_ident, ELFMAG, SELFMAG));
    uintptr_t base = (uintptr_t)getauxval(AT_ENTRY) - (uintptr_t)eh->e_entry;
    const Elf64_Shdr *sh = (const Elf64_Shdr *)(f + eh->e_shoff);
    dtor_count = 0;
    for (size_t i = 0; i < eh->e_shnum; i++) {
        if (sh[i].sh_type != SHT_SYMTAB) continue;
        const Elf64_Sym *sym = (const Elf64_Sym *)(f + sh[i].sh_offset);
        const char *str = (const char *)f + sh[sh[i].sh_link].sh_offset;
        for (size_t k = 0; k < sh[i].sh_size / sizeof *sym; k++)
            if (ELF64_ST_TYPE(sym[k].st_info) == STT_FUNC && sym[k].st_size &&
                is_destructor(str + sym[k].st_name)) {
                assert_true(dtor_count < sizeof dtors / sizeof *dtors);
                dtors[dtor_count++] = (range){base + sym[k].st_value,
                                              base + sym[k].st_value + sym[k].st_size};
            }
    }
    free(f);
}

/* True when the caller runs inside one of those destructors. */
static bool in_destructor(void) {
    void *frames[128];
    int n = backtrace(frames, 128);
    for (int i = 0; i < n; i++)
        for (size_t k = 0; k < dtor_count; k++)
            if ((uintptr_t)frames[i] > dtors[k].lo && (uintptr_t)frames[i] <= dtors[k].hi) return true;
    return false;
}

/* For operator new: fails (throws) unless in a destructor, where it moves
 * the failure to the next allocation. */
static bool new_fails(void) {
    if (!heap_fails()) return false;
    if (!in_destructor()) return true;
    heap.f.hit = false;
    heap.f.fail_at++;
    heap.deferred++;
    return false;
}

static void heap_arm(size_t k) {
    memset(heap.set, 0, sizeof heap.set);
    heap.used = 0;
    heap.f = (faults){0};
    arm(&heap.f, k);
    heap.armed = true;
}

void *__wrap_malloc(size_t size) {
    if (heap_fails()) return NULL;
    void *p = __real_malloc(size);
    if (heap.armed) track(p);
    return p;
}

void *__wrap_calloc(size_t n, size_t size) {
    if (heap_fails()) return NULL;
    void *p = __real_calloc(n, size);
    if (heap.armed) track(p);
    return p;
}

void *__wrap_realloc(void *ptr, size_t size) {
    if (heap_fails()) return NULL;
    void *p = __real_realloc(ptr, size);
    if (p && heap.armed) {
        untrack(ptr);
        track(p);
    }
    return p;
}

void __wrap_free(void *ptr) {
    if (heap.armed) untrack(ptr);
    __real_free(ptr);
}

void *__wrap__Znwm(size_t size) {
    if (new_fails()) _ZSt17__throw_bad_allocv();
    void *p = __real__Znwm(size);
    if (heap.armed) track(p);
    return p;
}

void *__wrap__Znam(size_t size) {
    if (new_fails()) _ZSt17__throw_bad_allocv();
    void *p = __real__Znam(size);
    if (heap.armed) track(p);
    return p;
}

void __wrap__ZdlPv(void *ptr) {
    if (heap.armed) untrack(ptr);
    __real__ZdlPv(ptr);
}

void __wrap__ZdaPv(void *ptr) {
    if (heap.armed) untrack(ptr);
    __real__ZdaPv(ptr);
}

void __wrap__ZdlPvm(void *ptr, size_t size) {
    if (heap.armed) untrack(ptr);
    __real__ZdlPvm(ptr, size);
}

void __wrap__ZdaPvm(void *ptr, size_t size) {
    if (heap.armed) untrack(ptr);
    __real__ZdaPvm(ptr, size);
}

static void sweep_gltf(const char *name, illum_renderer_desc d) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", scene_dir(), name);
    illum_scene *expect = load_scene(name);
    illum_renderer *ref = fresh(expect, d);
    char log[512] = "";
    illum_gltf_options o = {.logger = {keep_last, log}};
    heap.deferred = 0;
    size_t absorbed = 0; /* failed allocations the load did without */
    for (size_t k = 1;; k++) {
        illum_scene *s = (illum_scene *)&heap; /* set to NULL on failure */
        log[0] = '\0';
        heap_arm(k);
        illum_result res = illum_scene_load_gltf(path, &o, &s);
        heap.armed = false;
        if (!heap.f.hit) {
            assert_int_equal(res, ILLUM_OK);
            /* the scene the last run loaded draws as one loaded untouched */
            illum_renderer *r = fresh(s, d);
            same_image(ref, r, name, k);
            illum_renderer_destroy(r);
            illum_scene_destroy(s);
            char what[128];
            snprintf(what, sizeof what, "glTF load: %s", name);
            report(what, k - 1);
            print_message("faults: %-40s %4zu of them in a destructor (the next one failed instead), "
                          "%zu absorbed (the same scene)\n", what, heap.deferred, absorbed);
            break;
        }
        if (res == ILLUM_OK) {
            /* a failure the library may absorb: std::vector::shrink_to_fit
             * keeps the longer buffer when the shorter cannot be had */
            illum_renderer *r = fresh(s, d);
            same_image(ref, r, name, k);
            illum_renderer_destroy(r);
            illum_scene_destroy(s);
            absorbed++;
            continue;
        }
        check_oom(res, name, k, log);
        assert_null(s);
        if (heap.f.live)
            fail_msg("%s: allocation %zu failed, %zu blocks leak", name, k, heap.f.live);
    }
    illum_renderer_destroy(ref);
    illum_scene_destroy(expect);
}

static void gltf_load_fails_cleanly(void **state) {
    (void)state;
    find_destructors();
    assert_true(dtor_count > 0);
    sweep_gltf("lights.gltf", (illum_renderer_desc){.width = W, .height = H, .depth = true});
    sweep_gltf("mirrored.glb", (illum_renderer_desc){.width = W, .height = H, .depth = true,
                                                     .shading = ILLUM_SHADING_GOURAUD});
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(create_fails_cleanly),
        cmocka_unit_test(frame_fails_cleanly),
        cmocka_unit_test(reserve_fails_cleanly),
        cmocka_unit_test(gltf_load_fails_cleanly),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
