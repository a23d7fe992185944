/* The free vortex wake: its storage, the Adams-Bashforth move, the far wake's merging and the
 * velocity the vortices induce (the numpy reference: airfoil_model/wake.py). */
#include "solver.h"

int afc_wake_reserve(afc_wake *w, long cap)
{
    if (cap <= w->cap)
        return 1;
    long grown = w->cap ? w->cap : 16;
    while (grown < cap)
        grown *= 2;
    double *mem = malloc((size_t)(7 * grown) * sizeof(double));
    if (!mem)
        return 0;
    double **rows[7] = {&w->x, &w->y, &w->g, &w->u, &w->v, &w->up, &w->vp};
    for (int r = 0; r < 7; r++) {
        if (w->k)
            memcpy(mem + r * grown, *rows[r], (size_t)w->k * sizeof(double));
    }
    free(w->x);
    for (int r = 0; r < 7; r++)
        *rows[r] = mem + r * grown;
    w->cap = grown;
    return 1;
}

void afc_wake_free(afc_wake *w)
{
    free(w->x);
    memset(w, 0, sizeof *w);
}

int afc_wake_copy(afc_wake *dst, const afc_wake *src)
{
    if (!afc_wake_reserve(dst, src->k))
        return 0;
    const double *from[7] = {src->x, src->y, src->g, src->u, src->v, src->up, src->vp};
    double *to[7] = {dst->x, dst->y, dst->g, dst->u, dst->v, dst->up, dst->vp};
    for (int r = 0; r < 7 && src->k; r++)
        memcpy(to[r], from[r], (size_t)src->k * sizeof(double));
    dst->k = src->k;
    return 1;
}

void afc_wake_advance(afc_wake *w, double dt, double ax, double ay, double change[3])
{
    double db = 0.0, dsx = 0.0, dsy = 0.0;
    for (long j = 0; j < w->k; j++) {
        const int ab2 = isfinite(w->up[j]);
        const double dx = dt * (ab2 ? 1.5 * w->u[j] - 0.5 * w->up[j] : w->u[j]);
        const double dy = dt * (ab2 ? 1.5 * w->v[j] - 0.5 * w->vp[j] : w->v[j]);
        const double x = w->x[j], y = w->y[j], g = w->g[j];
        w->x[j] = x + dx;
        w->y[j] = y + dy;
        db += g * (dx * (x - ax) + dy * (y - ay) + 0.5 * (dx * dx + dy * dy));
        dsx += g * dx;
        dsy += g * dy;
    }
    change[0] = db, change[1] = dsx, change[2] = dsy;
}

int afc_wake_append(afc_wake *w, double x, double y, double g, double u, double v)
{
    if (!afc_wake_reserve(w, w->k + 1))
        return 0;
    const long k = w->k++;
    w->x[k] = x, w->y[k] = y, w->g[k] = g, w->u[k] = u, w->v[k] = v;
    w->up[k] = w->vp[k] = NAN;
    return 1;
}

/* One merging pass over the pairs (i, i + 1), i = offset, offset + 2, ... (wake.merge_pass), in
   place (a vortex moves only towards the front). A merged vortex restarts its velocity history
   (NaN). The pairs are disjoint: each is decided on its own values. */
static void merge_pass(afc_wake *w, const double *set, long offset)
{
    const double te_x = set[0], te_y = set[1], chord = set[2], near = set[3], spacing = set[4], power = set[5],
                 far = set[6];
    double *x = w->x, *y = w->y, *g = w->g;
    double *rows[7] = {w->x, w->y, w->g, w->u, w->v, w->up, w->vp};
    const long k = w->k;
    long m = 0;
    for (long i = 0; i < k; i++) {
        const long j = i + 1;
        int ok = 0;
        if (i >= offset && (i - offset) % 2 == 0 && j < k) {
            const double d = hypot(0.5 * (x[i] + x[j]) - te_x, 0.5 * (y[i] + y[j]) - te_y) / chord;
            const double sep = hypot(x[i] - x[j], y[i] - y[j]) / chord;
            const double target = spacing * pow(d / near > 1.0 ? d / near : 1.0, power);
            ok = d > near && sep < target && (g[i] * g[j] > 0 || d > far);
        }
        if (!ok) {
            for (int r = 0; r < 7; r++)
                rows[r][m] = rows[r][i];
            m++;
            continue;
        }
        const double gi = g[i], gj = g[j];
        const int same = gi * gj > 0;
        /* Same sign: circulation-weighted centroid (first moment exact); opposite signs (far
           only): |circulation|-weighted, circulation exact. */
        const double wt = same ? gi : fabs(gi), wsum = same ? gi + gj : fabs(gi) + fabs(gj);
        const double xi = (wt * x[i] + (wsum - wt) * x[j]) / wsum, yi = (wt * y[i] + (wsum - wt) * y[j]) / wsum;
        x[m] = xi, y[m] = yi, g[m] = gi + gj;
        for (int r = 3; r < 7; r++)
            rows[r][m] = NAN;
        m++;
        i++;  /* j is merged into i */
    }
    w->k = m;
}

void afc_wake_merge(afc_wake *w, const double set[7], long first)
{
    merge_pass(w, set, first);
    merge_pass(w, set, 1 - first);
}

long afc_merge_block(long k, double *rows, const double te[2], double chord, const double settings[4], long first)
{
    afc_wake w = {k, k, rows, rows + k, rows + 2 * k, rows + 3 * k, rows + 4 * k, rows + 5 * k, rows + 6 * k};
    const double set[7] = {te[0], te[1], chord, settings[0], settings[1], settings[2], settings[3]};
    afc_wake_merge(&w, set, first);
    /* rows of stride k holding w.k values: moved down into a block of w.k */
    for (int r = 1; r < 7; r++)
        memmove(rows + r * w.k, rows + r * k, (size_t)w.k * sizeof(double));
    return w.k;
}

/* The factor f(r^2) of a desingularised vortex, u = f G (dy, -dx) / 2 pi (wake.vortex_velocity).
   1 - exp(x) rounds to exactly 1 for x < -40: expm1 is skipped there (bit for bit the same). */
static inline double core_factor(double r2, double neg_inv_core2, double core4, int vatistas)
{
    if (vatistas)
        return 1.0 / sqrt(core4 + r2 * r2);
    const double x = r2 * neg_inv_core2;
    const double num = x < -40.0 ? 1.0 : -expm1(x);
    return num / (r2 > 1e-300 ? r2 : 1e-300);
}

/* One vortex's terms f dy and f dx (gs: its circulation / 2 pi). */
static inline void pair_terms(double px, double py, double vx, double vy, double gs, double neg_inv_core2,
                              double core4, int vatistas, double *tu, double *tv)
{
    const double dx = px - vx, dy = py - vy;
    const double f = core_factor(dx * dx + dy * dy, neg_inv_core2, core4, vatistas) * gs;
    *tu = f * dy, *tv = f * dx;
}

/* The sums run in four partial sums, vortex j into sum j mod 4, combined as (s0 + s2) + (s1 + s3):
   with SSE2 two pairs of lanes (the cores' expm1 taken lane by lane where a vortex is near), without
   it the same additions in the same order. */
void afc_vortices_at(double px, double py, const double *vx, const double *vy, const double *gs, long k,
                     double neg_inv_core2, double core4, int vatistas, double *u, double *v)
{
    double su[4] = {0.0, 0.0, 0.0, 0.0}, sv[4] = {0.0, 0.0, 0.0, 0.0};
    long j = 0;
#ifdef AFC_SSE2
    const __m128d vpx = _mm_set1_pd(px), vpy = _mm_set1_pd(py), nic = _mm_set1_pd(neg_inv_core2);
    const __m128d limit = _mm_set1_pd(-40.0), tiny = _mm_set1_pd(1e-300), one = _mm_set1_pd(1.0);
    const __m128d c4 = _mm_set1_pd(core4);
    __m128d au0 = _mm_setzero_pd(), au1 = au0, av0 = au0, av1 = au0;
    for (; j + 4 <= k; j += 4) {
        const __m128d dx0 = _mm_sub_pd(vpx, _mm_loadu_pd(vx + j)), dy0 = _mm_sub_pd(vpy, _mm_loadu_pd(vy + j));
        const __m128d dx1 = _mm_sub_pd(vpx, _mm_loadu_pd(vx + j + 2)), dy1 = _mm_sub_pd(vpy, _mm_loadu_pd(vy + j + 2));
        const __m128d r0 = _mm_add_pd(_mm_mul_pd(dx0, dx0), _mm_mul_pd(dy0, dy0));
        const __m128d r1 = _mm_add_pd(_mm_mul_pd(dx1, dx1), _mm_mul_pd(dy1, dy1));
        __m128d f0, f1;
        if (vatistas) {
            f0 = _mm_div_pd(one, _mm_sqrt_pd(_mm_add_pd(c4, _mm_mul_pd(r0, r0))));
            f1 = _mm_div_pd(one, _mm_sqrt_pd(_mm_add_pd(c4, _mm_mul_pd(r1, r1))));
        } else {
            f0 = _mm_div_pd(one, _mm_max_pd(r0, tiny));
            f1 = _mm_div_pd(one, _mm_max_pd(r1, tiny));
            const int near = _mm_movemask_pd(_mm_cmpge_pd(_mm_mul_pd(r0, nic), limit)) |
                             _mm_movemask_pd(_mm_cmpge_pd(_mm_mul_pd(r1, nic), limit)) << 2;
            if (near) {  /* inside the cores' reach: -expm1(x) / r^2, lane by lane */
                double f[4], r[4];
                _mm_storeu_pd(f, f0), _mm_storeu_pd(f + 2, f1), _mm_storeu_pd(r, r0), _mm_storeu_pd(r + 2, r1);
                for (int l = 0; l < 4; l++)
                    if (near & (1 << l))
                        f[l] = core_factor(r[l], neg_inv_core2, core4, 0);
                f0 = _mm_loadu_pd(f), f1 = _mm_loadu_pd(f + 2);
            }
        }
        f0 = _mm_mul_pd(f0, _mm_loadu_pd(gs + j)), f1 = _mm_mul_pd(f1, _mm_loadu_pd(gs + j + 2));
        au0 = _mm_add_pd(au0, _mm_mul_pd(f0, dy0)), au1 = _mm_add_pd(au1, _mm_mul_pd(f1, dy1));
        av0 = _mm_add_pd(av0, _mm_mul_pd(f0, dx0)), av1 = _mm_add_pd(av1, _mm_mul_pd(f1, dx1));
    }
    _mm_storeu_pd(su, au0), _mm_storeu_pd(su + 2, au1), _mm_storeu_pd(sv, av0), _mm_storeu_pd(sv + 2, av1);
#else
    for (; j + 4 <= k; j += 4)
        for (int h = 0; h < 4; h++) {
            double tu, tv;
            pair_terms(px, py, vx[j + h], vy[j + h], gs[j + h], neg_inv_core2, core4, vatistas, &tu, &tv);
            su[h] += tu, sv[h] += tv;
        }
#endif
    for (; j < k; j++) {
        double tu, tv;
        pair_terms(px, py, vx[j], vy[j], gs[j], neg_inv_core2, core4, vatistas, &tu, &tv);
        su[0] += tu, sv[0] += tv;
    }
    *u = (su[0] + su[2]) + (su[1] + su[3]);
    *v = -((sv[0] + sv[2]) + (sv[1] + sv[3]));
}
