/* Sea states (the C mirror of blocks/wecphys/seastate.py): spectra, measured NDBC spectra and the components of an
 * irregular sea, whose random frequencies and phases come from the Mersenne Twister seeded as CPython's
 * random.Random(seed) is, so that the C and the Python FMU make the same sea from the same seed. */
#ifndef SEASTATE_H
#define SEASTATE_H

#include <stdint.h>

#define SEASTATE_MAX_FREQUENCIES 512   /* of a measured spectrum */

/* MT19937 (Matsumoto and Nishimura, 1998) with CPython's seeding of an int and its random() of 53 bits */
typedef struct {
    uint32_t mt[624];
    int index;
} PythonRandom;
void python_random_seed(PythonRandom *r, unsigned long long seed);
double python_random(PythonRandom *r);

double pierson_moskowitz(double f, double Hs, double Tp);
double jonswap(double f, double Hs, double Tp, double gamma);
double spectral_moment(int n_points, const double *freqs, const double *density, int n);
double interpolate(double x, int n, const double *xs, const double *ys);

/* a spectral density S(f) [m^2/Hz] */
typedef struct {
    int kind;   /* 0 jonswap, 1 pierson-moskowitz, 2 measured */
    double Hs, Tp, gamma;
    int n;
    const double *freqs, *values;
} Spectrum;
double spectrum_density(const Spectrum *s, double f);

/* the components (omega [rad/s], amplitude [m], phase [rad]) of `count` equal bins of [f_low, f_high] [Hz] */
void sea_components(const Spectrum *s, double f_low, double f_high, int count, unsigned long long seed, double *omega,
                    double *amplitude, double *phase);
double significant_height(int n, const double *amplitude);
double energy_period(int n, const double *omega, const double *amplitude);

/* the record at `when` ('YYYY-MM-DD HH:MM', UTC) of an NDBC spectral wave density file: 0, or -1 with a one-line
 * reason in `error` ("path:line: ...") */
int read_ndbc_spectrum(const char *path, const char *when, int *n, double *freqs, double *values, char *error,
                       int error_size);

#endif
