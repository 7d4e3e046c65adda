/* libFuzzer harness: the translational filter of the sensing model
 * "imu+position", osa_posfilter_init / _reset / _imu / _position / _get
 * (core/include/osampc/position_filter.h).
 *
 * Input: the 10 real fields of osa_posfilter_params around
 * osa_posfilter_params_default (fuzz_input.h; sigma_pos as 3), the reset
 * position (around 0), then up to 24 operations, each a byte (even: IMU
 * sample, odd: position) and its inputs: quaternion around identity,
 * specific force around hover (0, 0, g), U1 around M g, dt around 2 ms;
 * position around 0 and latency around 10 ms.
 *
 * Asserts after every call, when osa_posfilter_params_check accepts the params:
 *  - the estimate (state, covariance, innovations, world acceleration) stays finite;
 *  - the status never has BAD_PARAMS; a non-finite input gives
 *    OSA_PF_STATUS_BAD_INPUT, and with BAD_INPUT or TOO_OLD the estimate is
 *    unchanged bit for bit (documented: "estimate kept");
 * and with rejected params every call returns BAD_PARAMS. */
#include "fuzz_input.h"
#include "osampc/position_filter.h"

#define N_PARAMS 12
#define N_OPS    24

static double pf_params[N_PARAMS], pf_pos0[3];
static struct {
    int op, n;
    double in[9];
} pf_ops[N_OPS];
static int pf_nops, pf_check;

static void pf_dump(void)
{
    int i, k;
    fprintf(stderr, "params: check %d =", pf_check);
    for (i = 0; i < N_PARAMS; i++) fprintf(stderr, " %.17g", pf_params[i]);
    fprintf(stderr, "\nreset pos0 = %.17g %.17g %.17g\n", pf_pos0[0], pf_pos0[1], pf_pos0[2]);
    for (k = 0; k < pf_nops; k++) {
        fprintf(stderr, "op %d (%s):", k, pf_ops[k].op == 0 ? "imu" : "position");
        for (i = 0; i < pf_ops[k].n; i++) fprintf(stderr, " %.17g", pf_ops[k].in[i]);
        fprintf(stderr, "\n");
    }
}

static void check_state(const osa_posfilter *f, const char *op, int step)
{
    int a, i, j;
    for (a = 0; a < 3; a++) {
        for (i = 0; i < 3; i++) {
            FUZZ_ASSERT(isfinite(f->axis[a].x[i]), "%s %d: x[%d][%d] = %g", op, step, a, i,
                        f->axis[a].x[i]);
            for (j = 0; j < 3; j++)
                FUZZ_ASSERT(isfinite(f->axis[a].P[i][j]), "%s %d: P[%d][%d][%d] = %g", op, step, a,
                            i, j, f->axis[a].P[i][j]);
        }
        FUZZ_ASSERT(f->axis[a].P[0][0] > 0 && f->axis[a].P[1][1] > 0 && f->axis[a].P[2][2] > 0,
                    "%s %d: axis %d variance not positive", op, step, a);
        FUZZ_ASSERT(isfinite(f->acc_world[a]) && isfinite(f->pos_innov[a]) && isfinite(f->pos_S[a]),
                    "%s %d: axis %d acc_world %g innov %g S %g", op, step, a, f->acc_world[a],
                    f->pos_innov[a], f->pos_S[a]);
    }
}

static int same_estimate(const osa_posfilter *a, const osa_posfilter *b)
{
    return !memcmp(a->axis, b->axis, sizeof a->axis) &&
           !memcmp(a->acc_world, b->acc_world, sizeof a->acc_world) &&
           !memcmp(a->pos_innov, b->pos_innov, sizeof a->pos_innov) && a->head == b->head &&
           a->count == b->count;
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
    static osa_posfilter f, before; /* ~40 kB: not on the stack */
    fuzz_input in = { data, size, 0 };
    osa_posfilter_params p;
    osa_real *fields[N_PARAMS];
    osa_real pos0[3];
    int i, step, bad;

    osa_posfilter_params_default(&p);
    fields[0] = &p.mass;
    fields[1] = &p.gravity;
    fields[2] = &p.accel_noise_density;
    fields[3] = &p.sigma_pos[0];
    fields[4] = &p.sigma_pos[1];
    fields[5] = &p.sigma_pos[2];
    fields[6] = &p.q_accel;
    fields[7] = &p.q_force;
    fields[8] = &p.sigma0_vel;
    for (i = 0; i < 3; i++) fields[9 + i] = &p.sigma0_force[i];
    for (i = 0; i < N_PARAMS; i++) pf_params[i] = *fields[i] = fuzz_real(&in, *fields[i]);
    pf_check = osa_posfilter_params_check(&p);
    bad = pf_check != 0;
    fuzz_dump = pf_dump;
    pf_nops = 0;
    osa_posfilter_init(&f, &p);
    for (i = 0; i < 3; i++) pf_pos0[i] = pos0[i] = fuzz_real(&in, 0.0);
    osa_posfilter_reset(&f, pos0);
    if (!bad) check_state(&f, "reset", 0);
    for (step = 0; step < N_OPS && in.pos < in.size; step++) {
        unsigned op = fuzz_byte(&in) % 2u, st;
        double inputs[9];
        int n_inputs;
        const char *name;
        before = f;
        if (op == 0) {
            osa_real q[4], fm[3], U1, dt;
            for (i = 0; i < 4; i++) q[i] = inputs[i] = fuzz_real(&in, i == 0 ? 1.0 : 0.0);
            for (i = 0; i < 3; i++) fm[i] = inputs[4 + i] = fuzz_real(&in, i == 2 ? 9.81 : 0.0);
            U1 = inputs[7] = fuzz_real(&in, 0.65 * 9.81);
            dt = inputs[8] = fuzz_real(&in, 2e-3);
            n_inputs = 9;
            name = "imu";
            st = osa_posfilter_imu(&f, q, fm, U1, dt);
        } else {
            osa_real pos[3], lat;
            for (i = 0; i < 3; i++) pos[i] = inputs[i] = fuzz_real(&in, 0.0);
            lat = inputs[3] = fuzz_real(&in, 1e-2);
            n_inputs = 4;
            name = "position";
            st = osa_posfilter_position(&f, pos, lat);
        }
        pf_ops[step].op = (int)op;
        pf_ops[step].n = n_inputs;
        memcpy(pf_ops[step].in, inputs, sizeof inputs);
        pf_nops = step + 1;
        if (bad) {
            FUZZ_ASSERT(st == OSA_PF_STATUS_BAD_PARAMS, "%s %d: params rejected, status 0x%x", name,
                        step, st);
            continue;
        }
        FUZZ_ASSERT(!(st & OSA_PF_STATUS_BAD_PARAMS), "%s %d: params accepted, status 0x%x", name,
                    step, st);
        if (!all_finite(inputs, n_inputs))
            FUZZ_ASSERT(st & OSA_PF_STATUS_BAD_INPUT, "%s %d: non-finite input, status 0x%x", name,
                        step, st);
        if (st & (OSA_PF_STATUS_BAD_INPUT | OSA_PF_STATUS_TOO_OLD))
            FUZZ_ASSERT(same_estimate(&f, &before), "%s %d: rejected input, the estimate moved",
                        name, step);
        check_state(&f, name, step);
    }
    return 0;
}
