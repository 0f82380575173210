/* adjacency.h - face to elements, node to elements, boundary extraction.
 *
 * Faces are matched by a counting sort on their smallest node (one bucket
 * per node, O(n) memory and time), then a small sort inside each bucket on
 * the remaining sorted nodes: identical node sets end up side by side.  A
 * "face occurrence" is one face of one volume element (its OUTWARD cycle,
 * tables in geom/measure.h) or one boundary face of the mesh (its cycle as
 * stored, which by convention points INTO the volume).
 *
 * Limits: fewer than 2^32 face occurrences and fewer than 2^31 volume
 * elements (GR_ERANGE otherwise); a global element id runs tets, pyramids,
 * prisms, hexahedra (graft.h). */
#ifndef GR_MESH_ADJACENCY_H
#define GR_MESH_ADJACENCY_H

#include <stdint.h>
#include "graft.h"

/* Occurrence kinds: GR_TET..GR_HEX, then the boundary faces. */
enum { GR_OCC_TRI = 4, GR_OCC_QUAD = 5 };

typedef struct gr_faceocc {
    int32_t nnode;
    int64_t base[7];  /* codes of kind k are [base[k], base[k+1]) */
    uint32_t *start;  /* nnode + 2 entries; bucket v is [start[v], start[v+1]) */
    uint32_t *code;   /* base[6] occurrence codes, bucketed by smallest node */
} gr_faceocc;

/* One decoded occurrence. */
typedef struct gr_face_rec {
    uint32_t code;
    int8_t kind;      /* GR_TET..GR_HEX, GR_OCC_TRI, GR_OCC_QUAD */
    int8_t lface;     /* local face of the element (-1 for boundary faces) */
    int8_t nv;        /* 3 or 4 */
    int32_t index;    /* local element index within its kind, or boundary face index */
    int32_t v[4];     /* the cycle (v[3] = -1 for triangles) */
    int32_t key[4];   /* the nodes sorted (key[3] = INT32_MAX for triangles) */
} gr_face_rec;

/* in: m (indices valid, see gr_mesh_validate); with_bfaces: 1 to include
 * the mesh's boundary triangles and quads.  out: fo (free with
 * gr_faceocc_free). */
int gr_faceocc_build(gr_ctx *ctx, const gr_mesh *m, int with_bfaces, gr_faceocc *fo);
void gr_faceocc_free(gr_ctx *ctx, gr_faceocc *fo);
void gr_faceocc_decode(const gr_mesh *m, const gr_faceocc *fo, uint32_t code, gr_face_rec *r);

/* Called once per group of occurrences with the same node set (n >= 1,
 * recs sorted by code); a non-zero return stops the walk and is returned. */
typedef int (*gr_face_group_fn)(void *user, const gr_face_rec *recs, int n);
/* Walk the groups whose smallest node is in [lo, hi), in node order. */
int gr_faceocc_groups(gr_ctx *ctx, const gr_mesh *m, const gr_faceocc *fo, int32_t lo,
                      int32_t hi, gr_face_group_fn fn, void *user);
/* The largest bucket: how many records gr_faceocc_walk's scratch needs. */
uint32_t gr_faceocc_max_bucket(const gr_faceocc *fo);
/* The same walk with the caller's scratch (>= gr_faceocc_max_bucket
 * records); allocates nothing, so threads may walk disjoint node ranges of
 * one fo at once. */
int gr_faceocc_walk(const gr_mesh *m, const gr_faceocc *fo, int32_t lo, int32_t hi,
                    gr_face_rec *scratch, gr_face_group_fn fn, void *user);

/* +1 if cycles a and b (nv nodes, same node set) run the same way, -1 if
 * opposite, 0 if they are different polygons (quads only). */
int gr_face_cycle_cmp(int nv, const int32_t *a, const int32_t *b);

/* Code of face f of element `local` of kind (element faces are numbered
 * kind by kind, gr_elem_nface_tab faces each). */
int64_t gr_adj_face_code(const gr_mesh *m, int kind, int32_t local, int f);

/* Neighbours across element faces: nbr[gr_adj_face_code(...)] is the global
 * id of the element on the other side, -1 when there is none, -2 when the
 * face is on three or more elements.  *nbr has base[4] entries. */
int gr_adj_face_neighbors(gr_ctx *ctx, const gr_mesh *m, int32_t **nbr);

/* Node to elements (CSR): the global ids of the elements around node v are
 * elems[start[v] .. start[v+1]-1], ascending. */
int gr_adj_node_elems(gr_ctx *ctx, const gr_mesh *m, int64_t **start, int32_t **elems);

/* The faces on exactly one element, with the boundary convention (right-
 * hand normal into the element) and the element's global id. */
typedef struct gr_bfaces {
    int32_t ntri;
    int32_t *tri;       /* 3*ntri */
    int32_t *tri_elem;  /* ntri */
    int32_t nquad;
    int32_t *quad;      /* 4*nquad */
    int32_t *quad_elem; /* nquad */
} gr_bfaces;

int gr_adj_boundary(gr_ctx *ctx, const gr_mesh *m, gr_bfaces *out);
void gr_bfaces_free(gr_ctx *ctx, gr_bfaces *b);

#endif
