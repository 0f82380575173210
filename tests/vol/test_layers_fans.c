/* test_layers_fans.c - the cells the layers make at sharp convex ridges
 * (fans, corners, tents), checked against issue 5's must-show: every
 * tetrahedron and pyramid with dihedral angles in [5, 170] degrees (the
 * construction aims at [10, 160]) and every prism's smallest corner
 * Jacobian at least 0.1 of its mean, on shapes whose ridges do not end at
 * smooth nodes (a box's edges and corners, a closed wing's trailing edge
 * meeting its tips, a half wing on its symmetry plane, a nacelle's lips,
 * a vortex generator and a chine on their plates).  Where a ridge does end
 * (convex_angle 85 on a wing with bulged tips, where no sharp edge takes
 * the trailing edge on) the taper's cells are still slivers: only the
 * fans' cells away from the ends are checked there.  GRAFT_LAYERS_LOG=1
 * prints the log. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "blunt_tips.h"
#include "geom/measure.h"

#define LF_TOP 100
#define LF_SYM 101

static gr_ctx *lf_ctx;

static void lf_log(void *user, int level, const char *msg)
{
    (void)user;
    (void)level;
    printf("    %s\n", msg);
}

/* The blunt-tip tests bulge the tip caps of the remesher's surface (the
 * front's tip triangulation folds under that bulge). */
static int32_t lf_surf_method = GR_SURF_DEFAULT;

/* The wall of a shape, remeshed at size h. */
static int lf_wall(const char *kind, const gr_shape_opts *so, double h, gr_mesh *wall)
{
    gr_mesh bg;
    gr_surf_opts o;
    int rc;
    gr_mesh_init(&bg);
    gr_mesh_init(wall);
    rc = gr_shape_make(lf_ctx, kind, so, &bg);
    if (!rc) {
        memset(&o, 0, sizeof o);
        o.size = h;
        o.method = lf_surf_method;
        rc = gr_surf_mesh(lf_ctx, &bg, &o, wall, NULL);
    }
    gr_mesh_free(lf_ctx, &bg);
    return rc;
}

typedef struct lf_fig {
    int32_t n;         /* cells counted */
    double mn, mx;     /* their dihedral angles, degrees */
} lf_fig;

/* 1 when a node of the cell is marked in near (NULL: none). */
static int lf_at(const int32_t *c, int nv, const uint8_t *near)
{
    int k;
    for (k = 0; near && k < nv; k++)
        if (near[c[k]])
            return 1;
    return 0;
}

static void lf_kind(const gr_mesh *m, int kind, const uint8_t *skip, lf_fig *f)
{
    int nv = kind == GR_TET ? 4 : 5;
    int32_t n = kind == GR_TET ? m->ntet : m->npyr, i;
    const int32_t *c = kind == GR_TET ? m->tet : m->pyr;
    f->n = 0;
    f->mn = 180;
    f->mx = 0;
    for (i = 0; i < n; i++) {
        gr_elem_meas e;
        if (lf_at(c + nv * i, nv, skip))
            continue;
        gr_elem_measure_all(kind, m->xyz, c + nv * i, &e);
        f->n++;
        f->mn = fmin(f->mn, e.dih_min);
        f->mx = fmax(f->mx, e.dih_max);
    }
}

/* Layers on the wall of kind; the tetrahedra and pyramids (those with no
 * node near a ridge end when ends > 0: within ends of one) checked. */
static void lf_case(const char *name, const char *kind, int n, int half, double h, double h0,
                    int32_t layers, double convex, double ends)
{
    gr_mesh w, m;
    gr_layer_opts o;
    gr_layer_report r;
    gr_shape_opts so;
    lf_fig ft, fp;
    uint8_t *skip = NULL;
    int32_t i;
    memset(&so, 0, sizeof so);
    so.n = n;
    so.span = strcmp(kind, "naca") == 0 ? 1 : 0;
    so.half = half;
    lf_surf_method = ends > 0 ? GR_SURF_REMESH : GR_SURF_DEFAULT;
    GR_CHECK_OK(lf_ctx, lf_wall(kind, &so, h, &w));
    if (ends > 0)
        tv_blunt_tips(&w, 0.5, 0.05);
    memset(&o, 0, sizeof o);
    o.first_height = h0;
    o.growth_ratio = 1.2;
    o.layers = layers;
    o.convex_angle = convex;
    o.sym_axis = half ? 1 : -1;
    gr_mesh_init(&m);
    GR_CHECK_OK(lf_ctx, gr_layers_make(lf_ctx, &w, &o, LF_TOP, LF_SYM, &m, &r));
    if (!m.nnode) {
        gr_mesh_free(lf_ctx, &w);
        return;
    }
    if (ends > 0) {
        /* the nodes near the tips (|y| = span / 2), where the ridges end
         * (the trailing edge, and short ridges round the leading edge) */
        skip = (uint8_t *)calloc((size_t)m.nnode, 1);
        for (i = 0; i < m.nnode; i++) {
            const double *p = m.xyz + 3 * i;
            skip[i] = fabs(fabs(p[1]) - 0.5) < ends;
        }
    }
    lf_kind(&m, GR_TET, skip, &ft);
    lf_kind(&m, GR_PYR, skip, &fp);
    printf("  %s: %d prisms, %d pyramids %.2f..%.2f, %d tetrahedra %.2f..%.2f degrees (of "
           "%d and %d), prism Jacobian %.3f of its mean; %d multi nodes\n",
           name, (int)m.npri, (int)fp.n, fp.mn, fp.mx, (int)ft.n, ft.mn, ft.mx, (int)m.npyr,
           (int)m.ntet, r.min_jac_ratio, (int)r.nmulti_nodes);
    GR_CHECK(r.nmulti_nodes > 0);
    GR_CHECK(fp.n > 0);
    GR_CHECK(fp.mn >= 5.0);
    GR_CHECK(fp.mx <= 170.0);
    GR_CHECK(ft.n == 0 || ft.mn >= 5.0);
    GR_CHECK(ft.n == 0 || ft.mx <= 170.0);
    GR_CHECK(r.min_jac_ratio >= 0.1);
    free(skip);
    gr_mesh_free(lf_ctx, &w);
    gr_mesh_free(lf_ctx, &m);
}

static void test_box(void)
{
    lf_case("box", "box", 4, 0, 0.25, 0.005, 4, 100, 0);
}

static void test_wing(void)
{
    lf_case("naca", "naca", 12, 0, 0.12, 0.002, 6, 100, 0);
}

static void test_wing_half(void)
{
    lf_case("naca_half", "naca", 12, 1, 0.12, 0.002, 6, 100, 0);
}

static void test_nacelle(void)
{
    lf_case("nacelle", "nacelle", 16, 0, 0.15, 0.002, 6, 100, 0);
}

static void test_devices(void)
{
    lf_case("vg", "vg", 8, 0, 0.08, 0.001, 5, 100, 0);
    lf_case("chine", "chine", 8, 0, 0.08, 0.001, 5, 100, 0);
}

/* The trailing edge ends at the bulged tips (convex_angle 85), and so may
 * short ridges round the leading edge: the fans' cells are checked 0.15
 * and more from the tips. */
static void test_ridge_ends(void)
{
    lf_case("ridge_ends", "naca", 12, 0, 0.12, 0.002, 6, 85, 0.15);
}

/* The demo's half model (wing, body, pylon, nacelle) united and meshed at
 * size 0.15, gradation 1.5, finer in the nbox boxes, into w. */
static void lf_wbn_wall(int nbox, gr_size_box *box, gr_mesh *w)
{
    gr_mesh bg, u;
    gr_shape_opts so;
    gr_surf_opts o;
    int64_t nx = 0;
    memset(&so, 0, sizeof so);
    so.half = 1;
    gr_mesh_init(&bg);
    gr_mesh_init(&u);
    gr_mesh_init(w);
    GR_CHECK_OK(lf_ctx, gr_shape_make(lf_ctx, "wbn", &so, &bg));
    GR_CHECK_OK(lf_ctx, gr_surf_union(lf_ctx, &bg, 1, 0.0, &u, &nx));
    memset(&o, 0, sizeof o);
    o.size = 0.15;
    o.gradation = 1.5;
    o.nbox = nbox;
    o.box = box;
    GR_CHECK_OK(lf_ctx, gr_surf_mesh(lf_ctx, nx > 0 ? &u : &bg, &o, w, NULL));
    gr_mesh_free(lf_ctx, &bg);
    gr_mesh_free(lf_ctx, &u);
}

/* The demo's half model (wing, body, pylon, nacelle) with faces of 0.04
 * round its 7 ridge ends (a stack is about 0.0074 tall): the split cells
 * of the faces at a ridge end must be oriented as their prisms, not at the
 * probe heights (with which, at the wing root's trailing edge, the layers
 * still folded after every repair). */
static void test_ridge_end_small_faces(void)
{
    gr_mesh w, m;
    gr_layer_opts lo;
    gr_layer_report r;
    static const double end[7][3] = {{6.62716, 0.559297, -0.201068},
                                     {3.82328, 0.559943, -0.201011},
                                     {7.07871, 6, 0.229685},
                                     {5.79317, 2.2, -0.417731},
                                     {5.79317, 2.2, -0.180163},
                                     {4.99317, 2.2, -0.353412},
                                     {4.99317, 2.2, -0.160673}};
    gr_size_box box[7];
    int k, i;
    memset(&r, 0, sizeof r);
    gr_mesh_init(&m);
    for (i = 0; i < 7; i++) {
        for (k = 0; k < 3; k++) {
            box[i].lo[k] = end[i][k] - 0.08;
            box[i].hi[k] = end[i][k] + 0.08;
        }
        box[i].h = 0.04;
    }
    lf_wbn_wall(7, box, &w);
    memset(&lo, 0, sizeof lo);
    lo.first_height = 1e-3;
    lo.growth_ratio = 1.2;
    lo.layers = 5;
    lo.convex_angle = 75;
    lo.sym_axis = 1;
    GR_CHECK_OK(lf_ctx, gr_layers_make(lf_ctx, &w, &lo, LF_TOP, LF_SYM, &m, &r));
    printf("  wbn, faces of 0.04 at the ridge ends: %d wall faces, %d at ridge ends, %d "
           "prisms, %d pyramids, %d tetrahedra\n", (int)w.ntri, (int)r.nridge_end_faces,
           (int)m.npri, (int)m.npyr, (int)m.ntet);
    GR_CHECK(r.nridge_end_faces > 0);
    gr_mesh_free(lf_ctx, &w);
    gr_mesh_free(lf_ctx, &m);
}

/* The demo's half model at convex_angle 85 and 90: the trailing edge and
 * the tip's upper edge are ridges, the tip's lower edge (93 degrees) is
 * not, so at the tip's trailing-edge node the ridge turns by about 100
 * degrees with one fan for both edges.  The ridge tangent there, which
 * the fan turns about, was the sum of one edge's direction and the other
 * one's reversed (their senses matched by the sign of their dot product),
 * across the ridge instead of along it: the trailing edge's fan prism at
 * the tip was inverted at any height and the layers were refused after
 * every repair ("still fold ... after 60 repairs"). */
static void test_ridge_turn(void)
{
    gr_mesh w, m;
    gr_layer_opts lo;
    gr_layer_report r;
    int q;
    static const double convex[2] = {85, 90};
    lf_wbn_wall(0, NULL, &w);
    for (q = 0; q < 2; q++) {
        memset(&lo, 0, sizeof lo);
        memset(&r, 0, sizeof r);
        lo.first_height = 1e-3;
        lo.growth_ratio = 1.2;
        lo.layers = 4;
        lo.convex_angle = convex[q];
        lo.sym_axis = 1;
        gr_mesh_init(&m);
        GR_CHECK_OK(lf_ctx, gr_layers_make(lf_ctx, &w, &lo, LF_TOP, LF_SYM, &m, &r));
        printf("  wbn at convex_angle %g: %d multi nodes, %d prisms, %d pyramids, %d "
               "tetrahedra, prism Jacobian %.3f of its mean\n", convex[q], (int)r.nmulti_nodes,
               (int)m.npri, (int)m.npyr, (int)m.ntet, r.min_jac_ratio);
        GR_CHECK(r.nmulti_nodes > 0);
        GR_CHECK(r.min_jac_ratio >= 0.1);
        gr_mesh_free(lf_ctx, &m);
    }
    /* At convex_angle 160 the edges round the body's tail and the
     * nacelle's lip are ridges too, and at some of them the fan columns
     * turn about the edge one way at one end and the other way at the
     * other: refused at once, naming the edge (the height repairs went on
     * 3 x 60 times, 6 s, to the same end). */
    lo.convex_angle = 160;
    gr_mesh_init(&m);
    GR_CHECK_EQ(gr_layers_make(lf_ctx, &w, &lo, LF_TOP, LF_SYM, &m, &r), GR_EFAIL);
    GR_CHECK(strstr(gr_ctx_message(lf_ctx), "at any height") != NULL);
    GR_CHECK(strstr(gr_ctx_message(lf_ctx), "after 60 repairs") == NULL);
    printf("  wbn at convex_angle 160: %s\n", gr_ctx_message(lf_ctx));
    gr_mesh_free(lf_ctx, &m);
    gr_mesh_free(lf_ctx, &w);
}

int main(void)
{
    if (gr_ctx_create(&lf_ctx) != GR_OK)
        return 1;
    if (getenv("GRAFT_LAYERS_LOG"))
        gr_ctx_set_log(lf_ctx, lf_log, NULL);
    GR_RUN(test_box);
    GR_RUN(test_wing);
    GR_RUN(test_wing_half);
    GR_RUN(test_nacelle);
    GR_RUN(test_devices);
    GR_RUN(test_ridge_ends);
    GR_RUN(test_ridge_end_small_faces);
    GR_RUN(test_ridge_turn);
    gr_ctx_destroy(lf_ctx);
    return gr_test_end("test_layers_fans");
}
