/* main.c - `graft COMMAND ...`: dispatch to the subcommands. */
#include <stdio.h>
#include <string.h>
#include "cli/cli.h"

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"convert", gr_cmd_convert, "IN OUT            convert between mesh formats"},
    {"check", gr_cmd_check, "MESH [--json]       validity and quality of a mesh"},
    {"stretch", gr_cmd_stretch, "--length L --nodes N --s0 A [--s1 B]  Vinokur node distribution"},
    {"surf", gr_cmd_surf, "IN.stl -o OUT [--size h] ...  surface mesh on an STL"},
    {"mesh", gr_cmd_mesh, "GEOM.stl -o MESH [--params E.txt] ...  baseline hybrid mesh"},
    {"shape", gr_cmd_shape, "KIND [options] -o OUT.stl  parametric test geometries"},
};

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "graft %s - hybrid mesh generation and local remeshing for CFD\n"
               "usage: graft [--verbose] COMMAND [options]   (graft COMMAND --help)\n"
               "  --verbose, -v  also the stages' debug messages on stderr\n\n",
            GR_VERSION);
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-8s %s\n", commands[i].name, commands[i].summary);
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc >= 2 && (strcmp(argv[1], "--verbose") == 0 || strcmp(argv[1], "-v") == 0)) {
        gr_cli_set_verbose(1);
        argc--;
        argv++;
    }
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? GR_EXIT_USAGE : GR_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("graft %s\n", GR_VERSION);
        return GR_EXIT_OK;
    }
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "graft: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return GR_EXIT_USAGE;
}
