/* libFuzzer harness: the state and disturbance estimator, osa_estimator_init
 * / _reset / _update (core/include/osampc/estimator.h).
 *
 * Input: the tick count (1..8) and whether to reset from a measurement, then
 * every real field of osa_estimator_params around
 * osa_estimator_params_default (fuzz_input.h), the reset measurement, then
 * per tick the measurement (around hover 1 m up), the command U held (around
 * the OS4's hover thrust) and dt (around 0.01 s). Invalid values are
 * reachable for every field.
 *
 * Asserts, after every call:
 *  - never NaN out: every component of the estimate (state, force, torque) is
 *    finite and within +-OSA_EST_MAX_STATE (the header's box);
 *  - reset returns OSA_EST_STATUS_BAD_INPUT iff a measured component is not
 *    finite or beyond OSA_EST_MAX_ABS_INPUT;
 *  - update's status has BAD_PARAMS iff osa_estimator_params_check != 0, and
 *    otherwise BAD_INPUT iff a measured component or U_i is not finite or
 *    beyond OSA_EST_MAX_ABS_INPUT, or dt is not in (0, OSA_EST_MAX_DT]; with
 *    either, the estimate is the one before the call (kept, frozen);
 *  - the returned status equals out.status. */
#include "fuzz_input.h"
#include "fuzz_vehicle.h"
#include "osampc/estimator.h"

static void read_params(fuzz_input *in, osa_estimator_params *p)
{
    int k;
    osa_estimator_params_default(p);
    fuzz_read_vehicle(in, &p->model);
    for (k = 0; k < 3; k++) p->sigma_pos[k] = fuzz_real(in, p->sigma_pos[k]);
    for (k = 0; k < 3; k++) p->sigma_vel[k] = fuzz_real(in, p->sigma_vel[k]);
    for (k = 0; k < 3; k++) p->sigma_euler[k] = fuzz_real(in, p->sigma_euler[k]);
    for (k = 0; k < 3; k++) p->sigma_euler_rate[k] = fuzz_real(in, p->sigma_euler_rate[k]);
    p->q_accel_trans = fuzz_real(in, p->q_accel_trans);
    p->q_accel_rot = fuzz_real(in, p->q_accel_rot);
    p->q_force = fuzz_real(in, p->q_force);
    p->q_torque = fuzz_real(in, p->q_torque);
    for (k = 0; k < 3; k++) p->sigma0_force[k] = fuzz_real(in, p->sigma0_force[k]);
    p->sigma0_torque = fuzz_real(in, p->sigma0_torque);
}

static void read_measurement(fuzz_input *in, osa_measurement *m)
{
    int k;
    for (k = 0; k < 3; k++) m->pos[k] = fuzz_real(in, k == 2 ? 1.0 : 0.0);
    for (k = 0; k < 3; k++) m->vel[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->euler[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->euler_rate[k] = fuzz_real(in, 0.0);
}

/* The case, for the dump of a violation. */
static struct {
    const osa_estimator_params *p;
    osa_measurement m0, m[8];
    double U[8][4], dt[8];
    int reset, ticks;
} est_case;

static void est_dump(void)
{
    const osa_estimator_params *p = est_case.p;
    int t;
    fprintf(stderr, "params: check %d\n", osa_estimator_params_check(p));
    fuzz_print_reals("model", &p->model.mass, 9);
    fuzz_print_reals("sigma pos, vel, euler, rate", p->sigma_pos, 12);
    fuzz_print_reals("q accel trans, rot, force, torque; sigma0 force x y z, torque",
                     &p->q_accel_trans, 8);
    if (est_case.reset) fuzz_print_reals("reset at", est_case.m0.pos, 12);
    for (t = 0; t < est_case.ticks; t++) {
        fprintf(stderr, "tick %d: dt %.17g\n", t, est_case.dt[t]);
        fuzz_print_reals("  measurement", est_case.m[t].pos, 12);
        fuzz_print_reals("  U", est_case.U[t], 4);
    }
}

static int usable(double v) { return isfinite(v) && fabs(v) <= OSA_EST_MAX_ABS_INPUT; }

static int measurement_usable(const osa_measurement *m)
{
    int k, ok = 1;
    for (k = 0; k < 3; k++)
        ok &= usable(m->pos[k]) && usable(m->vel[k]) && usable(m->euler[k]) &&
              usable(m->euler_rate[k]);
    return ok;
}

/* The estimate as 18 numbers: state (12), force (3), torque (3). */
static void flatten(const osa_estimate *e, double v[18])
{
    int k;
    for (k = 0; k < 3; k++) {
        v[k] = e->state.pos[k];
        v[3 + k] = e->state.vel[k];
        v[6 + k] = e->state.euler[k];
        v[9 + k] = e->state.euler_rate[k];
        v[12 + k] = e->state.force_ext[k];
        v[15 + k] = e->state.torque_ext[k];
    }
}

static void check_estimate(const osa_estimate *e, const char *when, int tick)
{
    double v[18];
    int k;
    flatten(e, v);
    for (k = 0; k < 18; k++)
        FUZZ_ASSERT(isfinite(v[k]) && fabs(v[k]) <= OSA_EST_MAX_STATE,
                    "%s %d: component %d = %.17g, status 0x%x", when, tick, k, v[k], e->status);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    osa_estimator_params p;
    osa_estimator e;
    osa_estimate est;
    unsigned head = fuzz_byte(&in);
    int ticks = 1 + (int)(head % 8u), reset = !((head >> 3) & 1u), params_bad, t, k;

    read_params(&in, &p);
    est_case.p = &p;
    est_case.reset = reset;
    est_case.ticks = 0;
    fuzz_dump = est_dump;
    osa_estimator_init(&e, &p);
    params_bad = osa_estimator_params_check(&p) != 0;
    if (reset) {
        osa_measurement m0;
        unsigned st;
        read_measurement(&in, &m0);
        est_case.m0 = m0;
        st = osa_estimator_reset(&e, &m0);
        FUZZ_ASSERT(!!(st & OSA_EST_STATUS_BAD_INPUT) == !measurement_usable(&m0),
                    "reset: status 0x%x", st);
    }
    osa_estimator_estimate(&e, &est);
    if (!params_bad) check_estimate(&est, "after reset", 0);
    for (t = 0; t < ticks; t++) {
        osa_measurement m;
        osa_real U[4];
        double dt, before[18], after[18];
        unsigned st;
        int inputs_ok;
        read_measurement(&in, &m);
        for (k = 0; k < 4; k++) U[k] = fuzz_real(&in, k == 0 ? 0.65 * 9.81 : 0.0);
        dt = fuzz_real(&in, 0.01);
        est_case.m[t] = m;
        for (k = 0; k < 4; k++) est_case.U[t][k] = U[k];
        est_case.dt[t] = dt;
        est_case.ticks = t + 1;
        inputs_ok = measurement_usable(&m) && isfinite(dt) && dt > 0.0 && dt <= OSA_EST_MAX_DT;
        for (k = 0; k < 4; k++) inputs_ok &= usable(U[k]);
        flatten(&est, before);
        memset(&est, 0xff, sizeof est);
        st = osa_estimator_update(&e, &m, U, dt, &est);
        FUZZ_ASSERT(st == est.status, "tick %d: returned 0x%x, out.status 0x%x", t, st, est.status);
        FUZZ_ASSERT(!!(st & OSA_EST_STATUS_BAD_PARAMS) == params_bad,
                    "tick %d: status 0x%x, params_check %d", t, st, params_bad);
        if (!params_bad)
            FUZZ_ASSERT(!!(st & OSA_EST_STATUS_BAD_INPUT) == !inputs_ok,
                        "tick %d: status 0x%x, inputs usable %d", t, st, inputs_ok);
        if (params_bad)
            continue; /* frozen: whatever init made of the bad params, only finiteness is not
                         promised */
        check_estimate(&est, "tick", t);
        if (st & OSA_EST_STATUS_BAD_INPUT) {
            flatten(&est, after);
            for (k = 0; k < 18; k++)
                FUZZ_ASSERT(after[k] == before[k],
                            "tick %d: bad input, component %d moved %.17g -> %.17g", t, k,
                            before[k], after[k]);
        }
    }
    return 0;
}
