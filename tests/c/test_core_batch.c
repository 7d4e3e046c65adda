/* The batched tick (osa_batch.h) against osa_update: for random controllers (covered or
 * not), measurements, set-points and tick lengths, including non-finite and overflowing
 * inputs, every output and every controller state after osa_update_batch equals, bit for
 * bit, what osa_update gives a copy of the same controllers, tick after tick. */
#include <stddef.h>
#include <string.h>
#include "check.h"
#include "osampc/osa.h"
#include "osampc/osa_batch.h"

static unsigned long long rng_state = 0x2545F4914F6CDD1DULL;

static double uniform(void)
{
    rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

static osa_real between(double lo, double hi) { return (osa_real)(lo + (hi - lo) * uniform()); }

/* Mostly a flight value of size `typical`; rarely NaN, inf, huge (overflows the
 * prediction) or beyond +-pi/2 (upside down). */
static osa_real flight_value(double typical)
{
    const double u = uniform();
    if (u < 0.001) return (osa_real)NAN;
    if (u < 0.0015) return (osa_real)INFINITY;
    if (u < 0.0025) return (osa_real)((uniform() - 0.5) * 1e30);
    if (u < 0.0075) return between(1.6, 3.2);
    return (osa_real)((uniform() - 0.5) * 2.0 * typical);
}

/* Random valid weights of the kinds the batch covers (law 2a or 2b, e_z0-e_z coupling,
 * integral and anti-windup on or off, tight boxes that saturate, pass-through or
 * over-/under-damped reference filters), and now and then one it does not. */
static void random_params(osa_params *p, int kind)
{
    int i;
    osa_params_default(p);
    for (i = 0; i < 4; i++) {
        p->h[i] = between(0.02, 1.5);
        p->R[i][i] = between(1e-4, 0.1);
        p->ref_zeta[i] = uniform() < 0.3 ? OSA_R(1.0) : between(0.3, 2.5);
        p->ref_omega[i] = uniform() < 0.1 ? OSA_R(0.0) : between(0.2, 30.0);
    }
    for (i = 0; i < 5; i++) p->Qbar[i][i] = uniform() < 0.15 ? OSA_R(0.0) : between(1.0, 1e3);
    if (uniform() < 0.5) { /* law 2a: no weight on e_z0 */
        p->Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI] = OSA_R(0.0);
        p->Qbar[OSA_EBAR_Z][OSA_EBAR_Z] = between(1.0, 1e3);
    }
    if (uniform() < 0.3) p->Qbar[0][1] = p->Qbar[1][0] = between(-5.0, 5.0);
    p->integral = uniform() < 0.7;
    p->anti_windup = uniform() < 0.7;
    p->integral_limit = between(0.05, 10.0);
    p->h_pos = between(0.2, 2.0);
    p->Q_pos[0][0] = p->Q_pos[1][1] = between(1.0, 1e3);
    p->max_tilt = uniform() < 0.5 ? OSA_R(0.6108652381980153) : between(0.05, 1.2);
    p->U_max[0] = between(4.0, 15.0);
    for (i = 1; i < 4; i++) {
        p->U_max[i] = between(0.01, 3.0);
        p->U_min[i] = -p->U_max[i];
    }
    p->omega_max = between(300.0, 700.0);
    if (kind == 1) p->constraints = OSA_CONSTRAINTS_ROTOR;
    if (kind == 2) p->R[0][1] = p->R[1][0] = OSA_R(0.2) * p->R[0][0];
    if (kind == 3) p->offset_free = 1;
    if (kind == 4) p->Qbar[1][2] = p->Qbar[2][1] = OSA_R(1.0);
    if (kind == 5) p->h[2] = -OSA_R(1.0); /* invalid: the safe command */
}

/* A chunk of the paper's kind of controllers, a chunk of mixed ones, a short chunk */
#define N_VEHICLES 19
#define N_PAPER    8

/* yaw_typical: 4 rad puts some lane of nearly every block outside trig.h's kernel range,
 * 0.7 keeps most blocks inside it (both of the block's paths) */
static void random_inputs(osa_measurement m[], osa_setpoint sp[], double yaw_typical)
{
    int l, k;
    for (l = 0; l < N_VEHICLES; l++) {
        for (k = 0; k < 3; k++) {
            m[l].pos[k] = flight_value(3.0);
            m[l].vel[k] = flight_value(2.0);
            m[l].euler[k] = flight_value(k == 2 ? yaw_typical : 0.5);
            m[l].euler_rate[k] = flight_value(2.0);
            m[l].force_ext[k] = flight_value(3.0);
            m[l].torque_ext[k] = flight_value(0.1);
            sp[l].pos[k] = uniform() < 0.002 ? (osa_real)NAN : between(-5.0, 5.0);
        }
        sp[l].yaw = between(-7.0, 7.0);
    }
}

/* An osa_output's bytes up to its last field (the padding after status is nobody's). */
#define OUTPUT_BYTES (offsetof(osa_output, status) + sizeof(unsigned))

static void batch_equals_osa_update_bit_for_bit(void)
{
    static osa_controller single[N_VEHICLES], batched[N_VEHICLES];
    osa_controller *lanes[N_VEHICLES];
    const osa_measurement *m_of[N_VEHICLES];
    const osa_setpoint *sp_of[N_VEHICLES];
    osa_output *out_of[N_VEHICLES];
    osa_measurement m[N_VEHICLES];
    osa_setpoint sp[N_VEHICLES];
    osa_output out_single[N_VEHICLES], out_batched[N_VEHICLES];
    unsigned seen = 0;
    long ticks = 0, paper_ticks = 0, through_update = 0, differ = 0;
    int trial, tick, l;
    for (trial = 0; trial < 300; trial++) {
        for (l = 0; l < N_VEHICLES; l++) {
            osa_params p;
            const int kind = l < N_PAPER || uniform() < 0.8 ? 0 : 1 + (int)(5.0 * uniform());
            osa_real pos0[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(1.0) };
            random_params(&p, kind);
            osa_init(&single[l], &p);
            osa_reset(&single[l], pos0, between(-3.0, 3.0));
            memcpy(&batched[l], &single[l], sizeof single[l]);
            lanes[l] = &batched[l];
            m_of[l] = &m[l];
            out_of[l] = &out_batched[l];
        }
        for (tick = 0; tick < 60; tick++) {
            const double u = uniform();
            const osa_real dt = u < 0.01   ? (osa_real)NAN
                                : u < 0.02 ? OSA_R(0.0)
                                : u < 0.2  ? between(0.001, 0.1)
                                           : OSA_R(0.01);
            random_inputs(m, sp, tick % 2 ? 0.7 : 4.0);
            for (l = 0; l < N_VEHICLES; l++) /* one tick in three: one set-point for all */
                sp_of[l] = tick % 3 == 2 ? &sp[0] : &sp[l];
            /* two different fillers: equal outputs below mean every field was written */
            memset(out_single, 0xA5, sizeof out_single);
            memset(out_batched, 0x5A, sizeof out_batched);
            for (l = 0; l < N_VEHICLES; l++) {
                osa_update(&single[l], &m[l], sp_of[l], dt, &out_single[l]);
                seen |= out_single[l].status;
            }
            /* the first chunk on its own, to count its vehicles that went through osa_update */
            through_update += osa_update_batch(lanes, m_of, sp_of, dt, out_of, N_PAPER);
            osa_update_batch(lanes + N_PAPER, m_of + N_PAPER, sp_of + N_PAPER, dt, out_of + N_PAPER,
                             N_VEHICLES - N_PAPER);
            ticks += N_VEHICLES;
            paper_ticks += N_PAPER;
            for (l = 0; l < N_VEHICLES; l++)
                if (memcmp(&out_single[l], &out_batched[l], OUTPUT_BYTES) != 0 ||
                    memcmp(&single[l], &batched[l], sizeof single[l]) != 0) {
                    if (differ < 5)
                        CHECK(0, "trial %d tick %d vehicle %d: U1 %.17g vs %.17g, status %u vs %u",
                              trial, tick, l, (double)out_single[l].U[0],
                              (double)out_batched[l].U[0], out_single[l].status,
                              out_batched[l].status);
                    differ++;
                }
        }
    }
    CHECK(differ == 0, "%ld of %ld vehicle-ticks differ", differ, ticks);
    /* the batch did the work on the first chunk (most of its ticks are nominal) */
    CHECK(through_update < paper_ticks / 4, "%ld of %ld vehicle-ticks went through osa_update",
          through_update, paper_ticks);
    /* and the ticks were of every kind */
    CHECK((seen & OSA_STATUS_SAT_U1) && (seen & OSA_STATUS_SAT_U2) && (seen & OSA_STATUS_SAT_U4),
          "saturations seen: %#x", seen);
    CHECK(seen & OSA_STATUS_TILT_LIMITED, "seen %#x", seen);
    CHECK(seen & OSA_STATUS_INTEGRAL_HELD, "seen %#x", seen);
    CHECK(seen & OSA_STATUS_NO_THRUST, "seen %#x", seen);
    CHECK(seen & OSA_STATUS_ATTITUDE_LIMIT, "seen %#x", seen);
    CHECK(seen & OSA_STATUS_ROTOR_LIMITED, "seen %#x", seen);
    CHECK(seen & OSA_STATUS_NUMERIC, "seen %#x", seen);
    CHECK(seen & OSA_STATUS_NONFINITE_INPUT, "seen %#x", seen);
    CHECK(seen & OSA_STATUS_BAD_PARAMS, "seen %#x", seen);
}

static void batch_covers_separable_box_controllers(void)
{
    osa_params p;
    osa_controller c;
    osa_params_default(&p);
    osa_init(&c, &p);
    CHECK(osa_batch_covers(&c), "the paper's controller (law 2b, box)");
    p.Qbar[0][0] = OSA_R(0.0);
    p.Qbar[1][1] = OSA_R(1e2);
    p.Qbar[0][1] = p.Qbar[1][0] = OSA_R(3.0);
    osa_init(&c, &p);
    CHECK(osa_batch_covers(&c), "law 2a with an e_z0-e_z weight: H stays diagonal");
    p.Qbar[1][3] = p.Qbar[3][1] = OSA_R(1.0);
    osa_init(&c, &p);
    CHECK(!osa_batch_covers(&c), "a weight coupling z with theta");
    osa_params_default(&p);
    p.R[2][3] = p.R[3][2] = OSA_R(1e-3);
    osa_init(&c, &p);
    CHECK(!osa_batch_covers(&c), "coupled R");
    osa_params_default(&p);
    p.constraints = OSA_CONSTRAINTS_ROTOR;
    osa_init(&c, &p);
    CHECK(!osa_batch_covers(&c), "rotor mode");
    osa_params_default(&p);
    p.offset_free = 1;
    osa_init(&c, &p);
    CHECK(!osa_batch_covers(&c), "offset-free prediction");
    osa_params_default(&p);
    p.max_tilt = OSA_R(2.0);
    osa_init(&c, &p);
    CHECK(!osa_batch_covers(&c), "invalid params");
}

int main(void)
{
    static const check_case cases[] = {
        CASE(batch_equals_osa_update_bit_for_bit),
        CASE(batch_covers_separable_box_controllers),
    };
    return check_run("test_core_batch", cases, CHECK_NCASES(cases));
}
