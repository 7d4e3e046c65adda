/* The OSA tick batched across vehicles (osa_batch.h). A chunk of up to OSA_BATCH_LANES
 * vehicles goes through the statements of osa_update (osa_tick.h) stage by stage: the
 * inputs and references of every vehicle, then the trigonometry of every vehicle, then the
 * prediction and the command, then the integral, the outputs and the references' step.
 * The vehicles are independent (distinct controllers), so this order gives each the bits
 * of its own osa_update; what it saves is the work osa_update repeats per call for
 * vehicles that share it (sin(max_tilt)), and the independent libm calls of several
 * vehicles overlap in the pipeline. Vehicles outside osa_batch_covers, and any that would
 * take a safe command this tick, run osa_update itself, whose statements are the same:
 * a safe command is decided before anything of the controller is written. */
#include "osampc/osa_batch.h"
#include "osa_tick.h"

int osa_batch_covers(const osa_controller *c) { return !c->params_bad && separable_weights(&c->p); }

/* One chunk, n <= OSA_BATCH_LANES. Returns the number of vehicles given to osa_update. */
static int batch_chunk(osa_controller *const c[], const osa_measurement *const m[],
                       const osa_setpoint *const sp[], osa_real dt, osa_output *const out[], int n)
{
    osa_real tilt = OSA_R(0.0), sin_tilt = OSA_R(0.0);
    int fallback[OSA_BATCH_LANES], n_fallback = 0, l;
    for (l = 0; l < n; l++) {
        osa_controller *cl = c[l];
        prediction pr = { { OSA_R(0.0) }, { { OSA_R(0.0) } } };
        disturbance d;
        tick_trig tr;
        osa_real target[4], Ufree[4], U[4], F;
        unsigned status;
        if (!cl->separable || !setpoint_finite(sp[l]) || !measurement_and_dt_valid(m[l], dt)) {
            fallback[n_fallback++] = l;
            continue;
        }
        if (cl->p.max_tilt != tilt || l == 0) {
            tilt = cl->p.max_tilt;
            sin_tilt = osa_sin(tilt);
        }
        osa_ref_targets(cl->ref, sp[l]->pos, sp[l]->yaw, target);
        read_references(cl, target, 1, out[l]);
        status = disturbance_of(&cl->p, m[l], &d);
        trig_of(m[l], sin_tilt, &tr);
        status |= altitude_rows(cl, m[l], out[l], &d, &tr, &pr);
        F = thrust_for_position_loop(cl, &pr, &d);
        status |= attitude_references(&cl->p, m[l], &d, &tr, F, out[l]);
        attitude_rows(cl, m[l], target, 1, out[l], &d, &tr, &pr);
        if (!separable_command(&cl->p, &pr, Ufree, U)) {
            fallback[n_fallback++] = l;
            continue;
        }
        apply_command(cl, m[l], U, Ufree, dt, status, out[l]);
        advance_references(cl, target, dt);
    }
    for (l = 0; l < n_fallback; l++)
        osa_update(c[fallback[l]], m[fallback[l]], sp[fallback[l]], dt, out[fallback[l]]);
    return n_fallback;
}

int osa_update_batch(osa_controller *const c[], const osa_measurement *const m[],
                     const osa_setpoint *const sp[], osa_real dt, osa_output *const out[], int n)
{
    int l, done = 0;
    for (l = 0; l < n; l += OSA_BATCH_LANES) {
        const int lanes = n - l < OSA_BATCH_LANES ? n - l : OSA_BATCH_LANES;
        done += batch_chunk(c + l, m + l, sp + l, dt, out + l, lanes);
    }
    return done;
}
