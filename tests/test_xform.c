/*
 * xform — the projection of SHADING.md §6 (reversed-Z: d = 1 at the near
 * plane, 0 at the far plane or at infinity), normals by the inverse
 * transpose under non-uniform scale and mirroring, the face normal's side,
 * outcodes, projection onto fixed point, and frustum culling of spheres.
 *
 * Then the kernels (xform_kernel.h): every ISA the build has and the CPU
 * runs (the others skipped, by name) against the per-vertex code below —
 * xform_clip, xform_outcode and xform_project of xform.h, vertex by vertex
 * — bit for bit, on random vertices and hostile ones (±0, subnormals,
 * 1e30 … FLT_MAX, ±∞, NaN, points on the near and far planes, on the
 * frustum's sides and the guard band's, half-way between two points of
 * the fixed-point grid, w tiny or zero; normals zero, too
 * short, huge, non-finite), for perspective, infinite-far and orthographic
 * views, at ranges of every length and offset, with and without the
 * subnormal flush the workers run under (pool.c).
 */
#include "light.h"
#include "setup.h"
#include "support.h"
#include "xform.h"

#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

static illum_camera camera(illum_projection p, float zfar) {
    illum_camera c = {.projection = p, .yfov = 1.0f, .ymag = 2.0f, .znear = 0.5f, .zfar = zfar};
    for (int i = 0; i < 16; i++) c.view[i] = i % 5 == 0 ? 1.0f : 0.0f;
    return c;
}

/* d at view depth z, in double (xform.h's formulas, before float rounding) */
static double depth_at(const xform_view *v, double z) {
    return v->ortho ? 1.0 - (-z - v->zb) / v->za : (z * v->za + v->zb) / -z;
}

static void reversed_z(void **state) {
    (void)state;
    xform_view v;
    illum_camera c = camera(ILLUM_PROJECTION_PERSPECTIVE, 20.0f);
    xform_view_init(&c, 100, 50, &v);
    assert_true(fabs(depth_at(&v, -0.5) - 1.0) < 1e-12);
    assert_true(fabs(depth_at(&v, -20.0)) < 1e-12);
    assert_true(depth_at(&v, -1.0) > depth_at(&v, -2.0)); /* nearer is greater */
    c.zfar = 0.0f; /* infinite */
    xform_view_init(&c, 100, 50, &v);
    assert_true(fabs(depth_at(&v, -0.5) - 1.0) < 1e-12);
    assert_true(depth_at(&v, -1e30) > 0.0 && depth_at(&v, -1e30) < 1e-29);
    c = camera(ILLUM_PROJECTION_ORTHOGRAPHIC, 20.0f);
    xform_view_init(&c, 100, 50, &v);
    assert_true(fabs(depth_at(&v, -0.5) - 1.0) < 1e-12 && fabs(depth_at(&v, -20.0)) < 1e-12);
    assert_true(fabs(v.sy - 0.5) < 1e-12 && fabs(v.sx - 0.25) < 1e-12); /* xmag = ymag · aspect */
}

/* The near plane of an orthographic camera stays sharp for any far: with
 * z_c = (z + f)/(f − n) rounded to float, w − z_c was 0 for every point
 * nearer than f·2⁻²⁴, so with near 0.5 and far FLT_MAX points behind the
 * eye were drawn (Z < 0; found by fuzz_render, tests/fuzz/regress/
 * render-ortho-z-negative). */
static void ortho_near_plane_huge_far(void **state) {
    (void)state;
    static const float fars[] = {20.0f, 1e8f, 1e30f, 3.4e38f};
    for (size_t i = 0; i < sizeof fars / sizeof fars[0]; i++) {
        illum_camera c = camera(ILLUM_PROJECTION_ORTHOGRAPHIC, fars[i]);
        xform_view v;
        xform_view_init(&c, 64, 64, &v);
        static const float zs[] = {5.0f, 0.0f, -0.25f, -0.49f, -0.5f, -0.51f, -3.0f};
        for (size_t k = 0; k < sizeof zs / sizeof zs[0]; k++) {
            double cl[4];
            xform_clip(&v, 0.0f, 0.0f, zs[k], cl);
            bool outside = xform_outcode(&v, cl) & XFORM_NEAR;
            if (outside != (zs[k] > -0.5f))
                fail_msg("far %g: z = %g is %s the near plane 0.5", (double)fars[i], (double)zs[k],
                         outside ? "outside" : "inside");
            double plane = v.planes[0][2] * zs[k] + v.planes[0][3]; /* view-space near plane */
            assert_true((plane < 0.0) == (zs[k] > -0.5f));
        }
    }
}

static void normals_and_faces(void **state) {
    (void)state;
    xform_view v;
    illum_camera c = camera(ILLUM_PROJECTION_PERSPECTIVE, 20.0f);
    xform_view_init(&c, 64, 64, &v);
    /* a non-uniform scale (x by 4) and a mirror (z by −1), then a shift */
    scene_mesh m = {.transform = {4, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, -5, 1}};
    float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, nrm[9] = {1, 1, 0, 1, 1, 0, 0, 0, 0};
    m.positions = pos, m.normals = nrm, m.vertex_count = 3;
    xform_mesh xm;
    xform_mesh_init(&v, &m, &xm);
    assert_true(xm.det_sign < 0);
    xform_verts xv = {0};
    assert_true(xform_verts_reserve(&xv, 3, false, NULL));
    xform_vertices(&v, &xm, &m, 0, 3, &xv);
    /* (1, 1, 0) under diag(4, 1, −1): inverse transpose diag(1/4, 1, −1) → (0.25, 1, 0) */
    double len = sqrt(0.0625 + 1.0);
    assert_true(fabs(xv.nx[0] - 0.25 / len) < 1e-6 && fabs(xv.ny[0] - 1.0 / len) < 1e-6);
    assert_true(xv.normal_ok[0] && !xv.normal_ok[2]); /* a zero normal is bad */
    assert_true(fabs(xv.vz[1] + 5.0f) < 1e-6 && fabs(xv.vx[1] - 4.0f) < 1e-6);
    /* The face (0,0,0), (1,0,0), (0,1,0) is counter-clockwise seen from +z
     * in model space and, mirrored in z, still seen from +z in view space
     * (its winding after the transform is what counts, illum.h): the face
     * normal points to +z. (SHADING.md's M_n · cross alone would say −z; with
     * the glTF rule, which reverses a mirrored mesh's triangles, the two
     * agree — see xform_face_normal.) */
    float nf[3];
    assert_true(xform_face_normal(&xm, &pos[0], &pos[3], &pos[6], nf));
    assert_true(fabs(nf[2] - 1.0f) < 1e-6);
    float rev[3];
    assert_true(xform_face_normal(&xm, &pos[0], &pos[6], &pos[3], rev)); /* reversed: −z */
    assert_true(fabs(rev[2] + 1.0f) < 1e-6);
    assert_false(xform_face_normal(&xm, &pos[0], &pos[0], &pos[6], nf)); /* no area */
    xform_verts_free(&xv, NULL);
}

static void outcodes_and_projection(void **state) {
    (void)state;
    xform_view v;
    illum_camera c = camera(ILLUM_PROJECTION_PERSPECTIVE, 20.0f);
    xform_view_init(&c, 640, 480, &v);
    double centre[4];
    xform_clip(&v, 0.0f, 0.0f, -2.0f, centre);
    assert_int_equal(xform_outcode(&v, centre), 0);
    int32_t x, y;
    double d, iw;
    xform_project(&v, centre, &x, &y, &d, &iw);
    assert_int_equal(x, 320 * FIXED_ONE);
    assert_int_equal(y, 240 * FIXED_ONE);
    assert_true(fabs(iw - 0.5) < 1e-12);
    double behind[4], near[4], wide[4], nan4[4] = {NAN, 0, 0, 1};
    xform_clip(&v, 0.0f, 0.0f, 1.0f, behind);
    xform_clip(&v, 0.0f, 0.0f, -0.25f, near);
    xform_clip(&v, 1e6f, 0.0f, -2.0f, wide);
    assert_true(xform_outcode(&v, behind) & XFORM_NEAR);
    assert_true(xform_outcode(&v, near) & XFORM_NEAR);
    assert_true(xform_outcode(&v, wide) & XFORM_RIGHT && xform_outcode(&v, wide) & XFORM_GUARD);
    assert_true(xform_outcode(&v, nan4) & XFORM_NONFINITE);
    /* spheres: in front, behind, beside, and one around the eye */
    double mv[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    assert_false(xform_sphere_outside(&v, mv, (const float[3]){0, 0, -5}, 1.0f));
    assert_true(xform_sphere_outside(&v, mv, (const float[3]){0, 0, 5}, 1.0f));
    assert_true(xform_sphere_outside(&v, mv, (const float[3]){50, 0, -5}, 1.0f));
    assert_true(xform_sphere_outside(&v, mv, (const float[3]){0, 0, -30}, 1.0f)); /* past far */
    assert_false(xform_sphere_outside(&v, mv, (const float[3]){0, 0, 0}, 1.0f));
}

/* ---- The kernels against the per-vertex code ----------------------------- */

/* The transform vertex by vertex, as xform.c had it before the kernels:
 * the reference. The four projected planes are written only without
 * XFORM_NEEDS_CLIP. */
static __attribute__((noinline)) void ref_vertices(const xform_view *v, const xform_mesh *xm,
                                                   const float *pos, const float *nrm,
                                                   uint32_t first, uint32_t end, xform_verts *out) {
    const double *mv = xm->mv;
    for (uint32_t i = first; i < end; i++) {
        double px = pos[3 * i], py = pos[3 * i + 1], pz = pos[3 * i + 2];
        out->vx[i] = (float)(mv[0] * px + mv[4] * py + mv[8] * pz + mv[12]);
        out->vy[i] = (float)(mv[1] * px + mv[5] * py + mv[9] * pz + mv[13]);
        out->vz[i] = (float)(mv[2] * px + mv[6] * py + mv[10] * pz + mv[14]);
        double c[4];
        xform_clip(v, out->vx[i], out->vy[i], out->vz[i], c);
        unsigned code = xform_outcode(v, c);
        if (!isfinite(out->vx[i]) || !isfinite(out->vy[i]) || !isfinite(out->vz[i]))
            code |= XFORM_NONFINITE | XFORM_NEEDS_CLIP;
        out->code[i] = (uint8_t)code;
        if (!(code & XFORM_NEEDS_CLIP)) {
            double d, iw;
            xform_project(v, c, &out->sx[i], &out->sy[i], &d, &iw);
            out->d[i] = (float)d;
            out->w[i] = (float)c[3];
        }
    }
    const float *a = xm->nmf;
    for (uint32_t i = first; i < end; i++) {
        float x = nrm ? nrm[3 * i] : 0.0f, y = nrm ? nrm[3 * i + 1] : 0.0f, z = nrm ? nrm[3 * i + 2] : 0.0f;
        float len2 = x * x + y * y + z * z;
        float tx = a[0] * x + a[3] * y + a[6] * z, ty = a[1] * x + a[4] * y + a[7] * z;
        float tz = a[2] * x + a[5] * y + a[8] * z;
        float t2 = tx * tx + ty * ty + tz * tz;
        bool good = len2 >= 1e-12f && len2 <= 1e30f && t2 > 0.0f && t2 <= 3e38f;
        float inv = good ? 1.0f / sqrtf(t2) : 0.0f;
        out->nx[i] = tx * inv, out->ny[i] = ty * inv, out->nz[i] = tz * inv;
        out->normal_ok[i] = good;
    }
}

static float from_bits(uint32_t b) {
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}
static uint32_t bits(float f) {
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}
/* f moved by k ulps (k < 0: towards −∞), across zero too */
static float ulps(float f, int k) {
    for (; k > 0; k--) f = nextafterf(f, INFINITY);
    for (; k < 0; k++) f = nextafterf(f, -INFINITY);
    return f;
}

static const float hostile[] = {0.0f, -0.0f, FLT_TRUE_MIN, -FLT_TRUE_MIN, 1e-40f, -1e-40f, FLT_MIN,
                                -FLT_MIN, 1e-30f, 1e-7f, -1e-7f, 0.1f, -0.1f, 0.5f, -0.5f, 1.0f,
                                -1.0f, 20.0f, -20.0f, 100.0f, -100.0f, 1e30f, -1e30f, 1e38f, -1e38f,
                                FLT_MAX, -FLT_MAX, INFINITY, -INFINITY, NAN, -NAN};
#define NHOSTILE (sizeof hostile / sizeof hostile[0])

/* One vertex position (view space when the view and the mesh are the
 * identity) of family k, for view v. */
static void gen_position(const xform_view *v, const illum_camera *cam, int k, uint64_t *s, float p[3]) {
    double n = cam->znear, f = cam->zfar > 0.0f ? cam->zfar : 1e6;
    switch (k) {
    case 0: { /* in and around the frustum */
        double z = -(support_rand(s) * 1.2 * f) + 0.1 * n * (support_rand(s) - 0.5);
        double wz = v->ortho ? 1.0 : -z;
        p[0] = (float)((support_rand(s) * 4.0 - 2.0) * wz / v->sx);
        p[1] = (float)((support_rand(s) * 4.0 - 2.0) * wz / v->sy);
        p[2] = (float)z;
        break;
    }
    case 1: /* any magnitude, either sign */
        for (int c = 0; c < 3; c++)
            p[c] = (float)ldexp(support_rand_u64(s) & 1 ? -1.0 : 1.0, (int)(support_rand_u64(s) % 280) - 150);
        break;
    case 2: /* any bits: NaN payloads, infinities, subnormals */
        for (int c = 0; c < 3; c++) p[c] = from_bits((uint32_t)support_rand_u64(s));
        break;
    case 3: /* hostile coordinates */
        for (int c = 0; c < 3; c++) p[c] = hostile[support_rand_u64(s) % NHOSTILE];
        break;
    case 4: { /* a few ulps from a frustum side or the guard band, at any depth */
        static const float zs[] = {-0.5f, -1.0f, -3.0f, -20.0f, -99.0f};
        double z = support_rand_u64(s) & 1 ? -(support_rand(s) * f) : zs[support_rand_u64(s) % 5];
        double wz = v->ortho ? 1.0 : -z;
        double edge = support_rand_u64(s) % 3 == 0 ? v->gx : 1.0, sgn = support_rand_u64(s) & 1 ? -1.0 : 1.0;
        int axis = (int)(support_rand_u64(s) & 1);
        p[axis] = ulps((float)(sgn * edge * wz / (axis ? v->sy : v->sx)), (int)(support_rand_u64(s) % 9) - 4);
        p[1 - axis] = (float)((support_rand(s) - 0.5) * wz / (axis ? v->sx : v->sy));
        p[2] = (float)z;
        break;
    }
    case 5: /* a few ulps from the near or the far plane */
        p[0] = (float)(support_rand(s) - 0.5) * 0.1f, p[1] = (float)(support_rand(s) - 0.5) * 0.1f;
        p[2] = ulps((float)-(support_rand_u64(s) & 1 ? n : f), (int)(support_rand_u64(s) % 9) - 4);
        break;
    case 6: { /* exactly half-way between two points of the fixed-point grid
               * in x or y (w a power of two, so every step is exact): the
               * rounding's tie, to even */
        int axis = (int)(support_rand_u64(s) & 1), size = axis ? v->height : v->width;
        int a = 0;
        while (!((size >> a) & 1)) a++;
        /* sx = t·128·size, size = 2^a·odd: t = (2j + 1)/2^(8 + a) puts sx
         * at odd·(2j + 1)/2 */
        double t = (double)(2 * (support_rand_u64(s) % (1u << (8 + a))) + 1) / (double)(1u << (8 + a));
        double w = v->ortho ? 1.0 : ldexp(1.0, (int)(support_rand_u64(s) % 5) - 2);
        double c = axis ? (1.0 - t) * w : (t - 1.0) * w, scale = axis ? v->sy : v->sx;
        float q = (float)(c / scale); /* then the nearest float x with (float)(x·scale) = c */
        for (int d = 1; d < 16 && (double)(float)(q * scale) != c; d++)
            q = ulps((float)(c / scale), d / 2 * (d & 1 ? 1 : -1));
        p[axis] = q;
        p[1 - axis] = (float)((support_rand(s) - 0.5) * w / (axis ? v->sx : v->sy));
        p[2] = v->ortho ? (float)-(n + support_rand(s) * (f - n)) : (float)-w;
        break;
    }
    default: { /* w tiny or zero, next to the eye */
        static const float zs[] = {-1e-30f, -1e-38f, -1e-40f, -FLT_TRUE_MIN, -0.0f, 0.0f, -FLT_MIN};
        static const float xs[] = {0.0f, -0.0f, FLT_TRUE_MIN, -1e-40f, 1e-30f, -1e-20f};
        p[0] = xs[support_rand_u64(s) % 6], p[1] = xs[support_rand_u64(s) % 6], p[2] = zs[support_rand_u64(s) % 7];
        break;
    }
    }
}

static void gen_normal(int k, uint64_t *s, float q[3]) {
    switch (k % 5) {
    case 0:
        for (int c = 0; c < 3; c++) q[c] = (float)(support_rand(s) * 2.0 - 1.0);
        break;
    case 1: /* lengths near the 1e-12 and 1e30 bounds of len², and beyond */
        for (int c = 0; c < 3; c++)
            q[c] = (float)((support_rand(s) - 0.5) * ldexp(1.0, (int)(support_rand_u64(s) % 120) - 60)) * 5.8e-7f;
        if (support_rand_u64(s) & 1) q[support_rand_u64(s) % 3] = ulps(5.7735026e14f, (int)(support_rand_u64(s) % 9) - 4);
        break;
    case 2:
        for (int c = 0; c < 3; c++) q[c] = hostile[support_rand_u64(s) % NHOSTILE];
        break;
    case 3:
        for (int c = 0; c < 3; c++) q[c] = from_bits((uint32_t)support_rand_u64(s));
        break;
    default:
        q[0] = q[1] = q[2] = 0.0f;
        q[support_rand_u64(s) % 3] = (float)ldexp(1.0, (int)(support_rand_u64(s) % 280) - 150);
        break;
    }
}

/* The planes, each with room for n vertices; every byte set to fill. */
static void verts_fill(xform_verts *xv, size_t n, int fill) {
    float *fp[] = {xv->vx, xv->vy, xv->vz, xv->nx, xv->ny, xv->nz, xv->d, xv->w};
    for (size_t k = 0; k < sizeof fp / sizeof *fp; k++) memset(fp[k], fill, n * sizeof(float));
    memset(xv->sx, fill, n * sizeof(int32_t));
    memset(xv->sy, fill, n * sizeof(int32_t));
    memset(xv->code, fill, n);
    memset(xv->normal_ok, fill, n);
}

static bool same_float(float a, float b) { return bits(a) == bits(b) || (isnan(a) && isnan(b)); }

/* got against want at [first, end), and got untouched (every byte 0x5a)
 * outside — and, without normals (the view's skip_normals), in the normal
 * planes everywhere; fails with the first difference. */
static void compare(const char *what, illum_isa isa, const xform_verts *got, const xform_verts *want,
                    const float *pos, const float *nrm, uint32_t first, uint32_t end, size_t n,
                    bool normals) {
    static const char *const names[] = {"vx", "vy", "vz", "nx", "ny", "nz", "d", "w"};
    const float *gf[] = {got->vx, got->vy, got->vz, got->nx, got->ny, got->nz, got->d, got->w};
    const float *wf[] = {want->vx, want->vy, want->vz, want->nx, want->ny, want->nz, want->d, want->w};
    for (size_t i = 0; i < n; i++) {
        const bool at = i >= first && i < end;
        char why[96] = "";
        for (int k = 0; k < 8 && !why[0]; k++) {
            const bool in = at && (normals || k < 3 || k > 5);
            bool projected = k < 6 || (in && !(want->code[i] & XFORM_NEEDS_CLIP));
            float expect = in && projected ? wf[k][i] : in ? 0.0f : from_bits(0x5a5a5a5au);
            if (!same_float(gf[k][i], expect))
                snprintf(why, sizeof why, "%s = %a (0x%08x), want %a (0x%08x)", names[k],
                         (double)gf[k][i], (unsigned)bits(gf[k][i]), (double)expect, (unsigned)bits(expect));
        }
        const bool in = at;
        const int32_t *gi[] = {got->sx, got->sy}, *wi[] = {want->sx, want->sy};
        for (int k = 0; k < 2 && !why[0]; k++) {
            int32_t expect = !in ? 0x5a5a5a5a : want->code[i] & XFORM_NEEDS_CLIP ? 0 : wi[k][i];
            if (gi[k][i] != expect)
                snprintf(why, sizeof why, "s%c = %ld, want %ld", "xy"[k], (long)gi[k][i], (long)expect);
        }
        if (!why[0] && got->code[i] != (in ? want->code[i] : 0x5a))
            snprintf(why, sizeof why, "code = %u, want %u", got->code[i], in ? want->code[i] : 0x5a);
        const unsigned ok = in && normals ? want->normal_ok[i] : 0x5a;
        if (!why[0] && got->normal_ok[i] != ok)
            snprintf(why, sizeof why, "normal_ok = %u, want %u", got->normal_ok[i], ok);
        if (why[0])
            fail_msg("%s, %s, range [%u, %u): vertex %zu%s: %s; position (%a, %a, %a), normal (%a, %a, %a)",
                     what, illum_isa_name(isa), (unsigned)first, (unsigned)end, i, in ? "" : " (outside)",
                     why, (double)pos[3 * i], (double)pos[3 * i + 1], (double)pos[3 * i + 2],
                     nrm ? (double)nrm[3 * i] : 0.0, nrm ? (double)nrm[3 * i + 1] : 0.0,
                     nrm ? (double)nrm[3 * i + 2] : 0.0);
    }
}

/* The subnormal flush of the workers (pool.c), on and off. */
#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#define HAVE_FLUSH 1
static unsigned long flush_on(void) {
    unsigned old = _mm_getcsr();
    _mm_setcsr(old | 0x8040u); /* FTZ | DAZ */
    return old;
}
static void flush_restore(unsigned long old) { _mm_setcsr((unsigned)old); }
#elif defined(__aarch64__)
#define HAVE_FLUSH 1
static unsigned long flush_on(void) {
    unsigned long old;
    __asm__ volatile("mrs %0, fpcr" : "=r"(old));
    __asm__ volatile("msr fpcr, %0" : : "r"(old | (1ul << 24))); /* FZ */
    return old;
}
static void flush_restore(unsigned long old) { __asm__ volatile("msr fpcr, %0" : : "r"(old)); }
#else
#define HAVE_FLUSH 0
#endif

typedef struct view_case {
    const char *name;
    illum_camera cam;
    int width, height;
    bool random_matrices; /* a random view and mesh transform (else the identity) */
} view_case;

static illum_camera cam_of(illum_projection p, float yfov, float ymag, float znear, float zfar) {
    illum_camera c = {.projection = p, .yfov = yfov, .ymag = ymag, .znear = znear, .zfar = zfar};
    for (int i = 0; i < 16; i++) c.view[i] = i % 5 == 0 ? 1.0f : 0.0f;
    return c;
}

static const view_case *view_cases(size_t *count) {
    static view_case cases[10];
    const illum_projection P = ILLUM_PROJECTION_PERSPECTIVE, O = ILLUM_PROJECTION_ORTHOGRAPHIC;
    cases[0] = (view_case){"perspective", cam_of(P, 0.7f, 0, 0.1f, 100.0f), 1920, 1080, false};
    cases[1] = (view_case){"perspective, infinite far", cam_of(P, 1.2f, 0, 0.5f, 0.0f), 333, 77, false};
    cases[2] = (view_case){"perspective, subnormal near", cam_of(P, 1.0f, 0, 1e-40f, 1.0f), 64, 64, false};
    cases[3] = (view_case){"perspective, 16384²", cam_of(P, 3.1f, 0, 1e-3f, 1e30f), 16384, 16384, false};
    cases[4] = (view_case){"perspective, 1 × 1, moved", cam_of(P, 0.3f, 0, 0.1f, 100.0f), 1, 1, true};
    cases[5] = (view_case){"orthographic", cam_of(O, 0, 2.0f, 0.5f, 20.0f), 640, 480, false};
    cases[6] = (view_case){"orthographic, far FLT_MAX", cam_of(O, 0, 1e-3f, 0.5f, FLT_MAX), 100, 50, false};
    cases[7] = (view_case){"orthographic, moved", cam_of(O, 0, 3.0f, 1.0f, 9.0f), 1920, 1080, true};
    cases[8] = (view_case){"orthographic, near 0", cam_of(O, 0, 1.0f, 0.0f, 0.0f), 64, 48, false};
    cases[9] = (view_case){"perspective, huge ymag", cam_of(P, 1e-30f, 0, 1e-30f, 1e-29f), 17, 4000, true};
    *count = sizeof cases / sizeof cases[0];
    return cases;
}

/* A random rotation-free but sheared, scaled, mirrored and moved matrix. */
static void random_matrix(uint64_t *s, float m[16], double scale) {
    for (int i = 0; i < 16; i++) m[i] = 0.0f;
    for (int c = 0; c < 3; c++)
        for (int r = 0; r < 3; r++) m[4 * c + r] = (float)((support_rand(s) - 0.5) * (r == c ? 2.0 * scale : 0.5 * scale));
    for (int r = 0; r < 3; r++) m[12 + r] = (float)((support_rand(s) - 0.5) * 4.0);
    m[15] = 1.0f;
}

enum { NV = 2000 };

/* Every ISA against ref_vertices for every view case, vertex family and
 * range; flush: under the subnormal flush. */
static void kernels_against_reference(bool flush) {
    size_t ncases;
    const view_case *cases = view_cases(&ncases);
    float *pos = malloc(3 * NV * sizeof(float)), *nrm = malloc(3 * NV * sizeof(float));
    assert_non_null(pos);
    assert_non_null(nrm);
    xform_verts got = {0}, want = {0};
    assert_true(xform_verts_reserve(&got, NV, false, NULL));
    assert_true(xform_verts_reserve(&want, NV, false, NULL));
    uint64_t seed = 12345;
    bool ran[ILLUM_ISA_COUNT] = {false};
    for (size_t vc = 0; vc < ncases; vc++) {
        const view_case *c = &cases[vc];
        illum_camera cam = c->cam;
        scene_mesh m = {.positions = pos, .normals = nrm, .vertex_count = NV};
        for (int i = 0; i < 16; i++) m.transform[i] = i % 5 == 0 ? 1.0f : 0.0f;
        if (c->random_matrices) {
            random_matrix(&seed, cam.view, 1.0);
            random_matrix(&seed, m.transform, vc == 9 ? 1e30 : 3.0);
        }
        xform_view v;
        xform_view_init(&cam, c->width, c->height, &v);
        for (uint32_t i = 0; i < NV; i++) {
            gen_position(&v, &cam, (int)(i % 8), &seed, &pos[3 * i]);
            gen_normal((int)(i / 7), &seed, &nrm[3 * i]);
        }
        xform_mesh xm;
        xform_mesh_init(&v, &m, &xm);
        /* ranges: all, odd offsets and lengths (tails of every size), one, none */
        const uint32_t ranges[][2] = {{0, NV}, {3, NV - 5}, {17, 17 + 13}, {NV - 1, NV}, {40, 40}, {5, 12}};
        for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; r++) {
            uint32_t first = ranges[r][0], end = ranges[r][1];
            for (int with_normals = 0; with_normals < 2; with_normals++) {
                const float *nr = with_normals || r == 0 ? nrm : NULL;
                m.normals = (float *)nr;
                unsigned long old = 0;
#if HAVE_FLUSH
                if (flush) old = flush_on();
#endif
                ref_vertices(&v, &xm, pos, nr, first, end, &want);
                for (int isa = ILLUM_ISA_SCALAR; isa < ILLUM_ISA_COUNT; isa++) {
                    if (!light_isa_supported((illum_isa)isa)) continue;
                    xform_view_set_isa(&v, (illum_isa)isa);
                    assert_int_equal(v.isa, isa);
                    for (int skip = 0; skip < 2; skip++) { /* flat's transform: no normals */
                        v.skip_normals = skip;
                        verts_fill(&got, NV, 0x5a);
                        xform_vertices(&v, &xm, &m, first, end, &got);
                        compare(c->name, (illum_isa)isa, &got, &want, pos, nr, first, end, NV, !skip);
                    }
                    v.skip_normals = false;
                    ran[isa] = true;
                }
#if HAVE_FLUSH
                if (flush) flush_restore(old);
#endif
            }
        }
    }
    for (int isa = ILLUM_ISA_SCALAR; isa < ILLUM_ISA_COUNT; isa++)
        print_message("%-7s %s\n", illum_isa_name((illum_isa)isa),
                      ran[isa] ? "= the per-vertex code, bit for bit"
                               : "skipped: not in this build or not on this CPU");
    xform_verts_free(&got, NULL);
    xform_verts_free(&want, NULL);
    free(pos);
    free(nrm);
}

static void kernels_bit_for_bit(void **state) {
    (void)state;
    kernels_against_reference(false);
}

static void kernels_bit_for_bit_flushed(void **state) {
    (void)state;
#if HAVE_FLUSH
    kernels_against_reference(true);
#else
    skip();
#endif
}

/* The case the rounding's NaN rule is for (xform_kernel.h, Projection): a
 * subnormal znear flushed to 0 lets a vertex at the eye through unclipped,
 * with 1/w = ∞ and x·(1/w) = NaN; llrint's answer there, 0, on every ISA. */
static void kernels_at_the_eye(void **state) {
    (void)state;
#if HAVE_FLUSH
    illum_camera cam = cam_of(ILLUM_PROJECTION_PERSPECTIVE, 1.0f, 0, 1e-40f, 1.0f);
    xform_view v;
    xform_view_init(&cam, 64, 64, &v);
    float pos[3 * 16] = {0}, nrm[3 * 16] = {0};
    for (int i = 0; i < 16; i++) pos[3 * i + 2] = i & 1 ? 0.0f : -0.0f;
    scene_mesh m = {.positions = pos, .normals = nrm, .vertex_count = 16};
    for (int i = 0; i < 16; i++) m.transform[i] = i % 5 == 0 ? 1.0f : 0.0f;
    xform_mesh xm;
    xform_mesh_init(&v, &m, &xm);
    xform_verts got = {0};
    assert_true(xform_verts_reserve(&got, 16, false, NULL));
    for (int isa = ILLUM_ISA_SCALAR; isa < ILLUM_ISA_COUNT; isa++) {
        if (!light_isa_supported((illum_isa)isa)) continue;
        xform_view_set_isa(&v, (illum_isa)isa);
        unsigned long old = flush_on();
        xform_vertices(&v, &xm, &m, 0, 16, &got);
        flush_restore(old);
        for (int i = 0; i < 16; i++) {
            assert_int_equal(got.code[i] & XFORM_NEEDS_CLIP, 0); /* it does pass */
            assert_true(isnan(got.d[i]));
            assert_int_equal(got.sx[i], 0);
            assert_int_equal(got.sy[i], 0);
        }
    }
    xform_verts_free(&got, NULL);
#else
    skip();
#endif
}

/* A kernel the build or the CPU lacks falls back to the scalar one. */
static void set_isa_falls_back(void **state) {
    (void)state;
    illum_camera cam = camera(ILLUM_PROJECTION_PERSPECTIVE, 20.0f);
    xform_view v;
    xform_view_init(&cam, 64, 64, &v);
    assert_int_equal(v.isa, ILLUM_ISA_SCALAR);
    assert_ptr_equal(v.kernel, xform_vertices_scalar);
    for (int isa = ILLUM_ISA_DEFAULT; isa <= ILLUM_ISA_COUNT; isa++) {
        xform_view_set_isa(&v, (illum_isa)isa);
        bool runs = isa != ILLUM_ISA_DEFAULT && isa != ILLUM_ISA_COUNT && light_isa_supported((illum_isa)isa);
        assert_int_equal(v.isa, runs ? isa : ILLUM_ISA_SCALAR);
        if (!runs) assert_ptr_equal(v.kernel, xform_vertices_scalar);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reversed_z),
        cmocka_unit_test(ortho_near_plane_huge_far),
        cmocka_unit_test(normals_and_faces),
        cmocka_unit_test(outcodes_and_projection),
        cmocka_unit_test(kernels_bit_for_bit),
        cmocka_unit_test(kernels_bit_for_bit_flushed),
        cmocka_unit_test(kernels_at_the_eye),
        cmocka_unit_test(set_isa_falls_back),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
