/* front_opt.c - swaps and smoothing after the front has closed. */
#include "surf/front_int.h"

int gr_front_improve(fr_mesh *m, int32_t iterations)
{
    (void)m;
    (void)iterations;
    return GR_OK;
}
