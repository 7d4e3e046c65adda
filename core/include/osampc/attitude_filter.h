/* Attitude filter of the sensing model "imu+position": a multiplicative
 * extended Kalman filter (MEKF) on the gyroscope, the accelerometer and a
 * yaw measurement (from the position sensor).
 *
 * Nominal state: unit quaternion q (body -> world, (w, x, y, z)) and gyro
 * bias b [rad/s]. Error state (6): dtheta, the rotation in body axes with
 * q_true = q (x) exp(dtheta / 2), and db = b_true - b.
 *   gyro:   omega_m = omega + b + n_g,  n_g white, density sigma_gyro [rad/s/sqrt(Hz)]
 *   bias:   b' = n_b,                   n_b white, density sigma_bias_walk [rad/s^2/sqrt(Hz)]
 *   accel:  f_m = R(q)' (a_world + g e3) + n_a, std sigma_accel [m/s^2] per sample,
 *           a_world the world acceleration the caller knows (the translational
 *           filter's, or 0: quasi-static)
 *   yaw:    psi_m = psi(q) + n_psi, std sigma_yaw [rad]
 * Prediction per gyro sample (exact rotation of omega_m - b over dt), the
 * accelerometer and yaw as corrections whenever they arrive. See
 * docs/model.md §5b.
 *
 * Caller-owned structs, no allocation; non-finite input keeps the estimate
 * and raises a status bit. */
#ifndef OSAMPC_ATTITUDE_FILTER_H
#define OSAMPC_ATTITUDE_FILTER_H

#include "osampc/real.h"

typedef struct {
    osa_real sigma_gyro;      /* gyro white noise density [rad/s/sqrt(Hz)] */
    osa_real sigma_bias_walk; /* gyro bias random walk density [rad/s^2/sqrt(Hz)] */
    osa_real sigma_accel;     /* accelerometer std per sample, including the model error of
                                 a_world [m/s^2] */
    osa_real sigma_yaw;       /* yaw measurement std [rad] */
    osa_real sigma0_angle;    /* initial attitude std per axis [rad] */
    osa_real sigma0_bias;     /* initial gyro bias std per axis [rad/s] */
    osa_real gravity;         /* [m/s^2] */
} osa_att_params;

#define OSA_ATT_STATUS_BAD_INPUT  (1u << 0) /* non-finite or out-of-range input: estimate kept */
#define OSA_ATT_STATUS_NUMERIC    (1u << 1) /* innovation variance not positive: update skipped */
#define OSA_ATT_STATUS_BAD_PARAMS (1u << 2) /* osa_att_init got invalid params: estimate frozen */

typedef struct {
    osa_att_params p;
    osa_real q[4];           /* body -> world, (w, x, y, z), unit */
    osa_real bias[3];        /* gyro bias [rad/s] */
    osa_real P[6][6];        /* covariance of (dtheta, db) */
    osa_real omega[3];       /* last bias-corrected body rate [rad/s] */
    osa_real innov_accel[3]; /* last accelerometer innovation [m/s^2] */
    osa_real S_accel[3][3];  /* its covariance (NIS = innov' S^-1 innov) */
    unsigned params_bad;
} osa_att_filter;

/* A common MEMS IMU at 500 Hz (docs/model.md §5b states the source), yaw at
 * 0.01 rad, g = 9.81. */
void osa_att_params_default(osa_att_params *p);
/* 0 if usable, else the 1-based index of the first bad field (in struct order). */
int osa_att_params_check(const osa_att_params *p);

void osa_att_init(osa_att_filter *f, const osa_att_params *p);
/* Attitude q0 (normalised; identity if not usable), zero bias, initial covariance. */
void osa_att_reset(osa_att_filter *f, const osa_real q0[4]);
/* Gyro sample omega_m [rad/s] held over dt [s]. */
unsigned osa_att_predict(osa_att_filter *f, const osa_real omega_m[3], osa_real dt);
/* Accelerometer sample f_m [m/s^2] with the known world acceleration a_world. */
unsigned osa_att_correct_accel(osa_att_filter *f, const osa_real f_m[3], const osa_real a_world[3]);
/* Yaw measurement [rad]. */
unsigned osa_att_correct_yaw(osa_att_filter *f, osa_real psi_m);

/* R(q), body -> world, of a unit quaternion q = (w, x, y, z). */
void osa_att_rotation(const osa_real q[4], osa_real R[3][3]);

/* ZYX Euler angles (phi, theta, psi) of q and their rates from the body
 * rate omega (the controller's osa_measurement fields). |theta| is held
 * below 89.9 deg for the rates. */
void osa_att_euler(const osa_real q[4], const osa_real omega[3], osa_real euler[3],
                   osa_real euler_rate[3]);

#endif
