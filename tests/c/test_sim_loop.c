/* Closed loop through osa_sim_run with the real controller (model.md §1, §3):
 * a take-off from the ground to 1 m settles in both plants; with the fig6
 * payload (8 N, weight 14.38 N > U1_max 11.8 N) the vehicle stays exactly on
 * the ground (z == 0, never below) until the drop, then climbs; the log's
 * payload column is the weight carried. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define NT 3000 /* 30 s at 100 Hz */

static void os4(osa_sim_vehicle *v) { os4_vehicle(v, 0.02, 600.0); }

static double rows[NT * 2 * OSA_L_NCOLS];

/* Take-off of a light vehicle and of one on the ground under the fig6 payload,
 * on plant kind (0 paper, 1 rigid). */
static void take_off_and_drop(int kind)
{
    const double spt[1] = { 0.0 }, spv[4] = { 0.0, 0.0, 1.0, 0.0 };
    const char *name = kind ? "rigid" : "paper";
    osa_sim_vehicle v[2];
    osa_sim_config c;
    osa_sim s;
    osa_controller ctrl[2];
    osa_params p;
    double st[OSA_SIM_NSTATE * 2], u[8];
    uint64_t rng[8];
    long k;
    int i, sank = 0, left_early = 0, lifted_after = 0;

    os4(&v[0]);
    os4(&v[1]);
    v[1].payload = 8.0;
    v[1].payload_release_time = 8.0;
    memset(&c, 0, sizeof c);
    c.plant = (osa_plant_kind)kind;
    c.ground = 1;
    c.dt_plant = kind ? 1e-3 : 1e-2;
    c.plant_steps_per_tick = kind ? 10 : 1;
    c.wind = OSA_WIND_NONE;
    c.n_setpoints = 1;
    c.setpoint_time = spt;
    c.setpoint_value = spv;
    osa_params_default(&p);
    p.U_max[0] = (osa_real)11.8;
    for (i = 0; i < 2; i++) osa_init(&ctrl[i], &p);
    CHECK(osa_sim_init(&s, &c, 2, v, ctrl, st, u, rng, 5) == 0, "init");
    CHECK(osa_sim_run(&s, NT, rows) == 0, "run");
    for (k = 0; k < NT; k++) {
        const double *r1 = rows + ((size_t)k * 2 + 1) * OSA_L_NCOLS;
        if (r1[OSA_L_Z] < 0.0) sank = 1;
        if (r1[OSA_L_T] <= 8.0 && r1[OSA_L_Z] != 0.0) left_early = 1;
        if (r1[OSA_L_T] > 8.0 && r1[OSA_L_Z] > 0.0) lifted_after = 1;
        CHECK(r1[OSA_L_PAYLOAD] == (r1[OSA_L_T] < 8.0 ? 8.0 : 0.0), "%s: payload column", name);
    }
    CHECK(!sank, "%s: heavy vehicle sank below the ground", name);
    CHECK(!left_early, "%s: heavy vehicle left the ground before the drop", name);
    CHECK(lifted_after, "%s: vehicle did not climb after the drop", name);
    {
        const double *r0 = rows + ((size_t)(NT - 1) * 2 + 0) * OSA_L_NCOLS;
        const double *r1 = rows + ((size_t)(NT - 1) * 2 + 1) * OSA_L_NCOLS;
        printf("%s: z(30 s) = %.4f (light), %.4f (after drop)\n", name, r0[OSA_L_Z], r1[OSA_L_Z]);
        CHECK_NEAR(r0[OSA_L_Z], 1.0, 0.05, "take-off to 1 m");
        CHECK(fabs(r0[OSA_L_X]) < 1e-6 && fabs(r0[OSA_L_Y]) < 1e-6, "%s: no wind, no drift", name);
        CHECK(r1[OSA_L_Z] > 0.5, "%s: climbing after drop", name);
    }
}

static void paper_take_off_and_heavy_drop(void) { take_off_and_drop(0); }
static void rigid_take_off_and_heavy_drop(void) { take_off_and_drop(1); }

static const check_case cases[] = {
    CASE(paper_take_off_and_heavy_drop),
    CASE(rigid_take_off_and_heavy_drop),
};

int main(void) { return check_run("test_sim_loop", cases, CHECK_NCASES(cases)); }
