/* Plant "rigid" (model.md §1b) for a block of OSA_SIM_LANES vehicles at once: the
 * vector path's form of osa_plant_rigid_step_w (plant_rigid.c, where the model is
 * explained), as loops over the lanes of a component-major block. The same RK4 on the
 * body with the rotor slots carried by the exact motor lag, the same ground rule and
 * quaternion normalisation; the mass properties of both payload states, the lag's
 * decay factors and the reciprocals come from osa_rigid_block (derived once per tick).
 * Determinism and instruction sets: as plant_paper_block.c. */
#include <math.h>
#include "plant.h"
#include "vmath.h"

#define NL OSA_SIM_LANES

/* §1b right-hand side of the body (components 0..OSA_S_R2) for lanes [0, nl); the rotor
 * speeds are x's rotor slots; mass properties of payload state on[l] (0 carried, 1 not). */
OSA_VM_INLINE void rhs(const osa_rigid_block *b, const double (*F)[NL], const int64_t *on,
                       const double (*x)[NL], double (*d)[NL], int with_wind, int nl)
{
    int l, i;
    for (l = 0; l < nl; l++) {
        const int s = on[l] ? 0 : 1;
        const double w = x[OSA_S_A0][l], qx = x[OSA_S_A1][l], qy = x[OSA_S_A2][l],
                     qz = x[OSA_S_A3][l];
        const double W0 = x[OSA_S_R0][l], W1 = x[OSA_S_R1][l], W2 = x[OSA_S_R2][l];
        const double m_inv = s ? b->inv_mass[1][l] : b->inv_mass[0][l];
        const double J0 = s ? b->J[1][0][l] : b->J[0][0][l], J1 = s ? b->J[1][1][l] : b->J[0][1][l],
                     J2 = s ? b->J[1][2][l] : b->J[0][2][l];
        const double cz = s ? 0.0 : b->cz[l], L = s ? 0.0 : b->weight[l];
        /* R of the quaternion (plant_rigid.c quat_to_R) */
        const double R00 = 1 - 2 * (qy * qy + qz * qz), R01 = 2 * (qx * qy - w * qz),
                     R02 = 2 * (qx * qz + w * qy), R10 = 2 * (qx * qy + w * qz),
                     R11 = 1 - 2 * (qx * qx + qz * qz), R12 = 2 * (qy * qz - w * qx),
                     R20 = 2 * (qx * qz - w * qy), R21 = 2 * (qy * qz + w * qx),
                     R22 = 1 - 2 * (qx * qx + qy * qy);
        double Fx = 0.0, Fy = 0.0, Fz = 0.0, T = 0.0, tau0 = 0.0, tau1 = 0.0, tau2 = 0.0;
        double Omega_r = 0.0, hz, rz, dW0, dW1, dW2, ax, ay, az, a0, a1, a2;
        if (with_wind) {
            Fx = F[0][l];
            Fy = F[1][l];
            Fz = F[2][l];
        }
        /* rotors: thrust alpha w^2 along body z at (x_i, y_i, -cz) from the CoG, reaction
         * torque -spin beta w^2 about body z */
        for (i = 0; i < 4; i++) {
            const double om = x[OSA_S_W1 + i][l], om2 = om * om, f = b->thrust_factor[l] * om2;
            tau0 += b->rotor_y[i][l] * f;
            tau1 -= b->rotor_x[i][l] * f;
            tau2 -= b->spin[i][l] * b->drag_factor[l] * om2;
            T += f;
            Omega_r += b->spin[i][l] * om;
        }
        if (with_wind) {
            /* wind at rho_F = (0, 0, -eps - cz) from the CoG: rho_F x (R^T F) */
            const double fb0 = R00 * Fx + R10 * Fy + R20 * Fz, fb1 = R01 * Fx + R11 * Fy + R21 * Fz;
            rz = -b->wind_arm[l] - cz;
            tau0 -= rz * fb1;
            tau1 += rz * fb0;
        }
        /* Omega x J Omega and Omega x (0, 0, J_r Omega_r) */
        hz = b->rotor_inertia[l] * Omega_r;
        dW0 = (tau0 - (W1 * (J2 * W2) - W2 * (J1 * W1)) - W1 * hz) / J0;
        dW1 = (tau1 - (W2 * (J0 * W0) - W0 * (J2 * W2)) + W0 * hz) / J1;
        dW2 = (tau2 - (W0 * (J1 * W1) - W1 * (J0 * W0))) / J2;
        ax = (R02 * T + Fx) * m_inv;
        ay = (R12 * T + Fy) * m_inv;
        az = (R22 * T + Fz - L) * m_inv - b->gravity[l];
        /* from the combined CoG c = (0, 0, cz) to the vehicle point:
         * a -= R (dOmega x c + Omega x (Omega x c)); all 0 when cz = 0 */
        a0 = dW1 * cz + W2 * (W0 * cz);
        a1 = -dW0 * cz + W2 * (W1 * cz);
        a2 = -W0 * (W0 * cz) - W1 * (W1 * cz);
        ax -= R00 * a0 + R01 * a1 + R02 * a2;
        ay -= R10 * a0 + R11 * a1 + R12 * a2;
        az -= R20 * a0 + R21 * a1 + R22 * a2;
        d[OSA_S_X][l] = x[OSA_S_VX][l];
        d[OSA_S_Y][l] = x[OSA_S_VY][l];
        d[OSA_S_Z][l] = x[OSA_S_VZ][l];
        d[OSA_S_VX][l] = ax;
        d[OSA_S_VY][l] = ay;
        d[OSA_S_VZ][l] = az;
        /* q' = 1/2 q (x) (0, Omega) */
        d[OSA_S_A0][l] = 0.5 * (-qx * W0 - qy * W1 - qz * W2);
        d[OSA_S_A1][l] = 0.5 * (w * W0 + qy * W2 - qz * W1);
        d[OSA_S_A2][l] = 0.5 * (w * W1 - qx * W2 + qz * W0);
        d[OSA_S_A3][l] = 0.5 * (w * W2 + qx * W1 - qy * W0);
        d[OSA_S_R0][l] = dW0;
        d[OSA_S_R1][l] = dW1;
        d[OSA_S_R2][l] = dW2;
    }
}

#define BODY_SLOTS OSA_S_W1

OSA_VM_INLINE double clamp(double om, double lo, double hi)
{
    om = om > hi ? hi : om;
    return om < lo ? lo : om;
}

/* Lanes in contact keep their body where it is: x's values over the stage's sums in xs
 * (rare; a select inside the sums' loops made GCC branch lane by lane, scalar code). */
OSA_VM_INLINE void hold_contact(double (*xs)[NL], const double (*x)[NL], const int64_t *contact,
                                int nl)
{
    int k, l;
    for (l = 0; l < nl; l++)
        if (contact[l])
            for (k = 0; k < BODY_SLOTS; k++) xs[k][l] = x[k][l];
}

OSA_VM_INLINE void step(const osa_rigid_block *b, const double (*F)[3][NL], int ground, double t,
                        double dt, double (*x)[NL], int with_wind, int nl)
{
    double k1[BODY_SLOTS][NL], k2[BODY_SLOTS][NL], k3[BODY_SLOTS][NL], k4[BODY_SLOTS][NL],
        xs[OSA_SIM_NSTATE][NL], om_half[4][NL], om_end[4][NL];
    int64_t on[NL], contact[NL];
    const double half = 0.5 * dt, sixth = dt / 6.0;
    int k, l;
    for (l = 0; l < nl; l++) /* held over the step: a release is a step boundary */
        on[l] = t < b->release_time[l] - OSA_SIM_RELEASE_TOL;
    /* the exact motor lag (plant_rigid.c rotor_lag_exact); tau_m = 0: the command */
    for (k = 0; k < 4; k++)
        for (l = 0; l < nl; l++) {
            const double cmd = b->omega_cmd[k][l], lo = b->omega_min[l], hi = b->omega_max[l];
            const double gap = clamp(x[OSA_S_W1 + k][l], lo, hi) - cmd;
            const int lag = b->lagged[l] != 0.0;
            x[OSA_S_W1 + k][l] = lag ? cmd + gap : cmd;
            om_half[k][l] = lag ? clamp(cmd + gap * b->decay_half[l], lo, hi) : cmd;
            om_end[k][l] = lag ? clamp(cmd + gap * b->decay[l], lo, hi) : cmd;
        }

    rhs(b, with_wind ? F[0] : 0, on, (const double (*)[NL])x, k1, with_wind, nl);
    /* ground contact, decided from the step's start: z = 0, velocity and rates 0, and the
     * body stays where it is (only the rotors move) */
    for (l = 0; l < nl; l++)
        contact[l] = (int64_t)(ground != 0) & (x[OSA_S_Z][l] <= 0.0) & (x[OSA_S_VZ][l] <= 0.0) &
                     (k1[OSA_S_VZ][l] <= 0.0);
    for (k = 0; k < BODY_SLOTS; k++) {
        const int zeroed = k == OSA_S_Z || (k >= OSA_S_VX && k <= OSA_S_VZ) || k >= OSA_S_R0;
        for (l = 0; l < nl; l++) x[k][l] = contact[l] && zeroed ? 0.0 : x[k][l];
    }
    for (k = 0; k < BODY_SLOTS; k++)
        for (l = 0; l < nl; l++) xs[k][l] = x[k][l] + half * k1[k][l];
    hold_contact(xs, (const double (*)[NL])x, contact, nl);
    for (k = 0; k < 4; k++)
        for (l = 0; l < nl; l++) xs[OSA_S_W1 + k][l] = om_half[k][l];
    rhs(b, with_wind ? F[1] : 0, on, (const double (*)[NL])xs, k2, with_wind, nl);
    for (k = 0; k < BODY_SLOTS; k++)
        for (l = 0; l < nl; l++) xs[k][l] = x[k][l] + half * k2[k][l];
    hold_contact(xs, (const double (*)[NL])x, contact, nl);
    rhs(b, with_wind ? F[1] : 0, on, (const double (*)[NL])xs, k3, with_wind, nl);
    for (k = 0; k < BODY_SLOTS; k++)
        for (l = 0; l < nl; l++) xs[k][l] = x[k][l] + dt * k3[k][l];
    hold_contact(xs, (const double (*)[NL])x, contact, nl);
    for (k = 0; k < 4; k++)
        for (l = 0; l < nl; l++) xs[OSA_S_W1 + k][l] = om_end[k][l];
    rhs(b, with_wind ? F[2] : 0, on, (const double (*)[NL])xs, k4, with_wind, nl);
    for (k = 0; k < BODY_SLOTS; k++)
        for (l = 0; l < nl; l++)
            xs[k][l] = x[k][l] + sixth * (k1[k][l] + 2.0 * k2[k][l] + 2.0 * k3[k][l] + k4[k][l]);
    hold_contact(xs, (const double (*)[NL])x, contact, nl);
    for (k = 0; k < BODY_SLOTS; k++)
        for (l = 0; l < nl; l++) x[k][l] = xs[k][l];
    for (k = 0; k < 4; k++)
        for (l = 0; l < nl; l++) x[OSA_S_W1 + k][l] = om_end[k][l];
    for (l = 0; l < nl; l++) {
        const double q0 = x[OSA_S_A0][l], q1 = x[OSA_S_A1][l], q2 = x[OSA_S_A2][l],
                     q3 = x[OSA_S_A3][l];
        const double qn = sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3);
        /* q / qn, or q itself if qn is not positive (q / 1 is q exactly): no division under a
         * select, which GCC will not make vector code */
        const double scale = qn > 0.0 ? qn : 1.0;
        const int64_t landed = (int64_t)(ground != 0) & (x[OSA_S_Z][l] < 0.0);
        x[OSA_S_A0][l] = q0 / scale;
        x[OSA_S_A1][l] = q1 / scale;
        x[OSA_S_A2][l] = q2 / scale;
        x[OSA_S_A3][l] = q3 / scale;
        x[OSA_S_Z][l] = landed ? 0.0 : x[OSA_S_Z][l]; /* inelastic landing */
        x[OSA_S_VZ][l] = (landed & (x[OSA_S_VZ][l] < 0.0)) ? 0.0 : x[OSA_S_VZ][l];
    }
}

/* A short block as plain scalar loops (as plant_paper_block.c short_block). */
OSA_SIM_SCALAR_LOOPS static void short_block(const osa_rigid_block *b, const double (*F)[3][NL],
                                             int ground, double t, double dt, double (*x)[NL],
                                             int lanes)
{
    if (F)
        step(b, F, ground, t, dt, x, 1, lanes);
    else
        step(b, 0, ground, t, dt, x, 0, lanes);
}

OSA_SIM_CLONES
void osa_plant_rigid_block_step(const osa_rigid_block *b, const double (*F)[3][OSA_SIM_LANES],
                                int ground, double t, double dt, double (*x)[OSA_SIM_LANES],
                                int lanes)
{
    if (lanes == NL) { /* as osa_plant_paper_block_step */
        if (F)
            step(b, F, ground, t, dt, x, 1, NL);
        else
            step(b, 0, ground, t, dt, x, 0, NL);
    } else {
        short_block(b, F, ground, t, dt, x, lanes);
    }
}
