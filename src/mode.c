/*
 * mode — the rows of the shading modes (see mode.h).
 */
#include "mode.h"
#include "setup.h"
#include "shade.h"

#include <assert.h>

#define TINTS (3 * 3 * sizeof(float)) /* a colour at each vertex (attr_tints) */

/* Without the reference path (ILLUM_NO_REFERENCE) mode_of never returns
 * its rows (illum_renderer_create refuses it), which then name no resolver:
 * nothing links them. */
#if ILLUM_WITH_REFERENCE
#define REF(resolve) resolve
#else
#define REF(resolve) NULL
#endif

static const mode_row rows[ILLUM_SHADING_COUNT][2] = {
    [ILLUM_SHADING_FLAT] = {
        {.attr_size = sizeof(attr_flat),
         .light_at = MODE_LIGHT_FACE, .write = setup_write_flat, .resolve = shade_resolve_flat},
        {.attr_size = sizeof(attr_flat),
         .light_at = MODE_LIGHT_FACE, .reference = true, .write = setup_write_flat,
         .resolve = shade_resolve_flat},
    },
    [ILLUM_SHADING_GOURAUD] = {
        {.attr_size = sizeof(attr_gouraud),
         .vertex_colour_planes = XFORM_COLOUR_PLANES, .light_at = MODE_LIGHT_VERTEX, .write = setup_write_gouraud,
         .resolve = shade_resolve_gouraud},
        {.attr_size = sizeof(attr_gouraud),
         .vertex_colour_planes = XFORM_COLOUR_PLANES, .light_at = MODE_LIGHT_VERTEX, .reference = true,
         .write = setup_write_gouraud, .resolve = REF(shade_resolve_gouraud_ref)},
    },
    [ILLUM_SHADING_PHONG] = {
        {.attr_size = sizeof(attr_phong), .attr_tint_size = TINTS,
         .light_at = MODE_LIGHT_PIXEL, .write = setup_write_phong,
         .resolve = shade_resolve_phong},
        {.attr_size = sizeof(attr_phong), .attr_tint_size = TINTS,
         .light_at = MODE_LIGHT_RESOLVE, .reference = true,
         .write = setup_write_phong, .resolve = REF(shade_resolve_phong_ref)},
    },
};

_Static_assert(MODE_TEX_ATTR_SIZE == sizeof(attr_tex), "mode.h's size of attr_tex");

const mode_row *mode_of(illum_shading s, bool reference) {
    assert(s > ILLUM_SHADING_DEFAULT && s < ILLUM_SHADING_COUNT);
    return &rows[s][ILLUM_WITH_REFERENCE && reference];
}
