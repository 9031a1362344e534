/*
 * illum — a scanline z-buffer rasteriser with a SIMD lighting kernel.
 *
 * This header is the manual. The contract for every pixel is SHADING.md
 * (ambient + Σ lights of Lambert diffuse + Phong or Blinn-Phong specular,
 * per RGB channel; flat, Gouraud and Phong interpolation).
 *
 * Step by step
 *
 *   1. Make a scene: generate a built-in one (illum_scene_generate), load a
 *      glTF file (illum_scene_load_gltf), or build one in C
 *      (illum_scene_create, then illum_scene_add_material / _add_mesh /
 *      _add_light / _set_camera).
 *   2. Make a renderer for an image size and a shading mode
 *      (illum_renderer_create). Zero fields of the descriptor mean the
 *      defaults of illum_renderer_desc_defaults().
 *   3. Optionally illum_renderer_reserve(renderer, scene): from then on a
 *      frame of that scene allocates nothing (see "Memory" below).
 *   4. illum_render(renderer, scene) draws one frame. It can be called again
 *      with the same or another scene; the scene is only read, and its
 *      camera and lights may change between frames ("Re-rendering").
 *   5. illum_renderer_image() gives the linear, unexposed image: RGBA float
 *      (A = coverage) and, when asked for, the view-space depth Z; or each
 *      band goes to desc.band_fn as it is done.
 *   6. Write it: illum_image_write_exr(), illum_image_write_png(), or
 *      convert it into a display's own format: illum_image_convert().
 *   7. Destroy what you created (destroy functions accept NULL).
 *
 * Coordinates: right-handed, +Y up, counter-clockwise front faces (glTF).
 * Matrices are float[16], column-major (cglm's mat4 layout, glTF's too).
 *
 * Errors: every function that can fail returns an illum_result; ILLUM_OK is
 * 0. The detail (which file, which field) goes to the logger of the
 * descriptor or options, when one is given. Passing an invalid pointer or
 * breaking a documented precondition is a programmer error (assertion).
 *
 * NULL: a pointer argument may be NULL only where its function says so
 * (destroy and release functions, descriptors, options and loggers, the
 * optional outputs and inputs named "may be NULL"); any other NULL fails
 * an assert() (libillum.a is built without NDEBUG). A value out of range —
 * a size, an enum, a count, a pointer inside a struct such as image->rgba
 * or mesh->positions — is data: ILLUM_INVALID_ARGUMENT, with a logger
 * message naming the field.
 *
 * Threads: separate objects may be used from separate threads. A scene may
 * be rendered by several renderers at once (rendering only reads it); one
 * renderer is used by one thread at a time.
 *
 * Build options: macros for compiling the core (the sources in src/) for
 * a small device; libillum.a and libillum-core.a are built with none, the
 * Cortex-M core of make test-cortexm with all five (and NDEBUG, so the
 * NULL checks above are off there). None changes an image's bits.
 *   ILLUM_THREADS=0     no threads: one worker, the caller (src/pool.h).
 *   ILLUM_SMALL         the code for a microcontroller: one run-time body
 *                       of the lighting kernel instead of its variants,
 *                       resolve and raster one pixel at a time, setup's
 *                       routines once each — smaller and slower.
 *   ILLUM_NO_TEXTURES   no textures: illum_scene_add_texture is
 *                       ILLUM_UNSUPPORTED (so no material can name one)
 *                       and a mesh's texcoords and tangents are not kept.
 *   ILLUM_NO_REFERENCE  no double-precision reference path:
 *                       illum_renderer_create with desc.reference is
 *                       ILLUM_UNSUPPORTED.
 *   ILLUM_NO_MESSAGES   no text: loggers are never called (results are
 *                       unchanged), illum_stats.kernel is "".
 */
#ifndef ILLUM_ILLUM_H
#define ILLUM_ILLUM_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ILLUM_VERSION_MAJOR 0
#define ILLUM_VERSION_MINOR 1
#define ILLUM_VERSION_PATCH 0
#define ILLUM_VERSION_STRING "0.1.0"

/* ---- Results ----------------------------------------------------------- */

/* X(name, message): one list makes both the enum and illum_result_str(). */
#define ILLUM_RESULT_LIST(X)                                                  \
    X(OK, "success")                                                         \
    X(INVALID_ARGUMENT, "invalid argument")                                  \
    X(OUT_OF_MEMORY, "out of memory")                                        \
    X(IO_ERROR, "cannot read or write the file")                             \
    X(PARSE_ERROR, "malformed input")                                        \
    X(UNSUPPORTED, "unsupported feature")                                    \
    X(NOT_FOUND, "not found")                                                \
    X(TOO_LARGE, "too large")

typedef enum illum_result {
#define ILLUM_X(name, msg) ILLUM_##name,
    ILLUM_RESULT_LIST(ILLUM_X)
#undef ILLUM_X
    ILLUM_RESULT_COUNT
} illum_result;

/* A static English message for a result code; never NULL. */
const char *illum_result_str(illum_result result);

/* ---- Logging and allocation ------------------------------------------- */

typedef enum illum_log_level {
    ILLUM_LOG_DEFAULT = 0, /* = ILLUM_LOG_ERROR */
    ILLUM_LOG_ERROR,
    ILLUM_LOG_WARNING,
    ILLUM_LOG_INFO,
    ILLUM_LOG_COUNT
} illum_log_level;

/* Called with one line of text (no trailing newline). May be called from
 * the thread that called the illum function, never from another. */
typedef struct illum_logger {
    void (*fn)(void *user, illum_log_level level, const char *message);
    void *user;
} illum_logger;

/* Allocator hooks; all NULL means malloc/free. alloc returns memory aligned
 * to at least 64 bytes or NULL. */
typedef struct illum_allocator {
    void *(*alloc)(void *user, size_t size);
    void (*free)(void *user, void *ptr);
    void *user;
} illum_allocator;

/* ---- Scene ------------------------------------------------------------- */

typedef struct illum_scene illum_scene;

/* Textures (SHADING.md §10). A texture is an RGBA8 image (alpha is read
 * by nothing in §10) with its sampler, converted once, when it is added,
 * into the stored format of §10: level 0 as the 8-bit values with a
 * 256-entry decode table (the exact sRGB curve, or c / 255), every further
 * level down to 1 × 1 (each side halved, rounded down, at least 1) by a
 * 2 × 2 box filter of the decoded level above in linear space, rounded to
 * float (an odd side's last row or column is left out; a side of 1 is
 * averaged with itself). Sampling is exact (texture.h): every ISA and CPU
 * gives the same bits. */
typedef enum illum_wrap {
    ILLUM_WRAP_DEFAULT = 0, /* = ILLUM_WRAP_REPEAT */
    ILLUM_WRAP_REPEAT,
    ILLUM_WRAP_MIRRORED_REPEAT,
    ILLUM_WRAP_CLAMP, /* clamp to edge */
    ILLUM_WRAP_COUNT
} illum_wrap;

/* "repeat", "mirrored-repeat", "clamp" (see illum_light_type_name). */
const char *illum_wrap_name(illum_wrap wrap);
illum_wrap illum_wrap_parse(const char *name);

/* glTF's (and GL's) filters. A magnification filter is NEAREST or LINEAR
 * (DEFAULT: LINEAR); a minification filter any (DEFAULT:
 * LINEAR_MIPMAP_LINEAR, trilinear). */
typedef enum illum_filter {
    ILLUM_FILTER_DEFAULT = 0,
    ILLUM_FILTER_NEAREST,
    ILLUM_FILTER_LINEAR,
    ILLUM_FILTER_NEAREST_MIPMAP_NEAREST,
    ILLUM_FILTER_LINEAR_MIPMAP_NEAREST,
    ILLUM_FILTER_NEAREST_MIPMAP_LINEAR,
    ILLUM_FILTER_LINEAR_MIPMAP_LINEAR,
    ILLUM_FILTER_COUNT
} illum_filter;

/* "nearest", "linear", "nearest-mipmap-nearest", "linear-mipmap-nearest",
 * "nearest-mipmap-linear", "linear-mipmap-linear". */
const char *illum_filter_name(illum_filter filter);
illum_filter illum_filter_parse(const char *name);

typedef struct illum_sampler {
    illum_wrap wrap_s, wrap_t;      /* u and v */
    illum_filter mag_filter, min_filter;
} illum_sampler;

typedef struct illum_texture {
    int width, height;    /* 1 … 16384 each */
    const uint8_t *rgba;  /* width · height · 4 bytes, row 0 at v = 0 (glTF's top) */
    bool srgb;            /* decode with the sRGB curve (base colour, emission); else linear */
    illum_sampler sampler;
} illum_texture;

/* A material's use of a texture: which one, through which TEXCOORD set,
 * and KHR_texture_transform's matrix. */
typedef struct illum_texture_ref {
    uint32_t texture;  /* 1 + the index from illum_scene_add_texture; 0: no texture */
    uint32_t texcoord; /* 0: TEXCOORD_0 (illum_mesh.texcoords[0]), 1: TEXCOORD_1 */
    /* normal texture: its scale; occlusion texture: its strength; taken as
     * given (glTF's default is 1), ignored by the other three */
    float scale;
    /* uv' = (t[0] u + t[2] v + t[4], t[1] u + t[3] v + t[5]) (column-major
     * 3 × 2, KHR_texture_transform's offset · rotation · scale); all zero:
     * the identity */
    float transform[6];
} illum_texture_ref;

/* extras.illum fields that win over the textured values (illum_material.fixed). */
enum {
    ILLUM_FIXED_KA = 1u,
    ILLUM_FIXED_KD = 2u,
    ILLUM_FIXED_KS = 4u,
    ILLUM_FIXED_SHININESS = 8u,
};

typedef struct illum_material {
    float ka[3];     /* ambient reflectance */
    float kd[3];     /* diffuse reflectance */
    float ks[3];     /* specular reflectance */
    float shininess; /* n, clamped to [0, 16384] at render time */
    bool double_sided;
    float emissive[3]; /* added to C before exposure (SHADING.md §9); 0: none */
    /* Textures (SHADING.md §10), each optional (texture 0); all zero: an
     * untextured material, rendered as before textures existed. With a
     * base colour or metallic-roughness texture, k_d, k_s, n and k_a are
     * SHADING.md §4's formulas per pixel, from base_color, metallic and
     * roughness times the texture (those three fields are read only then),
     * except the ones named in fixed, which keep the fields above. The
     * occlusion texture scales the ambient term, the emissive texture
     * multiplies emissive, the normal texture bends the normal (Phong
     * mode, meshes with tangents only). Flat and Gouraud shading of a
     * textured material split the light from the material (§10) and use
     * the untextured shininess. */
    illum_texture_ref base_color_texture;
    illum_texture_ref metallic_roughness_texture;
    illum_texture_ref occlusion_texture;
    illum_texture_ref emissive_texture;
    illum_texture_ref normal_texture;
    float base_color[3]; /* baseColorFactor.rgb */
    float metallic, roughness;
    unsigned fixed;      /* ILLUM_FIXED_* */
} illum_material;

typedef struct illum_mesh {
    const float *positions; /* 3 floats a vertex, model space */
    const float *normals;   /* 3 floats a vertex, or NULL (faceted) */
    const float *colors;    /* 3 floats a vertex (COLOR_0: multiplies k_d and k_a), or NULL */
    const uint32_t *indices; /* 3 a triangle, or NULL: vertices in order */
    uint32_t vertex_count;
    uint32_t index_count;   /* a multiple of 3; ignored without indices */
    uint32_t material;      /* index from illum_scene_add_material */
    float transform[16];    /* model → world; all zero means identity */
    /* What textured materials read (SHADING.md §10), or NULL: TEXCOORD_0
     * and _1 (2 floats a vertex; a missing set reads uv = (0, 0)) and
     * TANGENT (4 floats a vertex, xyz and the handedness w = ±1; the
     * normal texture needs it). */
    const float *texcoords[2];
    const float *tangents;
} illum_mesh;
/* Front faces are counter-clockwise as seen after the transform: a mesh
 * under a mirroring transform (negative determinant) needs its triangles'
 * order reversed, as glTF requires and illum's importer does. */

typedef enum illum_light_type {
    ILLUM_LIGHT_DEFAULT = 0, /* = ILLUM_LIGHT_DIRECTIONAL */
    ILLUM_LIGHT_DIRECTIONAL,
    ILLUM_LIGHT_POINT,
    ILLUM_LIGHT_SPOT,
    ILLUM_LIGHT_COUNT
} illum_light_type;

/* Names of enum values. Each public enum has a pair: illum_<enum>_name
 * gives a static string ("default" for the DEFAULT value, "unknown" for a
 * value out of range; never NULL) and illum_<enum>_parse the value of a
 * name — the DEFAULT value for "default", the enum's _COUNT for a name it
 * does not know. name must not be NULL. Both are part of the embedded core.
 * Light types: "directional", "point", "spot" (KHR_lights_punctual's). */
const char *illum_light_type_name(illum_light_type type);
illum_light_type illum_light_type_parse(const char *name);

/* World space. SHADING.md §3. */
typedef struct illum_light {
    illum_light_type type;
    float color[3];
    float intensity;
    float position[3];  /* point, spot */
    float direction[3]; /* the way the light travels: directional, spot axis */
    float range;        /* 0 = no range (no window) */
    float inner_cone;   /* spot: radians */
    float outer_cone;   /* spot: radians */
} illum_light;

typedef enum illum_projection {
    ILLUM_PROJECTION_DEFAULT = 0, /* = ILLUM_PROJECTION_PERSPECTIVE */
    ILLUM_PROJECTION_PERSPECTIVE,
    ILLUM_PROJECTION_ORTHOGRAPHIC,
    ILLUM_PROJECTION_COUNT
} illum_projection;

/* "perspective", "orthographic" (see illum_light_type_name). */
const char *illum_projection_name(illum_projection projection);
illum_projection illum_projection_parse(const char *name);

typedef struct illum_camera {
    illum_projection projection;
    float view[16]; /* world → view, rigid (eye at the origin, looking down −Z) */
    float yfov;     /* perspective: vertical field of view, radians */
    float ymag;     /* orthographic: half the view height */
    float znear;    /* > 0 */
    float zfar;     /* > znear, or 0 for an infinite far plane (perspective) */
} illum_camera;

/* Fills cam->view from an eye, a target and an up vector (up may be NULL
 * for +Y). Returns ILLUM_INVALID_ARGUMENT when eye = target or up is
 * parallel to the view direction. */
illum_result illum_camera_look_at(const float eye[3], const float target[3],
                                  const float up[3], illum_camera *cam);

typedef struct illum_scene_desc {
    illum_logger logger;
} illum_scene_desc;

/* An empty scene: no meshes, ambient 0.05, no lights (a frame then uses the
 * default light of SHADING.md §5) and no camera (the default camera). desc
 * may be NULL (no logger). */
illum_result illum_scene_create(const illum_scene_desc *desc, illum_scene **out);
void illum_scene_destroy(illum_scene *scene);

/* The builders copy what they are given. They return ILLUM_INVALID_ARGUMENT
 * for values out of range (a material index not added yet, indices beyond
 * the vertices, a count not a multiple of 3, positions NULL with vertices,
 * an unknown light type or projection) and ILLUM_OUT_OF_MEMORY. index (of
 * the new material) may be NULL. */
illum_result illum_scene_add_material(illum_scene *scene, const illum_material *material,
                                      uint32_t *index);
illum_result illum_scene_add_mesh(illum_scene *scene, const illum_mesh *mesh);
/* Converts texture into the stored format (see illum_texture); index may
 * be NULL. Add textures before the materials that name them: a material
 * naming a texture not added, or a texcoord other than 0 and 1, is
 * ILLUM_INVALID_ARGUMENT. So is a size out of range, rgba NULL, an enum out
 * of range or a mipmap filter as mag_filter. ILLUM_UNSUPPORTED in a build
 * with ILLUM_NO_TEXTURES ("Build options"). */
illum_result illum_scene_add_texture(illum_scene *scene, const illum_texture *texture,
                                     uint32_t *index);
illum_result illum_scene_add_light(illum_scene *scene, const illum_light *light);
illum_result illum_scene_set_camera(illum_scene *scene, const illum_camera *camera);
void illum_scene_set_ambient(illum_scene *scene, const float rgb[3]);

/* A built-in scene of BENCH.md by name: "spheres-S" (S = 2 … 1024 stacks)
 * or "overdraw-L" (L = 1 … 4096 layers). ILLUM_NOT_FOUND for another name.
 * desc may be NULL. */
illum_result illum_scene_generate(const char *name, const illum_scene_desc *desc,
                                  illum_scene **out);

typedef struct illum_scene_info {
    uint32_t meshes, materials, lights, textures;
    uint64_t vertices, triangles;
    bool has_camera;
    float centre[3], radius; /* the bounding sphere of SHADING.md §5 (world) */
} illum_scene_info;

/* Re-rendering. A scene is built or parsed once and can be rendered any
 * number of times, by any renderers. Camera, lights and ambient can change
 * between frames without touching the meshes: every frame rebuilds the
 * view-space lights, the matrices and the kernel choice from them, and
 * keeps nothing of the previous frame but buffers. Mode, size, precision,
 * ISA, supersampling and threads belong to the renderer: for another one,
 * make another renderer (cheap next to parsing) and keep the scene. */

/* The camera a frame of the given aspect (width / height) uses: the
 * scene's, or the default of SHADING.md §5. */
void illum_scene_get_camera(const illum_scene *scene, float aspect, illum_camera *camera);

/* Back to the default camera of SHADING.md §5 (framing the whole scene). */
void illum_scene_clear_camera(illum_scene *scene);

/* No lights (a frame then uses the default light of SHADING.md §5). */
void illum_scene_clear_lights(illum_scene *scene);

void illum_scene_get_info(const illum_scene *scene, illum_scene_info *info);

/* ---- Renderer ---------------------------------------------------------- */

typedef enum illum_shading {
    ILLUM_SHADING_DEFAULT = 0, /* = ILLUM_SHADING_PHONG */
    ILLUM_SHADING_FLAT,
    ILLUM_SHADING_GOURAUD,
    ILLUM_SHADING_PHONG,
    ILLUM_SHADING_COUNT
} illum_shading;

/* "flat", "gouraud", "phong" (see illum_light_type_name). */
const char *illum_shading_name(illum_shading shading);
illum_shading illum_shading_parse(const char *name);

typedef enum illum_specular {
    ILLUM_SPECULAR_DEFAULT = 0, /* = ILLUM_SPECULAR_PHONG */
    ILLUM_SPECULAR_PHONG,
    ILLUM_SPECULAR_BLINN,
    ILLUM_SPECULAR_COUNT
} illum_specular;

/* "phong", "blinn" (see illum_light_type_name). */
const char *illum_specular_name(illum_specular specular);
illum_specular illum_specular_parse(const char *name);

/* Accuracy class of the lighting kernel (SHADING.md §8). */
typedef enum illum_precision {
    ILLUM_PRECISION_DEFAULT = 0, /* = ILLUM_PRECISION_HALF */
    ILLUM_PRECISION_EXACT,
    ILLUM_PRECISION_HALF,
    ILLUM_PRECISION_FAST,
    ILLUM_PRECISION_COUNT
} illum_precision;

/* "exact", "half", "fast" (see illum_light_type_name). */
const char *illum_precision_name(illum_precision precision);
illum_precision illum_precision_parse(const char *name);

/* Instruction set of the lighting kernel. DEFAULT: the best the CPU has,
 * or the one named by the environment variable ILLUM_ISA
 * (scalar|sse2|avx2|avx512|neon|mve). A request beyond the CPU falls back
 * to the best it has. MVE: Helium, the M-profile vector extension
 * (Cortex-M55), in the embedded core built for it. */
typedef enum illum_isa {
    ILLUM_ISA_DEFAULT = 0,
    ILLUM_ISA_SCALAR,
    ILLUM_ISA_SSE2,
    ILLUM_ISA_AVX2,
    ILLUM_ISA_AVX512,
    ILLUM_ISA_NEON,
    ILLUM_ISA_MVE,
    ILLUM_ISA_COUNT
} illum_isa;

/* "scalar", "sse2", "avx2", "avx512", "neon", "mve" (see illum_light_type_name). */
const char *illum_isa_name(illum_isa isa);
illum_isa illum_isa_parse(const char *name);

/* An image: linear scene-referred colour, unexposed and unclamped. The
 * renderer's (illum_renderer_image) stays valid until its next illum_render
 * or destroy. */
typedef struct illum_image {
    int width, height;
    const float *rgba;  /* width·height·4 floats, row 0 at the top; A = coverage */
    const float *depth; /* width·height floats, +inf where empty; NULL unless desc.depth */
} illum_image;

typedef struct illum_renderer illum_renderer;

typedef struct illum_renderer_desc {
    int width, height;     /* 0 → 1920 × 1080; each 1 … 16384 */
    illum_shading shading;
    illum_specular specular;
    illum_precision precision;
    illum_isa isa;
    bool reference;        /* double-precision reference path (slow; tests;
                              ILLUM_UNSUPPORTED with ILLUM_NO_REFERENCE) */
    bool depth;            /* keep the Z plane (view-space depth) */
    int threads;           /* worker threads, 1 … 32; 0: the number of online CPUs */
    illum_logger logger;
    illum_allocator allocator;
    size_t memory_budget;  /* bytes the renderer may hold in all; 0: no limit */
    /* Triangle records a worker holds before the frame flushes them (the
     * main term of the footprint that does not follow the image size);
     * 0: 2^18. From 1024 on (256 with band_local); small values suit small
     * devices, at the price of more flushes. */
    size_t arena_records;
    /* Band output: when set, each band of rows is handed over when it is
     * final, with an image of just those rows (rgba and depth start at row
     * y0), on the thread of a worker — one band at a time per worker, any
     * order; a band with nothing drawn in it costs no more than the call.
     * The image of illum_renderer_image() then has rgba = depth = NULL
     * (the renderer keeps a colour plane of the samples only so that the
     * records can be flushed before a frame is done). */
    void (*band_fn)(void *user, const illum_image *band, int y0, int y1);
    void *band_user;
    /* With band_fn, for devices with little memory: hold the planes of one
     * band at a time (visibility, colour, Z), not the frame's. Each band is
     * then a pass over the whole scene that keeps only the triangle records
     * touching it — the scene is transformed and set up once a band, so a
     * frame costs about as many front ends as it has bands — and the bands
     * go to band_fn one at a time, top to bottom, with the same bits as
     * without. The planes are one band's of 8 rows or more
     * (illum_renderer_footprint: in fixed), the chunk table and bins a
     * small device's. Not with ssaa > 1. Setup and lighting
     * counters (triangles_front … triangles_lit) count every pass. */
    bool band_local;
    /* Supersampling N × N (SHADING.md §9): samples at (x + (i + ½)/N,
     * y + (j + ½)/N), each covered and shaded as a pixel centre; the pixel
     * is their mean in linear space, A the covered fraction, Z the nearest
     * sample's depth. 0 or 1: none; at most 8, and N · size ≤ 16384. */
    int ssaa;
    float background[3];   /* colour where nothing is covered (A stays 0) */
} illum_renderer_desc;

/* Replaces each zero field of desc by its default. */
void illum_renderer_desc_defaults(illum_renderer_desc *desc);

/* ILLUM_INVALID_ARGUMENT for a size out of range or an unknown enum value,
 * ILLUM_UNSUPPORTED for the reference path in a build without it,
 * ILLUM_OUT_OF_MEMORY. desc may be NULL (every default). */
illum_result illum_renderer_create(const illum_renderer_desc *desc, illum_renderer **out);
void illum_renderer_destroy(illum_renderer *renderer);

/* Renders one frame of scene. Bad geometry (non-finite positions, zero-area
 * triangles) draws nothing and is no error. ILLUM_TOO_LARGE, before
 * anything is drawn, when the frame would need more memory than
 * desc.memory_budget; ILLUM_OUT_OF_MEMORY when an allocation fails (the
 * image is then cleared). */
illum_result illum_render(illum_renderer *renderer, const illum_scene *scene);

/* Memory. A renderer holds: per pixel (per sample with SSAA), the
 * visibility buffer (depth, record id), the colour plane — resolve lights
 * into it, there is no G-buffer — and the Z plane when asked for (with
 * SSAA, the pixels' colour and Z too); per worker thread, a fixed arena
 * of triangle records (flushed to the visibility buffer whenever it fills,
 * so it does not grow with the scene) and its bins; and, depending on the
 * scene, one transformed copy of its big meshes' vertices (up to 4 times
 * its largest, so that several are transformed in one pass) and its
 * lights. illum_renderer_create allocates
 * all but the scene-dependent part; illum_renderer_reserve (or the first
 * frame of a scene) allocates that. Once a scene is reserved, rendering it
 * allocates nothing. */
typedef struct illum_footprint {
    size_t bytes_per_pixel;   /* visibility, colour, Z (band_local: 0, one band's in fixed) */
    size_t bytes_per_record;  /* a triangle record with its attributes and bins */
    size_t records;           /* record capacity of all workers together */
    size_t bytes_per_vertex;  /* a transformed vertex */
    size_t vertices;          /* the shared vertex planes (0 without a scene) */
    size_t fixed;             /* queues, pools, chunk tables, lights */
    size_t total;             /* everything */
} illum_footprint;

/* What a renderer of desc would hold for scene (may be NULL: no scene
 * part). ILLUM_INVALID_ARGUMENT for a desc illum_renderer_create refuses;
 * desc may be NULL, as there. */
illum_result illum_renderer_footprint(const illum_renderer_desc *desc, const illum_scene *scene,
                                      illum_footprint *out);

/* Allocates what rendering scene needs, so that illum_render(renderer,
 * scene) allocates nothing. ILLUM_TOO_LARGE over the budget,
 * ILLUM_OUT_OF_MEMORY. */
illum_result illum_renderer_reserve(illum_renderer *renderer, const illum_scene *scene);


/* The last frame (rgba and depth NULL with a band callback). */
void illum_renderer_image(const illum_renderer *renderer, illum_image *image);

#define ILLUM_MAX_THREADS 32

typedef struct illum_thread_ms {
    double transform, setup, raster, resolve, shade, idle;
} illum_thread_ms;

/* What the last frame did: counts, what each skip removed, and the
 * wall-clock milliseconds of each stage (stages that run interleaved on
 * the workers are split by the time the workers spent in each). Every
 * count is taken where the work happens, by the worker doing it, and
 * summed when the frame ends. With SSAA n, "pixels" are samples of the
 * n·width × n·height grid (up to n² a pixel). */
typedef struct illum_stats {
    uint64_t triangles;           /* submitted */
    uint64_t triangles_front;     /* records left for raster after every skip below */
    uint64_t instances_culled;    /* meshes outside the frustum (bounding sphere) */
    uint64_t triangles_culled;    /* ... and their triangles */
    uint64_t triangles_outside;   /* wholly outside a frustum plane, or clipped away */
    uint64_t triangles_back;      /* back faces of single-sided materials */
    uint64_t triangles_empty;     /* zero area or no pixel centre */
    uint64_t triangles_nonfinite; /* a vertex not finite (dropped, SHADING.md §6) */
    uint64_t triangles_clipped;   /* went through the homogeneous clipper */
    uint64_t fragments;           /* samples that passed the depth test */
    uint64_t pixels_covered;      /* samples drawn (A = 1) */
    /* Points lit. The kernel lights each point once: these count the lanes
     * handed to it (or, on the reference path, the double evaluations).
     * Phong: pixels lit — each visible sample once, whatever the overdraw;
     * on the reference path lighting runs at resolve, so a sample that a
     * nearer triangle wins after a flush is lit again. Gouraud: each
     * vertex a record uses, once (each side a record uses, for a
     * double-sided material; a clipped triangle's vertices whatever its
     * pieces make) and, for triangles without vertex normals, the
     * vertices of each record lit with its face normal. Flat: the records
     * lit in setup, one each, hidden or not. A textured material's records
     * count twice a point (SHADING.md §10's split: Σ D and Σ S are two
     * kernel lanes) and, in Gouraud, are lit in setup at each record
     * vertex. Each is 0 in the other modes. */
    uint64_t pixels_shaded;
    uint64_t vertices_lit;
    uint64_t triangles_lit;
    /* Kernel batches (up to 64 points each, every mode; the reference path
     * runs none) and which optional work each ran, as the kernel reports
     * it; kernel_batches − batches_X is the work skipped. */
    uint64_t kernel_batches;
    uint64_t batches_specular;    /* the specular term ran (some k_s ≠ 0 in the batch) */
    uint64_t batches_spot;        /* ran the path with spot-light code (the frame has a
                                     spot light; the other paths leave it out) */
    uint64_t batches_emissive;    /* emission was added (some point's material emits) */
    uint64_t bands, bands_empty;  /* bands of rows, and those with nothing in them */
    uint64_t flushes;             /* times the records were rasterised and resolved */
    int threads;
    illum_isa isa;                /* the kernel's instruction set */
    const char *kernel;           /* the kernel variant (static string) */
    /* The stages' wall time: resolve includes the lighting of visible
     * pixels (Phong) and shade is the finish (background, SSAA, the band
     * callback). */
    double transform_ms, setup_ms, raster_ms, resolve_ms, shade_ms, total_ms;
    /* Each worker thread's part (threads of them): milliseconds in each
     * stage and idle — waiting for work, for the other workers at the end
     * of a pass, or for the caller between passes — adding up, for every
     * thread, to the frame's wall time after the lights are set up. */
    illum_thread_ms thread_ms[ILLUM_MAX_THREADS];
} illum_stats;

void illum_renderer_stats(const illum_renderer *renderer, illum_stats *stats);

/* ---- Display formats (libillum.a and the embedded core) ----------------
 *
 * Rows of an image converted into the caller's own buffer — a display's
 * framebuffer or a band buffer — in the format the display takes. Every
 * format applies SHADING.md §7 first: RGB × 2^EV, then the clamp to [0, 1]
 * when options->clamp is set; A (coverage) is never exposed. */

typedef enum illum_pixel_format {
    ILLUM_PIXEL_FORMAT_DEFAULT = 0, /* = ILLUM_PIXEL_FORMAT_RGBA32F */
    /* 16 bytes a pixel: float R G B A, the exposed value rounded once. */
    ILLUM_PIXEL_FORMAT_RGBA32F,
    /* 8 bytes: IEEE binary16 R G B A by round-to-nearest-even (overflow
     * +inf), the same values as a half-float EXR. */
    ILLUM_PIXEL_FORMAT_RGBA16F,
    /* 4 bytes: R G B as sRGB codes (IEC 61966-2-1, rounded to nearest: the
     * PNG preview's codes), A = coverage × 255 rounded (linear). */
    ILLUM_PIXEL_FORMAT_RGBA8_SRGB,
    /* 2 bytes: one uint16_t in the host's byte order, R in bits 15–11, G in
     * 10–5, B in 4–0, each the sRGB value rounded to 5 / 6 bits (panels
     * take gamma-encoded codes; linear 5-bit codes would crush every
     * shadow onto one or two steps). No alpha. Swap the bytes for a panel
     * that wants them big-endian. */
    ILLUM_PIXEL_FORMAT_RGB565,
    ILLUM_PIXEL_FORMAT_COUNT
} illum_pixel_format;

/* "rgba32f", "rgba16f", "rgba8-srgb", "rgb565" (see illum_light_type_name). */
const char *illum_pixel_format_name(illum_pixel_format format);
illum_pixel_format illum_pixel_format_parse(const char *name);

/* Bytes a pixel of format takes (16, 8, 4, 2); 0 for a value out of
 * range. */
size_t illum_pixel_format_size(illum_pixel_format format);

struct illum_output_options; /* the Output section below */

/* Converts rows [y0, y1) of image into dst: row y goes to
 * (char *)dst + (y − y0) · stride, width · illum_pixel_format_size(format)
 * bytes of it; the bytes between rows are left untouched, and dst needs
 * no particular alignment. options may be NULL (EV 0, no clamp); only its
 * exposure, clamp and logger are read.
 *
 * dither (RGBA8_SRGB and RGB565; ignored for the float formats): an
 * ordered 8 × 8 Bayer dither between the two codes around each value
 * instead of rounding to the nearest, so that smooth gradients do not
 * band — over a flat field the mean light equals the value to within
 * 1/128 of a code step. The threshold of a pixel depends on its absolute
 * position in the image, so bands converted one by one (a band callback)
 * give the same bytes as one call over the whole image. NaN gives code 0,
 * values at or above 1 the top code, in both modes.
 *
 * No allocation; about 2 KiB of stack; safe to call from several threads
 * at once (on separate destination rows). Each call builds a small code
 * table (up to ~800 evaluations of pow), so convert bands of a few
 * thousand pixels or more.
 *
 * ILLUM_INVALID_ARGUMENT (logged to options->logger): image->rgba NULL, a
 * size out of range, rows not within [0, height] or y0 > y1, an unknown
 * format, a non-finite exposure, a stride less than one row. y0 = y1 writes
 * nothing and returns ILLUM_OK. image and dst must not be NULL. */
illum_result illum_image_convert(const illum_image *image, int y0, int y1,
                                 illum_pixel_format format,
                                 const struct illum_output_options *options, bool dither,
                                 void *dst, size_t stride);

/* ---- Output (libillum.a; not part of an embedded core) ------------------ */

/* EXR compression, every one lossless; the names are "none", "rle",
 * "zips" (deflate, one line a chunk), "zip" (deflate, 16 lines), "piz"
 * (wavelet + Huffman, 32 lines) (see illum_light_type_name). The default
 * is ZIP at deflate level 1: measured on the board (README, "Output"),
 * the smallest file but for slower levels, written faster than the frame
 * renders. */
typedef enum illum_compression {
    ILLUM_COMPRESSION_DEFAULT = 0, /* = ILLUM_COMPRESSION_ZIP */
    ILLUM_COMPRESSION_NONE,
    ILLUM_COMPRESSION_RLE,
    ILLUM_COMPRESSION_ZIPS,
    ILLUM_COMPRESSION_ZIP,
    ILLUM_COMPRESSION_PIZ,
    ILLUM_COMPRESSION_COUNT
} illum_compression;

const char *illum_compression_name(illum_compression compression);
illum_compression illum_compression_parse(const char *name);

typedef struct illum_output_options {
    float exposure; /* EV: RGB × 2^EV (A and Z untouched) */
    bool clamp;     /* each RGB channel to [0, 1] after exposure */
    bool float32;   /* EXR: 32-bit float channels instead of half */
    bool depth;     /* EXR: add the Z channel (needs image->depth) */
    illum_logger logger;
    illum_compression compression; /* EXR */
    int zip_level;  /* EXR ZIP and ZIPS: deflate level 1 … 9; 0: 1 (the fastest) */
    /* Threads converting and compressing in illum_image_write_exr and
     * _png, 0 … 32 (0: the online CPUs); the file's bytes do not depend on
     * it. A stream works on the threads that deliver its bands. */
    int threads;
} illum_output_options;

/* EV = −log2(Y₉₉), Y₉₉ the nearest-rank 99th percentile of the luminance
 * over covered pixels; 0 when nothing is covered or Y₉₉ ≤ 0 (SHADING.md §7). */
float illum_image_auto_exposure(const illum_image *image);

/* OpenEXR, channels R G B A (and Z), options->compression, scan lines top
 * to bottom, the chunks compressed on options->threads threads. Written to
 * a temporary file beside path and renamed, so a failure leaves no file.
 * ILLUM_IO_ERROR when the file cannot be written; ILLUM_INVALID_ARGUMENT
 * (logged) for an empty path, an image without pixels or of a size out of
 * range, options the image cannot meet or out of range. options may be
 * NULL. */
illum_result illum_image_write_exr(const illum_image *image, const char *path,
                                   const illum_output_options *options);

/* The exposed image clamped to [0, 1], sRGB-encoded, 8-bit RGB PNG (zlib
 * level 1, filter Up: a preview's speed). Same temporary-file rule,
 * results and NULL options as the EXR writer. */
illum_result illum_image_write_png(const illum_image *image, const char *path,
                                   const illum_output_options *options);

/* Streamed output: a file written band by band as a renderer delivers
 * them, without a frame-sized float plane. Open a stream for the image
 * size and put illum_image_stream_band with the stream as band_user into
 * the renderer's descriptor (or call it yourself): it takes the bands in
 * any order, from several threads at once, each row once; a band is an
 * image of just its rows (width of the stream, height y1 − y0; depth when
 * options->depth). EXR: each chunk is converted and compressed on the
 * thread that completes it, and written in order (the file's bytes are
 * those of illum_image_write_exr for the same pixels, whatever the order
 * and the threads); rows of a chunk split between bands wait in a chunk
 * buffer, compressed chunks that arrive before their predecessors in
 * memory. PNG: rows are converted to 8-bit sRGB on the delivering
 * thread, kept as such (3 bytes a pixel) and encoded in order as soon as
 * they are contiguous. A failure inside a band (bad band, I/O, memory) is
 * kept and reported by close. Close writes what is left and commits the
 * file (temporary file + rename); it fails — leaving no file — when a row
 * is missing or a band failed; discard drops the stream and its file.
 * Both release the stream (NULL accepted). options is copied; its
 * exposure, clamp, float32, depth, compression and logger are read
 * (threads is not: the bands' threads compress). The logger is called
 * only from open and close. Open's results are the writers'. */
typedef struct illum_image_stream illum_image_stream;

illum_result illum_image_stream_open_exr(const char *path, int width, int height,
                                         const illum_output_options *options,
                                         illum_image_stream **out);
illum_result illum_image_stream_open_png(const char *path, int width, int height,
                                         const illum_output_options *options,
                                         illum_image_stream **out);
/* The band_fn of illum_renderer_desc; stream is an illum_image_stream. */
void illum_image_stream_band(void *stream, const illum_image *band, int y0, int y1);
illum_result illum_image_stream_close(illum_image_stream *stream);
void illum_image_stream_discard(illum_image_stream *stream);

/* Reads a single-part scan-line OpenEXR file (issue 6: `illum compare`):
 * channels R, G, B (half or float, required), A and Z (optional; A = 1
 * everywhere when absent, depth NULL without Z), row 0 the top of the data
 * window, half values widened exactly. On success *image owns its planes:
 * free them with illum_image_release. Results: ILLUM_INVALID_ARGUMENT,
 * ILLUM_IO_ERROR (missing or unreadable file), ILLUM_PARSE_ERROR (not
 * OpenEXR, corrupt chunks), ILLUM_UNSUPPORTED (tiled, deep or multi-part
 * files, subsampled or UINT channels, no RGB), ILLUM_TOO_LARGE,
 * ILLUM_OUT_OF_MEMORY; the logger gets one line naming the file. *image is
 * zeroed on failure. logger may be NULL. Thread-safe for separate images. */
illum_result illum_image_read_exr(const char *path, const illum_logger *logger,
                                  illum_image *image);

/* Frees the planes of an image that illum_image_read_exr (or another
 * function documented to hand over its planes) filled, and zeroes it.
 * Accepts NULL and a zeroed image. Never call it on illum_renderer_image's
 * image: the renderer owns that one. */
void illum_image_release(illum_image *image);

/* ---- glTF 2.0 (libillum.a; not part of an embedded core) --------------- */

typedef struct illum_gltf_options {
    uint32_t scene;  /* 0: the file's default scene (else scene 0); N: scene N − 1 */
    uint32_t camera; /* 0: the camera node of lowest index; N: camera node N − 1,
                        counting camera nodes of the scene in node order */
    bool no_textures; /* the materials' factors alone: no image is decoded and
                         no texture read (what the llvmpipe peer draws) */
    illum_logger logger;
} illum_gltf_options;

/* Loads a .gltf (external or data-URI buffers) or .glb file into a new
 * scene (*out, the caller's to destroy; NULL on failure). options may be
 * NULL (defaults, no logger). What is read and what is skipped (with one
 * warning each: points and lines, skins, morph targets): see README.md,
 * "glTF 2.0". Textures (SHADING.md §10): PNG and JPEG images from buffer
 * views, data: URIs or files beside the glTF (never outside its folder),
 * the five textures of a material with their samplers, texCoord sets 0
 * and 1, KHR_texture_transform; TEXCOORD_0/1 and TANGENT. An image that is
 * missing or does not decode is one warning and its textures are dropped,
 * never an error of the file. Results: ILLUM_IO_ERROR (missing or unreadable file or buffer),
 * ILLUM_PARSE_ERROR (malformed JSON or GLB, out-of-bounds accessor or view,
 * index out of range, a missing reference, a cycle in the node graph or a
 * node with two parents), ILLUM_UNSUPPORTED (a required extension illum
 * lacks), ILLUM_NOT_FOUND (no such scene or camera index), ILLUM_TOO_LARGE
 * (a file over 4 GiB, more than 8 GiB of geometry), ILLUM_OUT_OF_MEMORY.
 * The logger gets a message naming the file and the problem. Separate
 * calls may run on separate threads. */
illum_result illum_scene_load_gltf(const char *path, const illum_gltf_options *options,
                                   illum_scene **out);

/* The same from bytes in memory (.glb or .gltf JSON; detected from the
 * magic), which are only read during the call. External buffers are looked
 * up in base_dir (NULL: none allowed, ILLUM_IO_ERROR); name is used in
 * messages (NULL: "(memory)"). data may be NULL when size is 0. */
illum_result illum_scene_load_gltf_memory(const void *data, size_t size, const char *base_dir,
                                          const char *name, const illum_gltf_options *options,
                                          illum_scene **out);

/* Writes scene as glTF 2.0: path (.gltf) and its buffer beside it (.bin:
 * path with .gltf replaced), lights as KHR_lights_punctual, the camera as a
 * node, materials with extras.illum, the ambient in the scene's
 * extras.illum. illum_scene_load_gltf reads it back as the same scene, bit
 * for bit; meshes without triangles are left out. Textures, texture
 * coordinates and tangents are not written (one warning: the file is
 * untextured). Temporary files and rename, as the image
 * writers. Results: ILLUM_INVALID_ARGUMENT (an empty path, a
 * non-finite material, light, transform or ambient value, which JSON cannot
 * hold), ILLUM_IO_ERROR, ILLUM_OUT_OF_MEMORY. logger may be NULL. */
illum_result illum_scene_write_gltf(const illum_scene *scene, const char *path,
                                    const illum_logger *logger);

#ifdef __cplusplus
}
#endif

#endif
