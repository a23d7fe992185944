/*
 * The native backend of the FMI front end (native_backend.c) and the interface of its model
 * adapters (aerodynamics.c, body_dynamics.c, controller.c, typical_section.c): the C twins of
 * fmus/glue.py's ModelSlave and of the Python adapters, over the model core (airfoil_model/core).
 * No physics here.
 */
#ifndef AFC_NATIVE_H
#define AFC_NATIVE_H

#include "afc_core.h"
#include "backend.h"
#include "internal.h"

typedef struct afc_native afc_native;

/* A model adapter (ModelSlave's build / advance / save_model / restore_model). */
typedef struct {
    size_t size;  /* bytes of the adapter's data, zeroed at instantiation */
    /* Make the model from the values set so far and publish its initial outputs. */
    afc_status (*build)(afc_native *n, afc_message *msg);
    /* One communication step from t to t + h with the inputs set. */
    afc_status (*advance)(afc_native *n, double t, double h, afc_message *msg);
    /* Free what build made (data stays allocated). */
    void (*release)(afc_native *n);
    /* The model's evolving state (save) and its checked restore (nothing changed on failure). */
    void (*save)(const afc_native *n, afc_writer *w);
    afc_status (*restore)(afc_native *n, afc_reader *r, afc_message *msg);
    /* An FMI 3.0 array output's values as the model is now and their count (NULL: no arrays). */
    afc_status (*array)(afc_native *n, unsigned vr, const double **values, size_t *count, afc_message *msg);
} afc_native_model;

extern const afc_native_model AFC_NATIVE_MODEL;

struct afc_native {
    const afc_model_info *info;
    double *real;        /* Reals by value reference (the front end reads and writes them in place) */
    long long *ints;     /* Integers and Booleans by value reference */
    char **strings;      /* Strings by value reference (owned) */
    int built;           /* the model exists */
    double time;         /* the end of the last successful step [s] */
    double start;        /* the experiment's start time [s] */
    void *data;          /* the adapter's */
    afc_log_fn log;
    void *log_ctx;
};

/* Values by value reference, for the adapters (VR_* from the generated afc_vr.h). */
#define REAL(n, vr) ((n)->real[vr])
#define INT(n, vr) ((n)->ints[vr])
#define STR(n, vr) ((n)->strings[vr])

/* ModelSlave.param: a Real parameter, finite, > 0 (positive) or within [low, high] (has_range),
   else AFC_ERROR with the Python FMU's message. */
afc_status afc_param(const afc_native *n, unsigned vr, int positive, int has_range, double low, double high,
                     double *out, afc_message *msg);
/* errors.saved_numbers: a saved model state of exactly `count` finite numbers read into v, else
   AFC_ERROR naming `what` (and the first value that is not finite). */
afc_status afc_read_numbers(afc_reader *r, double *v, int count, const char *what, afc_message *msg);
/* The variable's name. */
const char *afc_var_name(const afc_native *n, unsigned vr);
/* Log a warning (the model's own). */
void afc_warn(const afc_native *n, const char *text);

#endif
