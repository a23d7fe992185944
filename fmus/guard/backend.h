/*
 * The interface between the FMI front end (fmi2_front.c: entry points, argument checks, the
 * state machine, the Real values) and the backend that runs the model: the Python bridge
 * (python_backend.c loading python_bridge.c) or the native model (fmus/native/native_backend.c
 * over the model core). One front end, two backends, as Reference-FMUs keep fmi2Functions.c
 * apart from each model.c.
 *
 * The variable table is generated from the Var declarations (fmus.build writes variables.c for
 * each model): value reference, kind, type, name, start, declared range.
 *
 * Status values are fmi2Status codes. A backend call that fails logs its reason through the log
 * callback before it returns.
 */
#ifndef AFC_BACKEND_H
#define AFC_BACKEND_H

#include <stddef.h>

enum { AFC_K_FIXED, AFC_K_INPUT, AFC_K_OUTPUT, AFC_K_LOCAL, AFC_K_INDEPENDENT, AFC_K_NONE };  /* INDEPENDENT: FMI 3.0's time */
enum { AFC_T_REAL, AFC_T_INTEGER, AFC_T_BOOLEAN, AFC_T_STRING, AFC_T_NONE };

typedef struct {
    unsigned vr;
    unsigned char kind, type;
    const char *name;
    double start;              /* Real, Integer, Boolean start (0/1) */
    const char *start_string;  /* String start */
    int has_min, has_max;      /* the declared range (an Integer's is enforced when set) */
    double min, max;
    unsigned char structural;  /* FMI 3.0: a structural parameter (UInt64, set in Configuration Mode) */
    unsigned dim_vr;           /* FMI 3.0: an array, its length the value of this structural parameter; 0: a scalar */
} afc_variable;

typedef struct {
    const char *model;        /* model name = model identifier */
    const char *guid;
    unsigned n_vars;          /* entries of vars: fmu_status (value reference 0) first */
    const afc_variable *vars;
    unsigned n_values;        /* largest value reference + 1: the length of the value arrays */
} afc_model_info;

/* The model's table (variables.c). */
extern const afc_model_info AFC_MODEL_INFO;

typedef void (*afc_log_fn)(void *ctx, int status, const char *category, const char *message);

typedef struct afc_instance afc_instance;

typedef struct {
    /* A model instance. *real receives the Real values indexed by value reference (n_values of
       them), valid until free_instance. */
    afc_instance *(*instantiate)(const afc_model_info *info, const char *resources, const char *instance, int visible,
                                 double **real, afc_log_fn log, void *log_ctx);
    void (*free_instance)(afc_instance *m);
    int (*setup_experiment)(afc_instance *m, int tol_defined, double tol, double start, int stop_defined,
                            double stop);
    int (*enter_initialization)(afc_instance *m);
    int (*exit_initialization)(afc_instance *m);
    int (*terminate)(afc_instance *m);
    int (*initial_outputs)(afc_instance *m);  /* Initialization Mode: outputs from the values set so far */
    int (*do_step)(afc_instance *m, double t, double h);
    int (*get_ints)(afc_instance *m, const unsigned int *vr, size_t n, int *value);
    int (*set_ints)(afc_instance *m, const unsigned int *vr, size_t n, const int *value);
    int (*get_bools)(afc_instance *m, const unsigned int *vr, size_t n, int *value);
    int (*set_bools)(afc_instance *m, const unsigned int *vr, size_t n, const int *value);
    int (*get_strings)(afc_instance *m, const unsigned int *vr, size_t n, const char **value);
    int (*set_strings)(afc_instance *m, const unsigned int *vr, size_t n, const char *const *value);
    int (*get_state)(afc_instance *m, void **state);  /* *state: NULL for a new one, else overwritten */
    int (*set_state)(afc_instance *m, void *state);
    void (*free_state)(void *state);
    int (*serialized_size)(afc_instance *m, void *state, size_t *size);
    int (*serialize)(afc_instance *m, void *state, char *bytes, size_t size);
    int (*deserialize)(afc_instance *m, const char *bytes, size_t size, void **state);
    int (*time)(afc_instance *m, double *t);  /* the model's time: the end of its last successful step [s] */
    /* An array output's values (FMI 3.0): *values (valid until the next call on m) and their
       count, computed from the model as it is now; NULL for a backend without arrays. */
    int (*get_array)(afc_instance *m, unsigned vr, const double **values, size_t *n);
} afc_backend;

/* This binary's backend, ready to instantiate (the Python one starts or finds an interpreter
   first), or NULL with the reason logged. */
const afc_backend *afc_open_backend(const afc_model_info *info, const char *resources, afc_log_fn log, void *log_ctx);

#endif
