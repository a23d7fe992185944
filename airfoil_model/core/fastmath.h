/* atan2 and log for the panel influences, inline and free of branches in the common case, so
 * that a loop over panels stays a loop of arithmetic (the C library's versions are calls with
 * errno handling, and cost 5-10 times as much here). The algorithms and constants are fdlibm's
 * (Sun Microsystems, 1993: e_log.c, s_atan.c), which the C libraries descend from; errors are
 * within 2 ulp of the correctly rounded results (tested against the C library), and being plain
 * arithmetic they give the same bits on every platform. */
#ifndef AFC_FASTMATH_H
#define AFC_FASTMATH_H

#include <math.h>
#include <stdint.h>
#include <string.h>

/* log(x) for finite x > 0 of normal size; others go to the C library. */
static inline double afc_log(double x)
{
    static const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
    static const double lg1 = 6.666666666666735130e-01, lg2 = 3.999999999940941908e-01, lg3 = 2.857142874366239149e-01,
                        lg4 = 2.222219843214978396e-01, lg5 = 1.818357216161805012e-01, lg6 = 1.531383769920937332e-01,
                        lg7 = 1.479819860511658591e-01;
    uint64_t bits;
    memcpy(&bits, &x, 8);
    const uint64_t top = bits >> 52;
    if (top == 0 || top >= 0x7ff)  /* zero, subnormal, negative, infinite or NaN */
        return log(x);
    /* x = 2^k m with m in [sqrt(2)/2, sqrt(2)) */
    const uint64_t mant = bits & 0x000fffffffffffffULL;
    const int up = mant > 0x6a09e667f3bcdULL;  /* m >= sqrt(2): halve it */
    const int64_t k = (int64_t)top - 1023 + up;
    const uint64_t mbits = mant | ((uint64_t)(up ? 0x3fe : 0x3ff) << 52);
    double m;
    memcpy(&m, &mbits, 8);
    const double f = m - 1.0, s = f / (2.0 + f), dk = (double)k;
    const double z = s * s, w = z * z;
    const double t1 = w * (lg2 + w * (lg4 + w * lg6)), t2 = z * (lg1 + w * (lg3 + w * (lg5 + w * lg7)));
    const double r = t2 + t1, hfsq = 0.5 * f * f;
    return dk * ln2_hi - ((hfsq - (s * (hfsq + r) + dk * ln2_lo)) - f);
}

/* atan2(y, x) for finite y, x (signed zeros as the C library: atan2(+-0, -0) = +-pi). */
static inline double afc_atan2(double y, double x)
{
    static const double atanhi0 = 4.63647609000806093515e-01, atanhi1 = 7.85398163397448278999e-01;
    static const double atanlo0 = 2.26987774529616870924e-17, atanlo1 = 3.06161699786838301793e-17;
    static const double at0 = 3.33333333333329318027e-01, at1 = -1.99999999998764832476e-01,
                        at2 = 1.42857142725034663711e-01, at3 = -1.11111104054623557880e-01,
                        at4 = 9.09088713343650656196e-02, at5 = -7.69187620504482999495e-02,
                        at6 = 6.66107313738753120669e-02, at7 = -5.83357013379057348645e-02,
                        at8 = 4.97687799461593236017e-02, at9 = -3.65315727442169155270e-02,
                        at10 = 1.62858201153657823623e-02;
    static const double pio2_hi = 1.57079632679489655800e+00, pio2_lo = 6.12323399573676603587e-17;
    static const double pi_hi = 3.14159265358979311600e+00, pi_lo = 1.22464679914735317720e-16;
    const double ax = fabs(x), ay = fabs(y);
    if (!(ax <= 1.79e308 && ay <= 1.79e308))  /* infinite or NaN */
        return atan2(y, x);
    const int swap = ay > ax;
    const double num = swap ? ax : ay, den = swap ? ay : ax;
    const double t = den > 0.0 ? num / den : 0.0;  /* in [0, 1] */
    /* fdlibm's reduction: t < 7/16 as it is, [7/16, 11/16) about atan(1/2), [11/16, 1] about pi/4 */
    const int r0 = t >= 0.4375, r1 = t >= 0.6875;
    const double a = r1 ? t - 1.0 : r0 ? 2.0 * t - 1.0 : t;
    const double b = r1 ? t + 1.0 : r0 ? 2.0 + t : 1.0;
    const double hi = r1 ? atanhi1 : r0 ? atanhi0 : 0.0, lo = r1 ? atanlo1 : r0 ? atanlo0 : 0.0;
    const double xr = a / b, z = xr * xr, w = z * z;
    const double s1 = z * (at0 + w * (at2 + w * (at4 + w * (at6 + w * (at8 + w * at10)))));
    const double s2 = w * (at1 + w * (at3 + w * (at5 + w * (at7 + w * at9))));
    double res = hi - ((xr * (s1 + s2) - lo) - xr);
    if (swap)
        res = pio2_hi - (res - pio2_lo);
    if (signbit(x))
        res = pi_hi - (res - pi_lo);
    return copysign(res, y);
}

/* The same over arrays: out[i] = afc_log(x[i]), out[i] = afc_atan2(y[i], x[i]) (n values; out may
   be x or y). With SSE2 two lanes at a time by the same operations, so the results are the scalar
   functions' to the bit; the rare argument they pass on to the C library goes there lane by lane. */
#if (defined(__SSE2__) || defined(_M_X64)) && !defined(AFC_NO_SIMD)
#include <emmintrin.h>

static inline __m128d afc_select(__m128d mask, __m128d a, __m128d b)  /* mask ? a : b */
{
    return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
}

static inline void afc_log_n(const double *x, double *out, long n)
{
    const __m128d ln2_hi = _mm_set1_pd(6.93147180369123816490e-01), ln2_lo = _mm_set1_pd(1.90821492927058770002e-10);
    const __m128d lg1 = _mm_set1_pd(6.666666666666735130e-01), lg2 = _mm_set1_pd(3.999999999940941908e-01),
                  lg3 = _mm_set1_pd(2.857142874366239149e-01), lg4 = _mm_set1_pd(2.222219843214978396e-01),
                  lg5 = _mm_set1_pd(1.818357216161805012e-01), lg6 = _mm_set1_pd(1.531383769920937332e-01),
                  lg7 = _mm_set1_pd(1.479819860511658591e-01);
    const __m128i mant_mask = _mm_set1_epi64x(0x000fffffffffffffLL), one_bits = _mm_set1_epi64x(0x3ff0000000000000LL);
    const __m128i magic = _mm_set1_epi64x(0x4330000000000000LL);  /* 2^52: e in its low bits is the double e */
    const __m128d two52 = _mm_set1_pd(4503599627370496.0), bias = _mm_set1_pd(1023.0);
    const __m128d sqrt2 = _mm_set1_pd(0x1.6a09e667f3bcdp+0), one = _mm_set1_pd(1.0), two = _mm_set1_pd(2.0);
    const __m128d half = _mm_set1_pd(0.5), dmin = _mm_set1_pd(2.2250738585072014e-308), dmax = _mm_set1_pd(1.79e308);
    long i = 0;
    for (; i + 2 <= n; i += 2) {
        const __m128d v = _mm_loadu_pd(x + i);
        const int odd = _mm_movemask_pd(_mm_or_pd(_mm_cmplt_pd(v, dmin), _mm_cmpnle_pd(v, dmax)));
        const __m128i bits = _mm_castpd_si128(v);
        const __m128d e = _mm_sub_pd(_mm_castsi128_pd(_mm_or_si128(_mm_srli_epi64(bits, 52), magic)), two52);
        const __m128d m1 = _mm_castsi128_pd(_mm_or_si128(_mm_and_si128(bits, mant_mask), one_bits));
        const __m128d up = _mm_cmpgt_pd(m1, sqrt2);  /* m >= sqrt(2): halve it */
        const __m128d m = afc_select(up, _mm_mul_pd(m1, half), m1);
        const __m128d dk = _mm_add_pd(_mm_sub_pd(e, bias), _mm_and_pd(up, one));
        const __m128d f = _mm_sub_pd(m, one), sv = _mm_div_pd(f, _mm_add_pd(two, f));
        const __m128d z = _mm_mul_pd(sv, sv), w = _mm_mul_pd(z, z);
        const __m128d t1 = _mm_mul_pd(w, _mm_add_pd(lg2, _mm_mul_pd(w, _mm_add_pd(lg4, _mm_mul_pd(w, lg6)))));
        const __m128d t2 = _mm_mul_pd(z, _mm_add_pd(lg1, _mm_mul_pd(w, _mm_add_pd(lg3, _mm_mul_pd(w,
                                      _mm_add_pd(lg5, _mm_mul_pd(w, lg7)))))));
        const __m128d r = _mm_add_pd(t2, t1), hfsq = _mm_mul_pd(_mm_mul_pd(half, f), f);
        const __m128d inner = _mm_sub_pd(hfsq, _mm_add_pd(_mm_mul_pd(sv, _mm_add_pd(hfsq, r)), _mm_mul_pd(dk, ln2_lo)));
        __m128d res = _mm_sub_pd(_mm_mul_pd(dk, ln2_hi), _mm_sub_pd(inner, f));
        if (odd) {
            double tmp[2];
            _mm_storeu_pd(tmp, res);
            for (int l = 0; l < 2; l++)
                if (odd & (1 << l))
                    tmp[l] = log(x[i + l]);
            res = _mm_loadu_pd(tmp);
        }
        _mm_storeu_pd(out + i, res);
    }
    for (; i < n; i++)
        out[i] = afc_log(x[i]);
}

static inline void afc_atan2_n(const double *y, const double *x, double *out, long n)
{
    const __m128d sign = _mm_set1_pd(-0.0), zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0), two = _mm_set1_pd(2.0);
    const __m128d big = _mm_set1_pd(1.79e308), b0 = _mm_set1_pd(0.4375), b1 = _mm_set1_pd(0.6875);
    const __m128d hi0 = _mm_set1_pd(4.63647609000806093515e-01), hi1 = _mm_set1_pd(7.85398163397448278999e-01);
    const __m128d lo0 = _mm_set1_pd(2.26987774529616870924e-17), lo1 = _mm_set1_pd(3.06161699786838301793e-17);
    const __m128d at0 = _mm_set1_pd(3.33333333333329318027e-01), at1 = _mm_set1_pd(-1.99999999998764832476e-01),
                  at2 = _mm_set1_pd(1.42857142725034663711e-01), at3 = _mm_set1_pd(-1.11111104054623557880e-01),
                  at4 = _mm_set1_pd(9.09088713343650656196e-02), at5 = _mm_set1_pd(-7.69187620504482999495e-02),
                  at6 = _mm_set1_pd(6.66107313738753120669e-02), at7 = _mm_set1_pd(-5.83357013379057348645e-02),
                  at8 = _mm_set1_pd(4.97687799461593236017e-02), at9 = _mm_set1_pd(-3.65315727442169155270e-02),
                  at10 = _mm_set1_pd(1.62858201153657823623e-02);
    const __m128d pio2_hi = _mm_set1_pd(1.57079632679489655800e+00), pio2_lo = _mm_set1_pd(6.12323399573676603587e-17);
    const __m128d pi_hi = _mm_set1_pd(3.14159265358979311600e+00), pi_lo = _mm_set1_pd(1.22464679914735317720e-16);
    long i = 0;
    for (; i + 2 <= n; i += 2) {
        const __m128d vx = _mm_loadu_pd(x + i), vy = _mm_loadu_pd(y + i);
        const __m128d ax = _mm_andnot_pd(sign, vx), ay = _mm_andnot_pd(sign, vy);
        const int odd = 3 & ~_mm_movemask_pd(_mm_and_pd(_mm_cmple_pd(ax, big), _mm_cmple_pd(ay, big)));
        const __m128d swap = _mm_cmpgt_pd(ay, ax);
        const __m128d num = afc_select(swap, ax, ay), den = afc_select(swap, ay, ax);
        const __m128d t = _mm_and_pd(_mm_cmpgt_pd(den, zero), _mm_div_pd(num, den));
        const __m128d r0 = _mm_cmpge_pd(t, b0), r1 = _mm_cmpge_pd(t, b1);
        const __m128d a = afc_select(r1, _mm_sub_pd(t, one), afc_select(r0, _mm_sub_pd(_mm_mul_pd(two, t), one), t));
        const __m128d b = afc_select(r1, _mm_add_pd(t, one), afc_select(r0, _mm_add_pd(two, t), one));
        const __m128d hi = afc_select(r1, hi1, _mm_and_pd(r0, hi0)), lo = afc_select(r1, lo1, _mm_and_pd(r0, lo0));
        const __m128d xr = _mm_div_pd(a, b), z = _mm_mul_pd(xr, xr), w = _mm_mul_pd(z, z);
        const __m128d s1 = _mm_mul_pd(z, _mm_add_pd(at0, _mm_mul_pd(w, _mm_add_pd(at2, _mm_mul_pd(w, _mm_add_pd(at4,
                                      _mm_mul_pd(w, _mm_add_pd(at6, _mm_mul_pd(w, _mm_add_pd(at8, _mm_mul_pd(w, at10)))))))))));
        const __m128d s2 = _mm_mul_pd(w, _mm_add_pd(at1, _mm_mul_pd(w, _mm_add_pd(at3, _mm_mul_pd(w, _mm_add_pd(at5,
                                      _mm_mul_pd(w, _mm_add_pd(at7, _mm_mul_pd(w, at9)))))))));
        __m128d res = _mm_sub_pd(hi, _mm_sub_pd(_mm_sub_pd(_mm_mul_pd(xr, _mm_add_pd(s1, s2)), lo), xr));
        res = afc_select(swap, _mm_sub_pd(pio2_hi, _mm_sub_pd(res, pio2_lo)), res);
        const __m128d negx = _mm_castsi128_pd(_mm_shuffle_epi32(_mm_srai_epi32(_mm_castpd_si128(vx), 31),
                                                                _MM_SHUFFLE(3, 3, 1, 1)));
        res = afc_select(negx, _mm_sub_pd(pi_hi, _mm_sub_pd(res, pi_lo)), res);
        res = _mm_or_pd(_mm_andnot_pd(sign, res), _mm_and_pd(sign, vy));  /* copysign(res, y) */
        if (odd) {
            double tmp[2];
            _mm_storeu_pd(tmp, res);
            for (int l = 0; l < 2; l++)
                if (odd & (1 << l))
                    tmp[l] = atan2(y[i + l], x[i + l]);
            res = _mm_loadu_pd(tmp);
        }
        _mm_storeu_pd(out + i, res);
    }
    for (; i < n; i++)
        out[i] = afc_atan2(y[i], x[i]);
}
#else
static inline void afc_log_n(const double *x, double *out, long n)
{
    for (long i = 0; i < n; i++)
        out[i] = afc_log(x[i]);
}

static inline void afc_atan2_n(const double *y, const double *x, double *out, long n)
{
    for (long i = 0; i < n; i++)
        out[i] = afc_atan2(y[i], x[i]);
}
#endif

#endif
