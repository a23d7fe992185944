/*
 * The Python backend of the FMI front end: the model is a Python slave (fmus.glue.ModelSlave)
 * run by the bridge (python_bridge.c, the library afc_python.so beside this binary) in the
 * process's own interpreter.
 *
 * Inside a Python host (fmpy, libcosimpy) the host's interpreter is used. In a host without one,
 * the Python runtime recorded at build time (resources/afc_runtime.txt: its libpython and its
 * environment's python), or the one named by AFC_PYTHON_LIBRARY / AFC_PYTHON_EXECUTABLE, is
 * loaded globally and an isolated interpreter is started (python_embed.c, afc_embed.so) and never
 * finalized. resources/afc_slave.txt names the slave's module, vendored package and class.
 * Linux only (the standalone FMUs are the ones for every platform).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "afc_bridge.h"
#include "backend.h"

#define PATH_LEN 4096
#define ERROR 3

/* Loaded once for the process and never unloaded (numpy cannot be imported twice). */
static pthread_mutex_t RUNTIME_LOCK = PTHREAD_MUTEX_INITIALIZER;
static const AfcBridge *BRIDGE;

static void say(afc_log_fn log, void *ctx, const char *fmt, ...)
{
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (log) log(ctx, ERROR, "logStatusError", msg);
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

/* "key=value" lines of resources/afc_runtime.txt (written by the build). */
static void runtime_record(const char *resources, const char *key, char *out, size_t n)
{
    char path[PATH_LEN + 32], line[PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/afc_runtime.txt", resources);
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

/* A running interpreter for the bridge: the host's, or one started here (under RUNTIME_LOCK). */
static int ensure_python(const char *resources, afc_log_fn log, void *ctx)
{
    int (*is_init)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_init && is_init()) return 1;  /* a Python host, or an interpreter started before */
    char library[PATH_LEN], executable[PATH_LEN], version[32], folder[PATH_LEN], path[PATH_LEN + 32];
    char err[2048] = "";
    const char *env_lib = getenv("AFC_PYTHON_LIBRARY"), *env_exe = getenv("AFC_PYTHON_EXECUTABLE");
    runtime_record(resources, "library", library, sizeof library);
    runtime_record(resources, "executable", executable, sizeof executable);
    runtime_record(resources, "version", version, sizeof version);
    if (env_lib && *env_lib) snprintf(library, sizeof library, "%s", env_lib);
    if (env_exe && *env_exe) snprintf(executable, sizeof executable, "%s", env_exe);
    if (!is_init) {
        if (!library[0]) {
            say(log, ctx, "this FMU's model is Python and no Python runtime is in this process: the "
                "Python %s that built it has no shared libpython; set AFC_PYTHON_LIBRARY to the "
                "libpython%s.so of a CPython %s with numpy and scipy (or use the standalone FMUs: airfoil-cosim "
                "build --standalone)", version, version, version);
            return 0;
        }
        /* RTLD_GLOBAL: numpy's extension modules resolve Py* symbols globally. Never unloaded. */
        if (!dlopen(library, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE)) {
            const char *why = dlerror();
            say(log, ctx, "cannot load the Python runtime %s (%s): %s; set AFC_PYTHON_LIBRARY to the "
                "libpython%s.so of a CPython %s with numpy and scipy",
                library, env_lib && *env_lib ? "from AFC_PYTHON_LIBRARY" : "recorded when the FMU was built",
                why ? why : "?", version, version);
            return 0;
        }
    }
    if (!executable[0] || access(executable, X_OK) != 0) {
        say(log, ctx, "the Python environment %s (%s) does not exist: set AFC_PYTHON_EXECUTABLE to the "
            "python of an environment (e.g. a venv's bin/python) with numpy and scipy",
            executable[0] ? executable : "(none)",
            env_exe && *env_exe ? "from AFC_PYTHON_EXECUTABLE" : "recorded when the FMU was built");
        return 0;
    }
    if (!own_folder(folder, sizeof folder)) {
        say(log, ctx, "cannot locate the FMU binary");
        return 0;
    }
    snprintf(path, sizeof path, "%safc_embed.so", folder);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    int (*start)(const char *, char *, size_t) =
        lib ? (int (*)(const char *, char *, size_t))dlsym(lib, "afc_embed_start") : NULL;
    if (!start) {
        const char *why = dlerror();
        say(log, ctx, "cannot load %s: %s (the Python runtime %s does not match the Python %s this FMU was built "
            "with?)", path, why ? why : "?", library, version);
        return 0;
    }
    if (start(executable, err, sizeof err) != 0) {
        say(log, ctx, "%s", err);
        return 0;
    }
    return 1;
}

/* dlopen the bridge that lies beside this library (it stays loaded for the life of the process). */
static const AfcBridge *load_bridge(afc_log_fn log, void *ctx)
{
    char folder[PATH_LEN], path[PATH_LEN + 32];
    if (!own_folder(folder, sizeof folder)) {
        say(log, ctx, "cannot locate the FMU binary");
        return NULL;
    }
    snprintf(path, sizeof path, "%safc_python.so", folder);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!lib) {
        const char *err = dlerror();
        say(log, ctx, "cannot load %s: %s", path, err ? err : "?");
        return NULL;
    }
    const AfcBridge *(*entry)(void) = (const AfcBridge *(*)(void))dlsym(lib, "afc_bridge");
    const AfcBridge *bridge = entry ? entry() : NULL;
    if (!bridge || bridge->version != AFC_BRIDGE_VERSION) {
        say(log, ctx, "%s is not a matching airfoil-cosim bridge", path);
        return NULL;
    }
    return bridge;
}

/* ------------------------------------------------- the backend's calls */
static afc_instance *instantiate(const afc_model_info *info, const char *resources, const char *instance,
                                 int visible, double **real, afc_log_fn log, void *ctx)
{
    char path[PATH_LEN + 32], module[256], package[256], cls[256];
    snprintf(path, sizeof path, "%s/afc_slave.txt", resources);
    FILE *f = fopen(path, "r");
    int ok = f && fscanf(f, "%255s %255s %255s", module, package, cls) == 3;
    if (f) fclose(f);
    if (!ok) {
        say(log, ctx, "cannot read the slave's module, package and class from %s", path);
        return NULL;
    }
    return (afc_instance *)BRIDGE->instantiate(resources, module, package, cls, instance, info->guid, visible,
                                               info->n_values, real, log, ctx);
}

#define S(m) ((AfcSlave *)(m))
static void free_instance(afc_instance *m) { BRIDGE->free_slave(S(m)); }
static int setup_experiment(afc_instance *m, int td, double tol, double start, int sd, double stop)
{ return BRIDGE->setup_experiment(S(m), td, tol, start, sd, stop); }
static int enter_initialization(afc_instance *m) { return BRIDGE->enter_initialization(S(m)); }
static int exit_initialization(afc_instance *m) { return BRIDGE->exit_initialization(S(m)); }
static int terminate(afc_instance *m) { return BRIDGE->terminate(S(m)); }
static int initial_outputs(afc_instance *m) { return BRIDGE->initial_outputs(S(m)); }
static int do_step(afc_instance *m, double t, double h) { return BRIDGE->do_step(S(m), t, h); }
static int get_ints(afc_instance *m, const unsigned *vr, size_t n, int *v) { return BRIDGE->get_ints(S(m), vr, n, v); }
static int set_ints(afc_instance *m, const unsigned *vr, size_t n, const int *v)
{ return BRIDGE->set_ints(S(m), vr, n, v); }
static int get_bools(afc_instance *m, const unsigned *vr, size_t n, int *v) { return BRIDGE->get_bools(S(m), vr, n, v); }
static int set_bools(afc_instance *m, const unsigned *vr, size_t n, const int *v)
{ return BRIDGE->set_bools(S(m), vr, n, v); }
static int get_strings(afc_instance *m, const unsigned *vr, size_t n, const char **v)
{ return BRIDGE->get_strings(S(m), vr, n, v); }
static int set_strings(afc_instance *m, const unsigned *vr, size_t n, const char *const *v)
{ return BRIDGE->set_strings(S(m), vr, n, v); }
static int get_state(afc_instance *m, void **st) { return BRIDGE->get_state(S(m), st); }
static int set_state(afc_instance *m, void *st) { return BRIDGE->set_state(S(m), st); }
static void free_state(void *st) { BRIDGE->free_state(st); }
static int serialized_size(afc_instance *m, void *st, size_t *size) { return BRIDGE->serialized_size(S(m), st, size); }
static int serialize(afc_instance *m, void *st, char *b, size_t size) { return BRIDGE->serialize(S(m), st, b, size); }
static int deserialize(afc_instance *m, const char *b, size_t size, void **st)
{ return BRIDGE->deserialize(S(m), b, size, st); }
static int model_time(afc_instance *m, double *t) { return BRIDGE->time(S(m), t); }

static const afc_backend PYTHON = {
    instantiate, free_instance, setup_experiment, enter_initialization, exit_initialization, terminate,
    initial_outputs, do_step, get_ints, set_ints, get_bools, set_bools, get_strings, set_strings, get_state,
    set_state, free_state, serialized_size, serialize, deserialize, model_time, NULL,
};

const afc_backend *afc_open_backend(const afc_model_info *info, const char *resources, afc_log_fn log, void *ctx)
{
    (void)info;
    pthread_mutex_lock(&RUNTIME_LOCK);
    int ok = ensure_python(resources, log, ctx);
    if (ok && !BRIDGE)
        BRIDGE = load_bridge(log, ctx);
    ok = ok && BRIDGE;
    pthread_mutex_unlock(&RUNTIME_LOCK);
    return ok ? &PYTHON : NULL;
}
