/* ioutil.h - what every reader and writer shares: whole-file reads, atomic
 * writes (temporary file + rename), a bounded text lexer with line numbers,
 * and a bounded binary cursor with either byte order.  Parsers work on a
 * memory buffer and never read past its end (it need not be NUL-terminated). */
#ifndef GR_IO_IOUTIL_H
#define GR_IO_IOUTIL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "graft.h"

/* Read a whole file.  *buf (context allocator, one extra NUL byte) and *len. */
int gr_file_read_all(gr_ctx *ctx, const char *path, char **buf, size_t *len);
/* A whole file as read-only bytes: mmap where POSIX offers it (no copy and
 * no fresh buffer: on a 1 GB mesh that is most of the read time), else
 * gr_file_read_all.  NOT NUL-terminated.  The file must not be truncated
 * by another process while mapped.  Release with gr_file_unmap. */
typedef struct gr_fmap {
    const char *buf;
    size_t len;
    int mapped; /* 1: munmap, 0: context allocation */
} gr_fmap;
int gr_file_map(gr_ctx *ctx, const char *path, gr_fmap *fm);
void gr_file_unmap(gr_ctx *ctx, gr_fmap *fm);
/* Base name of a path (pointer into it). */
const char *gr_path_base(const char *path);
/* 1 if path ends with suffix, ignoring case. */
int gr_path_has_suffix(const char *path, const char *suffix);

/* ---- atomic output ---- */
typedef struct gr_wfile {
    FILE *f;
    char *vbuf;
    int failed;
    char path[4096];
    char tmp[4096 + 32];
} gr_wfile;

/* Open "<path>.tmp.<pid>" for writing. */
int gr_wfile_open(gr_ctx *ctx, gr_wfile *w, const char *path);
void gr_wfile_write(gr_wfile *w, const void *data, size_t n);
void gr_wfile_puts(gr_wfile *w, const char *s);
void gr_wfile_printf(gr_wfile *w, const char *fmt, ...)
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Close and rename over path; on any earlier failure remove the temporary
 * and return GR_EIO. */
int gr_wfile_commit(gr_ctx *ctx, gr_wfile *w);
/* Close and remove the temporary (after a failure of the caller's own). */
void gr_wfile_abort(gr_wfile *w);
/* Shortest text of a double that reads back to the same bits. */
void gr_fmt_double(char *buf, size_t n, double x);

/* ---- text lexer ---- */
typedef struct gr_lex {
    const char *p, *end;
    const char *name;  /* file name for messages */
    long line;         /* 1-based line of p */
    gr_ctx *ctx;
} gr_lex;

void gr_lex_init(gr_lex *lx, gr_ctx *ctx, const char *name, const char *buf, size_t len);
/* Skip blanks and newlines. 1 if a token follows. */
int gr_lex_skip(gr_lex *lx);
/* Skip blanks but not newlines; 1 at end of line or buffer. */
int gr_lex_at_eol(gr_lex *lx);
/* Move past the rest of the current line. */
void gr_lex_next_line(gr_lex *lx);
/* Next whitespace-delimited token copied into tok (NUL-terminated, at most
 * n-1 chars; longer is an error).  GR_EFORMAT at end of buffer. */
int gr_lex_token(gr_lex *lx, char *tok, size_t n, const char *what);
int gr_lex_i64(gr_lex *lx, int64_t *v, const char *what);
/* An integer in [lo, hi]. */
int gr_lex_int_range(gr_lex *lx, int64_t lo, int64_t hi, int64_t *v, const char *what);
/* A finite double (NaN and infinity are errors). */
int gr_lex_f64(gr_lex *lx, double *v, const char *what);
/* Error "name:line: msg" with the lexer's position. */
int gr_lex_error(gr_lex *lx, int code, const char *msg, const char *what);

/* ---- binary cursor ---- */
typedef struct gr_bin {
    const unsigned char *base, *p, *end;
    int big;           /* 1 = big-endian data */
    const char *name;
    gr_ctx *ctx;
} gr_bin;

void gr_bin_init(gr_bin *b, gr_ctx *ctx, const char *name, const void *buf, size_t len, int big);
size_t gr_bin_left(const gr_bin *b);
int gr_bin_i32(gr_bin *b, int32_t *v, const char *what);
int gr_bin_i64(gr_bin *b, int64_t *v, const char *what);
int gr_bin_f64(gr_bin *b, double *v, const char *what);
int gr_bin_f32(gr_bin *b, float *v, const char *what);
/* n consecutive values into out (bounds checked once; fast path for the
 * host's byte order). */
int gr_bin_i32_array(gr_bin *b, int32_t *out, size_t n, const char *what);
int gr_bin_f64_array(gr_bin *b, double *out, size_t n, const char *what);
int gr_bin_skip(gr_bin *b, size_t n, const char *what);
/* 1 if this machine is little-endian. */
int gr_host_little(void);
/* Write n values in the given byte order. */
void gr_wfile_i32_array(gr_wfile *w, const int32_t *v, size_t n, int big);
void gr_wfile_f64_array(gr_wfile *w, const double *v, size_t n, int big);

#endif
