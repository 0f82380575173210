/* par.c - gr_par_for: chunks of a range claimed under a mutex by up to
 * GR_PAR_MAX POSIX threads (the caller is one of them). */
#include "core/par.h"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#if defined(_POSIX_THREADS) && _POSIX_THREADS > 0
#include <pthread.h>
#define PAR_THREADS 1
#endif
#endif
#ifndef PAR_THREADS
#define PAR_THREADS 0
#endif

typedef struct par_job {
    gr_par_fn fn;
    void *user;
    int32_t n, grain, next;
#if PAR_THREADS
    pthread_mutex_t lock;
#endif
} par_job;

int gr_par_cores(void)
{
    long n = 1;
#if PAR_THREADS && defined(_SC_NPROCESSORS_ONLN)
    n = sysconf(_SC_NPROCESSORS_ONLN);
#endif
    if (n < 1)
        n = 1;
    return n > GR_PAR_MAX ? GR_PAR_MAX : (int)n;
}

/* The next chunk's start, or n when none is left. */
static int32_t par_claim(par_job *j)
{
    int32_t lo;
#if PAR_THREADS
    pthread_mutex_lock(&j->lock);
#endif
    lo = j->next;
    if (lo < j->n)
        j->next = j->n - lo > j->grain ? lo + j->grain : j->n;
#if PAR_THREADS
    pthread_mutex_unlock(&j->lock);
#endif
    return lo;
}

static void *par_worker(void *arg)
{
    par_job *j = (par_job *)arg;
    int32_t lo;
    while ((lo = par_claim(j)) < j->n)
        j->fn(j->user, lo, j->n - lo > j->grain ? lo + j->grain : j->n);
    return NULL;
}

void gr_par_for(int nthread, int32_t n, int32_t grain, gr_par_fn fn, void *user)
{
    par_job j;
    if (n <= 0 || !fn)
        return;
    if (nthread <= 0)
        nthread = gr_par_cores();
    if (nthread > GR_PAR_MAX)
        nthread = GR_PAR_MAX;
    j.fn = fn;
    j.user = user;
    j.n = n;
    j.grain = grain > 0 ? grain : 1;
    j.next = 0;
    if (nthread == 1 || n <= j.grain || !PAR_THREADS) {
        fn(user, 0, n);
        return;
    }
#if PAR_THREADS
    {
        pthread_t th[GR_PAR_MAX];
        int k, started = 0;
        if (pthread_mutex_init(&j.lock, NULL) != 0) {
            fn(user, 0, n);
            return;
        }
        for (k = 1; k < nthread; k++) {
            if (pthread_create(&th[started], NULL, par_worker, &j) != 0)
                break;
            started++;
        }
        (void)par_worker(&j);
        for (k = 0; k < started; k++)
            pthread_join(th[k], NULL);
        pthread_mutex_destroy(&j.lock);
    }
#endif
}
