/* su2.c - placeholder until the SU2 module lands (this session). */
#include "core/ctx.h"
#include "io/formats.h"
int gr_su2_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{ (void)buf; (void)len; (void)out; return gr_error(ctx, GR_EUNSUPPORTED, "%s: SU2 reader pending", name); }
int gr_su2_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{ (void)w; (void)m; (void)o; return gr_error(ctx, GR_EUNSUPPORTED, "SU2 writer pending"); }
