/* vtk.c - placeholder until the VTK/VTU module lands (this session). */
#include "core/ctx.h"
#include "io/formats.h"
int gr_vtk_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{ (void)buf; (void)len; (void)out; return gr_error(ctx, GR_EUNSUPPORTED, "%s: VTK reader pending", name); }
int gr_vtk_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{ (void)w; (void)m; (void)o; return gr_error(ctx, GR_EUNSUPPORTED, "VTK writer pending"); }
int gr_vtu_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{ (void)buf; (void)len; (void)out; return gr_error(ctx, GR_EUNSUPPORTED, "%s: VTU reader pending", name); }
int gr_vtu_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{ (void)w; (void)m; (void)o; return gr_error(ctx, GR_EUNSUPPORTED, "VTU writer pending"); }
