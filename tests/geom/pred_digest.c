/* pred_digest.c - print digests of the signs and of the returned values of
 * the four predicates over a fixed, deterministic input set (random and
 * near-degenerate).  predicates_consistency.sh builds it with several
 * compilers and optimisation levels and compares the lines: exact
 * predicates must not depend on the compiler.
 *
 *   usage: pred_digest [ncases]      (default 200000 per predicate) */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "graft.h"

static uint64_t dg_state = 12345;

static uint64_t dg_next(void)
{
    uint64_t z = (dg_state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

static int64_t dg_int(int64_t lo, int64_t hi)
{
    return lo + (int64_t)(dg_next() % (uint64_t)(hi - lo + 1));
}

/* FNV-1a over bytes */
static void dg_hash(uint64_t *h, const void *p, size_t n)
{
    const unsigned char *c = (const unsigned char *)p;
    size_t i;
    for (i = 0; i < n; i++) {
        *h ^= c[i];
        *h *= 0x100000001B3u;
    }
}

/* Points near a line (2-D) or a plane (3-D) through small-integer points,
 * scaled by 2^s, nudged by a few ulps; or plain random. */
static void dg_case(int dim, int npt, int kind, double *v)
{
    int i, k;
    if (kind == 0) {
        for (i = 0; i < dim * npt; i++)
            v[i] = ldexp((double)(int64_t)(dg_next() >> 11), -52) - 1.0;
        return;
    }
    {
        int64_t dir[2][3], off[3];
        int s = (int)dg_int(-40, 40);
        for (k = 0; k < 3; k++) {
            off[k] = dg_int(-3, 3);
            dir[0][k] = dg_int(-(1 << 20), 1 << 20);
            dir[1][k] = dg_int(-(1 << 20), 1 << 20);
        }
        for (i = 0; i < npt; i++) {
            int64_t u = dg_int(-8, 8), w = dg_int(-8, 8);
            for (k = 0; k < dim; k++) {
                double x = ldexp((double)(off[k] + u * dir[0][k] + w * dir[1][k]), s);
                int n = (int)dg_int(-2, 2);
                if (x != 0.0)
                    for (; n != 0; n += n > 0 ? -1 : 1)
                        x = nextafter(x, n > 0 ? HUGE_VAL : -HUGE_VAL);
                v[i * dim + k] = x;
            }
        }
    }
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 200000, it;
    int p;
    static const char *const name[4] = {"orient2d", "orient3d", "incircle", "insphere"};
    static const int dim[4] = {2, 3, 2, 3}, npt[4] = {3, 4, 4, 5};
    for (p = 0; p < 4; p++) {
        uint64_t hs = 0xCBF29CE484222325u, hv = 0xCBF29CE484222325u;
        long pos = 0, neg = 0, zero = 0;
        double v[15];
        for (it = 0; it < n; it++) {
            double r;
            signed char s;
            /* the last third are lines/planes, useful for orient only;
             * for incircle/insphere they are still near-degenerate-ish */
            dg_case(dim[p], npt[p], (int)(it % 3), v);
            if (p == 0)
                r = gr_orient2d(v, v + 2, v + 4);
            else if (p == 1)
                r = gr_orient3d(v, v + 3, v + 6, v + 9);
            else if (p == 2)
                r = gr_incircle(v, v + 2, v + 4, v + 6);
            else
                r = gr_insphere(v, v + 3, v + 6, v + 9, v + 12);
            s = (signed char)(r > 0 ? 1 : (r < 0 ? -1 : 0));
            pos += s > 0;
            neg += s < 0;
            zero += s == 0;
            dg_hash(&hs, &s, 1);
            if (r == 0.0)
                r = 0.0; /* -0.0 and 0.0 are the same answer */
            dg_hash(&hv, &r, sizeof r);
        }
        printf("%s signs %016llx values %016llx (+%ld -%ld 0:%ld)\n", name[p],
               (unsigned long long)hs, (unsigned long long)hv, pos, neg, zero);
    }
    return 0;
}
