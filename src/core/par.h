/* par.h - a loop over [0, n) run on several threads.
 *
 * The range is cut into chunks of `grain` consecutive indices, claimed in
 * order by the workers, so neighbouring indices (queries sorted along a
 * curve, say) run on the same thread.  fn must be safe to call from
 * several threads at once on disjoint ranges.  Without POSIX threads, or
 * when a thread cannot be started, the calling thread does the rest: the
 * result never depends on the thread count. */
#ifndef GR_CORE_PAR_H
#define GR_CORE_PAR_H

#include <stdint.h>

#define GR_PAR_MAX 64

typedef void (*gr_par_fn)(void *user, int32_t lo, int32_t hi);

/* Online cores (1 when unknown), at most GR_PAR_MAX. */
int gr_par_cores(void);
/* Run fn over [0, n) on nthread threads (0: gr_par_cores(); 1: only the
 * caller), in chunks of grain (>= 1) indices. */
void gr_par_for(int nthread, int32_t n, int32_t grain, gr_par_fn fn, void *user);

#endif
