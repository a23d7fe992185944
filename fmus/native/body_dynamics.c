/* BodyDynamics, standalone: the rigid body of the model core (RK4, the loads held over a step)
 * behind the FMI front end (the twin of fmus/body_dynamics.py). */
#include "afc_vr.h"
#include "native.h"

typedef struct {
    afc_rigid_body body;
} body;

/* the state's outputs and the load factor under the loads CL, CD */
static void publish(afc_native *n)
{
    const body *b = n->data;
    double out[10];
    afc_rigid_body_outputs(&b->body, out);
    static const unsigned vrs[10] = {VR_u, VR_w, VR_q, VR_theta, VR_x, VR_z, VR_h, VR_h_dot, VR_alpha, VR_V};
    for (int i = 0; i < 10; i++)
        REAL(n, vrs[i]) = out[i];
    REAL(n, VR_n_z) = afc_load_factor(&b->body, REAL(n, VR_CL), REAL(n, VR_CD));
}

static afc_status build(afc_native *n, afc_message *msg)
{
    body *b = n->data;
    const afc_body_parameters p = {REAL(n, VR_m), REAL(n, VR_I), REAL(n, VR_rho), REAL(n, VR_chord),
                                   REAL(n, VR_span), REAL(n, VR_g)};
    afc_status st = afc_rigid_body_init(&b->body, &p, REAL(n, VR_u0), REAL(n, VR_w0), REAL(n, VR_q0),
                                        REAL(n, VR_theta0), REAL(n, VR_x0), REAL(n, VR_h0), REAL(n, VR_max_substep),
                                        msg);
    if (!st)
        publish(n);  /* the initial state, known in Initialization Mode */
    return st;
}

static afc_status advance(afc_native *n, double t, double h, afc_message *msg)
{
    (void)t;
    body *b = n->data;
    afc_status st = afc_rigid_body_step(&b->body, h, REAL(n, VR_CL), REAL(n, VR_CD), REAL(n, VR_CM), msg);
    if (!st)
        publish(n);
    return st;
}

static void save(const afc_native *n, afc_writer *w)
{
    const body *b = n->data;
    afc_put_f64(w, b->body.time);
    afc_put_f64s(w, b->body.state, 6);
}

static afc_status restore(afc_native *n, afc_reader *r, afc_message *msg)
{
    body *b = n->data;
    double v[7];
    afc_status st = afc_read_numbers(r, v, 7, "the body's state", msg);
    if (st)
        return st;
    b->body.time = v[0];
    memcpy(b->body.state, v + 1, sizeof b->body.state);
    return AFC_OK;
}

const afc_native_model AFC_NATIVE_MODEL = {sizeof(body), build, advance, NULL, save, restore, NULL};
