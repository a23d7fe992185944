/*
 * The FMI 3.0 co-simulation front end of the standalone airfoil-cosim FMUs, over the native
 * backend (backend.h: the model core compiled into the binary), beside the FMI 2.0 one
 * (fmi2_front.c) as Reference-FMUs build one model for several FMI versions; what the two share
 * is in front_common.c.
 *
 * The same guarantees as the FMI 2.0 front end: no call can crash the host. Every entry point
 * first checks that its instance is a live instance of this library (a freed or foreign pointer
 * is refused without being read), then that the call is allowed in the instance's state (MASK_*:
 * the FMI 3.0 co-simulation state machine without Event Mode), then its pointers, value
 * references, types and the number of values (an array counts its elements); a refusal is
 * fmi3Error with a logged reason and changes nothing. Structural parameters (UInt64: the
 * arrays' lengths) are set in Configuration Mode only; array outputs are computed from the model
 * when read. fmi3DoStep never asks for event handling and never returns early; a step whose
 * outputs are not all finite is fmi3Discard. Model Exchange, Scheduled Execution, clocks,
 * derivatives and Event Mode are not provided (the modelDescription says so): those entry
 * points exist, log why and return fmi3Error.
 */
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1  /* C99 printf under mingw-w64 */
#endif
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "front.h"

/* The instance's states, one bit each. A discarded step leaves it in S_STEP_FAILED, from which a
   master may restore an FMU state or step again; an fmi3Error leaves the state as it was. */
enum { S_INSTANTIATED = 1, S_CONFIG = 2, S_INIT = 4, S_STEP = 8, S_STEP_FAILED = 16, S_TERMINATED = 32, S_FAILED = 64 };
#define S_ALIVE (S_INSTANTIATED | S_CONFIG | S_INIT | S_STEP | S_STEP_FAILED | S_TERMINATED)
#define MASK_fmi3SetDebugLogging S_ALIVE
#define MASK_fmi3EnterConfigurationMode S_INSTANTIATED
#define MASK_fmi3ExitConfigurationMode S_CONFIG
#define MASK_fmi3EnterInitializationMode S_INSTANTIATED
#define MASK_fmi3ExitInitializationMode S_INIT
#define MASK_fmi3Terminate (S_INIT | S_STEP | S_STEP_FAILED)
#define MASK_fmi3Reset (S_ALIVE | S_FAILED)
#define MASK_fmi3Get S_ALIVE
#define MASK_fmi3Set (S_INSTANTIATED | S_CONFIG | S_INIT | S_STEP | S_STEP_FAILED)
#define MASK_fmi3DoStep (S_STEP | S_STEP_FAILED)
#define MASK_fmi3GetFMUState (S_INSTANTIATED | S_INIT | S_STEP | S_STEP_FAILED | S_TERMINATED)
#define MASK_fmi3SetFMUState (S_INSTANTIATED | S_INIT | S_STEP | S_STEP_FAILED)
#define MASK_fmi3FreeFMUState (S_ALIVE | S_FAILED)
#define MASK_fmi3SerializeFMUState S_ALIVE
#define TIME_TOLERANCE 1e-9  /* relative: a master's sum of steps may be a few ulp off the FMU's */

typedef afc_guard Guard;  /* an fmi3Instance (front.h) */
typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Host;

/* The FMI 3.0 types of the calls; a variable's is its table type (an Integer that is a
   structural parameter is UInt64). */
enum { T_FLOAT64, T_INT32, T_UINT64, T_BOOLEAN, T_STRING, T_FLOAT32, T_INT8, T_UINT8, T_INT16, T_UINT16, T_UINT32,
       T_INT64, T_BINARY, T_CLOCK, T_NONE };
static const char *TYPE_NAMES[] = {"Float64", "Int32", "UInt64", "Boolean", "String", "Float32", "Int8", "UInt8",
                                   "Int16", "UInt16", "UInt32", "Int64", "Binary", "Clock", "?"};
static const char *STATE_NAMES[] = {"instantiated", "configuration mode", "initialization mode", "step mode",
                                    "step mode after a discard", "terminated", "failed"};

static const char *state_name(int s)
{
    for (int i = 0; i < 7; i++)
        if (s == 1 << i)
            return STATE_NAMES[i];
    return "?";
}

static int type_of(const Guard *g, unsigned vr)
{
    switch (g->type[vr]) {
    case AFC_T_REAL: return T_FLOAT64;
    case AFC_T_INTEGER: return g->structural[vr] ? T_UINT64 : T_INT32;
    case AFC_T_BOOLEAN: return T_BOOLEAN;
    case AFC_T_STRING: return T_STRING;
    default: return T_NONE;
    }
}

/* ------------------------------------------------------------ logging */
#define logf_ afc_guard_log

static void emit(afc_guard *g, int status, const char *category, const char *text)
{
    const Host *h = g->host;
    if (h && h->log)
        h->log(h->env, (fmi3Status)status, category, text);
}

/* The instance, and the call allowed in its state; else fmi3Error (logged). */
#define BEGIN(c, call) \
    Guard *g = afc_live(c); \
    if (!g) return fmi3Error; \
    if (!(g->state & MASK_##call)) return refuse(g, #call)

static fmi3Status refuse(Guard *g, const char *what)
{
    logf_(g, fmi3Error, "%s is not allowed in %s (FMI 3.0 state machine)", what, state_name(g->state));
    return fmi3Error;
}

/* An entry point of an interface this FMU does not provide. */
#define NOT_PROVIDED(c, what) \
    do { \
        Guard *g_ = afc_live(c); \
        if (g_) logf_(g_, fmi3Error, "%s", what); \
        return fmi3Error; \
    } while (0)

/* --------------------------------------------------------------- checks */
static fmi3Status null_args(Guard *g, const char *call, size_t nvr, const void *vr, size_t nValues,
                            const void *value)
{
    if ((nvr > 0 && !vr) || (nValues > 0 && !value)) {
        logf_(g, fmi3Error, "%s: %s array is NULL for %zu %s", call, !vr && nvr ? "value reference" : "value",
              !vr && nvr ? nvr : nValues, !vr && nvr ? "value references" : "values");
        return fmi3Error;
    }
    return fmi3OK;
}

/* Value references exist and have the type of the call. */
static fmi3Status check_refs(Guard *g, const fmi3ValueReference vr[], size_t nvr, int type, int *any_output)
{
    for (size_t i = 0; i < nvr; ++i) {
        unsigned r = vr[i];
        if (r >= g->n_vars || g->type[r] == AFC_T_NONE) {
            logf_(g, fmi3Error, "unknown value reference %u", r);
            return fmi3Error;
        }
        if (type_of(g, r) != type) {
            logf_(g, fmi3Error, "variable %s (value reference %u) is %s, not %s", g->names[r], r,
                  TYPE_NAMES[type_of(g, r)], TYPE_NAMES[type]);
            return fmi3Error;
        }
        if (g->kind[r] == AFC_K_OUTPUT) {
            if (g->state & (S_INSTANTIATED | S_CONFIG)) {
                logf_(g, fmi3Error, "output %s is computed from Initialization Mode on, not in %s", g->names[r],
                      state_name(g->state));
                return fmi3Error;
            }
            if (any_output) *any_output = 1;
        }
    }
    return fmi3OK;
}

/* A setter's value references: settable in this state, one value each (no array is settable). */
static fmi3Status check_set(Guard *g, const char *call, const fmi3ValueReference vr[], size_t nvr, size_t nValues,
                            int type)
{
    if (check_refs(g, vr, nvr, type, NULL) != fmi3OK) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        int k = g->kind[vr[i]];
        const char *name = g->names[vr[i]];
        if (k == AFC_K_OUTPUT || k == AFC_K_LOCAL || k == AFC_K_INDEPENDENT) {
            logf_(g, fmi3Error, "variable %s is not an input or parameter and cannot be set", name);
            return fmi3Error;
        }
        if (g->structural[vr[i]] && g->state != S_CONFIG) {
            logf_(g, fmi3Error, "structural parameter %s is set in Configuration Mode (fmi3EnterConfigurationMode), "
                  "not in %s", name, state_name(g->state));
            return fmi3Error;
        }
        if (!g->structural[vr[i]] && g->state == S_CONFIG) {
            logf_(g, fmi3Error, "%s cannot be set in configuration mode: only structural parameters can", name);
            return fmi3Error;
        }
        if (k == AFC_K_FIXED && g->state != S_INSTANTIATED && g->state != S_INIT && g->state != S_CONFIG) {
            logf_(g, fmi3Error, "fixed parameter %s cannot be set in %s", name, state_name(g->state));
            return fmi3Error;
        }
    }
    if (nValues != nvr) {
        logf_(g, fmi3Error, "%s: nValues = %zu for %zu scalar variables", call, nValues, nvr);
        return fmi3Error;
    }
    return fmi3OK;
}

/* In Initialization Mode, an output read after values were set is computed from them first. */
static fmi3Status before_get(Guard *g, int any_output)
{
    if (g->state != S_INIT || !g->stale || !any_output) return fmi3OK;
    fmi3Status s = (fmi3Status)g->be->initial_outputs(g->model);
    if (s <= fmi3Warning) {
        unsigned bad = afc_non_finite_output(g);
        if (bad) {
            logf_(g, fmi3Error, "initialization: output %s = %g is not finite", g->names[bad], g->real[bad]);
            return fmi3Error;
        }
        g->stale = 0;
    }
    return s;
}

static void after_set(Guard *g)
{
    if (g->state & (S_INSTANTIATED | S_CONFIG | S_INIT)) g->stale = 1;
}

/* ------------------------------------------------------------------ API */
const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                         fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)loggingOn;  /* the model logs only warnings and errors: they are always passed on */
    (void)earlyReturnAllowed, (void)intermediateUpdate, (void)requiredIntermediateVariables;  /* never returns early */
    Guard *g = calloc(1, sizeof(Guard));
    Host *h = malloc(sizeof(Host));
    if (!g || !h) { free(g); free(h); return NULL; }
    h->env = instanceEnvironment, h->log = logMessage;
    g->host = h, g->emit = emit;
    snprintf(g->name, sizeof g->name, "%s", instanceName ? instanceName : "?");
    if (!instanceName || !instanceName[0]) {
        logf_(g, fmi3Error, "fmi3InstantiateCoSimulation: no instance name given");
        goto fail;
    }
    if (eventModeUsed) {
        logf_(g, fmi3Error, "fmi3InstantiateCoSimulation: Event Mode is not provided (hasEventMode is false)");
        goto fail;
    }
    if (nRequiredIntermediateVariables > 0) {
        logf_(g, fmi3Error, "fmi3InstantiateCoSimulation: intermediate variable access is not provided "
              "(providesIntermediateUpdate is false), %zu variables required", nRequiredIntermediateVariables);
        goto fail;
    }
    if (resourcePath)  /* the standalone models need no resources: kept for the backend only */
        snprintf(g->resources, sizeof g->resources, "%s", resourcePath);
    if (!afc_load_table(g)) {
        logf_(g, fmi3Error, "fmi3InstantiateCoSimulation: out of memory for the variable table");
        goto fail;
    }
    if (!instantiationToken || strcmp(instantiationToken, AFC_MODEL_INFO.guid) != 0) {
        logf_(g, fmi3Error, "fmi3InstantiateCoSimulation: the instantiation token given (%s) is not this FMU's (%s)",
              instantiationToken ? instantiationToken : "NULL", AFC_MODEL_INFO.guid);
        goto fail;
    }
    if (!(g->be = afc_open_backend(&AFC_MODEL_INFO, g->resources, afc_guard_backend_log, g))) goto fail;
    if (!g->be->get_array) {
        logf_(g, fmi3Error, "fmi3InstantiateCoSimulation: this backend has no FMI 3.0 arrays");
        goto fail;
    }
    g->visible = visible;
    if (!(g->model = afc_make_model(g))) {
        logf_(g, fmi3Error, "the model failed to instantiate (see the messages above)");
        goto fail;
    }
    g->state = S_INSTANTIATED;
    g->stale = 1;
    if (!afc_live_add(g)) {
        logf_(g, fmi3Error, "fmi3InstantiateCoSimulation: out of memory");
        goto fail;
    }
    return g;
fail:
    afc_free_guard(g);
    return NULL;
}

/* Only co-simulation: the other kinds say so through the logger given and return NULL. */
static fmi3Instance not_co_simulation(fmi3String instanceName, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                      const char *kind)
{
    if (log) {
        char text[300];
        snprintf(text, sizeof text, "%s: %s is not provided: this FMU is for co-simulation only",
                 instanceName ? instanceName : "?", kind);
        log(env, fmi3Error, "logStatusError", text);
    }
    return NULL;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                          fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage)
{
    (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    return not_co_simulation(instanceName, instanceEnvironment, logMessage, "Model Exchange");
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn, (void)clockUpdate;
    (void)lockPreemption, (void)unlockPreemption;
    return not_co_simulation(instanceName, instanceEnvironment, logMessage, "Scheduled Execution");
}

void fmi3FreeInstance(fmi3Instance c)
{
    Guard *g = afc_live(c);
    if (!g) return;
    afc_live_remove(g);
    afc_free_guard(g);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[])
{
    BEGIN(c, fmi3SetDebugLogging);
    (void)on;  /* warnings and errors are always passed on */
    if (n > 0 && !cats) {
        logf_(g, fmi3Error, "fmi3SetDebugLogging: categories array is NULL for nCategories = %zu", n);
        return fmi3Error;
    }
    for (size_t i = 0; i < n; ++i)
        if (!cats[i]) {
            logf_(g, fmi3Error, "fmi3SetDebugLogging: category %zu is NULL", i);
            return fmi3Error;
        }
    return fmi3OK;
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c)
{
    Guard *g = afc_live(c);
    if (!g) return fmi3Error;
    if (g->state & (S_STEP | S_STEP_FAILED)) {
        logf_(g, fmi3Error, "fmi3EnterConfigurationMode: there is no Reconfiguration Mode (no structural parameter "
              "is tunable)");
        return fmi3Error;
    }
    if (!(g->state & MASK_fmi3EnterConfigurationMode)) return refuse(g, "fmi3EnterConfigurationMode");
    g->state = S_CONFIG;
    return fmi3OK;
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance c)
{
    BEGIN(c, fmi3ExitConfigurationMode);
    g->state = S_INSTANTIATED;
    g->stale = 1;
    return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDef, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDef, fmi3Float64 stop)
{
    BEGIN(c, fmi3EnterInitializationMode);
    if (!isfinite(start) || (stopDef && !(stop >= start && isfinite(stop))) || (tolDef && !(tol > 0))) {
        logf_(g, fmi3Error, "enter initialization mode: start %g, stop %g (defined %d), tolerance %g (defined %d) "
              "must be finite with stop >= start and tolerance > 0", start, stop, stopDef, tol, tolDef);
        return fmi3Error;
    }
    fmi3Status s = (fmi3Status)g->be->setup_experiment(g->model, tolDef, tol, start, stopDef, stop);
    if (s > fmi3Warning) return s;
    s = (fmi3Status)g->be->enter_initialization(g->model);
    if (s <= fmi3Warning) {
        g->time = start;
        g->state = S_INIT;
        g->stale = 1;
    }
    return s;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c)
{
    BEGIN(c, fmi3ExitInitializationMode);
    fmi3Status s = before_get(g, 1);
    if (s > fmi3Warning) return s;
    s = (fmi3Status)g->be->exit_initialization(g->model);
    if (s <= fmi3Warning) g->state = S_STEP;
    return s;
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) { NOT_PROVIDED(c, "fmi3EnterEventMode: Event Mode is not provided"); }

fmi3Status fmi3Terminate(fmi3Instance c)
{
    BEGIN(c, fmi3Terminate);
    fmi3Status s = (fmi3Status)g->be->terminate(g->model);
    g->state = S_TERMINATED;
    return s;
}

/* Back to the state after instantiation: a fresh model (start values, no model built). */
fmi3Status fmi3Reset(fmi3Instance c)
{
    BEGIN(c, fmi3Reset);
    double *old_real = g->real;
    afc_instance *fresh = afc_make_model(g);
    if (!fresh) {
        g->real = old_real;
        logf_(g, fmi3Error, "fmi3Reset: the model failed to instantiate again");
        g->state = S_FAILED;
        return fmi3Error;
    }
    g->be->free_instance(g->model);
    g->model = fresh;
    g->state = S_INSTANTIATED;
    g->stale = 1;
    g->time = 0.0;
    return fmi3OK;
}

/* ---------------------------------------------------------- Float64 */
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 value[], size_t nValues)
{
    BEGIN(c, fmi3Get);
    int outputs = 0;
    if (null_args(g, "fmi3GetFloat64", nvr, vr, nValues, value) || check_refs(g, vr, nvr, T_FLOAT64, &outputs))
        return fmi3Error;
    fmi3Status s = before_get(g, outputs);
    if (s > fmi3Warning) return s;
    size_t at = 0;
    for (size_t i = 0; i < nvr; ++i) {
        const unsigned r = vr[i];
        const double *p = g->kind[r] == AFC_K_INDEPENDENT ? &g->time : &g->real[r];
        size_t count = 1;
        if (g->dim[r]) {
            fmi3Status a = (fmi3Status)g->be->get_array(g->model, r, &p, &count);
            if (a > fmi3Warning) return a;
        }
        if (count > nValues - at) {
            logf_(g, fmi3Error, "fmi3GetFloat64: nValues = %zu is too few for the variables given (%s holds %zu values)",
                  nValues, g->names[r], count);
            return fmi3Error;
        }
        for (size_t j = 0; j < count; ++j)
            if (!isfinite(p[j]) && g->kind[r] == AFC_K_OUTPUT) {
                logf_(g, fmi3Error, "output %s[%zu] = %g is not finite", g->names[r], j + 1, p[j]);
                return fmi3Error;
            }
        memcpy(value + at, p, count * sizeof *p);
        at += count;
    }
    if (at != nValues) {
        logf_(g, fmi3Error, "fmi3GetFloat64: nValues = %zu, but the variables given hold %zu values", nValues, at);
        return fmi3Error;
    }
    return s;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 value[],
                          size_t nValues)
{
    BEGIN(c, fmi3Set);
    if (null_args(g, "fmi3SetFloat64", nvr, vr, nValues, value) ||
        check_set(g, "fmi3SetFloat64", vr, nvr, nValues, T_FLOAT64))
        return fmi3Error;
    for (size_t i = 0; i < nvr; ++i)
        if (!isfinite(value[i])) {
            logf_(g, fmi3Error, "variable %s = %g is not finite", g->names[vr[i]], value[i]);
            return fmi3Error;
        }
    for (size_t i = 0; i < nvr; ++i) g->real[vr[i]] = value[i];
    after_set(g);
    return fmi3OK;
}

/* ---------------------------------------- Int32, UInt64, Boolean, String */
/* A scalar getter: the backend's values as ints, converted to the call's type. */
#define GET_SCALARS(Name, T3, CALL_TYPE, CONVERT) \
fmi3Status fmi3Get##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, T3 value[], size_t nValues) \
{ \
    BEGIN(c, fmi3Get); \
    int outputs = 0; \
    if (null_args(g, "fmi3Get" #Name, nvr, vr, nValues, value) || check_refs(g, vr, nvr, CALL_TYPE, &outputs)) \
        return fmi3Error; \
    if (nValues != nvr) { \
        logf_(g, fmi3Error, "fmi3Get" #Name ": nValues = %zu for %zu scalar variables", nValues, nvr); \
        return fmi3Error; \
    } \
    fmi3Status s = before_get(g, outputs); \
    if (s > fmi3Warning || !nvr) return s; \
    CONVERT \
}

#define VIA_INTS(T3, fn) \
    int *ints = malloc(nvr * sizeof *ints); \
    if (!ints) { logf_(g, fmi3Error, "out of memory"); return fmi3Error; } \
    fmi3Status b = (fmi3Status)g->be->fn(g->model, vr, nvr, ints); \
    for (size_t i = 0; i < nvr && b <= fmi3Warning; ++i) value[i] = (T3)ints[i]; \
    free(ints); \
    return b > s ? b : s;

GET_SCALARS(Int32, fmi3Int32, T_INT32, VIA_INTS(fmi3Int32, get_ints))
GET_SCALARS(UInt64, fmi3UInt64, T_UINT64, VIA_INTS(fmi3UInt64, get_ints))
GET_SCALARS(Boolean, fmi3Boolean, T_BOOLEAN, VIA_INTS(fmi3Boolean, get_bools))
GET_SCALARS(String, fmi3String, T_STRING, {
    fmi3Status b = (fmi3Status)g->be->get_strings(g->model, vr, nvr, (const char **)value);
    return b > s ? b : s;
})

/* The Integer and Boolean setters' common part: the values as the backend's ints (converted
   by the caller into ints, which this frees), set, and the outputs marked stale. */
static fmi3Status set_ints(Guard *g, const fmi3ValueReference vr[], size_t nvr, int *ints, int booleans)
{
    if (!ints) { logf_(g, fmi3Error, "out of memory"); return fmi3Error; }
    fmi3Status s = (fmi3Status)(booleans ? g->be->set_bools : g->be->set_ints)(g->model, vr, nvr, ints);
    free(ints);
    if (s <= fmi3Warning) after_set(g);
    return s;
}

/* A setter of ints: arguments checked, each value converted (CONVERT may refuse with a message). */
#define SET_INTS(Name, T3, CALL_TYPE, BOOLEANS, CONVERT) \
fmi3Status fmi3Set##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const T3 value[], size_t nValues) \
{ \
    BEGIN(c, fmi3Set); \
    if (null_args(g, "fmi3Set" #Name, nvr, vr, nValues, value) || \
        check_set(g, "fmi3Set" #Name, vr, nvr, nValues, CALL_TYPE)) \
        return fmi3Error; \
    if (!nvr) return fmi3OK; \
    int *ints = malloc(nvr * sizeof *ints); \
    for (size_t i = 0; ints && i < nvr; ++i) { \
        CONVERT \
    } \
    return set_ints(g, vr, nvr, ints, BOOLEANS); \
}
SET_INTS(Int32, fmi3Int32, T_INT32, 0, ints[i] = (int)value[i];)
SET_INTS(Boolean, fmi3Boolean, T_BOOLEAN, 1, ints[i] = value[i] ? 1 : 0;)
SET_INTS(UInt64, fmi3UInt64, T_UINT64, 0,
         if (value[i] > (fmi3UInt64)INT32_MAX) {  /* the backend's Integers are 32 bits: its range check follows */
             logf_(g, fmi3Error, "parameter %s = %llu is outside its range", g->names[vr[i]],
                   (unsigned long long)value[i]);
             free(ints);
             return fmi3Error;
         }
         ints[i] = (int)value[i];)

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String value[],
                         size_t nValues)
{
    BEGIN(c, fmi3Set);
    if (null_args(g, "fmi3SetString", nvr, vr, nValues, value) ||
        check_set(g, "fmi3SetString", vr, nvr, nValues, T_STRING))
        return fmi3Error;
    for (size_t i = 0; i < nvr; ++i)
        if (!value[i]) {
            logf_(g, fmi3Error, "fmi3SetString: the value of %s is NULL", g->names[vr[i]]);
            return fmi3Error;
        }
    if (!nvr) return fmi3OK;
    fmi3Status s = (fmi3Status)g->be->set_strings(g->model, vr, nvr, value);
    if (s <= fmi3Warning) after_set(g);
    return s;
}

/* ------------------------------------------- the types this FMU has none of */
/* The value references are checked (each variable names its own type), then refused. */
static fmi3Status no_type(fmi3Instance c, const char *call, const fmi3ValueReference vr[], size_t nvr, int type)
{
    Guard *g = afc_live(c);
    if (!g) return fmi3Error;
    if (nvr > 0 && !vr) {
        logf_(g, fmi3Error, "%s: value reference array is NULL for %zu value references", call, nvr);
        return fmi3Error;
    }
    if (check_refs(g, vr, nvr, type, NULL) != fmi3OK) return fmi3Error;
    if (nvr) logf_(g, fmi3Error, "%s: this FMU has no %s variables", call, TYPE_NAMES[type]);
    return nvr ? fmi3Error : fmi3OK;
}

#define NO_TYPE(Name, T3, CALL_TYPE) \
fmi3Status fmi3Get##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, T3 value[], size_t nValues) \
{ \
    (void)value, (void)nValues; \
    return no_type(c, "fmi3Get" #Name, vr, nvr, CALL_TYPE); \
} \
fmi3Status fmi3Set##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const T3 value[], \
                         size_t nValues) \
{ \
    (void)value, (void)nValues; \
    return no_type(c, "fmi3Set" #Name, vr, nvr, CALL_TYPE); \
}
NO_TYPE(Float32, fmi3Float32, T_FLOAT32)
NO_TYPE(Int8, fmi3Int8, T_INT8)
NO_TYPE(UInt8, fmi3UInt8, T_UINT8)
NO_TYPE(Int16, fmi3Int16, T_INT16)
NO_TYPE(UInt16, fmi3UInt16, T_UINT16)
NO_TYPE(UInt32, fmi3UInt32, T_UINT32)
NO_TYPE(Int64, fmi3Int64, T_INT64)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary value[], size_t nValues)
{
    (void)valueSizes, (void)value, (void)nValues;
    return no_type(c, "fmi3GetBinary", vr, nvr, T_BINARY);
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary value[], size_t nValues)
{
    (void)valueSizes, (void)value, (void)nValues;
    return no_type(c, "fmi3SetBinary", vr, nvr, T_BINARY);
}

fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock value[])
{
    (void)value;
    return no_type(c, "fmi3GetClock", vr, nvr, T_CLOCK);
}

fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock value[])
{
    (void)value;
    return no_type(c, "fmi3SetClock", vr, nvr, T_CLOCK);
}

/* ----------------------------------------------------------- dependencies */
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr, size_t *n)
{
    (void)vr, (void)n;
    NOT_PROVIDED(c, "fmi3GetNumberOfVariableDependencies: per-element dependencies are not provided (the "
                 "modelDescription's ModelStructure lists the dependencies)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents;
    (void)dependencyKinds, (void)nDependencies;
    NOT_PROVIDED(c, "fmi3GetVariableDependencies: per-element dependencies are not provided (the "
                 "modelDescription's ModelStructure lists the dependencies)");
}

/* ------------------------------------------------------------- stepping */
fmi3Status fmi3EnterStepMode(fmi3Instance c)
{
    NOT_PROVIDED(c, "fmi3EnterStepMode: Event Mode is not provided: fmi3ExitInitializationMode enters Step Mode");
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime)
{
    BEGIN(c, fmi3DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime) {
        logf_(g, fmi3Error, "fmi3DoStep: a result pointer is NULL (eventHandlingNeeded, terminateSimulation, "
              "earlyReturn and lastSuccessfulTime are all required)");
        return fmi3Error;
    }
    *eventHandlingNeeded = fmi3False, *terminateSimulation = fmi3False, *earlyReturn = fmi3False;
    *lastSuccessfulTime = g->time;
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
        logf_(g, fmi3Error, "communication step size %g at t = %g must be finite and > 0", h, t);
        return fmi3Error;
    }
    if (fabs(t - g->time) > TIME_TOLERANCE * fmax(1.0, fabs(g->time))) {
        logf_(g, fmi3Error, "fmi3DoStep: the communication point t = %.17g is not this FMU's time %.17g (the end "
              "of its last step): restore an FMU state to step from another time", t, g->time);
        return fmi3Error;
    }
    fmi3Status s = (fmi3Status)g->be->do_step(g->model, t, h);
    if (s <= fmi3Warning) {
        unsigned bad = afc_non_finite_output(g);
        if (bad) {
            logf_(g, fmi3Discard, "step at t = %g s: output %s = %g is not finite: the step is discarded "
                  "(restore an FMU state to go on)", t, g->names[bad], g->real[bad]);
            s = fmi3Discard;
        }
    }
    if (s <= fmi3Warning) {
        g->time = t + h;
        g->state = S_STEP;
    } else if (s == fmi3Discard) {
        g->state = S_STEP_FAILED;
    }
    *lastSuccessfulTime = g->time;
    return s;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    (void)vr, (void)nvr, (void)orders, (void)values, (void)nValues;
    NOT_PROVIDED(c, "fmi3GetOutputDerivatives is not provided (maxOutputDerivativeOrder is 0)");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clockReference, fmi3Float64 activationTime)
{
    (void)clockReference, (void)activationTime;
    NOT_PROVIDED(c, "fmi3ActivateModelPartition: Scheduled Execution is not provided");
}

/* ------------------------------------------------------------ FMU states */
/* The FMU states: front_common.c (the handles of this instance, the backend's checked bytes). */
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state)
{
    BEGIN(c, fmi3GetFMUState);
    return (fmi3Status)afc_get_fmu_state(g, "fmi3GetFMUState", state);
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state)
{
    BEGIN(c, fmi3SetFMUState);
    fmi3Status s = (fmi3Status)afc_set_fmu_state(g, "fmi3SetFMUState", state);
    if (s <= fmi3Warning && g->state == S_STEP_FAILED) g->state = S_STEP;
    return s;
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state)
{
    BEGIN(c, fmi3FreeFMUState);
    return (fmi3Status)afc_free_fmu_state(g, "fmi3FreeFMUState", state);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size)
{
    BEGIN(c, fmi3SerializeFMUState);
    return (fmi3Status)afc_serialized_size(g, "fmi3SerializedFMUStateSize", state, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size)
{
    BEGIN(c, fmi3SerializeFMUState);
    return (fmi3Status)afc_serialize(g, "fmi3SerializeFMUState", state, (char *)bytes, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState *state)
{
    BEGIN(c, fmi3SerializeFMUState);
    return (fmi3Status)afc_deserialize(g, "fmi3DeserializeFMUState", (const char *)bytes, size, state);
}

/* ---------------------------------------- what this FMU does not provide */
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    NOT_PROVIDED(c, "fmi3GetDirectionalDerivative is not provided (providesDirectionalDerivatives is false)");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    NOT_PROVIDED(c, "fmi3GetAdjointDerivative is not provided (providesAdjointDerivatives is false)");
}

#define NO_CLOCKS "this FMU has no clocks"
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    (void)vr, (void)nvr, (void)intervals, (void)qualifiers;
    NOT_PROVIDED(c, "fmi3GetIntervalDecimal: " NO_CLOCKS);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)vr, (void)nvr, (void)counters, (void)resolutions, (void)qualifiers;
    NOT_PROVIDED(c, "fmi3GetIntervalFraction: " NO_CLOCKS);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[])
{
    (void)vr, (void)nvr, (void)shifts;
    NOT_PROVIDED(c, "fmi3GetShiftDecimal: " NO_CLOCKS);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NOT_PROVIDED(c, "fmi3GetShiftFraction: " NO_CLOCKS);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[])
{
    (void)vr, (void)nvr, (void)intervals;
    NOT_PROVIDED(c, "fmi3SetIntervalDecimal: " NO_CLOCKS);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NOT_PROVIDED(c, "fmi3SetIntervalFraction: " NO_CLOCKS);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[])
{
    (void)vr, (void)nvr, (void)shifts;
    NOT_PROVIDED(c, "fmi3SetShiftDecimal: " NO_CLOCKS);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NOT_PROVIDED(c, "fmi3SetShiftFraction: " NO_CLOCKS);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c)
{
    NOT_PROVIDED(c, "fmi3EvaluateDiscreteStates is not provided (providesEvaluateDiscreteStates is false)");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate, (void)terminateSimulation, (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged, (void)nextEventTimeDefined, (void)nextEventTime;
    NOT_PROVIDED(c, "fmi3UpdateDiscreteStates: Event Mode is not provided");
}

#define NO_ME "is for Model Exchange, which this FMU does not provide"
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { NOT_PROVIDED(c, "fmi3EnterContinuousTimeMode " NO_ME); }

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    NOT_PROVIDED(c, "fmi3CompletedIntegratorStep " NO_ME);
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time)
{
    (void)time;
    NOT_PROVIDED(c, "fmi3SetTime " NO_ME);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t nx)
{
    (void)x, (void)nx;
    NOT_PROVIDED(c, "fmi3SetContinuousStates " NO_ME);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t nx)
{
    (void)derivatives, (void)nx;
    NOT_PROVIDED(c, "fmi3GetContinuousStateDerivatives " NO_ME);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t ni)
{
    (void)eventIndicators, (void)ni;
    NOT_PROVIDED(c, "fmi3GetEventIndicators " NO_ME);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx)
{
    (void)x, (void)nx;
    NOT_PROVIDED(c, "fmi3GetContinuousStates " NO_ME);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t nx)
{
    (void)nominals, (void)nx;
    NOT_PROVIDED(c, "fmi3GetNominalsOfContinuousStates " NO_ME);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n)
{
    (void)n;
    NOT_PROVIDED(c, "fmi3GetNumberOfEventIndicators " NO_ME);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n)
{
    (void)n;
    NOT_PROVIDED(c, "fmi3GetNumberOfContinuousStates " NO_ME);
}
