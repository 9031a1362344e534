/*
 * texture — the stored textures of a scene and their exact sampling
 * (SHADING.md §10), and the per-pixel material a textured material makes.
 *
 * In:  an illum_texture (RGBA8, sRGB or linear, a sampler), converted once
 *      by tex_create; at a pixel, the record's uv planes and the edge
 *      functions (interp.h).
 * Out: uv and its exact derivatives at the pixel centre (tex_uv), the
 *      level of detail λ (tex_lambda), a filtered RGB texel (tex_sample),
 *      and the material of §4 / §9 / §10 at the pixel (tex_material_at).
 *
 * Every result comes from IEEE-754 basic operations in float, in a fixed
 * order (no libm, no FMA, no estimates): the same bits on every machine
 * (SHADING.md §8). Part of the embedded core.
 *
 * Definitions (tests/test_texture.c holds a double-precision reference of
 * each):
 *   texel centres at (i + ½) / w; x = u · w_l at level l (float product).
 *   wrap, on integer texel indices: repeat i mod w; mirrored repeat
 *     m = i mod 2w, m < w ? m : 2w − 1 − m; clamp to [0, w − 1].
 *   nearest: the texel i = ⌊x⌋, j = ⌊y⌋.
 *   linear: a = x − ½, i = ⌊a⌋, α = a − i (likewise β), then
 *     (1 − β)((1 − α) t₀₀ + α t₁₀) + β((1 − α) t₀₁ + α t₁₁).
 *   λ = ½ log2 max(ρx², ρy²), ρx² = (w ∂u/∂x)² + (h ∂v/∂x)² (level 0's
 *     w, h); log2 by tex_log2 (exact at powers of two). λ ≤ 0 (and λ NaN):
 *     magnification, mag_filter at level 0. Else min_filter: NEAREST or
 *     LINEAR at level 0; *_MIPMAP_NEAREST at level d = λ ≤ ½ ? 0 :
 *     ⌈λ + ½⌉ − 1, clamped to the last level q; *_MIPMAP_LINEAR between
 *     levels ⌊λ⌋ and ⌊λ⌋ + 1 (each clamped to q) with weight f = λ − ⌊λ⌋
 *     (0 beyond q): (1 − f) τ₁ + f τ₂ (GL 4.6 §8.14).
 *   Coordinates beyond ±2³⁰ texels are clamped there first; NaN reads 0.
 */
#ifndef ILLUM_TEXTURE_H
#define ILLUM_TEXTURE_H

#include "common.h"

#define TEX_MAX_LEVELS 15 /* 16384 → 1 */

typedef struct scene_texture {
    illum_sampler sampler; /* DEFAULTs resolved */
    bool srgb;
    int levels;            /* level 0 down to 1 × 1 */
    int w[TEX_MAX_LEVELS], h[TEX_MAX_LEVELS];
    uint8_t *texels;       /* level 0: the RGBA8 values, read through decode */
    const float *decode;   /* 256 entries: sRGB → linear, or c / 255 */
    float *mips;           /* levels ≥ 1, 3 floats (linear RGB) a texel, one block */
    size_t mip_off[TEX_MAX_LEVELS]; /* level l's first float in mips (l ≥ 1) */
} scene_texture;

/* The linear RGB of texel (i, j) of level l (indices inside it). */
static inline void tex_fetch(const scene_texture *t, int l, int i, int j, float rgb[3]) {
    if (l == 0) {
        const uint8_t *p = t->texels + 4 * ((size_t)j * (size_t)t->w[0] + (size_t)i);
        rgb[0] = t->decode[p[0]], rgb[1] = t->decode[p[1]], rgb[2] = t->decode[p[2]];
        return;
    }
    const float *p = t->mips + t->mip_off[l] + 3 * ((size_t)j * (size_t)t->w[l] + (size_t)i);
    rgb[0] = p[0], rgb[1] = p[1], rgb[2] = p[2];
}

/* The decode tables of level 0 (sRGB: the exact curve of IEC 61966-2-1,
 * rounded to float; linear: c / 255 rounded to float). */
const float *tex_decode_table(bool srgb);

/* Checks desc (ILLUM_INVALID_ARGUMENT, message into *why) and converts it
 * (ILLUM_OUT_OF_MEMORY). */
illum_result tex_create(scene_texture *t, const illum_texture *desc, const char **why);
void tex_free(scene_texture *t);

/* log2 x for x > 0 finite, from the exponent and a fixed series in float:
 * exact at powers of two, within a few float ulps of log2 elsewhere. */
float tex_log2(float x);

/* The LOD of a texture for derivatives d = (∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y). */
float tex_lambda(const scene_texture *t, const float d[4]);

/* The filtered linear RGB at (u, v) for LOD lambda. */
void tex_sample(const scene_texture *t, float u, float v, float lambda, float rgb[3]);

/* uv at a pixel and its exact derivatives, from the edge functions e at
 * the pixel centre, their steps dex, dey by one pixel in x and y, the
 * record's 1/w and the uv at its vertices: out = (u, v, ∂u/∂x, ∂v/∂x,
 * ∂u/∂y, ∂v/∂y). With B = Σ E_i / w_i, u = Σ (E_i / w_i) u_i / B and
 * ∂u/∂x = Σ (∂E_i/∂x / w_i)(u_i − u) / B. */
void tex_uv(const int64_t e[3], const float dex[3], const float dey[3], const float inv_w[3],
            const float uv[3][2], float out[6]);

/* Does the material name a texture? */
static inline bool tex_material_textured(const illum_material *m) {
    return (m->base_color_texture.texture | m->metallic_roughness_texture.texture |
            m->occlusion_texture.texture | m->emissive_texture.texture |
            m->normal_texture.texture) != 0;
}

/* Does a texture of m read TEXCOORD_1? */
static inline bool tex_material_set1(const illum_material *m) {
    return (m->base_color_texture.texture && m->base_color_texture.texcoord) ||
           (m->metallic_roughness_texture.texture && m->metallic_roughness_texture.texcoord) ||
           (m->occlusion_texture.texture && m->occlusion_texture.texcoord) ||
           (m->emissive_texture.texture && m->emissive_texture.texcoord) ||
           (m->normal_texture.texture && m->normal_texture.texcoord);
}

/* A textured material at one pixel. */
typedef struct tex_material {
    float ka[3], kd[3], ks[3];   /* k_a with the occlusion applied */
    float shininess;             /* the textured n (Phong mode) */
    float emissive[3];
    bool bent;                   /* a normal texture was sampled: nmap holds its n */
    float nmap[3];               /* (2t − 1)(scale, scale, 1), not normalised */
} tex_material;

/* SHADING.md §4, §9, §10 at a pixel whose uv sets (tex_uv's six values
 * each) are uv[0] (TEXCOORD_0) and uv[1] (read only when a texture of m
 * uses it: tex_material_set1); tint: COLOR_0 there, or NULL. */
void tex_material_at(const scene_texture *textures, const illum_material *m, const float uv[2][6],
                     const float *tint, tex_material *out);

/* §4's n from a roughness r (before the max with 0.01), in float. */
float tex_shininess(float r);

#endif
