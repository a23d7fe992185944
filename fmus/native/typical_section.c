/* TypicalSection, standalone: the pitch-plunge section of the model core (RK4, the loads held over
 * a step) behind the FMI front end (the twin of fmus/typical_section.py). */
#include "afc_vr.h"
#include "native.h"

typedef struct {
    afc_typical_section section;
} section;

static void publish(afc_native *n)
{
    const section *s = n->data;
    double out[8];
    afc_section_outputs(&s->section, out);
    static const unsigned vrs[8] = {VR_u, VR_w, VR_q, VR_theta, VR_plunge, VR_pitch, VR_plunge_rate, VR_pitch_rate};
    for (int i = 0; i < 8; i++)
        REAL(n, vrs[i]) = out[i];
}

static afc_status build(afc_native *n, afc_message *msg)
{
    section *s = n->data;
    const afc_section_parameters p = {REAL(n, VR_V), REAL(n, VR_m), REAL(n, VR_S), REAL(n, VR_I), REAL(n, VR_k_h),
                                      REAL(n, VR_k_alpha), REAL(n, VR_c_h), REAL(n, VR_c_alpha)};
    afc_status st = afc_section_init(&s->section, &p, REAL(n, VR_h0), REAL(n, VR_alpha0), REAL(n, VR_h_dot0),
                                     REAL(n, VR_alpha_dot0), REAL(n, VR_max_substep), msg);
    if (!st)
        publish(n);  /* the initial state, known in Initialization Mode */
    return st;
}

static afc_status advance(afc_native *n, double t, double h, afc_message *msg)
{
    (void)t;
    section *s = n->data;
    afc_status st = afc_section_step(&s->section, h, REAL(n, VR_L), REAL(n, VR_M), REAL(n, VR_D), msg);
    if (!st)
        publish(n);
    return st;
}

static void save(const afc_native *n, afc_writer *w)
{
    const section *s = n->data;
    afc_put_f64(w, s->section.time);
    afc_put_f64s(w, s->section.state, 4);
}

static afc_status restore(afc_native *n, afc_reader *r, afc_message *msg)
{
    section *s = n->data;
    double v[5];
    afc_status st = afc_read_numbers(r, v, 5, "typical section state", msg);
    if (st)
        return st;
    s->section.time = v[0];
    memcpy(s->section.state, v + 1, sizeof s->section.state);
    return AFC_OK;
}

const afc_native_model AFC_NATIVE_MODEL = {sizeof(section), build, advance, NULL, save, restore, NULL};
