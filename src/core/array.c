/* array.c - growable arrays. */
#include "core/array.h"

#include <string.h>
#include "core/ctx.h"

void gr_vec_init(gr_vec *v, size_t esz)
{
    v->data = NULL;
    v->n = 0;
    v->cap = 0;
    v->esz = esz;
}

void gr_vec_free(gr_ctx *ctx, gr_vec *v)
{
    gr_free(ctx, v->data);
    gr_vec_init(v, v->esz);
}

int gr_vec_reserve(gr_ctx *ctx, gr_vec *v, size_t cap)
{
    size_t ncap;
    if (cap <= v->cap)
        return GR_OK;
    ncap = v->cap ? v->cap : 16;
    while (ncap < cap) {
        if (ncap > (size_t)-1 / 2)
            return gr_error(ctx, GR_ENOMEM, "array of %zu elements too large", cap);
        ncap *= 2;
    }
    GR_TRY(gr_realloc(ctx, &v->data, ncap, v->esz));
    v->cap = ncap;
    return GR_OK;
}

int gr_vec_resize(gr_ctx *ctx, gr_vec *v, size_t n)
{
    GR_TRY(gr_vec_reserve(ctx, v, n));
    v->n = n;
    return GR_OK;
}

int gr_vec_push(gr_ctx *ctx, gr_vec *v, const void *elem)
{
    if (v->n == v->cap)
        GR_TRY(gr_vec_reserve(ctx, v, v->n + 1));
    memcpy((char *)v->data + v->n * v->esz, elem, v->esz);
    v->n++;
    return GR_OK;
}

int gr_vec_append(gr_ctx *ctx, gr_vec *v, const void *elems, size_t count)
{
    if (count == 0)
        return GR_OK;
    if (v->n + count < v->n)
        return gr_error(ctx, GR_ENOMEM, "array size overflows");
    GR_TRY(gr_vec_reserve(ctx, v, v->n + count));
    memcpy((char *)v->data + v->n * v->esz, elems, count * v->esz);
    v->n += count;
    return GR_OK;
}

int gr_vec_push_i32(gr_ctx *ctx, gr_vec *v, int32_t x)
{
    return gr_vec_push(ctx, v, &x);
}

int gr_vec_push_f64(gr_ctx *ctx, gr_vec *v, double x)
{
    return gr_vec_push(ctx, v, &x);
}

void *gr_vec_take(gr_ctx *ctx, gr_vec *v)
{
    void *p = v->data;
    if (p && v->n < v->cap && v->n > 0)
        gr_realloc(ctx, &p, v->n, v->esz); /* shrink; keeps p on failure */
    gr_vec_init(v, v->esz);
    return p;
}
