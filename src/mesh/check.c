/* check.c - validity and quality of a hybrid mesh or of a surface.
 *
 * Validity, all decided exactly or combinatorially (no tolerance):
 *  - every element positive: all its corner tetrahedra (geom/measure.h) have
 *    gr_orient3d < 0;
 *  - faces matched by node set (adjacency.c, a counting sort on the smallest
 *    node): an interior face has exactly two elements that run through it in
 *    opposite cycles; a boundary face matches exactly one element face and
 *    runs the other way (its normal points into the element); an element
 *    face on no other element needs a boundary face (closed boundary);
 *  - no two nodes with bitwise equal coordinates, no node outside every
 *    element and face; zones used by faces have a type (warning).
 * A mesh without volume elements is checked as a surface: every edge in
 * exactly two faces, run in opposite directions, no zero-area triangle.
 *
 * Quality: per-kind statistics of gr_elem_measure_all (volume, mean ratio,
 * dihedral angles, aspect ratio, equiangle skewness), and the prism stacks
 * standing on wall triangles: first-layer height (distance from the wall
 * triangle's plane to the centroid of the prism's opposite triangle), growth
 * ratio of successive layers (the same height of each prism over the
 * triangle it was entered by), layer counts.
 *
 * The listed offenders are, for each issue, the smallest ids, so the list
 * does not depend on the order of the work; then up to GR_REPORT_LIST_MAX are
 * taken in turn from each issue, fatal issues first.
 *
 * Threads (POSIX, optional): the element pass and the face-group pass are
 * split into two ranges that work on their own accumulators, merged after;
 * nthread = 1 is the plain serial path and gives identical figures apart
 * from rounding in the sums. */
#define _POSIX_C_SOURCE 200809L
#include "mesh/check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/adjacency.h"
#include "mesh/mesh.h"
#include "mesh/pairs.h"
#include "mesh/validate.h"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#if defined(_POSIX_THREADS) && _POSIX_THREADS > 0
#include <pthread.h>
#define CHK_THREADS 1
#endif
#endif
#ifndef CHK_THREADS
#define CHK_THREADS 0
#endif

static const char *const chk_issue_names[GR_ISSUE_COUNT] = {
    "inverted",        "face_same_orient", "face_mismatch",  "face_multi",
    "open_face",       "bface_flipped",    "bface_orphan",   "bface_dup",
    "bface_interior",  "dup_node",         "orphan_node",    "zone_untyped",
    "surf_open_edge",  "surf_multi_edge",  "surf_orient",    "surf_degenerate",
    "surf_crossing",   "surf_overlap"};

const char *gr_check_issue_name(int issue)
{
    return issue >= 0 && issue < GR_ISSUE_COUNT ? chk_issue_names[issue] : "unknown";
}

int gr_check_issue_fatal(int issue, int allow_open)
{
    switch (issue) {
    case GR_ISSUE_BFACE_INTERIOR:
    case GR_ISSUE_ZONE_UNTYPED:
    case GR_ISSUE_SURF_OVERLAP: /* interpenetrating solids: graft mesh joins them */
        return 0;
    case GR_ISSUE_OPEN_FACE:
    case GR_ISSUE_SURF_OPEN_EDGE: /* a half model open in its symmetry plane */
        return !allow_open;
    default:
        return issue >= 0 && issue < GR_ISSUE_COUNT;
    }
}

/* ---- accumulators (one per thread) ---- */

typedef struct chk_list {
    int n;
    gr_check_item it[GR_REPORT_LIST_MAX];
} chk_list;

typedef struct chk_worst_list {
    int n;
    gr_check_worst w[GR_REPORT_LIST_MAX];
} chk_worst_list;

typedef struct chk_acc {
    int64_t issue[GR_ISSUE_COUNT];
    chk_list list[GR_ISSUE_COUNT];
    chk_worst_list worst;
    gr_quality_stats q[4];
    int64_t nint, nbnd;
    int rc;
} chk_acc;

typedef struct chk_zone {
    int32_t tag, type;
} chk_zone;

typedef struct chk_state {
    gr_ctx *ctx;
    const gr_mesh *m;
    int quality;
    int32_t first[4];    /* global id of the first element of each kind */
    chk_zone *zones;     /* sorted by tag */
    int32_t nzone;
    int32_t *plink;      /* 2*npri: prism across triangle face s (0 bottom, 1 top), -1 */
    int8_t *pside;       /* 2*npri: by which of its triangles that prism is entered */
    uint8_t *pwall;      /* 2*npri: bit 0 boundary triangle there, bit 1 its zone is wall */
    gr_faceocc fo;
} chk_state;

static void chk_stats_init(gr_quality_stats *s)
{
    memset(s, 0, sizeof *s);
    s->vol_min = s->quality_min = s->dihedral_min = HUGE_VAL;
    s->vol_max = s->dihedral_max = s->aspect_max = s->skew_max = -HUGE_VAL;
}

static void chk_stats_merge(gr_quality_stats *d, const gr_quality_stats *s)
{
    d->n += s->n;
    d->vol_min = fmin(d->vol_min, s->vol_min);
    d->vol_max = fmax(d->vol_max, s->vol_max);
    d->vol_sum += s->vol_sum;
    d->quality_min = fmin(d->quality_min, s->quality_min);
    d->quality_mean += s->quality_mean;
    d->dihedral_min = fmin(d->dihedral_min, s->dihedral_min);
    d->dihedral_max = fmax(d->dihedral_max, s->dihedral_max);
    d->aspect_max = fmax(d->aspect_max, s->aspect_max);
    d->aspect_mean += s->aspect_mean;
    d->skew_max = fmax(d->skew_max, s->skew_max);
    d->skew_mean += s->skew_mean;
    d->nlow += s->nlow;
    d->nout += s->nout;
}

/* sums become means; an empty set reads all zeros */
static void chk_stats_finish(gr_quality_stats *s)
{
    if (s->n == 0) {
        memset(s, 0, sizeof *s);
        return;
    }
    s->quality_mean /= (double)s->n;
    s->aspect_mean /= (double)s->n;
    s->skew_mean /= (double)s->n;
}

static void chk_acc_init(chk_acc *a)
{
    int k;
    memset(a, 0, sizeof *a);
    for (k = 0; k < 4; k++)
        chk_stats_init(&a->q[k]);
}

static int chk_item_less(const gr_check_item *a, const gr_check_item *b)
{
    if (a->what != b->what)
        return a->what < b->what;
    return a->id < b->id;
}

/* Keep the GR_REPORT_LIST_MAX smallest distinct items of each issue (an
 * element with several bad faces is listed once). */
static void chk_list_add(chk_list *l, const gr_check_item *it)
{
    int i;
    if (l->n == GR_REPORT_LIST_MAX && !chk_item_less(it, &l->it[l->n - 1]))
        return;
    for (i = 0; i < l->n; i++)
        if (l->it[i].what == it->what && l->it[i].id == it->id)
            return;
    if (l->n < GR_REPORT_LIST_MAX)
        l->n++;
    for (i = l->n - 1; i > 0 && chk_item_less(it, &l->it[i - 1]); i--)
        l->it[i] = l->it[i - 1];
    l->it[i] = *it;
}

/* How far an element's angles are from the bad ends: the smaller, the worse. */
static double chk_badness(const gr_check_worst *w)
{
    return fmin(w->angle_min, 180.0 - w->angle_max);
}

static int chk_worst_less(const gr_check_worst *a, const gr_check_worst *b)
{
    double ba = chk_badness(a), bb = chk_badness(b);
    if (ba != bb)
        return ba < bb;
    if (a->what != b->what)
        return a->what < b->what;
    return a->id < b->id;
}

/* Keep the GR_REPORT_LIST_MAX worst, worst first. */
static void chk_worst_add(chk_worst_list *l, const gr_check_worst *w)
{
    int i;
    if (l->n == GR_REPORT_LIST_MAX && !chk_worst_less(w, &l->w[l->n - 1]))
        return;
    if (l->n < GR_REPORT_LIST_MAX)
        l->n++;
    for (i = l->n - 1; i > 0 && chk_worst_less(w, &l->w[i - 1]); i--)
        l->w[i] = l->w[i - 1];
    l->w[i] = *w;
}

static void chk_centroid(const double *xyz, const int32_t *v, int n, double *c)
{
    int i;
    c[0] = c[1] = c[2] = 0;
    for (i = 0; i < n; i++) {
        c[0] += xyz[3 * (size_t)v[i]];
        c[1] += xyz[3 * (size_t)v[i] + 1];
        c[2] += xyz[3 * (size_t)v[i] + 2];
    }
    c[0] /= n;
    c[1] /= n;
    c[2] /= n;
}

static void chk_note(chk_acc *a, int issue, int what, int kind, int64_t id, const double *xyz)
{
    gr_check_item it;
    a->issue[issue]++;
    it.issue = issue;
    it.what = what;
    it.kind = kind;
    it.id = id;
    it.xyz[0] = xyz ? xyz[0] : 0;
    it.xyz[1] = xyz ? xyz[1] : 0;
    it.xyz[2] = xyz ? xyz[2] : 0;
    chk_list_add(&a->list[issue], &it);
}

static void chk_note_elem(const chk_state *S, chk_acc *a, int issue, int kind, int32_t local)
{
    double c[3];
    const int32_t *v = gr_mesh_conn(S->m, kind) + (size_t)local * (size_t)gr_kind_nodes(kind);
    chk_centroid(S->m->xyz, v, gr_kind_nodes(kind), c);
    chk_note(a, issue, GR_ITEM_ELEM, kind, (int64_t)S->first[kind] + local + 1, c);
}

static void chk_note_bface(const chk_state *S, chk_acc *a, int issue, int tri, int32_t i)
{
    double c[3];
    if (tri) {
        chk_centroid(S->m->xyz, S->m->tri + 3 * (size_t)i, 3, c);
        chk_note(a, issue, GR_ITEM_TRI, -1, (int64_t)i + 1, c);
    } else {
        chk_centroid(S->m->xyz, S->m->quad + 4 * (size_t)i, 4, c);
        chk_note(a, issue, GR_ITEM_QUAD, -1, (int64_t)i + 1, c);
    }
}

/* ---- element pass ---- */

/* Count an element (GR_ITEM_ELEM, local index i of its kind) or surface face
 * (GR_ITEM_TRI / GR_ITEM_QUAD, index i) by its angles, and keep it when it
 * is among the worst.  Volume: dihedral angles below 5, outside [10, 160];
 * surface: corner angles below 20 (the count outside goes by quality). */
static void chk_angles_note(const chk_state *S, chk_acc *a, int what, int kind, int32_t i,
                            double amin, double amax)
{
    gr_check_worst w;
    int nn;
    const int32_t *v;
    if (what == GR_ITEM_ELEM) {
        gr_quality_stats *q = &a->q[kind];
        q->nlow += amin < 5.0;
        q->nout += amin < 10.0 || amax > 160.0;
        nn = gr_kind_nodes(kind);
        v = gr_mesh_conn(S->m, kind) + (size_t)i * (size_t)nn;
        w.id = (int64_t)S->first[kind] + i + 1;
    } else {
        a->q[0].nlow += what == GR_ITEM_TRI && amin < 20.0;
        nn = what == GR_ITEM_TRI ? 3 : 4;
        v = (what == GR_ITEM_TRI ? S->m->tri : S->m->quad) + (size_t)i * (size_t)nn;
        w.id = (int64_t)i + 1;
    }
    w.what = what;
    w.kind = what == GR_ITEM_ELEM ? kind : -1;
    w.angle_min = amin;
    w.angle_max = amax;
    if (a->worst.n == GR_REPORT_LIST_MAX && !chk_worst_less(&w, &a->worst.w[a->worst.n - 1]))
        return;
    chk_centroid(S->m->xyz, v, nn, w.xyz);
    chk_worst_add(&a->worst, &w);
}

static void chk_elem_range(const chk_state *S, chk_acc *a, int kind, int32_t lo, int32_t hi)
{
    const gr_mesh *m = S->m;
    const int32_t *conn = gr_mesh_conn(m, kind);
    int nn = gr_kind_nodes(kind);
    gr_quality_stats *q = &a->q[kind];
    int32_t e;
    for (e = lo; e < hi; e++) {
        const int32_t *v = conn + (size_t)e * (size_t)nn;
        gr_elem_meas em;
        if (!gr_elem_positive(kind, m->xyz, v))
            chk_note_elem(S, a, GR_ISSUE_INVERTED, kind, e);
        if (!S->quality)
            continue;
        gr_elem_measure_all(kind, m->xyz, v, &em);
        q->n++;
        if (em.volume < q->vol_min)
            q->vol_min = em.volume;
        if (em.volume > q->vol_max)
            q->vol_max = em.volume;
        q->vol_sum += em.volume;
        if (em.quality < q->quality_min)
            q->quality_min = em.quality;
        q->quality_mean += em.quality;
        if (em.dih_min < q->dihedral_min)
            q->dihedral_min = em.dih_min;
        if (em.dih_max > q->dihedral_max)
            q->dihedral_max = em.dih_max;
        if (em.aspect > q->aspect_max)
            q->aspect_max = em.aspect;
        q->aspect_mean += em.aspect;
        if (em.skew > q->skew_max)
            q->skew_max = em.skew;
        q->skew_mean += em.skew;
        chk_angles_note(S, a, GR_ITEM_ELEM, kind, e, em.dih_min, em.dih_max);
    }
}

/* The global element range [lo, hi) kind by kind. */
static void chk_elems(const chk_state *S, chk_acc *a, int64_t lo, int64_t hi)
{
    int k;
    for (k = GR_TET; k <= GR_HEX; k++) {
        int64_t f = S->first[k], n = gr_mesh_count(S->m, k);
        int64_t l = lo > f ? lo : f, h = hi < f + n ? hi : f + n;
        if (l < h)
            chk_elem_range(S, a, k, (int32_t)(l - f), (int32_t)(h - f));
    }
}

/* ---- face groups ---- */

static int chk_zone_type(const chk_state *S, int32_t tag)
{
    int32_t lo = 0, hi = S->nzone;
    while (lo < hi) {
        int32_t mid = lo + (hi - lo) / 2;
        if (S->zones[mid].tag < tag)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < S->nzone && S->zones[lo].tag == tag ? S->zones[lo].type : -1;
}

static int chk_bface_zone(const chk_state *S, const gr_face_rec *r)
{
    int32_t tag = r->kind == GR_OCC_TRI ? S->m->tri_zone[r->index] : S->m->quad_zone[r->index];
    return chk_zone_type(S, tag);
}

typedef struct chk_group_ctx {
    chk_state *S;
    chk_acc *a;
} chk_group_ctx;

static int chk_group(void *user, const gr_face_rec *r, int n)
{
    chk_group_ctx *g = (chk_group_ctx *)user;
    chk_state *S = g->S;
    chk_acc *a = g->a;
    int ne = 0, i;
    while (ne < n && r[ne].kind <= GR_HEX)
        ne++;
    if (ne >= 3) {
        chk_note_elem(S, a, GR_ISSUE_FACE_MULTI, r[0].kind, r[0].index);
    } else if (ne == 2) {
        int c = gr_face_cycle_cmp(r[0].nv, r[0].v, r[1].v);
        if (c > 0)
            chk_note_elem(S, a, GR_ISSUE_FACE_SAME_ORIENT, r[1].kind, r[1].index);
        else if (c == 0)
            chk_note_elem(S, a, GR_ISSUE_FACE_MISMATCH, r[1].kind, r[1].index);
        else
            a->nint++;
        for (i = 2; i < n; i++) {
            int t = chk_bface_zone(S, &r[i]);
            if (i > 2)
                chk_note_bface(S, a, GR_ISSUE_BFACE_DUP, r[i].kind == GR_OCC_TRI, r[i].index);
            else if (t != GR_BC_INNER_TET && t != GR_BC_INNER_LAYER)
                chk_note_bface(S, a, GR_ISSUE_BFACE_INTERIOR, r[i].kind == GR_OCC_TRI,
                               r[i].index);
        }
        if (r[0].kind == GR_PRI && r[1].kind == GR_PRI && r[0].lface <= 1 && r[1].lface <= 1) {
            S->plink[2 * (size_t)r[0].index + r[0].lface] = r[1].index;
            S->pside[2 * (size_t)r[0].index + r[0].lface] = r[1].lface;
            S->plink[2 * (size_t)r[1].index + r[1].lface] = r[0].index;
            S->pside[2 * (size_t)r[1].index + r[1].lface] = r[0].lface;
        }
    } else if (ne == 1) {
        if (n == 1) {
            chk_note_elem(S, a, GR_ISSUE_OPEN_FACE, r[0].kind, r[0].index);
        } else {
            int c = gr_face_cycle_cmp(r[0].nv, r[0].v, r[1].v);
            if (c < 0) {
                a->nbnd++;
                if (r[0].kind == GR_PRI && r[0].lface <= 1) {
                    int t = chk_bface_zone(S, &r[1]);
                    S->pwall[2 * (size_t)r[0].index + r[0].lface] =
                        (uint8_t)(1 | (t == GR_BC_WALL ? 2 : 0));
                }
            } else {
                chk_note_bface(S, a, c > 0 ? GR_ISSUE_BFACE_FLIPPED : GR_ISSUE_FACE_MISMATCH,
                               r[1].kind == GR_OCC_TRI, r[1].index);
            }
            for (i = 2; i < n; i++)
                chk_note_bface(S, a, GR_ISSUE_BFACE_DUP, r[i].kind == GR_OCC_TRI, r[i].index);
        }
    } else {
        for (i = 0; i < n; i++)
            chk_note_bface(S, a, GR_ISSUE_BFACE_ORPHAN, r[i].kind == GR_OCC_TRI, r[i].index);
    }
    return GR_OK;
}

/* ---- threads ---- */

typedef struct chk_job {
    chk_state *S;
    chk_acc a;
    int what;            /* 0 elements, 1 face groups */
    int64_t lo, hi;
    gr_face_rec *scratch; /* face groups: gr_faceocc_max_bucket records */
} chk_job;

static void chk_job_run(chk_job *j)
{
    if (j->what == 0) {
        chk_elems(j->S, &j->a, j->lo, j->hi);
    } else {
        chk_group_ctx g;
        g.S = j->S;
        g.a = &j->a;
        j->a.rc = gr_faceocc_walk(j->S->m, &j->S->fo, (int32_t)j->lo, (int32_t)j->hi,
                                  j->scratch, chk_group, &g);
    }
}

#if CHK_THREADS
static void *chk_job_thread(void *p)
{
    chk_job_run((chk_job *)p);
    return NULL;
}
#endif

static void chk_acc_merge(chk_acc *d, const chk_acc *s)
{
    int i, k;
    for (i = 0; i < GR_ISSUE_COUNT; i++) {
        d->issue[i] += s->issue[i];
        for (k = 0; k < s->list[i].n; k++)
            chk_list_add(&d->list[i], &s->list[i].it[k]);
    }
    for (k = 0; k < s->worst.n; k++)
        chk_worst_add(&d->worst, &s->worst.w[k]);
    for (k = 0; k < 4; k++)
        chk_stats_merge(&d->q[k], &s->q[k]);
    d->nint += s->nint;
    d->nbnd += s->nbnd;
    if (d->rc == GR_OK)
        d->rc = s->rc;
}

/* Run [0, n) split at `split` (an element or node boundary) as two jobs,
 * on two threads when allowed.  Workers never allocate, log or set the
 * context's message; the caller merges their accumulators. */
static int chk_run(chk_state *S, chk_acc *acc, int what, int64_t n, int64_t split, int nthread)
{
    chk_job j[2];
    int i, nj = nthread > 1 && split > 0 && split < n ? 2 : 1, rc = GR_OK;
    uint32_t mx = what == 1 ? gr_faceocc_max_bucket(&S->fo) : 0;
    for (i = 0; i < 2; i++) {
        j[i].S = S;
        chk_acc_init(&j[i].a);
        j[i].what = what;
        j[i].scratch = NULL;
    }
    for (i = 0; i < nj && what == 1; i++) {
        j[i].scratch = (gr_face_rec *)gr_alloc(S->ctx, mx ? mx : 1, sizeof(gr_face_rec));
        if (!j[i].scratch)
            rc = GR_ENOMEM;
    }
    j[0].lo = 0;
    j[0].hi = nj == 2 ? split : n;
    j[1].lo = split;
    j[1].hi = n;
    if (rc == GR_OK) {
#if CHK_THREADS
        pthread_t t;
        if (nj == 2 && pthread_create(&t, NULL, chk_job_thread, &j[1]) == 0) {
            chk_job_run(&j[0]);
            pthread_join(t, NULL);
        } else
#endif
        {
            chk_job_run(&j[0]);
            if (nj == 2)
                chk_job_run(&j[1]);
        }
        chk_acc_merge(acc, &j[0].a);
        if (nj == 2)
            chk_acc_merge(acc, &j[1].a);
        rc = acc->rc;
    }
    gr_free(S->ctx, j[0].scratch);
    gr_free(S->ctx, j[1].scratch);
    return rc;
}

/* ---- prism stacks ---- */

/* Height of prism p over its triangle s (0 bottom, 1 top): distance from
 * that triangle's plane to the other triangle's centroid. */
static double chk_prism_height(const gr_mesh *m, int32_t p, int s)
{
    const int32_t *v = m->pri + 6 * (size_t)p;
    const double *x = m->xyz;
    const int8_t *f = gr_elem_face_tab[GR_PRI][s], *g = gr_elem_face_tab[GR_PRI][1 - s];
    const double *a = x + 3 * (size_t)v[f[1]], *b = x + 3 * (size_t)v[f[2]],
                 *c = x + 3 * (size_t)v[f[3]];
    double n[3], len, cen[3], d[3];
    int k;
    gr_tri_normal(a, b, c, n);
    len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0))
        return 0;
    for (k = 0; k < 3; k++)
        cen[k] = (x[3 * (size_t)v[g[1]] + k] + x[3 * (size_t)v[g[2]] + k] +
                  x[3 * (size_t)v[g[3]] + k]) / 3.0;
    for (k = 0; k < 3; k++)
        d[k] = cen[k] - a[k];
    return fabs(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / len;
}

static void chk_stacks(const chk_state *S, gr_check_report *rep)
{
    const gr_mesh *m = S->m;
    int32_t p;
    int64_t nh = 0, ng = 0;
    double hsum = 0, gsum = 0;
    int anywall = 0, s;
    uint8_t want;
    for (p = 0; p < m->nzone; p++)
        if (m->zone[p].type == GR_BC_WALL)
            anywall = 1;
    rep->wall_guessed = !anywall;
    want = anywall ? 2 : 1;
    rep->first_height_min = rep->growth_min = HUGE_VAL;
    rep->first_height_max = rep->growth_max = -HUGE_VAL;
    rep->layers_min = INT32_MAX;
    rep->layers_max = 0;
    for (p = 0; p < m->npri; p++)
        for (s = 0; s < 2; s++) {
            int32_t cur = p, layers = 0;
            int in = s;
            double prev = 0;
            if (!(S->pwall[2 * (size_t)p + s] & want))
                continue;
            while (layers < m->npri) {
                double h = chk_prism_height(m, cur, in);
                int32_t nx;
                if (layers == 0) {
                    rep->first_height_min = fmin(rep->first_height_min, h);
                    rep->first_height_max = fmax(rep->first_height_max, h);
                    hsum += h;
                    nh++;
                } else if (prev > 0) {
                    double gr = h / prev;
                    rep->growth_min = fmin(rep->growth_min, gr);
                    rep->growth_max = fmax(rep->growth_max, gr);
                    gsum += gr;
                    ng++;
                }
                prev = h;
                layers++;
                nx = S->plink[2 * (size_t)cur + (1 - in)];
                if (nx < 0)
                    break;
                in = S->pside[2 * (size_t)cur + (1 - in)];
                cur = nx;
            }
            rep->nstack++;
            if (layers < rep->layers_min)
                rep->layers_min = layers;
            if (layers > rep->layers_max)
                rep->layers_max = layers;
        }
    if (nh) {
        rep->first_height_mean = hsum / (double)nh;
    } else {
        rep->first_height_min = rep->first_height_max = 0;
        rep->layers_min = 0;
    }
    if (ng) {
        rep->growth_mean = gsum / (double)ng;
    } else {
        rep->growth_min = rep->growth_max = 0;
    }
}

/* ---- nodes and zones ---- */

static uint64_t chk_coord_hash(const double *x)
{
    uint64_t h = 0x9e3779b97f4a7c15u, b;
    int k;
    for (k = 0; k < 3; k++) {
        memcpy(&b, x + k, sizeof b);
        h ^= b;
        h *= 0xff51afd7ed558ccdu;
        h ^= h >> 31;
    }
    return h;
}

static int chk_dup_nodes(chk_state *S, chk_acc *a)
{
    const gr_mesh *m = S->m;
    size_t cap = 16, mask, s;
    int32_t *slot, i;
    while (cap < 2 * (size_t)m->nnode)
        cap *= 2;
    slot = (int32_t *)gr_alloc(S->ctx, cap, sizeof(int32_t));
    if (!slot)
        return GR_ENOMEM;
    memset(slot, 0xff, cap * sizeof(int32_t));
    mask = cap - 1;
    for (i = 0; i < m->nnode; i++) {
        const double *x = m->xyz + 3 * (size_t)i;
        for (s = (size_t)chk_coord_hash(x) & mask;; s = (s + 1) & mask) {
            if (slot[s] < 0) {
                slot[s] = i;
                break;
            }
            if (memcmp(m->xyz + 3 * (size_t)slot[s], x, 3 * sizeof(double)) == 0) {
                chk_note(a, GR_ISSUE_DUP_NODE, GR_ITEM_NODE, -1, (int64_t)i + 1, x);
                break;
            }
        }
    }
    gr_free(S->ctx, slot);
    return GR_OK;
}

static void chk_mark(uint8_t *used, const int32_t *c, int64_t n)
{
    int64_t i;
    for (i = 0; i < n; i++)
        used[c[i]] = 1;
}

static int chk_orphans(chk_state *S, chk_acc *a)
{
    const gr_mesh *m = S->m;
    uint8_t *used = (uint8_t *)gr_calloc(S->ctx, (size_t)m->nnode + 1, 1);
    int32_t i;
    int k;
    if (!used)
        return GR_ENOMEM;
    for (k = GR_TET; k <= GR_HEX; k++)
        chk_mark(used, gr_mesh_conn(m, k), (int64_t)gr_mesh_count(m, k) * gr_kind_nodes(k));
    chk_mark(used, m->tri, 3 * (int64_t)m->ntri);
    chk_mark(used, m->quad, 4 * (int64_t)m->nquad);
    for (i = 0; i < m->nnode; i++)
        if (!used[i])
            chk_note(a, GR_ISSUE_ORPHAN_NODE, GR_ITEM_NODE, -1, (int64_t)i + 1,
                     m->xyz + 3 * (size_t)i);
    gr_free(S->ctx, used);
    return GR_OK;
}

static int chk_zone_cmp(const void *pa, const void *pb)
{
    const chk_zone *a = (const chk_zone *)pa, *b = (const chk_zone *)pb;
    return a->tag < b->tag ? -1 : a->tag > b->tag;
}

static int chk_i32_cmp(const void *pa, const void *pb)
{
    int32_t a = *(const int32_t *)pa, b = *(const int32_t *)pb;
    return a < b ? -1 : a > b;
}

static int chk_zone_setup(chk_state *S)
{
    const gr_mesh *m = S->m;
    int32_t i;
    S->nzone = m->nzone;
    S->zones = (chk_zone *)gr_alloc(S->ctx, (size_t)m->nzone + 1, sizeof *S->zones);
    if (!S->zones)
        return GR_ENOMEM;
    for (i = 0; i < m->nzone; i++) {
        S->zones[i].tag = m->zone[i].tag;
        S->zones[i].type = m->zone[i].type;
    }
    qsort(S->zones, (size_t)S->nzone, sizeof *S->zones, chk_zone_cmp);
    return GR_OK;
}

/* Zones used by faces: untyped, or used without an entry. */
static int chk_zones(chk_state *S, chk_acc *a)
{
    const gr_mesh *m = S->m;
    uint8_t *used = (uint8_t *)gr_calloc(S->ctx, (size_t)S->nzone + 1, 1);
    gr_vec missing;
    int32_t i, z;
    int pass;
    size_t j;
    if (!used)
        return GR_ENOMEM;
    gr_vec_init(&missing, sizeof(int32_t));
    for (pass = 0; pass < 2; pass++) {
        const int32_t *tags = pass ? m->quad_zone : m->tri_zone;
        int32_t n = pass ? m->nquad : m->ntri, last = 0;
        int have = 0;
        for (i = 0; i < n; i++) {
            int32_t lo = 0, hi = S->nzone, t = tags[i];
            if (have && t == last)
                continue;
            have = 1;
            last = t;
            while (lo < hi) {
                int32_t mid = lo + (hi - lo) / 2;
                if (S->zones[mid].tag < t)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            if (lo < S->nzone && S->zones[lo].tag == t) {
                used[lo] = 1;
            } else if (gr_vec_push_i32(S->ctx, &missing, t) != GR_OK) {
                gr_free(S->ctx, used);
                gr_vec_free(S->ctx, &missing);
                return GR_ENOMEM;
            }
        }
    }
    for (z = 0; z < S->nzone; z++)
        if (used[z] && S->zones[z].type == GR_BC_NONE)
            chk_note(a, GR_ISSUE_ZONE_UNTYPED, GR_ITEM_ZONE, -1, S->zones[z].tag, NULL);
    if (missing.n) {
        int32_t *t = (int32_t *)missing.data;
        qsort(t, missing.n, sizeof *t, chk_i32_cmp);
        for (j = 0; j < missing.n; j++)
            if (j == 0 || t[j] != t[j - 1])
                chk_note(a, GR_ISSUE_ZONE_UNTYPED, GR_ITEM_ZONE, -1, t[j], NULL);
    }
    gr_free(S->ctx, used);
    gr_vec_free(S->ctx, &missing);
    return GR_OK;
}

/* ---- surfaces ---- */

void gr_tri_measures(const double *a, const double *b, const double *c, double *area,
                     double *quality, double *aspect)
{
    double u[3], v[3], w[3], n[3], l2 = 0, lmax = 0, per = 0, A;
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = c[k] - b[k];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    A = 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    {
        double e[3];
        e[0] = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        e[1] = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        e[2] = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        for (k = 0; k < 3; k++) {
            l2 += e[k];
            lmax = fmax(lmax, e[k]);
            per += sqrt(e[k]);
        }
    }
    lmax = sqrt(lmax);
    *area = A;
    *quality = l2 > 0 ? 4.0 * 1.7320508075688772 * A / l2 : 0;
    /* inradius r = 2A / perimeter */
    *aspect = A > 0 ? lmax * per / (4.0 * 1.7320508075688772 * A) : HUGE_VAL;
}

static int chk_tri_degenerate(const double *x, const int32_t *v)
{
    double p[3][2];
    int d, i;
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])
        return 1;
    for (d = 0; d < 3; d++) {
        for (i = 0; i < 3; i++) {
            p[i][0] = x[3 * (size_t)v[i] + d];
            p[i][1] = x[3 * (size_t)v[i] + (d + 1) % 3];
        }
        if (gr_orient2d(p[0], p[1], p[2]) != 0)
            return 0;
    }
    return 1;
}

typedef struct chk_edge {
    int32_t other;  /* the edge's other node */
    int32_t dir;    /* +1 leaving the bucket's node, -1 arriving */
    uint32_t code;  /* face * 4 + edge */
} chk_edge;

static int chk_edge_cmp(const void *pa, const void *pb)
{
    const chk_edge *a = (const chk_edge *)pa, *b = (const chk_edge *)pb;
    if (a->other != b->other)
        return a->other < b->other ? -1 : 1;
    return a->code < b->code ? -1 : a->code > b->code;
}

/* ---- surface crossings ---- */

typedef struct chk_cross {
    const chk_state *S;
    chk_acc *a;
    int32_t *part; /* a node's part: union-find over the faces' nodes */
} chk_cross;

static int32_t chk_part_root(int32_t *p, int32_t x)
{
    while (p[x] != x) {
        p[x] = p[p[x]];
        x = p[x];
    }
    return x;
}

static void chk_part_join(int32_t *p, const int32_t *c, int nv)
{
    int k;
    for (k = 1; k < nv; k++) {
        int32_t x = chk_part_root(p, c[0]), y = chk_part_root(p, c[k]);
        if (x != y)
            p[x < y ? y : x] = x < y ? x : y;
    }
}

static void chk_cross_pair(void *user, int32_t t, int32_t u)
{
    chk_cross *c = (chk_cross *)user;
    const int32_t *tri = c->S->m->tri;
    int same = chk_part_root(c->part, tri[3 * (size_t)t]) == chk_part_root(c->part, tri[3 * (size_t)u]);
    chk_note_bface(c->S, c->a, same ? GR_ISSUE_SURF_CROSSING : GR_ISSUE_SURF_OVERLAP, 1, t);
}

/* Triangle pairs that meet other than at shared nodes and edges (exact,
 * gr_tri_crossings: gr_surface_intersections' pairs by a grid), told apart by whether the two lie in one
 * connected part (faces joined through shared nodes). */
static int chk_surf_crossings(const chk_state *S, chk_acc *a)
{
    const gr_mesh *m = S->m;
    chk_cross c;
    gr_xcount x;
    int32_t v;
    int rc;
    if (m->ntri < 2)
        return GR_OK;
    c.S = S;
    c.a = a;
    c.part = (int32_t *)gr_alloc(S->ctx, (size_t)m->nnode + 1, sizeof *c.part);
    if (!c.part)
        return GR_ENOMEM;
    for (v = 0; v < m->nnode; v++)
        c.part[v] = v;
    for (v = 0; v < m->ntri; v++)
        chk_part_join(c.part, m->tri + 3 * (size_t)v, 3);
    for (v = 0; v < m->nquad; v++)
        chk_part_join(c.part, m->quad + 4 * (size_t)v, 4);
    rc = gr_tri_crossings(S->ctx, m->xyz, m->tri, m->ntri, chk_cross_pair, &c, &x);
    gr_free(S->ctx, c.part);
    return rc;
}

/* Edges of the faces bucketed by their smaller node; an entry is
 * face * 4 + edge (faces: triangles then quads). */
static int chk_surface(chk_state *S, chk_acc *a, gr_check_report *rep)
{
    const gr_mesh *m = S->m;
    int64_t nf = (int64_t)m->ntri + m->nquad, f;
    uint32_t *start, *ent;
    int32_t v;
    chk_edge *ed = NULL;
    size_t cap = 0;
    gr_quality_stats *q = &a->q[0];
    if (nf * 4 >= (int64_t)UINT32_MAX)
        return gr_error(S->ctx, GR_ERANGE, "surface too large: %lld faces", (long long)nf);
    start = (uint32_t *)gr_calloc(S->ctx, (size_t)m->nnode + 2, sizeof *start);
    ent = (uint32_t *)gr_alloc(S->ctx, (size_t)nf * 4 + 1, sizeof *ent);
    if (!start || !ent) {
        gr_free(S->ctx, start);
        gr_free(S->ctx, ent);
        return GR_ENOMEM;
    }
    {
        int pass;
        for (pass = 0; pass < 2; pass++) {
            for (f = 0; f < nf; f++) {
                int nv = f < m->ntri ? 3 : 4, e;
                const int32_t *c = f < m->ntri ? m->tri + 3 * (size_t)f
                                               : m->quad + 4 * (size_t)(f - m->ntri);
                for (e = 0; e < nv; e++) {
                    int32_t x = c[e], y = c[(e + 1) % nv], lo = x < y ? x : y;
                    if (x == y)
                        continue; /* a repeated node: degenerate, reported below */
                    if (pass == 0)
                        start[lo + 2]++;
                    else
                        ent[start[lo + 1]++] = (uint32_t)(f * 4 + e);
                }
            }
            if (pass == 0)
                for (v = 0; v < m->nnode; v++)
                    start[v + 2] += start[v + 1];
        }
    }
    for (v = 0; v < m->nnode; v++) {
        uint32_t s = start[v], e = start[v + 1], i, j, k;
        size_t n = e - s;
        if (n == 0)
            continue;
        if (n > cap) {
            size_t nc = cap ? 2 * cap : 64;
            while (nc < n)
                nc *= 2;
            if (gr_realloc(S->ctx, (void **)&ed, nc, sizeof *ed) != GR_OK) {
                gr_free(S->ctx, start);
                gr_free(S->ctx, ent);
                gr_free(S->ctx, ed);
                return GR_ENOMEM;
            }
            cap = nc;
        }
        for (i = 0; i < n; i++) {
            uint32_t code = ent[s + i];
            int64_t fi = code / 4;
            int ei = (int)(code % 4), nv = fi < m->ntri ? 3 : 4;
            const int32_t *c = fi < m->ntri ? m->tri + 3 * (size_t)fi
                                            : m->quad + 4 * (size_t)(fi - m->ntri);
            int32_t x = c[ei], y = c[(ei + 1) % nv];
            ed[i].other = x == v ? y : x;
            ed[i].dir = x == v ? 1 : -1;
            ed[i].code = code;
        }
        /* group by the other node (stable: codes ascending within a group) */
        if (n <= 32) {
            for (i = 1; i < n; i++) {
                chk_edge x = ed[i];
                for (j = i; j > 0 && ed[j - 1].other > x.other; j--)
                    ed[j] = ed[j - 1];
                ed[j] = x;
            }
        } else {
            qsort(ed, n, sizeof *ed, chk_edge_cmp);
        }
        for (i = 0; i < n; i = j) {
            int sum = 0;
            for (j = i; j < n && ed[j].other == ed[i].other; j++)
                sum += ed[j].dir;
            rep->nedge++;
            k = j - i;
            if (k == 1 || k >= 3) {
                int64_t fi = ed[i].code / 4;
                chk_note_bface(S, a, k == 1 ? GR_ISSUE_SURF_OPEN_EDGE : GR_ISSUE_SURF_MULTI_EDGE,
                               fi < m->ntri, (int32_t)(fi < m->ntri ? fi : fi - m->ntri));
            } else if (sum != 0) {
                int64_t fi = ed[i + 1].code / 4;
                chk_note_bface(S, a, GR_ISSUE_SURF_ORIENT, fi < m->ntri,
                               (int32_t)(fi < m->ntri ? fi : fi - m->ntri));
            }
        }
    }
    gr_free(S->ctx, start);
    gr_free(S->ctx, ent);
    gr_free(S->ctx, ed);
    GR_TRY(chk_surf_crossings(S, a));
    /* degenerate faces and quality */
    for (f = 0; f < nf; f++) {
        int tri = f < m->ntri;
        int32_t idx = (int32_t)(tri ? f : f - m->ntri);
        const int32_t *c = tri ? m->tri + 3 * (size_t)idx : m->quad + 4 * (size_t)idx;
        double amin, amax, sk, area, qual = 0, asp = 0;
        if (tri ? chk_tri_degenerate(m->xyz, c)
                : (c[0] == c[1] || c[0] == c[2] || c[0] == c[3] || c[1] == c[2] ||
                   c[1] == c[3] || c[2] == c[3]))
            chk_note_bface(S, a, GR_ISSUE_SURF_DEGENERATE, tri, idx);
        if (!S->quality)
            continue;
        sk = gr_face_skew(tri ? 3 : 4, m->xyz, c, &amin, &amax);
        if (tri) {
            gr_tri_measures(m->xyz + 3 * (size_t)c[0], m->xyz + 3 * (size_t)c[1],
                            m->xyz + 3 * (size_t)c[2], &area, &qual, &asp);
        } else {
            double q1, q2, a1, a2, s1, s2;
            gr_tri_measures(m->xyz + 3 * (size_t)c[0], m->xyz + 3 * (size_t)c[1],
                            m->xyz + 3 * (size_t)c[2], &a1, &q1, &s1);
            gr_tri_measures(m->xyz + 3 * (size_t)c[0], m->xyz + 3 * (size_t)c[2],
                            m->xyz + 3 * (size_t)c[3], &a2, &q2, &s2);
            area = a1 + a2;
            qual = 0;
            asp = 0;
        }
        q->n++;
        q->vol_min = fmin(q->vol_min, area);
        q->vol_max = fmax(q->vol_max, area);
        q->vol_sum += area;
        if (tri) {
            q->quality_min = fmin(q->quality_min, qual);
            q->aspect_max = fmax(q->aspect_max, asp);
            q->nout += qual < 0.7;
        }
        chk_angles_note(S, a, tri ? GR_ITEM_TRI : GR_ITEM_QUAD, -1, idx, amin, amax);
        q->quality_mean += qual;
        q->aspect_mean += asp;
        q->dihedral_min = fmin(q->dihedral_min, amin);
        q->dihedral_max = fmax(q->dihedral_max, amax);
        q->skew_max = fmax(q->skew_max, sk);
        q->skew_mean += sk;
    }
    return GR_OK;
}

/* ---- the report ---- */

static void chk_finish(gr_check_report *rep, const chk_acc *a, int allow_open)
{
    int i, round, pass;
    rep->valid = 1;
    for (i = 0; i < GR_ISSUE_COUNT; i++) {
        rep->issue[i] = a->issue[i];
        rep->fatal[i] = gr_check_issue_fatal(i, allow_open);
        if (rep->fatal[i] && a->issue[i] > 0)
            rep->valid = 0;
    }
    rep->nworst = a->worst.n;
    for (i = 0; i < a->worst.n; i++)
        rep->worst[i] = a->worst.w[i];
    /* round robin over the issues, fatal ones first */
    rep->nlisted = 0;
    for (pass = 0; pass < 2; pass++)
        for (round = 0; round < GR_REPORT_LIST_MAX; round++)
            for (i = 0; i < GR_ISSUE_COUNT && rep->nlisted < GR_REPORT_LIST_MAX; i++)
                if (rep->fatal[i] == (pass == 0) && round < a->list[i].n)
                    rep->listed[rep->nlisted++] = a->list[i].it[round];
    /* group by issue (fatal first), then id */
    for (i = 1; i < rep->nlisted; i++) {
        gr_check_item x = rep->listed[i];
        int j;
        for (j = i; j > 0; j--) {
            const gr_check_item *y = &rep->listed[j - 1];
            int fy = rep->fatal[y->issue], fx = rep->fatal[x.issue];
            if (fy > fx || (fy == fx && (y->issue < x.issue ||
                                         (y->issue == x.issue && !chk_item_less(&x, y)))))
                break;
            rep->listed[j] = rep->listed[j - 1];
        }
        rep->listed[j] = x;
    }
}

static void chk_free_state(chk_state *S)
{
    gr_free(S->ctx, S->zones);
    gr_free(S->ctx, S->plink);
    gr_free(S->ctx, S->pside);
    gr_free(S->ctx, S->pwall);
    gr_faceocc_free(S->ctx, &S->fo);
}

static int chk_volume(chk_state *S, chk_acc *acc, gr_check_report *rep, int nthread)
{
    const gr_mesh *m = S->m;
    int64_t nelem = gr_mesh_nelem(m);
    int k;
    size_t np = 2 * (size_t)m->npri + 1;
    int32_t split;
    GR_TRY(chk_run(S, acc, 0, nelem, nelem / 2, nthread));
    S->plink = (int32_t *)gr_alloc(S->ctx, np, sizeof *S->plink);
    S->pside = (int8_t *)gr_calloc(S->ctx, np, 1);
    S->pwall = (uint8_t *)gr_calloc(S->ctx, np, 1);
    if (!S->plink || !S->pside || !S->pwall)
        return GR_ENOMEM;
    memset(S->plink, 0xff, np * sizeof *S->plink);
    GR_TRY(gr_faceocc_build(S->ctx, m, 1, &S->fo));
    /* split the nodes where half of the occurrences are behind */
    {
        uint32_t half = (uint32_t)(S->fo.base[6] / 2);
        int32_t lo = 0, hi = m->nnode;
        while (lo < hi) {
            int32_t mid = lo + (hi - lo) / 2;
            if (S->fo.start[mid] < half)
                lo = mid + 1;
            else
                hi = mid;
        }
        split = lo;
    }
    GR_TRY(chk_run(S, acc, 1, m->nnode, split, nthread));
    gr_faceocc_free(S->ctx, &S->fo);
    rep->nface_interior = acc->nint;
    rep->nface_boundary = acc->nbnd;
    for (k = 0; k < 4; k++) {
        rep->kind[k] = acc->q[k];
        chk_stats_merge(&rep->all, &acc->q[k]);
    }
    if (S->quality && m->npri > 0)
        chk_stacks(S, rep);
    return GR_OK;
}

int gr_mesh_check(gr_ctx *ctx, const gr_mesh *m, const gr_check_opts *opts,
                  gr_check_report *rep)
{
    chk_state S;
    chk_acc *acc;
    gr_check_opts o;
    double t0 = gr_time_now();
    int rc, k;
    if (!m || !rep)
        return gr_error(ctx, GR_EINVAL, "gr_mesh_check: NULL mesh or report");
    memset(rep, 0, sizeof *rep);
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if (o.nthread <= 0)
        o.nthread = 2;
    GR_TRY(gr_mesh_validate(ctx, m, "mesh"));
    rep->nnode = m->nnode;
    rep->ntri = m->ntri;
    rep->nquad = m->nquad;
    rep->ntet = m->ntet;
    rep->npyr = m->npyr;
    rep->npri = m->npri;
    rep->nhex = m->nhex;
    memset(&S, 0, sizeof S);
    S.ctx = ctx;
    S.m = m;
    S.quality = !o.no_quality;
    {
        int32_t c = 0;
        for (k = GR_TET; k <= GR_HEX; k++) {
            S.first[k] = c;
            c += gr_mesh_count(m, k);
        }
    }
    acc = (chk_acc *)gr_alloc(ctx, 1, sizeof *acc);
    if (!acc)
        return GR_ENOMEM;
    chk_acc_init(acc);
    chk_stats_init(&rep->all);
    rc = chk_zone_setup(&S);
    gr_progress(ctx, "check", 0.0);
    if (rc == GR_OK) {
        if (gr_mesh_nelem(m) > 0) {
            rc = chk_volume(&S, acc, rep, o.nthread);
        } else if (m->ntri + (int64_t)m->nquad > 0) {
            rep->surface = 1;
            rc = chk_surface(&S, acc, rep);
            if (rc == GR_OK)
                chk_stats_merge(&rep->all, &acc->q[0]);
            for (k = 0; k < 4; k++)
                chk_stats_init(&rep->kind[k]);
        }
    }
    gr_progress(ctx, "check", 0.8);
    if (rc == GR_OK)
        rc = chk_dup_nodes(&S, acc);
    if (rc == GR_OK)
        rc = chk_orphans(&S, acc);
    if (rc == GR_OK)
        rc = chk_zones(&S, acc);
    gr_progress(ctx, "check", 1.0);
    if (rc == GR_OK) {
        chk_stats_finish(&rep->all);
        for (k = 0; k < 4; k++)
            chk_stats_finish(&rep->kind[k]);
        chk_finish(rep, acc, o.allow_open);
    }
    chk_free_state(&S);
    gr_free(ctx, acc);
    rep->seconds = gr_time_now() - t0;
    return rc;
}
