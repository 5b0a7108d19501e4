/* IrregularWave (blocks/irregular_wave.py): eta = ramp(t) sum a_i cos(w_i t + p_i), a_i = sqrt(2 S(f_i) df), random
 * phases and in-bin frequencies from a JONSWAP, Pierson-Moskowitz or measured (NDBC) spectrum (seastate.c), and the
 * excitation on each DOF from the body's BEM coefficients (wave_train.c). */
#include <math.h>
#include <string.h>

#include "wec_model.h"

#define PI 3.141592653589793
#define PEAK_LOW 0.5       /* the components span this band around the peak frequency fp */
#define PEAK_HIGH 5.0
#define ENERGY_WARNING 0.99
#define GRID 500           /* points of an analytic spectrum from 0.2 fp to 10 fp, to measure its energy */

int model_initialize(Instance *m) {
    static double freqs[GRID > SEASTATE_MAX_FREQUENCIES ? GRID : SEASTATE_MAX_FREQUENCIES];
    static double values[GRID > SEASTATE_MAX_FREQUENCIES ? GRID : SEASTATE_MAX_FREQUENCIES];
    double omega[WAVE_COMPONENTS], amplitude[WAVE_COMPONENTS], phase[WAVE_COMPONENTS];
    double f_lo, f_hi, lo, hi, w_lo = EXCITATION_OMEGAS[0], w_hi = EXCITATION_OMEGAS[WAVE_OMEGAS - 1], total, share;
    int n_points, k, n = I(n_components);
    Spectrum spectrum = {0, R(Hs), R(Tp), R(gamma), 0, freqs, values};
    char error[1200];
    if (!strcmp(S(spectrum), "measured")) {
        spectrum.kind = 2;
        if (read_ndbc_spectrum(S(spectrum_file), S(spectrum_time), &n_points, freqs, values, error, sizeof error)) {
            wec_log(m, WEC_ERROR, "%s: spectrum_file: %s", wec_instance_name(m), error);
            return WEC_ERROR;
        }
        spectrum.n = n_points;
        f_lo = freqs[0], f_hi = freqs[n_points - 1];
    } else if (!strcmp(S(spectrum), "jonswap") || !strcmp(S(spectrum), "pierson-moskowitz")) {
        double fp = 1.0 / R(Tp);
        spectrum.kind = strcmp(S(spectrum), "jonswap") ? 1 : 0;
        n_points = GRID;
        for (k = 0; k < GRID; k++) {
            freqs[k] = fp * (0.2 + 0.02 * k);
            values[k] = spectrum_density(&spectrum, freqs[k]);
        }
        f_lo = PEAK_LOW * fp, f_hi = PEAK_HIGH * fp;
    } else {
        wec_log(m, WEC_ERROR, "%s: unknown spectrum '%s'; use one of jonswap, pierson-moskowitz, measured",
                wec_instance_name(m), S(spectrum));
        return WEC_ERROR;
    }
    lo = fmax(f_lo, w_lo / (2 * PI));
    hi = fmin(f_hi, w_hi / (2 * PI));
    if (!(lo < hi)) {
        wec_log(m, WEC_ERROR, "%s: the sea (%.4g to %.4g Hz) lies outside the BEM band of body %s, [%.4g, %.4g] rad/s "
                "(periods %.4g to %.4g s)", wec_instance_name(m), f_lo, f_hi, WAVE_BODY, w_lo, w_hi, 2 * PI / w_hi,
                2 * PI / w_lo);
        return WEC_ERROR;
    }
    sea_components(&spectrum, lo, hi, n, (unsigned long long)I(seed), omega, amplitude, phase);
    wave_train_init(&D.train, n, omega, amplitude, phase, R(t_ramp));
    R(Hm0) = significant_height(n, amplitude);
    R(Te) = energy_period(n, omega, amplitude);
    total = spectral_moment(n_points, freqs, values, 0);
    share = total > 0 ? pow(R(Hm0) / 4.0, 2.0) / total : 1.0;
    if (share < ENERGY_WARNING)
        wec_log(m, WEC_WARNING, "%s: the components carry %.1f %% of the spectrum's energy (the BEM band of body %s is "
                "[%.4g, %.4g] rad/s)", wec_instance_name(m), 100 * share, WAVE_BODY, w_lo, w_hi);
    wave_publish(m, &D.train, m->s.start_time);
    return WEC_OK;
}

int model_step(Instance *m, double t, double h) {
    wave_publish(m, &D.train, t + h);
    return WEC_OK;
}
