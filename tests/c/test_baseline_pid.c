/* Cascaded PID baseline: default gains valid, hover from 0.77 m off settles
 * in both plants, NaN/inf/huge inputs never give a NaN or out-of-box U, bad
 * params give the safe command. */
#include "osampc/pid.h"
#include "test_baseline_common.h"

static osa_pid_params p;

static void start(void *c, const osa_real pos[3])
{
    osa_pid_init(c, &p);
    osa_pid_reset(c, pos, 0);
}

/* The controller the shared cases run (ctx of osa_pid_sim_control). */
static osa_pid_controller ctl;

static void default_gains(void)
{
    osa_pid_params_default(&p);
    CHECK(osa_pid_params_check(&p) == 0, "defaults valid");
    { /* the shared vehicle validator: a singular rotor table is a bad model (group 1) */
        osa_pid_params q = p;
        q.model.rotor[1] = q.model.rotor[3];
        CHECK(osa_pid_params_check(&q) == 1, "coincident rotors rejected");
    }
    CHECK_NEAR(p.att_kp[0], 270.71067811865476, 1e-3, "attitude kp = (1 + 2 zeta c) wn^2");
    CHECK_NEAR(p.alt_ki, 5.6568542494923815, 1e-5, "altitude ki = c wn^3");
}

static void hover_settles_in_both_plants(void)
{
    osa_pid_params_default(&p);
    bt_hover(osa_pid_sim_control, &ctl, start);
}

static void fuzzed_inputs_give_finite_in_box_U(void)
{
    osa_pid_params_default(&p);
    osa_pid_init(&ctl, &p);
    bt_fuzz(osa_pid_sim_control, &ctl, p.U_min, p.U_max);
}

static void bad_params_give_the_safe_command(void)
{
    osa_pid_params bad;
    osa_pid_params_default(&p);
    bad = p;
    bad.alt_kp = (osa_real)NAN;
    osa_pid_init(&ctl, &bad);
    bt_bad_params(osa_pid_sim_control, &ctl);
}

static const check_case cases[] = {
    CASE(default_gains),
    CASE(hover_settles_in_both_plants),
    CASE(fuzzed_inputs_give_finite_in_box_U),
    CASE(bad_params_give_the_safe_command),
};

int main(void) { return check_run("test_baseline_pid", cases, CHECK_NCASES(cases)); }
