/*
 * analytic — ray-cast spheres in double (analytic.h).
 *
 * Fit, per mesh, in world space: c0 the centre of the vertices' bounding
 * box, r0 the mean of (p − c0)·n, then c = mean(p − r0 n) and r the mean
 * of |p − c|; the mesh is accepted when every vertex passes both
 * tolerances. The board's vertices are symmetric in y and z but not in x
 * (the seam column), which is why the centre comes from p − r n and not
 * from the mean of p.
 *
 * Rays, in view space: perspective from the eye at the origin through
 * (x_ndc / sx, y_ndc / sy, −1); orthographic from (x_ndc / sx, y_ndc / sy, 0)
 * along −Z; sx, sy as xform_view_init computes them. Hits by the stable
 * quadratic (no cancellation at grazing rays).
 */
#include "analytic.h"
#include "light.h"
#include "scene.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* World position of vertex v and its world normal (inverse transpose of
 * the linear part, normalised). */
static void world_vertex(const scene_mesh *m, const double cof[9], uint32_t v, double p[3],
                         double n[3]) {
    const float *t = m->transform, *q = &m->positions[3 * v], *nn = &m->normals[3 * v];
    for (int r = 0; r < 3; r++) {
        p[r] = t[12 + r];
        for (int c = 0; c < 3; c++) p[r] += (double)t[4 * c + r] * q[c];
        n[r] = 0.0;
        for (int c = 0; c < 3; c++) n[r] += cof[3 * c + r] * nn[c];
    }
    double len = sqrt(dot3(n, n));
    for (int r = 0; r < 3; r++) n[r] = len > 0.0 ? n[r] / len : 0.0;
}

/* Cofactor matrix of the transform's linear part (the inverse transpose
 * times the determinant, whose sign is kept so normals stay outward). */
static void cofactors(const float t[16], double cof[9]) {
    double a[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) a[r][c] = t[4 * c + r];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            /* column-major: cof[3c + r] is entry (r, c) */
            cof[3 * c + r] = a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1];
        }
}

static bool fit_sphere(const scene_mesh *m, analytic_sphere *s) {
    if (!m->normals || m->vertex_count < 6 || m->triangle_count < 4) return false;
    double cof[9], lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    cofactors(m->transform, cof);
    double p[3], n[3];
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        world_vertex(m, cof, v, p, n);
        for (int c = 0; c < 3; c++) {
            if (!isfinite(p[c])) return false;
            lo[c] = fmin(lo[c], p[c]), hi[c] = fmax(hi[c], p[c]);
        }
    }
    double c0[3], r0 = 0.0, c[3] = {0, 0, 0}, r = 0.0;
    for (int k = 0; k < 3; k++) c0[k] = 0.5 * (lo[k] + hi[k]);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        world_vertex(m, cof, v, p, n);
        r0 += (p[0] - c0[0]) * n[0] + (p[1] - c0[1]) * n[1] + (p[2] - c0[2]) * n[2];
    }
    r0 /= m->vertex_count;
    if (!(r0 > 0.0)) return false;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        world_vertex(m, cof, v, p, n);
        for (int k = 0; k < 3; k++) c[k] += p[k] - r0 * n[k];
    }
    for (int k = 0; k < 3; k++) c[k] /= m->vertex_count;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        world_vertex(m, cof, v, p, n);
        double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        r += sqrt(dot3(d, d));
    }
    r /= m->vertex_count;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        world_vertex(m, cof, v, p, n);
        double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]}, len = sqrt(dot3(d, d));
        if (!(fabs(len - r) <= ANALYTIC_TOL * r)) return false;
        if (!(dot3(d, n) >= (1.0 - ANALYTIC_TOL) * len)) return false;
    }
    *s = (analytic_sphere){.centre = {c[0], c[1], c[2]}, .radius = r, .material = m->material};
    return true;
}

illum_result analytic_find_spheres(const illum_scene *scene, const illum_logger *logger,
                                   analytic_sphere **out, size_t *count) {
    assert(scene && out && count); /* logger may be NULL */
    *out = NULL, *count = 0;
    if (scene->mesh_count == 0) {
        illum_log(logger, ILLUM_LOG_ERROR, "analytic: the scene has no meshes");
        return ILLUM_UNSUPPORTED;
    }
    analytic_sphere *s = malloc(sizeof *s * scene->mesh_count);
    if (!s) return ILLUM_OUT_OF_MEMORY;
    for (size_t i = 0; i < scene->mesh_count; i++)
        if (!fit_sphere(&scene->meshes[i], &s[i])) {
            illum_log(logger, ILLUM_LOG_ERROR,
                      "analytic: mesh %zu is not a tessellated sphere (the analytic reference "
                      "needs a scene made of spheres only)", i);
            free(s);
            return ILLUM_UNSUPPORTED;
        }
    *out = s, *count = scene->mesh_count;
    return ILLUM_OK;
}

/* A sphere in view space, with what its shading needs in double. */
typedef struct view_sphere {
    double c[3], r2, r;
    light_point_d mat; /* ka, kd, ks, shininess */
    bool two_sided;
} view_sphere;

/* Nearest t > 0 along o + t d with view depth in [near, far] hitting s, and
 * whether it is the inside. */
static bool hit(const view_sphere *s, const double o[3], const double d[3], double znear,
                double zfar, double *t_out, bool *inside) {
    double oc[3] = {s->c[0] - o[0], s->c[1] - o[1], s->c[2] - o[2]};
    double a = dot3(d, d), b = dot3(d, oc), k = dot3(oc, oc) - s->r2;
    double disc = b * b - a * k;
    if (!(disc >= 0.0)) return false;
    double q = b + copysign(sqrt(disc), b);
    if (q == 0.0) return false;
    double t1 = k / q, t2 = q / a; /* the two roots */
    if (t1 > t2) {
        double tmp = t1;
        t1 = t2, t2 = tmp;
    }
    for (int i = 0; i < 2; i++) {
        double t = i ? t2 : t1;
        if (i && !s->two_sided) break; /* the far root is the inside */
        double z = -(o[2] + t * d[2]);
        if (t > 0.0 && z >= znear && (zfar <= 0.0 || z <= zfar)) {
            *t_out = t, *inside = i == 1;
            return true;
        }
    }
    return false;
}

illum_result analytic_render(const illum_scene *scene, const analytic_desc *desc,
                             illum_image *out) {
    assert(scene && desc && out);
    *out = (illum_image){0};
    int w = desc->width ? desc->width : 1920, h = desc->height ? desc->height : 1080;
    if (w < 1 || h < 1 || w > 16384 || h > 16384) return ILLUM_INVALID_ARGUMENT;
    analytic_sphere *sp;
    size_t ns;
    illum_result res = analytic_find_spheres(scene, &desc->logger, &sp, &ns);
    if (res != ILLUM_OK) return res;

    illum_camera cam;
    scene_camera(scene, (double)w / h, &cam);
    bool ortho = cam.projection == ILLUM_PROJECTION_ORTHOGRAPHIC;
    double view[16], sx, sy;
    for (int i = 0; i < 16; i++) view[i] = cam.view[i];
    if (ortho) sy = 1.0 / cam.ymag;
    else sy = 1.0 / tan(0.5 * cam.yfov);
    sx = sy / ((double)w / h);

    size_t nl = light_env_count(scene), n = (size_t)w * (size_t)h;
    light_src *lights = malloc(sizeof *lights * nl);
    light_src_d *lights_d = malloc(sizeof *lights_d * nl);
    view_sphere *vs = malloc(sizeof *vs * ns);
    float *rgba = malloc(sizeof(float) * 4 * n), *depth = desc->depth ? malloc(sizeof(float) * n) : NULL;
    if (!lights || !lights_d || !vs || !rgba || (desc->depth && !depth)) {
        res = ILLUM_OUT_OF_MEMORY;
        goto done;
    }
    light_env env;
    light_env_build(scene, view, desc->specular == ILLUM_SPECULAR_BLINN, ortho, lights, lights_d, &env);
    for (size_t i = 0; i < ns; i++) {
        const illum_material *m = &scene->materials[sp[i].material];
        view_sphere *v = &vs[i];
        for (int r = 0; r < 3; r++) {
            v->c[r] = view[12 + r];
            for (int c = 0; c < 3; c++) v->c[r] += view[4 * c + r] * sp[i].centre[c];
        }
        v->r = sp[i].radius, v->r2 = sp[i].radius * sp[i].radius;
        for (int c = 0; c < 3; c++) {
            v->mat.ka[c] = m->ka[c], v->mat.kd[c] = m->kd[c], v->mat.ks[c] = m->ks[c];
        }
        v->mat.shininess = m->shininess;
        v->two_sided = m->double_sided;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double xn = (x + 0.5) * 2.0 / w - 1.0, yn = 1.0 - (y + 0.5) * 2.0 / h;
            double o[3] = {0, 0, 0}, d[3] = {xn / sx, yn / sy, -1.0};
            if (ortho) o[0] = d[0], o[1] = d[1], d[0] = d[1] = 0.0;
            double best = INFINITY;
            size_t which = 0;
            bool inside = false;
            for (size_t i = 0; i < ns; i++) {
                double t;
                bool in;
                if (hit(&vs[i], o, d, cam.znear, cam.zfar, &t, &in) && t < best)
                    best = t, which = i, inside = in;
            }
            float *px = rgba + 4 * ((size_t)y * (size_t)w + (size_t)x);
            float *z = depth ? depth + (size_t)y * (size_t)w + (size_t)x : NULL;
            if (best == INFINITY) {
                px[0] = px[1] = px[2] = px[3] = 0.0f;
                if (z) *z = INFINITY;
                continue;
            }
            light_point_d pt = vs[which].mat;
            for (int c = 0; c < 3; c++) {
                pt.p[c] = o[c] + best * d[c];
                pt.n[c] = (pt.p[c] - vs[which].c[c]) / vs[which].r;
                if (inside) pt.n[c] = -pt.n[c];
            }
            double col[3];
            light_ref(&env, &pt, col);
            for (int c = 0; c < 3; c++) px[c] = (float)col[c];
            px[3] = 1.0f;
            if (z) *z = (float)-pt.p[2];
        }
    *out = (illum_image){.width = w, .height = h, .rgba = rgba, .depth = depth};
    rgba = depth = NULL;
done:
    free(rgba), free(depth), free(vs), free(lights), free(lights_d), free(sp);
    return res;
}
