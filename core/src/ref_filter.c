/* Second-order reference filter, SPEC §2d:
 *   r'' = w^2 (target - r) - 2 zeta w r'
 * integrated with one RK4 step per tick (error O((w dt)^5), 3e-9 for the
 * paper's w = 2 rad/s at 100 Hz). */
#include "osampc/ref_filter.h"

void osa_ref_filter_init(osa_ref_filter *f, osa_real zeta, osa_real omega, osa_real value)
{
    f->zeta = zeta;
    f->omega = omega;
    f->value = value;
    f->rate = OSA_R(0.0);
}

static osa_real accel(osa_real zeta, osa_real omega, osa_real target, osa_real r, osa_real v)
{
    return omega * omega * (target - r) - OSA_R(2.0) * zeta * omega * v;
}

osa_real osa_ref_filter_accel(const osa_ref_filter *f, osa_real target)
{
    if (f->omega <= OSA_R(0.0)) return OSA_R(0.0);
    return accel(f->zeta, f->omega, target, f->value, f->rate);
}

void osa_ref_filter_step(osa_ref_filter *f, osa_real target, osa_real dt)
{
    osa_real r = f->value, v = f->rate, z = f->zeta, w = f->omega;
    osa_real k1r, k1v, k2r, k2v, k3r, k3v, k4r, k4v, hdt;
    if (w <= OSA_R(0.0)) { /* pass-through: the reference jumps to the target */
        f->value = target;
        f->rate = OSA_R(0.0);
        return;
    }
    hdt = OSA_R(0.5) * dt;
    k1r = v;               k1v = accel(z, w, target, r, v);
    k2r = v + hdt * k1v;   k2v = accel(z, w, target, r + hdt * k1r, v + hdt * k1v);
    k3r = v + hdt * k2v;   k3v = accel(z, w, target, r + hdt * k2r, v + hdt * k2v);
    k4r = v + dt * k3v;    k4v = accel(z, w, target, r + dt * k3r, v + dt * k3v);
    f->value = r + dt / OSA_R(6.0) * (k1r + OSA_R(2.0) * k2r + OSA_R(2.0) * k3r + k4r);
    f->rate = v + dt / OSA_R(6.0) * (k1v + OSA_R(2.0) * k2v + OSA_R(2.0) * k3v + k4v);
}
