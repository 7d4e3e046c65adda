/* Hover with exactly M g of thrust and no torque stays put in both plants
 * (model.md §1a, §1b): position drift < 1e-9 m over 10 s. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

static void os4(osa_sim_vehicle *v) { os4_vehicle(v, 0.02, 400.0); }

static double drift(const double *x, const double *x0)
{
    double d = 0.0;
    int k;
    for (k = 0; k < 3; k++) d += (x[k] - x0[k]) * (x[k] - x0[k]);
    return sqrt(d);
}

static void paper_hover_stays_put(void)
{
    osa_sim_vehicle v;
    double x[OSA_SIM_NSTATE], x0[3] = { 0.3, -1.2, 4.0 }, U[4], wh, psi = 0.7;
    long k;
    int j, ground;

    os4(&v);
    wh = sqrt(v.mass * v.gravity / (4.0 * v.thrust_factor));

    for (ground = 0; ground <= 1; ground++) {
        /* paper plant, dt 10 ms */
        memset(x, 0, sizeof x);
        for (j = 0; j < 3; j++) x[j] = x0[j];
        x[OSA_S_A2] = psi;
        U[0] = v.mass * v.gravity;
        U[1] = U[2] = U[3] = 0.0;
        for (k = 0; k < 1000; k++)
            osa_plant_paper_step(&v, OSA_WIND_NONE, ground, k * 0.01, 0.01, U, x);
        printf("paper hover drift (ground %d): %.3g m\n", ground, drift(x, x0));
        CHECK(drift(x, x0) < 1e-9, "paper hover drift %.3g", drift(x, x0));
        CHECK_NEAR(x[OSA_S_A2], psi, 1e-12, "paper yaw kept");
        for (j = 0; j < 4; j++)
            CHECK_NEAR(x[OSA_S_W1 + j], wh, 1e-9, "paper rotor slot = hover speed");
    }
}

static void rigid_hover_stays_put(void)
{
    osa_sim_vehicle v;
    double x[OSA_SIM_NSTATE], x0[3] = { 0.3, -1.2, 4.0 }, U[4], wh, psi = 0.7;
    long k;
    int j, ground;

    os4(&v);
    wh = sqrt(v.mass * v.gravity / (4.0 * v.thrust_factor));

    for (ground = 0; ground <= 1; ground++) {
        /* rigid plant, dt 1 ms, rotors at hover speed, motor lag on */
        memset(x, 0, sizeof x);
        for (j = 0; j < 3; j++) x[j] = x0[j];
        x[OSA_S_A0] = cos(0.5 * psi);
        x[OSA_S_A3] = sin(0.5 * psi);
        for (j = 0; j < 4; j++) x[OSA_S_W1 + j] = wh;
        U[0] = 4.0 * v.thrust_factor * wh * wh;
        U[1] = U[2] = U[3] = 0.0;
        for (k = 0; k < 10000; k++)
            osa_plant_rigid_step(&v, OSA_WIND_NONE, ground, k * 1e-3, 1e-3, U, x);
        printf("rigid hover drift (ground %d): %.3g m\n", ground, drift(x, x0));
        CHECK(drift(x, x0) < 1e-9, "rigid hover drift %.3g", drift(x, x0));
        CHECK(fabs(x[OSA_S_R0]) + fabs(x[OSA_S_R1]) + fabs(x[OSA_S_R2]) < 1e-12,
              "rigid hover rotates");
        for (j = 0; j < 4; j++) CHECK_NEAR(x[OSA_S_W1 + j], wh, 1e-9, "rigid rotor speed");
    }
}

static void rigid_hover_with_payload_mass(void)
{
    osa_sim_vehicle v;
    double x[OSA_SIM_NSTATE], x0[3] = { 0.3, -1.2, 4.0 }, U[4];
    long k;
    int j;

    os4(&v);
    /* rigid, instantaneous motors, attached payload mass: hover at (M + m_L) g */
    v.motor_tau = 0.0;
    v.payload_kind = OSA_PAYLOAD_MASS;
    v.payload = 0.2;
    v.payload_arm = 0.1;
    memset(x, 0, sizeof x);
    for (j = 0; j < 3; j++) x[j] = x0[j];
    x[OSA_S_A0] = 1.0;
    U[0] = (v.mass + v.payload) * v.gravity;
    U[1] = U[2] = U[3] = 0.0;
    for (k = 0; k < 10000; k++) osa_plant_rigid_step(&v, OSA_WIND_NONE, 0, k * 1e-3, 1e-3, U, x);
    printf("rigid hover drift with payload mass: %.3g m\n", drift(x, x0));
    CHECK(drift(x, x0) < 1e-9, "rigid hover drift with payload mass %.3g", drift(x, x0));
}

static const check_case cases[] = {
    CASE(paper_hover_stays_put),
    CASE(rigid_hover_stays_put),
    CASE(rigid_hover_with_payload_mass),
};

int main(void) { return check_run("test_sim_hover", cases, CHECK_NCASES(cases)); }
