/* ugrid.c - AFLR3 UGRID volume grids and FUN3D .mapbc boundary files.
 *
 * Layout (Mississippi State SimCenter UG_IO "UGRID" type): the counts
 *   nnode ntri nquad ntet npyr npri nhex
 * then xyz per node, triangles (3), quads (4), the triangle tags, the quad
 * tags, tets (4), pyramids (5), prisms (6), hexahedra (8), all 1-based.
 * Variants: ASCII `.ugrid`; C-stream binary without record markers,
 * `.lb8.ugrid` little-endian int32 + double, `.b8.ugrid` big-endian, and
 * `.lb8l.ugrid` / `.b8l.ugrid` with every integer (counts included) int64,
 * as refine writes them.  graft's node order IS the UGRID order, so nothing
 * is reordered.
 *
 * UG_IO allows optional records after the hexahedra (volume ids,
 * reconnection flags, boundary conditions, spacings); AFLR3 sometimes
 * appends them.  They are ignored, whatever their length.
 *
 * Every count is checked against the bytes (binary) or the tokens that can
 * still follow (ASCII: a number takes at least two characters) BEFORE
 * anything is allocated, so a lying header fails fast instead of asking for
 * gigabytes.  Indices are range-checked while converting to 0-based, and the
 * message names the byte offset or line.
 *
 * Speed: binary arrays are read with one bounds check and a memcpy
 * (gr_bin_*_array), then converted and checked in one tight pass; the
 * writer converts into 1 MiB blocks.
 *
 * FUN3D .mapbc: the number of zones, then "tag bc_code name" lines.  Codes
 * map to graft's boundary types (reading):
 *   4000-4999 (viscous walls: 4000 no-slip, 4100/4110 heated...) -> wall
 *   3000-3999 (tangency / inviscid wall), 6661 6662 6663 (x, y, z
 *             symmetry planes)                                   -> adjacent
 *   5000-5999 (far field: 5000 Riemann, 5050 freestream, outflow ...),
 *   7000-7999 (inflow / outflow), other 6xxx (periodic ...)      -> fixed
 *   9000-9006: graft's own codes, type = code - 9000 (FUN3D has no such
 *             surfaces: interfaces and inner surfaces are not solver
 *             boundaries, and FUN3D rejecting them is the right outcome)
 *   anything else                                                -> none
 * Writing: wall 4000; adjacent 3000, or 6661/6662/6663 when the zone name
 * says "sym" (the plane from the zone's faces: constant x, y or z; 6662 if
 * none); fixed 5000; none, fixed_adjacent, inner_tet, inner_layer
 * 9000 + type.  Zones are written in tag order.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "io/formats.h"
#include "io/ioutil.h"
#include "mesh/mesh.h"

enum { UGRID_NSEC = 9 };

/* The sections of the file after the coordinates, in file order. */
typedef struct ugrid_sec {
    const char *what;
    int nv;        /* values per entry */
    int is_tag;    /* 1: zone tags (any int32), 0: 1-based node indices */
} ugrid_sec;

static const ugrid_sec ugrid_secs[UGRID_NSEC] = {
    {"triangle", 3, 0}, {"quad", 4, 0},    {"triangle tag", 1, 1},
    {"quad tag", 1, 1}, {"tetrahedron", 4, 0}, {"pyramid", 5, 0},
    {"prism", 6, 0},    {"hexahedron", 8, 0},  {NULL, 0, 0}};

/* Section k's entry count (from counts[1..6]) and destination array. */
static int32_t ugrid_sec_count(const int64_t c[7], int k)
{
    static const int idx[8] = {1, 2, 1, 2, 3, 4, 5, 6};
    return (int32_t)c[idx[k]];
}

static int32_t **ugrid_sec_array(gr_mesh *m, int k)
{
    switch (k) {
    case 0: return &m->tri;
    case 1: return &m->quad;
    case 2: return &m->tri_zone;
    case 3: return &m->quad_zone;
    case 4: return &m->tet;
    case 5: return &m->pyr;
    case 6: return &m->pri;
    default: return &m->hex;
    }
}

static const int32_t *ugrid_sec_const(const gr_mesh *m, int k)
{
    switch (k) {
    case 0: return m->tri;
    case 1: return m->quad;
    case 2: return m->tri_zone;
    case 3: return m->quad_zone;
    case 4: return m->tet;
    case 5: return m->pyr;
    case 6: return m->pri;
    default: return m->hex;
    }
}

static void ugrid_set_counts(gr_mesh *m, const int64_t c[7])
{
    m->nnode = (int32_t)c[0];
    m->ntri = (int32_t)c[1];
    m->nquad = (int32_t)c[2];
    m->ntet = (int32_t)c[3];
    m->npyr = (int32_t)c[4];
    m->npri = (int32_t)c[5];
    m->nhex = (int32_t)c[6];
}

/* Number of values after the header: 3*nnode + every section. */
static uint64_t ugrid_nvalues(const int64_t c[7], uint64_t *nint)
{
    uint64_t n = 0;
    int k;
    for (k = 0; k < 8; k++)
        n += (uint64_t)ugrid_sec_count(c, k) * (uint64_t)ugrid_secs[k].nv;
    *nint = n;
    return n + 3 * (uint64_t)c[0];
}

static const char *const ugrid_count_names[7] = {"node",    "triangle", "quad",      "tetrahedron",
                                                 "pyramid", "prism",    "hexahedron"};

static int ugrid_alloc(gr_ctx *ctx, gr_mesh *m, const int64_t c[7])
{
    int k;
    if (c[0] > 0 && !(m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)c[0], sizeof(double))))
        return GR_ENOMEM;
    for (k = 0; k < 8; k++) {
        size_t n = (size_t)ugrid_sec_count(c, k) * (size_t)ugrid_secs[k].nv;
        int32_t **a = ugrid_sec_array(m, k);
        if (n > 0 && !(*a = (int32_t *)gr_alloc(ctx, n, sizeof(int32_t))))
            return GR_ENOMEM;
    }
    ugrid_set_counts(m, c);
    return GR_OK;
}

/* ---- binary ---- */

static int ugrid_bad_index(gr_ctx *ctx, const char *name, size_t off, const ugrid_sec *s,
                           size_t i, long long v, int32_t nnode)
{
    return gr_error(ctx, GR_ERANGE, "%s: byte %llu: %s %llu node %d is %lld, outside [1, %d]",
                    name, (unsigned long long)off, s->what,
                    (unsigned long long)(i / (size_t)s->nv) + 1, (int)(i % (size_t)s->nv) + 1, v,
                    (int)nnode);
}

/* int32 section: bulk read, then 1-based -> 0-based with a range check in
 * one vectorisable pass (unsigned compare catches 0 and negatives). */
static int ugrid_bin_sec32(gr_bin *b, const ugrid_sec *s, int32_t *out, size_t n, int32_t nnode)
{
    size_t off = (size_t)(b->p - b->base), i;
    uint32_t bad = 0, un = (uint32_t)nnode;
    if (n == 0)
        return GR_OK;
    GR_TRY(gr_bin_i32_array(b, out, n, s->what));
    if (s->is_tag)
        return GR_OK;
    for (i = 0; i < n; i++) {
        uint32_t v = (uint32_t)out[i] - 1u;
        bad |= (uint32_t)(v >= un);
        out[i] = (int32_t)v;
    }
    if (!bad)
        return GR_OK;
    for (i = 0; i < n; i++)
        if (out[i] < 0 || out[i] >= nnode)
            break;
    return ugrid_bad_index(b->ctx, b->name, off + 4 * i, s, i,
                           (long long)(int32_t)((uint32_t)out[i] + 1u), nnode);
}

static int ugrid_bin_sec64(gr_bin *b, const ugrid_sec *s, int32_t *out, size_t n, int32_t nnode)
{
    size_t i;
    for (i = 0; i < n; i++) {
        size_t off = (size_t)(b->p - b->base);
        int64_t v;
        GR_TRY(gr_bin_i64(b, &v, s->what));
        if (s->is_tag) {
            if (v < INT32_MIN || v > INT32_MAX)
                return gr_error(b->ctx, GR_ERANGE, "%s: byte %llu: %s %llu is %lld, not a 32-bit tag",
                                b->name, (unsigned long long)off, s->what,
                                (unsigned long long)i + 1, (long long)v);
            out[i] = (int32_t)v;
        } else {
            if (v < 1 || v > nnode)
                return ugrid_bad_index(b->ctx, b->name, off, s, i, (long long)v, nnode);
            out[i] = (int32_t)(v - 1);
        }
    }
    return GR_OK;
}

static int ugrid_check_finite(gr_ctx *ctx, const char *name, size_t off, const double *x, size_t n)
{
    size_t i;
    uint64_t bad = 0;
    for (i = 0; i < n; i++) {
        uint64_t u;
        memcpy(&u, &x[i], sizeof u);
        bad |= (uint64_t)((u & UINT64_C(0x7FF0000000000000)) == UINT64_C(0x7FF0000000000000));
    }
    if (!bad)
        return GR_OK;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            break;
    return gr_error(ctx, GR_EFORMAT, "%s: byte %llu: node %llu has a non-finite coordinate (%g)",
                    name, (unsigned long long)(off + 8 * i), (unsigned long long)(i / 3) + 1, x[i]);
}

static int ugrid_read_bin(gr_ctx *ctx, const char *buf, size_t len, const char *name, int big,
                          int wide, gr_mesh *out)
{
    gr_bin b;
    int64_t c[7];
    uint64_t nint, need, isz = wide ? 8 : 4;
    size_t off;
    int k;
    gr_bin_init(&b, ctx, name, buf, len, big);
    for (k = 0; k < 7; k++) {
        off = (size_t)(b.p - b.base);
        if (wide) {
            GR_TRY(gr_bin_i64(&b, &c[k], "the header counts"));
        } else {
            int32_t v;
            GR_TRY(gr_bin_i32(&b, &v, "the header counts"));
            c[k] = v;
        }
        if (c[k] < 0 || c[k] > INT32_MAX)
            return gr_error(ctx, GR_ERANGE, "%s: byte %llu: %s count %lld outside [0, %d]", name,
                            (unsigned long long)off, ugrid_count_names[k], (long long)c[k],
                            (int)INT32_MAX);
    }
    (void)ugrid_nvalues(c, &nint);
    need = 7 * isz + 24 * (uint64_t)c[0] + isz * nint;
    if (need > (uint64_t)len)
        return gr_error(ctx, GR_EFORMAT,
                        "%s: header counts (%lld nodes, %lld+%lld faces, %lld+%lld+%lld+%lld "
                        "cells) need %llu bytes, the file has %llu",
                        name, (long long)c[0], (long long)c[1], (long long)c[2], (long long)c[3],
                        (long long)c[4], (long long)c[5], (long long)c[6],
                        (unsigned long long)need, (unsigned long long)len);
    GR_TRY(ugrid_alloc(ctx, out, c));
    off = (size_t)(b.p - b.base);
    if (c[0] > 0) {
        GR_TRY(gr_bin_f64_array(&b, out->xyz, 3 * (size_t)c[0], "coordinates"));
        GR_TRY(ugrid_check_finite(ctx, name, off, out->xyz, 3 * (size_t)c[0]));
    }
    for (k = 0; k < 8; k++) {
        size_t n = (size_t)ugrid_sec_count(c, k) * (size_t)ugrid_secs[k].nv;
        int32_t *a = *ugrid_sec_array(out, k);
        if (wide)
            GR_TRY(ugrid_bin_sec64(&b, &ugrid_secs[k], a, n, out->nnode));
        else
            GR_TRY(ugrid_bin_sec32(&b, &ugrid_secs[k], a, n, out->nnode));
    }
    return GR_OK; /* optional trailing records ignored */
}

/* ---- ASCII ---- */

static int ugrid_read_ascii(gr_ctx *ctx, const char *buf, size_t len, const char *name,
                            gr_mesh *out)
{
    gr_lex lx;
    int64_t c[7];
    uint64_t nint, nval, left;
    size_t i;
    int k;
    gr_lex_init(&lx, ctx, name, buf, len);
    for (k = 0; k < 7; k++) {
        char what[48];
        snprintf(what, sizeof what, "%s count", ugrid_count_names[k]);
        GR_TRY(gr_lex_int_range(&lx, 0, INT32_MAX, &c[k], what));
    }
    nval = ugrid_nvalues(c, &nint);
    left = (uint64_t)(lx.end - lx.p);
    /* each number is a character and a separator, the last may lack it */
    if (nval > 0 && 2 * nval - 1 > left) {
        char msg[200];
        snprintf(msg, sizeof msg, "header counts need %llu more numbers, only %llu bytes follow",
                 (unsigned long long)nval, (unsigned long long)left);
        return gr_lex_error(&lx, GR_EFORMAT, msg, NULL);
    }
    GR_TRY(ugrid_alloc(ctx, out, c));
    for (i = 0; i < 3 * (size_t)c[0]; i++)
        GR_TRY(gr_lex_f64(&lx, &out->xyz[i], "node coordinate"));
    for (k = 0; k < 8; k++) {
        const ugrid_sec *s = &ugrid_secs[k];
        size_t n = (size_t)ugrid_sec_count(c, k) * (size_t)s->nv;
        int32_t *a = *ugrid_sec_array(out, k);
        for (i = 0; i < n; i++) {
            int64_t v;
            GR_TRY(gr_lex_i64(&lx, &v, s->what));
            if (s->is_tag) {
                if (v < INT32_MIN || v > INT32_MAX) {
                    char msg[160];
                    snprintf(msg, sizeof msg, "%s %llu is %lld, not a 32-bit tag", s->what,
                             (unsigned long long)i + 1, (long long)v);
                    return gr_lex_error(&lx, GR_ERANGE, msg, NULL);
                }
                a[i] = (int32_t)v;
            } else {
                if (v < 1 || v > out->nnode) {
                    char msg[160];
                    snprintf(msg, sizeof msg, "%s %llu node %d is %lld, outside [1, %d]", s->what,
                             (unsigned long long)(i / (size_t)s->nv) + 1,
                             (int)(i % (size_t)s->nv) + 1, (long long)v, (int)out->nnode);
                    return gr_lex_error(&lx, GR_ERANGE, msg, NULL);
                }
                a[i] = (int32_t)(v - 1);
            }
        }
    }
    return GR_OK; /* optional trailing records ignored */
}

int gr_ugrid_read(gr_ctx *ctx, int format, const char *buf, size_t len, const char *name,
                  gr_mesh *out)
{
    switch (format) {
    case GR_FMT_UGRID: return ugrid_read_ascii(ctx, buf, len, name, out);
    case GR_FMT_UGRID_LB8: return ugrid_read_bin(ctx, buf, len, name, 0, 0, out);
    case GR_FMT_UGRID_B8: return ugrid_read_bin(ctx, buf, len, name, 1, 0, out);
    case GR_FMT_UGRID_LB8L: return ugrid_read_bin(ctx, buf, len, name, 0, 1, out);
    case GR_FMT_UGRID_B8L: return ugrid_read_bin(ctx, buf, len, name, 1, 1, out);
    default: return gr_error(ctx, GR_EINVAL, "%s: not a UGRID format (%d)", name, format);
    }
}

/* ---- writer ---- */

enum { UGRID_BLOCK = 1 << 20 };

typedef struct ugrid_w {
    gr_wfile *w;
    int big, wide, ascii;
    unsigned char *blk; /* UGRID_BLOCK bytes */
    size_t nb;
} ugrid_w;

static void ugrid_flush(ugrid_w *u)
{
    gr_wfile_write(u->w, u->blk, u->nb);
    u->nb = 0;
}

static void ugrid_put_u64(unsigned char *p, uint64_t v, int nbyte, int big)
{
    int i;
    for (i = 0; i < nbyte; i++)
        p[big ? nbyte - 1 - i : i] = (unsigned char)(v >> (8 * i) & 0xFF);
}

/* n integers (+1 if one_based) in the file's width and byte order. */
static void ugrid_put_ints(ugrid_w *u, const int32_t *v, size_t n, int add)
{
    size_t i;
    if (u->ascii) {
        for (i = 0; i < n; i++) {
            char t[16];
            int k = 0;
            int64_t x = (int64_t)v[i] + add;
            uint64_t ux = x < 0 ? (uint64_t)(-x) : (uint64_t)x;
            if (u->nb + 24 > UGRID_BLOCK)
                ugrid_flush(u);
            do {
                t[k++] = (char)('0' + ux % 10);
                ux /= 10;
            } while (ux);
            if (x < 0)
                u->blk[u->nb++] = '-';
            while (k > 0)
                u->blk[u->nb++] = (unsigned char)t[--k];
            u->blk[u->nb++] = (unsigned char)(i + 1 == n ? '\n' : ' ');
        }
        return;
    }
    if (!u->wide && !u->big && gr_host_little()) {
        /* the fast path of the benchmark: convert, then bulk write */
        for (i = 0; i < n;) {
            size_t m = (UGRID_BLOCK - u->nb) / 4, k;
            int32_t *dst;
            if (m == 0) {
                ugrid_flush(u);
                continue;
            }
            if (m > n - i)
                m = n - i;
            dst = (int32_t *)(void *)(u->blk + u->nb);
            for (k = 0; k < m; k++)
                dst[k] = (int32_t)((uint32_t)v[i + k] + (uint32_t)add);
            u->nb += 4 * m;
            i += m;
        }
        return;
    }
    for (i = 0; i < n; i++) {
        int nbyte = u->wide ? 8 : 4;
        uint64_t x = u->wide ? (uint64_t)((int64_t)v[i] + add)
                             : (uint64_t)(uint32_t)((uint32_t)v[i] + (uint32_t)add);
        if (u->nb + 8 > UGRID_BLOCK)
            ugrid_flush(u);
        ugrid_put_u64(u->blk + u->nb, x, nbyte, u->big);
        u->nb += (size_t)nbyte;
    }
}

/* Element lines for ASCII: one entry per line. */
static void ugrid_put_conn(ugrid_w *u, const int32_t *v, size_t nent, int nv, int add)
{
    size_t e;
    if (!u->ascii) {
        ugrid_put_ints(u, v, nent * (size_t)nv, add);
        return;
    }
    for (e = 0; e < nent; e++)
        ugrid_put_ints(u, v + e * (size_t)nv, (size_t)nv, add);
}

static void ugrid_put_xyz(ugrid_w *u, const double *x, size_t nnode)
{
    size_t i;
    if (!u->ascii) {
        ugrid_flush(u);
        gr_wfile_f64_array(u->w, x, 3 * nnode, u->big);
        return;
    }
    for (i = 0; i < nnode; i++) {
        int c;
        if (u->nb + 3 * 40 > UGRID_BLOCK)
            ugrid_flush(u);
        for (c = 0; c < 3; c++) {
            char t[40];
            size_t k;
            gr_fmt_double(t, sizeof t, x[3 * i + (size_t)c]);
            k = strlen(t);
            memcpy(u->blk + u->nb, t, k);
            u->nb += k;
            u->blk[u->nb++] = (unsigned char)(c == 2 ? '\n' : ' ');
        }
    }
}

static void ugrid_mesh_counts(const gr_mesh *m, int64_t c[7])
{
    c[0] = m->nnode;
    c[1] = m->ntri;
    c[2] = m->nquad;
    c[3] = m->ntet;
    c[4] = m->npyr;
    c[5] = m->npri;
    c[6] = m->nhex;
}

/* The writer gets any mesh: refuse what would make a broken file. */
static int ugrid_check_write(gr_ctx *ctx, const gr_mesh *m)
{
    int64_t c[7];
    int k;
    ugrid_mesh_counts(m, c);
    for (k = 0; k < 7; k++)
        if (c[k] < 0)
            return gr_error(ctx, GR_EINVAL, "negative %s count", ugrid_count_names[k]);
    if (m->nnode > 0 && !m->xyz)
        return gr_error(ctx, GR_EINVAL, "nodes without coordinates");
    for (k = 0; k < 8; k++) {
        const ugrid_sec *s = &ugrid_secs[k];
        const int32_t *a = ugrid_sec_const(m, k);
        size_t n = (size_t)ugrid_sec_count(c, k) * (size_t)s->nv, i;
        uint32_t bad = 0;
        if (n > 0 && !a)
            return gr_error(ctx, GR_EINVAL, "%d %ss counted but no array", (int)ugrid_sec_count(c, k),
                            s->what);
        if (s->is_tag)
            continue;
        for (i = 0; i < n; i++)
            bad |= (uint32_t)((uint32_t)a[i] >= (uint32_t)m->nnode);
        if (bad)
            for (i = 0; i < n; i++)
                if (a[i] < 0 || a[i] >= m->nnode)
                    return gr_error(ctx, GR_ERANGE, "%s %llu node %d is %lld, outside [1, %d]",
                                    s->what, (unsigned long long)(i / (size_t)s->nv) + 1,
                                    (int)(i % (size_t)s->nv) + 1, (long long)a[i] + 1,
                                    (int)m->nnode);
    }
    return GR_OK;
}

int gr_ugrid_write(gr_ctx *ctx, int format, gr_wfile *w, const gr_mesh *m,
                   const gr_write_opts *o)
{
    ugrid_w u;
    int32_t head[7];
    (void)o;
    if (format < GR_FMT_UGRID || format > GR_FMT_UGRID_B8L)
        return gr_error(ctx, GR_EINVAL, "not a UGRID format (%d)", format);
    GR_TRY(ugrid_check_write(ctx, m));
    memset(&u, 0, sizeof u);
    u.w = w;
    u.ascii = format == GR_FMT_UGRID;
    u.big = format == GR_FMT_UGRID_B8 || format == GR_FMT_UGRID_B8L;
    u.wide = format == GR_FMT_UGRID_LB8L || format == GR_FMT_UGRID_B8L;
    u.blk = (unsigned char *)gr_alloc(ctx, UGRID_BLOCK, 1);
    if (!u.blk)
        return GR_ENOMEM;
    head[0] = m->nnode;
    head[1] = m->ntri;
    head[2] = m->nquad;
    head[3] = m->ntet;
    head[4] = m->npyr;
    head[5] = m->npri;
    head[6] = m->nhex;
    ugrid_put_ints(&u, head, 7, 0);
    ugrid_put_xyz(&u, m->xyz, (size_t)m->nnode);
    ugrid_put_conn(&u, m->tri, (size_t)m->ntri, 3, 1);
    ugrid_put_conn(&u, m->quad, (size_t)m->nquad, 4, 1);
    ugrid_put_conn(&u, m->tri_zone, (size_t)m->ntri, 1, 0);
    ugrid_put_conn(&u, m->quad_zone, (size_t)m->nquad, 1, 0);
    ugrid_put_conn(&u, m->tet, (size_t)m->ntet, 4, 1);
    ugrid_put_conn(&u, m->pyr, (size_t)m->npyr, 5, 1);
    ugrid_put_conn(&u, m->pri, (size_t)m->npri, 6, 1);
    ugrid_put_conn(&u, m->hex, (size_t)m->nhex, 8, 1);
    ugrid_flush(&u);
    gr_free(ctx, u.blk);
    return GR_OK;
}

/* ---- FUN3D .mapbc ---- */

static int ugrid_fun3d_type(int64_t code)
{
    if (code >= 9000 && code <= 9000 + GR_BC_INNER_LAYER)
        return (int)(code - 9000);
    if (code >= 4000 && code <= 4999)
        return GR_BC_WALL;
    if ((code >= 3000 && code <= 3999) || code == 6661 || code == 6662 || code == 6663)
        return GR_BC_ADJACENT;
    if ((code >= 5000 && code <= 5999) || (code >= 6000 && code <= 7999))
        return GR_BC_FIXED;
    return GR_BC_NONE;
}

static gr_zone *ugrid_zone_mut(gr_mesh *m, int32_t tag)
{
    int32_t i;
    for (i = 0; i < m->nzone; i++)
        if (m->zone[i].tag == tag)
            return &m->zone[i];
    return NULL;
}

int gr_mapbc_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *m)
{
    gr_lex lx;
    int64_t nz, i, j;
    int32_t *seen;
    int rc = GR_OK;
    gr_lex_init(&lx, ctx, name, buf, len);
    GR_TRY(gr_lex_int_range(&lx, 0, INT32_MAX, &nz, "number of boundaries"));
    if ((uint64_t)nz > (uint64_t)len / 4) /* "t c\n" is the shortest line */
        return gr_lex_error(&lx, GR_EFORMAT, "more boundaries announced than the file can hold",
                            NULL);
    gr_lex_next_line(&lx);
    seen = (int32_t *)gr_alloc(ctx, (size_t)nz + 1, sizeof *seen);
    if (!seen)
        return GR_ENOMEM;
    for (i = 0; i < nz && rc == GR_OK; i++) {
        int64_t tag, code;
        char zname[GR_NAME_MAX];
        gr_zone *z;
        rc = gr_lex_int_range(&lx, INT32_MIN, INT32_MAX, &tag, "boundary tag");
        if (rc == GR_OK)
            rc = gr_lex_i64(&lx, &code, "boundary condition code");
        if (rc != GR_OK)
            break;
        for (j = 0; j < i; j++)
            if (seen[j] == (int32_t)tag)
                break;
        if (j < i) {
            char msg[96];
            snprintf(msg, sizeof msg, "boundary tag %lld listed twice", (long long)tag);
            rc = gr_lex_error(&lx, GR_EFORMAT, msg, NULL);
            break;
        }
        seen[i] = (int32_t)tag;
        zname[0] = '\0';
        if (!gr_lex_at_eol(&lx)) {
            size_t k = 0;
            while (lx.p < lx.end && *lx.p != ' ' && *lx.p != '\t' && *lx.p != '\r' &&
                   *lx.p != '\n') {
                if (k < GR_NAME_MAX - 1)
                    zname[k++] = *lx.p;
                lx.p++;
            }
            zname[k] = '\0';
        }
        gr_lex_next_line(&lx);
        z = ugrid_zone_mut(m, (int32_t)tag);
        if (!z) {
            rc = gr_mesh_add_zone(ctx, m, (int32_t)tag, ugrid_fun3d_type(code), zname);
            continue;
        }
        z->type = ugrid_fun3d_type(code);
        if (zname[0])
            memcpy(z->name, zname, sizeof zname);
    }
    gr_free(ctx, seen);
    return rc;
}

static int ugrid_has_sym(const char *s)
{
    for (; *s; s++)
        if ((s[0] == 's' || s[0] == 'S') && (s[1] == 'y' || s[1] == 'Y') &&
            (s[2] == 'm' || s[2] == 'M'))
            return 1;
    return 0;
}

/* 6661/6662/6663 when every node of the zone's faces has the same x, y or
 * z (the one that is constant); 6662 when none is. */
static int ugrid_sym_code(const gr_mesh *m, int32_t tag)
{
    int same[3] = {1, 1, 1}, first = 1, c;
    double ref[3] = {0, 0, 0};
    int32_t i, k;
    for (i = 0; i < m->ntri + m->nquad; i++) {
        int isq = i >= m->ntri;
        int32_t f = isq ? i - m->ntri : i, nv = isq ? 4 : 3;
        const int32_t *v = isq ? m->quad + 4 * (size_t)f : m->tri + 3 * (size_t)f;
        if ((isq ? m->quad_zone[f] : m->tri_zone[f]) != tag)
            continue;
        for (k = 0; k < nv; k++) {
            const double *x = m->xyz + 3 * (size_t)v[k];
            for (c = 0; c < 3; c++) {
                if (first)
                    ref[c] = x[c];
                else if (x[c] != ref[c])
                    same[c] = 0;
            }
            first = 0;
        }
    }
    if (first)
        return 6662;
    return same[1] ? 6662 : same[0] ? 6661 : same[2] ? 6663 : 6662;
}

static int ugrid_fun3d_code(const gr_mesh *m, const gr_zone *z)
{
    switch (z->type) {
    case GR_BC_WALL: return 4000;
    case GR_BC_ADJACENT: return ugrid_has_sym(z->name) ? ugrid_sym_code(m, z->tag) : 3000;
    case GR_BC_FIXED: return 5000;
    default: return 9000 + (z->type >= 0 && z->type <= GR_BC_INNER_LAYER ? z->type : 0);
    }
}

static int ugrid_cmp_zone(const void *a, const void *b)
{
    int32_t x = (*(const gr_zone *const *)a)->tag, y = (*(const gr_zone *const *)b)->tag;
    return x < y ? -1 : x > y;
}

int gr_mapbc_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m)
{
    const gr_zone **z;
    int32_t i;
    if ((m->ntri > 0 && (!m->tri_zone || !m->tri)) || (m->nquad > 0 && (!m->quad_zone || !m->quad)))
        return gr_error(ctx, GR_EINVAL, "boundary faces without zone tags");
    z = (const gr_zone **)gr_alloc(ctx, (size_t)m->nzone + 1, sizeof *z);
    if (!z)
        return GR_ENOMEM;
    for (i = 0; i < m->nzone; i++)
        z[i] = &m->zone[i];
    qsort(z, (size_t)m->nzone, sizeof *z, ugrid_cmp_zone);
    gr_wfile_printf(w, "%d\n", (int)m->nzone);
    for (i = 0; i < m->nzone; i++) {
        char nm[GR_NAME_MAX];
        size_t k;
        for (k = 0; k < GR_NAME_MAX - 1 && z[i]->name[k]; k++) {
            unsigned char ch = (unsigned char)z[i]->name[k];
            nm[k] = (char)(ch <= ' ' || ch == 127 ? '_' : ch); /* one token */
        }
        nm[k] = '\0';
        if (!nm[0])
            snprintf(nm, sizeof nm, "zone%d", (int)z[i]->tag);
        gr_wfile_printf(w, "%d %d %s\n", (int)z[i]->tag, ugrid_fun3d_code(m, z[i]), nm);
    }
    gr_free(ctx, z);
    return GR_OK;
}
