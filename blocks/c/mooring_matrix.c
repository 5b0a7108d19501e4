/* MooringMatrix (blocks/mooring_matrix.py): F = F0 - K x - C v about a point of a body, six DOFs (surge, sway,
 * heave, roll, pitch, yaw); E_stored = x.K_s.x / 2 - F0.x, E_dissipated and W_in = -F.v integrated with the inputs
 * held over each step. */
#include "wec_model.h"

#define ROW(p, i) R_##p##_##i##1, R_##p##_##i##2, R_##p##_##i##3, R_##p##_##i##4, R_##p##_##i##5, R_##p##_##i##6
#define MATRIX(p) ROW(p, 1), ROW(p, 2), ROW(p, 3), ROW(p, 4), ROW(p, 5), ROW(p, 6)
static const int K_AT[36] = {MATRIX(k)}, C_AT[36] = {MATRIX(c)};
static const int F0_AT[6] = {R_F0_1, R_F0_2, R_F0_3, R_F0_4, R_F0_5, R_F0_6};
static const int X_AT[6] = {R_surge, R_sway, R_heave, R_roll, R_pitch, R_yaw};
static const int V_AT[6] = {R_surge_rate, R_sway_rate, R_heave_rate, R_roll_rate, R_pitch_rate, R_yaw_rate};
static const int F_AT[6] = {R_F_surge, R_F_sway, R_F_heave, R_M_roll, R_M_pitch, R_M_yaw};

static void motion(Instance *m, double *x, double *v) {
    for (int k = 0; k < 6; k++) x[k] = m->s.r[X_AT[k]], v[k] = m->s.r[V_AT[k]];
}

void model_inputs_changed(Instance *m) {
    double x[6], v[6];
    motion(m, x, v);
    mooring_force(D.K, D.C, D.F0, x, v, D.F);
    for (int k = 0; k < 6; k++) m->s.r[F_AT[k]] = D.F[k];
    R(E_stored) = mooring_stored_energy(D.K, D.F0, x);
}

int model_initialize(Instance *m) {
    for (int k = 0; k < 36; k++) D.K[k] = m->s.r[K_AT[k]], D.C[k] = m->s.r[C_AT[k]];
    for (int k = 0; k < 6; k++) D.F0[k] = m->s.r[F0_AT[k]];
    D.work = D.dissipated = 0.0;
    model_inputs_changed(m);
    R(W_in) = R(E_dissipated) = 0.0;
    return WEC_OK;
}

int model_step(Instance *m, double t, double h) {
    double x[6], v[6], power = 0.0;
    (void)t;
    motion(m, x, v);
    for (int k = 0; k < 6; k++) power += D.F[k] * v[k];
    D.work -= power * h;
    D.dissipated += mooring_dissipated_power(D.K, D.C, x, v) * h;
    R(W_in) = D.work, R(E_dissipated) = D.dissipated;
    return WEC_OK;
}
