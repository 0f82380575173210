/*
 * graft.h - the whole public API of graft, a hybrid mesh generator and
 * automatic local remesher for CFD (Ito et al., AIAA J., MEGG3D method).
 *
 * C99, libc and libm only.  Every function returns GR_OK (0) or a negative
 * GR_E... status; the context keeps a message naming the file, line or
 * element that was wrong (gr_ctx_message).  The library never prints, never
 * exits, never aborts.  No variadic functions, no structs by value: all of it
 * can be bound from Fortran with bind(C).
 *
 * Data conventions
 *   - indices are int32_t and 0-based; writers convert to each format's base;
 *   - coordinates are doubles, xyz[3*i+k];
 *   - options structs: a zeroed struct means "all defaults".
 */
#ifndef GRAFT_H
#define GRAFT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GR_VERSION "0.1.0"

/* ===================================================================== */
/* core: status codes, context                                            */
/* ===================================================================== */

enum {
    GR_OK = 0,
    GR_ENOMEM = -1,       /* allocation failed or size overflow */
    GR_EINVAL = -2,       /* bad argument or option value */
    GR_EIO = -3,          /* cannot open, read, write or rename a file */
    GR_EFORMAT = -4,      /* file content malformed or truncated */
    GR_ERANGE = -5,       /* index or count out of range */
    GR_EGEOM = -6,        /* geometry unusable (NaN, degenerate, open ...) */
    GR_EMESH = -7,        /* mesh invalid (negative volume, non-conforming) */
    GR_EUNSUPPORTED = -8, /* format or feature not supported */
    GR_EFAIL = -9         /* an algorithm could not complete */
};

/* The name of a status code ("GR_EFORMAT: malformed file"). Never NULL. */
const char *gr_strerror(int code);

typedef struct gr_ctx gr_ctx;

/* Log levels passed to the log callback. */
enum { GR_LOG_ERROR = 0, GR_LOG_WARN = 1, GR_LOG_INFO = 2, GR_LOG_DEBUG = 3 };

/* Log callback: one finished line of text, no trailing newline. */
typedef void (*gr_log_fn)(void *user, int level, const char *msg);
/* Progress callback: stage name and fraction done in [0,1]. */
typedef void (*gr_progress_fn)(void *user, const char *stage, double fraction);
/* Allocator: realloc semantics; size 0 frees and returns NULL. */
typedef void *(*gr_realloc_fn)(void *user, void *ptr, size_t size);

/* Create a context with the libc allocator.  out: the new context. */
int gr_ctx_create(gr_ctx **out);
/* Create a context with a user allocator (fn must not be NULL). */
int gr_ctx_create_with(gr_ctx **out, gr_realloc_fn fn, void *user);
void gr_ctx_destroy(gr_ctx *ctx);
/* The message of the last error ("" if none).  Valid until the next call. */
const char *gr_ctx_message(const gr_ctx *ctx);
void gr_ctx_set_log(gr_ctx *ctx, gr_log_fn fn, void *user);
void gr_ctx_set_progress(gr_ctx *ctx, gr_progress_fn fn, void *user);

/* Memory that the library hands to the caller (mesh arrays) is allocated
 * with the context's allocator; release it with these. */
void *gr_alloc(gr_ctx *ctx, size_t n, size_t size); /* n*size, overflow checked */
void gr_free(gr_ctx *ctx, void *p);

/* Wall-clock seconds since an arbitrary origin (monotonic). */
double gr_time_now(void);

/* ===================================================================== */
/* mesh model                                                             */
/* ===================================================================== */

/*
 * Element node order is UGRID (AFLR3).  Local numbering, 0-based:
 *
 *  tetrahedron (4)            det(x1-x0, x2-x0, x3-x0) > 0, i.e. node 3 lies on
 *        3                    the side of face 0-1-2 that its right-hand
 *       /|\                   normal points to.  (gr_orient3d(x0,x1,x2,x3) < 0:
 *      / | \                  Shewchuk's sign is the opposite one.)
 *     /  |  \
 *    0---|---2
 *     \  |  /
 *      \ | /
 *        1
 *
 *  pyramid (5): the apex is node 2; the base quad is 0-1-4-3 (UGRID's odd
 *  order).  The right-hand normal of the base taken as 3-4-1-0 points to the
 *  apex; equivalently, in VTK order (base 0,1,2,3 then apex) = ugrid
 *  (1,0,3,4,2).
 *
 *        3-------------4
 *        |\           /|
 *        | \         / |
 *        |  \       /  |
 *        |   \     /   |
 *        |     (2)     |        (2) above the base
 *        |   /     \   |
 *        |  /       \  |
 *        | /         \ |
 *        0-------------1
 *
 *  prism (6): triangles 0-1-2 and 3-4-5, edges 0-3, 1-4, 2-5; the
 *  right-hand normal of 0-1-2 points towards 3-4-5 (same as Gmsh; VTK's
 *  wedge is the mirror image and writers reorder).
 *
 *          5
 *         /|\
 *        3---4
 *        | 2 |
 *        |/ \|
 *        0---1
 *
 *  hexahedron (8): bottom 0-1-2-3, top 4-5-6-7 above it, edges i-(i+4); the
 *  right-hand normal of 0-1-2-3 points towards the top (as VTK and Gmsh).
 *
 *        7-------6
 *       /|      /|
 *      4-------5 |
 *      | 3-----|-2
 *      |/      |/
 *      0-------1
 *
 *  Boundary triangles and quads: the right-hand normal points INTO the
 *  volume (far field inwards, bodies outwards), as in AFLR3 files.
 */

/* Boundary types: the paper's six. */
enum {
    GR_BC_NONE = 0,           /* not given */
    GR_BC_WALL = 1,           /* no-slip wall: prism layers grow from it */
    GR_BC_ADJACENT = 2,       /* symmetry or slip: layers slide on it */
    GR_BC_FIXED_ADJACENT = 3, /* interface: faces and node columns fixed */
    GR_BC_FIXED = 4,          /* far field: faces fixed */
    GR_BC_INNER_TET = 5,      /* inner surface among tetrahedra */
    GR_BC_INNER_LAYER = 6     /* inner surface among layers */
};

#define GR_NAME_MAX 64

typedef struct gr_zone {
    int32_t tag;             /* the integer tag boundary faces carry */
    int32_t type;            /* GR_BC_* */
    char name[GR_NAME_MAX];  /* NUL-terminated */
} gr_zone;

/* A mesh: counts plus flat arrays, owned by the context's allocator.
 * A surface (STL) is a mesh with triangles only. */
typedef struct gr_mesh {
    int32_t nnode;
    double *xyz;        /* 3*nnode */
    int32_t ntri;
    int32_t *tri;       /* 3*ntri boundary triangles */
    int32_t *tri_zone;  /* ntri zone tags */
    int32_t nquad;
    int32_t *quad;      /* 4*nquad boundary quads */
    int32_t *quad_zone; /* nquad zone tags */
    int32_t ntet;
    int32_t *tet;       /* 4*ntet */
    int32_t npyr;
    int32_t *pyr;       /* 5*npyr */
    int32_t npri;
    int32_t *pri;       /* 6*npri */
    int32_t nhex;
    int32_t *hex;       /* 8*nhex */
    int32_t nzone;
    gr_zone *zone;      /* nzone entries, tags unique */
} gr_mesh;

/* Element kinds, in the order a global element id runs through them:
 * id = tets, then pyramids, then prisms, then hexahedra. */
enum { GR_TET = 0, GR_PYR = 1, GR_PRI = 2, GR_HEX = 3 };

void gr_mesh_init(gr_mesh *m);                 /* all zero */
void gr_mesh_free(gr_ctx *ctx, gr_mesh *m);    /* frees arrays, re-inits */
/* Deep copy of src into dst (dst is overwritten, not freed first). */
int gr_mesh_copy(gr_ctx *ctx, gr_mesh *dst, const gr_mesh *src);
/* Zone by tag, or NULL. */
const gr_zone *gr_mesh_zone(const gr_mesh *m, int32_t tag);
/* Boundary type name ("wall", "adjacent", ...) and its inverse (-1 if unknown). */
const char *gr_bc_name(int type);
int gr_bc_parse(const char *name);

/* ===================================================================== */
/* mesh files (io)                                                        */
/* ===================================================================== */

enum {
    GR_FMT_AUTO = 0,      /* from the file extension */
    GR_FMT_STL,           /* .stl: ASCII or binary, detected on read */
    GR_FMT_UGRID,         /* .ugrid ASCII */
    GR_FMT_UGRID_LB8,     /* .lb8.ugrid little-endian, int32 + double */
    GR_FMT_UGRID_B8,      /* .b8.ugrid big-endian, int32 + double */
    GR_FMT_UGRID_LB8L,    /* .lb8l.ugrid little-endian, int64 + double */
    GR_FMT_UGRID_B8L,     /* .b8l.ugrid big-endian, int64 + double */
    GR_FMT_SU2,           /* .su2 ASCII */
    GR_FMT_MSH,           /* .msh Gmsh 2.2 or 4.1, ASCII or binary */
    GR_FMT_VTK,           /* .vtk legacy */
    GR_FMT_VTU            /* .vtu XML */
};

/* Format from a path's extension; GR_FMT_AUTO if none matches. */
int gr_format_from_path(const char *path);

/* A named point or cell field written by VTK/VTU writers. */
typedef struct gr_field {
    const char *name;
    int32_t ncomp;        /* components per entry */
    const double *data;   /* ncomp * (nnode or ncell) */
} gr_field;

typedef struct gr_write_opts {
    int format;           /* GR_FMT_*, 0 = from extension */
    int msh_version;      /* 22 or 41 (default 41) */
    int binary;           /* MSH 4.1 / VTK / STL: 1 = binary (default ASCII).
                             STL: 1 = binary (float32, one solid), -1 = ASCII
                             (one named solid per zone); 0 = ASCII when the
                             faces carry more than one zone tag, else binary */
    int32_t npoint_field;
    const gr_field *point_field;
    int32_t ncell_field;  /* cell fields over volume elements in id order */
    const gr_field *cell_field;
} gr_write_opts;

/* Read a mesh file; the format comes from the extension (STL detects ASCII
 * or binary).  UGRID reads the FUN3D .mapbc beside it when present.
 * out: an initialised mesh that receives the content. */
int gr_mesh_read(gr_ctx *ctx, const char *path, gr_mesh *out);
/* Parse from memory.  name is used in messages only. */
int gr_mesh_read_mem(gr_ctx *ctx, int format, const void *buf, size_t len,
                     const char *name, gr_mesh *out);
/* Write a mesh atomically (temporary file, then rename).  opts may be NULL. */
int gr_mesh_write(gr_ctx *ctx, const char *path, const gr_mesh *m,
                  const gr_write_opts *opts);
/* Can gr_mesh_write write path?  Its extension (or opts->format) names an
 * output format and its temporary file can be created (it is, then
 * removed: nothing is left).  For a long computation to find a bad -o
 * before it starts.  opts may be NULL. */
int gr_mesh_write_check(gr_ctx *ctx, const char *path, const gr_write_opts *opts);

/* ===================================================================== */
/* geometry kernel (geom)                                                 */
/* ===================================================================== */

/* Exact-sign predicates (Shewchuk's conventions, adaptive expansion
 * arithmetic after a fast filter).  The sign is exact; the magnitude
 * approximates the determinant.  Exact for all finite coordinates whose
 * nonzero magnitudes are within a factor 2^330 of each other (insphere;
 * wider for the others, see src/geom/predicates.c).  Thread safe, no init.
 *   orient2d  > 0 when a, b, c are counterclockwise;
 *   orient3d  > 0 when d lies below the plane of a, b, c, "below" being the
 *             side from which a, b, c appear clockwise;
 *   incircle  > 0 when d is inside the circle through a, b, c (ccw);
 *   insphere  > 0 when e is inside the sphere through a, b, c, d
 *             (orient3d(a,b,c,d) > 0). */
double gr_orient2d(const double a[2], const double b[2], const double c[2]);
double gr_orient3d(const double a[3], const double b[3], const double c[3],
                   const double d[3]);
double gr_incircle(const double a[2], const double b[2], const double c[2],
                   const double d[2]);
double gr_insphere(const double a[3], const double b[3], const double c[3],
                   const double d[3], const double e[3]);

/* 1 if the closed triangles t1 = (x0,y0,z0,x1,...) and t2 share a point.
 * Exact (orient3d signs, Devillers-Guigue interval test; coplanar pairs by
 * orient2d on a projection).  A zero-area triangle counts as its hull
 * segment or point. */
int gr_tri_tri_overlap(const double t1[9], const double t2[9]);

/* ---- triangle-triangle intersection, constructed ---- */

enum { GR_ISECT_NONE = 0, GR_ISECT_POINT = 1, GR_ISECT_SEGMENT = 2, GR_ISECT_POLYGON = 3 };

/* Where an intersection point comes from: feature `feature` of triangle
 * `tri` (0 = t1, 1 = t2).  feature 0..2 is edge k (vertex k to vertex
 * (k+1)%3) crossing the other triangle; 3..5 is vertex feature-3 lying on
 * the other triangle (xyz is then that vertex, bit for bit).  When several
 * features give the same point, vertices win over edges and t1 over t2:
 * a shared vertex is (0, 3+k); t1's edge i crossing t2's edge j is (0, i);
 * an edge of t2 crossing t1's interior is (1, j).  A zero-area triangle is
 * its hull segment: its points are labeled with the hull's end vertices
 * or the hull edge. */
typedef struct gr_isect_point {
    double xyz[3];
    int32_t tri;
    int32_t feature;
} gr_isect_point;

typedef struct gr_tri_isect {
    int32_t kind;            /* GR_ISECT_* */
    int32_t npt;             /* 0, 1, 2 or 3..6 (coplanar polygon, convex, in
                                the rotation sense of t1; the order is found
                                in floating point, the vertex set exactly) */
    gr_isect_point pt[6];
} gr_tri_isect;

/* Intersection of two closed triangles; returns out->kind. Decisions are
 * exact; constructed points are floating point. */
int gr_tri_tri_intersect(const double t1[9], const double t2[9], gr_tri_isect *out);

/* ---- segment-triangle classification, exact ---- */

enum {
    GR_SEG_MISS = 0,      /* no common point */
    GR_SEG_INTERIOR = 1,  /* meets the triangle's interior at one point */
    GR_SEG_EDGE = 2,      /* meets the relative interior of an edge */
    GR_SEG_VERTEX = 3,    /* passes through a vertex */
    GR_SEG_COPLANAR = 4   /* lies in the triangle's plane and meets it */
};

typedef struct gr_seg_hit {
    int32_t kind;     /* GR_SEG_* */
    int32_t feature;  /* EDGE: edge k (k to k+1); VERTEX: vertex k; else -1 */
    int32_t seg_end;  /* -1 proper crossing; 0 endpoint p, 1 endpoint q lies on it */
    double xyz[3];    /* the meeting point; COPLANAR: one common point;
                         MISS: zero */
} gr_seg_hit;

/* Classify closed segment p-q against the closed triangle tri; returns
 * hit->kind.  Exact.  COPLANAR: seg_end is 0 if p lies on the triangle,
 * else 1 if q does, else -1.  A point segment (p == q) reports seg_end 0.
 * A zero-area triangle is its hull segment: a single common point is
 * VERTEX (any of its three vertices) or EDGE (the hull edge), more than
 * one point is COPLANAR. */
int gr_seg_tri(const double p[3], const double q[3], const double tri[9], gr_seg_hit *hit);

/* Closest point on the closed triangle tri to p (into out); returns the
 * distance. Degenerate (zero-area) triangles are handled as segments or
 * points. */
double gr_closest_point_tri(const double p[3], const double tri[9], double out[3]);

/* ---- octree over triangles or points ---- */

typedef struct gr_octree gr_octree;
/* Visitor for range queries: return nonzero to stop the query. */
typedef int (*gr_octree_visit_fn)(void *user, int32_t item);

/* Build over ntri triangles (tri: 3*ntri node ids into xyz).  The tree keeps
 * pointers to xyz and tri: they must outlive it and stay unchanged.  Every id
 * must index xyz (negative ids give GR_ERANGE; the node count is not known
 * here, so larger ids cannot be checked); a NaN or infinite coordinate gives
 * GR_EGEOM.  Zero-area and repeated triangles are allowed.  Memory: about
 * 250 bytes per triangle in all (250 MB for 1 M triangles: 164 for the
 * per-triangle boxes, bounds and coordinate copy in leaf order of the
 * nearest queries, 0.3 nodes per triangle at 280 bytes with the children's
 * boxes and free boxes), and about 61 more once gr_octree_prepare_winding has
 * run. */
int gr_octree_build_tris(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                         gr_octree **out);
/* Build the far-field expansion of the fast winding number (gr_winding_number)
 * on a triangle tree, once (a second call does nothing): about 0.25 s per
 * M triangles, so the build leaves it to the callers that need it.  Call it
 * before the tree is shared between threads: it writes to t (the queries
 * only read).  gr_winding_numbers calls it.  GR_EINVAL for a NULL or points
 * tree, GR_ENOMEM. */
int gr_octree_prepare_winding(gr_ctx *ctx, gr_octree *t);
/* Build over n points xyz[3*n] (kept by pointer); duplicates are allowed. */
int gr_octree_build_points(gr_ctx *ctx, const double *xyz, int32_t n, gr_octree **out);
void gr_octree_free(gr_ctx *ctx, gr_octree *t);
/* All queries are read-only and safe from several threads at once. */
/* Nearest triangle to p: its index (-1 if the tree is empty or over points),
 * closest point and distance (both may be NULL; dist = HUGE_VAL if none).
 * The distance equals the minimum of gr_closest_point_tri over all
 * triangles. */
int32_t gr_octree_nearest_tri(const gr_octree *t, const double p[3], double closest[3],
                              double *dist);
/* gr_octree_nearest_tri for each of n points p[3 n]: id[n], closest[3 n]
 * and dist[n] (each may be NULL), the same answers as one query at a time.
 * The batch is put in Morton order first (neighbouring queries share the
 * caches, and each starts from its predecessor's answer, below the root
 * where that answer allows: about 3 x faster than random order on dense
 * queries) and split over nthread threads
 * (0: every core; 1: the calling thread only).  GR_EINVAL for a points
 * tree or NULL points, GR_ENOMEM. */
int gr_octree_nearest_tris(gr_ctx *ctx, const gr_octree *t, int32_t n, const double *p,
                           int nthread, int32_t *id, double *closest, double *dist);
/* Visit every triangle whose closed bounding box overlaps the box [lo, hi]
 * (a superset of the triangles that meet the box), each once; on a tree over
 * points, every point in the closed box.  Returns 0 when all were visited,
 * 1 when the visitor stopped the query, GR_EINVAL for NULL arguments. */
int gr_octree_box_tris(const gr_octree *t, const double lo[3], const double hi[3],
                       gr_octree_visit_fn fn, void *user);
/* Visit every triangle the closed segment p-q meets (exact, gr_seg_tri),
 * each once.  Returns as gr_octree_box_tris; GR_EINVAL on a points tree. */
int gr_octree_segment_tris(const gr_octree *t, const double p[3], const double q[3],
                           gr_octree_visit_fn fn, void *user);
/* k nearest points to p, nearest first: idx[k], dist[k]; returns the
 * number found (< k when the tree has fewer points; 0 on a triangle tree).
 * Equal distances are ordered by index. */
int32_t gr_octree_knn_points(const gr_octree *t, const double p[3], int32_t k, int32_t *idx,
                             double *dist);

/* ---- inside / outside ---- */

/* Exact ray parity against a closed surface in t: 1 inside, 0 outside,
 * -1 on the surface (p on a closed triangle, exact).  A ray that meets an
 * edge or vertex or lies in a triangle's plane (decided exactly) is shot
 * again in the next direction of a fixed sequence; after 64 such rays the
 * winding number decides.  GR_EINVAL for a NULL or points tree or a
 * non-finite p. */
int gr_point_inside(const gr_octree *t, const double p[3]);
/* Generalised winding number (sum of signed solid angles / 4 pi) of the
 * surface in t around p; 1 inside, 0 outside a closed outward surface
 * (right-hand normals pointing out, as STL), 1/2 on a face; robust for open
 * or slightly broken surfaces.  Octree-accelerated once
 * gr_octree_prepare_winding has run: a node farther than 2 radii contributes
 * by its expansion to second moments (Barill et al. 2018); the error is
 * typically 2e-3, at worst about 1e-2.  Before that, the exact sum over
 * every triangle (time linear in the triangle count).  NaN for a NULL or
 * points tree. */
double gr_winding_number(const gr_octree *t, const double p[3]);
/* gr_winding_number for each of n points p[3 n] into w[n], in Morton order
 * over nthread threads as gr_octree_nearest_tris.  Calls
 * gr_octree_prepare_winding first (so do not run it on an unprepared tree
 * that other threads are querying); the answers are gr_winding_number's on
 * the prepared tree. */
int gr_winding_numbers(gr_ctx *ctx, gr_octree *t, int32_t n, const double *p, int nthread,
                       double *w);
/* Distance to the surface, negative inside (inside decided by winding
 * number >= 1/2, fast after gr_octree_prepare_winding).  NaN for a NULL or
 * points tree. */
double gr_signed_distance(const gr_octree *t, const double p[3]);

/* ---- element measures (src/geom/measure.c) ---- */

/* nodes: gr_kind node ids of one element (UGRID order) into xyz.
 * Volume: positive for a valid element (pyramids, prisms and hexahedra
 * through a fixed decomposition into tetrahedra). */
double gr_elem_volume(int kind, const double *xyz, const int32_t *nodes);
/* 1 if every corner tetrahedron of the element is positively oriented
 * (exact sign, gr_orient3d), else 0. */
int gr_elem_positive(int kind, const double *xyz, const int32_t *nodes);
/* Mean-ratio quality in [0,1], 1 for the regular tetrahedron; for other
 * kinds the smallest over the corner tetrahedra. */
double gr_elem_quality(int kind, const double *xyz, const int32_t *nodes);
/* Smallest and largest dihedral angle between faces, in degrees. */
void gr_elem_dihedral(int kind, const double *xyz, const int32_t *nodes, double *dmin,
                      double *dmax);
/* Aspect ratio: longest edge over smallest height-like length (1-ish for
 * good elements; the definition is in measure.c). */
double gr_elem_aspect(int kind, const double *xyz, const int32_t *nodes);

/* Exact self-intersection test of the boundary triangles of m: pairs that
 * meet other than at shared nodes or edges (count; the first pair, 0-based,
 * -1 if none). */
int gr_surface_intersections(gr_ctx *ctx, const gr_mesh *m, int64_t *count, int32_t *first_a,
                             int32_t *first_b);
/* Merge the nodes of a triangle surface that lie within tol (a length in
 * model units) of each other, dropping facets that collapse; nmerged:
 * nodes removed.  For STL files whose parts should touch but don't, or
 * trailing edges thinner than anything the mesh should resolve. */
int gr_mesh_merge_nodes(gr_ctx *ctx, gr_mesh *m, double tol, int32_t *nmerged);

/* ===================================================================== */
/* mesh check (mesh)                                                      */
/* ===================================================================== */

/* What gr_mesh_check looks for (src/mesh/check.c).  Fatal issues make the
 * mesh invalid, the others are warnings (gr_check_report.fatal). */
enum {
    GR_ISSUE_INVERTED = 0,     /* a corner tetrahedron not positive (exact) */
    GR_ISSUE_FACE_SAME_ORIENT, /* two elements run through a shared face the same way */
    GR_ISSUE_FACE_MISMATCH,    /* quads with the same four nodes but other edges */
    GR_ISSUE_FACE_MULTI,       /* a face of three or more elements */
    GR_ISSUE_OPEN_FACE,        /* element face on no other element, no boundary face
                                  (fatal unless opts.allow_open) */
    GR_ISSUE_BFACE_FLIPPED,    /* boundary face whose normal points out of its element */
    GR_ISSUE_BFACE_ORPHAN,     /* boundary face that is no element's face */
    GR_ISSUE_BFACE_DUP,        /* a boundary face given twice */
    GR_ISSUE_BFACE_INTERIOR,   /* boundary face between two elements in a zone not
                                  typed inner (warning) */
    GR_ISSUE_DUP_NODE,         /* coordinates bitwise equal to an earlier node's */
    GR_ISSUE_ORPHAN_NODE,      /* node of no element and no face */
    GR_ISSUE_ZONE_UNTYPED,     /* zone used by faces, type GR_BC_NONE or no entry (warning) */
    GR_ISSUE_SURF_OPEN_EDGE,   /* surface: edge of one face only (fatal unless
                                  opts.allow_open) */
    GR_ISSUE_SURF_MULTI_EDGE,  /* surface: edge of three or more faces */
    GR_ISSUE_SURF_ORIENT,      /* surface: two faces run along an edge the same way */
    GR_ISSUE_SURF_DEGENERATE,  /* surface: zero-area triangle (exact) or repeated node */
    GR_ISSUE_SURF_CROSSING,    /* surface: two triangles of one connected part meet other
                                  than at shared nodes and edges (exact; a pair each) */
    GR_ISSUE_SURF_OVERLAP,     /* surface: triangles of two parts (not joined through
                                  shared nodes) cross: interpenetrating solids, which
                                  graft mesh joins by a union (warning) */
    GR_ISSUE_COUNT
};

/* Short name of an issue ("inverted", "open_face", ...: JSON keys). */
const char *gr_check_issue_name(int issue);

/* What a listed item is. */
enum { GR_ITEM_ELEM = 0, GR_ITEM_TRI = 1, GR_ITEM_QUAD = 2, GR_ITEM_NODE = 3, GR_ITEM_ZONE = 4 };

#define GR_REPORT_LIST_MAX 10

typedef struct gr_check_item {
    int32_t issue;   /* GR_ISSUE_* */
    int32_t what;    /* GR_ITEM_* */
    int32_t kind;    /* GR_TET..GR_HEX for an element, else -1 */
    int64_t id;      /* 1-based global element id (tets, pyramids, prisms,
                        hexes), boundary triangle or quad number, node
                        number; a zone's tag */
    double xyz[3];   /* centroid (element, face), coordinates (node), 0 (zone) */
} gr_check_item;

/* Quality figures over a set of elements (or of faces for a surface). */
typedef struct gr_quality_stats {
    int64_t n;
    double vol_min, vol_max, vol_sum;   /* surface: areas */
    double quality_min, quality_mean;   /* mean ratio (gr_elem_quality) */
    double dihedral_min, dihedral_max;  /* degrees; surface: face corner angles */
    double aspect_max, aspect_mean;     /* gr_elem_aspect */
    double skew_max, skew_mean;         /* equiangle skewness, 0 best, 1 worst */
    int64_t nlow;  /* volume: elements with a dihedral angle below 5 degrees;
                      surface: triangles with a corner angle below 20 degrees */
    int64_t nout;  /* volume: elements with a dihedral angle outside [10, 160]
                      degrees; surface: triangles of quality below 0.7 */
} gr_quality_stats;

/* One of the worst-shaped elements (or surface faces): the smallest
 * min(angle_min, 180 - angle_max) first. */
typedef struct gr_check_worst {
    int32_t what;      /* GR_ITEM_ELEM, GR_ITEM_TRI or GR_ITEM_QUAD */
    int32_t kind;      /* GR_TET..GR_HEX for an element, else -1 */
    int64_t id;        /* 1-based, numbered as gr_check_item.id */
    double xyz[3];     /* centroid */
    double angle_min;  /* degrees: dihedral angles; surface: corner angles */
    double angle_max;
} gr_check_worst;

typedef struct gr_check_opts {
    int32_t allow_open;  /* 1: open faces and open surface edges are warnings
                            (partial boundary, half models) */
    int32_t no_quality;  /* 1: validity only */
    int32_t nthread;     /* threads: 0 default (2), 1 serial; at most 2 are used */
} gr_check_opts;

typedef struct gr_check_report {
    int32_t valid;        /* 1 when no fatal issue was found */
    int32_t surface;      /* 1: no volume elements, checked as a surface */
    int64_t nnode, ntri, nquad, ntet, npyr, npri, nhex;
    int64_t nface_interior;  /* element faces shared by two elements */
    int64_t nface_boundary;  /* element faces matched by a boundary face */
    int64_t nedge;           /* surface: distinct edges */
    int64_t issue[GR_ISSUE_COUNT];  /* how many of each */
    int32_t fatal[GR_ISSUE_COUNT];  /* 1 when that issue makes the mesh invalid */
    int32_t nlisted;                /* the first offenders, fatal first, by issue then id */
    gr_check_item listed[GR_REPORT_LIST_MAX];
    gr_quality_stats all;     /* volume elements, or surface faces */
    gr_quality_stats kind[4]; /* per kind GR_TET..GR_HEX */
    int32_t nworst;           /* the worst-shaped elements (or faces), worst first */
    gr_check_worst worst[GR_REPORT_LIST_MAX];
    /* prism stacks on wall faces (walked prism to prism across triangles) */
    int32_t wall_guessed;     /* 1: no zone is typed wall, every boundary
                                 triangle on a prism was taken as wall */
    int64_t nstack;
    int32_t layers_min, layers_max;
    double first_height_min, first_height_max, first_height_mean;
    double growth_min, growth_max, growth_mean;
    double seconds;           /* wall time of the check */
} gr_check_report;

/* Check validity (exact orientation, conformity, closed and consistently
 * oriented boundary, duplicate and orphan nodes, zone types) and measure
 * quality.  Returns GR_OK when the check ran, whatever it found (read
 * rep->valid); a negative code when the mesh arrays are unusable (index out
 * of range, GR_ERANGE) or memory ran out.  opts may be NULL. */
int gr_mesh_check(gr_ctx *ctx, const gr_mesh *m, const gr_check_opts *opts,
                  gr_check_report *rep);

/* ===================================================================== */
/* surface tools (surf): stretching, shapes                               */
/* ===================================================================== */

/* Vinokur's stretching (J. Comput. Phys. 50, 1983): n node positions
 * 0 = x[0] < x[1] < ... < x[n-1] = length whose first interval is s0 and,
 * when s1 > 0, whose last interval is s1 (both to 1e-6 relative; the
 * formula's end slopes are iterated until the intervals match).  s1 <= 0:
 * one-sided (the far end is free); s0 <= 0 with s1 > 0: one-sided from the
 * far end.  Uniform requests (s = length/(n-1)) give i*length/(n-1).
 * n = 2 needs s0 = length; n = 3 with both ends needs s0 + s1 = length;
 * otherwise s0 + s1 < length.  The last interval cannot be resolved
 * better than the double rounding of length (ulp(length)/s1 relative).
 * Errors: GR_EINVAL (impossible request), GR_EFAIL (not met to 1e-6).
 * x: out, n doubles. */
int gr_vinokur(gr_ctx *ctx, double length, int32_t n, double s0, double s1, double *x);

/* Parametric test geometries (src/surf/shape*.c): closed, consistently
 * oriented (right-hand normals outwards), non-self-intersecting triangle
 * surfaces with named zones (type GR_BC_WALL).  Axes: x downstream, y to
 * the right (span), z up.  Kinds and their defaults (lengths in model
 * units, angles in degrees; a zero field means the default):
 *   box     length x width x height 1 x 1 x 1 centred at the origin; zones
 *           xmin xmax ymin ymax zmin zmax; n: segments on the longest side (8)
 *   plate   length 1 (x) x width 1 (y) x thickness 0.02, top face in z = 0,
 *           centred in x, y; zones plate_top plate_bottom plate_side; n (16)
 *   sphere  radius 0.5 at the origin, UV rings with single-point poles;
 *           zone sphere; n: segments around the equator (24)
 *   naca    NACA 4-digit wing (naca 12 = 0012), chord 1 at the root, span 4
 *           (tip to tip), taper 1, sweep 0 (leading edge), dihedral 0;
 *           root leading edge at the origin, closed trailing edge; zones
 *           wing tip; n: chordwise segments per side (24).  half = 1: only
 *           y >= 0, open at the root, the open border exactly in y = 0
 *   nacelle flow-through pod (closed, genus 1): wall section a symmetric
 *           NACA 00tt profile of chord `length` 2, thickness 0.12, revolved
 *           about the x axis at mean radius 0.5; lip at x = 0; zone nacelle;
 *           n: segments around (24)
 *   pylon   symmetric wing standing on z = 0 up to z = height 0.8, chord 1,
 *           thickness 0.1, sweep 0, taper 1; zone pylon; n as naca
 *   wbn     wing-body-pylon-nacelle model, fuselage length 10 (length scales
 *           all): half model by default (open border in y = 0; half = 2:
 *           full, mirrored); zones body wing tip pylon nacelle; the
 *           components are separate closed (or half) solids that
 *           interpenetrate, a watertight union is the Boolean's job
 *   chine   thin tapered plate in the x-z plane (thickness in y): root
 *           chord 1 at z = 0, height 0.3, taper 0.4, sweep 60, thickness
 *           0.01, continued below z = 0 by depth 0.05; zone chine; n: chordwise
 *           segments (16)
 *   vg      vortex generator vane: like chine with chord 1, height 0.4,
 *           taper 1, sweep 0, thickness 0.02, depth 0.05, yawed by angle 16
 *           about the z axis through its root leading edge; zone vg
 *   pitot   tube along x (length 1, radius 0.05, rounded nose at x = 0, axis
 *           at z = height 0.3) on a vertical cylindrical stem (radius 0.6
 *           radius) from z = -depth 0.05 into the tube; zones pitot stem
 * plate = 1 (vg, chine, pitot): also a plate (zone plate, top in z = 0)
 * under the device, which passes through its top face.  Then every
 * coordinate becomes scale * p + at (half models need at[1] = 0). */
typedef struct gr_shape_opts {
    int32_t n;          /* resolution, see the kinds (0: default) */
    double size;        /* > 0: target edge length instead of n */
    double scale;       /* 0: 1 */
    double at[3];       /* translation after scaling */
    int32_t half;       /* 0: kind default, 1: half model, 2: full */
    int32_t plate;      /* 1: add a plate under vg, chine, pitot */
    double length, width, height, radius, thickness;
    double depth;       /* below z = 0 (0: default; < 0: none, on z = 0) */
    int32_t naca;       /* 4 digits, e.g. 2412 (0: 0012) */
    double chord, span, taper, sweep, dihedral;
    double angle;       /* vg yaw, degrees (0: 16) */
    /* An angle whose default is not 0 (chine sweep, vg angle) is made 0 by
     * a tiny value such as 1e-300, which changes no coordinate. */
} gr_shape_opts;

/* Make the shape named kind ("box", "plate", "sphere", "naca", "nacelle",
 * "pylon", "wbn", "chine", "vg", "pitot"); opts may be NULL (defaults).
 * out: an initialised mesh that receives triangles, zones and nodes. */
int gr_shape_make(gr_ctx *ctx, const char *kind, const gr_shape_opts *opts, gr_mesh *out);
/* The kind names in order, i = 0, 1, ...; NULL past the last. */
const char *gr_shape_kind(int i);


/* ===================================================================== */
/* surface mesher (surf)                                                  */
/* ===================================================================== */

/* A box where the size is at most h. */
typedef struct gr_size_box {
    double lo[3], hi[3];
    double h;
} gr_size_box;

/* One line of the ridge table (the paper's input D): the ridge between
 * zones zone_a and zone_b (zone 0: the surrounding baseline wall; a = b:
 * a feature ridge inside one zone or its open border) gets `nodes` nodes.
 * axis 'x', 'y' or 'z' with order k >= 1 picks the k-th such ridge counted
 * along that axis (by the ridge's midpoint); axis 0: every such ridge. */
typedef struct gr_ridge_rule {
    int32_t zone_a, zone_b;
    int32_t axis;    /* 0, 'x', 'y' or 'z' */
    int32_t order;   /* 1-based, with axis */
    int32_t nodes;   /* >= 2 */
} gr_ridge_rule;

typedef struct gr_surf_opts {
    double size;          /* target edge length h (0: model diagonal / 40) */
    double feature_angle; /* degrees: sharper folds are ridges (0: 40) */
    double curvature;     /* points per radian of curvature (0: off) */
    double gradation;     /* max size ratio between neighbours (0: 1.2) */
    double min_size;      /* lower bound of the size field (0: size / 100) */
    int32_t nbox;
    const gr_size_box *box;
    int32_t nrule;        /* ridge table; ridges not in it follow the size */
    const gr_ridge_rule *rule;
    const gr_mesh *original; /* the paper's input C: final nodes projected
                                onto it (NULL: none) */
    int32_t iterations;   /* improvement sweeps (0: 6 with the front, 12
                             with the remesher) */
    int32_t method;       /* GR_SURF_* triangulation method (0: the front) */
} gr_surf_opts;

/* gr_surf_opts.method: a direct advancing front from the ridges (front,
 * Ito and Nakahashi, the default; a patch it cannot close, or a polished
 * mesh that still crosses itself, hands the surface to the remesher) or
 * local operations on the background (remesh). */
enum { GR_SURF_DEFAULT = 0, GR_SURF_REMESH = 1, GR_SURF_FRONT = 2 };

typedef struct gr_surf_report {
    int32_t nnode, ntri;
    int32_t ncurve, ncorner, npatch;       /* background ridges, patches */
    int32_t nopen_edges;                   /* background open edges */
    int32_t nleft_ridge_nodes;             /* background ridge nodes that
                                              could not be removed (0 = all
                                              ridges exactly redistributed) */
    double min_angle, max_angle;           /* degrees */
    double q_min, q_mean, q07_fraction;    /* normalised quality, 1 = equilateral */
    double area;                           /* of the output */
    double seconds;
} gr_surf_report;

/* Triangulate the background surface bg (triangles with zones, e.g. an
 * STL) with ridges kept: out receives triangles with the same zones.
 * Closed input gives closed output.  Non-manifold edges, inconsistent
 * orientation and zero-area facets are errors naming the location.
 * rep may be NULL. */
int gr_surf_mesh(gr_ctx *ctx, const gr_mesh *bg, const gr_surf_opts *opts, gr_mesh *out,
                 gr_surf_report *rep);
/* Read a ridge table file (lines "zoneA zoneB [x1|y2|z3] nodes", '#'
 * comments).  *rules is allocated with the context allocator (gr_free). */
int gr_ridge_table_read(gr_ctx *ctx, const char *path, gr_ridge_rule **rules, int32_t *n);
int gr_ridge_table_parse(gr_ctx *ctx, const char *buf, size_t len, const char *name,
                         gr_ridge_rule **rules, int32_t *n);
/* Normalised triangle quality 4 sqrt(3) area / sum of squared edges. */
double gr_tri_quality(const double a[3], const double b[3], const double c[3]);

/* Surface Boolean union of the solids of surf (src/surf/boolean.c): its
 * connected components (triangles sharing nodes), each closed or open
 * only on the plane coordinate[sym_axis] = sym_value (sym_axis -1: none;
 * a half model).  The parts of each component's surface inside another
 * component are removed and triangles are split along the intersection
 * curves (exact predicates decide, new points are floating point); zones
 * are kept.  out: a watertight, consistently oriented surface, closed or
 * bordered by the symmetry plane, whose nodes on the intersection curves
 * are shared, checked free of self-intersections.  Slivers remain at the
 * curves: remesh with gr_surf_mesh.  nisect (may be NULL): triangle pairs
 * that cross.  Coplanar overlaps, touching contacts (a node on another
 * solid's node, an edge in another solid's face) and three solids meeting
 * inside one triangle are GR_EGEOM; a result that fails its check is
 * GR_EFAIL.  Both with a message. */
int gr_surf_union(gr_ctx *ctx, const gr_mesh *surf, int32_t sym_axis, double sym_value,
                  gr_mesh *out, int64_t *nisect);


/* ===================================================================== */
/* volume mesher (vol)                                                    */
/* ===================================================================== */

/* The baseline parameters (the paper's input file E).  Lengths are in
 * model units; 0 means "not given" unless a default is stated. */
typedef struct gr_vol_params {
    double first_height;  /* first prism layer height (required for layers) */
    double growth_ratio;  /* layer height ratio (default 1.2) */
    int32_t layers;       /* layer count (0: from total_height, else 10) */
    double total_height;  /* sum of layer heights (with layers = 0) */
    double convex_angle;  /* degrees: convex ridges sharper than this get
                             multiple marching directions (default 75:
                             trailing edges and thin lips; 0: off; see
                             README) */
    double surface_size;  /* target surface edge length (0: diagonal / 40) */
    double gradation;     /* size growth per unit size (default 1.2) */
    double farfield;      /* far-field box: this many model sizes around
                             the model (default 10) unless has_box */
    int32_t has_box;      /* 1: box[] gives the far-field box */
    double box[6];        /* xmin ymin zmin xmax ymax zmax */
    int32_t sym_axis;     /* -1: no symmetry plane; 0, 1, 2: x, y, z */
    double sym_value;     /* the plane is coordinate[sym_axis] = sym_value */
    double alpha;         /* remeshing domain factor for graft insert (2) */
    double feature_angle; /* degrees, for the surface (default 40) */
    double merge_tol;     /* > 0: first merge wall nodes closer than this
                             (model units; gr_mesh_merge_nodes), for
                             trailing-edge strips thinner than the mesh
                             should see; 0: off (the default) */
    int32_t surface_method; /* GR_SURF_* for the wall surface (0: default) */
} gr_vol_params;

/* Defaults (the values above). */
void gr_vol_params_default(gr_vol_params *p);
/* Set one key ("first_height", ...) from its text value; where names the
 * origin for messages ("E.txt:12" or "--layers").  Unknown keys and bad
 * values are GR_EINVAL with a message naming where. */
int gr_vol_params_set(gr_ctx *ctx, gr_vol_params *p, const char *key, const char *value,
                      const char *where);
/* Parse a "key = value" text ('#' comments) into p (keys not in the text
 * keep their value); name is the file name for messages. */
int gr_vol_params_parse(gr_ctx *ctx, const char *buf, size_t len, const char *name,
                        gr_vol_params *p);
int gr_vol_params_read(gr_ctx *ctx, const char *path, gr_vol_params *p);
/* The parameters as "key = value" lines, parseable back; returns the
 * length written (as snprintf: may exceed cap, then truncated). */
int gr_vol_params_format(const gr_vol_params *p, char *buf, size_t cap);
/* Values consistent with each other (first height below the surface
 * size, ratios >= 1, ...): GR_EINVAL with a message otherwise. */
int gr_vol_params_check(gr_ctx *ctx, const gr_vol_params *p);

/* Prism layers on the wall (near field).
 * wall: a surface mesh (triangles with zones; normals point into the
 * volume, i.e. out of the bodies).  It is closed, or open with its whole
 * border on the symmetry plane (sym_axis >= 0).
 * The layers grow along marching vectors; convex ridges sharper than
 * convex_angle get one direction per side with a fan of cells between;
 * total heights shrink smoothly where layers would collide (the first
 * height is kept, the growth is lowered), so every wall face keeps a full
 * stack of `layers` prisms. */
typedef struct gr_layer_opts {
    double first_height, growth_ratio;
    int32_t layers;
    double total_height;   /* used when layers = 0 */
    double convex_angle;   /* degrees (0: 100, so 90-degree box edges get
                              fans too); a fan step is at most 90 degrees */
    int32_t sym_axis;      /* -1: none */
    double sym_value;
    int32_t smooth_iterations; /* marching vector smoothing (0: 20) */
} gr_layer_opts;
/* Errors: GR_EINVAL (options, zone tags already used by the wall),
 * GR_EGEOM (open border off the symmetry plane, non-manifold or
 * inconsistently oriented edges, a wall that crosses itself, degenerate
 * triangles), GR_EFAIL (cells still invalid after the height repairs). */

typedef struct gr_layer_report {
    int32_t nwall_faces;     /* wall triangles */
    int32_t nlayers;         /* prisms per stack */
    int32_t nreduced;        /* wall faces without a full prism stack: the
                                stack height reduced, or at a ridge end (its
                                layers are pyramids and tetrahedra) */
    int32_t nmulti_nodes;    /* wall nodes with several marching directions */
    int32_t nmulti_dirs;     /* marching directions at those nodes, in all */
    int32_t nsym_quads;      /* quads on the symmetry plane */
    double first_height_ok;  /* fraction of wall faces whose first layer is
                                within 1% of first_height */
    double min_jac_ratio;    /* min over prisms of the smallest corner
                                Jacobian / the mean of the prism's six (1 for
                                a right prism; the fan prisms wrapped round a
                                ridge are about 0.34) */
    double seconds;
    int32_t nfixed_columns;  /* prescribed columns used (gr_layers_make_fixed) */
    int32_t niface_faces;    /* interface faces in the output (iface_zone) */
    int32_t nridge_end_faces; /* of nreduced: the faces at ridge ends */
} gr_layer_report;

/* out receives: nodes (the wall nodes first, same ids, then layer nodes),
 * prisms (bottom triangle 0-1-2 on the wall or the layer below), pyramids
 * and tetrahedra of the fans, boundary triangles = the wall (zones kept)
 * plus the top of the layers (zone tag top_zone, type GR_BC_INNER_LAYER,
 * normals pointing away from the wall), quads (and triangles) on the
 * symmetry plane (zone tag sym_zone, GR_BC_ADJACENT).  Zones are copied
 * from wall and the two added.  rep may be NULL. */
int gr_layers_make(gr_ctx *ctx, const gr_mesh *wall, const gr_layer_opts *opts,
                   int32_t top_zone, int32_t sym_zone, gr_mesh *out, gr_layer_report *rep);

/* Layers next to retained ones (graft insert): the wall may also be open
 * where it meets a fixed adjacent zone, the interface.  Every node of such
 * a border carries a prescribed column, the wall node and the layer nodes
 * of the retained prism stack above it, and the new stacks use exactly
 * those nodes: their side faces along the border are the retained stacks'
 * side quads, node for node.
 *
 *   retained stack | new stack          column i: points start[i] ..
 *        A3 ------ B3 ------ C3         start[i+1] - 1 of xyz, the wall
 *        |         |         |          node first (A0 = node[i], its
 *        A1 ------ B1 ------ C1         coordinates bit-identical to the
 *        |         |         |          wall's), then layer 1, 2, ...
 *        A0 ------ B0 ------ C0         (here B is the border node)
 *
 * Each column has layers + 1 points (the layer count of opts, which must
 * match); its nodes get the given coordinates bit for bit.  Border nodes
 * get no multiple marching directions (no sharp ridge reaches them).  The
 * marching directions, first heights and stack heights of the free
 * columns blend into the prescribed ones over a few rings of nodes.  An
 * open border edge needs both ends prescribed (or both on the symmetry
 * plane).  A split column (split[i] = 1) is one whose retained side faces
 * are split in two triangles in every layer, along the diagonal from its
 * own node at layer k to the neighbour column's at layer k + 1 (as
 * gr_layers_make splits round a ridge end): the new faces at it are split
 * the same way (each layer a pyramid and a tetrahedron), and no wall face
 * may have two split columns.  The side faces along the border come out
 * as quads (triangles where split) of zone iface_zone (type
 * GR_BC_FIXED_ADJACENT, name "interface"), normals into the new layers:
 * the caller can check them against the retained faces.  Limits: one
 * column per border node, so the interface must not cross a sharp ridge
 * of the retained layers (several columns at one node).
 * With ncol = 0 (or cols NULL) this is gr_layers_make. */
typedef struct gr_layer_columns {
    int32_t ncol;          /* in: prescribed columns */
    const int32_t *node;   /* in: ncol wall node ids, each on the open border */
    const int32_t *start;  /* in: ncol + 1 offsets into the points */
    const double *xyz;     /* in: 3 * start[ncol] coordinates */
    int32_t iface_zone;    /* in: zone tag of the interface faces */
    const uint8_t *split;  /* in (may be NULL): ncol flags, 1 = split column,
                              2 = closed column (a closed ridge end of graft
                              mesh: every point is the wall node, the new
                              faces at it close onto it too, each layer a
                              pyramid with its apex at the node, the
                              interface triangles (node, X^k, X^k+1) along
                              its border edges) */
    int32_t *out_node;     /* out (may be NULL): start[ncol] ids, the output
                              node of each point (the caller maps them back
                              to the retained ids) */
} gr_layer_columns;
/* Errors as gr_layers_make, and GR_EINVAL for columns that do not fit: a
 * node off the open border or given twice, a column with another layer
 * count, a column whose first point is not its wall node, coinciding or
 * non-finite points (a closed column's points must all coincide with its
 * wall node), a zone tag already used, a face with two split
 * columns; GR_EFAIL when cells at a prescribed column fold (the height
 * repairs lower only the free columns).  In rep, prescribed columns never
 * count as reduced, and blended ones only when more than 1% lower than
 * requested. */
int gr_layers_make_fixed(gr_ctx *ctx, const gr_mesh *wall, const gr_layer_opts *opts,
                         const gr_layer_columns *cols, int32_t top_zone, int32_t sym_zone,
                         gr_mesh *out, gr_layer_report *rep);

/* The prescribed columns from a layered mesh m (the retained cells): for
 * each of the n nodes node[i] of m (wall nodes), the ids of the stack above
 * it, layers + 1 of them from node[i] up, into ids[i * (layers + 1) ...];
 * up the prisms' vertical edges (bottom corner j to top corner j + 3, as
 * gr_layers_make writes them), and where the faces round the node are
 * split as at a ridge end (a pyramid with the node as apex, a tetrahedron
 * on its top edge) through that tetrahedron: split[i] = 1; where the
 * stacks close onto the node (graft mesh's closed ridge ends: pyramids with
 * the node as apex, nothing above it) the ids are all node[i] and
 * split[i] = 2.  The points of gr_layer_columns are then m's coordinates
 * of ids.  GR_EINVAL when a column is shorter or taller than layers, or
 * when a node has several columns (multiple marching directions),
 * GR_ERANGE for a node out of range. */
int gr_layers_find_columns(gr_ctx *ctx, const gr_mesh *m, int32_t n, const int32_t *node,
                           int32_t layers, int32_t *ids, uint8_t *split);

/* A size field: the wanted edge length at p. */
typedef double (*gr_size_fn)(void *user, const double p[3]);

/* Advancing-front tetrahedra inside a closed triangulated boundary.
 * Boundary triangles have right-hand normals pointing into the volume to
 * fill (the same convention as mesh boundary faces); they are never
 * changed.  Sizes: size(user, p) when given, else the boundary edge
 * lengths grown with `gradation` away from the boundary, at most
 * max_size.  A front stuck at repair round 2 where size asks for more
 * than twice the boundary's sizes grown with gradation restarts once
 * with size capped by them.  After the improvement sweeps, tetrahedra
 * still outside [10, 160] degrees have an interior edge split at a new
 * node when that raises their worst angle. */
typedef struct gr_tet_opts {
    gr_size_fn size;
    void *size_user;
    double gradation;     /* 0: 1.2 */
    double max_size;      /* 0: no limit */
    int32_t improve;      /* improvement sweeps after the front (0: 3, -1: none) */
} gr_tet_opts;

typedef struct gr_tet_report {
    int32_t ntet, nnew_nodes;
    int32_t nretries;        /* stuck fronts repaired by removing elements */
    int32_t nflips, nsmoothed;
    double min_dihedral, max_dihedral;  /* degrees */
    double frac_10_160;      /* fraction of tets with all dihedrals in [10,160] */
    double seconds_front, seconds_improve;
} gr_tet_report;

/* xyz: nnode nodes (all boundary nodes among them); tri: ntri boundary
 * triangles.  out receives the nnode input nodes unchanged first, then
 * the new ones, and the tetrahedra (no boundary faces, no zones).
 * GR_EGEOM when the boundary is not closed or crosses itself, GR_EFAIL
 * when the front could not be closed (with a message saying where). */
int gr_tet_fill(gr_ctx *ctx, const double *xyz, int32_t nnode, const int32_t *tri,
                int32_t ntri, const gr_tet_opts *opts, gr_mesh *out, gr_tet_report *rep);

/* Improve tetrahedra in place: 2-3 and 3-2 flips, edge removal and
 * smoothing of interior nodes, toward larger minimum dihedral angles.
 * Faces on the boundary of the tetrahedra (in one tetrahedron only) and
 * their nodes never change; nodes with id < nfixed never move either.
 * The tetrahedron count may change (*tet is reallocated).  rep may be
 * NULL (its nflips, nsmoothed, min/max_dihedral, frac_10_160 are set). */
int gr_tet_improve(gr_ctx *ctx, double *xyz, int32_t nnode, int32_t nfixed, int32_t **tet,
                   int32_t *ntet, int32_t sweeps, gr_tet_report *rep);

/* The far-field boundary: a box lo..hi triangulated with edge length
 * about h, normals pointing into the box.  With sym_axis >= 0 the box face
 * at coordinate sym_value (which must be lo or hi on that axis) is left
 * open and is meshed by the caller, unless holes are given: then that face
 * is triangulated around the hole loops (closed polylines of existing
 * nodes, in xyz, all on the plane; nloop loops, loop k being
 * loop_node[loop_start[k] .. loop_start[k+1]-1]), its size grading from
 * the loop spacing to h with `gradation`.  New nodes are appended to
 * *xyz (reallocated, *nnode updated); triangles go to out_tri/out_zone
 * (allocated), tagged box_zone, or sym_zone on the symmetry face. */
typedef struct gr_farfield_opts {
    double lo[3], hi[3];
    double h;
    double gradation;        /* 0: 1.2 */
    int32_t sym_axis;        /* -1: none */
    double sym_value;
    int32_t nloop;
    const int32_t *loop_start; /* nloop + 1 */
    const int32_t *loop_node;
    int32_t box_zone, sym_zone;
} gr_farfield_opts;

int gr_farfield_make(gr_ctx *ctx, double **xyz, int32_t *nnode, const gr_farfield_opts *opts,
                     int32_t **out_tri, int32_t **out_zone, int32_t *ntri);

/* The whole baseline pipeline: surface, layers, far field, tetrahedra,
 * improvement.  geom: the wall STL (zones become wall zones); separate
 * solids that interpenetrate are united first (gr_surf_union); a wall
 * that still crosses itself is GR_EGEOM.  Zones of geom named
 * "farfield..." (any case) or typed GR_BC_FIXED are the outer boundary
 * instead of the automatic box: closed, around the wall, not touching it;
 * their faces are kept exactly (no symmetry plane then).  out: the hybrid
 * mesh with zones (walls, "symmetry" adjacent, "farfield" or the given
 * far-field zones fixed). */
typedef struct gr_mesh_report {
    gr_vol_params params;  /* the values used, defaults filled in */
    int64_t nunion_pairs;  /* triangle pairs of different solids that crossed
                              (the solids were united first) */
    gr_surf_report surf;
    gr_layer_report layers;
    gr_tet_report tets;
    double seconds_surf, seconds_layers, seconds_farfield, seconds_tets, seconds_total;
} gr_mesh_report;

int gr_mesh_make(gr_ctx *ctx, const gr_mesh *geom, const gr_vol_params *p, gr_mesh *out,
                 gr_mesh_report *rep);

#ifdef __cplusplus
}
#endif
#endif /* GRAFT_H */
