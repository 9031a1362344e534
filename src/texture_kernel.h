/*
 * texture_kernel — texture.c's sampling and tex_material_at, TEX_LANES
 * pixels at a time (8 on AVX2, 16 on AVX-512), for the textured paths of
 * shade.c's ISA twins (shade_avx2.c, shade_avx512.c), which include it.
 *
 * Every lane does texture.c's float operations in texture.c's order (no
 * FMA: -ffp-contract=off; sqrt correctly rounded; no estimates), so each
 * pixel has the bits the one-pixel code gives it (SHADING.md §8;
 * tests/test_texture_simd.c compares the two bit for bit). Where texture.c
 * branches on a value, the lanes compute every side that some lane takes
 * and select; the integer steps (⌊x⌋, wrap, the level) give the same
 * integers by other means:
 *   - nearest is bilinear with α = β = 0 (t₀₀ exactly: every texel is
 *     finite and ≥ 0, so 1 · t₀₀ + 0 · t₁₀ = t₀₀), so one vector may mix
 *     magnified and minified lanes;
 *   - i mod n by a double quotient truncated (exact: |i| < 2³¹, n ≤ 2¹⁵,
 *     so a fraction ≥ 1/n never rounds to an integer);
 *   - one level of detail a vector is fetched by gathers (level 0: the
 *     RGBA8 word, then the sRGB table, or for linear textures c / 255 in
 *     float — the linear table is that quotient, test_decode_tables
 *     checks every entry; mips: the float triple), mixed levels lane by
 *     lane through tex_fetch;
 *   - a second mip level only when some lane blends one in.
 */
#ifndef ILLUM_TEXTURE_KERNEL_H
#define ILLUM_TEXTURE_KERNEL_H

#include "texture.h"

#include <float.h>
#include <immintrin.h>

#if defined(__AVX512F__)
#define TEX_LANES 16
#elif defined(__AVX2__)
#define TEX_LANES 8
#else
#error "texture_kernel.h: build with -mavx2 or -mavx512f"
#endif

typedef float tex_vf __attribute__((vector_size(4 * TEX_LANES)));
typedef int32_t tex_vi __attribute__((vector_size(4 * TEX_LANES)));
typedef uint32_t tex_vu __attribute__((vector_size(4 * TEX_LANES)));
typedef double tex_vd __attribute__((vector_size(8 * TEX_LANES)));

/* A textured material at TEX_LANES pixels (tex_material, lane by lane). */
typedef struct tex_material_v {
    tex_vf ka[3], kd[3], ks[3], shininess, emissive[3];
    bool bent;
    tex_vf nmap[3];
} tex_material_v;

/* m ? a : b, lane by lane (m all ones or zeros). */
static inline tex_vf tv_sel(tex_vi m, tex_vf a, tex_vf b) {
    return (tex_vf)(((tex_vi)a & m) | ((tex_vi)b & ~m));
}

static inline tex_vi tv_seli(tex_vi m, tex_vi a, tex_vi b) {
    return (a & m) | (b & ~m);
}

static inline unsigned tv_mask(tex_vi m) {
#if TEX_LANES == 16
    return (unsigned)_mm512_cmplt_epi32_mask((__m512i)m, _mm512_setzero_si512());
#else
    return (unsigned)_mm256_movemask_ps((__m256)m);
#endif
}

#define TV_ALL ((1u << TEX_LANES) - 1u)

/* 32-bit elements base[idx], lane by lane. */
static inline tex_vi tv_gather_i(const void *base, tex_vi idx) {
#if TEX_LANES == 16
    return (tex_vi)_mm512_i32gather_epi32((__m512i)idx, base, 4);
#else
    return (tex_vi)_mm256_i32gather_epi32((const int *)base, (__m256i)idx, 4);
#endif
}

static inline tex_vf tv_gather_f(const float *base, tex_vi idx) {
#if TEX_LANES == 16
    return (tex_vf)_mm512_i32gather_ps((__m512i)idx, base, 4);
#else
    return (tex_vf)_mm256_i32gather_ps(base, (__m256i)idx, 4);
#endif
}

static inline tex_vf tv_sqrt(tex_vf x) {
#if TEX_LANES == 16
    return (tex_vf)_mm512_sqrt_ps((__m512)x);
#else
    return (tex_vf)_mm256_sqrt_ps((__m256)x);
#endif
}

static inline tex_vf tv_float(tex_vi i) {
    return __builtin_convertvector(i, tex_vf);
}

/* texture.c's clamp_coord: ±2³⁰, NaN 0. */
static inline tex_vf tv_clamp_coord(tex_vf x) {
    const float big = 1073741824.0f;
    const tex_vf zero = {0}, lo = zero - big, hi = zero + big;
    x = tv_sel(x > -big, x, tv_sel(x != x, zero, lo));
    return tv_sel(x > big, hi, x);
}

/* texture.c's floor_i. */
static inline tex_vi tv_floor(tex_vf x) {
    x = tv_clamp_coord(x);
    const tex_vi i = __builtin_convertvector(x, tex_vi); /* toward 0 */
    return i + (x < tv_float(i));                         /* true is −1 */
}

/* C's i % n made ≥ 0 (n > 0): texture.c's m = i % n, m < 0 ? m + n : m. */
static inline tex_vi tv_mod(tex_vi i, tex_vi n) {
    const tex_vd q = __builtin_convertvector(i, tex_vd) / __builtin_convertvector(n, tex_vd);
    const tex_vi m = i - __builtin_convertvector(q, tex_vi) * n;
    return m + (n & (m < 0));
}

/* texture.c's wrap, for texel indices i of a level n wide (per lane). */
static inline tex_vi tv_wrap(tex_vi i, tex_vi n, illum_wrap mode) {
    if (tv_mask((tex_vu)i < (tex_vu)n) == TV_ALL) return i;
    switch (mode) {
    case ILLUM_WRAP_CLAMP: return tv_seli(i < 0, (tex_vi){0}, tv_seli(i >= n, n - 1, i));
    case ILLUM_WRAP_MIRRORED_REPEAT: {
        const tex_vi m = tv_mod(i, 2 * n);
        return tv_seli(m < n, m, 2 * n - 1 - m);
    }
    default: return tv_mod(i, n);
    }
}

/* The linear RGB of texel idx = j w + i of each lane's level lv; lev: the
 * level of every lane, or −1 when they differ. */
static inline void tv_fetch(const scene_texture *t, int lev, tex_vi lv, tex_vi idx, tex_vf rgb[3]) {
    if (lev == 0) {
        const tex_vi px = tv_gather_i(t->texels, idx);
        for (int c = 0; c < 3; c++) /* the linear table is the float quotient c / 255 */
            rgb[c] = t->srgb ? tv_gather_f(t->decode, (px >> (8 * c)) & 255)
                             : tv_float((px >> (8 * c)) & 255) / 255.0f;
    } else if (lev > 0) {
        const float *p = t->mips + t->mip_off[lev];
        const tex_vi o = idx * 3;
        for (int c = 0; c < 3; c++) rgb[c] = tv_gather_f(p + c, o);
    } else {
        for (int k = 0; k < TEX_LANES; k++) {
            const int l = lv[k], w = t->w[l];
            float px[3];
            tex_fetch(t, l, idx[k] % w, idx[k] / w, px);
            for (int c = 0; c < 3; c++) rgb[c][k] = px[c];
        }
    }
}

/* texture.c's sample_level at each lane's level lv (lev as tv_fetch's),
 * bilinear in the lanes of lin, nearest in the others (any_lin: some lane
 * is linear). */
static void tv_level(const scene_texture *t, tex_vi lv, int lev, tex_vi lin, bool any_lin, tex_vf u,
                     tex_vf v, tex_vf rgb[3]) {
    tex_vi w, h;
    if (lev >= 0) {
        w = (tex_vi){0} + t->w[lev], h = (tex_vi){0} + t->h[lev];
    } else {
        for (int k = 0; k < TEX_LANES; k++) w[k] = t->w[lv[k]], h[k] = t->h[lv[k]];
    }
    const illum_wrap ws = t->sampler.wrap_s, wt = t->sampler.wrap_t;
    const tex_vf x = tv_clamp_coord(u * tv_float(w)), y = tv_clamp_coord(v * tv_float(h));
    if (!any_lin) {
        tv_fetch(t, lev, lv, tv_wrap(tv_floor(y), h, wt) * w + tv_wrap(tv_floor(x), w, ws), rgb);
        return;
    }
    const tex_vf zero = {0};
    const tex_vf a = tv_sel(lin, x - 0.5f, x), b = tv_sel(lin, y - 0.5f, y);
    const tex_vi i = tv_floor(a), j = tv_floor(b);
    const tex_vf al = tv_sel(lin, a - tv_float(i), zero), be = tv_sel(lin, b - tv_float(j), zero);
    const tex_vi i0 = tv_wrap(i, w, ws), i1 = tv_wrap(i + 1, w, ws);
    const tex_vi j0 = tv_wrap(j, h, wt) * w, j1 = tv_wrap(j + 1, h, wt) * w;
    tex_vf t00[3], t10[3], t01[3], t11[3];
    tv_fetch(t, lev, lv, j0 + i0, t00), tv_fetch(t, lev, lv, j0 + i1, t10);
    tv_fetch(t, lev, lv, j1 + i0, t01), tv_fetch(t, lev, lv, j1 + i1, t11);
    const tex_vf ra = 1.0f - al, rb = 1.0f - be;
    for (int c = 0; c < 3; c++)
        rgb[c] = rb * (ra * t00[c] + al * t10[c]) + be * (ra * t01[c] + al * t11[c]);
}

/* The level of every lane of lv, or −1. */
static inline int tv_uniform(tex_vi lv) {
    return tv_mask(lv == lv[0]) == TV_ALL ? lv[0] : -1;
}

/* texture.c's tex_sample. */
static void tv_sample(const scene_texture *t, tex_vf u, tex_vf v, tex_vf lambda, tex_vf rgb[3]) {
    const illum_filter min = t->sampler.min_filter;
    const int q = t->levels - 1;
    const tex_vi zero = {0}, ones = zero - 1, mag = ~(lambda > 0.0f);
    const bool mag_lin = t->sampler.mag_filter == ILLUM_FILTER_LINEAR;
    const bool min_lin = min == ILLUM_FILTER_LINEAR || min == ILLUM_FILTER_LINEAR_MIPMAP_NEAREST ||
                         min == ILLUM_FILTER_LINEAR_MIPMAP_LINEAR;
    const tex_vi lin = tv_seli(mag, mag_lin ? ones : zero, min_lin ? ones : zero);
    tex_vi la = zero, lb = zero, blend = zero;
    tex_vf f = {0};
    switch (min) {
    case ILLUM_FILTER_NEAREST:
    case ILLUM_FILTER_LINEAR: break;
    case ILLUM_FILTER_NEAREST_MIPMAP_NEAREST:
    case ILLUM_FILTER_LINEAR_MIPMAP_NEAREST: {
        const tex_vf c = lambda - 0.5f;
        const tex_vi fc = tv_floor(c);
        tex_vi d = tv_seli(c >= (float)q, zero + q, fc - (tv_float(fc) < c));
        d = tv_seli(lambda > 0.5f, d, zero);
        la = tv_seli(mag | (d > q), tv_seli(mag, zero, zero + q), d);
        break;
    }
    default: {
        const tex_vi top = lambda >= (float)q, d = tv_floor(lambda);
        const tex_vf fr = lambda - tv_float(d);
        la = tv_seli(mag, zero, tv_seli(top, zero + q, d));
        blend = ~mag & ~top & (fr != 0.0f);
        lb = tv_seli(blend, d + 1, la);
        f = fr;
        break;
    }
    }
    const bool any_lin = tv_mask(lin) != 0;
    tv_level(t, la, tv_uniform(la), lin, any_lin, u, v, rgb);
    if (!tv_mask(blend)) return;
    tex_vf b[3];
    tv_level(t, lb, tv_uniform(lb), lin, any_lin, u, v, b);
    const tex_vf g = 1.0f - f;
    for (int c = 0; c < 3; c++) rgb[c] = tv_sel(blend, g * rgb[c] + f * b[c], rgb[c]);
}

/* texture.c's tex_log2. */
static inline tex_vf tv_log2(tex_vf x) {
    const tex_vi bits = (tex_vi)x;
    const tex_vi sub = ((bits >> 23) & 0xff) == 0;
    tex_vi e = ((bits >> 23) & 0xff) - 127;
    tex_vf m = (tex_vf)((bits & 0x007fffff) | 0x3f800000);
    const tex_vi big = m > 1.41421356f;
    m = tv_sel(big, m * 0.5f, m), e -= big;
    const tex_vf s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
    const float c1 = 2.88539008f, c3 = 0.961796694f, c5 = 0.577078016f, c7 = 0.412198583f,
                c9 = 0.320598898f;
    const tex_vf r = tv_float(e) + s * (c1 + s2 * (c3 + s2 * (c5 + s2 * (c7 + s2 * c9))));
    return tv_sel(sub, (tex_vf){0} - 150.0f, r);
}

/* texture.c's sample_ref: the texture of r at the lanes' uv sets. */
static bool tv_sample_ref(const scene_texture *textures, const illum_texture_ref *r,
                          const tex_vf uv[2][6], tex_vf rgb[3]) {
    if (!r->texture) return false;
    const scene_texture *t = &textures[r->texture - 1];
    const tex_vf *s = uv[r->texcoord];
    tex_vf u = s[0], v = s[1], d[4] = {s[2], s[3], s[4], s[5]};
    const float *m = r->transform;
    if (m[0] != 0.0f || m[1] != 0.0f || m[2] != 0.0f || m[3] != 0.0f || m[4] != 0.0f || m[5] != 0.0f) {
        u = m[0] * s[0] + m[2] * s[1] + m[4];
        v = m[1] * s[0] + m[3] * s[1] + m[5];
        d[0] = m[0] * s[2] + m[2] * s[3], d[1] = m[1] * s[2] + m[3] * s[3];
        d[2] = m[0] * s[4] + m[2] * s[5], d[3] = m[1] * s[4] + m[3] * s[5];
    }
    const float w = (float)t->w[0], h = (float)t->h[0];
    const tex_vf ax = d[0] * w, bx = d[1] * h, ay = d[2] * w, by = d[3] * h;
    const tex_vf rx = ax * ax + bx * bx, ry = ay * ay + by * by;
    const tex_vf r2 = tv_sel(rx > ry, rx, ry), zero = {0};
    const tex_vi magnified = r2 <= 1.0f;
    tex_vf lambda = zero - 1.0f;
    if (tv_mask(magnified) != TV_ALL) { /* texture.c's lambda_of where ρ² > 1 or NaN */
        tex_vf l = tv_sel(r2 > 3.4e38f, zero + 128.0f, 0.5f * tv_log2(r2));
        l = tv_sel(r2 > 0.0f, l, tv_sel(r2 == 0.0f, zero - 150.0f, zero));
        lambda = tv_sel(magnified, lambda, l);
    }
    tv_sample(t, u, v, lambda, rgb);
    return true;
}

/* texture.c's tex_shininess. */
static inline tex_vf tv_shininess(tex_vf r) {
    const tex_vf zero = {0};
    r = tv_sel(r > 0.01f, r, zero + 0.01f);
    const tex_vf r2 = r * r, n = 2.0f / (r2 * r2) - 2.0f;
    return tv_sel(n < 1.0f, zero + 1.0f, tv_sel(n > 16384.0f, zero + 16384.0f, n));
}

/* texture.c's tex_material_at. */
static void tv_material(const scene_texture *textures, const illum_material *m, const tex_vf uv[2][6],
                        const tex_vf *tint, tex_material_v *out) {
    const tex_vf zero = {0};
    tex_vf t[3], orm_r = zero;
    const bool bc = m->base_color_texture.texture != 0, mr = m->metallic_roughness_texture.texture != 0;
    for (int c = 0; c < 3; c++) {
        out->ka[c] = zero + m->ka[c], out->kd[c] = zero + m->kd[c], out->ks[c] = zero + m->ks[c];
        out->emissive[c] = zero + m->emissive[c];
    }
    out->shininess = zero + m->shininess;
    if (bc || mr) {
        tex_vf base[3], metal = zero + m->metallic, rough = zero + m->roughness;
        for (int c = 0; c < 3; c++) base[c] = zero + m->base_color[c];
        if (tv_sample_ref(textures, &m->base_color_texture, uv, t))
            for (int c = 0; c < 3; c++) base[c] *= t[c];
        if (tv_sample_ref(textures, &m->metallic_roughness_texture, uv, t))
            metal *= t[2], rough *= t[1], orm_r = t[0];
        const tex_vf dm = 1.0f - metal;
        const unsigned f = m->fixed;
        for (int c = 0; c < 3; c++) {
            if (!(f & ILLUM_FIXED_KD)) out->kd[c] = base[c] * dm;
            if (!(f & ILLUM_FIXED_KS)) out->ks[c] = 0.04f * dm + base[c] * metal;
            if (!(f & ILLUM_FIXED_KA)) out->ka[c] = out->kd[c];
        }
        if (!(f & ILLUM_FIXED_SHININESS)) out->shininess = tv_shininess(rough);
    }
    if (tint)
        for (int c = 0; c < 3; c++) out->ka[c] *= tint[c], out->kd[c] *= tint[c];
    const illum_texture_ref *o = &m->occlusion_texture, *q = &m->metallic_roughness_texture;
    const bool shared = mr && o->texture == q->texture && o->texcoord == q->texcoord &&
                        memcmp(o->transform, q->transform, sizeof o->transform) == 0;
    if (shared ? (t[0] = orm_r, true) : tv_sample_ref(textures, o, uv, t)) {
        const tex_vf occ = 1.0f + m->occlusion_texture.scale * (t[0] - 1.0f);
        for (int c = 0; c < 3; c++) out->ka[c] *= occ;
    }
    if (tv_sample_ref(textures, &m->emissive_texture, uv, t))
        for (int c = 0; c < 3; c++) out->emissive[c] *= t[c];
    out->bent = tv_sample_ref(textures, &m->normal_texture, uv, t);
    if (out->bent) {
        const float sc = m->normal_texture.scale;
        out->nmap[0] = (2.0f * t[0] - 1.0f) * sc;
        out->nmap[1] = (2.0f * t[1] - 1.0f) * sc;
        out->nmap[2] = 2.0f * t[2] - 1.0f;
    }
}

/* The perspective weights of TEX_LANES pixels (interp_weights, lane by
 * lane) from their edge functions ev (exact integers, in double): w the
 * E_i / w_i, inv 1 / Σ w_i, l the weights. */
typedef struct tex_weights_v {
    tex_vf w[3], inv, l[3];
} tex_weights_v;

static inline void tv_weights(const tex_vd ev[3], const float inv_w[3], tex_weights_v *p) {
    for (int c = 0; c < 3; c++) p->w[c] = __builtin_convertvector(ev[c], tex_vf) * inv_w[c];
    p->inv = 1.0f / (p->w[0] + p->w[1] + p->w[2]);
    for (int c = 0; c < 3; c++) p->l[c] = p->w[c] * p->inv;
}

/* texture.c's tex_uv: gx[i] = (∂E_i/∂x) (1/w_i), gy likewise (the float
 * products tex_uv forms first), out = (u, v, ∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y). */
static inline void tv_uv(const tex_weights_v *p, const float gx[3], const float gy[3],
                         const float uv[3][2], tex_vf out[6]) {
    const tex_vf gxv[3] = {gx[0] * p->inv, gx[1] * p->inv, gx[2] * p->inv};
    const tex_vf gyv[3] = {gy[0] * p->inv, gy[1] * p->inv, gy[2] * p->inv};
    for (int c = 0; c < 2; c++) {
        const tex_vf u = p->l[0] * uv[0][c] + p->l[1] * uv[1][c] + p->l[2] * uv[2][c];
        const tex_vf d0 = uv[0][c] - u, d1 = uv[1][c] - u, d2 = uv[2][c] - u;
        out[c] = u;
        out[2 + c] = gxv[0] * d0 + gxv[1] * d1 + gxv[2] * d2;
        out[4 + c] = gyv[0] * d0 + gyv[1] * d1 + gyv[2] * d2;
    }
}

#endif
