/* A buoy on a kinematic chain (blocks/chain_buoy.py over wecphys/chain.py): its chain's tables and state. The
 * chain's equations and tables are generated from its derivation (orchestrator.chains.derive.generate_c_module)
 * into <chain>_chain.c; CHAIN_JOINTS, CHAIN_INPUTS, CHAIN_PARAMETERS and CHAIN_HAS_LIMITS are in variables.h. */
#ifndef CHAIN_BUOY_H
#define CHAIN_BUOY_H

/* a joint's variables (indices of Reals; -1: none) */
typedef struct {
    int q, qd, qdd, damping, limit, start_position, start_rate;
} ChainJoint;

/* an input, its work output and the joints it acts on with their gains */
typedef struct {
    int input, work, n;
    int joint[CHAIN_JOINTS];
    double gain[CHAIN_JOINTS];
} ChainInput;

extern const int CHAIN_PARAMETER_TABLE[];   /* the Reals of the derivation's parameters, in its order */
extern const ChainJoint CHAIN_JOINT_TABLE[];
extern const ChainInput CHAIN_INPUT_TABLE[];

/* the generated equations: D(q) [n x n, rows], h = C(q, q') q' + dV/dq [n], V(q) */
void chain_mass_matrix(const double *q, const double *p, double *inertia);
void chain_dynamics_terms(const double *q, const double *qd, const double *p, double *inertia, double *bias);
double chain_potential(const double *q, const double *p);

typedef struct {
    double p[CHAIN_PARAMETERS], damping[CHAIN_JOINTS], limit[CHAIN_JOINTS];
    double q[CHAIN_JOINTS], qd[CHAIN_JOINTS], qdd[CHAIN_JOINTS], u[CHAIN_INPUTS], work[CHAIN_INPUTS];
    double stop_loss, damping_loss, max_substep;
    int held[CHAIN_JOINTS];          /* 0 free, +1 at the upper stop, -1 at the lower */
    int held_order[CHAIN_JOINTS];    /* the held joints in the order they were held (the Python dict's) */
    int n_held, stop_hits;
} ModelData;

#define STEP_PUBLISHES_OUTPUTS 1

#endif
