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
static int batch_chunk(osa_controller *const c[], const osa_measurement m[],
                       const osa_setpoint sp[], osa_real dt, osa_output out[], int n)
{
    osa_real target[OSA_BATCH_LANES][4], Ufree[OSA_BATCH_LANES][4], U[OSA_BATCH_LANES][4];
    osa_real tilt = OSA_R(0.0), sin_tilt = OSA_R(0.0);
    prediction pr[OSA_BATCH_LANES];
    disturbance d[OSA_BATCH_LANES];
    tick_trig tr[OSA_BATCH_LANES];
    unsigned status[OSA_BATCH_LANES];
    int lane[OSA_BATCH_LANES], fallback[OSA_BATCH_LANES], ok[OSA_BATCH_LANES];
    int n_lanes = 0, n_fallback = 0, i, k, l;

    /* Step 1: who is in the batch; the targets, the references at t (osa_update). */
    for (l = 0; l < n; l++)
        if (osa_batch_covers(c[l]) && setpoint_finite(&sp[l]) &&
            measurement_and_dt_valid(&m[l], dt))
            lane[n_lanes++] = l;
        else
            fallback[n_fallback++] = l;
    for (k = 0; k < n_lanes; k++) {
        l = lane[k];
        osa_ref_targets(c[l]->ref, sp[l].pos, sp[l].yaw, target[k]);
        read_references(c[l], target[k], 1, &out[l]);
        status[k] = disturbance_of(&c[l]->p, &m[l], &d[k]);
    }
    /* The trigonometry; sin(max_tilt) once for a run of vehicles with the same max_tilt. */
    for (k = 0; k < n_lanes; k++) {
        l = lane[k];
        if (k == 0 || c[l]->p.max_tilt != tilt) {
            tilt = c[l]->p.max_tilt;
            sin_tilt = osa_sin(tilt);
        }
        trig_of(&m[l], sin_tilt, &tr[k]);
    }
    /* Steps 2 to 5: the rows, the thrust, the position law, the command. */
    for (k = 0; k < n_lanes; k++) {
        osa_real F;
        l = lane[k];
        for (i = 0; i < 5; i++) {
            pr[k].c[i] = OSA_R(0.0);
            pr[k].B[i][0] = pr[k].B[i][1] = pr[k].B[i][2] = pr[k].B[i][3] = OSA_R(0.0);
        }
        status[k] |= altitude_rows(c[l], &m[l], &out[l], &d[k], &tr[k], &pr[k]);
        F = thrust_for_position_loop(c[l], &pr[k], &d[k]);
        status[k] |= attitude_references(&c[l]->p, &m[l], &d[k], &tr[k], F, &out[l]);
        attitude_rows(c[l], &m[l], target[k], 1, &out[l], &d[k], &tr[k], &pr[k]);
        ok[k] = separable_command(&c[l]->p, &pr[k], Ufree[k], U[k]);
    }
    /* Step 6 and the references' step to t + dt; a failed step 5 is osa_update's
     * safe command, which it makes from the controller as it was. */
    for (k = 0; k < n_lanes; k++) {
        l = lane[k];
        if (!ok[k]) {
            fallback[n_fallback++] = l;
            continue;
        }
        apply_command(c[l], &m[l], U[k], Ufree[k], dt, status[k], &out[l]);
        advance_references(c[l], target[k], dt);
    }
    for (k = 0; k < n_fallback; k++) {
        l = fallback[k];
        osa_update(c[l], &m[l], &sp[l], dt, &out[l]);
    }
    return n_fallback;
}

int osa_update_batch(osa_controller *const c[], const osa_measurement m[], const osa_setpoint sp[],
                     osa_real dt, osa_output out[], int n)
{
    int l, done = 0;
    for (l = 0; l < n; l += OSA_BATCH_LANES) {
        const int lanes = n - l < OSA_BATCH_LANES ? n - l : OSA_BATCH_LANES;
        done += batch_chunk(c + l, m + l, sp + l, dt, out + l, lanes);
    }
    return done;
}
