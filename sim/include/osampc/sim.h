/* Quadrotor-with-payload simulator (model.md §1a-1c): N vehicles per call,
 * each with its own controller (OSA by default, or any osa_sim_control_fn:
 * the C baselines, a Python callback), fixed-step RK4 with zero-order hold
 * of the command between controller ticks.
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
#include "osampc/run_metrics.h"
#include "osampc/sensing.h"

typedef enum { OSA_PLANT_PAPER = 0, OSA_PLANT_RIGID = 1 } osa_plant_kind;
typedef enum { OSA_PAYLOAD_WEIGHT = 0, OSA_PAYLOAD_MASS = 1 } osa_payload_kind;
typedef enum {
    OSA_WIND_NONE = 0,
    OSA_WIND_PAPER = 1,     /* model.md §1c */
    OSA_WIND_GUST = 2,      /* 1 - cos gust, osa_sim_wind_params.gust_* */
    OSA_WIND_TURBULENCE = 3 /* white noise through a first-order filter, .turb_* */
} osa_wind_kind;

/* Parameters of the benchmark wind models (world frame, forces in N).
 *  GUST:       F(t) = A/2 (1 - cos(2 pi (t - t0) / D)) for t0 <= t <= t0 + D, else 0
 *              (A = gust_amplitude, t0 = gust_start, D = gust_duration; peak A at t0 + D/2).
 *  TURBULENCE: per axis k a first-order Gauss-Markov process (white noise through
 *              1 / (tau s + 1)), stationary std turb_sigma[k], autocorrelation
 *              sigma^2 exp(-|lag| / tau). Discretised exactly at dt_plant and held
 *              over each RK4 step: F <- a F + sigma sqrt(1 - a^2) n, a = exp(-dt/tau),
 *              started from its stationary distribution. Its noise is a stream per
 *              vehicle separate from the measurement noise (osa_sim.wind_rng). */
typedef struct {
    double gust_amplitude[3]; /* [N] */
    double gust_start;        /* [s] */
    double gust_duration;     /* [s], > 0 */
    double turb_tau;          /* [s], > 0 */
    double turb_sigma[3];     /* [N], >= 0 */
} osa_sim_wind_params;

/* State components (OSA_SIM_NSTATE of them). Plant "paper" keeps Euler
 * angles and their rates in the attitude slots; plant "rigid" keeps a unit
 * quaternion (w, x, y, z) body->world and body rates. */
enum {
    OSA_S_X = 0,
    OSA_S_Y,
    OSA_S_Z, /* world position [m] */
    OSA_S_VX,
    OSA_S_VY,
    OSA_S_VZ, /* world velocity [m/s] */
    OSA_S_A0,
    OSA_S_A1,
    OSA_S_A2,
    OSA_S_A3, /* paper: phi, theta, psi, unused; rigid: qw, qx, qy, qz */
    OSA_S_R0,
    OSA_S_R1,
    OSA_S_R2, /* paper: Euler rates; rigid: body rates p, q, r [rad/s] */
    OSA_S_W1,
    OSA_S_W2,
    OSA_S_W3,
    OSA_S_W4, /* rotor speeds [rad/s] (paper: those of the held command) */
    OSA_SIM_NSTATE
};

/* Columns of one log row, written at every controller tick (state at the
 * tick, before the command of that tick acts). SI units and radians. */
enum {
    OSA_L_T = 0,
    OSA_L_X,
    OSA_L_Y,
    OSA_L_Z,
    OSA_L_VX,
    OSA_L_VY,
    OSA_L_VZ,
    OSA_L_PHI,
    OSA_L_THETA,
    OSA_L_PSI,
    OSA_L_PHI_DOT,
    OSA_L_THETA_DOT,
    OSA_L_PSI_DOT,
    OSA_L_X_REF,
    OSA_L_Y_REF,
    OSA_L_Z_REF,
    OSA_L_PHI_REF,
    OSA_L_THETA_REF,
    OSA_L_PSI_REF,
    OSA_L_U1,
    OSA_L_U2,
    OSA_L_U3,
    OSA_L_U4,
    OSA_L_W1,
    OSA_L_W2,
    OSA_L_W3,
    OSA_L_W4,      /* rotor speeds [rad/s] */
    OSA_L_PAYLOAD, /* weight carried [N] */
    OSA_L_FX,
    OSA_L_FY,
    OSA_L_FZ, /* wind force, world frame [N] */
    OSA_L_U1_FREE,
    OSA_L_U2_FREE,
    OSA_L_U3_FREE,
    OSA_L_U4_FREE,      /* unconstrained OSA command */
    OSA_L_E_Z0,         /* altitude integral [m s] */
    OSA_L_STATUS,       /* controller status bits (osa_update's for OSA) */
    OSA_L_ROTOR_EXCESS, /* how far the rotor speeds the command U needs lie
                           outside [omega_min, omega_max] of the TRUE vehicle,
                           max over rotors [rad/s], 0 inside (see sim.c) */
    /* What the sensors gave at the tick. "paper": the true value plus noise (model.md
     * §1c); "imu+position": the last delivered position sample in x, y, z and psi (a
     * latency old), 0 in the others. */
    OSA_L_X_MEAS,
    OSA_L_Y_MEAS,
    OSA_L_Z_MEAS,
    OSA_L_VX_MEAS,
    OSA_L_VY_MEAS,
    OSA_L_VZ_MEAS,
    OSA_L_PHI_MEAS,
    OSA_L_THETA_MEAS,
    OSA_L_PSI_MEAS,
    OSA_L_PHI_DOT_MEAS,
    OSA_L_THETA_DOT_MEAS,
    OSA_L_PSI_DOT_MEAS,
    /* What the controller flew on: the estimate with the estimator on (estimation.h),
     * the measurement above without it. */
    OSA_L_X_HAT,
    OSA_L_Y_HAT,
    OSA_L_Z_HAT,
    OSA_L_VX_HAT,
    OSA_L_VY_HAT,
    OSA_L_VZ_HAT,
    OSA_L_PHI_HAT,
    OSA_L_THETA_HAT,
    OSA_L_PSI_HAT,
    OSA_L_PHI_DOT_HAT,
    OSA_L_THETA_DOT_HAT,
    OSA_L_PSI_DOT_HAT,
    OSA_L_FX_HAT,
    OSA_L_FY_HAT,
    OSA_L_FZ_HAT,     /* estimated external force, world axes [N], payload weight in it
                         (osa_measurement.force_ext; 0 without the estimator) */
    OSA_L_EST_STATUS, /* the estimator's status bits (OSA_EST_STATUS_*), 0 without it */
    /* Sensing "imu+position": the last IMU sample, body axes; 0 under "paper". */
    OSA_L_GYRO_X,
    OSA_L_GYRO_Y,
    OSA_L_GYRO_Z, /* [rad/s] */
    OSA_L_ACC_X,
    OSA_L_ACC_Y,
    OSA_L_ACC_Z, /* specific force [m/s^2] (+g up at rest) */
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
    osa_rotor rotor[OSA_N_ROTORS]; /* the rotor table (vehicle.h): hub positions [m], spins;
                                      both plants derive their mixer and Omega_r from it */
} osa_sim_vehicle;

/* How osa_sim_run computes (docs/design.md, "The simulator's vector path"): VECTOR, the
 * default, integrates the paper plant and draws the noise for blocks of 8 vehicles in vector
 * registers (own sin/cos/log, within 2 ulp of libm); SCALAR is the vehicle-by-vehicle loop
 * with libm, kept as the reference. They agree to far below 1e-9 m (tests). */
typedef enum { OSA_SIM_PATH_VECTOR = 0, OSA_SIM_PATH_SCALAR = 1 } osa_sim_path;
#define OSA_SIM_MAX_THREADS 256

typedef struct {
    osa_plant_kind plant;
    int ground;               /* 1: ground plane at z = 0, vehicle cannot sink through it */
    double dt_plant;          /* RK4 step [s] */
    int plant_steps_per_tick; /* controller period = plant_steps_per_tick * dt_plant */
    osa_wind_kind wind;
    double noise_sigma[12]; /* std of measurement noise: pos(3), vel(3), euler(3), euler_rate(3) */
    int n_setpoints;        /* setpoint k holds for t >= setpoint_time[k] (k = 0 at t = 0) */
    const double *setpoint_time;           /* [n_setpoints] */
    const double *setpoint_value;          /* [n_setpoints][4]: x, y, z, yaw */
    osa_sim_wind_params wind_params;       /* used by OSA_WIND_GUST / OSA_WIND_TURBULENCE only */
    osa_sensing_kind sensing;              /* OSA_SENSING_PAPER: noise_sigma; IMU_POSITION: */
    osa_sim_sensing_params sensing_params; /* these (1 / rate a whole multiple of dt_plant) */
    /* Threads of osa_sim_run, 0..OSA_SIM_MAX_THREADS; 0 = every online core. Each thread
     * runs its own slice of the vehicles; vehicle i's trajectory is the same bit for bit
     * whatever the count. Runs with an installed controller (osa_sim_set_controller other
     * than osa_sim_control_osa) take one thread: a callback need not be thread-safe. */
    int threads;
    osa_sim_path path;
} osa_sim_config;

/* A controller the simulator drives, one call per vehicle and tick. ctx is
 * the controller's (e.g. an array of n controller structs, indexed by
 * vehicle); m is the noisy measurement, sp the raw setpoint of this tick, dt
 * the controller period. It must fill out->U (the command applied, held
 * over the tick); the simulator zeroes *out before the call and logs
 * U_free, ref_pos, ref_euler, e_z0 as the controller leaves them. Returns
 * status bits (logged). The simulator enforces nothing on U beyond what the
 * plant does. It runs on one thread, tick by tick over the batch: during the call
 * osa_sim.t and .tick are those of the tick. */
typedef unsigned (*osa_sim_control_fn)(void *ctx, size_t vehicle, const osa_measurement *m,
                                       const osa_setpoint *sp, osa_real dt, osa_output *out);

/* Why the simulator stopped a vehicle (checked once per tick: the command, and the
 * state after the tick's plant steps).
 * The envelope is far outside any flight of a quadrotor of this class (top
 * speeds ~ 40 m/s, racing body rates ~ 35 rad/s), so leaving it means the
 * simulation, not the vehicle, went wrong: most often a plant step too large
 * for the dynamics, or a command the plant cannot take. */
#define OSA_SIM_ENVELOPE_SPEED    100.0 /* |velocity component| [m/s] */
#define OSA_SIM_ENVELOPE_POSITION 1e4   /* |position component| [m] */
#define OSA_SIM_ENVELOPE_RATE     100.0 /* |angular rate component| [rad/s] */
typedef enum {
    OSA_SIM_FAULT_NONE = 0,
    OSA_SIM_FAULT_NONFINITE = 1, /* a state component became NaN or infinite */
    OSA_SIM_FAULT_SPEED = 2,     /* a velocity component beyond OSA_SIM_ENVELOPE_SPEED */
    OSA_SIM_FAULT_POSITION = 3,  /* a position component beyond OSA_SIM_ENVELOPE_POSITION */
    OSA_SIM_FAULT_RATE = 4,      /* an angular rate beyond OSA_SIM_ENVELOPE_RATE */
    OSA_SIM_FAULT_COMMAND = 5    /* the controller returned a non-finite command */
} osa_sim_fault_kind;

typedef struct {
    osa_sim_fault_kind kind; /* OSA_SIM_FAULT_NONE while the vehicle flies */
    double time;             /* end of the tick in which it left the envelope, or the
                                tick of the non-finite command [s] */
} osa_sim_fault;

typedef struct {
    osa_sim_config cfg;
    size_t n;                   /* number of vehicles */
    double t;                   /* simulated time [s] */
    long tick;                  /* controller ticks done */
    const osa_sim_vehicle *veh; /* [n] */
    osa_controller *ctrl;       /* [n], initialised by the caller with osa_init */
    double *state;              /* [OSA_SIM_NSTATE * n], component-major */
    double *u_hold;             /* [4 * n], component-major: command held between ticks */
    uint64_t *rng;              /* [4 * n]: one xoshiro256** stream per vehicle */
    /* Controller: NULL = OSA, osa_update(&ctrl[i], ...) (the default). Otherwise
     * control(control_ctx, i, ...) and ctrl is not used (may be NULL). Set
     * after osa_sim_init, with osa_sim_set_controller or directly. */
    osa_sim_control_fn control;
    void *control_ctx;
    uint64_t seed; /* the seed of osa_sim_init */
    /* Turbulence (OSA_WIND_TURBULENCE only): caller-owned, see osa_sim_set_wind_buffers. */
    double *wind_state; /* [3 * n], component-major: current turbulence force [N] */
    uint64_t *wind_rng; /* [4 * n]: the turbulence noise stream of each vehicle */
    /* Per-run metrics: caller-owned [n], see osa_sim_set_metrics; NULL = off. */
    osa_run_metrics *metrics;
    /* Faults: caller-owned [n], see osa_sim_set_fault_buffer; NULL after init. */
    osa_sim_fault *faults;
    /* Estimator per vehicle: caller-owned [n], see osa_sim_set_estimation (estimation.h);
     * NULL (after init) = every controller gets the raw measurement. */
    struct osa_sim_estimation *est;
    /* Sensors of "imu+position": caller-owned [n], see osa_sim_set_sensor_buffers. */
    osa_sim_sensors *sensors;
    long imu_steps, position_steps; /* plant steps per IMU / position sample */
} osa_sim;

/* Negative return codes of osa_sim_init / osa_sim_run. */
#define OSA_SIM_E_NULL  (-1) /* a required pointer is NULL */
#define OSA_SIM_E_N     (-2) /* n < 1 */
#define OSA_SIM_E_DT    (-3) /* dt_plant not > 0 or not finite */
#define OSA_SIM_E_STEPS (-4) /* plant_steps_per_tick < 1 */
#define OSA_SIM_E_SETPOINTS                                                                        \
    (-5) /* n_setpoints < 1, NULL arrays, non-finite, or times not sorted                          \
          */
#define OSA_SIM_E_VEHICLE                                                                          \
    (-6) /* a vehicle fails osa_vehicle_check, or has bad limits, payload, ... */
#define OSA_SIM_E_CONFIG                                                                           \
    (-7) /* unknown plant, wind or sensing kind or path, negative or non-finite noise_sigma,       \
            sensing rates off the plant step grid, threads outside 0..OSA_SIM_MAX_THREADS */
#define OSA_SIM_E_TICKS (-8) /* osa_sim_run: n_ticks < 0 */
#define OSA_SIM_E_WIND                                                                             \
    (-9) /* gust/turbulence parameters invalid, or turbulence without buffers                      \
          */
#define OSA_SIM_E_FAULT                                                                            \
    (-10) /* osa_sim_run: a vehicle left the envelope and no fault buffer is set */

/* Wires the caller's arrays in, puts every vehicle at rest at its initial
 * position, resets its controller there, seeds vehicle i's noise stream
 * (rng[4 i .. 4 i + 3]) from (seed, i). Returns 0, or a negative code for
 * invalid arguments. A vehicle starting on the ground (ground on, z <= 0)
 * has its rotors stopped; one starting in the air has them at hover speed. */
/* ctrl may be NULL (then a controller must be installed with
 * osa_sim_set_controller before osa_sim_run); if not NULL, each ctrl[i] is
 * osa_reset at its vehicle's initial position. control = NULL, wind buffers
 * NULL after init. */
int osa_sim_init(osa_sim *s, const osa_sim_config *cfg, size_t n, const osa_sim_vehicle *veh,
                 osa_controller *ctrl, double *state, double *u_hold, uint64_t *rng, uint64_t seed);

/* Installs a controller (fn = NULL goes back to OSA with s->ctrl). */
void osa_sim_set_controller(osa_sim *s, osa_sim_control_fn fn, void *ctx);

/* OSA as an osa_sim_control_fn: ctx is an osa_controller[n]. Running with
 * (osa_sim_control_osa, ctrl) gives the same log as control = NULL, and the loop batches
 * the controllers as it does OSA's own (sim.c, osa_controllers). */
unsigned osa_sim_control_osa(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out);
/* osa_sim_set_controller(s, osa_sim_control_osa, ctrl), for a binding whose pointer to a C
 * function is a wrapper of its own (cffi's lib.osa_sim_control_osa is): the loop would
 * take the wrapper for a callback and tick the vehicles one by one. */
void osa_sim_set_osa_controllers(osa_sim *s, osa_controller *ctrl);

/* Turbulence buffers (needed iff cfg.wind == OSA_WIND_TURBULENCE): wires
 * them in, seeds vehicle i's turbulence stream from (s->seed, i) on a
 * stream separate from the measurement noise, and draws the initial force
 * from the stationary distribution. Call after osa_sim_init, before the
 * first osa_sim_run. Returns 0 or OSA_SIM_E_NULL. */
int osa_sim_set_wind_buffers(osa_sim *s, double *wind_state, uint64_t *wind_rng);

/* Sensor buffers (needed iff cfg.sensing == OSA_SENSING_IMU_POSITION): wires them in and
 * seeds vehicle i's gyroscope, accelerometer and position streams from (s->seed, i), each
 * separate from the others and from the "paper" noise and the turbulence. Call after
 * osa_sim_init, before the first osa_sim_run. Returns 0 or OSA_SIM_E_NULL. */
int osa_sim_set_sensor_buffers(osa_sim *s, osa_sim_sensors *sensors);

/* Per-run metrics (run_metrics.h): wires the caller's m[n] in and initialises
 * m[i] for vehicle i (its payload, release time, omega_max) and the setpoints
 * of the config; every later tick updates them. m = NULL turns them off.
 * Returns 0, or OSA_SIM_E_NULL (s NULL, or m given without settings). */
int osa_sim_set_metrics(osa_sim *s, osa_run_metrics *m, const osa_run_metrics_settings *settings);

/* Reseeds vehicle i's noise stream (and its turbulence stream and initial
 * turbulence force, if the wind buffers are set) from (seed, 0): vehicle i
 * then sees exactly the noise that vehicle 0 of a simulation seeded with seed
 * sees, wherever it sits in the batch. Call after osa_sim_set_wind_buffers,
 * before the first osa_sim_run. Returns 0, or OSA_SIM_E_NULL / OSA_SIM_E_N. */
int osa_sim_seed_vehicle(osa_sim *s, size_t i, uint64_t seed);
/* Fault buffer: wires faults[n] in and clears it. With it, a vehicle whose
 * state leaves the envelope during a tick is put back to its state at the
 * start of that tick and stopped there (no more controller calls or plant
 * steps; its log rows repeat that state with zero command and references), its fault recorded; the
 * other vehicles go on. Without it, osa_sim_run returns OSA_SIM_E_FAULT at the first such tick.
 * Returns 0 or OSA_SIM_E_NULL. */
int osa_sim_set_fault_buffer(osa_sim *s, osa_sim_fault *faults);

/* Runs n_ticks controller ticks for all vehicles. If log is not NULL it
 * receives n_ticks * n rows of OSA_L_NCOLS doubles, row (k * n + i) for
 * tick k of this call and vehicle i. Returns 0 or a negative error code; after
 * OSA_SIM_E_FAULT the vehicles stand at different ticks (the run is not to be continued). */
int osa_sim_run(osa_sim *s, long n_ticks, double *log);

/* As osa_sim_run; if control_ns is not NULL it receives n_ticks * n
 * durations [ns] of the controller call (clock_gettime(CLOCK_MONOTONIC)
 * around it), entry (k * n + i). The log is the same as osa_sim_run's. */
int osa_sim_run_timed(osa_sim *s, long n_ticks, double *log, double *control_ns);

/* The wind force of model.md §1c at time t, world frame [N] (F = 0 for OSA_WIND_NONE
 * and for the kinds that need parameters or state: GUST, TURBULENCE). */
void osa_sim_wind(osa_wind_kind kind, double t, double F[3]);
/* The 1 - cos gust of p at time t, world frame [N]. */
void osa_sim_wind_gust(const osa_sim_wind_params *p, double t, double F[3]);
/* Turbulence: stationary start F ~ N(0, sigma^2), then one exact step of dt. */
void osa_sim_turbulence_init(const osa_sim_wind_params *p, uint64_t rng[4], double F[3]);
void osa_sim_turbulence_step(const osa_sim_wind_params *p, double dt, uint64_t rng[4], double F[3]);
/* Seeds one xoshiro256** noise stream st from (seed, index) through splitmix64
 * (vehicle i's measurement noise is stream (seed, i)). */
void osa_sim_rng_seed(uint64_t st[4], uint64_t seed, uint64_t index);
/* Inverse mixer of vehicle v's rotor table for n commands U[4 k .. 4 k + 3]:
 * w_sq[4 k + i] = omega_i^2 that rotor i needs (may be < 0), as the plants compute it. */
void osa_sim_mixer_inverse_n(const osa_sim_vehicle *v, size_t n, const double *U, double *w_sq);
/* Rotor-limit excess of a command U for vehicle v [rad/s] (the OSA_L_ROTOR_EXCESS column). */
double osa_sim_rotor_excess(const osa_sim_vehicle *v, const double U[4]);

#endif
