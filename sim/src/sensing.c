/* Sensing models (sensing.h). */
#include <math.h>
#include "osampc/sensing.h"
#include "osampc/attitude_filter.h"

#define IMU_RATE_DEFAULT 500.0 /* [Hz], the rate osa_att_params_default's sigma_accel is for */

void osa_sim_sensing_params_default(osa_sim_sensing_params *p)
{
    osa_att_params att;
    osa_att_params_default(&att);
    p->imu_rate = IMU_RATE_DEFAULT;
    p->gyro_noise_density = (double)att.sigma_gyro;
    p->gyro_bias_walk = (double)att.sigma_bias_walk;
    p->accel_noise_density = (double)att.sigma_accel / sqrt(IMU_RATE_DEFAULT);
    p->accel_bias_walk = 0.0;
    /* Motion capture (Vicon / OptiTrack class): ~100 Hz as flown in multirotor labs,
     * sub-millimetre to 1 mm noise, ~10 ms from exposure to the vehicle. */
    p->position_rate = 100.0;
    p->position_sigma = 1e-3;
    p->position_latency = 0.01;
    p->yaw_sigma = 0.005; /* 1 mm markers 0.2 m apart */
}
