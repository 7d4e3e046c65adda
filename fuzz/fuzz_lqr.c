/* libFuzzer harness: osa_lqr_update (baselines/include/osampc/lqr.h), the LQR baseline.
 *
 * Input: a byte with the number of ticks (1..8, bits 0-2), whether to osa_lqr_reset
 * (bit 3), anti_windup (bit 4) and disturbance_ff (bit 5); then every real field of
 * osa_lqr_params around osa_lqr_params_default (fuzz_input.h): the model, K, U_hover,
 * i_limit, the reference filters, the box and max_tilt; then per tick the measurement
 * (around hover at the origin, the disturbance estimate around 0), the setpoint and dt
 * (around 0.01 s). Invalid values are reachable for every field.
 *
 * Asserts at every tick lqr.h's contract:
 *  - status has OSA_STATUS_BAD_PARAMS iff osa_lqr_params_check(p) != 0, and then U = 0;
 *  - otherwise out.U is finite and U_min <= U <= U_max exactly;
 *  - with OSA_STATUS_TILT_LIMITED (the tilt limit bound), the tilt reference is finite and
 *    |(ref_euler[0], ref_euler[1])| <= max_tilt within rounding (equal to it, tested in
 *    tests/c/test_baseline_lqr.c, unless max_tilt is so small that the scaling underflows).
 * A violation aborts (a libFuzzer crash); ASan/UBSan catch memory errors and undefined
 * behaviour on the way. */
#include "fuzz_input.h"
#include "fuzz_vehicle.h"
#include "osampc/lqr.h"

#define N_TICKS 8

static struct {
    const osa_lqr_params *p;
    int ticks;
    osa_measurement m[N_TICKS];
    osa_setpoint sp[N_TICKS];
    double dt[N_TICKS];
} lqr_case;

static void lqr_dump(void)
{
    const osa_lqr_params *p = lqr_case.p;
    int t, i;
    fprintf(stderr, "case: anti_windup %d, disturbance_ff %d, max_tilt %.17g, params_check %d\n",
            p->anti_windup, p->disturbance_ff, p->max_tilt, osa_lqr_params_check(p));
    for (i = 0; i < OSA_LQR_NU; i++) fuzz_print_reals("K", p->K[i], OSA_LQR_NX);
    fuzz_print_reals("U_min", p->U_min, 4);
    fuzz_print_reals("U_max", p->U_max, 4);
    for (t = 0; t < lqr_case.ticks; t++) {
        const osa_measurement *m = &lqr_case.m[t];
        fprintf(stderr, " tick %d, dt %.17g\n", t, lqr_case.dt[t]);
        fuzz_print_reals("pos", m->pos, 3);
        fuzz_print_reals("vel", m->vel, 3);
        fuzz_print_reals("euler", m->euler, 3);
        fuzz_print_reals("rate", m->euler_rate, 3);
        fuzz_print_reals("force_ext", m->force_ext, 3);
        fuzz_print_reals("sp", lqr_case.sp[t].pos, 3);
    }
}

static void read_params(fuzz_input *in, unsigned flags, osa_lqr_params *p)
{
    int i, j;
    osa_lqr_params_default(p);
    p->anti_windup = (int)((flags >> 4) & 1u);
    p->disturbance_ff = (int)((flags >> 5) & 1u);
    fuzz_read_vehicle(in, &p->model);
    for (i = 0; i < OSA_LQR_NU; i++)
        for (j = 0; j < OSA_LQR_NX; j++) p->K[i][j] = fuzz_real(in, p->K[i][j]);
    for (i = 0; i < 4; i++) p->U_hover[i] = fuzz_real(in, p->U_hover[i]);
    p->i_limit = fuzz_real(in, p->i_limit);
    for (i = 0; i < 4; i++) p->ref_zeta[i] = fuzz_real(in, p->ref_zeta[i]);
    for (i = 0; i < 4; i++) p->ref_omega[i] = fuzz_real(in, p->ref_omega[i]);
    for (i = 0; i < 4; i++) p->U_min[i] = fuzz_real(in, p->U_min[i]);
    for (i = 0; i < 4; i++) p->U_max[i] = fuzz_real(in, p->U_max[i]);
    p->max_tilt = fuzz_real(in, p->max_tilt);
}

static void read_tick(fuzz_input *in, osa_measurement *m, osa_setpoint *sp, double *dt)
{
    int k;
    memset(m, 0, sizeof *m);
    for (k = 0; k < 3; k++) m->pos[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->vel[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->euler[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->euler_rate[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->force_ext[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->torque_ext[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) sp->pos[k] = fuzz_real(in, 0.0);
    sp->yaw = fuzz_real(in, 0.0);
    *dt = fuzz_real(in, 0.01);
}

static void check_output(const osa_lqr_params *p, int params_bad, const osa_output *out, int t)
{
    int k;
    if (params_bad) {
        FUZZ_ASSERT(out->status & OSA_STATUS_BAD_PARAMS, "tick %d: bad params, status 0x%x", t,
                    out->status);
        for (k = 0; k < 4; k++)
            FUZZ_ASSERT(out->U[k] == 0.0, "tick %d: U%d = %g", t, k + 1, out->U[k]);
        return;
    }
    FUZZ_ASSERT(!(out->status & OSA_STATUS_BAD_PARAMS), "tick %d: valid params flagged", t);
    for (k = 0; k < 4; k++)
        FUZZ_ASSERT(isfinite(out->U[k]) && out->U[k] >= p->U_min[k] && out->U[k] <= p->U_max[k],
                    "tick %d: U%d = %.17g outside [%.17g, %.17g]", t, k + 1, out->U[k], p->U_min[k],
                    p->U_max[k]);
    if (out->status & OSA_STATUS_TILT_LIMITED) {
        double tilt = hypot(out->ref_euler[0], out->ref_euler[1]);
        /* rounding: relative, and a few units of the smallest subnormal below DBL_MIN */
        FUZZ_ASSERT(isfinite(tilt) && tilt <= p->max_tilt * (1.0 + 1e-12) + 4.0 * 4.9e-324,
                    "tick %d: tilt-limited reference %.17g, max_tilt %.17g", t, tilt, p->max_tilt);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    osa_lqr_params p;
    osa_lqr_controller c;
    unsigned flags = fuzz_byte(&in);
    int ticks = 1 + (int)(flags % 8u), reset = (int)((flags >> 3) & 1u), params_bad, t;
    read_params(&in, flags, &p);
    osa_lqr_init(&c, &p);
    lqr_case.p = &p;
    lqr_case.ticks = 0;
    fuzz_dump = lqr_dump;
    params_bad = osa_lqr_params_check(&p) != 0;
    if (reset) {
        double pos[3], yaw;
        fuzz_read_pose(&in, pos, &yaw);
        osa_lqr_reset(&c, pos, yaw);
    }
    for (t = 0; t < ticks; t++) {
        osa_measurement m;
        osa_setpoint sp;
        osa_output out;
        double dt;
        unsigned status;
        read_tick(&in, &m, &sp, &dt);
        lqr_case.m[t] = m;
        lqr_case.sp[t] = sp;
        lqr_case.dt[t] = dt;
        lqr_case.ticks = t + 1;
        memset(&out, 0xff, sizeof out); /* every field the contract speaks of must be written */
        status = osa_lqr_update(&c, &m, &sp, dt, &out);
        FUZZ_ASSERT(status == out.status, "tick %d: returned 0x%x, out.status 0x%x", t, status,
                    out.status);
        check_output(&p, params_bad, &out, t);
    }
    return 0;
}
