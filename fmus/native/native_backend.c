/*
 * The native backend: the model runs in C (its adapter over the model core) and the values live
 * here. The twin of fmus/glue.py's ModelSlave: the same start values, Integer ranges, status
 * flag (fmu_status, value reference 0), Initialization Mode outputs, messages and FMU states.
 *
 * FMU states are the serialized bytes themselves, so a rollback and a round trip through
 * fmi2SerializeFMUstate are one code path:
 *
 *   magic   8 bytes  "AFCNATV1"
 *   version u32      FORMAT_VERSION
 *   guid    u32 length + UTF-8: the GUID of the FMU that wrote it
 *   payload u64 length, then: the Real values (u32 count + f64 each), the Integers and Booleans
 *           (i64 each, in the variable table's order), the Strings (u32 length + UTF-8 each),
 *           time and start (f64), whether the model was built (u32), the model's own state
 *           (u32 length + its bytes: the core's checked state for the aerodynamics)
 *   crc32   u32      of everything before it
 *
 * A state read back is checked as carefully as the calls that set values: lengths against the
 * buffer, the checksum and the GUID, every Real finite, every Integer within its declared range
 * and 32 bits, every Boolean 0 or 1, every String short UTF-8 without NUL; and before it is
 * taken (fmi2DeSerializeFMUstate, fmi2SetFMUstate) its parameters build a model as they would at
 * initialization and its model state restores into that model, else fmi2Error naming the field
 * and the instance is left as it was.
 */
#include "native.h"

#define MAGIC "AFCNATV1"
#define FORMAT_VERSION 1
#define MAX_STRING 4096
enum { OK = 0, WARNING = 1, DISCARD = 2, ERROR = 3 };
enum { FLAG_OK = 0, FLAG_DISCARD = 1, FLAG_ERROR = 2 };  /* fmu_status */

/* --------------------------------------------------------------- logging */
static void say(const afc_native *n, int status, const char *text)
{
    if (n->log)
        n->log(n->log_ctx, status, status >= ERROR ? "logStatusError" : status == DISCARD ? "logStatusDiscard"
                                   : status == WARNING ? "logStatusWarning" : "logAll", text);
}

void afc_warn(const afc_native *n, const char *text) { say(n, WARNING, text); }

/* ModelSlave.fail: log "what: reason" and raise the status flag; the fmi2Status to return. */
static int fail(afc_native *n, afc_status st, const char *what, const afc_message *msg)
{
    char text[sizeof msg->text + 300];
    snprintf(text, sizeof text, "%s: %s", what, msg->text);
    const int flag = st == AFC_DISCARD ? FLAG_DISCARD : FLAG_ERROR;
    if (n->ints[0] < flag)
        n->ints[0] = flag;
    say(n, flag == FLAG_DISCARD ? DISCARD : ERROR, text);
    return flag == FLAG_DISCARD ? DISCARD : ERROR;
}

const char *afc_var_name(const afc_native *n, unsigned vr)
{
    for (unsigned i = 0; i < n->info->n_vars; i++)
        if (n->info->vars[i].vr == vr)
            return n->info->vars[i].name;
    return "?";
}

static const afc_variable *var_of(const afc_model_info *info, unsigned vr)
{
    for (unsigned i = 0; i < info->n_vars; i++)
        if (info->vars[i].vr == vr)
            return &info->vars[i];
    return NULL;
}

afc_status afc_param(const afc_native *n, unsigned vr, int positive, int has_range, double low, double high,
                     double *out, afc_message *msg)
{
    const double v = n->real[vr];
    char r[40], lo[40], hi[40];
    if (!isfinite(v) || (positive && v <= 0) || (has_range && (v < low || v > high))) {
        if (positive)
            return afc_fail(msg, AFC_ERROR, "parameter %s = %s must be finite and > 0", afc_var_name(n, vr),
                            afc_repr(v, r));
        return afc_fail(msg, AFC_ERROR, "parameter %s = %s must be finite and in [%s, %s]", afc_var_name(n, vr),
                        afc_repr(v, r), afc_repr(low, lo), afc_repr(high, hi));
    }
    *out = v;
    return AFC_OK;
}

afc_status afc_read_numbers(afc_reader *r, double *v, int count, const char *what, afc_message *msg)
{
    char text[40];
    if (!afc_get_f64s(r, v, (size_t)count) || r->pos != r->n)
        return afc_fail(msg, AFC_ERROR, "%s must be %d numbers", what, count);
    for (int i = 0; i < count; i++)
        if (!isfinite(v[i]))
            return afc_fail(msg, AFC_ERROR, "%s value %s is not finite", what, afc_repr(v[i], text));
    return AFC_OK;
}

/* ------------------------------------------------------------- instances */
static void free_values(afc_native *n)
{
    if (n->strings)
        for (unsigned i = 0; i < n->info->n_values; i++)
            free(n->strings[i]);
    free(n->real), free(n->ints), free(n->strings), free(n->data);
    n->real = NULL, n->ints = NULL, n->strings = NULL, n->data = NULL;
}

/* The values at their start (a new instance, or a scratch one for a state's checks). */
static int init_values(afc_native *n, const afc_model_info *info)
{
    n->info = info;
    n->real = calloc(info->n_values, sizeof(double));
    n->ints = calloc(info->n_values, sizeof(long long));
    n->strings = calloc(info->n_values, sizeof(char *));
    n->data = calloc(1, AFC_NATIVE_MODEL.size ? AFC_NATIVE_MODEL.size : 1);
    if (!n->real || !n->ints || !n->strings || !n->data)
        return 0;
    for (unsigned i = 0; i < info->n_vars; i++) {
        const afc_variable *v = &info->vars[i];
        if (v->type == AFC_T_REAL)
            n->real[v->vr] = v->start;
        else if (v->type == AFC_T_STRING)
            n->strings[v->vr] = strdup(v->start_string ? v->start_string : "");
        else
            n->ints[v->vr] = (long long)v->start;
        if (v->type == AFC_T_STRING && !n->strings[v->vr])
            return 0;
    }
    return 1;
}

static afc_instance *instantiate(const afc_model_info *info, const char *resources, const char *instance,
                                 int visible, double **real, afc_log_fn log, void *ctx)
{
    (void)resources, (void)instance, (void)visible;  /* the model needs no files of its own */
    afc_native *n = calloc(1, sizeof *n);
    if (!n)
        return NULL;
    n->log = log, n->log_ctx = ctx;
    if (!init_values(n, info)) {
        free_values(n);
        free(n);
        if (log)
            log(ctx, ERROR, "logStatusError", "instantiation: out of memory");
        return NULL;
    }
    *real = n->real;
    return (afc_instance *)n;
}

static void release(afc_native *n)
{
    if (AFC_NATIVE_MODEL.release)
        AFC_NATIVE_MODEL.release(n);
    n->built = 0;
}

static void free_instance(afc_instance *m)
{
    afc_native *n = (afc_native *)m;
    if (!n)
        return;
    release(n);
    free_values(n);
    free(n);
}

#define N ((afc_native *)m)

static int setup_experiment(afc_instance *m, int td, double tol, double start, int sd, double stop)
{
    (void)td, (void)tol, (void)sd, (void)stop;
    N->ints[0] = FLAG_OK;
    N->time = start, N->start = start;
    return OK;
}

static int enter_initialization(afc_instance *m)
{
    N->ints[0] = FLAG_OK;
    return OK;
}

/* The declared range of every fixed Real parameter (ModelSlave.check_ranges), checked after the
   model's own checks, which name a physical reason first. */
static afc_status check_ranges(const afc_native *n, afc_message *msg)
{
    char r[40], b[40];
    for (unsigned i = 0; i < n->info->n_vars; i++) {
        const afc_variable *v = &n->info->vars[i];
        if (v->kind != AFC_K_FIXED || v->type != AFC_T_REAL)
            continue;
        const double x = n->real[v->vr];
        if (v->has_min && x < v->min)
            return afc_fail(msg, AFC_ERROR, "parameter %s = %s is below its minimum %s", v->name, afc_repr(x, r),
                            afc_repr(v->min, b));
        if (v->has_max && x > v->max)
            return afc_fail(msg, AFC_ERROR, "parameter %s = %s is above its maximum %s", v->name, afc_repr(x, r),
                            afc_repr(v->max, b));
    }
    return AFC_OK;
}

/* ModelSlave.initial_outputs: make the model from the values set so far and publish its outputs. */
static int initial_outputs(afc_instance *m)
{
    afc_message msg;
    N->ints[0] = FLAG_OK;
    N->built = 0;  /* (the adapter keeps what it can reuse, the geometry for one) */
    afc_status st = AFC_NATIVE_MODEL.build(N, &msg);
    if (!st)
        st = check_ranges(N, &msg);
    if (st)
        return fail(N, st, "initialization", &msg);
    N->built = 1;
    return OK;
}

static int exit_initialization(afc_instance *m) { return N->built ? OK : initial_outputs(m); }
static int terminate(afc_instance *m) { (void)m; return OK; }

static int do_step(afc_instance *m, double t, double h)
{
    afc_message msg;
    char what[80];
    if (!N->built) {
        N->ints[0] = FLAG_ERROR;
        say(N, ERROR, "doStep without a model: initialization failed");
        return ERROR;
    }
    N->ints[0] = FLAG_OK;
    afc_status st = AFC_NATIVE_MODEL.advance(N, t, h, &msg);
    if (st) {
        snprintf(what, sizeof what, "step at t = %g s", t);
        return fail(N, st, what, &msg);
    }
    N->time = t + h;
    return OK;
}

/* ------------------------------------------------------- other values */
static int get_ints(afc_instance *m, const unsigned *vr, size_t n, int *value)
{
    for (size_t i = 0; i < n; i++)
        value[i] = (int)N->ints[vr[i]];
    return OK;
}

static int set_ints(afc_instance *m, const unsigned *vr, size_t n, const int *value)
{
    N->ints[0] = FLAG_OK;
    for (size_t i = 0; i < n; i++) {  /* an Integer sizes arrays and loops: its range is enforced */
        const afc_variable *v = var_of(N->info, vr[i]);
        if (v && ((v->has_min && value[i] < v->min) || (v->has_max && value[i] > v->max))) {
            char text[300];
            snprintf(text, sizeof text, "parameter %s = %d is outside [%.0f, %.0f]", v->name, value[i], v->min, v->max);
            N->ints[0] = FLAG_ERROR;
            say(N, ERROR, text);
            return ERROR;
        }
    }
    for (size_t i = 0; i < n; i++)
        N->ints[vr[i]] = value[i];
    return OK;
}

static int get_bools(afc_instance *m, const unsigned *vr, size_t n, int *value)
{
    for (size_t i = 0; i < n; i++)
        value[i] = N->ints[vr[i]] != 0;
    return OK;
}

static int set_bools(afc_instance *m, const unsigned *vr, size_t n, const int *value)
{
    N->ints[0] = FLAG_OK;
    for (size_t i = 0; i < n; i++)
        N->ints[vr[i]] = value[i] != 0;
    return OK;
}

static int get_strings(afc_instance *m, const unsigned *vr, size_t n, const char **value)
{
    for (size_t i = 0; i < n; i++)
        value[i] = N->strings[vr[i]] ? N->strings[vr[i]] : "";
    return OK;
}

static int set_strings(afc_instance *m, const unsigned *vr, size_t n, const char *const *value)
{
    N->ints[0] = FLAG_OK;
    for (size_t i = 0; i < n; i++) {
        char *copy = strdup(value[i]);
        if (!copy) {
            say(N, ERROR, "set string: out of memory");
            return ERROR;
        }
        free(N->strings[vr[i]]);
        N->strings[vr[i]] = copy;
    }
    return OK;
}

/* ------------------------------------------------------------ FMU states */
typedef struct {
    size_t size;
    unsigned char bytes[];
} saved_state;

static void write_values(const afc_native *n, afc_writer *w)
{
    const afc_model_info *info = n->info;
    afc_put_u32(w, info->n_values);
    afc_put_f64s(w, n->real, info->n_values);
    for (unsigned i = 0; i < info->n_vars; i++) {
        const afc_variable *v = &info->vars[i];
        if (v->type == AFC_T_INTEGER || v->type == AFC_T_BOOLEAN)
            afc_put_i64(w, n->ints[v->vr]);
    }
    for (unsigned i = 0; i < info->n_vars; i++) {
        const afc_variable *v = &info->vars[i];
        if (v->type == AFC_T_STRING) {
            const char *s = n->strings[v->vr] ? n->strings[v->vr] : "";
            afc_put_u32(w, (unsigned long)strlen(s));
            afc_put_bytes(w, s, strlen(s));
        }
    }
    afc_put_f64(w, n->time);
    afc_put_f64(w, n->start);
    afc_put_u32(w, (unsigned long)n->built);
    afc_writer model = {NULL, 0, 0, 0};
    if (n->built)
        AFC_NATIVE_MODEL.save(n, &model);
    afc_put_u32(w, (unsigned long)model.n);
    afc_put_bytes(w, model.p, model.n);
    if (model.failed)
        w->failed = 1;
    free(model.p);
}

static saved_state *save(const afc_native *n)
{
    afc_writer payload = {NULL, 0, 0, 0}, w = {NULL, 0, 0, 0};
    write_values(n, &payload);
    const char *guid = n->info->guid;
    afc_put_bytes(&w, MAGIC, 8);
    afc_put_u32(&w, FORMAT_VERSION);
    afc_put_u32(&w, (unsigned long)strlen(guid));
    afc_put_bytes(&w, guid, strlen(guid));
    afc_put_i64(&w, (long long)payload.n);
    afc_put_bytes(&w, payload.p, payload.n);
    afc_put_u32(&w, afc_crc32(0, w.p, w.n));
    saved_state *s = NULL;
    if (!w.failed && !payload.failed && (s = malloc(sizeof *s + w.n))) {
        s->size = w.n;
        memcpy(s->bytes, w.p, w.n);
    }
    free(payload.p);
    free(w.p);
    return s;
}

static int utf8_ok(const unsigned char *p, size_t n)
{
    const char *s = (const char *)p, *end = s + n;
    while (s < end) {
        if (*s == 0)
            return 0;
        const char *before = s;
        unsigned long c = afc_next_char(&s);
        if (c == 0xfffd && !(s - before == 3 && (unsigned char)before[0] == 0xef))
            return 0;
        if (s > end)
            return 0;
    }
    return 1;
}

/* A state's bytes read into the scratch instance t (its values set; the model's bytes left in
   *model), every field checked; AFC_OK or a message. */
static afc_status parse(const afc_native *n, const unsigned char *bytes, size_t size, afc_native *t,
                        const unsigned char **model, size_t *model_size, afc_message *msg)
{
    const afc_model_info *info = n->info;
    char r[40];
    if (size < 8 || memcmp(bytes, MAGIC, 8) != 0)
        return afc_fail(msg, AFC_ERROR, "not an airfoil-cosim FMU state (%zu bytes, no %s header)", size, MAGIC);
    if (size < 8 + 4 + 4 + 8 + 4)
        return afc_fail(msg, AFC_ERROR, "truncated state: %zu bytes", size);
    afc_reader crc_r = {bytes, size, size - 4, 0, ""};
    const unsigned long crc = afc_get_u32(&crc_r);
    if (afc_crc32(0, bytes, size - 4) != crc)
        return afc_fail(msg, AFC_ERROR, "the state's checksum does not match: truncated or altered (%zu bytes)", size);
    afc_reader rd = {bytes, size - 4, 8, 0, ""};
    const unsigned long version = afc_get_u32(&rd), glen = afc_get_u32(&rd);
    if (version != FORMAT_VERSION)
        return afc_fail(msg, AFC_ERROR, "state format version %lu; this FMU reads version %d", version, FORMAT_VERSION);
    const unsigned char *guid = afc_get_bytes(&rd, glen);
    if (!guid)
        return afc_fail(msg, AFC_ERROR, "truncated state: a GUID of %lu bytes announced", glen);
    if (glen != strlen(info->guid) || memcmp(guid, info->guid, glen) != 0)
        return afc_fail(msg, AFC_ERROR, "the state belongs to the FMU with GUID %.*s, not to this one (%s)",
                        (int)(glen > 100 ? 100 : glen), (const char *)guid, info->guid);
    const unsigned long long length = (unsigned long long)afc_get_i64(&rd);
    if (rd.failed || length != rd.n - rd.pos)
        return afc_fail(msg, AFC_ERROR, "payload length %llu does not match the %zu bytes present", length,
                        rd.failed ? (size_t)0 : rd.n - rd.pos);
    const unsigned long count = afc_get_u32(&rd);
    if (count != info->n_values)
        return afc_fail(msg, AFC_ERROR, "the state holds %lu Real values, this FMU has %u", count, info->n_values);
    if (!afc_get_f64s(&rd, t->real, count))
        return afc_fail(msg, AFC_ERROR, "truncated state: the Real values do not fit");
    for (unsigned i = 0; i < info->n_vars; i++) {
        const afc_variable *v = &info->vars[i];
        if (v->type == AFC_T_REAL && !isfinite(t->real[v->vr]))
            return afc_fail(msg, AFC_ERROR, "the state's %s = %s is not finite", v->name, afc_repr(t->real[v->vr], r));
    }
    for (unsigned i = 0; i < info->n_vars; i++) {
        const afc_variable *v = &info->vars[i];
        if (v->type != AFC_T_INTEGER && v->type != AFC_T_BOOLEAN)
            continue;
        const long long x = afc_get_i64(&rd);
        if (rd.failed)
            return afc_fail(msg, AFC_ERROR, "truncated state: the Integer and Boolean values do not fit");
        const int bad = v->type == AFC_T_BOOLEAN ? (x != 0 && x != 1)
                        : v->vr == 0 ? (x < 0 || x > 2)
                        : (x < -2147483647LL - 1 || x > 2147483647LL || (v->has_min && x < v->min) ||
                           (v->has_max && x > v->max));
        if (bad) {
            if (v->has_min && v->has_max && v->type == AFC_T_INTEGER)
                return afc_fail(msg, AFC_ERROR, "the state's %s = %lld is outside [%.0f, %.0f]", v->name, x, v->min,
                                v->max);
            return afc_fail(msg, AFC_ERROR, "the state's %s = %lld is not a valid %s", v->name, x,
                            v->type == AFC_T_BOOLEAN ? "Boolean (0 or 1)" : "value");
        }
        t->ints[v->vr] = x;
    }
    for (unsigned i = 0; i < info->n_vars; i++) {
        const afc_variable *v = &info->vars[i];
        if (v->type != AFC_T_STRING)
            continue;
        const unsigned long len = afc_get_u32(&rd);
        const unsigned char *p = rd.failed || len > MAX_STRING ? NULL : afc_get_bytes(&rd, len);
        if (!p)
            return afc_fail(msg, AFC_ERROR, "the state's %s: a string of %lu bytes does not fit (at most %d)", v->name,
                            len, MAX_STRING);
        if (!utf8_ok(p, len))
            return afc_fail(msg, AFC_ERROR, "the state's %s is not UTF-8 text", v->name);
        char *copy = malloc(len + 1);
        if (!copy)
            return afc_fail(msg, AFC_NO_MEMORY, "out of memory reading the state");
        memcpy(copy, p, len);
        copy[len] = 0;
        free(t->strings[v->vr]);
        t->strings[v->vr] = copy;
    }
    t->time = afc_get_f64(&rd);
    t->start = afc_get_f64(&rd);
    const unsigned long built = afc_get_u32(&rd), msize = afc_get_u32(&rd);
    if (rd.failed)
        return afc_fail(msg, AFC_ERROR, "truncated state");
    if (!isfinite(t->time) || !isfinite(t->start))
        return afc_fail(msg, AFC_ERROR, "the state's time %s is not finite", afc_repr(isfinite(t->time) ? t->start : t->time, r));
    if (built > 1)
        return afc_fail(msg, AFC_ERROR, "the state's model flag %lu is not 0 or 1", built);
    const unsigned char *mp = afc_get_bytes(&rd, msize);
    if (!mp)
        return afc_fail(msg, AFC_ERROR, "truncated state: a model state of %lu bytes announced", msize);
    if (rd.pos != rd.n)
        return afc_fail(msg, AFC_ERROR, "%zu bytes left over after the state", rd.n - rd.pos);
    if (!built && msize)
        return afc_fail(msg, AFC_ERROR, "the state holds a model state but no model");
    t->built = (int)built;
    *model = mp, *model_size = msize;
    return AFC_OK;
}

/* Whether the fixed parameters of a and b are the same (their models are then interchangeable). */
static int same_parameters(const afc_native *a, const afc_native *b)
{
    for (unsigned i = 0; i < a->info->n_vars; i++) {
        const afc_variable *v = &a->info->vars[i];
        if (v->kind != AFC_K_FIXED)
            continue;
        if (v->type == AFC_T_REAL ? memcmp(&a->real[v->vr], &b->real[v->vr], sizeof(double)) != 0
            : v->type == AFC_T_STRING ? strcmp(a->strings[v->vr], b->strings[v->vr]) != 0
            : a->ints[v->vr] != b->ints[v->vr])
            return 0;
    }
    return 1;
}

/* t's values into n (the front end keeps n's Real array: copied); n's own go into t, freed with it. */
static void take_values(afc_native *n, afc_native *t)
{
    memcpy(n->real, t->real, n->info->n_values * sizeof(double));
    long long *ints = n->ints;
    char **strings = n->strings;
    n->ints = t->ints, n->strings = t->strings;
    t->ints = ints, t->strings = strings;
    n->time = t->time, n->start = t->start;
}

/* The state s applied to n (apply) or only checked (!apply). Its values are read into a scratch
   instance; when it holds a model with n's own parameters (a rollback) that model state is
   restored into n's model, else the state's parameters build a model of their own first, as at
   initialization, and its model state is restored into that. Nothing of n changes unless all of
   it succeeds. */
static afc_status adopt(afc_native *n, const saved_state *s, int apply, afc_message *msg)
{
    afc_native t = {0};
    const unsigned char *model = NULL;
    size_t model_size = 0;
    double *saved_real = malloc(n->info->n_values * sizeof(double));
    afc_status st = AFC_OK;
    if (!saved_real || !init_values(&t, n->info)) {
        st = afc_fail(msg, AFC_NO_MEMORY, "out of memory reading the state");
        goto done;
    }
    if ((st = parse(n, s->bytes, s->size, &t, &model, &model_size, msg)))
        goto done;
    const int with_model = t.built;
    t.built = 0;
    if (with_model && apply && n->built && same_parameters(&t, n)) {  /* a rollback: n's model takes it */
        afc_reader r = {model, model_size, 0, 0, ""};
        if (!(st = AFC_NATIVE_MODEL.restore(n, &r, msg)))
            take_values(n, &t);
        goto done;
    }
    if (with_model) {
        memcpy(saved_real, t.real, n->info->n_values * sizeof(double));  /* build publishes into t.real */
        st = AFC_NATIVE_MODEL.build(&t, msg);
        t.built = st == AFC_OK;
        if (!st)
            st = check_ranges(&t, msg);
        afc_reader r = {model, model_size, 0, 0, ""};
        if (st || (st = AFC_NATIVE_MODEL.restore(&t, &r, msg)))
            goto done;
        memcpy(t.real, saved_real, n->info->n_values * sizeof(double));
    }
    if (apply) {  /* n takes the scratch instance's values and model; its own are freed with t */
        void *data = n->data;
        const int built = n->built;
        n->data = t.data, t.data = data;
        n->built = t.built, t.built = built;
        take_values(n, &t);
    }
done:
    if (t.built && AFC_NATIVE_MODEL.release)
        AFC_NATIVE_MODEL.release(&t);
    free_values(&t);
    free(saved_real);
    return st;
}

static int get_state(afc_instance *m, void **state)
{
    saved_state *s = save(N);
    if (!s) {
        say(N, ERROR, "get FMU state: out of memory");
        return ERROR;
    }
    free(*state);
    *state = s;
    return OK;
}

static int set_state(afc_instance *m, void *state)
{
    afc_message msg;
    N->ints[0] = FLAG_OK;
    afc_status st = adopt(N, state, 1, &msg);
    return st ? fail(N, st, "set FMU state", &msg) : OK;
}

static void free_state(void *state) { free(state); }

static int serialized_size(afc_instance *m, void *state, size_t *size)
{
    (void)m;
    *size = ((saved_state *)state)->size;
    return OK;
}

static int serialize(afc_instance *m, void *state, char *bytes, size_t size)
{
    const saved_state *s = state;
    if (size < s->size) {
        char text[120];
        snprintf(text, sizeof text, "serialize FMU state: the state needs %zu bytes, %zu given", s->size, size);
        say(N, ERROR, text);
        return ERROR;
    }
    memcpy(bytes, s->bytes, s->size);
    return OK;
}

static int deserialize(afc_instance *m, const char *bytes, size_t size, void **state)
{
    afc_message msg;
    N->ints[0] = FLAG_OK;
    saved_state *s = malloc(sizeof *s + (size ? size : 1));
    if (!s) {
        say(N, ERROR, "deserialize FMU state: out of memory");
        return ERROR;
    }
    s->size = size;
    if (size)
        memcpy(s->bytes, bytes, size);
    afc_status st = adopt(N, s, 0, &msg);  /* checked now, taken by fmi2SetFMUstate */
    if (st) {
        free(s);
        return fail(N, st, "deserialize FMU state", &msg);
    }
    free(*state);
    *state = s;
    return OK;
}

static int model_time(afc_instance *m, double *t)
{
    *t = N->time;
    return OK;
}

/* An array output (FMI 3.0): the adapter computes it from the model as it is now. */
static int get_array(afc_instance *m, unsigned vr, const double **values, size_t *count)
{
    afc_message msg;
    afc_status st = AFC_NATIVE_MODEL.array ? AFC_NATIVE_MODEL.array(N, vr, values, count, &msg)
                    : afc_fail(&msg, AFC_ERROR, "this model has no arrays");
    if (st) {
        char what[200];
        snprintf(what, sizeof what, "get %s", afc_var_name(N, vr));
        return fail(N, st, what, &msg);
    }
    return OK;
}

static const afc_backend NATIVE = {
    instantiate, free_instance, setup_experiment, enter_initialization, exit_initialization, terminate,
    initial_outputs, do_step, get_ints, set_ints, get_bools, set_bools, get_strings, set_strings, get_state,
    set_state, free_state, serialized_size, serialize, deserialize, model_time, get_array,
};

const afc_backend *afc_open_backend(const afc_model_info *info, const char *resources, afc_log_fn log, void *ctx)
{
    (void)info, (void)resources, (void)log, (void)ctx;
    return &NATIVE;
}
