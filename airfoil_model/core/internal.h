/* Helpers shared by the core's modules (not part of its API). */
#ifndef AFC_INTERNAL_H
#define AFC_INTERNAL_H

/* Under mingw-w64, C99's printf and strtod (msvcrt's write 1e-005 and may round otherwise): before
   any system header. */
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1
#endif

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "afc_core.h"

/* No contraction of a * b + c into fused multiply-adds, whatever -march a build uses: results
   then round the same on every CPU, and the error-free transformations below stay exact. */
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#elif defined(_MSC_VER)
#pragma fp_contract(off)
#endif

#define AFC_PI 3.14159265358979323846
#define INV_2PI (0.5 / AFC_PI)

#if defined(__GNUC__) && defined(_WIN32)
#define AFC_PRINTF(a, b) __attribute__((format(gnu_printf, a, b)))  /* mingw-w64's C99 printf */
#elif defined(__GNUC__)
#define AFC_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define AFC_PRINTF(a, b)
#endif

/* Write a message (printf format) and return status. */
afc_status afc_fail(afc_message *msg, afc_status status, const char *fmt, ...) AFC_PRINTF(3, 4);
/* Prefix a message with "what: ". */
void afc_prefix(afc_message *msg, const char *what);

/* Python's repr of a str: the UTF-8 text s (its first max_chars code points; all for a negative
   max_chars) in quotes with Python's escapes, into out (n bytes). */
char *afc_repr_str(const char *s, long max_chars, char *out, size_t n);
/* The same of n code points c. */
char *afc_repr_chars(const unsigned long *c, long n, char *out, size_t size);
/* The UTF-8 bytes of the code point c into o (up to 4); their number. */
size_t afc_put_utf8(unsigned long c, char *o);
/* Python's str.isspace() of the code point c. */
int afc_is_space(unsigned long c);
/* The next code point of UTF-8 text at *p (bad bytes decode as U+FFFD, as Python's "replace"
   error handler does); advances *p. */
unsigned long afc_next_char(const char **p);

/* Sums in eight interleaved partial sums, combined as ((s0 + s2) + (s4 + s6)) + ((s1 + s3) +
   (s5 + s7)): with SSE2 four pairs of lanes, without it the same additions in the same order,
   so every platform rounds alike (and differs from numpy's pairwise sums by a few ulp). */
#if (defined(__SSE2__) || defined(_M_X64)) && !defined(AFC_NO_SIMD)
#include <emmintrin.h>
#define AFC_SSE2 1
#endif

static inline double afc_combine8(const double *s)
{
    return ((s[0] + s[2]) + (s[4] + s[6])) + ((s[1] + s[3]) + (s[5] + s[7]));
}

static inline double afc_dot(const double *a, const double *b, long n)
{
    double s[8];
    long i = 0;
#ifdef AFC_SSE2
    __m128d c0 = _mm_setzero_pd(), c1 = c0, c2 = c0, c3 = c0;
    for (; i + 8 <= n; i += 8) {
        c0 = _mm_add_pd(c0, _mm_mul_pd(_mm_loadu_pd(a + i), _mm_loadu_pd(b + i)));
        c1 = _mm_add_pd(c1, _mm_mul_pd(_mm_loadu_pd(a + i + 2), _mm_loadu_pd(b + i + 2)));
        c2 = _mm_add_pd(c2, _mm_mul_pd(_mm_loadu_pd(a + i + 4), _mm_loadu_pd(b + i + 4)));
        c3 = _mm_add_pd(c3, _mm_mul_pd(_mm_loadu_pd(a + i + 6), _mm_loadu_pd(b + i + 6)));
    }
    _mm_storeu_pd(s, c0), _mm_storeu_pd(s + 2, c1), _mm_storeu_pd(s + 4, c2), _mm_storeu_pd(s + 6, c3);
#else
    for (int k = 0; k < 8; k++)
        s[k] = 0.0;
    for (; i + 8 <= n; i += 8)
        for (int k = 0; k < 8; k++)
            s[k] += a[i + k] * b[i + k];
#endif
    for (; i < n; i++)
        s[0] += a[i] * b[i];
    return afc_combine8(s);
}

static inline double afc_sum(const double *a, long n)
{
    double s[8];
    long i = 0;
#ifdef AFC_SSE2
    __m128d c0 = _mm_setzero_pd(), c1 = c0, c2 = c0, c3 = c0;
    for (; i + 8 <= n; i += 8) {
        c0 = _mm_add_pd(c0, _mm_loadu_pd(a + i));
        c1 = _mm_add_pd(c1, _mm_loadu_pd(a + i + 2));
        c2 = _mm_add_pd(c2, _mm_loadu_pd(a + i + 4));
        c3 = _mm_add_pd(c3, _mm_loadu_pd(a + i + 6));
    }
    _mm_storeu_pd(s, c0), _mm_storeu_pd(s + 2, c1), _mm_storeu_pd(s + 4, c2), _mm_storeu_pd(s + 6, c3);
#else
    for (int k = 0; k < 8; k++)
        s[k] = 0.0;
    for (; i + 8 <= n; i += 8)
        for (int k = 0; k < 8; k++)
            s[k] += a[i + k];
#endif
    for (; i < n; i++)
        s[0] += a[i];
    return afc_combine8(s);
}

/* np.interp(x, xs, ws, left, right) on increasing abscissae xs (m >= 1). */
double afc_interp(double x, const double *xs, const double *ws, long m, double left, double right);

/* The inverse of a (n x n, row-major) in place, by Gauss-Jordan elimination with partial
   pivoting; perm: n longs of scratch. 0 when singular. */
int afc_invert(double *a, long *perm, long n);
/* out = m x (m: rows x cols, row-major; each row an afc_dot). */
void afc_matvec(const double *m, const double *x, double *out, long rows, long cols);

/* Python's math.hypot of two numbers (correctly rounded; the C library's may differ in the
   last bit), where the numpy reference uses math.hypot. */
double afc_py_hypot(double x, double y);

/* Shortest decimal form of a double that reads back exactly (Python's repr digits). */
void afc_shortest(double x, char *digits, int *exponent);

/* A growable byte buffer and a checked reader: the saved states. */
typedef struct {
    unsigned char *p;
    size_t n, cap;
    int failed;
} afc_writer;
typedef struct {
    const unsigned char *p;
    size_t n, pos;
    int failed;
    char what[160];  /* the field being read (for messages) */
} afc_reader;

void afc_put_u32(afc_writer *w, unsigned long v);
void afc_put_i64(afc_writer *w, long long v);
void afc_put_f64(afc_writer *w, double v);
void afc_put_f64s(afc_writer *w, const double *v, size_t n);
void afc_put_bytes(afc_writer *w, const void *v, size_t n);
unsigned long afc_get_u32(afc_reader *r);
long long afc_get_i64(afc_reader *r);
double afc_get_f64(afc_reader *r);
int afc_get_f64s(afc_reader *r, double *v, size_t n);
const unsigned char *afc_get_bytes(afc_reader *r, size_t n);
/* CRC-32 (zlib's polynomial and convention). */
unsigned long afc_crc32(unsigned long crc, const unsigned char *p, size_t n);

#endif
