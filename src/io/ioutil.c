/* ioutil.c - shared reading and writing machinery for the format modules. */
#define _POSIX_C_SOURCE 200809L
#include "io/ioutil.h"

#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#if defined(_POSIX_MAPPED_FILES) && _POSIX_MAPPED_FILES > 0
#include <sys/mman.h>
#define GR_HAVE_MMAP 1
#endif
#include "core/ctx.h"

int gr_file_read_all(gr_ctx *ctx, const char *path, char **buf, size_t *len)
{
    FILE *f;
    struct stat st;
    char *b;
    size_t n, got;
    *buf = NULL;
    *len = 0;
    f = fopen(path, "rb");
    if (!f)
        return gr_error(ctx, GR_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(f);
        return gr_error(ctx, GR_EIO, "%s: not a regular file", path);
    }
    n = (size_t)st.st_size;
    b = (char *)gr_alloc(ctx, n + 1, 1);
    if (!b) {
        fclose(f);
        gr_error_prefix(ctx, path);
        return GR_ENOMEM;
    }
    got = n ? fread(b, 1, n, f) : 0;
    fclose(f);
    if (got != n) {
        gr_free(ctx, b);
        return gr_error(ctx, GR_EIO, "%s: read %zu of %zu bytes", path, got, n);
    }
    b[n] = '\0';
    *buf = b;
    *len = n;
    return GR_OK;
}

int gr_file_map(gr_ctx *ctx, const char *path, gr_fmap *fm)
{
    char *b;
    size_t n;
    memset(fm, 0, sizeof *fm);
#ifdef GR_HAVE_MMAP
    {
        int fd = open(path, O_RDONLY);
        struct stat st;
        if (fd >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0 &&
            (unsigned long long)st.st_size <= (size_t)-1) {
            void *p = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_PRIVATE, fd, 0);
            if (p != MAP_FAILED) {
                close(fd);
                posix_madvise(p, (size_t)st.st_size, POSIX_MADV_SEQUENTIAL);
                fm->buf = (const char *)p;
                fm->len = (size_t)st.st_size;
                fm->mapped = 1;
                return GR_OK;
            }
        }
        if (fd >= 0)
            close(fd);
    }
#endif
    GR_TRY(gr_file_read_all(ctx, path, &b, &n));
    fm->buf = b;
    fm->len = n;
    return GR_OK;
}

void gr_file_unmap(gr_ctx *ctx, gr_fmap *fm)
{
#ifdef GR_HAVE_MMAP
    if (fm->mapped)
        munmap((void *)(uintptr_t)fm->buf, fm->len);
    else
#endif
        gr_free(ctx, (void *)(uintptr_t)fm->buf);
    memset(fm, 0, sizeof *fm);
}

const char *gr_path_base(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

int gr_path_has_suffix(const char *path, const char *suffix)
{
    size_t n = strlen(path), k = strlen(suffix), i;
    if (k > n)
        return 0;
    for (i = 0; i < k; i++) {
        int a = path[n - k + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z') a += 'a' - 'A';
        if (b >= 'A' && b <= 'Z') b += 'a' - 'A';
        if (a != b)
            return 0;
    }
    return 1;
}

/* ---- atomic output ---- */

int gr_wfile_open(gr_ctx *ctx, gr_wfile *w, const char *path)
{
    memset(w, 0, sizeof *w);
    if (strlen(path) >= sizeof w->path)
        return gr_error(ctx, GR_EINVAL, "output path too long");
    strcpy(w->path, path);
    snprintf(w->tmp, sizeof w->tmp, "%s.tmp.%ld", path, (long)getpid());
    w->f = fopen(w->tmp, "wb");
    if (!w->f)
        return gr_error(ctx, GR_EIO, "%s: cannot create (as %s): %s", path, w->tmp,
                        strerror(errno));
    w->vbuf = (char *)malloc(1 << 20);
    if (w->vbuf)
        setvbuf(w->f, w->vbuf, _IOFBF, 1 << 20);
    return GR_OK;
}

void gr_wfile_write(gr_wfile *w, const void *data, size_t n)
{
    if (!w->failed && n && fwrite(data, 1, n, w->f) != n)
        w->failed = errno ? errno : EIO;
}

void gr_wfile_puts(gr_wfile *w, const char *s)
{
    gr_wfile_write(w, s, strlen(s));
}

void gr_wfile_printf(gr_wfile *w, const char *fmt, ...)
{
    va_list ap;
    if (w->failed)
        return;
    va_start(ap, fmt);
    if (vfprintf(w->f, fmt, ap) < 0)
        w->failed = errno ? errno : EIO;
    va_end(ap);
}

static void wfile_close(gr_wfile *w)
{
    if (w->f && fclose(w->f) != 0 && !w->failed)
        w->failed = errno ? errno : EIO;
    w->f = NULL;
    free(w->vbuf);
    w->vbuf = NULL;
}

int gr_wfile_commit(gr_ctx *ctx, gr_wfile *w)
{
    wfile_close(w);
    if (w->failed) {
        remove(w->tmp);
        return gr_error(ctx, GR_EIO, "%s: write failed: %s", w->path, strerror(w->failed));
    }
    if (rename(w->tmp, w->path) != 0) {
        int e = errno;
        remove(w->tmp);
        return gr_error(ctx, GR_EIO, "%s: cannot rename temporary file: %s", w->path, strerror(e));
    }
    return GR_OK;
}

void gr_wfile_abort(gr_wfile *w)
{
    wfile_close(w);
    remove(w->tmp);
}

/* ---- the text of a double ----
 * The plain method prints %.15g, %.16g and %.17g in turn and keeps the
 * first that reads back: up to three printf and three strtod calls per
 * number, most of a text writer's time.  Here:
 * - The 17 significant digits, correctly rounded, come from one product
 *   |x| 10^s (or quotient) in long double when it has a 64-bit or wider
 *   significand and |s| <= 27 (10^27 is exact there): the one rounding
 *   errs by less than 2^-64 relative, under 0.006 for a value below 1e17,
 *   so its rounding to an integer is the exact one unless the fraction is
 *   within 0.02 of a half; then, and out of that range, %.16e gives them.
 * - Their roundings to 15 and 16 digits are the digits of %.15g and
 *   %.16g, except when the dropped digits are exactly a 5: the 17-digit
 *   text may itself have been rounded up from below the half, so the
 *   plain method decides then.
 * - A candidate m 10^e with m <= 2^53 and |e| <= 22 reads back as
 *   m * 10^e or m / 10^-e, one correctly rounded operation on exact
 *   operands (Clinger's fast path), without strtod; other candidates are
 *   read back with strtod.
 * The text is the plain method's, byte for byte (tests/io/test_fmt.c). */

static const double io_pow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                    1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                    1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

#if LDBL_MANT_DIG >= 64
static const long double io_pow10l[28] = {
    1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
    1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
    1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
#endif

/* The 17 significant digits of ax > 0 as an integer in [1e16, 1e17), the
 * decimal exponent of the first, and in *res where ax lies against them,
 * in units of the last digit (|res| <= 0.48, sure to 0.006); 0 when this
 * cannot be sure of them. */
static int io_digits17_fast(double ax, uint64_t *d17, int *E, double *res)
{
#if LDBL_MANT_DIG >= 64
    int e = (int)floor(log10(ax)), t;
    for (t = 0; t < 3; t++) {
        int s = 16 - e;
        long double v, fr;
        uint64_t d;
        if (s > 27 || s < -27)
            return 0;
        v = s >= 0 ? (long double)ax * io_pow10l[s] : (long double)ax / io_pow10l[-s];
        if (v < 1e16L) {
            e--;
            continue;
        }
        if (v >= 1e17L) {
            e++;
            continue;
        }
        d = (uint64_t)v;
        fr = v - (long double)d; /* exact: d <= v < d + 1, both on v's grid */
        if (fr > 0.48L && fr < 0.52L)
            return 0;
        *res = (double)fr;
        if (fr > 0.5L) {
            *res = (double)(fr - 1.0L);
            if (++d == (uint64_t)100000000000000000u) {
                d = (uint64_t)10000000000000000u;
                e++;
                *res /= 10.0;
            }
        }
        *d17 = d;
        *E = e;
        return 1;
    }
#else
    (void)ax, (void)d17, (void)E, (void)res;
#endif
    return 0;
}

/* The same from printf: exact on every C99 library. */
static void io_digits17_printf(double ax, uint64_t *d17, int *E)
{
    char s[40];
    int i;
    snprintf(s, sizeof s, "%.16e", ax); /* d.dddddddddddddddde[+-]XX */
    *d17 = (uint64_t)(s[0] - '0');
    for (i = 2; i < 18; i++)
        *d17 = 10 * *d17 + (uint64_t)(s[i] - '0');
    *E = atoi(s + 19);
}

static void io_fmt_plain(char *buf, size_t n, double x)
{
    int prec;
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            return;
    }
}

/* The %.{p}g text of (-1)^neg m 10^(E - p + 1), m of exactly p digits
 * (E: the decimal exponent of its first digit): fixed notation when
 * -4 <= E < p, else d.ddde+XX; trailing zeros of the fraction dropped. */
static void io_fmt_g(char *buf, size_t n, int neg, uint64_t m, int p, int E)
{
    char d[20], t[48];
    int nd = p, i, k = 0, ae = E < 0 ? -E : E;
    for (i = p - 1; i >= 0; i--, m /= 10)
        d[i] = (char)('0' + (int)(m % 10));
    while (nd > 1 && d[nd - 1] == '0')
        nd--;
    if (neg)
        t[k++] = '-';
    if (E < -4 || E >= p) {
        t[k++] = d[0];
        if (nd > 1)
            t[k++] = '.';
        for (i = 1; i < nd; i++)
            t[k++] = d[i];
        t[k++] = 'e';
        t[k++] = E < 0 ? '-' : '+';
        if (ae >= 100)
            t[k++] = (char)('0' + ae / 100);
        t[k++] = (char)('0' + ae / 10 % 10);
        t[k++] = (char)('0' + ae % 10);
    } else if (E >= 0) {
        for (i = 0; i <= E; i++)
            t[k++] = d[i];
        if (nd > E + 1)
            t[k++] = '.';
        for (i = E + 1; i < nd; i++)
            t[k++] = d[i];
    } else {
        t[k++] = '0';
        t[k++] = '.';
        for (i = 0; i < -E - 1; i++)
            t[k++] = '0';
        for (i = 0; i < nd; i++)
            t[k++] = d[i];
    }
    if (n == 0)
        return;
    if ((size_t)k >= n)
        k = (int)n - 1;
    memcpy(buf, t, (size_t)k);
    buf[k] = '\0';
}

/* Whether (-1)^neg m 10^e, m of p digits, reads back to x. */
static int io_reads_back(double x, int neg, uint64_t m, int p, int e)
{
    char t[48];
#if FLT_EVAL_METHOD == 0
    if (m <= ((uint64_t)1 << 53) && e >= -22 && e <= 22) {
        double v = e < 0 ? (double)m / io_pow10[-e] : (double)m * io_pow10[e];
        return (neg ? -v : v) == x;
    }
#endif
    io_fmt_g(t, sizeof t, neg, m, p, e + p - 1);
    return strtod(t, NULL) == x;
}

void gr_fmt_double(char *buf, size_t n, double x)
{
    uint64_t d17, div;
    int neg = x < 0, E, p;
    double res = 0.0; /* 0: not known */
    if (!isfinite(x) || x == 0.0) {
        io_fmt_plain(buf, n, x);
        return;
    }
    if (!io_digits17_fast(fabs(x), &d17, &E, &res))
        io_digits17_printf(fabs(x), &d17, &E);
    for (p = 15, div = 100; p <= 16; p++, div /= 10) {
        uint64_t m = d17 / div, r = d17 % div;
        int Ep = E, up = r > div / 2;
        if (r == div / 2) { /* a half: x's side of d17 decides, if known */
            if (res > -0.01 && res < 0.01) {
                io_fmt_plain(buf, n, x);
                return;
            }
            up = res > 0.0;
        }
        if (up && ++m == (uint64_t)(io_pow10[p] + 0.5)) {
            m /= 10;
            Ep++;
        }
        if (io_reads_back(x, neg, m, p, Ep - p + 1)) {
            io_fmt_g(buf, n, neg, m, p, Ep);
            return;
        }
    }
    io_fmt_g(buf, n, neg, d17, 17, E);
}

/* ---- text lexer ---- */

void gr_lex_init(gr_lex *lx, gr_ctx *ctx, const char *name, const char *buf, size_t len)
{
    lx->p = buf;
    lx->end = buf + len;
    lx->name = name ? name : "(memory)";
    lx->line = 1;
    lx->ctx = ctx;
}

int gr_lex_skip(gr_lex *lx)
{
    while (lx->p < lx->end) {
        char c = *lx->p;
        if (c == '\n')
            lx->line++;
        else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v')
            return 1;
        lx->p++;
    }
    return 0;
}

int gr_lex_at_eol(gr_lex *lx)
{
    while (lx->p < lx->end && (*lx->p == ' ' || *lx->p == '\t' || *lx->p == '\r'))
        lx->p++;
    return lx->p >= lx->end || *lx->p == '\n';
}

void gr_lex_next_line(gr_lex *lx)
{
    while (lx->p < lx->end && *lx->p != '\n')
        lx->p++;
    if (lx->p < lx->end) {
        lx->p++;
        lx->line++;
    }
}

int gr_lex_error(gr_lex *lx, int code, const char *msg, const char *what)
{
    return gr_error(lx->ctx, code, "%s:%ld: %s%s%s", lx->name, lx->line, msg,
                    what ? " " : "", what ? what : "");
}

int gr_lex_token(gr_lex *lx, char *tok, size_t n, const char *what)
{
    size_t k = 0;
    if (!gr_lex_skip(lx))
        return gr_lex_error(lx, GR_EFORMAT, "unexpected end of file, expected", what);
    while (lx->p < lx->end) {
        char c = *lx->p;
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v')
            break;
        if (k + 1 >= n)
            return gr_lex_error(lx, GR_EFORMAT, "token too long for", what);
        tok[k++] = c;
        lx->p++;
    }
    tok[k] = '\0';
    return GR_OK;
}

static int lex_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

static int lex_digit(const gr_lex *lx, const char *p)
{
    return p < lx->end && *p >= '0' && *p <= '9';
}

/* A token [+-]d{1,18} ending at a blank or the end of the text, read
 * without copying it; 0 for any other token (strtoll then decides). */
static int lex_fast_i64(gr_lex *lx, int64_t *v)
{
    const char *p = lx->p;
    uint64_t u = 0;
    int neg = 0, nd = 0;
    if (p < lx->end && (*p == '-' || *p == '+'))
        neg = *p++ == '-';
    for (; lex_digit(lx, p) && nd < 19; p++, nd++)
        u = 10 * u + (uint64_t)(*p - '0');
    if (nd == 0 || nd > 18 || (p < lx->end && !lex_blank(*p)))
        return 0;
    *v = neg ? -(int64_t)u : (int64_t)u;
    lx->p = p;
    return 1;
}

int gr_lex_i64(gr_lex *lx, int64_t *v, const char *what)
{
    char tok[64], *e;
    long long x;
    if (gr_lex_skip(lx) && lex_fast_i64(lx, v))
        return GR_OK;
    GR_TRY(gr_lex_token(lx, tok, sizeof tok, what));
    errno = 0;
    x = strtoll(tok, &e, 10);
    if (e == tok || *e != '\0' || errno == ERANGE) {
        char msg[128];
        snprintf(msg, sizeof msg, "expected an integer, found '%.40s', for", tok);
        return gr_lex_error(lx, GR_EFORMAT, msg, what);
    }
    *v = (int64_t)x;
    return GR_OK;
}

int gr_lex_int_range(gr_lex *lx, int64_t lo, int64_t hi, int64_t *v, const char *what)
{
    GR_TRY(gr_lex_i64(lx, v, what));
    if (*v < lo || *v > hi) {
        char msg[160];
        snprintf(msg, sizeof msg, "value %lld out of range [%lld, %lld] for",
                 (long long)*v, (long long)lo, (long long)hi);
        return gr_lex_error(lx, GR_ERANGE, msg, what);
    }
    return GR_OK;
}

/* The decimal significand (at most 19 digits, leading zeros dropped) and
 * exponent of a token [+-]d*[.d*][(e|E)[+-]d{1,4}] with a digit, ending at
 * a blank or the end of the text; 0 for any other token.  *end: after it. */
static int lex_decimal(const gr_lex *lx, uint64_t *m, int *e10, int *neg, const char **end)
{
    const char *p = lx->p;
    int nd = 0, any = 0, frac = 0;
    *m = 0;
    *e10 = 0;
    *neg = 0;
    if (p < lx->end && (*p == '-' || *p == '+'))
        *neg = *p++ == '-';
    for (;; p++) {
        if (!frac && p < lx->end && *p == '.') {
            frac = 1;
            continue;
        }
        if (!lex_digit(lx, p))
            break;
        if (p - lx->p > 120) /* longer than any number token (the slow path says so) */
            return 0;
        any = 1;
        if (*m == 0 && *p == '0') { /* a leading zero */
            *e10 -= frac;
            continue;
        }
        if (++nd > 19)
            return 0;
        *m = 10 * *m + (uint64_t)(*p - '0');
        *e10 -= frac;
    }
    if (!any)
        return 0;
    if (p < lx->end && (*p == 'e' || *p == 'E')) {
        int es = 0, ev = 0, ed = 0;
        if (++p < lx->end && (*p == '-' || *p == '+'))
            es = *p++ == '-';
        for (; lex_digit(lx, p) && ed < 5; p++, ed++)
            ev = 10 * ev + (*p - '0');
        if (ed == 0 || ed == 5)
            return 0;
        *e10 += es ? -ev : ev;
    }
    if (p < lx->end && !lex_blank(*p))
        return 0;
    *end = p;
    return 1;
}

/* m 10^e10 correctly rounded without strtod, or 0 when not sure (m = 0
 * is 0 whatever e10):
 * - m <= 2^53, |e10| <= 22: one correctly rounded operation on exact
 *   operands (Clinger's fast path);
 * - m < 2^64, |e10| <= 27, 64-bit long double significand: one rounding
 *   to 64 bits, then to 53.  That second rounding is the exact one unless
 *   the first result is a midpoint between two doubles (midpoints lie on
 *   the 64-bit grid, so none lies strictly between the value and its
 *   nearest grid point); such a midpoint is left to strtod. */
static int lex_scale(uint64_t m, int e10, double *v)
{
    if (m == 0) {
        *v = 0.0;
        return 1;
    }
#if FLT_EVAL_METHOD == 0
    if (m <= ((uint64_t)1 << 53) && e10 >= -22 && e10 <= 22) {
        *v = e10 < 0 ? (double)m / io_pow10[-e10] : (double)m * io_pow10[e10];
        return 1;
    }
#endif
#if LDBL_MANT_DIG == 64
    if (e10 >= -27 && e10 <= 27) {
        long double l = e10 < 0 ? (long double)m / io_pow10l[-e10]
                                : (long double)m * io_pow10l[e10];
        double d = (double)l, o;
        if ((long double)d != l) {
            o = nextafter(d, l > (long double)d ? HUGE_VAL : -HUGE_VAL);
            if ((long double)o - l == l - (long double)d)
                return 0;
        }
        *v = d;
        return 1;
    }
#endif
    (void)m, (void)e10, (void)v;
    return 0;
}

int gr_lex_f64(gr_lex *lx, double *v, const char *what)
{
    char tok[128], *e;
    const char *end;
    double x;
    uint64_t m;
    int e10, neg;
    if (gr_lex_skip(lx) && lex_decimal(lx, &m, &e10, &neg, &end) && lex_scale(m, e10, &x)) {
        *v = neg ? -x : x;
        lx->p = end;
        return GR_OK;
    }
    GR_TRY(gr_lex_token(lx, tok, sizeof tok, what));
    x = strtod(tok, &e);
    if (e == tok || *e != '\0') {
        char msg[160];
        snprintf(msg, sizeof msg, "expected a number, found '%.40s', for", tok);
        return gr_lex_error(lx, GR_EFORMAT, msg, what);
    }
    if (!isfinite(x)) {
        char msg[160];
        snprintf(msg, sizeof msg, "non-finite number '%.40s' for", tok);
        return gr_lex_error(lx, GR_EFORMAT, msg, what);
    }
    *v = x;
    return GR_OK;
}

/* ---- binary cursor ---- */

int gr_host_little(void)
{
    const uint16_t one = 1;
    return *(const unsigned char *)&one == 1;
}

void gr_bin_init(gr_bin *b, gr_ctx *ctx, const char *name, const void *buf, size_t len, int big)
{
    b->base = b->p = (const unsigned char *)buf;
    b->end = b->p + len;
    b->big = big;
    b->name = name ? name : "(memory)";
    b->ctx = ctx;
}

size_t gr_bin_left(const gr_bin *b)
{
    return (size_t)(b->end - b->p);
}

static int bin_need(gr_bin *b, size_t n, const char *what)
{
    if (gr_bin_left(b) < n)
        return gr_error(b->ctx, GR_EFORMAT,
                        "%s: truncated at byte %zu: need %zu more bytes for %s, have %zu",
                        b->name, (size_t)(b->p - b->base), n, what, gr_bin_left(b));
    return GR_OK;
}

static void swap_bytes(unsigned char *p, size_t w)
{
    size_t i;
    for (i = 0; i < w / 2; i++) {
        unsigned char t = p[i];
        p[i] = p[w - 1 - i];
        p[w - 1 - i] = t;
    }
}

static void bin_take(gr_bin *b, void *out, size_t w)
{
    memcpy(out, b->p, w);
    if (b->big == gr_host_little())
        swap_bytes((unsigned char *)out, w);
    b->p += w;
}

int gr_bin_i32(gr_bin *b, int32_t *v, const char *what)
{
    GR_TRY(bin_need(b, 4, what));
    bin_take(b, v, 4);
    return GR_OK;
}

int gr_bin_i64(gr_bin *b, int64_t *v, const char *what)
{
    GR_TRY(bin_need(b, 8, what));
    bin_take(b, v, 8);
    return GR_OK;
}

int gr_bin_f64(gr_bin *b, double *v, const char *what)
{
    GR_TRY(bin_need(b, 8, what));
    bin_take(b, v, 8);
    return GR_OK;
}

int gr_bin_f32(gr_bin *b, float *v, const char *what)
{
    GR_TRY(bin_need(b, 4, what));
    bin_take(b, v, 4);
    return GR_OK;
}

static int bin_array(gr_bin *b, void *out, size_t n, size_t w, const char *what)
{
    size_t bytes, i;
    if (gr_mul_size(n, w, &bytes) != GR_OK)
        return gr_error(b->ctx, GR_EFORMAT, "%s: count for %s overflows", b->name, what);
    GR_TRY(bin_need(b, bytes, what));
    if (bytes == 0)
        return GR_OK; /* out may be NULL for an empty array */
    memcpy(out, b->p, bytes);
    b->p += bytes;
    if (b->big == gr_host_little())
        for (i = 0; i < n; i++)
            swap_bytes((unsigned char *)out + i * w, w);
    return GR_OK;
}

int gr_bin_i32_array(gr_bin *b, int32_t *out, size_t n, const char *what)
{
    return bin_array(b, out, n, 4, what);
}

int gr_bin_f64_array(gr_bin *b, double *out, size_t n, const char *what)
{
    return bin_array(b, out, n, 8, what);
}

int gr_bin_skip(gr_bin *b, size_t n, const char *what)
{
    GR_TRY(bin_need(b, n, what));
    b->p += n;
    return GR_OK;
}

static void wfile_array(gr_wfile *w, const void *v, size_t n, size_t width, int big)
{
    unsigned char tmp[8 * 1024];
    size_t per = sizeof tmp / width, i, k;
    if (big != gr_host_little()) {
        gr_wfile_write(w, v, n * width);
        return;
    }
    for (i = 0; i < n; i += per) {
        size_t m = n - i < per ? n - i : per;
        memcpy(tmp, (const unsigned char *)v + i * width, m * width);
        for (k = 0; k < m; k++)
            swap_bytes(tmp + k * width, width);
        gr_wfile_write(w, tmp, m * width);
    }
}

void gr_wfile_i32_array(gr_wfile *w, const int32_t *v, size_t n, int big)
{
    wfile_array(w, v, n, 4, big);
}

void gr_wfile_f64_array(gr_wfile *w, const double *v, size_t n, int big)
{
    wfile_array(w, v, n, 8, big);
}
