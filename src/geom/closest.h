/* closest.h - private side of src/geom/closest.c. */
#ifndef GR_GEOM_CLOSEST_H
#define GR_GEOM_CLOSEST_H

/* Closest point on the triangle without the power-of-two scaling of
 * gr_closest_point_tri: the same result when the largest magnitude of
 * the 12 coordinates lies in [GR_CLOSEST_SAFE_LO, GR_CLOSEST_SAFE_HI]
 * (the octree's hot loop checks that once per tree and query). */
#define GR_CLOSEST_SAFE_LO 0x1p-100
#define GR_CLOSEST_SAFE_HI 0x1p+100
double gr_closest_point_tri_unscaled(const double p[3], const double tri[9], double out[3]);
/* The scaled path of gr_closest_point_tri; m = the largest magnitude. */
double gr_closest_point_tri_scaled(const double p[3], const double tri[9], double m,
                                   double out[3]);

#endif
