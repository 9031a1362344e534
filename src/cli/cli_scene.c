/*
 * cli_scene — `illum info SCENE` and `illum gen NAME OUT.gltf`.
 *
 * info: what a frame would draw — meshes, triangles, materials with their
 *       Phong parameters, lights, the camera (the file's or the default of
 *       SHADING.md §5, for a 16:9 image) and the world-space bounds; on
 *       stdout, problems on stderr.
 * gen:  a built-in scene of BENCH.md written as glTF 2.0 (.gltf + .bin).
 */
#include "cli.h"
#include "cli_commands.h"
#include "scene.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char INFO_USAGE[] =
    "usage: illum info SCENE [options]\n"
    "\n"
    "Prints the meshes, triangles, materials (ka kd ks n, sides), lights, the\n"
    "camera and the bounds of SCENE (a .gltf/.glb file or a built-in name).\n"
    "\n"
    "  --scene N      glTF: scene N (from 0) instead of the default\n"
    "  --camera N     glTF: the N-th camera node (from 0, in node order)\n"
    "  --all          list every mesh and material (default: the first 32)\n"
    "  -v, --verbose  accepted (the loader's notes are always shown)\n"
    "  -h, --help     this text\n";

static const char GEN_USAGE[] =
    "usage: illum gen NAME OUT.gltf [-v]\n"
    "\n"
    "Writes the built-in scene NAME (spheres-S, 2 <= S <= 1024, or overdraw-L,\n"
    "1 <= L <= 4096; BENCH.md) as glTF 2.0: OUT.gltf and its buffer OUT.bin.\n"
    "Lights are KHR_lights_punctual nodes, the camera a node, the Phong\n"
    "materials extras.illum; rendering the file gives the built-in scene's image.\n";

#define LIST_LIMIT 32

static bool parse_index(const char *s, unsigned *out) {
    if (!s || *s < '0' || *s > '9') return false;
    char *end;
    errno = 0;
    unsigned long v = strtoul(s, &end, 10);
    if (errno || *end || v >= 1000000) return false;
    *out = (unsigned)v;
    return true;
}

static void print3(const float *v) {
    printf("(%.4g, %.4g, %.4g)", (double)v[0], (double)v[1], (double)v[2]);
}

static void print3d(const double *v) { printf("(%.4g, %.4g, %.4g)", v[0], v[1], v[2]); }

static const char *light_type(illum_light_type t) {
    return illum_light_type_name(t == ILLUM_LIGHT_POINT || t == ILLUM_LIGHT_SPOT ? t : ILLUM_LIGHT_DIRECTIONAL);
}

static void print_meshes(const illum_scene *s, bool all) {
    printf("meshes:\n    #  vertices  triangles  material  normals  transform\n");
    for (size_t i = 0; i < s->mesh_count; i++) {
        if (!all && i == LIST_LIMIT) {
            printf("  … %zu more (--all)\n", s->mesh_count - i);
            break;
        }
        const scene_mesh *m = &s->meshes[i];
        const float *t = m->transform;
        bool identity = true;
        for (int k = 0; k < 16; k++) identity = identity && t[k] == ((k % 5 == 0) ? 1.0f : 0.0f);
        double det = (double)t[0] * ((double)t[5] * t[10] - (double)t[9] * t[6]) -
                     (double)t[4] * ((double)t[1] * t[10] - (double)t[9] * t[2]) +
                     (double)t[8] * ((double)t[1] * t[6] - (double)t[5] * t[2]);
        printf("  %3zu  %8u  %9u  %8u  %-7s  %s", i, m->vertex_count, m->triangle_count,
               m->material, m->normals ? "yes" : "no (faceted)",
               identity ? "identity" : det < 0 ? "mirroring matrix, translation " : "matrix, translation ");
        if (!identity) print3(&t[12]);
        printf("\n");
    }
}

static void print_materials(const illum_scene *s, bool all) {
    printf("materials:\n    #  ka                        kd                        ks"
           "                        n        sides\n");
    for (size_t i = 0; i < s->material_count; i++) {
        if (!all && i == LIST_LIMIT) {
            printf("  … %zu more (--all)\n", s->material_count - i);
            break;
        }
        const illum_material *m = &s->materials[i];
        const float *v[3] = {m->ka, m->kd, m->ks};
        printf("  %3zu  ", i);
        for (int k = 0; k < 3; k++) {
            char buf[64];
            snprintf(buf, sizeof buf, "(%.3g, %.3g, %.3g)", (double)v[k][0], (double)v[k][1],
                     (double)v[k][2]);
            printf("%-26s", buf);
        }
        printf("%-8.6g %s\n", (double)m->shininess, m->double_sided ? "double" : "single");
    }
}

static void print_lights(const illum_scene *s) {
    printf("lights:\n");
    if (!s->light_count)
        printf("  none: the default directional light, colour 1, intensity 1, from view-space "
               "(-0.3, 0.5, 1) (SHADING.md §5)\n");
    for (size_t i = 0; i < s->light_count; i++) {
        const illum_light *l = &s->lights[i];
        printf("  %3zu  %-11s colour ", i, light_type(l->type));
        print3(l->color);
        printf(" × %.6g", (double)l->intensity);
        if (l->type != ILLUM_LIGHT_DIRECTIONAL) {
            printf("  at ");
            print3(l->position);
        }
        if (l->type != ILLUM_LIGHT_POINT) {
            printf("  travelling ");
            print3(l->direction);
        }
        if (l->type != ILLUM_LIGHT_DIRECTIONAL) {
            if (l->range > 0.0f) printf("  range %.6g", (double)l->range);
            else printf("  no range");
        }
        if (l->type == ILLUM_LIGHT_SPOT)
            printf("  cone %.4g°–%.4g°", l->inner_cone * 180.0 / ILLUM_PI,
                   l->outer_cone * 180.0 / ILLUM_PI);
        printf("\n");
    }
}

static void print_camera(const illum_scene *s) {
    illum_camera c;
    scene_camera(s, 16.0 / 9.0, &c);
    printf("camera: %s\n", s->has_camera ? "from the file" : "none: the default of SHADING.md §5 "
                                                             "(here for a 16:9 image)");
    /* The eye and the axes: the view matrix is rigid, so its inverse is
     * the transpose with −Rᵀ t. */
    const float *v = c.view;
    double eye[3], fwd[3], up[3];
    for (int r = 0; r < 3; r++) {
        eye[r] = -(v[r * 4] * (double)v[12] + v[r * 4 + 1] * (double)v[13] +
                   v[r * 4 + 2] * (double)v[14]) + 0.0;
        fwd[r] = -v[r * 4 + 2] + 0.0; /* + 0.0: no "-0" */
        up[r] = v[r * 4 + 1] + 0.0;
    }
    if (c.projection == ILLUM_PROJECTION_ORTHOGRAPHIC)
        printf("  orthographic, ymag %.6g (xmag = ymag × the image aspect)", (double)c.ymag);
    else
        printf("  perspective, vertical field of view %.6g°", c.yfov * 180.0 / ILLUM_PI);
    printf(", znear %.6g, zfar ", (double)c.znear);
    if (c.zfar > 0.0f) printf("%.6g\n", (double)c.zfar);
    else printf("infinite\n");
    printf("  eye ");
    print3d(eye);
    printf(", looking ");
    print3d(fwd);
    printf(", up ");
    print3d(up);
    printf("\n");
}

static void print_bounds(const illum_scene *s) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    uint64_t nonfinite = 0;
    for (size_t i = 0; i < s->mesh_count; i++) {
        const scene_mesh *m = &s->meshes[i];
        if (!m->triangle_count) continue;
        const float *t = m->transform;
        for (uint32_t k = 0; k < m->vertex_count; k++) {
            const float *p = &m->positions[3 * k];
            double w[3];
            for (int r = 0; r < 3; r++)
                w[r] = (double)t[r] * p[0] + (double)t[4 + r] * p[1] + (double)t[8 + r] * p[2] +
                       t[12 + r];
            if (!isfinite(w[0]) || !isfinite(w[1]) || !isfinite(w[2])) {
                nonfinite++;
                continue;
            }
            for (int c = 0; c < 3; c++) lo[c] = fmin(lo[c], w[c]), hi[c] = fmax(hi[c], w[c]);
        }
    }
    printf("bounds (world space):\n");
    if (lo[0] > hi[0]) printf("  nothing drawn\n");
    else {
        printf("  min ");
        print3d(lo);
        printf("  max ");
        print3d(hi);
        printf("\n");
    }
    double centre[3], radius;
    scene_bounds(s, centre, &radius);
    printf("  bounding sphere: centre ");
    print3d(centre);
    printf(", radius %.6g\n", radius);
    if (nonfinite) printf("  %llu non-finite vertices (their triangles are not drawn)\n",
                          (unsigned long long)nonfinite);
}

int cli_info(int argc, char **argv) {
    const char *name = NULL;
    unsigned scene = 0, camera = 0;
    bool all = false, verbose = false;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(INFO_USAGE, stdout);
            return 0;
        } else if (!strcmp(a, "--scene") || !strcmp(a, "--camera")) {
            unsigned *dst = a[2] == 's' ? &scene : &camera;
            if (i + 1 >= argc || !parse_index(argv[i + 1], dst)) {
                fprintf(stderr, "illum: error: %s takes an index from 0 (illum info --help)\n", a);
                return 2;
            }
            (*dst)++;
            i++;
        } else if (!strcmp(a, "--all")) {
            all = true;
        } else if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) {
            verbose = true;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "illum: error: unknown option: %s (illum info --help)\n", a);
            return 2;
        } else if (!name) {
            name = a;
        } else {
            fprintf(stderr, "illum: error: one scene at a time: %s (illum info --help)\n", a);
            return 2;
        }
    }
    if (!name) {
        fprintf(stderr, "illum: error: which scene? (illum info --help)\n");
        return 2;
    }
    /* The loader's notes (which scene of how many, which camera node of how
     * many) belong to what info shows: always on. */
    (void)verbose;
    illum_scene *s = cli_load_scene(name, scene, camera, true, true);
    if (!s) return 1;
    illum_scene_info info;
    illum_scene_get_info(s, &info);
    printf("scene: %s\n  %u meshes, %llu triangles, %llu vertices, %u materials, %u lights, "
           "ambient ",
           name, info.meshes, (unsigned long long)info.triangles,
           (unsigned long long)info.vertices, info.materials, info.lights);
    print3(s->ambient);
    printf("\n");
    print_meshes(s, all);
    print_materials(s, all);
    print_lights(s);
    print_camera(s);
    print_bounds(s);
    illum_scene_destroy(s);
    return 0;
}

int cli_gen(int argc, char **argv) {
    const char *name = NULL, *out = NULL;
    bool verbose = false;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(GEN_USAGE, stdout);
            return 0;
        } else if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) {
            verbose = true;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "illum: error: unknown option: %s (illum gen --help)\n", a);
            return 2;
        } else if (!name) {
            name = a;
        } else if (!out) {
            out = a;
        } else {
            fprintf(stderr, "illum: error: too many arguments: %s (illum gen --help)\n", a);
            return 2;
        }
    }
    if (!name || !out) {
        fprintf(stderr, "illum: error: needs NAME and OUT.gltf (illum gen --help)\n");
        return 2;
    }
    size_t n = strlen(out);
    if (n < 6 || strcmp(out + n - 5, ".gltf") != 0) {
        fprintf(stderr, "illum: error: %s: the output must end in .gltf (its buffer goes beside "
                        "it as .bin)\n", out);
        return 2;
    }
    cli_log_state state = {.verbose = verbose};
    illum_logger log = cli_logger(&state);
    illum_scene *s;
    illum_result r = illum_scene_generate(name, &(illum_scene_desc){.logger = log}, &s);
    if (r != ILLUM_OK) {
        if (!state.errors)
            fprintf(stderr, "illum: error: %s: %s\n", name, illum_result_str(r));
        return 1;
    }
    r = illum_scene_write_gltf(s, out, &log);
    if (r != ILLUM_OK) {
        if (!state.errors) fprintf(stderr, "illum: error: %s: %s\n", out, illum_result_str(r));
        illum_scene_destroy(s);
        return 1;
    }
    illum_scene_info info;
    illum_scene_get_info(s, &info);
    printf("%s: %s, %llu triangles, %llu vertices, %u lights\n", out, name,
           (unsigned long long)info.triangles, (unsigned long long)info.vertices, info.lights);
    illum_scene_destroy(s);
    return 0;
}
