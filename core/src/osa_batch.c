/* The OSA tick batched across vehicles (osa_batch.h).
 *
 * A block holds up to OSA_BATCH_LANES vehicles' controllers as a structure of arrays, one
 * lane a vehicle, and the statements of osa_update's separable path (osa_tick.h: the
 * *_terms functions, which osa_update runs for its one vehicle) run over the lanes: the
 * trigonometry and arcsin as trig.h's kernels over the lanes (libm's value where a lane is
 * outside a kernel's range), the rest as loops over the lanes that the compiler turns into vector
 * code (IEEE operations without contraction give the same bits in a vector register as in a scalar
 * one). The loops run over the block's n lanes only (a short block costs its lanes, not
 * OSA_BATCH_LANES). A lane with bad input, whose step 5 fails (osa_update's safe command) or whose
 * reference step overflows commits nothing of its tick and goes through osa_update itself. */
/* The lane loops are vector code only if the compiler may evaluate a comparison or a
 * square root of a lane whatever the others do: no trapping math (the core sets no FP
 * exception traps), no errno from sqrt. Neither changes a result's bits (GCC). */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math", "no-math-errno")
#endif
#include "osampc/osa_batch.h"
#include "osa_tick.h"

#define NL OSA_BATCH_LANES

/* On x86-64 with GCC: the tick is also built for AVX2 and AVX-512 and the best one
 * chosen at load time (as the simulator's kernels, sim/src/plant.h OSA_SIM_CLONES). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&                             \
    !defined(__SANITIZE_ADDRESS__) && !defined(OSA_BATCH_NO_CLONES)
#define OSA_BATCH_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#define OSA_BATCH_FULL_WIDTH
#else
#define OSA_BATCH_CLONES
#endif

/* The lane statements inline into the loops over the lanes, so that those loops can be
 * vector code. */
#if defined(__GNUC__)
#define LANE_STATEMENTS static inline __attribute__((always_inline))
#else
#define LANE_STATEMENTS static inline
#endif

int osa_batch_covers(const osa_controller *c) { return c->separable != 0; }

/* ---------- load and store ---------- */

/* Lane k of the block from controller c (the parameters and the state). */
static void load_lane(osa_block *b, int k, const osa_controller *c)
{
    const osa_params *p = &c->p;
    const osa_model_quotients *q = &c->quotients;
    int i, j;
    for (i = 0; i < 3; i++) {
        b->h[i][k] = p->h[1 + i];
        b->Qa[i][k] = p->Qbar[OSA_EBAR_PHI + i][OSA_EBAR_PHI + i];
    }
    b->hz[k] = p->h[OSA_Z];
    b->hp[k] = p->h_pos;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++) {
            b->Qz[i][j][k] = p->Qbar[i][j];
            b->Qp[i][j][k] = p->Q_pos[i][j];
            b->Rp[i][j][k] = p->R_pos[i][j];
        }
    for (i = 0; i < 4; i++) {
        b->R[i][k] = p->R[i][i];
        b->U_min[i][k] = p->U_min[i];
        b->U_max[i][k] = p->U_max[i];
        b->spin[i][k] = (osa_real)p->model.rotor[i].spin;
        for (j = 0; j < 4; j++) b->A_inv[i][j][k] = c->mixer.A_inv[i][j];
    }
    b->limit[k] = p->integral_limit;
    b->integral[k] = p->integral ? OSA_R(1.0) : OSA_R(0.0);
    b->anti_windup[k] = p->anti_windup ? OSA_R(1.0) : OSA_R(0.0);
    b->omega_min[k] = p->omega_min;
    b->omega_max[k] = p->omega_max;
    b->mass[k] = p->model.mass;
    b->gravity[k] = p->model.gravity;
    b->quot[0][k] = q->a1;
    b->quot[1][k] = q->a2;
    b->quot[2][k] = q->a3;
    b->quot[3][k] = q->jr_ix;
    b->quot[4][k] = q->jr_iy;
    b->quot[5][k] = q->G1;
    b->quot[6][k] = q->G2;
    b->quot[7][k] = q->G3;
    b->sin_tilt[k] = c->sin_max_tilt;
    for (i = 0; i < 4; i++) {
        b->ref[i][k] = c->ref[i];
        b->ref_value[i][k] = c->ref[i].value;
        b->ref_rate[i][k] = c->ref[i].rate;
        b->ref_zeta[i][k] = c->ref[i].zeta;
        b->ref_omega[i][k] = c->ref[i].omega;
        b->omega_last[i][k] = c->omega_last[i];
        b->U_last[i][k] = c->U_last[i];
    }
    b->e_z0[k] = c->e_z0;
    b->lane_dt[k] = -OSA_R(1.0); /* the filters' caches: whatever they hold */
}

static void store_lane(osa_block *b, int k)
{
    osa_controller *c = b->c[k];
    int i;
    for (i = 0; i < 4; i++) {
        c->ref[i] = b->ref[i][k];
        c->ref[i].value = b->ref_value[i][k];
        c->ref[i].rate = b->ref_rate[i][k];
        c->omega_last[i] = b->omega_last[i][k];
        c->U_last[i] = b->U_last[i][k];
    }
    c->e_z0 = b->e_z0[k];
}

void osa_block_load(osa_block *b, osa_controller *const c[], int n)
{
    int k;
    b->n = n;
    for (k = 0; k < n; k++) {
        b->c[k] = c[k];
        load_lane(b, k, b->c[k]);
    }
    b->dt = -OSA_R(1.0);
}

void osa_block_store(osa_block *b)
{
    int k;
    for (k = 0; k < b->n; k++) store_lane(b, k);
}

/* ---------- one tick ---------- */

/* What a tick computes, as arrays over the lanes [quantity][lane]. */
typedef struct {
    /* measurement, copied in (its lanes past b->n: lane 0's) */
    osa_real pos[3][NL], vel[3][NL], euler[3][NL], rate[3][NL];
    /* set-point targets; the references at t and the yaw reference's acceleration */
    osa_real target[4][NL], ref_acc[4][NL];
    /* trigonometry */
    osa_real cos_phi[NL], cos_theta[NL], sin_psi[NL], cos_psi[NL];
    /* results */
    osa_real c[5][NL], bz[2][NL], F[NL], V[2][NL], euler_ref[2][NL], e[3][NL], de[3][NL];
    osa_real U[4][NL], Ufree[4][NL], w_box[4][NL], e_z0[NL];
    osa_real ref_value[4][NL], ref_rate[4][NL];
    tick_flags status[NL], commit[NL];
} tick_lanes;

/* Step 1: the filters' accelerations at t toward the targets (osa_ref_filter_accel). */
LANE_STATEMENTS void reference_accelerations(const osa_block *b, tick_lanes *t, int k)
{
    int i;
    for (i = 0; i < 4; i++) {
        const osa_real w = b->ref_omega[i][k];
        const osa_real a = w * w * (t->target[i][k] - b->ref_value[i][k]) -
                           OSA_R(2.0) * b->ref_zeta[i][k] * w * b->ref_rate[i][k];
        t->ref_acc[i][k] = w <= OSA_R(0.0) ? OSA_R(0.0) : a;
    }
}

/* Steps 2 and 3 up to the tilt limit: altitude rows, thrust, position law. */
LANE_STATEMENTS void rows_and_position_law(const osa_block *b, tick_lanes *t, int k)
{
    const osa_real zero2[2] = { OSA_R(0.0), OSA_R(0.0) };
    osa_real Qz[2][2], Qp[2][2], Rp[2][2], bz[2], cz[2], V[2], F;
    osa_real pos[2], ref_pos[2], vel[2], ref_vel[2], ref_acc[2];
    int i, j;
    for (i = 0; i < 2; i++) {
        for (j = 0; j < 2; j++) {
            Qz[i][j] = b->Qz[i][j][k];
            Qp[i][j] = b->Qp[i][j][k];
            Rp[i][j] = b->Rp[i][j][k];
        }
        pos[i] = t->pos[i][k];
        ref_pos[i] = b->ref_value[i][k];
        vel[i] = t->vel[i][k];
        ref_vel[i] = b->ref_rate[i][k];
        ref_acc[i] = t->ref_acc[i][k];
    }
    t->status[k] = altitude_terms(b->e_z0[k], b->hz[k], b->mass[k], b->gravity[k], 0, OSA_R(0.0),
                                  t->cos_phi[k], t->cos_theta[k], t->pos[2][k], b->ref_value[2][k],
                                  t->vel[2][k], b->ref_rate[2][k], t->ref_acc[2][k], &cz[0], &cz[1],
                                  &bz[0], &bz[1]);
    F = thrust_terms(b->R[0][k], 0, OSA_R(0.0), Qz, bz, cz, b->U_min[0][k], b->U_max[0][k]);
    position_terms(b->hp[k], F, b->mass[k], t->sin_psi[k], t->cos_psi[k], pos, ref_pos, vel,
                   ref_vel, ref_acc, Qp, Rp, 0, zero2, V);
    t->F[k] = F;
    for (i = 0; i < 2; i++) {
        t->c[i][k] = cz[i];
        t->bz[i][k] = bz[i];
        t->V[i][k] = V[i];
    }
}

/* Step 3: the tilt limit (the arcsines follow). */
LANE_STATEMENTS void tilt_limit(const osa_block *b, tick_lanes *t, int k)
{
    osa_real V[2];
    V[0] = t->V[0][k];
    V[1] = t->V[1][k];
    t->status[k] |= tilt_terms(t->F[k], b->sin_tilt[k], tilt_norm(V), V);
    t->V[0][k] = V[0];
    t->V[1][k] = V[1];
}

/* Step 4: the attitude errors, the yaw error not yet wrapped (a lane that needs the wrap
 * gets it after, lane by lane). */
LANE_STATEMENTS void attitude_errors_of(const osa_block *b, tick_lanes *t, int k)
{
    osa_real euler[3], rate[3], e[3], de[3];
    int i;
    for (i = 0; i < 3; i++) {
        euler[i] = t->euler[i][k];
        rate[i] = t->rate[i][k];
    }
    attitude_errors_unwrapped(euler, rate, t->euler_ref[0][k], t->euler_ref[1][k],
                              b->ref_value[3][k], b->ref_rate[3][k], e, de);
    for (i = 0; i < 3; i++) {
        t->e[i][k] = e[i];
        t->de[i][k] = de[i];
    }
}

#ifndef OSA_SINGLE
/* Whether some lane of x is outside the kernel's range (asin's if asin, else sin and cos's):
 * an OR of flags over the lanes, vector code, so that the lane-by-lane patch runs only when
 * it has something to do. */
LANE_STATEMENTS int lanes_outside(const osa_real *x, int asin, const int w)
{
    tick_flags outside = 0;
    int k;
    for (k = 0; k < w; k++)
        outside |= (tick_flags) !(asin ? osa_trig_asin_kernel_range(x[k])
                                       : osa_trig_sincos_kernel_range(x[k]));
    return outside != 0;
}
#endif

/* trig.h's functions over the lanes: the kernel as vector code on every lane, then libm's
 * value on the lanes outside the kernel's range, which is what osa_trig_cos, _sincos and
 * _asin give value by value (osa_update): the same bits. */
LANE_STATEMENTS void cosines(const osa_real *x, osa_real *c, const int w)
{
    int k;
#ifdef OSA_SINGLE
    for (k = 0; k < w; k++) c[k] = osa_trig_cos(x[k]);
#else
    for (k = 0; k < w; k++) c[k] = osa_trig_kernel_cos(x[k], 0.0);
    if (lanes_outside(x, 0, w))
        for (k = 0; k < w; k++)
            if (!osa_trig_sincos_kernel_range(x[k])) c[k] = osa_cos(x[k]);
#endif
}

LANE_STATEMENTS void sines_cosines(const osa_real *x, osa_real *s, osa_real *c, const int w)
{
    int k;
#ifdef OSA_SINGLE
    for (k = 0; k < w; k++) osa_trig_sincos(x[k], &s[k], &c[k]);
#else
    for (k = 0; k < w; k++) {
        s[k] = osa_trig_kernel_sin(x[k], 0.0);
        c[k] = osa_trig_kernel_cos(x[k], 0.0);
    }
    if (lanes_outside(x, 0, w))
        for (k = 0; k < w; k++)
            if (!osa_trig_sincos_kernel_range(x[k])) {
                s[k] = osa_sin(x[k]);
                c[k] = osa_cos(x[k]);
            }
#endif
}

LANE_STATEMENTS void arcsines_of(const osa_real *x, osa_real *a, const int w)
{
    int k;
#ifdef OSA_SINGLE
    for (k = 0; k < w; k++) a[k] = osa_trig_asin(x[k]);
#else
    for (k = 0; k < w; k++) a[k] = osa_trig_kernel_asin(x[k]);
    if (lanes_outside(x, 1, w))
        for (k = 0; k < w; k++)
            if (!osa_trig_asin_kernel_range(x[k])) a[k] = osa_asin(x[k]);
#endif
}

/* The tick's sines and cosines (trig_of of osa_tick.h). */
LANE_STATEMENTS void trigonometry(tick_lanes *t, const int w)
{
    cosines(t->euler[0], t->cos_phi, w);
    cosines(t->euler[1], t->cos_theta, w);
    sines_cosines(t->euler[2], t->sin_psi, t->cos_psi, w);
}

/* The attitude references' arcsines (attitude_references of osa_tick.h). */
LANE_STATEMENTS void arcsines(tick_lanes *t, const int w)
{
    arcsines_of(t->V[0], t->euler_ref[1], w);
    arcsines_of(t->V[1], t->euler_ref[0], w);
}

/* Steps 4 to 6: attitude rows, the separable command, saturation, rotor speeds. */
LANE_STATEMENTS void command(const osa_block *b, tick_lanes *t, int k)
{
    osa_real f[4], G[4], e[3], de[3], ddref[3], h[3], ca[3], ba[3], Qz[2][2], Qa[3], R[4];
    osa_real c[5], bz[2], U_min[4], U_max[4], U[4], Ufree[4], w_box[4], A_inv[4][4];
    osa_real rate[3], Omega_r = OSA_R(0.0);
    tick_flags ok;
    int i, j;
    for (i = 0; i < 4; i++) Omega_r += b->spin[i][k] * b->omega_last[i][k];
    for (i = 0; i < 3; i++) {
        rate[i] = t->rate[i][k];
        h[i] = b->h[i][k];
        Qa[i] = b->Qa[i][k];
    }
    osa_model_f_G_rows(b->quot[0][k], b->quot[1][k], b->quot[2][k], b->quot[3][k], b->quot[4][k],
                       b->quot[5][k], b->quot[6][k], b->quot[7][k], b->mass[k], b->gravity[k],
                       t->cos_phi[k], t->cos_theta[k], rate[0], rate[1], rate[2], Omega_r, f, G);
    for (i = 0; i < 3; i++) {
        e[i] = t->e[i][k];
        de[i] = t->de[i][k];
    }
    ddref[0] = ddref[1] = OSA_R(0.0);
    ddref[2] = t->ref_acc[3][k];
    attitude_terms(h, f, G, e, de, ddref, ca, ba);
    for (i = 0; i < 2; i++) {
        c[i] = t->c[i][k];
        bz[i] = t->bz[i][k];
        for (j = 0; j < 2; j++) Qz[i][j] = b->Qz[i][j][k];
    }
    for (i = 0; i < 3; i++) c[2 + i] = ca[i];
    for (i = 0; i < 4; i++) {
        R[i] = b->R[i][k];
        U_min[i] = b->U_min[i][k];
        U_max[i] = b->U_max[i][k];
        for (j = 0; j < 4; j++) A_inv[i][j] = b->A_inv[i][j][k];
    }
    ok = separable_terms(R, Qz, Qa, c, bz, ba, U_min, U_max, Ufree, U);
    t->commit[k] &= ok;
    t->status[k] |= saturation_flags(U, Ufree) |
                    rotor_square_terms(A_inv, U, b->omega_min[k], b->omega_max[k], w_box);
    for (i = 0; i < 4; i++) {
        t->U[i][k] = U[i];
        t->Ufree[i][k] = Ufree[i];
        t->w_box[i][k] = w_box[i];
    }
}

/* Step 7: the references to t + dt (step_reference of osa_tick.h: a step that overflows
 * leaves the lane to osa_update). */
LANE_STATEMENTS void reference_steps(const osa_block *b, tick_lanes *t, int k)
{
    int i;
    for (i = 0; i < 4; i++) {
        const osa_real w = b->ref_omega[i][k], zw = b->ref_zeta[i][k] * w;
        const osa_real e = b->ref_value[i][k] - t->target[i][k], v = b->ref_rate[i][k];
        const osa_real Cs = b->ref_C[i][k], Ss = b->ref_S[i][k];
        const osa_real value = t->target[i][k] + Cs * e + Ss * (zw * e + v);
        const osa_real rate = Cs * v - Ss * (w * w * e + zw * v);
        const tick_flags pass = w <= OSA_R(0.0);
        t->ref_value[i][k] = pass ? t->target[i][k] : value;
        t->ref_rate[i][k] = pass ? OSA_R(0.0) : rate;
        /* both finite: each times 0 is a signed zero, NaN otherwise (separable_terms) */
        t->commit[k] &=
            (t->ref_value[i][k] * OSA_R(0.0) + t->ref_rate[i][k] * OSA_R(0.0)) == OSA_R(0.0);
    }
}

/* The decay terms of dt for every filter of the block (osa_ref_filter_prepare), into
 * ref_C and ref_S; a filter's own cache takes them when its lane commits a step. */
static void prepare_references(osa_block *b, osa_real dt)
{
    int i, k;
    for (k = 0; k < b->n; k++)
        for (i = 0; i < 4; i++) {
            osa_ref_filter f = b->ref[i][k];
            if (f.omega > OSA_R(0.0)) osa_ref_filter_prepare(&f, dt);
            b->ref_C[i][k] = f.cached_C;
            b->ref_S[i][k] = f.cached_S;
        }
    b->dt = dt;
}

/* Lane k stepped its filters with dt: their caches hold dt's terms (as osa_ref_filter_step
 * leaves them), once per lane and tick length. */
static void cache_references(osa_block *b, int k, osa_real dt)
{
    int i;
    if (b->lane_dt[k] == dt) return;
    for (i = 0; i < 4; i++) {
        osa_ref_filter *f = &b->ref[i][k];
        if (!(f->omega > OSA_R(0.0))) continue;
        f->cached_dt = dt;
        f->cached_zeta = f->zeta;
        f->cached_omega = f->omega;
        f->cached_C = b->ref_C[i][k];
        f->cached_S = b->ref_S[i][k];
    }
    b->lane_dt[k] = dt;
}

/* 1 when angle a is outside (-pi, pi], where osa_wrap_angle moves it (the test of
 * osa_ref_targets and of the yaw error's wrap): an OR of comparisons, vector code. */
static inline tick_flags beyond_pi(osa_real a)
{
    return (tick_flags)((a > OSA_PI) | (a <= -OSA_PI));
}

/* Lane k of out as an osa_output, and back. */
static void lane_output(const osa_block_output *out, int k, osa_output *o)
{
    int i;
    for (i = 0; i < 4; i++) {
        o->U[i] = out->U[i][k];
        o->U_free[i] = out->U_free[i][k];
        o->omega[i] = out->omega[i][k];
    }
    for (i = 0; i < 3; i++) {
        o->ref_pos[i] = out->ref_pos[i][k];
        o->ref_vel[i] = out->ref_vel[i][k];
        o->ref_acc[i] = out->ref_acc[i][k];
        o->ref_euler[i] = out->ref_euler[i][k];
    }
    o->e_z0 = out->e_z0[k];
    o->status = out->status[k];
}

static void set_lane_output(osa_block_output *out, int k, const osa_output *o)
{
    int i;
    for (i = 0; i < 4; i++) {
        out->U[i][k] = o->U[i];
        out->U_free[i][k] = o->U_free[i];
        out->omega[i][k] = o->omega[i];
    }
    for (i = 0; i < 3; i++) {
        out->ref_pos[i][k] = o->ref_pos[i];
        out->ref_vel[i][k] = o->ref_vel[i];
        out->ref_acc[i][k] = o->ref_acc[i];
        out->ref_euler[i][k] = o->ref_euler[i];
    }
    out->e_z0[k] = o->e_z0;
    out->status[k] = o->status;
}

/* Lane k's tick by osa_update (which writes every field of its output), its outputs into
 * out, its state back into the block. */
static void update_lane(osa_block *b, int k, const osa_block_measurement *m, const osa_setpoint *sp,
                        osa_real dt, osa_block_output *out)
{
    osa_measurement ml;
    osa_output o;
    int i;
    for (i = 0; i < 3; i++) {
        ml.pos[i] = m->pos[i][k];
        ml.vel[i] = m->vel[i][k];
        ml.euler[i] = m->euler[i][k];
        ml.euler_rate[i] = m->euler_rate[i][k];
        ml.force_ext[i] = ml.torque_ext[i] = OSA_R(0.0);
    }
    store_lane(b, k);
    osa_update(b->c[k], &ml, sp, dt, &o);
    load_lane(b, k, b->c[k]);
    set_lane_output(out, k, &o);
}

/* The tick of the block's first w lanes (w = b->n). */
LANE_STATEMENTS int block_tick(osa_block *b, const osa_block_measurement *m,
                               const osa_setpoint *const sp[], osa_real dt, osa_block_output *out,
                               const int w)
{
    tick_lanes t;
    const tick_flags dt_ok = (tick_flags)dt_valid(dt);
    tick_flags all_commit = 1, dt_changed = 0, target_turns = 0, error_turns = 0;
    int k, i, l, fallback = 0, one_setpoint = 1;

    if (dt_ok && dt != b->dt) prepare_references(b, dt);
    /* Step 1: the measurement, its validity, the targets. */
    for (i = 0; i < 3; i++) /* lane loops: full-width moves (a memcpy's are 16-byte, GCC) */
        for (k = 0; k < NL; k++) {
            t.pos[i][k] = m->pos[i][k];
            t.vel[i][k] = m->vel[i][k];
            t.euler[i][k] = m->euler[i][k];
            t.rate[i][k] = m->euler_rate[i][k];
        }
    for (k = 0; k < w; k++) one_setpoint &= sp[k] == sp[0];
    if (one_setpoint) { /* (a simulator's block): its checks once, the rest vector code */
        const tick_flags sp_ok = dt_ok & (tick_flags)setpoint_finite(sp[0]);
        for (k = 0; k < w; k++) {
            for (i = 0; i < 3; i++) t.target[i][k] = sp[0]->pos[i];
            t.target[3][k] = sp[0]->yaw;
            t.commit[k] = sp_ok;
        }
    } else
        for (k = 0; k < w; k++) {
            for (i = 0; i < 3; i++) t.target[i][k] = sp[k]->pos[i];
            t.target[3][k] = sp[k]->yaw;
            t.commit[k] = dt_ok & (tick_flags)setpoint_finite(sp[k]);
        }
    for (k = 0; k < w; k++) /* osa_ref_targets's yaw wrap: the flags, then the lanes */
        target_turns |= beyond_pi(t.target[3][k] - b->ref_value[3][k]);
    if (target_turns)
        for (k = 0; k < w; k++) {
            const osa_real turn = t.target[3][k] - b->ref_value[3][k];
            if (beyond_pi(turn)) t.target[3][k] = b->ref_value[3][k] + osa_wrap_angle(turn);
        }
    for (k = 0; k < w; k++) {
        /* all finite: each times 0 is a signed zero, NaN otherwise (separable_terms) */
        osa_real probe = OSA_R(0.0);
        for (i = 0; i < 3; i++)
            probe = probe + t.pos[i][k] * OSA_R(0.0) + t.vel[i][k] * OSA_R(0.0) +
                    t.euler[i][k] * OSA_R(0.0) + t.rate[i][k] * OSA_R(0.0);
        t.commit[k] &= probe == OSA_R(0.0);
    }
    for (k = 0; k < w; k++) reference_accelerations(b, &t, k);
    trigonometry(&t, w);
    for (k = 0; k < w; k++) rows_and_position_law(b, &t, k);
    for (k = 0; k < w; k++) tilt_limit(b, &t, k);
    arcsines(&t, w);
    for (k = 0; k < w; k++) attitude_errors_of(b, &t, k);
    for (k = 0; k < w; k++) /* the yaw error's wrap: flags, then the lanes beyond pi */
        error_turns |= beyond_pi(t.e[2][k]);
    if (error_turns)
        for (k = 0; k < w; k++)
            if (beyond_pi(t.e[2][k])) t.e[2][k] = osa_wrap_angle(t.e[2][k]);
    for (k = 0; k < w; k++) command(b, &t, k);
    for (k = 0; k < w; k++) { /* the integral (integrate_altitude_error) */
        osa_real U[4], Ufree[4], e_z0 = b->e_z0[k];
        for (i = 0; i < 4; i++) {
            U[i] = t.U[i][k];
            Ufree[i] = t.Ufree[i][k];
        }
        t.status[k] |= integral_terms(b->integral[k] != OSA_R(0.0), b->anti_windup[k] != OSA_R(0.0),
                                      b->limit[k], U, Ufree, t.pos[2][k] - b->ref_value[2][k], dt,
                                      t.status[k], &e_z0);
        t.e_z0[k] = e_z0;
    }
    for (k = 0; k < w; k++) reference_steps(b, &t, k);

    /* The outputs (every field of every lane), and the committed lanes' new state; the
     * others through osa_update. */
    for (k = 0; k < w; k++) { /* ANDs and ORs of flags: vector code */
        all_commit &= t.commit[k] != 0;
        dt_changed |= (tick_flags)(b->lane_dt[k] != dt);
    }
    for (i = 0; i < 3; i++)
        for (k = 0; k < w; k++) {
            out->ref_pos[i][k] = b->ref_value[i][k];
            out->ref_vel[i][k] = b->ref_rate[i][k];
            out->ref_acc[i][k] = t.ref_acc[i][k];
        }
    for (k = 0; k < w; k++) {
        out->ref_euler[0][k] = t.euler_ref[0][k];
        out->ref_euler[1][k] = t.euler_ref[1][k];
        out->ref_euler[2][k] = b->ref_value[3][k];
        out->e_z0[k] = t.e_z0[k];
        out->status[k] = (unsigned)t.status[k];
    }
    for (i = 0; i < 4; i++)
        for (k = 0; k < w; k++) {
            out->U[i][k] = t.U[i][k];
            out->U_free[i][k] = t.Ufree[i][k];
            out->omega[i][k] = rotor_speed_of(t.w_box[i][k], b->omega_min[k], b->omega_max[k]);
        }
    /* The committed lanes' new state. With every lane committing, plain stores: a select
     * per lane (keep ? new : old) is a masked load and store, slow on AMD's cores. */
    if (all_commit)
        for (k = 0; k < w; k++) {
            b->e_z0[k] = t.e_z0[k];
            for (i = 0; i < 4; i++) {
                b->omega_last[i][k] = out->omega[i][k];
                b->ref_value[i][k] = t.ref_value[i][k];
                b->ref_rate[i][k] = t.ref_rate[i][k];
                b->U_last[i][k] = t.U[i][k];
            }
        }
    else
        for (k = 0; k < w; k++) {
            const tick_flags keep = t.commit[k] != 0;
            b->e_z0[k] = keep ? t.e_z0[k] : b->e_z0[k];
            for (i = 0; i < 4; i++) {
                b->omega_last[i][k] = keep ? out->omega[i][k] : b->omega_last[i][k];
                b->ref_value[i][k] = keep ? t.ref_value[i][k] : b->ref_value[i][k];
                b->ref_rate[i][k] = keep ? t.ref_rate[i][k] : b->ref_rate[i][k];
                b->U_last[i][k] = keep ? t.U[i][k] : b->U_last[i][k];
            }
        }
    if (dt_changed)
        for (k = 0; k < w; k++)
            if (t.commit[k] && b->lane_dt[k] != dt) cache_references(b, k, dt);
    if (!all_commit)
        for (l = 0; l < w; l++)
            if (!t.commit[l]) {
                update_lane(b, l, m, sp[l], dt, out);
                fallback++;
            }
    return fallback;
}

/* static: the clones' resolver stays private to this file (a global one clashed with the
 * float core's copy in the Crazyflie host build, tests/crazyflie) */
OSA_BATCH_CLONES
static int block_update(osa_block *b, const osa_block_measurement *m,
                        const osa_setpoint *const sp[], osa_real dt, osa_block_output *out)
{
#ifdef OSA_BATCH_FULL_WIDTH
    /* A full block (the simulator's) with its width a constant: loops of a known trip
     * count, no remainders; 8 % fewer instructions a tick, for a second copy of the tick's
     * code that the embedded builds do without. The same statements, the same bits. */
    if (b->n == NL) return block_tick(b, m, sp, dt, out, NL);
#endif
    return block_tick(b, m, sp, dt, out, b->n);
}

int osa_block_update(osa_block *b, const osa_block_measurement *m, const osa_setpoint *const sp[],
                     osa_real dt, osa_block_output *out)
{
    return block_update(b, m, sp, dt, out);
}

int osa_block_update_structs(osa_block *b, const osa_measurement *const m[],
                             const osa_setpoint *const sp[], osa_real dt, osa_output *const out[])
{
    osa_block_measurement bm;
    osa_block_output bo;
    int k, i, done;
    for (k = 0; k < b->n; k++) {
        for (i = 0; i < 3; i++) {
            bm.pos[i][k] = m[k]->pos[i];
            bm.vel[i][k] = m[k]->vel[i];
            bm.euler[i][k] = m[k]->euler[i];
            bm.euler_rate[i][k] = m[k]->euler_rate[i];
        }
    }
    done = osa_block_update(b, &bm, sp, dt, &bo);
    for (k = 0; k < b->n; k++) lane_output(&bo, k, out[k]);
    return done;
}

/* ---------- any number of vehicles, each with its own structs ---------- */

int osa_update_batch(osa_controller *const c[], const osa_measurement *const m[],
                     const osa_setpoint *const sp[], osa_real dt, osa_output *const out[], int n)
{
    int l0, done = 0;
    for (l0 = 0; l0 < n; l0 += NL) {
        const int chunk = n - l0 < NL ? n - l0 : NL;
        osa_controller *lane_c[NL];
        const osa_setpoint *lane_sp[NL];
        int lane[NL], n_lanes = 0, k, l;
        for (l = l0; l < l0 + chunk; l++)
            if (c[l]->separable)
                lane[n_lanes++] = l;
            else {
                osa_update(c[l], m[l], sp[l], dt, out[l]);
                done++;
            }
        if (n_lanes >= OSA_BATCH_MIN_LANES) {
            osa_block b;
            const osa_measurement *lane_m[NL];
            osa_output *lane_out[NL];
            for (k = 0; k < n_lanes; k++) {
                lane_c[k] = c[lane[k]];
                lane_sp[k] = sp[lane[k]];
                lane_m[k] = m[lane[k]];
                lane_out[k] = out[lane[k]];
            }
            osa_block_load(&b, lane_c, n_lanes);
            done += osa_block_update_structs(&b, lane_m, lane_sp, dt, lane_out);
            osa_block_store(&b);
        } else {
            for (k = 0; k < n_lanes; k++) {
                l = lane[k];
                osa_update(c[l], m[l], sp[l], dt, out[l]);
                done++;
            }
        }
    }
    return done;
}
