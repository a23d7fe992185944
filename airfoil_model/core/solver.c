/* The unsteady Hess-Smith solver with a shed wake panel and a free vortex wake: the stages of
 * the numpy reference (airfoil_model/panel_unsteady.py, whose module docstring states the
 * method) with the same formulas and the same names, and the whole evolving state here.
 *
 * A step works on a copy of the state and replaces the state only when it succeeds, so a
 * failed step (a bad input, a flap beyond its range, a shed panel that does not converge)
 * leaves the solver as it was. Chord frame: x aft, y up [m]; inertial frame fixed in the air.
 */
#include "solver.h"
#include "fastmath.h"

static inline long imax(long a, long b) { return a > b ? a : b; }

/* The kink test of the inputs (panel_unsteady.KINK, RATE_MEMORY, SIGNIFICANT). */
#define KINK 0.5
#define RATE_MEMORY 0.98
#define SIGNIFICANT 1e-4
#define DEGREES(rad) ((rad) * (180.0 / AFC_PI))
#define MAX_CACHE_BYTES (512.0 * 1024 * 1024)  /* bodies kept beyond cache_size are not kept */

struct afc_solver {
    afc_solver_config cfg;
    afc_airfoil base;
    long n, m;  /* panels; the midpoints of every panel level */
    double pivot, core, neg_inv_core2, core4;
    afc_state s, next;  /* the state; the step's working copy */
    afc_body **cache;   /* most recently used last */
    long cache_len, cache_cap;
    double *ws;         /* the workspace of a step */
    long ws_cap;
    int has_last;
    afc_step_result last;
    double *cp;         /* of the last result */
};

/* ------------------------------------------------------------------ state */
static size_t state_block(long m) { return (size_t)(4 * m); }  /* phi, phi_prev, mid (x, y) */

static void state_arrays(afc_state *s, double *block)
{
    s->phi = block, s->phi_prev = block + s->m, s->mid = block + 2 * s->m;
}

afc_status afc_state_alloc(afc_state *s, long n, long m, long levels, afc_message *msg)
{
    memset(s, 0, sizeof *s);
    s->n = n, s->m = m, s->levels = levels;
    double *block = calloc(state_block(m), sizeof(double));
    if (!block)
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the solver's state");
    state_arrays(s, block);
    return AFC_OK;
}

void afc_state_free(afc_state *s)
{
    free(s->phi);
    afc_wake_free(&s->wake);
    afc_gust_free(&s->gust);
    memset(s, 0, sizeof *s);
}

/* The state of a new start (panel_unsteady._State()): arrays kept, values cleared. */
void afc_state_clear(afc_state *s)
{
    double *block = s->phi;
    const long n = s->n, m = s->m, levels = s->levels;
    afc_wake wake = s->wake;
    afc_gust gust = s->gust;
    memset(s, 0, sizeof *s);
    s->n = n, s->m = m, s->levels = levels;
    state_arrays(s, block);
    memset(block, 0, state_block(m) * sizeof(double));
    s->wake = wake, s->wake.k = 0;
    s->gust = gust, s->gust.m = 0, s->gust.before = 0.0;
}

int afc_state_copy(afc_state *dst, const afc_state *src)
{
    if (!afc_wake_copy(&dst->wake, &src->wake) || !afc_gust_copy(&dst->gust, &src->gust))
        return 0;
    double *block = dst->phi;
    afc_wake wake = dst->wake;
    afc_gust gust = dst->gust;
    *dst = *src;
    state_arrays(dst, block);
    memcpy(block, src->phi, state_block(src->m) * sizeof(double));
    dst->wake = wake, dst->gust = gust;
    return 1;
}

/* ----------------------------------------------------------------- config */
void afc_solver_config_default(afc_solver_config *c)
{
    c->hinge_x = 0.75, c->x_ref = 0.25, c->chord = 1.0, c->rho = 1.225;
    c->impulsive = 0, c->free_wake = 1, c->core_radius = 0.02, c->vatistas = 0;
    c->tol = 1e-9, c->max_iter = 50;
    c->merge = 1, c->merge_near = 4.0, c->merge_spacing = 0.25, c->merge_power = 1.5, c->merge_far = 60.0;
    c->merge_every = 10, c->cache_size = 32, c->extrapolated = 1;
}

static afc_status check_config(const afc_solver_config *c, afc_message *msg)
{
    char r[40];
    const char *names[] = {"chord", "rho", "core_radius", "tol"};
    const double values[] = {c->chord, c->rho, c->core_radius, c->tol};
    for (int i = 0; i < 4; i++)
        if (!(isfinite(values[i]) && values[i] > 0))
            return afc_fail(msg, AFC_ERROR, "UnsteadyPanelSolver %s = %s must be finite and > 0", names[i],
                            afc_repr(values[i], r));
    if (!isfinite(c->x_ref))
        return afc_fail(msg, AFC_ERROR, "UnsteadyPanelSolver x_ref = %s must be finite", afc_repr(c->x_ref, r));
    if (c->max_iter < 1)
        return afc_fail(msg, AFC_ERROR, "max_iter = %ld must be >= 1", c->max_iter);
    const char *mnames[] = {"near", "spacing", "power", "far"};
    const double mvalues[] = {c->merge_near, c->merge_spacing, c->merge_power, c->merge_far};
    for (int i = 0; i < 4; i++)
        if (!(isfinite(mvalues[i]) && mvalues[i] > 0))
            return afc_fail(msg, AFC_ERROR, "wake merge setting %s = %s must be finite and > 0", mnames[i],
                            afc_repr(mvalues[i], r));
    if (c->merge_every < 1)
        return afc_fail(msg, AFC_ERROR, "wake merge setting every = %ld must be >= 1", c->merge_every);
    if (c->cache_size < 1)
        return afc_fail(msg, AFC_ERROR, "cache_size = %ld must be >= 1", c->cache_size);
    return AFC_OK;
}

afc_status afc_solver_new(const afc_solver_config *config, const afc_airfoil *airfoil, afc_solver **out,
                          afc_message *msg)
{
    *out = NULL;
    afc_status st = check_config(config, msg);
    if (st)
        return st;
    if (airfoil->n < 5)
        return afc_fail(msg, AFC_ERROR, "UnsteadyPanelSolver needs an Airfoil of 5 nodes or more, got %ld", airfoil->n);
    afc_solver *S = calloc(1, sizeof *S);
    if (!S)
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the solver");
    S->cfg = *config;
    S->n = airfoil->n - 1;
    S->base.n = airfoil->n;
    S->base.x = malloc((size_t)airfoil->n * sizeof(double));
    S->base.y = malloc((size_t)airfoil->n * sizeof(double));
    snprintf(S->base.name, sizeof S->base.name, "%s", airfoil->name);
    S->cp = malloc((size_t)S->n * sizeof(double));
    long sizes[AFC_LEVELS], levels = afc_body_level_sizes(airfoil->x, airfoil->y, airfoil->n, config->extrapolated,
                                                          sizes), m = 0;
    for (long k = 0; k < levels; k++)
        m += sizes[k];
    S->m = m;
    if (!levels || !S->base.x || !S->base.y || !S->cp || afc_state_alloc(&S->s, S->n, m, levels, msg) ||
        afc_state_alloc(&S->next, S->n, m, levels, msg)) {
        afc_solver_free(S);
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the solver");
    }
    memcpy(S->base.x, airfoil->x, (size_t)airfoil->n * sizeof(double));
    memcpy(S->base.y, airfoil->y, (size_t)airfoil->n * sizeof(double));
    S->pivot = config->x_ref * config->chord;
    S->core = config->core_radius * config->chord;
    S->neg_inv_core2 = -1.0 / (S->core * S->core);
    S->core4 = pow(S->core, 4.0);
    *out = S;
    return AFC_OK;
}

void afc_solver_free(afc_solver *S)
{
    if (!S)
        return;
    for (long i = 0; i < S->cache_len; i++)
        afc_body_free(S->cache[i]);
    free(S->cache);
    afc_airfoil_free(&S->base);
    afc_state_free(&S->s);
    afc_state_free(&S->next);
    free(S->ws);
    free(S->cp);
    free(S);
}

/* ------------------------------------------------------------- the bodies */
/* The body at flap angle delta (FlapCache: made once, least recently used dropped first). */
static afc_status body_at(afc_solver *S, double delta, afc_body **out, afc_message *msg)
{
    for (long i = S->cache_len - 1; i >= 0; i--) {
        if (S->cache[i]->delta == delta) {  /* -0.0 and 0.0 are one angle */
            afc_body *b = S->cache[i];
            memmove(S->cache + i, S->cache + i + 1, (size_t)(S->cache_len - 1 - i) * sizeof(afc_body *));
            S->cache[S->cache_len - 1] = b;
            *out = b;
            return AFC_OK;
        }
    }
    const long nodes = S->base.n;
    double *x = malloc((size_t)(2 * nodes) * sizeof(double));
    if (!x)
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for a flap angle's geometry");
    afc_status st = delta == 0.0 ? AFC_OK : afc_airfoil_deflect(&S->base, S->cfg.hinge_x, delta, x, x + nodes, msg);
    if (delta == 0.0) {
        memcpy(x, S->base.x, (size_t)nodes * sizeof(double));
        memcpy(x + nodes, S->base.y, (size_t)nodes * sizeof(double));
    }
    afc_body *b = NULL;
    if (!st)
        st = afc_body_new(x, x + nodes, nodes, S->cfg.chord, delta, S->base.name, S->cfg.extrapolated, &b, msg);
    free(x);
    if (st)
        return st;
    long m = 0;
    for (long k = 0; k < b->n_levels; k++)
        m += b->level[k]->n;
    if (m != S->m) {  /* the state holds the levels' midpoints: the flap must not change their counts */
        afc_body_free(b);
        return afc_fail(msg, AFC_ERROR, "%s: the flap angle %g deg changes the panel levels' sizes (%ld midpoints, "
                        "not %ld)", S->base.name, DEGREES(delta), m, S->m);
    }
    double bytes = 0.0;
    for (long k = 0; k < b->n_levels; k++)
        bytes += (double)(2 * b->level[k]->n * b->level[k]->n + 40 * b->level[k]->n) * sizeof(double);
    long keep = S->cfg.cache_size;
    if (keep * bytes > MAX_CACHE_BYTES)
        keep = (long)(MAX_CACHE_BYTES / bytes) > 1 ? (long)(MAX_CACHE_BYTES / bytes) : 1;
    while (S->cache_len >= keep) {
        afc_body_free(S->cache[0]);
        memmove(S->cache, S->cache + 1, (size_t)(S->cache_len - 1) * sizeof(afc_body *));
        S->cache_len--;
    }
    if (S->cache_len == S->cache_cap) {
        long cap = S->cache_cap ? 2 * S->cache_cap : 8;
        afc_body **grown = realloc(S->cache, (size_t)cap * sizeof *grown);
        if (!grown) {
            afc_body_free(b);
            return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the flap angles' bodies");
        }
        S->cache = grown, S->cache_cap = cap;
    }
    S->cache[S->cache_len++] = b;
    *out = b;
    return AFC_OK;
}

/* ----------------------------------------------------- frames (frames.py) */
typedef struct {
    double x0, y0, theta, c, s;
} frame;

static frame make_frame(double x0, double y0, double theta)
{
    return (frame){x0, y0, theta, cos(theta), sin(theta)};
}

static void to_inertial(const frame *f, double pivot, double x, double y, double *ox, double *oy)
{
    const double dx = x - pivot;
    *ox = f->x0 + f->c * dx + f->s * y;
    *oy = f->y0 - f->s * dx + f->c * y;
}

static void inertial_velocity(double u, double w, double theta, double *vx, double *vy)
{
    const double c = cos(theta), s = sin(theta);
    *vx = -u * c - w * s;
    *vy = u * s - w * c;
}

/* ---------------------------------------------------------- the workspace */
enum { WS_KU, WS_KV, WS_KT, WS_WT, WS_B0, WS_SN, WS_ST, WS_MS, WS_Q0, WS_Q1, WS_PU, WS_PV, WS_SIGMA, WS_QT,
       WS_PHI, WS_GB, WS_ZY, WS_GU, WS_GV, WS_SCRATCH, WS_ROWS = WS_SCRATCH + 6 };  /* rows of n + 1 */
/* the rows of each coarser panel level (the given panels' are WS_KU ... WS_GV) */
enum { L_KU, L_KV, L_KT, L_WT, L_B0, L_SN, L_ST, L_MS, L_PU, L_PV, L_SIGMA, L_QT, L_GB, L_ZY, L_GU, L_GV, L_PHI,
       L_ROWS };

typedef struct {
    double *row[WS_ROWS];  /* n + 1 each; from WS_SCRATCH on, the panel loops' scratch */
    double *lrow[AFC_LEVELS - 1][L_ROWS];  /* n + 1 each */
    double *wcx, *wcy, *wu, *wv, *gs;  /* k + 1 each */
} workspace;

/* One panel level of a step: its body, weight, the offset of its midpoints in the state's mid
   block, its rows, and the terms of its Kutta condition (_kutta_levels: Q = a + gamma_w c + gamma b,
   Phi_N - Phi_1 = phi_a + gamma_w phi_c + gamma phi_b). */
typedef struct {
    const afc_body *b;
    double w;
    long off;
    double *ku, *kv, *kt, *wt, *b0, *s_n, *s_t, *ms, *pu, *pv, *sigma, *qt, *g_b, *zy, *gu, *gv, *phi;
    double dvp2, rest, kt_wt_ends[2], w_wt, a[2], bb[2], c[2], phi_a, phi_b, phi_c, gamma;
} level_t;

static void levels_of(const afc_body *b, workspace *w, level_t *lv)
{
    long off = 0;
    for (long k = 0; k < b->n_levels; k++) {
        level_t *l = lv + k;
        memset(l, 0, sizeof *l);
        l->b = b->level[k], l->w = b->weight[k], l->off = off;
        off += l->b->n;
        if (k == 0) {
            double **r = w->row;
            l->ku = r[WS_KU], l->kv = r[WS_KV], l->kt = r[WS_KT], l->wt = r[WS_WT], l->b0 = r[WS_B0];
            l->s_n = r[WS_SN], l->s_t = r[WS_ST], l->ms = r[WS_MS], l->pu = r[WS_PU], l->pv = r[WS_PV];
            l->sigma = r[WS_SIGMA], l->qt = r[WS_QT], l->g_b = r[WS_GB], l->zy = r[WS_ZY], l->gu = r[WS_GU];
            l->gv = r[WS_GV], l->phi = r[WS_PHI];
        } else {
            double **r = w->lrow[k - 1];
            l->ku = r[L_KU], l->kv = r[L_KV], l->kt = r[L_KT], l->wt = r[L_WT], l->b0 = r[L_B0];
            l->s_n = r[L_SN], l->s_t = r[L_ST], l->ms = r[L_MS], l->pu = r[L_PU], l->pv = r[L_PV];
            l->sigma = r[L_SIGMA], l->qt = r[L_QT], l->g_b = r[L_GB], l->zy = r[L_ZY], l->gu = r[L_GU];
            l->gv = r[L_GV], l->phi = r[L_PHI];
        }
    }
}

/* The bound circulation of the levels' vortex strengths (_bound_circulation). */
static double bound_circulation(const level_t *lv, long levels)
{
    if (levels == 1)
        return lv[0].gamma * lv[0].b->circ;
    double g = 0.0;
    for (long k = 0; k < levels; k++)
        g += lv[k].w * lv[k].b->circ * lv[k].gamma;
    return g;
}

static afc_status reserve_workspace(afc_solver *S, long k, workspace *w, afc_message *msg)
{
    const long n = S->n, need = (WS_ROWS + (AFC_LEVELS - 1) * L_ROWS) * (n + 1) + 5 * (k + 1);
    if (need > S->ws_cap) {
        long cap = 2 * need;
        double *grown = realloc(S->ws, (size_t)cap * sizeof(double));
        if (!grown)
            return afc_fail(msg, AFC_NO_MEMORY, "out of memory for a step of %ld vortices", k);
        S->ws = grown, S->ws_cap = cap;
    }
    for (int r = 0; r < WS_ROWS; r++)
        w->row[r] = S->ws + r * (n + 1);
    double *p = S->ws + WS_ROWS * (n + 1);
    for (int l = 0; l < AFC_LEVELS - 1; l++)
        for (int r = 0; r < L_ROWS; r++)
            w->lrow[l][r] = p, p += n + 1;
    w->wcx = p, w->wcy = p + (k + 1), w->wu = p + 2 * (k + 1), w->wv = p + 3 * (k + 1), w->gs = p + 4 * (k + 1);
    return AFC_OK;
}

/* ---------------------------------------------------------- input checks */
static afc_status check_inputs(const afc_kinematics *k, afc_message *msg)
{
    const char *names[6] = {"u", "w", "q", "theta", "delta", "w_gust"};
    const double v[6] = {k->u, k->w, k->q, k->theta, k->delta, k->w_gust};
    char r[40];
    for (int i = 0; i < 6; i++)
        if (!isfinite(v[i]))
            return afc_fail(msg, AFC_ERROR, "input %s = %s is not finite", names[i], afc_repr(v[i], r));
    return AFC_OK;
}

/* ------------------------------------------------- loads (unsteady_loads.py) */
/* pressure_loads: cp and the pressure's cl, cd, cm about the reference point */
static void pressure_loads(const afc_body *b, double chord, double pivot, double u, double w, const double *qt,
                           const double *ku, const double *kv, const double *dphi, double *cp, double out[3])
{
    const long n = b->n;
    const double v2 = u * u + w * w;
    double fx = 0.0, fy = 0.0, m_ccw = 0.0;
    for (long i = 0; i < n; i++) {
        cp[i] = (ku[i] * ku[i] + kv[i] * kv[i] - qt[i] * qt[i] - 2.0 * dphi[i]) / v2;
        const double fl = -cp[i] * b->length[i] / chord;
        fx += fl * b->nx[i];
        fy += fl * b->ny[i];
        m_ccw += (b->xm[i] - pivot) / chord * (fl * b->ny[i]) - b->ym[i] / chord * (fl * b->nx[i]);
    }
    const double alpha = atan2(w, u), ca = cos(alpha), sa = sin(alpha);
    out[0] = -fx * sa + fy * ca;
    out[1] = fx * ca + fy * sa;
    out[2] = -m_ccw;
}

/* _pressure: the pressure's cl, cd, cm, every panel level's weighted, from the levels' surface
   and air velocities and the rate of their potential (in ms; zero: the steady start's, n long),
   and cp on the given panels (into cp; a coarser level's into its b0, free by then). */
static void level_pressure(const level_t *lv, long levels, double chord, double pivot, double u, double w,
                           const double *zero, double *cp, double out[3])
{
    out[0] = out[1] = out[2] = 0.0;
    for (long l = 0; l < levels; l++) {
        const level_t *L = lv + l;
        double p[3];
        pressure_loads(L->b, chord, pivot, u, w, L->qt, L->ku, L->kv, zero ? zero : L->ms, l ? L->b0 : cp, p);
        for (int k = 0; k < 3; k++)
            out[k] = out[k] + L->w * p[k];
    }
}

/* far_field_coefficients: cl, cd, cm of a force (inertial, per unit density) and a moment */
static void far_field_coefficients(double f_re, double f_im, double moment, double theta, double alpha, double speed,
                                   double chord, double out[3])
{
    const double c = cos(theta), sn = sin(theta);
    const double fcx = c * f_re - sn * f_im, fcy = sn * f_re + c * f_im;
    const double ca = cos(alpha), sa = sin(alpha), q = 0.5 * speed * speed * chord;
    out[0] = (-fcx * sa + fcy * ca) / q;
    out[1] = (fcx * ca + fcy * sa) / q;
    out[2] = -moment / (q * chord);
}

/* Impulses.body_about: the body's (Pi, B) of a stored instant about o */
static void body_about(const afc_impulses *h, double o_re, double o_im, double *pi_re, double *pi_im, double *b)
{
    const double r_re = h->a_re - o_re, r_im = h->a_im - o_im;
    *pi_re = h->pi_re + (h->qg_re * r_re - h->qg_im * r_im);
    *pi_im = h->pi_im + (h->qg_re * r_im + h->qg_im * r_re);
    *b = h->b_body + (r_re * h->pb_im + -r_im * h->pb_re);  /* Im(conj(r) p_body) */
}

/* WakeChange.about */
static afc_wake_change change_about(const afc_wake_change *w, double o_re, double o_im)
{
    const double r_re = w->a_re - o_re, r_im = w->a_im - o_im;
    afc_wake_change c;
    c.a_re = o_re, c.a_im = o_im;
    c.db = w->db + (r_re * w->ds_re - -r_im * w->ds_im) + 0.5 * (r_re * r_re + r_im * r_im) * w->dg;
    c.ds_re = w->ds_re + w->dg * r_re, c.ds_im = w->ds_im + w->dg * r_im;
    c.dg = w->dg;
    return c;
}

/* Impulses.moment_correction for the reference point's velocity v_a */
static double moment_correction(const afc_impulses *imp, double va_re, double va_im)
{
    const double gamma = imp->qg_im + imp->g_wake;
    const double d_re = imp->pi_re - imp->pb_re, d_im = imp->pi_im - imp->pb_im;
    return -(va_re * d_im - va_im * d_re) + imp->qg_re * gamma / (2.0 * AFC_PI);
}

/* ------------------------------------------------------------- the stages */
/* _motion_step: whether the inputs continue the last steps smoothly, their rates, the change of
   those per second and the rate scale */
static int motion_step(const afc_state *s, const double now[6], double dt, double chord, double rate[6],
                       double accel[6], double scale[6], int *has_rate, int *has_accel)
{
    *has_rate = *has_accel = 0;
    if (!s->has_motion) {
        memcpy(scale, s->rate_scale, 6 * sizeof(double));
        return 0;
    }
    for (int i = 0; i < 6; i++) {
        rate[i] = (now[i] - s->motion[i]) / dt;
        const double r = fabs(rate[i]), c = RATE_MEMORY * s->rate_scale[i];
        scale[i] = r >= c ? r : c;
    }
    *has_rate = 1;
    if (!s->has_rate)
        return 0;
    *has_accel = 1;
    const double speed = afc_py_hypot(now[0], now[1]);
    const double significant[6] = {speed, speed, speed / chord, 1.0, 1.0, speed};
    int smooth = 1;
    for (int i = 0; i < 6; i++) {
        accel[i] = (rate[i] - s->motion_rate[i]) / dt;
        if (smooth) {
            const double before = s->has_accel ? s->motion_accel[i] : 0.0;
            const double c1 = fabs(rate[i] - s->motion_rate[i]), c2 = fabs(accel[i] - before) * dt;
            const double change = c2 < c1 ? c2 : c1;
            smooth = !(change > KINK * scale[i] && change > SIGNIFICANT * significant[i] / dt);
        }
    }
    return smooth;
}

/* What the last shed panel becomes in a step (_Release). */
typedef struct {
    double a_re, a_im;
    int kind;                    /* 0 nothing shed, 1 a vortex, 2 circulation kept pending */
    double vortex[5];            /* x, y, g, u, v */
    double db, ds_re, ds_im;     /* the vortex's change of the impulses */
    double pend_g, pend_x, pend_y;
    int merge;
    long merge_first;
    double merge_te[2];
} release_t;

/* _release: a point vortex at the shed panel's midpoint moved over dt with its velocity (free
   wake), or circulation kept pending; and whether the far wake merges in this step. */
static afc_status release(afc_solver *S, afc_state *s, double dt, release_t *r, afc_message *msg)
{
    memset(r, 0, sizeof *r);
    r->a_re = s->x_ref[0], r->a_im = s->x_ref[1];
    long count = s->wake.k;
    if (s->has_shed) {
        s->has_shed = 0;
        const double g = s->shed_gamma, mx = s->shed_mid[0], my = s->shed_mid[1];
        double scale = fmax(fmax(fabs(s->gamma_total), fabs(s->gamma_bound)), 1e-300);
        if (fabs(g) <= 1e-13 * scale) {  /* not worth a vortex: kept in the books, shed with the next */
            s->pending += g;
            r->kind = 2, r->pend_g = -g, r->pend_x = mx, r->pend_y = my;
        } else {
            const double u = s->shed_vel[0], v = s->shed_vel[1];
            const double dx = S->cfg.free_wake ? dt * u : 0.0, dy = S->cfg.free_wake ? dt * v : 0.0;
            r->kind = 1;
            r->vortex[0] = mx + dx, r->vortex[1] = my + dy, r->vortex[2] = g, r->vortex[3] = u, r->vortex[4] = v;
            r->db = g * (dx * (mx - r->a_re) + dy * (my - r->a_im) + 0.5 * (dx * dx + dy * dy));
            r->ds_re = g * dx, r->ds_im = g * dy;
            count += 1;
        }
    }
    r->merge_first = s->merges % 2;
    if (S->cfg.merge && s->steps % S->cfg.merge_every == 0 && count > 1) {
        afc_body *old;
        afc_status st = body_at(S, s->delta, &old, msg);
        if (st)
            return st;
        const frame f = make_frame(s->x_ref[0], s->x_ref[1], s->theta);
        to_inertial(&f, S->pivot, old->te_x, old->te_y, &r->merge_te[0], &r->merge_te[1]);
        r->merge = 1;
        s->merges += 1;
    }
    return AFC_OK;
}

/* _advance_wake: every free vortex moved over dt, the vortex released, the far wake merged; how
   that changed the free vorticity about the step's start (change). */
static afc_status advance_wake(afc_solver *S, afc_state *s, double dt, const release_t *r, afc_wake_change *change,
                               afc_message *msg)
{
    double moved[3] = {0.0, 0.0, 0.0};
    if (S->cfg.free_wake && s->wake.k)
        afc_wake_advance(&s->wake, dt, r->a_re, r->a_im, moved);
    *change = (afc_wake_change){r->a_re, r->a_im, moved[0], moved[1], moved[2], 0.0};
    if (r->kind == 1) {
        if (!afc_wake_append(&s->wake, r->vortex[0], r->vortex[1], r->vortex[2], r->vortex[3], r->vortex[4]))
            return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the wake");
        change->db = change->db + r->db;
        change->ds_re = change->ds_re + r->ds_re, change->ds_im = change->ds_im + r->ds_im;
    } else if (r->kind == 2) {  /* WakeChange.with_vortex */
        const double zx = r->pend_x - r->a_re, zy = r->pend_y - r->a_im, g = r->pend_g;
        change->db = change->db + 0.5 * g * (zx * zx + zy * zy);
        change->ds_re = change->ds_re + g * zx, change->ds_im = change->ds_im + g * zy, change->dg = change->dg + g;
    }
    /* Merging is a modelling step, not a motion of the air: no change of the impulses. */
    if (r->merge && s->wake.k > 1) {
        const double set[7] = {r->merge_te[0], r->merge_te[1], S->cfg.chord, S->cfg.merge_near,
                               S->cfg.merge_spacing, S->cfg.merge_power, S->cfg.merge_far};
        afc_wake_merge(&s->wake, set, r->merge_first);
    }
    return AFC_OK;
}

/* _move: the reference point at t + dt (trapezoidal rule on its inertial velocity). */
static frame move(afc_state *s, double dt, const afc_kinematics *k)
{
    double vx_new, vy_new;
    inertial_velocity(k->u, k->w, k->theta, &vx_new, &vy_new);
    const double half = 0.5 * dt;
    s->x_ref[0] = s->x_ref[0] + half * (s->v_ref[0] + vx_new);
    s->x_ref[1] = s->x_ref[1] + half * (s->v_ref[1] + vy_new);
    s->v_ref[0] = vx_new, s->v_ref[1] = vy_new, s->theta = k->theta;
    return make_frame(s->x_ref[0], s->x_ref[1], k->theta);
}

/* _first_guess: the shed panel's length [m] and angle [rad] to start the iterations from. */
static void first_guess(const afc_solver *S, afc_state *s, const afc_body *b, double dt, const afc_kinematics *k,
                        double *length, double *ang)
{
    if (s->steps == 0 && S->cfg.impulsive) {  /* the trailing edge's own motion */
        const double kx = k->u - k->q * b->te_y, ky = k->w + k->q * (b->te_x - S->pivot);
        s->shed_len = afc_py_hypot(kx, ky), s->shed_ang = atan2(ky, kx);
    }
    if (s->has_shed_hist) {
        *length = (2.0 * s->shed_len - s->shed_hist[0]) * dt;
        *ang = 2.0 * s->shed_ang - s->shed_hist[1];
        return;
    }
    *length = s->shed_len * dt, *ang = s->shed_ang;
}

/* The velocity at (px, py) from the unit clockwise vortex panel te -> e (pc, ps: its direction
   cosines / 2 pi; influence.vortex_panel_at_points). */
static void vortex_panel_at(double px, double py, double x0, double y0, double x1, double y1, double pc, double ps,
                            double *u, double *v)
{
    const double dx1 = x0 - px, dy1 = y0 - py, dx2 = x1 - px, dy2 = y1 - py;
    const double beta = afc_atan2(dx1 * dy2 - dy1 * dx2, dx1 * dx2 + dy1 * dy2);
    const double log_ratio = 0.5 * afc_log((dx1 * dx1 + dy1 * dy1) / (dx2 * dx2 + dy2 * dy2));
    *u = log_ratio * ps + beta * pc;
    *v = beta * ps - log_ratio * pc;
}

/* The same at m points (px, py) into u, v; scratch: 2 m doubles. */
static void vortex_panel_at_points(const double *px, const double *py, long m, double x0, double y0, double x1,
                                   double y1, double pc, double ps, double *u, double *v, double *scratch)
{
    double *cross = scratch, *ratio = scratch + m;
    for (long i = 0; i < m; i++) {
        const double dx1 = x0 - px[i], dy1 = y0 - py[i], dx2 = x1 - px[i], dy2 = y1 - py[i];
        cross[i] = dx1 * dy2 - dy1 * dx2;
        u[i] = dx1 * dx2 + dy1 * dy2;
        ratio[i] = (dx1 * dx1 + dy1 * dy1) / (dx2 * dx2 + dy2 * dy2);
    }
    afc_atan2_n(cross, u, cross, m);
    afc_log_n(ratio, ratio, m);
    for (long i = 0; i < m; i++) {
        const double beta = cross[i], log_ratio = 0.5 * ratio[i];
        u[i] = log_ratio * ps + beta * pc;
        v[i] = beta * ps - log_ratio * pc;
    }
}

/* _kutta_root: gamma from the unsteady Kutta condition (0 when there is no real root). */
static int kutta_root(const double a[2], const double bb[2], double phi_a, double phi_b, double c_now, double rest,
                      double dvp2, double *gamma, double *disc_out)
{
    const double qa = bb[1] * bb[1] - bb[0] * bb[0];
    const double qb = 2.0 * (a[1] * bb[1] - a[0] * bb[0]) + 2.0 * c_now * phi_b;
    const double qc = a[1] * a[1] - a[0] * a[0] + 2.0 * (c_now * phi_a + rest) - dvp2;
    const double lin = -(a[0] + a[1]) / (bb[0] + bb[1]);
    const double big = fmax(fmax(fabs(qb * lin), fabs(qc)), 1e-300);
    if (fabs(qa * lin * lin) <= 1e-12 * big) {
        *gamma = -qc / qb;
        return 1;
    }
    const double disc = qb * qb - 4.0 * qa * qc;
    *disc_out = disc;
    if (disc < 0.0)
        return 0;
    const double qq = -0.5 * (qb + copysign(sqrt(disc), qb));
    const double r0 = qq / qa, r1 = qq != 0.0 ? qc / qq : -qb / qa;
    *gamma = fabs(r1 - lin) < fabs(r0 - lin) ? r1 : r0;
    return 1;
}

/* The shed panel and the body's strengths that go with it (_Shed). */
typedef struct {
    double length, angle, ex, ey, mx, my, gamma, g_shed, gamma_w, pc, ps;
    long iterations;
} shed_t;

/* One panel level's part of the body's impulses (_impulses), weighted into acc (pi, q_gamma,
   b_body, p_body: re, im, re, im, b, re, im), and its equivalent sheet g_b with the inertial heights
   of the midpoints above the reference point zy (what a gust moves through). */
static void level_impulses(const afc_solver *S, const afc_state *s, const level_t *l, const frame *f, double q,
                           double acc[7])
{
    const afc_body *b = l->b;
    const long n = b->n;
    const double *qt = l->qt, *sigma = l->sigma, gamma = l->gamma;
    double *g_b = l->g_b, *zy = l->zy;
    const double pivot = S->pivot, cth = f->c, sth = f->s;
    const double omega = -q, area = b->area;
    const double zc_re = cth * (b->xc - pivot) + sth * b->yc, zc_im = -sth * (b->xc - pivot) + cth * b->yc;
    const double va_re = s->v_ref[0], va_im = s->v_ref[1];
    double g_sum = 0.0;
    for (long i = 0; i < n; i++) {
        g_b[i] = qt[i] * b->length[i];
        g_sum += g_b[i];
    }
    const double circulation = gamma * b->circ, g_int = 2.0 * q * area;
    const double spread = (circulation - g_sum - g_int) / b->perimeter;
    double b_sum = 0.0, pzx = 0.0, pzy = 0.0, dzx = 0.0, dzy = 0.0, lzx = 0.0, lzy = 0.0, q_sum = 0.0;
    for (long i = 0; i < n; i++) {
        const double li = b->length[i], zxi = cth * (b->xm[i] - pivot) + sth * b->ym[i];
        const double zyi = -sth * (b->xm[i] - pivot) + cth * b->ym[i];
        const double vi = b->shape ? b->shape[i] * li : li;  /* the vortex sheet's circulation per unit gamma */
        g_b[i] += spread * li;
        zy[i] = zyi;
        b_sum += g_b[i] * (zxi * zxi + zyi * zyi + li * li / 12.0);
        pzx += g_b[i] * zxi, pzy += g_b[i] * zyi;
        dzx += sigma[i] * li * zxi, dzy += sigma[i] * li * zyi;
        lzx += vi * zxi, lzy += vi * zyi;
        q_sum += sigma[i] * li;
    }
    const double zc2 = hypot(zc_re, zc_im);
    const double inertia = b->j_c + area * (zc2 * zc2);
    double b_body = 0.5 * b_sum + q * inertia;
    double pb_re = -(pzy + g_int * zc_im), pb_im = pzx + g_int * zc_re;
    const double db_re = dzx - gamma * lzy, db_im = dzy + gamma * lzx;
    const double mom_re = area * (va_re - omega * zc_im), mom_im = area * (va_im + omega * zc_re);
    b_body -= area * (zc_re * va_im + -zc_im * va_re) + omega * inertia;
    pb_re -= mom_re, pb_im -= mom_im;
    const double w = l->w;
    acc[0] += w * (db_re - mom_re), acc[1] += w * (db_im - mom_im);
    acc[2] += w * q_sum, acc[3] += w * circulation;
    acc[4] += w * b_body;
    acc[5] += w * pb_re, acc[6] += w * pb_im;
}

/* The flow's impulses now (_impulses): the panel levels' (weighted), the wake's and the shed
   panel's (or NULL) as the point vortex it becomes. */
static void impulses(const afc_solver *S, const afc_state *s, const level_t *lv, long levels, const frame *f,
                     const shed_t *shed, double q, afc_impulses *imp)
{
    const double pivot = S->pivot, cth = f->c, sth = f->s;
    double acc[7] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (long k = 0; k < levels; k++)
        level_impulses(S, s, lv + k, f, q, acc);
    double wgx = 0.0, wgy = 0.0, g_wake = 0.0;
    for (long j = 0; j < s->wake.k; j++) {
        wgx += s->wake.g[j] * (s->wake.x[j] - s->x_ref[0]);
        wgy += s->wake.g[j] * (s->wake.y[j] - s->x_ref[1]);
        g_wake += s->wake.g[j];
    }
    double pw_re = -wgy, pw_im = wgx;
    if (shed) {  /* the shed panel as the point vortex it becomes */
        const double zs_re = cth * (shed->mx - pivot) + sth * shed->my, zs_im = -sth * (shed->mx - pivot) + cth * shed->my;
        pw_re = pw_re + -shed->g_shed * zs_im, pw_im = pw_im + shed->g_shed * zs_re;
        g_wake += shed->g_shed;
    }
    *imp = (afc_impulses){s->x_ref[0], s->x_ref[1], acc[0], acc[1], acc[2], acc[3], acc[4], acc[5], acc[6], pw_re,
                          pw_im, g_wake};
}

/* _gust_loads: what the impulses miss in a gust (per unit density): force, moment, and the air's
   velocity at the reference point (upward); the panel levels' sheets and sources weighted, then
   the free vorticity (_free_vorticity). */
static void gust_loads(const afc_solver *S, const afc_state *s, const level_t *lv, long levels, const frame *f,
                       const shed_t *shed, double out[4])
{
    double ax = 0.0, ay = 0.0, am = 0.0;
    for (long k = 0; k < levels; k++) {
        const afc_body *b = lv[k].b;
        const double *g_b = lv[k].g_b, *zy = lv[k].zy, *sigma = lv[k].sigma;
        double sx = 0.0, sy = 0.0, sm = 0.0;
        double x0, y0, x1, y1;
        to_inertial(f, S->pivot, b->x[0], b->y[0], &x0, &y0);
        for (long i = 0; i < b->n; i++) {
            to_inertial(f, S->pivot, b->x[i + 1], b->y[i + 1], &x1, &y1);
            const double wb = afc_gust_mean_over(&s->gust, x0, x1);
            sx += g_b[i] * wb;
            sy += (sigma[i] * b->length[i]) * wb;
            sm += g_b[i] * (wb * zy[i]);
            x0 = x1;
        }
        ax += lv[k].w * -sx, ay += lv[k].w * sy, am += lv[k].w * sm;
    }
    double fx = 0.0, fm = 0.0;
    for (long j = 0; j < s->wake.k; j++) {
        const double wf = afc_gust_at(&s->gust, s->wake.x[j]);
        fx += s->wake.g[j] * wf;
        fm += s->wake.g[j] * (wf * (s->wake.y[j] - s->x_ref[1]));
    }
    if (shed) {
        const double zs_re = f->c * (shed->mx - S->pivot) + f->s * shed->my;
        const double zs_im = -f->s * (shed->mx - S->pivot) + f->c * shed->my;
        const double wf = afc_gust_at(&s->gust, f->x0 + zs_re);
        fx += shed->g_shed * wf;
        fm += shed->g_shed * (wf * zs_im);
    }
    out[0] = ax - fx, out[1] = ay, out[2] = am + fm, out[3] = afc_gust_at(&s->gust, s->x_ref[0]);
}

/* _far_field: cl, cd, cm from the rates of the impulses (d_pi, d_b) and the gust's terms */
static void far_field(const afc_solver *S, const afc_state *s, const afc_impulses *imp, double dpi_re, double dpi_im,
                      double d_b, const double gust[4], double alpha, double speed, double out[3])
{
    const double f_re = -dpi_re + gust[0], f_im = -dpi_im + gust[1];
    const double moment = -d_b + moment_correction(imp, s->v_ref[0] - 0.0, s->v_ref[1] - gust[3]) + gust[2];
    far_field_coefficients(f_re, f_im, moment, s->theta, alpha, speed, S->cfg.chord, out);
}

/* The gust's mean over each panel in chord-frame components (_gust_on_panels). */
static void gust_on_panels(const afc_solver *S, const afc_state *s, const afc_body *b, const frame *f, double *gu,
                           double *gv)
{
    double x0, y0, x1, y1;
    to_inertial(f, S->pivot, b->x[0], b->y[0], &x0, &y0);
    for (long i = 0; i < b->n; i++) {
        to_inertial(f, S->pivot, b->x[i + 1], b->y[i + 1], &x1, &y1);
        const double wg = afc_gust_mean_over(&s->gust, x0, x1);
        gu[i] = -sin(f->theta) * wg, gv[i] = cos(f->theta) * wg;
        x0 = x1;
    }
}

/* UnsteadyBody.potential: the perturbation potential at the midpoints from its tangential
   velocity g along the surface and the leading edge's, integrated along the ray (ray_int). */
static void potential(const afc_body *b, const double *g, double ray_int, double chord, double *phi)
{
    const long n = b->n;
    double seg_sum = 0.0;
    phi[0] = 0.0;
    for (long i = 1; i < n; i++) {
        seg_sum += 0.5 * (g[i - 1] + g[i]) * b->ell[i - 1];
        phi[i] = seg_sum;
    }
    const long le = b->le >= 1 && b->le <= n ? b->le - 1 : n - 1;  /* the panel before the node */
    const double phi_le_rel = phi[le] + 0.5 * g[le] * b->length[le];
    const double phi_le = 0.5 * chord * ray_int;
    for (long i = 0; i < n; i++)
        phi[i] = phi[i] - phi_le_rel + phi_le;
}

/* ------------------------------------------------------------- the steady start */
/* The state's midpoints of every panel level: those of the body b. */
static void keep_midpoints(afc_state *s, const afc_body *b)
{
    long off = 0;
    for (long k = 0; k < b->n_levels; k++) {
        const afc_body *l = b->level[k];
        memcpy(s->mid + off, l->xm, (size_t)l->n * sizeof(double));
        memcpy(s->mid + s->m + off, l->ym, (size_t)l->n * sizeof(double));
        off += l->n;
    }
    s->mid_delta = b->delta;
}

afc_status afc_solver_initialize(afc_solver *S, const afc_kinematics *k, afc_step_result *res, int *has_result,
                                 afc_message *msg)
{
    afc_status st = check_inputs(k, msg);
    if (st)
        return st;
    afc_body *b;
    if ((st = body_at(S, k->delta, &b, msg)))
        return st;
    afc_state *s = &S->next;  /* built aside: a failed start leaves the solver as it was */
    afc_state_clear(s);
    const long n = S->n, levels = b->n_levels;
    s->theta = k->theta;
    inertial_velocity(k->u, k->w, k->theta, &s->v_ref[0], &s->v_ref[1]);
    s->delta = k->delta;
    keep_midpoints(s, b);
    s->started = 1;
    frame f = make_frame(0.0, 0.0, s->theta);
    double le_x, le_y;
    to_inertial(&f, S->pivot, b->x[b->le], b->y[b->le], &le_x, &le_y);
    afc_gust_uniform(&s->gust, le_x, k->w_gust);
    if (k->w_gust != 0.0 && s->gust.m == 0)
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the gust");
    *has_result = 0;
    if (S->cfg.impulsive) {  /* the fluid starts with the first step */
        s->n_impulses = 1;
        s->impulses[0] = (afc_impulses){s->x_ref[0], s->x_ref[1], 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
        S->has_last = 0;
        afc_state t = S->s;  /* the state built aside becomes the solver's */
        S->s = S->next, S->next = t;
        return AFC_OK;
    }
    workspace w;
    if ((st = reserve_workspace(S, 0, &w, msg)))
        return st;
    level_t lv[AFC_LEVELS];
    levels_of(b, &w, lv);
    const double motion[6] = {k->u, k->w, k->q, k->theta, k->delta, k->w_gust};
    memcpy(s->motion, motion, sizeof motion);
    s->has_motion = s->has_rate = s->has_accel = 1;
    memset(s->motion_rate, 0, sizeof s->motion_rate);
    memset(s->motion_accel, 0, sizeof s->motion_accel);
    s->smooth = 1;
    for (long l = 0; l < levels; l++) {
        const afc_body *bl = lv[l].b;
        const long nl = bl->n;
        double *ku = lv[l].ku, *kv = lv[l].kv, *kt = lv[l].kt, *y = lv[l].b0, *qt = lv[l].qt, *sigma = lv[l].sigma;
        double *rhs = lv[l].s_n, *gu = lv[l].gu, *gv = lv[l].gv;
        if (s->gust.m)
            gust_on_panels(S, s, bl, &f, gu, gv);
        for (long i = 0; i < nl; i++) {
            ku[i] = k->u - k->q * bl->ym[i], kv[i] = k->w + k->q * (bl->xm[i] - S->pivot);
            if (s->gust.m)
                ku[i] = ku[i] + gu[i], kv[i] = kv[i] + gv[i];
            kt[i] = ku[i] * bl->cos_t[i] + kv[i] * bl->sin_t[i];
            rhs[i] = -(ku[i] * bl->nx[i] + kv[i] * bl->ny[i]);
        }
        /* The steady solver's system (kutta_system) by its Schur complement: sigma = A^-1 (r - vn
           gamma), and the Kutta row (a_t[0] + a_t[-1]) sigma + (vt[0] + vt[-1]) gamma = -(kt[0] + kt[-1]). */
        afc_body_solve(bl, rhs, y);
        const double *at0 = bl->a_t, *at1 = bl->a_t + (nl - 1) * nl;
        double c_y = 0.0, c_v = 0.0;
        for (long j = 0; j < nl; j++) {
            c_y += (at0[j] + at1[j]) * y[j];
            c_v += (at0[j] + at1[j]) * bl->minv_vn[j];
        }
        const double gamma = (-(kt[0] + kt[nl - 1]) - c_y) / ((bl->vt[0] + bl->vt[nl - 1]) - c_v);
        for (long i = 0; i < nl; i++)
            sigma[i] = y[i] - gamma * bl->minv_vn[i];
        afc_matvec(bl->a_t, sigma, qt, nl, nl);
        for (long i = 0; i < nl; i++) {
            qt[i] = kt[i] + qt[i] + gamma * bl->vt[i];
            y[i] = qt[i] - kt[i];
        }
        lv[l].gamma = gamma;
        /* the level's potential: its own sheet's induction along its leading-edge ray */
        double ray_int = 0.0;
        for (long r = 0; r < bl->nr; r++) {
            const double ray_u = afc_dot(bl->ray_us + r * nl, sigma, nl) + gamma * bl->ray_vs_sum[r];
            ray_int += AFC_GL_W[r] * (ray_u / (AFC_GL_T[r] * AFC_GL_T[r]));
        }
        potential(bl, y, ray_int, S->cfg.chord, s->phi + lv[l].off);
    }
    const double *qt = lv[0].qt;
    s->gamma_bound = bound_circulation(lv, levels);
    s->gamma_total = s->gamma_bound;
    const double te_u = 0.5 * (qt[0] * b->cos_t[0] + qt[n - 1] * b->cos_t[n - 1]);
    const double te_v = 0.5 * (qt[0] * b->sin_t[0] + qt[n - 1] * b->sin_t[n - 1]);
    s->shed_len = afc_py_hypot(te_u, te_v);  /* speed [m/s]: the first guess is this times dt */
    s->shed_ang = atan2(te_v, te_u);
    /* the loads at t = 0: pressure (no d/dt yet), and the far field of the steady flow */
    double *zero = w.row[WS_PHI], pressure[3], far[3], gust[4] = {0.0, 0.0, 0.0, 0.0};
    memset(zero, 0, (size_t)n * sizeof(double));
    level_pressure(lv, levels, S->cfg.chord, S->pivot, k->u, k->w, zero, S->cp, pressure);
    afc_impulses imp;
    impulses(S, s, lv, levels, &f, NULL, k->q, &imp);
    if (s->gust.m)
        gust_loads(S, s, lv, levels, &f, NULL, gust);
    s->n_impulses = 1;
    s->impulses[0] = imp;
    /* The steady flow turns rigidly with the body (q) about the reference point moving at V_a,
       and keeps its angular impulse about that point. */
    const double va_re = s->v_ref[0], va_im = s->v_ref[1];
    const double A_re = imp.pi_re + imp.pw_re, A_im = imp.pi_im + imp.pw_im;
    const double B_re = imp.qg_re, B_im = imp.qg_im + imp.g_wake;
    const double dpi_re = k->q * A_im + (B_re * va_re - B_im * va_im);
    const double dpi_im = -k->q * A_re + (B_re * va_im + B_im * va_re);
    const double P_re = imp.pb_re + imp.pw_re, P_im = imp.pb_im + imp.pw_im;
    const double d_b = va_re * P_im - va_im * P_re;
    const double alpha = atan2(k->w, k->u), speed = sqrt(k->u * k->u + k->w * k->w);
    far_field(S, s, &imp, dpi_re, dpi_im, d_b, gust, alpha, speed, far);
    *res = (afc_step_result){s->time, far[0], far[1], far[2], pressure[0], pressure[1], pressure[2], alpha, speed,
                             s->gamma_bound, 0.0, 0, 0};
    S->last = *res, S->has_last = 1;
    *has_result = 1;
    afc_state t = S->s;  /* the state built aside becomes the solver's */
    S->s = S->next, S->next = t;
    return AFC_OK;
}

/* ------------------------------------------------------------------ a step */
#define NEWTON_TOL 1e-13  /* panel_unsteady.NEWTON_TOL, NEWTON_MAX */
#define NEWTON_MAX 50

/* _kutta_levels: the levels' vortex strengths (into lv[k].gamma) from their unsteady Kutta
   conditions with one shed panel of circulation g_c - (their weighted bound circulation), by
   Newton's method on the shed panel's strength from the solution with the linear Kutta
   condition on every level. 1 when found; 0 with *no_root (a level's quadratic has no real
   root, *disc its discriminant) or not (no convergence). */
static int kutta_levels(level_t *lv, long levels, double length, double g_c, double c_now, double *disc,
                        int *no_root)
{
    double lin = 0.0, slope = 0.0;
    for (long k = 0; k < levels; k++) {
        const double wk = lv[k].w * lv[k].b->circ, sb = lv[k].bb[0] + lv[k].bb[1];
        lin += wk * (lv[k].a[0] + lv[k].a[1]) / sb;
        slope += wk * (lv[k].c[0] + lv[k].c[1]) / sb;
    }
    double gw = (g_c + lin) / (length - slope);
    *no_root = 0;
    for (int it = 0; it < NEWTON_MAX; it++) {
        double residual = gw * length - g_c, derivative = length, scale = fabs(g_c) / length;
        for (long k = 0; k < levels; k++) {
            const level_t *l = lv + k;
            const double a[2] = {l->a[0] + gw * l->c[0], l->a[1] + gw * l->c[1]}, wk = l->w * l->b->circ;
            double g;
            if (!kutta_root(a, l->bb, l->phi_a + gw * l->phi_c, l->phi_b, c_now, l->rest, l->dvp2, &g, disc)) {
                *no_root = 1;
                return 0;
            }
            const double q0 = a[0] + g * l->bb[0], q1 = a[1] + g * l->bb[1];
            const double f_g = 2.0 * (q1 * l->bb[1] - q0 * l->bb[0]) + 2.0 * c_now * l->phi_b;
            const double f_w = 2.0 * (q1 * l->c[1] - q0 * l->c[0]) + 2.0 * c_now * l->phi_c;
            residual += wk * g;
            derivative -= wk * f_w / f_g;
            scale += fabs(wk) * (fabs(g) + fabs(l->a[0]) + fabs(l->a[1])) / length;  /* (a: the speeds in play) */
        }
        const double step = residual / derivative;
        if (!isfinite(step))
            break;
        gw -= step;
        if (fabs(step) <= NEWTON_TOL * (fabs(gw) + scale)) {
            for (long k = 0; k < levels; k++) {
                level_t *l = lv + k;
                const double a[2] = {l->a[0] + gw * l->c[0], l->a[1] + gw * l->c[1]};
                if (!kutta_root(a, l->bb, l->phi_a + gw * l->phi_c, l->phi_b, c_now, l->rest, l->dvp2, &l->gamma,
                                disc)) {
                    *no_root = 1;
                    return 0;
                }
            }
            return 1;
        }
    }
    return 0;
}

/* _step on the working copy s of the state. */
static afc_status step_on(afc_solver *S, afc_state *s, double dt, const afc_kinematics *k, afc_step_result *res,
                          afc_message *msg)
{
    const long n = S->n, M = s->m;
    const afc_solver_config *cfg = &S->cfg;
    afc_body *b;
    afc_status st = body_at(S, k->delta, &b, msg);
    if (st)
        return st;
    /* 1. What the last shed panel becomes (the wake then moves to t + dt with the flow). */
    release_t rel;
    if ((st = release(S, s, dt, &rel, msg)))
        return st;
    if ((st = body_at(S, k->delta, &b, msg)))  /* (the merge's body may have evicted it) */
        return st;
    const long levels = b->n_levels;
    /* 2. The body's pose at t + dt; the gust the leading edge meets there. */
    const int gusty = k->w_gust != 0.0 || s->gust.m > 0;
    double le_before = 0.0, le_x, le_y;
    if (gusty) {
        const frame old = make_frame(s->x_ref[0], s->x_ref[1], s->theta);
        to_inertial(&old, S->pivot, b->x[b->le], b->y[b->le], &le_before, &le_y);
    }
    const frame f = move(s, dt, k);
    if (gusty) {
        to_inertial(&f, S->pivot, b->x[b->le], b->y[b->le], &le_x, &le_y);
        if (!afc_gust_record(&s->gust, le_x, k->w_gust, le_before))
            return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the gust");
    }
    double length, ang;
    first_guess(S, s, b, dt, k, &length, &ang);
    /* 3. The wake's move with the vortex released and the far wake's merging. */
    afc_wake_change prep_change;
    if ((st = advance_wake(S, s, dt, &rel, &prep_change, msg)))
        return st;
    const long kw = s->wake.k;
    workspace w;
    if ((st = reserve_workspace(S, kw, &w, msg)))
        return st;
    level_t lv[AFC_LEVELS];
    levels_of(b, &w, lv);
    /* 4. The kink test of the inputs and the weights of d/dt (_PotentialRate.of): second order
          where this step and the last are smooth, first order otherwise. */
    const double now[6] = {k->u, k->w, k->q, k->theta, k->delta, k->w_gust};
    double rate[6] = {0}, accel[6] = {0}, scale[6] = {0};
    int has_rate, has_accel;
    const int smooth = motion_step(s, now, dt, cfg->chord, rate, accel, scale, &has_rate, &has_accel);
    double c_now = 1.0 / dt, c_1 = -1.0 / dt, c_0 = 0.0;
    if (s->has_phi_prev && smooth && s->smooth) {
        const double h1 = s->last_dt, h2 = dt;
        c_now = (2 * h2 + h1) / (h2 * (h1 + h2));
        c_1 = -(h1 + h2) / (h1 * h2);
        c_0 = h2 / (h1 * (h1 + h2));
    }
    const double *phi_1 = s->phi, *phi_0 = s->has_phi_prev ? s->phi_prev : s->phi;
    for (long l = 0; l < levels; l++) {
        const long o = lv[l].off, e = o + lv[l].b->n - 1;
        lv[l].rest = c_1 * (phi_1[e] - phi_1[o]) + c_0 * (phi_0[e] - phi_0[o]);
    }
    const double u = k->u, wv = k->w, q = k->q, pivot = S->pivot, cth = f.c, sth = f.s;
    const double ncore = S->neg_inv_core2, core4 = S->core4;
    const int vatistas = cfg->vatistas;
    double *q0 = w.row[WS_Q0], *q1 = w.row[WS_Q1];
    double *wcx = w.wcx, *wcy = w.wcy, *gs = w.gs, *scratch = w.row[WS_SCRATCH];
    /* the wake as the body sees it (Frame.to_chord), and its circulations / 2 pi */
    for (long j = 0; j < kw; j++) {
        const double dx = s->wake.x[j] - f.x0, dy = s->wake.y[j] - f.y0;
        wcx[j] = pivot + cth * dx - sth * dy;
        wcy[j] = sth * dx + cth * dy;
        gs[j] = s->wake.g[j] * INV_2PI;
    }
    /* 5. The known part of each panel level's boundary conditions (_boundary): the air relative to
          the surface (a moving flap included) and the wake's velocity at the midpoints. */
    int flap = s->mid_delta != b->delta;
    for (long i = 0; i < n && !flap; i++)
        flap = s->mid[i] != b->xm[i] || s->mid[M + i] != b->ym[i];
    const int gust_panels = s->gust.m > 0;
    for (long l = 0; l < levels; l++) {
        level_t *L = lv + l;
        const afc_body *bl = L->b;
        const long nl = bl->n;
        const double *mx_last = s->mid + L->off, *my_last = s->mid + M + L->off;
        if (gust_panels)
            gust_on_panels(S, s, bl, &f, L->gu, L->gv);
        for (long i = 0; i < nl; i++) {
            double kx = u - q * bl->ym[i], ky = wv + q * (bl->xm[i] - pivot);
            if (flap)
                kx = kx - (bl->xm[i] - mx_last[i]) / dt, ky = ky - (bl->ym[i] - my_last[i]) / dt;
            if (gust_panels)
                kx = kx + L->gu[i], ky = ky + L->gv[i];
            double wu = 0.0, wvv = 0.0;
            if (kw)
                afc_vortices_at(bl->xm[i], bl->ym[i], wcx, wcy, gs, kw, ncore, core4, vatistas, &wu, &wvv);
            L->ku[i] = kx, L->kv[i] = ky;
            L->kt[i] = kx * bl->cos_t[i] + ky * bl->sin_t[i];
            L->wt[i] = wu * bl->cos_t[i] + wvv * bl->sin_t[i];
            L->s_n[i] = -(kx * bl->nx[i] + ky * bl->ny[i]) - (wu * bl->nx[i] + wvv * bl->ny[i]);
        }
        afc_body_solve(bl, L->s_n, L->b0);
        L->dvp2 = (L->ku[nl - 1] * L->ku[nl - 1] + L->kv[nl - 1] * L->kv[nl - 1]) -
                  (L->ku[0] * L->ku[0] + L->kv[0] * L->kv[0]);
        L->kt_wt_ends[0] = L->kt[0] + L->wt[0], L->kt_wt_ends[1] = L->kt[nl - 1] + L->wt[nl - 1];
        L->w_wt = afc_dot(bl->w_path, L->wt, nl);
        if (levels > 1) {  /* the parts of the Kutta condition without the shed panel (_shed_panel's known) */
            const double *at0 = bl->a_t, *at1 = bl->a_t + (nl - 1) * nl;
            L->a[0] = L->kt_wt_ends[0] + afc_dot(at0, L->b0, nl), L->a[1] = L->kt_wt_ends[1] + afc_dot(at1, L->b0, nl);
            L->phi_a = L->w_wt + afc_dot(bl->w_at, L->b0, nl);
            L->bb[0] = bl->vt[0] - afc_dot(at0, bl->minv_vn, nl);
            L->bb[1] = bl->vt[nl - 1] - afc_dot(at1, bl->minv_vn, nl);
            L->phi_b = bl->w_vt - afc_dot(bl->w_at, bl->minv_vn, nl);
        }
    }
    /* 6. The shed panel's iterations (_shed_panel, Basu & Hancock): for a trial length and angle,
          flow tangency, Kelvin's theorem and the unsteady Kutta condition give the body's
          strengths (in closed form on one panel level, by kutta_levels on several); the panel is
          then aligned with the relative velocity at its midpoint times dt, until both move by
          less than tol. */
    const double te_x = b->te_x, te_y = b->te_y, g_c = s->gamma_bound + s->pending;
    const double tol = cfg->tol;
    shed_t sh = {0};
    double disc = 0.0;
    long it;
    st = AFC_DISCARD;
    int no_root = 0, no_common = 0;
    for (it = 1; it <= cfg->max_iter; it++) {
        const double ex = te_x + length * cos(ang), ey = te_y + length * sin(ang);
        const double plen = afc_py_hypot(ex - te_x, ey - te_y);
        const double pc = (ex - te_x) / plen * INV_2PI, ps = (ey - te_y) / plen * INV_2PI;
        for (long l = 0; l < levels; l++) {
            level_t *L = lv + l;
            const afc_body *bl = L->b;
            vortex_panel_at_points(bl->xm, bl->ym, bl->n, te_x, te_y, ex, ey, pc, ps, L->s_n, L->s_t, scratch);
            for (long i = 0; i < bl->n; i++) {
                const double su = L->s_n[i], sv = L->s_t[i];
                L->s_n[i] = su * bl->nx[i] + sv * bl->ny[i];
                L->s_t[i] = su * bl->cos_t[i] + sv * bl->sin_t[i];
            }
            afc_body_solve(bl, L->s_n, L->ms);
        }
        const double inv_len = 1.0 / length;
        double g_shed;
        if (levels == 1) {
            level_t *L = lv;
            const double *ms = L->ms, *s_t = L->s_t, *at0 = b->a_t, *at1 = b->a_t + (n - 1) * n;
            const double gl = g_c * inv_len, pl = b->circ * inv_len;
            for (long i = 0; i < n; i++) {
                q0[i] = L->b0[i] - gl * ms[i];
                q1[i] = pl * ms[i] - b->minv_vn[i];
            }
            const double a_ends[2] = {L->kt_wt_ends[0] + afc_dot(at0, q0, n) + gl * s_t[0],
                                      L->kt_wt_ends[1] + afc_dot(at1, q0, n) + gl * s_t[n - 1]};
            const double b_ends[2] = {afc_dot(at0, q1, n) + b->vt[0] - pl * s_t[0],
                                      afc_dot(at1, q1, n) + b->vt[n - 1] - pl * s_t[n - 1]};
            const double w_st = afc_dot(b->w_path, s_t, n);
            const double phi_a = L->w_wt + afc_dot(b->w_at, q0, n) + gl * w_st;
            const double phi_b = afc_dot(b->w_at, q1, n) + b->w_vt - pl * w_st;
            if (!kutta_root(a_ends, b_ends, phi_a, phi_b, c_now, L->rest, L->dvp2, &L->gamma, &disc)) {
                no_root = 1;
                break;
            }
            for (long i = 0; i < n; i++)
                L->sigma[i] = q0[i] + L->gamma * q1[i];
            g_shed = g_c - L->gamma * b->circ;
        } else {
            for (long l = 0; l < levels; l++) {
                level_t *L = lv + l;
                const afc_body *bl = L->b;
                const long nl = bl->n;
                L->c[0] = L->s_t[0] - afc_dot(bl->a_t, L->ms, nl);
                L->c[1] = L->s_t[nl - 1] - afc_dot(bl->a_t + (nl - 1) * nl, L->ms, nl);
                L->phi_c = afc_dot(bl->w_path, L->s_t, nl) - afc_dot(bl->w_at, L->ms, nl);
            }
            if (!kutta_levels(lv, levels, length, g_c, c_now, &disc, &no_root)) {
                no_common = !no_root;
                break;
            }
            g_shed = g_c - bound_circulation(lv, levels);
            for (long l = 0; l < levels; l++) {
                level_t *L = lv + l;
                for (long i = 0; i < L->b->n; i++)
                    L->sigma[i] = L->b0[i] - (g_shed * inv_len) * L->ms[i] - L->gamma * L->b->minv_vn[i];
            }
        }
        const double mx = 0.5 * (te_x + ex), my = 0.5 * (te_y + ey);
        double kmx = u - q * my, kmy = wv + q * (mx - pivot);
        if (s->gust.m) {
            const double wg = afc_gust_at(&s->gust, f.x0 + cth * (mx - pivot) + sth * my);
            kmx = kmx + -sth * wg, kmy = kmy + cth * wg;
        }
        double vu = 0.0, vvv = 0.0;
        if (kw)
            afc_vortices_at(mx, my, wcx, wcy, gs, kw, ncore, core4, vatistas, &vu, &vvv);
        double rel_x = kmx + vu, rel_y = kmy + vvv;
        for (long l = 0; l < levels; l++) {
            level_t *L = lv + l;
            afc_panels_at_point(L->b, mx, my, L->pu, L->pv, scratch);
            const double bu = afc_dot(L->pu, L->sigma, L->b->n) + L->gamma * afc_sheet_sum(L->b, L->pv);
            const double bv = afc_dot(L->pv, L->sigma, L->b->n) - L->gamma * afc_sheet_sum(L->b, L->pu);
            rel_x = rel_x + L->w * bu, rel_y = rel_y + L->w * bv;
        }
        const double new_len = afc_py_hypot(rel_x, rel_y) * dt, new_ang = atan2(rel_y, rel_x);
        sh = (shed_t){length, ang, ex, ey, mx, my, lv[0].gamma, g_shed, g_shed * inv_len, pc, ps, it};
        if (fabs(new_len - length) <= tol * length && fabs(new_ang - ang) <= tol) {
            st = AFC_OK;  /* the solution of this iteration stands: its geometry moved by < tol */
            break;
        }
        length = new_len, ang = new_ang;
    }
    if (no_root)
        return afc_fail(msg, AFC_DISCARD, "unsteady Kutta condition has no real root (discriminant %.3g)", disc);
    if (no_common)
        return afc_fail(msg, AFC_DISCARD, "the unsteady Kutta conditions of the %ld panel levels found no common shed "
                        "circulation in %d iterations", levels, NEWTON_MAX);
    if (st)
        return afc_fail(msg, AFC_DISCARD, "shed wake panel did not converge in %ld iterations at t = %g s (length "
                        "%.3g m, angle %.3g deg)", cfg->max_iter, s->time + dt, length, DEGREES(ang));
    const double g_bound = bound_circulation(lv, levels);
    /* 7. Each level's surface velocity and potential (its own sheet's, the shed panel's and the
          wake's induction along its leading-edge ray), and the rate of that. The levels whose
          leading-edge node is the given panels' share its ray: the shed panel's and the wake's
          part there is computed once. */
    double ray_su[GL_POINTS], ray_sv[GL_POINTS], ray_vu[GL_POINTS];
    const afc_body *ray_of = NULL;  /* the level whose ray those are at */
    for (long l = 0; l < levels; l++) {
        level_t *L = lv + l;
        const afc_body *bl = L->b;
        afc_matvec(bl->a_t, L->sigma, L->qt, bl->n, bl->n);
        for (long i = 0; i < bl->n; i++) {
            L->qt[i] = L->kt[i] + L->wt[i] + L->qt[i] + L->gamma * bl->vt[i] + sh.gamma_w * L->s_t[i];
            L->s_n[i] = L->qt[i] - L->kt[i];  /* (s_n: scratch from here) */
        }
        if (!ray_of || memcmp(ray_of->ray_x, bl->ray_x, sizeof bl->ray_x) ||
            memcmp(ray_of->ray_y, bl->ray_y, sizeof bl->ray_y)) {
            vortex_panel_at_points(bl->ray_x, bl->ray_y, bl->nr, te_x, te_y, sh.ex, sh.ey, sh.pc, sh.ps, ray_su, ray_sv,
                                   scratch);
            for (long r = 0; r < bl->nr; r++) {
                double vvv = 0.0;
                ray_vu[r] = 0.0;
                if (kw)
                    afc_vortices_at(bl->ray_x[r], bl->ray_y[r], wcx, wcy, gs, kw, ncore, core4, vatistas, ray_vu + r,
                                    &vvv);
            }
            ray_of = bl;
        }
        double ray_int = 0.0;
        for (long r = 0; r < bl->nr; r++) {
            const double ray_u = afc_dot(bl->ray_us + r * bl->n, L->sigma, bl->n) + L->gamma * bl->ray_vs_sum[r] +
                                 sh.gamma_w * ray_su[r] + ray_vu[r];
            ray_int += AFC_GL_W[r] * (ray_u / (AFC_GL_T[r] * AFC_GL_T[r]));
        }
        potential(bl, L->s_n, ray_int, cfg->chord, L->phi);
        for (long i = 0; i < bl->n; i++)  /* dPhi/dt (ms: free from here) */
            L->ms[i] = c_now * L->phi[i] + c_1 * phi_1[L->off + i] + c_0 * phi_0[L->off + i];
    }
    /* 8. The pressure of every panel level and its loads, weighted. */
    double pressure[3];
    level_pressure(lv, levels, cfg->chord, pivot, u, wv, NULL, S->cp, pressure);
    /* 9. The impulses, their rates about the reference point now, held fixed, with the weights of
          dPhi/dt (_impulse_rates), and the far-field loads in still air. */
    afc_impulses imp;
    impulses(S, s, lv, levels, &f, &sh, q, &imp);
    const double o_re = f.x0, o_im = f.y0;
    double pi1_re, pi1_im, b_1, pi0_re, pi0_im, b_0;
    const afc_impulses *last = &s->impulses[s->n_impulses - 1], *before = &s->impulses[0];
    body_about(last, o_re, o_im, &pi1_re, &pi1_im, &b_1);
    body_about(before, o_re, o_im, &pi0_re, &pi0_im, &b_0);
    afc_wake_change change = change_about(&prep_change, o_re, o_im);
    const double zr_re = f.x0 + cth * (sh.mx - pivot) + sth * sh.my - o_re;
    const double zr_im = f.y0 - sth * (sh.mx - pivot) + cth * sh.my - o_im;
    change.db = change.db + 0.5 * sh.g_shed * (zr_re * zr_re + zr_im * zr_im);
    change.ds_re = change.ds_re + sh.g_shed * zr_re, change.ds_im = change.ds_im + sh.g_shed * zr_im;
    change.dg = change.dg + sh.g_shed;
    const afc_wake_change lastc = change_about(&s->wake_change, o_re, o_im);
    const double w_now = c_now, w_last = c_now + c_1;
    const double wave_re = w_now * change.ds_re + w_last * lastc.ds_re, wave_im = w_now * change.ds_im + w_last * lastc.ds_im;
    const double dpi_re = ((c_now * imp.pi_re + c_1 * pi1_re) + c_0 * pi0_re) + -wave_im;
    const double dpi_im = ((c_now * imp.pi_im + c_1 * pi1_im) + c_0 * pi0_im) + wave_re;
    const double d_b = c_now * imp.b_body + c_1 * b_1 + c_0 * b_0 + w_now * change.db + w_last * lastc.db;
    const double alpha = atan2(wv, u), speed = sqrt(u * u + wv * wv);
    double far[3], no_gust[4] = {0.0, 0.0, 0.0, 0.0};
    far_field(S, s, &imp, dpi_re, dpi_im, d_b, no_gust, alpha, speed, far);
    /* 10. Free wake: the velocities of the vortices and of the shed panel's midpoint at t + dt,
           inertial (the shed panel's own induction at its midpoint is tangential and averages
           to zero); the body's (every level's, weighted) on far vortices from the levels'
           multipoles, which share one centre and add. */
    double shed_u = 0.0, shed_v = 0.0;
    if (cfg->free_wake) {
        afc_cplx mp[MP_TERMS], mpl[MP_TERMS];
        long terms = 0;  /* the expansion's terms the farthest-reaching far vortex needs */
        for (long j = 0; j < kw; j++)
            if (afc_body_is_far(b, wcx[j], wcy[j]))
                terms = imax(terms, afc_multipole_terms(b, wcx[j], wcy[j]));
        for (long t = 0; t < terms; t++)
            mp[t] = (afc_cplx){0.0, 0.0};
        for (long l = 0; l < levels && terms; l++) {
            afc_multipole_of(lv[l].b, lv[l].sigma, lv[l].gamma, terms, mpl);
            for (long t = 0; t < terms; t++)
                mp[t] = (afc_cplx){mp[t].re + lv[l].w * mpl[t].re, mp[t].im + lv[l].w * mpl[t].im};
        }
        for (long j = 0; j <= kw; j++) {
            const double px = j < kw ? wcx[j] : sh.mx, py = j < kw ? wcy[j] : sh.my;
            double su = 0.0, sv = 0.0, vu = 0.0, vvv = 0.0, bu = 0.0, bv = 0.0;
            if (j < kw) {
                vortex_panel_at(px, py, te_x, te_y, sh.ex, sh.ey, sh.pc, sh.ps, &su, &sv);
                if (afc_body_is_far(b, px, py)) {
                    afc_multipole_at(b, mp, afc_multipole_terms(b, px, py), px, py, &bu, &bv);
                } else {
                    for (long l = 0; l < levels; l++) {
                        double lu, lw;
                        afc_body_velocity_near(lv[l].b, lv[l].sigma, lv[l].gamma, px, py, &lu, &lw, scratch);
                        bu = bu + lv[l].w * lu, bv = bv + lv[l].w * lw;
                    }
                }
            } else {
                for (long l = 0; l < levels; l++) {
                    const level_t *L = lv + l;
                    const double lu = afc_dot(L->pu, L->sigma, L->b->n) + L->gamma * afc_sheet_sum(L->b, L->pv);
                    const double lw = afc_dot(L->pv, L->sigma, L->b->n) - L->gamma * afc_sheet_sum(L->b, L->pu);
                    bu = bu + L->w * lu, bv = bv + L->w * lw;
                }
            }
            if (kw)
                afc_vortices_at(px, py, wcx, wcy, gs, kw, ncore, core4, vatistas, &vu, &vvv);
            const double fu = bu + sh.gamma_w * su + vu, fv = bv + sh.gamma_w * sv + vvv;
            const double iu = cth * fu + sth * fv, iv = -sth * fu + cth * fv;
            if (j < kw)
                w.wu[j] = iu, w.wv[j] = iv;
            else
                shed_u = iu, shed_v = iv;
        }
    }
    /* 11. The state at t + dt (_commit). */
    s->time += dt;
    s->steps += 1;
    s->delta = k->delta;
    keep_midpoints(s, b);
    memcpy(s->phi_prev, s->phi, (size_t)s->m * sizeof(double));
    for (long l = 0; l < levels; l++)
        memcpy(s->phi + lv[l].off, lv[l].phi, (size_t)lv[l].b->n * sizeof(double));
    s->has_phi_prev = 1;
    s->last_dt = dt;
    s->gamma_bound = g_bound;
    s->pending = 0.0;
    s->has_shed_hist = s->steps > 1;
    s->shed_hist[0] = s->shed_len, s->shed_hist[1] = s->shed_ang;
    s->shed_hist[2] = sh.length / dt, s->shed_hist[3] = sh.angle;
    s->shed_len = sh.length / dt, s->shed_ang = sh.angle, s->shed_gamma = sh.g_shed;
    to_inertial(&f, pivot, sh.mx, sh.my, &s->shed_mid[0], &s->shed_mid[1]);
    s->has_shed = 1;
    memcpy(s->motion, now, sizeof now);
    s->has_motion = 1;
    s->has_rate = has_rate, s->has_accel = has_accel;
    if (has_rate)
        memcpy(s->motion_rate, rate, sizeof rate);
    if (has_accel)
        memcpy(s->motion_accel, accel, sizeof accel);
    memcpy(s->rate_scale, scale, sizeof scale);
    s->smooth = smooth;
    *res = (afc_step_result){s->time, far[0], far[1], far[2], pressure[0], pressure[1], pressure[2], alpha, speed,
                             g_bound, sh.g_shed, sh.iterations, kw};
    if (s->gust.m) {  /* the far-field loads with what the gust adds */
        double gust[4];
        gust_loads(S, s, lv, levels, &f, &sh, gust);
        far_field(S, s, &imp, dpi_re, dpi_im, d_b, gust, alpha, speed, far);
        res->cl = far[0], res->cd = far[1], res->cm = far[2];
    }
    s->impulses[0] = s->impulses[s->n_impulses - 1];
    s->impulses[1] = imp;
    s->n_impulses = 2;
    s->wake_change = change;
    /* 12. The wake's velocities at t + dt for the next move, with the gust's, which carries the
           wake with it (_store_wake_velocities). */
    if (cfg->free_wake) {
        for (long j = 0; j < kw; j++) {
            s->wake.up[j] = s->wake.u[j], s->wake.vp[j] = s->wake.v[j];
            s->wake.u[j] = w.wu[j], s->wake.v[j] = w.wv[j];
        }
        if (s->gust.m) {
            for (long j = 0; j < kw; j++)
                s->wake.v[j] = s->wake.v[j] + afc_gust_at(&s->gust, s->wake.x[j]);
            shed_v = shed_v + afc_gust_at(&s->gust, s->shed_mid[0]);
            double te_ix, te_iy, far_x;
            to_inertial(&f, pivot, te_x, te_y, &te_ix, &te_iy);
            far_x = te_ix;
            if (kw) {
                double wmax = s->wake.x[0];
                for (long j = 1; j < kw; j++)
                    wmax = fmax(wmax, s->wake.x[j]);
                far_x = wmax;
            }
            afc_gust_forget_beyond(&s->gust, fmax(far_x, te_ix) + cfg->chord);
        }
        s->shed_vel[0] = shed_u, s->shed_vel[1] = shed_v;
    }
    return AFC_OK;
}

afc_status afc_solver_step(afc_solver *S, double dt, const afc_kinematics *k, afc_step_result *res, afc_message *msg)
{
    char r1[40], r2[40];
    afc_status st = check_inputs(k, msg);
    if (st)
        return st;
    if (!(isfinite(dt) && dt > 0))
        return afc_fail(msg, AFC_ERROR, "step dt = %s must be finite and > 0", afc_repr(dt, r1));
    if (k->u == 0.0 && k->w == 0.0)
        return afc_fail(msg, AFC_ERROR, "airspeed is zero (u = %s, w = %s): coefficients undefined",
                        afc_repr(k->u, r1), afc_repr(k->w, r2));
    if (!S->s.started) {
        int has;
        afc_step_result ignored;
        if ((st = afc_solver_initialize(S, k, &ignored, &has, msg)))
            return st;
    }
    if (!afc_state_copy(&S->next, &S->s))
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the solver's state");
    if ((st = step_on(S, &S->next, dt, k, res, msg)))
        return st;  /* the state is as it was */
    afc_state t = S->s;
    S->s = S->next, S->next = t;
    S->last = *res, S->has_last = 1;
    return AFC_OK;
}

/* ------------------------------------------------------------ accessors */
const double *afc_solver_cp(const afc_solver *S, long *n)
{
    *n = S->n;
    return S->has_last ? S->cp : NULL;
}

int afc_solver_started(const afc_solver *S) { return S->s.started; }
double afc_solver_time(const afc_solver *S) { return S->s.time; }
long afc_solver_wake_size(const afc_solver *S) { return S->s.wake.k; }

double afc_solver_total_circulation(const afc_solver *S)
{
    const afc_state *s = &S->s;
    double g = 0.0;
    for (long j = 0; j < s->wake.k; j++)
        g += s->wake.g[j];
    return s->gamma_bound + g + s->pending + (s->has_shed ? s->shed_gamma : 0.0);
}

long afc_solver_wake(const afc_solver *S, int chord_frame, double *x, double *y, double *g, long cap)
{
    const afc_state *s = &S->s;
    const frame f = make_frame(s->x_ref[0], s->x_ref[1], s->theta);
    for (long j = 0; j < s->wake.k && j < cap; j++) {
        if (chord_frame) {
            const double dx = s->wake.x[j] - f.x0, dy = s->wake.y[j] - f.y0;
            x[j] = S->pivot + f.c * dx - f.s * dy, y[j] = f.s * dx + f.c * dy;
        } else {
            x[j] = s->wake.x[j], y[j] = s->wake.y[j];
        }
        g[j] = s->wake.g[j];
    }
    return s->wake.k;
}

const double *afc_solver_body(afc_solver *S, double delta, const char *what, long *size, afc_message *msg)
{
    afc_body *b;
    if (body_at(S, delta, &b, msg))
        return NULL;
    const long n = b->n;
    struct {
        const char *name;
        const double *p;
        long size;
    } arrays[] = {{"x", b->x, n + 1}, {"y", b->y, n + 1}, {"xm", b->xm, n}, {"ym", b->ym, n}, {"a_t", b->a_t, n * n},
                  {"vt", b->vt, n}, {"minv_vn", b->minv_vn, n}, {"w_at", b->w_at, n}, {"ray_us", b->ray_us, b->nr * n}};
    for (size_t i = 0; i < sizeof arrays / sizeof *arrays; i++)
        if (!strcmp(arrays[i].name, what)) {
            *size = arrays[i].size;
            return arrays[i].p;
        }
    afc_fail(msg, AFC_ERROR, "the body has no array %s", what);
    return NULL;
}

long afc_solver_cached_bodies(const afc_solver *S) { return S->cache_len; }

afc_status afc_solver_body_velocity(afc_solver *S, double delta, const double *sigma, double gamma, long m,
                                    const double *px, const double *py, double *u, double *v, afc_message *msg)
{
    afc_body *b;
    afc_status st = body_at(S, delta, &b, msg);
    if (st)
        return st;
    double *scratch = malloc((size_t)(5 * b->n + 1) * sizeof(double));
    if (!scratch)
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory");
    afc_cplx mp[MP_TERMS];
    long terms = 0;
    for (long j = 0; j < m; j++)
        if (afc_body_is_far(b, px[j], py[j]))
            terms = imax(terms, afc_multipole_terms(b, px[j], py[j]));
    if (terms)
        afc_multipole_of(b, sigma, gamma, terms, mp);
    for (long j = 0; j < m; j++) {
        if (afc_body_is_far(b, px[j], py[j]))
            afc_multipole_at(b, mp, afc_multipole_terms(b, px[j], py[j]), px[j], py[j], u + j, v + j);
        else
            afc_body_velocity_near(b, sigma, gamma, px[j], py[j], u + j, v + j, scratch);
    }
    free(scratch);
    return AFC_OK;
}

/* For state.c: the solver's pieces. */
afc_state *afc_solver_state_(afc_solver *S) { return &S->s; }
afc_state *afc_solver_scratch_(afc_solver *S) { return &S->next; }
const afc_solver_config *afc_solver_config_(const afc_solver *S) { return &S->cfg; }
void afc_solver_restored_(afc_solver *S)
{
    S->has_last = 0;
    afc_state t = S->s;
    S->s = S->next, S->next = t;
}
