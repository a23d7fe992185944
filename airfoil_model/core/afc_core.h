/*
 * The model core of airfoil-cosim: the physics of the library's compiled route and of the
 * standalone FMUs, one implementation in plain C99 (no Python, no allocation outside the
 * objects it hands out, no global mutable state: every object is its caller's).
 *
 * - Airfoil geometry (geometry.c): NACA 4/5-digit sections, Selig and Lednicer .dat files,
 *   contour checks, normalisation and re-panelling; the flap's deflection (flap.c).
 * - The unsteady panel solver (solver.c over body.c, wake.c, gust.c, loads.c): the numpy
 *   reference's stages (airfoil_model.panel_unsteady) with the same formulas, and its whole
 *   evolving state in C, saved and restored as checked bytes.
 * - The rigid body, the typical section and the controllers (dynamics.c, control.c).
 *
 * Units: SI and radians (geometry in chord units). Every call that can fail returns an
 * afc_status and, on failure, a message naming the problem (the numpy library's own text);
 * a failed call leaves its object as it was.
 */
#ifndef AFC_CORE_H
#define AFC_CORE_H

#include <stddef.h>

#define AFC_CORE_VERSION 1

typedef enum {
    AFC_OK = 0,
    AFC_DISCARD = 1,  /* the step cannot be taken from here (the shed panel did not converge, the
                         unsteady Kutta condition has no root): a smaller step may work */
    AFC_ERROR = 2,    /* a bad input, parameter, geometry or saved state (the message names it) */
    AFC_NO_MEMORY = 3
} afc_status;

typedef struct {
    char text[2048];
} afc_message;

/* ------------------------------------------------------------------ geometry */
typedef struct {
    long n;          /* nodes: panels + 1 */
    double *x, *y;   /* chord units, clockwise from the trailing edge along the lower surface,
                        leading edge at (0, 0), trailing edge at (1, 0) */
    char name[256];  /* label ("NACA 4415", a file's title line) */
} afc_airfoil;

/* A NACA 4- or 5-digit section with cosine spacing (Airfoil.naca). */
afc_status afc_airfoil_naca(const char *designation, long n_panels, int closed_te, afc_airfoil *out,
                            afc_message *msg);
/* A Selig or Lednicer .dat file (Airfoil.from_file); n_panels <= 0 keeps the file's points. */
afc_status afc_airfoil_file(const char *path, long n_panels, afc_airfoil *out, afc_message *msg);
/* A NACA designation or the path of a .dat file (Airfoil.from_spec); n_panels <= 0: the default. */
afc_status afc_airfoil_spec(const char *spec, long n_panels, afc_airfoil *out, afc_message *msg);
/* Points in either orientation (Airfoil.from_points); lines: source line numbers or NULL;
   n_panels <= 0 keeps the points. */
afc_status afc_airfoil_points(const double *x, const double *y, long n, const char *name, const char *source,
                              const long *lines, long n_panels, afc_airfoil *out, afc_message *msg);
/* The nodes (n each) of `base` with its flap deflected by delta [rad] about the hinge at
   hinge_x [1] on the mean line (flap.deflect). */
afc_status afc_airfoil_deflect(const afc_airfoil *base, double hinge_x, double delta, double *x, double *y,
                               afc_message *msg);
void afc_airfoil_free(afc_airfoil *a);

#define AFC_HINGE_MIN 0.5     /* supported hinge positions [chord fraction] (flap.HINGE_RANGE) */
#define AFC_HINGE_MAX 0.95
#define AFC_DELTA_MAX_DEG 25.0  /* largest supported |delta| [deg] (flap.DELTA_MAX) */

/* ------------------------------------------------------- the unsteady solver */
typedef struct {
    double hinge_x;      /* flap hinge [chord fraction] */
    double x_ref;        /* reference point [chord fraction]: u, w given there, q about it, CM about it */
    double chord;        /* [m] */
    double rho;          /* [kg/m^3] */
    int impulsive;       /* 0: steady start, 1: impulsive start (fluid at rest) */
    int free_wake;       /* 1: free wake, 0: prescribed (vortices stay in the still air) */
    double core_radius;  /* vortex core radius [chord fraction] */
    int vatistas;        /* 0: Lamb-Oseen core, 1: Vatistas (n = 2) */
    double tol;          /* shed panel tolerance: length (relative) and angle [rad] */
    long max_iter;       /* shed panel iteration limit */
    int merge;           /* far-wake merging on */
    double merge_near, merge_spacing, merge_power, merge_far;  /* [chords], wake.MergeSettings */
    long merge_every;    /* steps between merging passes */
    long cache_size;     /* flap angles whose bodies are kept */
    int extrapolated;    /* 1: the trailing-edge sheet on three panel levels, extrapolated (the
                            default); 0: the Hess-Smith sheet (unsteady_body.METHODS) */
} afc_solver_config;

/* The library's defaults (UnsteadyPanelSolver's keyword defaults). */
void afc_solver_config_default(afc_solver_config *c);

/* The kinematics at the end of a step: body-axis velocity of the reference point u, w [m/s]
   (x forward, z down), pitch rate q [rad/s] and pitch theta [rad] (nose up), flap angle delta
   [rad] (trailing edge up), upward gust velocity at the leading edge w_gust [m/s]. */
typedef struct {
    double u, w, q, theta, delta, w_gust;
} afc_kinematics;

/* The loads of a step (UnsteadyStep). */
typedef struct {
    double time;                                  /* [s] */
    double cl, cd, cm;                            /* far field [1] */
    double cl_pressure, cd_pressure, cm_pressure; /* pressure integral [1] */
    double alpha, speed;                          /* [rad], [m/s] */
    double gamma_bound, gamma_shed;               /* [m^2/s] */
    long iterations, n_wake;
} afc_step_result;

typedef struct afc_solver afc_solver;

/* A solver for `airfoil` (undeflected, chord units); the airfoil is copied. */
afc_status afc_solver_new(const afc_solver_config *config, const afc_airfoil *airfoil, afc_solver **out,
                          afc_message *msg);
void afc_solver_free(afc_solver *s);
/* The kinematics at t = 0 and the starting flow; *has_result is 0 for an impulsive start (no
   loads before the fluid moves). */
afc_status afc_solver_initialize(afc_solver *s, const afc_kinematics *k, afc_step_result *r, int *has_result,
                                 afc_message *msg);
/* Advance from t to t + dt [s] given the kinematics at t + dt. AFC_DISCARD or AFC_ERROR leave
   the state as it was. */
afc_status afc_solver_step(afc_solver *s, double dt, const afc_kinematics *k, afc_step_result *r,
                           afc_message *msg);
/* The pressure coefficients of the last result at the panel midpoints (*n of them), or NULL. */
const double *afc_solver_cp(const afc_solver *s, long *n);
int afc_solver_started(const afc_solver *s);
double afc_solver_time(const afc_solver *s);
double afc_solver_total_circulation(const afc_solver *s);
long afc_solver_wake_size(const afc_solver *s);
/* The free vortices (x, y [m], clockwise circulation [m^2/s]; up to cap of them), inertial
   (chord_frame 0) or in the chord frame (1); returns their number. */
long afc_solver_wake(const afc_solver *s, int chord_frame, double *x, double *y, double *g, long cap);
/* The body at flap angle delta: nodes (n + 1), midpoints and the factored source matrix (n x n,
   row-major) in metres; NULL on failure (msg says why). For the tests of the stages. */
const double *afc_solver_body(afc_solver *s, double delta, const char *what, long *size, afc_message *msg);

/* How many flap angles' bodies are kept (the cache of factored geometries). */
long afc_solver_cached_bodies(const afc_solver *s);
/* The velocity the body at flap angle delta with source strengths sigma [m/s] (n) and vortex
   strength gamma [m/s] induces at m chord-frame points [m], as a step takes it at the free
   vortices: from its multipole far away, from its panels near it. For the tests. */
afc_status afc_solver_body_velocity(afc_solver *s, double delta, const double *sigma, double gamma, long m,
                                    const double *px, const double *py, double *u, double *v, afc_message *msg);
/* The far wake's two merging passes over a block of k vortices (7 rows of k: x, y, g, u, v, u_prev,
   v_prev; rewritten in place), trailing edge te [m], chord [m], MergeSettings near, spacing,
   power, far, first offset: returns the count left (Wake.merge twice). For the tests. */
long afc_merge_block(long k, double *rows, const double te[2], double chord, const double settings[4], long first);

/* The evolving state as bytes: afc_solver_state_size, then afc_solver_save into a buffer of
   that size; afc_solver_restore checks everything it reads (sizes against this solver's
   panels, finite values, counts) and changes nothing when it refuses. */
size_t afc_solver_state_size(const afc_solver *s);
afc_status afc_solver_save(const afc_solver *s, unsigned char *buf, size_t size);
afc_status afc_solver_restore(afc_solver *s, const unsigned char *buf, size_t size, afc_message *msg);

/* ------------------------------------------ rigid body and typical section (RK4) */
#define AFC_MAX_SUBSTEPS 100000L  /* RK4 substeps in one step: more is a unit mistake (dynamics.MAX_SUBSTEPS) */

typedef struct {
    double mass, inertia, rho, chord, span, g;  /* [kg], [kg m^2], [kg/m^3], [m], [m], [m/s^2] */
} afc_body_parameters;

typedef struct {
    afc_body_parameters p;
    double max_substep;  /* [s] */
    double time;         /* [s] */
    double state[6];     /* u, w, q, theta, x_e, z_e */
} afc_rigid_body;

afc_status afc_rigid_body_init(afc_rigid_body *b, const afc_body_parameters *p, double u0, double w0, double q0,
                               double theta0, double x0, double h0, double max_substep, afc_message *msg);
afc_status afc_rigid_body_step(afc_rigid_body *b, double dt, double cl, double cd, double cm, afc_message *msg);
/* u, w, q, theta, x, z, h, h_dot, alpha, V (dynamics.OUTPUT_NAMES) */
void afc_rigid_body_outputs(const afc_rigid_body *b, double out[10]);
/* The normal load factor under CL, CD (dynamics.load_factor). */
double afc_load_factor(const afc_rigid_body *b, double cl, double cd);

typedef struct {
    double V, m, S, I, k_h, k_alpha, c_h, c_alpha;
} afc_section_parameters;

typedef struct {
    afc_section_parameters p;
    double max_substep, time;
    double state[4];  /* h, alpha, h_dot, alpha_dot */
} afc_typical_section;

afc_status afc_section_init(afc_typical_section *ts, const afc_section_parameters *p, double h0, double alpha0,
                            double h_dot0, double alpha_dot0, double max_substep, afc_message *msg);
afc_status afc_section_step(afc_typical_section *ts, double dt, double lift, double moment, double drag,
                            afc_message *msg);
/* u, w, q, theta, plunge, pitch, plunge_rate, pitch_rate */
void afc_section_outputs(const afc_typical_section *ts, double out[8]);

/* ---------------------------------------------------------------- controllers */
enum { AFC_BANG_BANG = 0, AFC_PID = 1, AFC_ALTITUDE = 2 };

typedef struct {
    int mode;
    double sample_time;
    long samples;
    /* bang-bang */
    double theta_ref, tolerance, delta_pos, delta_neg, delta_band;
    /* PID (the altitude hold's inner loop) */
    double kp, ki, kd, delta_trim, delta_min, delta_max, rate_limit, integral, last;
    /* altitude hold */
    double h_ref, kh, kh_dot, ki_h, theta_trim, theta_limit, h_integral, theta_cmd;
} afc_controller;

/* The parameters are the controller's fields above (mode, sample_time and the mode's own);
   checks them and clears the memory. */
afc_status afc_controller_init(afc_controller *c, afc_message *msg);
/* One sample: measurements theta [rad], q [rad/s], h [m], h_dot [m/s]; *delta the flap [rad]. */
afc_status afc_controller_update(afc_controller *c, double theta, double q, double h, double h_dot, double *delta,
                                 afc_message *msg);

/* ------------------------------------------------------------------ the build */
const char *afc_core_digest(void);  /* of the sources it was compiled from */
/* the sizes of the structs above as "airfoil=N message=N config=N kinematics=N result=N" */
void afc_core_layout(char *out, size_t n);

/* ------------------------------------------------- messages in the library's words */
/* Python's repr of a float ("0.1", "1e-05", "inf"), into out (at least 32 bytes). */
char *afc_repr(double x, char *out);

#endif
