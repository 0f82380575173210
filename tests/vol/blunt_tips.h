/* blunt_tips.h - shared by the layers tests: a wing's flat tip caps
 * (|y| = yt) bulged outward by push, their rims kept: the rims' 90-degree
 * edges become blunt, so the trailing edge's ridge no longer goes on round
 * the tips and ends there (on the bulge). */
#ifndef GR_TEST_BLUNT_TIPS_H
#define GR_TEST_BLUNT_TIPS_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include "graft.h"

static void tv_blunt_tips(gr_mesh *w, double yt, double push)
{
    uint8_t *rim = (uint8_t *)calloc((size_t)w->nnode, 1);
    int32_t i;
    int k;
    for (i = 0; i < w->ntri; i++) {
        int on = 0;
        for (k = 0; k < 3; k++)
            on += fabs(fabs(w->xyz[3 * w->tri[3 * i + k] + 1]) - yt) < 1e-9;
        for (k = 0; on > 0 && on < 3 && k < 3; k++)
            if (fabs(fabs(w->xyz[3 * w->tri[3 * i + k] + 1]) - yt) < 1e-9)
                rim[w->tri[3 * i + k]] = 1;
    }
    for (i = 0; i < w->nnode; i++) {
        double *y = w->xyz + 3 * i + 1;
        if (!rim[i] && fabs(fabs(*y) - yt) < 1e-9)
            *y += *y > 0 ? push : -push;
    }
    free(rim);
}

#endif
