/* mesh.c - the mesh container: init, free, copy, zone table. */
#include "mesh/mesh.h"

#include <stdio.h>
#include <string.h>
#include "core/ctx.h"

void gr_mesh_init(gr_mesh *m)
{
    memset(m, 0, sizeof *m);
}

void gr_mesh_free(gr_ctx *ctx, gr_mesh *m)
{
    gr_free(ctx, m->xyz);
    gr_free(ctx, m->tri);
    gr_free(ctx, m->tri_zone);
    gr_free(ctx, m->quad);
    gr_free(ctx, m->quad_zone);
    gr_free(ctx, m->tet);
    gr_free(ctx, m->pyr);
    gr_free(ctx, m->pri);
    gr_free(ctx, m->hex);
    gr_free(ctx, m->zone);
    gr_mesh_init(m);
}

static int dup_array(gr_ctx *ctx, void **dst, const void *src, size_t n, size_t esz)
{
    *dst = NULL;
    if (!src || n == 0)
        return GR_OK;
    *dst = gr_alloc(ctx, n, esz);
    if (!*dst)
        return GR_ENOMEM;
    memcpy(*dst, src, n * esz);
    return GR_OK;
}

int gr_mesh_copy(gr_ctx *ctx, gr_mesh *dst, const gr_mesh *src)
{
    gr_mesh m = *src;
    int rc = GR_OK;
    size_t i32 = sizeof(int32_t);
    gr_mesh_init(dst);
    m.xyz = NULL; /* so a failed copy frees only what it made */
    m.tri = m.tri_zone = m.quad = m.quad_zone = NULL;
    m.tet = m.pyr = m.pri = m.hex = NULL;
    m.zone = NULL;
    if (!rc) rc = dup_array(ctx, (void **)&m.xyz, src->xyz, 3 * (size_t)src->nnode, sizeof(double));
    if (!rc) rc = dup_array(ctx, (void **)&m.tri, src->tri, 3 * (size_t)src->ntri, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.tri_zone, src->tri_zone, (size_t)src->ntri, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.quad, src->quad, 4 * (size_t)src->nquad, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.quad_zone, src->quad_zone, (size_t)src->nquad, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.tet, src->tet, 4 * (size_t)src->ntet, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.pyr, src->pyr, 5 * (size_t)src->npyr, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.pri, src->pri, 6 * (size_t)src->npri, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.hex, src->hex, 8 * (size_t)src->nhex, i32);
    if (!rc) rc = dup_array(ctx, (void **)&m.zone, src->zone, (size_t)src->nzone, sizeof(gr_zone));
    if (rc) {
        gr_mesh_free(ctx, &m);
        return rc;
    }
    *dst = m;
    return GR_OK;
}

const gr_zone *gr_mesh_zone(const gr_mesh *m, int32_t tag)
{
    int32_t i;
    for (i = 0; i < m->nzone; i++)
        if (m->zone[i].tag == tag)
            return &m->zone[i];
    return NULL;
}

static const char *const bc_names[] = {"none", "wall", "adjacent", "fixed_adjacent",
                                       "fixed", "inner_tet", "inner_layer"};

const char *gr_bc_name(int type)
{
    if (type < 0 || type > GR_BC_INNER_LAYER)
        return "invalid";
    return bc_names[type];
}

int gr_bc_parse(const char *name)
{
    int i;
    for (i = 0; i <= GR_BC_INNER_LAYER; i++)
        if (strcmp(name, bc_names[i]) == 0)
            return i;
    return -1;
}

int gr_kind_nodes(int kind)
{
    static const int n[4] = {4, 5, 6, 8};
    return kind >= 0 && kind < 4 ? n[kind] : 0;
}

const char *gr_kind_name(int kind)
{
    static const char *const n[4] = {"tetrahedron", "pyramid", "prism", "hexahedron"};
    return kind >= 0 && kind < 4 ? n[kind] : "?";
}

int32_t gr_mesh_count(const gr_mesh *m, int kind)
{
    switch (kind) {
    case GR_TET: return m->ntet;
    case GR_PYR: return m->npyr;
    case GR_PRI: return m->npri;
    case GR_HEX: return m->nhex;
    default: return 0;
    }
}

int32_t *gr_mesh_conn(const gr_mesh *m, int kind)
{
    switch (kind) {
    case GR_TET: return m->tet;
    case GR_PYR: return m->pyr;
    case GR_PRI: return m->pri;
    case GR_HEX: return m->hex;
    default: return NULL;
    }
}

int64_t gr_mesh_nelem(const gr_mesh *m)
{
    return (int64_t)m->ntet + m->npyr + m->npri + m->nhex;
}

void gr_mesh_elem_split(const gr_mesh *m, int64_t id, int *kind, int32_t *local)
{
    int k;
    for (k = 0; k < 3; k++) {
        int32_t n = gr_mesh_count(m, k);
        if (id < n)
            break;
        id -= n;
    }
    *kind = k;
    *local = (int32_t)id;
}

int gr_mesh_add_zone(gr_ctx *ctx, gr_mesh *m, int32_t tag, int type, const char *name)
{
    gr_zone *z;
    if (gr_mesh_zone(m, tag))
        return gr_error(ctx, GR_EINVAL, "zone tag %d defined twice", (int)tag);
    GR_TRY(gr_realloc(ctx, (void **)&m->zone, (size_t)m->nzone + 1, sizeof *m->zone));
    z = &m->zone[m->nzone++];
    memset(z, 0, sizeof *z);
    z->tag = tag;
    z->type = type;
    if (name && *name) {
        strncpy(z->name, name, GR_NAME_MAX - 1);
        z->name[GR_NAME_MAX - 1] = '\0';
    } else {
        snprintf(z->name, GR_NAME_MAX, "zone%d", (int)tag);
    }
    return GR_OK;
}

static int fill_from(gr_ctx *ctx, gr_mesh *m, const int32_t *tags, int32_t n)
{
    int32_t i, last = 0;
    int have_last = 0;
    for (i = 0; i < n; i++) {
        if (have_last && tags[i] == last)
            continue;
        last = tags[i];
        have_last = 1;
        if (!gr_mesh_zone(m, last))
            GR_TRY(gr_mesh_add_zone(ctx, m, last, GR_BC_NONE, NULL));
    }
    return GR_OK;
}

int gr_mesh_fill_zones(gr_ctx *ctx, gr_mesh *m)
{
    if (m->tri_zone)
        GR_TRY(fill_from(ctx, m, m->tri_zone, m->ntri));
    if (m->quad_zone)
        GR_TRY(fill_from(ctx, m, m->quad_zone, m->nquad));
    return GR_OK;
}
