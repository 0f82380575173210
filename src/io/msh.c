/* msh.c - Gmsh MSH files: read 2.2 ASCII, 4.1 ASCII and 4.1 binary
 * (either byte order); write 2.2 ASCII, 4.1 ASCII and 4.1 binary.  Layout
 * after the Gmsh reference manual, section "MSH file format".
 *
 * What is read: $PhysicalNames of dimension 2 become zones (type guessed
 * from the name, gr_fgn_guess_bc); triangles (type 2) and quads (3) are
 * boundary faces whose zone tag is their physical tag (2.2: the first
 * element tag; 4.1: the first physical tag of their surface entity in
 * $Entities), or the elementary/entity tag when they have none;
 * tetrahedra (4), hexahedra (5), prisms (6) and pyramids (7) are the
 * volume; points (15) and lines (1) are skipped; any other type is an
 * error.  Node tags may be sparse and in any order (mapped to 0-based
 * indices).  Unknown sections are skipped.
 *
 * Node order: Gmsh's tetrahedron, hexahedron and prism are UGRID's; the
 * pyramid is VTK's (foreign.h).  Written faces point out of the domain
 * (graft's point in); on read each face is oriented from the element it
 * bounds, and wholly mirrored elements are re-ordered (foreign.c).
 *
 * What is written: one physical group and one surface entity per zone
 * (zone tags must be positive), plus a volume physical group "fluid"
 * (tag = largest zone tag + 1) over one volume entity holding every node
 * and volume element, so that gmsh and OpenFOAM's gmshToFoam see named
 * patches and a cell zone.  Binary sections are written in the host's
 * byte order with bulk copies; the binary reader converts tags in one
 * pass over each block. */
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "io/foreign.h"
#include "io/formats.h"
#include "mesh/mesh.h"

/* ===================================================================== */
/* reader                                                                 */
/* ===================================================================== */

typedef struct msh_surf {
    int64_t tag;
    int32_t phys; /* first physical tag, or the entity tag if none */
} msh_surf;

typedef struct msh_reader {
    gr_ctx *ctx;
    const char *name;
    const unsigned char *base, *end;
    gr_lex lx;
    int version; /* 22 (2.x) or 41 */
    int binary, swap;
    gr_mesh *m;
    int have_nodes, have_elems;
    /* node tags -> indices */
    int64_t *ntag;      /* nnode tags in file order; NULL while tag = index + 1 */
    int identity;       /* no ntag: tag = index + 1 */
    int64_t dense_lo;
    int32_t *dense;     /* dense[tag - dense_lo], -1 = none */
    size_t ndense;
    int32_t *sorted;    /* indices sorted by tag (sparse case) */
    gr_vec surf;        /* msh_surf, sorted by tag after $Entities */
    gr_vec conn[4];     /* int32 per kind, Gmsh order */
    gr_vec tri, tri_zone, quad, quad_zone;
} msh_reader;

/* Element types this reader knows: nodes per element, and what they are. */
enum { MSH_SKIP = -2, MSH_FACE = -1 };
static int msh_type_info(int64_t type, int *nv, int *kind)
{
    switch (type) {
    case 15: *nv = 1; *kind = MSH_SKIP; return 1;
    case 1: *nv = 2; *kind = MSH_SKIP; return 1;
    case 2: *nv = 3; *kind = MSH_FACE; return 1;
    case 3: *nv = 4; *kind = MSH_FACE; return 1;
    case 4: *nv = 4; *kind = GR_TET; return 1;
    case 5: *nv = 8; *kind = GR_HEX; return 1;
    case 6: *nv = 6; *kind = GR_PRI; return 1;
    case 7: *nv = 5; *kind = GR_PYR; return 1;
    default: return 0;
    }
}

static int msh_bad_type(msh_reader *r, int64_t type, size_t at)
{
    const char *what = type >= 8 && type <= 14 ? " (second-order elements are not supported)" : "";
    if (r->binary)
        return gr_error(r->ctx, GR_EUNSUPPORTED,
                        "%s: byte %zu: element type %lld not supported%s; expected 1, 2, 3, 4, "
                        "5, 6, 7 or 15", r->name, at, (long long)type, what);
    return gr_error(r->ctx, GR_EUNSUPPORTED,
                    "%s:%ld: element type %lld not supported%s; expected 1, 2, 3, 4, 5, 6, 7 or 15",
                    r->name, r->lx.line, (long long)type, what);
}

static size_t msh_off(const msh_reader *r, const void *p)
{
    return (size_t)((const unsigned char *)p - r->base);
}

/* An error at the lexer's place: line for text files, byte for binary. */
static int msh_err(msh_reader *r, int code, const char *msg, const char *what)
{
    if (r->binary)
        return gr_error(r->ctx, code, "%s: byte %zu: %s%s%s", r->name, msh_off(r, r->lx.p), msg,
                        what ? " " : "", what ? what : "");
    return gr_lex_error(&r->lx, code, msg, what);
}

static int msh_expect(msh_reader *r, const char *tok)
{
    char t[64];
    int rc = gr_lex_token(&r->lx, t, sizeof t, tok);
    if (rc != GR_OK)
        return rc;
    if (strcmp(t, tok) != 0) {
        char msg[128];
        snprintf(msg, sizeof msg, "expected %s, found '%.40s'", tok, t);
        return msh_err(r, GR_EFORMAT, msg, NULL);
    }
    return GR_OK;
}

/* ---- node tag map ---- */

static int msh_build_map(msh_reader *r)
{
    int64_t n = r->m->nnode, i, lo, hi;
    r->identity = r->ntag == NULL;
    if (r->identity || n == 0)
        return GR_OK;
    lo = hi = r->ntag[0];
    for (i = 1; i < n; i++) {
        if (r->ntag[i] < lo) lo = r->ntag[i];
        if (r->ntag[i] > hi) hi = r->ntag[i];
    }
    if (hi - lo < 2 * n + 1024) {
        r->dense_lo = lo;
        r->ndense = (size_t)(hi - lo) + 1;
        r->dense = (int32_t *)gr_alloc(r->ctx, r->ndense, sizeof *r->dense);
        if (!r->dense)
            return GR_ENOMEM;
        memset(r->dense, 0xff, r->ndense * sizeof *r->dense);
        for (i = 0; i < n; i++) {
            int32_t *d = &r->dense[r->ntag[i] - lo];
            if (*d >= 0)
                return gr_error(r->ctx, GR_EFORMAT, "%s: node tag %lld defined twice", r->name,
                                (long long)r->ntag[i]);
            *d = (int32_t)i;
        }
        return GR_OK;
    }
    /* sparse tags: indices sorted by tag (a merge sort: qsort has no
     * context pointer), then binary search */
    r->sorted = (int32_t *)gr_alloc(r->ctx, (size_t)n, sizeof *r->sorted);
    if (!r->sorted)
        return GR_ENOMEM;
    {
        int32_t *tmp = (int32_t *)gr_alloc(r->ctx, (size_t)n, sizeof *tmp);
        int64_t w;
        if (!tmp)
            return GR_ENOMEM;
        for (i = 0; i < n; i++)
            r->sorted[i] = (int32_t)i;
        for (w = 1; w < n; w *= 2) { /* bottom-up merge sort, stable */
            int64_t s;
            for (s = 0; s < n; s += 2 * w) {
                int64_t a = s, am = s + w < n ? s + w : n, b = am, bm = s + 2 * w < n ? s + 2 * w : n,
                        k = s;
                while (a < am && b < bm)
                    tmp[k++] = r->ntag[r->sorted[b]] < r->ntag[r->sorted[a]] ? r->sorted[b++]
                                                                             : r->sorted[a++];
                while (a < am)
                    tmp[k++] = r->sorted[a++];
                while (b < bm)
                    tmp[k++] = r->sorted[b++];
            }
            memcpy(r->sorted, tmp, (size_t)n * sizeof *tmp);
        }
        gr_free(r->ctx, tmp);
    }
    for (i = 1; i < n; i++)
        if (r->ntag[r->sorted[i]] == r->ntag[r->sorted[i - 1]])
            return gr_error(r->ctx, GR_EFORMAT, "%s: node tag %lld defined twice", r->name,
                            (long long)r->ntag[r->sorted[i]]);
    return GR_OK;
}

/* Index of a node tag, or -1. */
static int32_t msh_map(const msh_reader *r, int64_t tag)
{
    int64_t lo, hi;
    if (r->identity)
        return (uint64_t)tag - 1 < (uint64_t)r->m->nnode ? (int32_t)(tag - 1) : -1;
    if (r->dense)
        return (uint64_t)(tag - r->dense_lo) < r->ndense ? r->dense[tag - r->dense_lo] : -1;
    lo = 0;
    hi = (int64_t)r->m->nnode - 1;
    while (lo <= hi) {
        int64_t mid = lo + (hi - lo) / 2, t = r->ntag[r->sorted[mid]];
        if (t == tag)
            return r->sorted[mid];
        if (t < tag)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

static int msh_bad_node(msh_reader *r, int64_t tag, size_t at)
{
    if (r->binary)
        return gr_error(r->ctx, GR_ERANGE, "%s: byte %zu: element refers to node tag %lld, "
                                           "which $Nodes does not define",
                        r->name, at, (long long)tag);
    return gr_error(r->ctx, GR_ERANGE,
                    "%s:%ld: element refers to node tag %lld, which $Nodes does not define",
                    r->name, r->lx.line, (long long)tag);
}

/* ---- zones from physical tags ---- */

static int32_t msh_surf_phys(const msh_reader *r, int64_t tag)
{
    const msh_surf *s = (const msh_surf *)r->surf.data;
    size_t lo = 0, hi = r->surf.n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (s[mid].tag == tag)
            return s[mid].phys;
        if (s[mid].tag < tag)
            lo = mid + 1;
        else
            hi = mid;
    }
    return (int32_t)tag; /* no entity record: the entity tag names the zone */
}

static int msh_surf_cmp(const void *a, const void *b)
{
    int64_t x = ((const msh_surf *)a)->tag, y = ((const msh_surf *)b)->tag;
    return x < y ? -1 : x > y;
}

/* ---- binary helpers ---- */

static uint64_t msh_u64(const msh_reader *r, const unsigned char *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    if (r->swap) {
        v = ((v & 0x00000000000000ffULL) << 56) | ((v & 0x000000000000ff00ULL) << 40) |
            ((v & 0x0000000000ff0000ULL) << 24) | ((v & 0x00000000ff000000ULL) << 8) |
            ((v & 0x000000ff00000000ULL) >> 8) | ((v & 0x0000ff0000000000ULL) >> 24) |
            ((v & 0x00ff000000000000ULL) >> 40) | ((v & 0xff00000000000000ULL) >> 56);
    }
    return v;
}

/* A size_t count from the binary cursor, at most hi. */
static int msh_bin_count(msh_reader *r, gr_bin *b, uint64_t hi, int64_t *out, const char *what)
{
    const unsigned char *at = b->p;
    uint64_t v;
    GR_TRY(gr_bin_skip(b, 8, what));
    v = msh_u64(r, at);
    if (v > hi)
        return gr_error(r->ctx, GR_ERANGE, "%s: byte %zu: %s %llu exceeds %llu", r->name,
                        msh_off(r, at), what, (unsigned long long)v, (unsigned long long)hi);
    *out = (int64_t)v;
    return GR_OK;
}

static int msh_bin_int(gr_bin *b, int32_t *v, const char *what)
{
    return gr_bin_i32(b, v, what);
}

/* Start a binary section at the line after the lexer's position. */
static void msh_bin_begin(msh_reader *r, gr_bin *b)
{
    gr_lex_next_line(&r->lx);
    gr_bin_init(b, r->ctx, r->name, r->lx.p, (size_t)(r->lx.end - r->lx.p), 0);
    b->base = r->base; /* byte offsets from the start of the file */
    b->big = r->swap ? gr_host_little() : !gr_host_little();
}

static void msh_bin_end(msh_reader *r, const gr_bin *b)
{
    r->lx.p = (const char *)b->p;
}

/* ---- $MeshFormat ---- */

static int msh_read_format(msh_reader *r)
{
    char ver[32];
    int64_t ftype, dsize;
    double v;
    char *e;
    GR_TRY(gr_lex_token(&r->lx, ver, sizeof ver, "MSH version"));
    v = strtod(ver, &e);
    if (e == ver || *e)
        return gr_lex_error(&r->lx, GR_EFORMAT, "bad MSH version", ver);
    GR_TRY(gr_lex_int_range(&r->lx, 0, 1, &ftype, "file type (0 ASCII, 1 binary)"));
    GR_TRY(gr_lex_i64(&r->lx, &dsize, "data size"));
    if (v >= 2.0 && v < 2.25)
        r->version = 22;
    else if (v > 4.05 && v < 4.15)
        r->version = 41;
    else
        return gr_lex_error(&r->lx, GR_EUNSUPPORTED,
                            "MSH version not supported (read: 2.2 ASCII, 4.1 ASCII or binary):",
                            ver);
    if (ftype == 1 && r->version == 22)
        return gr_lex_error(&r->lx, GR_EUNSUPPORTED, "binary MSH 2.2 is not supported;",
                            "save as 4.1 binary or 2.2 ASCII");
    if (ftype == 1 && dsize != 8)
        return gr_lex_error(&r->lx, GR_EUNSUPPORTED, "binary MSH with data size other than 8",
                            NULL);
    if (ftype == 1) {
        gr_bin b;
        int32_t one;
        msh_bin_begin(r, &b);
        b.big = !gr_host_little(); /* host order first */
        GR_TRY(gr_bin_i32(&b, &one, "the byte-order word"));
        if (one == 1)
            r->swap = 0;
        else if (one == 0x01000000)
            r->swap = 1;
        else
            return gr_error(r->ctx, GR_EFORMAT, "%s: byte %zu: byte-order word is %d, not 1",
                            r->name, msh_off(r, b.p) - 4, (int)one);
        r->binary = 1;
        msh_bin_end(r, &b);
    }
    return msh_expect(r, "$EndMeshFormat");
}

/* ---- $PhysicalNames ---- */

static int msh_read_names(msh_reader *r)
{
    int64_t n, i;
    GR_TRY(gr_lex_int_range(&r->lx, 0, (int64_t)(r->lx.end - r->lx.p) / 6 + 1, &n,
                            "number of physical names"));
    for (i = 0; i < n; i++) {
        int64_t dim, tag;
        char nm[GR_NAME_MAX];
        size_t k = 0;
        GR_TRY(gr_lex_int_range(&r->lx, 0, 3, &dim, "physical dimension"));
        GR_TRY(gr_lex_int_range(&r->lx, INT32_MIN, INT32_MAX, &tag, "physical tag"));
        if (gr_lex_at_eol(&r->lx) || *r->lx.p != '"')
            return msh_err(r, GR_EFORMAT, "expected a quoted physical name", NULL);
        r->lx.p++;
        while (r->lx.p < r->lx.end && *r->lx.p != '"' && *r->lx.p != '\n') {
            if (k + 1 < sizeof nm)
                nm[k++] = *r->lx.p;
            r->lx.p++;
        }
        nm[k] = '\0';
        if (r->lx.p >= r->lx.end || *r->lx.p != '"')
            return msh_err(r, GR_EFORMAT, "unterminated physical name", NULL);
        r->lx.p++;
        if (dim != 2)
            continue;
        if (gr_mesh_zone(r->m, (int32_t)tag))
            return msh_err(r, GR_EFORMAT, "physical surface tag given twice in $PhysicalNames",
                           NULL);
        GR_TRY(gr_mesh_add_zone(r->ctx, r->m, (int32_t)tag, gr_fgn_guess_bc(nm), nm));
    }
    return msh_expect(r, "$EndPhysicalNames");
}

/* ---- $Entities (4.1) ---- */

static int msh_add_surf(msh_reader *r, int64_t tag, int64_t nphys, int32_t first)
{
    msh_surf s;
    s.tag = tag;
    s.phys = nphys > 0 ? first : (int32_t)tag;
    return gr_vec_push(r->ctx, &r->surf, &s);
}

static int msh_entities_ascii(msh_reader *r)
{
    int64_t cnt[4], d, i, j, k, left = (int64_t)(r->lx.end - r->lx.p);
    for (d = 0; d < 4; d++)
        GR_TRY(gr_lex_int_range(&r->lx, 0, left / 8 + 1, &cnt[d], "number of entities"));
    for (d = 0; d < 4; d++)
        for (i = 0; i < cnt[d]; i++) {
            int64_t tag, nphys, nb, first = 0, t;
            double x;
            GR_TRY(gr_lex_int_range(&r->lx, INT32_MIN, INT32_MAX, &tag, "entity tag"));
            for (k = 0; k < (d == 0 ? 3 : 6); k++)
                GR_TRY(gr_lex_f64(&r->lx, &x, "entity bounding box"));
            GR_TRY(gr_lex_int_range(&r->lx, 0, left / 2 + 1, &nphys, "number of physical tags"));
            for (j = 0; j < nphys; j++) {
                GR_TRY(gr_lex_int_range(&r->lx, INT32_MIN, INT32_MAX, &t, "physical tag"));
                if (j == 0)
                    first = t;
            }
            if (d > 0) {
                GR_TRY(gr_lex_int_range(&r->lx, 0, left / 2 + 1, &nb, "number of bounding entities"));
                for (j = 0; j < nb; j++)
                    GR_TRY(gr_lex_int_range(&r->lx, INT32_MIN, INT32_MAX, &t, "bounding entity"));
            }
            if (d == 2)
                GR_TRY(msh_add_surf(r, tag, nphys, (int32_t)first));
        }
    return GR_OK;
}

static int msh_entities_binary(msh_reader *r)
{
    gr_bin b;
    int64_t cnt[4], d, i, j;
    msh_bin_begin(r, &b);
    for (d = 0; d < 4; d++)
        GR_TRY(msh_bin_count(r, &b, gr_bin_left(&b) / 36, &cnt[d], "number of entities"));
    for (d = 0; d < 4; d++)
        for (i = 0; i < cnt[d]; i++) {
            int32_t tag, t, first = 0;
            int64_t nphys, nb;
            GR_TRY(msh_bin_int(&b, &tag, "entity tag"));
            GR_TRY(gr_bin_skip(&b, d == 0 ? 24 : 48, "entity bounding box"));
            GR_TRY(msh_bin_count(r, &b, gr_bin_left(&b) / 4, &nphys, "number of physical tags"));
            for (j = 0; j < nphys; j++) {
                GR_TRY(msh_bin_int(&b, &t, "physical tag"));
                if (j == 0)
                    first = t;
            }
            if (d > 0) {
                GR_TRY(msh_bin_count(r, &b, gr_bin_left(&b) / 4, &nb,
                                     "number of bounding entities"));
                GR_TRY(gr_bin_skip(&b, (size_t)nb * 4, "bounding entities"));
            }
            if (d == 2)
                GR_TRY(msh_add_surf(r, tag, nphys, first));
        }
    msh_bin_end(r, &b);
    return GR_OK;
}

static int msh_read_entities(msh_reader *r)
{
    msh_surf *s;
    size_t i;
    if (r->version != 41)
        return msh_err(r, GR_EFORMAT, "$Entities in an MSH 2 file", NULL);
    if (r->surf.n)
        return msh_err(r, GR_EFORMAT, "$Entities given twice", NULL);
    GR_TRY(r->binary ? msh_entities_binary(r) : msh_entities_ascii(r));
    s = (msh_surf *)r->surf.data;
    if (r->surf.n)
        qsort(s, r->surf.n, sizeof *s, msh_surf_cmp);
    for (i = 1; i < r->surf.n; i++)
        if (s[i].tag == s[i - 1].tag)
            return gr_error(r->ctx, GR_EFORMAT, "%s: surface entity %lld defined twice", r->name,
                            (long long)s[i].tag);
    return msh_expect(r, "$EndEntities");
}

/* ---- $Nodes ---- */

static int msh_alloc_nodes(msh_reader *r, int64_t n)
{
    r->m->xyz = (double *)gr_alloc(r->ctx, (size_t)n * 3 + 1, sizeof(double));
    if (!r->m->xyz)
        return GR_ENOMEM;
    r->m->nnode = (int32_t)n;
    return GR_OK;
}

/* Record the tag of node idx; the table is made only once a tag differs
 * from idx + 1 (big files from Gmsh and graft number nodes 1..n). */
static int msh_put_tag(msh_reader *r, int64_t idx, int64_t tag)
{
    int64_t j;
    if (!r->ntag) {
        if (tag == idx + 1)
            return GR_OK;
        r->ntag = (int64_t *)gr_alloc(r->ctx, (size_t)r->m->nnode + 1, sizeof *r->ntag);
        if (!r->ntag)
            return GR_ENOMEM;
        for (j = 0; j < idx; j++)
            r->ntag[j] = j + 1;
    }
    r->ntag[idx] = tag;
    return GR_OK;
}

static int msh_xyz_ascii(msh_reader *r, int64_t i, int nextra)
{
    int k;
    double x;
    for (k = 0; k < 3; k++)
        GR_TRY(gr_lex_f64(&r->lx, &r->m->xyz[3 * i + k], "node coordinate"));
    for (k = 0; k < nextra; k++)
        GR_TRY(gr_lex_f64(&r->lx, &x, "parametric coordinate"));
    return GR_OK;
}

static int msh_nodes22(msh_reader *r)
{
    int64_t n, i;
    GR_TRY(gr_lex_int_range(&r->lx, 0, (int64_t)(r->lx.end - r->lx.p) / 8 + 1, &n,
                            "number of nodes"));
    if (n > INT32_MAX)
        return msh_err(r, GR_ERANGE, "too many nodes", NULL);
    GR_TRY(msh_alloc_nodes(r, n));
    for (i = 0; i < n; i++) {
        int64_t t;
        GR_TRY(gr_lex_int_range(&r->lx, 1, INT64_MAX, &t, "node tag"));
        GR_TRY(msh_put_tag(r, i, t));
        GR_TRY(msh_xyz_ascii(r, i, 0));
    }
    return GR_OK;
}

static int msh_nodes41_ascii(msh_reader *r)
{
    int64_t nb, n, lo, hi, b, done = 0, left = (int64_t)(r->lx.end - r->lx.p);
    GR_TRY(gr_lex_int_range(&r->lx, 0, left / 8 + 1, &nb, "number of node blocks"));
    GR_TRY(gr_lex_int_range(&r->lx, 0, left / 8 + 1, &n, "number of nodes"));
    GR_TRY(gr_lex_i64(&r->lx, &lo, "smallest node tag"));
    GR_TRY(gr_lex_i64(&r->lx, &hi, "largest node tag"));
    if (n > INT32_MAX)
        return msh_err(r, GR_ERANGE, "too many nodes", NULL);
    GR_TRY(msh_alloc_nodes(r, n));
    for (b = 0; b < nb; b++) {
        int64_t dim, tag, par, cnt, i;
        GR_TRY(gr_lex_int_range(&r->lx, 0, 3, &dim, "entity dimension"));
        GR_TRY(gr_lex_i64(&r->lx, &tag, "entity tag"));
        GR_TRY(gr_lex_int_range(&r->lx, 0, 1, &par, "parametric flag"));
        GR_TRY(gr_lex_int_range(&r->lx, 0, n - done, &cnt, "nodes in block"));
        for (i = 0; i < cnt; i++) {
            int64_t t;
            GR_TRY(gr_lex_int_range(&r->lx, 1, INT64_MAX, &t, "node tag"));
            GR_TRY(msh_put_tag(r, done + i, t));
        }
        for (i = 0; i < cnt; i++)
            GR_TRY(msh_xyz_ascii(r, done + i, par ? (int)dim : 0));
        done += cnt;
    }
    if (done != n)
        return msh_err(r, GR_EFORMAT, "node blocks hold fewer nodes than the $Nodes header says",
                       NULL);
    return GR_OK;
}

static int msh_nodes41_binary(msh_reader *r)
{
    gr_bin b;
    int64_t nb, n, lo, hi, k, done = 0;
    size_t i;
    msh_bin_begin(r, &b);
    GR_TRY(msh_bin_count(r, &b, gr_bin_left(&b) / 20, &nb, "number of node blocks"));
    GR_TRY(msh_bin_count(r, &b, gr_bin_left(&b) / 32, &n, "number of nodes"));
    GR_TRY(msh_bin_count(r, &b, UINT64_MAX, &lo, "smallest node tag"));
    GR_TRY(msh_bin_count(r, &b, UINT64_MAX, &hi, "largest node tag"));
    if (n > INT32_MAX)
        return gr_error(r->ctx, GR_ERANGE, "%s: too many nodes (%lld)", r->name, (long long)n);
    GR_TRY(msh_alloc_nodes(r, n));
    for (k = 0; k < nb; k++) {
        int32_t dim, tag, par;
        int64_t cnt;
        const unsigned char *at;
        size_t nx, bytes;
        double *xyz = r->m->xyz + 3 * (size_t)done;
        GR_TRY(msh_bin_int(&b, &dim, "entity dimension"));
        GR_TRY(msh_bin_int(&b, &tag, "entity tag"));
        GR_TRY(msh_bin_int(&b, &par, "parametric flag"));
        if (dim < 0 || dim > 3 || par < 0 || par > 1)
            return gr_error(r->ctx, GR_EFORMAT, "%s: byte %zu: bad node block header (dim %d, "
                            "parametric %d)", r->name, msh_off(r, b.p) - 4, (int)dim, (int)par);
        GR_TRY(msh_bin_count(r, &b, (uint64_t)(n - done), &cnt, "nodes in block"));
        at = b.p;
        GR_TRY(gr_bin_skip(&b, (size_t)cnt * 8, "node tags"));
        for (i = 0; i < (size_t)cnt; i++) {
            uint64_t t = msh_u64(r, at + 8 * i);
            if (t == 0 || t > INT64_MAX)
                return gr_error(r->ctx, GR_EFORMAT, "%s: byte %zu: node tag %llu invalid",
                                r->name, msh_off(r, at + 8 * i), (unsigned long long)t);
            GR_TRY(msh_put_tag(r, done + (int64_t)i, (int64_t)t));
        }
        nx = 3 + (par ? (size_t)dim : 0);
        bytes = (size_t)cnt * nx * 8;
        at = b.p;
        if (nx == 3) {
            GR_TRY(gr_bin_f64_array(&b, xyz, (size_t)cnt * 3, "node coordinates"));
        } else {
            GR_TRY(gr_bin_skip(&b, bytes, "node coordinates"));
            for (i = 0; i < (size_t)cnt; i++) { /* x y z, then u [v [w]] skipped */
                gr_bin t;
                gr_bin_init(&t, r->ctx, r->name, at + 8 * nx * i, 24, b.big);
                GR_TRY(gr_bin_f64_array(&t, xyz + 3 * i, 3, "node coordinates"));
            }
        }
        for (i = 0; i < (size_t)cnt * 3; i++)
            if (!(xyz[i] - xyz[i] == 0)) /* NaN or infinity */
                return gr_error(r->ctx, GR_EGEOM,
                                "%s: byte %zu: node %lld has a non-finite coordinate",
                                r->name, msh_off(r, at + 8 * nx * (i / 3) + 8 * (i % 3)),
                                (long long)(done + (int64_t)(i / 3)) + 1);
        done += cnt;
    }
    if (done != n)
        return gr_error(r->ctx, GR_EFORMAT,
                        "%s: byte %zu: node blocks hold %lld nodes, the $Nodes header says %lld",
                        r->name, msh_off(r, b.p), (long long)done, (long long)n);
    GR_UNUSED(lo);
    GR_UNUSED(hi);
    msh_bin_end(r, &b);
    return GR_OK;
}

static int msh_read_nodes(msh_reader *r)
{
    if (r->have_nodes)
        return msh_err(r, GR_EFORMAT, "$Nodes given twice", NULL);
    if (r->version == 22)
        GR_TRY(msh_nodes22(r));
    else if (r->binary)
        GR_TRY(msh_nodes41_binary(r));
    else
        GR_TRY(msh_nodes41_ascii(r));
    r->have_nodes = 1;
    GR_TRY(msh_build_map(r));
    return msh_expect(r, "$EndNodes");
}

/* ---- $Elements ---- */

/* Store one element (ASCII paths); nodes are file tags. */
static int msh_store_ascii(msh_reader *r, int kind, int nv, const int64_t *tags, int32_t zone)
{
    int32_t v[8];
    int k;
    for (k = 0; k < nv; k++) {
        v[k] = msh_map(r, tags[k]);
        if (v[k] < 0)
            return msh_bad_node(r, tags[k], 0);
    }
    if (kind == MSH_SKIP)
        return GR_OK;
    if (kind == MSH_FACE) {
        GR_TRY(gr_vec_append(r->ctx, nv == 3 ? &r->tri : &r->quad, v, (size_t)nv));
        return gr_vec_push_i32(r->ctx, nv == 3 ? &r->tri_zone : &r->quad_zone, zone);
    }
    return gr_vec_append(r->ctx, &r->conn[kind], v, (size_t)nv);
}

static int msh_elems22(msh_reader *r)
{
    int64_t n, i;
    GR_TRY(gr_lex_int_range(&r->lx, 0, (int64_t)(r->lx.end - r->lx.p) / 8 + 1, &n,
                            "number of elements"));
    for (i = 0; i < n; i++) {
        int64_t id, type, ntag, t, tags[8], phys = 0, ent = 0;
        int nv, kind, k;
        GR_TRY(gr_lex_i64(&r->lx, &id, "element number"));
        GR_TRY(gr_lex_i64(&r->lx, &type, "element type"));
        if (!msh_type_info(type, &nv, &kind))
            return msh_bad_type(r, type, 0);
        GR_TRY(gr_lex_int_range(&r->lx, 0, 1000, &ntag, "number of element tags"));
        for (k = 0; k < ntag; k++) {
            GR_TRY(gr_lex_i64(&r->lx, &t, "element tag"));
            if (k == 0)
                phys = t;
            else if (k == 1)
                ent = t;
        }
        for (k = 0; k < nv; k++)
            GR_TRY(gr_lex_i64(&r->lx, &tags[k], "element node"));
        if (kind == MSH_FACE && (phys < INT32_MIN || phys > INT32_MAX || ent < INT32_MIN ||
                                 ent > INT32_MAX))
            return msh_err(r, GR_ERANGE, "element tag out of the 32-bit range", NULL);
        GR_TRY(msh_store_ascii(r, kind, nv, tags, (int32_t)(phys != 0 ? phys : ent)));
    }
    return GR_OK;
}

static int msh_elems41_ascii(msh_reader *r)
{
    int64_t nb, n, lo, hi, b, done = 0, left = (int64_t)(r->lx.end - r->lx.p);
    GR_TRY(gr_lex_int_range(&r->lx, 0, left / 8 + 1, &nb, "number of element blocks"));
    GR_TRY(gr_lex_int_range(&r->lx, 0, left / 4 + 1, &n, "number of elements"));
    GR_TRY(gr_lex_i64(&r->lx, &lo, "smallest element tag"));
    GR_TRY(gr_lex_i64(&r->lx, &hi, "largest element tag"));
    for (b = 0; b < nb; b++) {
        int64_t dim, etag, type, cnt, i, id, tags[8];
        int nv, kind, k;
        int32_t zone = 0;
        GR_TRY(gr_lex_int_range(&r->lx, 0, 3, &dim, "entity dimension"));
        GR_TRY(gr_lex_int_range(&r->lx, INT32_MIN, INT32_MAX, &etag, "entity tag"));
        GR_TRY(gr_lex_i64(&r->lx, &type, "element type"));
        if (!msh_type_info(type, &nv, &kind))
            return msh_bad_type(r, type, 0);
        GR_TRY(gr_lex_int_range(&r->lx, 0, n - done, &cnt, "elements in block"));
        if (kind == MSH_FACE)
            zone = msh_surf_phys(r, etag);
        for (i = 0; i < cnt; i++) {
            GR_TRY(gr_lex_i64(&r->lx, &id, "element tag"));
            for (k = 0; k < nv; k++)
                GR_TRY(gr_lex_i64(&r->lx, &tags[k], "element node"));
            GR_TRY(msh_store_ascii(r, kind, nv, tags, zone));
        }
        done += cnt;
    }
    if (done != n)
        return msh_err(r, GR_EFORMAT,
                       "element blocks hold fewer elements than the $Elements header says", NULL);
    return GR_OK;
}

/* Reserve cnt more elements of nv nodes in v; returns the write pointer. */
static int32_t *msh_grow(msh_reader *r, gr_vec *v, size_t cnt, int nv, int *rc)
{
    *rc = gr_vec_reserve(r->ctx, v, v->n + cnt * (size_t)nv);
    if (*rc != GR_OK)
        return NULL;
    return (int32_t *)v->data + v->n;
}

static int msh_elems41_binary(msh_reader *r)
{
    gr_bin b;
    int64_t nb, n, lo, hi, blk, done = 0;
    msh_bin_begin(r, &b);
    GR_TRY(msh_bin_count(r, &b, gr_bin_left(&b) / 20, &nb, "number of element blocks"));
    GR_TRY(msh_bin_count(r, &b, gr_bin_left(&b) / 16, &n, "number of elements"));
    GR_TRY(msh_bin_count(r, &b, UINT64_MAX, &lo, "smallest element tag"));
    GR_TRY(msh_bin_count(r, &b, UINT64_MAX, &hi, "largest element tag"));
    for (blk = 0; blk < nb; blk++) {
        int32_t dim, etag, type, zone = 0, *out, *zout = NULL;
        int64_t cnt;
        int nv, kind, rc = GR_OK;
        const unsigned char *at;
        size_t i, rec, nval;
        gr_vec *v;
        GR_TRY(msh_bin_int(&b, &dim, "entity dimension"));
        GR_TRY(msh_bin_int(&b, &etag, "entity tag"));
        GR_TRY(msh_bin_int(&b, &type, "element type"));
        if (!msh_type_info(type, &nv, &kind))
            return msh_bad_type(r, type, msh_off(r, b.p) - 4);
        GR_TRY(msh_bin_count(r, &b, (uint64_t)(n - done), &cnt, "elements in block"));
        rec = 8 * (size_t)(nv + 1);
        at = b.p;
        GR_TRY(gr_bin_skip(&b, (size_t)cnt * rec, "elements"));
        nval = (size_t)cnt * (size_t)nv;
        if (kind == MSH_SKIP) {
            for (i = 0; i < (size_t)cnt; i++) {
                int k;
                for (k = 0; k < nv; k++) {
                    const unsigned char *q = at + rec * i + 8 * (size_t)(k + 1);
                    int64_t t = (int64_t)msh_u64(r, q);
                    if (msh_map(r, t) < 0)
                        return msh_bad_node(r, t, msh_off(r, q));
                }
            }
            done += cnt;
            continue;
        }
        if (kind == MSH_FACE) {
            gr_vec *z = nv == 3 ? &r->tri_zone : &r->quad_zone;
            zone = msh_surf_phys(r, etag);
            v = nv == 3 ? &r->tri : &r->quad;
            zout = msh_grow(r, z, (size_t)cnt, 1, &rc);
            if (rc != GR_OK)
                return rc;
            for (i = 0; i < (size_t)cnt; i++)
                zout[i] = zone;
            z->n += (size_t)cnt;
        } else {
            v = &r->conn[kind];
        }
        out = msh_grow(r, v, (size_t)cnt, nv, &rc);
        if (rc != GR_OK)
            return rc;
        if (r->identity && !r->swap) {
            /* the common case: tags 1..n, host order: one tight loop */
            uint64_t nn = (uint64_t)r->m->nnode;
            size_t k, e;
            for (e = 0; e < (size_t)cnt; e++) {
                const unsigned char *q = at + rec * e + 8;
                for (k = 0; k < (size_t)nv; k++) {
                    uint64_t t;
                    memcpy(&t, q + 8 * k, 8);
                    if (t - 1 >= nn)
                        return msh_bad_node(r, (int64_t)t, msh_off(r, q + 8 * k));
                    out[e * (size_t)nv + k] = (int32_t)(t - 1);
                }
            }
        } else {
            size_t k, e;
            for (e = 0; e < (size_t)cnt; e++) {
                const unsigned char *q = at + rec * e + 8;
                for (k = 0; k < (size_t)nv; k++) {
                    int64_t t = (int64_t)msh_u64(r, q + 8 * k);
                    int32_t x = msh_map(r, t);
                    if (x < 0)
                        return msh_bad_node(r, t, msh_off(r, q + 8 * k));
                    out[e * (size_t)nv + k] = x;
                }
            }
        }
        v->n += nval;
        done += cnt;
    }
    if (done != n)
        return gr_error(r->ctx, GR_EFORMAT,
                        "%s: byte %zu: element blocks hold %lld elements, the header says %lld",
                        r->name, msh_off(r, b.p), (long long)done, (long long)n);
    GR_UNUSED(lo);
    GR_UNUSED(hi);
    msh_bin_end(r, &b);
    return GR_OK;
}

static int msh_read_elements(msh_reader *r)
{
    if (!r->have_nodes)
        return msh_err(r, GR_EFORMAT, "$Elements before $Nodes", NULL);
    if (r->have_elems)
        return msh_err(r, GR_EFORMAT, "$Elements given twice", NULL);
    if (r->version == 22)
        GR_TRY(msh_elems22(r));
    else if (r->binary)
        GR_TRY(msh_elems41_binary(r));
    else
        GR_TRY(msh_elems41_ascii(r));
    r->have_elems = 1;
    return msh_expect(r, "$EndElements");
}

/* Skip a section we do not read: find "$End<name>" at a line start. */
static int msh_skip_section(msh_reader *r, const char *sec)
{
    char end[72];
    size_t k;
    const char *p = r->lx.p;
    snprintf(end, sizeof end, "$End%s", sec + 1);
    k = strlen(end);
    while (p < r->lx.end) {
        const char *nl = (const char *)memchr(p, '\n', (size_t)(r->lx.end - p));
        if (!nl)
            break;
        r->lx.line++;
        p = nl + 1;
        if ((size_t)(r->lx.end - p) >= k && memcmp(p, end, k) == 0) {
            r->lx.p = p + k;
            return GR_OK;
        }
    }
    r->lx.p = p;
    return msh_err(r, GR_EFORMAT, "unexpected end of file, expected", end);
}

static int msh_parse(msh_reader *r)
{
    char sec[64];
    int first = 1;
    while (gr_lex_skip(&r->lx)) {
        GR_TRY(gr_lex_token(&r->lx, sec, sizeof sec, "a $Section"));
        if (sec[0] != '$') {
            char msg[128];
            snprintf(msg, sizeof msg, "expected a $Section, found '%.40s'", sec);
            return msh_err(r, GR_EFORMAT, msg, NULL);
        }
        if (first && strcmp(sec, "$MeshFormat") != 0)
            return msh_err(r, GR_EFORMAT, "not a Gmsh MSH file: no $MeshFormat first", NULL);
        if (strcmp(sec, "$MeshFormat") == 0) {
            if (!first)
                return msh_err(r, GR_EFORMAT, "$MeshFormat given twice", NULL);
            GR_TRY(msh_read_format(r));
        } else if (strcmp(sec, "$PhysicalNames") == 0) {
            GR_TRY(msh_read_names(r));
        } else if (strcmp(sec, "$Entities") == 0) {
            GR_TRY(msh_read_entities(r));
        } else if (strcmp(sec, "$Nodes") == 0) {
            GR_TRY(msh_read_nodes(r));
        } else if (strcmp(sec, "$Elements") == 0) {
            GR_TRY(msh_read_elements(r));
        } else {
            GR_TRY(msh_skip_section(r, sec));
        }
        first = 0;
    }
    if (first)
        return gr_error(r->ctx, GR_EFORMAT, "%s: empty file", r->name);
    if (!r->have_nodes || !r->have_elems)
        return msh_err(r, GR_EFORMAT, "end of file: missing section",
                       r->have_nodes ? "$Elements" : "$Nodes");
    return GR_OK;
}


static int msh_check_counts(msh_reader *r)
{
    int k;
    for (k = 0; k < 4; k++)
        if (r->conn[k].n / (size_t)gr_kind_nodes(k) > INT32_MAX)
            return gr_error(r->ctx, GR_ERANGE, "%s: more than %d %s elements", r->name, INT32_MAX,
                            gr_kind_name(k));
    if (r->tri_zone.n > INT32_MAX || r->quad_zone.n > INT32_MAX)
        return gr_error(r->ctx, GR_ERANGE, "%s: more than %d boundary faces", r->name, INT32_MAX);
    return GR_OK;
}

int gr_msh_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{
    msh_reader r;
    int rc, k;
    memset(&r, 0, sizeof r);
    r.ctx = ctx;
    r.name = name;
    r.m = out;
    r.base = (const unsigned char *)buf;
    r.end = r.base + len;
    gr_lex_init(&r.lx, ctx, name, buf, len);
    for (k = 0; k < 4; k++)
        gr_vec_init(&r.conn[k], sizeof(int32_t));
    gr_vec_init(&r.tri, sizeof(int32_t));
    gr_vec_init(&r.tri_zone, sizeof(int32_t));
    gr_vec_init(&r.quad, sizeof(int32_t));
    gr_vec_init(&r.quad_zone, sizeof(int32_t));
    gr_vec_init(&r.surf, sizeof(msh_surf));
    rc = msh_parse(&r);
    if (rc == GR_OK)
        rc = msh_check_counts(&r);
    if (rc == GR_OK) {
        gr_fgn_store(r.ctx, r.m, r.conn, &r.tri, &r.tri_zone, &r.quad, &r.quad_zone, 0);
        rc = gr_fgn_after_read(ctx, out, name);
    }
    for (k = 0; k < 4; k++)
        gr_vec_free(ctx, &r.conn[k]);
    gr_vec_free(ctx, &r.tri);
    gr_vec_free(ctx, &r.tri_zone);
    gr_vec_free(ctx, &r.quad);
    gr_vec_free(ctx, &r.quad_zone);
    gr_vec_free(ctx, &r.surf);
    gr_free(ctx, r.ntag);
    gr_free(ctx, r.dense);
    gr_free(ctx, r.sorted);
    return rc; /* on failure the dispatcher frees out */
}

/* ===================================================================== */
/* writer                                                                 */
/* ===================================================================== */

#define MSH_WBUF 8192 /* uint64 values per binary flush */

typedef struct msh_writer {
    gr_ctx *ctx;
    gr_wfile *w;
    const gr_mesh *m;
    gr_fgn_order ord;
    int version, binary;
    int32_t vphys;     /* the volume physical group */
    double *box;       /* 6 per zone, then 6 for the volume */
    int64_t nface, nvol;
    uint64_t *buf;     /* MSH_WBUF values */
    size_t nbuf;
} msh_writer;

static void msh_flush(msh_writer *wr)
{
    gr_wfile_write(wr->w, wr->buf, wr->nbuf * sizeof *wr->buf);
    wr->nbuf = 0;
}

/* Room for k more values in the binary buffer. */
static uint64_t *msh_room(msh_writer *wr, size_t k)
{
    if (wr->nbuf + k > MSH_WBUF)
        msh_flush(wr);
    wr->nbuf += k;
    return wr->buf + wr->nbuf - k;
}

static void msh_w_u64(msh_writer *wr, uint64_t v)
{
    gr_wfile_write(wr->w, &v, 8);
}

static void msh_w_i32(msh_writer *wr, int32_t v)
{
    gr_wfile_write(wr->w, &v, 4);
}

static void msh_w_f64s(msh_writer *wr, const double *v, size_t n)
{
    gr_wfile_write(wr->w, v, n * sizeof *v);
}

/* An ASCII line of integers. */
static void msh_w_ints(msh_writer *wr, const int64_t *v, int n)
{
    char line[512];
    int k, p = 0;
    for (k = 0; k < n; k++) {
        if (k)
            line[p++] = ' ';
        p += gr_fgn_put_i64(line + p, v[k]);
    }
    line[p++] = '\n';
    gr_wfile_write(wr->w, line, (size_t)p);
}

static void msh_w_doubles(msh_writer *wr, const double *v, int n, int newline)
{
    char line[40 * 8];
    int k, p = 0;
    for (k = 0; k < n; k++) {
        if (k)
            line[p++] = ' ';
        gr_fmt_double(line + p, 40, v[k]);
        p += (int)strlen(line + p);
    }
    line[p++] = newline ? '\n' : ' ';
    gr_wfile_write(wr->w, line, (size_t)p);
}

static void msh_box_add(double *b, const double *x)
{
    int k;
    for (k = 0; k < 3; k++) {
        if (x[k] < b[k]) b[k] = x[k];
        if (x[k] > b[3 + k]) b[3 + k] = x[k];
    }
}

static int msh_w_prepare(msh_writer *wr)
{
    const gr_mesh *m = wr->m;
    int32_t z, maxtag = 0, i;
    size_t nb = 6 * ((size_t)wr->ord.nzone + 1);
    for (z = 0; z < wr->ord.nzone; z++) {
        int32_t t = wr->ord.zone[z].tag;
        if (t <= 0 || t == INT32_MAX)
            return gr_error(wr->ctx, GR_EUNSUPPORTED,
                            "MSH physical tags must be in [1, %d]: zone '%s' has tag %d",
                            INT32_MAX - 1, wr->ord.zone[z].name, (int)t);
        if (t > maxtag)
            maxtag = t;
    }
    wr->vphys = maxtag + 1;
    wr->box = (double *)gr_alloc(wr->ctx, nb, sizeof *wr->box);
    wr->buf = (uint64_t *)gr_alloc(wr->ctx, MSH_WBUF, sizeof *wr->buf);
    if (!wr->box || !wr->buf)
        return GR_ENOMEM;
    for (z = 0; z <= wr->ord.nzone; z++) {
        double *b = wr->box + 6 * (size_t)z;
        b[0] = b[1] = b[2] = 1e308;
        b[3] = b[4] = b[5] = -1e308;
    }
    for (z = 0; z < wr->ord.nzone; z++) {
        double *b = wr->box + 6 * (size_t)z;
        int64_t j;
        int k;
        for (j = wr->ord.tri_start[z]; j < wr->ord.tri_start[z + 1]; j++)
            for (k = 0; k < 3; k++)
                msh_box_add(b, m->xyz + 3 * (size_t)m->tri[3 * (size_t)wr->ord.tri_idx[j] + k]);
        for (j = wr->ord.quad_start[z]; j < wr->ord.quad_start[z + 1]; j++)
            for (k = 0; k < 4; k++)
                msh_box_add(b, m->xyz + 3 * (size_t)m->quad[4 * (size_t)wr->ord.quad_idx[j] + k]);
    }
    for (i = 0; i < m->nnode; i++)
        msh_box_add(wr->box + 6 * (size_t)wr->ord.nzone, m->xyz + 3 * (size_t)i);
    for (z = 0; z <= wr->ord.nzone; z++) {
        double *b = wr->box + 6 * (size_t)z;
        if (b[0] > b[3])
            memset(b, 0, 6 * sizeof *b); /* empty entity */
    }
    wr->nface = (int64_t)m->ntri + m->nquad;
    wr->nvol = gr_mesh_nelem(m);
    return GR_OK;
}

static void msh_w_names(msh_writer *wr)
{
    int32_t z;
    gr_wfile_printf(wr->w, "$PhysicalNames\n%d\n", (int)wr->ord.nzone + 1);
    for (z = 0; z < wr->ord.nzone; z++) {
        char nm[GR_NAME_MAX];
        size_t i;
        for (i = 0; wr->ord.zone[z].name[i] && i + 1 < sizeof nm; i++) {
            char c = wr->ord.zone[z].name[i];
            nm[i] = c == '"' ? '\'' : (c == '\n' || c == '\r') ? ' ' : c;
        }
        nm[i] = '\0';
        if (!nm[0])
            snprintf(nm, sizeof nm, "zone%d", (int)wr->ord.zone[z].tag);
        gr_wfile_printf(wr->w, "2 %d \"%s\"\n", (int)wr->ord.zone[z].tag, nm);
    }
    gr_wfile_printf(wr->w, "3 %d \"fluid\"\n$EndPhysicalNames\n", (int)wr->vphys);
}

/* One surface entity per zone (tag z+1), one volume (tag 1) bounded by all. */
static void msh_w_entities(msh_writer *wr)
{
    int32_t z, nz = wr->ord.nzone;
    gr_wfile_puts(wr->w, "$Entities\n");
    if (wr->binary) {
        msh_w_u64(wr, 0);
        msh_w_u64(wr, 0);
        msh_w_u64(wr, (uint64_t)nz);
        msh_w_u64(wr, 1);
        for (z = 0; z < nz; z++) {
            msh_w_i32(wr, z + 1);
            msh_w_f64s(wr, wr->box + 6 * (size_t)z, 6);
            msh_w_u64(wr, 1);
            msh_w_i32(wr, wr->ord.zone[z].tag);
            msh_w_u64(wr, 0);
        }
        msh_w_i32(wr, 1);
        msh_w_f64s(wr, wr->box + 6 * (size_t)nz, 6);
        msh_w_u64(wr, 1);
        msh_w_i32(wr, wr->vphys);
        msh_w_u64(wr, (uint64_t)nz);
        for (z = 0; z < nz; z++)
            msh_w_i32(wr, z + 1);
        gr_wfile_puts(wr->w, "\n");
    } else {
        int64_t v[4];
        v[0] = 0, v[1] = 0, v[2] = nz, v[3] = 1;
        msh_w_ints(wr, v, 4);
        for (z = 0; z < nz; z++) {
            v[0] = z + 1;
            gr_wfile_printf(wr->w, "%d ", (int)(z + 1));
            msh_w_doubles(wr, wr->box + 6 * (size_t)z, 6, 0);
            gr_wfile_printf(wr->w, "1 %d 0\n", (int)wr->ord.zone[z].tag);
        }
        gr_wfile_puts(wr->w, "1 ");
        msh_w_doubles(wr, wr->box + 6 * (size_t)nz, 6, 0);
        gr_wfile_printf(wr->w, "1 %d %d", (int)wr->vphys, (int)nz);
        for (z = 0; z < nz; z++)
            gr_wfile_printf(wr->w, " %d", (int)(z + 1));
        gr_wfile_puts(wr->w, "\n");
    }
    gr_wfile_puts(wr->w, "$EndEntities\n");
}

static void msh_w_nodes(msh_writer *wr)
{
    const gr_mesh *m = wr->m;
    int64_t n = m->nnode, i;
    gr_wfile_puts(wr->w, "$Nodes\n");
    if (wr->version == 22) {
        gr_wfile_printf(wr->w, "%lld\n", (long long)n);
        for (i = 0; i < n; i++) {
            char line[160];
            int p = gr_fgn_put_i64(line, i + 1), k;
            for (k = 0; k < 3; k++) {
                line[p++] = ' ';
                gr_fmt_double(line + p, 40, m->xyz[3 * i + k]);
                p += (int)strlen(line + p);
            }
            line[p++] = '\n';
            gr_wfile_write(wr->w, line, (size_t)p);
        }
    } else if (wr->binary) {
        msh_w_u64(wr, n > 0);
        msh_w_u64(wr, (uint64_t)n);
        msh_w_u64(wr, n > 0);
        msh_w_u64(wr, (uint64_t)n);
        if (n > 0) {
            msh_w_i32(wr, 3);
            msh_w_i32(wr, 1);
            msh_w_i32(wr, 0);
            msh_w_u64(wr, (uint64_t)n);
            for (i = 0; i < n; i++)
                *msh_room(wr, 1) = (uint64_t)i + 1;
            msh_flush(wr);
            msh_w_f64s(wr, m->xyz, 3 * (size_t)n);
        }
        gr_wfile_puts(wr->w, "\n");
    } else {
        int64_t v[4];
        v[0] = n > 0, v[1] = n, v[2] = n > 0, v[3] = n;
        msh_w_ints(wr, v, 4);
        if (n > 0) {
            v[0] = 3, v[1] = 1, v[2] = 0, v[3] = n;
            msh_w_ints(wr, v, 4);
            for (i = 0; i < n; i++) {
                v[0] = i + 1;
                msh_w_ints(wr, v, 1);
            }
            for (i = 0; i < n; i++)
                msh_w_doubles(wr, m->xyz + 3 * i, 3, 1);
        }
    }
    gr_wfile_puts(wr->w, "$EndNodes\n");
}

/* One element: id, then nodes (0-based, converted to tags) in file order. */
static void msh_w_elem(msh_writer *wr, int type, int32_t phys, int32_t ent, int64_t id,
                       const int32_t *v, int nv)
{
    int k;
    if (wr->binary) {
        uint64_t *o = msh_room(wr, (size_t)nv + 1);
        o[0] = (uint64_t)id;
        for (k = 0; k < nv; k++)
            o[k + 1] = (uint64_t)v[k] + 1;
    } else {
        int64_t x[14];
        int n = 0;
        x[n++] = id;
        if (wr->version == 22) {
            x[n++] = type;
            x[n++] = 2;
            x[n++] = phys;
            x[n++] = ent;
        }
        for (k = 0; k < nv; k++)
            x[n++] = (int64_t)v[k] + 1;
        msh_w_ints(wr, x, n);
    }
}

static void msh_w_block(msh_writer *wr, int dim, int32_t ent, int type, int64_t n)
{
    if (wr->version == 22 || n == 0)
        return;
    if (wr->binary) {
        msh_flush(wr);
        msh_w_i32(wr, dim);
        msh_w_i32(wr, ent);
        msh_w_i32(wr, type);
        msh_w_u64(wr, (uint64_t)n);
    } else {
        int64_t v[4];
        v[0] = dim, v[1] = ent, v[2] = type, v[3] = n;
        msh_w_ints(wr, v, 4);
    }
}

static void msh_w_elements(msh_writer *wr)
{
    static const int gtype[4] = {4, 7, 6, 5};
    const gr_mesh *m = wr->m;
    const gr_fgn_order *o = &wr->ord;
    int64_t id = 1, total = wr->nface + wr->nvol, nblock = 0, j;
    int32_t z;
    int kind, k;
    for (z = 0; z < o->nzone; z++)
        nblock += (o->tri_start[z + 1] > o->tri_start[z]) + (o->quad_start[z + 1] > o->quad_start[z]);
    for (kind = GR_TET; kind <= GR_HEX; kind++)
        nblock += gr_mesh_count(m, kind) > 0;
    gr_wfile_puts(wr->w, "$Elements\n");
    if (wr->version == 22) {
        gr_wfile_printf(wr->w, "%lld\n", (long long)total);
    } else if (wr->binary) {
        msh_w_u64(wr, (uint64_t)nblock);
        msh_w_u64(wr, (uint64_t)total);
        msh_w_u64(wr, total > 0);
        msh_w_u64(wr, (uint64_t)total);
    } else {
        int64_t v[4];
        v[0] = nblock, v[1] = total, v[2] = total > 0, v[3] = total;
        msh_w_ints(wr, v, 4);
    }
    for (z = 0; z < o->nzone; z++) {
        int32_t phys = o->zone[z].tag;
        msh_w_block(wr, 2, z + 1, 2, o->tri_start[z + 1] - o->tri_start[z]);
        for (j = o->tri_start[z]; j < o->tri_start[z + 1]; j++) {
            int32_t f[3];
            memcpy(f, m->tri + 3 * (size_t)o->tri_idx[j], sizeof f);
            gr_fgn_flip(f, 3); /* graft inward -> outward */
            msh_w_elem(wr, 2, phys, z + 1, id++, f, 3);
        }
        msh_w_block(wr, 2, z + 1, 3, o->quad_start[z + 1] - o->quad_start[z]);
        for (j = o->quad_start[z]; j < o->quad_start[z + 1]; j++) {
            int32_t f[4];
            memcpy(f, m->quad + 4 * (size_t)o->quad_idx[j], sizeof f);
            gr_fgn_flip(f, 4);
            msh_w_elem(wr, 3, phys, z + 1, id++, f, 4);
        }
    }
    for (kind = GR_TET; kind <= GR_HEX; kind++) {
        int32_t n = gr_mesh_count(m, kind), i;
        const int32_t *conn = gr_mesh_conn(m, kind);
        int nv = gr_kind_nodes(kind);
        msh_w_block(wr, 3, 1, gtype[kind], n);
        if (wr->binary && kind == GR_TET) { /* the bulk of a big mesh: tight loop */
            for (i = 0; i < n; i++) {
                uint64_t *q = msh_room(wr, 5);
                const int32_t *e = conn + 4 * (size_t)i;
                q[0] = (uint64_t)id++;
                q[1] = (uint64_t)e[0] + 1;
                q[2] = (uint64_t)e[1] + 1;
                q[3] = (uint64_t)e[2] + 1;
                q[4] = (uint64_t)e[3] + 1;
            }
            continue;
        }
        for (i = 0; i < n; i++) {
            const int32_t *e = conn + (size_t)i * nv;
            int32_t v[8];
            for (k = 0; k < nv; k++)
                v[k] = kind == GR_PYR ? e[gr_fgn_pyr_vtk[k]] : e[k];
            msh_w_elem(wr, gtype[kind], wr->vphys, 1, id++, v, nv);
        }
    }
    if (wr->binary) {
        msh_flush(wr);
        gr_wfile_puts(wr->w, "\n");
    }
    gr_wfile_puts(wr->w, "$EndElements\n");
}

int gr_msh_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{
    msh_writer wr;
    int rc;
    memset(&wr, 0, sizeof wr);
    wr.ctx = ctx;
    wr.w = w;
    wr.m = m;
    wr.version = o && o->msh_version ? o->msh_version : 41;
    wr.binary = o && o->binary == 1;
    if (wr.version != 22 && wr.version != 41)
        return gr_error(ctx, GR_EINVAL, "MSH version %d: write 22 or 41", wr.version);
    if (wr.version == 22 && wr.binary)
        return gr_error(ctx, GR_EUNSUPPORTED, "binary MSH 2.2 is not written; use 4.1 binary");
    GR_TRY(gr_fgn_order_make(ctx, m, &wr.ord));
    rc = msh_w_prepare(&wr);
    if (rc == GR_OK) {
        if (wr.binary) {
            int32_t one = 1;
            gr_wfile_puts(w, "$MeshFormat\n4.1 1 8\n");
            gr_wfile_write(w, &one, 4);
            gr_wfile_puts(w, "\n$EndMeshFormat\n");
        } else {
            gr_wfile_puts(w, wr.version == 22 ? "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
                                              : "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
        }
        msh_w_names(&wr);
        if (wr.version == 41)
            msh_w_entities(&wr);
        msh_w_nodes(&wr);
        msh_w_elements(&wr);
    }
    gr_fgn_order_free(ctx, &wr.ord);
    gr_free(ctx, wr.box);
    gr_free(ctx, wr.buf);
    return rc;
}
