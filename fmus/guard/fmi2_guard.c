/*
 * The FMU binary of an airfoil-cosim FMU: FMI 2.0 co-simulation entry points.
 *
 * No call can crash the host. Every entry point first checks that its
 * component is a live instance of this library (a registry: a freed or
 * foreign pointer is refused without being read), then its pointers (NULL
 * arrays with nvr > 0, NULL strings), its value references (unsigned, against
 * the variable table) and types, and the FMI 2.0 state machine; a refusal is
 * fmi2Error with a logged reason naming the variable and value. FMU states
 * are handles of a per-instance registry, so a state that is not this
 * instance's (freed, garbage, another FMU's) is refused too. Queries report
 * their own status, never the last step's.
 *
 * The FMU's Real values are read and written here without entering Python:
 * they live in memory owned by the Python slave (python_bridge.c, the
 * library afc_python.so beside this one, runs it). In Initialization Mode an
 * output read after values were set is first computed from them (FMI 2.0:
 * InitialUnknowns).
 *
 * Python: inside a Python host (fmpy, libcosimpy) the host's interpreter is
 * used. In a host without one, the Python runtime recorded at build time
 * (resources/afc_runtime.txt: its libpython and its environment's python),
 * or the one named by AFC_PYTHON_LIBRARY / AFC_PYTHON_EXECUTABLE, is loaded
 * globally and an isolated interpreter is started (python_embed.c,
 * afc_embed.so) and never finalized.
 *
 * resources/guard.txt lists the variables, one per line:
 *   <valueReference> <kind> <type> <name>
 * kind: fixed (fixed parameter), input, output, local;
 * type: Real, Integer, Boolean, String. resources/afc_slave.txt names the
 * slave's module, vendored package, class and the FMU's GUID.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2Functions.h"
#include "afc_bridge.h"

enum { S_INSTANTIATED, S_INIT, S_STEP, S_TERMINATED, S_FAILED };
enum { K_FIXED, K_INPUT, K_OUTPUT, K_LOCAL, K_NONE };
enum { T_REAL, T_INTEGER, T_BOOLEAN, T_STRING, T_NONE };
#define MAX_VARS 100000u
#define PATH_LEN 4096

typedef struct { void *py; } State;  /* an fmi2FMUstate: the Python slave's state object */

typedef struct {
    fmi2CallbackFunctions cb;
    char name[256];
    int state;
    int stale;  /* values set since the outputs were last computed in Initialization Mode */
    unsigned n_vars;
    unsigned char *kind, *type;
    char (*names)[64];
    double *real;  /* Real values by value reference: the Python slave's buffer */
    const AfcBridge *py;
    AfcSlave *slave;
    State **states;
    size_t n_states, cap_states;
    /* what fmi2Reset needs to make the slave again */
    char resources[PATH_LEN], module[256], package[256], cls[256], guid[128];
    int visible;
} Guard;

static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "step mode",
                                    "terminated", "failed"};
static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String", "?"};

/* ------------------------------------------------------------ logging */
static void logf_(Guard *g, fmi2Status status, const char *fmt, ...)
{
    char msg[2048];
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

/* ------------------------------------------------- the live instances */
static pthread_mutex_t LIVE_LOCK = PTHREAD_MUTEX_INITIALIZER;
static Guard **LIVE;
static size_t N_LIVE, CAP_LIVE;

static int live_add(Guard *g)
{
    int ok = 1;
    pthread_mutex_lock(&LIVE_LOCK);
    if (N_LIVE == CAP_LIVE) {
        size_t cap = CAP_LIVE ? 2 * CAP_LIVE : 16;
        Guard **grown = realloc(LIVE, cap * sizeof *grown);
        if (grown) { LIVE = grown; CAP_LIVE = cap; } else ok = 0;
    }
    if (ok) LIVE[N_LIVE++] = g;
    pthread_mutex_unlock(&LIVE_LOCK);
    return ok;
}

static void live_remove(Guard *g)
{
    pthread_mutex_lock(&LIVE_LOCK);
    for (size_t i = 0; i < N_LIVE; ++i)
        if (LIVE[i] == g) { LIVE[i] = LIVE[--N_LIVE]; break; }
    pthread_mutex_unlock(&LIVE_LOCK);
}

/* c if it is a live instance of this library, else NULL (c itself is never read then). */
static Guard *live(fmi2Component c)
{
    Guard *found = NULL;
    if (!c) return NULL;
    pthread_mutex_lock(&LIVE_LOCK);
    for (size_t i = 0; i < N_LIVE; ++i)
        if (LIVE[i] == c) { found = c; break; }
    pthread_mutex_unlock(&LIVE_LOCK);
    return found;
}

#define INSTANCE(c) Guard *g = live(c); if (!g) return fmi2Error  /* no instance: nothing to log to */

/* ------------------------------------------------------ resource files */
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

static int load_table(Guard *g)
{
    char path[PATH_LEN + 32];
    snprintf(path, sizeof path, "%s/guard.txt", g->resources);
    FILE *f = fopen(path, "r");
    if (!f) {
        logf_(g, fmi2Error, "cannot read %s: is the resource location the FMU's resources folder?", path);
        return 0;
    }
    unsigned cap = 64, n = 0;
    g->kind = malloc(cap);
    g->type = malloc(cap);
    g->names = calloc(cap, sizeof *g->names);
    int ok = g->kind && g->type && g->names;
    if (ok) { memset(g->kind, K_NONE, cap); memset(g->type, T_NONE, cap); }
    unsigned long vr;
    char kind[32], type[32], name[64];
    while (ok && fscanf(f, "%lu %31s %31s %63s", &vr, kind, type, name) == 4) {
        if (vr >= MAX_VARS) continue;
        if (vr >= cap) {
            unsigned old = cap;
            while (vr >= cap) cap *= 2;
            unsigned char *k2 = realloc(g->kind, cap), *t2 = k2 ? realloc(g->type, cap) : NULL;
            if (k2) g->kind = k2;
            if (t2) g->type = t2;
            char (*n2)[64] = t2 ? realloc(g->names, cap * sizeof *g->names) : NULL;
            if (n2) g->names = n2;
            if (!k2 || !t2 || !n2) { ok = 0; break; }
            memset(g->kind + old, K_NONE, cap - old);
            memset(g->type + old, T_NONE, cap - old);
            memset(g->names + old, 0, (cap - old) * sizeof *g->names);
        }
        g->kind[vr] = !strcmp(kind, "fixed") ? K_FIXED : !strcmp(kind, "input") ? K_INPUT
                    : !strcmp(kind, "output") ? K_OUTPUT : K_LOCAL;
        g->type[vr] = !strcmp(type, "Real") ? T_REAL : !strcmp(type, "Integer") ? T_INTEGER
                    : !strcmp(type, "Boolean") ? T_BOOLEAN : T_STRING;
        snprintf(g->names[vr], sizeof g->names[vr], "%s", name);
        if (vr + 1 > n) n = (unsigned)vr + 1;
    }
    fclose(f);
    g->n_vars = n;
    if (!ok) logf_(g, fmi2Error, "out of memory reading %s", path);
    else if (n == 0) logf_(g, fmi2Error, "%s lists no variables", path);
    return ok && n > 0;
}

static int read_slave_name(Guard *g)
{
    char path[PATH_LEN + 32];
    snprintf(path, sizeof path, "%s/afc_slave.txt", g->resources);
    FILE *f = fopen(path, "r");
    int ok = f && fscanf(f, "%255s %255s %255s %127s", g->module, g->package, g->cls, g->guid) == 4;
    if (f) fclose(f);
    if (!ok) logf_(g, fmi2Error, "cannot read the slave's module, package, class and GUID from %s", path);
    return ok;
}

/* The folder of this library, with a trailing slash. */
static int own_folder(char *out, size_t n)
{
    Dl_info info;
    if (!dladdr((void *)own_folder, &info) || !info.dli_fname) return 0;
    snprintf(out, n, "%s", info.dli_fname);
    char *slash = strrchr(out, '/');
    if (slash) slash[1] = 0; else out[0] = 0;
    return 1;
}

/* ------------------------------------------------------ Python runtime */
static pthread_mutex_t RUNTIME_LOCK = PTHREAD_MUTEX_INITIALIZER;

/* "key=value" lines of resources/afc_runtime.txt (written by the build). */
static void runtime_record(Guard *g, const char *key, char *out, size_t n)
{
    char path[PATH_LEN + 32], line[PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/afc_runtime.txt", g->resources);
    out[0] = 0;
    FILE *f = fopen(path, "r");
    if (!f) return;
    size_t k = strlen(key);
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = 0;
        if (!strncmp(line, key, k) && line[k] == '=') { snprintf(out, n, "%s", line + k + 1); break; }
    }
    fclose(f);
}

/* A running interpreter for the bridge: the host's, or one started here. */
static int ensure_python(Guard *g)
{
    int (*is_init)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_init && is_init()) return 1;  /* a Python host, or an interpreter started before */
    pthread_mutex_lock(&RUNTIME_LOCK);
    int ok = 0;
    char library[PATH_LEN], executable[PATH_LEN], version[32], folder[PATH_LEN], path[PATH_LEN + 32];
    char err[2048] = "";
    const char *env_lib = getenv("AFC_PYTHON_LIBRARY"), *env_exe = getenv("AFC_PYTHON_EXECUTABLE");
    runtime_record(g, "library", library, sizeof library);
    runtime_record(g, "executable", executable, sizeof executable);
    runtime_record(g, "version", version, sizeof version);
    if (env_lib && *env_lib) snprintf(library, sizeof library, "%s", env_lib);
    if (env_exe && *env_exe) snprintf(executable, sizeof executable, "%s", env_exe);
    is_init = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_init && is_init()) { ok = 1; goto done; }  /* another instance started it meanwhile */
    if (!is_init) {
        if (!library[0]) {
            logf_(g, fmi2Error, "this FMU's model is Python and no Python runtime is in this process: the "
                  "Python %s that built it has no shared libpython; set AFC_PYTHON_LIBRARY to the "
                  "libpython%s.so of a CPython %s with numpy and scipy", version, version, version);
            goto done;
        }
        /* RTLD_GLOBAL: numpy's extension modules resolve Py* symbols globally. Never unloaded. */
        if (!dlopen(library, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE)) {
            const char *why = dlerror();
            logf_(g, fmi2Error, "cannot load the Python runtime %s (%s): %s; set AFC_PYTHON_LIBRARY to the "
                  "libpython%s.so of a CPython %s with numpy and scipy",
                  library, env_lib && *env_lib ? "from AFC_PYTHON_LIBRARY" : "recorded when the FMU was built",
                  why ? why : "?", version, version);
            goto done;
        }
    }
    if (!executable[0] || access(executable, X_OK) != 0) {
        logf_(g, fmi2Error, "the Python environment %s (%s) does not exist: set AFC_PYTHON_EXECUTABLE to the "
              "python of an environment (e.g. a venv's bin/python) with numpy and scipy",
              executable[0] ? executable : "(none)",
              env_exe && *env_exe ? "from AFC_PYTHON_EXECUTABLE" : "recorded when the FMU was built");
        goto done;
    }
    if (!own_folder(folder, sizeof folder)) {
        logf_(g, fmi2Error, "cannot locate the FMU binary");
        goto done;
    }
    snprintf(path, sizeof path, "%safc_embed.so", folder);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    int (*start)(const char *, char *, size_t) =
        lib ? (int (*)(const char *, char *, size_t))dlsym(lib, "afc_embed_start") : NULL;
    if (!start) {
        const char *why = dlerror();
        logf_(g, fmi2Error, "cannot load %s: %s (the Python runtime %s does not match the Python %s "
              "this FMU was built with?)", path, why ? why : "?", library, version);
        goto done;
    }
    if (start(executable, err, sizeof err) != 0) {
        logf_(g, fmi2Error, "%s", err);
        goto done;
    }
    ok = 1;
done:
    pthread_mutex_unlock(&RUNTIME_LOCK);
    return ok;
}

/* dlopen the bridge that lies beside this library (it stays loaded for the life of the process). */
static int load_bridge(Guard *g)
{
    char folder[PATH_LEN], path[PATH_LEN + 32];
    if (!own_folder(folder, sizeof folder)) {
        logf_(g, fmi2Error, "cannot locate the FMU binary");
        return 0;
    }
    snprintf(path, sizeof path, "%safc_python.so", folder);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!lib) {
        const char *err = dlerror();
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

/* --------------------------------------------------------------- checks */
static fmi2Status refuse(Guard *g, const char *what)
{
    logf_(g, fmi2Error, "%s is not allowed in %s (FMI 2.0 state machine)", what, STATE_NAMES[g->state]);
    return fmi2Error;
}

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
        if (r >= g->n_vars || g->type[r] == T_NONE) {
            logf_(g, fmi2Error, "unknown value reference %u", r);
            return fmi2Error;
        }
        if (g->type[r] != type) {
            logf_(g, fmi2Error, "variable %s (value reference %u) is %s, not %s", g->names[r], r,
                  TYPE_NAMES[g->type[r]], TYPE_NAMES[type]);
            return fmi2Error;
        }
        if (any_output && g->kind[r] == K_OUTPUT) *any_output = 1;
    }
    return fmi2OK;
}

static fmi2Status check_set(Guard *g, const fmi2ValueReference vr[], size_t nvr, const fmi2Real *values,
                            int type)
{
    if (check_refs(g, vr, nvr, type, NULL) != fmi2OK) return fmi2Error;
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

/* In Initialization Mode, an output read after values were set is computed from them first. */
static fmi2Status before_get(Guard *g, int any_output)
{
    if (g->state != S_INIT || !g->stale || !any_output) return fmi2OK;
    fmi2Status s = (fmi2Status)g->py->initial_outputs(g->slave);
    if (s <= fmi2Warning) g->stale = 0;
    return s;
}

static void after_set(Guard *g)
{
    if (g->state == S_INSTANTIATED || g->state == S_INIT) g->stale = 1;
}

/* --------------------------------------------------------------- states */
static long find_state(Guard *g, const void *st)
{
    for (size_t i = 0; i < g->n_states; ++i)
        if (g->states[i] == st) return (long)i;
    return -1;
}

static State *new_state(Guard *g)
{
    if (g->n_states == g->cap_states) {
        size_t cap = g->cap_states ? 2 * g->cap_states : 8;
        State **grown = realloc(g->states, cap * sizeof *grown);
        if (!grown) return NULL;
        g->states = grown;
        g->cap_states = cap;
    }
    State *h = calloc(1, sizeof *h);
    if (h) g->states[g->n_states++] = h;
    return h;
}

static void drop_state(Guard *g, long i)
{
    State *h = g->states[i];
    if (h->py) g->py->free_state(h->py);
    free(h);
    g->states[i] = g->states[--g->n_states];
}

/* The registered handle a host passed, or NULL with a logged reason. */
static State *known_state(Guard *g, const char *call, fmi2FMUstate st)
{
    long i = st ? find_state(g, st) : -1;
    if (i < 0) {
        logf_(g, fmi2Error, "%s: %s", call, st ? "not an FMU state of this instance (freed, or another "
              "instance's)" : "no FMU state given");
        return NULL;
    }
    return g->states[i];
}

static void free_guard(Guard *g)
{
    while (g->n_states) drop_state(g, (long)g->n_states - 1);
    if (g->slave) g->py->free_slave(g->slave);
    free(g->states);
    free(g->kind);
    free(g->type);
    free(g->names);
    free(g);
}

/* ------------------------------------------------------------------ API */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

static AfcSlave *make_slave(Guard *g)
{
    return g->py->instantiate(g->resources, g->module, g->package, g->cls, g->name, g->guid, g->visible,
                              g->n_vars, &g->real, bridge_log, g);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)loggingOn;  /* the model logs only warnings and errors: they are always passed on */
    if (!functions) return NULL;  /* nowhere to say why */
    Guard *g = calloc(1, sizeof(Guard));
    if (!g) return NULL;
    g->cb = *functions;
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
    if (!fmuResourceLocation || !uri_to_path(fmuResourceLocation, g->resources, sizeof g->resources)) {
        logf_(g, fmi2Error, "fmi2Instantiate: no resource location given");
        goto fail;
    }
    if (!load_table(g) || !read_slave_name(g)) goto fail;
    if (!fmuGUID || strcmp(fmuGUID, g->guid) != 0) {
        logf_(g, fmi2Error, "fmi2Instantiate: the GUID given (%s) is not this FMU's (%s)",
              fmuGUID ? fmuGUID : "NULL", g->guid);
        goto fail;
    }
    if (!ensure_python(g) || !load_bridge(g)) goto fail;
    g->visible = visible;
    g->slave = make_slave(g);
    if (!g->slave) {
        logf_(g, fmi2Error, "the Python model failed to instantiate (see the messages above)");
        goto fail;
    }
    g->state = S_INSTANTIATED;
    g->stale = 1;
    if (!live_add(g)) {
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
    live_remove(g);
    free_guard(g);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    INSTANCE(c);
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
    INSTANCE(c);
    if (g->state != S_INSTANTIATED) return refuse(g, "fmi2SetupExperiment");
    if (!isfinite(start) || (stopDef && !(stop >= start && isfinite(stop))) || (tolDef && !(tol > 0))) {
        logf_(g, fmi2Error, "setup experiment: start %g, stop %g (defined %d), tolerance %g (defined %d) "
              "must be finite with stop >= start and tolerance > 0", start, stop, stopDef, tol, tolDef);
        return fmi2Error;
    }
    return (fmi2Status)g->py->setup_experiment(g->slave, tolDef, tol, start, stopDef, stop);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    INSTANCE(c);
    if (g->state != S_INSTANTIATED) return refuse(g, "fmi2EnterInitializationMode");
    fmi2Status s = (fmi2Status)g->py->enter_initialization(g->slave);
    if (s <= fmi2Warning) {
        g->state = S_INIT;
        g->stale = 1;
    }
    return s;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    INSTANCE(c);
    if (g->state != S_INIT) return refuse(g, "fmi2ExitInitializationMode");
    fmi2Status s = before_get(g, 1);
    if (s > fmi2Warning) return s;
    s = (fmi2Status)g->py->exit_initialization(g->slave);
    if (s <= fmi2Warning) g->state = S_STEP;
    return s;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    INSTANCE(c);
    if (g->state != S_STEP && g->state != S_INIT) return refuse(g, "fmi2Terminate");
    fmi2Status s = (fmi2Status)g->py->terminate(g->slave);
    g->state = S_TERMINATED;
    return s;
}

/* Back to the state after fmi2Instantiate: a fresh Python slave (start values, no model). */
fmi2Status fmi2Reset(fmi2Component c)
{
    INSTANCE(c);
    double *old_real = g->real;
    AfcSlave *fresh = make_slave(g);
    if (!fresh) {
        g->real = old_real;
        logf_(g, fmi2Error, "fmi2Reset: the Python model failed to instantiate again");
        g->state = S_FAILED;
        return fmi2Error;
    }
    g->py->free_slave(g->slave);
    g->slave = fresh;
    g->state = S_INSTANTIATED;
    g->stale = 1;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    INSTANCE(c);
    if (g->state == S_FAILED) return refuse(g, "fmi2GetReal");
    int outputs = 0;
    if (null_args(g, "fmi2GetReal", nvr, vr, value) || check_refs(g, vr, nvr, T_REAL, &outputs)) return fmi2Error;
    fmi2Status s = before_get(g, outputs);
    if (s > fmi2Warning) return s;
    for (size_t i = 0; i < nvr; ++i) value[i] = g->real[vr[i]];
    return s;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    INSTANCE(c);
    if (g->state == S_TERMINATED || g->state == S_FAILED) return refuse(g, "fmi2SetReal");
    if (null_args(g, "fmi2SetReal", nvr, vr, value) || check_set(g, vr, nvr, value, T_REAL)) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) g->real[vr[i]] = value[i];
    after_set(g);
    return fmi2OK;
}

#define GETTER(T, Name, TYPE, fn) \
fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, T value[]) \
{ \
    INSTANCE(c); \
    if (g->state == S_FAILED) return refuse(g, "fmi2Get" #Name); \
    int outputs = 0; \
    if (null_args(g, "fmi2Get" #Name, nvr, vr, value) || check_refs(g, vr, nvr, TYPE, &outputs)) \
        return fmi2Error; \
    fmi2Status s = before_get(g, outputs); \
    if (s > fmi2Warning) return s; \
    return nvr ? (fmi2Status)g->py->fn(g->slave, vr, nvr, value) : fmi2OK; \
}
GETTER(fmi2Integer, Integer, T_INTEGER, get_ints)
GETTER(fmi2Boolean, Boolean, T_BOOLEAN, get_bools)
GETTER(fmi2String, String, T_STRING, get_strings)

#define SETTER(T, Name, TYPE, fn, CHECK) \
fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const T value[]) \
{ \
    INSTANCE(c); \
    if (g->state == S_TERMINATED || g->state == S_FAILED) return refuse(g, "fmi2Set" #Name); \
    if (null_args(g, "fmi2Set" #Name, nvr, vr, value) || check_set(g, vr, nvr, NULL, TYPE)) return fmi2Error; \
    CHECK \
    if (!nvr) return fmi2OK; \
    fmi2Status s = (fmi2Status)g->py->fn(g->slave, vr, nvr, value); \
    after_set(g); \
    return s; \
}
SETTER(fmi2Integer, Integer, T_INTEGER, set_ints, )
SETTER(fmi2Boolean, Boolean, T_BOOLEAN, set_bools, )
SETTER(fmi2String, String, T_STRING, set_strings,
       for (size_t i = 0; i < nvr; ++i) if (!value[i]) {
           logf_(g, fmi2Error, "fmi2SetString: the value of %s is NULL", g->names[vr[i]]);
           return fmi2Error;
       })

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{
    INSTANCE(c);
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
    INSTANCE(c);
    logf_(g, fmi2Error, "fmi2CancelStep is not supported (steps are synchronous)");
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    INSTANCE(c);
    if (g->state == S_FAILED) return refuse(g, "fmi2GetFMUstate");
    if (!state) { logf_(g, fmi2Error, "fmi2GetFMUstate: no state pointer given"); return fmi2Error; }
    State *h = NULL;
    if (*state) {  /* FMI: copy into the state given */
        if (!(h = known_state(g, "fmi2GetFMUstate", *state))) return fmi2Error;
        return (fmi2Status)g->py->get_state(g->slave, &h->py);
    }
    if (!(h = new_state(g))) { logf_(g, fmi2Error, "fmi2GetFMUstate: out of memory"); return fmi2Error; }
    fmi2Status s = (fmi2Status)g->py->get_state(g->slave, &h->py);
    if (s > fmi2Warning) {
        drop_state(g, find_state(g, h));
        return s;
    }
    *state = h;
    return s;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    INSTANCE(c);
    if (g->state == S_FAILED || g->state == S_TERMINATED) return refuse(g, "fmi2SetFMUstate");
    State *h = known_state(g, "fmi2SetFMUstate", state);
    if (!h) return fmi2Error;
    return (fmi2Status)g->py->set_state(g->slave, h->py);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    INSTANCE(c);
    if (!state || !*state) return fmi2OK;  /* nothing to free */
    long i = find_state(g, *state);
    if (i < 0) {
        known_state(g, "fmi2FreeFMUstate", *state);  /* logs why */
        return fmi2Error;
    }
    drop_state(g, i);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    INSTANCE(c);
    if (!size) { logf_(g, fmi2Error, "fmi2SerializedFMUstateSize: no size pointer given"); return fmi2Error; }
    State *h = known_state(g, "fmi2SerializedFMUstateSize", state);
    if (!h) return fmi2Error;
    return (fmi2Status)g->py->serialized_size(g->slave, h->py, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    INSTANCE(c);
    if (!bytes && size > 0) { logf_(g, fmi2Error, "fmi2SerializeFMUstate: bytes is NULL"); return fmi2Error; }
    State *h = known_state(g, "fmi2SerializeFMUstate", state);
    if (!h) return fmi2Error;
    return (fmi2Status)g->py->serialize(g->slave, h->py, bytes, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    INSTANCE(c);
    if (!state) { logf_(g, fmi2Error, "fmi2DeSerializeFMUstate: no state pointer given"); return fmi2Error; }
    if (!bytes && size > 0) { logf_(g, fmi2Error, "fmi2DeSerializeFMUstate: bytes is NULL"); return fmi2Error; }
    State *h = NULL;
    if (*state) {
        if (!(h = known_state(g, "fmi2DeSerializeFMUstate", *state))) return fmi2Error;
        return (fmi2Status)g->py->deserialize(g->slave, bytes, size, &h->py);
    }
    if (!(h = new_state(g))) { logf_(g, fmi2Error, "fmi2DeSerializeFMUstate: out of memory"); return fmi2Error; }
    fmi2Status s = (fmi2Status)g->py->deserialize(g->slave, bytes, size, &h->py);
    if (s > fmi2Warning) {
        drop_state(g, find_state(g, h));
        return s;
    }
    *state = h;
    return s;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                        fmi2Real dz[])
{
    INSTANCE(c);
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    logf_(g, fmi2Error, "fmi2GetDirectionalDerivative is not supported");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    INSTANCE(c);
    (void)vr; (void)nvr; (void)order; (void)value;
    logf_(g, fmi2Error, "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs is false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    INSTANCE(c);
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
    INSTANCE(c);
    (void)s;
    STATUS_VALUE("fmi2GetStatus")
    return fmi2Discard;  /* fmi2DoStepStatus: only defined after fmi2Pending */
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    INSTANCE(c);
    STATUS_VALUE("fmi2GetRealStatus")
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    if (g->state != S_STEP && g->state != S_TERMINATED) return refuse(g, "fmi2GetRealStatus");
    return (fmi2Status)g->py->time(g->slave, value);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    INSTANCE(c);
    (void)s;
    STATUS_VALUE("fmi2GetIntegerStatus")
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    INSTANCE(c);
    STATUS_VALUE("fmi2GetBooleanStatus")
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;  /* the models never ask to end the simulation */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    INSTANCE(c);
    (void)s;
    STATUS_VALUE("fmi2GetStringStatus")
    return fmi2Discard;
}
