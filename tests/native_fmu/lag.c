/*
 * A third-party FMU for the master's tests: FMI 2.0 co-simulation in plain C, no Python.
 * A first-order lag dy/dt = (u - y) / tau, stepped exactly: y <- u + (y - u) exp(-h / tau).
 * Every doStep logs from a worker thread of its own and waits for it (as some tools' FMUs
 * do): a host that held the GIL over the call would deadlock in its logger.
 *
 * Value references: 0 tau (parameter, s), 1 u (input), 2 y (output), 3 steps (Integer output).
 */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

typedef struct {
    fmi2CallbackFunctions cb;
    fmi2String name;
    double tau, u, y;
    int steps;
} Lag;

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging)
{
    (void)guid; (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !cb) return NULL;
    Lag *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->cb = *cb;
    m->name = name;
    m->tau = 0.1;
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

static void *log_step(void *arg)
{
    Lag *m = arg;
    m->cb.logger(m->cb.componentEnvironment, m->name, fmi2OK, "logAll", "step %d logged from a worker thread",
                 m->steps);
    return NULL;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior)
{
    (void)t; (void)no_prior;
    Lag *m = c;
    if (!(h > 0)) return fmi2Error;
    m->y = m->u + (m->y - m->u) * exp(-h / m->tau);
    m->steps += 1;
    pthread_t worker;
    if (pthread_create(&worker, NULL, log_step, m) != 0) return fmi2Error;
    pthread_join(worker, NULL);
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[])
{
    Lag *m = c;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] == 0 && value[i] > 0) m->tau = value[i];
        else if (vr[i] == 1) m->u = value[i];
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[])
{
    Lag *m = c;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] > 2) return fmi2Error;
        value[i] = vr[i] == 0 ? m->tau : vr[i] == 1 ? m->u : m->y;
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[])
{
    Lag *m = c;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] != 3) return fmi2Error;
        value[i] = m->steps;
    }
    return fmi2OK;
}

/* What the lag does not use: accepted without effect, or refused. */
#define ACCEPT(decl) fmi2Status decl { return fmi2OK; }
#define REFUSE(decl) fmi2Status decl { return fmi2Error; }
ACCEPT(fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]))
ACCEPT(fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real t0, fmi2Boolean stop_on,
                           fmi2Real stop))
ACCEPT(fmi2EnterInitializationMode(fmi2Component c))
ACCEPT(fmi2ExitInitializationMode(fmi2Component c))
ACCEPT(fmi2Terminate(fmi2Component c))
ACCEPT(fmi2Reset(fmi2Component c))
REFUSE(fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]))
REFUSE(fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]))
REFUSE(fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]))
REFUSE(fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]))
REFUSE(fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]))
REFUSE(fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s))
REFUSE(fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s))
REFUSE(fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s))
REFUSE(fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n))
REFUSE(fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n))
REFUSE(fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s))
REFUSE(fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                    const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[]))
REFUSE(fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                   const fmi2Real v[]))
REFUSE(fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                    fmi2Real v[]))
REFUSE(fmi2CancelStep(fmi2Component c))
REFUSE(fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v))
REFUSE(fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v))
REFUSE(fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v))
REFUSE(fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v))
REFUSE(fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v))
