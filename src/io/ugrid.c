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
 * Speed: gr_mesh_read streams a binary file (gr_ugrid_read_file) in 1 MiB
 * pieces and converts each piece (byte order, 1-based -> 0-based, range and
 * finiteness checks) straight into the mesh arrays: one pass, each array
 * page written once, no whole-file buffer.  From memory the same loops read
 * the buffer in place.  The writer converts into 1 MiB blocks.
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

/* Where binary bytes come from: a memory buffer (gr_mesh_read_mem, fuzzing)
 * or a FILE read in 1 MiB pieces into a reused scratch buffer, from which
 * each section is converted straight into the mesh arrays.  So every array
 * page is written once, by the conversion pass: no whole-file buffer, and no
 * kernel copy followed by a second pass (first touches of fresh pages are
 * what a 1 GB read costs, on virtual machines most of all). */
typedef struct ugrid_src {
    gr_ctx *ctx;
    const char *name;
    const unsigned char *mem; /* memory source, or NULL */
    FILE *f;                  /* file source */
    unsigned char *tmp;       /* file source: UGRID_CHUNK bytes */
    uint64_t pos, len;        /* bytes consumed, total size */
    int swap;                 /* file byte order differs from the host's */
} ugrid_src;

enum { UGRID_CHUNK = 1 << 20 };

static int ugrid_truncated(ugrid_src *s, uint64_t n, const char *what)
{
    return gr_error(s->ctx, GR_EFORMAT,
                    "%s: truncated at byte %llu: need %llu more bytes for %s, have %llu", s->name,
                    (unsigned long long)s->pos, (unsigned long long)n, what,
                    (unsigned long long)(s->len - s->pos));
}

/* The next piece of a run of `want` bytes (all of it from memory, at most
 * UGRID_CHUNK from a file, a multiple of width): *p and *got. */
static int ugrid_piece(ugrid_src *s, uint64_t want, size_t width, const unsigned char **p,
                       size_t *got, const char *what)
{
    size_t n;
    if (want > s->len - s->pos)
        return ugrid_truncated(s, want, what);
    if (s->mem) {
        *p = s->mem + s->pos;
        n = (size_t)want;
    } else {
        n = want < UGRID_CHUNK ? (size_t)want : UGRID_CHUNK / width * width;
        if (fread(s->tmp, 1, n, s->f) != n)
            return gr_error(s->ctx, GR_EIO, "%s: read error at byte %llu (file changed?)",
                            s->name, (unsigned long long)s->pos);
        *p = s->tmp;
    }
    s->pos += n;
    *got = n;
    return GR_OK;
}

static uint32_t ugrid_ld32(const unsigned char *p, int swap)
{
    uint32_t x;
    memcpy(&x, p, 4);
    return swap ? x >> 24 | (x >> 8 & 0xFF00u) | (x << 8 & 0xFF0000u) | x << 24 : x;
}

static uint64_t ugrid_ld64(const unsigned char *p, int swap)
{
    uint64_t x;
    memcpy(&x, p, 8);
    if (swap) {
        x = (x & UINT64_C(0x00000000FFFFFFFF)) << 32 | (x & UINT64_C(0xFFFFFFFF00000000)) >> 32;
        x = (x & UINT64_C(0x0000FFFF0000FFFF)) << 16 | (x & UINT64_C(0xFFFF0000FFFF0000)) >> 16;
        x = (x & UINT64_C(0x00FF00FF00FF00FF)) << 8 | (x & UINT64_C(0xFF00FF00FF00FF00)) >> 8;
    }
    return x;
}

static int ugrid_bad_index(gr_ctx *ctx, const char *name, uint64_t off, const ugrid_sec *s,
                           size_t i, long long v, int32_t nnode)
{
    return gr_error(ctx, GR_ERANGE, "%s: byte %llu: %s %llu node %d is %lld, outside [1, %d]",
                    name, (unsigned long long)off, s->what,
                    (unsigned long long)(i / (size_t)s->nv) + 1, (int)(i % (size_t)s->nv) + 1, v,
                    (int)nnode);
}

/* n int32 values: tags copied, node indices 1-based -> 0-based with the
 * range check folded into the copy (the unsigned compare catches 0 and
 * negatives; one branch per piece, not per value). */
static int ugrid_sec32(ugrid_src *src, const ugrid_sec *s, int32_t *out, size_t n, int32_t nnode)
{
    size_t done = 0;
    uint32_t un = (uint32_t)nnode, sub = s->is_tag ? 0u : 1u;
    int swap = src->swap;
    while (done < n) {
        const unsigned char *p;
        size_t got, m, i;
        uint32_t bad = 0;
        uint64_t off = src->pos;
        GR_TRY(ugrid_piece(src, 4 * (uint64_t)(n - done), 4, &p, &got, s->what));
        m = got / 4;
        for (i = 0; i < m; i++) {
            uint32_t v = ugrid_ld32(p + 4 * i, swap) - sub;
            bad |= (uint32_t)(v >= un);
            out[done + i] = (int32_t)v;
        }
        if (bad && !s->is_tag) {
            for (i = 0; i < m; i++)
                if (out[done + i] < 0 || out[done + i] >= nnode)
                    break;
            return ugrid_bad_index(src->ctx, src->name, off + 4 * i, s, done + i,
                                   (long long)(int32_t)((uint32_t)out[done + i] + 1u), nnode);
        }
        done += m;
    }
    return GR_OK;
}

/* n int64 values narrowed to int32. */
static int ugrid_sec64(ugrid_src *src, const ugrid_sec *s, int32_t *out, size_t n, int32_t nnode)
{
    size_t done = 0;
    while (done < n) {
        const unsigned char *p;
        size_t got, m, i;
        uint64_t off = src->pos;
        GR_TRY(ugrid_piece(src, 8 * (uint64_t)(n - done), 8, &p, &got, s->what));
        m = got / 8;
        for (i = 0; i < m; i++) {
            int64_t v = (int64_t)ugrid_ld64(p + 8 * i, src->swap);
            if (s->is_tag) {
                if (v < INT32_MIN || v > INT32_MAX)
                    return gr_error(src->ctx, GR_ERANGE,
                                    "%s: byte %llu: %s %llu is %lld, not a 32-bit tag", src->name,
                                    (unsigned long long)(off + 8 * i), s->what,
                                    (unsigned long long)(done + i) + 1, (long long)v);
                out[done + i] = (int32_t)v;
            } else {
                if (v < 1 || v > nnode)
                    return ugrid_bad_index(src->ctx, src->name, off + 8 * i, s, done + i,
                                           (long long)v, nnode);
                out[done + i] = (int32_t)(v - 1);
            }
        }
        done += m;
    }
    return GR_OK;
}

/* n doubles, NaN and infinity refused (exponent all ones). */
static int ugrid_coords(ugrid_src *src, double *out, size_t n)
{
    size_t done = 0;
    while (done < n) {
        const unsigned char *p;
        size_t got, m, i;
        uint64_t off = src->pos, bad = 0;
        GR_TRY(ugrid_piece(src, 8 * (uint64_t)(n - done), 8, &p, &got, "coordinates"));
        m = got / 8;
        for (i = 0; i < m; i++) {
            uint64_t u = ugrid_ld64(p + 8 * i, src->swap);
            bad |= (uint64_t)((u & UINT64_C(0x7FF0000000000000)) == UINT64_C(0x7FF0000000000000));
            memcpy(&out[done + i], &u, 8);
        }
        if (bad) {
            for (i = 0; i < m; i++)
                if (!isfinite(out[done + i]))
                    break;
            return gr_error(src->ctx, GR_EFORMAT,
                            "%s: byte %llu: node %llu has a non-finite coordinate (%g)", src->name,
                            (unsigned long long)(off + 8 * i),
                            (unsigned long long)((done + i) / 3) + 1, out[done + i]);
        }
        done += m;
    }
    return GR_OK;
}

static int ugrid_read_bin(ugrid_src *src, int wide, gr_mesh *out)
{
    gr_ctx *ctx = src->ctx;
    int64_t c[7];
    uint64_t nint, need, isz = wide ? 8 : 4;
    int k;
    for (k = 0; k < 7; k++) {
        const unsigned char *p;
        size_t got;
        uint64_t off = src->pos;
        GR_TRY(ugrid_piece(src, isz, (size_t)isz, &p, &got, "the header counts"));
        c[k] = wide ? (int64_t)ugrid_ld64(p, src->swap) : (int32_t)ugrid_ld32(p, src->swap);
        if (c[k] < 0 || c[k] > INT32_MAX)
            return gr_error(ctx, GR_ERANGE, "%s: byte %llu: %s count %lld outside [0, %d]",
                            src->name, (unsigned long long)off, ugrid_count_names[k],
                            (long long)c[k], (int)INT32_MAX);
    }
    (void)ugrid_nvalues(c, &nint);
    need = 7 * isz + 24 * (uint64_t)c[0] + isz * nint;
    if (need > src->len)
        return gr_error(ctx, GR_EFORMAT,
                        "%s: header counts (%lld nodes, %lld+%lld faces, %lld+%lld+%lld+%lld "
                        "cells) need %llu bytes, the file has %llu",
                        src->name, (long long)c[0], (long long)c[1], (long long)c[2],
                        (long long)c[3], (long long)c[4], (long long)c[5], (long long)c[6],
                        (unsigned long long)need, (unsigned long long)src->len);
    GR_TRY(ugrid_alloc(ctx, out, c));
    GR_TRY(ugrid_coords(src, out->xyz, 3 * (size_t)c[0]));
    for (k = 0; k < 8; k++) {
        size_t n = (size_t)ugrid_sec_count(c, k) * (size_t)ugrid_secs[k].nv;
        int32_t *a = *ugrid_sec_array(out, k);
        if (wide)
            GR_TRY(ugrid_sec64(src, &ugrid_secs[k], a, n, out->nnode));
        else
            GR_TRY(ugrid_sec32(src, &ugrid_secs[k], a, n, out->nnode));
    }
    return GR_OK; /* optional trailing records ignored */
}

static void ugrid_src_init(ugrid_src *s, gr_ctx *ctx, const char *name, int format)
{
    int big = format == GR_FMT_UGRID_B8 || format == GR_FMT_UGRID_B8L;
    memset(s, 0, sizeof *s);
    s->ctx = ctx;
    s->name = name;
    s->swap = big == gr_host_little();
}

static int ugrid_wide(int format)
{
    return format == GR_FMT_UGRID_LB8L || format == GR_FMT_UGRID_B8L;
}

int gr_ugrid_read_file(gr_ctx *ctx, int format, const char *path, gr_mesh *out)
{
    ugrid_src s;
    long size;
    int rc;
    if (format < GR_FMT_UGRID_LB8 || format > GR_FMT_UGRID_B8L)
        return gr_error(ctx, GR_EINVAL, "%s: not a binary UGRID format (%d)", path, format);
    ugrid_src_init(&s, ctx, path, format);
    s.f = fopen(path, "rb");
    if (!s.f)
        return gr_error(ctx, GR_EIO, "%s: cannot open", path);
    if (fseek(s.f, 0, SEEK_END) != 0 || (size = ftell(s.f)) < 0 || fseek(s.f, 0, SEEK_SET) != 0) {
        fclose(s.f);
        return gr_error(ctx, GR_EIO, "%s: cannot determine the file size", path);
    }
    s.len = (uint64_t)size;
    s.tmp = (unsigned char *)gr_alloc(ctx, UGRID_CHUNK, 1);
    rc = s.tmp ? ugrid_read_bin(&s, ugrid_wide(format), out) : GR_ENOMEM;
    gr_free(ctx, s.tmp);
    fclose(s.f);
    return rc;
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
    case GR_FMT_UGRID_LB8:
    case GR_FMT_UGRID_B8:
    case GR_FMT_UGRID_LB8L:
    case GR_FMT_UGRID_B8L: {
        ugrid_src s;
        ugrid_src_init(&s, ctx, name, format);
        s.mem = (const unsigned char *)buf;
        s.len = (uint64_t)len;
        return ugrid_read_bin(&s, ugrid_wide(format), out);
    }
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
