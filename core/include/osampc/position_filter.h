/* Translational filter of the sensing model "imu+position": the
 * accelerometer (IMU rate), the commanded thrust U1 and a delayed position
 * measurement (motion capture or GNSS) fused into position, velocity and the
 * external force.
 *
 * Per world axis i a Kalman filter on the state (p, v, d), d the external
 * force in world axes [N], payload weight included (as estimator.h: a 6 N
 * payload hanging below reads d_z = -6):
 *     p' = v,   v' = a_i + d / M + w_a,   d' = w_d,
 *     a = R(q) e3 U1 / M - g e3   (the thrust the model knows, held over dt),
 * w_a white of intensity q_accel (acceleration neither the model nor the
 * accelerometer sees: the attitude estimate's error g dtheta), w_d a random
 * walk of intensity q_force. Discretised exactly with estimator.h's
 * osa_kf_channel_discretise / _predict (one channel model for both filters).
 * Measurements:
 *   accelerometer (every IMU sample): the specific force f_m [m/s^2] in body
 *     axes sees thrust and external force, not gravity, so
 *         z = R(q) (f_m - e3 U1 / M) = d / M + n_a,
 *     H = [0, 0, 1/M], variance accel_noise_density^2 / dt per sample;
 *   position (its own rate, latency tau >= 0): z = p(t - tau) + n_p, H = [1, 0, 0],
 *     variance sigma_pos^2. Latency compensated: a ring buffer keeps the
 *     posterior and the inputs of the last OSA_PF_MAX_DELAY_STEPS IMU samples;
 *     the measurement is applied at the sample nearest to t - tau (the
 *     sub-sample rest moved with the estimated velocity) and the filter is
 *     re-propagated to now with the stored inputs. Worst case: one
 *     re-propagation over the whole buffer.
 * See docs/model.md §5c.
 *
 *   osa_posfilter_params_default(&p);  ...adjust p...;  osa_posfilter_init(&f, &p);
 *   osa_posfilter_reset(&f, pos0);
 *   each IMU sample:       osa_posfilter_set_landed(&f, on_ground);  (optional, default 0)
 *                          osa_posfilter_imu(&f, q_hat, f_m, U1, dt);
 *   each position sample:  osa_posfilter_position(&f, pos, latency);
 *   osa_posfilter_get(&f, pos, vel, force, acc_world);  (acc_world: for osa_att_correct_accel)
 *
 * Landed (as estimator.h, docs/model.md §5a): on the ground the
 * accelerometer sees the ground's reaction, an external force the filter
 * would learn and a controller would compensate. A landed sample predicts
 * with the resting model (a = 0, d without effect), skips the accelerometer
 * update and holds d = 0 at its prior sigma0_force[axis]^2; the position
 * measurements still correct position and velocity.
 *
 * Caller-owned struct, no allocation; bad input raises a status bit and
 * keeps the estimate bit for bit; the estimate stays finite. */
#ifndef OSAMPC_POSITION_FILTER_H
#define OSAMPC_POSITION_FILTER_H

#include "osampc/real.h"
#include "osampc/estimator.h"
#include "osampc/osa.h"

/* How many IMU samples back a position measurement can reach (at 500 Hz:
 * 254 ms, a GNSS latency of 200 ms fits). It sizes the ring buffer and
 * bounds the work of one osa_posfilter_position call. */
#ifndef OSA_PF_MAX_DELAY_STEPS
#define OSA_PF_MAX_DELAY_STEPS 127
#endif

/* Position sensor presets of osa_posfilter_params_sensor. */
enum { OSA_PF_SENSOR_MOCAP = 0, OSA_PF_SENSOR_GNSS = 1 };

typedef struct {
    osa_real mass;                /* M [kg]: b = 1/M */
    osa_real gravity;             /* [m/s^2] */
    osa_real accel_noise_density; /* accelerometer white noise [m/s^2/sqrt(Hz)]; per sample
                                     std = density / sqrt(dt) */
    osa_real sigma_pos[3];        /* position sensor std per world axis [m] */
    osa_real q_accel;             /* intensity of the unseen acceleration w_a [m^2/s^3] */
    osa_real q_force;             /* intensity of the force random walk w_d [N^2/s] */
    osa_real sigma0_vel;          /* initial velocity std [m/s] (position: sigma_pos) */
    osa_real sigma0_force[3];     /* initial force std per world axis [N] */
} osa_posfilter_params;

/* Status bits (0 = nominal). */
#define OSA_PF_STATUS_BAD_INPUT     (1u << 0) /* non-finite or out-of-range input: estimate kept */
#define OSA_PF_STATUS_NUMERIC       (1u << 1) /* a covariance lost positivity: update skipped */
#define OSA_PF_STATUS_BAD_PARAMS    (1u << 2) /* osa_posfilter_init got invalid params: frozen */
#define OSA_PF_STATUS_STATE_LIMITED (1u << 3) /* a state component hit +-OSA_PF_MAX_STATE */
#define OSA_PF_STATUS_TOO_OLD       (1u << 4) /* latency beyond the buffer: measurement dropped */

/* Inputs beyond these are rejected as OSA_PF_STATUS_BAD_INPUT. */
#define OSA_PF_MAX_ABS_INPUT OSA_R(1e6)  /* |f_m_i|, |U1|, |pos_i| */
#define OSA_PF_MIN_DT        OSA_R(1e-6) /* IMU sample interval [s] */
#define OSA_PF_MAX_DT        OSA_R(1.0)
#define OSA_PF_MAX_STATE     OSA_R(1e6) /* every state component is held within +- this */

/* One IMU sample in the ring buffer: the posterior after it and the inputs
 * that led there from the sample before (what re-propagation needs). */
typedef struct {
    osa_real x[3][3];      /* per axis (p, v, d) */
    osa_real P[3][6];      /* per axis upper triangle P00 P01 P02 P11 P12 P22 */
    osa_real dt;           /* interval ending at this sample [s] (0: the reset sample) */
    osa_real acc_model[3]; /* a = R e3 U1/M - g e3 held over dt [m/s^2] (landed: 0) */
    osa_real acc_resid[3]; /* accelerometer measurement z = R (f_m - e3 U1/M) [m/s^2] */
    osa_real pos[3];       /* a position measurement applied at this sample (has_pos) */
    unsigned has_pos;
    unsigned landed; /* 1: on the ground over dt (the resting model) */
} osa_posfilter_sample;

typedef struct {
    osa_posfilter_params p;
    osa_kf_channel_model model; /* the axis model (gain 1/M, q_accel, q_force, r_pos) */
    osa_kf_channel_step step;   /* model discretised for step.dt */
    osa_kf_channel axis[3];     /* the current estimate per world axis x, y, z */
    osa_real pos_innov[3];      /* last position innovation per axis [m] */
    osa_real pos_S[3];          /* its variance [m^2] (NIS = sum innov^2 / S) */
    osa_real acc_world[3];      /* estimated world acceleration a + d/M at the last sample */
    osa_posfilter_sample buf[OSA_PF_MAX_DELAY_STEPS + 1]; /* ring, newest at head */
    int head;                                             /* index of the newest sample */
    int count;                                            /* samples in the ring (1 after reset) */
    unsigned params_bad;
    unsigned landed; /* osa_posfilter_set_landed: the next IMU samples are landed */
} osa_posfilter;

/* The MPU-6000 accelerometer (docs/model.md §5c), the OS4 vehicle's mass and
 * g, the motion-capture preset for the position sensor, tuning as in the note. */
void osa_posfilter_params_default(osa_posfilter_params *p);
/* Position sensor preset: OSA_PF_SENSOR_MOCAP (sigma 1 mm) or
 * OSA_PF_SENSOR_GNSS (sigma 1 m). Other values leave p unchanged. */
void osa_posfilter_params_sensor(osa_posfilter_params *p, int sensor);
/* Usable: every field in [OSA_PF_MIN_PARAM, OSA_PF_MAX_PARAM] (gravity and
 * q_accel may be 0). Returns 0 if usable, else the 1-based index of the first
 * bad field (struct order, sigma_pos counting as one). */
#define OSA_PF_MIN_PARAM OSA_R(1e-9)
#define OSA_PF_MAX_PARAM OSA_R(1e9)
int osa_posfilter_params_check(const osa_posfilter_params *p);

void osa_posfilter_init(osa_posfilter *f, const osa_posfilter_params *p);
/* Position pos0 (components not usable start at 0: BAD_INPUT), zero velocity
 * and force, P0 = diag(sigma_pos^2, sigma0_vel^2, sigma0_force^2) per axis; empties the
 * ring buffer. */
unsigned osa_posfilter_reset(osa_posfilter *f, const osa_real pos0[3]);
/* landed != 0: the vehicle rests on the ground over the intervals of the
 * following IMU samples (until set otherwise; init sets 0). */
void osa_posfilter_set_landed(osa_posfilter *f, int landed);
/* One IMU sample: q the attitude estimate (body -> world, (w, x, y, z),
 * normalised here), f_m the accelerometer [m/s^2, body], U1 the thrust
 * command held over the dt [s] that ends now. Predict, accelerometer update,
 * push into the ring buffer. */
unsigned osa_posfilter_imu(osa_posfilter *f, const osa_real q[4], const osa_real f_m[3],
                           osa_real U1, osa_real dt);
/* A position measurement [m, world] taken latency [s] before the newest IMU
 * sample. latency < 0 or non-finite: BAD_INPUT; older than the buffer:
 * TOO_OLD; either way the estimate is kept. */
unsigned osa_posfilter_position(osa_posfilter *f, const osa_real pos[3], osa_real latency);

/* The current estimate; any pointer may be NULL. acc_world is the estimated
 * world acceleration, the a_world of osa_att_correct_accel. */
void osa_posfilter_get(const osa_posfilter *f, osa_real pos[3], osa_real vel[3], osa_real force[3],
                       osa_real acc_world[3]);
/* Writes pos, vel and force_ext of *m (the rest of m untouched). */
void osa_posfilter_fill(const osa_posfilter *f, osa_measurement *m);

/* NEES / NIS inputs of world axis 0..2 (out of range: zeros): the state and
 * covariance now, and the last position innovation and its variance. */
void osa_posfilter_axis(const osa_posfilter *f, int axis, osa_real x[3], osa_real P[3][3]);
void osa_posfilter_innovation(const osa_posfilter *f, int axis, osa_real *innov, osa_real *S);

#endif
