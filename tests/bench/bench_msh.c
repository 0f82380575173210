/* bench_msh.c - MSH 4.1 binary write and read speed on a synthetic tet
 * mesh of more than 1 GB (Kuhn's six-tetrahedra split of an n^3 grid of
 * cubes, boundary triangles on the six sides), against `cat FILE >
 * /dev/null` of the same file in the same run.  Prints MB/s and the
 * ratios; never fails on a slow machine.  The file is deleted at the end.
 *
 *   GRAFT_BENCH_N=60 build/bench/bench_msh    (smaller mesh for a quick run;
 *   GRAFT_BENCH_KEEP=1 keeps the file) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include "graft.h"

/* Kuhn's split of the cube (0,0,0)-(1,1,1): paths from corner 0 to 6. */
static const int bm_path[6][2] = {{1, 2}, {1, 5}, {3, 2}, {3, 7}, {4, 5}, {4, 7}};
static const int bm_corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

static double bm_det(const int *a, const int *b, const int *c, const int *d)
{
    double u[3], v[3], w[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

static int bm_build(gr_ctx *ctx, int n, gr_mesh *m)
{
    int64_t np = (int64_t)(n + 1) * (n + 1) * (n + 1), nt = 6 * (int64_t)n * n * n, t = 0, f = 0;
    int64_t nf = 12 * (int64_t)n * n;
    int tet[6][4], p, i, j, k, q;
    static const int face[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}}; /* inward */
    gr_mesh_init(m);
    for (p = 0; p < 6; p++) {
        tet[p][0] = 0, tet[p][1] = bm_path[p][0], tet[p][2] = bm_path[p][1], tet[p][3] = 6;
        if (bm_det(bm_corner[0], bm_corner[tet[p][1]], bm_corner[tet[p][2]], bm_corner[6]) < 0) {
            int s = tet[p][1];
            tet[p][1] = tet[p][2];
            tet[p][2] = s;
        }
    }
    m->nnode = (int32_t)np;
    m->ntet = (int32_t)nt;
    m->ntri = (int32_t)nf;
    m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)np, sizeof(double));
    m->tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)nt, sizeof(int32_t));
    m->tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)nf, sizeof(int32_t));
    m->zone = (gr_zone *)gr_alloc(ctx, 6, sizeof(gr_zone));
    m->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)nf, sizeof(int32_t));
    if (!m->xyz || !m->tet || !m->tri || !m->zone || !m->tri_zone)
        return GR_ENOMEM;
    for (k = 0; k <= n; k++)
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                double *x = m->xyz + 3 * (((size_t)k * (n + 1) + j) * (n + 1) + i);
                x[0] = i * 0.01;
                x[1] = j * 0.01 + 1e-3 * (i % 7);
                x[2] = k * 0.01;
            }
    for (k = 0; k < n; k++)
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t c[8];
                int lat[8][3];
                for (q = 0; q < 8; q++) {
                    lat[q][0] = i + bm_corner[q][0];
                    lat[q][1] = j + bm_corner[q][1];
                    lat[q][2] = k + bm_corner[q][2];
                    c[q] = (int32_t)(((int64_t)lat[q][2] * (n + 1) + lat[q][1]) * (n + 1) + lat[q][0]);
                }
                for (p = 0; p < 6; p++) {
                    int32_t *e = m->tet + 4 * (size_t)t++;
                    int s;
                    for (q = 0; q < 4; q++)
                        e[q] = c[tet[p][q]];
                    if (i > 0 && j > 0 && k > 0 && i < n - 1 && j < n - 1 && k < n - 1)
                        continue;
                    for (s = 0; s < 4; s++) {
                        int side;
                        for (side = 0; side < 6; side++) {
                            int ax = side / 2, val = side % 2 ? n : 0, ok = 1, r;
                            for (r = 0; r < 3; r++)
                                ok &= lat[tet[p][face[s][r]]][ax] == val;
                            if (ok && f < nf) {
                                for (r = 0; r < 3; r++)
                                    m->tri[3 * f + r] = e[face[s][r]];
                                m->tri_zone[f++] = side + 1;
                            }
                        }
                    }
                }
            }
    m->ntri = (int32_t)f;
    m->nzone = 6;
    for (q = 0; q < 6; q++) {
        static const char *const nm[6] = {"xmin", "xmax", "ymin", "ymax", "wall", "farfield"};
        memset(&m->zone[q], 0, sizeof m->zone[q]);
        m->zone[q].tag = q + 1;
        m->zone[q].type = q == 4 ? GR_BC_WALL : GR_BC_FIXED;
        strcpy(m->zone[q].name, nm[q]);
    }
    return GR_OK;
}

int main(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    gr_write_opts o;
    const char *env = getenv("GRAFT_BENCH_N"), *build = getenv("BUILD");
    int n = env ? atoi(env) : 156;
    char dir[1024], path[1100], cmd[1300];
    double t0, tw, tc, trd, mb, c0, cw, crd;
    struct stat st;
    if (n < 2)
        n = 2;
    snprintf(dir, sizeof dir, "%s/tmp", build && *build ? build : "build");
    mkdir(build && *build ? build : "build", 0777);
    mkdir(dir, 0777);
    snprintf(path, sizeof path, "%s/bench_msh.msh", dir);
    gr_ctx_create(&ctx);
    if (bm_build(ctx, n, &m) != GR_OK) {
        printf("bench_msh: cannot build the mesh: %s\n", gr_ctx_message(ctx));
        return 0;
    }
    memset(&o, 0, sizeof o);
    o.msh_version = 41;
    o.binary = 1;
    t0 = gr_time_now();
    c0 = (double)clock() / CLOCKS_PER_SEC;
    if (gr_mesh_write(ctx, path, &m, &o) != GR_OK) {
        printf("bench_msh: write failed: %s\n", gr_ctx_message(ctx));
        return 0;
    }
    tw = gr_time_now() - t0;
    cw = (double)clock() / CLOCKS_PER_SEC - c0;
    if (stat(path, &st) != 0)
        return 0;
    mb = (double)st.st_size / 1e6;
    snprintf(cmd, sizeof cmd, "cat '%s' > /dev/null", path);
    t0 = gr_time_now();
    if (system(cmd) != 0)
        printf("bench_msh: cat failed\n");
    tc = gr_time_now() - t0;
    t0 = gr_time_now();
    c0 = (double)clock() / CLOCKS_PER_SEC;
    if (gr_mesh_read(ctx, path, &r) != GR_OK) {
        printf("bench_msh: read failed: %s\n", gr_ctx_message(ctx));
        remove(path);
        return 0;
    }
    trd = gr_time_now() - t0;
    crd = (double)clock() / CLOCKS_PER_SEC - c0;
    printf("bench_msh: %d nodes, %d tets, %d triangles, file %.1f MB (MSH 4.1 binary)\n",
           (int)m.nnode, (int)m.ntet, (int)m.ntri, mb);
    printf("  cat > /dev/null  %7.3f s  %8.1f MB/s\n", tc, mb / tc);
    printf("  write            %7.3f s  %8.1f MB/s  (%.2f x cat time; CPU %.3f s, %.1f MB/s)\n",
           tw, mb / tw, tw / tc, cw, mb / cw);
    printf("  read             %7.3f s  %8.1f MB/s  (%.2f x cat time; CPU %.3f s, %.1f MB/s)\n",
           trd, mb / trd, trd / tc, crd, mb / crd);
    printf("  (wall figures on a loaded machine are pessimistic; CPU includes page faults)\n");
    printf("  read back identical: %s\n",
           r.nnode == m.nnode && r.ntet == m.ntet && r.ntri == m.ntri &&
                   memcmp(r.tet, m.tet, 16 * (size_t)m.ntet) == 0 &&
                   memcmp(r.xyz, m.xyz, 24 * (size_t)m.nnode) == 0
               ? "yes"
               : "NO");
    gr_mesh_free(ctx, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    if (!getenv("GRAFT_BENCH_KEEP"))
        remove(path);
    return 0;
}
