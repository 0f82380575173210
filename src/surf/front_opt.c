/* front_opt.c - after the front has closed: swaps toward the Delaunay
 * property (when the smallest angle improves, never across a ridge or a
 * patch border, never folding) and tangential smoothing of the nodes
 * inside the patches (to the area-weighted centroid of their ring, then
 * projected onto the background patch; accepted when the ring's worst
 * quality does not drop below min(old, 0.8) and no facet turns over:
 * trimesh's 0.5 let nodes beside finely spaced ridge nodes be pulled out
 * into tall triangles, ilmatar-wing 17.6 deg against 25.0 with 0.8).
 * Ridge nodes keep the positions the ridge distribution gave them
 * (Vinokur's stretching or the ridge table); corners never move.
 *
 * The same operations as trimesh.c's polishing sweeps, on the front's
 * mesh: trimesh keeps its mesh and these functions private. */
#include "surf/front_int.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"

typedef struct fr_opt {
    fr_mesh *m;
    int32_t nt;
    int32_t *T;    /* 4 per triangle (compacted copy of m->tri) */
    int32_t *adj;  /* 3 per triangle: side across, -1 open */
    uint8_t *rf;   /* 3 per triangle: side is a ridge or a border */
    int32_t *vtri; /* per node: one triangle, -1 none */
    uint8_t *calm; /* per node: smoothing would not move it until its
                      ring changes */
    gr_vec fan;
} fr_opt;

static void fr_o_sub(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}

static double fr_o_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void fr_o_normal(const double *a, const double *b, const double *c, double *n)
{
    double u[3], w[3];
    fr_o_sub(b, a, u);
    fr_o_sub(c, a, w);
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
}

static int fr_o_same(const double *n, const double *o, double cosmin)
{
    double nn = fr_o_dot(n, n), oo = fr_o_dot(o, o);
    return nn > 0 && oo > 0 && fr_o_dot(n, o) > cosmin * sqrt(nn * oo);
}

static double fr_o_min_angle(const double *a, const double *b, const double *c)
{
    const double *p[3] = {a, b, c};
    double best = 4.0;
    int k;
    for (k = 0; k < 3; k++) {
        double u[3], w[3], n[3], ang;
        fr_o_sub(p[(k + 1) % 3], p[k], u);
        fr_o_sub(p[(k + 2) % 3], p[k], w);
        n[0] = u[1] * w[2] - u[2] * w[1];
        n[1] = u[2] * w[0] - u[0] * w[2];
        n[2] = u[0] * w[1] - u[1] * w[0];
        ang = atan2(sqrt(fr_o_dot(n, n)), fr_o_dot(u, w));
        if (ang < best)
            best = ang;
    }
    return best;
}

#define FR_X(o, v) (FR_N((o)->m, v)->x)

static int fr_o_local(const int32_t *T, int32_t v)
{
    return T[0] == v ? 0 : T[1] == v ? 1 : T[2] == v ? 2 : -1;
}

/* ---- topology ---- */

static int fr_o_build(fr_opt *o)
{
    fr_mesh *m = o->m;
    gr_ctx *ctx = m->ctx;
    int32_t nt0 = FR_NT(m), t, nv = (int32_t)m->node.n;
    gr_hash h;
    int rc, k;
    o->T = (int32_t *)gr_alloc(ctx, 4 * (size_t)nt0 + 4, sizeof(int32_t));
    o->adj = (int32_t *)gr_alloc(ctx, 3 * (size_t)nt0 + 3, sizeof(int32_t));
    o->rf = (uint8_t *)gr_calloc(ctx, 3 * (size_t)nt0 + 3, 1);
    o->vtri = (int32_t *)gr_alloc(ctx, (size_t)nv + 1, sizeof(int32_t));
    o->calm = (uint8_t *)gr_calloc(ctx, (size_t)nv + 1, 1);
    if (!o->T || !o->adj || !o->rf || !o->vtri || !o->calm)
        return GR_ENOMEM;
    for (t = 0; t < nv; t++)
        o->vtri[t] = -1;
    o->nt = 0;
    for (t = 0; t < nt0; t++)
        if (FR_T(m, t)[0] >= 0)
            memcpy(o->T + 4 * o->nt++, FR_T(m, t), 4 * sizeof(int32_t));
    GR_TRY(gr_hash_init(ctx, &h, 2, 3 * (size_t)o->nt + 1));
    rc = GR_OK;
    for (t = 0; t < o->nt && rc == GR_OK; t++)
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            int32_t e[2] = {o->T[4 * t + k], o->T[4 * t + (k + 1) % 3]}, old, s = 3 * t + k;
            o->vtri[e[0]] = t;
            o->adj[s] = -1;
            rc = gr_hash_put(ctx, &h, e, s, &old);
            if (rc == GR_OK && old >= 0) {
                if (o->adj[old] < 0) {
                    o->adj[old] = s;
                    o->adj[s] = old;
                }
                if (o->T[4 * t + 3] != o->T[4 * (old / 3) + 3])
                    o->rf[s] = o->rf[old] = 1;
            }
            if (rc == GR_OK && gr_hash_get(&m->ridge, e) >= 0)
                o->rf[s] = 1;
        }
    for (t = 0; t < 3 * o->nt; t++)
        if (o->adj[t] < 0)
            o->rf[t] = 1;
    gr_hash_free(ctx, &h);
    return rc;
}

/* Triangles around v into o->fan (walking order); -1 if v is not on one
 * fan (open fans are walked both ways). */
static int32_t fr_o_fan(fr_opt *o, int32_t v)
{
    int32_t t0 = o->vtri[v], t = t0, guard = o->nt;
    o->fan.n = 0;
    if (t0 < 0)
        return -1;
    for (;;) {
        int i = fr_o_local(o->T + 4 * t, v);
        int32_t s;
        if (i < 0 || --guard < 0 || gr_vec_push_i32(o->m->ctx, &o->fan, t) != GR_OK)
            return -1;
        s = o->adj[3 * t + (i + 2) % 3];
        if (s < 0)
            return -1; /* open fan: leave the node alone */
        t = s / 3;
        if (t == t0)
            return (int32_t)o->fan.n;
    }
}

/* ---- swaps ---- */

static int fr_o_flip_wanted(const double *pa, const double *pb, const double *pc,
                            const double *pd)
{
    double n0[3], n1[3], m0[3], m1[3], u[3], w[3], cc, cd;
    fr_o_sub(pa, pc, u);
    fr_o_sub(pb, pc, w);
    fr_o_normal(pc, pa, pb, n0);
    cc = fr_o_dot(u, w) / sqrt(fr_o_dot(n0, n0) + 1e-300);
    fr_o_sub(pa, pd, u);
    fr_o_sub(pb, pd, w);
    fr_o_normal(pd, pa, pb, n1);
    cd = fr_o_dot(u, w) / sqrt(fr_o_dot(n1, n1) + 1e-300);
    if (cc + cd >= 0)
        return 0; /* angles at c and d sum below pi: Delaunay already */
    if (!(fmin(fr_o_min_angle(pa, pd, pc), fr_o_min_angle(pd, pb, pc)) >
          fmin(fr_o_min_angle(pa, pb, pc), fr_o_min_angle(pb, pa, pd))))
        return 0;
    fr_o_normal(pa, pb, pc, n0);
    fr_o_normal(pb, pa, pd, n1);
    fr_o_normal(pa, pd, pc, m0);
    fr_o_normal(pd, pb, pc, m1);
    return fr_o_same(m0, n0, 0.0) && fr_o_same(m0, n1, 0.0) && fr_o_same(m1, n0, 0.0) &&
           fr_o_same(m1, n1, 0.0) && fr_o_same(m0, m1, 0.5);
}

static void fr_o_glue(fr_opt *o, int32_t s, int32_t x, uint8_t r)
{
    if (s >= 0) {
        o->adj[s] = x;
        o->rf[s] = r;
    }
    if (x >= 0) {
        o->adj[x] = s;
        o->rf[x] = r;
    }
}

/* Swap side k of t (a -> b) with the triangle u across (b a d):
 *
 *          c               c
 *         / \             /|\
 *        / t \           / | \      t = (a d c)
 *       a-----b   ->    a  |  b
 *        \ u /           \ | /      u = (d b c)
 *         \ /             \|/
 *          d               d
 */
static void fr_o_flip(fr_opt *o, int32_t t, int k)
{
    int32_t *T = o->T + 4 * t, a = T[k], b = T[(k + 1) % 3], c = T[(k + 2) % 3];
    int32_t s = o->adj[3 * t + k], u = s / 3, j = s % 3, *U = o->T + 4 * u, d = U[(j + 2) % 3];
    int32_t s_bc = o->adj[3 * t + (k + 1) % 3], s_ca = o->adj[3 * t + (k + 2) % 3];
    int32_t s_ad = o->adj[3 * u + (j + 1) % 3], s_db = o->adj[3 * u + (j + 2) % 3];
    uint8_t r_bc = o->rf[3 * t + (k + 1) % 3], r_ca = o->rf[3 * t + (k + 2) % 3];
    uint8_t r_ad = o->rf[3 * u + (j + 1) % 3], r_db = o->rf[3 * u + (j + 2) % 3];
    T[0] = a;
    T[1] = d;
    T[2] = c;
    U[0] = d;
    U[1] = b;
    U[2] = c;
    fr_o_glue(o, 3 * t, s_ad, r_ad);
    fr_o_glue(o, 3 * t + 1, 3 * u + 2, 0);
    fr_o_glue(o, 3 * t + 2, s_ca, r_ca);
    fr_o_glue(o, 3 * u, s_db, r_db);
    fr_o_glue(o, 3 * u + 1, s_bc, r_bc);
    o->vtri[a] = o->vtri[c] = o->vtri[d] = t;
    o->vtri[b] = u;
    o->calm[a] = o->calm[b] = o->calm[c] = o->calm[d] = 0;
}

/* Let every node of the fan in o->fan (n triangles) be smoothed again. */
static void fr_o_wake(fr_opt *o, int32_t n)
{
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *T = o->T + 4 * GR_VEC_AT(&o->fan, int32_t, i);
        o->calm[T[0]] = o->calm[T[1]] = o->calm[T[2]] = 0;
    }
}

/* Is there an edge c-d?  (Walks c's fan; unknown counts as yes.) */
static int fr_o_adjacent(fr_opt *o, int32_t c, int32_t d)
{
    int32_t n = fr_o_fan(o, c), i;
    if (n < 0)
        return 1;
    for (i = 0; i < n; i++)
        if (fr_o_local(o->T + 4 * GR_VEC_AT(&o->fan, int32_t, i), d) >= 0)
            return 1;
    return 0;
}

static int32_t fr_o_flip_pass(fr_opt *o)
{
    int32_t t, count = 0;
    for (t = 0; t < o->nt; t++) {
        int k;
        for (k = 0; k < 3; k++) {
            const int32_t *T = o->T + 4 * t, *U;
            int32_t s = o->adj[3 * t + k], c = T[(k + 2) % 3], d;
            if (s < 0 || o->rf[3 * t + k])
                continue;
            U = o->T + 4 * (s / 3);
            d = U[(s % 3 + 2) % 3];
            if (c == d ||
                !fr_o_flip_wanted(FR_X(o, T[k]), FR_X(o, T[(k + 1) % 3]), FR_X(o, c),
                                  FR_X(o, d)) ||
                fr_o_adjacent(o, c, d))
                continue;
            fr_o_flip(o, t, k);
            count++;
        }
    }
    return count;
}

/* ---- smoothing ---- */

/* Worst quality of v's fan with v at xv; 0 when a triangle turns by more
 * than 60 degrees from its normal in oldn. */
static double fr_o_ring_quality(const fr_opt *o, int32_t v, int32_t n, const double *xv,
                                const double *oldn)
{
    double qmin = 1.0;
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *T = o->T + 4 * GR_VEC_AT(&o->fan, int32_t, i);
        const double *p[3];
        double nrm[3], q;
        int k;
        for (k = 0; k < 3; k++)
            p[k] = T[k] == v ? xv : FR_X(o, T[k]);
        fr_o_normal(p[0], p[1], p[2], nrm);
        if (!fr_o_same(nrm, oldn + 3 * i, 0.5))
            return 0.0;
        q = gr_tri_quality(p[0], p[1], p[2]);
        if (q < qmin)
            qmin = q;
    }
    return qmin;
}

static int fr_o_smooth_node(fr_opt *o, int32_t v, int32_t n, double *oldn)
{
    fr_node *nd = FR_N(o->m, v);
    double g[3] = {0, 0, 0}, ns[3] = {0, 0, 0}, area = 0, d[3], dn, qold = 1, nl;
    int32_t i, patch = o->T[4 * GR_VEC_AT(&o->fan, int32_t, 0) + 3];
    int k, step;
    for (i = 0; i < n; i++) {
        const int32_t *T = o->T + 4 * GR_VEC_AT(&o->fan, int32_t, i);
        const double *a = FR_X(o, T[0]), *b = FR_X(o, T[1]), *c = FR_X(o, T[2]);
        double *nrm = oldn + 3 * i, A, q;
        fr_o_normal(a, b, c, nrm);
        A = 0.5 * sqrt(fr_o_dot(nrm, nrm));
        q = gr_tri_quality(a, b, c);
        if (q < qold)
            qold = q;
        for (k = 0; k < 3; k++) {
            g[k] += A * (a[k] + b[k] + c[k]) / 3.0;
            ns[k] += nrm[k];
        }
        area += A;
    }
    nl = sqrt(fr_o_dot(ns, ns));
    if (!(area > 0) || !(nl > 0))
        return 0;
    for (k = 0; k < 3; k++) {
        g[k] /= area;
        ns[k] /= nl;
    }
    fr_o_sub(g, nd->x, d);
    dn = fr_o_dot(d, ns);
    for (k = 0; k < 3; k++)
        d[k] -= dn * ns[k];
    if (fr_o_dot(d, d) < 1e-8 * nd->h * nd->h)
        return 0;
    for (step = 0; step < 3; step++) {
        double f = step == 0 ? 1.0 : step == 1 ? 0.5 : 0.25, x[3], p[3], qnew;
        int32_t bt;
        for (k = 0; k < 3; k++)
            x[k] = nd->x[k] + f * d[k];
        bt = gr_bg_project_near(o->m->bg, patch, nd->bgtri, x, p);
        if (bt < 0)
            return 0;
        qnew = fr_o_ring_quality(o, v, n, p, oldn);
        if (qnew > 0 && (qnew >= qold || qnew >= 0.8)) {
            int moved = sqrt((p[0] - nd->x[0]) * (p[0] - nd->x[0]) +
                             (p[1] - nd->x[1]) * (p[1] - nd->x[1]) +
                             (p[2] - nd->x[2]) * (p[2] - nd->x[2])) > 0.02 * nd->h;
            memcpy(nd->x, p, sizeof p);
            nd->bgtri = bt;
            nd->h = gr_sizef_at(o->m->sf, o->m->bg, bt, p);
            return moved;
        }
    }
    return 0;
}

static int fr_o_smooth_pass(fr_opt *o, int32_t *count)
{
    int32_t v, nv = (int32_t)o->m->node.n;
    gr_vec nrm;
    int rc = GR_OK;
    gr_vec_init(&nrm, 3 * sizeof(double));
    *count = 0;
    for (v = 0; v < nv && rc == GR_OK; v++) {
        int32_t n;
        if (FR_N(o->m, v)->curve != -1 || o->vtri[v] < 0 || o->calm[v])
            continue;
        n = fr_o_fan(o, v);
        if (n <= 0)
            continue;
        rc = gr_vec_reserve(o->m->ctx, &nrm, (size_t)n);
        if (rc != GR_OK)
            break;
        if (fr_o_smooth_node(o, v, n, (double *)nrm.data)) {
            fr_o_wake(o, n);
            (*count)++;
        } else {
            o->calm[v] = 1;
        }
    }
    gr_vec_free(o->m->ctx, &nrm);
    return rc;
}

int gr_front_improve(fr_mesh *m, int32_t iterations)
{
    fr_opt o;
    int32_t it;
    int rc;
    memset(&o, 0, sizeof o);
    o.m = m;
    gr_vec_init(&o.fan, sizeof(int32_t));
    rc = fr_o_build(&o);
    for (it = 0; it < iterations && rc == GR_OK; it++) {
        int32_t nf = fr_o_flip_pass(&o), nm = 0, c = 0;
        rc = fr_o_smooth_pass(&o, &nm);
        if (rc == GR_OK)
            rc = fr_o_smooth_pass(&o, &c);
        gr_log(m->ctx, GR_LOG_DEBUG, "surf front sweep %d: %d swaps, %d moves", (int)it + 1,
               (int)nf, (int)(nm + c));
        if (nf + nm + c == 0)
            break;
    }
    if (rc == GR_OK) { /* the improved triangles replace the front's */
        m->tri.n = 0;
        rc = gr_vec_append(m->ctx, &m->tri, o.T, 4 * (size_t)o.nt);
    }
    gr_free(m->ctx, o.T);
    gr_free(m->ctx, o.adj);
    gr_free(m->ctx, o.rf);
    gr_free(m->ctx, o.vtri);
    gr_free(m->ctx, o.calm);
    gr_vec_free(m->ctx, &o.fan);
    return rc;
}
