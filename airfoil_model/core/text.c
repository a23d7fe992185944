/* Messages in the numpy library's own words: Python's repr of floats and strings, its notion
 * of whitespace and its UTF-8 decoding with replacement, so that an error names a value or a
 * line exactly as the library's AirfoilError does. */
#include "internal.h"

afc_status afc_fail(afc_message *msg, afc_status status, const char *fmt, ...)
{
    if (msg) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg->text, sizeof msg->text, fmt, ap);
        va_end(ap);
    }
    return status;
}

void afc_prefix(afc_message *msg, const char *what)
{
    if (!msg)
        return;
    char old[sizeof msg->text];
    memcpy(old, msg->text, sizeof old);
    snprintf(msg->text, sizeof msg->text, "%s: %.2000s", what, old);
}

void afc_shortest(double x, char *digits, int *exponent)
{
    char buf[40];
    for (int p = 1; p <= 17; p++) {
        snprintf(buf, sizeof buf, "%.*e", p - 1, x);
        if (strtod(buf, NULL) == x || p == 17)
            break;
    }
    /* buf: [-]d[.ddd]e[+-]XX */
    const char *s = buf[0] == '-' ? buf + 1 : buf;
    int k = 0;
    for (; *s && *s != 'e'; s++)
        if (*s != '.')
            digits[k++] = *s;
    while (k > 1 && digits[k - 1] == '0')
        k--;
    digits[k] = 0;
    *exponent = atoi(s + 1) + 1;  /* x = 0.d1d2... 10^exponent */
}

char *afc_repr(double x, char *out)
{
    if (isnan(x)) {
        strcpy(out, "nan");
        return out;
    }
    if (isinf(x)) {
        strcpy(out, x > 0 ? "inf" : "-inf");
        return out;
    }
    char *o = out;
    if (signbit(x))
        *o++ = '-';
    if (x == 0.0) {
        strcpy(o, "0.0");
        return out;
    }
    char digits[24];
    int decpt;
    afc_shortest(fabs(x), digits, &decpt);
    int k = (int)strlen(digits);
    if (decpt > -4 && decpt <= 16) {  /* fixed notation, with ".0" for whole numbers */
        if (decpt <= 0) {
            o += sprintf(o, "0.");
            for (int i = 0; i < -decpt; i++)
                *o++ = '0';
            strcpy(o, digits);
        } else if (decpt >= k) {
            o += sprintf(o, "%s", digits);
            for (int i = k; i < decpt; i++)
                *o++ = '0';
            strcpy(o, ".0");
        } else {
            memcpy(o, digits, (size_t)decpt);
            o += decpt;
            *o++ = '.';
            strcpy(o, digits + decpt);
        }
    } else {  /* d[.ddd]e+XX */
        *o++ = digits[0];
        if (k > 1) {
            *o++ = '.';
            memcpy(o, digits + 1, (size_t)(k - 1));
            o += k - 1;
        }
        int e = decpt - 1;
        sprintf(o, "e%c%02d", e < 0 ? '-' : '+', e < 0 ? -e : e);
    }
    return out;
}

int afc_is_space(unsigned long c)
{
    return (c >= 0x09 && c <= 0x0d) || (c >= 0x1c && c <= 0x20) || c == 0x85 || c == 0xa0 || c == 0x1680 ||
           (c >= 0x2000 && c <= 0x200a) || c == 0x2028 || c == 0x2029 || c == 0x202f || c == 0x205f ||
           c == 0x3000;
}

/* Python's str.isprintable() for code points beyond ASCII, for the assigned ones that are not:
   controls, format characters, separators, surrogates and private use. */
static int printable(unsigned long c)
{
    static const unsigned long ranges[][2] = {
        {0x80, 0xa0}, {0xad, 0xad}, {0x600, 0x605}, {0x61c, 0x61c}, {0x6dd, 0x6dd}, {0x70f, 0x70f},
        {0x890, 0x891}, {0x8e2, 0x8e2}, {0x1680, 0x1680}, {0x180e, 0x180e}, {0x2000, 0x200f},
        {0x2028, 0x202f}, {0x205f, 0x2064}, {0x2066, 0x206f}, {0x3000, 0x3000}, {0xd800, 0xf8ff},
        {0xfeff, 0xfeff}, {0xfff9, 0xfffb}, {0xe0001, 0xe0001}, {0xe0020, 0xe007f}, {0xf0000, 0x10ffff},
    };
    for (size_t i = 0; i < sizeof ranges / sizeof *ranges; i++)
        if (c >= ranges[i][0] && c <= ranges[i][1])
            return 0;
    return 1;
}

unsigned long afc_next_char(const char **pp)
{
    const unsigned char *p = (const unsigned char *)*pp;
    unsigned long c = p[0];
    int need = 0;
    unsigned char lo = 0x80, hi = 0xbf;
    if (c < 0x80) {
        *pp += 1;
        return c;
    }
    if (c >= 0xc2 && c <= 0xdf) {
        need = 1, c &= 0x1f;
    } else if (c >= 0xe0 && c <= 0xef) {
        need = 2, c &= 0x0f;
        if (p[0] == 0xe0) lo = 0xa0;
        if (p[0] == 0xed) hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
        need = 3, c &= 0x07;
        if (p[0] == 0xf0) lo = 0x90;
        if (p[0] == 0xf4) hi = 0x8f;
    } else {
        *pp += 1;
        return 0xfffd;
    }
    for (int i = 1; i <= need; i++) {
        if (p[i] < lo || p[i] > hi) {  /* the maximal valid part becomes one U+FFFD */
            *pp += i;
            return 0xfffd;
        }
        c = (c << 6) | (p[i] & 0x3f);
        lo = 0x80, hi = 0xbf;
    }
    *pp += need + 1;
    return c;
}

size_t afc_put_utf8(unsigned long c, char *o)
{
    if (c < 0x80) {
        o[0] = (char)c;
        return 1;
    }
    if (c < 0x800) {
        o[0] = (char)(0xc0 | (c >> 6)), o[1] = (char)(0x80 | (c & 0x3f));
        return 2;
    }
    if (c < 0x10000) {
        o[0] = (char)(0xe0 | (c >> 12)), o[1] = (char)(0x80 | ((c >> 6) & 0x3f)), o[2] = (char)(0x80 | (c & 0x3f));
        return 3;
    }
    o[0] = (char)(0xf0 | (c >> 18)), o[1] = (char)(0x80 | ((c >> 12) & 0x3f));
    o[2] = (char)(0x80 | ((c >> 6) & 0x3f)), o[3] = (char)(0x80 | (c & 0x3f));
    return 4;
}

char *afc_repr_chars(const unsigned long *c, long count, char *out, size_t n)
{
    /* The quote: ' unless the text has ' and no ". */
    int single = 0, dbl = 0;
    for (long i = 0; i < count; i++)
        single |= c[i] == '\'', dbl |= c[i] == '"';
    const char quote = single && !dbl ? '"' : '\'';
    size_t k = 0;
    if (n < 16) {
        if (n)
            out[0] = 0;
        return out;
    }
    out[k++] = quote;
    for (long i = 0; i < count && k + 12 < n; i++) {
        const unsigned long ch = c[i];
        if (ch == (unsigned long)quote || ch == '\\') {
            out[k++] = '\\', out[k++] = (char)ch;
        } else if (ch == '\t') {
            out[k++] = '\\', out[k++] = 't';
        } else if (ch == '\n') {
            out[k++] = '\\', out[k++] = 'n';
        } else if (ch == '\r') {
            out[k++] = '\\', out[k++] = 'r';
        } else if (ch < 0x20 || ch == 0x7f) {
            k += (size_t)snprintf(out + k, n - k, "\\x%02lx", ch);
        } else if (ch < 0x7f || printable(ch)) {
            k += afc_put_utf8(ch, out + k);
        } else if (ch < 0x100) {
            k += (size_t)snprintf(out + k, n - k, "\\x%02lx", ch);
        } else if (ch < 0x10000) {
            k += (size_t)snprintf(out + k, n - k, "\\u%04lx", ch);
        } else {
            k += (size_t)snprintf(out + k, n - k, "\\U%08lx", ch);
        }
    }
    out[k++] = quote;
    out[k] = 0;
    return out;
}

char *afc_repr_str(const char *s, long max_chars, char *out, size_t n)
{
    unsigned long buf[512];
    long count = 0;
    const long cap = (long)(sizeof buf / sizeof *buf);
    while (*s && count < cap && (max_chars < 0 || count < max_chars))
        buf[count++] = afc_next_char(&s);
    return afc_repr_chars(buf, count, out, n);
}
