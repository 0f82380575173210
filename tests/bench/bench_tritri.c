/* bench_tritri.c - throughput of gr_tri_tri_overlap, gr_tri_tri_intersect
 * and gr_seg_tri on random pairs, as pairs per second and as a cost in
 * gr_orient3d calls measured in the same run; plus a plain floating-point
 * (non-robust) plane-side rejection as the speed ceiling of any method.
 *
 * Two workloads: "small" (triangles of size ~0.3 around uniform centres in
 * the unit cube: most pairs are rejected by boxes or planes, as in a
 * Boolean after an octree query) and "cube" (vertices uniform in the unit
 * cube: about a third of the pairs intersect, the expensive path). */
#include <stdio.h>
#include <stdlib.h>
#include "graft.h"

#define BT_N 4096

static unsigned long long bt_rng = 0x1234567887654321ULL;
static double bt_unif(void)
{
    bt_rng ^= bt_rng >> 12;
    bt_rng ^= bt_rng << 25;
    bt_rng ^= bt_rng >> 27;
    return (double)((bt_rng * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static void bt_fill(double *t, int small)
{
    int i, k;
    for (i = 0; i < BT_N; i++) {
        double c[3] = {bt_unif(), bt_unif(), bt_unif()};
        for (k = 0; k < 9; k++)
            t[9 * i + k] = small ? c[k % 3] + 0.3 * (bt_unif() - 0.5) : bt_unif();
    }
}

static double bt_plain_o3(const double *a, const double *b, const double *c, const double *d)
{
    double ax = a[0] - d[0], ay = a[1] - d[1], az = a[2] - d[2];
    double bx = b[0] - d[0], by = b[1] - d[1], bz = b[2] - d[2];
    double cx = c[0] - d[0], cy = c[1] - d[1], cz = c[2] - d[2];
    return ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
}

/* Non-robust plane-side rejection only (a lower bound on any test's cost). */
static int bt_plain_reject(const double *t1, const double *t2)
{
    double a = bt_plain_o3(t1, t1 + 3, t1 + 6, t2), b = bt_plain_o3(t1, t1 + 3, t1 + 6, t2 + 3),
           c = bt_plain_o3(t1, t1 + 3, t1 + 6, t2 + 6);
    if ((a > 0 && b > 0 && c > 0) || (a < 0 && b < 0 && c < 0))
        return 0;
    a = bt_plain_o3(t2, t2 + 3, t2 + 6, t1);
    b = bt_plain_o3(t2, t2 + 3, t2 + 6, t1 + 3);
    c = bt_plain_o3(t2, t2 + 3, t2 + 6, t1 + 6);
    return !((a > 0 && b > 0 && c > 0) || (a < 0 && b < 0 && c < 0));
}

static volatile long bt_sink;

/* Pairs per second of fn over all BT_N x 16 pairs, repeated to >= 0.25 s. */
static double bt_rate(int which, const double *a, const double *b)
{
    double t0 = gr_time_now(), t1;
    long pairs = 0, acc = 0;
    do {
        int i, j;
        for (i = 0; i < BT_N; i++)
            for (j = 0; j < 16; j++) {
                const double *x = a + 9 * i, *y = b + 9 * ((i * 16 + j * 977) % BT_N);
                gr_tri_isect r;
                gr_seg_hit h;
                switch (which) {
                case 0:
                    acc += gr_tri_tri_overlap(x, y);
                    break;
                case 1:
                    acc += gr_tri_tri_intersect(x, y, &r);
                    break;
                case 2:
                    acc += gr_orient3d(x, x + 3, x + 6, y) > 0;
                    break;
                case 3:
                    acc += bt_plain_reject(x, y);
                    break;
                default:
                    acc += gr_seg_tri(y, y + 3, x, &h);
                    break;
                }
            }
        pairs += BT_N * 16;
        t1 = gr_time_now();
    } while (t1 - t0 < 0.25);
    bt_sink += acc;
    return pairs / (t1 - t0);
}

int main(void)
{
    double *a = malloc(sizeof(double) * 9 * BT_N), *b = malloc(sizeof(double) * 9 * BT_N);
    int small;
    if (!a || !b)
        return 1;
    for (small = 1; small >= 0; small--) {
        double ov, is, o3, pl, st;
        long hits = 0;
        int i, j;
        bt_fill(a, small);
        bt_fill(b, small);
        for (i = 0; i < BT_N; i++)
            for (j = 0; j < 16; j++)
                hits += gr_tri_tri_overlap(a + 9 * i, b + 9 * ((i * 16 + j * 977) % BT_N));
        ov = bt_rate(0, a, b);
        is = bt_rate(1, a, b);
        o3 = bt_rate(2, a, b);
        pl = bt_rate(3, a, b);
        st = bt_rate(4, a, b);
        printf("tritri %-5s (%.1f%% intersect): overlap %.1f M pairs/s, intersect %.1f M pairs/s, "
               "seg_tri %.1f M/s\n",
               small ? "small" : "cube", 100.0 * hits / (BT_N * 16.0), ov / 1e6, is / 1e6, st / 1e6);
        printf("tritri %-5s reference: gr_orient3d %.1f M calls/s -> overlap costs %.2f orient3d, "
               "intersect %.2f; plain float rejection %.1f M/s (overlap at %.2fx of it)\n",
               small ? "small" : "cube", o3 / 1e6, o3 / ov, o3 / is, pl / 1e6, ov / pl);
    }
    free(a);
    free(b);
    return 0;
}
