/* osa_box_qp4_solve: random strictly convex problems (n = 1..4, well and badly
 * scaled, ill-conditioned, rotor-mode w-space problems) checked by the KKT
 * conditions in the original coordinates; diagonal H against exact clipping;
 * non-convex, non-finite and garbage inputs must give a finite point in the box.
 * Runs in both precisions; tolerances follow the precision. */
#include <stdint.h>
#include <string.h>
#include <float.h>

#include "check.h"
#include "osampc/box_qp4.h"

/* Float can only resolve what float data carry: the spread of the spectrum
 * is kept where float32 still holds the problem (cond(DHD) <~ 1e5). The
 * rotor weights in float stay within a few times the paper's (h_z = 0.5,
 * h = 0.1, q = 1e2, r = 1e-2, cond(DHD) = 457); in double they span decades
 * (cond up to ~1e7, yaw is weak in w-space: beta/alpha = 0.024). */
#ifdef OSA_SINGLE
#define TOL          1e-4 /* fraction of the box range / of the gradient scale */
#define MAX_LOG_COND 4.0
#define HZ_LO        0.3
#define HZ_HI        0.7
#define HA_LO        0.07
#define HA_HI        0.15
#define Q_LO         30.0
#define Q_HI         300.0
#define R_LO         3e-3
#define R_HI         3e-2
#define CPL          0.2
#else
#define TOL          1e-9
#define MAX_LOG_COND 8.0
#define HZ_LO        0.2
#define HZ_HI        1.0
#define HA_LO        0.05
#define HA_HI        0.2
#define Q_LO         1.0
#define Q_HI         1e3
#define R_LO         1e-3
#define R_HI         1e-1
#define CPL          0.4
#endif

#define NMAX OSA_QP_MAX_N

/* ---- seeded LCG (Knuth MMIX constants) ---- */
static uint64_t lcg_state = 12345u;
static double urand(void)
{ /* [0, 1) */
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(lcg_state >> 11) * (1.0 / 9007199254740992.0);
}
static double uni(double a, double b) { return a + (b - a) * urand(); }
static double logu(double a, double b) { return exp(uni(log(a), log(b))); }

typedef struct {
    int n;
    double H[NMAX][NMAX], g[NMAX], lo[NMAX], hi[NMAX];
} problem;

/* What the solver actually sees, and the same data back in double for checks. */
typedef struct {
    osa_real H[NMAX][NMAX], g[NMAX], lo[NMAX], hi[NMAX];
} rproblem;

static void to_real(const problem *p, rproblem *r, problem *seen)
{
    int i, j;
    memset(r, 0, sizeof *r);
    *seen = *p;
    for (i = 0; i < p->n; i++) {
        for (j = 0; j < p->n; j++) {
            r->H[i][j] = (osa_real)p->H[i][j];
            seen->H[i][j] = (double)r->H[i][j];
        }
        r->g[i] = (osa_real)p->g[i];
        r->lo[i] = (osa_real)p->lo[i];
        r->hi[i] = (osa_real)p->hi[i];
        seen->g[i] = (double)r->g[i];
        seen->lo[i] = (double)r->lo[i];
        seen->hi[i] = (double)r->hi[i];
    }
}

/* Random orthogonal Q by Gram-Schmidt of a random matrix. */
static void rand_orth(int n, double Q[NMAX][NMAX])
{
    int i, j, k;
    for (;;) {
        int ok = 1;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) Q[i][j] = uni(-1, 1);
        for (i = 0; i < n && ok; i++) {
            double nr = 0;
            for (k = 0; k < i; k++) {
                double d = 0;
                for (j = 0; j < n; j++) d += Q[i][j] * Q[k][j];
                for (j = 0; j < n; j++) Q[i][j] -= d * Q[k][j];
            }
            for (j = 0; j < n; j++) nr += Q[i][j] * Q[i][j];
            if (nr < 1e-6) ok = 0;
            nr = sqrt(nr);
            for (j = 0; j < n; j++) Q[i][j] /= nr;
        }
        if (ok) return;
    }
}

/* g from a target unconstrained minimiser that lands inside or outside the box. */
static void set_g_from_target(problem *p, double spread)
{
    int i, j;
    double t[NMAX];
    for (i = 0; i < p->n; i++) {
        double c = 0.5 * (p->lo[i] + p->hi[i]), h = 0.5 * (p->hi[i] - p->lo[i]);
        t[i] = c + h * uni(-spread, spread);
    }
    for (i = 0; i < p->n; i++) {
        p->g[i] = 0;
        for (j = 0; j < p->n; j++) p->g[i] -= p->H[i][j] * t[j];
    }
}

static void rand_box(problem *p, double unit)
{
    int i;
    for (i = 0; i < p->n; i++) {
        double u = unit * logu(1e-2, 1e2);
        p->lo[i] = u * uni(-2, 1);
        p->hi[i] = p->lo[i] + u * logu(1e-2, 3);
        if (urand() < 0.03) p->hi[i] = p->lo[i]; /* zero-width box */
    }
}

/* kind 0: M'M + mu I, 1: prescribed spectrum (ill-conditioned); both then
 * badly row/column scaled by a random diagonal. */
static void rand_spd(problem *p, int kind)
{
    int n = p->n, i, j, k;
    double D[NMAX];
    if (kind == 0) {
        double M[NMAX][NMAX];
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) M[i][j] = uni(-1, 1);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = (i == j) ? 0.05 : 0.0;
                for (k = 0; k < n; k++) s += M[k][i] * M[k][j];
                p->H[i][j] = s;
            }
    } else {
        double Q[NMAX][NMAX], lam[NMAX], lc = uni(0, MAX_LOG_COND);
        rand_orth(n, Q);
        for (i = 0; i < n; i++) lam[i] = pow(10.0, -lc * urand());
        lam[0] = 1.0;
        if (n > 1) lam[n - 1] = pow(10.0, -lc);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = 0;
                for (k = 0; k < n; k++) s += Q[k][i] * lam[k] * Q[k][j];
                p->H[i][j] = s;
            }
    }
    for (i = 0; i < n; i++) D[i] = logu(1e-3, 1e3);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) p->H[i][j] *= D[i] * D[j];
    for (i = 0; i < n; i++)
        for (j = 0; j < i; j++) p->H[i][j] = p->H[j][i]; /* exactly symmetric */
}

/* Rotor mode (model.md §1, §2e): U = A w, H_w = A' H_U A, g_w = A' g_U, w in
 * [wmin^2, wmax^2]; H_U from random OSA weights (diagonal or coupled). */
static void rand_rotor(problem *p)
{
    const double al = 3.13e-5, be = 7.5e-7, M = 0.65, l = 0.23, Ix = 7.5e-3, Iz = 13.3e-3;
    double A[4][4] = {
        { al, al, al, al }, { 0, -al, 0, al }, { -al, 0, al, 0 }, { -be, be, -be, be }
    };
    double G[4], hU[4][4], Ud[4], gU[4], wmin, wmax, D[4];
    int i, j, k, m;
    p->n = 4;
    G[0] = cos(uni(-0.3, 0.3)) / M;
    G[1] = l / Ix;
    G[2] = l / Ix;
    G[3] = 1.0 / Iz;
    for (i = 0; i < 4; i++) {
        double h = (i == 0) ? uni(HZ_LO, HZ_HI) : uni(HA_LO, HA_HI);
        double qw = logu(Q_LO, Q_HI), rw = logu(R_LO, R_HI);
        D[i] = sqrt(h * h * h * h / 4 * G[i] * G[i] * qw + rw);
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) hU[i][j] = (i == j) ? 1.0 : 0.0;
    if (urand() < 0.5) { /* coupled weights: a random correlation matrix */
        double Mx[4][4];
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++) Mx[i][j] = (i == j ? 1.0 : 0.0) + uni(-CPL, CPL);
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++) {
                double s = 0;
                for (k = 0; k < 4; k++) s += Mx[k][i] * Mx[k][j];
                hU[i][j] = s;
            }
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) hU[i][j] *= D[i] * D[j];
    Ud[0] = uni(0, 20);
    Ud[1] = uni(-4, 4);
    Ud[2] = uni(-4, 4);
    Ud[3] = uni(-0.3, 0.3);
    for (i = 0; i < 4; i++) {
        gU[i] = 0;
        for (j = 0; j < 4; j++) gU[i] -= hU[i][j] * Ud[j];
    }
    for (i = 0; i < 4; i++) {
        p->g[i] = 0;
        for (k = 0; k < 4; k++) p->g[i] += A[k][i] * gU[k];
        for (j = 0; j < 4; j++) {
            double s = 0;
            for (k = 0; k < 4; k++)
                for (m = 0; m < 4; m++) s += A[k][i] * hU[k][m] * A[m][j];
            p->H[i][j] = s;
        }
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < i; j++) p->H[i][j] = p->H[j][i];
    wmin = uni(0, 100);
    wmax = uni(300, 400);
    for (i = 0; i < 4; i++) {
        p->lo[i] = wmin * wmin;
        p->hi[i] = wmax * wmax;
    }
}

/* KKT in original coordinates; returns the worst residual relative to the
 * scale of the terms (stationarity/sign) or to the range (feasibility). */
static double kkt_residual(const problem *p, const osa_real xr[NMAX])
{
    int i, j, n = p->n;
    double x[NMAX], worst = 0;
    for (i = 0; i < n; i++) x[i] = (double)xr[i];
    for (i = 0; i < n; i++) {
        double range = p->hi[i] - p->lo[i], r = p->g[i], sc = fabs(p->g[i]), e = 0;
        double d = TOL * range;
        for (j = 0; j < n; j++) {
            double rj = p->hi[j] - p->lo[j];
            r += p->H[i][j] * x[j];
            sc += fabs(p->H[i][j]) * (fabs(x[j]) > rj ? fabs(x[j]) : rj);
        }
        if (sc == 0) sc = 1;
        if (x[i] < p->lo[i] || x[i] > p->hi[i] || !isfinite(x[i])) return INFINITY;
        if (x[i] <= p->lo[i] + d && x[i] >= p->hi[i] - d)
            e = 0; /* (nearly) fixed */
        else if (x[i] <= p->lo[i] + d)
            e = -r / sc; /* multiplier r >= 0 */
        else if (x[i] >= p->hi[i] - d)
            e = r / sc; /* multiplier r <= 0 */
        else
            e = fabs(r) / sc; /* free: r = 0 */
        if (e > worst) worst = e;
    }
    return worst;
}

static double max_kkt = 0, sum_iter = 0;
static int max_iter = 0, n_solved = 0, n_enum = 0;

static void solve_and_check(const problem *p, const char *what, int idx)
{
    rproblem r;
    problem seen;
    osa_real x[NMAX];
    osa_qp_info info;
    osa_qp_status st;
    double res;
    to_real(p, &r, &seen);
    st = osa_box_qp4_solve(p->n, (const osa_real(*)[NMAX])r.H, r.g, r.lo, r.hi, x, &info);
    res = kkt_residual(&seen, x);
    CHECK(st == OSA_QP_OK, "%s #%d: status %d", what, idx, (int)st);
    CHECK(res <= TOL, "%s #%d (n=%d): KKT residual %.3g", what, idx, p->n, res);
    CHECK(info.iterations >= 1 && info.iterations <= OSA_QP_MAX_ITER,
          "%s #%d: iterations %d beyond the bound %d", what, idx, info.iterations, OSA_QP_MAX_ITER);
    if (res > max_kkt) max_kkt = res;
    if (info.iterations > max_iter) max_iter = info.iterations;
    if (info.iterations > OSA_QP_FAST_MAX_ITER) n_enum++;
    sum_iter += info.iterations;
    n_solved++;
}

static void test_random_convex(void)
{
    int t, kind;
    for (kind = 0; kind < 2; kind++)
        for (t = 0; t < 20000; t++) {
            problem p;
            memset(&p, 0, sizeof p);
            p.n = 1 + t % 4;
            rand_spd(&p, kind);
            rand_box(&p, logu(1e-3, 1e5));
            set_g_from_target(&p, 3.0);
            solve_and_check(&p, kind ? "ill-conditioned" : "random", t);
        }
    for (t = 0; t < 20000; t++) {
        problem p;
        memset(&p, 0, sizeof p);
        rand_rotor(&p);
        solve_and_check(&p, "rotor", t);
    }
    printf("convex: %d problems, max KKT residual %.3g (tol %.1g), iterations mean %.2f max %d, "
           "%d needed the enumeration\n",
           n_solved, max_kkt, TOL, sum_iter / n_solved, max_iter, n_enum);
}

/* Objective in double at x (the data the solver saw). */
static double objective(const problem *p, const osa_real x[NMAX])
{
    int i, j;
    double f = 0;
    for (i = 0; i < p->n; i++) {
        f += p->g[i] * (double)x[i];
        for (j = 0; j < p->n; j++) f += 0.5 * (double)x[i] * p->H[i][j] * (double)x[j];
    }
    return f;
}

/* The fast path (dual active set) against the exhaustive enumeration of all
 * 3^n sets, on the random SPD and rotor families: the same objective to TOL
 * of its scale sum_i (|g_i| + sum_j |H_ij| |x_j|) range_i; in double also
 * the same point to 1e-7 of the range (in float a few of these problems are
 * not determined to 1e-3 of the range by float data, see the Python
 * cross-check's sensitivity); and the work bound of both. */
static void test_fast_vs_exhaustive(void)
{
    int t, i, worst_it = 0, n_fast_enum = 0;
    double worst_dev = 0, worst_obj = 0, dev_tol = 1e-7;
    for (t = 0; t < 40000; t++) {
        problem p, seen;
        rproblem r;
        osa_real xf[NMAX], xe[NMAX];
        osa_qp_info inf_f, inf_e;
        double dev = 0, scale = 0, dobj;
        int j;
        memset(&p, 0, sizeof p);
        if (t % 2) {
            rand_rotor(&p);
        } else {
            p.n = 1 + (t / 2) % 4;
            rand_spd(&p, 0);
            rand_box(&p, logu(1e-3, 1e5));
            set_g_from_target(&p, 3.0);
        }
        to_real(&p, &r, &seen);
        CHECK(osa_box_qp4_solve(p.n, (const osa_real(*)[NMAX])r.H, r.g, r.lo, r.hi, xf, &inf_f) ==
                  OSA_QP_OK,
              "fast #%d status", t);
        CHECK(osa_box_qp4_solve_exhaustive(p.n, (const osa_real(*)[NMAX])r.H, r.g, r.lo, r.hi, xe,
                                           &inf_e) == OSA_QP_OK,
              "exhaustive #%d status", t);
        for (i = 0; i < p.n; i++) {
            double range = seen.hi[i] - seen.lo[i], d = fabs((double)xf[i] - (double)xe[i]),
                   sc = fabs(seen.g[i]);
            for (j = 0; j < p.n; j++) sc += fabs(seen.H[i][j]) * fabs((double)xe[j]);
            scale += sc * range;
            if (range > 0 && d / range > dev) dev = d / range;
            if (range == 0) CHECK(xf[i] == xe[i], "zero-width #%d", t);
        }
        dobj = fabs(objective(&seen, xf) - objective(&seen, xe)) / (scale > 0 ? scale : 1.0);
        CHECK(dobj <= TOL, "fast vs exhaustive #%d (n=%d): objective differs by %.3g of its scale",
              t, p.n, dobj);
        if (sizeof(osa_real) == 8)
            CHECK(dev <= dev_tol, "fast vs exhaustive #%d (n=%d): |dx|/range %.3g", t, p.n, dev);
        if (dev > worst_dev) worst_dev = dev;
        if (dobj > worst_obj) worst_obj = dobj;
        CHECK(inf_f.iterations >= 1 && inf_f.iterations <= OSA_QP_MAX_ITER,
              "fast #%d: %d iterations", t, inf_f.iterations);
        CHECK(p.n == 1 ||
                  (inf_e.iterations > OSA_QP_FAST_MAX_ITER && inf_e.iterations <= OSA_QP_MAX_ITER),
              "exhaustive #%d: %d iterations", t, inf_e.iterations);
        if (inf_f.iterations > OSA_QP_FAST_MAX_ITER)
            n_fast_enum++;
        else if (inf_f.iterations > worst_it)
            worst_it = inf_f.iterations;
    }
    /* The rotor and random SPD families never need the enumeration. */
    CHECK(n_fast_enum == 0, "fast path fell back to the enumeration on %d well-posed problems",
          n_fast_enum);
    printf("fast vs exhaustive: 40000 problems, max objective difference %.3g of its scale (tol "
           "%.1g), "
           "max |dx|/range %.3g, fast-path work max %d (bound %d), %d enumerated\n",
           worst_obj, TOL, worst_dev, worst_it, OSA_QP_FAST_MAX_ITER, n_fast_enum);
}

/* Unconstrained optimum strictly inside: must equal H^-1 (-g) (rotor scale). */
static void test_interior(void)
{
    osa_real H[NMAX][NMAX] = {
        { 4, 1, 0, 0 }, { 1, 3, 0.5, 0 }, { 0, 0.5, 2, 0.25 }, { 0, 0, 0.25, 1 }
    };
    osa_real xs[NMAX] = { 0.1, -0.2, 0.3, -0.4 }, g[NMAX], lo[NMAX], hi[NMAX], x[NMAX];
    osa_qp_info info;
    int i, j;
    for (i = 0; i < 4; i++) {
        g[i] = 0;
        for (j = 0; j < 4; j++) g[i] -= H[i][j] * xs[j];
        lo[i] = -1;
        hi[i] = 1;
    }
    CHECK(osa_box_qp4_solve(4, (const osa_real(*)[NMAX])H, g, lo, hi, x, &info) == OSA_QP_OK,
          "interior");
    for (i = 0; i < 4; i++) {
        CHECK_NEAR(x[i], xs[i], 10 * TOL, "interior x");
        CHECK(info.active[i] == 0, "interior active %d", info.active[i]);
    }
    CHECK(info.iterations == 1, "interior: one set examined, got %d", info.iterations);
}

static void test_diagonal_exact(void)
{
    int t, i;
    for (t = 0; t < 5000; t++) {
        osa_real H[NMAX][NMAX], g[NMAX], lo[NMAX], hi[NMAX], x[NMAX];
        osa_qp_info info;
        int n = 1 + t % 4, ok = 1;
        memset(H, 0, sizeof H);
        for (i = 0; i < n; i++) {
            H[i][i] = (osa_real)logu(1e-6, 1e6);
            g[i] = (osa_real)(uni(-1, 1) * logu(1e-6, 1e6));
            lo[i] = (osa_real)uni(-3, 1);
            hi[i] = lo[i] + (osa_real)uni(0, 2);
        }
        CHECK(osa_box_qp4_solve(n, (const osa_real(*)[NMAX])H, g, lo, hi, x, &info) == OSA_QP_OK,
              "diagonal status");
        for (i = 0; i < n; i++) {
            osa_real e = -g[i] / H[i][i];
            if (e < lo[i]) e = lo[i];
            if (e > hi[i]) e = hi[i];
            if (x[i] != e) ok = 0;
            if (info.active[i] != (e <= lo[i] ? -1 : (e >= hi[i] ? 1 : 0))) ok = 0;
        }
        CHECK(ok, "diagonal #%d: not the exact clipping of -g/H", t);
    }
}

static int finite_in_box(int n, const osa_real x[NMAX], const osa_real lo[NMAX],
                         const osa_real hi[NMAX])
{
    int i;
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) return 0;
        if (isfinite(lo[i]) && isfinite(hi[i]) && lo[i] <= hi[i] && (x[i] < lo[i] || x[i] > hi[i]))
            return 0;
        if (isfinite(lo[i]) && !isfinite(hi[i]) && x[i] < lo[i]) return 0;
        if (isfinite(hi[i]) && !isfinite(lo[i]) && x[i] > hi[i]) return 0;
    }
    return 1;
}

static void test_bad_inputs(void)
{
    const osa_real inf = (osa_real)INFINITY, nan = (osa_real)NAN;
    osa_real H[NMAX][NMAX] = { { 2, 0.5, 0, 0 }, { 0.5, 2, 0, 0 }, { 0, 0, 2, 0 }, { 0, 0, 0, 2 } };
    osa_real g[NMAX] = { 1, -1, 1, -1 }, lo[NMAX] = { 1, -2, -1, 0 }, hi[NMAX] = { 3, -1, 1, 0 };
    osa_real x[NMAX], H2[NMAX][NMAX], g2[NMAX], lo2[NMAX], hi2[NMAX];
    osa_qp_info info;
    osa_qp_status st;
    int i, t;

#define RESET()                                                                                    \
    do {                                                                                           \
        memcpy(H2, H, sizeof H);                                                                   \
        memcpy(g2, g, sizeof g);                                                                   \
        memcpy(lo2, lo, sizeof lo);                                                                \
        memcpy(hi2, hi, sizeof hi);                                                                \
    } while (0)
#define SOLVE() osa_box_qp4_solve(4, (const osa_real(*)[NMAX])H2, g2, lo2, hi2, x, &info)

    RESET();
    H2[1][2] = nan;
    st = SOLVE();
    CHECK(st == OSA_QP_NONFINITE_INPUT, "NaN in H: %d", (int)st);
    for (i = 0; i < 4; i++) CHECK(x[i] == OSA_R(0.5) * (lo[i] + hi[i]), "NaN in H: midpoint");
    RESET();
    g2[3] = -inf;
    CHECK(SOLVE() == OSA_QP_NONFINITE_INPUT && finite_in_box(4, x, lo2, hi2), "inf in g");
    RESET();
    lo2[0] = -inf;
    lo2[1] = nan;
    hi2[2] = inf;
    CHECK(SOLVE() == OSA_QP_NONFINITE_INPUT && finite_in_box(4, x, lo2, hi2), "infinite bounds");
    CHECK(x[0] == 0 || x[0] == hi2[0], "lo = -inf: 0 clamped to hi");
    CHECK(x[1] == hi2[1], "lo = NaN, hi < 0: 0 clamped to hi, got %g", (double)x[1]);
    CHECK(x[2] == 0, "hi = inf, lo < 0: 0, got %g", (double)x[2]);
    RESET();
    lo2[2] = 2;
    st = SOLVE();
    CHECK(st == OSA_QP_BAD_BOUNDS, "lo > hi: %d", (int)st);
    for (i = 0; i < 4; i++) CHECK(isfinite(x[i]), "lo > hi: finite");
    for (i = 0; i < 4; i++)
        if (i != 2) CHECK(x[i] >= lo2[i] && x[i] <= hi2[i], "lo > hi: others in box");
    RESET();
    CHECK(osa_box_qp4_solve(0, (const osa_real(*)[NMAX])H2, g2, lo2, hi2, x, &info) ==
              OSA_QP_BAD_BOUNDS,
          "n = 0");
    CHECK(osa_box_qp4_solve(5, (const osa_real(*)[NMAX])H2, g2, lo2, hi2, x, &info) ==
              OSA_QP_BAD_BOUNDS,
          "n = 5");
    for (i = 0; i < 4; i++) CHECK(x[i] == 0, "bad n: x zeroed");
    RESET();
    CHECK(osa_box_qp4_solve(2, (const osa_real(*)[NMAX])H2, g2, lo2, hi2, x, NULL) == OSA_QP_OK,
          "info NULL");

    /* Not convex: zero, negative diagonal, indefinite, singular. */
    RESET();
    memset(H2, 0, sizeof H2);
    st = SOLVE();
    CHECK(st == OSA_QP_NOT_CONVEX && finite_in_box(4, x, lo2, hi2), "H = 0: %d", (int)st);
    for (i = 0; i < 4; i++) /* linear objective: the minimising vertex */
        CHECK(x[i] == (g2[i] > 0 ? lo2[i] : hi2[i]), "H = 0: vertex");
    RESET();
    H2[2][2] = -1;
    CHECK(SOLVE() == OSA_QP_NOT_CONVEX && finite_in_box(4, x, lo2, hi2), "negative diagonal");
    RESET();
    H2[0][1] = H2[1][0] = 3;
    CHECK(SOLVE() == OSA_QP_NOT_CONVEX && finite_in_box(4, x, lo2, hi2), "indefinite");
    RESET();
    H2[0][1] = H2[1][0] = 2; /* rank-deficient block */
    CHECK(SOLVE() == OSA_QP_NOT_CONVEX && finite_in_box(4, x, lo2, hi2), "singular");

    /* Random garbage: huge/tiny magnitudes, random signs, asymmetric H. */
    for (t = 0; t < 20000; t++) {
        int n = 1 + t % 4, j;
        double big = (double)FLT_MAX * 0.5;
        for (i = 0; i < 4; i++) {
            for (j = 0; j < 4; j++)
                H2[i][j] = (osa_real)(uni(-1, 1) * (urand() < 0.1 ? big : logu(1e-30, 1e30)));
            g2[i] = (osa_real)(uni(-1, 1) * (urand() < 0.1 ? big : logu(1e-30, 1e30)));
            lo2[i] = (osa_real)(uni(-1, 1) * (urand() < 0.1 ? big : logu(1e-30, 1e30)));
            hi2[i] = lo2[i] + (osa_real)(urand() < 0.1 ? big : logu(1e-30, 1e30));
            if (urand() < 0.2) H2[i][i] = (osa_real)fabs((double)H2[i][i]);
        }
        st = osa_box_qp4_solve(n, (const osa_real(*)[NMAX])H2, g2, lo2, hi2, x, &info);
        CHECK(finite_in_box(n, x, lo2, hi2), "garbage #%d: status %d, x not finite/in box", t,
              (int)st);
    }

    /* Non-convex random: feasible, and no vertex is better. */
    for (t = 0; t < 5000; t++) {
        int n = 1 + t % 4, j, v;
        double best_vertex = INFINITY, fx = 0;
        for (i = 0; i < n; i++) {
            for (j = 0; j <= i; j++) H2[i][j] = H2[j][i] = (osa_real)uni(-1, 1);
            g2[i] = (osa_real)uni(-1, 1);
            lo2[i] = (osa_real)uni(-2, 0);
            hi2[i] = lo2[i] + (osa_real)uni(0.1, 2);
        }
        st = osa_box_qp4_solve(n, (const osa_real(*)[NMAX])H2, g2, lo2, hi2, x, &info);
        CHECK(finite_in_box(n, x, lo2, hi2), "non-convex #%d: x not in box", t);
        for (v = 0; v < (1 << n); v++) {
            double xv[NMAX], f = 0;
            for (i = 0; i < n; i++) xv[i] = (v >> i & 1) ? (double)hi2[i] : (double)lo2[i];
            for (i = 0; i < n; i++) {
                f += (double)g2[i] * xv[i];
                for (j = 0; j < n; j++) f += 0.5 * xv[i] * (double)H2[i][j] * xv[j];
            }
            if (f < best_vertex) best_vertex = f;
        }
        for (i = 0; i < n; i++) {
            fx += (double)g2[i] * (double)x[i];
            for (j = 0; j < n; j++) fx += 0.5 * (double)x[i] * (double)H2[i][j] * (double)x[j];
        }
        CHECK(fx <= best_vertex + 10 * TOL * (1 + fabs(best_vertex)),
              "non-convex #%d (status %d): f %.9g worse than best vertex %.9g", t, (int)st, fx,
              best_vertex);
    }
#undef RESET
#undef SOLVE
}

#ifndef OSA_SINGLE
/* Problems whose scaling loses bits (a subnormal box, an entry of DBL_MAX)
 * are decided by the KKT check in the data's units (box_qp4.c,
 * kkt_violation_data), whose sums in twice the precision overflow their split
 * on entries above ~1e300: there that term is summed in working precision.
 * (A first version let the NaN of the split fail every set, and the least
 * violating set, the first, was taken: r = -5 at a lower bound.) Both
 * problems have an analytic optimum. */
static void test_lost_bits(void)
{
    const osa_real big = DBL_MAX;
    /* x_2 in [0, 8e-315] beside H_22 = DBL_MAX: r_2 = 1 + (x_0 + x_1) / 2 > 0,
     * so x_2 = 0; then [[2, .5], [.5, 2]] (x_0, x_1) = -(1, 2^-16) */
    const osa_real H3[NMAX][NMAX] = {
        { 2, 0.5, 0.5, 0 }, { 0.5, 2, 0.5, 0 }, { 0.5, 0.5, big, 0 }, { 0, 0, 0, 1 }
    };
    const osa_real g3[NMAX] = { 1, 1.52587890625e-05, 1, 0 }, lo3[NMAX] = { -1, -8, 0, -1 },
                   hi3[NMAX] = { 1, 1, 7.9575651638351858e-315, 1 };
    /* x_0 in [0, 6e-308] beside H_00 = DBL_MAX: r_0 = 1 + x_1 / 4 > 0, so x_0 = 0;
     * then x_1 = -1/2 (H's symmetric part couples them by 1/4) */
    const osa_real H2[NMAX][NMAX] = { { big, 0.5 }, { 4.9406564584124654e-324, 2 } };
    const osa_real g2[NMAX] = { 1, 1 }, lo2[NMAX] = { 0, -1 },
                   hi2[NMAX] = { 6.1222636240459605e-308, 0 };
    int solver;
    for (solver = 0; solver < 2; solver++) {
        osa_real x[NMAX];
        osa_qp_info info;
        osa_qp_status st = solver ? osa_box_qp4_solve_exhaustive(4, H3, g3, lo3, hi3, x, &info)
                                  : osa_box_qp4_solve(4, H3, g3, lo3, hi3, x, &info);
        CHECK(st == OSA_QP_OK, "n = 4, solver %d: status %d", solver, (int)st);
        CHECK(fabs(x[0] - (-2.0 + 0.5 * 1.52587890625e-05) / 3.75) < 1e-15 &&
                  fabs(x[1] - (0.5 - 2.0 * 1.52587890625e-05) / 3.75) < 1e-15 && x[2] == 0 &&
                  x[3] == 0,
              "n = 4, solver %d: x = (%.17g, %.17g, %g, %g)", solver, x[0], x[1], x[2], x[3]);
        st = solver ? osa_box_qp4_solve_exhaustive(2, H2, g2, lo2, hi2, x, &info)
                    : osa_box_qp4_solve(2, H2, g2, lo2, hi2, x, &info);
        CHECK(st == OSA_QP_OK, "n = 2, solver %d: status %d", solver, (int)st);
        CHECK(x[0] == 0 && fabs(x[1] + 0.5) < 1e-15, "n = 2, solver %d: x = (%g, %.17g)", solver,
              x[0], x[1]);
    }
}

/* Units do not matter: x = D y with D = diag(2^k_i), and the objective times
 * 2^m (m even), map the problem to H' = 2^m D H D, g' = 2^m D g, box / D, with
 * the same scaled problem bit for bit (Jacobi scaling: s'_i = s_i / (2^(m/2)
 * D_i), exact). Wherever the new data are exact and normal, the solver must
 * return y = x / D bit for bit, by the same path (status, iterations): no
 * test of lost bits may fire on units alone, and none of its work may change
 * the answer. k_i in [-500, 500], m in [-600, 600]. */
static void test_units_invariance(void)
{
    int t, tested = 0, same_path = 0;
    for (t = 0; t < 20000; t++) {
        problem p, q;
        osa_real x[NMAX], y[NMAX];
        osa_qp_info ix, iy;
        osa_qp_status sx, sy;
        int i, j, k[NMAX] = { 0 }, m, exact = 1;
        memset(&p, 0, sizeof p);
        p.n = 1 + t % 4;
        rand_spd(&p, t % 2);
        rand_box(&p, logu(1e-3, 1e5));
        set_g_from_target(&p, 3.0);
        q = p;
        m = 2 * (int)floor(uni(-300, 301));
        for (i = 0; i < p.n; i++) k[i] = (int)floor(uni(-500, 501));
#define EXACT_AS(v, e, orig)                                                                       \
    (isfinite(v) && ((v) == 0 || fabs(v) >= DBL_MIN) && ldexp((v), -(e)) == (orig))
        for (i = 0; i < p.n; i++) {
            for (j = 0; j < p.n; j++) {
                q.H[i][j] = ldexp(p.H[i][j], m + k[i] + k[j]);
                exact &= EXACT_AS(q.H[i][j], m + k[i] + k[j], p.H[i][j]);
            }
            q.g[i] = ldexp(p.g[i], m + k[i]);
            q.lo[i] = ldexp(p.lo[i], -k[i]);
            q.hi[i] = ldexp(p.hi[i], -k[i]);
            exact &= EXACT_AS(q.g[i], m + k[i], p.g[i]) && EXACT_AS(q.lo[i], -k[i], p.lo[i]) &&
                     EXACT_AS(q.hi[i], -k[i], p.hi[i]);
        }
#undef EXACT_AS
        if (!exact) continue;
        tested++;
        sx = osa_box_qp4_solve(p.n, (const osa_real(*)[NMAX])p.H, p.g, p.lo, p.hi, x, &ix);
        sy = osa_box_qp4_solve(q.n, (const osa_real(*)[NMAX])q.H, q.g, q.lo, q.hi, y, &iy);
        same_path += sx == sy && ix.iterations == iy.iterations;
        for (i = 0; i < p.n; i++)
            CHECK(ldexp(y[i], k[i]) == x[i], "#%d (n = %d), x[%d] = %.17g, 2^%d y = %.17g", t, p.n,
                  i, x[i], k[i], ldexp(y[i], k[i]));
    }
    CHECK(tested >= 10000, "only %d of 20000 problems stayed exact", tested);
    CHECK(same_path == tested, "%d of %d problems took another path", tested - same_path, tested);
    printf("units: %d problems scaled by 2^k, the same answer bit for bit\n", tested);
}
#endif

/* In this order: the random cases share one generator. */
static const check_case cases[] = {
    CASE(test_interior),           CASE(test_diagonal_exact),   CASE(test_random_convex),
    CASE(test_fast_vs_exhaustive), CASE(test_bad_inputs),
#ifndef OSA_SINGLE
    CASE(test_lost_bits),          CASE(test_units_invariance),
#endif
};

int main(void) { return check_run("test_core_box_qp4", cases, CHECK_NCASES(cases)); }
