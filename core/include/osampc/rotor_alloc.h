/* Prioritized rotor allocation (model.md §2e, "Prioritized allocation"):
 * the command U = A w over the rotor box wl <= w_i <= wh, chosen
 * lexicographically,
 *   1. thrust:          min |U1 - Uf1|
 *   2. roll and pitch:  min (x - xf)' P (x - xf), x = (U2, U3), P = H[1..2][1..2],
 *                       over the commands with the thrust of stage 1
 *   3. yaw:             min |U4 - Uf4| with U1..U3 of stages 1 and 2,
 * with Uf the unconstrained optimum of the tick. Stages 1 and 3 are intervals
 * (closed form); stage 2 is a strictly convex QP in 2 variables over the
 * polygon of achievable (U2, U3) at that thrust (U4 eliminated by
 * Fourier-Motzkin, at most 12 half-planes), solved exactly over the
 * candidate active sets (at most 1 + 12 + 66), keeping the best feasible one.
 * No allocation, no globals, no data-dependent loop. */
#ifndef OSAMPC_ROTOR_ALLOC_H
#define OSAMPC_ROTOR_ALLOC_H

#include "osampc/real.h"
#include "osampc/mixer.h"

/* Half-planes of stage 2: one per ordered pair of rotors (i != j) whose U4
 * bounds must not cross, or two per rotor whose w does not depend on U4. */
#define OSA_ALLOC_MAX_ROWS 12
/* Work bound (info.work): the feasibility test of Uf, then stage 2's
 * candidates: the free optimum, one per row, one per pair of rows. */
#define OSA_ALLOC_MAX_WORK                                                                         \
    (1 + 1 + OSA_ALLOC_MAX_ROWS + OSA_ALLOC_MAX_ROWS * (OSA_ALLOC_MAX_ROWS - 1) / 2)

typedef struct {
    int work;        /* candidate points evaluated, <= OSA_ALLOC_MAX_WORK */
    int rows;        /* half-planes of stage 2 (0: Uf was feasible) */
    int uf_feasible; /* 1: Uf needs no rotor outside the box, U = Uf */
} osa_alloc_info;

/* U (and w = A^-1 U, inside [wl, wh]) of the prioritized allocation. H is the
 * tick's Hessian (its [1..2][1..2] block must be positive definite), Uf its
 * unconstrained optimum. Returns 0 if the inputs or the result are not finite
 * (U, w then unspecified), 1 otherwise. */
int osa_rotor_alloc_prioritized(const osa_mixer *mx, osa_real wl, osa_real wh,
                                const osa_real H[4][4], const osa_real Uf[4], osa_real U[4],
                                osa_real w[4], osa_alloc_info *info);

/* The same with roll and pitch first, then thrust, then yaw (model.md §2e′):
 * stage 1 over the zonotope of (U2, U3) the whole rotor box reaches (at most 8
 * half-planes), stage 2 the thrust range there (U4 eliminated by
 * Fourier-Motzkin: at most 12 bounds on U1), stage 3 as above. The order of flight
 * controllers ("attitude before thrust"): a saturated thrust never takes the
 * authority to right the vehicle. */
int osa_rotor_alloc_attitude_first(const osa_mixer *mx, osa_real wl, osa_real wh,
                                   const osa_real H[4][4], const osa_real Uf[4], osa_real U[4],
                                   osa_real w[4], osa_alloc_info *info);

/* Shared (model.md §2e′, osa-flight's order): roll and pitch first only for
 * the share sigma in [0, 1] of their demand, then thrust, then the rest of
 * roll and pitch, then yaw (yaw_share = 0):
 *   1. x_s = argmin over the zonotope Z of (x - sigma xf)' P (x - sigma xf)
 *   2. U1 = Uf1 clamped to the thrust range at x_s (as attitude first's stage 2)
 *   3. (U2, U3) = argmin (x - xf)' P (x - xf) over the polygon at U1, which
 *      holds x_s: roll/pitch is never further from xf than x_s
 *   4. yaw as above.
 * sigma = 1 gives attitude first's command, sigma = 0 thrust first's (for a
 * mixer whose roll and pitch rows sum to zero: equal rotors). A persistent
 * small roll/pitch demand (a vehicle on the ground, or held by it: the
 * attitude cannot follow) costs the thrust only sigma of itself; a large one
 * (righting the vehicle) still gets its sigma share before any thrust. Work at
 * most OSA_ALLOC_MAX_WORK_SHARED (two stage-2 solves and the thrust range).
 * Returns 0 also for sigma outside [0, 1]. */
/* With a yaw share rho = yaw_share in (0, 1] (model.md §2e′, "A yaw share"), the
 * share rho of the yaw demand comes second, before the thrust:
 *   2. y_s = the achievable U4 at x_s (over every thrust) closest to rho Uf4
 *   3. U1 = Uf1 clamped to the thrust range at (x_s, y_s)
 *   4. (U2, U3) = argmin (x - xf)' P (x - xf) over the polygon at (U1, y_s), which
 *      holds x_s
 *   5. U4 = Uf4 clamped to the yaw interval at (U1, U2, U3), which holds y_s:
 *      yaw is never further from Uf4 than y_s.
 * A saturated thrust then no longer takes the whole yaw authority (a vehicle whose
 * thrust-first allocation leaves it no yaw torque turns under any disturbance
 * torque). Returns 0 also for yaw_share outside [0, 1]. */
/* the feasibility test of Uf; stage 1 over the zonotope's at most 8 rows (the
 * free optimum, 8 projections, 28 vertices); the thrust range (one bound per
 * ordered pair of rotors, 12); stage 3 as stage 2 of the other orders. With a
 * yaw share: the yaw range (12 pairs and 4 rotors at most), the thrust range (4)
 * and stage 4 over at most 8 rows (37 candidates), within the same bound */
#define OSA_ALLOC_MAX_WORK_SHARED                                                                  \
    (1 + (1 + 8 + 8 * 7 / 2) + 4 * 3 +                                                             \
     (1 + OSA_ALLOC_MAX_ROWS + OSA_ALLOC_MAX_ROWS * (OSA_ALLOC_MAX_ROWS - 1) / 2))
int osa_rotor_alloc_shared(const osa_mixer *mx, osa_real wl, osa_real wh, const osa_real H[4][4],
                           const osa_real Uf[4], osa_real share, osa_real yaw_share, osa_real U[4],
                           osa_real w[4], osa_alloc_info *info);

#endif
