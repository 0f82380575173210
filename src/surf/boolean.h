/* boolean.h - private parts of the surface Boolean union (boolean.c): the
 * constrained triangulation of one triangle split by its cut segments
 * (boolean_cdt.c). */
#ifndef GR_SURF_BOOLEAN_H
#define GR_SURF_BOOLEAN_H

#include <stdint.h>
#include "graft.h"
#include "core/array.h"

/* A local triangle: vertices counterclockwise, n[k] the triangle across
 * edge v[k]-v[(k+1)%3] (-1 on the border). */
typedef struct gr_bln_lt {
    int32_t v[3];
    int32_t n[3];
} gr_bln_lt;

/* Workspace, reused from triangle to triangle. */
typedef struct gr_bln_cdt {
    gr_vec xy;    /* double[2] per local vertex */
    gr_vec tri;   /* gr_bln_lt */
    gr_vec cons;  /* int32_t[2]: recovered constrained edges */
    gr_vec stack; /* int32_t[2]: (triangle, edge) to legalise */
    gr_vec todo;  /* int32_t[2]: constraints waiting */
} gr_bln_cdt;

void gr_bln_cdt_init(gr_bln_cdt *c);
void gr_bln_cdt_free(gr_ctx *ctx, gr_bln_cdt *c);
/* Restart with the counterclockwise triangle xy[0..5] as vertices 0, 1, 2. */
int gr_bln_cdt_begin(gr_ctx *ctx, gr_bln_cdt *c, const double xy[6]);
/* Append a vertex (not yet in the triangulation); its id is the count. */
int gr_bln_cdt_vertex(gr_ctx *ctx, gr_bln_cdt *c, const double xy[2], int32_t *id);
/* Split the border edge a-b (a before b counterclockwise) at vertex p,
 * which is taken to lie on it whatever its rounded coordinates say. */
int gr_bln_cdt_split_border(gr_ctx *ctx, gr_bln_cdt *c, int32_t a, int32_t b, int32_t p);
/* Insert vertex p inside (exact orient2d point location), Delaunay flips. */
int gr_bln_cdt_insert(gr_ctx *ctx, gr_bln_cdt *c, int32_t p);
/* Make p-q a chain of edges (through the vertices exactly on it) by
 * flips; the chain's edges are appended to c->cons.  GR_EGEOM when it
 * crosses an earlier constraint. */
int gr_bln_cdt_constrain(gr_ctx *ctx, gr_bln_cdt *c, int32_t p, int32_t q);

#endif
