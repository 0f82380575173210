/* check.h - mesh validity and quality check (gr_mesh_check, graft.h).
 *
 * Private helpers shared with the tests: the quality of one triangle, and
 * whether an issue is fatal by default. */
#ifndef GR_MESH_CHECK_H
#define GR_MESH_CHECK_H

#include <stdint.h>
#include "graft.h"

/* 1 when the issue makes a mesh invalid (GR_ISSUE_OPEN_FACE and
 * GR_ISSUE_SURF_OPEN_EDGE: unless allow_open). */
int gr_check_issue_fatal(int issue, int allow_open);

/* Triangle measures: area, mean ratio 4 sqrt(3) A / sum l^2 (1 for the
 * equilateral triangle) and aspect ratio longest edge / (2 sqrt(3) inradius)
 * (1 for the equilateral triangle, HUGE_VAL when flat). */
void gr_tri_measures(const double *a, const double *b, const double *c, double *area,
                     double *quality, double *aspect);

#endif
