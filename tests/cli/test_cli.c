/* test_cli.c - end-to-end tests of the graft program on bad input: every
 * subcommand is run as a child process ("timeout 60 $BUILD/graft ...",
 * stdout and stderr captured in files) and judged by its exit code, its
 * first stderr line ("graft CMD: ..."), whether the message names the file
 * at fault, and whether a failed run left its output (or a "*.tmp.*"
 * temporary) behind.  Inputs are made by the program itself (graft shape,
 * graft convert) and then damaged: truncated, filled with garbage, NaN
 * coordinates, out-of-range indices, a flipped tetrahedron, broken STLs.
 * Each failing case has a passing twin, so a program that fails everything
 * does not pass. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "harness.h"

static char cli_bin[4096];
static char cli_dir[2048]; /* scratch inputs: $BUILD/tmp/cli */
static char cli_odir[4096]; /* outputs: $BUILD/tmp/cli/out */
static char cli_outf[4096], cli_errf[4096];
static char cli_err[16384]; /* stderr of the last run */
static int cli_have_bin, cli_have_fixtures;

/* ---- small helpers ---- */

static const char *cli_fmt(const char *fmt, ...)
{
    /* a long ring: test functions keep paths across many later calls */
    static char buf[1024][4096];
    static int k;
    char *b = buf[k++ & 1023];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(b, sizeof buf[0], fmt, ap);
    va_end(ap);
    return b;
}

static const char *cli_in(const char *name) { return cli_fmt("%s/%s", cli_dir, name); }
static const char *cli_out(const char *name) { return cli_fmt("%s/%s", cli_odir, name); }

static int cli_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

static long cli_size(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

static size_t cli_slurp(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n = 0;
    if (f) {
        n = fread(buf, 1, cap - 1, f);
        fclose(f);
    }
    buf[n] = '\0';
    return n;
}

/* Write the first n bytes of src to dst (n < 0: all of it). */
static int cli_copy(const char *src, const char *dst, long n)
{
    FILE *in = fopen(src, "rb"), *out;
    char buf[8192];
    long left = n < 0 ? -1 : n;
    size_t k;
    if (!in)
        return 0;
    if (!(out = fopen(dst, "wb"))) {
        fclose(in);
        return 0;
    }
    while (left != 0 && (k = fread(buf, 1, left < 0 || left > (long)sizeof buf
                                                  ? sizeof buf : (size_t)left, in)) > 0) {
        fwrite(buf, 1, k, out);
        if (left > 0)
            left -= (long)k;
    }
    fclose(in);
    return fclose(out) == 0;
}

static int cli_write(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    fwrite(data, 1, n, f);
    return fclose(f) == 0;
}

/* Rewrite line `lineno` (1-based) of a text file with `text`. */
static int cli_replace_line(const char *src, const char *dst, int lineno, const char *text)
{
    FILE *in = fopen(src, "rb"), *out;
    char line[4096];
    int k = 0;
    if (!in)
        return 0;
    if (!(out = fopen(dst, "wb"))) {
        fclose(in);
        return 0;
    }
    while (fgets(line, sizeof line, in)) {
        if (++k == lineno)
            fprintf(out, "%s\n", text);
        else
            fputs(line, out);
    }
    fclose(in);
    return fclose(out) == 0 && k >= lineno;
}

/* 1 if a "*.tmp.*" file is left in dir. */
static int cli_tmp_left(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int found = 0;
    if (!d)
        return 0;
    while ((e = readdir(d)) != NULL)
        if (strstr(e->d_name, ".tmp."))
            found = 1;
    closedir(d);
    return found;
}

static void cli_dirname(const char *path, char *out, size_t n)
{
    const char *s = strrchr(path, '/');
    if (!s)
        snprintf(out, n, ".");
    else
        snprintf(out, n, "%.*s", (int)(s - path), path);
}

/* Run "graft ARGS" with a 60 s limit; returns its exit code (-1 if it died
 * of a signal), stderr in cli_err, stdout in the file cli_outf. */
static int cli_run(const char *args)
{
    char cmd[16384];
    int st;
    snprintf(cmd, sizeof cmd, "timeout 60 '%s' %s >'%s' 2>'%s' </dev/null", cli_bin, args,
             cli_outf, cli_errf);
    st = system(cmd);
    cli_slurp(cli_errf, cli_err, sizeof cli_err);
    if (st == -1 || !WIFEXITED(st))
        return -1;
    return WEXITSTATUS(st);
}

static void cli_fail(const char *file, int line, const char *args, const char *what)
{
    char msg[10240];
    snprintf(msg, sizeof msg, "graft %s: %s; stderr: %.1500s", args, what, cli_err);
    gr_test_fail(file, line, msg);
}

/* Run ARGS expecting exit `want` (-1: any code from 1 to 125), a first
 * stderr line "graft CMD: ", stderr containing `needle` (if not NULL), and
 * no file `absent` (if not NULL) nor a temporary beside it afterwards. */
static void cli_expect_at(const char *file, int line, int want, const char *needle,
                          const char *absent, const char *args)
{
    char prefix[64], dir[4096], argbuf[4096];
    int rc, n;
    snprintf(argbuf, sizeof argbuf, "%s", args);
    args = argbuf;
    if (absent)
        remove(absent);
    rc = cli_run(args);
    n = (int)strcspn(args, " ");
    snprintf(prefix, sizeof prefix, "graft %.*s: ", n < 40 ? n : 40, args);
    if (rc == 124)
        cli_fail(file, line, args, "timed out (60 s)");
    else if (rc < 0)
        cli_fail(file, line, args, "killed by a signal");
    else if (want >= 0 && rc != want)
        cli_fail(file, line, args, cli_fmt("exit %d, wanted %d", rc, want));
    else if (want < 0 && (rc < 1 || rc > 125))
        cli_fail(file, line, args, cli_fmt("exit %d, wanted a failure", rc));
    /* check's exit 1 is a verdict on stdout, not an error */
    if (rc != 0 && !(rc == 1 && strncmp(args, "check ", 6) == 0) &&
        strncmp(cli_err, prefix, strlen(prefix)) != 0)
        cli_fail(file, line, args, cli_fmt("stderr does not start with '%s'", prefix));
    if (strstr(cli_err, "Sanitizer") || strstr(cli_err, "runtime error:"))
        cli_fail(file, line, args, "sanitizer report");
    if (needle && !strstr(cli_err, needle))
        cli_fail(file, line, args, cli_fmt("stderr does not mention '%s'", needle));
    if (absent) {
        if (cli_exists(absent))
            cli_fail(file, line, args, cli_fmt("output %s exists after the run", absent));
        cli_dirname(absent, dir, sizeof dir);
        if (cli_tmp_left(dir))
            cli_fail(file, line, args, cli_fmt("a *.tmp.* file is left in %s", dir));
    }
}

#define CLI_EXPECT(want, needle, absent, args) \
    cli_expect_at(__FILE__, __LINE__, want, needle, absent, args)
/* A usage error: exit 2, "graft CMD:" first, nothing written. */
#define CLI_USAGE(absent, args) CLI_EXPECT(2, NULL, absent, args)

/* A run that must succeed (fixtures and passing twins). */
static int cli_ok_at(const char *file, int line, const char *args)
{
    char argbuf[4096];
    int rc;
    snprintf(argbuf, sizeof argbuf, "%s", args);
    args = argbuf;
    rc = cli_run(args);
    if (rc != 0)
        cli_fail(file, line, args, cli_fmt("exit %d, wanted 0", rc));
    else if (strstr(cli_err, "Sanitizer") || strstr(cli_err, "runtime error:"))
        cli_fail(file, line, args, "sanitizer report");
    return rc == 0;
}
#define CLI_OK(args) cli_ok_at(__FILE__, __LINE__, args)

/* ---- a tiny strict JSON reader: is stdout one object with "valid"? ---- */

typedef struct cli_json {
    const char *p;
    int depth, valid_key; /* valid_key: 0 none, 1 true, 2 false */
} cli_json;

static void cli_json_ws(cli_json *j)
{
    while (*j->p == ' ' || *j->p == '\n' || *j->p == '\t' || *j->p == '\r')
        j->p++;
}

static int cli_json_string(cli_json *j, char *key, size_t n)
{
    size_t k = 0;
    if (*j->p != '"')
        return 0;
    for (j->p++; *j->p != '"'; j->p++) {
        if ((unsigned char)*j->p < 0x20)
            return 0;
        if (*j->p == '\\') {
            j->p++;
            if (!*j->p || !strchr("\"\\/bfnrtu", *j->p))
                return 0;
        }
        if (key && k + 1 < n)
            key[k++] = *j->p;
    }
    if (key)
        key[k] = '\0';
    j->p++;
    return 1;
}

static int cli_json_value(cli_json *j, int is_valid_value);

static int cli_json_number(cli_json *j)
{
    char *e;
    if (!(*j->p == '-' || (*j->p >= '0' && *j->p <= '9')))
        return 0;
    strtod(j->p, &e);
    j->p = e;
    return 1;
}

static int cli_json_value(cli_json *j, int is_valid_value)
{
    cli_json_ws(j);
    if (*j->p == '{' || *j->p == '[') {
        int obj = *j->p == '{', first = 1;
        char close = obj ? '}' : ']';
        j->p++;
        j->depth++;
        for (;;) {
            char key[64];
            cli_json_ws(j);
            if (*j->p == close && first)
                break;
            if (obj) {
                if (!cli_json_string(j, key, sizeof key))
                    return 0;
                cli_json_ws(j);
                if (*j->p++ != ':')
                    return 0;
            }
            if (!cli_json_value(j, obj && j->depth == 1 && strcmp(key, "valid") == 0))
                return 0;
            cli_json_ws(j);
            first = 0;
            if (*j->p == ',') {
                j->p++;
                continue;
            }
            if (*j->p != close)
                return 0;
            break;
        }
        j->p++;
        j->depth--;
        return 1;
    }
    if (*j->p == '"')
        return cli_json_string(j, NULL, 0);
    if (strncmp(j->p, "true", 4) == 0 || strncmp(j->p, "false", 5) == 0) {
        if (is_valid_value)
            j->valid_key = *j->p == 't' ? 1 : 2;
        j->p += *j->p == 't' ? 4 : 5;
        return 1;
    }
    if (strncmp(j->p, "null", 4) == 0) {
        j->p += 4;
        return 1;
    }
    return cli_json_number(j);
}

/* 1 valid:true, 2 valid:false, 0 not one JSON object with a boolean "valid". */
static int cli_json_verdict(const char *text)
{
    cli_json j;
    j.p = text;
    j.depth = 0;
    j.valid_key = 0;
    cli_json_ws(&j);
    if (*j.p != '{' || !cli_json_value(&j, 0))
        return 0;
    cli_json_ws(&j);
    return *j.p ? 0 : j.valid_key;
}

/* ---- STL by hand ---- */

typedef struct cli_tri {
    double v[3][3];
} cli_tri;

static int cli_stl(const char *path, const cli_tri *t, int n)
{
    FILE *f = fopen(path, "w");
    int i, k;
    if (!f)
        return 0;
    fprintf(f, "solid t\n");
    for (i = 0; i < n; i++) {
        fprintf(f, " facet normal 0 0 0\n  outer loop\n");
        for (k = 0; k < 3; k++)
            fprintf(f, "   vertex %.17g %.17g %.17g\n", t[i].v[k][0], t[i].v[k][1],
                    t[i].v[k][2]);
        fprintf(f, "  endloop\n endfacet\n");
    }
    fprintf(f, "endsolid t\n");
    return fclose(f) == 0;
}

#define CLI_A {0, 0, 0}
#define CLI_B {1, 0, 0}
#define CLI_C {0, 1, 0}
#define CLI_D {0, 0, 1}
#define CLI_M {0.5, 0.5, 0}

/* ---- fixtures ---- */

static const char *const cli_formats[] = {"stl", "bstl", "ugrid", "b8.ugrid", "su2", "msh",
                                          "vtk", "vtu"};
#define CLI_NFMT ((int)(sizeof cli_formats / sizeof cli_formats[0]))

/* The valid file of a format: "good.<ext>" (binary STL: "goodb.stl"). */
static const char *cli_good(int f)
{
    return f == 1 ? cli_in("goodb.stl") : cli_in(cli_fmt("good.%s", cli_formats[f]));
}
static const char *cli_ext(int f) { return f == 1 ? "stl" : cli_formats[f]; }

static void test_setup(void)
{
    const char *build = getenv("BUILD");
    const char *src = "data/box-tets.ugrid";
    static const cli_tri tet[4] = {{{CLI_A, CLI_C, CLI_B}}, {{CLI_A, CLI_B, CLI_D}},
                                   {{CLI_A, CLI_D, CLI_C}}, {{CLI_B, CLI_C, CLI_D}}};
    cli_tri t[6];
    int f;
    if (!build || !*build)
        build = "build";
    snprintf(cli_bin, sizeof cli_bin, "%.2000s/graft", build);
    snprintf(cli_dir, sizeof cli_dir, "%.2000s", gr_test_tmp("cli"));
    mkdir(cli_dir, 0777);
    snprintf(cli_odir, sizeof cli_odir, "%s/out", cli_dir);
    mkdir(cli_odir, 0777);
    snprintf(cli_outf, sizeof cli_outf, "%s/stdout.txt", cli_dir);
    snprintf(cli_errf, sizeof cli_errf, "%s/stderr.txt", cli_dir);
    cli_have_bin = access(cli_bin, X_OK) == 0;
    if (!cli_have_bin) {
        gr_test_fail(__FILE__, __LINE__, cli_fmt("%s is not built", cli_bin));
        return;
    }
    if (!cli_exists(src)) {
        gr_test_fail(__FILE__, __LINE__, "data/box-tets.ugrid missing (run from the top)");
        return;
    }
    GR_CHECK(cli_copy(src, cli_in("good.ugrid"), -1));
    /* the program writes every other fixture: a broken writer shows here */
    GR_CHECK(CLI_OK(cli_fmt("shape box --n 4 --ascii -o %s", cli_in("good.stl"))));
    GR_CHECK(CLI_OK(cli_fmt("shape box --n 4 --binary -o %s", cli_in("goodb.stl"))));
    for (f = 3; f < CLI_NFMT; f++)
        GR_CHECK(CLI_OK(cli_fmt("convert %s %s", src, cli_good(f))));
    for (f = 0; f < CLI_NFMT; f++)
        GR_CHECK(cli_size(cli_good(f)) > 200);
    GR_CHECK(cli_stl(cli_in("tet.stl"), tet, 4));
    /* one facet flipped: three edges run the same way twice */
    memcpy(t, tet, sizeof tet);
    memcpy(t[0].v[1], tet[0].v[2], sizeof t[0].v[1]);
    memcpy(t[0].v[2], tet[0].v[1], sizeof t[0].v[2]);
    GR_CHECK(cli_stl(cli_in("flip.stl"), t, 4));
    /* face ABC kept, face BCD split at M on BC, and the needle B C M (zero
     * area) closes the crack: closed, consistently oriented, degenerate */
    {
        static const cli_tri z[6] = {{{CLI_A, CLI_C, CLI_B}}, {{CLI_A, CLI_B, CLI_D}},
                                     {{CLI_A, CLI_D, CLI_C}}, {{CLI_B, CLI_M, CLI_D}},
                                     {{CLI_M, CLI_C, CLI_D}}, {{CLI_B, CLI_C, CLI_M}}};
        GR_CHECK(cli_stl(cli_in("zero.stl"), z, 6));
    }
    /* a fin on edge AB: three facets on one edge */
    memcpy(t, tet, sizeof tet);
    {
        static const cli_tri fin = {{CLI_A, CLI_B, {0.5, -1, 0.3}}};
        t[4] = fin;
    }
    GR_CHECK(cli_stl(cli_in("nonmanifold.stl"), t, 5));
    cli_have_fixtures = 1;
    for (f = 0; f < CLI_NFMT; f++)
        cli_have_fixtures &= cli_size(cli_good(f)) > 200;
    cli_have_fixtures &= cli_size(cli_in("nonmanifold.stl")) > 0;
}

#define CLI_NEED()                                  \
    do {                                            \
        if (!cli_have_fixtures) {                   \
            gr_test_skip("fixtures not made");      \
            return;                                 \
        }                                           \
    } while (0)

/* ---- bad usage: exit 2, "graft CMD:" on stderr, nothing written ---- */

static void test_usage_convert(void)
{
    const char *in = cli_good(2), *o = cli_out("u.su2");
    CLI_NEED();
    CLI_USAGE(NULL, "convert");
    CLI_USAGE(NULL, cli_fmt("convert %s", in));
    CLI_USAGE(o, cli_fmt("convert %s %s --bogus", in, o));
    CLI_USAGE(o, cli_fmt("convert --bogus %s %s", in, o));
    CLI_USAGE(o, cli_fmt("convert %s %s --msh", in, o));
    CLI_USAGE(cli_out("u.msh"), cli_fmt("convert %s %s --msh abc", in, cli_out("u.msh")));
    CLI_USAGE(cli_out("u.msh"), cli_fmt("convert %s %s --msh 3", in, cli_out("u.msh")));
    CLI_USAGE(o, cli_fmt("convert %s %s extra", in, o));
    CLI_EXPECT(0, NULL, NULL, "convert --help");
    GR_CHECK(CLI_OK(cli_fmt("convert %s %s", in, o)) && cli_exists(o));
}

static void test_usage_check(void)
{
    const char *in = cli_good(2);
    CLI_NEED();
    CLI_USAGE(NULL, "check");
    CLI_USAGE(NULL, cli_fmt("check %s --bogus", in));
    CLI_USAGE(NULL, cli_fmt("check %s --threads", in));
    CLI_USAGE(NULL, cli_fmt("check %s --threads abc", in));
    CLI_USAGE(NULL, cli_fmt("check %s --threads 2x", in));
    CLI_USAGE(NULL, cli_fmt("check %s --threads 0", in));
    CLI_USAGE(NULL, cli_fmt("check %s %s", in, in));
    CLI_EXPECT(0, NULL, NULL, "check --help");
}

static void test_usage_stretch(void)
{
    CLI_NEED();
    CLI_USAGE(NULL, "stretch");
    CLI_USAGE(NULL, "stretch --bogus");
    CLI_USAGE(NULL, "stretch --length");
    CLI_USAGE(NULL, "stretch --length 1 --nodes");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 10 --s0");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 10");
    CLI_USAGE(NULL, "stretch --nodes 10 --s0 0.1");
    CLI_USAGE(NULL, "stretch --length abc --nodes 10 --s0 0.1");
    CLI_USAGE(NULL, "stretch --length 1 --nodes ten --s0 0.1");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 3.5 --s0 0.1");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 10 --s0 0.1x");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 10 --s0 nan");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 10 --s0 inf");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 10 --s1 ''");
    CLI_USAGE(NULL, "stretch --length 1 --nodes 99999999999999999999 --s0 0.1");
    CLI_EXPECT(0, NULL, NULL, "stretch --help");
}

static void test_usage_shape(void)
{
    const char *o = cli_out("u.stl");
    CLI_NEED();
    CLI_USAGE(NULL, "shape");
    CLI_USAGE(NULL, "shape box");
    CLI_USAGE(NULL, cli_fmt("shape -o %s", o));
    CLI_USAGE(NULL, "shape box -o");
    CLI_USAGE(o, cli_fmt("shape box -o %s --bogus", o));
    CLI_USAGE(o, cli_fmt("shape bogus -o %s", o));
    CLI_USAGE(o, cli_fmt("shape box sphere -o %s", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --size", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --size abc", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --size -1", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --n", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --n abc", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --n 0", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --length nan", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --at 1,2", o));
    CLI_USAGE(o, cli_fmt("shape box -o %s --at 1,2,z", o));
    CLI_USAGE(o, cli_fmt("shape naca -o %s --naca 12", o));
    CLI_USAGE(o, cli_fmt("shape naca -o %s --naca", o));
    CLI_EXPECT(0, NULL, NULL, "shape --help");
    GR_CHECK(CLI_OK(cli_fmt("shape box --n 2 -o %s", o)) && cli_exists(o));
}

static void test_usage_surf(void)
{
    const char *in = cli_in("tet.stl"), *o = cli_out("u.stl");
    CLI_NEED();
    CLI_USAGE(NULL, "surf");
    CLI_USAGE(NULL, cli_fmt("surf %s", in));
    CLI_USAGE(NULL, cli_fmt("surf -o %s", o));
    CLI_USAGE(NULL, cli_fmt("surf %s -o", in));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --bogus", in, o));
    CLI_USAGE(o, cli_fmt("surf %s %s -o %s", in, in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --size", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --size abc", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --size -1", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --size 0", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --feature-angle x", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --curvature", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --gradation 1..2", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --min-size nan", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --iterations 0", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --iterations 1.5", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --merge-tol 0", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --box 1,2", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --box 0,0,0,1,1,1,0", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --ridges", in, o));
    CLI_USAGE(o, cli_fmt("surf %s -o %s --original", in, o));
    CLI_EXPECT(0, NULL, NULL, "surf --help");
    /* the debug log only with graft --verbose (or -v) */
    CLI_EXPECT(0, NULL, NULL, cli_fmt("surf %s -o %s --size 0.3", in, o));
    GR_CHECK(strstr(cli_err, "debug:") == NULL);
    CLI_EXPECT(0, "graft surf: debug: surf", NULL, cli_fmt("--verbose surf %s -o %s --size 0.3", in, o));
    CLI_EXPECT(0, "graft surf: debug: surf", NULL, cli_fmt("-v surf %s -o %s --size 0.3", in, o));
}

/* ---- unreadable input: non-zero, the file named, nothing written ---- */

/* The program's readers on `path`: convert, check, and surf on STL files. */
static void cli_bad_input_at(const char *file, int line, const char *path)
{
    const char *o1 = cli_out("r.vtk"), *o2 = cli_out("r.stl");
    cli_expect_at(file, line, -1, path, o1, cli_fmt("convert %s %s", path, o1));
    cli_expect_at(file, line, 2, path, NULL, cli_fmt("check %s", path));
    /* surf reads through the same gr_mesh_read: its STL inputs suffice
     * (and keep the run short under the sanitizers) */
    if (strstr(path, ".stl"))
        cli_expect_at(file, line, -1, path, o2,
                      cli_fmt("surf %s -o %s --size 0.3", path, o2));
}
#define CLI_BAD_INPUT(path) cli_bad_input_at(__FILE__, __LINE__, path)

static void test_input_missing_dir_empty(void)
{
    int f;
    CLI_NEED();
    CLI_BAD_INPUT(cli_in("missing.ugrid"));
    CLI_BAD_INPUT(cli_in("missing.stl"));
    mkdir(cli_in("adir.stl"), 0777);
    mkdir(cli_in("adir.ugrid"), 0777);
    CLI_BAD_INPUT(cli_in("adir.stl"));
    CLI_BAD_INPUT(cli_in("adir.ugrid"));
    for (f = 0; f < CLI_NFMT; f++) {
        const char *p;
        if (f == 1)
            continue;
        p = cli_in(cli_fmt("empty.%s", cli_formats[f]));
        GR_CHECK(cli_write(p, "", 0));
        CLI_BAD_INPUT(p);
    }
    GR_CHECK(cli_write(cli_in("x.xyz"), "1 2 3\n", 6));
    CLI_BAD_INPUT(cli_in("x.xyz"));
}

static void test_input_truncated(void)
{
    int f, k;
    CLI_NEED();
    for (f = 0; f < CLI_NFMT; f++) {
        long n = cli_size(cli_good(f));
        /* cuts off solid, section and line boundaries (a multi-solid ASCII
         * STL cut right after an endsolid is a valid smaller file) */
        long cut[3];
        cut[0] = n / 2 + 13;
        cut[1] = n / 3 + 13;
        cut[2] = n - 20;
        for (k = 0; k < 3; k++) {
            const char *p = cli_in(cli_fmt("cut%d%s.%s", k, f == 1 ? "b" : "", cli_ext(f)));
            GR_CHECK(cli_copy(cli_good(f), p, cut[k]));
            CLI_BAD_INPUT(p);
        }
    }
}

static void test_input_garbage(void)
{
    unsigned char junk[4096];
    unsigned long s = 12345;
    size_t i;
    int f;
    CLI_NEED();
    for (i = 0; i < sizeof junk; i++) {
        s = s * 6364136223846793005UL + 1442695040888963407UL;
        junk[i] = (unsigned char)(s >> 33);
    }
    for (f = 0; f < CLI_NFMT; f++) {
        const char *p;
        if (f == 1)
            continue;
        p = cli_in(cli_fmt("junk.%s", cli_formats[f]));
        GR_CHECK(cli_write(p, junk, sizeof junk));
        CLI_BAD_INPUT(p);
    }
    /* garbage after a valid start: a header that promises more than follows */
    GR_CHECK(cli_copy(cli_good(2), cli_in("head.ugrid"), 40));
    {
        FILE *fp = fopen(cli_in("head.ugrid"), "ab");
        if (fp) {
            fwrite(junk, 1, 500, fp);
            fclose(fp);
        }
    }
    CLI_BAD_INPUT(cli_in("head.ugrid"));
}

static void test_input_nan_and_indices(void)
{
    const char *ug = cli_good(2);
    /* box-tets.ugrid: header, 140 nodes (lines 2..141), 216 triangles
     * (142..357), 216 tags (358..573), 432 tetrahedra (574..1005) */
    static const struct {
        const char *name;
        int line;
        const char *text;
    } cases[] = {
        {"nan-node.ugrid", 3, "nan 0 0"},
        {"inf-node.ugrid", 4, "0.5 inf 0"},
        {"tri-high.ugrid", 142, "9999 2 9"},
        {"tri-zero.ugrid", 142, "0 2 9"},
        {"tri-neg.ugrid", 143, "-1 2 9"},
        {"tet-high.ugrid", 574, "1 141 9 44"},
        {"tet-neg.ugrid", 575, "1 -3 9 44"},
        {"tet-huge.ugrid", 576, "1 2 9 99999999999999999999"},
        {"count-neg.ugrid", 1, "-140 216 0 432 0 0 0"},
        {"count-big.ugrid", 1, "2000000000 216 0 432 0 0 0"},
    };
    size_t i;
    static char stl[200000], out[200100];
    char *v;
    CLI_NEED();
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *p = cli_in(cases[i].name);
        GR_CHECK(cli_replace_line(ug, p, cases[i].line, cases[i].text));
        CLI_BAD_INPUT(p);
    }
    /* an ASCII STL with one NaN vertex coordinate */
    cli_slurp(cli_good(0), stl, sizeof stl);
    v = strstr(stl, "vertex ");
    GR_CHECK(v != NULL);
    if (v) {
        char *nl = strchr(v, '\n');
        snprintf(out, sizeof out, "%.*svertex nan 0 0%s", (int)(v - stl), stl, nl ? nl : "");
        GR_CHECK(cli_write(cli_in("nan.stl"), out, strlen(out)));
        CLI_BAD_INPUT(cli_in("nan.stl"));
    }
    /* the undamaged twins read */
    GR_CHECK(CLI_OK(cli_fmt("convert %s %s", ug, cli_out("twin.vtk"))));
    GR_CHECK(CLI_OK(cli_fmt("convert %s %s", cli_good(0), cli_out("twin.vtk"))));
}

/* ---- no partial output when the output cannot be written ---- */

static void test_output_unwritable(void)
{
    const char *ug = cli_good(2), *stl = cli_in("tet.stl");
    const char *nodir = cli_out("nodir/x.su2"), *isdir = cli_out("isdir.su2");
    const char *b8 = cli_out("m.b8.ugrid"), *mapbc = cli_out("m.mapbc");
    CLI_NEED();
    CLI_EXPECT(1, nodir, nodir, cli_fmt("convert %s %s", ug, nodir));
    CLI_EXPECT(1, "nodir/x.stl", cli_out("nodir/x.stl"),
               cli_fmt("shape box -o %s", cli_out("nodir/x.stl")));
    /* surf and mesh find a bad -o before they mesh: exit 2, naming it */
    CLI_EXPECT(2, "nodir/x.stl", cli_out("nodir/x.stl"),
               cli_fmt("surf %s -o %s --size 0.3", stl, cli_out("nodir/x.stl")));
    CLI_EXPECT(2, "nodir/x.msh", cli_out("nodir/x.msh"),
               cli_fmt("mesh %s -o %s --first_height 0.01 --layers 1", stl,
                       cli_out("nodir/x.msh")));
    CLI_EXPECT(2, "x.abc", cli_out("x.abc"),
               cli_fmt("mesh %s -o %s --first_height 0.01 --layers 1", stl, cli_out("x.abc")));
    CLI_EXPECT(2, "x.abc", cli_out("x.abc"),
               cli_fmt("surf %s -o %s --size 0.3", stl, cli_out("x.abc")));
    GR_CHECK(!cli_tmp_left(cli_odir));
    /* the output path is a directory: still one, no temporary left */
    mkdir(isdir, 0777);
    CLI_EXPECT(1, isdir, NULL, cli_fmt("convert %s %s", ug, isdir));
    GR_CHECK(cli_exists(isdir) && !cli_tmp_left(cli_odir));
    mkdir(cli_out("isdir.stl"), 0777);
    CLI_EXPECT(1, "isdir.stl", NULL, cli_fmt("shape box -o %s", cli_out("isdir.stl")));
    CLI_EXPECT(1, "isdir.stl", NULL,
               cli_fmt("surf %s -o %s --size 0.3", stl, cli_out("isdir.stl")));
    GR_CHECK(!cli_tmp_left(cli_odir));
    /* a UGRID whose .mapbc cannot be written is not left alone */
    remove(mapbc); /* the twin below left a file here last run */
    mkdir(mapbc, 0777);
    CLI_EXPECT(1, "m.mapbc", b8, cli_fmt("convert %s %s", ug, b8));
    rmdir(mapbc);
    GR_CHECK(CLI_OK(cli_fmt("convert %s %s", ug, b8)) && cli_exists(b8) && cli_exists(mapbc));
    /* an unknown output extension writes nothing */
    CLI_EXPECT(-1, "x.abc", cli_out("x.abc"), cli_fmt("convert %s %s", ug, cli_out("x.abc")));
    CLI_EXPECT(-1, "x.abc", cli_out("x.abc"), cli_fmt("shape box -o %s", cli_out("x.abc")));
}

static void test_output_readonly_dir(void)
{
    const char *ro = cli_out("ro"), *probe = cli_out("ro/probe");
    FILE *f;
    CLI_NEED();
    mkdir(ro, 0777);
    chmod(ro, 0555);
    f = fopen(probe, "w");
    if (f) { /* root: permissions do not stop writes */
        fclose(f);
        remove(probe);
        chmod(ro, 0777);
        gr_test_skip("a read-only directory is writable here (running as root)");
        return;
    }
    CLI_EXPECT(1, "ro/x.su2", cli_out("ro/x.su2"),
               cli_fmt("convert %s %s", cli_good(2), cli_out("ro/x.su2")));
    CLI_EXPECT(1, "ro/x.stl", cli_out("ro/x.stl"),
               cli_fmt("shape box -o %s", cli_out("ro/x.stl")));
    CLI_EXPECT(2, "ro/y.stl", cli_out("ro/y.stl"),
               cli_fmt("surf %s -o %s --size 0.3", cli_in("tet.stl"), cli_out("ro/y.stl")));
    chmod(ro, 0777);
}

/* ---- graft check: 0 valid, 1 invalid, 2 unreadable; --json ---- */

static void test_check_exit_codes(void)
{
    const char *ug = cli_good(2), *flip = cli_in("flipped.ugrid");
    char out[65536];
    CLI_NEED();
    /* line 574 is the first tetrahedron "1 2 9 44": swap two nodes */
    GR_CHECK(cli_replace_line(ug, flip, 574, "2 1 9 44"));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", ug));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s --quiet", ug));
    CLI_EXPECT(1, NULL, NULL, cli_fmt("check %s", flip));
    CLI_EXPECT(1, NULL, NULL, cli_fmt("check %s --quiet --threads 1", flip));
    CLI_EXPECT(2, cli_in("missing.ugrid"), NULL, cli_fmt("check %s", cli_in("missing.ugrid")));
    CLI_EXPECT(2, cli_in("cut0.ugrid"), NULL, cli_fmt("check %s --json", cli_in("cut0.ugrid")));
    /* the same mesh in every format checks valid */
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", cli_good(3)));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", cli_good(4)));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", cli_good(5)));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", cli_good(6)));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", cli_good(7)));
    /* surfaces: the tet is closed, the broken STLs are not valid */
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", cli_in("tet.stl")));
    CLI_EXPECT(1, NULL, NULL, cli_fmt("check %s", cli_in("flip.stl")));
    CLI_EXPECT(1, NULL, NULL, cli_fmt("check %s", cli_in("zero.stl")));
    CLI_EXPECT(1, NULL, NULL, cli_fmt("check %s", cli_in("nonmanifold.stl")));
    /* a file without elements or faces is no mesh */
    GR_CHECK(cli_write(cli_in("empty.stl"), "solid e\nendsolid e\n", 19));
    CLI_EXPECT(1, "empty: no elements and no faces", NULL, cli_fmt("check %s", cli_in("empty.stl")));

    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s --json", ug));
    cli_slurp(cli_outf, out, sizeof out);
    GR_CHECK_EQ(cli_json_verdict(out), 1);
    CLI_EXPECT(1, NULL, NULL, cli_fmt("check %s --json", flip));
    cli_slurp(cli_outf, out, sizeof out);
    GR_CHECK_EQ(cli_json_verdict(out), 2);
    GR_CHECK(strstr(out, "\"worst\":[{\"what\":\"tetrahedron\"") != NULL);
    GR_CHECK(strstr(out, "\"dihedral_outside_10_160\":") != NULL);
    /* the angles table, and the worst elements with --worst only */
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", ug));
    cli_slurp(cli_outf, out, sizeof out);
    GR_CHECK(strstr(out, "outside [10, 160]") != NULL);
    GR_CHECK(strstr(out, "worst-shaped elements") == NULL);
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s --worst", ug));
    cli_slurp(cli_outf, out, sizeof out);
    GR_CHECK(strstr(out, "worst-shaped elements\n  tetrahedron ") != NULL);
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s --json --no-quality", ug));
    cli_slurp(cli_outf, out, sizeof out);
    GR_CHECK_EQ(cli_json_verdict(out), 1);
    CLI_EXPECT(1, NULL, NULL, cli_fmt("check %s --json", cli_in("flip.stl")));
    cli_slurp(cli_outf, out, sizeof out);
    GR_CHECK_EQ(cli_json_verdict(out), 2);
    /* the reader itself rejects what it must */
    GR_CHECK_EQ(cli_json_verdict("{\"valid\":true}"), 1);
    GR_CHECK_EQ(cli_json_verdict("{\"valid\":true}{}"), 0);
    GR_CHECK_EQ(cli_json_verdict("{\"valid\":true"), 0);
    GR_CHECK_EQ(cli_json_verdict("{\"a\":{\"valid\":true}}"), 0);
    GR_CHECK_EQ(cli_json_verdict("{\"valid\":1}"), 0);
    GR_CHECK_EQ(cli_json_verdict("{\"x\":[1,2,],\"valid\":false}"), 0);
}

/* ---- graft surf on bad geometry ---- */

static void test_surf_bad_geometry(void)
{
    const char *o = cli_out("s.stl");
    CLI_NEED();
    CLI_EXPECT(-1, "larger than the model", o,
               cli_fmt("surf %s -o %s --size 100", cli_in("tet.stl"), o));
    CLI_EXPECT(-1, "orientation", o, cli_fmt("surf %s -o %s --size 0.3", cli_in("flip.stl"), o));
    CLI_EXPECT(-1, "flip.stl", o, cli_fmt("surf %s -o %s --size 0.3", cli_in("flip.stl"), o));
    CLI_EXPECT(-1, "zero-area", o, cli_fmt("surf %s -o %s --size 0.3", cli_in("zero.stl"), o));
    CLI_EXPECT(-1, "zero.stl", o, cli_fmt("surf %s -o %s --size 0.3", cli_in("zero.stl"), o));
    CLI_EXPECT(-1, "non-manifold", o,
               cli_fmt("surf %s -o %s --size 0.3", cli_in("nonmanifold.stl"), o));
    CLI_EXPECT(-1, "nonmanifold.stl", o,
               cli_fmt("surf %s -o %s --size 0.3", cli_in("nonmanifold.stl"), o));
    /* the sound twin meshes */
    GR_CHECK(CLI_OK(cli_fmt("surf %s -o %s --size 0.3", cli_in("tet.stl"), o)));
    GR_CHECK(cli_exists(o) && !cli_tmp_left(cli_odir));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", o));
}

/* ---- graft mesh: usage, parameter files, bad geometry, a sound twin ---- */

static void test_usage_mesh(void)
{
    const char *in = cli_in("tet.stl"), *o = cli_out("m.ugrid"), *e = cli_in("bad-e.txt");
    CLI_NEED();
    GR_CHECK(cli_write(e, "first_height = 1e-3\nlayers = 3\nwall_spacing = 2\n", 46));
    CLI_USAGE(NULL, "mesh");
    CLI_USAGE(NULL, cli_fmt("mesh %s", in));
    CLI_USAGE(o, cli_fmt("mesh %s -o %s --bogus 1", in, o));
    CLI_USAGE(o, cli_fmt("mesh %s %s -o %s", in, in, o));
    CLI_USAGE(o, cli_fmt("mesh %s -o %s --layers", in, o));
    CLI_EXPECT(2, "--layers", o, cli_fmt("mesh %s -o %s --first_height 1e-3 --layers 2.5", in, o));
    CLI_EXPECT(2, "--first_height", o, cli_fmt("mesh %s -o %s --first_height abc", in, o));
    CLI_EXPECT(2, "--farfield", o, cli_fmt("mesh %s -o %s --first_height 1e-3 --farfield 1,2", in, o));
    CLI_EXPECT(2, "--symmetry", o, cli_fmt("mesh %s -o %s --first_height 1e-3 --symmetry w=0", in, o));
    CLI_EXPECT(2, "bad-e.txt:3: unknown key 'wall_spacing'", o,
               cli_fmt("mesh %s -o %s --params %s", in, o, e));
    CLI_EXPECT(2, "no-such-e.txt", o, cli_fmt("mesh %s -o %s --params %s", in, o,
                                               cli_in("no-such-e.txt")));
    /* values that do not go together: found before any work, the file named
     * when they came from it */
    GR_CHECK(cli_write(e, "first_height = 0.5\nsurface_size = 0.2\nlayers = 3\n", 49));
    CLI_EXPECT(1, "bad-e.txt: first_height 0.5 is not below the surface size 0.2", o,
               cli_fmt("mesh %s -o %s --params %s", in, o, e));
    CLI_EXPECT(1, "first_height 0.5 is not below", o,
               cli_fmt("mesh %s -o %s --first_height 0.5 --surface_size 0.2 --layers 2", in, o));
    CLI_EXPECT(0, NULL, NULL, "mesh --help");
}

static void test_mesh_bad_geometry(void)
{
    static const cli_tri open3[3] = {{{CLI_A, CLI_C, CLI_B}}, {{CLI_A, CLI_B, CLI_D}},
                                     {{CLI_A, CLI_D, CLI_C}}};
    const char *o = cli_out("m.ugrid"), *op = cli_in("open3.stl");
    CLI_NEED();
    GR_CHECK(cli_stl(op, open3, 3));
    CLI_EXPECT(1, "open wall surface", o,
               cli_fmt("mesh %s -o %s --first_height 1e-3 --surface_size 0.3", op, o));
    CLI_EXPECT(1, "open3.stl", o,
               cli_fmt("mesh %s -o %s --first_height 1e-3 --surface_size 0.3", op, o));
    CLI_EXPECT(1, "not on the symmetry plane", o,
               cli_fmt("mesh %s -o %s --first_height 1e-3 --surface_size 0.3 --symmetry z=-1",
                       op, o));
    /* a closed wall touching the symmetry plane (tet.stl's face z = 0) */
    CLI_EXPECT(1, "touches the symmetry plane z = 0", o,
               cli_fmt("mesh %s -o %s --first_height 1e-3 --surface_size 0.3 --symmetry z=0",
                       cli_in("tet.stl"), o));
    CLI_EXPECT(1, "first_height", o,
               cli_fmt("mesh %s -o %s --first_height 0.5 --surface_size 0.3", cli_in("tet.stl"),
                       o));
    CLI_EXPECT(1, "first_height is required", o,
               cli_fmt("mesh %s -o %s --surface_size 0.3", cli_in("tet.stl"), o));
    CLI_EXPECT(-1, "orientation", o,
               cli_fmt("mesh %s -o %s --first_height 1e-3", cli_in("flip.stl"), o));
    CLI_EXPECT(-1, "non-manifold", o,
               cli_fmt("mesh %s -o %s --first_height 1e-3", cli_in("nonmanifold.stl"), o));
}

/* A sphere meshes; its report reads back as a parameter file. */
static void test_mesh_sound(void)
{
    const char *g = cli_out("sphere.stl"), *o = cli_out("sphere.ugrid"),
               *r = cli_out("sphere.ugrid.report"), *o2 = cli_out("sphere2.vtu");
    CLI_NEED();
    GR_CHECK(CLI_OK(cli_fmt("shape sphere --size 0.3 -o %s", g)));
    remove(r);
    GR_CHECK(CLI_OK(cli_fmt("mesh %s -o %s --first_height 2e-3 --layers 3 --surface_size 0.3 "
                            "--farfield 0.75 --gradation 1.5", g, o)));
    GR_CHECK(cli_exists(o) && cli_exists(r) && !cli_tmp_left(cli_odir));
    GR_CHECK(strstr(cli_err, "graft mesh: layers") != NULL);
    GR_CHECK(strstr(cli_err, "graft mesh: tetrahedra") != NULL);
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", o));
    GR_CHECK(CLI_OK(cli_fmt("mesh %s -o %s --params %s", g, o2, r)));
    CLI_EXPECT(0, NULL, NULL, cli_fmt("check %s", o2));
}

/* ---- graft stretch: impossible requests are usage errors ---- */

static void test_stretch_impossible(void)
{
    static const char *const bad[] = {
        "--length 1 --nodes 10 --s0 2",
        "--length 1 --nodes 10 --s1 1.5",
        "--length 1 --nodes 10 --s0 0.5 --s1 0.5",
        "--length 1 --nodes 100 --s0 0.9 --s1 0.9",
        "--length 1 --nodes 2 --s0 0.5",
        "--length 1 --nodes 3 --s0 0.2 --s1 0.2",
        "--length 1 --nodes 10 --s0 1",
        "--length 1 --nodes 3 --s0 1e-300",
        "--length 1 --nodes 1 --s0 0.1",
        "--length 1 --nodes -5 --s0 0.1",
        "--length 0 --nodes 10 --s0 0.1",
        "--length -1 --nodes 10 --s0 0.1",
        "--length 1 --nodes 10 --s0 0",
        "--length 1 --nodes 10 --s0 -0.1",
        "--length 1 --nodes 10 --s0 1e400",
    };
    size_t i;
    char out[4096];
    CLI_NEED();
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CLI_USAGE(NULL, cli_fmt("stretch %s", bad[i]));
        GR_CHECK_EQ(cli_slurp(cli_outf, out, sizeof out), 0); /* nothing printed */
    }
    /* a possible one prints N increasing positions from 0 to L */
    if (CLI_OK("stretch --length 2 --nodes 20 --s0 0.01 --s1 0.3")) {
        char buf[8192], *p = buf, *e;
        double prev = -1.0, x = 0.0;
        int n = 0;
        cli_slurp(cli_outf, buf, sizeof buf);
        for (;;) {
            x = strtod(p, &e);
            if (e == p)
                break;
            GR_CHECK(x > prev);
            prev = x;
            p = e;
            n++;
        }
        GR_CHECK_EQ(n, 20);
        GR_CHECK_NEAR(prev, 2.0, 1e-12);
    }
}

int main(void)
{
    GR_RUN(test_setup);
    GR_RUN(test_usage_convert);
    GR_RUN(test_usage_check);
    GR_RUN(test_usage_stretch);
    GR_RUN(test_usage_shape);
    GR_RUN(test_usage_surf);
    GR_RUN(test_input_missing_dir_empty);
    GR_RUN(test_input_truncated);
    GR_RUN(test_input_garbage);
    GR_RUN(test_input_nan_and_indices);
    GR_RUN(test_output_unwritable);
    GR_RUN(test_output_readonly_dir);
    GR_RUN(test_check_exit_codes);
    GR_RUN(test_usage_mesh);
    GR_RUN(test_mesh_bad_geometry);
    GR_RUN(test_mesh_sound);
    GR_RUN(test_surf_bad_geometry);
    GR_RUN(test_stretch_impossible);
    return gr_test_end("test_cli");
}
