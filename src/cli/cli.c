/* cli.c - shared helpers of the subcommands. */
#define _POSIX_C_SOURCE 200809L
#include "cli/cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *log_cmd = "graft";
static int progress_shown;
static int log_verbose;

void gr_cli_set_verbose(int on)
{
    log_verbose = on;
}

static void log_stderr(void *user, int level, const char *msg)
{
    (void)user;
    if (level > (log_verbose ? GR_LOG_DEBUG : GR_LOG_INFO))
        return;
    if (progress_shown) {
        fputc('\n', stderr);
        progress_shown = 0;
    }
    fprintf(stderr, "graft %s: %s%s\n", log_cmd,
            level == GR_LOG_WARN ? "warning: " : level == GR_LOG_DEBUG ? "debug: " : "", msg);
}

static void progress_stderr(void *user, const char *stage, double f)
{
    (void)user;
    fprintf(stderr, "\r%s %3.0f%%", stage, 100.0 * f);
    progress_shown = f < 1.0;
    if (f >= 1.0)
        fputc('\n', stderr);
    fflush(stderr);
}

gr_ctx *gr_cli_ctx(const char *cmd, int progress)
{
    gr_ctx *ctx;
    if (gr_ctx_create(&ctx) != GR_OK) {
        fprintf(stderr, "graft %s: out of memory\n", cmd);
        return NULL;
    }
    log_cmd = cmd;
    gr_ctx_set_log(ctx, log_stderr, NULL);
    if (progress || isatty(2))
        gr_ctx_set_progress(ctx, progress_stderr, NULL);
    return ctx;
}

int gr_cli_fail(gr_ctx *ctx, const char *cmd, int rc)
{
    const char *m = gr_ctx_message(ctx);
    if (progress_shown) { /* end the progress line first */
        fputc('\n', stderr);
        progress_shown = 0;
    }
    fprintf(stderr, "graft %s: %s\n", cmd, *m ? m : gr_strerror(rc));
    return GR_EXIT_FAIL;
}

int gr_cli_double(const char *cmd, const char *flag, const char *s, double *out)
{
    char *e;
    double x;
    errno = 0;
    x = strtod(s, &e);
    if (e == s || *e != '\0' || errno == ERANGE || !isfinite(x)) {
        fprintf(stderr, "graft %s: %s expects a number, got '%s'\n", cmd, flag, s);
        return 0;
    }
    *out = x;
    return 1;
}

int gr_cli_int(const char *cmd, const char *flag, const char *s, long *out)
{
    char *e;
    long x;
    errno = 0;
    x = strtol(s, &e, 10);
    if (e == s || *e != '\0' || errno == ERANGE) {
        fprintf(stderr, "graft %s: %s expects an integer, got '%s'\n", cmd, flag, s);
        return 0;
    }
    *out = x;
    return 1;
}

int gr_cli_flag_value(int argc, char **argv, int *i, const char *flag, const char **val, int *bad)
{
    if (strcmp(argv[*i], flag) != 0)
        return 0;
    if (*i + 1 >= argc) {
        fprintf(stderr, "graft %s: %s needs a value\n", argv[0], flag);
        *bad = 1;
        return 0;
    }
    *val = argv[++*i];
    return 1;
}
