/* Prioritized rotor allocation (model.md §2e, "Prioritized allocation"), see
 * rotor_alloc.h.
 *
 * With the thrust T of stage 1 fixed, rotor i needs
 *     w_i = Ai[i][0] T + Ai[i][1] U2 + Ai[i][2] U3 + Ai[i][3] U4   in [wl, wh]
 * (Ai = A^-1). Where k_i = Ai[i][3] != 0 this bounds U4 from below and above
 * by affine functions of x = (U2, U3), lower_i(x) <= U4 <= upper_i(x), and a
 * U4 exists for x iff lower_i(x) <= upper_j(x) for all i, j (Fourier-Motzkin;
 * i = j holds always, as (wh - wl) / |k_i| >= 0). Where k_i = 0, w_i bounds x
 * directly. So the achievable x at thrust T is the polygon a_r . x <= b_r,
 * r < OSA_ALLOC_MAX_ROWS. Its QP min (x - xf)' P (x - xf) (P > 0) has a unique
 * minimiser x*, which is the minimiser over the lines of its active rows:
 * xf itself (none active), the P-projection of xf onto one line, or the
 * intersection of two lines. Of these candidates, those that can be x* are
 * evaluated (solve_stage2); the feasible one of least cost is x* (every
 * feasible candidate costs at least as much as x*). Then U4 is clamped into [max_i lower_i(x*),
 * min_j upper_j(x*)]. */
#include "osampc/rotor_alloc.h"
#include "finite.h"

/* Feasibility tolerance of a candidate, relative to the terms of its row. */
#define FEAS_TOL (OSA_R(64.0) * OSA_REAL_EPS)
/* ... and an absolute floor far below any command of interest, so that a row
 * of zeros at x = 0 does not divide by zero. */
#define TOL_FLOOR OSA_R(1e-30)
/* Two rows (or two slopes) are parallel when their determinant is below this, relative to
 * their sizes. */
#define PARALLEL_TOL (OSA_R(16.0) * OSA_REAL_EPS)

/* An affine function c + a . x of x = (U2, U3). */
typedef struct {
    osa_real c, a[2];
    osa_real c_terms; /* |terms| c was summed from: its rounding is eps times this */
} affine;

typedef struct {
    int n;
    osa_real a[OSA_ALLOC_MAX_ROWS][2], b[OSA_ALLOC_MAX_ROWS];
    osa_real b_terms[OSA_ALLOC_MAX_ROWS]; /* |terms| of b: b cancels (float: 1e5 - 1e5) */
} polygon;

/* The U4 bounds of rotor i at thrust T (k_i != 0): w_i = wb at U4 = bound,
 * of slope a (the same for both bounds of a rotor). */
static affine u4_bound(const osa_real Ai[4][4], int i, osa_real T, osa_real wb, const osa_real a[2])
{
    affine f;
    osa_real k = Ai[i][3];
    f.c = (wb - Ai[i][0] * T) / k;
    f.c_terms = (osa_fabs(wb) + osa_fabs(Ai[i][0] * T)) / osa_fabs(k);
    f.a[0] = a[0];
    f.a[1] = a[1];
    return f;
}

static void add_row(polygon *pg, osa_real a0, osa_real a1, osa_real b, osa_real b_terms)
{
    pg->a[pg->n][0] = a0;
    pg->a[pg->n][1] = a1;
    pg->b[pg->n] = b;
    pg->b_terms[pg->n] = b_terms;
    pg->n++;
}

/* The polygon of achievable x = (U2, U3) at thrust T. */
static void polygon_at_thrust(const osa_real Ai[4][4], osa_real wl, osa_real wh, osa_real T,
                              polygon *pg, affine lower[4], affine upper[4], int has_u4[4])
{
    int i, j;
    pg->n = 0;
    for (i = 0; i < 4; i++) {
        has_u4[i] = Ai[i][3] != OSA_R(0.0);
        if (has_u4[i]) {
            int pos = Ai[i][3] > OSA_R(0.0);
            const osa_real a[2] = { -Ai[i][1] / Ai[i][3], -Ai[i][2] / Ai[i][3] };
            lower[i] = u4_bound(Ai, i, T, pos ? wl : wh, a);
            upper[i] = u4_bound(Ai, i, T, pos ? wh : wl, a);
        } else { /* wl <= Ai[i][0] T + Ai[i][1..2] . x <= wh */
            osa_real t = osa_fabs(Ai[i][0] * T);
            add_row(pg, Ai[i][1], Ai[i][2], wh - Ai[i][0] * T, wh + t);
            add_row(pg, -Ai[i][1], -Ai[i][2], Ai[i][0] * T - wl, wl + t);
        }
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            if (i != j && has_u4[i] && has_u4[j]) /* lower_i(x) <= upper_j(x) */
                add_row(pg, lower[i].a[0] - upper[j].a[0], lower[i].a[1] - upper[j].a[1],
                        upper[j].c - lower[i].c, upper[j].c_terms + lower[i].c_terms);
}

/* Largest violation of the rows at x, in units of each row's tolerance. */
static osa_real violation(const polygon *pg, const osa_real x[2])
{
    osa_real v = OSA_R(0.0);
    int r;
    for (r = 0; r < pg->n; r++) {
        osa_real t0 = pg->a[r][0] * x[0], t1 = pg->a[r][1] * x[1];
        osa_real e = t0 + t1 - pg->b[r], tol;
        if (!(e > OSA_R(0.0))) continue; /* satisfied: no tolerance needed */
        tol = FEAS_TOL * (osa_fabs(t0) + osa_fabs(t1) + pg->b_terms[r]) + TOL_FLOOR;
        if (e / tol > v) v = e / tol;
    }
    return v;
}

typedef struct {
    osa_real P[2][2], Pinv[2][2], xf[2];
    int have_ok;
    osa_real best_cost, best_x[2], least_v, least_x[2];
} stage2;

static void consider(stage2 *s, const polygon *pg, const osa_real x[2], int *work)
{
    osa_real d0 = x[0] - s->xf[0], d1 = x[1] - s->xf[1], v, cost;
    (*work)++;
    if (!osa_isfinite(x[0]) || !osa_isfinite(x[1])) return;
    cost = s->P[0][0] * d0 * d0 + OSA_R(2.0) * s->P[0][1] * d0 * d1 + s->P[1][1] * d1 * d1;
    /* no better than a feasible one already found: it cannot be the answer */
    if (s->have_ok && !(cost < s->best_cost)) return;
    v = violation(pg, x);
    if (v <= OSA_R(1.0)) {
        if (!s->have_ok || cost < s->best_cost) {
            s->have_ok = 1;
            s->best_cost = cost;
            s->best_x[0] = x[0];
            s->best_x[1] = x[1];
        }
    } else if (v < s->least_v) {
        s->least_v = v;
        s->least_x[0] = x[0];
        s->least_x[1] = x[1];
    }
}

/* The candidate x_f - Pinv a t, the P-projection of x_f onto a row's line (pa = Pinv a). */
static void project(stage2 *s, const polygon *pg, const osa_real pa[2], osa_real t, int *work)
{
    osa_real y[2];
    y[0] = s->xf[0] - pa[0] * t;
    y[1] = s->xf[1] - pa[1] * t;
    consider(s, pg, y, work);
}

/* Stage 2: the exact minimiser over the polygon (see the top of the file).
 * The candidates are taken in three groups, and the first group with a
 * feasible candidate decides (model.md (2e.11)):
 * - x_f (feasible: the unconstrained optimum);
 * - the projections onto the lines of the rows x_f violates: a feasible one
 *   is the optimum over a half-plane that holds the polygon (a row x_f
 *   satisfies cannot be the only active one, its multiplier would be
 *   negative). If x* is one, its row is the one farthest from x_f in the P
 *   metric (any other violated row holds x*, so it is no farther), which is
 *   therefore tried first;
 * - the vertices of pairs with at least one row x_f violates (at an optimal
 *   vertex the rows with positive multipliers cannot all hold x_f).
 * Exactly the full enumeration's answer, usually after one candidate. */
static void solve_stage2(stage2 *s, const polygon *pg, osa_real x[2], int *work)
{
    osa_real t[OSA_ALLOC_MAX_ROWS], pa[OSA_ALLOC_MAX_ROWS][2], far_d = OSA_R(0.0), det;
    int violated[OSA_ALLOC_MAX_ROWS], r, q, far = -1, decided;
    s->have_ok = 0;
    s->least_v = OSA_REAL_MAX;
    s->least_x[0] = s->xf[0];
    s->least_x[1] = s->xf[1];
    consider(s, pg, s->xf, work);
    if (s->have_ok) {
        x[0] = s->xf[0];
        x[1] = s->xf[1];
        return;
    }
    det = s->P[0][0] * s->P[1][1] - s->P[0][1] * s->P[1][0];
    s->Pinv[0][0] = s->P[1][1] / det;
    s->Pinv[1][1] = s->P[0][0] / det;
    s->Pinv[0][1] = s->Pinv[1][0] = -s->P[0][1] / det;
    /* min over a . x = b: x = xf - Pinv a t, t = (a . xf - b) / (a' Pinv a) */
    for (r = 0; r < pg->n; r++) {
        const osa_real *a = pg->a[r];
        osa_real e = a[0] * s->xf[0] + a[1] * s->xf[1] - pg->b[r], den;
        violated[r] = e > OSA_R(0.0);
        t[r] = OSA_R(0.0);
        if (!violated[r]) continue; /* x_f satisfies it: no projection onto it */
        pa[r][0] = s->Pinv[0][0] * a[0] + s->Pinv[0][1] * a[1];
        pa[r][1] = s->Pinv[1][0] * a[0] + s->Pinv[1][1] * a[1];
        den = a[0] * pa[r][0] + a[1] * pa[r][1];
        if (!(den > OSA_R(0.0))) continue; /* a = 0 */
        t[r] = e / den;
        if (far < 0 || e * t[r] > far_d) { /* P-distance squared: e^2 / den */
            far = r;
            far_d = e * t[r];
        }
    }
    if (far >= 0) project(s, pg, pa[far], t[far], work);
    for (r = 0; r < pg->n && !s->have_ok; r++)
        if (r != far && t[r] > OSA_R(0.0)) project(s, pg, pa[r], t[r], work);
    decided = s->have_ok; /* decided by x_f or a projection */
    for (r = 0; r < pg->n && !decided; r++)
        for (q = r + 1; q < pg->n; q++) {
            const osa_real *a = pg->a[r], *c = pg->a[q];
            osa_real dd, scale, y[2];
            if (!violated[r] && !violated[q]) continue;
            dd = a[0] * c[1] - a[1] * c[0];
            scale = (osa_fabs(a[0]) + osa_fabs(a[1])) * (osa_fabs(c[0]) + osa_fabs(c[1]));
            if (!(osa_fabs(dd) > PARALLEL_TOL * scale)) continue; /* parallel */
            y[0] = (pg->b[r] * c[1] - a[1] * pg->b[q]) / dd;
            y[1] = (a[0] * pg->b[q] - pg->b[r] * c[0]) / dd;
            consider(s, pg, y, work);
        }
    x[0] = s->have_ok ? s->best_x[0] : s->least_x[0];
    x[1] = s->have_ok ? s->best_x[1] : s->least_x[1];
}

static int inside_box(const osa_real w[4], osa_real wl, osa_real wh)
{
    int i;
    for (i = 0; i < 4; i++)
        if (!(w[i] >= wl && w[i] <= wh)) return 0;
    return 1;
}

/* Attitude first, stage 1: the achievable (U2, U3) over the whole rotor box,
 * the zonotope c + sum_j t_j d_j, |t_j| <= 1, with c, d_j the images of the
 * box centre and half-edges; its edges are normal to the d_j:
 *     n . x <= n . c + sum_k |n . d_k|  for n = +-perp(d_j). */
static void attitude_zonotope(const osa_real A[4][4], osa_real wl, osa_real wh, polygon *pg)
{
    osa_real c[2] = { OSA_R(0.0), OSA_R(0.0) }, d[4][2];
    int j, k;
    pg->n = 0;
    for (j = 0; j < 4; j++) {
        c[0] += A[1][j] * (OSA_R(0.5) * (wl + wh));
        c[1] += A[2][j] * (OSA_R(0.5) * (wl + wh));
        d[j][0] = A[1][j] * (OSA_R(0.5) * (wh - wl));
        d[j][1] = A[2][j] * (OSA_R(0.5) * (wh - wl));
    }
    for (j = 0; j < 4; j++) {
        osa_real n0 = -d[j][1], n1 = d[j][0], spread = OSA_R(0.0), nc, terms;
        if (n0 == OSA_R(0.0) && n1 == OSA_R(0.0)) continue;
        for (k = 0; k < 4; k++) spread += osa_fabs(n0 * d[k][0] + n1 * d[k][1]);
        nc = n0 * c[0] + n1 * c[1];
        terms = osa_fabs(n0 * c[0]) + osa_fabs(n1 * c[1]) + spread;
        add_row(pg, n0, n1, nc + spread, terms);
        add_row(pg, -n0, -n1, spread - nc, terms);
    }
}

/* U1 = sum_i A[0][i] w_i over the whole box: [lo, hi] (model.md (2e.10), stage 1). */
static void box_thrust_range(const osa_real A[4][4], osa_real wl, osa_real wh, osa_real *lo,
                             osa_real *hi)
{
    int i;
    *lo = *hi = OSA_R(0.0);
    for (i = 0; i < 4; i++) {
        osa_real l = A[0][i] * wl, h = A[0][i] * wh;
        *lo += l < h ? l : h;
        *hi += l < h ? h : l;
    }
}

/* [lo, hi] narrowed to the interval between b0 and b1 (in either order). */
static void narrow(osa_real b0, osa_real b1, osa_real *lo, osa_real *hi)
{
    if (b0 > b1) {
        osa_real t = b0;
        b0 = b1;
        b1 = t;
    }
    if (b0 > *lo) *lo = b0;
    if (b1 < *hi) *hi = b1;
}

/* [lo, hi] narrowed by Fourier-Motzkin: a variable v eliminated between the rotors'
 * bounds lc_i + la_i u <= v <= uc_i + ua_i u (for the rotors with has[i]) leaves, for every
 * ordered pair i != j, lc_i + la_i u <= uc_j + ua_j u, one bound on u each. Equal slopes
 * (rotors turning the same way) give a condition without u, which an achievable point
 * holds up to rounding. */
static void narrow_by_pairs(const osa_real lc[4], const osa_real la[4], const osa_real uc[4],
                            const osa_real ua[4], const int has[4], osa_real *lo, osa_real *hi,
                            int *work)
{
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            osa_real a, c;
            if (i == j || !has[i] || !has[j]) continue;
            (*work)++;
            /* (la_i - ua_j) u <= uc_j - lc_i */
            a = la[i] - ua[j];
            c = uc[j] - lc[i];
            if (!(osa_fabs(a) > PARALLEL_TOL * (osa_fabs(la[i]) + osa_fabs(ua[j])))) continue;
            if (a > OSA_R(0.0)) {
                if (c / a < *hi) *hi = c / a;
            } else if (c / a > *lo) {
                *lo = c / a;
            }
        }
}

/* Attitude first, stage 2: the thrust range [lo, hi] at x = (U2, U3). Rotor i
 * needs wl <= Ai[i][0] U1 + k_i U4 + s_i <= wh, s_i = Ai[i][1..2] . x. As in
 * polygon_at_thrust with the roles of x and U1 swapped, U4 is eliminated by
 * Fourier-Motzkin: where k_i != 0 the rotor bounds U4 by affine functions of
 * U1, lower_i(U1) <= U4 <= upper_i(U1), and a U4 exists iff
 * lower_i(U1) <= upper_j(U1) for all i != j, one bound on U1 each; where
 * k_i = 0 the rotor bounds U1 directly. The range is the intersection of
 * these half-lines (model.md §2e′), one evaluation per pair. */
static void thrust_range_at(const osa_real A[4][4], const osa_real Ai[4][4], osa_real wl,
                            osa_real wh, const osa_real x[2], osa_real *lo, osa_real *hi, int *work)
{
    /* c + a U1: the U4 bounds of rotor i */
    osa_real lc[4], la[4], uc[4], ua[4];
    int has_u4[4], i;
    box_thrust_range(A, wl, wh, lo, hi); /* holds at every x: keeps the range finite */
    for (i = 0; i < 4; i++) {
        osa_real t0 = Ai[i][1] * x[0], t1 = Ai[i][2] * x[1], s = t0 + t1, k = Ai[i][3];
        osa_real wlo = k > OSA_R(0.0) ? wl : wh, whi = k > OSA_R(0.0) ? wh : wl;
        has_u4[i] = k != OSA_R(0.0);
        if (has_u4[i]) {
            lc[i] = (wlo - s) / k;
            uc[i] = (whi - s) / k;
            la[i] = ua[i] = -Ai[i][0] / k;
        } else if (Ai[i][0] != OSA_R(0.0)) { /* wl - s <= Ai[i][0] U1 <= wh - s */
            (*work)++;
            narrow((wl - s) / Ai[i][0], (wh - s) / Ai[i][0], lo, hi);
        }
    }
    narrow_by_pairs(lc, la, uc, ua, has_u4, lo, hi, work);
    /* x on the zonotope's boundary: one thrust, which rounding may have
     * turned into an empty range */
    if (*lo > *hi) *lo = *hi = OSA_R(0.5) * (*lo + *hi);
}

/* Rotor i at x = (U2, U3): lo_i <= Ai[i][0] U1 + Ai[i][3] U4 <= hi_i, the box less the roll
 * and pitch terms Ai[i][1..2] . x. */
typedef struct {
    osa_real lo[4], hi[4];
} rotor_rest;

static void rotor_rest_at(const osa_real Ai[4][4], osa_real wl, osa_real wh, const osa_real x[2],
                          rotor_rest *rr)
{
    int i;
    for (i = 0; i < 4; i++) {
        osa_real si = Ai[i][1] * x[0] + Ai[i][2] * x[1];
        rr->lo[i] = wl - si;
        rr->hi[i] = wh - si;
    }
}

/* Shared with a yaw share, stage 2 (model.md §2e′, "A yaw share"): the yaw range
 * [lo, hi] at x over every thrust. U1 is eliminated by Fourier-Motzkin as U4 is in
 * thrust_range_at: where Ai[i][0] != 0 rotor i bounds U1 by affine functions of U4,
 * and a U1 exists iff every such lower bound is below every upper bound (one bound on
 * U4 each); where Ai[i][0] = 0 it bounds U4 directly. */
static void yaw_range_at(const osa_real Ai[4][4], const rotor_rest *rr, osa_real *lo, osa_real *hi,
                         int *work)
{
    /* U1 >= lc + la U4 (from rotor i's lower side if Ai[i][0] > 0, upper side if < 0) */
    osa_real lc[4], la[4], uc[4], ua[4];
    int has_u1[4], i;
    *lo = -OSA_REAL_MAX;
    *hi = OSA_REAL_MAX;
    for (i = 0; i < 4; i++) {
        osa_real a = Ai[i][0], k = Ai[i][3];
        has_u1[i] = a != OSA_R(0.0);
        if (has_u1[i]) {
            osa_real b_lo = a > OSA_R(0.0) ? rr->lo[i] : rr->hi[i];
            osa_real b_hi = a > OSA_R(0.0) ? rr->hi[i] : rr->lo[i];
            lc[i] = b_lo / a;
            uc[i] = b_hi / a;
            la[i] = ua[i] = -k / a;
        } else if (k != OSA_R(0.0)) { /* lo_i <= k U4 <= hi_i */
            (*work)++;
            narrow(rr->lo[i] / k, rr->hi[i] / k, lo, hi);
        }
    }
    narrow_by_pairs(lc, la, uc, ua, has_u1, lo, hi, work);
    if (*lo > *hi) *lo = *hi = OSA_R(0.5) * (*lo + *hi); /* emptied by rounding */
}

/* Stage 3 with a yaw share: the thrust range [lo, hi] at (x, u4), the intersection of
 * the four rotors' intervals (the whole box's range bounds it: finite). */
static void thrust_range_at_yaw(const osa_real A[4][4], const osa_real Ai[4][4], osa_real wl,
                                osa_real wh, const rotor_rest *rr, osa_real u4, osa_real *lo,
                                osa_real *hi, int *work)
{
    int i;
    box_thrust_range(A, wl, wh, lo, hi);
    for (i = 0; i < 4; i++) {
        osa_real a = Ai[i][0], k = Ai[i][3];
        if (a == OSA_R(0.0)) continue; /* lo_i <= k u4 <= hi_i held by u4's range */
        (*work)++;
        narrow((rr->lo[i] - k * u4) / a, (rr->hi[i] - k * u4) / a, lo, hi);
    }
    if (*lo > *hi) *lo = *hi = OSA_R(0.5) * (*lo + *hi);
}

/* Stage 4 with a yaw share: the polygon of x = (U2, U3) at thrust T and yaw u4, two
 * half-planes per rotor: wl <= Ai[i][0] T + Ai[i][1..2] . x + Ai[i][3] u4 <= wh. */
static void polygon_at_thrust_yaw(const osa_real Ai[4][4], osa_real wl, osa_real wh, osa_real T,
                                  osa_real u4, polygon *pg)
{
    int i;
    pg->n = 0;
    for (i = 0; i < 4; i++) {
        osa_real t0 = Ai[i][0] * T, t3 = Ai[i][3] * u4, rest = t0 + t3;
        osa_real terms = osa_fabs(t0) + osa_fabs(t3);
        if (Ai[i][1] == OSA_R(0.0) && Ai[i][2] == OSA_R(0.0)) continue; /* held by T, u4 */
        add_row(pg, Ai[i][1], Ai[i][2], wh - rest, osa_fabs(wh) + terms);
        add_row(pg, -Ai[i][1], -Ai[i][2], rest - wl, osa_fabs(wl) + terms);
    }
}

/* The orders of allocate(). */
typedef enum { THRUST_FIRST, ATTITUDE_FIRST, SHARED } order;

/* The stages in the given order: thrust, roll/pitch, yaw; roll/pitch, thrust,
 * yaw; or (shared) the share sigma of the roll/pitch demand, with rho > 0 the share
 * rho of the yaw demand, thrust, roll/pitch, yaw. */
static int allocate(const osa_mixer *mx, osa_real wl, osa_real wh, const osa_real H[4][4],
                    const osa_real Uf[4], order ord, osa_real sigma, osa_real rho, osa_real U[4],
                    osa_real w[4], osa_alloc_info *info)
{
    const osa_real(*A)[4] = mx->A;
    const osa_real(*Ai)[4] = mx->A_inv;
    osa_real t_lo = OSA_R(0.0), t_hi = OSA_R(0.0), x[2], u4_lo = -OSA_REAL_MAX,
             u4_hi = OSA_REAL_MAX;
    affine lower[4], upper[4];
    int has_u4[4], i, work = 1;
    polygon pg;
    stage2 s;

    info->work = 0;
    info->rows = 0;
    info->uf_feasible = 0;
    if (!osa_all_finite(Uf, 4) || !osa_all_finite(&H[0][0], 16) || !osa_isfinite(wl) ||
        !osa_isfinite(wh) || !(sigma >= OSA_R(0.0) && sigma <= OSA_R(1.0)) ||
        !(rho >= OSA_R(0.0) && rho <= OSA_R(1.0)))
        return 0;
    osa_mixer_inverse(mx, Uf, w);
    if (inside_box(w, wl, wh)) { /* every stage at its optimum */
        for (i = 0; i < 4; i++) U[i] = Uf[i];
        info->work = 1;
        info->uf_feasible = 1;
        return 1;
    }
    s.P[0][0] = H[1][1];
    s.P[1][1] = H[2][2];
    s.P[0][1] = s.P[1][0] = OSA_R(0.5) * (H[1][2] + H[2][1]);
    if (!(s.P[0][0] > OSA_R(0.0) && s.P[0][0] * s.P[1][1] > s.P[0][1] * s.P[0][1])) return 0;
    s.xf[0] = Uf[1];
    s.xf[1] = Uf[2];

    if (ord == THRUST_FIRST) {
        /* Stage 1: U1 = sum_i A[0][i] w_i ranges over [t_lo, t_hi] on the box. */
        box_thrust_range(A, wl, wh, &t_lo, &t_hi);
        U[0] = osa_clamp(Uf[0], t_lo, t_hi);
        /* Stage 2 at that thrust. */
        polygon_at_thrust(Ai, wl, wh, U[0], &pg, lower, upper, has_u4);
        solve_stage2(&s, &pg, x, &work);
    } else if (ord == ATTITUDE_FIRST) {
        /* Stage 1: roll and pitch over the zonotope; stage 2: the thrust there. */
        attitude_zonotope(A, wl, wh, &pg);
        solve_stage2(&s, &pg, x, &work);
        thrust_range_at(A, Ai, wl, wh, x, &t_lo, &t_hi, &work);
        U[0] = osa_clamp(Uf[0], t_lo, t_hi);
        {
            polygon unused;
            polygon_at_thrust(Ai, wl, wh, U[0], &unused, lower, upper, has_u4);
        }
    } else {
        /* Stage 1: the share sigma xf of the roll/pitch demand over the zonotope,
         * x_s; stage 2: the thrust closest to Uf1 at which x_s stays achievable;
         * stage 3: roll and pitch towards xf over the polygon at that thrust,
         * which holds x_s, so never further from xf than x_s (model.md §2e′). */
        attitude_zonotope(A, wl, wh, &pg);
        s.xf[0] = sigma * Uf[1];
        s.xf[1] = sigma * Uf[2];
        solve_stage2(&s, &pg, x, &work);
        if (rho > OSA_R(0.0)) {
            /* with a yaw share: stage 2 the yaw y_s closest to rho Uf4 at x_s; stage 3 the
             * thrust closest to Uf1 at (x_s, y_s); stage 4 roll and pitch towards xf over the
             * polygon at (U1, y_s), which holds x_s; stage 5 below, whose interval holds y_s
             * (model.md §2e′, "A yaw share") */
            rotor_rest rr;
            polygon unused;
            osa_real y_lo, y_hi, y_s;
            rotor_rest_at(Ai, wl, wh, x, &rr);
            yaw_range_at(Ai, &rr, &y_lo, &y_hi, &work);
            y_s = osa_clamp(rho * Uf[3], y_lo, y_hi);
            thrust_range_at_yaw(A, Ai, wl, wh, &rr, y_s, &t_lo, &t_hi, &work);
            U[0] = osa_clamp(Uf[0], t_lo, t_hi);
            s.xf[0] = Uf[1];
            s.xf[1] = Uf[2];
            polygon_at_thrust_yaw(Ai, wl, wh, U[0], y_s, &pg);
            solve_stage2(&s, &pg, x, &work);
            polygon_at_thrust(Ai, wl, wh, U[0], &unused, lower, upper, has_u4);
        } else {
            thrust_range_at(A, Ai, wl, wh, x, &t_lo, &t_hi, &work);
            U[0] = osa_clamp(Uf[0], t_lo, t_hi);
            s.xf[0] = Uf[1];
            s.xf[1] = Uf[2];
            polygon_at_thrust(Ai, wl, wh, U[0], &pg, lower, upper, has_u4);
            solve_stage2(&s, &pg, x, &work);
        }
    }
    U[1] = x[0];
    U[2] = x[1];

    /* Stage 3: U4 in the interval every rotor leaves at (U1, U2, U3). */
    for (i = 0; i < 4; i++)
        if (has_u4[i]) {
            osa_real l = lower[i].c + lower[i].a[0] * x[0] + lower[i].a[1] * x[1];
            osa_real u = upper[i].c + upper[i].a[0] * x[0] + upper[i].a[1] * x[1];
            if (l > u4_lo) u4_lo = l;
            if (u < u4_hi) u4_hi = u;
        }
    /* an interval emptied by rounding (x* on a vertex): its midpoint */
    U[3] = u4_lo <= u4_hi ? osa_clamp(Uf[3], u4_lo, u4_hi) : OSA_R(0.5) * (u4_lo + u4_hi);

    /* w inside the box exactly (the last rounding of A^-1 U removed), U = A w. */
    osa_mixer_inverse(mx, U, w);
    for (i = 0; i < 4; i++) w[i] = osa_clamp(w[i], wl, wh);
    osa_mixer_forward(mx, w, U);
    info->work = work;
    info->rows = pg.n;
    return osa_all_finite(U, 4) && osa_all_finite(w, 4);
}

int osa_rotor_alloc_prioritized(const osa_mixer *mx, osa_real wl, osa_real wh,
                                const osa_real H[4][4], const osa_real Uf[4], osa_real U[4],
                                osa_real w[4], osa_alloc_info *info)
{
    return allocate(mx, wl, wh, H, Uf, THRUST_FIRST, OSA_R(0.0), OSA_R(0.0), U, w, info);
}

int osa_rotor_alloc_attitude_first(const osa_mixer *mx, osa_real wl, osa_real wh,
                                   const osa_real H[4][4], const osa_real Uf[4], osa_real U[4],
                                   osa_real w[4], osa_alloc_info *info)
{
    return allocate(mx, wl, wh, H, Uf, ATTITUDE_FIRST, OSA_R(0.0), OSA_R(0.0), U, w, info);
}

int osa_rotor_alloc_shared(const osa_mixer *mx, osa_real wl, osa_real wh, const osa_real H[4][4],
                           const osa_real Uf[4], osa_real share, osa_real yaw_share, osa_real U[4],
                           osa_real w[4], osa_alloc_info *info)
{
    return allocate(mx, wl, wh, H, Uf, SHARED, share, yaw_share, U, w, info);
}
