/* Airfoil contours: NACA sections, coordinate files, checks, normalisation, re-panelling.
 *
 * The numpy reference: airfoil_model/naca.py, datfile.py, contour.py, geometry.py (the same
 * formulas and the same messages). Chord units, leading edge at (0, 0), trailing edge at
 * (1, 0), nodes clockwise from the trailing edge along the lower surface. */
#include "internal.h"

#include <errno.h>
#include <sys/stat.h>
#if defined(_WIN32)
#include <windows.h>
#endif

#define MIN_POINTS 5
#define DUPLICATE_TOL 1e-10
#define MAX_TE_GAP 0.02
#define MAX_PANELS 20000
#define MAX_FILE_BYTES (64L << 20)

void afc_airfoil_free(afc_airfoil *a)
{
    if (!a)
        return;
    free(a->x);
    free(a->y);
    a->x = a->y = NULL;
    a->n = 0;
}

static afc_status alloc_airfoil(afc_airfoil *a, long n, afc_message *msg)
{
    a->x = malloc((size_t)n * sizeof(double));
    a->y = malloc((size_t)n * sizeof(double));
    a->n = n;
    if (!a->x || !a->y) {
        afc_airfoil_free(a);
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory for an airfoil of %ld points", n);
    }
    return AFC_OK;
}

static afc_status check_panels(long n_panels, afc_message *msg)
{
    if (n_panels < 8)
        return afc_fail(msg, AFC_ERROR, "n_panels must be an integer >= 8, got %ld", n_panels);
    if (n_panels > MAX_PANELS)
        return afc_fail(msg, AFC_ERROR, "n_panels = %ld is beyond the supported 20000", n_panels);
    return AFC_OK;
}

/* ---------------------------------------------------------------- NACA (naca.py) */
static const double THICKNESS[4] = {0.2969, -0.1260, -0.3516, 0.2843};
static const double A4_OPEN = -0.1015, A4_CLOSED = -0.1036;
/* 5-digit mean lines for a design lift coefficient of 0.3, by P (index 1..5) */
static const double STANDARD_5[6][2] = {{0, 0}, {0.0580, 361.4}, {0.1260, 51.640}, {0.2025, 15.957},
                                        {0.2900, 6.643}, {0.3910, 3.230}};
static const double REFLEX_5[6][3] = {{0, 0, 0}, {0, 0, 0}, {0.1300, 51.990, 0.000764}, {0.2170, 15.793, 0.00677},
                                      {0.3180, 6.520, 0.0303}, {0.4410, 3.191, 0.1355}};

static int is_ascii_space(int c) { return c == ' ' || (c >= 0x09 && c <= 0x0d) || (c >= 0x1c && c <= 0x1f); }

/* parse_designation: the digits of "NACA 4415", "naca23012", ... into digits (6 bytes). */
static afc_status parse_designation(const char *name, char *digits, afc_message *msg)
{
    char shown[300];
    afc_repr_str(name, -1, shown, sizeof shown);
    const char *p = name;
    while (is_ascii_space(*p))
        p++;
    if ((p[0] == 'n' || p[0] == 'N') && (p[1] == 'a' || p[1] == 'A') && (p[2] == 'c' || p[2] == 'C') &&
        (p[3] == 'a' || p[3] == 'A'))
        p += 4;
    while (is_ascii_space(*p) || *p == '_' || *p == '-')
        p++;
    int k = 0;
    while (p[k] >= '0' && p[k] <= '9')
        k++;
    const char *rest = p + k;
    while (is_ascii_space(*rest))
        rest++;
    if ((k != 4 && k != 5) || *rest)
        return afc_fail(msg, AFC_ERROR, "unknown NACA designation %s: expected 4 or 5 digits, e.g. 'NACA4415' or "
                        "'NACA23012'", shown);
    memcpy(digits, p, (size_t)k);
    digits[k] = 0;
    if (digits[k - 2] == '0' && digits[k - 1] == '0')
        return afc_fail(msg, AFC_ERROR, "unknown NACA designation %s: zero thickness", shown);
    if (k == 5) {
        int pp = digits[1] - '0', s = digits[2] - '0';
        int ok = digits[0] != '0' && ((s == 0 && pp >= 1 && pp <= 5) || (s == 1 && pp >= 2 && pp <= 5));
        if (!ok)
            return afc_fail(msg, AFC_ERROR, "unknown NACA designation %s: 5-digit mean line '%.3s' is not tabulated",
                            shown, digits);
    }
    return AFC_OK;
}

static double thickness(double x, double t, int closed_te)
{
    const double a4 = closed_te ? A4_CLOSED : A4_OPEN;
    return 5.0 * t * (THICKNESS[0] * sqrt(x) + x * (THICKNESS[1] + x * (THICKNESS[2] + x * (THICKNESS[3] + x * a4))));
}

static void camber(const char *d, double x, double *yc, double *dyc)
{
    if (strlen(d) == 4) {
        double m = (d[0] - '0') / 100.0, p = (d[1] - '0') / 10.0;
        if (m == 0.0 || p == 0.0) {
            *yc = *dyc = 0.0;
            return;
        }
        if (x < p) {
            *yc = m / (p * p) * (2 * p * x - x * x);
            *dyc = 2 * m / (p * p) * (p - x);
        } else {
            *yc = m / ((1 - p) * (1 - p)) * (1 - 2 * p + 2 * p * x - x * x);
            *dyc = 2 * m / ((1 - p) * (1 - p)) * (p - x);
        }
        return;
    }
    const double scale = (d[0] - '0') * 0.15 / 0.3;
    const int p = d[1] - '0';
    if (d[2] == '0') {
        const double m = STANDARD_5[p][0], k1 = STANDARD_5[p][1];
        if (x < m) {
            *yc = k1 / 6 * (x * x * x - 3 * m * x * x + m * m * (3 - m) * x);
            *dyc = k1 / 6 * (3 * x * x - 6 * m * x + m * m * (3 - m));
        } else {
            *yc = k1 * (m * m * m) / 6 * (1 - x);
            *dyc = -k1 * (m * m * m) / 6;
        }
    } else {
        const double m = REFLEX_5[p][0], k1 = REFLEX_5[p][1], r = REFLEX_5[p][2];
        const double xm = x - m, om3 = (1 - m) * (1 - m) * (1 - m), m3 = m * m * m;
        if (x < m) {
            *yc = k1 / 6 * (xm * xm * xm - r * om3 * x - m3 * x + m3);
            *dyc = k1 / 6 * (3 * xm * xm - r * om3 - m3);
        } else {
            *yc = k1 / 6 * (r * xm * xm * xm - r * om3 * x - m3 * x + m3);
            *dyc = k1 / 6 * (3 * r * xm * xm - r * om3 - m3);
        }
    }
    *yc *= scale;
    *dyc *= scale;
}

/* np.linspace(0, pi, n + 1)[i] */
static double linspace_pi(long i, long n)
{
    return i == n ? AFC_PI : (double)i * (AFC_PI / (double)n);
}

/* naca.coordinates: the clockwise contour (n_panels + 1 points). */
static void naca_coordinates(const char *d, long n_panels, int closed_te, double *x, double *y)
{
    const long n_lower = n_panels / 2, n_upper = n_panels - n_lower;
    const double t = atoi(d + strlen(d) - 2) / 100.0;
    for (int surface = 0; surface < 2; surface++) {
        const long n = surface ? n_upper : n_lower;
        const double sign = surface ? 1.0 : -1.0;
        for (long i = 0; i <= n; i++) {
            double xc = 0.5 * (1.0 - cos(linspace_pi(i, n)));
            double yt = thickness(xc, t, closed_te), yc, dyc;
            camber(d, xc, &yc, &dyc);
            double th = atan(dyc);
            double px = xc - sign * yt * sin(th), py = yc + sign * yt * cos(th);
            long k = surface ? n_lower + i : n_lower - i;  /* lower reversed, then upper from its second */
            if (surface && i == 0)
                continue;
            x[k] = px;
            y[k] = py;
        }
    }
    if (closed_te) {
        x[0] = x[n_panels] = 1.0;
        y[0] = y[n_panels] = 0.5 * (y[0] + y[n_panels]);
    }
}

/* ------------------------------------------------------------ contour.py */
static double signed_area(const double *x, const double *y, long n)
{
    double a = 0.0, b = 0.0;
    for (long i = 0; i < n; i++) {
        long j = i + 1 < n ? i + 1 : 0;
        a += x[i] * y[j];
        b += x[j] * y[i];
    }
    return 0.5 * (a - b);
}

static double ptp(const double *v, long n)
{
    double lo = v[0], hi = v[0];
    for (long i = 1; i < n; i++) {
        if (v[i] < lo) lo = v[i];
        if (v[i] > hi) hi = v[i];
    }
    return hi - lo;
}

typedef struct {
    const double *key;
} sort_ctx;

/* Stable sort of indices by key (merge sort). */
static void sort_indices(long *idx, long *tmp, long n, const double *key)
{
    for (long w = 1; w < n; w *= 2) {
        for (long lo = 0; lo < n; lo += 2 * w) {
            long mid = lo + w < n ? lo + w : n, hi = lo + 2 * w < n ? lo + 2 * w : n, a = lo, b = mid, k = lo;
            while (a < mid && b < hi)
                tmp[k++] = key[idx[b]] < key[idx[a]] ? idx[b++] : idx[a++];
            while (a < mid)
                tmp[k++] = idx[a++];
            while (b < hi)
                tmp[k++] = idx[b++];
        }
        memcpy(idx, tmp, (size_t)n * sizeof(long));
    }
}

/* contour.segments_cross: the first pair (i < j) of non-adjacent panels of the polyline of m
   nodes that cross, in the numpy version's order; 1 if found, 0 if none, -1 out of memory. */
int afc_segments_cross(const double *x, const double *y, long m, long *pi, long *pj)
{
    const long n = m - 1;
    if (n < 1)
        return 0;
    double *box = malloc((size_t)(4 * n) * sizeof(double));
    long *order = malloc((size_t)(2 * n) * sizeof(long));
    if (!box || !order) {
        free(box);
        free(order);
        return -1;
    }
    double *xmin = box, *xmax = box + n, *ymin = box + 2 * n, *ymax = box + 3 * n;
    for (long i = 0; i < n; i++) {
        xmin[i] = fmin(x[i], x[i + 1]), xmax[i] = fmax(x[i], x[i + 1]);
        ymin[i] = fmin(y[i], y[i + 1]), ymax[i] = fmax(y[i], y[i + 1]);
        order[i] = i;
    }
    sort_indices(order, order + n, n, xmin);
    double scale = fmax(fmax(ptp(x, m), ptp(y, m)), 1e-300);
    int closed = hypot(x[m - 1] - x[0], y[m - 1] - y[0]) <= DUPLICATE_TOL * scale;
    int found = 0;
    for (long a = 0; a < n && !found; a++) {
        const long ia = order[a];
        /* searchsorted(xmin[order], xmax[ia], side="right") */
        long lo = 0, hi = n;
        while (lo < hi) {
            long mid = (lo + hi) / 2;
            if (xmin[order[mid]] <= xmax[ia])
                lo = mid + 1;
            else
                hi = mid;
        }
        for (long b = a + 1; b < lo; b++) {
            const long i = ia, j = order[b];
            if (!(ymin[i] <= ymax[j] && ymin[j] <= ymax[i] && labs(i - j) > 1))
                continue;
            if (closed && ((i == 0 && j == n - 1) || (j == 0 && i == n - 1)))
                continue;
#define ORIENT(ax, ay, bx, by, cx, cy) (((bx) - (ax)) * ((cy) - (ay)) - ((by) - (ay)) * ((cx) - (ax)))
            double d1 = ORIENT(x[i], y[i], x[i + 1], y[i + 1], x[j], y[j]);
            double d2 = ORIENT(x[i], y[i], x[i + 1], y[i + 1], x[j + 1], y[j + 1]);
            double d3 = ORIENT(x[j], y[j], x[j + 1], y[j + 1], x[i], y[i]);
            double d4 = ORIENT(x[j], y[j], x[j + 1], y[j + 1], x[i + 1], y[i + 1]);
#undef ORIENT
            if (d1 * d2 <= 0 && d3 * d4 <= 0) {
                *pi = i < j ? i : j;
                *pj = i < j ? j : i;
                found = 1;
                break;
            }
        }
    }
    free(box);
    free(order);
    return found;
}

/* "line L" or "point k" */
static const char *at(const long *lines, long k, char *buf)
{
    if (lines)
        sprintf(buf, "line %ld", lines[k]);
    else
        sprintf(buf, "point %ld", k);
    return buf;
}

/* contour.validate */
static afc_status validate(const double *x, const double *y, long n, const char *source, const long *lines,
                           afc_message *msg)
{
    char a[40], b[40], c[40], d[40], rx[40], ry[40];
    if (n < MIN_POINTS)
        return afc_fail(msg, AFC_ERROR, "%s: too few points (%ld); at least %d are needed", source, n, MIN_POINTS);
    for (long k = 0; k < n; k++)
        if (!isfinite(x[k]) || !isfinite(y[k]))
            return afc_fail(msg, AFC_ERROR, "%s, %s: coordinate is NaN or infinite (%s, %s)", source, at(lines, k, a),
                            afc_repr(x[k], rx), afc_repr(y[k], ry));
    const double scale = fmax(ptp(x, n), ptp(y, n));
    if (scale <= DUPLICATE_TOL)
        return afc_fail(msg, AFC_ERROR, "%s: zero chord (all points coincide at (%s, %s))", source,
                        afc_repr(x[0], rx), afc_repr(y[0], ry));
    for (long k = 0; k + 1 < n; k++)
        if (hypot(x[k + 1] - x[k], y[k + 1] - y[k]) <= DUPLICATE_TOL * scale)
            return afc_fail(msg, AFC_ERROR, "%s, %s: duplicate consecutive point (%s, %s) repeats %s", source,
                            at(lines, k + 1, a), afc_repr(x[k + 1], rx), afc_repr(y[k + 1], ry), at(lines, k, b));
    const double te_gap = hypot(x[n - 1] - x[0], y[n - 1] - y[0]);
    const double xt = 0.5 * (x[0] + x[n - 1]), yt = 0.5 * (y[0] + y[n - 1]);
    double chord = 0.0;
    for (long k = 0; k < n; k++)
        chord = fmax(chord, hypot(x[k] - xt, y[k] - yt));
    if (chord <= DUPLICATE_TOL)
        return afc_fail(msg, AFC_ERROR, "%s: zero chord", source);
    if (te_gap > MAX_TE_GAP * chord)
        return afc_fail(msg, AFC_ERROR, "%s: contour does not close: trailing-edge gap %.4g chord between the first "
                        "and last points exceeds %g", source, te_gap / chord, MAX_TE_GAP);
    long i, j;
    int cross = afc_segments_cross(x, y, n, &i, &j);
    if (cross < 0)
        return afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory checking the contour", source);
    if (cross)
        return afc_fail(msg, AFC_ERROR, "%s: surfaces cross: the panel from %s to %s crosses the panel from %s to %s",
                        source, at(lines, i, a), at(lines, i + 1, b), at(lines, j, c), at(lines, j + 1, d));
    return AFC_OK;
}

/* ------------------------------------------------------------- geometry.py */
/* numpy's complex division of (ar + i ai) by (br + i bi) */
static void cdiv(double ar, double ai, double br, double bi, double *qr, double *qi)
{
    if (fabs(br) >= fabs(bi)) {
        if (br == 0.0 && bi == 0.0) {
            *qr = ar / fabs(br), *qi = ai / fabs(br);
            return;
        }
        double rat = bi / br, scl = 1.0 / (br + bi * rat);
        *qr = (ar + ai * rat) * scl, *qi = (ai - ar * rat) * scl;
    } else {
        double rat = br / bi, scl = 1.0 / (bi + br * rat);
        *qr = (ar * rat + ai) * scl, *qi = (ai * rat - ar) * scl;
    }
}

/* The contour made to run from LE (0, 0) at node le to TE (1, 0) by one complex division, with
   _exact_ends. */
static void to_unit_chord(double *x, double *y, long n, long le, double zt_re, double zt_im, int closed)
{
    const double x0 = x[le], y0 = y[le];
    for (long i = 0; i < n; i++)
        cdiv(x[i] - x0, y[i] - y0, zt_re, zt_im, x + i, y + i);
    x[le] = y[le] = 0.0;
    if (closed) {
        x[0] = x[n - 1] = 1.0;
        y[0] = y[n - 1] = 0.0;
    }
}

/* _normalise: LE (the node farthest from the TE midpoint) to (0, 0), the TE midpoint to (1, 0). */
static void normalise(double *x, double *y, long n)
{
    const double xt = 0.5 * (x[0] + x[n - 1]), yt = 0.5 * (y[0] + y[n - 1]);
    long k = 0;
    double best = -1.0;
    for (long i = 0; i < n; i++) {
        double d = hypot(x[i] - xt, y[i] - yt);
        if (d > best)
            best = d, k = i;
    }
    const int closed = x[0] == x[n - 1] && y[0] == y[n - 1];
    to_unit_chord(x, y, n, k, xt - x[k], yt - y[k], closed);
}

/* A not-a-knot cubic spline (scipy.interpolate.CubicSpline's default) of y over the strictly
   increasing x (n >= 4 points): the piecewise coefficients c[4][n - 1]. */
typedef struct {
    long n;
    const double *x;
    double *c;  /* c[k * (n - 1) + i], k = 0 (cubic) .. 3 (constant) */
} spline;

static int spline_fit(spline *sp, const double *x, const double *y, long n)
{
    const long m = n - 1;
    double *mem = malloc((size_t)(9 * n + 4 * m) * sizeof(double));
    if (!mem)
        return 0;
    double *dx = mem, *slope = dx + n, *diag = slope + n, *up = diag + n, *up2 = up + n, *low = up2 + n;
    double *rhs = low + n, *s = rhs + n, *spare = s + n;
    (void)spare;
    sp->n = n, sp->x = x, sp->c = mem + 9 * n;
    for (long i = 0; i < m; i++) {
        dx[i] = x[i + 1] - x[i];
        slope[i] = (y[i + 1] - y[i]) / dx[i];
    }
    /* The tridiagonal system for the slopes s (scipy's banded form, solved with partial pivoting
       like LAPACK's gbsv: row i holds low[i] s[i-1] + diag[i] s[i] + up[i] s[i+1] + up2[i] s[i+2]). */
    for (long i = 1; i < n - 1; i++) {
        diag[i] = 2 * (dx[i - 1] + dx[i]);
        up[i] = dx[i - 1];
        low[i] = dx[i];
        rhs[i] = 3 * (dx[i] * slope[i - 1] + dx[i - 1] * slope[i]);
        up2[i] = 0.0;
    }
    {
        double d = x[2] - x[0];
        diag[0] = dx[1], up[0] = d, up2[0] = 0.0, low[0] = 0.0;
        rhs[0] = ((dx[0] + 2 * d) * dx[1] * slope[0] + dx[0] * dx[0] * slope[1]) / d;
        d = x[n - 1] - x[n - 3];
        diag[n - 1] = dx[n - 3], low[n - 1] = d, up[n - 1] = 0.0, up2[n - 1] = 0.0;
        rhs[n - 1] = (dx[n - 2] * dx[n - 2] * slope[n - 3] + (2 * d + dx[n - 2]) * dx[n - 3] * slope[n - 2]) / d;
    }
    for (long i = 0; i < n - 1; i++) {
        /* pivot between row i and row i + 1 (the only other one with a term in column i) */
        if (fabs(low[i + 1]) > fabs(diag[i])) {
            double t;
            t = diag[i], diag[i] = low[i + 1], low[i + 1] = t;
            t = up[i], up[i] = diag[i + 1], diag[i + 1] = t;
            t = up2[i], up2[i] = up[i + 1], up[i + 1] = t;
            t = rhs[i], rhs[i] = rhs[i + 1], rhs[i + 1] = t;
        }
        double f = low[i + 1] / diag[i];
        low[i + 1] = 0.0;
        diag[i + 1] -= f * up[i];
        up[i + 1] -= f * up2[i];
        rhs[i + 1] -= f * rhs[i];
    }
    for (long i = n - 1; i >= 0; i--) {
        double v = rhs[i];
        if (i + 1 < n)
            v -= up[i] * s[i + 1];
        if (i + 2 < n)
            v -= up2[i] * s[i + 2];
        s[i] = v / diag[i];
    }
    /* CubicHermiteSpline's coefficients */
    for (long i = 0; i < m; i++) {
        double t = (s[i] + s[i + 1] - 2 * slope[i]) / dx[i];
        sp->c[i] = t / dx[i];
        sp->c[m + i] = (slope[i] - s[i]) / dx[i] - t;
        sp->c[2 * m + i] = s[i];
        sp->c[3 * m + i] = y[i];
    }
    /* keep the coefficients, drop the rest */
    memmove(mem, sp->c, (size_t)(4 * m) * sizeof(double));
    double *c = realloc(mem, (size_t)(4 * m) * sizeof(double));
    sp->c = c ? c : mem;
    return 1;
}

/* scipy's PPoly evaluation: the interval x[i] <= t < x[i + 1] (the last one at the end, the
   end ones beyond), then sum_k c_k (t - x_i)^(3 - k). */
static double spline_at(const spline *sp, double t)
{
    const long m = sp->n - 1;
    long lo = 0, hi = m;
    if (t >= sp->x[m])
        lo = m - 1;
    else if (t >= sp->x[0]) {
        while (hi - lo > 1) {
            long mid = (lo + hi) / 2;
            if (sp->x[mid] <= t)
                lo = mid;
            else
                hi = mid;
        }
    }
    const double s = t - sp->x[lo];
    double res = 0.0, z = 1.0;
    for (int kp = 0; kp < 4; kp++) {
        res = res + sp->c[(3 - kp) * m + lo] * z;
        if (kp < 3)
            z *= s;
    }
    return res;
}

typedef struct {
    spline sx, sy;
    double xt, yt;
} le_search;

static double le_objective(const le_search *q, double t)
{
    double dx = spline_at(&q->sx, t) - q->xt, dy = spline_at(&q->sy, t) - q->yt;
    return -(dx * dx + dy * dy);
}

/* scipy.optimize.minimize_scalar(method="bounded") (fminbound) on [x1, x2]. */
static double fminbound(const le_search *q, double x1, double x2, double xatol, long maxfun)
{
    const double sqrt_eps = sqrt(2.2e-16), golden_mean = 0.5 * (3.0 - sqrt(5.0));
    double a = x1, b = x2, fulc = a + golden_mean * (b - a), nfc = fulc, xf = fulc;
    double rat = 0.0, e = 0.0, x = xf, fx = le_objective(q, x), fu;
    long num = 1;
    double ffulc = fx, fnfc = fx, xm = 0.5 * (a + b);
    double tol1 = sqrt_eps * fabs(xf) + xatol / 3.0, tol2 = 2.0 * tol1;
    while (fabs(xf - xm) > (tol2 - 0.5 * (b - a))) {
        int golden = 1;
        if (fabs(e) > tol1) {
            golden = 0;
            double r = (xf - nfc) * (fx - ffulc), qq = (xf - fulc) * (fx - fnfc);
            double p = (xf - fulc) * qq - (xf - nfc) * r;
            qq = 2.0 * (qq - r);
            if (qq > 0.0)
                p = -p;
            qq = fabs(qq);
            r = e;
            e = rat;
            if (fabs(p) < fabs(0.5 * qq * r) && p > qq * (a - xf) && p < qq * (b - xf)) {
                rat = (p + 0.0) / qq;
                x = xf + rat;
                if ((x - a) < tol2 || (b - x) < tol2) {
                    double si = (xm - xf > 0) - (xm - xf < 0) + ((xm - xf) == 0);
                    rat = tol1 * si;
                }
            } else {
                golden = 1;
            }
        }
        if (golden) {
            e = xf >= xm ? a - xf : b - xf;
            rat = golden_mean * e;
        }
        double si = (rat > 0) - (rat < 0) + (rat == 0);
        x = xf + si * fmax(fabs(rat), tol1);
        fu = le_objective(q, x);
        num += 1;
        if (fu <= fx) {
            if (x >= xf)
                a = xf;
            else
                b = xf;
            fulc = nfc, ffulc = fnfc;
            nfc = xf, fnfc = fx;
            xf = x, fx = fu;
        } else {
            if (x < xf)
                a = x;
            else
                b = x;
            if (fu <= fnfc || nfc == xf) {
                fulc = nfc, ffulc = fnfc;
                nfc = x, fnfc = fu;
            } else if (fu <= ffulc || fulc == xf || fulc == nfc) {
                fulc = x, ffulc = fu;
            }
        }
        xm = 0.5 * (a + b);
        tol1 = sqrt_eps * fabs(xf) + xatol / 3.0;
        tol2 = 2.0 * tol1;
        if (num >= maxfun)
            break;
    }
    return xf;
}

/* _cosine_params: n + 1 parameters from s0 to s1, clustered at both ends */
static double cosine_param(double s0, double s1, long i, long n)
{
    return s0 + (s1 - s0) * 0.5 * (1.0 - cos(linspace_pi(i, n)));
}

/* _repanel: the normalised contour (n nodes) re-panelled along a chord-length parametric cubic
   spline into n_panels + 1 nodes xo, yo. */
static afc_status repanel(const double *x, const double *y, long n, long n_panels, double *xo, double *yo,
                          afc_message *msg)
{
    double *s = malloc((size_t)n * sizeof(double));
    le_search q = {{0, NULL, NULL}, {0, NULL, NULL}, 0.0, 0.0};
    if (!s)
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory re-panelling");
    s[0] = 0.0;
    for (long i = 1; i < n; i++)
        s[i] = s[i - 1] + hypot(x[i] - x[i - 1], y[i] - y[i - 1]);
    if (!spline_fit(&q.sx, s, x, n) || !spline_fit(&q.sy, s, y, n)) {
        free(q.sx.c);
        free(s);
        return afc_fail(msg, AFC_NO_MEMORY, "out of memory re-panelling");
    }
    long k = 0;
    double best = INFINITY;
    for (long i = 0; i < n; i++) {
        double d = hypot(x[i], y[i]);
        if (d < best)
            best = d, k = i;
    }
    double lo = s[k - 1 > 0 ? k - 1 : 0], hi = s[k + 1 < n - 1 ? k + 1 : n - 1];
    q.xt = 0.5 * (x[0] + x[n - 1]), q.yt = 0.5 * (y[0] + y[n - 1]);
    const double s_le = fminbound(&q, lo, hi, 1e-12, 500);
    const long n_lower = n_panels / 2, n_upper = n_panels - n_lower;
    for (long i = 0; i <= n_panels; i++) {
        double t = i <= n_lower ? cosine_param(0.0, s_le, i, n_lower)
                                : cosine_param(s_le, s[n - 1], i - n_lower, n_upper);
        xo[i] = spline_at(&q.sx, t);
        yo[i] = spline_at(&q.sy, t);
    }
    free(q.sx.c);
    free(q.sy.c);
    free(s);
    const long m = n_panels + 1, le = n_lower;
    const int closed = x[0] == x[n - 1] && y[0] == y[n - 1];
    to_unit_chord(xo, yo, m, le, 0.5 * (xo[0] + xo[m - 1]) - xo[le], 0.5 * (yo[0] + yo[m - 1]) - yo[le], closed);
    return AFC_OK;
}

afc_status afc_airfoil_points(const double *x, const double *y, long n, const char *name, const char *source,
                              const long *lines, long n_panels, afc_airfoil *out, afc_message *msg)
{
    memset(out, 0, sizeof *out);
    source = source ? source : name;
    afc_status st = validate(x, y, n, source, lines, msg);
    if (st)
        return st;
    afc_airfoil raw = {0, NULL, NULL, ""};
    if ((st = alloc_airfoil(&raw, n, msg)))
        return st;
    const int reverse = signed_area(x, y, n) > 0.0;  /* counter-clockwise (Selig order) */
    for (long i = 0; i < n; i++) {
        raw.x[i] = x[reverse ? n - 1 - i : i];
        raw.y[i] = y[reverse ? n - 1 - i : i];
    }
    normalise(raw.x, raw.y, n);
    if (n_panels > 0) {
        if ((st = check_panels(n_panels, msg)) || (st = alloc_airfoil(out, n_panels + 1, msg))) {
            afc_airfoil_free(&raw);
            return st;
        }
        st = repanel(raw.x, raw.y, n, n_panels, out->x, out->y, msg);
        afc_airfoil_free(&raw);
        if (st) {
            afc_airfoil_free(out);
            return st;
        }
    } else {
        *out = raw;
    }
    snprintf(out->name, sizeof out->name, "%s", name);
    if ((st = validate(out->x, out->y, out->n, source, NULL, msg)))
        afc_airfoil_free(out);
    return st;
}

afc_status afc_airfoil_naca(const char *designation, long n_panels, int closed_te, afc_airfoil *out,
                            afc_message *msg)
{
    char digits[8], label[32];
    memset(out, 0, sizeof *out);
    afc_status st = parse_designation(designation, digits, msg);
    if (st || (st = check_panels(n_panels, msg)) || (st = alloc_airfoil(out, n_panels + 1, msg)))
        return st;
    naca_coordinates(digits, n_panels, closed_te, out->x, out->y);
    snprintf(label, sizeof label, "NACA %s", digits);
    snprintf(out->name, sizeof out->name, "%s", label);
    if ((st = validate(out->x, out->y, out->n, label, NULL, msg)))
        afc_airfoil_free(out);
    return st;
}

/* -------------------------------------------------------------- datfile.py */
/* Text as code points: the file decoded as UTF-8 with replacement. */
typedef struct {
    unsigned long *c;
    long n;
} chars;

static int is_line_break(unsigned long c)
{
    return c == '\n' || c == '\r' || c == 0x0b || c == 0x0c || c == 0x1c || c == 0x1d || c == 0x1e || c == 0x85 ||
           c == 0x2028 || c == 0x2029;
}

/* float() of one token (code points c[0..n)): Python's grammar, underscores between digits. */
static int py_float(const unsigned long *c, long n, double *value)
{
    char buf[400];
    long k = 0;
    if (n <= 0 || n >= (long)sizeof buf)
        return 0;
    for (long i = 0; i < n; i++) {
        if (c[i] > 0x7f || c[i] == 0)
            return 0;
        if (c[i] == '_') {  /* only between two digits */
            if (i == 0 || i == n - 1 || !(c[i - 1] >= '0' && c[i - 1] <= '9') || !(c[i + 1] >= '0' && c[i + 1] <= '9'))
                return 0;
            continue;
        }
        buf[k++] = (char)c[i];
    }
    buf[k] = 0;
    const char *p = buf;
    if (*p == '+' || *p == '-')
        p++;
    static const char *const words[] = {"inf", "infinity", "nan"};
    for (int w = 0; w < 3; w++) {
        size_t len = strlen(words[w]), i = 0;
        if (strlen(p) != len)
            continue;
        for (; i < len && (p[i] | 0x20) == words[w][i]; i++) {
        }
        if (i == len) {
            *value = w == 2 ? NAN : (buf[0] == '-' ? -INFINITY : INFINITY);
            return 1;
        }
    }
    int digits = 0;
    while (*p >= '0' && *p <= '9')
        p++, digits++;
    if (*p == '.') {
        p++;
        while (*p >= '0' && *p <= '9')
            p++, digits++;
    }
    if (!digits)
        return 0;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        int e = 0;
        while (*p >= '0' && *p <= '9')
            p++, e++;
        if (!e)
            return 0;
    }
    if (*p)
        return 0;
    *value = strtod(buf, NULL);
    return 1;
}

/* _numbers: the numbers of a stripped line (commas are spaces), or -1 if one is not a number;
   up to cap of them stored. */
static long numbers(const unsigned long *c, long n, double *out, long cap)
{
    long count = 0, i = 0;
    while (i < n) {
        while (i < n && (afc_is_space(c[i]) || c[i] == ','))
            i++;
        if (i >= n)
            break;
        long j = i;
        while (j < n && !(afc_is_space(c[j]) || c[j] == ','))
            j++;
        double v;
        if (!py_float(c + i, j - i, &v))
            return -1;
        if (count < cap)
            out[count] = v;
        count++;
        i = j;
    }
    return count;
}

/* UTF-8 of code points (at most n - 1 bytes) */
static void to_utf8(const unsigned long *c, long k, char *out, size_t n)
{
    size_t j = 0;
    for (long i = 0; i < k; i++) {
        char tmp[4];
        size_t len = afc_put_utf8(c[i], tmp);
        if (j + len >= n)
            break;
        memcpy(out + j, tmp, len);
        j += len;
    }
    out[j] = 0;
}

typedef struct {
    long start, len, lineno;
} line_span;

/* The file at a UTF-8 path opened for reading (NULL with errno set), or *is_dir. FMI strings are
   UTF-8: on Windows the path goes through UTF-16 (_wfopen), as fopen would read it in the ANSI
   code page. */
static FILE *open_path(const char *path, int *is_dir)
{
    errno = 0;
#if defined(_WIN32)
    wchar_t wide[4096];
    if (!MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, path, -1, wide, (int)(sizeof wide / sizeof *wide))) {
        errno = ENOENT;
        return NULL;
    }
    struct _stat64 info;
    if (_wstat64(wide, &info) == 0 && (info.st_mode & _S_IFDIR)) {
        *is_dir = 1;
        return NULL;
    }
    errno = 0;
    return _wfopen(wide, L"rb");
#else
    struct stat info;
    if (stat(path, &info) == 0 && S_ISDIR(info.st_mode)) {
        *is_dir = 1;
        return NULL;
    }
    errno = 0;
    return fopen(path, "rb");
#endif
}

/* read_dat: the file's title (or stem), its points as one contour and their line numbers. */
static afc_status read_dat(const char *path, char *name, size_t name_size, double **px, double **py, long **plines,
                           long *pn, afc_message *msg)
{
    char shown[4200];
    *px = *py = NULL;
    *plines = NULL;
    int is_dir = 0;
    FILE *f = open_path(path, &is_dir);
    if (is_dir)
        return afc_fail(msg, AFC_ERROR, "%s: cannot read airfoil file (%s)", path, strerror(EISDIR));
    if (!f)
        return afc_fail(msg, AFC_ERROR, "%s: cannot read airfoil file (%s)", path, strerror(errno ? errno : ENOENT));
    size_t cap = 1 << 16, n = 0;
    char *bytes = malloc(cap + 1);
    while (bytes) {
        size_t got = fread(bytes + n, 1, cap - n, f);
        n += got;
        if (n < cap)
            break;
        if (cap >= (size_t)MAX_FILE_BYTES) {
            free(bytes);
            fclose(f);
            return afc_fail(msg, AFC_ERROR, "%s: cannot read airfoil file (larger than %ld MiB)", path,
                            MAX_FILE_BYTES >> 20);
        }
        char *grown = realloc(bytes, 2 * cap + 1);
        if (!grown) {
            free(bytes);
            bytes = NULL;
            break;
        }
        bytes = grown, cap *= 2;
    }
    int read_error = ferror(f);
    fclose(f);
    if (!bytes)
        return afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory reading the file", path);
    if (read_error) {
        free(bytes);
        return afc_fail(msg, AFC_ERROR, "%s: cannot read airfoil file (%s)", path, strerror(EIO));
    }
    bytes[n] = 0;
    chars text = {malloc((n + 1) * sizeof(unsigned long)), 0};
    line_span *lines = malloc((n / 1 + 2) * sizeof(line_span));
    if (!text.c || !lines) {
        free(bytes), free(text.c), free(lines);
        return afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory reading the file", path);
    }
    for (const char *p = bytes, *end = bytes + n; p < end;) {
        if (*p == 0) {  /* NUL is a character of the text too */
            text.c[text.n++] = 0;
            p++;
            continue;
        }
        text.c[text.n++] = afc_next_char(&p);
    }
    free(bytes);
    /* splitlines (universal newlines: \r\n is one break), then strip each, keep non-empty */
    long n_lines = 0, lineno = 0;
    for (long i = 0; i <= text.n;) {
        long j = i;
        while (j < text.n && !is_line_break(text.c[j]))
            j++;
        if (j == text.n && i == text.n)
            break;
        lineno++;
        long a = i, b = j;
        while (a < b && afc_is_space(text.c[a]))
            a++;
        while (b > a && afc_is_space(text.c[b - 1]))
            b--;
        if (b > a)
            lines[n_lines++] = (line_span){a, b - a, lineno};
        if (j < text.n && text.c[j] == '\r' && j + 1 < text.n && text.c[j + 1] == '\n')
            j++;
        i = j + 1;
    }
    afc_status st = AFC_OK;
    /* the stem of the path */
    {
        const char *base = path, *p;
        for (p = path; *p; p++)
            if (*p == '/' || *p == '\\')
                base = p + 1;
        const char *dot = strrchr(base, '.');
        size_t len = dot && dot != base ? (size_t)(dot - base) : strlen(base);
        snprintf(name, name_size, "%.*s", (int)len, base);
    }
    long first = 0;
    double vals[2];
    if (n_lines == 0) {
        st = afc_fail(msg, AFC_ERROR, "%s: empty file", path);
        goto done;
    }
    if (numbers(text.c + lines[0].start, lines[0].len, vals, 2) < 0) {
        to_utf8(text.c + lines[0].start, lines[0].len, name, name_size);
        first = 1;
    }
    if (first >= n_lines) {
        st = afc_fail(msg, AFC_ERROR, "%s: no coordinates after the title line", path);
        goto done;
    }
    long m = n_lines - first;
    double *x = malloc((size_t)m * sizeof(double)), *y = malloc((size_t)m * sizeof(double));
    long *ln = malloc((size_t)m * sizeof(long));
    if (!x || !y || !ln) {
        free(x), free(y), free(ln);
        st = afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory reading the file", path);
        goto done;
    }
    for (long r = 0; r < m; r++) {
        const line_span *s = &lines[first + r];
        long count = numbers(text.c + s->start, s->len, vals, 2);
        if (count < 0) {
            afc_repr_chars(text.c + s->start, s->len < 60 ? s->len : 60, shown, sizeof shown);
            st = afc_fail(msg, AFC_ERROR, "%s:%ld: non-numeric line %s", path, s->lineno, shown);
        } else if (count != 2) {
            st = afc_fail(msg, AFC_ERROR, "%s:%ld: expected two numbers 'x y', found %ld", path, s->lineno, count);
        }
        if (st) {
            free(x), free(y), free(ln);
            goto done;
        }
        x[r] = vals[0], y[r] = vals[1], ln[r] = s->lineno;
    }
    /* Lednicer: the first numeric line gives the two point counts */
    double nu = x[0], nl = y[0];
    if (nu >= 2 && nl >= 2 && isfinite(nu) && isfinite(nl) && nu == floor(nu) && nl == floor(nl)) {
        if (nu + nl != (double)(m - 1)) {
            st = afc_fail(msg, AFC_ERROR, "%s:%ld: Lednicer header announces %.0f + %.0f points, the file has %ld", path,
                          ln[0], nu, nl, m - 1);
            free(x), free(y), free(ln);
            goto done;
        }
        const long ku = (long)nu, kl = (long)nl;
        double *xs = malloc((size_t)m * sizeof(double)), *ys = malloc((size_t)m * sizeof(double));
        long *ls = malloc((size_t)m * sizeof(long));
        if (!xs || !ys || !ls) {
            free(x), free(y), free(ln), free(xs), free(ys), free(ls);
            st = afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory reading the file", path);
            goto done;
        }
        long c = 0;
        for (long i = ku; i >= 1; i--)  /* the upper surface reversed: TE -> LE */
            xs[c] = x[i], ys[c] = y[i], ls[c] = ln[i], c++;
        long lo = 1 + ku;
        const double spread = ptp(x + 1, m - 1);
        if (kl > 0 && hypot(xs[c - 1] - x[lo], ys[c - 1] - y[lo]) <= 1e-12 * fmax(spread, 1e-300))
            lo++;  /* both blocks start at the leading edge: that point once */
        for (long i = lo; i < m; i++)
            xs[c] = x[i], ys[c] = y[i], ls[c] = ln[i], c++;
        free(x), free(y), free(ln);
        x = xs, y = ys, ln = ls, m = c;
    }
    *px = x, *py = y, *plines = ln, *pn = m;
done:
    free(text.c);
    free(lines);
    return st;
}

afc_status afc_airfoil_file(const char *path, long n_panels, afc_airfoil *out, afc_message *msg)
{
    char name[256];
    double *x, *y;
    long *lines, n;
    memset(out, 0, sizeof *out);
    afc_status st = read_dat(path, name, sizeof name, &x, &y, &lines, &n, msg);
    if (st)
        return st;
    st = afc_airfoil_points(x, y, n, name, path, lines, n_panels, out, msg);
    free(x), free(y), free(lines);
    return st;
}

afc_status afc_airfoil_spec(const char *spec, long n_panels, afc_airfoil *out, afc_message *msg)
{
    struct stat info;
    size_t len = strlen(spec);
    int dat = len >= 4 && spec[len - 4] == '.' && ((spec[len - 3] | 0x20) == 'd' && (spec[len - 2] | 0x20) == 'a' &&
                                                   (spec[len - 1] | 0x20) == 't');
    int txt = len >= 4 && spec[len - 4] == '.' && ((spec[len - 3] | 0x20) == 't' && (spec[len - 2] | 0x20) == 'x' &&
                                                   (spec[len - 1] | 0x20) == 't');
    if (stat(spec, &info) == 0 || dat || txt)
        return afc_airfoil_file(spec, n_panels, out, msg);
    return afc_airfoil_naca(spec, n_panels > 0 ? n_panels : 200, 1, out, msg);
}
