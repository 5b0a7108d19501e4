/* A buoy on a kinematic chain, a floating body or a device (blocks/chain_buoy.py over wecphys/chain.py): its
 * tables and state. The model's equations and tables are generated into <name>_chain.c: a chain's from its
 * derivation (orchestrator.chains.derive.generate_c_module), a body's or a device's from its generated data module
 * (orchestrator.ctarget.models). variables.h gives the sizes: CHAIN_JOINTS, CHAIN_INPUTS, CHAIN_PARAMETERS,
 * CHAIN_RADIATION_STATES, CHAIN_BODY_OUTPUTS, CHAIN_DOFS, and the switches CHAIN_HAS_LIMITS, CHAIN_LINEAR_MODEL (the
 * model says when it is linear: exact steps), CHAIN_HAS_DRAG (a device's quadratic drag), CHAIN_AT_Q (a device's
 * chain evaluated at q: its radiation B and C are on its CHAIN_DOFS body DOFs). */
#ifndef CHAIN_BUOY_H
#define CHAIN_BUOY_H

#include "linear_step.h"

#define CHAIN_STATES (2 * CHAIN_JOINTS + CHAIN_RADIATION_STATES)   /* s = q, q', x */
#define CHAIN_Z (CHAIN_STATES + CHAIN_INPUTS)                       /* z = s, u */
#define CHAIN_NR (CHAIN_RADIATION_STATES > 0 ? CHAIN_RADIATION_STATES : 1)

/* a parameter of the model: a Real ('r') or a Boolean ('b', as 1.0 or 0.0) and its index */
typedef struct {
    char type;
    int index;
} ChainParameter;

/* a joint's variables (indices of Reals; -1: none) */
typedef struct {
    int q, qd, qdd, damping, limit, start_position, start_rate, radiation_output;
} ChainJoint;

/* an input (or a body output), its work output and the joints it acts on (it reads) with their gains; at q
 * (CHAIN_AT_Q), the body DOF it is on (its gains are J_h(q)'s row: n = 0), else -1 */
typedef struct {
    int variable, work, n;
    int joint[CHAIN_JOINTS];
    double gain[CHAIN_JOINTS];
    int dof;
} ChainInput;

/* rows of a sparse matrix: row r's entries are col[start[r]..start[r+1]), val[...] */
typedef struct {
    const int *start, *col;
    const double *val;
} SparseRows;

/* a radiation state space x' = A x + B q', F_rad = C x, sparse and dense (the exact step's F takes them dense) */
typedef struct {
    int states;   /* this variant's (at most CHAIN_RADIATION_STATES; the others stay zero) */
    SparseRows A, B, C;
    const double *A_dense, *B_dense, *C_dense;   /* states x states, states x joints, joints x states */
} ChainRadiation;

extern const ChainParameter CHAIN_PARAMETER_TABLE[];   /* the model's parameters, in its order */
extern const ChainJoint CHAIN_JOINT_TABLE[];
extern const ChainInput CHAIN_INPUT_TABLE[];
extern const ChainInput CHAIN_BODY_OUTPUT_TABLE[];     /* a device's bodies: a DOF's motion, J q */

/* the generated equations: D(q) [n x n, rows], h = C(q, q') q' + dV/dq (+ a device's drag) [n], V(q) */
void chain_mass_matrix(const double *q, const double *p, double *inertia);
void chain_dynamics_terms(const double *q, const double *qd, const double *p, double *inertia, double *bias);
double chain_potential(const double *q, const double *p);
int chain_linear(const double *p);                              /* CHAIN_LINEAR_MODEL */
double chain_dissipation(const double *q, const double *qd, const double *p);   /* CHAIN_HAS_DRAG: [W] */
const ChainRadiation *chain_radiation(const double *p);        /* CHAIN_RADIATION_STATES > 0 */
/* CHAIN_AT_Q: J_h(q), CHAIN_DOFS x n rows (the body DOFs' velocities per joint rate), and X(q) [m, rad] */
void chain_hydro_jacobian(const double *q, const double *p, double *J);
void chain_displacement(const double *q, const double *p, double *X);

typedef struct {
    double p[CHAIN_PARAMETERS], damping[CHAIN_JOINTS], limit[CHAIN_JOINTS];
    double q[CHAIN_JOINTS], qd[CHAIN_JOINTS], qdd[CHAIN_JOINTS], u[CHAIN_INPUTS], work[CHAIN_INPUTS];
    double x[CHAIN_NR];                /* radiation states */
    double stop_loss, damping_loss, radiated, max_substep;
    int held[CHAIN_JOINTS];            /* 0 free, +1 at the upper stop, -1 at the lower */
    int held_order[CHAIN_JOINTS];      /* the held joints in the order they were held (the Python dict's) */
    int n_held, stop_hits;
} ModelData;

/* the exact steps of a linear model, made from its parameters: kept outside the FMU state (as wecphys.linear keeps
 * them in a cache beside the dynamics), rebuilt when the parameters differ */
typedef struct {
    int built, linear, n_steps, ns, nz;   /* ns, nz: this variant's sizes of s and z */
    double p[CHAIN_PARAMETERS];
    double F[CHAIN_STATES * CHAIN_STATES], G[CHAIN_STATES * (CHAIN_INPUTS > 0 ? CHAIN_INPUTS : 1)];
    double Q[2][CHAIN_Z * CHAIN_Z];    /* the books' quadratic forms: damping loss, radiated energy */
    int has_Q[2];
    double acceleration_rows[CHAIN_JOINTS * CHAIN_Z], energy_rows[4 * CHAIN_JOINTS * CHAIN_JOINTS];
    double h[LINEAR_MAX_STEP_LENGTHS];
    double transition[LINEAR_MAX_STEP_LENGTHS][CHAIN_STATES * CHAIN_Z];
    double W[LINEAR_MAX_STEP_LENGTHS][2][CHAIN_Z * CHAIN_Z];
} ModelCache;
#define MODEL_HAS_CACHE 1

#define MODEL_HAS_FEEDTHROUGH 1
#define MODEL_CHECKS_STEP 1
#define STEP_PUBLISHES_OUTPUTS 1

#endif
