/* aft.h - private: the advancing front of gr_tet_fill (Lohner and Parikh,
 * "Generation of three-dimensional unstructured grids by the advancing-front
 * method", 1988; Lohner, "Progress in grid generation via the advancing
 * front technique", 1996).
 *
 * The front is a set of oriented triangles whose right-hand normals point
 * into the part of the domain not yet filled.  A tetrahedron (a, b, c, p)
 * built on the front face (a, b, c) with p on the normal side is positive
 * (det(b-a, c-a, p-a) > 0, gr_orient3d(a, b, c, p) < 0); its three other
 * faces, as front faces, are (b, c, p), (a, p, c) and (a, b, p).
 * Adding or removing a tetrahedron toggles its faces: a face already on the
 * front (same nodes, opposite cycle) leaves it, any other face joins it.
 *
 * Spatial search: a dynamic loose octree over the front faces (Ulrich,
 * "Loose octrees", 2000).  A face lives in the deepest cell, found from the
 * centre of its box, whose size is at least 4 times its box's half extent
 * (fewer, fuller cells to visit).  Each cell
 * keeps the float box of the faces ever put in or below it (tighter than the
 * loose bounds, never shrunk) and the count of live faces below it: a query
 * (iterative, depth first) skips cells the front has left; the 8 children
 * of a cell are consecutive, their boxes and counts side by side in one
 * group (a query tests the 8 with one vector loop).  A cell's live
 * faces sit in one block of a pool (box, nodes and id: a query reads
 * contiguous memory and copies what it finds); a dead face leaves its block
 * at once (the last entry takes its place).
 */
#ifndef GR_VOL_AFT_H
#define GR_VOL_AFT_H

#include <math.h>
#include <stdint.h>
#include <string.h>
#include "graft.h"
#include "core/hash.h"
#include "core/array.h"

#define AFT_MAXDEPTH 40   /* octree depth */
#define AFT_MAXTRIES 5    /* quality levels a face goes through before it is stuck */

typedef struct gr_aft_face {
    int32_t v[3];   /* v[0] < 0: no longer on the front */
    int32_t tries;  /* failed attempts (sets the quality level) */
    int32_t gen;    /* queue entries with another gen are stale */
    int32_t key;    /* size class in the queue (aft_front.c) */
    double hf;      /* the size field at the centroid; < 0: not yet asked */
} gr_aft_face;

/* The queue: per attempt level, one bucket per face size class (a key of
 * floor(8 log2 of the box's extent sum)), each bucket in increasing face id
 * (taken from the end: newest first).  Smallest level, then smallest key,
 * then largest face id.  A face queued again below the newest face of its
 * bucket goes to the level's heap instead (smallest key, then largest id
 * on top): the pops come in the same order without shifting the bucket. */
typedef struct gr_aft_qitem {
    int32_t face, gen;
} gr_aft_qitem;

typedef struct gr_aft_hitem {
    int32_t key, face, gen;
} gr_aft_hitem;

typedef struct gr_aft_queue {
    gr_vec bucket;   /* gr_vec of gr_aft_qitem, bucket i holds key base + i */
    gr_vec heap;     /* gr_aft_hitem: faces queued again out of id order */
    int32_t base;    /* key of bucket 0 */
    size_t lowest;   /* no item below this bucket */
    size_t n;        /* items in the level (some stale) */
} gr_aft_queue;

/* Prefetch and lowest set bit (of a nonzero x) where the compiler has them. */
#if defined(__GNUC__) || defined(__clang__)
#define AFT_PREFETCH(p) __builtin_prefetch(p)
#define AFT_PREFETCH_W(p) __builtin_prefetch(p, 1)
#define AFT_LOW_BIT(x) __builtin_ctz(x)
#else
#define AFT_PREFETCH(p) ((void)0)
#define AFT_PREFETCH_W(p) ((void)0)
#define AFT_LOW_BIT(x) aft_low_bit(x)
static inline int aft_low_bit(unsigned x)
{
    int k = 0;
    while (!(x >> k & 1u))
        k++;
    return k;
}
#endif

/* A face as the octree and the query results keep it: its box and nodes
 * beside its id, so that searching and checking read contiguous memory.
 * The box is stored as b = (lo0, lo1, lo2, -inf, -hi0, -hi1, -hi2, -inf)
 * and a box it is tested against as q = (hi0, hi1, hi2, +inf, -lo0, -lo1,
 * -lo2, +inf): they are apart when some b[k] > q[k] (negation is exact, so
 * these are the comparisons lo > hi, hi < lo), 8 lanes side by side that
 * the compiler tests with two vector compares. */
typedef struct gr_aft_ent {
    float b[8];
    int32_t f;      /* face id */
    int32_t v[3];
} gr_aft_ent;

static inline void aft_box8_ent(float b[8], const float lo[3], const float hi[3])
{
    int j;
    for (j = 0; j < 3; j++) {
        b[j] = lo[j];
        b[4 + j] = -hi[j];
    }
    b[3] = b[7] = -HUGE_VALF;
}

static inline void aft_box8_query(float q[8], const float lo[3], const float hi[3])
{
    int j;
    for (j = 0; j < 3; j++) {
        q[j] = hi[j];
        q[4 + j] = -lo[j];
    }
    q[3] = q[7] = HUGE_VALF;
}

/* 1 when entry box b and query box q are apart (the 4 lane masks read
 * as two 64-bit words: no shuffle to or them together). */
static inline int aft_box8_apart(const float *b, const float *q)
{
    int32_t m[4];
    uint64_t u[2];
    int k;
    for (k = 0; k < 4; k++)
        m[k] = -(int32_t)(b[k] > q[k]) | -(int32_t)(b[k + 4] > q[k + 4]);
    memcpy(u, m, sizeof u);
    return (u[0] | u[1]) != 0;
}

/* A slot of the front's face hash: the sorted nodes of a live face and its
 * id (k[0] < 0: empty).  Dead faces leave the table (backward-shift
 * deletion), so it stays the size of the front and in cache. */
typedef struct gr_aft_slot {
    int32_t k[3];
    int32_t f;
} gr_aft_slot;

/* 8 sibling cells side by side, axis-major (one vector loop tests all 8):
 * per cell the box of every face ever put in it or below it, its live
 * count and the records a query reads next (its own faces' block, its
 * children), then the cold ones.  Cell c is lane c & 7 of group c >> 3;
 * the root is cell 0 (lanes 1..7 of group 0 stay empty); a cell's 8
 * children are one group.  A query tests a group's lanes and finds the
 * records of the cells it goes into in the lines it just read. */
typedef struct gr_aft_group {
    float lo[3][8], hi[3][8];
    int32_t live[8];      /* live faces in the cell and below */
    int32_t n[8];         /* the cell's own live faces: ent[first .. first + n) */
    int32_t kids[8];      /* first of the 8 children (a multiple of 8); -1: none */
    int32_t first[8];
    int32_t parent[8];
    int32_t capk[8];      /* the block holds 2^capk entries; -1: no block */
} gr_aft_group;

typedef struct gr_aft_tree {
    double lo[3], size;   /* root cube */
    gr_vec group;         /* gr_aft_group: the cells, 8 a group */
    gr_vec face_at;       /* 2 int32 per face: its cell, its place in the cell's block */
    gr_vec ent;           /* gr_aft_ent: the pool of cell blocks */
    int32_t freeblk[32];  /* free blocks of 2^k entries, -1: none */
    int32_t freekids;     /* free groups of 8 cells (first cell id, linked by its
                           * kids), -1: none */
} gr_aft_tree;

/* A node: its coordinates beside the marks a query and a validity check
 * put on it (one cache line holds two nodes; a query marking a node brings
 * in the coordinates and code the candidates and checks read next). */
typedef struct gr_aft_node {
    double x[3];
    int32_t mark;           /* query stamp (aft_front.c) */
    uint32_t code;          /* its sides of the candidate's planes (aft_valid.c) */
} gr_aft_node;

typedef struct gr_aft {
    gr_ctx *ctx;
    int32_t nin;            /* input nodes (never moved, ids kept) */
    gr_vec node;            /* gr_aft_node */
    gr_vec face;            /* gr_aft_face */
    gr_vec tet;             /* int32, 4 per tet; t[0] < 0: removed */
    gr_aft_queue queue[AFT_MAXTRIES]; /* faces to advance, per attempt level */
    gr_vec stuck;           /* int32 face ids that went through every level */
    gr_aft_slot *fslot;     /* live face hash: sorted nodes -> face id */
    size_t fcap, fn;        /* slots (a power of two), live faces in it */
    gr_aft_tree tree;
    int32_t nalive;         /* faces on the front */
    int32_t stamp;          /* of the last query (node marks) */
    gr_vec node_h;          /* double per node: the size field there, < 0: not yet asked */
    uint32_t cstamp;        /* the candidate the node codes are for */
    int32_t nstamp;
    /* query results */
    gr_vec qface;           /* gr_aft_ent */
    gr_vec qnode;           /* int32 */
    /* sizes */
    gr_size_fn size_fn;
    void *size_user;
    int size_capped;        /* size_fn at most the boundary sizes grown at grad (btree) */
    double grad, max_size;
    gr_octree *btree;       /* over the boundary nodes (bxyz) */
    double *bxyz, *bh;      /* boundary node coordinates and sizes */
    int32_t nb;
    int32_t nretries;
    /* star fill (aft_repair.c): the tets at each node, tets[start[v] ..
     * start[v + 1]) for nodes < pt_nnode among tets < pt_ntet (tets are
     * only appended, a removed one stays dead in its slot), built at the
     * first pocket growth and kept from one star fill to the next until
     * the tets added since pass a quarter of pt_ntet (NULL: not built) */
    size_t *pt_start;
    int32_t *pt_tet;
    size_t pt_ntet, pt_nnode;
    gr_aft_ent last_clash;  /* front face that refused the last candidate (f -1: none) */
    double nadvance, nquery_face, ntry; /* statistics for the debug log */
    double stuck_at[3];     /* the first stuck face's node at the last repair */
    int32_t nstuck_last;    /* the faces stuck then */
    double max_advance;     /* attempts before giving up (never hang) */
} gr_aft;

#define AFT_N(a, i) (&GR_VEC_AT(&(a)->node, gr_aft_node, (size_t)(i)))
#define AFT_X(a, i) (AFT_N(a, i)->x)
#define AFT_NNODE(a) ((a)->node.n)
#define AFT_F(a, i) (&GR_VEC_AT(&(a)->face, gr_aft_face, (size_t)(i)))
#define AFT_T(a, i) (&GR_VEC_AT(&(a)->tet, int32_t, 4 * (size_t)(i)))

/* aft_front.c: storage, face hash, queue, octree, toggles. */
/* A float box holding the double box [lo, hi] (rounded outwards). */
void gr_aft_fbox(const double lo[3], const double hi[3], float flo[3], float fhi[3]);
/* lo, size: a cube that holds the whole domain. */
int gr_aft_init(gr_aft *a, gr_ctx *ctx, const double *xyz, int32_t nnode, const double lo[3],
                double size, size_t nface_hint);
void gr_aft_free(gr_aft *a);
int gr_aft_add_node(gr_aft *a, const double p[3], int32_t *id);
/* The front face with these nodes (any order), or -1. */
int32_t gr_aft_find(const gr_aft *a, const int32_t v[3]);
/* Add a face to the front (it is queued with tries 0). */
int gr_aft_add_face(gr_aft *a, const int32_t v[3], int32_t *id);
void gr_aft_kill_face(gr_aft *a, int32_t f);
/* Queue face f (again) with its current tries. */
int gr_aft_push(gr_aft *a, int32_t f);
/* Next live face, or -1 when the queue is empty. */
int32_t gr_aft_pop(gr_aft *a);
/* Add tetrahedron t (positive) and toggle its faces on the front. */
int gr_aft_add_tet(gr_aft *a, const int32_t t[4]);
/* Remove tetrahedron id and toggle its faces back. */
int gr_aft_remove_tet(gr_aft *a, int32_t id);
/* Live faces whose bounding box meets [lo, hi] into a->qface (copies of
 * their entries), their nodes into a->qnode (each once). */
int gr_aft_query(gr_aft *a, const double lo[3], const double hi[3]);

/* aft_valid.c: exact validity of a candidate tetrahedron against the faces
 * and nodes of the last query (which must cover the tetrahedron's box). */
int gr_aft_tet_valid(gr_aft *a, const int32_t t[4], int32_t base);
/* 1 if the triangles (node ids) meet other than in their shared nodes and
 * the hull of those. */
int gr_aft_tri_clash(const gr_aft *a, const int32_t *u, const int32_t *w);
/* Mean ratio of (p0, p1, p2, p3) in [0, 1] when positive; -1 when inverted
 * or degenerate (floating point, for ranking only). */
double gr_aft_quality(const double *p0, const double *p1, const double *p2, const double *p3);
/* gr_aft_quality(p0, p1, p2, p3) for many p3 on one face (p0, p1, p2):
 * the face's terms once, the same result bit for bit. */
typedef struct gr_aft_qface {
    const double *p0, *p1, *p2;
    double e0[3], e1[3];  /* p1 - p0, p2 - p0 */
    double s3[3];         /* (p2 - p1)_j squared */
    double l2a;           /* |e0|^2 + |e1|^2 in gr_aft_quality's order */
} gr_aft_qface;
void gr_aft_qface_make(gr_aft_qface *Q, const double *p0, const double *p1, const double *p2);
double gr_aft_quality_on(const gr_aft_qface *Q, const double *p3);

/* aft_repair.c: a front where every face is stuck. */
int gr_aft_repair(gr_aft *a, int32_t round);
/* Fill each front component that is star-shaped from one of its nodes or
 * from a kernel point; *nfilled counts components closed, *npartial the
 * small ones without a kernel that were grown (tetrahedra removed behind
 * the faces that hid the kernel) but still not filled. */
int gr_aft_star_fill(gr_aft *a, int32_t *nfilled, int32_t *npartial);
/* Queue the stuck faces again from the first quality level. */
int gr_aft_requeue_stuck(gr_aft *a);

/* aft_fill.c: gr_tet_fill with what its caller already knows of the
 * boundary (zero: nothing, as gr_tet_fill). */
typedef struct gr_aft_fill_opts {
    /* triangles 0 .. nchecked - 1 are known not to cross each other (graft
     * mesh's layer top, tested by the layers): the self-crossing test of the
     * boundary only tests pairs with a later triangle */
    int32_t nchecked;
} gr_aft_fill_opts;
int gr_aft_tet_fill(gr_ctx *ctx, const double *xyz, int32_t nnode, const int32_t *tri,
                    int32_t ntri, const gr_tet_opts *opts, const gr_aft_fill_opts *fopts,
                    gr_mesh *out, gr_tet_report *rep);

/* aft.c */
double gr_aft_size(gr_aft *a, const double p[3]);
/* The size field at node v (asked once per node). */
double gr_aft_node_size(gr_aft *a, int32_t v);
/* Try to build a tetrahedron on face f; *ok = 1 when one was added. */
int gr_aft_advance(gr_aft *a, int32_t f, int *ok);

#endif
