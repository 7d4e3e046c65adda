/* The mixer against physics: each U component produced by speeding one
 * rotor must equal r x F and the spin table's reaction (SPEC §1), and the
 * mixer and its inverse must round-trip. */
#include "check.h"
#include "osampc/mixer.h"

#ifdef OSA_SINGLE
#define TOL_ROUND 1e-4
#else
#define TOL_ROUND 1e-12
#endif

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* The default vehicle, its mixer and the rotor table. */
static void os4_mixer(osa_vehicle *v, osa_mixer *mx)
{
    osa_vehicle_default(v);
    osa_mixer_init(mx, v);
}

static void rotor_table_layout(void)
{
    const osa_rotor *table = osa_rotor_table();
    /* Positions of SPEC §1: 1 front (+x), 2 right (-y), 3 back (-x), 4 left (+y);
     * 1 and 3 counter-clockwise. */
    CHECK(table[0].x > 0 && table[1].y < 0 && table[2].x < 0 && table[3].y > 0, "rotor positions");
    CHECK(table[0].spin == 1 && table[1].spin == -1 && table[2].spin == 1 && table[3].spin == -1, "spins");
}

static void one_rotor_gives_r_cross_F(void)
{
    osa_vehicle v;
    osa_mixer mx;
    const osa_rotor *table = osa_rotor_table();
    int i;
    os4_mixer(&v, &mx);
    for (i = 0; i < 4; i++) {
        /* One rotor at w^2 = 1e5, the others off. */
        osa_real w_sq[4] = { 0, 0, 0, 0 }, U[4];
        double r[3], F[3], tau[3], f;
        w_sq[i] = OSA_R(1e5);
        osa_mixer_forward(&mx, w_sq, U);
        f = (double)v.thrust_factor * 1e5;
        r[0] = (double)table[i].x * (double)v.arm_length;
        r[1] = (double)table[i].y * (double)v.arm_length;
        r[2] = 0.0;
        F[0] = F[1] = 0.0;
        F[2] = f;
        cross(r, F, tau);
        CHECK_NEAR(U[0], f, 1e-6 * f, "U1 = thrust");
        CHECK_NEAR((double)v.arm_length * (double)U[1], tau[0], 1e-6 * f, "l U2 = (r x F)_x");
        CHECK_NEAR((double)v.arm_length * (double)U[2], tau[1], 1e-6 * f, "l U3 = (r x F)_y");
        /* A CCW rotor (angular velocity +z) drags the airframe the other way. */
        CHECK_NEAR(U[3], -(double)table[i].spin * (double)v.drag_factor * 1e5, 1e-9, "U4 = yaw reaction");
    }
}

static void explicit_rows_of_eq3(void)
{
    osa_vehicle v;
    osa_mixer mx;
    os4_mixer(&v, &mx);
    /* The explicit rows of SPEC §1 (eq. 3, with the paper's row 3 sign fixed). */
    {
        osa_real w_sq[4] = { OSA_R(1.0e5), OSA_R(2.0e5), OSA_R(3.0e5), OSA_R(4.0e5) }, U[4];
        osa_real a = v.thrust_factor, b = v.drag_factor;
        osa_mixer_forward(&mx, w_sq, U);
        CHECK_NEAR(U[1], a * (w_sq[3] - w_sq[1]), 1e-6, "U2 = a(w4^2 - w2^2)");
        CHECK_NEAR(U[2], a * (w_sq[2] - w_sq[0]), 1e-6, "U3 = a(w3^2 - w1^2)");
        CHECK_NEAR(U[3], b * (-w_sq[0] + w_sq[1] - w_sq[2] + w_sq[3]), 1e-8, "U4");
    }
}

static void net_rotor_speed(void)
{
    /* Omega_r = w1 - w2 + w3 - w4. */
    {
        osa_real om[4] = { 100, 200, 300, 450 };
        CHECK_NEAR(osa_mixer_net_rotor_speed(om), 100 - 200 + 300 - 450, 1e-9, "Omega_r");
    }
}

static void inverse_round_trip(void)
{
    osa_vehicle v;
    osa_mixer mx;
    int j, trial;
    unsigned long long seed = 12345;
    os4_mixer(&v, &mx);
    /* Round trip U -> w^2 -> U, relative to the size of each component. */
    for (trial = 0; trial < 1000; trial++) {
        osa_real U[4], w_sq[4], U2[4];
        double scale[4] = { 15.0, 3.0, 3.0, 0.15 };
        for (j = 0; j < 4; j++) {
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            U[j] = (osa_real)(scale[j] * ((double)(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0));
        }
        osa_mixer_inverse(&mx, U, w_sq);
        osa_mixer_forward(&mx, w_sq, U2);
        for (j = 0; j < 4; j++)
            CHECK(fabs((double)U2[j] - (double)U[j]) <= TOL_ROUND * scale[j], "round trip U%d: %.17g vs %.17g",
                  j + 1, (double)U2[j], (double)U[j]);
    }
}

static const check_case cases[] = {
    CASE(rotor_table_layout),
    CASE(one_rotor_gives_r_cross_F),
    CASE(explicit_rows_of_eq3),
    CASE(net_rotor_speed),
    CASE(inverse_round_trip),
};

int main(void) { return check_run("test_core_mixer", cases, CHECK_NCASES(cases)); }
