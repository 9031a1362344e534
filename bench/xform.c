/*
 * bench/xform — the vertex transform alone (xform_kernel.h): ns a vertex
 * for every ISA this CPU runs (scalar included), one thread, on the meshes
 * of a built-in scene as a frame transforms them — mesh after mesh into one
 * set of planes sized for the largest (the renderer's shared planes), the
 * positions and normals streamed from memory — with the speed-up over the
 * scalar kernel and the share a triangle carries (vertices / triangles).
 * A table on stdout, rows as a JSON array in the file given by --json
 * (make bench-xform: build/bench/xform.json).
 *
 *   bench/xform [--scene spheres-256] [--rounds 9] [--json FILE]
 *
 * Timing: each round runs every ISA in turn (interleaved, so that a noisy
 * neighbour hits all alike), timed by the thread's CPU clock (time spent
 * descheduled on a shared machine does not count) and by the wall clock;
 * each figure is the median over the rounds.
 */
#include "light.h"
#include "scene.h"
#include "xform.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ms(clockid_t clock) {
    struct timespec t;
    clock_gettime(clock, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

enum { MAX_ROUNDS = 99 };

int main(int argc, char **argv) {
    const char *scene_name = "spheres-256", *json = NULL;
    int rounds = 9;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--scene") && i + 1 < argc) scene_name = argv[++i];
        else if (!strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--json") && i + 1 < argc) json = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--scene NAME] [--rounds N] [--json FILE]\n", argv[0]);
            return 2;
        }
    }
    if (rounds < 1 || rounds > MAX_ROUNDS) {
        fprintf(stderr, "bench/xform: --rounds must be 1 … %d\n", MAX_ROUNDS);
        return 2;
    }
    illum_scene *s;
    if (illum_scene_generate(scene_name, NULL, &s) != ILLUM_OK) {
        fprintf(stderr, "bench/xform: no built-in scene %s\n", scene_name);
        return 1;
    }
    illum_camera cam;
    scene_camera(s, 1920.0 / 1080.0, &cam);
    xform_view v;
    xform_view_init(&cam, 1920, 1080, &v);
    uint64_t vertices = 0, triangles = 0;
    size_t most = 0;
    xform_mesh *xm = malloc(s->mesh_count * sizeof *xm);
    if (!xm) return 1;
    for (size_t k = 0; k < s->mesh_count; k++) {
        const scene_mesh *m = &s->meshes[k];
        xform_mesh_init(&v, m, &xm[k]);
        vertices += m->vertex_count, triangles += m->triangle_count;
        if (m->vertex_count > most) most = m->vertex_count;
    }
    xform_verts planes = {0};
    if (!xform_verts_reserve(&planes, most, false, NULL)) return 1;

    static const illum_isa isas[] = {ILLUM_ISA_SCALAR, ILLUM_ISA_SSE2, ILLUM_ISA_AVX2,
                                     ILLUM_ISA_AVX512, ILLUM_ISA_NEON};
    enum { NISA = sizeof isas / sizeof isas[0] };
    static double cpu[NISA][MAX_ROUNDS], wall[NISA][MAX_ROUNDS];
    for (int r = 0; r < rounds; r++)
        for (int i = 0; i < NISA; i++) {
            if (!light_isa_supported(isas[i])) continue;
            xform_view_set_isa(&v, isas[i]);
            double c0 = now_ms(CLOCK_THREAD_CPUTIME_ID), w0 = now_ms(CLOCK_MONOTONIC);
            for (size_t k = 0; k < s->mesh_count; k++)
                xform_vertices(&v, &xm[k], &s->meshes[k], 0, s->meshes[k].vertex_count, &planes);
            cpu[i][r] = now_ms(CLOCK_THREAD_CPUTIME_ID) - c0;
            wall[i][r] = now_ms(CLOCK_MONOTONIC) - w0;
        }

    FILE *out = json ? fopen(json, "w") : NULL;
    if (json && !out) {
        fprintf(stderr, "bench/xform: cannot write %s\n", json);
        return 1;
    }
    if (out) fprintf(out, "[\n");
    printf("%s: %llu vertices, %llu triangles, %zu meshes; median of %d rounds, one thread\n\n",
           scene_name, (unsigned long long)vertices, (unsigned long long)triangles, s->mesh_count,
           rounds);
    printf("| ISA | ms (CPU) | ns a vertex (CPU) | ns a vertex (wall) | × scalar | ns a triangle (CPU) |\n");
    printf("|---|---:|---:|---:|---:|---:|\n");
    double scalar_ns = 0.0;
    bool first = true;
    for (int i = 0; i < NISA; i++) {
        if (!light_isa_supported(isas[i])) continue;
        double ms = median(cpu[i], rounds), ns = ms * 1e6 / (double)vertices;
        double ns_wall = median(wall[i], rounds) * 1e6 / (double)vertices;
        if (isas[i] == ILLUM_ISA_SCALAR) scalar_ns = ns;
        double tri = ms * 1e6 / (double)triangles;
        printf("| %s | %.1f | %.2f | %.2f | %.2f | %.2f |\n", illum_isa_name(isas[i]), ms, ns, ns_wall,
               scalar_ns / ns, tri);
        if (out)
            fprintf(out, "%s  {\"scene\": \"%s\", \"isa\": \"%s\", \"ms_cpu\": %.3f, \"ns_vertex_cpu\": %.3f, "
                         "\"ns_vertex_wall\": %.3f, \"ns_triangle_cpu\": %.3f, \"rounds\": %d}",
                    first ? "" : ",\n", scene_name, illum_isa_name(isas[i]), ms, ns, ns_wall, tri, rounds);
        first = false;
    }
    if (out) {
        fprintf(out, "\n]\n");
        fclose(out);
    }
    xform_verts_free(&planes, NULL);
    free(xm);
    illum_scene_destroy(s);
    return 0;
}
