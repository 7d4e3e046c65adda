/* The OSA tick batched across vehicles (osa_batch.h).
 *
 * A chunk of up to OSA_BATCH_LANES vehicles is gathered into a structure of arrays, one
 * lane a vehicle, and the statements of osa_update's separable path (osa_tick.h: the
 * *_terms functions, which osa_update runs for its one vehicle) run over the lanes: the
 * trigonometry and arcsin lane by lane through libm, the rest as loops over all the lanes
 * that the compiler turns into vector code (IEEE operations without contraction give the
 * same bits in a vector register as in a scalar one). Lanes left empty by a short chunk
 * compute a copy of the first vehicle, and their results are dropped. Vehicles outside
 * osa_batch_covers, with bad input, or whose step 5 fails (osa_update's safe command) go
 * through osa_update itself: nothing of their controller has been written by then. */
/* The lane loops are vector code only if the compiler may evaluate a comparison or a
 * square root of a lane whatever the others do: no trapping math (the core sets no FP
 * exception traps), no errno from sqrt. Neither changes a result's bits (GCC). */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math", "no-math-errno")
#endif
#include "osampc/osa_batch.h"
#include "osa_tick.h"

#define NL OSA_BATCH_LANES

/* On x86-64 with GCC: the chunk is also built for AVX2 and AVX-512 and the best one
 * chosen at load time (as the simulator's kernels, sim/src/plant.h OSA_SIM_CLONES). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&                             \
    !defined(__SANITIZE_ADDRESS__) && !defined(OSA_BATCH_NO_CLONES)
#define OSA_BATCH_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define OSA_BATCH_CLONES
#endif

/* The lane statements inline into the loops over the lanes, so that those loops can be
 * vector code. */
#if defined(__GNUC__)
#define LANE_STATEMENTS static inline __attribute__((always_inline))
#else
#define LANE_STATEMENTS static inline
#endif

int osa_batch_covers(const osa_controller *c) { return c->separable != 0; }

/* A chunk's vehicles as arrays over the lanes [quantity][lane]. */
typedef struct {
    /* measurement */
    osa_real pos[3][NL], vel[3][NL], euler[3][NL], rate[3][NL];
    /* references at t, the yaw reference's rate and acceleration */
    osa_real ref_pos[3][NL], ref_vel[3][NL], ref_acc[3][NL], psi_ref[NL], psi_rate[NL], psi_acc[NL];
    /* controller state: e_z0, the net rotor speed of the last command */
    osa_real e_z0[NL], Omega_r[NL];
    /* parameters */
    osa_real hz[NL], h[3][NL], Qz[2][2][NL], Qa[3][NL], R[4][NL], hp[NL], Qp[2][2][NL],
        Rp[2][2][NL], U_min[4][NL], U_max[4][NL], limit[NL], A_inv[4][4][NL], omega_min[NL],
        omega_max[NL];
    tick_flags integral[NL], anti_windup[NL];
    /* model */
    osa_real mass[NL], gravity[NL], inertia[3][NL], J_r[NL], arm[NL];
    /* trigonometry */
    osa_real cos_phi[NL], cos_theta[NL], sin_psi[NL], cos_psi[NL], sin_tilt[NL];
    /* results */
    osa_real c[5][NL], bz[2][NL], F[NL], V[2][NL], euler_ref[2][NL], e[3][NL], de[3][NL];
    osa_real U[4][NL], Ufree[4][NL], w_box[4][NL];
    tick_flags status[NL], ok[NL];
} lanes;

/* Lane k from vehicle l: the inputs of the statements (step 1 of osa_update). */
static void gather(lanes *b, int k, const osa_controller *c, const osa_measurement *m,
                   const osa_real target[4], const osa_output *out)
{
    const osa_params *p = &c->p;
    int i, j;
    for (i = 0; i < 3; i++) {
        b->pos[i][k] = m->pos[i];
        b->vel[i][k] = m->vel[i];
        b->euler[i][k] = m->euler[i];
        b->rate[i][k] = m->euler_rate[i];
        b->ref_pos[i][k] = out->ref_pos[i];
        b->ref_vel[i][k] = out->ref_vel[i];
        b->ref_acc[i][k] = out->ref_acc[i];
        b->h[i][k] = p->h[1 + i];
        b->Qa[i][k] = p->Qbar[OSA_EBAR_PHI + i][OSA_EBAR_PHI + i];
        b->inertia[i][k] = p->model.inertia[i];
    }
    b->psi_ref[k] = out->ref_euler[2];
    b->psi_rate[k] = c->ref[3].rate;
    b->psi_acc[k] = osa_ref_filter_accel(&c->ref[3], target[3]);
    b->e_z0[k] = c->e_z0;
    b->Omega_r[k] = osa_mixer_net_rotor_speed(p->model.rotor, c->omega_last);
    b->hz[k] = p->h[OSA_Z];
    b->hp[k] = p->h_pos;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++) {
            b->Qz[i][j][k] = p->Qbar[i][j];
            b->Qp[i][j][k] = p->Q_pos[i][j];
            b->Rp[i][j][k] = p->R_pos[i][j];
        }
    for (i = 0; i < 4; i++) {
        b->R[i][k] = p->R[i][i];
        b->U_min[i][k] = p->U_min[i];
        b->U_max[i][k] = p->U_max[i];
        for (j = 0; j < 4; j++) b->A_inv[i][j][k] = c->mixer.A_inv[i][j];
    }
    b->limit[k] = p->integral_limit;
    b->integral[k] = (tick_flags)p->integral;
    b->anti_windup[k] = (tick_flags)p->anti_windup;
    b->omega_min[k] = p->omega_min;
    b->omega_max[k] = p->omega_max;
    b->mass[k] = p->model.mass;
    b->gravity[k] = p->model.gravity;
    b->J_r[k] = p->model.rotor_inertia;
    b->arm[k] = p->model.arm_length;
}

/* Steps 2 and 3 up to the tilt limit: altitude rows, thrust, position law. */
LANE_STATEMENTS void rows_and_position_law(lanes *b, int k)
{
    const osa_real zero2[2] = { OSA_R(0.0), OSA_R(0.0) };
    osa_real Qz[2][2], Qp[2][2], Rp[2][2], bz[2], cz[2], V[2], F;
    osa_real pos[2], ref_pos[2], vel[2], ref_vel[2], ref_acc[2];
    int i, j;
    for (i = 0; i < 2; i++) {
        for (j = 0; j < 2; j++) {
            Qz[i][j] = b->Qz[i][j][k];
            Qp[i][j] = b->Qp[i][j][k];
            Rp[i][j] = b->Rp[i][j][k];
        }
        pos[i] = b->pos[i][k];
        ref_pos[i] = b->ref_pos[i][k];
        vel[i] = b->vel[i][k];
        ref_vel[i] = b->ref_vel[i][k];
        ref_acc[i] = b->ref_acc[i][k];
    }
    b->status[k] =
        altitude_terms(b->e_z0[k], b->hz[k], b->mass[k], b->gravity[k], 0, OSA_R(0.0),
                       b->cos_phi[k], b->cos_theta[k], b->pos[2][k], b->ref_pos[2][k], b->vel[2][k],
                       b->ref_vel[2][k], b->ref_acc[2][k], &cz[0], &cz[1], &bz[0], &bz[1]);
    F = thrust_terms(b->R[0][k], 0, OSA_R(0.0), Qz, bz, cz, b->U_min[0][k], b->U_max[0][k]);
    position_terms(b->hp[k], F, b->mass[k], b->sin_psi[k], b->cos_psi[k], pos, ref_pos, vel,
                   ref_vel, ref_acc, Qp, Rp, 0, zero2, V);
    b->F[k] = F;
    for (i = 0; i < 2; i++) {
        b->c[i][k] = cz[i];
        b->bz[i][k] = bz[i];
        b->V[i][k] = V[i];
    }
}

/* Steps 4 to 6: attitude rows, the separable command, saturation, integral, rotor speeds. */
LANE_STATEMENTS void command(lanes *b, int k)
{
    osa_real f[4], G[4], e[3], de[3], ddref[3], h[3], ca[3], ba[3], Qz[2][2], Qa[3], R[4];
    osa_real c[5], bz[2], U_min[4], U_max[4], U[4], Ufree[4], w_box[4], A_inv[4][4];
    tick_flags status;
    int i, j;
    osa_model_f_G_terms(b->inertia[0][k], b->inertia[1][k], b->inertia[2][k], b->J_r[k], b->arm[k],
                        b->mass[k], b->gravity[k], b->cos_phi[k], b->cos_theta[k], b->rate[0][k],
                        b->rate[1][k], b->rate[2][k], b->Omega_r[k], f, G);
    for (i = 0; i < 3; i++) {
        e[i] = b->e[i][k];
        de[i] = b->de[i][k];
        h[i] = b->h[i][k];
        Qa[i] = b->Qa[i][k];
    }
    ddref[0] = ddref[1] = OSA_R(0.0);
    ddref[2] = b->psi_acc[k];
    attitude_terms(h, f, G, e, de, ddref, ca, ba);
    for (i = 0; i < 2; i++) {
        c[i] = b->c[i][k];
        bz[i] = b->bz[i][k];
        for (j = 0; j < 2; j++) Qz[i][j] = b->Qz[i][j][k];
    }
    for (i = 0; i < 3; i++) c[2 + i] = ca[i];
    for (i = 0; i < 4; i++) {
        R[i] = b->R[i][k];
        U_min[i] = b->U_min[i][k];
        U_max[i] = b->U_max[i][k];
        for (j = 0; j < 4; j++) A_inv[i][j] = b->A_inv[i][j][k];
    }
    b->ok[k] = separable_terms(R, Qz, Qa, c, bz, ba, U_min, U_max, Ufree, U);
    status = b->status[k] | saturation_flags(U, Ufree);
    status |= rotor_square_terms(A_inv, U, b->omega_min[k], b->omega_max[k], w_box);
    b->status[k] = status;
    for (i = 0; i < 4; i++) {
        b->U[i][k] = U[i];
        b->Ufree[i][k] = Ufree[i];
        b->w_box[i][k] = w_box[i];
    }
}

/* One chunk, n <= NL. Returns the number of vehicles given to osa_update. */
OSA_BATCH_CLONES
static int batch_chunk(osa_controller *const c[], const osa_measurement *const m[],
                       const osa_setpoint *const sp[], osa_real dt, osa_output *const out[], int n)
{
    lanes b;
    osa_real target[NL][4], tilt = OSA_R(0.0), sin_tilt = OSA_R(0.0);
    int lane[NL], fallback[NL], n_lanes = 0, n_fallback = 0, k, l, i;

    /* Step 1: who is in the batch; the targets, the references at t. */
    for (l = 0; l < n; l++)
        if (c[l]->separable && setpoint_finite(sp[l]) && measurement_and_dt_valid(m[l], dt))
            lane[n_lanes++] = l;
        else
            fallback[n_fallback++] = l;
    if (n_lanes < OSA_BATCH_MIN_LANES)
        for (k = 0; k < n_lanes; k++) fallback[n_fallback++] = lane[k];
    else
        for (k = 0; k < n_lanes; k++) {
            l = lane[k];
            osa_ref_targets(c[l]->ref, sp[l]->pos, sp[l]->yaw, target[k]);
            read_references(c[l], target[k], 1, out[l]);
            gather(&b, k, c[l], m[l], target[k], out[l]);
        }
    if (n_lanes < OSA_BATCH_MIN_LANES) n_lanes = 0;
    if (n_lanes > 0) {
        for (k = n_lanes; k < NL; k++)
            gather(&b, k, c[lane[0]], m[lane[0]], target[0], out[lane[0]]);
        /* the trigonometry; sin(max_tilt) once for a run of vehicles with the same max_tilt */
        for (k = 0; k < NL; k++) {
            const osa_real max_tilt = c[lane[k < n_lanes ? k : 0]]->p.max_tilt;
            if (k == 0 || max_tilt != tilt) {
                tilt = max_tilt;
                sin_tilt = osa_sin(tilt);
            }
            b.cos_phi[k] = osa_cos(b.euler[0][k]);
            b.cos_theta[k] = osa_cos(b.euler[1][k]);
            b.sin_psi[k] = osa_sin(b.euler[2][k]);
            b.cos_psi[k] = osa_cos(b.euler[2][k]);
            b.sin_tilt[k] = sin_tilt;
        }
        for (k = 0; k < NL; k++) rows_and_position_law(&b, k);
        for (k = 0; k < NL; k++) {
            osa_real euler[3], rate[3], e[3], de[3], V[2];
            V[0] = b.V[0][k];
            V[1] = b.V[1][k];
            b.status[k] |= tilt_terms(b.F[k], b.sin_tilt[k], tilt_norm(V), V);
            b.V[0][k] = V[0];
            b.V[1][k] = V[1];
            b.euler_ref[1][k] = osa_asin(b.V[0][k]);
            b.euler_ref[0][k] = osa_asin(b.V[1][k]);
            for (i = 0; i < 3; i++) {
                euler[i] = b.euler[i][k];
                rate[i] = b.rate[i][k];
            }
            attitude_errors(euler, rate, b.euler_ref[0][k], b.euler_ref[1][k], b.psi_ref[k],
                            b.psi_rate[k], e, de);
            for (i = 0; i < 3; i++) {
                b.e[i][k] = e[i];
                b.de[i][k] = de[i];
            }
        }
        for (k = 0; k < NL; k++) command(&b, k);
    }
    /* The outputs and the controllers' memory, the references' step to t + dt; a failed
     * step 5 is osa_update's safe command. */
    for (k = 0; k < n_lanes; k++) {
        osa_controller *cl = c[lane[k]];
        osa_output *o = out[lane[k]];
        if (!b.ok[k]) {
            fallback[n_fallback++] = lane[k];
            continue;
        }
        o->ref_euler[0] = b.euler_ref[0][k];
        o->ref_euler[1] = b.euler_ref[1][k];
        for (i = 0; i < 4; i++) {
            o->U[i] = cl->U_last[i] = b.U[i][k];
            o->U_free[i] = b.Ufree[i][k];
            o->omega[i] = cl->omega_last[i] =
                rotor_speed_of(b.w_box[i][k], b.omega_min[k], b.omega_max[k]);
        }
        {
            /* the integral, lane by lane (its truth values of U against U_free would
             * keep the lane loop from being vector code) */
            osa_real U[4], Ufree[4];
            for (i = 0; i < 4; i++) {
                U[i] = b.U[i][k];
                Ufree[i] = b.Ufree[i][k];
            }
            b.status[k] |=
                integral_terms(b.integral[k], b.anti_windup[k], b.limit[k], U, Ufree,
                               b.pos[2][k] - b.ref_pos[2][k], dt, b.status[k], &cl->e_z0);
        }
        o->e_z0 = cl->e_z0;
        o->status = (unsigned)b.status[k];
        advance_references(cl, target[k], dt);
    }
    for (k = 0; k < n_fallback; k++) {
        l = fallback[k];
        osa_update(c[l], m[l], sp[l], dt, out[l]);
    }
    return n_fallback;
}

int osa_update_batch(osa_controller *const c[], const osa_measurement *const m[],
                     const osa_setpoint *const sp[], osa_real dt, osa_output *const out[], int n)
{
    int l, done = 0;
    for (l = 0; l < n; l += NL) {
        const int lanes = n - l < NL ? n - l : NL;
        done += batch_chunk(c + l, m + l, sp + l, dt, out + l, lanes);
    }
    return done;
}
