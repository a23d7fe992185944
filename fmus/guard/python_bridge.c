/*
 * The Python side of an airfoil-cosim FMU: runs the slave object (a
 * fmus.glue.ModelSlave) inside the host process's own Python interpreter.
 *
 * It replaces pythonfmu's export library, which turns every Python exception
 * into fmi2Fatal, releases a borrowed reference at each instantiation, frees
 * its static state twice when unloaded, and enters Python for every get and
 * set. Here:
 * - the FMU's Real values live in C memory owned by the FMU binary and
 *   shared with the slave as a memoryview, so fmi2GetReal/fmi2SetReal never
 *   enter Python; fmi2DoStep is one Python call;
 * - an uncaught Python exception becomes fmi2Error with its traceback logged;
 * - the slave's status flag (attribute fmu_status: 0 ok, 1 discard, 2 error)
 *   and its queued log messages are read after every call;
 * - every object is held by a strong reference, nothing static is freed;
 * - the Real values are a bytearray that Python owns: a view the slave keeps
 *   can never outlive the memory it reads;
 * - the slave is imported by a small loader that keeps an FMU's vendored
 *   package importable while any extraction of it exists (hosts extract each
 *   FMU into a temporary folder and may delete it while its modules stay in
 *   sys.modules);
 * - queries (getters, FMU state copies) report their own status only.
 *
 * Built against the limited C API (Python >= 3.10) and not linked with
 * libpython: the symbols come from the interpreter of the host process.
 */
#define Py_LIMITED_API 0x030A0000
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdlib.h>
#include <string.h>

#include "afc_bridge.h"

enum { OK = 0, WARNING = 1, DISCARD = 2, ERROR = 3 };

struct AfcSlave {
    PyObject *obj;      /* the slave instance */
    PyObject *buffer;   /* bytearray: the Real values (the binary reads and writes it in place) */
    PyObject *do_step;  /* its bound do_step */
    PyObject *strings;  /* the last get_string result: keeps the returned char* alive */
    PyObject *queue;    /* its log_queue list (pythonfmu's Fmi2Slave keeps the same list) */
    afc_log_fn log;
    void *log_ctx;
};

static void say(AfcSlave *s, int status, const char *message)
{
    if (s->log)
        s->log(s->log_ctx, status, status >= ERROR ? "logStatusError"
                                   : status == DISCARD ? "logStatusDiscard" : "logAll", message);
}

/* Forward the slave's queued log messages (pythonfmu's Fmi2Slave.log_queue). */
static void drain(AfcSlave *s)
{
    PyObject *q = s->queue;
    Py_ssize_t n = q ? PyList_Size(q) : 0;
    if (n <= 0) return;
    for (Py_ssize_t i = 0; i < n; ++i) {
        PyObject *item = PyList_GetItem(q, i);  /* borrowed */
        PyObject *st = PyObject_GetAttrString(item, "status");
        PyObject *cat = PyObject_GetAttrString(item, "category");
        PyObject *msg = PyObject_GetAttrString(item, "msg");
        long status = st ? PyLong_AsLong(st) : 0;
        const char *c = cat ? PyUnicode_AsUTF8AndSize(cat, NULL) : NULL;
        PyObject *text = msg ? PyObject_Str(msg) : NULL;
        const char *m = text ? PyUnicode_AsUTF8AndSize(text, NULL) : NULL;
        if (PyErr_Occurred()) PyErr_Clear();
        if (s->log) s->log(s->log_ctx, (int)(status < 0 ? 0 : status), c ? c : "logAll", m ? m : "?");
        Py_XDECREF(st); Py_XDECREF(cat); Py_XDECREF(msg); Py_XDECREF(text);
    }
    PySequence_DelSlice(q, 0, n);
    if (PyErr_Occurred()) PyErr_Clear();
}

/* Log the pending Python exception with its traceback, and clear it. */
static void report_exception(AfcSlave *s, const char *what)
{
    PyObject *type, *value, *tb;
    PyErr_Fetch(&type, &value, &tb);
    PyErr_NormalizeException(&type, &value, &tb);
    PyObject *text = NULL;
    PyObject *mod = PyImport_ImportModule("traceback");
    if (mod) {
        PyObject *lines = PyObject_CallMethod(mod, "format_exception", "OOO", type ? type : Py_None,
                                              value ? value : Py_None, tb ? tb : Py_None);
        if (lines) {
            PyObject *empty = PyUnicode_FromString("");
            text = PyUnicode_Join(empty, lines);
            Py_DECREF(empty);
            Py_DECREF(lines);
        }
        Py_DECREF(mod);
    }
    if (!text && value) text = PyObject_Str(value);
    if (PyErr_Occurred()) PyErr_Clear();
    const char *m = text ? PyUnicode_AsUTF8AndSize(text, NULL) : NULL;
    if (PyErr_Occurred()) PyErr_Clear();
    char buf[8192];
    snprintf(buf, sizeof buf, "%s: Python exception\n%s", what, m ? m : "(no description)");
    say(s, ERROR, buf);
    Py_XDECREF(text); Py_XDECREF(type); Py_XDECREF(value); Py_XDECREF(tb);
}

/* How a call's status is made: a query reports only its own failure (an exception); a call
   also reads the slave's status flag; a step also takes False for a discard. */
enum { QUERY, CALL_, STEP };

/* The status of a call that returned res (a new reference, or NULL on an exception). */
static int finish(AfcSlave *s, PyObject *res, const char *what, int mode)
{
    drain(s);
    if (!res) {
        report_exception(s, what);
        return ERROR;
    }
    if (mode == QUERY || (mode == STEP && res == Py_True)) {  /* do_step: True only when fmu_status is 0 */
        Py_DECREF(res);
        return OK;
    }
    int status = OK;
    PyObject *flag = PyObject_GetAttrString(s->obj, "fmu_status");
    long f = flag ? PyLong_AsLong(flag) : 0;
    if (PyErr_Occurred()) { PyErr_Clear(); f = 0; }
    Py_XDECREF(flag);
    if (f >= 2) status = ERROR;
    else if (f == 1) status = DISCARD;
    else if (mode == STEP && res == Py_False) status = DISCARD;
    Py_DECREF(res);
    return status;
}

static PyObject *vr_list(const unsigned int *vr, size_t n)
{
    PyObject *list = PyList_New((Py_ssize_t)n);
    if (!list) return NULL;
    for (size_t i = 0; i < n; ++i) {
        PyObject *item = PyLong_FromUnsignedLong(vr[i]);
        if (!item) { Py_DECREF(list); return NULL; }
        PyList_SetItem(list, (Py_ssize_t)i, item);  /* steals item */
    }
    return list;
}

/* The loader: imports the slave class of an FMU extracted at `resources`. */
static const char LOADER[] =
    "import importlib, os, sys\n"
    "def load(resources, module, package, cls):\n"
    "    # Extractions deleted by their host: their folders leave sys.path.\n"
    "    sys.path[:] = [p for p in sys.path\n"
    "                   if not (p.endswith('resources') and p != resources and not os.path.isdir(p))]\n"
    "    if resources not in sys.path:\n"
    "        sys.path.insert(0, resources)\n"
    "    # A package of the same build already imported (maybe from a deleted folder): its\n"
    "    # (sub)packages also search this extraction, so modules not yet imported are found.\n"
    "    for name, mod in list(sys.modules.items()):\n"
    "        if name != package and not name.startswith(package + '.'):\n"
    "            continue\n"
    "        paths = getattr(mod, '__path__', None)\n"
    "        if not isinstance(paths, list):\n"
    "            continue\n"
    "        here = os.path.join(resources, *name.split('.'))\n"
    "        live = [p for p in paths if os.path.isdir(p) and p != here]\n"
    "        paths[:] = ([here] if os.path.isdir(here) else []) + live\n"
    "    importlib.invalidate_caches()\n"
    "    return getattr(importlib.import_module(module), cls)\n";

static PyObject *loader(void)
{
    static PyObject *load;  /* made once, held for the life of the process */
    if (load) return load;
    PyObject *code = Py_CompileString(LOADER, "<airfoil-cosim loader>", Py_file_input);
    PyObject *globals = code ? PyDict_New() : NULL;
    if (globals && PyDict_SetItemString(globals, "__builtins__", PyEval_GetBuiltins()) == 0) {
        PyObject *res = PyEval_EvalCode(code, globals, globals);
        Py_XDECREF(res);
        if (res) {
            load = PyDict_GetItemString(globals, "load");  /* borrowed */
            Py_XINCREF(load);
        }
    }
    Py_XDECREF(code);
    Py_XDECREF(globals);
    return load;
}

/* ------------------------------------------------------------------ API */
static void free_slave(AfcSlave *s);

static AfcSlave *instantiate(const char *resources, const char *module, const char *package,
                             const char *cls, const char *instance, const char *guid, int visible,
                             size_t n_real, double **real, afc_log_fn log, void *log_ctx)
{
    AfcSlave *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->log = log;
    s->log_ctx = log_ctx;
    if (!Py_IsInitialized()) {  /* the FMU binary starts one first (python_embed.c) */
        say(s, ERROR, "no Python interpreter is running in this process");
        free(s);
        return NULL;
    }
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *load = loader(), *klass = NULL, *kwargs = NULL, *args = NULL, *mv = NULL, *view = NULL;
    if (!load) goto fail;
    if (!(klass = PyObject_CallFunction(load, "ssss", resources, module, package, cls))) goto fail;
    if (!(s->buffer = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(n_real * sizeof(double)))))
        goto fail;
    memset(PyByteArray_AsString(s->buffer), 0, n_real * sizeof(double));
    if (!(mv = PyMemoryView_FromObject(s->buffer))) goto fail;
    if (!(view = PyObject_CallMethod(mv, "cast", "s", "d"))) goto fail;
    kwargs = Py_BuildValue("{s:s,s:s,s:O,s:O,s:s}", "instance_name", instance, "resources", resources,
                           "visible", visible ? Py_True : Py_False, "real_buffer", view, "guid", guid);
    args = PyTuple_New(0);
    if (!kwargs || !args) goto fail;
    if (!(s->obj = PyObject_Call(klass, args, kwargs))) goto fail;
    if (!(s->do_step = PyObject_GetAttrString(s->obj, "do_step"))) goto fail;
    s->queue = PyObject_GetAttrString(s->obj, "log_queue");
    if (s->queue && !PyList_Check(s->queue)) Py_CLEAR(s->queue);
    if (!s->queue) PyErr_Clear();
    Py_DECREF(klass); Py_DECREF(mv); Py_DECREF(view); Py_DECREF(kwargs); Py_DECREF(args);
    Py_INCREF(Py_None);
    int status = finish(s, Py_None, "instantiation", CALL_);
    *real = (double *)PyByteArray_AsString(s->buffer);
    PyGILState_Release(gil);
    if (status >= ERROR) {
        free_slave(s);
        *real = NULL;
        return NULL;
    }
    return s;
fail:
    report_exception(s, "instantiation");
    if (s->obj) drain(s);
    Py_XDECREF(klass); Py_XDECREF(mv); Py_XDECREF(view); Py_XDECREF(kwargs);
    Py_XDECREF(args); Py_XDECREF(s->obj); Py_XDECREF(s->do_step); Py_XDECREF(s->queue);
    Py_XDECREF(s->buffer);
    PyGILState_Release(gil);
    free(s);
    return NULL;
}

static void free_slave(AfcSlave *s)
{
    if (!s) return;
    if (Py_IsInitialized()) {
        PyGILState_STATE gil = PyGILState_Ensure();
        Py_XDECREF(s->do_step);
        Py_XDECREF(s->strings);
        Py_XDECREF(s->queue);
        Py_XDECREF(s->obj);
        Py_XDECREF(s->buffer);  /* freed when the last view of it goes */
        PyGILState_Release(gil);
    }
    free(s);
}

#define CALL(what, mode, expr)                             \
    PyGILState_STATE gil = PyGILState_Ensure();            \
    int status = finish(s, (expr), what, mode);            \
    PyGILState_Release(gil);                               \
    return status;

static int setup_experiment(AfcSlave *s, int tol_defined, double tol, double start, int stop_defined,
                            double stop)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *a = PyFloat_FromDouble(start);
    PyObject *b = stop_defined ? PyFloat_FromDouble(stop) : (Py_INCREF(Py_None), Py_None);
    PyObject *c = tol_defined ? PyFloat_FromDouble(tol) : (Py_INCREF(Py_None), Py_None);
    PyObject *res = PyObject_CallMethod(s->obj, "setup_experiment", "OOO", a, b, c);
    Py_XDECREF(a); Py_XDECREF(b); Py_XDECREF(c);
    int status = finish(s, res, "setup experiment", CALL_);
    PyGILState_Release(gil);
    return status;
}

static int enter_initialization(AfcSlave *s) { CALL("enter initialization", CALL_,
    PyObject_CallMethod(s->obj, "enter_initialization_mode", NULL)) }
static int exit_initialization(AfcSlave *s) { CALL("exit initialization", CALL_,
    PyObject_CallMethod(s->obj, "exit_initialization_mode", NULL)) }
static int terminate(AfcSlave *s) { CALL("terminate", CALL_, PyObject_CallMethod(s->obj, "terminate", NULL)) }
static int initial_outputs(AfcSlave *s) { CALL("initialization", CALL_,
    PyObject_CallMethod(s->obj, "initial_outputs", NULL)) }

static int do_step(AfcSlave *s, double t, double h)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *a = PyFloat_FromDouble(t), *b = PyFloat_FromDouble(h);
    PyObject *res = (a && b) ? PyObject_CallFunctionObjArgs(s->do_step, a, b, NULL) : NULL;
    Py_XDECREF(a); Py_XDECREF(b);
    int status = finish(s, res, "doStep", STEP);
    PyGILState_Release(gil);
    return status;
}

/* get_integer / get_boolean / get_string: a list of value references in, a list out. */
static PyObject *get_list(AfcSlave *s, const char *method, const unsigned int *vr, size_t n)
{
    PyObject *vrs = vr_list(vr, n);
    if (!vrs) return NULL;
    PyObject *res = PyObject_CallMethod(s->obj, method, "O", vrs);
    Py_DECREF(vrs);
    if (res && (!PyList_Check(res) || PyList_Size(res) != (Py_ssize_t)n)) {
        Py_DECREF(res);
        PyErr_Format(PyExc_TypeError, "%s returned %zu values expected", method, n);
        return NULL;
    }
    return res;
}

static int get_ints_(AfcSlave *s, const char *method, const unsigned int *vr, size_t n, int *value,
                     int as_bool)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *res = get_list(s, method, vr, n);
    if (res) {
        for (size_t i = 0; i < n; ++i) {
            PyObject *item = PyList_GetItem(res, (Py_ssize_t)i);
            value[i] = as_bool ? PyObject_IsTrue(item) : (int)PyLong_AsLong(item);
        }
        if (PyErr_Occurred()) { Py_DECREF(res); res = NULL; }
        else { Py_DECREF(res); Py_INCREF(Py_None); res = Py_None; }
    }
    int status = finish(s, res, method, QUERY);
    PyGILState_Release(gil);
    return status;
}

static int get_ints(AfcSlave *s, const unsigned int *vr, size_t n, int *value)
{ return get_ints_(s, "get_integer", vr, n, value, 0); }
static int get_bools(AfcSlave *s, const unsigned int *vr, size_t n, int *value)
{ return get_ints_(s, "get_boolean", vr, n, value, 1); }

static int get_strings(AfcSlave *s, const unsigned int *vr, size_t n, const char **value)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *res = get_list(s, "get_string", vr, n);
    if (res) {
        for (size_t i = 0; i < n; ++i) {
            PyObject *item = PyList_GetItem(res, (Py_ssize_t)i);
            value[i] = PyUnicode_Check(item) ? PyUnicode_AsUTF8AndSize(item, NULL) : "";
        }
        Py_XDECREF(s->strings);
        s->strings = res;  /* the char* stay valid until the next call */
        res = (Py_INCREF(Py_None), Py_None);
    }
    int status = finish(s, res, "get_string", QUERY);
    PyGILState_Release(gil);
    return status;
}

static int set_list(AfcSlave *s, const char *method, const unsigned int *vr, size_t n, PyObject *values)
{
    PyObject *vrs = vr_list(vr, n);
    PyObject *res = (vrs && values) ? PyObject_CallMethod(s->obj, method, "OO", vrs, values) : NULL;
    Py_XDECREF(vrs); Py_XDECREF(values);
    return finish(s, res, method, CALL_);
}

static int set_ints_(AfcSlave *s, const char *method, const unsigned int *vr, size_t n, const int *value,
                     int as_bool)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *values = PyList_New((Py_ssize_t)n);
    for (size_t i = 0; values && i < n; ++i)
        PyList_SetItem(values, (Py_ssize_t)i, as_bool ? PyBool_FromLong(value[i] != 0) : PyLong_FromLong(value[i]));
    int status = set_list(s, method, vr, n, values);
    PyGILState_Release(gil);
    return status;
}

static int set_ints(AfcSlave *s, const unsigned int *vr, size_t n, const int *value)
{ return set_ints_(s, "set_integer", vr, n, value, 0); }
static int set_bools(AfcSlave *s, const unsigned int *vr, size_t n, const int *value)
{ return set_ints_(s, "set_boolean", vr, n, value, 1); }

static int set_strings(AfcSlave *s, const unsigned int *vr, size_t n, const char *const *value)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *values = PyList_New((Py_ssize_t)n);
    for (size_t i = 0; values && i < n; ++i) {  /* the binary refuses NULL strings */
        PyObject *text = PyUnicode_DecodeUTF8(value[i], (Py_ssize_t)strlen(value[i]), "replace");
        if (!text) { Py_CLEAR(values); break; }
        PyList_SetItem(values, (Py_ssize_t)i, text);
    }
    int status = set_list(s, "set_string", vr, n, values);
    PyGILState_Release(gil);
    return status;
}

/* An FMU state is the Python object returned by the slave's _get_fmu_state; the binary
   keeps it in a handle of its own. */
static int get_state(AfcSlave *s, void **state)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *res = PyObject_CallMethod(s->obj, "_get_fmu_state", NULL);
    if (res) {
        if (*state) Py_DECREF((PyObject *)*state);  /* FMI: overwrite a given state */
        *state = res;
        Py_INCREF(res);
    }
    int status = finish(s, res, "get FMU state", QUERY);
    PyGILState_Release(gil);
    return status;
}

static int set_state(AfcSlave *s, void *state)
{
    CALL("set FMU state", CALL_, PyObject_CallMethod(s->obj, "_set_fmu_state", "O", (PyObject *)state))
}

static void free_state(void *state)
{
    if (!state || !Py_IsInitialized()) return;
    PyGILState_STATE gil = PyGILState_Ensure();
    Py_DECREF((PyObject *)state);
    PyGILState_Release(gil);
}

static PyObject *to_bytes(AfcSlave *s, void *state)
{
    PyObject *b = PyObject_CallMethod(s->obj, "_fmu_state_to_bytes", "O", (PyObject *)state);
    if (b && !PyBytes_Check(b)) {
        Py_DECREF(b);
        PyErr_SetString(PyExc_TypeError, "_fmu_state_to_bytes did not return bytes");
        return NULL;
    }
    return b;
}

static int serialized_size(AfcSlave *s, void *state, size_t *size)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *b = to_bytes(s, state);
    if (b) { *size = (size_t)PyBytes_Size(b); Py_DECREF(b); b = (Py_INCREF(Py_None), Py_None); }
    int status = finish(s, b, "serialized FMU state size", QUERY);
    PyGILState_Release(gil);
    return status;
}

static int serialize(AfcSlave *s, void *state, char *bytes, size_t size)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *b = to_bytes(s, state);
    if (b) {
        char *data;
        Py_ssize_t n;
        PyBytes_AsStringAndSize(b, &data, &n);
        int fits = (size_t)n <= size;
        if (fits) memcpy(bytes, data, (size_t)n);  /* data lives as long as b */
        Py_DECREF(b);
        if (fits) {
            b = (Py_INCREF(Py_None), Py_None);
        } else {
            PyErr_Format(PyExc_ValueError, "the state needs %zd bytes, %zu given", n, size);
            b = NULL;
        }
    }
    int status = finish(s, b, "serialize FMU state", QUERY);
    PyGILState_Release(gil);
    return status;
}

static int deserialize(AfcSlave *s, const char *bytes, size_t size, void **state)
{
    if (size > (size_t)PY_SSIZE_T_MAX) {
        say(s, ERROR, "deserialize FMU state: the size given is larger than any state");
        return ERROR;
    }
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *b = PyBytes_FromStringAndSize(size ? bytes : "", (Py_ssize_t)size);
    PyObject *res = b ? PyObject_CallMethod(s->obj, "_fmu_state_from_bytes", "O", b) : NULL;
    Py_XDECREF(b);
    PyObject *got = res && res != Py_None ? res : NULL;  /* None: refused, the reason logged */
    Py_XINCREF(got);
    int status = finish(s, res, "deserialize FMU state", CALL_);  /* a bad state is logged and flagged */
    if (got && status <= WARNING) {  /* a refused state leaves the one given untouched */
        if (*state) Py_DECREF((PyObject *)*state);
        *state = got;
    } else {
        Py_XDECREF(got);
        if (status <= WARNING) status = ERROR;
    }
    PyGILState_Release(gil);
    return status;
}

static int slave_time(AfcSlave *s, double *t)
{
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *value = PyObject_GetAttrString(s->obj, "time");
    if (value) {
        *t = PyFloat_AsDouble(value);
        Py_DECREF(value);
    }
    /* A query: the status flag of the last call (e.g. a discarded step) does not apply. */
    int status = OK;
    if (PyErr_Occurred()) {
        report_exception(s, "last successful time");
        status = ERROR;
    }
    PyGILState_Release(gil);
    return status;
}

static const AfcBridge BRIDGE = {
    AFC_BRIDGE_VERSION, instantiate, free_slave, setup_experiment, enter_initialization,
    exit_initialization, terminate, initial_outputs, do_step, get_ints, set_ints, get_bools, set_bools,
    get_strings, set_strings, get_state, set_state, free_state, serialized_size, serialize, deserialize,
    slave_time,
};

const AfcBridge *afc_bridge(void) { return &BRIDGE; }
