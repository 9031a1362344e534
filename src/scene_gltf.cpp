/*
 * scene_gltf — the glTF 2.0 importer, the only C++ in illum. Stage: scene.
 *
 * In:  a .gltf (external or data-URI buffers) or .glb, as a path or bytes.
 * Out: an illum_scene built through the scene C API (scene.h): one mesh per
 *      (drawn node, triangle primitive) in draw order (SHADING.md §5: depth
 *      first, children in listed order, primitives in order) with the
 *      node's model → world transform (a mirroring node's triangles with two
 *      indices swapped, glTF's winding rule), normals and COLOR_0 when
 *      present; materials per SHADING.md §4 (and the emission of §9); the
 *      KHR_lights_punctual lights of the drawn nodes in world space; the
 *      camera of §5; the ambient of the scene's extras.illum.
 * Space: glTF's world (right-handed, +Y up, metres), unchanged.
 *
 * tinygltf 2.7 parses the JSON and loads the buffers; everything it leaves
 * unchecked is checked here before a byte is read: the GLB chunk layout,
 * integer fields that tinygltf would truncate to int, every bufferView,
 * accessor (offset, stride, count, sparse) against its buffer, every index
 * against its vertex count, the node graph (one parent, no cycle). So a
 * malformed file gives an illum_result and one message naming the file and
 * the problem, never a read out of bounds. Memory stays proportional to the
 * input, but for instanced geometry, which is capped by MAX_SCENE_BYTES.
 *
 * Textures (SHADING.md §10): tinygltf hands images over undecoded (a no-op
 * loader; TINYGLTF_NO_EXTERNAL_IMAGE). The images a material uses are
 * decoded here, once each, by Debian's stb_image (PNG, JPEG; libstb) from
 * a bufferView, a data: URI or a file beside the glTF (base_dir only),
 * then added through illum_scene_add_texture with the glTF sampler, once a
 * (texture, sRGB or linear); KHR_texture_transform becomes the texture
 * reference's matrix. An image that is missing or does not decode is one
 * warning and its textures are dropped, never an error of the file. Files
 * are read only through the callbacks below (TINYGLTF_NO_FS).
 *
 * Exceptions: nlohmann::json keeps its exceptions (JSON_NOEXCEPTION would
 * turn each throw into abort()); tinygltf is built with TINYGLTF_NOEXCEPTION
 * and every entry point catches everything, so nothing C++ crosses the C
 * boundary (std::bad_alloc → ILLUM_OUT_OF_MEMORY).
 */
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NOEXCEPTION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#define TINYGLTF_USE_CPP14
#include <fstream> /* tinygltf's writer wants it even with TINYGLTF_NO_FS */
#include <tiny_gltf.h>

extern "C" {
#include "detmath.h"
#include "scene.h"
}
#include <stb/stb_image.h>

#include <sys/stat.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using json = nlohmann::json;

/* Limits. Files are read whole: tinygltf takes 32-bit sizes. */
constexpr uint64_t MAX_FILE_BYTES = 0xFFFFFFF0u;
/* Deepest JSON nesting accepted; tinygltf converts extras recursively. */
constexpr int MAX_JSON_DEPTH = 128;
/* Elements of an accessor without a bufferView (zeros + sparse): nothing in
 * the file backs them, so they are capped on their own. */
constexpr uint64_t MAX_UNBACKED_COUNT = 1u << 24;
/* Vertex data, indices and their instanced copies of one scene, in bytes. */
constexpr uint64_t MAX_SCENE_BYTES = 8ull << 30;

/* Extensions a file may require. Texture extensions are accepted because
 * textures are ignored as a whole. */
const char *const SUPPORTED_REQUIRED[] = {
    "KHR_lights_punctual", "KHR_mesh_quantization", "KHR_materials_emissive_strength",
    "KHR_texture_transform",
    "KHR_texture_basisu",  "EXT_texture_webp",      "EXT_texture_avif",
    "MSFT_texture_dds",
};

/* ---- Files for tinygltf ------------------------------------------------- */

struct fs_context {
    std::string base;  /* external files must lie under it; "" = none allowed */
    bool allowed = false;
    bool io_failed = false;
};

bool fs_exists(const std::string &path, void *user) {
    auto *ctx = static_cast<fs_context *>(user);
    if (!ctx->allowed) {
        ctx->io_failed = true;
        return false;
    }
    std::string prefix = ctx->base;
    if (!prefix.empty() && prefix.back() != '/') prefix += '/';
    /* tinygltf also tries the current directory: only base counts. */
    if (path.compare(0, prefix.size(), prefix) != 0) return false;
    struct stat st;
    bool ok = stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
    if (!ok) ctx->io_failed = true;
    return ok;
}

std::string fs_expand(const std::string &path, void *) { return path; }

/* Reads a regular file of at most MAX_FILE_BYTES; false with the reason in
 * *err (and *too_large set when that is the reason). */
bool read_whole(std::vector<unsigned char> *out, std::string *err, const std::string &path,
                bool *too_large = nullptr) {
    FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) {
        if (err) *err = std::strerror(errno);
        return false;
    }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        if (err) *err = "not a regular file";
        std::fclose(f);
        return false;
    }
    if ((uint64_t)st.st_size > MAX_FILE_BYTES) {
        if (err) *err = "larger than 4 GiB";
        if (too_large) *too_large = true;
        std::fclose(f);
        return false;
    }
    out->resize((size_t)st.st_size);
    size_t got = out->empty() ? 0 : std::fread(out->data(), 1, out->size(), f);
    bool ok = got == out->size() && !std::ferror(f);
    if (!ok && err) *err = std::ferror(f) ? std::strerror(errno) : "file shrank while read";
    std::fclose(f);
    return ok;
}

bool fs_read(std::vector<unsigned char> *out, std::string *err, const std::string &path,
             void *user) {
    auto *ctx = static_cast<fs_context *>(user);
    bool ok = read_whole(out, err, path);
    if (!ok) ctx->io_failed = true;
    return ok;
}

bool fs_write(std::string *err, const std::string &, const std::vector<unsigned char> &, void *) {
    if (err) *err = "illum does not write through tinygltf";
    return false;
}

/* Images are not decoded by tinygltf: the bytes of the data: URIs and
 * bufferViews it hands over are kept by image index (user: the map), to be
 * decoded when a material uses them (loader::decode_image). */
bool image_keep(tinygltf::Image *, const int index, std::string *, std::string *, int, int,
                const unsigned char *bytes, int size, void *user) {
    auto *kept = static_cast<std::map<int, std::vector<unsigned char>> *>(user);
    if (bytes && size > 0) (*kept)[index].assign(bytes, bytes + size);
    return true;
}

/* v[key] when v is an object holding key, else a null Value (tinygltf's
 * Value::Get asserts on anything but an object). */
const tinygltf::Value &member(const tinygltf::Value &v, const char *key) {
    static const tinygltf::Value null_value;
    return v.Has(key) ? v.Get(key) : null_value;
}

/* ---- Little-endian reads ---------------------------------------------- */

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
constexpr bool HOST_LITTLE_ENDIAN = true; /* glTF's byte order: copy as it is */
#else
constexpr bool HOST_LITTLE_ENDIAN = false;
#endif

uint32_t rd_u32(const unsigned char *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
uint16_t rd_u16(const unsigned char *p) { return (uint16_t)(p[0] | p[1] << 8); }
float rd_f32(const unsigned char *p) {
    uint32_t u = rd_u32(p);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

int component_size(int type) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0; /* DOUBLE is no glTF component type */
    }
}

int component_count(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
    }
}

/* One component as float, normalised as glTF §3.11 says when asked. */
float read_component(const unsigned char *p, int type, bool normalized) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return rd_f32(p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int v = (int8_t)p[0];
        return normalized ? (float)std::fmax(v / 127.0, -1.0) : (float)v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? (float)(p[0] / 255.0) : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int v = (int16_t)rd_u16(p);
        return normalized ? (float)std::fmax(v / 32767.0, -1.0) : (float)v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        unsigned v = rd_u16(p);
        return normalized ? (float)(v / 65535.0) : (float)v;
    }
    default: return 0.0f;
    }
}

uint32_t read_index(const unsigned char *p, int type) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return rd_u16(p);
    default: return rd_u32(p);
    }
}

/* ---- Matrices (double, column-major) ---------------------------------- */

struct mat4 {
    double m[16];
};

mat4 mat_identity() {
    mat4 r = {};
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1.0;
    return r;
}

mat4 mat_mul(const mat4 &a, const mat4 &b) {
    mat4 r;
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++) s += a.m[k * 4 + row] * b.m[c * 4 + k];
            r.m[c * 4 + row] = s;
        }
    return r;
}

double det3(const mat4 &a) {
    const double *m = a.m;
    return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
           m[8] * (m[1] * m[6] - m[5] * m[2]);
}

double len3(const double v[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* ---- The loader ------------------------------------------------------- */

struct decoded {
    std::vector<float> pos, nrm, col; /* nrm, col empty: none */
    std::vector<float> uv[2], tan;    /* TEXCOORD_0, _1, TANGENT; empty: none */
    std::vector<uint32_t> idx;   /* triangle list */
};

struct fail {
    illum_result result;
};

class loader {
  public:
    loader(const char *name, const illum_logger *log, const illum_gltf_options &opt)
        : name_(name ? name : "(memory)"), log_(log), opt_(opt) {}

    illum_result run(const unsigned char *data, size_t size, const char *base_dir,
                     illum_scene **out);

  private:
    std::string name_;
    const illum_logger *log_;
    illum_gltf_options opt_;
    tinygltf::Model model_;
    illum_scene *scene_ = nullptr;
    std::vector<int> parent_;
    std::vector<uint32_t> material_map_;
    int64_t default_material_ = -1;
    std::map<std::pair<int, int>, std::unique_ptr<decoded>> cache_;
    bool files_allowed_ = false;
    std::string base_;                          /* external images: beside the glTF */
    std::map<std::pair<int, bool>, uint32_t> textures_; /* (glTF texture, sRGB) → 1 + illum texture; 0: dropped */
    std::map<int, std::vector<unsigned char>> encoded_; /* data: URIs and bufferViews, as stored */
    std::map<int, std::vector<unsigned char>> images_;  /* decoded RGBA8 (empty: failed) */
    std::map<int, std::pair<int, int>> image_size_;
    uint64_t budget_ = 0;
    unsigned warned_ = 0;
    uint64_t skipped_lines_ = 0, skipped_nopos_ = 0;

    enum warn_flag : unsigned {
        W_NONFINITE = 1, W_MORPH = 2, W_TRAILING = 4, W_SINGULAR_LIGHT = 8, W_NO_TANGENT = 16,
        W_NO_TEXCOORD = 32,
    };

    [[noreturn]] void error(illum_result r, const char *fmt, ...) ILLUM_PRINTF(3, 4);
    void warn(const char *fmt, ...) ILLUM_PRINTF(2, 3);
    void info(const char *fmt, ...) ILLUM_PRINTF(2, 3);
    void warn_once(unsigned flag, const char *msg);
    void vlog(illum_log_level level, const char *fmt, va_list ap);

    void check_glb(const unsigned char *data, size_t size, size_t *json_off, size_t *json_len,
                   size_t *glb_len);
    void precheck_json(const char *text, size_t len);
    void check_ints(const json &v, const std::string &path, int depth);
    void parse(const unsigned char *data, size_t size, bool glb, const char *base_dir);
    void check_model();
    void check_view(int view, uint64_t offset, uint64_t bytes, uint64_t stride, uint64_t count,
                    const char *what, int accessor);
    void check_accessor(int a);
    void check_nodes();
    void read_floats(int a, int want_comps, const char *what, std::vector<float> *out);
    void read_indices(int a, uint32_t vertex_count, std::vector<uint32_t> *out);
    void read_colors(int a, std::vector<float> *out);
    const decoded *decode(int mesh, int prim);
    void compact(decoded *d);
    uint32_t material_index(int m);
    void add_materials();
    bool image_bytes(int image, std::vector<unsigned char> *bytes, std::string *why);
    const std::vector<unsigned char> &decode_image(int image);
    uint32_t texture(int tex, bool srgb);
    illum_texture_ref texture_ref(const tinygltf::TextureInfo &info, bool srgb, size_t material,
                                  const char *what);
    mat4 local_matrix(int n);
    void add_light(int node, const mat4 &world);
    void set_camera(int node, const mat4 &world);
    void take(uint64_t bytes);
    void build(illum_scene *s);
};

void loader::vlog(illum_log_level level, const char *fmt, va_list ap) {
    if (!log_ || !log_->fn) return;
    char line[900];
    std::vsnprintf(line, sizeof line, fmt, ap);
    illum_log(log_, level, "%s: %s", name_.c_str(), line);
}

void loader::error(illum_result r, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog(ILLUM_LOG_ERROR, fmt, ap);
    va_end(ap);
    throw fail{r};
}

void loader::warn(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog(ILLUM_LOG_WARNING, fmt, ap);
    va_end(ap);
}

void loader::info(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog(ILLUM_LOG_INFO, fmt, ap);
    va_end(ap);
}

void loader::warn_once(unsigned flag, const char *msg) {
    if (warned_ & flag) return;
    warned_ |= flag;
    warn("%s", msg);
}

/* The GLB container (glTF §4.4), checked before tinygltf sees it: tinygltf
 * 2.7 lets a BIN chunk reach 8 bytes past the end. */
void loader::check_glb(const unsigned char *d, size_t size, size_t *json_off, size_t *json_len,
                       size_t *glb_len) {
    if (size < 12) error(ILLUM_PARSE_ERROR, "truncated GLB: %zu bytes, the header alone is 12", size);
    uint32_t version = rd_u32(d + 4), length = rd_u32(d + 8);
    if (version != 2) error(ILLUM_UNSUPPORTED, "GLB version %u (only 2 is glTF 2.0)", version);
    if (length > size)
        error(ILLUM_PARSE_ERROR, "truncated GLB: the header says %u bytes, there are %zu", length,
              size);
    if (length < 20) error(ILLUM_PARSE_ERROR, "GLB of %u bytes has no JSON chunk", length);
    uint32_t c0 = rd_u32(d + 12), t0 = rd_u32(d + 16);
    if (t0 != 0x4E4F534Au) error(ILLUM_PARSE_ERROR, "GLB: the first chunk is not JSON");
    if (c0 == 0 || (uint64_t)c0 > length - 20u)
        error(ILLUM_PARSE_ERROR, "GLB: JSON chunk of %u bytes runs past the end (%u bytes)", c0,
              length);
    uint64_t off = 20ull + c0;
    if (off < length) {
        if (length - off < 8)
            error(ILLUM_PARSE_ERROR, "GLB: truncated chunk header at byte %llu",
                  (unsigned long long)off);
        uint32_t c1 = rd_u32(d + off);
        if ((uint64_t)c1 > length - off - 8)
            error(ILLUM_PARSE_ERROR, "GLB: chunk of %u bytes at byte %llu runs past the end (%u bytes)",
                  c1, (unsigned long long)off, length);
    }
    *json_off = 20;
    *json_len = c0;
    *glb_len = length;
}

/* Integers tinygltf reads as int must fit one (it truncates 2^32 + 1 to 1);
 * index fields must be integers (it silently drops a 1.5 or a "1").
 * extras are free-form and skipped. */
void loader::check_ints(const json &v, const std::string &path, int depth) {
    static const char *const index_keys[] = {
        "mesh",  "camera",        "skin",       "material",   "indices",    "bufferView",
        "buffer", "node",         "light",      "scene",      "source",     "sampler",
        "index", "mode",          "count",      "componentType", "byteOffset", "byteLength",
        "byteStride", "target",   "texCoord",   "skeleton",   "inverseBindMatrices",
        "input", "output"};
    static const char *const index_arrays[] = {"children", "nodes", "joints"};
    auto among = [](const std::string &k, const char *const *b, const char *const *e) {
        return std::find_if(b, e, [&](const char *s) { return k == s; }) != e;
    };
    if (v.is_object()) {
        bool attributes = path.size() >= 11 && path.compare(path.size() - 11, 11, "/attributes") == 0;
        for (auto it = v.begin(); it != v.end(); ++it) {
            const std::string &k = it.key();
            const json &c = it.value();
            if (k == "extras") continue;
            std::string p = path + "/" + k;
            bool index = attributes || among(k, std::begin(index_keys), std::end(index_keys));
            if (index && !c.is_number_integer() &&
                !((k == "target" || k == "indices") && c.is_object()))
                error(ILLUM_PARSE_ERROR, "%s must be an integer", p.c_str());
            /* tinygltf takes −1 for "absent" and drops a negative stride:
             * neither may stand in a file (bugs B1, B2). */
            if (index && c.is_number_integer() && !c.is_number_unsigned())
                error(ILLUM_PARSE_ERROR, "%s must not be negative: %s%s %lld", p.c_str(),
                      p == "/scene" ? "default " : "", k.c_str(), (long long)c.get<int64_t>());
            if (k == "byteStride" && c.is_number_unsigned() &&
                (c.get<uint64_t>() < 4 || c.get<uint64_t>() > 252 || c.get<uint64_t>() % 4))
                error(ILLUM_PARSE_ERROR, "%s must be a multiple of 4 from 4 to 252 (%llu)", p.c_str(),
                      (unsigned long long)c.get<uint64_t>());
            if (depth > 0 && c.is_array() &&
                among(k, std::begin(index_arrays), std::end(index_arrays)))
                for (size_t i = 0; i < c.size(); i++)
                    if (!c[i].is_number_unsigned())
                        error(ILLUM_PARSE_ERROR, "%s/%zu must be a non-negative integer", p.c_str(), i);
            check_ints(c, p, depth + 1);
        }
    } else if (v.is_array()) {
        for (size_t i = 0; i < v.size(); i++)
            if (v[i].is_structured() || v[i].is_number_integer())
                check_ints(v[i], path + "/" + std::to_string(i), depth + 1);
    } else if (v.is_number_integer()) {
        /* Sizes tinygltf keeps in size_t: /buffers/i/byteLength,
         * /bufferViews/i/byteOffset|byteLength, /accessors/i/byteOffset|count. */
        bool wide = false;
        if (depth == 3) {
            size_t a = path.find('/', 1), b = path.find('/', a + 1);
            std::string top = path.substr(1, a - 1), key = path.substr(b + 1);
            wide = (top == "buffers" && key == "byteLength") ||
                   (top == "bufferViews" && (key == "byteOffset" || key == "byteLength")) ||
                   (top == "accessors" && (key == "byteOffset" || key == "count"));
        }
        if (v.is_number_unsigned()) {
            uint64_t u = v.get<uint64_t>();
            if (!wide && u > (uint64_t)INT32_MAX)
                error(ILLUM_PARSE_ERROR, "%s = %llu is out of range", path.c_str(),
                      (unsigned long long)u);
        } else {
            int64_t s = v.get<int64_t>();
            if (s < INT32_MIN || (wide && s < 0))
                error(ILLUM_PARSE_ERROR, "%s = %lld is out of range", path.c_str(), (long long)s);
        }
    }
}

void loader::precheck_json(const char *text, size_t len) {
    /* Nesting depth, outside strings, before anything recursive sees it. */
    int depth = 0;
    bool in_str = false, esc = false;
    for (size_t i = 0; i < len; i++) {
        char c = text[i];
        if (in_str) {
            if (esc) esc = false;
            else if (c == '\\') esc = true;
            else if (c == '"') in_str = false;
        } else if (c == '"') {
            in_str = true;
        } else if (c == '[' || c == '{') {
            if (++depth > MAX_JSON_DEPTH)
                error(ILLUM_PARSE_ERROR, "JSON nested deeper than %d levels (byte %zu)",
                      MAX_JSON_DEPTH, i);
        } else if (c == ']' || c == '}') {
            depth--;
        }
    }
    json doc;
    try {
        doc = json::parse(text, text + len);
    } catch (const json::parse_error &e) {
        error(ILLUM_PARSE_ERROR, "broken JSON: %s", e.what());
    }
    if (!doc.is_object()) error(ILLUM_PARSE_ERROR, "the JSON root is not an object");
    check_ints(doc, "", 0);

    /* tinygltf hands each image's bufferView bytes to the image loader
     * without checking them against the buffer. */
    auto images = doc.find("images");
    if (images != doc.end() && images->is_array()) {
        const json *views = doc.contains("bufferViews") ? &doc["bufferViews"] : nullptr;
        const json *bufs = doc.contains("buffers") ? &doc["buffers"] : nullptr;
        for (size_t i = 0; i < images->size(); i++) {
            const json &img = (*images)[i];
            if (!img.is_object() || !img.contains("bufferView")) continue;
            int64_t bv = img["bufferView"].get<int64_t>();
            if (!views || !views->is_array() || bv < 0 || (size_t)bv >= views->size() ||
                !(*views)[(size_t)bv].is_object())
                error(ILLUM_PARSE_ERROR, "image %zu: bufferView %lld does not exist", i,
                      (long long)bv);
            const json &view = (*views)[(size_t)bv];
            int64_t b = view.value("buffer", (int64_t)-1);
            if (!bufs || !bufs->is_array() || b < 0 || (size_t)b >= bufs->size() ||
                !(*bufs)[(size_t)b].is_object())
                error(ILLUM_PARSE_ERROR, "bufferView %lld: buffer %lld does not exist",
                      (long long)bv, (long long)b);
            const json &buf = (*bufs)[(size_t)b];
            auto num = [](const json &o, const char *k) -> uint64_t {
                auto it = o.find(k);
                return it != o.end() && it->is_number_unsigned() ? it->get<uint64_t>() : 0;
            };
            uint64_t off = num(view, "byteOffset"), bytes = num(view, "byteLength");
            uint64_t have = num(buf, "byteLength");
            if (off > have || bytes > have - off)
                error(ILLUM_PARSE_ERROR,
                      "bufferView %lld (bytes %llu + %llu) runs past buffer %lld (%llu bytes)",
                      (long long)bv, (unsigned long long)off, (unsigned long long)bytes,
                      (long long)b, (unsigned long long)have);
        }
    }
}

void loader::parse(const unsigned char *data, size_t size, bool glb, const char *base_dir) {
    size_t json_off = 0, json_len = size, glb_len = size;
    if (glb) check_glb(data, size, &json_off, &json_len, &glb_len);
    if (json_len > MAX_FILE_BYTES) error(ILLUM_TOO_LARGE, "%zu bytes is too large", json_len);
    precheck_json(reinterpret_cast<const char *>(data) + json_off, json_len);

    fs_context fs;
    if (base_dir) {
        fs.allowed = true;
        fs.base = *base_dir ? base_dir : ".";
    }
    files_allowed_ = fs.allowed;
    base_ = fs.base;
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(image_keep, &encoded_);
    gltf.SetFsCallbacks(tinygltf::FsCallbacks{fs_exists, fs_expand, fs_read, fs_write, &fs});
    std::string err, warn_text;
    bool ok = glb ? gltf.LoadBinaryFromMemory(&model_, &err, &warn_text, data,
                                              (unsigned)glb_len, fs.base)
                  : gltf.LoadASCIIFromString(&model_, &err, &warn_text,
                                             reinterpret_cast<const char *>(data),
                                             (unsigned)size, fs.base);
    auto lines = [](const std::string &s) {
        std::vector<std::string> out;
        size_t a = 0;
        while (a < s.size()) {
            size_t b = s.find('\n', a);
            if (b == std::string::npos) b = s.size();
            if (b > a) out.push_back(s.substr(a, b - a));
            a = b + 1;
        }
        return out;
    };
    /* tinygltf's own remarks (an optional property missing, …) are no
     * problem of the scene: infos. */
    for (const auto &l : lines(warn_text)) info("%s", l.c_str());
    if (!ok) {
        std::string msg;
        for (const auto &l : lines(err)) msg += (msg.empty() ? "" : "; ") + l;
        if (fs.io_failed && !base_dir)
            msg += " (external buffers are not allowed when loading from memory)";
        error(fs.io_failed ? ILLUM_IO_ERROR : ILLUM_PARSE_ERROR, "%s",
              msg.empty() ? "tinygltf failed" : msg.c_str());
    }
    for (const auto &l : lines(err)) info("%s", l.c_str());
}

/* bytes [offset, offset + (count − 1)·stride + elem) of bufferView view. */
void loader::check_view(int view, uint64_t offset, uint64_t elem, uint64_t stride, uint64_t count,
                        const char *what, int a) {
    if (view < 0 || (size_t)view >= model_.bufferViews.size())
        error(ILLUM_PARSE_ERROR, "accessor %d: %s bufferView %d does not exist", a, what, view);
    const tinygltf::BufferView &bv = model_.bufferViews[(size_t)view];
    uint64_t len = bv.byteLength;
    if (count == 0) return;
    if (offset > len || elem > len - offset ||
        (count - 1) > (len - offset - elem) / (stride ? stride : 1))
        error(ILLUM_PARSE_ERROR,
              "accessor %d: %s of %llu elements (%llu bytes each, stride %llu, offset %llu) "
              "runs past bufferView %d (%llu bytes)",
              a, what, (unsigned long long)count, (unsigned long long)elem,
              (unsigned long long)stride, (unsigned long long)offset, view,
              (unsigned long long)len);
}

void loader::check_accessor(int a) {
    const tinygltf::Accessor &acc = model_.accessors[(size_t)a];
    int cs = component_size(acc.componentType), nc = component_count(acc.type);
    if (!cs) error(ILLUM_PARSE_ERROR, "accessor %d: componentType %d is not glTF", a, acc.componentType);
    if (acc.count == 0) error(ILLUM_PARSE_ERROR, "accessor %d: count is 0", a);
    if ((uint64_t)acc.count > UINT32_MAX)
        error(ILLUM_TOO_LARGE, "accessor %d: count %zu exceeds 2^32 - 1", a, acc.count);
    uint64_t elem = (uint64_t)cs * (uint64_t)nc;
    if (acc.bufferView >= 0) {
        const tinygltf::BufferView *bv = (size_t)acc.bufferView < model_.bufferViews.size()
                                             ? &model_.bufferViews[(size_t)acc.bufferView]
                                             : nullptr;
        uint64_t stride = bv && bv->byteStride ? bv->byteStride : elem;
        if (stride < elem)
            error(ILLUM_PARSE_ERROR, "accessor %d: byteStride %llu is less than its %llu-byte elements",
                  a, (unsigned long long)stride, (unsigned long long)elem);
        check_view(acc.bufferView, acc.byteOffset, elem, stride, acc.count, "data", a);
    } else if ((uint64_t)acc.count > MAX_UNBACKED_COUNT) {
        error(ILLUM_TOO_LARGE, "accessor %d: %zu elements without a bufferView (at most %llu)", a,
              acc.count, (unsigned long long)MAX_UNBACKED_COUNT);
    } else if (acc.bufferView < -1) {
        error(ILLUM_PARSE_ERROR, "accessor %d: bufferView %d does not exist", a, acc.bufferView);
    }
    if (acc.sparse.isSparse) {
        const auto &sp = acc.sparse;
        if (sp.count < 1 || (size_t)sp.count > acc.count)
            error(ILLUM_PARSE_ERROR, "accessor %d: sparse count %d not in 1 … %zu", a, sp.count,
                  acc.count);
        int is = sp.indices.componentType;
        if (is != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            is != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            is != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            error(ILLUM_PARSE_ERROR, "accessor %d: sparse indices of componentType %d", a, is);
        if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
            error(ILLUM_PARSE_ERROR, "accessor %d: negative sparse byteOffset", a);
        uint64_t isz = (uint64_t)component_size(is);
        check_view(sp.indices.bufferView, (uint64_t)sp.indices.byteOffset, isz, isz,
                   (uint64_t)sp.count, "sparse indices", a);
        check_view(sp.values.bufferView, (uint64_t)sp.values.byteOffset, elem, elem,
                   (uint64_t)sp.count, "sparse values", a);
    }
}

void loader::check_model() {
    /* Version and required extensions first: they decide what the rest means. */
    const std::string &ver = model_.asset.version;
    if (ver.compare(0, 2, "2.") != 0)
        error(ILLUM_UNSUPPORTED, "asset.version \"%s\": only glTF 2.x is read", ver.c_str());
    if (!model_.asset.minVersion.empty() && model_.asset.minVersion != "2.0")
        error(ILLUM_UNSUPPORTED, "asset.minVersion \"%s\" is newer than glTF 2.0",
              model_.asset.minVersion.c_str());
    for (const std::string &e : model_.extensionsRequired)
        if (std::find_if(std::begin(SUPPORTED_REQUIRED), std::end(SUPPORTED_REQUIRED),
                         [&](const char *s) { return e == s; }) == std::end(SUPPORTED_REQUIRED))
            error(ILLUM_UNSUPPORTED, "requires extension %s, which illum does not support",
                  e.c_str());

    for (size_t i = 0; i < model_.bufferViews.size(); i++) {
        const tinygltf::BufferView &bv = model_.bufferViews[i];
        if (bv.buffer < 0 || (size_t)bv.buffer >= model_.buffers.size())
            error(ILLUM_PARSE_ERROR, "bufferView %zu: buffer %d does not exist", i, bv.buffer);
        uint64_t have = model_.buffers[(size_t)bv.buffer].data.size();
        if (bv.byteOffset > have || bv.byteLength > have - bv.byteOffset)
            error(ILLUM_PARSE_ERROR,
                  "bufferView %zu (bytes %zu + %zu) runs past buffer %d (%llu bytes)", i,
                  bv.byteOffset, bv.byteLength, bv.buffer, (unsigned long long)have);
    }
    for (size_t i = 0; i < model_.accessors.size(); i++) check_accessor((int)i);

    for (size_t m = 0; m < model_.meshes.size(); m++)
        for (size_t p = 0; p < model_.meshes[m].primitives.size(); p++) {
            const tinygltf::Primitive &pr = model_.meshes[m].primitives[p];
            auto bad = [&](int a) { return a < 0 || (size_t)a >= model_.accessors.size(); };
            for (const auto &kv : pr.attributes)
                if (bad(kv.second))
                    error(ILLUM_PARSE_ERROR, "mesh %zu primitive %zu: %s accessor %d does not exist",
                          m, p, kv.first.c_str(), kv.second);
            if (pr.indices != -1 && bad(pr.indices))
                error(ILLUM_PARSE_ERROR, "mesh %zu primitive %zu: indices accessor %d does not exist",
                      m, p, pr.indices);
            if (pr.material != -1 && (pr.material < 0 || (size_t)pr.material >= model_.materials.size()))
                error(ILLUM_PARSE_ERROR, "mesh %zu primitive %zu: material %d does not exist", m, p,
                      pr.material);
            if (pr.mode < 0 || pr.mode > 6)
                error(ILLUM_PARSE_ERROR, "mesh %zu primitive %zu: mode %d is not glTF", m, p, pr.mode);
            for (const auto &t : pr.targets)
                for (const auto &kv : t)
                    if (bad(kv.second))
                        error(ILLUM_PARSE_ERROR,
                              "mesh %zu primitive %zu: morph target accessor %d does not exist", m,
                              p, kv.second);
        }
    check_nodes();
}

void loader::check_nodes() {
    size_t n = model_.nodes.size();
    parent_.assign(n, -1);
    for (size_t i = 0; i < n; i++) {
        const tinygltf::Node &nd = model_.nodes[i];
        if (nd.mesh < -1 || (nd.mesh >= 0 && (size_t)nd.mesh >= model_.meshes.size()))
            error(ILLUM_PARSE_ERROR, "node %zu: mesh %d does not exist", i, nd.mesh);
        if (nd.camera < -1 || (nd.camera >= 0 && (size_t)nd.camera >= model_.cameras.size()))
            error(ILLUM_PARSE_ERROR, "node %zu: camera %d does not exist", i, nd.camera);
        if (nd.skin < -1 || (nd.skin >= 0 && (size_t)nd.skin >= model_.skins.size()))
            error(ILLUM_PARSE_ERROR, "node %zu: skin %d does not exist", i, nd.skin);
        if (!nd.matrix.empty() && nd.matrix.size() != 16)
            error(ILLUM_PARSE_ERROR, "node %zu: matrix has %zu numbers, not 16", i, nd.matrix.size());
        if (!nd.translation.empty() && nd.translation.size() != 3)
            error(ILLUM_PARSE_ERROR, "node %zu: translation has %zu numbers, not 3", i,
                  nd.translation.size());
        if (!nd.scale.empty() && nd.scale.size() != 3)
            error(ILLUM_PARSE_ERROR, "node %zu: scale has %zu numbers, not 3", i, nd.scale.size());
        if (!nd.rotation.empty() && nd.rotation.size() != 4)
            error(ILLUM_PARSE_ERROR, "node %zu: rotation has %zu numbers, not 4", i,
                  nd.rotation.size());
        for (int c : nd.children) {
            if (c < 0 || (size_t)c >= n)
                error(ILLUM_PARSE_ERROR, "node %zu: child %d does not exist", i, c);
            if ((size_t)c == i) error(ILLUM_PARSE_ERROR, "node %zu is its own child (a cycle)", i);
            if (parent_[(size_t)c] != -1)
                error(ILLUM_PARSE_ERROR, "node %d has two parents (nodes %d and %zu)", c,
                      parent_[(size_t)c], i);
            parent_[(size_t)c] = (int)i;
        }
        auto ext = nd.extensions.find("KHR_lights_punctual");
        if (ext != nd.extensions.end()) {
            const tinygltf::Value &l = member(ext->second, "light");
            double li = l.IsNumber() ? l.GetNumberAsDouble() : -1.0;
            if (!(li >= 0.0 && li < (double)model_.lights.size() && li == std::floor(li)))
                error(ILLUM_PARSE_ERROR, "node %zu: KHR_lights_punctual light %s does not exist", i,
                      l.IsNumber() ? std::to_string(li).c_str() : "(missing)");
        }
    }
    /* One parent each: a cycle is a parent chain that comes back. */
    std::vector<uint8_t> state(n, 0); /* 0 new, 1 on the current chain, 2 done */
    for (size_t i = 0; i < n; i++) {
        int j = (int)i;
        while (j != -1 && state[(size_t)j] == 0) {
            state[(size_t)j] = 1;
            j = parent_[(size_t)j];
        }
        if (j != -1 && state[(size_t)j] == 1)
            error(ILLUM_PARSE_ERROR, "the node graph has a cycle through node %d", j);
        for (j = (int)i; j != -1 && state[(size_t)j] == 1; j = parent_[(size_t)j]) state[(size_t)j] = 2;
    }
}

void loader::take(uint64_t bytes) {
    budget_ += bytes;
    if (budget_ > MAX_SCENE_BYTES)
        error(ILLUM_TOO_LARGE, "the scene needs more than %llu GiB of geometry",
              (unsigned long long)(MAX_SCENE_BYTES >> 30));
}

/* An accessor of want_comps float components per element (float, or
 * normalised / plain integers as KHR_mesh_quantization allows), sparse
 * substitution applied. */
void loader::read_floats(int a, int want_comps, const char *what, std::vector<float> *out) {
    const tinygltf::Accessor &acc = model_.accessors[(size_t)a];
    int nc = component_count(acc.type), ct = acc.componentType;
    if (nc != want_comps || acc.type >= TINYGLTF_TYPE_MAT2)
        error(ILLUM_PARSE_ERROR, "accessor %d: %s must be VEC%d", a, what, want_comps);
    if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || ct == TINYGLTF_COMPONENT_TYPE_INT)
        error(ILLUM_PARSE_ERROR, "accessor %d: %s of componentType %d", a, what, ct);
    int cs = component_size(ct);
    size_t elem = (size_t)cs * (size_t)nc, count = acc.count;
    take((uint64_t)count * (uint64_t)nc * sizeof(float));
    out->assign(count * (size_t)nc, 0.0f);
    if (acc.bufferView >= 0) {
        const tinygltf::BufferView &bv = model_.bufferViews[(size_t)acc.bufferView];
        const unsigned char *base =
            model_.buffers[(size_t)bv.buffer].data.data() + bv.byteOffset + acc.byteOffset;
        size_t stride = bv.byteStride ? bv.byteStride : elem;
        if (HOST_LITTLE_ENDIAN && ct == TINYGLTF_COMPONENT_TYPE_FLOAT && stride == elem)
            std::memcpy(out->data(), base, count * elem); /* the common case, as stored */
        else
            for (size_t i = 0; i < count; i++)
                for (int c = 0; c < nc; c++)
                    (*out)[i * (size_t)nc + (size_t)c] =
                        read_component(base + i * stride + (size_t)(c * cs), ct, acc.normalized);
    }
    if (acc.sparse.isSparse) {
        const auto &sp = acc.sparse;
        const tinygltf::BufferView &iv = model_.bufferViews[(size_t)sp.indices.bufferView];
        const tinygltf::BufferView &vv = model_.bufferViews[(size_t)sp.values.bufferView];
        const unsigned char *ip = model_.buffers[(size_t)iv.buffer].data.data() + iv.byteOffset +
                                  (size_t)sp.indices.byteOffset;
        const unsigned char *vp = model_.buffers[(size_t)vv.buffer].data.data() + vv.byteOffset +
                                  (size_t)sp.values.byteOffset;
        size_t isz = (size_t)component_size(sp.indices.componentType);
        for (size_t k = 0; k < (size_t)sp.count; k++) {
            uint32_t t = read_index(ip + k * isz, sp.indices.componentType);
            if (t >= count)
                error(ILLUM_PARSE_ERROR, "accessor %d: sparse index %u beyond its %zu elements", a,
                      t, count);
            for (int c = 0; c < nc; c++)
                (*out)[t * (size_t)nc + (size_t)c] =
                    read_component(vp + k * elem + (size_t)(c * cs), ct, acc.normalized);
        }
    }
}

/* COLOR_0 (SHADING.md §9): VEC3 or VEC4 (alpha dropped), float or
 * normalised u8 / u16, as RGB. */
void loader::read_colors(int a, std::vector<float> *out) {
    const tinygltf::Accessor &acc = model_.accessors[(size_t)a];
    int ct = acc.componentType, nc = component_count(acc.type);
    bool ok_type = acc.type == TINYGLTF_TYPE_VEC3 || acc.type == TINYGLTF_TYPE_VEC4;
    bool ok_comp = ct == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                   ((ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                     ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) && acc.normalized);
    if (!ok_type || !ok_comp)
        error(ILLUM_PARSE_ERROR, "accessor %d: COLOR_0 must be VEC3 or VEC4 of float or normalised "
                                 "u8 / u16", a);
    std::vector<float> all;
    read_floats(a, nc, "COLOR_0", &all);
    size_t n = acc.count;
    out->resize(3 * n);
    for (size_t i = 0; i < n; i++)
        for (size_t c = 0; c < 3; c++) (*out)[3 * i + c] = all[(size_t)nc * i + c];
}

void loader::read_indices(int a, uint32_t vertex_count, std::vector<uint32_t> *out) {
    const tinygltf::Accessor &acc = model_.accessors[(size_t)a];
    int ct = acc.componentType;
    if (acc.type != TINYGLTF_TYPE_SCALAR ||
        (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
         ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
        error(ILLUM_PARSE_ERROR, "accessor %d: indices must be SCALAR u8, u16 or u32", a);
    if (acc.sparse.isSparse) error(ILLUM_UNSUPPORTED, "accessor %d: sparse indices", a);
    size_t cs = (size_t)component_size(ct), count = acc.count;
    const tinygltf::BufferView &bv = model_.bufferViews[(size_t)acc.bufferView];
    const unsigned char *base =
        model_.buffers[(size_t)bv.buffer].data.data() + bv.byteOffset + acc.byteOffset;
    size_t stride = bv.byteStride ? bv.byteStride : cs;
    take((uint64_t)count * sizeof(uint32_t));
    out->resize(count);
    if (HOST_LITTLE_ENDIAN && cs == 4 && stride == 4)
        std::memcpy(out->data(), base, count * 4); /* checked below */
    else
        for (size_t i = 0; i < count; i++) (*out)[i] = read_index(base + i * stride, ct);
    for (size_t i = 0; i < count; i++)
        if ((*out)[i] >= vertex_count)
            error(ILLUM_PARSE_ERROR, "accessor %d: index %u (element %zu) beyond %u vertices", a,
                  (*out)[i], i, vertex_count);
}

/* Drops the vertices no triangle uses, keeping the others in their order
 * (primitives that share one big vertex accessor — a strip per row, say —
 * would otherwise each copy all of it). Only when that saves half of them
 * or more: a mesh with a few stray vertices (the seam of a UV sphere) stays
 * exactly as written, so the writer's files round-trip bit for bit. */
void loader::compact(decoded *d) {
    size_t nv = d->pos.size() / 3;
    std::vector<uint32_t> map(nv, UINT32_MAX);
    for (uint32_t i : d->idx) map[i] = 0;
    uint32_t used = 0;
    for (uint32_t &m : map)
        if (m == 0) m = used++;
    if (used > nv / 2) return;
    for (size_t v = 0; v < nv; v++) {
        if (map[v] == UINT32_MAX) continue;
        for (int c = 0; c < 3; c++) {
            d->pos[3 * map[v] + (size_t)c] = d->pos[3 * v + (size_t)c];
            if (!d->nrm.empty()) d->nrm[3 * map[v] + (size_t)c] = d->nrm[3 * v + (size_t)c];
            if (!d->col.empty()) d->col[3 * map[v] + (size_t)c] = d->col[3 * v + (size_t)c];
        }
        for (int k = 0; k < 2; k++)
            for (size_t c = 0; c < 2 && !d->uv[k].empty(); c++)
                d->uv[k][2 * map[v] + c] = d->uv[k][2 * v + c];
        for (size_t c = 0; c < 4 && !d->tan.empty(); c++) d->tan[4 * map[v] + c] = d->tan[4 * v + c];
    }
    d->pos.resize(3 * (size_t)used);
    d->pos.shrink_to_fit();
    for (std::vector<float> *v : {&d->nrm, &d->col})
        if (!v->empty()) {
            v->resize(3 * (size_t)used);
            v->shrink_to_fit();
        }
    for (std::vector<float> *v : {&d->uv[0], &d->uv[1]})
        if (!v->empty()) v->resize(2 * (size_t)used);
    if (!d->tan.empty()) d->tan.resize(4 * (size_t)used);
    for (uint32_t &i : d->idx) i = map[i];
}

/* POSITION, NORMAL and indices of one triangle primitive, as a triangle
 * list (strips and fans unrolled, glTF §3.7.2.1); NULL when skipped. */
const decoded *loader::decode(int mesh, int prim) {
    auto key = std::make_pair(mesh, prim);
    auto hit = cache_.find(key);
    if (hit != cache_.end()) return hit->second.get();
    const tinygltf::Primitive &pr = model_.meshes[(size_t)mesh].primitives[(size_t)prim];
    std::unique_ptr<decoded> d;
    if (pr.mode < TINYGLTF_MODE_TRIANGLES) {
        skipped_lines_++;
    } else if (!pr.attributes.count("POSITION")) {
        skipped_nopos_++;
    } else {
        d.reset(new decoded);
        int pa = pr.attributes.at("POSITION");
        read_floats(pa, 3, "POSITION", &d->pos);
        uint32_t nv = (uint32_t)(d->pos.size() / 3);
        auto na = pr.attributes.find("NORMAL");
        if (na != pr.attributes.end()) {
            if (model_.accessors[(size_t)na->second].count != nv)
                error(ILLUM_PARSE_ERROR, "mesh %d primitive %d: %zu normals for %u positions", mesh,
                      prim, model_.accessors[(size_t)na->second].count, nv);
            read_floats(na->second, 3, "NORMAL", &d->nrm);
        }
        auto ca = pr.attributes.find("COLOR_0");
        if (ca != pr.attributes.end()) {
            if (model_.accessors[(size_t)ca->second].count != nv)
                error(ILLUM_PARSE_ERROR, "mesh %d primitive %d: %zu colours for %u positions", mesh,
                      prim, model_.accessors[(size_t)ca->second].count, nv);
            read_colors(ca->second, &d->col);
        }
        const char *sets[2] = {"TEXCOORD_0", "TEXCOORD_1"};
        for (int k = 0; k < 2; k++) {
            auto ta = pr.attributes.find(sets[k]);
            if (ta == pr.attributes.end()) continue;
            if (model_.accessors[(size_t)ta->second].count != nv)
                error(ILLUM_PARSE_ERROR, "mesh %d primitive %d: %zu %s for %u positions", mesh, prim,
                      model_.accessors[(size_t)ta->second].count, sets[k], nv);
            read_floats(ta->second, 2, sets[k], &d->uv[k]);
        }
        auto tg = pr.attributes.find("TANGENT");
        if (tg != pr.attributes.end()) {
            if (model_.accessors[(size_t)tg->second].count != nv)
                error(ILLUM_PARSE_ERROR, "mesh %d primitive %d: %zu tangents for %u positions", mesh,
                      prim, model_.accessors[(size_t)tg->second].count, nv);
            read_floats(tg->second, 4, "TANGENT", &d->tan);
        }
        if (!pr.targets.empty()) warn_once(W_MORPH, "morph targets ignored (base shape drawn)");

        std::vector<uint32_t> seq;
        if (pr.indices >= 0) read_indices(pr.indices, nv, &seq);
        else {
            take((uint64_t)nv * sizeof(uint32_t));
            seq.resize(nv);
            for (uint32_t i = 0; i < nv; i++) seq[i] = i;
        }
        size_t k = seq.size();
        if (pr.mode == TINYGLTF_MODE_TRIANGLES) {
            if (k % 3) warn_once(W_TRAILING, "a triangle list whose index count is no multiple of 3 "
                                             "(the trailing indices are ignored)");
            seq.resize(k - k % 3);
            d->idx.swap(seq);
        } else {
            size_t tris = k >= 3 ? k - 2 : 0;
            take((uint64_t)tris * 3 * sizeof(uint32_t));
            d->idx.resize(tris * 3);
            for (size_t i = 0; i < tris; i++) {
                uint32_t *t = &d->idx[3 * i];
                if (pr.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                    t[0] = seq[i];
                    t[1] = seq[i + 1 + i % 2];
                    t[2] = seq[i + 2 - i % 2];
                } else { /* fan */
                    t[0] = seq[i + 1];
                    t[1] = seq[i + 2];
                    t[2] = seq[0];
                }
            }
        }
        compact(d.get());
        for (float v : d->pos)
            if (!std::isfinite(v)) {
                warn_once(W_NONFINITE, "non-finite vertex positions (their triangles are not drawn)");
                break;
            }
    }
    const decoded *r = d.get();
    cache_[key] = std::move(d);
    return r;
}

/* SHADING.md §4 for every material of the file, in file order. */
/* The encoded bytes of an image: its bufferView or data: URI (as
 * tinygltf handed them over), or its file. */
bool loader::image_bytes(int image, std::vector<unsigned char> *bytes, std::string *why) {
    const tinygltf::Image &im = model_.images[(size_t)image];
    auto kept = encoded_.find(image);
    if (kept != encoded_.end()) {
        bytes->swap(kept->second);
        return true;
    }
    if (im.uri.empty() || tinygltf::IsDataURI(im.uri)) {
        *why = "no image data";
        return false;
    }
    if (!files_allowed_) {
        *why = "an external file, and no folder to look in";
        return false;
    }
    std::string path; /* the URI's %XX escapes decoded */
    for (size_t k = 0; k < im.uri.size(); k++) {
        unsigned v;
        if (im.uri[k] == '%' && k + 2 < im.uri.size() && std::sscanf(im.uri.c_str() + k + 1, "%2x", &v) == 1) {
            path += (char)v;
            k += 2;
        } else {
            path += im.uri[k];
        }
    }
    if (path.find("..") != std::string::npos || path[0] == '/') {
        *why = "a path outside the glTF's folder";
        return false;
    }
    std::string prefix = base_;
    if (!prefix.empty() && prefix.back() != '/') prefix += '/';
    if (!read_whole(bytes, why, prefix + path)) {
        *why = "'" + path + "': " + *why;
        return false;
    }
    return true;
}

/* The RGBA8 pixels of an image, decoded once (empty: it failed, warned). */
const std::vector<unsigned char> &loader::decode_image(int image) {
    auto hit = images_.find(image);
    if (hit != images_.end()) return hit->second;
    std::vector<unsigned char> &px = images_[image];
    std::vector<unsigned char> bytes;
    std::string why;
    int w = 0, h = 0, comp = 0;
    if (image_bytes(image, &bytes, &why)) {
        if (bytes.size() > (size_t)INT32_MAX) {
            why = "larger than 2 GiB";
        } else if (!stbi_info_from_memory(bytes.data(), (int)bytes.size(), &w, &h, &comp)) {
            why = std::string("not PNG or JPEG that stb_image reads (") + stbi_failure_reason() + ")";
        } else if (w < 1 || h < 1 || w > 16384 || h > 16384) {
            why = std::to_string(w) + " x " + std::to_string(h) + " pixels (1 … 16384 each)";
        } else {
            take(4 * (uint64_t)w * (uint64_t)h);
            unsigned char *p = stbi_load_from_memory(bytes.data(), (int)bytes.size(), &w, &h, &comp, 4);
            if (p) {
                px.assign(p, p + 4 * (size_t)w * (size_t)h);
                stbi_image_free(p);
                image_size_[image] = {w, h};
                return px;
            }
            why = std::string("does not decode (") + stbi_failure_reason() + ")";
        }
    }
    warn("image %d: %s; its textures are dropped", image, why.c_str());
    return px;
}

static illum_wrap wrap_of(int gl) {
    return gl == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? ILLUM_WRAP_CLAMP
           : gl == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? ILLUM_WRAP_MIRRORED_REPEAT
                                                         : ILLUM_WRAP_REPEAT;
}

static illum_filter filter_of(int gl, bool mag) {
    switch (gl) {
    case TINYGLTF_TEXTURE_FILTER_NEAREST: return ILLUM_FILTER_NEAREST;
    case TINYGLTF_TEXTURE_FILTER_LINEAR: return ILLUM_FILTER_LINEAR;
    case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
        return mag ? ILLUM_FILTER_DEFAULT : ILLUM_FILTER_NEAREST_MIPMAP_NEAREST;
    case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
        return mag ? ILLUM_FILTER_DEFAULT : ILLUM_FILTER_LINEAR_MIPMAP_NEAREST;
    case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
        return mag ? ILLUM_FILTER_DEFAULT : ILLUM_FILTER_NEAREST_MIPMAP_LINEAR;
    default: return ILLUM_FILTER_DEFAULT; /* unset or unknown: linear, trilinear */
    }
}

/* 1 + the illum texture of glTF texture tex decoded as sRGB or linear, or
 * 0 when it is dropped (warned). */
uint32_t loader::texture(int tex, bool srgb) {
    auto key = std::make_pair(tex, srgb);
    auto hit = textures_.find(key);
    if (hit != textures_.end()) return hit->second;
    uint32_t &slot = textures_[key];
    slot = 0;
    if (tex < 0 || (size_t)tex >= model_.textures.size()) {
        warn("texture %d does not exist (dropped)", tex);
        return 0;
    }
    const tinygltf::Texture &t = model_.textures[(size_t)tex];
    if (t.source < 0 || (size_t)t.source >= model_.images.size()) {
        warn("texture %d: no image illum can read (dropped)", tex);
        return 0;
    }
    const std::vector<unsigned char> &px = decode_image(t.source);
    if (px.empty()) return 0;
    illum_texture it = {};
    it.width = image_size_[t.source].first;
    it.height = image_size_[t.source].second;
    it.rgba = px.data();
    it.srgb = srgb;
    if (t.sampler >= 0 && (size_t)t.sampler < model_.samplers.size()) {
        const tinygltf::Sampler &s = model_.samplers[(size_t)t.sampler];
        it.sampler.wrap_s = wrap_of(s.wrapS);
        it.sampler.wrap_t = wrap_of(s.wrapT);
        it.sampler.mag_filter = filter_of(s.magFilter, true);
        it.sampler.min_filter = filter_of(s.minFilter, false);
    }
    uint32_t idx;
    illum_result res = illum_scene_add_texture(scene_, &it, &idx);
    if (res != ILLUM_OK) error(res, "texture %d: %s", tex, illum_result_str(res));
    slot = idx + 1;
    return slot;
}

/* A material's textureInfo as an illum_texture_ref (texture 0: none or
 * dropped), with KHR_texture_transform. */
illum_texture_ref loader::texture_ref(const tinygltf::TextureInfo &info, bool srgb, size_t material,
                                      const char *what) {
    illum_texture_ref r = {};
    if (info.index < 0 || opt_.no_textures) return r;
    int set = info.texCoord;
    auto tt = info.extensions.find("KHR_texture_transform");
    if (tt != info.extensions.end()) {
        const tinygltf::Value &x = tt->second;
        double off[2] = {0, 0}, sc[2] = {1, 1}, rot = 0;
        auto pair = [&](const char *key, double out[2]) {
            const tinygltf::Value &v = member(x, key);
            if (v.IsArray() && v.ArrayLen() == 2 && v.Get(0).IsNumber() && v.Get(1).IsNumber())
                out[0] = v.Get(0).GetNumberAsDouble(), out[1] = v.Get(1).GetNumberAsDouble();
        };
        pair("offset", off);
        pair("scale", sc);
        if (member(x, "rotation").IsNumber()) rot = member(x, "rotation").GetNumberAsDouble();
        if (member(x, "texCoord").IsNumber()) set = (int)member(x, "texCoord").GetNumberAsDouble();
        /* T · R · S of the extension: u' = cos·sx u + sin·sy v + ox, v' = −sin·sx u + cos·sy v + oy */
        const double c = detmath_cos(rot), s = detmath_sin(rot);
        const double m[6] = {c * sc[0], -s * sc[0], s * sc[1], c * sc[1], off[0], off[1]};
        for (int k = 0; k < 6; k++) r.transform[k] = (float)m[k];
    }
    if (set < 0 || set > 1) {
        warn("material %zu: %s uses TEXCOORD_%d (illum reads 0 and 1; dropped)", material, what, set);
        return illum_texture_ref{};
    }
    r.texture = texture(info.index, srgb);
    r.texcoord = (uint32_t)set;
    r.scale = 1.0f;
    if (!r.texture) return illum_texture_ref{};
    return r;
}

void loader::add_materials() {
    for (size_t i = 0; i < model_.materials.size(); i++) {
        const tinygltf::Material &gm = model_.materials[i];
        const auto &pbr = gm.pbrMetallicRoughness;
        double base[3] = {1.0, 1.0, 1.0};
        if (pbr.baseColorFactor.size() >= 3)
            for (int c = 0; c < 3; c++) base[c] = pbr.baseColorFactor[(size_t)c];
        double m = pbr.metallicFactor, r = std::fmax(pbr.roughnessFactor, 0.01);
        double kd[3], ks[3], ka[3];
        for (int c = 0; c < 3; c++) {
            kd[c] = base[c] * (1.0 - m);
            ks[c] = 0.04 * (1.0 - m) + base[c] * m;
        }
        double n = std::fmin(std::fmax(2.0 / (r * r * r * r) - 2.0, 1.0), 16384.0);
        bool have_ka = false;
        unsigned fixed = 0;
        const tinygltf::Value &ill = member(gm.extras, "illum");
        if (ill.IsObject()) {
            auto rgb = [&](const char *key, double out[3]) {
                if (!ill.Has(key)) return false;
                const tinygltf::Value &v = ill.Get(key);
                bool ok = v.IsArray() && v.ArrayLen() == 3;
                for (int c = 0; ok && c < 3; c++) ok = v.Get(c).IsNumber();
                if (!ok) {
                    warn("material %zu: extras.illum.%s is not 3 numbers (ignored)", i, key);
                    return false;
                }
                for (int c = 0; c < 3; c++) out[c] = v.Get(c).GetNumberAsDouble();
                return true;
            };
            fixed |= rgb("kd", kd) ? (unsigned)ILLUM_FIXED_KD : 0u;
            fixed |= rgb("ks", ks) ? (unsigned)ILLUM_FIXED_KS : 0u;
            have_ka = rgb("ka", ka);
            fixed |= have_ka ? (unsigned)ILLUM_FIXED_KA : 0u;
            if (ill.Has("shininess")) {
                if (ill.Get("shininess").IsNumber()) {
                    n = ill.Get("shininess").GetNumberAsDouble();
                    fixed |= ILLUM_FIXED_SHININESS;
                } else {
                    warn("material %zu: extras.illum.shininess is not a number (ignored)", i);
                }
            }
        }
        if (!have_ka)
            for (int c = 0; c < 3; c++) ka[c] = kd[c];
        illum_material im = {};
        for (int c = 0; c < 3; c++) {
            im.ka[c] = (float)ka[c];
            im.kd[c] = (float)kd[c];
            im.ks[c] = (float)ks[c];
        }
        im.shininess = (float)n;
        im.double_sided = gm.doubleSided;
        /* SHADING.md §10: the inputs of §4 per pixel, and the five textures */
        for (int c = 0; c < 3; c++) im.base_color[c] = (float)base[c];
        im.metallic = (float)pbr.metallicFactor;
        im.roughness = (float)pbr.roughnessFactor;
        im.fixed = fixed;
        im.base_color_texture = texture_ref(pbr.baseColorTexture, true, i, "baseColorTexture");
        im.metallic_roughness_texture =
            texture_ref(pbr.metallicRoughnessTexture, false, i, "metallicRoughnessTexture");
        im.emissive_texture = texture_ref(gm.emissiveTexture, true, i, "emissiveTexture");
        tinygltf::TextureInfo occ, nrm;
        occ.index = gm.occlusionTexture.index, occ.texCoord = gm.occlusionTexture.texCoord;
        occ.extensions = gm.occlusionTexture.extensions;
        nrm.index = gm.normalTexture.index, nrm.texCoord = gm.normalTexture.texCoord;
        nrm.extensions = gm.normalTexture.extensions;
        im.occlusion_texture = texture_ref(occ, false, i, "occlusionTexture");
        if (im.occlusion_texture.texture) im.occlusion_texture.scale = (float)gm.occlusionTexture.strength;
        im.normal_texture = texture_ref(nrm, false, i, "normalTexture");
        if (im.normal_texture.texture) im.normal_texture.scale = (float)gm.normalTexture.scale;
        /* SHADING.md §9: emissiveFactor × KHR_materials_emissive_strength;
         * extras.illum.emissive (exact, as the writer stores it) wins. */
        double em[3] = {0, 0, 0}, strength = 1.0;
        if (gm.emissiveFactor.size() == 3)
            for (int c = 0; c < 3; c++) em[c] = gm.emissiveFactor[(size_t)c];
        auto es = gm.extensions.find("KHR_materials_emissive_strength");
        if (es != gm.extensions.end()) {
            const tinygltf::Value &v = member(es->second, "emissiveStrength");
            if (v.IsNumber()) strength = v.GetNumberAsDouble();
        }
        for (double &e : em) e *= strength;
        if (ill.IsObject() && ill.Has("emissive")) {
            const tinygltf::Value &v = ill.Get("emissive");
            bool ok = v.IsArray() && v.ArrayLen() == 3;
            for (int c = 0; ok && c < 3; c++) ok = v.Get(c).IsNumber();
            if (ok)
                for (int c = 0; c < 3; c++) em[c] = v.Get(c).GetNumberAsDouble();
            else
                warn("material %zu: extras.illum.emissive is not 3 numbers (ignored)", i);
        }
        for (int c = 0; c < 3; c++) im.emissive[c] = (float)em[c];
        uint32_t idx;
        illum_result res = illum_scene_add_material(scene_, &im, &idx);
        if (res != ILLUM_OK) error(res, "material %zu: %s", i, illum_result_str(res));
        material_map_.push_back(idx);
    }
}

uint32_t loader::material_index(int m) {
    if (m >= 0) return material_map_[(size_t)m];
    if (default_material_ < 0) {
        /* SHADING.md §4: a primitive without a material. */
        illum_material im = {};
        for (int c = 0; c < 3; c++) {
            im.ka[c] = im.kd[c] = 0.8f;
            im.ks[c] = 0.04f;
        }
        im.shininess = 32.0f;
        uint32_t idx;
        illum_result res = illum_scene_add_material(scene_, &im, &idx);
        if (res != ILLUM_OK) error(res, "default material: %s", illum_result_str(res));
        default_material_ = idx;
    }
    return (uint32_t)default_material_;
}

mat4 loader::local_matrix(int n) {
    const tinygltf::Node &nd = model_.nodes[(size_t)n];
    mat4 r = mat_identity();
    if (nd.matrix.size() == 16) {
        for (int i = 0; i < 16; i++) r.m[i] = nd.matrix[(size_t)i];
        return r;
    }
    if (nd.rotation.size() == 4) {
        double x = nd.rotation[0], y = nd.rotation[1], z = nd.rotation[2], w = nd.rotation[3];
        double q = std::sqrt(x * x + y * y + z * z + w * w);
        if (!(q > 0.0) || !std::isfinite(q))
            error(ILLUM_PARSE_ERROR, "node %d: rotation is not a unit quaternion", n);
        x /= q, y /= q, z /= q, w /= q;
        double *m = r.m;
        m[0] = 1 - 2 * (y * y + z * z), m[1] = 2 * (x * y + z * w), m[2] = 2 * (x * z - y * w);
        m[4] = 2 * (x * y - z * w), m[5] = 1 - 2 * (x * x + z * z), m[6] = 2 * (y * z + x * w);
        m[8] = 2 * (x * z + y * w), m[9] = 2 * (y * z - x * w), m[10] = 1 - 2 * (x * x + y * y);
    }
    if (nd.scale.size() == 3)
        for (int c = 0; c < 3; c++)
            for (int row = 0; row < 3; row++) r.m[c * 4 + row] *= nd.scale[(size_t)c];
    if (nd.translation.size() == 3)
        for (int row = 0; row < 3; row++) r.m[12 + row] = nd.translation[(size_t)row];
    return r;
}

/* A KHR_lights_punctual light on node, shining down the node's −Z. */
void loader::add_light(int node, const mat4 &w) {
    const tinygltf::Value &ext = model_.nodes[(size_t)node].extensions.at("KHR_lights_punctual");
    int li = (int)member(ext, "light").GetNumberAsDouble();
    const tinygltf::Light &gl = model_.lights[(size_t)li];
    illum_light l = {};
    if (gl.type == "directional") l.type = ILLUM_LIGHT_DIRECTIONAL;
    else if (gl.type == "point") l.type = ILLUM_LIGHT_POINT;
    else if (gl.type == "spot") l.type = ILLUM_LIGHT_SPOT;
    else error(ILLUM_PARSE_ERROR, "light %d: type \"%s\" is not KHR_lights_punctual", li, gl.type.c_str());
    if (!gl.color.empty() && gl.color.size() != 3)
        error(ILLUM_PARSE_ERROR, "light %d: color has %zu numbers, not 3", li, gl.color.size());
    for (int c = 0; c < 3; c++) l.color[c] = gl.color.empty() ? 1.0f : (float)gl.color[(size_t)c];
    if (!(gl.intensity >= 0.0) || !std::isfinite(gl.intensity))
        error(ILLUM_PARSE_ERROR, "light %d: intensity %g is not a finite number ≥ 0", li, gl.intensity);
    if (!(gl.range >= 0.0) || !std::isfinite(gl.range))
        error(ILLUM_PARSE_ERROR, "light %d: range %g is not a finite number > 0", li, gl.range);
    l.intensity = (float)gl.intensity;
    l.range = (float)gl.range;
    if (l.type == ILLUM_LIGHT_SPOT) {
        double in = gl.spot.innerConeAngle, out = gl.spot.outerConeAngle;
        if (!(in >= 0.0 && in < out && out <= ILLUM_PI / 2 + 1e-6))
            error(ILLUM_PARSE_ERROR,
                  "light %d: spot cone angles need 0 ≤ inner (%g) < outer (%g) ≤ π/2", li, in, out);
        l.inner_cone = (float)in;
        l.outer_cone = (float)out;
    }
    for (int c = 0; c < 3; c++) l.position[c] = (float)w.m[12 + c];
    double d[3] = {-w.m[8], -w.m[9], -w.m[10]}, len = len3(d);
    if (!(len > 1e-12) || !std::isfinite(len)) {
        warn_once(W_SINGULAR_LIGHT, "a light node with a singular or non-finite transform (light ignored)");
        return;
    }
    /* Unit already (no scale): keep the numbers exactly as written. */
    if (std::fabs(len - 1.0) > 1e-6)
        for (double &v : d) v /= len;
    for (int c = 0; c < 3; c++) l.direction[c] = (float)d[c];
    illum_result res = illum_scene_add_light(scene_, &l);
    if (res != ILLUM_OK) error(res, "light %d: %s", li, illum_result_str(res));
}

/* SHADING.md §5: the node's world transform with its scale removed; the
 * view matrix is the inverse of that rigid transform. */
void loader::set_camera(int node, const mat4 &w) {
    int ci = model_.nodes[(size_t)node].camera;
    const tinygltf::Camera &gc = model_.cameras[(size_t)ci];
    illum_camera cam = {};
    double axes[3][3];
    for (int c = 0; c < 3; c++) {
        double len = len3(&w.m[4 * c]);
        if (!(len > 0.0) || !std::isfinite(len))
            error(ILLUM_PARSE_ERROR, "camera node %d has a singular or non-finite transform", node);
        for (int r = 0; r < 3; r++) axes[c][r] = w.m[4 * c + r] / len;
    }
    const double *eye = &w.m[12];
    for (int r = 0; r < 3; r++) {   /* row r of R^T = axis r */
        for (int c = 0; c < 3; c++) cam.view[c * 4 + r] = (float)axes[r][c];
        cam.view[12 + r] =
            (float)-(axes[r][0] * eye[0] + axes[r][1] * eye[1] + axes[r][2] * eye[2]);
    }
    cam.view[15] = 1.0f;
    /* The writer keeps the exact view in extras.illum.view (the inverse of
     * the inverse is not always the same floats); used while it still
     * matches the node, i.e. nobody moved the camera since. */
    const tinygltf::Value &xv = member(member(model_.nodes[(size_t)node].extras, "illum"), "view");
    if (xv.IsArray() && xv.ArrayLen() == 16) {
        float exact[16];
        bool match = true;
        for (int i = 0; i < 16 && match; i++) {
            const tinygltf::Value &e = xv.Get(i);
            double v = e.IsNumber() ? e.GetNumberAsDouble() : NAN;
            exact[i] = (float)v;
            match = std::fabs(v - cam.view[i]) <= 1e-5 * (1.0 + std::fabs(v));
        }
        if (match) std::memcpy(cam.view, exact, sizeof exact);
        else info("camera node %d: extras.illum.view does not match the node (ignored)", node);
    }
    if (gc.type == "perspective") {
        cam.projection = ILLUM_PROJECTION_PERSPECTIVE;
        cam.yfov = (float)gc.perspective.yfov;
        cam.znear = (float)gc.perspective.znear;
        cam.zfar = (float)gc.perspective.zfar; /* absent: 0 = infinite */
    } else {
        cam.projection = ILLUM_PROJECTION_ORTHOGRAPHIC;
        cam.ymag = (float)gc.orthographic.ymag;
        cam.zfar = (float)gc.orthographic.zfar;
        cam.znear = (float)gc.orthographic.znear;
        /* glTF allows an orthographic znear of 0, illum's camera needs > 0:
         * a sliver in front of the eye is lost. */
        if (cam.znear == 0.0f && cam.zfar > 0.0f) cam.znear = cam.zfar * 1e-7f;
    }
    illum_result res = illum_scene_set_camera(scene_, &cam);
    if (res != ILLUM_OK)
        error(ILLUM_PARSE_ERROR,
              "camera %d (node %d): invalid %s parameters (znear %g, zfar %g, yfov %g, ymag %g)", ci,
              node, gc.type.c_str(), (double)cam.znear, (double)cam.zfar, (double)cam.yfov,
              (double)cam.ymag);
}

void loader::build(illum_scene *s) {
    scene_ = s;
    check_model();

    /* Which scene: the default (else scene 0, else every root node). */
    std::vector<int> roots;
    int scene_index = -1;
    if (model_.defaultScene < -1 ||
        (model_.defaultScene >= 0 && (size_t)model_.defaultScene >= model_.scenes.size()))
        error(ILLUM_PARSE_ERROR, "the default scene %d does not exist (%zu scenes)",
              model_.defaultScene, model_.scenes.size());
    if (opt_.scene) {
        if (opt_.scene > model_.scenes.size())
            error(ILLUM_NOT_FOUND, "no scene %u (the file has %zu)", opt_.scene - 1,
                  model_.scenes.size());
        scene_index = (int)opt_.scene - 1;
    } else if (!model_.scenes.empty()) {
        scene_index = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    }
    if (scene_index >= 0) {
        std::vector<uint8_t> seen(model_.nodes.size(), 0);
        for (int r : model_.scenes[(size_t)scene_index].nodes) {
            if (r < 0 || (size_t)r >= model_.nodes.size())
                error(ILLUM_PARSE_ERROR, "scene %d: node %d does not exist", scene_index, r);
            if (parent_[(size_t)r] != -1)
                error(ILLUM_PARSE_ERROR, "scene %d: node %d is not a root (it is a child of node %d)",
                      scene_index, r, parent_[(size_t)r]);
            if (seen[(size_t)r]++)
                error(ILLUM_PARSE_ERROR, "scene %d lists node %d twice", scene_index, r);
            roots.push_back(r);
        }
    } else {
        for (size_t i = 0; i < model_.nodes.size(); i++)
            if (parent_[i] == -1) roots.push_back((int)i);
    }

    add_materials();

    /* Depth first, children in listed order (an explicit stack: a chain of
     * a million nodes must not overflow the C stack). */
    struct item {
        int node;
        mat4 parent;
        bool root; /* no parent: world = local exactly (even the sign of a zero) */
    };
    std::vector<item> stack;
    for (size_t i = roots.size(); i-- > 0;) stack.push_back({roots[i], mat_identity(), true});
    std::vector<std::pair<int, mat4>> cameras, lights;
    bool skins = false;
    while (!stack.empty()) {
        item it = stack.back();
        stack.pop_back();
        const tinygltf::Node &nd = model_.nodes[(size_t)it.node];
        mat4 world = it.root ? local_matrix(it.node) : mat_mul(it.parent, local_matrix(it.node));
        if (nd.skin >= 0) skins = true;
        if (nd.camera >= 0) cameras.push_back({it.node, world});
        if (nd.extensions.count("KHR_lights_punctual")) lights.push_back({it.node, world});
        if (nd.mesh >= 0) {
            bool mirror = det3(world) < 0.0;
            float xf[16];
            for (int i = 0; i < 16; i++) xf[i] = (float)world.m[i];
            const tinygltf::Mesh &gm = model_.meshes[(size_t)nd.mesh];
            for (size_t p = 0; p < gm.primitives.size(); p++) {
                const decoded *d = decode(nd.mesh, (int)p);
                if (!d || d->idx.empty()) continue;
                take((d->pos.size() + d->nrm.size() + d->col.size() + d->uv[0].size() +
                      d->uv[1].size() + d->tan.size()) * sizeof(float) +
                     d->idx.size() * 4);
                std::vector<uint32_t> swapped;
                const uint32_t *idx = d->idx.data();
                if (mirror) { /* glTF: a mirroring node turns its front faces clockwise */
                    swapped = d->idx;
                    for (size_t t = 0; t + 2 < swapped.size(); t += 3)
                        std::swap(swapped[t + 1], swapped[t + 2]);
                    idx = swapped.data();
                }
                illum_mesh m = {};
                m.positions = d->pos.data();
                m.normals = d->nrm.empty() ? nullptr : d->nrm.data();
                m.colors = d->col.empty() ? nullptr : d->col.data();
                for (int k = 0; k < 2; k++) m.texcoords[k] = d->uv[k].empty() ? nullptr : d->uv[k].data();
                m.tangents = d->tan.empty() ? nullptr : d->tan.data();
                m.indices = idx;
                m.vertex_count = (uint32_t)(d->pos.size() / 3);
                m.index_count = (uint32_t)d->idx.size();
                m.material = material_index(gm.primitives[p].material);
                const illum_material &mm = scene_->materials[m.material];
                if (mm.normal_texture.texture && !m.tangents)
                    warn_once(W_NO_TANGENT, "a normal texture on a primitive without TANGENT "
                                            "(ignored there)");
                for (const illum_texture_ref *r : {&mm.base_color_texture, &mm.metallic_roughness_texture,
                                                   &mm.occlusion_texture, &mm.emissive_texture,
                                                   &mm.normal_texture})
                    if (r->texture && !m.texcoords[r->texcoord])
                        warn_once(W_NO_TEXCOORD, "a texture through a TEXCOORD set the primitive "
                                                 "lacks (uv = (0, 0) there)");
                std::memcpy(m.transform, xf, sizeof xf);
                if (d->idx.size() > UINT32_MAX)
                    error(ILLUM_TOO_LARGE, "mesh %d primitive %zu: too many triangles", nd.mesh, p);
                illum_result res = illum_scene_add_mesh(scene_, &m);
                if (res != ILLUM_OK)
                    error(res, "mesh %d primitive %zu: %s", nd.mesh, p, illum_result_str(res));
            }
        }
        for (size_t i = nd.children.size(); i-- > 0;)
            stack.push_back({nd.children[i], world, false});
    }

    for (const auto &l : lights) add_light(l.first, l.second);
    std::sort(cameras.begin(), cameras.end(),
              [](const std::pair<int, mat4> &a, const std::pair<int, mat4> &b) {
                  return a.first < b.first;
              });
    if (opt_.camera > cameras.size())
        error(ILLUM_NOT_FOUND, "no camera %u (the scene has %zu camera nodes)", opt_.camera - 1,
              cameras.size());
    if (!cameras.empty()) {
        size_t c = opt_.camera ? opt_.camera - 1 : 0;
        set_camera(cameras[c].first, cameras[c].second);
    }

    if (scene_index >= 0) {
        const tinygltf::Value &ill = member(model_.scenes[(size_t)scene_index].extras, "illum");
        if (ill.IsObject() && ill.Has("ambient")) {
            const tinygltf::Value &a = ill.Get("ambient");
            bool ok = a.IsArray() && a.ArrayLen() == 3;
            for (int c = 0; ok && c < 3; c++) ok = a.Get(c).IsNumber();
            if (ok) {
                float rgb[3];
                for (int c = 0; c < 3; c++) rgb[c] = (float)a.Get(c).GetNumberAsDouble();
                illum_scene_set_ambient(scene_, rgb);
            } else {
                warn("scene %d: extras.illum.ambient is not 3 numbers (ignored)", scene_index);
            }
        }
    }

    if (skipped_lines_)
        warn("%llu point and line primitives skipped", (unsigned long long)skipped_lines_);
    if (skipped_nopos_)
        warn("%llu primitives without POSITION skipped", (unsigned long long)skipped_nopos_);
    if (skins) warn("skins ignored (drawn in the bind pose)");
    else if (!model_.skins.empty()) warn("skins ignored");
    if (model_.animations.size()) info("%zu animations ignored", model_.animations.size());
    if (model_.scenes.size() > 1)
        info("scene %d of scenes 0 … %zu (--scene N picks another)", scene_index,
             model_.scenes.size() - 1);
    if (cameras.size() > 1)
        info("camera %u of cameras 0 … %zu (node %d; --camera N picks another)",
             opt_.camera ? opt_.camera - 1 : 0, cameras.size() - 1,
             cameras[opt_.camera ? opt_.camera - 1 : 0].first);
}

illum_result loader::run(const unsigned char *data, size_t size, const char *base_dir,
                         illum_scene **out) {
    illum_scene *s = nullptr;
    try {
        if (size == 0) error(ILLUM_PARSE_ERROR, "empty file");
        if (size > MAX_FILE_BYTES) error(ILLUM_TOO_LARGE, "%zu bytes is too large", size);
        bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
        parse(data, size, glb, base_dir);
        illum_scene_desc desc = {};
        if (log_) desc.logger = *log_;
        illum_result r = illum_scene_create(&desc, &s);
        if (r != ILLUM_OK) error(r, "cannot create the scene");
        build(s);
        cache_.clear();
        *out = s;
        return ILLUM_OK;
    } catch (const fail &f) {
        illum_scene_destroy(s);
        return f.result;
    } catch (const std::bad_alloc &) {
        illum_scene_destroy(s);
        illum_log(log_, ILLUM_LOG_ERROR, "%s: out of memory", name_.c_str());
        return ILLUM_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        illum_scene_destroy(s);
        illum_log(log_, ILLUM_LOG_ERROR, "%s: malformed (%s)", name_.c_str(), e.what());
        return ILLUM_PARSE_ERROR;
    } catch (...) {
        illum_scene_destroy(s);
        illum_log(log_, ILLUM_LOG_ERROR, "%s: malformed", name_.c_str());
        return ILLUM_PARSE_ERROR;
    }
}

} // namespace

extern "C" illum_result illum_scene_load_gltf_memory(const void *data, size_t size,
                                                     const char *base_dir, const char *name,
                                                     const illum_gltf_options *options,
                                                     illum_scene **out) {
    assert(out && (data || !size)); /* base_dir, name and options may be NULL */
    illum_gltf_options opt = options ? *options : illum_gltf_options{};
    *out = nullptr;
    try {
        loader l(name, &opt.logger, opt);
        return l.run(static_cast<const unsigned char *>(data), size, base_dir, out);
    } catch (...) {
        return ILLUM_OUT_OF_MEMORY; /* only the loader's own strings can throw here */
    }
}

extern "C" illum_result illum_scene_load_gltf(const char *path, const illum_gltf_options *options,
                                              illum_scene **out) {
    assert(path && out); /* options may be NULL */
    illum_gltf_options opt = options ? *options : illum_gltf_options{};
    *out = nullptr;
    try {
        std::vector<unsigned char> bytes;
        std::string err;
        bool too_large = false;
        if (!read_whole(&bytes, &err, path, &too_large)) {
            illum_log(&opt.logger, ILLUM_LOG_ERROR, "%s: cannot read: %s", path, err.c_str());
            return too_large ? ILLUM_TOO_LARGE : ILLUM_IO_ERROR;
        }
        std::string p(path);
        size_t slash = p.find_last_of('/');
        std::string dir = slash == std::string::npos ? "." : p.substr(0, slash ? slash : 1);
        loader l(path, &opt.logger, opt);
        return l.run(bytes.data(), bytes.size(), dir.c_str(), out);
    } catch (const std::bad_alloc &) {
        illum_log(&opt.logger, ILLUM_LOG_ERROR, "%s: out of memory", path);
        return ILLUM_OUT_OF_MEMORY;
    } catch (...) {
        illum_log(&opt.logger, ILLUM_LOG_ERROR, "%s: cannot load", path);
        return ILLUM_PARSE_ERROR;
    }
}
