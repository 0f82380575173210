/* bench_tetopt.c - gr_tet_improve on a perturbed box of Kuhn tetrahedra
 * (n^3 cubes x 6; every interior node moved at random by up to amp cube
 * sizes, each move kept only when its star stays positive), default
 * sweeps.  The reference, measured in the same run, is one pass computing
 * the dihedral angles of every tet (gr_elem_dihedral).
 *   build/bench/bench_tetopt [n [amp [sweeps]]]
 *   (default n = 55: 998 k tets, amp 0.35, sweeps 0 = the default 3) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "graft.h"

static int bt_box(gr_ctx *ctx, double **xyz, int32_t *nnode, int32_t **tet, int32_t *ntet, int n)
{
    static const int path[6][2] = {{1, 2}, {1, 5}, {4, 5}, {4, 7}, {3, 7}, {3, 2}};
    static const int off[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                  {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    int64_t i, j, k, c, t = 0, p = n + 1;
    *nnode = (int32_t)(p * p * p);
    *ntet = (int32_t)(6 * (int64_t)n * n * n);
    *xyz = (double *)gr_alloc(ctx, 3 * (size_t)*nnode, sizeof(double));
    *tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)*ntet, sizeof(int32_t));
    if (!*xyz || !*tet)
        return GR_ENOMEM;
    for (k = 0; k < p; k++)
        for (j = 0; j < p; j++)
            for (i = 0; i < p; i++) {
                double *x = *xyz + 3 * ((k * p + j) * p + i);
                x[0] = (double)i;
                x[1] = (double)j;
                x[2] = (double)k;
            }
    for (k = 0; k < n; k++)
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t cn[8];
                for (c = 0; c < 8; c++)
                    cn[c] = (int32_t)(((k + off[c][2]) * p + j + off[c][1]) * p + i + off[c][0]);
                for (c = 0; c < 6; c++) {
                    int32_t *v = *tet + 4 * t++;
                    v[0] = cn[0];
                    v[1] = cn[path[c][0]];
                    v[2] = cn[path[c][1]];
                    v[3] = cn[6];
                    if (gr_elem_volume(GR_TET, *xyz, v) < 0) {
                        int32_t s = v[1];
                        v[1] = v[2];
                        v[2] = s;
                    }
                }
            }
    return GR_OK;
}

static uint64_t bt_rng = 88172645463325252ull;
static double bt_rand(void) /* [-1, 1) */
{
    bt_rng ^= bt_rng << 13;
    bt_rng ^= bt_rng >> 7;
    bt_rng ^= bt_rng << 17;
    return (double)(bt_rng >> 11) / 4503599627370496.0 - 1.0;
}

/* Move the interior nodes; node -> tets in CSR to check each star. */
static int bt_perturb(double *xyz, int32_t nnode, const int32_t *tet, int32_t ntet, int n,
                      double amp)
{
    int32_t *start = (int32_t *)calloc((size_t)nnode + 1, sizeof(int32_t));
    int32_t *list = (int32_t *)malloc(4 * (size_t)ntet * sizeof(int32_t));
    int32_t t, v, p = n + 1;
    int i;
    if (!start || !list)
        return GR_ENOMEM;
    for (t = 0; t < 4 * ntet; t++)
        start[tet[t] + 1]++;
    for (v = 0; v < nnode; v++)
        start[v + 1] += start[v];
    for (t = 0; t < 4 * ntet; t++)
        list[start[tet[t]]++] = t / 4;
    for (v = nnode; v > 0; v--)
        start[v] = start[v - 1];
    start[0] = 0;
    for (v = 0; v < nnode; v++) {
        int32_t a = v % p, b = (v / p) % p, c = v / (p * p), s;
        double old[3], *x = xyz + 3 * (size_t)v;
        if (a == 0 || b == 0 || c == 0 || a == n || b == n || c == n)
            continue;
        memcpy(old, x, sizeof old);
        for (i = 0; i < 3; i++)
            x[i] += amp * bt_rand();
        for (s = start[v]; s < start[v + 1]; s++)
            if (!gr_elem_positive(GR_TET, xyz, tet + 4 * (size_t)list[s])) {
                memcpy(x, old, sizeof old);
                break;
            }
    }
    free(start);
    free(list);
    return GR_OK;
}

static void bt_stats(const double *xyz, const int32_t *tet, int32_t ntet, const char *what)
{
    double dmin = 180, dmax = 0;
    int32_t t, good = 0;
    for (t = 0; t < ntet; t++) {
        double a, b;
        gr_elem_dihedral(GR_TET, xyz, tet + 4 * (size_t)t, &a, &b);
        dmin = a < dmin ? a : dmin;
        dmax = b > dmax ? b : dmax;
        good += a >= 10 && b <= 160;
    }
    printf("%-7s %8d tets: dihedral min %6.2f max %6.2f, in [10,160] %.4f%%\n", what, ntet,
           dmin, dmax, 100.0 * good / ntet);
}

int main(int argc, char **argv)
{
    gr_ctx *ctx;
    double *xyz, t0, tref, ti, cpu;
    clock_t c0;
    int32_t *tet, nnode, ntet, ntet0;
    int n = argc > 1 ? atoi(argv[1]) : 55;
    double amp = argc > 2 ? atof(argv[2]) : 0.35;
    int sweeps = argc > 3 ? atoi(argv[3]) : 0;
    gr_tet_report rep;
    if (n < 2 || n > 200 || !(amp >= 0 && amp < 1)) {
        fprintf(stderr, "usage: bench_tetopt [n in 2..200 [amp in 0..1 [sweeps]]]\n");
        return 2;
    }
    if (gr_ctx_create(&ctx) != GR_OK || bt_box(ctx, &xyz, &nnode, &tet, &ntet, n) != GR_OK ||
        bt_perturb(xyz, nnode, tet, ntet, n, amp) != GR_OK) {
        fprintf(stderr, "bench_tetopt: out of memory\n");
        return 1;
    }
    ntet0 = ntet;
    bt_stats(xyz, tet, ntet, "before");
    t0 = gr_time_now();
    bt_stats(xyz, tet, ntet, "(ref)");
    tref = gr_time_now() - t0;
    memset(&rep, 0, sizeof rep);
    c0 = clock();
    t0 = gr_time_now();
    if (gr_tet_improve(ctx, xyz, nnode, 0, &tet, &ntet, sweeps, &rep) != GR_OK) {
        fprintf(stderr, "bench_tetopt: %s\n", gr_ctx_message(ctx));
        return 1;
    }
    ti = gr_time_now() - t0;
    cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    bt_stats(xyz, tet, ntet, "after");
    printf("reference: one dihedral pass %.3f s\n", tref);
    /* process CPU time too: it stays honest on a machine shared with other jobs */
    printf("improve: wall %.3f s (%.3f M input tets/s, %.1f x the dihedral pass), cpu %.3f s "
           "(%.3f M tets/s); %d flips, %d nodes smoothed; report min %.2f max %.2f in [10,160] "
           "%.4f%%\n", ti, ntet0 / ti * 1e-6, ti / tref, cpu, ntet0 / cpu * 1e-6, rep.nflips, rep.nsmoothed, rep.min_dihedral,
           rep.max_dihedral, 100.0 * rep.frac_10_160);
    gr_free(ctx, xyz);
    gr_free(ctx, tet);
    gr_ctx_destroy(ctx);
    return 0;
}
