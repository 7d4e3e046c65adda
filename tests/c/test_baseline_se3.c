/* Geometric SE(3) baseline (Lee et al. 2010): default gains valid, hover from 0.77 m off settles
 * in both plants, NaN/inf/huge inputs never give a NaN or out-of-box U, bad
 * params give the safe command. */
#include "osampc/se3.h"
#include "test_baseline_common.h"

#define NT 2000

static double rows[NT * OSA_L_NCOLS];

int main(void) {
    osa_se3_params p;
    static osa_se3_controller c;
    const double spt[1] = { 0.0 }, spv[4] = { 0.0, 0.0, 2.0, 0.3 };
    int kind, trial, k;

    osa_se3_params_default(&p);
    CHECK(osa_se3_params_check(&p) == 0, "defaults valid");
    CHECK_NEAR(p.kR[0], 200.0, 1e-3, "k_R = 2 / h^2");
    CHECK_NEAR(p.kW[2], 20.0, 1e-4, "k_W = 2 / h");
    CHECK_NEAR(p.kx[2], 8.0, 1e-5, "k_x,z = 2 / h_z^2");
    CHECK_NEAR(p.kv[0], 2.0, 1e-5, "k_v,xy = 2 / h_p");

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
        cfg.n_setpoints = 1; cfg.setpoint_time = spt; cfg.setpoint_value = spv;
        osa_se3_init(&c, &p);
        CHECK(osa_sim_init(&s, &cfg, 1, &v, NULL, st, u, rng, 1) == 0, "init");
        {
            osa_real pos[3] = { 0.5, -0.3, 1.5 };
            osa_se3_reset(&c, pos, 0);
        }
        osa_sim_set_controller(&s, osa_se3_sim_control, &c);
        CHECK(osa_sim_run(&s, NT, rows) == 0, "run");
        last = rows + (size_t)(NT - 1) * OSA_L_NCOLS;
        CHECK_NEAR(last[OSA_L_X], 0.0, 0.01, "x settles");
        CHECK_NEAR(last[OSA_L_Y], 0.0, 0.01, "y settles");
        CHECK_NEAR(last[OSA_L_Z], 2.0, 0.01, "z settles");
        CHECK_NEAR(last[OSA_L_PSI], 0.3, 0.01, "yaw settles");
    }

    osa_se3_init(&c, &p);
    for (trial = 0; trial < 20000; trial++) {
        osa_measurement m;
        osa_setpoint sp;
        osa_output out;
        osa_real dt = trial % 13 == 0 ? bt_value() : (osa_real)0.01;
        for (k = 0; k < 3; k++) {
            m.pos[k] = bt_value(); m.vel[k] = bt_value(); m.euler[k] = bt_value();
            m.euler_rate[k] = bt_value(); sp.pos[k] = bt_value();
        }
        sp.yaw = bt_value();
        osa_se3_update(&c, &m, &sp, dt, &out);
        for (k = 0; k < 4; k++)
            CHECK(isfinite(out.U[k]) && out.U[k] >= p.U_min[k] && out.U[k] <= p.U_max[k],
                  "trial %d U[%d] = %g", trial, k, (double)out.U[k]);
    }
    {
        osa_se3_params bad = p;
        osa_measurement m;
        osa_setpoint sp;
        osa_output out;
        memset(&m, 0, sizeof m); memset(&sp, 0, sizeof sp);
        bad.kx[0] = (osa_real)NAN;
        osa_se3_init(&c, &bad);
        CHECK(osa_se3_update(&c, &m, &sp, (osa_real)0.01, &out) == OSA_STATUS_BAD_PARAMS, "bad params");
        for (k = 0; k < 4; k++) CHECK(out.U[k] == 0, "safe command");
    }
    return check_summary("test_baseline_se3");
}
