/* test_aft.c - gr_tet_fill: tetrahedra inside a sphere and a box, and
 * between an outer box and an inner sphere or NACA wing (coarse surfaces
 * from gr_shape_make + gr_surf_mesh) or the top of prism layers with fans
 * round a wing's sharp edges (gr_layers_make, convex_angle 30).  Every tet positive (exact), the mesh
 * conforming (interior faces in two tets, boundary faces in one and equal
 * to the input faces, reversed), the volumes summing to the enclosed
 * volume, the input nodes unchanged, gr_mesh_check valid; open and
 * self-crossing boundaries give GR_EGEOM.  The front search (aft.h) against
 * brute force while faces come and go. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"
#include "harness.h"
#include "core/hash.h"
#include "vol/aft.h"
#include "vol/surf_merge.h"

static gr_ctx *ctx;

/* Surface of a shape at size h; reverse = 1 turns its normals inwards. */
static int ta_surface(const char *kind, double scale, double h, int reverse, gr_mesh *m)
{
    gr_shape_opts so;
    gr_surf_opts o;
    gr_mesh bg;
    int32_t t, rc;
    memset(&so, 0, sizeof so);
    so.scale = scale;
    so.size = h;
    if (strcmp(kind, "naca") == 0) {
        so.span = 1.0;
        so.at[0] = -0.5;
    }
    rc = gr_shape_make(ctx, kind, &so, &bg);
    if (rc != GR_OK)
        return rc;
    memset(&o, 0, sizeof o);
    o.size = h;
    rc = gr_surf_mesh(ctx, &bg, &o, m, NULL);
    gr_mesh_free(ctx, &bg);
    if (rc != GR_OK)
        return rc;
    if (reverse)
        for (t = 0; t < m->ntri; t++) {
            int32_t x = m->tri[3 * t + 1];
            m->tri[3 * t + 1] = m->tri[3 * t + 2];
            m->tri[3 * t + 2] = x;
        }
    return GR_OK;
}

static double ta_enclosed(const gr_mesh *s)
{
    double v = 0;
    int32_t t;
    for (t = 0; t < s->ntri; t++) {
        const double *a = s->xyz + 3 * s->tri[3 * t], *b = s->xyz + 3 * s->tri[3 * t + 1],
                     *c = s->xyz + 3 * s->tri[3 * t + 2];
        v -= a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return v / 6;
}

/* Every tet face: in two tets with opposite cycles, or in one tet and then
 * a boundary face (reversed).  Returns the number of violations. */
static long ta_conforming(const gr_mesh *s, const gr_mesh *m)
{
    static const int fc[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    gr_hash h;
    int32_t *cnt = (int32_t *)calloc((size_t)m->ntet * 4 + 1, sizeof(int32_t));
    int32_t t, nf = 0, nb = 0;
    long bad = 0;
    gr_hash_init(ctx, &h, 3, 4 * (size_t)m->ntet);
    for (t = 0; t < m->ntet; t++) {
        int k;
        for (k = 0; k < 4; k++) {
            int32_t v[3], old;
            v[0] = m->tet[4 * t + fc[k][0]];
            v[1] = m->tet[4 * t + fc[k][1]];
            v[2] = m->tet[4 * t + fc[k][2]];
            gr_hash_put(ctx, &h, v, nf, &old);
            if (old < 0)
                cnt[nf++] = 1;
            else
                cnt[old]++;
        }
    }
    for (t = 0; t < nf; t++) {
        bad += cnt[t] < 1 || cnt[t] > 2;
        nb += cnt[t] == 1;
    }
    for (t = 0; t < s->ntri; t++) {
        int32_t f = gr_hash_get(&h, s->tri + 3 * t);
        bad += f < 0 || cnt[f] != 1;
    }
    bad += nb != s->ntri;
    gr_hash_free(ctx, &h);
    free(cnt);
    return bad;
}

static void ta_fill_check(const gr_mesh *s, int improve)
{
    gr_tet_opts o;
    gr_tet_report r;
    gr_mesh m, full;
    gr_check_report cr;
    double vol = 0, enc = ta_enclosed(s);
    int32_t t, npos = 0;
    memset(&o, 0, sizeof o);
    o.improve = improve;
    GR_CHECK_OK(ctx, gr_tet_fill(ctx, s->xyz, s->nnode, s->tri, s->ntri, &o, &m, &r));
    if (m.ntet == 0)
        return;
    GR_CHECK(m.nnode >= s->nnode);
    GR_CHECK(memcmp(m.xyz, s->xyz, 3 * sizeof(double) * (size_t)s->nnode) == 0);
    for (t = 0; t < m.ntet; t++) {
        npos += gr_elem_positive(GR_TET, m.xyz, m.tet + 4 * t);
        vol += gr_elem_volume(GR_TET, m.xyz, m.tet + 4 * t);
    }
    GR_CHECK_EQ(npos, m.ntet);
    GR_CHECK_NEAR(vol / enc, 1.0, 1e-9);
    GR_CHECK_EQ(ta_conforming(s, &m), 0);
    GR_CHECK_EQ(r.ntet, m.ntet);
    GR_CHECK_EQ(r.nnew_nodes, m.nnode - s->nnode);
    /* global check with the boundary added */
    gr_mesh_init(&full);
    full.nnode = m.nnode;
    full.xyz = m.xyz;
    full.ntet = m.ntet;
    full.tet = m.tet;
    full.ntri = s->ntri;
    full.tri = s->tri;
    full.tri_zone = (int32_t *)calloc((size_t)s->ntri, sizeof(int32_t));
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &full, NULL, &cr));
    GR_CHECK(cr.valid);
    if (!cr.valid)
        printf("  check: %d listed, first issue %s\n", (int)cr.nlisted,
               cr.nlisted ? gr_check_issue_name(cr.listed[0].issue) : "-");
    free(full.tri_zone);
    printf("  %d boundary triangles -> %d tets, %d new nodes, %d repairs, dihedral %.1f..%.1f, "
           "in [10,160] %.2f%%, %.2f s + %.2f s\n",
           (int)s->ntri, (int)m.ntet, (int)r.nnew_nodes, (int)r.nretries, r.min_dihedral,
           r.max_dihedral, 100 * r.frac_10_160, r.seconds_front, r.seconds_improve);
    gr_mesh_free(ctx, &m);
}

static void test_sphere(void)
{
    gr_mesh s;
    GR_CHECK_OK(ctx, ta_surface("sphere", 1, 0.15, 1, &s));
    ta_fill_check(&s, -1);
    ta_fill_check(&s, 0);
    gr_mesh_free(ctx, &s);
}

static void test_box(void)
{
    gr_mesh s;
    GR_CHECK_OK(ctx, ta_surface("box", 1, 0.2, 1, &s));
    ta_fill_check(&s, -1);
    ta_fill_check(&s, 0);
    gr_mesh_free(ctx, &s);
}

static void test_box_sphere(void)
{
    gr_mesh s, in;
    GR_CHECK_OK(ctx, ta_surface("box", 2, 0.5, 1, &s));
    GR_CHECK_OK(ctx, ta_surface("sphere", 1, 0.2, 0, &in));
    tv_merge_surfaces(ctx, &s, &in);
    ta_fill_check(&s, 0);
    gr_mesh_free(ctx, &s);
    gr_mesh_free(ctx, &in);
}

static void test_box_wing(void)
{
    gr_mesh s, in;
    GR_CHECK_OK(ctx, ta_surface("box", 2, 0.5, 1, &s));
    GR_CHECK_OK(ctx, ta_surface("naca", 1, 0.12, 0, &in));
    tv_merge_surfaces(ctx, &s, &in);
    ta_fill_check(&s, 0);
    gr_mesh_free(ctx, &s);
    gr_mesh_free(ctx, &in);
}

/* The top of prism layers with fans at the sharp edges of a closed wing
 * (multiple marching directions: thin top faces, aspect 20-40) in a box. */
static void test_fan_wing(void)
{
    gr_mesh w, lay, s, box;
    gr_layer_opts lo;
    int32_t *map, t, nn = 0, nt = 0;
    GR_CHECK_OK(ctx, ta_surface("naca", 1, 0.2, 0, &w));
    memset(&lo, 0, sizeof lo);
    lo.first_height = 2e-3;
    lo.growth_ratio = 1.2;
    lo.layers = 4;
    lo.convex_angle = 30;
    lo.sym_axis = -1;
    GR_CHECK_OK(ctx, gr_layers_make(ctx, &w, &lo, 100, 101, &lay, NULL));
    map = (int32_t *)malloc(sizeof(int32_t) * (size_t)lay.nnode);
    gr_mesh_init(&s);
    s.xyz = (double *)malloc(3 * sizeof(double) * (size_t)lay.nnode);
    s.tri = (int32_t *)malloc(3 * sizeof(int32_t) * (size_t)lay.ntri);
    s.tri_zone = (int32_t *)calloc((size_t)lay.ntri, sizeof(int32_t));
    for (t = 0; t < lay.nnode; t++)
        map[t] = -1;
    for (t = 0; t < lay.ntri; t++) {
        int k;
        if (lay.tri_zone[t] != 100)
            continue;
        for (k = 0; k < 3; k++) {
            int32_t v = lay.tri[3 * t + k];
            if (map[v] < 0) {
                memcpy(s.xyz + 3 * nn, lay.xyz + 3 * v, 3 * sizeof(double));
                map[v] = nn++;
            }
            s.tri[3 * nt + k] = map[v];
        }
        nt++;
    }
    s.nnode = nn;
    s.ntri = nt;
    GR_CHECK_OK(ctx, ta_surface("box", 2, 0.5, 1, &box));
    tv_merge_surfaces(ctx, &box, &s);
    ta_fill_check(&box, 0);
    free(map);
    free(s.xyz);
    free(s.tri);
    free(s.tri_zone);
    gr_mesh_free(ctx, &box);
    gr_mesh_free(ctx, &lay);
    gr_mesh_free(ctx, &w);
}

/* Schonhardt's twisted prism: no tetrahedralization without new points. */
static void test_schonhardt(void)
{
    gr_mesh s;
    int32_t k, t = 0;
    gr_mesh_init(&s);
    s.nnode = 6;
    s.ntri = 8;
    s.xyz = (double *)gr_alloc(ctx, 18, sizeof(double));
    s.tri = (int32_t *)gr_alloc(ctx, 24, sizeof(int32_t));
    for (k = 0; k < 3; k++) {
        double u = 2 * 3.14159265358979 * k / 3, w = u + 30 * 3.14159265358979 / 180;
        s.xyz[3 * k] = cos(u);
        s.xyz[3 * k + 1] = sin(u);
        s.xyz[3 * k + 2] = 0;
        s.xyz[9 + 3 * k] = cos(w);
        s.xyz[9 + 3 * k + 1] = sin(w);
        s.xyz[9 + 3 * k + 2] = 1;
    }
    /* inward faces: the outward cycles reversed */
#define TA_TRI(x, y, z) (s.tri[3 * t] = (x), s.tri[3 * t + 1] = (z), s.tri[3 * t + 2] = (y), t++)
    TA_TRI(0, 2, 1);
    TA_TRI(3, 4, 5);
    for (k = 0; k < 3; k++) {
        int32_t k1 = (k + 1) % 3;
        TA_TRI(k, k1, 3 + k1);
        TA_TRI(k, 3 + k1, 3 + k);
    }
#undef TA_TRI
    ta_fill_check(&s, -1);
    ta_fill_check(&s, 0);
    gr_mesh_free(ctx, &s);
}

/* The number of crossing pairs in the last error message. */
static long ta_msg_pairs(void)
{
    const char *m = strstr(gr_ctx_message(ctx), "itself: ");
    return m ? strtol(m + 8, NULL, 10) : -1;
}

/* in: a boundary that crosses itself, its first nfirst triangles not:
 * told that those are checked, gr_aft_tet_fill still finds every crossing
 * pair (they all have a later triangle). */
static void ta_crossing_checked(const gr_mesh *in, int32_t nfirst)
{
    gr_aft_fill_opts fo;
    gr_mesh m;
    long all;
    GR_CHECK_EQ(gr_tet_fill(ctx, in->xyz, in->nnode, in->tri, in->ntri, NULL, &m, NULL),
                GR_EGEOM);
    all = ta_msg_pairs();
    GR_CHECK(all > 0);
    memset(&fo, 0, sizeof fo);
    fo.nchecked = nfirst;
    GR_CHECK_EQ(gr_aft_tet_fill(ctx, in->xyz, in->nnode, in->tri, in->ntri, NULL, &fo, &m, NULL),
                GR_EGEOM);
    GR_CHECK_EQ(ta_msg_pairs(), all);
    fo.nchecked = in->ntri + 1;
    GR_CHECK_EQ(gr_aft_tet_fill(ctx, in->xyz, in->nnode, in->tri, in->ntri, NULL, &fo, &m, NULL),
                GR_EINVAL);
    /* a bad option: an error, and out is empty (it was left unset) */
    {
        gr_tet_opts o;
        memset(&o, 0, sizeof o);
        o.gradation = 0.5;
        memset(&m, 0xff, sizeof m);
        GR_CHECK_EQ(gr_tet_fill(ctx, in->xyz, in->nnode, in->tri, in->ntri, &o, &m, NULL),
                    GR_EINVAL);
        GR_CHECK(m.ntet == 0 && m.nnode == 0 && m.xyz == NULL && m.tet == NULL);
    }
}

static void test_bad_boundaries(void)
{
    gr_mesh s, m, in;
    gr_tet_opts o;
    memset(&o, 0, sizeof o);
    GR_CHECK_OK(ctx, ta_surface("box", 1, 0.5, 1, &s));
    /* open: drop the last triangle */
    GR_CHECK_EQ(gr_tet_fill(ctx, s.xyz, s.nnode, s.tri, s.ntri - 1, &o, &m, NULL), GR_EGEOM);
    /* outward normals */
    {
        gr_mesh t;
        GR_CHECK_OK(ctx, ta_surface("box", 1, 0.5, 0, &t));
        GR_CHECK_EQ(gr_tet_fill(ctx, t.xyz, t.nnode, t.tri, t.ntri, &o, &m, NULL), GR_EGEOM);
        gr_mesh_free(ctx, &t);
    }
    /* self-crossing: a second box that pokes out of the first */
    {
        gr_shape_opts so;
        gr_mesh bg;
        int32_t t;
        memset(&so, 0, sizeof so);
        so.n = 2;
        so.at[0] = 0.7;
        GR_CHECK_OK(ctx, gr_shape_make(ctx, "box", &so, &bg));
        for (t = 0; t < bg.ntri; t++) {
            int32_t x = bg.tri[3 * t + 1];
            bg.tri[3 * t + 1] = bg.tri[3 * t + 2];
            bg.tri[3 * t + 2] = x;
        }
        in = s;
        in.xyz = (double *)gr_alloc(ctx, 3 * (size_t)s.nnode, sizeof(double));
        in.tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)s.ntri, sizeof(int32_t));
        memcpy(in.xyz, s.xyz, 3 * sizeof(double) * (size_t)s.nnode);
        memcpy(in.tri, s.tri, 3 * sizeof(int32_t) * (size_t)s.ntri);
        tv_merge_surfaces(ctx, &in, &bg);
        GR_CHECK_EQ(gr_tet_fill(ctx, in.xyz, in.nnode, in.tri, in.ntri, &o, &m, NULL),
                    GR_EGEOM);
        ta_crossing_checked(&in, s.ntri);
        gr_free(ctx, in.xyz);
        gr_free(ctx, in.tri);
        gr_mesh_free(ctx, &bg);
    }
    gr_mesh_free(ctx, &s);
}

static uint32_t ta_rand_state = 12345u;

static double ta_rand(void)
{
    ta_rand_state = ta_rand_state * 1664525u + 1013904223u;
    return (double)(ta_rand_state >> 8) / 16777216.0;
}

/* Faces of every size in a unit cube, a third killed and new ones added
 * (blocks grow, shrink and are reused); each random box query returns every
 * live face whose box meets it, nothing dead or far, each node once. */
static void test_front_query(void)
{
    enum { NN = 8, NF = 900, NQ = 300 };
    double xyz[3 * NN], lo0[3] = {-0.5, -0.5, -0.5};
    char *seen = (char *)calloc(NN + 3 * NF, 1);
    gr_aft a;
    int32_t i, nf = 0, q;
    int bad = 0;
    for (i = 0; i < 3 * NN; i++)
        xyz[i] = ta_rand();
    GR_CHECK_EQ(gr_aft_init(&a, ctx, xyz, NN, lo0, 2.0, NF), GR_OK);
    for (i = 0; i < NF; i++) { /* three new nodes round a random centre */
        int32_t v[3], f;
        double r = i % 3 == 0 ? 0.5 : i % 3 == 1 ? 0.05 : 0.005, c[3], p[3];
        int j, k;
        for (j = 0; j < 3; j++)
            c[j] = ta_rand();
        for (k = 0; k < 3; k++) {
            for (j = 0; j < 3; j++)
                p[j] = c[j] + r * (ta_rand() - 0.5);
            GR_CHECK_EQ(gr_aft_add_node(&a, p, &v[k]), GR_OK);
        }
        GR_CHECK_EQ(gr_aft_add_face(&a, v, &f), GR_OK);
        nf++;
        if (i % 3 == 1 && f > 10)
            gr_aft_kill_face(&a, f - 7);
    }
    for (q = 0; q < NQ && !bad; q++) {
        double lo[3], hi[3], c, h = q % 2 ? 0.05 : 0.3;
        size_t k;
        int32_t f, nlive = 0, nmeet = 0;
        int j;
        for (j = 0; j < 3; j++) {
            c = ta_rand();
            lo[j] = c - h * ta_rand();
            hi[j] = c + h * ta_rand();
        }
        GR_CHECK_EQ(gr_aft_query(&a, lo, hi), GR_OK);
        for (k = 0; k < a.qface.n; k++) {
            const gr_aft_ent *e = &GR_VEC_AT(&a.qface, gr_aft_ent, k);
            const gr_aft_face *F = AFT_F(&a, e->f);
            bad |= F->v[0] < 0 || memcmp(F->v, e->v, sizeof e->v) != 0;
            for (j = 0; j < 3; j++)
                bad |= (double)e->b[j] > hi[j] + 1e-6 || -(double)e->b[4 + j] < lo[j] - 1e-6;
        }
        for (f = 0; f < (int32_t)a.face.n; f++) { /* brute force */
            const gr_aft_face *F = AFT_F(&a, f);
            int meet = 1;
            if (F->v[0] < 0)
                continue;
            nlive++;
            for (j = 0; j < 3; j++) {
                double l = HUGE_VAL, u = -HUGE_VAL;
                int m;
                for (m = 0; m < 3; m++) {
                    double x = AFT_X(&a, F->v[m])[j];
                    l = x < l ? x : l;
                    u = x > u ? x : u;
                }
                meet &= l <= hi[j] && u >= lo[j];
            }
            nmeet += meet;
            if (meet) {
                int found = 0;
                for (k = 0; k < a.qface.n; k++)
                    found += GR_VEC_AT(&a.qface, gr_aft_ent, k).f == f;
                bad |= found != 1;
            }
        }
        bad |= nlive != a.nalive || (int32_t)a.qface.n < nmeet;
        memset(seen, 0, NN + 3 * NF);
        for (k = 0; k < a.qnode.n; k++) {
            int32_t m = GR_VEC_AT(&a.qnode, int32_t, k);
            bad |= seen[m];
            seen[m] = 1;
        }
        for (k = 0; k < a.qface.n; k++)
            for (j = 0; j < 3; j++)
                bad |= !seen[GR_VEC_AT(&a.qface, gr_aft_ent, k).v[j]];
        if (q == NQ / 2) /* the front moves on: more faces die */
            for (f = 0; f < (int32_t)a.face.n; f += 2)
                gr_aft_kill_face(&a, f);
    }
    GR_CHECK_EQ(nf, NF);
    GR_CHECK_EQ(bad, 0);
    gr_aft_free(&a);
    free(seen);
}

/* gr_aft_quality_on (the base face's terms once) gives gr_aft_quality's
 * bits on random, flat and inverted tetrahedra. */
static void test_quality_on(void)
{
    int i, bad = 0;
    for (i = 0; i < 20000; i++) {
        double p[12], q0, q1;
        gr_aft_qface Q;
        int j;
        for (j = 0; j < 12; j++)
            p[j] = ta_rand() * (i % 7 == 0 ? 1e-3 : 1.0);
        if (i % 5 == 0) /* p3 on the plane of the first three */
            for (j = 0; j < 3; j++)
                p[9 + j] = p[j] + 0.3 * (p[3 + j] - p[j]) + 0.4 * (p[6 + j] - p[j]);
        gr_aft_qface_make(&Q, p, p + 3, p + 6);
        q0 = gr_aft_quality(p, p + 3, p + 6, p + 9);
        q1 = gr_aft_quality_on(&Q, p + 9);
        bad += memcmp(&q0, &q1, sizeof q0) != 0;
    }
    GR_CHECK_EQ(bad, 0);
}

int main(void)
{
    gr_ctx_create(&ctx);
    GR_RUN(test_sphere);
    GR_RUN(test_box);
    GR_RUN(test_box_sphere);
    GR_RUN(test_box_wing);
    GR_RUN(test_fan_wing);
    GR_RUN(test_schonhardt);
    GR_RUN(test_bad_boundaries);
    GR_RUN(test_front_query);
    GR_RUN(test_quality_on);
    gr_ctx_destroy(ctx);
    return gr_test_end("test_aft");
}
