/* Controller, standalone: the sampled flap controllers of the model core behind the FMI front end
 * (the twin of fmus/controller.py: the samples k Ts in [t, t + h) are taken from the inputs set at
 * t). */
#include "afc_vr.h"
#include "native.h"

#define MAX_SAMPLES_PER_STEP 100000.0  /* more in one communication step is a unit mistake */

typedef struct {
    afc_controller c;
} controller;

static afc_status sample(afc_native *n, afc_message *msg)
{
    controller *k = n->data;
    double delta;
    afc_status st = afc_controller_update(&k->c, REAL(n, VR_theta), REAL(n, VR_q), REAL(n, VR_h), REAL(n, VR_h_dot),
                                          &delta, msg);
    if (!st)
        REAL(n, VR_delta) = delta;
    return st;
}

static afc_status build(afc_native *n, afc_message *msg)
{
    controller *k = n->data;
    afc_controller *c = &k->c;
    const char *mode = STR(n, VR_mode);
    char r[300];
    memset(c, 0, sizeof *c);
    c->mode = !strcmp(mode, "bangbang") ? AFC_BANG_BANG : !strcmp(mode, "pid") ? AFC_PID
              : !strcmp(mode, "altitude") ? AFC_ALTITUDE : -1;
    if (c->mode < 0)
        return afc_fail(msg, AFC_ERROR, "parameter mode = %s: expected bangbang, pid or altitude",
                        afc_repr_str(mode, -1, r, sizeof r));
    c->sample_time = REAL(n, VR_sample_time);
    c->theta_ref = REAL(n, VR_theta_ref);
    c->tolerance = REAL(n, VR_tolerance);
    c->delta_pos = REAL(n, VR_delta_pos), c->delta_neg = REAL(n, VR_delta_neg), c->delta_band = REAL(n, VR_delta_band);
    c->kp = REAL(n, VR_kp), c->ki = REAL(n, VR_ki), c->kd = REAL(n, VR_kd), c->delta_trim = REAL(n, VR_delta_trim);
    c->delta_min = REAL(n, VR_delta_min), c->delta_max = REAL(n, VR_delta_max), c->rate_limit = REAL(n, VR_rate_limit);
    c->h_ref = REAL(n, VR_h_ref), c->kh = REAL(n, VR_kh), c->kh_dot = REAL(n, VR_kh_dot), c->ki_h = REAL(n, VR_ki_h);
    c->theta_trim = REAL(n, VR_theta_trim), c->theta_limit = REAL(n, VR_theta_limit);
    afc_status st = afc_controller_init(c, msg);
    return st ? st : sample(n, msg);  /* the sample at the start time */
}

static afc_status advance(afc_native *n, double t, double h, afc_message *msg)
{
    controller *k = n->data;
    char rh[40], rt[40], rs[40];
    const double end = t + h - n->start, ts = k->c.sample_time;
    if ((end - (double)k->c.samples * ts) / ts > MAX_SAMPLES_PER_STEP)
        return afc_fail(msg, AFC_ERROR, "step h = %s s from t = %s s spans more than %.0f samples of sample_time = %s s",
                        afc_repr(h, rh), afc_repr(t, rt), MAX_SAMPLES_PER_STEP, afc_repr(ts, rs));
    afc_status st = AFC_OK;
    while (!st && (double)k->c.samples * ts < end - 1e-9 * ts)
        st = sample(n, msg);
    return st;
}

static void save(const afc_native *n, afc_writer *w)
{
    const afc_controller *c = &((const controller *)n->data)->c;
    const double memory[5] = {(double)c->samples, c->integral, c->last, c->h_integral, c->theta_cmd};
    afc_put_f64s(w, memory, 5);
}

static afc_status restore(afc_native *n, afc_reader *r, afc_message *msg)
{
    afc_controller *c = &((controller *)n->data)->c;
    double v[5];
    char text[40];
    afc_status st = afc_read_numbers(r, v, 5, "the controller's state", msg);
    if (st)
        return st;
    if (v[0] < 0 || v[0] != floor(v[0]) || v[0] > 9007199254740992.0)
        return afc_fail(msg, AFC_ERROR, "the controller's sample count %s is not a count", afc_repr(v[0], text));
    c->samples = (long)v[0], c->integral = v[1], c->last = v[2], c->h_integral = v[3], c->theta_cmd = v[4];
    return AFC_OK;
}

const afc_native_model AFC_NATIVE_MODEL = {sizeof(controller), build, advance, NULL, save, restore, NULL};
