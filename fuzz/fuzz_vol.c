/* fuzz_vol.c - libFuzzer target for the volume mesher: gr_tet_fill alone
 * and the whole pipeline gr_mesh_make.
 *
 * The input decodes into a small closed triangle surface and options.  The
 * surface is one of graft's shapes made coarse through the public API
 * (gr_shape_make: box, sphere, naca, plate, pylon, nacelle, a sphere in a
 * box turned inside out, two boxes that cross) or a small integer-grid
 * surface with facets from the bytes (as fuzz_surf's), then node
 * perturbations from the bytes, a few facets flipped, dropped or given a
 * bad node, and now and then a NaN or infinite coordinate.  The mesher
 * must return GR_OK or a negative code with a non-empty message.  On GR_OK:
 *   gr_tet_fill: the input nodes come first, bit for bit; no NaN; node
 *     ids in range; every input triangle is a face of
 *     exactly one tetrahedron; gr_mesh_check of the tets plus the input
 *     triangles (wall zone) finds the mesh valid (orphan and duplicate
 *     nodes allowed only as many as the input had).
 *   gr_mesh_make: no NaN, some volume elements, gr_mesh_check valid.
 * A violation aborts.  Inputs that were refused where the surface was
 * broken on purpose must be refused (a NaN, an infinity, an index out of
 * range).
 *
 * Layout (missing bytes read as 0):
 *   0      bit 0: 0 gr_tet_fill, 1 gr_mesh_make; (b >> 1) % 8 the surface:
 *          0 box, 1 sphere, 2 naca, 3 plate, 4 pylon, 5 nacelle,
 *          6 sphere in a box (fill: the gap; pipeline: two crossing boxes),
 *          7 integer grid
 *   1      resolution: shape n from 1 + b % 4 (box), 4 + b % 9 (sphere),
 *          3 + b % 6 (naca, pylon; at 7 and 8 the fill gave up after 40
 *          repairs until the repair's late rounds star-filled the whole
 *          cavity), 2 + b % 5 (plate), 6 + b % 7 (nacelle);
 *          grid: node count 4 + b % 29, side 2 + b >> 5
 *   2      perturbation: 0 none, else (b % 48) halvings of the shape's
 *          edge length (2^0 .. 2^-47 of it)
 *   3      bits 0-2: facet edits (0..7, two bytes each after the options);
 *          bits 3-4: 1 node 0 gets a NaN, 2 an infinity, 3 facet 0 an id
 *          out of range; bits 5-7: scale 2^(3 ((b >> 5) + 4) % 24 - 12)
 *          (1 for 0; 2^-12 .. 2^9)
 *   4..11  options
 *          fill: 4 gradation (0 default, else 1 + (b % 64) / 16),
 *                5 max_size (0 none, else h (4 + b % 32) / 8),
 *                6 improve (b % 5) - 1, 7 size function: 0 none, else a
 *                linear size h (4 + b % 16) / 8 growing by (b >> 4) / 4 per
 *                unit distance from node 0, 11 plate thickness 0.1 2^-(b % 8)
 *          pipeline: 4 first_height h 2^-(1 + b % 12), 5 layers 1 + b % 4,
 *                growth 1 + (b >> 2) / 32, 6 convex_angle 0.7 b,
 *                7 surface_size diag (0.15 + (b % 64) / 150),
 *                8 farfield 1.2 + (b % 32) / 16, bit 5 symmetry (y = the
 *                surface's lowest y, naca as a half model), bits 6-7:
 *                surface method; 9 gradation 0 or 1.1 + (b % 32) / 16,
 *                10 feature angle 0 or 0.7 b, 11 merge_tol 0 or h 2^-(b % 30)
 *   12..   facet edits: facet (b0 + 256 b1) % ntri, op by b1 >> 6:
 *          0 flip, 1 drop, 2 its first node becomes the next facet's,
 *          3 flip the next facet instead
 *   then   grid facets (4 bytes: three nodes mod count, unused) and node
 *          moves: 3 signed bytes per node, (b - 128) / 128 of the
 *          perturbation, while bytes last.
 * Everything is small (a few hundred facets, a few thousand tetrahedra)
 * so that one run stays well under a second. */
#include <math.h>
#include <stdint.h>
#ifdef FZV_VERBOSE
#include <stdio.h>
#endif
#include <stdlib.h>
#include <string.h>
#include "graft.h"
#include "../tests/vol/fill_util.h"

#define FZV_MAXT 2048
#define FZV_GRIDN 32

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct fzv_in {
    const uint8_t *data;
    size_t size;
} fzv_in;

static int fzv_byte(const fzv_in *in, size_t i)
{
    return i < in->size ? in->data[i] : 0;
}

/* Append src (with its zones) to dst; flip reverses src's facets. */
static int fzv_append(gr_ctx *ctx, gr_mesh *dst, const gr_mesh *src, int flip)
{
    gr_mesh m;
    int32_t i, nn = dst->nnode, nt = dst->ntri;
    gr_mesh_init(&m);
    m.nnode = nn + src->nnode;
    m.ntri = nt + src->ntri;
    m.nzone = 1;
    m.xyz = (double *)gr_alloc(ctx, 3 * (size_t)m.nnode, sizeof(double));
    m.tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)m.ntri, sizeof(int32_t));
    m.tri_zone = (int32_t *)gr_alloc(ctx, (size_t)m.ntri, sizeof(int32_t));
    m.zone = (gr_zone *)gr_alloc(ctx, 1, sizeof(gr_zone));
    if (!m.xyz || !m.tri || !m.tri_zone || !m.zone) {
        gr_mesh_free(ctx, &m);
        return -1;
    }
    if (nn)
        memcpy(m.xyz, dst->xyz, 3 * (size_t)nn * sizeof(double));
    memcpy(m.xyz + 3 * (size_t)nn, src->xyz, 3 * (size_t)src->nnode * sizeof(double));
    if (nt)
        memcpy(m.tri, dst->tri, 3 * (size_t)nt * sizeof(int32_t));
    for (i = 0; i < src->ntri; i++) {
        int32_t *T = m.tri + 3 * (size_t)(nt + i);
        T[0] = src->tri[3 * i] + nn;
        T[1] = src->tri[3 * i + (flip ? 2 : 1)] + nn;
        T[2] = src->tri[3 * i + (flip ? 1 : 2)] + nn;
    }
    for (i = 0; i < m.ntri; i++)
        m.tri_zone[i] = 1;
    memset(m.zone, 0, sizeof *m.zone);
    m.zone[0].tag = 1;
    m.zone[0].type = GR_BC_WALL;
    strcpy(m.zone[0].name, "wall");
    gr_mesh_free(ctx, dst);
    *dst = m;
    return 0;
}

static int fzv_shape(gr_ctx *ctx, const char *kind, int32_t n, double scale, double at,
                     int half, double thickness, gr_mesh *out)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    o.n = n;
    o.scale = scale;
    o.at[0] = o.at[2] = at;
    o.half = half;
    if (strcmp(kind, "naca") == 0)
        o.span = 1.5;
    if (strcmp(kind, "plate") == 0)
        o.thickness = thickness;
    gr_mesh_init(out);
    return gr_shape_make(ctx, kind, &o, out);
}

/* The surface of byte 0 into s (one wall zone); h: its edge length
 * scale.  -1 when it could not be made (not a finding). */
static int fzv_surface(gr_ctx *ctx, const fzv_in *in, int pipeline, double scale, gr_mesh *s,
                       double *h, size_t *at)
{
    static const char *kinds[6] = {"box", "sphere", "naca", "plate", "pylon", "nacelle"};
    static const int32_t nmin[6] = {1, 4, 3, 2, 3, 6}, nrange[6] = {4, 9, 6, 5, 6, 7};
    int kind = (fzv_byte(in, 0) >> 1) % 8, b = fzv_byte(in, 1);
    gr_mesh a, c;
    int rc = 0;
    gr_mesh_init(s);
    if (kind < 6) {
        int32_t n = nmin[kind] + b % nrange[kind];
        int half = kind == 2 && pipeline && (fzv_byte(in, 8) & 32) ? 1 : 0;
        /* the pipeline on the default 0.02 makes 100 k tetrahedra */
        int t = pipeline ? 0 : fzv_byte(in, 11);
        if (fzv_shape(ctx, kinds[kind], n, scale, 0, half, 0.1 * ldexp(1.0, -(t % 8)), &a) !=
            GR_OK)
            return -1;
        rc = fzv_append(ctx, s, &a, !pipeline);
        gr_mesh_free(ctx, &a);
        *h = scale / n;
    } else if (kind == 6) {
        int32_t n = 1 + b % 3;
        if (fzv_shape(ctx, "box", n, pipeline ? scale : 4 * scale, 0, 0, 0, &a) != GR_OK)
            return -1;
        if (fzv_shape(ctx, pipeline ? "box" : "sphere", pipeline ? n : 4 + b % 5, scale,
                      pipeline ? 0.1 + (b >> 2) / 200.0 : 0, 0, 0, &c) != GR_OK) {
            gr_mesh_free(ctx, &a);
            return -1;
        }
        rc = fzv_append(ctx, s, &a, !pipeline);
        if (rc == 0)
            rc = fzv_append(ctx, s, &c, 0);
        gr_mesh_free(ctx, &a);
        gr_mesh_free(ctx, &c);
        *h = scale / n;
    } else {
        gr_mesh g;
        double xyz[3 * FZV_GRIDN];
        int32_t tri[3 * 128], nn = 4 + b % 29, nt = 0, i;
        int side = 2 + (b >> 5);
        for (i = 0; i < 3 * nn; i++, (*at)++)
            xyz[i] = (double)(fzv_byte(in, *at) % side - side / 2) * scale;
        while (nt < 128 && *at + 4 <= in->size) {
            int k;
            for (k = 0; k < 3; k++)
                tri[3 * nt + k] = in->data[*at + (size_t)k] % nn;
            nt++;
            *at += 4;
        }
        if (nt == 0)
            return -1;
        gr_mesh_init(&g);
        g.nnode = nn;
        g.xyz = xyz;
        g.ntri = nt;
        g.tri = tri;
        rc = fzv_append(ctx, s, &g, 0);
        *h = scale;
    }
    return rc;
}

/* Facet edits of byte 3 (pairs of bytes from *at). */
static void fzv_edit(const fzv_in *in, gr_mesh *s, size_t *at)
{
    int ne = fzv_byte(in, 3) & 7, e;
    for (e = 0; e < ne && s->ntri > 1; e++, *at += 2) {
        int b1 = fzv_byte(in, *at + 1);
        int32_t t = (int32_t)((fzv_byte(in, *at) + 256 * b1) % s->ntri), x;
        int32_t *T = s->tri + 3 * t, *U = s->tri + 3 * ((t + 1) % s->ntri);
        switch (b1 >> 6) {
        case 0:
            x = T[1], T[1] = T[2], T[2] = x;
            break;
        case 1:
            memmove(T, T + 3, 3 * sizeof(int32_t) * (size_t)(s->ntri - t - 1));
            s->ntri--;
            break;
        case 2:
            T[0] = U[0];
            break;
        default:
            x = U[1], U[1] = U[2], U[2] = x;
        }
    }
}

/* Is every coordinate finite? */
static int fzv_finite(const double *xyz, int32_t n)
{
    int32_t i;
    for (i = 0; i < 3 * n; i++)
        if (!isfinite(xyz[i]))
            return 0;
    return 1;
}

/* Every input triangle a face of exactly one tetrahedron? */
static void fzv_faces(const gr_mesh *s, const gr_mesh *m)
{
    long bad = tf_boundary_misses(s, m);
    if (bad > 0)
        abort(); /* a boundary triangle of no tetrahedron, or of two */
}

/* Input nodes no input triangle uses (they may stay orphans). */
static int32_t fzv_unused(const gr_mesh *s)
{
    unsigned char *used = (unsigned char *)calloc((size_t)s->nnode, 1);
    int32_t i, n = 0;
    if (!used)
        return s->nnode;
    for (i = 0; i < 3 * s->ntri; i++)
        used[s->tri[i]] = 1;
    for (i = 0; i < s->nnode; i++)
        n += !used[i];
    free(used);
    return n;
}

static int fzv_cmp_xyz(const void *x, const void *y)
{
    const double *a = (const double *)x, *b = (const double *)y;
    int k;
    for (k = 0; k < 3; k++)
        if (a[k] != b[k])
            return (a[k] > b[k]) - (a[k] < b[k]);
    return 0;
}

/* Input nodes whose coordinates equal an earlier one's (they may stay). */
static int32_t fzv_dups(const gr_mesh *s)
{
    double *c = (double *)malloc(3 * sizeof(double) * (size_t)s->nnode);
    int32_t i, n = 0;
    if (!c)
        return s->nnode;
    memcpy(c, s->xyz, 3 * sizeof(double) * (size_t)s->nnode);
    qsort(c, (size_t)s->nnode, 3 * sizeof(double), fzv_cmp_xyz);
    for (i = 1; i < s->nnode; i++)
        n += fzv_cmp_xyz(c + 3 * (i - 1), c + 3 * i) == 0;
    free(c);
    return n;
}

/* Valid but for orphan and duplicate nodes the input had. */
static void fzv_check_mesh(gr_ctx *ctx, const gr_mesh *m, int32_t orphans_ok, int32_t dups_ok)
{
    gr_check_report cr;
    gr_check_opts co;
    int i;
    memset(&co, 0, sizeof co);
    co.no_quality = 1;
    co.nthread = 1;
    if (gr_mesh_check(ctx, m, &co, &cr) != GR_OK)
        abort();
    if (cr.valid)
        return;
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        if (cr.fatal[i] && cr.issue[i] > 0 &&
            !(i == GR_ISSUE_ORPHAN_NODE && cr.issue[i] <= orphans_ok) &&
            !(i == GR_ISSUE_DUP_NODE && cr.issue[i] <= dups_ok))
            abort();
}

static void fzv_check_fill(gr_ctx *ctx, const gr_mesh *s, const gr_mesh *m)
{
    gr_mesh full;
    int32_t t;
    int k;
    if (m->nnode < s->nnode || m->ntet <= 0 || !m->xyz || !m->tet)
        abort();
    if (memcmp(m->xyz, s->xyz, 3 * sizeof(double) * (size_t)s->nnode) != 0)
        abort();
    if (!fzv_finite(m->xyz, m->nnode))
        abort();
    for (t = 0; t < m->ntet; t++) {
        for (k = 0; k < 4; k++)
            if (m->tet[4 * t + k] < 0 || m->tet[4 * t + k] >= m->nnode)
                abort();
    }
    fzv_faces(s, m);
    full = *m;
    full.ntri = s->ntri;
    full.tri = s->tri;
    full.tri_zone = s->tri_zone;
    full.nzone = s->nzone;
    full.zone = s->zone;
    fzv_check_mesh(ctx, &full, fzv_unused(s), fzv_dups(s));
}

static void fzv_check_pipeline(gr_ctx *ctx, const gr_mesh *m)
{
    if (m->nnode <= 0 || !m->xyz || m->ntet + m->npri + m->npyr + m->nhex <= 0)
        abort();
    if (!fzv_finite(m->xyz, m->nnode))
        abort();
    fzv_check_mesh(ctx, m, 0, 0);
}

static void fzv_fill_opts(const fzv_in *in, const gr_mesh *s, double h, gr_tet_opts *o,
                          tf_lin *sz)
{
    int b;
    memset(o, 0, sizeof *o);
    if ((b = fzv_byte(in, 4)) != 0)
        o->gradation = 1 + (b % 64) / 16.0;
    if ((b = fzv_byte(in, 5)) != 0)
        o->max_size = h * (4 + b % 32) / 8.0;
    o->improve = fzv_byte(in, 6) % 5 - 1;
    if ((b = fzv_byte(in, 7)) != 0) {
        memcpy(sz->c, s->xyz, sizeof sz->c);
        sz->h = h * (4 + b % 16) / 8.0;
        sz->slope = (b >> 4) / 4.0;
        o->size = tf_lin_fn;
        o->size_user = sz;
    }
}

static void fzv_vol_params(const fzv_in *in, const gr_mesh *s, double h, gr_vol_params *p)
{
    double lo[3], hi[3], diag = 0;
    int32_t i;
    int k, b;
    for (k = 0; k < 3; k++)
        lo[k] = hi[k] = s->xyz[k];
    for (i = 0; i < s->nnode; i++)
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], s->xyz[3 * i + k]);
            hi[k] = fmax(hi[k], s->xyz[3 * i + k]);
        }
    for (k = 0; k < 3; k++)
        diag += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    diag = sqrt(diag);
    gr_vol_params_default(p);
    p->first_height = h * ldexp(1.0, -(1 + fzv_byte(in, 4) % 12));
    b = fzv_byte(in, 5);
    p->layers = 1 + b % 4;
    p->growth_ratio = 1 + (b >> 2) / 32.0;
    p->convex_angle = 0.7 * fzv_byte(in, 6);
    p->surface_size = diag * (0.15 + (fzv_byte(in, 7) % 64) / 150.0);
    b = fzv_byte(in, 8);
    p->farfield = 1.2 + (b % 32) / 16.0;
    if (b & 32) {
        p->sym_axis = 1;
        p->sym_value = lo[1];
    }
    p->surface_method = (b >> 6) % 3;
    if ((b = fzv_byte(in, 9)) != 0)
        p->gradation = 1.1 + (b % 32) / 16.0;
    if ((b = fzv_byte(in, 10)) != 0)
        p->feature_angle = 0.7 * b;
    if ((b = fzv_byte(in, 11)) != 0)
        p->merge_tol = h * ldexp(1.0, -(b % 30));
}

/* Node moves from the bytes left, and the deliberate breakage. */
static int fzv_perturb(const fzv_in *in, gr_mesh *s, double h, size_t at)
{
    int b = fzv_byte(in, 2), bad = (fzv_byte(in, 3) >> 3) & 3;
    double amp = b ? h * ldexp(1.0, -(b % 48)) : 0;
    int32_t i;
    for (i = 0; amp > 0 && i < 3 * s->nnode && at < in->size; i++, at++)
        s->xyz[i] += amp * (in->data[at] - 128) / 128.0;
    if (bad == 1 || bad == 2)
        s->xyz[fzv_byte(in, 1) % 3] = bad == 1 ? (double)NAN : HUGE_VAL;
    else if (bad == 3)
        s->tri[fzv_byte(in, 2) % 3] = fzv_byte(in, 1) & 1 ? -1 : s->nnode;
    return bad;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fzv_in in;
    gr_ctx *ctx;
    gr_mesh s, m;
    tf_lin sz;
    double h = 1, scale;
    size_t at = 12;
    int pipeline, bad, rc;
    in.data = data;
    in.size = size;
    pipeline = fzv_byte(&in, 0) & 1;
    scale = ldexp(1.0, 3 * ((fzv_byte(&in, 3) >> 5) + 4) % 24 - 12);
    if (gr_ctx_create(&ctx) != GR_OK)
        return 0;
    if (fzv_surface(ctx, &in, pipeline, scale, &s, &h, &at) != 0 || s.ntri > FZV_MAXT) {
        gr_mesh_free(ctx, &s);
        gr_ctx_destroy(ctx);
        return 0;
    }
    fzv_edit(&in, &s, &at);
    bad = fzv_perturb(&in, &s, h, at);
    gr_mesh_init(&m);
    if (pipeline) {
        gr_vol_params p;
        fzv_vol_params(&in, &s, h, &p);
        rc = gr_mesh_make(ctx, &s, &p, &m, NULL);
    } else {
        gr_tet_opts o;
        fzv_fill_opts(&in, &s, h, &o, &sz);
        rc = gr_tet_fill(ctx, s.xyz, s.nnode, s.tri, s.ntri, &o, &m, NULL);
    }
#ifdef FZV_VERBOSE /* -DFZV_VERBOSE: what each input did */
    fprintf(stderr, "%s: %d nodes %d facets -> rc %d, %d nodes %d tets %d prisms: %s\n",
            pipeline ? "make" : "fill", (int)s.nnode, (int)s.ntri, rc, (int)m.nnode,
            (int)m.ntet, (int)m.npri, rc ? gr_ctx_message(ctx) : "");
#endif
    if (rc == GR_OK) {
        if (bad)
            abort(); /* a NaN, an infinity or a bad index accepted */
        if (pipeline)
            fzv_check_pipeline(ctx, &m);
        else
            fzv_check_fill(ctx, &s, &m);
    } else {
        const char *msg = gr_ctx_message(ctx);
        if (rc > 0 || !msg || !msg[0] || m.nnode || m.xyz || m.tet)
            abort();
    }
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &s);
    gr_ctx_destroy(ctx);
    return 0;
}
