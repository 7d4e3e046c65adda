/* Plant "paper", model.md §1a: the Euler-angle model of the paper's simulations,
 * U applied directly, plus the payload weight L(t), wind (§1c) and ground.
 * Also the helpers both plants share (inverse mixer, payload, Euler R). */
#include <math.h>
#include "plant.h"

void osa_sim_mixer_init(osa_sim_mixer *mx, const osa_sim_vehicle *v)
{
    osa_real N[4][4], N_inv[4][4]; /* the core's type (double, but for the QEMU recorder) */
    int i, j;
    osa_mixer_unit_rows(v->rotor, v->arm_length, N);
    osa_mixer_invert(N, N_inv);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) mx->N_inv[i][j] = (double)N_inv[i][j];
    mx->thrust_factor = v->thrust_factor;
    mx->drag_factor = v->drag_factor;
}

/* Each row sums the collective terms (thrust and yaw) first, then roll and
 * pitch: for the plus layout, whose N_inv holds only 0, +-1/4 and +-1/2
 * (exact), this is the paper's closed form bit for bit, w1 = ((S - D)/2 -
 * U3/alpha)/2 with S = U1/alpha, D = U4/beta, and so on. */
void osa_sim_mixer_apply(const osa_sim_mixer *mx, const double U[4], double w_sq[4])
{
    const double (*Ni)[4] = mx->N_inv;
    double u[4];
    int i;
    u[0] = U[0] / mx->thrust_factor;
    u[1] = U[1] / mx->thrust_factor;
    u[2] = U[2] / mx->thrust_factor;
    u[3] = U[3] / mx->drag_factor;
    for (i = 0; i < 4; i++)
        w_sq[i] = Ni[i][0] * u[0] + Ni[i][3] * u[3] + Ni[i][1] * u[1] + Ni[i][2] * u[2];
}

double osa_sim_net_rotor_speed(const osa_sim_vehicle *v, const double omega[4])
{
    osa_real om[4];
    int i;
    for (i = 0; i < 4; i++) om[i] = (osa_real)omega[i];
    return (double)osa_mixer_net_rotor_speed(v->rotor, om);
}

void osa_sim_mixer_inverse(const osa_sim_vehicle *v, const double U[4], double w_sq[4])
{
    osa_sim_mixer mx;
    osa_sim_mixer_init(&mx, v);
    osa_sim_mixer_apply(&mx, U, w_sq);
}

void osa_sim_mixer_inverse_n(const osa_sim_vehicle *v, size_t n, const double *U, double *w_sq)
{
    osa_sim_mixer mx;
    size_t k;
    osa_sim_mixer_init(&mx, v);
    for (k = 0; k < n; k++) osa_sim_mixer_apply(&mx, U + 4 * k, w_sq + 4 * k);
}

int osa_sim_payload_attached(const osa_sim_vehicle *v, double t)
{
    return t < v->payload_release_time - OSA_SIM_RELEASE_TOL;
}

double osa_sim_payload_weight(const osa_sim_vehicle *v, double t)
{
    if (!osa_sim_payload_attached(v, t)) return 0.0;
    return v->payload_kind == OSA_PAYLOAD_MASS ? v->payload * v->gravity : v->payload;
}

/* R = Rz(psi) Ry(theta) Rx(phi) from the cosines and sines of the angles. */
static void rotation_of(double cf, double sf, double ct, double st, double cp, double sp,
                        double R[3][3])
{
    R[0][0] = cp * ct;
    R[0][1] = cp * st * sf - sp * cf;
    R[0][2] = cp * st * cf + sp * sf;
    R[1][0] = sp * ct;
    R[1][1] = sp * st * sf + cp * cf;
    R[1][2] = sp * st * cf - cp * sf;
    R[2][0] = -st;
    R[2][1] = ct * sf;
    R[2][2] = ct * cf;
}

/* Rotor speeds of the held command: inverse mixer, w^2 < 0 -> 0 (§1a has no limits). */
static void paper_rotors(const osa_sim_mixer *mx, const double U[4], double om[4])
{
    double w[4];
    int i;
    osa_sim_mixer_apply(mx, U, w);
    for (i = 0; i < 4; i++) om[i] = w[i] > 0.0 ? sqrt(w[i]) : 0.0;
}

/* §1a right-hand side; wind at t_wind, payload weight L held by the caller. */
static void paper_rhs(const osa_sim_vehicle *v, const osa_sim_wind_ctx *wind, double t_wind,
                      double L, const double U[4], double Omega_r, const double x[OSA_SIM_NSTATE],
                      double dx[OSA_SIM_NSTATE])
{
    const double M = v->mass, Ix = v->inertia[0], Iy = v->inertia[1], Iz = v->inertia[2];
    const double Jr = v->rotor_inertia, l = v->arm_length;
    double phi = x[OSA_S_A0], th = x[OSA_S_A1], psi = x[OSA_S_A2];
    double dphi = x[OSA_S_R0], dth = x[OSA_S_R1], dpsi = x[OSA_S_R2];
    double cf = cos(phi), sf = sin(phi), ct = cos(th), st = sin(th), cp = cos(psi), sp = sin(psi);
    double F[3], R[3][3], Fb[3], tau[3];
    int k;

    osa_sim_wind_ctx_force(wind, t_wind, F);
    for (k = 0; k < 3; k++) F[k] *= v->wind_scale;
    /* tau = rho_F x (R^T F), rho_F = (0, 0, -eps) */
    rotation_of(cf, sf, ct, st, cp, sp, R); /* the trig above, not computed twice */
    for (k = 0; k < 3; k++) Fb[k] = R[0][k] * F[0] + R[1][k] * F[1] + R[2][k] * F[2];
    tau[0] = v->wind_arm * Fb[1];
    tau[1] = -v->wind_arm * Fb[0];
    tau[2] = 0.0;

    for (k = 0; k < OSA_SIM_NSTATE; k++) dx[k] = 0.0;
    dx[OSA_S_X] = x[OSA_S_VX];
    dx[OSA_S_Y] = x[OSA_S_VY];
    dx[OSA_S_Z] = x[OSA_S_VZ];
    dx[OSA_S_VX] = (cf * st * cp + sf * sp) * U[0] / M + F[0] / M;
    dx[OSA_S_VY] = (cf * st * sp - sf * cp) * U[0] / M + F[1] / M;
    dx[OSA_S_VZ] = cf * ct * U[0] / M - v->gravity - L / M + F[2] / M;
    dx[OSA_S_A0] = dphi;
    dx[OSA_S_A1] = dth;
    dx[OSA_S_A2] = dpsi;
    dx[OSA_S_R0] =
        dth * dpsi * (Iy - Iz) / Ix - (Jr / Ix) * dth * Omega_r + (l / Ix) * U[1] + tau[0] / Ix;
    dx[OSA_S_R1] =
        dphi * dpsi * (Iz - Ix) / Iy + (Jr / Iy) * dphi * Omega_r + (l / Iy) * U[2] + tau[1] / Iy;
    dx[OSA_S_R2] = dphi * dth * (Ix - Iy) / Iz + U[3] / Iz + tau[2] / Iz;
}

void osa_plant_paper_deriv(const osa_sim_vehicle *v, osa_wind_kind wind, double t,
                           const double U[4], const double x[OSA_SIM_NSTATE],
                           double dx[OSA_SIM_NSTATE])
{
    double om[4];
    osa_sim_wind_ctx w = osa_sim_wind_ctx_of(wind);
    osa_sim_mixer mx;
    osa_sim_mixer_init(&mx, v);
    paper_rotors(&mx, U, om);
    paper_rhs(v, &w, t, osa_sim_payload_weight(v, t), U, osa_sim_net_rotor_speed(v, om), x, dx);
}

/* Ground rule (both plants, §1b), decided once per step from the state at
 * its start so RK4 never sees a switching right-hand side:
 *  - contact if z <= 0, vz <= 0 and the free vertical acceleration <= 0:
 *    the ground supplies the normal force and friction holds the vehicle, so
 *    z = 0, velocity and rates are zeroed and the step leaves position,
 *    attitude and rates unchanged (rotor states still evolve);
 *  - otherwise a free RK4 step; if it ends below z = 0 the landing is
 *    inelastic: z = 0, vz = 0 (the next step then decides contact). */
void osa_plant_paper_step(const osa_sim_vehicle *v, osa_wind_kind wind, int ground, double t,
                          double dt, const double U[4], double x[OSA_SIM_NSTATE])
{
    osa_sim_wind_ctx w = osa_sim_wind_ctx_of(wind);
    osa_sim_mixer mx;
    osa_sim_mixer_init(&mx, v);
    osa_plant_paper_step_w(v, &mx, &w, ground, t, dt, U, x);
}

void osa_plant_paper_step_w(const osa_sim_vehicle *v, const osa_sim_mixer *mx,
                            const osa_sim_wind_ctx *wind, int ground, double t, double dt,
                            const double U[4], double x[OSA_SIM_NSTATE])
{
    double om[4], Omega_r, L, k1[OSA_SIM_NSTATE], k2[OSA_SIM_NSTATE], k3[OSA_SIM_NSTATE],
        k4[OSA_SIM_NSTATE], xs[OSA_SIM_NSTATE];
    int k;

    paper_rotors(mx, U, om);
    for (k = 0; k < 4; k++) x[OSA_S_W1 + k] = om[k];
    Omega_r = osa_sim_net_rotor_speed(v, om);
    L = osa_sim_payload_weight(v, t); /* held over the step: a release is a step boundary */

    paper_rhs(v, wind, t, L, U, Omega_r, x, k1);
    if (ground && x[OSA_S_Z] <= 0.0 && x[OSA_S_VZ] <= 0.0 && k1[OSA_S_VZ] <= 0.0) {
        x[OSA_S_Z] = 0.0;
        x[OSA_S_VX] = x[OSA_S_VY] = x[OSA_S_VZ] = 0.0;
        x[OSA_S_R0] = x[OSA_S_R1] = x[OSA_S_R2] = 0.0;
        return;
    }
    for (k = 0; k < OSA_SIM_NSTATE; k++) xs[k] = x[k] + 0.5 * dt * k1[k];
    paper_rhs(v, wind, t + 0.5 * dt, L, U, Omega_r, xs, k2);
    for (k = 0; k < OSA_SIM_NSTATE; k++) xs[k] = x[k] + 0.5 * dt * k2[k];
    paper_rhs(v, wind, t + 0.5 * dt, L, U, Omega_r, xs, k3);
    for (k = 0; k < OSA_SIM_NSTATE; k++) xs[k] = x[k] + dt * k3[k];
    paper_rhs(v, wind, t + dt, L, U, Omega_r, xs, k4);
    for (k = 0; k < OSA_SIM_NSTATE; k++)
        x[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    if (ground && x[OSA_S_Z] < 0.0) {
        x[OSA_S_Z] = 0.0;
        if (x[OSA_S_VZ] < 0.0) x[OSA_S_VZ] = 0.0;
    }
}
