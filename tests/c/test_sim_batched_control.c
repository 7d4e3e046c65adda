/* The vector path ticks OSA's controllers as osa_blocks (sim.c batched_control): a group's
 * block whose vehicles are all covered holds its controllers over the run, a block with one
 * outside the cover goes through osa_update_batch. Its logs, states and controllers equal,
 * bit for bit, those of the same path with each vehicle's osa_update called on its own
 * (through an installed callback), for a fleet of mixed controllers (the paper's,
 * saturating ones, one outside the cover) with noise and wind, over two full blocks and a
 * short one. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define NV 23 /* blocks: 8 held, 8 with one uncovered, a short 7 held */
#define NT 400

static const double sp_t[3] = { 0.0, 1.0, 2.5 };
static const double sp_v[12] = { 0, 0, 1, 0, 0.8, -0.5, 1.5, 2.0, -0.5, 0.4, 1.0, -2.5 };

typedef struct {
    osa_sim s;
    osa_controller ctrl[NV];
    double state[OSA_SIM_NSTATE * NV], u[4 * NV];
    uint64_t rng[4 * NV];
} world;

static world A, B;
static double logA[NT * NV * OSA_L_NCOLS], logB[NT * NV * OSA_L_NCOLS];

/* osa_update vehicle by vehicle: an installed controller, so the simulator does not batch */
static unsigned one_by_one(void *ctx, size_t vehicle, const osa_measurement *m,
                           const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    return osa_update((osa_controller *)ctx + vehicle, m, sp, dt, out);
}

static void make(world *w, osa_sim_vehicle veh[NV])
{
    osa_sim_config c;
    int i, k;
    memset(&c, 0, sizeof c);
    c.plant = OSA_PLANT_PAPER;
    c.ground = 1;
    c.dt_plant = 1e-2;
    c.plant_steps_per_tick = 1;
    c.wind = OSA_WIND_PAPER;
    for (k = 0; k < 12; k++) c.noise_sigma[k] = 0.01;
    c.n_setpoints = 3;
    c.setpoint_time = sp_t;
    c.setpoint_value = sp_v;
    c.threads = 1;
    c.path = OSA_SIM_PATH_VECTOR;
    for (i = 0; i < NV; i++) {
        osa_params p;
        osa_params_default(&p);
        if (i % 4 == 1) p.U_max[1] = p.U_max[2] = OSA_R(0.05); /* saturating torques */
        if (i % 5 == 2) p.max_tilt = OSA_R(0.2);               /* tilt-limited */
        if (i == 11) p.constraints = OSA_CONSTRAINTS_ROTOR;    /* not covered by the batch */
        if (i == 9) {                                          /* law 2a, no integral */
            p.Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI] = OSA_R(0.0);
            p.Qbar[OSA_EBAR_Z][OSA_EBAR_Z] = OSA_R(1e2);
            p.integral = 0;
        }
        osa_init(&w->ctrl[i], &p);
        os4_vehicle(&veh[i], 0.0, 400.0);
        veh[i].initial_pos[0] = 0.1 * i;
        veh[i].initial_yaw = 0.3 * i - 1.5;
    }
    CHECK(osa_sim_init(&w->s, &c, NV, veh, w->ctrl, w->state, w->u, w->rng, 7) == 0, "init");
}

static void batched_ticks_equal_osa_update_vehicle_by_vehicle(void)
{
    static osa_sim_vehicle veh[NV];
    make(&A, veh);
    make(&B, veh);
    osa_sim_set_controller(&B.s, one_by_one, B.ctrl);
    CHECK(osa_sim_run(&A.s, NT, logA) == 0, "batched run");
    CHECK(osa_sim_run(&B.s, NT, logB) == 0, "vehicle-by-vehicle run");
    CHECK(memcmp(logA, logB, sizeof logA) == 0, "the logs differ");
    CHECK(memcmp(A.state, B.state, sizeof A.state) == 0, "the states differ");
    CHECK(memcmp(A.ctrl, B.ctrl, sizeof A.ctrl) == 0, "the controllers differ");
    /* the run did fly: vehicle 0 went out towards the second set-point, and some saturated */
    {
        double reach = 0.0;
        int k;
        for (k = 0; k < NT; k++) {
            const double x = logA[(size_t)k * NV * OSA_L_NCOLS + OSA_L_X];
            reach = x > reach ? x : reach;
        }
        CHECK(reach > 0.4, "vehicle 0 reached x = %g", reach);
    }
    {
        unsigned seen = 0;
        size_t r;
        for (r = 0; r < (size_t)NT * NV; r++)
            seen |= (unsigned)logA[r * OSA_L_NCOLS + OSA_L_STATUS];
        CHECK((seen & OSA_STATUS_SAT_U2) && (seen & OSA_STATUS_TILT_LIMITED), "status seen %#x",
              seen);
    }
}

int main(void)
{
    static const check_case cases[] = {
        CASE(batched_ticks_equal_osa_update_vehicle_by_vehicle),
    };
    return check_run("test_sim_batched_control", cases, CHECK_NCASES(cases));
}
