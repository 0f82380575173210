/* fgn_check.h - test helpers shared by test_su2.c and test_msh.c (static,
 * header only): signed corner volumes and inward face normals computed
 * from graft.h's pictures (independently of src/io/foreign.c), a random
 * hybrid mesh generator, mesh comparison, a counting/failing allocator. */
#ifndef GR_TEST_FGN_CHECK_H
#define GR_TEST_FGN_CHECK_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"
#include "harness.h"

static double chk_det(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

static int chk_nv(int kind)
{
    static const int n[4] = {4, 5, 6, 8};
    return n[kind];
}

/* Smallest signed volume of the corner tetrahedra (corner, its two
 * neighbours in the right-hand order seen from inside, the third). */
static double chk_corner_min(int kind, const double *xyz, const int32_t *e)
{
    static const int tet[1][4] = {{0, 1, 2, 3}};
    static const int pyr[4][4] = {{0, 3, 1, 2}, {3, 4, 0, 2}, {4, 1, 3, 2}, {1, 0, 4, 2}};
    static const int pri[6][4] = {{0, 1, 2, 3}, {1, 2, 0, 4}, {2, 0, 1, 5},
                                  {3, 5, 4, 0}, {4, 3, 5, 1}, {5, 4, 3, 2}};
    static const int hex[8][4] = {{0, 1, 3, 4}, {1, 2, 0, 5}, {2, 3, 1, 6}, {3, 0, 2, 7},
                                  {4, 7, 5, 0}, {5, 4, 6, 1}, {6, 5, 7, 2}, {7, 6, 4, 3}};
    const int(*t)[4] = kind == GR_TET ? tet : kind == GR_PYR ? pyr : kind == GR_PRI ? pri : hex;
    int n = kind == GR_TET ? 1 : kind == GR_PYR ? 4 : kind == GR_PRI ? 6 : 8, c;
    double mn = 1e300;
    for (c = 0; c < n; c++) {
        double d = chk_det(xyz + 3 * e[t[c][0]], xyz + 3 * e[t[c][1]], xyz + 3 * e[t[c][2]],
                           xyz + 3 * e[t[c][3]]);
        if (d < mn)
            mn = d;
    }
    return mn;
}

/* Faces of each kind with the right-hand normal pointing inwards; -1 pads. */
static const int chk_faces_tet[4][4] = {{0, 1, 2, -1}, {0, 2, 3, -1}, {0, 3, 1, -1},
                                        {1, 3, 2, -1}};
static const int chk_faces_pyr[5][4] = {{1, 0, 3, 4}, {1, 2, 0, -1}, {0, 2, 3, -1},
                                        {3, 2, 4, -1}, {4, 2, 1, -1}};
static const int chk_faces_pri[5][4] = {{0, 1, 2, -1}, {3, 5, 4, -1}, {0, 3, 4, 1},
                                        {1, 4, 5, 2}, {2, 5, 3, 0}};
static const int chk_faces_hex[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                                        {1, 5, 6, 2}, {2, 6, 7, 3}, {3, 7, 4, 0}};
static int chk_nfaces(int kind)
{
    static const int n[4] = {4, 5, 5, 6};
    return n[kind];
}
static const int *chk_face(int kind, int f)
{
    switch (kind) {
    case GR_TET: return chk_faces_tet[f];
    case GR_PYR: return chk_faces_pyr[f];
    case GR_PRI: return chk_faces_pri[f];
    default: return chk_faces_hex[f];
    }
}

/* Newell normal of a polygon. */
static void chk_normal(const double *xyz, const int32_t *f, int nv, double n[3])
{
    int i;
    n[0] = n[1] = n[2] = 0;
    for (i = 0; i < nv; i++) {
        const double *a = xyz + 3 * f[i], *b = xyz + 3 * f[(i + 1) % nv];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
}

/* > 0 when face f points towards the centroid of element e. */
static double chk_face_dot(const double *xyz, const int32_t *f, int nv, const int32_t *e, int ne)
{
    double n[3], fc[3] = {0, 0, 0}, ec[3] = {0, 0, 0};
    int i, k;
    chk_normal(xyz, f, nv, n);
    for (i = 0; i < nv; i++)
        for (k = 0; k < 3; k++)
            fc[k] += xyz[3 * f[i] + k] / nv;
    for (i = 0; i < ne; i++)
        for (k = 0; k < 3; k++)
            ec[k] += xyz[3 * e[i] + k] / ne;
    return n[0] * (ec[0] - fc[0]) + n[1] * (ec[1] - fc[1]) + n[2] * (ec[2] - fc[2]);
}

/* Every element positive, every face with exactly one element containing
 * it points into that element.  Returns counts of failures. */
typedef struct chk_report {
    long nonpos, outward, faces_one, faces_other;
} chk_report;

static void chk_mesh(const gr_mesh *m, chk_report *r)
{
    int32_t *cnt = (int32_t *)calloc((size_t)m->nnode + 1, sizeof *cnt);
    int32_t *start, *list;
    int64_t nel = (int64_t)m->ntet + m->npyr + m->npri + m->nhex, id;
    int kind, s;
    memset(r, 0, sizeof *r);
    /* node -> element ids (global id = kind * 2^31 would be too big: use
     * (kind, index) packed in two arrays) */
    start = (int32_t *)calloc((size_t)m->nnode + 2, sizeof *start);
    list = (int32_t *)malloc(sizeof *list * 2 * (size_t)(nel * 8 + 1));
    for (kind = 0; kind < 4; kind++) {
        int32_t n = kind == 0 ? m->ntet : kind == 1 ? m->npyr : kind == 2 ? m->npri : m->nhex, i;
        const int32_t *c = kind == 0 ? m->tet : kind == 1 ? m->pyr : kind == 2 ? m->pri : m->hex;
        for (i = 0; i < n; i++) {
            int k;
            if (!(chk_corner_min(kind, m->xyz, c + (size_t)i * chk_nv(kind)) > 0))
                r->nonpos++;
            for (k = 0; k < chk_nv(kind); k++)
                start[c[(size_t)i * chk_nv(kind) + k] + 1]++;
        }
    }
    for (id = 0; id < m->nnode; id++)
        start[id + 1] += start[id];
    for (kind = 0; kind < 4; kind++) {
        int32_t n = kind == 0 ? m->ntet : kind == 1 ? m->npyr : kind == 2 ? m->npri : m->nhex, i;
        const int32_t *c = kind == 0 ? m->tet : kind == 1 ? m->pyr : kind == 2 ? m->pri : m->hex;
        for (i = 0; i < n; i++) {
            int k;
            for (k = 0; k < chk_nv(kind); k++) {
                int32_t v = c[(size_t)i * chk_nv(kind) + k];
                int32_t at = start[v] + cnt[v]++;
                list[2 * at] = kind;
                list[2 * at + 1] = i;
            }
        }
    }
    for (s = 0; s < 2; s++) {
        int32_t nf = s == 0 ? m->ntri : m->nquad, i;
        int nv = s == 0 ? 3 : 4;
        const int32_t *F = s == 0 ? m->tri : m->quad;
        for (i = 0; i < nf; i++) {
            const int32_t *f = F + (size_t)i * nv, *hit = NULL;
            int nhit = 0, hitn = 0;
            int32_t j;
            for (j = start[f[0]]; j < start[f[0] + 1]; j++) {
                int kd = list[2 * j], k, q, ok = 1, ne = chk_nv(kd);
                const int32_t *c = kd == 0 ? m->tet : kd == 1 ? m->pyr : kd == 2 ? m->pri : m->hex;
                const int32_t *e = c + (size_t)list[2 * j + 1] * ne;
                for (k = 0; k < nv && ok; k++) {
                    for (q = 0; q < ne; q++)
                        if (e[q] == f[k])
                            break;
                    ok = q < ne;
                }
                if (ok) {
                    nhit++;
                    hit = e;
                    hitn = ne;
                }
            }
            if (nhit == 1) {
                r->faces_one++;
                if (!(chk_face_dot(m->xyz, f, nv, hit, hitn) > 0))
                    r->outward++;
            } else {
                r->faces_other++;
            }
        }
    }
    free(cnt);
    free(start);
    free(list);
}

/* ---- random numbers ---- */
static uint64_t chk_rng = 88172645463325252ULL;
static uint32_t chk_rand(void)
{
    chk_rng ^= chk_rng << 13;
    chk_rng ^= chk_rng >> 7;
    chk_rng ^= chk_rng << 17;
    return (uint32_t)(chk_rng >> 11);
}
static double chk_unif(void)
{
    return (chk_rand() & 0xffffff) / 16777216.0;
}

/* ---- a random hybrid mesh ---- */

typedef struct chk_build {
    gr_mesh m;
    int32_t cap[4], capn, capf[2];
    int32_t *lat; /* 3 lattice indices per node (-1 for cell centres) */
} chk_build;

static void chk_push_node(chk_build *b, const double x[3], int i, int j, int k)
{
    gr_mesh *m = &b->m;
    if (m->nnode == b->capn) {
        b->capn = b->capn * 2 + 16;
        m->xyz = (double *)realloc(m->xyz, sizeof(double) * 3 * (size_t)b->capn);
        b->lat = (int32_t *)realloc(b->lat, sizeof(int32_t) * 3 * (size_t)b->capn);
    }
    memcpy(m->xyz + 3 * (size_t)m->nnode, x, 3 * sizeof(double));
    b->lat[3 * m->nnode] = i;
    b->lat[3 * m->nnode + 1] = j;
    b->lat[3 * m->nnode + 2] = k;
    m->nnode++;
}

static void chk_push_elem(chk_build *b, int kind, const int32_t *e)
{
    gr_mesh *m = &b->m;
    int32_t *n = kind == 0 ? &m->ntet : kind == 1 ? &m->npyr : kind == 2 ? &m->npri : &m->nhex;
    int32_t **c = kind == 0 ? &m->tet : kind == 1 ? &m->pyr : kind == 2 ? &m->pri : &m->hex;
    if (*n == b->cap[kind]) {
        b->cap[kind] = b->cap[kind] * 2 + 16;
        *c = (int32_t *)realloc(*c, sizeof(int32_t) * (size_t)chk_nv(kind) * (size_t)b->cap[kind]);
    }
    memcpy(*c + (size_t)*n * chk_nv(kind), e, sizeof(int32_t) * (size_t)chk_nv(kind));
    (*n)++;
}

static void chk_push_face(chk_build *b, const int32_t *f, int nv, int32_t zone)
{
    gr_mesh *m = &b->m;
    int s = nv == 3 ? 0 : 1;
    int32_t *n = s == 0 ? &m->ntri : &m->nquad;
    int32_t **c = s == 0 ? &m->tri : &m->quad, **z = s == 0 ? &m->tri_zone : &m->quad_zone;
    if (*n == b->capf[s]) {
        b->capf[s] = b->capf[s] * 2 + 16;
        *c = (int32_t *)realloc(*c, sizeof(int32_t) * (size_t)nv * (size_t)b->capf[s]);
        *z = (int32_t *)realloc(*z, sizeof(int32_t) * (size_t)b->capf[s]);
    }
    memcpy(*c + (size_t)*n * nv, f, sizeof(int32_t) * (size_t)nv);
    (*z)[*n] = zone;
    (*n)++;
}

/* Sort faces by zone, stable (writers group by zone). */
static void chk_sort_faces(gr_mesh *m)
{
    int s;
    for (s = 0; s < 2; s++) {
        int32_t n = s == 0 ? m->ntri : m->nquad, i, j;
        int nv = s == 0 ? 3 : 4;
        int32_t *c = s == 0 ? m->tri : m->quad, *z = s == 0 ? m->tri_zone : m->quad_zone;
        for (i = 1; i < n; i++) { /* insertion sort: small test meshes */
            int32_t zz = z[i], f[4];
            memcpy(f, c + (size_t)i * nv, sizeof(int32_t) * (size_t)nv);
            for (j = i; j > 0 && z[j - 1] > zz; j--) {
                z[j] = z[j - 1];
                memcpy(c + (size_t)j * nv, c + (size_t)(j - 1) * nv, sizeof(int32_t) * (size_t)nv);
            }
            z[j] = zz;
            memcpy(c + (size_t)j * nv, f, sizeof(int32_t) * (size_t)nv);
        }
    }
}

static const char *const chk_zone_names[6] = {"xmin wall", "farfield_xmax", "symmetry-y0",
                                              "ymax", "zmin_inlet", "Outlet top"};

/* n^3 jittered cubes, each a hex, 2 prisms, 6 pyramids (cell centre) or 6
 * tets; boundary faces on the six sides, zones 1..6 (zone_base + side)
 * named as above.  Memory from malloc: free with chk_free. */
static void chk_hybrid(chk_build *b, int n, int zone_base)
{
    int i, j, k, s;
    int32_t *id = (int32_t *)malloc(sizeof(int32_t) * (size_t)(n + 1) * (n + 1) * (n + 1));
    int64_t e0;
    memset(b, 0, sizeof *b);
    for (k = 0; k <= n; k++)
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                double x[3];
                x[0] = i + (i > 0 && i < n ? 0.2 * (chk_unif() - 0.5) : 0);
                x[1] = j + (j > 0 && j < n ? 0.2 * (chk_unif() - 0.5) : 0);
                x[2] = 0.5 * k + (k > 0 && k < n ? 0.1 * (chk_unif() - 0.5) : 0);
                id[(k * (n + 1) + j) * (n + 1) + i] = b->m.nnode;
                chk_push_node(b, x, i, j, k);
            }
    for (k = 0; k < n; k++)
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t c[8], e[8];
                int t = (int)(chk_rand() % 4), q;
                for (q = 0; q < 8; q++) {
                    int di = (q == 1 || q == 2 || q == 5 || q == 6), dj = (q == 2 || q == 3 || q == 6 || q == 7),
                        dk = q >= 4;
                    c[q] = id[((k + dk) * (n + 1) + j + dj) * (n + 1) + i + di];
                }
                if (t == 0) {
                    chk_push_elem(b, GR_HEX, c);
                } else if (t == 1) {
                    int32_t p1[6] = {c[0], c[1], c[2], c[4], c[5], c[6]};
                    int32_t p2[6] = {c[0], c[2], c[3], c[4], c[6], c[7]};
                    chk_push_elem(b, GR_PRI, p1);
                    chk_push_elem(b, GR_PRI, p2);
                } else if (t == 2) {
                    double x[3] = {0, 0, 0};
                    int32_t ctr;
                    for (q = 0; q < 8; q++)
                        for (s = 0; s < 3; s++)
                            x[s] += b->m.xyz[3 * c[q] + s] / 8;
                    ctr = b->m.nnode;
                    chk_push_node(b, x, -1, -1, -1);
                    for (q = 0; q < 6; q++) {
                        const int *f = chk_faces_hex[q]; /* inward quad (f0,f1,f2,f3) */
                        /* UGRID: the cycle 3-4-1-0 is the inward quad */
                        e[3] = c[f[0]], e[4] = c[f[1]], e[1] = c[f[2]], e[0] = c[f[3]], e[2] = ctr;
                        chk_push_elem(b, GR_PYR, e);
                    }
                } else {
                    static const int path[6][2] = {{1, 2}, {1, 5}, {3, 2}, {3, 7}, {4, 5}, {4, 7}};
                    for (q = 0; q < 6; q++) {
                        e[0] = c[0], e[1] = c[path[q][0]], e[2] = c[path[q][1]], e[3] = c[6];
                        if (chk_det(b->m.xyz + 3 * e[0], b->m.xyz + 3 * e[1], b->m.xyz + 3 * e[2],
                                    b->m.xyz + 3 * e[3]) < 0) {
                            int32_t tt = e[1];
                            e[1] = e[2];
                            e[2] = tt;
                        }
                        chk_push_elem(b, GR_TET, e);
                    }
                }
            }
    /* boundary faces: element faces whose nodes all lie on one side */
    for (e0 = 0; e0 < 4; e0++) {
        int kind = (int)e0;
        int32_t ne = kind == 0 ? b->m.ntet : kind == 1 ? b->m.npyr : kind == 2 ? b->m.npri : b->m.nhex, x;
        for (x = 0; x < ne; x++) {
            const int32_t *c = (kind == 0 ? b->m.tet : kind == 1 ? b->m.pyr : kind == 2 ? b->m.pri
                                                                                    : b->m.hex) +
                               (size_t)x * chk_nv(kind);
            int f;
            for (f = 0; f < chk_nfaces(kind); f++) {
                const int *fl = chk_face(kind, f);
                int nv = fl[3] < 0 ? 3 : 4, side;
                int32_t g[4];
                for (s = 0; s < nv; s++)
                    g[s] = c[fl[s]];
                for (side = 0; side < 6; side++) {
                    int axis = side / 2, val = side % 2 ? n : 0, ok = 1;
                    for (s = 0; s < nv; s++)
                        ok &= b->lat[3 * g[s] + axis] == val && b->lat[3 * g[s]] >= 0;
                    if (ok) {
                        chk_push_face(b, g, nv, zone_base + side);
                        break;
                    }
                }
            }
        }
    }
    chk_sort_faces(&b->m);
    b->m.nzone = 6;
    b->m.zone = (gr_zone *)calloc(6, sizeof(gr_zone));
    for (s = 0; s < 6; s++) {
        b->m.zone[s].tag = zone_base + s;
        b->m.zone[s].type = GR_BC_WALL;
        strcpy(b->m.zone[s].name, chk_zone_names[s]);
    }
    free(id);
}

static void chk_free(chk_build *b)
{
    gr_mesh *m = &b->m;
    free(m->xyz), free(m->tri), free(m->tri_zone), free(m->quad), free(m->quad_zone);
    free(m->tet), free(m->pyr), free(m->pri), free(m->hex), free(m->zone);
    free(b->lat);
    memset(b, 0, sizeof *b);
}

/* 1 if the arrays of a and b are identical (faces, elements, nodes bit for bit). */
static int chk_same_arrays(const gr_mesh *a, const gr_mesh *b)
{
#define CHK_SAME(n, p, w)                                                                   \
    if (a->n != b->n || (a->n && memcmp(a->p, b->p, (size_t)a->n * (w) * sizeof *a->p))) \
        return 0;
    CHK_SAME(nnode, xyz, 3)
    CHK_SAME(ntri, tri, 3)
    CHK_SAME(ntri, tri_zone, 1)
    CHK_SAME(nquad, quad, 4)
    CHK_SAME(nquad, quad_zone, 1)
    CHK_SAME(ntet, tet, 4)
    CHK_SAME(npyr, pyr, 5)
    CHK_SAME(npri, pri, 6)
    CHK_SAME(nhex, hex, 8)
#undef CHK_SAME
    return 1;
}

/* ---- log capture: warnings mean the reader had to repair something ---- */
static long chk_nwarn;
static void chk_log(void *user, int level, const char *msg)
{
    (void)user;
    (void)msg;
    if (level <= GR_LOG_WARN)
        chk_nwarn++;
}

/* ---- counting allocator that can fail the k-th call ---- */
static long chk_live, chk_calls, chk_fail_at;
static size_t chk_biggest;
static void *chk_realloc(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        if (ptr)
            chk_live--;
        free(ptr);
        return NULL;
    }
    if (++chk_calls == chk_fail_at)
        return NULL;
    if (size > chk_biggest)
        chk_biggest = size;
    if (!ptr) {
        void *p = malloc(size);
        if (p)
            chk_live++;
        return p;
    }
    return realloc(ptr, size);
}

/* Read a whole file with malloc (for tests); NULL if absent. */
static char *chk_slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    long n;
    char *b;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = (char *)malloc((size_t)n + 1);
    if (fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        fclose(f);
        return NULL;
    }
    b[n] = 0;
    fclose(f);
    *len = (size_t)n;
    return b;
}

/* One element of each kind with the coordinates of graft.h's pictures,
 * its faces as boundary faces of zone tag (type wall, name). */
static void chk_reference(chk_build *b, int kind, int32_t tag, const char *name)
{
    static const double tet[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    /* base 0-1-4-3 in z = 0; the cycle 3-4-1-0 turns clockwise seen from
     * +z, so its right-hand normal (and the apex) is at -z */
    static const double pyr[5][3] = {{0, 0, 0}, {1, 0, 0}, {0.5, 0.5, -1}, {0, 1, 0}, {1, 1, 0}};
    static const double pri[6][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},
                                     {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
    static const double hex[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                     {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const double(*x)[3] = kind == GR_TET ? tet : kind == GR_PYR ? pyr : kind == GR_PRI ? pri : hex;
    int32_t e[8];
    int i, f;
    memset(b, 0, sizeof *b);
    for (i = 0; i < chk_nv(kind); i++) {
        chk_push_node(b, x[i], 0, 0, 0);
        e[i] = i;
    }
    chk_push_elem(b, kind, e);
    for (f = 0; f < chk_nfaces(kind); f++) {
        const int *fl = chk_face(kind, f);
        int32_t g[4];
        int nv = fl[3] < 0 ? 3 : 4, k;
        for (k = 0; k < nv; k++)
            g[k] = fl[k];
        chk_push_face(b, g, nv, tag);
    }
    b->m.nzone = 1;
    b->m.zone = (gr_zone *)calloc(1, sizeof(gr_zone));
    b->m.zone[0].tag = tag;
    b->m.zone[0].type = GR_BC_WALL;
    strcpy(b->m.zone[0].name, name);
}

#endif
