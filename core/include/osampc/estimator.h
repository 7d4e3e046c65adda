/* State and disturbance estimator for the sensing model "paper": every
 * measured component (position, velocity, Euler angles, Euler rates) is the
 * true value plus white noise, sampled every controller tick.
 *
 * Six independent Kalman filters, one per channel c in (x, y, z, phi, theta,
 * psi), each with the state (position, velocity, disturbance) on the
 * controller's own model (model.h) augmented with a disturbance d:
 *     p' = v,   v' = a_c(U, attitude, rates) + b_c d,   d' = w_d,
 * with b_c = 1/M (d is a world-axes force [N]: the payload weight and the
 * wind) or 1/I_c (d is a torque-like term [N m] on the Euler channel), a
 * white acceleration noise of intensity q_accel on v' and a random walk of
 * intensity q_force / q_torque on d. Discretised exactly for the tick with
 * a_c held (zero-order hold). Measurement (p, v) with the sensors' stated
 * variances. See docs/model.md §5a.
 *
 * Flight-controller module style, caller-owned structs, no allocation:
 *   osa_estimator_params_default(&p);  ...adjust p...;  osa_estimator_init(&e, &p);
 *   osa_estimator_reset(&e, &first_measurement);
 *   each tick: osa_estimator_set_landed(&e, on_ground);   (optional, default 0)
 *              status = osa_estimator_update(&e, &meas, U_applied, dt, &est);
 * where U_applied is the command held over the dt that ends now (the last
 * tick's output). Whatever it is fed, the estimate stays finite.
 *
 * Landed (docs/model.md §5a): while the vehicle rests on the ground the
 * ground's reaction is an external force and torque that would otherwise
 * be learned as the disturbance, and a controller compensating it would
 * wind up against the ground. Landed, every channel predicts with the
 * resting model (a_c = 0, the disturbance has no effect) and holds its
 * disturbance at 0 with the prior covariance sigma_d0^2; position,
 * velocity, angles and rates are still corrected by the measurements. */
#ifndef OSAMPC_ESTIMATOR_H
#define OSAMPC_ESTIMATOR_H

#include "osampc/real.h"
#include "osampc/vehicle.h"
#include "osampc/mixer.h"
#include "osampc/model.h"
#include "osampc/osa.h"

/* ---------- one channel: state (position, velocity, disturbance) ---------- */

enum { OSA_KF_POS = 0, OSA_KF_VEL = 1, OSA_KF_DIST = 2 };

typedef struct {
    osa_real gain;    /* b: acceleration per unit disturbance, 1/M [1/kg] or 1/I [1/(kg m^2)] */
    osa_real q_accel; /* intensity of the white acceleration noise on v' [m^2/s^3] or [rad^2/s^3] */
    osa_real q_dist;  /* intensity of the disturbance random walk [N^2/s] or [N^2 m^2/s] */
    osa_real r_pos;   /* variance of the measured position (angle) [m^2] or [rad^2] */
    osa_real r_vel;   /* variance of the measured velocity (rate) [m^2/s^2] or [rad^2/s^2] */
    int wrap;         /* 1: the position is an angle on (-pi, pi] (yaw) */
} osa_kf_channel_model;

typedef struct {
    osa_real x[3];     /* estimate (position, velocity, disturbance) */
    osa_real P[3][3];  /* its covariance */
    osa_real innov[2]; /* last innovation z - H x^- (position wrapped for angles) */
    osa_real S[2][2];  /* its covariance H P^- H' + R (NIS = innov' S^-1 innov) */
} osa_kf_channel;

/* The channel model discretised for one tick length dt (computed once per
 * dt: the estimator keeps it while dt does not change). */
typedef struct {
    osa_real dt;            /* [s] */
    osa_real F01, F02, F12; /* F = [[1, F01, F02], [0, 1, F12], [0, 0, 1]] */
    osa_real Q[3][3];       /* discrete process noise covariance */
} osa_kf_channel_step;

void osa_kf_channel_discretise(const osa_kf_channel_model *m, osa_real dt, osa_kf_channel_step *s);
/* x = x0, P = diag(P0_diag), innovation zero. */
void osa_kf_channel_init(osa_kf_channel *c, const osa_real x0[3], const osa_real P0_diag[3]);
/* Time update over s->dt with the model acceleration accel held. */
void osa_kf_channel_predict(osa_kf_channel *c, const osa_kf_channel_step *s, osa_real accel);
/* Measurement update with (z_pos, z_vel). Returns 0, or 1 if the covariance
 * was not usable (S or P not positive): then the state is kept and P is not
 * changed, the caller decides. */
int osa_kf_channel_correct(osa_kf_channel *c, const osa_kf_channel_model *m, osa_real z_pos,
                           osa_real z_vel);
/* Normalised innovation squared innov' S^-1 innov of the last correction. */
osa_real osa_kf_channel_nis(const osa_kf_channel *c);
/* 1 if the state and the covariance are all finite. */
int osa_kf_channel_finite(const osa_kf_channel *c);

/* ---------- the six-channel estimator ---------- */

typedef struct {
    osa_vehicle model; /* the nominal model (the controller's) */
    /* Sensor noise, standard deviation of each measured component. */
    osa_real sigma_pos[3];        /* [m] */
    osa_real sigma_vel[3];        /* [m/s] */
    osa_real sigma_euler[3];      /* [rad] */
    osa_real sigma_euler_rate[3]; /* [rad/s] */
    /* Process noise intensities (the filter's assumptions, docs/model.md §5a). */
    osa_real q_accel_trans; /* unmodelled acceleration, x y z [m^2/s^3] */
    osa_real q_accel_rot;   /* unmodelled angular acceleration [rad^2/s^3] */
    osa_real q_force;       /* random walk of the disturbance force [N^2/s] */
    osa_real q_torque;      /* random walk of the disturbance torque [N^2 m^2/s] */
    /* Initial uncertainty of the disturbance (position and velocity start at
     * the sensors' sigma), per axis: a payload is vertical, so z is wider. */
    osa_real sigma0_force[3]; /* x y z [N] */
    osa_real sigma0_torque;   /* [N m] */
} osa_estimator_params;

/* Status bits returned by osa_estimator_update (0 = nominal). */
#define OSA_EST_STATUS_BAD_INPUT                                                                   \
    (1u << 0) /* measurement, U or dt not finite or out of range: estimate kept */
#define OSA_EST_STATUS_NUMERIC                                                                     \
    (1u << 1) /* a covariance lost positivity: that channel restarted                              \
               */
#define OSA_EST_STATUS_BAD_PARAMS                                                                  \
    (1u << 2) /* osa_estimator_init got invalid params: estimate frozen */
#define OSA_EST_STATUS_STATE_LIMITED (1u << 3) /* a state component hit +-OSA_EST_MAX_STATE */

/* Inputs beyond these are rejected as OSA_EST_STATUS_BAD_INPUT: they keep
 * every product in the filter finite in float. */
#define OSA_EST_MAX_ABS_INPUT OSA_R(1e6) /* |measurement component|, |U_i| */
#define OSA_EST_MAX_DT        OSA_R(1.0) /* [s] */
/* Every state component is held within +-OSA_EST_MAX_STATE (SI units). */
#define OSA_EST_MAX_STATE OSA_R(1e6)

typedef struct {
    osa_measurement state; /* estimated position, velocity, Euler angles and rates, and the
                              disturbance: state.force_ext, the external force in world axes
                              [N], payload weight included (a 6 N payload hanging below:
                              force_ext[2] = -6); state.torque_ext on the phi, theta, psi
                              channels [N m]. Hand it to any controller as its measurement. */
    unsigned status;
} osa_estimate;

typedef struct {
    osa_estimator_params p;
    osa_mixer mixer;               /* rotor speeds of U for Omega_r */
    osa_model_quotients quotients; /* of p.model's f and G (model.h), at init */
    osa_kf_channel_model model[OSA_N_CHANNELS];
    osa_kf_channel_step step[OSA_N_CHANNELS]; /* the models discretised for step[0].dt */
    osa_kf_channel ch[OSA_N_CHANNELS];        /* x, y, z, phi, theta, psi (OSA_CH_*) */
    /* The covariance at its fixed point (docs/model.md §5a): steady[c] = 1 once a tick
     * left channel c's P unchanged bit for bit; the next ticks then reuse its gain K[c]
     * and skip the covariance arithmetic, whose result would be the same bits. */
    osa_real K[OSA_N_CHANNELS][3][2];
    int steady[OSA_N_CHANNELS];
    /* twin[c]: the first channel with the same covariance model as c (x, y, z share one
     * with equal sigmas, phi and theta with I_x = I_y): where its P was the same bits
     * before the tick, c takes its P, K and S instead of computing them again. */
    int twin[OSA_N_CHANNELS];
    unsigned params_bad; /* nonzero: osa_estimator_params_check failed at init */
    int landed;          /* osa_estimator_set_landed: 1 = the resting model */
} osa_estimator;

/* Sensing model "paper": sigma = 0.1 on every component (sigma^2 = 0.01), OS4
 * model, process noise as in docs/model.md §5a. */
void osa_estimator_params_default(osa_estimator_params *p);
/* 0 if usable; otherwise the 1-based index of the first bad field group:
 * 1 model, 2 sensor sigmas, 3 process noise intensities, 4 initial sigmas. */
int osa_estimator_params_check(const osa_estimator_params *p);

void osa_estimator_init(osa_estimator *e, const osa_estimator_params *p);
/* Starts from a measurement (position, velocity, attitude, rates), zero
 * disturbance. A non-finite or out-of-range component starts at 0.
 * Returns OSA_EST_STATUS_BAD_INPUT if there was one. */
unsigned osa_estimator_reset(osa_estimator *e, const osa_measurement *m);
/* landed != 0: the vehicle rested on the ground over the interval the
 * following updates cover (until set otherwise; init sets 0). The caller's
 * land detector decides (the simulator: ground contact of the true state). */
void osa_estimator_set_landed(osa_estimator *e, int landed);
/* One tick: predict over dt with the command U held since the last tick,
 * correct with m, fill *out. */
unsigned osa_estimator_update(osa_estimator *e, const osa_measurement *m, const osa_real U[4],
                              osa_real dt, osa_estimate *out);
/* The current estimate (status 0). */
void osa_estimator_estimate(const osa_estimator *e, osa_estimate *out);

/* NEES / NIS inputs of channel ch (OSA_CH_*). Out of range ch: zeros. */
void osa_estimator_channel(const osa_estimator *e, int ch, osa_real x[3], osa_real P[3][3]);
void osa_estimator_innovation(const osa_estimator *e, int ch, osa_real innov[2], osa_real S[2][2]);

#endif
