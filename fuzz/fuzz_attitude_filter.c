/* libFuzzer harness: the attitude filter (MEKF) of the sensing model
 * "imu+position", osa_att_init / _reset / _predict / _correct_accel /
 * _correct_yaw and osa_att_euler (core/include/osampc/attitude_filter.h).
 *
 * Input: every field of osa_att_params around osa_att_params_default
 * (fuzz_input.h), the reset quaternion (around identity), then up to 16
 * operations, each a byte (predict, accelerometer, yaw) and its inputs:
 * gyro sample around 0 rad/s and dt around 2 ms; specific force around
 * hover (0, 0, g) with a world acceleration around 0; yaw around 0.
 *
 * Asserts after every call, when osa_att_params_check accepts the params:
 *  - the state stays usable: q, bias and P finite, |q| = 1 within 1e-9,
 *    and osa_att_euler of it gives finite angles and rates;
 *  - the returned status never has BAD_PARAMS; a non-finite input gives
 *    OSA_ATT_STATUS_BAD_INPUT (documented: "non-finite or out-of-range input:
 *    estimate kept"), and with BAD_INPUT q, bias and P are unchanged;
 * and with rejected params every call returns BAD_PARAMS. */
#include "fuzz_input.h"
#include "osampc/attitude_filter.h"

static const osa_att_params *att_case;
static struct {
    int op, n;
    double in[7];
} att_ops[16];
static int att_nops;
static double att_q0[4];

static void att_dump(void)
{
    const double *v = &att_case->sigma_gyro;
    int i, k;
    fprintf(stderr, "params: check %d =", osa_att_params_check(att_case));
    for (i = 0; i < 7; i++) fprintf(stderr, " %.17g", v[i]);
    fprintf(stderr, "\nreset q0 = %.17g %.17g %.17g %.17g\n", att_q0[0], att_q0[1], att_q0[2],
            att_q0[3]);
    for (k = 0; k < att_nops; k++) {
        fprintf(stderr, "op %d (%s):", k,
                att_ops[k].op == 0   ? "predict"
                : att_ops[k].op == 1 ? "accel"
                                     : "yaw");
        for (i = 0; i < att_ops[k].n; i++) fprintf(stderr, " %.17g", att_ops[k].in[i]);
        fprintf(stderr, "\n");
    }
}

static void check_state(const osa_att_filter *f, const char *op, int step)
{
    double n2 = 0.0;
    osa_real e[3], er[3];
    int i, j;
    for (i = 0; i < 4; i++) {
        FUZZ_ASSERT(isfinite(f->q[i]), "%s %d: q[%d] = %g", op, step, i, f->q[i]);
        n2 += f->q[i] * f->q[i];
    }
    FUZZ_ASSERT(fabs(sqrt(n2) - 1.0) <= 1e-9, "%s %d: |q| = %.17g", op, step, sqrt(n2));
    for (i = 0; i < 3; i++)
        FUZZ_ASSERT(isfinite(f->bias[i]), "%s %d: bias[%d] = %g", op, step, i, f->bias[i]);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            FUZZ_ASSERT(isfinite(f->P[i][j]), "%s %d: P[%d][%d] = %g", op, step, i, j, f->P[i][j]);
    osa_att_euler(f->q, f->omega, e, er);
    for (i = 0; i < 3; i++)
        FUZZ_ASSERT(isfinite(e[i]) && isfinite(er[i]),
                    "%s %d: euler[%d] = %g, rate %g (omega %g %g %g)", op, step, i, e[i], er[i],
                    f->omega[0], f->omega[1], f->omega[2]);
}

static int all_finite(const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    osa_att_params p;
    osa_att_filter f, before;
    osa_real q0[4];
    int i, step, bad;

    osa_att_params_default(&p);
    p.sigma_gyro = fuzz_real(&in, p.sigma_gyro);
    p.sigma_bias_walk = fuzz_real(&in, p.sigma_bias_walk);
    p.sigma_accel = fuzz_real(&in, p.sigma_accel);
    p.sigma_yaw = fuzz_real(&in, p.sigma_yaw);
    p.sigma0_angle = fuzz_real(&in, p.sigma0_angle);
    p.sigma0_bias = fuzz_real(&in, p.sigma0_bias);
    p.gravity = fuzz_real(&in, p.gravity);
    att_case = &p;
    fuzz_dump = att_dump;
    osa_att_init(&f, &p);
    bad = osa_att_params_check(&p) != 0;
    for (i = 0; i < 4; i++) q0[i] = fuzz_real(&in, i == 0 ? 1.0 : 0.0);
    for (i = 0; i < 4; i++) att_q0[i] = q0[i];
    att_nops = 0;
    osa_att_reset(&f, q0);
    if (!bad) check_state(&f, "reset", 0);
    for (step = 0; step < 16 && in.pos < in.size; step++) {
        unsigned op = fuzz_byte(&in) % 3u, st;
        double inputs[7];
        int n_inputs;
        const char *name;
        before = f;
        if (op == 0) {
            osa_real w[3], dt;
            for (i = 0; i < 3; i++) w[i] = inputs[i] = fuzz_real(&in, 0.0);
            dt = inputs[3] = fuzz_real(&in, 2e-3);
            n_inputs = 4;
            name = "predict";
            st = osa_att_predict(&f, w, dt);
        } else if (op == 1) {
            osa_real fm[3], aw[3];
            for (i = 0; i < 3; i++) fm[i] = inputs[i] = fuzz_real(&in, i == 2 ? p.gravity : 0.0);
            for (i = 0; i < 3; i++) aw[i] = inputs[3 + i] = fuzz_real(&in, 0.0);
            n_inputs = 6;
            name = "accel";
            st = osa_att_correct_accel(&f, fm, aw);
        } else {
            osa_real psi = inputs[0] = fuzz_real(&in, 0.0);
            n_inputs = 1;
            name = "yaw";
            st = osa_att_correct_yaw(&f, psi);
        }
        att_ops[step].op = (int)op;
        att_ops[step].n = n_inputs;
        memcpy(att_ops[step].in, inputs, sizeof inputs);
        att_nops = step + 1;
        if (bad) {
            FUZZ_ASSERT(st & OSA_ATT_STATUS_BAD_PARAMS, "%s %d: params rejected, status 0x%x", name,
                        step, st);
            continue;
        }
        FUZZ_ASSERT(!(st & OSA_ATT_STATUS_BAD_PARAMS), "%s %d: params accepted, status 0x%x", name,
                    step, st);
        if (!all_finite(inputs, n_inputs))
            FUZZ_ASSERT(st & OSA_ATT_STATUS_BAD_INPUT, "%s %d: non-finite input, status 0x%x", name,
                        step, st);
        if (st & OSA_ATT_STATUS_BAD_INPUT)
            FUZZ_ASSERT(!memcmp(f.q, before.q, sizeof f.q) &&
                            !memcmp(f.bias, before.bias, sizeof f.bias) &&
                            !memcmp(f.P, before.P, sizeof f.P),
                        "%s %d: bad input, the estimate moved", name, step);
        check_state(&f, name, step);
    }
    return 0;
}
