/* The mixer against physics, for any planar rotor table: each U component
 * produced by speeding one rotor must equal r x F and the spin's reaction
 * (model.md §1), and the mixer and its inverse must round-trip. Layouts: the
 * paper's plus, the X of the Crazyflie (also against the firmware's
 * published force-torque power distribution), and an asymmetric, rotated
 * one. The one vehicle validator rejects degenerate tables. */
#include "check.h"
#include "osampc/mixer.h"

#ifdef OSA_SINGLE
#define TOL_ROUND 1e-4
#define TOL_FORCE 1e-4 /* [N], on rotor forces of a few N */
#else
#define TOL_ROUND 1e-12
#define TOL_FORCE 1e-12
#endif

static unsigned long long seed = 12345;

static double uniform_pm1(void)
{
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* U = A w against r x F rotor by rotor, and U -> w -> U. */
static void check_physics(const osa_vehicle *v, const char *layout)
{
    osa_mixer mx;
    int i, j, trial;
    osa_mixer_init(&mx, v);
    for (i = 0; i < 4; i++) {
        /* One rotor at w^2 = 1e5, the others off. */
        osa_real w_sq[4] = { 0, 0, 0, 0 }, U[4];
        double r[3], F[3], tau[3], f;
        w_sq[i] = OSA_R(1e5);
        osa_mixer_forward(&mx, w_sq, U);
        f = (double)v->thrust_factor * 1e5;
        r[0] = (double)v->rotor[i].x;
        r[1] = (double)v->rotor[i].y;
        r[2] = 0.0;
        F[0] = F[1] = 0.0;
        F[2] = f;
        cross(r, F, tau);
        CHECK_NEAR(U[0], f, 1e-6 * f, layout);
        CHECK_NEAR((double)v->arm_length * (double)U[1], tau[0], 1e-6 * f,
                   layout); /* l U2 = (r x F)_x */
        CHECK_NEAR((double)v->arm_length * (double)U[2], tau[1], 1e-6 * f,
                   layout); /* l U3 = (r x F)_y */
        /* A CCW rotor (angular velocity +z) drags the airframe the other way. */
        CHECK_NEAR(U[3], -(double)v->rotor[i].spin * (double)v->drag_factor * 1e5, 1e-9, layout);
    }
    /* Round trip U -> w^2 -> U, relative to the size of each component. */
    for (trial = 0; trial < 1000; trial++) {
        osa_real U[4], w_sq[4], U2[4];
        double scale[4] = { 15.0, 3.0, 3.0, 0.15 };
        for (j = 0; j < 4; j++) U[j] = (osa_real)(scale[j] * uniform_pm1());
        osa_mixer_inverse(&mx, U, w_sq);
        osa_mixer_forward(&mx, w_sq, U2);
        for (j = 0; j < 4; j++)
            CHECK(fabs((double)U2[j] - (double)U[j]) <= TOL_ROUND * scale[j],
                  "%s round trip U%d: %.17g vs %.17g", layout, j + 1, (double)U2[j], (double)U[j]);
    }
    CHECK(osa_vehicle_check(v) == OSA_VEHICLE_OK, "%s: valid table rejected (%d)", layout,
          (int)osa_vehicle_check(v));
}

static void test_plus(void)
{
    osa_vehicle v;
    osa_mixer mx;
    const osa_rotor *table;
    osa_vehicle_default(&v);
    table = v.rotor;
    /* Positions of model.md §1: 1 front (+x), 2 right (-y), 3 back (-x), 4 left (+y) at l;
     * 1 and 3 counter-clockwise. */
    CHECK(table[0].x > 0 && table[1].y < 0 && table[2].x < 0 && table[3].y > 0, "rotor positions");
    CHECK(table[0].spin == 1 && table[1].spin == -1 && table[2].spin == 1 && table[3].spin == -1,
          "spins");
    CHECK(table[0].x == v.arm_length && table[0].y == 0 && table[1].x == 0 &&
              table[1].y == -v.arm_length,
          "plus hubs at l");
    check_physics(&v, "plus");
    osa_mixer_init(&mx, &v);
    /* The explicit rows of model.md §1 (eq. 3, with the paper's row 3 sign fixed). */
    {
        osa_real w_sq[4] = { OSA_R(1.0e5), OSA_R(2.0e5), OSA_R(3.0e5), OSA_R(4.0e5) }, U[4];
        osa_real a = v.thrust_factor, b = v.drag_factor;
        osa_mixer_forward(&mx, w_sq, U);
        CHECK_NEAR(U[1], a * (w_sq[3] - w_sq[1]), 1e-6, "U2 = a(w4^2 - w2^2)");
        CHECK_NEAR(U[2], a * (w_sq[2] - w_sq[0]), 1e-6, "U3 = a(w3^2 - w1^2)");
        CHECK_NEAR(U[3], b * (-w_sq[0] + w_sq[1] - w_sq[2] + w_sq[3]), 1e-8, "U4");
    }
    /* Omega_r = w1 - w2 + w3 - w4. */
    {
        osa_real om[4] = { 100, 200, 300, 450 };
        CHECK_NEAR(osa_mixer_net_rotor_speed(v.rotor, om), 100 - 200 + 300 - 450, 1e-9, "Omega_r");
    }
}

/* The X layout as the Crazyflie: M1 front-right, M2 back-right, M3
 * back-left, M4 front-left at 45 deg, M1 and M3 counter-clockwise. Its
 * firmware (bitcraze/crazyflie-firmware, power_distribution_quadrotor.c,
 * force-torque mode) distributes thrust T and torques tau per motor as
 *   f_i = T/4 + s_roll,i tau_x / (4 a) + s_pitch,i tau_y / (4 a) + s_yaw,i tau_z / (4 k)
 * with a = l / sqrt(2), k = beta / alpha and signs (roll, pitch, yaw)
 *   M1 (-, -, -), M2 (-, +, +), M3 (+, +, -), M4 (+, -, +).
 * Our inverse with tau = (l U2, l U3, U4) must give the same forces. */
static void test_x(void)
{
    static const double s_roll[4] = { -1, -1, 1, 1 }, s_pitch[4] = { -1, 1, 1, -1 },
                        s_yaw[4] = { -1, 1, -1, 1 };
    osa_vehicle v;
    osa_mixer mx;
    int i, j, trial;
    double l, a, k;
    osa_vehicle_default(&v);
    osa_rotor_layout(OSA_LAYOUT_X, v.arm_length, v.rotor);
    l = (double)v.arm_length;
    CHECK(v.rotor[0].x > 0 && v.rotor[0].y < 0 && v.rotor[1].x < 0 && v.rotor[1].y < 0 &&
              v.rotor[2].x < 0 && v.rotor[2].y > 0 && v.rotor[3].x > 0 && v.rotor[3].y > 0,
          "X order: front-right, back-right, back-left, front-left");
    for (i = 0; i < 4; i++) {
        double rx = (double)v.rotor[i].x, ry = (double)v.rotor[i].y;
        CHECK_NEAR(sqrt(rx * rx + ry * ry), l, 1e-6 * l, "X hub at l");
        CHECK_NEAR(fabs(rx), fabs(ry), 1e-6 * l, "X hub at 45 deg");
        CHECK(v.rotor[i].spin == (i % 2 == 0 ? 1 : -1), "X spins: M1, M3 CCW");
    }
    check_physics(&v, "x");
    osa_mixer_init(&mx, &v);
    a = l / sqrt(2.0);
    k = (double)v.drag_factor / (double)v.thrust_factor;
    for (trial = 0; trial < 200; trial++) {
        osa_real U[4], w_sq[4];
        double scale[4] = { 15.0, 3.0, 3.0, 0.15 }, tau[3];
        for (j = 0; j < 4; j++) U[j] = (osa_real)(scale[j] * uniform_pm1());
        U[0] = (osa_real)(fabs((double)U[0]));
        tau[0] = l * (double)U[1];
        tau[1] = l * (double)U[2];
        tau[2] = (double)U[3];
        osa_mixer_inverse(&mx, U, w_sq);
        for (i = 0; i < 4; i++) {
            double f_cf = (double)U[0] / 4 + s_roll[i] * tau[0] / (4 * a) +
                          s_pitch[i] * tau[1] / (4 * a) + s_yaw[i] * tau[2] / (4 * k);
            CHECK_NEAR((double)v.thrust_factor * (double)w_sq[i], f_cf, TOL_FORCE,
                       "X inverse = Crazyflie power distribution");
        }
    }
}

/* Any planar layout: unequal arms, turned by 17 deg, hubs off the centre's
 * symmetry lines, one spin order; and the validator on degenerate tables. */
static void test_asymmetric_and_degenerate(void)
{
    static const double ang_deg[4] = { 17.0, -71.0, 200.0, 115.0 },
                        radius[4] = { 0.20, 0.27, 0.18, 0.31 };
    osa_vehicle v, bad;
    int i;
    osa_vehicle_default(&v);
    for (i = 0; i < 4; i++) {
        double t = ang_deg[i] * 3.14159265358979323846 / 180.0;
        v.rotor[i].x = (osa_real)(radius[i] * cos(t));
        v.rotor[i].y = (osa_real)(radius[i] * sin(t));
    }
    check_physics(&v, "asymmetric");

    bad = v; /* all four spinning the same way: no yaw authority */
    for (i = 0; i < 4; i++) bad.rotor[i].spin = 1;
    CHECK(osa_vehicle_check(&bad) == OSA_VEHICLE_E_MIXER, "equal spins accepted");
    bad = v; /* all hubs on the body x axis: no roll authority */
    for (i = 0; i < 4; i++) bad.rotor[i].y = OSA_R(0.0);
    CHECK(osa_vehicle_check(&bad) == OSA_VEHICLE_E_MIXER, "collinear hubs accepted");
    bad = v; /* two rotors in one place, spinning the same way: identical columns */
    bad.rotor[1] = bad.rotor[3];
    CHECK(osa_vehicle_check(&bad) == OSA_VEHICLE_E_MIXER, "coincident hubs accepted");
    bad = v;
    bad.rotor[2].x = (osa_real)NAN;
    CHECK(osa_vehicle_check(&bad) == OSA_VEHICLE_E_ROTOR, "NaN hub accepted");
    bad = v;
    bad.rotor[0].spin = 0;
    CHECK(osa_vehicle_check(&bad) == OSA_VEHICLE_E_ROTOR, "spin 0 accepted");
    bad = v;
    bad.mass = OSA_R(0.0);
    CHECK(osa_vehicle_check(&bad) == OSA_VEHICLE_E_MASS, "mass 0 accepted");
    bad = v;
    bad.gravity = OSA_R(-1.0);
    CHECK(osa_vehicle_check(&bad) == OSA_VEHICLE_E_GRAVITY, "negative g accepted");
}

static const check_case cases[] = {
    CASE(test_plus),
    CASE(test_x),
    CASE(test_asymmetric_and_degenerate),
};

int main(void) { return check_run("test_core_mixer", cases, CHECK_NCASES(cases)); }
