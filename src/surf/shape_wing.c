/* shape_wing.c - lofted wings from NACA 4-digit sections (the naca and
 * pylon kinds) and the wing-body-pylon-nacelle model wbn.
 *
 * Sections: NACA 4-digit thickness with the closed-trailing-edge last
 * coefficient (-0.1036), sampled at cosine-spaced chord stations
 * x_i = (1 - cos(pi i / nc)) / 2; camber is added to z only (upper
 * z = yc + yt, lower z = yc - yt at the same x), so that upper and lower
 * points pair up on vertical lines: a cap is a ladder of trapezoids between
 * them, planar and without overlap, and the section area is exactly the
 * thickness integral whatever the camber.  Leading and trailing edges are
 * single points.  Spanwise the sections are similar (linear taper), swept
 * at the leading edge and sheared upwards by the dihedral. */
#include "surf/shape.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"

#define WING_PI 3.14159265358979323846

double gr_shape_naca_thick(double t, double x)
{
    double s = sqrt(x);
    return 5.0 * t * (0.2969 * s + x * (-0.1260 + x * (-0.3516 + x * (0.2843 - 0.1036 * x))));
}

double gr_shape_naca_camber(double m, double p, double x)
{
    if (m <= 0.0 || p <= 0.0)
        return 0.0;
    if (x < p)
        return m / (p * p) * (2.0 * p * x - x * x);
    return m / ((1.0 - p) * (1.0 - p)) * ((1.0 - 2.0 * p) + 2.0 * p * x - x * x);
}

double gr_shape_naca_area(double t)
{
    return 10.0 * t *
           (0.2969 * 2.0 / 3.0 - 0.1260 / 2.0 - 0.3516 / 3.0 + 0.2843 / 4.0 - 0.1036 / 5.0);
}

/* Unit-chord section loop: 2 nc points, 0 = leading edge, 1..nc-1 upper,
 * nc = trailing edge, nc+1..2nc-1 lower going back to the leading edge. */
static void wing_section(const gr_shape_wing *w, double *sx, double *sz)
{
    int32_t nc = w->nc, i, np = 2 * nc;
    for (i = 0; i <= nc; i++) {
        double x = i == nc ? 1.0 : 0.5 * (1.0 - cos(WING_PI * ((double)i / (double)nc)));
        double yc = (i == 0 || i == nc) ? 0.0 : gr_shape_naca_camber(w->m, w->p, x);
        double yt = (i == 0 || i == nc) ? 0.0 : gr_shape_naca_thick(w->t, x);
        sx[i] = x;
        sz[i] = yc + yt;
        if (i > 0 && i < nc) {
            sx[np - i] = x;
            sz[np - i] = yc - yt;
        }
    }
}

int gr_shape_wing_make(gr_shape_b *b, const gr_shape_frame *f, const gr_shape_wing *w)
{
    int32_t nc = w->nc, np = 2 * nc, j0 = w->both ? -w->ns : 0, j, k, i, first;
    double *sx, *sz;
    int rc = GR_OK;
    if (nc < 3 || w->ns < 1)
        return gr_error(b->ctx, GR_EINVAL, "shape: wing resolution too coarse");
    GR_TRY(gr_shape_budget(b, 4.0 * (double)nc * (double)w->ns * (w->both ? 2.0 : 1.0)));
    sx = (double *)gr_alloc(b->ctx, (size_t)np, 2 * sizeof *sx);
    if (!sx)
        return GR_ENOMEM;
    sz = sx + np;
    wing_section(w, sx, sz);
    gr_shape_begin(b);
    first = (int32_t)(b->xyz.n / 3);
    for (j = j0; j <= w->ns && rc == GR_OK; j++) {
        double eta = (double)(j < 0 ? -j : j) / (double)w->ns;
        double y = j == 0 ? 0.0 : (j < 0 ? -w->semispan * eta : w->semispan * eta);
        double ay = fabs(y), c = w->chord * (1.0 - (1.0 - w->taper) * eta);
        double xle = ay * tan(w->sweep), zoff = ay * tan(w->dihedral);
        for (k = 0; k < np && rc == GR_OK; k++) {
            double loc[3], q[3];
            int32_t id;
            loc[0] = xle + c * sx[k];
            loc[1] = y;
            loc[2] = zoff + c * sz[k];
            gr_shape_frame_map(f, loc, q);
            rc = gr_shape_point(b, q, &id);
        }
    }
    gr_free(b->ctx, sx);
    GR_TRY(rc);
#define WING_PT(j, k) (first + ((j) - j0) * np + ((k) % np))
    for (j = j0; j < w->ns; j++)
        for (k = 0; k < np; k++)
            GR_TRY(gr_shape_quad(b, WING_PT(j, k), WING_PT(j, k + 1), WING_PT(j + 1, k + 1),
                                 WING_PT(j + 1, k), w->tag_wing));
    /* caps: ladders between upper i and lower i (= np - i) */
    for (i = 0; i < 2; i++) {
        int32_t js = i == 0 ? w->ns : j0, tag = w->tag_tip, u;
        if (i == 1 && !w->both) {
            if (w->open_root)
                break;
            tag = w->tag_wing;
        }
        GR_TRY(gr_shape_tri(b, WING_PT(js, 0), WING_PT(js, 1), WING_PT(js, np - 1), tag));
        for (u = 1; u < nc - 1; u++)
            GR_TRY(gr_shape_quad(b, WING_PT(js, u), WING_PT(js, u + 1), WING_PT(js, np - u - 1),
                                 WING_PT(js, np - u), tag));
        GR_TRY(gr_shape_tri(b, WING_PT(js, nc - 1), WING_PT(js, nc), WING_PT(js, nc + 1), tag));
    }
#undef WING_PT
    return gr_shape_end(b, w->open_root && !w->both);
}

/* Parse NACA digits mpxx into the wing (0 means 0012). */
static int wing_digits(gr_ctx *ctx, int32_t naca, gr_shape_wing *w)
{
    int32_t d = naca == 0 ? 12 : naca, m = d / 1000, p = (d / 100) % 10, tt = d % 100;
    if (d < 0 || d > 9999 || tt < 1 || tt > 40 || (m > 0 && p == 0) || (m == 0 && p > 0))
        return gr_error(ctx, GR_EINVAL,
                        "shape: NACA %04d is not a usable 4-digit section (thickness 01-40, "
                        "camber position 1-9 with camber)",
                        (int)d);
    w->m = m / 100.0;
    w->p = p / 10.0;
    w->t = tt / 100.0;
    return GR_OK;
}

static double wing_def(double v, double def)
{
    return v != 0.0 ? v : def;
}

static int wing_check(gr_ctx *ctx, const gr_shape_wing *w)
{
    if (!(w->chord > 0.0 && w->semispan > 0.0))
        return gr_error(ctx, GR_EINVAL, "shape: chord and span must be positive");
    if (!(w->taper > 0.0 && w->taper <= 10.0))
        return gr_error(ctx, GR_EINVAL, "shape: taper %g must be in (0, 10]", w->taper);
    if (!(fabs(w->sweep) < 80.0 * WING_PI / 180.0))
        return gr_error(ctx, GR_EINVAL, "shape: sweep must be within (-80, 80) degrees");
    if (!(fabs(w->dihedral) < 45.0 * WING_PI / 180.0))
        return gr_error(ctx, GR_EINVAL, "shape: dihedral must be within (-45, 45) degrees");
    return GR_OK;
}

static double wing_h(const gr_shape_opts *o, double ref, int32_t ndef)
{
    if (o->size > 0.0)
        return o->size;
    return ref / (double)(o->n > 0 ? o->n : ndef);
}

int gr_shape_naca(gr_shape_b *b, const gr_shape_opts *o)
{
    gr_shape_wing w;
    gr_shape_frame f;
    double h;
    memset(&w, 0, sizeof w);
    GR_TRY(wing_digits(b->ctx, o->naca, &w));
    w.chord = wing_def(o->chord, 1.0);
    w.semispan = 0.5 * wing_def(o->span, 4.0);
    w.taper = wing_def(o->taper, 1.0);
    w.sweep = o->sweep * WING_PI / 180.0;
    w.dihedral = o->dihedral * WING_PI / 180.0;
    GR_TRY(wing_check(b->ctx, &w));
    h = wing_h(o, w.chord, 24);
    w.nc = gr_shape_count(w.chord, h, 4);
    w.ns = gr_shape_count(w.semispan, 2.0 * h, 2);
    w.both = o->half != 1;
    w.open_root = o->half == 1;
    GR_TRY(gr_shape_zone(b, "wing", &w.tag_wing));
    GR_TRY(gr_shape_zone(b, "tip", &w.tag_tip));
    gr_shape_frame_identity(&f);
    return gr_shape_wing_make(b, &f, &w);
}

/* Pylon frame: chord along x, span along the frame's ey, thickness along
 * the frame's ez. */
static int wing_pylon(gr_shape_b *b, const double o3[3], double chord, double height,
                      double thick, double sweep, double taper, int up, double h, int32_t tag)
{
    gr_shape_wing w;
    gr_shape_frame f;
    memset(&w, 0, sizeof w);
    memset(&f, 0, sizeof f);
    w.t = thick;
    w.chord = chord;
    w.semispan = height;
    w.taper = taper;
    w.sweep = sweep;
    w.nc = gr_shape_count(chord, h, 4);
    w.ns = gr_shape_count(height, 2.0 * h, 2);
    w.tag_wing = w.tag_tip = tag;
    GR_TRY(wing_check(b->ctx, &w));
    memcpy(f.o, o3, sizeof f.o);
    f.ex[0] = 1.0;
    f.ey[2] = up ? 1.0 : -1.0;
    f.ez[1] = 1.0;
    return gr_shape_wing_make(b, &f, &w);
}

int gr_shape_pylon(gr_shape_b *b, const gr_shape_opts *o)
{
    double c = wing_def(o->chord, 1.0), H = wing_def(o->height, 0.8),
           t = wing_def(o->thickness, 0.1), zero[3] = {0.0, 0.0, 0.0};
    int32_t tag;
    if (!(t > 0.0 && t <= 0.4))
        return gr_error(b->ctx, GR_EINVAL, "shape: pylon thickness %g must be in (0, 0.4]", t);
    GR_TRY(gr_shape_zone(b, "pylon", &tag));
    return wing_pylon(b, zero, c, H, t, o->sweep * WING_PI / 180.0, wing_def(o->taper, 1.0), 1,
                      wing_h(o, c, 24), tag);
}

/* Half (or full) fuselage: elliptic nose over the first quarter, cylinder,
 * elliptic tail closing at x = L (both ends meet the axis at right angles,
 * so no cusp stops the prism layers). */
static int wing_body(gr_shape_b *b, double L, double R, double h, int half, int32_t tag)
{
    int32_t np = gr_shape_count(L, 0.7 * h, 12) + 1, nt, k;
    double *px, *pr, xn = 0.25 * L, xt = 0.65 * L;
    gr_shape_frame f;
    int rc;
    nt = gr_shape_count(half ? WING_PI * R : 2.0 * WING_PI * R, h, half ? 4 : 8);
    px = (double *)gr_alloc(b->ctx, (size_t)np, 2 * sizeof *px);
    if (!px)
        return GR_ENOMEM;
    pr = px + np;
    for (k = 0; k < np; k++) {
        /* cluster at the nose and the tail */
        double s = 0.5 * (1.0 - cos(WING_PI * ((double)k / (double)(np - 1))));
        double x = L * s, r;
        if (x < xn)
            r = R * sqrt(fmax(0.0, 1.0 - (1.0 - x / xn) * (1.0 - x / xn)));
        else if (x <= xt)
            r = R;
        else /* elliptic: the tail closes smoothly, like the nose (no cusp) */
            r = R * sqrt(fmax(0.0, 1.0 - ((x - xt) / (L - xt)) * ((x - xt) / (L - xt))));
        px[k] = x;
        pr[k] = r;
    }
    px[0] = 0.0;
    px[np - 1] = L;
    pr[0] = pr[np - 1] = 0.0;
    gr_shape_frame_identity(&f);
    gr_shape_begin(b);
    rc = gr_shape_revolve(b, &f, px, pr, np, 0, nt, half, tag);
    gr_free(b->ctx, px);
    GR_TRY(rc);
    return gr_shape_end(b, half);
}

/* The layout, for fuselage length 10 (everything scales with length):
 * fuselage radius 0.6; low wing NACA (default 0012) with root chord 3 at
 * x = 3.5, z = -0.25, span 12, taper 0.3, sweep 30, dihedral 5; at
 * y = 2.2 a pylon (NACA 0010, chord 0.8) from the nacelle's mean wall
 * radius up to the wing's chord plane, and a flow-through nacelle (length
 * 1.8, radius 0.35, thickness 0.12) whose lip is at x = 4.3. */
int gr_shape_wbn(gr_shape_b *b, const gr_shape_opts *o)
{
    double L = wing_def(o->length, 10.0), s = L / 10.0, h = wing_h(o, 3.0 * s, 16);
    double yp = 2.2 * s, zw, xle, cl, zn, side;
    int32_t tb, tw, tt, tpy, tn, n;
    int half = o->half == 1;
    gr_shape_wing w;
    gr_shape_frame f;
    if (!(L > 0.0))
        return gr_error(b->ctx, GR_EINVAL, "shape: length must be positive");
    GR_TRY(gr_shape_zone(b, "body", &tb));
    GR_TRY(gr_shape_zone(b, "wing", &tw));
    GR_TRY(gr_shape_zone(b, "tip", &tt));
    GR_TRY(gr_shape_zone(b, "pylon", &tpy));
    GR_TRY(gr_shape_zone(b, "nacelle", &tn));
    GR_TRY(wing_body(b, L, 0.6 * s, h, half, tb));

    memset(&w, 0, sizeof w);
    GR_TRY(wing_digits(b->ctx, o->naca, &w));
    w.chord = 3.0 * s;
    w.semispan = 6.0 * s;
    w.taper = 0.3;
    w.sweep = 30.0 * WING_PI / 180.0;
    w.dihedral = 5.0 * WING_PI / 180.0;
    w.nc = gr_shape_count(w.chord, h, 6);
    w.ns = gr_shape_count(w.semispan, 2.0 * h, 4);
    w.both = !half;
    w.open_root = half;
    w.tag_wing = tw;
    w.tag_tip = tt;
    gr_shape_frame_identity(&f);
    f.o[0] = 3.5 * s;
    f.o[2] = -0.25 * s;
    GR_TRY(gr_shape_wing_make(b, &f, &w));

    /* the wing's chord plane and leading edge at the pylon station */
    zw = -0.25 * s + yp * tan(w.dihedral);
    xle = 3.5 * s + yp * tan(w.sweep);
    cl = w.chord * (1.0 - (1.0 - w.taper) * yp / w.semispan);
    zn = zw - 0.75 * s; /* nacelle axis */
    n = o->size > 0.0 ? 0 : (o->n > 0 ? 2 * o->n : 32);
    for (side = 1.0; side >= -1.0; side -= 2.0) {
        double po[3];
        po[0] = xle + 0.1 * cl;
        po[1] = side * yp;
        po[2] = zw;
        GR_TRY(wing_pylon(b, po, 0.8 * s, zw - (zn + 0.35 * s), 0.10, 0.0, 1.0, 0, h, tpy));
        gr_shape_frame_identity(&f);
        f.o[0] = 4.3 * s;
        f.o[1] = side * yp;
        f.o[2] = zn;
        GR_TRY(gr_shape_nacelle_make(b, &f, 1.8 * s, 0.35 * s, 0.12, h, n, tn));
        if (half)
            break;
    }
    return GR_OK;
}
