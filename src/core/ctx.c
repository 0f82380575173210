/* ctx.c - the context: allocator, last error message, log and progress
 * callbacks; status code names. */
#define _POSIX_C_SOURCE 200809L
#include "core/ctx.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *gr_strerror(int code)
{
    switch (code) {
    case GR_OK: return "GR_OK: success";
    case GR_ENOMEM: return "GR_ENOMEM: out of memory";
    case GR_EINVAL: return "GR_EINVAL: invalid argument";
    case GR_EIO: return "GR_EIO: input/output error";
    case GR_EFORMAT: return "GR_EFORMAT: malformed file";
    case GR_ERANGE: return "GR_ERANGE: value out of range";
    case GR_EGEOM: return "GR_EGEOM: unusable geometry";
    case GR_EMESH: return "GR_EMESH: invalid mesh";
    case GR_EUNSUPPORTED: return "GR_EUNSUPPORTED: not supported";
    case GR_EFAIL: return "GR_EFAIL: algorithm failed";
    default: return "unknown status";
    }
}

static void *libc_realloc(void *user, void *ptr, size_t size)
{
    GR_UNUSED(user);
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    return realloc(ptr, size);
}

int gr_ctx_create_with(gr_ctx **out, gr_realloc_fn fn, void *user)
{
    gr_ctx *c;
    if (!out || !fn)
        return GR_EINVAL;
    *out = NULL;
    c = (gr_ctx *)fn(user, NULL, sizeof *c);
    if (!c)
        return GR_ENOMEM;
    memset(c, 0, sizeof *c);
    c->realloc_fn = fn;
    c->alloc_user = user;
    *out = c;
    return GR_OK;
}

int gr_ctx_create(gr_ctx **out)
{
    return gr_ctx_create_with(out, libc_realloc, NULL);
}

void gr_ctx_destroy(gr_ctx *ctx)
{
    if (ctx)
        ctx->realloc_fn(ctx->alloc_user, ctx, 0);
}

const char *gr_ctx_message(const gr_ctx *ctx)
{
    return ctx ? ctx->msg : "";
}

void gr_ctx_set_log(gr_ctx *ctx, gr_log_fn fn, void *user)
{
    ctx->log_fn = fn;
    ctx->log_user = user;
}

void gr_ctx_set_progress(gr_ctx *ctx, gr_progress_fn fn, void *user)
{
    ctx->progress_fn = fn;
    ctx->progress_user = user;
}

int gr_error(gr_ctx *ctx, int code, const char *fmt, ...)
{
    va_list ap;
    if (!ctx)
        return code;
    va_start(ap, fmt);
    vsnprintf(ctx->msg, sizeof ctx->msg, fmt, ap);
    va_end(ap);
    return code;
}

void gr_error_prefix(gr_ctx *ctx, const char *prefix)
{
    char tmp[2 * GR_MSG_MAX];
    size_t n;
    if (!ctx || !prefix)
        return;
    n = strlen(prefix);
    if (strncmp(ctx->msg, prefix, n) == 0 && ctx->msg[n] == ':')
        return; /* already named */
    snprintf(tmp, sizeof tmp, "%.*s: %s", GR_MSG_MAX / 2, prefix, ctx->msg);
    memcpy(ctx->msg, tmp, GR_MSG_MAX - 1);
    ctx->msg[GR_MSG_MAX - 1] = '\0';
}

void gr_log(gr_ctx *ctx, int level, const char *fmt, ...)
{
    char line[GR_MSG_MAX];
    va_list ap;
    if (!ctx || !ctx->log_fn)
        return;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    ctx->log_fn(ctx->log_user, level, line);
}

void gr_progress(gr_ctx *ctx, const char *stage, double fraction)
{
    if (ctx && ctx->progress_fn)
        ctx->progress_fn(ctx->progress_user, stage, fraction);
}

int gr_mul_size(size_t n, size_t size, size_t *out)
{
    if (size != 0 && n > (size_t)-1 / size)
        return GR_ENOMEM;
    *out = n * size;
    return GR_OK;
}

void *gr_alloc(gr_ctx *ctx, size_t n, size_t size)
{
    size_t bytes;
    void *p;
    if (gr_mul_size(n, size, &bytes) != GR_OK) {
        gr_error(ctx, GR_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
        return NULL;
    }
    if (bytes == 0)
        bytes = 1;
    p = ctx->realloc_fn(ctx->alloc_user, NULL, bytes);
    if (!p)
        gr_error(ctx, GR_ENOMEM, "out of memory allocating %zu bytes", bytes);
    return p;
}

void *gr_calloc(gr_ctx *ctx, size_t n, size_t size)
{
    void *p = gr_alloc(ctx, n, size);
    if (p)
        memset(p, 0, n * size);
    return p;
}

int gr_realloc(gr_ctx *ctx, void **p, size_t n, size_t size)
{
    size_t bytes;
    void *q;
    if (gr_mul_size(n, size, &bytes) != GR_OK)
        return gr_error(ctx, GR_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
    if (bytes == 0)
        bytes = 1;
    q = ctx->realloc_fn(ctx->alloc_user, *p, bytes);
    if (!q)
        return gr_error(ctx, GR_ENOMEM, "out of memory allocating %zu bytes", bytes);
    *p = q;
    return GR_OK;
}

void gr_free(gr_ctx *ctx, void *p)
{
    if (p)
        ctx->realloc_fn(ctx->alloc_user, p, 0);
}

double gr_time_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
