/* test_octree.c - octree over triangles and points: every query against
 * brute force on random sets with duplicate points and zero-area
 * triangles, structural invariants, bad input. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"
#include "geom/octree.h"

static uint64_t rng_state = 88172645463325252ULL;

static double urand(void) /* xorshift64*, [0,1) */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static int32_t irand(int32_t n)
{
    return (int32_t)(urand() * n);
}

/* A soup in [0,1]^3: mostly small triangles, some large ones, exact
 * duplicates of nodes, and zero-area triangles (repeated vertex, three
 * equal vertices, exactly collinear vertices). */
typedef struct soup {
    int32_t nnode, ntri;
    double *xyz;
    int32_t *tri;
} soup;

static void soup_make(soup *s, int32_t ntri)
{
    int32_t i, n = 0;
    s->xyz = (double *)malloc(sizeof(double) * 9 * (size_t)ntri);
    s->tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)ntri);
    for (i = 0; i < ntri; i++) {
        int kind = irand(10), k, a;
        double base[3], h = kind == 0 ? 0.6 : 0.03 * urand();
        for (a = 0; a < 3; a++)
            base[a] = urand();
        for (k = 0; k < 3; k++) {
            double *x = s->xyz + 3 * n;
            if (kind == 1 && n > 0 && k == 0) { /* share an existing node */
                s->tri[3 * i + k] = irand(n);
                continue;
            }
            for (a = 0; a < 3; a++)
                x[a] = base[a] + h * (urand() - 0.5);
            if (kind == 2 && n > 0 && k == 1) /* duplicate coordinates */
                memcpy(x, s->xyz + 3 * irand(n), 3 * sizeof *x);
            if (kind == 3 && k > 0) /* exactly collinear along x */
                x[0] = base[0] + 0.0078125 * k, x[1] = base[1], x[2] = base[2];
            if (kind == 3 && k == 0)
                x[0] = base[0], x[1] = base[1], x[2] = base[2];
            s->tri[3 * i + k] = n++;
        }
        if (kind == 4) /* repeated vertex */
            s->tri[3 * i + 2] = s->tri[3 * i];
        if (kind == 5) /* a point */
            s->tri[3 * i + 1] = s->tri[3 * i + 2] = s->tri[3 * i];
    }
    s->nnode = n;
    s->ntri = ntri;
}

static void soup_free(soup *s)
{
    free(s->xyz);
    free(s->tri);
}

static void tri_xyz(const soup *s, int32_t i, double v[9])
{
    int k;
    for (k = 0; k < 3; k++)
        memcpy(v + 3 * k, s->xyz + 3 * s->tri[3 * i + k], 3 * sizeof(double));
}

static void rand_point(double p[3], double lo, double hi)
{
    int a;
    for (a = 0; a < 3; a++)
        p[a] = lo + (hi - lo) * urand();
}

/* ---- structure ---- */

/* Every item once; each node box holds its own items and its children;
 * children ranges tile the parent's range after its own items. */
static void check_structure(const gr_octree *t)
{
    char *seen = (char *)calloc((size_t)t->nitem + 1, 1);
    int32_t i, k, j, bad = 0, dup = 0;
    int a;
    for (i = 0; i < t->nitem; i++) {
        if (t->item[i] < 0 || t->item[i] >= t->nitem || seen[t->item[i]])
            dup++;
        else
            seen[t->item[i]] = 1;
    }
    GR_CHECK_EQ(dup, 0);
    GR_CHECK_EQ(t->node[0].begin, 0);
    GR_CHECK_EQ(t->node[0].end, t->nitem);
    for (i = 0; i < t->nnode; i++) {
        const gr_octree_node *nd = &t->node[i];
        int32_t at = nd->own_end;
        if (nd->depth > GR_OCTREE_MAXDEPTH)
            bad++;
        for (k = nd->begin; k < nd->own_end; k++) {
            int32_t id = t->item[k];
            int nv = t->kind == GR_OCTREE_TRIS ? 3 : 1, v;
            for (v = 0; v < nv; v++) {
                const double *x = t->xyz + 3 * (t->kind == GR_OCTREE_TRIS ? t->tri[3 * id + v] : id);
                for (a = 0; a < 3; a++)
                    if (x[a] < (double)nd->lo[a] || x[a] > (double)nd->hi[a])
                        bad++;
            }
        }
        for (j = 0; j < nd->nchild; j++) {
            const gr_octree_node *c = &t->node[nd->child + j];
            if (c->begin != at || c->end <= c->begin || c->depth <= nd->depth)
                bad++;
            at = c->end;
            for (a = 0; a < 3; a++)
                if (c->lo[a] < nd->lo[a] || c->hi[a] > nd->hi[a])
                    bad++;
        }
        if (at != nd->end)
            bad++;
        /* no one-child node without own items */
        if (nd->nchild == 1 && nd->own_end == nd->begin)
            bad++;
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK(t->nnode < 2 * t->nitem + 2);
    free(seen);
}

static void test_bad_input(void)
{
    gr_ctx *ctx;
    gr_octree *t = (gr_octree *)1;
    double xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int32_t tri[3] = {0, 1, -1};
    gr_ctx_create(&ctx);
    GR_CHECK_EQ(gr_octree_build_tris(ctx, xyz, tri, 1, NULL), GR_EINVAL);
    GR_CHECK_EQ(gr_octree_build_tris(ctx, xyz, tri, 1, &t), GR_ERANGE);
    GR_CHECK(t == NULL);
    GR_CHECK_EQ(gr_octree_build_tris(ctx, xyz, NULL, 1, &t), GR_EINVAL);
    GR_CHECK_EQ(gr_octree_build_points(ctx, xyz, -1, &t), GR_ERANGE);
    tri[2] = 2;
    xyz[4] = (double)NAN;
    GR_CHECK_EQ(gr_octree_build_tris(ctx, xyz, tri, 1, &t), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(ctx), "non-finite") != NULL);
    xyz[4] = HUGE_VAL;
    GR_CHECK_EQ(gr_octree_build_points(ctx, xyz, 3, &t), GR_EGEOM);
    GR_CHECK_EQ(gr_octree_build_tris(NULL, xyz, tri, 1, &t), GR_EINVAL);
    /* queries on NULL trees */
    GR_CHECK_EQ(gr_octree_nearest_tri(NULL, xyz, NULL, NULL), -1);
    GR_CHECK_EQ(gr_octree_knn_points(NULL, xyz, 3, tri, xyz), 0);
    GR_CHECK_EQ(gr_octree_box_tris(NULL, xyz, xyz, NULL, NULL), GR_EINVAL);
    gr_octree_free(ctx, NULL);
    gr_ctx_destroy(ctx);
}

static int count_visit(void *user, int32_t item)
{
    (void)item;
    (*(int *)user)++;
    return 0;
}

static void test_empty(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    double p[3] = {0.5, 0.5, 0.5}, d = 0, lo[3] = {-1, -1, -1}, hi[3] = {2, 2, 2};
    int32_t idx[4];
    double dist[4];
    int n = 0;
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, NULL, NULL, 0, &t));
    GR_CHECK_EQ(gr_octree_nearest_tri(t, p, NULL, &d), -1);
    GR_CHECK(d == HUGE_VAL);
    GR_CHECK_EQ(gr_octree_box_tris(t, lo, hi, count_visit, &n), 0);
    GR_CHECK_EQ(gr_octree_segment_tris(t, lo, hi, count_visit, &n), 0);
    GR_CHECK_EQ(n, 0);
    gr_octree_free(ctx, t);
    GR_CHECK_OK(ctx, gr_octree_build_points(ctx, NULL, 0, &t));
    GR_CHECK_EQ(gr_octree_knn_points(t, p, 4, idx, dist), 0);
    /* a points tree answers no triangle query */
    GR_CHECK_EQ(gr_octree_nearest_tri(t, p, NULL, &d), -1);
    GR_CHECK_EQ(gr_octree_segment_tris(t, lo, hi, count_visit, &n), GR_EINVAL);
    gr_octree_free(ctx, t);
    gr_ctx_destroy(ctx);
}

/* ---- box ---- */

typedef struct mark {
    int32_t *count;
    int32_t stop_after, seen;
} mark;

static int mark_visit(void *user, int32_t item)
{
    mark *m = (mark *)user;
    m->count[item]++;
    m->seen++;
    return m->stop_after > 0 && m->seen >= m->stop_after;
}

static void box_of(const double *v, int nv, double lo[3], double hi[3])
{
    int a, k;
    for (a = 0; a < 3; a++) {
        lo[a] = hi[a] = v[a];
        for (k = 1; k < nv; k++) {
            if (v[3 * k + a] < lo[a]) lo[a] = v[3 * k + a];
            if (v[3 * k + a] > hi[a]) hi[a] = v[3 * k + a];
        }
    }
}

static int boxes_meet(const double l1[3], const double h1[3], const double l2[3],
                      const double h2[3])
{
    int a;
    for (a = 0; a < 3; a++)
        if (l1[a] > h2[a] || h1[a] < l2[a])
            return 0;
    return 1;
}

static void test_box_tris_random(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    soup s;
    mark m;
    int q, bad_count = 0, bad_set = 0;
    int32_t i;
    gr_ctx_create(&ctx);
    soup_make(&s, 4000);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    check_structure(t);
    m.count = (int32_t *)calloc((size_t)s.ntri, sizeof(int32_t));
    for (q = 0; q < 300; q++) {
        double lo[3], hi[3], c[3], v[9], tl[3], th[3];
        int a;
        rand_point(c, -0.1, 1.1);
        for (a = 0; a < 3; a++) {
            double h = q % 3 == 0 ? 0.0 : 0.2 * urand(); /* some point boxes */
            lo[a] = c[a] - h;
            hi[a] = c[a] + h;
        }
        if (q % 7 == 0) /* a box whose corner is exactly a node */
            memcpy(lo, s.xyz + 3 * irand(s.nnode), sizeof lo);
        memset(m.count, 0, sizeof(int32_t) * (size_t)s.ntri);
        m.stop_after = 0;
        m.seen = 0;
        GR_CHECK_EQ(gr_octree_box_tris(t, lo, hi, mark_visit, &m), 0);
        for (i = 0; i < s.ntri; i++) {
            int want;
            tri_xyz(&s, i, v);
            box_of(v, 3, tl, th);
            want = boxes_meet(tl, th, lo, hi);
            if (m.count[i] > 1)
                bad_count++;
            if ((m.count[i] > 0) != want)
                bad_set++;
        }
    }
    GR_CHECK_EQ(bad_count, 0);
    GR_CHECK_EQ(bad_set, 0);
    { /* the visitor stops the query */
        double lo[3] = {-1, -1, -1}, hi[3] = {2, 2, 2};
        m.stop_after = 5;
        m.seen = 0;
        GR_CHECK_EQ(gr_octree_box_tris(t, lo, hi, mark_visit, &m), 1);
        GR_CHECK_EQ(m.seen, 5);
    }
    free(m.count);
    gr_octree_free(ctx, t);
    soup_free(&s);
    gr_ctx_destroy(ctx);
}

/* ---- nearest triangle ---- */

static void test_nearest_random(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    soup s;
    int q, bad = 0, badcp = 0;
    gr_ctx_create(&ctx);
    soup_make(&s, 3000);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    for (q = 0; q < 1500; q++) {
        double p[3], cp[3], d, best = HUGE_VAL, v[9], c2[3];
        int32_t i, id;
        if (q % 5 == 0) /* on a vertex */
            memcpy(p, s.xyz + 3 * irand(s.nnode), sizeof p);
        else
            rand_point(p, q % 2 ? -0.5 : 0.0, q % 2 ? 1.5 : 1.0);
        for (i = 0; i < s.ntri; i++) {
            double e;
            tri_xyz(&s, i, v);
            e = gr_closest_point_tri(p, v, c2);
            if (e < best)
                best = e;
        }
        id = gr_octree_nearest_tri(t, p, cp, &d);
        if (id < 0 || d != best)
            bad++;
        if (id >= 0) { /* the reported triangle and point agree */
            double e;
            tri_xyz(&s, id, v);
            e = gr_closest_point_tri(p, v, c2);
            if (e != d || c2[0] != cp[0] || c2[1] != cp[1] || c2[2] != cp[2])
                badcp++;
        }
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK_EQ(badcp, 0);
    gr_octree_free(ctx, t);
    soup_free(&s);
    gr_ctx_destroy(ctx);
}

/* Brute-force nearest: lowest index among the nearest. */
static int32_t nearest_brute(const soup *s, const double p[3], double *dist)
{
    double best = HUGE_VAL, v[9], c2[3];
    int32_t i, id = -1;
    for (i = 0; i < s->ntri; i++) {
        double e;
        tri_xyz(s, i, v);
        e = gr_closest_point_tri(p, v, c2);
        if (e < best)
            best = e, id = i;
    }
    *dist = best;
    return id;
}

/* The soup scaled by 2^k (exact): tiny coordinates (float boxes underflow),
 * huge ones (beyond float range: infinite boxes) and the scaled closest
 * point path; and a gridded sheet whose vertices are shared by six
 * triangles (ties go to the lowest index, as brute force finds). */
static void test_nearest_scaled(void)
{
    static const int ks[] = {-400, -60, 60, 140, 256};
    gr_ctx *ctx;
    gr_octree *t;
    soup s;
    int j, q, bad = 0, badid = 0, badb = 0;
    double bp[3 * 200], bd[200], bcp[3 * 200];
    int32_t bid[200];
    gr_ctx_create(&ctx);
    soup_make(&s, 600);
    for (j = 0; j < (int)(sizeof ks / sizeof *ks); j++) {
        int32_t i;
        for (i = 0; i < 3 * s.nnode; i++)
            s.xyz[i] = ldexp(s.xyz[i], j == 0 ? ks[0] : ks[j] - ks[j - 1]);
        GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
        for (q = 0; q < 200; q++) {
            double *p = bp + 3 * q, d, best;
            int a;
            if (q % 4 == 0)
                memcpy(p, s.xyz + 3 * irand(s.nnode), 3 * sizeof *p);
            else if (q % 4 == 1 && q > 1) /* near the previous point: deep batch starts */
                for (a = 0; a < 3; a++)
                    p[a] = p[a - 3] + ldexp(0.01 * (urand() - 0.5), ks[j]);
            else
                for (a = 0; a < 3; a++)
                    p[a] = ldexp(1.5 * urand() - 0.25, ks[j]);
            (void)nearest_brute(&s, p, &best);
            if (gr_octree_nearest_tri(t, p, NULL, &d) < 0 || d != best)
                bad++;
        }
        /* the same points as a batch: the single answers bit for bit */
        GR_CHECK_OK(ctx, gr_octree_nearest_tris(ctx, t, 200, bp, 1, bid, bcp, bd));
        for (q = 0; q < 200; q++) {
            double c1[3], d1;
            int32_t r = gr_octree_nearest_tri(t, bp + 3 * q, c1, &d1);
            badb += r != bid[q] || !(d1 == bd[q]) || memcmp(c1, bcp + 3 * q, sizeof c1) != 0;
        }
        gr_octree_free(ctx, t);
    }
    soup_free(&s);
    { /* a 40 x 40 sheet, z = x y / 4, two triangles per square */
        int n = 40, a, b;
        s.nnode = (n + 1) * (n + 1);
        s.ntri = 2 * n * n;
        s.xyz = (double *)malloc(sizeof(double) * 3 * (size_t)s.nnode);
        s.tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)s.ntri);
        for (b = 0; b <= n; b++)
            for (a = 0; a <= n; a++) {
                double *x = s.xyz + 3 * (b * (n + 1) + a);
                x[0] = (double)a / n, x[1] = (double)b / n, x[2] = 0.25 * x[0] * x[1];
            }
        for (b = 0; b < n; b++)
            for (a = 0; a < n; a++) {
                int32_t *tr = s.tri + 6 * (b * n + a), v0 = b * (n + 1) + a;
                tr[0] = v0, tr[1] = v0 + 1, tr[2] = v0 + n + 2;
                tr[3] = v0, tr[4] = v0 + n + 2, tr[5] = v0 + n + 1;
            }
        GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
        for (q = 0; q < 1000; q++) {
            double p[3], d, best, o[3];
            int32_t id, want;
            if (q % 2 == 0) /* a vertex: up to six triangles at distance 0 */
                memcpy(p, s.xyz + 3 * irand(s.nnode), sizeof p);
            else
                for (a = 0; a < 3; a++)
                    p[a] = 1.2 * urand() - 0.1;
            want = nearest_brute(&s, p, &best);
            id = gr_octree_nearest_tri(t, p, o, &d);
            if (d != best)
                bad++;
            if (id != want)
                badid++;
        }
        gr_octree_free(ctx, t);
        soup_free(&s);
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK_EQ(badid, 0);
    GR_CHECK_EQ(badb, 0);
    gr_ctx_destroy(ctx);
}

/* The plane and edge bound and the start from a hint: a zig-zag sheet
 * (neighbours meet at 2-6 degree folds, every fourth triangle a sliver),
 * moved to an offset of 1000 (the float supports are coarse there), and
 * query points at 1e-3 .. 1e-15 of the triangle size from the sheet, on
 * edges and on vertices; one query, a batch and a start from a random
 * hint all agree with brute force (distance, id, closest point). */
static void test_nearest_close(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    soup s;
    int n = 24, a, b, q, bad = 0, badid = 0, badhint = 0, badbatch = 0;
    int32_t nq = 600, *bid;
    double *pts, *bd;
    gr_ctx_create(&ctx);
    s.nnode = (n + 1) * (n + 1);
    s.ntri = 2 * n * n;
    s.xyz = (double *)malloc(sizeof(double) * 3 * (size_t)s.nnode);
    s.tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)s.ntri);
    for (b = 0; b <= n; b++)
        for (a = 0; a <= n; a++) {
            double *x = s.xyz + 3 * (b * (n + 1) + a);
            x[0] = 1000.0 + (double)a / n + (b % 4 == 1 ? 0.3 / n : 0.0);
            x[1] = 1000.0 + (double)b / n;
            x[2] = 1000.0 + ((a + b) % 2 ? 0.05 : 0.0) / n * (1 + a % 3);
        }
    for (b = 0; b < n; b++)
        for (a = 0; a < n; a++) {
            int32_t *tr = s.tri + 6 * (b * n + a), v0 = b * (n + 1) + a;
            tr[0] = v0, tr[1] = v0 + 1, tr[2] = v0 + n + 2;
            tr[3] = v0, tr[4] = v0 + n + 2, tr[5] = v0 + n + 1;
        }
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    pts = (double *)malloc(sizeof(double) * 3 * (size_t)nq);
    bd = (double *)malloc(sizeof(double) * (size_t)nq);
    bid = (int32_t *)malloc(sizeof(int32_t) * (size_t)nq);
    for (q = 0; q < nq; q++) {
        double v[9], u = urand(), w = urand(), e[3], f[3], nrm[3], l, off;
        double *p = pts + 3 * q;
        int32_t i = irand(s.ntri);
        tri_xyz(&s, i, v);
        if (q % 5 == 0)
            w = 0.0; /* on an edge */
        if (q % 7 == 0)
            u = w = 0.0; /* on a vertex */
        if (u + w > 1)
            u = 1 - u, w = 1 - w;
        for (a = 0; a < 3; a++) {
            e[a] = v[3 + a] - v[a];
            f[a] = v[6 + a] - v[a];
        }
        nrm[0] = e[1] * f[2] - e[2] * f[1];
        nrm[1] = e[2] * f[0] - e[0] * f[2];
        nrm[2] = e[0] * f[1] - e[1] * f[0];
        l = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        off = (q % 2 ? 1.0 : -1.0) * pow(10.0, -3.0 - (q % 13)) / n;
        for (a = 0; a < 3; a++)
            p[a] = v[a] + u * e[a] + w * f[a] + off * nrm[a] / l;
    }
    for (q = 0; q < nq; q++) {
        double d, best, cp[3], cp2[3], d2;
        int32_t want = nearest_brute(&s, pts + 3 * q, &best), id, id2;
        id = gr_octree_nearest_tri(t, pts + 3 * q, cp, &d);
        if (d != best)
            bad++;
        if (id != want)
            badid++;
        id2 = gr_octree_nearest_tri_from(t, pts + 3 * q, irand(s.ntri), cp2, &d2);
        if (id2 != id || d2 != d || cp2[0] != cp[0] || cp2[1] != cp[1] || cp2[2] != cp[2])
            badhint++;
    }
    GR_CHECK_EQ(gr_octree_nearest_tris(ctx, t, nq, pts, 2, bid, NULL, bd), GR_OK);
    for (q = 0; q < nq; q++) {
        double d;
        if (gr_octree_nearest_tri(t, pts + 3 * q, NULL, &d) != bid[q] || d != bd[q])
            badbatch++;
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK_EQ(badid, 0);
    GR_CHECK_EQ(badhint, 0);
    GR_CHECK_EQ(badbatch, 0);
    free(pts);
    free(bd);
    free(bid);
    gr_octree_free(ctx, t);
    soup_free(&s);
    gr_ctx_destroy(ctx);
}

/* ---- segment ---- */

static void test_segment_random(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    soup s;
    mark m;
    int q, bad_count = 0, bad_set = 0, nhit = 0;
    int32_t i;
    gr_ctx_create(&ctx);
    soup_make(&s, 3000);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    m.count = (int32_t *)calloc((size_t)s.ntri, sizeof(int32_t));
    for (q = 0; q < 400; q++) {
        double p[3], r[3], v[9];
        gr_seg_hit hit;
        rand_point(p, -0.2, 1.2);
        rand_point(r, -0.2, 1.2);
        if (q % 4 == 1) /* from a vertex */
            memcpy(p, s.xyz + 3 * irand(s.nnode), sizeof p);
        if (q % 4 == 2) { /* vertex to vertex: through edges and vertices */
            i = irand(s.ntri);
            memcpy(p, s.xyz + 3 * s.tri[3 * i], sizeof p);
            memcpy(r, s.xyz + 3 * s.tri[3 * i + 1], sizeof r);
        }
        if (q % 4 == 3) /* short segment */
            for (i = 0; i < 3; i++)
                r[i] = p[i] + 0.01 * (urand() - 0.5);
        if (q % 16 == 0) /* a point */
            memcpy(r, p, sizeof r);
        memset(m.count, 0, sizeof(int32_t) * (size_t)s.ntri);
        m.stop_after = 0;
        m.seen = 0;
        GR_CHECK_EQ(gr_octree_segment_tris(t, p, r, mark_visit, &m), 0);
        for (i = 0; i < s.ntri; i++) {
            int want;
            tri_xyz(&s, i, v);
            want = gr_seg_tri(p, r, v, &hit) != GR_SEG_MISS;
            nhit += want;
            if (m.count[i] > 1)
                bad_count++;
            if ((m.count[i] > 0) != want)
                bad_set++;
        }
    }
    GR_CHECK_EQ(bad_count, 0);
    GR_CHECK_EQ(bad_set, 0);
    GR_CHECK(nhit > 100); /* the test meets something */
    free(m.count);
    gr_octree_free(ctx, t);
    soup_free(&s);
    gr_ctx_destroy(ctx);
}

/* ---- points ---- */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* n points in [0,1]^3, a third of them exact duplicates (some of one point
 * repeated many times), on a coarse grid so that ties in distance occur. */
static double *points_make(int32_t n)
{
    double *x = (double *)malloc(sizeof(double) * 3 * (size_t)n);
    int32_t i;
    for (i = 0; i < n; i++) {
        int a;
        if (i > 0 && i % 3 == 0)
            memcpy(x + 3 * i, x + 3 * irand(i), 3 * sizeof *x);
        else if (i % 11 == 0)
            x[3 * i] = x[3 * i + 1] = x[3 * i + 2] = 0.25;
        else
            for (a = 0; a < 3; a++)
                x[3 * i + a] = (double)irand(64) / 64.0;
    }
    return x;
}

static void check_knn(const gr_octree *t, const double *x, int32_t n, const double p[3],
                      int32_t k, double *all, int *bad)
{
    int32_t *idx = (int32_t *)malloc(sizeof(int32_t) * (size_t)(k + 1));
    double *dist = (double *)malloc(sizeof(double) * (size_t)(k + 1));
    int32_t i, m, want = k < n ? k : n;
    for (i = 0; i < n; i++) {
        double dx = x[3 * i] - p[0], dy = x[3 * i + 1] - p[1], dz = x[3 * i + 2] - p[2];
        all[i] = sqrt(dx * dx + dy * dy + dz * dz);
    }
    qsort(all, (size_t)n, sizeof *all, cmp_double);
    m = gr_octree_knn_points(t, p, k, idx, dist);
    if (m != want)
        (*bad)++;
    for (i = 0; i < m && i < want; i++) {
        const double *y = x + 3 * idx[i];
        double dx = y[0] - p[0], dy = y[1] - p[1], dz = y[2] - p[2];
        if (dist[i] != all[i] || dist[i] != sqrt(dx * dx + dy * dy + dz * dz))
            (*bad)++;
        if (i > 0 && idx[i] == idx[i - 1])
            (*bad)++;
    }
    free(idx);
    free(dist);
}

static void test_knn_random(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    int32_t n = 5000;
    double *x = points_make(n), *all = (double *)malloc(sizeof(double) * (size_t)n);
    int q, bad = 0;
    static const int32_t ks[] = {1, 2, 5, 16, 40};
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_octree_build_points(ctx, x, n, &t));
    check_structure(t);
    for (q = 0; q < 500; q++) {
        double p[3];
        if (q % 3 == 0)
            memcpy(p, x + 3 * irand(n), sizeof p);
        else if (q % 3 == 1)
            rand_point(p, -0.5, 1.5);
        else
            p[0] = p[1] = p[2] = 0.25;
        check_knn(t, x, n, p, ks[q % 5], all, &bad);
    }
    GR_CHECK_EQ(bad, 0);
    gr_octree_free(ctx, t);
    /* fewer points than k */
    GR_CHECK_OK(ctx, gr_octree_build_points(ctx, x, 7, &t));
    {
        double p[3] = {0.3, 0.6, 0.1};
        check_knn(t, x, 7, p, 20, all, &bad);
        GR_CHECK_EQ(bad, 0);
    }
    gr_octree_free(ctx, t);
    free(all);
    free(x);
    gr_ctx_destroy(ctx);
}

/* Many identical points: the build stops at the depth cap, in one leaf. */
static void test_identical_points(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    int32_t n = 200000, i, idx[8], bad = 0;
    double *x = (double *)malloc(sizeof(double) * 3 * (size_t)n), dist[8];
    double p[3] = {0.1, 0.2, 0.3}, lo[3], hi[3];
    mark m;
    for (i = 0; i < n; i++) {
        x[3 * i] = 0.1;
        x[3 * i + 1] = 0.2;
        x[3 * i + 2] = i < 3 ? 0.3 + 1e-12 * i : 0.3; /* three nearly equal */
    }
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_octree_build_points(ctx, x, n, &t));
    check_structure(t);
    GR_CHECK(t->nnode < 64);
    GR_CHECK_EQ(gr_octree_knn_points(t, p, 8, idx, dist), 8);
    for (i = 0; i < 8; i++)
        bad += dist[i] != 0.0;
    GR_CHECK_EQ(bad, 0);
    p[2] = 0.3 + 2e-12; /* nearest: point 2 */
    GR_CHECK_EQ(gr_octree_knn_points(t, p, 1, idx, dist), 1);
    GR_CHECK_EQ(idx[0], 2);
    lo[0] = hi[0] = 0.1, lo[1] = hi[1] = 0.2, lo[2] = hi[2] = 0.3;
    m.count = (int32_t *)calloc((size_t)n, sizeof(int32_t));
    m.stop_after = 0;
    m.seen = 0;
    GR_CHECK_EQ(gr_octree_box_tris(t, lo, hi, mark_visit, &m), 0); /* points in a box */
    GR_CHECK_EQ(m.seen, n - 2);
    GR_CHECK_EQ(m.count[1], 0);
    GR_CHECK_EQ(m.count[5], 1);
    free(m.count);
    gr_octree_free(ctx, t);
    /* identical triangles too */
    {
        int32_t *tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)n);
        double q[3] = {1, 1, 1}, d;
        for (i = 0; i < 3 * n; i++)
            tri[i] = i % 3;
        x[3] = 0.5;
        x[7] = 0.9;
        GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, x, tri, n, &t));
        check_structure(t);
        GR_CHECK(gr_octree_nearest_tri(t, q, NULL, &d) >= 0);
        GR_CHECK(d > 0.0 && d < 2.0);
        gr_octree_free(ctx, t);
        free(tri);
    }
    free(x);
    gr_ctx_destroy(ctx);
}

/* Threads are not in C99: check instead that queries leave the tree
 * unchanged bit for bit (no mutable state). */
static void test_read_only(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    soup s;
    size_t nb;
    char *copy;
    int q;
    gr_ctx_create(&ctx);
    soup_make(&s, 2000);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    nb = sizeof(gr_octree_node) * (size_t)t->nnode;
    copy = (char *)malloc(nb + sizeof *t);
    memcpy(copy, t->node, nb);
    memcpy(copy + nb, t, sizeof *t);
    for (q = 0; q < 100; q++) {
        double p[3], r[3], d;
        int n = 0;
        rand_point(p, 0, 1);
        rand_point(r, 0, 1);
        (void)gr_octree_nearest_tri(t, p, NULL, &d);
        (void)gr_octree_box_tris(t, p, p, count_visit, &n);
        (void)gr_octree_segment_tris(t, p, r, count_visit, &n);
    }
    GR_CHECK(memcmp(copy, t->node, nb) == 0);
    GR_CHECK(memcmp(copy + nb, t, sizeof *t) == 0);
    free(copy);
    gr_octree_free(ctx, t);
    soup_free(&s);
    gr_ctx_destroy(ctx);
}

/* Allocation failure at each call of a build leaks nothing and fails
 * cleanly. */
/* ---- batches ---- */

/* gr_morton_order is a permutation, non-finite points last, and sorted
 * keys put near points near each other (a coarse check: consecutive
 * points of a jittered grid are mostly one cell apart). */
static void test_morton_order(void)
{
    gr_ctx *ctx;
    int32_t n = 3000, i, *order, far = 0;
    double *p = (double *)malloc(sizeof(double) * 3 * (size_t)n);
    char *seen = (char *)calloc((size_t)n, 1);
    order = (int32_t *)malloc(sizeof(int32_t) * (size_t)n);
    GR_CHECK_EQ(gr_ctx_create(&ctx), GR_OK);
    for (i = 0; i < n; i++)
        rand_point(p + 3 * i, -1.0, 1.0);
    p[3 * 17 + 1] = NAN;
    p[3 * 99] = HUGE_VAL;
    memcpy(p + 3 * 5, p + 3 * 6, 3 * sizeof *p); /* a duplicate */
    GR_CHECK_EQ(gr_morton_order(ctx, p, n, order), GR_OK);
    for (i = 0; i < n; i++) {
        GR_CHECK(order[i] >= 0 && order[i] < n && !seen[order[i]]);
        if (order[i] >= 0 && order[i] < n)
            seen[order[i]] = 1;
    }
    GR_CHECK((order[n - 2] == 17 && order[n - 1] == 99) || (order[n - 2] == 99 && order[n - 1] == 17));
    for (i = 1; i < n - 2; i++) {
        const double *a = p + 3 * order[i - 1], *b = p + 3 * order[i];
        double d2 = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                    (a[2] - b[2]) * (a[2] - b[2]);
        far += d2 > 0.25; /* random pairs: about 60% that far apart */
    }
    GR_CHECK(far < n / 20);
    GR_CHECK_EQ(gr_morton_order(ctx, p, 0, order), GR_OK);
    { /* on a coarse grid: a permutation, ties in a cell by index, the same
       * cells in the same order as the fine order's */
        int32_t *o2 = (int32_t *)malloc(sizeof(int32_t) * (size_t)n), bad = 0, lv;
        for (lv = 1; lv <= 21; lv += 10) {
            memset(seen, 0, (size_t)n);
            GR_CHECK_EQ(gr_morton_order_levels(ctx, p, n, lv, o2), GR_OK);
            for (i = 0; i < n; i++) {
                bad += !(o2[i] >= 0 && o2[i] < n) || seen[o2[i]];
                if (o2[i] >= 0 && o2[i] < n)
                    seen[o2[i]] = 1;
            }
            GR_CHECK((o2[n - 2] == 17 && o2[n - 1] == 99) || (o2[n - 2] == 99 && o2[n - 1] == 17));
            if (lv == 21)
                bad += memcmp(o2, order, sizeof(int32_t) * (size_t)n) != 0;
        }
        GR_CHECK_EQ(gr_morton_order(ctx, p, n, order), GR_OK);
        GR_CHECK_EQ(gr_morton_order_levels(ctx, p, n, 1, o2), GR_OK); /* octants */
        {
            double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, side = 0.0;
            int a, oc[2];
            for (a = 0; a < 3; a++) { /* the finite points' cube, as gr_morton_order */
                double hi = -HUGE_VAL;
                for (i = 0; i < n; i++)
                    if (i != 17 && i != 99) {
                        lo[a] = p[3 * i + a] < lo[a] ? p[3 * i + a] : lo[a];
                        hi = p[3 * i + a] > hi ? p[3 * i + a] : hi;
                    }
                side = hi - lo[a] > side ? hi - lo[a] : side;
            }
            for (i = 1; i < n - 2; i++) {
                int e;
                for (e = 0; e < 2; e++) {
                    const double *x = p + 3 * o2[i - 1 + e];
                    oc[e] = 0;
                    for (a = 0; a < 3; a++)
                        oc[e] = oc[e] << 1 | ((x[a] - lo[a]) * (ldexp(1.0, 21) / side) >= 0x1p20);
                }
                bad += oc[0] > oc[1] || (oc[0] == oc[1] && o2[i - 1] > o2[i]);
            }
        }
        GR_CHECK_EQ(bad, 0);
        free(o2);
    }
    gr_ctx_destroy(ctx);
    free(p);
    free(seen);
    free(order);
}

/* Batches answer exactly as single queries, for 1, 2 and all threads,
 * with NaN points among them; bad arguments are refused. */
static void test_batches(void)
{
    gr_ctx *ctx;
    soup s;
    gr_octree *t, *pt;
    int32_t n = 5000, i, *id = (int32_t *)malloc(sizeof(int32_t) * 5000);
    double *p = (double *)malloc(sizeof(double) * 3 * 5000);
    double *cp = (double *)malloc(sizeof(double) * 3 * 5000);
    double *d = (double *)malloc(sizeof(double) * 5000);
    double *w = (double *)malloc(sizeof(double) * 5000);
    int th, bad;
    GR_CHECK_EQ(gr_ctx_create(&ctx), GR_OK);
    soup_make(&s, 1500);
    GR_CHECK_EQ(gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t), GR_OK);
    for (i = 0; i < n; i++)
        rand_point(p + 3 * i, -0.2, 1.2);
    p[3 * 7 + 2] = NAN;
    for (th = 0; th <= 2; th++) {
        GR_CHECK_EQ(gr_octree_nearest_tris(ctx, t, n, p, th, id, cp, d), GR_OK);
        GR_CHECK_EQ(gr_winding_numbers(ctx, t, n, p, th, w), GR_OK);
        bad = 0;
        for (i = 0; i < n; i++) {
            double c1[3], d1, w1 = gr_winding_number(t, p + 3 * i);
            int32_t r = gr_octree_nearest_tri(t, p + 3 * i, c1, &d1);
            if (r != id[i] || !(d1 == d[i]) ||
                (r >= 0 && memcmp(c1, cp + 3 * i, sizeof c1) != 0))
                bad++;
            if (!(w1 == w[i]) && !(w1 != w1 && w[i] != w[i]))
                bad++;
        }
        GR_CHECK_EQ(bad, 0);
    }
    GR_CHECK_EQ(id[7], -1);
    GR_CHECK_EQ(gr_octree_nearest_tris(ctx, t, n, p, 2, NULL, NULL, d), GR_OK); /* outputs optional */
    GR_CHECK_EQ(gr_octree_nearest_tris(ctx, t, 0, NULL, 2, NULL, NULL, NULL), GR_OK);
    GR_CHECK_EQ(gr_octree_nearest_tris(ctx, NULL, n, p, 2, id, NULL, NULL), GR_EINVAL);
    GR_CHECK_EQ(gr_winding_numbers(ctx, t, n, p, 2, NULL), GR_EINVAL);
    GR_CHECK_EQ(gr_octree_build_points(ctx, s.xyz, s.nnode, &pt), GR_OK);
    GR_CHECK_EQ(gr_octree_nearest_tris(ctx, pt, n, p, 1, id, NULL, NULL), GR_EINVAL);
    gr_octree_free(ctx, pt);
    gr_octree_free(ctx, t);
    soup_free(&s);
    gr_ctx_destroy(ctx);
    free(id);
    free(p);
    free(cp);
    free(d);
    free(w);
}

/* A gridded unit sphere (6 n^2 quads split in two), with extra triangles
 * appended: repeats of existing ones, zero-area ones (a repeated vertex)
 * and a few large ones that stay high in the tree. */
static void sphere_soup(soup *s, int n, int nrep, int nzero, int nbig)
{
    static const double f[6][9] = {
        {0, 0, 0, 0, 0, 1, 0, 1, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1},
        {0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 1, 0, 0, 0, 1, 1, 0, 0},
        {0, 0, 0, 0, 1, 0, 1, 0, 0}, {0, 0, 1, 1, 0, 0, 0, 1, 0}};
    int32_t m = n + 1, nn = 0, nt = 0, base, k;
    int face, i, j, a;
    s->xyz = (double *)malloc(sizeof(double) * 3 * (size_t)(6 * m * m));
    s->tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)(12 * n * n + nrep + nzero + nbig));
    for (face = 0; face < 6; face++) {
        base = nn;
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                double *x = s->xyz + 3 * nn++, r;
                for (a = 0; a < 3; a++)
                    x[a] = 2.0 * (f[face][a] + f[face][3 + a] * i / n + f[face][6 + a] * j / n) - 1.0;
                r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
                for (a = 0; a < 3; a++)
                    x[a] = x[a] / r * (1.0 + 0.05 * sin(3.0 * x[a]));
            }
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t p00 = base + j * m + i, *tr = s->tri + 3 * nt;
                tr[0] = p00, tr[1] = p00 + 1, tr[2] = p00 + m + 1;
                tr[3] = p00, tr[4] = p00 + m + 1, tr[5] = p00 + m;
                nt += 2;
            }
    }
    for (k = 0; k < nrep + nzero + nbig; k++, nt++) {
        int32_t *tr = s->tri + 3 * nt, src = irand(12 * n * n);
        if (k < nrep) {
            memcpy(tr, s->tri + 3 * src, 3 * sizeof *tr);
        } else if (k < nrep + nzero) {
            tr[0] = tr[1] = s->tri[3 * src];
            tr[2] = s->tri[3 * src + 2];
        } else {
            tr[0] = irand(nn), tr[1] = irand(nn), tr[2] = irand(nn);
        }
    }
    s->nnode = nn;
    s->ntri = nt;
}

/* Every free box (octree.h) misses every item outside its node's subtree;
 * returns how many nodes below the root have a non-empty one. */
static int32_t check_free_boxes(const gr_octree *t)
{
    int32_t i, k, nfree = 0, bad = 0;
    int a;
    for (i = 0; i < t->nnode; i++) {
        const struct gr_octree_free *f = &t->qf[i];
        if (!(f->lo[0] < f->hi[0] && f->lo[1] < f->hi[1] && f->lo[2] < f->hi[2]))
            continue;
        nfree += i > 0;
        GR_CHECK_EQ(f->end, t->node[i].end);
        for (k = 0; k < t->nitem; k++) {
            double v[9], lo[3], hi[3];
            int apart = 0;
            if (k >= t->node[i].begin && k < t->node[i].end)
                continue;
            gr_octree_tri_xyz(t, t->item[k], v);
            box_of(v, 3, lo, hi);
            for (a = 0; a < 3; a++)
                apart |= hi[a] <= (double)f->lo[a] || lo[a] >= (double)f->hi[a];
            bad += !apart;
        }
    }
    GR_CHECK_EQ(bad, 0);
    return nfree;
}

/* A batch starts each query at the deepest node whose free box holds its
 * ball of candidates: dense queries near a surface (with repeated points,
 * repeated and zero-area triangles, big triangles high in the tree) give
 * the single queries' answers bit for bit, and brute force's; the free
 * boxes are valid and some balls do fit below the root. */
static void test_batch_free_start(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    soup s;
    int32_t nq = gr_test_quick() ? 4000 : 20000, q, *id, nfit = 0, i;
    int32_t bad = 0, badb = 0, th;
    double *p, *d, *cp;
    gr_ctx_create(&ctx);
    sphere_soup(&s, gr_test_quick() ? 12 : 20, 200, 100, 6);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    GR_CHECK(check_free_boxes(t) > 10);
    p = (double *)malloc(sizeof(double) * 3 * (size_t)nq);
    d = (double *)malloc(sizeof(double) * (size_t)nq);
    cp = (double *)malloc(sizeof(double) * 3 * (size_t)nq);
    id = (int32_t *)malloc(sizeof(int32_t) * (size_t)nq);
    for (q = 0; q < nq; q++) {
        double v[9], u = urand(), w = urand(), off = 0.04 * (urand() - 0.5);
        int a;
        if (q % 9 == 1) { /* the previous point again */
            memcpy(p + 3 * q, p + 3 * (q - 1), 3 * sizeof *p);
            continue;
        }
        tri_xyz(&s, irand(s.ntri), v);
        if (u + w > 1)
            u = 1 - u, w = 1 - w;
        for (a = 0; a < 3; a++)
            p[3 * q + a] = (v[a] + u * (v[3 + a] - v[a]) + w * (v[6 + a] - v[a])) * (1 + off);
    }
    for (th = 1; th <= 2; th++) {
        GR_CHECK_OK(ctx, gr_octree_nearest_tris(ctx, t, nq, p, th, id, cp, d));
        for (q = 0; q < nq; q++) {
            double c1[3], d1;
            int32_t r = gr_octree_nearest_tri(t, p + 3 * q, c1, &d1);
            badb += r != id[q] || !(d1 == d[q]) || memcmp(c1, cp + 3 * q, sizeof c1) != 0;
        }
    }
    for (q = 0; q < nq; q += 20) {
        double best;
        (void)nearest_brute(&s, p + 3 * q, &best);
        bad += !(best == d[q]);
    }
    for (q = 0; q < nq; q += 10) /* balls of the final answers that fit below the root */
        for (i = 1; i < t->nnode; i++) {
            const struct gr_octree_free *f = &t->qf[i];
            const double *x = p + 3 * q;
            int a, in = 1;
            for (a = 0; a < 3; a++)
                in &= x[a] - d[q] > (double)f->lo[a] && x[a] + d[q] < (double)f->hi[a];
            if (in) {
                nfit++;
                break;
            }
        }
    GR_CHECK_EQ(badb, 0);
    GR_CHECK_EQ(bad, 0);
    GR_CHECK(nfit * 20 > nq / 10); /* 16% on this sphere */
    free(p);
    free(d);
    free(cp);
    free(id);
    gr_octree_free(ctx, t);
    soup_free(&s);
    gr_ctx_destroy(ctx);
}

static long fail_at, calls, live;
static void *failing_realloc(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        if (ptr)
            live--;
        free(ptr);
        return NULL;
    }
    if (++calls == fail_at)
        return NULL;
    if (!ptr)
        live++;
    return realloc(ptr, size);
}

static void test_alloc_failure(void)
{
    soup s;
    long k, n;
    gr_ctx *ctx;
    gr_octree *t;
    soup_make(&s, 500);
    fail_at = -1;
    calls = 0;
    gr_ctx_create_with(&ctx, failing_realloc, NULL);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    gr_octree_free(ctx, t);
    gr_ctx_destroy(ctx);
    n = calls;
    for (k = 2; k <= n; k++) {
        int rc;
        fail_at = k;
        calls = 0;
        live = 0;
        gr_ctx_create_with(&ctx, failing_realloc, NULL);
        t = NULL;
        rc = gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t);
        if (rc == GR_OK)
            gr_octree_free(ctx, t); /* a failed shrink is harmless */
        else
            GR_CHECK_EQ(rc, GR_ENOMEM);
        GR_CHECK_EQ(live, 1); /* only the context */
        gr_ctx_destroy(ctx);
    }
    soup_free(&s);
}

int main(void)
{
    GR_RUN(test_bad_input);
    GR_RUN(test_empty);
    GR_RUN(test_box_tris_random);
    GR_RUN(test_nearest_random);
    GR_RUN(test_nearest_scaled);
    GR_RUN(test_nearest_close);
    GR_RUN(test_segment_random);
    GR_RUN(test_knn_random);
    GR_RUN(test_identical_points);
    GR_RUN(test_read_only);
    GR_RUN(test_morton_order);
    GR_RUN(test_batches);
    GR_RUN(test_batch_free_start);
    GR_RUN(test_alloc_failure);
    return gr_test_end("test_octree");
}
