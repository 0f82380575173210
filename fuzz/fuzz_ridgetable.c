/* fuzz_ridgetable.c - libFuzzer target for the ridge table parser
 * gr_ridge_table_parse on raw bytes.  It must return GR_OK with rules that
 * keep the documented ranges (zones >= 0, axis 0 / x / y / z with an
 * order >= 1, nodes >= 2), or an error with a message and no rules. */
#include <stdint.h>
#include <stdlib.h>
#include "graft.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_ctx *ctx;
    gr_ridge_rule *r = NULL;
    int32_t n = -1, i;
    int rc;
    if (gr_ctx_create(&ctx) != GR_OK)
        return 0;
    rc = gr_ridge_table_parse(ctx, (const char *)data, size, "fuzz.ridges", &r, &n);
    if (rc == GR_OK) {
        if (n < 0 || (n > 0 && !r))
            abort();
        for (i = 0; i < n; i++) {
            const gr_ridge_rule *u = &r[i];
            if (u->zone_a < 0 || u->zone_b < 0 || u->nodes < 2)
                abort();
            if (u->axis != 0 && u->axis != 'x' && u->axis != 'y' && u->axis != 'z')
                abort();
            if ((u->axis != 0) != (u->order >= 1) || (u->axis == 0 && u->order != 0))
                abort();
        }
    } else {
        const char *msg = gr_ctx_message(ctx);
        if (rc > 0 || r || n != 0 || !msg || !msg[0])
            abort();
    }
    gr_free(ctx, r);
    gr_ctx_destroy(ctx);
    return 0;
}
