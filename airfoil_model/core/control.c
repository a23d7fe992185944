/* The sampled flap controllers: the paper's bang-bang, a PID pitch hold with limits and
 * conditional integration, and an altitude hold around it (the numpy reference and its
 * docstrings: airfoil_model/control.py). The same operations in the same order. */
#include "internal.h"

static afc_status check_finite(afc_message *msg, const char *name, double v)
{
    char r[40];
    return isfinite(v) ? AFC_OK : afc_fail(msg, AFC_ERROR, "controller %s = %s is not finite", name, afc_repr(v, r));
}

static afc_status check_positive(afc_message *msg, const char *name, double v)
{
    char r[40];
    return isfinite(v) && v > 0 ? AFC_OK
                                : afc_fail(msg, AFC_ERROR, "controller %s = %s must be finite and > 0", name,
                                           afc_repr(v, r));
}

static double py_max(double a, double b) { return b > a ? b : a; }  /* Python's max(a, b) */
static double py_min(double a, double b) { return b < a ? b : a; }

/* PIDController.__init__'s checks and memory */
static afc_status pid_init(afc_controller *c, afc_message *msg)
{
    char r1[40], r2[40];
    afc_status st;
    if ((st = check_finite(msg, "theta_ref", c->theta_ref)) || (st = check_finite(msg, "kp", c->kp)) ||
        (st = check_finite(msg, "ki", c->ki)) || (st = check_finite(msg, "kd", c->kd)) ||
        (st = check_finite(msg, "delta_trim", c->delta_trim)))
        return st;
    if (!(isfinite(c->delta_min) && isfinite(c->delta_max) && c->delta_min < c->delta_max))
        return afc_fail(msg, AFC_ERROR, "controller limits delta_min = %s, delta_max = %s must be finite with "
                        "delta_min < delta_max", afc_repr(c->delta_min, r1), afc_repr(c->delta_max, r2));
    if (!(c->rate_limit > 0))
        return afc_fail(msg, AFC_ERROR, "controller rate_limit = %s must be > 0", afc_repr(c->rate_limit, r1));
    if ((st = check_positive(msg, "sample_time", c->sample_time)))
        return st;
    c->integral = 0.0;
    c->last = py_min(py_max(c->delta_trim, c->delta_min), c->delta_max);  /* np.clip */
    return AFC_OK;
}

afc_status afc_controller_init(afc_controller *c, afc_message *msg)
{
    char r[40];
    afc_status st;
    c->samples = 0;
    switch (c->mode) {
    case AFC_BANG_BANG:
        if ((st = check_finite(msg, "theta_ref", c->theta_ref)) || (st = check_finite(msg, "tolerance", c->tolerance)))
            return st;
        if (c->tolerance < 0)
            return afc_fail(msg, AFC_ERROR, "controller tolerance = %s must be >= 0", afc_repr(c->tolerance, r));
        if ((st = check_finite(msg, "delta_pos", c->delta_pos)) || (st = check_finite(msg, "delta_neg", c->delta_neg)) ||
            (st = check_finite(msg, "delta_band", c->delta_band)))
            return st;
        return check_positive(msg, "sample_time", c->sample_time);
    case AFC_PID:
        return pid_init(c, msg);
    case AFC_ALTITUDE: {
        const double theta_ref = c->theta_ref;
        c->theta_ref = 0.0;  /* the inner loop's own reference (pid(0.0)), checked first as the FMU builds it */
        if ((st = pid_init(c, msg)))
            return st;
        c->theta_ref = theta_ref;
        if ((st = check_finite(msg, "h_ref", c->h_ref)) || (st = check_finite(msg, "kh", c->kh)) ||
            (st = check_finite(msg, "kh_dot", c->kh_dot)) || (st = check_finite(msg, "ki_h", c->ki_h)) ||
            (st = check_finite(msg, "theta_trim", c->theta_trim)) || (st = check_positive(msg, "theta_limit", c->theta_limit)))
            return st;
        c->h_integral = 0.0;
        c->theta_cmd = c->theta_trim;
        return AFC_OK;
    }
    default:
        return afc_fail(msg, AFC_ERROR, "controller mode %d is not bang-bang, PID or altitude hold", c->mode);
    }
}

/* PIDController.command: one sample on an error [rad] and the pitch rate [rad/s] */
static double pid_command(afc_controller *c, double error, double q)
{
    const double candidate = c->integral + c->sample_time * error;
    const double raw = c->delta_trim + c->kp * error + c->ki * candidate - c->kd * q;
    double lo = c->delta_min, hi = c->delta_max;
    if (isfinite(c->rate_limit) && c->samples > 0) {
        const double step = c->rate_limit * c->sample_time;
        lo = py_max(lo, c->last - step), hi = py_min(hi, c->last + step);
    }
    const double out = py_min(py_max(raw, lo), hi);
    const int pushing = (raw > hi && c->ki * error > 0) || (raw < lo && c->ki * error < 0);
    if (!pushing)  /* conditional integration (anti_windup) */
        c->integral = candidate;
    c->last = out;
    return out;
}

afc_status afc_controller_update(afc_controller *c, double theta, double q, double h, double h_dot, double *delta,
                                 afc_message *msg)
{
    afc_status st;
    if ((st = check_finite(msg, "input theta", theta)) || (st = check_finite(msg, "input q", q)) ||
        (st = check_finite(msg, "input h", h)) || (st = check_finite(msg, "input h_dot", h_dot)))
        return st;
    switch (c->mode) {
    case AFC_BANG_BANG:
        *delta = theta < c->theta_ref - c->tolerance ? c->delta_pos
                 : theta > c->theta_ref + c->tolerance ? c->delta_neg : c->delta_band;
        break;
    case AFC_PID:
        *delta = pid_command(c, c->theta_ref - theta, q);
        break;
    default: {  /* altitude hold: the outer loop sets the pitch reference of the inner PID */
        const double err_h = c->h_ref - h;
        const double candidate = c->h_integral + c->sample_time * err_h;
        const double raw = c->theta_trim + c->kh * err_h - c->kh_dot * h_dot + c->ki_h * candidate;
        const double lo = c->theta_trim - c->theta_limit, hi = c->theta_trim + c->theta_limit;
        const double theta_ref = py_min(py_max(raw, lo), hi);
        if (!((raw > hi && err_h > 0) || (raw < lo && err_h < 0)))
            c->h_integral = candidate;
        *delta = pid_command(c, theta_ref - theta, q);
        c->theta_cmd = theta_ref;
    }
    }
    c->samples += 1;
    return AFC_OK;
}
