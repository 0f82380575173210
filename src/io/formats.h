/* formats.h - one reader and one writer per file format, called by the
 * dispatcher in format.c.  Readers parse a memory buffer of len bytes (not
 * necessarily NUL-terminated) into an initialised mesh; name is for
 * messages.  Writers emit into an open atomic output file. */
#ifndef GR_IO_FORMATS_H
#define GR_IO_FORMATS_H

#include "graft.h"
#include "io/ioutil.h"

int gr_stl_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out);
int gr_stl_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o);

/* format: GR_FMT_UGRID, _LB8, _B8, _LB8L, _B8L. */
int gr_ugrid_read(gr_ctx *ctx, int format, const char *buf, size_t len, const char *name,
                  gr_mesh *out);
int gr_ugrid_write(gr_ctx *ctx, int format, gr_wfile *w, const gr_mesh *m,
                   const gr_write_opts *o);
/* Binary UGRID (_LB8 .. _B8L) read from a file straight into the arrays,
 * without a whole-file buffer (same checks and messages as gr_ugrid_read). */
int gr_ugrid_read_file(gr_ctx *ctx, int format, const char *path, gr_mesh *out);
/* FUN3D .mapbc: "nzone" then "tag bc_code name" lines.  Applies names and
 * types to m's zones (adding zones as needed). */
int gr_mapbc_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *m);
int gr_mapbc_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m);

int gr_su2_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out);
int gr_su2_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o);

/* MSH 2.2 ASCII, 4.1 ASCII and binary; version detected on read. */
int gr_msh_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out);
int gr_msh_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o);

int gr_vtk_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out);
int gr_vtk_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o);
int gr_vtu_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out);
int gr_vtu_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o);

#endif
