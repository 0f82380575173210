/* layers_multi.c - multiple marching directions at sharp convex ridges
 * (Ito et al., AIAA J. 45(1) 2007): not yet. */
#include "vol/layers.h"

int lay_multi(lay_state *S)
{
    S->nmulti_nodes = 0;
    S->nmulti_dirs = 0;
    return 0;
}
