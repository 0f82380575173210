/* harness.c - see harness.h. */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

long gr_test_npass, gr_test_nfail, gr_test_nskip;
static const char *current = "?";
static int current_failed, current_skipped;

static void report(const char *file, int line)
{
    current_failed = 1;
    fprintf(stderr, "FAIL %s (%s:%d): ", current, file, line);
}

void gr_test_fail(const char *file, int line, const char *what)
{
    report(file, line);
    fprintf(stderr, "%s\n", what);
}

void gr_test_fail_ll(const char *file, int line, const char *expr, long long a,
                     long long b)
{
    report(file, line);
    fprintf(stderr, "%s: %lld vs %lld\n", expr, a, b);
}

void gr_test_fail_d(const char *file, int line, const char *expr, double a,
                    double b, double tol)
{
    report(file, line);
    fprintf(stderr, "%s: %.17g vs %.17g (tol %g)\n", expr, a, b, tol);
}

void gr_test_fail_s(const char *file, int line, const char *expr, const char *a,
                    const char *b)
{
    report(file, line);
    fprintf(stderr, "%s: \"%s\" vs \"%s\"\n", expr, a ? a : "(null)",
            b ? b : "(null)");
}

void gr_test_skip(const char *reason)
{
    current_skipped = 1;
    fprintf(stderr, "SKIP %s: %s\n", current, reason);
}

void gr_test_run(const char *name, void (*fn)(void))
{
    current = name;
    current_failed = current_skipped = 0;
    fn();
    if (current_failed)
        gr_test_nfail++;
    else if (current_skipped)
        gr_test_nskip++;
    else
        gr_test_npass++;
}

int gr_test_quick(void)
{
    int quick = getenv("GRAFT_QUICK") != NULL;
#if defined(__SANITIZE_ADDRESS__)
    quick = 1;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
    quick = 1;
#endif
#endif
    return quick && !getenv("GRAFT_FULL");
}

int gr_test_end(const char *suite)
{
    printf("%s: %ld passed, %ld failed, %ld skipped\n", suite, gr_test_npass,
           gr_test_nfail, gr_test_nskip);
    return gr_test_nfail ? 1 : 0;
}

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

const char *gr_test_data(const char *rel)
{
    static char buf[8][4096];
    static int k;
    const char *root = getenv("GRAFT_DATA");
    char *b = buf[k++ & 7];
    if (!root || !*root)
        root = "../shared/data";
    snprintf(b, sizeof buf[0], "%s/%s", root, rel);
    return exists(b) ? b : NULL;
}

const char *gr_test_tmp(const char *name)
{
    static char buf[8][4096];
    static int k;
    char *b = buf[k++ & 7];
    const char *root = getenv("BUILD");
    char dir[2048];
    if (!root || !*root)
        root = "build";
    mkdir(root, 0777);
    snprintf(dir, sizeof dir, "%.2000s/tmp", root);
    mkdir(dir, 0777);
    snprintf(b, sizeof buf[0], "%.2040s/%.2040s", dir, name);
    return b;
}
