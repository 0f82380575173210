/* foreign.h - what the SU2 and Gmsh modules share: node-order tables
 * between UGRID and the VTK/Gmsh families, repair of meshes written by
 * other tools (wholly mirrored elements, boundary faces pointing out of the
 * domain), zone types guessed from names, and the zone/face order writers
 * emit.
 *
 * Node orders (UGRID = graft's internal order, see graft.h):
 *   tetrahedron, hexahedron: identical in UGRID, VTK (SU2) and Gmsh;
 *   pyramid: VTK/SU2/Gmsh base 0-1-2-3 + apex 4, file node i = ugrid
 *            node gr_fgn_pyr_vtk[i] = (1,0,3,4,2);
 *   prism:   Gmsh = UGRID; VTK/SU2 is the mirror image, file node i =
 *            ugrid node gr_fgn_pri_vtk[i] = (0,2,1,3,5,4) (an involution).
 * Boundary faces: graft's point INTO the volume; SU2 and Gmsh files point
 * out of the domain, so writers reverse every face and readers decide per
 * face from the element it bounds (see gr_fgn_orient_faces). */
#ifndef GR_IO_FOREIGN_H
#define GR_IO_FOREIGN_H

#include <stdint.h>
#include "graft.h"
#include "core/array.h"

extern const int gr_fgn_pyr_vtk[5];     /* file(VTK/Gmsh) i <- ugrid [i] */
extern const int gr_fgn_pyr_from_vtk[5]; /* ugrid i <- file [i] */
extern const int gr_fgn_pri_vtk[6];     /* both directions (involution) */

/* Boundary type guessed from a zone name, case-insensitive:
 * contains "far", "inlet", "outlet", "inflow" or "outflow" -> GR_BC_FIXED;
 * contains "sym" -> GR_BC_ADJACENT; anything else -> GR_BC_WALL. */
int gr_fgn_guess_bc(const char *name);
/* Hand parsed element and face arrays (file node order, VTK/Gmsh) to m in
 * UGRID order: pyramids reordered, prisms too when mirror_prisms (SU2). */
void gr_fgn_store(gr_ctx *ctx, gr_mesh *m, gr_vec conn[4], gr_vec *tri, gr_vec *tri_zone,
                  gr_vec *quad, gr_vec *quad_zone, int mirror_prisms);

/* Reverse a boundary face in place (keeps node 0): (a,b,c) -> (a,c,b),
 * (a,b,c,d) -> (a,d,c,b). */
void gr_fgn_flip(int32_t *f, int nv);

/* Mirror every element whose corner tetrahedra are ALL negative with a
 * certain sign (a floating-point determinant beyond its rounding bound,
 * as in Shewchuk's orient3d filter), as SU2 itself does on loading.
 * Elements with mixed or uncertain signs are left as they are (the mesh
 * check reports them).  nfixed (may be NULL): how many were mirrored. */
int gr_fgn_fix_elements(gr_ctx *ctx, gr_mesh *m, int64_t *nfixed);

/* Make every boundary face point into the volume: a face that is a face
 * of exactly one volume element is oriented from that element; other
 * faces (no element, or two: an inner surface) are reversed when
 * flip_default is 1 (the file convention is "outward") and kept
 * otherwise.  nflip_odd (may be NULL): faces whose element contradicted
 * the file convention. */
int gr_fgn_orient_faces(gr_ctx *ctx, gr_mesh *m, int flip_default, int64_t *nflip_odd);

/* Writers: the zones to write, sorted by tag, including a "zone<tag>"
 * entry for any face tag without a zone; and for zone z the faces
 * tri_idx[tri_start[z] .. tri_start[z+1]) (file order within a zone),
 * likewise quads.  Free everything with gr_fgn_order_free. */
typedef struct gr_fgn_order {
    int32_t nzone;
    gr_zone *zone;
    int64_t *tri_start, *quad_start; /* nzone + 1 */
    int32_t *tri_idx, *quad_idx;
} gr_fgn_order;

int gr_fgn_order_make(gr_ctx *ctx, const gr_mesh *m, gr_fgn_order *o);
void gr_fgn_order_free(gr_ctx *ctx, gr_fgn_order *o);

/* Decimal text of v at p (no NUL); returns the number of chars (<= 20). */
int gr_fgn_put_i64(char *p, int64_t v);

/* Run the repairs above after a foreign reader, logging what changed. */
int gr_fgn_after_read(gr_ctx *ctx, gr_mesh *m, const char *name);

#endif
