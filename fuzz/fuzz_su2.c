/* fuzz_su2.c - libFuzzer target for the SU2 reader.
 * On success the mesh must hold what the reader promises: indices in
 * range (the dispatcher's validation) and a zone for every face tag. */
#include <stdint.h>
#include <stdlib.h>
#include "graft.h"
#include "mesh/validate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_ctx *ctx;
    gr_mesh m;
    if (gr_ctx_create(&ctx) != GR_OK)
        return 0;
    if (gr_mesh_read_mem(ctx, GR_FMT_SU2, data, size, "fuzz.su2", &m) == GR_OK) {
        int32_t i;
        if (gr_mesh_validate(ctx, &m, "fuzz") != GR_OK)
            abort();
        for (i = 0; i < m.ntri; i++)
            if (!gr_mesh_zone(&m, m.tri_zone[i]))
                abort();
        for (i = 0; i < m.nquad; i++)
            if (!gr_mesh_zone(&m, m.quad_zone[i]))
                abort();
        gr_mesh_free(ctx, &m);
    }
    gr_ctx_destroy(ctx);
    return 0;
}
