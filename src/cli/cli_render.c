/*
 * cli_render — illum render SCENE: one frame (or --orbit N frames) to
 * OpenEXR and a PNG preview; --analytic goes to cli_analytic.c. Each
 * problem is one line on stderr and a non-zero exit status; a failed run
 * leaves no output file.
 *
 * The files are streamed: the renderer's band callback hands each band to
 * the EXR (and PNG) stream, which convert and compress on the workers, so
 * no frame-sized colour plane is kept. --exposure auto needs the whole
 * frame first (the exposure comes from all of it), and so does
 * --no-stream: the frame is rendered, then written. --orbit finishes the
 * files of frame k (streamed: the last chunks, fsync and rename; whole:
 * the write itself, from a copy of the frame) on a thread of its own
 * while frame k + 1 renders.
 */
#include "cli.h"
#include "cli_commands.h"
#include "illum/illum.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char RENDER_USAGE[] =
    "usage: illum render [SCENE] [options]\n"
    "\n"
    "  --mode flat|gouraud|phong   where the model is evaluated (default phong)\n"
    "  --spec phong|blinn          specular model (default phong)\n"
    "  --size WxH                  image size, 1..16384 each (default 1920x1080)\n"
    "  --out FILE.exr              output image (default illum.exr)\n"
    "  --png FILE.png              also write an sRGB preview\n"
    "  --depth                     add a float Z channel (view-space depth)\n"
    "  --float                     32-bit float RGBA instead of half\n"
    "  --compression none|rle|zips|zip|piz\n"
    "                              EXR compression (default zip, deflate level 1)\n"
    "  --no-stream                 render the whole frame, then write it (as\n"
    "                              --exposure auto does) instead of streaming bands\n"
    "  --band-local                hold one band of planes at a time, the scene\n"
    "                              walked once a band (streamed output, no --ssaa)\n"
    "  --no-textures               glTF: the materials' factors alone, no texture\n"
    "  --clamp                     clamp each channel to [0, 1] after exposure\n"
    "  --exposure EV|auto          multiply RGB by 2^EV (auto: 99th percentile to 1)\n"
    "  --precision exact|half|fast lighting kernel accuracy class (default half)\n"
    "  --isa scalar|sse2|avx2|avx512|neon\n"
    "                              force the kernel's instruction set (default: best)\n"
    "  --reference                 double-precision reference path\n"
    "  --analytic                  the exact spheres ray-cast in double (sphere scenes)\n"
    "  --threads N                 worker threads, 1..32 (default: online CPUs)\n"
    "  --ssaa N                    N x N supersampling, 1..8 (default 1)\n"
    "  --arena-records N           triangle records a worker holds before a flush\n"
    "                              (default 262144; from 1024, 256 with --band-local)\n"
    "  --background R,G,B          colour where nothing is drawn (default 0,0,0)\n"
    "  --look-from X,Y,Z           camera position (default: the scene's camera)\n"
    "  --look-at X,Y,Z             point looked at (default: the scene's centre)\n"
    "  --up X,Y,Z                  up direction (default 0,1,0)\n"
    "  --fov DEG                   vertical field of view, perspective\n"
    "  --ortho HEIGHT              orthographic, view HEIGHT units tall\n"
    "  --fit                       the default camera, framing the whole scene\n"
    "  --orbit N                   N frames circling the scene: --out DIR/\n"
    "  --scene N                   glTF: render scene N instead of the default\n"
    "  --camera N                  glTF: use the N-th camera node\n"
    "  -v, --verbose               print the scene, the kernel and per-stage times\n"
    "  -h, --help                  this text\n";
/* The folder of path can take a new file. */
static bool writable_dir(const char *path) {
    char dir[4096];
    const char *slash = strrchr(path, '/');
    if (!slash) return access(".", W_OK | X_OK) == 0;
    size_t n = (size_t)(slash - path);
    if (n >= sizeof dir) return false;
    memcpy(dir, path, n);
    dir[n] = '\0';
    return access(n ? dir : "/", W_OK | X_OK) == 0;
}
/* "X,Y,Z" → three finite floats. */
static bool parse_vec3(const char *s, float out[3]) {
    char buf[128];
    if (!s || strlen(s) >= sizeof buf) return false;
    strcpy(buf, s);
    char *p = buf;
    for (int k = 0; k < 3; k++) {
        char *comma = strchr(p, ',');
        if ((k < 2) != (comma != NULL)) return false;
        if (comma) *comma = '\0';
        if (!cli_parse_float(p, &out[k])) return false;
        p = comma ? comma + 1 : p;
    }
    return true;
}

static float len3(const float v[3]) {
    return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* The eye of a rigid view matrix: −Rᵀ t. */
void cli_camera_eye(const float view[16], float eye[3]) {
    for (int c = 0; c < 3; c++)
        eye[c] = -(view[4 * c] * view[12] + view[4 * c + 1] * view[13] + view[4 * c + 2] * view[14]);
}

/* A camera at eye looking at target, near and far around the scene's
 * bounding sphere as in SHADING.md §5; the projection of base. */
static illum_result aim(const illum_camera *base, const illum_scene_info *si, const float eye[3],
                        const float target[3], const float up[3], illum_camera *cam) {
    *cam = *base;
    illum_result r = illum_camera_look_at(eye, target, up, cam);
    if (r != ILLUM_OK) return r;
    float d[3] = {si->centre[0] - eye[0], si->centre[1] - eye[1], si->centre[2] - eye[2]};
    float delta = len3(d), rho = si->radius;
    cam->znear = delta - 1.5f * rho > 0.001f * delta ? delta - 1.5f * rho : 0.001f * delta;
    if (!(cam->znear > 0.0f)) cam->znear = 0.001f * (rho > 0.0f ? rho : 1.0f);
    cam->zfar = delta + 1.5f * rho;
    if (!(cam->zfar > cam->znear)) cam->zfar = cam->znear * 2.0f + 1.0f;
    return ILLUM_OK;
}

int cli_render_camera(illum_scene *scene, const cli_camera_opts *c, float aspect) {
    if (c->fit) illum_scene_clear_camera(scene);
    illum_scene_info si;
    illum_scene_get_info(scene, &si);
    illum_camera cam;
    illum_scene_get_camera(scene, aspect, &cam);
    if (c->has_from || c->has_at || c->has_up) {
        float eye[3], at[3], up[3] = {0.0f, 1.0f, 0.0f};
        cli_camera_eye(cam.view, eye);
        memcpy(at, si.centre, sizeof at);
        if (c->has_from) memcpy(eye, c->from, sizeof eye);
        if (c->has_at) memcpy(at, c->at, sizeof at);
        if (c->has_up) memcpy(up, c->up, sizeof up);
        if (aim(&cam, &si, eye, at, up, &cam) != ILLUM_OK) {
            fprintf(stderr, "illum: error: --look-from, --look-at and --up give no view direction "
                            "(eye on the target, or up along the view)\n");
            return 2;
        }
    }
    if (c->fov_deg > 0.0f) {
        cam.projection = ILLUM_PROJECTION_PERSPECTIVE;
        cam.yfov = c->fov_deg * (float)(3.14159265358979323846 / 180.0);
    }
    if (c->ortho_height > 0.0f) {
        cam.projection = ILLUM_PROJECTION_ORTHOGRAPHIC;
        cam.ymag = 0.5f * c->ortho_height;
        if (cam.zfar == 0.0f) cam.zfar = cam.znear + 4.0f * si.radius;
    }
    if (c->fit && !c->has_from && !c->has_at && !c->has_up && c->fov_deg == 0.0f && c->ortho_height == 0.0f)
        return 0; /* the default camera itself */
    if (illum_scene_set_camera(scene, &cam) != ILLUM_OK) {
        fprintf(stderr, "illum: error: the camera options give no valid camera\n");
        return 2;
    }
    return 0;
}

static int bad(const char *what, const char *value) {
    fprintf(stderr, "illum: error: %s%s%s (illum render --help)\n", what, value ? ": " : "",
            value ? value : "");
    return 2;
}

int cli_render_option(int argc, char **argv, int *i, cli_render_opts *o) {
    const char *a = argv[*i];
    const char *v = *i + 1 < argc ? argv[*i + 1] : NULL;
    if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) {
        o->verbose = true;
    } else if (!strcmp(a, "--depth")) {
        o->desc.depth = o->output.depth = true;
    } else if (!strcmp(a, "--float")) {
        o->output.float32 = true;
    } else if (!strcmp(a, "--clamp")) {
        o->output.clamp = true;
    } else if (!strcmp(a, "--reference")) {
        o->desc.reference = true;
    } else if (!strcmp(a, "--fit")) {
        o->cam.fit = true;
    } else if (!strcmp(a, "--analytic")) { /* issue 6: cli_analytic.c */
        o->analytic = true;
    } else if (!strcmp(a, "--no-stream")) {
        o->no_stream = true;
    } else if (!strcmp(a, "--band-local")) {
        o->desc.band_local = true;
    } else if (!strcmp(a, "--no-textures")) {
        o->no_textures = true;
    } else if (a[0] == '-' && a[1] == '-') {
        /* every other option takes a value */
        if (!v) return bad("missing value for", a);
        int known = cli_renderer_option("render", a, v, &o->desc);
        if (known < 0) return 2;
        if (known) {
            /* a renderer option, parsed */
        } else if (!strcmp(a, "--out")) {
            o->out = v;
        } else if (!strcmp(a, "--png")) {
            o->png = v;
        } else if (!strcmp(a, "--compression")) {
            o->output.compression = illum_compression_parse(v);
            if (o->output.compression == ILLUM_COMPRESSION_COUNT)
                return bad("--compression takes none, rle, zips, zip or piz", v);
        } else if (!strcmp(a, "--exposure")) {
            if (!strcmp(v, "auto")) o->auto_exposure = true;
            else if (!cli_parse_float(v, &o->output.exposure) || fabsf(o->output.exposure) > 1000.0f)
                return bad("--exposure takes a number of stops (|EV| <= 1000) or auto", v);
        } else if (!strcmp(a, "--background")) {
            if (!parse_vec3(v, o->desc.background)) return bad("--background takes R,G,B", v);
        } else if (!strcmp(a, "--look-from")) {
            if (!parse_vec3(v, o->cam.from)) return bad("--look-from takes X,Y,Z", v);
            o->cam.has_from = true;
        } else if (!strcmp(a, "--look-at")) {
            if (!parse_vec3(v, o->cam.at)) return bad("--look-at takes X,Y,Z", v);
            o->cam.has_at = true;
        } else if (!strcmp(a, "--up")) {
            if (!parse_vec3(v, o->cam.up) || len3(o->cam.up) == 0.0f) return bad("--up takes X,Y,Z, not zero", v);
            o->cam.has_up = true;
        } else if (!strcmp(a, "--fov")) {
            if (!cli_parse_float(v, &o->cam.fov_deg) || !(o->cam.fov_deg > 0.0f && o->cam.fov_deg < 180.0f))
                return bad("--fov takes degrees between 0 and 180", v);
        } else if (!strcmp(a, "--ortho")) {
            if (!cli_parse_float(v, &o->cam.ortho_height) || !(o->cam.ortho_height > 0.0f))
                return bad("--ortho takes the view height, > 0", v);
        } else if (!strcmp(a, "--orbit")) {
            if (!cli_parse_int(v, 1, 100000, &o->orbit)) return bad("--orbit takes a frame count, 1 to 100000", v);
        } else if (!strcmp(a, "--scene")) {
            if (!cli_parse_int(v, 0, 1000000, &o->scene_index)) return bad("--scene takes an index", v);
            o->scene_index++;
        } else if (!strcmp(a, "--camera")) {
            if (!cli_parse_int(v, 0, 1000000, &o->camera_index)) return bad("--camera takes an index", v);
            o->camera_index++;
        } else {
            return 0;
        }
        ++*i;
    } else if (a[0] == '-') {
        return 0;
    } else if (!o->scene) {
        o->scene = a;
    } else {
        return bad("more than one scene given", a);
    }
    return 1;
}

/* Parses argv into o; returns 0, or the exit status for an error (or −1 for --help). */
static int parse_render(int argc, char **argv, cli_render_opts *o) {
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(RENDER_USAGE, stdout);
            return -1;
        }
        int known = cli_render_option(argc, argv, &i, o);
        if (known == 0) return bad("unknown option", a);
        if (known != 1) return known;
    }
    if (o->orbit) {
        if (o->png) return bad("--orbit writes EXR frames only; --png does not apply", o->png);
        if (!cli_ends_with(o->out, "/")) return bad("--orbit needs --out DIR/ (a folder, ending in /)", o->out);
        return 0;
    }
    if (!cli_ends_with(o->out, ".exr")) return bad("--out must name a .exr file", o->out);
    if (o->png && !cli_ends_with(o->png, ".png")) return bad("--png must name a .png file", o->png);
    return 0;
}

/* ---- Output: streams or the whole frame ----------------------------------- */

/* The renderer's band callback: the current frame's streams (set between
 * frames, while no band is delivered). */
typedef struct sinks {
    illum_image_stream *exr, *png;
} sinks;

static void to_sinks(void *user, const illum_image *band, int y0, int y1) {
    sinks *s = user;
    if (s->exr) illum_image_stream_band(s->exr, band, y0, y1);
    if (s->png) illum_image_stream_band(s->png, band, y0, y1);
}

/* The files are streamed unless the whole frame is needed first. */
static bool streaming(const cli_render_opts *o) {
    return !o->auto_exposure && !o->no_stream;
}

/* The streams of one frame: both (or the EXR alone) or none. */
static illum_result open_sinks(const char *exr, const char *png, int w, int h,
                               const illum_output_options *out, sinks *s) {
    *s = (sinks){0};
    illum_result r = illum_image_stream_open_exr(exr, w, h, out, &s->exr);
    if (r == ILLUM_OK && png && (r = illum_image_stream_open_png(png, w, h, out, &s->png)) != ILLUM_OK) {
        illum_image_stream_discard(s->exr);
        s->exr = NULL;
    }
    return r;
}

/* Commits both, or neither: a PNG that fails removes the EXR. */
static illum_result close_sinks(sinks *s, const char *exr) {
    illum_result r = illum_image_stream_close(s->exr);
    if (r != ILLUM_OK) illum_image_stream_discard(s->png);
    else if (s->png && (r = illum_image_stream_close(s->png)) != ILLUM_OK) remove(exr);
    *s = (sinks){0};
    return r;
}

static void discard_sinks(sinks *s) {
    illum_image_stream_discard(s->exr);
    illum_image_stream_discard(s->png);
    *s = (sinks){0};
}

/* The whole frame to its files (auto exposure first when asked). */
static illum_result write_whole(const illum_image *img, const char *exr, const char *png,
                                illum_output_options out, bool auto_exposure) {
    if (auto_exposure) out.exposure = illum_image_auto_exposure(img);
    illum_result r = illum_image_write_exr(img, exr, &out);
    if (r == ILLUM_OK && png && (r = illum_image_write_png(img, png, &out)) != ILLUM_OK) remove(exr);
    return r;
}

/* What the thread of --orbit does for frame k while k + 1 renders: close
 * its streams, or write its copy of the frame. */
typedef struct finisher {
    pthread_t thread;
    bool running;
    char path[4200];
    sinks streams;        /* streamed */
    illum_image copy;     /* whole: the frame (rgba, depth owned) */
    size_t capacity;      /* floats of copy's planes */
    illum_output_options out;
    bool auto_exposure;
    cli_log_state log;    /* its own: the main thread logs meanwhile */
    illum_result result;
} finisher;

static void *finish_frame(void *arg) {
    finisher *f = arg;
    f->result = f->streams.exr ? close_sinks(&f->streams, f->path)
                               : write_whole(&f->copy, f->path, NULL, f->out, f->auto_exposure);
    return NULL;
}

/* Waits for the previous frame's files; false when they failed. */
static bool finisher_join(finisher *f) {
    if (!f->running) return true;
    pthread_join(f->thread, NULL);
    f->running = false;
    if (f->result != ILLUM_OK && !f->log.errors)
        fprintf(stderr, "\nillum: error: %s: %s\n", f->path, illum_result_str(f->result));
    return f->result == ILLUM_OK;
}

/* Copies the frame into f (whole mode), reusing its planes: the frames
 * of one orbit have one size, and Z or not. */
static bool finisher_copy(finisher *f, const illum_image *img) {
    size_t n = (size_t)img->width * (size_t)img->height;
    if (f->capacity < n) {
        free((void *)f->copy.rgba), free((void *)f->copy.depth);
        f->copy.rgba = malloc(n * 4 * sizeof(float));
        f->copy.depth = img->depth ? malloc(n * sizeof(float)) : NULL;
        f->capacity = f->copy.rgba && (f->copy.depth || !img->depth) ? n : 0;
        if (!f->capacity) return false;
    }
    memcpy((void *)f->copy.rgba, img->rgba, n * 4 * sizeof(float));
    if (img->depth) memcpy((void *)f->copy.depth, img->depth, n * sizeof(float));
    f->copy.width = img->width, f->copy.height = img->height;
    return true;
}

static bool finisher_start(finisher *f) {
    f->log.errors = 0;
    f->out.logger = cli_logger(&f->log);
    f->running = pthread_create(&f->thread, NULL, finish_frame, f) == 0;
    if (!f->running) finish_frame(f); /* no thread: here and now */
    return f->running || f->result == ILLUM_OK;
}

static int cmp_ms(const void *a, const void *b);

/* --orbit N: N frames with the camera circling the vertical axis through
 * the scene's centre, at its distance and height, looking at the centre;
 * DIR/frame-0000.exr …, a progress bar on stderr, the time per frame.
 * Frame k's files are finished by a thread while frame k + 1 renders. */
static int render_orbit(const cli_render_opts *o, illum_scene *scene, illum_renderer *r, sinks *cur) {
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", o->out);
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "illum: error: %s: cannot make the folder (%s)\n", dir, strerror(errno));
        return 1;
    }
    illum_renderer_desc d = o->desc;
    illum_renderer_desc_defaults(&d);
    illum_scene_info si;
    illum_scene_get_info(scene, &si);
    illum_camera base;
    illum_scene_get_camera(scene, (float)d.width / (float)d.height, &base);
    float eye[3];
    cli_camera_eye(base.view, eye);
    float rel[3] = {eye[0] - si.centre[0], eye[1] - si.centre[1], eye[2] - si.centre[2]};
    float radius = sqrtf(rel[0] * rel[0] + rel[2] * rel[2]), phase = atan2f(rel[0], rel[2]);
    if (radius == 0.0f) radius = len3(rel) > 0.0f ? len3(rel) : 1.0f;
    double *ms = malloc(sizeof(double) * (size_t)o->orbit), total = 0.0, t_start = cli_now_ms();
    /* two, in turn: frame k's finishes while frame k + 1's is filled */
    finisher *fin = calloc(2, sizeof *fin);
    if (!ms || !fin) {
        free(ms), free(fin);
        return 1;
    }
    int status = 0;
    for (long k = 0; k < o->orbit && status == 0; k++) {
        finisher *f = &fin[k % 2], *prev = &fin[(k + 1) % 2];
        float a = phase + 2.0f * (float)3.14159265358979323846 * (float)k / (float)o->orbit;
        float at_eye[3] = {si.centre[0] + radius * sinf(a), eye[1], si.centre[2] + radius * cosf(a)};
        illum_camera cam;
        if (aim(&base, &si, at_eye, si.centre, NULL, &cam) != ILLUM_OK ||
            illum_scene_set_camera(scene, &cam) != ILLUM_OK) {
            fprintf(stderr, "illum: error: frame %ld: no camera (the eye is on the axis)\n", k);
            status = 1;
            break;
        }
        snprintf(f->path, sizeof f->path, "%sframe-%04ld.exr", dir, k);
        f->out = o->output;
        f->auto_exposure = o->auto_exposure;
        f->log = (cli_log_state){.verbose = o->verbose};
        f->out.logger = cli_logger(&f->log);
        illum_result res = ILLUM_OK;
        if (streaming(o)) res = open_sinks(f->path, NULL, d.width, d.height, &f->out, cur);
        double t0 = cli_now_ms();
        if (res == ILLUM_OK) res = illum_render(r, scene);
        ms[k] = cli_now_ms() - t0;
        total += ms[k];
        if (!finisher_join(prev)) status = 1;
        if (res == ILLUM_OK && status == 0) {
            if (streaming(o)) {
                f->streams = *cur;
                *cur = (sinks){0};
            } else {
                illum_image img;
                illum_renderer_image(r, &img);
                if (!finisher_copy(f, &img)) res = ILLUM_OUT_OF_MEMORY;
            }
        }
        if (res == ILLUM_OK && status == 0 && !finisher_start(f)) status = 1;
        if (res != ILLUM_OK) {
            fprintf(stderr, "\nillum: error: %s: %s\n", f->path, illum_result_str(res));
            status = 1;
        }
        discard_sinks(cur); /* what a failed frame left open */
        int done = (int)(40 * (k + 1) / o->orbit);
        fprintf(stderr, "\rillum: orbit [%.*s%*s] %ld/%ld", done, "########################################",
                40 - done, "", k + 1, o->orbit);
    }
    for (int i = 0; i < 2; i++) {
        if (!finisher_join(&fin[i])) status = 1;
        free((void *)fin[i].copy.rgba), free((void *)fin[i].copy.depth);
    }
    fputc('\n', stderr);
    if (status == 0) {
        qsort(ms, (size_t)o->orbit, sizeof *ms, cmp_ms);
        printf("%s: %ld frames, %.1f ms a frame (median), %.1f ms (mean), %.2f s in all with the "
               "files\n", dir, o->orbit, ms[o->orbit / 2], total / (double)o->orbit,
               (cli_now_ms() - t_start) / 1e3);
    }
    free(ms);
    free(fin);
    return status;
}

static int cmp_ms(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int cli_render(int argc, char **argv) {
    cli_render_opts o = {.scene = NULL, .out = "illum.exr"};
    int status = parse_render(argc, argv, &o);
    if (status) return status < 0 ? 0 : status;
    if (!o.scene) o.scene = "spheres-64";
    const char *outputs[2] = {o.orbit ? NULL : o.out, o.png};
    for (int i = 0; i < 2; i++)
        if (outputs[i] && !writable_dir(outputs[i])) {
            fprintf(stderr, "illum: error: %s: cannot write there (%s)\n", outputs[i], strerror(errno));
            return 1;
        }

    illum_scene *scene = cli_load_scene(o.scene, (unsigned)o.scene_index, (unsigned)o.camera_index,
                                        !o.no_textures, o.verbose);
    if (!scene) return 1;
    {
        illum_renderer_desc d = o.desc;
        illum_renderer_desc_defaults(&d);
        if ((status = cli_render_camera(scene, &o.cam, (float)d.width / (float)d.height)) != 0) {
            illum_scene_destroy(scene);
            return status;
        }
    }
    if (o.analytic) { /* issue 6: the analytic spheres instead of the rasteriser, same camera */
        status = cli_render_analytic(scene, o.scene, &o.desc, &o.output, o.auto_exposure, o.out,
                                     o.png, o.verbose);
        illum_scene_destroy(scene);
        return status;
    }
    cli_log_state state = {.verbose = o.verbose};
    o.desc.logger = cli_logger(&state);
    o.output.logger = o.desc.logger;
    sinks cur = {0};
    if (o.desc.band_local && !streaming(&o)) {
        fprintf(stderr, "illum: error: --band-local needs streamed output (not with --no-stream or "
                        "--exposure auto) (illum render --help)\n");
        illum_scene_destroy(scene);
        return 2;
    }
    if (streaming(&o)) {
        o.desc.band_fn = to_sinks;
        o.desc.band_user = &cur;
    }
    illum_renderer *r = NULL;
    illum_result res = illum_renderer_create(&o.desc, &r);
    if (res == ILLUM_OK && o.orbit) {
        status = render_orbit(&o, scene, r, &cur);
        illum_renderer_destroy(r);
        illum_scene_destroy(scene);
        return status;
    }
    illum_renderer_desc d = o.desc;
    illum_renderer_desc_defaults(&d);
    if (res == ILLUM_OK && streaming(&o)) res = open_sinks(o.out, o.png, d.width, d.height, &o.output, &cur);
    double t_frame = cli_now_ms();
    if (res == ILLUM_OK) res = illum_render(r, scene);
    t_frame = cli_now_ms() - t_frame;
    if (res != ILLUM_OK) {
        if (!state.errors)
            fprintf(stderr, "illum: error: %s: render failed (%s)\n", o.scene, illum_result_str(res));
        discard_sinks(&cur);
        illum_renderer_destroy(r);
        illum_scene_destroy(scene);
        return 1;
    }
    illum_image img;
    illum_renderer_image(r, &img);
    if (o.auto_exposure) o.output.exposure = illum_image_auto_exposure(&img);
    double t = cli_now_ms();
    res = streaming(&o) ? close_sinks(&cur, o.out) : write_whole(&img, o.out, o.png, o.output, false);
    double t_write = cli_now_ms() - t;
    status = res == ILLUM_OK ? 0 : 1;
    if (res != ILLUM_OK) {
        if (!state.errors)
            fprintf(stderr, "illum: error: writing the image failed (%s)\n", illum_result_str(res));
    } else {
        illum_stats st;
        illum_renderer_stats(r, &st);
        printf("%s: %s %dx%d %s, %.1f ms%s%s\n", o.out, o.scene, d.width, d.height,
               illum_shading_name(d.shading), st.total_ms, o.png ? ", preview " : "", o.png ? o.png : "");
        if (o.verbose) {
            illum_scene_info si;
            illum_scene_get_info(scene, &si);
            printf("  scene: %u meshes, %llu triangles, %u materials, %u lights%s\n", si.meshes,
                   (unsigned long long)si.triangles, si.materials, si.lights,
                   si.has_camera ? ", camera" : ", default camera");
            printf("  kernel: %s (isa %s)%s\n", st.kernel, illum_isa_name(st.isa),
                   d.reference ? ", reference path" : "");
            printf("  triangles %llu, front %llu, fragments %llu, covered %llu, shaded %llu, "
                   "vertices lit %llu, triangles lit %llu\n",
                   (unsigned long long)st.triangles, (unsigned long long)st.triangles_front,
                   (unsigned long long)st.fragments, (unsigned long long)st.pixels_covered,
                   (unsigned long long)st.pixels_shaded, (unsigned long long)st.vertices_lit,
                   (unsigned long long)st.triangles_lit);
            printf("  kernel batches %llu: specular in %llu (skipped in %llu), spot code in %llu "
                   "(skipped in %llu), emission in %llu (skipped in %llu)\n",
                   (unsigned long long)st.kernel_batches, (unsigned long long)st.batches_specular,
                   (unsigned long long)(st.kernel_batches - st.batches_specular),
                   (unsigned long long)st.batches_spot,
                   (unsigned long long)(st.kernel_batches - st.batches_spot),
                   (unsigned long long)st.batches_emissive,
                   (unsigned long long)(st.kernel_batches - st.batches_emissive));
            printf("  skipped: %llu instances (%llu triangles) outside the frustum, %llu outside a "
                   "plane, %llu back faces, %llu empty, %llu non-finite; %llu clipped; %llu of "
                   "%llu bands empty; %llu flushes\n",
                   (unsigned long long)st.instances_culled, (unsigned long long)st.triangles_culled,
                   (unsigned long long)st.triangles_outside, (unsigned long long)st.triangles_back,
                   (unsigned long long)st.triangles_empty, (unsigned long long)st.triangles_nonfinite,
                   (unsigned long long)st.triangles_clipped, (unsigned long long)st.bands_empty,
                   (unsigned long long)st.bands, (unsigned long long)st.flushes);
            illum_footprint fp;
            if (illum_renderer_footprint(&o.desc, scene, &fp) == ILLUM_OK)
                printf("  memory %zu bytes (illum_renderer_footprint): %zu a pixel, %zu records of "
                       "%zu, %zu vertices of %zu, %zu fixed\n",
                       fp.total, fp.bytes_per_pixel, fp.records, fp.bytes_per_record, fp.vertices,
                       fp.bytes_per_vertex, fp.fixed);
            printf("  ms (%d threads): transform %.2f, setup %.2f, raster %.2f, resolve %.2f, "
                   "shade %.2f, write %.2f; exposure %+.3f EV\n",
                   st.threads, st.transform_ms, st.setup_ms, st.raster_ms, st.resolve_ms,
                   st.shade_ms, t_write, o.output.exposure);
            printf("  output: %s, %s EXR; frame %.2f ms (wall, illum_render%s), then %.2f ms %s\n",
                   streaming(&o) ? "streamed" : "whole frame",
                   illum_compression_name(o.output.compression ? o.output.compression
                                                               : ILLUM_COMPRESSION_ZIP),
                   t_frame, streaming(&o) ? ", the bands converted and compressed inside" : "",
                   t_write, streaming(&o) ? "to finish the files" : "to write them");
        }
    }
    illum_renderer_destroy(r);
    illum_scene_destroy(scene);
    return status;
}
