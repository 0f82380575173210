/* replay.c - run a libFuzzer target without libFuzzer: feed it every file
 * of the corpus directories (or files) given on the command line, so
 * `make test` replays the seed corpus and every crash found so far. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static long nrun, nfail;

static void replay_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    long n;
    uint8_t *buf;
    if (!f) {
        printf("FAIL cannot open %s\n", path);
        nfail++;
        return;
    }
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = (uint8_t *)malloc(n > 0 ? (size_t)n : 1);
    if (!buf || (n > 0 && fread(buf, 1, (size_t)n, f) != (size_t)n)) {
        printf("FAIL cannot read %s\n", path);
        nfail++;
    } else {
        LLVMFuzzerTestOneInput(buf, (size_t)n);
        nrun++;
    }
    free(buf);
    fclose(f);
}

static void replay_path(const char *path)
{
    struct stat st;
    DIR *d;
    struct dirent *e;
    if (stat(path, &st) != 0) {
        printf("FAIL no corpus at %s\n", path);
        nfail++;
        return;
    }
    if (!S_ISDIR(st.st_mode)) {
        replay_file(path);
        return;
    }
    d = opendir(path);
    while (d && (e = readdir(d)) != NULL) {
        char sub[4096];
        if (e->d_name[0] == '.')
            continue;
        snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
        replay_path(sub);
    }
    if (d)
        closedir(d);
}

int main(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; i++)
        replay_path(argv[i]);
    /* one test per target: a crash aborts the run before this line */
    printf("replay %s (%ld inputs): %d passed, %d failed, 0 skipped\n", argc > 1 ? argv[1] : "",
           nrun, nfail || nrun == 0 ? 0 : 1, nfail || nrun == 0 ? 1 : 0);
    return nfail || nrun == 0 ? 1 : 0;
}
