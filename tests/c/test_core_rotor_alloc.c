/* osa_rotor_alloc_prioritized (rotor_alloc.h, model.md §2e "Prioritized
 * allocation") against references computed here independently, in double,
 * from the vertices of the rotor box:
 *   thrust:  |U1 - Uf1| equals the distance of Uf1 to the thrust range, the
 *            min and max of A_0 . w over the 16 vertices of the box;
 *   roll/pitch: (U2, U3) is optimal over the polygon of (U2, U3) achievable at
 *            that thrust, the convex hull of the images of the vertices of
 *            the slice {w in box, A_0 . w = U1}: the first-order condition
 *            grad J2 . (v - x) >= 0 at every such vertex v is the certificate;
 *   yaw:     U4 is Uf4 clamped to its range at (U1, U2, U3), from the end
 *            points of the segment {w in box, A_0..2 w = U1..3};
 *   the rotors stay in their box, the work stays under its bound, a feasible
 *   Uf is returned as is, and the weighted QP (2e.6) is never better on thrust.
 * Random demands inside and far outside the achievable set, plus and X
 * layouts, omega_min = 0 and > 0, diagonal and coupled roll/pitch weights. */
#include <string.h>
#include "check.h"
#include "osampc/osa.h"
#include "osampc/rotor_alloc.h"
#include "osampc/box_qp4.h"

/* Relative tolerance of the checks: rounding of the solver in its precision. */
#ifdef OSA_SINGLE
#define TOL 2e-4
#else
#define TOL 1e-9
#endif

typedef struct {
    unsigned long long s;
} rng;

/* splitmix64, uniform in [0, 1) */
static double rng_uniform(rng *r)
{
    unsigned long long z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

typedef struct {
    double A[4][4], wl, wh;
} rotor_set;

static rotor_set set_of(const osa_mixer *mx, double wl, double wh)
{
    rotor_set r;
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) r.A[i][j] = (double)mx->A[i][j];
    r.wl = wl;
    r.wh = wh;
    return r;
}

static double dot4(const double a[4], const double b[4])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

/* Thrust range over the 16 vertices of the box. */
static void thrust_range(const rotor_set *r, double *lo, double *hi)
{
    int v, i;
    *lo = 1e300;
    *hi = -1e300;
    for (v = 0; v < 16; v++) {
        double w[4], t;
        for (i = 0; i < 4; i++) w[i] = (v >> i) & 1 ? r->wh : r->wl;
        t = dot4(r->A[0], w);
        if (t < *lo) *lo = t;
        if (t > *hi) *hi = t;
    }
}

/* Solves M x = y (n x n) by Gaussian elimination with partial pivoting; 0 if singular. */
static int gauss(int n, double M[4][4], double y[4], double x[4])
{
    int i, j, k;
    for (k = 0; k < n; k++) {
        int p = k;
        for (i = k + 1; i < n; i++)
            if (fabs(M[i][k]) > fabs(M[p][k])) p = i;
        if (fabs(M[p][k]) < 1e-300) return 0;
        for (j = 0; j < n; j++) {
            double t = M[k][j];
            M[k][j] = M[p][j];
            M[p][j] = t;
        }
        {
            double t = y[k];
            y[k] = y[p];
            y[p] = t;
        }
        for (i = k + 1; i < n; i++) {
            double f = M[i][k] / M[k][k];
            for (j = k; j < n; j++) M[i][j] -= f * M[k][j];
            y[i] -= f * y[k];
        }
    }
    for (i = n - 1; i >= 0; i--) {
        double s = y[i];
        for (j = i + 1; j < n; j++) s -= M[i][j] * x[j];
        x[i] = s / M[i][i];
    }
    return 1;
}

/* Widens [lo, hi] to the first images of n vertices (slice_images' out). */
static void first_image_span(const double v[64][2], int n, double *lo, double *hi)
{
    int i;
    for (i = 0; i < n; i++) {
        if (v[i][0] < *lo) *lo = v[i][0];
        if (v[i][0] > *hi) *hi = v[i][0];
    }
}

/* The vertices of {w in box, A_k w = U_k for the m rows k of rows[]}: 4 - m
 * coordinates at bounds, the others from the equalities; their images under
 * the rows img[0], img[1] (img[1] < 0: one image) into out. Returns how many. */
static int slice_images(const rotor_set *r, int m, const int rows[3], const double U[4],
                        const int img[2], double out[64][2])
{
    int nfix = 4 - m, n = 0, mask, code, i, j;
    for (mask = 0; mask < 16; mask++) {
        int fixed[4], nf = 0, freeidx[4], nfree = 0;
        for (i = 0; i < 4; i++) {
            if (mask & (1 << i))
                fixed[nf++] = i;
            else
                freeidx[nfree++] = i;
        }
        if (nf != nfix) continue;
        for (code = 0; code < (1 << nfix); code++) {
            double w[4], M[4][4], y[4], xs[4], tol;
            int ok = 1;
            for (i = 0; i < nfix; i++) w[fixed[i]] = (code >> i) & 1 ? r->wh : r->wl;
            for (i = 0; i < m; i++) {
                y[i] = U[rows[i]];
                for (j = 0; j < nfix; j++) y[i] -= r->A[rows[i]][fixed[j]] * w[fixed[j]];
                for (j = 0; j < m; j++) M[i][j] = r->A[rows[i]][freeidx[j]];
            }
            if (!gauss(m, M, y, xs)) continue;
            /* torques in float: w from a U rounded to float, ~1e-7 |A^-1| |U| */
            tol = (rows[m - 1] > 0 && TOL > 1e-8 ? 1e-5 : 1e-7) * r->wh;
            for (j = 0; j < m; j++) {
                w[freeidx[j]] = xs[j];
                if (xs[j] < r->wl - tol || xs[j] > r->wh + tol) ok = 0;
            }
            if (!ok) continue;
            out[n][0] = dot4(r->A[img[0]], w);
            out[n][1] = img[1] >= 0 ? dot4(r->A[img[1]], w) : 0.0;
            n++;
        }
    }
    return n;
}

typedef struct {
    int cases, infeasible, thrust_better_than_weighted, max_work, max_rows;
} tally;

/* A random diagonal (coupled: roll-pitch coupled) weight H, log-uniform over
 * e^+-4.6, and a demand U_free around hover scaled by spread. */
static void random_demand(rng *g, double spread, int coupled, osa_real H[4][4], osa_real Uf[4])
{
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) H[i][j] = 0;
    for (i = 0; i < 4; i++) H[i][i] = (osa_real)exp(rng_uniform(g) * 9.2 - 4.6);
    if (coupled) {
        double c = (2.0 * rng_uniform(g) - 1.0) * 0.95;
        H[1][2] = H[2][1] = (osa_real)(c * sqrt((double)H[1][1] * (double)H[2][2]));
    }
    Uf[0] = (osa_real)(6.0 + spread * 6.0 * (2.0 * rng_uniform(g) - 1.0));
    Uf[1] = (osa_real)(spread * 3.0 * (2.0 * rng_uniform(g) - 1.0));
    Uf[2] = (osa_real)(spread * 3.0 * (2.0 * rng_uniform(g) - 1.0));
    Uf[3] = (osa_real)(spread * 0.15 * (2.0 * rng_uniform(g) - 1.0));
}
/* x_s, the shared order's stage 1: attitude first's roll/pitch for the demand with sigma
 * times its roll and pitch (its stage 1 is the same problem; checked by the attitude-first
 * cases). */
static void share_target(const osa_mixer *mx, const rotor_set *r, const osa_real H[4][4],
                         const osa_real Uf[4], double sigma, double xs[2])
{
    osa_real Us[4], Ua[4], wa[4];
    osa_alloc_info ia;
    Us[0] = Uf[0];
    Us[1] = (osa_real)(sigma * (double)Uf[1]);
    Us[2] = (osa_real)(sigma * (double)Uf[2]);
    Us[3] = Uf[3];
    CHECK(osa_rotor_alloc_attitude_first(mx, (osa_real)r->wl, (osa_real)r->wh, H, Us, Ua, wa, &ia),
          "attitude first failed");
    xs[0] = (double)Ua[1];
    xs[1] = (double)Ua[2];
}

/* P = H[1..2][1..2], symmetrised: the roll/pitch stage's weight. */
static void roll_pitch_weight(const osa_real H[4][4], double P[2][2])
{
    P[0][0] = (double)H[1][1];
    P[1][1] = (double)H[2][2];
    P[0][1] = P[1][0] = 0.5 * ((double)H[1][2] + (double)H[2][1]);
}

/* (U2, U3) = Ud[1..2] first-order optimal for (x - xf)' P (x - xf) over the hull of the nv
 * vertices: grad . (v - x) >= 0 at each, allowed the rounding of x (TOL |x| moves the
 * gradient by |P| TOL |x|) and of the vertices (TOL times the command scale). */
static void check_roll_pitch_optimal(const double P[2][2], const double Ud[4], const osa_real Uf[4],
                                     const double verts[64][2], int nv, double scale)
{
    double grad[2];
    int i;
    grad[0] = P[0][0] * (Ud[1] - (double)Uf[1]) + P[0][1] * (Ud[2] - (double)Uf[2]);
    grad[1] = P[1][0] * (Ud[1] - (double)Uf[1]) + P[1][1] * (Ud[2] - (double)Uf[2]);
    for (i = 0; i < nv; i++) {
        double d0 = verts[i][0] - Ud[1], d1 = verts[i][1] - Ud[2];
        double gd = grad[0] * d0 + grad[1] * d1, dist = fabs(d0) + fabs(d1);
        double pnorm = fabs(P[0][0]) + fabs(P[0][1]) + fabs(P[1][1]);
        double xs = fabs(Ud[1]) + fabs(Ud[2]) + fabs((double)Uf[1]) + fabs((double)Uf[2]) + 1.0;
        double allowed = 10.0 * TOL * (fabs(grad[0]) + fabs(grad[1]) + pnorm * xs) * dist +
                         TOL * (fabs(grad[0]) + fabs(grad[1])) * scale;
        CHECK(gd >= -allowed, "roll/pitch not optimal: grad.(v-x) = %g (allowed %g)", gd, allowed);
    }
}

/* The shared order: roll/pitch never further from xf than x_s (x_s is achievable there). */
static void check_no_worse_than_share(const double P[2][2], const double Ud[4],
                                      const osa_real Uf[4], const double xs[2], double scale)
{
    double d0 = Ud[1] - (double)Uf[1], d1 = Ud[2] - (double)Uf[2];
    double e0 = xs[0] - (double)Uf[1], e1 = xs[1] - (double)Uf[2];
    double cx = P[0][0] * d0 * d0 + 2.0 * P[0][1] * d0 * d1 + P[1][1] * d1 * d1;
    double cs = P[0][0] * e0 * e0 + 2.0 * P[0][1] * e0 * e1 + P[1][1] * e1 * e1;
    CHECK(cx <= cs + 1e3 * TOL * (cs + (fabs(P[0][0]) + fabs(P[1][1])) * scale * scale),
          "roll/pitch cost %.9g above the share's %.9g", cx, cs);
}

/* U4 = Uf4 clamped to its range [lo, hi] at (U1, U2, U3); absolute slack: the rounding of
 * U4 = A_3 w, terms of 2 beta wh. */
static void check_yaw_clamped(const rotor_set *r, const double Ud[4], const osa_real Uf[4],
                              double lo, double hi)
{
    double want = (double)Uf[3] < lo ? lo : ((double)Uf[3] > hi ? hi : (double)Uf[3]);
    double yaw_scale = 2.0 * fabs(r->A[3][0]) * r->wh;
    CHECK(fabs(Ud[3] - want) <=
              1e3 * TOL * (fabs(hi) + fabs(lo) + fabs(want)) + 10.0 * TOL * yaw_scale,
          "yaw %.9g, best %.9g in [%.9g, %.9g]", Ud[3], want, lo, hi);
}

/* attitude_first: 0 thrust first, 1 attitude first, 2 shared with share sigma. */
static void check_one(const osa_mixer *mx, const rotor_set *r, const osa_real H[4][4],
                      const osa_real Uf[4], int attitude_first, double sigma, tally *t)
{
    static const int thrust_row[3] = { 0 }, torque_rows[3] = { 1, 2 }, three_rows[3] = { 0, 1, 2 };
    static const int roll_pitch[2] = { 1, 2 }, thrust_img[2] = { 0, -1 }, yaw_img[2] = { 3, -1 };
    osa_real U[4], w[4];
    osa_alloc_info info;
    double Ud[4], t_lo, t_hi, scale, terr, tmin, P[2][2], verts[64][2], u4lo = 1e300, u4hi = -1e300;
    int shared = attitude_first == 2;
    int ok = shared           ? osa_rotor_alloc_shared(mx, (osa_real)r->wl, (osa_real)r->wh, H, Uf,
                                                       (osa_real)sigma, OSA_R(0.0), U, w, &info)
             : attitude_first ? osa_rotor_alloc_attitude_first(mx, (osa_real)r->wl, (osa_real)r->wh,
                                                               H, Uf, U, w, &info)
                              : osa_rotor_alloc_prioritized(mx, (osa_real)r->wl, (osa_real)r->wh, H,
                                                            Uf, U, w, &info);
    int i, nv, work_bound = shared ? OSA_ALLOC_MAX_WORK_SHARED : OSA_ALLOC_MAX_WORK;
    double xs[2] = { 0.0, 0.0 };
    CHECK(ok, "allocation failed");
    if (!ok) return;
    t->cases++;
    t->infeasible += !info.uf_feasible;
    if (info.work > t->max_work) t->max_work = info.work;
    if (info.rows > t->max_rows) t->max_rows = info.rows;
    CHECK(info.work <= work_bound && info.rows <= OSA_ALLOC_MAX_ROWS, "work %d rows %d", info.work,
          info.rows);
    for (i = 0; i < 4; i++) {
        Ud[i] = (double)U[i];
        CHECK(w[i] >= (osa_real)r->wl && w[i] <= (osa_real)r->wh, "w%d = %g outside", i,
              (double)w[i]);
    }
    if (info.uf_feasible) {
        for (i = 0; i < 4; i++) CHECK(U[i] == Uf[i], "feasible Uf changed");
        return;
    }

    /* shared: x_s, stage 1 */
    if (shared) share_target(mx, r, H, Uf, sigma, xs);

    /* thrust: the distance to the thrust range (attitude first: at the roll/pitch
     * chosen; shared: at x_s) */
    thrust_range(r, &t_lo, &t_hi);
    scale = t_hi;
    if (attitude_first) {
        double tl = 1e300, th = -1e300, Ux[4];
        Ux[0] = Ud[0];
        Ux[1] = shared ? xs[0] : Ud[1];
        Ux[2] = shared ? xs[1] : Ud[2];
        Ux[3] = Ud[3];
        nv = slice_images(r, 2, torque_rows, Ux, thrust_img, verts);
        CHECK(nv > 0, "no thrust end point");
        first_image_span(verts, nv, &tl, &th);
        if (nv > 0) {
            t_lo = tl;
            t_hi = th;
        }
    }
    terr = fabs(Ud[0] - (double)Uf[0]);
    tmin = (double)Uf[0] < t_lo ? t_lo - (double)Uf[0]
                                : ((double)Uf[0] > t_hi ? (double)Uf[0] - t_hi : 0.0);
    CHECK(fabs(terr - tmin) <= TOL * (scale + fabs((double)Uf[0])), "thrust error %.9g, min %.9g",
          terr, tmin);

    /* roll/pitch: first-order optimality over the polygon at this thrust */
    roll_pitch_weight(H, P);
    if (attitude_first == 1) { /* the whole box: its 16 vertices */
        for (nv = 0; nv < 16; nv++) {
            double wv[4];
            for (i = 0; i < 4; i++) wv[i] = (nv >> i) & 1 ? r->wh : r->wl;
            verts[nv][0] = dot4(r->A[1], wv);
            verts[nv][1] = dot4(r->A[2], wv);
        }
    } else {
        nv = slice_images(r, 1, thrust_row, Ud, roll_pitch, verts);
    }
    CHECK(nv > 0, "no vertex at thrust %g", Ud[0]);
    check_roll_pitch_optimal(P, Ud, Uf, verts, nv, scale);

    /* yaw: Uf4 clamped to its range at (U1, U2, U3) */
    nv = slice_images(r, 3, three_rows, Ud, yaw_img, verts);
    CHECK(nv > 0, "no yaw end point");
    first_image_span(verts, nv, &u4lo, &u4hi);
    if (nv > 0) check_yaw_clamped(r, Ud, Uf, u4lo, u4hi);

    /* shared: roll/pitch never further from xf than x_s (x_s is achievable at U1) */
    if (shared) {
        check_no_worse_than_share(P, Ud, Uf, xs, scale);
        return;
    }

    /* the weighted QP (2e.6) never does better on thrust */
    {
        osa_real HA[4][4], Hw[4][4], gw[4], lo[4], hi[4], ww[4], Uw[4], g[4];
        osa_qp_info qi;
        int a, b, k;
        for (a = 0; a < 4; a++) {
            g[a] = 0;
            for (b = 0; b < 4; b++) g[a] -= H[a][b] * Uf[b];
        }
        for (a = 0; a < 4; a++)
            for (b = 0; b < 4; b++) {
                HA[a][b] = 0;
                for (k = 0; k < 4; k++) HA[a][b] += H[a][k] * mx->A[k][b];
            }
        for (a = 0; a < 4; a++) {
            gw[a] = 0;
            for (k = 0; k < 4; k++) gw[a] += mx->A[k][a] * g[k];
            for (b = 0; b < 4; b++) {
                Hw[a][b] = 0;
                for (k = 0; k < 4; k++) Hw[a][b] += mx->A[k][a] * HA[k][b];
            }
            lo[a] = (osa_real)r->wl;
            hi[a] = (osa_real)r->wh;
        }
        if (osa_box_qp4_solve(4, Hw, gw, lo, hi, ww, &qi) == OSA_QP_OK) {
            /* the first stage's error: thrust, or the roll/pitch cost */
            double werr, perr, d0, d1;
            osa_mixer_forward(mx, ww, Uw);
            if (attitude_first) {
                d0 = (double)Uw[1] - (double)Uf[1];
                d1 = (double)Uw[2] - (double)Uf[2];
                werr = P[0][0] * d0 * d0 + 2.0 * P[0][1] * d0 * d1 + P[1][1] * d1 * d1;
                d0 = Ud[1] - (double)Uf[1];
                d1 = Ud[2] - (double)Uf[2];
                perr = P[0][0] * d0 * d0 + 2.0 * P[0][1] * d0 * d1 + P[1][1] * d1 * d1;
            } else {
                werr = fabs((double)Uw[0] - (double)Uf[0]);
                perr = terr;
            }
            CHECK(perr <= werr + 1e3 * TOL * (scale * scale + fabs(werr)),
                  "weighted first-stage error %.9g below prioritized %.9g", werr, perr);
            if (perr < werr - 1e-3) t->thrust_better_than_weighted++;
        }
    }
}

static void random_demands(osa_layout layout, double omega_min_frac, int coupled,
                           int attitude_first)
{
    osa_vehicle v;
    osa_mixer mx;
    osa_params p;
    rotor_set r;
    tally t;
    rng g;
    int n;
    osa_params_default(&p);
    v = p.model;
    osa_rotor_layout(layout, v.arm_length, v.rotor);
    osa_mixer_init(&mx, &v);
    {
        double wh = (double)(p.omega_max * p.omega_max);
        /* the box as the solver sees it: its precision's wl, wh */
        r = set_of(&mx, (double)(osa_real)(omega_min_frac * omega_min_frac * wh),
                   (double)(osa_real)wh);
    }
    memset(&t, 0, sizeof t);
    g.s = (1234u + (unsigned)layout * 7u + (unsigned)coupled * 13u +
           (unsigned)(omega_min_frac * 100));
    for (n = 0; n < 20000; n++) {
        osa_real H[4][4], Uf[4];
        double spread = n % 4 == 0 ? 0.3 : (n % 4 == 1 ? 1.0 : 3.0);
        random_demand(&g, spread, coupled, H, Uf);
        check_one(&mx, &r, H, Uf, attitude_first, 0.0, &t);
    }
    printf("  %s, layout %d, omega_min %.2f omega_max, coupled %d: %d demands, %d infeasible, "
           "first stage better than weighted by > 1e-3 in %d; work max %d (bound %d), rows max "
           "%d\n",
           attitude_first ? "attitude first" : "thrust first", (int)layout, omega_min_frac, coupled,
           t.cases, t.infeasible, t.thrust_better_than_weighted, t.max_work, OSA_ALLOC_MAX_WORK,
           t.max_rows);
    CHECK(t.infeasible > 5000, "only %d infeasible demands", t.infeasible);
    CHECK(t.thrust_better_than_weighted > 100, "prioritized never beat weighted on thrust (%d)",
          t.thrust_better_than_weighted);
}

/* Shared order: random shares in [0, 1] checked as above (thrust at x_s,
 * roll/pitch optimal at that thrust and never worse than x_s, yaw clamped);
 * share 1 is attitude first's command, share 0 thrust first's (equal rotors). */
static void shared_demands(osa_layout layout, double omega_min_frac, int coupled)
{
    osa_params p;
    osa_mixer mx;
    rotor_set r;
    tally t;
    rng g;
    int n, k, same_as_ends = 0;
    double end_err = 0.0;
    osa_params_default(&p);
    osa_rotor_layout(layout, p.model.arm_length, p.model.rotor);
    osa_mixer_init(&mx, &p.model);
    {
        double wh = (double)(p.omega_max * p.omega_max);
        r = set_of(&mx, (double)(osa_real)(omega_min_frac * omega_min_frac * wh),
                   (double)(osa_real)wh);
    }
    memset(&t, 0, sizeof t);
    g.s = 777u + (unsigned)layout * 7u + (unsigned)coupled * 13u;
    for (n = 0; n < 20000; n++) {
        osa_real H[4][4], Uf[4], U[4], w[4], Ue[4], we[4];
        osa_alloc_info info;
        double spread = n % 4 == 0 ? 0.3 : (n % 4 == 1 ? 1.0 : 3.0);
        double sigma = n % 8 == 0 ? 0.0 : (n % 8 == 1 ? 1.0 : rng_uniform(&g));
        random_demand(&g, spread, coupled, H, Uf);
        check_one(&mx, &r, H, Uf, 2, sigma, &t);
        if (n % 8 > 1) continue;
        /* the ends of the share: the two lexicographic orders' commands */
        CHECK(osa_rotor_alloc_shared(&mx, (osa_real)r.wl, (osa_real)r.wh, H, Uf, (osa_real)sigma,
                                     OSA_R(0.0), U, w, &info),
              "shared failed");
        CHECK(n % 8 == 1 ? osa_rotor_alloc_attitude_first(&mx, (osa_real)r.wl, (osa_real)r.wh, H,
                                                          Uf, Ue, we, &info)
                         : osa_rotor_alloc_prioritized(&mx, (osa_real)r.wl, (osa_real)r.wh, H, Uf,
                                                       Ue, we, &info),
              "end order failed");
        for (k = 0; k < 4; k++) {
            double e = fabs((double)U[k] - (double)Ue[k]) / (1.0 + fabs((double)Ue[k]));
            if (e > end_err) end_err = e;
        }
        same_as_ends++;
    }
    printf("  shared, layout %d, omega_min %.2f omega_max, coupled %d: %d demands, %d infeasible; "
           "work max %d (bound %d); share 0 / 1 vs thrust / attitude first: %d demands, largest "
           "relative difference %.3g\n",
           (int)layout, omega_min_frac, coupled, t.cases, t.infeasible, t.max_work,
           OSA_ALLOC_MAX_WORK_SHARED, same_as_ends, end_err);
    CHECK(t.infeasible > 5000, "only %d infeasible demands", t.infeasible);
    CHECK(end_err <= 1e3 * TOL, "share 0 or 1 differs from its order by %g", end_err);
}

/* With a yaw share rho (rotor_alloc.h, model.md §2e′ "A yaw share"): every stage
 * against the vertices of its slice of the rotor box, computed here:
 *   y_s:   rho Uf4 clamped to the yaw range at x_s (images of {A_1,2 w = x_s});
 *   U1:    Uf1 clamped to the thrust range at (x_s, y_s) ({A_1,2,3 w = x_s, y_s});
 *   U2,3:  first-order optimal over the polygon at (U1, y_s) ({A_0,3 w = U1, y_s}),
 *          and never further from xf than x_s;
 *   U4:    Uf4 clamped to its range at (U1, U2, U3), never further from Uf4 than y_s. */
static void yaw_share_demands(osa_layout layout, double omega_min_frac, int coupled)
{
    static const int rp_rows[3] = { 1, 2 }, rpy_rows[3] = { 1, 2, 3 }, ty_rows[3] = { 0, 3 },
                     three_rows[3] = { 0, 1, 2 };
    static const int yaw_img[2] = { 3, -1 }, thrust_img[2] = { 0, -1 }, rp_img[2] = { 1, 2 };
    osa_params p;
    osa_mixer mx;
    rotor_set r;
    rng g;
    int n, i, cases = 0, infeasible = 0, yaw_held = 0, max_work = 0;
    osa_params_default(&p);
    osa_rotor_layout(layout, p.model.arm_length, p.model.rotor);
    osa_mixer_init(&mx, &p.model);
    {
        double wh = (double)(p.omega_max * p.omega_max);
        r = set_of(&mx, (double)(osa_real)(omega_min_frac * omega_min_frac * wh),
                   (double)(osa_real)wh);
    }
    g.s = 4242u + (unsigned)layout * 7u + (unsigned)coupled * 13u;
    for (n = 0; n < 20000; n++) {
        osa_real H[4][4], Uf[4], U[4], w[4];
        osa_alloc_info info;
        double spread = n % 4 == 0 ? 0.3 : (n % 4 == 1 ? 1.0 : 3.0);
        double sigma = n % 8 == 0 ? 0.0 : rng_uniform(&g), rho = n % 8 == 1 ? 1.0 : rng_uniform(&g);
        double Ud[4], xs[2], Q[4] = { 0 }, verts[64][2], lo, hi, ys, want, scale, tl, th, P[2][2],
                             yaw_scale = 2.0 * fabs(r.A[3][0]) * r.wh;
        int nv, ok;
        random_demand(&g, spread, coupled, H, Uf);
        if (!(rho > 0.0)) rho = 0.5;
        ok = osa_rotor_alloc_shared(&mx, (osa_real)r.wl, (osa_real)r.wh, H, Uf, (osa_real)sigma,
                                    (osa_real)rho, U, w, &info);
        CHECK(ok, "allocation failed");
        if (!ok) continue;
        cases++;
        if (info.work > max_work) max_work = info.work;
        CHECK(info.work <= OSA_ALLOC_MAX_WORK_SHARED && info.rows <= OSA_ALLOC_MAX_ROWS,
              "work %d rows %d", info.work, info.rows);
        for (i = 0; i < 4; i++) {
            Ud[i] = (double)U[i];
            CHECK(w[i] >= (osa_real)r.wl && w[i] <= (osa_real)r.wh, "w%d outside", i);
        }
        if (info.uf_feasible) continue;
        infeasible++;
        share_target(&mx, &r, H, Uf, sigma, xs);
        /* y_s */
        Q[1] = xs[0];
        Q[2] = xs[1];
        lo = 1e300;
        hi = -1e300;
        nv = slice_images(&r, 2, rp_rows, Q, yaw_img, verts);
        CHECK(nv > 0, "no yaw range at x_s");
        if (nv == 0) continue;
        first_image_span(verts, nv, &lo, &hi);
        want = rho * (double)Uf[3];
        ys = want < lo ? lo : (want > hi ? hi : want);
        /* U1 */
        Q[3] = ys;
        tl = 1e300;
        th = -1e300;
        thrust_range(&r, &lo, &scale);
        nv = slice_images(&r, 3, rpy_rows, Q, thrust_img, verts);
        CHECK(nv > 0, "no thrust at (x_s, y_s)");
        if (nv == 0) continue;
        first_image_span(verts, nv, &tl, &th);
        want = (double)Uf[0] < tl ? tl : ((double)Uf[0] > th ? th : (double)Uf[0]);
        CHECK(fabs(Ud[0] - want) <= 10.0 * TOL * (scale + fabs((double)Uf[0])),
              "thrust %.9g, best %.9g in [%.9g, %.9g]", Ud[0], want, tl, th);
        /* U2, U3: first-order optimal over the polygon at (U1, y_s), no worse than x_s */
        roll_pitch_weight(H, P);
        Q[0] = Ud[0];
        nv = slice_images(&r, 2, ty_rows, Q, rp_img, verts);
        CHECK(nv > 0, "no roll/pitch at (U1, y_s)");
        check_roll_pitch_optimal(P, Ud, Uf, verts, nv, scale + yaw_scale);
        check_no_worse_than_share(P, Ud, Uf, xs, scale);
        /* (U1, U2, U3, y_s) needs no rotor outside the box: stage 4 kept the yaw share */
        {
            double Uy[4] = { Ud[0], Ud[1], Ud[2], ys };
            for (i = 0; i < 4; i++) {
                double wi = 0.0;
                int j;
                for (j = 0; j < 4; j++) wi += (double)mx.A_inv[i][j] * Uy[j];
                CHECK(wi >= r.wl - 1e2 * TOL * r.wh && wi <= r.wh + 1e2 * TOL * r.wh,
                      "rotor %d needs %.9g outside [%.9g, %.9g] at the yaw share", i, wi, r.wl,
                      r.wh);
            }
        }
        /* U4: clamped to its range at (U1, U2, U3), never further from Uf4 than y_s */
        lo = 1e300;
        hi = -1e300;
        nv = slice_images(&r, 3, three_rows, Ud, yaw_img, verts);
        CHECK(nv > 0, "no yaw end point");
        if (nv == 0) continue;
        first_image_span(verts, nv, &lo, &hi);
        check_yaw_clamped(&r, Ud, Uf, lo, hi);
        CHECK(fabs(Ud[3] - (double)Uf[3]) <= fabs(ys - (double)Uf[3]) + 10.0 * TOL * yaw_scale,
              "yaw %.9g further from %.9g than its share %.9g", Ud[3], (double)Uf[3], ys);
        yaw_held += fabs(ys) > 0.0;
    }
    printf("  yaw share, layout %d, omega_min %.2f omega_max, coupled %d: %d demands, %d "
           "infeasible, %d with a nonzero yaw share; work max %d (bound %d)\n",
           (int)layout, omega_min_frac, coupled, cases, infeasible, yaw_held, max_work,
           OSA_ALLOC_MAX_WORK_SHARED);
    CHECK(infeasible > 5000 && yaw_held > 5000, "only %d infeasible demands, %d yaw shares",
          infeasible, yaw_held);
}

/* The defaults' rotors: p = osa_params_default, its mixer, unit weights H = I; returns the
 * rotor bound omega_max^2. */
static osa_real default_rotors(osa_params *p, osa_mixer *mx, osa_real H[4][4])
{
    int i, j;
    osa_params_default(p);
    osa_mixer_init(mx, &p->model);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) H[i][j] = i == j ? OSA_R(1.0) : OSA_R(0.0);
    return p->omega_max * p->omega_max;
}

static void yaw_share_plus(void) { yaw_share_demands(OSA_LAYOUT_PLUS, 0.0, 0); }
static void yaw_share_x_coupled_omega_min(void) { yaw_share_demands(OSA_LAYOUT_X, 0.2, 1); }

/* Full thrust with a roll demand: thrust first (yaw share 0) leaves the yaw torque the
 * roll's side effect, the whole yaw authority gone; a yaw share of a zero yaw demand holds
 * U4 = 0 by giving up thrust (model.md §2e′, "A yaw share"). */
static void yaw_share_holds_the_heading(void)
{
    osa_params p;
    osa_mixer mx;
    osa_real H[4][4] = { { 0 } }, Uf[4] = { OSA_R(70.0), OSA_R(0.6), OSA_R(0.0), OSA_R(0.0) };
    osa_real U0[4], U1[4], w[4], wh;
    osa_alloc_info info;
    wh = default_rotors(&p, &mx, H);
    CHECK(osa_rotor_alloc_shared(&mx, OSA_R(0.0), wh, H, Uf, OSA_R(0.3), OSA_R(0.0), U0, w, &info),
          "failed");
    CHECK(osa_rotor_alloc_shared(&mx, OSA_R(0.0), wh, H, Uf, OSA_R(0.3), OSA_R(0.1), U1, w, &info),
          "failed");
    printf("  U4: yaw share 0 %.5f N m (U1 %.4f N), 0.1 %.3g N m (U1 %.4f N)\n", (double)U0[3],
           (double)U0[0], (double)U1[3], (double)U1[0]);
    CHECK(fabs((double)U0[3]) > 1e-3, "thrust first gave no yaw torque: %g", (double)U0[3]);
    CHECK(fabs((double)U1[3]) <= 1e3 * TOL * fabs((double)U0[3]), "yaw share left %g",
          (double)U1[3]);
    CHECK(U1[0] < U0[0], "the yaw share cost no thrust");
    CHECK_NEAR(U1[1], U0[1], 1e3 * TOL, "the roll changed");
    CHECK(!osa_rotor_alloc_shared(&mx, OSA_R(0.0), wh, H, Uf, OSA_R(0.3), OSA_R(1.5), U1, w, &info),
          "yaw share 1.5 accepted");
    /* a roll demand beyond the rotors: the rest of the roll (stage 4) must not take the yaw
     * share back, U4 = 0 still */
    Uf[1] = OSA_R(3.0);
    CHECK(osa_rotor_alloc_shared(&mx, OSA_R(0.0), wh, H, Uf, OSA_R(0.3), OSA_R(0.1), U1, w, &info),
          "failed");
    printf("  roll demand 3 N: U2 %.4f N, U4 %.3g N m, U1 %.4f N\n", (double)U1[1], (double)U1[3],
           (double)U1[0]);
    CHECK(fabs((double)U1[3]) <= 1e3 * TOL * fabs((double)U0[3]), "yaw share left %g",
          (double)U1[3]);
}

static void shared_plus(void) { shared_demands(OSA_LAYOUT_PLUS, 0.0, 0); }
static void shared_x_coupled_omega_min(void) { shared_demands(OSA_LAYOUT_X, 0.2, 1); }

/* On the ground: a small persistent roll demand beside a thrust beyond the
 * rotors. Attitude first gives the thrust up for all of it; the shared order
 * for its share only: U1 = U1,max - share |U2| (rotor 2 or 4 alone drops). */
static void shared_small_roll_keeps_thrust(void)
{
    osa_params p;
    osa_mixer mx;
    osa_real H[4][4] = { { 0 } }, Uf[4] = { OSA_R(70.0), OSA_R(0.6), OSA_R(0.0), OSA_R(0.0) };
    osa_real U[4], Ua[4], w[4], wh, tmax;
    osa_alloc_info info;
    wh = default_rotors(&p, &mx, H);
    tmax = OSA_R(4.0) * p.model.thrust_factor * wh;
    CHECK(osa_rotor_alloc_attitude_first(&mx, OSA_R(0.0), wh, H, Uf, Ua, w, &info), "failed");
    CHECK(osa_rotor_alloc_shared(&mx, OSA_R(0.0), wh, H, Uf, OSA_R(0.3), OSA_R(0.0), U, w, &info),
          "failed");
    printf("  U1: attitude first %.4f N, shared 0.3 %.4f N (max %.4f N); U2 %.4f / %.4f N\n",
           (double)Ua[0], (double)U[0], (double)tmax, (double)Ua[1], (double)U[1]);
    CHECK_NEAR(Ua[1], 0.6, 1e-4, "attitude first serves the roll");
    CHECK_NEAR(Ua[0], (double)tmax - 0.6, 1e-4, "attitude first: thrust max - |U2|");
    CHECK_NEAR(U[1], 0.18, 1e-4, "shared: the share of the roll, no more at full thrust");
    CHECK_NEAR(U[0], (double)tmax - 0.18, 1e-4, "shared: thrust max - share |U2|");
}

static void params_reject_bad_share(void)
{
    osa_params p;
    osa_params_default(&p);
    p.allocation = OSA_ALLOC_SHARED;
    CHECK(osa_params_check(&p) == OSA_PARAMS_OK, "default share rejected");
    p.attitude_share = OSA_R(1.5);
    CHECK(osa_params_check(&p) == OSA_PARAMS_BAD_CONSTRAINTS, "share 1.5: group %d",
          osa_params_check(&p));
    p.attitude_share = (osa_real)NAN;
    CHECK(osa_params_check(&p) == OSA_PARAMS_BAD_CONSTRAINTS, "share NaN: group %d",
          osa_params_check(&p));
    p.attitude_share = OSA_R(0.3);
    p.yaw_share = OSA_R(-0.1);
    CHECK(osa_params_check(&p) == OSA_PARAMS_BAD_CONSTRAINTS, "yaw share -0.1: group %d",
          osa_params_check(&p));
    p.yaw_share = (osa_real)NAN;
    CHECK(osa_params_check(&p) == OSA_PARAMS_BAD_CONSTRAINTS, "yaw share NaN: group %d",
          osa_params_check(&p));
}

static void plus_layout(void) { random_demands(OSA_LAYOUT_PLUS, 0.0, 0, 0); }
static void x_layout(void) { random_demands(OSA_LAYOUT_X, 0.0, 0, 0); }
static void plus_layout_omega_min(void) { random_demands(OSA_LAYOUT_PLUS, 0.3, 0, 0); }
static void x_layout_coupled(void) { random_demands(OSA_LAYOUT_X, 0.2, 1, 0); }
static void attitude_first_plus(void) { random_demands(OSA_LAYOUT_PLUS, 0.0, 0, 1); }
static void attitude_first_x_coupled(void) { random_demands(OSA_LAYOUT_X, 0.2, 1, 1); }

/* Full thrust asked with a roll demand: all rotors at omega_max, no torque. */
static void full_thrust_wins_over_roll(void)
{
    osa_params p;
    osa_mixer mx;
    osa_real H[4][4] = { { 0 } }, Uf[4] = { OSA_R(20.0), OSA_R(1.0), OSA_R(0.0), OSA_R(0.05) };
    osa_real U[4], w[4], wh;
    osa_alloc_info info;
    wh = default_rotors(&p, &mx, H);
    CHECK(osa_rotor_alloc_prioritized(&mx, OSA_R(0.0), wh, H, Uf, U, w, &info), "failed");
    CHECK_NEAR(U[0], 4.0 * (double)(p.model.thrust_factor * wh), 1e-4, "thrust at its maximum");
    CHECK_NEAR(U[1], 0.0, 1e-4, "no roll left");
    CHECK_NEAR(U[3], 0.0, 1e-5, "no yaw left");
}

/* osa_update in rotor mode with prioritized allocation: a climb far beyond
 * the rotors' thrust never needs a rotor speed outside the box and gets the
 * maximum thrust. */
static void osa_update_takeoff_stays_in_rotor_box(void)
{
    osa_params p;
    osa_controller c;
    osa_measurement m;
    osa_setpoint sp;
    osa_output out;
    osa_real origin[3] = { 0, 0, 0 }, lo[4], hi[4];
    int k, limited = 0, at_max = 0;
    osa_params_default(&p);
    p.constraints = OSA_CONSTRAINTS_ROTOR;
    p.allocation = OSA_ALLOC_PRIORITIZED;
    p.ref_omega[2] = 0; /* setpoint passed through: a step of 50 m */
    osa_init(&c, &p);
    osa_reset(&c, origin, 0);
    osa_command_box(&c, lo, hi);
    memset(&m, 0, sizeof m);
    memset(&sp, 0, sizeof sp);
    sp.pos[2] = OSA_R(50.0);
    sp.yaw = OSA_R(1.0);
    for (k = 0; k < 200; k++) {
        m.euler[0] = OSA_R(0.05) * osa_sin(OSA_R(0.3) * (osa_real)k);
        m.euler_rate[2] = OSA_R(0.5);
        osa_update(&c, &m, &sp, OSA_R(0.01), &out);
        limited += (out.status & OSA_STATUS_ROTOR_LIMITED) != 0;
        /* tick 0 reads the reference at rest, before its first step */
        at_max += k > 0 && out.U[0] >= hi[0] * (OSA_R(1.0) - OSA_R(1e-5));
    }
    CHECK(limited == 0, "%d ticks rotor-limited", limited);
    CHECK(at_max == 199, "thrust at its maximum on %d of ticks 1..199", at_max);
}

static void params_reject_unknown_allocation(void)
{
    osa_params p;
    osa_params_default(&p);
    p.allocation = (osa_allocation)7;
    CHECK(osa_params_check(&p) == OSA_PARAMS_BAD_CONSTRAINTS, "group %d", osa_params_check(&p));
}

/* Demands of any size (up to OSA_REAL_MAX) in the three orders: a finite command
 * whose rotors are inside the box, or a refusal (0, the caller's safe command);
 * never NaN. NaN or inf demands are refused. */
static void extreme_demands_stay_in_the_box(void)
{
    const osa_real big[] = { OSA_R(1e6), OSA_R(1e20), OSA_R(1e30), OSA_REAL_MAX };
    osa_params p;
    osa_mixer mx;
    osa_real H[4][4] = { { 0 } }, Uf[4], U[4], w[4], wh;
    osa_alloc_info info;
    int b, sgn, order, i, refused = 0;
    wh = default_rotors(&p, &mx, H);
    for (order = 0; order < 3; order++)
        for (b = 0; b < 4; b++)
            for (sgn = 0; sgn < 16; sgn++) {
                int ok;
                for (i = 0; i < 4; i++) Uf[i] = (sgn >> i) & 1 ? -big[b] : big[b] / OSA_R(3.0);
                ok = order == 2 ? osa_rotor_alloc_shared(&mx, OSA_R(0.0), wh, H, Uf, OSA_R(0.3),
                                                         OSA_R(0.3), U, w, &info)
                     : order
                         ? osa_rotor_alloc_attitude_first(&mx, OSA_R(0.0), wh, H, Uf, U, w, &info)
                         : osa_rotor_alloc_prioritized(&mx, OSA_R(0.0), wh, H, Uf, U, w, &info);
                refused += !ok;
                if (!ok) continue;
                for (i = 0; i < 4; i++)
                    CHECK(osa_isfinite(U[i]) && w[i] >= OSA_R(0.0) && w[i] <= wh,
                          "order %d, |Uf| %g: U%d = %g, w = %g", order, (double)big[b], i + 1,
                          (double)U[i], (double)w[i]);
            }
    printf("  %d of 192 extreme demands refused\n", refused);
    Uf[0] = (osa_real)NAN;
    CHECK(!osa_rotor_alloc_prioritized(&mx, OSA_R(0.0), wh, H, Uf, U, w, &info), "NaN accepted");
    Uf[0] = (osa_real)INFINITY;
    CHECK(!osa_rotor_alloc_attitude_first(&mx, OSA_R(0.0), wh, H, Uf, U, w, &info), "inf accepted");
}

static const check_case cases[] = {
    CASE(plus_layout),
    CASE(x_layout),
    CASE(plus_layout_omega_min),
    CASE(x_layout_coupled),
    CASE(attitude_first_plus),
    CASE(attitude_first_x_coupled),
    CASE(shared_plus),
    CASE(shared_x_coupled_omega_min),
    CASE(shared_small_roll_keeps_thrust),
    CASE(yaw_share_plus),
    CASE(yaw_share_x_coupled_omega_min),
    CASE(yaw_share_holds_the_heading),
    CASE(params_reject_bad_share),
    CASE(full_thrust_wins_over_roll),
    CASE(extreme_demands_stay_in_the_box),
    CASE(osa_update_takeoff_stays_in_rotor_box),
    CASE(params_reject_unknown_allocation),
};

int main(void) { return check_run("test_core_rotor_alloc", cases, CHECK_NCASES(cases)); }
