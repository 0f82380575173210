/* test_conventions.c - the sign conventions survive every file format.
 *
 * A tiny mesh holds one positive element of each kind (tetrahedron, pyramid,
 * prism, hexahedron; apart from each other, jittered so that coordinates
 * have long decimal expansions) and all their faces as boundary triangles
 * and quads whose right-hand normals point into the element.  It is written
 * and read back through every format with gr_mesh_write / gr_mesh_read:
 *   - conventions: counts equal, every element positive (all corner
 *     tetrahedra, with this file's own signed volume, not the library's),
 *     every face still pointing into its element;
 *   - round trip: node coordinates bit for bit (binary formats, and ASCII
 *     ones written in shortest round-trip text), element arrays identical,
 *     the same faces with the same orientation, zone tags a bijection.
 * STL carries only the boundary triangles (float32): those come back with
 * the same orientation and float-rounded coordinates. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "graft.h"

/* ---- the mesh ---- */

static const int cv_face_tab[4][6][5] = { /* node count, then UGRID-local nodes */
    {{3, 0, 1, 2}, {3, 0, 1, 3}, {3, 1, 2, 3}, {3, 0, 2, 3}},
    {{4, 0, 1, 4, 3}, {3, 0, 1, 2}, {3, 1, 4, 2}, {3, 4, 3, 2}, {3, 3, 0, 2}},
    {{3, 0, 1, 2}, {3, 3, 4, 5}, {4, 0, 1, 4, 3}, {4, 1, 2, 5, 4}, {4, 2, 0, 3, 5}},
    {{4, 0, 1, 2, 3}, {4, 4, 5, 6, 7}, {4, 0, 1, 5, 4}, {4, 1, 2, 6, 5}, {4, 2, 3, 7, 6},
     {4, 3, 0, 4, 7}},
};
static const int cv_nface[4] = {4, 5, 5, 6};
static const int cv_nv[4] = {4, 5, 6, 8};
/* positive elements in UGRID order (graft.h pictures) */
static const double cv_ref[4][8][3] = {
    {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
    {{1, 0, 0}, {0, 0, 0}, {0.5, 0.5, 1}, {1, 1, 0}, {0, 1, 0}},
    {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}},
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
};
/* Corner tetrahedra (corner, its three neighbours in right-hand order),
 * UGRID numbering: each must have det(b-a, c-a, d-a) > 0. */
static const int cv_corner[4][8][4] = {
    {{0, 1, 2, 3}},
    {{1, 0, 4, 2}, {0, 3, 1, 2}, {3, 4, 0, 2}, {4, 1, 3, 2}},
    {{0, 1, 2, 3}, {1, 2, 0, 4}, {2, 0, 1, 5}, {3, 5, 4, 0}, {4, 3, 5, 1}, {5, 4, 3, 2}},
    {{0, 1, 3, 4}, {1, 2, 0, 5}, {2, 3, 1, 6}, {3, 0, 2, 7},
     {4, 7, 5, 0}, {5, 4, 6, 1}, {6, 5, 7, 2}, {7, 6, 4, 3}},
};
static const int cv_ncorner[4] = {1, 4, 6, 8};

static double cv_det(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    int i;
    for (i = 0; i < 3; i++) {
        u[i] = b[i] - a[i];
        v[i] = c[i] - a[i];
        w[i] = d[i] - a[i];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

static int cv_positive(int kind, const double *xyz, const int32_t *e)
{
    int c;
    for (c = 0; c < cv_ncorner[kind]; c++) {
        const int *t = cv_corner[kind][c];
        if (!(cv_det(&xyz[3 * e[t[0]]], &xyz[3 * e[t[1]]], &xyz[3 * e[t[2]]], &xyz[3 * e[t[3]]]) > 0))
            return 0;
    }
    return 1;
}

static int32_t *cv_conn(const gr_mesh *m, int k, int32_t *n)
{
    *n = k == 0 ? m->ntet : k == 1 ? m->npyr : k == 2 ? m->npri : m->nhex;
    return k == 0 ? m->tet : k == 1 ? m->pyr : k == 2 ? m->pri : m->hex;
}

static void *cv_calloc(size_t n, size_t s)
{
    return calloc(n ? n : 1, s);
}

static void cv_make(gr_mesh *m)
{
    int k, i, j, f;
    int32_t node = 0;
    gr_mesh_init(m);
    m->nnode = 23;
    m->xyz = (double *)cv_calloc(3 * 23, sizeof(double));
    m->ntet = m->npyr = m->npri = m->nhex = 1;
    m->tet = (int32_t *)cv_calloc(4, sizeof(int32_t));
    m->pyr = (int32_t *)cv_calloc(5, sizeof(int32_t));
    m->pri = (int32_t *)cv_calloc(6, sizeof(int32_t));
    m->hex = (int32_t *)cv_calloc(8, sizeof(int32_t));
    m->tri = (int32_t *)cv_calloc(60, sizeof(int32_t));
    m->tri_zone = (int32_t *)cv_calloc(20, sizeof(int32_t));
    m->quad = (int32_t *)cv_calloc(80, sizeof(int32_t));
    m->quad_zone = (int32_t *)cv_calloc(20, sizeof(int32_t));
    srand(12345);
    for (k = 0; k < 4; k++) {
        int32_t n, *e = cv_conn(m, k, &n);
        double cen[3] = {0, 0, 0};
        for (i = 0; i < cv_nv[k]; i++, node++) {
            e[i] = node;
            for (j = 0; j < 3; j++) {
                double jit = ((double)rand() / RAND_MAX - 0.5) * 0.04;
                m->xyz[3 * node + j] = (cv_ref[k][i][j] + jit) * 0.7 + (j == 0 ? 2.0 * k : 0.1);
                cen[j] += m->xyz[3 * node + j] / cv_nv[k];
            }
        }
        for (f = 0; f < cv_nface[k]; f++) {
            int nf = cv_face_tab[k][f][0];
            int32_t v[4], t;
            for (i = 0; i < nf; i++)
                v[i] = e[cv_face_tab[k][f][1 + i]];
            if (cv_det(&m->xyz[3 * v[0]], &m->xyz[3 * v[1]], &m->xyz[3 * v[2]], cen) < 0) {
                t = v[1];
                v[1] = v[nf - 1];
                v[nf - 1] = t;
            }
            if (nf == 3) {
                memcpy(&m->tri[3 * m->ntri], v, sizeof(int32_t) * 3);
                m->tri_zone[m->ntri++] = 1 + k; /* one zone per element, faces of a kind */
            } else {
                memcpy(&m->quad[4 * m->nquad], v, sizeof(int32_t) * 4);
                m->quad_zone[m->nquad++] = 11 + k;
            }
        }
    }
}

static void cv_free(gr_mesh *m)
{
    free(m->xyz);
    free(m->tri);
    free(m->tri_zone);
    free(m->quad);
    free(m->quad_zone);
    free(m->tet);
    free(m->pyr);
    free(m->pri);
    free(m->hex);
    gr_mesh_init(m);
}

/* ---- checks on a mesh read back ---- */

/* The element holding all nv nodes of face f: its kind and index, or -1. */
static int cv_owner(const gr_mesh *m, const int32_t *f, int nv, int32_t *idx)
{
    int k, i, j;
    for (k = 0; k < 4; k++) {
        int32_t n, e, *c = cv_conn(m, k, &n);
        for (e = 0; e < n; e++) {
            int all = 1;
            for (i = 0; i < nv && all; i++) {
                int in = 0;
                for (j = 0; j < cv_nv[k]; j++)
                    in |= c[e * cv_nv[k] + j] == f[i];
                all = in;
            }
            if (all) {
                *idx = e;
                return k;
            }
        }
    }
    return -1;
}

/* 1 if face f (nv nodes) has its right-hand normal into its element. */
static int cv_inward(const gr_mesh *m, const int32_t *f, int nv)
{
    int32_t e, n;
    int k = cv_owner(m, f, nv, &e), i, j;
    double cen[3] = {0, 0, 0};
    const int32_t *c;
    if (k < 0)
        return 0;
    c = cv_conn(m, k, &n) + (size_t)e * cv_nv[k];
    for (i = 0; i < cv_nv[k]; i++)
        for (j = 0; j < 3; j++)
            cen[j] += m->xyz[3 * c[i] + j] / cv_nv[k];
    for (i = 1; i + 1 < nv; i++) /* every fan triangle of the face */
        if (!(cv_det(&m->xyz[3 * f[0]], &m->xyz[3 * f[i]], &m->xyz[3 * f[i + 1]], cen) > 0))
            return 0;
    return 1;
}

static void cv_check_conventions(const gr_mesh *ref, const gr_mesh *r, const char *what)
{
    int k;
    int32_t i, n, nref;
    long bad = 0;
    GR_CHECK_EQ(r->ntri, ref->ntri);
    GR_CHECK_EQ(r->nquad, ref->nquad);
    for (k = 0; k < 4; k++) {
        int32_t *c = cv_conn(r, k, &n);
        cv_conn(ref, k, &nref);
        GR_CHECK_EQ(n, nref);
        for (i = 0; i < n; i++)
            if (!cv_positive(k, r->xyz, c + (size_t)i * cv_nv[k])) {
                bad++;
                printf("  %s: %s %d not positive\n", what, k == 0 ? "tet" : k == 1 ? "pyramid"
                       : k == 2 ? "prism" : "hex", (int)i);
            }
    }
    for (i = 0; i < r->ntri; i++)
        if (!cv_inward(r, r->tri + 3 * (size_t)i, 3)) {
            bad++;
            printf("  %s: triangle %d not inward\n", what, (int)i);
        }
    for (i = 0; i < r->nquad; i++)
        if (!cv_inward(r, r->quad + 4 * (size_t)i, 4)) {
            bad++;
            printf("  %s: quad %d not inward\n", what, (int)i);
        }
    GR_CHECK_EQ(bad, 0);
}

/* Face as (rotated so its smallest node is first, orientation kept). */
typedef struct cv_face {
    int32_t v[4];
    int32_t zone;
} cv_face;

static int cv_face_cmp(const void *a, const void *b)
{
    const cv_face *x = (const cv_face *)a, *y = (const cv_face *)b;
    int i;
    for (i = 0; i < 4; i++)
        if (x->v[i] != y->v[i])
            return x->v[i] < y->v[i] ? -1 : 1;
    return 0;
}

static cv_face *cv_faces(const gr_mesh *m, int32_t *n)
{
    cv_face *f = (cv_face *)cv_calloc((size_t)(m->ntri + m->nquad), sizeof(cv_face));
    int32_t i, k = 0;
    int nv, j, lo;
    for (i = 0; i < m->ntri + m->nquad; i++, k++) {
        const int32_t *v = i < m->ntri ? m->tri + 3 * (size_t)i : m->quad + 4 * (size_t)(i - m->ntri);
        nv = i < m->ntri ? 3 : 4;
        for (lo = 0, j = 1; j < nv; j++)
            if (v[j] < v[lo])
                lo = j;
        f[k].v[3] = -1;
        for (j = 0; j < nv; j++)
            f[k].v[j] = v[(lo + j) % nv];
        f[k].zone = i < m->ntri ? m->tri_zone[i] : m->quad_zone[i - m->ntri];
    }
    qsort(f, (size_t)k, sizeof *f, cv_face_cmp);
    *n = k;
    return f;
}

static void cv_check_roundtrip(const gr_mesh *ref, const gr_mesh *r, const char *what)
{
    int k, same;
    int32_t n, nref, i, j, nf, nfref;
    cv_face *f, *fref;
    GR_CHECK_EQ(r->nnode, ref->nnode);
    if (r->nnode != ref->nnode)
        return;
    same = memcmp(r->xyz, ref->xyz, 3 * (size_t)ref->nnode * sizeof(double)) == 0;
    if (!same) {
        double worst = 0;
        for (i = 0; i < 3 * ref->nnode; i++)
            worst = fmax(worst, fabs(r->xyz[i] - ref->xyz[i]));
        printf("  %s: coordinates not bit-exact (largest difference %.3g)\n", what, worst);
    }
    GR_CHECK(same);
    for (k = 0; k < 4; k++) {
        const int32_t *c = cv_conn(r, k, &n), *cref = cv_conn(ref, k, &nref);
        int eq = n == nref && (n == 0 || memcmp(c, cref, (size_t)n * cv_nv[k] * sizeof(int32_t)) == 0);
        if (!eq) {
            printf("  %s: kind %d elements differ:", what, k);
            for (i = 0; i < n * cv_nv[k]; i++)
                printf(" %d", (int)c[i]);
            printf("  (written");
            for (i = 0; i < nref * cv_nv[k]; i++)
                printf(" %d", (int)cref[i]);
            printf(")\n");
        }
        GR_CHECK(eq);
    }
    f = cv_faces(r, &nf);
    fref = cv_faces(ref, &nfref);
    GR_CHECK_EQ(nf, nfref);
    if (nf == nfref) {
        long diff = 0, zbad = 0;
        for (i = 0; i < nf; i++)
            diff += cv_face_cmp(&f[i], &fref[i]) != 0;
        GR_CHECK_EQ(diff, 0);
        /* zone tags: equal old tags <=> equal new tags */
        for (i = 0; i < nf && diff == 0; i++)
            for (j = 0; j < nf; j++)
                zbad += (fref[i].zone == fref[j].zone) != (f[i].zone == f[j].zone);
        GR_CHECK_EQ(zbad, 0);
    }
    free(f);
    free(fref);
}

/* ---- the formats ---- */

static const struct {
    const char *file;
    int msh_version, binary, exact;
} cv_formats[] = {
    {"conv.ugrid", 0, 0, 1},      {"conv.lb8.ugrid", 0, 0, 1}, {"conv.b8.ugrid", 0, 0, 1},
    {"conv.lb8l.ugrid", 0, 0, 1}, {"conv.b8l.ugrid", 0, 0, 1}, {"conv.su2", 0, 0, 1},
    {"conv22.msh", 22, 0, 1},     {"conv41a.msh", 41, 0, 1},   {"conv41b.msh", 41, 1, 1},
    {"conva.vtk", 0, 0, 1},       {"convb.vtk", 0, 1, 1},      {"conva.vtu", 0, 0, 1},
    {"convb.vtu", 0, 1, 1},
};

static void test_helper_detects_negative(void)
{
    gr_mesh m;
    int k;
    cv_make(&m);
    for (k = 0; k < 4; k++) {
        int32_t n, *c = cv_conn(&m, k, &n), e[8];
        int i;
        GR_CHECK(cv_positive(k, m.xyz, c));
        /* mirrored element: reverse the order the way each writer must not */
        for (i = 0; i < cv_nv[k]; i++)
            e[i] = c[i];
        if (k == 0 || k == 2) { /* swap 1 and 2 (and 4 and 5) */
            e[1] = c[2];
            e[2] = c[1];
            if (k == 2) {
                e[4] = c[5];
                e[5] = c[4];
            }
        } else if (k == 1) { /* VTK order fed as if it were UGRID */
            int perm[5] = {1, 0, 3, 4, 2};
            for (i = 0; i < 5; i++)
                e[i] = c[perm[i]];
        } else { /* top and bottom swapped */
            for (i = 0; i < 4; i++) {
                e[i] = c[i + 4];
                e[i + 4] = c[i];
            }
        }
        GR_CHECK(!cv_positive(k, m.xyz, e));
    }
    for (k = 0; k < m.ntri; k++)
        GR_CHECK(cv_inward(&m, m.tri + 3 * k, 3));
    for (k = 0; k < m.nquad; k++)
        GR_CHECK(cv_inward(&m, m.quad + 4 * k, 4));
    /* a flipped face is caught */
    {
        int32_t f[3] = {m.tri[0], m.tri[2], m.tri[1]};
        GR_CHECK(!cv_inward(&m, f, 3));
    }
    cv_free(&m);
}

static void test_all_formats(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    size_t i;
    int nread = 0;
    gr_ctx_create(&ctx);
    cv_make(&m);
    for (i = 0; i < sizeof cv_formats / sizeof cv_formats[0]; i++) {
        gr_write_opts o;
        const char *path = gr_test_tmp(cv_formats[i].file);
        int rc;
        memset(&o, 0, sizeof o);
        o.msh_version = cv_formats[i].msh_version;
        o.binary = cv_formats[i].binary;
        rc = gr_mesh_write(ctx, path, &m, &o);
        if (rc == GR_OK)
            rc = gr_mesh_read(ctx, path, &r);
        if (rc != GR_OK) {
            printf("  %s: %s: %s\n", cv_formats[i].file, gr_strerror(rc), gr_ctx_message(ctx));
            GR_CHECK_OK(ctx, rc);
            continue;
        }
        cv_check_conventions(&m, &r, cv_formats[i].file);
        if (cv_formats[i].exact)
            cv_check_roundtrip(&m, &r, cv_formats[i].file);
        gr_mesh_free(ctx, &r);
        nread++;
    }
    printf("  %d of %d formats written and read back\n", nread,
           (int)(sizeof cv_formats / sizeof cv_formats[0]));
    cv_free(&m);
    gr_ctx_destroy(ctx);
}

/* STL: only the boundary triangles, float32 coordinates (binary) or text. */
static void test_stl(void)
{
    gr_ctx *ctx;
    gr_mesh m, s, r;
    int b;
    gr_ctx_create(&ctx);
    cv_make(&m);
    gr_mesh_init(&s);
    s.nnode = m.nnode;
    s.xyz = m.xyz;
    s.ntri = m.ntri;
    s.tri = m.tri;
    s.tri_zone = m.tri_zone;
    for (b = 0; b < 2; b++) {
        gr_write_opts o;
        const char *path = gr_test_tmp(b ? "conv_b.stl" : "conv_a.stl");
        int rc;
        int32_t i, j, found = 0;
        memset(&o, 0, sizeof o);
        o.binary = b ? 1 : -1;
        rc = gr_mesh_write(ctx, path, &s, &o);
        if (rc == GR_OK)
            rc = gr_mesh_read(ctx, path, &r);
        if (rc != GR_OK) {
            printf("  %s: %s: %s\n", path, gr_strerror(rc), gr_ctx_message(ctx));
            GR_CHECK_OK(ctx, rc);
            continue;
        }
        GR_CHECK_EQ(r.ntri, m.ntri);
        GR_CHECK_EQ(r.nquad + r.ntet + r.npyr + r.npri + r.nhex, 0);
        /* each triangle read is an original one with the same orientation */
        for (i = 0; i < r.ntri; i++) {
            int hit = 0, rot, c, q;
            for (j = 0; j < m.ntri && !hit; j++)
                for (rot = 0; rot < 3 && !hit; rot++) {
                    int ok = 1;
                    for (c = 0; c < 3 && ok; c++)
                        for (q = 0; q < 3; q++) {
                            double a = r.xyz[3 * r.tri[3 * i + c] + q];
                            double want = m.xyz[3 * m.tri[3 * j + (c + rot) % 3] + q];
                            /* binary STL holds floats; text may hold either */
                            if (a != want && a != (double)(float)want && fabs(a - want) > 1e-6)
                                ok = 0;
                        }
                    hit = ok;
                }
            found += hit;
        }
        GR_CHECK_EQ(found, m.ntri);
        gr_mesh_free(ctx, &r);
    }
    cv_free(&m);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_helper_detects_negative);
    GR_RUN(test_all_formats);
    GR_RUN(test_stl);
    return gr_test_end("test_conventions");
}
