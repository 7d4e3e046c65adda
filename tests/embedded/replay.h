/* The replay vector set of the Cortex-M4F test (tests/embedded/): whole
 * closed-loop controller ticks recorded from the host float build of the
 * core (record_vectors.c), replayed on the emulated M4F (replay_main.c).
 * The controller side of the three cases (parameters, estimator, reset) is
 * written once, in replay.c; their flights (plant, wind, setpoints) in
 * record_vectors.c. */
#ifndef OSAMPC_TEST_EMBEDDED_REPLAY_H
#define OSAMPC_TEST_EMBEDDED_REPLAY_H

#include "osampc/osa.h"
#include "osampc/estimator.h"

/* One tick: what the tick got and what it returned. REPLAY_FLIGHT's tick is the
 * estimator on the measurement, then osa_update on the estimate (replay_flight_tick). */
typedef struct {
    osa_real pos[3], vel[3], euler[3], euler_rate[3]; /* osa_measurement */
    osa_real sp_pos[3], sp_yaw;                       /* osa_setpoint */
    osa_real dt;
    osa_real U[4];       /* out.U */
    unsigned status;     /* return value of osa_update */
    unsigned landed;     /* REPLAY_FLIGHT: the land detector's input to the estimator */
    unsigned est_status; /* REPLAY_FLIGHT: return value of the estimator's update */
} replay_tick;

typedef struct {
    const char *name;
    const replay_tick *ticks;
    long n_ticks;
} replay_case;

enum { REPLAY_BOX = 0, REPLAY_ROTOR = 1, REPLAY_FLIGHT = 2, REPLAY_N_CASES = 3 };

/* Generated at build time by record_vectors: vectors_native.c or vectors_reference.c. */
extern const replay_case replay_cases[REPLAY_N_CASES];

/* Where the controller is reset (the vehicle starts at rest on the ground). */
extern const osa_real replay_start_pos[3];
extern const osa_real replay_start_yaw;

/* The controller parameters of case which (replay.c). */
void replay_params(int which, osa_params *p);

/* REPLAY_FLIGHT's estimator parameters (replay.c). */
void replay_estimator_params(osa_estimator_params *p);

/* REPLAY_FLIGHT's tick k (the same code on the host and the M4F): the first tick
 * resets the estimator at the measurement m, every later one updates it with the
 * command of the tick before (*U_held, the simulator's held command) and the land
 * detector's landed; then osa_update on the estimate. Returns osa_update's status and
 * the estimator's in *est_status. */
unsigned replay_flight_tick(osa_estimator *e, osa_controller *c, long k, const osa_measurement *m,
                            unsigned landed, const osa_setpoint *sp, osa_real dt,
                            const osa_real U_held[4], osa_output *out, unsigned *est_status);

#endif
