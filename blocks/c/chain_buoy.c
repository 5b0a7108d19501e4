/* A buoy on a kinematic chain: D(q) q'' + C(q, q') q' + dV/dq = Q - c q', integrated by RK4 sub-steps with the
 * travel limits as inelastic hard stops located inside the step (Illinois method), the joint held while the forces
 * push it outward. The C port of blocks/wecphys/chain.py (ChainDynamics) and blocks/chain_buoy.py (ChainBuoy),
 * operation for operation, so that both agree to round-off; the chain's own equations are generated. */
#include <math.h>
#include <string.h>

#include "wec_model.h"

#define N CHAIN_JOINTS
#define M CHAIN_INPUTS
#define NY (2 * N + M + 1)   /* y = q, q', the inputs' works, the damping loss */
#define LOCATE_TOL 1e-13
#define LOCATE_MAX_ITER 80
#define MAX_CONTACTS_PER_SUBSTEP 64
#define MAX_SUBSTEPS_PER_STEP 1000000.0

/* ---- wecphys.linear.solve_linear: A x = b, closed forms up to 3, else Gaussian elimination with pivoting ---- */
static void solve_linear(int n, const double *A, const double *b, double *x) {
    double W[N][N + 1];
    int r, c, k;
    if (n == 1) {
        x[0] = b[0] / A[0];
        return;
    }
    if (n == 2) {
        double det = A[0] * A[3] - A[1] * A[2];
        x[0] = (b[0] * A[3] - A[1] * b[1]) / det;
        x[1] = (A[0] * b[1] - A[2] * b[0]) / det;
        return;
    }
    if (n == 3) {
        double a = A[0], b_ = A[1], c_ = A[2], d = A[3], e = A[4], f = A[5], g = A[6], h = A[7], i = A[8];
        double ei_fh = e * i - f * h, fg_di = f * g - d * i, dh_eg = d * h - e * g;
        double det = a * ei_fh + b_ * fg_di + c_ * dh_eg;
        double r0 = b[0], r1 = b[1], r2 = b[2];
        x[0] = (r0 * ei_fh + b_ * (f * r2 - r1 * i) + c_ * (r1 * h - e * r2)) / det;
        x[1] = (a * (r1 * i - f * r2) + r0 * fg_di + c_ * (d * r2 - r1 * g)) / det;
        x[2] = (a * (e * r2 - r1 * h) + b_ * (r1 * g - d * r2) + r0 * dh_eg) / det;
        return;
    }
    for (r = 0; r < n; r++) {
        for (c = 0; c < n; c++) W[r][c] = A[r * n + c];
        W[r][n] = b[r];
    }
    for (c = 0; c < n; c++) {
        int p = c;
        double swap[N + 1];
        for (r = c + 1; r < n; r++)
            if (fabs(W[r][c]) > fabs(W[p][c])) p = r;
        memcpy(swap, W[c], sizeof swap);
        memcpy(W[c], W[p], sizeof swap);
        memcpy(W[p], swap, sizeof swap);
        for (r = c + 1; r < n; r++) {
            double f = W[r][c] / W[c][c];
            if (f != 0.0)
                for (k = c; k < n + 1; k++) W[r][k] -= f * W[c][k];
        }
    }
    for (r = n - 1; r >= 0; r--) {
        double s = 0.0;
        for (k = r + 1; k < n; k++) s += W[r][k] * x[k];
        x[r] = W[r][n] - s;
        x[r] = x[r] / W[r][r];
    }
}

/* ---- the dynamics ---- */

static double kinetic_energy(const ModelData *d, const double *q, const double *qd) {
    double Dm[N * N], total = 0.0;
    int r, c;
    chain_mass_matrix(q, d->p, Dm);
    for (r = 0; r < N; r++) {
        double row = 0.0;
        for (c = 0; c < N; c++) row += Dm[r * N + c] * qd[c];
        total += qd[r] * row;
    }
    return 0.5 * total;
}

static void generalized_forces(const ModelData *d, const double *u, double *Q) {
    int k, j;
    for (j = 0; j < N; j++) Q[j] = 0.0;
    for (k = 0; k < M; k++)
        for (j = 0; j < CHAIN_INPUT_TABLE[k].n; j++) Q[CHAIN_INPUT_TABLE[k].joint[j]] += CHAIN_INPUT_TABLE[k].gain[j] * u[k];
}

/* q'' with the joints held[i] != 0 locked (their q'' = 0) */
static void accelerations(const ModelData *d, const double *q, const double *qd, const double *Q, const int *held,
                          double *qdd) {
    double Dm[N * N], h[N], rhs[N], sub[N * N], subrhs[N], sol[N];
    int free_[N], n_free = 0, any_held = 0, i, r, c;
    chain_dynamics_terms(q, qd, d->p, Dm, h);
    for (i = 0; i < N; i++) {
        rhs[i] = Q[i] - h[i] - d->damping[i] * qd[i];
        any_held |= held[i] != 0;
    }
    if (!any_held) {
        solve_linear(N, Dm, rhs, qdd);
        return;
    }
    for (i = 0; i < N; i++) {
        qdd[i] = 0.0;
        if (!held[i]) free_[n_free++] = i;
    }
    if (!n_free) return;
    for (r = 0; r < n_free; r++) {
        for (c = 0; c < n_free; c++) sub[r * n_free + c] = Dm[free_[r] * N + free_[c]];
        subrhs[r] = rhs[free_[r]];
    }
    solve_linear(n_free, sub, subrhs, sol);
    for (r = 0; r < n_free; r++) qdd[free_[r]] = sol[r];
}

static void derivative(const ModelData *d, const double *y, const double *Q, const int *held, double *dy) {
    const double *q = y, *qd = y + N;
    double dissipated = 0.0;
    int k, j;
    for (j = 0; j < N; j++) dy[j] = qd[j];
    accelerations(d, q, qd, Q, held, dy + N);
    for (k = 0; k < M; k++) {
        double power = 0.0;
        for (j = 0; j < CHAIN_INPUT_TABLE[k].n; j++)
            power += CHAIN_INPUT_TABLE[k].gain[j] * d->u[k] * qd[CHAIN_INPUT_TABLE[k].joint[j]];
        dy[2 * N + k] = power;
    }
    for (j = 0; j < N; j++) dissipated += d->damping[j] * qd[j] * qd[j];
    dy[2 * N + M] = dissipated;
}

static void rk4(const ModelData *d, const double *y, const double *Q, double h, const int *held, double *out) {
    double k1[NY], k2[NY], k3[NY], k4[NY], t[NY], h6 = h / 6.0;
    int i;
    derivative(d, y, Q, held, k1);
    for (i = 0; i < NY; i++) t[i] = y[i] + 0.5 * h * k1[i];
    derivative(d, t, Q, held, k2);
    for (i = 0; i < NY; i++) t[i] = y[i] + 0.5 * h * k2[i];
    derivative(d, t, Q, held, k3);
    for (i = 0; i < NY; i++) t[i] = y[i] + h * k3[i];
    derivative(d, t, Q, held, k4);
    for (i = 0; i < NY; i++) out[i] = y[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

static void pack(const ModelData *d, double *y) {
    memcpy(y, d->q, sizeof d->q);
    memcpy(y + N, d->qd, sizeof d->qd);
    memcpy(y + 2 * N, d->work, sizeof d->work);
    y[2 * N + M] = d->damping_loss;
}

static void unpack(ModelData *d, const double *y) {
    int i;
    memcpy(d->q, y, sizeof d->q);
    memcpy(d->qd, y + N, sizeof d->qd);
    memcpy(d->work, y + 2 * N, sizeof d->work);
    d->damping_loss = y[2 * N + M];
    for (i = 0; i < N; i++)
        if (d->held[i]) d->qd[i] = 0.0;
}

static void hold(ModelData *d, int joint, int side) {
    if (!d->held[joint]) d->held_order[d->n_held++] = joint;
    d->held[joint] = side;
}

static void release(ModelData *d, int joint) {
    int k, w = 0;
    d->held[joint] = 0;
    for (k = 0; k < d->n_held; k++)
        if (d->held_order[k] != joint) d->held_order[w++] = d->held_order[k];
    d->n_held = w;
}

/* the first free limited joint (in joint order) that y_new carries past its stop, or -1 */
static int first_contact(const ModelData *d, const double *y_new) {
    int i;
    for (i = 0; i < N; i++)
        if (d->limit[i] > 0.0 && !d->held[i] && fabs(y_new[i]) > d->limit[i]) return i;
    return -1;
}

/* the fraction of the sub-step at which |q_joint| reaches its limit (Illinois method) */
static double locate(const ModelData *d, const double *y, const double *Q, double h, int joint) {
    double lim = d->limit[joint], tol = LOCATE_TOL * fmax(1.0, lim), out[NY];
    double s_lo = 0.0, f_lo = fabs(y[joint]) - lim, s_hi = 1.0, f_hi;
    int side = 0, it;
    rk4(d, y, Q, h, d->held, out);
    f_hi = fabs(out[joint]) - lim;
    for (it = 0; it < LOCATE_MAX_ITER; it++) {
        double s = (s_lo * f_hi - s_hi * f_lo) / (f_hi - f_lo), f;
        rk4(d, y, Q, s * h, d->held, out);
        f = fabs(out[joint]) - lim;
        if (fabs(f) <= tol) return s;
        if (f > 0.0) {
            s_hi = s, f_hi = f;
            if (side == -1) f_lo *= 0.5;
            side = -1;
        } else {
            s_lo = s, f_lo = f;
            if (side == 1) f_hi *= 0.5;
            side = 1;
        }
        if (s_hi - s_lo < LOCATE_TOL) break;
    }
    return s_hi;
}

/* free each held joint (but those pinned) whose unconstrained acceleration points back inside */
static void release_check(ModelData *d, const double *Q, const int *pinned) {
    int order[N], n = d->n_held, k, j;
    memcpy(order, d->held_order, sizeof(int) * n);
    for (k = 0; k < n; k++) {
        int i = order[k], others[N];
        double qdd[N];
        if (pinned[i] || !d->held[i]) continue;
        for (j = 0; j < N; j++) others[j] = j == i ? 0 : d->held[j];
        accelerations(d, d->q, d->qd, Q, others, qdd);
        if (qdd[i] * d->held[i] < 0.0) release(d, i);
    }
}

static void impact(ModelData *d, int joint) {
    int side = d->q[joint] > 0 ? 1 : -1;
    double before;
    d->q[joint] = side * d->limit[joint];
    before = kinetic_energy(d, d->q, d->qd);
    d->qd[joint] = 0.0;
    d->stop_loss += before - kinetic_energy(d, d->q, d->qd);
    d->stop_hits += 1;
    hold(d, joint, side);
}

/* integrate over dt with the inputs d->u held; *first_impact: the time into the step of the first stop contact,
 * or -1; WEC_ERROR when a sub-step's contacts do not settle */
static int advance(Instance *m, double dt, double *first_impact) {
    ModelData *d = &D;
    double Q[N], h_sub, y[NY], y_new[NY];
    int n_sub = (int)ceil(dt / d->max_substep - 1e-9), k, contacts, joint;
    if (n_sub < 1) n_sub = 1;
    h_sub = dt / n_sub;
    *first_impact = -1.0;
    generalized_forces(d, d->u, Q);
    for (k = 0; k < n_sub; k++) {
        double remaining = h_sub;
        int pinned[N] = {0};
        for (contacts = 0; contacts < MAX_CONTACTS_PER_SUBSTEP; contacts++) {
            double s;
            int side;
            if (remaining <= 0.0) break;
            if (d->n_held) release_check(d, Q, pinned);
            pack(d, y);
            rk4(d, y, Q, remaining, d->held, y_new);
            joint = first_contact(d, y_new);
            if (joint < 0) {
                unpack(d, y_new);
                remaining = 0.0;
                continue;
            }
            side = y[joint] > 0 ? 1 : -1;
            if (fabs(y[joint]) >= d->limit[joint] - LOCATE_TOL * fmax(1.0, d->limit[joint]) &&
                side * y[N + joint] <= 0.0) {
                hold(d, joint, side);   /* released at rest at the stop and back at it: held to the sub-step's end */
                pinned[joint] = 1;
                continue;
            }
            s = locate(d, y, Q, remaining, joint);
            rk4(d, y, Q, s * remaining, d->held, y_new);
            unpack(d, y_new);
            impact(d, joint);
            if (*first_impact < 0.0) *first_impact = (k + 1) * h_sub - remaining * (1.0 - s);
            remaining *= (1.0 - s);
            if (remaining < 1e-15) break;
        }
        if (contacts == MAX_CONTACTS_PER_SUBSTEP) {
            wec_log(m, WEC_ERROR, "%s: more than %d stop contacts in one sub-step of %g s: the motion at the travel "
                    "limit does not settle (a smaller max_substep may help)", wec_instance_name(m),
                    MAX_CONTACTS_PER_SUBSTEP, h_sub);
            return WEC_ERROR;
        }
    }
    accelerations(d, d->q, d->qd, Q, d->held, d->qdd);
    return WEC_OK;
}

/* ---- the block (chain_buoy.py) ---- */

static void read_inputs(Instance *m) {
    int k;
    for (k = 0; k < M; k++) D.u[k] = m->s.r[CHAIN_INPUT_TABLE[k].input];
}

void model_inputs_changed(Instance *m) {
    double Q[N];
    int j;
    read_inputs(m);
    generalized_forces(&D, D.u, Q);
    accelerations(&D, D.q, D.qd, Q, D.held, D.qdd);
    for (j = 0; j < N; j++) m->s.r[CHAIN_JOINT_TABLE[j].qdd] = D.qdd[j];
}

static void publish(Instance *m) {
    int j, k;
    for (j = 0; j < N; j++) {
        m->s.r[CHAIN_JOINT_TABLE[j].q] = D.q[j];
        m->s.r[CHAIN_JOINT_TABLE[j].qd] = D.qd[j];
        m->s.r[CHAIN_JOINT_TABLE[j].qdd] = D.qdd[j];
    }
    R(E_mech) = kinetic_energy(&D, D.q, D.qd) + chain_potential(D.q, D.p);
    for (k = 0; k < M; k++) m->s.r[CHAIN_INPUT_TABLE[k].work] = D.work[k];
    R(E_damping) = D.damping_loss, R(E_stop) = D.stop_loss;
    I(stop_hits) = D.stop_hits;
}

int model_initialize(Instance *m) {
    int j;
    memset(&D, 0, sizeof D);
    for (j = 0; j < N; j++) {
        const ChainJoint *J = &CHAIN_JOINT_TABLE[j];
        if (J->limit >= 0 && fabs(m->s.r[J->start_position]) > m->s.r[J->limit]) {
            wec_log(m, WEC_ERROR, "%s: |%s| = %g exceeds the travel limit %s = %g", wec_instance_name(m),
                    wec_real_name(J->start_position), fabs(m->s.r[J->start_position]), wec_real_name(J->limit),
                    m->s.r[J->limit]);
            return WEC_ERROR;
        }
    }
    for (j = 0; j < CHAIN_PARAMETERS; j++) D.p[j] = m->s.r[CHAIN_PARAMETER_TABLE[j]];
    D.max_substep = R(max_substep);
    for (j = 0; j < N; j++) {
        const ChainJoint *J = &CHAIN_JOINT_TABLE[j];
        D.damping[j] = J->damping >= 0 ? m->s.r[J->damping] : 0.0;
        D.limit[j] = J->limit >= 0 ? m->s.r[J->limit] : 0.0;
        D.q[j] = m->s.r[J->start_position];
        D.qd[j] = m->s.r[J->start_rate];
    }
    for (j = 0; j < N; j++) {
        if (D.limit[j] > 0.0 && fabs(D.q[j]) >= D.limit[j]) {
            D.q[j] = copysign(D.limit[j], D.q[j]);
            D.qd[j] = 0.0;
            hold(&D, j, D.q[j] > 0 ? 1 : -1);
        }
    }
    model_inputs_changed(m);
    publish(m);
#if CHAIN_HAS_LIMITS
    R(t_event) = m->s.start_time;
#endif
    return WEC_OK;
}

int model_check_step(Instance *m, double t, double h) {
    (void)t;
    if (h > MAX_SUBSTEPS_PER_STEP * R(max_substep)) {
        wec_log(m, WEC_ERROR, "%s: a step of %g s needs more than %d sub-steps of max_substep = %g s; take shorter "
                "communication steps", wec_instance_name(m), h, (int)MAX_SUBSTEPS_PER_STEP, R(max_substep));
        return WEC_ERROR;
    }
    return WEC_OK;
}

int model_step(Instance *m, double t, double h) {
    double first_impact;
    read_inputs(m);
    if (advance(m, h, &first_impact) != WEC_OK) return WEC_ERROR;
    publish(m);
#if CHAIN_HAS_LIMITS
    R(t_event) = t + (first_impact < 0.0 ? h : first_impact);
#else
    (void)t;
#endif
    return WEC_OK;
}
