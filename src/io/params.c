/* params.c - the baseline parameters (the paper's input file E): lines of
 *     key = value          # comment
 * Each key is also a command-line flag of the same name.  Unknown keys,
 * repeated keys in one file and bad values are errors naming the line. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "io/ioutil.h"

void gr_vol_params_default(gr_vol_params *p)
{
    memset(p, 0, sizeof *p);
    p->growth_ratio = 1.2;
    p->layers = 0;
    p->convex_angle = 75.0; /* see README: trailing edges, not 90-degree edges */
    p->gradation = 1.2;
    p->farfield = 10.0;
    p->sym_axis = -1;
    p->alpha = 2.0;
    p->feature_angle = 40.0;
}

/* A finite double in (lo, hi] (lo_open) or [lo, hi]. */
static int par_double(gr_ctx *ctx, const char *key, const char *v, const char *where,
                      double lo, double hi, int lo_open, double *out)
{
    char *e;
    double x;
    if (!*v)
        return gr_error(ctx, GR_EINVAL, "%s: %s needs a value", where, key);
    x = strtod(v, &e);
    if (*e || e == v || !isfinite(x))
        return gr_error(ctx, GR_EINVAL, "%s: %s: '%s' is not a number", where, key, v);
    if ((lo_open ? x <= lo : x < lo) || x > hi)
        return gr_error(ctx, GR_EINVAL, "%s: %s = %s is out of range (%s%g, %g]", where, key,
                        v, lo_open ? "" : "=", lo, hi);
    *out = x;
    return GR_OK;
}

static int par_box(gr_ctx *ctx, const char *v, const char *where, gr_vol_params *p)
{
    double b[6];
    const char *s = v;
    int i;
    for (i = 0; i < 6; i++) {
        char *e;
        b[i] = strtod(s, &e);
        if (e == s || !isfinite(b[i]))
            break;
        s = e;
        while (*s == ' ' || *s == '\t')
            s++;
        if (i < 5 && *s++ != ',')
            break;
    }
    if (i < 6 || *s)
        return gr_error(ctx, GR_EINVAL, "%s: farfield: '%s' is neither a size factor nor "
                        "xmin,ymin,zmin,xmax,ymax,zmax", where, v);
    for (i = 0; i < 3; i++)
        if (!(b[i] < b[i + 3]))
            return gr_error(ctx, GR_EINVAL, "%s: farfield box: min %g is not below max %g "
                            "on %c", where, b[i], b[i + 3], "xyz"[i]);
    memcpy(p->box, b, sizeof b);
    p->has_box = 1;
    return GR_OK;
}

static int par_farfield(gr_ctx *ctx, const char *v, const char *where, gr_vol_params *p)
{
    if (strchr(v, ','))
        return par_box(ctx, v, where, p);
    GR_TRY(par_double(ctx, "farfield", v, where, 0.5, 1e6, 1, &p->farfield));
    p->has_box = 0;
    return GR_OK;
}

/* "y=0", "z = -1.5" or "none". */
static int par_symmetry(gr_ctx *ctx, const char *v, const char *where, gr_vol_params *p)
{
    char c = (char)tolower((unsigned char)v[0]);
    const char *s = v + 1;
    char *e;
    double x;
    if (strcmp(v, "none") == 0) {
        p->sym_axis = -1;
        p->sym_value = 0.0;
        return GR_OK;
    }
    while (*s == ' ')
        s++;
    if ((c != 'x' && c != 'y' && c != 'z') || *s != '=')
        return gr_error(ctx, GR_EINVAL, "%s: symmetry: expected x=V, y=V, z=V or none, "
                        "got '%s'", where, v);
    x = strtod(s + 1, &e);
    if (e == s + 1 || *e || !isfinite(x))
        return gr_error(ctx, GR_EINVAL, "%s: symmetry: bad plane value in '%s'", where, v);
    p->sym_axis = c - 'x';
    p->sym_value = x;
    return GR_OK;
}

static int par_layers(gr_ctx *ctx, const char *v, const char *where, gr_vol_params *p)
{
    char *e;
    long n = strtol(v, &e, 10);
    if (!*v || *e || n < 1 || n > 1000)
        return gr_error(ctx, GR_EINVAL, "%s: layers: expected an integer in [1, 1000], "
                        "got '%s'", where, v);
    p->layers = (int32_t)n;
    return GR_OK;
}

/* surface_method = remesh | front (GR_SURF_*). */
static int par_method(gr_ctx *ctx, const char *v, const char *where, gr_vol_params *p)
{
    if (strcmp(v, "remesh") == 0)
        p->surface_method = GR_SURF_REMESH;
    else if (strcmp(v, "front") == 0)
        p->surface_method = GR_SURF_FRONT;
    else
        return gr_error(ctx, GR_EINVAL, "%s: surface_method: '%s' is not remesh or front",
                        where, v);
    return GR_OK;
}

int gr_vol_params_set(gr_ctx *ctx, gr_vol_params *p, const char *key, const char *value,
                      const char *where)
{
    if (!p || !key || !value)
        return gr_error(ctx, GR_EINVAL, "params: NULL argument");
    if (!where)
        where = "params";
    if (strcmp(key, "first_height") == 0)
        return par_double(ctx, key, value, where, 0.0, 1e30, 1, &p->first_height);
    if (strcmp(key, "growth_ratio") == 0)
        return par_double(ctx, key, value, where, 1.0, 3.0, 0, &p->growth_ratio);
    if (strcmp(key, "layers") == 0)
        return par_layers(ctx, value, where, p);
    if (strcmp(key, "total_height") == 0)
        return par_double(ctx, key, value, where, 0.0, 1e30, 1, &p->total_height);
    if (strcmp(key, "convex_angle") == 0)
        return par_double(ctx, key, value, where, 0.0, 180.0, 0, &p->convex_angle);
    if (strcmp(key, "surface_size") == 0)
        return par_double(ctx, key, value, where, 0.0, 1e30, 1, &p->surface_size);
    if (strcmp(key, "gradation") == 0)
        return par_double(ctx, key, value, where, 1.0, 10.0, 0, &p->gradation);
    if (strcmp(key, "farfield") == 0)
        return par_farfield(ctx, value, where, p);
    if (strcmp(key, "symmetry") == 0)
        return par_symmetry(ctx, value, where, p);
    if (strcmp(key, "alpha") == 0)
        return par_double(ctx, key, value, where, 0.0, 1e3, 1, &p->alpha);
    if (strcmp(key, "feature_angle") == 0)
        return par_double(ctx, key, value, where, 0.0, 180.0, 1, &p->feature_angle);
    if (strcmp(key, "merge_tol") == 0)
        return par_double(ctx, key, value, where, 0.0, 1e30, 0, &p->merge_tol);
    if (strcmp(key, "surface_method") == 0)
        return par_method(ctx, value, where, p);
    return gr_error(ctx, GR_EINVAL, "%s: unknown key '%s' (first_height growth_ratio layers "
                    "total_height convex_angle surface_size gradation farfield symmetry alpha "
                    "feature_angle merge_tol surface_method)", where, key);
}

/* Trim blanks at both ends of s[0..n) in place; returns the start. */
static char *par_trim(char *s)
{
    char *e = s + strlen(s);
    while (*s == ' ' || *s == '\t')
        s++;
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r'))
        *--e = 0;
    return s;
}

static int par_line(gr_ctx *ctx, char *line, const char *name, long lineno, gr_vol_params *p,
                    unsigned *seen)
{
    static const char *keys[] = {"first_height", "growth_ratio", "layers", "total_height",
                                 "convex_angle", "surface_size", "gradation", "farfield",
                                 "symmetry", "alpha", "feature_angle", "merge_tol",
                                 "surface_method"};
    char where[512], *eq, *key, *val, *hash = strchr(line, '#');
    unsigned i;
    if (hash)
        *hash = 0;
    key = par_trim(line);
    if (!*key)
        return GR_OK;
    snprintf(where, sizeof where, "%s:%ld", name, lineno);
    eq = strchr(key, '=');
    if (!eq)
        return gr_error(ctx, GR_EINVAL, "%s: expected 'key = value', got '%s'", where, key);
    *eq = 0;
    key = par_trim(key);
    val = par_trim(eq + 1);
    for (i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (strcmp(key, keys[i]) == 0) {
            if (*seen & (1u << i))
                return gr_error(ctx, GR_EINVAL, "%s: %s is given twice", where, key);
            *seen |= 1u << i;
        }
    return gr_vol_params_set(ctx, p, key, val, where);
}

int gr_vol_params_parse(gr_ctx *ctx, const char *buf, size_t len, const char *name,
                        gr_vol_params *p)
{
    char line[1024];
    size_t i = 0;
    long lineno = 0;
    unsigned seen = 0;
    if (!p || (!buf && len))
        return gr_error(ctx, GR_EINVAL, "params: NULL argument");
    if (!name)
        name = "params";
    while (i < len) {
        size_t n = 0;
        lineno++;
        while (i < len && buf[i] != '\n') {
            if (buf[i] == 0)
                return gr_error(ctx, GR_EFORMAT, "%s:%ld: NUL byte: not a text file", name,
                                lineno);
            if (n + 1 >= sizeof line)
                return gr_error(ctx, GR_EFORMAT, "%s:%ld: line longer than %d characters",
                                name, lineno, (int)sizeof line - 1);
            line[n++] = buf[i++];
        }
        line[n] = 0;
        i++;
        GR_TRY(par_line(ctx, line, name, lineno, p, &seen));
    }
    return GR_OK;
}

int gr_vol_params_read(gr_ctx *ctx, const char *path, gr_vol_params *p)
{
    char *buf;
    size_t len;
    int rc;
    GR_TRY(gr_file_read_all(ctx, path, &buf, &len));
    rc = gr_vol_params_parse(ctx, buf, len, path, p);
    gr_free(ctx, buf);
    return rc;
}

static int par_fmt_len(char *buf, size_t cap, size_t at, const char *key, const char *val)
{
    int n = snprintf(at < cap ? buf + at : NULL, at < cap ? cap - at : 0, "%s = %s\n", key,
                     val);
    return n < 0 ? 0 : n;
}

int gr_vol_params_format(const gr_vol_params *p, char *buf, size_t cap)
{
    char v[256], a[6][32];
    size_t at = 0;
    int i;
    if (cap && buf)
        buf[0] = 0;
    else
        buf = NULL, cap = 0;
#define PAR_D(key, x) (gr_fmt_double(v, sizeof v, (x)), at += (size_t)par_fmt_len(buf, cap, at, key, v))
    if (p->first_height > 0)
        PAR_D("first_height", p->first_height);
    PAR_D("growth_ratio", p->growth_ratio);
    if (p->layers > 0) {
        snprintf(v, sizeof v, "%d", (int)p->layers);
        at += (size_t)par_fmt_len(buf, cap, at, "layers", v);
    }
    if (p->total_height > 0)
        PAR_D("total_height", p->total_height);
    PAR_D("convex_angle", p->convex_angle);
    if (p->surface_size > 0)
        PAR_D("surface_size", p->surface_size);
    PAR_D("gradation", p->gradation);
    if (p->has_box) {
        for (i = 0; i < 6; i++)
            gr_fmt_double(a[i], sizeof a[i], p->box[i]);
        snprintf(v, sizeof v, "%s,%s,%s,%s,%s,%s", a[0], a[1], a[2], a[3], a[4], a[5]);
        at += (size_t)par_fmt_len(buf, cap, at, "farfield", v);
    } else {
        PAR_D("farfield", p->farfield);
    }
    if (p->sym_axis >= 0 && p->sym_axis < 3) {
        gr_fmt_double(a[0], sizeof a[0], p->sym_value);
        snprintf(v, sizeof v, "%c=%s", "xyz"[p->sym_axis], a[0]);
    } else {
        snprintf(v, sizeof v, "none");
    }
    at += (size_t)par_fmt_len(buf, cap, at, "symmetry", v);
    PAR_D("alpha", p->alpha);
    PAR_D("feature_angle", p->feature_angle);
    if (p->merge_tol > 0)
        PAR_D("merge_tol", p->merge_tol);
    if (p->surface_method == GR_SURF_REMESH || p->surface_method == GR_SURF_FRONT)
        at += (size_t)par_fmt_len(buf, cap, at, "surface_method",
                                  p->surface_method == GR_SURF_FRONT ? "front" : "remesh");
#undef PAR_D
    return (int)at;
}

int gr_vol_params_check(gr_ctx *ctx, const gr_vol_params *p)
{
    if (p->first_height <= 0)
        return gr_error(ctx, GR_EINVAL, "params: first_height is required (the first prism "
                        "layer height, > 0)");
    if (p->surface_size > 0 && p->first_height >= p->surface_size)
        return gr_error(ctx, GR_EINVAL, "params: first_height %g is not below the surface "
                        "size %g", p->first_height, p->surface_size);
    if (p->layers > 0 && p->total_height > 0)
        return gr_error(ctx, GR_EINVAL, "params: give layers or total_height, not both");
    if (p->total_height > 0 && p->total_height < p->first_height)
        return gr_error(ctx, GR_EINVAL, "params: total_height %g is below first_height %g",
                        p->total_height, p->first_height);
    return GR_OK;
}
