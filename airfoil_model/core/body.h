/* The panel body of the unsteady solver at one flap angle (internal to the core). */
#ifndef AFC_BODY_H
#define AFC_BODY_H

#include "internal.h"

#define MP_TERMS 54  /* terms of the body's multipole expansion (body.c): (1/MP_FAR)^54 / (1 - 1/MP_FAR) < 2^-53 */
#define MP_FAR 2.0   /* beyond MP_FAR radii of the body its influence is the expansion's */
#define GL_POINTS 16 /* Gauss-Legendre points on the leading-edge ray */
#define AFC_LEVELS 3 /* panel levels of the extrapolated method (unsteady_body.METHODS) */
#define AFC_MIN_EXTRAPOLATED 64  /* fewer panels: the Hess-Smith sheet (panel_steady.MIN_EXTRAPOLATED) */

/* unsteady_body.UnsteadyBody: metres, chord frame (x aft, y up), n panels. */
typedef struct afc_body {
    double delta;                  /* the flap angle it was made for [rad] */
    long n, nr, le;                /* panels, ray points, leading-edge node */
    double *x, *y;                 /* nodes, n + 1 */
    double *xm, *ym, *nx, *ny, *cos_t, *sin_t, *length;
    double *src_c, *src_s;         /* cos, sin of the panel angles / 2 pi (influence.panel_directions) */
    double *a_t;                   /* n x n, row-major: tangential velocity per unit source */
    double *minv;                  /* n x n: the inverse of the normal-velocity matrix a_n */
    long *piv;                     /* (scratch of the inversion) */
    double *vt, *minv_vn, *w_path, *w_at, *ell;  /* ell: n - 1 */
    double *ray_us, *ray_vs_sum;   /* nr x n, nr */
    double ray_x[GL_POINTS], ray_y[GL_POINTS];
    double perimeter, w_vt, te_x, te_y, area, xc, yc, j_c;
    /* the multipole (afc_body_moments): moments of the panels and their sums, centre, radius */
    double *mp;
    double mp_x, mp_y, mp_radius;
    double mp_reach[MP_TERMS + 1];  /* k terms suffice at squared distances >= mp_reach[k] */
    /* the vortex sheet: its strength per panel per unit gamma (NULL: uniform, Hess-Smith) and the
       circulation it carries per unit gamma [m] */
    double *shape;
    double circ;
    /* the panel levels (the body itself first) and their weights; the coarser levels share the
       first's multipole centre and radius, so that their expansions add */
    long n_levels;
    struct afc_body *level[AFC_LEVELS];
    double weight[AFC_LEVELS];
} afc_body;

extern const double AFC_GL_T[GL_POINTS], AFC_GL_W[GL_POINTS];

/* The body of the (deflected) section x, y (n + 1 nodes, chord units) for a chord [m], with the
   trailing-edge sheet and its two coarser levels (extrapolated, AFC_MIN_EXTRAPOLATED nodes or more)
   or the uniform sheet alone. */
afc_status afc_body_new(const double *x, const double *y, long nodes, double chord, double delta, const char *name,
                        int extrapolated, afc_body **out, afc_message *msg);
void afc_body_free(afc_body *b);
/* The panel count of each level of the body of x, y (nodes) into sizes; their number. */
long afc_body_level_sizes(const double *x, const double *y, long nodes, int extrapolated, long sizes[AFC_LEVELS]);
/* v (n, per panel) summed over the vortex sheet: times its shape */
static inline double afc_sheet_sum(const afc_body *b, const double *v)
{
    return b->shape ? afc_dot(b->shape, v, b->n) : afc_sum(v, b->n);
}
/* out = minv @ v: the source strengths whose normal velocity at the midpoints is v */
void afc_body_solve(const afc_body *b, const double *v, double *out);
/* Velocity at (px, py) from each unit source panel (influence.panels_at_point) into pu, pv;
   scratch: 3 n + 1 doubles. */
void afc_panels_at_point(const afc_body *b, double px, double py, double *pu, double *pv, double *scratch);
/* Whether the body's influence at the chord-frame point is its multipole's. */
int afc_body_is_far(const afc_body *b, double px, double py);
typedef struct {
    double re, im;
} afc_cplx;
/* How many of the expansion's terms the far point (px, py) needs (at most MP_TERMS). */
long afc_multipole_terms(const afc_body *b, double px, double py);
/* The expansion's first `terms` coefficients for the strengths sigma, gamma (the sheet's). */
void afc_multipole_of(const afc_body *b, const double *sigma, double gamma, long terms, afc_cplx *m);
/* The body's velocity at a far point from the expansion m (its first `terms`, at least the
   point's afc_multipole_terms). */
void afc_multipole_at(const afc_body *b, const afc_cplx *m, long terms, double px, double py, double *u, double *v);
/* The body's velocity at a near point from its panels (influence.panel_velocity); scratch: 5 n + 1
   doubles. */
void afc_body_velocity_near(const afc_body *b, const double *sigma, double gamma, double px, double py, double *u,
                            double *v, double *scratch);

#endif
