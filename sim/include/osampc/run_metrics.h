/* Per-run metrics accumulated tick by tick inside the simulator loop, without
 * the log (robustness campaigns, issue 9). One osa_run_metrics per vehicle,
 * caller-owned (osa_sim_set_metrics); memory O(vehicles), not O(vehicles x ticks).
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
 * Values come out in the order of the OSA_RM_* enum; osa_run_metrics_name
 * gives each its name (the Python side takes the names from there). */
#ifndef OSAMPC_RUN_METRICS_H
#define OSAMPC_RUN_METRICS_H

#include <stddef.h>
#include "osampc/osa.h"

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
    OSA_RM_TICKS,
    OSA_RM_COUNT
};

typedef struct {
    /* set by osa_run_metrics_init */
    osa_run_metrics_settings s;
    int has_release; /* payload > 0 and a finite release time */
    double release_time, z_target, window_end, band_abs, rotor_excess_tol;
    double bound_lo[4], bound_hi[4]; /* U at or beyond these is at its bound (1e-9 relative) */
    /* accumulated */
    long ticks;
    double sum_sq[6], max_abs[6]; /* a non-finite error makes its sum non-finite for good */
    double effort[4];
    long at_bound[4], at_bound_any, rotor_viol;
    double max_rotor_excess, min_z, max_pos_err_sq;
    long ground_ticks, ground_after_takeoff;
    int airborne;
    int released; /* the release tick has been seen */
    double release_error, drop_dev;
    long window_ticks;
    int window_last_inside; /* the window's latest tick was inside the band */
    double recovered_at;    /* time of the first tick of the current inside stretch */
    int ever_outside;
} osa_run_metrics;

/* Clears m for a vehicle v (its release time, payload, omega_max) flying the
 * setpoints of cfg (z_target, the window's end). Returns 0, or -1 on NULL. */
int osa_run_metrics_init(osa_run_metrics *m, const osa_run_metrics_settings *s, int n_setpoints,
                         const double *setpoint_time, const double *setpoint_value, double payload,
                         double release_time, double omega_max);

/* One tick at time t, period dt: true position pos[3] and Euler angles euler[3],
 * the controller's output (ref_pos, ref_euler), the applied command U, and
 * the rotor excess of U against the true vehicle. */
void osa_run_metrics_tick(osa_run_metrics *m, double t, double dt, const double pos[3],
                          const double euler[3], const osa_output *out, const double U[4],
                          double rotor_excess);

/* The OSA_RM_COUNT values of m (NaN where not applicable). */
void osa_run_metrics_values(const osa_run_metrics *m, double out[OSA_RM_COUNT]);
/* The same for n accumulators: out[i * OSA_RM_COUNT + k]. */
void osa_run_metrics_values_n(const osa_run_metrics *m, size_t n, double *out);

/* Name of value k ("rmse_x", ...), NULL outside [0, OSA_RM_COUNT). */
const char *osa_run_metrics_name(int k);

/* sizeof(osa_run_metrics), so that a binding can hold an array of them as bytes. */
size_t osa_run_metrics_size(void);

#endif
