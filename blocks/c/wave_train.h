/* A sea of regular components at a body: eta(t) and the excitation of every DOF from the body's BEM excitation
 * coefficients (the C mirror of blocks/wecphys/excitation.py: ExcitationCoefficients and WaveTrain). Each output
 * (eta, then each DOF's excitation) is the real part of a sum of phasors c_k e^{i theta_k(t)}, advanced between exact
 * evaluations (every WAVE_RESYNC calls, and whenever the step changes) by a rotation e^{i omega dt}. Sizes from
 * variables.h: WAVE_COMPONENTS (at most), WAVE_DOFS, WAVE_OMEGAS (the BEM grid). */
#ifndef WAVE_TRAIN_H
#define WAVE_TRAIN_H

#define WAVE_OUTPUTS (1 + WAVE_DOFS)
#define WAVE_RESYNC 1000
#define WAVE_SAME_STEP 1e-9

/* the body's BEM excitation coefficients X(omega) [N/m, N.m/m] on its grid, generated: re and im by [dof][omega] */
extern const double EXCITATION_OMEGAS[];
extern const double EXCITATION_RE[];
extern const double EXCITATION_IM[];
extern const int EXCITATION_OUTPUT[];   /* the Real of each DOF's excitation output */

typedef struct {
    int n;                                        /* components */
    double omega[WAVE_COMPONENTS], phase[WAVE_COMPONENTS], t_ramp;
    double c_re[WAVE_OUTPUTS][WAVE_COMPONENTS], c_im[WAVE_OUTPUTS][WAVE_COMPONENTS];   /* each output's coefficients */
    double p_re[WAVE_OUTPUTS][WAVE_COMPONENTS], p_im[WAVE_OUTPUTS][WAVE_COMPONENTS];   /* the phasors */
    double r_re[WAVE_COMPONENTS], r_im[WAVE_COMPONENTS];                               /* the rotation */
    double t, step;
    int has_clock, has_step, has_rotation, calls;
} WaveTrain;

/* X of a DOF at omega [rad/s] (linear in omega between the grid's frequencies; omega inside the band) */
void excitation_at(int dof, double omega, double *re, double *im);
/* a train of n components (omega [rad/s], amplitude [m], phase [rad]) inside the band */
void wave_train_init(WaveTrain *w, int n, const double *omega, const double *amplitude, const double *phase,
                     double t_ramp);
/* eta [m] and the excitation of each DOF at t [s] (called at increasing times, as a step's end) */
void wave_train_at(WaveTrain *w, double t, double *eta, double *forces);
/* a wave block's outputs at t [s]: its eta and each DOF's excitation output */
struct Instance;
void wave_publish(struct Instance *m, WaveTrain *w, double t);

#endif
