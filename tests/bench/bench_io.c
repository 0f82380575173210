/* bench_io.c - binary UGRID throughput on a mesh of more than 1 GiB.
 *
 * A structured n^3 block of cubes, each split into the 6 Kuhn tetrahedra
 * (n = 208: 54 M tets, 9.1 M nodes, 1.09 GB as .lb8.ugrid), is written with
 * gr_mesh_write and read back with gr_mesh_read (whole pipeline: file read,
 * parse, 1-based conversion, validation).  The reference is `cat FILE >
 * /dev/null` of the same file in the same run (page cache warm for both).
 * Prints MB/s (1 MB = 1e6 bytes) by wall clock and by CPU time (user+sys of
 * this process, of the children for cat: a fair figure on a loaded machine)
 * and the ratio to cat; never fails on a slow machine, only on a wrong
 * result.  The big files are deleted at the end.
 *
 * A second lb8 run reads with a context whose allocator asks Linux for
 * transparent huge pages (madvise): on virtual machines first-touch page
 * faults of the ~1 GB of arrays dominate, and this shows how much of the
 * time is the kernel's rather than the reader's.
 *
 *   ./build/bench/bench_io [n [keep]]    (keep: leave the .lb8.ugrid for profiling)
 */
#define _GNU_SOURCE /* MAP_ANONYMOUS, MADV_HUGEPAGE for the optional allocator */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif
#include "graft.h"

/* ---- optional huge-page allocator (realloc semantics) ---- */
typedef struct bio_hdr {
    size_t size;   /* user bytes */
    size_t mapped; /* bytes mmap'ed, 0 if malloc'ed */
    char pad[48];  /* keeps the user block 64-byte aligned */
} bio_hdr;

static void bio_thp_free(bio_hdr *h)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (h->mapped) {
        munmap(h, h->mapped);
        return;
    }
#endif
    free(h);
}

static void *bio_thp_realloc(void *user, void *p, size_t n)
{
    bio_hdr *old = p ? (bio_hdr *)p - 1 : NULL, *h = NULL;
    (void)user;
    if (n == 0) {
        if (old)
            bio_thp_free(old);
        return NULL;
    }
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (n >= ((size_t)16 << 20)) {
        size_t len = (n + sizeof *h + ((size_t)2 << 20) - 1) & ~(((size_t)2 << 20) - 1);
        void *m = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED)
            return NULL;
        madvise(m, len, MADV_HUGEPAGE);
        h = (bio_hdr *)m;
        h->mapped = len;
    }
#endif
    if (!h) {
        h = (bio_hdr *)malloc(sizeof *h + n);
        if (!h)
            return NULL;
        h->mapped = 0;
    }
    h->size = n;
    if (old) {
        memcpy(h + 1, old + 1, old->size < n ? old->size : n);
        bio_thp_free(old);
    }
    return h + 1;
}

/* CPU seconds (user + sys) of this process or of its waited-for children. */
static double bio_cpu(int who)
{
    struct rusage ru;
    getrusage(who, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

static int32_t bio_n;

static int32_t bio_node(int32_t i, int32_t j, int32_t k)
{
    return i + (bio_n + 1) * (j + (bio_n + 1) * k);
}

static double bio_det(const double *x, const int32_t *t)
{
    const double *a = x + 3 * t[0], *b = x + 3 * t[1], *c = x + 3 * t[2], *d = x + 3 * t[3];
    double u[3], v[3], w[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

/* Kuhn split of the unit cube: path 000 -> e_a -> e_a+e_b -> 111 for each
 * axis permutation (a,b,c); odd permutations are flipped to stay positive. */
static int bio_build(gr_ctx *ctx, gr_mesh *m, int32_t n)
{
    static const int perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    int32_t i, j, k, p, f;
    int64_t t = 0, b = 0;
    bio_n = n;
    gr_mesh_init(m);
    m->nnode = (n + 1) * (n + 1) * (n + 1);
    m->ntet = 6 * n * n * n;
    m->ntri = 12 * n * n;
    m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    m->tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)m->ntet, sizeof(int32_t));
    m->tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)m->ntri, sizeof(int32_t));
    m->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)m->ntri, sizeof(int32_t));
    if (!m->xyz || !m->tet || !m->tri || !m->tri_zone)
        return GR_ENOMEM;
    for (k = 0; k <= n; k++)
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                double *x = m->xyz + 3 * (size_t)bio_node(i, j, k);
                x[0] = (double)i / n;
                x[1] = (double)j / n + 1e-3 * x[0];
                x[2] = (double)k / n;
            }
    for (k = 0; k < n; k++)
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++)
                for (p = 0; p < 6; p++) {
                    int32_t c[3] = {i, j, k}, *v = m->tet + 4 * t, s;
                    v[0] = bio_node(c[0], c[1], c[2]);
                    for (s = 0; s < 3; s++) {
                        c[perm[p][s]]++;
                        v[s + 1] = bio_node(c[0], c[1], c[2]);
                    }
                    if (p >= 3) { /* odd permutation */
                        int32_t tmp = v[1];
                        v[1] = v[2];
                        v[2] = tmp;
                    }
                    t++;
                }
    /* boundary: each cube face split along its min-max diagonal (as the
     * Kuhn tets split it), oriented into the block, tag = side 1..6 */
    for (f = 0; f < 6; f++) {
        int axis = f / 2, hi = f % 2, u = (axis + 1) % 3, w = (axis + 2) % 3;
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t c[4][3], q[4], s, *tr = m->tri + 3 * b;
                for (s = 0; s < 4; s++) {
                    c[s][axis] = hi ? n : 0;
                    c[s][u] = i + (s == 1 || s == 2);
                    c[s][w] = j + (s >= 2);
                    q[s] = bio_node(c[s][0], c[s][1], c[s][2]);
                }
                /* (u,w,axis) is right-handed: 0-1-2 has normal +axis,
                 * inward on the low side */
                if (!hi) {
                    tr[0] = q[0], tr[1] = q[1], tr[2] = q[2];
                    tr[3] = q[0], tr[4] = q[2], tr[5] = q[3];
                } else {
                    tr[0] = q[0], tr[1] = q[2], tr[2] = q[1];
                    tr[3] = q[0], tr[4] = q[3], tr[5] = q[2];
                }
                m->tri_zone[b] = m->tri_zone[b + 1] = f + 1;
                b += 2;
            }
    }
    m->zone = (gr_zone *)gr_alloc(ctx, 6, sizeof(gr_zone));
    if (!m->zone)
        return GR_ENOMEM;
    for (f = 0; f < 6; f++) {
        static const char *names[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
        gr_zone *z = &m->zone[m->nzone++];
        memset(z, 0, sizeof *z);
        z->tag = f + 1;
        z->type = f == 4 ? GR_BC_WALL : GR_BC_FIXED;
        strcpy(z->name, names[f]);
    }
    for (t = 0; t < m->ntet; t += 1 + m->ntet / 1000)
        if (!(bio_det(m->xyz, m->tet + 4 * t) > 0))
            return GR_EMESH;
    return GR_OK;
}

static double bio_file_mb(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (double)st.st_size / 1e6 : 0.0;
}

static int bio_same(const gr_mesh *a, const gr_mesh *b)
{
    return a->nnode == b->nnode && a->ntet == b->ntet && a->ntri == b->ntri &&
           memcmp(a->xyz, b->xyz, 24 * (size_t)a->nnode) == 0 &&
           memcmp(a->tet, b->tet, 16 * (size_t)a->ntet) == 0 &&
           memcmp(a->tri, b->tri, 12 * (size_t)a->ntri) == 0 &&
           memcmp(a->tri_zone, b->tri_zone, 4 * (size_t)a->ntri) == 0;
}

/* Wall and CPU seconds of `cat FILE > /dev/null`. */
static int bio_cat(const char *path, double *wall, double *cpu)
{
    char cmd[4200];
    double t0, c0;
    snprintf(cmd, sizeof cmd, "cat '%s' > /dev/null", path);
    t0 = gr_time_now();
    c0 = bio_cpu(RUSAGE_CHILDREN);
    if (system(cmd) != 0)
        return 1;
    *wall = gr_time_now() - t0;
    *cpu = bio_cpu(RUSAGE_CHILDREN) - c0;
    return 0;
}

typedef struct bio_best {
    double wall, cpu;
} bio_best;

static void bio_keep(bio_best *b, double wall, double cpu)
{
    if (wall < b->wall)
        b->wall = wall;
    if (cpu < b->cpu)
        b->cpu = cpu;
}

/* Best of `reps` for write, cat and read of one format. */
static int bio_run(gr_ctx *ctx, const gr_mesh *m, const char *path, const char *label, int reps)
{
    bio_best w = {1e30, 1e30}, c = {1e30, 1e30}, r = {1e30, 1e30};
    double mb;
    int i;
    for (i = 0; i < reps; i++) {
        double t0 = gr_time_now(), c0 = bio_cpu(RUSAGE_SELF);
        if (gr_mesh_write(ctx, path, m, NULL) != GR_OK) {
            fprintf(stderr, "write: %s\n", gr_ctx_message(ctx));
            return 1;
        }
        bio_keep(&w, gr_time_now() - t0, bio_cpu(RUSAGE_SELF) - c0);
    }
    mb = bio_file_mb(path);
    for (i = 0; i < reps; i++) {
        double tw, tc;
        if (bio_cat(path, &tw, &tc)) {
            fprintf(stderr, "cat failed\n");
            return 1;
        }
        bio_keep(&c, tw, tc);
    }
    for (i = 0; i < reps; i++) {
        gr_mesh back;
        double t0 = gr_time_now(), c0 = bio_cpu(RUSAGE_SELF);
        int rc = gr_mesh_read(ctx, path, &back);
        double tw = gr_time_now() - t0, tc = bio_cpu(RUSAGE_SELF) - c0;
        if (rc != GR_OK) {
            fprintf(stderr, "read: %s\n", gr_ctx_message(ctx));
            return 1;
        }
        if (!bio_same(m, &back)) {
            fprintf(stderr, "read back differs from what was written\n");
            gr_mesh_free(ctx, &back);
            return 1;
        }
        gr_mesh_free(ctx, &back);
        bio_keep(&r, tw, tc);
    }
    printf("%-16s %7.1f MB | write %6.0f MB/s wall %6.0f cpu | read %6.0f MB/s wall %6.0f cpu "
           "| cat %6.0f MB/s wall %6.0f cpu | vs cat (wall): write %.2fx read %.2fx\n",
           label, mb, mb / w.wall, mb / w.cpu, mb / r.wall, mb / r.cpu, mb / c.wall,
           c.cpu > 0 ? mb / c.cpu : 0.0, c.wall / w.wall, c.wall / r.wall);
    return 0;
}

int main(int argc, char **argv)
{
    gr_ctx *ctx;
    gr_mesh m;
    char dir[4096], path[4200], mapbc[4200];
    const char *slash = strrchr(argv[0], '/');
    int32_t n = argc > 1 ? (int32_t)atoi(argv[1]) : 208;
    int rc = 0;
    struct rusage ru;
    double t0;
    if (n < 1 || n > 400) {
        fprintf(stderr, "usage: bench_io [n in 1..400]\n");
        return 2;
    }
    /* scratch files beside the binary (inside the build directory) */
    snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - argv[0]) : 1, slash ? argv[0] : ".");
    gr_ctx_create(&ctx);
    t0 = gr_time_now();
    if (bio_build(ctx, &m, n) != GR_OK) {
        fprintf(stderr, "cannot build the mesh\n");
        return 1;
    }
    printf("bench_io: %d^3 cubes -> %d nodes, %d tets, %d triangles (built in %.1f s)\n", (int)n,
           (int)m.nnode, (int)m.ntet, (int)m.ntri, gr_time_now() - t0);
    snprintf(path, sizeof path, "%s/bench_io.lb8.ugrid", dir);
    snprintf(mapbc, sizeof mapbc, "%s/bench_io.mapbc", dir);
    rc |= bio_run(ctx, &m, path, "lb8.ugrid", 2);
    if (!rc) {
        gr_ctx *thp;
        gr_ctx_create_with(&thp, bio_thp_realloc, NULL);
        rc |= bio_run(thp, &m, path, "lb8.ugrid (THP)", 2);
        gr_ctx_destroy(thp);
    }
    if (argc > 2 && strcmp(argv[2], "keep") == 0) {
        printf("bench_io: kept %s\n", path);
        gr_mesh_free(ctx, &m);
        gr_ctx_destroy(ctx);
        return rc;
    }
    remove(path);
    snprintf(path, sizeof path, "%s/bench_io.b8.ugrid", dir);
    if (!rc)
        rc |= bio_run(ctx, &m, path, "b8.ugrid", 1); /* byte-swapping path, for reference */
    remove(path);
    remove(mapbc);
    getrusage(RUSAGE_SELF, &ru);
    printf("bench_io: peak resident memory %.0f MB\n", (double)ru.ru_maxrss / 1024.0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return rc;
}
