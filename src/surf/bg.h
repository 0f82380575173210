/* bg.h - the background surface a surface mesh is made on: an STL-like
 * triangulation analysed once (edges, open / non-manifold / inconsistent
 * edges, zero-area facets, ridges, corners, ridge curves and patches), with
 * one octree per patch (built on the patch's first octree projection) so
 * that points are projected onto the right side of every ridge. */
#ifndef GR_SURF_BG_H
#define GR_SURF_BG_H

#include <stdint.h>
#include "graft.h"

enum { GR_BG_SMOOTH = 0, GR_BG_RIDGE = 1, GR_BG_CORNER = 2 };

typedef struct gr_bg {
    const gr_mesh *m;     /* nodes and triangles (tri, tri_zone) */
    gr_ctx *ctx;          /* the build's: allocates the patch octrees on demand */
    void *block;          /* holds tri_n .. node_kind, tri_patch, patch_tri */
    int32_t nedge;
    int32_t *edge;        /* 2*nedge node pairs, lower id first */
    int32_t *edge_nt;     /* triangles on each edge */
    int32_t *edge_tri;    /* 2*nedge: the first two of them (-1 none) */
    int32_t *tri_edge;    /* 3*ntri: edge of side k (nodes k, k+1) */
    double *tri_n;        /* 3*ntri unit normals, 0 for zero-area facets */
    uint8_t *edge_ridge;  /* nedge: 1 on a ridge */
    int8_t *node_kind;    /* nnode: GR_BG_* */
    /* ridge curves: polylines of ridge edges between corners */
    int32_t ncurve;
    int32_t *curve_ptr;   /* ncurve+1 offsets into curve_node / curve_s */
    int32_t *curve_node;  /* nodes along each curve, both ends included */
    double *curve_s;      /* arc length at each of those nodes */
    int32_t *curve_zone;  /* 2*ncurve: zones on the two sides (equal if one) */
    /* patches: triangles connected across non-ridge edges */
    int32_t npatch;
    int32_t *tri_patch;   /* ntri */
    int32_t *patch_zone;  /* npatch */
    int32_t *patch_ptr;   /* npatch+1 offsets into patch_tri */
    int32_t *patch_tri;   /* triangles of each patch */
    /* per patch, NULL until its first gr_bg_project: its facets' node
     * triples in patch_tri order and the octree over them */
    int32_t **patch_conn;
    gr_octree **patch_tree;
    /* diagnostics */
    int32_t nopen, nnonmanifold, ninconsistent, ndegenerate;
    int32_t first_open, first_nonmanifold, first_inconsistent, first_degenerate;
    double bbox[6];
    double diag;          /* bounding-box diagonal: the model size */
} gr_bg;

/* Analyse m (kept by pointer).  feature_deg: ridge when the normals of
 * two neighbouring facets differ by more than this angle. */
int gr_bg_build(gr_ctx *ctx, gr_bg *bg, const gr_mesh *m, double feature_deg);
void gr_bg_free(gr_ctx *ctx, gr_bg *bg);
/* The triangulators' output: the live triangles of tri4[4 k] (three nodes
 * and a patch; a dead one has node -1) over nodes whose x, y, z open each
 * record of `stride` bytes at `nodes`, unused nodes dropped, zones from
 * the background.  map[nv] (the caller's) gets each node's new index or
 * -1.  GR_ENOMEM leaves out empty. */
int gr_bg_emit(gr_ctx *ctx, const gr_bg *bg, const int32_t *tri4, int32_t nt0,
               const void *nodes, size_t stride, int32_t nv, int32_t *map, gr_mesh *out);
/* Project p onto the patch: closest point (out) and its background
 * triangle (returned, -1 if the patch is empty).  The first call on a
 * patch builds its octree (bg is shared state then: one thread at a
 * time); without memory for it, a scan of the patch's facets. */
int32_t gr_bg_project(const gr_bg *bg, int32_t patch, const double p[3], double out[3]);
/* The same, walking from background facet start across non-ridge edges
 * while the distance drops (small moves); the octree when start is not in
 * the patch or the walk runs long. */
int32_t gr_bg_project_near(const gr_bg *bg, int32_t patch, int32_t start, const double p[3],
                           double out[3]);
/* Point at arc length s along curve c (clamped), and the curve segment. */
int32_t gr_bg_curve_point(const gr_bg *bg, int32_t c, double s, double out[3]);
double gr_bg_curve_length(const gr_bg *bg, int32_t c);

#endif
