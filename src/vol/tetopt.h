/* tetopt.h - private state of the tetrahedral mesh improver (tetopt*.c).
 *
 * The mesh is kept as tet slots with face neighbours, built once and
 * updated locally by every flip:
 *
 *   tet[4t+i]  node i of slot t (UGRID order, positive); tet[4t] < 0: free
 *   nb[4t+i]   4u+j when face i of t (opposite node i) is face j of u,
 *              -1 on the boundary of the tetrahedra
 *   q[t]       quality of t (gr_topt_quality, higher is better), set
 *              through gr_topt_set_q, which keeps t's bit in bad[]
 *   vt[v]      one live tet holding node v (-1: none)
 *
 * Quality: the dihedral angles are folded into one "effective angle"
 *   a = min(theta_min, (180 deg - theta_max) / 2),
 * so that 10 and 160 degrees score the same (a >= 10 deg exactly when
 * every dihedral angle is in [10, 160]); q = -cos(a) is monotone in a
 * and needs no acos (-2 for a tetrahedron that is flat or inverted in
 * floating point).  Exact positivity (gr_orient3d) is checked separately
 * before any change is accepted. */
#ifndef GR_VOL_TETOPT_H
#define GR_VOL_TETOPT_H

#include <stdint.h>
#include "graft.h"

typedef struct gr_topt {
    gr_ctx *ctx;
    double *xyz;
    int32_t nnode;
    double **xyzp;         /* the caller's node array, which may grow (edge
                              splits), or NULL: no new nodes */
    int32_t node_cap;      /* nodes room in *xyzp and the per-node arrays */
    int32_t *tet, *nb;
    double *q;
    uint32_t *mark;        /* per slot: == stamp when visited */
    uint8_t *dirty;        /* per slot: changed since its last failed flip try */
    uint8_t *fresh;        /* per slot: changed since its last failed split try */
    uint64_t *bad;         /* bit per slot: live and below q_topo (= q_smooth) */
    uint32_t stamp;
    int32_t *freel;        /* free slots, used last in first out */
    int32_t nslot, cap, nfree;
    int32_t *vt;
    uint8_t *movable;      /* 1: interior node with id >= nfixed */
    uint32_t *node_seen;   /* == node_pass: smoothed in this pass */
    uint32_t node_pass;
    /* scratch for stars: star tets, local index of the centre node */
    int32_t *star, *star_loc;
    double *star_qt, *star_qb; /* star qualities: last scan, last accepted */
    int32_t star_cap;
    double q_topo, q_smooth; /* work on tets below these qualities */
    int64_t nflips, nsmoothed, nsplit;
} gr_topt;

/* The largest cavities a move may replace (gr_topt_replace). */
#define GR_TOPT_MAXOLD 32
#define GR_TOPT_MAXNEW 32

/* One candidate move: old tets out, new tets in. */
typedef struct gr_topt_move {
    int32_t old[GR_TOPT_MAXOLD], nw[4 * GR_TOPT_MAXNEW];
    double qnw[GR_TOPT_MAXNEW]; /* the new tets' qualities */
    int nold, nnew;
    double qold, qnew; /* worst quality of the old and of the new tets */
} gr_topt_move;

/* The cosine of the dihedral angle at side p q of the tet (a, b, p, q)
 * (either orientation), clamped to [-1, 1]; -1 (no bound: a quality is
 * always below 0) when degenerate. */
double gr_topt_side_cos(const double *pa, const double *pb, const double *p, const double *q);

/* Quality of the tetrahedron a b c d (see above). */
double gr_topt_quality(const double *a, const double *b, const double *c, const double *d);
double gr_topt_quality_ids(const gr_topt *m, const int32_t *v);
/* 1 if the tetrahedron is positive, exactly. */
int gr_topt_positive(const gr_topt *m, const int32_t *v);

/* Replace the nold live tets old[] by the nnew tets nw[4*nnew] (which
 * must fill the same region, every one positive); faces and node links
 * are updated; qnew: their qualities, or NULL to compute them.  Returns 1,
 * changing nothing, when the new tets' faces do
 * not pair up with each other and the cavity's outer faces; GR_ENOMEM
 * leaves the mesh unchanged. */
int gr_topt_replace(gr_topt *m, const int32_t *old, int nold, const int32_t *nw, int nnew,
                    const double *qnew);
/* q[t] = q, and t's bad bit. */
void gr_topt_set_q(gr_topt *m, int32_t t, double q);
/* A fresh stamp for m->mark. */
uint32_t gr_topt_stamp(gr_topt *m);

/* Multi-face removal (Shewchuk) from face f of slot t: the triangles
 * sandwiched between the two apexes u, w of that face, chosen by a
 * dynamic programme over their tree, give way to the tets around the new
 * edge u-w (2m tets -> m+2; m = 1 is the 2-3 flip).  0 if face f is on
 * the boundary; mv->nnew = 0 when nothing beats the old tets, or nothing
 * has a worst quality above floor. */
int gr_topt_eval_faces(const gr_topt *m, int32_t t, int f, double floor, gr_topt_move *mv);

/* Try the best of the 2-3 flips on its faces and the removals of its
 * edges for slot t; *done = 1 when one was made. */
int gr_topt_flip_tet(gr_topt *m, int32_t t, int *done);
/* Smooth node v if that improves the worst tet of its star; *done = 1
 * when it moved. */
int gr_topt_smooth_node(gr_topt *m, int32_t v, int *done);
/* Split an interior edge of slot t at a new smoothed node when that
 * raises the worst quality of the edge's ring (tetopt_split.c); *done = 1
 * when one was made.  Nothing without m->xyzp. */
int gr_topt_split_tet(gr_topt *m, int32_t t, int *done);
/* gr_tet_improve on a node array that may grow: *xyz (allocated with
 * ctx's allocator) and *nnode are updated when edges are split at new
 * nodes, appended after the others. */
int gr_topt_improve(gr_ctx *ctx, double **xyz, int32_t *nnode, int32_t nfixed, int32_t **tet,
                    int32_t *ntet, int32_t sweeps, gr_tet_report *rep);
/* Collect the star of node v into m->star / m->star_loc; *n its size. */
int gr_topt_star(gr_topt *m, int32_t v, int32_t *n);

#endif
