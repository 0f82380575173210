/* shape.c - parametric test geometries: the component builder (weld,
 * orientation by propagation over shared edges, outward by the sign of the
 * divergence-theorem volume), the mapped-hexahedron and revolution
 * primitives, and the kinds box, plate, sphere, nacelle, chine, vg, pitot.
 * The wing kinds are in shape_wing.c.
 *
 * Every component is built so that it cannot self-intersect: structured
 * grids of a convex hexahedron, of a simple profile revolved by planar
 * trapezoids (every meridian cut is the profile scaled radially), or of
 * similar wing sections.  Points of a component that are equal (==)
 * are one node (faces of a hexahedron are generated separately and welded);
 * every interpolation returns an end value exactly, so that shared edges,
 * planar faces and the symmetry plane y = 0 are exact. */
#include "surf/shape.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "core/hash.h"

#define SHAPE_PI 3.14159265358979323846
#define SHAPE_MAXCOUNT 20000
#define SHAPE_MAXTRI 20000000

/* ---------------------------------------------------------------- frames */

void gr_shape_frame_identity(gr_shape_frame *f)
{
    memset(f, 0, sizeof *f);
    f->ex[0] = 1.0;
    f->ey[1] = 1.0;
    f->ez[2] = 1.0;
}

void gr_shape_frame_map(const gr_shape_frame *f, const double loc[3], double out[3])
{
    int k;
    for (k = 0; k < 3; k++)
        out[k] = f->o[k] + loc[0] * f->ex[k] + loc[1] * f->ey[k] + loc[2] * f->ez[k];
}

int32_t gr_shape_count(double len, double h, int32_t lo)
{
    double c = ceil(len / h - 1e-9);
    if (!(c >= (double)lo))
        return lo;
    if (c > SHAPE_MAXCOUNT)
        return SHAPE_MAXCOUNT;
    return (int32_t)c;
}

/* --------------------------------------------------------------- builder */

int gr_shape_zone(gr_shape_b *b, const char *name, int32_t *tag)
{
    int32_t i;
    for (i = 0; i < b->nzone; i++)
        if (strcmp(b->names[i], name) == 0) {
            *tag = i + 1;
            return GR_OK;
        }
    if (b->nzone == GR_SHAPE_MAXZONE)
        return gr_error(b->ctx, GR_EFAIL, "shape: too many zones");
    strncpy(b->names[b->nzone], name, GR_NAME_MAX - 1);
    b->names[b->nzone][GR_NAME_MAX - 1] = '\0';
    *tag = ++b->nzone;
    return GR_OK;
}

int gr_shape_point(gr_shape_b *b, const double p[3], int32_t *id)
{
    if (b->xyz.n / 3 >= (size_t)INT32_MAX - 1)
        return gr_error(b->ctx, GR_ERANGE, "shape: more than 2^31 nodes");
    *id = (int32_t)(b->xyz.n / 3);
    return gr_vec_append(b->ctx, &b->xyz, p, 3);
}

int gr_shape_budget(gr_shape_b *b, double ntri)
{
    if (!(ntri + (double)b->zone.n <= SHAPE_MAXTRI))
        return gr_error(b->ctx, GR_ERANGE,
                        "shape: about %.3g triangles asked for, more than %d: use a coarser "
                        "resolution",
                        ntri + (double)b->zone.n, SHAPE_MAXTRI);
    return GR_OK;
}

int gr_shape_tri(gr_shape_b *b, int32_t a, int32_t c, int32_t d, int32_t tag)
{
    int32_t t[3];
    if (b->zone.n >= SHAPE_MAXTRI)
        return gr_error(b->ctx, GR_ERANGE,
                        "shape: more than %d triangles: use a coarser resolution",
                        SHAPE_MAXTRI);
    t[0] = a;
    t[1] = c;
    t[2] = d;
    GR_TRY(gr_vec_append(b->ctx, &b->tri, t, 3));
    return gr_vec_push_i32(b->ctx, &b->zone, tag);
}

static double shape_dist2(const double *x, int32_t a, int32_t c)
{
    double dx = x[3 * a] - x[3 * c], dy = x[3 * a + 1] - x[3 * c + 1],
           dz = x[3 * a + 2] - x[3 * c + 2];
    return dx * dx + dy * dy + dz * dz;
}

int gr_shape_quad(gr_shape_b *b, int32_t a, int32_t c, int32_t d, int32_t e, int32_t tag)
{
    const double *x = (const double *)b->xyz.data;
    if (shape_dist2(x, a, d) <= shape_dist2(x, c, e)) {
        GR_TRY(gr_shape_tri(b, a, c, d, tag));
        return gr_shape_tri(b, a, d, e, tag);
    }
    GR_TRY(gr_shape_tri(b, a, c, e, tag));
    return gr_shape_tri(b, c, d, e, tag);
}

void gr_shape_begin(gr_shape_b *b)
{
    b->node0 = b->xyz.n / 3;
    b->tri0 = b->zone.n;
}

typedef struct shape_key {
    double p[3];
    int32_t id;
} shape_key;

static int shape_cmp_key(const void *pa, const void *pb)
{
    const shape_key *a = (const shape_key *)pa, *c = (const shape_key *)pb;
    int k;
    for (k = 0; k < 3; k++) {
        if (a->p[k] < c->p[k])
            return -1;
        if (a->p[k] > c->p[k])
            return 1;
    }
    return a->id < c->id ? -1 : a->id > c->id;
}

/* Merge equal points of the open component, keeping first-seen order. */
static int shape_weld(gr_shape_b *b)
{
    gr_ctx *ctx = b->ctx;
    double *x = (double *)b->xyz.data;
    int32_t *t = (int32_t *)b->tri.data;
    int32_t n0 = (int32_t)b->node0, n = (int32_t)(b->xyz.n / 3) - n0, i, nn = 0;
    int32_t *rep, *newid;
    shape_key *ord;
    size_t k;
    if (n <= 0)
        return GR_OK;
    ord = (shape_key *)gr_alloc(ctx, (size_t)n, sizeof *ord);
    rep = (int32_t *)gr_alloc(ctx, (size_t)n, 2 * sizeof *rep);
    if (!ord || !rep) {
        gr_free(ctx, ord);
        gr_free(ctx, rep);
        return GR_ENOMEM;
    }
    newid = rep + n;
    for (i = 0; i < n; i++) {
        memcpy(ord[i].p, x + 3 * (size_t)(n0 + i), sizeof ord[i].p);
        ord[i].id = i;
    }
    qsort(ord, (size_t)n, sizeof *ord, shape_cmp_key);
    for (i = 0; i < n; i++) {
        if (i > 0 && ord[i].p[0] == ord[i - 1].p[0] && ord[i].p[1] == ord[i - 1].p[1] &&
            ord[i].p[2] == ord[i - 1].p[2])
            rep[ord[i].id] = rep[ord[i - 1].id];
        else
            rep[ord[i].id] = ord[i].id;
    }
    for (i = 0; i < n; i++) {
        if (rep[i] == i) {
            newid[i] = nn;
            if (nn != i)
                memmove(x + 3 * (size_t)(n0 + nn), x + 3 * (size_t)(n0 + i), 3 * sizeof *x);
            nn++;
        } else {
            newid[i] = newid[rep[i]];
        }
    }
    for (k = 3 * b->tri0; k < b->tri.n; k++)
        t[k] = n0 + newid[t[k] - n0];
    b->xyz.n = 3 * (size_t)(n0 + nn);
    gr_free(ctx, ord);
    gr_free(ctx, rep);
    return GR_OK;
}

/* Twice the signed volume contribution (times 3) of one triangle: closed
 * surfaces use (p - c) . n / 3, half surfaces y n_y (flux of (0, y, 0),
 * zero through the missing face in y = 0). */
static double shape_tri_vol(const double *x, const int32_t *t, const double c[3], int half)
{
    const double *p = x + 3 * t[0], *q = x + 3 * t[1], *r = x + 3 * t[2];
    double a[3], e[3], f[3];
    int k;
    for (k = 0; k < 3; k++) {
        a[k] = p[k] - c[k];
        e[k] = q[k] - p[k];
        f[k] = r[k] - p[k];
    }
    if (half) {
        double ny = e[2] * f[0] - e[0] * f[2];
        return ny * (p[1] + q[1] + r[1]) / 6.0;
    }
    return (a[0] * (e[1] * f[2] - e[2] * f[1]) + a[1] * (e[2] * f[0] - e[0] * f[2]) +
            a[2] * (e[0] * f[1] - e[1] * f[0])) /
           6.0;
}

static void shape_flip(int32_t *t)
{
    int32_t s = t[1];
    t[1] = t[2];
    t[2] = s;
}

/* Orient every connected piece of the open component consistently
 * (breadth-first over shared edges), then outwards. */
static int shape_orient(gr_shape_b *b, int half)
{
    gr_ctx *ctx = b->ctx;
    const double *x = (const double *)b->xyz.data;
    int32_t *t = (int32_t *)b->tri.data + 3 * b->tri0;
    int32_t nt = (int32_t)(b->zone.n - b->tri0), i, ne = 0, head, tail;
    int32_t *et = NULL, *piece = NULL, *queue = NULL;
    gr_hash h;
    double c[3] = {0.0, 0.0, 0.0};
    int rc = GR_OK, npiece = 0;
    size_t k, nn = b->xyz.n / 3 - b->node0;

    if (nt == 0)
        return gr_error(ctx, GR_EGEOM, "shape: empty component");
    for (k = b->node0; k < b->xyz.n / 3; k++) {
        c[0] += x[3 * k] / (double)nn;
        c[1] += x[3 * k + 1] / (double)nn;
        c[2] += x[3 * k + 2] / (double)nn;
    }
    GR_TRY(gr_hash_init(ctx, &h, 2, 3 * (size_t)nt / 2 + 1));
    et = (int32_t *)gr_alloc(ctx, (size_t)nt * 3, 2 * sizeof *et); /* <= 3 nt edges */
    piece = (int32_t *)gr_alloc(ctx, (size_t)nt, 2 * sizeof *piece);
    if (!et || !piece) {
        rc = GR_ENOMEM;
        goto done;
    }
    queue = piece + nt;
    for (i = 0; i < nt && rc == GR_OK; i++) {
        int e;
        for (e = 0; e < 3; e++) {
            int32_t key[2] = {t[3 * i + e], t[3 * i + (e + 1) % 3]}, old;
            rc = gr_hash_put(ctx, &h, key, ne, &old);
            if (rc != GR_OK)
                break;
            if (old < 0) {
                et[2 * ne] = i;
                et[2 * ne + 1] = -1;
                ne++;
            } else if (et[2 * old + 1] < 0 && et[2 * old] != i) {
                et[2 * old + 1] = i;
            } else {
                rc = gr_error(ctx, GR_EFAIL,
                              "shape: internal error: edge %d-%d in more than two triangles",
                              (int)key[0], (int)key[1]);
                break;
            }
        }
    }
    if (rc != GR_OK)
        goto done;
    for (i = 0; i < nt; i++)
        piece[i] = -1;
    for (i = 0; i < nt && rc == GR_OK; i++) {
        double vol = 0.0;
        int32_t j;
        if (piece[i] >= 0)
            continue;
        head = tail = 0;
        queue[tail++] = i;
        piece[i] = npiece;
        while (head < tail && rc == GR_OK) {
            int32_t s = queue[head++];
            int e;
            for (e = 0; e < 3; e++) {
                int32_t a = t[3 * s + e], d = t[3 * s + (e + 1) % 3], key[2] = {a, d};
                int32_t id = gr_hash_get(&h, key), o, f;
                o = et[2 * id] == s ? et[2 * id + 1] : et[2 * id];
                if (o < 0)
                    continue;
                /* o must run d -> a */
                for (f = 0; f < 3; f++)
                    if (t[3 * o + f] == a)
                        break;
                if (t[3 * o + (f + 1) % 3] == d) { /* same direction */
                    if (piece[o] >= 0) {
                        rc = gr_error(ctx, GR_EFAIL,
                                      "shape: internal error: non-orientable component");
                        break;
                    }
                    shape_flip(t + 3 * o);
                }
                if (piece[o] < 0) {
                    piece[o] = npiece;
                    queue[tail++] = o;
                }
            }
        }
        for (j = 0; j < tail; j++)
            vol += shape_tri_vol(x, t + 3 * queue[j], c, half);
        if (!(fabs(vol) > 0.0)) {
            rc = gr_error(ctx, GR_EGEOM, "shape: a component encloses no volume");
            break;
        }
        if (vol < 0.0)
            for (j = 0; j < tail; j++)
                shape_flip(t + 3 * queue[j]);
        npiece++;
    }
done:
    gr_hash_free(ctx, &h);
    gr_free(ctx, et);
    gr_free(ctx, piece);
    return rc;
}

int gr_shape_end(gr_shape_b *b, int half)
{
    const int32_t *t;
    size_t k;
    GR_TRY(shape_weld(b));
    t = (const int32_t *)b->tri.data;
    for (k = b->tri0; k < b->zone.n; k++)
        if (t[3 * k] == t[3 * k + 1] || t[3 * k + 1] == t[3 * k + 2] ||
            t[3 * k] == t[3 * k + 2])
            return gr_error(b->ctx, GR_EGEOM,
                            "shape: degenerate triangle (a dimension is zero or too small "
                            "for the resolution)");
    return shape_orient(b, half);
}

/* ------------------------------------------------------------ primitives */

/* a (1 - s) + c s, exact at s = 0, s = 1 and when a = c. */
static double shape_lerp(double a, double c, double s)
{
    if (a == c || s == 0.0)
        return a;
    if (s == 1.0)
        return c;
    return a * (1.0 - s) + c * s;
}

static void shape_trilinear(const double c[24], const double uvw[3], double out[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        double u = uvw[0], v = uvw[1], w = uvw[2];
        double b01 = shape_lerp(c[0 + k], c[3 + k], u), b32 = shape_lerp(c[9 + k], c[6 + k], u);
        double t45 = shape_lerp(c[12 + k], c[15 + k], u), t76 = shape_lerp(c[21 + k], c[18 + k], u);
        out[k] = shape_lerp(shape_lerp(b01, b32, v), shape_lerp(t45, t76, v), w);
    }
}

int gr_shape_hexa(gr_shape_b *b, const double c[24], int32_t nu, int32_t nv, int32_t nw,
                  const int32_t tag[6])
{
    int32_t cnt[3];
    int a, f;
    cnt[0] = nu;
    cnt[1] = nv;
    cnt[2] = nw;
    GR_TRY(gr_shape_budget(b, 4.0 * ((double)nu * nv + (double)nv * nw + (double)nu * nw)));
    for (a = 0; a < 3; a++)
        for (f = 0; f < 2; f++) {
            /* free axes p, q cyclic after a, swapped on the low face */
            int p = f ? (a + 1) % 3 : (a + 2) % 3, q = f ? (a + 2) % 3 : (a + 1) % 3;
            int32_t np = cnt[p], nq = cnt[q], i, j, base = (int32_t)(b->xyz.n / 3);
            for (j = 0; j <= nq; j++)
                for (i = 0; i <= np; i++) {
                    double uvw[3], pt[3];
                    int32_t id;
                    uvw[a] = (double)f;
                    uvw[p] = (double)i / (double)np;
                    uvw[q] = (double)j / (double)nq;
                    shape_trilinear(c, uvw, pt);
                    GR_TRY(gr_shape_point(b, pt, &id));
                }
            for (j = 0; j < nq; j++)
                for (i = 0; i < np; i++) {
                    int32_t v0 = base + j * (np + 1) + i;
                    GR_TRY(gr_shape_quad(b, v0, v0 + 1, v0 + np + 2, v0 + np + 1,
                                         tag[2 * a + f]));
                }
        }
    return GR_OK;
}

int gr_shape_revolve(gr_shape_b *b, const gr_shape_frame *f, const double *px, const double *pr,
                     int32_t np, int closed, int32_t ntheta, int half, int32_t tag)
{
    int32_t nring = half ? ntheta + 1 : ntheta, k, j, k0 = closed ? 0 : 1,
            k1 = closed ? np - 1 : np - 2, pole[2] = {-1, -1}, first;
    if (np < 3 || ntheta < (half ? 2 : 3))
        return gr_error(b->ctx, GR_EINVAL, "shape: revolution too coarse");
    GR_TRY(gr_shape_budget(b, 2.0 * (double)np * (double)ntheta));
    if (!closed) {
        double p0[3] = {px[0], 0.0, 0.0}, p1[3] = {px[np - 1], 0.0, 0.0}, q[3];
        gr_shape_frame_map(f, p0, q);
        GR_TRY(gr_shape_point(b, q, &pole[0]));
        gr_shape_frame_map(f, p1, q);
        GR_TRY(gr_shape_point(b, q, &pole[1]));
    }
    first = (int32_t)(b->xyz.n / 3);
    for (k = k0; k <= k1; k++)
        for (j = 0; j < nring; j++) {
            double th, cs, sn, loc[3], q[3];
            int32_t id;
            if (half) {
                th = -0.5 * SHAPE_PI + SHAPE_PI * ((double)j / (double)ntheta);
                cs = (j == 0 || j == ntheta) ? 0.0 : cos(th);
                sn = j == 0 ? -1.0 : j == ntheta ? 1.0 : sin(th);
            } else {
                th = 2.0 * SHAPE_PI * ((double)j / (double)ntheta);
                cs = cos(th);
                sn = sin(th);
            }
            loc[0] = px[k];
            loc[1] = pr[k] * cs;
            loc[2] = pr[k] * sn;
            gr_shape_frame_map(f, loc, q);
            GR_TRY(gr_shape_point(b, q, &id));
        }
#define SHAPE_RING(k, j) (first + ((k) - k0) * nring + ((j) % nring))
    for (k = k0; k <= k1; k++) {
        int32_t kn = k + 1;
        if (k == k1) {
            if (!closed)
                break;
            kn = k0;
        }
        for (j = 0; j < ntheta; j++)
            GR_TRY(gr_shape_quad(b, SHAPE_RING(k, j), SHAPE_RING(kn, j), SHAPE_RING(kn, j + 1),
                                 SHAPE_RING(k, j + 1), tag));
    }
    if (!closed)
        for (j = 0; j < ntheta; j++) {
            GR_TRY(gr_shape_tri(b, pole[0], SHAPE_RING(k0, j + 1), SHAPE_RING(k0, j), tag));
            GR_TRY(gr_shape_tri(b, pole[1], SHAPE_RING(k1, j), SHAPE_RING(k1, j + 1), tag));
        }
#undef SHAPE_RING
    return GR_OK;
}

/* ------------------------------------------------------------- the kinds */

/* Target edge length: size, or ref / n (n from the options or ndef). */
static double shape_h(const gr_shape_opts *o, double ref, int32_t ndef)
{
    if (o->size > 0.0)
        return o->size;
    return ref / (double)(o->n > 0 ? o->n : ndef);
}

static double shape_def(double v, double def)
{
    return v != 0.0 ? v : def;
}

static int shape_pos(gr_ctx *ctx, const char *what, double v)
{
    if (!(isfinite(v) && v > 0.0))
        return gr_error(ctx, GR_EINVAL, "shape: %s must be positive, got %g", what, v);
    return GR_OK;
}

/* Axis-aligned box [lo, hi] as one component. */
static int shape_box_comp(gr_shape_b *b, const double lo[3], const double hi[3], double h,
                          const int32_t tag[6])
{
    double c[24];
    int k;
    for (k = 0; k < 8; k++) {
        int u = (k == 1 || k == 2 || k == 5 || k == 6), v = (k == 2 || k == 3 || k == 6 || k == 7);
        c[3 * k] = u ? hi[0] : lo[0];
        c[3 * k + 1] = v ? hi[1] : lo[1];
        c[3 * k + 2] = k >= 4 ? hi[2] : lo[2];
    }
    gr_shape_begin(b);
    GR_TRY(gr_shape_hexa(b, c, gr_shape_count(hi[0] - lo[0], h, 1),
                         gr_shape_count(hi[1] - lo[1], h, 1), gr_shape_count(hi[2] - lo[2], h, 1),
                         tag));
    return gr_shape_end(b, 0);
}

static int shape_box(gr_shape_b *b, const gr_shape_opts *o)
{
    static const char *names[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
    double L = shape_def(o->length, 1.0), W = shape_def(o->width, 1.0),
           H = shape_def(o->height, 1.0), lo[3], hi[3];
    int32_t tag[6];
    int k;
    GR_TRY(shape_pos(b->ctx, "length", L));
    GR_TRY(shape_pos(b->ctx, "width", W));
    GR_TRY(shape_pos(b->ctx, "height", H));
    for (k = 0; k < 6; k++)
        GR_TRY(gr_shape_zone(b, names[k], &tag[k]));
    lo[0] = -0.5 * L;
    hi[0] = 0.5 * L;
    lo[1] = -0.5 * W;
    hi[1] = 0.5 * W;
    lo[2] = -0.5 * H;
    hi[2] = 0.5 * H;
    return shape_box_comp(b, lo, hi, shape_h(o, fmax(L, fmax(W, H)), 8), tag);
}

static int shape_plate_comp(gr_shape_b *b, double L, double W, double T, double xc, double yc,
                            double h, int one_zone)
{
    int32_t tag[6], top, bot, side;
    double lo[3], hi[3];
    if (one_zone) {
        GR_TRY(gr_shape_zone(b, "plate", &top));
        bot = side = top;
    } else {
        GR_TRY(gr_shape_zone(b, "plate_top", &top));
        GR_TRY(gr_shape_zone(b, "plate_bottom", &bot));
        GR_TRY(gr_shape_zone(b, "plate_side", &side));
    }
    tag[0] = tag[1] = tag[2] = tag[3] = side;
    tag[4] = bot;
    tag[5] = top;
    lo[0] = xc - 0.5 * L;
    hi[0] = xc + 0.5 * L;
    lo[1] = yc - 0.5 * W;
    hi[1] = yc + 0.5 * W;
    lo[2] = -T;
    hi[2] = 0.0;
    return shape_box_comp(b, lo, hi, h, tag);
}

static int shape_plate(gr_shape_b *b, const gr_shape_opts *o)
{
    double L = shape_def(o->length, 1.0), W = shape_def(o->width, 1.0),
           T = shape_def(o->thickness, 0.02);
    GR_TRY(shape_pos(b->ctx, "length", L));
    GR_TRY(shape_pos(b->ctx, "width", W));
    GR_TRY(shape_pos(b->ctx, "thickness", T));
    return shape_plate_comp(b, L, W, T, 0.0, 0.0, shape_h(o, fmax(L, W), 16), 0);
}

static int shape_sphere(gr_shape_b *b, const gr_shape_opts *o)
{
    double R = shape_def(o->radius, 0.5), *px, *pr;
    int32_t nt, nl, k, tag;
    gr_shape_frame f;
    int rc;
    GR_TRY(shape_pos(b->ctx, "radius", R));
    nt = gr_shape_count(2.0 * SHAPE_PI * R, shape_h(o, 2.0 * SHAPE_PI * R, 24), 6);
    nl = nt / 2 > 2 ? nt / 2 : 2;
    GR_TRY(gr_shape_zone(b, "sphere", &tag));
    px = (double *)gr_alloc(b->ctx, (size_t)nl + 1, 2 * sizeof *px);
    if (!px)
        return GR_ENOMEM;
    pr = px + nl + 1;
    for (k = 0; k <= nl; k++) {
        double phi = SHAPE_PI * ((double)k / (double)nl);
        px[k] = -R * cos(phi);
        pr[k] = R * sin(phi);
    }
    px[0] = -R;
    px[nl] = R;
    pr[0] = pr[nl] = 0.0;
    if (2 * (nl / 2) == nl)
        px[nl / 2] = 0.0;
    gr_shape_frame_identity(&f);
    gr_shape_begin(b);
    rc = gr_shape_revolve(b, &f, px, pr, nl + 1, 0, nt, 0, tag);
    gr_free(b->ctx, px);
    GR_TRY(rc);
    return gr_shape_end(b, 0);
}

/* Flow-through nacelle: the wall section is a symmetric NACA 00tt profile
 * of chord `length` (blunt lip at x = 0, sharp exit), centred on radius
 * `radius`, revolved about the frame's x axis.  Closed, genus 1. */
int gr_shape_nacelle_make(gr_shape_b *b, const gr_shape_frame *f, double length, double radius,
                          double thick, double h, int32_t n, int32_t tag)
{
    int32_t nc = gr_shape_count(length, h, 4), nt, i, np;
    double *px, *pr;
    int rc;
    if (thick * length * 0.6 >= 0.95 * radius)
        return gr_error(b->ctx, GR_EINVAL,
                        "shape: nacelle wall (thickness %g of length %g) does not fit in "
                        "radius %g",
                        thick, length, radius);
    nt = n > 0 ? n : gr_shape_count(2.0 * SHAPE_PI * radius, h, 8);
    if (nt < 6)
        nt = 6;
    np = 2 * nc;
    px = (double *)gr_alloc(b->ctx, (size_t)np, 2 * sizeof *px);
    if (!px)
        return GR_ENOMEM;
    pr = px + np;
    for (i = 0; i <= nc; i++) {
        double xs = 0.5 * (1.0 - cos(SHAPE_PI * ((double)i / (double)nc)));
        double yt = (i == 0 || i == nc) ? 0.0 : length * gr_shape_naca_thick(thick, xs);
        if (i == nc)
            xs = 1.0;
        px[i] = length * xs;
        pr[i] = radius + yt;
        if (i > 0 && i < nc) {
            px[np - i] = length * xs;
            pr[np - i] = radius - yt;
        }
    }
    gr_shape_begin(b);
    rc = gr_shape_revolve(b, f, px, pr, np, 1, nt, 0, tag);
    gr_free(b->ctx, px);
    GR_TRY(rc);
    return gr_shape_end(b, 0);
}

static int shape_nacelle(gr_shape_b *b, const gr_shape_opts *o)
{
    double L = shape_def(o->length, 2.0), R = shape_def(o->radius, 0.5),
           T = shape_def(o->thickness, 0.12);
    int32_t tag;
    gr_shape_frame f;
    GR_TRY(shape_pos(b->ctx, "length", L));
    GR_TRY(shape_pos(b->ctx, "radius", R));
    GR_TRY(shape_pos(b->ctx, "thickness", T));
    if (T > 0.5)
        return gr_error(b->ctx, GR_EINVAL, "shape: nacelle thickness %g is above 0.5", T);
    GR_TRY(gr_shape_zone(b, "nacelle", &tag));
    gr_shape_frame_identity(&f);
    return gr_shape_nacelle_make(b, &f, L, R, T, shape_h(o, 2.0 * SHAPE_PI * R, 24),
                                 o->size > 0.0 ? 0 : (o->n > 0 ? o->n : 24), tag);
}

/* Thin tapered plate (fin) in the frame's x-z plane, thickness along y:
 * chord c0 at z = 0, linearly tapered to taper c0 at z = height, leading
 * edge swept, extended below z = 0 to z = -depth along the same lines. */
static int shape_fin(gr_shape_b *b, const gr_shape_frame *f, double c0, double height,
                     double taper, double sweep, double thick, double depth, double h,
                     int32_t nchord, int32_t tag)
{
    double zc[2], c[24];
    int32_t tags[6];
    int k;
    zc[0] = -depth;
    zc[1] = height;
    for (k = 0; k < 8; k++) {
        double z = zc[k >= 4], chord = c0 * (1.0 + (taper - 1.0) * z / height);
        double xle = z * tan(sweep), loc[3];
        int u = (k == 1 || k == 2 || k == 5 || k == 6), v = (k == 2 || k == 3 || k == 6 || k == 7);
        loc[0] = u ? xle + chord : xle;
        loc[1] = v ? 0.5 * thick : -0.5 * thick;
        loc[2] = z;
        gr_shape_frame_map(f, loc, c + 3 * k);
    }
    for (k = 0; k < 6; k++)
        tags[k] = tag;
    gr_shape_begin(b);
    GR_TRY(gr_shape_hexa(b, c, nchord, gr_shape_count(thick, h, 1),
                         gr_shape_count(height + depth, h, 2), tags));
    return gr_shape_end(b, 0);
}

static int shape_fin_check(gr_ctx *ctx, double c0, double height, double taper, double sweep,
                           double thick, double depth)
{
    GR_TRY(shape_pos(ctx, "chord", c0));
    GR_TRY(shape_pos(ctx, "height", height));
    GR_TRY(shape_pos(ctx, "taper", taper));
    GR_TRY(shape_pos(ctx, "thickness", thick));
    if (!(depth >= 0.0 && isfinite(depth)))
        return gr_error(ctx, GR_EINVAL, "shape: depth must be >= 0, got %g", depth);
    if (!(fabs(sweep) < 80.0))
        return gr_error(ctx, GR_EINVAL, "shape: sweep %g must be within (-80, 80) degrees",
                        sweep);
    if (!(1.0 - (taper - 1.0) * depth / height > 0.0))
        return gr_error(ctx, GR_EINVAL, "shape: taper %g with depth %g gives no chord at the "
                        "bottom", taper, depth);
    if (thick >= 0.5 * c0 * fmin(1.0, taper))
        return gr_error(ctx, GR_EINVAL, "shape: thickness %g is not thin against chord %g",
                        thick, c0 * fmin(1.0, taper));
    return GR_OK;
}

/* The plate under a device whose footprint is [x0, x1] x [y0, y1]. */
static int shape_under_plate(gr_shape_b *b, double x0, double x1, double y0, double y1,
                             double depth, double h)
{
    double L = 3.0 * fmax(x1 - x0, y1 - y0);
    return shape_plate_comp(b, L, L, fmax(2.0 * depth, 0.02 * L), 0.5 * (x0 + x1),
                            0.5 * (y0 + y1), fmax(2.0 * h, L / 12.0), 1);
}

static int shape_chine(gr_shape_b *b, const gr_shape_opts *o)
{
    double c0 = shape_def(o->chord, 1.0), H = shape_def(o->height, 0.3),
           tp = shape_def(o->taper, 0.4), sw = shape_def(o->sweep, 60.0),
           T = shape_def(o->thickness, 0.01), D = o->depth < 0.0 ? 0.0 : shape_def(o->depth, 0.05), h;
    int32_t tag;
    gr_shape_frame f;
    GR_TRY(shape_fin_check(b->ctx, c0, H, tp, sw, T, D));
    h = shape_h(o, c0, 16);
    GR_TRY(gr_shape_zone(b, "chine", &tag));
    gr_shape_frame_identity(&f);
    GR_TRY(shape_fin(b, &f, c0, H, tp, sw * SHAPE_PI / 180.0, T, D, h,
                     gr_shape_count(c0, h, 2), tag));
    if (o->plate == 1)
        GR_TRY(shape_under_plate(b, -D * tan(sw * SHAPE_PI / 180.0),
                                 H * tan(sw * SHAPE_PI / 180.0) + c0, -0.5 * c0, 0.5 * c0, D, h));
    return GR_OK;
}

static int shape_vg(gr_shape_b *b, const gr_shape_opts *o)
{
    double c0 = shape_def(o->chord, 1.0), H = shape_def(o->height, 0.4),
           tp = shape_def(o->taper, 1.0), sw = o->sweep, T = shape_def(o->thickness, 0.02),
           D = o->depth < 0.0 ? 0.0 : shape_def(o->depth, 0.05), ang = shape_def(o->angle, 16.0), h, a, cs, sn;
    int32_t tag;
    gr_shape_frame f;
    GR_TRY(shape_fin_check(b->ctx, c0, H, tp, sw, T, D));
    if (!(fabs(ang) < 90.0))
        return gr_error(b->ctx, GR_EINVAL, "shape: vg angle %g must be within (-90, 90)", ang);
    h = shape_h(o, c0, 16);
    GR_TRY(gr_shape_zone(b, "vg", &tag));
    a = ang * SHAPE_PI / 180.0;
    cs = cos(a);
    sn = sin(a);
    gr_shape_frame_identity(&f);
    f.ex[0] = cs;
    f.ex[1] = sn;
    f.ey[0] = -sn;
    f.ey[1] = cs;
    GR_TRY(shape_fin(b, &f, c0, H, tp, sw * SHAPE_PI / 180.0, T, D, h, gr_shape_count(c0, h, 2),
                     tag));
    if (o->plate == 1)
        GR_TRY(shape_under_plate(b, -c0, 2.0 * c0, -c0, c0, D, h));
    return GR_OK;
}

/* Cylinder of radius r between x0 and x1 with flat caps, as a profile. */
static int shape_cylinder(gr_shape_b *b, const gr_shape_frame *f, double x0, double x1, double r,
                          double h, int32_t tag)
{
    int32_t nr = gr_shape_count(r, h, 1), nx = gr_shape_count(x1 - x0, h, 1), nt, k, np;
    double *px, *pr;
    int rc;
    nt = gr_shape_count(2.0 * SHAPE_PI * r, h, 8);
    np = 2 * nr + nx + 1;
    px = (double *)gr_alloc(b->ctx, (size_t)np, 2 * sizeof *px);
    if (!px)
        return GR_ENOMEM;
    pr = px + np;
    for (k = 0; k <= nr; k++) { /* bottom cap, centre outwards */
        px[k] = x0;
        pr[k] = r * ((double)k / (double)nr);
    }
    for (k = 1; k <= nx; k++) {
        px[nr + k] = shape_lerp(x0, x1, (double)k / (double)nx);
        pr[nr + k] = r;
    }
    for (k = 1; k <= nr; k++) { /* top cap, rim inwards */
        px[nr + nx + k] = x1;
        pr[nr + nx + k] = r * ((double)(nr - k) / (double)nr);
    }
    gr_shape_begin(b);
    rc = gr_shape_revolve(b, f, px, pr, np, 0, nt, 0, tag);
    gr_free(b->ctx, px);
    GR_TRY(rc);
    return gr_shape_end(b, 0);
}

static int shape_pitot(gr_shape_b *b, const gr_shape_opts *o)
{
    double L = shape_def(o->length, 1.0), R = shape_def(o->radius, 0.05),
           H = shape_def(o->height, 0.3), D = o->depth < 0.0 ? 0.0 : shape_def(o->depth, 0.05), rs = 0.6 * R, h,
           xs, *px, *pr, nose = 2.0 * R;
    int32_t tube, stem, nn, nx, nr, nt, np, k;
    gr_shape_frame f;
    int rc;
    GR_TRY(shape_pos(b->ctx, "length", L));
    GR_TRY(shape_pos(b->ctx, "radius", R));
    GR_TRY(shape_pos(b->ctx, "height", H));
    if (!(D >= 0.0 && isfinite(D)))
        return gr_error(b->ctx, GR_EINVAL, "shape: depth must be >= 0, got %g", D);
    if (L < 4.0 * R)
        return gr_error(b->ctx, GR_EINVAL, "shape: pitot length %g is below 4 radii (%g)", L,
                        4.0 * R);
    if (H <= R)
        return gr_error(b->ctx, GR_EINVAL, "shape: pitot height %g must exceed the radius %g",
                        H, R);
    h = shape_h(o, 2.0 * SHAPE_PI * R, 16);
    GR_TRY(gr_shape_zone(b, "pitot", &tube));
    GR_TRY(gr_shape_zone(b, "stem", &stem));
    /* tube: elliptic nose of length 2R, cylinder, flat back */
    nn = gr_shape_count(0.5 * SHAPE_PI * 1.5 * R, h, 3);
    nx = gr_shape_count(L - nose, h, 1);
    nr = gr_shape_count(R, h, 1);
    nt = gr_shape_count(2.0 * SHAPE_PI * R, h, 8);
    np = nn + nx + nr + 1;
    px = (double *)gr_alloc(b->ctx, (size_t)np, 2 * sizeof *px);
    if (!px)
        return GR_ENOMEM;
    pr = px + np;
    for (k = 0; k <= nn; k++) {
        double phi = 0.5 * SHAPE_PI * ((double)k / (double)nn);
        px[k] = k == nn ? nose : nose * (1.0 - cos(phi));
        pr[k] = k == nn ? R : R * sin(phi);
    }
    for (k = 1; k <= nx; k++) {
        px[nn + k] = shape_lerp(nose, L, (double)k / (double)nx);
        pr[nn + k] = R;
    }
    for (k = 1; k <= nr; k++) {
        px[nn + nx + k] = L;
        pr[nn + nx + k] = R * ((double)(nr - k) / (double)nr);
    }
    gr_shape_frame_identity(&f);
    f.o[2] = H;
    gr_shape_begin(b);
    rc = gr_shape_revolve(b, &f, px, pr, np, 0, nt, 0, tube);
    gr_free(b->ctx, px);
    GR_TRY(rc);
    GR_TRY(gr_shape_end(b, 0));
    /* stem: vertical, from below the wall into the tube axis */
    xs = L - 2.0 * R;
    memset(&f, 0, sizeof f);
    f.o[0] = xs;
    f.ex[2] = 1.0;
    f.ey[0] = 1.0;
    f.ez[1] = 1.0;
    GR_TRY(shape_cylinder(b, &f, -D, H, rs, h, stem));
    if (o->plate == 1)
        GR_TRY(shape_under_plate(b, 0.0, L, -0.5 * L, 0.5 * L, D, h));
    return GR_OK;
}

/* ------------------------------------------------------------- dispatch */

typedef int (*shape_kind_fn)(gr_shape_b *b, const gr_shape_opts *o);

static const struct {
    const char *name;
    shape_kind_fn make;
    int half_ok;   /* 1: may be a half model */
    int half_def;  /* half by default */
} shape_kinds[] = {
    {"box", shape_box, 0, 0},         {"plate", shape_plate, 0, 0},
    {"sphere", shape_sphere, 0, 0},   {"naca", gr_shape_naca, 1, 0},
    {"nacelle", shape_nacelle, 0, 0}, {"pylon", gr_shape_pylon, 0, 0},
    {"wbn", gr_shape_wbn, 1, 1},      {"chine", shape_chine, 0, 0},
    {"vg", shape_vg, 0, 0},           {"pitot", shape_pitot, 0, 0},
};

#define SHAPE_NKIND ((int)(sizeof shape_kinds / sizeof shape_kinds[0]))

const char *gr_shape_kind(int i)
{
    return i >= 0 && i < SHAPE_NKIND ? shape_kinds[i].name : NULL;
}

static void shape_b_free(gr_shape_b *b)
{
    gr_vec_free(b->ctx, &b->xyz);
    gr_vec_free(b->ctx, &b->tri);
    gr_vec_free(b->ctx, &b->zone);
}

int gr_shape_make(gr_ctx *ctx, const char *kind, const gr_shape_opts *opts, gr_mesh *out)
{
    gr_shape_opts o;
    gr_shape_b b;
    int i, k, rc;
    double scale;
    size_t j;
    gr_mesh m;

    if (!kind || !out)
        return gr_error(ctx, GR_EINVAL, "shape: kind or output is NULL");
    for (i = 0; i < SHAPE_NKIND; i++)
        if (strcmp(kind, shape_kinds[i].name) == 0)
            break;
    if (i == SHAPE_NKIND)
        return gr_error(ctx, GR_EINVAL,
                        "shape: unknown kind '%s' (box, plate, sphere, naca, nacelle, pylon, "
                        "wbn, chine, vg, pitot)",
                        kind);
    if (opts)
        o = *opts;
    else
        memset(&o, 0, sizeof o);
    if (o.n < 0)
        return gr_error(ctx, GR_EINVAL, "shape: resolution n = %d must be positive", (int)o.n);
    if (!(o.size >= 0.0 && isfinite(o.size)))
        return gr_error(ctx, GR_EINVAL, "shape: size %g must be positive", o.size);
    if (o.half < 0 || o.half > 2 || o.plate < 0 || o.plate > 1)
        return gr_error(ctx, GR_EINVAL, "shape: half must be 0, 1 or 2 and plate 0 or 1");
    if (o.half == 1 && !shape_kinds[i].half_ok)
        return gr_error(ctx, GR_EINVAL, "shape: '%s' has no half model (naca and wbn have)",
                        kind);
    if (o.half == 0)
        o.half = shape_kinds[i].half_def ? 1 : 2;
    if (o.plate && strcmp(kind, "vg") != 0 && strcmp(kind, "chine") != 0 &&
        strcmp(kind, "pitot") != 0)
        return gr_error(ctx, GR_EINVAL, "shape: only vg, chine and pitot take a plate");
    scale = shape_def(o.scale, 1.0);
    if (!(isfinite(scale) && scale > 0.0))
        return gr_error(ctx, GR_EINVAL, "shape: scale %g must be positive", scale);
    for (k = 0; k < 3; k++)
        if (!isfinite(o.at[k]))
            return gr_error(ctx, GR_EINVAL, "shape: position must be finite");
    if (o.half == 1 && o.at[1] != 0.0)
        return gr_error(ctx, GR_EINVAL,
                        "shape: a half model keeps its symmetry plane in y = 0: the y "
                        "position must be 0, got %g",
                        o.at[1]);
    {
        const double v[] = {o.length, o.width, o.height, o.radius, o.thickness, o.depth,
                            o.chord, o.span, o.taper, o.sweep, o.dihedral, o.angle};
        for (j = 0; j < sizeof v / sizeof v[0]; j++)
            if (!isfinite(v[j]))
                return gr_error(ctx, GR_EINVAL, "shape: parameters must be finite numbers");
    }

    memset(&b, 0, sizeof b);
    b.ctx = ctx;
    gr_vec_init(&b.xyz, sizeof(double));
    gr_vec_init(&b.tri, sizeof(int32_t));
    gr_vec_init(&b.zone, sizeof(int32_t));
    rc = shape_kinds[i].make(&b, &o);
    if (rc != GR_OK) {
        shape_b_free(&b);
        return rc;
    }
    {
        double *x = (double *)b.xyz.data;
        for (j = 0; j < b.xyz.n; j++)
            x[j] = scale * x[j] + o.at[j % 3];
    }
    gr_mesh_init(&m);
    m.nnode = (int32_t)(b.xyz.n / 3);
    m.ntri = (int32_t)b.zone.n;
    m.xyz = (double *)gr_vec_take(ctx, &b.xyz);
    m.tri = (int32_t *)gr_vec_take(ctx, &b.tri);
    m.tri_zone = (int32_t *)gr_vec_take(ctx, &b.zone);
    m.zone = (gr_zone *)gr_calloc(ctx, (size_t)b.nzone, sizeof *m.zone);
    if (!m.zone) {
        gr_mesh_free(ctx, &m);
        return GR_ENOMEM;
    }
    m.nzone = b.nzone;
    for (k = 0; k < b.nzone; k++) {
        m.zone[k].tag = k + 1;
        m.zone[k].type = GR_BC_WALL;
        memcpy(m.zone[k].name, b.names[k], GR_NAME_MAX);
    }
    *out = m;
    return GR_OK;
}
