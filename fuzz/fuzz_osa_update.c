/* libFuzzer harness: osa_update (core/include/osampc/osa.h).
 *
 * Input: constraint mode, law (2a/2b; the same byte's higher bits: the rotor
 * allocation order and offset_free), integral/anti-windup switches, the
 * number of ticks (1..8) and whether to osa_reset; then every real field of
 * osa_params around osa_params_default (fuzz_input.h), and attitude_share for
 * the shared allocation (with law bit 4 also yaw_share, around 0.05; with bit 5
 * altitude first and, last, its lateral_margin); then per
 * tick the measurement (around hover at the origin; with offset_free also the
 * disturbance estimate, around 0), the setpoint and dt (around 0.01 s). Invalid values are
 * reachable for every field. The bytes of an input without the higher law bits read as before.
 *
 * Asserts, after osa_init and at every tick of osa_update, the core's contract:
 *  - status has OSA_STATUS_BAD_PARAMS iff osa_params_check(p) != 0, and then
 *    out.U is the safe command of bad params, U = 0;
 *  - otherwise out.U is finite and
 *      box mode:   U_min <= U <= U_max exactly;
 *      rotor mode: w = A^-1 U (the controller's mixer inverse) lies in
 *                  [omega_min^2, omega_max^2] within ROTOR_TOL (below);
 *  - out.omega is finite and inside [omega_min, omega_max] (it is clamped);
 *  - out.U_free, e_z0 finite when the status says nominal arithmetic.
 * A violation aborts (a libFuzzer crash); ASan/UBSan catch memory errors and
 * undefined behaviour on the way. */
#include "fuzz_input.h"
#include "fuzz_vehicle.h"
#include "osampc/osa.h"

/* Round-off of w = A^-1 (A w) for w in the rotor box: the rotor QP returns w
 * exactly inside [wl, wh] and the core sends U = A w; mapping back costs a
 * few roundings per entry of A^-1 A, i.e. about 4 * 4 eps relative to the
 * largest |w| times the condition of the row scaling of A, which is at most
 * max(alpha, beta) / min(alpha, beta). ROTOR_TOL_EPS eps per unit of that
 * product leaves a factor 64 of margin. U near the subnormal range (omega_max
 * ~ 1e-155) has an absolute error instead: 16 units of the smallest
 * subnormal times max |A^-1| are added. */
#define ROTOR_TOL_EPS 1024.0

static void read_params(fuzz_input *in, osa_params *p)
{
    unsigned mode = fuzz_byte(in), law = fuzz_byte(in), sw = fuzz_byte(in);
    int i, j, yaw_share_read, margin_read;
    osa_params_default(p);
    /* mode: 0 box, 1 rotor, anything else kept raw 1 in 16 times (must be rejected) */
    p->constraints = (osa_constraint_mode)(mode % 16u == 15u ? (int)mode - 13 : (int)(mode % 2u));
    if (law % 2u) { /* law 2a: q_z on e_z instead of on the integral */
        p->Qbar[OSA_EBAR_Z][OSA_EBAR_Z] = p->Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI];
        p->Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI] = 0.0;
    }
    /* law bits 1-2: the allocation order of rotor mode (model.md §2e); bit 3: offset-free;
     * bit 4: a yaw share read after attitude_share (shared order); bit 5: altitude first,
     * its lateral_margin read last; bit 6: altitude_priority kept raw (the law byte, which
     * the check must reject unless 0 or 1) */
    p->allocation = (osa_allocation)((law >> 1) % 4u);
    p->offset_free = (int)((law >> 3) & 1u);
    yaw_share_read = (int)((law >> 4) & 1u);
    margin_read = (int)((law >> 5) & 1u);
    p->altitude_priority = (law >> 6) & 1u ? (int)law : margin_read;
    p->integral = (int)(sw & 1u);
    p->anti_windup = (int)((sw >> 1) & 1u);
    fuzz_read_vehicle(in, &p->model);
    for (i = 0; i < 4; i++) p->h[i] = fuzz_real(in, p->h[i]);
    /* weights: the upper triangle is read and mirrored (a coupling shows as an
     * off-diagonal read with op 3 or 4); every 4th switch byte skips the
     * mirror to reach the symmetry check */
    for (i = 0; i < 5; i++)
        for (j = i; j < 5; j++) {
            p->Qbar[i][j] = fuzz_real(in, p->Qbar[i][j]);
            if (!((sw >> 2) & 1u)) p->Qbar[j][i] = p->Qbar[i][j];
        }
    for (i = 0; i < 4; i++)
        for (j = i; j < 4; j++) {
            p->R[i][j] = fuzz_real(in, p->R[i][j]);
            if (!((sw >> 3) & 1u)) p->R[j][i] = p->R[i][j];
        }
    p->integral_limit = fuzz_real(in, p->integral_limit);
    p->h_pos = fuzz_real(in, p->h_pos);
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++) p->Q_pos[i][j] = fuzz_real(in, p->Q_pos[i][j]);
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++) p->R_pos[i][j] = fuzz_real(in, p->R_pos[i][j]);
    p->max_tilt = fuzz_real(in, p->max_tilt);
    for (i = 0; i < 4; i++) p->ref_zeta[i] = fuzz_real(in, p->ref_zeta[i]);
    for (i = 0; i < 4; i++) p->ref_omega[i] = fuzz_real(in, p->ref_omega[i]);
    for (i = 0; i < 4; i++) {
        p->U_min[i] = fuzz_real(in, p->U_min[i]);
        p->U_max[i] = fuzz_real(in, p->U_max[i]);
    }
    p->omega_min = fuzz_real(in, p->omega_min);
    p->omega_max = fuzz_real(in, p->omega_max);
    if (p->allocation == OSA_ALLOC_SHARED) {
        p->attitude_share = fuzz_real(in, p->attitude_share);
        if (yaw_share_read) p->yaw_share = fuzz_real(in, 0.05);
    }
    if (margin_read) p->lateral_margin = fuzz_real(in, p->lateral_margin);
}

/* Hover at the origin, level; the nominal setpoint 1 m up. */
static void read_tick(fuzz_input *in, int offset_free, osa_measurement *m, osa_setpoint *sp,
                      double *dt)
{
    int k;
    for (k = 0; k < 3; k++) m->pos[k] = fuzz_real(in, k == 2 ? 1.0 : 0.0);
    for (k = 0; k < 3; k++) m->vel[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->euler[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) m->euler_rate[k] = fuzz_real(in, 0.0);
    for (k = 0; k < 3; k++) {
        m->force_ext[k] = offset_free ? fuzz_real(in, 0.0) : 0.0;
        m->torque_ext[k] = offset_free ? fuzz_real(in, 0.0) : 0.0;
    }
    for (k = 0; k < 3; k++) sp->pos[k] = fuzz_real(in, k == 2 ? 2.0 : 0.0);
    sp->yaw = fuzz_real(in, 0.0);
    *dt = fuzz_real(in, 0.01);
}

/* The case, for the dump of a violation. */
static struct {
    const osa_params *p;
    const osa_controller *c;
    osa_measurement m[8];
    osa_setpoint sp[8];
    double dt[8];
    int ticks;
} osa_case;

static void print_reals(const char *name, const double *v, int n)
{
    int i;
    fprintf(stderr, "%s =", name);
    for (i = 0; i < n; i++) fprintf(stderr, " %.17g", v[i]);
    fprintf(stderr, "\n");
}

static void osa_dump(void)
{
    const osa_params *p = osa_case.p;
    const osa_controller *c = osa_case.c;
    int t, i;
    fprintf(stderr,
            "params: check %d, constraints %d, allocation %d (share %.17g), offset_free %d, "
            "integral %d, anti_windup %d\n",
            osa_params_check(p), (int)p->constraints, (int)p->allocation, p->attitude_share,
            p->offset_free, p->integral, p->anti_windup);
    print_reals("model", &p->model.mass, 9);
    print_reals("h", p->h, 4);
    print_reals("Qbar", &p->Qbar[0][0], 25);
    print_reals("R", &p->R[0][0], 16);
    print_reals("integral_limit, h_pos", &p->integral_limit, 2);
    print_reals("Q_pos", &p->Q_pos[0][0], 4);
    print_reals("R_pos", &p->R_pos[0][0], 4);
    print_reals("max_tilt", &p->max_tilt, 1);
    print_reals("ref_zeta", p->ref_zeta, 4);
    print_reals("ref_omega", p->ref_omega, 4);
    print_reals("U_min", p->U_min, 4);
    print_reals("U_max", p->U_max, 4);
    print_reals("omega_min, omega_max", &p->omega_min, 2);
    for (t = 0; t < osa_case.ticks; t++) {
        fprintf(stderr, "tick %d: dt %.17g\n", t, osa_case.dt[t]);
        print_reals("  pos, vel, euler, euler_rate", osa_case.m[t].pos, 12);
        print_reals("  setpoint", osa_case.sp[t].pos, 4);
        print_reals("  force_ext, torque_ext", osa_case.m[t].force_ext, 6);
    }
    for (i = 0; i < 4; i++)
        fprintf(stderr, "ref[%d]: value %.17g rate %.17g\n", i, c->ref[i].value, c->ref[i].rate);
    fprintf(stderr, "e_z0 %.17g\n", c->e_z0);
}

static void check_output(const osa_controller *c, int params_bad, const osa_output *out, int tick)
{
    const osa_params *p = &c->p;
    int i;
    FUZZ_ASSERT(!!(out->status & OSA_STATUS_BAD_PARAMS) == params_bad,
                "tick %d: status 0x%x, osa_params_check %d", tick, out->status, params_bad);
    for (i = 0; i < 4; i++)
        FUZZ_ASSERT(isfinite(out->U[i]), "tick %d: U[%d] = %g", tick, i, out->U[i]);
    if (params_bad) {
        for (i = 0; i < 4; i++)
            FUZZ_ASSERT(out->U[i] == 0.0, "tick %d: bad params, U[%d] = %g", tick, i, out->U[i]);
        return;
    }
    if (p->constraints == OSA_CONSTRAINTS_BOX) {
        for (i = 0; i < 4; i++)
            FUZZ_ASSERT(p->U_min[i] <= out->U[i] && out->U[i] <= p->U_max[i],
                        "tick %d: box mode, U[%d] = %.17g outside [%.17g, %.17g], status 0x%x",
                        tick, i, out->U[i], p->U_min[i], p->U_max[i], out->status);
    } else {
        double w[4], wl = p->omega_min * p->omega_min, wh = p->omega_max * p->omega_max;
        double a = p->model.thrust_factor, b = p->model.drag_factor;
        double ratio = a > b ? a / b : b / a;
        double amax = 0.0, rel, tol;
        int j;
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++)
                amax = fabs(c->mixer.A_inv[i][j]) > amax ? fabs(c->mixer.A_inv[i][j]) : amax;
        rel = wh * ratio; /* NaN when wh underflows to 0 and the ratio overflows: then 0 */
        tol = (rel > 0.0 ? ROTOR_TOL_EPS * DBL_EPSILON * rel : 0.0) +
              16.0 * 4.9406564584124654e-324 * amax;
        osa_mixer_inverse(&c->mixer, out->U, w);
        for (i = 0; i < 4; i++)
            FUZZ_ASSERT(
                w[i] >= wl - tol && w[i] <= wh + tol,
                "tick %d: rotor mode, w[%d] = %.17g outside [%.17g, %.17g] (tol %.3g), status 0x%x",
                tick, i, w[i], wl, wh, tol, out->status);
    }
    for (i = 0; i < 4; i++)
        FUZZ_ASSERT(isfinite(out->omega[i]) && out->omega[i] >= p->omega_min &&
                        out->omega[i] <= p->omega_max,
                    "tick %d: omega[%d] = %.17g outside [%.17g, %.17g]", tick, i, out->omega[i],
                    p->omega_min, p->omega_max);
    if (!(out->status & (OSA_STATUS_NONFINITE_INPUT | OSA_STATUS_NUMERIC))) {
        for (i = 0; i < 4; i++)
            FUZZ_ASSERT(isfinite(out->U_free[i]), "tick %d: U_free[%d] = %g, status 0x%x", tick, i,
                        out->U_free[i], out->status);
        FUZZ_ASSERT(isfinite(out->e_z0), "tick %d: e_z0 = %g", tick, out->e_z0);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    osa_params p;
    osa_controller c;
    unsigned ticks_byte = fuzz_byte(&in);
    int ticks = 1 + (int)(ticks_byte % 8u), reset = (int)((ticks_byte >> 3) & 1u), params_bad, t;
    read_params(&in, &p);
    osa_init(&c, &p);
    osa_case.p = &p;
    osa_case.c = &c;
    osa_case.ticks = 0;
    fuzz_dump = osa_dump;
    params_bad = osa_params_check(&p) != 0;
    if (reset) {
        double pos[3], yaw;
        fuzz_read_pose(&in, pos, &yaw);
        osa_reset(&c, pos, yaw);
    }
    for (t = 0; t < ticks; t++) {
        osa_measurement m;
        osa_setpoint sp;
        osa_output out;
        double dt;
        unsigned status;
        read_tick(&in, p.offset_free, &m, &sp, &dt);
        osa_case.m[t] = m;
        osa_case.sp[t] = sp;
        osa_case.dt[t] = dt;
        osa_case.ticks = t + 1;
        memset(&out, 0xff, sizeof out); /* every field the contract speaks of must be written */
        status = osa_update(&c, &m, &sp, dt, &out);
        FUZZ_ASSERT(status == out.status, "tick %d: returned 0x%x, out.status 0x%x", t, status,
                    out.status);
        check_output(&c, params_bad, &out, t);
    }
    return 0;
}
