/* test_layers.c - prism layers on test shapes: every element positive, the
 * layer mesh alone valid and closed (wall + top + symmetry faces), the top
 * surface free of self-intersection, first heights kept where the stacks
 * were not reduced, symmetry quads exactly on the plane, stacks reduced in
 * narrow gaps, multiple marching directions on sharp trailing edges only,
 * bad input refused.  GRAFT_LAYERS_DUMP=dir writes each result there,
 * GRAFT_LAYERS_LOG=1 prints the log. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "blunt_tips.h"
#include "core/ctx.h"
#include "mesh/mesh.h"

#define LT_TOP 100
#define LT_SYM 101

static gr_ctx *lt_ctx;

/* A coarse surface mesh of a shape. */
/* The blunt-tip tests bulge the tip caps of the remesher's surface (the
 * front's tip triangulation folds under that bulge). */
static int32_t lt_surf_method = GR_SURF_DEFAULT;

static int lt_wall(const char *kind, const gr_shape_opts *so, double h, gr_mesh *wall)
{
    gr_mesh bg;
    gr_surf_opts o;
    int rc;
    gr_mesh_init(&bg);
    gr_mesh_init(wall);
    rc = gr_shape_make(lt_ctx, kind, so, &bg);
    if (rc) {
        gr_mesh_free(lt_ctx, &bg);
        return rc;
    }
    memset(&o, 0, sizeof o);
    o.size = h;
    o.method = lt_surf_method;
    rc = gr_surf_mesh(lt_ctx, &bg, &o, wall, NULL);
    gr_mesh_free(lt_ctx, &bg);
    return rc;
}

static void lt_opts(gr_layer_opts *o, double h0, int32_t n)
{
    memset(o, 0, sizeof *o);
    o->first_height = h0;
    o->growth_ratio = 1.2;
    o->layers = n;
    o->sym_axis = -1;
}

static void lt_dump(const char *name, const gr_mesh *m)
{
    const char *dir = getenv("GRAFT_LAYERS_DUMP");
    char path[512];
    if (!dir)
        return;
    snprintf(path, sizeof path, "%s/%s.vtu", dir, name);
    if (gr_mesh_write(lt_ctx, path, m, NULL) != GR_OK)
        printf("dump %s: %s\n", path, gr_ctx_message(lt_ctx));
}

/* The layer mesh with its top faces turned to point into the prisms, as
 * gr_mesh_check wants of a boundary. */
static void lt_check_valid(const gr_mesh *m)
{
    gr_mesh c;
    gr_check_report r;
    int32_t i, t;
    GR_CHECK_OK(lt_ctx, gr_mesh_copy(lt_ctx, &c, m));
    for (i = 0; i < c.ntri; i++)
        if (c.tri_zone[i] == LT_TOP) {
            t = c.tri[3 * i + 1];
            c.tri[3 * i + 1] = c.tri[3 * i + 2];
            c.tri[3 * i + 2] = t;
        }
    GR_CHECK_OK(lt_ctx, gr_mesh_check(lt_ctx, &c, NULL, &r));
    GR_CHECK(r.valid);
    if (!r.valid) {
        int k;
        for (k = 0; k < GR_ISSUE_COUNT; k++)
            if (r.issue[k])
                printf("  issue %s: %lld\n", gr_check_issue_name(k), (long long)r.issue[k]);
        for (k = 0; k < r.nlisted; k++)
            printf("  listed %s id %lld at %g %g %g\n", gr_check_issue_name(r.listed[k].issue),
                   (long long)r.listed[k].id, r.listed[k].xyz[0], r.listed[k].xyz[1],
                   r.listed[k].xyz[2]);
    }
    GR_CHECK_EQ(r.issue[GR_ISSUE_INVERTED], 0);
    gr_mesh_free(lt_ctx, &c);
}

/* The top triangles alone: a consistently oriented two-manifold, closed
 * unless open on the symmetry plane, with no pair crossing. */
static void lt_check_top(const gr_mesh *m, int open)
{
    gr_mesh s;
    gr_check_report r;
    gr_check_opts co;
    int64_t cnt;
    int32_t a, b, i, n = 0, nn = 0, *map = (int32_t *)malloc(sizeof(int32_t) * (size_t)m->nnode);
    int k;
    gr_mesh_init(&s);
    s.tri = (int32_t *)malloc(3 * sizeof(int32_t) * (size_t)m->ntri);
    s.tri_zone = (int32_t *)malloc(sizeof(int32_t) * (size_t)m->ntri);
    s.xyz = (double *)malloc(3 * sizeof(double) * (size_t)m->nnode);
    for (i = 0; i < m->nnode; i++)
        map[i] = -1;
    for (i = 0; i < m->ntri; i++)
        if (m->tri_zone[i] == LT_TOP) {
            for (k = 0; k < 3; k++) {
                int32_t v = m->tri[3 * i + k];
                if (map[v] < 0) {
                    memcpy(s.xyz + 3 * nn, m->xyz + 3 * v, 3 * sizeof(double));
                    map[v] = nn++;
                }
                s.tri[3 * n + k] = map[v];
            }
            s.tri_zone[n++] = LT_TOP;
        }
    s.ntri = n;
    s.nnode = nn;
    GR_CHECK(n > 0);
    GR_CHECK_OK(lt_ctx, gr_surface_intersections(lt_ctx, &s, &cnt, &a, &b));
    GR_CHECK_EQ(cnt, 0);
    memset(&co, 0, sizeof co);
    co.allow_open = open;
    co.no_quality = 1;
    GR_CHECK_OK(lt_ctx, gr_mesh_check(lt_ctx, &s, &co, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_ORIENT], 0);
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_MULTI_EDGE], 0);
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_DEGENERATE], 0);
    if (!open)
        GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_OPEN_EDGE], 0);
    free(s.tri);
    free(s.tri_zone);
    free(s.xyz);
    free(map);
}

static void lt_check_all(const char *name, const gr_mesh *wall, const gr_mesh *m,
                         const gr_layer_opts *o, const gr_layer_report *r)
{
    int32_t i;
    int64_t npos = 0, nel = 0;
    lt_dump(name, m);
    for (i = 0; i < wall->nnode; i++)
        GR_CHECK(memcmp(m->xyz + 3 * i, wall->xyz + 3 * i, 3 * sizeof(double)) == 0);
    for (i = 0; i < m->npri; i++, nel++)
        npos += gr_elem_positive(GR_PRI, m->xyz, m->pri + 6 * i);
    for (i = 0; i < m->npyr; i++, nel++)
        npos += gr_elem_positive(GR_PYR, m->xyz, m->pyr + 5 * i);
    for (i = 0; i < m->ntet; i++, nel++)
        npos += gr_elem_positive(GR_TET, m->xyz, m->tet + 4 * i);
    GR_CHECK_EQ(npos, nel);
    GR_CHECK(m->npri >= wall->ntri * r->nlayers);
    GR_CHECK_EQ(r->nwall_faces, wall->ntri);
    lt_check_valid(m);
    lt_check_top(m, o->sym_axis >= 0);
    GR_CHECK(r->min_jac_ratio >= 0.1);
    (void)o;
    printf("  %s: %d faces, %d prisms, %d pyr, %d tet, reduced %d (%d at ridge ends), multi "
           "%d/%d, sym quads %d, fh_ok %.3f, jac %.3f, %.3f s\n",
           name, (int)r->nwall_faces, (int)m->npri, (int)m->npyr, (int)m->ntet,
           (int)r->nreduced, (int)r->nridge_end_faces, (int)r->nmulti_nodes, (int)r->nmulti_dirs, (int)r->nsym_quads,
           r->first_height_ok, r->min_jac_ratio, r->seconds);
}

static void lt_run(const char *name, const char *kind, const gr_shape_opts *so, double h,
                   gr_layer_opts *o, gr_layer_report *r, gr_mesh *wall, gr_mesh *m)
{
    GR_CHECK_OK(lt_ctx, lt_wall(kind, so, h, wall));
    gr_mesh_init(m);
    GR_CHECK_OK(lt_ctx, gr_layers_make(lt_ctx, wall, o, LT_TOP, LT_SYM, m, r));
    if (m->nnode)
        lt_check_all(name, wall, m, o, r);
}

static void test_box(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    lt_opts(&o, 0.005, 6);
    lt_run("box", "box", NULL, 0.2, &o, &r, &w, &m);
    GR_CHECK_EQ(r.nlayers, 6);
    GR_CHECK_EQ(r.nreduced, 0);
    GR_CHECK(r.first_height_ok >= 0.99);
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

static void test_sphere(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    lt_opts(&o, 0.002, 8);
    lt_run("sphere", "sphere", NULL, 0.15, &o, &r, &w, &m);
    GR_CHECK_EQ(r.nmulti_nodes, 0);
    GR_CHECK_EQ(r.nreduced, 0);
    GR_CHECK(r.first_height_ok >= 0.99);
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

/* Symmetry faces: every quad and triangle of zone LT_SYM exactly on the plane. */
static void lt_check_sym(const gr_mesh *m, int axis, double value)
{
    int32_t i, off = 0;
    int k;
    for (i = 0; i < m->nquad; i++) {
        GR_CHECK_EQ(m->quad_zone[i], LT_SYM);
        for (k = 0; k < 4; k++)
            off += m->xyz[3 * m->quad[4 * i + k] + axis] != value;
    }
    for (i = 0; i < m->ntri; i++)
        if (m->tri_zone[i] == LT_SYM)
            for (k = 0; k < 3; k++)
                off += m->xyz[3 * m->tri[3 * i + k] + axis] != value;
    GR_CHECK_EQ(off, 0);
}

/* layers = 0: the count from total_height, the top near that height. */
static void test_total_height(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    lt_opts(&o, 0.002, 0);
    o.total_height = 0.05;
    lt_run("total", "sphere", NULL, 0.2, &o, &r, &w, &m);
    GR_CHECK_EQ(r.nlayers, 10); /* 0.002 (1.2^10 - 1) / 0.2 = 0.0519, nearest to 0.05 */
    if (m.nnode) {
        double hmin = 1, hmax = 0;
        int32_t i;
        int k;
        for (i = 0; i < m.ntri; i++)
            if (m.tri_zone[i] == LT_TOP)
                for (k = 0; k < 3; k++) {
                    const double *p = m.xyz + 3 * m.tri[3 * i + k];
                    double h = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 0.5;
                    hmin = fmin(hmin, h);
                    hmax = fmax(hmax, h);
                }
        /* steps are scaled per node to keep the first height on every
         * face of this coarse sphere: the total varies by a few % */
        GR_CHECK_NEAR(hmin, 0.05, 0.006);
        GR_CHECK_NEAR(hmax, 0.05, 0.006);
    }
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

static void test_naca(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    gr_shape_opts so;
    memset(&so, 0, sizeof so);
    so.n = 12;
    so.span = 1;
    lt_opts(&o, 0.002, 6);
    lt_run("naca", "naca", &so, 0.12, &o, &r, &w, &m);
    GR_CHECK(r.nmulti_nodes > 0);
    GR_CHECK(r.nmulti_dirs > 2 * r.nmulti_nodes);
    GR_CHECK(m.npyr > 0);
    /* the step vectors are fitted to the first height on every face (fan
     * ends in length only): measured 100% */
    GR_CHECK(r.first_height_ok >= 0.99);
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

/* convex_angle 85 on a wing whose tips bulge (blunt rims): the trailing
 * edge ends at smooth nodes (on flat 90-degree tips it would go on round
 * the rims and end in corners): the wedges taper to one direction,
 * and every layer of the faces around those ends is a pyramid and a
 * tetrahedron (no quad joins a fan column to the end's column). */
static void test_ridge_ends(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    gr_shape_opts so;
    memset(&so, 0, sizeof so);
    so.n = 12;
    so.span = 1;
    lt_opts(&o, 0.002, 6);
    o.convex_angle = 85;
    lt_surf_method = GR_SURF_REMESH;
    GR_CHECK_OK(lt_ctx, lt_wall("naca", &so, 0.12, &w));
    lt_surf_method = GR_SURF_DEFAULT;
    tv_blunt_tips(&w, 0.5, 0.05);
    gr_mesh_init(&m);
    GR_CHECK_OK(lt_ctx, gr_layers_make(lt_ctx, &w, &o, LT_TOP, LT_SYM, &m, &r));
    if (m.nnode)
        lt_check_all("ridge_ends", &w, &m, &o, &r);
    GR_CHECK(r.nmulti_nodes > 0);
    GR_CHECK(m.npyr > 0);
    /* the faces at ridge ends have no prism stack: counted as reduced */
    GR_CHECK(r.nridge_end_faces > 0);
    GR_CHECK(r.nreduced >= r.nridge_end_faces);
    GR_CHECK(r.first_height_ok >= 0.8); /* measured 82.5%: 63 of the 736 faces at the
                                           bulges' ridge ends */
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

static void test_naca_half(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    gr_shape_opts so;
    memset(&so, 0, sizeof so);
    so.n = 12;
    so.span = 1;
    so.half = 1;
    lt_opts(&o, 0.002, 6);
    o.sym_axis = 1;
    o.sym_value = 0;
    lt_run("naca_half", "naca", &so, 0.12, &o, &r, &w, &m);
    GR_CHECK(r.nsym_quads > 0);
    GR_CHECK_EQ(r.nsym_quads, m.nquad);
    lt_check_sym(&m, 1, 0.0);
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

static void test_nacelle(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    gr_shape_opts so;
    memset(&so, 0, sizeof so);
    so.n = 16;
    lt_opts(&o, 0.002, 6);
    lt_run("nacelle", "nacelle", &so, 0.15, &o, &r, &w, &m);
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

/* Append b's nodes and triangles to a (zones of b must differ). */
static void lt_merge(gr_mesh *a, const gr_mesh *b)
{
    int32_t i;
    double *x = (double *)gr_alloc(lt_ctx, 3 * (size_t)(a->nnode + b->nnode), sizeof(double));
    int32_t *t = (int32_t *)gr_alloc(lt_ctx, 3 * (size_t)(a->ntri + b->ntri), sizeof(int32_t));
    int32_t *z = (int32_t *)gr_alloc(lt_ctx, (size_t)(a->ntri + b->ntri), sizeof(int32_t));
    memcpy(x, a->xyz, 3 * (size_t)a->nnode * sizeof(double));
    memcpy(x + 3 * a->nnode, b->xyz, 3 * (size_t)b->nnode * sizeof(double));
    memcpy(t, a->tri, 3 * (size_t)a->ntri * sizeof(int32_t));
    memcpy(z, a->tri_zone, (size_t)a->ntri * sizeof(int32_t));
    for (i = 0; i < 3 * b->ntri; i++)
        t[3 * a->ntri + i] = b->tri[i] + a->nnode;
    for (i = 0; i < b->ntri; i++)
        z[a->ntri + i] = b->tri_zone[i] + 50;
    for (i = 0; i < b->nzone; i++) {
        char name[GR_NAME_MAX];
        snprintf(name, sizeof name, "b_%.40s", b->zone[i].name);
        GR_CHECK_OK(lt_ctx, gr_mesh_add_zone(lt_ctx, a, b->zone[i].tag + 50, GR_BC_WALL, name));
    }
    gr_free(lt_ctx, a->xyz);
    gr_free(lt_ctx, a->tri);
    gr_free(lt_ctx, a->tri_zone);
    a->xyz = x;
    a->tri = t;
    a->tri_zone = z;
    a->nnode += b->nnode;
    a->ntri += b->ntri;
}

/* Two unit boxes 0.02 apart, layers of total height ~0.066: the stacks in
 * the gap are lowered (each to under half the gap), most others not. */
static void test_gap(void)
{
    gr_mesh w, w2, m;
    gr_layer_opts o;
    gr_layer_report r;
    gr_shape_opts so;
    memset(&so, 0, sizeof so);
    so.at[0] = 1.02;
    GR_CHECK_OK(lt_ctx, lt_wall("box", NULL, 0.2, &w));
    GR_CHECK_OK(lt_ctx, lt_wall("box", &so, 0.2, &w2));
    lt_merge(&w, &w2);
    lt_opts(&o, 0.004, 8);
    gr_mesh_init(&m);
    GR_CHECK_OK(lt_ctx, gr_layers_make(lt_ctx, &w, &o, LT_TOP, LT_SYM, &m, &r));
    if (m.nnode) {
        int32_t i, ngap = 0, nmax = 0;
        lt_check_all("gap", &w, &m, &o, &r);
        int32_t nfar = 0;
        GR_CHECK(r.nreduced > 0);
        GR_CHECK(r.nreduced < r.nwall_faces);
        /* the far sides keep the full total height (0.0660) */
        for (i = 0; i < m.ntri; i++)
            if (m.tri_zone[i] == LT_TOP) {
                int k;
                for (k = 0; k < 3; k++)
                    nfar += m.xyz[3 * m.tri[3 * i + k]] < -0.5 - 0.0659;
            }
        GR_CHECK(nfar > 0);
        /* no top node inside the gap's other half: x in (0.5, 0.52) from the
         * left box's side x = 0.5 stays below 0.51 */
        for (i = w.nnode; i < m.nnode; i++) {
            const double *p = m.xyz + 3 * i;
            if (fabs(p[1]) < 0.4 && fabs(p[2]) < 0.4 && p[0] > 0.5 && p[0] < 0.52) {
                ngap++;
                nmax += p[0] > 0.5095 && p[0] < 0.5105;
            }
        }
        GR_CHECK(ngap > 0);
        GR_CHECK_EQ(nmax, 0);
    }
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &w2);
    gr_mesh_free(lt_ctx, &m);
}

/* An L-shaped block (two concave edges of 270 degrees, concave corners),
 * refined by the surface mesher. */
static void lt_lblock(gr_mesh *bg)
{
    static const double P[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
    static const int32_t cap[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};
    int32_t i, t = 0;
    gr_mesh_init(bg);
    bg->nnode = 12;
    bg->ntri = 20;
    bg->xyz = (double *)gr_alloc(lt_ctx, 36, sizeof(double));
    bg->tri = (int32_t *)gr_alloc(lt_ctx, 60, sizeof(int32_t));
    bg->tri_zone = (int32_t *)gr_alloc(lt_ctx, 20, sizeof(int32_t));
    for (i = 0; i < 6; i++) {
        bg->xyz[3 * i] = bg->xyz[3 * (i + 6)] = P[i][0];
        bg->xyz[3 * i + 1] = bg->xyz[3 * (i + 6) + 1] = P[i][1];
        bg->xyz[3 * i + 2] = 0;
        bg->xyz[3 * (i + 6) + 2] = 1;
    }
    for (i = 0; i < 4; i++, t += 2) {
        /* bottom (outward = -z: clockwise seen from above), top */
        bg->tri[3 * t] = cap[i][0];
        bg->tri[3 * t + 1] = cap[i][2];
        bg->tri[3 * t + 2] = cap[i][1];
        bg->tri[3 * t + 3] = cap[i][0] + 6;
        bg->tri[3 * t + 4] = cap[i][1] + 6;
        bg->tri[3 * t + 5] = cap[i][2] + 6;
    }
    for (i = 0; i < 6; i++, t += 2) {
        int32_t a = i, b = (i + 1) % 6;
        bg->tri[3 * t] = a;
        bg->tri[3 * t + 1] = b;
        bg->tri[3 * t + 2] = b + 6;
        bg->tri[3 * t + 3] = a;
        bg->tri[3 * t + 4] = b + 6;
        bg->tri[3 * t + 5] = a + 6;
    }
    for (i = 0; i < 20; i++)
        bg->tri_zone[i] = 1;
    GR_CHECK_OK(lt_ctx, gr_mesh_add_zone(lt_ctx, bg, 1, GR_BC_WALL, "lblock"));
}

/* Concave edges: converging directions; thick layers (total 0.79 on a
 * 0.25 mesh, arms 1 wide) are lowered there. */
static void test_concave(void)
{
    gr_mesh bg, w, m;
    gr_surf_opts so;
    gr_layer_opts o;
    gr_layer_report r;
    lt_lblock(&bg);
    memset(&so, 0, sizeof so);
    so.size = 0.25;
    gr_mesh_init(&w);
    GR_CHECK_OK(lt_ctx, gr_surf_mesh(lt_ctx, &bg, &so, &w, NULL));
    lt_opts(&o, 0.02, 12);
    gr_mesh_init(&m);
    GR_CHECK_OK(lt_ctx, gr_layers_make(lt_ctx, &w, &o, LT_TOP, LT_SYM, &m, &r));
    if (m.nnode) {
        lt_check_all("concave", &w, &m, &o, &r);
        GR_CHECK(r.nreduced > 0);
        GR_CHECK(r.nmulti_nodes > 0);
    }
    gr_mesh_free(lt_ctx, &bg);
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &m);
}

/* Thin devices without their plate: sharp edges all round, corners. */
static void test_devices(void)
{
    static const char *kinds[2] = {"vg", "chine"};
    int i;
    for (i = 0; i < 2; i++) {
        gr_mesh w, m;
        gr_layer_opts o;
        gr_layer_report r;
        gr_shape_opts so;
        memset(&so, 0, sizeof so);
        so.n = 8;
        lt_opts(&o, 0.001, 5);
        lt_run(kinds[i], kinds[i], &so, 0.08, &o, &r, &w, &m);
        GR_CHECK(r.nmulti_nodes > 0);
        gr_mesh_free(lt_ctx, &w);
        gr_mesh_free(lt_ctx, &m);
    }
}

/* A wall that crosses itself (two overlapping boxes) is refused. */
static void test_crossing(void)
{
    gr_mesh w, w2, m;
    gr_layer_opts o;
    gr_shape_opts so;
    memset(&so, 0, sizeof so);
    so.at[0] = 0.5;
    GR_CHECK_OK(lt_ctx, gr_shape_make(lt_ctx, "box", NULL, &w));
    GR_CHECK_OK(lt_ctx, gr_shape_make(lt_ctx, "box", &so, &w2));
    lt_merge(&w, &w2);
    lt_opts(&o, 0.01, 3);
    gr_mesh_init(&m);
    GR_CHECK_EQ(gr_layers_make(lt_ctx, &w, &o, LT_TOP, LT_SYM, &m, NULL), GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(lt_ctx), "crosses itself") != NULL);
    gr_mesh_free(lt_ctx, &w);
    gr_mesh_free(lt_ctx, &w2);
}

static void test_bad_input(void)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_shape_opts so;
    int rc;
    memset(&so, 0, sizeof so);
    so.n = 8;
    so.span = 1;
    so.half = 1;
    GR_CHECK_OK(lt_ctx, lt_wall("naca", &so, 0.2, &w));
    lt_opts(&o, 0.002, 4);
    gr_mesh_init(&m);
    rc = gr_layers_make(lt_ctx, &w, &o, LT_TOP, LT_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(lt_ctx), "open wall surface") != NULL);
    GR_CHECK_EQ(m.nnode, 0);
    o.sym_axis = 2; /* the wrong plane */
    rc = gr_layers_make(lt_ctx, &w, &o, LT_TOP, LT_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EGEOM);
    o.sym_axis = 1;
    o.first_height = 0;
    rc = gr_layers_make(lt_ctx, &w, &o, LT_TOP, LT_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EINVAL);
    o.first_height = 0.002;
    rc = gr_layers_make(lt_ctx, &w, &o, w.zone[0].tag, LT_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EINVAL);
    gr_mesh_free(lt_ctx, &w);
}

static void lt_log(void *user, int level, const char *msg)
{
    (void)user;
    (void)level;
    printf("  log: %s\n", msg);
}

static long lt_fail_at, lt_calls;

static void *lt_failing_realloc(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (++lt_calls == lt_fail_at)
        return NULL;
    return realloc(ptr, size);
}

/* Every allocation failing in turn: GR_ENOMEM (or GR_OK when only a
 * shrink-to-fit failed), nothing leaked (ASan), the output untouched.  A box (ridges, corners) and a half wing (symmetry). */
static void test_alloc_failures(void)
{
    gr_mesh w[2];
    gr_shape_opts so;
    gr_layer_opts o[2];
    int which;
    memset(&so, 0, sizeof so);
    so.n = 1;
    GR_CHECK_OK(lt_ctx, gr_shape_make(lt_ctx, "box", &so, &w[0]));
    so.n = 4;
    so.half = 1;
    so.span = 1;
    GR_CHECK_OK(lt_ctx, gr_shape_make(lt_ctx, "naca", &so, &w[1]));
    lt_opts(&o[0], 0.01, 3);
    lt_opts(&o[1], 0.002, 3);
    o[1].sym_axis = 1;
    for (which = 0; which < 2; which++) {
        gr_ctx *ctx;
        gr_mesh m;
        long k, n, nok = 0;
        lt_fail_at = -1;
        lt_calls = 0;
        gr_ctx_create_with(&ctx, lt_failing_realloc, NULL);
        gr_mesh_init(&m);
        GR_CHECK_OK(ctx, gr_layers_make(ctx, &w[which], &o[which], LT_TOP, LT_SYM, &m, NULL));
        GR_CHECK(m.npri > 0);
        gr_mesh_free(ctx, &m);
        gr_ctx_destroy(ctx);
        n = lt_calls;
        GR_CHECK(n > 10);
        if (getenv("GRAFT_LAYERS_LOG"))
            printf("  alloc failures: %ld allocations\n", n);
        for (k = 2; k <= n; k++) {
            int rc;
            lt_fail_at = k;
            lt_calls = 0;
            gr_ctx_create_with(&ctx, lt_failing_realloc, NULL);
            rc = gr_layers_make(ctx, &w[which], &o[which], LT_TOP, LT_SYM, &m, NULL);
            /* a failed shrink-to-fit is not an error */
            if (rc == GR_OK) {
                nok++;
                GR_CHECK(m.npri > 0);
                gr_mesh_free(ctx, &m);
            } else {
                GR_CHECK_EQ(rc, GR_ENOMEM);
                GR_CHECK_EQ(m.nnode, 0);
            }
            gr_ctx_destroy(ctx);
            if (rc != GR_OK && rc != GR_ENOMEM)
                break;
        }
        GR_CHECK(nok < n / 4);
        gr_mesh_free(lt_ctx, &w[which]);
    }
}

int main(void)
{
    if (gr_ctx_create(&lt_ctx) != GR_OK)
        return 1;
    if (getenv("GRAFT_LAYERS_LOG"))
        gr_ctx_set_log(lt_ctx, lt_log, NULL);
    GR_RUN(test_box);
    GR_RUN(test_sphere);
    GR_RUN(test_total_height);
    GR_RUN(test_naca);
    GR_RUN(test_ridge_ends);
    GR_RUN(test_naca_half);
    GR_RUN(test_nacelle);
    GR_RUN(test_gap);
    GR_RUN(test_concave);
    GR_RUN(test_devices);
    GR_RUN(test_crossing);
    GR_RUN(test_bad_input);
    GR_RUN(test_alloc_failures);
    gr_ctx_destroy(lt_ctx);
    return gr_test_end("test_layers");
}
