/* Timing of osa_box_qp4_solve (not a test). Build and run:
 *
 *   cc -std=c99 -O2 -I core/include bench/bench_qp.c core/src/*.c -lm -o bench_qp && ./bench_qp
 *   (add -DOSA_SINGLE for the float build)
 *
 * Problem families, P random problems each (seeded LCG), each problem solved
 * REPS times back to back (fastest of 5 batches), ns per solve averaged; the
 * worst problem is also printed (the enumeration fallback shows there). The reference, timed in
 * the same run on the rotor problems, is a plain 4x4 Cholesky solve of the
 * unconstrained problem H x = -g, so every figure also reads as a ratio.
 *
 * With arguments, ./bench_qp FILE...: each FILE holds problems written by
 * bench/bench_qp.py (int32 count, then per problem H (16), g, lo, hi (4 each)
 * as little-endian doubles, n = 4); one line per file:
 *   FILE mean_ns worst_ns sets_mean sets_max enumerated_% ref_mean_ns ref_worst_ns
 *
 * The vehicle, the U box and the mixer are the core's defaults (osa_params_default,
 * osa_mixer_init). */
#define _POSIX_C_SOURCE 199309L
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <math.h>

#include "osampc/box_qp4.h"
#include "osampc/osa.h"

#define P    4000
#define REPS 200
#define NQ   OSA_QP_MAX_N

typedef struct {
    osa_real H[NQ][NQ], g[NQ], lo[NQ], hi[NQ];
} prob;

static prob probs[P];
static int nprob = P;
static volatile double sink;
static osa_params defaults; /* osa_params_default, set in main */
static osa_mixer mixer;     /* osa_mixer_init of the default vehicle */

static uint64_t lcg = 2024u;
static double urand(void)
{
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(lcg >> 11) * (1.0 / 9007199254740992.0);
}
static double uni(double a, double b) { return a + (b - a) * urand(); }
static double logu(double a, double b) { return exp(uni(log(a), log(b))); }

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

/* U-space H_U from OSA weights (model.md §2a/2e); coupled = dense weights. */
static void weights(double HU[4][4], int coupled)
{
    const osa_vehicle *v = &defaults.model;
    const double M = v->mass, l = v->arm_length, Ix = v->inertia[0], Iz = v->inertia[2];
    double G[4] = { 1.0 / M, l / Ix, l / Ix, 1.0 / Iz }, D[4], C[4][4], Mx[4][4];
    int i, j, k;
    for (i = 0; i < 4; i++) {
        double h = i == 0 ? uni(0.2, 1.0) : uni(0.05, 0.2);
        D[i] = sqrt(h * h * h * h / 4 * G[i] * G[i] * logu(1, 1e3) + logu(1e-3, 1e-1));
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) Mx[i][j] = (i == j) + (coupled ? uni(-0.4, 0.4) : 0.0);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            C[i][j] = 0;
            for (k = 0; k < 4; k++) C[i][j] += Mx[k][i] * Mx[k][j];
            HU[i][j] = C[i][j] * D[i] * D[j];
        }
}

static void make_box(prob *p, int coupled)
{
    const osa_real *Umin = defaults.U_min, *Umax = defaults.U_max;
    double HU[4][4], Ud[4] = { uni(0, 20), uni(-5, 5), uni(-5, 5), uni(-0.3, 0.3) };
    int i, j;
    weights(HU, coupled);
    for (i = 0; i < 4; i++) {
        double s = 0;
        for (j = 0; j < 4; j++) {
            p->H[i][j] = (osa_real)HU[i][j];
            s -= HU[i][j] * Ud[j];
        }
        p->g[i] = (osa_real)s;
        p->lo[i] = (osa_real)Umin[i];
        p->hi[i] = (osa_real)Umax[i];
    }
}

static void make_rotor(prob *p)
{
    const osa_real(*A)[4] = mixer.A;
    double HU[4][4], Ud[4] = { uni(0, 20), uni(-4, 4), uni(-4, 4), uni(-0.3, 0.3) }, gU[4];
    double wmin = uni(0, 100), wmax = uni(300, 400);
    int i, j, k, m;
    weights(HU, urand() < 0.5);
    for (i = 0; i < 4; i++) {
        gU[i] = 0;
        for (j = 0; j < 4; j++) gU[i] -= HU[i][j] * Ud[j];
    }
    for (i = 0; i < 4; i++) {
        double s = 0;
        for (k = 0; k < 4; k++) s += A[k][i] * gU[k];
        p->g[i] = (osa_real)s;
        for (j = 0; j < 4; j++) {
            double h = 0;
            for (k = 0; k < 4; k++)
                for (m = 0; m < 4; m++) h += A[k][i] * HU[k][m] * A[m][j];
            p->H[i][j] = (osa_real)h;
        }
        p->lo[i] = (osa_real)(wmin * wmin);
        p->hi[i] = (osa_real)(wmax * wmax);
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < i; j++) p->H[i][j] = p->H[j][i];
}

/* Reference: unconstrained solve by a plain 4x4 Cholesky (no scaling, no checks). */
static void chol_solve4(const osa_real H[NQ][NQ], const osa_real g[NQ], osa_real x[NQ])
{
    osa_real L[4][4], y[4];
    int i, j, k;
    for (j = 0; j < 4; j++) {
        osa_real d = H[j][j];
        for (k = 0; k < j; k++) d -= L[j][k] * L[j][k];
        d = osa_sqrt(d);
        L[j][j] = d;
        for (i = j + 1; i < 4; i++) {
            osa_real s = H[i][j];
            for (k = 0; k < j; k++) s -= L[i][k] * L[j][k];
            L[i][j] = s / d;
        }
    }
    for (i = 0; i < 4; i++) {
        osa_real s = -g[i];
        for (k = 0; k < i; k++) s -= L[i][k] * y[k];
        y[i] = s / L[i][i];
    }
    for (i = 3; i >= 0; i--) {
        osa_real s = y[i];
        for (k = i + 1; k < 4; k++) s -= L[k][i] * x[k];
        x[i] = s / L[i][i];
    }
}

typedef struct {
    double mean_ns, worst_ns, mean_sets, fallback; /* fallback: % of problems enumerated */
    int worst_sets;
} result;

/* Per problem: BATCHES batches of REPS/BATCHES solves, the fastest batch
 * counts (filters timer interrupts out of the worst-problem figure). */
#define BATCHES 5
static result run(int reference)
{
    result r = { 0, 0, 0, 0, 0 };
    int p, k, b;
    for (p = 0; p < nprob; p++) {
        osa_real x[NQ];
        osa_qp_info info;
        double best = 1e300, acc = 0;
        info.iterations = 0;
        for (b = 0; b < BATCHES; b++) {
            double t0 = now_ns(), t;
            for (k = 0; k < REPS / BATCHES; k++) {
                if (reference)
                    chol_solve4((const osa_real(*)[NQ])probs[p].H, probs[p].g, x);
                else
                    osa_box_qp4_solve(4, (const osa_real(*)[NQ])probs[p].H, probs[p].g, probs[p].lo,
                                      probs[p].hi, x, &info);
                acc += (double)x[k & 3];
            }
            t = (now_ns() - t0) / (REPS / BATCHES);
            if (t < best) best = t;
        }
        sink = acc;
        r.mean_ns += best / nprob;
        r.mean_sets += (double)info.iterations / nprob;
        if (best > r.worst_ns) r.worst_ns = best;
        if (info.iterations > r.worst_sets) r.worst_sets = info.iterations;
        if (info.iterations > OSA_QP_FAST_MAX_ITER) r.fallback += 100.0 / nprob;
    }
    return r;
}

static void report(const char *name, result r, double ref)
{
    printf(
        "%-26s %7.1f ns/solve (x%5.2f ref)  worst problem %7.1f ns (x%5.1f)  sets mean %.2f max %d,"
        " enumerated %.1f%%\n",
        name, r.mean_ns, r.mean_ns / ref, r.worst_ns, r.worst_ns / ref, r.mean_sets, r.worst_sets,
        r.fallback);
}

/* Problems from a file of bench_qp.py; 0 on error. */
static int load(const char *path)
{
    FILE *f = fopen(path, "rb");
    int32_t count = 0;
    int p, i, j, ok = 1;
    if (!f) return 0;
    if (fread(&count, sizeof count, 1, f) != 1 || count < 1 || count > P) ok = 0;
    for (p = 0; ok && p < count; p++) {
        double v[28];
        if (fread(v, sizeof(double), 28, f) != 28) ok = 0;
        for (i = 0; ok && i < 4; i++) {
            for (j = 0; j < 4; j++) probs[p].H[i][j] = (osa_real)v[4 * i + j];
            probs[p].g[i] = (osa_real)v[16 + i];
            probs[p].lo[i] = (osa_real)v[20 + i];
            probs[p].hi[i] = (osa_real)v[24 + i];
        }
    }
    fclose(f);
    nprob = ok ? count : 0;
    return ok;
}

int main(int argc, char **argv)
{
    result box_diag, box_dense, rotor, ref;
    int p, pass;
    osa_params_default(&defaults);
    osa_mixer_init(&mixer, &defaults.model);
    if (argc > 1) {
        int a;
        for (a = 1; a < argc; a++) {
            result r, rf;
            if (!load(argv[a])) {
                fprintf(stderr, "bench_qp: cannot read %s\n", argv[a]);
                return 1;
            }
            for (pass = 0; pass < 2; pass++) { /* first pass warms caches and clocks */
                r = run(0);
                rf = run(1);
            }
            printf("%s %.2f %.2f %.3f %d %.3f %.2f %.2f\n", argv[a], r.mean_ns, r.worst_ns,
                   r.mean_sets, r.worst_sets, r.fallback, rf.mean_ns, rf.worst_ns);
        }
        return 0;
    }
    printf("osa_box_qp4_solve, n = 4, %s, %d problems x %d repetitions\n",
           sizeof(osa_real) == 4 ? "float" : "double", P, REPS);
    for (pass = 0; pass < 2; pass++) { /* first pass warms caches and clocks */
        for (p = 0; p < P; p++) make_box(&probs[p], 0);
        box_diag = run(0);
        for (p = 0; p < P; p++) make_box(&probs[p], 1);
        box_dense = run(0);
        for (p = 0; p < P; p++) make_rotor(&probs[p]);
        rotor = run(0);
        ref = run(1);
    }
    printf("%-26s %7.1f ns/solve             worst problem %7.1f ns\n", "reference 4x4 Cholesky",
           ref.mean_ns, ref.worst_ns);
    report("box, diagonal H (U)", box_diag, ref.mean_ns);
    report("box, coupled weights (U)", box_dense, ref.mean_ns);
    report("rotor (w = omega^2)", rotor, ref.mean_ns);
    return 0;
}
