/* The panel body of the unsteady solver at one flap angle: geometry, influence matrices and
 * their LU factors, the leading-edge ray, and the multipole that stands for the panels far
 * away. The numpy reference: airfoil_model/unsteady_body.py, panels.py, influence.py. */
#include "body.h"
#include "fastmath.h"

/* numpy.polynomial.legendre.leggauss(16) mapped to (0, 1): numpy's own values, bit for bit. */
const double AFC_GL_T[GL_POINTS] = {
    0x1.5b4f66ca1e080p-8, 0x1.c60a99e906500p-6, 0x1.132ff2bac6df4p-4, 0x1.f4ee8896e3654p-4,
    0x1.874b732542e90p-3, 0x1.157ed32de2c47p-2, 0x1.6fd1a8cdee642p-2, 0x1.cf5a853312ac1p-2,
    0x1.1852bd6676aa0p-1, 0x1.48172b9908cdfp-1, 0x1.754096690e9dcp-1, 0x1.9e2d2336af45cp-1,
    0x1.c1622eed23936p-1, 0x1.dd9a01a8a7242p-1, 0x1.f1cfab30b7cd8p-1, 0x1.fd4961326bc3fp-1};
const double AFC_GL_W[GL_POINTS] = {
    0x1.bcddab4b7c228p-7, 0x1.fdfb1a2c1261ep-6, 0x1.85c4ee79cc24bp-5, 0x1.fe7af2bad3878p-5,
    0x1.325f61bca3cbep-4, 0x1.5a6ebbb5a7600p-4, 0x1.75f8c77e0c011p-4, 0x1.83feae80e4e01p-4,
    0x1.83feae80e4e01p-4, 0x1.75f8c77e0c011p-4, 0x1.5a6ebbb5a7600p-4, 0x1.325f61bca3cbep-4,
    0x1.fe7af2bad3878p-5, 0x1.85c4ee79cc24bp-5, 0x1.fdfb1a2c1261ep-6, 0x1.bcddab4b7c228p-7};

void afc_body_free(afc_body *b)
{
    if (!b)
        return;
    for (long k = 1; k < b->n_levels; k++)
        afc_body_free(b->level[k]);
    free(b->x);  /* one allocation holds every array */
    free(b->piv);
    free(b);
}

/* The panels' subtended angles and log distance ratios seen from (px, py) (influence.panel_terms):
   n of each, from the log r^2 to each node; scratch: 2 n + 1 doubles. */
static void panel_terms_row(const double *x, const double *y, long n, double px, double py, double *beta,
                            double *log_ratio, double *scratch)
{
    double *cross = scratch, *lr = scratch + n;
    for (long j = 0; j <= n; j++) {
        const double dx = x[j] - px, dy = y[j] - py;
        lr[j] = dx * dx + dy * dy;
    }
    for (long j = 0; j < n; j++) {
        const double dx0 = x[j] - px, dy0 = y[j] - py, dx1 = x[j + 1] - px, dy1 = y[j + 1] - py;
        cross[j] = dx0 * dy1 - dy0 * dx1;
        beta[j] = dx0 * dx1 + dy0 * dy1;
    }
    afc_log_n(lr, lr, n + 1);
    afc_atan2_n(cross, beta, beta, n);
    for (long j = 0; j < n; j++)
        log_ratio[j] = 0.5 * (lr[j] - lr[j + 1]);
}

/* The panels' moments len h_k / (k + 1) of the multipole (see afc_multipole_of), about the
   centre of the nodes' bounding box, or about `centre`'s centre with its radius (a coarser level,
   whose nodes are some of its nodes). */
static void body_moments(afc_body *b, const afc_body *centre)
{
    const long n = b->n;
    double xmin = b->x[0], xmax = b->x[0], ymin = b->y[0], ymax = b->y[0], r2max = 0.0;
    for (long i = 1; i <= n; i++) {
        xmin = fmin(xmin, b->x[i]), xmax = fmax(xmax, b->x[i]);
        ymin = fmin(ymin, b->y[i]), ymax = fmax(ymax, b->y[i]);
    }
    b->mp_x = 0.5 * (xmin + xmax), b->mp_y = 0.5 * (ymin + ymax);
    for (long i = 0; i <= n; i++) {
        const double dx = b->x[i] - b->mp_x, dy = b->y[i] - b->mp_y;
        r2max = fmax(r2max, dx * dx + dy * dy);
    }
    b->mp_radius = sqrt(r2max);
    if (centre)
        b->mp_x = centre->mp_x, b->mp_y = centre->mp_y, b->mp_radius = centre->mp_radius,
        r2max = centre->mp_radius * centre->mp_radius;
    double *re = b->mp, *im = re + MP_TERMS * n, *sum_re = im + MP_TERMS * n, *sum_im = sum_re + MP_TERMS;
    for (long i = 0; i < n; i++) {
        const afc_cplx bb = {b->x[i] - b->mp_x, b->y[i] - b->mp_y}, a = {b->x[i + 1] - b->mp_x, b->y[i + 1] - b->mp_y};
        afc_cplx h = {1.0, 0.0}, bk = {1.0, 0.0};
        for (long k = 0; k < MP_TERMS; k++) {
            if (k) {
                bk = (afc_cplx){bk.re * bb.re - bk.im * bb.im, bk.re * bb.im + bk.im * bb.re};
                h = (afc_cplx){a.re * h.re - a.im * h.im + bk.re, a.re * h.im + a.im * h.re + bk.im};
            }
            re[k * n + i] = b->length[i] * h.re / (double)(k + 1);
            im[k * n + i] = b->length[i] * h.im / (double)(k + 1);
        }
    }
    for (long k = 0; k < MP_TERMS; k++) {  /* over the vortex sheet */
        sum_re[k] = afc_sheet_sum(b, re + k * n);
        sum_im[k] = afc_sheet_sum(b, im + k * n);
    }
    /* The reach of k terms: the ratio q = radius / distance at which q^k / (1 - q) = 2^-53 (the
       bound of afc_multipole_of), by bisection with products only (the same on every machine). */
    const double eps = 1.0 / 9007199254740992.0;
    b->mp_reach[0] = HUGE_VAL;
    for (long k = 1; k <= MP_TERMS; k++) {
        double lo = 0.0, hi = k == MP_TERMS ? 1.0 / MP_FAR : 1.0;
        for (int it = 0; it < 60; it++) {
            const double q = 0.5 * (lo + hi);
            double qk = 1.0;
            for (long j = 0; j < k; j++)
                qk *= q;
            if (qk <= eps * (1.0 - q))
                lo = q;
            else
                hi = q;
        }
        const double reach = b->mp_radius / lo;
        b->mp_reach[k] = k == MP_TERMS ? fmin(reach * reach, MP_FAR * MP_FAR * r2max) : reach * reach;
    }
}

/* panel_steady.trailing_edge_shape: sqrt(s / (P / 2)) at the midpoints, s the arc length to the
   nearer end of the contour, P the perimeter. */
static void trailing_edge_shape(const double *length, long n, double *shape)
{
    const double half = 0.5 * afc_sum(length, n);
    double s = 0.0;
    for (long i = 0; i < n; i++) {
        s += length[i];
        const double m = s - 0.5 * length[i];
        shape[i] = sqrt(fmin(m, 2.0 * half - m) / half);
    }
}

/* panel_steady.paired_nodes: the nodes of the contour x, y (nodes) with its panels merged in pairs
   from each trailing edge forward, the leading edge the node nearest (0, 0), into ox, oy; their
   number. */
static long paired_nodes(const double *x, const double *y, long nodes, double *ox, double *oy)
{
    const long n = nodes - 1;
    long le = 0, count = 0;
    double best = INFINITY;
    for (long i = 0; i <= n; i++) {
        const double d = hypot(x[i], y[i]);
        if (d < best)
            best = d, le = i;
    }
    for (long i = 0; i <= n; i++)
        if ((i <= le && i % 2 == 0) || (i >= le && (n - i) % 2 == 0)) {
            if (ox)
                ox[count] = x[i], oy[count] = y[i];
            count++;
        }
    return count;
}

static const double RICHARDSON[AFC_LEVELS] = {8.0 / 3.0, -2.0, 1.0 / 3.0};  /* panel_steady.RICHARDSON */

long afc_body_level_sizes(const double *x, const double *y, long nodes, int extrapolated, long sizes[AFC_LEVELS])
{
    sizes[0] = nodes - 1;
    if (!extrapolated || nodes - 1 < AFC_MIN_EXTRAPOLATED)
        return 1;
    double *buf = malloc((size_t)(4 * nodes) * sizeof(double));
    if (!buf)
        return 0;
    double *cx = buf, *cy = buf + nodes, *nx = buf + 2 * nodes, *ny = buf + 3 * nodes;
    memcpy(cx, x, (size_t)nodes * sizeof(double));
    memcpy(cy, y, (size_t)nodes * sizeof(double));
    long m = nodes;
    for (long k = 1; k < AFC_LEVELS; k++) {
        m = paired_nodes(cx, cy, m, nx, ny);
        sizes[k] = m - 1;
        memcpy(cx, nx, (size_t)m * sizeof(double));
        memcpy(cy, ny, (size_t)m * sizeof(double));
    }
    free(buf);
    return AFC_LEVELS;
}

static afc_status body_make(const double *xc, const double *yc, long nodes, double chord, double delta,
                            const char *name, int shaped, const afc_body *centre, afc_body **out, afc_message *msg);

afc_status afc_body_new(const double *xc, const double *yc, long nodes, double chord, double delta, const char *name,
                        int extrapolated, afc_body **out, afc_message *msg)
{
    const int levelled = extrapolated && nodes - 1 >= AFC_MIN_EXTRAPOLATED;
    afc_body *b;
    afc_status st = body_make(xc, yc, nodes, chord, delta, name, levelled, NULL, &b, msg);
    if (st || !levelled) {
        *out = st ? NULL : b;
        return st;
    }
    *out = NULL;
    double *buf = malloc((size_t)(4 * nodes) * sizeof(double));
    if (!buf) {
        afc_body_free(b);
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the panel levels of %ld nodes", nodes);
    }
    double *cx = buf, *cy = buf + nodes, *nx = buf + 2 * nodes, *ny = buf + 3 * nodes;
    memcpy(cx, xc, (size_t)nodes * sizeof(double));
    memcpy(cy, yc, (size_t)nodes * sizeof(double));
    long m = nodes;
    b->weight[0] = RICHARDSON[0];
    for (long k = 1; k < AFC_LEVELS; k++) {
        m = paired_nodes(cx, cy, m, nx, ny);
        afc_body *level;
        if ((st = body_make(nx, ny, m, chord, delta, name, 1, b, &level, msg))) {
            free(buf);
            afc_body_free(b);
            return st;
        }
        b->level[k] = level, b->weight[k] = RICHARDSON[k], b->n_levels = k + 1;
        memcpy(cx, nx, (size_t)m * sizeof(double));
        memcpy(cy, ny, (size_t)m * sizeof(double));
    }
    free(buf);
    *out = b;
    return AFC_OK;
}

static afc_status body_make(const double *xc, const double *yc, long nodes, double chord, double delta,
                            const char *name, int shaped, const afc_body *centre, afc_body **out, afc_message *msg)
{
    const long n = nodes - 1, nr = GL_POINTS;
    *out = NULL;
    afc_body *b = calloc(1, sizeof *b);
    /* arrays: x, y (n + 1 each); xm ym nx ny cos_t sin_t length src_c src_s vt minv_vn w_path w_at
       ell shape (n each); a_t, minv (n x n); ray_us (nr x n); ray_vs_sum (nr); mp (2 MP_TERMS (n + 1));
       2 n scratch */
    const size_t count = (size_t)(2 * (n + 1) + 19 * n + 1 + 2 * n * n + nr * n + nr + 2 * MP_TERMS * (n + 1));
    double *mem = b ? malloc(count * sizeof(double)) : NULL;
    long *piv = mem ? malloc((size_t)n * sizeof(long)) : NULL;
    if (!piv) {
        free(mem);
        free(b);
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for the panels of %ld nodes", nodes);
    }
    double *p = mem;
#define TAKE(field, size) (b->field = p, p += (size))
    TAKE(x, n + 1), TAKE(y, n + 1);
    TAKE(xm, n), TAKE(ym, n), TAKE(nx, n), TAKE(ny, n), TAKE(cos_t, n), TAKE(sin_t, n), TAKE(length, n);
    TAKE(src_c, n), TAKE(src_s, n), TAKE(vt, n), TAKE(minv_vn, n), TAKE(w_path, n), TAKE(w_at, n), TAKE(ell, n);
    TAKE(shape, n);
    TAKE(a_t, n * n), TAKE(minv, n * n), TAKE(ray_us, nr * n), TAKE(ray_vs_sum, nr);
    TAKE(mp, 2 * MP_TERMS * (n + 1));
    double *beta = p, *log_ratio = p + n, *scratch = p + 2 * n;  /* scratch rows: the last 4 n + 1 */
#undef TAKE
    b->piv = piv, b->n = n, b->nr = nr, b->delta = delta;
    b->n_levels = 1, b->level[0] = b, b->weight[0] = 1.0;
    double *x = b->x, *y = b->y;
    for (long i = 0; i <= n; i++)
        x[i] = xc[i] * chord, y[i] = yc[i] * chord;
    /* Panels.of */
    for (long i = 0; i < n; i++) {
        const double dx = x[i + 1] - x[i], dy = y[i + 1] - y[i];
        b->length[i] = hypot(dx, dy);
        b->cos_t[i] = dx / b->length[i], b->sin_t[i] = dy / b->length[i];
        b->xm[i] = 0.5 * (x[i] + x[i + 1]), b->ym[i] = 0.5 * (y[i] + y[i + 1]);
        b->nx[i] = -b->sin_t[i], b->ny[i] = b->cos_t[i];
        const double theta = atan2(dy, dx);
        b->src_c[i] = cos(theta) * INV_2PI, b->src_s[i] = sin(theta) * INV_2PI;
    }
    /* normal_tangential_source: a_n (into minv, inverted below), a_t at the midpoints, each seen
       from outside its own panel */
    for (long i = 0; i < n; i++) {
        panel_terms_row(x, y, n, b->xm[i], b->ym[i], beta, log_ratio, scratch);
        beta[i] = AFC_PI, log_ratio[i] = 0.0;
        double *an = b->minv + i * n, *at = b->a_t + i * n;
        const double si = b->sin_t[i], ci = b->cos_t[i];
        for (long j = 0; j < n; j++) {
            const double s = si * (b->cos_t[j] * INV_2PI) - ci * (b->sin_t[j] * INV_2PI);
            const double c = ci * (b->cos_t[j] * INV_2PI) + si * (b->sin_t[j] * INV_2PI);
            an[j] = c * beta[j] - s * log_ratio[j];
            at[j] = s * beta[j] + c * log_ratio[j];
        }
    }
    /* The vortex sheet: vn = -a_t @ shape, vt = a_n @ shape (vortex_velocity; sums for the uniform
       sheet); minv = inv(a_n); minv @ vn */
    if (shaped)
        trailing_edge_shape(b->length, n, b->shape);
    else
        b->shape = NULL;
    b->circ = b->shape ? afc_dot(b->shape, b->length, n) : afc_sum(b->length, n);
    for (long i = 0; i < n; i++) {
        b->vt[i] = afc_sheet_sum(b, b->minv + i * n);
        beta[i] = -afc_sheet_sum(b, b->a_t + i * n);
    }
    if (!afc_invert(b->minv, b->piv, n)) {
        afc_body_free(b);
        return afc_fail(msg, AFC_ERROR, "%s: singular source matrix (degenerate geometry)", name);
    }
    afc_matvec(b->minv, beta, b->minv_vn, n, n);
    b->perimeter = afc_sum(b->length, n);
    for (long i = 0; i + 1 < n; i++)
        b->ell[i] = 0.5 * (b->length[i] + b->length[i + 1]);
    for (long i = 0; i < n; i++) {
        double w = 0.0;
        if (i < n - 1)
            w += 0.5 * b->ell[i];
        if (i > 0)
            w += 0.5 * b->ell[i - 1];
        b->w_path[i] = w;
    }
    for (long j = 0; j < n; j++)
        b->w_at[j] = 0.0;
    for (long i = 0; i < n; i++)  /* w @ a_t */
        for (long j = 0; j < n; j++)
            b->w_at[j] += b->w_path[i] * b->a_t[i * n + j];
    b->w_vt = afc_dot(b->w_path, b->vt, n);
    b->te_x = 0.5 * (x[0] + x[n]), b->te_y = 0.5 * (y[0] + y[n]);
    /* area, centroid and polar second moment of the contour (shoelace; clockwise nodes) */
    double s_cross = 0.0, s_x = 0.0, s_y = 0.0, s_j = 0.0;
    for (long i = 0; i < n; i++) {
        const double cr = x[i] * y[i + 1] - x[i + 1] * y[i];
        s_cross += cr;
        s_x += (x[i] + x[i + 1]) * cr;
        s_y += (y[i] + y[i + 1]) * cr;
        s_j += (x[i] * x[i] + x[i] * x[i + 1] + x[i + 1] * x[i + 1] + y[i] * y[i] + y[i] * y[i + 1] +
                y[i + 1] * y[i + 1]) * cr;
    }
    b->area = -0.5 * s_cross;
    b->xc = s_x / (-6.0 * b->area), b->yc = s_y / (-6.0 * b->area);
    b->j_c = -s_j / 12.0 - b->area * (b->xc * b->xc + b->yc * b->yc);
    /* the leading edge: the node nearest (0, 0) in chord units */
    double best = INFINITY;
    for (long i = 0; i <= n; i++) {
        const double d = hypot(xc[i], yc[i]);
        if (d < best)
            best = d, b->le = i;
    }
    for (long r = 0; r < nr; r++) {
        b->ray_x[r] = x[b->le] - 0.5 * chord * (1.0 / AFC_GL_T[r] - 1.0);
        b->ray_y[r] = y[b->le];
        panel_terms_row(x, y, n, b->ray_x[r], b->ray_y[r], beta, log_ratio, scratch);
        for (long j = 0; j < n; j++) {
            b->ray_us[r * n + j] = log_ratio[j] * b->src_c[j] - beta[j] * b->src_s[j];
            beta[j] = log_ratio[j] * b->src_s[j] + beta[j] * b->src_c[j];  /* vs, in the row it came from */
        }
        b->ray_vs_sum[r] = afc_sheet_sum(b, beta);
    }
    body_moments(b, centre);
    *out = b;
    return AFC_OK;
}

void afc_body_solve(const afc_body *b, const double *v, double *out)
{
    afc_matvec(b->minv, v, out, b->n, b->n);
}

void afc_panels_at_point(const afc_body *b, double px, double py, double *pu, double *pv, double *scratch)
{
    const long n = b->n;
    double *r2 = scratch, *ratio = scratch + n + 1, *cross = scratch + 2 * n + 1;
    for (long j = 0; j <= n; j++) {
        const double dx = b->x[j] - px, dy = b->y[j] - py;
        r2[j] = dx * dx + dy * dy;
    }
    for (long j = 0; j < n; j++) {
        const double dx0 = b->x[j] - px, dy0 = b->y[j] - py, dx1 = b->x[j + 1] - px, dy1 = b->y[j + 1] - py;
        cross[j] = dx0 * dy1 - dy0 * dx1;
        pu[j] = dx0 * dx1 + dy0 * dy1;
        ratio[j] = r2[j] / r2[j + 1];
    }
    afc_atan2_n(cross, pu, cross, n);  /* beta */
    afc_log_n(ratio, ratio, n);
    for (long j = 0; j < n; j++) {
        const double beta = cross[j], log_ratio = 0.5 * ratio[j];
        pu[j] = INV_2PI * (log_ratio * b->cos_t[j] - beta * b->sin_t[j]);
        pv[j] = INV_2PI * (log_ratio * b->sin_t[j] + beta * b->cos_t[j]);
    }
}

int afc_body_is_far(const afc_body *b, double px, double py)
{
    const double dx = px - b->mp_x, dy = py - b->mp_y, r = MP_FAR * b->mp_radius;
    return dx * dx + dy * dy >= r * r;
}

/* The conjugate velocity of the panels (sources sigma_j, one clockwise vortex strength gamma) is
 * W = u - i v = 1/(2 pi) sum_j (sigma_j + i gamma) int_j ds / (z - zeta); with t = 1 / (z - z0),
 * 1 / (z - zeta) = sum_k (zeta - z0)^k t^(k+1), and over the straight panel from b to a
 * (relative to z0) int (zeta - z0)^k ds = len (a^(k+1) - b^(k+1)) / ((a - b)(k + 1)) =
 * len h_k / (k + 1), h_k = sum_m a^m b^(k-m) (h_k = a h_(k-1) + b^k: no difference of close
 * numbers). Beyond MP_FAR radii of every node, MP_TERMS terms leave out less than
 * (1/MP_FAR)^MP_TERMS / (1 - 1/MP_FAR) < 2^-53 of sum_j |sigma_j + i gamma| len_j / r, below the
 * rounding of the direct sum of the panels' terms, which it replaces (and their atan2 and log). */
long afc_multipole_terms(const afc_body *b, double px, double py)
{
    const double dx = px - b->mp_x, dy = py - b->mp_y, r2 = dx * dx + dy * dy;
    long lo = 1, hi = MP_TERMS;  /* the fewest terms whose reach the point is beyond */
    while (lo < hi) {
        const long mid = (lo + hi) / 2;
        if (r2 >= b->mp_reach[mid])
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

void afc_multipole_of(const afc_body *b, const double *sigma, double gamma, long terms, afc_cplx *m)
{
    const long n = b->n;
    const double *re = b->mp, *im = re + MP_TERMS * n, *sum_re = im + MP_TERMS * n, *sum_im = sum_re + MP_TERMS;
    for (long k = 0; k < terms; k++)
        m[k] = (afc_cplx){INV_2PI * (afc_dot(sigma, re + k * n, n) - gamma * sum_im[k]),
                          INV_2PI * (afc_dot(sigma, im + k * n, n) + gamma * sum_re[k])};
}

void afc_multipole_at(const afc_body *b, const afc_cplx *m, long terms, double px, double py, double *u, double *v)
{
    const double dx = px - b->mp_x, dy = py - b->mp_y, r2 = dx * dx + dy * dy;
    const afc_cplx t = {dx / r2, -dy / r2};
    afc_cplx acc = m[terms - 1];
    for (long k = terms - 2; k >= 0; k--)
        acc = (afc_cplx){acc.re * t.re - acc.im * t.im + m[k].re, acc.re * t.im + acc.im * t.re + m[k].im};
    acc = (afc_cplx){acc.re * t.re - acc.im * t.im, acc.re * t.im + acc.im * t.re};
    *u = acc.re;
    *v = -acc.im;
}

void afc_body_velocity_near(const afc_body *b, const double *sigma, double gamma, double px, double py, double *u,
                            double *v, double *scratch)
{
    const long n = b->n;
    double *ui = scratch, *vi = scratch + n, *lr = scratch + 2 * n;  /* lr: n + 1 */
    panel_terms_row(b->x, b->y, n, px, py, ui, vi, lr);  /* beta, log_ratio */
    for (long i = 0; i < n; i++) {
        const double beta = ui[i], log_ratio = vi[i];
        ui[i] = log_ratio * b->src_c[i] - beta * b->src_s[i];
        vi[i] = log_ratio * b->src_s[i] + beta * b->src_c[i];
    }
    *u = afc_dot(ui, sigma, n) + gamma * afc_sheet_sum(b, vi);
    *v = afc_dot(vi, sigma, n) - gamma * afc_sheet_sum(b, ui);
}
