/* su2.c - SU2 native mesh files (ASCII, 3-D, single zone), following the
 * SU2 documentation's "Mesh File" page: NDIME=, NELEM= with one element
 * per line (VTK type id, 0-based nodes, optional trailing index), NPOIN=
 * (x y z, optional trailing index; "NPOIN= n m" allowed), NMARK= with
 * MARKER_TAG= / MARKER_ELEMS= blocks of triangles (5) and quads (9).
 * '%' starts a comment line.  Anything after the markers (NPERIODIC=,
 * FFD boxes ...) is ignored.
 *
 * Conventions (checked on su2code/TestCases meshes): element nodes follow
 * VTK, so pyramids and prisms are re-ordered to UGRID (foreign.h); marker
 * faces point out of the domain and are reversed on both read and write;
 * on read, elements that are wholly mirrored and faces pointing the other
 * way are repaired as SU2's own preprocessing does (foreign.c).
 *
 * Markers become zones with tags 1, 2, ... in file order and the marker
 * tag as name; the boundary type is guessed from the name
 * (gr_fgn_guess_bc: "far"/"inlet"/"outlet"/"inflow"/"outflow" -> fixed,
 * "sym" -> adjacent, else wall).  The writer emits zones in tag order, so
 * tags 1..n survive a round trip; other tags come back renumbered. */
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "io/foreign.h"
#include "io/formats.h"
#include "mesh/mesh.h"

typedef struct su2_reader {
    gr_lex lx;
    gr_ctx *ctx;
    gr_mesh *m;
    int64_t npoin_hint; /* from a pre-scan: node indices are checked while parsing */
    int ndime, have_elem, have_poin, have_mark;
    gr_vec conn[4];     /* int32 per kind, file (VTK) order */
    gr_vec tri, tri_zone, quad, quad_zone;
} su2_reader;

/* Skip blank lines and '%' comment lines; 1 if something follows. */
static int su2_skip(gr_lex *lx)
{
    while (gr_lex_skip(lx)) {
        if (*lx->p != '%')
            return 1;
        gr_lex_next_line(lx);
    }
    return 0;
}

static int su2_is_key_char(char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '_';
}

/* A "KEY= value" line: key and the trimmed rest of the line (truncated to
 * nval-1 chars).  The lexer moves to the next line. */
static int su2_keyword(gr_lex *lx, char *key, size_t nkey, char *val, size_t nval,
                       long *kline)
{
    const char *p = lx->p, *q;
    size_t k = 0;
    *kline = lx->line;
    while (p < lx->end && su2_is_key_char(*p)) {
        if (k + 1 < nkey)
            key[k++] = *p;
        p++;
    }
    key[k] = '\0';
    while (p < lx->end && (*p == ' ' || *p == '\t'))
        p++;
    if (k == 0 || p >= lx->end || *p != '=') {
        char msg[96];
        size_t n = 0;
        while (lx->p + n < lx->end && n < 30 && lx->p[n] != '\n' && lx->p[n] != '\r')
            n++;
        snprintf(msg, sizeof msg, "expected a KEYWORD= line, found '%.*s'", (int)n, lx->p);
        return gr_lex_error(lx, GR_EFORMAT, msg, NULL);
    }
    p++;
    while (p < lx->end && (*p == ' ' || *p == '\t'))
        p++;
    q = p;
    while (q < lx->end && *q != '\n')
        q++;
    while (q > p && (q[-1] == ' ' || q[-1] == '\t' || q[-1] == '\r'))
        q--;
    k = (size_t)(q - p) < nval - 1 ? (size_t)(q - p) : nval - 1;
    memcpy(val, p, k);
    val[k] = '\0';
    lx->p = p;
    gr_lex_next_line(lx);
    return GR_OK;
}

/* An error about an earlier line (a keyword line the lexer has left). */
static int su2_error_at(gr_lex *lx, long line, int code, const char *msg, const char *what)
{
    long now = lx->line;
    lx->line = line;
    gr_lex_error(lx, code, msg, what);
    lx->line = now;
    return code;
}

/* A count in [0, hi] at the start of val (trailing text allowed only when
 * more is set). */
static int su2_count(gr_lex *lx, long kline, const char *val, int64_t hi, int more,
                     int64_t *v, const char *what)
{
    char *e;
    long long x = strtoll(val, &e, 10);
    char msg[160];
    if (e == val || (!more && *e != '\0') || (more && *e != '\0' && *e != ' ' && *e != '\t')) {
        snprintf(msg, sizeof msg, "expected a count, found '%.40s', for", val);
        return su2_error_at(lx, kline, GR_EFORMAT, msg, what);
    }
    if (x < 0 || x > hi) {
        snprintf(msg, sizeof msg, "count %lld out of range [0, %lld] for", x, (long long)hi);
        return su2_error_at(lx, kline, GR_ERANGE, msg, what);
    }
    *v = (int64_t)x;
    return GR_OK;
}

/* Upper bound on records that fit in what is left (min_bytes each). */
static int64_t su2_fit(const gr_lex *lx, int64_t min_bytes)
{
    int64_t left = (int64_t)(lx->end - lx->p);
    int64_t n = (left + 1) / min_bytes;
    return n < INT32_MAX ? n : INT32_MAX;
}

/* NPOIN's value found by scanning line starts, so element node indices can
 * be range-checked (with their line) although NPOIN comes after NELEM. */
static int64_t su2_prescan_npoin(const char *p, const char *end)
{
    while (p < end) {
        const char *nl = (const char *)memchr(p, '\n', (size_t)(end - p));
        const char *e = nl ? nl : end;
        while (p < e && (*p == ' ' || *p == '\t'))
            p++;
        if (e - p > 6 && memcmp(p, "NPOIN", 5) == 0) {
            p += 5;
            while (p < e && (*p == ' ' || *p == '\t'))
                p++;
            if (p < e && *p == '=') {
                int64_t v = 0;
                p++;
                while (p < e && (*p == ' ' || *p == '\t'))
                    p++;
                if (p >= e || *p < '0' || *p > '9')
                    return -1;
                while (p < e && *p >= '0' && *p <= '9' && v <= INT32_MAX)
                    v = v * 10 + (*p++ - '0');
                return v;
            }
        }
        p = e + 1;
    }
    return -1;
}

/* The rest of a record line: an optional integer index, then nothing. */
static int su2_end_record(gr_lex *lx, const char *what)
{
    int64_t idx;
    if (!gr_lex_at_eol(lx)) {
        GR_TRY(gr_lex_i64(lx, &idx, what));
        if (!gr_lex_at_eol(lx))
            return gr_lex_error(lx, GR_EFORMAT, "unexpected extra values after", what);
    }
    gr_lex_next_line(lx);
    return GR_OK;
}

static int su2_nodes(su2_reader *r, int nv, int32_t *out, const char *what)
{
    int k;
    for (k = 0; k < nv; k++) {
        int64_t v;
        if (gr_lex_at_eol(&r->lx)) {
            char msg[96];
            snprintf(msg, sizeof msg, "line ends after %d of %d node indices of", k, nv);
            return gr_lex_error(&r->lx, GR_EFORMAT, msg, what);
        }
        GR_TRY(gr_lex_int_range(&r->lx, 0, r->npoin_hint - 1, &v, what));
        out[k] = (int32_t)v;
    }
    return GR_OK;
}

static int su2_read_elems(su2_reader *r, int64_t n)
{
    int64_t i;
    for (i = 0; i < n; i++) {
        int64_t type;
        int kind, nv;
        int32_t e[8];
        if (!su2_skip(&r->lx))
            return gr_lex_error(&r->lx, GR_EFORMAT,
                                "unexpected end of file in NELEM, expected", "an element");
        GR_TRY(gr_lex_i64(&r->lx, &type, "element type"));
        switch (type) {
        case 10: kind = GR_TET; break;
        case 14: kind = GR_PYR; break;
        case 13: kind = GR_PRI; break;
        case 12: kind = GR_HEX; break;
        case 3:
        case 5:
        case 9:
            return gr_lex_error(&r->lx, GR_EUNSUPPORTED,
                                "2-D element (VTK type 3, 5 or 9) in NELEM of a 3-D mesh;",
                                "expected 10, 12, 13 or 14");
        default: {
            char msg[96];
            snprintf(msg, sizeof msg, "unknown element type %lld;", (long long)type);
            return gr_lex_error(&r->lx, GR_EUNSUPPORTED, msg, "expected 10, 12, 13 or 14");
        }
        }
        nv = gr_kind_nodes(kind);
        GR_TRY(su2_nodes(r, nv, e, "element"));
        GR_TRY(su2_end_record(&r->lx, "element"));
        GR_TRY(gr_vec_append(r->ctx, &r->conn[kind], e, (size_t)nv));
    }
    r->have_elem = 1;
    return GR_OK;
}

static int su2_read_points(su2_reader *r, int64_t n)
{
    int64_t i;
    double *xyz;
    xyz = (double *)gr_alloc(r->ctx, (size_t)n * 3 + 1, sizeof *xyz);
    if (!xyz)
        return GR_ENOMEM;
    r->m->xyz = xyz;
    r->m->nnode = (int32_t)n;
    for (i = 0; i < n; i++) {
        int k;
        if (!su2_skip(&r->lx))
            return gr_lex_error(&r->lx, GR_EFORMAT, "unexpected end of file in NPOIN, expected",
                                "a point");
        for (k = 0; k < 3; k++) {
            if (k > 0 && gr_lex_at_eol(&r->lx))
                return gr_lex_error(&r->lx, GR_EFORMAT, "line ends before 3 coordinates of",
                                    "a point");
            GR_TRY(gr_lex_f64(&r->lx, &xyz[3 * i + k], "coordinate"));
        }
        GR_TRY(su2_end_record(&r->lx, "point"));
    }
    r->have_poin = 1;
    return GR_OK;
}

static int su2_read_marker(su2_reader *r, int32_t tag)
{
    char key[32], val[256];
    int64_t n, i;
    long kl;
    if (!su2_skip(&r->lx))
        return gr_lex_error(&r->lx, GR_EFORMAT, "unexpected end of file, expected", "MARKER_TAG=");
    GR_TRY(su2_keyword(&r->lx, key, sizeof key, val, sizeof val, &kl));
    if (strcmp(key, "MARKER_TAG") != 0)
        return su2_error_at(&r->lx, kl, GR_EFORMAT, "expected MARKER_TAG=, found", key);
    GR_TRY(gr_mesh_add_zone(r->ctx, r->m, tag, gr_fgn_guess_bc(val), val));
    if (!su2_skip(&r->lx))
        return gr_lex_error(&r->lx, GR_EFORMAT, "unexpected end of file, expected",
                            "MARKER_ELEMS=");
    GR_TRY(su2_keyword(&r->lx, key, sizeof key, val, sizeof val, &kl));
    if (strcmp(key, "MARKER_ELEMS") != 0)
        return su2_error_at(&r->lx, kl, GR_EFORMAT, "expected MARKER_ELEMS=, found", key);
    GR_TRY(su2_count(&r->lx, kl, val, su2_fit(&r->lx, 6), 0, &n, "MARKER_ELEMS"));
    for (i = 0; i < n; i++) {
        int64_t type;
        int32_t f[4];
        if (!su2_skip(&r->lx))
            return gr_lex_error(&r->lx, GR_EFORMAT, "unexpected end of file in marker, expected",
                                "a face");
        GR_TRY(gr_lex_i64(&r->lx, &type, "marker element type"));
        if (type == 5 || type == 9) {
            int nv = type == 5 ? 3 : 4;
            GR_TRY(su2_nodes(r, nv, f, "marker face"));
            GR_TRY(su2_end_record(&r->lx, "marker face"));
            GR_TRY(gr_vec_append(r->ctx, nv == 3 ? &r->tri : &r->quad, f, (size_t)nv));
            GR_TRY(gr_vec_push_i32(r->ctx, nv == 3 ? &r->tri_zone : &r->quad_zone, tag));
        } else if (type == 3) {
            return gr_lex_error(&r->lx, GR_EUNSUPPORTED,
                                "line marker element (type 3, 2-D) in a 3-D mesh;",
                                "expected 5 or 9");
        } else {
            char msg[96];
            snprintf(msg, sizeof msg, "unknown marker element type %lld;", (long long)type);
            return gr_lex_error(&r->lx, GR_EUNSUPPORTED, msg, "expected 5 or 9");
        }
    }
    return GR_OK;
}

static int su2_parse(su2_reader *r)
{
    char key[32], val[256];
    int64_t n;
    long kl;
    while (su2_skip(&r->lx)) {
        if (r->have_elem && r->have_poin && r->have_mark)
            break; /* NPERIODIC=, FFD boxes ...: not mesh content */
        GR_TRY(su2_keyword(&r->lx, key, sizeof key, val, sizeof val, &kl));
        if (r->ndime != 3 && (strcmp(key, "NELEM") == 0 || strcmp(key, "NPOIN") == 0 ||
                              strcmp(key, "NMARK") == 0))
            return su2_error_at(&r->lx, kl, GR_EFORMAT, "NDIME= 3 must come before", key);
        if (strcmp(key, "NDIME") == 0) {
            GR_TRY(su2_count(&r->lx, kl, val, 99, 0, &n, "NDIME"));
            if (n == 2)
                return su2_error_at(&r->lx, kl, GR_EUNSUPPORTED,
                                    "2-D mesh (NDIME= 2): graft reads 3-D SU2 meshes only", NULL);
            if (n != 3)
                return su2_error_at(&r->lx, kl, GR_EFORMAT, "NDIME must be 3", NULL);
            r->ndime = 3;
        } else if (strcmp(key, "NZONE") == 0 || strcmp(key, "IZONE") == 0) {
            GR_TRY(su2_count(&r->lx, kl, val, INT32_MAX, 0, &n, key));
            if (n != 1)
                return su2_error_at(&r->lx, kl, GR_EUNSUPPORTED,
                                    "multi-zone SU2 meshes are not supported:", key);
        } else if (strcmp(key, "NELEM") == 0 && !r->have_elem) {
            GR_TRY(su2_count(&r->lx, kl, val, su2_fit(&r->lx, 8), 0, &n, "NELEM"));
            GR_TRY(su2_read_elems(r, n));
        } else if (strcmp(key, "NPOIN") == 0 && !r->have_poin) {
            GR_TRY(su2_count(&r->lx, kl, val, su2_fit(&r->lx, 6), 1, &n, "NPOIN"));
            GR_TRY(su2_read_points(r, n));
        } else if (strcmp(key, "NMARK") == 0 && !r->have_mark) {
            int64_t i;
            GR_TRY(su2_count(&r->lx, kl, val, su2_fit(&r->lx, 26), 0, &n, "NMARK"));
            for (i = 0; i < n; i++)
                GR_TRY(su2_read_marker(r, (int32_t)(i + 1)));
            r->have_mark = 1;
        } else if (strcmp(key, "NELEM") == 0 || strcmp(key, "NPOIN") == 0 ||
                   strcmp(key, "NMARK") == 0) {
            return su2_error_at(&r->lx, kl, GR_EFORMAT, "section given twice:", key);
        }
        /* other keywords before the end of the mesh: skipped */
        continue;
    }
    if (!r->have_elem || !r->have_poin)
        return gr_lex_error(&r->lx, GR_EFORMAT, "end of file: missing section",
                            !r->have_elem ? "NELEM=" : "NPOIN=");
    return GR_OK;
}


int gr_su2_read(gr_ctx *ctx, const char *buf, size_t len, const char *name, gr_mesh *out)
{
    su2_reader r;
    int rc, k;
    memset(&r, 0, sizeof r);
    r.ctx = ctx;
    r.m = out;
    gr_lex_init(&r.lx, ctx, name, buf, len);
    for (k = 0; k < 4; k++)
        gr_vec_init(&r.conn[k], sizeof(int32_t));
    gr_vec_init(&r.tri, sizeof(int32_t));
    gr_vec_init(&r.tri_zone, sizeof(int32_t));
    gr_vec_init(&r.quad, sizeof(int32_t));
    gr_vec_init(&r.quad_zone, sizeof(int32_t));
    r.npoin_hint = su2_prescan_npoin(buf, buf + len);
    if (r.npoin_hint < 0)
        rc = gr_error(ctx, GR_EFORMAT, "%s: no NPOIN= section", name);
    else if (r.npoin_hint > INT32_MAX)
        rc = gr_error(ctx, GR_ERANGE, "%s: NPOIN exceeds %d", name, INT32_MAX);
    else
        rc = su2_parse(&r);
    if (rc == GR_OK && r.m->nnode != r.npoin_hint)
        rc = gr_error(ctx, GR_EFORMAT, "%s: NPOIN read twice differently", name);
    if (rc == GR_OK) {
        gr_fgn_store(r.ctx, r.m, r.conn, &r.tri, &r.tri_zone, &r.quad, &r.quad_zone, 1);
        rc = gr_fgn_after_read(ctx, out, name);
    }
    for (k = 0; k < 4; k++)
        gr_vec_free(ctx, &r.conn[k]);
    gr_vec_free(ctx, &r.tri);
    gr_vec_free(ctx, &r.tri_zone);
    gr_vec_free(ctx, &r.quad);
    gr_vec_free(ctx, &r.quad_zone);
    return rc; /* on failure the dispatcher frees out */
}

/* ---- writer ---- */

/* A marker name as one token: blanks become '_', empty becomes zone<tag>. */
static void su2_marker_name(const gr_zone *z, char *out, size_t n)
{
    size_t i, k = 0;
    for (i = 0; z->name[i] && k + 1 < n; i++) {
        char c = z->name[i];
        out[k++] = (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '%') ? '_' : c;
    }
    out[k] = '\0';
    if (k == 0)
        snprintf(out, n, "zone%d", (int)z->tag);
}

static void su2_put_conn(gr_wfile *w, int type, const int32_t *v, int nv, int64_t idx)
{
    char line[256];
    int k, p = gr_fgn_put_i64(line, type);
    for (k = 0; k < nv; k++) {
        line[p++] = '\t';
        p += gr_fgn_put_i64(line + p, v[k]);
    }
    if (idx >= 0) {
        line[p++] = '\t';
        p += gr_fgn_put_i64(line + p, idx);
    }
    line[p++] = '\n';
    gr_wfile_write(w, line, (size_t)p);
}

int gr_su2_write(gr_ctx *ctx, gr_wfile *w, const gr_mesh *m, const gr_write_opts *o)
{
    static const int vtk_type[4] = {10, 14, 13, 12};
    gr_fgn_order ord;
    int64_t id = 0, i;
    int kind, k;
    GR_UNUSED(o);
    GR_TRY(gr_fgn_order_make(ctx, m, &ord));
    gr_wfile_printf(w, "%% SU2 mesh written by graft %s\nNDIME= 3\nNELEM= %lld\n", GR_VERSION,
                    (long long)gr_mesh_nelem(m));
    for (kind = GR_TET; kind <= GR_HEX; kind++) {
        int32_t n = gr_mesh_count(m, kind);
        const int32_t *conn = gr_mesh_conn(m, kind);
        int nv = gr_kind_nodes(kind);
        for (i = 0; i < n; i++, id++) {
            const int32_t *e = conn + (size_t)i * nv;
            int32_t v[8];
            for (k = 0; k < nv; k++)
                v[k] = kind == GR_PYR ? e[gr_fgn_pyr_vtk[k]]
                                      : kind == GR_PRI ? e[gr_fgn_pri_vtk[k]] : e[k];
            su2_put_conn(w, vtk_type[kind], v, nv, id);
        }
    }
    gr_wfile_printf(w, "NPOIN= %d\n", (int)m->nnode);
    for (i = 0; i < m->nnode; i++) {
        char line[128];
        int p = 0;
        for (k = 0; k < 3; k++) {
            gr_fmt_double(line + p, 40, m->xyz[3 * i + k]);
            p += (int)strlen(line + p);
            line[p++] = '\t';
        }
        p += gr_fgn_put_i64(line + p, i);
        line[p++] = '\n';
        gr_wfile_write(w, line, (size_t)p);
    }
    gr_wfile_printf(w, "NMARK= %d\n", (int)ord.nzone);
    for (k = 0; k < ord.nzone; k++) {
        char nm[GR_NAME_MAX];
        int64_t j;
        su2_marker_name(&ord.zone[k], nm, sizeof nm);
        gr_wfile_printf(w, "MARKER_TAG= %s\nMARKER_ELEMS= %lld\n", nm,
                        (long long)(ord.tri_start[k + 1] - ord.tri_start[k] +
                                    ord.quad_start[k + 1] - ord.quad_start[k]));
        for (j = ord.tri_start[k]; j < ord.tri_start[k + 1]; j++) {
            int32_t f[3];
            memcpy(f, m->tri + 3 * (size_t)ord.tri_idx[j], sizeof f);
            gr_fgn_flip(f, 3); /* graft inward -> SU2 outward */
            su2_put_conn(w, 5, f, 3, -1);
        }
        for (j = ord.quad_start[k]; j < ord.quad_start[k + 1]; j++) {
            int32_t f[4];
            memcpy(f, m->quad + 4 * (size_t)ord.quad_idx[j], sizeof f);
            gr_fgn_flip(f, 4);
            su2_put_conn(w, 9, f, 4, -1);
        }
    }
    gr_fgn_order_free(ctx, &ord);
    return GR_OK;
}
