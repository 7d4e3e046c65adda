/* libFuzzer harness: the rotor QP of rotor mode (model.md §2e, osa.c rotor_qp),
 * the box QP in w = omega^2 space: minimise 1/2 w'(A'HA)w + (A'g)'w over
 * [omega_min^2, omega_max^2]^4, U = A w, with A the mixer of a vehicle.
 *
 * Input: the vehicle (alpha, beta around the OS4's), the U-space weights
 * H = B'QB + R of the controller (diagonal Q, R around the paper's, an
 * optional coupling), g (around hover), omega_min, omega_max. This is the
 * badly scaled problem the solver's Jacobi scaling exists for: w ~ 1e5,
 * A'HA ~ alpha^2 ~ 1e-9.
 * Asserts qp_check.h for both solvers (x finite, status, feasibility of w,
 * KKT in w when OK, work bound) and, when OK, that U = A w maps back through
 * the mixer inverse into the rotor box within the round-off of A^-1 A
 * (4 * 4 eps relative, times the row scaling max(alpha,beta)/min(alpha,beta),
 * with a factor 64 of margin: 1024 eps; plus 16 units of the smallest
 * subnormal times max |A^-1| for subnormal U), for the vehicles and rotor
 * limits that osa_params_check accepts in rotor mode. */
#include "qp_check.h"
#include "osampc/osa.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    osa_vehicle v;
    osa_mixer mx;
    double HU[4][4], gU[4], HA[4][4], Hw[4][4], gw[4], lo[4], hi[4], w[4], U[4], wb[4], r[4];
    double omin, omax, coupling;
    osa_qp_info info;
    osa_qp_status st;
    osa_params p;
    int i, j, k;

    osa_vehicle_default(&v);
    v.thrust_factor = fuzz_real(&in, v.thrust_factor);
    v.drag_factor = fuzz_real(&in, v.drag_factor);
    osa_mixer_init(&mx, &v);
    /* H_U = diag(R + h^4 q G^2 / 4 ...): around the paper's tick, 1e-2 .. 1e2 */
    for (i = 0; i < 4; i++) r[i] = fuzz_real(&in, i == 0 ? 5e-2 : 1.0);
    coupling = fuzz_real(&in, 0.0);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) HU[i][j] = i == j ? r[i] : coupling * sqrt(fabs(r[i] * r[j]));
    for (i = 0; i < 4; i++) gU[i] = fuzz_real(&in, i == 0 ? -0.3 : 0.01);
    omin = fuzz_real(&in, 0.0);
    omax = fuzz_real(&in, 309.6);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            HA[i][j] = 0.0;
            for (k = 0; k < 4; k++) HA[i][j] += HU[i][k] * mx.A[k][j];
        }
    for (i = 0; i < 4; i++) {
        gw[i] = 0.0;
        for (k = 0; k < 4; k++) gw[i] += mx.A[k][i] * gU[k];
        for (j = 0; j < 4; j++) {
            Hw[i][j] = 0.0;
            for (k = 0; k < 4; k++) Hw[i][j] += mx.A[k][i] * HA[k][j];
        }
        lo[i] = omin * omin;
        hi[i] = omax * omax;
    }
    qp_check_both(4, Hw, gw, lo, hi);

    st = osa_box_qp4_solve(4, Hw, gw, lo, hi, w, &info);
    /* the mixer check, for the vehicles and rotor limits osa_params_check
     * accepts in rotor mode (finite mixer inverse, finite rotor command box) */
    osa_params_default(&p);
    p.model = v;
    p.constraints = OSA_CONSTRAINTS_ROTOR;
    p.omega_min = omin;
    p.omega_max = omax;
    if (st == OSA_QP_OK && osa_params_check(&p) == 0) {
        double a = v.thrust_factor, b = v.drag_factor, ratio = a > b ? a / b : b / a;
        double amax = 0.0, rel, tol;
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++)
                amax = fabs(mx.A_inv[i][j]) > amax ? fabs(mx.A_inv[i][j]) : amax;
        /* relative round-off, and the absolute one of subnormal U (omega_max ~ 1e-155) */
        rel = hi[0] * ratio; /* NaN when hi underflows to 0 and the ratio overflows: then 0 */
        tol = (rel > 0.0 ? KKT_TOL_EPS * DBL_EPSILON * rel : 0.0) +
              16.0 * 4.9406564584124654e-324 * amax;
        osa_mixer_forward(&mx, w, U);
        osa_mixer_inverse(&mx, U, wb);
        for (i = 0; i < 4; i++)
            FUZZ_ASSERT(wb[i] >= lo[i] - tol && wb[i] <= hi[i] + tol,
                        "w = A^-1 A w: w[%d] = %.17g -> %.17g outside [%.17g, %.17g] (tol %.3g)", i,
                        w[i], wb[i], lo[i], hi[i], tol);
    }
    return 0;
}
