/*
 * What the FMI 2.0 front end (fmi2_front.c) and the FMI 3.0 one (fmi3_front.c) share: an
 * instance's guard (its state in the FMI state machine, its variable table, its backend and its
 * FMU-state handles), the registry of live instances, and the checks that do not depend on the
 * FMI version. Status values are the FMI ones (OK 0, Warning 1, Discard 2, Error 3: the same in
 * both versions).
 */
#ifndef AFC_FRONT_H
#define AFC_FRONT_H

#include <stddef.h>

#include "backend.h"

#define AFC_PATH_LEN 4096
#define AFC_MAX_VARS 100000u

typedef struct { void *model; } afc_state_handle;  /* an FMU state: the backend's state object */

typedef struct afc_guard afc_guard;
/* The host's logger (the version's callback). */
typedef void (*afc_emit_fn)(afc_guard *g, int status, const char *category, const char *text);

struct afc_guard {
    afc_emit_fn emit;
    void *host;            /* the version's callbacks (owned) */
    char name[256];
    int state;             /* the front end's own state bits */
    int stale;             /* values set since the outputs were last computed in Initialization Mode */
    double time;           /* the end of the last successful step (or the start): where a step goes on */
    unsigned n_vars;       /* the value arrays' length */
    unsigned char *kind, *type, *structural;
    unsigned *dim;         /* by value reference: an array's size parameter, 0 for a scalar */
    const char **names;
    double *real;          /* Real values by value reference: the backend's memory */
    const afc_backend *be;
    afc_instance *model;
    afc_state_handle **states;
    size_t n_states, cap_states;
    char resources[AFC_PATH_LEN];
    int visible;
};

/* Log through the host's logger; the category follows the status. */
void afc_guard_log(afc_guard *g, int status, const char *fmt, ...)
#if defined(__MINGW32__)
    __attribute__((format(gnu_printf, 3, 4)))  /* mingw-w64's C99 printf (__USE_MINGW_ANSI_STDIO) */
#elif defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* The backend's messages (its log callback; ctx is the guard). */
void afc_guard_backend_log(void *ctx, int status, const char *category, const char *message);

/* The registry of live instances: a pointer a host passes is read only if it is in it. */
int afc_live_add(afc_guard *g);
void afc_live_remove(afc_guard *g);
afc_guard *afc_live(const void *c);

/* The lookup arrays by value reference, from the generated table; 0 if out of memory. */
int afc_load_table(afc_guard *g);
/* A file: URI (or a path) as a path without trailing separators; 0 if empty. */
int afc_uri_to_path(const char *uri, char *out, size_t n);

/* FMU-state handles: registered per instance, so a foreign or freed one is refused. */
long afc_find_state(const afc_guard *g, const void *st);
afc_state_handle *afc_new_state(afc_guard *g);
void afc_drop_state(afc_guard *g, long i);
/* The handle a host passed, or NULL with a logged reason. */
afc_state_handle *afc_known_state(afc_guard *g, const char *call, const void *st);

/* The FMU-state calls of both versions (``call`` names the entry point in messages); statuses
   as FMI's. afc_set_fmu_state takes the state's time; the caller updates its own state bits. */
int afc_get_fmu_state(afc_guard *g, const char *call, void **state);
int afc_set_fmu_state(afc_guard *g, const char *call, void *state);
int afc_free_fmu_state(afc_guard *g, const char *call, void **state);
int afc_serialized_size(afc_guard *g, const char *call, void *state, size_t *size);
int afc_serialize(afc_guard *g, const char *call, void *state, char *bytes, size_t size);
int afc_deserialize(afc_guard *g, const char *call, const char *bytes, size_t size, void **state);

/* The first Real scalar output that is not finite, or 0 (value reference 0 is fmu_status). */
unsigned afc_non_finite_output(const afc_guard *g);
/* The model instance of the guard's backend (a new one for instantiate and reset). */
afc_instance *afc_make_model(afc_guard *g);
/* Everything the guard holds, and the guard. */
void afc_free_guard(afc_guard *g);

#endif
