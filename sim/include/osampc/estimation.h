/* The estimator in the simulator loop (issue 11): with it on, every controller (OSA,
 * the C baselines, Python callbacks) flies on the estimate instead of the sensors'
 * measurement, disturbance included (osa_measurement.force_ext / torque_ext).
 *
 * Sensing "paper": the six-channel Kalman filter of estimator.h (model.md §5), one
 *   update per controller tick.
 * Sensing "imu+position": the attitude MEKF (attitude_filter.h) and the translational
 *   filter (position_filter.h) at every IMU sample (gyro prediction, accelerometer
 *   correction with the translational filter's world acceleration, then the
 *   translational filter with the attitude estimate), the position and yaw samples as
 *   they arrive (applied at the next IMU sample with their age). The controller gets
 *   the translational filter's position, velocity and force and the MEKF's Euler angles
 *   and rates (osa_att_euler); torque_ext = 0 (neither filter estimates a torque).
 *
 * Per-vehicle state lives in caller-owned buffers (osa_sim_estimation[n], and
 * osa_posfilter[n] for "imu+position"); the simulator never allocates. The filters
 * predict with the command the vehicle holds (osa_sim.u_hold). */
#ifndef OSAMPC_ESTIMATION_H
#define OSAMPC_ESTIMATION_H

#include "osampc/attitude_filter.h"
#include "osampc/estimator.h"
#include "osampc/position_filter.h"
#include "osampc/sim.h"

typedef struct {
    osa_estimator_params paper;    /* sensing "paper" */
    osa_att_params att;            /* "imu+position": attitude */
    osa_posfilter_params position; /* "imu+position": translation */
} osa_sim_estimator_params;

typedef struct osa_sim_estimation {
    osa_estimator paper;     /* sensing "paper" */
    int started;             /* "paper": 0 until the first measurement has reset the filter */
    osa_att_filter att;      /* "imu+position" */
    osa_posfilter *position; /* "imu+position": this vehicle's translational filter */
    osa_sim_position_sample pending; /* a delivered position sample waiting for the next */
    int has_pending;                 /* IMU sample */
    osa_real vel_last[3]; /* "imu+position": the velocity estimate at the last IMU sample */
    osa_real a_kin[3];    /* its low-passed difference: the attitude filter's a_world */
    osa_real sigma_accel; /* the accelerometer's own sigma per sample (att.p has a_kin's in) */
    unsigned status;      /* "imu+position": status bits since the last tick (estimation.h) */
} osa_sim_estimation;

/* Time constant of the low-pass on the differenced velocity [s] (a_kin). */
#define OSA_SIM_EST_ACCEL_TAU 0.2

/* est_status of "imu+position": the attitude filter's bits | the translational filter's
 * bits shifted by this. */
#define OSA_SIM_EST_POSITION_SHIFT 8

/* Wires est[n] (and position[n] for "imu+position", else NULL) in and initialises every
 * vehicle's filters from p. "paper": the first tick resets the filter at that tick's
 * measurement. "imu+position": the filters start at the vehicle's initial position and
 * yaw, level and at rest (where it is put down; sensor fusion usually starts on the pad).
 * est = NULL turns the estimator off (raw measurement to the controller). Returns 0,
 * OSA_SIM_E_NULL (s NULL, est without p, "imu+position" without position or its sensor
 * buffers) or OSA_SIM_E_CONFIG (a params check rejects p, or the position latency reaches
 * beyond the translational filter's buffer). */
int osa_sim_set_estimation(osa_sim *s, osa_sim_estimation *est, osa_posfilter *position,
                           const osa_sim_estimator_params *p);

/* The simulator's land detector, the estimators' landed input: a vehicle whose true
 * height z and vertical speed vz put it in ground contact, at the ground and not rising
 * (the plants' contact rule, plant_paper.c and plant_rigid.c; the state after the interval
 * that ends now). A perfect detector: a real vehicle needs its own (docs/decisions.md). */
int osa_sim_on_ground(const osa_sim *s, double z, double vz);

/* What vehicle i's controller gets this tick: the estimate (the estimator on) or meas
 * itself (off). Returns the estimator's status bits (0 when off). The one call of the
 * controller tick (sim.c). */
unsigned osa_sim_estimate_vehicle(osa_sim *s, size_t i, const osa_measurement *meas,
                                  osa_measurement *out);

/* Sensing "imu+position": after the plant step ending at step count k, vehicle i's
 * sensors take their samples (sensing.h) from its state x, and the filters take them.
 * The one call of the plant step loop (sim.c). */
void osa_sim_sense_vehicle(osa_sim *s, size_t i, long k, const double x[OSA_SIM_NSTATE]);

#endif
