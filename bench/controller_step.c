/* ns per OSA cascade step (osa_update), and per vehicle of the tick batched across
 * OSA_BATCH_LANES vehicles (osa_update_batch), against a named reference measured
 * in the same run: the floor every controller pays to turn U into rotor
 * speeds (inverse mixer and four square roots). Process CPU time: on a shared machine the
 * figure is what the work costs, not how long the scheduler left it waiting. Built and
 * run by bench/bench_controller.py; prints "name ns_per_call" lines. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "osampc/osa.h"
#include "osampc/osa_batch.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define N_INPUTS 1024

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 2000000, k;
    static osa_measurement meas[N_INPUTS];
    osa_params p;
    osa_controller c;
    osa_setpoint sp = { { OSA_R(-1.0), OSA_R(-1.0), OSA_R(4.0) }, OSA_R(0.0) };
    osa_output out;
    osa_real sink = 0;
    double t0, t_osa, t_ref;
    int i, mode;

    /* A stream of plausible flight states (slow sinusoids with wobble). */
    for (i = 0; i < N_INPUTS; i++) {
        double t = 0.01 * i;
        meas[i].pos[0] = (osa_real)(-1.0 + 0.3 * sin(0.7 * t));
        meas[i].pos[1] = (osa_real)(-1.0 + 0.3 * cos(0.5 * t));
        meas[i].pos[2] = (osa_real)(4.0 + 0.1 * sin(1.3 * t));
        meas[i].vel[0] = (osa_real)(0.2 * cos(0.7 * t));
        meas[i].vel[1] = (osa_real)(-0.15 * sin(0.5 * t));
        meas[i].vel[2] = (osa_real)(0.13 * cos(1.3 * t));
        meas[i].euler[0] = (osa_real)(0.05 * sin(3.1 * t));
        meas[i].euler[1] = (osa_real)(0.04 * cos(2.9 * t));
        meas[i].euler[2] = (osa_real)(0.02 * sin(0.9 * t));
        meas[i].euler_rate[0] = (osa_real)(0.155 * cos(3.1 * t));
        meas[i].euler_rate[1] = (osa_real)(-0.116 * sin(2.9 * t));
        meas[i].euler_rate[2] = (osa_real)(0.018 * cos(0.9 * t));
    }
    for (mode = 0; mode < 2; mode++) {
        osa_params_default(&p);
        p.U_max[0] = OSA_R(15.0);
        p.constraints = mode ? OSA_CONSTRAINTS_ROTOR : OSA_CONSTRAINTS_BOX;
        p.omega_max = OSA_R(346.2);
        osa_init(&c, &p);
        t0 = now();
        for (k = 0; k < n; k++) {
            osa_update(&c, &meas[k & (N_INPUTS - 1)], &sp, OSA_R(0.01), &out);
            sink += out.U[1];
        }
        t_osa = now() - t0;
        printf("%s %.2f\n", mode ? "osa_update_rotor" : "osa_update_box", 1e9 * t_osa / (double)n);
    }
    {
        /* the same stream, OSA_BATCH_LANES vehicles a call, each lane its own input */
        static osa_controller lanes[OSA_BATCH_LANES];
        osa_controller *lane[OSA_BATCH_LANES];
        const osa_measurement *bm[OSA_BATCH_LANES];
        const osa_setpoint *bsp[OSA_BATCH_LANES];
        osa_output bout[OSA_BATCH_LANES], *bout_of[OSA_BATCH_LANES];
        long calls = n / OSA_BATCH_LANES;
        osa_params_default(&p);
        p.U_max[0] = OSA_R(15.0);
        p.omega_max = OSA_R(346.2);
        for (i = 0; i < OSA_BATCH_LANES; i++) {
            osa_init(&lanes[i], &p);
            lane[i] = &lanes[i];
            bsp[i] = &sp;
            bout_of[i] = &bout[i];
        }
        t0 = now();
        for (k = 0; k < calls; k++) {
            for (i = 0; i < OSA_BATCH_LANES; i++)
                bm[i] = &meas[(k * OSA_BATCH_LANES + i) & (N_INPUTS - 1)];
            osa_update_batch(lane, bm, bsp, OSA_R(0.01), bout_of, OSA_BATCH_LANES);
            sink += bout[0].U[1];
        }
        t_osa = now() - t0;
        printf("osa_update_batch_box %.2f\n", 1e9 * t_osa / (double)(calls * OSA_BATCH_LANES));
        {
            /* the block that holds the same controllers over all the ticks (a simulator's
             * group of vehicles): the tick alone, no gather or scatter of the controllers */
            static osa_block blk;
            osa_block_measurement bmeas;
            osa_block_output bo;
            int j;
            osa_block_load(&blk, lane, OSA_BATCH_LANES);
            t0 = now();
            for (k = 0; k < calls; k++) {
                for (i = 0; i < OSA_BATCH_LANES; i++) {
                    const osa_measurement *mi = &meas[(k * OSA_BATCH_LANES + i) & (N_INPUTS - 1)];
                    for (j = 0; j < 3; j++) {
                        bmeas.pos[j][i] = mi->pos[j];
                        bmeas.vel[j][i] = mi->vel[j];
                        bmeas.euler[j][i] = mi->euler[j];
                        bmeas.euler_rate[j][i] = mi->euler_rate[j];
                    }
                }
                osa_block_update(&blk, &bmeas, bsp, OSA_R(0.01), &bo);
                sink += bo.U[1][0];
            }
            t_osa = now() - t0;
            osa_block_store(&blk);
            printf("osa_block_update_box %.2f\n", 1e9 * t_osa / (double)(calls * OSA_BATCH_LANES));
        }
    }
    {
        osa_real U[4] = { OSA_R(12.0), OSA_R(0.1), OSA_R(-0.1), OSA_R(0.01) }, w[4];
        t0 = now();
        for (k = 0; k < n; k++) {
            U[1] = meas[k & (N_INPUTS - 1)].euler[0];
            osa_mixer_inverse(&c.mixer, U, w);
            for (i = 0; i < 4; i++) sink += osa_sqrt(w[i] > 0 ? w[i] : 0);
        }
        t_ref = now() - t0;
        printf("reference_mixer_inverse_sqrt %.2f\n", 1e9 * t_ref / (double)n);
    }
    fprintf(stderr, "(checksum %g)\n", (double)sink);
    return 0;
}
