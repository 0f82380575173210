/* vtu.c - VTK XML unstructured grid files (.vtu).
 *
 * Format: "VTK File Formats", XML section (Kitware), and the VTK XML
 * format notes: <VTKFile type="UnstructuredGrid" version="1.0"
 * byte_order=... header_type="UInt64"> holding one <Piece> with PointData,
 * CellData, Points (3 components) and Cells (connectivity, offsets = end of
 * each cell's node list, types).  Binary data is either inline base64
 * (format="binary") or in <AppendedData encoding="raw"> after an '_', each
 * array preceded by its byte count in the header type.
 *
 * Writer: ASCII inline by default; with opts->binary == 1 appended raw
 * little-endian data with UInt64 headers (what VTK's own writer emits when
 * compression and encoding are off).  Cells, their order and node
 * permutations are those of vtk.h / vtk.c.
 * Reader: one Piece; ascii, inline base64, appended raw and appended base64
 * arrays of any scalar type, either byte order, UInt32 or UInt64 headers; no
 * compression (zlib/lz4 need a decompressor we do not have).
 * The XML scanner is minimal (elements, attributes, comments, processing
 * instructions) and bounded by the buffer end everywhere. */
#include "io/vtk.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "io/formats.h"
#include "mesh/mesh.h"

/* ===================================================================== */
/* writer                                                                 */
/* ===================================================================== */

enum { VTU_PFIELD, VTU_ZONE, VTU_KIND, VTU_QUALITY, VTU_CFIELD, VTU_POINTS, VTU_CONN,
       VTU_OFFS, VTU_TYPES };

typedef struct vtuw {
    gr_wfile *w;
    const gr_mesh *m;
    const gr_write_opts *o;
    int binary;
    int phase;         /* 0: XML (ASCII data inline), 1: appended data */
    uint64_t offset;   /* next appended offset */
    int64_t ncell, nconn;
} vtuw;

static void vtuw_name(gr_wfile *w, const char *name, int32_t i)
{
    char buf[GR_NAME_MAX * 6 + 16];
    size_t k = 0;
    for (; name && *name && k + 7 < sizeof buf; name++) {
        unsigned char c = (unsigned char)*name;
        const char *ent = c == '&' ? "&amp;" : c == '<' ? "&lt;" : c == '>' ? "&gt;"
                        : c == '"' ? "&quot;" : c == '\'' ? "&apos;" : NULL;
        if (ent) {
            memcpy(buf + k, ent, strlen(ent));
            k += strlen(ent);
        } else {
            buf[k++] = (c < ' ' || c >= 127) ? '_' : (char)c;
        }
    }
    buf[k] = '\0';
    if (k == 0)
        snprintf(buf, sizeof buf, "field%d", (int)i);
    gr_wfile_puts(w, buf);
}

/* Values and bytes per value of one array. */
static int64_t vtuw_count(const vtuw *v, int id, int32_t idx, int *width)
{
    *width = 8;
    switch (id) {
    case VTU_PFIELD: return (int64_t)v->m->nnode * v->o->point_field[idx].ncomp;
    case VTU_CFIELD: return v->ncell * v->o->cell_field[idx].ncomp;
    case VTU_ZONE:
    case VTU_KIND: *width = 4; return v->ncell;
    case VTU_QUALITY: return v->ncell;
    case VTU_POINTS: return 3 * (int64_t)v->m->nnode;
    case VTU_CONN: return v->nconn;
    case VTU_OFFS: return v->ncell;
    default: *width = 1; return v->ncell;
    }
}

static void vtuw_values(const vtuw *v, int id, int32_t idx, gr_vtk_sink *s)
{
    const gr_mesh *m = v->m;
    int64_t c, e, end = 0, nelem = gr_mesh_nelem(m);
    int32_t nodes[8], zone, k;
    int type, kind, nv, j;
    const int32_t *u;
    const gr_field *f = id == VTU_PFIELD ? &v->o->point_field[idx]
                      : id == VTU_CFIELD ? &v->o->cell_field[idx] : NULL;
    switch (id) {
    case VTU_PFIELD:
        for (e = 0; e < m->nnode; e++) {
            for (k = 0; k < f->ncomp; k++)
                gr_vtk_put_f64(s, f->data[e * f->ncomp + k]);
            gr_vtk_put_eol(s);
        }
        break;
    case VTU_CFIELD:
        for (e = 0; e < v->ncell; e++) {
            for (k = 0; k < f->ncomp; k++)
                gr_vtk_put_f64(s, e < nelem ? f->data[e * f->ncomp + k] : 0.0);
            gr_vtk_put_eol(s);
        }
        break;
    case VTU_POINTS:
        for (e = 0; e < m->nnode; e++) {
            for (j = 0; j < 3; j++)
                gr_vtk_put_f64(s, m->xyz[3 * e + j]);
            gr_vtk_put_eol(s);
        }
        break;
    case VTU_QUALITY:
        for (c = 0; c < v->ncell; c++)
            gr_vtk_put_f64(s, gr_vtk_cell_quality(m, c));
        break;
    default:
        for (c = 0; c < v->ncell; c++) {
            nv = gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
            end += nv;
            if (id == VTU_ZONE)
                gr_vtk_put_i32(s, zone);
            else if (id == VTU_KIND)
                gr_vtk_put_i32(s, type);
            else if (id == VTU_TYPES)
                gr_vtk_put_u8(s, (unsigned)type);
            else if (id == VTU_OFFS)
                gr_vtk_put_i64(s, end);
            else {
                for (j = 0; j < nv; j++)
                    gr_vtk_put_i64(s, nodes[j]);
                gr_vtk_put_eol(s);
            }
        }
    }
    gr_vtk_sink_flush(s);
}

static void vtuw_array(vtuw *v, int id, int32_t idx, const char *indent)
{
    static const char *const tname[] = {"Float64", "Int32", "Int32", "Float64", "Float64",
                                        "Float64", "Int64", "Int64", "UInt8"};
    static const char *const fixed[] = {NULL, "zone", "kind", "quality", NULL, NULL,
                                        "connectivity", "offsets", "types"};
    int width;
    int64_t n = vtuw_count(v, id, idx, &width);
    int ncomp = id == VTU_PFIELD ? (int)v->o->point_field[idx].ncomp
              : id == VTU_CFIELD ? (int)v->o->cell_field[idx].ncomp : id == VTU_POINTS ? 3 : 1;
    gr_vtk_sink s;
    if (v->phase == 1) { /* appended: byte count, then the data */
        uint64_t bytes = (uint64_t)n * (uint64_t)width;
        gr_vtk_sink_init(&s, v->w, GR_VTK_SINK_LE);
        gr_vtk_put_i64(&s, (int64_t)bytes);
        gr_vtk_sink_flush(&s);
        vtuw_values(v, id, idx, &s);
        return;
    }
    gr_wfile_printf(v->w, "%s<DataArray type=\"%s\"", indent, tname[id]);
    if (id != VTU_POINTS) {
        gr_wfile_puts(v->w, " Name=\"");
        if (fixed[id])
            gr_wfile_puts(v->w, fixed[id]);
        else
            vtuw_name(v->w, id == VTU_PFIELD ? v->o->point_field[idx].name
                                             : v->o->cell_field[idx].name, idx);
        gr_wfile_puts(v->w, "\"");
    }
    if (ncomp != 1)
        gr_wfile_printf(v->w, " NumberOfComponents=\"%d\"", ncomp);
    if (v->binary) {
        gr_wfile_printf(v->w, " format=\"appended\" offset=\"%llu\"/>\n",
                        (unsigned long long)v->offset);
        v->offset += 8 + (uint64_t)n * (uint64_t)width;
        return;
    }
    gr_wfile_puts(v->w, " format=\"ascii\">\n");
    gr_vtk_sink_init(&s, v->w, GR_VTK_SINK_ASCII);
    vtuw_values(v, id, idx, &s);
    gr_wfile_printf(v->w, "%s</DataArray>\n", indent);
}

static void vtuw_walk(vtuw *v)
{
    static const char *ind = "        ";
    int32_t i;
    int xml = v->phase == 0;
    if (xml)
        gr_wfile_puts(v->w, "      <PointData>\n");
    for (i = 0; i < v->o->npoint_field; i++)
        vtuw_array(v, VTU_PFIELD, i, ind);
    if (xml)
        gr_wfile_puts(v->w, "      </PointData>\n      <CellData Scalars=\"zone\">\n");
    vtuw_array(v, VTU_ZONE, 0, ind);
    vtuw_array(v, VTU_KIND, 0, ind);
    vtuw_array(v, VTU_QUALITY, 0, ind);
    for (i = 0; i < v->o->ncell_field; i++)
        vtuw_array(v, VTU_CFIELD, i, ind);
    if (xml)
        gr_wfile_puts(v->w, "      </CellData>\n      <Points>\n");
    vtuw_array(v, VTU_POINTS, 0, ind);
    if (xml)
        gr_wfile_puts(v->w, "      </Points>\n      <Cells>\n");
    vtuw_array(v, VTU_CONN, 0, ind);
    vtuw_array(v, VTU_OFFS, 0, ind);
    vtuw_array(v, VTU_TYPES, 0, ind);
    if (xml)
        gr_wfile_puts(v->w, "      </Cells>\n");
}

int gr_vtu_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{
    vtuw v;
    int64_t c;
    int32_t nodes[8], zone;
    int type, kind;
    const int32_t *u;
    memset(&v, 0, sizeof v);
    v.w = w;
    v.m = m;
    v.o = o;
    v.binary = o->binary == 1;
    GR_TRY(gr_vtk_check_fields(ctx, m, o, !v.binary));
    v.ncell = gr_vtk_ncell(m);
    for (c = 0; c < v.ncell; c++)
        v.nconn += gr_vtk_cell(m, c, nodes, &type, &zone, &kind, &u);
    gr_wfile_printf(w,
                    "<?xml version=\"1.0\"?>\n"
                    "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
                    "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                    "  <UnstructuredGrid>\n"
                    "    <Piece NumberOfPoints=\"%d\" NumberOfCells=\"%lld\">\n",
                    (int)m->nnode, (long long)v.ncell);
    vtuw_walk(&v);
    gr_wfile_puts(w, "    </Piece>\n  </UnstructuredGrid>\n");
    if (v.binary) {
        gr_wfile_puts(w, "  <AppendedData encoding=\"raw\">\n   _");
        v.phase = 1;
        vtuw_walk(&v);
        gr_wfile_puts(w, "\n  </AppendedData>\n");
    }
    gr_wfile_puts(w, "</VTKFile>\n");
    return GR_OK;
}

/* ===================================================================== */
/* reader                                                                 */
/* ===================================================================== */

#define VTU_MAXATTR 24
#define VTU_MAXDEPTH 32

typedef struct vtu_attr {
    const char *k, *v;
    size_t kn, vn;
} vtu_attr;

typedef struct vtu_tag {
    const char *name;
    size_t nn;
    int closing, selfclose, nattr;
    vtu_attr a[VTU_MAXATTR];
    const char *lt;     /* its '<' */
    const char *after;  /* the byte after its '>' */
} vtu_tag;

enum { VTU_FMT_ASCII, VTU_FMT_BINARY, VTU_FMT_APPENDED };

typedef struct vtu_array {
    int present, type, ncomp, fmt;
    int64_t offset;
    const char *at;               /* its tag, for messages */
    const char *text, *text_end;  /* inline content */
} vtu_array;

typedef struct vtur {
    gr_ctx *ctx;
    const char *name, *buf, *end;
    int big, hdr64;
    int app_raw;        /* AppendedData encoding="raw" (else base64) */
    const char *app;    /* first byte after its '_' */
    int npiece;
    int64_t npts, ncell;
    vtu_array points, conn, offs, types, zone;
} vtur;

static long vtur_line(const vtur *x, const char *at)
{
    long line = 1;
    const char *p;
    for (p = x->buf; p < at && p < x->end; p++)
        line += *p == '\n';
    return line;
}

static int vtur_err(const vtur *x, const char *at, int code, const char *fmt, ...) GR_PRINTF(4, 5);
static int vtur_err(const vtur *x, const char *at, int code, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (x->app && at >= x->app)
        return gr_error(x->ctx, code, "%s: byte %lld: %s", x->name, (long long)(at - x->buf), msg);
    return gr_error(x->ctx, code, "%s:%ld: %s", x->name, vtur_line(x, at), msg);
}

static int vtu_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

static int vtu_namechar(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == ':' || c == '-' || c == '.';
}

/* Pointer past the first occurrence of s in [p, end), or NULL. */
static const char *vtu_after(const char *p, const char *end, const char *s)
{
    size_t k = strlen(s);
    for (; (size_t)(end - p) >= k; p++)
        if (memcmp(p, s, k) == 0)
            return p + k;
    return NULL;
}

/* Next element tag from *pp; 1 found, 0 end of buffer, < 0 error. */
static int vtur_tag(vtur *x, const char **pp, vtu_tag *t)
{
    const char *p = *pp, *e = x->end;
    for (;;) {
        while (p < e && *p != '<')
            p++;
        if (p >= e) {
            *pp = p;
            return 0;
        }
        if (e - p >= 2 && p[1] == '?') {
            const char *q = vtu_after(p + 2, e, "?>");
            if (!q)
                return vtur_err(x, p, GR_EFORMAT, "unterminated '<?'");
            p = q;
            continue;
        }
        if (e - p >= 4 && memcmp(p, "<!--", 4) == 0) {
            const char *q = vtu_after(p + 4, e, "-->");
            if (!q)
                return vtur_err(x, p, GR_EFORMAT, "unterminated comment");
            p = q;
            continue;
        }
        if (e - p >= 2 && p[1] == '!') {
            const char *q = vtu_after(p + 2, e, ">");
            if (!q)
                return vtur_err(x, p, GR_EFORMAT, "unterminated '<!'");
            p = q;
            continue;
        }
        break;
    }
    memset(t, 0, sizeof *t);
    t->lt = p++;
    if (p < e && *p == '/') {
        t->closing = 1;
        p++;
    }
    t->name = p;
    while (p < e && vtu_namechar(*p))
        p++;
    t->nn = (size_t)(p - t->name);
    if (t->nn == 0)
        return vtur_err(x, t->lt, GR_EFORMAT, "bad XML tag");
    for (;;) {
        vtu_attr a;
        char q;
        while (p < e && vtu_space(*p))
            p++;
        if (p >= e)
            return vtur_err(x, t->lt, GR_EFORMAT, "unterminated XML tag");
        if (*p == '>') {
            p++;
            break;
        }
        if (*p == '/' && !t->closing) {
            if (e - p < 2 || p[1] != '>')
                return vtur_err(x, p, GR_EFORMAT, "bad '/' in XML tag");
            t->selfclose = 1;
            p += 2;
            break;
        }
        if (t->closing)
            return vtur_err(x, p, GR_EFORMAT, "attributes in a closing tag");
        a.k = p;
        while (p < e && vtu_namechar(*p))
            p++;
        a.kn = (size_t)(p - a.k);
        while (p < e && vtu_space(*p))
            p++;
        if (a.kn == 0 || p >= e || *p != '=')
            return vtur_err(x, p < e ? p : t->lt, GR_EFORMAT, "bad XML attribute");
        p++;
        while (p < e && vtu_space(*p))
            p++;
        if (p >= e || (*p != '"' && *p != '\''))
            return vtur_err(x, t->lt, GR_EFORMAT, "XML attribute value without quotes");
        q = *p++;
        a.v = p;
        while (p < e && *p != q)
            p++;
        if (p >= e)
            return vtur_err(x, t->lt, GR_EFORMAT, "unterminated XML attribute value");
        a.vn = (size_t)(p - a.v);
        p++;
        if (t->nattr < VTU_MAXATTR)
            t->a[t->nattr++] = a;
    }
    t->after = p;
    *pp = p;
    return 1;
}

static int vtu_is(const char *s, size_t n, const char *lit)
{
    return strlen(lit) == n && memcmp(s, lit, n) == 0;
}

static const vtu_attr *vtu_attr_get(const vtu_tag *t, const char *k)
{
    int i;
    for (i = 0; i < t->nattr; i++)
        if (vtu_is(t->a[i].k, t->a[i].kn, k))
            return &t->a[i];
    return NULL;
}

/* Attribute as a non-negative integer no larger than hi; def if absent. */
static int vtur_attr_int(vtur *x, const vtu_tag *t, const char *k, int64_t def, int64_t hi,
                         int64_t *v)
{
    const vtu_attr *a = vtu_attr_get(t, k);
    char buf[32];
    int64_t r;
    *v = def;
    if (!a)
        return GR_OK;
    if (a->vn == 0 || a->vn >= sizeof buf)
        return vtur_err(x, t->lt, GR_EFORMAT, "bad %s", k);
    memcpy(buf, a->v, a->vn);
    buf[a->vn] = '\0';
    if (gr_vtk_text_i64(buf, &r) != 0 || r < 0 || r > hi)
        return vtur_err(x, t->lt, GR_EFORMAT, "bad %s=\"%s\"", k, buf);
    *v = r;
    return GR_OK;
}

static int vtur_root(vtur *x, const vtu_tag *t)
{
    const vtu_attr *a;
    if (!vtu_is(t->name, t->nn, "VTKFile"))
        return vtur_err(x, t->lt, GR_EFORMAT, "not a VTK XML file (root is not VTKFile)");
    a = vtu_attr_get(t, "type");
    if (!a || !vtu_is(a->v, a->vn, "UnstructuredGrid"))
        return vtur_err(x, t->lt, GR_EUNSUPPORTED, "VTK XML file of type '%.*s' (only "
                        "UnstructuredGrid is read)", a ? (int)(a->vn > 40 ? 40 : a->vn) : 0,
                        a ? a->v : "");
    a = vtu_attr_get(t, "byte_order");
    x->big = a && vtu_is(a->v, a->vn, "BigEndian");
    if (a && !x->big && !vtu_is(a->v, a->vn, "LittleEndian"))
        return vtur_err(x, t->lt, GR_EFORMAT, "bad byte_order");
    a = vtu_attr_get(t, "header_type");
    x->hdr64 = a && vtu_is(a->v, a->vn, "UInt64");
    if (a && !x->hdr64 && !vtu_is(a->v, a->vn, "UInt32"))
        return vtur_err(x, t->lt, GR_EFORMAT, "bad header_type");
    a = vtu_attr_get(t, "compressor");
    if (a && a->vn > 0)
        return vtur_err(x, t->lt, GR_EUNSUPPORTED, "compressed VTK XML (compressor=\"%.*s\") "
                        "is not supported", (int)(a->vn > 40 ? 40 : a->vn), a->v);
    return GR_OK;
}

static int vtur_data_array(vtur *x, const vtu_tag *t, const char *parent, size_t pn,
                           const char **pp)
{
    const vtu_attr *a, *nm = vtu_attr_get(t, "Name");
    vtu_array d, *slot = NULL;
    int64_t v;
    memset(&d, 0, sizeof d);
    d.present = 1;
    d.at = t->lt;
    if (vtu_is(parent, pn, "Points")) {
        if (!x->points.present)
            slot = &x->points;
    } else if (vtu_is(parent, pn, "Cells") && nm) {
        if (vtu_is(nm->v, nm->vn, "connectivity"))
            slot = &x->conn;
        else if (vtu_is(nm->v, nm->vn, "offsets"))
            slot = &x->offs;
        else if (vtu_is(nm->v, nm->vn, "types"))
            slot = &x->types;
    } else if (vtu_is(parent, pn, "CellData") && nm && vtu_is(nm->v, nm->vn, "zone")) {
        slot = &x->zone;
    }
    if (!t->selfclose) { /* inline content runs to the next tag */
        const char *q = t->after;
        while (q < x->end && *q != '<')
            q++;
        d.text = t->after;
        d.text_end = q;
        *pp = q;
    }
    if (!slot)
        return GR_OK;
    if (slot->present)
        return vtur_err(x, t->lt, GR_EFORMAT, "second DataArray for the same data");
    a = vtu_attr_get(t, "type");
    d.type = a ? gr_vtk_type_xml(a->v, a->vn) : GR_VTK_T_NONE;
    if (d.type == GR_VTK_T_NONE)
        return vtur_err(x, t->lt, GR_EUNSUPPORTED, "DataArray without a supported type");
    GR_TRY(vtur_attr_int(x, t, "NumberOfComponents", 1, 1 << 20, &v));
    d.ncomp = (int)v;
    a = vtu_attr_get(t, "format");
    if (a && vtu_is(a->v, a->vn, "ascii"))
        d.fmt = VTU_FMT_ASCII;
    else if (a && vtu_is(a->v, a->vn, "binary"))
        d.fmt = VTU_FMT_BINARY;
    else if (a && vtu_is(a->v, a->vn, "appended"))
        d.fmt = VTU_FMT_APPENDED;
    else
        return vtur_err(x, t->lt, GR_EFORMAT, "DataArray without a valid format");
    if (d.fmt == VTU_FMT_APPENDED) {
        if (!vtu_attr_get(t, "offset"))
            return vtur_err(x, t->lt, GR_EFORMAT, "appended DataArray without an offset");
        GR_TRY(vtur_attr_int(x, t, "offset", 0, INT64_MAX / 4, &d.offset));
    }
    *slot = d;
    return GR_OK;
}

static int vtur_parse(vtur *x)
{
    const char *p = x->buf;
    const char *stack[VTU_MAXDEPTH];
    size_t stackn[VTU_MAXDEPTH];
    int depth = 0, root = 0;
    vtu_tag t;
    for (;;) {
        int rc = vtur_tag(x, &p, &t);
        if (rc < 0)
            return rc;
        if (rc == 0)
            break;
        if (t.closing) {
            if (depth == 0 || stackn[depth - 1] != t.nn ||
                memcmp(stack[depth - 1], t.name, t.nn) != 0)
                return vtur_err(x, t.lt, GR_EFORMAT, "unmatched closing tag '%.*s'",
                                (int)(t.nn > 40 ? 40 : t.nn), t.name);
            depth--;
            continue;
        }
        if (!root) {
            GR_TRY(vtur_root(x, &t));
            root = 1;
        } else if (depth == 0) {
            return vtur_err(x, t.lt, GR_EFORMAT, "element after the VTKFile element");
        }
        if (vtu_is(t.name, t.nn, "AppendedData")) {
            const vtu_attr *a = vtu_attr_get(&t, "encoding");
            const char *q = t.after;
            x->app_raw = a && vtu_is(a->v, a->vn, "raw");
            while (q < x->end && vtu_space(*q))
                q++;
            if (q >= x->end || *q != '_')
                return vtur_err(x, t.lt, GR_EFORMAT, "AppendedData does not start with '_'");
            x->app = q + 1;
            return GR_OK; /* raw bytes follow: nothing more to scan */
        }
        if (vtu_is(t.name, t.nn, "Piece")) {
            if (++x->npiece > 1)
                return vtur_err(x, t.lt, GR_EUNSUPPORTED, "more than one Piece");
            GR_TRY(vtur_attr_int(x, &t, "NumberOfPoints", 0, INT32_MAX, &x->npts));
            GR_TRY(vtur_attr_int(x, &t, "NumberOfCells", 0, INT32_MAX, &x->ncell));
        }
        if (vtu_is(t.name, t.nn, "DataArray"))
            GR_TRY(vtur_data_array(x, &t, depth ? stack[depth - 1] : "", depth ? stackn[depth - 1] : 0,
                                   &p));
        if (!t.selfclose) {
            if (depth == VTU_MAXDEPTH)
                return vtur_err(x, t.lt, GR_EFORMAT, "XML nested too deeply");
            stack[depth] = t.name;
            stackn[depth++] = t.nn;
        }
    }
    if (!root)
        return vtur_err(x, x->buf, GR_EFORMAT, "not a VTK XML file (no VTKFile element)");
    return GR_OK;
}

static int vtu_b64_value(char c)
{
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    if (c == '=') return -2;
    return -1;
}

/* Decode base64 in [s, e) into out (room for 3/4 of the length + 3);
 * blanks are skipped; padded quanta may be followed by more (VTK may encode
 * the header and the data separately).  Returns the byte count or -1. */
static int64_t vtu_b64(const char *s, const char *e, unsigned char *out)
{
    int q[4], nq = 0;
    int64_t n = 0;
    for (; s < e; s++) {
        int v;
        if (vtu_space(*s))
            continue;
        v = vtu_b64_value(*s);
        if (v == -1)
            return -1;
        q[nq++] = v;
        if (nq < 4)
            continue;
        nq = 0;
        if (q[0] < 0 || q[1] < 0 || (q[2] < 0 && q[3] >= 0))
            return -1;
        out[n++] = (unsigned char)(q[0] << 2 | q[1] >> 4);
        if (q[2] >= 0)
            out[n++] = (unsigned char)((q[1] & 15) << 4 | q[2] >> 2);
        if (q[3] >= 0)
            out[n++] = (unsigned char)((q[2] & 3) << 6 | q[3]);
    }
    return nq == 0 ? n : -1;
}

/* The values of a decoded binary block: header (byte count), then data. */
static int vtur_block(vtur *x, const vtu_array *a, const unsigned char *p, size_t avail,
                      const unsigned char **data, int64_t *count, const char *what)
{
    int hs = x->hdr64 ? 8 : 4, w = gr_vtk_type_size(a->type);
    uint64_t bytes = 0;
    int i;
    if (avail < (size_t)hs)
        return vtur_err(x, (const char *)p, GR_EFORMAT, "%s: truncated block header", what);
    for (i = 0; i < hs; i++)
        bytes |= (uint64_t)p[x->big ? hs - 1 - i : i] << (8 * i);
    if (bytes > avail - (size_t)hs)
        return vtur_err(x, (const char *)p, GR_EFORMAT,
                        "%s: block of %llu bytes, only %zu left", what,
                        (unsigned long long)bytes, avail - (size_t)hs);
    if (bytes % (uint64_t)w != 0)
        return vtur_err(x, (const char *)p, GR_EFORMAT, "%s: %llu bytes is not a whole number "
                        "of %d-byte values", what, (unsigned long long)bytes, w);
    *data = p + hs;
    *count = (int64_t)(bytes / (uint64_t)w);
    return GR_OK;
}

/* Decode array a into a new array of doubles (*d) or integers (*iv);
 * want >= 0 requires exactly that many values; *got receives the count. */
static int vtur_decode(vtur *x, const vtu_array *a, int64_t want, int64_t *got, double **d,
                       int64_t **iv, const char *what)
{
    unsigned char *tmp = NULL;
    const unsigned char *raw = NULL;
    int64_t n = 0, i;
    int rc = GR_OK, w = gr_vtk_type_size(a->type);
    if (d) *d = NULL;
    if (iv) *iv = NULL;
    if (a->fmt == VTU_FMT_ASCII) {
        const char *p = a->text, *e = a->text_end;
        while (p && p < e) { /* count tokens first */
            while (p < e && vtu_space(*p))
                p++;
            if (p < e)
                n++;
            while (p < e && !vtu_space(*p))
                p++;
        }
    } else if (a->fmt == VTU_FMT_BINARY) {
        size_t len = (size_t)(a->text_end - a->text);
        int64_t nb;
        if (!a->text)
            return vtur_err(x, a->at, GR_EFORMAT, "%s: empty binary DataArray", what);
        tmp = (unsigned char *)gr_alloc(x->ctx, len / 4 * 3 + 4, 1);
        if (!tmp)
            return GR_ENOMEM;
        nb = vtu_b64(a->text, a->text_end, tmp);
        if (nb < 0)
            rc = vtur_err(x, a->text, GR_EFORMAT, "%s: bad base64 data", what);
        if (rc == GR_OK)
            rc = vtur_block(x, a, tmp, (size_t)nb, &raw, &n, what);
    } else {
        size_t left;
        if (!x->app)
            return vtur_err(x, a->at, GR_EFORMAT, "%s: appended DataArray but no AppendedData",
                            what);
        left = (size_t)(x->end - x->app);
        if ((uint64_t)a->offset > left)
            return vtur_err(x, a->at, GR_EFORMAT, "%s: offset %lld past the end of the file",
                            what, (long long)a->offset);
        if (x->app_raw) {
            rc = vtur_block(x, a, (const unsigned char *)x->app + a->offset,
                            left - (size_t)a->offset, &raw, &n, what);
        } else { /* base64: header and data encoded as one stream */
            const char *p = x->app + a->offset;
            size_t hs = x->hdr64 ? 8 : 4, hc = (hs + 2) / 3 * 4, chars, b;
            unsigned char h[12];
            uint64_t bytes = 0;
            int64_t nb;
            left -= (size_t)a->offset;
            if (left < hc || vtu_b64(p, p + hc, h) < (int64_t)hs)
                return vtur_err(x, p, GR_EFORMAT, "%s: bad base64 block header", what);
            for (b = 0; b < hs; b++)
                bytes |= (uint64_t)h[x->big ? hs - 1 - b : b] << (8 * b);
            if (bytes > (uint64_t)left / 4 * 3)
                return vtur_err(x, p, GR_EFORMAT, "%s: block of %llu bytes, only %zu base64 "
                                "characters left", what, (unsigned long long)bytes, left);
            chars = ((size_t)bytes + hs + 2) / 3 * 4;
            if (chars > left)
                return vtur_err(x, p, GR_EFORMAT, "%s: truncated base64 block", what);
            tmp = (unsigned char *)gr_alloc(x->ctx, chars / 4 * 3 + 4, 1);
            if (!tmp)
                return GR_ENOMEM;
            nb = vtu_b64(p, p + chars, tmp);
            if (nb < 0)
                rc = vtur_err(x, p, GR_EFORMAT, "%s: bad base64 data", what);
            if (rc == GR_OK)
                rc = vtur_block(x, a, tmp, (size_t)nb, &raw, &n, what);
        }
    }
    if (rc == GR_OK && want >= 0 && n != want)
        rc = vtur_err(x, a->at, GR_EFORMAT, "%s: %lld values, expected %lld", what, (long long)n,
                      (long long)want);
    if (rc == GR_OK) {
        void *out = gr_alloc(x->ctx, n > 0 ? (size_t)n : 1, 8);
        if (!out)
            rc = GR_ENOMEM;
        else if (d)
            *d = (double *)out;
        else
            *iv = (int64_t *)out;
    }
    if (rc == GR_OK && raw) {
        for (i = 0; i < n && rc == GR_OK; i++) {
            const unsigned char *p = raw + (size_t)i * (size_t)w;
            if (d)
                (*d)[i] = gr_vtk_raw_f64(p, a->type, x->big);
            else if (gr_vtk_raw_i64(p, a->type, x->big, &(*iv)[i]) != 0)
                rc = vtur_err(x, (const char *)p, GR_EFORMAT, "%s %lld is not an integer in range",
                              what, (long long)i);
        }
    } else if (rc == GR_OK) {
        const char *p = a->text, *e = a->text_end;
        for (i = 0; i < n && rc == GR_OK; i++) {
            char tok[128], *end;
            size_t k = 0;
            const char *start;
            while (p < e && vtu_space(*p))
                p++;
            start = p;
            while (p < e && !vtu_space(*p)) {
                if (k + 1 < sizeof tok)
                    tok[k] = *p;
                k++;
                p++;
            }
            if (k + 1 >= sizeof tok) {
                rc = vtur_err(x, start, GR_EFORMAT, "%s: token too long", what);
                break;
            }
            tok[k] = '\0';
            if (d) {
                (*d)[i] = strtod(tok, &end);
                if (end == tok || *end != '\0')
                    rc = vtur_err(x, start, GR_EFORMAT, "%s: expected a number, found '%.40s'",
                                  what, tok);
            } else if (gr_vtk_text_i64(tok, &(*iv)[i]) != 0) {
                rc = vtur_err(x, start, GR_EFORMAT, "%s: expected an integer, found '%.40s'", what,
                              tok);
            }
        }
    }
    gr_free(x->ctx, tmp);
    if (rc != GR_OK) {
        if (d) {
            gr_free(x->ctx, *d);
            *d = NULL;
        }
        if (iv) {
            gr_free(x->ctx, *iv);
            *iv = NULL;
        }
        return rc;
    }
    *got = n;
    return GR_OK;
}

int gr_vtu_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{
    vtur x;
    int64_t got, *conn = NULL, *offs = NULL, *types = NULL, *zone = NULL, *off = NULL, c;
    int32_t *type32 = NULL, *zone32 = NULL;
    double *xyz = NULL;
    gr_vtk_cells cs;
    int rc;
    memset(&x, 0, sizeof x);
    x.ctx = ctx;
    x.name = name;
    x.buf = buf;
    x.end = buf + len;
    rc = vtur_parse(&x);
    if (rc == GR_OK && x.npiece == 0)
        rc = vtur_err(&x, x.buf, GR_EFORMAT, "no Piece element");
    if (rc == GR_OK && x.npts > 0 && !x.points.present)
        rc = vtur_err(&x, x.buf, GR_EFORMAT, "%lld points but no Points DataArray",
                      (long long)x.npts);
    if (rc == GR_OK && x.ncell > 0 && (!x.conn.present || !x.offs.present || !x.types.present))
        rc = vtur_err(&x, x.buf, GR_EFORMAT, "%lld cells but no connectivity, offsets or types",
                      (long long)x.ncell);
    if (rc == GR_OK && x.points.present && x.points.ncomp != 3)
        rc = vtur_err(&x, x.points.at, GR_EFORMAT, "Points with %d components, not 3",
                      x.points.ncomp);
    if (rc == GR_OK && x.points.present)
        rc = vtur_decode(&x, &x.points, 3 * x.npts, &got, &xyz, NULL, "point coordinates");
    if (rc == GR_OK && x.ncell > 0) {
        rc = vtur_decode(&x, &x.types, x.ncell, &got, NULL, &types, "cell types");
        if (rc == GR_OK)
            rc = vtur_decode(&x, &x.offs, -1, &got, NULL, &offs, "cell offsets");
        if (rc == GR_OK && got != x.ncell && !(got == x.ncell + 1 && offs[0] == 0))
            rc = vtur_err(&x, x.offs.at, GR_EFORMAT, "%lld offsets for %lld cells",
                          (long long)got, (long long)x.ncell);
        if (rc == GR_OK) {
            int64_t shift = got == x.ncell ? 1 : 0;
            off = (int64_t *)gr_alloc(ctx, (size_t)x.ncell + 1, sizeof(int64_t));
            type32 = (int32_t *)gr_alloc(ctx, (size_t)x.ncell, sizeof(int32_t));
            if (!off || !type32)
                rc = GR_ENOMEM;
            for (c = 0; rc == GR_OK && c < x.ncell; c++) {
                off[0] = 0;
                off[c + 1] = offs[c + 1 - shift];
                if (off[c + 1] < off[c])
                    rc = vtur_err(&x, x.offs.at, GR_EFORMAT, "cell offsets decrease at cell %lld",
                                  (long long)c);
                else if (types[c] < 0 || types[c] > 255)
                    rc = vtur_err(&x, x.types.at, GR_EFORMAT, "cell %lld: bad type %lld",
                                  (long long)c, (long long)types[c]);
                else
                    type32[c] = (int32_t)types[c];
            }
        }
        if (rc == GR_OK)
            rc = vtur_decode(&x, &x.conn, off[x.ncell], &got, NULL, &conn, "connectivity");
    }
    if (rc == GR_OK && x.zone.present) {
        if (x.zone.ncomp != 1)
            rc = vtur_err(&x, x.zone.at, GR_EFORMAT, "zone with %d components", x.zone.ncomp);
        if (rc == GR_OK)
            rc = vtur_decode(&x, &x.zone, x.ncell, &got, NULL, &zone, "zone tags");
        if (rc == GR_OK) {
            zone32 = (int32_t *)gr_alloc(ctx, x.ncell > 0 ? (size_t)x.ncell : 1, sizeof(int32_t));
            if (!zone32)
                rc = GR_ENOMEM;
        }
        for (c = 0; rc == GR_OK && c < x.ncell; c++) {
            if (zone[c] < INT32_MIN || zone[c] > INT32_MAX)
                rc = vtur_err(&x, x.zone.at, GR_ERANGE, "zone tag %lld out of range",
                              (long long)zone[c]);
            else
                zone32[c] = (int32_t)zone[c];
        }
    }
    if (rc == GR_OK) {
        int64_t zero = 0;
        cs.ncell = x.ncell;
        cs.type = type32;
        cs.off = off ? off : &zero;
        cs.conn = conn;
        cs.zone = zone32;
        out->nnode = (int32_t)x.npts;
        out->xyz = xyz;
        xyz = NULL;
        rc = gr_vtk_build_mesh(ctx, name, &cs, out);
    }
    gr_free(ctx, xyz);
    gr_free(ctx, conn);
    gr_free(ctx, offs);
    gr_free(ctx, types);
    gr_free(ctx, zone);
    gr_free(ctx, off);
    gr_free(ctx, type32);
    gr_free(ctx, zone32);
    return rc;
}
