/* The three replay cases, shared by record_vectors (host) and replay_main (M4F). */
#include "replay.h"

/* Where the controller is reset (the vehicle starts at rest on the ground). */
const osa_real replay_start_pos[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
const osa_real replay_start_yaw = OSA_R(0.0);

/* The controller parameters of each case, the paper's gains (osa_params_default)
 * with the changes of the scenario each case follows:
 *   REPLAY_BOX   scenarios/paper-mission-feasible.toml: box constraints, U1_max = 15 N,
 *                max_tilt = 0.5 rad (paper plant, wind, noise, 6 N payload dropped at 20 s);
 *   REPLAY_ROTOR scenarios/heavy-lateral-rotor.toml: rotor-space QP with omega_max = 346.2 rad/s,
 *                max_tilt = 0.6 rad (rigid plant, motor lag, 6.5 N payload, 6 m lateral step);
 *   REPLAY_FLIGHT the osa-flight tick (src/osampc/flight.py) on REPLAY_BOX's flight
 *                (scenarios/flight/paper-mission.toml): rotor mode with the shared
 *                allocation, the offset-free prediction and altitude first (model.md
 *                (2c.3a)), on the estimator's estimate,
 *                with the paper's weights (osa-flight's own come from osampc tune, in
 *                Python: they change the values of the tick, not the code it runs). */
void replay_params(int which, osa_params *p)
{
    osa_params_default(p);
    p->U_max[0] = OSA_R(15.0);
    p->omega_max = OSA_R(346.2);
    if (which == REPLAY_FLIGHT) {
        p->constraints = OSA_CONSTRAINTS_ROTOR;
        p->allocation = OSA_ALLOC_SHARED;
        p->offset_free = 1;
        p->altitude_priority = 1;
        p->max_tilt = OSA_R(0.5);
    } else if (which == REPLAY_BOX) {
        p->constraints = OSA_CONSTRAINTS_BOX;
        p->max_tilt = OSA_R(0.5);
    } else {
        p->constraints = OSA_CONSTRAINTS_ROTOR;
        p->max_tilt = OSA_R(0.6);
        p->U_min[1] = p->U_min[2] = OSA_R(-3.7516);
        p->U_max[1] = p->U_max[2] = OSA_R(3.7516);
        p->U_min[3] = OSA_R(-0.1798);
        p->U_max[3] = OSA_R(0.1798);
    }
}

/* scenarios/flight/paper-mission.toml: the paper's sensing (the defaults) and its
 * delivery's force, q_F = S^2 / duration = 36 N^2 / 40 s (model.md §5a). */
void replay_estimator_params(osa_estimator_params *p)
{
    osa_estimator_params_default(p);
    p->q_force = OSA_R(0.9);
}

unsigned replay_flight_tick(osa_estimator *e, osa_controller *c, long k, const osa_measurement *m,
                            unsigned landed, const osa_setpoint *sp, osa_real dt,
                            const osa_real U_held[4], osa_output *out, unsigned *est_status)
{
    osa_estimate est;
    if (k == 0) { /* as the simulator's estimator (sim/src/estimation.c) */
        *est_status = osa_estimator_reset(e, m);
        osa_estimator_estimate(e, &est);
    } else {
        osa_estimator_set_landed(e, (int)landed);
        *est_status = osa_estimator_update(e, m, U_held, dt, &est);
    }
    return osa_update(c, &est.state, sp, dt, out);
}
