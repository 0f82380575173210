/* vtk.c - VTK legacy files (.vtk): UNSTRUCTURED_GRID writer in ASCII or
 * binary, reader of what it writes plus third-party unstructured grids and
 * polydata (version 2.0 to 5.1 layouts), and the parts shared with vtu.c.
 *
 * Format: "VTK File Formats" (Kitware, VTK User's Guide, simple legacy
 * formats): a version line, a title line, ASCII|BINARY, then keyword
 * sections.  Binary data is big-endian and follows the newline that ends its
 * keyword line; VTK's own writer ends each binary block with a newline.
 * Version 5.1 stores CELLS as OFFSETS and CONNECTIVITY arrays.
 *
 * Node order, UGRID (graft's internal order) against VTK's documented cells:
 *  - tetra: VTK's (0,1,2) base has its right-hand normal pointing to node 3,
 *    i.e. det(x1-x0, x2-x0, x3-x0) > 0, as UGRID: no reorder.
 *  - pyramid: VTK's base (0,1,2,3) has its right-hand normal pointing to the
 *    apex 4.  UGRID's apex is node 2 and the base taken as 3-4-1-0 has its
 *    normal to the apex; 1-0-3-4 is a rotation of 3-4-1-0, so
 *    vtk (0,1,2,3,4) = ugrid (1,0,3,4,2).
 *  - wedge: VTK's (0,1,2) normal points AWAY from (3,4,5), with edges 0-3,
 *    1-4, 2-5; UGRID's 0-1-2 normal points towards 3-4-5.  Reversing both
 *    triangles keeps the edges: vtk (0,1,2,3,4,5) = ugrid (0,2,1,3,5,4)
 *    (an involution: the same table maps back).
 *  - hexahedron: VTK's (0,1,2,3) normal points to (4,5,6,7), edges i-(i+4):
 *    no reorder.  Voxels (read only) are hexahedra (0,1,3,2,4,5,7,6).
 *  - triangles and quads are written as stored (normals into the volume).
 * tests/io/test_vtk.c checks the written order against these definitions
 * with signed volumes, independently of the reader. */
#include "io/vtk.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "io/formats.h"
#include "mesh/mesh.h"
#include "mesh/validate.h"

/* vtk[i] = ugrid[perm[i]] for kinds GR_TET..GR_HEX. */
static const int vtk_perm[4][8] = {
    {0, 1, 2, 3, 0, 0, 0, 0},
    {1, 0, 3, 4, 2, 0, 0, 0},
    {0, 2, 1, 3, 5, 4, 0, 0},
    {0, 1, 2, 3, 4, 5, 6, 7},
};
static const int vtk_kind_type[4] = {GR_VTK_TETRA, GR_VTK_PYRAMID, GR_VTK_WEDGE,
                                     GR_VTK_HEXAHEDRON};

/* ===================================================================== */
/* shared: cells of a mesh                                                */
/* ===================================================================== */

int64_t gr_vtk_ncell(const gr_mesh *m)
{
    return gr_mesh_nelem(m) + m->ntri + m->nquad;
}

int gr_vtk_cell(const gr_mesh *m, int64_t c, int32_t nodes[8], int *type, int32_t *zone,
                int *kind, const int32_t **ugrid)
{
    int64_t nelem = gr_mesh_nelem(m);
    int i;
    if (c < nelem) {
        int k, nv;
        int32_t local;
        const int32_t *u;
        gr_mesh_elem_split(m, c, &k, &local);
        nv = gr_kind_nodes(k);
        u = gr_mesh_conn(m, k) + (size_t)local * (size_t)nv;
        for (i = 0; i < nv; i++)
            nodes[i] = u[vtk_perm[k][i]];
        *type = vtk_kind_type[k];
        *zone = 0;
        *kind = k;
        *ugrid = u;
        return nv;
    }
    c -= nelem;
    *kind = -1;
    *ugrid = NULL;
    if (c < m->ntri) {
        for (i = 0; i < 3; i++)
            nodes[i] = m->tri[3 * c + i];
        *type = GR_VTK_TRIANGLE;
        *zone = m->tri_zone[c];
        return 3;
    }
    c -= m->ntri;
    for (i = 0; i < 4; i++)
        nodes[i] = m->quad[4 * c + i];
    *type = GR_VTK_QUAD;
    *zone = m->quad_zone[c];
    return 4;
}

double gr_vtk_cell_quality(const gr_mesh *m, int64_t c)
{
    int32_t nodes[8], zone;
    int type, kind;
    const int32_t *u;
    double q;
    gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
    if (!u)
        return 0.0;
    q = gr_elem_quality(kind, m->xyz, u);
    return isfinite(q) ? q : 0.0;
}

static int vtk_check_one(gr_ctx *ctx, const gr_field *f, int64_t n, int ascii, const char *what,
                         int32_t i)
{
    int64_t k, total;
    if (!f->name)
        return gr_error(ctx, GR_EINVAL, "%s field %d has no name", what, (int)i);
    if (f->ncomp < 1 || f->ncomp > 1024)
        return gr_error(ctx, GR_EINVAL, "%s field '%s': %d components (1..1024)", what, f->name,
                        (int)f->ncomp);
    total = n * f->ncomp;
    if (total > 0 && !f->data)
        return gr_error(ctx, GR_EINVAL, "%s field '%s' has no data", what, f->name);
    if (ascii)
        for (k = 0; k < total; k++)
            if (!isfinite(f->data[k]))
                return gr_error(ctx, GR_EINVAL,
                                "%s field '%s': entry %lld component %lld is not finite; "
                                "VTK's ASCII readers reject it (write binary)",
                                what, f->name, (long long)(k / f->ncomp),
                                (long long)(k % f->ncomp));
    return GR_OK;
}

int gr_vtk_check_fields(gr_ctx *ctx, const gr_mesh *m, const gr_write_opts *o, int ascii)
{
    int32_t i;
    /* indices in range before anything dereferences them (quality) */
    GR_TRY(gr_mesh_validate(ctx, m, "mesh to write"));
    if (o->npoint_field < 0 || o->ncell_field < 0 || (o->npoint_field > 0 && !o->point_field) ||
        (o->ncell_field > 0 && !o->cell_field))
        return gr_error(ctx, GR_EINVAL, "bad field list in write options");
    for (i = 0; i < o->npoint_field; i++)
        GR_TRY(vtk_check_one(ctx, &o->point_field[i], m->nnode, ascii, "point", i));
    for (i = 0; i < o->ncell_field; i++)
        GR_TRY(vtk_check_one(ctx, &o->cell_field[i], gr_mesh_nelem(m), ascii, "cell", i));
    return GR_OK;
}

void gr_vtk_field_name(char *out, size_t n, const char *name, int32_t i)
{
    size_t k = 0;
    for (; name && *name && k + 1 < n; name++) {
        unsigned char c = (unsigned char)*name;
        out[k++] = (c <= ' ' || c >= 127 || c == '<' || c == '>' || c == '&' || c == '"' ||
                    c == '\'' || c == '%')
                       ? '_'
                       : (char)c;
    }
    out[k] = '\0';
    if (k == 0)
        snprintf(out, n, "field%d", (int)i);
}

/* ===================================================================== */
/* shared: typed value sink                                               */
/* ===================================================================== */

void gr_vtk_sink_init(gr_vtk_sink *s, gr_wfile *w, int mode)
{
    s->w = w;
    s->mode = mode;
    s->col = 0;
    s->n = 0;
}

static void vtk_sink_room(gr_vtk_sink *s, size_t k)
{
    if (s->n + k > sizeof s->buf) {
        gr_wfile_write(s->w, s->buf, s->n);
        s->n = 0;
    }
}

static void vtk_sink_text(gr_vtk_sink *s, const char *t)
{
    size_t k = strlen(t);
    vtk_sink_room(s, k + 2);
    if (s->col > 0)
        s->buf[s->n++] = ' ';
    memcpy(s->buf + s->n, t, k);
    s->n += k;
    if (++s->col >= 12) {
        s->buf[s->n++] = '\n';
        s->col = 0;
    }
}

static void vtk_sink_bytes(gr_vtk_sink *s, const unsigned char *le, size_t w)
{
    size_t i;
    vtk_sink_room(s, w);
    for (i = 0; i < w; i++)
        s->buf[s->n + i] = s->mode == GR_VTK_SINK_LE ? le[i] : le[w - 1 - i];
    s->n += w;
}

static void vtk_sink_u64(gr_vtk_sink *s, uint64_t u, size_t w)
{
    unsigned char b[8];
    size_t i;
    for (i = 0; i < w; i++)
        b[i] = (unsigned char)(u >> (8 * i));
    vtk_sink_bytes(s, b, w);
}

void gr_vtk_put_f64(gr_vtk_sink *s, double x)
{
    if (s->mode == GR_VTK_SINK_ASCII) {
        char t[40];
        gr_fmt_double(t, sizeof t, x);
        vtk_sink_text(s, t);
    } else {
        uint64_t u;
        memcpy(&u, &x, 8);
        vtk_sink_u64(s, u, 8);
    }
}

void gr_vtk_put_i64(gr_vtk_sink *s, int64_t x)
{
    if (s->mode == GR_VTK_SINK_ASCII) {
        char t[32];
        snprintf(t, sizeof t, "%lld", (long long)x);
        vtk_sink_text(s, t);
    } else {
        vtk_sink_u64(s, (uint64_t)x, 8);
    }
}

void gr_vtk_put_i32(gr_vtk_sink *s, int32_t x)
{
    if (s->mode == GR_VTK_SINK_ASCII) {
        char t[16];
        snprintf(t, sizeof t, "%ld", (long)x);
        vtk_sink_text(s, t);
    } else {
        vtk_sink_u64(s, (uint64_t)(uint32_t)x, 4);
    }
}

void gr_vtk_put_u8(gr_vtk_sink *s, unsigned x)
{
    if (s->mode == GR_VTK_SINK_ASCII) {
        char t[8];
        snprintf(t, sizeof t, "%u", x & 255u);
        vtk_sink_text(s, t);
    } else {
        vtk_sink_u64(s, x & 255u, 1);
    }
}

void gr_vtk_put_eol(gr_vtk_sink *s)
{
    if (s->mode == GR_VTK_SINK_ASCII && s->col > 0) {
        vtk_sink_room(s, 1);
        s->buf[s->n++] = '\n';
        s->col = 0;
    }
}

void gr_vtk_sink_flush(gr_vtk_sink *s)
{
    gr_vtk_put_eol(s);
    gr_wfile_write(s->w, s->buf, s->n);
    s->n = 0;
}

/* ===================================================================== */
/* shared: scalar types                                                   */
/* ===================================================================== */

static int vtk_ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

int gr_vtk_type_legacy(const char *s)
{
    static const struct {
        const char *name;
        int t;
    } tab[] = {
        {"char", GR_VTK_T_I8},           {"signed_char", GR_VTK_T_I8},
        {"unsigned_char", GR_VTK_T_U8},  {"short", GR_VTK_T_I16},
        {"unsigned_short", GR_VTK_T_U16}, {"int", GR_VTK_T_I32},
        {"unsigned_int", GR_VTK_T_U32},  {"long", GR_VTK_T_I64},
        {"unsigned_long", GR_VTK_T_U64}, {"vtkidtype", GR_VTK_T_I64},
        {"float", GR_VTK_T_F32},         {"double", GR_VTK_T_F64},
        {"vtktypeint8", GR_VTK_T_I8},    {"vtktypeuint8", GR_VTK_T_U8},
        {"vtktypeint16", GR_VTK_T_I16},  {"vtktypeuint16", GR_VTK_T_U16},
        {"vtktypeint32", GR_VTK_T_I32},  {"vtktypeuint32", GR_VTK_T_U32},
        {"vtktypeint64", GR_VTK_T_I64},  {"vtktypeuint64", GR_VTK_T_U64},
        {"vtktypefloat32", GR_VTK_T_F32}, {"vtktypefloat64", GR_VTK_T_F64},
    };
    size_t i;
    for (i = 0; i < sizeof tab / sizeof tab[0]; i++)
        if (vtk_ieq(s, tab[i].name))
            return tab[i].t;
    return GR_VTK_T_NONE;
}

int gr_vtk_type_xml(const char *s, size_t len)
{
    static const struct {
        const char *name;
        int t;
    } tab[] = {
        {"Int8", GR_VTK_T_I8},   {"UInt8", GR_VTK_T_U8},   {"Int16", GR_VTK_T_I16},
        {"UInt16", GR_VTK_T_U16}, {"Int32", GR_VTK_T_I32}, {"UInt32", GR_VTK_T_U32},
        {"Int64", GR_VTK_T_I64}, {"UInt64", GR_VTK_T_U64}, {"Float32", GR_VTK_T_F32},
        {"Float64", GR_VTK_T_F64},
    };
    size_t i;
    for (i = 0; i < sizeof tab / sizeof tab[0]; i++)
        if (strlen(tab[i].name) == len && memcmp(tab[i].name, s, len) == 0)
            return tab[i].t;
    return GR_VTK_T_NONE;
}

int gr_vtk_type_size(int t)
{
    static const int sz[] = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
    return t > 0 && t <= GR_VTK_T_F64 ? sz[t] : 0;
}

int gr_vtk_type_is_float(int t)
{
    return t == GR_VTK_T_F32 || t == GR_VTK_T_F64;
}

static uint64_t vtk_raw_bits(const unsigned char *p, int w, int big)
{
    uint64_t u = 0;
    int i;
    for (i = 0; i < w; i++)
        u |= (uint64_t)p[big ? w - 1 - i : i] << (8 * i);
    return u;
}

double gr_vtk_raw_f64(const unsigned char *p, int t, int big)
{
    uint64_t u = vtk_raw_bits(p, gr_vtk_type_size(t), big);
    switch (t) {
    case GR_VTK_T_I8: return (double)(int8_t)(uint8_t)u;
    case GR_VTK_T_U8: return (double)(uint8_t)u;
    case GR_VTK_T_I16: return (double)(int16_t)(uint16_t)u;
    case GR_VTK_T_U16: return (double)(uint16_t)u;
    case GR_VTK_T_I32: return (double)(int32_t)(uint32_t)u;
    case GR_VTK_T_U32: return (double)(uint32_t)u;
    case GR_VTK_T_I64: return (double)(int64_t)u;
    case GR_VTK_T_U64: return (double)u;
    case GR_VTK_T_F32: {
        uint32_t b = (uint32_t)u;
        float f;
        memcpy(&f, &b, 4);
        return (double)f;
    }
    case GR_VTK_T_F64: {
        double d;
        memcpy(&d, &u, 8);
        return d;
    }
    default: return 0.0;
    }
}

static int vtk_f64_to_i64(double d, int64_t *v)
{
    if (!(d > -4.6e18 && d < 4.6e18) || d != floor(d))
        return -1;
    *v = (int64_t)d;
    return 0;
}

int gr_vtk_raw_i64(const unsigned char *p, int t, int big, int64_t *v)
{
    uint64_t u;
    if (gr_vtk_type_is_float(t))
        return vtk_f64_to_i64(gr_vtk_raw_f64(p, t, big), v);
    u = vtk_raw_bits(p, gr_vtk_type_size(t), big);
    switch (t) {
    case GR_VTK_T_I8: *v = (int8_t)(uint8_t)u; return 0;
    case GR_VTK_T_U8: *v = (uint8_t)u; return 0;
    case GR_VTK_T_I16: *v = (int16_t)(uint16_t)u; return 0;
    case GR_VTK_T_U16: *v = (uint16_t)u; return 0;
    case GR_VTK_T_I32: *v = (int32_t)(uint32_t)u; return 0;
    case GR_VTK_T_U32: *v = (uint32_t)u; return 0;
    case GR_VTK_T_I64:
    case GR_VTK_T_U64:
        if (u >= ((uint64_t)1 << 62) && u <= (uint64_t)0 - ((uint64_t)1 << 62))
            return -1;
        *v = (int64_t)u;
        return 0;
    default: return -1;
    }
}

int gr_vtk_text_i64(const char *tok, int64_t *v)
{
    char *e;
    long long x;
    double d;
    errno = 0;
    x = strtoll(tok, &e, 10);
    if (e != tok && *e == '\0' && errno == 0) {
        *v = (int64_t)x;
        return 0;
    }
    d = strtod(tok, &e);
    if (e == tok || *e != '\0')
        return -1;
    return vtk_f64_to_i64(d, v);
}

/* ===================================================================== */
/* shared: cells to mesh                                                  */
/* ===================================================================== */

static int vtk_count_add(gr_ctx *ctx, const char *name, int32_t *count, int64_t k,
                         const char *what)
{
    if (k > INT32_MAX - (int64_t)*count)
        return gr_error(ctx, GR_ERANGE, "%s: more than %d %s", name, (int)INT32_MAX, what);
    *count += (int32_t)k;
    return GR_OK;
}

static int vtk_alloc_i32(gr_ctx *ctx, int32_t **p, int64_t n, int nv)
{
    *p = NULL;
    if (n == 0)
        return GR_OK;
    *p = (int32_t *)gr_alloc(ctx, (size_t)n * (size_t)nv, sizeof(int32_t));
    return *p ? GR_OK : GR_ENOMEM;
}

int gr_vtk_build_mesh(gr_ctx *ctx, const char *name, const gr_vtk_cells *cs, gr_mesh *out)
{
    static const int voxel_perm[8] = {0, 1, 3, 2, 4, 5, 7, 6};
    static const int pixel_perm[4] = {0, 1, 3, 2};
    int64_t c, j;
    int32_t itri = 0, iquad = 0, ik[4] = {0, 0, 0, 0};
    int k;
    int32_t ntri = 0, nquad = 0, nk[4] = {0, 0, 0, 0};
    /* pass 1: check node counts and count what each cell becomes */
    for (c = 0; c < cs->ncell; c++) {
        int64_t n = cs->off[c + 1] - cs->off[c];
        int t = cs->type[c], want = -1;
        switch (t) {
        case 0: /* VTK_EMPTY_CELL */
        case GR_VTK_VERTEX:
        case GR_VTK_POLY_VERTEX:
        case GR_VTK_LINE:
        case GR_VTK_POLY_LINE: break;
        case GR_VTK_TRIANGLE: want = 3; GR_TRY(vtk_count_add(ctx, name, &ntri, 1, "triangles")); break;
        case GR_VTK_TRIANGLE_STRIP:
            if (n < 3)
                return gr_error(ctx, GR_EFORMAT, "%s: cell %lld: triangle strip of %lld nodes",
                                name, (long long)c, (long long)n);
            GR_TRY(vtk_count_add(ctx, name, &ntri, n - 2, "triangles"));
            break;
        case GR_VTK_POLYGON:
            if (n == 3)
                GR_TRY(vtk_count_add(ctx, name, &ntri, 1, "triangles"));
            else if (n == 4)
                GR_TRY(vtk_count_add(ctx, name, &nquad, 1, "quads"));
            else
                return gr_error(ctx, GR_EUNSUPPORTED,
                                "%s: cell %lld: polygon of %lld nodes (only 3 or 4 supported)",
                                name, (long long)c, (long long)n);
            break;
        case GR_VTK_PIXEL:
        case GR_VTK_QUAD: want = 4; GR_TRY(vtk_count_add(ctx, name, &nquad, 1, "quads")); break;
        case GR_VTK_TETRA: want = 4; GR_TRY(vtk_count_add(ctx, name, &nk[GR_TET], 1, "tetrahedra")); break;
        case GR_VTK_PYRAMID: want = 5; GR_TRY(vtk_count_add(ctx, name, &nk[GR_PYR], 1, "pyramids")); break;
        case GR_VTK_WEDGE: want = 6; GR_TRY(vtk_count_add(ctx, name, &nk[GR_PRI], 1, "prisms")); break;
        case GR_VTK_VOXEL:
        case GR_VTK_HEXAHEDRON: want = 8; GR_TRY(vtk_count_add(ctx, name, &nk[GR_HEX], 1, "hexahedra")); break;
        default:
            return gr_error(ctx, GR_EUNSUPPORTED,
                            "%s: cell %lld has VTK type %d (only linear cells are supported)",
                            name, (long long)c, t);
        }
        if (want >= 0 && n != want)
            return gr_error(ctx, GR_EFORMAT, "%s: cell %lld of VTK type %d has %lld nodes, not %d",
                            name, (long long)c, t, (long long)n, want);
        for (j = cs->off[c]; j < cs->off[c + 1]; j++)
            if (cs->conn[j] < 0 || cs->conn[j] >= out->nnode)
                return gr_error(ctx, GR_ERANGE,
                                "%s: cell %lld: node id %lld outside [0, %d) (0-based)", name,
                                (long long)c, (long long)cs->conn[j], (int)out->nnode);
    }
    GR_TRY(vtk_alloc_i32(ctx, &out->tri, ntri, 3));
    GR_TRY(vtk_alloc_i32(ctx, &out->tri_zone, ntri, 1));
    GR_TRY(vtk_alloc_i32(ctx, &out->quad, nquad, 4));
    GR_TRY(vtk_alloc_i32(ctx, &out->quad_zone, nquad, 1));
    GR_TRY(vtk_alloc_i32(ctx, &out->tet, nk[GR_TET], 4));
    GR_TRY(vtk_alloc_i32(ctx, &out->pyr, nk[GR_PYR], 5));
    GR_TRY(vtk_alloc_i32(ctx, &out->pri, nk[GR_PRI], 6));
    GR_TRY(vtk_alloc_i32(ctx, &out->hex, nk[GR_HEX], 8));
    out->ntri = ntri;
    out->nquad = nquad;
    out->ntet = nk[GR_TET];
    out->npyr = nk[GR_PYR];
    out->npri = nk[GR_PRI];
    out->nhex = nk[GR_HEX];
    /* pass 2: fill */
    for (c = 0; c < cs->ncell; c++) {
        const int64_t *v = cs->conn + cs->off[c];
        int64_t n = cs->off[c + 1] - cs->off[c];
        int32_t zone = cs->zone ? cs->zone[c] : 1;
        int t = cs->type[c], i;
        switch (t) {
        case GR_VTK_TRIANGLE_STRIP:
            for (j = 0; j + 2 < n; j++) { /* every other triangle flips back */
                int32_t *f = out->tri + 3 * (size_t)itri;
                f[0] = (int32_t)v[j + (j & 1)];
                f[1] = (int32_t)v[j + 1 - (j & 1)];
                f[2] = (int32_t)v[j + 2];
                out->tri_zone[itri++] = zone;
            }
            break;
        case GR_VTK_TRIANGLE:
        case GR_VTK_POLYGON:
        case GR_VTK_QUAD:
        case GR_VTK_PIXEL:
            if (n == 3) {
                for (i = 0; i < 3; i++)
                    out->tri[3 * (size_t)itri + i] = (int32_t)v[i];
                out->tri_zone[itri++] = zone;
            } else {
                for (i = 0; i < 4; i++)
                    out->quad[4 * (size_t)iquad + i] =
                        (int32_t)v[t == GR_VTK_PIXEL ? pixel_perm[i] : i];
                out->quad_zone[iquad++] = zone;
            }
            break;
        case GR_VTK_TETRA:
        case GR_VTK_PYRAMID:
        case GR_VTK_WEDGE:
        case GR_VTK_HEXAHEDRON:
        case GR_VTK_VOXEL:
            k = t == GR_VTK_TETRA ? GR_TET : t == GR_VTK_PYRAMID ? GR_PYR
                : t == GR_VTK_WEDGE ? GR_PRI : GR_HEX;
            {
                int nv = gr_kind_nodes(k);
                int32_t *e = gr_mesh_conn(out, k) + (size_t)ik[k] * (size_t)nv;
                for (i = 0; i < nv; i++)
                    e[vtk_perm[k][i]] = (int32_t)v[t == GR_VTK_VOXEL ? voxel_perm[i] : i];
                ik[k]++;
            }
            break;
        default: break;
        }
    }
    return GR_OK;
}

/* ===================================================================== */
/* legacy writer                                                          */
/* ===================================================================== */

/* The arrays of a FIELD block (header written by the caller). */
static void vtk_write_fields(gr_vtk_sink *s, gr_wfile *w, const gr_field *f, int32_t nf,
                             int64_t n, int64_t ndata, int binary)
{
    int32_t i, k;
    int64_t e;
    for (i = 0; i < nf; i++) {
        char name[GR_NAME_MAX * 2];
        gr_vtk_field_name(name, sizeof name, f[i].name, i);
        gr_wfile_printf(w, "%s %d %lld double\n", name, (int)f[i].ncomp, (long long)n);
        for (e = 0; e < n; e++) {
            for (k = 0; k < f[i].ncomp; k++)
                gr_vtk_put_f64(s, e < ndata ? f[i].data[e * f[i].ncomp + k] : 0.0);
            gr_vtk_put_eol(s);
        }
        gr_vtk_sink_flush(s);
        if (binary)
            gr_wfile_puts(w, "\n");
    }
}

int gr_vtk_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{
    int binary = o->binary == 1;
    int64_t ncell = gr_vtk_ncell(m), c, size = 0;
    int32_t i, nodes[8], zone;
    int type, kind, nv, j;
    const int32_t *u;
    gr_vtk_sink s;
    GR_TRY(gr_vtk_check_fields(ctx, m, o, !binary));
    gr_vtk_sink_init(&s, w, binary ? GR_VTK_SINK_BE : GR_VTK_SINK_ASCII);
    gr_wfile_printf(w,
                    "# vtk DataFile Version 3.0\n"
                    "graft mesh: %d nodes, %lld elements, %d triangles, %d quads\n"
                    "%s\nDATASET UNSTRUCTURED_GRID\nPOINTS %d double\n",
                    (int)m->nnode, (long long)gr_mesh_nelem(m), (int)m->ntri, (int)m->nquad,
                    binary ? "BINARY" : "ASCII", (int)m->nnode);
    for (i = 0; i < m->nnode; i++) {
        for (j = 0; j < 3; j++)
            gr_vtk_put_f64(&s, m->xyz[3 * (size_t)i + j]);
        gr_vtk_put_eol(&s);
    }
    gr_vtk_sink_flush(&s);
    for (c = 0; c < ncell; c++)
        size += 1 + gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
    gr_wfile_printf(w, "%sCELLS %lld %lld\n", binary ? "\n" : "", (long long)ncell,
                    (long long)size);
    for (c = 0; c < ncell; c++) {
        nv = gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
        gr_vtk_put_i32(&s, nv);
        for (j = 0; j < nv; j++)
            gr_vtk_put_i32(&s, nodes[j]);
        gr_vtk_put_eol(&s);
    }
    gr_vtk_sink_flush(&s);
    gr_wfile_printf(w, "%sCELL_TYPES %lld\n", binary ? "\n" : "", (long long)ncell);
    for (c = 0; c < ncell; c++) {
        gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
        gr_vtk_put_i32(&s, type);
        gr_vtk_put_eol(&s);
    }
    gr_vtk_sink_flush(&s);
    gr_wfile_printf(w, "%sCELL_DATA %lld\nSCALARS zone int 1\nLOOKUP_TABLE default\n",
                    binary ? "\n" : "", (long long)ncell);
    for (c = 0; c < ncell; c++) {
        gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
        gr_vtk_put_i32(&s, zone);
    }
    gr_vtk_sink_flush(&s);
    /* VTK's legacy reader keeps only the first SCALARS of a section unless
     * told otherwise; FIELD arrays are always read */
    gr_wfile_printf(w, "%sFIELD FieldData %d\nkind 1 %lld int\n", binary ? "\n" : "",
                    2 + (int)o->ncell_field, (long long)ncell);
    for (c = 0; c < ncell; c++) {
        gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
        gr_vtk_put_i32(&s, type);
    }
    gr_vtk_sink_flush(&s);
    gr_wfile_printf(w, "%squality 1 %lld double\n", binary ? "\n" : "", (long long)ncell);
    for (c = 0; c < ncell; c++)
        gr_vtk_put_f64(&s, gr_vtk_cell_quality(m, c));
    gr_vtk_sink_flush(&s);
    if (binary)
        gr_wfile_puts(w, "\n");
    vtk_write_fields(&s, w, o->cell_field, o->ncell_field, ncell, gr_mesh_nelem(m), binary);
    if (o->npoint_field > 0) {
        gr_wfile_printf(w, "POINT_DATA %d\nFIELD FieldData %d\n", (int)m->nnode,
                        (int)o->npoint_field);
        vtk_write_fields(&s, w, o->point_field, o->npoint_field, m->nnode, m->nnode, binary);
    }
    return GR_OK;
}

/* ===================================================================== */
/* legacy reader                                                          */
/* ===================================================================== */

/* One list of cells as read: types (NULL for polydata: one implied type),
 * start offsets (n + 1) and node ids. */
typedef struct vtkr_list {
    int64_t n;
    int64_t *off;
    int64_t *conn;
    int32_t *type;
    int implied;
} vtkr_list;

typedef struct vtkr {
    gr_lex lx;
    gr_ctx *ctx;
    const char *name;
    const char *buf;
    size_t len;
    int binary;
    int major;
    int polydata;
    int32_t npts;
    double *xyz;
    vtkr_list ug;       /* CELLS */
    int64_t ntypes;
    int32_t *types;     /* CELL_TYPES */
    vtkr_list pd[4];    /* VERTICES, LINES, POLYGONS, TRIANGLE_STRIPS */
    int64_t nzone;
    int32_t *zone;
    int mode;           /* 0 none, 1 point data, 2 cell data */
    int64_t nattr;      /* entries of the current attribute section */
} vtkr;

/* "name:line: msg" in ASCII files; "name: byte N (line L): msg" in binary
 * ones, where line numbers stop meaning much after the first block. */
static int vtkr_err(vtkr *r, int code, const char *fmt, ...) GR_PRINTF(3, 4);
static int vtkr_err(vtkr *r, int code, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (r->binary)
        return gr_error(r->ctx, code, "%s: byte %lld (line %ld): %s", r->name,
                        (long long)(r->lx.p - r->buf), r->lx.line, msg);
    return gr_error(r->ctx, code, "%s:%ld: %s", r->name, r->lx.line, msg);
}

static int vtkr_token(vtkr *r, char *tok, size_t n, const char *what)
{
    return gr_lex_token(&r->lx, tok, n, what);
}

static int vtkr_count(vtkr *r, int64_t hi, int64_t *v, const char *what)
{
    return gr_lex_int_range(&r->lx, 0, hi, v, what);
}

/* Binary data starts after the newline that ends the keyword line. */
static int vtkr_begin_data(vtkr *r)
{
    if (r->binary) {
        if (!gr_lex_at_eol(&r->lx))
            return vtkr_err(r, GR_EFORMAT, "unexpected text before binary data");
        gr_lex_next_line(&r->lx);
    }
    return GR_OK;
}

/* n values of type t into d (doubles), iv (integers) or nowhere (skip). */
static int vtkr_values(vtkr *r, int t, int64_t n, double *d, int64_t *iv, const char *what)
{
    int64_t i;
    size_t left = (size_t)(r->lx.end - r->lx.p);
    if (r->binary) {
        int w = gr_vtk_type_size(t), big = 1;
        const unsigned char *p = (const unsigned char *)r->lx.p;
        if (n < 0 || (uint64_t)n > left / (size_t)w)
            return vtkr_err(r, GR_EFORMAT, "truncated: %lld %s of %d bytes need more than the "
                            "%zu bytes left", (long long)n, what, w, left);
        for (i = 0; i < n; i++, p += w) {
            if (d)
                d[i] = gr_vtk_raw_f64(p, t, big);
            else if (iv && gr_vtk_raw_i64(p, t, big, &iv[i]) != 0)
                return vtkr_err(r, GR_EFORMAT, "%s %lld is not an integer in range", what,
                                (long long)i);
        }
        r->lx.p = (const char *)p;
        return GR_OK;
    }
    if (n < 0 || (uint64_t)n > left / 2 + 1)
        return vtkr_err(r, GR_EFORMAT, "truncated: %lld %s cannot fit in the %zu bytes left",
                        (long long)n, what, left);
    for (i = 0; i < n; i++) {
        char tok[128], *e;
        GR_TRY(vtkr_token(r, tok, sizeof tok, what));
        if (d) {
            d[i] = strtod(tok, &e);
            if (e == tok || *e != '\0')
                return vtkr_err(r, GR_EFORMAT, "expected a number for %s, found '%.40s'", what,
                                tok);
        } else if (iv && gr_vtk_text_i64(tok, &iv[i]) != 0) {
            return vtkr_err(r, GR_EFORMAT, "expected an integer for %s, found '%.40s'", what, tok);
        }
    }
    return GR_OK;
}

/* Allocate n entries of esz bytes for data whose file form takes at least
 * minbytes per entry (ASCII: 2, a digit and a blank), so a count in the
 * file can never ask for more than the file could hold. */
static int vtkr_alloc(vtkr *r, void *out, int64_t n, size_t esz, int t, const char *what)
{
    size_t left = (size_t)(r->lx.end - r->lx.p);
    size_t minb = r->binary ? (size_t)gr_vtk_type_size(t) : 2;
    void *p;
    if (n < 0 || (uint64_t)n > left / minb + 1)
        return vtkr_err(r, GR_EFORMAT, "%lld %s cannot fit in the %zu bytes left", (long long)n,
                        what, left);
    p = gr_alloc(r->ctx, n > 0 ? (size_t)n : 1, esz);
    if (!p) {
        gr_error_prefix(r->ctx, r->name);
        return GR_ENOMEM;
    }
    memcpy(out, &p, sizeof p);
    return GR_OK;
}

static int vtkr_type(vtkr *r, int *t)
{
    char tok[64];
    GR_TRY(vtkr_token(r, tok, sizeof tok, "data type"));
    *t = gr_vtk_type_legacy(tok);
    if (*t == GR_VTK_T_NONE)
        return vtkr_err(r, GR_EUNSUPPORTED, "unsupported data type '%s'", tok);
    return GR_OK;
}

static int vtkr_points(vtkr *r)
{
    int64_t n;
    int t;
    if (r->xyz)
        return vtkr_err(r, GR_EFORMAT, "second POINTS section");
    GR_TRY(vtkr_count(r, INT32_MAX, &n, "point count"));
    GR_TRY(vtkr_type(r, &t));
    GR_TRY(vtkr_begin_data(r));
    GR_TRY(vtkr_alloc(r, &r->xyz, 3 * n, sizeof(double), t, "point coordinates"));
    r->npts = (int32_t)n;
    return vtkr_values(r, t, 3 * n, r->xyz, NULL, "point coordinate");
}

/* CELLS-like section: "KEY n size" then either size integers (count, ids,
 * count, ids, ...) or, from version 5, OFFSETS and CONNECTIVITY arrays. */
static int vtkr_cells(vtkr *r, vtkr_list *L, int implied)
{
    int64_t a, b, i, c, pos;
    if (L->off)
        return vtkr_err(r, GR_EFORMAT, "second cell section of the same kind");
    L->implied = implied;
    GR_TRY(vtkr_count(r, INT64_MAX / 16, &a, "cell count"));
    GR_TRY(vtkr_count(r, INT64_MAX / 16, &b, "cell list size"));
    if (r->major >= 5) {
        char tok[32];
        int t;
        if (a < 1 && b > 0)
            return vtkr_err(r, GR_EFORMAT, "no offsets for %lld connectivity entries",
                            (long long)b);
        L->n = a > 0 ? a - 1 : 0;
        GR_TRY(vtkr_token(r, tok, sizeof tok, "OFFSETS"));
        if (!vtk_ieq(tok, "OFFSETS"))
            return vtkr_err(r, GR_EFORMAT, "expected OFFSETS, found '%.20s'", tok);
        GR_TRY(vtkr_type(r, &t));
        GR_TRY(vtkr_begin_data(r));
        GR_TRY(vtkr_alloc(r, &L->off, L->n + 1, sizeof(int64_t), t, "cell offsets"));
        L->off[0] = 0;
        if (a > 0)
            GR_TRY(vtkr_values(r, t, a, NULL, L->off, "cell offset"));
        for (i = 0; i < L->n; i++)
            if (L->off[i + 1] < L->off[i])
                return vtkr_err(r, GR_EFORMAT, "cell offsets decrease at cell %lld", (long long)i);
        if (L->off[0] != 0 || L->off[L->n] != b)
            return vtkr_err(r, GR_EFORMAT, "cell offsets run from %lld to %lld, not 0 to %lld",
                            (long long)L->off[0], (long long)L->off[L->n], (long long)b);
        GR_TRY(vtkr_token(r, tok, sizeof tok, "CONNECTIVITY"));
        if (!vtk_ieq(tok, "CONNECTIVITY"))
            return vtkr_err(r, GR_EFORMAT, "expected CONNECTIVITY, found '%.20s'", tok);
        GR_TRY(vtkr_type(r, &t));
        GR_TRY(vtkr_begin_data(r));
        GR_TRY(vtkr_alloc(r, &L->conn, b, sizeof(int64_t), t, "cell connectivity"));
        return vtkr_values(r, t, b, NULL, L->conn, "node id");
    }
    GR_TRY(vtkr_begin_data(r));
    if (a > b)
        return vtkr_err(r, GR_EFORMAT, "%lld cells in a list of %lld entries", (long long)a,
                        (long long)b);
    L->n = a;
    GR_TRY(vtkr_alloc(r, &L->off, a + 1, sizeof(int64_t), GR_VTK_T_I32, "cells"));
    GR_TRY(vtkr_alloc(r, &L->conn, b, sizeof(int64_t), GR_VTK_T_I32, "cell list entries"));
    GR_TRY(vtkr_values(r, GR_VTK_T_I32, b, NULL, L->conn, "cell list entry"));
    /* compact in place: drop the counts, keep start offsets */
    for (c = 0, pos = 0, i = 0; c < a; c++) {
        int64_t k = pos < b ? L->conn[pos] : -1, j;
        if (k < 0 || k > b - pos - 1)
            return vtkr_err(r, GR_EFORMAT, "cell %lld: node count %lld does not fit the list",
                            (long long)c, (long long)k);
        L->off[c] = i;
        for (j = 0; j < k; j++)
            L->conn[i++] = L->conn[pos + 1 + j];
        pos += k + 1;
    }
    L->off[a] = i;
    if (pos != b)
        return vtkr_err(r, GR_EFORMAT, "cell list has %lld entries, %lld cells use %lld",
                        (long long)b, (long long)a, (long long)pos);
    return GR_OK;
}

static int vtkr_cell_types(vtkr *r)
{
    int64_t n, i, *tmp;
    int rc;
    if (r->types)
        return vtkr_err(r, GR_EFORMAT, "second CELL_TYPES section");
    GR_TRY(vtkr_count(r, INT64_MAX / 16, &n, "cell count"));
    GR_TRY(vtkr_begin_data(r));
    GR_TRY(vtkr_alloc(r, &tmp, n, sizeof(int64_t), GR_VTK_T_I32, "cell types"));
    r->types = (int32_t *)gr_alloc(r->ctx, n > 0 ? (size_t)n : 1, sizeof(int32_t));
    if (!r->types) {
        gr_free(r->ctx, tmp);
        return GR_ENOMEM;
    }
    rc = vtkr_values(r, GR_VTK_T_I32, n, NULL, tmp, "cell type");
    for (i = 0; rc == GR_OK && i < n; i++) {
        if (tmp[i] < 0 || tmp[i] > 255)
            rc = vtkr_err(r, GR_EFORMAT, "cell %lld: bad cell type %lld", (long long)i,
                          (long long)tmp[i]);
        else
            r->types[i] = (int32_t)tmp[i];
    }
    r->ntypes = n;
    gr_free(r->ctx, tmp);
    return rc;
}

static int64_t vtkr_ncell(const vtkr *r)
{
    if (!r->polydata)
        return r->ug.n;
    return r->pd[0].n + r->pd[1].n + r->pd[2].n + r->pd[3].n;
}

/* Values of one attribute array: capture a one-component "zone" in cell
 * data, skip everything else. */
static int vtkr_array(vtkr *r, const char *aname, int t, int64_t ncomp, int64_t ntuple)
{
    int64_t total, i;
    if (ncomp < 1 || ntuple < 0 || ncomp > (INT64_MAX / 16) / (ntuple > 0 ? ntuple : 1))
        return vtkr_err(r, GR_EFORMAT, "bad array size for '%.40s'", aname);
    total = ncomp * ntuple;
    if (r->mode == 2 && ncomp == 1 && strcmp(aname, "zone") == 0 && !r->zone) {
        int64_t *tmp;
        int rc;
        GR_TRY(vtkr_alloc(r, &tmp, total, sizeof(int64_t), t, "zone tags"));
        rc = vtkr_values(r, t, total, NULL, tmp, "zone tag");
        if (rc == GR_OK) {
            r->zone = (int32_t *)gr_alloc(r->ctx, total > 0 ? (size_t)total : 1, sizeof(int32_t));
            if (!r->zone)
                rc = GR_ENOMEM;
        }
        for (i = 0; rc == GR_OK && i < total; i++) {
            if (tmp[i] < INT32_MIN || tmp[i] > INT32_MAX)
                rc = vtkr_err(r, GR_ERANGE, "zone tag %lld out of range", (long long)tmp[i]);
            else
                r->zone[i] = (int32_t)tmp[i];
        }
        r->nzone = total;
        gr_free(r->ctx, tmp);
        return rc;
    }
    return vtkr_values(r, t, total, NULL, NULL, "attribute value");
}

static int vtkr_field(vtkr *r)
{
    char tok[256];
    int64_t narr, a;
    GR_TRY(vtkr_token(r, tok, sizeof tok, "field name"));
    GR_TRY(vtkr_count(r, 1 << 20, &narr, "field array count"));
    for (a = 0; a < narr; a++) {
        int64_t ncomp, ntuple;
        int t;
        GR_TRY(vtkr_token(r, tok, sizeof tok, "array name"));
        if (strcmp(tok, "NULL_ARRAY") == 0)
            continue;
        GR_TRY(vtkr_count(r, 1 << 20, &ncomp, "component count"));
        GR_TRY(vtkr_count(r, INT64_MAX / 16, &ntuple, "tuple count"));
        GR_TRY(vtkr_type(r, &t));
        GR_TRY(vtkr_begin_data(r));
        GR_TRY(vtkr_array(r, tok, t, ncomp, ntuple));
        /* version 5.1 may follow an array with a METADATA block */
        if (gr_lex_skip(&r->lx) && r->lx.end - r->lx.p >= 8 &&
            strncmp(r->lx.p, "METADATA", 8) == 0) {
            GR_TRY(vtkr_token(r, tok, sizeof tok, "METADATA"));
            gr_lex_next_line(&r->lx);
            while (r->lx.p < r->lx.end && !gr_lex_at_eol(&r->lx))
                gr_lex_next_line(&r->lx);
        }
    }
    return GR_OK;
}

static int vtkr_attribute(vtkr *r, const char *kw)
{
    char aname[256], tok[64];
    int t;
    int64_t ncomp = 1, n = r->nattr;
    if (vtk_ieq(kw, "FIELD"))
        return vtkr_field(r);
    if (vtk_ieq(kw, "LOOKUP_TABLE")) {
        GR_TRY(vtkr_token(r, aname, sizeof aname, "table name"));
        GR_TRY(vtkr_count(r, INT64_MAX / 16, &n, "table size"));
        GR_TRY(vtkr_begin_data(r));
        return vtkr_values(r, r->binary ? GR_VTK_T_U8 : GR_VTK_T_F32, 4 * n, NULL, NULL,
                           "table entry");
    }
    GR_TRY(vtkr_token(r, aname, sizeof aname, "array name"));
    if (vtk_ieq(kw, "COLOR_SCALARS")) {
        GR_TRY(vtkr_count(r, 1 << 20, &ncomp, "component count"));
        GR_TRY(vtkr_begin_data(r));
        return vtkr_array(r, aname, r->binary ? GR_VTK_T_U8 : GR_VTK_T_F32, ncomp, n);
    }
    if (vtk_ieq(kw, "TEXTURE_COORDINATES"))
        GR_TRY(vtkr_count(r, 3, &ncomp, "dimension"));
    GR_TRY(vtkr_type(r, &t));
    if (vtk_ieq(kw, "SCALARS")) {
        if (!gr_lex_at_eol(&r->lx))
            GR_TRY(vtkr_count(r, 1 << 20, &ncomp, "component count"));
        GR_TRY(vtkr_token(r, tok, sizeof tok, "LOOKUP_TABLE"));
        if (!vtk_ieq(tok, "LOOKUP_TABLE"))
            return vtkr_err(r, GR_EFORMAT, "expected LOOKUP_TABLE after SCALARS, found '%.20s'",
                            tok);
        GR_TRY(vtkr_token(r, tok, sizeof tok, "table name"));
    } else if (vtk_ieq(kw, "VECTORS") || vtk_ieq(kw, "NORMALS")) {
        ncomp = 3;
    } else if (vtk_ieq(kw, "TENSORS")) {
        ncomp = 9;
    } else if (vtk_ieq(kw, "TENSORS6")) {
        ncomp = 6;
    } else if (!vtk_ieq(kw, "GLOBAL_IDS") && !vtk_ieq(kw, "PEDIGREE_IDS") &&
               !vtk_ieq(kw, "TEXTURE_COORDINATES")) {
        return vtkr_err(r, GR_EFORMAT, "unknown keyword '%.40s'", kw);
    }
    GR_TRY(vtkr_begin_data(r));
    return vtkr_array(r, aname, t, ncomp, n);
}

static int vtkr_header(vtkr *r)
{
    static const char magic[] = "# vtk datafile version";
    size_t k = sizeof magic - 1, i;
    const char *p = r->lx.p;
    char tok[64];
    if (r->len < k)
        return vtkr_err(r, GR_EFORMAT, "not a VTK legacy file (no '# vtk DataFile Version')");
    for (i = 0; i < k; i++)
        if (tolower((unsigned char)p[i]) != magic[i])
            return vtkr_err(r, GR_EFORMAT, "not a VTK legacy file (no '# vtk DataFile Version')");
    r->lx.p += k;
    GR_TRY(vtkr_token(r, tok, sizeof tok, "version"));
    r->major = atoi(tok);
    if (r->major < 1 || r->major > 5)
        return vtkr_err(r, GR_EUNSUPPORTED, "unsupported version '%.20s'", tok);
    gr_lex_next_line(&r->lx); /* rest of the version line */
    gr_lex_next_line(&r->lx); /* title */
    GR_TRY(vtkr_token(r, tok, sizeof tok, "ASCII or BINARY"));
    if (vtk_ieq(tok, "ASCII"))
        r->binary = 0;
    else if (vtk_ieq(tok, "BINARY"))
        r->binary = 1;
    else
        return vtkr_err(r, GR_EFORMAT, "expected ASCII or BINARY, found '%.20s'", tok);
    GR_TRY(vtkr_token(r, tok, sizeof tok, "DATASET"));
    if (!vtk_ieq(tok, "DATASET"))
        return vtkr_err(r, GR_EFORMAT, "expected DATASET, found '%.20s'", tok);
    GR_TRY(vtkr_token(r, tok, sizeof tok, "dataset type"));
    if (vtk_ieq(tok, "POLYDATA"))
        r->polydata = 1;
    else if (!vtk_ieq(tok, "UNSTRUCTURED_GRID"))
        return vtkr_err(r, GR_EUNSUPPORTED,
                        "dataset '%.30s' (only UNSTRUCTURED_GRID and POLYDATA are read)", tok);
    return GR_OK;
}

static int vtkr_sections(vtkr *r)
{
    static const char *const pd_kw[4] = {"VERTICES", "LINES", "POLYGONS", "TRIANGLE_STRIPS"};
    static const int pd_type[4] = {GR_VTK_POLY_VERTEX, GR_VTK_POLY_LINE, GR_VTK_POLYGON,
                                   GR_VTK_TRIANGLE_STRIP};
    char kw[64];
    int i;
    while (gr_lex_skip(&r->lx)) {
        int done = 0;
        GR_TRY(vtkr_token(r, kw, sizeof kw, "keyword"));
        if (vtk_ieq(kw, "POINTS")) {
            GR_TRY(vtkr_points(r));
            continue;
        }
        if (vtk_ieq(kw, "METADATA")) {
            gr_lex_next_line(&r->lx);
            while (r->lx.p < r->lx.end && !gr_lex_at_eol(&r->lx))
                gr_lex_next_line(&r->lx);
            continue;
        }
        if (vtk_ieq(kw, "POINT_DATA") || vtk_ieq(kw, "CELL_DATA")) {
            int cell = vtk_ieq(kw, "CELL_DATA");
            int64_t want = cell ? vtkr_ncell(r) : r->npts;
            GR_TRY(vtkr_count(r, INT64_MAX / 16, &r->nattr, "entry count"));
            if (r->nattr != want)
                return vtkr_err(r, GR_EFORMAT, "%s %lld, but the dataset has %lld %s", kw,
                                (long long)r->nattr, (long long)want, cell ? "cells" : "points");
            r->mode = cell ? 2 : 1;
            continue;
        }
        if (r->mode != 0) {
            GR_TRY(vtkr_attribute(r, kw));
            continue;
        }
        if (vtk_ieq(kw, "FIELD")) { /* dataset field data: skip */
            GR_TRY(vtkr_field(r));
            continue;
        }
        if (!r->polydata && vtk_ieq(kw, "CELLS")) {
            GR_TRY(vtkr_cells(r, &r->ug, 0));
            continue;
        }
        if (!r->polydata && vtk_ieq(kw, "CELL_TYPES")) {
            GR_TRY(vtkr_cell_types(r));
            continue;
        }
        for (i = 0; r->polydata && i < 4 && !done; i++)
            if (vtk_ieq(kw, pd_kw[i])) {
                GR_TRY(vtkr_cells(r, &r->pd[i], pd_type[i]));
                done = 1;
            }
        if (!done)
            return vtkr_err(r, GR_EFORMAT, "unknown keyword '%.40s'", kw);
    }
    return GR_OK;
}

static void vtkr_free_list(gr_ctx *ctx, vtkr_list *L)
{
    gr_free(ctx, L->off);
    gr_free(ctx, L->conn);
    gr_free(ctx, L->type);
}

/* Polydata: one cell list in VTK's order (verts, lines, polys, strips). */
static int vtkr_merge_polydata(vtkr *r, vtkr_list *M)
{
    int64_t n = vtkr_ncell(r), nconn = 0, c = 0, j = 0, i, k;
    int l;
    for (l = 0; l < 4; l++)
        nconn += r->pd[l].n ? r->pd[l].off[r->pd[l].n] : 0;
    M->off = (int64_t *)gr_alloc(r->ctx, (size_t)n + 1, sizeof(int64_t));
    M->conn = (int64_t *)gr_alloc(r->ctx, nconn > 0 ? (size_t)nconn : 1, sizeof(int64_t));
    M->type = (int32_t *)gr_alloc(r->ctx, n > 0 ? (size_t)n : 1, sizeof(int32_t));
    if (!M->off || !M->conn || !M->type)
        return GR_ENOMEM;
    M->n = n;
    for (l = 0; l < 4; l++) {
        const vtkr_list *L = &r->pd[l];
        for (i = 0; i < L->n; i++, c++) {
            M->off[c] = j;
            M->type[c] = L->implied;
            for (k = L->off[i]; k < L->off[i + 1]; k++)
                M->conn[j++] = L->conn[k];
        }
    }
    M->off[n] = j;
    return GR_OK;
}

int gr_vtk_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{
    vtkr r;
    vtkr_list merged;
    gr_vtk_cells cs;
    int rc, l;
    memset(&r, 0, sizeof r);
    memset(&merged, 0, sizeof merged);
    r.ctx = ctx;
    r.name = name;
    r.buf = buf;
    r.len = len;
    gr_lex_init(&r.lx, ctx, name, buf, len);
    rc = vtkr_header(&r);
    if (rc == GR_OK)
        rc = vtkr_sections(&r);
    /* a file cut at a section boundary must not pass for a smaller mesh */
    if (rc == GR_OK && !r.xyz)
        rc = vtkr_err(&r, GR_EFORMAT, "no POINTS section");
    if (rc == GR_OK && !r.polydata && (!r.ug.off || !r.types))
        rc = vtkr_err(&r, GR_EFORMAT, "no CELLS or CELL_TYPES section");
    if (rc == GR_OK && !r.polydata && r.ntypes != r.ug.n)
        rc = vtkr_err(&r, GR_EFORMAT, "%lld cells but %lld cell types", (long long)r.ug.n,
                      (long long)r.ntypes);
    if (rc == GR_OK && r.zone && r.nzone != vtkr_ncell(&r))
        rc = vtkr_err(&r, GR_EFORMAT, "%lld zone tags for %lld cells", (long long)r.nzone,
                      (long long)vtkr_ncell(&r));
    if (rc == GR_OK && r.polydata)
        rc = vtkr_merge_polydata(&r, &merged);
    if (rc == GR_OK) {
        const vtkr_list *L = r.polydata ? &merged : &r.ug;
        int64_t zero = 0;
        cs.ncell = L->n;
        cs.type = r.polydata ? merged.type : r.types;
        cs.off = L->off ? L->off : &zero;
        cs.conn = L->conn;
        cs.zone = r.zone;
        out->nnode = r.npts;
        out->xyz = r.xyz;
        r.xyz = NULL;
        rc = gr_vtk_build_mesh(ctx, name, &cs, out);
    }
    gr_free(ctx, r.xyz);
    gr_free(ctx, r.types);
    gr_free(ctx, r.zone);
    vtkr_free_list(ctx, &r.ug);
    vtkr_free_list(ctx, &merged);
    for (l = 0; l < 4; l++)
        vtkr_free_list(ctx, &r.pd[l]);
    return rc;
}
