/* The exact step of a linear time-invariant buoy with its inputs held (the C port of blocks/wecphys/linear.py):
 * s(t + h) = e^{M h} (s, u) with M = [[F, G], [0, 0]], and the step's quadratic books z^T W z by Van Loan's block
 * exponential. Matrices are rows, flat (row-major). */
#ifndef LINEAR_STEP_H
#define LINEAR_STEP_H

#define LINEAR_MAX_EXACT_STATES 16   /* an exact step is used while the state is this small */
#define LINEAR_MAX_STEP_LENGTHS 4    /* the step lengths kept per instance (others are taken by RK4) */

/* e^m of the n x n matrix m (scaling and squaring of the Taylor series, as wecphys.linear.expm) */
void linear_expm(int n, const double *m, double *out);
/* out (r x p) = a (r x k) b (k x p) */
void linear_matmul(int r, int k, int p, const double *a, const double *b, double *out);

#endif
