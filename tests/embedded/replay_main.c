/* The core on the emulated Cortex-M4F: replays the vectors recorded from the
 * host float build (vectors_*.c), tick by tick from the same reset, and
 * compares U and the status word with the host's (the flight case: the
 * estimator, then osa_update on its estimate, and the estimator's status too).
 *
 * Built twice (qemu_test.sh):
 *  - reference (REPLAY_REFERENCE_MATH): both sides link reference_math.c, so
 *    only the compiler and the FPU can differ: every U component within
 *    REPLAY_MAX_ULP ulp and every status word equal;
 *  - native: the M4F with newlib's float libm against the host with glibc's,
 *    the real firmware. Their sinf/cosf/asinf differ by about 1 ulp, which the
 *    core amplifies in ulp where a U component is a small difference (e_phi =
 *    phi - phi_ref), so this build is held to |dU| <= REPLAY_MAX_REL of the
 *    component's bound range (the flight case: REPLAY_MAX_REL_PPB_FLIGHT), and
 *    its status words may differ only in the saturation bits (U at a bound on
 *    one side, within rounding of it on the other), the estimator's not at all.
 *    It prints the instructions per tick (insn_counter.h) and the time they
 *    take at 168 MHz at one cycle per instruction, a lower bound.
 * Exit code 0 = pass. */
#include <math.h>
#include <string.h>
#include "replay.h"
#include "insn_counter.h"
#include "semihosting.h"

#define REPLAY_MAX_ULP     4u
#define REPLAY_MAX_REL_PPB 1000u /* 1e-6 of U_max - U_min, in 1e-9 */
/* The flight case's estimator is a recursion that predicts with the tick's own command:
 * each tick's libm difference stays in its state and reaches the next ticks' U (measured
 * 2.1e-6 of U2's range at most, where the controller state of the other two cases, fed
 * only by the recorded inputs, keeps it below 1.3e-7). */
#define REPLAY_MAX_REL_PPB_FLIGHT 10000u /* 1e-5 */
#define REPLAY_SAT_BITS                                                                            \
    (OSA_STATUS_SAT_U1 | OSA_STATUS_SAT_U2 | OSA_STATUS_SAT_U3 | OSA_STATUS_SAT_U4)
#ifdef REPLAY_REFERENCE_MATH
#define REPLAY_LIBM "reference libm"
#else
#define REPLAY_LIBM "native libm"
#endif

/* Distance in units in the last place: floats mapped to integers that are
 * ordered like the floats (-0 and +0 are the same point). */
static uint32_t ordered(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return (u & 0x80000000u) ? 0x80000000u - (u & 0x7FFFFFFFu) : u + 0x80000000u;
}

static uint32_t ulp_distance(float a, float b)
{
    uint32_t ia = ordered(a), ib = ordered(b);
    return ia > ib ? ia - ib : ib - ia;
}

#ifndef REPLAY_REFERENCE_MATH
/* "12.34" for insns / 168 MHz in microseconds. */
static void write_us(uint32_t insns)
{
    uint32_t us100 = (uint32_t)(((uint64_t)insns * 100000000ull + INSN_CPU_HZ / 2u) / INSN_CPU_HZ);
    semihost_write_uint(us100 / 100u);
    semihost_write(us100 % 100u < 10u ? ".0" : ".");
    semihost_write_uint(us100 % 100u);
}
#endif

static void write_uints(const uint32_t x[4])
{
    int k;
    for (k = 0; k < 4; k++) {
        semihost_write(" ");
        semihost_write_uint(x[k]);
    }
}

typedef struct {
    uint32_t max_ulp[4];
    uint32_t max_rel_ppb[4]; /* max |dU_k| / (U_max_k - U_min_k), in 1e-9 */
    long status_mismatches;
    unsigned status_bits_differ; /* OR of status ^ recorded status */
    int est_status_differs;      /* REPLAY_FLIGHT: some estimator status differed */
    long saturated;              /* ticks with some U at a bound (as recorded) */
    uint32_t insn_min, insn_max;
    uint64_t insn_sum;
} replay_stats;

static void replay(const replay_case *rc, int which, replay_stats *st)
{
    osa_params p;
    osa_controller c;
    osa_estimator e;
    osa_real U_held[4] = { 0 };
    long i;
    int k;

    memset(st, 0, sizeof *st);
    st->insn_min = UINT32_MAX;
    replay_params(which, &p);
    osa_init(&c, &p);
    osa_reset(&c, replay_start_pos, replay_start_yaw);
    if (which == REPLAY_FLIGHT) {
        osa_estimator_params ep;
        replay_estimator_params(&ep);
        osa_estimator_init(&e, &ep);
    }
    for (i = 0; i < rc->n_ticks; i++) {
        const replay_tick *t = &rc->ticks[i];
        osa_measurement m;
        osa_setpoint sp;
        osa_output out;
        uint32_t start, end, n;
        unsigned status, est_status = 0;
        for (k = 0; k < 3; k++) {
            m.pos[k] = t->pos[k];
            m.vel[k] = t->vel[k];
            m.euler[k] = t->euler[k];
            m.euler_rate[k] = t->euler_rate[k];
            m.force_ext[k] = m.torque_ext[k] = 0;
            sp.pos[k] = t->sp_pos[k];
        }
        sp.yaw = t->sp_yaw;

        if (which == REPLAY_FLIGHT) { /* (no branch between the counter's reads) */
            start = insn_counter_now();
            status =
                replay_flight_tick(&e, &c, i, &m, t->landed, &sp, t->dt, U_held, &out, &est_status);
            end = insn_counter_now();
        } else {
            start = insn_counter_now();
            status = osa_update(&c, &m, &sp, t->dt, &out);
            end = insn_counter_now();
        }
        for (k = 0; k < 4; k++) U_held[k] = out.U[k];

        n = insn_count(start, end);
        st->insn_sum += n;
        if (n < st->insn_min) st->insn_min = n;
        if (n > st->insn_max) st->insn_max = n;
        for (k = 0; k < 4; k++) {
            uint32_t d = ulp_distance(out.U[k], t->U[k]);
            float rel = fabsf(out.U[k] - t->U[k]) / (p.U_max[k] - p.U_min[k]);
            uint32_t ppb = (uint32_t)(rel * 1e9f + 0.5f);
            if (d > st->max_ulp[k]) st->max_ulp[k] = d;
            if (ppb > st->max_rel_ppb[k]) st->max_rel_ppb[k] = ppb;
        }
        /* the estimator's status must be equal in both builds (it has no saturation bits) */
        st->status_mismatches += status != t->status || est_status != t->est_status;
        st->status_bits_differ |= status ^ t->status;
        st->est_status_differs |= est_status != t->est_status;
        st->saturated += (t->status & REPLAY_SAT_BITS) != 0;
    }
}

static int passed(const replay_stats *st, int which)
{
    int k, ok = 1;
    (void)which;
    for (k = 0; k < 4; k++) {
#ifdef REPLAY_REFERENCE_MATH
        ok = ok && st->max_ulp[k] <= REPLAY_MAX_ULP;
#else
        ok = ok && st->max_rel_ppb[k] <=
                       (which == REPLAY_FLIGHT ? REPLAY_MAX_REL_PPB_FLIGHT : REPLAY_MAX_REL_PPB);
#endif
    }
#ifdef REPLAY_REFERENCE_MATH
    return ok && st->status_mismatches == 0;
#else
    return ok && (st->status_bits_differ & ~(unsigned)REPLAY_SAT_BITS) == 0 &&
           !st->est_status_differs;
#endif
}

static void report(const replay_case *rc, const replay_stats *st)
{
    semihost_write("replay " REPLAY_LIBM " ");
    semihost_write(rc->name);
    semihost_write(": ");
    semihost_write_uint((unsigned long)rc->n_ticks);
    semihost_write(" ticks (");
    semihost_write_uint((unsigned long)st->saturated);
    semihost_write(" with U at a bound); max ulp difference U1..U4 =");
    write_uints(st->max_ulp);
    semihost_write("; max |dU|/(U_max - U_min) [1e-9] =");
    write_uints(st->max_rel_ppb);
    semihost_write("; status mismatches ");
    semihost_write_uint((unsigned long)st->status_mismatches);
    semihost_write(" (bits 0x");
    {
        static const char hex[] = "0123456789abcdef";
        char buf[9];
        int i;
        for (i = 0; i < 8; i++) buf[i] = hex[(st->status_bits_differ >> (28 - 4 * i)) & 0xFu];
        buf[8] = '\0';
        semihost_write(buf);
    }
    semihost_write(")\n");
#ifndef REPLAY_REFERENCE_MATH
    semihost_write("replay " REPLAY_LIBM " ");
    semihost_write(rc->name);
    semihost_write(rc == &replay_cases[REPLAY_FLIGHT]
                       ? ": instructions per tick (estimator + osa_update) min "
                       : ": instructions per osa_update min ");
    semihost_write_uint(st->insn_min);
    semihost_write(" mean ");
    semihost_write_uint(
        (unsigned long)((st->insn_sum + (uint64_t)rc->n_ticks / 2u) / (uint64_t)rc->n_ticks));
    semihost_write(" max ");
    semihost_write_uint(st->insn_max);
    semihost_write("; at 168 MHz and 1 cycle per instruction >= ");
    write_us((uint32_t)(st->insn_sum / (uint64_t)rc->n_ticks));
    semihost_write(" us mean, >= ");
    write_us(st->insn_max);
    semihost_write(" us max\n");
#endif
}

int main(void)
{
    int which, failed = 0;
    insn_counter_start();
    if (insn_counter_check() != 0) {
        semihost_write("replay: FAILED, the instruction counter does not count 1000 nops as 1000"
                       " (is QEMU run with -icount shift=7 on netduinoplus2?)\n");
        return 1;
    }
    for (which = 0; which < REPLAY_N_CASES; which++) {
        replay_stats st;
        replay(&replay_cases[which], which, &st);
        report(&replay_cases[which], &st);
        failed |= !passed(&st, which);
    }
#ifdef REPLAY_REFERENCE_MATH
    semihost_write(failed ? "replay " REPLAY_LIBM ": FAILED (U within 4 ulp, equal status)\n"
                          : "replay " REPLAY_LIBM ": OK (U within 4 ulp, equal status)\n");
#else
    semihost_write(failed ? "replay " REPLAY_LIBM ": FAILED (|dU| <= 1e-6 of the bound range,"
                            " 1e-5 in the flight case, status equal but for saturation bits)\n"
                          : "replay " REPLAY_LIBM ": OK (|dU| <= 1e-6 of the bound range,"
                            " 1e-5 in the flight case, status equal but for saturation bits)\n");
#endif
    return failed;
}
