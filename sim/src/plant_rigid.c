/* Plant "rigid", model.md §1b: Newton-Euler rigid body with a unit quaternion
 * (body->world), body rates, rotor speeds with first-order lag and limits,
 * forces and torques per rotor from the vehicle's rotor table (r x F, spin
 * reaction), Omega_r from its spins. */
#include <math.h>
#include "plant.h"

/* Mass properties of what is attached at a given time. The state's position
 * and velocity are always those of the vehicle's own CoG (no jump at
 * release); the dynamics are written about the combined CoG c and moved to
 * the vehicle point by a_v = a_c - R (dOmega x c + Omega x (Omega x c)).
 * Payload MASS m_L hangs at rho = (0, 0, -eps) from the vehicle's CoG:
 * combined CoG at c = m_L rho / (M + m_L);
 * inertia about c by parallel axes, J = I + M m_L/(M + m_L) (|rho|^2 1 - rho rho^T),
 * i.e. Ix, Iy grow by the reduced mass times eps^2, Iz unchanged (point mass). */
typedef struct {
    double m;    /* mass [kg] */
    double J[3]; /* principal inertia about the CoG [kg m^2] */
    double cz;   /* CoG offset from the vehicle's own CoG along body z [m] */
    double L;    /* extra weight force [N] (payload WEIGHT) */
} rigid_props;

static int mass_attached(const osa_sim_vehicle *v, double t)
{
    return v->payload_kind == OSA_PAYLOAD_MASS && v->payload > 0.0 &&
           osa_sim_payload_attached(v, t);
}

static void rigid_props_at(const osa_sim_vehicle *v, double t, rigid_props *p)
{
    p->m = v->mass;
    p->J[0] = v->inertia[0];
    p->J[1] = v->inertia[1];
    p->J[2] = v->inertia[2];
    p->cz = 0.0;
    p->L = 0.0;
    if (mass_attached(v, t)) {
        double mL = v->payload, mt = v->mass + mL, eps = v->payload_arm;
        p->m = mt;
        p->cz = -mL * eps / mt;
        p->J[0] += v->mass * mL / mt * eps * eps;
        p->J[1] += v->mass * mL / mt * eps * eps;
    } else if (v->payload_kind == OSA_PAYLOAD_WEIGHT) {
        p->L = osa_sim_payload_weight(v, t);
    }
}

static void quat_to_R(const double *q, double R[3][3])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0][0] = 1 - 2 * (y * y + z * z);
    R[0][1] = 2 * (x * y - w * z);
    R[0][2] = 2 * (x * z + w * y);
    R[1][0] = 2 * (x * y + w * z);
    R[1][1] = 1 - 2 * (x * x + z * z);
    R[1][2] = 2 * (y * z - w * x);
    R[2][0] = 2 * (x * z - w * y);
    R[2][1] = 2 * (y * z + w * x);
    R[2][2] = 1 - 2 * (x * x + y * y);
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

void osa_plant_rigid_rotor_command_m(const osa_sim_vehicle *v, const osa_sim_mixer *mx,
                                     const double U[4], double omega[4])
{
    double w[4];
    int i;
    osa_sim_mixer_apply(mx, U, w);
    for (i = 0; i < 4; i++) {
        double o = w[i] > 0.0 ? sqrt(w[i]) : 0.0;
        if (o > v->omega_max) o = v->omega_max;
        if (o < v->omega_min) o = v->omega_min;
        omega[i] = o;
    }
}

void osa_plant_rigid_rotor_command(const osa_sim_vehicle *v, const double U[4], double omega[4])
{
    osa_sim_mixer mx;
    osa_sim_mixer_init(&mx, v);
    osa_plant_rigid_rotor_command_m(v, &mx, U, omega);
}

static void rigid_rhs(const osa_sim_vehicle *v, const rigid_props *p, const osa_sim_wind_ctx *wind,
                      double t_wind, const double om_cmd[4], const double x[OSA_SIM_NSTATE],
                      double dx[OSA_SIM_NSTATE])
{
    const double *q = x + OSA_S_A0, *W = x + OSA_S_R0;
    double R[3][3], F[3], Fb[3], T = 0.0, tau[3] = { 0.0, 0.0, 0.0 }, Omega_r;
    double rhoF[3], tw[3], JW[3], gyr[3], h[3], c[3], acc[3];
    int i, k;

    quat_to_R(q, R);
    osa_sim_wind_ctx_force(wind, t_wind, F);
    for (k = 0; k < 3; k++) F[k] *= v->wind_scale;
    for (k = 0; k < 3; k++) Fb[k] = R[0][k] * F[0] + R[1][k] * F[1] + R[2][k] * F[2];

    /* Rotors: thrust f = alpha w^2 along body z at r_i (taken about the CoG c),
     * reaction torque -spin beta w^2 about body z. */
    for (i = 0; i < 4; i++) {
        double om = x[OSA_S_W1 + i], f = v->thrust_factor * om * om;
        double r[3], Fi[3] = { 0.0, 0.0, 0.0 }, ti[3];
        r[0] = v->rotor[i].x;
        r[1] = v->rotor[i].y;
        r[2] = -p->cz;
        Fi[2] = f;
        cross(r, Fi, ti);
        for (k = 0; k < 3; k++) tau[k] += ti[k];
        tau[2] -= (double)v->rotor[i].spin * v->drag_factor * om * om;
        T += f;
    }
    Omega_r = osa_sim_net_rotor_speed(v, x + OSA_S_W1);
    /* Wind at rho_F, relative to the CoG. */
    rhoF[0] = 0.0;
    rhoF[1] = 0.0;
    rhoF[2] = -v->wind_arm - p->cz;
    cross(rhoF, Fb, tw);
    /* Omega x J Omega and the rotors' gyroscopic term Omega x (0, 0, J_r Omega_r). */
    for (k = 0; k < 3; k++) JW[k] = p->J[k] * W[k];
    cross(W, JW, gyr);
    h[0] = 0.0;
    h[1] = 0.0;
    h[2] = v->rotor_inertia * Omega_r;
    cross(W, h, c);

    for (k = 0; k < OSA_SIM_NSTATE; k++) dx[k] = 0.0;
    for (k = 0; k < 3; k++) dx[OSA_S_R0 + k] = (tau[k] - gyr[k] - c[k] + tw[k]) / p->J[k];
    /* Acceleration of the combined CoG, then of the vehicle point (c = (0, 0, cz)). */
    acc[0] = (R[0][2] * T + F[0]) / p->m;
    acc[1] = (R[1][2] * T + F[1]) / p->m;
    acc[2] = (R[2][2] * T + F[2] - p->L) / p->m - v->gravity;
    if (p->cz != 0.0) {
        double cv[3] = { 0.0, 0.0, 0.0 }, a1[3], wc[3], a2[3];
        cv[2] = p->cz;
        cross(dx + OSA_S_R0, cv, a1);
        cross(W, cv, wc);
        cross(W, wc, a2);
        for (k = 0; k < 3; k++)
            acc[k] -=
                R[k][0] * (a1[0] + a2[0]) + R[k][1] * (a1[1] + a2[1]) + R[k][2] * (a1[2] + a2[2]);
    }
    dx[OSA_S_X] = x[OSA_S_VX];
    dx[OSA_S_Y] = x[OSA_S_VY];
    dx[OSA_S_Z] = x[OSA_S_VZ];
    dx[OSA_S_VX] = acc[0];
    dx[OSA_S_VY] = acc[1];
    dx[OSA_S_VZ] = acc[2];
    /* q' = 1/2 q (x) (0, Omega) */
    dx[OSA_S_A0] = 0.5 * (-q[1] * W[0] - q[2] * W[1] - q[3] * W[2]);
    dx[OSA_S_A1] = 0.5 * (q[0] * W[0] + q[2] * W[2] - q[3] * W[1]);
    dx[OSA_S_A2] = 0.5 * (q[0] * W[1] - q[1] * W[2] + q[3] * W[0]);
    dx[OSA_S_A3] = 0.5 * (q[0] * W[2] + q[1] * W[1] - q[2] * W[0]);
    if (v->motor_tau > 0.0)
        for (i = 0; i < 4; i++) dx[OSA_S_W1 + i] = (om_cmd[i] - x[OSA_S_W1 + i]) / v->motor_tau;
}

/* Motor lag w' = (w_cmd - w) / tau_m with w_cmd held over the step, solved
 * exactly: w(s) = w_cmd + (w(0) - w_cmd) e^(-s / tau_m). No stability limit on
 * dt / tau_m (RK4 at dt_plant diverged once tau_m < dt / 2.785), and the rotor
 * state stays in [omega_min, omega_max], a convex combination of two speeds
 * inside it (clamped as well against round-off). tau_m = 0: instantaneous
 * motors. Fills the speeds at the step's middle and end; sets x's rotors to the
 * start value. */
static double clamp_rotor(const osa_sim_vehicle *v, double om)
{
    if (om > v->omega_max) om = v->omega_max;
    if (om < v->omega_min) om = v->omega_min;
    return om;
}

static void rotor_lag_exact(const osa_sim_vehicle *v, double dt, const double om_cmd[4],
                            double x[OSA_SIM_NSTATE], double om_half[4], double om_end[4])
{
    int k;
    if (!(v->motor_tau > 0.0)) {
        for (k = 0; k < 4; k++) x[OSA_S_W1 + k] = om_half[k] = om_end[k] = om_cmd[k];
        return;
    }
    {
        const double decay_half = exp(-0.5 * dt / v->motor_tau), decay = exp(-dt / v->motor_tau);
        for (k = 0; k < 4; k++) {
            const double gap = clamp_rotor(v, x[OSA_S_W1 + k]) - om_cmd[k];
            x[OSA_S_W1 + k] = om_cmd[k] + gap;
            om_half[k] = clamp_rotor(v, om_cmd[k] + gap * decay_half);
            om_end[k] = clamp_rotor(v, om_cmd[k] + gap * decay);
        }
    }
}

void osa_plant_rigid_deriv(const osa_sim_vehicle *v, osa_wind_kind wind, double t,
                           const double U[4], const double x[OSA_SIM_NSTATE],
                           double dx[OSA_SIM_NSTATE])
{
    rigid_props p;
    double om_cmd[4];
    osa_sim_wind_ctx w = osa_sim_wind_ctx_of(wind);
    rigid_props_at(v, t, &p);
    osa_plant_rigid_rotor_command(v, U, om_cmd);
    rigid_rhs(v, &p, &w, t, om_cmd, x, dx);
}

/* Ground rule: as in plant_paper.c (contact decided from the state at the
 * step start; in contact only the rotor states evolve). */
void osa_plant_rigid_step(const osa_sim_vehicle *v, osa_wind_kind wind, int ground, double t,
                          double dt, const double U[4], double x[OSA_SIM_NSTATE])
{
    osa_sim_wind_ctx w = osa_sim_wind_ctx_of(wind);
    osa_sim_mixer mx;
    osa_sim_mixer_init(&mx, v);
    osa_plant_rigid_step_w(v, &mx, &w, ground, t, dt, U, x);
}

void osa_plant_rigid_step_w(const osa_sim_vehicle *v, const osa_sim_mixer *mx,
                            const osa_sim_wind_ctx *wind, int ground, double t, double dt,
                            const double U[4], double x[OSA_SIM_NSTATE])
{
    rigid_props p;
    double om_cmd[4], om_half[4], om_end[4], k1[OSA_SIM_NSTATE], k2[OSA_SIM_NSTATE],
        k3[OSA_SIM_NSTATE], k4[OSA_SIM_NSTATE], xs[OSA_SIM_NSTATE], qn;
    int k, first = 0, contact;

    rigid_props_at(v, t, &p); /* held over the step: a release is a step boundary */
    osa_plant_rigid_rotor_command_m(v, mx, U, om_cmd);
    rotor_lag_exact(v, dt, om_cmd, x, om_half, om_end);

    rigid_rhs(v, &p, wind, t, om_cmd, x, k1);
    contact = ground && x[OSA_S_Z] <= 0.0 && x[OSA_S_VZ] <= 0.0 && k1[OSA_S_VZ] <= 0.0;
    if (contact) {
        x[OSA_S_Z] = 0.0;
        x[OSA_S_VX] = x[OSA_S_VY] = x[OSA_S_VZ] = 0.0;
        x[OSA_S_R0] = x[OSA_S_R1] = x[OSA_S_R2] = 0.0;
        first = OSA_S_W1; /* only the rotors move */
        rigid_rhs(v, &p, wind, t, om_cmd, x, k1);
    }
    /* RK4 on the body; the rotor slots carry the exact lag at each stage's time */
    for (k = 0; k < OSA_S_W1; k++) xs[k] = k < first ? x[k] : x[k] + 0.5 * dt * k1[k];
    for (k = 0; k < 4; k++) xs[OSA_S_W1 + k] = om_half[k];
    rigid_rhs(v, &p, wind, t + 0.5 * dt, om_cmd, xs, k2);
    for (k = 0; k < OSA_S_W1; k++) xs[k] = k < first ? x[k] : x[k] + 0.5 * dt * k2[k];
    rigid_rhs(v, &p, wind, t + 0.5 * dt, om_cmd, xs, k3);
    for (k = 0; k < OSA_S_W1; k++) xs[k] = k < first ? x[k] : x[k] + dt * k3[k];
    for (k = 0; k < 4; k++) xs[OSA_S_W1 + k] = om_end[k];
    rigid_rhs(v, &p, wind, t + dt, om_cmd, xs, k4);
    for (k = first; k < OSA_S_W1; k++)
        x[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    for (k = 0; k < 4; k++) x[OSA_S_W1 + k] = om_end[k];

    qn = sqrt(x[OSA_S_A0] * x[OSA_S_A0] + x[OSA_S_A1] * x[OSA_S_A1] + x[OSA_S_A2] * x[OSA_S_A2] +
              x[OSA_S_A3] * x[OSA_S_A3]);
    if (qn > 0.0)
        for (k = 0; k < 4; k++) x[OSA_S_A0 + k] /= qn;
    if (ground && x[OSA_S_Z] < 0.0) {
        x[OSA_S_Z] = 0.0;
        if (x[OSA_S_VZ] < 0.0) x[OSA_S_VZ] = 0.0; /* inelastic landing */
    }
}
