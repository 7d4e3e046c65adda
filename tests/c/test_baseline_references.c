/* The reference filters of every controller (OSA and the three C baselines),
 * through the simulator's controller interface:
 * - yaw the short way: from psi = 3.0 to a set-point of -3.0 rad the yaw
 *   reference turns +0.28 rad (not -6.0), and back;
 * - a mission that circles twice: six set-points 2 pi / 3 apart, each reached
 *   the short way, leave the reference 4 pi from where it started;
 * - faults: through 100 ticks of non-finite measurement the references run on
 *   exactly as with good measurements (they follow the mission in time). */
#include <string.h>
#include "check.h"
#include "osampc/osa.h"
#include "osampc/pid.h"
#include "osampc/se3.h"
#include "osampc/lqr.h"
#include "osampc/sim.h"

#define TWO_PI 6.283185307179586

typedef struct {
    const char *name;
    osa_sim_control_fn fn;
    void (*start)(void *ctx, const osa_real pos[3], osa_real yaw);
    const osa_ref_filter *(*refs)(int i); /* the four filters of controller i */
} controller_kind;

static osa_controller osa_c[2];
static osa_pid_controller pid_c[2];
static osa_se3_controller se3_c[2];
static osa_lqr_controller lqr_c[2];

static void osa_start(void *ctx, const osa_real pos[3], osa_real yaw)
{
    osa_params p;
    int i;
    osa_params_default(&p);
    for (i = 0; i < 2; i++) {
        osa_init((osa_controller *)ctx + i, &p);
        osa_reset((osa_controller *)ctx + i, pos, yaw);
    }
}
static void pid_start(void *ctx, const osa_real pos[3], osa_real yaw)
{
    osa_pid_params p;
    int i;
    osa_pid_params_default(&p);
    for (i = 0; i < 2; i++) {
        osa_pid_init((osa_pid_controller *)ctx + i, &p);
        osa_pid_reset((osa_pid_controller *)ctx + i, pos, yaw);
    }
}
static void se3_start(void *ctx, const osa_real pos[3], osa_real yaw)
{
    osa_se3_params p;
    int i;
    osa_se3_params_default(&p);
    for (i = 0; i < 2; i++) {
        osa_se3_init((osa_se3_controller *)ctx + i, &p);
        osa_se3_reset((osa_se3_controller *)ctx + i, pos, yaw);
    }
}
static void lqr_start(void *ctx, const osa_real pos[3], osa_real yaw)
{
    osa_lqr_params p;
    int i;
    osa_lqr_params_default(&p);
    for (i = 0; i < 2; i++) {
        osa_lqr_init((osa_lqr_controller *)ctx + i, &p);
        osa_lqr_reset((osa_lqr_controller *)ctx + i, pos, yaw);
    }
}

static const osa_ref_filter *osa_refs(int i) { return osa_c[i].ref; }
static const osa_ref_filter *pid_refs(int i) { return pid_c[i].ref; }
static const osa_ref_filter *se3_refs(int i) { return se3_c[i].ref; }
static const osa_ref_filter *lqr_refs(int i) { return lqr_c[i].ref; }

/* (SE(3) logs the yaw of its desired attitude, in (-pi, pi]: the filters are read directly.) */
static const controller_kind kinds[] = {
    { "osa", osa_sim_control_osa, osa_start, osa_refs },
    { "pid", osa_pid_sim_control, pid_start, pid_refs },
    { "se3", osa_se3_sim_control, se3_start, se3_refs },
    { "lqr", osa_lqr_sim_control, lqr_start, lqr_refs },
};
static void *const contexts[] = { osa_c, pid_c, se3_c, lqr_c };

/* A measurement at rest at pos with yaw psi. */
static osa_measurement at_rest(const osa_real pos[3], osa_real psi)
{
    osa_measurement m;
    memset(&m, 0, sizeof m);
    memcpy(m.pos, pos, sizeof m.pos);
    m.euler[2] = psi;
    return m;
}

/* Yaw reference after n ticks toward yaw_sp; lo/hi: its range on the way. */
static double run_yaw(int k, osa_real yaw_sp, int n, double *lo, double *hi)
{
    const osa_real pos[3] = { 0, 0, 1 };
    osa_setpoint sp = { { 0, 0, 1 }, 0 };
    osa_output out;
    osa_measurement m = at_rest(pos, 3.0);
    int t;
    sp.yaw = yaw_sp;
    *lo = INFINITY;
    *hi = -INFINITY;
    for (t = 0; t < n; t++) {
        memset(&out, 0, sizeof out);
        double psi_ref;
        kinds[k].fn(contexts[k], 0, &m, &sp, OSA_R(0.01), &out);
        psi_ref = (double)kinds[k].refs(0)[3].value;
        if (psi_ref < *lo) *lo = psi_ref;
        if (psi_ref > *hi) *hi = psi_ref;
    }
    return (double)kinds[k].refs(0)[3].value;
}

static void yaw_turns_the_short_way(void)
{
    const osa_real pos[3] = { 0, 0, 1 };
    const double short_turn = TWO_PI - 6.0; /* 3.0 -> -3.0 + 2 pi */
    int k;
    for (k = 0; k < 4; k++) {
        double lo, hi, end;
        kinds[k].start(contexts[k], pos, OSA_R(3.0));
        end = run_yaw(k, OSA_R(-3.0), 1000, &lo, &hi);
        CHECK(lo >= 3.0 - 1e-6 && hi <= 3.0 + short_turn + 1e-6,
              "%s: 3.0 -> -3.0 rad: the reference stays in [3.0, 3.0 + 0.283], went [%g, %g]",
              kinds[k].name, lo, hi);
        CHECK_NEAR(end, 3.0 + short_turn, 1e-3, kinds[k].name);
        end = run_yaw(k, OSA_R(3.0), 1000, &lo, &hi);
        CHECK(lo >= 3.0 - 1e-6 && hi <= 3.0 + short_turn + 1e-6, "%s: and back: [%g, %g]",
              kinds[k].name, lo, hi);
        CHECK_NEAR(end, 3.0, 1e-3, kinds[k].name);
    }
}

static void a_mission_circles_twice(void)
{
    const osa_real pos[3] = { 0, 0, 1 };
    int k, leg;
    for (k = 0; k < 4; k++) {
        double lo, hi, end = 0, previous = 0;
        int monotone = 1;
        kinds[k].start(contexts[k], pos, OSA_R(0.0));
        for (leg = 1; leg <= 6; leg++) {
            /* the set-points 2 pi/3, -2 pi/3, 0, 2 pi/3, ... as a user writes them, in (-pi, pi] */
            double sp = TWO_PI / 3.0 * leg;
            sp -= TWO_PI * floor((sp + TWO_PI / 2.0) / TWO_PI);
            end = run_yaw(k, (osa_real)sp, 800, &lo, &hi);
            if (lo < previous - 1e-6) monotone = 0;
            previous = end;
        }
        CHECK(monotone, "%s: the yaw reference only turns forward", kinds[k].name);
        CHECK_NEAR(end, 2.0 * TWO_PI, 1e-2, kinds[k].name);
    }
}

static void references_run_on_through_a_fault(void)
{
    const osa_real pos[3] = { 0, 0, 0 };
    const osa_setpoint sp = { { 1.0, -0.5, 2.0 }, 0.4 };
    int k, t;
    for (k = 0; k < 4; k++) {
        osa_output good, faulty;
        unsigned held = 0;
        int same = 1;
        kinds[k].start(contexts[k], pos, OSA_R(0.0));
        for (t = 0; t < 200; t++) {
            osa_measurement m = at_rest(pos, 0), bad = m;
            if (t >= 10 && t < 110) bad.pos[2] = (osa_real)NAN;
            memset(&good, 0, sizeof good);
            memset(&faulty, 0, sizeof faulty);
            kinds[k].fn(contexts[k], 0, &m, &sp, OSA_R(0.01), &good);
            held |= kinds[k].fn(contexts[k], 1, &bad, &sp, OSA_R(0.01), &faulty);
            if (memcmp(kinds[k].refs(0), kinds[k].refs(1), 4 * sizeof(osa_ref_filter)) != 0)
                same = 0;
        }
        CHECK(held & OSA_STATUS_NONFINITE_INPUT, "%s: the fault was seen", kinds[k].name);
        CHECK(same, "%s: references equal those of the controller with good measurements",
              kinds[k].name);
        CHECK((double)kinds[k].refs(1)[2].value > 0.3, "%s: z_ref moved on (%g)", kinds[k].name,
              (double)kinds[k].refs(1)[2].value);
    }
}

static const check_case cases[] = {
    CASE(yaw_turns_the_short_way),
    CASE(a_mission_circles_twice),
    CASE(references_run_on_through_a_fault),
};

int main(void) { return check_run("test_baseline_references", cases, CHECK_NCASES(cases)); }
