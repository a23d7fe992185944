/* Aerodynamics, standalone: the unsteady panel solver of the model core behind the FMI front end
 * (the twin of fmus/aerodynamics.py, whose docstring states the behaviour: a state of rest until
 * the airspeed first becomes positive, then the flow starts there; once it runs, a step to zero
 * airspeed is discarded and reversed flow refused). */
#include "afc_vr.h"
#include "native.h"

#ifdef VR_cp
/* The FMI 3.0 FMU's arrays (afc_vr.h names them there only): cp of the last published result is
   kept (and saved in the FMU state); the contour and the wake are read from the solver when a
   host asks for them. */
typedef struct {
    double *cp;            /* n_panels values, 0 before the flow starts */
    long n;
    double delta;          /* the flap angle of the published result [rad] */
    double *out;           /* the array handed out last */
    size_t out_cap;
    double *wake;          /* the whole wake, x, y, gamma, when it outgrows wake_capacity */
    size_t wake_cap;
    long warned;           /* the wake size last warned about (0: none) */
} arrays;
#endif

typedef struct {
    afc_solver *solver;
    /* the parameters the solver was made from (a master may iterate in Initialization Mode:
       the geometry is made once) */
    int has_key;
    char *key_strings[5];
    long long key_ints[3];
    double key_reals[6];
    int flowing;
    double area_q, chord;  /* dynamic pressure times reference area per (m/s)^2 [kg/m], chord [m] */
#ifdef VR_cp
    arrays arr;
#endif
} aero;

static const unsigned KEY_STRINGS[5] = {VR_airfoil, VR_start_mode, VR_wake_model, VR_kernels, VR_method};
static const unsigned KEY_INTS[3] = {VR_n_panels, VR_shed_max_iter, VR_wake_merge};
static const unsigned KEY_REALS[6] = {VR_hinge_x, VR_x_cg, VR_chord, VR_rho, VR_core_radius, VR_shed_tol};

static int same_key(const afc_native *n, const aero *a)
{
    if (!a->has_key)
        return 0;
    for (int i = 0; i < 5; i++)
        if (strcmp(STR(n, KEY_STRINGS[i]), a->key_strings[i]) != 0)
            return 0;
    for (int i = 0; i < 3; i++)
        if (INT(n, KEY_INTS[i]) != a->key_ints[i])
            return 0;
    for (int i = 0; i < 6; i++)
        if (memcmp(&REAL(n, KEY_REALS[i]), &a->key_reals[i], sizeof(double)) != 0)
            return 0;
    return 1;
}

static void forget(aero *a)
{
    afc_solver_free(a->solver);
    a->solver = NULL;
    for (int i = 0; i < 5; i++) {
        free(a->key_strings[i]);
        a->key_strings[i] = NULL;
    }
    a->has_key = 0;
}

static void release(afc_native *n)
{
    aero *a = n->data;
    forget(a);
#ifdef VR_cp
    free(a->arr.cp), free(a->arr.out), free(a->arr.wake);
    memset(&a->arr, 0, sizeof a->arr);
#endif
}

/* _airspeed */
static afc_status airspeed(double u, double w, int running, double *speed, afc_message *msg)
{
    char ru[40], rw[40];
    if (u < 0)
        return afc_fail(msg, AFC_ERROR, "reversed flow (u = %s m/s, w = %s m/s): the relative wind must come from "
                        "ahead of the leading edge (u >= 0)", afc_repr(u, ru), afc_repr(w, rw));
    *speed = afc_py_hypot(u, w);
    if (running && *speed <= 0)
        return afc_fail(msg, AFC_DISCARD, "airspeed is zero (u = %s, w = %s) after the flow has started",
                        afc_repr(u, ru), afc_repr(w, rw));
    return AFC_OK;
}

#ifdef VR_cp
/* The published result's cp (solver NULL: the air at rest, 0) and flap angle. */
static void keep_cp(afc_native *n, const afc_solver *solver)
{
    aero *a = n->data;
    long count = 0;
    const double *cp = solver ? afc_solver_cp(solver, &count) : NULL;
    for (long i = 0; i < a->arr.n; i++)
        a->arr.cp[i] = cp && i < count ? cp[i] : 0.0;
    a->arr.delta = REAL(n, VR_delta);
}
#endif

/* _publish: the loads of a result, or (r NULL) of the air at rest */
static void publish(afc_native *n, const afc_step_result *r, double u, double w)
{
    const aero *a = n->data;
    double *v = n->real;
    if (!r) {
        v[VR_CL] = v[VR_CD] = v[VR_CM] = v[VR_CL_pressure] = v[VR_CD_pressure] = v[VR_CM_pressure] = 0.0;
        v[VR_alpha] = atan2(w, u), v[VR_V] = afc_py_hypot(u, w);
        v[VR_L] = v[VR_D] = v[VR_M] = v[VR_Gamma] = 0.0;
        INT(n, VR_n_wake) = INT(n, VR_shed_iterations) = 0;
#ifdef VR_cp
        keep_cp(n, NULL);
#endif
        return;
    }
#ifdef VR_cp
    keep_cp(n, a->solver);
#endif
    const double qs = a->area_q * (u * u + w * w);
    v[VR_CL] = r->cl, v[VR_CD] = r->cd, v[VR_CM] = r->cm;
    v[VR_CL_pressure] = r->cl_pressure, v[VR_CD_pressure] = r->cd_pressure, v[VR_CM_pressure] = r->cm_pressure;
    v[VR_alpha] = r->alpha, v[VR_V] = r->speed;
    v[VR_L] = qs * r->cl, v[VR_D] = qs * r->cd, v[VR_M] = qs * a->chord * r->cm, v[VR_Gamma] = r->gamma_bound;
    INT(n, VR_n_wake) = r->n_wake;
    INT(n, VR_shed_iterations) = r->iterations;
}

static afc_kinematics inputs(const afc_native *n)
{
    return (afc_kinematics){REAL(n, VR_u), REAL(n, VR_w), REAL(n, VR_q), REAL(n, VR_theta), REAL(n, VR_delta),
                            REAL(n, VR_w_gust)};
}

/* _start: the flow starts, at the end of this step (steady) or from its beginning (impulsive;
   h > 0 in a step, 0 in Initialization Mode). */
static afc_status start(afc_native *n, const afc_kinematics *k, double h, afc_message *msg)
{
    aero *a = n->data;
    afc_step_result r;
    int has = 0;
    afc_status st = afc_solver_initialize(a->solver, k, &r, &has, msg);
    if (st)
        return st;
    if (!has && h > 0 && (st = afc_solver_step(a->solver, h, k, &r, msg)))
        return st;
    a->flowing = 1;
    publish(n, has || h > 0 ? &r : NULL, k->u, k->w);
    return AFC_OK;
}

static afc_status make_solver(afc_native *n, afc_message *msg)
{
    aero *a = n->data;
    char r[300];
    afc_airfoil airfoil;
    afc_status st = afc_airfoil_spec(STR(n, VR_airfoil), (long)INT(n, VR_n_panels), &airfoil, msg);
    if (st)
        return st;
    afc_solver_config c;
    afc_solver_config_default(&c);
    c.merge = INT(n, VR_wake_merge) != 0;
    const char *start_mode = STR(n, VR_start_mode), *wake = STR(n, VR_wake_model), *kernels = STR(n, VR_kernels);
    const char *method = STR(n, VR_method);
    if ((st = afc_param(n, VR_hinge_x, 0, 1, AFC_HINGE_MIN, AFC_HINGE_MAX, &c.hinge_x, msg)) ||
        (st = afc_param(n, VR_x_cg, 0, 1, -1.0, 2.0, &c.x_ref, msg)) ||
        (st = afc_param(n, VR_chord, 1, 0, 0, 0, &c.chord, msg)) || (st = afc_param(n, VR_rho, 1, 0, 0, 0, &c.rho, msg)) ||
        (st = afc_param(n, VR_core_radius, 1, 0, 0, 0, &c.core_radius, msg)) ||
        (st = afc_param(n, VR_shed_tol, 1, 0, 0, 0, &c.tol, msg)))
        goto done;
    /* UnsteadyPanelSolver's own checks */
    if (strcmp(start_mode, "steady") && strcmp(start_mode, "impulsive")) {
        st = afc_fail(msg, AFC_ERROR, "start = %s: expected 'steady' or 'impulsive'", afc_repr_str(start_mode, -1, r, sizeof r));
        goto done;
    }
    if (strcmp(wake, "free") && strcmp(wake, "prescribed")) {
        st = afc_fail(msg, AFC_ERROR, "wake = %s: expected 'free' or 'prescribed'", afc_repr_str(wake, -1, r, sizeof r));
        goto done;
    }
    if (!strcmp(kernels, "numpy")) {
        st = afc_fail(msg, AFC_ERROR, "kernels = 'numpy': this standalone FMU has no numpy stages (they run in "
                      "Python): use 'auto' or 'compiled' here, or the Python FMUs for the numpy reference");
        goto done;
    }
    if (strcmp(kernels, "auto") && strcmp(kernels, "compiled")) {
        st = afc_fail(msg, AFC_ERROR, "kernels = %s: expected 'compiled' or 'numpy'", afc_repr_str(kernels, -1, r, sizeof r));
        goto done;
    }
    if (strcmp(method, "extrapolated") && strcmp(method, "hess-smith")) {
        st = afc_fail(msg, AFC_ERROR, "method = %s: expected one of 'extrapolated', 'hess-smith'",
                      afc_repr_str(method, -1, r, sizeof r));
        goto done;
    }
    c.extrapolated = !strcmp(method, "extrapolated");
    c.impulsive = !strcmp(start_mode, "impulsive");
    c.free_wake = !strcmp(wake, "free");
    c.max_iter = (long)INT(n, VR_shed_max_iter);
    forget(a);
    if ((st = afc_solver_new(&c, &airfoil, &a->solver, msg)))
        goto done;
    for (int i = 0; i < 5; i++)
        if (!(a->key_strings[i] = strdup(STR(n, KEY_STRINGS[i])))) {
            forget(a);
            st = afc_fail(msg, AFC_NO_MEMORY, "out of memory");
            goto done;
        }
    for (int i = 0; i < 3; i++)
        a->key_ints[i] = INT(n, KEY_INTS[i]);
    for (int i = 0; i < 6; i++)
        a->key_reals[i] = REAL(n, KEY_REALS[i]);
    a->has_key = 1;
done:
    afc_airfoil_free(&airfoil);
    return st;
}

#ifdef VR_cp
/* The arrays' sizes: the structural parameters agree with each other and with the section. */
static afc_status size_arrays(afc_native *n, afc_message *msg)
{
    aero *a = n->data;
    long panels = 0;
    afc_solver_cp(a->solver, &panels);
    if (INT(n, VR_n_nodes) != INT(n, VR_n_panels) + 1)
        return afc_fail(msg, AFC_ERROR, "structural parameter n_nodes = %lld must be n_panels + 1 = %lld (the "
                        "contour arrays' length): set both", INT(n, VR_n_nodes), INT(n, VR_n_panels) + 1);
    if (panels != INT(n, VR_n_panels))
        return afc_fail(msg, AFC_ERROR, "the section has %ld panels, not n_panels = %lld", panels, INT(n, VR_n_panels));
    if (a->arr.n != panels) {
        double *cp = calloc((size_t)panels, sizeof(double));
        if (!cp)
            return afc_fail(msg, AFC_NO_MEMORY, "out of memory for cp");
        free(a->arr.cp);
        a->arr.cp = cp, a->arr.n = panels;
    }
    return AFC_OK;
}

/* Room for count values in the array handed out. */
static double *out_buffer(aero *a, size_t count, afc_message *msg)
{
    if (count > a->arr.out_cap) {
        double *grown = realloc(a->arr.out, count * sizeof(double));
        if (!grown) {
            afc_fail(msg, AFC_NO_MEMORY, "out of memory for an array of %zu values", count);
            return NULL;
        }
        a->arr.out = grown, a->arr.out_cap = count;
    }
    return a->arr.out;
}

/* The wake arrays: its newest wake_capacity vortices in the chord frame, the rest 0. */
static afc_status wake_array(afc_native *n, unsigned vr, double *out, size_t cap, afc_message *msg)
{
    aero *a = n->data;
    const long k = a->flowing ? afc_solver_wake_size(a->solver) : 0;
    const size_t total = (size_t)k;
    if (total > a->arr.wake_cap) {
        double *grown = realloc(a->arr.wake, 3 * total * sizeof(double));
        if (!grown)
            return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the wake's %ld vortices", k);
        a->arr.wake = grown, a->arr.wake_cap = total;
    }
    double *x = a->arr.wake, *y = x + total, *g = y + total;
    if (k)
        afc_solver_wake(a->solver, 1, x, y, g, k);
    if (total > cap && k != a->arr.warned) {
        char text[300];
        snprintf(text, sizeof text, "the wake holds %ld free vortices, more than wake_capacity = %zu: wake_x, wake_y "
                 "and wake_gamma hold the %zu newest (n_wake counts them all; set wake_capacity larger in "
                 "Configuration Mode for all)", k, cap, cap);
        afc_warn(n, text);
        a->arr.warned = k;
    }
    const double *src = vr == VR_wake_x ? x : vr == VR_wake_y ? y : g;
    const size_t first = total > cap ? total - cap : 0, valid = total - first;
    memcpy(out, src + first, valid * sizeof(double));
    memset(out + valid, 0, (cap - valid) * sizeof(double));
    return AFC_OK;
}

static afc_status array(afc_native *n, unsigned vr, const double **values, size_t *count, afc_message *msg)
{
    aero *a = n->data;
    if (!n->built || !a->solver)
        return afc_fail(msg, AFC_ERROR, "no model: the arrays exist after initialization");
    if (vr == VR_cp) {
        *values = a->arr.cp, *count = (size_t)a->arr.n;
        return AFC_OK;
    }
    if (vr == VR_x_nodes || vr == VR_y_nodes) {
        long size = 0;
        const double *p = afc_solver_body(a->solver, a->arr.delta, vr == VR_x_nodes ? "x" : "y", &size, msg);
        if (!p)
            return AFC_ERROR;
        *values = p, *count = (size_t)size;
        return AFC_OK;
    }
    if (vr == VR_wake_x || vr == VR_wake_y || vr == VR_wake_gamma) {
        const size_t cap = (size_t)INT(n, VR_wake_capacity);
        double *out = out_buffer(a, cap, msg);
        afc_status st = out ? wake_array(n, vr, out, cap, msg) : AFC_NO_MEMORY;
        if (!st)
            *values = out, *count = cap;
        return st;
    }
    return afc_fail(msg, AFC_ERROR, "%s is not an array", afc_var_name(n, vr));
}
#endif

static afc_status build(afc_native *n, afc_message *msg)
{
    aero *a = n->data;
    afc_status st;
    if (!same_key(n, a) && (st = make_solver(n, msg)))
        return st;
    double span, speed = 0.0;
    if ((st = afc_param(n, VR_span, 1, 0, 0, 0, &span, msg)))
        return st;
    a->area_q = 0.5 * REAL(n, VR_rho) * REAL(n, VR_chord) * span;
    a->chord = REAL(n, VR_chord);
    a->flowing = 0;
#ifdef VR_cp
    if ((st = size_arrays(n, msg)))
        return st;
#endif
    const afc_kinematics k = inputs(n);
    if ((st = airspeed(k.u, k.w, 0, &speed, msg)))
        return st;
    if (speed > 0)
        return start(n, &k, 0.0, msg);
    publish(n, NULL, k.u, k.w);
    return AFC_OK;
}

static afc_status advance(afc_native *n, double t, double h, afc_message *msg)
{
    (void)t;
    aero *a = n->data;
    const afc_kinematics k = inputs(n);
    double speed = 0.0;
    afc_status st;
    if (!a->flowing) {
        if ((st = airspeed(k.u, k.w, 0, &speed, msg)))
            return st;
        if (speed > 0)
            return start(n, &k, h, msg);
        publish(n, NULL, k.u, k.w);
        return AFC_OK;
    }
    if (!(k.u > 0.0) && (st = airspeed(k.u, k.w, 1, &speed, msg)))  /* else the flow comes from ahead */
        return st;
    afc_step_result r;
    if ((st = afc_solver_step(a->solver, h, &k, &r, msg)))
        return st;
    publish(n, &r, k.u, k.w);
    return AFC_OK;
}

static void save(const afc_native *n, afc_writer *w)
{
    const aero *a = n->data;
#ifdef VR_cp  /* the published cp and flap angle */
    afc_put_u32(w, (unsigned long)a->arr.n);
    afc_put_f64s(w, a->arr.cp, (size_t)a->arr.n);
    afc_put_f64(w, a->arr.delta);
#endif
    afc_put_u32(w, (unsigned long)a->flowing);
    if (!a->flowing)
        return;
    const size_t size = afc_solver_state_size(a->solver);
    unsigned char *buf = malloc(size ? size : 1);
    if (!buf || afc_solver_save(a->solver, buf, size)) {
        w->failed = 1;
        free(buf);
        return;
    }
    afc_put_i64(w, (long long)size);
    afc_put_bytes(w, buf, size);
    free(buf);
}

/* The flow flag and the solver's state. */
static afc_status restore_flow(afc_native *n, afc_reader *r, afc_message *msg)
{
    aero *a = n->data;
    const unsigned long flowing = afc_get_u32(r);
    if (r->failed || flowing > 1)
        return afc_fail(msg, AFC_ERROR, "the state's flow flag is not 0 or 1");
    if (flowing) {
        const long long size = afc_get_i64(r);
        const unsigned char *p = size < 0 || r->failed ? NULL : afc_get_bytes(r, (size_t)size);
        afc_status st;
        if (!p)
            return afc_fail(msg, AFC_ERROR, "truncated state: the solver's state does not fit");
        if (r->pos != r->n)
            return afc_fail(msg, AFC_ERROR, "%zu bytes left over after the solver's state", r->n - r->pos);
        if ((st = afc_solver_restore(a->solver, p, (size_t)size, msg)))
            return st;
    } else if (r->pos != r->n) {
        return afc_fail(msg, AFC_ERROR, "%zu bytes left over after the model's state", r->n - r->pos);
    }
    a->flowing = (int)flowing;
    return AFC_OK;
}

#ifdef VR_cp
/* The published cp and flap angle first, taken only when the flow's state is. */
static afc_status restore(afc_native *n, afc_reader *r, afc_message *msg)
{
    aero *a = n->data;
    const unsigned long panels = afc_get_u32(r);
    if (r->failed || panels != (unsigned long)a->arr.n)
        return afc_fail(msg, AFC_ERROR, "the state's cp has %lu values, this model %ld", panels, a->arr.n);
    double *cp = malloc((panels + 1) * sizeof(double));
    if (!cp)
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory reading the state");
    afc_status st = afc_get_f64s(r, cp, panels) ? AFC_OK : afc_fail(msg, AFC_ERROR, "truncated state: cp");
    cp[panels] = afc_get_f64(r);  /* the flap angle */
    for (unsigned long i = 0; !st && i <= panels; i++)
        if (r->failed || !isfinite(cp[i]))
            st = afc_fail(msg, AFC_ERROR, "the state's cp or flap angle is truncated or not finite");
    if (!st && !(st = restore_flow(n, r, msg))) {
        memcpy(a->arr.cp, cp, panels * sizeof(double));
        a->arr.delta = cp[panels];
    }
    free(cp);
    return st;
}
#else
static afc_status restore(afc_native *n, afc_reader *r, afc_message *msg) { return restore_flow(n, r, msg); }
#endif

#ifdef VR_cp
const afc_native_model AFC_NATIVE_MODEL = {sizeof(aero), build, advance, release, save, restore, array};
#else
const afc_native_model AFC_NATIVE_MODEL = {sizeof(aero), build, advance, release, save, restore, NULL};
#endif
