/* Ground plane (model.md §1a, §1b), both plants: resting with zero thrust or
 * thrust below the weight, the vehicle neither sinks (z stays exactly 0)
 * nor moves nor rotates; above the weight it lifts off; a landing is
 * inelastic; a payload weight keeps it down until it is released. */
#include <string.h>
#include "check.h"
#include "sim_vehicle.h"

static void os4(osa_sim_vehicle *v) { os4_vehicle(v, 0.0, 400.0); }

static void level(osa_plant_kind kind, double *x, double px, double py, double z, double psi)
{
    memset(x, 0, OSA_SIM_NSTATE * sizeof *x);
    x[OSA_S_X] = px;
    x[OSA_S_Y] = py;
    x[OSA_S_Z] = z;
    if (kind == OSA_PLANT_RIGID) {
        x[OSA_S_A0] = cos(0.5 * psi);
        x[OSA_S_A3] = sin(0.5 * psi);
    } else {
        x[OSA_S_A2] = psi;
    }
}

/* Runs T seconds and reports whether the vehicle stayed exactly in place. */
static int stays(osa_plant_kind kind, const osa_sim_vehicle *v, const double U[4], double T,
                 double dt, double *zmax)
{
    double x[OSA_SIM_NSTATE], e[3], er[3];
    long k, n = (long)(T / dt + 0.5);
    int ok = 1;
    level(kind, x, 0.5, -0.25, 0.0, 0.3);
    *zmax = 0.0;
    for (k = 0; k < n; k++) {
        osa_plant_step(kind, v, OSA_WIND_NONE, 1, k * dt, dt, U, x);
        if (x[OSA_S_Z] != 0.0) ok = 0;
        if (x[OSA_S_Z] > *zmax) *zmax = x[OSA_S_Z];
    }
    osa_plant_euler(kind, x, e, er);
    if (x[OSA_S_X] != 0.5 || x[OSA_S_Y] != -0.25) ok = 0;
    if (x[OSA_S_VX] != 0.0 || x[OSA_S_VY] != 0.0 || x[OSA_S_VZ] != 0.0) ok = 0;
    if (fabs(e[0]) > 1e-15 || fabs(e[1]) > 1e-15 || fabs(e[2] - 0.3) > 1e-14) ok = 0;
    if (er[0] != 0.0 || er[1] != 0.0 || er[2] != 0.0) ok = 0;
    return ok;
}

/* Each part below runs on one plant; the cases are its paper and rigid runs. */
#define ON_BOTH_PLANTS(part)                                                                       \
    static void paper_##part(void) { part(OSA_PLANT_PAPER); }                                      \
    static void rigid_##part(void) { part(OSA_PLANT_RIGID); }

static const char *plant_name(int kind) { return kind == OSA_PLANT_RIGID ? "rigid" : "paper"; }
static double plant_dt(int kind) { return kind == OSA_PLANT_RIGID ? 1e-3 : 1e-2; }

/* Resting under zero thrust or thrust below the weight; lift-off above it. */
static void rests_below_weight_lifts_above(int kind)
{
    osa_sim_vehicle v;
    const char *name = plant_name(kind);
    double dt = plant_dt(kind), W, zmax;
    os4(&v);
    W = v.mass * v.gravity;
    {
        double U0[4] = { 0, 0, 0, 0 };
        double Ub[4] = { 0.99 * W, 0.0, 0.0, 0.0 };
        double Ut[4] = { 0.99 * W, 0.02, -0.03, 0.004 }; /* below weight, with torques */
        double Ua[4] = { 1.01 * W, 0.0, 0.0, 0.0 };

        CHECK(stays((osa_plant_kind)kind, &v, U0, 2.0, dt, &zmax), "%s: zero thrust moved", name);
        CHECK(stays((osa_plant_kind)kind, &v, Ub, 2.0, dt, &zmax), "%s: 0.99 W moved", name);
        CHECK(stays((osa_plant_kind)kind, &v, Ut, 2.0, dt, &zmax), "%s: 0.99 W with torques moved",
              name);
        CHECK(!stays((osa_plant_kind)kind, &v, Ua, 1.0, dt, &zmax), "%s: 1.01 W did not lift",
              name);
        /* lift-off from rest at t = 0: z = (0.01 g) t^2 / 2 */
        CHECK_NEAR(zmax, 0.5 * 0.01 * v.gravity, 1e-9, "lift-off height after 1 s");
    }
}

/* payload weight 3 N holds it down at 1.2 W until released at 0.5 s */
static void payload_holds_down_until_release(int kind)
{
    osa_sim_vehicle v;
    const char *name = plant_name(kind);
    double dt = plant_dt(kind), W, x[OSA_SIM_NSTATE];
    long k;
    os4(&v);
    W = v.mass * v.gravity;
    {
        osa_sim_vehicle vp = v;
        double Up[4] = { 1.2 * W, 0, 0, 0 }, t_off = -1.0;
        vp.payload = 3.0;
        vp.payload_release_time = 0.5;
        level((osa_plant_kind)kind, x, 0, 0, 0, 0);
        for (k = 0; k < (long)(1.0 / dt + 0.5); k++) {
            osa_plant_step((osa_plant_kind)kind, &vp, OSA_WIND_NONE, 1, k * dt, dt, Up, x);
            if (t_off < 0.0 && x[OSA_S_Z] > 0.0) t_off = (k + 1) * dt;
        }
        CHECK(t_off > 0.5 - 1e-9 && t_off < 0.5 + dt + 1e-9, "%s: lift-off at %g, not at release",
              name, t_off);
    }
}

/* landing from 0.5 m with rotors off: inelastic, then rests */
static void landing_is_inelastic(int kind)
{
    osa_sim_vehicle v;
    const char *name = plant_name(kind);
    double dt = plant_dt(kind), U0[4] = { 0, 0, 0, 0 }, x[OSA_SIM_NSTATE];
    long k;
    os4(&v);
    level((osa_plant_kind)kind, x, 0, 0, 0.5, 0);
    x[OSA_S_VX] = 0.2;
    for (k = 0; k < (long)(2.0 / dt + 0.5); k++)
        osa_plant_step((osa_plant_kind)kind, &v, OSA_WIND_NONE, 1, k * dt, dt, U0, x);
    CHECK(x[OSA_S_Z] == 0.0 && x[OSA_S_VZ] == 0.0, "%s: landing z %g vz %g", name, x[OSA_S_Z],
          x[OSA_S_VZ]);
    CHECK(x[OSA_S_VX] == 0.0, "%s: friction after landing, vx %g", name, x[OSA_S_VX]);
}

/* ground off: the same zero thrust falls through z = 0 */
static void without_ground_falls_through(int kind)
{
    osa_sim_vehicle v;
    const char *name = plant_name(kind);
    double dt = plant_dt(kind), U0[4] = { 0, 0, 0, 0 }, x[OSA_SIM_NSTATE];
    long k;
    os4(&v);
    level((osa_plant_kind)kind, x, 0, 0, 0, 0);
    for (k = 0; k < 10; k++)
        osa_plant_step((osa_plant_kind)kind, &v, OSA_WIND_NONE, 0, k * dt, dt, U0, x);
    CHECK(x[OSA_S_Z] < 0.0, "%s: no ground but did not fall", name);
}

ON_BOTH_PLANTS(rests_below_weight_lifts_above)
ON_BOTH_PLANTS(payload_holds_down_until_release)
ON_BOTH_PLANTS(landing_is_inelastic)
ON_BOTH_PLANTS(without_ground_falls_through)

static const check_case cases[] = {
    CASE(paper_rests_below_weight_lifts_above), CASE(paper_payload_holds_down_until_release),
    CASE(paper_landing_is_inelastic),           CASE(paper_without_ground_falls_through),
    CASE(rigid_rests_below_weight_lifts_above), CASE(rigid_payload_holds_down_until_release),
    CASE(rigid_landing_is_inelastic),           CASE(rigid_without_ground_falls_through),
};

int main(void) { return check_run("test_sim_ground", cases, CHECK_NCASES(cases)); }
