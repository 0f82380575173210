/* test_core.c - context, checked allocation, arrays, node-tuple hashes. */
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/array.h"
#include "core/ctx.h"
#include "core/hash.h"

static void test_strerror(void)
{
    GR_CHECK(strstr(gr_strerror(GR_EFORMAT), "GR_EFORMAT") != NULL);
    GR_CHECK(strcmp(gr_strerror(12345), "unknown status") == 0);
}

static void test_error_message(void)
{
    gr_ctx *ctx;
    GR_CHECK_EQ(gr_ctx_create(&ctx), GR_OK);
    GR_CHECK_EQ(gr_error(ctx, GR_EFORMAT, "line %d: bad", 7), GR_EFORMAT);
    GR_CHECK_STR(gr_ctx_message(ctx), "line 7: bad");
    gr_error_prefix(ctx, "a.ugrid");
    GR_CHECK_STR(gr_ctx_message(ctx), "a.ugrid: line 7: bad");
    gr_error_prefix(ctx, "a.ugrid"); /* not twice */
    GR_CHECK_STR(gr_ctx_message(ctx), "a.ugrid: line 7: bad");
    gr_ctx_destroy(ctx);
}

static void test_alloc_overflow(void)
{
    gr_ctx *ctx;
    void *p;
    gr_ctx_create(&ctx);
    p = gr_alloc(ctx, (size_t)-1 / 2, 4);
    GR_CHECK(p == NULL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "overflow") != NULL);
    gr_ctx_destroy(ctx);
}

/* An allocator that fails the k-th call (Lua memcontrol style). */
static long fail_at, calls;
static void *failing_realloc(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (++calls == fail_at)
        return NULL;
    return realloc(ptr, size);
}

static int fill_hash(gr_ctx *ctx)
{
    gr_hash h;
    int32_t i;
    GR_TRY(gr_hash_init(ctx, &h, 3, 4));
    for (i = 0; i < 1000; i++) {
        int32_t key[3] = {i, i + 1, i + 2};
        int rc = gr_hash_put(ctx, &h, key, i, NULL);
        if (rc) {
            gr_hash_free(ctx, &h);
            return rc;
        }
    }
    gr_hash_free(ctx, &h);
    return GR_OK;
}

static void test_alloc_failure_each_call(void)
{
    gr_ctx *ctx;
    long k, n;
    /* count the calls of a clean run, then fail each in turn */
    fail_at = -1;
    calls = 0;
    GR_CHECK_EQ(gr_ctx_create_with(&ctx, failing_realloc, NULL), GR_OK);
    GR_CHECK_EQ(fill_hash(ctx), GR_OK);
    gr_ctx_destroy(ctx);
    n = calls;
    for (k = 2; k <= n; k++) {
        int rc;
        calls = 0;
        fail_at = k;
        GR_CHECK_EQ(gr_ctx_create_with(&ctx, failing_realloc, NULL), GR_OK);
        rc = fill_hash(ctx);
        GR_CHECK_EQ(rc, GR_ENOMEM);
        gr_ctx_destroy(ctx);
    }
}

static void test_vec(void)
{
    gr_ctx *ctx;
    gr_vec v;
    int32_t i, *p;
    gr_ctx_create(&ctx);
    gr_vec_init(&v, sizeof(int32_t));
    for (i = 0; i < 10000; i++)
        GR_CHECK_EQ(gr_vec_push_i32(ctx, &v, i * 3), GR_OK);
    GR_CHECK_EQ(v.n, 10000);
    GR_CHECK_EQ(GR_VEC_AT(&v, int32_t, 777), 2331);
    p = (int32_t *)gr_vec_take(ctx, &v);
    GR_CHECK_EQ(p[9999], 29997);
    GR_CHECK(v.data == NULL && v.n == 0);
    gr_free(ctx, p);
    gr_ctx_destroy(ctx);
}

static void test_hash_sorted_tuples(void)
{
    gr_ctx *ctx;
    gr_hash h;
    int32_t a[3] = {5, 2, 9}, b[3] = {9, 5, 2}, c[3] = {2, 5, 8}, old;
    int32_t i;
    gr_ctx_create(&ctx);
    GR_CHECK_EQ(gr_hash_init(ctx, &h, 3, 0), GR_OK);
    GR_CHECK_EQ(gr_hash_put(ctx, &h, a, 11, &old), GR_OK);
    GR_CHECK_EQ(old, -1);
    GR_CHECK_EQ(gr_hash_put(ctx, &h, b, 12, &old), GR_OK);
    GR_CHECK_EQ(old, 11); /* same face, other order */
    GR_CHECK_EQ(gr_hash_get(&h, c), -1);
    GR_CHECK_EQ(gr_hash_set(&h, b, 13), GR_OK);
    GR_CHECK_EQ(gr_hash_get(&h, a), 13);
    GR_CHECK_EQ(gr_hash_set(&h, c, 1), GR_ERANGE);
    gr_hash_free(ctx, &h);
    GR_CHECK_EQ(gr_hash_init(ctx, &h, 2, 0), GR_OK);
    for (i = 0; i < 100000; i++) {
        int32_t e[2] = {2 * i + 1, i};
        gr_hash_put(ctx, &h, e, i, NULL);
    }
    GR_CHECK_EQ(h.n, 100000);
    for (i = 0; i < 100000; i += 997) {
        int32_t e[2] = {i, 2 * i + 1};
        GR_CHECK_EQ(gr_hash_get(&h, e), i);
    }
    gr_hash_free(ctx, &h);
    gr_ctx_destroy(ctx);
}

static void test_time(void)
{
    double t0 = gr_time_now(), t1 = gr_time_now();
    GR_CHECK(t1 >= t0);
}

int main(void)
{
    GR_RUN(test_strerror);
    GR_RUN(test_error_message);
    GR_RUN(test_alloc_overflow);
    GR_RUN(test_alloc_failure_each_call);
    GR_RUN(test_vec);
    GR_RUN(test_hash_sorted_tuples);
    GR_RUN(test_time);
    return gr_test_end("test_core");
}
