/* See wecphys.h: the C mirror of blocks/wecphys, for the C FMUs. */
#include <math.h>

#include "wecphys.h"

#define PI 3.141592653589793

/* ---- wave.py ---- */
double wave_energy_density(double H, double rho, double g) { return rho * g * H * H / 8.0; }

double wave_ramp(double t, double t_ramp) {
    if (t_ramp <= 0.0 || t >= t_ramp) return 1.0;
    if (t <= 0.0) return 0.0;
    return 0.5 * (1.0 - cos(PI * t / t_ramp));
}

double wave_force(double t, double amplitude, double T, double phase, double t_ramp) {
    return amplitude * wave_ramp(t, t_ramp) * sin(2.0 * PI * t / T + phase);
}

double surface_elevation(double t, double H, double T, double phase, double t_ramp) {
    return 0.5 * H * wave_ramp(t, t_ramp) * sin(2.0 * PI * t / T + phase);
}

double wave_steepness(double H, double T, double g) { return H / (g * T * T / (2.0 * PI)); }

/* ---- generator.py ---- */
double flux_density(double z, double B0, double a) { return B0 - a * z * z; }

double default_curvature(double B0, double z_max) { return B0 / (z_max * z_max); }

void coil_init(CoilCircuit *c, double N, double l, double R, double L, double R_load, double B0, double a,
               double i0) {
    c->N = N, c->l = l, c->R = R, c->L = L, c->R_load = R_load, c->B0 = B0, c->a = a;
    c->i = i0;
    c->E_load = c->E_coil = c->E_input = 0.0;
}

static double force_factor(const CoilCircuit *c, double z) { return c->N * flux_density(z, c->B0, c->a) * c->l; }

double coil_emf(const CoilCircuit *c, double z, double v) { return force_factor(c, z) * v; }

double coil_force(const CoilCircuit *c, double z) { return force_factor(c, z) * c->i; }

double coil_magnetic_energy(const CoilCircuit *c) { return 0.5 * c->L * c->i * c->i; }

void coil_advance(CoilCircuit *c, double z, double v, double dt) {
    double r_total = c->R + c->R_load;
    double e = coil_emf(c, z, v);
    double i_inf = e / r_total;
    double tau = c->L / r_total;
    double x = dt / tau;
    double decay = exp(-x);
    double k = c->i - i_inf;
    double one_minus = -expm1(-x);
    double one_minus_2 = -expm1(-2.0 * x);
    double int_i = i_inf * dt + k * tau * one_minus;
    double int_i2 = i_inf * i_inf * dt + 2.0 * i_inf * k * tau * one_minus + k * k * 0.5 * tau * one_minus_2;
    c->E_load += c->R_load * int_i2;
    c->E_coil += c->R * int_i2;
    c->E_input += e * int_i;
    c->i = i_inf + k * decay;
}

/* ---- pto.py ---- */
double pto_force(double x, double v, double c, double k, double force_limit, double x_max, double k_guard) {
    double force = k * x + c * v;
    if (x_max > 0.0 && fabs(x) > x_max) force += k_guard * (x > 0.0 ? x - x_max : x + x_max);
    if (force_limit > 0.0) return fmax(-force_limit, fmin(force_limit, force));
    return force;
}

double electric_power(double mechanical, double eta) { return mechanical >= 0.0 ? eta * mechanical : mechanical / eta; }

void latching_init(Latching *l, double t_latch, double force_release) {
    l->t_latch = t_latch, l->force_release = force_release;
    l->until = 0.0, l->latched = 0, l->v_last = 0.0, l->count = 0;
}

int latching_update(Latching *l, double t, double v, double holding_force) {
    if (l->latched && (t >= l->until || (0.0 < l->force_release && l->force_release < fabs(holding_force)))) {
        l->latched = 0;
    } else if (!l->latched && l->v_last * v < 0.0) {
        l->until = t + l->t_latch;
        l->latched = 1;
        l->count += 1;
    }
    l->v_last = v;
    return l->latched;
}

void declutching_init(Declutching *d, double fraction) {
    d->fraction = fraction;
    d->n_crossings = 0;
    d->crossings[0] = d->crossings[1] = 0.0;
    d->v_last = 0.0;
}

int declutching_update(Declutching *d, double t, double v) {
    double half;
    if (d->v_last * v < 0.0) {
        if (d->n_crossings == 2) d->crossings[0] = d->crossings[1];
        d->crossings[d->n_crossings == 2 ? 1 : d->n_crossings] = t;
        if (d->n_crossings < 2) d->n_crossings += 1;
    }
    d->v_last = v;
    if (d->n_crossings < 2) return 1;
    half = d->crossings[1] - d->crossings[0];
    return t - d->crossings[1] >= d->fraction * half;
}

/* mooring.py */
void mooring_force(const double *K, const double *C, const double *F0, const double *x, const double *v, double *F) {
    for (int i = 0; i < 6; i++) {
        double kx = 0.0, cv = 0.0;
        for (int j = 0; j < 6; j++) kx += K[6 * i + j] * x[j];
        for (int j = 0; j < 6; j++) cv += C[6 * i + j] * v[j];
        F[i] = F0[i] - kx - cv;
    }
}

double mooring_stored_energy(const double *K, const double *F0, const double *x) {
    double elastic = 0.0, pre = 0.0;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) elastic += 0.5 * x[i] * K[6 * i + j] * x[j];
    for (int i = 0; i < 6; i++) pre += F0[i] * x[i];
    return elastic - pre;
}

double mooring_dissipated_power(const double *K, const double *C, const double *x, const double *v) {
    double circulatory = 0.0, damped = 0.0;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) circulatory += x[i] * 0.5 * (K[6 * i + j] - K[6 * j + i]) * v[j];
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) damped += v[i] * C[6 * i + j] * v[j];
    return damped + circulatory;
}
