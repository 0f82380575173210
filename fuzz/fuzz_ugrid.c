/* fuzz_ugrid.c - libFuzzer target for the UGRID readers: the same bytes go
 * through ASCII, lb8, b8, lb8l and b8l, and a few bytes through the .mapbc
 * reader.  On success the mesh is validated again and freed. */
#include <stdint.h>
#include <stdlib.h>
#include "graft.h"
#include "io/formats.h"
#include "mesh/validate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const int formats[] = {GR_FMT_UGRID, GR_FMT_UGRID_LB8, GR_FMT_UGRID_B8,
                                  GR_FMT_UGRID_LB8L, GR_FMT_UGRID_B8L};
    gr_ctx *ctx;
    gr_mesh m;
    size_t f;
    if (gr_ctx_create(&ctx) != GR_OK)
        return 0;
    for (f = 0; f < sizeof formats / sizeof formats[0]; f++) {
        if (gr_mesh_read_mem(ctx, formats[f], data, size, "fuzz.ugrid", &m) != GR_OK)
            continue;
        if (gr_mesh_validate(ctx, &m, "fuzz") != GR_OK)
            abort();
        gr_mesh_free(ctx, &m);
    }
    /* the same text as a FUN3D boundary file, applied to an empty mesh */
    gr_mesh_init(&m);
    (void)gr_mapbc_read(ctx, (const char *)data, size, "fuzz.mapbc", &m);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return 0;
}
