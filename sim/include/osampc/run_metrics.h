/* Per-run metrics accumulated tick by tick inside the simulator loop, without
 * the log (robustness campaigns, issue 9). One lane of an osa_run_metrics block per
 * vehicle, caller-owned (osa_sim_set_metrics); memory O(vehicles), not O(vehicles x ticks).
 *
 * Definitions (one sample per controller tick k at time t_k, state before that
 * tick's command acts, as the log row; dt = controller period). They are those
 * of metrics.summarize and compare.compute_metrics on the logged columns:
 *  - RMSE and max |e| per axis, e = (x, y, z, phi, theta, psi) - the reference
 *    the controller reports (out.ref_pos, out.ref_euler): sqrt(sum e^2 / ticks).
 *  - release: k_r = first tick with t_k >= release_time - 1e-9 (summarize's);
 *    release_error = z(k_r) - z_target, z_target = the z setpoint in force at the
 *    release time (last setpoint with time <= release_time + 1e-12). NaN if the
 *    vehicle carries no payload, never releases it, or the run ends first.
 *  - drop window: ticks with release_time - 1e-9 <= t_k < t_end - 1e-9,
 *    t_end = min(release_time + recovery_window, the first setpoint time after
 *    release_time + 1e-9). drop_dev = max |z - z_ref| over it; recovery_s =
 *    bench_metrics.recovery_time of z to z_target with band recovery_band |z_target|:
 *    the time from release_time until z stays in the band for every later tick of
 *    the window, 0 if it never leaves, NaN if the window's last tick is outside.
 *  - effort_Ui = sum U_i^2 dt (zero-order hold: exact integral of U_i^2).
 *  - at_bound_Ui: fraction of ticks with U_i <= U_min_i + 1e-9 max(1, |U_min_i|)
 *    or U_i >= U_max_i - 1e-9 max(1, |U_max_i|); at_bound_any: some component.
 *  - rotor_viol: fraction of ticks whose rotor excess against the TRUE vehicle
 *    (osa_sim_rotor_excess, the log's rotor_excess column) exceeds
 *    rotor_tolerance * omega_max; max_rotor_excess [rad/s].
 *  - min_altitude [m]; ground_ticks: ticks with z <= 0; ground_after_takeoff:
 *    ticks with z <= 0 after the first tick with z > takeoff_height (so the hops
 *    of a noisy lift-off are not landings).
 *  - max_pos_err: max |(x, y, z) - ref_pos| [m] (compare's divergence test).
 *  - non_finite: 1 if some state or reference sample was not finite.
 *  - rolled_over_at: t_k of the first tick whose attitude points the thrust axis below the
 *    horizon, cos(phi) cos(theta) < 0 (a tilt beyond 90 deg: the vehicle is lost); NaN if
 *    none.
 * Values come out in the order of the OSA_RM_* enum; osa_run_metrics_name
 * gives each its name (the Python side takes the names from there). */
#ifndef OSAMPC_RUN_METRICS_H
#define OSAMPC_RUN_METRICS_H

#include <stddef.h>
#include "osampc/sim_lanes.h"

/* What the caller decides (shared by all vehicles of one call). */
typedef struct {
    double U_min[4], U_max[4]; /* the controller's box, for at_bound */
    double recovery_window;    /* [s] after the release (compare.RECOVERY_WINDOW) */
    double recovery_band;      /* relative to |z_target| (0.02 = 2 %) */
    double rotor_tolerance;    /* relative to omega_max of the true vehicle */
    double takeoff_height;     /* [m]: airborne once z exceeds it (for ground_after_takeoff) */
} osa_run_metrics_settings;

enum {
    OSA_RM_RMSE_X = 0,
    OSA_RM_RMSE_Y,
    OSA_RM_RMSE_Z,
    OSA_RM_RMSE_PHI,
    OSA_RM_RMSE_THETA,
    OSA_RM_RMSE_PSI,
    OSA_RM_MAX_X,
    OSA_RM_MAX_Y,
    OSA_RM_MAX_Z,
    OSA_RM_MAX_PHI,
    OSA_RM_MAX_THETA,
    OSA_RM_MAX_PSI,
    OSA_RM_RELEASE_ERROR,
    OSA_RM_DROP_DEV,
    OSA_RM_RECOVERY_S,
    OSA_RM_EFFORT_U1,
    OSA_RM_EFFORT_U2,
    OSA_RM_EFFORT_U3,
    OSA_RM_EFFORT_U4,
    OSA_RM_AT_BOUND_U1,
    OSA_RM_AT_BOUND_U2,
    OSA_RM_AT_BOUND_U3,
    OSA_RM_AT_BOUND_U4,
    OSA_RM_AT_BOUND_ANY,
    OSA_RM_ROTOR_VIOL,
    OSA_RM_MAX_ROTOR_EXCESS,
    OSA_RM_MIN_ALTITUDE,
    OSA_RM_GROUND_TICKS,
    OSA_RM_GROUND_AFTER_TAKEOFF,
    OSA_RM_MAX_POS_ERR,
    OSA_RM_NON_FINITE,
    OSA_RM_ROLLED_OVER_AT,
    OSA_RM_TICKS,
    OSA_RM_COUNT
};

/* The accumulators of OSA_SIM_LANES vehicles, one lane each, component-major like the
 * simulator's blocks ([field][lane]), so that one tick of a whole block is a vector loop
 * (the campaign's overhead over the bare C loop, issue 9). Vehicle i of a batch is lane
 * i % OSA_SIM_LANES of block i / OSA_SIM_LANES (osa_run_metrics_blocks(n) blocks).
 * Counters and flags are doubles (exact to 2^53 ticks) for the same vector loop. */
typedef struct {
    /* set by osa_run_metrics_init */
    double has_release[OSA_SIM_LANES]; /* 1: payload > 0 and a finite release time */
    double release_time[OSA_SIM_LANES], z_target[OSA_SIM_LANES], window_end[OSA_SIM_LANES];
    double band_abs[OSA_SIM_LANES], rotor_excess_tol[OSA_SIM_LANES], takeoff_height[OSA_SIM_LANES];
    /* U at or beyond these is at its bound (1e-9 relative) */
    double bound_lo[4][OSA_SIM_LANES], bound_hi[4][OSA_SIM_LANES];
    /* accumulated */
    double ticks[OSA_SIM_LANES];
    /* a non-finite error makes its sum non-finite for good */
    double sum_sq[6][OSA_SIM_LANES], max_abs[6][OSA_SIM_LANES];
    double effort[4][OSA_SIM_LANES];
    double at_bound[4][OSA_SIM_LANES], at_bound_any[OSA_SIM_LANES], rotor_viol[OSA_SIM_LANES];
    double max_rotor_excess[OSA_SIM_LANES], min_z[OSA_SIM_LANES], max_pos_err_sq[OSA_SIM_LANES];
    double ground_ticks[OSA_SIM_LANES], ground_after_takeoff[OSA_SIM_LANES];
    double airborne[OSA_SIM_LANES];
    double released[OSA_SIM_LANES]; /* the release tick has been seen */
    double rolled_over_at[OSA_SIM_LANES];
    double release_error[OSA_SIM_LANES], drop_dev[OSA_SIM_LANES];
    double window_ticks[OSA_SIM_LANES];
    double window_last_inside[OSA_SIM_LANES]; /* the window's latest tick was inside the band */
    double recovered_at[OSA_SIM_LANES]; /* time of the first tick of the current inside stretch */
    double ever_outside[OSA_SIM_LANES];
} osa_run_metrics;

/* One tick's samples of a block's vehicles, [component][lane]: true position and Euler
 * angles, the controller's references (out.ref_pos, out.ref_euler), the applied command U
 * and its rotor excess against the true vehicle (osa_sim_rotor_excess). */
typedef struct {
    double pos[3][OSA_SIM_LANES], euler[3][OSA_SIM_LANES];
    double ref_pos[3][OSA_SIM_LANES], ref_euler[3][OSA_SIM_LANES];
    double U[4][OSA_SIM_LANES], rotor_excess[OSA_SIM_LANES];
} osa_run_metrics_sample;

/* Blocks that hold n vehicles. */
size_t osa_run_metrics_blocks(size_t n);

/* Clears lane `lane` of block b for a vehicle (its release time, payload, omega_max)
 * flying the setpoints of cfg (z_target, the window's end). Returns 0, or -1 on NULL or a
 * lane outside [0, OSA_SIM_LANES). */
int osa_run_metrics_init(osa_run_metrics *b, int lane, const osa_run_metrics_settings *s,
                         int n_setpoints, const double *setpoint_time, const double *setpoint_value,
                         double payload, double release_time, double omega_max);

/* One tick at time t, period dt, of the lanes l in [l0, l1) with live[l] != 0 (live NULL:
 * all of them); the other lanes are unchanged, whatever x holds for them. */
void osa_run_metrics_tick(osa_run_metrics *b, const osa_run_metrics_sample *x, const int *live,
                          int l0, int l1, double t, double dt);

/* The OSA_RM_COUNT values of lane `lane` of b (NaN where not applicable). */
void osa_run_metrics_values(const osa_run_metrics *b, int lane, double out[OSA_RM_COUNT]);
/* The same for vehicles 0 .. n-1 of the blocks m: out[i * OSA_RM_COUNT + k]. */
void osa_run_metrics_values_n(const osa_run_metrics *m, size_t n, double *out);

/* Name of value k ("rmse_x", ...), NULL outside [0, OSA_RM_COUNT). */
const char *osa_run_metrics_name(int k);
/* Unit of value k in UTF-8 ("m", "rad/s", "N\xc2\xb2 s", "fraction of ticks"; "" for the
 * flag non_finite and the count ticks), NULL outside [0, OSA_RM_COUNT). */
const char *osa_run_metrics_unit(int k);

/* sizeof(osa_run_metrics), so that a binding can hold an array of them as bytes. */
size_t osa_run_metrics_size(void);

#endif
