/* format.c - choose a reader or writer from the file name; read whole
 * files, validate what was read, write atomically; UGRID's .mapbc beside
 * the grid file. */
#include <string.h>
#include "core/ctx.h"
#include "io/formats.h"
#include "io/ioutil.h"
#include "mesh/mesh.h"
#include "mesh/validate.h"

static const struct {
    const char *suffix;
    int format;
} suffixes[] = {
    {".lb8l.ugrid", GR_FMT_UGRID_LB8L}, {".b8l.ugrid", GR_FMT_UGRID_B8L},
    {".lb8.ugrid", GR_FMT_UGRID_LB8},   {".b8.ugrid", GR_FMT_UGRID_B8},
    {".ugrid", GR_FMT_UGRID},           {".stl", GR_FMT_STL},
    {".su2", GR_FMT_SU2},               {".msh", GR_FMT_MSH},
    {".vtk", GR_FMT_VTK},               {".vtu", GR_FMT_VTU},
};

int gr_format_from_path(const char *path)
{
    size_t i;
    for (i = 0; i < sizeof suffixes / sizeof suffixes[0]; i++)
        if (gr_path_has_suffix(path, suffixes[i].suffix))
            return suffixes[i].format;
    return GR_FMT_AUTO;
}

static int is_ugrid(int f)
{
    return f >= GR_FMT_UGRID && f <= GR_FMT_UGRID_B8L;
}

int gr_mesh_read_mem(gr_ctx *ctx, int format, const void *buf, size_t len,
                     const char *name, gr_mesh *out)
{
    const char *b = (const char *)buf;
    int rc;
    if (!name)
        name = "(memory)";
    gr_mesh_init(out);
    switch (format) {
    case GR_FMT_STL: rc = gr_stl_read(ctx, b, len, name, out); break;
    case GR_FMT_UGRID:
    case GR_FMT_UGRID_LB8:
    case GR_FMT_UGRID_B8:
    case GR_FMT_UGRID_LB8L:
    case GR_FMT_UGRID_B8L: rc = gr_ugrid_read(ctx, format, b, len, name, out); break;
    case GR_FMT_SU2: rc = gr_su2_read(ctx, b, len, name, out); break;
    case GR_FMT_MSH: rc = gr_msh_read(ctx, b, len, name, out); break;
    case GR_FMT_VTK: rc = gr_vtk_read(ctx, b, len, name, out); break;
    case GR_FMT_VTU: rc = gr_vtu_read(ctx, b, len, name, out); break;
    default: return gr_error(ctx, GR_EUNSUPPORTED, "%s: unknown mesh format", name);
    }
    if (rc == GR_OK)
        rc = gr_mesh_fill_zones(ctx, out);
    if (rc == GR_OK)
        rc = gr_mesh_validate(ctx, out, name);
    if (rc != GR_OK)
        gr_mesh_free(ctx, out);
    return rc;
}

/* "wing.lb8.ugrid" -> "wing.mapbc". */
static int mapbc_path(const char *path, int format, char *out, size_t n)
{
    size_t i, len = strlen(path);
    for (i = 0; i < sizeof suffixes / sizeof suffixes[0]; i++)
        if (suffixes[i].format == format && gr_path_has_suffix(path, suffixes[i].suffix)) {
            len -= strlen(suffixes[i].suffix);
            break;
        }
    if (len + 7 > n)
        return 0;
    memcpy(out, path, len);
    strcpy(out + len, ".mapbc");
    return 1;
}

static int read_mapbc_beside(gr_ctx *ctx, const char *path, int format, gr_mesh *m)
{
    char mp[4096], *buf;
    size_t len;
    FILE *f;
    int rc;
    if (!mapbc_path(path, format, mp, sizeof mp))
        return GR_OK;
    f = fopen(mp, "rb");
    if (!f)
        return GR_OK; /* optional */
    fclose(f);
    GR_TRY(gr_file_read_all(ctx, mp, &buf, &len));
    rc = gr_mapbc_read(ctx, buf, len, mp, m);
    gr_free(ctx, buf);
    return rc;
}

int gr_mesh_read(gr_ctx *ctx, const char *path, gr_mesh *out)
{
    int rc, format = gr_format_from_path(path);
    gr_mesh_init(out);
    if (format == GR_FMT_AUTO)
        return gr_error(ctx, GR_EUNSUPPORTED,
                        "%s: unknown extension (use .stl .ugrid .lb8.ugrid .b8.ugrid "
                        ".lb8l.ugrid .b8l.ugrid .su2 .msh .vtk .vtu)", path);
    gr_progress(ctx, "read", 0.0);
    if (format >= GR_FMT_UGRID_LB8 && format <= GR_FMT_UGRID_B8L) {
        /* streamed into the arrays: a 1 GB grid is not copied twice */
        rc = gr_ugrid_read_file(ctx, format, path, out);
        if (rc == GR_OK)
            rc = gr_mesh_fill_zones(ctx, out);
        if (rc == GR_OK)
            rc = gr_mesh_validate(ctx, out, path);
        if (rc != GR_OK)
            gr_mesh_free(ctx, out);
    } else {
        gr_fmap fm;
        GR_TRY(gr_file_map(ctx, path, &fm));
        rc = gr_mesh_read_mem(ctx, format, fm.buf, fm.len, path, out);
        gr_file_unmap(ctx, &fm);
    }
    if (rc == GR_OK && is_ugrid(format)) {
        rc = read_mapbc_beside(ctx, path, format, out);
        if (rc != GR_OK)
            gr_mesh_free(ctx, out);
    }
    if (rc == GR_OK)
        gr_progress(ctx, "read", 1.0);
    return rc;
}

static int write_one(gr_ctx *ctx, const char *path, int format, const gr_mesh *m,
                     const gr_write_opts *o)
{
    gr_wfile w;
    int rc;
    GR_TRY(gr_wfile_open(ctx, &w, path));
    switch (format) {
    case GR_FMT_STL: rc = gr_stl_write(ctx, &w, m, o); break;
    case GR_FMT_UGRID:
    case GR_FMT_UGRID_LB8:
    case GR_FMT_UGRID_B8:
    case GR_FMT_UGRID_LB8L:
    case GR_FMT_UGRID_B8L: rc = gr_ugrid_write(ctx, format, &w, m, o); break;
    case GR_FMT_SU2: rc = gr_su2_write(ctx, &w, m, o); break;
    case GR_FMT_MSH: rc = gr_msh_write(ctx, &w, m, o); break;
    case GR_FMT_VTK: rc = gr_vtk_write(ctx, &w, m, o); break;
    case GR_FMT_VTU: rc = gr_vtu_write(ctx, &w, m, o); break;
    default: rc = gr_error(ctx, GR_EUNSUPPORTED, "%s: unknown mesh format", path);
    }
    if (rc != GR_OK) {
        gr_wfile_abort(&w);
        gr_error_prefix(ctx, path);
        return rc;
    }
    return gr_wfile_commit(ctx, &w);
}

int gr_mesh_write_check(gr_ctx *ctx, const char *path, const gr_write_opts *opts)
{
    int format = opts && opts->format ? opts->format : gr_format_from_path(path);
    gr_wfile w;
    if (format == GR_FMT_AUTO)
        return gr_error(ctx, GR_EUNSUPPORTED, "%s: unknown extension for output", path);
    GR_TRY(gr_wfile_open(ctx, &w, path));
    gr_wfile_abort(&w);
    return GR_OK;
}

int gr_mesh_write(gr_ctx *ctx, const char *path, const gr_mesh *m, const gr_write_opts *opts)
{
    gr_write_opts def;
    int format;
    if (!opts) {
        memset(&def, 0, sizeof def);
        opts = &def;
    }
    format = opts->format ? opts->format : gr_format_from_path(path);
    if (format == GR_FMT_AUTO)
        return gr_error(ctx, GR_EUNSUPPORTED, "%s: unknown extension for output", path);
    gr_progress(ctx, "write", 0.0);
    GR_TRY(write_one(ctx, path, format, m, opts));
    gr_progress(ctx, "write", 1.0);
    if (is_ugrid(format) && m->nzone > 0) {
        char mp[4096];
        gr_wfile w;
        int rc;
        if (!mapbc_path(path, format, mp, sizeof mp))
            return GR_OK;
        /* the grid without its .mapbc is not the requested output: remove it */
        rc = gr_wfile_open(ctx, &w, mp);
        if (rc == GR_OK) {
            rc = gr_mapbc_write(ctx, &w, m);
            if (rc != GR_OK)
                gr_wfile_abort(&w);
            else
                rc = gr_wfile_commit(ctx, &w);
        }
        if (rc != GR_OK)
            remove(path);
        return rc;
    }
    return GR_OK;
}
