/* The per-run accumulators (run_metrics.h) on synthetic signals with known
 * answers: a constant error, a held command at its bound, an exponential
 * recovery after a drop, a landing after take-off. */
#include <string.h>
#include "check.h"
#include "osampc/run_metrics.h"

#define DT 0.01

static osa_run_metrics_settings settings(void)
{
    osa_run_metrics_settings s;
    int k;
    for (k = 0; k < 4; k++) {
        s.U_min[k] = -3.0;
        s.U_max[k] = 3.0;
    }
    s.U_min[0] = 0.0;
    s.U_max[0] = 15.0;
    s.recovery_window = 10.0;
    s.recovery_band = 0.02;
    s.rotor_tolerance = 1e-6;
    s.takeoff_height = 0.1;
    return s;
}

/* setpoints: z = 4 from t = 0, z = 1 from t = 20 (ends the drop window at 20 s < 15 + 10) */
static const double sp_t[2] = { 0.0, 20.0 };
static const double sp_v[8] = { 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 1.0, 0.0 };
static const double release = 15.0;

static void metrics_of_a_synthetic_drop(void)
{
    const double z0 = 0.5, tau = 1.0;
    osa_run_metrics_settings s = settings();
    osa_run_metrics m;
    double v[OSA_RM_COUNT];
    long k, n = 2500; /* 25 s */
    long last_outside = -1, first_window = -1, window_end = -1;

    CHECK(osa_run_metrics_init(&m, &s, 2, sp_t, sp_v, 6.0, release, 300.0) == 0, "init");
    for (k = 0; k < n; k++) {
        const double t = (double)k * DT;
        double pos[3] = { 0.1, -0.2, 4.0 }, euler[3] = { 0.0, 0.0, 0.05 },
               U[4] = { 15.0, 0.0, 0.0, 0.0 };
        osa_output out;
        memset(&out, 0, sizeof out);
        out.ref_pos[2] = (osa_real)4.0;
        if (t >= release - 1e-9) pos[2] = 4.0 - z0 * exp(-(t - release) / tau);
        if (k < 50) pos[2] = 0.0;    /* on the ground before take-off */
        if (k >= 2400) pos[2] = 0.0; /* landed in the last second */
        if (k % 2) U[0] = 7.0;       /* at U1_max every other tick */
        osa_run_metrics_tick(&m, t, DT, pos, euler, &out, U, k % 4 == 0 ? 1.0 : 0.0);
        if (t >= release - 1e-9 && t < 20.0 - 1e-9) {
            if (first_window < 0) first_window = k;
            window_end = k;
            if (fabs(pos[2] - 4.0) > 0.02 * 4.0) last_outside = k;
        }
    }
    osa_run_metrics_values(&m, v);
    CHECK_NEAR(v[OSA_RM_RMSE_X], 0.1, 1e-14, "constant x error");
    CHECK_NEAR(v[OSA_RM_RMSE_PSI], 0.05, 1e-14, "constant psi error");
    CHECK_NEAR(v[OSA_RM_MAX_Y], 0.2, 1e-15, "max |y error|");
    CHECK_NEAR(v[OSA_RM_RELEASE_ERROR], -z0, 1e-12, "z - z_target at the release tick");
    CHECK_NEAR(v[OSA_RM_DROP_DEV], z0, 1e-12, "largest deviation after the drop");
    /* |z - 4| = 0.5 exp(-tau) <= 0.08 from tau = ln(6.25): the first tick after the last outside */
    CHECK(last_outside > first_window && last_outside < window_end, "recovers inside the window");
    CHECK_NEAR(v[OSA_RM_RECOVERY_S], (double)(last_outside + 1) * DT - release, 1e-12, "recovery");
    CHECK(v[OSA_RM_RECOVERY_S] >= log(6.25) && v[OSA_RM_RECOVERY_S] < log(6.25) + DT,
          "recovery %.4f vs ln 6.25 = %.4f", v[OSA_RM_RECOVERY_S], log(6.25));
    CHECK_NEAR(v[OSA_RM_EFFORT_U1], (1250.0 * 225.0 + 1250.0 * 49.0) * DT, 1e-8, "integral U1^2");
    CHECK_NEAR(v[OSA_RM_AT_BOUND_U1], 0.5, 1e-15, "U1 at its bound half the ticks");
    CHECK_NEAR(v[OSA_RM_AT_BOUND_U2], 0.0, 0.0, "U2 = 0 never at a bound");
    CHECK_NEAR(v[OSA_RM_AT_BOUND_ANY], 0.5, 1e-15, "some U at a bound");
    CHECK_NEAR(v[OSA_RM_ROTOR_VIOL], 0.25, 1e-15, "rotor excess above 3e-4 rad/s every 4th tick");
    CHECK_NEAR(v[OSA_RM_MAX_ROTOR_EXCESS], 1.0, 0.0, "max rotor excess");
    CHECK_NEAR(v[OSA_RM_MIN_ALTITUDE], 0.0, 0.0, "min altitude");
    CHECK_NEAR(v[OSA_RM_GROUND_TICKS], 150.0, 0.0, "ticks on the ground");
    CHECK_NEAR(v[OSA_RM_GROUND_AFTER_TAKEOFF], 100.0, 0.0, "ticks on the ground after take-off");
    CHECK_NEAR(v[OSA_RM_TICKS], (double)n, 0.0, "ticks");
    CHECK_NEAR(v[OSA_RM_NON_FINITE], 0.0, 0.0, "finite");
}

/* no payload: nothing about a release */
static void no_payload_and_a_nan_state(void)
{
    osa_run_metrics_settings s = settings();
    osa_run_metrics m;
    double v[OSA_RM_COUNT];
    long k;
    CHECK(osa_run_metrics_init(&m, &s, 2, sp_t, sp_v, 0.0, release, 300.0) == 0, "init");
    {
        double pos[3] = { 0.0, 0.0, 4.0 }, euler[3] = { 0.0, 0.0, 0.0 },
               U[4] = { 6.0, 0.0, 0.0, 0.0 };
        osa_output out;
        memset(&out, 0, sizeof out);
        for (k = 0; k < 2000; k++)
            osa_run_metrics_tick(&m, (double)k * DT, DT, pos, euler, &out, U, 0.0);
        pos[2] = NAN;
        osa_run_metrics_tick(&m, 20.0, DT, pos, euler, &out, U, 0.0);
    }
    osa_run_metrics_values(&m, v);
    CHECK(isnan(v[OSA_RM_RELEASE_ERROR]) && isnan(v[OSA_RM_DROP_DEV]) &&
              isnan(v[OSA_RM_RECOVERY_S]),
          "no payload, no release metrics");
    CHECK_NEAR(v[OSA_RM_NON_FINITE], 1.0, 0.0, "a NaN state is flagged");
    CHECK(osa_run_metrics_init(0, &s, 2, sp_t, sp_v, 0.0, release, 300.0) == -1, "NULL");
    CHECK(strcmp(osa_run_metrics_name(OSA_RM_RECOVERY_S), "recovery_s") == 0, "names");
    CHECK(osa_run_metrics_name(OSA_RM_COUNT) == 0, "no name past the end");
}

static const check_case cases[] = {
    CASE(metrics_of_a_synthetic_drop),
    CASE(no_payload_and_a_nan_state),
};

int main(void) { return check_run("test_sim_run_metrics", cases, CHECK_NCASES(cases)); }
