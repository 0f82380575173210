/* test_plane.c - the 2-D constrained Delaunay mesher: a square, a square
 * with one and two circular holes (either loop orientation), a very fine
 * hole in a coarse size field (grading), a spike (tiny input angle), and
 * bad input.  Invariants checked on every mesh: counterclockwise
 * triangles, area = domain area, every segment an edge of exactly one
 * triangle, every other edge shared by two triangles in opposite
 * directions, constrained Delaunay (no flip would help), input points
 * kept. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"
#include "surf/plane.h"

#define TP_PI 3.14159265358979323846

typedef struct tp_in {
    double xy[2 * 4096];
    int32_t seg[2 * 4096];
    int32_t npt, nseg;
} tp_in;

static tp_in tp_buf;

/* A closed loop of n points on a circle (ccw = 1 or cw). */
static void tp_circle(tp_in *in, double cx, double cy, double r, int32_t n, int ccw)
{
    int32_t i, base = in->npt;
    for (i = 0; i < n; i++) {
        double a = 2 * TP_PI * i / n * (ccw ? 1 : -1);
        in->xy[2 * in->npt] = cx + r * cos(a);
        in->xy[2 * in->npt + 1] = cy + r * sin(a);
        in->npt++;
        in->seg[2 * in->nseg] = base + i;
        in->seg[2 * in->nseg + 1] = base + (i + 1) % n;
        in->nseg++;
    }
}

/* The square [0, L]^2 with n segments a side, counterclockwise. */
static void tp_square(tp_in *in, double L, int32_t n)
{
    int32_t i, base = in->npt;
    for (i = 0; i < 4 * n; i++) {
        int side = i / n;
        double t = L * (i % n) / n, x, y;
        x = side == 0 ? t : side == 1 ? L : side == 2 ? L - t : 0;
        y = side == 0 ? 0 : side == 1 ? t : side == 2 ? L : L - t;
        in->xy[2 * in->npt] = x;
        in->xy[2 * in->npt + 1] = y;
        in->npt++;
        in->seg[2 * in->nseg] = base + i;
        in->seg[2 * in->nseg + 1] = base + (i + 1) % (4 * n);
        in->nseg++;
    }
}

static double tp_area(const double *xy, const int32_t *t)
{
    const double *a = xy + 2 * t[0], *b = xy + 2 * t[1], *c = xy + 2 * t[2];
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

typedef struct tp_edge {
    int32_t lo, hi, fwd, tri;
} tp_edge;

static int tp_edge_cmp(const void *pa, const void *pb)
{
    const tp_edge *a = (const tp_edge *)pa, *b = (const tp_edge *)pb;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi)
        return a->hi < b->hi ? -1 : 1;
    return 0;
}

static int tp_is_seg(const tp_in *in, int32_t a, int32_t b)
{
    int32_t i;
    for (i = 0; i < in->nseg; i++)
        if ((in->seg[2 * i] == a && in->seg[2 * i + 1] == b) ||
            (in->seg[2 * i] == b && in->seg[2 * i + 1] == a))
            return 1;
    return 0;
}

/* The opposite vertex of edge lo-hi in triangle t. */
static int32_t tp_opp(const int32_t *t, int32_t lo, int32_t hi)
{
    int i;
    for (i = 0; i < 3; i++)
        if (t[i] != lo && t[i] != hi)
            return t[i];
    return -1;
}

/* Every invariant; returns the number of violations. */
static int tp_check(const tp_in *in, const gr_plane_out *o, double area)
{
    int32_t i, k, nseg_edges = 0;
    int bad = 0;
    double sum = 0;
    tp_edge *e = (tp_edge *)malloc(sizeof(tp_edge) * 3 * (size_t)o->ntri);
    for (i = 0; i < 2 * in->npt; i++)
        bad += o->xy[i] != in->xy[i];
    for (i = 0; i < o->ntri; i++) {
        const int32_t *t = o->tri + 3 * i;
        bad += !(gr_orient2d(o->xy + 2 * t[0], o->xy + 2 * t[1], o->xy + 2 * t[2]) > 0);
        sum += tp_area(o->xy, t);
        for (k = 0; k < 3; k++) {
            int32_t a = t[k], b = t[(k + 1) % 3];
            tp_edge *x = e + 3 * i + k;
            x->lo = a < b ? a : b, x->hi = a < b ? b : a, x->fwd = a < b, x->tri = i;
        }
    }
    qsort(e, 3 * (size_t)o->ntri, sizeof(tp_edge), tp_edge_cmp);
    for (i = 0; i < 3 * o->ntri;) {
        int32_t j = i;
        while (j < 3 * o->ntri && tp_edge_cmp(e + i, e + j) == 0)
            j++;
        if (tp_is_seg(in, e[i].lo, e[i].hi)) {
            bad += j - i != 1;
            nseg_edges++;
        } else if (j - i != 2 || e[i].fwd == e[i + 1].fwd) {
            bad++;
        } else {
            const int32_t *t1 = o->tri + 3 * e[i].tri, *t2 = o->tri + 3 * e[i + 1].tri;
            int32_t y = tp_opp(t2, e[i].lo, e[i].hi);
            bad += gr_incircle(o->xy + 2 * t1[0], o->xy + 2 * t1[1], o->xy + 2 * t1[2],
                               o->xy + 2 * y) > 0;
        }
        i = j;
    }
    bad += nseg_edges != in->nseg;
    bad += fabs(sum - area) > 1e-9 * area;
    free(e);
    return bad;
}

static double tp_hole_area(double r, int32_t n)
{
    return 0.5 * n * r * r * sin(2 * TP_PI / n);
}

typedef struct tp_grade {
    double h, g;
    double cx, cy, r, s;
    double side;  /* segments of the unit square's border (0: none) */
} tp_grade;

/* h growing from s at the circle r around (cx, cy) with gradation g; at
 * least the border segments' length near the border (never split). */
static double tp_size(void *user, const double p[2])
{
    const tp_grade *z = (const tp_grade *)user;
    double d = fabs(hypot(p[0] - z->cx, p[1] - z->cy) - z->r);
    double db = fmin(fmin(p[0], 1 - p[0]), fmin(p[1], 1 - p[1]));
    double h = fmin(z->h, z->s + (z->g - 1) * d);
    return z->side > 0 ? fmax(h, z->side - (z->g - 1) * db) : h;
}

static double tp_uniform(void *user, const double p[2])
{
    (void)p;
    return *(const double *)user;
}

static double tp_mean_edge(const gr_plane_out *o)
{
    double s = 0;
    int32_t i, k;
    for (i = 0; i < o->ntri; i++)
        for (k = 0; k < 3; k++) {
            const double *a = o->xy + 2 * o->tri[3 * i + k];
            const double *b = o->xy + 2 * o->tri[3 * i + (k + 1) % 3];
            s += hypot(a[0] - b[0], a[1] - b[1]);
        }
    return s / (3.0 * o->ntri);
}

static void test_square(void)
{
    gr_ctx *ctx;
    gr_plane_out o;
    gr_plane_opts opt;
    double h = 0.1;
    tp_in *in = &tp_buf;
    memset(in, 0, sizeof *in);
    tp_square(in, 1.0, 10);
    memset(&opt, 0, sizeof opt);
    opt.size = tp_uniform;
    opt.size_user = &h;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    GR_CHECK_OK(ctx, gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, &opt, &o));
    GR_CHECK_EQ(tp_check(in, &o, 1.0), 0);
    GR_CHECK(o.min_angle >= 25.0);
    GR_CHECK_EQ(o.nbad, 0);
    GR_CHECK(tp_mean_edge(&o) > 0.8 * h && tp_mean_edge(&o) < 1.2 * h);
    printf("  square h 0.1: %d points %d triangles, min angle %.1f, mean edge %.3f\n", o.npt,
           o.ntri, o.min_angle, tp_mean_edge(&o));
    gr_plane_out_free(ctx, &o);
    /* quality only: the boundary points may be enough */
    GR_CHECK_OK(ctx, gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o));
    GR_CHECK_EQ(tp_check(in, &o, 1.0), 0);
    printf("  square, quality only: %d points, min angle %.1f\n", o.npt, o.min_angle);
    GR_CHECK(o.min_angle >= 25.0);
    gr_plane_out_free(ctx, &o);
    gr_ctx_destroy(ctx);
}

/* One hole (ccw then cw) and two holes. */
static void test_holes(void)
{
    gr_ctx *ctx;
    gr_plane_out o;
    gr_plane_opts opt;
    double h = 0.08;
    int ccw;
    tp_in *in = &tp_buf;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    memset(&opt, 0, sizeof opt);
    opt.size = tp_uniform;
    opt.size_user = &h;
    for (ccw = 0; ccw < 2; ccw++) {
        memset(in, 0, sizeof *in);
        tp_square(in, 1.0, 12);
        tp_circle(in, 0.5, 0.5, 0.2, 24, ccw);
        GR_CHECK_OK(ctx, gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, &opt, &o));
        GR_CHECK_EQ(tp_check(in, &o, 1.0 - tp_hole_area(0.2, 24)), 0);
        GR_CHECK(o.min_angle >= 25.0);
        gr_plane_out_free(ctx, &o);
    }
    memset(in, 0, sizeof *in);
    tp_circle(in, 0.3, 0.5, 0.15, 20, 1);
    tp_square(in, 1.0, 12);
    tp_circle(in, 0.72, 0.4, 0.1, 16, 0);
    GR_CHECK_OK(ctx, gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, &opt, &o));
    GR_CHECK_EQ(tp_check(in, &o, 1.0 - tp_hole_area(0.15, 20) - tp_hole_area(0.1, 16)), 0);
    GR_CHECK(o.min_angle >= 25.0);
    printf("  two holes: %d triangles, min angle %.1f\n", o.ntri, o.min_angle);
    gr_plane_out_free(ctx, &o);
    gr_ctx_destroy(ctx);
}

/* A hole with spacing 0.002 in a field growing to h = 0.5 with 1.2. */
static void test_grading(void)
{
    gr_ctx *ctx;
    gr_plane_out o;
    gr_plane_opts opt;
    tp_grade z;
    tp_in *in = &tp_buf;
    int32_t n = 300, i, k, nnear = 0, nfar = 0;
    double r = 0.1, near = 0, far = 0, worst = 0;
    memset(in, 0, sizeof *in);
    tp_square(in, 4.0, 8);
    tp_circle(in, 2.0, 2.0, r, n, 1);
    z.h = 0.5, z.g = 1.2, z.cx = 2, z.cy = 2, z.r = r, z.s = 2 * TP_PI * r / n, z.side = 0;
    memset(&opt, 0, sizeof opt);
    opt.size = tp_size;
    opt.size_user = &z;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    GR_CHECK_OK(ctx, gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, &opt, &o));
    GR_CHECK_EQ(tp_check(in, &o, 16.0 - tp_hole_area(r, n)), 0);
    GR_CHECK(o.min_angle >= 25.0);
    /* edges near the hole are near its spacing, far ones near h; the
     * size field is respected everywhere within a factor */
    for (i = 0; i < o.ntri; i++)
        for (k = 0; k < 3; k++) {
            const double *a = o.xy + 2 * o.tri[3 * i + k];
            const double *b = o.xy + 2 * o.tri[3 * i + (k + 1) % 3];
            double m[2], len = hypot(a[0] - b[0], a[1] - b[1]), d;
            m[0] = 0.5 * (a[0] + b[0]), m[1] = 0.5 * (a[1] + b[1]);
            d = hypot(m[0] - 2, m[1] - 2) - r;
            worst = fmax(worst, len / tp_size(&z, m));
            if (d < 0.01)
                near += len, nnear++;
            far += len / tp_size(&z, m), nfar++;
        }
    near /= nnear, far /= nfar;
    printf("  grading: %d triangles, min angle %.1f, mean edge near %.4f (s %.4f), mean edge/size %.2f, "
           "max edge/size %.2f\n",
           o.ntri, o.min_angle, near, z.s, far, worst);
    GR_CHECK(near < 2.0 * z.s);
    GR_CHECK(far > 0.8 && far < 1.2);
    GR_CHECK(worst < 2.0);
    gr_plane_out_free(ctx, &o);
    gr_ctx_destroy(ctx);
}

/* The closed polygon through corners c[0..nc-1], side k split in n[k]. */
static void tp_polygon(tp_in *in, const double *c, const int32_t *n, int32_t nc)
{
    int32_t k, i, base = in->npt;
    for (k = 0; k < nc; k++) {
        const double *a = c + 2 * k, *b = c + 2 * ((k + 1) % nc);
        for (i = 0; i < n[k]; i++) {
            double t = (double)i / n[k];
            in->xy[2 * in->npt] = a[0] + t * (b[0] - a[0]);
            in->xy[2 * in->npt + 1] = a[1] + t * (b[1] - a[1]);
            in->npt++;
        }
    }
    for (i = base; i < in->npt; i++) {
        in->seg[2 * in->nseg] = i;
        in->seg[2 * in->nseg + 1] = i + 1 < in->npt ? i + 1 : base;
        in->nseg++;
    }
}

/* A square with a spike of 4 degrees: the mesh is valid, and every
 * triangle out of the spike has its angles above 25 degrees. */
static void test_small_angle(void)
{
    gr_ctx *ctx;
    gr_plane_out o;
    tp_in *in = &tp_buf;
    double w = 0.6 * tan(2 * TP_PI / 180), h = 0.05, worst = 180;
    double c[14] = {0, 0, 1, 0, 1, 0, 1.6, 0.5, 1, 0, 1, 1, 0, 1};
    int32_t n[7] = {20, 10, 20, 20, 10, 20, 20}, i;
    gr_plane_opts opt;
    c[5] = 0.5 - w, c[9] = 0.5 + w;
    memset(in, 0, sizeof *in);
    tp_polygon(in, c, n, 7);
    memset(&opt, 0, sizeof opt);
    opt.size = tp_uniform;
    opt.size_user = &h;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    GR_CHECK_OK(ctx, gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, &opt, &o));
    GR_CHECK_EQ(tp_check(in, &o, 1.0 + 0.6 * w), 0);
    for (i = 0; i < o.ntri; i++) {
        const int32_t *t = o.tri + 3 * i;
        int k, away = 1;
        for (k = 0; k < 3; k++)
            if (o.xy[2 * t[k]] > 1.0)
                away = 0;
        if (away)
            worst = fmin(worst, gr_plane_min_angle(o.xy + 2 * t[0], o.xy + 2 * t[1],
                                                   o.xy + 2 * t[2]));
    }
    printf("  spike of 4 deg: min angle %.1f overall, %.1f out of the spike; %d left bad\n",
           o.min_angle, worst, o.nbad);
    GR_CHECK(worst >= 25.0);
    gr_plane_out_free(ctx, &o);
    gr_ctx_destroy(ctx);
}

static uint32_t tp_rng = 1;
static double tp_rand(void)
{
    tp_rng = tp_rng * 1664525u + 1013904223u;
    return (double)(tp_rng >> 8) / 16777216.0;
}

/* Random squares with random holes (sizes, node counts, orientations),
 * random uniform or graded sizes, and free points on a lattice (exactly
 * collinear with the square's sides), segments no longer than the size
 * and gaps no narrower: every invariant.  Segments are never split, so a
 * few triangles stay below 25 degrees next to coarse segments in steep
 * gradings (measured: 80 of 167209 triangles in 400 cases, worst 15.8). */
static void test_random(void)
{
    gr_ctx *ctx;
    tp_in *in = &tp_buf;
    int it, failures = 0, nfew = 0;
    long nbad = 0, ntri = 0;
    double worst = 180;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    for (it = 0; it < 40; it++) {
        gr_plane_out o;
        gr_plane_opts opt;
        tp_grade z;
        double cx[4], cy[4], r[4], area = 1.0, h = 0.03 + 0.3 * tp_rand(), s0;
        int32_t nh = (int32_t)(tp_rand() * 4), k, j, nside = (int32_t)ceil(1.0 / h);
        int rc, graded = tp_rand() < 0.5;
        s0 = 0.005 + 0.02 * tp_rand();
        memset(in, 0, sizeof *in);
        tp_square(in, 1.0, nside);
        for (k = 0; k < nh; k++) {
            int ok = 0, tries;
            for (tries = 0; tries < 50 && !ok; tries++) {
                /* gaps at least the segment length: segments are never split */
                double gap = 1.0 / nside;
                r[k] = 0.03 + 0.15 * tp_rand();
                cx[k] = r[k] + gap + (1 - 2 * r[k] - 2 * gap) * tp_rand();
                cy[k] = r[k] + gap + (1 - 2 * r[k] - 2 * gap) * tp_rand();
                ok = 2 * (r[k] + gap) < 1.0;
                for (j = 0; j < k; j++)
                    if (hypot(cx[k] - cx[j], cy[k] - cy[j]) < r[k] + r[j] + h)
                        ok = 0;
            }
            if (!ok)
                break;
            {
                /* segments no longer than the size there (never split) */
                double sp = k == 0 && graded ? s0 : fmin(h, 0.5 * r[k]);
                int32_t n = 3 + (int32_t)ceil(2 * TP_PI * r[k] / sp * (0.7 + 0.6 * tp_rand()));
                tp_circle(in, cx[k], cy[k], r[k], n, tp_rand() < 0.5);
                area -= tp_hole_area(r[k], n);
            }
        }
        nh = k;
        /* free points on a lattice, outside the holes' discs */
        for (k = 0; k < 12; k++) {
            double x = (1 + (int)(tp_rand() * 7)) / 8.0, y = (1 + (int)(tp_rand() * 7)) / 8.0;
            int inside = 0;
            for (j = 0; j < nh; j++)
                inside |= hypot(x - cx[j], y - cy[j]) < r[j] + 0.5 * h;
            for (j = 0; j < in->npt; j++)
                inside |= in->xy[2 * j] == x && in->xy[2 * j + 1] == y;
            if (inside)
                continue;
            in->xy[2 * in->npt] = x, in->xy[2 * in->npt + 1] = y;
            in->npt++;
        }
        memset(&opt, 0, sizeof opt);
        if (nh > 0 && graded) {
            z.h = h, z.g = 1.1 + 0.4 * tp_rand(), z.cx = cx[0], z.cy = cy[0], z.r = r[0];
            z.s = s0;
            z.side = 1.0 / nside;
            opt.size = tp_size;
            opt.size_user = &z;
        } else if (tp_rand() < 0.8) {
            opt.size = tp_uniform;
            opt.size_user = &h;
        }
        rc = gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, &opt, &o);
        if (rc != GR_OK) {
            printf("  case %d: %s\n", it, gr_ctx_message(ctx));
            failures++;
            continue;
        }
        if (tp_check(in, &o, area) != 0) {
            printf("  case %d: invariants broken\n", it);
            failures++;
        }
        worst = fmin(worst, o.min_angle);
        nfew += o.min_angle < 25.0;
        nbad += o.nbad;
        ntri += o.ntri;
        gr_plane_out_free(ctx, &o);
    }
    printf("  %d random cases: %d failed, %d with triangles below 25 degrees (%ld of %ld "
           "triangles), worst min angle %.1f\n", it, failures, nfew, nbad, ntri, worst);
    GR_CHECK_EQ(failures, 0);
    GR_CHECK(worst >= 12.0);
    GR_CHECK(nbad <= ntri / 500);
    gr_ctx_destroy(ctx);
}

static void test_bad_input(void)
{
    gr_ctx *ctx;
    gr_plane_out o;
    tp_in *in = &tp_buf;
    GR_CHECK_OK(ctx, gr_ctx_create(&ctx));
    /* crossing: a hole loop sticking out through the square's side */
    memset(in, 0, sizeof *in);
    tp_square(in, 1.0, 4);
    tp_circle(in, 0.93, 0.5, 0.2, 12, 1);
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "cross") != NULL);
    /* a point on a segment */
    memset(in, 0, sizeof *in);
    tp_square(in, 1.0, 4);
    tp_circle(in, 0.5, 0.5, 0.2, 4, 1);
    in->xy[2 * 16] = 0.5, in->xy[2 * 16 + 1] = 0.0;
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "coincide") != NULL);
    in->xy[2 * 16] = 0.6, in->xy[2 * 16 + 1] = 0.0;
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "lies on segment") != NULL);
    /* an open polyline */
    memset(in, 0, sizeof *in);
    tp_square(in, 1.0, 4);
    tp_circle(in, 0.5, 0.5, 0.2, 6, 1);
    in->nseg--;
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "loops") != NULL);
    /* ids, NaN, degenerate segment, too few, repeated segment */
    in->seg[3] = in->npt;
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_ERANGE);
    in->seg[3] = 2;
    in->xy[5] = NAN;
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EGEOM);
    in->xy[5] = 0;
    in->seg[3] = in->seg[2];
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EINVAL);
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, 2, in->seg, 1, NULL, &o), GR_EINVAL);
    memset(in, 0, sizeof *in);
    tp_square(in, 1.0, 2);
    in->seg[2 * in->nseg] = 0, in->seg[2 * in->nseg + 1] = 1;
    in->nseg++;
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "twice") != NULL);
    /* a self-crossing (bow-tie) loop */
    memset(in, 0, sizeof *in);
    tp_square(in, 1.0, 2);
    in->xy[16] = 0.2, in->xy[17] = 0.2, in->xy[18] = 0.8, in->xy[19] = 0.8;
    in->xy[20] = 0.8, in->xy[21] = 0.2, in->xy[22] = 0.2, in->xy[23] = 0.8;
    in->npt = 12;
    in->seg[16] = 8, in->seg[17] = 9, in->seg[18] = 9, in->seg[19] = 10;
    in->seg[20] = 10, in->seg[21] = 11, in->seg[22] = 11, in->seg[23] = 8;
    in->nseg = 12;
    GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, in->npt, in->seg, in->nseg, NULL, &o), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "cross") != NULL);
    /* the cap on new points */
    {
        gr_plane_opts opt;
        double h = 0.01;
        memset(&opt, 0, sizeof opt);
        opt.size = tp_uniform;
        opt.size_user = &h;
        opt.max_new = 50;
        GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, 8, in->seg, 8, &opt, &o), GR_EFAIL);
        opt.min_angle = 40;
        GR_CHECK_EQ(gr_plane_mesh(ctx, in->xy, 8, in->seg, 8, &opt, &o), GR_EINVAL);
    }
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_square);
    GR_RUN(test_holes);
    GR_RUN(test_grading);
    GR_RUN(test_small_angle);
    GR_RUN(test_random);
    GR_RUN(test_bad_input);
    return gr_test_end("test_plane");
}
