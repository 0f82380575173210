/* cmd_check.c - placeholder until this command lands (this session). */
#include <stdio.h>
#include "cli/cli.h"
int gr_cmd_check(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "graft check: pending in this build\n");
    return GR_EXIT_FAIL;
}
