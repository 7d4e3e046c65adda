/* Exact discretisation of the estimators' channel model by Van Loan's
 * matrix exponential, and 3x3 Cholesky helpers, for the statistical C tests
 * (independent of the closed forms in core/src/estimator.c). */
#ifndef OSAMPC_TEST_VAN_LOAN_H
#define OSAMPC_TEST_VAN_LOAN_H

#include <math.h>
#include <string.h>

/* ---------- exact discretisation by Van Loan's method (double) ---------- */

#define VL 6
static void mat_mul(int n, const double A[VL][VL], const double B[VL][VL], double C[VL][VL])
{
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double s = 0.0;
            for (k = 0; k < n; k++) s += A[i][k] * B[k][j];
            C[i][j] = s;
        }
}

/* e^M by scaling and squaring with a 20-term Taylor series. */
static void expm(int n, const double M[VL][VL], double E[VL][VL])
{
    double A[VL][VL], term[VL][VL], tmp[VL][VL], norm = 0.0;
    int i, j, k, s = 0;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) norm = fmax(norm, fabs(M[i][j]));
    while (norm * n > 0.5) {
        norm /= 2.0;
        s++;
    }
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            A[i][j] = M[i][j] / pow(2.0, s);
            E[i][j] = term[i][j] = (i == j) ? 1.0 : 0.0;
        }
    for (k = 1; k <= 20; k++) {
        mat_mul(n, term, A, tmp);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                term[i][j] = tmp[i][j] / k;
                E[i][j] += term[i][j];
            }
    }
    for (k = 0; k < s; k++) {
        mat_mul(n, E, E, tmp);
        memcpy(E, tmp, sizeof tmp);
    }
}

/* Continuous channel x' = A x + e2 a + w, A = [[0,1,0],[0,0,b],[0,0,0]],
 * E[w w'] = diag(0, q_a, q_d) delta: returns Phi, the input vector Gam of a
 * held a, and Qd = int_0^T e^{As} Qc e^{A's} ds (Van Loan 1978). */
static void discretise(double b, double qa, double qd, double T, double Phi[3][3], double Gam[3],
                       double Qd[3][3])
{
    double M[VL][VL] = { { 0 } }, E[VL][VL], Ma[VL][VL] = { { 0 } }, Ea[VL][VL];
    int i, j, k;
    /* Van Loan: M = [[-A, Qc], [0, A']] T, e^M = [[., Phi^-1 Qd], [0, Phi']]. */
    M[0][1] = -T;
    M[1][2] = -b * T;
    M[1][4] = qa * T;
    M[2][5] = qd * T;
    M[4][3] = T;
    M[5][4] = b * T;
    expm(6, M, E);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) Phi[i][j] = E[3 + j][3 + i];
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0.0;
            for (k = 0; k < 3; k++) s += Phi[i][k] * E[k][3 + j];
            Qd[i][j] = s;
        }
    /* Input: [[A, e2], [0, 0]] T, e^. = [[Phi, Gam], [0, 1]]. */
    Ma[0][1] = T;
    Ma[1][2] = b * T;
    Ma[1][3] = T;
    expm(4, Ma, Ea);
    for (i = 0; i < 3; i++) Gam[i] = Ea[i][3];
}

/* Lower Cholesky factor of a 3x3 positive definite matrix. */
static void chol3(const double A[3][3], double L[3][3])
{
    int i, j, k;
    memset(L, 0, 9 * sizeof(double));
    for (i = 0; i < 3; i++)
        for (j = 0; j <= i; j++) {
            double s = A[i][j];
            for (k = 0; k < j; k++) s -= L[i][k] * L[j][k];
            L[i][j] = (i == j) ? sqrt(s) : s / L[j][j];
        }
}

static double quad_inv3(const double P[3][3], const double e[3])
{
    /* e' P^-1 e by Cholesky: |L^-1 e|^2. */
    double L[3][3], y[3], s = 0.0;
    int i, k;
    chol3(P, L);
    for (i = 0; i < 3; i++) {
        double t = e[i];
        for (k = 0; k < i; k++) t -= L[i][k] * y[k];
        y[i] = t / L[i][i];
        s += y[i] * y[i];
    }
    return s;
}

#endif
