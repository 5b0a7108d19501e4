/* LinearGenerator (blocks/linear_generator.py): emf = N B(z) l v, L di/dt = emf - (R + R_load) i, B(z) = B0 - a z^2,
 * P = R_load i^2, F_pto = N B(z) l i; integrated exactly over each step with z and v held. */
#include <math.h>

#include "wec_model.h"

void model_inputs_changed(Instance *m) {
    R(emf) = coil_emf(&D.circuit, R(z), R(v));
    R(B) = flux_density(R(z), D.circuit.B0, D.circuit.a);
    R(F_pto) = coil_force(&D.circuit, R(z));
}

static void publish(Instance *m) {
    CoilCircuit *c = &D.circuit;
    R(i) = c->i;
    model_inputs_changed(m);
    R(P) = c->R_load * c->i * c->i;
    R(E) = c->E_load, R(E_coil) = c->E_coil, R(E_in) = c->E_input;
    R(E_mag) = coil_magnetic_energy(c);
}

int model_initialize(Instance *m) {
    if (R(R) + R(R_load) <= 0.0) {
        wec_log(m, WEC_ERROR, "%s: R + R_load = %g Ohm must be > 0 (a superconducting short circuit has no finite "
                "current response)", wec_instance_name(m), R(R) + R(R_load));
        return WEC_ERROR;
    }
    if (!wec_was_set(m, R_a)) {
        R(a) = default_curvature(R(B0), R(z_max));
    } else if (R(a) * R(z_max) * R(z_max) > R(B0)) {
        wec_log(m, WEC_ERROR, "%s: B(z) = B0 - a z^2 changes sign at |z| = %.4g m, inside the travel z_max = %g m "
                "(B0 = %g T, a = %g T/m2): lower a to at most B0 / z_max^2 = %g T/m2, or leave it unset",
                wec_instance_name(m), sqrt(R(B0) / R(a)), R(z_max), R(B0), R(a), default_curvature(R(B0), R(z_max)));
        return WEC_ERROR;
    }
    coil_init(&D.circuit, R(N), R(l), R(R), R(L), R(R_load), R(B0), R(a), R(i0));
    D.sign_warned = 0;
    publish(m);
    return WEC_OK;
}

int model_step(Instance *m, double t, double h) {
    double B = flux_density(R(z), D.circuit.B0, D.circuit.a);
    if (!D.sign_warned && B < 0.0) {
        D.sign_warned = 1;
        wec_log(m, WEC_WARNING, "%s: B(z) = %.4g T < 0 at z = %.4g m (t = %g s), beyond the generator's travel "
                "z_max = %g m: the flux density changed sign; give the generator the buoy's travel (its z_max)",
                wec_instance_name(m), B, R(z), t, R(z_max));
    }
    coil_advance(&D.circuit, R(z), R(v), h);
    publish(m);
    return WEC_OK;
}
