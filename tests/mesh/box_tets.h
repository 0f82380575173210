/* box_tets.h - a test fixture shared by the mesh tests: a conforming box
 * of positive tetrahedra (no boundary faces). */
#ifndef GR_TEST_BOX_TETS_H
#define GR_TEST_BOX_TETS_H

#include "graft.h"

/* Box of n^3 unit cubes, each cut into 6 positive tetrahedra around its
 * main diagonal (Kuhn), conforming across cubes. */
static void tb_box_tets(gr_ctx *ctx, gr_mesh *m, int n)
{
    static const int path[6][2] = {{1, 2}, {1, 5}, {4, 5}, {4, 7}, {3, 7}, {3, 2}};
    static const int off[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                  {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    int i, j, k, c, t, p = n + 1;
    gr_mesh_init(m);
    m->nnode = p * p * p;
    m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    for (k = 0; k < p; k++)
        for (j = 0; j < p; j++)
            for (i = 0; i < p; i++) {
                double *x = m->xyz + 3 * (size_t)((k * p + j) * p + i);
                x[0] = i;
                x[1] = j;
                x[2] = k;
            }
    m->ntet = 6 * n * n * n;
    m->tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)m->ntet, sizeof(int32_t));
    t = 0;
    for (k = 0; k < n; k++)
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t cn[8];
                for (c = 0; c < 8; c++)
                    cn[c] = ((k + off[c][2]) * p + j + off[c][1]) * p + i + off[c][0];
                for (c = 0; c < 6; c++) {
                    int32_t *v = m->tet + 4 * (size_t)t++;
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
}

#endif
