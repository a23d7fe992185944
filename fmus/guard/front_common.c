/* The parts of the FMI front ends that do not depend on the FMI version (front.h). */
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1  /* C99 printf under mingw-w64 */
#endif
#if defined(_WIN32)
#define WIN32_LEAN_AND_MEAN
#include <windows.h>
#else
#include <pthread.h>
#endif
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "front.h"

/* ------------------------------------------------------------ logging */
void afc_guard_log(afc_guard *g, int status, const char *fmt, ...)
{
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (g->emit)
        g->emit(g, status, status == 0 ? "logAll" : status == 2 ? "logStatusDiscard" : status == 1 ? "logStatusWarning"
                                                                                                : "logStatusError", msg);
}

void afc_guard_backend_log(void *ctx, int status, const char *category, const char *message)
{
    afc_guard *g = ctx;
    if (g->emit)
        g->emit(g, status, category, message);
}

/* ------------------------------------------------- the live instances */
#if defined(_WIN32)
static SRWLOCK LIVE_LOCK = SRWLOCK_INIT;
#define LOCK() AcquireSRWLockExclusive(&LIVE_LOCK)
#define UNLOCK() ReleaseSRWLockExclusive(&LIVE_LOCK)
#else
static pthread_mutex_t LIVE_LOCK = PTHREAD_MUTEX_INITIALIZER;
#define LOCK() pthread_mutex_lock(&LIVE_LOCK)
#define UNLOCK() pthread_mutex_unlock(&LIVE_LOCK)
#endif
/* The one piece of shared state: which pointers are live instances (so that a freed or foreign
   pointer is refused without being read), under a lock. */
static afc_guard **LIVE;
static size_t N_LIVE, CAP_LIVE;

int afc_live_add(afc_guard *g)
{
    int ok = 1;
    LOCK();
    if (N_LIVE == CAP_LIVE) {
        size_t cap = CAP_LIVE ? 2 * CAP_LIVE : 16;
        afc_guard **grown = realloc(LIVE, cap * sizeof *grown);
        if (grown) LIVE = grown, CAP_LIVE = cap; else ok = 0;
    }
    if (ok) LIVE[N_LIVE++] = g;
    UNLOCK();
    return ok;
}

void afc_live_remove(afc_guard *g)
{
    LOCK();
    for (size_t i = 0; i < N_LIVE; ++i)
        if (LIVE[i] == g) { LIVE[i] = LIVE[--N_LIVE]; break; }
    UNLOCK();
}

afc_guard *afc_live(const void *c)
{
    afc_guard *found = NULL;
    if (!c) return NULL;
    LOCK();
    for (size_t i = 0; i < N_LIVE; ++i)
        if ((const void *)LIVE[i] == c) { found = LIVE[i]; break; }
    UNLOCK();
    return found;
}

/* ------------------------------------------------------ the table */
int afc_load_table(afc_guard *g)
{
    const afc_model_info *info = &AFC_MODEL_INFO;
    unsigned n = info->n_values;
    if (n == 0 || n > AFC_MAX_VARS) return 0;
    g->kind = malloc(n);
    g->type = malloc(n);
    g->structural = calloc(n, 1);
    g->dim = calloc(n, sizeof *g->dim);
    g->names = calloc(n, sizeof *g->names);
    if (!g->kind || !g->type || !g->structural || !g->dim || !g->names) return 0;
    memset(g->kind, AFC_K_NONE, n);
    memset(g->type, AFC_T_NONE, n);
    for (unsigned i = 0; i < info->n_vars; i++) {
        const afc_variable *v = &info->vars[i];
        if (v->vr >= n || (v->dim_vr && v->dim_vr >= n)) continue;
        g->kind[v->vr] = v->kind;
        g->type[v->vr] = v->type;
        g->structural[v->vr] = v->structural;
        g->dim[v->vr] = v->dim_vr;
        g->names[v->vr] = v->name;
    }
    g->n_vars = n;
    return 1;
}

static int hex(int c) { return c >= '0' && c <= '9' ? c - '0' : (c | 32) >= 'a' && (c | 32) <= 'f' ? (c | 32) - 'a' + 10 : -1; }

int afc_uri_to_path(const char *uri, char *out, size_t n)
{
    const char *p = uri;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost", 9) == 0) p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
#if defined(_WIN32)
    if (p[0] == '/' && p[1] && p[2] == ':') p += 1;  /* file:///C:/dir -> C:/dir */
#endif
    size_t j = 0;
    for (; *p && j + 1 < n; ++p) {
        if (*p == '%' && hex(p[1]) >= 0 && hex(p[2]) >= 0) {
            out[j++] = (char)(hex(p[1]) * 16 + hex(p[2]));
            p += 2;
        } else {
            out[j++] = *p;
        }
    }
    out[j] = 0;
    while (j > 0 && (out[j - 1] == '/' || out[j - 1] == '\\')) out[--j] = 0;
    return j > 0;
}

/* --------------------------------------------------------------- states */
long afc_find_state(const afc_guard *g, const void *st)
{
    for (size_t i = 0; i < g->n_states; ++i)
        if ((const void *)g->states[i] == st) return (long)i;
    return -1;
}

afc_state_handle *afc_new_state(afc_guard *g)
{
    if (g->n_states == g->cap_states) {
        size_t cap = g->cap_states ? 2 * g->cap_states : 8;
        afc_state_handle **grown = realloc(g->states, cap * sizeof *grown);
        if (!grown) return NULL;
        g->states = grown;
        g->cap_states = cap;
    }
    afc_state_handle *h = calloc(1, sizeof *h);
    if (h) g->states[g->n_states++] = h;
    return h;
}

void afc_drop_state(afc_guard *g, long i)
{
    afc_state_handle *h = g->states[i];
    if (h->model) g->be->free_state(h->model);
    free(h);
    g->states[i] = g->states[--g->n_states];
}

afc_state_handle *afc_known_state(afc_guard *g, const char *call, const void *st)
{
    long i = st ? afc_find_state(g, st) : -1;
    if (i < 0) {
        afc_guard_log(g, 3, "%s: %s", call, st ? "not an FMU state of this instance (freed, or another "
                      "instance's)" : "no FMU state given");
        return NULL;
    }
    return g->states[i];
}

int afc_get_fmu_state(afc_guard *g, const char *call, void **state)
{
    if (!state) { afc_guard_log(g, 3, "%s: no state pointer given", call); return 3; }
    afc_state_handle *h = NULL;
    if (*state) {  /* FMI: copy into the state given */
        if (!(h = afc_known_state(g, call, *state))) return 3;
        return g->be->get_state(g->model, &h->model);
    }
    if (!(h = afc_new_state(g))) { afc_guard_log(g, 3, "%s: out of memory", call); return 3; }
    int s = g->be->get_state(g->model, &h->model);
    if (s > 1) {
        afc_drop_state(g, afc_find_state(g, h));
        return s;
    }
    *state = h;
    return s;
}

int afc_set_fmu_state(afc_guard *g, const char *call, void *state)
{
    afc_state_handle *h = afc_known_state(g, call, state);
    if (!h) return 3;
    int s = g->be->set_state(g->model, h->model);
    if (s <= 1) {
        double t;
        if (g->be->time(g->model, &t) <= 1 && isfinite(t)) g->time = t;
        g->stale = 1;
    }
    return s;
}

int afc_free_fmu_state(afc_guard *g, const char *call, void **state)
{
    if (!state || !*state) return 0;  /* nothing to free */
    long i = afc_find_state(g, *state);
    if (i < 0) {
        afc_known_state(g, call, *state);  /* logs why */
        return 3;
    }
    afc_drop_state(g, i);
    *state = NULL;
    return 0;
}

int afc_serialized_size(afc_guard *g, const char *call, void *state, size_t *size)
{
    if (!size) { afc_guard_log(g, 3, "%s: no size pointer given", call); return 3; }
    afc_state_handle *h = afc_known_state(g, call, state);
    return h ? g->be->serialized_size(g->model, h->model, size) : 3;
}

int afc_serialize(afc_guard *g, const char *call, void *state, char *bytes, size_t size)
{
    if (!bytes && size > 0) { afc_guard_log(g, 3, "%s: bytes is NULL", call); return 3; }
    afc_state_handle *h = afc_known_state(g, call, state);
    return h ? g->be->serialize(g->model, h->model, bytes, size) : 3;
}

int afc_deserialize(afc_guard *g, const char *call, const char *bytes, size_t size, void **state)
{
    if (!state) { afc_guard_log(g, 3, "%s: no state pointer given", call); return 3; }
    if (!bytes && size > 0) { afc_guard_log(g, 3, "%s: bytes is NULL", call); return 3; }
    afc_state_handle *h = NULL;
    if (*state) {
        if (!(h = afc_known_state(g, call, *state))) return 3;
        return g->be->deserialize(g->model, bytes, size, &h->model);
    }
    if (!(h = afc_new_state(g))) { afc_guard_log(g, 3, "%s: out of memory", call); return 3; }
    int s = g->be->deserialize(g->model, bytes, size, &h->model);
    if (s > 1) {
        afc_drop_state(g, afc_find_state(g, h));
        return s;
    }
    *state = h;
    return s;
}

unsigned afc_non_finite_output(const afc_guard *g)
{
    for (unsigned r = 0; r < g->n_vars; ++r)
        if (g->kind[r] == AFC_K_OUTPUT && g->type[r] == AFC_T_REAL && !g->dim[r] && !isfinite(g->real[r]))
            return r;
    return 0;
}

afc_instance *afc_make_model(afc_guard *g)
{
    return g->be->instantiate(&AFC_MODEL_INFO, g->resources, g->name, g->visible, &g->real, afc_guard_backend_log, g);
}

void afc_free_guard(afc_guard *g)
{
    while (g->n_states) afc_drop_state(g, (long)g->n_states - 1);
    if (g->model) g->be->free_instance(g->model);
    free(g->states);
    free(g->kind);
    free(g->type);
    free(g->structural);
    free(g->dim);
    free(g->names);
    free(g->host);
    free(g);
}
