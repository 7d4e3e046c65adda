/* Records the replay vectors of the Cortex-M4F test from the HOST float build
 * of the core: the float controller flies the simulator's plant in the three
 * cases of replay.c, and every tick's measurement, setpoint, dt, U and status
 * (and for the flight case the land detector's output and the estimator's
 * status) is written to a C source file (hex float literals, exact) that the M4F test
 * binary is built with. Linked with reference_math.c it records the reference
 * vector set, without it the native one.   usage: record_vectors OUT.c */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "../c/sim_vehicle.h"
#include "replay.h"
#include "osampc/estimation.h"

#define MAX_TICKS 4000

typedef struct {
    int which;
    osa_controller ctrl;
    osa_estimator est;  /* REPLAY_FLIGHT */
    osa_real U_held[4]; /* REPLAY_FLIGHT: the command of the tick before */
    const osa_sim *sim; /* the flight (one vehicle): its land detector's state */
    replay_tick *ticks;
    long n;
} recorder;

/* osa_sim_control_fn: run the float core and keep what went in and came out. */
static unsigned record_tick(void *ctx, size_t vehicle, const osa_measurement *m,
                            const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    recorder *r = ctx;
    replay_tick *t;
    unsigned status;
    int k;
    (void)vehicle;
    if (r->n >= MAX_TICKS) {
        fprintf(stderr, "record_vectors: more than %d ticks\n", MAX_TICKS);
        exit(1);
    }
    t = &r->ticks[r->n];
    t->landed = t->est_status = 0;
    if (r->which == REPLAY_FLIGHT) {
        t->landed =
            (unsigned)osa_sim_on_ground(r->sim, r->sim->state[OSA_S_Z], r->sim->state[OSA_S_VZ]);
        status = replay_flight_tick(&r->est, &r->ctrl, r->n, m, t->landed, sp, dt, r->U_held, out,
                                    &t->est_status);
        for (k = 0; k < 4; k++) r->U_held[k] = out->U[k];
    } else {
        status = osa_update(&r->ctrl, m, sp, dt, out);
    }
    r->n++;
    for (k = 0; k < 3; k++) {
        t->pos[k] = m->pos[k];
        t->vel[k] = m->vel[k];
        t->euler[k] = m->euler[k];
        t->euler_rate[k] = m->euler_rate[k];
        t->sp_pos[k] = sp->pos[k];
    }
    t->sp_yaw = sp->yaw;
    t->dt = dt;
    for (k = 0; k < 4; k++) t->U[k] = out->U[k];
    t->status = status;
    return status;
}

static void fly(int which, recorder *r)
{
    static const double mission_t[3] = { 0.0, 10.0, 25.0 };
    static const double mission_sp[3][4] = { { -1.0, -1.0, 4.0, 0.0 },
                                             { 0.0, 0.0, 4.0, 0.0 },
                                             { 0.0, 0.0, 0.5, 0.0 } };
    static const double lateral_t[2] = { 0.0, 8.0 };
    static const double lateral_sp[2][4] = { { 0.0, 0.0, 2.0, 0.0 }, { 0.0, 6.0, 2.0, 0.0 } };
    osa_sim_config cfg = { 0 };
    osa_sim_vehicle v;
    osa_params p;
    osa_sim s;
    double state[OSA_SIM_NSTATE], u_hold[4];
    uint64_t rng[4];
    long n_ticks;
    int k;

    if (which != REPLAY_ROTOR) { /* scenarios/paper-mission-feasible.toml */
        os4_vehicle(&v, 0.0, 346.2);
        v.payload = 6.0;
        v.payload_release_time = 20.0;
        cfg.plant = OSA_PLANT_PAPER;
        cfg.dt_plant = 0.01;
        cfg.plant_steps_per_tick = 1;
        cfg.wind = OSA_WIND_PAPER;
        for (k = 0; k < 12; k++) cfg.noise_sigma[k] = 0.1; /* variance 0.01 */
        cfg.n_setpoints = 3;
        cfg.setpoint_time = mission_t;
        cfg.setpoint_value = &mission_sp[0][0];
        n_ticks = which == REPLAY_BOX ? 4000 : 3000; /* 40 s; the flight to 30 s (flash) */
    } else {                                         /* scenarios/heavy-lateral-rotor.toml */
        os4_vehicle(&v, 0.02, 346.2);
        v.payload = 6.5;
        cfg.plant = OSA_PLANT_RIGID;
        cfg.dt_plant = 0.001;
        cfg.plant_steps_per_tick = 10;
        cfg.wind = OSA_WIND_NONE;
        cfg.n_setpoints = 2;
        cfg.setpoint_time = lateral_t;
        cfg.setpoint_value = &lateral_sp[0][0];
        n_ticks = 2000; /* 20 s */
    }
    cfg.ground = 1;
    for (k = 0; k < 3; k++) v.initial_pos[k] = (double)replay_start_pos[k];
    v.initial_yaw = (double)replay_start_yaw;

    replay_params(which, &p);
    osa_init(&r->ctrl, &p);
    osa_reset(&r->ctrl, replay_start_pos, replay_start_yaw);
    if (which == REPLAY_FLIGHT) {
        osa_estimator_params ep;
        replay_estimator_params(&ep);
        osa_estimator_init(&r->est, &ep);
    }
    r->which = which;
    r->n = 0;
    r->sim = &s;
    if (osa_sim_init(&s, &cfg, 1, &v, NULL, state, u_hold, rng, 1) != 0) {
        fprintf(stderr, "record_vectors: osa_sim_init failed\n");
        exit(1);
    }
    osa_sim_set_controller(&s, record_tick, r);
    if (osa_sim_run(&s, n_ticks, NULL) != 0 || r->n != n_ticks) {
        fprintf(stderr, "record_vectors: osa_sim_run failed\n");
        exit(1);
    }
}

/* %a of the float (exact), as a float literal. */
static void put_real(FILE *f, osa_real x)
{
    if (!isfinite(x)) {
        fprintf(stderr, "record_vectors: non-finite value in a vector\n");
        exit(1);
    }
    fprintf(f, "%af,", (double)x);
}

static void put_reals(FILE *f, const osa_real *x, int n)
{
    int k;
    fputc('{', f);
    for (k = 0; k < n; k++) put_real(f, x[k]);
    fputs("},", f);
}

int main(int argc, char **argv)
{
    static const char *names[REPLAY_N_CASES] = { "box", "rotor", "flight" };
    static replay_tick ticks[MAX_TICKS];
    long n_ticks[REPLAY_N_CASES];
    recorder r;
    FILE *f;
    int which;
    long i;

    if (argc != 2) {
        fprintf(stderr, "usage: record_vectors OUT.c\n");
        return 2;
    }
#ifndef OSA_SINGLE
#error "the vectors come from the float build of the core (OSA_SINGLE)"
#endif
    f = fopen(argv[1], "w");
    if (!f) {
        perror(argv[1]);
        return 1;
    }
    fprintf(f, "/* Generated by tests/embedded/record_vectors.c from the host float build. */\n"
               "#include \"replay.h\"\n");
    r.ticks = ticks;
    for (which = 0; which < REPLAY_N_CASES; which++) {
        fly(which, &r);
        fprintf(f, "static const replay_tick %s_ticks[%ld] = {\n", names[which], r.n);
        for (i = 0; i < r.n; i++) {
            const replay_tick *t = &ticks[i];
            fputc('{', f);
            put_reals(f, t->pos, 3);
            put_reals(f, t->vel, 3);
            put_reals(f, t->euler, 3);
            put_reals(f, t->euler_rate, 3);
            put_reals(f, t->sp_pos, 3);
            put_real(f, t->sp_yaw);
            put_real(f, t->dt);
            put_reals(f, t->U, 4);
            fprintf(f, "%uu,%uu,%uu},\n", t->status, t->landed, t->est_status);
        }
        fprintf(f, "};\n");
        n_ticks[which] = r.n;
        printf("record_vectors: %s: %ld ticks\n", names[which], r.n);
    }
    fprintf(f, "const replay_case replay_cases[REPLAY_N_CASES] = {\n");
    for (which = 0; which < REPLAY_N_CASES; which++)
        fprintf(f, "    {\"%s\", %s_ticks, %ld},\n", names[which], names[which], n_ticks[which]);
    fprintf(f, "};\n");
    return fclose(f) == 0 ? 0 : 1;
}
