/* test_aft_closing.c - the tetrahedral front on regular boundaries: a
 * postponed face that closes a flat tetrahedral cavity takes the cavity's
 * fourth node (aft.c, aft_closing_node) instead of waiting through every
 * quality level for the star fill; and on a box triangulated by the
 * advancing-front surface mesher (almost regular triangles on flat
 * faces) the front leaves few pockets to the star fill and tries few
 * candidates per face (counts from the debug log, no timings). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"
#include "harness.h"
#include "vol/aft.h"

/* measured on the slab before the closing rule: 3.30 candidates per
 * attempt (3.03 quick), 13 pockets (6); after: 1.80 (1.92), 13 (6) */
#define TC_MAX_CAND 2.5
#define TC_MAX_POCKETS 30

static gr_ctx *ctx;

static double tc_size(void *user, const double p[3])
{
    (void)p;
    return *(const double *)user;
}

/* A cavity whose four faces bound a flat tetrahedron: two nodes on z = 0
 * under two nodes at z = 1 (the four almost in the plane y = 0), its faces
 * oriented into it. */
static void test_flat_cavity(void)
{
    double xyz[12] = {0, 0, 0, 1, 0.001, 0, 0.1, -0.001, 1, 0.9, 0.0015, 1.1};
    double lo[3] = {-1, -1, -1}, h = 1.0, v, q;
    int32_t t[4] = {0, 1, 2, 3}, f[4], i;
    const int32_t face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    gr_aft a;
    int ok = 0, lev;
    /* orient the tet positive: (t0 t1 t2) sees t3 on its normal side */
    v = gr_orient3d(xyz + 3 * t[0], xyz + 3 * t[1], xyz + 3 * t[2], xyz + 3 * t[3]);
    if (v > 0) {
        t[0] = 1;
        t[1] = 0;
    }
    GR_CHECK(gr_orient3d(xyz + 3 * t[0], xyz + 3 * t[1], xyz + 3 * t[2], xyz + 3 * t[3]) < 0);
    q = gr_aft_quality(xyz + 3 * t[0], xyz + 3 * t[1], xyz + 3 * t[2], xyz + 3 * t[3]);
    printf("  the cavity's tet: quality %.4f\n", q);
    GR_CHECK(q > 0 && q < 0.05);
    for (lev = 0; lev < 2; lev++) {
        GR_CHECK_OK(ctx, gr_aft_init(&a, ctx, xyz, 4, lo, 4.0, 8));
        a.size_fn = tc_size;
        a.size_user = &h;
        a.grad = 1.2;
        for (i = 0; i < 4; i++) { /* the tet's outward faces reversed */
            int32_t w[3];
            w[0] = t[face[i][0]];
            w[1] = t[face[i][2]];
            w[2] = t[face[i][1]];
            GR_CHECK_OK(ctx, gr_aft_add_face(&a, w, &f[i]));
        }
        AFT_F(&a, f[0])->tries = lev;
        GR_CHECK_OK(ctx, gr_aft_advance(&a, f[0], &ok));
        if (lev == 0) { /* below the first bar, and no room for a new point */
            GR_CHECK_EQ(ok, 0);
        } else { /* postponed: closed by its fourth node */
            GR_CHECK_EQ(ok, 1);
            GR_CHECK_EQ((int)(a.tet.n / 4), 1);
            GR_CHECK_EQ(a.nalive, 0);
            GR_CHECK_EQ((int)AFT_NNODE(&a), 4);
        }
        gr_aft_free(&a);
    }
}

typedef struct tc_log {
    int32_t pockets;
    double cand;
} tc_log;

static void tc_log_fn(void *user, int level, const char *msg)
{
    tc_log *L = (tc_log *)user;
    const char *s;
    int n;
    double c;
    if (level != GR_LOG_DEBUG)
        return;
    if ((s = strstr(msg, "star fill: ")) && sscanf(s, "star fill: %d pockets", &n) == 1)
        L->pockets += n;
    if ((s = strstr(msg, "faces per query, ")) && sscanf(s, "faces per query, %lf", &c) == 1)
        L->cand = c;
}

/* The inside of a slab meshed by the surface front (normals reversed). */
static void test_front_box(void)
{
    gr_shape_opts so;
    gr_surf_opts o;
    gr_tet_opts to;
    gr_tet_report r;
    gr_mesh bg, s, m;
    tc_log L;
    int32_t t;
    memset(&so, 0, sizeof so);
    so.size = gr_test_quick() ? 0.1 : 0.08; /* a slab: large flat faces */
    so.length = so.width = 2;
    so.height = gr_test_quick() ? 0.4 : 0.3;
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "box", &so, &bg));
    memset(&o, 0, sizeof o);
    o.size = so.size;
    o.method = GR_SURF_FRONT;
    GR_CHECK_OK(ctx, gr_surf_mesh(ctx, &bg, &o, &s, NULL));
    for (t = 0; t < s.ntri; t++) {
        int32_t x = s.tri[3 * t + 1];
        s.tri[3 * t + 1] = s.tri[3 * t + 2];
        s.tri[3 * t + 2] = x;
    }
    memset(&L, 0, sizeof L);
    L.cand = -1;
    gr_ctx_set_log(ctx, tc_log_fn, &L);
    memset(&to, 0, sizeof to);
    GR_CHECK_OK(ctx, gr_tet_fill(ctx, s.xyz, s.nnode, s.tri, s.ntri, &to, &m, &r));
    gr_ctx_set_log(ctx, NULL, NULL);
    printf("  %d triangles -> %d tets; %d pockets star-filled, %.2f candidates per attempt, "
           "dihedral %.2f..%.2f\n",
           (int)s.ntri, (int)r.ntet, (int)L.pockets, L.cand, r.min_dihedral, r.max_dihedral);
    GR_CHECK(r.ntet > 0);
    GR_CHECK(L.cand > 0 && L.cand < TC_MAX_CAND);
    GR_CHECK(L.pockets <= TC_MAX_POCKETS);
    GR_CHECK(r.min_dihedral >= 10);
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &s);
    gr_mesh_free(ctx, &bg);
}

int main(void)
{
    gr_ctx_create(&ctx);
    GR_RUN(test_flat_cavity);
    GR_RUN(test_front_box);
    gr_ctx_destroy(ctx);
    return gr_test_end("test_aft_closing");
}
