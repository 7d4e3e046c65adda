/* The OSA tick of several vehicles at once (a simulator's block of vehicles), the same
 * bits as osa_update of each: *out[l] and *c[l] after osa_update_batch equal what
 * osa_update(c[l], m[l], sp[l], dt, out[l]) gives, for every input.
 *
 * It gathers the vehicles into lanes and runs osa_update's own statements (osa_tick.h)
 * as loops over the lanes, vector code where they have no libm call (docs/design.md, "The
 * tick batched across vehicles"). It covers the paper's kind of
 * controller, osa_batch_covers: box mode, separable weights (R diagonal, Qbar coupling only
 * e_z0 with e_z; the QP is then clipping), no offset-free terms, law 2a or 2b, integral
 * and anti-windup on or off, any reference filters. Vehicles outside it, and ticks that
 * take the safe command (bad input, overflow), go through osa_update itself. No
 * allocation, no globals. */
#ifndef OSAMPC_OSA_BATCH_H
#define OSAMPC_OSA_BATCH_H

#include "osampc/osa.h"

/* Vehicles per stage of the batch; osa_update_batch takes any number, in chunks of this. */
#define OSA_BATCH_LANES 8
/* A chunk with fewer vehicles in the batch than this ticks them one by one (osa_update):
 * the batch's lane loops always run all OSA_BATCH_LANES lanes, which cost about as much
 * as 6 osa_update calls (measured, AVX-512, bench/bench_controller.py), so a single
 * vehicle would pay 8 lanes. */
#define OSA_BATCH_MIN_LANES 6

/* 1 if the batched statements cover the controller (after osa_init), 0 if its vehicle
 * would go through osa_update. */
int osa_batch_covers(const osa_controller *c);

/* One tick of n vehicles: controller *c[l] with measurement *m[l], set-point *sp[l] and
 * output *out[l], all with the tick length dt (the controllers distinct; the set-points
 * may be one). Returns the number of vehicles that went through osa_update (not covered,
 * or a safe command this tick). */
int osa_update_batch(osa_controller *const c[], const osa_measurement *const m[],
                     const osa_setpoint *const sp[], osa_real dt, osa_output *const out[], int n);

#endif
