/* fuzz_stl.c - libFuzzer target for the STL reader (ASCII and binary are
 * told apart inside the reader, so one entry point covers both).  On
 * success the mesh is checked again: indices in range, and the exact merge
 * left no two nodes with equal coordinates (the reader's own promise); then
 * graft check's surface test runs on it (edges, orientation, degenerate
 * facets, exact crossings), which must not fail but with GR_ENOMEM. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"
#include "mesh/validate.h"

static int fz_stl_cmp(const void *a, const void *b)
{
    return memcmp(a, b, 3 * sizeof(double));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_ctx *ctx;
    gr_mesh m;
    if (gr_ctx_create(&ctx) != GR_OK)
        return 0;
    if (gr_mesh_read_mem(ctx, GR_FMT_STL, data, size, "fuzz.stl", &m) == GR_OK) {
        double *x;
        int32_t i;
        if (gr_mesh_validate(ctx, &m, "fuzz") != GR_OK || m.nnode > 3 * m.ntri ||
            m.nzone < 1 || m.nquad || m.ntet)
            abort();
        x = m.nnode > 0 ? (double *)malloc(24 * (size_t)m.nnode) : NULL;
        if (x) {
            memcpy(x, m.xyz, 24 * (size_t)m.nnode);
            for (i = 0; i < 3 * m.nnode; i++)
                if (x[i] == 0.0 && signbit(x[i]))
                    abort(); /* -0.0 must have been folded */
            qsort(x, (size_t)m.nnode, 24, fz_stl_cmp);
            for (i = 1; i < m.nnode; i++)
                if (memcmp(x + 3 * (i - 1), x + 3 * i, 24) == 0)
                    abort(); /* two nodes at one point: merge missed */
            free(x);
        }
        {
            gr_check_report r;
            int rc = gr_mesh_check(ctx, &m, NULL, &r);
            if (rc != GR_OK && rc != GR_ENOMEM)
                abort();
            if (rc == GR_OK && m.ntri > 0 && r.surface != 1)
                abort();
        }
        gr_mesh_free(ctx, &m);
    }
    gr_ctx_destroy(ctx);
    return 0;
}
