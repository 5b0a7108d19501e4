/* A buoy on a kinematic chain, a floating body or a device: D(q) q'' + C(q, q') q' + dV/dq + F_rad = Q - c q',
 * F_rad = C x with x' = A x + B q' (radiation memory), integrated by RK4 sub-steps with the travel limits as
 * inelastic hard stops located inside the step (Illinois method), or, for a linear model while no joint is held, by
 * exact steps (linear_step.c). The C port of blocks/wecphys/chain.py (ChainDynamics), wecphys/linear.py
 * (LinearStepper) and blocks/chain_buoy.py (ChainBuoy), operation for operation, so that both agree to round-off;
 * the model's own equations and tables are generated. A device evaluated at q (CHAIN_AT_Q) takes its excitation
 * inputs and its radiation memory on the body DOFs, through J_h(q)^T (chain_hydro_jacobian). */
#include <math.h>
#include <string.h>

#include "wec_model.h"

#define N CHAIN_JOINTS
#define M CHAIN_INPUTS
#define NR CHAIN_RADIATION_STATES
#define NS CHAIN_STATES
#define NZ CHAIN_Z
#define Y_RAD (2 * N + M + 1)                     /* where the radiation states start in y */
#define NY (Y_RAD + (NR > 0 ? NR + 1 : 0))        /* y = q, q', works, damping loss (, x, radiated) */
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
        x[r] = (W[r][n] - s) / W[r][r];
    }
}

/* ---- radiation (chain.py's _sparse and _dot) ---- */
#if NR > 0
static double sparse_dot(const SparseRows *rows, int r, const double *x) {
    double s = 0.0;
    int k;
    for (k = rows->start[r]; k < rows->start[r + 1]; k++) s += rows->val[k] * x[rows->col[k]];
    return s;
}

/* F_rad = C x per joint; at q, J_h(q)^T C x */
static void radiation_force(const ModelData *d, const double *q, const double *x, double *f) {
    const ChainRadiation *rad = chain_radiation(d->p);
    int j;
#if CHAIN_AT_Q
    double J[CHAIN_DOFS * N], forces[CHAIN_DOFS];
    int r;
    chain_hydro_jacobian(q, d->p, J);
    for (r = 0; r < CHAIN_DOFS; r++) forces[r] = sparse_dot(&rad->C, r, x);
    for (j = 0; j < N; j++) {
        double s = 0.0;
        for (r = 0; r < CHAIN_DOFS; r++) s += forces[r] * J[r * N + j];
        f[j] = s;
    }
#else
    (void)q;
    for (j = 0; j < N; j++) f[j] = sparse_dot(&rad->C, j, x);
#endif
}
#endif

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

/* Q from the inputs u; at q the body DOFs' inputs reach the joints through J_h(q) (q: where; J: J_h there or NULL) */
static void generalized_forces(const ModelData *d, const double *q, const double *J, const double *u, double *Q) {
    int k, j;
    for (j = 0; j < N; j++) Q[j] = 0.0;
    for (k = 0; k < M; k++)
        for (j = 0; j < CHAIN_INPUT_TABLE[k].n; j++)
            Q[CHAIN_INPUT_TABLE[k].joint[j]] += CHAIN_INPUT_TABLE[k].gain[j] * u[k];
#if CHAIN_AT_Q
    {
        double here[CHAIN_DOFS * N];
        if (!J) {
            chain_hydro_jacobian(q, d->p, here);
            J = here;
        }
        for (k = 0; k < M; k++)
            if (CHAIN_INPUT_TABLE[k].dof >= 0)
                for (j = 0; j < N; j++) Q[j] += J[CHAIN_INPUT_TABLE[k].dof * N + j] * u[k];
    }
#else
    (void)d, (void)q, (void)J;
#endif
}

/* q'' with the joints held[i] != 0 locked (their q'' = 0), the radiation states x (NULL: none) */
static void accelerations(const ModelData *d, const double *q, const double *qd, const double *Q, const int *held,
                          const double *x, double *qdd) {
    double Dm[N * N], h[N], rhs[N], sub[N * N], subrhs[N], sol[N];
    int free_[N], n_free = 0, any_held = 0, i, r, c;
    chain_dynamics_terms(q, qd, d->p, Dm, h);
    for (i = 0; i < N; i++) rhs[i] = Q[i] - h[i] - d->damping[i] * qd[i];
#if NR > 0
    {
        double f_rad[N];
        radiation_force(d, q, x, f_rad);
        for (i = 0; i < N; i++) rhs[i] = rhs[i] - f_rad[i];
    }
#else
    (void)x;
#endif
    for (i = 0; i < N; i++) any_held |= held[i] != 0;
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
    const double *q = y, *qd = y + N, *rates = qd;
    double dissipated = 0.0;
    int k, j;
#if CHAIN_AT_Q
    double J[CHAIN_DOFS * N], Q_here[N], v[CHAIN_DOFS];
    int r;
    chain_hydro_jacobian(q, d->p, J);
    generalized_forces(d, q, J, d->u, Q_here);
    Q = Q_here;
    for (r = 0; r < CHAIN_DOFS; r++) {
        double s = 0.0;
        for (j = 0; j < N; j++) s += J[r * N + j] * qd[j];
        v[r] = s;
    }
    rates = v;
#endif
    for (j = 0; j < N; j++) dy[j] = qd[j];
    for (k = 0; k < M; k++) {
        double power = 0.0;
        for (j = 0; j < CHAIN_INPUT_TABLE[k].n; j++)
            power += CHAIN_INPUT_TABLE[k].gain[j] * d->u[k] * qd[CHAIN_INPUT_TABLE[k].joint[j]];
#if CHAIN_AT_Q
        if (CHAIN_INPUT_TABLE[k].dof >= 0) power = d->u[k] * v[CHAIN_INPUT_TABLE[k].dof];
#endif
        dy[2 * N + k] = power;
    }
    for (j = 0; j < N; j++) dissipated += d->damping[j] * qd[j] * qd[j];
#if CHAIN_HAS_DRAG
    dissipated += chain_dissipation(q, qd, d->p);
#endif
    dy[2 * N + M] = dissipated;
#if NR > 0
    {
        const ChainRadiation *rad = chain_radiation(d->p);
        const double *x = y + Y_RAD;
        double f_rad[N], radiated = 0.0;
        accelerations(d, q, qd, Q, held, x, dy + N);
        for (k = 0; k < NR; k++) dy[Y_RAD + k] = sparse_dot(&rad->A, k, x) + sparse_dot(&rad->B, k, rates);
        radiation_force(d, q, x, f_rad);
        for (j = 0; j < N; j++) radiated += f_rad[j] * qd[j];
        dy[Y_RAD + NR] = radiated;
    }
#else
    (void)rates;
    accelerations(d, q, qd, Q, held, NULL, dy + N);
#endif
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
    memcpy(y + 2 * N, d->work, sizeof(double) * M);
    y[2 * N + M] = d->damping_loss;
#if NR > 0
    memcpy(y + Y_RAD, d->x, sizeof(double) * NR);
    y[Y_RAD + NR] = d->radiated;
#endif
}

static void unpack(ModelData *d, const double *y) {
    int i;
    memcpy(d->q, y, sizeof d->q);
    memcpy(d->qd, y + N, sizeof d->qd);
    memcpy(d->work, y + 2 * N, sizeof(double) * M);
    d->damping_loss = y[2 * N + M];
#if NR > 0
    memcpy(d->x, y + Y_RAD, sizeof(double) * NR);
    d->radiated = y[Y_RAD + NR];
#endif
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
        accelerations(d, d->q, d->qd, Q, others, d->x, qdd);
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

/* ---- exact steps of a linear model (wecphys/linear.py: linear_stepper, LinearStepper, LinearStep) ---- */
#if CHAIN_LINEAR_MODEL && !CHAIN_HAS_DRAG
/* the model's s' = F s + G u and its books, when it is linear with these parameters and small enough; ns and nz,
 * the sizes of s = (q, q', x) and z = (s, u), are the radiation variant's (the arrays' strides) */
static void build_stepper(ModelCache *k, const ModelData *d) {
    double zero[N] = {0.0}, e[N], D0[N * N], Dm[N * N], h0[N], h[N], inverse[N * N], stiffness[N * N], sol[N];
    double accel_k[N * N], accel_c[N * N], accel_x[N * CHAIN_NR], forcing[N * (M > 0 ? M : 1)];
    int r, c, j, i, nr = 0, ns, nz;
#if NR > 0
    const ChainRadiation *rad = chain_radiation(d->p);
    nr = rad->states;
#endif
    memset(k, 0, sizeof *k);
    k->built = 1;
    memcpy(k->p, d->p, sizeof k->p);
    ns = k->ns = 2 * N + nr;
    nz = k->nz = ns + M;
    if (!chain_linear(d->p) || ns > LINEAR_MAX_EXACT_STATES) return;
    chain_dynamics_terms(zero, zero, d->p, D0, h0);
    for (i = 0; i < N; i++)
        if (h0[i] != 0.0) return;
    for (j = 0; j < N; j++) {
        for (i = 0; i < N; i++) e[i] = i == j ? 1.0 : 0.0;
        chain_dynamics_terms(zero, e, d->p, Dm, h);
        for (i = 0; i < N; i++)
            if (h[i] != 0.0) return;
    }
    for (j = 0; j < N; j++) {   /* D^-1 by columns; K by columns */
        for (i = 0; i < N; i++) e[i] = i == j ? 1.0 : 0.0;
        solve_linear(N, D0, e, sol);
        for (i = 0; i < N; i++) inverse[i * N + j] = sol[i];
        chain_dynamics_terms(e, zero, d->p, Dm, h);
        for (i = 0; i < N; i++) stiffness[i * N + j] = h[i];
    }
    k->linear = 1;
    for (r = 0; r < N; r++) {   /* accelerated(matrix) = D^-1 matrix */
        for (c = 0; c < N; c++) {
            double sk = 0.0, sc = 0.0;
            for (i = 0; i < N; i++) {
                sk += inverse[r * N + i] * stiffness[i * N + c];
                sc += inverse[r * N + i] * (i == c ? d->damping[i] : 0.0);
            }
            accel_k[r * N + c] = sk, accel_c[r * N + c] = sc;
        }
#if NR > 0
        for (c = 0; c < nr; c++) {
            double sx = 0.0;
            for (i = 0; i < N; i++) sx += inverse[r * N + i] * rad->C_dense[i * nr + c];
            accel_x[r * nr + c] = sx;
        }
#endif
        for (c = 0; c < M; c++) {
            double sf = 0.0;
            for (i = 0; i < N; i++) {
                double gains = 0.0;
                for (j = 0; j < CHAIN_INPUT_TABLE[c].n; j++)
                    if (CHAIN_INPUT_TABLE[c].joint[j] == i) gains += CHAIN_INPUT_TABLE[c].gain[j];
                sf += inverse[r * N + i] * gains;
            }
            forcing[r * M + c] = sf;
        }
    }
    (void)accel_x;
    for (r = 0; r < N; r++) {
        k->F[r * ns + N + r] = 1.0;
        for (c = 0; c < N; c++) {
            k->F[(N + r) * ns + c] = -accel_k[r * N + c];
            k->F[(N + r) * ns + N + c] = -accel_c[r * N + c];
        }
        for (c = 0; c < nr; c++) k->F[(N + r) * ns + 2 * N + c] = -accel_x[r * nr + c];
        for (c = 0; c < M; c++) k->G[(N + r) * M + c] = forcing[r * M + c];
    }
#if NR > 0
    for (r = 0; r < nr; r++) {
        for (c = 0; c < N; c++) k->F[(2 * N + r) * ns + N + c] = rad->B_dense[r * N + c];
        for (c = 0; c < nr; c++) k->F[(2 * N + r) * ns + 2 * N + c] = rad->A_dense[r * nr + c];
    }
#endif
    for (j = 0; j < N; j++) {   /* the books: sum c q'^2 and (C x) . q' */
        if (d->damping[j] != 0.0) k->has_Q[0] = 1;
        k->Q[0][(N + j) * nz + N + j] = d->damping[j];
#if NR > 0
        for (c = 0; c < nr; c++) {
            double half = 0.5 * rad->C_dense[j * nr + c];
            k->Q[1][(N + j) * nz + 2 * N + c] = k->Q[1][(2 * N + c) * nz + N + j] = half;
        }
        k->has_Q[1] = nr > 0;
#endif
    }
    for (r = 0; r < N; r++) {
        for (c = 0; c < ns; c++) k->acceleration_rows[r * nz + c] = k->F[(N + r) * ns + c];
        for (c = 0; c < M; c++) k->acceleration_rows[r * nz + ns + c] = k->G[(N + r) * M + c];
        for (c = 0; c < N; c++) {   /* T + V = (q, q') . E (q, q'), E = [[K, 0], [0, D]] / 2 */
            k->energy_rows[r * 2 * N + c] = 0.5 * stiffness[r * N + c];
            k->energy_rows[(N + r) * 2 * N + N + c] = 0.5 * D0[r * N + c];
        }
    }
}

/* the exact step of length h (built and kept), or -1 when LINEAR_MAX_STEP_LENGTHS others are kept */
static int step_of(ModelCache *k, double h) {
    double Mh[NZ * NZ], E[NZ * NZ], block[4 * NZ * NZ], EB[4 * NZ * NZ], E12[NZ * NZ], E22T[NZ * NZ], W[NZ * NZ];
    int i, r, c, b, ns = k->ns, nz = k->nz;
    for (i = 0; i < k->n_steps; i++)
        if (k->h[i] == h) return i;
    if (k->n_steps >= LINEAR_MAX_STEP_LENGTHS) return -1;
    i = k->n_steps++;
    k->h[i] = h;
    for (r = 0; r < nz; r++)
        for (c = 0; c < nz; c++)
            Mh[r * nz + c] = r >= ns ? 0.0 * h : c < ns ? k->F[r * ns + c] * h : k->G[r * M + c - ns] * h;
    linear_expm(nz, Mh, E);
    memcpy(k->transition[i], E, sizeof(double) * ns * nz);
    for (b = 0; b < 2; b++) {
        if (!k->has_Q[b]) continue;
        /* Van Loan: e^{[[-M^T, Q], [0, M]] h} = [[., E12], [0, e^{Mh}]], W = e^{Mh}^T E12 */
        for (r = 0; r < nz; r++)
            for (c = 0; c < nz; c++) {
                block[r * 2 * nz + c] = -Mh[c * nz + r];
                block[r * 2 * nz + nz + c] = k->Q[b][r * nz + c] * h;
                block[(nz + r) * 2 * nz + c] = 0.0;
                block[(nz + r) * 2 * nz + nz + c] = Mh[r * nz + c];
            }
        linear_expm(2 * nz, block, EB);
        for (r = 0; r < nz; r++)
            for (c = 0; c < nz; c++) {
                E12[r * nz + c] = EB[r * 2 * nz + nz + c];
                E22T[c * nz + r] = EB[(nz + r) * 2 * nz + nz + c];
            }
        linear_matmul(nz, nz, nz, E22T, E12, W);
        for (r = 0; r < nz; r++)
            for (c = 0; c < nz; c++) k->W[i][b][r * nz + c] = 0.5 * (W[r * nz + c] + W[c * nz + r]);
    }
    return i;
}

static ModelCache *stepper(Instance *m) {
    ModelCache *k = &m->cache;
    if (!k->built || memcmp(k->p, D.p, sizeof k->p) != 0) build_stepper(k, &D);
    return k->linear ? k : NULL;
}

/* z = (q, q', x, u) with the variant's radiation states */
static void state_vector(const ModelCache *k, const ModelData *d, double *z) {
    int ns = k->ns;
    memcpy(z, d->q, sizeof d->q);
    memcpy(z + N, d->qd, sizeof d->qd);
    memcpy(z + 2 * N, d->x, sizeof(double) * (ns - 2 * N));
    memcpy(z + ns, d->u, sizeof(double) * M);
}

/* a sub-step by the exact step i; 0 (nothing changed) when it would carry a limited joint past its stop */
static int exact_substep(ModelCache *k, int i, ModelData *d) {
    double z[NZ], s[NS], books[2] = {0.0, 0.0};
    int r, c, j, b, ns = k->ns, nz = k->nz;
    state_vector(k, d, z);
    for (r = 0; r < ns; r++) {
        double v = 0.0;
        for (c = 0; c < nz; c++) v += k->transition[i][r * nz + c] * z[c];
        s[r] = v;
    }
    for (b = 0; b < 2; b++) {
        if (!k->has_Q[b]) continue;
        for (r = 0; r < nz; r++) {
            double row = 0.0;
            for (c = 0; c < nz; c++) row += k->W[i][b][r * nz + c] * z[c];
            books[b] += z[r] * row;
        }
    }
    for (j = 0; j < N; j++)
        if (d->limit[j] > 0.0 && fabs(s[j]) > d->limit[j]) return 0;
    for (r = 0; r < M; r++) {
        double moved = 0.0;
        for (j = 0; j < CHAIN_INPUT_TABLE[r].n; j++) {
            int joint = CHAIN_INPUT_TABLE[r].joint[j];
            moved += CHAIN_INPUT_TABLE[r].gain[j] * (s[joint] - d->q[joint]);
        }
        d->work[r] = d->work[r] + d->u[r] * moved;
    }
    memcpy(d->q, s, sizeof d->q);
    memcpy(d->qd, s + N, sizeof d->qd);
    memcpy(d->x, s + 2 * N, sizeof(double) * (ns - 2 * N));
    d->damping_loss += books[0];
    d->radiated += books[1];
    return 1;
}
#endif

/* integrate over dt with the inputs d->u held; *first_impact: the time into the step of the first stop contact,
 * or -1; WEC_ERROR when a sub-step's contacts do not settle */
static int advance(Instance *m, double dt, double *first_impact) {
    ModelData *d = &D;
    double Q[N], h_sub, y[NY], y_new[NY];
    int n_sub = (int)ceil(dt / d->max_substep - 1e-9), k, contacts, joint, exact = -1;
#if CHAIN_LINEAR_MODEL && !CHAIN_HAS_DRAG
    ModelCache *linear = stepper(m);
#endif
    if (n_sub < 1) n_sub = 1;
    h_sub = dt / n_sub;
    *first_impact = -1.0;
    generalized_forces(d, d->q, NULL, d->u, Q);
#if CHAIN_LINEAR_MODEL && !CHAIN_HAS_DRAG
    if (linear) exact = step_of(linear, h_sub);
#endif
    for (k = 0; k < n_sub; k++) {
        double remaining = h_sub;
        int pinned[N] = {0};
#if CHAIN_LINEAR_MODEL && !CHAIN_HAS_DRAG
        if (exact >= 0 && !d->n_held && exact_substep(linear, exact, d)) continue;
#endif
#if CHAIN_AT_Q
        generalized_forces(d, d->q, NULL, d->u, Q);   /* at this sub-step's q */
#endif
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
#if CHAIN_LINEAR_MODEL && !CHAIN_HAS_DRAG
    if (exact >= 0 && !d->n_held) {
        double z[NZ];
        int r, c;
        state_vector(linear, d, z);
        for (r = 0; r < N; r++) {
            double a = 0.0;
            for (c = 0; c < linear->nz; c++) a += linear->acceleration_rows[r * linear->nz + c] * z[c];
            d->qdd[r] = a;
        }
        return WEC_OK;
    }
#endif
#if CHAIN_AT_Q
    generalized_forces(d, d->q, NULL, d->u, Q);
#endif
    accelerations(d, d->q, d->qd, Q, d->held, d->x, d->qdd);
    return WEC_OK;
}

static double mechanical_energy(Instance *m) {
#if CHAIN_LINEAR_MODEL && !CHAIN_HAS_DRAG
    ModelCache *linear = stepper(m);
    if (linear) {
        double y[2 * N], total = 0.0;
        int r, c;
        memcpy(y, D.q, sizeof D.q);
        memcpy(y + N, D.qd, sizeof D.qd);
        for (r = 0; r < 2 * N; r++) {
            double row = 0.0;
            for (c = 0; c < 2 * N; c++) row += linear->energy_rows[r * 2 * N + c] * y[c];
            total += y[r] * row;
        }
        return total;
    }
#endif
    return kinetic_energy(&D, D.q, D.qd) + chain_potential(D.q, D.p);
}

/* ---- the block (chain_buoy.py) ---- */

static void read_inputs(Instance *m) {
    int k;
    for (k = 0; k < M; k++) D.u[k] = m->s.r[CHAIN_INPUT_TABLE[k].variable];
}

void model_inputs_changed(Instance *m) {
    double Q[N];
    int j;
    read_inputs(m);
    generalized_forces(&D, D.q, NULL, D.u, Q);
    accelerations(&D, D.q, D.qd, Q, D.held, D.x, D.qdd);
    for (j = 0; j < N; j++) m->s.r[CHAIN_JOINT_TABLE[j].qdd] = D.qdd[j];
}

static void publish(Instance *m) {
    int j, k;
    for (j = 0; j < N; j++) {
        m->s.r[CHAIN_JOINT_TABLE[j].q] = D.q[j];
        m->s.r[CHAIN_JOINT_TABLE[j].qd] = D.qd[j];
        m->s.r[CHAIN_JOINT_TABLE[j].qdd] = D.qdd[j];
    }
#if CHAIN_AT_Q
    {
        double X[CHAIN_DOFS];
        chain_displacement(D.q, D.p, X);
        for (k = 0; k < CHAIN_BODY_OUTPUTS; k++) m->s.r[CHAIN_BODY_OUTPUT_TABLE[k].variable] = X[CHAIN_BODY_OUTPUT_TABLE[k].dof];
    }
#else
    for (k = 0; k < CHAIN_BODY_OUTPUTS; k++) {
        const ChainInput *b = &CHAIN_BODY_OUTPUT_TABLE[k];
        double value = 0.0;
        for (j = 0; j < b->n; j++) value += b->gain[j] * D.q[b->joint[j]];
        m->s.r[b->variable] = value;
    }
#endif
    R(E_mech) = mechanical_energy(m);
    for (k = 0; k < M; k++) m->s.r[CHAIN_INPUT_TABLE[k].work] = D.work[k];
    R(E_damping) = D.damping_loss, R(E_stop) = D.stop_loss;
    I(stop_hits) = D.stop_hits;
#if NR > 0
    {
        double f_rad[N];
        radiation_force(&D, D.q, D.x, f_rad);
        for (j = 0; j < N; j++)
            if (CHAIN_JOINT_TABLE[j].radiation_output >= 0) m->s.r[CHAIN_JOINT_TABLE[j].radiation_output] = f_rad[j];
        R(E_rad) = D.radiated;
    }
#endif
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
    for (j = 0; j < CHAIN_PARAMETERS; j++) {
        const ChainParameter *p = &CHAIN_PARAMETER_TABLE[j];
        D.p[j] = p->type == 'b' ? (m->s.b[p->index] ? 1.0 : 0.0) : m->s.r[p->index];
    }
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
