/* The physics of the short laws in C: a mirror of blocks/wecphys (wave.py, generator.py, pto.py, mooring.py), function for
 * function and operation for operation, so that a C FMU and its Python FMU agree to round-off (tested:
 * tests/test_c_fmus.py runs both on the same inputs). Knows nothing of FMI. */
#ifndef WECPHYS_H
#define WECPHYS_H

/* wave.py */
double wave_energy_density(double H, double rho, double g);
double wave_ramp(double t, double t_ramp);
double wave_force(double t, double amplitude, double T, double phase, double t_ramp);
double surface_elevation(double t, double H, double T, double phase, double t_ramp);
double wave_steepness(double H, double T, double g);
#define BREAKING_STEEPNESS (1.0 / 7.0)

/* generator.py */
double flux_density(double z, double B0, double a);
double default_curvature(double B0, double z_max);
typedef struct {
    double N, l, R, L, R_load, B0, a, i, E_load, E_coil, E_input;
} CoilCircuit;
void coil_init(CoilCircuit *c, double N, double l, double R, double L, double R_load, double B0, double a,
               double i0);
double coil_emf(const CoilCircuit *c, double z, double v);
double coil_force(const CoilCircuit *c, double z);
double coil_magnetic_energy(const CoilCircuit *c);
void coil_advance(CoilCircuit *c, double z, double v, double dt);

/* pto.py */
double pto_force(double x, double v, double c, double k, double force_limit, double x_max, double k_guard);
double electric_power(double mechanical, double eta);
typedef struct {
    double t_latch, force_release, until, v_last;
    int latched, count;   /* latched: `until` holds the end of the current latch */
} Latching;
void latching_init(Latching *l, double t_latch, double force_release);
int latching_update(Latching *l, double t, double v, double holding_force);
typedef struct {
    double fraction, crossings[2], v_last;
    int n_crossings;
} Declutching;
void declutching_init(Declutching *d, double fraction);
int declutching_update(Declutching *d, double t, double v);

/* mooring.py: K and C row-major 6 x 6, F0, x, v and F six */
void mooring_force(const double *K, const double *C, const double *F0, const double *x, const double *v, double *F);
double mooring_stored_energy(const double *K, const double *F0, const double *x);
double mooring_dissipated_power(const double *K, const double *C, const double *x, const double *v);

#endif
