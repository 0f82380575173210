/* fuzz_surf.c - libFuzzer target for the surface mesher gr_surf_mesh.
 *
 * The input decodes into a small triangle surface on an integer grid scaled
 * by a power of two (so coplanar facets, coincident nodes, slivers, folds
 * and pinches are common), 1-3 zones, mesher options and a ridge table.
 * The mesher must return GR_OK or an error with a message; on GR_OK the
 * output is checked: node ids in range, no repeated node in a facet, no
 * NaN, zones from the input, every node within 1e-9 diag of the background
 * (brute force over the background facets) and, when the input is closed
 * and consistently oriented (every directed edge once, its reverse once),
 * so is the output.  A violation aborts.
 *
 * Layout (missing bytes read as 0):
 *   0      node count - 1 (mod 64)
 *   1      grid side 2 + (b & 15); zone count 1 + (b >> 4) % 3
 *   2      scale exponent (b % 61) - 30 below 192, else 6 (b - 192) - 192
 *          (beyond 2^+-250 fourth powers of coordinates leave the double
 *          range, and gr_closest_point_tri, the oracle here, misjudges)
 *   3      size: 0 default, else diag / (2 + b % 63)   (>= diag/64)
 *   4      feature angle: 0 default, else 0.7 b degrees
 *   5      gradation: 0 default, else 1 + (b % 64) / 16
 *   6      curvature (b & 15) / 2 points per radian; iterations 1 + (b >> 4) % 4
 *   7      rules (b & 7) % 5; bit 3: project onto the background as "original";
 *          (b >> 4) % 4: 1 node 0 gets a NaN, 2 an infinite coordinate, 3 facet
 *          0 a node id out of range (the mesher must refuse all three)
 *   8..    5 bytes per rule: zone a % 4, zone b % 4, axis (0 x y z) % 4,
 *          order % 5, nodes: b % 33, or 64 (b - 223) from 224 on (long
 *          ridges: a facet polygon of thousands of nodes)
 *   then   3 bytes per node (coordinate b % side - side / 2),
 *          then 4 bytes per facet (three nodes mod count, zone) while bytes
 *          last, at most 128 facets.
 * The size field is bounded below by diag/64 (min_size) so that a run
 * stays small. */
#include <math.h>
#include <stdint.h>
#ifdef FZS_VERBOSE
#include <stdio.h>
#endif
#include <stdlib.h>
#include <string.h>
#include "graft.h"

#define FZS_MAXN 64
#define FZS_MAXT 128

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int fzs_byte(const uint8_t *data, size_t size, size_t i)
{
    return i < size ? data[i] : 0;
}

/* Directed edges (a, b) packed as a * 2^32 + b. */
static int fzs_cmp_u64(const void *x, const void *y)
{
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return (a > b) - (a < b);
}

/* Is the surface closed and consistently oriented: no facet with a
 * repeated node, and every directed edge exactly once with its reverse
 * exactly once?  -1 when out of memory. */
static int fzs_closed(const int32_t *tri, int32_t ntri)
{
    uint64_t *e;
    size_t n = 3 * (size_t)ntri, i;
    int32_t t;
    int ok = 1, k;
    if (ntri <= 0)
        return 0;
    e = (uint64_t *)malloc(n * sizeof *e);
    if (!e)
        return -1;
    for (t = 0; t < ntri; t++)
        for (k = 0; k < 3; k++) {
            uint32_t a = (uint32_t)tri[3 * t + k], b = (uint32_t)tri[3 * t + (k + 1) % 3];
            if (a == b)
                ok = 0;
            e[3 * (size_t)t + (size_t)k] = (uint64_t)a << 32 | b;
        }
    qsort(e, n, sizeof *e, fzs_cmp_u64);
    for (i = 0; i < n && ok; i++) {
        uint64_t r = (e[i] & 0xffffffffu) << 32 | e[i] >> 32;
        if (i + 1 < n && e[i + 1] == e[i])
            ok = 0;
        else if (!bsearch(&r, e, n, sizeof *e, fzs_cmp_u64))
            ok = 0;
    }
    free(e);
    return ok;
}

/* Distance from p to the nearest background facet. */
static double fzs_dist(const gr_mesh *bg, const double *p)
{
    double best = HUGE_VAL, tri[9], c[3];
    int32_t t;
    int k;
    for (t = 0; t < bg->ntri; t++) {
        double d;
        for (k = 0; k < 3; k++)
            memcpy(tri + 3 * k, bg->xyz + 3 * bg->tri[3 * t + k], 3 * sizeof(double));
        d = gr_closest_point_tri(p, tri, c);
        if (d < best)
            best = d;
    }
    return best;
}

static void fzs_check(const gr_mesh *bg, const gr_mesh *out, const gr_surf_report *rep,
                      int nzone, double diag, int closed)
{
    int32_t i;
    int k;
    if (out->ntri <= 0 || out->nnode <= 0 || !out->xyz || !out->tri || !out->tri_zone)
        abort();
    if (rep->ntri != out->ntri || rep->nnode != out->nnode)
        abort();
    for (i = 0; i < out->ntri; i++) {
        const int32_t *T = out->tri + 3 * i;
        for (k = 0; k < 3; k++)
            if (T[k] < 0 || T[k] >= out->nnode)
                abort();
        if (T[0] == T[1] || T[1] == T[2] || T[2] == T[0])
            abort();
        if (out->tri_zone[i] < 1 || out->tri_zone[i] > nzone)
            abort();
    }
    for (i = 0; i < 3 * out->nnode; i++)
        if (!isfinite(out->xyz[i]))
            abort();
    for (i = 0; i < out->nnode; i++)
        if (!(fzs_dist(bg, out->xyz + 3 * i) <= 1e-9 * diag))
            abort();
    if (closed && fzs_closed(out->tri, out->ntri) == 0)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const int32_t axes[4] = {0, 'x', 'y', 'z'};
    double xyz[3 * FZS_MAXN], lo[3], hi[3], diag, scale;
    int32_t tri[3 * FZS_MAXT], zone_of[FZS_MAXT], nnode, ntri, i;
    gr_ridge_rule rule[4];
    gr_zone zone[3];
    gr_surf_opts o;
    gr_surf_report rep;
    gr_mesh bg, out;
    gr_ctx *ctx;
    int side, nzone, nrule, closed, bad, k, rc;
    size_t at;

    nnode = 1 + fzs_byte(data, size, 0) % FZS_MAXN;
    side = 2 + (fzs_byte(data, size, 1) & 15);
    nzone = 1 + (fzs_byte(data, size, 1) >> 4) % 3;
    k = fzs_byte(data, size, 2);
    scale = ldexp(1.0, k < 192 ? k % 61 - 30 : 6 * (k - 192) - 192);
    nrule = (fzs_byte(data, size, 7) & 7) % 5;
    at = 8;
    for (i = 0; i < nrule; i++, at += 5) {
        rule[i].zone_a = fzs_byte(data, size, at) % 4;
        rule[i].zone_b = fzs_byte(data, size, at + 1) % 4;
        rule[i].axis = axes[fzs_byte(data, size, at + 2) % 4];
        rule[i].order = fzs_byte(data, size, at + 3) % 5;
        k = fzs_byte(data, size, at + 4);
        rule[i].nodes = k < 224 ? k % 33 : 64 * (k - 223);
    }
    for (i = 0; i < 3 * nnode; i++, at++)
        xyz[i] = (double)(fzs_byte(data, size, at) % side - side / 2) * scale;
    ntri = 0;
    while (ntri < FZS_MAXT && at + 4 <= size) {
        for (k = 0; k < 3; k++)
            tri[3 * ntri + k] = data[at + (size_t)k] % nnode;
        zone_of[ntri++] = 1 + data[at + 3] % nzone;
        at += 4;
    }
    bad = (fzs_byte(data, size, 7) >> 4) % 4;
    if (bad == 3 && ntri > 0)
        tri[fzs_byte(data, size, 3) % 3] = fzs_byte(data, size, 4) & 1 ? -1 : nnode;
    for (i = 0; i < nzone; i++) {
        memset(&zone[i], 0, sizeof zone[i]);
        zone[i].tag = i + 1;
        zone[i].type = GR_BC_WALL;
        zone[i].name[0] = (char)('a' + i);
    }
    gr_mesh_init(&bg);
    bg.nnode = nnode;
    bg.xyz = xyz;
    bg.ntri = ntri;
    bg.tri = tri;
    bg.tri_zone = zone_of;
    bg.nzone = nzone;
    bg.zone = zone;

    /* the mesher's bounding box: every node, used or not */
    for (k = 0; k < 3; k++)
        lo[k] = hi[k] = xyz[k];
    for (i = 0; i < nnode; i++)
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], xyz[3 * i + k]);
            hi[k] = fmax(hi[k], xyz[3 * i + k]);
        }
    diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));

    memset(&o, 0, sizeof o);
    if (fzs_byte(data, size, 3))
        o.size = diag / (2 + fzs_byte(data, size, 3) % 63);
    o.feature_angle = 0.7 * fzs_byte(data, size, 4);
    if (fzs_byte(data, size, 5))
        o.gradation = 1 + (fzs_byte(data, size, 5) % 64) / 16.0;
    o.curvature = (fzs_byte(data, size, 6) & 15) / 2.0;
    o.iterations = 1 + (fzs_byte(data, size, 6) >> 4) % 4;
    o.min_size = diag / 64;
    o.nrule = nrule;
    o.rule = rule;
    if (fzs_byte(data, size, 7) & 8)
        o.original = &bg;

    if (bad == 1 || bad == 2)
        xyz[fzs_byte(data, size, 3) % 3] = bad == 1 ? (double)NAN : HUGE_VAL;
    closed = fzs_closed(tri, ntri);
    if (closed < 0 || gr_ctx_create(&ctx) != GR_OK)
        return 0;
    memset(&rep, 0, sizeof rep);
    rc = gr_surf_mesh(ctx, &bg, &o, &out, &rep);
#ifdef FZS_VERBOSE /* -DFZS_VERBOSE: what each input did */
    fprintf(stderr, "closed %d rc %d nodes %d facets %d: %s\n", closed, rc, (int)out.nnode,
            (int)out.ntri, rc ? gr_ctx_message(ctx) : "");
#endif
    if (rc == GR_OK) {
        if (bad && ntri > 0)
            abort();
        fzs_check(&bg, &out, &rep, nzone, diag, closed);
        gr_mesh_free(ctx, &out);
    } else {
        const char *msg = gr_ctx_message(ctx);
        if (rc > 0 || !msg || !msg[0] || out.ntri || out.xyz || out.tri)
            abort();
    }
    gr_ctx_destroy(ctx);
    return 0;
}
