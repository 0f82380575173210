/* test_boolean.c - surface Boolean union (gr_surf_union): two overlapping
 * cubes and three boxes with triple points (volume by the divergence
 * theorem against the analytic value), a
 * sphere through a box, a cube inside a cube, disjoint cubes (unchanged),
 * the wbn half model (open only on y = 0) and gr_surf_mesh on its union.
 * Every result is checked watertight (each edge in two triangles running
 * it in opposite directions, or on the symmetry plane) and free of
 * self-intersections (gr_surface_intersections). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"
#include "core/hash.h"

/* dst = dst + src, src's zone tags shifted by tag_shift. */
static int tb_append(gr_ctx *ctx, gr_mesh *dst, const gr_mesh *src, int32_t tag_shift)
{
    gr_mesh r;
    int32_t i;
    gr_mesh_init(&r);
    r.nnode = dst->nnode + src->nnode;
    r.ntri = dst->ntri + src->ntri;
    r.nzone = dst->nzone + src->nzone;
    r.xyz = (double *)gr_alloc(ctx, (size_t)r.nnode, 3 * sizeof(double));
    r.tri = (int32_t *)gr_alloc(ctx, (size_t)r.ntri, 3 * sizeof(int32_t));
    r.tri_zone = (int32_t *)gr_alloc(ctx, (size_t)r.ntri, sizeof(int32_t));
    r.zone = (gr_zone *)gr_alloc(ctx, (size_t)r.nzone, sizeof(gr_zone));
    if (!r.xyz || !r.tri || !r.tri_zone || !r.zone)
        return GR_ENOMEM;
    if (dst->nnode)
        memcpy(r.xyz, dst->xyz, 3 * (size_t)dst->nnode * sizeof(double));
    memcpy(r.xyz + 3 * (size_t)dst->nnode, src->xyz, 3 * (size_t)src->nnode * sizeof(double));
    for (i = 0; i < 3 * dst->ntri; i++)
        r.tri[i] = dst->tri[i];
    for (i = 0; i < 3 * src->ntri; i++)
        r.tri[3 * dst->ntri + i] = src->tri[i] + dst->nnode;
    for (i = 0; i < dst->ntri; i++)
        r.tri_zone[i] = dst->tri_zone[i];
    for (i = 0; i < src->ntri; i++)
        r.tri_zone[dst->ntri + i] = src->tri_zone[i] + tag_shift;
    for (i = 0; i < dst->nzone; i++)
        r.zone[i] = dst->zone[i];
    for (i = 0; i < src->nzone; i++) {
        r.zone[dst->nzone + i] = src->zone[i];
        r.zone[dst->nzone + i].tag += tag_shift;
    }
    gr_mesh_free(ctx, dst);
    *dst = r;
    return GR_OK;
}

static int tb_shape(gr_ctx *ctx, gr_mesh *dst, const char *kind, int32_t n, double radius,
                    double ax, double ay, double az, int32_t tag_shift)
{
    gr_shape_opts o;
    gr_mesh s;
    int rc;
    memset(&o, 0, sizeof o);
    o.n = n;
    o.radius = radius;
    o.at[0] = ax;
    o.at[1] = ay;
    o.at[2] = az;
    gr_mesh_init(&s);
    rc = gr_shape_make(ctx, kind, &o, &s);
    if (rc == GR_OK)
        rc = tb_append(ctx, dst, &s, tag_shift);
    gr_mesh_free(ctx, &s);
    return rc;
}

static double tb_volume(const gr_mesh *m)
{
    double v = 0.0;
    int32_t t;
    for (t = 0; t < m->ntri; t++) {
        const double *a = m->xyz + 3 * m->tri[3 * t], *b = m->xyz + 3 * m->tri[3 * t + 1],
                     *c = m->xyz + 3 * m->tri[3 * t + 2];
        v += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return v / 6.0;
}

/* Volume of a half model open on y = 0: flux of (0, y, 0), which is zero
 * through the plane; only triangles with zone tag `zone` (-1: all). */
static double tb_half_volume(const gr_mesh *m, int32_t zone)
{
    double v = 0.0;
    int32_t t;
    for (t = 0; t < m->ntri; t++) {
        const double *a = m->xyz + 3 * m->tri[3 * t], *b = m->xyz + 3 * m->tri[3 * t + 1],
                     *c = m->xyz + 3 * m->tri[3 * t + 2];
        double ny = (c[0] - a[0]) * (b[2] - a[2]) - (c[2] - a[2]) * (b[0] - a[0]);
        if (zone >= 0 && m->tri_zone[t] != zone)
            continue;
        v += (a[1] + b[1] + c[1]) / 3.0 * ny / 2.0;
    }
    return v;
}

/* Edges not in exactly two opposite triangles, except open edges with
 * both ends on coordinate[sym_axis] = 0; zero-area triangles count too. */
static long tb_bad_edges(gr_ctx *ctx, const gr_mesh *m, int sym_axis)
{
    gr_hash h;
    int32_t *cnt, t, ne = 0;
    long bad = 0;
    size_t i;
    cnt = (int32_t *)gr_calloc(ctx, 3 * (size_t)m->ntri + 1, 2 * sizeof *cnt);
    if (!cnt || gr_hash_init(ctx, &h, 2, 3 * (size_t)m->ntri) != GR_OK)
        return -1;
    for (t = 0; t < m->ntri; t++) {
        int k;
        for (k = 0; k < 3; k++) {
            int32_t e[2], old;
            e[0] = m->tri[3 * t + k];
            e[1] = m->tri[3 * t + (k + 1) % 3];
            if (e[0] == e[1])
                bad++;
            gr_hash_put(ctx, &h, e, ne, &old);
            if (old < 0)
                old = ne++;
            cnt[2 * old]++;
            cnt[2 * old + 1] += e[0] < e[1] ? 1 : -1;
        }
    }
    for (i = 0; i < h.cap; i++) {
        const int32_t *e = h.keys + 2 * i;
        int32_t v = h.vals[i];
        if (e[0] < 0)
            continue;
        if (cnt[2 * v] == 2 && cnt[2 * v + 1] == 0)
            continue;
        if (cnt[2 * v] == 1 && sym_axis >= 0 && m->xyz[3 * e[0] + sym_axis] == 0.0 &&
            m->xyz[3 * e[1] + sym_axis] == 0.0)
            continue;
        bad++;
    }
    gr_hash_free(ctx, &h);
    gr_free(ctx, cnt);
    return bad;
}

static long tb_crossings(gr_ctx *ctx, const gr_mesh *m)
{
    int64_t n = -1;
    int32_t a, b;
    if (gr_surface_intersections(ctx, m, &n, &a, &b) != GR_OK)
        return -1;
    return (long)n;
}

static void tb_two_cubes(void)
{
    gr_ctx *ctx;
    gr_mesh in, out;
    int64_t nis = 0;
    /* [-0.5,0.5]^3 and [-0.1,0.9]x[-0.2,0.8]x[-0.3,0.7]: overlap 0.6*0.7*0.8 */
    double want = 2.0 - 0.6 * 0.7 * 0.8;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    gr_mesh_init(&in);
    gr_mesh_init(&out);
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 3, 0, 0.0, 0.0, 0.0, 0));
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 4, 0, 0.4, 0.3, 0.2, 100));
    GR_CHECK_OK(ctx, gr_surf_union(ctx, &in, -1, 0.0, &out, &nis));
    GR_CHECK(nis > 0);
    GR_CHECK_NEAR(tb_volume(&out), want, 1e-9 * want);
    GR_CHECK_EQ(tb_bad_edges(ctx, &out, -1), 0);
    GR_CHECK_EQ(tb_crossings(ctx, &out), 0);
    GR_CHECK_EQ(out.nzone, 12);
    gr_mesh_free(ctx, &in);
    gr_mesh_free(ctx, &out);
    gr_ctx_destroy(ctx);
}

/* Three boxes: the curves of each pair cross at triple points. */
static void tb_three_boxes(void)
{
    gr_ctx *ctx;
    gr_mesh in, out;
    int64_t nis = 0;
    /* A = [-.5,.5]^3, B = A + (.31,.22,.13), C = A + (-.23,.37,.17):
     * inclusion-exclusion over the box overlaps */
    double ab = 0.69 * 0.78 * 0.87, ac = 0.77 * 0.63 * 0.83, bc = 0.46 * 0.85 * 0.96;
    double abc = 0.46 * 0.63 * 0.83, want = 3.0 - ab - ac - bc + abc;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    gr_mesh_init(&in);
    gr_mesh_init(&out);
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 3, 0, 0.0, 0.0, 0.0, 0));
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 3, 0, 0.31, 0.22, 0.13, 100));
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 4, 0, -0.23, 0.37, 0.17, 200));
    GR_CHECK_OK(ctx, gr_surf_union(ctx, &in, -1, 0.0, &out, &nis));
    GR_CHECK(nis > 0);
    GR_CHECK_NEAR(tb_volume(&out), want, 1e-9 * want);
    GR_CHECK_EQ(tb_bad_edges(ctx, &out, -1), 0);
    GR_CHECK_EQ(tb_crossings(ctx, &out), 0);
    gr_mesh_free(ctx, &in);
    gr_mesh_free(ctx, &out);
    gr_ctx_destroy(ctx);
}

static void tb_sphere_box(void)
{
    gr_ctx *ctx;
    gr_mesh in, out, box, sph;
    int64_t nis = 0;
    double vb, vs, v;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    gr_mesh_init(&in);
    gr_mesh_init(&out);
    gr_mesh_init(&box);
    gr_mesh_init(&sph);
    GR_CHECK_OK(ctx, tb_shape(ctx, &box, "box", 5, 0, 0.0, 0.0, 0.0, 0));
    GR_CHECK_OK(ctx, tb_shape(ctx, &sph, "sphere", 16, 0.4, 0.47, 0.07, 0.03, 0));
    vb = tb_volume(&box);
    vs = tb_volume(&sph);
    GR_CHECK_OK(ctx, tb_append(ctx, &in, &box, 0));
    GR_CHECK_OK(ctx, tb_append(ctx, &in, &sph, 100));
    GR_CHECK_OK(ctx, gr_surf_union(ctx, &in, -1, 0.0, &out, &nis));
    GR_CHECK(nis > 0);
    v = tb_volume(&out);
    GR_CHECK(v > vb + 0.1 * vs && v < vb + 0.9 * vs);
    GR_CHECK_EQ(tb_bad_edges(ctx, &out, -1), 0);
    GR_CHECK_EQ(tb_crossings(ctx, &out), 0);
    gr_mesh_free(ctx, &in);
    gr_mesh_free(ctx, &out);
    gr_mesh_free(ctx, &box);
    gr_mesh_free(ctx, &sph);
    gr_ctx_destroy(ctx);
}

static void tb_disjoint_and_nested(void)
{
    gr_ctx *ctx;
    gr_mesh in, out, big;
    int64_t nis = 1;
    int32_t t;
    int same = 1;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    gr_mesh_init(&in);
    gr_mesh_init(&out);
    gr_mesh_init(&big);
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 3, 0, 0.0, 0.0, 0.0, 0));
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 2, 0, 3.0, 0.1, 0.0, 100));
    GR_CHECK_OK(ctx, gr_surf_union(ctx, &in, -1, 0.0, &out, &nis));
    GR_CHECK_EQ(nis, 0);
    GR_CHECK_EQ(out.ntri, in.ntri);
    GR_CHECK_EQ(out.nnode, in.nnode);
    for (t = 0; t < 3 * in.ntri && out.ntri == in.ntri; t++)
        same &= out.tri[t] == in.tri[t];
    GR_CHECK(same);
    GR_CHECK_NEAR(tb_volume(&out), 2.0, 1e-12);
    gr_mesh_free(ctx, &in);
    gr_mesh_free(ctx, &out);
    /* a small sphere inside a box disappears */
    GR_CHECK_OK(ctx, tb_shape(ctx, &big, "box", 3, 0, 0.0, 0.0, 0.0, 0));
    GR_CHECK_OK(ctx, tb_append(ctx, &in, &big, 0));
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "sphere", 8, 0.2, 0.1, 0.05, 0.0, 100));
    GR_CHECK_OK(ctx, gr_surf_union(ctx, &in, -1, 0.0, &out, &nis));
    GR_CHECK_EQ(nis, 0);
    GR_CHECK_EQ(out.ntri, big.ntri);
    GR_CHECK_NEAR(tb_volume(&out), 1.0, 1e-12);
    gr_mesh_free(ctx, &in);
    gr_mesh_free(ctx, &out);
    gr_mesh_free(ctx, &big);
    gr_ctx_destroy(ctx);
}

static void tb_bad_input(void)
{
    gr_ctx *ctx;
    gr_mesh in, out;
    int64_t nis;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    gr_mesh_init(&in);
    gr_mesh_init(&out);
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 2, 0, 0.0, 0.0, 0.0, 0));
    in.ntri--; /* open */
    GR_CHECK_EQ(gr_surf_union(ctx, &in, -1, 0.0, &out, &nis), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "not closed") != NULL);
    in.ntri++;
    GR_CHECK_EQ(gr_surf_union(ctx, &in, 3, 0.0, &out, &nis), GR_EINVAL);
    /* a second box sharing a face plane: coplanar contact */
    GR_CHECK_OK(ctx, tb_shape(ctx, &in, "box", 2, 0, 0.5, 0.5, 0.0, 100));
    GR_CHECK_EQ(gr_surf_union(ctx, &in, -1, 0.0, &out, &nis), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "not supported") != NULL);
    GR_CHECK_EQ(out.ntri, 0);
    gr_mesh_free(ctx, &in);
    gr_ctx_destroy(ctx);
}

/* Allocation failures: make the k-th allocation fail, for every k until
 * the union succeeds; each failure is GR_ENOMEM with nothing leaked
 * (LeakSanitizer under make check) and an empty output. */
typedef struct tb_alloc { long left; } tb_alloc;

static void *tb_realloc(void *user, void *p, size_t n)
{
    tb_alloc *a = (tb_alloc *)user;
    if (n == 0) {
        free(p);
        return NULL;
    }
    if (a->left-- == 0)
        return NULL;
    return realloc(p, n);
}

static void tb_alloc_failures(void)
{
    gr_ctx *ctx, *base;
    gr_mesh in, out;
    tb_alloc a;
    int64_t nis;
    long k;
    int rc = GR_ENOMEM, bad = 0;
    GR_CHECK_OK(NULL, gr_ctx_create(&base));
    gr_mesh_init(&in);
    GR_CHECK_OK(base, tb_shape(base, &in, "box", 2, 0, 0.0, 0.0, 0.0, 0));
    GR_CHECK_OK(base, tb_shape(base, &in, "box", 2, 0, 0.3137, 0.2219, 0.1313, 100));
    GR_CHECK_OK(base, tb_shape(base, &in, "box", 2, 0, -0.2291, 0.3703, 0.1741, 200));
    for (k = 0; rc == GR_ENOMEM && k < 100000; k++) {
        a.left = 1;
        if (gr_ctx_create_with(&ctx, tb_realloc, &a) != GR_OK)
            break;
        a.left = k;
        gr_mesh_init(&out);
        rc = gr_surf_union(ctx, &in, -1, 0.0, &out, &nis);
        if (rc != GR_OK && (rc != GR_ENOMEM || out.ntri != 0 || out.xyz != NULL))
            bad++;
        gr_mesh_free(ctx, &out);
        gr_ctx_destroy(ctx);
    }
    GR_CHECK_EQ(rc, GR_OK);
    GR_CHECK_EQ(bad, 0);
    GR_CHECK(k > 10);
    gr_mesh_free(base, &in);
    gr_ctx_destroy(base);
}

static void tb_wbn(void)
{
    gr_ctx *ctx;
    gr_mesh in, out, sm;
    gr_shape_opts o;
    gr_surf_opts so;
    gr_surf_report rep;
    int64_t nis = 0;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    gr_mesh_init(&in);
    gr_mesh_init(&out);
    gr_mesh_init(&sm);
    memset(&o, 0, sizeof o);
    o.n = 8;
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "wbn", &o, &in));
    GR_CHECK_OK(ctx, gr_surf_union(ctx, &in, 1, 0.0, &out, &nis));
    GR_CHECK(nis > 0);
    GR_CHECK(out.ntri > 0);
    GR_CHECK_EQ(out.nzone, in.nzone);
    GR_CHECK_EQ(tb_bad_edges(ctx, &out, 1), 0);
    GR_CHECK_EQ(tb_crossings(ctx, &out), 0);
    {
        const gr_zone *body = NULL;
        int32_t z;
        for (z = 0; z < in.nzone; z++)
            if (strcmp(in.zone[z].name, "body") == 0)
                body = &in.zone[z];
        GR_CHECK(body != NULL);
        if (body) {
            double vb = tb_half_volume(&in, body->tag), vs = tb_half_volume(&in, -1),
                   vu = tb_half_volume(&out, -1);
            GR_CHECK(vb > 0.0 && vu > vb && vu < vs);
        }
    }
    memset(&so, 0, sizeof so);
    so.size = 0.25;
    GR_CHECK_OK(ctx, gr_surf_mesh(ctx, &out, &so, &sm, &rep));
    GR_CHECK(sm.ntri > 0);
    GR_CHECK_EQ(tb_bad_edges(ctx, &sm, 1), 0);
    gr_mesh_free(ctx, &in);
    gr_mesh_free(ctx, &out);
    gr_mesh_free(ctx, &sm);
    gr_ctx_destroy(ctx);
}

/* Two 8 x 8 boxes at offsets off their grid: for many offsets an edge of
 * one box crosses an edge of the other, or passes within rounding of it,
 * so one point is constructed twice from different planes (before the
 * tolerance merge, 144 of the 343 offsets of {0.37, 0.41, 0.29, 0.3, 0.2,
 * 0.45, 0.33}^3 failed; so did 54 of these 64).  Every offset must
 * give the exact union volume, closed and uncrossed. */
static void tb_offset_sweep(void)
{
    static const double off[] = {0.37, 0.2, 0.45, 0.33};
    const int n = (int)(sizeof off / sizeof off[0]);
    int i, j, k, bad = 0;
    gr_ctx *ctx;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            for (k = 0; k < n; k++) {
                gr_mesh in, out;
                int64_t nis = 0;
                double ov = (1 - off[i]) * (1 - off[j]) * (1 - off[k]), want = 2.0 - ov;
                int ok;
                gr_mesh_init(&in);
                gr_mesh_init(&out);
                ok = tb_shape(ctx, &in, "box", 8, 0, 0.0, 0.0, 0.0, 0) == GR_OK &&
                     tb_shape(ctx, &in, "box", 8, 0, off[i], off[j], off[k], 100) == GR_OK &&
                     gr_surf_union(ctx, &in, -1, 0.0, &out, &nis) == GR_OK &&
                     fabs(tb_volume(&out) - want) <= 1e-9 * want &&
                     tb_bad_edges(ctx, &out, -1) == 0 && tb_crossings(ctx, &out) == 0;
                if (!ok && bad++ < 3)
                    fprintf(stderr, "  offset (%g, %g, %g): %s\n", off[i], off[j], off[k],
                            gr_ctx_message(ctx));
                gr_mesh_free(ctx, &in);
                gr_mesh_free(ctx, &out);
            }
    GR_CHECK_EQ(bad, 0);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(tb_two_cubes);
    GR_RUN(tb_three_boxes);
    GR_RUN(tb_offset_sweep);
    GR_RUN(tb_sphere_box);
    GR_RUN(tb_disjoint_and_nested);
    GR_RUN(tb_bad_input);
    GR_RUN(tb_alloc_failures);
    GR_RUN(tb_wbn);
    return gr_test_end("test_boolean");
}
