/* tetopt.c - in-place improvement of a tetrahedral mesh (gr_tet_improve):
 * sweeps of topological moves - multi-face removal (2-3 flip and its
 * generalisation, tetopt_face.c) and edge removal (3-2, 4-4, ... up to
 * rings of 7, tetopt_flip.c), after Shewchuk, "Two discrete optimization
 * algorithms for the topological improvement of tetrahedral meshes"
 * (2002) - and optimisation-based smoothing of interior nodes
 * (tetopt_smooth.c; Freitag and Ollivier-Gooch, "Tetrahedral mesh
 * improvement using swapping and smoothing", 1997), toward larger minimum
 * dihedral angles.
 *
 * One sweep: moves on the tets below 20 degrees of effective angle
 * (tetopt.h), smoothing of the nodes of those tets, moves again; the
 * last of three or more sweeps raises the bar to 25 degrees.  A move
 * is made only when the worst quality of the tets it replaces rises, so
 * the worst effective angle of the mesh never falls; every new or moved
 * tet is checked positive exactly.  A tet whose moves all failed is tried
 * again only once something around it changed (dirty flags).  Through
 * gr_topt_improve (the front's fill, whose node array may grow) the tets
 * still below 10 degrees then have an edge split at a new node
 * (tetopt_split.c), each round followed by smoothing and flips of what
 * changed.
 *
 * Face adjacency is built once (counting sort on the smallest node) and
 * every move updates it locally (gr_topt_replace).  Boundary faces of the
 * tetrahedra are never touched: a move only retriangulates a cavity whose
 * outer faces all stay, and nodes on the boundary never move. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "core/par.h"
#include "geom/measure.h"
#include "vol/tetopt.h"

/* Faces opposite node i, outward (geom/measure.h). */
static const int8_t topt_face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/* The smallest and largest cosine of the six dihedral angles of a b c d;
 * 0 when the tet is flat or inverted in floating point.  Written out in
 * scalars (the compiler kept the arrays of a loop version in memory); the
 * operations and their order are those of that version, so are the bits. */
static int topt_cos_range(const double *a, const double *b, const double *c, const double *d,
                          double *cmin, double *cmax)
{
    const double e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
    const double e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
    const double e3x = d[0] - a[0], e3y = d[1] - a[1], e3z = d[2] - a[2];
    /* outward area normals: face 1 (0 3 2), 2 (0 1 3), 3 (0 2 1); n0 closes */
    const double n1x = e3y * e2z - e3z * e2y, n1y = e3z * e2x - e3x * e2z,
                 n1z = e3x * e2y - e3y * e2x;
    const double n2x = e1y * e3z - e1z * e3y, n2y = e1z * e3x - e1x * e3z,
                 n2z = e1x * e3y - e1y * e3x;
    const double n3x = e2y * e1z - e2z * e1y, n3y = e2z * e1x - e2x * e1z,
                 n3z = e2x * e1y - e2y * e1x;
    double n0x, n0y, n0z, l0, l1, l2, l3, r, lo, hi, cs;
    if (!(-(n3x * e3x + n3y * e3y + n3z * e3z) > 0))
        return 0;
    n0x = -(n1x + n2x + n3x);
    n0y = -(n1y + n2y + n3y);
    n0z = -(n1z + n2z + n3z);
    l0 = sqrt(n0x * n0x + n0y * n0y + n0z * n0z);
    l1 = sqrt(n1x * n1x + n1y * n1y + n1z * n1z);
    l2 = sqrt(n2x * n2x + n2y * n2y + n2z * n2z);
    l3 = sqrt(n3x * n3x + n3y * n3y + n3z * n3z);
    r = l0 * l1 * l2 * l3;
    if (!(r > 0) || !(r < HUGE_VAL))
        return 0;
    r = -1.0 / r; /* 1 / (len_i len_j) = len_k len_l / prod */
    lo = 2.0;
    hi = -2.0;
#define TOPT_COS(I, J, K, L)                                                         \
    cs = (n##I##x * n##J##x + n##I##y * n##J##y + n##I##z * n##J##z) * (l##K * l##L * r); \
    lo = cs < lo ? cs : lo;                                                          \
    hi = cs > hi ? cs : hi
    TOPT_COS(0, 1, 2, 3);
    TOPT_COS(0, 2, 1, 3);
    TOPT_COS(0, 3, 1, 2);
    TOPT_COS(1, 2, 0, 3);
    TOPT_COS(1, 3, 0, 2);
    TOPT_COS(2, 3, 0, 1);
#undef TOPT_COS
    *cmin = lo;
    *cmax = hi;
    return 1;
}

double gr_topt_quality(const double *a, const double *b, const double *c, const double *d)
{
    double cmin, cmax, k;
    if (!topt_cos_range(a, b, c, d, &cmin, &cmax))
        return -2.0;
    /* cos of half the supplement of theta_max: acos(x)/2 = acos(sqrt((1+x)/2)) */
    k = sqrt(0.5 * (1.0 - cmin > 0 ? 1.0 - cmin : 0.0));
    return -(cmax > k ? cmax : k);
}

double gr_topt_quality_ids(const gr_topt *m, const int32_t *v)
{
    const double *x = m->xyz;
    return gr_topt_quality(x + 3 * (size_t)v[0], x + 3 * (size_t)v[1], x + 3 * (size_t)v[2],
                           x + 3 * (size_t)v[3]);
}

int gr_topt_positive(const gr_topt *m, const int32_t *v)
{
    const double *x = m->xyz;
    return gr_orient3d(x + 3 * (size_t)v[0], x + 3 * (size_t)v[1], x + 3 * (size_t)v[2],
                       x + 3 * (size_t)v[3]) < 0;
}

uint32_t gr_topt_stamp(gr_topt *m)
{
    if (++m->stamp == 0) {
        memset(m->mark, 0, (size_t)m->cap * sizeof(uint32_t));
        m->stamp = 1;
    }
    return m->stamp;
}

/* ---- slots ---- */

static int topt_grow(gr_topt *m, int32_t need)
{
    int32_t cap;
    if (need <= m->cap)
        return GR_OK;
    if (m->cap > INT32_MAX / 2)
        return gr_error(m->ctx, GR_ERANGE, "tet improve: more than 2^31 tetrahedra");
    cap = m->cap * 2 > need ? m->cap * 2 : need;
    GR_TRY(gr_realloc(m->ctx, (void **)&m->tet, (size_t)cap, 4 * sizeof(int32_t)));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->nb, (size_t)cap, 4 * sizeof(int32_t)));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->q, (size_t)cap, sizeof(double)));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->freel, (size_t)cap, sizeof(int32_t)));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->mark, (size_t)cap, sizeof(uint32_t)));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->dirty, (size_t)cap, 1));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->fresh, (size_t)cap, 1));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->bad, (size_t)cap / 64 + 1, sizeof(uint64_t)));
    memset(m->mark + m->cap, 0, (size_t)(cap - m->cap) * sizeof(uint32_t));
    memset(m->bad + m->cap / 64 + 1, 0, (size_t)(cap / 64 - m->cap / 64) * sizeof(uint64_t));
    m->cap = cap;
    return GR_OK;
}

void gr_topt_set_q(gr_topt *m, int32_t t, double q)
{
    uint64_t bit = (uint64_t)1 << (t & 63);
    m->q[t] = q;
    if (q < m->q_topo)
        m->bad[t >> 6] |= bit;
    else
        m->bad[t >> 6] &= ~bit;
}

/* The bad bits of every slot, anew (after q_topo changed). */
static void topt_mark_bad(gr_topt *m)
{
    int32_t t;
    memset(m->bad, 0, ((size_t)m->cap / 64 + 1) * sizeof(uint64_t));
    for (t = 0; t < m->nslot; t++)
        if (m->tet[4 * (size_t)t] >= 0 && m->q[t] < m->q_topo)
            m->bad[t >> 6] |= (uint64_t)1 << (t & 63);
}

/* The index of the lowest set bit of w != 0 (de Bruijn). */
static int topt_low_bit(uint64_t w)
{
    static const int8_t tab[64] = {
        0,  1,  48, 2,  57, 49, 28, 3,  61, 58, 50, 42, 38, 29, 17, 4,  62, 55, 59, 36, 53, 51,
        43, 22, 45, 39, 33, 30, 24, 18, 12, 5,  63, 47, 56, 27, 60, 41, 37, 16, 54, 35, 52, 21,
        44, 32, 23, 11, 46, 26, 40, 15, 34, 20, 31, 10, 25, 14, 19, 9,  13, 8,  7,  6};
    return tab[((w & (~w + 1)) * 0x03F79D71B4CB0A89ull) >> 58];
}

/* The first bad slot >= t, else n (when none below n). */
static int32_t topt_next_bad(const gr_topt *m, int32_t t, int32_t n)
{
    int32_t i = t >> 6;
    uint64_t w;
    if (t >= n)
        return n;
    w = m->bad[i] & (~(uint64_t)0 << (t & 63));
    while (w == 0) {
        if ((int64_t)++i * 64 >= n)
            return n;
        w = m->bad[i];
    }
    t = 64 * i + topt_low_bit(w);
    return t < n ? t : n;
}

static int32_t topt_new_slot(gr_topt *m)
{
    if (m->nfree > 0)
        return m->freel[--m->nfree];
    return m->nslot++;
}

static void topt_sort3(int32_t *k)
{
    int32_t s;
    if (k[0] > k[1]) { s = k[0]; k[0] = k[1]; k[1] = s; }
    if (k[1] > k[2]) { s = k[1]; k[1] = k[2]; k[2] = s; }
    if (k[0] > k[1]) { s = k[0]; k[0] = k[1]; k[1] = s; }
}

static void topt_face_key(const int32_t *v, int f, int32_t *k)
{
    k[0] = v[topt_face[f][0]];
    k[1] = v[topt_face[f][1]];
    k[2] = v[topt_face[f][2]];
    topt_sort3(k);
}

#define TOPT_DEG 0.017453292519943295 /* radians per degree */
#define TOPT_Q_FIRST 20.0 /* degrees of effective angle: the sweeps' bar */
#define TOPT_Q_LAST 25.0  /* the last sweep's bar */
#define TOPT_Q_SPLIT 10.0 /* below it after the sweeps, a tet's edges may be split */
#define TOPT_SPLIT_ROUNDS 6 /* split passes (each then a sweep), at most */
#define TOPT_MAXNEW GR_TOPT_MAXNEW
#define TOPT_MAXOLD GR_TOPT_MAXOLD
#define TOPT_THREADS 2     /* for the per-tet loops of the setup: at most */
#define TOPT_GRAIN 65536   /* tets per chunk of those loops */

static int topt_same_key(const int32_t *a, const int32_t *b)
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

#define TOPT_NKEY (4 * TOPT_MAXOLD + 4 * TOPT_MAXNEW)
#define TOPT_HASH 512 /* > 2 TOPT_NKEY slots, a power of 2 */

/* The group of equal keys that k belongs to (opened when new). */
static int topt_group(int16_t *slot, const int32_t **gkey, int *ngroup, const int32_t *k)
{
    uint32_t h = (uint32_t)k[0] * 0x9E3779B1u ^ (uint32_t)k[1] * 0x85EBCA77u ^
                 (uint32_t)k[2] * 0xC2B2AE3Du;
    h = (h ^ h >> 15) & (TOPT_HASH - 1);
    while (slot[h] > 0) {
        if (topt_same_key(gkey[slot[h] - 1], k))
            return slot[h] - 1;
        h = (h + 1) & (TOPT_HASH - 1);
    }
    gkey[*ngroup] = k;
    slot[h] = (int16_t)++*ngroup;
    return *ngroup - 1;
}

/* Pair every new face with an outer face of the cavity (each used once,
 * the first unused of equal ones) or with exactly one other new face; 0
 * if that fails.  Equal keys are grouped by hashing. */
static int topt_match(const int32_t (*ekey)[3], int ne, const int32_t (*nkey)[3], int nf,
                      int16_t *mext, int16_t *mnew)
{
    int16_t slot[TOPT_HASH], gnew[4 * TOPT_MAXNEW], enext[4 * TOPT_MAXOLD];
    int16_t ehead[TOPT_NKEY], etail[TOPT_NKEY], ncount[TOPT_NKEY], n0[TOPT_NKEY], n1[TOPT_NKEY];
    const int32_t *gkey[TOPT_NKEY];
    int i, g, ngroup = 0, nused = 0;
    memset(slot, 0, sizeof slot);
    for (i = 0; i < ne + nf; i++) {
        const int32_t *k = i < ne ? ekey[i] : nkey[i - ne];
        g = topt_group(slot, gkey, &ngroup, k);
        if (g == ngroup - 1 && gkey[g] == k) {
            ehead[g] = etail[g] = -1;
            ncount[g] = 0;
        }
        if (i < ne) {
            enext[i] = -1;
            if (etail[g] >= 0)
                enext[etail[g]] = (int16_t)i;
            else
                ehead[g] = (int16_t)i;
            etail[g] = (int16_t)i;
        } else {
            gnew[i - ne] = (int16_t)g;
            if (ncount[g] == 0)
                n0[g] = (int16_t)(i - ne);
            else if (ncount[g] == 1)
                n1[g] = (int16_t)(i - ne);
            ncount[g]++;
        }
    }
    for (i = 0; i < nf; i++) {
        g = gnew[i];
        mext[i] = mnew[i] = -1;
        if (ehead[g] >= 0) {
            mext[i] = ehead[g];
            ehead[g] = enext[ehead[g]];
            nused++;
        } else if (ncount[g] == 2) {
            mnew[i] = n0[g] == i ? n1[g] : n0[g];
        } else {
            return 0;
        }
    }
    return nused == ne;
}

/* 1 if slot t is one of old[n] (a scan of a few: no per-slot marks to
 * fetch for the cavity's outer neighbours). */
static int topt_among(const int32_t *old, int n, int32_t t)
{
    int i;
    for (i = 0; i < n; i++)
        if (old[i] == t)
            return 1;
    return 0;
}

int gr_topt_replace(gr_topt *m, const int32_t *old, int nold, const int32_t *nw, int nnew,
                    const double *qnew)
{
    int32_t ekey[4 * TOPT_MAXOLD][3], enb[4 * TOPT_MAXOLD], nkey[4 * TOPT_MAXNEW][3];
    int32_t ids[TOPT_MAXNEW];
    int16_t mext[4 * TOPT_MAXNEW], mnew[4 * TOPT_MAXNEW];
    int ne = 0, i, f;
    if (nold > TOPT_MAXOLD || nnew > TOPT_MAXNEW)
        return gr_error(m->ctx, GR_EINVAL, "tet improve: cavity too large");
    for (i = 0; i < nold; i++)
        for (f = 0; f < 4; f++) {
            int32_t o = m->nb[4 * (size_t)old[i] + f];
            if (o >= 0 && topt_among(old, nold, o >> 2))
                continue; /* a face inside the cavity */
            topt_face_key(m->tet + 4 * (size_t)old[i], f, ekey[ne]);
            enb[ne++] = o;
        }
    for (i = 0; i < 4 * nnew; i++)
        topt_face_key(nw + 4 * (i / 4), i % 4, nkey[i]);
    if (!topt_match((const int32_t(*)[3])ekey, ne, (const int32_t(*)[3])nkey, 4 * nnew, mext,
                    mnew))
        return 1; /* the new tets do not close the cavity: refused */
    if (nnew > nold && m->nfree < nnew - nold) {
        int64_t need = (int64_t)m->nslot + (nnew - nold - m->nfree);
        if (need > INT32_MAX)
            return gr_error(m->ctx, GR_ERANGE, "tet improve: more than 2^31 tetrahedra");
        GR_TRY(topt_grow(m, (int32_t)need));
    }
    for (i = 0; i < nnew; i++)
        ids[i] = i < nold ? old[i] : topt_new_slot(m);
    for (i = nnew; i < nold; i++) {
        m->tet[4 * (size_t)old[i]] = -1;
        m->bad[old[i] >> 6] &= ~((uint64_t)1 << (old[i] & 63));
        m->freel[m->nfree++] = old[i];
    }
    for (i = 0; i < nnew; i++) {
        int32_t *v = m->tet + 4 * (size_t)ids[i];
        memcpy(v, nw + 4 * i, 4 * sizeof(int32_t));
        gr_topt_set_q(m, ids[i], qnew ? qnew[i] : gr_topt_quality_ids(m, v));
        m->dirty[ids[i]] = m->fresh[ids[i]] = 1;
        for (f = 0; f < 4; f++)
            m->vt[v[f]] = ids[i];
    }
    for (i = 0; i < 4 * nnew; i++) {
        int32_t self = 4 * ids[i / 4] + i % 4, link;
        if (mext[i] >= 0) {
            link = enb[mext[i]];
            if (link >= 0) {
                m->nb[link] = self;
                m->dirty[link >> 2] = m->fresh[link >> 2] = 1;
            }
        } else {
            link = 4 * ids[mnew[i] / 4] + mnew[i] % 4;
        }
        m->nb[self] = link;
    }
    return GR_OK;
}

/* ---- setup ---- */

/* A face's other two nodes (k[1] < k[2]) as one key, and its code 4t+i. */
typedef struct topt_fkey {
    uint64_t key;
    int32_t code;
} topt_fkey;

/* Insertion sort of one bucket by key (buckets hold about a dozen faces). */
static void topt_sort_bucket(topt_fkey *e, int32_t n)
{
    int32_t i, j;
    for (i = 1; i < n; i++) {
        topt_fkey x = e[i];
        for (j = i; j > 0 && e[j - 1].key > x.key; j--)
            e[j] = e[j - 1];
        e[j] = x;
    }
}

#define TOPT_ADJ_CHUNKS 256 /* chunks of nodes for the bucket matching, at most */

typedef struct topt_adj_job {
    gr_topt *m;
    topt_fkey *e;
    const int32_t *start;
    int32_t grain;
    int32_t bad[TOPT_ADJ_CHUNKS]; /* per chunk: its first node with a face in 3 tets */
} topt_adj_job;

#define TOPT_MATCH_MAX 96 /* larger buckets are sorted instead */

/* Match the n faces of one bucket by a small open hash on their keys
 * (64 or 256 slots: at most 3/8 full): each face pairs with the one before
 * it of the same key; 0 when a key comes a third time (a face in three or
 * more tets).  The same pairs as sorting the bucket and pairing equal
 * neighbours. */
static int topt_match_bucket(const topt_fkey *b, int32_t n, int32_t *nb)
{
    int16_t slot[256]; /* face + 1; negative: paired */
    int bits = n <= 24 ? 6 : 8;
    uint32_t mask = (1u << bits) - 1;
    int32_t a;
    memset(slot, 0, sizeof slot[0] << bits);
    for (a = 0; a < n; a++) {
        uint32_t h = (uint32_t)((b[a].key * 0x9E3779B97F4A7C15ull) >> (64 - bits));
        for (;; h = (h + 1) & mask) {
            int32_t o = slot[h] < 0 ? -slot[h] - 1 : slot[h] - 1;
            if (slot[h] == 0) {
                slot[h] = (int16_t)(a + 1);
                break;
            }
            if (b[o].key != b[a].key)
                continue;
            if (slot[h] < 0)
                return 0;
            nb[b[o].code] = b[a].code;
            nb[b[a].code] = b[o].code;
            slot[h] = (int16_t)-slot[h];
            break;
        }
    }
    return 1;
}

/* Match the buckets of nodes [lo, hi): a bucket writes only the
 * neighbours of its own faces, so any thread count gives the same. */
static void topt_adj_part(void *user, int32_t lo, int32_t hi)
{
    topt_adj_job *j = (topt_adj_job *)user;
    int32_t v, *nb = j->m->nb;
    for (v = lo; v < hi; v++) {
        topt_fkey *b = j->e + j->start[v];
        int32_t n = j->start[v + 1] - j->start[v], a;
        if (n <= TOPT_MATCH_MAX) {
            if (!topt_match_bucket(b, n, nb) && j->bad[lo / j->grain] < 0)
                j->bad[lo / j->grain] = v;
            continue;
        }
        topt_sort_bucket(b, n);
        for (a = 0; a + 1 < n; a++) {
            if (b[a].key != b[a + 1].key)
                continue;
            if (a + 2 < n && b[a + 2].key == b[a].key) {
                if (j->bad[lo / j->grain] < 0)
                    j->bad[lo / j->grain] = v;
                break;
            }
            nb[b[a].code] = b[a + 1].code;
            nb[b[a + 1].code] = b[a].code;
            a++;
        }
    }
}

/* The nodes of tet v in increasing order, s, and where each is in v, pos
 * (equal nodes by position): a sorting network on node << 2 | position
 * (nodes are >= 0, checked), a total order, so the order of a rank sort;
 * min and max, no branches (the order is random). */
static void topt_sort4(const int32_t *v, int32_t *s, int *pos)
{
    uint64_t k0 = (uint64_t)(uint32_t)v[0] << 2, k1 = (uint64_t)(uint32_t)v[1] << 2 | 1,
             k2 = (uint64_t)(uint32_t)v[2] << 2 | 2, k3 = (uint64_t)(uint32_t)v[3] << 2 | 3, x;
#define TOPT_CE(p, q)          \
    x = p < q ? p : q;         \
    q = p < q ? q : p;         \
    p = x
    TOPT_CE(k0, k1);
    TOPT_CE(k2, k3);
    TOPT_CE(k0, k2);
    TOPT_CE(k1, k3);
    TOPT_CE(k1, k2);
#undef TOPT_CE
    s[0] = (int32_t)(k0 >> 2);
    s[1] = (int32_t)(k1 >> 2);
    s[2] = (int32_t)(k2 >> 2);
    s[3] = (int32_t)(k3 >> 2);
    pos[0] = (int)(k0 & 3);
    pos[1] = (int)(k1 & 3);
    pos[2] = (int)(k2 & 3);
    pos[3] = (int)(k3 & 3);
}

/* Face neighbours: faces bucketed by their smallest node, each bucket's
 * faces matched on the other two (topt_match_bucket; sorted, so that a
 * face and its neighbour are adjacent, when large).  A face in three or
 * more tets is GR_EMESH. */
static int topt_build_adjacency(gr_topt *m)
{
    int32_t *start;
    topt_fkey *e;
    int32_t t, v, nt = m->nslot;
    int rc = GR_OK;
    start = (int32_t *)gr_calloc(m->ctx, (size_t)m->nnode + 1, sizeof(int32_t));
    e = (topt_fkey *)gr_alloc(m->ctx, 4 * (size_t)nt + 1, sizeof *e);
    if (!start || !e) {
        rc = GR_ENOMEM;
        goto out;
    }
    for (t = 0; t < nt; t++) {
        int32_t s[4];
        int pos[4];
        topt_sort4(m->tet + 4 * (size_t)t, s, pos);
        start[s[0] + 1] += 3; /* the faces with the smallest node */
        start[s[1] + 1]++;    /* the face without it */
    }
    for (v = 0; v < m->nnode; v++)
        start[v + 1] += start[v];
    memset(m->nb, 0xff, 4 * (size_t)nt * sizeof(int32_t)); /* -1: no neighbour yet */
    for (t = 0; t < nt; t++) {
        int32_t s[4];
        int pos[4], r;
        topt_sort4(m->tet + 4 * (size_t)t, s, pos);
        for (r = 0; r < 4; r++) { /* the face without s[r], its key sorted */
            int32_t at = start[r == 0 ? s[1] : s[0]]++;
            uint32_t k1 = (uint32_t)(r <= 1 ? s[2] : s[1]), k2 = (uint32_t)(r <= 2 ? s[3] : s[2]);
            e[at].key = (uint64_t)k1 << 32 | k2;
            e[at].code = 4 * t + pos[r];
        }
    }
    for (v = m->nnode; v > 0; v--)
        start[v] = start[v - 1];
    start[0] = 0;
    {
        topt_adj_job j;
        int32_t k, bad = -1;
        j.m = m;
        j.e = e;
        j.start = start;
        j.grain = m->nnode / TOPT_ADJ_CHUNKS + 1;
        if (j.grain < TOPT_GRAIN / 16)
            j.grain = TOPT_GRAIN / 16;
        for (k = 0; k < TOPT_ADJ_CHUNKS; k++)
            j.bad[k] = -1;
        gr_par_for(TOPT_THREADS, m->nnode, j.grain, topt_adj_part, &j);
        for (k = 0; k < TOPT_ADJ_CHUNKS && bad < 0; k++)
            bad = j.bad[k];
        if (bad >= 0) {
            topt_fkey *b = e + start[bad];
            int32_t n = start[bad + 1] - start[bad], a;
            topt_sort_bucket(b, n);
            for (a = 0; a + 2 < n && !(b[a].key == b[a + 2].key); a++)
                ;
            rc = gr_error(m->ctx, GR_EMESH, "tet improve: face %d %d %d in three or more tets",
                          (int)bad, (int)(b[a].key >> 32), (int)(b[a].key & 0xffffffffu));
        }
    }
out:
    gr_free(m->ctx, start);
    gr_free(m->ctx, e);
    return rc;
}

/* The qualities of slots [lo, hi) (each slot its own: any thread count
 * gives the same). */
static void topt_quality_part(void *user, int32_t lo, int32_t hi)
{
    gr_topt *m = (gr_topt *)user;
    int32_t t;
    for (t = lo; t < hi; t++)
        m->q[t] = gr_topt_quality_ids(m, m->tet + 4 * (size_t)t);
}

static int topt_setup(gr_topt *m, int32_t nfixed)
{
    int32_t t, v;
    int f;
    m->vt = (int32_t *)gr_alloc(m->ctx, (size_t)m->nnode + 1, sizeof(int32_t));
    m->movable = (uint8_t *)gr_alloc(m->ctx, (size_t)m->nnode + 1, 1);
    m->node_seen = (uint32_t *)gr_calloc(m->ctx, (size_t)m->nnode + 1, sizeof(uint32_t));
    m->nb = (int32_t *)gr_alloc(m->ctx, (size_t)m->cap, 4 * sizeof(int32_t));
    m->q = (double *)gr_alloc(m->ctx, (size_t)m->cap, sizeof(double));
    m->freel = (int32_t *)gr_alloc(m->ctx, (size_t)m->cap, sizeof(int32_t));
    m->mark = (uint32_t *)gr_calloc(m->ctx, (size_t)m->cap, sizeof(uint32_t));
    m->dirty = (uint8_t *)gr_alloc(m->ctx, (size_t)m->cap, 1);
    m->fresh = (uint8_t *)gr_alloc(m->ctx, (size_t)m->cap, 1);
    m->bad = (uint64_t *)gr_alloc(m->ctx, (size_t)m->cap / 64 + 1, sizeof(uint64_t));
    if (!m->vt || !m->movable || !m->node_seen || !m->nb || !m->q || !m->freel || !m->mark ||
        !m->dirty || !m->fresh || !m->bad)
        return GR_ENOMEM;
    memset(m->dirty, 1, (size_t)m->cap);
    memset(m->fresh, 1, (size_t)m->cap);
    GR_TRY(topt_build_adjacency(m));
    for (v = 0; v < m->nnode; v++) {
        m->vt[v] = -1;
        m->movable[v] = v >= nfixed;
    }
    gr_par_for(TOPT_THREADS, m->nslot, TOPT_GRAIN, topt_quality_part, m);
    topt_mark_bad(m);
    for (t = 0; t < m->nslot; t++) {
        const int32_t *tv = m->tet + 4 * (size_t)t;
        for (f = 0; f < 4; f++) {
            m->vt[tv[f]] = t;
            if (m->nb[4 * (size_t)t + f] < 0) {
                m->movable[tv[topt_face[f][0]]] = 0;
                m->movable[tv[topt_face[f][1]]] = 0;
                m->movable[tv[topt_face[f][2]]] = 0;
            }
        }
    }
    return GR_OK;
}

static int topt_check_input(gr_ctx *ctx, const double *xyz, int32_t nnode, const int32_t *tet,
                            int32_t ntet)
{
    size_t i;
    if (!xyz && nnode > 0)
        return gr_error(ctx, GR_EINVAL, "tet improve: no coordinates");
    if (nnode < 0 || ntet < 0)
        return gr_error(ctx, GR_EINVAL, "tet improve: negative count");
    for (i = 0; i < 4 * (size_t)ntet; i++)
        if (tet[i] < 0 || tet[i] >= nnode)
            return gr_error(ctx, GR_ERANGE, "tet improve: tet %d node %d out of range",
                            (int)(i / 4), (int)tet[i]);
    for (i = 0; i < 3 * (size_t)nnode; i++)
        if (!isfinite(xyz[i]))
            return gr_error(ctx, GR_EGEOM, "tet improve: node %d not finite", (int)(i / 3));
    return GR_OK;
}

/* ---- sweeps ---- */

static int topt_flip_pass(gr_topt *m, int64_t *nchange)
{
    int32_t t, n = m->nslot;
    for (t = topt_next_bad(m, 0, n); t < n; t = topt_next_bad(m, t + 1, n)) {
        int done = 0;
        if (!m->dirty[t])
            continue;
        GR_TRY(gr_topt_flip_tet(m, t, &done));
        if (!done)
            m->dirty[t] = 0;
        *nchange += done;
    }
    return GR_OK;
}

/* Smooth the movable nodes of the tets below q_smooth, each once (with
 * dirty: of those changed since their last failed flip try only). */
static int topt_smooth_pass(gr_topt *m, int64_t *nchange, int dirty)
{
    int32_t t, n = m->nslot;
    uint32_t pass = ++m->node_pass;
    for (t = topt_next_bad(m, 0, n); t < n; t = topt_next_bad(m, t + 1, n)) {
        int i;
        if (dirty && !m->dirty[t])
            continue;
        for (i = 0; i < 4; i++) {
            int32_t v = m->tet[4 * (size_t)t + i];
            int done = 0;
            if (!m->movable[v] || m->node_seen[v] == pass)
                continue;
            m->node_seen[v] = pass;
            GR_TRY(gr_topt_smooth_node(m, v, &done));
            *nchange += done;
            if (m->tet[4 * (size_t)t] < 0 || m->q[t] >= m->q_smooth)
                break;
        }
    }
    return GR_OK;
}

/* Live tets to the front, in slot order (deterministic). */
static int32_t topt_compact(gr_topt *m)
{
    int32_t t, n = 0;
    for (t = 0; t < m->nslot; t++)
        if (m->tet[4 * (size_t)t] >= 0) {
            if (n != t)
                memcpy(m->tet + 4 * (size_t)n, m->tet + 4 * (size_t)t, 4 * sizeof(int32_t));
            n++;
        }
    return n;
}

/* The extreme cosines of slot t and whether all its angles are in
 * [10, 160] (-1, 1 and no when flat or inverted in floating point). */
static int topt_rep_tet(const gr_topt *m, int32_t t, double *lo, double *hi)
{
    const double c10 = cos(10.0 * TOPT_DEG), c160 = cos(160.0 * TOPT_DEG);
    const int32_t *v = m->tet + 4 * (size_t)t;
    const double *x = m->xyz;
    double cmin = -1.0, cmax = 1.0;
    topt_cos_range(x + 3 * (size_t)v[0], x + 3 * (size_t)v[1], x + 3 * (size_t)v[2],
                   x + 3 * (size_t)v[3], &cmin, &cmax);
    *lo = cmin < *lo ? cmin : *lo;
    *hi = cmax > *hi ? cmax : *hi;
    return cmax <= c10 && cmin >= c160;
}

/* k(c) of gr_topt_quality: non-increasing in c, exactly. */
static double topt_half_cos(double cmin)
{
    return sqrt(0.5 * (1.0 - cmin > 0 ? 1.0 - cmin : 0.0));
}

/* Dihedral figures of the live slots from their cached qualities: -q is
 * the larger of the largest cosine and k(smallest cosine), so a tet whose
 * -q is below the extremes found so far (and below the 10-degree mark)
 * cannot change them (or be out of [10, 160]); only the others are
 * measured again, with the cosines the whole-mesh pass used to take, so
 * the figures are the same bits.  acos only for the two extremes. */
static void topt_report(const gr_topt *m, int32_t ntet, gr_tet_report *rep)
{
    const double c10 = cos(10.0 * TOPT_DEG), k160 = topt_half_cos(cos(160.0 * TOPT_DEG));
    double lo = 1.0, hi = -1.0, klo, gmark = c10 < k160 ? c10 : k160, qmin = 2.0;
    int32_t t, worst = -1, good = 0;
    for (t = 0; t < m->nslot; t++)
        if (m->tet[4 * (size_t)t] >= 0 && m->q[t] < qmin) {
            qmin = m->q[t];
            worst = t;
        }
    if (worst >= 0)
        topt_rep_tet(m, worst, &lo, &hi);
    klo = topt_half_cos(lo);
    for (t = 0; t < m->nslot; t++) {
        double s = -m->q[t];
        if (m->tet[4 * (size_t)t] < 0)
            continue;
        if (s >= hi || s >= klo || s >= gmark) {
            good += topt_rep_tet(m, t, &lo, &hi);
            klo = topt_half_cos(lo);
        } else {
            good++;
        }
    }
    rep->min_dihedral = ntet ? acos(hi > 1.0 ? 1.0 : hi) / TOPT_DEG : 0.0;
    rep->max_dihedral = ntet ? acos(lo < -1.0 ? -1.0 : lo) / TOPT_DEG : 0.0;
    rep->frac_10_160 = ntet ? (double)good / ntet : 1.0;
}

static void topt_free(gr_topt *m)
{
    gr_free(m->ctx, m->nb);
    gr_free(m->ctx, m->q);
    gr_free(m->ctx, m->mark);
    gr_free(m->ctx, m->dirty);
    gr_free(m->ctx, m->fresh);
    gr_free(m->ctx, m->bad);
    gr_free(m->ctx, m->freel);
    gr_free(m->ctx, m->vt);
    gr_free(m->ctx, m->movable);
    gr_free(m->ctx, m->node_seen);
    gr_free(m->ctx, m->star);
    gr_free(m->ctx, m->star_loc);
    gr_free(m->ctx, m->star_qt);
    gr_free(m->ctx, m->star_qb);
}

typedef struct topt_cand {
    double q;
    int32_t t;
} topt_cand;

/* By quality, then slot: a total order (the same sequence everywhere). */
static int topt_cand_cmp(const void *x, const void *y)
{
    const topt_cand *a = (const topt_cand *)x, *b = (const topt_cand *)y;
    if (a->q != b->q)
        return a->q < b->q ? -1 : 1;
    return (a->t > b->t) - (a->t < b->t);
}

/* Edge splits for the live tets below TOPT_Q_SPLIT, the worst first (a
 * split of a neighbour's edge first would lengthen the worst's rings);
 * after the first pass only those changed since their last try (fresh). */
static int topt_split_pass(gr_topt *m, int first)
{
    const double bar = -cos(TOPT_Q_SPLIT * TOPT_DEG);
    int32_t t, n = m->nslot, nc = 0, i;
    topt_cand *cand;
    for (t = topt_next_bad(m, 0, n); t < n; t = topt_next_bad(m, t + 1, n))
        nc += m->q[t] < bar && (first || m->fresh[t]);
    if (nc == 0)
        return GR_OK;
    cand = (topt_cand *)gr_alloc(m->ctx, (size_t)nc, sizeof *cand);
    if (!cand)
        return GR_ENOMEM;
    nc = 0;
    for (t = topt_next_bad(m, 0, n); t < n; t = topt_next_bad(m, t + 1, n))
        if (m->q[t] < bar && (first || m->fresh[t])) {
            cand[nc].q = m->q[t];
            cand[nc++].t = t;
        }
    qsort(cand, (size_t)nc, sizeof *cand, topt_cand_cmp);
    for (i = 0; i < nc; i++) {
        int done = 0, rc;
        /* a slot freed or refilled by an earlier split is skipped */
        if (m->tet[4 * (size_t)cand[i].t] < 0 || !(m->q[cand[i].t] < bar))
            continue;
        rc = gr_topt_split_tet(m, cand[i].t, &done);
        if (rc == GR_OK && !done)
            m->fresh[cand[i].t] = 0; /* tried again once something changed */
        if (rc != GR_OK) {
            gr_free(m->ctx, cand);
            return rc;
        }
    }
    gr_free(m->ctx, cand);
    return GR_OK;
}

/* All sweeps but the last work below 20 degrees and stop early when one
 * changes nothing; with three sweeps or more the last one works below
 * 25 degrees, on every tet again (raising the bar from the start does
 * worse: more tets compete for the same nodes). */
static int topt_run(gr_topt *m, int32_t sweeps)
{
    int32_t s, nfirst = sweeps >= 3 ? sweeps - 1 : sweeps;
    for (s = 0; s < sweeps; s++) {
        int64_t nchange = 0;
        if (s == nfirst) {
            m->q_topo = m->q_smooth = -cos(TOPT_Q_LAST * TOPT_DEG);
            memset(m->dirty, 1, (size_t)m->cap);
            topt_mark_bad(m);
        }
        GR_TRY(topt_flip_pass(m, &nchange));
        GR_TRY(topt_smooth_pass(m, &nchange, 0));
        GR_TRY(topt_flip_pass(m, &nchange));
        if (nchange == 0 && s < nfirst)
            s = nfirst - 1;
    }
    /* slivers the moves left (bound to boundary faces, fixed nodes):
     * split their edges, then one more sweep where that changed the mesh */
    for (s = 0; m->xyzp && s < TOPT_SPLIT_ROUNDS; s++) {
        int64_t nsplit = m->nsplit, nchange = 0;
        GR_TRY(topt_split_pass(m, s == 0));
        if (m->nsplit == nsplit)
            break;
        GR_TRY(topt_smooth_pass(m, &nchange, 1));
        GR_TRY(topt_flip_pass(m, &nchange));
    }
    return GR_OK;
}

/* sweeps: 0 means 3, negative none (the report is still filled); 1 or 2
 * is the fast mode (no 25-degree sweep).  On an error part-way
 * (GR_ENOMEM) the mesh handed back holds the changes made so far and is
 * valid.  rep->nsmoothed counts node moves. */
static int topt_improve(gr_ctx *ctx, double *xyz, double **xyzp, int32_t *nnodep,
                        int32_t nfixed, int32_t **tet, int32_t *ntet, int32_t sweeps,
                        gr_tet_report *rep)
{
    gr_topt m;
    double t0 = gr_time_now();
    int32_t nnode = *nnodep;
    int rc;
    if (!tet || !ntet || (*ntet > 0 && !*tet))
        return gr_error(ctx, GR_EINVAL, "tet improve: no tetrahedra");
    GR_TRY(topt_check_input(ctx, xyz, nnode, *tet, *ntet));
    memset(&m, 0, sizeof m);
    m.ctx = ctx;
    m.xyz = xyz;
    m.xyzp = xyzp;
    m.nnode = nnode;
    m.node_cap = nnode;
    m.tet = *tet; /* taken over, handed back below */
    m.nslot = *ntet;
    m.cap = *ntet > 0 ? *ntet : 1;
    m.q_topo = -cos(TOPT_Q_FIRST * TOPT_DEG);
    m.q_smooth = -cos(TOPT_Q_FIRST * TOPT_DEG);
    if (sweeps == 0)
        sweeps = 3;
    if (*ntet == 0)
        sweeps = -1;
    rc = topt_setup(&m, nfixed);
    if (rc == GR_OK && sweeps > 0)
        rc = topt_run(&m, sweeps);
    if (rep && rc == GR_OK)
        topt_report(&m, m.nslot - m.nfree, rep);
    if (*ntet > 0) {
        /* also after an error part-way: every change so far left a valid
         * mesh, and the moved nodes belong to it, not to the input */
        int32_t n = topt_compact(&m);
        *tet = m.tet;
        *ntet = n;
        m.tet = NULL;
        gr_realloc(ctx, (void **)tet, (size_t)(n > 0 ? n : 1), 4 * sizeof(int32_t));
    }
    if (xyzp) { /* the split nodes, kept also after an error part-way */
        *nnodep = m.nnode;
        if (m.nsplit > 0)
            gr_log(ctx, GR_LOG_DEBUG, "tet improve: %d edges split at new nodes (%d nodes)",
                   (int)m.nsplit, (int)m.nnode);
    }
    topt_free(&m);
    if (rep && rc == GR_OK) {
        rep->nflips = (int32_t)m.nflips;
        rep->nsmoothed = (int32_t)m.nsmoothed;
        rep->ntet = *ntet;
        rep->seconds_improve = gr_time_now() - t0;
    }
    return rc;
}

int gr_tet_improve(gr_ctx *ctx, double *xyz, int32_t nnode, int32_t nfixed, int32_t **tet,
                   int32_t *ntet, int32_t sweeps, gr_tet_report *rep)
{
    return topt_improve(ctx, xyz, NULL, &nnode, nfixed, tet, ntet, sweeps, rep);
}

int gr_topt_improve(gr_ctx *ctx, double **xyz, int32_t *nnode, int32_t nfixed, int32_t **tet,
                    int32_t *ntet, int32_t sweeps, gr_tet_report *rep)
{
    if (!xyz || !nnode)
        return gr_error(ctx, GR_EINVAL, "tet improve: no nodes");
    return topt_improve(ctx, *xyz, xyz, nnode, nfixed, tet, ntet, sweeps, rep);
}
