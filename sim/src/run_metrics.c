/* Streaming per-run metrics (definitions in run_metrics.h): a handful of
 * sums, maxima and counters per vehicle, updated once per controller tick. */
#include <math.h>
#include <string.h>
#include "osampc/run_metrics.h"
#include "osampc/angle.h"

/* The time tolerances of metrics.summarize / bench_metrics (ticks are k * dt). */
#define T_EPS        1e-9
#define SETPOINT_EPS 1e-12

static const char *const names[OSA_RM_COUNT] = {
    "rmse_x",
    "rmse_y",
    "rmse_z",
    "rmse_phi",
    "rmse_theta",
    "rmse_psi",
    "max_x",
    "max_y",
    "max_z",
    "max_phi",
    "max_theta",
    "max_psi",
    "release_error",
    "drop_dev",
    "recovery_s",
    "effort_U1",
    "effort_U2",
    "effort_U3",
    "effort_U4",
    "at_bound_U1",
    "at_bound_U2",
    "at_bound_U3",
    "at_bound_U4",
    "at_bound_any",
    "rotor_viol",
    "max_rotor_excess",
    "min_altitude",
    "ground_ticks",
    "ground_after_takeoff",
    "max_pos_err",
    "non_finite",
    "ticks",
};

const char *osa_run_metrics_name(int k) { return (k >= 0 && k < OSA_RM_COUNT) ? names[k] : 0; }

size_t osa_run_metrics_size(void) { return sizeof(osa_run_metrics); }

int osa_run_metrics_init(osa_run_metrics *m, const osa_run_metrics_settings *s, int n_setpoints,
                         const double *setpoint_time, const double *setpoint_value, double payload,
                         double release_time, double omega_max)
{
    int k;
    if (!m || !s || n_setpoints < 1 || !setpoint_time || !setpoint_value) return -1;
    memset(m, 0, sizeof *m);
    m->s = *s;
    m->min_z = INFINITY;
    m->release_error = m->drop_dev = NAN;
    m->recovered_at = NAN;
    m->rotor_excess_tol = s->rotor_tolerance * omega_max;
    for (k = 0; k < 4; k++) { /* at_bound's thresholds, once rather than at every tick */
        m->bound_lo[k] = s->U_min[k] + 1e-9 * fmax(1.0, fabs(s->U_min[k]));
        m->bound_hi[k] = s->U_max[k] - 1e-9 * fmax(1.0, fabs(s->U_max[k]));
    }
    m->has_release = payload > 0.0 && isfinite(release_time);
    m->release_time = release_time;
    /* z setpoint in force at the release, and the window's end */
    m->window_end = release_time + s->recovery_window;
    k = 0;
    for (int j = 0; j < n_setpoints; j++) {
        if (setpoint_time[j] <= release_time + SETPOINT_EPS) k = j;
        if (setpoint_time[j] > release_time + T_EPS && setpoint_time[j] < m->window_end)
            m->window_end = setpoint_time[j];
    }
    m->z_target = setpoint_value[4 * k + 2];
    m->band_abs = s->recovery_band * fabs(m->z_target);
    return 0;
}

static void track_max(double *acc, double a)
{
    if (a > *acc) *acc = a;
}

/* The per-tick work is the campaign's overhead over the bare C loop (issue 9): sums and
 * compares only; the roots, the finiteness test and the divisions wait for _values. */
void osa_run_metrics_tick(osa_run_metrics *m, double t, double dt, const double pos[3],
                          const double euler[3], const osa_output *out, const double U[4],
                          double rotor_excess)
{
    double e[6];
    int k, any = 0;
    for (k = 0; k < 3; k++) {
        e[k] = pos[k] - (double)out->ref_pos[k];
        e[3 + k] = euler[k] - (double)out->ref_euler[k];
    }
    e[5] = osa_wrap_angle(e[5]); /* the yaw reference may leave (-pi, pi] */
    for (k = 0; k < 6; k++) {
        m->sum_sq[k] += e[k] * e[k];
        track_max(&m->max_abs[k], fabs(e[k]));
    }
    track_max(&m->max_pos_err_sq, e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    for (k = 0; k < 4; k++) {
        const int at = U[k] <= m->bound_lo[k] || U[k] >= m->bound_hi[k];
        m->effort[k] += U[k] * U[k] * dt;
        m->at_bound[k] += at;
        any |= at;
    }
    m->at_bound_any += any;
    if (rotor_excess > m->rotor_excess_tol) m->rotor_viol++;
    track_max(&m->max_rotor_excess, rotor_excess);

    if (pos[2] < m->min_z) m->min_z = pos[2];
    if (pos[2] <= 0.0) {
        m->ground_ticks++;
        if (m->airborne) m->ground_after_takeoff++;
    }
    if (pos[2] > m->s.takeoff_height) m->airborne = 1;

    if (m->has_release && t >= m->release_time - T_EPS) {
        if (!m->released) {
            m->released = 1;
            m->release_error = pos[2] - m->z_target;
        }
        if (t < m->window_end - T_EPS) {
            const int inside = fabs(pos[2] - m->z_target) <= m->band_abs;
            if (m->window_ticks == 0)
                m->drop_dev = fabs(e[2]);
            else
                track_max(&m->drop_dev, fabs(e[2]));
            if (inside && (!m->window_last_inside || m->window_ticks == 0)) m->recovered_at = t;
            if (!inside) m->ever_outside = 1;
            m->window_last_inside = inside;
            m->window_ticks++;
        }
    }
    m->ticks++;
}

void osa_run_metrics_values(const osa_run_metrics *m, double v[OSA_RM_COUNT])
{
    const double n = (double)m->ticks;
    int k;
    for (k = 0; k < OSA_RM_COUNT; k++) v[k] = NAN;
    if (m->ticks > 0) {
        for (k = 0; k < 6; k++) {
            v[OSA_RM_RMSE_X + k] = sqrt(m->sum_sq[k] / n);
            v[OSA_RM_MAX_X + k] = m->max_abs[k];
        }
        for (k = 0; k < 4; k++) v[OSA_RM_AT_BOUND_U1 + k] = (double)m->at_bound[k] / n;
        v[OSA_RM_AT_BOUND_ANY] = (double)m->at_bound_any / n;
        v[OSA_RM_ROTOR_VIOL] = (double)m->rotor_viol / n;
        v[OSA_RM_MAX_ROTOR_EXCESS] = m->max_rotor_excess;
        v[OSA_RM_MIN_ALTITUDE] = m->min_z;
        v[OSA_RM_MAX_POS_ERR] = sqrt(m->max_pos_err_sq);
    }
    for (k = 0; k < 4; k++) v[OSA_RM_EFFORT_U1 + k] = m->effort[k];
    v[OSA_RM_RELEASE_ERROR] = m->release_error;
    if (m->window_ticks > 0) {
        v[OSA_RM_DROP_DEV] = m->drop_dev;
        /* recovered: the window ends inside the band; 0 if it never left it */
        if (m->window_last_inside)
            v[OSA_RM_RECOVERY_S] = m->ever_outside ? m->recovered_at - m->release_time : 0.0;
    }
    v[OSA_RM_GROUND_TICKS] = (double)m->ground_ticks;
    v[OSA_RM_GROUND_AFTER_TAKEOFF] = (double)m->ground_after_takeoff;
    /* an error that was ever NaN or infinite left its sum of squares so */
    v[OSA_RM_NON_FINITE] = 0.0;
    for (k = 0; k < 6; k++)
        if (!isfinite(m->sum_sq[k])) v[OSA_RM_NON_FINITE] = 1.0;
    v[OSA_RM_TICKS] = n;
}

void osa_run_metrics_values_n(const osa_run_metrics *m, size_t n, double *out)
{
    size_t i;
    if (!m || !out) return;
    for (i = 0; i < n; i++) osa_run_metrics_values(&m[i], out + i * OSA_RM_COUNT);
}
