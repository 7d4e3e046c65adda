/* Rotor signs at plant level (model.md §1 table): from hover, speeding up one
 * rotor gives a body angular acceleration J^-1 (r_i x F_i + yaw reaction),
 * with the reaction -beta w^2 for CCW rotors (1, 3), +beta w^2 for CW (2, 4).
 * The paper plant, fed U from the mixer formulas, agrees; the gyroscopic
 * term has the sign of model.md §1a; the inverse mixer inverts the forward one. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

static void os4(osa_sim_vehicle *v)
{
    os4_vehicle(v, 0.05, 400.0);
    v->inertia[1] = 8.1e-3;
}

/* model.md §1 mixer written out, U = A w. */
static void forward(const osa_sim_vehicle *v, const double w[4], double U[4])
{
    double a = v->thrust_factor, b = v->drag_factor;
    U[0] = a * (w[0] + w[1] + w[2] + w[3]);
    U[1] = a * (w[3] - w[1]);
    U[2] = a * (w[2] - w[0]);
    U[3] = b * (-w[0] + w[1] - w[2] + w[3]);
}

static double hover_speed(const osa_sim_vehicle *v)
{
    return sqrt(v->mass * v->gravity / (4.0 * v->thrust_factor));
}

/* One rotor 30 rad/s above hover speed, each in turn: the rigid body's angular
 * acceleration is J^-1 (sum r x F + drag reactions), the paper plant agrees,
 * the inverse mixer round-trips, and one step gives Omega ~ dOmega dt. */
static void one_faster_rotor_torques(void)
{
    /* rotor i at pos[i] (body, m / l), spin +1 CCW */
    const double pos[4][3] = { { 1, 0, 0 }, { 0, -1, 0 }, { -1, 0, 0 }, { 0, 1, 0 } };
    const double spin[4] = { 1, -1, 1, -1 };
    /* expected sign of (dp, dq, dr) when rotor i speeds up */
    const int sgn[4][3] = { { 0, -1, -1 }, { -1, 0, 1 }, { 0, 1, -1 }, { 1, 0, 1 } };
    osa_sim_vehicle v;
    double wh;
    int i, j, k;
    os4(&v);
    wh = hover_speed(&v);

    for (i = 0; i < 4; i++) {
        double x[OSA_SIM_NSTATE] = { 0 }, dx[OSA_SIM_NSTATE], om[4], w2[4], tau[3] = { 0, 0, 0 };
        double U[4], xp[OSA_SIM_NSTATE] = { 0 }, dxp[OSA_SIM_NSTATE];
        x[OSA_S_Z] = 2.0;
        x[OSA_S_A0] = 1.0;
        for (j = 0; j < 4; j++) om[j] = wh + (j == i ? 30.0 : 0.0);
        for (j = 0; j < 4; j++) {
            double r[3], f = v.thrust_factor * om[j] * om[j];
            for (k = 0; k < 3; k++) r[k] = v.arm_length * pos[j][k];
            /* r x (0, 0, f) */
            tau[0] += r[1] * f;
            tau[1] += -r[0] * f;
            tau[2] += -spin[j] * v.drag_factor * om[j] * om[j];
            x[OSA_S_W1 + j] = om[j];
            w2[j] = om[j] * om[j];
        }
        forward(&v, w2, U);
        osa_plant_rigid_deriv(&v, OSA_WIND_NONE, 0.0, U, x, dx);
        for (k = 0; k < 3; k++) {
            double expect = tau[k] / v.inertia[k];
            CHECK_NEAR(dx[OSA_S_R0 + k], expect, 1e-12 * (1.0 + fabs(expect)), "rigid body accel");
            if (sgn[i][k] == 0)
                CHECK(fabs(dx[OSA_S_R0 + k]) < 1e-12, "rotor %d: axis %d should be 0, is %g", i + 1,
                      k, dx[OSA_S_R0 + k]);
            else
                CHECK(dx[OSA_S_R0 + k] * sgn[i][k] > 0.0, "rotor %d: axis %d sign wrong (%g)",
                      i + 1, k, dx[OSA_S_R0 + k]);
        }
        /* the paper plant with the same U: phi'' = l U2 / Ix, ... */
        xp[OSA_S_Z] = 2.0;
        osa_plant_paper_deriv(&v, OSA_WIND_NONE, 0.0, U, xp, dxp);
        for (k = 0; k < 3; k++)
            CHECK_NEAR(dxp[OSA_S_R0 + k], dx[OSA_S_R0 + k], 1e-9 * (1.0 + fabs(dx[OSA_S_R0 + k])),
                       "paper vs rigid angular accel");
        /* inverse mixer round trip */
        {
            double wi[4], U2[4];
            osa_sim_mixer_inverse(&v, U, wi);
            for (j = 0; j < 4; j++) CHECK_NEAR(wi[j], w2[j], 1e-9 * w2[j], "inverse mixer");
            forward(&v, wi, U2);
            for (j = 0; j < 4; j++)
                CHECK_NEAR(U2[j], U[j], 1e-12 * (1.0 + fabs(U[j])), "forward(inverse)");
        }
        /* one rigid step with instantaneous motors: Omega ~ dOmega dt */
        {
            osa_sim_vehicle v0 = v;
            v0.motor_tau = 0.0;
            v0.rotor_inertia = 0.0; /* else Omega_r couples the axes (gyroscopic term) */
            osa_plant_rigid_step(&v0, OSA_WIND_NONE, 0, 0.0, 1e-3, U, x);
            for (k = 0; k < 3; k++)
                CHECK_NEAR(x[OSA_S_R0 + k], 1e-3 * tau[k] / v.inertia[k], 1e-8,
                           "rate after one step (Omega x J Omega ~ 3e-9)");
        }
    }
}

static void gyroscopic_term(void)
{
    osa_sim_vehicle v;
    int j;
    os4(&v);
    /* Gyroscopic term: rolling at p with net rotor speed Omega_r gives
     * q' = +J_r p Omega_r / Iy and, pitching at q, p' = -J_r q Omega_r / Ix (model.md §1a). */
    {
        double x[OSA_SIM_NSTATE] = { 0 }, dx[OSA_SIM_NSTATE], xp[OSA_SIM_NSTATE] = { 0 },
               dxp[OSA_SIM_NSTATE];
        double om[4] = { 250.0, 200.0, 250.0, 200.0 }, w2[4], U[4], Omr = 100.0;
        for (j = 0; j < 4; j++) {
            x[OSA_S_W1 + j] = om[j];
            w2[j] = om[j] * om[j];
        }
        forward(&v, w2, U);
        x[OSA_S_A0] = 1.0;
        x[OSA_S_R0] = 0.3;
        xp[OSA_S_R0] = 0.3;
        osa_plant_rigid_deriv(&v, OSA_WIND_NONE, 0.0, U, x, dx);
        osa_plant_paper_deriv(&v, OSA_WIND_NONE, 0.0, U, xp, dxp);
        CHECK_NEAR(dx[OSA_S_R1], v.rotor_inertia * 0.3 * Omr / v.inertia[1], 1e-9, "gyro q'");
        CHECK_NEAR(dxp[OSA_S_R1], dx[OSA_S_R1], 1e-9, "gyro paper vs rigid q'");
        x[OSA_S_R0] = 0.0;
        x[OSA_S_R1] = 0.3;
        xp[OSA_S_R0] = 0.0;
        xp[OSA_S_R1] = 0.3;
        osa_plant_rigid_deriv(&v, OSA_WIND_NONE, 0.0, U, x, dx);
        osa_plant_paper_deriv(&v, OSA_WIND_NONE, 0.0, U, xp, dxp);
        CHECK_NEAR(dx[OSA_S_R0], -v.rotor_inertia * 0.3 * Omr / v.inertia[0], 1e-9, "gyro p'");
        CHECK_NEAR(dxp[OSA_S_R0], dx[OSA_S_R0], 1e-9, "gyro paper vs rigid p'");
    }
}

static void plant_clamps_rotor_commands(void)
{
    osa_sim_vehicle v;
    int j;
    os4(&v);
    /* Plant-side saturation: a command beyond omega_max is clamped like an ESC. */
    {
        double U[4] = { 100.0, 0.0, 0.0, 0.0 }, om[4];
        osa_plant_rigid_rotor_command(&v, U, om);
        for (j = 0; j < 4; j++)
            CHECK(om[j] == v.omega_max, "rotor %d not clamped (%g)", j + 1, om[j]);
        U[0] = 0.0;
        U[1] = 1.0;
        osa_plant_rigid_rotor_command(&v, U, om);
        CHECK(om[1] == 0.0 && om[3] > 0.0, "negative w^2 not clamped to 0");
    }
}

static const check_case cases[] = {
    CASE(one_faster_rotor_torques),
    CASE(gyroscopic_term),
    CASE(plant_clamps_rotor_commands),
};

int main(void) { return check_run("test_sim_rotors", cases, CHECK_NCASES(cases)); }
