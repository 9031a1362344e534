/*
 * cli_view — `illum view SCENE [render options]` (issue 17): a window
 * (SDL2) that renders the scene continuously, to compare the shading
 * modes live. The camera orbits, dollies and pans with the mouse; keys
 * switch mode, specular model, precision class, ISA, SSAA, threads and
 * exposure; the window splits into two sides, each with its own settings,
 * at a divider that the mouse drags; a side can show its error against a
 * reference (the analytic spheres for a scene of spheres, else the
 * reference path in Phong) as the heatmap of `illum compare`, with its
 * legend and figures; S saves what is shown. --script FILE feeds the same
 * event handler from a file (keys, drags, wheel, resize, waits, saves), so
 * that it can be tested headless and drive demos.
 *
 * in:  the scene and the options of illum render (cli_render_option), the
 *      events of the window and of the script
 * out: the window; on S, each side's image as float EXR (linear, as the
 *      renderer gave it) and what is shown as PNG, with a line on stdout
 *      for each file giving the `illum render` command that writes the same
 *      EXR (and, when the PNG shows one side's image alone, the same PNG)
 *      and, under an overlay, the figures `illum compare` prints for the
 *      pair
 *
 * Invariants: a side's frame is illum_render on a renderer of the
 * window's size with its settings, on the scene with the camera that
 * cli_render_camera makes from the options printed for it, exactly as
 * `illum render` does; the frame time shown is illum_render's alone —
 * the display conversion (illum_image_convert: exposure, sRGB, 8 bits),
 * the overlay and the text run after it, on the renderer's output, and
 * the conversion only when what a side shows changed. Only this file
 * includes SDL: the libraries never link it.
 */
#include "SDL.h"
#include "cli.h"
#include "cli_commands.h"
#include "tools/analytic.h"
#include "tools/compare.h"
#include "tools/sheet.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char USAGE[] =
    "usage: illum view [SCENE] [options]\n"
    "\n"
    "A window that renders SCENE continuously (the options of illum render:\n"
    "--mode, --spec, --precision, --isa, --threads, --ssaa, --size (the window,\n"
    "default 1280x720), --exposure, --background, the camera options, --scene,\n"
    "--camera; illum render --help).\n"
    "\n"
    "  --script FILE     drive the window from FILE, one command a line:\n"
    "                    key K... | drag left|right X0 Y0 X1 Y1 [FRAMES] |\n"
    "                    wheel N | resize W H | wait N | save | quit\n"
    "  --frames N        quit after N frames\n"
    "  --out DIR/        folder of the saved images (default: the current one)\n"
    "  -h, --help        this text\n"
    "\n"
    "Mouse: left drag orbits around the scene, the wheel dollies, right drag pans,\n"
    "a left drag on the divider moves it. Keys: 1 flat, 2 Gouraud, 3 Phong,\n"
    "0 reference path; B Phong/Blinn-Phong; P precision; I ISA; X SSAA;\n"
    "T threads; + - exposure, A auto exposure; F fit, R reset the camera;\n"
    "V split, Tab the other side, E error overlay; S save; U numbers; H help;\n"
    "Q or Esc quit. Headless: SDL_VIDEODRIVER=offscreen.\n";

enum { LEFT, RIGHT, SIDES };
#define MEDIAN_FRAMES 31 /* the frame times a median is taken over */
#define BAND_ROWS 64      /* rows the display converts at a time */
#define DIVIDER_GRAB 4    /* pixels either side of the divider that grab it */
#define EV_STEP 0.5f
#define MAX_SSAA 4
#define STATUS_FRAMES 90
static const double PI = 3.14159265358979323846;

static const uint8_t INK[3] = {235, 235, 235}, DIM[3] = {160, 160, 160}, BG[3] = {24, 24, 24},
                     ACTIVE[3] = {255, 214, 80}, LINE[3] = {200, 200, 200};

/* One side of the window: its renderer's settings, the renderer, its
 * frame times, and its error overlay (the reference and the heatmap,
 * computed when the overlay is on and the image or the reference changed). */
typedef struct view_side {
    illum_renderer_desc desc, good; /* wanted; the last that made a renderer */
    illum_renderer *r;              /* NULL: to be made (settings or size changed) */
    unsigned gen;                   /* counts the renderers made: an image's identity with the camera's */
    illum_stats st;
    double ms[MEDIAN_FRAMES], last_ms;
    int n_ms;
    bool overlay;
    illum_image ref; /* owned; valid for the key below */
    unsigned ref_cam;
    int ref_w, ref_h, ref_ssaa;
    illum_specular ref_spec;
    bool heat_valid;
    unsigned heat_gen, heat_cam;
    compare_result cmp;
    sheet_canvas heat;
} view_side;

/* A script, expanded into the events it makes and the frames between. */
typedef enum op_kind { OP_EVENT, OP_FRAME, OP_RESIZE, OP_QUIT } op_kind;
typedef struct script_op {
    op_kind kind;
    SDL_Event ev;
    int w, h;
} script_op;

/* What the sides' pictures depend on: a frame with the same key shows the
 * same pixels (the images are deterministic), so it converts nothing. */
typedef struct display_key {
    bool valid, split;
    int width, height, divider;
    float ev;
    unsigned cam, gen[SIDES];
    bool heat[SIDES];
} display_key;

typedef struct view {
    cli_render_opts opts;
    const char *out_dir;
    illum_scene *scene;
    illum_scene_info si;
    bool had_camera;     /* the scene's own camera, to reset to */
    illum_camera camera0;
    bool analytic;       /* every mesh a sphere: the overlay's reference is analytic */
    int width, height;
    /* the camera: the options as given until the mouse moves it; then an
     * orbit of yaw, pitch and distance around target, +Y up */
    bool custom, ortho;
    float target[3], yaw, pitch, dist, ortho_height, yfov;
    bool cam_dirty;
    unsigned cam_gen;
    float ev;
    bool auto_ev;
    bool split, hud, help;
    int divider, active, drag, drag_button;
    view_side side[SIDES];
    illum_isa isa[ILLUM_ISA_COUNT];
    int isas, max_threads;
    bool save_pending, quit, failed;
    char status[256];
    int status_frames;
    long frames, frame_limit;
    double display_ms, display_total_ms; /* the window's own work: compose, text, present */
    script_op *ops;
    size_t nops, next_op;
    /* display */
    SDL_Window *win;
    sheet_canvas canvas; /* what the window shows */
    sheet_canvas images; /* the sides' pictures under the text, kept while shown_key holds */
    display_key shown_key;
    uint8_t *band;
    cli_log_state log_state;
    illum_logger log;
} view;

enum { DRAG_NONE, DRAG_ORBIT, DRAG_PAN, DRAG_DIVIDER };

static int bad(const char *what, const char *value) {
    fprintf(stderr, "illum: error: %s%s%s (illum view --help)\n", what, value ? ": " : "",
            value ? value : "");
    return 2;
}

/* A line at the bottom of the window for a while, and on stderr. */
static void status(view *v, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->status, sizeof v->status, fmt, ap);
    va_end(ap);
    v->status_frames = STATUS_FRAMES;
    fprintf(stderr, "illum view: %s\n", v->status);
}

/* ---- Script ------------------------------------------------------------- */

static bool push_op(view *v, script_op op) {
    if (v->nops % 256 == 0) {
        script_op *p = realloc(v->ops, (v->nops + 256) * sizeof *p);
        if (!p) return false;
        v->ops = p;
    }
    v->ops[v->nops++] = op;
    return true;
}

static bool push_event(view *v, SDL_Event ev) {
    return push_op(v, (script_op){.kind = OP_EVENT, .ev = ev});
}

/* The key a script names: one character, or tab, escape, plus, minus, space. */
static SDL_Keycode key_named(const char *name) {
    static const struct {
        const char *name;
        SDL_Keycode key;
    } named[] = {{"tab", SDLK_TAB}, {"escape", SDLK_ESCAPE}, {"esc", SDLK_ESCAPE},
                 {"plus", SDLK_PLUS}, {"minus", SDLK_MINUS}, {"space", SDLK_SPACE}};
    for (size_t k = 0; k < sizeof named / sizeof named[0]; k++)
        if (!strcmp(name, named[k].name)) return named[k].key;
    if (name[0] > ' ' && name[0] < 127 && !name[1])
        return (SDL_Keycode)(name[0] >= 'A' && name[0] <= 'Z' ? name[0] - 'A' + 'a' : name[0]);
    return SDLK_UNKNOWN;
}

static bool fail(const char **why, const char *message) {
    *why = message;
    return false;
}

/* Expands one line of the script into ops; false with *why set on a bad line. */
static bool script_line(view *v, char *line, const char **why) {
    char *tok[8];
    int n = 0;
    for (char *t = strtok(line, " \t\r\n"); t && n < 8; t = strtok(NULL, " \t\r\n")) {
        if (t[0] == '#') break;
        tok[n++] = t;
    }
    if (n == 0) return true;
    long a[5];
    *why = "out of memory";
    if (!strcmp(tok[0], "key")) {
        if (n < 2) return fail(why, "key needs a key name");
        for (int k = 1; k < n; k++) {
            SDL_Keycode key = key_named(tok[k]);
            if (key == SDLK_UNKNOWN) return fail(why, "unknown key name");
            SDL_Event ev = {.key = {.type = SDL_KEYDOWN, .state = SDL_PRESSED, .keysym = {.sym = key}}};
            if (!push_event(v, ev)) return false;
        }
    } else if (!strcmp(tok[0], "drag")) {
        bool left = n >= 2 && !strcmp(tok[1], "left"), right = n >= 2 && !strcmp(tok[1], "right");
        a[4] = 1;
        if (!(left || right) || (n != 6 && n != 7)) return fail(why, "drag takes left|right X0 Y0 X1 Y1 [FRAMES]");
        for (int k = 0; k < n - 2; k++)
            if (!cli_parse_int(tok[2 + k], k < 4 ? -16384 : 1, k < 4 ? 16384 : 100000, &a[k]))
                return fail(why, "drag takes whole numbers (FRAMES >= 1)");
        Uint8 button = left ? SDL_BUTTON_LEFT : SDL_BUTTON_RIGHT;
        SDL_Event down = {.button = {.type = SDL_MOUSEBUTTONDOWN, .button = button, .state = SDL_PRESSED,
                                     .clicks = 1, .x = (int)a[0], .y = (int)a[1]}};
        if (!push_event(v, down)) return false;
        int px = (int)a[0], py = (int)a[1];
        for (long k = 1; k <= a[4]; k++) {
            int x = (int)(a[0] + (a[2] - a[0]) * k / a[4]), y = (int)(a[1] + (a[3] - a[1]) * k / a[4]);
            SDL_Event mv = {.motion = {.type = SDL_MOUSEMOTION, .state = SDL_BUTTON(button), .x = x, .y = y,
                                       .xrel = x - px, .yrel = y - py}};
            px = x, py = y;
            if (!push_event(v, mv)) return false;
            if (k < a[4] && !push_op(v, (script_op){.kind = OP_FRAME})) return false;
        }
        SDL_Event up = {.button = {.type = SDL_MOUSEBUTTONUP, .button = button, .state = SDL_RELEASED,
                                   .clicks = 1, .x = px, .y = py}};
        if (!push_event(v, up)) return false;
    } else if (!strcmp(tok[0], "wheel")) {
        if (n != 2 || !cli_parse_int(tok[1], -1000, 1000, &a[0])) return fail(why, "wheel takes a click count");
        SDL_Event ev = {.wheel = {.type = SDL_MOUSEWHEEL, .y = (Sint32)a[0]}};
        if (!push_event(v, ev)) return false;
    } else if (!strcmp(tok[0], "resize")) {
        if (n != 3 || !cli_parse_int(tok[1], 16, 16384, &a[0]) || !cli_parse_int(tok[2], 16, 16384, &a[1]))
            return fail(why, "resize takes W H, 16 to 16384 each");
        if (!push_op(v, (script_op){.kind = OP_RESIZE, .w = (int)a[0], .h = (int)a[1]})) return false;
    } else if (!strcmp(tok[0], "wait")) {
        if (n != 2 || !cli_parse_int(tok[1], 0, 1000000, &a[0])) return fail(why, "wait takes a frame count");
        for (long k = 0; k < a[0]; k++)
            if (!push_op(v, (script_op){.kind = OP_FRAME})) return false;
    } else if (!strcmp(tok[0], "save")) {
        /* the S key, then the frame it saves */
        SDL_Event ev = {.key = {.type = SDL_KEYDOWN, .state = SDL_PRESSED, .keysym = {.sym = SDLK_s}}};
        if (n != 1 || !push_event(v, ev) || !push_op(v, (script_op){.kind = OP_FRAME}))
            return fail(why, n != 1 ? "save takes nothing" : "out of memory");
    } else if (!strcmp(tok[0], "quit")) {
        if (n != 1 || !push_op(v, (script_op){.kind = OP_QUIT}))
            return fail(why, n != 1 ? "quit takes nothing" : "out of memory");
    } else {
        return fail(why, "unknown command (key, drag, wheel, resize, wait, save, quit)");
    }
    return true;
}

static int load_script(view *v, const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "illum: error: %s: cannot read the script (%s)\n", path, strerror(errno));
        return 2;
    }
    char line[1024];
    int no = 0;
    while (fgets(line, sizeof line, f)) {
        no++;
        const char *why = NULL;
        if (!script_line(v, line, &why)) {
            fprintf(stderr, "illum: error: %s:%d: %s\n", path, no, why);
            fclose(f);
            return 2;
        }
    }
    fclose(f);
    return 0;
}

/* ---- Camera ------------------------------------------------------------- */

static float aspect(const view *v) {
    return (float)v->width / (float)v->height;
}

/* The eye of the orbit. */
static void orbit_eye(const view *v, float eye[3]) {
    float cp = cosf(v->pitch);
    eye[0] = v->target[0] + v->dist * cp * sinf(v->yaw);
    eye[1] = v->target[1] + v->dist * sinf(v->pitch);
    eye[2] = v->target[2] + v->dist * cp * cosf(v->yaw);
}

/* The camera options that make the current camera: the ones given, until
 * the mouse takes over; then the eye, target and +Y up of the orbit. */
static void camera_opts(const view *v, cli_camera_opts *c) {
    *c = v->opts.cam;
    if (!v->custom) return;
    c->has_from = c->has_at = c->has_up = true;
    orbit_eye(v, c->from);
    memcpy(c->at, v->target, sizeof c->at);
    c->up[0] = 0.0f, c->up[1] = 1.0f, c->up[2] = 0.0f;
    if (v->ortho) c->ortho_height = v->ortho_height;
}

/* The scene's camera as loaded, then the camera options: what illum
 * render does to a scene it has just loaded. */
static int apply_camera(view *v) {
    if (v->had_camera) illum_scene_set_camera(v->scene, &v->camera0);
    else illum_scene_clear_camera(v->scene);
    cli_camera_opts c;
    camera_opts(v, &c);
    v->cam_dirty = false;
    v->cam_gen++;
    return cli_render_camera(v->scene, &c, aspect(v));
}

static const float PITCH_MAX = 1.553343f; /* 89° */

/* The orbit that the current camera is: target on its axis, level with
 * the scene's centre (its nearest point to it). */
static void take_camera(view *v) {
    if (v->custom) return;
    if (v->cam_dirty) apply_camera(v); /* the camera as shown */
    illum_camera cam;
    illum_scene_get_camera(v->scene, aspect(v), &cam);
    float eye[3], f[3] = {-cam.view[2], -cam.view[6], -cam.view[10]};
    cli_camera_eye(cam.view, eye);
    float rho = v->si.radius > 0.0f ? v->si.radius : 1.0f, d = 0.0f, len = 0.0f;
    for (int k = 0; k < 3; k++) {
        float e = v->si.centre[k] - eye[k];
        d += e * f[k], len += e * e;
    }
    if (!(d > 1e-3f * rho)) d = sqrtf(len) > rho ? sqrtf(len) : rho;
    for (int k = 0; k < 3; k++) v->target[k] = eye[k] + f[k] * d;
    v->dist = d;
    v->yaw = atan2f(-f[0], -f[2]);
    v->pitch = asinf(fmaxf(-1.0f, fminf(1.0f, -f[1])));
    v->pitch = fmaxf(-PITCH_MAX, fminf(PITCH_MAX, v->pitch));
    v->ortho = cam.projection == ILLUM_PROJECTION_ORTHOGRAPHIC;
    v->ortho_height = 2.0f * cam.ymag;
    v->yfov = cam.yfov;
    v->custom = true;
}

static void orbit(view *v, int dx, int dy) {
    take_camera(v);
    v->yaw -= (float)(dx * PI / v->width);
    v->pitch = fmaxf(-PITCH_MAX, fminf(PITCH_MAX, v->pitch + (float)(dy * PI / v->height)));
    v->cam_dirty = true;
}

static void pan(view *v, int dx, int dy) {
    take_camera(v);
    float per_px = v->ortho ? v->ortho_height / (float)v->height
                            : 2.0f * v->dist * tanf(0.5f * v->yfov) / (float)v->height;
    /* right = (cos yaw, 0, −sin yaw); up = d × right for d the unit eye direction */
    float cy = cosf(v->yaw), sy = sinf(v->yaw), cp = cosf(v->pitch), sp = sinf(v->pitch);
    float right[3] = {cy, 0.0f, -sy}, up[3] = {-sp * sy, cp, -sp * cy};
    for (int k = 0; k < 3; k++) v->target[k] += per_px * (-(float)dx * right[k] + (float)dy * up[k]);
    v->cam_dirty = true;
}

static void dolly(view *v, int clicks) {
    take_camera(v);
    float f = powf(0.85f, (float)clicks), rho = v->si.radius > 0.0f ? v->si.radius : 1.0f;
    if (v->ortho) v->ortho_height = fmaxf(v->ortho_height * f, 1e-4f * rho);
    else v->dist = fmaxf(v->dist * f, 1e-3f * rho);
    v->cam_dirty = true;
}

/* The whole scene in view from the current direction: SHADING.md §5's
 * distance δ = 1.1 ρ / sin(min(fov_y, fov_x) / 2), or an orthographic view
 * 2.2 ρ across its narrower side. */
static void fit(view *v) {
    take_camera(v);
    float rho = v->si.radius > 0.0f ? v->si.radius : 1.0f, a = fminf(1.0f, aspect(v));
    memcpy(v->target, v->si.centre, sizeof v->target);
    if (v->ortho) {
        v->ortho_height = 2.2f * rho / a;
        v->dist = 3.0f * rho;
    } else {
        double u = tan(0.5 * v->yfov) * a;
        v->dist = (float)(1.1 * rho / (u / sqrt(1.0 + u * u)));
    }
    v->cam_dirty = true;
}

/* ---- Sides -------------------------------------------------------------- */

static int sides(const view *v) {
    return v->split ? SIDES : 1;
}

/* The columns [x0, x1) a side shows. */
static void side_columns(const view *v, int s, int *x0, int *x1) {
    *x0 = s == RIGHT ? v->divider : 0;
    *x1 = v->split && s == LEFT ? v->divider : v->width;
}

static void drop_renderer(view_side *s) {
    illum_renderer_destroy(s->r);
    s->r = NULL;
    s->n_ms = 0;
}

static void side_free(view_side *s) {
    drop_renderer(s);
    illum_image_release(&s->ref);
    sheet_canvas_free(&s->heat);
}

/* A renderer of the window's size for the side's settings; on failure the
 * last settings that worked come back. */
static illum_result make_renderer(view *v, view_side *s) {
    illum_renderer_desc d = s->desc;
    d.width = v->width, d.height = v->height, d.logger = v->log;
    illum_result r = illum_renderer_create(&d, &s->r);
    if (r != ILLUM_OK) {
        status(v, "cannot make that renderer (%s): settings restored", illum_result_str(r));
        s->desc = s->good;
        d = s->desc;
        d.width = v->width, d.height = v->height, d.logger = v->log;
        r = illum_renderer_create(&d, &s->r);
    }
    if (r == ILLUM_OK) s->good = s->desc, s->gen++;
    return r;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_ms(const view_side *s) {
    double t[MEDIAN_FRAMES];
    int n = s->n_ms < MEDIAN_FRAMES ? s->n_ms : MEDIAN_FRAMES;
    if (n == 0) return 0.0;
    memcpy(t, s->ms, sizeof(double) * (size_t)n);
    qsort(t, (size_t)n, sizeof *t, cmp_double);
    return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

/* One frame of the side, timed: illum_render and nothing else. */
static illum_result render_side(view *v, view_side *s) {
    illum_result r = s->r ? ILLUM_OK : make_renderer(v, s);
    if (r != ILLUM_OK) return r;
    double t0 = cli_now_ms();
    r = illum_render(s->r, v->scene);
    s->last_ms = cli_now_ms() - t0;
    if (r != ILLUM_OK) return r;
    s->ms[s->n_ms++ % MEDIAN_FRAMES] = s->last_ms;
    illum_renderer_stats(s->r, &s->st);
    return ILLUM_OK;
}

static illum_precision precision_of(const illum_renderer_desc *d) {
    return d->precision ? d->precision : ILLUM_PRECISION_HALF;
}

static illum_specular specular_of(const illum_renderer_desc *d) {
    return d->specular ? d->specular : ILLUM_SPECULAR_PHONG;
}

static int ssaa_of(const illum_renderer_desc *d) {
    return d->ssaa > 1 ? d->ssaa : 1;
}

/* The reference of the overlay for a side: the analytic spheres, or the
 * reference path in Phong with the side's specular model and SSAA. */
static illum_result make_reference(view *v, view_side *s) {
    illum_image_release(&s->ref);
    illum_result r;
    if (v->analytic) {
        analytic_desc ad = {.width = v->width, .height = v->height, .specular = specular_of(&s->desc),
                            .logger = v->log};
        r = analytic_render(v->scene, &ad, &s->ref);
    } else {
        illum_renderer_desc d = s->desc;
        d.width = v->width, d.height = v->height, d.logger = v->log;
        d.shading = ILLUM_SHADING_PHONG, d.reference = true;
        illum_renderer *rr = NULL;
        r = illum_renderer_create(&d, &rr);
        if (r == ILLUM_OK) r = illum_render(rr, v->scene);
        if (r == ILLUM_OK) {
            illum_image img;
            illum_renderer_image(rr, &img);
            size_t n = (size_t)img.width * (size_t)img.height * 4 * sizeof(float);
            float *copy = malloc(n);
            if (copy) {
                memcpy(copy, img.rgba, n);
                s->ref = (illum_image){.width = img.width, .height = img.height, .rgba = copy};
            } else {
                r = ILLUM_OUT_OF_MEMORY;
            }
        }
        illum_renderer_destroy(rr);
    }
    if (r == ILLUM_OK) {
        s->ref_cam = v->cam_gen, s->ref_w = v->width, s->ref_h = v->height;
        s->ref_spec = specular_of(&s->desc), s->ref_ssaa = ssaa_of(&s->desc);
    }
    return r;
}

/* The heatmap of the side's image against its reference (compare_error_map
 * on compare_write_heatmap's scale), when the image or the reference
 * changed. */
static illum_result update_overlay(view *v, view_side *s) {
    bool ref_ok = s->ref.rgba && s->ref_cam == v->cam_gen && s->ref_w == v->width &&
                  s->ref_h == v->height && s->ref_spec == specular_of(&s->desc) &&
                  (v->analytic || s->ref_ssaa == ssaa_of(&s->desc));
    if (!ref_ok) {
        s->heat_valid = false;
        double t0 = cli_now_ms();
        illum_result r = make_reference(v, s);
        if (r != ILLUM_OK) return r;
        status(v, "reference (%s) in %.0f ms", v->analytic ? "analytic spheres" : "reference path",
               cli_now_ms() - t0);
    }
    if (s->heat_valid && s->heat_gen == s->gen && s->heat_cam == v->cam_gen) return ILLUM_OK;
    illum_image img;
    illum_renderer_image(s->r, &img);
    sheet_canvas_free(&s->heat);
    float *map = malloc(sizeof(float) * (size_t)img.width * (size_t)img.height);
    illum_result r = map ? sheet_canvas_init(&s->heat, img.width, img.height, BG) : ILLUM_OUT_OF_MEMORY;
    if (r == ILLUM_OK) r = compare_images(&s->ref, &img, &s->cmp);
    if (r == ILLUM_OK) r = compare_error_map(&s->ref, &img, map);
    if (r == ILLUM_OK) {
        sheet_scale sc;
        sheet_scale_for(s->cmp.rgb_both.max, COMPARE_HEATMAP_STOPS, &sc);
        sheet_blit_errors(&s->heat, 0, 0, img.width, img.height, map, &sc);
        s->heat_valid = true, s->heat_gen = s->gen, s->heat_cam = v->cam_gen;
    }
    free(map);
    return r;
}

/* ---- Keys and the mouse -------------------------------------------------- */

static view_side *active(view *v) {
    return &v->side[v->split ? v->active : LEFT];
}

static void key(view *v, SDL_Keycode k) {
    view_side *s = active(v);
    illum_renderer_desc *d = &s->desc;
    switch (k) {
    case SDLK_1: case SDLK_2: case SDLK_3:
        d->shading = (illum_shading)(ILLUM_SHADING_FLAT + (k - SDLK_1));
        d->reference = false;
        drop_renderer(s);
        break;
    case SDLK_0: /* the reference path, in Phong (what the overlay compares with) */
        d->shading = ILLUM_SHADING_PHONG, d->reference = true;
        drop_renderer(s);
        break;
    case SDLK_b:
        d->specular = specular_of(d) == ILLUM_SPECULAR_PHONG ? ILLUM_SPECULAR_BLINN : ILLUM_SPECULAR_PHONG;
        drop_renderer(s);
        break;
    case SDLK_p:
        d->precision = (illum_precision)(precision_of(d) % (ILLUM_PRECISION_COUNT - 1) + 1);
        drop_renderer(s);
        break;
    case SDLK_i: { /* the next ISA the CPU has, after the one running */
        illum_isa now = d->isa ? d->isa : s->st.isa;
        int k2 = 0;
        while (k2 < v->isas && v->isa[k2] != now) k2++;
        d->isa = v->isa[k2 < v->isas ? (k2 + 1) % v->isas : 0];
        drop_renderer(s);
        break;
    }
    case SDLK_x:
        d->ssaa = ssaa_of(d) % MAX_SSAA + 1;
        drop_renderer(s);
        break;
    case SDLK_t:
        d->threads = (s->st.threads > 0 ? s->st.threads : 1) % v->max_threads + 1;
        drop_renderer(s);
        break;
    case SDLK_PLUS: case SDLK_EQUALS: case SDLK_KP_PLUS:
        v->ev += EV_STEP;
        break;
    case SDLK_MINUS: case SDLK_KP_MINUS:
        v->ev -= EV_STEP;
        break;
    case SDLK_a:
        v->auto_ev = true;
        break;
    case SDLK_f:
        fit(v);
        break;
    case SDLK_r:
        v->custom = false;
        v->cam_dirty = true;
        break;
    case SDLK_v:
        v->split = !v->split;
        if (v->split) { /* the right side starts as a copy of the left, and takes the keys */
            view_side *l = &v->side[LEFT], *r = &v->side[RIGHT];
            r->desc = r->good = l->desc;
            r->overlay = false;
            drop_renderer(r);
            v->divider = v->width / 2;
            v->active = RIGHT;
        } else {
            drop_renderer(&v->side[RIGHT]);
            v->active = LEFT;
        }
        break;
    case SDLK_TAB:
        if (v->split) v->active = 1 - v->active;
        break;
    case SDLK_e:
        s->overlay = !s->overlay;
        break;
    case SDLK_s:
        v->save_pending = true;
        break;
    case SDLK_u:
        v->hud = !v->hud;
        break;
    case SDLK_h:
        v->help = !v->help;
        break;
    case SDLK_q: case SDLK_ESCAPE:
        v->quit = true;
        break;
    default:
        break;
    }
}

/* Every event, the window's and the script's alike. */
static void handle_event(view *v, const SDL_Event *ev) {
    switch (ev->type) {
    case SDL_QUIT:
        v->quit = true;
        break;
    case SDL_KEYDOWN:
        key(v, ev->key.keysym.sym);
        break;
    case SDL_MOUSEBUTTONDOWN:
        if (ev->button.button == SDL_BUTTON_LEFT)
            v->drag = v->split && abs(ev->button.x - v->divider) <= DIVIDER_GRAB ? DRAG_DIVIDER : DRAG_ORBIT;
        else if (ev->button.button == SDL_BUTTON_RIGHT || ev->button.button == SDL_BUTTON_MIDDLE)
            v->drag = DRAG_PAN;
        v->drag_button = ev->button.button;
        break;
    case SDL_MOUSEBUTTONUP:
        if (ev->button.button == v->drag_button) v->drag = DRAG_NONE;
        break;
    case SDL_MOUSEMOTION:
        if (v->drag == DRAG_ORBIT) orbit(v, ev->motion.xrel, ev->motion.yrel);
        else if (v->drag == DRAG_PAN) pan(v, ev->motion.xrel, ev->motion.yrel);
        else if (v->drag == DRAG_DIVIDER)
            v->divider = ev->motion.x < 0 ? 0 : ev->motion.x > v->width ? v->width : ev->motion.x;
        break;
    case SDL_MOUSEWHEEL:
        dolly(v, ev->wheel.direction == SDL_MOUSEWHEEL_FLIPPED ? -ev->wheel.y : ev->wheel.y);
        break;
    default:
        break;
    }
}

/* The script's ops up to the next frame. */
static void run_script(view *v) {
    while (v->next_op < v->nops && !v->quit) {
        const script_op *op = &v->ops[v->next_op++];
        if (op->kind == OP_FRAME) return;
        if (op->kind == OP_QUIT) v->quit = true;
        else if (op->kind == OP_RESIZE) SDL_SetWindowSize(v->win, op->w, op->h);
        else handle_event(v, &op->ev);
    }
}

/* ---- Text --------------------------------------------------------------- */

/* Dots of 2 × 2 pixels where a side is 1280 pixels wide or more. */
static int text_scale(const view *v) {
    return (v->split ? v->width / 2 : v->width) >= 1280 ? 2 : 1;
}

/* Lines of text on a dark panel at (x, y), clipped to clip (a side). */
static void panel(view *v, sheet_rect clip, int x, int y, int n, const char *const *lines,
                  const uint8_t *const *colours) {
    int ts = text_scale(v), pad = 3 * ts, w = 0;
    for (int k = 0; k < n; k++) {
        int tw = sheet_text_width(lines[k], ts);
        if (tw > w) w = tw;
    }
    sheet_canvas p;
    if (w == 0 || sheet_canvas_init(&p, w + 2 * pad, n * SHEET_LINE * ts + 2 * pad - 2 * ts, BG) != ILLUM_OK)
        return;
    for (int k = 0; k < n; k++) sheet_text(&p, pad, pad + k * SHEET_LINE * ts, ts, lines[k], colours[k]);
    for (int py = 0; py < p.height; py++) {
        int cy = y + py;
        if (cy < clip.y || cy >= clip.y + clip.h || cy >= v->canvas.height) continue;
        for (int px = 0; px < p.width; px++) {
            int cx = x + px;
            if (cx < clip.x || cx >= clip.x + clip.w || cx >= v->canvas.width) continue;
            memcpy(v->canvas.rgb + 3 * ((size_t)cy * (size_t)v->canvas.width + (size_t)cx),
                   p.rgb + 3 * ((size_t)py * (size_t)p.width + (size_t)px), 3);
        }
    }
    sheet_canvas_free(&p);
}

/* "phong", "reference" (the reference path) … */
static const char *mode_name(const illum_renderer_desc *d) {
    return d->reference ? "reference" : illum_shading_name(d->shading ? d->shading : ILLUM_SHADING_PHONG);
}

/* The figures of an overlay: the title line of illum compare's heatmap, in two. */
static void overlay_title(const view *v, const view_side *s, char l[2][160]) {
    snprintf(l[0], 160, "error vs %s: max %.3g  rms %.3g  psnr %.2f dB",
             v->analytic ? "the analytic spheres" : "the reference path", s->cmp.rgb.max, s->cmp.rgb.rms,
             s->cmp.rgb.psnr);
    snprintf(l[1], 160, "both covered: max %.3g  coverage mismatch %llu px", s->cmp.rgb_both.max,
             (unsigned long long)s->cmp.mismatch);
}

static void draw_side_text(view *v, int si) {
    view_side *s = &v->side[si];
    int x0, x1, ts = text_scale(v), m = 4 * ts;
    side_columns(v, si, &x0, &x1);
    sheet_rect clip = {x0, 0, x1 - x0, v->height};
    if (s->overlay && s->heat_valid) { /* the legend at the bottom, the figures above it */
        int lh = sheet_legend_height(ts), top = v->height - lh - 2 * m;
        sheet_canvas lc;
        if (x1 - x0 > 2 * m && sheet_canvas_init(&lc, x1 - x0, lh + 2 * m, BG) == ILLUM_OK) {
            sheet_scale sc;
            sheet_scale_for(s->cmp.rgb_both.max, COMPARE_HEATMAP_STOPS, &sc);
            sheet_legend(&lc, (sheet_rect){m, m, lc.width - 2 * m, lh}, &sc, ts);
            for (int y = 0; y < lc.height && top + y < v->height; y++)
                if (top + y >= 0)
                    memcpy(v->canvas.rgb + 3 * ((size_t)(top + y) * (size_t)v->width + (size_t)x0),
                           lc.rgb + 3 * (size_t)y * (size_t)lc.width, 3 * (size_t)lc.width);
            sheet_canvas_free(&lc);
        }
        char title[2][160];
        overlay_title(v, s, title);
        const char *lines[2] = {title[0], title[1]};
        const uint8_t *colours[2] = {INK, INK};
        panel(v, clip, x0, top - 2 * SHEET_LINE * ts - 4 * ts, 2, lines, colours);
    }
    if (!v->hud) return;
    char l[4][320], isa[48];
    const illum_renderer_desc *d = &s->desc;
    if (d->reference) snprintf(isa, sizeof isa, "double");
    else if (d->isa && d->isa != s->st.isa)
        snprintf(isa, sizeof isa, "%s (asked %s)", illum_isa_name(s->st.isa), illum_isa_name(d->isa));
    else snprintf(isa, sizeof isa, "%s", illum_isa_name(s->st.isa));
    snprintf(l[0], sizeof l[0], "%s%s  spec %s  %s  %s  ssaa %d  %d threads",
             v->split && v->active == si ? "> " : "", mode_name(d), illum_specular_name(specular_of(d)),
             illum_precision_name(precision_of(d)), isa, ssaa_of(d), s->st.threads);
    snprintf(l[1], sizeof l[1], "frame %.1f ms  median %.1f ms (%d)  display %.1f ms", s->last_ms,
             median_ms(s), s->n_ms < MEDIAN_FRAMES ? s->n_ms : MEDIAN_FRAMES, v->display_ms);
    const illum_stats *st = &s->st;
    unsigned long long culled = st->triangles_culled + st->triangles_outside + st->triangles_back +
                                st->triangles_empty + st->triangles_nonfinite;
    int n = snprintf(l[2], sizeof l[2], "triangles %llu front / %llu culled  shaded %llu px",
                     (unsigned long long)st->triangles_front, culled, (unsigned long long)st->pixels_shaded);
    if (st->vertices_lit)
        snprintf(l[2] + n, sizeof l[2] - (size_t)n, "  lit %llu vertices", (unsigned long long)st->vertices_lit);
    else if (st->triangles_lit)
        snprintf(l[2] + n, sizeof l[2] - (size_t)n, "  lit %llu triangles", (unsigned long long)st->triangles_lit);
    /* the left panel's last line: the window's, or a message for a while */
    if (v->status_frames > 0) snprintf(l[3], sizeof l[3], "%s", v->status);
    else snprintf(l[3], sizeof l[3], "%s  %dx%d  ev %+.2f  h: keys", v->opts.scene, v->width, v->height, v->ev);
    const char *lines[4] = {l[0], l[1], l[2], l[3]};
    const uint8_t *colours[4] = {v->split && v->active == si ? ACTIVE : INK, INK, DIM,
                                 v->status_frames > 0 ? ACTIVE : DIM};
    panel(v, clip, x0 + m, m, si == LEFT ? 4 : 3, lines, colours);
}

static void draw_text(view *v) {
    for (int k = 0; k < sides(v); k++) draw_side_text(v, k);
    if (v->help) {
        static const char *const lines[] = {
            "left drag: orbit   wheel: dolly   right drag: pan   left drag on the divider: move it",
            "F fit the scene   R reset to the scene's camera",
            "1 flat   2 gouraud   3 phong   0 reference path",
            "B phong / blinn-phong   P precision   I isa   X ssaa   T threads",
            "+ - exposure   A auto exposure",
            "V split   tab: the other side   E error overlay",
            "S save   U numbers   H this help   Q quit",
        };
        const uint8_t *colours[7] = {INK, INK, INK, INK, INK, INK, INK};
        panel(v, (sheet_rect){0, 0, v->width, v->height}, 4 * text_scale(v), v->height / 3, 7, lines, colours);
    }
}

/* ---- Display ------------------------------------------------------------ */

/* The canvases at the window's size. */
static illum_result display_size(view *v) {
    sheet_canvas_free(&v->canvas);
    sheet_canvas_free(&v->images);
    v->shown_key.valid = false;
    free(v->band);
    v->band = malloc((size_t)v->width * BAND_ROWS * 4);
    illum_result r = v->band ? sheet_canvas_init(&v->canvas, v->width, v->height, BG) : ILLUM_OUT_OF_MEMORY;
    return r == ILLUM_OK ? sheet_canvas_init(&v->images, v->width, v->height, BG) : r;
}

/* Each side's columns: its heatmap, or its image exposed and sRGB-encoded
 * by illum_image_convert (the PNG preview's codes), a band of rows at a
 * time; then the divider. Only when the key changed; then into the canvas,
 * for the text to go on top. */
static void compose(view *v) {
    display_key key;
    memset(&key, 0, sizeof key); /* the padding too: keys are compared with memcmp */
    key.valid = true, key.split = v->split, key.width = v->width, key.height = v->height;
    key.divider = v->divider, key.ev = v->ev, key.cam = v->cam_gen;
    for (int si = 0; si < sides(v); si++)
        key.gen[si] = v->side[si].gen, key.heat[si] = v->side[si].overlay && v->side[si].heat_valid;
    if (memcmp(&key, &v->shown_key, sizeof key) != 0) {
        v->shown_key = key;
        illum_output_options out = {.exposure = v->ev, .clamp = v->opts.output.clamp, .logger = v->log};
        sheet_canvas *c = &v->images;
        for (int si = 0; si < sides(v); si++) {
            view_side *s = &v->side[si];
            int x0, x1;
            side_columns(v, si, &x0, &x1);
            if (x1 <= x0) continue;
            if (key.heat[si]) {
                for (int y = 0; y < v->height; y++)
                    memcpy(c->rgb + 3 * ((size_t)y * (size_t)v->width + (size_t)x0),
                           s->heat.rgb + 3 * ((size_t)y * (size_t)v->width + (size_t)x0), 3 * (size_t)(x1 - x0));
                continue;
            }
            illum_image img;
            illum_renderer_image(s->r, &img);
            for (int y0 = 0; y0 < v->height; y0 += BAND_ROWS) {
                int y1 = y0 + BAND_ROWS < v->height ? y0 + BAND_ROWS : v->height;
                if (illum_image_convert(&img, y0, y1, ILLUM_PIXEL_FORMAT_RGBA8_SRGB, &out, false, v->band,
                                        (size_t)v->width * 4) != ILLUM_OK)
                    break;
                for (int y = y0; y < y1; y++) {
                    const uint8_t *src = v->band + (size_t)(y - y0) * (size_t)v->width * 4;
                    uint8_t *dst = c->rgb + 3 * (size_t)y * (size_t)v->width;
                    for (int x = x0; x < x1; x++) memcpy(dst + 3 * x, src + 4 * x, 3);
                }
            }
        }
        if (v->split) sheet_fill(c, (sheet_rect){v->divider - 1, 0, 2, v->height}, LINE);
    }
    memcpy(v->canvas.rgb, v->images.rgb, (size_t)v->width * (size_t)v->height * 3);
}

/* The canvas into the window's own surface (SDL converts to its format). */
static void present(view *v) {
    SDL_Surface *surface = SDL_GetWindowSurface(v->win);
    if (!surface || surface->w != v->width || surface->h != v->height) return; /* resized: the next frame */
    if (SDL_MUSTLOCK(surface) && SDL_LockSurface(surface) != 0) return;
    SDL_ConvertPixels(v->width, v->height, SDL_PIXELFORMAT_RGB24, v->canvas.rgb, v->width * 3,
                      surface->format->format, surface->pixels, surface->pitch);
    if (SDL_MUSTLOCK(surface)) SDL_UnlockSurface(surface);
    SDL_UpdateWindowSurface(v->win);
}

/* ---- Save --------------------------------------------------------------- */

typedef struct strbuf {
    char s[4096];
    size_t n;
} strbuf;

static void add(strbuf *b, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(b->s + b->n, sizeof b->s - b->n, fmt, ap);
    va_end(ap);
    if (k > 0) b->n = b->n + (size_t)k < sizeof b->s ? b->n + (size_t)k : sizeof b->s - 1;
}

static void add_vec(strbuf *b, const char *opt, const float p[3]) {
    add(b, " %s %.9g,%.9g,%.9g", opt, p[0], p[1], p[2]);
}

/* The arguments of `illum render` that give side s's image (analytic: the
 * analytic spheres) as the float EXR at path. */
static void render_args(const view *v, const illum_renderer_desc *d, int threads, bool analytic,
                        const char *path, strbuf *b) {
    add(b, "render %s", v->opts.scene);
    if (v->opts.scene_index) add(b, " --scene %ld", v->opts.scene_index - 1);
    if (v->opts.camera_index) add(b, " --camera %ld", v->opts.camera_index - 1);
    add(b, " --size %dx%d", v->width, v->height);
    if (analytic) {
        add(b, " --analytic --spec %s", illum_specular_name(specular_of(d)));
    } else {
        add(b, " --mode %s%s --spec %s --precision %s", illum_shading_name(d->shading ? d->shading : ILLUM_SHADING_PHONG),
            d->reference ? " --reference" : "", illum_specular_name(specular_of(d)),
            illum_precision_name(precision_of(d)));
        if (d->isa) add(b, " --isa %s", illum_isa_name(d->isa));
        add(b, " --ssaa %d --threads %d", ssaa_of(d), threads);
        if (d->arena_records) add(b, " --arena-records %zu", d->arena_records);
        if (d->background[0] != 0.0f || d->background[1] != 0.0f || d->background[2] != 0.0f)
            add_vec(b, "--background", d->background);
    }
    cli_camera_opts c;
    camera_opts(v, &c);
    if (c.fit) add(b, " --fit");
    if (c.has_from) add_vec(b, "--look-from", c.from);
    if (c.has_at) add_vec(b, "--look-at", c.at);
    if (c.has_up) add_vec(b, "--up", c.up);
    if (c.fov_deg > 0.0f) add(b, " --fov %.9g", c.fov_deg);
    if (c.ortho_height > 0.0f) add(b, " --ortho %.9g", c.ortho_height);
    add(b, " --float --out %s", path);
}

/* "gouraud-phong-half-avx2-ssaa1" */
static void settings_name(const view_side *s, strbuf *b) {
    const illum_renderer_desc *d = &s->desc;
    add(b, "%s-%s-%s", mode_name(d), illum_specular_name(specular_of(d)), illum_precision_name(precision_of(d)));
    if (!d->reference) add(b, "-%s", illum_isa_name(s->st.isa));
    add(b, "-ssaa%d", ssaa_of(d));
}

/* A figure as illum compare --json writes it: null for +inf. */
static void add_number(strbuf *b, const char *name, double x) {
    if (isfinite(x)) add(b, " %s %.9g", name, x);
    else add(b, " %s null", name);
}

/* S: each side's image as float EXR, its reference too under an overlay,
 * and the canvas as PNG, named after the settings; a line on stdout for
 * each. */
static void save(view *v) {
    strbuf base = {.n = 0};
    const char *name = strrchr(v->opts.scene, '/');
    name = name ? name + 1 : v->opts.scene;
    add(&base, "%s", v->out_dir);
    size_t stem = strcspn(name, ".");
    add(&base, "%.*s_", (int)stem, name);
    for (int k = 0; k < sides(v); k++) {
        if (k) add(&base, "_vs_");
        settings_name(&v->side[k], &base);
        if (v->side[k].overlay) add(&base, "+error");
    }
    size_t n0 = base.n;
    char png[4200];
    for (int k = 1; k < 10000; k++) { /* the first number not taken */
        base.n = n0;
        add(&base, "_%04d", k);
        snprintf(png, sizeof png, "%s.png", base.s);
        if (access(png, F_OK) != 0) break;
    }
    illum_output_options fo = {.float32 = true, .logger = v->log};
    static const char *const side_suffix[SIDES] = {"-left", "-right"};
    bool ok = true;
    for (int k = 0; k < sides(v) && ok; k++) {
        view_side *s = &v->side[k];
        char path[4300], refpath[4300];
        snprintf(path, sizeof path, "%s%s.exr", base.s, v->split ? side_suffix[k] : "");
        illum_image img;
        illum_renderer_image(s->r, &img);
        ok = illum_image_write_exr(&img, path, &fo) == ILLUM_OK;
        strbuf args = {.n = 0};
        render_args(v, &s->desc, s->st.threads, false, path, &args);
        if (ok) printf("view: exr %s %s\n", path, args.s);
        if (!ok || !s->overlay || !s->heat_valid) continue;
        snprintf(refpath, sizeof refpath, "%s%s-%s.exr", base.s, v->split ? side_suffix[k] : "",
                 v->analytic ? "analytic" : "reference");
        ok = illum_image_write_exr(&s->ref, refpath, &fo) == ILLUM_OK;
        illum_renderer_desc rd = s->desc;
        rd.shading = ILLUM_SHADING_PHONG, rd.reference = true;
        args.n = 0;
        render_args(v, &rd, s->st.threads, v->analytic, refpath, &args);
        if (ok) printf("view: exr %s %s\n", refpath, args.s);
        strbuf fig = {.n = 0};
        add_number(&fig, "max", s->cmp.rgb.max);
        add_number(&fig, "rms", s->cmp.rgb.rms);
        add_number(&fig, "psnr", s->cmp.rgb.psnr);
        add(&fig, " coverage_mismatch %llu", (unsigned long long)s->cmp.mismatch);
        if (ok) printf("view: compare %s %s%s\n", refpath, path, fig.s);
    }
    if (ok) ok = sheet_write_png(&v->canvas, png, &v->log) == ILLUM_OK;
    if (ok) {
        /* the window shows one side's image alone: illum render's preview is the same PNG */
        if (!v->split && !v->side[LEFT].overlay && !v->hud && !v->help) {
            strbuf args = {.n = 0};
            char exr[4300];
            snprintf(exr, sizeof exr, "%s.exr", base.s);
            render_args(v, &v->side[LEFT].desc, v->side[LEFT].st.threads, false, exr, &args);
            printf("view: png %s %s --exposure %.9g --png %s\n", png, args.s, v->ev, png);
        } else {
            printf("view: png %s\n", png);
        }
        status(v, "saved %s", png);
    } else {
        status(v, "cannot save %s", base.s);
    }
    fflush(stdout);
}

/* ---- The window ---------------------------------------------------------- */

/* The ISAs the CPU runs: a renderer asked for each tells which it got. */
static void find_isas(view *v) {
    illum_scene *empty = NULL;
    v->isas = 0;
    if (illum_scene_create(NULL, &empty) != ILLUM_OK) return;
    for (int k = ILLUM_ISA_SCALAR; k < ILLUM_ISA_COUNT; k++) {
        illum_renderer *r = NULL;
        illum_stats st;
        illum_renderer_desc d = {.width = 1, .height = 1, .threads = 1, .isa = (illum_isa)k};
        if (illum_renderer_create(&d, &r) == ILLUM_OK && illum_render(r, empty) == ILLUM_OK) {
            illum_renderer_stats(r, &st);
            if (st.isa == (illum_isa)k) v->isa[v->isas++] = (illum_isa)k;
        }
        illum_renderer_destroy(r);
    }
    illum_scene_destroy(empty);
}

/* One frame: events, the script, the camera, each side rendered, the
 * overlay, the display; then a save. false when the window should close. */
static bool frame(view *v) {
    SDL_Event ev;
    while (SDL_PollEvent(&ev)) handle_event(v, &ev);
    run_script(v);
    if (v->quit) return false;
    int w, h;
    SDL_GetWindowSize(v->win, &w, &h);
    if (w < 1 || h < 1 || (SDL_GetWindowFlags(v->win) & (SDL_WINDOW_MINIMIZED | SDL_WINDOW_HIDDEN))) {
        SDL_WaitEventTimeout(NULL, 100); /* nothing to show: no frame until an event */
        return true;
    }
    if (w != v->width || h != v->height) {
        v->width = w, v->height = h;
        if (v->divider > w) v->divider = w;
        for (int k = 0; k < SIDES; k++) drop_renderer(&v->side[k]);
        v->cam_dirty = true;
        if (display_size(v) != ILLUM_OK) {
            fprintf(stderr, "illum: error: %dx%d: out of memory for the window\n", w, h);
            return !(v->failed = true);
        }
    }
    if (v->cam_dirty && apply_camera(v) != 0) return !(v->failed = true);
    for (int k = 0; k < sides(v); k++) {
        illum_result r = render_side(v, &v->side[k]);
        if (r != ILLUM_OK) {
            fprintf(stderr, "illum: error: %s: render failed (%s)\n", v->opts.scene, illum_result_str(r));
            return !(v->failed = true);
        }
    }
    if (v->auto_ev) {
        illum_image img;
        illum_renderer_image(active(v)->r, &img);
        v->ev = illum_image_auto_exposure(&img);
        v->auto_ev = false;
    }
    for (int k = 0; k < sides(v); k++)
        if (v->side[k].overlay && update_overlay(v, &v->side[k]) != ILLUM_OK) {
            status(v, "cannot make the overlay's reference: overlay off");
            v->side[k].overlay = false;
        }
    double t0 = cli_now_ms();
    compose(v);
    draw_text(v);
    present(v);
    v->display_ms = cli_now_ms() - t0, v->display_total_ms += v->display_ms;
    if (v->status_frames > 0) v->status_frames--;
    if (v->save_pending) save(v), v->save_pending = false;
    v->frames++;
    return !(v->frame_limit && v->frames >= v->frame_limit);
}

static int parse(int argc, char **argv, view *v, const char **script) {
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(USAGE, stdout);
            return -1;
        } else if (!strcmp(a, "--script") || !strcmp(a, "--frames")) {
            if (!val) return bad("missing value for", a);
            if (a[2] == 's') *script = val;
            else if (!cli_parse_int(val, 1, 100000000, &v->frame_limit)) return bad("--frames takes 1 or more", val);
            i++;
        } else if (!strcmp(a, "--out")) {
            if (!val || !cli_ends_with(val, "/")) return bad("--out takes a folder, ending in /", val);
            v->out_dir = val, i++;
        } else {
            int known = cli_render_option(argc, argv, &i, &v->opts);
            if (known == 0) return bad("unknown option", a);
            if (known != 1) return known;
        }
    }
    static const char *const no[] = {"--png", "--orbit", "--analytic", "--depth", "--float"};
    bool given[] = {v->opts.png != NULL, v->opts.orbit != 0, v->opts.analytic, v->opts.desc.depth,
                    v->opts.output.float32};
    for (size_t k = 0; k < sizeof no / sizeof no[0]; k++)
        if (given[k]) return bad("does not apply to illum view (S saves float EXR and PNG)", no[k]);
    return 0;
}

int cli_view(int argc, char **argv) {
    view v = {.out_dir = "", .hud = true};
    const char *script = NULL;
    v.opts.desc.width = 1280, v.opts.desc.height = 720;
    int status_code = parse(argc, argv, &v, &script);
    if (status_code) return status_code < 0 ? 0 : status_code;
    if (!v.opts.scene) v.opts.scene = "spheres-64";
    if (script && (status_code = load_script(&v, script)) != 0) {
        free(v.ops);
        return status_code;
    }
    v.log = cli_logger(&v.log_state);
    v.log_state.verbose = v.opts.verbose;
    v.scene = cli_load_scene(v.opts.scene, (unsigned)v.opts.scene_index, (unsigned)v.opts.camera_index,
                             !v.opts.no_textures, v.opts.verbose);
    if (!v.scene) {
        free(v.ops);
        return 1;
    }
    illum_scene_get_info(v.scene, &v.si);
    v.had_camera = v.si.has_camera;
    illum_scene_get_camera(v.scene, 1.0f, &v.camera0);
    analytic_sphere *spheres = NULL;
    size_t count = 0;
    v.analytic = analytic_find_spheres(v.scene, NULL, &spheres, &count) == ILLUM_OK;
    free(spheres);
    find_isas(&v);
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    v.max_threads = (int)(cpus > 0 ? (cpus > 32 ? 32 : cpus) : 1);
    if (v.opts.desc.threads > v.max_threads) v.max_threads = v.opts.desc.threads;
    v.ev = v.opts.output.exposure;
    v.auto_ev = v.opts.auto_exposure;
    v.side[LEFT].desc = v.side[LEFT].good = v.opts.desc;
    v.cam_dirty = true;

    int status_out = 0;
    /* the window's surface in memory, not through an accelerated renderer: one copy a
     * frame, and no GL context to make (SDL_FRAMEBUFFER_ACCELERATION=1 overrides) */
    SDL_SetHintWithPriority(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0", SDL_HINT_DEFAULT);
    if (SDL_Init(SDL_INIT_VIDEO) != 0) {
        fprintf(stderr, "illum: error: cannot open a window: %s (without a display: SDL_VIDEODRIVER=offscreen)\n",
                SDL_GetError());
        illum_scene_destroy(v.scene);
        free(v.ops);
        return 1;
    }
    char title[512];
    snprintf(title, sizeof title, "illum view: %s", v.opts.scene);
    v.win = SDL_CreateWindow(title, SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED, v.opts.desc.width,
                             v.opts.desc.height, SDL_WINDOW_RESIZABLE);
    if (v.win) SDL_SetWindowMinimumSize(v.win, 16, 16);
    if (!v.win) {
        fprintf(stderr, "illum: error: cannot open a window: %s\n", SDL_GetError());
        status_out = 1;
    } else {
        while (frame(&v)) {
        }
        status_out = v.failed;
        for (int k = 0; k < sides(&v); k++) {
            view_side *s = &v.side[k];
            strbuf b = {.n = 0};
            settings_name(s, &b);
            printf("view: %s %s: %ld frames, last %.3f ms, median %.3f ms of the last %d; "
                   "display %.3f ms a frame (mean)\n",
                   k == LEFT ? "left" : "right", b.s, v.frames, s->last_ms, median_ms(s),
                   s->n_ms < MEDIAN_FRAMES ? s->n_ms : MEDIAN_FRAMES,
                   v.frames ? v.display_total_ms / (double)v.frames : 0.0);
        }
    }
    for (int k = 0; k < SIDES; k++) side_free(&v.side[k]);
    sheet_canvas_free(&v.canvas);
    sheet_canvas_free(&v.images);
    free(v.band);
    if (v.win) SDL_DestroyWindow(v.win);
    SDL_Quit();
    illum_scene_destroy(v.scene);
    free(v.ops);
    return status_out;
}
