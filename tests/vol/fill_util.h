/* fill_util.h - shared by the fill tests and fuzz/fuzz_vol.c: does every
 * boundary triangle of a surface bound exactly one tetrahedron of a fill,
 * and a linear size field about a centre. */
#ifndef GR_TEST_FILL_UTIL_H
#define GR_TEST_FILL_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"

static int tf_cmp3(const void *x, const void *y)
{
    const int32_t *a = (const int32_t *)x, *b = (const int32_t *)y;
    int k;
    for (k = 0; k < 3; k++)
        if (a[k] != b[k])
            return (a[k] > b[k]) - (a[k] < b[k]);
    return 0;
}

static void tf_sort3(int32_t *f)
{
    int32_t x;
    if (f[0] > f[1])
        x = f[0], f[0] = f[1], f[1] = x;
    if (f[1] > f[2])
        x = f[1], f[1] = f[2], f[2] = x;
    if (f[0] > f[1])
        x = f[0], f[0] = f[1], f[1] = x;
}

/* How many of s's triangles are a face of no tetrahedron of m, or of two
 * or more (node numbers shared); -1 when out of memory. */
static long tf_boundary_misses(const gr_mesh *s, const gr_mesh *m)
{
    static const int fv[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    size_t nf = 4 * (size_t)m->ntet, i;
    int32_t *f = (int32_t *)malloc(3 * (nf ? nf : 1) * sizeof(int32_t)), t;
    long bad = 0;
    int k;
    if (!f)
        return -1;
    for (i = 0; i < nf; i++) {
        for (k = 0; k < 3; k++)
            f[3 * i + k] = m->tet[4 * (i / 4) + fv[i % 4][k]];
        tf_sort3(f + 3 * i);
    }
    qsort(f, nf, 3 * sizeof(int32_t), tf_cmp3);
    for (t = 0; t < s->ntri; t++) {
        int32_t key[3], *hit;
        memcpy(key, s->tri + 3 * t, sizeof key);
        tf_sort3(key);
        hit = nf ? (int32_t *)bsearch(key, f, nf, 3 * sizeof(int32_t), tf_cmp3) : NULL;
        if (!hit || (hit > f && tf_cmp3(hit - 3, key) == 0) ||
            (hit + 3 < f + 3 * nf && tf_cmp3(hit + 3, key) == 0))
            bad++;
    }
    free(f);
    return bad;
}

/* Size h (1 + slope |p - c|): a gr_size_fn with a tf_lin as user. */
typedef struct tf_lin {
    double c[3], h, slope;
} tf_lin;

static double tf_lin_fn(void *user, const double p[3])
{
    const tf_lin *s = (const tf_lin *)user;
    double dx = p[0] - s->c[0], dy = p[1] - s->c[1], dz = p[2] - s->c[2];
    return s->h * (1 + s->slope * sqrt(dx * dx + dy * dy + dz * dz));
}

#endif
