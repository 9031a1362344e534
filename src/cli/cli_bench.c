/*
 * cli_bench — `illum bench`: times one configuration, frame after frame on
 * one loaded scene, and prints one JSON line with the keys of BENCH.md
 * (the peer prints the same ones, so the two compare row by row).
 */
#include "cli.h"
#include "cli_commands.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static const char USAGE[] =
    "usage: illum bench [SCENE] [options]\n"
    "\n"
    "  --mode flat|gouraud|phong   (default phong)\n"
    "  --spec phong|blinn          (default phong)\n"
    "  --threads N                 worker threads (default: online CPUs)\n"
    "  --size WxH                  (default 1920x1080)\n"
    "  --frames F                  timed frames (default 10)\n"
    "  --warmup K                  untimed frames first (default 2)\n"
    "  --precision exact|half|fast, --isa scalar|sse2|avx2|avx512|neon, --ssaa N\n"
    "  --no-textures               glTF: the materials' factors alone, no texture\n"
    "\n"
    "Prints one JSON line: median_ms, min_ms, max_ms, mean_ms, frame_ms (every\n"
    "timed frame), first_frame_ms, load_ms (building the scene, not timed),\n"
    "triangles, triangles_front, fragments, pixels_covered, pixels_shaded,\n"
    "vertices_lit, triangles_lit, kernel_batches, batches_specular,\n"
    "batches_spot, batches_emissive, mtri_per_s, mfrag_per_s, the median time\n"
    "of each stage (stage_ms) and of each thread in each stage, with its\n"
    "idle time (thread_ms), the skips (skipped; specular, spot and\n"
    "emission in kernel batches), isa, kernel, threads and peak_rss_mb.\n";

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static int bad(const char *what, const char *value) {
    fprintf(stderr, "illum: error: %s%s%s (illum bench --help)\n", what, value ? ": " : "", value ? value : "");
    return 2;
}

int cli_bench(int argc, char **argv) {
    const char *name = NULL;
    illum_renderer_desc desc = {0};
    long frames = 10, warmup = 2;
    bool textures = true;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        long n;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(USAGE, stdout);
            return 0;
        }
        if (a[0] != '-') {
            if (name) return bad("more than one scene given", a);
            name = a;
            continue;
        }
        if (!strcmp(a, "--no-textures")) {
            textures = false;
            continue;
        }
        if (!v) return bad("missing value for", a);
        i++;
        int known = cli_renderer_option("bench", a, v, &desc);
        if (known < 0) return 2;
        if (known) continue;
        if (!strcmp(a, "--frames") && cli_parse_int(v, 1, 100000, &n)) frames = n;
        else if (!strcmp(a, "--warmup") && cli_parse_int(v, 0, 100000, &n)) warmup = n;
        else return bad("unknown option or bad value", a);
    }
    if (!name) name = "spheres-64";

    double t0 = cli_now_ms();
    illum_scene *scene = cli_load_scene(name, 0, 0, textures, false);
    if (!scene) return 1;
    double load_ms = cli_now_ms() - t0;
    cli_log_state state = {0};
    desc.logger = cli_logger(&state);
    illum_renderer *r = NULL;
    illum_result res = illum_renderer_create(&desc, &r);
    illum_renderer_desc_defaults(&desc);
    double *ms = malloc(sizeof(double) * (size_t)frames);
    double *stage[5], *per_thread[ILLUM_MAX_THREADS][6];
    for (int s = 0; s < 5; s++) stage[s] = malloc(sizeof(double) * (size_t)frames);
    for (int t = 0; t < desc.threads; t++)
        for (int s = 0; s < 6; s++) per_thread[t][s] = malloc(sizeof(double) * (size_t)frames);
    double first_ms = 0.0;
    illum_stats st = {0};
    for (long f = 0; res == ILLUM_OK && f < warmup + frames; f++) {
        double a = cli_now_ms();
        res = illum_render(r, scene);
        double t = cli_now_ms() - a;
        if (f == 0) first_ms = t;
        illum_renderer_stats(r, &st);
        if (f >= warmup) {
            long k = f - warmup;
            ms[k] = t;
            const double s5[5] = {st.transform_ms, st.setup_ms, st.raster_ms, st.resolve_ms, st.shade_ms};
            for (int s = 0; s < 5; s++) stage[s][k] = s5[s];
            for (int w = 0; w < desc.threads; w++) {
                const illum_thread_ms *tm = &st.thread_ms[w];
                const double s6[6] = {tm->transform, tm->setup, tm->raster, tm->resolve, tm->shade, tm->idle};
                for (int s = 0; s < 6; s++) per_thread[w][s][k] = s6[s];
            }
        }
        if (frames + warmup >= 20) fprintf(stderr, "\rillum bench: %s frame %ld/%ld", name, f + 1, warmup + frames);
    }
    if (frames + warmup >= 20) fputc('\n', stderr);
    int status = 0;
    if (res != ILLUM_OK) {
        if (!state.errors) fprintf(stderr, "illum: error: %s: render failed (%s)\n", name, illum_result_str(res));
        status = 1;
    } else {
        double *sorted = malloc(sizeof(double) * (size_t)frames);
        memcpy(sorted, ms, sizeof(double) * (size_t)frames);
        double med = median(sorted, (int)frames), mean = 0.0;
        for (long k = 0; k < frames; k++) mean += ms[k];
        mean /= (double)frames;
        double smed[5];
        for (int s = 0; s < 5; s++) smed[s] = median(stage[s], (int)frames);
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        printf("{\"scene\":\"%s\",\"mode\":\"%s\",\"spec\":\"%s\",\"width\":%d,\"height\":%d,"
               "\"frames\":%ld,\"warmup\":%ld,\"median_ms\":%.3f,\"min_ms\":%.3f,\"max_ms\":%.3f,"
               "\"mean_ms\":%.3f,\"first_frame_ms\":%.3f,\"load_ms\":%.3f,",
               name, illum_shading_name(desc.shading), illum_specular_name(desc.specular),
               desc.width, desc.height, frames, warmup, med, sorted[0], sorted[frames - 1], mean,
               first_ms, load_ms);
        printf("\"triangles\":%llu,\"triangles_front\":%llu,\"fragments\":%llu,\"pixels_covered\":%llu,"
               "\"pixels_shaded\":%llu,\"vertices_lit\":%llu,\"triangles_lit\":%llu,"
               "\"kernel_batches\":%llu,\"batches_specular\":%llu,\"batches_spot\":%llu,"
               "\"batches_emissive\":%llu,\"mtri_per_s\":%.3f,\"mfrag_per_s\":%.3f,",
               (unsigned long long)st.triangles, (unsigned long long)st.triangles_front,
               (unsigned long long)st.fragments, (unsigned long long)st.pixels_covered,
               (unsigned long long)st.pixels_shaded, (unsigned long long)st.vertices_lit,
               (unsigned long long)st.triangles_lit, (unsigned long long)st.kernel_batches,
               (unsigned long long)st.batches_specular, (unsigned long long)st.batches_spot,
               (unsigned long long)st.batches_emissive, st.triangles / (med * 1e3),
               st.fragments / (med * 1e3));
        printf("\"stage_ms\":{\"transform\":%.3f,\"setup\":%.3f,\"raster\":%.3f,\"resolve\":%.3f,"
               "\"shade\":%.3f},",
               smed[0], smed[1], smed[2], smed[3], smed[4]);
        printf("\"thread_ms\":[");
        for (int t = 0; t < desc.threads; t++) {
            double m6[6];
            for (int s = 0; s < 6; s++) m6[s] = median(per_thread[t][s], (int)frames);
            printf("%s{\"transform\":%.3f,\"setup\":%.3f,\"raster\":%.3f,\"resolve\":%.3f,"
                   "\"shade\":%.3f,\"idle\":%.3f}", t ? "," : "", m6[0], m6[1], m6[2], m6[3], m6[4], m6[5]);
        }
        printf("],");
        printf("\"skipped\":{\"instances\":%llu,\"instance_triangles\":%llu,\"outside\":%llu,\"back\":%llu,"
               "\"empty\":%llu,\"nonfinite\":%llu,\"clipped\":%llu,\"bands_empty\":%llu,\"bands\":%llu,"
               "\"specular\":%llu,\"spot\":%llu,\"emission\":%llu},"
               "\"flushes\":%llu,",
               (unsigned long long)st.instances_culled, (unsigned long long)st.triangles_culled,
               (unsigned long long)st.triangles_outside, (unsigned long long)st.triangles_back,
               (unsigned long long)st.triangles_empty, (unsigned long long)st.triangles_nonfinite,
               (unsigned long long)st.triangles_clipped, (unsigned long long)st.bands_empty,
               (unsigned long long)st.bands, (unsigned long long)(st.kernel_batches - st.batches_specular),
               (unsigned long long)(st.kernel_batches - st.batches_spot),
               (unsigned long long)(st.kernel_batches - st.batches_emissive), (unsigned long long)st.flushes);
        printf("\"isa\":\"%s\",\"kernel\":\"%s\",\"threads\":%d,\"peak_rss_mb\":%.1f,\"frame_ms\":[",
               illum_isa_name(st.isa), st.kernel, st.threads, ru.ru_maxrss / 1024.0);
        for (long k = 0; k < frames; k++) printf("%s%.3f", k ? "," : "", ms[k]);
        printf("]}\n");
        free(sorted);
    }
    free(ms);
    for (int s = 0; s < 5; s++) free(stage[s]);
    for (int t = 0; t < desc.threads; t++)
        for (int s = 0; s < 6; s++) free(per_thread[t][s]);
    illum_renderer_destroy(r);
    illum_scene_destroy(scene);
    return status;
}
