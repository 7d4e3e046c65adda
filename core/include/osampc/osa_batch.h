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
/* A chunk with fewer vehicles in the batch than this ticks them one by one (osa_update): a
 * block's tick has a fixed cost and computes every arm of its selects, so below about this
 * many lanes it costs more than osa_update on each (a one-lane block about 1.2 osa_update
 * calls; measured, AVX2, docs/decisions.md). */
#define OSA_BATCH_MIN_LANES 6

/* A block: up to OSA_BATCH_LANES covered controllers held as arrays over lanes for many
 * ticks (a simulator's group of vehicles), so that their parameters are gathered once per
 * load and not at every tick. Between osa_block_load and osa_block_store the block owns
 * the controllers' state: osa_block_update(b, ...) on them gives, lane by lane, the bits
 * that osa_update on each controller would (outputs, and the controllers after the store). */
typedef struct {
    osa_real pos[3][OSA_BATCH_LANES], vel[3][OSA_BATCH_LANES], euler[3][OSA_BATCH_LANES],
        euler_rate[3][OSA_BATCH_LANES];
} osa_block_measurement;

typedef struct {
    osa_real U[4][OSA_BATCH_LANES], U_free[4][OSA_BATCH_LANES], omega[4][OSA_BATCH_LANES];
    osa_real ref_pos[3][OSA_BATCH_LANES], ref_vel[3][OSA_BATCH_LANES], ref_acc[3][OSA_BATCH_LANES],
        ref_euler[3][OSA_BATCH_LANES], e_z0[OSA_BATCH_LANES];
    unsigned status[OSA_BATCH_LANES];
} osa_block_output;

typedef struct {
    osa_controller *c[OSA_BATCH_LANES];
    int n; /* lanes in use */
    /* parameters, model quotients (model_terms.h), sin(max_tilt), the rotors' spins */
    osa_real hz[OSA_BATCH_LANES], h[3][OSA_BATCH_LANES], Qz[2][2][OSA_BATCH_LANES],
        Qa[3][OSA_BATCH_LANES], R[4][OSA_BATCH_LANES], hp[OSA_BATCH_LANES],
        Qp[2][2][OSA_BATCH_LANES], Rp[2][2][OSA_BATCH_LANES], U_min[4][OSA_BATCH_LANES],
        U_max[4][OSA_BATCH_LANES], limit[OSA_BATCH_LANES], A_inv[4][4][OSA_BATCH_LANES],
        omega_min[OSA_BATCH_LANES], omega_max[OSA_BATCH_LANES], integral[OSA_BATCH_LANES],
        anti_windup[OSA_BATCH_LANES], mass[OSA_BATCH_LANES], gravity[OSA_BATCH_LANES],
        quot[8][OSA_BATCH_LANES], sin_tilt[OSA_BATCH_LANES], spin[4][OSA_BATCH_LANES];
    /* state: the reference filters (value, rate and the decay terms of dt as arrays; the
     * rest in ref), the integral, the last command and its rotor speeds */
    osa_ref_filter ref[4][OSA_BATCH_LANES];
    osa_real ref_value[4][OSA_BATCH_LANES], ref_rate[4][OSA_BATCH_LANES],
        ref_zeta[4][OSA_BATCH_LANES], ref_omega[4][OSA_BATCH_LANES], ref_C[4][OSA_BATCH_LANES],
        ref_S[4][OSA_BATCH_LANES];
    osa_real dt;                       /* the tick length of ref_C and ref_S (negative: none yet) */
    osa_real lane_dt[OSA_BATCH_LANES]; /* that of the terms in a lane's ref caches (or -1) */
    osa_real e_z0[OSA_BATCH_LANES], omega_last[4][OSA_BATCH_LANES], U_last[4][OSA_BATCH_LANES];
} osa_block;

/* Takes over controllers c[0..n) (1 <= n <= OSA_BATCH_LANES), each covered. */
void osa_block_load(osa_block *b, osa_controller *const c[], int n);
/* Gives their state back to the controllers (the block may be loaded again after). */
void osa_block_store(osa_block *b);
/* One tick of the block's lanes: measurement lane l and set-point *sp[l] for controller l.
 * Lanes whose tick osa_update takes (bad input, a safe command) go through it, and
 * their outputs land in out as well. Returns how many did. */
int osa_block_update(osa_block *b, const osa_block_measurement *m, const osa_setpoint *const sp[],
                     osa_real dt, osa_block_output *out);

/* osa_block_update on structs: lane l's measurement *m[l], set-point *sp[l], and *out[l],
 * every field of which the tick writes, as osa_update does. */
int osa_block_update_structs(osa_block *b, const osa_measurement *const m[],
                             const osa_setpoint *const sp[], osa_real dt, osa_output *const out[]);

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
