/*
 * clip — homogeneous clipping: untouched triangles come back as they are,
 * what is cut lies on the planes and inside them, barycentrics reproduce
 * every clipped position, shared edges are cut alike from both sides.
 */
#include "clip.h"
#include "support.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

static const double GX = 8.0, GY = 8.0;

static bool inside(const double c[4]) {
    const double eps = 1e-9 * (1.0 + fabs(c[3]));
    return c[3] - c[2] >= -eps && c[2] >= -eps && fabs(c[0]) <= GX * c[3] + eps &&
           fabs(c[1]) <= GY * c[3] + eps;
}

static void untouched(void **state) {
    (void)state;
    double t[3][4] = {{-0.5, -0.5, 0.5, 1}, {0.5, -0.5, 0.5, 1}, {0, 0.5, 0.5, 1}};
    clip_vert out[CLIP_MAX_VERTS];
    assert_int_equal(clip_triangle(t, GX, GY, 0.0, out), 3);
    for (int v = 0; v < 3; v++) {
        assert_memory_equal(out[v].c, t[v], sizeof t[v]);
        for (int k = 0; k < 3; k++) assert_true(out[v].b[k] == (k == v ? 1.0 : 0.0));
    }
}

static void rejected(void **state) {
    (void)state;
    clip_vert out[CLIP_MAX_VERTS];
    double behind[3][4] = {{-1, -1, 2, -1}, {1, -1, 2, -1}, {0, 1, 2, -1}};    /* w < 0 */
    double right[3][4] = {{2, 0, 0.5, 1}, {3, 1, 0.5, 1}, {2.5, -1, 0.5, 1}};  /* x > w */
    double far[3][4] = {{0, 0, -0.1, 1}, {0.5, 0, -0.2, 1}, {0, 0.5, -0.1, 1}}; /* z < 0 */
    assert_int_equal(clip_triangle(behind, GX, GY, 0.0, out), 0);
    assert_int_equal(clip_triangle(right, GX, GY, 0.0, out), 0);
    assert_int_equal(clip_triangle(far, GX, GY, 0.0, out), 0);
}

/* Random triangles across the near plane, w = 0 and the guard band: every
 * output vertex inside every plane, and equal to the barycentric mix of the
 * input. */
static void random_cuts(void **state) {
    (void)state;
    uint64_t rng = 3;
    int cut = 0;
    for (int n = 0; n < 20000; n++) {
        double t[3][4];
        for (int v = 0; v < 3; v++) {
            double w = support_rand(&rng) * 4.0 - 1.0;
            t[v][0] = (support_rand(&rng) * 2 - 1) * 20.0;
            t[v][1] = (support_rand(&rng) * 2 - 1) * 20.0;
            t[v][2] = support_rand(&rng) * 3.0 - 0.5;
            t[v][3] = w;
        }
        clip_vert out[CLIP_MAX_VERTS];
        int m = clip_triangle(t, GX, GY, 0.0, out);
        assert_true(m == 0 || (m >= 3 && m <= CLIP_MAX_VERTS));
        cut += m > 3;
        for (int v = 0; v < m; v++) {
            assert_true(inside(out[v].c));
            assert_true(out[v].c[3] > 0.0);
            double sum = out[v].b[0] + out[v].b[1] + out[v].b[2];
            assert_true(fabs(sum - 1.0) < 1e-12);
            for (int k = 0; k < 4; k++) {
                double mix = out[v].b[0] * t[0][k] + out[v].b[1] * t[1][k] + out[v].b[2] * t[2][k];
                assert_true(fabs(mix - out[v].c[k]) <= 1e-9 * (1.0 + fabs(mix)));
            }
        }
    }
    assert_true(cut > 1000);
}

/* Two triangles sharing an edge that crosses the near plane: the cut point
 * on it is the same double in both, whichever way each walks the edge. */
static void shared_edge_cut_alike(void **state) {
    (void)state;
    double a[3][4] = {{-1, 0, 0.3, 1}, {1, 0.2, 3.0, -0.5}, {0, 1, 0.4, 1}};
    double b[3][4] = {{1, 0.2, 3.0, -0.5}, {-1, 0, 0.3, 1}, {0, -1, 0.4, 1}};
    clip_vert oa[CLIP_MAX_VERTS], ob[CLIP_MAX_VERTS];
    int na = clip_triangle(a, GX, GY, 0.0, oa), nb = clip_triangle(b, GX, GY, 0.0, ob);
    assert_true(na >= 3 && nb >= 3);
    /* the cut vertex on edge (−1, 0, 0.3, 1) — (1, 0.2, 3, −0.5): both have one */
    int found = 0;
    for (int i = 0; i < na; i++)
        for (int j = 0; j < nb; j++)
            if (fabs(oa[i].c[3] - a[0][3]) > 1e-12 && memcmp(oa[i].c, ob[j].c, sizeof oa[i].c) == 0) found++;
    assert_true(found >= 1);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(untouched),
        cmocka_unit_test(rejected),
        cmocka_unit_test(random_cuts),
        cmocka_unit_test(shared_edge_cut_alike),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
