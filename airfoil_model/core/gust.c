/* A frozen vertical gust convected past the airfoil, known from what the leading edge met (the
 * numpy reference and its docstring: airfoil_model/gust.py). Inertial abscissae [m], upward
 * velocity [m/s]; records in recording order (decreasing abscissa). */
#include "solver.h"

int afc_gust_reserve(afc_gust *g, long cap)
{
    if (cap <= g->cap)
        return 1;
    long grown = g->cap ? g->cap : 16;
    while (grown < cap)
        grown *= 2;
    double *mem = malloc((size_t)(2 * grown) * sizeof(double));
    if (!mem)
        return 0;
    if (g->m) {
        memcpy(mem, g->x, (size_t)g->m * sizeof(double));
        memcpy(mem + grown, g->w, (size_t)g->m * sizeof(double));
    }
    free(g->x);
    g->x = mem, g->w = mem + grown, g->cap = grown;
    return 1;
}

void afc_gust_free(afc_gust *g)
{
    free(g->x);
    memset(g, 0, sizeof *g);
}

int afc_gust_copy(afc_gust *dst, const afc_gust *src)
{
    if (!afc_gust_reserve(dst, src->m))
        return 0;
    if (src->m) {
        memcpy(dst->x, src->x, (size_t)src->m * sizeof(double));
        memcpy(dst->w, src->w, (size_t)src->m * sizeof(double));
    }
    dst->m = src->m, dst->before = src->before;
    return 1;
}

void afc_gust_uniform(afc_gust *g, double x_le, double value)
{
    g->m = 0, g->before = 0.0;
    if (value != 0.0 && afc_gust_reserve(g, 1)) {
        g->x[0] = x_le, g->w[0] = value, g->before = value, g->m = 1;
    }
}

int afc_gust_record(afc_gust *g, double x_le, double value, double x_before)
{
    if (g->m == 0) {
        if (value != 0.0) {  /* the first gust: still air up to the last step */
            if (!afc_gust_reserve(g, 2))
                return 0;
            g->x[0] = x_before, g->x[1] = x_le, g->w[0] = 0.0, g->w[1] = value, g->before = 0.0, g->m = 2;
        }
        return 1;
    }
    const long m = g->m;
    if (x_le >= g->x[m - 1]) {  /* not ahead of the last record (a pitch motion at low speed) */
        g->w[m - 1] = value;
        return 1;
    }
    if (m >= 2 && g->w[m - 1] == value && g->w[m - 2] == value) {
        g->x[m - 1] = x_le;  /* a constant stretch stays two records long */
        return 1;
    }
    if (!afc_gust_reserve(g, m + 1))
        return 0;
    g->x[m] = x_le, g->w[m] = value, g->m = m + 1;
    return 1;
}

/* np.interp over the records in increasing order: xs[i] = x[m - 1 - i]. */
static double interp_increasing(const afc_gust *g, double px, double left, double right)
{
    const long m = g->m;
    const double *x = g->x, *w = g->w;
    if (px < x[m - 1])
        return left;
    if (px > x[0])
        return right;
    long lo = 0, hi = m - 1;  /* in increasing index i <-> record m - 1 - i */
    while (hi - lo > 1) {
        long mid = (lo + hi) / 2;
        if (x[m - 1 - mid] <= px)
            lo = mid;
        else
            hi = mid;
    }
    if (x[m - 1 - hi] <= px)
        lo = hi;
    if (lo == m - 1 || px == x[m - 1 - lo])
        return w[m - 1 - lo];
    const double x0 = x[m - 1 - lo], x1 = x[m - 2 - lo], w0 = w[m - 1 - lo], w1 = w[m - 2 - lo];
    const double slope = (w1 - w0) / (x1 - x0), r = slope * (px - x0) + w0;
    return isnan(r) ? slope * (px - x1) + w1 : r;
}

double afc_gust_at(const afc_gust *g, double px)
{
    if (g->m == 0)
        return 0.0;
    return interp_increasing(g, px, g->w[g->m - 1], g->before);
}

/* Gust._integral: the antiderivative from the newest record to px [m/s m]. */
static double integral(const afc_gust *g, double px)
{
    const long m = g->m;
    const double *x = g->x, *w = g->w;
    /* xs = x[::-1], ws = w[::-1]; cum[i] = sum over the intervals below i (trapezoids) */
    if (px < x[m - 1])
        return (px - x[m - 1]) * w[m - 1];
    double cum = 0.0;
    long k = 0;  /* searchsorted(xs, px, side="right") - 1, clipped */
    for (long i = 1; i < m; i++) {
        if (x[m - 1 - i] > px)
            break;
        cum = cum + 0.5 * (w[m - 1 - i] + w[m - i]) * (x[m - 1 - i] - x[m - i]);
        k = i;
    }
    if (px > x[0]) {
        double total = 0.0;
        for (long i = 1; i < m; i++)
            total = total + 0.5 * (w[m - 1 - i] + w[m - i]) * (x[m - 1 - i] - x[m - i]);
        return total + (px - x[0]) * g->before;
    }
    const double xk = x[m - 1 - k], wk = w[m - 1 - k];
    return cum + (px - xk) * 0.5 * (wk + interp_increasing(g, px, w[m - 1], w[0]));
}

double afc_gust_mean_over(const afc_gust *g, double x0, double x1)
{
    if (g->m == 0)
        return 0.0;
    const double span = x1 - x0;
    if (fabs(span) < 1e-9)
        return afc_gust_at(g, 0.5 * (x0 + x1));
    return (integral(g, x1) - integral(g, x0)) / span;
}

void afc_gust_forget_beyond(afc_gust *g, double x_max)
{
    /* k = searchsorted(-x, -x_max): records 0..k-1 lie beyond x_max */
    long k = 0;
    while (k < g->m && -g->x[k] < -x_max)
        k++;
    if (k >= 2) {
        const long keep = g->m - (k - 1);
        memmove(g->x, g->x + k - 1, (size_t)keep * sizeof(double));
        memmove(g->w, g->w + k - 1, (size_t)keep * sizeof(double));
        g->m = keep;
        g->before = g->w[0];
    }
    if (g->m && g->before == 0.0) {
        int any = 0;
        for (long i = 0; i < g->m; i++)
            any |= g->w[i] != 0.0;
        if (!any)
            g->m = 0;
    }
}
