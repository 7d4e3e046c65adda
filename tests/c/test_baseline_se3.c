/* Geometric SE(3) baseline (Lee et al. 2010): default gains valid, hover from 0.77 m off settles
 * in both plants, NaN/inf/huge inputs never give a NaN or out-of-box U, bad
 * params give the safe command. */
#include "osampc/se3.h"
#include "test_baseline_common.h"

static osa_se3_params p;

static void start(void *c, const osa_real pos[3]) {
    osa_se3_init(c, &p);
    osa_se3_reset(c, pos, 0);
}

int main(void) {
    static osa_se3_controller c;
    osa_se3_params bad;

    osa_se3_params_default(&p);
    CHECK(osa_se3_params_check(&p) == 0, "defaults valid");
    CHECK_NEAR(p.kR[0], 200.0, 1e-3, "k_R = 2 / h^2");
    CHECK_NEAR(p.kW[2], 20.0, 1e-4, "k_W = 2 / h");
    CHECK_NEAR(p.kx[2], 8.0, 1e-5, "k_x,z = 2 / h_z^2");
    CHECK_NEAR(p.kv[0], 2.0, 1e-5, "k_v,xy = 2 / h_p");

    bt_hover(osa_se3_sim_control, &c, start);

    osa_se3_init(&c, &p);
    bt_fuzz(osa_se3_sim_control, &c, p.U_min, p.U_max);

    bad = p;
    bad.kx[0] = (osa_real)NAN;
    osa_se3_init(&c, &bad);
    bt_bad_params(osa_se3_sim_control, &c);
    return check_summary("test_baseline_se3");
}
