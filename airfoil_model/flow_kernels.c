/* The flow of one unsteady step, compiled: the same stages and formulas as the numpy
 * reference in panel_unsteady.py (see flow_kernels.py for the contract).
 *
 * Given the body at t + dt (panels, factored source matrix), the wake, the step's inputs and its
 * history, afc_flow computes: the kink test of the inputs and the weights of d/dt, the known part
 * of the boundary conditions, the shed panel's iterations (flow tangency, Kelvin, the unsteady
 * Kutta condition in closed form), the surface velocity and potential, the pressure loads, the
 * flow's impulses and their rates with the far-field loads in still air, and the velocities of
 * the free vortices and of the shed panel's midpoint at t + dt. Before it, afc_prepare moves the
 * free vortices, appends the last shed panel's, merges far ones, and prepares the arguments
 * numpy takes atan2 and log of in bulk.
 * No allocation survives a call, no global state: pure functions of their arguments.
 *
 * Chord frame: x aft, y up, metres. Vortices are clockwise positive.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define INV_2PI (0.5 / 3.14159265358979323846)

/* The layout of the scalar inputs and outputs: checked against flow_kernels.py at load. */
#define AFC_IN_NAMES "dt u w q x0 y0 theta delta w_gust g_c length0 ang0 n_wake flap gust_panels " \
    "n_gust gust_before v_ref_x v_ref_y has_motion has_rate has_accel has_phi_prev smooth_last last_dt " \
    "a_x a_y release vortex_x vortex_y vortex_g vortex_u vortex_v release_db release_ds_x release_ds_y " \
    "merge merge_first merge_te_x merge_te_y " \
    "pivot core tol max_iter vatistas free chord kink rate_memory significant merge_near merge_spacing " \
    "merge_power merge_far"
/* After the scalars, the step's history (flow_kernels.HISTORY): the last inputs, their rates,
 * the change of those and the rate scale (6 each), the impulses of the last two instants (12
 * each, Impulses.to_list, the last first) and the free vorticity's change over the last step (6,
 * WakeChange.to_list). */
#define AFC_HISTORY "motion:6 motion_rate:6 motion_accel:6 rate_scale:6 impulses_last:12 impulses_before:12 " \
    "wake_change_last:6"
#define AFC_OUT_NAMES "status iterations length ang ex ey mx my gamma g_shed gamma_w cl cd cm " \
    "a_re a_im pi_re pi_im q_body gamma_body b_body p_body_re p_body_im p_wake_re " \
    "p_wake_im g_wake shed_u shed_v disc smooth has_rate has_accel cl_far cd_far cm_far d_pi_re d_pi_im " \
    "d_b change_a_re change_a_im change_db change_ds_re change_ds_im change_dg"

/* The step's own values first, the solver's settings last; (x0, y0) is the reference point at
 * t + dt, (a_x, a_y) at t; release: 0 nothing, 1 the vortex (vortex_*, with its change of the
 * impulses release_*), 2 a circulation vortex_g at (vortex_x, vortex_y) kept pending; merge: the
 * merging passes are due (first offset merge_first, trailing edge merge_te_* at t). */
enum { I_DT, I_U, I_W, I_Q, I_X0, I_Y0, I_THETA, I_DELTA, I_WGUST, I_GC, I_LEN0, I_ANG0, I_NWAKE,
       I_FLAP, I_GUSTP, I_NGUST, I_GUSTB, I_VRX, I_VRY, I_HAS_MOTION, I_HAS_RATE, I_HAS_ACCEL,
       I_HAS_PHI_PREV, I_SMOOTH_LAST, I_LAST_DT, I_AX, I_AY, I_RELEASE, I_VORTEX, I_REL_DB = I_VORTEX + 5,
       I_REL_DSX, I_REL_DSY, I_MERGE, I_MERGE_FIRST, I_MERGE_TE, I_PIVOT = I_MERGE_TE + 2, I_CORE, I_TOL,
       I_MAXIT, I_VATISTAS, I_FREE, I_CHORD, I_KINK, I_RATE_MEMORY, I_SIGNIFICANT, I_MERGE_SET,
       N_IN = I_MERGE_SET + 4 };
enum { H_MOTION = N_IN, H_RATE = H_MOTION + 6, H_ACCEL = H_RATE + 6, H_SCALE = H_ACCEL + 6,
       H_IMP_LAST = H_SCALE + 6, H_IMP_BEFORE = H_IMP_LAST + 12, H_CHANGE_LAST = H_IMP_BEFORE + 12,
       N_IN_ALL = H_CHANGE_LAST + 6 };
/* What afc_prepare hands afc_flow: the vortex count, the free vorticity's change so far
 * (WakeChange.to_list), then the wake's block. */
enum { P_COUNT, P_CHANGE, P_BLOCK = P_CHANGE + 6 };
enum { O_STATUS, O_ITER, O_LEN, O_ANG, O_EX, O_EY, O_MX, O_MY, O_GAMMA, O_GSHED, O_GAMMAW, O_CL,
       O_CD, O_CM, O_A_RE, O_A_IM, O_PI_RE, O_PI_IM, O_QBODY, O_GAMMA_BODY, O_BBODY, O_PB_RE, O_PB_IM,
       O_PW_RE, O_PW_IM, O_GWAKE, O_SHED_U, O_SHED_V, O_DISC, O_SMOOTH, O_HAS_RATE, O_HAS_ACCEL,
       O_CL_FAR, O_CD_FAR, O_CM_FAR, O_DPI_RE, O_DPI_IM, O_DB, O_CH_A_RE, O_CH_A_IM, O_CH_DB, O_CH_DS_RE,
       O_CH_DS_IM, O_CH_DG, N_OUT };

/* Status codes (O_STATUS). */
enum { AFC_OK = 0, AFC_NOT_CONVERGED = 1, AFC_NO_KUTTA_ROOT = 2, AFC_NO_MEMORY = 3 };

/* The body at one flap angle: every array is the solver's own (UnsteadyBody), n panels. */
typedef struct {
    long n, nr, le;
    const double *x, *y;                       /* nodes, n + 1 */
    const double *xm, *ym, *nx, *ny, *cos_t, *sin_t, *length;
    const double *src_c, *src_s;               /* cos, sin of the panel angles / 2 pi */
    const double *minv, *a_t;                  /* n x n, row-major */
    const double *vt, *minv_vn, *w_path, *w_at, *ell;  /* ell: n - 1 */
    const double *ray_us, *ray_vs_sum;         /* nr x n, nr */
    const double *ray_x, *ray_y, *gl_w, *gl_t; /* nr */
    double perimeter, w_vt, te_x, te_y, area, xc, yc, j_c;
    /* The body's panels as a multipole about (mp_x, mp_y), for points beyond MP_FAR times
     * mp_radius from it (afc_body_moments fills them; mp: see there). */
    const double *mp;
    double mp_x, mp_y, mp_radius;
} afc_body;

#ifndef AFC_SOURCE_DIGEST
#define AFC_SOURCE_DIGEST "unknown"
#endif

/* The digest of this source the library was compiled from (kernel_build.py passes it). */
const char *afc_source_digest(void) { return AFC_SOURCE_DIGEST; }
const char *afc_in_names(void) { return AFC_IN_NAMES; }
const char *afc_history(void) { return AFC_HISTORY; }
long afc_n_inputs(void) { return N_IN_ALL; }
const char *afc_out_names(void) { return AFC_OUT_NAMES; }
long afc_body_size(void) { return (long)sizeof(afc_body); }
long afc_prep_block(void) { return P_BLOCK; }

/* Sums in four interleaved partial sums: independent additions, four times the throughput of
 * one running sum (the order differs from numpy's pairwise sums by rounding only). */
static double dot(const double *a, const double *b, long n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    long i = 0;
    for (; i + 4 <= n; i += 4) {
        s0 += a[i] * b[i];
        s1 += a[i + 1] * b[i + 1];
        s2 += a[i + 2] * b[i + 2];
        s3 += a[i + 3] * b[i + 3];
    }
    for (; i < n; i++)
        s0 += a[i] * b[i];
    return (s0 + s1) + (s2 + s3);
}

static double sum(const double *a, long n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    long i = 0;
    for (; i + 4 <= n; i += 4) {
        s0 += a[i];
        s1 += a[i + 1];
        s2 += a[i + 2];
        s3 += a[i + 3];
    }
    for (; i < n; i++)
        s0 += a[i];
    return (s0 + s1) + (s2 + s3);
}

/* out = m x, m n x n row-major. */
static void matvec(const double *m, const double *x, double *out, long n)
{
    for (long i = 0; i < n; i++)
        out[i] = dot(m + i * n, x, n);
}

/* complex helpers on (re, im) pairs */
typedef struct { double re, im; } cplx;
static cplx cmul(cplx a, cplx b) { return (cplx){a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
static cplx cadd(cplx a, cplx b) { return (cplx){a.re + b.re, a.im + b.im}; }
static cplx csub(cplx a, cplx b) { return (cplx){a.re - b.re, a.im - b.im}; }
static cplx cscale(double s, cplx a) { return (cplx){s * a.re, s * a.im}; }

/* The factor f(r^2) of a desingularised vortex, u = f G (dy, -dx) / 2 pi (wake.vortex_velocity). */
static double core_factor(double r2, double neg_inv_core2, double core4, int vatistas)
{
    if (vatistas)
        return 1.0 / sqrt(core4 + r2 * r2);
    double x = r2 * neg_inv_core2;
    /* 1 - exp(x) rounds to exactly 1 for x < -40: skipping expm1 there changes nothing. */
    double num = x < -40.0 ? 1.0 : -expm1(x);
    return num / (r2 > 1e-300 ? r2 : 1e-300);
}

/* Velocity at (px, py) from k vortices: (f G INV_2PI) dy summed, as wake.vortex_velocity. */
static void vortices_at(double px, double py, const double *vx, const double *vy, const double *g,
                        long k, double neg_inv_core2, double core4, int vatistas, double *u, double *v)
{
    double su = 0.0, sv = 0.0;
    for (long j = 0; j < k; j++) {
        double dx = px - vx[j], dy = py - vy[j];
        double f = core_factor(dx * dx + dy * dy, neg_inv_core2, core4, vatistas) * (g[j] * INV_2PI);
        su += f * dy;
        sv += f * dx;
    }
    *u = su;
    *v = -sv;
}

/* Velocity at (px, py) from one unit clockwise vortex panel (x0, y0) -> (x1, y1)
 * (influence.vortex_panel_at_points); c, s are its direction cosines / 2 pi. */
static void vortex_panel_at(double px, double py, double x0, double y0, double x1, double y1,
                            double c, double s, double *u, double *v)
{
    double dx1 = x0 - px, dy1 = y0 - py, dx2 = x1 - px, dy2 = y1 - py;
    double beta = atan2(dx1 * dy2 - dy1 * dx2, dx1 * dx2 + dy1 * dy2);
    double log_ratio = 0.5 * log((dx1 * dx1 + dy1 * dy1) / (dx2 * dx2 + dy2 * dy2));
    *u = log_ratio * s + beta * c;
    *v = beta * s - log_ratio * c;
}

/* Velocity at one point from each unit source panel (influence.panels_at_point). */
static void panels_at_point(const afc_body *b, double px, double py, double *pu, double *pv)
{
    long n = b->n;
    double dx0 = b->x[0] - px, dy0 = b->y[0] - py, r0 = dx0 * dx0 + dy0 * dy0;
    for (long j = 0; j < n; j++) {
        double dx1 = b->x[j + 1] - px, dy1 = b->y[j + 1] - py, r1 = dx1 * dx1 + dy1 * dy1;
        double beta = atan2(dx0 * dy1 - dy0 * dx1, dx0 * dx1 + dy0 * dy1);
        double log_ratio = 0.5 * log(r0 / r1);
        pu[j] = INV_2PI * (log_ratio * b->cos_t[j] - beta * b->sin_t[j]);
        pv[j] = INV_2PI * (log_ratio * b->sin_t[j] + beta * b->cos_t[j]);
        dx0 = dx1, dy0 = dy1, r0 = r1;
    }
}

/* np.interp(x, xs, ws, left=ws[0], right=before) on increasing abscissae xs. */
static double interp(double x, const double *xs, const double *ws, long m, double before)
{
    if (x < xs[0])
        return ws[0];
    if (x > xs[m - 1])
        return before;
    long lo = 0, hi = m - 1;
    while (hi - lo > 1) {
        long mid = (lo + hi) / 2;
        if (xs[mid] <= x)
            lo = mid;
        else
            hi = mid;
    }
    if (xs[hi] <= x)
        lo = hi;
    if (lo == m - 1 || x == xs[lo])
        return ws[lo];
    double slope = (ws[lo + 1] - ws[lo]) / (xs[lo + 1] - xs[lo]);
    double r = slope * (x - xs[lo]) + ws[lo];
    return isnan(r) ? slope * (x - xs[lo + 1]) + ws[lo + 1] : r;
}

/* The root of the unsteady Kutta condition (panel_unsteady._kutta_root); 0 when none. */
static int kutta_root(const double a[2], const double bb[2], double phi_a, double phi_b, double c_now,
                      double rest, double dvp2, double *gamma, double *disc_out)
{
    double qa = bb[1] * bb[1] - bb[0] * bb[0];
    double qb = 2.0 * (a[1] * bb[1] - a[0] * bb[0]) + 2.0 * c_now * phi_b;
    double qc = a[1] * a[1] - a[0] * a[0] + 2.0 * (c_now * phi_a + rest) - dvp2;
    double lin = -(a[0] + a[1]) / (bb[0] + bb[1]);
    double big = fabs(qb * lin) > fabs(qc) ? fabs(qb * lin) : fabs(qc);
    if (fabs(qa * lin * lin) <= 1e-12 * (big > 1e-300 ? big : 1e-300)) {
        *gamma = -qc / qb;
        return 1;
    }
    double disc = qb * qb - 4.0 * qa * qc;
    *disc_out = disc;
    if (disc < 0.0)
        return 0;
    double qq = -0.5 * (qb + copysign(sqrt(disc), qb));
    double r0 = qq / qa, r1 = qq != 0.0 ? qc / qq : -qb / qa;
    *gamma = fabs(r1 - lin) < fabs(r0 - lin) ? r1 : r0;
    return 1;
}

/* Scratch arrays of one call, carved from one allocation. */
typedef struct {
    double *ku, *kv, *kt, *wt, *b0, *s_n, *ms, *q0, *q1, *pu, *pv, *wcx, *wcy;
} scratch;

/* The free vortices as one block (wake.Wake.data): rows x, y, g, u, v, u_prev, v_prev of k. */
enum { W_X, W_Y, W_G, W_U, W_V, W_UP, W_VP, W_ROWS };

/* The free vortices' move over dt (Wake.advance: Adams-Bashforth 2 where the velocity before
 * is known, Euler where it is NaN) and how it changed the free vorticity about (ax, ay)
 * (unsteady_loads.moved). wake: a block of k vortices; out: the moved ones, rows of stride m >= k;
 * change: the change of the angular impulse and of the first moment (x, y). */
static void advance(long k, const double *wake, double dt, double ax, double ay, double *out, long m,
                    double *change)
{
    const double *x = wake, *y = x + k, *g = y + k, *u = g + k, *v = u + k, *up = v + k, *vp = up + k;
    double db = 0.0, dsx = 0.0, dsy = 0.0;
    for (int r = W_G; r < W_ROWS && k; r++)
        memcpy(out + r * m, wake + r * k, (size_t)k * sizeof(double));
    for (long j = 0; j < k; j++) {
        int ab2 = isfinite(up[j]);
        double dx = dt * (ab2 ? 1.5 * u[j] - 0.5 * up[j] : u[j]);
        double dy = dt * (ab2 ? 1.5 * v[j] - 0.5 * vp[j] : v[j]);
        out[j] = x[j] + dx;
        out[m + j] = y[j] + dy;
        db += g[j] * (dx * (x[j] - ax) + dy * (y[j] - ay) + 0.5 * (dx * dx + dy * dy));
        dsx += g[j] * dx;
        dsy += g[j] * dy;
    }
    change[0] = db;
    change[1] = dsx;
    change[2] = dsy;
}

/* The vortex (x, y, g, u, v) as the last column of a block of k + 1 (Wake.add: no velocity before). */
static void append(double *blk, long k, const double *vortex)
{
    const long m = k + 1;
    for (int r = W_X; r <= W_V; r++)
        blk[r * m + k] = vortex[r];
    blk[W_UP * m + k] = blk[W_VP * m + k] = NAN;
}

/* One merging pass over the pairs (i, i + 1), i = offset, offset + 2, ... (wake.merge_pass):
 * blk of k vortices in, out of the returned count (rows of stride k). A merged vortex restarts
 * its velocity history (NaN). The pairs are disjoint: each is decided on its own values. */
static long merge_pass(long k, const double *blk, double *out, const double *set, long offset)
{
    const double te_x = set[0], te_y = set[1], chord = set[2], near = set[3], spacing = set[4],
                 power = set[5], far = set[6];
    const double *x = blk, *y = x + k, *g = y + k;
    long m = 0;
    for (long i = 0; i < k; i++) {
        long j = i + 1;
        int pair = i >= offset && (i - offset) % 2 == 0 && j < k, ok = 0;
        if (pair) {
            double d = hypot(0.5 * (x[i] + x[j]) - te_x, 0.5 * (y[i] + y[j]) - te_y) / chord;
            double sep = hypot(x[i] - x[j], y[i] - y[j]) / chord;
            double target = spacing * pow(d / near > 1.0 ? d / near : 1.0, power);
            ok = d > near && sep < target && (g[i] * g[j] > 0 || d > far);
        }
        if (!ok) {
            for (int r = 0; r < W_ROWS; r++)
                out[r * k + m] = blk[r * k + i];
            m++;
            continue;
        }
        double gi = g[i], gj = g[j], same = gi * gj > 0;
        /* Same sign: circulation-weighted centroid (first moment exact); opposite signs (far
         * only): |circulation|-weighted, circulation exact. */
        double w = same ? gi : fabs(gi), wsum = same ? gi + gj : fabs(gi) + fabs(gj);
        out[W_X * k + m] = (w * x[i] + (wsum - w) * x[j]) / wsum;
        out[W_Y * k + m] = (w * y[i] + (wsum - w) * y[j]) / wsum;
        out[W_G * k + m] = gi + gj;
        for (int r = W_U; r < W_ROWS; r++)
            out[r * k + m] = NAN;
        m++;
        i++; /* j is merged into i */
    }
    return m;
}

/* Rows of stride k holding m <= k values each made a block of m (rows moved down in order). */
static long compact(double *blk, long k, long m)
{
    for (int r = 1; r < W_ROWS; r++)
        memmove(blk + r * m, blk + r * k, (size_t)m * sizeof(double));
    return m;
}

/* Two merging passes (Wake.merge with offsets first, 1 - first), as the solver merges: blk of k
 * vortices in; out: the merged wake as a block of the returned count (scratch: 7 k). set: the
 * trailing edge (x, y) [m], the chord [m], then MergeSettings near, spacing, power, far. */
long afc_merge(long k, const double *blk, const double *set, long first, double *scratch, double *out)
{
    long m = compact(scratch, k, merge_pass(k, blk, scratch, set, first));
    return compact(out, m, merge_pass(m, scratch, out, set, 1 - first));
}

/* The body's influence at far points as a multipole expansion. The conjugate velocity of the
 * panels (sources sigma_j, one clockwise vortex strength gamma) is W = u - i v =
 * 1/(2 pi) sum_j (sigma_j + i gamma) int_j ds / (z - zeta); with t = 1 / (z - z0),
 * 1 / (z - zeta) = sum_k (zeta - z0)^k t^(k+1), and over the straight panel from b to a
 * (relative to z0) int (zeta - z0)^k ds = len (a^(k+1) - b^(k+1)) / ((a - b)(k + 1)) =
 * len h_k / (k + 1), h_k = sum_m a^m b^(k-m) (h_k = a h_(k-1) + b^k: no difference of close
 * numbers). Beyond MP_FAR radii of every node, MP_TERMS terms leave out less than
 * (1/MP_FAR)^MP_TERMS / (1 - 1/MP_FAR) < 2^-53 of sum_j |sigma_j + i gamma| len_j / r, below the
 * rounding of the direct sum of the panels' terms, which it replaces (and their atan2 and log). */
#define MP_TERMS 27
#define MP_FAR 4.0
long afc_multipole_terms(void) { return MP_TERMS; }

/* Fill mp (2 MP_TERMS (n + 1) values: the panels' moments len h_k / (k + 1), real parts
 * (MP_TERMS x n, row k), imaginary parts (the same), then their sums over the panels, real and
 * imaginary (MP_TERMS each)) and the centre and radius of the expansion. */
void afc_body_moments(afc_body *b, double *mp)
{
    const long n = b->n;
    double xmin = b->x[0], xmax = b->x[0], ymin = b->y[0], ymax = b->y[0], r2max = 0.0;
    for (long i = 1; i <= n; i++) {
        xmin = fmin(xmin, b->x[i]), xmax = fmax(xmax, b->x[i]);
        ymin = fmin(ymin, b->y[i]), ymax = fmax(ymax, b->y[i]);
    }
    b->mp_x = 0.5 * (xmin + xmax), b->mp_y = 0.5 * (ymin + ymax);
    for (long i = 0; i <= n; i++) {
        double dx = b->x[i] - b->mp_x, dy = b->y[i] - b->mp_y;
        r2max = fmax(r2max, dx * dx + dy * dy);
    }
    b->mp_radius = sqrt(r2max);
    b->mp = mp;
    double *re = mp, *im = mp + MP_TERMS * n, *sum_re = im + MP_TERMS * n, *sum_im = sum_re + MP_TERMS;
    for (long i = 0; i < n; i++) {
        cplx bb = {b->x[i] - b->mp_x, b->y[i] - b->mp_y}, a = {b->x[i + 1] - b->mp_x, b->y[i + 1] - b->mp_y};
        cplx h = {1.0, 0.0}, bk = {1.0, 0.0};
        for (long k = 0; k < MP_TERMS; k++) {
            if (k) {
                bk = cmul(bk, bb);
                h = cadd(cmul(a, h), bk);
            }
            re[k * n + i] = b->length[i] * h.re / (double)(k + 1);
            im[k * n + i] = b->length[i] * h.im / (double)(k + 1);
        }
    }
    for (long k = 0; k < MP_TERMS; k++) {
        sum_re[k] = sum(re + k * n, n);
        sum_im[k] = sum(im + k * n, n);
    }
}

/* Whether the body's influence at the chord-frame point (px, py) is its multipole's. */
static int is_far(const afc_body *b, double px, double py)
{
    double dx = px - b->mp_x, dy = py - b->mp_y, r = MP_FAR * b->mp_radius;
    return dx * dx + dy * dy >= r * r;
}

/* The expansion's coefficients for the strengths sigma, gamma: M_k = sum_j (sigma_j + i gamma)
 * len h_k / (k + 1), divided by 2 pi. */
static void multipole_of(const afc_body *b, const double *sigma, double gamma, cplx *m)
{
    const long n = b->n;
    const double *re = b->mp, *im = re + MP_TERMS * n, *sum_re = im + MP_TERMS * n, *sum_im = sum_re + MP_TERMS;
    for (long k = 0; k < MP_TERMS; k++)
        m[k] = (cplx){INV_2PI * (dot(sigma, re + k * n, n) - gamma * sum_im[k]),
                      INV_2PI * (dot(sigma, im + k * n, n) + gamma * sum_re[k])};
}

/* The body's velocity (u, v) at a far point from its expansion m (Horner in t = 1 / (z - z0)). */
static void multipole_at(const afc_body *b, const cplx *m, double px, double py, double *u, double *v)
{
    double dx = px - b->mp_x, dy = py - b->mp_y, r2 = dx * dx + dy * dy;
    cplx t = {dx / r2, -dy / r2}, acc = m[MP_TERMS - 1];
    for (long k = MP_TERMS - 2; k >= 0; k--)
        acc = cadd(cmul(acc, t), m[k]);
    acc = cmul(acc, t);
    *u = acc.re;
    *v = -acc.im;
}

/* The body's velocity (u, v) at m chord-frame points for the strengths sigma[n], gamma, as
 * afc_flow takes it at the free vortices: from the multipole beyond MP_FAR radii, the panels'
 * terms (influence.panel_velocity) nearer. For the tests of the expansion. */
void afc_body_velocity(const afc_body *b, const double *sigma, double gamma, long m, const double *px,
                       const double *py, double *u, double *v)
{
    cplx mp[MP_TERMS];
    multipole_of(b, sigma, gamma, mp);
    for (long j = 0; j < m; j++) {
        if (is_far(b, px[j], py[j])) {
            multipole_at(b, mp, px[j], py[j], u + j, v + j);
            continue;
        }
        double su = 0.0, sv = 0.0, s1u = 0.0, s1v = 0.0;
        double dx0 = b->x[0] - px[j], dy0 = b->y[0] - py[j];
        for (long i = 0; i < b->n; i++) {
            double dx1 = b->x[i + 1] - px[j], dy1 = b->y[i + 1] - py[j];
            double beta = atan2(dx0 * dy1 - dy0 * dx1, dx0 * dx1 + dy0 * dy1);
            double log_ratio = 0.5 * (log(dx0 * dx0 + dy0 * dy0) - log(dx1 * dx1 + dy1 * dy1));
            double ui = log_ratio * b->src_c[i] - beta * b->src_s[i], vi = log_ratio * b->src_s[i] + beta * b->src_c[i];
            su += ui * sigma[i], s1u += ui, sv += vi * sigma[i], s1v += vi;
            dx0 = dx1, dy0 = dy1;
        }
        u[j] = su + gamma * s1v;
        v[j] = sv - gamma * s1u;
    }
}

/* The wake as the body sees it (Frame.to_chord). */
static void wake_in_chord_frame(const double *in, const double *wx, const double *wy, long k, double *wcx,
                                double *wcy)
{
    const double cth = cos(in[I_THETA]), sth = sin(in[I_THETA]);
    for (long j = 0; j < k; j++) {
        double dx = wx[j] - in[I_X0], dy = wy[j] - in[I_Y0];
        wcx[j] = in[I_PIVOT] + cth * dx - sth * dy;
        wcy[j] = sth * dx + cth * dy;
    }
}

/* Stage 1 of a step (UnsteadyPanelSolver._advance_wake) and the arguments of the body's influence
 * on the free vortices near it. The free vortices move over dt (free wake: advance, about
 * (a_x, a_y)); the last shed panel's vortex is appended (release 1) or its circulation changes
 * the books only (release 2: WakeChange.with_vortex); the far wake merges if due (afc_merge).
 * Then, for the vortices near the body (not is_far; a free wake), the cross and dot products
 * of the vectors to each panel's end nodes (n each per vortex) and the squared distances to the
 * nodes (n + 1 each), in the order of the vortices, for numpy to take their atan2 and log in
 * bulk (its SIMD versions are several times faster than the C library's). in, blk: as afc_flow
 * (blk holds the wake's block at t); prep (3 + 7 (n_wake + 1) values): see P_*, for afc_flow.
 * Returns the number of near vortices, or -1 if no memory. */
long afc_prepare(const afc_body *b, const double *in, const double *blk, double *prep, double *cross, double *dotp,
                 double *r2)
{
    const long n = b->n, k = (long)in[I_NWAKE], release = (long)in[I_RELEASE];
    const double *old = blk + 2 * n, *vortex = release == 1 ? in + I_VORTEX : NULL;
    long m = k + (release == 1);
    double *moved = malloc((size_t)(14 * m + 1) * sizeof(double)), *change = prep + P_CHANGE, dmove[3] = {0};
    if (!moved)
        return -1;
    if (in[I_FREE] != 0.0) {
        advance(k, old, in[I_DT], in[I_AX], in[I_AY], moved, m, dmove);
    } else {  /* a prescribed wake stays where it was shed */
        for (int r = 0; r < W_ROWS && k; r++)
            memcpy(moved + r * m, old + r * k, (size_t)k * sizeof(double));
    }
    if (vortex)
        append(moved, k, vortex);
    change[0] = in[I_AX], change[1] = in[I_AY];
    change[2] = dmove[0], change[3] = dmove[1], change[4] = dmove[2], change[5] = 0.0;
    if (release == 1) {
        change[2] = change[2] + in[I_REL_DB];
        change[3] = change[3] + in[I_REL_DSX], change[4] = change[4] + in[I_REL_DSY];
    } else if (release == 2) {
        const double g = in[I_VORTEX + W_G], zx = in[I_VORTEX + W_X] - in[I_AX], zy = in[I_VORTEX + W_Y] - in[I_AY];
        change[2] = change[2] + 0.5 * g * (zx * zx + zy * zy);
        change[3] = change[3] + g * zx, change[4] = change[4] + g * zy, change[5] = change[5] + g;
    }
    double *block = prep + P_BLOCK;
    if (in[I_MERGE] != 0.0 && m > 1) {
        const double set[7] = {in[I_MERGE_TE], in[I_MERGE_TE + 1], in[I_CHORD], in[I_MERGE_SET], in[I_MERGE_SET + 1],
                               in[I_MERGE_SET + 2], in[I_MERGE_SET + 3]};
        m = afc_merge(m, moved, set, (long)in[I_MERGE_FIRST], moved + 7 * m, block);
    } else if (m) {
        memcpy(block, moved, 7 * (size_t)m * sizeof(double));
    }
    free(moved);
    prep[P_COUNT] = (double)m;
    if (in[I_FREE] == 0.0)
        return 0;
    const double *wx = block, *wy = wx + m;
    long near = 0;
    for (long j = 0; j < m; j++) {
        double px, py;
        wake_in_chord_frame(in, wx + j, wy + j, 1, &px, &py);
        if (is_far(b, px, py))
            continue;
        double *c = cross + near * n, *d = dotp + near * n, *r = r2 + near * (n + 1);
        double dx0 = b->x[0] - px, dy0 = b->y[0] - py;
        r[0] = dx0 * dx0 + dy0 * dy0;
        for (long i = 0; i < n; i++) {
            double dx1 = b->x[i + 1] - px, dy1 = b->y[i + 1] - py;
            c[i] = dx0 * dy1 - dy0 * dx1;
            d[i] = dx0 * dx1 + dy0 * dy1;
            r[i + 1] = dx1 * dx1 + dy1 * dy1;
            dx0 = dx1, dy0 = dy1;
        }
        near++;
    }
    return near;
}

/* The kink test of the inputs (panel_unsteady._motion_step): their rates, the change of those per
 * second and the rate scale into out (6 each); returns whether this step continues the last
 * ones smoothly. */
static int motion_step(const double *in, double *rate, double *accel, double *scale, int *has_rate,
                       int *has_accel)
{
    const double dt = in[I_DT], now[6] = {in[I_U], in[I_W], in[I_Q], in[I_THETA], in[I_DELTA], in[I_WGUST]};
    const double *last = in + H_MOTION, *last_rate = in + H_RATE, *last_accel = in + H_ACCEL;
    *has_rate = *has_accel = 0;
    if (in[I_HAS_MOTION] == 0.0) {
        memcpy(scale, in + H_SCALE, 6 * sizeof(double));
        return 0;
    }
    for (int i = 0; i < 6; i++) {
        rate[i] = (now[i] - last[i]) / dt;
        double r = fabs(rate[i]), c = in[I_RATE_MEMORY] * in[H_SCALE + i];
        scale[i] = r >= c ? r : c;
    }
    *has_rate = 1;
    if (in[I_HAS_RATE] == 0.0)
        return 0;
    *has_accel = 1;
    const double speed = hypot(now[0], now[1]);
    const double significant[6] = {speed, speed, speed / in[I_CHORD], 1.0, 1.0, speed};
    int smooth = 1;
    for (int i = 0; i < 6; i++) {
        accel[i] = (rate[i] - last_rate[i]) / dt;
        if (smooth) {
            double before = in[I_HAS_ACCEL] != 0.0 ? last_accel[i] : 0.0;
            double c1 = fabs(rate[i] - last_rate[i]), c2 = fabs(accel[i] - before) * dt;
            double change = c2 < c1 ? c2 : c1;
            smooth = !(change > in[I_KINK] * scale[i] && change > in[I_SIGNIFICANT] * significant[i] / dt);
        }
    }
    return smooth;
}

/* Impulses.body_about: the body's (Pi, B) of a stored instant h (Impulses.to_list) about o. */
static void body_about(const double *h, cplx o, cplx *pi, double *b)
{
    cplx r = csub((cplx){h[0], h[1]}, o), p_body = {h[7], h[8]};
    *pi = cadd((cplx){h[2], h[3]}, cmul((cplx){h[4], h[5]}, r));
    *b = h[6] + (r.re * p_body.im + -r.im * p_body.re);  /* Im(conj(r) p_body) */
}

/* WakeChange.about: a change (to_list: a, db, ds, dg) about o, written to c. */
static void change_about(const double *w, cplx o, double c[6])
{
    cplx r = csub((cplx){w[0], w[1]}, o), ds = {w[3], w[4]};
    double db = w[2] + (r.re * ds.re - -r.im * ds.im) + 0.5 * (r.re * r.re + r.im * r.im) * w[5];
    cplx ds_o = cadd(ds, cscale(w[5], r));
    c[0] = o.re, c[1] = o.im, c[2] = db, c[3] = ds_o.re, c[4] = ds_o.im, c[5] = w[5];
}

/* The flow at t + dt. in: N_IN scalars. blk: phi_1[n], phi_0[n], then the wake's block at t
 * (7 n_wake), then (flap) the last step's midpoints x[n], y[n], then (gust_panels) the gust on
 * the panels gu[n], gv[n] (chord-frame components), then the gust's records xs[n_gust],
 * ws[n_gust] (increasing abscissa). prep: afc_prepare's (the wake at t + dt). beta, log_r2:
 * atan2(cross, dot) and log(r2) of afc_prepare's arguments (free wake with vortices near the
 * body; else NULL). out: N_OUT scalars, then sigma[n], qt[n], phi[n], cp[n], g_b[n], zy[n], and
 * (free wake) the wake's block at t + dt: the rows x, y, g, the velocities at t + dt
 * (inertial), and the last ones as u_prev, v_prev. */
int afc_flow(const afc_body *b, const double *in, const double *blk, const double *prep, const double *beta,
             const double *log_r2, double *out)
{
    /* 0. Whether the inputs continue smoothly, and the weights of d/dt (_PotentialRate.of):
     *    second order where this step and the last are smooth, first order otherwise. */
    double rate[6] = {0}, accel[6] = {0}, scale[6] = {0};
    int has_rate, has_accel;
    const int smooth = motion_step(in, rate, accel, scale, &has_rate, &has_accel);
    double c_now = 1.0 / in[I_DT], c_1 = -1.0 / in[I_DT], c_0 = 0.0;
    if (in[I_HAS_PHI_PREV] != 0.0 && smooth && in[I_SMOOTH_LAST] != 0.0) {
        const double h1 = in[I_LAST_DT], h2 = in[I_DT];
        c_now = (2 * h2 + h1) / (h2 * (h1 + h2));
        c_1 = -(h1 + h2) / (h1 * h2);
        c_0 = h2 / (h1 * (h1 + h2));
    }
    const long n = b->n, nr = b->nr, k = (long)prep[P_COUNT], n_gust = (long)in[I_NGUST];
    const double dt = in[I_DT], u = in[I_U], w = in[I_W], q = in[I_Q], pivot = in[I_PIVOT];
    const double cth = cos(in[I_THETA]), sth = sin(in[I_THETA]), x0 = in[I_X0];
    const double core = in[I_CORE], neg_inv_core2 = -1.0 / (core * core), core4 = pow(core, 4.0);
    const int vatistas = in[I_VATISTAS] != 0.0, free_wake = in[I_FREE] != 0.0;
    const double *phi_1 = blk, *phi_0 = blk + n, *old_mid = blk + 2 * n + 7 * (long)in[I_NWAKE];
    const double *wx = prep + P_BLOCK, *wy = wx + k, *wg = wy + k;  /* the wake at t + dt */
    const double *gust_p = old_mid + (in[I_FLAP] != 0.0 ? 2 * n : 0);
    const double *gust_x = gust_p + (in[I_GUSTP] != 0.0 ? 2 * n : 0), *gust_w = gust_x + n_gust;
    double *sigma = out + N_OUT + 18, *qt = sigma + n, *phi = qt + n, *cp = phi + n, *g_b = cp + n;
    double *zy = g_b + n, *wake_new = zy + n, *wake_u = wake_new + W_U * k, *wake_v = wake_new + W_V * k;
    const double rest = c_1 * (phi_1[n - 1] - phi_1[0]) + c_0 * (phi_0[n - 1] - phi_0[0]);
    memset(out, 0, N_OUT * sizeof(double));
    out[O_SMOOTH] = smooth, out[O_HAS_RATE] = has_rate, out[O_HAS_ACCEL] = has_accel;
    memcpy(out + N_OUT, rate, sizeof rate);
    memcpy(out + N_OUT + 6, accel, sizeof accel);
    memcpy(out + N_OUT + 12, scale, sizeof scale);

    double *mem = malloc((size_t)(11 * n + 2 * k + 1) * sizeof(double));
    if (!mem) {
        out[O_STATUS] = AFC_NO_MEMORY;
        return AFC_NO_MEMORY;
    }
    scratch s = {mem, mem + n, mem + 2 * n, mem + 3 * n, mem + 4 * n, mem + 5 * n, mem + 6 * n, mem + 7 * n,
                 mem + 8 * n, mem + 9 * n, mem + 10 * n, mem + 11 * n, mem + 11 * n + k};

    /* 1. The wake as the body sees it. */
    wake_in_chord_frame(in, wx, wy, k, s.wcx, s.wcy);
    /* 2. The known part of the boundary conditions (_boundary). */
    double *rhs = s.q0;
    for (long i = 0; i < n; i++) {
        double ku = u - q * b->ym[i], kv = w + q * (b->xm[i] - pivot);
        if (in[I_FLAP] != 0.0) {
            ku = ku - (b->xm[i] - old_mid[i]) / dt;
            kv = kv - (b->ym[i] - old_mid[n + i]) / dt;
        }
        if (in[I_GUSTP] != 0.0) {
            ku = ku + gust_p[i];
            kv = kv + gust_p[n + i];
        }
        double wu = 0.0, wv = 0.0;
        if (k)
            vortices_at(b->xm[i], b->ym[i], s.wcx, s.wcy, wg, k, neg_inv_core2, core4, vatistas, &wu, &wv);
        s.ku[i] = ku;
        s.kv[i] = kv;
        s.kt[i] = ku * b->cos_t[i] + kv * b->sin_t[i];
        s.wt[i] = wu * b->cos_t[i] + wv * b->sin_t[i];
        rhs[i] = -(ku * b->nx[i] + kv * b->ny[i]) - (wu * b->nx[i] + wv * b->ny[i]);
    }
    matvec(b->minv, rhs, s.b0, n);
    const double dvp2 = (s.ku[n - 1] * s.ku[n - 1] + s.kv[n - 1] * s.kv[n - 1])
                        - (s.ku[0] * s.ku[0] + s.kv[0] * s.kv[0]);

    /* 3. The shed panel's iterations (_shed_panel). */
    const double te_x = b->te_x, te_y = b->te_y, g_c = in[I_GC], perim = b->perimeter, tol = in[I_TOL];
    const double *at0 = b->a_t, *at1 = b->a_t + (n - 1) * n;
    const double kt_wt_ends[2] = {s.kt[0] + s.wt[0], s.kt[n - 1] + s.wt[n - 1]};
    const double w_wt = dot(b->w_path, s.wt, n);
    double length = in[I_LEN0], ang = in[I_ANG0];
    double ex = 0, ey = 0, mx = 0, my = 0, gamma = 0, g_shed = 0, gamma_w = 0;
    double *st = qt;  /* the shed panel's tangential induction per unit strength, until qt is formed */
    long it, max_iter = (long)in[I_MAXIT];
    int status = AFC_NOT_CONVERGED;
    for (it = 1; it <= max_iter; it++) {
        ex = te_x + length * cos(ang);
        ey = te_y + length * sin(ang);
        double plen = hypot(ex - te_x, ey - te_y);
        double pc = (ex - te_x) / plen * INV_2PI, ps = (ey - te_y) / plen * INV_2PI;
        for (long i = 0; i < n; i++) {
            double su, sv;
            vortex_panel_at(b->xm[i], b->ym[i], te_x, te_y, ex, ey, pc, ps, &su, &sv);
            s.s_n[i] = su * b->nx[i] + sv * b->ny[i];
            st[i] = su * b->cos_t[i] + sv * b->sin_t[i];
        }
        matvec(b->minv, s.s_n, s.ms, n);
        double inv_len = 1.0 / length, gl = g_c * inv_len, pl = perim * inv_len;
        for (long i = 0; i < n; i++) {
            s.q0[i] = s.b0[i] - gl * s.ms[i];
            s.q1[i] = pl * s.ms[i] - b->minv_vn[i];
        }
        double a_ends[2] = {kt_wt_ends[0] + dot(at0, s.q0, n) + gl * st[0],
                            kt_wt_ends[1] + dot(at1, s.q0, n) + gl * st[n - 1]};
        double b_ends[2] = {dot(at0, s.q1, n) + b->vt[0] - pl * st[0],
                            dot(at1, s.q1, n) + b->vt[n - 1] - pl * st[n - 1]};
        double w_st = dot(b->w_path, st, n);
        double phi_a = w_wt + dot(b->w_at, s.q0, n) + gl * w_st;
        double phi_b = dot(b->w_at, s.q1, n) + b->w_vt - pl * w_st;
        if (!kutta_root(a_ends, b_ends, phi_a, phi_b, c_now, rest, dvp2, &gamma, &out[O_DISC])) {
            status = AFC_NO_KUTTA_ROOT;
            break;
        }
        for (long i = 0; i < n; i++)
            sigma[i] = s.q0[i] + gamma * s.q1[i];
        g_shed = g_c - gamma * perim;
        gamma_w = g_shed * inv_len;
        mx = 0.5 * (te_x + ex);
        my = 0.5 * (te_y + ey);
        panels_at_point(b, mx, my, s.pu, s.pv);
        double vu = 0.0, vv = 0.0;
        if (k)
            vortices_at(mx, my, s.wcx, s.wcy, wg, k, neg_inv_core2, core4, vatistas, &vu, &vv);
        double kmx = u - q * my, kmy = w + q * (mx - pivot);
        if (n_gust) {
            double wgust = interp(x0 + cth * (mx - pivot) + sth * my, gust_x, gust_w, n_gust, in[I_GUSTB]);
            kmx = kmx + -sth * wgust;
            kmy = kmy + cth * wgust;
        }
        double rel_x = kmx + dot(s.pu, sigma, n) + gamma * sum(s.pv, n) + vu;
        double rel_y = kmy + dot(s.pv, sigma, n) - gamma * sum(s.pu, n) + vv;
        double new_len = hypot(rel_x, rel_y) * dt, new_ang = atan2(rel_y, rel_x);
        if (fabs(new_len - length) <= tol * length && fabs(new_ang - ang) <= tol) {
            status = AFC_OK;
            break;
        }
        length = new_len;
        ang = new_ang;
    }
    out[O_STATUS] = status;
    out[O_ITER] = (double)(it > max_iter ? max_iter : it);
    out[O_LEN] = length;
    out[O_ANG] = ang;
    if (status != AFC_OK) {
        free(mem);
        return status;
    }
    out[O_EX] = ex, out[O_EY] = ey, out[O_MX] = mx, out[O_MY] = my;
    out[O_GAMMA] = gamma, out[O_GSHED] = g_shed, out[O_GAMMAW] = gamma_w;

    /* 4. Surface velocity and potential (_step, UnsteadyBody.potential); the shed panel's
     *    induction at the leading-edge ray and (free wake) at the vortices and its midpoint. */
    for (long i = 0; i < n; i++) {
        double s_ti = st[i];
        qt[i] = s.kt[i] + s.wt[i] + dot(b->a_t + i * n, sigma, n) + gamma * b->vt[i] + gamma_w * s_ti;
    }
    const double pc = (ex - te_x) / hypot(ex - te_x, ey - te_y) * INV_2PI;
    const double ps = (ey - te_y) / hypot(ex - te_x, ey - te_y) * INV_2PI;
    double ray_int = 0.0;
    for (long r = 0; r < nr; r++) {
        double su, sv, vu = 0.0, vv = 0.0;
        vortex_panel_at(b->ray_x[r], b->ray_y[r], te_x, te_y, ex, ey, pc, ps, &su, &sv);
        if (k)
            vortices_at(b->ray_x[r], b->ray_y[r], s.wcx, s.wcy, wg, k, neg_inv_core2, core4, vatistas, &vu, &vv);
        double ray_u = dot(b->ray_us + r * n, sigma, n) + gamma * b->ray_vs_sum[r] + gamma_w * su + vu;
        ray_int += b->gl_w[r] * (ray_u / (b->gl_t[r] * b->gl_t[r]));
    }
    double seg_sum = 0.0;
    phi[0] = 0.0;
    for (long i = 1; i < n; i++) {
        double g0 = qt[i - 1] - s.kt[i - 1], g1 = qt[i] - s.kt[i];
        seg_sum += 0.5 * (g0 + g1) * b->ell[i - 1];
        phi[i] = seg_sum;
    }
    const long le = b->le >= 1 && b->le <= n ? b->le - 1 : n - 1;  /* the panel before the node (as numpy's [-1]) */
    const double phi_le_rel = phi[le] + 0.5 * (qt[le] - s.kt[le]) * b->length[le];
    const double phi_le = 0.5 * in[I_CHORD] * ray_int;
    for (long i = 0; i < n; i++)
        phi[i] = phi[i] - phi_le_rel + phi_le;

    /* 5. Pressure and its loads (unsteady_loads.pressure_loads). */
    const double chord = in[I_CHORD], v2 = u * u + w * w;
    double fx = 0.0, fy = 0.0, m_ccw = 0.0;
    for (long i = 0; i < n; i++) {
        double dphi = c_now * phi[i] + c_1 * phi_1[i] + c_0 * phi_0[i];
        cp[i] = (s.ku[i] * s.ku[i] + s.kv[i] * s.kv[i] - qt[i] * qt[i] - 2.0 * dphi) / v2;
        double fl = -cp[i] * b->length[i] / chord;
        fx += fl * b->nx[i];
        fy += fl * b->ny[i];
        m_ccw += (b->xm[i] - pivot) / chord * (fl * b->ny[i]) - b->ym[i] / chord * (fl * b->nx[i]);
    }
    const double alpha = atan2(w, u), ca = cos(alpha), sa = sin(alpha);
    out[O_CL] = -fx * sa + fy * ca;
    out[O_CD] = fx * ca + fy * sa;
    out[O_CM] = -m_ccw;

    /* 6. The impulses (_impulses): the body's, and the free vorticity's impulse and circulation
     *    (the shed panel counted with the wake, as the vortex it becomes). */
    const double omega = -q, area = b->area;
    const double zc_re = cth * (b->xc - pivot) + sth * b->yc, zc_im = -sth * (b->xc - pivot) + cth * b->yc;
    const double va_re = in[I_VRX], va_im = in[I_VRY];
    double g_sum = 0.0;
    for (long i = 0; i < n; i++) {
        g_b[i] = qt[i] * b->length[i];
        g_sum += g_b[i];
    }
    const double g_int = 2.0 * q * area, circulation = gamma * perim;
    const double spread = (circulation - g_sum - g_int) / perim;
    double b_sum = 0.0, pzx = 0.0, pzy = 0.0, dzx = 0.0, dzy = 0.0, lzx = 0.0, lzy = 0.0, q_sum = 0.0;
    for (long i = 0; i < n; i++) {
        double li = b->length[i], zxi = cth * (b->xm[i] - pivot) + sth * b->ym[i];
        double zyi = -sth * (b->xm[i] - pivot) + cth * b->ym[i];
        g_b[i] += spread * li;
        zy[i] = zyi;
        b_sum += g_b[i] * (zxi * zxi + zyi * zyi + li * li / 12.0);
        pzx += g_b[i] * zxi;
        pzy += g_b[i] * zyi;
        dzx += sigma[i] * li * zxi;
        dzy += sigma[i] * li * zyi;
        lzx += li * zxi;
        lzy += li * zyi;
        q_sum += sigma[i] * li;
    }
    const double zc2 = hypot(zc_re, zc_im);
    const double inertia = b->j_c + area * (zc2 * zc2);
    double b_body = 0.5 * b_sum + q * inertia;
    double pb_re = -(pzy + g_int * zc_im), pb_im = pzx + g_int * zc_re;
    const double db_re = dzx - gamma * lzy, db_im = dzy + gamma * lzx;
    const double mom_re = area * (va_re - omega * zc_im), mom_im = area * (va_im + omega * zc_re);
    b_body -= area * (zc_re * va_im + -zc_im * va_re) + omega * inertia;
    pb_re -= mom_re;
    pb_im -= mom_im;
    double wgx = 0.0, wgy = 0.0, g_wake = 0.0;
    for (long j = 0; j < k; j++) {
        double zx = wx[j] - in[I_X0], zyw = wy[j] - in[I_Y0];
        wgx += wg[j] * zx;
        wgy += wg[j] * zyw;
        g_wake += wg[j];
    }
    const double zs_re = cth * (mx - pivot) + sth * my, zs_im = -sth * (mx - pivot) + cth * my;
    const double pw_re = -wgy + -g_shed * zs_im, pw_im = wgx + g_shed * zs_re;
    g_wake += g_shed;
    out[O_A_RE] = in[I_X0], out[O_A_IM] = in[I_Y0];
    out[O_PI_RE] = db_re - mom_re, out[O_PI_IM] = db_im - mom_im;
    out[O_QBODY] = q_sum, out[O_GAMMA_BODY] = circulation;
    out[O_BBODY] = b_body, out[O_PB_RE] = pb_re, out[O_PB_IM] = pb_im;
    out[O_PW_RE] = pw_re, out[O_PW_IM] = pw_im, out[O_GWAKE] = g_wake;

    /* 6b. The rates of the impulses about the reference point now, held fixed, with the weights
     *     of dPhi/dt (_impulse_rates): the body's from the stored instants, the free vorticity's
     *     from the exact changes of this step (with the shed panel) and the last; and the
     *     far-field loads without a gust (_far_field, far_field_coefficients). */
    const cplx o = {in[I_X0], in[I_Y0]}, pi_now = {out[O_PI_RE], out[O_PI_IM]};
    cplx pi_1, pi_0;
    double b_1, b_0, change[6], last[6];
    body_about(in + H_IMP_LAST, o, &pi_1, &b_1);
    body_about(in + H_IMP_BEFORE, o, &pi_0, &b_0);
    change_about(prep + P_CHANGE, o, change);
    const cplx zr = {x0 + cth * (mx - pivot) + sth * my - o.re, in[I_Y0] - sth * (mx - pivot) + cth * my - o.im};
    change[2] = change[2] + 0.5 * g_shed * (zr.re * zr.re + zr.im * zr.im);
    change[3] = change[3] + g_shed * zr.re, change[4] = change[4] + g_shed * zr.im, change[5] = change[5] + g_shed;
    change_about(in + H_CHANGE_LAST, o, last);
    const double w_now = c_now, w_last = c_now + c_1;
    const cplx wave = {w_now * change[3] + w_last * last[3], w_now * change[4] + w_last * last[4]};
    const cplx d_pi = cadd(cadd(cadd(cscale(c_now, pi_now), cscale(c_1, pi_1)), cscale(c_0, pi_0)),
                           (cplx){-wave.im, wave.re});
    const double d_b = c_now * b_body + c_1 * b_1 + c_0 * b_0 + w_now * change[2] + w_last * last[2];
    const double gamma_all = circulation + g_wake;  /* Impulses.moment_correction */
    const cplx body_far = csub(pi_now, (cplx){pb_re, pb_im});
    const double moment = -d_b + (-(va_re * body_far.im + -va_im * body_far.re)
                                  + q_sum * gamma_all / (2.0 * 3.14159265358979323846));
    const double fcx = cth * -d_pi.re - sth * -d_pi.im, fcy = sth * -d_pi.re + cth * -d_pi.im;
    const double speed = sqrt(u * u + w * w), qd = 0.5 * speed * speed * chord;
    out[O_CL_FAR] = (-fcx * sa + fcy * ca) / qd;
    out[O_CD_FAR] = (fcx * ca + fcy * sa) / qd;
    out[O_CM_FAR] = -moment / (qd * chord);
    out[O_DPI_RE] = d_pi.re, out[O_DPI_IM] = d_pi.im, out[O_DB] = d_b;
    memcpy(out + O_CH_A_RE, change, sizeof change);

    /* 7. Free wake: the velocities at the vortices and the shed panel's midpoint at t + dt
     *    (_field, _store_wake_velocities), inertial; the shed panel's own induction at its
     *    midpoint left out. */
    if (free_wake) {
        memcpy(wake_new, wx, 3 * (size_t)k * sizeof(double));              /* x, y, g */
        memcpy(wake_new + W_UP * k, wg + k, 2 * (size_t)k * sizeof(double));  /* u, v become the last */
        cplx mp[MP_TERMS];
        int have_mp = 0;
        long near = 0;  /* the vortices near the body so far: their rows of beta and log_r2 */
        for (long j = 0; j <= k; j++) {
            double px = j < k ? s.wcx[j] : mx, py = j < k ? s.wcy[j] : my;
            double su, sv, vu = 0.0, vv = 0.0, bu = 0.0, bv = 0.0;
            if (j < k && is_far(b, px, py)) {
                vortex_panel_at(px, py, te_x, te_y, ex, ey, pc, ps, &su, &sv);
                if (!have_mp)
                    multipole_of(b, sigma, gamma, mp), have_mp = 1;
                multipole_at(b, mp, px, py, &bu, &bv);
            } else if (j < k) {
                vortex_panel_at(px, py, te_x, te_y, ex, ey, pc, ps, &su, &sv);
                const double *bt = beta + near * n, *lr = log_r2 + near * (n + 1);
                near++;
                double us_s = 0.0, us_1 = 0.0, vs_s = 0.0, vs_1 = 0.0;
                for (long i = 0; i < n; i++) {
                    double log_ratio = (lr[i] - lr[i + 1]) * 0.5;
                    double ui = log_ratio * b->src_c[i] - bt[i] * b->src_s[i];
                    double vi = log_ratio * b->src_s[i] + bt[i] * b->src_c[i];
                    us_s += ui * sigma[i];
                    us_1 += ui;
                    vs_s += vi * sigma[i];
                    vs_1 += vi;
                }
                bu = us_s + gamma * vs_1;
                bv = vs_s - gamma * us_1;
            } else {
                su = sv = 0.0;  /* its own induction there is tangential and averages out */
                bu = dot(s.pu, sigma, n) + gamma * sum(s.pv, n);
                bv = dot(s.pv, sigma, n) - gamma * sum(s.pu, n);
            }
            if (k)
                vortices_at(px, py, s.wcx, s.wcy, wg, k, neg_inv_core2, core4, vatistas, &vu, &vv);
            double fu = bu + gamma_w * su + vu, fv = bv + gamma_w * sv + vv;
            double iu = cth * fu + sth * fv, iv = -sth * fu + cth * fv;
            if (j < k) {
                wake_u[j] = iu;
                wake_v[j] = iv;
            } else {
                out[O_SHED_U] = iu;
                out[O_SHED_V] = iv;
            }
        }
    }
    free(mem);
    return AFC_OK;
}
