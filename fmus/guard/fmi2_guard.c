/*
 * FMI 2.0 co-simulation guard around the pythonfmu export library.
 *
 * pythonfmu turns any Python exception into fmi2Fatal and destroys the
 * instance, does not enforce the FMI state machine, and its library may
 * crash the process at exit when it is unloaded. This guard is the FMU's
 * binary: it loads the pythonfmu library from the FMU's resources (never
 * unloading it), refuses calls that the FMI 2.0 state machine forbids with
 * fmi2Error, refuses non-finite Real inputs and parameters with fmi2Error,
 * and turns the model's own error flag (Integer variable 0, "fmu_status",
 * set by the Python glue instead of raising) into fmi2Error. Every refusal
 * is logged with the variable's name and value.
 *
 * The variable table comes from resources/guard.txt, one line per variable:
 *   <valueReference> <kind> <name>
 * kind: fixed (fixed parameter), tunable, input, output, local.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

enum { S_INSTANTIATED, S_INIT, S_STEP, S_TERMINATED, S_FAILED };
enum { K_FIXED, K_TUNABLE, K_INPUT, K_OUTPUT, K_LOCAL };

typedef struct {
    fmi2CallbackFunctions cb;
    char name[256];
    int state;
    fmi2Component inner;
    int n_vars;
    int *kind;
    char (*names)[64];
    /* the inner library's entry points */
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetDebugLoggingTYPE *SetDebugLogging;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2GetBooleanTYPE *GetBoolean;
    fmi2GetStringTYPE *GetString;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2SetStringTYPE *SetString;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2DoStepTYPE *DoStep;
} Guard;

static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "step mode",
                                    "terminated", "failed"};

static void logf_(Guard *g, fmi2Status status, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (g->cb.logger)
        g->cb.logger(g->cb.componentEnvironment, g->name, status,
                     status == fmi2OK ? "logAll" : "logStatusError", "%s", msg);
}

static int uri_to_path(const char *uri, char *out, size_t n)
{
    const char *p = uri;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost", 9) == 0) p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    size_t j = 0;
    for (; *p && j + 1 < n; ++p) {
        if (*p == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            out[j++] = (char)strtol(hex, NULL, 16);
            p += 2;
        } else {
            out[j++] = *p;
        }
    }
    out[j] = 0;
    while (j > 0 && out[j - 1] == '/') out[--j] = 0;
    return j > 0;
}

static int load_table(Guard *g, const char *resources)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/guard.txt", resources);
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    int cap = 64, n = 0;
    g->kind = calloc(cap, sizeof(int));
    g->names = calloc(cap, sizeof(*g->names));
    int vr;
    char kind[32], name[64];
    while (fscanf(f, "%d %31s %63s", &vr, kind, name) == 3) {
        if (vr < 0) continue;
        if (vr >= cap) {
            int old = cap;
            while (vr >= cap) cap *= 2;
            g->kind = realloc(g->kind, sizeof(int) * cap);
            g->names = realloc(g->names, sizeof(*g->names) * cap);
            for (int i = old; i < cap; ++i) { g->kind[i] = K_LOCAL; g->names[i][0] = 0; }
        }
        int k = !strcmp(kind, "fixed") ? K_FIXED : !strcmp(kind, "tunable") ? K_TUNABLE
              : !strcmp(kind, "input") ? K_INPUT : !strcmp(kind, "output") ? K_OUTPUT : K_LOCAL;
        g->kind[vr] = k;
        snprintf(g->names[vr], sizeof g->names[vr], "%s", name);
        if (vr + 1 > n) n = vr + 1;
    }
    fclose(f);
    g->n_vars = n;
    return n > 0;
}

#define LOAD(sym) \
    if (!(g->sym = (fmi2##sym##TYPE *)dlsym(lib, "fmi2" #sym))) { \
        logf_(g, fmi2Error, "pythonfmu library lacks fmi2" #sym); return 0; }

static int load_inner(Guard *g, const char *resources)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/pythonfmu_export.so", resources);
    /* RTLD_NODELETE: the library stays loaded for the life of the process
       (unloading it may corrupt the heap at exit). */
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!lib) {
        logf_(g, fmi2Error, "cannot load %s: %s", path, dlerror());
        return 0;
    }
    LOAD(Instantiate) LOAD(FreeInstance) LOAD(SetDebugLogging) LOAD(SetupExperiment)
    LOAD(EnterInitializationMode) LOAD(ExitInitializationMode) LOAD(Terminate) LOAD(Reset)
    LOAD(GetReal) LOAD(GetInteger) LOAD(GetBoolean) LOAD(GetString) LOAD(SetReal)
    LOAD(SetInteger) LOAD(SetBoolean) LOAD(SetString) LOAD(GetFMUstate) LOAD(SetFMUstate)
    LOAD(FreeFMUstate) LOAD(SerializedFMUstateSize) LOAD(SerializeFMUstate)
    LOAD(DeSerializeFMUstate) LOAD(DoStep)
    return 1;
}

/* The model's own verdict: Integer 0 is 0 (ok), 1 (discard) or 2 (error). */
static fmi2Status model_status(Guard *g, fmi2Status forwarded)
{
    if (forwarded == fmi2Fatal) {
        g->state = S_FAILED;
        return fmi2Fatal;
    }
    fmi2ValueReference vr = 0;
    fmi2Integer flag = 0;
    if (g->GetInteger(g->inner, &vr, 1, &flag) != fmi2OK) return fmi2Error;
    if (flag >= 2) return fmi2Error;
    if (flag == 1 && forwarded == fmi2OK) return fmi2Discard;
    if (flag == 0 && forwarded == fmi2Discard) return fmi2Discard;
    return forwarded;
}

static fmi2Status refuse(Guard *g, const char *what)
{
    logf_(g, fmi2Error, "%s is not allowed in %s (FMI 2.0 state machine)", what,
          STATE_NAMES[g->state]);
    return fmi2Error;
}

static fmi2Status check_set(Guard *g, const fmi2ValueReference vr[], size_t nvr, const fmi2Real *values)
{
    for (size_t i = 0; i < nvr; ++i) {
        if ((int)vr[i] >= g->n_vars) {
            logf_(g, fmi2Error, "unknown value reference %u", vr[i]);
            return fmi2Error;
        }
        int k = g->kind[vr[i]];
        const char *name = g->names[vr[i]];
        if (k == K_OUTPUT || k == K_LOCAL) {
            logf_(g, fmi2Error, "variable %s is not an input or parameter and cannot be set", name);
            return fmi2Error;
        }
        if (k == K_FIXED && g->state != S_INSTANTIATED && g->state != S_INIT) {
            logf_(g, fmi2Error, "fixed parameter %s cannot be set in %s", name, STATE_NAMES[g->state]);
            return fmi2Error;
        }
        if (values && !isfinite(values[i])) {
            logf_(g, fmi2Error, "variable %s = %g is not finite", name, values[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* ------------------------------------------------------------------ API */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Guard *g = calloc(1, sizeof(Guard));
    if (!g || !functions) return NULL;
    g->cb = *functions;
    snprintf(g->name, sizeof g->name, "%s", instanceName ? instanceName : "?");
    if (fmuType != fmi2CoSimulation) {
        logf_(g, fmi2Error, "only co-simulation is supported");
        free(g);
        return NULL;
    }
    char resources[4096];
    if (!fmuResourceLocation || !uri_to_path(fmuResourceLocation, resources, sizeof resources)) {
        logf_(g, fmi2Error, "no resource location given");
        free(g);
        return NULL;
    }
    if (!load_table(g, resources) || !load_inner(g, resources)) {
        logf_(g, fmi2Error, "cannot read the FMU's resources in %s", resources);
        free(g);
        return NULL;
    }
    /* The Python model logs only warnings and errors: let them all through. */
    g->inner = g->Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions,
                              visible, fmi2True);
    if (!g->inner) {
        logf_(g, fmi2Error, "the Python model failed to instantiate (see the messages above)");
        free(g);
        return NULL;
    }
    if (model_status(g, fmi2OK) != fmi2OK) {
        logf_(g, fmi2Error, "the Python model reported an error at instantiation");
        g->FreeInstance(g->inner);
        free(g);
        return NULL;
    }
    g->state = S_INSTANTIATED;
    return g;
}

void fmi2FreeInstance(fmi2Component c)
{
    Guard *g = c;
    if (!g) return;
    if (g->inner) g->FreeInstance(g->inner);
    free(g->kind);
    free(g->names);
    free(g);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    Guard *g = c;
    (void)on;  /* the model's warnings and errors are always passed on */
    return g->SetDebugLogging(g->inner, fmi2True, n, cats);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop)
{
    Guard *g = c;
    if (g->state != S_INSTANTIATED) return refuse(g, "fmi2SetupExperiment");
    return model_status(g, g->SetupExperiment(g->inner, tolDef, tol, start, stopDef, stop));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Guard *g = c;
    if (g->state != S_INSTANTIATED) return refuse(g, "fmi2EnterInitializationMode");
    fmi2Status s = model_status(g, g->EnterInitializationMode(g->inner));
    if (s == fmi2OK) g->state = S_INIT;
    return s;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Guard *g = c;
    if (g->state != S_INIT) return refuse(g, "fmi2ExitInitializationMode");
    fmi2Status s = model_status(g, g->ExitInitializationMode(g->inner));
    if (s == fmi2OK) g->state = S_STEP;
    return s;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Guard *g = c;
    if (g->state != S_STEP && g->state != S_INIT) return refuse(g, "fmi2Terminate");
    fmi2Status s = g->Terminate(g->inner);
    g->state = S_TERMINATED;
    return s;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Guard *g = c;
    logf_(g, fmi2Error, "fmi2Reset is not supported: free the instance and instantiate again");
    return fmi2Error;
}

#define GETTER(T, Name) \
fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, T value[]) \
{ \
    Guard *g = c; \
    if (g->state == S_FAILED) return refuse(g, "fmi2Get" #Name); \
    for (size_t i = 0; i < nvr; ++i) \
        if ((int)vr[i] >= g->n_vars) { logf_(g, fmi2Error, "unknown value reference %u", vr[i]); return fmi2Error; } \
    return g->Get##Name(g->inner, vr, nvr, value); \
}
GETTER(fmi2Real, Real)
GETTER(fmi2Integer, Integer)
GETTER(fmi2Boolean, Boolean)
GETTER(fmi2String, String)

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Guard *g = c;
    if (g->state == S_TERMINATED || g->state == S_FAILED) return refuse(g, "fmi2SetReal");
    fmi2Status s = check_set(g, vr, nvr, value);
    if (s != fmi2OK) return s;
    /* The Python setters only store values: they cannot fail, so no status query. */
    return g->SetReal(g->inner, vr, nvr, value);
}

#define SETTER(T, Name) \
fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const T value[]) \
{ \
    Guard *g = c; \
    if (g->state == S_TERMINATED || g->state == S_FAILED) return refuse(g, "fmi2Set" #Name); \
    fmi2Status s = check_set(g, vr, nvr, NULL); \
    if (s != fmi2OK) return s; \
    return g->Set##Name(g->inner, vr, nvr, value); \
}
SETTER(fmi2Integer, Integer)
SETTER(fmi2Boolean, Boolean)
SETTER(fmi2String, String)

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{
    Guard *g = c;
    if (g->state != S_STEP) return refuse(g, "fmi2DoStep");
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
        logf_(g, fmi2Error, "communication step size %g at t = %g must be finite and > 0", h, t);
        return fmi2Error;
    }
    /* The model answers fmi2Discard for both discard and error (fmu_status tells which):
       a successful step needs no status query. */
    fmi2Status s = g->DoStep(g->inner, t, h, noSetPrior);
    return s == fmi2OK ? fmi2OK : model_status(g, s);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Guard *g = c;
    logf_(g, fmi2Error, "fmi2CancelStep is not supported (steps are synchronous)");
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Guard *g = c;
    if (g->state == S_FAILED) return refuse(g, "fmi2GetFMUstate");
    return g->GetFMUstate(g->inner, state);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    Guard *g = c;
    if (g->state == S_FAILED || g->state == S_TERMINATED) return refuse(g, "fmi2SetFMUstate");
    return model_status(g, g->SetFMUstate(g->inner, state));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Guard *g = c;
    return g->FreeFMUstate(g->inner, state);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    Guard *g = c;
    return g->SerializedFMUstateSize(g->inner, state, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    Guard *g = c;
    return g->SerializeFMUstate(g->inner, state, bytes, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    Guard *g = c;
    return g->DeSerializeFMUstate(g->inner, bytes, size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                        fmi2Real dz[])
{
    Guard *g = c;
    logf_(g, fmi2Error, "fmi2GetDirectionalDerivative is not supported");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    Guard *g = c;
    logf_(g, fmi2Error, "fmi2SetRealInputDerivatives is not supported");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    Guard *g = c;
    logf_(g, fmi2Error, "fmi2GetRealOutputDerivatives is not supported");
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) { return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) { return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) { return fmi2Discard; }
