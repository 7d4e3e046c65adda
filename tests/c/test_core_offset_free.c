/* Offset-free prediction (osa_params.offset_free, model.md §2h) with the TRUE
 * disturbance handed in as the estimate (an oracle), on the paper's plant
 * written here for the channels concerned (model.md §1a at level attitude):
 *     M z'' = cos(phi) U1 - M g - W          (a payload weight W below)
 *     I_x phi'' = l U2 + tau                 (a constant roll torque)
 * integrated exactly for the held command between 100 Hz ticks. Without the
 * integral (law 2a) the steady state is analytic:
 *   offset_free = 0:  e_z = -h^2/2 W/M - r_z (M g + W) / (b q_z cos^2 e_phi),  b = h^2/(2M)
 *                     e_phi = (tau / l) (b_phi + r_phi / (b_phi q_phi)),  b_phi = h^2 l / (2 I_x)
 *   offset_free = 1:  e_z = e_phi = 0,
 * and bad estimates (NaN, inf, beyond 10 g) are flagged and flown as zero. */
#include <string.h>
#include "check.h"
#include "osampc/osa.h"

#ifdef OSA_SINGLE
#define TOL 2e-5
#else
#define TOL 1e-10
#endif

#define W_PAYLOAD 6.0
#define TAU_ROLL  0.02

typedef struct {
    double z, vz, phi, dphi;
} plant;

/* Exact step of the two double integrators over dt with constant accelerations. */
static void plant_step(plant *x, const osa_params *p, const osa_real U[4], double dt)
{
    const osa_vehicle *v = &p->model;
    double az =
        (cos(x->phi) * (double)U[0] - (double)(v->mass * v->gravity) - W_PAYLOAD) / (double)v->mass;
    double aphi = ((double)v->arm_length * (double)U[1] + TAU_ROLL) / (double)v->inertia[0];
    x->z += x->vz * dt + 0.5 * az * dt * dt;
    x->vz += az * dt;
    x->phi += x->dphi * dt + 0.5 * aphi * dt * dt;
    x->dphi += aphi * dt;
}

static void law_2a(osa_params *p, int offset_free)
{
    osa_params_default(p);
    p->integral = 0;
    p->Qbar[OSA_EBAR_Z][OSA_EBAR_Z] = p->Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI];
    p->Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI] = OSA_R(0.0);
    p->offset_free = offset_free;
    p->U_max[0] = OSA_R(20.0); /* the paper's 12 N cannot hold M g + 6 N */
}

/* Flies 40 s at z = 1 with the oracle estimate; returns the final errors. */
static void fly(const osa_params *p, double *e_z, double *e_phi, unsigned *status_or)
{
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    osa_real start[3] = { 0, 0, 1 };
    plant x = { 1.0, 0.0, 0.0, 0.0 };
    int k;
    osa_init(&c, p);
    osa_reset(&c, start, 0);
    memset(&sp, 0, sizeof sp);
    sp.pos[2] = OSA_R(1.0);
    *status_or = 0;
    for (k = 0; k < 4000; k++) {
        memset(&m, 0, sizeof m);
        m.pos[2] = (osa_real)x.z;
        m.vel[2] = (osa_real)x.vz;
        m.euler[0] = (osa_real)x.phi;
        m.euler_rate[0] = (osa_real)x.dphi;
        m.force_ext[2] = (osa_real)-W_PAYLOAD; /* the oracle: the true disturbance */
        m.torque_ext[0] = (osa_real)TAU_ROLL;
        *status_or |= osa_update(&c, &m, &sp, OSA_R(0.01), &out);
        plant_step(&x, p, out.U, 0.01);
    }
    *e_z = x.z - 1.0;
    *e_phi = x.phi;
}

static void nominal_has_the_analytic_offset(void)
{
    osa_params p;
    double e_z, e_phi, hz, b, q, r, ha, ba, qa, ra, want_z, want_phi;
    unsigned st;
    law_2a(&p, 0);
    fly(&p, &e_z, &e_phi, &st);
    hz = (double)p.h[OSA_Z];
    b = hz * hz / (2.0 * (double)p.model.mass);
    q = (double)p.Qbar[OSA_EBAR_Z][OSA_EBAR_Z];
    r = (double)p.R[0][0];
    ha = (double)p.h[OSA_PHI];
    ba = ha * ha * (double)p.model.arm_length / (2.0 * (double)p.model.inertia[0]);
    qa = (double)p.Qbar[OSA_EBAR_PHI][OSA_EBAR_PHI];
    ra = (double)p.R[1][1];
    want_phi = TAU_ROLL / (double)p.model.arm_length * (ba + ra / (ba * qa));
    /* the roll offset tilts the thrust: G_z = cos(phi) / M, and cos(phi) U1 = M g + W */
    want_z = -hz * hz / 2.0 * W_PAYLOAD / (double)p.model.mass -
             r * ((double)(p.model.mass * p.model.gravity) + W_PAYLOAD) /
                 (b * q * cos(want_phi) * cos(want_phi));
    printf("  offset_free = 0: e_z %.9g m (analytic %.9g), e_phi %.9g rad (analytic %.9g)\n", e_z,
           want_z, e_phi, want_phi);
    CHECK(fabs(e_z - want_z) <= TOL * 1e3 * fabs(want_z), "e_z %.12g vs %.12g", e_z, want_z);
    CHECK(fabs(e_phi - want_phi) <= TOL * 1e3 * fabs(want_phi), "e_phi %.12g vs %.12g", e_phi,
          want_phi);
    CHECK(fabs(want_z) > 0.1, "the offset is real: %g m", want_z);
}

static void offset_free_removes_it_without_integral(void)
{
    osa_params p;
    double e_z, e_phi;
    unsigned st;
    law_2a(&p, 1);
    fly(&p, &e_z, &e_phi, &st);
    printf("  offset_free = 1: e_z %.3g m, e_phi %.3g rad\n", e_z, e_phi);
    CHECK(fabs(e_z) <= TOL * 100, "e_z %.12g", e_z);
    CHECK(fabs(e_phi) <= TOL * 100, "e_phi %.12g", e_phi);
    CHECK(!(st & OSA_STATUS_DISTURBANCE_IGNORED), "status %x", st);
}

/* One tick from the same controller state with a given estimate. */
static unsigned tick_with(const osa_params *p, osa_real F, osa_real tau, osa_real U[4])
{
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    osa_real start[3] = { 0, 0, 1 };
    unsigned st;
    int i;
    osa_init(&c, p);
    osa_reset(&c, start, 0);
    memset(&m, 0, sizeof m);
    memset(&sp, 0, sizeof sp);
    sp.pos[0] = OSA_R(0.5);
    sp.pos[2] = OSA_R(1.5);
    m.pos[2] = OSA_R(1.0);
    m.vel[0] = OSA_R(0.2);
    m.euler[1] = OSA_R(0.05);
    m.euler_rate[2] = OSA_R(0.1);
    m.force_ext[0] = F;
    m.force_ext[2] = F;
    m.torque_ext[1] = tau;
    osa_update(&c, &m, &sp, OSA_R(0.01), &out); /* reference filters start moving */
    st = osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    for (i = 0; i < 4; i++) U[i] = out.U[i];
    return st;
}

static void bad_estimates_are_flagged_and_ignored(void)
{
    const osa_real bad[] = { (osa_real)NAN, (osa_real)INFINITY, -(osa_real)INFINITY, OSA_R(1e30),
                             OSA_R(-200.0) };
    osa_params p, p0;
    osa_real U0[4], U[4], Unom[4];
    unsigned st;
    int k, i;
    osa_params_default(&p);
    p.offset_free = 1;
    p0 = p;
    p0.offset_free = 0;
    st = tick_with(&p, OSA_R(0.0), OSA_R(0.0), U0);
    CHECK(st == 0 || !(st & OSA_STATUS_DISTURBANCE_IGNORED), "zero estimate: status %x", st);
    tick_with(&p0, OSA_R(0.0), OSA_R(0.0), Unom);
    for (k = 0; k < (int)(sizeof bad / sizeof bad[0]); k++) {
        st = tick_with(&p, bad[k], OSA_R(0.0), U);
        CHECK(st & OSA_STATUS_DISTURBANCE_IGNORED, "force %g: status %x", (double)bad[k], st);
        for (i = 0; i < 4; i++)
            CHECK(U[i] == U0[i], "force %g: U%d = %g, not the zero-estimate %g", (double)bad[k],
                  i + 1, (double)U[i], (double)U0[i]);
        st = tick_with(&p, OSA_R(0.0), bad[k], U);
        CHECK(st & OSA_STATUS_DISTURBANCE_IGNORED, "torque %g: status %x", (double)bad[k], st);
        for (i = 0; i < 4; i++) CHECK(osa_isfinite(U[i]) && U[i] == U0[i], "torque: U%d", i + 1);
        /* offset_free = 0 never reads the fields */
        st = tick_with(&p0, bad[k], bad[k], U);
        CHECK(!(st & OSA_STATUS_DISTURBANCE_IGNORED), "nominal: status %x", st);
        for (i = 0; i < 4; i++) CHECK(U[i] == Unom[i], "nominal: U%d", i + 1);
    }
    /* a plausible estimate does change the command */
    tick_with(&p, OSA_R(-3.0), OSA_R(0.0), U);
    CHECK(U[0] > U0[0] + OSA_R(1.0), "a 3 N downward force asks for more thrust: %g vs %g",
          (double)U[0], (double)U0[0]);
}

static const check_case cases[] = {
    CASE(nominal_has_the_analytic_offset),
    CASE(offset_free_removes_it_without_integral),
    CASE(bad_estimates_are_flagged_and_ignored),
};

int main(void) { return check_run("test_core_offset_free", cases, CHECK_NCASES(cases)); }
