/* bench_check.c - gr_mesh_check on a structured box cut into ~10 M
 * tetrahedra (Kuhn split of n^3 cubes, boundary from the adjacency),
 * serial and on two threads; the reference is one plain pass over the
 * connectivity computing volumes, measured in the same run.
 *   build/bench/bench_check [n]   (default n = 119: 10.1 M tets) */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "graft.h"
#include "mesh/adjacency.h"
#include "mesh/mesh.h"

static int bench_box(gr_ctx *ctx, gr_mesh *m, int n)
{
    static const int path[6][2] = {{1, 2}, {1, 5}, {4, 5}, {4, 7}, {3, 7}, {3, 2}};
    static const int off[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                  {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    int64_t i, j, k, c, t = 0, p = n + 1;
    gr_bfaces b;
    int rc;
    gr_mesh_init(m);
    m->nnode = (int32_t)(p * p * p);
    m->ntet = (int32_t)(6 * (int64_t)n * n * n);
    m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    m->tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)m->ntet, sizeof(int32_t));
    if (!m->xyz || !m->tet)
        return GR_ENOMEM;
    for (k = 0; k < p; k++)
        for (j = 0; j < p; j++)
            for (i = 0; i < p; i++) {
                double *x = m->xyz + 3 * ((k * p + j) * p + i);
                /* a mild warp so that the quality figures are not all equal */
                x[0] = (double)i + 0.1 * (double)((j * 7 + k * 3) % 5) / 5.0;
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
                    int32_t *v = m->tet + 4 * t++;
                    v[0] = cn[0];
                    v[1] = cn[path[c][0]];
                    v[2] = cn[path[c][1]];
                    v[3] = cn[6];
                    if (gr_elem_volume(GR_TET, m->xyz, v) < 0) {
                        int32_t s = v[1];
                        v[1] = v[2];
                        v[2] = s;
                    }
                }
            }
    if ((rc = gr_adj_boundary(ctx, m, &b)) != GR_OK)
        return rc;
    m->ntri = b.ntri;
    m->tri = b.tri;
    m->nquad = b.nquad;
    m->quad = b.quad;
    m->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)b.ntri + 1, sizeof(int32_t));
    m->quad_zone = (int32_t *)gr_alloc(ctx, (size_t)b.nquad + 1, sizeof(int32_t));
    gr_free(ctx, b.tri_elem);
    gr_free(ctx, b.quad_elem);
    if (!m->tri_zone || !m->quad_zone)
        return GR_ENOMEM;
    for (t = 0; t < b.ntri; t++)
        m->tri_zone[t] = 1;
    return gr_mesh_add_zone(ctx, m, 1, GR_BC_FIXED, "box");
}

int main(int argc, char **argv)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r, rv;
    gr_check_opts o = {0, 0, 0};
    int n = argc > 1 ? atoi(argv[1]) : 119, rc, nt;
    double t0, tref, vsum = 0, tb;
    int32_t e;
    if (n < 1 || n > 400) {
        fprintf(stderr, "usage: bench_check [n in 1..400]\n");
        return 2;
    }
    if (gr_ctx_create(&ctx) != GR_OK)
        return 1;
    t0 = gr_time_now();
    rc = bench_box(ctx, &m, n);
    tb = gr_time_now() - t0;
    if (rc != GR_OK) {
        fprintf(stderr, "bench_check: %s\n", gr_ctx_message(ctx));
        return 1;
    }
    printf("box %d^3 x 6: %d tets, %d nodes, %d boundary triangles (built in %.2f s)\n", n,
           m.ntet, m.nnode, m.ntri, tb);
    t0 = gr_time_now();
    for (e = 0; e < m.ntet; e++)
        vsum += gr_elem_volume(GR_TET, m.xyz, m.tet + 4 * (size_t)e);
    tref = gr_time_now() - t0;
    printf("reference: one volume pass %.3f s (sum %.6g)\n", tref, vsum);
    /* wall time, and process CPU time (both threads), which stays honest
     * on a machine shared with other jobs */
    for (nt = 1; nt <= 2; nt++) {
        int q;
        for (q = 0; q < 2; q++) {
            clock_t c0 = clock();
            double cpu;
            o.nthread = nt;
            o.no_quality = q;
            t0 = gr_time_now();
            rc = gr_mesh_check(ctx, &m, &o, q ? &rv : &r);
            t0 = gr_time_now() - t0;
            cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
            if (rc != GR_OK || !(q ? rv.valid : r.valid)) {
                fprintf(stderr, "bench_check: check failed (%d)\n", rc);
                return 1;
            }
            printf("check %-13s %d thread%s: wall %6.3f s (%5.2f M tets/s, %5.1f x the volume "
                   "pass), cpu %6.3f s\n", q ? "validity only" : "full", nt, nt > 1 ? "s" : " ",
                   t0, m.ntet / t0 / 1e6, t0 / tref, cpu);
        }
    }
    printf("quality: mean ratio min %.4f, dihedral %.2f..%.2f deg, aspect max %.3f, skew max "
           "%.3f\n", r.all.quality_min, r.all.dihedral_min, r.all.dihedral_max,
           r.all.aspect_max, r.all.skew_max);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return 0;
}
