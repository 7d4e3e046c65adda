/* Wind force of SPEC §1c, world frame [N]. */
#include <math.h>
#include "osampc/sim.h"

/* Unit step with v(0) = 1. */
static double unit_step(double t) { return t >= 0.0 ? 1.0 : 0.0; }

void osa_sim_wind(osa_wind_kind kind, double t, double F[3]) {
    const double pi = 3.14159265358979323846;
    if (kind != OSA_WIND_PAPER) {
        F[0] = F[1] = F[2] = 0.0;
        return;
    }
    {
        double gust = 0.5 * (unit_step(t) - unit_step(t - 4.0));
        double s4 = 0.1 * sin(4.0 * pi * t);
        F[0] = gust + 0.01 * sin(pi * t / 10.0);
        F[1] = gust + s4;
        F[2] = s4 + 2.0 * cos(pi * t / 10.0);
    }
}
