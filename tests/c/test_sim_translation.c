/* Translational dynamics (model.md §1a) at a tilted attitude, with wind:
 * the paper plant matches the formulas written out here, and the rigid
 * plant (quaternion from R = Rz(psi) Ry(theta) Rx(phi)) agrees with it.
 * Also: Euler angles and rates of the rigid plant, the wind torque
 * rho_F x F (both plants), the payload weight and the payload mass. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

#define PI 3.14159265358979323846

static void os4(osa_sim_vehicle *v) { os4_vehicle(v, 0.05, 400.0); }

static void qmul(const double a[4], const double b[4], double c[4])
{
    c[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    c[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    c[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    c[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* q = qz(psi) qy(theta) qx(phi) */
static void quat_zyx(double phi, double th, double psi, double q[4])
{
    double qx[4] = { cos(phi / 2), sin(phi / 2), 0, 0 }, qy[4] = { cos(th / 2), 0, sin(th / 2), 0 };
    double qz[4] = { cos(psi / 2), 0, 0, sin(psi / 2) }, t[4];
    qmul(qz, qy, t);
    qmul(t, qx, q);
}

/* The tilted attitude, thrust, time and carried payload weight of the cases. */
static const double phi = 0.2, th = -0.3, psi = 0.7, U1 = 8.0, t = 1.3, L = 1.5;

/* OS4 carrying the payload weight L. */
static void carrying(osa_sim_vehicle *v)
{
    os4(v);
    v->payload = L; /* weight, carried */
}

/* The paper plant's derivative at (phi, th, psi), z = 3, thrust U1. */
static void paper_tilted(const osa_sim_vehicle *v, double xp[OSA_SIM_NSTATE],
                         double dxp[OSA_SIM_NSTATE])
{
    double U[4] = { U1, 0, 0, 0 };
    memset(xp, 0, OSA_SIM_NSTATE * sizeof *xp);
    xp[OSA_S_Z] = 3.0;
    xp[OSA_S_A0] = phi;
    xp[OSA_S_A1] = th;
    xp[OSA_S_A2] = psi;
    osa_plant_paper_deriv(v, OSA_WIND_PAPER, t, U, xp, dxp);
}

/* The rigid plant at the same attitude and thrust (equal rotor speeds). */
static void rigid_tilted(const osa_sim_vehicle *v, double xr[OSA_SIM_NSTATE],
                         double dxr[OSA_SIM_NSTATE])
{
    double U[4] = { U1, 0, 0, 0 }, q[4];
    int k;
    memset(xr, 0, OSA_SIM_NSTATE * sizeof *xr);
    xr[OSA_S_Z] = 3.0;
    quat_zyx(phi, th, psi, q);
    for (k = 0; k < 4; k++) xr[OSA_S_A0 + k] = q[k];
    for (k = 0; k < 4; k++) xr[OSA_S_W1 + k] = sqrt(U1 / (4.0 * v->thrust_factor));
    osa_plant_rigid_deriv(v, OSA_WIND_PAPER, t, U, xr, dxr);
}

/* model.md §1c at t = 1.3 */
static void paper_wind_forces(void)
{
    double F[3];
    osa_sim_wind(OSA_WIND_PAPER, t, F);
    CHECK_NEAR(F[0], 0.5 + 0.01 * sin(PI * t / 10), 1e-15, "F_x");
    CHECK_NEAR(F[1], 0.5 + 0.1 * sin(4 * PI * t), 1e-15, "F_y");
    CHECK_NEAR(F[2], 0.1 * sin(4 * PI * t) + 2 * cos(PI * t / 10), 1e-15, "F_z");
}

static void paper_translational_acceleration(void)
{
    osa_sim_vehicle v;
    double xp[OSA_SIM_NSTATE], dxp[OSA_SIM_NSTATE], F[3], M, g, cf, sf, ct, st, cp, sp;
    carrying(&v);
    M = v.mass;
    g = v.gravity;
    cf = cos(phi);
    sf = sin(phi);
    ct = cos(th);
    st = sin(th);
    cp = cos(psi);
    sp = sin(psi);
    osa_sim_wind(OSA_WIND_PAPER, t, F);
    paper_tilted(&v, xp, dxp);
    CHECK_NEAR(dxp[OSA_S_VX], (cf * st * cp + sf * sp) * U1 / M + F[0] / M, 1e-13, "paper x''");
    CHECK_NEAR(dxp[OSA_S_VY], (cf * st * sp - sf * cp) * U1 / M + F[1] / M, 1e-13, "paper y''");
    CHECK_NEAR(dxp[OSA_S_VZ], cf * ct * U1 / M - g - L / M + F[2] / M, 1e-13, "paper z''");
}

static void rigid_agrees_with_paper(void)
{
    osa_sim_vehicle v;
    double xp[OSA_SIM_NSTATE], dxp[OSA_SIM_NSTATE], xr[OSA_SIM_NSTATE], dxr[OSA_SIM_NSTATE], e[3],
        er[3];
    int k;
    carrying(&v);
    paper_tilted(&v, xp, dxp);
    rigid_tilted(&v, xr, dxr);
    for (k = 0; k < 3; k++)
        CHECK_NEAR(dxr[OSA_S_VX + k], dxp[OSA_S_VX + k], 1e-12, "rigid vs paper acceleration");
    osa_plant_euler(OSA_PLANT_RIGID, xr, e, er);
    CHECK_NEAR(e[0], phi, 1e-14, "rigid phi");
    CHECK_NEAR(e[1], th, 1e-14, "rigid theta");
    CHECK_NEAR(e[2], psi, 1e-14, "rigid psi");
    /* wind torque rho_F x (R^T F): both plants, same angular acceleration */
    for (k = 0; k < 3; k++)
        CHECK_NEAR(dxr[OSA_S_R0 + k], dxp[OSA_S_R0 + k], 1e-12, "wind torque rigid vs paper");
}

static void wind_torque_signs(void)
{
    osa_sim_vehicle v;
    carrying(&v);
    {
        /* level, yaw 0: F_x at the arm below the CoG pitches nose up (q' < 0) */
        double x0[OSA_SIM_NSTATE] = { 0 }, d0[OSA_SIM_NSTATE], Fw[3];
        double U0[4] = { 0, 0, 0, 0 };
        osa_sim_vehicle vn = v;
        vn.rotor_inertia = 0.0;
        x0[OSA_S_A0] = 1.0;
        osa_plant_rigid_deriv(&vn, OSA_WIND_PAPER, t, U0, x0, d0);
        osa_sim_wind(OSA_WIND_PAPER, t, Fw);
        CHECK_NEAR(d0[OSA_S_R1], -v.wind_arm * Fw[0] / v.inertia[1], 1e-12, "wind pitch torque");
        CHECK_NEAR(d0[OSA_S_R0], v.wind_arm * Fw[1] / v.inertia[0], 1e-12, "wind roll torque");
    }
}

static void rigid_euler_rates(void)
{
    osa_sim_vehicle v;
    double xr[OSA_SIM_NSTATE], dxr[OSA_SIM_NSTATE], e[3], er[3];
    int k;
    carrying(&v);
    rigid_tilted(&v, xr, dxr);
    /* Euler rates of the rigid plant: d/dt of the angles of q, by central differences */
    {
        double W[3] = { 0.4, -0.7, 1.1 }, xa[OSA_SIM_NSTATE], d[OSA_SIM_NSTATE], h = 1e-6;
        double ea[3], eb[3], tmp[3];
        osa_sim_vehicle vz = v;
        double U0[4] = { 0, 0, 0, 0 };
        vz.gravity = 0.0;
        vz.rotor_inertia = 0.0;
        vz.motor_tau = 0.0;
        for (k = 0; k < 3; k++) xr[OSA_S_R0 + k] = W[k];
        osa_plant_euler(OSA_PLANT_RIGID, xr, e, er);
        osa_plant_rigid_deriv(&vz, OSA_WIND_NONE, 0.0, U0, xr, d);
        memcpy(xa, xr, sizeof xa);
        for (k = 0; k < 4; k++) xa[OSA_S_A0 + k] = xr[OSA_S_A0 + k] + h * d[OSA_S_A0 + k];
        osa_plant_euler(OSA_PLANT_RIGID, xa, ea, tmp);
        for (k = 0; k < 4; k++) xa[OSA_S_A0 + k] = xr[OSA_S_A0 + k] - h * d[OSA_S_A0 + k];
        osa_plant_euler(OSA_PLANT_RIGID, xa, eb, tmp);
        for (k = 0; k < 3; k++) CHECK_NEAR(er[k], (ea[k] - eb[k]) / (2 * h), 1e-7, "Euler rate");
    }
}

static void payload_release_and_mass(void)
{
    osa_sim_vehicle v;
    double M, g;
    int k;
    carrying(&v);
    M = v.mass;
    g = v.gravity;
    /* payload weight released: z'' jumps by L / M; payload mass: (M + m_L) */
    {
        osa_sim_vehicle vw = v, vm = v;
        double x0[OSA_SIM_NSTATE] = { 0 }, d0[OSA_SIM_NSTATE], Uh[4] = { 10.0, 0, 0, 0 };
        x0[OSA_S_A0] = 1.0;
        for (k = 0; k < 4; k++) x0[OSA_S_W1 + k] = sqrt(10.0 / (4.0 * v.thrust_factor));
        vw.payload_release_time = 5.0;
        osa_plant_rigid_deriv(&vw, OSA_WIND_NONE, 4.9, Uh, x0, d0);
        CHECK_NEAR(d0[OSA_S_VZ], (10.0 - L) / M - g, 1e-12, "rigid z'' with weight");
        osa_plant_rigid_deriv(&vw, OSA_WIND_NONE, 5.0, Uh, x0, d0);
        CHECK_NEAR(d0[OSA_S_VZ], 10.0 / M - g, 1e-12, "rigid z'' after release");
        vm.payload_kind = OSA_PAYLOAD_MASS;
        vm.payload = 0.3;
        vm.payload_arm = 0.2;
        vm.payload_release_time = 5.0;
        CHECK_NEAR(osa_sim_payload_weight(&vm, 1.0), 0.3 * g, 1e-15, "mass payload weight");
        CHECK(osa_sim_payload_weight(&vm, 5.0) == 0.0, "released payload weighs");
        osa_plant_rigid_deriv(&vm, OSA_WIND_NONE, 1.0, Uh, x0, d0);
        CHECK_NEAR(d0[OSA_S_VZ], 10.0 / (M + 0.3) - g, 1e-12, "rigid z'' with mass");
        x0[OSA_S_A0] = 0.0; /* paper: Euler angles in the attitude slots, level */
        osa_plant_paper_deriv(&vm, OSA_WIND_NONE, 1.0, Uh, x0, d0); /* paper: L = m_L g */
        CHECK_NEAR(d0[OSA_S_VZ], 10.0 / M - g - 0.3 * g / M, 1e-12, "paper z'' with mass");
        /* roll torque l U2 about the combined CoG: Ix + M m_L eps^2 / (M + m_L) (parallel axes) */
        {
            double w2[4], Ur[4] = { 10.0, 0.5, 0, 0 }, x1[OSA_SIM_NSTATE] = { 0 },
                          mu = M * 0.3 / (M + 0.3);
            osa_sim_vehicle vr = vm;
            vr.rotor_inertia = 0.0;
            x1[OSA_S_A0] = 1.0;
            osa_sim_mixer_inverse(&vr, Ur, w2);
            for (k = 0; k < 4; k++) x1[OSA_S_W1 + k] = sqrt(w2[k]);
            osa_plant_rigid_deriv(&vr, OSA_WIND_NONE, 1.0, Ur, x1, d0);
            CHECK_NEAR(d0[OSA_S_R0], v.arm_length * 0.5 / (v.inertia[0] + mu * 0.04), 1e-9,
                       "roll accel with payload mass");
            /* the vehicle point (above the combined CoG) accelerates along -y
             * with the rotation: a_v = a_c - dOmega x c, c = (0, 0, -m_L eps/(M + m_L)) */
            CHECK_NEAR(d0[OSA_S_VY], -d0[OSA_S_R0] * 0.3 * 0.2 / (M + 0.3), 1e-9,
                       "vehicle point acceleration");
            osa_plant_rigid_deriv(&vr, OSA_WIND_NONE, 6.0, Ur, x1, d0);
            CHECK_NEAR(d0[OSA_S_R0], v.arm_length * 0.5 / v.inertia[0], 1e-9,
                       "roll accel after release");
        }
    }
}

static const check_case cases[] = {
    CASE(paper_wind_forces),       CASE(paper_translational_acceleration),
    CASE(rigid_agrees_with_paper), CASE(wind_torque_signs),
    CASE(rigid_euler_rates),       CASE(payload_release_and_mass),
};

int main(void) { return check_run("test_sim_translation", cases, CHECK_NCASES(cases)); }
