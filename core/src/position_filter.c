/* Translational filter of the sensing model "imu+position"
 * (position_filter.h, docs/model.md §5c).
 *
 * Per world axis the channel of estimator.c, state (p, v, d) with b = 1/M,
 * predicted with the thrust acceleration a = R e3 U1/M - g e3 held over dt
 * (osa_kf_channel_predict: the exact discretisation), then two scalar
 * measurements with H = h e_k:
 *   accelerometer  z = R (f_m - e3 U1/M) = d/M + n_a,  H = [0, 0, 1/M], r = N^2 / dt;
 *   position       z = p + n_p,                       H = [1, 0, 0],   r = sigma_pos^2,
 * the position one at the sample it was taken at, followed by a
 * re-propagation through the ring buffer to the newest sample. */
#include "osampc/position_filter.h"
#include "osampc/attitude_filter.h"
#include "osampc/vehicle.h"

#define RING (OSA_PF_MAX_DELAY_STEPS + 1)
/* Covariance diagonal cap: sigma = OSA_PF_MAX_STATE (position without any
 * position fix grows as q_a t^3 / 3). */
#define MAX_VAR (OSA_PF_MAX_STATE * OSA_PF_MAX_STATE)

/* ---------- parameters ---------- */

void osa_posfilter_params_default(osa_posfilter_params *p)
{
    osa_estimator_params paper; /* the paper estimator's defaults, for the force state */
    int i;
    osa_estimator_params_default(&paper);
    p->mass = paper.model.mass;
    p->gravity = paper.model.gravity;
    /* MPU-6000 accelerometer: 400 ug/sqrt(Hz) (docs/model.md §5c). */
    p->accel_noise_density = OSA_R(400e-6) * paper.model.gravity;
    osa_posfilter_params_sensor(p, OSA_PF_SENSOR_MOCAP);
    /* The attitude estimate's error dtheta tilts the thrust the model uses:
     * g dtheta, 0.1 m/s^2 for 0.01 rad, correlated over ~1 s: intensity
     * 2 (g dtheta)^2 tau = 0.02 m^2/s^3 (docs/model.md §5c). */
    p->q_accel = OSA_R(2e-2);
    /* The force assumptions of the paper estimator: its random walk and prior. */
    p->q_force = paper.q_force;
    p->sigma0_vel = OSA_R(0.5);
    for (i = 0; i < 3; i++) p->sigma0_force[i] = paper.sigma0_force[i];
}

void osa_posfilter_params_sensor(osa_posfilter_params *p, int sensor)
{
    osa_real sigma;
    if (sensor == OSA_PF_SENSOR_MOCAP)
        sigma = OSA_R(1e-3); /* motion capture, ~100 Hz */
    else if (sensor == OSA_PF_SENSOR_GNSS)
        sigma = OSA_R(1.0); /* GNSS, ~10 Hz, 0.5-2 m */
    else
        return;
    p->sigma_pos[0] = p->sigma_pos[1] = p->sigma_pos[2] = sigma;
}

/* In [OSA_PF_MIN_PARAM, OSA_PF_MAX_PARAM], or 0 too if zero_ok: squares and
 * products of the fields stay normal numbers in float. */
static int in_range(osa_real v, int zero_ok)
{
    if (zero_ok && v == OSA_R(0.0)) return 1;
    return v >= OSA_PF_MIN_PARAM && v <= OSA_PF_MAX_PARAM;
}

int osa_posfilter_params_check(const osa_posfilter_params *p)
{
    if (!in_range(p->mass, 0)) return 1;
    if (!in_range(p->gravity, 1)) return 2;
    if (!in_range(p->accel_noise_density, 0)) return 3;
    if (!in_range(p->sigma_pos[0], 0) || !in_range(p->sigma_pos[1], 0) ||
        !in_range(p->sigma_pos[2], 0))
        return 4;
    if (!in_range(p->q_accel, 1)) return 5;
    if (!in_range(p->q_force, 0)) return 6;
    if (!in_range(p->sigma0_vel, 0)) return 7;
    if (!in_range(p->sigma0_force[0], 0) || !in_range(p->sigma0_force[1], 0) ||
        !in_range(p->sigma0_force[2], 0))
        return 8;
    return 0;
}

/* ---------- one axis ---------- */

static void load_axis(const osa_posfilter_sample *s, int i, osa_kf_channel *c)
{
    const osa_real *u = s->P[i];
    int k;
    for (k = 0; k < 3; k++) c->x[k] = s->x[i][k];
    c->P[0][0] = u[0];
    c->P[0][1] = c->P[1][0] = u[1];
    c->P[0][2] = c->P[2][0] = u[2];
    c->P[1][1] = u[3];
    c->P[1][2] = c->P[2][1] = u[4];
    c->P[2][2] = u[5];
}

static void store_axis(osa_posfilter_sample *s, int i, const osa_kf_channel *c)
{
    osa_real *u = s->P[i];
    int k;
    for (k = 0; k < 3; k++) s->x[i][k] = c->x[k];
    u[0] = c->P[0][0];
    u[1] = c->P[0][1];
    u[2] = c->P[0][2];
    u[3] = c->P[1][1];
    u[4] = c->P[1][2];
    u[5] = c->P[2][2];
}

/* Scalar update with H = h e_k, variance r, in Joseph form
 * P+ = (I - K H) P (I - K H)' + r K K': after a long time without a
 * position fix P00 / r exceeds 1 / eps of float, and the short form
 * P - K H P would cancel to a zero or negative variance. Returns 0, or 1
 * (state and P untouched) if the innovation variance or the posterior is
 * not usable. */
static int scalar_update(osa_kf_channel *c, int k, osa_real h, osa_real z, osa_real r,
                         osa_real *innov, osa_real *S_out)
{
    osa_real S = h * h * c->P[k][k] + r, K[3], AP[3][3], Pn[3][3], nu;
    int i, j;
    if (!(S > OSA_R(0.0)) || !osa_isfinite(S)) return 1;
    nu = z - h * c->x[k];
    for (i = 0; i < 3; i++) K[i] = c->P[i][k] * h / S;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) AP[i][j] = c->P[i][j] - K[i] * h * c->P[k][j];
    for (i = 0; i < 3; i++)
        for (j = i; j < 3; j++) Pn[i][j] = AP[i][j] - AP[i][k] * h * K[j] + r * K[i] * K[j];
    for (i = 0; i < 3; i++)
        if (!(Pn[i][i] > OSA_R(0.0)) || !osa_isfinite(Pn[i][i] + K[i] * nu)) return 1;
    for (i = 0; i < 3; i++) {
        c->x[i] += K[i] * nu;
        for (j = i; j < 3; j++) c->P[i][j] = c->P[j][i] = Pn[i][j];
    }
    if (innov) *innov = nu;
    if (S_out) *S_out = S;
    return 0;
}

/* Holds x in +-OSA_PF_MAX_STATE and diag(P) below MAX_VAR (by the congruence
 * D P D, D diagonal, which keeps P positive definite). */
static unsigned limit_axis(osa_kf_channel *c)
{
    unsigned status = 0;
    int i, j;
    for (i = 0; i < 3; i++) {
        if (osa_fabs(c->x[i]) > OSA_PF_MAX_STATE) {
            c->x[i] = c->x[i] > OSA_R(0.0) ? OSA_PF_MAX_STATE : -OSA_PF_MAX_STATE;
            status = OSA_PF_STATUS_STATE_LIMITED;
        }
        if (c->P[i][i] > MAX_VAR) {
            osa_real s = osa_sqrt(MAX_VAR / c->P[i][i]);
            for (j = 0; j < 3; j++) {
                c->P[i][j] *= s;
                c->P[j][i] *= s;
            }
            status = OSA_PF_STATUS_STATE_LIMITED;
        }
    }
    return status;
}

/* Landed: d = 0 at its prior sigma0_force[i]^2, uncorrelated with (p, v); the
 * resting model (gain 0) keeps it so, and the position update's gain on d
 * is then exactly 0. */
static void hold_force(const osa_posfilter *f, int i, osa_kf_channel *c)
{
    c->x[OSA_KF_DIST] = OSA_R(0.0);
    c->P[0][2] = c->P[2][0] = c->P[1][2] = c->P[2][1] = OSA_R(0.0);
    c->P[2][2] = f->p.sigma0_force[i] * f->p.sigma0_force[i];
}

/* The IMU step of sample s on the three axes c (from the previous
 * posterior): predict over s->dt, accelerometer update. Landed: predict
 * with the resting model, no accelerometer update (it measures the
 * ground's reaction). Returns status bits; nonzero NUMERIC means c is not
 * usable. */
static unsigned imu_step(osa_posfilter *f, const osa_posfilter_sample *s, osa_kf_channel c[3])
{
    const osa_real b = f->model.gain,
                   r = f->p.accel_noise_density * f->p.accel_noise_density / s->dt;
    unsigned status = 0;
    int i;
    if (s->dt != f->step.dt) osa_kf_channel_discretise(&f->model, s->dt, &f->step);
    if (s->landed) {
        osa_kf_channel_model rest = f->model;
        osa_kf_channel_step rest_step;
        rest.gain = OSA_R(0.0);
        osa_kf_channel_discretise(&rest, s->dt, &rest_step);
        for (i = 0; i < 3; i++) {
            hold_force(f, i, &c[i]);
            osa_kf_channel_predict(&c[i], &rest_step, s->acc_model[i]);
            status |= limit_axis(&c[i]);
            hold_force(f, i, &c[i]); /* P_dd grew by q_F dt: the prior again */
            if (!osa_kf_channel_finite(&c[i])) status |= OSA_PF_STATUS_NUMERIC;
        }
        return status;
    }
    for (i = 0; i < 3; i++) {
        osa_kf_channel_predict(&c[i], &f->step, s->acc_model[i]);
        status |= limit_axis(&c[i]);
        if (scalar_update(&c[i], OSA_KF_DIST, b, s->acc_resid[i], r, 0, 0))
            status |= OSA_PF_STATUS_NUMERIC;
        status |= limit_axis(&c[i]);
        if (!osa_kf_channel_finite(&c[i])) status |= OSA_PF_STATUS_NUMERIC;
    }
    return status;
}

/* The position update of sample s on c; innovation and variance to innov/S. */
static unsigned position_step(const osa_posfilter *f, const osa_posfilter_sample *s,
                              osa_kf_channel c[3], osa_real innov[3], osa_real S[3])
{
    unsigned status = 0;
    int i;
    for (i = 0; i < 3; i++) {
        osa_real sp = f->p.sigma_pos[i];
        if (scalar_update(&c[i], OSA_KF_POS, OSA_R(1.0), s->pos[i], sp * sp, &innov[i], &S[i]))
            status |= OSA_PF_STATUS_NUMERIC;
        status |= limit_axis(&c[i]);
    }
    return status;
}

static void update_acc_world(osa_posfilter *f)
{
    const osa_posfilter_sample *s = &f->buf[f->head];
    int i;
    for (i = 0; i < 3; i++) f->acc_world[i] = s->acc_model[i] + f->model.gain * f->axis[i].x[2];
}

/* ---------- life cycle ---------- */

void osa_posfilter_init(osa_posfilter *f, const osa_posfilter_params *p)
{
    osa_real zero[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    f->params_bad = (unsigned)osa_posfilter_params_check(p);
    if (f->params_bad)
        osa_posfilter_params_default(&f->p); /* finite numbers for the frozen estimate */
    else
        f->p = *p;
    f->model.gain = OSA_R(1.0) / f->p.mass;
    f->model.q_accel = f->p.q_accel;
    f->model.q_dist = f->p.q_force;
    f->model.r_pos = f->p.sigma_pos[0] * f->p.sigma_pos[0]; /* unused: per axis in position_step */
    f->model.r_vel = OSA_R(0.0);
    f->model.wrap = 0;
    f->step.dt = OSA_R(0.0);
    f->landed = 0;
    osa_posfilter_reset(f, zero);
}

/* (finite too: NaN and inf fail the comparison) */
static int usable(osa_real v) { return osa_fabs(v) <= OSA_PF_MAX_ABS_INPUT; }

unsigned osa_posfilter_reset(osa_posfilter *f, const osa_real pos0[3])
{
    osa_posfilter_sample *s = &f->buf[0];
    unsigned status = 0;
    int i;
    for (i = 0; i < 3; i++) {
        osa_real x0[3], P0[3], sp = f->p.sigma_pos[i];
        x0[0] = pos0[i];
        if (!usable(x0[0])) {
            x0[0] = OSA_R(0.0);
            status = OSA_PF_STATUS_BAD_INPUT;
        }
        x0[1] = x0[2] = OSA_R(0.0);
        P0[0] = sp * sp;
        P0[1] = f->p.sigma0_vel * f->p.sigma0_vel;
        P0[2] = f->p.sigma0_force[i] * f->p.sigma0_force[i];
        osa_kf_channel_init(&f->axis[i], x0, P0);
        store_axis(s, i, &f->axis[i]);
        s->acc_model[i] = s->acc_resid[i] = s->pos[i] = OSA_R(0.0);
        f->pos_innov[i] = f->pos_S[i] = f->acc_world[i] = OSA_R(0.0);
    }
    s->dt = OSA_R(0.0);
    s->has_pos = 0;
    s->landed = 0;
    f->head = 0;
    f->count = 1;
    return status | (f->params_bad ? OSA_PF_STATUS_BAD_PARAMS : 0u);
}

/* ---------- IMU sample ---------- */

void osa_posfilter_set_landed(osa_posfilter *f, int landed) { f->landed = landed != 0; }

unsigned osa_posfilter_imu(osa_posfilter *f, const osa_real q[4], const osa_real f_m[3],
                           osa_real U1, osa_real dt)
{
    osa_posfilter_sample s;
    osa_kf_channel c[3];
    osa_real qn[4], n2 = OSA_R(0.0), R[3][3], t[3];
    unsigned status;
    int i, ok = usable(U1) && osa_isfinite(dt) && dt >= OSA_PF_MIN_DT && dt <= OSA_PF_MAX_DT;

    if (f->params_bad) return OSA_PF_STATUS_BAD_PARAMS;
    for (i = 0; i < 3; i++) ok = ok && usable(f_m[i]);
    for (i = 0; i < 4; i++) {
        ok = ok && osa_isfinite(q[i]) && osa_fabs(q[i]) <= OSA_R(2.0);
        n2 += q[i] * q[i];
    }
    /* A unit quaternion is expected; far from unit it is not an attitude. */
    if (!ok || !(n2 >= OSA_R(0.25)) || !(n2 <= OSA_R(4.0))) return OSA_PF_STATUS_BAD_INPUT;

    n2 = OSA_R(1.0) / osa_sqrt(n2);
    for (i = 0; i < 4; i++) qn[i] = q[i] * n2;
    osa_att_rotation(qn, R);
    /* Thrust per mass along body z; the accelerometer minus it is what the
     * external force does: z = R (f_m - e3 U1/M) = d/M + n_a. */
    t[0] = f_m[0];
    t[1] = f_m[1];
    t[2] = f_m[2] - U1 * f->model.gain;
    for (i = 0; i < 3; i++) {
        s.acc_model[i] = f->landed
                             ? OSA_R(0.0) /* the ground holds the vehicle */
                             : R[i][2] * U1 * f->model.gain - (i == 2 ? f->p.gravity : OSA_R(0.0));
        s.acc_resid[i] = R[i][0] * t[0] + R[i][1] * t[1] + R[i][2] * t[2];
        s.pos[i] = OSA_R(0.0);
        c[i] = f->axis[i];
    }
    s.dt = dt;
    s.has_pos = 0;
    s.landed = f->landed;

    status = imu_step(f, &s, c);
    if (status & OSA_PF_STATUS_NUMERIC) return status; /* estimate kept */
    f->head = (f->head + 1) % RING;
    if (f->count < RING) f->count++;
    for (i = 0; i < 3; i++) {
        f->axis[i] = c[i];
        store_axis(&s, i, &c[i]);
    }
    f->buf[f->head] = s;
    update_acc_world(f);
    return status;
}

/* ---------- delayed position ---------- */

unsigned osa_posfilter_position(osa_posfilter *f, const osa_real pos[3], osa_real latency)
{
    osa_kf_channel c[3];
    osa_real age = OSA_R(0.0), innov[3], S[3];
    unsigned status;
    int i, n = 0, idx;

    if (f->params_bad) return OSA_PF_STATUS_BAD_PARAMS;
    for (i = 0; i < 3; i++)
        if (!usable(pos[i])) return OSA_PF_STATUS_BAD_INPUT;
    if (!osa_isfinite(latency) || !(latency >= OSA_R(0.0))) return OSA_PF_STATUS_BAD_INPUT;

    /* The sample nearest to the measurement time: n samples back, age
     * (now minus its time) the sum of the dt after it. */
    while (n + 1 < f->count) {
        osa_real next = age + f->buf[(f->head - n + RING) % RING].dt;
        if (!(next - latency < latency - age)) break;
        age = next;
        n++;
    }
    /* Beyond half a sample past the oldest one (or before the reset). */
    if (latency - age > OSA_R(0.5) * f->buf[f->head].dt) return OSA_PF_STATUS_TOO_OLD;

    idx = (f->head - n + RING) % RING;
    {
        osa_posfilter_sample *s = &f->buf[idx];
        osa_posfilter_sample trial = *s;
        for (i = 0; i < 3; i++) {
            /* The sub-sample rest t_sample - t_meas = latency - age, moved
             * with the estimated velocity. */
            trial.pos[i] = pos[i] + s->x[i][1] * (latency - age);
            load_axis(s, i, &c[i]);
        }
        trial.has_pos = 1;
        status = position_step(f, &trial, c, innov, S);
        if (status & OSA_PF_STATUS_NUMERIC) return status; /* measurement dropped */
        for (i = 0; i < 3; i++) {
            store_axis(&trial, i, &c[i]);
            f->pos_innov[i] = innov[i];
            f->pos_S[i] = S[i];
        }
        *s = trial;
    }
    /* Re-propagate to now with the stored inputs (and the stored position
     * measurements of later samples). A numeric failure stops it: the
     * samples from there on, the current estimate among them, stay as
     * they were. */
    while (n > 0) {
        osa_posfilter_sample *s;
        osa_real inn[3], Sv[3];
        unsigned st;
        n--;
        idx = (f->head - n + RING) % RING;
        s = &f->buf[idx];
        st = imu_step(f, s, c);
        if (!(st & OSA_PF_STATUS_NUMERIC) && s->has_pos) st |= position_step(f, s, c, inn, Sv);
        status |= st;
        if (st & OSA_PF_STATUS_NUMERIC) return status;
        for (i = 0; i < 3; i++) store_axis(s, i, &c[i]);
    }
    for (i = 0; i < 3; i++) f->axis[i] = c[i];
    update_acc_world(f);
    return status;
}

/* ---------- output ---------- */

void osa_posfilter_get(const osa_posfilter *f, osa_real pos[3], osa_real vel[3], osa_real force[3],
                       osa_real acc_world[3])
{
    int i;
    for (i = 0; i < 3; i++) {
        if (pos) pos[i] = f->axis[i].x[OSA_KF_POS];
        if (vel) vel[i] = f->axis[i].x[OSA_KF_VEL];
        if (force) force[i] = f->axis[i].x[OSA_KF_DIST];
        if (acc_world) acc_world[i] = f->acc_world[i];
    }
}

void osa_posfilter_fill(const osa_posfilter *f, osa_measurement *m)
{
    osa_posfilter_get(f, m->pos, m->vel, m->force_ext, 0);
}

void osa_posfilter_axis(const osa_posfilter *f, int axis, osa_real x[3], osa_real P[3][3])
{
    int i, j, ok = axis >= 0 && axis < 3;
    for (i = 0; i < 3; i++) {
        x[i] = ok ? f->axis[axis].x[i] : OSA_R(0.0);
        for (j = 0; j < 3; j++) P[i][j] = ok ? f->axis[axis].P[i][j] : OSA_R(0.0);
    }
}

void osa_posfilter_innovation(const osa_posfilter *f, int axis, osa_real *innov, osa_real *S)
{
    int ok = axis >= 0 && axis < 3;
    *innov = ok ? f->pos_innov[axis] : OSA_R(0.0);
    *S = ok ? f->pos_S[axis] : OSA_R(0.0);
}
