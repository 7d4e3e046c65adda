/* The estimator of the sensing model "paper" (core/src/estimator.c):
 *  1. consistency against mathematics: on the linear channel model driven by
 *     the filter's own assumed noises (discretised here independently, by
 *     Van Loan's matrix exponential), over 100 seeds, the run-averaged NEES
 *     and NIS lie in their chi-square 95 % bands;
 *  2. physics: a quadrotor of model.md §1a (integrated here by RK4) flown by
 *     osa_update on the estimate, the paper's noise on every measured
 *     component, a 6 N payload until t = 8 s: the z force estimate reaches
 *     -6 N within 5 % in at most 2 s and 0 within 2 s of the drop, and away
 *     from the drop's transient the estimate's RMSE is below half the raw
 *     measurement's on every state;
 *  3. yaw across +-pi;
 *  3b. landed: on the ground with a command that would roll and sink the
 *     vehicle, the disturbance estimates stay exactly 0 and the rate
 *     estimates near 0; once airborne, a 6 N payload is learned in <= 1 s;
 *  4. robustness: non-finite and extreme inputs never give a non-finite
 *     estimate, and they raise a status bit;
 *  5. the covariance's fixed point and twin channels: reusing the gain there,
 *     and a twin's recursion, gives the bits of the full covariance path. */
#include <math.h>
#include <string.h>
#include "check.h"
#include "stats.h"
#include "van_loan.h"
#include "osampc/estimator.h"

/* ---------- 1. NEES / NIS over 100 seeds ---------- */

#define N_RUNS  100
#define N_STEPS 300

static void consistency(const char *name, const osa_kf_channel_model *m, double sigma0_dist,
                        unsigned seed0)
{
    const double T = 0.01;
    double Phi[3][3], Gam[3], Qd[3][3], Lq[3][3], nees[N_STEPS] = { 0 }, nis[N_STEPS] = { 0 };
    double nees_lo = chi2_quantile(0.025, 3.0 * N_RUNS) / N_RUNS,
           nees_hi = chi2_quantile(0.975, 3.0 * N_RUNS) / N_RUNS;
    double nis_lo = chi2_quantile(0.025, 2.0 * N_RUNS) / N_RUNS,
           nis_hi = chi2_quantile(0.975, 2.0 * N_RUNS) / N_RUNS;
    double P0[3];
    int run, k, i, j, nees_in = 0, nis_in = 0;

    discretise((double)m->gain, (double)m->q_accel, (double)m->q_dist, T, Phi, Gam, Qd);
    chol3(Qd, Lq);
    P0[0] = (double)m->r_pos;
    P0[1] = (double)m->r_vel;
    P0[2] = sigma0_dist * sigma0_dist;

    for (run = 0; run < N_RUNS; run++) {
        rng r;
        osa_kf_channel c;
        osa_kf_channel_step st;
        osa_real x0[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) }, P0r[3];
        double x[3];
        rng_seed(&r, seed0 + (unsigned)run);
        for (i = 0; i < 3; i++) {
            P0r[i] = (osa_real)P0[i];
            x[i] = sqrt(P0[i]) * rng_normal(&r);
        }
        osa_kf_channel_init(&c, x0, P0r);
        osa_kf_channel_discretise(m, (osa_real)T, &st);
        for (k = 0; k < N_STEPS; k++) {
            double a = 2.0 * sin(1.3 * k * T), n[3], xn[3], e[3], P[3][3];
            for (i = 0; i < 3; i++) n[i] = rng_normal(&r);
            for (i = 0; i < 3; i++) {
                xn[i] = Gam[i] * a;
                for (j = 0; j < 3; j++) xn[i] += Phi[i][j] * x[j] + Lq[i][j] * n[j];
            }
            memcpy(x, xn, sizeof x);
            osa_kf_channel_predict(&c, &st, (osa_real)a);
            CHECK(osa_kf_channel_correct(&c, m, (osa_real)(x[0] + sqrt(P0[0]) * rng_normal(&r)),
                                         (osa_real)(x[1] + sqrt(P0[1]) * rng_normal(&r))) == 0,
                  "%s: correction refused", name);
            for (i = 0; i < 3; i++) {
                e[i] = x[i] - (double)c.x[i];
                for (j = 0; j < 3; j++) P[i][j] = (double)c.P[i][j];
            }
            nees[k] += quad_inv3(P, e) / N_RUNS;
            nis[k] += (double)osa_kf_channel_nis(&c) / N_RUNS;
        }
    }
    for (k = 0; k < N_STEPS; k++) {
        nees_in += nees[k] >= nees_lo && nees[k] <= nees_hi;
        nis_in += nis[k] >= nis_lo && nis[k] <= nis_hi;
    }
    printf("%s: run-averaged NEES in [%.3f, %.3f] at %d of %d steps, NIS in [%.3f, %.3f] at %d of "
           "%d\n",
           name, nees_lo, nees_hi, nees_in, N_STEPS, nis_lo, nis_hi, nis_in, N_STEPS);
    /* Each step is inside with probability 0.95 if the filter is consistent. */
    CHECK(nees_in >= 0.90 * N_STEPS, "%s: NEES inside its 95 %% band at only %d of %d steps", name,
          nees_in, N_STEPS);
    CHECK(nis_in >= 0.90 * N_STEPS, "%s: NIS inside its 95 %% band at only %d of %d steps", name,
          nis_in, N_STEPS);
}

static void test_consistency(void)
{
    osa_estimator_params p;
    osa_estimator e;
    osa_estimator_params_default(&p);
    osa_estimator_init(&e, &p);
    /* The band bounds against scipy.stats.chi2.ppf (independent software). */
    CHECK_NEAR(chi2_quantile(0.025, 300.0), 253.9123226, 1e-5, "chi2 2.5 % quantile, 300 dof");
    CHECK_NEAR(chi2_quantile(0.975, 300.0), 349.87446883, 1e-5, "chi2 97.5 % quantile, 300 dof");
    CHECK_NEAR(chi2_quantile(0.025, 200.0), 162.7279825, 1e-5, "chi2 2.5 % quantile, 200 dof");
    CHECK_NEAR(chi2_quantile(0.975, 200.0), 241.05789551, 1e-5, "chi2 97.5 % quantile, 200 dof");
    consistency("channel z (force)", &e.model[OSA_CH_Z], (double)p.sigma0_force[OSA_CH_Z], 1000u);
    consistency("channel x (force)", &e.model[OSA_CH_X], (double)p.sigma0_force[OSA_CH_X], 3000u);
    consistency("channel phi (torque)", &e.model[OSA_CH_PHI], (double)p.sigma0_torque, 2000u);
}

/* ---------- 2. closed loop on the paper's plant ---------- */

typedef struct {
    double pos[3], vel[3], eul[3], rate[3];
} truth;

/* model.md §1a with the payload weight L, no wind; Omega_r of U's rotor speeds. */
static void plant_rhs(const osa_vehicle *v, double L, const double U[4], const truth *x, truth *dx)
{
    double M = (double)v->mass, Ix = (double)v->inertia[0], Iy = (double)v->inertia[1],
           Iz = (double)v->inertia[2];
    double a = (double)v->thrust_factor, b = (double)v->drag_factor, Jr = (double)v->rotor_inertia,
           l = (double)v->arm_length;
    double cf = cos(x->eul[0]), sf = sin(x->eul[0]), ct = cos(x->eul[1]), st = sin(x->eul[1]);
    double cp = cos(x->eul[2]), sp = sin(x->eul[2]);
    /* rotor speeds: w1+w3 = (S-D)/2, w2+w4 = (S+D)/2, w3-w1 = U3/a, w4-w2 = U2/a */
    double S = U[0] / a, D = U[3] / b, w[4], om[4], Or;
    int i;
    w[0] = 0.25 * (S - D) - 0.5 * U[2] / a;
    w[2] = 0.25 * (S - D) + 0.5 * U[2] / a;
    w[1] = 0.25 * (S + D) - 0.5 * U[1] / a;
    w[3] = 0.25 * (S + D) + 0.5 * U[1] / a;
    for (i = 0; i < 4; i++) om[i] = w[i] > 0.0 ? sqrt(w[i]) : 0.0;
    Or = om[0] - om[1] + om[2] - om[3];
    for (i = 0; i < 3; i++) {
        dx->pos[i] = x->vel[i];
        dx->eul[i] = x->rate[i];
    }
    dx->vel[0] = (cf * st * cp + sf * sp) * U[0] / M;
    dx->vel[1] = (cf * st * sp - sf * cp) * U[0] / M;
    dx->vel[2] = cf * ct * U[0] / M - (double)v->gravity - L / M;
    dx->rate[0] =
        x->rate[1] * x->rate[2] * (Iy - Iz) / Ix - Jr / Ix * x->rate[1] * Or + l / Ix * U[1];
    dx->rate[1] =
        x->rate[0] * x->rate[2] * (Iz - Ix) / Iy + Jr / Iy * x->rate[0] * Or + l / Iy * U[2];
    dx->rate[2] = x->rate[0] * x->rate[1] * (Ix - Iy) / Iz + U[3] / Iz;
}

/* osa_model_accel (the estimator's and the controller's model) against the
 * plant written here from model.md §1a, at random states and commands. */
static void test_model_against_plant(void)
{
    osa_vehicle v;
    osa_model_quotients q;
    rng r;
    int trial, i;
    double worst = 0.0;
    osa_vehicle_default(&v);
    osa_model_quotients_init(&v, &q);
    rng_seed(&r, 11u);
    for (trial = 0; trial < 1000; trial++) {
        truth x, dx;
        double U[4], a = (double)v.thrust_factor, b = (double)v.drag_factor, w[4], S, D, Or = 0.0;
        osa_real Ur[4], eu[3], er[3], acc[OSA_N_CHANNELS];
        for (i = 0; i < 3; i++) {
            x.pos[i] = 0.0;
            x.vel[i] = 0.0;
            x.eul[i] = (rng_uniform(&r) - 0.5) * 2.0;
            x.rate[i] = (rng_uniform(&r) - 0.5) * 6.0;
            eu[i] = (osa_real)x.eul[i];
            er[i] = (osa_real)x.rate[i];
        }
        U[0] = 12.0 * rng_uniform(&r);
        for (i = 1; i < 4; i++) U[i] = (rng_uniform(&r) - 0.5) * (i == 3 ? 0.3 : 6.0);
        for (i = 0; i < 4; i++) {
            Ur[i] = (osa_real)U[i];
            U[i] = (double)Ur[i];
        }
        S = U[0] / a;
        D = U[3] / b;
        w[0] = 0.25 * (S - D) - 0.5 * U[2] / a;
        w[2] = 0.25 * (S - D) + 0.5 * U[2] / a;
        w[1] = 0.25 * (S + D) - 0.5 * U[1] / a;
        w[3] = 0.25 * (S + D) + 0.5 * U[1] / a;
        for (i = 0; i < 4; i++) Or += (i % 2 ? -1.0 : 1.0) * (w[i] > 0.0 ? sqrt(w[i]) : 0.0);
        plant_rhs(&v, 0.0, U, &x, &dx);
        osa_model_accel(&v, &q, Ur, eu, er, (osa_real)Or, acc);
        for (i = 0; i < 3; i++) {
            worst =
                fmax(worst, fabs((double)acc[OSA_CH_X + i] - dx.vel[i]) / (1.0 + fabs(dx.vel[i])));
            worst = fmax(worst,
                         fabs((double)acc[OSA_CH_PHI + i] - dx.rate[i]) / (1.0 + fabs(dx.rate[i])));
        }
    }
    printf("model acceleration against the plant of model.md 1a: worst relative difference %.2e\n",
           worst);
    CHECK(worst < (sizeof(osa_real) == 4 ? 1e-5 : 1e-12),
          "osa_model_accel differs from the plant by %.2e", worst);
}

static void plant_step(const osa_vehicle *v, double L, const double U[4], double h, truth *x)
{
    truth k1, k2, k3, k4, s;
    double *px = (double *)x, *p1 = (double *)&k1, *p2 = (double *)&k2, *p3 = (double *)&k3,
           *p4 = (double *)&k4, *ps = (double *)&s;
    int i;
    plant_rhs(v, L, U, x, &k1);
    for (i = 0; i < 12; i++) ps[i] = px[i] + 0.5 * h * p1[i];
    plant_rhs(v, L, U, &s, &k2);
    for (i = 0; i < 12; i++) ps[i] = px[i] + 0.5 * h * p2[i];
    plant_rhs(v, L, U, &s, &k3);
    for (i = 0; i < 12; i++) ps[i] = px[i] + h * p3[i];
    plant_rhs(v, L, U, &s, &k4);
    for (i = 0; i < 12; i++) px[i] += h / 6.0 * (p1[i] + 2.0 * p2[i] + 2.0 * p3[i] + p4[i]);
}

static void measure(const truth *x, double sigma, rng *r, osa_measurement *m)
{
    int i;
    for (i = 0; i < 3; i++) {
        m->pos[i] = (osa_real)(x->pos[i] + sigma * rng_normal(r));
        m->vel[i] = (osa_real)(x->vel[i] + sigma * rng_normal(r));
        m->euler[i] = (osa_real)(x->eul[i] + sigma * rng_normal(r));
        m->euler_rate[i] = (osa_real)(x->rate[i] + sigma * rng_normal(r));
    }
}

static double wrap(double a) { return atan2(sin(a), cos(a)); }

static void test_payload_force(void)
{
    const double dt = 0.01, t_drop = 8.0, t_end = 14.0, payload = 6.0, sigma = 0.1,
                 band = 0.05 * payload;
    static const char *names[12] = { "x",   "y",     "z",   "vx",   "vy",     "vz",
                                     "phi", "theta", "psi", "dphi", "dtheta", "dpsi" };
    osa_params cp;
    osa_controller ctl;
    osa_estimator_params ep;
    osa_estimator est;
    osa_estimate e;
    osa_setpoint sp = { { OSA_R(0.0), OSA_R(0.0), OSA_R(4.0) }, OSA_R(0.0) };
    osa_output out;
    osa_measurement m;
    truth x;
    rng r;
    double U[4], se_est[12] = { 0 }, se_raw[12] = { 0 }, fx_max = 0.0, fy_max = 0.0,
                 tq_max[3] = { 0 };
    double last_out_on = 0.0, last_out_off = t_drop, vz_drop_max = 0.0;
    osa_real origin[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    long k, n_ticks = (long)(t_end / dt + 0.5), n_stat = 0;
    int i;

    /* The paper's fig2 controller: law 2a without integral, no bounds. */
    osa_params_default(&cp);
    cp.integral = 0;
    cp.Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI] = OSA_R(0.0);
    cp.Qbar[OSA_EBAR_Z][OSA_EBAR_Z] = OSA_R(1e2);
    for (i = 0; i < 4; i++) {
        cp.U_min[i] = OSA_R(-1e3);
        cp.U_max[i] = OSA_R(1e3);
    }
    cp.U_min[0] = OSA_R(0.0);
    osa_init(&ctl, &cp);
    osa_reset(&ctl, origin, OSA_R(0.0));
    osa_estimator_params_default(&ep);
    osa_estimator_init(&est, &ep);

    memset(&x, 0, sizeof x);
    rng_seed(&r, 42u);
    measure(&x, sigma, &r, &m);
    CHECK(osa_estimator_reset(&est, &m) == 0, "reset from a finite measurement");
    for (i = 0; i < 4; i++) U[i] = (double)ctl.U_last[i];
    for (k = 0; k < n_ticks; k++) {
        double t = k * dt, L = t < t_drop ? payload : 0.0, tv[12], *xt = (double *)&x;
        osa_real Ur[4];
        const osa_real *me = &m.pos[0], *es = &e.state.pos[0];
        unsigned st;
        if (k > 0) measure(&x, sigma, &r, &m);
        for (i = 0; i < 4; i++) Ur[i] = (osa_real)U[i];
        st = k > 0 ? osa_estimator_update(&est, &m, Ur, (osa_real)dt, &e)
                   : (osa_estimator_estimate(&est, &e), 0u);
        CHECK(st == 0, "estimator status %x at t = %.2f", st, t);
        /* Fz_hat inside the 5 % band from 2 s after each change on. */
        if (t < t_drop && fabs((double)e.state.force_ext[2] + payload) > band) last_out_on = t;
        if (t >= t_drop && fabs((double)e.state.force_ext[2]) > band) last_out_off = t;
        if (t >= t_drop && t < t_drop + 2.0) {
            /* The drop is a 6 N step the random walk model must learn: the
             * velocity estimate lags until the force estimate has caught up. */
            vz_drop_max = fmax(vz_drop_max, fabs((double)e.state.vel[2] - x.vel[2]));
        } else if (t >= 2.0) {
            fx_max = fmax(fx_max, fabs((double)e.state.force_ext[0]));
            fy_max = fmax(fy_max, fabs((double)e.state.force_ext[1]));
            for (i = 0; i < 3; i++)
                tq_max[i] = fmax(tq_max[i], fabs((double)e.state.torque_ext[i]));
            memcpy(tv, xt, sizeof tv);
            for (i = 0; i < 12; i++) {
                double de = (double)es[i] - tv[i], dr = (double)me[i] - tv[i];
                if (i == 8) {
                    de = wrap(de);
                    dr = wrap(dr);
                }
                se_est[i] += de * de;
                se_raw[i] += dr * dr;
            }
            n_stat++;
        }
        osa_update(&ctl, &e.state, &sp, (osa_real)dt, &out);
        for (i = 0; i < 4; i++) U[i] = (double)out.U[i];
        for (i = 0; i < 10; i++) plant_step(&cp.model, L, U, dt / 10.0, &x);
    }
    printf("Fz_hat: within 5 %% of -6 N from t = %.2f s on (payload from 0 s), of 0 from t = %.2f "
           "s on (drop at %.0f s)\n",
           last_out_on + dt, last_out_off + dt, t_drop);
    printf("max |Fx_hat| %.3f N, |Fy_hat| %.3f N, |torque_hat| %.2e %.2e %.2e N m (truth 0), t in "
           "[2, 8) and [10, 14) s\n",
           fx_max, fy_max, tq_max[0], tq_max[1], tq_max[2]);
    CHECK(last_out_on + dt <= 2.0, "Fz_hat reached -6 N +- 5 %% only at %.2f s", last_out_on + dt);
    CHECK(last_out_off + dt <= t_drop + 2.0, "Fz_hat back to 0 +- 0.3 N only at %.2f s",
          last_out_off + dt);
    CHECK(x.pos[2] > 3.5, "the vehicle flew on the estimate (z = %.2f m at the end)", x.pos[2]);
    CHECK(fx_max < band && fy_max < band, "no force on x, y: |Fx_hat| %.3f, |Fy_hat| %.3f N",
          fx_max, fy_max);
    printf("worst |vz_hat - vz| in the 2 s after the drop: %.3f m/s\n", vz_drop_max);
    printf("RMSE over [2, 8) s and [10, 14) s, estimate vs raw measurement (sigma %.2f):\n", sigma);
    for (i = 0; i < 12; i++) {
        double re = sqrt(se_est[i] / n_stat), rr = sqrt(se_raw[i] / n_stat);
        printf("  %-7s %.4f  %.4f\n", names[i], re, rr);
        CHECK(re < 0.5 * rr, "%s: estimate RMSE %.4f not below half the raw %.4f", names[i], re,
              rr);
    }
}

/* ---------- 3b. landed ---------- */

static void test_landed(void)
{
    const double dt = 0.01, sigma = 0.1, payload = 6.0;
    osa_estimator_params ep;
    osa_estimator est;
    osa_estimate e;
    osa_measurement m;
    truth x;
    rng r;
    double M, U[4], rate_max = 0.0, rate_sq = 0.0, angle_max = 0.0, z_max = 0.0, t_learned = -1.0;
    osa_real Ur[4];
    long k, n_rate = 0;
    int i, dist_zero = 1;

    osa_estimator_params_default(&ep);
    osa_estimator_init(&est, &ep);
    M = (double)ep.model.mass;
    memset(&x, 0, sizeof x); /* resting, level, at the origin */
    rng_seed(&r, 7u);
    measure(&x, sigma, &r, &m);
    CHECK(osa_estimator_reset(&est, &m) == 0, "reset");
    /* On the ground, 2 s: thrust below the weight and full roll, pitch and
     * yaw commands. Airborne the model would read them as 0.8 g down and
     * 90 rad/s^2 of roll; the ground holds the vehicle still. */
    U[0] = 0.5 * M * (double)ep.model.gravity;
    U[1] = 3.0;
    U[2] = -3.0;
    U[3] = 0.15;
    for (i = 0; i < 4; i++) Ur[i] = (osa_real)U[i];
    osa_estimator_set_landed(&est, 1);
    for (k = 0; k < 200; k++) {
        measure(&x, sigma, &r, &m);
        CHECK(osa_estimator_update(&est, &m, Ur, (osa_real)dt, &e) == 0, "landed: status");
        for (i = 0; i < 3; i++) {
            double rate = (double)e.state.euler_rate[i];
            if (e.state.force_ext[i] != OSA_R(0.0) || e.state.torque_ext[i] != OSA_R(0.0))
                dist_zero = 0;
            rate_max = fmax(rate_max, fabs(rate));
            angle_max = fmax(angle_max, fabs((double)e.state.euler[i]));
            if (k >= 50) {
                rate_sq += rate * rate;
                n_rate++;
            }
        }
        z_max = fmax(z_max, fabs((double)e.state.pos[2]));
    }
    printf("landed 2 s: max |rate_hat| %.3f rad/s, RMS %.3f (after 0.5 s), max |angle_hat| %.3f "
           "rad, max |z_hat| %.3f m\n",
           rate_max, sqrt(rate_sq / n_rate), angle_max, z_max);
    CHECK(dist_zero, "landed: force_ext and torque_ext exactly 0 at every tick");
    /* 3 sigma of the measurement; the filter averages it down (RMS < sigma / 2). */
    CHECK(rate_max < 3.0 * sigma, "landed: |rate_hat| up to %.3f rad/s", rate_max);
    CHECK(sqrt(rate_sq / n_rate) < 0.5 * sigma, "landed: rate_hat RMS %.3f rad/s",
          sqrt(rate_sq / n_rate));
    CHECK(angle_max < 3.0 * sigma && z_max < 3.0 * sigma, "landed: angles %.3f rad, z %.3f m",
          angle_max, z_max);

    /* Airborne from here with a 6 N payload, hovering on exactly the thrust
     * that carries both (the truth stays at rest): the model predicts 6 N /
     * M upward, the measurements show none, so d_z must become -6 N. */
    osa_estimator_set_landed(&est, 0);
    U[0] = M * (double)ep.model.gravity + payload;
    U[1] = U[2] = U[3] = 0.0;
    for (i = 0; i < 4; i++) Ur[i] = (osa_real)U[i];
    for (k = 1; k <= 300; k++) {
        measure(&x, sigma, &r, &m);
        CHECK(osa_estimator_update(&est, &m, Ur, (osa_real)dt, &e) == 0, "airborne: status");
        for (i = 0; i < 10; i++) plant_step(&ep.model, payload, U, dt / 10.0, &x);
        if (fabs((double)e.state.force_ext[2] + payload) > 0.05 * payload)
            t_learned = -1.0;
        else if (t_learned < 0.0)
            t_learned = k * dt;
    }
    printf("airborne: Fz_hat within 5 %% of -6 N from %.2f s after lift-off on\n", t_learned);
    CHECK(t_learned > 0.0 && t_learned <= 1.0, "6 N payload learned only at %.2f s", t_learned);
    CHECK(fabs(x.pos[2]) < 1e-6, "the truth hovered (z = %.2e m)", x.pos[2]);
}

/* ---------- 3. yaw across +-pi ---------- */

static void test_yaw_wrap(void)
{
    osa_estimator_params p;
    osa_estimator e;
    osa_estimate out;
    osa_measurement m;
    osa_real U[4];
    rng r;
    double psi_true = 3.1, worst = 0.0, worst_innov = 0.0;
    int k, i;
    osa_estimator_params_default(&p);
    osa_estimator_init(&e, &p);
    memset(&m, 0, sizeof m);
    U[0] = p.model.mass * p.model.gravity;
    U[1] = U[2] = U[3] = OSA_R(0.0);
    rng_seed(&r, 7u);
    /* Hover, yaw turning slowly through +pi (0.2 rad/s, no torque needed). */
    m.euler[2] = (osa_real)psi_true;
    m.euler_rate[2] = OSA_R(0.2);
    osa_estimator_reset(&e, &m);
    for (k = 1; k <= 300; k++) {
        osa_real innov[2], S[2][2];
        psi_true = wrap(3.1 + 0.2 * 0.01 * k);
        for (i = 0; i < 3; i++) {
            m.pos[i] = (osa_real)(0.1 * rng_normal(&r));
            m.vel[i] = (osa_real)(0.1 * rng_normal(&r));
        }
        m.euler[0] = (osa_real)(0.1 * rng_normal(&r));
        m.euler[1] = (osa_real)(0.1 * rng_normal(&r));
        m.euler[2] = (osa_real)wrap(psi_true + 0.1 * rng_normal(&r));
        m.euler_rate[0] = (osa_real)(0.1 * rng_normal(&r));
        m.euler_rate[1] = (osa_real)(0.1 * rng_normal(&r));
        m.euler_rate[2] = (osa_real)(0.2 + 0.1 * rng_normal(&r));
        osa_estimator_update(&e, &m, U, OSA_R(0.01), &out);
        osa_estimator_innovation(&e, OSA_CH_PSI, innov, S);
        CHECK((double)out.state.euler[2] > -3.1415927 && (double)out.state.euler[2] <= 3.1415927,
              "yaw estimate %g outside (-pi, pi]", (double)out.state.euler[2]);
        worst_innov = fmax(worst_innov, fabs((double)innov[0]));
        if (k > 50) worst = fmax(worst, fabs(wrap((double)out.state.euler[2] - psi_true)));
    }
    printf("yaw across pi: worst wrapped error %.3f rad, worst |innovation| %.3f rad\n", worst,
           worst_innov);
    CHECK(worst < 0.1, "yaw estimate off by %.3f rad across pi", worst);
    CHECK(worst_innov < 0.6, "yaw innovation not wrapped (%.3f rad)", worst_innov);
}

/* ---------- 4. robustness ---------- */

static osa_real nasty(rng *r, double typical)
{
    double u = rng_uniform(r);
    if (u < 0.05) return (osa_real)NAN;
    if (u < 0.08) return (osa_real)INFINITY;
    if (u < 0.11) return (osa_real)-INFINITY;
    if (u < 0.16) return (osa_real)((rng_uniform(r) - 0.5) * 2e30);
    if (u < 0.21) return (osa_real)((rng_uniform(r) - 0.5) * 2e6); /* at the acceptance limit */
    return (osa_real)((rng_uniform(r) - 0.5) * 2.0 * typical);
}

static int estimate_finite(const osa_estimate *o)
{
    int i;
    for (i = 0; i < 3; i++)
        if (!isfinite((double)o->state.pos[i]) || !isfinite((double)o->state.vel[i]) ||
            !isfinite((double)o->state.euler[i]) || !isfinite((double)o->state.euler_rate[i]) ||
            !isfinite((double)o->state.force_ext[i]) || !isfinite((double)o->state.torque_ext[i]))
            return 0;
    return 1;
}

static int beyond(osa_real v)
{
    return !isfinite((double)v) || fabs((double)v) > (double)OSA_EST_MAX_ABS_INPUT;
}

static void test_robust(void)
{
    rng r;
    int trial, tick, i, c;
    long flagged = 0, bad = 0;
    rng_seed(&r, 99u);
    for (trial = 0; trial < 1000; trial++) {
        osa_estimator_params p;
        osa_estimator e;
        osa_estimate out, before;
        osa_estimator_params_default(&p);
        osa_estimator_init(&e, &p);
        for (tick = 0; tick < 60; tick++) {
            osa_measurement m;
            osa_real U[4], dt = OSA_R(0.01), *mv = &m.pos[0];
            int wild = tick % 3 == 0, bad_input = 0;
            unsigned st;
            for (i = 0; i < 12; i++) {
                mv[i] = wild ? nasty(&r, 10.0) : (osa_real)((rng_uniform(&r) - 0.5) * 20.0);
                bad_input |= beyond(mv[i]);
            }
            for (i = 0; i < 4; i++) {
                U[i] = wild ? nasty(&r, 20.0) : (osa_real)(rng_uniform(&r) * 15.0);
                bad_input |= beyond(U[i]);
            }
            if (tick % 11 == 5) {
                double u = rng_uniform(&r);
                dt = u < 0.25   ? (osa_real)NAN
                     : u < 0.5  ? OSA_R(0.0)
                     : u < 0.75 ? OSA_R(-0.01)
                                : OSA_R(1e30);
                bad_input = 1;
            }
            osa_estimator_estimate(&e, &before);
            st = osa_estimator_update(&e, &m, U, dt, &out);
            CHECK(estimate_finite(&out), "non-finite estimate (trial %d tick %d, status %x)", trial,
                  tick, st);
            for (c = 0; c < OSA_N_CHANNELS; c++) {
                osa_real xc[3], P[3][3];
                osa_estimator_channel(&e, c, xc, P);
                CHECK(P[0][0] > 0 && P[1][1] > 0 && P[2][2] > 0 &&
                          isfinite((double)(P[0][0] + P[1][1] + P[2][2])),
                      "covariance of channel %d not positive", c);
                CHECK(isfinite((double)osa_kf_channel_nis(&e.ch[c])),
                      "NIS of channel %d not finite", c);
            }
            if (bad_input) {
                bad++;
                if (st & OSA_EST_STATUS_BAD_INPUT) flagged++;
                CHECK(memcmp(&before.state, &out.state, sizeof out.state) == 0,
                      "rejected input must keep the last estimate");
            } else {
                CHECK(!(st & OSA_EST_STATUS_BAD_INPUT), "usable input flagged (trial %d tick %d)",
                      trial, tick);
            }
        }
    }
    CHECK(flagged == bad && bad > 1000, "bad inputs flagged: %ld of %ld", flagged, bad);

    /* Invalid parameters: flagged, estimate frozen and finite. */
    {
        osa_estimator_params p;
        osa_estimator e;
        osa_estimate out;
        osa_measurement m;
        osa_real U[4] = { OSA_R(6.0), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
        memset(&m, 0, sizeof m);
        osa_estimator_params_default(&p);
        CHECK(osa_estimator_params_check(&p) == 0, "defaults are valid");
        p.sigma_vel[1] = OSA_R(0.0);
        CHECK(osa_estimator_params_check(&p) == 2, "zero sensor sigma is group 2");
        osa_estimator_params_default(&p);
        p.sigma0_force[1] = OSA_R(0.0);
        CHECK(osa_estimator_params_check(&p) == 4, "zero lateral force prior is group 4");
        p.sigma0_force[1] = OSA_R(1.0);
        p.sigma0_force[2] = (osa_real)NAN;
        CHECK(osa_estimator_params_check(&p) == 4, "NaN vertical force prior is group 4");
        osa_estimator_params_default(&p);
        p.q_force = (osa_real)NAN;
        CHECK(osa_estimator_params_check(&p) == 3, "NaN q_force is group 3");
        osa_estimator_init(&e, &p); /* a NaN covariance model is nobody's twin */
        CHECK(e.twin[0] == 0 && e.twin[1] == 1 && e.twin[2] == 2 && e.twin[4] == 3,
              "twins with a NaN q_force: %d %d %d, %d", e.twin[0], e.twin[1], e.twin[2], e.twin[4]);
        osa_estimator_params_default(&p);
        p.model.mass = OSA_R(-1.0);
        CHECK(osa_estimator_params_check(&p) == 1, "negative mass is group 1");
        osa_estimator_init(&e, &p);
        CHECK(osa_estimator_update(&e, &m, U, OSA_R(0.01), &out) == OSA_EST_STATUS_BAD_PARAMS,
              "bad params flagged");
        CHECK(estimate_finite(&out), "bad params: estimate finite");
    }
}

/* ---------- 5. the covariance's fixed point ---------- */

/* Two estimators on the same inputs, one sent down the full covariance path at
 * every tick for every channel (its steady flags cleared, no twins): every bit of the state,
 * covariance, innovation and S agrees, through the fixed point, a change of dt, landing and a
 * restart; and the fixed point is reached (the reuse is exercised). */
static void test_fixed_point_reuse(void)
{
    osa_estimator_params p;
    osa_estimator fast, full;
    osa_estimate out_fast, out_full;
    rng r;
    int tick, c, i, steady_ticks = 0, first_steady = -1, mismatches = 0;
    osa_estimator_params_default(&p);
    osa_estimator_init(&fast, &p);
    osa_estimator_init(&full, &p);
    rng_seed(&r, 5u);
    /* the default model's twins: x, y, z one covariance model, phi and theta one (I_x = I_y) */
    CHECK(fast.twin[0] == 0 && fast.twin[1] == 0 && fast.twin[2] == 0 && fast.twin[3] == 3 &&
              fast.twin[4] == 3 && fast.twin[5] == 5,
          "twins %d %d %d %d %d %d", fast.twin[0], fast.twin[1], fast.twin[2], fast.twin[3],
          fast.twin[4], fast.twin[5]);
    for (tick = 0; tick < 12000; tick++) {
        osa_measurement m;
        osa_real U[4], *mv = &m.pos[0];
        /* dt changes once, the vehicle lands for a while, a reset restarts it */
        osa_real dt = tick < 6000 ? OSA_R(0.01) : OSA_R(0.002);
        int landed = tick >= 8000 && tick < 8500;
        for (i = 0; i < 12; i++) mv[i] = (osa_real)(0.1 * rng_normal(&r));
        m.pos[2] += OSA_R(4.0);
        m.euler[2] += OSA_R(3.1); /* yaw near pi: the wrap on both paths */
        U[0] = (osa_real)(6.4 + 0.3 * rng_normal(&r));
        for (i = 1; i < 4; i++) U[i] = (osa_real)(0.01 * rng_normal(&r));
        if (tick == 10000) {
            osa_estimator_reset(&fast, &m);
            osa_estimator_reset(&full, &m);
        }
        osa_estimator_set_landed(&fast, landed);
        osa_estimator_set_landed(&full, landed);
        for (c = 0; c < OSA_N_CHANNELS; c++) {
            full.steady[c] = 0;
            full.twin[c] = c;
        }
        for (c = 0; c < OSA_N_CHANNELS; c++) steady_ticks += fast.steady[c];
        if (first_steady < 0 && fast.steady[OSA_CH_Z]) first_steady = tick;
        osa_estimator_update(&fast, &m, U, dt, &out_fast);
        osa_estimator_update(&full, &m, U, dt, &out_full);
        mismatches += memcmp(&out_fast.state, &out_full.state, sizeof out_fast.state) != 0;
        for (c = 0; c < OSA_N_CHANNELS; c++)
            mismatches +=
                memcmp(fast.ch[c].x, full.ch[c].x, sizeof fast.ch[c].x) != 0 ||
                memcmp(fast.ch[c].P, full.ch[c].P, sizeof fast.ch[c].P) != 0 ||
                memcmp(fast.ch[c].innov, full.ch[c].innov, sizeof fast.ch[c].innov) != 0 ||
                memcmp(fast.ch[c].S, full.ch[c].S, sizeof fast.ch[c].S) != 0;
    }
    printf("  fixed point of z's covariance from tick %d; %d channel-ticks reused the gain\n",
           first_steady, steady_ticks);
    CHECK(mismatches == 0, "%d channel-ticks differ between the reuse and the full path",
          mismatches);
    CHECK(first_steady > 0 && first_steady < 6000, "the covariance reached its fixed point");
    CHECK(steady_ticks > 6 * 4000, "the gain was reused (%d channel-ticks)", steady_ticks);
}

static const check_case cases[] = {
    CASE(test_consistency),
    CASE(test_model_against_plant),
    CASE(test_payload_force),
    CASE(test_yaw_wrap),
    CASE(test_landed),
    CASE(test_robust),
    CASE(test_fixed_point_reuse),
};

int main(void) { return check_run("test_core_estimator", cases, CHECK_NCASES(cases)); }
