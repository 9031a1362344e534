/*
 * xform — the projection of SHADING.md §6 (reversed-Z: d = 1 at the near
 * plane, 0 at the far plane or at infinity), normals by the inverse
 * transpose under non-uniform scale and mirroring, the face normal's side,
 * outcodes, projection onto fixed point, and frustum culling of spheres.
 */
#include "setup.h"
#include "xform.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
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

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reversed_z),
        cmocka_unit_test(ortho_near_plane_huge_far),
        cmocka_unit_test(normals_and_faces),
        cmocka_unit_test(outcodes_and_projection),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
