/* No silent NaN: a vehicle whose state becomes non-finite or leaves the
 * envelope of sim.h is stopped at the tick it happened, with the reason and
 * the time; its rows stay finite; the other vehicles of the batch fly on
 * exactly as they fly alone. Without a fault buffer the run refuses. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define NT 200
#define NV 4

/* Vehicle 0 hovers (loaded hover thrust, level); vehicle 1 is commanded NaN at
 * tick 50, vehicle 2 a thrust of 1e6 N at tick 80, vehicle 3 a roll "force" of
 * 1e4 N at tick 120. */
static unsigned commands(void *ctx, size_t i, const osa_measurement *m, const osa_setpoint *sp,
                         osa_real dt, osa_output *out)
{
    long *tick = ctx;
    (void)m;
    (void)sp;
    (void)dt;
    out->U[0] = (osa_real)(0.65 * 9.81);
    out->U[1] = out->U[2] = out->U[3] = 0;
    if (i == 1 && tick[i] >= 50) out->U[0] = (osa_real)NAN;
    if (i == 2 && tick[i] >= 80) out->U[0] = (osa_real)1e6;
    if (i == 3 && tick[i] >= 120) out->U[1] = (osa_real)1e4;
    tick[i]++;
    return 0;
}

static double rows[NT * NV * OSA_L_NCOLS], alone[NT * OSA_L_NCOLS];

static int run(osa_plant_kind plant, size_t n, double *log, osa_sim_fault *faults)
{
    static const double spt[1] = { 0.0 }, spv[4] = { 0.0, 0.0, 1.0, 0.0 };
    static osa_sim_vehicle v[NV];
    static double state[OSA_SIM_NSTATE * NV], u[4 * NV];
    static uint64_t rng[4 * NV];
    long tick[NV] = { 0 };
    osa_sim s;
    osa_sim_config c;
    size_t i;
    int rc;
    for (i = 0; i < NV; i++) {
        os4_vehicle(&v[i], 0.0, 1e9);
        v[i].initial_pos[2] = 1.0;
    }
    memset(&c, 0, sizeof c);
    c.plant = plant;
    c.dt_plant = 1e-3;
    c.plant_steps_per_tick = 10;
    c.n_setpoints = 1;
    c.setpoint_time = spt;
    c.setpoint_value = spv;
    if (osa_sim_init(&s, &c, n, v, NULL, state, u, rng, 3)) return -100;
    osa_sim_set_controller(&s, commands, tick);
    if (faults && osa_sim_set_fault_buffer(&s, faults)) return -101;
    rc = osa_sim_run(&s, NT, log);
    return rc;
}

static void stopped_vehicles_and_the_others(osa_plant_kind plant)
{
    {
        osa_sim_fault faults[NV];
        size_t k;
        int finite = 1;
        CHECK(run(plant, NV, rows, NULL) == OSA_SIM_E_FAULT, "no fault buffer: the run refuses");
        CHECK(run(plant, NV, rows, faults) == 0, "run with the fault buffer");
        CHECK(run(plant, 1, alone, NULL) == 0, "vehicle 0 alone");
        CHECK(faults[0].kind == OSA_SIM_FAULT_NONE, "vehicle 0 flies on");
        CHECK(faults[1].kind == OSA_SIM_FAULT_COMMAND, "NaN command: kind %d", faults[1].kind);
        CHECK_NEAR(faults[1].time, 0.50, 1e-12, "NaN command: stopped at tick 50");
        CHECK(faults[2].kind == OSA_SIM_FAULT_SPEED, "1e6 N: kind %d", faults[2].kind);
        CHECK_NEAR(faults[2].time, 0.81, 1e-12, "1e6 N: stopped at the end of tick 80");
        CHECK(faults[3].kind == OSA_SIM_FAULT_RATE, "1e4 N roll: kind %d", faults[3].kind);
        CHECK_NEAR(faults[3].time, 1.21, 1e-12, "1e4 N roll: stopped at the end of tick 120");
        for (k = 0; k < (size_t)NT * NV * OSA_L_NCOLS; k++)
            if (!isfinite(rows[k])) finite = 0;
        CHECK(finite, "every logged value is finite");
        for (k = 0; k < NT; k++)
            CHECK(memcmp(rows + k * NV * OSA_L_NCOLS, alone + k * OSA_L_NCOLS,
                         OSA_L_NCOLS * sizeof(double)) == 0,
                  "vehicle 0's row %zu equals its run alone", k);
        /* the stopped vehicle stays where it was at the start of the faulty tick */
        CHECK(rows[(60 * NV + 1) * OSA_L_NCOLS + OSA_L_Z] ==
                  rows[(50 * NV + 1) * OSA_L_NCOLS + OSA_L_Z],
              "vehicle 1 frozen");
    }
}

static void paper_plant(void) { stopped_vehicles_and_the_others(OSA_PLANT_PAPER); }
static void rigid_plant(void) { stopped_vehicles_and_the_others(OSA_PLANT_RIGID); }

static const check_case cases[] = { CASE(paper_plant), CASE(rigid_plant) };

int main(void) { return check_run("test_sim_faults", cases, CHECK_NCASES(cases)); }
