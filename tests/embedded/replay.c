/* The two replay cases, shared by record_vectors (host) and replay_main (M4F). */
#include "replay.h"

/* Where the controller is reset (the vehicle starts at rest on the ground). */
const osa_real replay_start_pos[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
const osa_real replay_start_yaw = OSA_R(0.0);

/* The controller parameters of each case, the paper's gains (osa_params_default)
 * with the changes of the scenario each case follows:
 *   REPLAY_BOX   scenarios/paper-mission-feasible.toml: box constraints, U1_max = 15 N,
 *                max_tilt = 0.5 rad (paper plant, wind, noise, 6 N payload dropped at 20 s);
 *   REPLAY_ROTOR scenarios/heavy-lateral-rotor.toml: rotor-space QP with omega_max = 346.2 rad/s,
 *                max_tilt = 0.6 rad (rigid plant, motor lag, 6.5 N payload, 6 m lateral step). */
void replay_params(int which, osa_params *p)
{
    osa_params_default(p);
    p->U_max[0] = OSA_R(15.0);
    p->omega_max = OSA_R(346.2);
    if (which == REPLAY_BOX) {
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
