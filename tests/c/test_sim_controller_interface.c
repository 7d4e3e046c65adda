/* The simulator's controller interface (issue 5): OSA through the function
 * pointer gives the NULL-controller log bit for bit; timing does not touch
 * the log; a C controller of the caller's (a hover PD) runs and hovers; the
 * rotor-excess column; gust and turbulence wind models; argument checks. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define NT 400
#define NV 2

static void os4(osa_sim_vehicle *v)
{
    os4_vehicle(v, 0.0, 600.0);
    v->initial_pos[2] = 1.0;
}

static const double spt[1] = { 0.0 }, spv[4] = { 0.2, -0.1, 1.5, 0.0 };

static void config(osa_sim_config *c, osa_wind_kind wind, double sigma)
{
    int k;
    memset(c, 0, sizeof *c);
    c->plant = OSA_PLANT_PAPER;
    c->ground = 0;
    c->dt_plant = 0.01;
    c->plant_steps_per_tick = 1;
    c->wind = wind;
    for (k = 0; k < 12; k++) c->noise_sigma[k] = sigma;
    c->n_setpoints = 1;
    c->setpoint_time = spt;
    c->setpoint_value = spv;
}

typedef struct {
    osa_sim s;
    osa_sim_vehicle v[NV];
    osa_controller ctrl[NV];
    double state[OSA_SIM_NSTATE * NV], u[4 * NV], wstate[3 * NV];
    uint64_t rng[4 * NV], wrng[4 * NV];
} world;

static int setup(world *w, const osa_sim_config *c, uint64_t seed)
{
    osa_params p;
    int i, rc;
    osa_params_default(&p);
    for (i = 0; i < NV; i++) {
        os4(&w->v[i]);
        osa_init(&w->ctrl[i], &p);
    }
    rc = osa_sim_init(&w->s, c, NV, w->v, w->ctrl, w->state, w->u, w->rng, seed);
    if (rc) return rc;
    return osa_sim_set_wind_buffers(&w->s, w->wstate, w->wrng);
}

/* A hover PD written here: altitude and attitude only. */
typedef struct {
    int calls;
} pd_ctx;
static unsigned hover_pd(void *ctx, size_t i, const osa_measurement *m, const osa_setpoint *sp,
                         osa_real dt, osa_output *out)
{
    double az = -8.0 * ((double)m->pos[2] - (double)sp->pos[2]) - 4.0 * (double)m->vel[2];
    int k;
    (void)dt;
    (void)i;
    ((pd_ctx *)ctx)->calls++;
    out->U[0] = (osa_real)(0.65 * (9.81 + az));
    for (k = 0; k < 3; k++)
        out->U[k + 1] =
            (osa_real)((k < 2 ? 7.5e-3 / 0.23 : 13.3e-3) *
                       (-200.0 * (double)m->euler[k] - 20.0 * (double)m->euler_rate[k]));
    return 42u;
}

static double logA[NT * NV * OSA_L_NCOLS], logB[NT * NV * OSA_L_NCOLS], ns[NT * NV];

static world A, B;

static void osa_through_function_pointer_is_bit_identical(void)
{
    osa_sim_config c;
    size_t k;
    int same = 1;
    /* 1. OSA via the function pointer == control NULL, bit for bit; timing does not change the log.
     */
    config(&c, OSA_WIND_PAPER, 0.1);
    CHECK(setup(&A, &c, 11) == 0 && setup(&B, &c, 11) == 0, "init");
    osa_sim_set_controller(&B.s, osa_sim_control_osa, B.ctrl);
    CHECK(osa_sim_run(&A.s, NT, logA) == 0, "run A");
    CHECK(osa_sim_run_timed(&B.s, NT, logB, ns) == 0, "run B");
    for (k = 0; k < (size_t)NT * NV * OSA_L_NCOLS; k++)
        if (memcmp(&logA[k], &logB[k], sizeof(double)) != 0) same = 0;
    CHECK(same, "OSA through osa_sim_control_osa gives the same log");
    for (k = 0; k < (size_t)NT * NV; k++)
        CHECK(ns[k] >= 0.0 && ns[k] < 1e9, "control time %g ns", ns[k]);
}

static void rotor_excess_column(void)
{
    osa_sim_config c;
    size_t k;
    /* 2. rotor excess column: recomputed from U and the true vehicle, on case 1's run */
    config(&c, OSA_WIND_PAPER, 0.1);
    CHECK(setup(&A, &c, 11) == 0 && osa_sim_run(&A.s, NT, logA) == 0, "init and run");
    for (k = 0; k < (size_t)NT * NV; k++) {
        const double *row = logA + k * OSA_L_NCOLS;
        double U[4] = { row[OSA_L_U1], row[OSA_L_U2], row[OSA_L_U3], row[OSA_L_U4] };
        CHECK(row[OSA_L_ROTOR_EXCESS] == osa_sim_rotor_excess(&A.v[0], U), "excess column");
        CHECK(row[OSA_L_ROTOR_EXCESS] >= 0.0, "excess >= 0");
    }
    {
        double hover[4] = { 0.65 * 9.81, 0.0, 0.0, 0.0 }, big[4] = { 100.0, 0.0, 0.0, 0.0 };
        double yaw[4] = { 0.0, 0.0, 0.0, 0.1 };
        double w = sqrt(100.0 / 4.0 / 3.13e-5);
        CHECK(osa_sim_rotor_excess(&A.v[0], hover) == 0.0, "hover is inside");
        CHECK_NEAR(osa_sim_rotor_excess(&A.v[0], big), w - 600.0, 1e-9, "above omega_max");
        /* yaw torque alone: rotors 1, 3 need w^2 = -0.1 / (4 beta) < 0 */
        CHECK_NEAR(osa_sim_rotor_excess(&A.v[0], yaw), sqrt(0.1 / (4.0 * 7.5e-7)), 1e-9,
                   "negative w^2");
    }
}

static void callers_c_controller_hovers(void)
{
    osa_sim_config c;
    int i;
    /* 3. a caller's C controller, ctrl = NULL */
    {
        static world P;
        pd_ctx pc = { 0 };
        config(&c, OSA_WIND_NONE, 0.0);
        for (i = 0; i < NV; i++) os4(&P.v[i]);
        CHECK(osa_sim_init(&P.s, &c, NV, P.v, NULL, P.state, P.u, P.rng, 1) == 0,
              "init with ctrl NULL");
        CHECK(osa_sim_run(&P.s, 1, logB) == OSA_SIM_E_NULL, "no controller installed");
        osa_sim_set_controller(&P.s, hover_pd, &pc);
        CHECK(osa_sim_run(&P.s, NT, logB) == 0, "run PD");
        CHECK(pc.calls == NT * NV, "one call per vehicle and tick (%d)", pc.calls);
        for (i = 0; i < NV; i++) {
            const double *last = logB + ((size_t)(NT - 1) * NV + i) * OSA_L_NCOLS;
            CHECK_NEAR(last[OSA_L_Z], 1.5, 1e-3, "PD hovers at the setpoint");
            CHECK(last[OSA_L_STATUS] == 42.0, "status logged");
            CHECK(last[OSA_L_U1_FREE] == 0.0 && last[OSA_L_X_REF] == 0.0, "unset outputs are zero");
        }
    }
}

static void gust_has_the_one_minus_cos_shape(void)
{
    osa_sim_config c;
    size_t k;
    /* 4. gust: logged force is the exact 1 - cos shape */
    config(&c, OSA_WIND_GUST, 0.0);
    c.wind_params.gust_amplitude[0] = 2.0;
    c.wind_params.gust_amplitude[2] = -1.0;
    c.wind_params.gust_start = 1.0;
    c.wind_params.gust_duration = 2.0;
    CHECK(setup(&A, &c, 3) == 0, "gust init");
    CHECK(osa_sim_run(&A.s, NT, logA) == 0, "gust run");
    for (k = 0; k < NT; k++) {
        const double *row = logA + k * NV * OSA_L_NCOLS;
        double t = row[OSA_L_T],
               sh = (t >= 1.0 && t <= 3.0)
                        ? 0.5 * (1.0 - cos(2.0 * 3.14159265358979323846 * (t - 1.0) / 2.0))
                        : 0.0;
        CHECK(fabs(row[OSA_L_FX] - 2.0 * sh) < 1e-12 && fabs(row[OSA_L_FZ] + sh) < 1e-12 &&
                  row[OSA_L_FY] == 0.0,
              "gust shape at t = %g", t);
    }
    c.wind_params.gust_duration = 0.0;
    CHECK(setup(&A, &c, 3) == OSA_SIM_E_WIND, "gust duration 0 rejected");
}

static void turbulence_reproducible_and_on_its_own_stream(void)
{
    osa_sim_config c;
    size_t k;
    int i, j;
    /* 5. turbulence: needs buffers; same seed same log; noise stream unchanged */
    config(&c, OSA_WIND_TURBULENCE, 0.1);
    c.wind_params.turb_tau = 0.5;
    c.wind_params.turb_sigma[0] = 0.3;
    c.wind_params.turb_sigma[1] = 0.3;
    c.wind_params.turb_sigma[2] = 0.1;
    {
        osa_params p;
        osa_params_default(&p);
        for (i = 0; i < NV; i++) {
            os4(&B.v[i]);
            osa_init(&B.ctrl[i], &p);
        }
        CHECK(osa_sim_init(&B.s, &c, NV, B.v, B.ctrl, B.state, B.u, B.rng, 5) == 0, "init");
        CHECK(osa_sim_run(&B.s, 1, logB) == OSA_SIM_E_WIND, "turbulence without buffers");
    }
    CHECK(setup(&A, &c, 5) == 0 && setup(&B, &c, 5) == 0, "turbulence init");
    CHECK(osa_sim_run(&A.s, NT, logA) == 0 && osa_sim_run(&B.s, NT, logB) == 0, "turbulence runs");
    CHECK(memcmp(logA, logB, sizeof logA) == 0, "same seed, same log");
    {
        static world N;
        osa_sim_config cn;
        double F0 = logA[OSA_L_FX], moved = 0.0;
        config(&cn, OSA_WIND_NONE, 0.1);
        CHECK(setup(&N, &cn, 5) == 0, "no-wind init");
        CHECK(osa_sim_run(&N.s, NT, NULL) == 0, "no-wind run");
        CHECK(memcmp(N.rng, A.rng, sizeof N.rng) == 0, "noise stream unchanged by turbulence");
        for (k = 1; k < NT; k++) moved += fabs(logA[k * NV * OSA_L_NCOLS + OSA_L_FX] - F0);
        CHECK(moved > 0.0 && F0 != 0.0, "turbulence force moves (stationary start %g)", F0);
        for (j = 0; j < 4; j++) CHECK(A.wrng[j] != A.rng[j], "separate streams");
        CHECK(logA[OSA_L_FX] != logA[OSA_L_NCOLS + OSA_L_FX], "vehicles have their own turbulence");
    }
    c.wind_params.turb_tau = 0.0;
    CHECK(setup(&A, &c, 5) == OSA_SIM_E_WIND, "tau 0 rejected");
}

static const check_case cases[] = {
    CASE(osa_through_function_pointer_is_bit_identical),
    CASE(rotor_excess_column),
    CASE(callers_c_controller_hovers),
    CASE(gust_has_the_one_minus_cos_shape),
    CASE(turbulence_reproducible_and_on_its_own_stream),
};

int main(void) { return check_run("test_sim_controller_interface", cases, CHECK_NCASES(cases)); }
