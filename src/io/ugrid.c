/* ugrid.c - placeholder until the UGRID module lands (this session). */
#include "core/ctx.h"
#include "io/formats.h"
int gr_ugrid_read(gr_ctx *ctx, int format, const char *buf, size_t len, const char *name, gr_mesh *out)
{ (void)format; (void)buf; (void)len; (void)out; return gr_error(ctx, GR_EUNSUPPORTED, "%s: UGRID reader pending", name); }
int gr_ugrid_write(gr_ctx *ctx, int format, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{ (void)format; (void)w; (void)m; (void)o; return gr_error(ctx, GR_EUNSUPPORTED, "UGRID writer pending"); }
int gr_mapbc_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *m)
{ (void)buf; (void)len; (void)m; return gr_error(ctx, GR_EUNSUPPORTED, "%s: mapbc reader pending", name); }
int gr_mapbc_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m)
{ (void)w; (void)m; return gr_error(ctx, GR_EUNSUPPORTED, "mapbc writer pending"); }
