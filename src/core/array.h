/* array.h - growable arrays of fixed-size elements (doubling growth). */
#ifndef GR_CORE_ARRAY_H
#define GR_CORE_ARRAY_H

#include <stddef.h>
#include <stdint.h>
#include "graft.h"

typedef struct gr_vec {
    void *data;
    size_t n;    /* elements in use */
    size_t cap;  /* elements allocated */
    size_t esz;  /* bytes per element */
} gr_vec;

void gr_vec_init(gr_vec *v, size_t esz);
void gr_vec_free(gr_ctx *ctx, gr_vec *v);
/* Make room for at least cap elements. */
int gr_vec_reserve(gr_ctx *ctx, gr_vec *v, size_t cap);
/* Set the size to n, growing as needed (new elements uninitialised). */
int gr_vec_resize(gr_ctx *ctx, gr_vec *v, size_t n);
/* Append one element copied from elem (esz bytes). */
int gr_vec_push(gr_ctx *ctx, gr_vec *v, const void *elem);
/* Append count elements. */
int gr_vec_append(gr_ctx *ctx, gr_vec *v, const void *elems, size_t count);
int gr_vec_push_i32(gr_ctx *ctx, gr_vec *v, int32_t x);
int gr_vec_push_f64(gr_ctx *ctx, gr_vec *v, double x);
/* Hand the buffer to the caller (shrunk to fit) and reset v. */
void *gr_vec_take(gr_ctx *ctx, gr_vec *v);

#define GR_VEC_AT(v, type, i) (((type *)(v)->data)[i])

#endif
