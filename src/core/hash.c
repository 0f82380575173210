/* hash.c - hash tables keyed by sorted node tuples, linear probing,
 * grown at half load. */
#include "core/hash.h"

#include <string.h>
#include "core/ctx.h"

void gr_hash_sort_key(int nkey, const int32_t *in, int32_t *out)
{
    int i, j;
    for (i = 0; i < nkey; i++)
        out[i] = in[i];
    for (i = 1; i < nkey; i++) {
        int32_t x = out[i];
        for (j = i - 1; j >= 0 && out[j] > x; j--)
            out[j + 1] = out[j];
        out[j + 1] = x;
    }
}

static size_t hash_key(int nkey, const int32_t *k)
{
    uint64_t h = 0x9e3779b97f4a7c15u;
    int i;
    for (i = 0; i < nkey; i++) {
        h ^= (uint64_t)(uint32_t)k[i];
        h *= 0xff51afd7ed558ccdu;
        h ^= h >> 32;
    }
    return (size_t)h;
}

static int alloc_slots(gr_ctx *ctx, gr_hash *h, size_t cap)
{
    size_t i;
    h->keys = (int32_t *)gr_alloc(ctx, cap * (size_t)h->nkey, sizeof(int32_t));
    h->vals = (int32_t *)gr_alloc(ctx, cap, sizeof(int32_t));
    if (!h->keys || !h->vals) {
        gr_free(ctx, h->keys);
        gr_free(ctx, h->vals);
        h->keys = h->vals = NULL;
        return GR_ENOMEM;
    }
    for (i = 0; i < cap; i++)
        h->keys[i * (size_t)h->nkey] = -1;
    h->cap = cap;
    return GR_OK;
}

int gr_hash_init(gr_ctx *ctx, gr_hash *h, int nkey, size_t expected)
{
    size_t cap = 16;
    if (nkey < 1 || nkey > GR_HASH_MAXKEY)
        return gr_error(ctx, GR_EINVAL, "hash key of %d nodes", nkey);
    h->nkey = nkey;
    h->n = 0;
    h->keys = h->vals = NULL;
    while (cap < 2 * expected && cap < ((size_t)1 << 40))
        cap *= 2;
    return alloc_slots(ctx, h, cap);
}

void gr_hash_free(gr_ctx *ctx, gr_hash *h)
{
    gr_free(ctx, h->keys);
    gr_free(ctx, h->vals);
    h->keys = h->vals = NULL;
    h->cap = h->n = 0;
}

static size_t find_slot(const gr_hash *h, const int32_t *sk)
{
    size_t mask = h->cap - 1, s = hash_key(h->nkey, sk) & mask;
    size_t nk = (size_t)h->nkey;
    for (;;) {
        const int32_t *k = h->keys + s * nk;
        if (k[0] == -1 || memcmp(k, sk, nk * sizeof *k) == 0)
            return s;
        s = (s + 1) & mask;
    }
}

int32_t gr_hash_get(const gr_hash *h, const int32_t *key)
{
    int32_t sk[GR_HASH_MAXKEY];
    size_t s;
    gr_hash_sort_key(h->nkey, key, sk);
    s = find_slot(h, sk);
    return h->keys[s * (size_t)h->nkey] == -1 ? -1 : h->vals[s];
}

static int grow(gr_ctx *ctx, gr_hash *h)
{
    gr_hash old = *h;
    size_t i, nk = (size_t)h->nkey;
    int rc = alloc_slots(ctx, h, old.cap * 2);
    if (rc != GR_OK) {
        *h = old; /* still usable, nothing leaked */
        return rc;
    }
    for (i = 0; i < old.cap; i++) {
        const int32_t *k = old.keys + i * nk;
        if (k[0] != -1) {
            size_t s = find_slot(h, k);
            memcpy(h->keys + s * nk, k, nk * sizeof *k);
            h->vals[s] = old.vals[i];
        }
    }
    gr_free(ctx, old.keys);
    gr_free(ctx, old.vals);
    return GR_OK;
}

int gr_hash_put(gr_ctx *ctx, gr_hash *h, const int32_t *key, int32_t val,
                int32_t *old)
{
    int32_t sk[GR_HASH_MAXKEY];
    size_t s, nk = (size_t)h->nkey;
    gr_hash_sort_key(h->nkey, key, sk);
    s = find_slot(h, sk);
    if (h->keys[s * nk] != -1) {
        if (old)
            *old = h->vals[s];
        return GR_OK;
    }
    if (old)
        *old = -1;
    if (2 * (h->n + 1) > h->cap) {
        GR_TRY(grow(ctx, h));
        s = find_slot(h, sk);
    }
    memcpy(h->keys + s * nk, sk, nk * sizeof *sk);
    h->vals[s] = val;
    h->n++;
    return GR_OK;
}

int gr_hash_set(gr_hash *h, const int32_t *key, int32_t val)
{
    int32_t sk[GR_HASH_MAXKEY];
    size_t s;
    gr_hash_sort_key(h->nkey, key, sk);
    s = find_slot(h, sk);
    if (h->keys[s * (size_t)h->nkey] == -1)
        return GR_ERANGE;
    h->vals[s] = val;
    return GR_OK;
}
