/*
 * The interface between the FMU binary (fmi2_front.c: FMI 2.0 entry points,
 * state machine, Real values in C memory) and the Python bridge
 * (python_bridge.c: the slave object inside the host's interpreter).
 *
 * Status values are fmi2Status codes. A bridge call that fails logs its
 * reason through the log callback before it returns.
 */
#ifndef AFC_BRIDGE_H
#define AFC_BRIDGE_H

#include <stddef.h>

typedef void (*afc_log_fn)(void *ctx, int status, const char *category, const char *message);

typedef struct AfcSlave AfcSlave;

typedef struct {
    int version;
    /* Import the slave class `cls` of `module` (its code vendored under `package`) from the
       extraction at `resources` and make the slave. *real receives the FMU's Real values
       indexed by value reference (n_real of them): memory owned by the slave's Python
       bytearray, valid until free_slave. */
    AfcSlave *(*instantiate)(const char *resources, const char *module, const char *package,
                             const char *cls, const char *instance, const char *guid, int visible,
                             size_t n_real, double **real, afc_log_fn log, void *log_ctx);
    void (*free_slave)(AfcSlave *s);
    int (*setup_experiment)(AfcSlave *s, int tol_defined, double tol, double start, int stop_defined,
                            double stop);
    int (*enter_initialization)(AfcSlave *s);
    int (*exit_initialization)(AfcSlave *s);
    int (*terminate)(AfcSlave *s);
    int (*initial_outputs)(AfcSlave *s);  /* Initialization Mode: outputs from the values set so far */
    int (*do_step)(AfcSlave *s, double t, double h);
    int (*get_ints)(AfcSlave *s, const unsigned int *vr, size_t n, int *value);
    int (*set_ints)(AfcSlave *s, const unsigned int *vr, size_t n, const int *value);
    int (*get_bools)(AfcSlave *s, const unsigned int *vr, size_t n, int *value);
    int (*set_bools)(AfcSlave *s, const unsigned int *vr, size_t n, const int *value);
    int (*get_strings)(AfcSlave *s, const unsigned int *vr, size_t n, const char **value);
    int (*set_strings)(AfcSlave *s, const unsigned int *vr, size_t n, const char *const *value);
    int (*get_state)(AfcSlave *s, void **state);
    int (*set_state)(AfcSlave *s, void *state);
    void (*free_state)(void *state);
    int (*serialized_size)(AfcSlave *s, void *state, size_t *size);
    int (*serialize)(AfcSlave *s, void *state, char *bytes, size_t size);
    int (*deserialize)(AfcSlave *s, const char *bytes, size_t size, void **state);
    /* the slave's time: the end of its last successful step [s] */
    int (*time)(AfcSlave *s, double *t);
} AfcBridge;

#define AFC_BRIDGE_VERSION 3

/* The bridge library exports this. */
const AfcBridge *afc_bridge(void);

/* The embedding library (python_embed.c) exports this: start an interpreter in a process
   that has libpython loaded but none running; 0 on success, else -1 and a reason in err. */
int afc_embed_start(const char *executable, char *err, size_t n);

#endif
