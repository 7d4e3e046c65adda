/* Internal interface of the simulator: noise streams, the two plants and
 * their RK4 steps (model.md §1a-1c). Exposed so that tests can drive a plant
 * without the controller. All double precision, no allocation. */
#ifndef OSAMPC_SIM_PLANT_H
#define OSAMPC_SIM_PLANT_H

#include <stdint.h>
#include "osampc/sim.h"

/* --- rng.c: xoshiro256** per vehicle, seeded through splitmix64 (osa_sim_rng_seed: sim.h) --- */
uint64_t osa_sim_rng_next(uint64_t st[4]);
/* Uniform in (0, 1], 53 bits. */
double osa_sim_rng_uniform(uint64_t st[4]);
/* Two independent standard normals (Box-Muller, both branches: no cache). */
void osa_sim_rng_normal2(uint64_t st[4], double z[2]);

/* --- sim.c: the attitude of a plant state as a quaternion (body -> world, (w, x, y, z))
 * and body rates [rad/s] (the paper plant's Euler angles and rates converted) --- */
void osa_plant_attitude(osa_plant_kind kind, const double x[OSA_SIM_NSTATE], double q[4],
                        double omega[3]);

/* --- wind.c: what a plant step needs to evaluate the wind force --- */
typedef struct {
    osa_wind_kind kind;
    const osa_sim_wind_params *p; /* GUST (may be NULL for NONE/PAPER) */
    double held[3];               /* TURBULENCE: the force held over this plant step [N] */
} osa_sim_wind_ctx;
/* World-frame wind force at time t (before the vehicle's wind_scale). */
void osa_sim_wind_ctx_force(const osa_sim_wind_ctx *w, double t, double F[3]);
/* A ctx of kind (NONE or PAPER only: no parameters, no state). */
osa_sim_wind_ctx osa_sim_wind_ctx_of(osa_wind_kind kind);

/* The simulator is double by design; it shares the core's rotor table and
 * mixer derivation, which are the float core's where the simulator is linked
 * with it (the QEMU recorder of tests/embedded flies the float core). */

/* --- shared plant helpers (plant_paper.c) --- */
/* Omega_r of the gyroscopic term from the rotor table (osa_mixer_net_rotor_speed). */
double osa_sim_net_rotor_speed(const osa_sim_vehicle *v, const double omega[4]);
/* The inverse mixer of a vehicle's rotor table (mixer.h), derived once and
 * reused over many plant steps: w_sq = N_inv (U1/alpha, U2/alpha, U3/alpha, U4/beta)
 * = (w1^2..w4^2) for U (may be < 0). */
typedef struct {
    double N_inv[4][4];                /* inverse of the unit mixer N */
    double thrust_factor, drag_factor; /* alpha, beta of the vehicle */
} osa_sim_mixer;
void osa_sim_mixer_init(osa_sim_mixer *mx, const osa_sim_vehicle *v);
void osa_sim_mixer_apply(const osa_sim_mixer *mx, const double U[4], double w_sq[4]);
/* Both at once, for a single command. */
void osa_sim_mixer_inverse(const osa_sim_vehicle *v, const double U[4], double w_sq[4]);
/* A plant step that starts within this of the release time counts as starting at it
 * [s]: step times are k * dt_plant in floating point, a few ulps off the decimal
 * release time a user writes (ulp(1e6 s) = 1.2e-10 s), and no plant step is this short. */
#define OSA_SIM_RELEASE_TOL 1e-9
/* 1 while the payload is carried at time t: t < payload_release_time - OSA_SIM_RELEASE_TOL. */
int osa_sim_payload_attached(const osa_sim_vehicle *v, double t);
/* Weight carried at time t [N]: payload (WEIGHT) or payload * g (MASS), 0 after release. */
double osa_sim_payload_weight(const osa_sim_vehicle *v, double t);

/* --- plant "paper", model.md §1a (plant_paper.c) --- */
/* Free-flight derivative (no ground), U applied directly. Fills dx[OSA_SIM_NSTATE];
 * the rotor slots' derivative is 0 (they hold the command's speeds). */
void osa_plant_paper_deriv(const osa_sim_vehicle *v, osa_wind_kind wind, double t,
                           const double U[4], const double x[OSA_SIM_NSTATE],
                           double dx[OSA_SIM_NSTATE]);
/* One RK4 step of dt from time t with U held, with the ground rule if ground != 0. */
void osa_plant_paper_step(const osa_sim_vehicle *v, osa_wind_kind wind, int ground, double t,
                          double dt, const double U[4], double x[OSA_SIM_NSTATE]);

/* --- plant "rigid", model.md §1b (plant_rigid.c) --- */
/* Free-flight derivative at time t (payload attached iff t < release time),
 * rotor speeds taken from x; their lag toward the command of U (tau_m > 0). */
void osa_plant_rigid_deriv(const osa_sim_vehicle *v, osa_wind_kind wind, double t,
                           const double U[4], const double x[OSA_SIM_NSTATE],
                           double dx[OSA_SIM_NSTATE]);
void osa_plant_rigid_step(const osa_sim_vehicle *v, osa_wind_kind wind, int ground, double t,
                          double dt, const double U[4], double x[OSA_SIM_NSTATE]);
/* Commanded rotor speeds of U: inverse mixer, w^2 < 0 -> 0, clamped to [omega_min, omega_max]. */
void osa_plant_rigid_rotor_command(const osa_sim_vehicle *v, const double U[4], double omega[4]);
/* The same with v's inverse mixer. */
void osa_plant_rigid_rotor_command_m(const osa_sim_vehicle *v, const osa_sim_mixer *mx,
                                     const double U[4], double omega[4]);

/* Same steps with a wind ctx and v's inverse mixer (the forms above wrap these). */
void osa_plant_paper_step_w(const osa_sim_vehicle *v, const osa_sim_mixer *mx,
                            const osa_sim_wind_ctx *wind, int ground, double t, double dt,
                            const double U[4], double x[OSA_SIM_NSTATE]);
void osa_plant_rigid_step_w(const osa_sim_vehicle *v, const osa_sim_mixer *mx,
                            const osa_sim_wind_ctx *wind, int ground, double t, double dt,
                            const double U[4], double x[OSA_SIM_NSTATE]);
/* osa_sim_rotor_excess with v's inverse mixer. */
double osa_sim_rotor_excess_m(const osa_sim_vehicle *v, const osa_sim_mixer *mx, const double U[4]);

/* --- the vector path: blocks of OSA_SIM_LANES vehicles (docs/design.md) --- */
/* OSA_SIM_LANES: osampc/sim_lanes.h (the run metrics share the blocks). */
/* The kernels over a block are built for AVX-512, AVX2 and baseline x86-64, the best the CPU
 * runs chosen when the library loads (GCC function multiversioning; clang, which wants the
 * attribute on every declaration, and sanitizer builds get the baseline build alone: the
 * same bits, docs/design.md). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&                             \
    !defined(OSA_SIM_NO_CLONES) && !defined(__SANITIZE_ADDRESS__)
#define OSA_SIM_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define OSA_SIM_CLONES
#endif
/* A kernel's short blocks (fewer than OSA_SIM_LANES lanes) run as plain scalar loops: the
 * vectoriser's masked and peeled loops of 1 to 7 lanes cost more than the lanes (GCC). */
#if defined(__GNUC__) && !defined(__clang__)
#define OSA_SIM_SCALAR_LOOPS __attribute__((noinline, optimize("no-tree-vectorize")))
#else
#define OSA_SIM_SCALAR_LOOPS __attribute__((noinline))
#endif

/* Plant "paper" over a block: per lane the vehicle's constants and the quantities of the
 * held command, derived once per tick (sim.c), so a plant step divides by nothing. */
typedef struct {
    double thrust_acc[OSA_SIM_LANES];          /* U1 / M */
    double inv_mass[OSA_SIM_LANES];            /* 1 / M */
    double gravity[OSA_SIM_LANES];             /* g */
    double payload_acc[OSA_SIM_LANES];         /* L / M while attached */
    double release_time[OSA_SIM_LANES];        /* [s] */
    double coupling[3][OSA_SIM_LANES];         /* (Iy - Iz)/Ix, (Iz - Ix)/Iy, (Ix - Iy)/Iz */
    double gyro[2][OSA_SIM_LANES];             /* Jr Omega_r / Ix, Jr Omega_r / Iy */
    double torque_acc[3][OSA_SIM_LANES];       /* l U2 / Ix, l U3 / Iy, U4 / Iz */
    double wind_arm_inertia[2][OSA_SIM_LANES]; /* eps / Ix, eps / Iy */
    double omega[4][OSA_SIM_LANES];            /* rotor speeds of the command */
} osa_paper_block;
/* One RK4 step of dt from t for lanes [0, lanes) of the component-major block x[k][lane]
 * (OSA_SIM_NSTATE rows), with the ground rule if ground != 0. F: NULL for no wind, else
 * the world force per lane (wind_scale applied) at t, t + dt/2 and t + dt: F[stage][k][lane].
 * A lane's result does not depend on the other lanes nor on `lanes`. */
void osa_plant_paper_block_step(const osa_paper_block *b, const double (*F)[3][OSA_SIM_LANES],
                                int ground, double t, double dt, double (*x)[OSA_SIM_LANES],
                                int lanes);
/* Plant "rigid" over a block: per lane the vehicle's constants, the mass properties with
 * the payload carried [0] and without [1], the held command's rotor speeds and the motor
 * lag's decay over half and a whole plant step (sim.c, once per tick). */
typedef struct {
    double inv_mass[2][OSA_SIM_LANES]; /* 1 / mass of what is attached */
    double J[2][3][OSA_SIM_LANES];     /* principal inertia about the combined CoG */
    double cz[OSA_SIM_LANES];          /* CoG offset with a carried payload MASS (else 0) */
    double weight[OSA_SIM_LANES];      /* carried payload WEIGHT [N] */
    double release_time[OSA_SIM_LANES];
    double gravity[OSA_SIM_LANES], thrust_factor[OSA_SIM_LANES], drag_factor[OSA_SIM_LANES];
    double rotor_inertia[OSA_SIM_LANES], wind_arm[OSA_SIM_LANES];
    double rotor_x[4][OSA_SIM_LANES], rotor_y[4][OSA_SIM_LANES], spin[4][OSA_SIM_LANES];
    double omega_cmd[4][OSA_SIM_LANES]; /* commanded speeds, in [omega_min, omega_max] */
    double omega_min[OSA_SIM_LANES], omega_max[OSA_SIM_LANES];
    double lagged[OSA_SIM_LANES];                           /* 1: motor_tau > 0 */
    double decay_half[OSA_SIM_LANES], decay[OSA_SIM_LANES]; /* exp(-dt/2 tau), exp(-dt/tau) */
} osa_rigid_block;
/* As osa_plant_paper_block_step, for the rigid plant (osa_plant_rigid_step_w). */
void osa_plant_rigid_block_step(const osa_rigid_block *b, const double (*F)[3][OSA_SIM_LANES],
                                int ground, double t, double dt, double (*x)[OSA_SIM_LANES],
                                int lanes);
/* 2 x pairs standard normals (pairs <= OSA_SIM_NORMAL_PAIRS_MAX) for lanes [0, lanes) from
 * the lanes' xoshiro256** states st[word][lane]: the stream and order of
 * osa_sim_rng_normal2, values within 2 ulp of it (vmath.h); a lane's values do not depend
 * on `lanes`. */
#define OSA_SIM_NORMAL_PAIRS_MAX 6 /* a tick's 12 measurement normals */
void osa_sim_rng_normal_block(uint64_t (*st)[OSA_SIM_LANES], int pairs, double (*z)[OSA_SIM_LANES],
                              int lanes);
/* osa_sim_turbulence_step for lanes [0, lanes): states st[word][lane], forces F[k][lane]
 * (the normals of osa_sim_rng_normal_block, so within a few ulp of the scalar step). */
void osa_sim_turbulence_step_block(const osa_sim_wind_params *p, double dt,
                                   uint64_t (*st)[OSA_SIM_LANES], double (*F)[OSA_SIM_LANES],
                                   int lanes);

/* --- dispatch (sim.c) --- */
void osa_plant_step(osa_plant_kind kind, const osa_sim_vehicle *v, osa_wind_kind wind, int ground,
                    double t, double dt, const double U[4], double x[OSA_SIM_NSTATE]);
/* Euler angles (phi, theta, psi) and their rates from a plant state. */
void osa_plant_euler(osa_plant_kind kind, const double x[OSA_SIM_NSTATE], double euler[3],
                     double euler_rate[3]);
/* Vehicle at rest at initial_pos, level, yaw initial_yaw; rotors and U_hold as in sim.c. */
void osa_plant_init_state(osa_plant_kind kind, const osa_sim_vehicle *v, int ground,
                          double x[OSA_SIM_NSTATE], double U_hold[4]);

#endif
