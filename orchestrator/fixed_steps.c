/*
 * The master's fixed-step macro steps (Gauss-Seidel or Jacobi), many in one call: the same
 * FMI calls in the same order as orchestrator.master.Master.step_all, the recording of each
 * communication point as Master._record writes it, and nothing else. The Python loop pays
 * about 10 us per macro step in exchange and bookkeeping for two FMUs; this pays well under 1.
 *
 * Plain C over the FMI 2.0 or 3.0 functions the master's fmpy instances loaded (pointers given by
 * orchestrator/fixed_steps.py; a port's `fmi3` says which); no Python API. The caller chooses the steps (their start
 * times and sizes) and the signals' values at each step; each step's raw row is written
 * into `rows`. A step that fails stops the call: the rows of the steps before it are
 * written, and `outcome` names the instance, the call and its status.
 */
#define _POSIX_C_SOURCE 199309L  /* clock_gettime */
#include <stdbool.h>
#include <stddef.h>
#include <string.h>
#include <time.h>

#ifndef AFC_SOURCE_DIGEST  /* kernel_build.py defines it; a library without it is refused */
#define AFC_SOURCE_DIGEST "unknown"
#endif

typedef int (*afx_set_fn)(void *component, const unsigned int *vr, size_t n, const double *value);
typedef int (*afx_get_fn)(void *component, const unsigned int *vr, size_t n, double *value);
typedef int (*afx_step_fn)(void *component, double t, double h, int no_set_prior);
typedef int (*afx_get_int_fn)(void *component, const unsigned int *vr, size_t n, int *value);
/* FMI 3.0: fmi3SetFloat64/fmi3GetFloat64/fmi3GetInt32 (with nValues) and fmi3DoStep. */
typedef int (*afx_set3_fn)(void *instance, const unsigned int *vr, size_t n, const double *value, size_t n_values);
typedef int (*afx_get3_fn)(void *instance, const unsigned int *vr, size_t n, double *value, size_t n_values);
typedef int (*afx_get_int3_fn)(void *instance, const unsigned int *vr, size_t n, int *value, size_t n_values);
typedef int (*afx_step3_fn)(void *instance, double t, double h, bool no_set_prior, bool *event_handling_needed,
                            bool *terminate, bool *early_return, double *last_successful_time);

/* One instance (the master's _Port): its functions, its value arrays and where its inputs come from. */
typedef struct {
    void *component;
    void *set;                   /* afx_set_fn, or afx_set3_fn if fmi3 (and so for step, get) */
    void *step;
    void *get;
    const unsigned int *in_vr;
    double *in;
    size_t n_in;
    const unsigned int *out_vr;
    double *out;
    size_t n_out;
    size_t n_copies;             /* connected inputs: in[copy_to[i]] = copy_from[i][copy_at[i]] */
    const size_t *copy_to;
    double *const *copy_from;
    const size_t *copy_at;
    size_t n_signals;            /* inputs driven by signals: in[signal_to[i]] = the step's slot signal_slot + i */
    const size_t *signal_to;
    size_t signal_slot;
    double wall;                 /* seconds in doStep, added to */
    int fmi3;                    /* the functions are FMI 3.0's */
} afx_port;

/* A recorded value read on its own (not in a port's arrays): a Real (get_real) or Integer (get_integer). */
typedef struct {
    void *component;
    void *get_real;              /* afx_get_fn, or afx_get3_fn if fmi3 */
    void *get_integer;           /* afx_get_int_fn, or afx_get_int3_fn if fmi3 */
    unsigned int vr;
    long port;                   /* the port of its instance, for the outcome */
    int fmi3;
    size_t count;                /* values it holds: 1, or an FMI 3.0 array's length (a Real) */
} afx_read;

enum { CALL_SET = 0, CALL_STEP = 1, CALL_GET = 2, CALL_READ = 3 };
enum { FMI_DISCARD = 2 };

/* The step that failed, if one did: its instance, call and status. */
typedef struct {
    long port;     /* -1: no failure */
    int call;
    int status;
} afx_outcome;

const char *afx_source_digest(void) { return AFC_SOURCE_DIGEST; }
size_t afx_port_size(void) { return sizeof(afx_port); }
size_t afx_outcome_size(void) { return sizeof(afx_outcome); }
size_t afx_read_size(void) { return sizeof(afx_read); }

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The port's inputs from the cached outputs and the step's signal values, then fmi2SetReal. */
static int feed(afx_port *p, const double *signals)
{
    for (size_t i = 0; i < p->n_copies; ++i)
        p->in[p->copy_to[i]] = p->copy_from[i][p->copy_at[i]];
    for (size_t i = 0; i < p->n_signals; ++i)
        p->in[p->signal_to[i]] = signals[p->signal_slot + i];
    if (!p->n_in) return 0;
    return p->fmi3 ? ((afx_set3_fn)p->set)(p->component, p->in_vr, p->n_in, p->in, p->n_in)
                   : ((afx_set_fn)p->set)(p->component, p->in_vr, p->n_in, p->in);
}

/* One step of the port's instance (FMI 3.0: never an event or an early return here). */
static int step(afx_port *p, double t, double h, int no_set_prior)
{
    if (!p->fmi3) return ((afx_step_fn)p->step)(p->component, t, h, no_set_prior);
    bool event = false, terminate = false, early = false;
    double last = t;
    return ((afx_step3_fn)p->step)(p->component, t, h, no_set_prior != 0, &event, &terminate, &early, &last);
}

static int get(afx_port *p)
{
    return p->fmi3 ? ((afx_get3_fn)p->get)(p->component, p->out_vr, p->n_out, p->out, p->n_out)
                   : ((afx_get_fn)p->get)(p->component, p->out_vr, p->n_out, p->out);
}

static void fail(afx_outcome *o, long port, int call, int status)
{
    o->port = port;
    o->call = call;
    o->status = status;
}

/* The read's values (count of them) into value; its status. */
static int read_one(const afx_read *r, double *value)
{
    if (r->get_integer) {
        int v = 0;
        int status = r->fmi3 ? ((afx_get_int3_fn)r->get_integer)(r->component, &r->vr, 1, &v, 1)
                             : ((afx_get_int_fn)r->get_integer)(r->component, &r->vr, 1, &v);
        *value = (double)v;
        return status;
    }
    return r->fmi3 ? ((afx_get3_fn)r->get_real)(r->component, &r->vr, 1, value, r->count)
                   : ((afx_get_fn)r->get_real)(r->component, &r->vr, 1, value);
}

/*
 * Steps k = 0 .. n_steps-1 from t_start[k] by h[k], with the signal values
 * signals[k * n_slots ...]; after each, the raw row at rows[k * width]: the n_rec arrays
 * rec_from[i] of rec_size[i] values, one after the other, then the n_reads values read.
 * Stops after a step that fails (outcome) and after the step during which *stop became
 * nonzero. Returns the steps taken.
 */
size_t afx_run(afx_port *ports, size_t n_ports, int jacobi, int no_set_prior, size_t n_steps,
               const double *t_start, const double *h, const double *signals, size_t n_slots,
               size_t n_rec, double *const *rec_from, const size_t *rec_size, const afx_read *reads,
               size_t n_reads, double *rows, size_t width, const volatile int *stop, afx_outcome *outcome)
{
    fail(outcome, -1, 0, 0);
    for (size_t k = 0; k < n_steps; ++k) {
        const double *sig = signals + k * n_slots;
        int status;
        long discarded = -1;
        if (jacobi) {
            for (size_t p = 0; p < n_ports; ++p)
                if ((status = feed(&ports[p], sig)) > 1) {
                    fail(outcome, (long)p, CALL_SET, status);
                    return k;
                }
        }
        for (size_t p = 0; p < n_ports; ++p) {
            afx_port *port = &ports[p];
            if (!jacobi && (status = feed(port, sig)) > 1) {
                fail(outcome, (long)p, CALL_SET, status);
                return k;
            }
            double t0 = seconds();
            status = step(port, t_start[k], h[k], no_set_prior);
            port->wall += seconds() - t0;
            if (status == FMI_DISCARD) {  /* the others still step (Master.step_all) */
                if (discarded < 0) discarded = (long)p;
                continue;
            }
            if (status > 1) {
                fail(outcome, (long)p, CALL_STEP, status);
                return k;
            }
            if (port->n_out && (status = get(port)) > 1) {
                fail(outcome, (long)p, CALL_GET, status);
                return k;
            }
        }
        if (discarded >= 0) {
            fail(outcome, discarded, CALL_STEP, FMI_DISCARD);
            return k;
        }
        double *row = rows + k * width;
        for (size_t i = 0; i < n_rec; ++i) {
            memcpy(row, rec_from[i], rec_size[i] * sizeof(double));
            row += rec_size[i];
        }
        for (size_t i = 0; i < n_reads; ++i) {
            if ((status = read_one(&reads[i], row)) > 1) {  /* the Python loop's fmpy call: above a warning */
                fail(outcome, reads[i].port, CALL_READ, status);
                return k;
            }
            row += reads[i].count;
        }
        if (*stop) return k + 1;
    }
    return n_steps;
}
