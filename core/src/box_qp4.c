/* Exact box-constrained QP for n <= 4 (model.md §2e), see box_qp4.h.
 *
 * Method. The problem is first scaled: x = c + s.*z with c the box centre and
 * s_i = 1/sqrt(H_ii), so the scaled Hessian Hs has a unit diagonal and the box
 * becomes symmetric, |z_i| <= b_i. This removes the units (rotor mode: w ~ 1e5,
 * H ~ alpha^2 ~ 1e-9, beta/alpha ~ 0.024) so float32 only sees the intrinsic
 * conditioning of the problem (Jacobi scaling is within a factor n of the best
 * diagonal scaling, van der Sluis). Problems with n < 4 are padded to 4 with
 * decoupled unit variables (Hs = 1, g = 0, |z| <= 1: optimum 0, never active),
 * so the fast path runs fixed-size 4x4 code.
 *
 * An active set is a state per variable: -1 at lower bound, +1 at upper, 0
 * free. Its point solves the free block with the others at their bounds, and
 * the set is optimal iff the KKT conditions hold: free z inside the box,
 * gradient r = Hs z + gs >= 0 at lower bounds, <= 0 at upper. H is strictly
 * convex, so exactly one point is the minimiser. Every answer is accepted
 * only after this KKT check, with r recomputed from the data, and then also
 * the free rows' r_i = 0 (which the solve gives in exact arithmetic only).
 *
 *  1. Unconstrained minimiser z* = -Hs^-1 gs (one 4x4 Cholesky). Inside the
 *     box: KKT-checked and returned (most flight ticks).
 *  2. Otherwise the dual active-set method of Goldfarb and Idnani (Math.
 *     Prog. 27, 1983), specialised to bounds, on K = Hs^-1 (from the same
 *     Cholesky). From z*, the most violated bound p is added; each step moves
 *     along d = K_red e_p (K_red: inverse of the free block, padded), with the
 *     multipliers of the active bounds changing by -t r; a multiplier that
 *     reaches zero first is dropped (partial step), otherwise p becomes active
 *     (full step). Multipliers stay >= 0, the primal iterate is the minimiser
 *     on its active set after every full step, and the dual objective rises
 *     strictly at every full step, so no active set recurs after a full step:
 *     at most 3^4 - 1 = 80 full steps, each preceded by at most n - 1 = 3
 *     partial steps, i.e. at most 320 steps in exact arithmetic (whatever
 *     the data). The method is run for at most DUAL_MAX_STEPS steps; on
 *     random and flight problems it needs 1.3 on average and has never been
 *     seen to need more than 5 (tests/c/test_core_box_qp4.c counts).
 *     K_AA w = K_Ap is solved per step by a Cholesky of size |A| <= 3 (the
 *     Schur complement d_p of K is >= 1 because diag(Hs) = 1: no breakdown
 *     short of rounding). The set found is KKT-checked with r = Hs z + gs;
 *     if rounding in the updates fails the check, the set's point is
 *     recomputed directly (Cholesky of Hs_FF, backward stable) and checked
 *     again.
 *  3. Anything that did not pass (cap reached, rounding, breakdown): all 3^n
 *     sets are enumerated (one Cholesky per free subset, 2^n of them) and the
 *     best by objective among those passing the KKT check is taken; if
 *     rounding made none pass, the one with the smallest KKT violation. So
 *     exactness never depends on the fast path. A set's point that fails
 *     the check gets up to two steps of iterative refinement with residuals
 *     in twice the working precision first (eval_set), so that rounding in
 *     the solve of a badly scaled or ill-conditioned free block does not
 *     decide the set; that is part of one set's evaluation, not an
 *     iteration.
 *
 * Bound (info->iterations counts set evaluations and dual steps): fast path
 * at most 1 + DUAL_MAX_STEPS + 1 = OSA_QP_FAST_MAX_ITER; with the
 * enumeration, iterations is OSA_QP_FAST_MAX_ITER + the sets enumerated
 * (<= 3^n), so iterations > OSA_QP_FAST_MAX_ITER means "enumerated" and
 * iterations <= OSA_QP_MAX_ITER always. No other data-dependent loop. KKT
 * tolerances are 128 eps per component: primal relative to the variable's
 * own scaled box, dual relative to the size of the terms of its gradient.
 *
 * Scaling that loses bits. Where a scaled datum lands below the normal range
 * (a box of width 1e-322, a coupling that scales to 0 beside a box of 1e87),
 * the scaled residual keeps too few bits for the sign of a multiplier: such a
 * problem skips the fast path, and the enumeration checks every set in the
 * data's own units (kkt_violation_data). Three tests decide it, the cheapest
 * first, so that a well-scaled problem pays only the first (in solve).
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
 * A finite problem whose scaled data overflow (|H| |c| > OSA_REAL_MAX), whose
 * objective and gradient over the scaled box would (b_i (|g_i| + sum_j |H_ij| b_j)
 * > OSA_REAL_MAX / 16), or whose solution does in the scaled variables, is also
 * reported as OSA_QP_NONFINITE_INPUT, with the same safe point. */
#include <float.h>
#include <stddef.h>
#include "osampc/box_qp4.h"

/* Every hot loop here has a fixed trip count of 4: let GCC unroll them at
 * any optimisation level (-O2 would not), ~30% of the time. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("unroll-loops")
#endif

#define NQ OSA_QP_MAX_N

/* The paths of a problem whose scaling lost bits stay out of line: no flight
 * problem takes them, and inlined and unrolled they added 3.5 kB to the M4F
 * build's solve. */
#if defined(__GNUC__)
#define OUT_OF_LINE static __attribute__((noinline))
#define COLD_PATH   static __attribute__((noinline, cold))
#else
#define OUT_OF_LINE static
#define COLD_PATH   static
#endif
/* A subnormal diagonal entry has too few bits to scale by: H with one is
 * treated as not positive definite (an exactly singular H of subnormal
 * entries looked definite after scaling, fuzz/fuzz_rotor_qp.c). */
#ifdef OSA_SINGLE
#define REAL_MIN_NORMAL FLT_MIN
#else
#define REAL_MIN_NORMAL DBL_MIN
#endif
#define DUAL_MAX_STEPS (OSA_QP_FAST_MAX_ITER - 2)

/* KKT tolerance in scaled units, relative to the problem scale: tight enough
 * that an accepted wrong set is only a degenerate neighbour of the right one. */
#define KKT_TOL (OSA_R(128.0) * OSA_REAL_EPS)
/* Stationarity tolerance of updated points: KKT_TOL / STAT_DIV = 8 eps. */
#define STAT_DIV OSA_R(16.0)
/* Smallest Cholesky pivot accepted on a unit-diagonal matrix. */
#define PIVOT_TOL (OSA_R(4.0) * OSA_REAL_EPS)
/* Refinement steps of a set's point with residuals in twice the working
 * precision (eval_set); each gains a factor ~ cond(Hs_FF) eps. */
#define REFINE_STEPS 2
/* Dekker's splitting constant 2^ceil(p/2) + 1 (p: bits of the significand). */
#ifdef OSA_SINGLE
#define DEKKER_SPLIT OSA_R(4097.0)
#else
#define DEKKER_SPLIT OSA_R(134217729.0)
#endif

/* The problem in its own units, for the KKT check of a problem whose
 * scaling lost bits (see kkt_violation_data). */
typedef struct {
    const osa_real (*H)[NQ];             /* symmetric part of H, padded */
    const osa_real *g, *lo, *hi, *c, *s; /* gradient, bounds, box centre, scale */
    osa_real tol[NQ];                    /* dual tolerance per row */
} data_units;

typedef struct {
    int n;
    const data_units *u; /* non-NULL: check KKT in the data's units */
    osa_real H[NQ][NQ];  /* scaled Hessian */
    osa_real g[NQ];      /* scaled gradient at the box centre */
    osa_real b[NQ];      /* scaled box half-widths: |z_i| <= b_i */
    osa_real tolp[NQ];   /* primal tolerance per component, scaled units */
    osa_real told[NQ];   /* dual (multiplier sign) tolerance per component */
    osa_real piv;        /* pivot threshold for the Cholesky of free blocks */
} scaled_qp;

typedef struct {
    int m;              /* size of the free block */
    int idx[NQ];        /* free variables */
    osa_real L[NQ][NQ]; /* lower Cholesky factor of H_FF */
} factor;

static osa_real rmax(osa_real a, osa_real b) { return a > b ? a : b; }
static osa_real rmin(osa_real a, osa_real b) { return a < b ? a : b; }

/* Cholesky of the principal block given by mask; 0 if a pivot is <= piv. */
static int factor_block(const scaled_qp *q, int mask, factor *f)
{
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

/* Solves L L' y = v in place for the free block of f (v on entry, y on exit). */
static void block_solve(const factor *f, osa_real y[NQ])
{
    int j, k, m = f->m;
    for (k = 0; k < m; k++) {
        osa_real s = y[k];
        for (j = 0; j < k; j++) s -= f->L[k][j] * y[j];
        y[k] = s / f->L[k][k];
    }
    for (k = m - 1; k >= 0; k--) {
        osa_real s = y[k];
        for (j = k + 1; j < m; j++) s -= f->L[j][k] * y[j];
        y[k] = s / f->L[k][k];
    }
}

/* r = Hs z + gs over the problem's n variables. */
static void gradient(const scaled_qp *q, const osa_real z[NQ], osa_real r[NQ])
{
    int i, j;
    for (i = 0; i < q->n; i++) {
        osa_real s = q->g[i];
        for (j = 0; j < q->n; j++) s += q->H[i][j] * z[j];
        r[i] = s;
    }
}

/* a * b = p + *e exactly (Dekker, Numer. Math. 18, 1971), with no FMA:
 * the volatile stores keep a compiler that contracts (the firmware's GNU
 * mode) from fusing the split or the product, which would break the
 * identity. Where a * DEKKER_SPLIT overflows, *e is NaN, and so is the
 * refined point, which eval_set then does not keep. */
static osa_real two_product(osa_real a, osa_real b, osa_real *e)
{
    volatile osa_real ca = DEKKER_SPLIT * a, cb = DEKKER_SPLIT * b, p = a * b;
    osa_real ah = ca - (ca - a), al = a - ah, bh = cb - (cb - b), bl = b - bh;
    *e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    return p;
}

/* a + b = s + *e exactly (Knuth's two-sum, no ordering of |a|, |b| needed). */
static osa_real two_sum(osa_real a, osa_real b, osa_real *e)
{
    volatile osa_real s = a + b;
    osa_real bb = s - a;
    *e = (a - (s - bb)) + (b - bb);
    return s;
}

/* s + a'v over n terms, summed in twice the working precision (a double-word
 * sum of the exact products, Ogita, Rump and Oishi, SIAM J. Sci. Comput. 26,
 * 2005, Dot2), then rounded: as accurate as if computed in twice the
 * precision, whatever the cancellation. A term whose split overflows has a
 * NaN error: it makes the sum NaN, or with finite_terms that term is summed
 * in working precision. */
static osa_real dot2(osa_real s, const osa_real a[NQ], const osa_real v[NQ], int n,
                     int finite_terms)
{
    osa_real c = OSA_R(0.0);
    int j;
    for (j = 0; j < n; j++) {
        osa_real ep, es, p = two_product(a[j], v[j], &ep), e;
        s = two_sum(s, p, &es);
        e = ep + es;
        c += finite_terms && e != e ? OSA_R(0.0) : e;
    }
    return s + c;
}

/* r = Hs z + gs over the problem's n variables, by dot2. */
static void gradient_accurate(const scaled_qp *q, const osa_real z[NQ], osa_real r[NQ])
{
    int i;
    for (i = 0; i < q->n; i++) r[i] = dot2(q->g[i], q->H[i], z, q->n, 0);
}

/* Violation e in units of its tolerance tl (<= 1 passes); NaN is the worst. */
static osa_real excess(osa_real e, osa_real tl)
{
    if (e <= OSA_R(0.0)) return OSA_R(0.0);
    return e < tl * OSA_REAL_MAX ? e / tl : OSA_REAL_MAX; /* also catches NaN */
}

/* The smallest positive osa_real, 2^-1074 (2^-149 in float): C99 has no
 * DBL_TRUE_MIN. */
#define REAL_TRUE_MIN (REAL_MIN_NORMAL * OSA_REAL_EPS)

/* KKT violation of the point x of the set `state` in the data's own units (a problem whose
 * scaling lost bits), with its gradient r = H x + g in twice the working precision (where
 * the split allows), rounded, and stat the free rows' stationarity part: a free variable is
 * held to stationarity (also one the clamp moved, which is then a KKT point whichever bound
 * it sits on, so no primal term is needed), a bound one to the sign of its multiplier.
 * Tolerance: 128 eps of row i's terms over the box, plus what the spacing of x and one
 * rounding of r leave, (sum_j |H_ij| + 1) 2^-1074 (data_tolerances). */
COLD_PATH osa_real data_violation(const scaled_qp *q, const int state[NQ], const osa_real x[NQ],
                                  osa_real r[NQ], osa_real *stat)
{
    const data_units *u = q->u;
    osa_real v = OSA_R(0.0);
    int i;
    *stat = OSA_R(0.0);
    for (i = 0; i < q->n; i++) {
        /* finite terms: the data's units allow entries above OSA_REAL_MAX / DEKKER_SPLIT */
        r[i] = dot2(u->g[i], u->H[i], x, q->n, 1);
        if (state[i] == 0)
            *stat = rmax(*stat, excess(osa_fabs(r[i]), u->tol[i]));
        else
            v = rmax(v, excess((osa_real)state[i] * r[i], u->tol[i]));
    }
    return rmax(v, *stat);
}

/* The point of the set `state` at z in the data's own units, for a problem whose scaling
 * lost bits, as solve returns it, with its violation, r and stat (data_violation): bounds
 * copied, free components c + s z clamped into the box; then, if that violates less, the
 * point after one Newton step of each free component in the data's units, x_i - r_i / H_ii
 * (from the same r: a Jacobi step), clamped again. The step is needed where s_i z_i falls
 * below the normal range: c + s z then resolves x_i only in steps of several 2^-1074 (x_1 in
 * [0, 1.4e-322] beside H_11 = 1.8e13 came out 5 units where stationarity needs 3: r_1 =
 * 1.6e-310 against the tolerance 8.9e-311, fuzz/fuzz_box_qp.c). It is kept only if it
 * helps: between strongly coupled free components (H_01 = -4 beside H_00 = 0.5) a Jacobi
 * step multiplies the residual, and the right set failed its check (fuzz_box_qp, the next
 * CI pass). */
COLD_PATH osa_real data_point(const scaled_qp *q, const int state[NQ], const osa_real z[NQ],
                              osa_real x[NQ], osa_real r[NQ], osa_real *stat)
{
    const data_units *u = q->u;
    osa_real stepped[NQ], r_stepped[NQ], stat_stepped, v, v_stepped;
    int i, any_free = 0;
    for (i = 0; i < q->n; i++) {
        if (state[i] < 0)
            x[i] = u->lo[i];
        else if (state[i] > 0)
            x[i] = u->hi[i];
        else
            x[i] = osa_clamp(u->c[i] + u->s[i] * z[i], u->lo[i], u->hi[i]);
        any_free |= state[i] == 0;
    }
    v = data_violation(q, state, x, r, stat);
    if (!any_free || v == OSA_R(0.0)) return v;
    for (i = 0; i < q->n; i++) {
        const osa_real step = state[i] == 0 ? r[i] / u->H[i][i] : OSA_R(0.0);
        stepped[i] = osa_isfinite(step) ? osa_clamp(x[i] - step, u->lo[i], u->hi[i]) : x[i];
    }
    v_stepped = data_violation(q, state, stepped, r_stepped, &stat_stepped);
    if (!(v_stepped < v)) return v;
    for (i = 0; i < q->n; i++) {
        x[i] = stepped[i];
        r[i] = r_stepped[i];
    }
    *stat = stat_stepped;
    return v_stepped;
}

/* KKT violation of the set `state` at z, checked in the data's own units, for
 * a problem whose scaling lost bits (a scaled entry or tolerance below the
 * normal range): there the scaled residual can have the wrong sign (x_1 at
 * the upper bound of [0, 1.4e-322] beside H_11 = 1.8e13, r_1 = +2.6e-309,
 * where the scaled coupling 3.8e-323 held 3 bits; x_0 at its upper bound
 * beside a coupling 1.7e-316 that scaled to 0, r_0 = +4.5e-233;
 * fuzz/fuzz_box_qp.c). The point is data_point's, the one solve returns. r returns
 * s.*r, the scaled gradient. */
COLD_PATH osa_real kkt_violation_data(const scaled_qp *q, const int state[NQ], const osa_real z[NQ],
                                      osa_real r[NQ], osa_real *stat)
{
    osa_real x[NQ];
    const osa_real v = data_point(q, state, z, x, r, stat);
    int i;
    for (i = 0; i < q->n; i++) r[i] *= q->u->s[i];
    return v;
}

/* Dual tolerances of kkt_violation_data (max(|lo_j|, |hi_j|) is |c_j| + b_j,
 * with no rounding). */
COLD_PATH void data_tolerances(data_units *u, int n)
{
    int i, j;
    for (i = 0; i < n; i++) {
        osa_real terms = osa_fabs(u->g[i]), spacing = OSA_R(1.0);
        for (j = 0; j < n; j++) {
            osa_real h = osa_fabs(u->H[i][j]);
            terms += h * rmax(osa_fabs(u->lo[j]), osa_fabs(u->hi[j]));
            spacing += h;
        }
        u->tol[i] = KKT_TOL * terms + spacing * REAL_TRUE_MIN;
    }
}

/* KKT violation of the set `state` at z, with its gradient r: primal excess
 * of free variables, their stationarity, and wrong-signed multipliers, each
 * in units of the tolerance every other acceptance uses (128 eps of its own
 * scale); <= 1 passes. *stat: the stationarity part alone. A free variable
 * inside its box with |r_i| large is not a minimiser on its set
 * (fuzz/fuzz_box_qp.c: x_3 at its box midpoint with r_3 = -2.16e9 was
 * accepted when only the box was checked). */
static osa_real kkt_violation(const scaled_qp *q, const int state[NQ], const osa_real z[NQ],
                              osa_real r[NQ], osa_real *stat)
{
    int i;
    osa_real v = OSA_R(0.0);
    if (q->u) return kkt_violation_data(q, state, z, r, stat);
    *stat = OSA_R(0.0);
    gradient(q, z, r);
    for (i = 0; i < q->n; i++) {
        if (state[i] == 0) {
            *stat = rmax(*stat, excess(osa_fabs(r[i]), q->told[i]));
            v = rmax(v, excess(osa_fabs(z[i]) - q->b[i], q->tolp[i]));
        } else { /* r >= 0 at lower, <= 0 at upper */
            v = rmax(v, excess((osa_real)state[i] * r[i], q->told[i]));
        }
    }
    return rmax(v, *stat);
}

/* Whether the plain solve's rounding may explain the violation of the set's
 * point z (its gradient r, stat its free rows' stationarity part), so that
 * refinement may change the verdict. Free rows off stationarity: always (the
 * solve's backward error is relative to |L||L'|). Otherwise the forward error
 * of z_F is at most rho max_F |z_j|, rho = 64 m eps kappa with kappa <=
 * (m a_max / d_min)^m the condition of Hs_FF (lambda_max <= m a_max over its
 * diagonal, lambda_min >= det / lambda_max^(m-1), det = the product of the
 * pivots d_j). A free z_i further outside its box, or a bound row's
 * multiplier wrong by more than that error reaching it through Hs_iF, is
 * wrong in exact arithmetic too: such sets, most of the enumeration's, are
 * not refined. */
static int rounding_may_explain(const scaled_qp *q, const factor *f, const int state[NQ],
                                const osa_real z[NQ], const osa_real r[NQ], osa_real stat)
{
    int i, j, k, m = f->m;
    osa_real dmin = OSA_REAL_MAX, amax = OSA_R(0.0), zmax = OSA_R(0.0), kappa = OSA_R(1.0), rho;
    if (stat > OSA_R(1.0) || q->u) return 1; /* the scaled bounds below lost bits */
    for (k = 0; k < m; k++) {
        dmin = f->L[k][k] * f->L[k][k] < dmin ? f->L[k][k] * f->L[k][k] : dmin;
        amax = rmax(amax, q->H[f->idx[k]][f->idx[k]]);
        zmax = rmax(zmax, osa_fabs(z[f->idx[k]]));
    }
    for (k = 0; k < m; k++) kappa *= (osa_real)m * amax / dmin;
    rho = OSA_R(64.0) * (osa_real)m * OSA_REAL_EPS * kappa;
    if (!(rho < OSA_R(1.0))) return 1;
    for (i = 0; i < q->n; i++) {
        if (state[i] == 0) {
            if (osa_fabs(z[i]) - q->b[i] - q->tolp[i] > rho * zmax) return 0;
        } else {
            osa_real reach = OSA_R(0.0);
            for (j = 0; j < q->n; j++)
                if (state[j] == 0) reach += osa_fabs(q->H[i][j]);
            if ((osa_real)state[i] * r[i] - q->told[i] > rho * zmax * reach) return 0;
        }
    }
    return 1;
}

/* Point of the set `state` (free variables = f's block: solved with the
 * others at their bounds), its gradient r and KKT violation.
 *
 * A point that fails the KKT check by what rounding may explain
 * (rounding_may_explain) gets up to REFINE_STEPS steps of iterative
 * refinement, Hs_FF dz = -r_F, with r computed in twice the working
 * precision (gradient_accurate); a step is kept only if the point then
 * violates less. Two failures of the plain solve make this necessary:
 *  - it is backward stable relative to |L||L'|, not to |Hs|: a row whose
 *    couplings are tiny next to a free variable of a huge scaled box loses
 *    its own terms (Hs_32 = 4.5e-250 beside |z_2| = 1.6e32: z_3 came back 0
 *    with r_3 = -1.06e6 against a tolerance of 3e-8);
 *  - its forward error, ~cond(Hs_FF) eps |z|, reaches the bound rows through
 *    Hs_AF and decides their multipliers' signs: beside a block of condition
 *    ~1e10 neither bound of x_3 had the right sign, x_3 free left its box, and
 *    a wrong set was taken (fuzz_box_qp.c: r_2 = 1.44e117 at x_2's upper bound
 *    against a tolerance of 1e116; x_1 at its upper bound with r_1 = 0.056
 *    where x = 0 is the optimum).
 * A step with a working-precision residual mends the first only (Skeel,
 * Math. Comp. 35, 1980); with the residual in twice the precision each step
 * also divides the forward error by ~1/(cond eps) (Higham, Accuracy and
 * Stability, sec. 12.1), so two steps leave the point as accurate as the
 * rounded data allow while cond < 1/eps. A point that passes is never moved
 * (moving one flipped a degenerate multiplier of an ill-conditioned
 * rotor-mode block, fuzz/corpus/fuzz_rotor_qp/refinement-ill-conditioned-free-block),
 * and a refined one that violates more is dropped, so refinement never makes
 * a passing set fail. It is part of one set's evaluation, not an iteration. */
static osa_real eval_set(const scaled_qp *q, const factor *f, const int state[NQ], osa_real z[NQ],
                         osa_real r[NQ])
{
    int i, j, k, step, n = q->n, m = f->m;
    osa_real y[NQ], zr[NQ], rr[NQ] = { OSA_R(0.0) }, v, vr, stat;
    for (i = 0; i < n; i++) z[i] = (osa_real)state[i] * q->b[i];
    for (k = 0; k < m; k++) {
        int fi = f->idx[k];
        osa_real s = -q->g[fi];
        for (j = 0; j < n; j++)
            if (state[j] != 0) s -= q->H[fi][j] * z[j];
        y[k] = s;
    }
    block_solve(f, y);
    for (k = 0; k < m; k++) z[f->idx[k]] = y[k];
    v = kkt_violation(q, state, z, r, &stat);
    if (!(v > OSA_R(1.0)) || m == 0 || !rounding_may_explain(q, f, state, z, r, stat)) return v;
    for (step = 0; step < REFINE_STEPS; step++) {
        gradient_accurate(q, z, rr);
        for (k = 0; k < m; k++) y[k] = -rr[f->idx[k]];
        block_solve(f, y);
        for (i = 0; i < NQ; i++) zr[i] = i < n ? z[i] : OSA_R(0.0);
        for (k = 0; k < m; k++) zr[f->idx[k]] += y[k];
        vr = kkt_violation(q, state, zr, rr, &stat);
        if (!(vr < v)) break;
        for (i = 0; i < n; i++) {
            z[i] = zr[i];
            r[i] = rr[i];
        }
        v = vr;
    }
    return v;
}

/* Objective of z clamped to the box (the clamped point is what is returned). */
static osa_real objective_clamped(const scaled_qp *q, const osa_real z[NQ])
{
    int i, j;
    osa_real zc[NQ], f = OSA_R(0.0);
    for (i = 0; i < q->n; i++) zc[i] = osa_clamp(z[i], -q->b[i], q->b[i]);
    for (i = 0; i < q->n; i++) {
        osa_real s = OSA_R(0.5) * q->H[i][i] * zc[i];
        for (j = 0; j < i; j++) s += q->H[i][j] * zc[j];
        f += zc[i] * (s + q->g[i]);
    }
    return f;
}

static void state_from_code(int n, int freemask, int code, int state[NQ])
{
    int i;
    for (i = 0; i < n; i++) {
        if (freemask & (1 << i))
            state[i] = 0;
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
                      int *work)
{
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
                    for (i = 0; i < n; i++) {
                        best_state[i] = state[i];
                        best_z[i] = z[i];
                    }
                }
            } else if (!have_ok) {
                /* fallback ranking: convex by violation, non-convex by objective */
                obj = convex ? OSA_R(0.0) : objective_clamped(q, z);
                if (!have_any || (convex ? v < least_v : obj < least_f)) {
                    have_any = 1;
                    least_v = v;
                    least_f = obj;
                    for (i = 0; i < n; i++) {
                        least_state[i] = state[i];
                        least_z[i] = z[i];
                    }
                }
            }
        }
    }
    if (!have_ok) {
        /* freemask 0 always factors, so have_any is set */
        for (i = 0; i < n; i++) {
            best_state[i] = least_state[i];
            best_z[i] = least_z[i];
        }
    }
}

/* ---- fast path: fixed 4x4 code on the padded scaled problem ---- */

/* LDL' factorisation of the full (padded) scaled Hessian, no square roots:
 * L unit lower below the diagonal, 1/D_jj on it. 0 if a pivot is <= piv
 * (the pivots are those of the Cholesky factorisation, squared). */
static int ldl4(const osa_real A[NQ][NQ], osa_real L[NQ][NQ], osa_real piv)
{
    osa_real W[NQ][NQ]; /* W[i][j] = L_ij D_jj */
    int i, j, k;
    for (j = 0; j < NQ; j++) {
        osa_real d = A[j][j], id;
        for (k = 0; k < j; k++) d -= W[j][k] * L[j][k];
        if (!(d > piv)) return 0;
        id = OSA_R(1.0) / d;
        L[j][j] = id;
        for (i = j + 1; i < NQ; i++) {
            osa_real s = A[i][j];
            for (k = 0; k < j; k++) s -= W[i][k] * L[j][k];
            W[i][j] = s;
            L[i][j] = s * id;
        }
    }
    return 1;
}

/* Full KKT check of the set st at z, with the gradient r recomputed from the
 * data: free z inside its box and stationary, multipliers of the right sign
 * at the bounds. Stationarity is held to STAT_TOL = 8 eps of the gradient
 * scale, what a backward-stable solve of the free block gives: a looser
 * residual would let an updated point sit up to KKT_TOL * (condition) away
 * from the exact one, beyond what the data determine. */
static int kkt_pass(const scaled_qp *q, const int st[NQ], const osa_real z[NQ], osa_real r[NQ])
{
    int i, j, ok = 1;
    for (i = 0; i < NQ; i++) {
        osa_real ri = q->g[i];
        for (j = 0; j < NQ; j++) ri += q->H[i][j] * z[j];
        r[i] = ri;
        if (st[i] == 0)
            ok &=
                (osa_fabs(z[i]) - q->b[i] <= q->tolp[i]) & (osa_fabs(ri) * STAT_DIV <= q->told[i]);
        else
            ok &= (osa_real)st[i] * ri <= q->told[i];
    }
    return ok;
}

/* Symmetric sweep of T on k (Goodnight): with the bounds A swept, T holds
 * -K_AA^-1, K_FA K_AA^-1 and K_FF - K_FA K_AA^-1 K_AF (the inverse of the
 * free block of Hs). inverse = 1 undoes a sweep. One division, fixed size. */
static void sweep(osa_real T[NQ][NQ], int k, int inverse)
{
    osa_real d = T[k][k], id = OSA_R(1.0) / d, col[NQ];
    int i, j;
    for (i = 0; i < NQ; i++) col[i] = T[i][k];
    for (i = 0; i < NQ; i++)
        for (j = 0; j < NQ; j++) T[i][j] -= col[i] * col[j] * id;
    for (i = 0; i < NQ; i++) T[i][k] = T[k][i] = inverse ? -col[i] * id : col[i] * id;
    T[k][k] = -id;
}

/* Goldfarb-Idnani dual active set on bounds, from the unconstrained z (see
 * the top of the file). On return st is the active set and z its point; 1 if
 * it terminated (no bound violated beyond tolerance) and the result passed
 * the KKT check, 0 otherwise (cap, breakdown, rounding). */
static int dual_active_set(const scaled_qp *q, const osa_real L[NQ][NQ], osa_real z[NQ], int st[NQ],
                           int *work)
{
    osa_real Li[NQ][NQ], T[NQ][NQ], u[NQ], fr[NQ];
    int steps = 0, i, j, k;
    /* Li = L^-1 (unit lower), T = K = Li' D^-1 Li = Hs^-1 */
    for (j = 0; j < NQ; j++) {
        Li[j][j] = OSA_R(1.0);
        for (i = j + 1; i < NQ; i++) {
            osa_real s = L[i][j];
            for (k = j + 1; k < i; k++) s += L[i][k] * Li[k][j];
            Li[i][j] = -s;
        }
    }
    for (i = 0; i < NQ; i++)
        for (j = 0; j <= i; j++) {
            osa_real s = OSA_R(0.0);
            for (k = i; k < NQ; k++) s += Li[k][i] * L[k][k] * Li[k][j];
            T[i][j] = T[j][i] = s;
        }
    for (i = 0; i < NQ; i++) {
        st[i] = 0;
        u[i] = OSA_R(0.0);
        fr[i] = OSA_R(1.0); /* 1 free, 0 active */
    }
    for (;;) {
        int p = -1, sp;
        osa_real worst = OSA_R(0.0), spr;
        for (i = 0; i < NQ; i++) {
            osa_real e = osa_fabs(z[i]) - q->b[i];
            if (st[i] == 0 && e > q->tolp[i] && e > worst) {
                worst = e;
                p = i;
            }
        }
        if (p < 0) {
            /* Terminated. Check; if the updates left the free block off
             * stationarity, one step of refinement with T_FF = Hs_FF^-1. */
            osa_real r[NQ], dz[NQ];
            if (kkt_pass(q, st, z, r)) return 1;
            for (i = 0; i < NQ; i++) {
                osa_real sum = OSA_R(0.0);
                for (j = 0; j < NQ; j++) sum += T[i][j] * fr[j] * r[j];
                dz[i] = fr[i] * sum;
            }
            for (i = 0; i < NQ; i++) z[i] -= dz[i];
            return kkt_pass(q, st, z, r);
        }
        sp = z[p] > OSA_R(0.0) ? 1 : -1;
        spr = (osa_real)sp;
        for (;;) {
            /* direction d = K_red e_p (zero on A), dual direction r on A */
            osa_real d[NQ], r[NQ], t1 = OSA_REAL_MAX, t2, dp = T[p][p], t;
            int kd = -1;
            if (steps == DUAL_MAX_STEPS) return 0;
            steps++;
            (*work)++;
            if (!(dp > OSA_R(0.5))) return 0; /* >= 1 in exact arithmetic */
            t2 = (spr * z[p] - q->b[p]) / dp;
            for (i = 0; i < NQ; i++) {
                d[i] = fr[i] * T[i][p];
                r[i] = spr * (osa_real)st[i] * T[p][i];
                if (r[i] > OSA_R(0.0) && u[i] < t1 * r[i]) {
                    t1 = u[i] / r[i];
                    kd = i;
                }
            }
            t = (kd >= 0 && t1 < t2) ? (t1 > OSA_R(0.0) ? t1 : OSA_R(0.0)) : t2;
            for (i = 0; i < NQ; i++) {
                osa_real ui = u[i] - t * r[i];
                z[i] -= t * spr * d[i];
                u[i] = ui > OSA_R(0.0) ? ui : OSA_R(0.0);
            }
            u[p] += t;
            if (kd >= 0 && t1 < t2) { /* partial step: drop kd, back into the free block */
                st[kd] = 0;
                u[kd] = OSA_R(0.0);
                fr[kd] = OSA_R(1.0);
                sweep(T, kd, 1);
            } else { /* full step: p joins the active set, exactly at its bound */
                z[p] = spr * q->b[p];
                st[p] = sp;
                fr[p] = OSA_R(0.0);
                sweep(T, p, 0);
                break;
            }
        }
    }
}

/* Dual tolerances, relative to the size of the terms of the gradient,
 * |g_i| + sum_j |H_ij| b_j (a global scale would let a variable with a wide
 * scaled box swamp the others); only the constrained paths need them.
 * sc = 0: zero-width boxes and zero gradient, any sign is exact. */
static void dual_tolerances(scaled_qp *q)
{
    int i, j;
    for (i = 0; i < NQ; i++) {
        osa_real sc = osa_fabs(q->g[i]);
        for (j = 0; j < NQ; j++) sc += osa_fabs(q->H[i][j]) * q->b[j];
        q->told[i] = sc > OSA_R(0.0) ? KKT_TOL * sc : OSA_REAL_MAX;
    }
}

/* Every row of the gradient r = Hs z + gs within its dual tolerance. */
static int stationary(const scaled_qp *q, const osa_real z[NQ])
{
    int i, j, ok = 1;
    for (i = 0; i < NQ; i++) {
        osa_real ri = q->g[i];
        for (j = 0; j < NQ; j++) ri += q->H[i][j] * z[j];
        ok &= osa_fabs(ri) <= q->told[i];
    }
    return ok;
}

/* Fast path on the padded scaled problem: 1 if (st, z) passed the KKT check;
 * -1 if Hs is not (numerically) positive definite; 0 if not decided. */
static int fast_path(scaled_qp *q, int st[NQ], osa_real z[NQ], int *work)
{
    osa_real L[NQ][NQ], y[NQ];
    int i, k, inside = 1;
    if (!ldl4(q->H, L, q->piv)) return -1;
    for (i = 0; i < NQ; i++) {
        osa_real s = -q->g[i];
        for (k = 0; k < i; k++) s -= L[i][k] * y[k];
        y[i] = s;
    }
    for (i = NQ - 1; i >= 0; i--) {
        osa_real s = y[i] * L[i][i];
        for (k = i + 1; k < NQ; k++) s -= L[k][i] * z[k];
        z[i] = s;
    }
    (*work)++;
    for (i = 0; i < NQ; i++) {
        st[i] = 0;
        inside &= osa_fabs(z[i]) - q->b[i] <= q->tolp[i];
    }
    dual_tolerances(q);
    /* All free and inside: the KKT check is stationarity, row by row. The
     * solve is backward stable only normwise: a row whose gradient terms are
     * tiny next to another row's (scaled |g| 1e42 beside 1e91, found by
     * fuzz/fuzz_box_qp.c) can be far from stationary, and then the
     * enumeration decides. */
    if (inside) return stationary(q, z) ? 1 : 0;
    if (dual_active_set(q, L, z, st, work)) return 1;
    {
        /* rounding in the updates: the set's point, directly */
        factor f;
        osa_real r[NQ];
        int mask = 0;
        for (i = 0; i < q->n; i++)
            if (st[i] == 0) mask |= 1 << i;
        (*work)++;
        if (factor_block(q, mask, &f) && eval_set(q, &f, st, z, r) <= OSA_R(1.0)) return 1;
    }
    return 0;
}

/* Data whose scaled problem cannot leave the normal range: every nonzero
 * |H_ij|, |g_i|, |lo_i|, |hi_i| in [2^-k, 2^k]. Then s_i is in [2^-k/2, 2^k/2],
 * a nonzero half-width or centre is at least 2^-(k+p) (p: bits of the
 * significand), and the least nonzero scaled datum, a dual tolerance
 * 128 eps |Hs_ij| b_j, is at least 2^-(3.5k+2p-8): normal for k = 256 in
 * double, 24 in float. The second of solve's three tests of lost bits. */
#ifdef OSA_SINGLE
#define SAFE_MIN  OSA_R(5.9604644775390625e-8) /* 2^-24 */
#define SAFE_MAX  OSA_R(16777216.0)            /* 2^24 */
#define TINY_LIFT OSA_R(1.2676506002282294e30) /* 2^100 */
#else
#define SAFE_MIN  8.6361685550944446e-78  /* 2^-256 */
#define SAFE_MAX  1.157920892373162e+77   /* 2^256 */
#define TINY_LIFT 4.1495155688809929e+180 /* 2^600 */
#endif
/* Whether 0 < |x| < SAFE_MIN or |x| > SAFE_MAX, as the sign of
 * (|x| TINY_LIFT)(SAFE_MIN - |x|)(SAFE_MAX - |x|): > 0 exactly then. 0 gives 0;
 * the lift keeps the least subnormal's product clear of underflow; a product
 * that overflows is +-inf with the right sign. No compare per entry. */
static osa_real out_of_range(osa_real x)
{
    osa_real a = osa_fabs(x);
    return ((a * TINY_LIFT) * (SAFE_MIN - a)) * (SAFE_MAX - a);
}

OUT_OF_LINE int safe_range(const osa_real H[NQ][NQ], const osa_real g[NQ], const osa_real lo[NQ],
                           const osa_real hi[NQ])
{
    osa_real worst = OSA_R(0.0);
    int i, j;
    for (i = 0; i < NQ; i++) {
        worst = rmax(worst, out_of_range(g[i]));
        worst = rmax(worst, out_of_range(lo[i]));
        worst = rmax(worst, out_of_range(hi[i]));
        for (j = i; j < NQ; j++) worst = rmax(worst, out_of_range(H[i][j])); /* symmetric */
    }
    return !(worst > OSA_R(0.0));
}

/* The least of m and |v|, where v is the product of a and b; 0 * b and a * 0
 * do not count (they are exact). */
static osa_real least_product(osa_real m, osa_real a, osa_real b, osa_real v)
{
    return rmin(m, a != OSA_R(0.0) && b != OSA_R(0.0) ? osa_fabs(v) : OSA_REAL_MAX);
}

/* The least nonzero datum of the scaled problem q, with the products that
 * made it, recomputed as solve computes them (H, g, lo, hi: the padded data,
 * symmetric H; q's diagonal is already the unit one, as it is by
 * construction). Below the normal range iff the scaling lost bits: a
 * subnormal datum, or a nonzero product rounded to 0 (then the scaled KKT
 * check can take a wrong set, kkt_violation_data). The last of solve's three
 * tests. */
COLD_PATH osa_real least_scaled_datum(const scaled_qp *q, const osa_real H[NQ][NQ],
                                      const osa_real g[NQ], const osa_real lo[NQ],
                                      const osa_real hi[NQ], const osa_real c[NQ],
                                      const osa_real s[NQ])
{
    osa_real m = OSA_REAL_MAX;
    int i, j;
    for (i = 0; i < NQ; i++) {
        osa_real half = OSA_R(0.5) * hi[i] - OSA_R(0.5) * lo[i], gc = g[i], sc = osa_fabs(q->g[i]);
        m = least_product(m, OSA_R(0.5), hi[i] - lo[i], half);
        m = least_product(m, half, OSA_R(1.0), q->b[i]);
        m = least_product(m, KKT_TOL, q->b[i], q->tolp[i]);
        for (j = 0; j < NQ; j++) {
            osa_real hsi = H[i][j] * s[i], hc = H[i][j] * c[j];
            gc += hc;
            m = least_product(m, H[i][j], s[i], hsi);
            m = least_product(m, hsi, s[j], q->H[i][j]);
            m = least_product(m, H[i][j], c[j], hc);
            sc += osa_fabs(q->H[i][j]) * q->b[j];
        }
        m = least_product(m, gc, s[i], q->g[i]);
        m = least_product(m, KKT_TOL, sc, KKT_TOL * sc); /* dual tolerance */
    }
    return m;
}

/* Every gradient and objective term over the scaled box is finite:
 * b_i (|g_i| + sum_j |H_ij| b_j) <= OSA_REAL_MAX / 16 for every i. Beyond that
 * the dual tolerances and the objective of the enumeration overflow to inf,
 * every set "passes" and the first is taken (H ~ 5.6e-13 beside g ~ 1.35e302
 * on a box of 4.5e307 returned OK with multipliers of the wrong sign,
 * fuzz/fuzz_rotor_qp.c): such data are reported as data that overflow. */
static int objective_representable(const scaled_qp *q, osa_real *least)
{
    int i, j, ok = 1;
    for (i = 0; i < NQ; i++) {
        osa_real sc = osa_fabs(q->g[i]);
        for (j = 0; j < NQ; j++) sc += osa_fabs(q->H[i][j]) * q->b[j];
        ok &= sc * q->b[i] <= OSA_REAL_MAX / OSA_R(16.0);
        *least = rmin(*least, KKT_TOL * sc); /* the dual tolerance (dual_tolerances) */
    }
    return ok;
}

/* Safe point for bad input: box midpoint where the bounds allow, else 0 moved
 * into whatever finite bound exists. */
static void safe_point(int n, const osa_real lo[NQ], const osa_real hi[NQ], osa_real x[NQ])
{
    int i;
    for (i = 0; i < n; i++) {
        int flo = osa_isfinite(lo[i]), fhi = osa_isfinite(hi[i]);
        osa_real v = OSA_R(0.0);
        if (flo && fhi)
            v = osa_clamp(OSA_R(0.5) * lo[i] + OSA_R(0.5) * hi[i], lo[i], hi[i]); /* halving a
                                              denormal rounds it to 0: clamp (fuzz_box_qp.c) */
        else if (flo && v < lo[i])
            v = lo[i];
        else if (fhi && v > hi[i])
            v = hi[i];
        x[i] = v;
    }
}

static void fill_info(osa_qp_info *info, int n, const osa_real lo[NQ], const osa_real hi[NQ],
                      const osa_real x[NQ], int work)
{
    int i;
    if (!info) return;
    info->iterations = work;
    for (i = 0; i < NQ; i++) {
        int a = 0;
        if (i < n) {
            if (x[i] <= lo[i])
                a = -1;
            else if (x[i] >= hi[i])
                a = 1;
        }
        info->active[i] = a;
    }
}

static osa_qp_status solve(int n, const osa_real H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                           const osa_real g[OSA_QP_MAX_N], const osa_real lo[OSA_QP_MAX_N],
                           const osa_real hi[OSA_QP_MAX_N], osa_real x[OSA_QP_MAX_N],
                           osa_qp_info *info, int exhaustive)
{
    scaled_qp q;
    data_units u;
    osa_real Hs[NQ][NQ], gp[NQ], lp[NQ], hp[NQ], s[NQ], c[NQ], z[NQ], f4[NQ], fin;
    osa_real row_least[NQ], least; /* the least |scaled datum|, zeros included */
    osa_real centre_zero[NQ];      /* MIN_NORMAL where c_j = 0 */
    int state[NQ], i, j, work = 0, diagonal = 1, convex = 1, bad = 0;

    if (n < 1 || n > NQ) {
        for (i = 0; i < NQ; i++) x[i] = OSA_R(0.0);
        if (info) {
            info->iterations = 0;
            for (i = 0; i < NQ; i++) info->active[i] = 0;
        }
        return OSA_QP_BAD_BOUNDS;
    }

    /* Padded copy: variables n..3 are decoupled unit variables in [-1, 1]
     * with g = 0 (optimum 0, strictly inside), so that everything below runs
     * fixed-size code; only the first n components are ever returned. */
    for (i = 0; i < NQ; i++) {
        for (j = 0; j < NQ; j++) Hs[i][j] = (i == j) ? OSA_R(1.0) : OSA_R(0.0);
        gp[i] = OSA_R(0.0);
        lp[i] = OSA_R(-1.0);
        hp[i] = OSA_R(1.0);
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) Hs[i][j] = H[i][j];
        gp[i] = g[i];
        lp[i] = lo[i];
        hp[i] = hi[i];
    }
    /* v * 0 is 0 for finite v and NaN otherwise: one test for all inputs
     * (four independent sums, not one long dependency chain). */
    for (i = 0; i < NQ; i++) f4[i] = (gp[i] * OSA_R(0.0) + lp[i] * OSA_R(0.0)) + hp[i] * OSA_R(0.0);
    for (i = 0; i < NQ; i++) {
        for (j = 0; j < NQ; j++) f4[j] += Hs[i][j] * OSA_R(0.0);
        bad |= lp[i] > hp[i];
    }
    fin = (f4[0] + f4[1]) + (f4[2] + f4[3]);
    if (fin != OSA_R(0.0) || bad) {
        /* midpoints: inside every box that is not empty */
        safe_point(n, lo, hi, x);
        fill_info(info, n, lo, hi, x, 0);
        return fin != OSA_R(0.0) ? OSA_QP_NONFINITE_INPUT : OSA_QP_BAD_BOUNDS;
    }

    /* Symmetric part; halves first so that it cannot overflow. */
    for (i = 0; i < NQ; i++) {
        for (j = 0; j < i; j++) {
            osa_real v = OSA_R(0.5) * Hs[i][j] + OSA_R(0.5) * Hs[j][i];
            Hs[i][j] = Hs[j][i] = v;
            diagonal &= v == OSA_R(0.0);
        }
        convex &= Hs[i][i] >= REAL_MIN_NORMAL;
    }

    if (diagonal && convex) {
        /* Separable: each component is a 1-D problem, exact clipping. */
        for (i = 0; i < n; i++) x[i] = osa_clamp(-g[i] / Hs[i][i], lo[i], hi[i]);
        fill_info(info, n, lo, hi, x, 1);
        return OSA_QP_OK;
    }

    /* Scaling: Jacobi when the diagonal allows it, else the box half-width
     * (non-convex case only; it just keeps numbers O(1)). */
    q.n = n;
    q.u = NULL;
    for (i = 0; i < NQ; i++) {
        osa_real half = OSA_R(0.5) * hp[i] - OSA_R(0.5) * lp[i];
        c[i] = OSA_R(0.5) * lp[i] + OSA_R(0.5) * hp[i];
        if (convex) {
            osa_real sq = osa_sqrt(Hs[i][i]);
            s[i] = OSA_R(1.0) / sq;
            q.b[i] = half * sq;
        } else {
            s[i] = half > OSA_R(0.0) ? half : OSA_R(1.0);
            q.b[i] = half / s[i];
        }
        row_least[i] = rmin(osa_fabs(half), osa_fabs(q.b[i]));
        /* H_ij c_j of a centre 0 (a symmetric box) is exact: not a loss */
        centre_zero[i] = c[i] == OSA_R(0.0) ? REAL_MIN_NORMAL : OSA_R(0.0);
        z[i] = OSA_R(0.0);
    }
    for (i = 0; i < NQ; i++) {
        osa_real gc = gp[i];
        for (j = 0; j < NQ; j++) {
            osa_real hsi = Hs[i][j] * s[i], hc = Hs[i][j] * c[j];
            q.H[i][j] = hsi * s[j];
            gc += hc;
            row_least[i] = rmin(row_least[i], rmin(rmin(osa_fabs(hsi), osa_fabs(q.H[i][j])),
                                                   osa_fabs(hc) + centre_zero[j]));
        }
        q.g[i] = gc * s[i];
        f4[i] = q.g[i] * OSA_R(0.0) + q.b[i] * OSA_R(0.0);
        /* Primal tolerance: a fraction of the variable's own box, so that
         * clamping an accepted point moves it by no more than that (a looser
         * one lets clamping break stationarity of the others). */
        q.tolp[i] = KKT_TOL * q.b[i];
        row_least[i] = rmin(row_least[i], rmin(osa_fabs(q.g[i]), q.tolp[i]));
    }
    least = rmin(rmin(row_least[0], row_least[1]), rmin(row_least[2], row_least[3]));
    for (i = 0; i < NQ; i++) {
        for (j = 0; j < NQ; j++) f4[j] += q.H[i][j] * OSA_R(0.0);
        if (convex) q.H[i][i] = OSA_R(1.0);
    }
    fin = (f4[0] + f4[1]) + (f4[2] + f4[3]);
    if (fin != OSA_R(0.0) || !objective_representable(&q, &least)) {
        safe_point(n, lo, hi, x);
        fill_info(info, n, lo, hi, x, 0);
        return OSA_QP_NONFINITE_INPUT;
    }

    if (convex) {
        int done = 0;
        q.piv = PIVOT_TOL;
        /* Whether the scaling lost bits, in three tests from the cheapest: no
         * scaled datum below the normal range, zeros included (all the coupled
         * and rotor problems of bench/bench_qp.c pass it); data in the safe
         * range (safe_range: exact zeros allowed); the exact test
         * (least_scaled_datum). */
        if (least < REAL_MIN_NORMAL && !safe_range((const osa_real(*)[NQ])Hs, gp, lp, hp) &&
            least_scaled_datum(&q, (const osa_real(*)[NQ])Hs, gp, lp, hp, c, s) < REAL_MIN_NORMAL) {
            /* Scaled data below the normal range: the scaled KKT check may take
             * a wrong set, so the enumeration decides, with the check in the
             * data's units (kkt_violation_data). */
            u.H = (const osa_real(*)[NQ])Hs;
            u.g = gp;
            u.lo = lp;
            u.hi = hp;
            u.c = c;
            u.s = s;
            data_tolerances(&u, n);
            q.u = &u;
        }
        if (!exhaustive && !q.u) {
            done = fast_path(&q, state, z, &work);
            if (done < 0) convex = 0; /* H not (numerically) PD */
        } else {
            factor f;
            if (!factor_block(&q, (1 << n) - 1, &f)) convex = 0;
        }
        if (convex && done <= 0) {
            dual_tolerances(&q);
            work = OSA_QP_FAST_MAX_ITER;
            enumerate(&q, 1, state, z, &work);
        }
    }
    if (!convex) {
        /* Pivot threshold relative to the largest entry: the diagonal is not unit here. */
        osa_real hmax = OSA_R(0.0);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) hmax = rmax(hmax, osa_fabs(q.H[i][j]));
        q.piv = PIVOT_TOL * hmax;
        dual_tolerances(&q);
        work = OSA_QP_FAST_MAX_ITER;
        enumerate(&q, 0, state, z, &work);
    }

    /* Back to x; bound values are copied, not recomputed, so they are exact. */
    for (i = 0; i < n; i++) {
        if (state[i] < 0)
            x[i] = lo[i];
        else if (state[i] > 0)
            x[i] = hi[i];
        else
            x[i] = osa_clamp(c[i] + s[i] * z[i], lo[i], hi[i]);
        /* finite data whose solution overflows in the scaled variables (|g| ~ 1e303
         * with H ~ 1e-9, fuzz_rotor_qp.c): reported like scaled data that overflow */
        if (!osa_isfinite(x[i])) {
            safe_point(n, lo, hi, x);
            fill_info(info, n, lo, hi, x, work);
            return OSA_QP_NONFINITE_INPUT;
        }
    }
    /* a problem whose scaling lost bits: the point its check accepted, from the same x */
    if (q.u) {
        osa_real r[NQ], stat;
        data_point(&q, state, z, x, r, &stat);
    }
    fill_info(info, n, lo, hi, x, work);
    return convex ? OSA_QP_OK : OSA_QP_NOT_CONVEX;
}

osa_qp_status osa_box_qp4_solve(int n, const osa_real H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                                const osa_real g[OSA_QP_MAX_N], const osa_real lo[OSA_QP_MAX_N],
                                const osa_real hi[OSA_QP_MAX_N], osa_real x[OSA_QP_MAX_N],
                                osa_qp_info *info)
{
    return solve(n, H, g, lo, hi, x, info, 0);
}

osa_qp_status osa_box_qp4_solve_exhaustive(int n, const osa_real H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                                           const osa_real g[OSA_QP_MAX_N],
                                           const osa_real lo[OSA_QP_MAX_N],
                                           const osa_real hi[OSA_QP_MAX_N],
                                           osa_real x[OSA_QP_MAX_N], osa_qp_info *info)
{
    return solve(n, H, g, lo, hi, x, info, 1);
}
