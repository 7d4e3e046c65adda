/* Rigid plant, torque-free motion (model.md §1b): rotors off, J_r = 0, no wind.
 * An asymmetric body spinning about a non-principal axis must conserve its
 * world-frame angular momentum R J Omega and kinetic energy 1/2 Omega' J Omega;
 * in free fall z(t) = z0 - g t^2 / 2 (exact for RK4). dt_plant = 1e-4 s. */
#include <string.h>
#include "check.h"
#include "../../sim/src/plant.h"

static void body(osa_sim_vehicle *v, double g)
{
    memset(v, 0, sizeof *v);
    v->mass = 0.65;
    v->inertia[0] = 7.5e-3;
    v->inertia[1] = 10.1e-3;
    v->inertia[2] = 13.3e-3;
    v->thrust_factor = 3.13e-5;
    v->drag_factor = 7.5e-7;
    v->rotor_inertia = 0.0;
    v->arm_length = 0.23;
    v->gravity = g;
    v->omega_min = 0.0;
    v->omega_max = 400.0;
    v->motor_tau = 0.0;
    v->payload_kind = OSA_PAYLOAD_WEIGHT;
    v->payload = 0.0;
    v->payload_release_time = INFINITY;
    v->wind_scale = 1.0;
    osa_rotor_layout(OSA_LAYOUT_PLUS, v->arm_length, v->rotor);
}

static void momentum(const osa_sim_vehicle *v, const double *x, double L[3], double *E)
{
    double w = x[OSA_S_A0], a = x[OSA_S_A1], b = x[OSA_S_A2], c = x[OSA_S_A3];
    double R[3][3], h[3];
    int k;
    R[0][0] = 1 - 2 * (b * b + c * c);
    R[0][1] = 2 * (a * b - w * c);
    R[0][2] = 2 * (a * c + w * b);
    R[1][0] = 2 * (a * b + w * c);
    R[1][1] = 1 - 2 * (a * a + c * c);
    R[1][2] = 2 * (b * c - w * a);
    R[2][0] = 2 * (a * c - w * b);
    R[2][1] = 2 * (b * c + w * a);
    R[2][2] = 1 - 2 * (a * a + b * b);
    *E = 0.0;
    for (k = 0; k < 3; k++) {
        h[k] = v->inertia[k] * x[OSA_S_R0 + k];
        *E += 0.5 * h[k] * x[OSA_S_R0 + k];
    }
    for (k = 0; k < 3; k++) L[k] = R[k][0] * h[0] + R[k][1] * h[1] + R[k][2] * h[2];
}

static void run(double g, const double w0[3])
{
    osa_sim_vehicle v;
    double x[OSA_SIM_NSTATE] = { 0 }, U[4] = { 0, 0, 0, 0 }, L0[3], E0, L[3], E;
    double dt = 1e-4, maxL = 0.0, maxE = 0.0, nL0, qn;
    long k, nsteps = 100000; /* 10 s */
    int j;
    body(&v, g);
    x[OSA_S_Z] = 100.0;
    /* some non-trivial initial attitude */
    x[OSA_S_A0] = 0.8;
    x[OSA_S_A1] = 0.2;
    x[OSA_S_A2] = -0.4;
    x[OSA_S_A3] = 0.3;
    qn = sqrt(0.64 + 0.04 + 0.16 + 0.09);
    for (j = 0; j < 4; j++) x[OSA_S_A0 + j] /= qn;
    for (j = 0; j < 3; j++) x[OSA_S_R0 + j] = w0[j];
    momentum(&v, x, L0, &E0);
    nL0 = sqrt(L0[0] * L0[0] + L0[1] * L0[1] + L0[2] * L0[2]);
    for (k = 0; k < nsteps; k++) {
        double dL;
        osa_plant_rigid_step(&v, OSA_WIND_NONE, 0, (double)k * dt, dt, U, x);
        momentum(&v, x, L, &E);
        dL = sqrt((L[0] - L0[0]) * (L[0] - L0[0]) + (L[1] - L0[1]) * (L[1] - L0[1]) +
                  (L[2] - L0[2]) * (L[2] - L0[2])) /
             nL0;
        if (dL > maxL) maxL = dL;
        if (fabs(E - E0) / E0 > maxE) maxE = fabs(E - E0) / E0;
    }
    printf("g = %g, w0 = (%g %g %g): max rel |dL| = %.3g, max rel |dE| = %.3g\n", g, w0[0], w0[1],
           w0[2], maxL, maxE);
    CHECK(maxL < 1e-9, "angular momentum drift %.3g", maxL);
    CHECK(maxE < 1e-9, "energy drift %.3g", maxE);
    for (j = 0; j < 4; j++) CHECK(x[OSA_S_W1 + j] == 0.0, "rotor %d spun up", j + 1);
    /* The body really tumbled (rates changed), so the test is not trivial. */
    CHECK(fabs(x[OSA_S_R0] - w0[0]) > 0.1 || fabs(x[OSA_S_R1] - w0[1]) > 0.1, "no tumbling");
    CHECK_NEAR(x[OSA_S_Z], 100.0 - 0.5 * g * 100.0, 1e-9 * (100.0 + 0.5 * g * 100.0),
               "free-fall z(10 s)");
    CHECK_NEAR(x[OSA_S_VZ], -g * 10.0, 1e-9 * (1.0 + g * 10.0), "free-fall vz(10 s)");
    CHECK(x[OSA_S_X] == 0.0 && x[OSA_S_Y] == 0.0, "horizontal drift");
}

static void spin_without_gravity_conserves_momentum(void)
{
    const double wa[3] = { 3.0, -2.0, 5.0 };
    run(0.0, wa);
}

/* Near the intermediate axis: violent tumbling, in free fall. */
static void tumble_in_free_fall_conserves_momentum(void)
{
    const double wb[3] = { 0.3, 5.0, 0.4 };
    run(9.81, wb);
}

static const check_case cases[] = {
    CASE(spin_without_gravity_conserves_momentum),
    CASE(tumble_in_free_fall_conserves_momentum),
};

int main(void) { return check_run("test_sim_spin", cases, CHECK_NCASES(cases)); }
