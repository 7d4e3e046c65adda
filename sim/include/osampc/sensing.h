/* Sensing models of the simulator (issue 11, model.md §1c):
 *   "paper"         the true outputs plus white noise every controller tick
 *                   (osa_sim_config.noise_sigma; sim.c, measure_vehicle);
 *   "imu+position"  a gyroscope and an accelerometer at imu_rate with white noise and
 *                   bias random walk, and a position sensor (with yaw) at its rate with
 *                   its sigma and latency.
 * The IMU defaults are those the attitude filter assumes (osa_att_params_default, the
 * InvenSense MPU-6000 datasheet): one source. */
#ifndef OSAMPC_SENSING_H
#define OSAMPC_SENSING_H

typedef enum { OSA_SENSING_PAPER = 0, OSA_SENSING_IMU_POSITION = 1 } osa_sensing_kind;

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
 * and a motion-capture position sensor: 100 Hz, 1 mm, 10 ms, yaw 0.005 rad. */
void osa_sim_sensing_params_default(osa_sim_sensing_params *p);

#endif
