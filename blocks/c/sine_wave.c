/* SineWave (blocks/sine_wave.py): F = E_w width ramp(t) sin(2 pi t / T + phase), E_w = rho g H^2 / 8 (paper
 * eq. 16), tau = lever F, eta = H/2 ramp(t) sin(...). */
#include "wec_model.h"
#include "wecphys.h"

static void update(Instance *m, double t) {
    R(F) = wave_force(t, R(amplitude), R(T), R(phase), R(t_ramp));
    R(tau) = R(lever) * R(F);
    R(eta) = surface_elevation(t, R(H), R(T), R(phase), R(t_ramp));
}

int model_initialize(Instance *m) {
    double s = wave_steepness(R(H), R(T), R(g));
    if (s > BREAKING_STEEPNESS)
        wec_log(m, WEC_WARNING, "%s: wave H = %g m, T = %g s has steepness H/lambda = %.3f, above the deep-water "
                "breaking limit 1/7: such a regular wave would break; the run goes on as the paper's theoretical "
                "sea state", wec_instance_name(m), R(H), R(T), s);
    R(E_w) = wave_energy_density(R(H), R(rho), R(g));
    R(amplitude) = R(E_w) * R(width);
    update(m, m->s.start_time);
    return WEC_OK;
}

int model_step(Instance *m, double t, double h) {
    update(m, t + h);
    return WEC_OK;
}
