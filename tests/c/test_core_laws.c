/* One controller tick against the closed forms of model.md §2: law 2a (eq. 8),
 * law 2b (eq. 19), the position law (eq. 17 with the h^2/2 fixed), the
 * saturation of §2e, and the reference filter's analytic step response. */
#include <string.h>
#include "check.h"
#include "osampc/osa.h"

#ifdef OSA_SINGLE
#define REL 1e-5
#else
#define REL 1e-12
#endif

static void wide_bounds(osa_params *p)
{
    int i;
    for (i = 0; i < 4; i++) {
        p->U_min[i] = OSA_R(-1e6);
        p->U_max[i] = OSA_R(1e6);
    }
}

static const double M = 0.65, g = 9.81, z_ref = 2.0;

/* Law 2a (Qbar on e_z, no integral), box wide open. */
static void law_2a_params(osa_params *p)
{
    osa_params_default(p);
    wide_bounds(p);
    p->integral = 0;
    p->Qbar[0][0] = 0;
    p->Qbar[1][1] = OSA_R(1e2);
}

static void law_2a_altitude_and_roll(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    law_2a_params(&p);
    osa_init(&c, &p);
    {
        osa_real pos0[3] = { 1.0, -1.0, (osa_real)z_ref };
        osa_reset(&c, pos0, 0);
    }
    m.pos[0] = 1.0;
    m.pos[1] = -1.0;
    m.pos[2] = OSA_R(1.7);
    m.vel[0] = 0;
    m.vel[1] = 0;
    m.vel[2] = OSA_R(0.4);
    m.euler[0] = OSA_R(0.02);
    m.euler[1] = OSA_R(-0.03);
    m.euler[2] = 0;
    m.euler_rate[0] = OSA_R(0.5);
    m.euler_rate[1] = 0;
    m.euler_rate[2] = 0;
    sp.pos[0] = 1.0;
    sp.pos[1] = -1.0;
    sp.pos[2] = (osa_real)z_ref;
    sp.yaw = 0;
    osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    {
        double h = 0.5, q = 1e2, r = 1e-2, cc = cos(0.02) * cos(-0.03), G = cc / M;
        double e = 1.7 - z_ref, de = 0.4;
        double U1 = -(h * h / 2) * G * q * (e + h * de + h * h / 2 * (-g)) /
                    (h * h * h * h / 4 * G * G * q + r);
        CHECK_NEAR(out.U[0], U1, REL * fabs(U1), "law 2a thrust (eq. 8)");
    }
    {
        /* e_p = 0 so phi_ref = 0; Omega_r = 0 after reset (equal rotor speeds). */
        double h = 0.1, q = 1e2, r = 1e-2, G = 0.23 / 7.5e-3;
        double e = 0.02, de = 0.5, f = 0.0;
        double U2 = -(h * h / 2) * G * q * (e + h * de + h * h / 2 * f) /
                    (h * h * h * h / 4 * G * G * q + r);
        CHECK_NEAR(out.ref_euler[0], 0.0, 1e-12, "phi_ref = 0 at the position reference");
        CHECK_NEAR(out.U[1], U2, REL * fabs(U2), "law 2a roll (eq. 8)");
    }
}

/* Law 2b, altitude with integral action (eq. 19), first tick e_z0 = 0. */
static void law_2b_altitude_with_integral(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    osa_params_default(&p);
    wide_bounds(&p);
    osa_init(&c, &p);
    {
        osa_real pos0[3] = { 0, 0, (osa_real)z_ref };
        osa_reset(&c, pos0, 0);
    }
    m.pos[0] = 0;
    m.pos[1] = 0;
    m.pos[2] = OSA_R(1.7);
    m.vel[0] = 0;
    m.vel[1] = 0;
    m.vel[2] = OSA_R(0.4);
    m.euler[0] = OSA_R(0.02);
    m.euler[1] = OSA_R(-0.03);
    m.euler[2] = 0;
    m.euler_rate[0] = 0;
    m.euler_rate[1] = 0;
    m.euler_rate[2] = 0;
    sp.pos[0] = 0;
    sp.pos[1] = 0;
    sp.pos[2] = (osa_real)z_ref;
    sp.yaw = 0;
    osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    {
        double h = 0.5, q = 1e2, r = 1e-2, cc = cos(0.02) * cos(-0.03);
        double e = 1.7 - z_ref, de = 0.4;
        double F = -(6 * h * h * h * q * cc * M) / (q * pow(h, 6) * cc * cc + 36 * M * M * r) *
                   (0.0 + h * e + h * h / 2 * de + h * h * h / 6 * (-g));
        CHECK_NEAR(out.U[0], F, REL * fabs(F), "law 2b thrust (eq. 19)");
        CHECK_NEAR(out.e_z0, e * 0.01, 1e-7, "integral advanced by e_z dt");
    }
}

/* The position-law cases: law 2a at psi = 0.4, one tick 0.3 m / -0.2 m off
 * the reference. */
static void position_first_tick(osa_controller *c, osa_measurement *m, osa_setpoint *sp,
                                osa_output *out)
{
    osa_params p;
    law_2a_params(&p);
    osa_init(c, &p);
    {
        osa_real pos0[3] = { 0, 0, (osa_real)z_ref };
        osa_reset(c, pos0, OSA_R(0.4));
    }
    m->pos[0] = OSA_R(0.3);
    m->pos[1] = OSA_R(-0.2);
    m->pos[2] = (osa_real)z_ref;
    m->vel[0] = OSA_R(0.1);
    m->vel[1] = OSA_R(0.05);
    m->vel[2] = 0;
    m->euler[0] = 0;
    m->euler[1] = 0;
    m->euler[2] = OSA_R(0.4);
    m->euler_rate[0] = 0;
    m->euler_rate[1] = 0;
    m->euler_rate[2] = 0;
    sp->pos[0] = 0;
    sp->pos[1] = 0;
    sp->pos[2] = (osa_real)z_ref;
    sp->yaw = OSA_R(0.4);
    osa_update(c, m, sp, OSA_R(0.01), out);
}

/* Position law (model.md §2c), psi != 0. */
static void position_law_with_yaw(void)
{
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    position_first_tick(&c, &m, &sp, &out);
    {
        double F = (double)out.U[0], hp = 1.0, q = 1e2, r = 1e-2, b = hp * hp / 2 * F / M;
        double cps = cos(0.4), sps = sin(0.4);
        double c0 = 0.3 + hp * 0.1, c1 = -0.2 + hp * 0.05;
        /* Upsilon is symmetric and orthogonal: (b^2 q Y'Y + r)^-1 = 1/(b^2 q + r). */
        double k = -b * q / (b * b * q + r);
        double V0 = k * (cps * c0 + sps * c1), V1 = k * (sps * c0 - cps * c1);
        double smax = sin(0.6108652381980153), n = sqrt(V0 * V0 + V1 * V1);
        if (n > smax) {
            V0 *= smax / n;
            V1 *= smax / n;
        }
        CHECK_NEAR(out.ref_euler[1], asin(V0), REL * 10, "theta_ref = asin(V1) (eq. 17)");
        CHECK_NEAR(out.ref_euler[0], asin(V1), REL * 10, "phi_ref = asin(V2) (eq. 17)");
        CHECK(n < smax && !(out.status & OSA_STATUS_TILT_LIMITED),
              "0.3 m off is within the tilt limit");
    }
}

/* The tick after: 5 m off asks for far more than 35 deg: limited, direction kept. */
static void tilt_limit_keeps_direction(void)
{
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    position_first_tick(&c, &m, &sp, &out);
    m.pos[0] = OSA_R(5.0);
    m.pos[1] = OSA_R(-5.0);
    m.vel[0] = m.vel[1] = 0;
    osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    {
        double s0 = sin((double)out.ref_euler[1]), s1 = sin((double)out.ref_euler[0]);
        CHECK(out.status & OSA_STATUS_TILT_LIMITED, "5 m off is tilt-limited");
        CHECK_NEAR(sqrt(s0 * s0 + s1 * s1), sin(0.6108652381980153), 1e-6, "|V| = sin(max_tilt)");
    }
}

/* Altitude first (model.md §2c): 5 m off in x-y, U1_max = 8 N, at three heights below,
 * near and above the reference. The tilt's sine is limited to
 *     s = max(lateral_margin, sqrt(1 - (F_v / U1_max)^2)),  F_v = U_free,1 cos(phi) cos(theta)
 * (level here), if that is below sin(max_tilt); the same ticks without the priority are
 * limited by max_tilt alone. dz: saturated thrust (s = the margin), thrust near the bound
 * (the margin < s < sin(max_tilt)), thrust low (sin(max_tilt)). */
static void altitude_first(void)
{
    const double dz[3] = { -1.0, -0.1, 0.5 }, smax = sin(0.6108652381980153), margin = 0.2;
    int i, prio;
    for (i = 0; i < 3; i++)
        for (prio = 0; prio < 2; prio++) {
            osa_controller c;
            osa_params p;
            osa_measurement m;
            osa_setpoint sp;
            osa_output out;
            osa_real pos0[3] = { 0, 0, (osa_real)z_ref };
            double s0, s1, want, r;
            law_2a_params(&p);
            p.U_max[0] = OSA_R(8.0);
            p.altitude_priority = prio;
            CHECK(osa_params_check(&p) == 0, "valid");
            osa_init(&c, &p);
            osa_reset(&c, pos0, 0);
            memset(&m, 0, sizeof m);
            memset(&sp, 0, sizeof sp);
            m.pos[0] = OSA_R(5.0);
            m.pos[1] = OSA_R(-5.0);
            m.pos[2] = (osa_real)(z_ref + dz[i]);
            sp.pos[2] = (osa_real)z_ref;
            osa_update(&c, &m, &sp, OSA_R(0.01), &out);
            s0 = sin((double)out.ref_euler[1]);
            s1 = sin((double)out.ref_euler[0]);
            r = (double)out.U_free[0] / 8.0;
            want = r >= 1.0 ? 0.0 : sqrt(1.0 - r * r);
            want = want > margin ? want : margin;
            want = !prio || want > smax ? smax : want;
            CHECK(i != 0 || r >= 1.0, "dz %g: U_free %g below the bound", dz[i],
                  (double)out.U_free[0]);
            CHECK(i != 1 || (want > margin && want < smax) || !prio, "dz %g: s %g not between",
                  dz[i], want);
            CHECK(i != 2 || want == smax, "dz %g: s %g below sin(max_tilt)", dz[i], want);
            CHECK(out.status & OSA_STATUS_TILT_LIMITED, "dz %g, priority %d: not limited", dz[i],
                  prio);
            CHECK(fabs(sqrt(s0 * s0 + s1 * s1) - want) < REL * 10,
                  "dz %g, priority %d: |V| %.12g, want %.12g", dz[i], prio, sqrt(s0 * s0 + s1 * s1),
                  want);
            CHECK(fabs(s0 - s1) < REL * fabs(s0), "dz %g: direction kept", dz[i]);
        }
    {
        osa_params p;
        const osa_real margins[3] = { OSA_R(-0.1), OSA_R(1.1), (osa_real)NAN };
        for (i = 0; i < 3; i++) {
            osa_params_default(&p);
            p.lateral_margin = margins[i];
            CHECK(osa_params_check(&p) == OSA_PARAMS_BAD_MAX_TILT, "margin %g accepted",
                  (double)margins[i]);
        }
        osa_params_default(&p);
        p.altitude_priority = 2;
        CHECK(osa_params_check(&p) == OSA_PARAMS_BAD_MAX_TILT, "altitude_priority 2 accepted");
    }
}

/* Box constraint: diagonal weights => clipping, flagged. */
static void box_clips_and_flags(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    osa_params_default(&p);
    osa_init(&c, &p);
    {
        osa_real pos0[3] = { 0, 0, 0 };
        osa_reset(&c, pos0, 0);
    }
    m.pos[0] = 0;
    m.pos[1] = 0;
    m.pos[2] = OSA_R(-5.0);
    m.vel[0] = m.vel[1] = m.vel[2] = 0;
    m.euler[0] = OSA_R(0.6);
    m.euler[1] = 0;
    m.euler[2] = 0;
    m.euler_rate[0] = 0;
    m.euler_rate[1] = 0;
    m.euler_rate[2] = 0;
    sp.pos[0] = sp.pos[1] = sp.pos[2] = 0;
    sp.yaw = 0;
    osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    CHECK(out.U_free[0] > 12 && out.U[0] == OSA_R(12.0), "U1 clipped to 12 N");
    CHECK(out.U_free[1] < -3 && out.U[1] == OSA_R(-3.0), "U2 clipped to -3 N");
    CHECK((out.status & OSA_STATUS_SAT_U1) && (out.status & OSA_STATUS_SAT_U2),
          "saturation flagged");
    CHECK(out.status & OSA_STATUS_INTEGRAL_HELD,
          "anti-windup holds e_z0 below the reference at U1_max");
    CHECK(out.e_z0 == 0, "integral not advanced");
}

/* Reference filter: zeta = 1 step response 1 - (1 + w t) e^(-w t). */
static void reference_filter_step_response(void)
{
    osa_ref_filter f;
    int k;
    double w = 2.0, t;
    osa_ref_filter_init(&f, 1, (osa_real)w, 0);
    for (k = 0; k < 300; k++) osa_ref_filter_step(&f, 1, OSA_R(0.01));
    t = 3.0;
    CHECK_NEAR(f.value, 1 - (1 + w * t) * exp(-w * t), 1e-8 + REL, "filter value");
    CHECK_NEAR(f.rate, w * w * t * exp(-w * t), 1e-8 + REL, "filter rate");
}

static const check_case cases[] = {
    CASE(law_2a_altitude_and_roll),
    CASE(law_2b_altitude_with_integral),
    CASE(position_law_with_yaw),
    CASE(tilt_limit_keeps_direction),
    CASE(altitude_first),
    CASE(box_clips_and_flags),
    CASE(reference_filter_step_response),
};

int main(void) { return check_run("test_core_laws", cases, CHECK_NCASES(cases)); }
