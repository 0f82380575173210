/* mesh.h - private helpers around gr_mesh: element tables by kind. */
#ifndef GR_MESH_MESH_H
#define GR_MESH_MESH_H

#include "graft.h"

/* Nodes per element of kind GR_TET..GR_HEX: 4, 5, 6, 8. */
int gr_kind_nodes(int kind);
/* Name of an element kind ("tetrahedron", ...). */
const char *gr_kind_name(int kind);
/* Count and connectivity of one kind (pointer into m). */
int32_t gr_mesh_count(const gr_mesh *m, int kind);
int32_t *gr_mesh_conn(const gr_mesh *m, int kind);
/* Total volume elements; global id runs tets, pyramids, prisms, hexes. */
int64_t gr_mesh_nelem(const gr_mesh *m);
/* Split a global element id into kind and local index. */
void gr_mesh_elem_split(const gr_mesh *m, int64_t id, int *kind, int32_t *local);
/* Add a zone (tag must be new); name may be NULL ("zone<tag>"). */
int gr_mesh_add_zone(gr_ctx *ctx, gr_mesh *m, int32_t tag, int type, const char *name);
/* Ensure every tag used by a boundary face has a zone entry (GR_BC_NONE). */
int gr_mesh_fill_zones(gr_ctx *ctx, gr_mesh *m);

/* Do triangles A and B (node ids into xyz) meet other than at their shared
 * nodes (exact; a shared edge counts only as a coplanar fold)?  The pair
 * test of gr_surface_intersections (mesh/selfisect.c). */
int gr_tri_pair_improper(const double *xyz, const int32_t A[3], const int32_t B[3]);

#endif
