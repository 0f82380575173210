/* test_farfield.c - the far-field box: the full box (closed, every edge in
 * two faces in opposite directions, area and divergence-theorem volume of
 * the box, normals inward, edges about h, shared box-edge nodes); the half
 * box around hole loops on the symmetry plane closed by a hole-side
 * surface (tents over the loops), loops either way round, every loop edge
 * used once by the symmetry face, loop node ids kept, grading from the
 * loop spacing; the symmetry face left open without loops; bad input;
 * every allocation failing in turn. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"

#define TF_PI 3.14159265358979323846

typedef struct tf_edge {
    int32_t lo, hi, fwd;
} tf_edge;

static int tf_edge_cmp(const void *pa, const void *pb)
{
    const tf_edge *a = (const tf_edge *)pa, *b = (const tf_edge *)pb;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    return a->hi < b->hi ? -1 : a->hi > b->hi;
}

/* Violations of: every edge in exactly two triangles, once each way. */
static int tf_closed(const int32_t *tri, int32_t ntri)
{
    tf_edge *e = (tf_edge *)malloc(sizeof(tf_edge) * 3 * (size_t)ntri);
    int32_t i, k, bad = 0, n = 3 * ntri;
    for (i = 0; i < ntri; i++)
        for (k = 0; k < 3; k++) {
            int32_t a = tri[3 * i + k], b = tri[3 * i + (k + 1) % 3];
            e[3 * i + k].lo = a < b ? a : b;
            e[3 * i + k].hi = a < b ? b : a;
            e[3 * i + k].fwd = a < b;
        }
    qsort(e, (size_t)n, sizeof(tf_edge), tf_edge_cmp);
    for (i = 0; i < n; i += 2)
        if (i + 1 >= n || tf_edge_cmp(e + i, e + i + 1) != 0 || e[i].fwd == e[i + 1].fwd ||
            (i + 2 < n && tf_edge_cmp(e + i, e + i + 2) == 0)) {
            bad++;
            while (i + 1 < n && tf_edge_cmp(e + i, e + i + 1) == 0)
                i++;
            i--;
        }
    free(e);
    return bad;
}

static void tf_normal(const double *xyz, const int32_t *t, double n[3])
{
    const double *a = xyz + 3 * t[0], *b = xyz + 3 * t[1], *c = xyz + 3 * t[2];
    double u[3], v[3];
    int k;
    for (k = 0; k < 3; k++)
        u[k] = b[k] - a[k], v[k] = c[k] - a[k];
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
}

/* Sum of det(b - a, c - a, o - a) / 6 with o = origin: the enclosed
 * volume when normals point into it. */
static double tf_volume(const double *xyz, const int32_t *tri, int32_t ntri)
{
    double s = 0;
    int32_t i;
    for (i = 0; i < ntri; i++) {
        const double *a = xyz + 3 * tri[3 * i];
        double n[3];
        tf_normal(xyz, tri + 3 * i, n);
        s -= (n[0] * a[0] + n[1] * a[1] + n[2] * a[2]) / 6.0;
    }
    return s;
}

static double tf_area(const double *xyz, const int32_t *tri, int32_t ntri)
{
    double s = 0, n[3];
    int32_t i;
    for (i = 0; i < ntri; i++) {
        tf_normal(xyz, tri + 3 * i, n);
        s += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return s;
}

static double tf_len(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* Smallest angle of a 3-D triangle, degrees. */
static double tf_min_angle(const double *xyz, const int32_t *t)
{
    double m = 180;
    int k;
    for (k = 0; k < 3; k++) {
        const double *p = xyz + 3 * t[k], *q = xyz + 3 * t[(k + 1) % 3];
        const double *r = xyz + 3 * t[(k + 2) % 3];
        double a = tf_len(q, r), b = tf_len(p, r), c = tf_len(p, q);
        double cosang = (b * b + c * c - a * a) / (2 * b * c);
        m = fmin(m, acos(fmax(-1.0, fmin(1.0, cosang))) * 180 / TF_PI);
    }
    return m;
}

static void tf_opts(gr_farfield_opts *o, double h)
{
    memset(o, 0, sizeof *o);
    o->lo[0] = -1, o->lo[1] = 0, o->lo[2] = -0.5;
    o->hi[0] = 1.5, o->hi[1] = 1.0, o->hi[2] = 1.0;
    o->h = h;
    o->sym_axis = -1;
    o->box_zone = 7;
    o->sym_zone = 9;
}

static void test_box(void)
{
    gr_ctx *ctx;
    gr_farfield_opts o;
    double *xyz, vol, area, lsum = 0, amin = 180, c[3] = {0.25, 0.5, 0.25};
    int32_t nnode = 2, *tri = NULL, *zone = NULL, ntri = 0, i, k, off = 0, badn = 0;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    xyz = (double *)gr_alloc(ctx, 6, sizeof(double));
    for (i = 0; i < 6; i++)
        xyz[i] = 100 + i;
    tf_opts(&o, 0.2);
    GR_CHECK_OK(ctx, gr_farfield_make(ctx, &xyz, &nnode, &o, &tri, &zone, &ntri));
    for (i = 0; i < 6; i++)
        GR_CHECK_EQ(xyz[i], 100 + i);
    GR_CHECK_EQ(tf_closed(tri, ntri), 0);
    area = tf_area(xyz, tri, ntri);
    vol = tf_volume(xyz, tri, ntri);
    GR_CHECK_NEAR(area, 2 * (2.5 * 1 + 1 * 1.5 + 2.5 * 1.5), 1e-9);
    GR_CHECK_NEAR(vol, 2.5 * 1 * 1.5, 1e-9);
    for (i = 0; i < ntri; i++) {
        const int32_t *t = tri + 3 * i;
        double n[3], d = 0;
        tf_normal(xyz, t, n);
        for (k = 0; k < 3; k++) {
            d += n[k] * (c[k] - xyz[3 * t[0] + k]);
            lsum += tf_len(xyz + 3 * t[k], xyz + 3 * t[(k + 1) % 3]);
            off += t[k] < 2 || t[k] >= nnode;
        }
        badn += !(d > 0);
        GR_CHECK_EQ(zone[i], 7);
        amin = fmin(amin, tf_min_angle(xyz, t));
    }
    for (i = 2; i < nnode; i++) {
        const double *x = xyz + 3 * i;
        int on = 0;
        for (k = 0; k < 3; k++)
            on += x[k] == o.lo[k] || x[k] == o.hi[k];
        off += on == 0;
    }
    GR_CHECK_EQ(badn, 0);
    GR_CHECK_EQ(off, 0);
    GR_CHECK(amin >= 25.0);
    GR_CHECK(lsum / (3.0 * ntri) > 0.8 * o.h && lsum / (3.0 * ntri) < 1.2 * o.h);
    printf("  box h 0.2: %d nodes, %d triangles, area %.12g, volume %.12g, min angle %.1f, "
           "mean edge %.3f\n", (int)(nnode - 2), (int)ntri, area, vol, amin,
           lsum / (3.0 * ntri));
    gr_free(ctx, xyz);
    gr_free(ctx, tri);
    gr_free(ctx, zone);
    /* no existing nodes at all */
    xyz = NULL, nnode = 0;
    o.h = 3;
    GR_CHECK_OK(ctx, gr_farfield_make(ctx, &xyz, &nnode, &o, &tri, &zone, &ntri));
    GR_CHECK_EQ(tf_closed(tri, ntri), 0);
    GR_CHECK_NEAR(tf_volume(xyz, tri, ntri), 3.75, 1e-12);
    GR_CHECK_EQ(nnode, 8);
    gr_free(ctx, xyz);
    gr_free(ctx, tri);
    gr_free(ctx, zone);
    gr_ctx_destroy(ctx);
}

/* A model on the symmetry plane y = 0: loop nodes on an ellipse (x, z)
 * and a tent (apex at y = height) over each loop, oriented into the
 * volume outside the tent. */
typedef struct tf_model {
    double xyz[3 * 2048];
    int32_t nnode;
    int32_t start[8], node[2048], nloop;
    int32_t tri[3 * 2048], ntri;
    double tent_volume;
} tf_model;

static tf_model tf_buf;

static void tf_add_loop(tf_model *m, double cx, double cz, double rx, double rz, int32_t n,
                        int ccw, double height)
{
    int32_t i, base = m->nnode, apex;
    double area = 0.5 * n * rx * rz * sin(2 * TF_PI / n);
    m->start[m->nloop] = m->nnode - m->nloop; /* apices are not loop nodes */
    for (i = 0; i < n; i++) {
        double a = 2 * TF_PI * i / n * (ccw ? 1 : -1);
        double *x = m->xyz + 3 * m->nnode;
        x[0] = cx + rx * cos(a), x[1] = 0, x[2] = cz + rz * sin(a);
        m->node[m->start[m->nloop] + i] = m->nnode++;
    }
    apex = m->nnode++;
    m->xyz[3 * apex] = cx, m->xyz[3 * apex + 1] = height, m->xyz[3 * apex + 2] = cz;
    for (i = 0; i < n; i++) {
        int32_t *t = m->tri + 3 * m->ntri++;
        double nrm[3], out[3], d;
        t[0] = base + i, t[1] = base + (i + 1) % n, t[2] = apex;
        tf_normal(m->xyz, t, nrm);
        out[0] = m->xyz[3 * t[0]] - cx, out[1] = 0, out[2] = m->xyz[3 * t[0] + 2] - cz;
        d = nrm[0] * out[0] + nrm[2] * out[2];
        if (d < 0) /* normals point out of the tent, into the volume */
            t[0] = base + (i + 1) % n, t[1] = base + i;
    }
    m->nloop++;
    m->start[m->nloop] = m->nnode - m->nloop;
    m->tent_volume += area * height / 3;
}

/* The wanted size at x on the plane: min(h, s_i + 0.2 |x - x_i|) over
 * the loop nodes, by brute force. */
static double tf_size(const tf_model *m, double h, const double *x)
{
    int32_t k, i;
    double best = h;
    for (k = 0; k < m->nloop; k++) {
        int32_t n = m->start[k + 1] - m->start[k];
        const int32_t *ln = m->node + m->start[k];
        for (i = 0; i < n; i++) {
            const double *p = m->xyz + 3 * ln[i];
            double s = 0.5 * (tf_len(p, m->xyz + 3 * ln[(i + 1) % n]) +
                              tf_len(p, m->xyz + 3 * ln[(i + n - 1) % n]));
            best = fmin(best, s + 0.2 * tf_len(p, x));
        }
    }
    return best;
}

static void test_symmetry(void)
{
    gr_ctx *ctx;
    gr_farfield_opts o;
    tf_model *m = &tf_buf;
    double *xyz, vol, emax = 0, enear = 0, amin = 180, ratio = 0, abox = 180;
    int32_t nnode, *tri, *zone, ntri, i, k, nsym = 0, nuse = 0, bad = 0, nnear = 0;
    int32_t *all;
    memset(m, 0, sizeof *m);
    tf_add_loop(m, -0.2, 0.2, 0.3, 0.1, 150, 1, 0.3);  /* spacing ~0.0087 */
    tf_add_loop(m, 0.9, 0.5, 0.15, 0.15, 60, 0, 0.2);  /* the other way round */
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    nnode = m->nnode;
    xyz = (double *)gr_alloc(ctx, 3 * (size_t)nnode, sizeof(double));
    memcpy(xyz, m->xyz, sizeof(double) * 3 * (size_t)nnode);
    tf_opts(&o, 0.25);
    o.sym_axis = 1;
    o.sym_value = 0;
    o.nloop = m->nloop;
    o.loop_start = m->start;
    o.loop_node = m->node;
    GR_CHECK_OK(ctx, gr_farfield_make(ctx, &xyz, &nnode, &o, &tri, &zone, &ntri));
    GR_CHECK(memcmp(xyz, m->xyz, sizeof(double) * 3 * (size_t)m->nnode) == 0);
    /* the box plus the tents: closed, consistent, encloses box - tents */
    all = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)(ntri + m->ntri));
    memcpy(all, tri, sizeof(int32_t) * 3 * (size_t)ntri);
    memcpy(all + 3 * ntri, m->tri, sizeof(int32_t) * 3 * (size_t)m->ntri);
    GR_CHECK_EQ(tf_closed(all, ntri + m->ntri), 0);
    vol = tf_volume(xyz, all, ntri + m->ntri);
    GR_CHECK_NEAR(vol, 2.5 * 1 * 1.5 - m->tent_volume, 1e-9);
    /* sym face: zone, every loop edge once, loop ids kept, grading */
    for (i = 0; i < ntri; i++) {
        const int32_t *t = tri + 3 * i;
        int on = 1;
        for (k = 0; k < 3; k++)
            on &= xyz[3 * t[k] + 1] == 0.0;
        bad += on != (zone[i] == 9);
        if (!on)
            abox = fmin(abox, tf_min_angle(xyz, t));
        if (!on)
            continue;
        nsym++;
        amin = fmin(amin, tf_min_angle(xyz, t));
        for (k = 0; k < 3; k++) {
            int32_t a = t[k], b = t[(k + 1) % 3];
            double len = tf_len(xyz + 3 * a, xyz + 3 * b), mid[3];
            int j;
            for (j = 0; j < 3; j++)
                mid[j] = 0.5 * (xyz[3 * a + j] + xyz[3 * b + j]);
            ratio = fmax(ratio, len / tf_size(m, o.h, mid));
            emax = fmax(emax, len);
            if (a < m->nnode && b < m->nnode) {
                nuse++;
            } else if (a < m->nnode || b < m->nnode) {
                enear += len;
                nnear++;
            }
        }
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK_EQ(nuse, 150 + 60);
    GR_CHECK(amin >= 25.0);
    GR_CHECK(abox >= 25.0);
    GR_CHECK(ratio < 1.7);
    GR_CHECK(emax < 1.3 * o.h);
    GR_CHECK(enear / nnear < 2.0 * 0.0087);
    printf("  half box, 2 loops (210 nodes): %d triangles (%d on the symmetry face), volume "
           "%.12g = box - tents, min angle %.1f on the face (%.1f on the others), edges at the loops %.4f, "
           "longest %.3f, longest edge / wanted size %.2f\n", (int)ntri, (int)nsym, vol, amin,
           abox, enear / nnear, emax, ratio);
    free(all);
    gr_free(ctx, xyz);
    gr_free(ctx, tri);
    gr_free(ctx, zone);
    /* without loops the symmetry face is left open for the caller */
    xyz = NULL, nnode = 0;
    o.nloop = 0;
    o.h = 0.5;
    GR_CHECK_OK(ctx, gr_farfield_make(ctx, &xyz, &nnode, &o, &tri, &zone, &ntri));
    GR_CHECK_EQ(tf_closed(tri, ntri), 2 * (5 + 3));
    GR_CHECK_NEAR(tf_area(xyz, tri, ntri), 2 * (2.5 * 1 + 1 * 1.5) + 2.5 * 1.5, 1e-9);
    gr_free(ctx, xyz);
    gr_free(ctx, tri);
    gr_free(ctx, zone);
    gr_ctx_destroy(ctx);
}

/* Run with a copy of the model's nodes; returns the status. */
static int tf_run(gr_ctx *ctx, const tf_model *m, gr_farfield_opts *o)
{
    double *xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    int32_t nnode = m->nnode, *tri = NULL, *zone = NULL, ntri = -1;
    int rc;
    memcpy(xyz, m->xyz, sizeof(double) * 3 * (size_t)m->nnode);
    o->nloop = m->nloop;
    o->loop_start = m->start;
    o->loop_node = m->node;
    rc = gr_farfield_make(ctx, &xyz, &nnode, o, &tri, &zone, &ntri);
    if (rc != GR_OK && (nnode != m->nnode || tri || zone || ntri != 0))
        rc = 99; /* outputs touched on failure */
    gr_free(ctx, xyz);
    gr_free(ctx, tri);
    gr_free(ctx, zone);
    return rc;
}

static void test_bad_input(void)
{
    gr_ctx *ctx;
    gr_farfield_opts o;
    tf_model *m = &tf_buf;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    tf_opts(&o, 0.5);
    o.sym_axis = 1, o.sym_value = 0;
    /* crossing loops */
    memset(m, 0, sizeof *m);
    tf_add_loop(m, 0.0, 0.2, 0.3, 0.1, 20, 1, 0.3);
    tf_add_loop(m, 0.25, 0.2, 0.2, 0.2, 20, 0, 0.3);
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "cross") != NULL);
    printf("  %s\n", gr_ctx_message(ctx));
    /* a node off the plane */
    memset(m, 0, sizeof *m);
    tf_add_loop(m, 0.0, 0.2, 0.3, 0.1, 20, 1, 0.3);
    m->xyz[3 * 5 + 1] = 1e-17;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "off the symmetry plane") != NULL);
    m->xyz[3 * 5 + 1] = 0;
    /* a node outside the face, a node twice, an id out of range */
    m->xyz[3 * 5] = 7;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EGEOM);
    m->xyz[3 * 5] = 0.1;
    m->node[7] = m->node[3];
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "twice") != NULL);
    m->node[7] = m->nnode;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_ERANGE);
    m->node[7] = 7;
    /* a self-crossing loop (node 5 moved across) */
    m->xyz[3 * 5] = 0.0, m->xyz[3 * 5 + 2] = 0.0;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EGEOM);
    printf("  %s\n", gr_ctx_message(ctx));
    memset(m, 0, sizeof *m);
    tf_add_loop(m, 0.0, 0.2, 0.3, 0.1, 20, 1, 0.3);
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_OK);
    /* options */
    o.sym_value = 0.5;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    o.sym_value = 0;
    o.h = 0;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    o.h = 1e-7;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    o.h = 0.5;
    o.gradation = 0.5;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    o.gradation = 0;
    o.hi[2] = o.lo[2];
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    o.hi[2] = 1;
    o.sym_axis = -1;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    o.sym_axis = 3;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    o.sym_axis = 1;
    m->start[1] = 2;
    GR_CHECK_EQ(tf_run(ctx, m, &o), GR_EINVAL);
    GR_CHECK_EQ(gr_farfield_make(ctx, NULL, NULL, &o, NULL, NULL, NULL), GR_EINVAL);
    gr_ctx_destroy(ctx);
}

static long tf_fail_at, tf_calls;

static void *tf_failing_realloc(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (++tf_calls == tf_fail_at)
        return NULL;
    return realloc(ptr, size);
}

/* Every allocation failing in turn: GR_ENOMEM (or GR_OK after a failed
 * shrink), the caller's nodes and counts untouched, nothing leaked (ASan). */
static void test_alloc_failures(void)
{
    tf_model *m = &tf_buf;
    gr_farfield_opts o;
    long k, n = 0, nfail = 0;
    memset(m, 0, sizeof *m);
    tf_add_loop(m, 0.2, 0.3, 0.2, 0.1, 16, 1, 0.2);
    tf_opts(&o, 0.5);
    o.sym_axis = 1, o.sym_value = 0;
    for (k = 1; k == 1 || k <= n + 1; k++) {
        gr_ctx *ctx;
        double *xyz;
        int32_t nnode = m->nnode, *tri = NULL, *zone = NULL, ntri = -1;
        int rc;
        tf_fail_at = k == 1 ? -1 : k;
        tf_calls = 0;
        gr_ctx_create_with(&ctx, tf_failing_realloc, NULL);
        xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
        if (!xyz) {
            gr_ctx_destroy(ctx);
            continue;
        }
        memcpy(xyz, m->xyz, sizeof(double) * 3 * (size_t)m->nnode);
        o.nloop = m->nloop, o.loop_start = m->start, o.loop_node = m->node;
        rc = gr_farfield_make(ctx, &xyz, &nnode, &o, &tri, &zone, &ntri);
        if (k == 1)
            n = tf_calls;
        if (rc == GR_OK) {
            GR_CHECK(ntri > 0 && nnode > m->nnode);
        } else {
            nfail++;
            GR_CHECK_EQ(rc, GR_ENOMEM);
            GR_CHECK_EQ(nnode, m->nnode);
            GR_CHECK(tri == NULL && zone == NULL && ntri == 0);
            GR_CHECK(memcmp(xyz, m->xyz, sizeof(double) * 3 * (size_t)m->nnode) == 0);
        }
        gr_free(ctx, xyz);
        gr_free(ctx, tri);
        gr_free(ctx, zone);
        gr_ctx_destroy(ctx);
    }
    printf("  %ld allocations, %ld failed runs\n", n, nfail);
    GR_CHECK(n > 20);
    GR_CHECK(nfail > n / 2);
}

int main(void)
{
    GR_RUN(test_box);
    GR_RUN(test_symmetry);
    GR_RUN(test_bad_input);
    GR_RUN(test_alloc_failures);
    return gr_test_end("test_farfield");
}
