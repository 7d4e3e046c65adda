/* Shared by test_baseline_pid.c and test_baseline_se3.c: the checks both
 * baselines pass, each run through the baseline's osa_sim_control_fn (which
 * calls its update() on ctx): hover in the simulator (both plants), a
 * NaN/overflow fuzz of update(), and the safe command on bad parameters. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define BT_NT 2000

static double bt_rows[BT_NT * OSA_L_NCOLS];
static const osa_real bt_start[3] = { 0.5, -0.3, 1.5 };

static void bt_os4(osa_sim_vehicle *v)
{
    os4_vehicle(v, 0.0, 600.0);
    v->initial_pos[0] = 0.5;
    v->initial_pos[1] = -0.3;
    v->initial_pos[2] = 1.5;
}

static unsigned long long bt_state = 0x243F6A8885A308D3ULL;
static double bt_uniform(void)
{
    bt_state = bt_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(bt_state >> 11) / 9007199254740992.0;
}
static osa_real bt_value(void)
{
    double u = bt_uniform();
    if (u < 0.05) return (osa_real)NAN;
    if (u < 0.08) return (osa_real)INFINITY;
    if (u < 0.11) return (osa_real)-INFINITY;
    if (u < 0.14) return (osa_real)1e30;
    if (u < 0.17) return (osa_real)-1e30;
    return (osa_real)(6.0 * (bt_uniform() - 0.5));
}

/* Hover from 0.77 m off (bt_start) to (0, 0, 2), yaw 0.3, settles in both
 * plants. start(ctx, pos) initialises the controller in ctx with its default
 * parameters and resets it at pos, yaw 0. */
static void bt_hover(osa_sim_control_fn control, void *ctx,
                     void (*start)(void *ctx, const osa_real pos[3]))
{
    const double spt[1] = { 0.0 }, spv[4] = { 0.0, 0.0, 2.0, 0.3 };
    int kind;
    for (kind = 0; kind <= 1; kind++) {
        osa_sim_vehicle v;
        osa_sim_config cfg;
        osa_sim s;
        double st[OSA_SIM_NSTATE], u[4];
        uint64_t rng[4];
        const double *last;
        bt_os4(&v);
        memset(&cfg, 0, sizeof cfg);
        cfg.plant = (osa_plant_kind)kind;
        cfg.dt_plant = kind ? 1e-3 : 1e-2;
        cfg.plant_steps_per_tick = kind ? 10 : 1;
        cfg.n_setpoints = 1;
        cfg.setpoint_time = spt;
        cfg.setpoint_value = spv;
        CHECK(osa_sim_init(&s, &cfg, 1, &v, NULL, st, u, rng, 1) == 0, "init");
        start(ctx, bt_start);
        osa_sim_set_controller(&s, control, ctx);
        CHECK(osa_sim_run(&s, BT_NT, bt_rows) == 0, "run");
        last = bt_rows + (size_t)(BT_NT - 1) * OSA_L_NCOLS;
        CHECK_NEAR(last[OSA_L_X], 0.0, 0.01, "x settles");
        CHECK_NEAR(last[OSA_L_Y], 0.0, 0.01, "y settles");
        CHECK_NEAR(last[OSA_L_Z], 2.0, 0.01, "z settles");
        CHECK_NEAR(last[OSA_L_PSI], 0.3, 0.01, "yaw settles");
    }
}

/* 20000 updates of the controller in ctx on NaN/inf/huge or random inputs
 * (and dt): U is always finite and within [U_min, U_max]. */
static void bt_fuzz(osa_sim_control_fn control, void *ctx, const osa_real U_min[4],
                    const osa_real U_max[4])
{
    int trial, k;
    for (trial = 0; trial < 20000; trial++) {
        osa_measurement m;
        osa_setpoint sp;
        osa_output out;
        osa_real dt = trial % 13 == 0 ? bt_value() : (osa_real)0.01;
        for (k = 0; k < 3; k++) {
            m.pos[k] = bt_value();
            m.vel[k] = bt_value();
            m.euler[k] = bt_value();
            m.euler_rate[k] = bt_value();
            sp.pos[k] = bt_value();
        }
        sp.yaw = bt_value();
        control(ctx, 0, &m, &sp, dt, &out);
        for (k = 0; k < 4; k++)
            CHECK(isfinite(out.U[k]) && out.U[k] >= U_min[k] && out.U[k] <= U_max[k],
                  "trial %d U[%d] = %g", trial, k, (double)out.U[k]);
    }
}

/* The controller in ctx, initialised with bad parameters, reports them and
 * gives the safe (zero) command. */
static void bt_bad_params(osa_sim_control_fn control, void *ctx)
{
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    int k;
    memset(&m, 0, sizeof m);
    memset(&sp, 0, sizeof sp);
    CHECK(control(ctx, 0, &m, &sp, (osa_real)0.01, &out) == OSA_STATUS_BAD_PARAMS, "bad params");
    for (k = 0; k < 4; k++) CHECK(out.U[k] == 0, "safe command");
}
