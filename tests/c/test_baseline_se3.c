/* Geometric SE(3) baseline (Lee et al. 2010): default gains valid, hover from 0.77 m off settles
 * in both plants, NaN/inf/huge inputs never give a NaN or out-of-box U, bad
 * params give the safe command. */
#include "osampc/se3.h"
#include "test_baseline_common.h"

static osa_se3_params p;

static void start(void *c, const osa_real pos[3])
{
    osa_se3_init(c, &p);
    osa_se3_reset(c, pos, 0);
}

/* The controller the shared cases run (ctx of osa_se3_sim_control). */
static osa_se3_controller ctl;

static void default_gains(void)
{
    osa_se3_params_default(&p);
    CHECK(osa_se3_params_check(&p) == 0, "defaults valid");
    CHECK_NEAR(p.kR[0], 200.0, 1e-3, "k_R = 2 / h^2");
    CHECK_NEAR(p.kW[2], 20.0, 1e-4, "k_W = 2 / h");
    CHECK_NEAR(p.kx[2], 8.0, 1e-5, "k_x,z = 2 / h_z^2");
    CHECK_NEAR(p.kv[0], 2.0, 1e-5, "k_v,xy = 2 / h_p");
}

static void hover_settles_in_both_plants(void)
{
    osa_se3_params_default(&p);
    bt_hover(osa_se3_sim_control, &ctl, start);
}

static void fuzzed_inputs_give_finite_in_box_U(void)
{
    osa_se3_params_default(&p);
    osa_se3_init(&ctl, &p);
    bt_fuzz(osa_se3_sim_control, &ctl, p.U_min, p.U_max);
}

static void bad_params_give_the_safe_command(void)
{
    osa_se3_params bad;
    osa_se3_params_default(&p);
    bad = p;
    bad.kx[0] = (osa_real)NAN;
    osa_se3_init(&ctl, &bad);
    bt_bad_params(osa_se3_sim_control, &ctl);
}

static const check_case cases[] = {
    CASE(default_gains),
    CASE(hover_settles_in_both_plants),
    CASE(fuzzed_inputs_give_finite_in_box_U),
    CASE(bad_params_give_the_safe_command),
};

int main(void) { return check_run("test_baseline_se3", cases, CHECK_NCASES(cases)); }
