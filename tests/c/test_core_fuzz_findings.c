/* The inputs on which fuzz/ found the core (controller, QP, estimator,
 * attitude filter) breaking its contract, one case each (docs/fuzzing.md,
 * "Findings"); every case fails on the core before the fix it names. The QP
 * cases and the second attitude case use magnitudes only double can hold. */
#include <float.h>
#include <string.h>
#include "check.h"
#include "osampc/osa.h"
#include "osampc/box_qp4.h"
#include "osampc/estimator.h"
#include "osampc/attitude_filter.h"

#ifdef OSA_SINGLE
#define REAL_TRUE_MAX   FLT_MAX
#define REAL_MIN_NORMAL FLT_MIN
#else
#define REAL_TRUE_MAX   DBL_MAX
#define REAL_MIN_NORMAL DBL_MIN
#endif

static void hover(osa_measurement *m, osa_setpoint *sp)
{
    memset(m, 0, sizeof *m);
    memset(sp, 0, sizeof *sp);
    m->pos[2] = OSA_R(1.0);
    sp->pos[2] = OSA_R(2.0);
}

/* osa_params_check: M g overflows (the safe command's hover thrust was inf). */
static void params_hover_thrust_overflow_rejected(void)
{
    osa_params p;
    osa_params_default(&p);
    p.model.mass = REAL_TRUE_MAX;
    CHECK(osa_params_check(&p) == 1, "mass %g: group %d", (double)p.model.mass,
          osa_params_check(&p));
}

/* osa_params_check: alpha or beta so small that the mixer inverse overflows
 * (rotor speeds were NaN). */
static void params_mixer_inverse_overflow_rejected(void)
{
    osa_params p;
    osa_params_default(&p);
    p.model.thrust_factor = REAL_MIN_NORMAL / OSA_R(64.0);
    CHECK(osa_params_check(&p) == 1, "alpha %g: group %d", (double)p.model.thrust_factor,
          osa_params_check(&p));
    osa_params_default(&p);
    p.model.drag_factor = REAL_MIN_NORMAL / OSA_R(64.0);
    CHECK(osa_params_check(&p) == 1, "beta %g: group %d", (double)p.model.drag_factor,
          osa_params_check(&p));
}

/* osa_params_check: a U box whose rotor speeds overflow (group 9), and in
 * rotor mode a rotor box whose thrust overflows (group 10). */
static void params_command_set_overflow_rejected(void)
{
    osa_params p;
    osa_params_default(&p);
    p.U_max[0] = REAL_TRUE_MAX / OSA_R(2.0);
    CHECK(osa_params_check(&p) == 9, "U_max[0] %g: group %d", (double)p.U_max[0],
          osa_params_check(&p));
    osa_params_default(&p);
    p.constraints = OSA_CONSTRAINTS_ROTOR;
    p.omega_max = osa_sqrt(REAL_TRUE_MAX) * OSA_R(2.0); /* omega_max^2 overflows */
    CHECK(osa_params_check(&p) == 10, "omega_max %g: group %d", (double)p.omega_max,
          osa_params_check(&p));
    osa_params_default(&p);
    CHECK(osa_params_check(&p) == 0, "the defaults: group %d", osa_params_check(&p));
}

/* rotor_speeds: omega_min^2 underflows to 0, and a command needing w_i < 0
 * got omega_i = sqrt(0) = 0 < omega_min; now clamped after the root. */
static void rotor_speeds_inside_limits_after_the_root(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    int i;
    osa_params_default(&p);
    p.omega_min = REAL_MIN_NORMAL / OSA_R(4.0); /* its square underflows to 0 */
    p.U_min[1] = OSA_R(-30.0);
    p.U_max[1] = OSA_R(30.0); /* room for a roll command needing w_i < 0 */
    osa_init(&c, &p);
    hover(&m, &sp);
    m.euler[0] = OSA_R(0.5);
    osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    CHECK(out.status & OSA_STATUS_ROTOR_LIMITED, "the command needs w_i < 0: status 0x%x",
          out.status);
    for (i = 0; i < 4; i++)
        CHECK(out.omega[i] >= p.omega_min && out.omega[i] <= p.omega_max,
              "omega[%d] = %g outside [%g, %g]", i, (double)out.omega[i], (double)p.omega_min,
              (double)p.omega_max);
}

/* advance_references: a finite set-point near the overflow threshold made
 * the reference filter's state inf, then NaN for every later tick (safe
 * command forever, e_z0 NaN). Now that step is not taken. */
static void huge_setpoint_does_not_poison_the_references(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    int t, i;
    const osa_real start[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(1.0) };
    osa_params_default(&p);
    osa_init(&c, &p);
    osa_reset(&c, start, OSA_R(0.0)); /* the references at the vehicle */
    hover(&m, &sp);
    osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    sp.pos[2] = REAL_TRUE_MAX;
    osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    CHECK(osa_isfinite(out.U[0]), "the huge set-point's tick: U1 = %g", (double)out.U[0]);
    sp.pos[2] = OSA_R(2.0);
    for (t = 0; t < 3; t++) osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    CHECK(!(out.status & (OSA_STATUS_NUMERIC | OSA_STATUS_NONFINITE_INPUT)), "status 0x%x",
          out.status);
    for (i = 0; i < 3; i++)
        CHECK(osa_isfinite(out.ref_pos[i]) && osa_isfinite(out.ref_vel[i]), "ref %d: %g %g", i,
              (double)out.ref_pos[i], (double)out.ref_vel[i]);
    CHECK(osa_isfinite(out.e_z0), "e_z0 = %g", (double)out.e_z0);
    CHECK(out.U[0] > OSA_R(0.0), "U1 = %g: climbing to 2 m again", (double)out.U[0]);
}

/* Estimator: a finite but absurd model (I_x at the overflow threshold)
 * makes a2 = (I_z - I_x)/I_y = -inf, and 0 * inf = NaN reached the theta
 * channel's estimate with status 0. Now the channel restarts at the
 * measurement (OSA_EST_STATUS_NUMERIC). */
static void estimator_overflowing_model_stays_finite(void)
{
    osa_estimator_params p;
    osa_estimator e;
    osa_estimate est;
    osa_measurement m;
    osa_setpoint unused;
    const osa_real U[4] = { OSA_R(6.3765), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    int t;
    osa_estimator_params_default(&p);
    p.model.inertia[0] = REAL_TRUE_MAX;
    CHECK(osa_estimator_params_check(&p) == 0, "params accepted: %d",
          osa_estimator_params_check(&p));
    osa_estimator_init(&e, &p);
    hover(&m, &unused);
    osa_estimator_reset(&e, &m);
    for (t = 0; t < 3; t++) osa_estimator_update(&e, &m, U, OSA_R(0.01), &est);
    CHECK(osa_isfinite(est.state.euler[1]) && osa_isfinite(est.state.euler_rate[1]) &&
              osa_isfinite(est.state.torque_ext[1]),
          "theta channel: %g %g %g, status 0x%x", (double)est.state.euler[1],
          (double)est.state.euler_rate[1], (double)est.state.torque_ext[1], est.status);
    CHECK(est.status & OSA_EST_STATUS_NUMERIC, "status 0x%x", est.status);
}

/* Attitude filter: a sigma whose square overflows (sigma0_angle = 1e200 in
 * double, 1e20 in float) was accepted, and the covariance was inf from the
 * reset on. */
static void attitude_filter_variance_overflow_rejected(void)
{
    osa_att_params p;
    osa_att_params_default(&p);
    p.sigma0_angle = osa_sqrt(REAL_TRUE_MAX) * OSA_R(2.0);
    CHECK(osa_att_params_check(&p) == 5, "sigma0_angle %g: field %d", (double)p.sigma0_angle,
          osa_att_params_check(&p));
    osa_att_params_default(&p);
    CHECK(osa_att_params_check(&p) == 0, "the defaults: field %d", osa_att_params_check(&p));
}

#ifndef OSA_SINGLE
/* Attitude filter: sigma0 = 8e136 (its square finite), sigma_accel = 7e-307
 * (its square 0), gravity 1e-257: the first accelerometer update overflowed
 * and made q NaN. Now an update whose
 * result is not finite is undone (OSA_ATT_STATUS_NUMERIC). */
static void attitude_filter_overflowing_update_undone(void)
{
    osa_att_params p;
    osa_att_filter f;
    const osa_real q0[4] = { 1.0, 0.0, 0.0, 4.8581693092756794e-63 };
    const osa_real fm[3] = { 0.0, 0.0, 1.794329000541038e-216 }, aw[3] = { -6.8125, 0.0, 0.0 };
    unsigned st;
    int i, finite = 1;
    osa_att_params_default(&p);
    p.sigma_gyro = 1.331573486328125e-09;
    p.sigma_accel = 7.4539977071015445e-307; /* its square underflows to 0 */
    p.sigma0_angle = p.sigma0_bias = 8.2454865162444373e+136;
    p.gravity = 1.3008529632199211e-257;
    CHECK(osa_att_params_check(&p) == 0, "params accepted: field %d", osa_att_params_check(&p));
    osa_att_init(&f, &p);
    osa_att_reset(&f, q0);
    st = osa_att_correct_accel(&f, fm, aw);
    for (i = 0; i < 4; i++) finite &= osa_isfinite(f.q[i]);
    for (i = 0; i < 6; i++) finite &= osa_isfinite(f.P[i][i]);
    CHECK(finite, "q = (%g %g %g %g), P00 = %g", f.q[0], f.q[1], f.q[2], f.q[3], f.P[0][0]);
    CHECK(st & OSA_ATT_STATUS_NUMERIC, "status 0x%x", st);
}

/* Box QP cases run both solvers: 0 the fast one, 1 the exhaustive one. */
static osa_qp_status qp_solve(int solver, const osa_real H[4][4], const osa_real g[4],
                              const osa_real lo[4], const osa_real hi[4], osa_real x[4],
                              osa_qp_info *info)
{
    return solver ? osa_box_qp4_solve_exhaustive(4, H, g, lo, hi, x, info)
                  : osa_box_qp4_solve(4, H, g, lo, hi, x, info);
}

/* qp_solve, which must return OSA_QP_OK; info may be NULL. */
static void qp_solve_ok(int solver, const osa_real H[4][4], const osa_real g[4],
                        const osa_real lo[4], const osa_real hi[4], osa_real x[4],
                        osa_qp_info *info)
{
    osa_qp_info own;
    osa_qp_status st = qp_solve(solver, H, g, lo, hi, x, info ? info : &own);
    CHECK(st == OSA_QP_OK, "solver %d: status %d", solver, (int)st);
}

/* Box QP fast path: the unconstrained minimiser passed the "inside" test,
 * but the solve is only normwise backward stable: row 1 (gradient terms
 * ~1e35) was far from stationary next to rows of 1e91. The exhaustive
 * solver's answer is the reference. */
static void qp_fast_path_checks_every_row(void)
{
    const osa_real H[4][4] = { { 7.1228994903459446e-15, 4.0371048163524468e-15,
                                 1.2341661197669406e+84, 1.6663391419470708e+31 },
                               { 4.0371048163524468e-15, 2.1317250638237676e-14,
                                 6.9484181117326247e-15, 5.4602601003321616e+35 },
                               { 1.2341661197669406e+84, 6.9484181117326247e-15,
                                 4.2873311752351836e+182, -2.2932486417533532e+82 },
                               { 1.6663391419470708e+31, 5.4602601003321616e+35,
                                 -2.2932486417533532e+82, 8.3920189068953073e+85 } };
    const osa_real g[4] = { -0.009290680585958758, 1.0, 35733.757383975164, 1.0 };
    const osa_real lo[4] = { -60096.776975461333, -8.0, -1.0, -1.0 };
    const osa_real hi[4] = { 1.0, 1.0, 0.022097086912079612, 0.0 };
    osa_real x[4], xe[4], r1;
    osa_qp_info info;
    int i;
    CHECK(osa_box_qp4_solve(4, H, g, lo, hi, x, &info) == OSA_QP_OK, "fast: status");
    CHECK(osa_box_qp4_solve_exhaustive(4, H, g, lo, hi, xe, &info) == OSA_QP_OK,
          "exhaustive: status");
    for (i = 0; i < 4; i++)
        CHECK_NEAR(x[i], xe[i], 1e-9 * (fabs(lo[i]) + fabs(hi[i])), "x vs exhaustive");
    r1 = g[1] + H[1][0] * x[0] + H[1][1] * x[1] + H[1][2] * x[2] + H[1][3] * x[3];
    CHECK(x[1] == lo[1] && r1 >= 0.0, "x1 = %g at its lower bound needs r1 >= 0: %g", x[1], r1);
}

/* Box QP safe point: the midpoint of a subnormal box [d, d] rounded to 0,
 * outside the box. */
static void qp_safe_point_inside_a_subnormal_box(void)
{
    const osa_real d = 4.9406564584124654e-324;
    osa_real H[4][4] = { { 2, 0.5, 0, 0 }, { 0.5, 2, 0, 0 }, { 0, 0, 1, 0 }, { 0, 0, 0, 1 } };
    osa_real g[4] = { NAN, 1, 1, 1 }, lo[4] = { -1, d, -1, -1 }, hi[4] = { 1, d, 1, 1 }, x[4];
    osa_qp_info info;
    CHECK(osa_box_qp4_solve(4, H, g, lo, hi, x, &info) == OSA_QP_NONFINITE_INPUT, "status");
    CHECK(x[1] == d, "x1 = %g, box [%g, %g]", x[1], lo[1], hi[1]);
}

/* Box QP: finite data (rotor mode, H ~ 1e-9, g ~ 5.6e303) whose minimiser
 * overflows in the scaled variables: x was NaN with status OK. */
static void qp_overflowing_solution_reported(void)
{
    const osa_real a = 1.0292370000000001e-09, b = 4.842200000000001e-11,
                   c = -9.3014300000000019e-10;
    const osa_real H[4][4] = { { a, b, c, b }, { b, a, b, c }, { c, b, a, b }, { b, c, b, a } };
    const osa_real g[4] = { 5.6267795121190479e+303, 5.6267795121190479e+303,
                            5.6267795121190479e+303, 5.6267795121190479e+303 };
    const osa_real lo[4] = { 0, 0, 0, 0 }, hi[4] = { 95852.16, 95852.16, 95852.16, 95852.16 };
    osa_real x[4];
    osa_qp_info info;
    osa_qp_status st = osa_box_qp4_solve(4, H, g, lo, hi, x, &info);
    int i;
    CHECK(st == OSA_QP_NONFINITE_INPUT || st == OSA_QP_OK, "status %d", (int)st);
    for (i = 0; i < 4; i++)
        CHECK(osa_isfinite(x[i]) && x[i] >= lo[i] && x[i] <= hi[i], "x[%d] = %g", i, x[i]);
}

/* Box QP: H exactly singular, of subnormal entries (rotor mode with alpha ~
 * 1e-160): the Jacobi scaling rounded it into a definite matrix and the
 * answer, status OK, was far from stationary (the optimum is at the upper
 * bounds: g is negative along the null space of H). Now not convex: the
 * status says x is feasible, not optimal. */
static void qp_subnormal_hessian_not_trusted(void)
{
    const osa_real d = 4.9406564584124654e-324, gv = -2.3158409608574367e-223,
                   top = 5.3631193559850953e+154;
    const osa_real H[4][4] = {
        { d, -d, d, -d }, { -d, d, -d, d }, { d, -d, d, -d }, { -d, d, -d, d }
    };
    const osa_real g[4] = { gv, gv, gv, gv }, lo[4] = { 0, 0, 0, 0 },
                   hi[4] = { top, top, top, top };
    osa_real x[4];
    osa_qp_info info;
    int i;
    CHECK(osa_box_qp4_solve(4, H, g, lo, hi, x, &info) == OSA_QP_NOT_CONVEX, "status");
    for (i = 0; i < 4; i++) CHECK(x[i] >= lo[i] && x[i] <= hi[i], "x[%d] = %g", i, x[i]);
}
/* Box QP, exhaustive enumeration: H nearly singular (entries +-5.6e-13),
 * g = +-1.35e302, box [0, 4.46e307] (rotor mode with omega_max ~ 6.7e153).
 * The dual tolerances and the objective overflowed to inf, every active set
 * "passed", and the first was returned with status OK: x_0 and x_2 at their
 * lower bounds with gradient -1.35e302 (a multiplier of the wrong sign).
 * Now both solvers report such data as overflowing (NONFINITE_INPUT, safe
 * point); should either answer OK, its multipliers must have the right sign. */
static void qp_exhaustive_overflowing_objective_reported(void)
{
    const osa_real H[4][4] = { { 5.6250001140857333e-13, -5.624999885949074e-13,
                                 5.6250001140161217e-13, -5.624999885949074e-13 },
                               { -5.624999885949074e-13, 5.6250023950694606e-13,
                                 -5.624999885949074e-13, 5.6249978330323944e-13 },
                               { 5.6250001140161217e-13, -5.624999885949074e-13,
                                 5.6250001140857333e-13, -5.624999885949074e-13 },
                               { -5.624999885949074e-13, 5.6249978330323944e-13,
                                 -5.624999885949074e-13, 5.6250023950694606e-13 } };
    const osa_real gv = 1.3482698511467368e+302, top = 4.458097347856344e+307;
    const osa_real g[4] = { -gv, gv, -gv, gv }, lo[4] = { 0, 0, 0, 0 },
                   hi[4] = { top, top, top, top };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4];
        osa_qp_info info;
        osa_qp_status st = qp_solve(solver, H, g, lo, hi, x, &info);
        int i, j;
        CHECK(st == OSA_QP_NONFINITE_INPUT || st == OSA_QP_OK, "solver %d: status %d", solver,
              (int)st);
        for (i = 0; i < 4; i++) {
            osa_real r = g[i];
            for (j = 0; j < 4; j++) r += H[i][j] * x[j];
            CHECK(x[i] >= lo[i] && x[i] <= hi[i], "solver %d: x[%d] = %g", solver, i, x[i]);
            if (st == OSA_QP_OK && x[i] == lo[i])
                CHECK(r >= -1e-3 * gv, "solver %d: x[%d] at lower, r = %g", solver, i, r);
            if (st == OSA_QP_OK && x[i] == hi[i])
                CHECK(r <= 1e-3 * gv, "solver %d: x[%d] at upper, r = %g", solver, i, r);
        }
    }
}

/* Box QP, a free variable's row (fuzz_box_qp, CI 2026-12-16): x_2's box
 * [-1, 1.6e29] makes the rows coupled to it ~1e32 in the scaled variables, and
 * the Cholesky solve of the free block {1, 2, 3} lost row 3's own terms
 * (its coupling to x_2 is 1.9e-243): x_3 came back free at its box midpoint,
 * with its row's gradient -2.16e9, and the set was accepted because a free
 * variable was only checked for being inside its box. The optimum is
 * determined without any solver: r_0 >= 2.5e157 - 1.3e36 > 0 everywhere in
 * the box, so x_0 is at its lower bound -512; then r_3 <= 724 - 512 * 4194304
 * + 64 + 1e-213 < 0 everywhere, so x_3 is at its upper bound. */
static void qp_free_row_stationary(void)
{
    const osa_real H[4][4] = { { 29360128, 10373162663.952099, 8388608, 4194304 },
                               { 10373162663.952099, 6597073960960.001, 3037000499.9760499, 64 },
                               { 8388608, 3037000499.9760499, 4194304, 1.9073579652831611e-243 },
                               { 4194304, 64, 1.9073579652831611e-243, 4194304 } };
    const osa_real g[4] = { 2.575346617773401e+157, 1, 1, 724.07734393502471 };
    const osa_real lo[4] = { -512, -1, -1, -7.25 };
    const osa_real hi[4] = { 1.52587890625e-05, 1, 1.5845632502852868e+29, 4.244139231828269e-312 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4], r3;
        osa_qp_info info;
        qp_solve_ok(solver, H, g, lo, hi, x, &info);
        r3 = g[3] + H[3][0] * x[0] + H[3][1] * x[1] + H[3][2] * x[2] + H[3][3] * x[3];
        CHECK(x[0] == lo[0], "solver %d: x0 = %g, its lower bound is %g", solver, x[0], lo[0]);
        CHECK(x[3] == hi[3] && info.active[3] == 1,
              "solver %d: x3 = %.17g (r3 = %g) is not at its upper bound %g", solver, x[3], r3,
              hi[3]);
    }
}
/* Box QP, an ill-conditioned free block decides a bound's multiplier
 * (fuzz_box_qp, CI 2026-12-16, open until the refinement with residuals in
 * twice the precision): rows 1 and 2 are nearly parallel (scaled coupling
 * 1 - 1e-10), and the box centres shift the gradient by ~1e128. Both solvers
 * returned x_2 at its upper bound 724 with r_2 = 1.44e117 > 0. The optimum
 * follows without a solver: r_0 = g_0 + ... < -4.1e161 + 1.3e66 < 0 in the
 * whole box, so x_0 is at its upper bound; then rows 1 and 2, with Schur
 * complement 2.0e114 and right-hand sides of at most 1.3e61 + 6.2e112 (x_3 in
 * [0, 1]), put x_1 and x_2 free within 0.04 of 0. */
static void qp_ill_conditioned_block_bound_multiplier(void)
{
    const osa_real H[4][4] = { { 7.0039999999999996, -2.7767889404196718e+62,
                                 -2.7768171869498697e+62, -8.8271707202219434e+55 },
                               { -2.7767889404196718e+62, 2.5701856065456679e+124,
                                 2.5701856061578042e+124, -8.8271734163106755e+55 },
                               { -2.7768171869498697e+62, 2.5701856061578042e+124,
                                 2.5701856059694135e+124, 6.2335160815318159e+112 },
                               { -8.8271707202219434e+55, -8.8271734163106755e+55,
                                 6.2335160815318159e+112, 1.9479735730985895e+111 } };
    const osa_real b = 4466.7196729968955;
    const osa_real g[4] = { -4.146320625576331e+161, b, b, b };
    const osa_real lo[4] = { -b, -b, -b, 8.7014841545560341e-320 };
    const osa_real hi[4] = { b, b, 724.07734393502471, 1 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4];
        qp_solve_ok(solver, H, g, lo, hi, x, NULL);
        CHECK(x[0] == hi[0], "solver %d: x0 = %g, its upper bound is %g", solver, x[0], hi[0]);
        CHECK(osa_fabs(x[1]) < 0.04 && osa_fabs(x[2]) < 0.04,
              "solver %d: x1 = %g, x2 = %g (both free within 0.04 of 0 at the optimum)", solver,
              x[1], x[2]);
    }
}

/* Box QP, the same class on the exhaustive solver's fallback (fuzz_box_qp,
 * 2026-12-24): g ~ 1e-250 and 0 inside every box, so the optimum is x = 0 to
 * ~1e-248 and the minimum objective 0 to ~1e-497. The block of H has condition
 * 2e9; no set passed the plain solve's check, and the least violating one put
 * x_1 at its upper bound 1 (objective 0.027). */
static void qp_ill_conditioned_block_fallback(void)
{
    const osa_real H[4][4] = { { 29360128, 4194304, 15726592, 16777216 },
                               { 4194304, 4194304, 15728640, 4.1260212082776648e-243 },
                               { 15726592, 15728640, 58982401, -2048 },
                               { 16777216, 4.1260212082776648e-243, -2048, 12582912 } };
    const osa_real g[4] = { 1.2580111973985169e-250, 6.9835075425549943e-251,
                            1.3114616270346353e-250, 4.7865318204961113e-299 };
    const osa_real lo[4] = { -1, -1, -724.07734393502471, -1.52587890625e-05 };
    const osa_real hi[4] = { 1, 1, 512, 1.007893917516143e-321 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4], f = 0;
        int i, j;
        qp_solve_ok(solver, H, g, lo, hi, x, NULL);
        for (i = 0; i < 4; i++) {
            f += g[i] * x[i];
            for (j = 0; j < 4; j++) f += 0.5 * x[i] * H[i][j] * x[j];
        }
        CHECK(f < 1e-9, "solver %d: objective %g at x = (%g, %g, %g, %g), the minimum is 0", solver,
              f, x[0], x[1], x[2], x[3]);
    }
}

/* Box QP, scaled entries below the normal range (fuzz_box_qp, 2026-12-24,
 * open until the KKT check in the data's units, box_qp4.c
 * kkt_violation_data). x_1 in [0, 1.4e-322] beside H_11 = 1.8e13: its scaled
 * box (3e-316), its scaled gradient and the scaled coupling (3.8e-323, 3
 * bits) are subnormal, and both solvers put x_1 at its upper bound with r_1 =
 * +2.6e-309. The optimum follows without a solver: r_0 = 1 + H_00 x_0 +
 * H_01 x_1 > 0 on the box, so x_0 = lo_0; then r_1 = H_11 x_1 + H_10 lo_0 with
 * H_10 lo_0 = 1.8e-630 > 0, so x_1 = 0, its lower bound. Variables 2 and 3
 * are the solver's own padding (H = 1, g = 0, [-1, 1]). */
static void qp_subnormal_scaled_box(void)
{
    const osa_real h01 = 3.5601181736115222e-307;
    const osa_real H[4][4] = { { 4.9002046249552517e+18, h01, 0, 0 },
                               { h01, 18014398509481.984, 0, 0 },
                               { 0, 0, 1, 0 },
                               { 0, 0, 0, 1 } };
    const osa_real g[4] = { 1, 0, 0, 0 }, lo[4] = { 4.9406564584124654e-324, 0, -1, -1 },
                   hi[4] = { 1, 1.432790372939615e-322, 1, 1 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4];
        qp_solve_ok(solver, H, g, lo, hi, x, NULL);
        CHECK(x[0] == lo[0] && x[1] == lo[1],
              "solver %d: x = (%g, %g), the optimum is lo = (%g, 0)", solver, x[0], x[1], lo[0]);
        CHECK(x[2] == 0 && x[3] == 0, "solver %d: padding (%g, %g)", solver, x[2], x[3]);
    }
}

/* Box QP, a free component that c + s z cannot resolve (fuzz_box_qp, the fresh-clone CI
 * pass of 2026-12-24 13:30, open until data_point's Newton step in the data's units,
 * box_qp4.c). The box of qp_subnormal_scaled_box with lo_0 = 2.7e-4 and H_01 < 0: the
 * optimum has x_0 = lo_0 (r_0 = 1 + H_00 x_0 + H_01 x_1 > 0 on the box) and x_1 free
 * where r_1 = H_10 lo_0 + H_11 x_1 = -2.84e-310 + 1.8e13 x_1 vanishes, at 3.19 units of
 * 2^-1074; both solvers returned 5 units (r_1 = +1.6e-310 against the stationarity
 * tolerance (|H_10| + |H_11| + 1) 2^-1074 = 8.9e-311). The nearest double is 3 units. */
static void qp_subnormal_free_component(void)
{
    const osa_real h01 = -1.0680354520834567e-306, unit = 4.9406564584124654e-324;
    const osa_real H[4][4] = { { 4.9002046249552517e+18, h01, 0, 0 },
                               { h01, 18014398509481.984, 0, 0 },
                               { 0, 0, 1, 0 },
                               { 0, 0, 0, 1 } };
    const osa_real g[4] = { 1, 0, 0, 0 }, lo[4] = { 0.00026623723942022893, 0, -1, -1 },
                   hi[4] = { 1, 1.432790372939615e-322, 1, 1 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4], r1;
        qp_solve_ok(solver, H, g, lo, hi, x, NULL);
        r1 = h01 * x[0] + H[1][1] * x[1];
        CHECK(x[0] == lo[0] && x[1] == 3 * unit,
              "solver %d: x = (%.17g, %.17g), the optimum is (lo_0, 3 units = %.17g)", solver, x[0],
              x[1], 3 * unit);
        CHECK(osa_fabs(r1) <= (osa_fabs(h01) + H[1][1] + 1) * unit, "solver %d: r_1 = %g", solver,
              r1);
    }
}

/* Box QP, the step of qp_subnormal_free_component where it does harm (fuzz_box_qp, the
 * fresh-clone CI pass after that fix, 2026-12-24 14:19): a subnormal coupling H_12 =
 * 2.1e-314 sends the problem to the check in the data's units, and x_0, x_1 are free and
 * strongly coupled (H_01 = -4 beside H_00 = 0.5, H_11 = 64). A Jacobi step from the right
 * set's point multiplied its residual (r_1 = 8 r_0), the set failed its check, and both
 * solvers returned x_0 at its upper bound with r_0 = +0.064. The optimum, a KKT point:
 * x_2 at its upper bound (r_2 = -5.3e8 < 0), x_0 = -0.249, x_1 = -0.031 stationary. */
static void qp_coupled_free_components(void)
{
    const osa_real H[4][4] = { { 0.50100000032927228, -4.0000000004270131, 2147483648, 0 },
                               { -4.0000000004270131, 64.001000000553773, 2.1219957909652723e-314,
                                 0 },
                               { 2147483648, 2.1219957909652723e-314, 1.8465190817783259e+19, 0 },
                               { 0, 0, 0, 1 } };
    const osa_real g[4] = { 1.52587890625e-05, 1, 1, 0 }, lo[4] = { -1, -1, -1, -1 },
                   hi[4] = { 1, 1, 8.171642175704143e-165, 1 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4], r[3];
        int i, j;
        qp_solve_ok(solver, H, g, lo, hi, x, NULL);
        for (i = 0; i < 3; i++) {
            r[i] = g[i];
            for (j = 0; j < 3; j++) r[i] += H[i][j] * x[j];
        }
        CHECK(x[2] == hi[2] && r[2] < 0, "solver %d: x_2 = %g (r_2 = %g), at its upper bound",
              solver, x[2], r[2]);
        CHECK(osa_fabs(x[0] + 0.24905672732172324) < 1e-9 &&
                  osa_fabs(x[1] + 0.031190558106529126) < 1e-9,
              "solver %d: x = (%.17g, %.17g), the optimum is (-0.249, -0.0312)", solver, x[0],
              x[1]);
        /* 128 eps of row 0's terms (2.1e9) is 6e-5; row 1's (69) is 2e-12 */
        CHECK(osa_fabs(r[0]) < 6e-5 && osa_fabs(r[1]) < 2e-12, "solver %d: r = (%g, %g)", solver,
              r[0], r[1]);
    }
}

/* Box QP, a coupling that scales to 0 (fuzz_box_qp, CI's seeded pass of
 * 2026-12-24, the same fix): H_01 = 1.66e-316 (the symmetric part) times
 * s_0 s_1 = 4.2e-7 underflows, while the scaled gradient keeps H_01 c_1 =
 * -1.4e-229 from x_1's centre -8.7e86; both solvers put x_0 at its upper
 * bound 1.25e-250 with r_0 = +4.5e-233. The optimum: x_1 free at -g_1/H_11 =
 * -64000 (its row does not see x_0: H_10 x_0 < 1e-560; to 128 eps of its
 * box, 1.7e87, any point of it up to hi_1 is as good), and then r_0 =
 * H_00 x_0 - 1.1e-311, whose zero 2.9e-329 is below the spacing of doubles:
 * x_0 = 0, its lower bound. */
static void qp_coupling_scaled_to_zero(void)
{
    const osa_real H[4][4] = { { 3.6057620056579136e+17, 3.315618423383238e-316, 0, 0 },
                               { 0, 1.5625e-05, 0, 0 },
                               { 0, 0, 1, 0 },
                               { 0, 0, 0, 1 } };
    const osa_real g[4] = { 4.9406564584124654e-324, 1, 0, 0 },
                   lo[4] = { 0, -1.7435567582366637e+87, -1, -1 },
                   hi[4] = { 1.2460118902968181e-250, 1.2241677834234721e-250, 1, 1 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[4];
        qp_solve_ok(solver, H, g, lo, hi, x, NULL);
        CHECK(x[0] == lo[0], "solver %d: x0 = %g, the optimum is its lower bound 0", solver, x[0]);
        /* 128 eps of x_1's box (1.7e87) cannot tell -64000 from hi_1 */
        CHECK(x[1] >= lo[1] && x[1] <= hi[1] && osa_fabs(x[1] + 64000) <= 1e-13 * -lo[1],
              "solver %d: x1 = %g, the optimum is -64000 (to 128 eps of its box)", solver, x[1]);
    }
}
#endif

static const check_case cases[] = {
    CASE(params_hover_thrust_overflow_rejected),
    CASE(params_mixer_inverse_overflow_rejected),
    CASE(params_command_set_overflow_rejected),
    CASE(rotor_speeds_inside_limits_after_the_root),
    CASE(huge_setpoint_does_not_poison_the_references),
    CASE(estimator_overflowing_model_stays_finite),
    CASE(attitude_filter_variance_overflow_rejected),
#ifndef OSA_SINGLE
    CASE(attitude_filter_overflowing_update_undone),
    CASE(qp_fast_path_checks_every_row),
    CASE(qp_safe_point_inside_a_subnormal_box),
    CASE(qp_subnormal_free_component),
    CASE(qp_coupled_free_components),
    CASE(qp_overflowing_solution_reported),
    CASE(qp_subnormal_hessian_not_trusted),
    CASE(qp_exhaustive_overflowing_objective_reported),
    CASE(qp_free_row_stationary),
    CASE(qp_ill_conditioned_block_bound_multiplier),
    CASE(qp_ill_conditioned_block_fallback),
    CASE(qp_subnormal_scaled_box),
    CASE(qp_coupling_scaled_to_zero),
#endif
};

int main(void) { return check_run("test_core_fuzz_findings", cases, CHECK_NCASES(cases)); }
