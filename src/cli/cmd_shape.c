/* cmd_shape.c - placeholder until this command lands (this session). */
#include <stdio.h>
#include "cli/cli.h"
int gr_cmd_shape(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "graft shape: pending in this build\n");
    return GR_EXIT_FAIL;
}
