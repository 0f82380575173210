/* fuzz_tritri.c - libFuzzer target for the exact triangle kernels.
 *
 * The input decodes into two triangles and a segment on a small integer
 * grid (so coplanar, touching and degenerate cases are common), optionally
 * moved by an integer offset and scaled by a power of two (which keeps every
 * decision the same).  gr_tri_tri_overlap, gr_tri_tri_intersect and
 * gr_seg_tri must agree with the brute-force integer oracle of
 * tests/geom/tri_oracle.h, with themselves after swapping the triangles,
 * and every constructed point must lie on both triangles; any disagreement
 * traps.
 *
 * Layout: byte 0 grid side selector, byte 1 scale exponent, byte 2 offset,
 * then 24 coordinates (t1, t2, p, q), each byte modulo the side; missing
 * bytes read as 0. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"
#include "../tests/geom/tri_oracle.h"

#if defined(__GNUC__) || defined(__clang__)
#define FZT_FAIL() __builtin_trap()
#else
#define FZT_FAIL() abort()
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int fzt_byte(const uint8_t *data, size_t size, size_t i)
{
    return i < size ? data[i] : 0;
}

static double fzt_dist(const double *p, const double *t)
{
    double o[3];
    return gr_closest_point_tri(p, t, o);
}

static int fzt_coplanar(const oracle_ll *A, const oracle_ll *B)
{
    int k;
    for (k = 0; k < 3; k++)
        if (oracle_orient3d(A, A + 3, A + 6, B + 3 * k) != 0 ||
            oracle_orient3d(B, B + 3, B + 6, A + 3 * k) != 0)
            return 0;
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const int sides[8] = {2, 3, 4, 5, 3, 8, 16, 4};
    oracle_ll I[24];
    double x[24], sc, off, tol;
    int side = sides[fzt_byte(data, size, 0) & 7], k, want, ov, feature, seg_end, kind;
    gr_tri_isect r, rs;
    gr_seg_hit h;
    const oracle_ll *A = I, *B = I + 9, *P = I + 18, *Q = I + 21;
    const double *t1 = x, *t2 = x + 9, *p = x + 18, *q = x + 21;

    sc = (fzt_byte(data, size, 0) & 8) ? ldexp(1.0, fzt_byte(data, size, 1) % 81 - 40) : 1;
    off = (fzt_byte(data, size, 0) & 16) ? (double)(fzt_byte(data, size, 2) - 128) * 8191 : 0;
    for (k = 0; k < 24; k++) {
        I[k] = fzt_byte(data, size, 3 + (size_t)k) % side;
        x[k] = ((double)I[k] + off) * sc;
    }
    tol = 1e-12 * (fabs(off) + side) * sc;

    /* overlap and intersect against the oracle */
    want = oracle_overlap(A, B);
    ov = gr_tri_tri_overlap(t1, t2);
    if (ov != want)
        FZT_FAIL();
    gr_tri_tri_intersect(t1, t2, &r);
    if ((r.kind != GR_ISECT_NONE) != want)
        FZT_FAIL();
    if (r.kind == GR_ISECT_POLYGON && !fzt_coplanar(A, B))
        FZT_FAIL();
    if (r.npt != (r.kind == GR_ISECT_POLYGON ? r.npt : r.kind) || r.npt > 6)
        FZT_FAIL();
    for (k = 0; k < r.npt; k++) {
        const gr_isect_point *pt = &r.pt[k];
        const double *t = pt->tri ? t2 : t1;
        if (fzt_dist(pt->xyz, t1) > tol || fzt_dist(pt->xyz, t2) > tol)
            FZT_FAIL();
        if (pt->tri < 0 || pt->tri > 1 || pt->feature < 0 || pt->feature > 5)
            FZT_FAIL();
        if (pt->feature >= 3 && memcmp(pt->xyz, t + 3 * (pt->feature - 3), 3 * sizeof(double)))
            FZT_FAIL();
    }
    /* swapped: same kind and count */
    gr_tri_tri_intersect(t2, t1, &rs);
    if (rs.kind != r.kind || rs.npt != r.npt || gr_tri_tri_overlap(t2, t1) != want)
        FZT_FAIL();

    /* segment p-q against t1 */
    kind = oracle_seg_tri(P, Q, A, &feature, &seg_end);
    gr_seg_tri(p, q, t1, &h);
    if (kind == -2) {
        if (h.kind == GR_SEG_MISS)
            FZT_FAIL();
    } else if (h.kind != kind || h.seg_end != seg_end ||
               ((kind == GR_SEG_EDGE || kind == GR_SEG_VERTEX) && h.feature != feature)) {
        FZT_FAIL();
    }
    if (h.kind != GR_SEG_MISS && fzt_dist(h.xyz, t1) > tol)
        FZT_FAIL();
    return 0;
}
