/* See seastate.h: blocks/wecphys/seastate.py in C, operation for operation. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "seastate.h"

#define PI 3.141592653589793
#define SIGMA_LOW 0.07
#define SIGMA_HIGH 0.09

/* ---- the Mersenne Twister, seeded by init_by_array of the seed's 32-bit words (as CPython's random.seed(int)) ---- */
static void init_genrand(PythonRandom *r, uint32_t s) {
    int i;
    r->mt[0] = s;
    for (i = 1; i < 624; i++) r->mt[i] = 1812433253U * (r->mt[i - 1] ^ (r->mt[i - 1] >> 30)) + (uint32_t)i;
    r->index = 624;
}

void python_random_seed(PythonRandom *r, unsigned long long seed) {
    uint32_t key[2];
    int length = 0, i = 1, j = 0, k;
    do {
        key[length++] = (uint32_t)(seed & 0xffffffffU);
        seed >>= 32;
    } while (seed);
    init_genrand(r, 19650218U);
    for (k = 624 > length ? 624 : length; k; k--) {
        r->mt[i] = (r->mt[i] ^ ((r->mt[i - 1] ^ (r->mt[i - 1] >> 30)) * 1664525U)) + key[j] + (uint32_t)j;
        i++, j++;
        if (i >= 624) r->mt[0] = r->mt[623], i = 1;
        if (j >= length) j = 0;
    }
    for (k = 623; k; k--) {
        r->mt[i] = (r->mt[i] ^ ((r->mt[i - 1] ^ (r->mt[i - 1] >> 30)) * 1566083941U)) - (uint32_t)i;
        i++;
        if (i >= 624) r->mt[0] = r->mt[623], i = 1;
    }
    r->mt[0] = 0x80000000U;
}

static uint32_t genrand(PythonRandom *r) {
    uint32_t y;
    if (r->index >= 624) {
        int k;
        for (k = 0; k < 624; k++) {
            y = (r->mt[k] & 0x80000000U) | (r->mt[(k + 1) % 624] & 0x7fffffffU);
            r->mt[k] = r->mt[(k + 397) % 624] ^ (y >> 1) ^ (y & 1U ? 0x9908b0dfU : 0U);
        }
        r->index = 0;
    }
    y = r->mt[r->index++];
    y ^= y >> 11;
    y ^= (y << 7) & 0x9d2c5680U;
    y ^= (y << 15) & 0xefc60000U;
    return y ^ (y >> 18);
}

double python_random(PythonRandom *r) {
    uint32_t a = genrand(r) >> 5, b = genrand(r) >> 6;
    return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0);
}

/* ---- spectra ---- */
double pierson_moskowitz(double f, double Hs, double Tp) {
    double b;
    if (f <= 0.0) return 0.0;
    b = 1.25 / pow(Tp, 4.0);
    return b * pow(Hs / 2.0, 2.0) * pow(f, -5.0) * exp(-b * pow(f, -4.0));
}

double jonswap(double f, double Hs, double Tp, double gamma) {
    double fp, sigma, r;
    if (f <= 0.0) return 0.0;
    fp = 1.0 / Tp;
    sigma = f <= fp ? SIGMA_LOW : SIGMA_HIGH;
    r = exp(-pow(f - fp, 2.0) / (2.0 * pow(sigma, 2.0) * pow(fp, 2.0)));
    return (1.0 - 0.287 * log(gamma)) * pierson_moskowitz(f, Hs, Tp) * pow(gamma, r);
}

double spectral_moment(int n_points, const double *freqs, const double *density, int n) {
    double total = 0.0;
    int k;
    for (k = 0; k < n_points - 1; k++) {
        double f0 = freqs[k], f1 = freqs[k + 1];
        total += 0.5 * (f1 - f0) * (pow(f0, n) * density[k] + pow(f1, n) * density[k + 1]);
    }
    return total;
}

double interpolate(double x, int n, const double *xs, const double *ys) {
    int lo = 0, hi = n - 1;
    double t;
    if (x < xs[0] || x > xs[n - 1]) return 0.0;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (xs[mid] <= x)
            lo = mid;
        else
            hi = mid;
    }
    t = xs[hi] > xs[lo] ? (x - xs[lo]) / (xs[hi] - xs[lo]) : 0.0;
    return ys[lo] + t * (ys[hi] - ys[lo]);
}

double spectrum_density(const Spectrum *s, double f) {
    if (s->kind == 2) return interpolate(f, s->n, s->freqs, s->values);
    if (s->kind == 0) return jonswap(f, s->Hs, s->Tp, s->gamma);
    return pierson_moskowitz(f, s->Hs, s->Tp);
}

void sea_components(const Spectrum *s, double f_low, double f_high, int count, unsigned long long seed, double *omega,
                    double *amplitude, double *phase) {
    PythonRandom rng;
    double df = (f_high - f_low) / count;
    int k;
    python_random_seed(&rng, seed);
    for (k = 0; k < count; k++) {
        double lo = f_low + k * df, f, energy;
        f = lo + python_random(&rng) * df;
        phase[k] = 2.0 * PI * python_random(&rng);
        energy = df / 6.0 * (spectrum_density(s, lo) + 4.0 * spectrum_density(s, lo + 0.5 * df) +
                             spectrum_density(s, lo + df));
        omega[k] = 2.0 * PI * f;
        amplitude[k] = sqrt(2.0 * energy);
    }
}

double significant_height(int n, const double *amplitude) {
    double s = 0.0;
    int k;
    for (k = 0; k < n; k++) s += amplitude[k] * amplitude[k];
    return 4.0 * sqrt(s / 2.0);
}

double energy_period(int n, const double *omega, const double *amplitude) {
    double m0 = 0.0, m_1 = 0.0;
    int k;
    for (k = 0; k < n; k++) m0 += amplitude[k] * amplitude[k];
    m0 = m0 / 2.0;
    for (k = 0; k < n; k++) m_1 += amplitude[k] * amplitude[k] / (omega[k] / (2.0 * PI));
    m_1 = m_1 / 2.0;
    return m0 > 0 ? m_1 / m0 : 0.0;
}

/* ---- NDBC spectral wave density files ---- */
static int days_in_month(int y, int m) {
    static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    return m == 2 && ((y % 4 == 0 && y % 100 != 0) || y % 400 == 0) ? 29 : days[m - 1];
}

/* a datetime's fields, as datetime(*ints) checks them; 0 when not a time */
static int valid_time(const long *t) {
    return t[0] >= 1 && t[0] <= 9999 && t[1] >= 1 && t[1] <= 12 && t[2] >= 1 && t[2] <= days_in_month((int)t[0], (int)t[1]) &&
           t[3] >= 0 && t[3] <= 23 && t[4] >= 0 && t[4] <= 59;
}

/* split a line at whitespace into at most max fields (in place); the count */
static int split(char *line, char **fields, int max) {
    int n = 0;
    char *token = strtok(line, " \t\r\n\v\f");
    while (token && n < max) {
        fields[n++] = token;
        token = strtok(NULL, " \t\r\n\v\f");
    }
    return token ? max + 1 : n;
}

static int number(const char *text, double *x) {
    char *end;
    *x = strtod(text, &end);
    return end != text && *end == '\0';
}

static int integer(const char *text, long *x) {
    char *end;
    *x = strtol(text, &end, 10);
    return end != text && *end == '\0';
}

int read_ndbc_spectrum(const char *path, const char *when, int *n, double *freqs, double *values, char *error,
                       int error_size) {
    FILE *file;
    char line[16384], *fields[SEASTATE_MAX_FREQUENCIES + 8], tail;
    long target[5], stamp[5], first[5], last[5];
    int line_no = 0, header = 0, have_first = 0, count, k, c;
    if (sscanf(when, " %ld-%ld-%ld %ld:%ld %c", &target[0], &target[1], &target[2], &target[3], &target[4], &tail) !=
            5 || !valid_time(target)) {
        snprintf(error, error_size, "%s: the time '%s' is not 'YYYY-MM-DD HH:MM'", path, when);
        return -1;
    }
    file = fopen(path, "rb");
    if (!file) {
        snprintf(error, error_size, "%s: cannot read the spectrum file (it does not open)", path);
        return -1;
    }
    while (fgets(line, sizeof line, file)) {
        char *p = line;
        line_no++;
        for (c = 0; line[c]; c++)
            if ((unsigned char)line[c] > 127) {
                snprintf(error, error_size, "%s: cannot read the spectrum file (a byte that is not ASCII, line %d)",
                         path, line_no);
                fclose(file);
                return -1;
            }
        while (*p && isspace((unsigned char)*p)) p++;
        if (!*p) continue;
        if (!header) {
            for (c = 0; line[c]; c++)
                if (line[c] == '#') line[c] = ' ';
            count = split(line, fields, SEASTATE_MAX_FREQUENCIES + 5);
            if (count < 5 || strcmp(fields[0], "YY") || strcmp(fields[1], "MM") || strcmp(fields[2], "DD") ||
                strcmp(fields[3], "hh") || strcmp(fields[4], "mm") || count > SEASTATE_MAX_FREQUENCIES + 5) {
                snprintf(error, error_size, "%s:%d: not an NDBC spectral wave density file (the header is '#YY MM DD hh "
                         "mm' and the frequencies)", path, line_no);
                fclose(file);
                return -1;
            }
            *n = count - 5;
            for (k = 0; k < *n; k++)
                if (!number(fields[5 + k], &freqs[k])) {
                    snprintf(error, error_size, "%s:%d: the header's frequencies are not numbers", path, line_no);
                    fclose(file);
                    return -1;
                }
            header = line_no;
            continue;
        }
        if (*p == '#') continue;
        count = split(line, fields, SEASTATE_MAX_FREQUENCIES + 6);
        for (k = 0; k < 5 && k < count; k++)
            if (!integer(fields[k], &stamp[k])) break;
        if (count < 5 || k < 5 || !valid_time(stamp)) {
            snprintf(error, error_size, "%s:%d: malformed row (expected the time YY MM DD hh mm and %d numbers)", path,
                     line_no, *n);
            fclose(file);
            return -1;
        }
        for (k = 5; k < count && k - 5 < SEASTATE_MAX_FREQUENCIES; k++)
            if (!number(fields[k], &values[k - 5])) {
                snprintf(error, error_size, "%s:%d: malformed row (expected the time YY MM DD hh mm and %d numbers)",
                         path, line_no, *n);
                fclose(file);
                return -1;
            }
        if (count - 5 != *n) {
            snprintf(error, error_size, "%s:%d: the row has %d values for %d frequencies", path, line_no, count - 5, *n);
            fclose(file);
            return -1;
        }
        if (!have_first) memcpy(first, stamp, sizeof first), have_first = 1;
        memcpy(last, stamp, sizeof last);
        if (!memcmp(stamp, target, sizeof stamp)) {
            for (k = 0; k < *n; k++)
                if (values[k] < 0.0 || values[k] != values[k]) {
                    snprintf(error, error_size, "%s:%d: a spectral density is negative or missing", path, line_no);
                    fclose(file);
                    return -1;
                }
            fclose(file);
            return 0;
        }
    }
    fclose(file);
    if (!header) {
        snprintf(error, error_size, "%s:1: not an NDBC spectral wave density file (the header is '#YY MM DD hh mm' and "
                 "the frequencies)", path);
        return -1;
    }
    if (have_first)
        snprintf(error, error_size, "%s: no record at %s (the file holds %04ld-%02ld-%02ld %02ld:%02ld to "
                 "%04ld-%02ld-%02ld %02ld:%02ld)", path, when, first[0], first[1], first[2], first[3], first[4],
                 last[0], last[1], last[2], last[3], last[4]);
    else
        snprintf(error, error_size, "%s: no record at %s (the file holds none to none)", path, when);
    return -1;
}
