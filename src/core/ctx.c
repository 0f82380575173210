/* ctx.c - the context: allocator, last error message, log and progress
 * callbacks; status code names.
 *
 * The default allocator is libc's, except that blocks of 64 MiB or more
 * are anonymous mappings advised to use transparent huge pages where the
 * system has them (Linux): on virtual machines the first touch of every
 * 4 KiB page of a multi-gigabyte mesh otherwise costs more than reading
 * the file.  Each block carries a small header saying which kind it is. */
#define _POSIX_C_SOURCE 200809L
#if defined(__linux__)
#define _DEFAULT_SOURCE /* MAP_ANONYMOUS, MADV_HUGEPAGE */
#endif
#include "core/ctx.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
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

#define CTX_HDR 64                   /* keeps malloc's alignment */
#define CTX_BIG ((size_t)64 << 20)   /* mapped from this size on */

#if defined(MAP_ANONYMOUS) && defined(MADV_HUGEPAGE)
#define CTX_CAN_MAP 1
#else
#define CTX_CAN_MAP 0
#endif

/* header: [0] user size, [1] 1 if mapped */
static void ctx_blk_release(unsigned char *b)
{
    size_t *h = (size_t *)b;
    if (!b)
        return;
#if CTX_CAN_MAP
    if (h[1]) {
        munmap(b, h[0] + CTX_HDR);
        return;
    }
#endif
    free(b);
}

static unsigned char *ctx_blk_new(size_t size)
{
    unsigned char *b = NULL;
    int mapped = 0;
#if CTX_CAN_MAP
    if (size >= CTX_BIG) {
        void *m = mmap(NULL, size + CTX_HDR, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
                       -1, 0);
        if (m != MAP_FAILED) {
            madvise(m, size + CTX_HDR, MADV_HUGEPAGE); /* a hint: failure is fine */
            b = (unsigned char *)m;
            mapped = 1;
        }
    }
#endif
    if (!b)
        b = (unsigned char *)malloc(size + CTX_HDR);
    if (b) {
        ((size_t *)b)[0] = size;
        ((size_t *)b)[1] = (size_t)mapped;
    }
    return b;
}

static void *libc_realloc(void *user, void *ptr, size_t size)
{
    unsigned char *old = ptr ? (unsigned char *)ptr - CTX_HDR : NULL, *b;
    size_t old_size = old ? ((size_t *)old)[0] : 0;
    GR_UNUSED(user);
    if (size == 0) {
        ctx_blk_release(old);
        return NULL;
    }
    if (size > (size_t)-1 - CTX_HDR)
        return NULL;
    if ((!old || !((size_t *)old)[1]) && size < CTX_BIG) {
        b = (unsigned char *)realloc(old, size + CTX_HDR); /* the common path */
        if (!b)
            return NULL;
        ((size_t *)b)[0] = size;
        ((size_t *)b)[1] = 0;
        return b + CTX_HDR;
    }
    b = ctx_blk_new(size);
    if (!b)
        return NULL;
    if (old) {
        memcpy(b + CTX_HDR, old + CTX_HDR, old_size < size ? old_size : size);
        ctx_blk_release(old);
    }
    return b + CTX_HDR;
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
