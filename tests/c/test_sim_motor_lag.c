/* The rigid plant's motor lag (w' = (w_cmd - w) / tau_m) against its
 * continuous solution w(t) = w_cmd + (w0 - w_cmd) e^(-t / tau_m), at dt / tau_m
 * over six decades, and the rotor state inside [omega_min, omega_max] for a
 * lag far shorter than the plant step (tau_m = 0.35 ms at dt = 1 ms gave
 * 1e94 rad/s and NaN when the lag was an RK4 state). The vehicle sits on the
 * ground so that only the rotors move. */
#include "check.h"
#include "sim_vehicle.h"

static const double dt = 1e-3;

static void lag_equals_the_continuous_solution(void)
{
    osa_sim_vehicle v;
    int e, j, n;
    for (e = -30; e <= 30; e++) {
        double tau = dt * pow(10.0, e / 10.0);
        double x[OSA_SIM_NSTATE] = { 0 }, U[4], w_cmd = 0.0, w0 = 100.0, worst = 0.0;
        os4_vehicle(&v, tau, 600.0);
        x[OSA_S_A0] = 1.0;
        for (j = 0; j < 4; j++) x[OSA_S_W1 + j] = w0;
        /* 450 rad/s on every rotor is 25 N of thrust: a gravity of 100 m/s^2 keeps
         * the vehicle on the ground */
        v.gravity = 100.0;
        w_cmd = 450.0;
        U[0] = 4.0 * v.thrust_factor * w_cmd * w_cmd;
        U[1] = U[2] = U[3] = 0.0;
        for (n = 1; n <= 50; n++) {
            double expect = w_cmd + (w0 - w_cmd) * exp(-n * dt / tau);
            osa_plant_rigid_step(&v, OSA_WIND_NONE, 1, (n - 1) * dt, dt, U, x);
            for (j = 0; j < 4; j++) {
                double err = fabs(x[OSA_S_W1 + j] - expect) / w_cmd;
                if (err > worst) worst = err;
                CHECK(x[OSA_S_W1 + j] >= v.omega_min && x[OSA_S_W1 + j] <= v.omega_max,
                      "tau %g: rotor %d at %g outside the limits", tau, j + 1, x[OSA_S_W1 + j]);
            }
        }
        CHECK(worst <= 64 * 2.220446049250313e-16,
              "dt/tau %g: rotor speed %.3g off the continuous lag", dt / tau, worst);
        CHECK(x[OSA_S_Z] == 0.0, "stays on the ground");
    }
}

/* tau_m = 0.35 ms at dt = 1 ms in free flight: finite, inside the rotor box */
static void lag_far_below_the_step_stays_in_the_rotor_box(void)
{
    osa_sim_vehicle v;
    int j, n;
    {
        double x[OSA_SIM_NSTATE] = { 0 }, U[4] = { 8.0, 0.1, -0.1, 0.01 };
        os4_vehicle(&v, 0.35e-3, 346.0);
        x[OSA_S_A0] = 1.0;
        x[OSA_S_Z] = 1.0;
        for (n = 0; n < 2000; n++) {
            osa_plant_rigid_step(&v, OSA_WIND_NONE, 0, n * dt, dt, U, x);
            for (j = 0; j < 4; j++)
                CHECK(isfinite(x[OSA_S_W1 + j]) && x[OSA_S_W1 + j] >= 0.0 &&
                          x[OSA_S_W1 + j] <= 346.0,
                      "step %d rotor %d: %g", n, j + 1, x[OSA_S_W1 + j]);
            for (j = 0; j < OSA_SIM_NSTATE; j++) CHECK(isfinite(x[j]), "state %d finite", j);
        }
    }
}

static const check_case cases[] = {
    CASE(lag_equals_the_continuous_solution),
    CASE(lag_far_below_the_step_stays_in_the_rotor_box),
};

int main(void) { return check_run("test_sim_motor_lag", cases, CHECK_NCASES(cases)); }
