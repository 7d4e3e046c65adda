/* Plant "paper" (model.md §1a) for a block of OSA_SIM_LANES vehicles at once: the
 * vector path of the simulator (docs/design.md). The same RK4 step and ground rule
 * as osa_plant_paper_step_w, written as loops over the lanes of a component-major
 * block (x[k][lane]) so that each loop is one vector instruction stream; the RK4
 * runs over the 12 flight components only (the rotor slots hold the command's
 * speeds), the right-hand side is inlined, the quotients by M and I come from the
 * block's reciprocals (osa_paper_block), and sin/cos are vmath.h's.
 *
 * Every lane runs the same operations whatever the other lanes hold, and every
 * operation is a correctly rounded IEEE one (no contraction, no reassociation), so a
 * lane computes the same bits in a vector register of any width or in a scalar one:
 * vehicle i's result does not depend on the block it sits in nor on how many lanes the
 * block has (determinism over N, threads and chunking). Built for AVX-512, AVX2 and baseline x86-64
 * and chosen at load time (OSA_SIM_CLONES in plant.h); without contraction into FMA the three give
 * the same bits. */
#include <math.h>
#include "plant.h"
#include "vmath.h"

#define NL OSA_SIM_LANES

/* sin and cos of angle[l] for every lane; libm for the (never flown) |angle| > OSA_VM_TRIG_MAX,
 * looked for only when some lane was reduced. */
OSA_VM_INLINE void sincos_lanes(const double *angle, double *s, double *c, int nl)
{
    int l;
    if (!osa_vm_sincos_lanes(angle, s, c, nl)) return;
    for (l = 0; l < nl; l++)
        if (!(fabs(angle[l]) <= OSA_VM_TRIG_MAX)) {
            s[l] = sin(angle[l]);
            c[l] = cos(angle[l]);
        }
}

/* §1a right-hand side of the 12 flight components; F the world wind force per lane
 * (wind_scale applied) when with_wind, g_eff = g + L / M. */
OSA_VM_INLINE void rhs(const osa_paper_block *b, const double (*F)[NL], const double *g_eff,
                       const double (*x)[NL], double (*d)[NL], int with_wind, int nl)
{
    double sf[NL], cf[NL], st[NL], ct[NL], sp[NL], cp[NL];
    int64_t reduced = 0; /* one test for the three angles (a level vehicle's: none) */
    int l;
    for (l = 0; l < nl; l++)
        reduced |= osa_vm_needs_reduction(x[OSA_S_A0][l]) | osa_vm_needs_reduction(x[OSA_S_A1][l]) |
                   osa_vm_needs_reduction(x[OSA_S_A2][l]);
    if (!reduced)
        for (l = 0; l < nl; l++) {
            osa_vm_sincos_small(x[OSA_S_A0][l], &sf[l], &cf[l]);
            osa_vm_sincos_small(x[OSA_S_A1][l], &st[l], &ct[l]);
            osa_vm_sincos_small(x[OSA_S_A2][l], &sp[l], &cp[l]);
        }
    else {
        sincos_lanes(x[OSA_S_A0], sf, cf, nl);
        sincos_lanes(x[OSA_S_A1], st, ct, nl);
        sincos_lanes(x[OSA_S_A2], sp, cp, nl);
    }
    for (l = 0; l < nl; l++) {
        const double dphi = x[OSA_S_R0][l], dth = x[OSA_S_R1][l], dpsi = x[OSA_S_R2][l];
        /* third column of R = Rz(psi) Ry(theta) Rx(phi): the thrust direction */
        const double r02 = cf[l] * st[l] * cp[l] + sf[l] * sp[l];
        const double r12 = cf[l] * st[l] * sp[l] - sf[l] * cp[l];
        const double r22 = cf[l] * ct[l];
        const double a = b->thrust_acc[l];
        double ax = r02 * a, ay = r12 * a, az = r22 * a - g_eff[l];
        double roll = dth * dpsi * b->coupling[0][l] - b->gyro[0][l] * dth + b->torque_acc[0][l];
        double pitch = dphi * dpsi * b->coupling[1][l] + b->gyro[1][l] * dphi + b->torque_acc[1][l];
        double yaw = dphi * dth * b->coupling[2][l] + b->torque_acc[2][l];
        if (with_wind) {
            /* tau = rho_F x (R^T F), rho_F = (0, 0, -eps): Fb = first two rows of R^T F */
            const double Fx = F[0][l], Fy = F[1][l], Fz = F[2][l], im = b->inv_mass[l];
            const double fb0 = cp[l] * ct[l] * Fx + sp[l] * ct[l] * Fy - st[l] * Fz;
            const double fb1 = (cp[l] * st[l] * sf[l] - sp[l] * cf[l]) * Fx +
                               (sp[l] * st[l] * sf[l] + cp[l] * cf[l]) * Fy + ct[l] * sf[l] * Fz;
            ax += Fx * im;
            ay += Fy * im;
            az += Fz * im;
            roll += b->wind_arm_inertia[0][l] * fb1;
            pitch -= b->wind_arm_inertia[1][l] * fb0;
        }
        d[OSA_S_X][l] = x[OSA_S_VX][l];
        d[OSA_S_Y][l] = x[OSA_S_VY][l];
        d[OSA_S_Z][l] = x[OSA_S_VZ][l];
        d[OSA_S_VX][l] = ax;
        d[OSA_S_VY][l] = ay;
        d[OSA_S_VZ][l] = az;
        d[OSA_S_A0][l] = dphi;
        d[OSA_S_A1][l] = dth;
        d[OSA_S_A2][l] = dpsi;
        d[OSA_S_A3][l] = 0.0; /* unused slot */
        d[OSA_S_R0][l] = roll;
        d[OSA_S_R1][l] = pitch;
        d[OSA_S_R2][l] = yaw;
    }
}

/* The flight components RK4 integrates: x y z vx vy vz phi theta psi (A3 unused) rates. */
#define FLIGHT_SLOTS (OSA_S_R2 + 1)

OSA_VM_INLINE void step(const osa_paper_block *b, const double (*F)[3][NL], int ground, double t,
                        double dt, double (*x)[NL], int with_wind, int nl)
{
    double k1[FLIGHT_SLOTS][NL], k2[FLIGHT_SLOTS][NL], k3[FLIGHT_SLOTS][NL], k4[FLIGHT_SLOTS][NL],
        xs[FLIGHT_SLOTS][NL], g_eff[NL];
    int64_t contact[NL];
    const double half = 0.5 * dt, sixth = dt / 6.0;
    int k, l;
    for (l = 0; l < nl; l++) /* the payload is held over the step (a release is a step boundary) */
        g_eff[l] = b->gravity[l] +
                   (t < b->release_time[l] - OSA_SIM_RELEASE_TOL ? b->payload_acc[l] : 0.0);
    for (k = 0; k < 4; k++)
        for (l = 0; l < nl; l++) x[OSA_S_W1 + k][l] = b->omega[k][l];

    rhs(b, with_wind ? F[0] : 0, g_eff, (const double (*)[NL])x, k1, with_wind, nl);
    for (k = 0; k < FLIGHT_SLOTS; k++)
        for (l = 0; l < nl; l++) xs[k][l] = x[k][l] + half * k1[k][l];
    rhs(b, with_wind ? F[1] : 0, g_eff, (const double (*)[NL])xs, k2, with_wind, nl);
    for (k = 0; k < FLIGHT_SLOTS; k++)
        for (l = 0; l < nl; l++) xs[k][l] = x[k][l] + half * k2[k][l];
    rhs(b, with_wind ? F[1] : 0, g_eff, (const double (*)[NL])xs, k3, with_wind, nl);
    for (k = 0; k < FLIGHT_SLOTS; k++)
        for (l = 0; l < nl; l++) xs[k][l] = x[k][l] + dt * k3[k][l];
    rhs(b, with_wind ? F[2] : 0, g_eff, (const double (*)[NL])xs, k4, with_wind, nl);

    /* ground rule of osa_plant_paper_step_w, decided from the step's start: in contact
     * z = 0, velocity and rates 0, the rest kept; otherwise the RK4 step, and an
     * inelastic landing if it ends below the ground */
    for (l = 0; l < nl; l++) /* & rather than &&: no branch in the loop */
        contact[l] = (int64_t)(ground != 0) & (x[OSA_S_Z][l] <= 0.0) & (x[OSA_S_VZ][l] <= 0.0) &
                     (k1[OSA_S_VZ][l] <= 0.0);
    /* the RK4 sums as vector code over every lane (into xs), then a lane in contact takes the
     * ground rule's values instead (rare: a select in the same loop made GCC branch lane by
     * lane), then back into x */
    for (k = 0; k < FLIGHT_SLOTS; k++)
        for (l = 0; l < nl; l++)
            xs[k][l] = x[k][l] + sixth * (k1[k][l] + 2.0 * k2[k][l] + 2.0 * k3[k][l] + k4[k][l]);
    for (l = 0; l < nl; l++)
        if (contact[l])
            for (k = 0; k < FLIGHT_SLOTS; k++) {
                const int zeroed =
                    k == OSA_S_Z || (k >= OSA_S_VX && k <= OSA_S_VZ) || k >= OSA_S_R0;
                xs[k][l] = zeroed ? 0.0 : x[k][l];
            }
    for (k = 0; k < FLIGHT_SLOTS; k++)
        for (l = 0; l < nl; l++) x[k][l] = xs[k][l];
    for (l = 0; l < nl; l++) {
        const int64_t landed = (int64_t)(ground != 0) & !contact[l] & (x[OSA_S_Z][l] < 0.0);
        x[OSA_S_Z][l] = landed ? 0.0 : x[OSA_S_Z][l];
        x[OSA_S_VZ][l] = (landed & (x[OSA_S_VZ][l] < 0.0)) ? 0.0 : x[OSA_S_VZ][l];
    }
}

/* A short block (the batch's tail, a single vehicle) as plain scalar loops: the vectoriser's
 * masked and peeled forms of a loop of 1 to 7 lanes cost more than the lanes themselves (a
 * single vehicle ran 4 % below the scalar path). The same statements, so the same bits. */
OSA_SIM_SCALAR_LOOPS static void short_block(const osa_paper_block *b, const double (*F)[3][NL],
                                             int ground, double t, double dt, double (*x)[NL],
                                             int lanes)
{
    if (F)
        step(b, F, ground, t, dt, x, 1, lanes);
    else
        step(b, 0, ground, t, dt, x, 0, lanes);
}

OSA_SIM_CLONES
void osa_plant_paper_block_step(const osa_paper_block *b, const double (*F)[3][OSA_SIM_LANES],
                                int ground, double t, double dt, double (*x)[OSA_SIM_LANES],
                                int lanes)
{
    /* a full block with the lane count known to the compiler; a short one (the tail of
     * the batch, a single vehicle) runs the same statements over fewer lanes */
    if (lanes == NL) {
        if (F)
            step(b, F, ground, t, dt, x, 1, NL);
        else
            step(b, 0, ground, t, dt, x, 0, NL);
    } else {
        short_block(b, F, ground, t, dt, x, lanes);
    }
}
