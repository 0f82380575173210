/* test_front.c - the direct advancing-front surface triangulation
 * (gr_surf_opts.method = GR_SURF_FRONT) on every graft shape and on the
 * STL files of ../shared/data/stl (skipped when absent): closed input
 * gives a closed, consistently oriented output; no self-intersection
 * (exact); every node on the background to 1e-9 of the model size; every
 * background ridge kept as a chain of mesh edges; smallest angle and share
 * of triangles at quality >= 0.7 (bench_front prints the remesher's
 * beside them); with a
 * uniform size, the triangle count against area / (0.433 h^2). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/hash.h"
#include "surf/bg.h"

/* Warnings that the remesher took over from a front that did not close. */
static int ft_fallbacks;

static void ft_log(void *user, int level, const char *msg)
{
    (void)user;
    if (level == GR_LOG_WARN && strstr(msg, "remesher takes over")) {
        printf("  %s\n", msg);
        ft_fallbacks++;
    }
}

static gr_ctx *ft_ctx(void)
{
    gr_ctx *ctx;
    gr_ctx_create(&ctx);
    gr_ctx_set_log(ctx, ft_log, NULL);
    return ctx;
}

/* ---- invariants ---- */

/* Border edges (one triangle), or -1 when an edge has three or more
 * triangles or two that run it the same way. */
static int32_t ft_edges(gr_ctx *ctx, const gr_mesh *m)
{
    gr_hash h;
    int32_t *cnt = (int32_t *)calloc(3 * (size_t)m->ntri + 1, sizeof(int32_t));
    int32_t *dir = (int32_t *)calloc(3 * (size_t)m->ntri + 1, sizeof(int32_t));
    int32_t i, n = 0, border = 0, bad = 0;
    gr_hash_init(ctx, &h, 2, 3 * (size_t)m->ntri + 1);
    for (i = 0; i < m->ntri; i++) {
        int k;
        for (k = 0; k < 3; k++) {
            int32_t e[2] = {m->tri[3 * i + k], m->tri[3 * i + (k + 1) % 3]}, old;
            gr_hash_put(ctx, &h, e, n, &old);
            if (old < 0)
                old = n++;
            cnt[old]++;
            dir[old] += e[0] < e[1] ? 1 : -1;
        }
    }
    for (i = 0; i < n; i++) {
        if (cnt[i] == 1)
            border++;
        else if (cnt[i] != 2 || dir[i] != 0)
            bad++;
    }
    gr_hash_free(ctx, &h);
    free(cnt);
    free(dir);
    return bad ? -1 : border;
}

static double ft_off_background(gr_ctx *ctx, const gr_mesh *bg, const gr_mesh *m)
{
    gr_octree *t;
    double worst = 0;
    int32_t i;
    if (gr_octree_build_tris(ctx, bg->xyz, bg->tri, bg->ntri, &t) != GR_OK)
        return HUGE_VAL;
    for (i = 0; i < m->nnode; i++) {
        double c[3], d;
        gr_octree_nearest_tri(t, m->xyz + 3 * i, c, &d);
        if (d > worst)
            worst = d;
    }
    gr_octree_free(ctx, t);
    return worst;
}

static double ft_diag(const gr_mesh *m)
{
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    int32_t i;
    int k;
    for (i = 0; i < m->nnode; i++)
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], m->xyz[3 * i + k]);
            hi[k] = fmax(hi[k], m->xyz[3 * i + k]);
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

static int64_t ft_self_intersections(gr_ctx *ctx, const gr_mesh *m)
{
    int64_t n;
    int32_t a, b;
    if (gr_surface_intersections(ctx, m, &n, &a, &b) != GR_OK)
        return -1;
    return n;
}

static double ft_to_curve(const gr_bg *bg, int32_t c, const double *p)
{
    double best = HUGE_VAL;
    int32_t i;
    for (i = bg->curve_ptr[c]; i < bg->curve_ptr[c + 1] - 1; i++) {
        double seg[9], q[3];
        memcpy(seg, bg->m->xyz + 3 * bg->curve_node[i], 3 * sizeof(double));
        memcpy(seg + 3, bg->m->xyz + 3 * bg->curve_node[i + 1], 3 * sizeof(double));
        memcpy(seg + 6, seg + 3, 3 * sizeof(double));
        best = fmin(best, gr_closest_point_tri(p, seg, q));
    }
    return best;
}

/* Curves of the background without a path of mesh edges, all of whose
 * nodes lie on the curve (to tol), between its two end corners. */
static int32_t ft_ridges_missing(gr_ctx *ctx, const gr_mesh *bgm, const gr_mesh *m, double tol)
{
    gr_bg bg;
    int32_t c, missing = 0, *ptr, *adj, i;
    uint8_t *on = (uint8_t *)malloc((size_t)m->nnode + 1);
    int32_t *stack = (int32_t *)malloc(sizeof(int32_t) * ((size_t)m->nnode + 1));
    if (gr_bg_build(ctx, &bg, bgm, 40.0) != GR_OK)
        return -1;
    /* node -> neighbours (each triangle side both ways) */
    ptr = (int32_t *)calloc((size_t)m->nnode + 2, sizeof(int32_t));
    adj = (int32_t *)malloc(sizeof(int32_t) * (6 * (size_t)m->ntri + 1));
    for (i = 0; i < 3 * m->ntri; i++)
        ptr[m->tri[i] + 2] += 2;
    for (i = 0; i < m->nnode; i++)
        ptr[i + 2] += ptr[i + 1];
    for (i = 0; i < m->ntri; i++) {
        int k;
        for (k = 0; k < 3; k++) {
            int32_t a = m->tri[3 * i + k], b = m->tri[3 * i + (k + 1) % 3];
            adj[ptr[a + 1]++] = b;
            adj[ptr[b + 1]++] = a;
        }
    }
    for (c = 0; c < bg.ncurve; c++) {
        const double *pa = bgm->xyz + 3 * bg.curve_node[bg.curve_ptr[c]];
        const double *pb = bgm->xyz + 3 * bg.curve_node[bg.curve_ptr[c + 1] - 1];
        int32_t start = -1, goal = -1, top = 0, found = 0;
        double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
        int k;
        for (i = bg.curve_ptr[c]; i < bg.curve_ptr[c + 1]; i++)
            for (k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], bgm->xyz[3 * bg.curve_node[i] + k] - tol);
                hi[k] = fmax(hi[k], bgm->xyz[3 * bg.curve_node[i] + k] + tol);
            }
        for (i = 0; i < m->nnode; i++) {
            const double *p = m->xyz + 3 * i;
            on[i] = 0;
            for (k = 0; k < 3 && p[k] >= lo[k] && p[k] <= hi[k]; k++)
                ;
            if (k == 3)
                on[i] = ft_to_curve(&bg, c, p) <= tol;
            if (p[0] == pa[0] && p[1] == pa[1] && p[2] == pa[2]) start = i;
            if (p[0] == pb[0] && p[1] == pb[1] && p[2] == pb[2]) goal = i;
        }
        if (start < 0 || goal < 0) {
            missing++;
            continue;
        }
        stack[top++] = start;
        on[start] = 2;
        while (top > 0 && !found) {
            int32_t v = stack[--top], j;
            for (j = ptr[v]; j < ptr[v + 1] && !found; j++) {
                int32_t w = adj[j];
                if (w == goal && (goal != start || v != start))
                    found = 1;
                else if (on[w] == 1) {
                    on[w] = 2;
                    stack[top++] = w;
                }
            }
        }
        missing += !found;
    }
    gr_bg_free(ctx, &bg);
    free(ptr);
    free(adj);
    free(on);
    free(stack);
    return missing;
}

/* ---- the figures on one background ---- */

typedef struct ft_want {
    int closed, single; /* closed input; one solid (checked for crossings) */
    double min_angle, q07;
} ft_want;

/* Set: no crossing either with the coordinates rounded to float (STL). */
static int ft_check_stl;

/* At size h (0: the default); *ntri (may be NULL): the triangles. */
static void ft_must_show_h(gr_ctx *ctx, const char *name, const gr_mesh *bg, const ft_want *w,
                           double h, int32_t *ntri)
{
    gr_surf_opts o;
    gr_surf_report r;
    gr_mesh m;
    double diag = ft_diag(bg);
    int32_t border;
    memset(&o, 0, sizeof o);
    o.method = GR_SURF_FRONT;
    o.size = h;
    ft_fallbacks = 0;
    if (gr_surf_mesh(ctx, bg, &o, &m, &r) != GR_OK) {
        gr_test_fail_s(__FILE__, __LINE__, name, "front failed", gr_ctx_message(ctx));
        return;
    }
    printf("%-26s front %6d triangles, min angle %5.2f, q>=0.7 %5.1f%%\n", name, r.ntri,
           r.min_angle, 100 * r.q07_fraction);
    if (ntri)
        *ntri = r.ntri;
    GR_CHECK_EQ(ft_fallbacks, 0);
    border = ft_edges(ctx, &m);
    GR_CHECK(border >= 0);
    if (w->closed)
        GR_CHECK_EQ(border, 0);
    GR_CHECK(ft_off_background(ctx, bg, &m) <= 1e-9 * diag);
    if (w->single)
        GR_CHECK_EQ(ft_self_intersections(ctx, &m), 0);
    GR_CHECK_EQ(ft_ridges_missing(ctx, bg, &m, 1e-9 * diag), 0);
    GR_CHECK(r.min_angle >= w->min_angle);
    GR_CHECK(r.q07_fraction >= w->q07);
    if (ft_check_stl) {
        int32_t i;
        for (i = 0; i < 3 * m.nnode; i++)
            m.xyz[i] = (double)(float)m.xyz[i];
        GR_CHECK_EQ(ft_self_intersections(ctx, &m), 0);
    }
    gr_mesh_free(ctx, &m);
}

static void ft_must_show(gr_ctx *ctx, const char *name, const gr_mesh *bg, const ft_want *w)
{
    ft_must_show_h(ctx, name, bg, w, 0.0, NULL);
}

/* Every graft shape with its defaults.  Bounds: the 20 degrees
 * and 95%, or (marked) a little under what the front reaches today where
 * the geometry forbids it: the trailing-edge angle of the naca and pylon
 * tip caps (16.2 and 13.7 degrees, the remesher's figures too) and wbn's
 * seams (12.4, as the remesher).
 * pitot's and wbn's parts cross each other, so their self-intersection
 * check is off, as in test_surfmesh. */
static void test_shapes(void)
{
    static const struct {
        const char *kind;
        ft_want w;
    } cases[] = {
        {"box", {1, 1, 20, 0.95}},     {"plate", {1, 1, 20, 0.95}},
        {"sphere", {1, 1, 20, 0.95}},  {"naca", {1, 1, 16, 0.95}},    /* short */
        {"nacelle", {1, 1, 20, 0.95}}, {"pylon", {1, 1, 13, 0.95}},   /* short */
        {"wbn", {0, 0, 12, 0.95}},     /* short */
        {"chine", {1, 1, 20, 0.95}},
        {"vg", {1, 1, 20, 0.95}},
        {"pitot", {1, 0, 20, 0.95}},
    };
    gr_ctx *ctx = ft_ctx();
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        gr_mesh bg;
        if (gr_shape_make(ctx, cases[i].kind, NULL, &bg) != GR_OK) {
            gr_test_fail_s(__FILE__, __LINE__, cases[i].kind, "shape", gr_ctx_message(ctx));
            continue;
        }
        ft_must_show(ctx, cases[i].kind, &bg, &cases[i].w);
        gr_mesh_free(ctx, &bg);
    }
    gr_ctx_destroy(ctx);
}

/* A uniform size: triangles within 15% of area / (0.433 h^2). */
static void ft_count(gr_ctx *ctx, const char *kind, double h)
{
    gr_surf_opts o;
    gr_surf_report r;
    gr_mesh bg, m;
    double expect;
    if (gr_shape_make(ctx, kind, NULL, &bg) != GR_OK) {
        gr_test_fail_s(__FILE__, __LINE__, kind, "shape", gr_ctx_message(ctx));
        return;
    }
    memset(&o, 0, sizeof o);
    o.method = GR_SURF_FRONT;
    o.size = h;
    ft_fallbacks = 0;
    GR_CHECK_OK(ctx, gr_surf_mesh(ctx, &bg, &o, &m, &r));
    GR_CHECK_EQ(ft_fallbacks, 0);
    expect = r.area / (0.433 * h * h);
    printf("%s h %g: %d triangles, area / (0.433 h^2) = %.0f (ratio %.3f), min angle %.2f\n",
           kind, h, r.ntri, expect, r.ntri / expect, r.min_angle);
    GR_CHECK_NEAR(r.ntri / expect, 1.0, 0.15);
    GR_CHECK_EQ(ft_edges(ctx, &m), 0);
    GR_CHECK(r.min_angle >= 20);
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &bg);
}

static void test_uniform_count(void)
{
    gr_ctx *ctx = ft_ctx();
    ft_count(ctx, "sphere", 0.08);
    ft_count(ctx, "box", 0.1);
    gr_ctx_destroy(ctx);
}

/* kind with opts so, coordinates rounded to float as written to and read
 * from an STL. */
static int ft_as_stl(gr_ctx *ctx, const char *kind, const gr_shape_opts *so, gr_mesh *bg)
{
    int32_t i;
    int rc = gr_shape_make(ctx, kind, so, bg);
    if (rc != GR_OK)
        return rc;
    for (i = 0; i < 3 * bg->nnode; i++)
        bg->xyz[i] = (double)(float)bg->xyz[i];
    return GR_OK;
}

/* pitot --plate as an STL at the default size (0.1, twice the tube's
 * radius): the first front round the tube (a patch without ridges, seeded
 * by one triangle) did not close; the retry at 0.7 times the size does,
 * no remesher fallback. */
static void test_pitot_stl(void)
{
    static const ft_want w = {1, 0, 20, 0.95}; /* its parts cross each other */
    gr_ctx *ctx = ft_ctx();
    gr_shape_opts so;
    gr_mesh bg;
    memset(&so, 0, sizeof so);
    so.plate = 1;
    GR_CHECK_OK(ctx, ft_as_stl(ctx, "pitot", &so, &bg));
    ft_must_show(ctx, "pitot --plate (STL)", &bg, &w);
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

/* A wing whose trailing edge is a ridge inside its one patch (naca at
 * background size 0.02, span 0.2, h 0.02; bench_surf's case is the same
 * at span 4, h 0.01): the trailing-edge nodes' facet was the upper
 * side's, so the lower side's front dropped the trailing-edge edges from
 * its checks and could not join them (removals without end, minutes of
 * CPU, then the remesher).  Each front edge now has the facet and normal
 * of its own side.  Bound: the tip caps' 16.4-degree corners. */
static void test_naca_te(void)
{
    static const ft_want w = {1, 1, 16, 0.95};
    gr_ctx *ctx = ft_ctx();
    gr_shape_opts so;
    gr_mesh bg;
    memset(&so, 0, sizeof so);
    so.size = 0.02;
    so.span = 0.2;
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "naca", &so, &bg));
    ft_must_show_h(ctx, "naca span 0.2, h 0.02", &bg, &w, 0.02, NULL);
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

/* wbn --full as an STL at the default size (0.39): the front did not
 * close on the nacelles' inner walls (patches 15 and 17: between the
 * sharp leading-edge loop and the trailing-edge loop, radius 0.35): new
 * points projected off the wall landed on the leading-edge ridge and left
 * a second front along the border.  Those points are refused now and the
 * walls close at 0.49 times the size.  Bounds: 11 degrees (11.28 today,
 * near the body's seam at x 3.6; the remesher's 8.31; the input's
 * sharpest corner 13.0), its parts cross (and at this size the mesh does
 * too, as the remesher's), so no crossing check. */
static void test_wbn_full_stl(void)
{
    static const ft_want w = {1, 0, 11, 0.95};
    gr_ctx *ctx;
    gr_shape_opts so;
    gr_mesh bg;
    if (gr_test_quick()) {
        gr_test_skip("wbn --full left to the -O2 run");
        return;
    }
    ctx = ft_ctx();
    memset(&so, 0, sizeof so);
    so.half = 2;
    GR_CHECK_OK(ctx, ft_as_stl(ctx, "wbn", &so, &bg));
    ft_must_show(ctx, "wbn --full (STL)", &bg, &w);
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

/* A shared STL file (../shared/data) and what it must show. */
typedef struct ft_file {
    const char *file;
    ft_want w;
} ft_file;

/* The must-shows on each file (the caller has seen that the data exist). */
static void ft_files(const ft_file *cases, size_t n)
{
    gr_ctx *ctx = ft_ctx();
    size_t i;
    for (i = 0; i < n; i++) {
        const char *path = gr_test_data(cases[i].file);
        gr_mesh bg;
        if (!path || gr_mesh_read(ctx, path, &bg) != GR_OK) {
            gr_test_fail_s(__FILE__, __LINE__, cases[i].file, "read", gr_ctx_message(ctx));
            continue;
        }
        ft_must_show(ctx, cases[i].file, &bg, &cases[i].w);
        gr_mesh_free(ctx, &bg);
    }
    gr_ctx_destroy(ctx);
}

/* tcad-wing (105 k triangles, left to the -O2 run; ilmatar-wing, 24.6
 * degrees, is in test_surfmesh with GRAFT_SURF_METHOD=front).  Its
 * trailing edge is a strip 7.4e-5 wide at sizes near 1: the front made
 * a fan grading out from that width on the tip caps, which the
 * polishing folded (90 crossing pairs, 13.9 degrees beside the strip);
 * the strip's edge now takes a sliver to its neighbour's node.  Its raw
 * smallest angle is a sliver on the strip (test_surfmesh measures the
 * rest: 25.1 degrees). */
static void test_tcad_wing(void)
{
    static const ft_file cases[] = {
        {"stl/tcad-wing.stl", {1, 1, 0, 0.95}},
    };
    if (!gr_test_data("stl")) {
        gr_test_skip("../shared/data absent");
        return;
    }
    if (gr_test_quick()) {
        gr_test_skip("tcad-wing is left to the -O2 run");
        return;
    }
    ft_files(cases, sizeof cases / sizeof cases[0]);
}

/* Sizes far above a thin wing's leading-edge radius.  naca on a 0.01
 * background at h 0.22 ran over its own mesh on three tries and closed at
 * 0.343 x; at h 0.445 every try did and the remesher took over (6
 * crossing pairs).  ilmatar-wing at 0.02 stalled in a loop folded round
 * the leading edge and closed at 0.7 x (65 k triangles), at 0.04 at 0.49 x
 * (127 k, 18.9 degrees).  Now (shrink balls, the 3-D check) the front
 * closes them all, ilmatar in about the remesher's 33 k triangles.
 * Bounds: the naca tip's trailing-edge corner (16.5 degrees in the input)
 * leaves 15.2 at these sizes; ilmatar's two sizes make about the same
 * mesh (the size field is graded from its 5e-4 trailing edge). */
static void test_coarse_wings(void)
{
    static const double naca_h[2] = {0.22, 0.445}, ilm_h[2] = {0.02, 0.04};
    static const ft_want naca_w = {1, 1, 15, 0.95}, ilm_w = {1, 1, 20, 0.95};
    const char *path = gr_test_data("stl/ilmatar-wing-binary.stl");
    gr_ctx *ctx;
    gr_shape_opts so;
    gr_mesh bg;
    int i;
    if (gr_test_quick()) {
        gr_test_skip("the coarse wings are left to the -O2 run");
        return;
    }
    ctx = ft_ctx();
    memset(&so, 0, sizeof so);
    so.size = 0.01;
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "naca", &so, &bg));
    for (i = 0; i < 2; i++)
        ft_must_show_h(ctx, i ? "naca bg 0.01, h 0.445" : "naca bg 0.01, h 0.22", &bg,
                       &naca_w, naca_h[i], NULL);
    gr_mesh_free(ctx, &bg);
    if (!path || gr_mesh_read(ctx, path, &bg) != GR_OK) {
        gr_test_skip("../shared/data/stl/ilmatar-wing-binary.stl absent");
        gr_ctx_destroy(ctx);
        return;
    }
    for (i = 0; i < 2; i++) {
        int32_t n = 0;
        ft_must_show_h(ctx, i ? "ilmatar-wing, h 0.04" : "ilmatar-wing, h 0.02", &bg, &ilm_w,
                       ilm_h[i], &n);
        GR_CHECK(n < 40000); /* 35.9 k and 35.8 k; 65 k and 127 k before */
    }
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

/* tcad-shuttle's wing tips are about 0.01 thick where the sizes of its
 * diagonal / 80 to / 160 are 0.23 to 0.11: the front made two crossing
 * pairs at / 160 (an upper and a lower triangle at (4.33, +-4.53,
 * -0.95), across the tip's ridge), the polishing at / 80 and / 120 in
 * session 7, and at / 80 and / 120 the STL file's float coordinates did;
 * the crossing repair after the polishing splits them.  The sanitizer
 * run meshes / 160 only (36 k triangles). */
static void test_shuttle_tip(void)
{
    static const double div[4] = {80, 100, 120, 160};
    static const ft_want w = {1, 1, 10, 0.95}; /* the input's 10.8 degree corners */
    const char *path = gr_test_data("stl/tcad-shuttle.stl");
    gr_ctx *ctx;
    gr_mesh bg;
    double diag;
    int i;
    if (!path) {
        gr_test_skip("../shared/data/stl/tcad-shuttle.stl absent");
        return;
    }
    ctx = ft_ctx();
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &bg));
    diag = ft_diag(&bg);
    ft_check_stl = 1;
    for (i = gr_test_quick() ? 3 : 0; i < 4; i++) {
        char name[64];
        snprintf(name, sizeof name, "tcad-shuttle, diag / %g", div[i]);
        ft_must_show_h(ctx, name, &bg, &w, diag / div[i], NULL);
    }
    ft_check_stl = 0;
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

static void test_bad_method(void)
{
    gr_ctx *ctx;
    gr_mesh bg, m;
    gr_surf_opts o;
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "box", NULL, &bg));
    memset(&o, 0, sizeof o);
    o.method = 7;
    GR_CHECK_EQ(gr_surf_mesh(ctx, &bg, &o, &m, NULL), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "method") != NULL);
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

/* The shared STL files.  The two wings (35 k and 100 k triangles) and
 * the interpenetrating cape bullets would make this test slow under the
 * sanitizers: bench_front meshes them with both methods. */
static void test_real_stl(void)
{
    static const ft_file cases[] = {
        {"stl/tcad-fuselage-open.stl", {0, 1, 20, 0.95}},
        {"stl/tcad-shuttle.stl", {1, 1, 10, 0.95}}, /* short: thin fin edges */
    };
    if (!gr_test_data("stl")) {
        gr_test_skip("../shared/data absent");
        return;
    }
    ft_files(cases, sizeof cases / sizeof cases[0]);
}

int main(void)
{
    GR_RUN(test_shapes);
    GR_RUN(test_uniform_count);
    GR_RUN(test_pitot_stl);
    GR_RUN(test_naca_te);
    GR_RUN(test_wbn_full_stl);
    GR_RUN(test_coarse_wings);
    GR_RUN(test_shuttle_tip);
    GR_RUN(test_bad_method);
    GR_RUN(test_real_stl);
    GR_RUN(test_tcad_wing);
    return gr_test_end("test_front");
}
