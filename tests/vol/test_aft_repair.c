/* test_aft_repair.c - the repair of a stuck tetrahedral front
 * (aft_repair.c).  Thin closed shapes under coarse faces leave the front
 * no room for a new point: a 0.0125 plate under 0.5 faces and a coarse
 * wing (fuzz_vol's fill_plate_thin and found_fill_naca_tip, refused after
 * 40 repairs before the repair's late rounds star-filled the cavity they
 * open, wide: any number of faces, its kernel point from a simplex).
 * - the repair alone on a stuck front: the plate's 32 faces, every one
 *   stuck, no tetrahedron: round 0 leaves it as it is, round 2 fills it;
 * - gr_tet_fill on both shapes: GR_OK after a few repairs, a valid mesh
 *   whose volume is the enclosed one, each boundary triangle a face of
 *   exactly one tetrahedron;
 * - a box of 12 triangles filled at a fine size (a repair with no stuck
 *   face left on the front; the runaway bound and a size function);
 * - graft mesh on a box with fans at every edge under a thin layer (the
 *   restart from the boundary with its sizes smoothed);
 * - a box whose corners are cut by tiny caps, each with a node whose
 *   edges are all tiny (the restart as soon as the tets far outnumber what
 *   the smoothed sizes ask for);
 * - a sphere of faces 0.04 filled at a constant size 1 (the restart with
 *   the size function capped by the boundary's sizes). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"
#include "harness.h"
#include "vol/aft.h"
#include "vol/fill_util.h"

static gr_ctx *ctx;

/* A shape of gr_shape_make with its facets turned inwards (a volume to
 * fill), as fuzz_vol makes them. */
static void tr_shape(const char *kind, int32_t n, double thickness, gr_mesh *s)
{
    gr_shape_opts o;
    int32_t t;
    memset(&o, 0, sizeof o);
    o.n = n;
    o.scale = 1;
    if (strcmp(kind, "naca") == 0)
        o.span = 1.5;
    if (strcmp(kind, "plate") == 0)
        o.thickness = thickness;
    gr_mesh_init(s);
    GR_CHECK_OK(ctx, gr_shape_make(ctx, kind, &o, s));
    for (t = 0; t < s->ntri; t++) {
        int32_t x = s->tri[3 * t + 1];
        s->tri[3 * t + 1] = s->tri[3 * t + 2];
        s->tri[3 * t + 2] = x;
    }
}

static double tr_tet_volume(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    int j;
    for (j = 0; j < 3; j++) {
        u[j] = b[j] - a[j];
        v[j] = c[j] - a[j];
        w[j] = d[j] - a[j];
    }
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) / 6;
}

/* Enclosed volume of inward facets. */
static double tr_enclosed(const double *xyz, const int32_t *tri, int32_t ntri)
{
    static const double o[3] = {0, 0, 0};
    double s = 0;
    int32_t t;
    for (t = 0; t < ntri; t++)
        s += tr_tet_volume(o, xyz + 3 * (size_t)tri[3 * t], xyz + 3 * (size_t)tri[3 * t + 2],
                           xyz + 3 * (size_t)tri[3 * t + 1]);
    return s;
}

static double tr_size(void *user, const double p[3])
{
    (void)p;
    return *(const double *)user;
}

/* The plate's whole boundary as a front where every face is stuck. */
static void test_repair_stuck_plate(void)
{
    gr_mesh s;
    gr_aft a;
    double lo[3] = {-1, -1, -1}, h = 0.5, vol = 0, want;
    int32_t i, f, round;
    size_t t;
    tr_shape("plate", 2, 0.0125, &s);
    GR_CHECK_EQ((int)s.ntri, 32);
    want = tr_enclosed(s.xyz, s.tri, s.ntri);
    GR_CHECK_OK(ctx, gr_aft_init(&a, ctx, s.xyz, s.nnode, lo, 2.0, (size_t)s.ntri));
    a.size_fn = tr_size;
    a.size_user = &h;
    a.grad = 1.2;
    for (i = 0; i < s.ntri; i++) {
        GR_CHECK_OK(ctx, gr_aft_add_face(&a, s.tri + 3 * (size_t)i, &f));
        GR_CHECK_OK(ctx, gr_vec_push_i32(ctx, &a.stuck, f));
    }
    for (round = 0; round <= 2; round += 2) {
        GR_CHECK_OK(ctx, gr_aft_repair(&a, round));
        printf("  repair round %d: %d faces left, %d tets\n", (int)round, (int)a.nalive,
               (int)(a.tet.n / 4));
        if (round == 0) { /* nothing to remove, nothing filled */
            GR_CHECK_EQ(a.nalive, 32);
            GR_CHECK_EQ((int)(a.tet.n / 4), 0);
            while (gr_aft_pop(&a) >= 0) /* stuck again */
                ;
            for (t = 0; t < a.face.n; t++)
                if (AFT_F(&a, t)->v[0] >= 0)
                    GR_CHECK_OK(ctx, gr_vec_push_i32(ctx, &a.stuck, (int32_t)t));
        }
    }
    GR_CHECK_EQ(a.nalive, 0);
    GR_CHECK((int)(a.tet.n / 4) >= 32);
    for (t = 0; t < a.tet.n / 4; t++) {
        const int32_t *v = AFT_T(&a, t);
        double x;
        if (v[0] < 0)
            continue;
        GR_CHECK(gr_orient3d(AFT_X(&a, v[0]), AFT_X(&a, v[1]), AFT_X(&a, v[2]),
                             AFT_X(&a, v[3])) < 0);
        x = tr_tet_volume(AFT_X(&a, v[0]), AFT_X(&a, v[1]), AFT_X(&a, v[2]), AFT_X(&a, v[3]));
        vol += x;
    }
    printf("  volume %.9g of %.9g\n", vol, want);
    GR_CHECK_NEAR(vol, want, 1e-12);
    gr_aft_free(&a);
    gr_mesh_free(ctx, &s);
}

/* Each boundary triangle a face of exactly one tetrahedron; the check's
 * verdict on the tets with the boundary as a wall. */
static void tr_check_fill(const gr_mesh *s, const gr_mesh *m)
{
    gr_check_report cr;
    gr_check_opts co;
    gr_mesh full;
    GR_CHECK_EQ(tf_boundary_misses(s, m), 0);
    GR_CHECK(memcmp(m->xyz, s->xyz, 3 * sizeof(double) * (size_t)s->nnode) == 0);
    full = *m;
    full.ntri = s->ntri;
    full.tri = s->tri;
    full.tri_zone = s->tri_zone;
    full.nzone = s->nzone;
    full.zone = s->zone;
    memset(&co, 0, sizeof co);
    co.no_quality = 1;
    co.nthread = 1;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &full, &co, &cr));
    GR_CHECK(cr.valid);
}

static void tr_fill(const char *name, gr_mesh *s, const gr_tet_opts *o)
{
    gr_tet_report r;
    gr_mesh m;
    double vol = 0, want = tr_enclosed(s->xyz, s->tri, s->ntri);
    int32_t t;
    GR_CHECK_OK(ctx, gr_tet_fill(ctx, s->xyz, s->nnode, s->tri, s->ntri, o, &m, &r));
    for (t = 0; t < m.ntet; t++) {
        const int32_t *v = m.tet + 4 * (size_t)t;
        vol += tr_tet_volume(m.xyz + 3 * (size_t)v[0], m.xyz + 3 * (size_t)v[1],
                             m.xyz + 3 * (size_t)v[2], m.xyz + 3 * (size_t)v[3]);
    }
    printf("  %s: %d triangles -> %d tets (%d new nodes), %d repairs, volume %.9g of %.9g, "
           "dihedral %.2f..%.2f\n",
           name, (int)s->ntri, (int)m.ntet, (int)r.nnew_nodes, (int)r.nretries, vol, want,
           r.min_dihedral, r.max_dihedral);
    GR_CHECK(r.nretries >= 1 && r.nretries < 40);
    GR_CHECK_NEAR(vol, want, 1e-9 * fabs(want));
    tr_check_fill(s, &m);
    gr_mesh_free(ctx, &m);
}

static void test_fill_thin(void)
{
    gr_tet_opts o;
    tf_lin sz;
    gr_mesh s;
    memset(&o, 0, sizeof o);
    tr_shape("plate", 2, 0.0125, &s); /* fill_plate_thin */
    tr_fill("plate n 2, 0.0125 thick", &s, &o);
    gr_mesh_free(ctx, &s);
    tr_shape("naca", 5, 0, &s); /* found_fill_naca_tip */
    memcpy(sz.c, s.xyz, sizeof sz.c);
    sz.h = 0.2 * 13 / 8.0;
    sz.slope = 1.25;
    o.size = tf_lin_fn;
    o.size_user = &sz;
    tr_fill("naca n 5, size function", &s, &o);
    gr_mesh_free(ctx, &s);
}

/* A box of 12 triangles filled at a constant size 0.025 (510 k tets):
 * the star fill's last pocket growth before a repair had removed the
 * tetrahedra behind every stuck face, so the repair found none on the
 * front and removed nothing (40 rounds on one 18-face pocket); with that
 * fixed, the runaway bound from the smallest boundary edge (1.0 M
 * attempts) stopped it, as the bound did not look at the size function.
 * 7 s at -O2: not in quick runs. */
static void test_fill_fine_box(void)
{
    gr_shape_opts so;
    gr_tet_opts o;
    gr_tet_report r;
    gr_mesh s, m;
    double h = 0.025, vol = 0, want;
    int32_t t;
    if (gr_test_quick()) {
        gr_test_skip("7 s at -O2");
        return;
    }
    memset(&so, 0, sizeof so);
    so.n = 1;
    so.scale = 1;
    gr_mesh_init(&s);
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "box", &so, &s));
    for (t = 0; t < s.ntri; t++) {
        int32_t x = s.tri[3 * t + 1];
        s.tri[3 * t + 1] = s.tri[3 * t + 2];
        s.tri[3 * t + 2] = x;
    }
    want = tr_enclosed(s.xyz, s.tri, s.ntri);
    memset(&o, 0, sizeof o);
    o.size = tr_size;
    o.size_user = &h;
    o.improve = -1;
    GR_CHECK_OK(ctx, gr_tet_fill(ctx, s.xyz, s.nnode, s.tri, s.ntri, &o, &m, &r));
    for (t = 0; t < m.ntet; t++) {
        const int32_t *v = m.tet + 4 * (size_t)t;
        vol += tr_tet_volume(m.xyz + 3 * (size_t)v[0], m.xyz + 3 * (size_t)v[1],
                             m.xyz + 3 * (size_t)v[2], m.xyz + 3 * (size_t)v[3]);
    }
    printf("  box n 1 at size 0.025: %d tets, %d repairs, volume %.12g of %.12g\n",
           (int)m.ntet, (int)r.nretries, vol, want);
    GR_CHECK(m.ntet > 400000);
    GR_CHECK_NEAR(vol, want, 1e-9);
    tr_check_fill(&s, &m);
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &s);
}

/* graft mesh on a unit box (12 triangles) under one layer 1/64 of its
 * size with fans at every edge (fuzz_vol's found_fill_blowup_box with
 * 1/64 for its 1/512): the front stuck at the 8 corners, and gr_tet_fill
 * stopped after 672 k attempts, 359 k tets; restarted from the boundary
 * with its sizes smoothed it fills them (50 k tets).  4 s at -O2: not in
 * quick runs. */
static void test_mesh_box_corners(void)
{
    gr_shape_opts so;
    gr_vol_params p;
    gr_mesh s, m;
    gr_check_report cr;
    gr_check_opts co;
    if (gr_test_quick()) {
        gr_test_skip("4 s at -O2");
        return;
    }
    memset(&so, 0, sizeof so);
    so.n = 1;
    so.scale = 1;
    gr_mesh_init(&s);
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "box", &so, &s));
    gr_vol_params_default(&p);
    p.first_height = 1.0 / 64;
    p.layers = 1;
    p.growth_ratio = 1;
    p.convex_angle = 0.7 * 215;
    p.surface_size = 0.15 * sqrt(3.0);
    p.farfield = 1.2;
    gr_mesh_init(&m);
    GR_CHECK_OK(ctx, gr_mesh_make(ctx, &s, &p, &m, NULL));
    printf("  box under a 1/64 layer with fans: %d tets, %d prisms, %d pyramids\n",
           (int)m.ntet, (int)m.npri, (int)m.npyr);
    GR_CHECK(m.ntet > 0 && m.ntet < 200000);
    memset(&co, 0, sizeof co);
    co.no_quality = 1;
    co.nthread = 1;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, &co, &cr));
    GR_CHECK(cr.valid);
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &s);
}

/* Node of xyz at x (appended when new). */
static int32_t tr_node(double *xyz, int32_t *n, const double x[3])
{
    int32_t i;
    for (i = 0; i < *n; i++)
        if (memcmp(xyz + 3 * (size_t)i, x, 3 * sizeof(double)) == 0)
            return i;
    memcpy(xyz + 3 * (size_t)*n, x, 3 * sizeof(double));
    return (*n)++;
}

/* Triangle (a, b, c) turned to face the centre of the unit box. */
static void tr_tri_in(const double *xyz, int32_t *tri, int32_t *nt, int32_t a, int32_t b,
                      int32_t c)
{
    const double *p = xyz + 3 * (size_t)a, *q = xyz + 3 * (size_t)b, *r = xyz + 3 * (size_t)c;
    double u[3], v[3], n[3], d = 0;
    int j;
    for (j = 0; j < 3; j++) {
        u[j] = q[j] - p[j];
        v[j] = r[j] - p[j];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    for (j = 0; j < 3; j++)
        d += n[j] * (0.5 - (p[j] + q[j] + r[j]) / 3);
    tri[3 * *nt] = a;
    tri[3 * *nt + 1] = d > 0 ? b : c;
    tri[3 * *nt + 2] = d > 0 ? c : b;
    (*nt)++;
}

/* The unit box with each corner cut c deep: a cap of three triangles
 * round a middle node whose edges are all about c long, and each side an
 * octagon fanned from its centre (needles 0.7 long at the caps).  38
 * nodes, 72 triangles. */
static void tr_capbox(double c, double *xyz, int32_t *nn, int32_t *tri, int32_t *nt)
{
    int ax, side, k, corner;
    *nn = *nt = 0;
    for (ax = 0; ax < 3; ax++)
        for (side = 0; side < 2; side++) {
            int o0 = (ax + 1) % 3, o1 = (ax + 2) % 3, i, j;
            double ctr[3], ang[8];
            int32_t ring[8], m;
            ctr[ax] = side;
            ctr[o0] = ctr[o1] = 0.5;
            m = tr_node(xyz, nn, ctr);
            for (k = 0; k < 8; k++) { /* corner k / 2, cut along o0 or o1 */
                double x[3];
                int u = (k / 2 == 1 || k / 2 == 2), v = (k / 2 >= 2);
                x[ax] = side;
                x[o0] = u;
                x[o1] = v;
                if (k % 2 == 0)
                    x[o0] += u ? -c : c;
                else
                    x[o1] += v ? -c : c;
                ring[k] = tr_node(xyz, nn, x);
                ang[k] = atan2(x[o1] - 0.5, x[o0] - 0.5);
            }
            for (i = 1; i < 8; i++) /* by angle round the centre */
                for (j = i; j > 0 && ang[j - 1] > ang[j]; j--) {
                    double t = ang[j];
                    int32_t r = ring[j];
                    ang[j] = ang[j - 1], ang[j - 1] = t;
                    ring[j] = ring[j - 1], ring[j - 1] = r;
                }
            for (k = 0; k < 8; k++)
                tr_tri_in(xyz, tri, nt, m, ring[k], ring[(k + 1) % 8]);
        }
    for (corner = 0; corner < 8; corner++) {
        double x[3], g[3] = {0, 0, 0};
        int32_t q[3], m;
        for (k = 0; k < 3; k++) {
            int j;
            for (j = 0; j < 3; j++)
                x[j] = corner >> j & 1;
            x[k] += (corner >> k & 1) ? -c : c;
            q[k] = tr_node(xyz, nn, x);
            for (j = 0; j < 3; j++)
                g[j] += x[j] / 3;
        }
        m = tr_node(xyz, nn, g);
        for (k = 0; k < 3; k++)
            tr_tri_in(xyz, tri, nt, m, q[k], q[(k + 1) % 3]);
    }
}

/* The box with caps 0.0005-0.01 deep: the sizes at the caps' middle
 * nodes (0.0007-0.014) grow from there at the gradation, and the front
 * built 24-70 k tets and repaired 2-4 times (0.8-5.6 s at -O2) where the
 * sizes smoothed from the start (none below half a neighbour's) ask for a
 * few hundred: since the front restarts from its boundary with those sizes
 * as soon as its tets outnumber what they ask for 4 times (checked at
 * 20 k tets), it makes 120-151 tets in 0.2 s. */
static void test_fill_cap_box(void)
{
    static const double cut[3] = {0.0005, 0.002, 0.01};
    double xyz[3 * 38];
    int32_t tri[3 * 72], zone[72], nn, nt;
    gr_zone z;
    gr_tet_opts o;
    int i;
    memset(&o, 0, sizeof o);
    o.improve = -1; /* the front's tets (the improvement splits the caps' slivers) */
    memset(&z, 0, sizeof z);
    z.tag = 1;
    z.type = GR_BC_WALL;
    strcpy(z.name, "wall");
    for (i = 0; i < 72; i++)
        zone[i] = 1;
    for (i = 0; i < 3; i++) {
        gr_mesh s, m;
        gr_tet_report r;
        tr_capbox(cut[i], xyz, &nn, tri, &nt);
        GR_CHECK_EQ((int)nn, 38);
        GR_CHECK_EQ((int)nt, 72);
        gr_mesh_init(&s);
        s.xyz = xyz;
        s.nnode = nn;
        s.tri = tri;
        s.ntri = nt;
        s.tri_zone = zone;
        s.nzone = 1;
        s.zone = &z;
        GR_CHECK_OK(ctx, gr_tet_fill(ctx, xyz, nn, tri, nt, &o, &m, &r));
        printf("  box with caps %g deep: %d tets, %d repairs, dihedral %.2f..%.2f\n", cut[i],
               (int)m.ntet, (int)r.nretries, r.min_dihedral, r.max_dihedral);
        GR_CHECK(m.ntet > 0 && m.ntet < 2000);
        tr_check_fill(&s, &m);
        gr_mesh_free(ctx, &m);
    }
}

/* A sphere of faces 0.04 (4468 triangles) filled at a constant size 1:
 * refused after 5.8 s at -O2 ("the front keeps refining ... or its
 * repairs do not close it"); still stuck at repair round 2, it starts
 * again with the size function capped by the boundary's sizes grown at
 * the gradation: 33 k tets in 1.2 s.  Not in quick runs. */
static void test_fill_coarse_size_fn(void)
{
    gr_shape_opts so;
    gr_surf_opts o;
    gr_mesh bg, s;
    gr_tet_opts to;
    double one = 1;
    int32_t t;
    if (gr_test_quick()) {
        gr_test_skip("1.2 s at -O2");
        return;
    }
    memset(&so, 0, sizeof so);
    so.scale = 1;
    so.size = 0.04;
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "sphere", &so, &bg));
    memset(&o, 0, sizeof o);
    o.size = 0.04;
    GR_CHECK_OK(ctx, gr_surf_mesh(ctx, &bg, &o, &s, NULL));
    gr_mesh_free(ctx, &bg);
    for (t = 0; t < s.ntri; t++) { /* inwards */
        int32_t x = s.tri[3 * t + 1];
        s.tri[3 * t + 1] = s.tri[3 * t + 2];
        s.tri[3 * t + 2] = x;
    }
    memset(&to, 0, sizeof to);
    to.size = tr_size;
    to.size_user = &one;
    to.improve = -1;
    tr_fill("sphere 0.04 at size 1", &s, &to);
    gr_mesh_free(ctx, &s);
}

int main(void)
{
    gr_ctx_create(&ctx);
    GR_RUN(test_repair_stuck_plate);
    GR_RUN(test_fill_thin);
    GR_RUN(test_fill_fine_box);
    GR_RUN(test_mesh_box_corners);
    GR_RUN(test_fill_cap_box);
    GR_RUN(test_fill_coarse_size_fn);
    gr_ctx_destroy(ctx);
    return gr_test_end("test_aft_repair");
}
