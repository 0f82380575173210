/* aft_repair.c - closing a front whose faces are all stuck.
 *
 * Repair: remove the tetrahedra that touch a node of a stuck face (and
 * `layers` rings around them, growing with the round), which gives the
 * front a larger, different cavity to advance into again.  Boundary faces
 * are never removed: they simply return to the front.
 *
 * Star fill (last resort): a closed front component that is star-shaped is
 * filled by the cone from a kernel point: one of its own nodes that sees
 * every other face of it strictly from the inner side, or a new point found
 * by cyclic projection onto the inner half-spaces of its faces (Agmon,
 * Motzkin and Schoenberg's relaxation).  Every cone tetrahedron is checked
 * like any other (aft_valid.c) before the cone is built, so a component
 * with other front parts inside it is refused. */
#include "vol/aft.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"

static int aft_mark_stuck_nodes(gr_aft *a, unsigned char *in)
{
    size_t i;
    int any = 0;
    for (i = 0; i < a->stuck.n; i++) {
        const int32_t *v = AFT_F(a, GR_VEC_AT(&a->stuck, int32_t, i))->v;
        if (v[0] < 0)
            continue;
        in[v[0]] = in[v[1]] = in[v[2]] = 1;
        any = 1;
    }
    return any;
}

/* Grow the node set by one ring of tetrahedra; mark those tetrahedra. */
static void aft_ring(gr_aft *a, unsigned char *in, unsigned char *del)
{
    size_t ntet = a->tet.n / 4, t;
    for (t = 0; t < ntet; t++) {
        const int32_t *v = AFT_T(a, t);
        if (v[0] < 0 || del[t])
            continue;
        if (in[v[0]] == 1 || in[v[1]] == 1 || in[v[2]] == 1 || in[v[3]] == 1)
            del[t] = 1;
    }
    for (t = 0; t < ntet; t++) {
        const int32_t *v = AFT_T(a, t);
        int k;
        if (del[t] == 1) {
            for (k = 0; k < 4; k++)
                if (!in[v[k]])
                    in[v[k]] = 2; /* joins at the next ring */
            del[t] = 2;
        }
    }
    for (t = 0; t < a->xyz.n / 3; t++)
        if (in[t] == 2)
            in[t] = 1;
}

static int aft_requeue_stuck(gr_aft *a)
{
    size_t i;
    for (i = 0; i < a->stuck.n; i++) {
        int32_t f = GR_VEC_AT(&a->stuck, int32_t, i);
        if (AFT_F(a, f)->v[0] < 0)
            continue;
        AFT_F(a, f)->tries = 0;
        GR_TRY(gr_aft_push(a, f));
    }
    a->stuck.n = 0;
    return GR_OK;
}

int gr_aft_repair(gr_aft *a, int32_t round)
{
    size_t nnode = a->xyz.n / 3, ntet = a->tet.n / 4, t;
    unsigned char *in = (unsigned char *)gr_calloc(a->ctx, nnode + 1, 1);
    unsigned char *del = (unsigned char *)gr_calloc(a->ctx, ntet + 1, 1);
    int layers = 1 + round / 3, l, rc = GR_OK;
    if (!in || !del) {
        gr_free(a->ctx, in);
        gr_free(a->ctx, del);
        return GR_ENOMEM;
    }
    if (layers > 8)
        layers = 8;
    if (aft_mark_stuck_nodes(a, in))
        for (l = 0; l < layers; l++)
            aft_ring(a, in, del);
    for (t = 0; t < ntet && rc == GR_OK; t++)
        if (del[t])
            rc = gr_aft_remove_tet(a, (int32_t)t);
    gr_free(a->ctx, in);
    gr_free(a->ctx, del);
    a->nretries++;
    GR_TRY(rc);
    return aft_requeue_stuck(a);
}

/* ---------------- star fill ---------------- */

static int32_t aft_uf_find(int32_t *p, int32_t x)
{
    while (p[x] != x) {
        p[x] = p[p[x]];
        x = p[x];
    }
    return x;
}

/* Live faces into comp order: faces[] grouped by component, start[]. */
static int aft_components(gr_aft *a, gr_vec *faces, gr_vec *start)
{
    gr_hash eh;
    size_t i, n;
    int32_t *par = NULL, *root = NULL;
    int rc;
    faces->n = start->n = 0;
    for (i = 0; i < a->face.n; i++)
        if (AFT_F(a, i)->v[0] >= 0)
            GR_TRY(gr_vec_push_i32(a->ctx, faces, (int32_t)i));
    n = faces->n;
    GR_TRY(gr_hash_init(a->ctx, &eh, 2, 3 * n));
    par = (int32_t *)gr_alloc(a->ctx, n + 1, sizeof *par);
    root = (int32_t *)gr_alloc(a->ctx, n + 1, sizeof *root);
    rc = par && root ? GR_OK : GR_ENOMEM;
    for (i = 0; i < n && rc == GR_OK; i++)
        par[i] = (int32_t)i;
    for (i = 0; i < n && rc == GR_OK; i++) {
        const int32_t *v = AFT_F(a, GR_VEC_AT(faces, int32_t, i))->v;
        int k;
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            int32_t e[2], old;
            e[0] = v[k];
            e[1] = v[(k + 1) % 3];
            rc = gr_hash_put(a->ctx, &eh, e, (int32_t)i, &old);
            if (rc == GR_OK && old >= 0)
                par[aft_uf_find(par, (int32_t)i)] = aft_uf_find(par, old);
        }
    }
    if (rc == GR_OK) {
        /* counting sort of the faces by root */
        int32_t *cnt = root, *tmp;
        for (i = 0; i <= n; i++)
            cnt[i] = 0;
        for (i = 0; i < n; i++)
            cnt[aft_uf_find(par, (int32_t)i)]++;
        tmp = (int32_t *)gr_alloc(a->ctx, n + 1, sizeof *tmp);
        rc = tmp ? GR_OK : GR_ENOMEM;
        if (rc == GR_OK) {
            int32_t s = 0;
            for (i = 0; i < n && rc == GR_OK; i++)
                if (cnt[i] > 0) {
                    int32_t c = cnt[i];
                    rc = gr_vec_push_i32(a->ctx, start, s);
                    cnt[i] = s;
                    s += c;
                }
            if (rc == GR_OK)
                rc = gr_vec_push_i32(a->ctx, start, s);
            for (i = 0; i < n && rc == GR_OK; i++)
                tmp[cnt[aft_uf_find(par, (int32_t)i)]++] = GR_VEC_AT(faces, int32_t, i);
            if (rc == GR_OK)
                memcpy(faces->data, tmp, n * sizeof *tmp);
            gr_free(a->ctx, tmp);
        }
    }
    gr_free(a->ctx, par);
    gr_free(a->ctx, root);
    gr_hash_free(a->ctx, &eh);
    return rc;
}

static int aft_has(const int32_t *v, int32_t x)
{
    return v[0] == x || v[1] == x || v[2] == x;
}

/* Is the cone from node k over faces f[0..n) (skipping faces of k) valid? */
static int aft_cone_ok(gr_aft *a, const int32_t *f, int32_t n, int32_t k, int *ok)
{
    int32_t i;
    *ok = 0;
    for (i = 0; i < n; i++) {
        const int32_t *v = AFT_F(a, f[i])->v;
        if (aft_has(v, k))
            continue;
        if (!(gr_orient3d(AFT_X(a, v[0]), AFT_X(a, v[1]), AFT_X(a, v[2]), AFT_X(a, k)) < 0))
            return GR_OK;
    }
    for (i = 0; i < n; i++) {
        int32_t t[4], j, q;
        double lo[3], hi[3];
        memcpy(t, AFT_F(a, f[i])->v, 3 * sizeof(int32_t));
        if (aft_has(t, k))
            continue;
        t[3] = k;
        for (j = 0; j < 3; j++) {
            lo[j] = hi[j] = AFT_X(a, k)[j];
            for (q = 0; q < 3; q++) {
                double x = AFT_X(a, t[q])[j];
                if (x < lo[j]) lo[j] = x;
                if (x > hi[j]) hi[j] = x;
            }
        }
        GR_TRY(gr_aft_query(a, lo, hi));
        if (!gr_aft_tet_valid(a, t, f[i]))
            return GR_OK;
    }
    *ok = 1;
    return GR_OK;
}

static int aft_cone_build(gr_aft *a, const int32_t *f, int32_t n, int32_t k)
{
    int32_t i, *t4 = (int32_t *)gr_alloc(a->ctx, 4 * (size_t)n + 4, sizeof(int32_t));
    int32_t m = 0;
    int rc = GR_OK;
    if (!t4)
        return GR_ENOMEM;
    for (i = 0; i < n; i++) {
        const int32_t *v = AFT_F(a, f[i])->v;
        if (aft_has(v, k))
            continue;
        memcpy(t4 + 4 * m, v, 3 * sizeof(int32_t));
        t4[4 * m + 3] = k;
        m++;
    }
    for (i = 0; i < m && rc == GR_OK; i++)
        rc = gr_aft_add_tet(a, t4 + 4 * i);
    gr_free(a->ctx, t4);
    return rc;
}

/* A point strictly inside every face's inner half-space by margin. */
static int aft_kernel_point(gr_aft *a, const int32_t *f, int32_t n, double margin, double p[3])
{
    int32_t i, it, j, cnt = 0;
    p[0] = p[1] = p[2] = 0;
    for (i = 0; i < n; i++)
        for (j = 0; j < 3; j++) {
            const double *x = AFT_X(a, AFT_F(a, f[i])->v[j]);
            p[0] += x[0];
            p[1] += x[1];
            p[2] += x[2];
            cnt++;
        }
    for (j = 0; j < 3; j++)
        p[j] /= cnt;
    for (it = 0; it < 50 * n + 200; it++) {
        double worst = 0, wn[3] = {0, 0, 0};
        for (i = 0; i < n; i++) {
            const int32_t *v = AFT_F(a, f[i])->v;
            const double *x0 = AFT_X(a, v[0]), *x1 = AFT_X(a, v[1]), *x2 = AFT_X(a, v[2]);
            double u[3], w[3], nn[3], len, d;
            for (j = 0; j < 3; j++) {
                u[j] = x1[j] - x0[j];
                w[j] = x2[j] - x0[j];
            }
            nn[0] = u[1] * w[2] - u[2] * w[1];
            nn[1] = u[2] * w[0] - u[0] * w[2];
            nn[2] = u[0] * w[1] - u[1] * w[0];
            len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
            if (!(len > 0))
                return 0;
            d = ((p[0] - x0[0]) * nn[0] + (p[1] - x0[1]) * nn[1] + (p[2] - x0[2]) * nn[2]) / len;
            if (margin - d > worst) {
                worst = margin - d;
                for (j = 0; j < 3; j++)
                    wn[j] = nn[j] / len;
            }
        }
        if (worst == 0)
            return 1;
        for (j = 0; j < 3; j++)
            p[j] += 1.05 * worst * wn[j];
    }
    return 0;
}

static double aft_comp_edge(gr_aft *a, const int32_t *f, int32_t n)
{
    double s = 0;
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *v = AFT_F(a, f[i])->v;
        const double *x0 = AFT_X(a, v[0]), *x1 = AFT_X(a, v[1]);
        double e[3];
        e[0] = x1[0] - x0[0];
        e[1] = x1[1] - x0[1];
        e[2] = x1[2] - x0[2];
        s += sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    }
    return s / n;
}

static int aft_fill_one(gr_aft *a, const int32_t *f, int32_t n, int *done)
{
    static const double margin[] = {0.2, 0.05, 0.01, 1e-4};
    double h = aft_comp_edge(a, f, n), p[3];
    int32_t i, j, k;
    int ok = 0, m;
    *done = 0;
    for (i = 0; i < n && !ok; i++)
        for (j = 0; j < 3 && !ok; j++) {
            k = AFT_F(a, f[i])->v[j];
            GR_TRY(aft_cone_ok(a, f, n, k, &ok));
            if (ok) {
                *done = 1;
                return aft_cone_build(a, f, n, k);
            }
        }
    for (m = 0; m < 4; m++) {
        if (!aft_kernel_point(a, f, n, margin[m] * h, p))
            continue;
        GR_TRY(gr_aft_add_node(a, p, &k));
        GR_TRY(aft_cone_ok(a, f, n, k, &ok));
        if (ok) {
            *done = 1;
            return aft_cone_build(a, f, n, k);
        }
        a->xyz.n -= 3;
        a->node_mark.n -= 1;
    }
    return GR_OK;
}

int gr_aft_star_fill(gr_aft *a, int32_t *nfilled)
{
    gr_vec faces, start;
    size_t c;
    int rc = GR_OK;
    *nfilled = 0;
    gr_vec_init(&faces, sizeof(int32_t));
    gr_vec_init(&start, sizeof(int32_t));
    rc = aft_components(a, &faces, &start);
    for (c = 0; rc == GR_OK && c + 1 < start.n; c++) {
        int32_t s0 = GR_VEC_AT(&start, int32_t, c), s1 = GR_VEC_AT(&start, int32_t, c + 1);
        int done = 0;
        if (s1 - s0 > 4000)
            continue;
        /* faces of this component may have died when an earlier cone was
         * built (components are disjoint, so they cannot) */
        rc = aft_fill_one(a, &GR_VEC_AT(&faces, int32_t, s0), s1 - s0, &done);
        *nfilled += done;
    }
    gr_vec_free(a->ctx, &faces);
    gr_vec_free(a->ctx, &start);
    return rc;
}
