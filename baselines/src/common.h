/* Helpers shared by the baseline controllers (internal). */
#ifndef OSAMPC_BASELINES_COMMON_H
#define OSAMPC_BASELINES_COMMON_H

#include <math.h>
#include "osampc/angle.h"
#include "osampc/osa.h"

#ifdef OSA_SINGLE
#define bl_atan2 atan2f
#else
#define bl_atan2 atan2
#endif

static inline int bl_fin(osa_real v) { return osa_isfinite(v) ? 1 : 0; }

static inline int bl_inputs_finite(const osa_measurement *m, const osa_setpoint *sp, osa_real dt)
{
    int k;
    if (!bl_fin(dt) || !(dt > OSA_R(0.0))) return 0;
    for (k = 0; k < 3; k++)
        if (!bl_fin(m->pos[k]) || !bl_fin(m->vel[k]) || !bl_fin(m->euler[k]) ||
            !bl_fin(m->euler_rate[k]) || !bl_fin(sp->pos[k]))
            return 0;
    return bl_fin(sp->yaw);
}

/* osa_vehicle_check, and g > 0: the baselines divide by g (tilt feed-forward, integral limit). */
static inline int bl_vehicle_ok(const osa_vehicle *v)
{
    return osa_vehicle_check(v) == OSA_VEHICLE_OK && v->gravity > OSA_R(0.0);
}

static inline int bl_box_ok(const osa_real lo[4], const osa_real hi[4])
{
    int k;
    for (k = 0; k < 4; k++)
        if (!bl_fin(lo[k]) || !bl_fin(hi[k]) || !(lo[k] < hi[k])) return 0;
    return 1;
}

static inline int bl_filters_ok(const osa_real zeta[4], const osa_real omega[4])
{
    int k;
    for (k = 0; k < 4; k++)
        if (!bl_fin(zeta[k]) || !(zeta[k] > OSA_R(0.0)) || !bl_fin(omega[k])) return 0;
    return 1;
}

/* The parameter checks after the gains, common to both baselines: 4 if the
 * tilt limit is outside (0, pi/2), 5 if a reference filter is invalid, 6 if
 * the box is; 0 if all are valid. */
static inline int bl_check_limits(osa_real max_tilt, const osa_real zeta[4],
                                  const osa_real omega[4], const osa_real lo[4],
                                  const osa_real hi[4])
{
    if (!(max_tilt > OSA_R(0.0)) || !(max_tilt < OSA_R(1.5707963))) return 4;
    if (!bl_filters_ok(zeta, omega)) return 5;
    if (!bl_box_ok(lo, hi)) return 6;
    return 0;
}

/* What every baseline shares with OSA's defaults: fills *osa with osa_params_default
 * (the baselines take their horizons, tilt limit and clamps from it) and copies its
 * OS4 model, reference filters and paper box. */
static inline void bl_common_defaults(osa_params *osa, osa_vehicle *model, osa_real zeta[4],
                                      osa_real omega[4], osa_real U_min[4], osa_real U_max[4])
{
    int k;
    osa_params_default(osa);
    *model = osa->model;
    for (k = 0; k < 4; k++) {
        zeta[k] = osa->ref_zeta[k];
        omega[k] = osa->ref_omega[k];
        U_min[k] = osa->U_min[k];
        U_max[k] = osa->U_max[k];
    }
}

/* Safe command: last valid thrust, zero torques, clamped to the box. */
static inline void bl_safe_command(const osa_real U_last[4], const osa_real lo[4],
                                   const osa_real hi[4], osa_output *out)
{
    int k;
    out->U[0] = osa_clamp(bl_fin(U_last[0]) ? U_last[0] : lo[0], lo[0], hi[0]);
    for (k = 1; k < 4; k++) out->U[k] = osa_clamp(OSA_R(0.0), lo[k], hi[k]);
    for (k = 0; k < 4; k++) out->U_free[k] = out->U[k];
}

/* Reset of the reference filters: x, y, z at pos, psi at yaw (a non-finite
 * value starts at 0). */
static inline void bl_reset_refs(osa_ref_filter ref[4], const osa_real zeta[4],
                                 const osa_real omega[4], const osa_real pos[3], osa_real yaw)
{
    int k;
    for (k = 0; k < 3; k++)
        osa_ref_filter_init(&ref[k], zeta[k], omega[k], bl_fin(pos[k]) ? pos[k] : OSA_R(0.0));
    osa_ref_filter_init(&ref[3], zeta[3], omega[3], bl_fin(yaw) ? yaw : OSA_R(0.0));
}

/* Reset of the last command: hover thrust (clamped to the box when the
 * parameters are valid), zero torques. */
static inline void bl_reset_command(osa_real U_last[4], const osa_vehicle *model,
                                    unsigned params_bad, const osa_real lo[4], const osa_real hi[4])
{
    int k;
    U_last[0] = model->mass * model->gravity;
    for (k = 1; k < 4; k++) U_last[k] = OSA_R(0.0);
    if (params_bad == 0) U_last[0] = osa_clamp(U_last[0], lo[0], hi[0]);
}

/* The early returns of update(): bad parameters give the zero command;
 * non-finite inputs the safe command, with the filters' current references. */
static inline unsigned bl_bad_params(osa_output *out)
{
    const osa_real z[4] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    bl_safe_command(z, z, z, out);
    out->status = OSA_STATUS_BAD_PARAMS;
    return out->status;
}

/* The filters advanced to t + dt towards the set-point, the yaw the short way:
 * on every tick with a finite set-point and a valid dt, also when the
 * measurement is not finite (as OSA's, docs/decisions.md "Faults"). */
static inline void bl_advance_refs(osa_ref_filter ref[4], const osa_setpoint *sp, osa_real dt)
{
    osa_real target[4];
    int k;
    if (!bl_fin(dt) || !(dt > OSA_R(0.0)) || !bl_fin(sp->yaw)) return;
    for (k = 0; k < 3; k++)
        if (!bl_fin(sp->pos[k])) return;
    osa_ref_targets(ref, sp->pos, sp->yaw, target);
    for (k = 0; k < 4; k++) osa_ref_filter_step(&ref[k], target[k], dt);
}

static inline unsigned bl_nonfinite_input(osa_ref_filter ref[4], const osa_real U_last[4],
                                          const osa_real lo[4], const osa_real hi[4],
                                          const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    int k;
    bl_safe_command(U_last, lo, hi, out);
    for (k = 0; k < 3; k++) out->ref_pos[k] = ref[k].value;
    out->ref_euler[2] = ref[3].value;
    out->status = OSA_STATUS_NONFINITE_INPUT;
    bl_advance_refs(ref, sp, dt);
    return out->status;
}

/* The filters' references (value r, rate rv, acceleration ra) towards the
 * set-point target = (x, y, z, psi), the yaw the short way (osa_ref_targets). */
static inline void bl_read_refs(const osa_ref_filter ref[4], const osa_setpoint *sp,
                                osa_real target[4], osa_real r[4], osa_real rv[4], osa_real ra[4])
{
    int k;
    osa_ref_targets(ref, sp->pos, sp->yaw, target);
    for (k = 0; k < 4; k++) {
        r[k] = ref[k].value;
        rv[k] = ref[k].rate;
        ra[k] = osa_ref_filter_accel(&ref[k], target[k]);
    }
}

/* The command (clamped U, free Uf) and the position references into out. */
static inline void bl_write_output(const osa_real U[4], const osa_real Uf[4], const osa_real r[4],
                                   const osa_real rv[4], const osa_real ra[4], osa_output *out)
{
    int k;
    for (k = 0; k < 4; k++) {
        out->U[k] = U[k];
        out->U_free[k] = Uf[k];
    }
    for (k = 0; k < 3; k++) {
        out->ref_pos[k] = r[k];
        out->ref_vel[k] = rv[k];
        out->ref_acc[k] = ra[k];
    }
}

#endif
