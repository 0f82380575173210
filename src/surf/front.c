/* front.c - direct advancing-front surface triangulation (stub). */
#include "surf/front.h"

#include "core/ctx.h"

int gr_front_run(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, const gr_ridges *rd,
                 int32_t iterations, gr_mesh *out, int32_t *nleft)
{
    (void)bg;
    (void)sf;
    (void)rd;
    (void)iterations;
    (void)out;
    *nleft = 0;
    return gr_error(ctx, GR_EINVAL, "surface method front: not implemented yet");
}
