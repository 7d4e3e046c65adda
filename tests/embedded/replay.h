/* The replay vector set of the Cortex-M4F test (tests/embedded/): whole
 * closed-loop controller ticks recorded from the host float build of the
 * core (record_vectors.c), replayed on the emulated M4F (replay_main.c).
 * The controller side of the two cases (parameters, reset) is written once,
 * in replay.c; their flights (plant, wind, setpoints) in record_vectors.c. */
#ifndef OSAMPC_TEST_EMBEDDED_REPLAY_H
#define OSAMPC_TEST_EMBEDDED_REPLAY_H

#include "osampc/osa.h"

/* One tick: what osa_update got and what it returned. */
typedef struct {
    osa_real pos[3], vel[3], euler[3], euler_rate[3]; /* osa_measurement */
    osa_real sp_pos[3], sp_yaw;                       /* osa_setpoint */
    osa_real dt;
    osa_real U[4];   /* out.U */
    unsigned status; /* return value of osa_update */
} replay_tick;

typedef struct {
    const char *name;
    const replay_tick *ticks;
    long n_ticks;
} replay_case;

enum { REPLAY_BOX = 0, REPLAY_ROTOR = 1, REPLAY_N_CASES = 2 };

/* Generated at build time by record_vectors: vectors_native.c or vectors_reference.c. */
extern const replay_case replay_cases[REPLAY_N_CASES];

/* Where the controller is reset (the vehicle starts at rest on the ground). */
extern const osa_real replay_start_pos[3];
extern const osa_real replay_start_yaw;

/* The controller parameters of case which (replay.c). */
void replay_params(int which, osa_params *p);

#endif
