/* Kalman filter per channel with a disturbance state, for the sensing model
 * "paper" (estimator.h, docs/model.md §5a).
 *
 * Channel model, state x = (p, v, d), over one tick of length T with the
 * model acceleration a held:
 *     x+ = F x + (T^2/2, T, 0) a,   F = [[1, T, b T^2/2], [0, 1, b T], [0, 0, 1]]
 *     Q  = q_a [[T^3/3, T^2/2, 0], [T^2/2, T, 0], [0, 0, 0]]
 *        + q_d [[b^2 T^5/20, b^2 T^4/8, b T^3/6], [b^2 T^4/8, b^2 T^3/3, b T^2/2],
 *               [b T^3/6, b T^2/2, T]]
 * (Q = int_0^T e^{As} G Qc G' e^{A's} ds, exact for white q_a on v' and
 * white q_d on d'). Measurement z = (p, v) + noise, R = diag(r_p, r_v). */
#include "osampc/estimator.h"
#include "finite.h"

/* ---------- one channel ---------- */

void osa_kf_channel_init(osa_kf_channel *c, const osa_real x0[3], const osa_real P0_diag[3])
{
    int i, j;
    for (i = 0; i < 3; i++) {
        c->x[i] = x0[i];
        for (j = 0; j < 3; j++) c->P[i][j] = (i == j) ? P0_diag[i] : OSA_R(0.0);
    }
    c->innov[0] = c->innov[1] = OSA_R(0.0);
    c->S[0][0] = c->S[0][1] = c->S[1][0] = c->S[1][1] = OSA_R(0.0);
}

void osa_kf_channel_discretise(const osa_kf_channel_model *m, osa_real dt, osa_kf_channel_step *s)
{
    const osa_real T = dt, T2 = T * T, T3 = T2 * T, b = m->gain, qa = m->q_accel, qd = m->q_dist;
    s->dt = dt;
    s->F01 = T;
    s->F02 = b * T2 / OSA_R(2.0);
    s->F12 = b * T;
    s->Q[0][0] = qa * T3 / OSA_R(3.0) + qd * b * b * T3 * T2 / OSA_R(20.0);
    s->Q[0][1] = qa * T2 / OSA_R(2.0) + qd * b * b * T2 * T2 / OSA_R(8.0);
    s->Q[1][1] = qa * T + qd * b * b * T3 / OSA_R(3.0);
    s->Q[0][2] = qd * b * T3 / OSA_R(6.0);
    s->Q[1][2] = qd * b * T2 / OSA_R(2.0);
    s->Q[2][2] = qd * T;
    s->Q[1][0] = s->Q[0][1];
    s->Q[2][0] = s->Q[0][2];
    s->Q[2][1] = s->Q[1][2];
}

/* The state part of the time update. */
static void predict_state(osa_kf_channel *c, const osa_kf_channel_step *s, osa_real accel)
{
    const osa_real T = s->dt;
    /* The acceleration held over the tick: the model's plus the disturbance's. */
    const osa_real acc_T = T * accel + s->F12 * c->x[2];
    c->x[0] += T * c->x[1] + OSA_R(0.5) * T * acc_T;
    c->x[1] += acc_T;
}

/* The covariance part: P = F P F' + Q. */
static void predict_covariance(osa_kf_channel *c, const osa_kf_channel_step *s)
{
    const osa_real F01 = s->F01, F02 = s->F02, F12 = s->F12;
    osa_real FP[3][3];
    int i, j;
    /* F P, then (F P) F' + Q; F is unit upper triangular. */
    for (j = 0; j < 3; j++) {
        FP[0][j] = c->P[0][j] + F01 * c->P[1][j] + F02 * c->P[2][j];
        FP[1][j] = c->P[1][j] + F12 * c->P[2][j];
        FP[2][j] = c->P[2][j];
    }
    /* Upper triangle, mirrored: P stays exactly symmetric. */
    for (i = 0; i < 3; i++) {
        c->P[i][2] = FP[i][2] + s->Q[i][2];
        if (i <= 1) c->P[i][1] = FP[i][1] + F12 * FP[i][2] + s->Q[i][1];
        if (i == 0) c->P[0][0] = FP[0][0] + F01 * FP[0][1] + F02 * FP[0][2] + s->Q[0][0];
    }
    c->P[1][0] = c->P[0][1];
    c->P[2][0] = c->P[0][2];
    c->P[2][1] = c->P[1][2];
}

void osa_kf_channel_predict(osa_kf_channel *c, const osa_kf_channel_step *s, osa_real accel)
{
    predict_state(c, s, accel);
    predict_covariance(c, s);
}

/* The gain K = P H' S^-1 and the covariance of the measurement update.
 * Returns 1 (P unchanged) if S or the new P is not positive. */
static int update_covariance(osa_kf_channel *c, const osa_kf_channel_model *m, osa_real K[3][2])
{
    osa_real S00 = c->P[0][0] + m->r_pos, S01 = c->P[0][1], S11 = c->P[1][1] + m->r_vel;
    osa_real det = S00 * S11 - S01 * S01, Si00, Si01, Si11, Pn[3][3];
    int i, j;
    if (!(S00 > OSA_R(0.0)) || !(det > OSA_R(0.0)) || !osa_isfinite(det)) return 1;
    det = OSA_R(1.0) / det;
    Si00 = S11 * det;
    Si01 = -S01 * det;
    Si11 = S00 * det;
    /* H = [I2 0], so P H' is the first two columns of P. */
    for (i = 0; i < 3; i++) {
        K[i][0] = c->P[i][0] * Si00 + c->P[i][1] * Si01;
        K[i][1] = c->P[i][0] * Si01 + c->P[i][1] * Si11;
    }
    /* P+ = P - K (H P): upper triangle, then mirrored. */
    for (i = 0; i < 3; i++)
        for (j = i; j < 3; j++) Pn[i][j] = c->P[i][j] - K[i][0] * c->P[0][j] - K[i][1] * c->P[1][j];
    if (!(Pn[0][0] > OSA_R(0.0)) || !(Pn[1][1] > OSA_R(0.0)) || !(Pn[2][2] > OSA_R(0.0)) ||
        !osa_isfinite(Pn[0][0] + Pn[1][1] + Pn[2][2]))
        return 1;
    for (i = 0; i < 3; i++)
        for (j = i; j < 3; j++) c->P[i][j] = c->P[j][i] = Pn[i][j];
    c->S[0][0] = S00;
    c->S[0][1] = c->S[1][0] = S01;
    c->S[1][1] = S11;
    return 0;
}

/* The state part of the measurement update with the gain K. */
static void correct_state(osa_kf_channel *c, const osa_kf_channel_model *m, const osa_real K[3][2],
                          osa_real z_pos, osa_real z_vel)
{
    osa_real nu[2];
    int i;
    nu[0] = z_pos - c->x[0];
    if (m->wrap) nu[0] = osa_wrap_angle(nu[0]);
    nu[1] = z_vel - c->x[1];
    for (i = 0; i < 3; i++) c->x[i] += K[i][0] * nu[0] + K[i][1] * nu[1];
    if (m->wrap) c->x[0] = osa_wrap_angle(c->x[0]);
    c->innov[0] = nu[0];
    c->innov[1] = nu[1];
}

int osa_kf_channel_correct(osa_kf_channel *c, const osa_kf_channel_model *m, osa_real z_pos,
                           osa_real z_vel)
{
    osa_real K[3][2];
    if (update_covariance(c, m, K)) return 1;
    correct_state(c, m, K, z_pos, z_vel);
    return 0;
}

osa_real osa_kf_channel_nis(const osa_kf_channel *c)
{
    osa_real det = c->S[0][0] * c->S[1][1] - c->S[0][1] * c->S[1][0];
    if (!(det > OSA_R(0.0))) return OSA_R(0.0);
    return (c->S[1][1] * c->innov[0] * c->innov[0] -
            OSA_R(2.0) * c->S[0][1] * c->innov[0] * c->innov[1] +
            c->S[0][0] * c->innov[1] * c->innov[1]) /
           det;
}

/* ---------- parameters ---------- */

void osa_estimator_params_default(osa_estimator_params *p)
{
    int i;
    osa_vehicle_default(&p->model);
    for (i = 0; i < 3; i++) {
        /* The paper's sensing: sigma^2 = 0.01 on every measured signal. */
        p->sigma_pos[i] = p->sigma_vel[i] = OSA_R(0.1);
        p->sigma_euler[i] = p->sigma_euler_rate[i] = OSA_R(0.1);
    }
    p->q_accel_trans = OSA_R(1e-3);
    p->q_accel_rot = OSA_R(1e-3);
    p->q_force = OSA_R(1e-2);
    p->q_torque = OSA_R(1e-6);
    /* docs/model.md §5a: z covers a payload of the vehicle's own weight at the
     * first tick; x and y a wind of 1 N (the paper's lateral step is 0.5 N). */
    p->sigma0_force[0] = p->sigma0_force[1] = OSA_R(1.0);
    p->sigma0_force[2] = OSA_R(10.0);
    p->sigma0_torque = OSA_R(0.1);
}

static int positive_finite(const osa_real *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!(v[i] > OSA_R(0.0)) || !osa_isfinite(v[i])) return 0;
    return 1;
}

int osa_estimator_params_check(const osa_estimator_params *p)
{
    const osa_vehicle *v = &p->model;
    if (!positive_finite(&v->mass, 1) || !positive_finite(v->inertia, 3) ||
        !positive_finite(&v->thrust_factor, 1) || !positive_finite(&v->drag_factor, 1) ||
        !positive_finite(&v->arm_length, 1) || !(v->rotor_inertia >= OSA_R(0.0)) ||
        !osa_isfinite(v->rotor_inertia) || !(v->gravity >= OSA_R(0.0)) || !osa_isfinite(v->gravity))
        return 1;
    if (!positive_finite(p->sigma_pos, 3) || !positive_finite(p->sigma_vel, 3) ||
        !positive_finite(p->sigma_euler, 3) || !positive_finite(p->sigma_euler_rate, 3))
        return 2;
    if (!(p->q_accel_trans >= OSA_R(0.0)) || !osa_isfinite(p->q_accel_trans) ||
        !(p->q_accel_rot >= OSA_R(0.0)) || !osa_isfinite(p->q_accel_rot) ||
        !positive_finite(&p->q_force, 1) || !positive_finite(&p->q_torque, 1))
        return 3;
    if (!positive_finite(p->sigma0_force, 3) || !positive_finite(&p->sigma0_torque, 1)) return 4;
    return 0;
}

/* ---------- life cycle ---------- */

static void copy_reals(const osa_real *from, osa_real *to, int n)
{
    int i;
    for (i = 0; i < n; i++) to[i] = from[i];
}

/* Equal bit for bit: == but for the sign of zero (a NaN is never equal). */
static int same_bits(const osa_real *a, const osa_real *b, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!(a[i] == b[i]) || signbit(a[i]) != signbit(b[i])) return 0;
    return 1;
}

/* The fields the covariance recursion reads (not wrap: the state's only). */
static int same_covariance_model(const osa_kf_channel_model *a, const osa_kf_channel_model *b)
{
    const osa_real x[5] = { a->gain, a->q_accel, a->q_dist, a->r_pos, a->r_vel };
    const osa_real y[5] = { b->gain, b->q_accel, b->q_dist, b->r_pos, b->r_vel };
    return same_bits(x, y, 5);
}

static void restart_channel(osa_estimator *e, int c, osa_real pos, osa_real vel);

int osa_kf_channel_finite(const osa_kf_channel *c)
{
    return osa_all_finite(c->x, 3) && osa_all_finite(&c->P[0][0], 9);
}

void osa_estimator_init(osa_estimator *e, const osa_estimator_params *p)
{
    int c;
    e->p = *p;
    e->params_bad = (unsigned)osa_estimator_params_check(p);
    e->landed = 0;
    osa_mixer_init(&e->mixer, &p->model);
    osa_model_quotients_init(&p->model, &e->quotients);
    for (c = 0; c < OSA_N_CHANNELS; c++) {
        osa_kf_channel_model *m = &e->model[c];
        int rot = c >= OSA_CH_PHI, k = rot ? c - OSA_CH_PHI : c;
        m->gain = rot ? OSA_R(1.0) / p->model.inertia[k] : OSA_R(1.0) / p->model.mass;
        m->q_accel = rot ? p->q_accel_rot : p->q_accel_trans;
        m->q_dist = rot ? p->q_torque : p->q_force;
        m->r_pos = rot ? p->sigma_euler[k] * p->sigma_euler[k] : p->sigma_pos[k] * p->sigma_pos[k];
        m->r_vel = rot ? p->sigma_euler_rate[k] * p->sigma_euler_rate[k]
                       : p->sigma_vel[k] * p->sigma_vel[k];
        m->wrap = c == OSA_CH_PSI;
    }
    for (c = 0; c < OSA_N_CHANNELS; c++) {
        int t = 0; /* c itself if no earlier one (a NaN model equals none, not even itself) */
        while (t < c && !same_covariance_model(&e->model[t], &e->model[c])) t++;
        e->twin[c] = t;
    }
    for (c = 0; c < OSA_N_CHANNELS; c++) {
        restart_channel(e, c, OSA_R(0.0), OSA_R(0.0));
        e->step[c].dt = OSA_R(0.0); /* no dt yet: discretised at the first update */
    }
}

/* Measured (position, velocity) of channel c. */
static void channel_measurement(const osa_measurement *m, int c, osa_real *z_pos, osa_real *z_vel)
{
    if (c < OSA_CH_PHI) {
        *z_pos = m->pos[c];
        *z_vel = m->vel[c];
    } else {
        *z_pos = m->euler[c - OSA_CH_PHI];
        *z_vel = m->euler_rate[c - OSA_CH_PHI];
    }
}

/* (finite too: NaN and inf fail the comparison) */
static int usable(osa_real v) { return osa_fabs(v) <= OSA_EST_MAX_ABS_INPUT; }

static void restart_channel(osa_estimator *e, int c, osa_real pos, osa_real vel)
{
    const osa_kf_channel_model *m = &e->model[c];
    osa_real sd = c < OSA_CH_PHI ? e->p.sigma0_force[c] : e->p.sigma0_torque;
    osa_real x0[3], P0[3];
    x0[0] = m->wrap ? osa_wrap_angle(pos) : pos;
    x0[1] = vel;
    x0[2] = OSA_R(0.0);
    P0[0] = m->r_pos;
    P0[1] = m->r_vel;
    P0[2] = sd * sd;
    osa_kf_channel_init(&e->ch[c], x0, P0);
    e->steady[c] = 0;
}

void osa_estimator_set_landed(osa_estimator *e, int landed) { e->landed = landed != 0; }

/* Landed: the disturbance back at its prior, d = 0, P_dd = sigma_d0^2, and
 * uncorrelated with (p, v). Predicted with the model of gain b = 0 it stays
 * uncorrelated, so the correction's gain on d is exactly 0. */
static void hold_disturbance(osa_estimator *e, int c)
{
    osa_real sd = c < OSA_CH_PHI ? e->p.sigma0_force[c] : e->p.sigma0_torque;
    osa_kf_channel *ch = &e->ch[c];
    ch->x[OSA_KF_DIST] = OSA_R(0.0);
    ch->P[0][2] = ch->P[2][0] = ch->P[1][2] = ch->P[2][1] = OSA_R(0.0);
    ch->P[2][2] = sd * sd;
}

unsigned osa_estimator_reset(osa_estimator *e, const osa_measurement *m)
{
    unsigned status = 0;
    int c;
    for (c = 0; c < OSA_N_CHANNELS; c++) {
        osa_real zp, zv;
        channel_measurement(m, c, &zp, &zv);
        if (!usable(zp)) {
            zp = OSA_R(0.0);
            status = OSA_EST_STATUS_BAD_INPUT;
        }
        if (!usable(zv)) {
            zv = OSA_R(0.0);
            status = OSA_EST_STATUS_BAD_INPUT;
        }
        restart_channel(e, c, zp, zv);
    }
    return status;
}

void osa_estimator_estimate(const osa_estimator *e, osa_estimate *out)
{
    int i;
    for (i = 0; i < 3; i++) {
        out->state.pos[i] = e->ch[OSA_CH_X + i].x[OSA_KF_POS];
        out->state.vel[i] = e->ch[OSA_CH_X + i].x[OSA_KF_VEL];
        out->state.euler[i] = e->ch[OSA_CH_PHI + i].x[OSA_KF_POS];
        out->state.euler_rate[i] = e->ch[OSA_CH_PHI + i].x[OSA_KF_VEL];
        out->state.force_ext[i] = e->ch[OSA_CH_X + i].x[OSA_KF_DIST];
        out->state.torque_ext[i] = e->ch[OSA_CH_PHI + i].x[OSA_KF_DIST];
    }
    out->status = 0;
}

/* ---------- one tick ---------- */

static int inputs_usable(const osa_measurement *m, const osa_real U[4], osa_real dt)
{
    int i;
    for (i = 0; i < 3; i++)
        if (!usable(m->pos[i]) || !usable(m->vel[i]) || !usable(m->euler[i]) ||
            !usable(m->euler_rate[i]))
            return 0;
    for (i = 0; i < 4; i++)
        if (!usable(U[i])) return 0;
    return osa_isfinite(dt) && dt > OSA_R(0.0) && dt <= OSA_EST_MAX_DT;
}

/* Omega_r of the gyroscopic term from the rotor speeds U needs (as the
 * paper's plant: inverse mixer, w^2 < 0 taken as a stopped rotor). */
static osa_real net_rotor_speed(const osa_mixer *mx, const osa_rotor rotor[OSA_N_ROTORS],
                                const osa_real U[4])
{
    osa_real w_sq[4], omega[4];
    int i;
    osa_mixer_inverse(mx, U, w_sq);
    for (i = 0; i < 4; i++) omega[i] = w_sq[i] > OSA_R(0.0) ? osa_sqrt(w_sq[i]) : OSA_R(0.0);
    return osa_mixer_net_rotor_speed(rotor, omega);
}

/* Channel c in flight: its covariance recursion, or the bits it would give
 * (model.md §5a: at its fixed point, the last tick's; from a twin with the same
 * P, the twin's), then its state. P_before and full_path: this tick's channels
 * that ran the recursion, and their P before it. *P_checked = 1 where P is one
 * that passed the finite check already (the last tick's, or the twin's of this
 * tick). Returns 1 if the covariance was not usable (update_covariance). */
static int flying_channel(osa_estimator *e, int c, osa_real acc, osa_real zp, osa_real zv,
                          osa_real P_before[OSA_N_CHANNELS][9], int full_path[OSA_N_CHANNELS],
                          int *P_checked)
{
    osa_kf_channel *ch = &e->ch[c];
    const int t = e->twin[c];
    int failed = 0;
    *P_checked = 1;
    if (e->steady[c]) {
        /* P^-, K and P+ are the last tick's */
    } else if (t < c && full_path[t] && same_bits(P_before[t], &ch->P[0][0], 9)) {
        copy_reals(&e->ch[t].P[0][0], &ch->P[0][0], 9);
        copy_reals(&e->ch[t].S[0][0], &ch->S[0][0], 4);
        copy_reals(&e->K[t][0][0], &e->K[c][0][0], 6);
        e->steady[c] = e->steady[t];
    } else {
        *P_checked = 0;
        copy_reals(&ch->P[0][0], P_before[c], 9);
        predict_covariance(ch, &e->step[c]);
        failed = update_covariance(ch, &e->model[c], e->K[c]);
        e->steady[c] = !failed && same_bits(P_before[c], &ch->P[0][0], 9);
        full_path[c] = !failed;
    }
    predict_state(ch, &e->step[c], acc);
    if (!failed) correct_state(ch, &e->model[c], (const osa_real(*)[2])e->K[c], zp, zv);
    return failed;
}

unsigned osa_estimator_update(osa_estimator *e, const osa_measurement *m, const osa_real U[4],
                              osa_real dt, osa_estimate *out)
{
    osa_real euler[3], rate[3], acc[OSA_N_CHANNELS];
    /* this tick's channels that ran the covariance recursion, and their P before it */
    osa_real P_before[OSA_N_CHANNELS][9];
    int full_path[OSA_N_CHANNELS] = { 0 };
    unsigned status = 0;
    int c, i;

    if (e->params_bad) {
        status = OSA_EST_STATUS_BAD_PARAMS;
    } else if (!inputs_usable(m, U, dt)) {
        status = OSA_EST_STATUS_BAD_INPUT;
    } else {
        /* Prediction from the last posterior: the model acceleration of
         * every channel with the attitude and rates estimated at the start
         * of the interval and the command held over it. */
        for (i = 0; i < 3; i++) {
            euler[i] = e->ch[OSA_CH_PHI + i].x[OSA_KF_POS];
            rate[i] = e->ch[OSA_CH_PHI + i].x[OSA_KF_VEL];
        }
        osa_model_accel(&e->p.model, &e->quotients, U, euler, rate,
                        net_rotor_speed(&e->mixer, e->p.model.rotor, U), acc);
        if (dt != e->step[0].dt)
            for (c = 0; c < OSA_N_CHANNELS; c++) {
                osa_kf_channel_discretise(&e->model[c], dt, &e->step[c]);
                e->steady[c] = 0;
            }
        for (c = 0; c < OSA_N_CHANNELS; c++) {
            osa_kf_channel *ch = &e->ch[c];
            osa_real zp, zv;
            int failed, P_checked = 0, x_in_box;
            channel_measurement(m, c, &zp, &zv);
            if (e->landed) {
                /* The resting model: the ground holds the vehicle, neither the
                 * command nor a disturbance accelerates it. */
                osa_kf_channel_model rest = e->model[c];
                osa_kf_channel_step rest_step;
                rest.gain = OSA_R(0.0);
                osa_kf_channel_discretise(&rest, dt, &rest_step);
                hold_disturbance(e, c);
                osa_kf_channel_predict(ch, &rest_step, OSA_R(0.0));
                failed = osa_kf_channel_correct(ch, &e->model[c], zp, zv);
                e->steady[c] = 0;
            } else {
                failed = flying_channel(e, c, acc[c], zp, zv, P_before, full_path, &P_checked);
            }
            /* the usual case: the state inside the box below, so finite */
            x_in_box = osa_fabs(ch->x[0]) <= OSA_EST_MAX_STATE &&
                       osa_fabs(ch->x[1]) <= OSA_EST_MAX_STATE &&
                       osa_fabs(ch->x[2]) <= OSA_EST_MAX_STATE;
            if (failed || !(x_in_box || osa_all_finite(ch->x, 3)) ||
                !(P_checked || osa_all_finite(&ch->P[0][0], 9))) {
                /* Covariance lost positivity (only reachable through
                 * rounding), or the state or covariance overflowed (a
                 * finite but absurd model: I_x = 1e308 makes a2 = -inf and
                 * 0 * inf = NaN, fuzz/fuzz_estimator.c): restart the
                 * channel at the measurement. */
                restart_channel(e, c, zp, zv);
                full_path[c] = 0; /* no twin of it this tick */
                status |= OSA_EST_STATUS_NUMERIC;
                x_in_box = 0; /* the restarted state goes through the box below */
            }
            /* Absurd inputs at the acceptance limit can drive the state far
             * (the gyroscopic terms square the rates): hold it in the box. */
            for (i = 0; i < 3 && !x_in_box; i++) {
                osa_real *xi = &e->ch[c].x[i];
                if (osa_fabs(*xi) > OSA_EST_MAX_STATE) {
                    *xi = *xi > OSA_R(0.0) ? OSA_EST_MAX_STATE : -OSA_EST_MAX_STATE;
                    status |= OSA_EST_STATUS_STATE_LIMITED;
                }
            }
            if (e->landed) hold_disturbance(e, c); /* P_dd grew by q_d T: the prior again */
        }
    }
    osa_estimator_estimate(e, out);
    out->status = status;
    return status;
}

void osa_estimator_channel(const osa_estimator *e, int ch, osa_real x[3], osa_real P[3][3])
{
    int i, j;
    int ok = ch >= 0 && ch < OSA_N_CHANNELS;
    for (i = 0; i < 3; i++) {
        x[i] = ok ? e->ch[ch].x[i] : OSA_R(0.0);
        for (j = 0; j < 3; j++) P[i][j] = ok ? e->ch[ch].P[i][j] : OSA_R(0.0);
    }
}

void osa_estimator_innovation(const osa_estimator *e, int ch, osa_real innov[2], osa_real S[2][2])
{
    int i, j;
    int ok = ch >= 0 && ch < OSA_N_CHANNELS;
    for (i = 0; i < 2; i++) {
        innov[i] = ok ? e->ch[ch].innov[i] : OSA_R(0.0);
        for (j = 0; j < 2; j++) S[i][j] = ok ? e->ch[ch].S[i][j] : OSA_R(0.0);
    }
}
