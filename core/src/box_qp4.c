/* Exact box-constrained QP for n <= 4 (SPEC §2e), see box_qp4.h.
 *
 * Method. The problem is first scaled: x = c + s.*z with c the box centre and
 * s_i = 1/sqrt(H_ii), so the scaled Hessian Hs has a unit diagonal and the box
 * becomes symmetric, |z_i| <= b_i. This removes the units (rotor mode: w ~ 1e5,
 * H ~ alpha^2 ~ 1e-9, beta/alpha ~ 0.024) so float32 only sees the intrinsic
 * conditioning of the problem (Jacobi scaling is within a factor n of the best
 * diagonal scaling, van der Sluis).
 *
 * An active set is a state per variable: -1 at lower bound, +1 at upper, 0
 * free. For a set, z_F solves Hs_FF z_F = -(gs_F + Hs_FB z_B) (Cholesky of the
 * free block), and the set is optimal iff the KKT conditions hold: free z
 * inside the box, gradient r = Hs z + gs >= 0 at lower bounds, <= 0 at upper.
 * H is strictly convex, so exactly one set's point is the minimiser.
 *
 *  1. Fast path: primal-dual active set iteration (semismooth Newton with unit
 *     step, natural since diag(Hs) = 1), started from "all free", i.e. the
 *     unconstrained minimiser. Each iterate is KKT-checked; the first that
 *     passes within tolerance is returned. At most PDAS_MAX_IT sets.
 *  2. If that did not pass (PDAS can cycle on non-M-matrices), all 3^n sets
 *     are enumerated (one Cholesky per free subset, 2^n of them) and the best
 *     by objective among those passing the KKT check is taken; if rounding
 *     made none pass, the one with the smallest KKT violation.
 *
 * Bound: at most PDAS_MAX_IT + 3^n <= 87 set evaluations and PDAS_MAX_IT +
 * 2^n <= 22 Cholesky factorisations of size <= 4, no other data-dependent
 * loop; the result is exact up to the KKT tolerance. KKT tolerances are
 * 128 eps per component: primal relative to the variable's own scaled box,
 * dual relative to the size of the terms of its gradient.
 *
 * Diagonal H (box mode with diagonal weights) is separable: x = clip(-g/H),
 * computed directly and bit-exactly.
 *
 * H not positive definite: same enumeration, skipping free blocks that are not
 * positive definite, best objective over all (clamped, hence feasible)
 * candidates. The vertices are always candidates, so x is feasible and
 * generically the global minimiser over the box; status OSA_QP_NOT_CONVEX.
 *
 * H is used through its symmetric part (H + H')/2, which defines the same
 * objective. Bounds must be finite: an infinite bound is a non-finite input.
 * A finite problem whose scaled data overflow (|H| |c| > OSA_REAL_MAX) is also
 * reported as OSA_QP_NONFINITE_INPUT, with the same safe point. */
#include "osampc/box_qp4.h"

#define NQ OSA_QP_MAX_N
#define PDAS_MAX_IT 6

/* KKT tolerance in scaled units, relative to the problem scale: tight enough
 * that an accepted wrong set is only a degenerate neighbour of the right one. */
#define KKT_TOL (OSA_R(128.0) * OSA_REAL_EPS)
/* Smallest Cholesky pivot accepted on a unit-diagonal matrix. */
#define PIVOT_TOL (OSA_R(4.0) * OSA_REAL_EPS)

typedef struct {
    int n;
    osa_real H[NQ][NQ]; /* scaled Hessian */
    osa_real g[NQ];     /* scaled gradient at the box centre */
    osa_real b[NQ];     /* scaled box half-widths: |z_i| <= b_i */
    osa_real tolp[NQ];  /* primal tolerance per component, scaled units */
    osa_real told[NQ];  /* dual (multiplier sign) tolerance per component */
    osa_real piv;       /* pivot threshold for the Cholesky of free blocks */
} scaled_qp;

typedef struct {
    int m;              /* size of the free block */
    int idx[NQ];        /* free variables */
    osa_real L[NQ][NQ]; /* lower Cholesky factor of H_FF */
} factor;

static osa_real rmax(osa_real a, osa_real b) { return a > b ? a : b; }

static osa_real clampr(osa_real v, osa_real lo, osa_real hi) {
    if (v < lo) v = lo;
    if (v > hi) v = hi;
    return v;
}

/* Cholesky of the principal block given by mask; 0 if a pivot is <= piv. */
static int factor_block(const scaled_qp *q, int mask, factor *f) {
    int i, j, k;
    f->m = 0;
    for (i = 0; i < q->n; i++)
        if (mask & (1 << i)) f->idx[f->m++] = i;
    for (j = 0; j < f->m; j++) {
        osa_real d = q->H[f->idx[j]][f->idx[j]];
        for (k = 0; k < j; k++) d -= f->L[j][k] * f->L[j][k];
        if (!(d > q->piv)) return 0; /* also catches NaN */
        d = osa_sqrt(d);
        f->L[j][j] = d;
        for (i = j + 1; i < f->m; i++) {
            osa_real s = q->H[f->idx[i]][f->idx[j]];
            for (k = 0; k < j; k++) s -= f->L[i][k] * f->L[j][k];
            f->L[i][j] = s / d;
        }
    }
    return 1;
}

/* Point of the set `state` (free variables = f's block), its gradient r and
 * KKT violation (primal excess of free variables, wrong-signed multipliers). */
static osa_real eval_set(const scaled_qp *q, const factor *f, const int state[NQ],
                         osa_real z[NQ], osa_real r[NQ]) {
    int i, j, k, n = q->n, m = f->m;
    osa_real y[NQ], v = OSA_R(0.0);
    for (i = 0; i < n; i++) z[i] = (osa_real)state[i] * q->b[i];
    for (k = 0; k < m; k++) {
        int fi = f->idx[k];
        osa_real s = -q->g[fi];
        for (j = 0; j < n; j++)
            if (state[j] != 0) s -= q->H[fi][j] * z[j];
        for (j = 0; j < k; j++) s -= f->L[k][j] * y[j];
        y[k] = s / f->L[k][k];
    }
    for (k = m - 1; k >= 0; k--) {
        osa_real s = y[k];
        for (j = k + 1; j < m; j++) s -= f->L[j][k] * y[j];
        y[k] = s / f->L[k][k];
    }
    for (k = 0; k < m; k++) z[f->idx[k]] = y[k];
    for (i = 0; i < n; i++) {
        osa_real s = q->g[i];
        for (j = 0; j < n; j++) s += q->H[i][j] * z[j];
        r[i] = s;
        /* violation in units of its tolerance: <= 1 passes */
        osa_real e, tl;
        if (state[i] == 0) {
            e = osa_fabs(z[i]) - q->b[i];
            tl = q->tolp[i];
        } else {
            e = (osa_real)state[i] * r[i]; /* r >= 0 at lower, <= 0 at upper */
            tl = q->told[i];
        }
        if (e > OSA_R(0.0)) v = rmax(v, e >= tl * OSA_REAL_MAX ? OSA_REAL_MAX : e / tl);
    }
    return v;
}

/* Objective of z clamped to the box (the clamped point is what is returned). */
static osa_real objective_clamped(const scaled_qp *q, const osa_real z[NQ]) {
    int i, j;
    osa_real zc[NQ], f = OSA_R(0.0);
    for (i = 0; i < q->n; i++) zc[i] = clampr(z[i], -q->b[i], q->b[i]);
    for (i = 0; i < q->n; i++) {
        osa_real s = OSA_R(0.5) * q->H[i][i] * zc[i];
        for (j = 0; j < i; j++) s += q->H[i][j] * zc[j];
        f += zc[i] * (s + q->g[i]);
    }
    return f;
}

static void state_from_code(int n, int freemask, int code, int state[NQ]) {
    int i;
    for (i = 0; i < n; i++) {
        if (freemask & (1 << i)) state[i] = 0;
        else {
            state[i] = (code & 1) ? 1 : -1;
            code >>= 1;
        }
    }
}

/* Exhaustive search over all 3^n sets. convex: best objective among KKT-passing
 * sets, else the least violating; non-convex: best objective over all clamped
 * candidates whose free block is positive definite. */
static void enumerate(const scaled_qp *q, int convex, int best_state[NQ], osa_real best_z[NQ],
                      int *work) {
    int n = q->n, freemask, code, i, have_ok = 0, have_any = 0;
    osa_real best_f = OSA_R(0.0), least_v = OSA_R(0.0), least_f = OSA_R(0.0);
    int least_state[NQ];
    osa_real least_z[NQ];
    for (freemask = 0; freemask < (1 << n); freemask++) {
        factor f;
        int nfixed = 0;
        if (!factor_block(q, freemask, &f)) continue;
        nfixed = n - f.m;
        for (code = 0; code < (1 << nfixed); code++) {
            int state[NQ];
            osa_real z[NQ], r[NQ], v, obj;
            state_from_code(n, freemask, code, state);
            v = eval_set(q, &f, state, z, r);
            (*work)++;
            if (convex && v <= OSA_R(1.0)) {
                obj = objective_clamped(q, z);
                if (!have_ok || obj < best_f) {
                    have_ok = 1;
                    best_f = obj;
                    for (i = 0; i < n; i++) { best_state[i] = state[i]; best_z[i] = z[i]; }
                }
            } else if (!have_ok) {
                /* fallback ranking: convex by violation, non-convex by objective */
                obj = convex ? OSA_R(0.0) : objective_clamped(q, z);
                if (!have_any || (convex ? v < least_v : obj < least_f)) {
                    have_any = 1;
                    least_v = v;
                    least_f = obj;
                    for (i = 0; i < n; i++) { least_state[i] = state[i]; least_z[i] = z[i]; }
                }
            }
        }
    }
    if (!have_ok) {
        /* freemask 0 always factors, so have_any is set */
        for (i = 0; i < n; i++) { best_state[i] = least_state[i]; best_z[i] = least_z[i]; }
    }
}

/* Safe point for bad input: box midpoint where the bounds allow, else 0 moved
 * into whatever finite bound exists. */
static void safe_point(int n, const osa_real lo[NQ], const osa_real hi[NQ], osa_real x[NQ]) {
    int i;
    for (i = 0; i < n; i++) {
        int flo = osa_isfinite(lo[i]), fhi = osa_isfinite(hi[i]);
        osa_real v = OSA_R(0.0);
        if (flo && fhi) v = OSA_R(0.5) * lo[i] + OSA_R(0.5) * hi[i];
        else if (flo && v < lo[i]) v = lo[i];
        else if (fhi && v > hi[i]) v = hi[i];
        x[i] = v;
    }
}

static void fill_info(osa_qp_info *info, int n, const osa_real lo[NQ], const osa_real hi[NQ],
                      const osa_real x[NQ], int work) {
    int i;
    if (!info) return;
    info->iterations = work;
    for (i = 0; i < NQ; i++) {
        int a = 0;
        if (i < n) {
            if (x[i] <= lo[i]) a = -1;
            else if (x[i] >= hi[i]) a = 1;
        }
        info->active[i] = a;
    }
}

osa_qp_status osa_box_qp4_solve(int n, const osa_real H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                                const osa_real g[OSA_QP_MAX_N],
                                const osa_real lo[OSA_QP_MAX_N], const osa_real hi[OSA_QP_MAX_N],
                                osa_real x[OSA_QP_MAX_N], osa_qp_info *info) {
    scaled_qp q;
    osa_real Hs[NQ][NQ], s[NQ], c[NQ], z[NQ], r[NQ];
    int state[NQ], i, j, work = 0, diagonal = 1, convex = 1;

    if (n < 1 || n > NQ) {
        for (i = 0; i < NQ; i++) x[i] = OSA_R(0.0);
        if (info) {
            info->iterations = 0;
            for (i = 0; i < NQ; i++) info->active[i] = 0;
        }
        return OSA_QP_BAD_BOUNDS;
    }

    for (i = 0; i < n; i++) {
        int ok = osa_isfinite(g[i]) && osa_isfinite(lo[i]) && osa_isfinite(hi[i]);
        for (j = 0; j < n; j++) ok = ok && osa_isfinite(H[i][j]);
        if (!ok) {
            safe_point(n, lo, hi, x);
            fill_info(info, n, lo, hi, x, 0);
            return OSA_QP_NONFINITE_INPUT;
        }
    }
    for (i = 0; i < n; i++) {
        if (lo[i] > hi[i]) {
            safe_point(n, lo, hi, x); /* midpoints: inside every box that is not empty */
            fill_info(info, n, lo, hi, x, 0);
            return OSA_QP_BAD_BOUNDS;
        }
    }

    /* Symmetric part; halves first so that it cannot overflow. */
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            Hs[i][j] = (i == j) ? H[i][i] : OSA_R(0.5) * H[i][j] + OSA_R(0.5) * H[j][i];
            if (i != j && Hs[i][j] != OSA_R(0.0)) diagonal = 0;
        }
        if (!(Hs[i][i] > OSA_R(0.0))) convex = 0;
    }

    if (diagonal && convex) {
        /* Separable: each component is a 1-D problem, exact clipping. */
        for (i = 0; i < n; i++) x[i] = clampr(-g[i] / Hs[i][i], lo[i], hi[i]);
        fill_info(info, n, lo, hi, x, 1);
        return OSA_QP_OK;
    }

    /* Scaling: Jacobi when the diagonal allows it, else the box half-width
     * (non-convex case only; it just keeps numbers O(1)). */
    for (i = 0; i < n; i++) {
        osa_real half = OSA_R(0.5) * hi[i] - OSA_R(0.5) * lo[i];
        c[i] = OSA_R(0.5) * lo[i] + OSA_R(0.5) * hi[i];
        if (convex) s[i] = OSA_R(1.0) / osa_sqrt(Hs[i][i]);
        else s[i] = half > OSA_R(0.0) ? half : OSA_R(1.0);
        q.b[i] = half / s[i];
    }
    q.n = n;
    for (i = 0; i < n; i++) {
        osa_real gc = g[i];
        for (j = 0; j < n; j++) {
            q.H[i][j] = (i == j && convex) ? OSA_R(1.0) : (Hs[i][j] * s[i]) * s[j];
            gc += Hs[i][j] * c[j];
        }
        q.g[i] = gc * s[i];
    }
    for (i = 0; i < n; i++) {
        int ok = osa_isfinite(q.g[i]) && osa_isfinite(q.b[i]);
        for (j = 0; j < n; j++) ok = ok && osa_isfinite(q.H[i][j]);
        if (!ok) {
            safe_point(n, lo, hi, x);
            fill_info(info, n, lo, hi, x, 0);
            return OSA_QP_NONFINITE_INPUT;
        }
    }
    /* Tolerances per component. Primal: a fraction of its own box, so that
     * clamping an accepted point moves it by no more than that (a looser one
     * lets clamping break stationarity of the others). Dual: relative to the
     * size of the terms of the gradient, |g_i| + sum_j |H_ij| b_j. A global
     * scale would let a variable with a wide scaled box swamp the others. */
    for (i = 0; i < n; i++) {
        osa_real sc = osa_fabs(q.g[i]);
        for (j = 0; j < n; j++) sc += osa_fabs(q.H[i][j]) * q.b[j];
        if (!osa_isfinite(sc)) {
            safe_point(n, lo, hi, x);
            fill_info(info, n, lo, hi, x, 0);
            return OSA_QP_NONFINITE_INPUT;
        }
        /* sc = 0: zero-width boxes and zero gradient, any set is exact */
        q.told[i] = sc > OSA_R(0.0) ? KKT_TOL * sc : OSA_REAL_MAX;
        q.tolp[i] = KKT_TOL * q.b[i];
    }

    if (convex) {
        factor f;
        int it, accepted = 0;
        q.piv = PIVOT_TOL;
        for (i = 0; i < n; i++) state[i] = 0;
        if (!factor_block(&q, (1 << n) - 1, &f)) convex = 0; /* H not (numerically) PD */
        for (it = 0; convex && it < PDAS_MAX_IT; it++) {
            int next[NQ], same = 1, mask = 0;
            if (it > 0) {
                for (i = 0; i < n; i++)
                    if (state[i] == 0) mask |= 1 << i;
                if (!factor_block(&q, mask, &f)) break;
            }
            work++;
            if (eval_set(&q, &f, state, z, r) <= OSA_R(1.0)) {
                accepted = 1;
                break;
            }
            /* Next set from the unit projected-gradient step z - r. */
            for (i = 0; i < n; i++) {
                osa_real t = z[i] - r[i];
                next[i] = t <= -q.b[i] ? -1 : (t >= q.b[i] ? 1 : 0);
                if (next[i] != state[i]) same = 0;
                state[i] = next[i];
            }
            if (same) break; /* stuck: rounding; let the enumeration decide */
        }
        if (convex && !accepted) enumerate(&q, 1, state, z, &work);
    }
    if (!convex) {
        /* Pivot threshold relative to the largest entry: the diagonal is not unit here. */
        osa_real hmax = OSA_R(0.0);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) hmax = rmax(hmax, osa_fabs(q.H[i][j]));
        q.piv = PIVOT_TOL * hmax;
        enumerate(&q, 0, state, z, &work);
    }

    /* Back to x; bound values are copied, not recomputed, so they are exact. */
    for (i = 0; i < n; i++) {
        if (state[i] < 0) x[i] = lo[i];
        else if (state[i] > 0) x[i] = hi[i];
        else x[i] = clampr(c[i] + s[i] * z[i], lo[i], hi[i]);
    }
    fill_info(info, n, lo, hi, x, work);
    return convex ? OSA_QP_OK : OSA_QP_NOT_CONVEX;
}
