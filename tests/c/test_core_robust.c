/* Whatever the controller is fed (NaN, Inf, huge values, angles at +-90 deg,
 * random weights and bounds), it returns a finite U inside its bounds and
 * rotor speeds inside their limits, and writes every field of its output. */
#include <stddef.h>
#include <string.h>
#include "check.h"
#include "osampc/osa.h"

/* An osa_output's bytes up to its last field (the padding after status is nobody's). */
#define OUTPUT_BYTES (offsetof(osa_output, status) + sizeof(unsigned))

#define OUTPUT_UNWRITTEN 0xFFFFFFFFu

/* osa_update(c, m, sp, 0.01, out), and whether it wrote every field of out: a copy of the
 * controller ticked into an output filled with other bytes must give the same bytes.
 * Returns the status, or OUTPUT_UNWRITTEN. */
static unsigned update_writing_all(osa_controller *c, const osa_measurement *m,
                                   const osa_setpoint *sp, osa_output *out)
{
    osa_controller twin;
    osa_output twin_out;
    unsigned st;
    memcpy(&twin, c, sizeof twin);
    memset(out, 0xA5, sizeof *out);
    memset(&twin_out, 0x5A, sizeof twin_out);
    st = osa_update(c, m, sp, OSA_R(0.01), out);
    osa_update(&twin, m, sp, OSA_R(0.01), &twin_out);
    return memcmp(out, &twin_out, OUTPUT_BYTES) == 0 ? st : OUTPUT_UNWRITTEN;
}

static unsigned long long rng_state = 0x9E3779B97F4A7C15ULL;

static double uniform(void)
{
    rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

/* A nasty real: mostly ordinary, sometimes huge, infinite, NaN or at +-pi/2. */
static osa_real nasty(double typical)
{
    double u = uniform();
    if (u < 0.05) return (osa_real)NAN;
    if (u < 0.08) return (osa_real)INFINITY;
    if (u < 0.11) return (osa_real)-INFINITY;
    if (u < 0.16) return (osa_real)((uniform() - 0.5) * 2e30);
    if (u < 0.21) return (osa_real)(uniform() < 0.5 ? 1.5707963267948966 : -1.5707963267948966);
    if (u < 0.25) return OSA_R(0.0);
    return (osa_real)((uniform() - 0.5) * 2.0 * typical);
}

static osa_real ordinary(double lo, double hi) { return (osa_real)(lo + (hi - lo) * uniform()); }

static void random_params_and_inputs(void)
{
    int trial, i, tick;
    long nonfinite_flagged = 0, calls = 0;
    for (trial = 0; trial < 4000; trial++) {
        osa_params p;
        osa_controller c;
        osa_params_default(&p);
        /* Random but valid weights, horizons, bounds, constraint mode. */
        for (i = 0; i < 4; i++) {
            p.h[i] = ordinary(0.01, 2.0);
            p.R[i][i] = ordinary(1e-6, 1.0);
        }
        for (i = 0; i < 5; i++) p.Qbar[i][i] = ordinary(0.0, 1e3);
        if (trial % 3 == 0) { /* coupled weights */
            p.R[0][1] = p.R[1][0] = (osa_real)(0.3 * sqrt((double)(p.R[0][0] * p.R[1][1])));
            p.Qbar[1][2] = p.Qbar[2][1] =
                (osa_real)(0.5 * sqrt((double)(p.Qbar[1][1] * p.Qbar[2][2])));
        }
        p.integral = trial % 2;
        p.anti_windup = (trial / 2) % 2;
        p.constraints = (trial % 4 == 3) ? OSA_CONSTRAINTS_ROTOR : OSA_CONSTRAINTS_BOX;
        p.U_max[0] = ordinary(5.0, 20.0);
        p.omega_max = ordinary(200.0, 500.0);
        osa_init(&c, &p);
        CHECK(c.params_bad == 0, "random params should be valid (trial %d, group %u)", trial,
              c.params_bad);
        for (tick = 0; tick < 50; tick++) {
            osa_measurement m;
            osa_setpoint sp;
            osa_output out;
            unsigned st;
            int bad_input = 0;
            for (i = 0; i < 3; i++) {
                int wild = tick % 3 == 0; /* one tick in three gets nasty values */
                m.pos[i] = wild ? nasty(10.0) : ordinary(-10.0, 10.0);
                m.vel[i] = wild ? nasty(5.0) : ordinary(-5.0, 5.0);
                m.euler[i] = wild ? nasty(3.2) : ordinary(-1.5707963, 1.5707963);
                m.euler_rate[i] = wild ? nasty(10.0) : ordinary(-10.0, 10.0);
                sp.pos[i] = (tick % 7 == 0) ? nasty(10.0) : ordinary(-5.0, 5.0);
                bad_input |= !isfinite((double)m.pos[i]) || !isfinite((double)m.vel[i]) ||
                             !isfinite((double)m.euler[i]) || !isfinite((double)m.euler_rate[i]) ||
                             !isfinite((double)sp.pos[i]);
            }
            sp.yaw = ordinary(-3.0, 3.0);
            st = update_writing_all(&c, &m, &sp, &out);
            CHECK(st != OUTPUT_UNWRITTEN, "a field of the output unwritten (trial %d tick %d)",
                  trial, tick);
            calls++;
            if (bad_input) {
                CHECK(st & OSA_STATUS_NONFINITE_INPUT, "non-finite input must be flagged");
                nonfinite_flagged++;
            }
            for (i = 0; i < 4; i++) {
                CHECK(isfinite((double)out.U[i]), "U%d finite (trial %d tick %d, status %x)", i + 1,
                      trial, tick, st);
                if (p.constraints == OSA_CONSTRAINTS_BOX)
                    CHECK(out.U[i] >= p.U_min[i] && out.U[i] <= p.U_max[i], "U%d = %g in [%g, %g]",
                          i + 1, (double)out.U[i], (double)p.U_min[i], (double)p.U_max[i]);
                CHECK(isfinite((double)out.omega[i]) && out.omega[i] >= p.omega_min &&
                          out.omega[i] <= p.omega_max * OSA_R(1.000001),
                      "omega%d = %g in limits", i + 1, (double)out.omega[i]);
            }
            if (p.constraints == OSA_CONSTRAINTS_ROTOR) { /* U = A w with w in the rotor box */
                osa_real w_sq[4], lo = p.omega_min * p.omega_min, hi = p.omega_max * p.omega_max;
                osa_mixer_inverse(&c.mixer, out.U, w_sq);
                for (i = 0; i < 4; i++)
                    CHECK(w_sq[i] >= lo - OSA_R(1e-5) * hi && w_sq[i] <= hi * OSA_R(1.00001),
                          "rotor mode: w%d = %g in [%g, %g] (status %x)", i + 1, (double)w_sq[i],
                          (double)lo, (double)hi, st);
                CHECK(!(st & OSA_STATUS_ROTOR_LIMITED),
                      "rotor mode never needs speeds out of limits");
            }
            CHECK(isfinite((double)out.e_z0), "integral finite");
            CHECK(isfinite((double)out.ref_euler[0]) && isfinite((double)out.ref_euler[1]),
                  "attitude refs finite");
        }
    }
    printf("%ld calls, %ld with non-finite input\n", calls, nonfinite_flagged);
}

/* Invalid parameters: still a finite, in-box command, and a status saying so. */
static void invalid_params(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 },
                          { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } };
    osa_setpoint sp = { { 0, 0, 1 }, 0 };
    osa_output out;
    unsigned st;
    int i;
    osa_params_default(&p);
    p.model.mass = (osa_real)NAN;
    CHECK(osa_params_check(&p) == 1, "NaN mass is group 1");
    osa_init(&c, &p);
    st = update_writing_all(&c, &m, &sp, &out);
    CHECK(st != OUTPUT_UNWRITTEN, "a field of the output unwritten with bad params");
    CHECK(st & OSA_STATUS_BAD_PARAMS, "bad params flagged");
    for (i = 0; i < 4; i++) CHECK(isfinite((double)out.U[i]), "U finite with bad params");
}

/* A rotor table with no yaw authority (all four CCW): the one vehicle validator
 * rejects it as group 1, and the controller still commands something finite. */
static void singular_rotor_table(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 },
                          { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } };
    osa_setpoint sp = { { 0, 0, 1 }, 0 };
    osa_output out;
    unsigned st;
    int i;
    osa_params_default(&p);
    for (i = 0; i < 4; i++) p.model.rotor[i].spin = 1;
    CHECK(osa_params_check(&p) == 1, "singular rotor table is group 1");
    osa_init(&c, &p);
    st = update_writing_all(&c, &m, &sp, &out);
    CHECK(st != OUTPUT_UNWRITTEN, "a field of the output unwritten with a bad table");
    CHECK(st & OSA_STATUS_BAD_PARAMS, "bad table flagged");
    for (i = 0; i < 4; i++) CHECK(isfinite((double)out.U[i]), "U finite with a bad table");
}

static const check_case cases[] = {
    CASE(random_params_and_inputs),
    CASE(invalid_params),
    CASE(singular_rotor_table),
};

int main(void) { return check_run("test_core_robust", cases, CHECK_NCASES(cases)); }
