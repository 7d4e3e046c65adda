/* Second-order reference filter, model.md §2d:
 *   r'' = w^2 (target - r) - 2 zeta w r'
 * advanced over each tick by its exact discretisation (the target is held
 * over the tick). With e = r - target and A = [0 1; -w^2 -2 zeta w],
 *   [e; r'](t + dt) = expm(A dt) [e; r'](t),
 *   expm(A dt) = e^(s dt) [C I + S (A - s I)],  s = -zeta w,
 * where C, S are cos(nu dt), sin(nu dt)/nu for zeta < 1 (nu = w sqrt(1 - zeta^2)),
 * cosh(mu dt), sinh(mu dt)/mu for zeta > 1 (mu = w sqrt(zeta^2 - 1)) and 1, dt
 * at zeta = 1. Every branch is bounded for any w dt > 0, so the filter has no
 * stability limit (one RK4 step per tick diverged once w dt > 2.785). */
#include "osampc/ref_filter.h"
#include "osampc/angle.h"

void osa_ref_filter_init(osa_ref_filter *f, osa_real zeta, osa_real omega, osa_real value)
{
    f->zeta = zeta;
    f->omega = omega;
    f->value = value;
    f->rate = OSA_R(0.0);
    f->cached_dt = -OSA_R(1.0); /* no tick has a negative length: nothing cached */
    f->cached_zeta = f->cached_omega = f->cached_C = f->cached_S = OSA_R(0.0);
}

osa_real osa_ref_filter_accel(const osa_ref_filter *f, osa_real target)
{
    if (f->omega <= OSA_R(0.0)) return OSA_R(0.0);
    return f->omega * f->omega * (target - f->value) - OSA_R(2.0) * f->zeta * f->omega * f->rate;
}

/* e^(s dt) C and e^(s dt) S of the header comment, for zeta >= 0, w > 0, dt >= 0. */
static void decay_terms(osa_real zeta, osa_real w, osa_real dt, osa_real *Cs, osa_real *Ss)
{
    if (zeta < OSA_R(1.0)) {
        osa_real nu = w * osa_sqrt((OSA_R(1.0) - zeta) * (OSA_R(1.0) + zeta));
        osa_real y = nu * dt, E = osa_exp(-zeta * w * dt);
        *Cs = E * osa_cos(y);
        *Ss = (y > OSA_R(0.0)) ? E * osa_sin(y) / nu : E * dt; /* sin(y)/nu -> dt as nu -> 0 */
    } else if (zeta > OSA_R(1.0)) {
        osa_real root = osa_sqrt((zeta - OSA_R(1.0)) * (zeta + OSA_R(1.0)));
        osa_real mu = w * root, x = mu * dt;
        if (x <= OSA_R(20.0)) {
            /* cosh and sinh through expm1: no cancellation for small mu dt */
            osa_real E = osa_exp(-zeta * w * dt);
            osa_real ep = osa_expm1(x), en = osa_expm1(-x);
            *Cs = E * (OSA_R(1.0) + OSA_R(0.5) * (ep + en));
            *Ss = (x > OSA_R(0.0)) ? E * OSA_R(0.5) * (ep - en) / mu : E * dt;
        } else {
            /* the two real eigenvalues, the slow one written without cancellation;
             * e^(s dt) cosh would overflow times underflow here */
            osa_real a = osa_exp(-w * dt / (zeta + root)), b = osa_exp(-w * dt * (zeta + root));
            *Cs = OSA_R(0.5) * (a + b);
            *Ss = OSA_R(0.5) * (a - b) / mu;
        }
    } else {
        osa_real E = osa_exp(-w * dt);
        *Cs = E;
        *Ss = E * dt;
    }
}

void osa_ref_filter_prepare(osa_ref_filter *f, osa_real dt)
{
    if (dt != f->cached_dt || f->zeta != f->cached_zeta || f->omega != f->cached_omega) {
        decay_terms(f->zeta, f->omega, dt, &f->cached_C, &f->cached_S);
        f->cached_dt = dt;
        f->cached_zeta = f->zeta;
        f->cached_omega = f->omega;
    }
}

void osa_ref_filter_step(osa_ref_filter *f, osa_real target, osa_real dt)
{
    osa_real zw, e, v, Cs, Ss;
    if (f->omega <= OSA_R(0.0)) { /* pass-through: the reference jumps to the target */
        f->value = target;
        f->rate = OSA_R(0.0);
        return;
    }
    zw = f->zeta * f->omega;
    e = f->value - target;
    v = f->rate;
    osa_ref_filter_prepare(f, dt);
    Cs = f->cached_C;
    Ss = f->cached_S;
    f->value = target + Cs * e + Ss * (zw * e + v);
    f->rate = Cs * v - Ss * (f->omega * f->omega * e + zw * v);
}

void osa_ref_targets(const osa_ref_filter ref[4], const osa_real pos[3], osa_real yaw,
                     osa_real target[4])
{
    int i;
    osa_real turn = yaw - ref[3].value;
    for (i = 0; i < 3; i++) target[i] = pos[i];
    /* yaw itself when it is within half a turn (no rounding of a set-point that needs no wrap) */
    target[3] = (turn > OSA_PI || turn <= -OSA_PI) ? ref[3].value + osa_wrap_angle(turn) : yaw;
}
