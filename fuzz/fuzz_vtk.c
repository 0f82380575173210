/* fuzz_vtk.c - libFuzzer target for the VTK legacy and VTU readers: every
 * input goes through both (each rejects the other's files at its header).
 * On success the mesh is checked again (indices in range, every face
 * tagged) and its counts must fit in the input: a reader never makes more
 * entities than the bytes could describe. */
#include <stdint.h>
#include <stdlib.h>
#include "graft.h"
#include "mesh/validate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fz_vtk_one(gr_ctx *ctx, int format, const uint8_t *data, size_t size)
{
    gr_mesh m;
    if (gr_mesh_read_mem(ctx, format, data, size, "fuzz", &m) != GR_OK)
        return;
    if (gr_mesh_validate(ctx, &m, "fuzz") != GR_OK ||
        (size_t)m.ntri + m.nquad + m.ntet + m.npyr + m.npri + m.nhex > size ||
        (size_t)m.nnode > size || ((m.ntri || m.nquad) && m.nzone < 1))
        abort();
    gr_mesh_free(ctx, &m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_ctx *ctx;
    if (gr_ctx_create(&ctx) != GR_OK)
        return 0;
    fz_vtk_one(ctx, GR_FMT_VTK, data, size);
    fz_vtk_one(ctx, GR_FMT_VTU, data, size);
    gr_ctx_destroy(ctx);
    return 0;
}
