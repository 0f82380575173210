/* ctx.h - private side of the context: error messages, logging, checked
 * allocation.  Every room reports through these. */
#ifndef GR_CORE_CTX_H
#define GR_CORE_CTX_H

#include <stdarg.h>
#include <stddef.h>
#include "graft.h"

#define GR_MSG_MAX 1024

struct gr_ctx {
    gr_realloc_fn realloc_fn;
    void *alloc_user;
    gr_log_fn log_fn;
    void *log_user;
    gr_progress_fn progress_fn;
    void *progress_user;
    char msg[GR_MSG_MAX];
};

#if defined(__GNUC__) || defined(__clang__)
#define GR_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define GR_PRINTF(a, b)
#endif

/* Record a message for code and return code, so a caller can write
 *   return gr_error(ctx, GR_EFORMAT, "%s:%d: bad count", file, line); */
int gr_error(gr_ctx *ctx, int code, const char *fmt, ...) GR_PRINTF(3, 4);
/* Prefix the current message with "prefix: " (e.g. a file name). */
void gr_error_prefix(gr_ctx *ctx, const char *prefix);
/* Send a line to the log callback, if any. */
void gr_log(gr_ctx *ctx, int level, const char *fmt, ...) GR_PRINTF(3, 4);
void gr_progress(gr_ctx *ctx, const char *stage, double fraction);

/* Checked allocation with the context's allocator; on failure the context
 * message says how much was asked for and NULL is returned.
 * gr_alloc (public) zeroes nothing; gr_calloc zeroes. */
void *gr_calloc(gr_ctx *ctx, size_t n, size_t size);
/* Resize *p to n*size bytes; on failure *p is unchanged and GR_ENOMEM. */
int gr_realloc(gr_ctx *ctx, void **p, size_t n, size_t size);
/* n*size without overflow; 0 and sets *out only if it fits. */
int gr_mul_size(size_t n, size_t size, size_t *out);

/* Propagate a non-OK status. */
#define GR_TRY(expr)               \
    do {                           \
        int gr_try_rc_ = (expr);   \
        if (gr_try_rc_ != GR_OK)   \
            return gr_try_rc_;     \
    } while (0)

#define GR_UNUSED(x) ((void)(x))

#endif
