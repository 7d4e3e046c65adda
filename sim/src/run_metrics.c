/* Streaming per-run metrics (definitions in run_metrics.h): a handful of
 * sums, maxima and counters per vehicle, updated once per controller tick. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "osampc/run_metrics.h"
#include "osampc/angle.h"
#include "plant.h" /* OSA_SIM_CLONES */

/* The time tolerances of metrics.summarize / bench_metrics (ticks are k * dt). */
#define T_EPS        1e-9
#define SETPOINT_EPS 1e-12

/* Each value's name and unit (UTF-8; "" for the flag non_finite and the count ticks), in the
 * order of the OSA_RM_* enum: one table, so that neither can be missing or shifted. */
static const struct {
    const char *name, *unit;
} metrics[OSA_RM_COUNT] = {
    { "rmse_x", "m" },
    { "rmse_y", "m" },
    { "rmse_z", "m" },
    { "rmse_phi", "rad" },
    { "rmse_theta", "rad" },
    { "rmse_psi", "rad" },
    { "max_x", "m" },
    { "max_y", "m" },
    { "max_z", "m" },
    { "max_phi", "rad" },
    { "max_theta", "rad" },
    { "max_psi", "rad" },
    { "release_error", "m" },
    { "drop_dev", "m" },
    { "recovery_s", "s" },
    { "effort_U1", "N\xc2\xb2 s" },
    { "effort_U2", "N\xc2\xb2 s" },
    { "effort_U3", "N\xc2\xb2 s" },
    { "effort_U4", "N\xc2\xb2 m\xc2\xb2 s" },
    { "at_bound_U1", "fraction of ticks" },
    { "at_bound_U2", "fraction of ticks" },
    { "at_bound_U3", "fraction of ticks" },
    { "at_bound_U4", "fraction of ticks" },
    { "at_bound_any", "fraction of ticks" },
    { "rotor_viol", "fraction of ticks" },
    { "max_rotor_excess", "rad/s" },
    { "min_altitude", "m" },
    { "ground_ticks", "ticks" },
    { "ground_after_takeoff", "ticks" },
    { "max_pos_err", "m" },
    { "non_finite", "" },
    { "rolled_over_at", "s" },
    { "ticks", "" },
};

const char *osa_run_metrics_name(int k)
{
    return (k >= 0 && k < OSA_RM_COUNT) ? metrics[k].name : 0;
}

const char *osa_run_metrics_unit(int k)
{
    return (k >= 0 && k < OSA_RM_COUNT) ? metrics[k].unit : 0;
}

size_t osa_run_metrics_size(void) { return sizeof(osa_run_metrics); }

size_t osa_run_metrics_blocks(size_t n) { return (n + OSA_SIM_LANES - 1) / OSA_SIM_LANES; }

int osa_run_metrics_init(osa_run_metrics *b, int l, const osa_run_metrics_settings *s,
                         int n_setpoints, const double *setpoint_time, const double *setpoint_value,
                         double payload, double release_time, double omega_max)
{
    int j, k;
    if (!b || !s || l < 0 || l >= OSA_SIM_LANES || n_setpoints < 1 || !setpoint_time ||
        !setpoint_value)
        return -1;
    b->ticks[l] = 0.0;
    for (k = 0; k < 6; k++) b->sum_sq[k][l] = b->max_abs[k][l] = 0.0;
    for (k = 0; k < 4; k++) { /* at_bound's thresholds, once rather than at every tick */
        b->effort[k][l] = b->at_bound[k][l] = 0.0;
        b->bound_lo[k][l] = s->U_min[k] + 1e-9 * fmax(1.0, fabs(s->U_min[k]));
        b->bound_hi[k][l] = s->U_max[k] - 1e-9 * fmax(1.0, fabs(s->U_max[k]));
    }
    b->at_bound_any[l] = b->rotor_viol[l] = b->max_rotor_excess[l] = b->max_pos_err_sq[l] = 0.0;
    b->min_z[l] = INFINITY;
    b->ground_ticks[l] = b->ground_after_takeoff[l] = b->airborne[l] = b->released[l] = 0.0;
    b->release_error[l] = b->drop_dev[l] = b->recovered_at[l] = b->rolled_over_at[l] = NAN;
    b->window_ticks[l] = b->window_last_inside[l] = b->ever_outside[l] = 0.0;
    b->rotor_excess_tol[l] = s->rotor_tolerance * omega_max;
    b->takeoff_height[l] = s->takeoff_height;
    b->has_release[l] = payload > 0.0 && isfinite(release_time) ? 1.0 : 0.0;
    b->release_time[l] = release_time;
    /* z setpoint in force at the release, and the window's end */
    b->window_end[l] = release_time + s->recovery_window;
    k = 0;
    for (j = 0; j < n_setpoints; j++) {
        if (setpoint_time[j] <= release_time + SETPOINT_EPS) k = j;
        if (setpoint_time[j] > release_time + T_EPS && setpoint_time[j] < b->window_end[l])
            b->window_end[l] = setpoint_time[j];
    }
    b->z_target[l] = setpoint_value[4 * k + 2];
    b->band_abs[l] = s->recovery_band * fabs(b->z_target[l]);
    return 0;
}

/* The running maximum of m and a live lane's a, which a NaN a leaves alone; selects only,
 * on comparisons made whatever the lane (no conditional floating-point operation, which
 * GCC would not if-convert). */
static inline double keep_max(double m, double a, double on)
{
    const double live_a = on != 0.0 ? a : m;
    return a > m ? live_a : m;
}

/* The per-tick work is the campaign's overhead over the bare C loop (issue 9): sums and
 * compares only, the roots, the finiteness test and the divisions wait for _values. The
 * loop over the lanes is a vector loop (GCC 12 vectorises it only so): every condition is
 * a double, 1.0 or 0.0, every update a product with one or a select on one comparison.
 * "a > m ? a : m" is the running maximum that a NaN sample leaves alone. */
static inline __attribute__((always_inline)) void
tick_lanes(osa_run_metrics *restrict b, const osa_run_metrics_sample *restrict x, const int *live,
           int l0, int l1, double t, double dt)
{
    double yaw_err[OSA_SIM_LANES], on_lane[OSA_SIM_LANES], wrapped[2][OSA_SIM_LANES];
    const double (*tilt)[OSA_SIM_LANES] = x->euler; /* roll and pitch, in (-pi, pi] or -pi */
    int64_t out_of_range = 0;
    int l, k;
    /* the yaw reference may leave (-pi, pi]: the one wrap, where a lane needs it, out of
     * the vector loops */
    for (l = l0; l < l1; l++) {
        yaw_err[l] = x->euler[2][l] - x->ref_euler[2][l];
        on_lane[l] = !live || live[l] != 0 ? 1.0 : 0.0;
        out_of_range |=
            (int64_t)!(fabs(x->euler[0][l]) <= OSA_PI) | (int64_t)!(fabs(x->euler[1][l]) <= OSA_PI);
    }
    for (l = l0; l < l1; l++)
        if (yaw_err[l] > OSA_PI || yaw_err[l] <= -OSA_PI) yaw_err[l] = osa_wrap_angle(yaw_err[l]);
    if (out_of_range) { /* so may the paper plant's roll and pitch (-pi itself can stay) */
        for (k = 0; k < 2; k++)
            for (l = l0; l < l1; l++) {
                const double a = x->euler[k][l];
                wrapped[k][l] = (a > OSA_PI || a <= -OSA_PI) ? osa_wrap_angle(a) : a;
            }
        tilt = (const double (*)[OSA_SIM_LANES])wrapped;
    }
    for (l = l0; l < l1; l++) {
        const double on = on_lane[l], z = x->pos[2][l];
        double e[6], pos_err_sq, any = 0.0;
        for (k = 0; k < 3; k++) {
            e[k] = x->pos[k][l] - x->ref_pos[k][l];
            e[3 + k] = x->euler[k][l] - x->ref_euler[k][l];
        }
        e[5] = yaw_err[l];
        for (k = 0; k < 6; k++) {
            const double a = fabs(e[k]), sum = b->sum_sq[k][l] + e[k] * e[k];
            b->sum_sq[k][l] = on != 0.0 ? sum : b->sum_sq[k][l];
            b->max_abs[k][l] = keep_max(b->max_abs[k][l], a, on);
        }
        pos_err_sq = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        b->max_pos_err_sq[l] = keep_max(b->max_pos_err_sq[l], pos_err_sq, on);
        for (k = 0; k < 4; k++) {
            const double U = x->U[k][l], effort = b->effort[k][l] + U * U * dt;
            const double below = U <= b->bound_lo[k][l] ? 1.0 : 0.0;
            const double at = U >= b->bound_hi[k][l] ? 1.0 : below;
            b->effort[k][l] = on != 0.0 ? effort : b->effort[k][l];
            b->at_bound[k][l] += at * on;
            any = at > any ? at : any;
        }
        b->at_bound_any[l] += any * on;
        b->rotor_viol[l] += (x->rotor_excess[l] > b->rotor_excess_tol[l] ? 1.0 : 0.0) * on;
        b->max_rotor_excess[l] = keep_max(b->max_rotor_excess[l], x->rotor_excess[l], on);

        b->min_z[l] = -keep_max(-b->min_z[l], -z, on);
        b->ground_ticks[l] += (z <= 0.0 ? 1.0 : 0.0) * on;
        b->ground_after_takeoff[l] += (z <= 0.0 ? b->airborne[l] : 0.0) * on;
        b->airborne[l] = (z > b->takeoff_height[l] ? on : 0.0) != 0.0 ? 1.0 : b->airborne[l];
        {
            /* cos(phi) cos(theta) < 0 without the cosines: exactly one of the wrapped angles
             * beyond pi/2 (the double nearest pi/2 is below it, and its cosine positive) */
            const double over_phi = fabs(tilt[0][l]) > OSA_PI / 2.0 ? 1.0 : 0.0;
            const double over_theta = fabs(tilt[1][l]) > OSA_PI / 2.0 ? 1.0 : 0.0;
            const double down = over_phi != over_theta ? on : 0.0;
            const double first = b->rolled_over_at[l] != b->rolled_over_at[l] ? down : 0.0;
            b->rolled_over_at[l] = first != 0.0 ? t : b->rolled_over_at[l];
        }

        {
            /* the release: its first tick, and the drop window's ticks */
            const double after =
                b->has_release[l] * (t >= b->release_time[l] - T_EPS ? 1.0 : 0.0) * on;
            const double first = after * (1.0 - b->released[l]);
            const double window = after * (t < b->window_end[l] - T_EPS ? 1.0 : 0.0);
            const double opening = window * (b->window_ticks[l] == 0.0 ? 1.0 : 0.0);
            const double dev = fabs(e[2]), grown = dev > b->drop_dev[l] ? dev : b->drop_dev[l];
            const double inside = fabs(z - b->z_target[l]) <= b->band_abs[l] ? 1.0 : 0.0;
            const double enters =
                window * inside * (b->window_last_inside[l] == 0.0 ? 1.0 : opening);
            b->release_error[l] = first != 0.0 ? z - b->z_target[l] : b->release_error[l];
            b->released[l] = after != 0.0 ? 1.0 : b->released[l];
            const double dev_now = opening != 0.0 ? dev : grown;
            b->drop_dev[l] = window != 0.0 ? dev_now : b->drop_dev[l];
            b->recovered_at[l] = enters != 0.0 ? t : b->recovered_at[l];
            b->ever_outside[l] = window * (1.0 - inside) != 0.0 ? 1.0 : b->ever_outside[l];
            b->window_last_inside[l] = window != 0.0 ? inside : b->window_last_inside[l];
            b->window_ticks[l] += window;
        }
        b->ticks[l] += on;
    }
}

OSA_SIM_CLONES void osa_run_metrics_tick(osa_run_metrics *restrict b,
                                         const osa_run_metrics_sample *restrict x, const int *live,
                                         int l0, int l1, double t, double dt)
{
    if (l0 < 0) l0 = 0;
    if (l1 > OSA_SIM_LANES) l1 = OSA_SIM_LANES;
    if (l0 == 0 && l1 == OSA_SIM_LANES) /* a whole block: loops of a known length */
        tick_lanes(b, x, live, 0, OSA_SIM_LANES, t, dt);
    else
        tick_lanes(b, x, live, l0, l1, t, dt);
}

void osa_run_metrics_values(const osa_run_metrics *b, int l, double v[OSA_RM_COUNT])
{
    const double n = b->ticks[l];
    int k;
    for (k = 0; k < OSA_RM_COUNT; k++) v[k] = NAN;
    if (n > 0.0) {
        for (k = 0; k < 6; k++) {
            v[OSA_RM_RMSE_X + k] = sqrt(b->sum_sq[k][l] / n);
            v[OSA_RM_MAX_X + k] = b->max_abs[k][l];
        }
        for (k = 0; k < 4; k++) v[OSA_RM_AT_BOUND_U1 + k] = b->at_bound[k][l] / n;
        v[OSA_RM_AT_BOUND_ANY] = b->at_bound_any[l] / n;
        v[OSA_RM_ROTOR_VIOL] = b->rotor_viol[l] / n;
        v[OSA_RM_MAX_ROTOR_EXCESS] = b->max_rotor_excess[l];
        v[OSA_RM_MIN_ALTITUDE] = b->min_z[l];
        v[OSA_RM_MAX_POS_ERR] = sqrt(b->max_pos_err_sq[l]);
    }
    for (k = 0; k < 4; k++) v[OSA_RM_EFFORT_U1 + k] = b->effort[k][l];
    v[OSA_RM_RELEASE_ERROR] = b->release_error[l];
    v[OSA_RM_ROLLED_OVER_AT] = b->rolled_over_at[l];
    if (b->window_ticks[l] > 0.0) {
        v[OSA_RM_DROP_DEV] = b->drop_dev[l];
        /* recovered: the window ends inside the band; 0 if it never left it */
        if (b->window_last_inside[l] != 0.0)
            v[OSA_RM_RECOVERY_S] =
                b->ever_outside[l] != 0.0 ? b->recovered_at[l] - b->release_time[l] : 0.0;
    }
    v[OSA_RM_GROUND_TICKS] = b->ground_ticks[l];
    v[OSA_RM_GROUND_AFTER_TAKEOFF] = b->ground_after_takeoff[l];
    /* an error that was ever NaN or infinite left its sum of squares so */
    v[OSA_RM_NON_FINITE] = 0.0;
    for (k = 0; k < 6; k++)
        if (!isfinite(b->sum_sq[k][l])) v[OSA_RM_NON_FINITE] = 1.0;
    v[OSA_RM_TICKS] = n;
}

void osa_run_metrics_values_n(const osa_run_metrics *m, size_t n, double *out)
{
    size_t i;
    if (!m || !out) return;
    for (i = 0; i < n; i++)
        osa_run_metrics_values(&m[i / OSA_SIM_LANES], (int)(i % OSA_SIM_LANES),
                               out + i * OSA_RM_COUNT);
}
