/* The estimator in the simulator loop (issue 11): with it on, every controller (OSA,
 * the C baselines, Python callbacks) flies on the estimate instead of the sensors'
 * measurement, disturbance included (osa_measurement.force_ext / torque_ext).
 *
 * Sensing model "paper": the six-channel Kalman filter of estimator.h (model.md §5).
 * Its state per vehicle lives in caller-owned buffers (osa_sim_estimation[n]); the
 * simulator never allocates. The filter predicts with the command the vehicle held over
 * the last tick (osa_sim.u_hold before this tick's controller call). */
#ifndef OSAMPC_ESTIMATION_H
#define OSAMPC_ESTIMATION_H

#include "osampc/estimator.h"
#include "osampc/sim.h"

typedef struct osa_sim_estimation {
    osa_estimator paper; /* sensing model "paper" */
    int started;         /* 0 until the first measurement has reset the filter */
} osa_sim_estimation;

/* Wires est[n] in and initialises every vehicle's filter with p (the first tick resets
 * it at that tick's measurement). est = NULL turns the estimator off (raw measurement
 * to the controller). Returns 0, OSA_SIM_E_NULL (s NULL, or est without p) or
 * OSA_SIM_E_CONFIG (osa_estimator_params_check rejects p). */
int osa_sim_set_estimation(osa_sim *s, osa_sim_estimation *est, const osa_estimator_params *p);

/* What vehicle i's controller gets this tick: the estimate after the filter has taken
 * meas (the estimator on), or meas itself (off). Returns the estimator's status bits
 * (0 when off). The one call of the loop (sim.c). */
unsigned osa_sim_estimate_vehicle(osa_sim *s, size_t i, const osa_measurement *meas,
                                  osa_measurement *out);

/* Sensing "imu+position": after the plant step ending at step count k, vehicle i's
 * sensors take their samples (sensing.h) from its state x. The one call of the plant
 * step loop (sim.c). */
void osa_sim_sense_vehicle(osa_sim *s, size_t i, long k, const double x[OSA_SIM_NSTATE]);

#endif
