/* The per-run accumulators (run_metrics.h) on synthetic signals with known
 * answers: a constant error, a held command at its bound, an exponential
 * recovery after a drop, a landing after take-off. */
#include <string.h>
#include "check.h"
#include "osampc/osa.h"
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

/* One tick of lane 0 of block m. */
static void one_tick(osa_run_metrics *m, double t, const double pos[3], const double euler[3],
                     const osa_output *out, const double U[4], double rotor_excess)
{
    osa_run_metrics_sample x;
    int k;
    memset(&x, 0, sizeof x);
    for (k = 0; k < 3; k++) {
        x.pos[k][0] = pos[k];
        x.euler[k][0] = euler[k];
        x.ref_pos[k][0] = (double)out->ref_pos[k];
        x.ref_euler[k][0] = (double)out->ref_euler[k];
    }
    for (k = 0; k < 4; k++) x.U[k][0] = U[k];
    x.rotor_excess[0] = rotor_excess;
    osa_run_metrics_tick(m, &x, NULL, 0, 1, t, DT);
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

    CHECK(osa_run_metrics_init(&m, 0, &s, 2, sp_t, sp_v, 6.0, release, 300.0) == 0, "init");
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
        one_tick(&m, t, pos, euler, &out, U, k % 4 == 0 ? 1.0 : 0.0);
        if (t >= release - 1e-9 && t < 20.0 - 1e-9) {
            if (first_window < 0) first_window = k;
            window_end = k;
            if (fabs(pos[2] - 4.0) > 0.02 * 4.0) last_outside = k;
        }
    }
    osa_run_metrics_values(&m, 0, v);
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
    CHECK(osa_run_metrics_init(&m, 0, &s, 2, sp_t, sp_v, 0.0, release, 300.0) == 0, "init");
    {
        double pos[3] = { 0.0, 0.0, 4.0 }, euler[3] = { 0.0, 0.0, 0.0 },
               U[4] = { 6.0, 0.0, 0.0, 0.0 };
        osa_output out;
        memset(&out, 0, sizeof out);
        for (k = 0; k < 2000; k++) one_tick(&m, (double)k * DT, pos, euler, &out, U, 0.0);
        pos[2] = NAN;
        one_tick(&m, 20.0, pos, euler, &out, U, 0.0);
    }
    osa_run_metrics_values(&m, 0, v);
    CHECK(isnan(v[OSA_RM_RELEASE_ERROR]) && isnan(v[OSA_RM_DROP_DEV]) &&
              isnan(v[OSA_RM_RECOVERY_S]),
          "no payload, no release metrics");
    CHECK_NEAR(v[OSA_RM_NON_FINITE], 1.0, 0.0, "a NaN state is flagged");
    CHECK(osa_run_metrics_init(0, 0, &s, 2, sp_t, sp_v, 0.0, release, 300.0) == -1, "NULL");
    CHECK(strcmp(osa_run_metrics_name(OSA_RM_RECOVERY_S), "recovery_s") == 0, "names");
    CHECK(osa_run_metrics_name(OSA_RM_COUNT) == 0, "no name past the end");
    CHECK(strcmp(osa_run_metrics_unit(OSA_RM_RECOVERY_S), "s") == 0, "units");
    CHECK(osa_run_metrics_unit(OSA_RM_COUNT) == 0 && osa_run_metrics_unit(-1) == 0,
          "no unit outside the table");
}

/* A block's lanes are separate runs: each of 8 lanes, fed its own signal (dead every few
 * ticks in its own pattern, with NaN samples then), ends with the values, bit for bit, of
 * the same signal ticked alone in lane 0 of another block. */
static void lanes_are_independent(void)
{
    osa_run_metrics_settings s = settings();
    osa_run_metrics block, alone[OSA_SIM_LANES];
    int l, k;
    long j;
    for (l = 0; l < OSA_SIM_LANES; l++) {
        const double payload = l % 3 ? 6.0 : 0.0, rel = release - 0.37 * l;
        CHECK(osa_run_metrics_init(&block, l, &s, 2, sp_t, sp_v, payload, rel, 300.0) == 0,
              "init lane %d", l);
        CHECK(osa_run_metrics_init(&alone[l], 0, &s, 2, sp_t, sp_v, payload, rel, 300.0) == 0,
              "init alone %d", l);
    }
    for (j = 0; j < 2500; j++) {
        const double t = (double)j * DT;
        osa_run_metrics_sample x, one;
        int live[OSA_SIM_LANES];
        memset(&x, 0, sizeof x);
        for (l = 0; l < OSA_SIM_LANES; l++) {
            const double w = 0.3 + 0.1 * l;
            live[l] = (j + l) % (l + 2) != 0;
            x.pos[0][l] = 0.1 * sin(w * t);
            x.pos[1][l] = -0.05 * l;
            x.pos[2][l] =
                j < 40 + 10 * l ? 0.0 : 4.0 - 0.5 * exp(-fmax(t - release, 0.0)) * cos(w * t);
            x.euler[2][l] = 3.0 * sin(0.01 * l * t); /* leaves (-pi, pi] with the reference */
            x.ref_euler[2][l] = -1.0;
            x.ref_pos[2][l] = 4.0;
            for (k = 0; k < 4; k++) x.U[k][l] = (k == 0 ? 7.0 : 0.5) * (1.0 + sin(w * t + k));
            x.rotor_excess[l] = (j + l) % 5 == 0 ? 0.01 * l : 0.0;
            if (!live[l]) x.pos[2][l] = x.U[0][l] = NAN; /* never read into the sums */
        }
        osa_run_metrics_tick(&block, &x, live, 0, OSA_SIM_LANES, t, DT);
        for (l = 0; l < OSA_SIM_LANES; l++) {
            if (!live[l]) continue;
            memset(&one, 0, sizeof one);
            for (k = 0; k < 3; k++) {
                one.pos[k][0] = x.pos[k][l];
                one.euler[k][0] = x.euler[k][l];
                one.ref_pos[k][0] = x.ref_pos[k][l];
                one.ref_euler[k][0] = x.ref_euler[k][l];
            }
            for (k = 0; k < 4; k++) one.U[k][0] = x.U[k][l];
            one.rotor_excess[0] = x.rotor_excess[l];
            osa_run_metrics_tick(&alone[l], &one, NULL, 0, 1, t, DT);
        }
    }
    for (l = 0; l < OSA_SIM_LANES; l++) {
        double a[OSA_RM_COUNT], b[OSA_RM_COUNT];
        osa_run_metrics_values(&block, l, a);
        osa_run_metrics_values(&alone[l], 0, b);
        CHECK(a[OSA_RM_NON_FINITE] == 0.0, "lane %d: dead lanes' NaN samples not read", l);
        for (k = 0; k < OSA_RM_COUNT; k++)
            CHECK(memcmp(&a[k], &b[k], sizeof a[k]) == 0, "lane %d, %s: %.17g vs %.17g alone", l,
                  osa_run_metrics_name(k), a[k], b[k]);
    }
    CHECK(osa_run_metrics_init(&block, OSA_SIM_LANES, &s, 2, sp_t, sp_v, 0.0, release, 300.0) == -1,
          "a lane past the block");
}

/* rolled_over_at is the first tick with cos(phi) cos(theta) < 0, computed from the angles
 * alone: against libm's cosines on a grid of roll and pitch that leaves (-pi, pi] (the
 * paper plant's angles are not wrapped), with pi/2 and its neighbours (an angle that the wrap
 * brings within rounding of +-pi/2, as 3 pi/2 is, is decided by the wrap); a later
 * roll-over does not move the time, and coming back upright does not clear it. */
static void a_roll_over_is_the_thrust_axis_below_the_horizon(void)
{
    const double half = OSA_PI / 2.0;
    double grid[64], v[OSA_RM_COUNT];
    int n = 0, i, j, k;
    osa_run_metrics_settings s = settings();
    osa_output out;
    memset(&out, 0, sizeof out);
    for (k = -40; k <= 40; k += 3) grid[n++] = 0.25 * k; /* -10 .. 10 rad */
    grid[n++] = half;
    grid[n++] = nextafter(half, 4.0);
    grid[n++] = -nextafter(half, 4.0);
    grid[n++] = OSA_PI;
    grid[n++] = -OSA_PI;
    grid[n++] = 3.0 * half - 1e-9;
    grid[n++] = 3.0 * half + 1e-9;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            osa_run_metrics m;
            const double pos[3] = { 0.0, 0.0, 4.0 }, upright[3] = { 0.0, 0.0, 0.0 };
            const double tilted[3] = { grid[i], grid[j], 0.3 }, U[4] = { 6.0, 0.0, 0.0, 0.0 };
            const int down = cos(grid[i]) * cos(grid[j]) < 0.0;
            CHECK(osa_run_metrics_init(&m, 0, &s, 2, sp_t, sp_v, 0.0, release, 300.0) == 0, "init");
            one_tick(&m, 0.0, pos, upright, &out, U, 0.0);
            one_tick(&m, DT, pos, tilted, &out, U, 0.0);
            one_tick(&m, 2.0 * DT, pos, tilted, &out, U, 0.0);
            one_tick(&m, 3.0 * DT, pos, upright, &out, U, 0.0);
            osa_run_metrics_values(&m, 0, v);
            if (down)
                CHECK(v[OSA_RM_ROLLED_OVER_AT] == DT, "phi %.17g, theta %.17g: rolled over at %g",
                      grid[i], grid[j], v[OSA_RM_ROLLED_OVER_AT]);
            else
                CHECK(isnan(v[OSA_RM_ROLLED_OVER_AT]), "phi %.17g, theta %.17g: upright", grid[i],
                      grid[j]);
        }
}

static const check_case cases[] = {
    CASE(a_roll_over_is_the_thrust_axis_below_the_horizon),
    CASE(lanes_are_independent),
    CASE(metrics_of_a_synthetic_drop),
    CASE(no_payload_and_a_nan_state),
};

int main(void) { return check_run("test_sim_run_metrics", cases, CHECK_NCASES(cases)); }
