/* fuzz_params.c - libFuzzer target for the parameter file parser
 * gr_vol_params_parse on raw bytes.  It must return GR_OK with values in
 * their documented ranges (and a report form that parses back to the same
 * values), or an error with a message. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fp_ranges(const gr_vol_params *p)
{
    if (!(p->first_height >= 0) || !(p->growth_ratio >= 1 && p->growth_ratio <= 3) ||
        p->layers < 0 || p->layers > 1000 || !(p->total_height >= 0) ||
        !(p->convex_angle >= 0 && p->convex_angle <= 180) || !(p->surface_size >= 0) ||
        !(p->gradation >= 1) || !(p->alpha > 0) || p->sym_axis < -1 || p->sym_axis > 2 ||
        !isfinite(p->sym_value))
        abort();
    if (p->has_box && !(p->box[0] < p->box[3] && p->box[1] < p->box[4] && p->box[2] < p->box[5]))
        abort();
    if (!p->has_box && !(p->farfield > 0.5))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_ctx *ctx;
    gr_vol_params p, q;
    char buf[4096];
    int rc, n;
    if (gr_ctx_create(&ctx) != GR_OK)
        return 0;
    gr_vol_params_default(&p);
    rc = gr_vol_params_parse(ctx, (const char *)data, size, "fuzz.params", &p);
    if (rc == GR_OK) {
        fp_ranges(&p);
        n = gr_vol_params_format(&p, buf, sizeof buf);
        if (n <= 0 || (size_t)n >= sizeof buf)
            abort();
        gr_vol_params_default(&q);
        if (gr_vol_params_parse(ctx, buf, (size_t)n, "report", &q) != GR_OK)
            abort();
        /* sym_value of "none" is not written; everything else round-trips */
        if (p.sym_axis < 0)
            q.sym_value = p.sym_value;
        if (!p.has_box)
            memcpy(q.box, p.box, sizeof q.box);
        else
            q.farfield = p.farfield;
        if (memcmp(&p, &q, sizeof p) != 0)
            abort();
    } else {
        const char *msg = gr_ctx_message(ctx);
        if (rc > 0 || !msg || !msg[0])
            abort();
    }
    gr_ctx_destroy(ctx);
    return 0;
}
