/* The unsteady solver's state as bytes, and the checks that restoring them passes: a saved state
 * is data from outside (an FMU state a host hands back), read field by field, every length
 * checked against the buffer and this solver's panels, every number checked finite (the
 * vortices' previous velocities may be NaN: none), counts and flags in range. A state that
 * fails a check changes nothing.
 *
 * Layout (little-endian): "AFCSOLV1", u32 version, u32 panels n, u32 flags, u32 midpoints m of
 * every panel level, u32 panel levels, then the scalars, the arrays phi, phi_prev, mid (m, m,
 * 2 m), the impulses, the wake change, the step and merge counts (i64), the wake (u32 k, then 7
 * rows of k) and the gust (u32 m, before, 2 rows of m). */
#include "solver.h"

afc_state *afc_solver_state_(afc_solver *S);
afc_state *afc_solver_scratch_(afc_solver *S);
const afc_solver_config *afc_solver_config_(const afc_solver *S);
void afc_solver_restored_(afc_solver *S);

#define MAGIC "AFCSOLV1"
#define VERSION 2
#define MAX_WAKE 10000000L
enum { F_STARTED = 1, F_PHI_PREV = 2, F_MOTION = 4, F_RATE = 8, F_ACCEL = 16, F_SMOOTH = 32, F_SHED_HIST = 64,
       F_SHED = 128, F_ALL = 255 };

/* The scalars in their saved order, with their names for the messages. */
#define SCALARS(X) \
    X(time) X(x_ref[0]) X(x_ref[1]) X(theta) X(v_ref[0]) X(v_ref[1]) X(delta) X(gamma_bound) X(gamma_total) \
    X(pending) X(last_dt) X(shed_len) X(shed_ang) X(shed_gamma) X(shed_mid[0]) X(shed_mid[1]) X(shed_vel[0]) \
    X(shed_vel[1]) X(shed_hist[0]) X(shed_hist[1]) X(shed_hist[2]) X(shed_hist[3]) X(mid_delta)

static void write_state(afc_writer *w, const afc_state *s)
{
    afc_put_bytes(w, MAGIC, 8);
    afc_put_u32(w, VERSION);
    afc_put_u32(w, (unsigned long)s->n);
    afc_put_u32(w, (s->started ? F_STARTED : 0) | (s->has_phi_prev ? F_PHI_PREV : 0) | (s->has_motion ? F_MOTION : 0) |
                       (s->has_rate ? F_RATE : 0) | (s->has_accel ? F_ACCEL : 0) | (s->smooth ? F_SMOOTH : 0) |
                       (s->has_shed_hist ? F_SHED_HIST : 0) | (s->has_shed ? F_SHED : 0));
    afc_put_u32(w, (unsigned long)s->m);
    afc_put_u32(w, (unsigned long)s->levels);
#define PUT(field) afc_put_f64(w, s->field);
    SCALARS(PUT)
#undef PUT
    afc_put_f64s(w, s->motion, 6);
    afc_put_f64s(w, s->motion_rate, 6);
    afc_put_f64s(w, s->motion_accel, 6);
    afc_put_f64s(w, s->rate_scale, 6);
    afc_put_f64s(w, s->phi, (size_t)(4 * s->m));  /* phi, phi_prev, mid */
    afc_put_u32(w, (unsigned long)s->n_impulses);
    afc_put_f64s(w, (const double *)s->impulses, 24);
    afc_put_f64s(w, (const double *)&s->wake_change, 6);
    afc_put_i64(w, s->steps);
    afc_put_i64(w, s->merges);
    afc_put_u32(w, (unsigned long)s->wake.k);
    const double *rows[7] = {s->wake.x, s->wake.y, s->wake.g, s->wake.u, s->wake.v, s->wake.up, s->wake.vp};
    for (int r = 0; r < 7; r++)
        afc_put_f64s(w, rows[r], (size_t)s->wake.k);
    afc_put_u32(w, (unsigned long)s->gust.m);
    afc_put_f64(w, s->gust.before);
    afc_put_f64s(w, s->gust.x, (size_t)s->gust.m);
    afc_put_f64s(w, s->gust.w, (size_t)s->gust.m);
}

size_t afc_solver_state_size(const afc_solver *S)
{
    afc_writer w = {NULL, 0, 0, 0};
    write_state(&w, afc_solver_state_((afc_solver *)S));
    free(w.p);
    return w.failed ? 0 : w.n;
}

afc_status afc_solver_save(const afc_solver *S, unsigned char *buf, size_t size)
{
    afc_writer w = {NULL, 0, 0, 0};
    write_state(&w, afc_solver_state_((afc_solver *)S));
    afc_status st = w.failed ? AFC_NO_MEMORY : w.n != size ? AFC_ERROR : AFC_OK;
    if (!st)
        memcpy(buf, w.p, w.n);
    free(w.p);
    return st;
}

static afc_status bad(afc_message *msg, const char *what)
{
    return afc_fail(msg, AFC_ERROR, "saved solver state: %s", what);
}

static afc_status not_finite(afc_message *msg, const char *field, double v)
{
    char r[40], text[200];
    snprintf(text, sizeof text, "%s = %s is not finite", field, afc_repr(v, r));
    return bad(msg, text);
}

afc_status afc_solver_restore(afc_solver *S, const unsigned char *buf, size_t size, afc_message *msg)
{
    afc_reader r = {buf, size, 0, 0, ""};
    afc_state *s = afc_solver_scratch_(S);
    const afc_state *cur = afc_solver_state_(S);
    char text[300];
    const unsigned char *magic = afc_get_bytes(&r, 8);
    if (!magic || memcmp(magic, MAGIC, 8) != 0)
        return bad(msg, "not a state of the unsteady solver (no AFCSOLV1 header)");
    unsigned long version = afc_get_u32(&r), n = afc_get_u32(&r), flags = afc_get_u32(&r);
    unsigned long m = afc_get_u32(&r), levels = afc_get_u32(&r);
    if (r.failed)
        return bad(msg, "truncated header");
    if (version != VERSION) {
        snprintf(text, sizeof text, "format version %lu; this solver reads version %d", version, VERSION);
        return bad(msg, text);
    }
    if ((long)n != cur->n) {
        snprintf(text, sizeof text, "it holds %lu panels, this solver has %ld", n, cur->n);
        return bad(msg, text);
    }
    if ((long)m != cur->m || (long)levels != cur->levels) {
        snprintf(text, sizeof text, "it holds %lu midpoints over %lu panel level(s), this solver's method has %ld over "
                 "%ld", m, levels, cur->m, cur->levels);
        return bad(msg, text);
    }
    if (flags & ~(unsigned long)F_ALL) {
        snprintf(text, sizeof text, "unknown flags 0x%lx", flags);
        return bad(msg, text);
    }
    afc_state_clear(s);
    s->started = !!(flags & F_STARTED), s->has_phi_prev = !!(flags & F_PHI_PREV);
    s->has_motion = !!(flags & F_MOTION), s->has_rate = !!(flags & F_RATE), s->has_accel = !!(flags & F_ACCEL);
    s->smooth = !!(flags & F_SMOOTH), s->has_shed_hist = !!(flags & F_SHED_HIST), s->has_shed = !!(flags & F_SHED);
#define GET(field) \
    s->field = afc_get_f64(&r); \
    if (!r.failed && !isfinite(s->field)) \
        return not_finite(msg, #field, s->field);
    SCALARS(GET)
#undef GET
    double *blocks[4] = {s->motion, s->motion_rate, s->motion_accel, s->rate_scale};
    const char *block_names[4] = {"motion", "motion_rate", "motion_accel", "rate_scale"};
    for (int b = 0; b < 4; b++) {
        afc_get_f64s(&r, blocks[b], 6);
        for (int i = 0; i < 6 && !r.failed; i++)
            if (!isfinite(blocks[b][i]))
                return not_finite(msg, block_names[b], blocks[b][i]);
    }
    if (!afc_get_f64s(&r, s->phi, 4 * m))
        return bad(msg, "truncated: the potentials and midpoints do not fit");
    for (unsigned long i = 0; i < 4 * m; i++)
        if (!isfinite(s->phi[i]))
            return not_finite(msg, i < m ? "phi" : i < 2 * m ? "phi_prev" : "mid", s->phi[i]);
    unsigned long n_imp = afc_get_u32(&r);
    double imp[24], change[6];
    afc_get_f64s(&r, imp, 24);
    afc_get_f64s(&r, change, 6);
    long long steps = afc_get_i64(&r), merges = afc_get_i64(&r);
    if (r.failed)
        return bad(msg, "truncated: the impulses and counts do not fit");
    if (n_imp != 1 && n_imp != 2) {
        snprintf(text, sizeof text, "it holds the impulses of %lu instants, not one or two", n_imp);
        return bad(msg, text);
    }
    for (int i = 0; i < 24; i++)
        if (!isfinite(imp[i]))
            return not_finite(msg, "impulses", imp[i]);
    for (int i = 0; i < 6; i++)
        if (!isfinite(change[i]))
            return not_finite(msg, "wake_change", change[i]);
    if (steps < 0 || merges < 0 || steps > (1LL << 53) || merges > steps + 1) {
        snprintf(text, sizeof text, "steps = %lld, merges = %lld are not counts of this solver's steps", steps, merges);
        return bad(msg, text);
    }
    memcpy(s->impulses, imp, sizeof imp);
    memcpy(&s->wake_change, change, sizeof change);
    s->n_impulses = (int)n_imp, s->steps = (long)steps, s->merges = (long)merges;
    unsigned long k = afc_get_u32(&r);
    if (r.failed || k > MAX_WAKE || 56 * (size_t)k > size - r.pos) {
        snprintf(text, sizeof text, "it announces %lu wake vortices, more than the %zu bytes left hold", k,
                 r.failed ? (size_t)0 : size - r.pos);
        return bad(msg, text);
    }
    if (!afc_wake_reserve(&s->wake, (long)k))
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory restoring %lu wake vortices", k);
    s->wake.k = (long)k;
    double *rows[7] = {s->wake.x, s->wake.y, s->wake.g, s->wake.u, s->wake.v, s->wake.up, s->wake.vp};
    const char *row_names[7] = {"wake x", "wake y", "wake circulation", "wake u", "wake v", "wake u_prev",
                                "wake v_prev"};
    for (int row = 0; row < 7; row++) {
        afc_get_f64s(&r, rows[row], k);
        for (unsigned long j = 0; j < k; j++)  /* the previous velocities may be NaN (none), never infinite */
            if (row < 5 ? !isfinite(rows[row][j]) : isinf(rows[row][j]))
                return not_finite(msg, row_names[row], rows[row][j]);
    }
    unsigned long gm = afc_get_u32(&r);
    double before = afc_get_f64(&r);
    if (r.failed || gm > MAX_WAKE || 16 * (size_t)gm > size - r.pos) {
        snprintf(text, sizeof text, "it announces %lu gust records, more than the bytes left hold", gm);
        return bad(msg, text);
    }
    if (!isfinite(before))
        return not_finite(msg, "gust before", before);
    if (!afc_gust_reserve(&s->gust, (long)gm))
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory restoring the gust");
    s->gust.m = (long)gm, s->gust.before = before;
    afc_get_f64s(&r, s->gust.x, gm);
    afc_get_f64s(&r, s->gust.w, gm);
    for (unsigned long j = 0; j < gm; j++) {
        if (!isfinite(s->gust.x[j]))
            return not_finite(msg, "gust x", s->gust.x[j]);
        if (!isfinite(s->gust.w[j]))
            return not_finite(msg, "gust w", s->gust.w[j]);
        if (j && !(s->gust.x[j] < s->gust.x[j - 1]))
            return bad(msg, "the gust's recorded abscissae must decrease");
    }
    if (r.failed)
        return bad(msg, "truncated");
    if (r.pos != size) {
        snprintf(text, sizeof text, "%zu bytes left over after the state", size - r.pos);
        return bad(msg, text);
    }
    /* values this solver's steps divide by or build geometry from */
    const double delta_max = AFC_DELTA_MAX_DEG * (AFC_PI / 180.0) + 1e-12;
    if (fabs(s->delta) > delta_max || fabs(s->mid_delta) > delta_max) {
        char d[40];
        snprintf(text, sizeof text, "flap angle delta = %s rad is beyond the supported range", afc_repr(s->delta, d));
        return bad(msg, text);
    }
    if (s->has_phi_prev && !(s->last_dt > 0)) {
        char d[40];
        snprintf(text, sizeof text, "last_dt = %s must be > 0 after a step", afc_repr(s->last_dt, d));
        return bad(msg, text);
    }
    afc_solver_restored_(S);
    return AFC_OK;
}
