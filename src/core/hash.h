/* hash.h - open-addressing hash tables keyed by sorted node tuples
 * (edges: 2 nodes, faces: 3 or 4 nodes), each key mapping to one int32
 * value.  Node ids must be >= 0. */
#ifndef GR_CORE_HASH_H
#define GR_CORE_HASH_H

#include <stddef.h>
#include <stdint.h>
#include "graft.h"

#define GR_HASH_MAXKEY 4

typedef struct gr_hash {
    int nkey;        /* nodes per key, 1..4 */
    size_t cap;      /* slots, a power of two */
    size_t n;        /* keys stored */
    int32_t *keys;   /* nkey*cap, keys[nkey*s] == -1 marks an empty slot */
    int32_t *vals;   /* cap */
} gr_hash;

/* expected: number of keys foreseen (the table grows anyway). */
int gr_hash_init(gr_ctx *ctx, gr_hash *h, int nkey, size_t expected);
void gr_hash_free(gr_ctx *ctx, gr_hash *h);
/* Sort nkey ids ascending into out. */
void gr_hash_sort_key(int nkey, const int32_t *in, int32_t *out);
/* Value stored for key (nodes in any order), or -1. */
int32_t gr_hash_get(const gr_hash *h, const int32_t *key);
/* Insert key -> val unless present.  old (may be NULL) receives the value
 * already stored, or -1 when the key was inserted. */
int gr_hash_put(gr_ctx *ctx, gr_hash *h, const int32_t *key, int32_t val,
                int32_t *old);
/* Overwrite the value of a present key; GR_ERANGE if absent. */
int gr_hash_set(gr_hash *h, const int32_t *key, int32_t val);

#endif
