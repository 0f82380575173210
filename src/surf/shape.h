/* shape.h - private side of the parametric test geometries: a triangle
 * builder that works component by component, and the primitives the kinds
 * are made of (mapped hexahedron, surface of revolution, lofted wing).
 *
 * Every primitive makes one COMPONENT: a closed surface, or a half surface
 * whose open border lies in y = 0.  gr_shape_end() welds exactly equal
 * points of the component and orients it outwards by the sign of its
 * volume, so primitives need not care which way their parameters run. */
#ifndef GR_SURF_SHAPE_H
#define GR_SURF_SHAPE_H

#include <stdint.h>
#include "graft.h"
#include "core/array.h"

#define GR_SHAPE_MAXZONE 16

typedef struct gr_shape_b {
    gr_ctx *ctx;
    gr_vec xyz;   /* double, 3 per node */
    gr_vec tri;   /* int32, 3 per triangle */
    gr_vec zone;  /* int32 tag per triangle */
    int32_t nzone;
    char names[GR_SHAPE_MAXZONE][GR_NAME_MAX];
    size_t node0, tri0; /* first node and triangle of the open component */
} gr_shape_b;

/* A local frame: p = o + a ex + b ey + c ez. */
typedef struct gr_shape_frame {
    double o[3], ex[3], ey[3], ez[3];
} gr_shape_frame;

void gr_shape_frame_identity(gr_shape_frame *f);
void gr_shape_frame_map(const gr_shape_frame *f, const double loc[3], double out[3]);

/* Zone tag (1-based) for a name, created on first use. */
int gr_shape_zone(gr_shape_b *b, const char *name, int32_t *tag);
/* Append a node (index in *id) or a triangle. */
int gr_shape_point(gr_shape_b *b, const double p[3], int32_t *id);
int gr_shape_tri(gr_shape_b *b, int32_t a, int32_t c, int32_t d, int32_t tag);
/* GR_ERANGE if ntri more triangles would pass the limit (20 million). */
int gr_shape_budget(gr_shape_b *b, double ntri);
/* Quad a-b-c-d split along its shorter diagonal. */
int gr_shape_quad(gr_shape_b *b, int32_t a, int32_t c, int32_t d, int32_t e, int32_t tag);
/* Start a component / finish it: weld, orient outwards (half: volume of
 * the surface closed by y = 0).  GR_EGEOM for an empty or flat one. */
void gr_shape_begin(gr_shape_b *b);
int gr_shape_end(gr_shape_b *b, int half);

/* Mapped hexahedron: corner k of c[3*k] in UGRID hexahedron order (bottom
 * 0-1-2-3, top 4-5-6-7), faces bilinear grids of nu x nv x nw cells along
 * the 0-1, 0-3, 0-4 edges.  Face zones: tag[0] u = 0, tag[1] u = 1,
 * tag[2] v = 0, tag[3] v = 1, tag[4] w = 0, tag[5] w = 1. */
int gr_shape_hexa(gr_shape_b *b, const double c[24], int32_t nu, int32_t nv, int32_t nw,
                  const int32_t tag[6]);

/* Surface of revolution about the frame's ex axis: profile (px[k], pr[k]),
 * k < np, at angle t the point is px ex + pr (cos t ey + sin t ez).
 * closed: the profile is a loop (all pr > 0, last joined to first);
 * otherwise pr[0] = pr[np-1] = 0 are poles.  half: t in [-90, 90] degrees
 * only (the frame must put ey = +y, o.y = 0: border exactly in y = 0). */
int gr_shape_revolve(gr_shape_b *b, const gr_shape_frame *f, const double *px, const double *pr,
                     int32_t np, int closed, int32_t ntheta, int half, int32_t tag);

/* Lofted wing in a frame: x chordwise, y spanwise, z thickness. */
typedef struct gr_shape_wing {
    double t, m, p;       /* NACA thickness, camber, camber position (fractions) */
    double chord, taper;  /* root chord, tip/root */
    double semispan;      /* root (y = 0) to tip */
    double sweep, dihedral; /* radians */
    int both;             /* 1: y in [-semispan, semispan], two tips */
    int open_root;        /* 1: no cap at y = 0 (half model) */
    int32_t nc;           /* chordwise segments per side */
    int32_t ns;           /* spanwise segments per side */
    int32_t tag_wing, tag_tip;
} gr_shape_wing;

/* NACA 4-digit half thickness (closed trailing edge) and camber line at
 * x in [0, 1] for unit chord. */
double gr_shape_naca_thick(double t, double x);
double gr_shape_naca_camber(double m, double p, double x);
/* Section area of the closed-trailing-edge NACA 00tt profile, unit chord. */
double gr_shape_naca_area(double t);

int gr_shape_wing_make(gr_shape_b *b, const gr_shape_frame *f, const gr_shape_wing *w);

/* Kinds in other files. */
int gr_shape_naca(gr_shape_b *b, const gr_shape_opts *o);
int gr_shape_pylon(gr_shape_b *b, const gr_shape_opts *o);
int gr_shape_wbn(gr_shape_b *b, const gr_shape_opts *o);
int gr_shape_nacelle_make(gr_shape_b *b, const gr_shape_frame *f, double length, double radius,
                          double thick, double h, int32_t n, int32_t tag);

/* max(lo, ceil(len / h)), bounded so that counts stay sane. */
int32_t gr_shape_count(double len, double h, int32_t lo);

#endif
