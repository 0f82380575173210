/* bench_octree.c - octree build, nearest triangle, winding number, ray
 * parity and k nearest points, each against a reference measured in the
 * same run (libc qsort of as many doubles for the build; brute force on a
 * subset, extrapolated, for the queries).
 *
 *   bench_octree [build|nearest|winding|inside|knn]   (no argument: all)
 *
 * Surfaces: a closed bumpy sphere (a cube's faces gridded and pushed onto
 * r = 1 + 0.1 sin 3x sin 4y cos 2z), outward, node order as a mesher would
 * write it. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime, for the threaded batches */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "graft.h"

/* Process CPU seconds: the figures do not depend on how busy the machine
 * is (wall-clock times under load would mostly measure the other jobs). */
static double cpu_now(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

/* Wall-clock seconds: threaded batches spread CPU time over cores. */
static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct surf {
    int32_t nnode, ntri;
    double *xyz;
    int32_t *tri;
} surf;

static uint64_t rng = 0x243F6A8885A308D3ULL;
static double urand(void)
{
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return (double)((rng * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static int surf_make(surf *s, int n)
{
    static const double f[6][9] = {
        {0, 0, 0, 0, 0, 1, 0, 1, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1},
        {0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 1, 0, 0, 0, 1, 1, 0, 0},
        {0, 0, 0, 0, 1, 0, 1, 0, 0}, {0, 0, 1, 1, 0, 0, 0, 1, 0}};
    int face, i, j, a;
    int32_t nn = 0, nt = 0, m = n + 1;
    s->xyz = (double *)malloc(sizeof(double) * 3 * 6 * (size_t)m * (size_t)m);
    s->tri = (int32_t *)malloc(sizeof(int32_t) * 36 * (size_t)n * (size_t)n);
    if (!s->xyz || !s->tri)
        return -1;
    for (face = 0; face < 6; face++) {
        int32_t base = nn;
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                double *x = s->xyz + 3 * (size_t)nn, r, rr;
                for (a = 0; a < 3; a++)
                    x[a] = 2.0 * (f[face][a] + f[face][3 + a] * i / n + f[face][6 + a] * j / n) - 1.0;
                r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
                for (a = 0; a < 3; a++)
                    x[a] /= r;
                rr = 1.0 + 0.1 * sin(3 * x[0]) * sin(4 * x[1]) * cos(2 * x[2]);
                for (a = 0; a < 3; a++)
                    x[a] *= rr;
                nn++;
            }
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t p00 = base + j * m + i, p10 = p00 + 1, p01 = p00 + m, p11 = p01 + 1;
                int32_t *t = s->tri + 3 * (size_t)nt;
                t[0] = p00, t[1] = p10, t[2] = p11;
                t[3] = p00, t[4] = p11, t[5] = p01;
                nt += 2;
            }
    }
    s->nnode = nn;
    s->ntri = nt;
    return 0;
}

static void surf_free(surf *s)
{
    free(s->xyz);
    free(s->tri);
}

static void tri_xyz(const surf *s, int32_t i, double v[9])
{
    int k;
    for (k = 0; k < 3; k++)
        memcpy(v + 3 * k, s->xyz + 3 * (size_t)s->tri[3 * (size_t)i + k], 3 * sizeof(double));
}

/* Points near the surface: a random triangle's random point, moved off it
 * by up to +-1% of the radius. */
static double *near_points(const surf *s, int32_t n)
{
    double *p = (double *)malloc(sizeof(double) * 3 * (size_t)n);
    int32_t i;
    for (i = 0; i < n; i++) {
        double v[9], u = urand(), w = urand(), off = 0.02 * (urand() - 0.5);
        int a;
        if (u + w > 1)
            u = 1 - u, w = 1 - w;
        tri_xyz(s, (int32_t)(urand() * s->ntri), v);
        for (a = 0; a < 3; a++) {
            double x = v[a] + u * (v[3 + a] - v[a]) + w * (v[6 + a] - v[a]);
            p[3 * (size_t)i + a] = x * (1 + off);
        }
    }
    return p;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int want(const char *arg, const char *name)
{
    return !arg || strcmp(arg, name) == 0;
}

static void bench_build(gr_ctx *ctx)
{
    surf s;
    gr_octree *t;
    double t0, tb = 1e30, tw = 1e30, tq, *keys;
    int32_t i;
    int rep;
    if (surf_make(&s, 289)) /* 1 002 252 triangles */
        return;
    for (rep = 0; rep < 3; rep++) {
        t0 = cpu_now();
        if (gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t) != GR_OK) {
            printf("build failed: %s\n", gr_ctx_message(ctx));
            return;
        }
        t0 = cpu_now() - t0;
        if (t0 < tb)
            tb = t0;
        t0 = cpu_now();
        if (gr_octree_prepare_winding(ctx, t) != GR_OK) {
            printf("winding data failed: %s\n", gr_ctx_message(ctx));
            return;
        }
        t0 = cpu_now() - t0;
        if (t0 < tw)
            tw = t0;
        gr_octree_free(ctx, t);
    }
    keys = (double *)malloc(sizeof(double) * (size_t)s.ntri);
    for (i = 0; i < s.ntri; i++)
        keys[i] = urand();
    t0 = cpu_now();
    qsort(keys, (size_t)s.ntri, sizeof *keys, cmp_double);
    tq = cpu_now() - t0;
    printf("build:   %d triangles in %.3f s CPU (target < 1 s); libc qsort of as many doubles "
           "%.3f s: ratio %.2f; winding data (gr_octree_prepare_winding) %.3f s more\n",
           (int)s.ntri, tb, tq, tb / tq, tw);
    free(keys);
    surf_free(&s);
}

static void bench_nearest(gr_ctx *ctx)
{
    surf s;
    gr_octree *t;
    int32_t nq = 1000000, nb = 20, i, j;
    double *p, t0, tq, tbf, sum = 0, maxdiff = 0;
    if (surf_make(&s, 289))
        return;
    if (gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t) != GR_OK)
        return;
    p = near_points(&s, nq);
    t0 = cpu_now();
    for (i = 0; i < nq; i++) {
        double d;
        (void)gr_octree_nearest_tri(t, p + 3 * (size_t)i, NULL, &d);
        sum += d;
    }
    tq = cpu_now() - t0;
    t0 = cpu_now();
    for (i = 0; i < nb; i++) {
        double best = HUGE_VAL, v[9], cp[3], d;
        for (j = 0; j < s.ntri; j++) {
            tri_xyz(&s, j, v);
            d = gr_closest_point_tri(p + 3 * (size_t)i, v, cp);
            if (d < best)
                best = d;
        }
        (void)gr_octree_nearest_tri(t, p + 3 * (size_t)i, NULL, &d);
        if (fabs(d - best) > maxdiff)
            maxdiff = fabs(d - best);
    }
    tbf = (cpu_now() - t0) / nb;
    printf("nearest: %d queries near a %d-triangle surface, random order: %.2f M/s (target "
           ">= 1 M/s); brute force %.2f ms/query: speed-up %.0fx (max diff %g, mean d %.2e)\n",
           (int)nq, (int)s.ntri, nq / tq * 1e-6, tbf * 1e3, tbf / (tq / nq), maxdiff,
           sum / nq);
    { /* the same random points as one batch: Morton order, 1 and 2 threads */
        int32_t *id = (int32_t *)malloc(sizeof(int32_t) * (size_t)nq);
        double *dd = (double *)malloc(sizeof(double) * (size_t)nq), w0, tw, same = 0;
        t0 = cpu_now();
        (void)gr_octree_nearest_tris(ctx, t, nq, p, 1, id, NULL, dd);
        tq = cpu_now() - t0;
        w0 = wall_now();
        t0 = cpu_now();
        (void)gr_octree_nearest_tris(ctx, t, nq, p, 2, id, NULL, dd);
        tw = wall_now() - w0;
        for (i = 0; i < nq; i++)
            same += dd[i];
        printf("nearest: the same %d random queries as one batch (gr_octree_nearest_tris, sorted "
               "along the Morton curve): 1 thread %.2f M/s (CPU); 2 threads %.2f M/s wall "
               "(target >= 1 M/s; %.2f CPUs busy; answers %s)\n",
               (int)nq, nq / tq * 1e-6, nq / tw * 1e-6, (cpu_now() - t0) / tw,
               same == sum ? "identical" : "DIFFER");
        free(id);
        free(dd);
    }
    { /* the same points in surface order (as a mesher walks a front) */
        double *r = (double *)malloc(sizeof(double) * 3 * (size_t)nq);
        int32_t nper = nq / s.ntri + 1, at = 0;
        for (j = 0; j < s.ntri && at < nq; j++) {
            double v[9];
            int32_t k2;
            tri_xyz(&s, j, v);
            for (k2 = 0; k2 < nper && at < nq; k2++, at++) {
                double u = urand() / 2, w = urand() / 2, off = 0.02 * (urand() - 0.5);
                int a;
                for (a = 0; a < 3; a++)
                    r[3 * (size_t)at + a] =
                        (v[a] + u * (v[3 + a] - v[a]) + w * (v[6 + a] - v[a])) * (1 + off);
            }
        }
        t0 = cpu_now();
        for (i = 0; i < at; i++) {
            double d;
            (void)gr_octree_nearest_tri(t, r + 3 * (size_t)i, NULL, &d);
            sum += d;
        }
        tq = cpu_now() - t0;
        printf("nearest: %d queries near the surface, in surface order: %.2f M/s\n", (int)at,
               at / tq * 1e-6);
        free(r);
    }
    free(p);
    gr_octree_free(ctx, t);
    surf_free(&s);
}

static double winding_brute(const surf *s, const double p[3])
{
    double sum = 0;
    int32_t i;
    for (i = 0; i < s->ntri; i++) {
        double v[9], a[3], b[3], c[3], la, lb, lc, det, den;
        int k;
        tri_xyz(s, i, v);
        for (k = 0; k < 3; k++)
            a[k] = v[k] - p[k], b[k] = v[3 + k] - p[k], c[k] = v[6 + k] - p[k];
        la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
              a[2] * (b[0] * c[1] - b[1] * c[0]);
        den = la * lb * lc + (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * lc +
              (a[0] * c[0] + a[1] * c[1] + a[2] * c[2]) * lb +
              (b[0] * c[0] + b[1] * c[1] + b[2] * c[2]) * la;
        sum += 2 * atan2(det, den);
    }
    return sum / (4 * 3.14159265358979323846);
}

static void bench_winding(gr_ctx *ctx)
{
    surf s;
    gr_octree *t;
    int32_t nq = 1000000, nb = 100, i, nin = 0;
    double *p, t0, tq, tbf, maxerr = 0, maxnear = 0;
    if (surf_make(&s, 91)) /* 99 372 triangles */
        return;
    if (gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t) != GR_OK ||
        gr_octree_prepare_winding(ctx, t) != GR_OK)
        return;
    p = (double *)malloc(sizeof(double) * 3 * (size_t)nq);
    for (i = 0; i < 3 * nq; i++)
        p[i] = 2.4 * urand() - 1.2;
    t0 = cpu_now();
    for (i = 0; i < nq; i++)
        nin += gr_winding_number(t, p + 3 * (size_t)i) >= 0.5;
    tq = cpu_now() - t0;
    t0 = cpu_now();
    for (i = 0; i < nb; i++) {
        double e = fabs(winding_brute(&s, p + 3 * (size_t)i) - gr_winding_number(t, p + 3 * (size_t)i));
        if (e > maxerr)
            maxerr = e;
    }
    tbf = (cpu_now() - t0) / nb;
    {
        double *q = near_points(&s, nb);
        for (i = 0; i < nb; i++) {
            double e = fabs(winding_brute(&s, q + 3 * (size_t)i) - gr_winding_number(t, q + 3 * (size_t)i));
            if (e > maxnear)
                maxnear = e;
        }
        free(q);
    }
    {
        double *w = (double *)malloc(sizeof(double) * (size_t)nq), w0, t1, tw;
        int32_t nin2 = 0;
        t0 = cpu_now();
        (void)gr_winding_numbers(ctx, t, nq, p, 1, w);
        t1 = cpu_now() - t0;
        w0 = wall_now();
        t0 = cpu_now();
        (void)gr_winding_numbers(ctx, t, nq, p, 2, w);
        tw = wall_now() - w0;
        for (i = 0; i < nq; i++)
            nin2 += w[i] >= 0.5;
        printf("winding: the same points as one batch (gr_winding_numbers, Morton order): 1 "
               "thread %.2f s (CPU); 2 threads %.2f s wall (target < 5 s; %.2f CPUs busy; "
               "inside counts %s)\n",
               t1, tw, (cpu_now() - t0) / tw, nin2 == nin ? "identical" : "DIFFER");
        free(w);
    }
    printf("winding: %d points against a %d-triangle closed surface in %.2f s (target < 5 s), "
           "%.0f%% inside; brute force %.2f ms/point: speed-up %.0fx; max |w - exact| %.1e "
           "(random), %.1e (near the surface)\n",
           (int)nq, (int)s.ntri, tq, 100.0 * nin / nq, tbf * 1e3, tbf / (tq / nq), maxerr,
           maxnear);
    free(p);
    gr_octree_free(ctx, t);
    surf_free(&s);
}

static void bench_inside(gr_ctx *ctx)
{
    surf s;
    gr_octree *t;
    int32_t nq = 200000, i, agree = 0;
    double *p, t0, tq, tw;
    if (surf_make(&s, 91))
        return;
    if (gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t) != GR_OK ||
        gr_octree_prepare_winding(ctx, t) != GR_OK)
        return;
    p = (double *)malloc(sizeof(double) * 3 * (size_t)nq);
    for (i = 0; i < 3 * nq; i++)
        p[i] = 2.4 * urand() - 1.2;
    t0 = cpu_now();
    for (i = 0; i < nq; i++)
        agree += gr_point_inside(t, p + 3 * (size_t)i) == 1;
    tq = cpu_now() - t0;
    t0 = cpu_now();
    for (i = 0; i < nq; i++)
        agree -= gr_winding_number(t, p + 3 * (size_t)i) >= 0.5;
    tw = cpu_now() - t0;
    printf("inside:  %d exact ray-parity tests (%d-triangle surface) %.2f M/s; winding "
           "number %.2f M/s: ratio %.2f; inside counts differ by %d\n",
           (int)nq, (int)s.ntri, nq / tq * 1e-6, nq / tw * 1e-6, tq / tw, (int)agree);
    free(p);
    gr_octree_free(ctx, t);
    surf_free(&s);
}

static void bench_knn(gr_ctx *ctx)
{
    int32_t n = 1000000, nq = 200000, nb = 20, k = 8, i, j, idx[8];
    double *x = (double *)malloc(sizeof(double) * 3 * (size_t)n), dist[8], t0, tb, tq, tbf;
    gr_octree *t;
    for (i = 0; i < 3 * n; i++)
        x[i] = urand();
    t0 = cpu_now();
    if (gr_octree_build_points(ctx, x, n, &t) != GR_OK)
        return;
    tb = cpu_now() - t0;
    t0 = cpu_now();
    for (i = 0; i < nq; i++)
        (void)gr_octree_knn_points(t, x + 3 * (size_t)(i * 5), k, idx, dist);
    tq = cpu_now() - t0;
    t0 = cpu_now();
    for (i = 0; i < nb; i++) {
        double best = HUGE_VAL;
        const double *p = x + 3 * (size_t)i;
        for (j = 0; j < n; j++) {
            double dx = x[3 * (size_t)j] - p[0] + 1e-3, dy = x[3 * (size_t)j + 1] - p[1],
                   dz = x[3 * (size_t)j + 2] - p[2], d = dx * dx + dy * dy + dz * dz;
            if (d < best)
                best = d;
        }
        dist[0] += best;
    }
    tbf = (cpu_now() - t0) / nb;
    printf("knn:     build over %d points %.3f s; %d-nearest %.2f M queries/s; brute-force "
           "1-nearest scan %.2f ms: speed-up %.0fx\n",
           (int)n, tb, (int)k, nq / tq * 1e-6, tbf * 1e3, tbf / (tq / nq));
    gr_octree_free(ctx, t);
    free(x);
}

int main(int argc, char **argv)
{
    gr_ctx *ctx;
    const char *arg = argc > 1 ? argv[1] : NULL;
    if (gr_ctx_create(&ctx) != GR_OK)
        return 1;
    if (want(arg, "build"))
        bench_build(ctx);
    if (want(arg, "nearest"))
        bench_nearest(ctx);
    if (want(arg, "winding"))
        bench_winding(ctx);
    if (want(arg, "inside"))
        bench_inside(ctx);
    if (want(arg, "knn"))
        bench_knn(ctx);
    gr_ctx_destroy(ctx);
    return 0;
}
