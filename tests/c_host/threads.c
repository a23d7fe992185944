/*
 * Two instances of one FMI 2.0 co-simulation FMU stepped concurrently from two threads, then the
 * same two runs one after the other in the main thread (the tests build it and the FMU with
 * ThreadSanitizer). Usage:
 *   threads BINARY RESOURCE_URI GUID STEP STEPS OUT_VR [r|i|s VR VALUE_0 VALUE_1]...
 * Instance k sets each listed Real (r), Integer (i) or String (s) to VALUE_k in Initialization
 * Mode, then
 * takes STEPS steps of STEP seconds, reading the Real OUT_VR after each. Prints one line
 * "PHASE K v1 v2 ..." per run (PHASE concurrent or sequential, %.17g) and exits 0, or exits 1 with
 * the failing call on stderr.
 */
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_STARTS 32

typedef struct { char kind; fmi2ValueReference vr; double value[2]; const char *text[2]; } Start;

static struct {
    void *lib;
    const char *uri, *guid;
    double step;
    int steps;
    fmi2ValueReference out;
    Start starts[MAX_STARTS];
    int n_starts;
} plan;

typedef struct { int k; double *values; int ok; } Run;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env; (void)category;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s %d] ", name, (int)status);
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

static void *sym(const char *name)
{
    void *p = dlsym(plan.lib, name);
    if (!p) { fprintf(stderr, "no symbol %s\n", name); exit(2); }
    return p;
}

#define CALL(expr) do { if ((expr) > fmi2Warning) { fprintf(stderr, "%s failed\n", #expr); return NULL; } } while (0)

static void *simulate(void *arg)
{
    Run *run = arg;
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    char name[16];
    snprintf(name, sizeof name, "i%d", run->k);
    fmi2Component c = ((fmi2InstantiateTYPE *)sym("fmi2Instantiate"))(name, fmi2CoSimulation, plan.guid, plan.uri,
                                                                       &cb, fmi2False, fmi2False);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return NULL; }
    CALL(((fmi2SetupExperimentTYPE *)sym("fmi2SetupExperiment"))(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CALL(((fmi2EnterInitializationModeTYPE *)sym("fmi2EnterInitializationMode"))(c));
    for (int i = 0; i < plan.n_starts; ++i) {
        const Start *s = &plan.starts[i];
        if (s->kind == 'r') {
            CALL(((fmi2SetRealTYPE *)sym("fmi2SetReal"))(c, &s->vr, 1, &s->value[run->k]));
        } else if (s->kind == 's') {
            CALL(((fmi2SetStringTYPE *)sym("fmi2SetString"))(c, &s->vr, 1, &s->text[run->k]));
        } else {
            const fmi2Integer v = (fmi2Integer)s->value[run->k];
            CALL(((fmi2SetIntegerTYPE *)sym("fmi2SetInteger"))(c, &s->vr, 1, &v));
        }
    }
    CALL(((fmi2ExitInitializationModeTYPE *)sym("fmi2ExitInitializationMode"))(c));
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)sym("fmi2DoStep");
    fmi2GetRealTYPE *get_real = (fmi2GetRealTYPE *)sym("fmi2GetReal");
    for (int n = 0; n < plan.steps; ++n) {
        CALL(do_step(c, n * plan.step, plan.step, fmi2True));
        CALL(get_real(c, &plan.out, 1, &run->values[n]));
    }
    CALL(((fmi2TerminateTYPE *)sym("fmi2Terminate"))(c));
    ((fmi2FreeInstanceTYPE *)sym("fmi2FreeInstance"))(c);
    run->ok = 1;
    return NULL;
}

static void print(const char *phase, const Run *run)
{
    printf("%s %d", phase, run->k);
    for (int n = 0; n < plan.steps; ++n)
        printf(" %.17g", run->values[n]);
    printf("\n");
}

int main(int argc, char **argv)
{
    if (argc < 7 || (argc - 7) % 4) {
        fprintf(stderr, "usage: %s BINARY URI GUID STEP STEPS OUT_VR [r|i|s VR V0 V1]...\n", argv[0]);
        return 2;
    }
    plan.lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!plan.lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    plan.uri = argv[2], plan.guid = argv[3];
    plan.step = strtod(argv[4], NULL), plan.steps = atoi(argv[5]);
    plan.out = (fmi2ValueReference)strtoul(argv[6], NULL, 10);
    for (int i = 7; i < argc && plan.n_starts < MAX_STARTS; i += 4) {
        Start *s = &plan.starts[plan.n_starts++];
        s->kind = argv[i][0], s->vr = (fmi2ValueReference)strtoul(argv[i + 1], NULL, 10);
        s->text[0] = argv[i + 2], s->text[1] = argv[i + 3];
        s->value[0] = strtod(argv[i + 2], NULL), s->value[1] = strtod(argv[i + 3], NULL);
    }
    Run runs[2][2];
    for (int phase = 0; phase < 2; ++phase)
        for (int k = 0; k < 2; ++k)
            runs[phase][k] = (Run){k, calloc((size_t)plan.steps, sizeof(double)), 0};
    pthread_t threads[2];
    for (int k = 0; k < 2; ++k)
        if (pthread_create(&threads[k], NULL, simulate, &runs[0][k])) { fprintf(stderr, "pthread_create\n"); return 2; }
    for (int k = 0; k < 2; ++k)
        pthread_join(threads[k], NULL);
    for (int k = 0; k < 2; ++k)
        simulate(&runs[1][k]);
    int ok = 1;
    for (int phase = 0; phase < 2; ++phase)
        for (int k = 0; k < 2; ++k) {
            ok &= runs[phase][k].ok;
            print(phase ? "sequential" : "concurrent", &runs[phase][k]);
            free(runs[phase][k].values);
        }
    return ok ? 0 : 1;
}
