/* RegularWave (blocks/regular_wave.py): eta = H/2 ramp(t) cos(2 pi t / T + phase) and the excitation Re(X(2 pi / T)
 * eta) on each DOF from the body's BEM coefficients (wave_train.c). */
#include <math.h>

#include "wec_model.h"
#include "wecphys.h"

#define PI 3.141592653589793
#define G_STANDARD 9.81

int model_initialize(Instance *m) {
    double omega = 2 * PI / R(T), lo = EXCITATION_OMEGAS[0], hi = EXCITATION_OMEGAS[WAVE_OMEGAS - 1];
    double amplitude = R(H) / 2.0, phase = R(phase), s = wave_steepness(R(H), R(T), G_STANDARD);
    if (!(lo <= omega && omega <= hi)) {
        wec_log(m, WEC_ERROR, "%s: the period T = %g s (omega = %.4g rad/s) is outside the BEM band of body %s, "
                "[%.4g, %.4g] rad/s (periods %.4g to %.4g s): give a period inside it, or solve the body over a wider "
                "band", wec_instance_name(m), R(T), omega, WAVE_BODY, lo, hi, 2 * PI / hi, 2 * PI / lo);
        return WEC_ERROR;
    }
    if (s > BREAKING_STEEPNESS)
        wec_log(m, WEC_WARNING, "%s: wave H = %g m, T = %g s has steepness H/lambda = %.3f, above the deep-water "
                "breaking limit 1/7: such a regular wave would break", wec_instance_name(m), R(H), R(T), s);
    omega = 2.0 * PI / R(T);   /* regular_components */
    wave_train_init(&D.train, 1, &omega, &amplitude, &phase, R(t_ramp));
    wave_publish(m, &D.train, m->s.start_time);
    return WEC_OK;
}

int model_step(Instance *m, double t, double h) {
    wave_publish(m, &D.train, t + h);
    return WEC_OK;
}
