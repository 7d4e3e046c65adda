/* Release times on the plant grid (docs: the sim's sub-step times): a payload
 * release takes effect at the first plant step that starts at or after its
 * time, whatever its decimal value, on both plants. The vehicle holds the
 * loaded hover thrust, so it does not move while loaded and accelerates at
 * L / M once released: the vertical speed after the tick counts the released
 * plant steps exactly. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define STEPS 10   /* plant steps per tick */
#define DTP   1e-3 /* plant step [s] */
#define L_N   2.0  /* payload weight [N] */

static unsigned hold_loaded_hover(void *ctx, size_t i, const osa_measurement *m,
                                  const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    (void)ctx;
    (void)i;
    (void)m;
    (void)sp;
    (void)dt;
    out->U[0] = (osa_real)(0.65 * 9.81 + L_N);
    out->U[1] = out->U[2] = out->U[3] = 0;
    return 0;
}

/* vz after the tick that contains the release; release given in microseconds. */
static double vz_after_release_tick(osa_plant_kind plant, long release_us, long *tick_out)
{
    static const double spt[1] = { 0.0 }, spv[4] = { 0.0, 0.0, 1.0, 0.0 };
    osa_sim_config c;
    osa_sim s;
    osa_sim_vehicle v;
    double state[OSA_SIM_NSTATE], u[4];
    uint64_t rng[4];
    long tick = release_us / (STEPS * 1000), n;
    os4_vehicle(&v, 0.0, 2000.0);
    v.initial_pos[2] = 1.0;
    v.payload = L_N;
    v.payload_release_time = (double)release_us * 1e-6;
    memset(&c, 0, sizeof c);
    c.plant = plant;
    c.dt_plant = DTP;
    c.plant_steps_per_tick = STEPS;
    c.wind = OSA_WIND_NONE;
    c.n_setpoints = 1;
    c.setpoint_time = spt;
    c.setpoint_value = spv;
    if (osa_sim_init(&s, &c, 1, &v, NULL, state, u, rng, 1)) return NAN;
    osa_sim_set_controller(&s, hold_loaded_hover, NULL);
    for (n = 0; n <= tick; n++)
        if (osa_sim_run(&s, 1, NULL)) return NAN;
    *tick_out = tick;
    return state[OSA_S_VZ];
}

/* on plant steps (the decimal values of issue 15), between them, on ticks */
static void release_acts_at_the_first_step_at_or_after_its_time(void)
{
    static const long release_us[] = { 35000, 1161000, 1165000, 30000, 35500,
                                       35001, 39999,   7000,    40000 };
    static const osa_plant_kind plants[] = { OSA_PLANT_PAPER, OSA_PLANT_RIGID };
    int ip, ir;
    for (ip = 0; ip < 2; ip++)
        for (ir = 0; ir < (int)(sizeof release_us / sizeof release_us[0]); ir++) {
            long tick = 0, k_release = (release_us[ir] + 999) / 1000; /* first step at or after */
            long released_steps =
                (tick = release_us[ir] / (STEPS * 1000), (tick + 1) * STEPS - k_release);
            double vz = vz_after_release_tick(plants[ip], release_us[ir], &tick);
            double expect = L_N / 0.65 * (double)released_steps * DTP;
            CHECK_NEAR(vz, expect, 1e-9,
                       ip == 0 ? "paper plant: vz after the release tick"
                               : "rigid plant: vz after the release tick");
            if (fabs(vz - expect) > 1e-9)
                fprintf(stderr, "  release at %ld us: %ld released steps expected, vz says %.3f\n",
                        release_us[ir], released_steps, vz / (L_N / 0.65 * DTP));
        }
}

static const check_case cases[] = { CASE(release_acts_at_the_first_step_at_or_after_its_time) };

int main(void) { return check_run("test_sim_release", cases, CHECK_NCASES(cases)); }
