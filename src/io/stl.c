/* stl.c - STL surfaces, ASCII and binary.
 *
 * Reading.  The kind is decided by size first: a file of exactly
 * 84 + 50*count bytes (count = the little-endian uint32 at byte 80) is
 * binary even when its header starts with "solid", as SolidWorks and others
 * write; otherwise a file starting with "solid" is parsed as ASCII; anything
 * else is a binary file whose size disagrees with its count, an error naming
 * both sizes.  Each ASCII "solid NAME" becomes one zone (tags 1, 2, ... in
 * file order, type wall); a binary file is one zone named from its header
 * when that says "solid NAME", else "solid".  The normals in the file are
 * ignored: real files carry dummy ones, and the vertex order is what defines
 * the orientation.
 *
 * Vertices are merged EXACTLY: two corners become one node when their
 * coordinates are bitwise equal after reading (with -0.0 taken as +0.0).
 * No tolerance: nearly-equal vertices stay apart and the surface tools see
 * the gap, rather than a reader silently deciding what touches.  The merge
 * is an open-addressing hash on the 64-bit patterns of the three doubles.
 * Zero-area facets are kept (the surface mesher reports them).
 *
 * Writing.  ASCII (one named solid per zone, shortest round-trip decimal
 * coordinates) or binary (one solid, float32: coordinates are rounded, and a
 * value beyond float range is an error).  Default: ASCII when the faces carry
 * more than one zone tag, binary otherwise; opts->binary = 1 forces binary,
 * -1 forces ASCII.  Boundary quads are written as two triangles (0-1-2,
 * 0-2-3).  Normals are computed from the vertex order (right-hand rule).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "io/formats.h"
#include "io/ioutil.h"
#include "mesh/mesh.h"

/* ---- exact vertex merging ---- */

typedef struct stl_merge {
    gr_ctx *ctx;
    double *xyz;      /* 3*cap_node */
    int32_t nnode;
    size_t cap_node;
    int32_t *slot;    /* node id or -1 */
    size_t cap;       /* slots, a power of two */
} stl_merge;

static uint64_t stl_bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static size_t stl_hash3(const double *p)
{
    uint64_t h = stl_bits(p[0]) * UINT64_C(0x9E3779B97F4A7C15);
    h ^= stl_bits(p[1]) + UINT64_C(0xC2B2AE3D27D4EB4F) + (h << 6) + (h >> 2);
    h ^= stl_bits(p[2]) * UINT64_C(0x165667B19E3779F9) + (h << 6) + (h >> 2);
    h ^= h >> 33;
    h *= UINT64_C(0xFF51AFD7ED558CCD);
    h ^= h >> 33;
    return (size_t)h;
}

static int stl_merge_init(gr_ctx *ctx, stl_merge *mg, size_t expected)
{
    size_t i;
    memset(mg, 0, sizeof *mg);
    mg->ctx = ctx;
    mg->cap = 64;
    while (mg->cap < 2 * expected && mg->cap < ((size_t)1 << 40))
        mg->cap *= 2;
    mg->slot = (int32_t *)gr_alloc(ctx, mg->cap, sizeof *mg->slot);
    if (!mg->slot)
        return GR_ENOMEM;
    for (i = 0; i < mg->cap; i++)
        mg->slot[i] = -1;
    return GR_OK;
}

static void stl_merge_free(stl_merge *mg)
{
    gr_free(mg->ctx, mg->slot);
    gr_free(mg->ctx, mg->xyz);
    mg->slot = NULL;
    mg->xyz = NULL;
}

static int stl_merge_grow(stl_merge *mg)
{
    size_t cap = mg->cap * 2, i;
    int32_t *slot = (int32_t *)gr_alloc(mg->ctx, cap, sizeof *slot), k;
    if (!slot)
        return GR_ENOMEM;
    for (i = 0; i < cap; i++)
        slot[i] = -1;
    for (k = 0; k < mg->nnode; k++) {
        i = stl_hash3(mg->xyz + 3 * (size_t)k) & (cap - 1);
        while (slot[i] >= 0)
            i = (i + 1) & (cap - 1);
        slot[i] = k;
    }
    gr_free(mg->ctx, mg->slot);
    mg->slot = slot;
    mg->cap = cap;
    return GR_OK;
}

/* The node id of p (finite, -0.0 already folded), adding it if new. */
static int stl_merge_add(stl_merge *mg, const double *p, int32_t *id)
{
    size_t i;
    if ((size_t)mg->nnode + 1 > mg->cap / 2)
        GR_TRY(stl_merge_grow(mg));
    i = stl_hash3(p) & (mg->cap - 1);
    while (mg->slot[i] >= 0) {
        const double *q = mg->xyz + 3 * (size_t)mg->slot[i];
        if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) {
            *id = mg->slot[i];
            return GR_OK;
        }
        i = (i + 1) & (mg->cap - 1);
    }
    if (mg->nnode == INT32_MAX)
        return gr_error(mg->ctx, GR_ERANGE, "more than %d distinct vertices", (int)INT32_MAX);
    if ((size_t)mg->nnode == mg->cap_node) {
        size_t c = mg->cap_node ? 2 * mg->cap_node : 1024;
        GR_TRY(gr_realloc(mg->ctx, (void **)&mg->xyz, c, 3 * sizeof(double)));
        mg->cap_node = c;
    }
    memcpy(mg->xyz + 3 * (size_t)mg->nnode, p, 3 * sizeof(double));
    mg->slot[i] = mg->nnode;
    *id = mg->nnode++;
    return GR_OK;
}

/* Hand the merged nodes to the mesh (shrunk to fit). */
static void stl_merge_take(stl_merge *mg, gr_mesh *out)
{
    if (mg->nnode > 0 && (size_t)mg->nnode < mg->cap_node)
        (void)gr_realloc(mg->ctx, (void **)&mg->xyz, (size_t)mg->nnode, 3 * sizeof(double));
    out->nnode = mg->nnode;
    out->xyz = mg->xyz;
    mg->xyz = NULL;
    mg->nnode = 0;
}

/* ---- helpers ---- */

static int stl_lower(int c)
{
    return c >= 'A' && c <= 'Z' ? c + ('a' - 'A') : c;
}

static int stl_keyword_is(const char *tok, const char *kw)
{
    while (*tok && *kw && stl_lower((unsigned char)*tok) == *kw) {
        tok++;
        kw++;
    }
    return *tok == '\0' && *kw == '\0';
}

static int stl_space(int c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

/* Copy s[0..n) trimmed into a zone name; control characters become '_'. */
static void stl_copy_name(char *dst, const char *s, size_t n)
{
    size_t k = 0;
    while (n > 0 && stl_space((unsigned char)*s)) {
        s++;
        n--;
    }
    while (n > 0 && stl_space((unsigned char)s[n - 1]))
        n--;
    for (; k < n && k < GR_NAME_MAX - 1; k++) {
        unsigned char c = (unsigned char)s[k];
        dst[k] = (char)(c < 32 || c == 127 ? '_' : c);
    }
    dst[k] = '\0';
}

/* 1 if buf (after leading blanks) starts with the word "solid". */
static int stl_starts_solid(const char *buf, size_t len)
{
    size_t i = 0;
    const char *kw = "solid";
    if (len >= 3 && (unsigned char)buf[0] == 0xEF && (unsigned char)buf[1] == 0xBB &&
        (unsigned char)buf[2] == 0xBF)
        i = 3; /* UTF-8 byte-order mark */
    while (i < len && stl_space((unsigned char)buf[i]))
        i++;
    for (; *kw; kw++, i++)
        if (i >= len || stl_lower((unsigned char)buf[i]) != *kw)
            return 0;
    return i == len || stl_space((unsigned char)buf[i]);
}

/* 1 if the bytes after the 80-byte header hold no control character but
 * blanks and line ends: a text file (a binary STL's counts and floats
 * almost always have some). */
static int stl_looks_text(const unsigned char *u, size_t len)
{
    size_t i;
    for (i = 80; i < len; i++)
        if ((u[i] < 32 && u[i] != '\n' && u[i] != '\r' && u[i] != '\t' && u[i] != '\f' &&
             u[i] != '\v') ||
            u[i] == 127)
            return 0;
    return 1;
}

static uint32_t stl_le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* ---- binary reader ---- */

static int stl_read_binary(gr_ctx *ctx, const unsigned char *buf, size_t len, const char *name,
                           gr_mesh *out)
{
    uint32_t count = stl_le32(buf + 80);
    stl_merge mg;
    char zname[GR_NAME_MAX];
    size_t i;
    int k, c, rc;
    if (count > (uint32_t)(INT32_MAX / 3))
        return gr_error(ctx, GR_ERANGE, "%s: binary STL with %lu triangles: more than graft's %d",
                        name, (unsigned long)count, (int)(INT32_MAX / 3));
    /* the caller checked 84 + 50*count == len, so this allocation is bounded */
    out->ntri = (int32_t)count;
    out->tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)count + 1, sizeof(int32_t));
    out->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)count + 1, sizeof(int32_t));
    if (!out->tri || !out->tri_zone)
        return GR_ENOMEM;
    GR_TRY(stl_merge_init(ctx, &mg, (size_t)count / 2 + 16));
    for (i = 0; i < count; i++) {
        const unsigned char *f = buf + 84 + 50 * i;
        for (k = 0; k < 3; k++) {
            double p[3];
            int32_t id;
            for (c = 0; c < 3; c++) {
                uint32_t u = stl_le32(f + 12 + 12 * k + 4 * c);
                float x;
                memcpy(&x, &u, sizeof x);
                if (!isfinite(x)) {
                    stl_merge_free(&mg);
                    return gr_error(ctx, GR_EFORMAT,
                                    "%s: byte %lu: triangle %lu vertex %d has a non-finite "
                                    "coordinate",
                                    name, (unsigned long)(f + 12 + 12 * k + 4 * c - buf),
                                    (unsigned long)i + 1, k + 1);
                }
                p[c] = x == 0.0f ? 0.0 : (double)x;
            }
            rc = stl_merge_add(&mg, p, &id);
            if (rc != GR_OK) {
                stl_merge_free(&mg);
                gr_error_prefix(ctx, name);
                return rc;
            }
            out->tri[3 * i + (size_t)k] = id;
        }
        out->tri_zone[i] = 1;
    }
    stl_merge_take(&mg, out);
    stl_merge_free(&mg);
    /* zone name from a header that says "solid NAME" */
    strcpy(zname, "solid");
    if (len >= 6 && memcmp(buf, "solid", 5) == 0 && stl_space(buf[5])) {
        size_t n = 5;
        while (n < 80 && buf[n] != '\0' && buf[n] != '\n')
            n++;
        stl_copy_name(zname, (const char *)buf + 5, n - 5);
        if (!zname[0])
            strcpy(zname, "solid");
    }
    return gr_mesh_add_zone(ctx, out, 1, GR_BC_WALL, zname);
}

/* ---- ASCII reader ---- */

/* A number token for a normal: anything strtod takes, NaN and infinity too
 * (the normals are ignored, and dummy ones are common). */
static int stl_skip_number(gr_lex *lx, const char *what)
{
    char tok[128], *e;
    GR_TRY(gr_lex_token(lx, tok, sizeof tok, what));
    (void)strtod(tok, &e);
    if (e == tok || *e != '\0') {
        char msg[160];
        snprintf(msg, sizeof msg, "expected a number, found '%.40s', for", tok);
        return gr_lex_error(lx, GR_EFORMAT, msg, what);
    }
    return GR_OK;
}

static int stl_expect(gr_lex *lx, const char *kw)
{
    char tok[64], msg[160];
    GR_TRY(gr_lex_token(lx, tok, sizeof tok, kw));
    if (stl_keyword_is(tok, kw))
        return GR_OK;
    snprintf(msg, sizeof msg, "expected '%s', found '%.40s'", kw, tok);
    return gr_lex_error(lx, GR_EFORMAT, msg, NULL);
}

typedef struct stl_ascii {
    gr_lex lx;
    stl_merge mg;
    gr_vec tri, tag;
} stl_ascii;

/* One facet after its "facet" keyword. */
static int stl_ascii_facet(stl_ascii *a, int32_t tag)
{
    gr_lex *lx = &a->lx;
    char tok[64], msg[160];
    int32_t id[3];
    int nv = 0, c;
    long line = lx->line;
    GR_TRY(stl_expect(lx, "normal"));
    for (c = 0; c < 3; c++)
        GR_TRY(stl_skip_number(lx, "facet normal"));
    GR_TRY(stl_expect(lx, "outer"));
    GR_TRY(stl_expect(lx, "loop"));
    for (;;) {
        double p[3];
        GR_TRY(gr_lex_token(lx, tok, sizeof tok, "'vertex' or 'endloop'"));
        if (stl_keyword_is(tok, "endloop"))
            break;
        if (!stl_keyword_is(tok, "vertex")) {
            snprintf(msg, sizeof msg, "expected 'vertex' or 'endloop', found '%.40s'", tok);
            return gr_lex_error(lx, GR_EFORMAT, msg, NULL);
        }
        for (c = 0; c < 3; c++) {
            GR_TRY(gr_lex_f64(lx, &p[c], "vertex coordinate"));
            if (p[c] == 0.0)
                p[c] = 0.0; /* -0.0 merges with +0.0 */
        }
        if (nv < 3) {
            int rc = stl_merge_add(&a->mg, p, &id[nv]);
            if (rc != GR_OK) {
                char why[GR_MSG_MAX];
                snprintf(why, sizeof why, "%s", gr_ctx_message(lx->ctx));
                return gr_lex_error(lx, rc, "cannot store vertex:", why);
            }
        }
        nv++;
    }
    if (nv != 3) {
        snprintf(msg, sizeof msg, "facet starting on line %ld has %d vertices, need 3", line, nv);
        return gr_lex_error(lx, GR_EFORMAT, msg, NULL);
    }
    GR_TRY(stl_expect(lx, "endfacet"));
    if (a->tag.n >= (size_t)INT32_MAX / 3)
        return gr_lex_error(lx, GR_ERANGE, "too many triangles", NULL);
    GR_TRY(gr_vec_append(lx->ctx, &a->tri, id, 3));
    return gr_vec_push_i32(lx->ctx, &a->tag, tag);
}

static int stl_ascii_solids(stl_ascii *a, gr_mesh *out)
{
    gr_lex *lx = &a->lx;
    char tok[64], msg[160], zname[GR_NAME_MAX];
    int32_t tag = 0;
    if (lx->end - lx->p >= 3 && (unsigned char)lx->p[0] == 0xEF)
        lx->p += 3; /* byte-order mark, checked by stl_starts_solid */
    while (gr_lex_skip(lx)) {
        const char *s;
        GR_TRY(stl_expect(lx, "solid"));
        s = lx->p;
        while (lx->p < lx->end && *lx->p != '\n')
            lx->p++;
        stl_copy_name(zname, s, (size_t)(lx->p - s));
        if (tag == INT32_MAX)
            return gr_lex_error(lx, GR_ERANGE, "too many solids", NULL);
        tag++;
        if (!zname[0])
            snprintf(zname, sizeof zname, "solid%d", (int)tag);
        GR_TRY(gr_mesh_add_zone(lx->ctx, out, tag, GR_BC_WALL, zname));
        for (;;) {
            GR_TRY(gr_lex_token(lx, tok, sizeof tok, "'facet' or 'endsolid'"));
            if (stl_keyword_is(tok, "facet")) {
                GR_TRY(stl_ascii_facet(a, tag));
                continue;
            }
            if (stl_keyword_is(tok, "endsolid"))
                break;
            snprintf(msg, sizeof msg, "expected 'facet' or 'endsolid', found '%.40s'", tok);
            return gr_lex_error(lx, GR_EFORMAT, msg, NULL);
        }
        gr_lex_next_line(lx); /* the name after endsolid is not checked */
    }
    return GR_OK;
}

static int stl_read_ascii(gr_ctx *ctx, const char *buf, size_t len, const char *name,
                          gr_mesh *out)
{
    stl_ascii a;
    int rc;
    gr_lex_init(&a.lx, ctx, name, buf, len);
    gr_vec_init(&a.tri, sizeof(int32_t));
    gr_vec_init(&a.tag, sizeof(int32_t));
    rc = stl_merge_init(ctx, &a.mg, len / 200 + 16);
    if (rc == GR_OK)
        rc = stl_ascii_solids(&a, out);
    if (rc == GR_OK) {
        out->ntri = (int32_t)a.tag.n;
        out->tri = (int32_t *)gr_vec_take(ctx, &a.tri);
        out->tri_zone = (int32_t *)gr_vec_take(ctx, &a.tag);
        stl_merge_take(&a.mg, out);
    }
    gr_vec_free(ctx, &a.tri);
    gr_vec_free(ctx, &a.tag);
    stl_merge_free(&a.mg);
    return rc;
}

int gr_stl_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{
    const unsigned char *u = (const unsigned char *)buf;
    uint64_t want = 0;
    int rc;
    if (len >= 84) {
        want = 84 + 50 * (uint64_t)stl_le32(u + 80);
        if (want == (uint64_t)len)
            return stl_read_binary(ctx, u, len, name, out);
    }
    if (stl_starts_solid(buf, len)) {
        rc = stl_read_ascii(ctx, buf, len, name, out);
        if (rc != GR_OK && len >= 84 && !stl_looks_text(u, len)) {
            char msg[GR_MSG_MAX];
            snprintf(msg, sizeof msg, "%s (nor is it binary STL: its count says %llu bytes, "
                     "the file has %llu)", gr_ctx_message(ctx), (unsigned long long)want,
                     (unsigned long long)len);
            gr_error(ctx, rc, "%s", msg);
        }
        return rc;
    }
    if (len < 84)
        return gr_error(ctx, GR_EFORMAT,
                        "%s: truncated binary STL: %llu bytes, the header and count alone take 84",
                        name, (unsigned long long)len);
    return gr_error(ctx, GR_EFORMAT,
                    "%s: binary STL size mismatch: %lu triangles need 84 + 50*%lu = %llu bytes, "
                    "the file has %llu",
                    name, (unsigned long)stl_le32(u + 80), (unsigned long)stl_le32(u + 80),
                    (unsigned long long)want, (unsigned long long)len);
}

/* ---- writer ---- */

/* Faces to write, in zone order: triangles, then quads split in two. */
typedef struct stl_out {
    int64_t nface;      /* ntri + 2*nquad */
    int32_t nz;         /* distinct tags */
    int32_t *ztag;      /* nz sorted tags */
    int64_t *zstart;    /* nz+1 offsets into order */
    int64_t *order;     /* face ids sorted by zone (stable) */
} stl_out;

static int stl_cmp_i32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return x < y ? -1 : x > y;
}

static int32_t stl_face_tag(const gr_mesh *m, int64_t f)
{
    if (f < m->ntri)
        return m->tri_zone ? m->tri_zone[f] : 0;
    f = (f - m->ntri) / 2;
    return m->quad_zone ? m->quad_zone[f] : 0;
}

static void stl_face_nodes(const gr_mesh *m, int64_t f, int32_t v[3])
{
    if (f < m->ntri) {
        v[0] = m->tri[3 * f];
        v[1] = m->tri[3 * f + 1];
        v[2] = m->tri[3 * f + 2];
    } else {
        const int32_t *q = m->quad + 4 * ((f - m->ntri) / 2);
        int second = (int)((f - m->ntri) % 2);
        v[0] = q[0];
        v[1] = q[second ? 2 : 1];
        v[2] = q[second ? 3 : 2];
    }
}

static int32_t stl_zone_index(const stl_out *s, int32_t tag)
{
    int32_t lo = 0, hi = s->nz - 1;
    while (lo < hi) {
        int32_t mid = lo + (hi - lo) / 2;
        if (s->ztag[mid] < tag)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static void stl_out_free(gr_ctx *ctx, stl_out *s)
{
    gr_free(ctx, s->ztag);
    gr_free(ctx, s->zstart);
    gr_free(ctx, s->order);
    memset(s, 0, sizeof *s);
}

static int stl_out_build(gr_ctx *ctx, const gr_mesh *m, stl_out *s)
{
    int64_t f, i;
    int32_t *tags;
    memset(s, 0, sizeof *s);
    s->nface = (int64_t)m->ntri + 2 * (int64_t)m->nquad;
    tags = (int32_t *)gr_alloc(ctx, (size_t)s->nface + 1, sizeof *tags);
    s->order = (int64_t *)gr_alloc(ctx, (size_t)s->nface + 1, sizeof *s->order);
    if (!tags || !s->order) {
        gr_free(ctx, tags);
        stl_out_free(ctx, s);
        return GR_ENOMEM;
    }
    for (f = 0; f < s->nface; f++)
        tags[f] = stl_face_tag(m, f);
    qsort(tags, (size_t)s->nface, sizeof *tags, stl_cmp_i32);
    for (f = 0; f < s->nface; f++)
        if (f == 0 || tags[f] != tags[s->nz - 1])
            tags[s->nz++] = tags[f];
    s->ztag = tags;
    s->zstart = (int64_t *)gr_calloc(ctx, (size_t)s->nz + 1, sizeof *s->zstart);
    if (!s->zstart) {
        stl_out_free(ctx, s);
        return GR_ENOMEM;
    }
    for (f = 0; f < s->nface; f++)
        s->zstart[stl_zone_index(s, stl_face_tag(m, f)) + 1]++;
    for (i = 0; i < s->nz; i++)
        s->zstart[i + 1] += s->zstart[i];
    for (f = 0; f < s->nface; f++)
        s->order[s->zstart[stl_zone_index(s, stl_face_tag(m, f))]++] = f;
    for (i = s->nz; i > 0; i--) /* back to start offsets */
        s->zstart[i] = s->zstart[i - 1];
    s->zstart[0] = 0;
    return GR_OK;
}

static void stl_normal(const gr_mesh *m, const int32_t v[3], double nrm[3])
{
    const double *a = m->xyz + 3 * (size_t)v[0], *b = m->xyz + 3 * (size_t)v[1],
                 *c = m->xyz + 3 * (size_t)v[2];
    double u[3], w[3], len;
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        w[k] = c[k] - a[k];
    }
    nrm[0] = u[1] * w[2] - u[2] * w[1];
    nrm[1] = u[2] * w[0] - u[0] * w[2];
    nrm[2] = u[0] * w[1] - u[1] * w[0];
    len = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    for (k = 0; k < 3; k++)
        nrm[k] = len > 0 && isfinite(len) ? nrm[k] / len : 0.0;
}

static int stl_check_mesh(gr_ctx *ctx, const gr_mesh *m)
{
    int64_t i;
    if (m->ntri < 0 || m->nquad < 0 || m->nnode < 0)
        return gr_error(ctx, GR_EINVAL, "negative count");
    if ((m->ntri > 0 && !m->tri) || (m->nquad > 0 && !m->quad) || (m->nnode > 0 && !m->xyz))
        return gr_error(ctx, GR_EINVAL, "counts without arrays");
    for (i = 0; i < 3 * (int64_t)m->ntri; i++)
        if (m->tri[i] < 0 || m->tri[i] >= m->nnode)
            return gr_error(ctx, GR_ERANGE, "triangle %lld has node %lld outside [1, %d]",
                            (long long)(i / 3) + 1, (long long)m->tri[i] + 1, (int)m->nnode);
    for (i = 0; i < 4 * (int64_t)m->nquad; i++)
        if (m->quad[i] < 0 || m->quad[i] >= m->nnode)
            return gr_error(ctx, GR_ERANGE, "quad %lld has node %lld outside [1, %d]",
                            (long long)(i / 4) + 1, (long long)m->quad[i] + 1, (int)m->nnode);
    return GR_OK;
}

static void stl_put_f32(unsigned char *p, double x)
{
    float f = (float)x;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    p[0] = (unsigned char)(u & 0xFF);
    p[1] = (unsigned char)(u >> 8 & 0xFF);
    p[2] = (unsigned char)(u >> 16 & 0xFF);
    p[3] = (unsigned char)(u >> 24 & 0xFF);
}

static const char *stl_zone_name(const gr_mesh *m, int32_t tag, char *buf)
{
    const gr_zone *z = gr_mesh_zone(m, tag);
    if (z && z->name[0]) {
        stl_copy_name(buf, z->name, strlen(z->name));
        if (buf[0])
            return buf;
    }
    snprintf(buf, GR_NAME_MAX, "zone%d", (int)tag);
    return buf;
}

static int stl_write_binary(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const stl_out *s)
{
    enum { STL_BLOCK = 4096 };
    unsigned char head[84], *blk;
    char zname[GR_NAME_MAX];
    int64_t i, nb = 0;
    int32_t k;
    if (s->nface > (int64_t)UINT32_MAX)
        return gr_error(ctx, GR_ERANGE, "%lld facets do not fit binary STL's 32-bit count",
                        (long long)s->nface);
    for (i = 0; i < 3 * (int64_t)m->nnode; i++)
        if (fabs(m->xyz[i]) > (double)FLT_MAX || m->xyz[i] != m->xyz[i])
            return gr_error(ctx, GR_ERANGE,
                            "node %lld coordinate %g does not fit binary STL's 32-bit floats",
                            (long long)(i / 3) + 1, m->xyz[i]);
    memset(head, 0, sizeof head);
    /* "solid NAME" lets our reader restore the zone name; the size check
     * keeps such headers from being mistaken for ASCII */
    snprintf((char *)head, 80, "solid %s",
             s->nz > 0 ? stl_zone_name(m, s->ztag[0], zname) : "graft");
    head[80] = (unsigned char)(s->nface & 0xFF);
    head[81] = (unsigned char)(s->nface >> 8 & 0xFF);
    head[82] = (unsigned char)(s->nface >> 16 & 0xFF);
    head[83] = (unsigned char)(s->nface >> 24 & 0xFF);
    gr_wfile_write(w, head, sizeof head);
    blk = (unsigned char *)gr_alloc(ctx, STL_BLOCK, 50);
    if (!blk)
        return GR_ENOMEM;
    for (i = 0; i < s->nface; i++) {
        unsigned char *f = blk + 50 * nb;
        int32_t v[3];
        double nrm[3];
        stl_face_nodes(m, s->order[i], v);
        stl_normal(m, v, nrm);
        for (k = 0; k < 3; k++) {
            int c;
            stl_put_f32(f + 4 * k, nrm[k]);
            for (c = 0; c < 3; c++)
                stl_put_f32(f + 12 + 12 * k + 4 * c, m->xyz[3 * (size_t)v[k] + (size_t)c]);
        }
        f[48] = f[49] = 0;
        if (++nb == STL_BLOCK) {
            gr_wfile_write(w, blk, 50 * (size_t)nb);
            nb = 0;
        }
    }
    gr_wfile_write(w, blk, 50 * (size_t)nb);
    gr_free(ctx, blk);
    return GR_OK;
}

static void stl_write_ascii(gr_wfile *w, const gr_mesh *m, const stl_out *s)
{
    char zname[GR_NAME_MAX], num[3][40];
    int32_t z;
    int64_t i;
    int k, c;
    for (z = 0; z < s->nz; z++) {
        stl_zone_name(m, s->ztag[z], zname);
        gr_wfile_printf(w, "solid %s\n", zname);
        for (i = s->zstart[z]; i < s->zstart[z + 1]; i++) {
            int32_t v[3];
            double nrm[3];
            stl_face_nodes(m, s->order[i], v);
            stl_normal(m, v, nrm);
            gr_wfile_printf(w, "  facet normal %.9g %.9g %.9g\n    outer loop\n", nrm[0],
                            nrm[1], nrm[2]);
            for (k = 0; k < 3; k++) {
                for (c = 0; c < 3; c++)
                    gr_fmt_double(num[c], sizeof num[c], m->xyz[3 * (size_t)v[k] + (size_t)c]);
                gr_wfile_printf(w, "      vertex %s %s %s\n", num[0], num[1], num[2]);
            }
            gr_wfile_puts(w, "    endloop\n  endfacet\n");
        }
        gr_wfile_printf(w, "endsolid %s\n", zname);
    }
    if (s->nz == 0)
        gr_wfile_puts(w, "solid graft\nendsolid graft\n");
}

int gr_stl_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{
    stl_out s;
    int binary, rc = GR_OK;
    GR_TRY(stl_check_mesh(ctx, m));
    GR_TRY(stl_out_build(ctx, m, &s));
    binary = o && o->binary == 1 ? 1 : o && o->binary == -1 ? 0 : s.nz <= 1;
    if (binary)
        rc = stl_write_binary(ctx, w, m, &s);
    else
        stl_write_ascii(w, m, &s);
    stl_out_free(ctx, &s);
    return rc;
}
