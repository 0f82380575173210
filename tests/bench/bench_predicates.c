/* bench_predicates.c - cost of gr_orient3d against a plain double 3x3
 * determinant measured in the same run (target: ratio <= 1.5 on random
 * input), and the cost on near-degenerate and exactly coplanar input, where
 * the adaptive stages run.  Both functions are called through volatile
 * function pointers so that neither is inlined into the loop, and every
 * result goes to a volatile sink. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>
#include "graft.h"

typedef double (*bp_fn)(const double *, const double *, const double *, const double *);

static double bp_plain(const double *a, const double *b, const double *c, const double *d)
{
    double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    double adz = a[2] - d[2], bdz = b[2] - d[2], cdz = c[2] - d[2];
    return adz * (bdx * cdy - cdx * bdy) + bdz * (cdx * ady - adx * cdy) +
           cdz * (adx * bdy - bdx * ady);
}

static uint64_t bp_state = 42;
static uint64_t bp_next(void)
{
    uint64_t z = (bp_state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

static double bp_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define BP_NPT 4096 /* points, 4 per case: 1024 cases per sweep */
static double bp_pts[BP_NPT][3];
volatile double bp_sink;

/* ns per call of f and g over the point set: runs of `sweeps` alternate
 * between f and g and the fastest run of each counts, so that load from
 * other processes affects both alike and mostly drops out. */
static void bp_time2(volatile bp_fn *f, volatile bp_fn *g, int sweeps, int runs,
                     double *tf, double *tg)
{
    double best[2] = {1e30, 1e30};
    int run, s, i, w;
    for (run = 0; run < runs; run++)
        for (w = 0; w < 2; w++) {
            volatile bp_fn *h = w ? g : f;
            double t0 = bp_now(), acc = 0.0, t;
            for (s = 0; s < sweeps; s++)
                for (i = 0; i + 3 < BP_NPT; i += 4)
                    acc += (*h)(bp_pts[i], bp_pts[i + 1], bp_pts[i + 2], bp_pts[i + 3]);
            t = bp_now() - t0;
            bp_sink = acc;
            if (t < best[w])
                best[w] = t;
        }
    *tf = 1e9 * best[0] / ((double)sweeps * (BP_NPT / 4));
    *tg = 1e9 * best[1] / ((double)sweeps * (BP_NPT / 4));
}

static double bp_rand_unit(void)
{
    return ldexp((double)(bp_next() >> 11), -52) - 1.0;
}

static double bp_nudge(double x)
{
    int k = (int)(bp_next() % 5) - 2;
    for (; k > 0; k--)
        x = nextafter(x, HUGE_VAL);
    for (; k < 0; k++)
        x = nextafter(x, -HUGE_VAL);
    return x;
}

/* Four points on a plane through integer points with spread magnitudes;
 * nudged by up to 2 ulps when nudge is set. */
static void bp_coplanar(int nudge)
{
    int i, k;
    for (i = 0; i + 3 < BP_NPT; i += 4) {
        double p[3], q[3];
        int j;
        for (k = 0; k < 3; k++) {
            p[k] = (double)((int64_t)(bp_next() % (1u << 21)) - (1 << 20));
            q[k] = (double)((int64_t)(bp_next() % (1u << 21)) - (1 << 20));
        }
        for (j = 0; j < 4; j++) {
            double u = (double)((int)(bp_next() % 17) - 8);
            double w = (double)((int)(bp_next() % 17) - 8);
            for (k = 0; k < 3; k++) {
                double x = u * p[k] + w * q[k] + 0.5;
                bp_pts[i + j][k] = nudge && x != 0.0 ? bp_nudge(x) : x;
            }
        }
    }
}

int main(void)
{
    volatile bp_fn plain = bp_plain, exact = gr_orient3d;
    double tp, te, tn, tz, tnp;
    int i, k;
    for (i = 0; i < BP_NPT; i++)
        for (k = 0; k < 3; k++)
            bp_pts[i][k] = bp_rand_unit();
    bp_time2(&plain, &exact, 20, 2, &tp, &te); /* warm up */
    bp_time2(&plain, &exact, 100, 200, &tp, &te);
    printf("orient3d random:           plain double %.2f ns/call, gr_orient3d %.2f ns/call, "
           "ratio %.2f (target <= 1.5)\n",
           tp, te, te / tp);
    bp_coplanar(1);
    bp_time2(&plain, &exact, 4, 50, &tnp, &tn);
    printf("orient3d near-coplanar:    plain double %.2f ns/call, gr_orient3d %.2f ns/call, "
           "ratio %.1f\n",
           tnp, tn, tn / tnp);
    bp_coplanar(0);
    bp_time2(&plain, &exact, 4, 50, &tnp, &tz);
    printf("orient3d exactly coplanar: plain double %.2f ns/call, gr_orient3d %.2f ns/call, "
           "ratio %.1f\n",
           tnp, tz, tz / tnp);
    return 0;
}
