/* The unsteady solver's state and the modules it is made of (internal to the core). */
#ifndef AFC_SOLVER_H
#define AFC_SOLVER_H

#include "body.h"

/* The free vortices (wake.Wake): inertial, shedding order, clockwise circulations; u, v the
   induced velocity at the last step, up, vp the one before (NaN: none). */
typedef struct {
    long k, cap;
    double *x, *y, *g, *u, *v, *up, *vp;
} afc_wake;

/* The gust met so far (gust.Gust): leading-edge abscissae in recording order (decreasing), the
   upward velocity there, the field beyond the oldest record. */
typedef struct {
    long m, cap;
    double *x, *w;
    double before;
} afc_gust;

/* unsteady_loads.Impulses (to_list order) and WakeChange. */
typedef struct {
    double a_re, a_im, pi_re, pi_im, qg_re, qg_im, b_body, pb_re, pb_im, pw_re, pw_im, g_wake;
} afc_impulses;
typedef struct {
    double a_re, a_im, db, ds_re, ds_im, dg;
} afc_wake_change;

/* panel_unsteady._State: everything that evolves. */
typedef struct {
    long n;  /* the given panels */
    long m, levels;  /* phi, phi_prev hold the potential at every panel level's midpoints (m in all,
                        the given panels' first; panel_unsteady._State.phi), mid their x then y */
    double time;
    int started;
    double x_ref[2], theta, v_ref[2], delta, gamma_bound, gamma_total, pending;
    double *phi, *phi_prev, *mid;
    int has_phi_prev;
    double last_dt;
    int has_motion, has_rate, has_accel, smooth;
    double motion[6], motion_rate[6], motion_accel[6], rate_scale[6];
    double shed_len, shed_ang, shed_gamma, shed_mid[2], shed_vel[2];
    int has_shed_hist, has_shed;
    double shed_hist[4];  /* (len, ang) of the step before, then of the last */
    double mid_delta;     /* the flap angle of the last step's midpoints */
    afc_wake wake;
    afc_gust gust;
    int n_impulses;       /* 1 or 2: the older first */
    afc_impulses impulses[2];
    afc_wake_change wake_change;
    long steps, merges;
} afc_state;

afc_status afc_state_alloc(afc_state *s, long n, long m, long levels, afc_message *msg);
void afc_state_free(afc_state *s);
void afc_state_clear(afc_state *s);
/* dst = src (dst's arrays grown as needed); 0 if out of memory */
int afc_state_copy(afc_state *dst, const afc_state *src);

/* ------------------------------------------------------------------ wake.c */
int afc_wake_reserve(afc_wake *w, long cap);
void afc_wake_free(afc_wake *w);
int afc_wake_copy(afc_wake *dst, const afc_wake *src);
/* Wake.advance and unsteady_loads.moved: every vortex moved over dt (Adams-Bashforth 2 where the
   velocity before is known, Euler where not), and the change of the angular impulse and of the
   first moment about (ax, ay) into change[3]. */
void afc_wake_advance(afc_wake *w, double dt, double ax, double ay, double change[3]);
/* Wake.add (no velocity before); 0 if out of memory */
int afc_wake_append(afc_wake *w, double x, double y, double g, double u, double v);
/* The two merging passes of a merging step (Wake.merge with offsets first, 1 - first); set: the
   trailing edge (x, y) [m], the chord [m], MergeSettings near, spacing, power, far. */
void afc_wake_merge(afc_wake *w, const double set[7], long first);
/* The velocity at (px, py) of k vortices at (vx, vy) with circulations 2 pi gs (wake.vortex_velocity). */
void afc_vortices_at(double px, double py, const double *vx, const double *vy, const double *gs, long k,
                     double neg_inv_core2, double core4, int vatistas, double *u, double *v);

/* ------------------------------------------------------------------ gust.c */
int afc_gust_reserve(afc_gust *g, long cap);
void afc_gust_free(afc_gust *g);
int afc_gust_copy(afc_gust *dst, const afc_gust *src);
void afc_gust_uniform(afc_gust *g, double x_le, double value);
int afc_gust_record(afc_gust *g, double x_le, double value, double x_before);
double afc_gust_at(const afc_gust *g, double px);
double afc_gust_mean_over(const afc_gust *g, double x0, double x1);
void afc_gust_forget_beyond(afc_gust *g, double x_max);

#endif
