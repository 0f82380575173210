/* test_vtk.c - VTK legacy and VTU readers and writers: bit-exact round
 * trips in the four modes, the written node order checked against VTK's own
 * cell definitions (independently of our reader), fields, third-party
 * layouts (polydata, version 5.1, base64 inline, Int32 ids, voxels), every
 * truncation of a file, malformed input with its message, and allocation
 * failure at every allocation. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "graft.h"

/* ---- a tiny mesh: one element of each kind, apart, with all its faces
 * oriented into it ---- */

static const int tv_face_tab[4][6][5] = { /* count, nodes (UGRID numbering) */
    {{3, 0, 1, 2}, {3, 0, 1, 3}, {3, 1, 2, 3}, {3, 0, 2, 3}},
    {{4, 0, 1, 4, 3}, {3, 0, 1, 2}, {3, 1, 4, 2}, {3, 4, 3, 2}, {3, 3, 0, 2}},
    {{3, 0, 1, 2}, {3, 3, 4, 5}, {4, 0, 1, 4, 3}, {4, 1, 2, 5, 4}, {4, 2, 0, 3, 5}},
    {{4, 0, 1, 2, 3}, {4, 4, 5, 6, 7}, {4, 0, 1, 5, 4}, {4, 1, 2, 6, 5}, {4, 2, 3, 7, 6},
     {4, 3, 0, 4, 7}},
};
static const int tv_nface[4] = {4, 5, 5, 6};
static const int tv_nv[4] = {4, 5, 6, 8};
/* corner coordinates of positive elements in UGRID order */
static const double tv_ref[4][8][3] = {
    {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
    {{1, 0, 0}, {0, 0, 0}, {0.5, 0.5, 1}, {1, 1, 0}, {0, 1, 0}},
    {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}},
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
};

static double tv_det(const double *a, const double *b, const double *c, const double *d)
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

static int32_t *tv_ints(int64_t n)
{
    return (int32_t *)calloc(n > 0 ? (size_t)n : 1, sizeof(int32_t));
}

/* Caller frees with tv_free (plain malloc: the test owns it). */
static void tv_make(gr_mesh *m, unsigned seed)
{
    int k, i, j, f;
    int32_t node = 0;
    gr_mesh_init(m);
    m->nnode = 4 + 5 + 6 + 8;
    m->xyz = (double *)calloc(3 * (size_t)m->nnode, sizeof(double));
    m->ntet = m->npyr = m->npri = m->nhex = 1;
    m->tet = tv_ints(4);
    m->pyr = tv_ints(5);
    m->pri = tv_ints(6);
    m->hex = tv_ints(8);
    m->tri = tv_ints(3 * 20);
    m->tri_zone = tv_ints(20);
    m->quad = tv_ints(4 * 20);
    m->quad_zone = tv_ints(20);
    srand(seed);
    for (k = 0; k < 4; k++) {
        int32_t *e = k == 0 ? m->tet : k == 1 ? m->pyr : k == 2 ? m->pri : m->hex;
        double cen[3] = {0, 0, 0};
        for (i = 0; i < tv_nv[k]; i++, node++) {
            e[i] = node;
            for (j = 0; j < 3; j++) { /* scaled, shifted and jittered: long decimals */
                double jit = seed ? ((double)rand() / RAND_MAX - 0.5) * 0.05 : 0.0;
                m->xyz[3 * node + j] = (tv_ref[k][i][j] + jit) * 0.3 + (j == 0 ? 2.0 * k : 1.0 / 3.0);
                cen[j] += m->xyz[3 * node + j] / tv_nv[k];
            }
        }
        for (f = 0; f < tv_nface[k]; f++) {
            int n = tv_face_tab[k][f][0];
            int32_t v[4];
            for (i = 0; i < n; i++)
                v[i] = e[tv_face_tab[k][f][1 + i]];
            if (tv_det(&m->xyz[3 * v[0]], &m->xyz[3 * v[1]], &m->xyz[3 * v[2]], cen) < 0) {
                int32_t t = v[1]; /* reverse, keeping v[0] */
                v[1] = v[n - 1];
                v[n - 1] = t;
            }
            if (n == 3) {
                memcpy(&m->tri[3 * m->ntri], v, 3 * sizeof(int32_t));
                m->tri_zone[m->ntri++] = 1 + 10 * k + f % 3;
            } else {
                memcpy(&m->quad[4 * m->nquad], v, 4 * sizeof(int32_t));
                m->quad_zone[m->nquad++] = 2 + 10 * k + f % 2;
            }
        }
    }
}

static void tv_free(gr_mesh *m)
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

static int tv_same_i32(const int32_t *a, const int32_t *b, int64_t n)
{
    return n == 0 || (a && b && memcmp(a, b, (size_t)n * sizeof(int32_t)) == 0);
}

/* Equal arrays, coordinates bit for bit. */
static void tv_compare(const gr_mesh *a, const gr_mesh *b)
{
    GR_CHECK_EQ(a->nnode, b->nnode);
    GR_CHECK_EQ(a->ntri, b->ntri);
    GR_CHECK_EQ(a->nquad, b->nquad);
    GR_CHECK_EQ(a->ntet, b->ntet);
    GR_CHECK_EQ(a->npyr, b->npyr);
    GR_CHECK_EQ(a->npri, b->npri);
    GR_CHECK_EQ(a->nhex, b->nhex);
    if (a->nnode != b->nnode || a->ntri != b->ntri || a->nquad != b->nquad ||
        a->ntet != b->ntet || a->npyr != b->npyr || a->npri != b->npri || a->nhex != b->nhex)
        return;
    GR_CHECK(a->nnode == 0 || memcmp(a->xyz, b->xyz, 3 * (size_t)a->nnode * sizeof(double)) == 0);
    GR_CHECK(tv_same_i32(a->tri, b->tri, 3 * (int64_t)a->ntri));
    GR_CHECK(tv_same_i32(a->tri_zone, b->tri_zone, a->ntri));
    GR_CHECK(tv_same_i32(a->quad, b->quad, 4 * (int64_t)a->nquad));
    GR_CHECK(tv_same_i32(a->quad_zone, b->quad_zone, a->nquad));
    GR_CHECK(tv_same_i32(a->tet, b->tet, 4 * (int64_t)a->ntet));
    GR_CHECK(tv_same_i32(a->pyr, b->pyr, 5 * (int64_t)a->npyr));
    GR_CHECK(tv_same_i32(a->pri, b->pri, 6 * (int64_t)a->npri));
    GR_CHECK(tv_same_i32(a->hex, b->hex, 8 * (int64_t)a->nhex));
}

static const struct {
    const char *file;
    int binary;
} tv_modes[4] = {{"rt_a.vtk", 0}, {"rt_b.vtk", 1}, {"rt_a.vtu", 0}, {"rt_b.vtu", 1}};

static void test_roundtrip_modes(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int i;
    unsigned seed;
    gr_ctx_create(&ctx);
    for (seed = 0; seed < 4; seed++) {
        tv_make(&m, seed);
        if (seed == 3) { /* extreme magnitudes and signed zero, still bit exact */
            m.xyz[0] = 1e-300;
            m.xyz[1] = -0.0;
            m.xyz[2] = 4.9e-324;
            m.xyz[4] = -1.7976931348623157e308;
        }
        for (i = 0; i < 4; i++) {
            gr_write_opts o;
            const char *path = gr_test_tmp(tv_modes[i].file);
            memset(&o, 0, sizeof o);
            o.binary = tv_modes[i].binary;
            GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, &o));
            GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
            tv_compare(&m, &r);
            if (seed == 3 && r.nnode > 0)
                GR_CHECK(signbit(r.xyz[1]));
            gr_mesh_free(ctx, &r);
        }
        tv_free(&m);
    }
    gr_ctx_destroy(ctx);
}

/* ---- reading our own ASCII output with a separate, naive tokenizer ---- */

static char *tv_slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *b;
    long n;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = (char *)malloc((size_t)n + 1);
    if (fread(b, 1, (size_t)n, f) != (size_t)n)
        n = 0;
    b[n] = '\0';
    fclose(f);
    if (len)
        *len = (size_t)n;
    return b;
}

/* strstr over len bytes that may hold NULs (binary files). */
static const char *tv_find(const char *text, size_t len, const char *needle)
{
    size_t k = strlen(needle), i;
    for (i = 0; i + k <= len; i++)
        if (memcmp(text + i, needle, k) == 0)
            return text + i;
    return NULL;
}

/* Pointer just after keyword kw in the legacy file text, or NULL. */
static const char *tv_after(const char *text, const char *kw)
{
    const char *p = strstr(text, kw);
    return p ? p + strlen(kw) : NULL;
}

static void tv_cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* VTK's definitions: tetra (0,1,2) normal to 3; pyramid base (0,1,2,3)
 * normal to 4; wedge (0,1,2) normal AWAY from (3,4,5); hexahedron
 * (0,1,2,3) normal to (4,5,6,7).  Quads: the normal of a planar quad is
 * (x2-x0) x (x3-x1). */
static int tv_vtk_positive(int type, const double *x, const long *v, long nv)
{
    double a[3], b[3], n[3], d[3], s = 0;
    int i;
    const double *p[8];
    for (i = 0; i < 8; i++)
        p[i] = &x[3 * v[i < nv ? i : 0]];
    if (type == 10)
        return tv_det(p[0], p[1], p[2], p[3]) > 0;
    if (type == 13) {
        for (i = 0; i < 3; i++) {
            a[i] = p[1][i] - p[0][i];
            b[i] = p[2][i] - p[0][i];
        }
        tv_cross(a, b, n);
        for (i = 0; i < 3; i++)
            d[i] = (p[3][i] + p[4][i] + p[5][i]) / 3 - p[0][i];
        return n[0] * d[0] + n[1] * d[1] + n[2] * d[2] < 0;
    }
    for (i = 0; i < 3; i++) {
        a[i] = p[2][i] - p[0][i];
        b[i] = p[3][i] - p[1][i];
    }
    tv_cross(a, b, n);
    for (i = 0; i < 3; i++)
        d[i] = (type == 14 ? p[4][i] : (p[4][i] + p[5][i] + p[6][i] + p[7][i]) / 4) - p[0][i];
    s = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    return s > 0;
}

static void test_written_order(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    const char *path = gr_test_tmp("order.vtk");
    char *text, *e;
    const char *p;
    long npts, ncell, size, c, i, nodes[8] = {0, 0, 0, 0, 0, 0, 0, 0}, kinds[4] = {0, 0, 0, 0};
    long *cells;
    double *x;
    gr_ctx_create(&ctx);
    tv_make(&m, 7);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL));
    text = tv_slurp(path, NULL);
    GR_CHECK(text != NULL);
    if (!text) {
        tv_free(&m);
        gr_ctx_destroy(ctx);
        return;
    }
    GR_CHECK(strncmp(text, "# vtk DataFile Version 3.0\n", 27) == 0);
    p = tv_after(text, "POINTS");
    npts = strtol(p, &e, 10);
    GR_CHECK_EQ(npts, m.nnode);
    GR_CHECK(strncmp(e, " double\n", 8) == 0);
    x = (double *)malloc(3 * (size_t)npts * sizeof(double));
    e += 8;
    for (i = 0; i < 3 * npts; i++)
        x[i] = strtod(e, &e);
    p = tv_after(text, "\nCELLS");
    ncell = strtol(p, &e, 10);
    size = strtol(e, &e, 10);
    GR_CHECK_EQ(ncell, 4 + m.ntri + m.nquad);
    cells = (long *)malloc((size_t)size * sizeof(long));
    for (i = 0; i < size; i++)
        cells[i] = strtol(e, &e, 10);
    p = tv_after(text, "\nCELL_TYPES");
    GR_CHECK_EQ(strtol(p, &e, 10), ncell);
    for (c = 0, i = 0; c < ncell; c++) {
        long t = strtol(e, &e, 10), n = cells[i], k;
        for (k = 0; k < n && k < 8; k++)
            nodes[k] = cells[i + 1 + k];
        if (c < 4) { /* volume cells first, in id order */
            static const long want_type[4] = {10, 14, 13, 12}, want_n[4] = {4, 5, 6, 8};
            GR_CHECK_EQ(t, want_type[c]);
            GR_CHECK_EQ(n, want_n[c]);
            if (t == want_type[c] && n == want_n[c]) {
                GR_CHECK(tv_vtk_positive((int)t, x, nodes, n));
                kinds[c]++;
            }
        } else {
            GR_CHECK(t == 5 || t == 9);
            GR_CHECK_EQ(n, t == 5 ? 3 : 4);
        }
        i += n + 1;
    }
    GR_CHECK_EQ(i, size);
    /* the wedge's edges are the prism's edges 0-3, 1-4, 2-5 */
    for (i = 0; i < 3; i++) {
        long off = 5 + 6 + 1; /* tet 1+4, pyramid 1+5, then the wedge's count */
        long a = cells[off + i], b = cells[off + 3 + i];
        int ok = 0, j;
        for (j = 0; j < 3; j++)
            ok |= m.pri[j] == a && m.pri[j + 3] == b;
        GR_CHECK(ok);
    }
    /* cell data: zone 0 on volume cells then the face tags; kind; quality */
    p = tv_after(text, "SCALARS zone int 1\nLOOKUP_TABLE default\n");
    GR_CHECK(p != NULL);
    if (p) {
        e = (char *)p;
        for (c = 0; c < ncell; c++) {
            long z = strtol(e, &e, 10);
            long want = c < 4 ? 0 : c < 4 + m.ntri ? m.tri_zone[c - 4] : m.quad_zone[c - 4 - m.ntri];
            GR_CHECK_EQ(z, want);
        }
    }
    p = tv_after(text, "\nquality 1 ");
    if (p)
        p = strchr(p, '\n');
    GR_CHECK(p != NULL);
    if (p) {
        const int32_t *conn[4];
        e = (char *)p;
        conn[0] = m.tet;
        conn[1] = m.pyr;
        conn[2] = m.pri;
        conn[3] = m.hex;
        for (c = 0; c < ncell; c++) {
            double q = strtod(e, &e);
            if (c < 4) {
                GR_CHECK(q == gr_elem_quality((int)c, m.xyz, conn[c]));
                GR_CHECK(q > 0 && q <= 1);
            } else {
                GR_CHECK(q == 0);
            }
        }
    }
    GR_CHECK(strstr(text, "FIELD FieldData 2\nkind 1 ") != NULL);
    free(cells);
    free(x);
    free(text);
    tv_free(&m);
    gr_ctx_destroy(ctx);
}

static void test_fields(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    gr_field pf, cf;
    gr_write_opts o;
    double *pd, *cd;
    int i;
    gr_ctx_create(&ctx);
    tv_make(&m, 3);
    pd = (double *)malloc((size_t)m.nnode * sizeof(double));
    cd = (double *)malloc(3 * 4 * sizeof(double));
    for (i = 0; i < m.nnode; i++)
        pd[i] = i * 0.1;
    for (i = 0; i < 12; i++)
        cd[i] = -i / 7.0;
    pf.name = "pressure";
    pf.ncomp = 1;
    pf.data = pd;
    cf.name = "velocity <u>";
    cf.ncomp = 3;
    cf.data = cd;
    for (i = 0; i < 4; i++) {
        const char *path = gr_test_tmp(tv_modes[i].file);
        char *text;
        size_t len = 0;
        memset(&o, 0, sizeof o);
        o.binary = tv_modes[i].binary;
        o.npoint_field = 1;
        o.point_field = &pf;
        o.ncell_field = 1;
        o.cell_field = &cf;
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, &o));
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
        tv_compare(&m, &r);
        gr_mesh_free(ctx, &r);
        text = tv_slurp(path, &len);
        GR_CHECK(text && tv_find(text, len, "pressure") != NULL);
        if (i < 2)
            GR_CHECK(text && tv_find(text, len, "velocity__u_ 3 ") != NULL);
        else
            GR_CHECK(text && tv_find(text, len, "Name=\"velocity &lt;u&gt;\" NumberOfComponents=\"3\""));
        free(text);
    }
    /* a non-finite value cannot be written as text, and leaves no file */
    pd[3] = strtod("nan", NULL);
    memset(&o, 0, sizeof o);
    o.npoint_field = 1;
    o.point_field = &pf;
    remove(gr_test_tmp("nan.vtk"));
    GR_CHECK_EQ(gr_mesh_write(ctx, gr_test_tmp("nan.vtk"), &m, &o), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "pressure") != NULL);
    GR_CHECK(fopen(gr_test_tmp("nan.vtk"), "rb") == NULL);
    o.binary = 1;
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, gr_test_tmp("nan.vtu"), &m, &o));
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, gr_test_tmp("nan.vtu"), &r));
    gr_mesh_free(ctx, &r);
    /* an invalid mesh is refused, not dereferenced */
    m.tet[2] = m.nnode + 5;
    GR_CHECK_EQ(gr_mesh_write(ctx, gr_test_tmp("bad.vtk"), &m, NULL), GR_ERANGE);
    GR_CHECK_EQ(gr_mesh_write(ctx, gr_test_tmp("bad.vtu"), &m, NULL), GR_ERANGE);
    m.tet[2] = 2;
    /* a field without data */
    pf.data = NULL;
    GR_CHECK_EQ(gr_mesh_write(ctx, gr_test_tmp("bad.vtu"), &m, &o), GR_EINVAL);
    free(pd);
    free(cd);
    tv_free(&m);
    gr_ctx_destroy(ctx);
}

static void test_empty_mesh(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int i;
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    for (i = 0; i < 4; i++) {
        gr_write_opts o;
        memset(&o, 0, sizeof o);
        o.binary = tv_modes[i].binary;
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, gr_test_tmp(tv_modes[i].file), &m, &o));
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, gr_test_tmp(tv_modes[i].file), &r));
        GR_CHECK_EQ(r.nnode, 0);
        GR_CHECK_EQ(r.ntri + r.nquad + r.ntet, 0);
        gr_mesh_free(ctx, &r);
    }
    gr_ctx_destroy(ctx);
}

/* ---- truncation and corruption ---- */

static void test_truncation(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int i;
    gr_ctx_create(&ctx);
    tv_make(&m, 5);
    for (i = 0; i < 4; i++) {
        gr_write_opts o;
        const char *path = gr_test_tmp(tv_modes[i].file);
        size_t len, k, data_end;
        char *text;
        int fmt = i < 2 ? GR_FMT_VTK : GR_FMT_VTU;
        long nfail = 0;
        memset(&o, 0, sizeof o);
        o.binary = tv_modes[i].binary;
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, &o));
        text = tv_slurp(path, &len);
        /* where the data that must be there ends */
        data_end = len - 1;
        if (i == 3)
            data_end = (size_t)(tv_find(text, len, "\n  </AppendedData>\n</VTKFile>") - text);
        for (k = 0; k < len; k++) {
            char *cut = (char *)malloc(k + 1); /* exact size: ASan sees overreads */
            int rc;
            memcpy(cut, text, k);
            rc = gr_mesh_read_mem(ctx, fmt, cut, k, "cut", &r);
            /* a prefix may be a valid file (cut between sections, or in
             * ASCII inside the last number) but never a smaller mesh */
            if (rc == GR_OK && (r.nnode != m.nnode || r.ntri != m.ntri || r.nquad != m.nquad ||
                                r.ntet != m.ntet || r.nhex != m.nhex || r.npri != m.npri))
                nfail++;
            if (rc == GR_OK)
                gr_mesh_free(ctx, &r);
            if (o.binary && k < data_end && rc == GR_OK && i == 3) {
                if (nfail++ < 3)
                    printf("mode %d: prefix %zu of %zu reads\n", i, k, len);
            }
            free(cut);
        }
        GR_CHECK_EQ(nfail, 0);
        /* a binary legacy file cut inside the points says where */
        if (i == 1) {
            const char *pts = strstr(text, "POINTS");
            size_t at = (size_t)(pts - text) + 40;
            GR_CHECK(gr_mesh_read_mem(ctx, fmt, text, at, "cut.vtk", &r) == GR_EFORMAT);
            GR_CHECK(strstr(gr_ctx_message(ctx), "cut.vtk: byte ") != NULL);
        }
        free(text);
    }
    tv_free(&m);
    gr_ctx_destroy(ctx);
}

static int tv_read_str(gr_ctx *ctx, int fmt, const char *s, gr_mesh *r)
{
    int rc = gr_mesh_read_mem(ctx, fmt, s, strlen(s), "t", r);
    if (rc == GR_OK)
        gr_mesh_free(ctx, r);
    return rc;
}

#define TV_HEAD "# vtk DataFile Version 3.0\ntitle\nASCII\nDATASET UNSTRUCTURED_GRID\n"
#define TV_PTS4 "POINTS 4 float\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"

static void test_errors(void)
{
    gr_ctx *ctx;
    gr_mesh r;
    gr_ctx_create(&ctx);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, "hello", &r), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "not a VTK legacy file") != NULL);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4
                            "CELLS 1 5\n4 0 1 2 9\nCELL_TYPES 1\n10\n", &r), GR_ERANGE);
    GR_CHECK(strstr(gr_ctx_message(ctx), "cell 0: node id 9") != NULL);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD "POINTS 2 double\n0 0 0\n1 0 1.5x\n", &r),
                GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "t:7: ") != NULL);
    /* a huge count in a small file is refused before any allocation */
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4 "CELLS 1000000000 2000000000\n4 0 1 2 3\n",
                            &r), GR_EFORMAT);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD "POINTS 2000000000 double\n0 0 0\n", &r),
                GR_EFORMAT);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4
                            "CELLS 1 7\n6 0 1 2 3 0 1\nCELL_TYPES 1\n22\n", &r), GR_EUNSUPPORTED);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4
                            "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n10\n", &r), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "has 3 nodes, not 4") != NULL);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4
                            "CELLS 2 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n", &r), GR_EFORMAT);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4
                            "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\nCELL_DATA 2\n", &r), GR_EFORMAT);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4 "CELLS 1 5\n4 0 1 2 3\n"
                            "CELL_TYPES 1\n10\nCELL_DATA 1\nSCALARS zone float\nLOOKUP_TABLE default\n2.5\n",
                            &r), GR_EFORMAT);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, "# vtk DataFile Version 3.0\nx\nASCII\n"
                            "DATASET STRUCTURED_POINTS\n", &r), GR_EUNSUPPORTED);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTK, TV_HEAD TV_PTS4 "BOGUS 3\n", &r), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "unknown keyword 'BOGUS'") != NULL);
    /* VTU */
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTU, "<VTKFile type=\"UnstructuredGrid\" "
                            "compressor=\"vtkZLibDataCompressor\"></VTKFile>", &r), GR_EUNSUPPORTED);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTU, "<VTKFile type=\"PolyData\"></VTKFile>", &r),
                GR_EUNSUPPORTED);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTU, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">\n"
                            "<UnstructuredGrid>\n</Piece>\n", &r), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "t:4: unmatched closing tag 'Piece'") != NULL);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTU, "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid>"
                            "<Piece NumberOfPoints=\"1\" NumberOfCells=\"0\"><Points>"
                            "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" "
                            "offset=\"99\"/></Points></Piece></UnstructuredGrid>"
                            "<AppendedData encoding=\"raw\">_abc", &r), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "offset 99 past the end") != NULL);
    GR_CHECK_EQ(tv_read_str(ctx, GR_FMT_VTU, "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid>"
                            "<Piece NumberOfPoints=\"1\" NumberOfCells=\"0\"><Points>"
                            "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
                            "1 2</DataArray></Points></Piece></UnstructuredGrid></VTKFile>", &r),
                GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "2 values, expected 3") != NULL);
    gr_ctx_destroy(ctx);
}

/* ---- files we did not write ---- */

static const char *tv_b64chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

static void tv_b64(const unsigned char *in, size_t n, char *out)
{
    size_t i, k = 0;
    for (i = 0; i < n; i += 3) {
        unsigned v = (unsigned)in[i] << 16 | (i + 1 < n ? (unsigned)in[i + 1] << 8 : 0) |
                     (i + 2 < n ? in[i + 2] : 0);
        out[k++] = tv_b64chars[v >> 18 & 63];
        out[k++] = tv_b64chars[v >> 12 & 63];
        out[k++] = i + 1 < n ? tv_b64chars[v >> 6 & 63] : '=';
        out[k++] = i + 2 < n ? tv_b64chars[v & 63] : '=';
    }
    out[k] = '\0';
}

static int tv_little(void)
{
    const uint16_t one = 1;
    return *(const unsigned char *)&one == 1;
}

static void test_third_party(void)
{
    gr_ctx *ctx;
    gr_mesh r;
    char buf[4096], b64[512];
    unsigned char raw[256];
    int i;
    gr_ctx_create(&ctx);
    /* polydata, no zone data: polygons become faces with tag 1, lines vanish */
    strcpy(buf, "# vtk DataFile Version 2.0\npd\nASCII\nDATASET POLYDATA\n"
                "POINTS 5 float\n0 0 0 1 0 0 1 1 0 0 1 0 2 2 2\n"
                "LINES 1 3\n2 0 4\nPOLYGONS 2 9\n3 0 1 2\n4 0 1 2 3\n"
                "POINT_DATA 5\nVECTORS v float\n0 0 0 0 0 0 0 0 0 0 0 0 1 1 1\n"
                "SCALARS s float\nLOOKUP_TABLE default\n1 2 3 4 5\n");
    GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_VTK, buf, strlen(buf), "pd", &r));
    GR_CHECK_EQ(r.ntri, 1);
    GR_CHECK_EQ(r.nquad, 1);
    GR_CHECK_EQ(r.tri_zone ? r.tri_zone[0] : -1, 1);
    GR_CHECK_EQ(r.quad ? r.quad[3] : -1, 3);
    GR_CHECK(gr_mesh_zone(&r, 1) != NULL);
    gr_mesh_free(ctx, &r);
    /* version 5.1: OFFSETS / CONNECTIVITY, zone in a FIELD array, METADATA */
    strcpy(buf, "# vtk DataFile Version 5.1\nv5\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                "POINTS 4 double\n0 0 0 1 0 0 0 1 0 0 0 1\nMETADATA\nINFORMATION 0\n\n"
                "CELLS 3 7\nOFFSETS vtktypeint64\n0 4 7\nCONNECTIVITY vtktypeint64\n0 1 2 3 0 2 1\n"
                "CELL_TYPES 2\n10\n5\nCELL_DATA 2\nFIELD FieldData 2\n"
                "other 2 2 double\n1 2 3 4\nMETADATA\nINFORMATION 0\n\n"
                "zone 1 2 int\n0 42\n");
    GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_VTK, buf, strlen(buf), "v5", &r));
    GR_CHECK_EQ(r.ntet, 1);
    GR_CHECK_EQ(r.ntri, 1);
    GR_CHECK_EQ(r.tri_zone ? r.tri_zone[0] : -1, 42);
    gr_mesh_free(ctx, &r);
    /* triangle strip and pixel/voxel cells */
    strcpy(buf, TV_HEAD "POINTS 8 float\n0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1\n"
                "CELLS 3 19\n8 0 1 2 3 4 5 6 7\n4 0 1 2 3\n4 0 1 2 3\nCELL_TYPES 3\n11\n8\n6\n");
    GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_VTK, buf, strlen(buf), "vox", &r));
    GR_CHECK_EQ(r.nhex, 1);
    GR_CHECK_EQ(r.nquad, 1);
    GR_CHECK_EQ(r.ntri, 2);
    if (r.nhex == 1) {
        GR_CHECK(gr_elem_positive(GR_HEX, r.xyz, r.hex));
        GR_CHECK(gr_elem_volume(GR_HEX, r.xyz, r.hex) > 0.99);
    }
    if (r.ntri == 2) { /* strip 0 1 2 3: (0,1,2), (2,1,3) */
        GR_CHECK(r.tri[3] == 2 && r.tri[4] == 1 && r.tri[5] == 3);
    }
    if (r.nquad == 1) /* pixel 0 1 2 3 is the quad 0 1 3 2 */
        GR_CHECK(r.quad[2] == 3 && r.quad[3] == 2);
    gr_mesh_free(ctx, &r);
    /* VTU: Int32 ids, BigEndian inline base64 with UInt32 headers, float points */
    {
        float pts[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
        int32_t conn[4] = {0, 1, 2, 3};
        size_t n = 0;
        char *q = buf;
        unsigned char *w = raw;
        /* header: 48 bytes, big-endian uint32 */
        w[0] = 0;
        w[1] = 0;
        w[2] = 0;
        w[3] = 48;
        for (i = 0; i < 12; i++) {
            uint32_t u;
            memcpy(&u, &pts[i], 4);
            w[4 + 4 * i] = (unsigned char)(u >> 24);
            w[5 + 4 * i] = (unsigned char)(u >> 16);
            w[6 + 4 * i] = (unsigned char)(u >> 8);
            w[7 + 4 * i] = (unsigned char)u;
        }
        n = 52;
        tv_b64(raw, n, b64);
        q += sprintf(q, "<?xml version=\"1.0\"?>\n<!-- a comment -->\n"
                        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"BigEndian\">\n"
                        "<UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">\n"
                        "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"binary\">\n"
                        "  %s\n</DataArray></Points>\n<Cells>\n", b64);
        /* connectivity: header and data encoded separately, as some writers do */
        w[0] = w[1] = w[2] = 0;
        w[3] = 16;
        tv_b64(raw, 4, b64);
        q += sprintf(q, "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"binary\">%s", b64);
        for (i = 0; i < 4; i++) {
            w[4 * i] = w[4 * i + 1] = w[4 * i + 2] = 0;
            w[4 * i + 3] = (unsigned char)conn[i];
        }
        tv_b64(raw, 16, b64);
        q += sprintf(q, "%s</DataArray>\n"
                        "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\"> 4 </DataArray>\n"
                        "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10</DataArray>\n"
                        "</Cells></Piece></UnstructuredGrid></VTKFile>\n", b64);
        GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_VTU, buf, strlen(buf), "b64", &r));
        GR_CHECK_EQ(r.ntet, 1);
        GR_CHECK_EQ(r.nnode, 4);
        if (r.nnode == 4)
            GR_CHECK(r.xyz[9] == 0 && r.xyz[11] == 1);
        if (r.ntet == 1)
            GR_CHECK(gr_elem_positive(GR_TET, r.xyz, r.tet));
        gr_mesh_free(ctx, &r);
    }
    /* VTU appended base64 (VTK's default encoding without compression):
     * UInt32 header and data as one base64 stream per array */
    if (tv_little()) {
        double pts[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
        int64_t conn[4] = {0, 1, 2, 3}, offs = 4;
        unsigned char types = 10;
        char app[1024];
        size_t alen = 0, off[4], bytes[4];
        const void *data[4];
        int a;
        data[0] = pts;
        bytes[0] = sizeof pts;
        data[1] = conn;
        bytes[1] = sizeof conn;
        data[2] = &offs;
        bytes[2] = sizeof offs;
        data[3] = &types;
        bytes[3] = 1;
        for (a = 0; a < 4; a++) {
            uint32_t h = (uint32_t)bytes[a];
            memcpy(raw, &h, 4);
            memcpy(raw + 4, data[a], bytes[a]);
            off[a] = alen;
            tv_b64(raw, 4 + bytes[a], app + alen);
            alen += strlen(app + alen);
        }
        sprintf(buf, "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">"
                "<UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\"><Points>"
                "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"%zu\"/>"
                "</Points><Cells>"
                "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"%zu\"/>"
                "<DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"%zu\"/>"
                "<DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"%zu\"/>"
                "</Cells></Piece></UnstructuredGrid>\n<AppendedData encoding=\"base64\">\n   _%s\n"
                "</AppendedData></VTKFile>\n", off[0], off[1], off[2], off[3], app);
        GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_VTU, buf, strlen(buf), "a64", &r));
        GR_CHECK_EQ(r.ntet, 1);
        if (r.ntet == 1)
            GR_CHECK(gr_elem_positive(GR_TET, r.xyz, r.tet));
        gr_mesh_free(ctx, &r);
        /* cut inside the second block */
        GR_CHECK_EQ(gr_mesh_read_mem(ctx, GR_FMT_VTU, buf, strstr(buf, "_") + 1 + off[1] + 20 - buf,
                                     "a64", &r), GR_EFORMAT);
    }
    gr_ctx_destroy(ctx);
}

/* ---- allocation failure at each allocation in turn ---- */

static long tv_fail_at, tv_calls;
static void *tv_failing(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (++tv_calls == tv_fail_at)
        return NULL;
    return realloc(ptr, size);
}

static void test_alloc_failure(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int i;
    tv_make(&m, 2);
    for (i = 0; i < 4; i++) {
        gr_write_opts o;
        const char *path = gr_test_tmp(tv_modes[i].file);
        char *text;
        size_t len;
        int fmt = i < 2 ? GR_FMT_VTK : GR_FMT_VTU, rc, ok = 0;
        memset(&o, 0, sizeof o);
        o.binary = tv_modes[i].binary;
        gr_ctx_create(&ctx);
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, &o));
        gr_ctx_destroy(ctx);
        text = tv_slurp(path, &len);
        for (tv_fail_at = 1; tv_fail_at < 200 && !ok; tv_fail_at++) {
            tv_calls = 0;
            if (gr_ctx_create_with(&ctx, tv_failing, NULL) != GR_OK)
                continue;
            rc = gr_mesh_read_mem(ctx, fmt, text, len, "f", &r);
            if (rc == GR_OK) {
                ok = tv_calls < tv_fail_at; /* ran to the end without the failure */
                tv_compare(&m, &r);
                gr_mesh_free(ctx, &r);
            } else {
                GR_CHECK_EQ(rc, GR_ENOMEM);
            }
            gr_ctx_destroy(ctx);
        }
        GR_CHECK(ok);
        free(text);
    }
    tv_free(&m);
}

int main(void)
{
    GR_RUN(test_roundtrip_modes);
    GR_RUN(test_written_order);
    GR_RUN(test_fields);
    GR_RUN(test_empty_mesh);
    GR_RUN(test_truncation);
    GR_RUN(test_errors);
    GR_RUN(test_third_party);
    GR_RUN(test_alloc_failure);
    return gr_test_end("test_vtk");
}
