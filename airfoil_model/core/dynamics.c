/* The rigid body in the vertical plane and the typical section, each stepped with classical RK4 in
 * equal substeps with the loads held over a step (the numpy reference: airfoil_model/dynamics.py,
 * typical_section.py, which state the equations). The operations are the reference's, in its
 * order, so the results are its own to the bit where the C library is the same. */
#include "internal.h"

#define G0 9.80665  /* standard gravity [m/s^2] (dynamics.G0) */

/* rk4_step for a state of m <= 6 values */
typedef void (*rates_fn)(const double *y, double *dy, const void *ctx);

static void rk4(rates_fn f, const void *ctx, double *y, int m, double dt)
{
    double k1[6], k2[6], k3[6], k4[6], t[6];
    const double half = 0.5 * dt, sixth = dt / 6.0;
    f(y, k1, ctx);
    for (int i = 0; i < m; i++)
        t[i] = y[i] + half * k1[i];
    f(t, k2, ctx);
    for (int i = 0; i < m; i++)
        t[i] = y[i] + half * k2[i];
    f(t, k3, ctx);
    for (int i = 0; i < m; i++)
        t[i] = y[i] + dt * k3[i];
    f(t, k4, ctx);
    for (int i = 0; i < m; i++)
        y[i] = y[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/* integrate_held: the state y (m <= 6 values, changed only on success) after dt of dy/dt = f(y)
   with the inputs held (named, checked finite), in ceil(dt / max_substep) equal RK4 substeps;
   `what` names the model and `time` is the step's start in the message of a failure. */
static afc_status integrate_held(rates_fn f, const void *ctx, double *y, int m, double dt, double max_substep,
                                 const char *const *names, const double *held, int n_held, const char *what,
                                 double time, afc_message *msg)
{
    char r1[40], r2[40];
    if (!(isfinite(dt) && dt > 0))
        return afc_fail(msg, AFC_ERROR, "step dt = %s must be finite and > 0", afc_repr(dt, r1));
    for (int i = 0; i < n_held; i++)
        if (!isfinite(held[i]))
            return afc_fail(msg, AFC_ERROR, "input %s = %s is not finite", names[i], afc_repr(held[i], r1));
    double n = ceil(dt / max_substep - 1e-12);
    if (n < 1)
        n = 1;
    if (n > (double)AFC_MAX_SUBSTEPS)
        return afc_fail(msg, AFC_ERROR, "step dt = %s s needs %.0f RK4 substeps of at most max_substep = %s s "
                        "(limit %ld)", afc_repr(dt, r1), n, afc_repr(max_substep, r2), AFC_MAX_SUBSTEPS);
    const double h = dt / n;
    double z[6];
    memcpy(z, y, (size_t)m * sizeof(double));
    for (long i = 0; i < (long)n; i++)
        rk4(f, ctx, z, m, h);
    for (int i = 0; i < m; i++)
        if (!isfinite(z[i]))
            return afc_fail(msg, AFC_ERROR, "%s state became non-finite at t = %g s", what, time + dt);
    memcpy(y, z, (size_t)m * sizeof(double));
    return AFC_OK;
}

/* ------------------------------------------------------------ the rigid body */
typedef struct {
    const afc_body_parameters *p;
    double cl, cd, cm;
} body_loads;

/* dynamics._rates */
static void body_rates(const double *y, double *dy, const void *ctx)
{
    const body_loads *l = ctx;
    const afc_body_parameters *p = l->p;
    const double u = y[0], w = y[1], q = y[2], theta = y[3];
    const double v2 = u * u + w * w, alpha = atan2(w, u);
    const double qbar_s = 0.5 * p->rho * v2 * (p->chord * p->span);
    const double lift = qbar_s * l->cl, drag = qbar_s * l->cd, ca = cos(alpha), sa = sin(alpha);
    const double x_force = lift * sa - drag * ca, z_force = -lift * ca - drag * sa;
    const double c = cos(theta), s = sin(theta);
    dy[0] = x_force / p->mass - p->g * s - q * w;
    dy[1] = z_force / p->mass + p->g * c + q * u;
    dy[2] = qbar_s * p->chord * l->cm / p->inertia;
    dy[3] = q;
    dy[4] = u * c + w * s;
    dy[5] = -u * s + w * c;
}

afc_status afc_rigid_body_init(afc_rigid_body *b, const afc_body_parameters *p, double u0, double w0, double q0,
                               double theta0, double x0, double h0, double max_substep, afc_message *msg)
{
    char r[40];
    const char *names[5] = {"mass", "inertia", "rho", "chord", "span"};
    const double values[5] = {p->mass, p->inertia, p->rho, p->chord, p->span};
    for (int i = 0; i < 5; i++)
        if (!(isfinite(values[i]) && values[i] > 0))
            return afc_fail(msg, AFC_ERROR, "body parameter %s = %s must be finite and > 0", names[i],
                            afc_repr(values[i], r));
    if (!isfinite(p->g) || p->g < 0)
        return afc_fail(msg, AFC_ERROR, "body parameter g = %s must be finite and >= 0", afc_repr(p->g, r));
    if (!(isfinite(max_substep) && max_substep > 0))
        return afc_fail(msg, AFC_ERROR, "max_substep = %s must be finite and > 0", afc_repr(max_substep, r));
    const double state[6] = {u0, w0, q0, theta0, x0, -h0};
    for (int i = 0; i < 6; i++)
        if (!isfinite(state[i])) {
            static const char *const s_names[6] = {"u", "w", "q", "theta", "x_e", "z_e"};
            char text[600] = "{", v[40];
            for (int k = 0; k < 6; k++) {
                size_t at = strlen(text);
                snprintf(text + at, sizeof text - at, "%s'%s': np.float64(%s)", k ? ", " : "", s_names[k],
                         afc_repr(state[k], v));
            }
            return afc_fail(msg, AFC_ERROR, "initial state %s} is not finite", text);
        }
    b->p = *p;
    b->max_substep = max_substep;
    b->time = 0.0;
    memcpy(b->state, state, sizeof state);
    return AFC_OK;
}

afc_status afc_rigid_body_step(afc_rigid_body *b, double dt, double cl, double cd, double cm, afc_message *msg)
{
    static const char *const names[3] = {"CL", "CD", "CM"};
    const double held[3] = {cl, cd, cm};
    const body_loads loads = {&b->p, cl, cd, cm};
    afc_status st = integrate_held(body_rates, &loads, b->state, 6, dt, b->max_substep, names, held, 3, "body",
                                   b->time, msg);
    if (!st)
        b->time += dt;
    return st;
}

void afc_rigid_body_outputs(const afc_rigid_body *b, double out[10])
{
    const double u = b->state[0], w = b->state[1], theta = b->state[3], z = b->state[5];
    out[0] = u, out[1] = w, out[2] = b->state[2], out[3] = theta, out[4] = b->state[4], out[5] = z, out[6] = -z;
    out[7] = u * sin(theta) - w * cos(theta);
    out[8] = atan2(w, u);
    out[9] = afc_py_hypot(u, w);
}

double afc_load_factor(const afc_rigid_body *b, double cl, double cd)
{
    const double u = b->state[0], w = b->state[1];
    const afc_body_parameters *p = &b->p;
    return 0.5 * p->rho * (p->chord * p->span) * afc_py_hypot(u, w) * (cl * u + cd * w) /
           (p->mass * (p->g > 0 ? p->g : G0));
}

/* ---------------------------------------------------------- the typical section */
typedef struct {
    const afc_section_parameters *p;
    double lift, moment, drag;
} section_loads;

/* typical_section.derivatives (Cramer's rule on the mass matrix) */
static void section_rates(const double *y, double *dy, const void *ctx)
{
    const section_loads *l = ctx;
    const afc_section_parameters *p = l->p;
    const double h = y[0], a = y[1], hd = y[2], ad = y[3];
    const double plunge_force = -(l->lift * p->V + l->drag * hd) / afc_py_hypot(p->V, hd);
    const double f_h = plunge_force - p->c_h * hd - p->k_h * h;
    const double f_a = l->moment - p->c_alpha * ad - p->k_alpha * a;
    const double det = p->m * p->I - p->S * p->S;
    dy[0] = hd, dy[1] = ad;
    dy[2] = (p->I * f_h - p->S * f_a) / det;
    dy[3] = (p->m * f_a - p->S * f_h) / det;
}

afc_status afc_section_init(afc_typical_section *ts, const afc_section_parameters *p, double h0, double alpha0,
                            double h_dot0, double alpha_dot0, double max_substep, afc_message *msg)
{
    char r[40], r2[40];
    const char *names[8] = {"V", "m", "S", "I", "k_h", "k_alpha", "c_h", "c_alpha"};
    const double v[8] = {p->V, p->m, p->S, p->I, p->k_h, p->k_alpha, p->c_h, p->c_alpha};
    for (int i = 0; i < 8; i++)
        if (!isfinite(v[i]))
            return afc_fail(msg, AFC_ERROR, "typical section %s = %s is not finite", names[i], afc_repr(v[i], r));
    const int positive[5] = {0, 1, 3, 4, 5};
    for (int k = 0; k < 5; k++)
        if (v[positive[k]] <= 0)
            return afc_fail(msg, AFC_ERROR, "typical section %s = %s must be > 0", names[positive[k]],
                            afc_repr(v[positive[k]], r));
    for (int i = 6; i < 8; i++)
        if (v[i] < 0)
            return afc_fail(msg, AFC_ERROR, "typical section %s = %s must be >= 0", names[i], afc_repr(v[i], r));
    if (p->S * p->S >= p->m * p->I)
        return afc_fail(msg, AFC_ERROR, "typical section S^2 = %g >= m I = %g: the mass matrix is not positive "
                        "definite (S = m x_cg, I >= m x_cg^2)", p->S * p->S, p->m * p->I);
    if (!(isfinite(max_substep) && max_substep > 0))
        return afc_fail(msg, AFC_ERROR, "max_substep = %s must be finite and > 0", afc_repr(max_substep, r));
    const double state[4] = {h0, alpha0, h_dot0, alpha_dot0};
    for (int i = 0; i < 4; i++)
        if (!isfinite(state[i])) {
            static const char *const s_names[4] = {"h", "alpha", "h_dot", "alpha_dot"};
            char text[400] = "{";
            for (int k = 0; k < 4; k++) {
                size_t at = strlen(text);
                snprintf(text + at, sizeof text - at, "%s'%s': np.float64(%s)", k ? ", " : "", s_names[k],
                         afc_repr(state[k], r2));
            }
            return afc_fail(msg, AFC_ERROR, "initial state %s} is not finite", text);
        }
    ts->p = *p;
    ts->max_substep = max_substep;
    ts->time = 0.0;
    memcpy(ts->state, state, sizeof state);
    return AFC_OK;
}

afc_status afc_section_step(afc_typical_section *ts, double dt, double lift, double moment, double drag,
                            afc_message *msg)
{
    static const char *const names[3] = {"L", "M", "D"};
    const double held[3] = {lift, moment, drag};
    const section_loads loads = {&ts->p, lift, moment, drag};
    afc_status st = integrate_held(section_rates, &loads, ts->state, 4, dt, ts->max_substep, names, held, 3,
                                   "typical section", ts->time, msg);
    if (!st)
        ts->time += dt;
    return st;
}

void afc_section_outputs(const afc_typical_section *ts, double out[8])
{
    const double h = ts->state[0], a = ts->state[1], hd = ts->state[2], ad = ts->state[3];
    const double c = cos(a), s = sin(a), V = ts->p.V;
    out[0] = V * c - hd * s, out[1] = V * s + hd * c, out[2] = ad, out[3] = a;
    out[4] = h, out[5] = a, out[6] = hd, out[7] = ad;
}
