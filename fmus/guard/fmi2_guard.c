/*
 * The FMU binary of an airfoil-cosim FMU: FMI 2.0 co-simulation entry points.
 *
 * It enforces the FMI 2.0 state machine (illegal calls are refused with
 * fmi2Error), refuses non-finite Real inputs and parameters, unknown value
 * references and writes to outputs, and logs every refusal with the
 * variable's name and value. The FMU's Real values live here, in C memory
 * shared with the Python slave, so fmi2GetReal and fmi2SetReal never enter
 * Python; everything else is passed to the Python bridge (afc_python.so
 * beside this library, see python_bridge.c), which runs the slave in the
 * host's interpreter. This library itself needs no Python: loaded by a host
 * without one, it says so instead of failing to load.
 *
 * The variable table comes from resources/guard.txt, one line per variable:
 *   <valueReference> <kind> <type> <name>
 * kind: fixed (fixed parameter), tunable, input, output, local;
 * type: Real, Integer, Boolean, String. resources/afc_slave.txt names the
 * slave's module and class.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "afc_bridge.h"

enum { S_INSTANTIATED, S_INIT, S_STEP, S_TERMINATED, S_FAILED };
enum { K_FIXED, K_TUNABLE, K_INPUT, K_OUTPUT, K_LOCAL, K_NONE };
enum { T_REAL, T_INTEGER, T_BOOLEAN, T_STRING, T_NONE };

typedef struct {
    fmi2CallbackFunctions cb;
    char name[256];
    int state;
    int n_vars;
    int *kind;
    int *type;
    char (*names)[64];
    double *real;  /* Real values by value reference, shared with the Python slave */
    const AfcBridge *py;
    AfcSlave *slave;
    /* what fmi2Reset needs to make the slave again */
    char resources[4096], module[256], cls[256];
    int visible;
} Guard;

static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "step mode",
                                    "terminated", "failed"};
static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String", "?"};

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

/* The bridge's messages (the Python slave's log, exceptions). */
static void bridge_log(void *ctx, int status, const char *category, const char *message)
{
    Guard *g = ctx;
    if (g->cb.logger)
        g->cb.logger(g->cb.componentEnvironment, g->name, (fmi2Status)status, category, "%s", message);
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
    if (!f) {
        logf_(g, fmi2Error, "cannot read %s", path);
        return 0;
    }
    int cap = 64, n = 0;
    g->kind = malloc(sizeof(int) * cap);
    g->type = malloc(sizeof(int) * cap);
    g->names = calloc(cap, sizeof(*g->names));
    for (int i = 0; i < cap; ++i) { g->kind[i] = K_NONE; g->type[i] = T_NONE; }
    int vr;
    char kind[32], type[32], name[64];
    while (fscanf(f, "%d %31s %31s %63s", &vr, kind, type, name) == 4) {
        if (vr < 0 || vr > 1000000) continue;
        if (vr >= cap) {
            int old = cap;
            while (vr >= cap) cap *= 2;
            g->kind = realloc(g->kind, sizeof(int) * cap);
            g->type = realloc(g->type, sizeof(int) * cap);
            g->names = realloc(g->names, sizeof(*g->names) * cap);
            for (int i = old; i < cap; ++i) { g->kind[i] = K_NONE; g->type[i] = T_NONE; g->names[i][0] = 0; }
        }
        g->kind[vr] = !strcmp(kind, "fixed") ? K_FIXED : !strcmp(kind, "tunable") ? K_TUNABLE
                    : !strcmp(kind, "input") ? K_INPUT : !strcmp(kind, "output") ? K_OUTPUT : K_LOCAL;
        g->type[vr] = !strcmp(type, "Real") ? T_REAL : !strcmp(type, "Integer") ? T_INTEGER
                    : !strcmp(type, "Boolean") ? T_BOOLEAN : T_STRING;
        snprintf(g->names[vr], sizeof g->names[vr], "%s", name);
        if (vr + 1 > n) n = vr + 1;
    }
    fclose(f);
    g->n_vars = n;
    g->real = calloc(n > 0 ? n : 1, sizeof(double));
    if (n == 0) logf_(g, fmi2Error, "%s lists no variables", path);
    return n > 0;
}

/* dlopen the bridge that lies beside this library (it stays loaded for the life of the process). */
static int load_bridge(Guard *g)
{
    Dl_info info;
    if (!dladdr((void *)load_bridge, &info) || !info.dli_fname) {
        logf_(g, fmi2Error, "cannot locate the FMU binary");
        return 0;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s", info.dli_fname);
    char *slash = strrchr(path, '/');
    snprintf(slash ? slash + 1 : path, sizeof path - (slash ? (size_t)(slash + 1 - path) : 0),
             "afc_python.so");
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!lib) {
        const char *err = dlerror();
        if (err && strstr(err, "undefined symbol: Py"))
            logf_(g, fmi2Error, "this FMU runs inside a Python host process (needsExecutionTool: the "
                                "Python model needs the host's interpreter, e.g. fmpy or libcosimpy): %s", err);
        else
            logf_(g, fmi2Error, "cannot load %s: %s", path, err ? err : "?");
        return 0;
    }
    const AfcBridge *(*entry)(void) = (const AfcBridge *(*)(void))dlsym(lib, "afc_bridge");
    if (!entry || !(g->py = entry()) || g->py->version != AFC_BRIDGE_VERSION) {
        logf_(g, fmi2Error, "%s is not a matching airfoil-cosim bridge", path);
        return 0;
    }
    return 1;
}

static int read_slave_name(Guard *g, const char *resources, char *module, char *cls)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/afc_slave.txt", resources);
    FILE *f = fopen(path, "r");
    int ok = f && fscanf(f, "%255s %255s", module, cls) == 2;
    if (f) fclose(f);
    if (!ok) logf_(g, fmi2Error, "cannot read the slave's module and class from %s", path);
    return ok;
}

static fmi2Status refuse(Guard *g, const char *what)
{
    logf_(g, fmi2Error, "%s is not allowed in %s (FMI 2.0 state machine)", what,
          STATE_NAMES[g->state]);
    return fmi2Error;
}

/* Value references exist and have the type of the call. */
static fmi2Status check_refs(Guard *g, const fmi2ValueReference vr[], size_t nvr, int type)
{
    for (size_t i = 0; i < nvr; ++i) {
        if ((int)vr[i] >= g->n_vars || g->type[vr[i]] == T_NONE) {
            logf_(g, fmi2Error, "unknown value reference %u", vr[i]);
            return fmi2Error;
        }
        if (g->type[vr[i]] != type) {
            logf_(g, fmi2Error, "variable %s (value reference %u) is %s, not %s", g->names[vr[i]], vr[i],
                  TYPE_NAMES[g->type[vr[i]]], TYPE_NAMES[type]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

static fmi2Status check_set(Guard *g, const fmi2ValueReference vr[], size_t nvr, const fmi2Real *values,
                            int type)
{
    if (check_refs(g, vr, nvr, type) != fmi2OK) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) {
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

static void free_guard(Guard *g)
{
    free(g->kind);
    free(g->type);
    free(g->names);
    free(g->real);
    free(g);
}

/* ------------------------------------------------------------------ API */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuGUID;
    (void)loggingOn;  /* the model logs only warnings and errors: they are always passed on */
    Guard *g = calloc(1, sizeof(Guard));
    if (!g || !functions) { free(g); return NULL; }
    g->cb = *functions;
    snprintf(g->name, sizeof g->name, "%s", instanceName ? instanceName : "?");
    if (fmuType != fmi2CoSimulation) {
        logf_(g, fmi2Error, "only co-simulation is supported");
        free_guard(g);
        return NULL;
    }
    if (!fmuResourceLocation || !uri_to_path(fmuResourceLocation, g->resources, sizeof g->resources)) {
        logf_(g, fmi2Error, "no resource location given");
        free_guard(g);
        return NULL;
    }
    if (!load_table(g, g->resources) || !read_slave_name(g, g->resources, g->module, g->cls) ||
        !load_bridge(g)) {
        free_guard(g);
        return NULL;
    }
    g->visible = visible;
    g->slave = g->py->instantiate(g->resources, g->module, g->cls, g->name, visible, g->real,
                                  (size_t)g->n_vars, bridge_log, g);
    if (!g->slave) {
        logf_(g, fmi2Error, "the Python model failed to instantiate (see the messages above)");
        free_guard(g);
        return NULL;
    }
    g->state = S_INSTANTIATED;
    return g;
}

void fmi2FreeInstance(fmi2Component c)
{
    Guard *g = c;
    if (!g) return;
    if (g->slave) g->py->free_slave(g->slave);
    free_guard(g);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    (void)c; (void)on; (void)n; (void)cats;  /* warnings and errors are always passed on */
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state != S_INSTANTIATED) return refuse(g, "fmi2SetupExperiment");
    if (!isfinite(start) || (stopDef && !(stop >= start)) || (tolDef && !(tol > 0))) {
        logf_(g, fmi2Error, "setup experiment: start %g, stop %g (defined %d), tolerance %g (defined %d) "
              "must be finite with stop >= start and tolerance > 0", start, stop, stopDef, tol, tolDef);
        return fmi2Error;
    }
    return (fmi2Status)g->py->setup_experiment(g->slave, tolDef, tol, start, stopDef, stop);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state != S_INSTANTIATED) return refuse(g, "fmi2EnterInitializationMode");
    fmi2Status s = (fmi2Status)g->py->enter_initialization(g->slave);
    if (s == fmi2OK) g->state = S_INIT;
    return s;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state != S_INIT) return refuse(g, "fmi2ExitInitializationMode");
    fmi2Status s = (fmi2Status)g->py->exit_initialization(g->slave);
    if (s == fmi2OK) g->state = S_STEP;
    return s;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state != S_STEP && g->state != S_INIT) return refuse(g, "fmi2Terminate");
    fmi2Status s = (fmi2Status)g->py->terminate(g->slave);
    g->state = S_TERMINATED;
    return s;
}

/* Back to the state after fmi2Instantiate: a fresh Python slave (start values, no model). */
fmi2Status fmi2Reset(fmi2Component c)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    memset(g->real, 0, sizeof(double) * (size_t)g->n_vars);  /* the old slave is idle from here */
    AfcSlave *fresh = g->py->instantiate(g->resources, g->module, g->cls, g->name, g->visible, g->real,
                                         (size_t)g->n_vars, bridge_log, g);
    if (!fresh) {
        logf_(g, fmi2Error, "fmi2Reset: the Python model failed to instantiate again");
        g->state = S_FAILED;
        return fmi2Error;
    }
    g->py->free_slave(g->slave);
    g->slave = fresh;
    g->state = S_INSTANTIATED;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state == S_FAILED) return refuse(g, "fmi2GetReal");
    if (check_refs(g, vr, nvr, T_REAL) != fmi2OK) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) value[i] = g->real[vr[i]];
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state == S_TERMINATED || g->state == S_FAILED) return refuse(g, "fmi2SetReal");
    if (check_set(g, vr, nvr, value, T_REAL) != fmi2OK) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) g->real[vr[i]] = value[i];
    /* Before the model exists, outputs may follow from parameters (a body's initial state). */
    if (g->state == S_INSTANTIATED || g->state == S_INIT) return (fmi2Status)g->py->reals_set(g->slave);
    return fmi2OK;
}

#define GETTER(T, Name, TYPE, fn) \
fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, T value[]) \
{ \
    Guard *g = c; \
    if (!g) return fmi2Error; \
    if (g->state == S_FAILED) return refuse(g, "fmi2Get" #Name); \
    if (check_refs(g, vr, nvr, TYPE) != fmi2OK) return fmi2Error; \
    return (fmi2Status)g->py->fn(g->slave, vr, nvr, value); \
}
GETTER(fmi2Integer, Integer, T_INTEGER, get_ints)
GETTER(fmi2Boolean, Boolean, T_BOOLEAN, get_bools)
GETTER(fmi2String, String, T_STRING, get_strings)

#define SETTER(T, Name, TYPE, fn) \
fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const T value[]) \
{ \
    Guard *g = c; \
    if (!g) return fmi2Error; \
    if (g->state == S_TERMINATED || g->state == S_FAILED) return refuse(g, "fmi2Set" #Name); \
    if (check_set(g, vr, nvr, NULL, TYPE) != fmi2OK) return fmi2Error; \
    return (fmi2Status)g->py->fn(g->slave, vr, nvr, value); \
}
SETTER(fmi2Integer, Integer, T_INTEGER, set_ints)
SETTER(fmi2Boolean, Boolean, T_BOOLEAN, set_bools)
SETTER(fmi2String, String, T_STRING, set_strings)

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    (void)noSetPrior;
    if (g->state != S_STEP) return refuse(g, "fmi2DoStep");
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
        logf_(g, fmi2Error, "communication step size %g at t = %g must be finite and > 0", h, t);
        return fmi2Error;
    }
    return (fmi2Status)g->py->do_step(g->slave, t, h);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    logf_(g, fmi2Error, "fmi2CancelStep is not supported (steps are synchronous)");
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state == S_FAILED) return refuse(g, "fmi2GetFMUstate");
    if (!state) { logf_(g, fmi2Error, "fmi2GetFMUstate: no state pointer given"); return fmi2Error; }
    return (fmi2Status)g->py->get_state(g->slave, state);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (g->state == S_FAILED || g->state == S_TERMINATED) return refuse(g, "fmi2SetFMUstate");
    return (fmi2Status)g->py->set_state(g->slave, state);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (state && *state) {
        g->py->free_state(*state);
        *state = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    return (fmi2Status)g->py->serialized_size(g->slave, state, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    return (fmi2Status)g->py->serialize(g->slave, state, bytes, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (!state) { logf_(g, fmi2Error, "fmi2DeSerializeFMUstate: no state pointer given"); return fmi2Error; }
    return (fmi2Status)g->py->deserialize(g->slave, bytes, size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                        fmi2Real dz[])
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    logf_(g, fmi2Error, "fmi2GetDirectionalDerivative is not supported");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    logf_(g, fmi2Error, "fmi2SetRealInputDerivatives is not supported");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    logf_(g, fmi2Error, "fmi2GetRealOutputDerivatives is not supported");
    return fmi2Error;
}

/* Steps are synchronous: nothing is ever pending. After a discarded step a master may ask
   where the FMU stopped (fmi2LastSuccessfulTime) and whether it wants to end (fmi2Terminated). */
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)c; (void)s; (void)value;
    return fmi2Discard;  /* fmi2DoStepStatus: only defined after fmi2Pending */
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    Guard *g = c;
    if (!g) return fmi2Error;  /* no instance */
    if (s != fmi2LastSuccessfulTime || !value) return fmi2Discard;
    if (g->state != S_STEP && g->state != S_TERMINATED) return refuse(g, "fmi2GetRealStatus");
    return (fmi2Status)g->py->time(g->slave, value);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)c;
    if (s != fmi2Terminated || !value) return fmi2Discard;
    *value = fmi2False;  /* the models never ask to end the simulation */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
