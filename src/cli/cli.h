/* cli.h - the graft command line: one function per subcommand, and the
 * small helpers they share (context with stderr logging, flag parsing). */
#ifndef GR_CLI_CLI_H
#define GR_CLI_CLI_H

#include "graft.h"

/* Exit codes of every subcommand. */
enum { GR_EXIT_OK = 0, GR_EXIT_FAIL = 1, GR_EXIT_USAGE = 2 };

/* Each returns an exit code; argv[0] is the subcommand name. */
int gr_cmd_convert(int argc, char **argv);
int gr_cmd_check(int argc, char **argv);
int gr_cmd_stretch(int argc, char **argv);
int gr_cmd_shape(int argc, char **argv);
int gr_cmd_surf(int argc, char **argv);
int gr_cmd_mesh(int argc, char **argv);

/* A context whose log goes to stderr (prefixed "graft <cmd>: ") and whose
 * progress shows on stderr when it is a terminal or progress != 0. */
gr_ctx *gr_cli_ctx(const char *cmd, int progress);
/* Print "graft <cmd>: <message>" for a failed status; returns exit code. */
int gr_cli_fail(gr_ctx *ctx, const char *cmd, int rc);
/* Parse a number flag value; prints a message and returns 0 on error. */
int gr_cli_double(const char *cmd, const char *flag, const char *s, double *out);
int gr_cli_int(const char *cmd, const char *flag, const char *s, long *out);
/* 1 if argv[*i] equals flag and a value follows (stored in *val, *i
 * advanced); prints an error and sets *bad when the value is missing. */
int gr_cli_flag_value(int argc, char **argv, int *i, const char *flag, const char **val, int *bad);

/* 1: the log's debug messages go to stderr too, as "graft CMD: debug: ..."
 * (`graft --verbose CMD`). */
void gr_cli_set_verbose(int on);

/* The human quality table of graft check on stdout; worst: also the list of
 * the worst-shaped elements. */
void gr_cli_check_table(const char *path, const gr_check_report *r, int quality, int worst);

#endif
