/* Noise streams and the N-vehicle loop: same seed -> bit-identical noise and
 * logs (also when a run is split in two calls); a different vehicle index or
 * seed -> a different stream; the normals have mean 0 and variance 1; the
 * log holds the true state; osa_sim_init rejects invalid arguments. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define NV 3
#define NT 300

static void os4(osa_sim_vehicle *v) { os4_vehicle(v, 0.02, 400.0); }

static const double sp_t[2] = { 0.0, 1.0 };
static const double sp_v[8] = { 0, 0, 1, 0, 0.5, -0.5, 1.5, 0.2 };

static void config(osa_sim_config *c, osa_plant_kind kind, double sigma)
{
    int k;
    memset(c, 0, sizeof *c);
    c->plant = kind;
    c->ground = 1;
    c->dt_plant = kind == OSA_PLANT_RIGID ? 1e-3 : 1e-2;
    c->plant_steps_per_tick = kind == OSA_PLANT_RIGID ? 10 : 1;
    c->wind = OSA_WIND_PAPER;
    for (k = 0; k < 12; k++) c->noise_sigma[k] = sigma;
    c->n_setpoints = 2;
    c->setpoint_time = sp_t;
    c->setpoint_value = sp_v;
}

typedef struct {
    osa_sim s;
    osa_controller ctrl[NV];
    double state[OSA_SIM_NSTATE * NV], u[4 * NV];
    uint64_t rng[4 * NV];
} world;

static int make(world *w, const osa_sim_config *c, const osa_sim_vehicle *veh, uint64_t seed)
{
    osa_params p;
    int i;
    osa_params_default(&p);
    for (i = 0; i < NV; i++) osa_init(&w->ctrl[i], &p);
    return osa_sim_init(&w->s, c, NV, veh, w->ctrl, w->state, w->u, w->rng, seed);
}

static double logA[NT * NV * OSA_L_NCOLS], logB[NT * NV * OSA_L_NCOLS];

static world A, B;

/* The vehicles of the seeded runs: NV at x = 0.1 i, yaw 0.1. */
static void fleet(osa_sim_vehicle veh[NV])
{
    int i;
    for (i = 0; i < NV; i++) {
        os4(&veh[i]);
        veh[i].initial_pos[0] = 0.1 * i;
        veh[i].initial_yaw = 0.1;
    }
}

static void rng_streams_are_distinct(void)
{
    int k;
    /* raw streams */
    {
        uint64_t s1[4], s2[4], s3[4], s4[4];
        int same12 = 1;
        osa_sim_rng_seed(s1, 42, 0);
        osa_sim_rng_seed(s2, 42, 0);
        for (k = 0; k < 1000; k++)
            if (osa_sim_rng_next(s1) != osa_sim_rng_next(s2)) same12 = 0;
        CHECK(same12, "same seed, different streams");
        osa_sim_rng_seed(s1, 42, 0);
        osa_sim_rng_seed(s3, 42, 1);
        osa_sim_rng_seed(s4, 43, 0);
        {
            int eq13 = 0, eq14 = 0;
            for (k = 0; k < 1000; k++) {
                uint64_t a = osa_sim_rng_next(s1);
                if (a == osa_sim_rng_next(s3)) eq13++;
                if (a == osa_sim_rng_next(s4)) eq14++;
            }
            CHECK(eq13 == 0, "vehicle 0 and 1 streams share %d words", eq13);
            CHECK(eq14 == 0, "seed 42 and 43 streams share %d words", eq14);
        }
    }
}

static void normal_statistics(void)
{
    int k;
    /* normal statistics: 2e5 samples, mean within 5 sigma of 0, variance of 1 */
    {
        uint64_t st[4];
        double sum = 0, sum2 = 0, sum4 = 0, z[2];
        long n = 200000, j;
        osa_sim_rng_seed(st, 7, 3);
        for (j = 0; j < n / 2; j++) {
            osa_sim_rng_normal2(st, z);
            for (k = 0; k < 2; k++) {
                sum += z[k];
                sum2 += z[k] * z[k];
                sum4 += z[k] * z[k] * z[k] * z[k];
            }
        }
        CHECK(fabs(sum / n) < 5.0 / sqrt((double)n), "normal mean %g", sum / n);
        CHECK(fabs(sum2 / n - 1.0) < 5.0 * sqrt(2.0 / n), "normal variance %g", sum2 / n);
        CHECK(fabs(sum4 / n - 3.0) < 0.1, "normal 4th moment %g", sum4 / n);
    }
}

/* Same seed, same log (also in two halves); the log holds the true state;
 * vehicles get their own noise; another seed another run. */
static void seeded_runs(osa_plant_kind kind)
{
    osa_sim_vehicle veh[NV];
    osa_sim_config c;
    int i, k;
    const char *name = kind ? "rigid" : "paper";
    fleet(veh);
    config(&c, (osa_plant_kind)kind, 0.1);
    CHECK(make(&A, &c, veh, 1234) == 0, "init");
    CHECK(make(&B, &c, veh, 1234) == 0, "init");
    CHECK(osa_sim_run(&A.s, NT, logA) == 0, "run");
    CHECK(osa_sim_run(&B.s, NT / 2, logB) == 0, "run");
    CHECK(osa_sim_run(&B.s, NT - NT / 2, logB + (size_t)(NT / 2) * NV * OSA_L_NCOLS) == 0, "run");
    CHECK(memcmp(logA, logB, sizeof logA) == 0, "%s: same seed, different logs", name);
    CHECK(memcmp(A.state, B.state, sizeof A.state) == 0, "%s: same seed, different states", name);
    CHECK(A.s.tick == NT && A.s.t == NT * (c.plant_steps_per_tick * c.dt_plant), "%s: tick/t",
          name);
    /* the log holds the true state at each tick: the first row is the initial state */
    for (i = 0; i < NV; i++) {
        const double *row = logA + (size_t)i * OSA_L_NCOLS;
        CHECK(row[OSA_L_T] == 0.0 && row[OSA_L_X] == 0.1 * i && row[OSA_L_Z] == 0.0 &&
                  row[OSA_L_VZ] == 0.0 && row[OSA_L_PHI_DOT] == 0.0 &&
                  fabs(row[OSA_L_PSI] - 0.1) < 1e-15,
              "%s: first log row is not the true initial state", name);
        CHECK(row[OSA_L_FX] == 0.5 + 0.0 && row[OSA_L_FZ] == 2.0, "%s: wind logged", name);
    }
    {
        /* the row of tick k+1 equals the state after tick k (x of vehicle 2) */
        const double *last = logA + ((size_t)(NT - 1) * NV + 2) * OSA_L_NCOLS;
        CHECK(last[OSA_L_T] == (NT - 1) * (c.plant_steps_per_tick * c.dt_plant), "%s: log t", name);
        CHECK(isfinite(last[OSA_L_Z]) && isfinite(last[OSA_L_U1]), "%s: finite", name);
    }
    /* vehicles 0 and 1 at the same spot would still differ through noise */
    {
        double diff = 0.0;
        static world C;
        osa_sim_vehicle same[NV];
        for (i = 0; i < NV; i++) {
            same[i] = veh[0];
        }
        CHECK(make(&C, &c, same, 1234) == 0, "init");
        CHECK(osa_sim_run(&C.s, NT, logB) == 0, "run");
        for (k = 0; k < OSA_L_NCOLS; k++)
            diff += fabs(logB[((size_t)(NT - 1) * NV + 0) * OSA_L_NCOLS + k] -
                         logB[((size_t)(NT - 1) * NV + 1) * OSA_L_NCOLS + k]);
        CHECK(diff > 0.0, "%s: vehicles 0 and 1 got the same noise", name);
        /* and with sigma = 0 they are identical */
        config(&c, (osa_plant_kind)kind, 0.0);
        CHECK(make(&C, &c, same, 1234) == 0, "init");
        CHECK(osa_sim_run(&C.s, NT, logB) == 0, "run");
        diff = 0.0;
        for (k = 0; k < OSA_L_NCOLS; k++)
            diff += fabs(logB[((size_t)(NT - 1) * NV + 0) * OSA_L_NCOLS + k] -
                         logB[((size_t)(NT - 1) * NV + 1) * OSA_L_NCOLS + k]);
        CHECK(diff == 0.0, "%s: identical noise-free vehicles differ", name);
        /* a different seed gives a different run */
        config(&c, (osa_plant_kind)kind, 0.1);
        CHECK(make(&C, &c, veh, 999) == 0, "init");
        CHECK(osa_sim_run(&C.s, NT, logB) == 0, "run");
        CHECK(memcmp(logA, logB, sizeof logA) != 0, "%s: different seed, same log", name);
    }
}

static void paper_seeded_runs(void) { seeded_runs(OSA_PLANT_PAPER); }
static void rigid_seeded_runs(void) { seeded_runs(OSA_PLANT_RIGID); }

static void argument_validation(void)
{
    osa_sim_vehicle veh[NV];
    osa_sim_config c;
    fleet(veh);
    /* argument validation */
    {
        double bad_t[2] = { 1.0, 0.5 };
        osa_sim_config b;
        osa_sim_vehicle bv[NV];
        int k;
        config(&c, OSA_PLANT_RIGID, 0.0);
        CHECK(osa_sim_init(&A.s, &c, 0, veh, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_N,
              "n = 0");
        CHECK(osa_sim_init(&A.s, &c, NV, veh, A.ctrl, NULL, A.u, A.rng, 1) == OSA_SIM_E_NULL,
              "NULL");
        b = c;
        b.dt_plant = 0.0;
        CHECK(osa_sim_init(&A.s, &b, NV, veh, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_DT,
              "dt");
        b = c;
        b.plant_steps_per_tick = 0;
        CHECK(osa_sim_init(&A.s, &b, NV, veh, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_STEPS,
              "steps");
        b = c;
        b.setpoint_time = bad_t;
        CHECK(osa_sim_init(&A.s, &b, NV, veh, A.ctrl, A.state, A.u, A.rng, 1) ==
                  OSA_SIM_E_SETPOINTS,
              "sorted");
        b = c;
        b.n_setpoints = 0;
        CHECK(osa_sim_init(&A.s, &b, NV, veh, A.ctrl, A.state, A.u, A.rng, 1) ==
                  OSA_SIM_E_SETPOINTS,
              "n_sp");
        b = c;
        b.noise_sigma[3] = -1.0;
        CHECK(osa_sim_init(&A.s, &b, NV, veh, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_CONFIG,
              "sigma");
        memcpy(bv, veh, sizeof bv);
        bv[2].mass = 0.0;
        CHECK(osa_sim_init(&A.s, &c, NV, bv, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_VEHICLE,
              "mass");
        memcpy(bv, veh, sizeof bv); /* all four CCW: no yaw authority, singular mixer */
        for (k = 0; k < 4; k++) bv[1].rotor[k].spin = 1;
        CHECK(osa_sim_init(&A.s, &c, NV, bv, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_VEHICLE,
              "rotor table");
        memcpy(bv, veh, sizeof bv);
        bv[0].gravity = -9.81;
        CHECK(osa_sim_init(&A.s, &c, NV, bv, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_VEHICLE,
              "gravity");
        memcpy(bv, veh, sizeof bv);
        bv[1].omega_max = 0.0;
        CHECK(osa_sim_init(&A.s, &c, NV, bv, A.ctrl, A.state, A.u, A.rng, 1) == OSA_SIM_E_VEHICLE,
              "omega_max");
        CHECK(osa_sim_init(&A.s, &c, NV, veh, A.ctrl, A.state, A.u, A.rng, 1) == 0, "valid");
        CHECK(osa_sim_run(&A.s, -1, NULL) == OSA_SIM_E_TICKS, "n_ticks < 0");
        CHECK(osa_sim_run(&A.s, 0, NULL) == 0, "n_ticks = 0");
    }
}

static const check_case cases[] = {
    CASE(rng_streams_are_distinct), CASE(normal_statistics),   CASE(paper_seeded_runs),
    CASE(rigid_seeded_runs),        CASE(argument_validation),
};

int main(void) { return check_run("test_sim_noise", cases, CHECK_NCASES(cases)); }
