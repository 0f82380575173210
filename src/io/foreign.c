/* foreign.c - conventions of the VTK/SU2/Gmsh family against graft's UGRID
 * order, and the repairs SU2 itself makes when it loads a mesh (SU2's
 * geometry preprocessing re-orients inverted interior elements and
 * boundary elements; real SU2 test meshes rely on it: the
 * hexahedra of su2code/TestCases' mixed hex-prism-pyramid beam are all
 * mirrored, and one marker mixes both face orientations).
 *
 * Boundary faces are matched to element faces through a hash of the
 * boundary faces, probed only by elements with at least three boundary
 * nodes (a byte flag per node), so the cost on a big mesh is one pass
 * over the connectivity. */
#include "io/foreign.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "core/hash.h"
#include "mesh/mesh.h"

const int gr_fgn_pyr_vtk[5] = {1, 0, 3, 4, 2};
const int gr_fgn_pyr_from_vtk[5] = {1, 0, 4, 2, 3};
const int gr_fgn_pri_vtk[6] = {0, 2, 1, 3, 5, 4};

static int fgn_contains(const char *hay, const char *needle)
{
    size_t n = strlen(hay), k = strlen(needle), i, j;
    for (i = 0; i + k <= n; i++) {
        for (j = 0; j < k; j++) {
            int c = (unsigned char)hay[i + j];
            if (c >= 'A' && c <= 'Z')
                c += 'a' - 'A';
            if (c != needle[j])
                break;
        }
        if (j == k)
            return 1;
    }
    return 0;
}

int gr_fgn_guess_bc(const char *name)
{
    static const char *const fixed[] = {"far", "inlet", "outlet", "inflow", "outflow"};
    size_t i;
    for (i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
        if (fgn_contains(name, fixed[i]))
            return GR_BC_FIXED;
    if (fgn_contains(name, "sym"))
        return GR_BC_ADJACENT;
    return GR_BC_WALL;
}

void gr_fgn_flip(int32_t *f, int nv)
{
    int32_t t = f[1];
    f[1] = f[nv - 1];
    f[nv - 1] = t;
}

int gr_fgn_put_i64(char *p, int64_t v)
{
    char t[24];
    uint64_t u = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    int n = 0, k = 0;
    do {
        t[n++] = (char)('0' + (int)(u % 10));
        u /= 10;
    } while (u);
    if (v < 0)
        p[k++] = '-';
    while (n)
        p[k++] = t[--n];
    return k;
}

/* ---- element orientation ---- */

/* Corner tetrahedra (UGRID numbering), each positive for a valid element:
 * det(x[b]-x[a], x[c]-x[a], x[d]-x[a]) > 0. */
static const int8_t fgn_tet_corner[1][4] = {{0, 1, 2, 3}};
static const int8_t fgn_pyr_corner[4][4] = {{0, 3, 1, 2}, {3, 4, 0, 2}, {4, 1, 3, 2}, {1, 0, 4, 2}};
static const int8_t fgn_pri_corner[6][4] = {{0, 1, 2, 3}, {1, 2, 0, 4}, {2, 0, 1, 5},
                                            {3, 5, 4, 0}, {4, 3, 5, 1}, {5, 4, 3, 2}};
static const int8_t fgn_hex_corner[8][4] = {{0, 1, 3, 4}, {1, 2, 0, 5}, {2, 3, 1, 6},
                                            {3, 0, 2, 7}, {4, 7, 5, 0}, {5, 4, 6, 1},
                                            {6, 5, 7, 2}, {7, 6, 4, 3}};
/* The mirror image of each kind (new node k = old node perm[k]). */
static const int8_t fgn_mirror[4][8] = {{0, 2, 1, 3}, {1, 0, 2, 4, 3}, {0, 2, 1, 3, 5, 4},
                                        {0, 3, 2, 1, 4, 7, 6, 5}};

/* -1 if the corner is certainly negative, +1 certainly positive, 0 unsure.
 * The bound is above Shewchuk's (7 + 56 eps) eps for orient3d. */
static int fgn_corner_sign(const double *a, const double *b, const double *c, const double *d)
{
    double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    double wx = d[0] - a[0], wy = d[1] - a[1], wz = d[2] - a[2];
    double det = ux * (vy * wz - vz * wy) + uy * (vz * wx - vx * wz) + uz * (vx * wy - vy * wx);
    double perm = fabs(ux) * (fabs(vy * wz) + fabs(vz * wy)) +
                  fabs(uy) * (fabs(vz * wx) + fabs(vx * wz)) +
                  fabs(uz) * (fabs(vx * wy) + fabs(vy * wx));
    double bound = 1e-15 * perm;
    if (det > bound)
        return 1;
    if (det < -bound)
        return -1;
    return 0;
}

int gr_fgn_fix_elements(gr_ctx *ctx, gr_mesh *m, int64_t *nfixed)
{
    const int8_t(*corner[4])[4] = {fgn_tet_corner, fgn_pyr_corner, fgn_pri_corner,
                                   fgn_hex_corner};
    static const int ncorner[4] = {1, 4, 6, 8};
    int64_t fixed = 0;
    int kind;
    GR_UNUSED(ctx);
    for (kind = GR_TET; kind <= GR_HEX; kind++) {
        int32_t n = gr_mesh_count(m, kind), i;
        int32_t *conn = gr_mesh_conn(m, kind);
        int nv = gr_kind_nodes(kind), c, k;
        for (i = 0; i < n; i++) {
            int32_t *e = conn + (size_t)i * nv, old[8];
            for (c = 0; c < ncorner[kind]; c++) {
                const int8_t *t = corner[kind][c];
                if (fgn_corner_sign(m->xyz + 3 * (size_t)e[t[0]], m->xyz + 3 * (size_t)e[t[1]],
                                    m->xyz + 3 * (size_t)e[t[2]],
                                    m->xyz + 3 * (size_t)e[t[3]]) >= 0)
                    break;
            }
            if (c < ncorner[kind])
                continue;
            memcpy(old, e, (size_t)nv * sizeof *e);
            for (k = 0; k < nv; k++)
                e[k] = old[fgn_mirror[kind][k]];
            fixed++;
        }
    }
    if (nfixed)
        *nfixed = fixed;
    return GR_OK;
}

/* ---- boundary face orientation ---- */

/* Element faces with the right-hand normal pointing INTO the element
 * (UGRID numbering); -1 pads triangles. */
static const int8_t fgn_tet_face[4][4] = {{0, 1, 2, -1}, {0, 2, 3, -1}, {0, 3, 1, -1},
                                          {1, 3, 2, -1}};
static const int8_t fgn_pyr_face[5][4] = {{1, 0, 3, 4}, {1, 2, 0, -1}, {0, 2, 3, -1},
                                          {3, 2, 4, -1}, {4, 2, 1, -1}};
static const int8_t fgn_pri_face[5][4] = {{0, 1, 2, -1}, {3, 5, 4, -1}, {0, 3, 4, 1},
                                          {1, 4, 5, 2}, {2, 5, 3, 0}};
static const int8_t fgn_hex_face[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                                          {1, 5, 6, 2}, {2, 6, 7, 3}, {3, 7, 4, 0}};

/* 1 same cyclic order, -1 reversed, 0 neither (f and g hold the same set). */
static int fgn_same_cycle(const int32_t *f, const int32_t *g, int nv)
{
    int j;
    for (j = 0; j < nv; j++)
        if (g[j] == f[0])
            break;
    if (j == nv)
        return 0;
    if (g[(j + 1) % nv] == f[1])
        return 1;
    if (g[(j + nv - 1) % nv] == f[1])
        return -1;
    return 0;
}

typedef struct fgn_faces {
    gr_hash h3, h4;
    uint8_t *cnt3, *cnt4; /* elements seen: 0, 1, 2 = two or more */
    uint8_t *rev3, *rev4; /* 1 if the first element saw the face reversed */
} fgn_faces;

static void fgn_probe(const gr_mesh *m, fgn_faces *F, const uint8_t *flag, const int32_t *e,
                      const int8_t *face)
{
    int32_t g[4], key[4];
    int nv = face[3] < 0 ? 3 : 4, k, s;
    int32_t idx;
    const int32_t *f;
    uint8_t *cnt, *rev;
    for (k = 0; k < nv; k++) {
        g[k] = e[face[k]];
        if (!flag[g[k]])
            return; /* not all on the boundary: no hash probe */
    }
    gr_hash_sort_key(nv, g, key);
    if (nv == 3) {
        if (m->ntri == 0 || (idx = gr_hash_get(&F->h3, key)) < 0)
            return;
        f = m->tri + 3 * (size_t)idx;
        cnt = F->cnt3 + idx;
        rev = F->rev3 + idx;
    } else {
        if (m->nquad == 0 || (idx = gr_hash_get(&F->h4, key)) < 0)
            return;
        f = m->quad + 4 * (size_t)idx;
        cnt = F->cnt4 + idx;
        rev = F->rev4 + idx;
    }
    s = fgn_same_cycle(f, g, nv);
    if (s == 0)
        return;
    if (*cnt == 0)
        *rev = (uint8_t)(s < 0);
    if (*cnt < 2)
        (*cnt)++;
}

static int fgn_build(gr_ctx *ctx, gr_hash *h, const int32_t *faces, int32_t n, int nv,
                     uint8_t *flag)
{
    int32_t i, key[4];
    int k;
    GR_TRY(gr_hash_init(ctx, h, nv, (size_t)n));
    for (i = 0; i < n; i++) {
        const int32_t *f = faces + (size_t)i * nv;
        for (k = 0; k < nv; k++)
            flag[f[k]] = 1;
        gr_hash_sort_key(nv, f, key);
        GR_TRY(gr_hash_put(ctx, h, key, i, NULL)); /* a duplicate keeps the first */
    }
    return GR_OK;
}

static int fgn_orient(gr_ctx *ctx, gr_mesh *m, fgn_faces *F, uint8_t *flag, int flip_default,
                      int64_t *odd)
{
    static const int8_t(*const faces[4])[4] = {fgn_tet_face, fgn_pyr_face, fgn_pri_face,
                                               fgn_hex_face};
    static const int nface[4] = {4, 5, 5, 6};
    int kind;
    int32_t i;
    GR_TRY(fgn_build(ctx, &F->h3, m->tri, m->ntri, 3, flag));
    GR_TRY(fgn_build(ctx, &F->h4, m->quad, m->nquad, 4, flag));
    for (kind = GR_TET; kind <= GR_HEX; kind++) {
        int32_t n = gr_mesh_count(m, kind);
        const int32_t *conn = gr_mesh_conn(m, kind);
        int nv = gr_kind_nodes(kind), k, nb;
        for (i = 0; i < n; i++) {
            const int32_t *e = conn + (size_t)i * nv;
            for (k = nb = 0; k < nv; k++)
                nb += flag[e[k]];
            if (nb < 3)
                continue;
            for (k = 0; k < nface[kind]; k++)
                fgn_probe(m, F, flag, e, faces[kind][k]);
        }
    }
    for (i = 0; i < m->ntri; i++) {
        int flip = F->cnt3[i] == 1 ? F->rev3[i] : flip_default;
        *odd += F->cnt3[i] == 1 && F->rev3[i] != flip_default;
        if (flip)
            gr_fgn_flip(m->tri + 3 * (size_t)i, 3);
    }
    for (i = 0; i < m->nquad; i++) {
        int flip = F->cnt4[i] == 1 ? F->rev4[i] : flip_default;
        *odd += F->cnt4[i] == 1 && F->rev4[i] != flip_default;
        if (flip)
            gr_fgn_flip(m->quad + 4 * (size_t)i, 4);
    }
    return GR_OK;
}

int gr_fgn_orient_faces(gr_ctx *ctx, gr_mesh *m, int flip_default, int64_t *nflip_odd)
{
    fgn_faces F;
    uint8_t *flag;
    int64_t odd = 0;
    int rc;
    if (nflip_odd)
        *nflip_odd = 0;
    if (m->ntri == 0 && m->nquad == 0)
        return GR_OK;
    memset(&F, 0, sizeof F);
    flag = (uint8_t *)gr_calloc(ctx, (size_t)m->nnode + 1, 1);
    F.cnt3 = (uint8_t *)gr_calloc(ctx, (size_t)m->ntri + 1, 1);
    F.rev3 = (uint8_t *)gr_calloc(ctx, (size_t)m->ntri + 1, 1);
    F.cnt4 = (uint8_t *)gr_calloc(ctx, (size_t)m->nquad + 1, 1);
    F.rev4 = (uint8_t *)gr_calloc(ctx, (size_t)m->nquad + 1, 1);
    if (!flag || !F.cnt3 || !F.rev3 || !F.cnt4 || !F.rev4)
        rc = GR_ENOMEM;
    else
        rc = fgn_orient(ctx, m, &F, flag, flip_default, &odd);
    gr_hash_free(ctx, &F.h3);
    gr_hash_free(ctx, &F.h4);
    gr_free(ctx, flag);
    gr_free(ctx, F.cnt3);
    gr_free(ctx, F.rev3);
    gr_free(ctx, F.cnt4);
    gr_free(ctx, F.rev4);
    if (nflip_odd)
        *nflip_odd = odd;
    return rc;
}

int gr_fgn_after_read(gr_ctx *ctx, gr_mesh *m, const char *name)
{
    int64_t nfix = 0, nodd = 0;
    GR_TRY(gr_fgn_fix_elements(ctx, m, &nfix));
    GR_TRY(gr_fgn_orient_faces(ctx, m, 1, &nodd));
    if (nfix)
        gr_log(ctx, GR_LOG_WARN, "%s: %lld mirrored elements re-ordered to positive volume", name,
               (long long)nfix);
    if (nodd)
        gr_log(ctx, GR_LOG_INFO, "%s: %lld boundary faces already pointed into the volume", name,
               (long long)nodd);
    return GR_OK;
}

/* ---- writer order ---- */

static int fgn_zone_cmp(const void *a, const void *b)
{
    int32_t x = ((const gr_zone *)a)->tag, y = ((const gr_zone *)b)->tag;
    return x < y ? -1 : x > y;
}

static int32_t fgn_zone_find(const gr_zone *z, int32_t n, int32_t tag)
{
    int32_t lo = 0, hi = n - 1;
    while (lo <= hi) {
        int32_t mid = lo + (hi - lo) / 2;
        if (z[mid].tag == tag)
            return mid;
        if (z[mid].tag < tag)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

static int fgn_i32_cmp(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return x < y ? -1 : x > y;
}

/* Face tags that have no zone among the first nbase (sorted) zones. */
static void fgn_collect(const gr_fgn_order *o, int32_t nbase, const int32_t *tags, int32_t n,
                        int32_t *extra, int32_t *nextra)
{
    int32_t i;
    for (i = 0; i < n; i++) {
        if (i > 0 && tags[i] == tags[i - 1])
            continue;
        if (fgn_zone_find(o->zone, nbase, tags[i]) < 0)
            extra[(*nextra)++] = tags[i];
    }
}

static int fgn_add_missing(gr_ctx *ctx, gr_fgn_order *o, const gr_mesh *m)
{
    int32_t nt = m->tri_zone ? m->ntri : 0, nq = m->quad_zone ? m->nquad : 0;
    int32_t nextra = 0, nbase = o->nzone, i, nnew = 0;
    int32_t *extra = (int32_t *)gr_alloc(ctx, (size_t)nt + (size_t)nq + 1, sizeof *extra);
    if (!extra)
        return GR_ENOMEM;
    fgn_collect(o, nbase, m->tri_zone, nt, extra, &nextra);
    fgn_collect(o, nbase, m->quad_zone, nq, extra, &nextra);
    qsort(extra, (size_t)nextra, sizeof *extra, fgn_i32_cmp);
    for (i = 0; i < nextra; i++)
        if (i == 0 || extra[i] != extra[i - 1])
            extra[nnew++] = extra[i];
    if (nnew > 0) {
        int rc = gr_realloc(ctx, (void **)&o->zone, (size_t)nbase + (size_t)nnew, sizeof *o->zone);
        if (rc != GR_OK) {
            gr_free(ctx, extra);
            return rc;
        }
        for (i = 0; i < nnew; i++) {
            gr_zone *z = &o->zone[o->nzone++];
            memset(z, 0, sizeof *z);
            z->tag = extra[i];
            snprintf(z->name, sizeof z->name, "zone%d", (int)extra[i]);
        }
        qsort(o->zone, (size_t)o->nzone, sizeof *o->zone, fgn_zone_cmp);
    }
    gr_free(ctx, extra);
    return GR_OK;
}

static int fgn_bucket(gr_ctx *ctx, const gr_fgn_order *o, const int32_t *tags, int32_t n,
                      int64_t **start, int32_t **idx)
{
    int64_t *s;
    int32_t i, *ix, *zi;
    *start = s = (int64_t *)gr_calloc(ctx, (size_t)o->nzone + 1, sizeof *s);
    *idx = ix = (int32_t *)gr_alloc(ctx, (size_t)n + 1, sizeof *ix);
    zi = (int32_t *)gr_alloc(ctx, (size_t)n + 1, sizeof *zi);
    if (!s || !ix || !zi) {
        gr_free(ctx, zi);
        return GR_ENOMEM;
    }
    for (i = 0; i < n; i++) {
        zi[i] = fgn_zone_find(o->zone, o->nzone, tags[i]);
        s[zi[i] + 1]++;
    }
    for (i = 0; i < o->nzone; i++)
        s[i + 1] += s[i];
    for (i = 0; i < n; i++)
        ix[s[zi[i]]++] = i;
    for (i = o->nzone; i > 0; i--) /* the fill advanced each start to the next */
        s[i] = s[i - 1];
    s[0] = 0;
    gr_free(ctx, zi);
    return GR_OK;
}

int gr_fgn_order_make(gr_ctx *ctx, const gr_mesh *m, gr_fgn_order *o)
{
    int32_t i, n = 0;
    int rc = GR_OK;
    memset(o, 0, sizeof *o);
    if (m->ntri > 0 && !m->tri_zone)
        return gr_error(ctx, GR_EINVAL, "triangles without zone tags");
    if (m->nquad > 0 && !m->quad_zone)
        return gr_error(ctx, GR_EINVAL, "quads without zone tags");
    o->zone = (gr_zone *)gr_alloc(ctx, (size_t)m->nzone + 1, sizeof *o->zone);
    if (!o->zone)
        return GR_ENOMEM;
    for (i = 0; i < m->nzone; i++) {
        o->zone[i] = m->zone[i];
        o->zone[i].name[GR_NAME_MAX - 1] = '\0';
    }
    qsort(o->zone, (size_t)m->nzone, sizeof *o->zone, fgn_zone_cmp);
    for (i = 0; i < m->nzone; i++) /* duplicate tags: keep the first */
        if (n == 0 || o->zone[i].tag != o->zone[n - 1].tag)
            o->zone[n++] = o->zone[i];
    o->nzone = n;
    rc = fgn_add_missing(ctx, o, m);
    if (rc == GR_OK)
        rc = fgn_bucket(ctx, o, m->tri_zone, m->ntri, &o->tri_start, &o->tri_idx);
    if (rc == GR_OK)
        rc = fgn_bucket(ctx, o, m->quad_zone, m->nquad, &o->quad_start, &o->quad_idx);
    if (rc != GR_OK)
        gr_fgn_order_free(ctx, o);
    return rc;
}

void gr_fgn_order_free(gr_ctx *ctx, gr_fgn_order *o)
{
    gr_free(ctx, o->zone);
    gr_free(ctx, o->tri_start);
    gr_free(ctx, o->quad_start);
    gr_free(ctx, o->tri_idx);
    gr_free(ctx, o->quad_idx);
    memset(o, 0, sizeof *o);
}

void gr_fgn_store(gr_ctx *ctx, gr_mesh *m, gr_vec conn[4], gr_vec *tri, gr_vec *tri_zone,
                  gr_vec *quad, gr_vec *quad_zone, int mirror_prisms)
{
    int32_t i;
    int k;
    m->ntet = (int32_t)(conn[GR_TET].n / 4);
    m->npyr = (int32_t)(conn[GR_PYR].n / 5);
    m->npri = (int32_t)(conn[GR_PRI].n / 6);
    m->nhex = (int32_t)(conn[GR_HEX].n / 8);
    m->tet = (int32_t *)gr_vec_take(ctx, &conn[GR_TET]);
    m->pyr = (int32_t *)gr_vec_take(ctx, &conn[GR_PYR]);
    m->pri = (int32_t *)gr_vec_take(ctx, &conn[GR_PRI]);
    m->hex = (int32_t *)gr_vec_take(ctx, &conn[GR_HEX]);
    for (i = 0; i < m->npyr; i++) {
        int32_t *e = m->pyr + 5 * (size_t)i, v[5];
        memcpy(v, e, sizeof v);
        for (k = 0; k < 5; k++)
            e[k] = v[gr_fgn_pyr_from_vtk[k]];
    }
    for (i = 0; mirror_prisms && i < m->npri; i++) {
        int32_t *e = m->pri + 6 * (size_t)i, v[6];
        memcpy(v, e, sizeof v);
        for (k = 0; k < 6; k++)
            e[k] = v[gr_fgn_pri_vtk[k]];
    }
    m->ntri = (int32_t)tri_zone->n;
    m->nquad = (int32_t)quad_zone->n;
    m->tri = (int32_t *)gr_vec_take(ctx, tri);
    m->tri_zone = (int32_t *)gr_vec_take(ctx, tri_zone);
    m->quad = (int32_t *)gr_vec_take(ctx, quad);
    m->quad_zone = (int32_t *)gr_vec_take(ctx, quad_zone);
}
