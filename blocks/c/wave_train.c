/* See wave_train.h: blocks/wecphys/excitation.py in C, operation for operation (complex products written out as
 * CPython computes them). */
#include <math.h>

#include "wec_model.h"
#include "wave_train.h"
#include "wecphys.h"

void excitation_at(int dof, double omega, double *re, double *im) {
    int lo = 0, hi = WAVE_OMEGAS - 1;
    double t;
    const double *r = EXCITATION_RE + dof * WAVE_OMEGAS, *i = EXCITATION_IM + dof * WAVE_OMEGAS;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (EXCITATION_OMEGAS[mid] <= omega)
            lo = mid;
        else
            hi = mid;
    }
    t = (omega - EXCITATION_OMEGAS[lo]) / (EXCITATION_OMEGAS[hi] - EXCITATION_OMEGAS[lo]);
    *re = r[lo] + t * (r[hi] - r[lo]);
    *im = i[lo] + t * (i[hi] - i[lo]);
}

void wave_train_init(WaveTrain *w, int n, const double *omega, const double *amplitude, const double *phase,
                     double t_ramp) {
    int k, d;
    w->n = n;
    w->t_ramp = t_ramp;
    w->has_clock = w->has_step = w->has_rotation = w->calls = 0;
    for (k = 0; k < n; k++) {
        w->omega[k] = omega[k], w->phase[k] = phase[k];
        w->c_re[0][k] = amplitude[k], w->c_im[0][k] = 0.0;
        for (d = 0; d < WAVE_DOFS; d++) {   /* X a as CPython's complex * float: (X.re a - X.im 0, X.re 0 + X.im a) */
            double xr, xi;
            excitation_at(d, omega[k], &xr, &xi);
            w->c_re[1 + d][k] = xr * amplitude[k] - xi * 0.0;
            w->c_im[1 + d][k] = xr * 0.0 + xi * amplitude[k];
        }
    }
}

static void exact(WaveTrain *w, double t) {
    int k, o;
    for (k = 0; k < w->n; k++) {
        double ur = cos(w->omega[k] * t + w->phase[k]), ui = sin(w->omega[k] * t + w->phase[k]);
        for (o = 0; o < WAVE_OUTPUTS; o++) {
            double cr = w->c_re[o][k], ci = w->c_im[o][k];
            w->p_re[o][k] = cr * ur - ci * ui;
            w->p_im[o][k] = cr * ui + ci * ur;
        }
    }
}

static void rotation(WaveTrain *w, double dt) {
    int k;
    for (k = 0; k < w->n; k++) w->r_re[k] = cos(w->omega[k] * dt), w->r_im[k] = sin(w->omega[k] * dt);
    w->has_rotation = 1;
}

static void advance_phasors(WaveTrain *w, double t) {
    double dt;
    int k, o;
    if (!w->has_clock || w->calls >= WAVE_RESYNC || t <= w->t) {
        exact(w, t);
        w->t = t, w->has_clock = 1, w->has_step = 0, w->calls = 0;
        return;
    }
    dt = t - w->t;
    if (!w->has_step || fabs(dt - w->step) > WAVE_SAME_STEP * w->step) {
        w->step = dt, w->has_step = 1;
        rotation(w, dt);
    } else if (!w->has_rotation) {
        rotation(w, w->step);
    }
    for (o = 0; o < WAVE_OUTPUTS; o++)
        for (k = 0; k < w->n; k++) {
            double pr = w->p_re[o][k], pi = w->p_im[o][k], rr = w->r_re[k], ri = w->r_im[k];
            w->p_re[o][k] = pr * rr - pi * ri;
            w->p_im[o][k] = pr * ri + pi * rr;
        }
    w->t = t;
    w->calls += 1;
}

void wave_train_at(WaveTrain *w, double t, double *eta, double *forces) {
    double ramp, s;
    int k, o;
    advance_phasors(w, t);
    ramp = wave_ramp(t, w->t_ramp);
    for (o = 0; o < WAVE_OUTPUTS; o++) {
        s = 0.0;
        for (k = 0; k < w->n; k++) s += w->p_re[o][k];
        if (o == 0)
            *eta = ramp * s;
        else
            forces[o - 1] = ramp * s;
    }
}

void wave_publish(Instance *m, WaveTrain *w, double t) {
    double forces[WAVE_DOFS];
    int d;
    wave_train_at(w, t, &R(eta), forces);
    for (d = 0; d < WAVE_DOFS; d++) m->s.r[EXCITATION_OUTPUT[d]] = forces[d];
}
