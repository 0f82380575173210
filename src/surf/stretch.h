/* stretch.h - Vinokur's one-dimensional stretching functions (private side).
 *
 * The public entry point is gr_vinokur (include/graft.h).  These helpers
 * evaluate the closed-form distributions on the unit interval for given end
 * SLOPES (before the interval-matching iteration), for tests and for the
 * ridge node distribution of the surface mesher. */
#ifndef GR_SURF_STRETCH_H
#define GR_SURF_STRETCH_H

#include <stdint.h>
#include "graft.h"

/* Two-sided distribution on [0,1] over nint intervals with end slopes
 * ds/dt = S0 at t = 0 and S1 at t = 1 (t = i/nint), both > 0.
 * s[i] for i = 0..nint; lo[i] = s[i] and hi[i] = 1 - s[i] computed without
 * cancellation (either may be NULL). */
void gr_vinokur_two_sided(double S0, double S1, int32_t nint, double *lo, double *hi);
/* One-sided: slope S0 at t = 0 only (the other end free). */
void gr_vinokur_one_sided(double S0, int32_t nint, double *lo, double *hi);

#endif
