/*
 * Starting a Python interpreter inside a host that has none running (a plain
 * C/C++ FMI host: the FMU Compliance Checker, libcosim's command line, ...).
 *
 * The FMU binary (fmi2_front.c) has already made libpython's symbols global
 * (dlopen RTLD_GLOBAL of the recorded or given library) before it loads this
 * library. Here, compiled against the full C API of the interpreter that
 * built the FMU, we check that the loaded runtime is that minor version
 * (PyConfig's layout depends on it), start an isolated interpreter whose
 * program name is the recorded environment's python (so a virtual
 * environment's site-packages are found, and nothing from the host's
 * environment variables or PATH is used), check that numpy and scipy import,
 * and release the GIL. The interpreter is never finalized: numpy cannot be
 * imported twice into one process.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdio.h>
#include <string.h>

#include "afc_bridge.h"

#define STR_(x) #x
#define STR(x) STR_(x)
#define BUILT_FOR STR(PY_MAJOR_VERSION) "." STR(PY_MINOR_VERSION)

/* The pending exception as text (one line), cleared. */
static void exception_text(char *out, size_t n)
{
    PyObject *type, *value, *tb;
    PyErr_Fetch(&type, &value, &tb);
    PyObject *s = value ? PyObject_Str(value) : NULL;
    const char *m = s ? PyUnicode_AsUTF8(s) : NULL;
    snprintf(out, n, "%s", m ? m : "unknown error");
    PyErr_Clear();
    Py_XDECREF(s); Py_XDECREF(type); Py_XDECREF(value); Py_XDECREF(tb);
}

int afc_embed_start(const char *executable, char *err, size_t n)
{
    if (Py_IsInitialized()) return 0;
    const char *version = Py_GetVersion();
    size_t k = strlen(BUILT_FOR);
    if (strncmp(version, BUILT_FOR, k) != 0 || (version[k] != '.' && version[k] != ' ' && version[k] != '+')) {
        snprintf(err, n, "the Python runtime loaded is version %.20s, but this FMU was built for Python %s: "
                 "set AFC_PYTHON_LIBRARY to the libpython of a CPython %s", version, BUILT_FOR, BUILT_FOR);
        return -1;
    }
    PyConfig config;
    PyConfig_InitIsolatedConfig(&config);  /* no environment variables, no signal handlers */
    PyStatus status = PyConfig_SetBytesString(&config, &config.program_name, executable);
    if (!PyStatus_Exception(status)) status = Py_InitializeFromConfig(&config);
    PyConfig_Clear(&config);
    if (PyStatus_Exception(status)) {
        snprintf(err, n, "Python %s could not start with the environment of %s: %s; set "
                 "AFC_PYTHON_EXECUTABLE to the python of an environment with numpy and scipy", BUILT_FOR,
                 executable, status.err_msg ? status.err_msg : "unknown error");
        return -1;
    }
    static const char *const NEEDED[] = {"numpy", "scipy"};
    for (size_t i = 0; i < sizeof NEEDED / sizeof *NEEDED; ++i) {
        PyObject *mod = PyImport_ImportModule(NEEDED[i]);
        if (!mod) {
            char why[512];
            exception_text(why, sizeof why);
            snprintf(err, n, "the Python environment of %s cannot import %s (%s): install it there "
                     "(%s -m pip install %s) or set AFC_PYTHON_EXECUTABLE to the python of an environment "
                     "that has it", executable, NEEDED[i], why, executable, NEEDED[i]);
            PyEval_SaveThread();  /* the interpreter stays, idle, for a later attempt */
            return -1;
        }
        Py_DECREF(mod);
    }
    PyEval_SaveThread();
    return 0;
}
