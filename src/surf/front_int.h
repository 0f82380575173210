/* front_int.h - the working mesh shared by the advancing-front files
 * (front.c: storage, patch borders, driver, then trimesh.c's polishing;
 * front_adv.c: the front of one patch).
 *
 * Nodes keep a lazy list of their front edges (out and in) and of their
 * triangles: dead entries are skipped, never unlinked, so removal is O(1)
 * and walks stay short (a node has a handful of entries). */
#ifndef GR_SURF_FRONT_INT_H
#define GR_SURF_FRONT_INT_H

#include <stdint.h>
#include "core/array.h"
#include "core/hash.h"
#include "surf/front.h"

typedef struct fr_node {
    double x[3];
    double h;        /* size wanted at x */
    int32_t bgtri;   /* background facet under x in the current patch */
    int32_t curve;   /* ridge node: its curve; corner: -2; else -1 */
    int32_t out, in; /* heads of the front-edge lists (link ids, -1 none) */
    int32_t tris;    /* head of the triangle list */
    int32_t stamp;   /* scratch mark */
} fr_node;

typedef struct fr_edge {
    int32_t a, b;    /* unmeshed side on the left of a -> b */
    int32_t pos;     /* index in fr_mesh.live, -1 when dead */
    int32_t tries;
    int32_t stamp;   /* scratch mark */
    int32_t side;    /* a background facet on the unmeshed side (-1 none) */
    double len;
    double sn[3];    /* unit normal of the sheet the edge borders: its
                        triangle's, or for a border edge its facet's
                        (0: unknown).  A ridge node inside one patch (a
                        trailing edge) borders both sides, so the sheet
                        is the edge's, not its nodes' */
} fr_edge;

typedef struct fr_hent {
    double len;
    int32_t tries, id;
} fr_hent;

typedef struct fr_link {
    int32_t item, next;
} fr_link;

/* A front edge in its octree cell, with a ball holding it (float: a
 * test with a margin far above their roundings) so that a query rejects
 * it without reading the edge or its nodes. */
typedef struct fr_olink {
    int32_t item, next;
    float c[3], r;
} fr_olink;

typedef struct fr_mesh {
    gr_ctx *ctx;
    const gr_bg *bg;
    const gr_sizef *sf;
    gr_vec node;     /* fr_node */
    gr_vec tri;      /* 4 int32: nodes (counter-clockwise seen from the
                        normal), patch; node 0 < 0: removed */
    gr_vec edge;     /* fr_edge of the current patch */
    gr_vec live;     /* int32 ids of the live front edges */
    gr_vec link;     /* fr_link */
    gr_vec olink;    /* fr_olink: the cells of oct */
    gr_vec heap;     /* fr_hent, fewest tries then shortest first */
    gr_hash ridge;   /* ridge edges (node pairs): never swapped */
    gr_vec ridges;   /* the same, 2 int32 each, for the polishing */
    gr_vec oct;      /* loose octree over the patch's front edges */
    gr_vec toct;     /* and one over its triangles */
    double lo[3], osize; /* its root cell */
    int32_t patch;   /* being triangulated */
    double hscale;   /* the patch's sizes times this (below 1 on a retry) */
    gr_vec shrink;   /* fr_shrink: where the patch's failed tries stalled */
    int overlapped;  /* the last try ran over its own mesh */
    int32_t ntri_patch;
    double area_patch, area_made; /* the patch's background area (with the
                                     octree's box, front.c); its
                                     live triangles' (overlap: above it) */
    int32_t stamp;
} fr_mesh;

#define FR_N(m, i) (&GR_VEC_AT(&(m)->node, fr_node, i))
#define FR_E(m, i) (&GR_VEC_AT(&(m)->edge, fr_edge, i))
#define FR_T(m, i) (&GR_VEC_AT(&(m)->tri, int32_t, 4 * (size_t)(i)))
#define FR_L(m, i) (&GR_VEC_AT(&(m)->link, fr_link, i))
#define FR_OL(m, i) (&GR_VEC_AT(&(m)->olink, fr_olink, i))
#define FR_NT(m) ((int32_t)((m)->tri.n / 4))

/* Inside a shrink ball the sizes are times this, out to twice its radius
 * back to 1. */
#define FR_SHRINK 0.6

/* A ball round a stalled front edge, its round (the failed try that
 * left it): the sizes in it shrink on the next tries. */
typedef struct fr_shrink {
    double c[3], r;
    int32_t round;
} fr_shrink;

/* front.c */
/* The size wanted at x on background facet bt (-1 unknown): the field's,
 * times hscale and the shrink balls'. */
double gr_front_size(const fr_mesh *m, int32_t bt, const double x[3]);
int gr_front_add_node(fr_mesh *m, const double x[3], int32_t bgtri, int32_t curve, int32_t *id);
/* Front edge a -> b bordering the sheet of unit normal sn (NULL: unknown)
 * over background facet side (-1 none). */
int gr_front_add_edge(fr_mesh *m, int32_t a, int32_t b, const double *sn, int32_t side);
/* Unit normal of triangle t[0..2] into n (0 when degenerate) and the facet
 * under one of its nodes that agrees best with it. */
int32_t gr_front_tri_side(const fr_mesh *m, const int32_t *t, double *n);
void gr_front_kill_edge(fr_mesh *m, int32_t e);
/* The heap of edges to advance: fewer tries first, then shorter. */
int gr_front_heap_push(fr_mesh *m, int32_t e);
int32_t gr_front_heap_pop(fr_mesh *m);
/* Visit the live front edges (a superset of those) within the box
 * [x - r, x + r]. */
typedef int (*gr_front_visit)(void *user, int32_t e);
int gr_front_near_edges(const fr_mesh *m, const double x[3], double r, gr_front_visit fn,
                        void *user);
/* The live triangles of the current patch (a superset) within the box. */
int gr_front_near_tris(const fr_mesh *m, const double x[3], double r, gr_front_visit fn,
                       void *user);
/* Live front edge a -> b, or -1. */
int32_t gr_front_find_edge(const fr_mesh *m, int32_t a, int32_t b);
int gr_front_add_tri(fr_mesh *m, int32_t a, int32_t b, int32_t c, int32_t *id);
/* Area of the triangle of nodes t[0..2]. */
double gr_front_tri_area(const fr_mesh *m, const int32_t *t);
/* Live triangles of the current patch (or of any) on edge a-b. */
int32_t gr_front_edge_tris(const fr_mesh *m, int32_t a, int32_t b, int any_patch);
/* Unit normal of the background facet t. */
const double *gr_front_bg_normal(const fr_mesh *m, int32_t t);
/* Project x onto the current patch (start: a facet near it, -1 none). */
int32_t gr_front_project(const fr_mesh *m, int32_t start, const double x[3], double out[3]);

/* front_adv.c: triangulate the current patch from the live front. */
int gr_front_advance(fr_mesh *m);

#endif
