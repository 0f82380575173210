/* layers.h - private state of the prism-layer generator (layers*.c).
 *
 * The layers are built from "columns": a column is one marching direction
 * at one wall node, carrying `L` layer nodes.  A node on a smooth wall has
 * one column; a node on a sharp convex ridge has one column per side of the
 * ridge plus the columns of the fan between them (Ito et al., AIAA J. 45(1),
 * 2007).  Every cell is written once in terms of (column, layer) pairs, so
 * node ids never change while the heights are reduced:
 *   node(c, 0) = the wall node of c;  node(c, k) = nn + c*L + k - 1. */
#ifndef GR_VOL_LAYERS_H
#define GR_VOL_LAYERS_H

#include <stdint.h>
#include "graft.h"
#include "core/array.h"

typedef struct lay_state {
    gr_ctx *ctx;
    /* the wall */
    int32_t nn, nf;
    const double *x;
    const int32_t *tri;
    double *fn;           /* 3*nf unit normals (into the fluid) */
    int32_t *vf_start;    /* node -> faces CSR (nn + 1) */
    int32_t *vf;          /* ordered around the node where the fan is a disc */
    int32_t ne;           /* edges */
    int32_t *edge;        /* 2*ne: a, b as run by edge_face[0] */
    int32_t *edge_face;   /* 2*ne: left face (a->b in it), right face or -1 */
    int32_t *fedge;       /* 3*nf: edge of face side k (nodes k, k+1) */
    uint8_t *border;      /* nn: 1 on an open (symmetry) border */
    uint8_t *sharp;       /* ne: 1 on a sharp convex ridge (multi-direction) */
    uint8_t *fan_kind;    /* nn: 0 no fan (pinched or unused), 1 closed, 2 open */
    uint8_t *ridge_end;   /* nn: 1 where a ridge ends at a smooth node */
    double *ridge_t;      /* 4*nn: unit ridge tangent at a node on one or two
                             sharp edges (0 elsewhere), and 1 where the fans
                             turn about it (lay_ridge_tangents) */
    int32_t *efan_off;    /* 2*ne: fan columns of edge e at its end a (2e) or b
                             (2e+1), ordered from the left face's column to
                             the right face's: efan[off .. off + efan_n[e]] */
    int32_t *efan_n;      /* ne: fan steps across a sharp edge */
    gr_vec efan;          /* int32 pool */
    gr_vec caps;          /* int32 records: node, centre column, m, m columns */
    int8_t *e_ori;        /* ne: strip order of a sharp edge's fans along its
                             ridge chain (the cross-section diagonals of the
                             fan cells, lay_strip_lo) */
    int32_t ntent;        /* tents: one apex node over each ridge edge with
                             fans at both ends, pyramids on its top quads */
    int32_t *tent_edge;   /* ntent: the edge */
    double *tent_h;       /* ntent: apex height over the fan top, in edge lengths */
    int32_t ngroove;      /* ridge nodes whose groove between two tents is
                             filled (lay_grooves) */
    /* options */
    int32_t L;
    double h0, growth, total;
    double convex_angle;  /* degrees */
    int32_t sym_axis;
    double sym_value;
    int32_t nsmooth;
    int no_fit;           /* 1: skip the first-height fit (the retry) */
    int close_ends;       /* 1: the stacks at ridge ends close onto the wall
                             node (graft mesh); 0: split cells up the ridge
                             end's column (gr_layers_make, _fixed; a
                             closed prescribed column, split 2, closes its
                             faces' stacks all the same: lay_closed_end) */
    int plain_end_fans;   /* 1: fans next to ridge ends slerp (the first retry) */
    /* columns */
    int32_t ncol, ccap;
    int32_t *col_node;
    double *col_dir;      /* 3*ncol unit directions */
    double *col_scale;    /* step length per unit normal height */
    double *col_T;        /* total height of the column's stack */
    double *col_fix;      /* 3*ncol or NULL: change of the first step (in
                             first heights) that fits the faces' first
                             heights, fading to 0 at the top layer */
    double *col_lean;     /* 3*ncol or NULL: lean of the layer nodes above
                             the first per unit height (lay_end_leans) */
    uint8_t *col_free;    /* 1: a fan column (direction from its ends) */
    int32_t *col_fan;     /* 4*ncol, fan columns: ends a, b, step j of n (slerp);
                             a = -2: a corner's centre (mean of its cap
                             polygon's directions) */
    int32_t *corner_col;  /* 3*nf: column of each face corner */
    /* cells, as node ids (fixed once built) */
    gr_vec pri, pyr, tet; /* int32 */
    gr_vec base;          /* int32: first-layer cells, 6-int records of column
                             ids (-1 padded) for height smoothing */
    gr_vec stk;           /* int32: first prism (index in pri) of each stack:
                             a face's, a fan strip's, a cap sector's */
    gr_vec symq, symt;    /* int32 quads / triangles on the symmetry plane */
    gr_vec top;           /* int32 triangles of the top of the layers */
    int32_t nmulti_nodes, nmulti_dirs;
    int32_t nfoam[2];     /* prisms relabelled or nudged for OpenFOAM's
                             orientation test [0], failing it still [1] */
    int32_t nlowered, nsplit; /* wall faces with a lowered stack, at ridge ends */
    double fh_ok_full;    /* first height within 1% on this fraction of the
                             faces whose stacks are not reduced */
    double jac_stack[2];  /* min prism corner Jacobian / its stack's mean,
                             over the faces' stacks [0], the fans' [1] */
    int32_t njac_low[2];  /* prisms below LAY_JAC_MIN by either ratio */
    int32_t *node_map;    /* ntot: output id of each node (the unused layer
                             nodes of closed ridge ends dropped), or NULL
                             when every node is used */
    /* positions */
    int32_t ntot;
    double *xyz;          /* 3*ntot */
    /* prescribed columns (gr_layers_make_fixed, layers_fixed.c); pin is
     * NULL without them */
    const gr_layer_columns *cols;
    int32_t *pin;         /* nn: the prescribed column of a border node, or -1 */
    int32_t *pin_col;     /* cols->ncol: the column built at each */
    double *pin_w;        /* ncol: blend weight toward the nearest prescribed
                             column (1 on it, 0 from LAY_PIN_RINGS + 1 rings) */
    int32_t *pin_src;     /* ncol: that prescribed column, or -1 */
    double *pin_n;        /* 3 * cols->ncol: mean unit normal of the faces at
                             each prescribed column (its heights are measured
                             along it) */
    gr_vec ifq;           /* int32 quads on the interface (side faces along
                             the prescribed border) */
    gr_vec ift;           /* int32 triangles there (split sides) */
} lay_state;

/* 1 at a ridge end whose stacks close onto its wall node (S->close_ends,
 * or a closed prescribed column; not a split one): its column is not
 * used, the cells there have the wall node instead of its layer nodes
 * (lay_face_cells, lay_taper), and nothing there is a sliver of the layer
 * step over the wall edge: the taper's cells are cones from the fan's
 * cross-section to the node, the faces' cells pyramids with their apex at
 * it. */
static inline int lay_closed_end(const lay_state *S, int32_t v)
{
    if (!S->ridge_end || !S->ridge_end[v])
        return 0;
    if (S->pin && S->pin[v] >= 0) /* a closed prescribed column (split 2) */
        return S->cols->split && S->cols->split[S->pin[v]] == 2;
    return S->close_ends;
}

/* 1 if prescribed column i is closed (split 2: its points all its wall
 * node, the retained stacks round it pyramids with their apex there) */
static inline int lay_pin_closed(const lay_state *S, int32_t i)
{
    return S->cols->split && S->cols->split[i] == 2;
}

/* prescribed column i of column c, or -1 */
static inline int32_t lay_pinned(const lay_state *S, int32_t c)
{
    int32_t i = S->pin && !S->col_free[c] ? S->pin[S->col_node[c]] : -1;
    return i >= 0 && lay_pin_closed(S, i) ? -1 : i; /* closed: its column is unused */
}

/* point k (0 = the wall node) of prescribed column i */
static inline const double *lay_pin_xyz(const lay_state *S, int32_t i, int32_t k)
{
    return S->cols->xyz + 3 * (size_t)(S->cols->start[i] + k);
}

/* node id of column c at layer k (0 = wall) */
static inline int32_t lay_node(const lay_state *S, int32_t c, int32_t k)
{
    return k == 0 ? S->col_node[c] : S->nn + c * S->L + k - 1;
}

/* node id of tent t's apex (after every column's layer nodes) */
static inline int32_t lay_apex(const lay_state *S, int32_t t)
{
    return S->nn + S->ncol * S->L + t;
}

/* column of a layer node (-1 for a wall node; ncol + t for tent t's apex) */
static inline int32_t lay_col_of(const lay_state *S, int32_t v)
{
    if (v < S->nn)
        return -1;
    return v < S->nn + S->ncol * S->L ? (v - S->nn) / S->L : S->ncol + (v - lay_apex(S, 0));
}

/* 1 on a node of the top of the layers (layer L or an apex) */
static inline int lay_is_top(const lay_state *S, int32_t v)
{
    return v >= S->nn && (v >= lay_apex(S, 0) || (v - S->nn) % S->L == S->L - 1);
}

/* layers_dir.c */
double lay_most_normal(const double *n, int32_t m, double d[3]);
int lay_columns(lay_state *S);
int lay_add_col(lay_state *S, int32_t node);
int lay_directions(lay_state *S);

/* layers_multi.c */
int lay_multi(lay_state *S);
int lay_multi_cells(lay_state *S);
int lay_orient_push(lay_state *S, int kind, int32_t *nodes);
void lay_place_tents(lay_state *S);
int lay_grooves(lay_state *S, int32_t *nadd);
int lay_foam_orient(lay_state *S, int32_t *nfixed, int32_t *nleft);

/* layers_height.c */
int lay_probe(lay_state *S);
int lay_heights(lay_state *S, int32_t *nreduced, double *fh_ok, double *jac_ratio);
int lay_top_crossings(lay_state *S, int32_t *nbad);
void lay_jac_stacks(lay_state *S);
double lay_jac_ratio(const lay_state *S);

/* layers_fixed.c */
int lay_pin_check(lay_state *S, const gr_mesh *wall, int32_t top_zone, int32_t sym_zone);
int lay_pin_rings(lay_state *S);
double lay_pin_height(const lay_state *S, int32_t i);
void lay_pin_T(lay_state *S, int blend);
double lay_pin_profile(const lay_state *S, int32_t c, int32_t k, double s, double s_top);
void lay_pin_place(lay_state *S);
void lay_pin_dirs(lay_state *S);
int lay_pin_split(lay_state *S);
void lay_pin_fit(const lay_state *S, double *tau, double *v0, double *w);
int lay_pin_face(const lay_state *S, const int32_t *v, int n);

/* layers.c */
void lay_vec3_unit(double v[3]);
/* gr_layers_make for a wall its caller has already tested for
 * self-crossing (graft mesh's pipeline does, for its own message): the
 * test is the most expensive check of the input, so it is not run twice. */
int lay_make_crossing_checked(gr_ctx *ctx, const gr_mesh *wall, const gr_layer_opts *opts,
                              int32_t top_zone, int32_t sym_zone, gr_mesh *out,
                              gr_layer_report *rep);
int lay_stack_start(lay_state *S);

#endif
