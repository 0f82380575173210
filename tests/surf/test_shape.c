/* test_shape.c - parametric shapes: for every kind (defaults and
 * variations) the surface is closed (every edge in exactly two triangles,
 * except the open border of a half model, which lies exactly in y = 0),
 * consistently oriented (each edge once in each direction), encloses a
 * positive volume (divergence theorem) close to the analytic one where it
 * is known, per component too, has no zero-area triangle and no
 * self-intersection inside a component (brute force over all pairs that
 * share no vertex, exact gr_tri_tri_overlap; gr_surface_intersections on
 * finer single-component shapes).  Bad options give clear errors. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"
#include "core/hash.h"
#include "surf/shape.h"

#define TS_PI 3.14159265358979323846

static int ts_verbose;

static void ts_sub(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}

static void ts_cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double ts_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* ------------------------------------------------- surface properties */

typedef struct ts_report {
    int bad_edges;      /* edges not in exactly two triangles (outside y = 0) */
    int misoriented;    /* edges used twice in the same direction */
    int border_edges;   /* open edges, all with both ends in y = 0 */
    int tiny;           /* zero-area triangles */
    int crossings;      /* intersecting pairs inside a component */
    int ncomp;
    double volume;      /* total, divergence theorem */
    double min_comp_volume;
    double ymin;
} ts_report;

static int32_t ts_find(int32_t *p, int32_t i)
{
    while (p[i] != i) {
        p[i] = p[p[i]];
        i = p[i];
    }
    return i;
}

static void ts_inspect(const gr_mesh *m, int half, int selfcheck, ts_report *r)
{
    gr_ctx *ctx;
    gr_hash h;
    int32_t i, j, *cnt, *par, *comp;
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, diag2, *cv,
           *box;
    memset(r, 0, sizeof *r);
    gr_ctx_create(&ctx);
    gr_hash_init(ctx, &h, 2, (size_t)m->ntri * 2);
    /* directed edge counts: cnt[2k] for a < b direction, cnt[2k+1] for b > a */
    cnt = (int32_t *)calloc((size_t)m->ntri * 3 * 2, sizeof *cnt);
    par = (int32_t *)malloc(sizeof *par * (size_t)m->nnode);
    comp = (int32_t *)malloc(sizeof *comp * (size_t)m->ntri);
    cv = (double *)calloc((size_t)m->nnode, sizeof *cv);
    box = (double *)malloc(sizeof *box * 6 * (size_t)m->ntri);
    for (i = 0; i < m->nnode; i++) {
        par[i] = i;
        for (j = 0; j < 3; j++) {
            lo[j] = fmin(lo[j], m->xyz[3 * i + j]);
            hi[j] = fmax(hi[j], m->xyz[3 * i + j]);
        }
    }
    r->ymin = lo[1];
    diag2 = (hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
            (hi[2] - lo[2]) * (hi[2] - lo[2]);
    {
        int32_t ne = 0;
        for (i = 0; i < m->ntri; i++)
            for (j = 0; j < 3; j++) {
                int32_t a = m->tri[3 * i + j], b = m->tri[3 * i + (j + 1) % 3], key[2] = {a, b},
                        old;
                gr_hash_put(ctx, &h, key, ne, &old);
                if (old < 0)
                    old = ne++;
                cnt[2 * old + (a < b ? 0 : 1)]++;
                par[ts_find(par, a)] = ts_find(par, b);
            }
        /* walk the hash table to see every edge once */
        for (i = 0; i < (int32_t)h.cap; i++) {
            const int32_t *key = h.keys + 2 * (size_t)i;
            int32_t id = h.vals[i], c0, c1;
            if (key[0] < 0)
                continue;
            c0 = cnt[2 * id];
            c1 = cnt[2 * id + 1];
            if (c0 + c1 == 1 && half && m->xyz[3 * key[0] + 1] == 0.0 &&
                m->xyz[3 * key[1] + 1] == 0.0) {
                r->border_edges++;
            } else if (c0 + c1 != 2) {
                r->bad_edges++;
            } else if (c0 != 1) {
                r->misoriented++;
            }
        }
    }
    for (i = 0; i < m->ntri; i++) {
        const double *p = m->xyz + 3 * m->tri[3 * i], *q = m->xyz + 3 * m->tri[3 * i + 1],
                     *s = m->xyz + 3 * m->tri[3 * i + 2];
        double e[3], f[3], n[3], v;
        ts_sub(q, p, e);
        ts_sub(s, p, f);
        ts_cross(e, f, n);
        if (!(sqrt(ts_dot(n, n)) > 1e-12 * diag2))
            r->tiny++;
        /* closed: flux of x / 3 about the box centre; half: flux of (0, y, 0) */
        if (half) {
            v = n[1] * (p[1] + q[1] + s[1]) / 6.0;
        } else {
            double c[3], a[3];
            for (j = 0; j < 3; j++)
                c[j] = 0.5 * (lo[j] + hi[j]);
            ts_sub(p, c, a);
            v = ts_dot(a, n) / 6.0;
        }
        r->volume += v;
        comp[i] = ts_find(par, m->tri[3 * i]);
        cv[comp[i]] += v; /* a component is named by one of its nodes */
        for (j = 0; j < 3; j++) {
            box[6 * i + j] = fmin(p[j], fmin(q[j], s[j]));
            box[6 * i + 3 + j] = fmax(p[j], fmax(q[j], s[j]));
        }
    }
    r->min_comp_volume = 1e300;
    for (i = 0; i < m->ntri; i++)
        r->min_comp_volume = fmin(r->min_comp_volume, cv[comp[i]]);
    for (i = 0; i < m->nnode; i++)
        if (ts_find(par, i) == i)
            r->ncomp++;
    if (selfcheck)
        for (i = 0; i < m->ntri; i++)
            for (j = i + 1; j < m->ntri; j++) {
                const int32_t *a = m->tri + 3 * i, *b = m->tri + 3 * j;
                double ta[9], tb[9];
                int k, l, shared = 0;
                if (comp[i] != comp[j])
                    continue;
                for (k = 0; k < 3; k++)
                    if (box[6 * i + k] > box[6 * j + 3 + k] || box[6 * j + k] > box[6 * i + 3 + k])
                        break;
                if (k < 3)
                    continue;
                for (k = 0; k < 3; k++)
                    for (l = 0; l < 3; l++)
                        if (a[k] == b[l])
                            shared = 1;
                if (shared)
                    continue;
                for (k = 0; k < 3; k++)
                    for (l = 0; l < 3; l++) {
                        ta[3 * k + l] = m->xyz[3 * a[k] + l];
                        tb[3 * k + l] = m->xyz[3 * b[k] + l];
                    }
                if (gr_tri_tri_overlap(ta, tb))
                    r->crossings++;
            }
    gr_hash_free(ctx, &h);
    gr_ctx_destroy(ctx);
    free(cnt);
    free(par);
    free(comp);
    free(cv);
    free(box);
}

static int ts_make(gr_ctx *ctx, const char *kind, const gr_shape_opts *o, gr_mesh *m)
{
    gr_mesh_init(m);
    return gr_shape_make(ctx, kind, o, m);
}

static int ts_has_zone(const gr_mesh *m, const char *name)
{
    int32_t i;
    for (i = 0; i < m->nzone; i++)
        if (strcmp(m->zone[i].name, name) == 0)
            return 1;
    return 0;
}

/* Check one shape; expect < 0: volume unknown, else relative tolerance tol. */
static void ts_check(const char *kind, const gr_shape_opts *o, int half, double expect,
                     double tol, const char *zones)
{
    gr_ctx *ctx;
    gr_mesh m;
    ts_report r;
    int rc;
    gr_ctx_create(&ctx);
    rc = ts_make(ctx, kind, o, &m);
    if (rc != GR_OK) {
        gr_test_fail_s(__FILE__, __LINE__, kind, "GR_OK", gr_ctx_message(ctx));
        gr_ctx_destroy(ctx);
        return;
    }
    ts_inspect(&m, half, m.ntri <= 12000, &r);
    if (r.bad_edges || r.misoriented || r.tiny || r.crossings || !(r.volume > 0) ||
        !(r.min_comp_volume > 0) || (half && (r.border_edges == 0 || r.ymin != 0.0)) ||
        (!half && r.border_edges)) {
        char what[256];
        snprintf(what, sizeof what,
                 "%s: bad edges %d, misoriented %d, border %d, tiny %d, crossings %d, "
                 "volume %g, min component volume %g, ymin %g",
                 kind, r.bad_edges, r.misoriented, r.border_edges, r.tiny, r.crossings,
                 r.volume, r.min_comp_volume, r.ymin);
        gr_test_fail(__FILE__, __LINE__, what);
    }
    if (r.ncomp == 1) { /* components may cross each other, a single one never */
        int64_t nx = -1;
        int32_t fa, fb;
        GR_CHECK_OK(ctx, gr_surface_intersections(ctx, &m, &nx, &fa, &fb));
        if (nx != 0)
            gr_test_fail_ll(__FILE__, __LINE__, kind, nx, 0);
    }
    if (ts_verbose)
        fprintf(stderr, "%s n=%d: %d tris, volume %.9g expected %.9g (rel %.3g), %d comps\n",
                kind, (int)o->n, (int)m.ntri, r.volume, expect,
                expect > 0 ? (r.volume - expect) / expect : 0.0, r.ncomp);
    if (expect > 0 && !(fabs(r.volume - expect) <= tol * expect))
        gr_test_fail_d(__FILE__, __LINE__, kind, r.volume, expect, tol * expect);
    if (zones) {
        char buf[256], *tok;
        strncpy(buf, zones, sizeof buf - 1);
        buf[sizeof buf - 1] = '\0';
        for (tok = strtok(buf, " "); tok; tok = strtok(NULL, " "))
            if (!ts_has_zone(&m, tok))
                gr_test_fail_s(__FILE__, __LINE__, kind, tok, "zone missing");
    }
    {
        int32_t i, bad = 0;
        for (i = 0; i < m.ntri; i++)
            if (!gr_mesh_zone(&m, m.tri_zone[i]))
                bad++;
        GR_CHECK_EQ(bad, 0);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}


/* Volume of the NACA wing with linear taper: a(t) c0^2 span (1 - k + k^2/3). */
static double ts_wing_volume(double t, double c0, double span, double taper)
{
    double k = 1.0 - taper;
    return gr_shape_naca_area(t) * c0 * c0 * span * (1.0 - k + k * k / 3.0);
}

static void test_box(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    ts_check("box", &o, 0, 1.0, 1e-12, "xmin xmax ymin ymax zmin zmax");
    o.length = 2.0;
    o.width = 0.5;
    o.height = 3.0;
    o.n = 5;
    ts_check("box", &o, 0, 3.0, 1e-12, NULL);
    memset(&o, 0, sizeof o);
    o.size = 0.3;
    o.scale = 2.0;
    o.at[0] = 10.0;
    o.at[1] = -3.0;
    ts_check("box", &o, 0, 8.0, 1e-12, NULL);
}

static void test_plate(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    ts_check("plate", &o, 0, 0.02, 1e-12, "plate_top plate_bottom plate_side");
    o.length = 3.0;
    o.thickness = 0.1;
    o.n = 6;
    ts_check("plate", &o, 0, 0.3, 1e-12, NULL);
}

static void test_sphere(void)
{
    gr_shape_opts o;
    int n;
    double v = 4.0 / 3.0 * TS_PI * 0.125;
    memset(&o, 0, sizeof o);
    /* inscribed: the error is O((2 pi / n)^2) */
    ts_check("sphere", &o, 0, v, 0.5 * (2 * TS_PI / 24) * (2 * TS_PI / 24), "sphere");
    for (n = 6; n <= 40; n += 7) {
        o.n = n;
        ts_check("sphere", &o, 0, v, 0.5 * (2 * TS_PI / n) * (2 * TS_PI / n), NULL);
    }
    o.n = 0;
    o.radius = 3.0;
    o.size = 0.5;
    ts_check("sphere", &o, 0, 4.0 / 3.0 * TS_PI * 27.0, 0.05, NULL);
}

static void test_naca(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    o.n = 8;
    ts_check("naca", &o, 0, ts_wing_volume(0.12, 1, 4, 1), 0.03, "wing tip");
    o.n = 0;
    ts_check("naca", &o, 0, ts_wing_volume(0.12, 1, 4, 1), 0.01, NULL); /* no selfcheck */
    o.n = 8;
    o.half = 1;
    ts_check("naca", &o, 1, 0.5 * ts_wing_volume(0.12, 1, 4, 1), 0.03, "wing tip");
    o.naca = 2412;
    o.taper = 0.4;
    o.sweep = 35.0;
    o.dihedral = 6.0;
    o.chord = 2.0;
    o.span = 10.0;
    ts_check("naca", &o, 1, 0.5 * ts_wing_volume(0.12, 2, 10, 0.4), 0.03, NULL);
    o.half = 0;
    o.naca = 4406;
    ts_check("naca", &o, 0, ts_wing_volume(0.06, 2, 10, 0.4), 0.03, NULL);
    o.naca = 12;
    o.sweep = -20.0;
    o.taper = 1.5;
    o.n = 10;
    ts_check("naca", &o, 0, ts_wing_volume(0.12, 2, 10, 1.5), 0.03, NULL);
}

static void test_nacelle(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    o.n = 12;
    /* Pappus: 2 pi R times the wall section area */
    ts_check("nacelle", &o, 0, 2 * TS_PI * 0.5 * gr_shape_naca_area(0.12) * 4.0, 0.08,
             "nacelle");
    o.n = 0;
    ts_check("nacelle", &o, 0, 2 * TS_PI * 0.5 * gr_shape_naca_area(0.12) * 4.0, 0.025, NULL);
    o.n = 10;
    o.length = 1.0;
    o.radius = 0.2;
    o.thickness = 0.2;
    ts_check("nacelle", &o, 0, 2 * TS_PI * 0.2 * gr_shape_naca_area(0.2), 0.1, NULL);
}

static void test_pylon(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    o.n = 8;
    ts_check("pylon", &o, 0, gr_shape_naca_area(0.1) * 0.8, 0.03, "pylon");
    o.sweep = 20;
    o.height = 2;
    o.chord = 1.5;
    ts_check("pylon", &o, 0, gr_shape_naca_area(0.1) * 1.5 * 1.5 * 2, 0.03, NULL);
}

static void test_wbn(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    o.n = 6;
    ts_check("wbn", &o, 1, -1, 0, "body wing tip pylon nacelle");
    o.half = 2;
    ts_check("wbn", &o, 0, -1, 0, "body wing tip pylon nacelle");
    o.half = 0;
    o.n = 0;
    o.naca = 2412;
    o.length = 40;
    ts_check("wbn", &o, 1, -1, 0, NULL);
}

/* Trapezoid fin from z = -D to H, chord c0 (1 + (taper - 1) z / H). */
static double ts_fin_volume(double c0, double H, double taper, double T, double D)
{
    double cb = c0 * (1 - (taper - 1) * D / H), ct = c0 * taper;
    return T * (H + D) * 0.5 * (cb + ct);
}

static void test_chine(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    ts_check("chine", &o, 0, ts_fin_volume(1, 0.3, 0.4, 0.01, 0.05), 1e-9, "chine");
    o.plate = 1;
    o.n = 8;
    ts_check("chine", &o, 0, -1, 0, "chine plate");
}

static void test_vg(void)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    ts_check("vg", &o, 0, ts_fin_volume(1, 0.4, 1, 0.02, 0.05), 1e-9, "vg");
    o.angle = -25;
    o.taper = 0.5;
    o.sweep = 30;
    ts_check("vg", &o, 0, ts_fin_volume(1, 0.4, 0.5, 0.02, 0.05), 1e-9, NULL);
    o.plate = 1;
    o.n = 6;
    ts_check("vg", &o, 0, -1, 0, "vg plate");
}

static void test_pitot(void)
{
    gr_shape_opts o;
    double R = 0.05, L = 1, H = 0.3, D = 0.05, rs = 0.03;
    double v = TS_PI * R * R * (L - 2 * R) + 4.0 / 3.0 * TS_PI * R * R * R +
               TS_PI * rs * rs * (H + D);
    memset(&o, 0, sizeof o);
    o.n = 6;
    ts_check("pitot", &o, 0, v, 0.2, "pitot stem");
    o.n = 0;
    ts_check("pitot", &o, 0, v, 0.04, NULL);
    o.plate = 1;
    o.n = 5;
    ts_check("pitot", &o, 0, -1, 0, "pitot stem plate");
}

static double ts_volume_of(const char *kind, int32_t n)
{
    gr_ctx *ctx;
    gr_mesh m;
    ts_report r;
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    o.n = n;
    gr_ctx_create(&ctx);
    if (ts_make(ctx, kind, &o, &m) != GR_OK) {
        gr_ctx_destroy(ctx);
        return 0.0;
    }
    ts_inspect(&m, 0, 0, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return r.volume;
}

/* The discretisation error is second order: doubling n divides it by
 * about four (at least by three here). */
static void test_convergence(void)
{
    const char *kinds[] = {"sphere", "nacelle", "naca", "pylon"};
    double exact[4];
    size_t k;
    exact[0] = 4.0 / 3.0 * TS_PI * 0.125;
    exact[1] = 2 * TS_PI * 0.5 * gr_shape_naca_area(0.12) * 4.0;
    exact[2] = ts_wing_volume(0.12, 1, 4, 1);
    exact[3] = gr_shape_naca_area(0.1) * 0.8;
    for (k = 0; k < 4; k++) {
        double e1 = fabs(ts_volume_of(kinds[k], 16) - exact[k]);
        double e2 = fabs(ts_volume_of(kinds[k], 32) - exact[k]);
        double e3 = fabs(ts_volume_of(kinds[k], 64) - exact[k]);
        if (ts_verbose)
            fprintf(stderr, "%s: errors %.3g %.3g %.3g\n", kinds[k], e1, e2, e3);
        GR_CHECK(e2 < e1 / 3.0);
        GR_CHECK(e3 < e2 / 3.0);
    }
}

static int ts_cmp9(const void *pa, const void *pb)
{
    const double *a = (const double *)pa, *b = (const double *)pb;
    int k;
    for (k = 0; k < 9; k++)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

static int ts_cmp3(const double *a, const double *b)
{
    int k;
    for (k = 0; k < 3; k++)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

/* The triangles as corner coordinates, each rotated to start at its
 * smallest corner (orientation kept), sorted. */
static double *ts_tri_list(const gr_mesh *m)
{
    double *t = (double *)malloc(sizeof(double) * 9 * (size_t)m->ntri);
    int32_t i;
    for (i = 0; i < m->ntri; i++) {
        int k, s = 0, c;
        for (k = 1; k < 3; k++)
            if (ts_cmp3(m->xyz + 3 * m->tri[3 * i + k], m->xyz + 3 * m->tri[3 * i + s]) < 0)
                s = k;
        for (k = 0; k < 3; k++)
            for (c = 0; c < 3; c++)
                t[9 * i + 3 * k + c] = m->xyz[3 * m->tri[3 * i + (s + k) % 3] + c];
    }
    qsort(t, (size_t)m->ntri, 9 * sizeof(double), ts_cmp9);
    return t;
}

static double ts_rand(unsigned long *seed, double lo, double hi)
{
    *seed = *seed * 6364136223846793005UL + 1442695040888963407UL;
    return lo + (hi - lo) * (double)((*seed >> 11) % 1000000) / 1e6;
}

/* Random parameters within the documented ranges, small resolutions. */
static void test_random_params(void)
{
    unsigned long seed = 2024;
    int k;
#define TS_RAND(lo, hi) ts_rand(&seed, (lo), (hi))
    for (k = 0; k < 24; k++) {
        gr_shape_opts o;
        int half;
        memset(&o, 0, sizeof o);
        o.n = 4 + (int32_t)TS_RAND(0, 6);
        o.naca = (int32_t)TS_RAND(0, 7) * 1000;
        o.naca += (int32_t)TS_RAND(1, 8) * 100;
        o.naca += (int32_t)TS_RAND(4, 30);
        if (o.naca / 1000 == 0)
            o.naca %= 100;
        o.chord = TS_RAND(0.2, 3);
        o.span = TS_RAND(0.5, 20);
        o.taper = TS_RAND(0.1, 2);
        o.sweep = TS_RAND(-60, 70);
        o.dihedral = TS_RAND(-20, 20);
        half = TS_RAND(0, 1) < 0.5;
        o.half = half ? 1 : 2;
        ts_check("naca", &o, half,
                 (half ? 0.5 : 1.0) * ts_wing_volume(o.naca % 100 / 100.0, o.chord, o.span,
                                                     o.taper),
                 2.5 / ((double)o.n * o.n), NULL);
    }
    for (k = 0; k < 12; k++) {
        gr_shape_opts o;
        double T, D;
        memset(&o, 0, sizeof o);
        o.n = 3 + (int32_t)TS_RAND(0, 8);
        o.chord = TS_RAND(0.1, 2);
        o.height = TS_RAND(0.05, 1);
        o.taper = TS_RAND(0.2, 1.5);
        o.sweep = TS_RAND(-50, 70);
        o.thickness = T = TS_RAND(0.01, 0.2) * o.chord * fmin(1.0, o.taper);
        o.depth = D = TS_RAND(0.0, 0.3) * o.height;
        o.angle = TS_RAND(-45, 45);
        o.plate = k % 3 == 0;
        ts_check(k % 2 ? "vg" : "chine", &o, 0,
                 o.plate ? -1 : ts_fin_volume(o.chord, o.height, o.taper, T, D), 1e-9, NULL);
    }
    for (k = 0; k < 8; k++) {
        gr_shape_opts o;
        memset(&o, 0, sizeof o);
        o.n = 6 + (int32_t)TS_RAND(0, 10);
        o.length = TS_RAND(0.5, 4);
        o.thickness = TS_RAND(0.03, 0.3);
        o.radius = TS_RAND(0.7, 2) * o.thickness * o.length + 0.01;
        /* revolving by n planar trapezoids: Pappus times n sin(2 pi / n) / (2 pi) */
        ts_check("nacelle", &o, 0,
                 2 * TS_PI * o.radius * gr_shape_naca_area(o.thickness) * o.length * o.length *
                     o.n * sin(2 * TS_PI / o.n) / (2 * TS_PI),
                 0.1, NULL);
    }
#undef TS_RAND
}

/* Written as ASCII STL (one solid per zone) and read back: the same
 * nodes bit for bit, the same triangles and zones, still closed. */
static void test_stl_round_trip(void)
{
    const char *kinds[] = {"wbn", "naca", "pitot", "box"};
    size_t k;
    for (k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
        gr_ctx *ctx;
        gr_mesh m, r;
        gr_shape_opts o;
        gr_write_opts wo;
        ts_report rep;
        const char *path = gr_test_tmp("shape_round_trip.stl");
        int32_t i, z, diff = 0;
        memset(&o, 0, sizeof o);
        memset(&wo, 0, sizeof wo);
        o.n = 6;
        wo.binary = -1;
        gr_ctx_create(&ctx);
        GR_CHECK_OK(ctx, ts_make(ctx, kinds[k], &o, &m));
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, &wo));
        gr_mesh_init(&r);
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
        GR_CHECK_EQ(r.ntri, m.ntri);
        GR_CHECK_EQ(r.nnode, m.nnode);
        GR_CHECK_EQ(r.nzone, m.nzone);
        for (z = 0; z < m.nzone && z < r.nzone; z++)
            GR_CHECK_STR(r.zone[z].name, m.zone[z].name);
        if (r.ntri == m.ntri) { /* same oriented triangles, bit for bit */
            double *a = ts_tri_list(&m), *b = ts_tri_list(&r);
            for (i = 0; i < 9 * m.ntri; i++)
                if (a[i] != b[i])
                    diff++;
            free(a);
            free(b);
        }
        GR_CHECK_EQ(diff, 0);
        ts_inspect(&r, strcmp(kinds[k], "wbn") == 0, 0, &rep);
        GR_CHECK_EQ(rep.bad_edges + rep.misoriented + rep.tiny, 0);
        GR_CHECK(rep.volume > 0.0);
        {
            ts_report rm;
            ts_inspect(&m, strcmp(kinds[k], "wbn") == 0, 0, &rm);
            GR_CHECK_NEAR(rep.volume, rm.volume, 1e-12 * rm.volume);
        }
        gr_mesh_free(ctx, &m);
        gr_mesh_free(ctx, &r);
        gr_ctx_destroy(ctx);
    }
}

/* The mesh must fail the checks when it is broken: flip one triangle,
 * drop one, move a node through the surface. */
static void test_checks_fail(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    ts_report r;
    gr_shape_opts o;
    int32_t s;
    memset(&o, 0, sizeof o);
    o.n = 8;
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, ts_make(ctx, "sphere", &o, &m));
    ts_inspect(&m, 0, 1, &r);
    GR_CHECK(r.bad_edges == 0 && r.misoriented == 0 && r.crossings == 0);
    s = m.tri[1];
    m.tri[1] = m.tri[2];
    m.tri[2] = s;
    ts_inspect(&m, 0, 0, &r);
    GR_CHECK_EQ(r.misoriented, 3);
    m.ntri--;
    ts_inspect(&m, 0, 0, &r);
    GR_CHECK(r.bad_edges > 0);
    m.ntri++;
    m.tri[2] = m.tri[1];
    m.tri[1] = s;
    m.xyz[3 * 0] = -m.xyz[3 * 0]; /* the -x pole through to +x */
    ts_inspect(&m, 0, 1, &r);
    GR_CHECK(r.crossings > 0);
    gr_mesh_free(ctx, &m);
    /* half model: its open border must lie in y = 0 */
    o.half = 1;
    GR_CHECK_OK(ctx, ts_make(ctx, "naca", &o, &m));
    ts_inspect(&m, 1, 0, &r);
    GR_CHECK(r.border_edges > 0 && r.bad_edges == 0 && r.ymin == 0.0);
    ts_inspect(&m, 0, 0, &r);
    GR_CHECK(r.bad_edges > 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_errors(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_shape_opts o;
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    GR_CHECK_EQ(gr_shape_make(ctx, "teapot", NULL, &m), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "unknown kind") != NULL);
    memset(&o, 0, sizeof o);
    o.naca = 12345;
    GR_CHECK_EQ(gr_shape_make(ctx, "naca", &o, &m), GR_EINVAL);
    o.naca = 2012 - 12; /* 2000: zero thickness */
    GR_CHECK_EQ(gr_shape_make(ctx, "naca", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.half = 1;
    GR_CHECK_EQ(gr_shape_make(ctx, "sphere", &o, &m), GR_EINVAL);
    o.at[1] = 1.0;
    GR_CHECK_EQ(gr_shape_make(ctx, "naca", &o, &m), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "y = 0") != NULL);
    memset(&o, 0, sizeof o);
    o.length = -1;
    GR_CHECK_EQ(gr_shape_make(ctx, "box", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.thickness = 0.6;
    GR_CHECK_EQ(gr_shape_make(ctx, "nacelle", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.radius = 0.1;
    GR_CHECK_EQ(gr_shape_make(ctx, "nacelle", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.thickness = 0.8;
    GR_CHECK_EQ(gr_shape_make(ctx, "vg", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.angle = 95;
    GR_CHECK_EQ(gr_shape_make(ctx, "vg", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.plate = 1;
    GR_CHECK_EQ(gr_shape_make(ctx, "box", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.sweep = 85;
    GR_CHECK_EQ(gr_shape_make(ctx, "naca", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.size = (double)NAN;
    GR_CHECK_EQ(gr_shape_make(ctx, "box", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.scale = -2;
    GR_CHECK_EQ(gr_shape_make(ctx, "box", &o, &m), GR_EINVAL);
    memset(&o, 0, sizeof o);
    o.size = 1e-6; /* far too many triangles */
    GR_CHECK_EQ(gr_shape_make(ctx, "plate", &o, &m), GR_ERANGE);
    GR_CHECK(m.ntri == 0 && m.xyz == NULL);
    gr_ctx_destroy(ctx);
}

/* Every kind, default options, through an allocator that fails each
 * allocation in turn: errors, never leaks or crashes (checked by ASan). */
static long ts_fail_at, ts_calls;
static void *ts_failing(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (++ts_calls == ts_fail_at)
        return NULL;
    return realloc(ptr, size);
}

static void test_alloc_failure(void)
{
    int i, nfail = 0;
    for (i = 0; gr_shape_kind(i); i++) {
        gr_shape_opts o;
        memset(&o, 0, sizeof o);
        o.n = 4;
        for (ts_fail_at = 2;; ts_fail_at++) {
            gr_ctx *ctx;
            gr_mesh m;
            int rc;
            ts_calls = 0;
            gr_ctx_create_with(&ctx, ts_failing, NULL);
            gr_mesh_init(&m);
            rc = gr_shape_make(ctx, gr_shape_kind(i), &o, &m);
            gr_mesh_free(ctx, &m);
            gr_ctx_destroy(ctx);
            if (rc == GR_OK)
                break;
            if (rc != GR_ENOMEM)
                nfail++;
        }
    }
    GR_CHECK_EQ(nfail, 0);
}

int main(void)
{
    ts_verbose = getenv("TS_VERBOSE") != NULL;
    GR_RUN(test_box);
    GR_RUN(test_plate);
    GR_RUN(test_sphere);
    GR_RUN(test_naca);
    GR_RUN(test_nacelle);
    GR_RUN(test_pylon);
    GR_RUN(test_wbn);
    GR_RUN(test_chine);
    GR_RUN(test_vg);
    GR_RUN(test_pitot);
    GR_RUN(test_random_params);
    GR_RUN(test_convergence);
    GR_RUN(test_stl_round_trip);
    GR_RUN(test_checks_fail);
    GR_RUN(test_errors);
    GR_RUN(test_alloc_failure);
    return gr_test_end("test_shape");
}
