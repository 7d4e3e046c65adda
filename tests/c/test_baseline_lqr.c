/* LQR state-feedback baseline: defaults valid and equal to baselines/gains/lqr.toml,
 * one tick of the law by hand (x error in a yawed frame), anti-windup holds the
 * altitude integral while U1 is clamped, hover from 0.77 m off settles in both
 * plants, NaN/inf/huge inputs never give a NaN or out-of-box U, bad params give
 * the safe command, the tilt limit by hand below and beyond it. */
#include "osampc/lqr.h"
#include "test_baseline_common.h"

static osa_lqr_params p;

static void start(void *c, const osa_real pos[3])
{
    osa_lqr_init(c, &p);
    osa_lqr_reset(c, pos, 0);
}

/* At rest on the reference (setpoint = start), x off by 0.1 m, yaw 0.5 rad (also the
 * yaw reference): U = U_hover - K e with e = (0.1 cos 0.5, -0.1 sin 0.5, 0, ...). */
static void one_tick_by_hand(void)
{
    static osa_lqr_controller c;
    const osa_real pos[3] = { 1.0, 2.0, 3.0 };
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    double ex = 0.1 * cos(0.5), ey = -0.1 * sin(0.5);
    unsigned st;
    int k;
    osa_lqr_params_default(&p);
    osa_lqr_init(&c, &p);
    osa_lqr_reset(&c, pos, (osa_real)0.5);
    memset(&m, 0, sizeof m);
    for (k = 0; k < 3; k++) m.pos[k] = sp.pos[k] = pos[k];
    m.pos[0] += (osa_real)0.1;
    m.euler[2] = sp.yaw = (osa_real)0.5;
    st = osa_lqr_update(&c, &m, &sp, (osa_real)0.01, &out);
    CHECK(st == 0, "no status bit (%u)", st);
    for (k = 0; k < 4; k++) {
        double want = (double)p.U_hover[k] - (double)p.K[k][0] * ex - (double)p.K[k][1] * ey;
        CHECK(fabs((double)out.U[k] - want) < 1e-6 && fabs((double)out.U_free[k] - want) < 1e-6,
              "U[%d] = %g, want %g", k, (double)out.U[k], want);
    }
    CHECK_NEAR(out.U[2], -1.329610424 * ex, 1e-6, "U3 = -K_x-theta e_x");
    CHECK_NEAR(out.ref_pos[0], 1.0, 1e-12, "reference at the start");
    CHECK_NEAR(out.ref_euler[2], 0.5, 1e-12, "yaw reference");
    CHECK(out.e_z0 == 0, "no altitude error, no integral");
}

/* Far below the setpoint with U1_max under the hover thrust: U1 is clamped at its upper
 * bound and the integral would push it further up, so e_zi is held (status bit); without
 * anti-windup it winds down (e_z < 0). */
static void anti_windup_holds_the_integral(void)
{
    static osa_lqr_controller c;
    const osa_real pos[3] = { 0.0, 0.0, 0.0 };
    osa_lqr_params q;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    unsigned st = 0;
    int t;
    osa_lqr_params_default(&p);
    q = p;
    q.U_max[0] = (osa_real)5.0;
    osa_lqr_init(&c, &q);
    CHECK(c.params_bad == 0, "params valid");
    osa_lqr_reset(&c, pos, 0);
    memset(&m, 0, sizeof m);
    memset(&sp, 0, sizeof sp);
    sp.pos[2] = (osa_real)2.0;
    for (t = 0; t < 200; t++) st = osa_lqr_update(&c, &m, &sp, (osa_real)0.01, &out);
    CHECK((st & OSA_STATUS_INTEGRAL_HELD) && (st & OSA_STATUS_SAT_U1), "held while U1 clamped (%u)",
          st);
    CHECK(out.U[0] == (osa_real)5.0 && out.U_free[0] > (osa_real)5.0, "U1 at the bound");
    CHECK(c.e_zi == 0 && out.e_z0 == 0, "integral held at 0");
    q.anti_windup = 0;
    osa_lqr_init(&c, &q);
    osa_lqr_reset(&c, pos, 0);
    for (t = 0; t < 200; t++) st = osa_lqr_update(&c, &m, &sp, (osa_real)0.01, &out);
    CHECK(!(st & OSA_STATUS_INTEGRAL_HELD) && c.e_zi < (osa_real)-0.1, "winds without anti-windup");
}

/* The controller the shared cases run (ctx of osa_lqr_sim_control). */
static osa_lqr_controller ctl;

static void defaults_are_the_gains_file(void)
{
    osa_lqr_params_default(&p);
    CHECK(osa_lqr_params_check(&p) == 0, "defaults valid");
    CHECK_NEAR(p.K[0][2], 16.05257571, 1e-6, "K z (gains file)");
    CHECK_NEAR(p.K[0][12], 28.20430603, 1e-6, "K e_zi (gains file)");
    CHECK_NEAR(p.K[1][3], 7.891304348, 1e-6, "K phi (gains file)");
    CHECK_NEAR(p.K[3][11], 0.266, 1e-7, "K psi' (gains file)");
    CHECK_NEAR(p.U_hover[0], 0.65 * 9.81, 1e-5, "U_hover = M g");
}

static void hover_settles_in_both_plants(void)
{
    osa_lqr_params_default(&p);
    bt_hover(osa_lqr_sim_control, &ctl, start);
}

static void fuzzed_inputs_give_finite_in_box_U(void)
{
    osa_lqr_params_default(&p);
    osa_lqr_init(&ctl, &p);
    bt_fuzz(osa_lqr_sim_control, &ctl, p.U_min, p.U_max);
}

static void bad_params_give_the_safe_command(void)
{
    osa_lqr_params bad;
    osa_lqr_params_default(&p);
    bad = p;
    bad.K[2][4] = (osa_real)NAN;
    osa_lqr_init(&ctl, &bad);
    bt_bad_params(osa_lqr_sim_control, &ctl);
    bad = p;
    bad.U_min[3] = bad.U_max[3];
    osa_lqr_init(&ctl, &bad);
    CHECK(ctl.params_bad == 5, "empty box is group 5");
    bt_bad_params(osa_lqr_sim_control, &ctl);
    {
        const osa_real tilts[3] = { (osa_real)0.0, (osa_real)1.6, (osa_real)NAN };
        int k;
        for (k = 0; k < 3; k++) {
            bad = p;
            bad.max_tilt = tilts[k];
            CHECK(osa_lqr_params_check(&bad) == 6, "max_tilt %g is group 6", (double)tilts[k]);
        }
    }
}

/* At rest and level, yaw psi, away from the reference by (dx, dy): the roll and pitch rows
 * ask for the tilt des = -Kt^-1 o (no reference acceleration, so ff = 0), o = (K[1], K[2])
 * on the position error in the yaw frame. A small offset is flown as the law is (no
 * limit); a large one is scaled back to |des| = max_tilt along the same direction, and
 * the rows then read -Kt (att - des) with no position term (status bit). */
static void tilt_limit(void)
{
    static osa_lqr_controller c;
    const osa_real pos[3] = { 0.0, 0.0, 2.0 };
    const double offsets[2] = { 0.2, 8.0 }, psi = 0.7;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    int i, k;
    osa_lqr_params_default(&p);
    for (i = 0; i < 2; i++) {
        double ex = offsets[i] * cos(psi) + -0.5 * offsets[i] * sin(psi); /* yaw frame */
        double ey = -offsets[i] * sin(psi) + -0.5 * offsets[i] * cos(psi);
        double o1 = (double)p.K[1][0] * ex + (double)p.K[1][1] * ey;
        double o2 = (double)p.K[2][0] * ex + (double)p.K[2][1] * ey;
        double k11 = (double)p.K[1][3], k12 = (double)p.K[1][4];
        double k21 = (double)p.K[2][3], k22 = (double)p.K[2][4], det = k11 * k22 - k12 * k21;
        double des[2], norm, scale;
        unsigned st;
        des[0] = -(k22 * o1 - k12 * o2) / det;
        des[1] = -(-k21 * o1 + k11 * o2) / det;
        norm = hypot(des[0], des[1]);
        scale = norm > (double)p.max_tilt ? (double)p.max_tilt / norm : 1.0;
        CHECK(i == 0 ? scale == 1.0 : scale < 0.5, "offset %g: scale %g", offsets[i], scale);
        osa_lqr_init(&c, &p);
        osa_lqr_reset(&c, pos, (osa_real)psi);
        memset(&m, 0, sizeof m);
        memset(&sp, 0, sizeof sp);
        for (k = 0; k < 3; k++) m.pos[k] = sp.pos[k] = pos[k];
        m.pos[0] += (osa_real)offsets[i];
        m.pos[1] += (osa_real)(-0.5 * offsets[i]);
        m.euler[2] = sp.yaw = (osa_real)psi;
        st = osa_lqr_update(&c, &m, &sp, (osa_real)0.01, &out);
        CHECK(i == 0 ? !(st & OSA_STATUS_TILT_LIMITED) : (st & OSA_STATUS_TILT_LIMITED) != 0,
              "offset %g: status %x", offsets[i], st);
        for (k = 0; k < 2; k++)
            CHECK(fabs((double)out.ref_euler[k] - scale * des[k]) < 1e-9,
                  "offset %g: tilt reference %d = %g, want %g", offsets[i], k,
                  (double)out.ref_euler[k], scale * des[k]);
        if (i == 1) {
            CHECK_NEAR(hypot((double)out.ref_euler[0], (double)out.ref_euler[1]), p.max_tilt, 1e-12,
                       "|des| = max_tilt");
            /* rows 1, 2: -Kt (0 - des), nothing from the position error */
            CHECK_NEAR(out.U_free[1], k11 * scale * des[0] + k12 * scale * des[1], 1e-9,
                       "roll row at the limit");
            CHECK_NEAR(out.U_free[2], k21 * scale * des[0] + k22 * scale * des[1], 1e-9,
                       "pitch row at the limit");
        } else {
            CHECK_NEAR(out.U_free[1], -o1, 1e-9, "roll row below the limit: -K e");
            CHECK_NEAR(out.U_free[2], -o2, 1e-9, "pitch row below the limit: -K e");
        }
    }
}

/* disturbance_ff (lqr-flight): at rest on the reference, an estimate F = (0.6, 0, -6) N,
 * tau = (0.02, 0, 0) N m shifts U by (6, -0.02 / l, ...) and the pitch feed-forward by
 * -F_x / (M g) (x'' = g theta has to cancel F_x / M); off, or with a NaN / huge estimate
 * (status bit), the command is the one without an estimate. */
static void disturbance_feed_forward(void)
{
    static osa_lqr_controller c;
    const osa_real pos[3] = { 0.0, 0.0, 1.0 };
    const osa_real bad[2] = { (osa_real)NAN, (osa_real)1e9 };
    osa_measurement m;
    osa_setpoint sp;
    osa_output base, ff, out;
    unsigned st;
    int k, j, flag;
    memset(&m, 0, sizeof m);
    memset(&sp, 0, sizeof sp);
    for (k = 0; k < 3; k++) m.pos[k] = sp.pos[k] = pos[k];
    for (flag = 0; flag < 2; flag++) {
        osa_lqr_params_default(&p);
        p.U_max[0] = (osa_real)20.0;
        p.disturbance_ff = flag;
        m.force_ext[0] = m.force_ext[2] = m.torque_ext[0] = 0;
        start(&c, pos);
        osa_lqr_update(&c, &m, &sp, (osa_real)0.01, &base);
        m.force_ext[0] = (osa_real)0.6;
        m.force_ext[2] = (osa_real)-6.0;
        m.torque_ext[0] = (osa_real)0.02;
        start(&c, pos);
        st = osa_lqr_update(&c, &m, &sp, (osa_real)0.01, &ff);
        CHECK(st == 0, "status %x", st);
        if (!flag) {
            for (k = 0; k < 4; k++) CHECK(ff.U[k] == base.U[k], "flag off: U%d moved", k + 1);
            continue;
        }
        CHECK_NEAR(ff.U[0] - base.U[0], 6.0, 1e-4, "thrust feed-forward");
        CHECK_NEAR(ff.U[1] - base.U[1], -0.02 / (double)p.model.arm_length, 1e-5,
                   "roll feed-forward");
        CHECK_NEAR(ff.ref_euler[1] - base.ref_euler[1],
                   -0.6 / (double)(p.model.mass * p.model.gravity), 1e-6, "pitch feed-forward");
        for (j = 0; j < 2; j++) {
            m.force_ext[2] = bad[j];
            start(&c, pos);
            m.force_ext[0] = m.torque_ext[0] = 0;
            st = osa_lqr_update(&c, &m, &sp, (osa_real)0.01, &out);
            CHECK(st & OSA_STATUS_DISTURBANCE_IGNORED, "bad estimate %g: status %x", (double)bad[j],
                  st);
            for (k = 0; k < 4; k++) CHECK(out.U[k] == base.U[k], "bad estimate: U%d", k + 1);
        }
    }
}

static const check_case cases[] = {
    CASE(defaults_are_the_gains_file),        CASE(one_tick_by_hand),
    CASE(anti_windup_holds_the_integral),     CASE(hover_settles_in_both_plants),
    CASE(fuzzed_inputs_give_finite_in_box_U), CASE(bad_params_give_the_safe_command),
    CASE(disturbance_feed_forward),           CASE(tilt_limit),
};

int main(void) { return check_run("test_baseline_lqr", cases, CHECK_NCASES(cases)); }
