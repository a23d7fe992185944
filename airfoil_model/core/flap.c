/* Trailing-edge flap deflection with the panel count unchanged (the numpy reference:
 * airfoil_model/flap.py, whose docstring explains the joint). Every node aft of the hinge is
 * rotated about the hinge, a point on the mean line, by delta (counter-clockwise positive:
 * trailing edge up); the few nodes near the hinge are placed on the composite surface (the
 * surface as it was up to its crossing with the rotated one, then the rotated one) at their
 * original fractions of arc length. */
#include "internal.h"

int afc_segments_cross(const double *x, const double *y, long m, long *pi, long *pj);

static double degrees(double rad) { return rad * (180.0 / AFC_PI); }

/* geometry.station_index: k of the aft-most crossing xs[k-1] < x <= xs[k], or -1. */
static long station_index(const double *xs, long n, double x)
{
    for (long k = n - 1; k >= 1; k--)
        if (xs[k - 1] < x && xs[k] >= x)
            return k;
    return -1;
}

static afc_status surface_height(const double *xs, const double *ys, long n, double x, const char *name, double *h,
                                 afc_message *msg)
{
    long k = station_index(xs, n, x);
    if (k < 1)
        return afc_fail(msg, AFC_ERROR, "%s: surface does not reach x = %g", name, x);
    double t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    *h = ys[k - 1] + t * (ys[k] - ys[k - 1]);
    return AFC_OK;
}

static void rotate(double x, double y, double cx, double cy, double c, double s, double *ox, double *oy)
{
    double dx = x - cx, dy = y - cy;
    *ox = cx + c * dx - s * dy;
    *oy = cy + s * dx + c * dy;
}

/* flap._crossing_nearest: the crossing of polylines a (na nodes) and b (nb) nearest to p. */
static int crossing_nearest(const double *ax, const double *ay, long na, const double *bx, const double *by, long nb,
                            double px, double py, long *oi, long *oj, double *ox, double *oy)
{
    int found = 0;
    double best = INFINITY;
    for (long i = 0; i + 1 < na; i++) {
        const double r0 = ax[i + 1] - ax[i], r1 = ay[i + 1] - ay[i];
        for (long j = 0; j + 1 < nb; j++) {
            const double s0 = bx[j + 1] - bx[j], s1 = by[j + 1] - by[j];
            const double den = r0 * s1 - r1 * s0, qp0 = bx[j] - ax[i], qp1 = by[j] - ay[i];
            if (den == 0)
                continue;
            const double t = (qp0 * s1 - qp1 * s0) / den, u = (qp0 * r1 - qp1 * r0) / den;
            if (!(t >= 0 && t <= 1 && u >= 0 && u <= 1))
                continue;
            const double hx = ax[i] + t * r0, hy = ay[i] + t * r1, d = hypot(hx - px, hy - py);
            if (d < best) {  /* argmin: the first of equal distances */
                best = d, found = 1;
                *oi = i, *oj = j, *ox = hx, *oy = hy;
            }
        }
    }
    return found;
}

/* _deflect_surface: one surface (n nodes, LE -> TE) with its flap rotated and its joint mended,
   into ox, oy. */
static afc_status deflect_surface(const double *xs, const double *ys, long n, double hx, double hy, double delta,
                                  double window, const char *name, double *ox, double *oy, afc_message *msg)
{
    const long k = station_index(xs, n, hx);
    long a = station_index(xs, n, hx - window) - 1, b = station_index(xs, n, hx + window);
    a = a < k - 2 ? a : k - 2;
    b = b > k + 1 ? b : k + 1;
    if (k < 2 || a < 1 || b > n - 2)
        return afc_fail(msg, AFC_ERROR, "%s: too few panels around the hinge at x = %g to deflect the flap; use "
                        "more panels", name, hx);
    const double c = cos(delta), s = sin(delta);
    for (long i = 0; i < n; i++) {
        if (i >= k)
            rotate(xs[i], ys[i], hx, hy, c, s, ox + i, oy + i);
        else
            ox[i] = xs[i], oy[i] = ys[i];
    }
    const long m = b - a + 1;
    double *mem = malloc((size_t)(7 * m) * sizeof(double));
    if (!mem)
        return afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory deflecting the flap", name);
    const double *fx = xs + a, *fy = ys + a;
    /* the path: up to m - 1 nodes of the surface, the crossing, m - 1 of the rotated one */
    double *rx = mem, *ry = rx + m, *pathx = ry + m, *pathy = pathx + 2 * m, *sarc = pathy + 2 * m;
    for (long i = 0; i < m; i++)
        rotate(fx[i], fy[i], hx, hy, c, s, rx + i, ry + i);
    const double qy = afc_interp(hx, xs + k - 1, ys + k - 1, 2, ys[k - 1], ys[k]);
    long ci, cj;
    double cx, cy;
    if (!crossing_nearest(fx, fy, m, rx, ry, m, hx, qy, &ci, &cj, &cx, &cy)) {
        free(mem);
        return afc_fail(msg, AFC_ERROR, "%s: flap deflection %g deg at hinge %g: surfaces do not meet near the hinge",
                        name, degrees(delta), hx);
    }
    long np_ = 0;
    for (long i = 0; i <= ci; i++)
        pathx[np_] = fx[i], pathy[np_++] = fy[i];
    pathx[np_] = cx, pathy[np_++] = cy;
    for (long j = cj + 1; j < m; j++)
        pathx[np_] = rx[j], pathy[np_++] = ry[j];
    /* arc length of the original window, and of the path */
    sarc[0] = 0.0;
    for (long i = 1; i < m; i++)
        sarc[i] = sarc[i - 1] + hypot(fx[i] - fx[i - 1], fy[i] - fy[i - 1]);
    double *spath = malloc((size_t)np_ * sizeof(double));  /* its arc length */
    if (!spath) {
        free(mem);
        return afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory deflecting the flap", name);
    }
    spath[0] = 0.0;
    for (long i = 1; i < np_; i++)
        spath[i] = spath[i - 1] + hypot(pathx[i] - pathx[i - 1], pathy[i] - pathy[i - 1]);
    for (long i = 1; i < m - 1; i++) {  /* nodes a+1 .. b-1 keep their fractions of arc length */
        const double target = sarc[i] / sarc[m - 1] * spath[np_ - 1];
        ox[a + i] = afc_interp(target, spath, pathx, np_, pathx[0], pathx[np_ - 1]);
        oy[a + i] = afc_interp(target, spath, pathy, np_, pathy[0], pathy[np_ - 1]);
    }
    free(spath);
    free(mem);
    return AFC_OK;
}

afc_status afc_airfoil_deflect(const afc_airfoil *base, double hinge_x, double delta, double *x, double *y,
                               afc_message *msg)
{
    const char *name = base->name;
    char shown[40];
    const double delta_max = AFC_DELTA_MAX_DEG * (AFC_PI / 180.0);
    if (!isfinite(hinge_x) || !(AFC_HINGE_MIN <= hinge_x && hinge_x <= AFC_HINGE_MAX))
        return afc_fail(msg, AFC_ERROR, "flap hinge_x = %s is outside the supported range 0.5 to 0.95 chord",
                        afc_repr(hinge_x, shown));
    if (!isfinite(delta) || fabs(delta) > delta_max + 1e-12)
        return afc_fail(msg, AFC_ERROR, "flap delta = %.6g deg is outside the supported range of +/-%g deg",
                        degrees(delta), degrees(delta_max));
    const long n = base->n;
    if (delta == 0.0) {
        memcpy(x, base->x, (size_t)n * sizeof(double));
        memcpy(y, base->y, (size_t)n * sizeof(double));
        return AFC_OK;
    }
    /* surfaces(): lower = x[le::-1], upper = x[le:] (le: the node nearest (0, 0)) */
    long le = 0;
    double best = INFINITY;
    for (long i = 0; i < n; i++) {
        double d = hypot(base->x[i], base->y[i]);
        if (d < best)
            best = d, le = i;
    }
    const long nl = le + 1, nu = n - le;
    double *mem = malloc((size_t)(4 * nl + 4 * nu) * sizeof(double));
    if (!mem)
        return afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory deflecting the flap", name);
    double *xl = mem, *yl = xl + nl, *lx = yl + nl, *ly = lx + nl;
    double *ux = ly + nl, *uy = ux + nu;
    const double *xu = base->x + le, *yu = base->y + le;
    for (long i = 0; i < nl; i++)
        xl[i] = base->x[le - i], yl[i] = base->y[le - i];
    double hl, hu;  /* camber_at and thickness_at: the heights of the two surfaces */
    afc_status st;
    if ((st = surface_height(xl, yl, nl, hinge_x, name, &hl, msg)) ||
        (st = surface_height(xu, yu, nu, hinge_x, name, &hu, msg))) {
        free(mem);
        return st;
    }
    const double hy = 0.5 * (hl + hu), half = 0.5 * (hu - hl);
    const double window = 3.0 * half * tan(0.5 * fabs(delta)) + 0.02;
    if ((st = deflect_surface(xl, yl, nl, hinge_x, hy, delta, window, name, lx, ly, msg)) ||
        (st = deflect_surface(xu, yu, nu, hinge_x, hy, delta, window, name, ux, uy, msg))) {
        free(mem);
        return st;
    }
    for (long i = 0; i < nl; i++)
        x[i] = lx[nl - 1 - i], y[i] = ly[nl - 1 - i];
    for (long i = 1; i < nu; i++)
        x[le + i] = ux[i], y[le + i] = uy[i];
    free(mem);
    long ci, cj;
    int cross = afc_segments_cross(x, y, n, &ci, &cj);
    if (cross < 0)
        return afc_fail(msg, AFC_NO_MEMORY, "%s: out of memory checking the deflected contour", name);
    if (cross)
        return afc_fail(msg, AFC_ERROR, "%s: flap deflection %g deg at hinge %g folds the contour; reduce the "
                        "deflection", name, degrees(delta), hinge_x);
    return AFC_OK;
}
