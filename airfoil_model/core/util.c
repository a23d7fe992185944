/* Numerical and byte helpers of the core: interpolation, LU factors, checked byte buffers. */
#include "internal.h"

double afc_interp(double x, const double *xs, const double *ws, long m, double left, double right)
{
    if (x < xs[0])
        return left;
    if (x > xs[m - 1])
        return right;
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
    const double slope = (ws[lo + 1] - ws[lo]) / (xs[lo + 1] - xs[lo]);
    const double r = slope * (x - xs[lo]) + ws[lo];
    return isnan(r) ? slope * (x - xs[lo + 1]) + ws[lo + 1] : r;
}

/* a[0..n) -= f * b[0..n) */
static void axpy_neg(double *a, const double *b, double f, long n)
{
    long j = 0;
#ifdef AFC_SSE2
    const __m128d vf = _mm_set1_pd(f);
    for (; j + 2 <= n; j += 2)
        _mm_storeu_pd(a + j, _mm_sub_pd(_mm_loadu_pd(a + j), _mm_mul_pd(vf, _mm_loadu_pd(b + j))));
#endif
    for (; j < n; j++)
        a[j] -= f * b[j];
}

int afc_invert(double *a, long *perm, long n)
{
    /* Gauss-Jordan elimination in place with partial pivoting: each row swap of A is a column swap
       of its inverse, undone at the end in reverse order. */
    for (long k = 0; k < n; k++) {
        long p = k;
        double big = fabs(a[k * n + k]);
        for (long i = k + 1; i < n; i++) {
            const double v = fabs(a[i * n + k]);
            if (v > big)
                big = v, p = i;
        }
        perm[k] = p;
        if (big == 0.0 || !isfinite(big))
            return 0;
        if (p != k)
            for (long j = 0; j < n; j++) {
                const double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
        double *rk = a + k * n;
        const double inv = 1.0 / rk[k];
        rk[k] = 1.0;
        for (long j = 0; j < n; j++)
            rk[j] *= inv;
        for (long i = 0; i < n; i++) {
            if (i == k)
                continue;
            double *ri = a + i * n;
            const double f = ri[k];
            ri[k] = 0.0;
            if (f != 0.0)
                axpy_neg(ri, rk, f, n);
        }
    }
    for (long k = n - 1; k >= 0; k--)
        if (perm[k] != k)
            for (long i = 0; i < n; i++) {
                const double t = a[i * n + k];
                a[i * n + k] = a[i * n + perm[k]];
                a[i * n + perm[k]] = t;
            }
    return 1;
}

void afc_matvec(const double *m, const double *x, double *out, long rows, long cols)
{
    for (long i = 0; i < rows; i++)
        out[i] = afc_dot(m + i * cols, x, cols);
}

/* -------------------------------------------------------------- byte buffers */
static void put(afc_writer *w, const void *v, size_t n)
{
    if (w->failed || n == 0)  /* an empty array may come as NULL: memcpy must not see it */
        return;
    if (w->n + n > w->cap) {
        size_t cap = w->cap ? w->cap : 256;
        while (cap < w->n + n)
            cap *= 2;
        unsigned char *grown = realloc(w->p, cap);
        if (!grown) {
            w->failed = 1;
            return;
        }
        w->p = grown, w->cap = cap;
    }
    memcpy(w->p + w->n, v, n);
    w->n += n;
}

/* Little-endian, whatever the platform. */
static void put_le(afc_writer *w, unsigned long long v, int bytes)
{
    unsigned char b[8];
    for (int i = 0; i < bytes; i++)
        b[i] = (unsigned char)(v >> (8 * i));
    put(w, b, (size_t)bytes);
}

void afc_put_u32(afc_writer *w, unsigned long v) { put_le(w, v & 0xffffffffUL, 4); }
void afc_put_i64(afc_writer *w, long long v) { put_le(w, (unsigned long long)v, 8); }

void afc_put_f64(afc_writer *w, double v)
{
    unsigned long long bits;
    memcpy(&bits, &v, 8);
    put_le(w, bits, 8);
}

void afc_put_f64s(afc_writer *w, const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        afc_put_f64(w, v[i]);
}

void afc_put_bytes(afc_writer *w, const void *v, size_t n) { put(w, v, n); }

const unsigned char *afc_get_bytes(afc_reader *r, size_t n)
{
    if (r->failed || n > r->n - r->pos) {
        r->failed = 1;
        return NULL;
    }
    const unsigned char *p = r->p + r->pos;
    r->pos += n;
    return p;
}

static unsigned long long get_le(afc_reader *r, int bytes)
{
    const unsigned char *b = afc_get_bytes(r, (size_t)bytes);
    unsigned long long v = 0;
    if (!b)
        return 0;
    for (int i = bytes - 1; i >= 0; i--)
        v = (v << 8) | b[i];
    return v;
}

unsigned long afc_get_u32(afc_reader *r) { return (unsigned long)get_le(r, 4); }
long long afc_get_i64(afc_reader *r) { return (long long)get_le(r, 8); }

double afc_get_f64(afc_reader *r)
{
    unsigned long long bits = get_le(r, 8);
    double v;
    memcpy(&v, &bits, 8);
    return v;
}

int afc_get_f64s(afc_reader *r, double *v, size_t n)
{
    if (r->failed || n > (r->n - r->pos) / 8) {
        r->failed = 1;
        return 0;
    }
    for (size_t i = 0; i < n; i++)
        v[i] = afc_get_f64(r);
    return !r->failed;
}

unsigned long afc_crc32(unsigned long crc, const unsigned char *p, size_t n)
{
    crc = ~crc & 0xffffffffUL;
    for (size_t i = 0; i < n; i++) {
        crc ^= p[i];
        for (int k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xedb88320UL & (0UL - (crc & 1UL)));
    }
    return ~crc & 0xffffffffUL;
}

/* CPython's vector_norm for two coordinates (Veltkamp-Dekker splitting, compensated sums and one
   correction of the square root): the correctly rounded hypot. */
double afc_py_hypot(double x, double y)
{
    const double T27 = 134217729.0; /* 2^27 + 1 */
    x = fabs(x), y = fabs(y);
    if (isinf(x) || isinf(y))
        return INFINITY;
    if (isnan(x) || isnan(y))
        return NAN;
    double max = x > y ? x : y;
    if (max == 0.0)
        return max;
    int max_e;
    frexp(max, &max_e);
    if (max_e < -1023)  /* subnormal: scale up first */
        return 2.2250738585072014e-308 * afc_py_hypot(x / 2.2250738585072014e-308, y / 2.2250738585072014e-308);
    const double scale = ldexp(1.0, -max_e);
    double csum = 1.0, frac1 = 0.0, frac2 = 0.0, frac3 = 0.0, oldcsum, t, hi, lo, v;
    const double vec[2] = {x, y};
    for (int i = 0; i < 2; i++) {
        v = vec[i] * scale;
        t = v * T27;
        hi = t - (t - v);
        lo = v - hi;
        v = hi * hi;
        oldcsum = csum, csum += v, frac1 += (oldcsum - csum) + v;
        v = 2.0 * hi * lo;
        oldcsum = csum, csum += v, frac2 += (oldcsum - csum) + v;
        frac3 += lo * lo;
    }
    const double h = sqrt(csum - 1.0 + (frac1 + frac2 + frac3));
    v = h;
    t = v * T27;
    hi = t - (t - v);
    lo = v - hi;
    v = -hi * hi;
    oldcsum = csum, csum += v, frac1 += (oldcsum - csum) + v;
    v = -2.0 * hi * lo;
    oldcsum = csum, csum += v, frac2 += (oldcsum - csum) + v;
    v = -lo * lo;
    oldcsum = csum, csum += v, frac3 += (oldcsum - csum) + v;
    v = csum - 1.0 + (frac1 + frac2 + frac3);
    return (h + v / (2.0 * h)) / scale;
}

/* ------------------------------------------------------------ the build */
#ifndef AFC_SOURCE_DIGEST
#define AFC_SOURCE_DIGEST "unknown"
#endif

/* The digest of the sources this library was compiled from (kernel_build passes it). */
const char *afc_core_digest(void) { return AFC_SOURCE_DIGEST; }

/* The sizes of the API's structs, for a loader to check its own declarations against. */
void afc_core_layout(char *out, size_t n)
{
    snprintf(out, n, "airfoil=%zu message=%zu config=%zu kinematics=%zu result=%zu", sizeof(afc_airfoil),
             sizeof(afc_message), sizeof(afc_solver_config), sizeof(afc_kinematics), sizeof(afc_step_result));
}
