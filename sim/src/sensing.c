/* Sensing models (sensing.h). */
#include <math.h>
#include "osampc/sensing.h"
#include "osampc/attitude_filter.h"
#include "osampc/position_filter.h"
#include "osampc/sim.h"
#include "plant.h"

#define PI               3.14159265358979323846
#define IMU_RATE_DEFAULT 500.0 /* [Hz], the rate osa_att_params_default's sigma_accel is for */

/* Stream tags of the sensors (the top bit is the turbulence's, sim.c; index alone is the
 * "paper" measurement noise): never the same stream as another's. */
#define GYRO_STREAM_TAG     0x4000000000000000ull
#define ACCEL_STREAM_TAG    0x2000000000000000ull
#define POSITION_STREAM_TAG 0x1000000000000000ull

void osa_sim_sensing_params_default(osa_sim_sensing_params *p)
{
    osa_att_params att;
    osa_att_params_default(&att);
    p->imu_rate = IMU_RATE_DEFAULT;
    p->gyro_noise_density = (double)att.sigma_gyro;
    p->gyro_bias_walk = (double)att.sigma_bias_walk;
    p->accel_noise_density = (double)att.sigma_accel / sqrt(IMU_RATE_DEFAULT);
    p->accel_bias_walk = 0.0;
    osa_sim_sensing_position_preset(p, OSA_SIM_POSITION_MOCAP);
}

/* The sensor's sigma as the translational filter's preset has it: one source. */
static double preset_sigma(int sensor)
{
    osa_posfilter_params f;
    osa_posfilter_params_default(&f);
    osa_posfilter_params_sensor(&f, sensor);
    return (double)f.sigma_pos[0];
}

void osa_sim_sensing_position_preset(osa_sim_sensing_params *p, osa_sim_position_preset preset)
{
    if (preset == OSA_SIM_POSITION_MOCAP) {
        /* Motion capture (Vicon / OptiTrack class) as flown in multirotor labs: ~100 Hz
         * to the vehicle, noise below 1 mm, ~10 ms from exposure to the vehicle; yaw
         * from markers ~0.2 m apart at 1 mm: 0.005 rad. */
        p->position_rate = 100.0;
        p->position_sigma = preset_sigma(OSA_PF_SENSOR_MOCAP); /* 1 mm */
        p->position_latency = 0.01;
        p->yaw_sigma = 0.005;
    } else if (preset == OSA_SIM_POSITION_GNSS) {
        /* A single-band receiver of the u-blox M8 class: 10 Hz navigation rate, about
         * 1 m (the 0.5-2 m; the NEO-M8 datasheet gives 2.5 m CEP), ~100 ms from
         * the measurement to its output; yaw from a dual-antenna heading, 0.02 rad. */
        p->position_rate = 10.0;
        p->position_sigma = preset_sigma(OSA_PF_SENSOR_GNSS); /* 1 m */
        p->position_latency = 0.1;
        p->yaw_sigma = 0.02;
    }
}

void osa_sim_sensors_reset(osa_sim_sensors *s, uint64_t seed, uint64_t index, const double vel0[3])
{
    int k;
    osa_sim_rng_seed(s->rng_gyro, seed, index | GYRO_STREAM_TAG);
    osa_sim_rng_seed(s->rng_accel, seed, index | ACCEL_STREAM_TAG);
    osa_sim_rng_seed(s->rng_position, seed, index | POSITION_STREAM_TAG);
    for (k = 0; k < 3; k++) {
        s->gyro_bias[k] = s->accel_bias[k] = 0.0;
        s->vel_last[k] = vel0[k];
        s->gyro[k] = s->accel[k] = s->gyro_true[k] = s->accel_true[k] = 0.0;
    }
    s->queued = 0;
    s->has_delivered = 0;
}

/* v_body = R(q)' v_world. */
static void to_body(const double q[4], const double v[3], double out[3])
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    const double R[3][3] = {
        { 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y) },
        { 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x) },
        { 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y) },
    };
    int i;
    for (i = 0; i < 3; i++) out[i] = R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2];
}

/* One sample of a sensor with white noise (density) and bias random walk (walk) at
 * interval T: b <- b + walk sqrt(T) n1, reading = truth + b + density / sqrt(T) n2. */
static void imu_axis_sample(uint64_t rng[4], double density, double walk, double T,
                            const double truth[3], double bias[3], double out[3])
{
    double z[6];
    int k;
    osa_sim_rng_normal2(rng, z);
    osa_sim_rng_normal2(rng, z + 2);
    osa_sim_rng_normal2(rng, z + 4);
    for (k = 0; k < 3; k++) {
        bias[k] += walk * sqrt(T) * z[k];
        out[k] = truth[k] + bias[k] + density / sqrt(T) * z[3 + k];
    }
}

void osa_sim_sensors_step(osa_sim_sensors *s, const osa_sim_sensing_params *p, long k,
                          double dt_plant, long imu_steps, long position_steps, const double pos[3],
                          const double vel[3], const double q[4], const double omega[3], double g,
                          osa_sim_sensor_events *ev)
{
    const double t = (double)k * dt_plant;
    int j;
    ev->imu = 0;
    ev->position = 0;
    if (k % imu_steps == 0) {
        /* The specific force: the world acceleration over the sample interval (the
         * delta-velocity an IMU integrates: thrust, external forces, the ground) minus
         * gravity, in body axes. */
        const double T = (double)imu_steps * dt_plant;
        double f_world[3];
        for (j = 0; j < 3; j++) {
            f_world[j] = (vel[j] - s->vel_last[j]) / T + (j == 2 ? g : 0.0);
            s->vel_last[j] = vel[j];
            s->gyro_true[j] = omega[j];
        }
        to_body(q, f_world, s->accel_true);
        imu_axis_sample(s->rng_gyro, p->gyro_noise_density, p->gyro_bias_walk, T, s->gyro_true,
                        s->gyro_bias, s->gyro);
        imu_axis_sample(s->rng_accel, p->accel_noise_density, p->accel_bias_walk, T, s->accel_true,
                        s->accel_bias, s->accel);
        ev->imu = 1;
        ev->imu_dt = T;
    }
    if (k % position_steps == 0 && s->queued < OSA_SIM_POSITION_QUEUE) {
        osa_sim_position_sample *n = &s->queue[s->queued++];
        double z[4],
            yaw = atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
        osa_sim_rng_normal2(s->rng_position, z);
        osa_sim_rng_normal2(s->rng_position, z + 2);
        n->t = t;
        for (j = 0; j < 3; j++) n->pos[j] = pos[j] + p->position_sigma * z[j];
        n->yaw = remainder(yaw + p->yaw_sigma * z[3], 2.0 * PI);
    }
    /* The oldest sample arrives once its latency has passed (1e-9 of a step: the times
     * are products of the integer step count, the latency a float). */
    if (s->queued > 0 && t - s->queue[0].t >= p->position_latency - 1e-9 * dt_plant) {
        ev->position = 1;
        ev->sample = s->queue[0];
        ev->position_age = t - s->queue[0].t;
        s->delivered = s->queue[0];
        s->has_delivered = 1;
        for (j = 1; j < s->queued; j++) s->queue[j - 1] = s->queue[j];
        s->queued--;
    }
}

void osa_sim_sensors_measurement(const osa_sim_sensors *s, osa_measurement *m)
{
    int k;
    for (k = 0; k < 3; k++) {
        m->pos[k] = s->has_delivered ? (osa_real)s->delivered.pos[k] : (osa_real)0;
        m->vel[k] = m->euler[k] = m->euler_rate[k] = (osa_real)0;
        m->force_ext[k] = m->torque_ext[k] = (osa_real)0;
    }
    m->euler[2] = s->has_delivered ? (osa_real)s->delivered.yaw : (osa_real)0;
}
