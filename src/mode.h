/*
 * mode — what differs between the shading modes, one row a mode (DESIGN.md
 * "Tables, not ifs"). Setup, shade and the memory plan read the row; no
 * stage tests ILLUM_SHADING_* or the reference flag itself.
 *
 * The reference path is a row of its own for each mode: its writer is the
 * mode's, its resolver interpolates (and, Phong, lights) in double, and its
 * light queue evaluates in double (light_queue.h).
 *
 *   row        attributes            vertex-colour  lighting runs
 *                                    planes
 *   flat       attr_flat             0              FACE: setup, once a record
 *   Gouraud    attr_gouraud          2              VERTEX: setup, once a vertex a record uses
 *   Phong      attr_phong (+ tints)  0              PIXEL: resolve, once a visible pixel
 *   reference  the mode's            the mode's     the mode's; Phong in double
 *
 * A scene with textured materials adds an attr_tex to every record (setup.h,
 * mode_attr_size); textured flat and Gouraud records are lit in setup,
 * split (SHADING.md §10).
 */
#ifndef ILLUM_MODE_H
#define ILLUM_MODE_H

#include "common.h"

struct setup_ctx;
struct setup_source;
struct setup_vert;
struct shade_ctx;
struct light_queue;
struct xform_mesh;
struct xform_verts;

/* Where the lighting kernel runs. */
typedef enum mode_light {
    MODE_LIGHT_FACE,    /* once a record, in setup (flat) */
    MODE_LIGHT_VERTEX,  /* once a vertex records use, in setup; face-lit ones a record (Gouraud) */
    MODE_LIGHT_PIXEL,   /* once a visible pixel, at resolve, through the light queue (Phong) */
    MODE_LIGHT_RESOLVE, /* once a pixel resolved, in double (reference Phong) */
} mode_light;

/* Setup: the attributes of one record (setup.c). */
typedef void (*mode_writer)(struct setup_ctx *ctx, const struct xform_mesh *xm,
                            const struct xform_verts *xv, struct setup_source *s,
                            const illum_material *mat, uint32_t material, bool back,
                            const struct setup_vert *const v[3], void *out);

/* Resolve: a run of n pixels of one row won by one record (attributes a),
 * e the edge functions at its first pixel and de their step in x: the
 * colour into rgba (4 floats a pixel, A = 1; Phong through the light
 * queue q, so complete after its next flush), the view depth into z (NULL:
 * not asked for). Returns the pixels lit in double (reference Phong), else
 * 0 (shade.c). */
typedef uint64_t (*mode_resolver)(const struct shade_ctx *ctx, struct light_queue *q, const void *a,
                                  const int64_t e[3], const int64_t de[3], int n, float *rgba,
                                  float *z);

typedef struct mode_row {
    size_t attr_size;          /* bytes of a record's attributes */
    size_t attr_tint_size;     /* and with vertex colours (0: the mode lights them in setup) */
    int vertex_colour_planes;  /* xform_verts' colour planes after transform (xform.h) */
    mode_light light_at;
    bool reference;            /* light queues evaluate in double (light_queue.h) */
    mode_writer write;
    mode_resolver resolve;
} mode_row;

/* The row of shading s (not DEFAULT: resolved by illum_renderer_desc_defaults). */
const mode_row *mode_of(illum_shading s, bool reference);

/* Do records carry vertex colours in this mode for a scene that has them? */
static inline bool mode_tints(const mode_row *m, bool scene_has_colours) {
    return m->attr_tint_size > 0 && scene_has_colours;
}

/* sizeof(attr_tex) (setup.h; checked in mode.c). */
#define MODE_TEX_ATTR_SIZE 172

/* A record's attributes: the mode's, its vertex colours (tints), then,
 * when the scene has textured materials (tex), an attr_tex (setup.h). */
static inline size_t mode_attr_size(const mode_row *m, bool tints, bool tex) {
    return m->attr_size + (tints ? m->attr_tint_size : 0) + (tex ? MODE_TEX_ATTR_SIZE : 0);
}

#endif
