/* The PTO family (blocks/linear_pto.py, latching_pto.py, declutching_pto.py): F_pto = k x + c v with the stroke
 * guard, within F_max; P = F_pto v, P_elec after the efficiency, E and E_elec their integrals with the inputs held
 * over each step. LatchingPTO (PTO_LATCHING) holds the joint with c_latch v for t_latch after each zero crossing of
 * v; DeclutchingPTO (PTO_DECLUTCHING) is off for `fraction` of each half-cycle. */
#include <math.h>

#include "wec_model.h"

static double force(Instance *m) {
#ifdef PTO_LATCHING
    D.held = latching_update(&D.latching, D.t_now, R(v), R(c_latch) * R(v));
    I(latches) = D.latching.count;
    if (D.held)
        return R(F_max) > 0 ? fmax(-R(F_max), fmin(R(F_max), R(c_latch) * R(v))) : R(c_latch) * R(v);
#endif
#ifdef PTO_DECLUTCHING
    if (!declutching_update(&D.declutching, D.t_now, R(v))) return 0.0;
#endif
    return pto_force(R(x), R(v), R(c), R(k), R(F_max), R(x_max), R(k_guard));
}

void model_inputs_changed(Instance *m) {
    R(F_pto) = force(m);
    R(P) = R(F_pto) * R(v);
    R(P_elec) = electric_power(R(P), R(eta));
#ifdef PTO_LATCHING
    R(P_brake) = D.held ? R(P) : 0.0;
    if (D.held) R(P) = R(P_elec) = 0.0;
#endif
}

int model_initialize(Instance *m) {
#ifdef PTO_LATCHING
    latching_init(&D.latching, R(t_latch), R(F_release));
    D.energy_brake = R(E_brake) = 0.0;
#endif
#ifdef PTO_DECLUTCHING
    declutching_init(&D.declutching, R(fraction));
#endif
    D.t_now = m->s.start_time;
    D.energy = D.energy_elec = 0.0;
    model_inputs_changed(m);
    R(E) = R(E_elec) = 0.0;
    return WEC_OK;
}

int model_step(Instance *m, double t, double h) {
#ifdef PTO_LATCHING
    D.energy_brake += R(P_brake) * h;
    R(E_brake) = D.energy_brake;
#endif
    D.energy += R(P) * h;
    D.energy_elec += R(P_elec) * h;
    R(E) = D.energy, R(E_elec) = D.energy_elec;
    D.t_now = t + h;
    return WEC_OK;
}
