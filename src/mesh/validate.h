/* validate.h - the always-run check after reading: every index in range,
 * every coordinate finite.  Structural validity (volumes, conformity) is
 * check.c's job. */
#ifndef GR_MESH_VALIDATE_H
#define GR_MESH_VALIDATE_H

#include "graft.h"

/* name: file name for messages. */
int gr_mesh_validate(gr_ctx *ctx, const gr_mesh *m, const char *name);

#endif
