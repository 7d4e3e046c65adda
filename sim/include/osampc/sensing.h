/* Sensing models of the simulator (issue 11, model.md §1c):
 *   "paper"         the true outputs plus white noise every controller tick
 *                   (osa_sim_config.noise_sigma; sim.c, measure_vehicle);
 *   "imu+position"  a gyroscope and an accelerometer at imu_rate with white noise and
 *                   bias random walk, and a position sensor (with yaw) at its rate with
 *                   its sigma and latency.
 * The IMU defaults are those the attitude filter assumes (osa_att_params_default, the
 * InvenSense MPU-6000 datasheet): one source.
 *
 * "imu+position" in the loop: every plant step ends with osa_sim_sensors_step, which
 * takes the IMU sample and the position sample whenever one is due (both on the plant
 * step grid: 1 / rate must be a whole multiple of dt_plant) and delivers the position
 * samples whose latency has passed. Each sensor has its own noise stream per vehicle,
 * separate from the "paper" measurement noise and the turbulence. */
#ifndef OSAMPC_SENSING_H
#define OSAMPC_SENSING_H

#include <stddef.h>
#include <stdint.h>
#include "osampc/osa.h"

typedef enum { OSA_SENSING_PAPER = 0, OSA_SENSING_IMU_POSITION = 1 } osa_sensing_kind;

/* Position sensor presets (osa_sim_sensing_position_preset). */
typedef enum { OSA_SIM_POSITION_MOCAP = 0, OSA_SIM_POSITION_GNSS = 1 } osa_sim_position_preset;

typedef struct {
    double imu_rate;            /* gyroscope and accelerometer sample rate [Hz] */
    double gyro_noise_density;  /* white noise [rad/s/sqrt(Hz)] */
    double gyro_bias_walk;      /* bias random walk [rad/s^2/sqrt(Hz)] */
    double accel_noise_density; /* white noise [m/s^2/sqrt(Hz)] */
    double accel_bias_walk;     /* bias random walk [m/s^3/sqrt(Hz)] */
    double position_rate;       /* position (and yaw) sample rate [Hz] */
    double position_sigma;      /* white noise per axis and sample [m] */
    double position_latency;    /* age of a sample when it arrives [s] */
    double yaw_sigma;           /* yaw from the position sensor, per sample [rad] */
} osa_sim_sensing_params;

/* The IMU of osa_att_params_default at 500 Hz (accelerometer density = its per-sample
 * sigma / sqrt(500)), no accelerometer bias walk (the attitude filter models none),
 * and the motion-capture position sensor. */
void osa_sim_sensing_params_default(osa_sim_sensing_params *p);
/* The position sensor's rate, sigma, latency and yaw sigma of a preset (sensing.c gives
 * the sources); other values leave p unchanged. */
void osa_sim_sensing_position_preset(osa_sim_sensing_params *p, osa_sim_position_preset preset);

/* Position samples taken but not yet delivered, at most: latency * rate + 1 of them. */
#define OSA_SIM_POSITION_QUEUE 32

typedef struct {
    double t;      /* when it was taken [s] */
    double pos[3]; /* [m], world */
    double yaw;    /* [rad], on (-pi, pi] */
} osa_sim_position_sample;

/* One vehicle's sensors: caller-owned (osa_sim_set_sensor_buffers). */
typedef struct osa_sim_sensors {
    uint64_t rng_gyro[4], rng_accel[4], rng_position[4]; /* the three noise streams */
    double gyro_bias[3], accel_bias[3];                  /* body axes, start at 0 */
    double vel_last[3]; /* world velocity at the last IMU sample: the delta-velocity */
    double gyro[3];     /* the last IMU sample [rad/s], body axes */
    double accel[3];    /* [m/s^2], body axes: specific force (thrust and external forces) */
    double gyro_true[3], accel_true[3]; /* what the sensors would read without errors */
    osa_sim_position_sample queue[OSA_SIM_POSITION_QUEUE]; /* in flight, oldest first */
    int queued;
    osa_sim_position_sample delivered; /* the last sample delivered (valid iff has_delivered) */
    int has_delivered;
} osa_sim_sensors;

/* What one osa_sim_sensors_step produced. */
typedef struct {
    int imu;                        /* 1: a new IMU sample (gyro, accel) */
    double imu_dt;                  /* the IMU sample interval [s] */
    int position;                   /* 1: a position sample was delivered */
    double position_age;            /* its age now [s] (the latency) */
    osa_sim_position_sample sample; /* the delivered one */
} osa_sim_sensor_events;

/* Seeds vehicle i's three sensor streams from (seed, index) on tags of their own, zero
 * biases, empty queue, vel_last = vel0. */
void osa_sim_sensors_reset(osa_sim_sensors *s, uint64_t seed, uint64_t index, const double vel0[3]);

/* After the plant step ending at step count k (time k dt_plant): the IMU sample if k is a
 * multiple of imu_steps, the position sample if k is a multiple of position_steps, the
 * delivery of the oldest queued sample whose latency has passed (at most one per call).
 * pos, vel world [m], [m/s]; q body -> world (w, x, y, z); omega body rates [rad/s];
 * g [m/s^2]. */
void osa_sim_sensors_step(osa_sim_sensors *s, const osa_sim_sensing_params *p, long k,
                          double dt_plant, long imu_steps, long position_steps, const double pos[3],
                          const double vel[3], const double q[4], const double omega[3], double g,
                          osa_sim_sensor_events *ev);

/* The controller's raw measurement from the sensors: the last delivered position and
 * yaw (zeros before the first), everything else 0 (no sensor measures it directly:
 * "imu+position" is meant to be flown on the estimator). */
void osa_sim_sensors_measurement(const osa_sim_sensors *s, osa_measurement *m);

#endif
