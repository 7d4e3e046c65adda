/* Quadrotor-with-payload simulator (SPEC §1a-1c): N vehicles per call,
 * each with its own OSA controller, fixed-step RK4 with zero-order hold of
 * the command between controller ticks.
 *
 * Memory is the caller's (the Python binding hands numpy arrays in); the
 * simulator never allocates. Vehicle state is laid out component-major,
 * state[k * n + i] is component k of vehicle i, so that a batch of 1e4
 * vehicles streams through memory one component at a time. */
#ifndef OSAMPC_SIM_H
#define OSAMPC_SIM_H

#include <stddef.h>
#include <stdint.h>
#include "osampc/osa.h"

typedef enum { OSA_PLANT_PAPER = 0, OSA_PLANT_RIGID = 1 } osa_plant_kind;
typedef enum { OSA_PAYLOAD_WEIGHT = 0, OSA_PAYLOAD_MASS = 1 } osa_payload_kind;
typedef enum { OSA_WIND_NONE = 0, OSA_WIND_PAPER = 1 } osa_wind_kind;

/* State components (OSA_SIM_NSTATE of them). Plant "paper" keeps Euler
 * angles and their rates in the attitude slots; plant "rigid" keeps a unit
 * quaternion (w, x, y, z) body->world and body rates. */
enum {
    OSA_S_X = 0, OSA_S_Y, OSA_S_Z,          /* world position [m] */
    OSA_S_VX, OSA_S_VY, OSA_S_VZ,           /* world velocity [m/s] */
    OSA_S_A0, OSA_S_A1, OSA_S_A2, OSA_S_A3, /* paper: phi, theta, psi, unused; rigid: qw, qx, qy, qz */
    OSA_S_R0, OSA_S_R1, OSA_S_R2,           /* paper: Euler rates; rigid: body rates p, q, r [rad/s] */
    OSA_S_W1, OSA_S_W2, OSA_S_W3, OSA_S_W4, /* rotor speeds [rad/s] (paper: those of the held command) */
    OSA_SIM_NSTATE
};

/* Columns of one log row, written at every controller tick (state at the
 * tick, before the command of that tick acts). SI units and radians. */
enum {
    OSA_L_T = 0,
    OSA_L_X, OSA_L_Y, OSA_L_Z, OSA_L_VX, OSA_L_VY, OSA_L_VZ,
    OSA_L_PHI, OSA_L_THETA, OSA_L_PSI, OSA_L_PHI_DOT, OSA_L_THETA_DOT, OSA_L_PSI_DOT,
    OSA_L_X_REF, OSA_L_Y_REF, OSA_L_Z_REF, OSA_L_PHI_REF, OSA_L_THETA_REF, OSA_L_PSI_REF,
    OSA_L_U1, OSA_L_U2, OSA_L_U3, OSA_L_U4,
    OSA_L_W1, OSA_L_W2, OSA_L_W3, OSA_L_W4,   /* rotor speeds [rad/s] */
    OSA_L_PAYLOAD,                            /* weight carried [N] */
    OSA_L_FX, OSA_L_FY, OSA_L_FZ,             /* wind force, world frame [N] */
    OSA_L_U1_FREE, OSA_L_U2_FREE, OSA_L_U3_FREE, OSA_L_U4_FREE, /* unconstrained OSA command */
    OSA_L_EZ0,                                /* altitude integral [m s] */
    OSA_L_STATUS,                             /* osa_update status bits */
    OSA_L_NCOLS
};

typedef struct {                 /* the true vehicle: what the plant integrates */
    double mass;                 /* M [kg] */
    double inertia[3];           /* [kg m^2] */
    double thrust_factor;        /* alpha [N s^2] */
    double drag_factor;          /* beta [N m s^2] */
    double rotor_inertia;        /* J_r [kg m^2] */
    double arm_length;           /* l [m] */
    double gravity;              /* [m/s^2] */
    double wind_arm;             /* epsilon (wind): rho_F = (0, 0, -wind_arm) body [m] */
    double payload_arm;          /* varepsilon: rho = (0, 0, -payload_arm) body [m] */
    double motor_tau;            /* rigid: first-order motor lag [s], 0 = instantaneous */
    double omega_min, omega_max; /* rigid: rotor speed limits of the plant [rad/s] */
    osa_payload_kind payload_kind;
    double payload;              /* weight [N] (WEIGHT) or mass [kg] (MASS), carried from t = 0 */
    double payload_release_time; /* [s]; INFINITY keeps it */
    double wind_scale;           /* multiplies the wind model's force (1 = as specified) */
    double initial_pos[3];       /* start at rest here, level, yaw initial_yaw */
    double initial_yaw;
} osa_sim_vehicle;

typedef struct {
    osa_plant_kind plant;
    int ground;                  /* 1: ground plane at z = 0, vehicle cannot sink through it */
    double dt_plant;             /* RK4 step [s] */
    int plant_steps_per_tick;    /* controller period = plant_steps_per_tick * dt_plant */
    osa_wind_kind wind;
    double noise_sigma[12];      /* std of measurement noise: pos(3), vel(3), euler(3), euler_rate(3) */
    int n_setpoints;             /* setpoint k holds for t >= setpoint_time[k] (k = 0 at t = 0) */
    const double *setpoint_time;  /* [n_setpoints] */
    const double *setpoint_value; /* [n_setpoints][4]: x, y, z, yaw */
} osa_sim_config;

typedef struct {
    osa_sim_config cfg;
    size_t n;                    /* number of vehicles */
    double t;                    /* simulated time [s] */
    long tick;                   /* controller ticks done */
    const osa_sim_vehicle *veh;  /* [n] */
    osa_controller *ctrl;        /* [n], initialised by the caller with osa_init */
    double *state;               /* [OSA_SIM_NSTATE * n], component-major */
    double *u_hold;              /* [4 * n], component-major: command held between ticks */
    uint64_t *rng;               /* [4 * n]: one xoshiro256** stream per vehicle */
} osa_sim;

/* Negative return codes of osa_sim_init / osa_sim_run. */
#define OSA_SIM_E_NULL      (-1)  /* a required pointer is NULL */
#define OSA_SIM_E_N         (-2)  /* n < 1 */
#define OSA_SIM_E_DT        (-3)  /* dt_plant not > 0 or not finite */
#define OSA_SIM_E_STEPS     (-4)  /* plant_steps_per_tick < 1 */
#define OSA_SIM_E_SETPOINTS (-5)  /* n_setpoints < 1, NULL arrays, non-finite, or times not sorted */
#define OSA_SIM_E_VEHICLE   (-6)  /* a vehicle has a non-positive mass/inertia/alpha/beta/l, bad limits, ... */
#define OSA_SIM_E_CONFIG    (-7)  /* unknown plant or wind kind, negative or non-finite noise_sigma */
#define OSA_SIM_E_TICKS     (-8)  /* osa_sim_run: n_ticks < 0 */

/* Wires the caller's arrays in, puts every vehicle at rest at its initial
 * position, resets its controller there, seeds vehicle i's noise stream
 * (rng[4 i .. 4 i + 3]) from (seed, i). Returns 0, or a negative code for
 * invalid arguments. A vehicle starting on the ground (ground on, z <= 0)
 * has its rotors stopped; one starting in the air has them at hover speed. */
int osa_sim_init(osa_sim *s, const osa_sim_config *cfg, size_t n,
                 const osa_sim_vehicle *veh, osa_controller *ctrl,
                 double *state, double *u_hold, uint64_t *rng, uint64_t seed);

/* Runs n_ticks controller ticks for all vehicles. If log is not NULL it
 * receives n_ticks * n rows of OSA_L_NCOLS doubles, row (k * n + i) for
 * tick k of this call and vehicle i. Returns 0 or a negative error code. */
int osa_sim_run(osa_sim *s, long n_ticks, double *log);

/* The wind force of SPEC §1c at time t, world frame [N] (F = 0 for OSA_WIND_NONE). */
void osa_sim_wind(osa_wind_kind kind, double t, double F[3]);

#endif
