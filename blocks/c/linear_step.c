/* See linear_step.h: the exact step's matrix functions, operation for operation those of wecphys/linear.py. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linear_step.h"

#define TAYLOR_TERMS 18

void linear_matmul(int r, int k, int p, const double *a, const double *b, double *out) {
    int i, j, l;
    for (i = 0; i < r; i++)
        for (j = 0; j < p; j++) {
            double s = 0.0;
            for (l = 0; l < k; l++) s += a[i * k + l] * b[l * p + j];
            out[i * p + j] = s;
        }
}

void linear_expm(int n, const double *m, double *out) {
    double norm = 0.0, scale;
    double *a = (double *)malloc(sizeof(double) * n * n * 3), *term = a + n * n, *product = term + n * n;
    int r, c, k, squarings = 0, exponent;
    for (c = 0; c < n; c++) {
        double column = 0.0;
        for (r = 0; r < n; r++) column += fabs(m[r * n + c]);
        if (column > norm) norm = column;
    }
    if (norm > 0.5) {
        frexp(norm, &exponent);
        squarings = exponent + 1 > 0 ? exponent + 1 : 0;
    }
    scale = ldexp(1.0, -squarings);
    for (k = 0; k < n * n; k++) a[k] = m[k] * scale;
    for (r = 0; r < n; r++)
        for (c = 0; c < n; c++) out[r * n + c] = term[r * n + c] = r == c ? 1.0 : 0.0;
    for (k = 1; k <= TAYLOR_TERMS; k++) {
        linear_matmul(n, n, n, term, a, product);
        for (r = 0; r < n * n; r++) {
            term[r] = product[r] / k;
            out[r] = out[r] + term[r];
        }
    }
    for (k = 0; k < squarings; k++) {
        linear_matmul(n, n, n, out, out, product);
        memcpy(out, product, sizeof(double) * n * n);
    }
    free(a);
}
