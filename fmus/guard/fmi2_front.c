/*
 * The FMI 2.0 co-simulation front end of every airfoil-cosim FMU, over one of two backends
 * (backend.h): the Python model (python_backend.c) or the model core compiled into the binary
 * (fmus/native/native_backend.c).
 *
 * No call can crash the host. Every entry point first checks that its component is a live
 * instance of this library (a registry: a freed or foreign pointer is refused without being
 * read), then that the call is allowed in the instance's state (MASK_*, the FMI 2.0 state
 * machine), then its pointers (NULL arrays with nvr > 0, NULL strings), value references
 * (unsigned, against the variable table) and types; a refusal is fmi2Error with a logged
 * reason naming the variable and value, and changes nothing. FMU states are handles of a
 * per-instance registry, so a state that is not this instance's is refused too. Queries report
 * their own status, never the last step's.
 *
 * The Real values are read and written here in the backend's memory (fmi2GetReal/fmi2SetReal
 * do not call the backend). In Initialization Mode an output read after values were set is
 * first computed from them (FMI 2.0: InitialUnknowns). fmi2DoStep steps from the FMU's own
 * time only (the end of its last step, or of a restored state), and a step whose outputs are
 * not all finite is fmi2Discard: no output that is not a number is ever reported with fmi2OK.
 *
 * The variable table comes from variables.c, generated from the Var declarations.
 */
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1  /* C99 printf under mingw-w64 */
#endif
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "front.h"

/* The instance's states, one bit each, and the calls allowed in them (Reference-FMUs' masks). A
   discarded step leaves the instance in S_STEP_FAILED, from which a master may restore an FMU
   state or step again; an fmi2Error leaves the state as it was (the model loses nothing). */
enum { S_INSTANTIATED = 1, S_INIT = 2, S_STEP = 4, S_STEP_FAILED = 8, S_TERMINATED = 16, S_FAILED = 32 };
#define S_ALIVE (S_INSTANTIATED | S_INIT | S_STEP | S_STEP_FAILED | S_TERMINATED)
#define MASK_fmi2SetDebugLogging S_ALIVE
#define MASK_fmi2SetupExperiment S_INSTANTIATED
#define MASK_fmi2EnterInitializationMode S_INSTANTIATED
#define MASK_fmi2ExitInitializationMode S_INIT
#define MASK_fmi2Terminate (S_INIT | S_STEP | S_STEP_FAILED)
#define MASK_fmi2Reset (S_ALIVE | S_FAILED)
#define MASK_fmi2Get (S_INIT | S_STEP | S_STEP_FAILED | S_TERMINATED)
#define MASK_fmi2Set (S_INSTANTIATED | S_INIT | S_STEP | S_STEP_FAILED)
#define MASK_fmi2DoStep (S_STEP | S_STEP_FAILED)
#define MASK_fmi2GetFMUstate S_ALIVE
#define MASK_fmi2SetFMUstate (S_INSTANTIATED | S_INIT | S_STEP | S_STEP_FAILED)
#define MASK_fmi2FreeFMUstate (S_ALIVE | S_FAILED)
#define MASK_fmi2SerializedFMUstateSize S_ALIVE
#define MASK_fmi2SerializeFMUstate S_ALIVE
#define MASK_fmi2DeSerializeFMUstate S_ALIVE
#define MASK_fmi2GetStatus (S_STEP | S_STEP_FAILED | S_TERMINATED)
#define TIME_TOLERANCE 1e-9  /* relative: a master's sum of steps may be a few ulp off the FMU's */

typedef afc_guard Guard;         /* an fmi2Component (front.h); host: its fmi2CallbackFunctions */

static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "step mode", "step mode after a discard",
                                    "terminated", "failed"};
static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String", "?"};

static const char *state_name(int s)
{
    for (int i = 0; i < 6; i++)
        if (s == 1 << i)
            return STATE_NAMES[i];
    return "?";
}

/* ------------------------------------------------------------ logging */
#define logf_ afc_guard_log

/* The host's logger. */
static void emit(afc_guard *g, int status, const char *category, const char *text)
{
    const fmi2CallbackFunctions *cb = g->host;
    if (cb && cb->logger)
        cb->logger(cb->componentEnvironment, g->name, (fmi2Status)status, category, "%s", text);
}

#define live(c) afc_live(c)

/* The instance, and the call allowed in its state; else fmi2Error (logged when there is an
   instance to log to). */
#define BEGIN(c, call) \
    Guard *g = live(c); \
    if (!g) return fmi2Error; \
    if (!(g->state & MASK_##call)) return refuse(g, #call)

static fmi2Status refuse(Guard *g, const char *what)
{
    logf_(g, fmi2Error, "%s is not allowed in %s (FMI 2.0 state machine)", what, state_name(g->state));
    return fmi2Error;
}

/* --------------------------------------------------------------- checks */
static fmi2Status null_args(Guard *g, const char *call, size_t nvr, const void *vr, const void *value)
{
    if (nvr > 0 && (!vr || !value)) {
        logf_(g, fmi2Error, "%s: %s array is NULL for nvr = %zu", call, !vr ? "value reference" : "value", nvr);
        return fmi2Error;
    }
    return fmi2OK;
}

/* Value references exist and have the type of the call. */
static fmi2Status check_refs(Guard *g, const fmi2ValueReference vr[], size_t nvr, int type, int *any_output)
{
    for (size_t i = 0; i < nvr; ++i) {
        unsigned r = vr[i];
        if (r >= g->n_vars || g->type[r] == AFC_T_NONE) {
            logf_(g, fmi2Error, "unknown value reference %u", r);
            return fmi2Error;
        }
        if (g->type[r] != type) {
            logf_(g, fmi2Error, "variable %s (value reference %u) is %s, not %s", g->names[r], r,
                  TYPE_NAMES[g->type[r]], TYPE_NAMES[type]);
            return fmi2Error;
        }
        if (any_output && g->kind[r] == AFC_K_OUTPUT) *any_output = 1;
    }
    return fmi2OK;
}

static fmi2Status check_set(Guard *g, const fmi2ValueReference vr[], size_t nvr, const fmi2Real *values, int type)
{
    if (check_refs(g, vr, nvr, type, NULL) != fmi2OK) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) {
        int k = g->kind[vr[i]];
        const char *name = g->names[vr[i]];
        if (k == AFC_K_OUTPUT || k == AFC_K_LOCAL) {
            logf_(g, fmi2Error, "variable %s is not an input or parameter and cannot be set", name);
            return fmi2Error;
        }
        if (k == AFC_K_FIXED && g->state != S_INSTANTIATED && g->state != S_INIT) {
            logf_(g, fmi2Error, "fixed parameter %s cannot be set in %s", name, state_name(g->state));
            return fmi2Error;
        }
        if (values && !isfinite(values[i])) {
            logf_(g, fmi2Error, "variable %s = %g is not finite", name, values[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

#define non_finite_output afc_non_finite_output

/* In Initialization Mode, an output read after values were set is computed from them first. */
static fmi2Status before_get(Guard *g, int any_output)
{
    if (g->state != S_INIT || !g->stale || !any_output) return fmi2OK;
    fmi2Status s = (fmi2Status)g->be->initial_outputs(g->model);
    if (s <= fmi2Warning) {
        unsigned bad = non_finite_output(g);
        if (bad) {
            logf_(g, fmi2Error, "initialization: output %s = %g is not finite", g->names[bad], g->real[bad]);
            return fmi2Error;
        }
        g->stale = 0;
    }
    return s;
}

static void after_set(Guard *g)
{
    if (g->state == S_INSTANTIATED || g->state == S_INIT) g->stale = 1;
}

/* ------------------------------------------------------ front_common.c */
#define free_guard afc_free_guard
#define make_model afc_make_model

/* ------------------------------------------------------------------ API */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)loggingOn;  /* the model logs only warnings and errors: they are always passed on */
    if (!functions) return NULL;  /* nowhere to say why */
    Guard *g = calloc(1, sizeof(Guard));
    if (!g) return NULL;
    fmi2CallbackFunctions *cb = malloc(sizeof *cb);
    if (!cb) { free(g); return NULL; }
    *cb = *functions;
    g->host = cb, g->emit = emit;
    snprintf(g->name, sizeof g->name, "%s", instanceName ? instanceName : "?");
    if (!instanceName || !instanceName[0]) {
        logf_(g, fmi2Error, "fmi2Instantiate: no instance name given");
        goto fail;
    }
    if (fmuType != fmi2CoSimulation) {
        logf_(g, fmi2Error, "fmi2Instantiate: only co-simulation (fmi2CoSimulation = 1) is supported, %d given",
              (int)fmuType);
        goto fail;
    }
    if (!fmuResourceLocation || !afc_uri_to_path(fmuResourceLocation, g->resources, sizeof g->resources)) {
        logf_(g, fmi2Error, "fmi2Instantiate: no resource location given");
        goto fail;
    }
    if (!afc_load_table(g)) {
        logf_(g, fmi2Error, "fmi2Instantiate: out of memory for the variable table");
        goto fail;
    }
    if (!fmuGUID || strcmp(fmuGUID, AFC_MODEL_INFO.guid) != 0) {
        logf_(g, fmi2Error, "fmi2Instantiate: the GUID given (%s) is not this FMU's (%s)",
              fmuGUID ? fmuGUID : "NULL", AFC_MODEL_INFO.guid);
        goto fail;
    }
    if (!(g->be = afc_open_backend(&AFC_MODEL_INFO, g->resources, afc_guard_backend_log, g))) goto fail;
    g->visible = visible;
    g->model = make_model(g);
    if (!g->model) {
        logf_(g, fmi2Error, "the model failed to instantiate (see the messages above)");
        goto fail;
    }
    g->state = S_INSTANTIATED;
    g->stale = 1;
    if (!afc_live_add(g)) {
        logf_(g, fmi2Error, "fmi2Instantiate: out of memory");
        goto fail;
    }
    return g;
fail:
    free_guard(g);
    return NULL;
}

void fmi2FreeInstance(fmi2Component c)
{
    Guard *g = live(c);
    if (!g) return;
    afc_live_remove(g);
    free_guard(g);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    BEGIN(c, fmi2SetDebugLogging);
    (void)on;  /* warnings and errors are always passed on */
    if (n > 0 && !cats) {
        logf_(g, fmi2Error, "fmi2SetDebugLogging: categories array is NULL for n = %zu", n);
        return fmi2Error;
    }
    for (size_t i = 0; i < n; ++i)
        if (!cats[i]) {
            logf_(g, fmi2Error, "fmi2SetDebugLogging: category %zu is NULL", i);
            return fmi2Error;
        }
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop)
{
    BEGIN(c, fmi2SetupExperiment);
    if (!isfinite(start) || (stopDef && !(stop >= start && isfinite(stop))) || (tolDef && !(tol > 0))) {
        logf_(g, fmi2Error, "setup experiment: start %g, stop %g (defined %d), tolerance %g (defined %d) "
              "must be finite with stop >= start and tolerance > 0", start, stop, stopDef, tol, tolDef);
        return fmi2Error;
    }
    fmi2Status s = (fmi2Status)g->be->setup_experiment(g->model, tolDef, tol, start, stopDef, stop);
    if (s <= fmi2Warning) g->time = start;
    return s;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN(c, fmi2EnterInitializationMode);
    fmi2Status s = (fmi2Status)g->be->enter_initialization(g->model);
    if (s <= fmi2Warning) {
        g->state = S_INIT;
        g->stale = 1;
    }
    return s;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN(c, fmi2ExitInitializationMode);
    fmi2Status s = before_get(g, 1);
    if (s > fmi2Warning) return s;
    s = (fmi2Status)g->be->exit_initialization(g->model);
    if (s <= fmi2Warning) g->state = S_STEP;
    return s;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN(c, fmi2Terminate);
    fmi2Status s = (fmi2Status)g->be->terminate(g->model);
    g->state = S_TERMINATED;
    return s;
}

/* Back to the state after fmi2Instantiate: a fresh model (start values, no model built). */
fmi2Status fmi2Reset(fmi2Component c)
{
    BEGIN(c, fmi2Reset);
    double *old_real = g->real;
    afc_instance *fresh = make_model(g);
    if (!fresh) {
        g->real = old_real;
        logf_(g, fmi2Error, "fmi2Reset: the model failed to instantiate again");
        g->state = S_FAILED;
        return fmi2Error;
    }
    g->be->free_instance(g->model);
    g->model = fresh;
    g->state = S_INSTANTIATED;
    g->stale = 1;
    g->time = 0.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    BEGIN(c, fmi2Get);
    int outputs = 0;
    if (null_args(g, "fmi2GetReal", nvr, vr, value) || check_refs(g, vr, nvr, AFC_T_REAL, &outputs)) return fmi2Error;
    fmi2Status s = before_get(g, outputs);
    if (s > fmi2Warning) return s;
    for (size_t i = 0; i < nvr; ++i) value[i] = g->real[vr[i]];
    return s;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    BEGIN(c, fmi2Set);
    if (null_args(g, "fmi2SetReal", nvr, vr, value) || check_set(g, vr, nvr, value, AFC_T_REAL)) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) g->real[vr[i]] = value[i];
    after_set(g);
    return fmi2OK;
}

#define GETTER(T, Name, TYPE, fn) \
fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, T value[]) \
{ \
    BEGIN(c, fmi2Get); \
    int outputs = 0; \
    if (null_args(g, "fmi2Get" #Name, nvr, vr, value) || check_refs(g, vr, nvr, TYPE, &outputs)) \
        return fmi2Error; \
    fmi2Status s = before_get(g, outputs); \
    if (s > fmi2Warning) return s; \
    return nvr ? (fmi2Status)g->be->fn(g->model, vr, nvr, value) : fmi2OK; \
}
GETTER(fmi2Integer, Integer, AFC_T_INTEGER, get_ints)
GETTER(fmi2Boolean, Boolean, AFC_T_BOOLEAN, get_bools)
GETTER(fmi2String, String, AFC_T_STRING, get_strings)

#define SETTER(T, Name, TYPE, fn, CHECK) \
fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const T value[]) \
{ \
    BEGIN(c, fmi2Set); \
    if (null_args(g, "fmi2Set" #Name, nvr, vr, value) || check_set(g, vr, nvr, NULL, TYPE)) return fmi2Error; \
    CHECK \
    if (!nvr) return fmi2OK; \
    fmi2Status s = (fmi2Status)g->be->fn(g->model, vr, nvr, value); \
    after_set(g); \
    return s; \
}
SETTER(fmi2Integer, Integer, AFC_T_INTEGER, set_ints, )
SETTER(fmi2Boolean, Boolean, AFC_T_BOOLEAN, set_bools, )
SETTER(fmi2String, String, AFC_T_STRING, set_strings,
       for (size_t i = 0; i < nvr; ++i) if (!value[i]) {
           logf_(g, fmi2Error, "fmi2SetString: the value of %s is NULL", g->names[vr[i]]);
           return fmi2Error;
       })

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{
    BEGIN(c, fmi2DoStep);
    (void)noSetPrior;
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
        logf_(g, fmi2Error, "communication step size %g at t = %g must be finite and > 0", h, t);
        return fmi2Error;
    }
    if (fabs(t - g->time) > TIME_TOLERANCE * fmax(1.0, fabs(g->time))) {
        logf_(g, fmi2Error, "fmi2DoStep: the communication point t = %.17g is not this FMU's time %.17g (the end "
              "of its last step): restore an FMU state to step from another time", t, g->time);
        return fmi2Error;
    }
    fmi2Status s = (fmi2Status)g->be->do_step(g->model, t, h);
    if (s <= fmi2Warning) {
        unsigned bad = non_finite_output(g);
        if (bad) {
            logf_(g, fmi2Discard, "step at t = %g s: output %s = %g is not finite: the step is discarded "
                  "(restore an FMU state to go on)", t, g->names[bad], g->real[bad]);
            s = fmi2Discard;
        }
    }
    if (s <= fmi2Warning) {
        g->time = t + h;
        g->state = S_STEP;
    } else if (s == fmi2Discard) {
        g->state = S_STEP_FAILED;
    }
    return s;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Guard *g = live(c);
    if (!g) return fmi2Error;
    logf_(g, fmi2Error, "fmi2CancelStep is not supported (steps are synchronous)");
    return fmi2Error;
}

/* The FMU states: front_common.c (the handles of this instance, the backend's checked bytes). */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    BEGIN(c, fmi2GetFMUstate);
    return (fmi2Status)afc_get_fmu_state(g, "fmi2GetFMUstate", state);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    BEGIN(c, fmi2SetFMUstate);
    fmi2Status s = (fmi2Status)afc_set_fmu_state(g, "fmi2SetFMUstate", state);
    if (s <= fmi2Warning && g->state == S_STEP_FAILED) g->state = S_STEP;
    return s;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    BEGIN(c, fmi2FreeFMUstate);
    return (fmi2Status)afc_free_fmu_state(g, "fmi2FreeFMUstate", state);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    BEGIN(c, fmi2SerializedFMUstateSize);
    return (fmi2Status)afc_serialized_size(g, "fmi2SerializedFMUstateSize", state, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    BEGIN(c, fmi2SerializeFMUstate);
    return (fmi2Status)afc_serialize(g, "fmi2SerializeFMUstate", state, (char *)bytes, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    BEGIN(c, fmi2DeSerializeFMUstate);
    return (fmi2Status)afc_deserialize(g, "fmi2DeSerializeFMUstate", (const char *)bytes, size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                        fmi2Real dz[])
{
    Guard *g = live(c);
    if (!g) return fmi2Error;
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    logf_(g, fmi2Error, "fmi2GetDirectionalDerivative is not supported");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    Guard *g = live(c);
    if (!g) return fmi2Error;
    (void)vr; (void)nvr; (void)order; (void)value;
    logf_(g, fmi2Error, "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs is false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    Guard *g = live(c);
    if (!g) return fmi2Error;
    (void)vr; (void)nvr; (void)order; (void)value;
    logf_(g, fmi2Error, "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder is 0)");
    return fmi2Error;
}

/* Steps are synchronous: nothing is ever pending. After a discarded step a master may ask
   where the FMU stopped (fmi2LastSuccessfulTime) and whether it wants to end (fmi2Terminated). */
#define STATUS_VALUE(name) \
    if (!value) { logf_(g, fmi2Error, name ": no value pointer given"); return fmi2Error; }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    BEGIN(c, fmi2GetStatus);
    (void)s;
    STATUS_VALUE("fmi2GetStatus")
    return fmi2Discard;  /* fmi2DoStepStatus: only defined after fmi2Pending */
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    BEGIN(c, fmi2GetStatus);
    STATUS_VALUE("fmi2GetRealStatus")
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = g->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    BEGIN(c, fmi2GetStatus);
    (void)s;
    STATUS_VALUE("fmi2GetIntegerStatus")
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    BEGIN(c, fmi2GetStatus);
    STATUS_VALUE("fmi2GetBooleanStatus")
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;  /* the models never ask to end the simulation */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    BEGIN(c, fmi2GetStatus);
    (void)s;
    STATUS_VALUE("fmi2GetStringStatus")
    return fmi2Discard;
}
