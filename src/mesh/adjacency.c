/* adjacency.c - face matching by a counting sort on the smallest node of
 * each face, node-to-element lists (CSR), boundary extraction.
 *
 * Why a bucket sort rather than a hash of face keys: the buckets need 4 bytes
 * per face occurrence plus one offset per node, which is less than a third
 * of an open-addressing table of 3-node keys, and the passes stream through
 * the connectivity in order. */
#include "mesh/adjacency.h"

#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/mesh.h"

void gr_faceocc_free(gr_ctx *ctx, gr_faceocc *fo)
{
    gr_free(ctx, fo->start);
    gr_free(ctx, fo->code);
    memset(fo, 0, sizeof *fo);
}

static int32_t adj_min_face(const int32_t *conn, const int8_t *fc)
{
    int32_t m = conn[fc[1]];
    int i;
    for (i = 2; i <= fc[0]; i++)
        if (conn[fc[i]] < m)
            m = conn[fc[i]];
    return m;
}

static int32_t adj_min_n(const int32_t *v, int n)
{
    int32_t m = v[0];
    int i;
    for (i = 1; i < n; i++)
        if (v[i] < m)
            m = v[i];
    return m;
}

/* pass 0 counts into start[v + 2], pass 1 fills with start[v + 1]++ as
 * cursor (so start[v] ends up as the first slot of bucket v). */
static void adj_bucket_pass(const gr_mesh *m, int with_bfaces, gr_faceocc *fo, int pass)
{
    uint32_t *st = fo->start, *code = fo->code;
    int k, f;
    int32_t e, i;
    uint32_t c = 0;
    for (k = GR_TET; k <= GR_HEX; k++) {
        int32_t n = gr_mesh_count(m, k);
        const int32_t *conn = gr_mesh_conn(m, k);
        int nn = gr_kind_nodes(k), nf = gr_elem_nface_tab[k];
        for (e = 0; e < n; e++, conn += nn)
            for (f = 0; f < nf; f++, c++) {
                int32_t v = adj_min_face(conn, gr_elem_face_tab[k][f]);
                if (pass == 0)
                    st[v + 2]++;
                else
                    code[st[v + 1]++] = c;
            }
    }
    if (!with_bfaces)
        return;
    for (i = 0; i < m->ntri; i++, c++) {
        int32_t v = adj_min_n(m->tri + 3 * (size_t)i, 3);
        if (pass == 0)
            st[v + 2]++;
        else
            code[st[v + 1]++] = c;
    }
    for (i = 0; i < m->nquad; i++, c++) {
        int32_t v = adj_min_n(m->quad + 4 * (size_t)i, 4);
        if (pass == 0)
            st[v + 2]++;
        else
            code[st[v + 1]++] = c;
    }
}

int gr_faceocc_build(gr_ctx *ctx, const gr_mesh *m, int with_bfaces, gr_faceocc *fo)
{
    int64_t total = 0;
    int32_t v;
    int k;
    memset(fo, 0, sizeof *fo);
    fo->nnode = m->nnode;
    for (k = GR_TET; k <= GR_HEX; k++) {
        fo->base[k] = total;
        total += (int64_t)gr_mesh_count(m, k) * gr_elem_nface_tab[k];
    }
    fo->base[GR_OCC_TRI] = total;
    total += with_bfaces ? m->ntri : 0;
    fo->base[GR_OCC_QUAD] = total;
    total += with_bfaces ? m->nquad : 0;
    fo->base[6] = total;
    if (total >= (int64_t)UINT32_MAX || gr_mesh_nelem(m) >= INT32_MAX)
        return gr_error(ctx, GR_ERANGE, "mesh too large for face matching: %lld faces",
                        (long long)total);
    fo->start = (uint32_t *)gr_calloc(ctx, (size_t)m->nnode + 2, sizeof(uint32_t));
    fo->code = (uint32_t *)gr_alloc(ctx, total ? (size_t)total : 1, sizeof(uint32_t));
    if (!fo->start || !fo->code) {
        gr_faceocc_free(ctx, fo);
        return GR_ENOMEM;
    }
    adj_bucket_pass(m, with_bfaces, fo, 0);
    for (v = 0; v < m->nnode; v++)
        fo->start[v + 2] += fo->start[v + 1];
    adj_bucket_pass(m, with_bfaces, fo, 1);
    return GR_OK;
}

static void adj_sort_key(int nv, const int32_t *in, int32_t *out)
{
    int i, j;
    for (i = 0; i < nv; i++) {
        int32_t x = in[i];
        for (j = i - 1; j >= 0 && out[j] > x; j--)
            out[j + 1] = out[j];
        out[j + 1] = x;
    }
    if (nv == 3)
        out[3] = INT32_MAX;
}

void gr_faceocc_decode(const gr_mesh *m, const gr_faceocc *fo, uint32_t code, gr_face_rec *r)
{
    int k = 0, i;
    while (k < 5 && (int64_t)code >= fo->base[k + 1])
        k++;
    r->code = code;
    r->kind = (int8_t)k;
    if (k <= GR_HEX) {
        int nf = gr_elem_nface_tab[k];
        int64_t rel = (int64_t)code - fo->base[k];
        const int8_t *fc;
        const int32_t *conn;
        r->index = (int32_t)(rel / nf);
        r->lface = (int8_t)(rel % nf);
        fc = gr_elem_face_tab[k][r->lface];
        conn = gr_mesh_conn(m, k) + (size_t)r->index * (size_t)gr_kind_nodes(k);
        r->nv = fc[0];
        for (i = 0; i < fc[0]; i++)
            r->v[i] = conn[fc[1 + i]];
    } else {
        const int32_t *src;
        r->index = (int32_t)((int64_t)code - fo->base[k]);
        r->lface = -1;
        r->nv = (int8_t)(k == GR_OCC_TRI ? 3 : 4);
        src = k == GR_OCC_TRI ? m->tri + 3 * (size_t)r->index : m->quad + 4 * (size_t)r->index;
        for (i = 0; i < r->nv; i++)
            r->v[i] = src[i];
    }
    if (r->nv == 3)
        r->v[3] = -1;
    adj_sort_key(r->nv, r->v, r->key);
}

static int adj_rec_less(const gr_face_rec *a, const gr_face_rec *b)
{
    if (a->key[1] != b->key[1])
        return a->key[1] < b->key[1];
    if (a->key[2] != b->key[2])
        return a->key[2] < b->key[2];
    if (a->key[3] != b->key[3])
        return a->key[3] < b->key[3];
    return a->code < b->code;
}

static int adj_rec_cmp(const void *pa, const void *pb)
{
    const gr_face_rec *a = (const gr_face_rec *)pa, *b = (const gr_face_rec *)pb;
    return adj_rec_less(a, b) ? -1 : adj_rec_less(b, a) ? 1 : 0;
}

static int adj_same_key(const gr_face_rec *a, const gr_face_rec *b)
{
    return a->key[1] == b->key[1] && a->key[2] == b->key[2] && a->key[3] == b->key[3];
}

uint32_t gr_faceocc_max_bucket(const gr_faceocc *fo)
{
    uint32_t mx = 0;
    int32_t v;
    for (v = 0; v < fo->nnode; v++)
        if (fo->start[v + 1] - fo->start[v] > mx)
            mx = fo->start[v + 1] - fo->start[v];
    return mx;
}

int gr_faceocc_walk(const gr_mesh *m, const gr_faceocc *fo, int32_t lo, int32_t hi,
                    gr_face_rec *rec, gr_face_group_fn fn, void *user)
{
    int32_t v;
    int rc = GR_OK;
    if (lo < 0)
        lo = 0;
    if (hi > fo->nnode)
        hi = fo->nnode;
    for (v = lo; v < hi && rc == GR_OK; v++) {
        uint32_t s = fo->start[v], e = fo->start[v + 1], j;
        size_t n = e - s, a, b;
        if (n == 0)
            continue;
        for (j = 0; j < n; j++)
            gr_faceocc_decode(m, fo, fo->code[s + j], &rec[j]);
        if (n <= 24) {
            for (a = 1; a < n; a++) {
                gr_face_rec x = rec[a];
                for (b = a; b > 0 && adj_rec_less(&x, &rec[b - 1]); b--)
                    rec[b] = rec[b - 1];
                rec[b] = x;
            }
        } else {
            qsort(rec, n, sizeof *rec, adj_rec_cmp);
        }
        for (a = 0; a < n && rc == GR_OK; a = b) {
            for (b = a + 1; b < n && adj_same_key(&rec[a], &rec[b]); b++)
                ;
            rc = fn(user, rec + a, (int)(b - a));
        }
    }
    return rc;
}

int gr_faceocc_groups(gr_ctx *ctx, const gr_mesh *m, const gr_faceocc *fo, int32_t lo,
                      int32_t hi, gr_face_group_fn fn, void *user)
{
    uint32_t mx = gr_faceocc_max_bucket(fo);
    gr_face_rec *rec = (gr_face_rec *)gr_alloc(ctx, mx ? mx : 1, sizeof *rec);
    int rc;
    if (!rec)
        return GR_ENOMEM;
    rc = gr_faceocc_walk(m, fo, lo, hi, rec, fn, user);
    gr_free(ctx, rec);
    return rc;
}

int gr_face_cycle_cmp(int nv, const int32_t *a, const int32_t *b)
{
    int i, s;
    for (s = 0; s < nv && b[s] != a[0]; s++)
        ;
    if (s == nv)
        return 0;
    for (i = 1; i < nv && a[i] == b[(s + i) % nv]; i++)
        ;
    if (i == nv)
        return 1;
    for (i = 1; i < nv && a[i] == b[(s + nv - i) % nv]; i++)
        ;
    return i == nv ? -1 : 0;
}

int64_t gr_adj_face_code(const gr_mesh *m, int kind, int32_t local, int f)
{
    int64_t c = 0;
    int k;
    for (k = GR_TET; k < kind; k++)
        c += (int64_t)gr_mesh_count(m, k) * gr_elem_nface_tab[k];
    return c + (int64_t)local * gr_elem_nface_tab[kind] + f;
}

typedef struct adj_nbr_state {
    const gr_mesh *m;
    int32_t *nbr;
    int32_t first[4];
} adj_nbr_state;

static int adj_nbr_group(void *user, const gr_face_rec *r, int n)
{
    adj_nbr_state *s = (adj_nbr_state *)user;
    int i;
    if (n == 1) {
        s->nbr[r[0].code] = -1;
    } else if (n == 2) {
        s->nbr[r[0].code] = s->first[(int)r[1].kind] + r[1].index;
        s->nbr[r[1].code] = s->first[(int)r[0].kind] + r[0].index;
    } else {
        for (i = 0; i < n; i++)
            s->nbr[r[i].code] = -2;
    }
    return GR_OK;
}

static void adj_first_ids(const gr_mesh *m, int32_t *first)
{
    int k;
    int32_t c = 0;
    for (k = GR_TET; k <= GR_HEX; k++) {
        first[k] = c;
        c += gr_mesh_count(m, k);
    }
}

int gr_adj_face_neighbors(gr_ctx *ctx, const gr_mesh *m, int32_t **nbr)
{
    gr_faceocc fo;
    adj_nbr_state s;
    int rc;
    *nbr = NULL;
    GR_TRY(gr_faceocc_build(ctx, m, 0, &fo));
    s.m = m;
    s.nbr = (int32_t *)gr_alloc(ctx, fo.base[4] ? (size_t)fo.base[4] : 1, sizeof(int32_t));
    if (!s.nbr) {
        gr_faceocc_free(ctx, &fo);
        return GR_ENOMEM;
    }
    adj_first_ids(m, s.first);
    rc = gr_faceocc_groups(ctx, m, &fo, 0, m->nnode, adj_nbr_group, &s);
    gr_faceocc_free(ctx, &fo);
    if (rc != GR_OK) {
        gr_free(ctx, s.nbr);
        return rc;
    }
    *nbr = s.nbr;
    return GR_OK;
}

int gr_adj_node_elems(gr_ctx *ctx, const gr_mesh *m, int64_t **start_out, int32_t **elems_out)
{
    int64_t *start, total;
    int32_t *elems, id = 0, e, v;
    int k, i, j;
    *start_out = NULL;
    *elems_out = NULL;
    if (gr_mesh_nelem(m) >= INT32_MAX)
        return gr_error(ctx, GR_ERANGE, "too many elements for node-to-element lists");
    start = (int64_t *)gr_calloc(ctx, (size_t)m->nnode + 2, sizeof(int64_t));
    if (!start)
        return GR_ENOMEM;
    /* count, skipping a node repeated inside one (degenerate) element */
    for (k = GR_TET; k <= GR_HEX; k++) {
        int nn = gr_kind_nodes(k);
        const int32_t *c = gr_mesh_conn(m, k);
        for (e = 0; e < gr_mesh_count(m, k); e++, c += nn)
            for (i = 0; i < nn; i++) {
                for (j = 0; j < i && c[j] != c[i]; j++)
                    ;
                if (j == i)
                    start[c[i] + 2]++;
            }
    }
    for (v = 0; v < m->nnode; v++)
        start[v + 2] += start[v + 1];
    total = start[m->nnode + 1];
    elems = (int32_t *)gr_alloc(ctx, total ? (size_t)total : 1, sizeof(int32_t));
    if (!elems) {
        gr_free(ctx, start);
        return GR_ENOMEM;
    }
    for (k = GR_TET; k <= GR_HEX; k++) {
        int nn = gr_kind_nodes(k);
        const int32_t *c = gr_mesh_conn(m, k);
        for (e = 0; e < gr_mesh_count(m, k); e++, c += nn, id++)
            for (i = 0; i < nn; i++) {
                for (j = 0; j < i && c[j] != c[i]; j++)
                    ;
                if (j == i)
                    elems[start[c[i] + 1]++] = id;
            }
    }
    *start_out = start;
    *elems_out = elems;
    return GR_OK;
}

typedef struct adj_bnd_state {
    gr_ctx *ctx;
    gr_vec tri, tri_elem, quad, quad_elem;
    int32_t first[4];
} adj_bnd_state;

static int adj_bnd_group(void *user, const gr_face_rec *r, int n)
{
    adj_bnd_state *s = (adj_bnd_state *)user;
    int32_t id, f[4];
    if (n != 1)
        return GR_OK;
    id = s->first[(int)r->kind] + r->index;
    /* reversed cycle: the normal points into the element */
    f[0] = r->v[0];
    if (r->nv == 3) {
        f[1] = r->v[2];
        f[2] = r->v[1];
        GR_TRY(gr_vec_append(s->ctx, &s->tri, f, 3));
        return gr_vec_push_i32(s->ctx, &s->tri_elem, id);
    }
    f[1] = r->v[3];
    f[2] = r->v[2];
    f[3] = r->v[1];
    GR_TRY(gr_vec_append(s->ctx, &s->quad, f, 4));
    return gr_vec_push_i32(s->ctx, &s->quad_elem, id);
}

void gr_bfaces_free(gr_ctx *ctx, gr_bfaces *b)
{
    gr_free(ctx, b->tri);
    gr_free(ctx, b->tri_elem);
    gr_free(ctx, b->quad);
    gr_free(ctx, b->quad_elem);
    memset(b, 0, sizeof *b);
}

int gr_adj_boundary(gr_ctx *ctx, const gr_mesh *m, gr_bfaces *out)
{
    gr_faceocc fo;
    adj_bnd_state s;
    int rc;
    memset(out, 0, sizeof *out);
    GR_TRY(gr_faceocc_build(ctx, m, 0, &fo));
    s.ctx = ctx;
    gr_vec_init(&s.tri, sizeof(int32_t));
    gr_vec_init(&s.tri_elem, sizeof(int32_t));
    gr_vec_init(&s.quad, sizeof(int32_t));
    gr_vec_init(&s.quad_elem, sizeof(int32_t));
    adj_first_ids(m, s.first);
    rc = gr_faceocc_groups(ctx, m, &fo, 0, m->nnode, adj_bnd_group, &s);
    gr_faceocc_free(ctx, &fo);
    if (rc == GR_OK && (s.tri_elem.n > INT32_MAX || s.quad_elem.n > INT32_MAX))
        rc = gr_error(ctx, GR_ERANGE, "too many boundary faces");
    if (rc != GR_OK) {
        gr_vec_free(ctx, &s.tri);
        gr_vec_free(ctx, &s.tri_elem);
        gr_vec_free(ctx, &s.quad);
        gr_vec_free(ctx, &s.quad_elem);
        return rc;
    }
    out->ntri = (int32_t)s.tri_elem.n;
    out->nquad = (int32_t)s.quad_elem.n;
    out->tri = (int32_t *)gr_vec_take(ctx, &s.tri);
    out->tri_elem = (int32_t *)gr_vec_take(ctx, &s.tri_elem);
    out->quad = (int32_t *)gr_vec_take(ctx, &s.quad);
    out->quad_elem = (int32_t *)gr_vec_take(ctx, &s.quad_elem);
    return GR_OK;
}
