"""Nonlinear MPC baseline with CasADi (issue 5).

Problem (solved every controller tick, Python controller callback):

    min   sum_{k=0}^{N-1} |X_k - Xref_k|_Q^2 + |w_k - w_h|_Rw^2  +  |X_N - Xref_N|_P^2
    s.t.  X_0 = measured state
          X_{k+1} = RK4(f, X_k, w_k, dt_k)          multiple shooting, one RK4 step per interval
          0 <= w_k <= omega_max^2                   rotor limits on w = omega^2 (model.md §2e)
          U_min <= A w_k <= U_max                   the scenario's U box, U = A w (model.md §1 mixer)

- Model f: plant "paper" (model.md §1a) with the controller's nominal parameters, the
  payload and wind unknown, plus an estimated vertical disturbance acceleration
  d_z (below) held over the horizon: z'' = c(phi)c(theta) U1/M - g + d_z. The
  gyroscopic term J_r Omega_r is left out (Omega_r needs sqrt(w), not smooth at
  w = 0; J_r/Ix = 8e-3, the term is negligible at these rates).
- Horizon: N = 20 intervals of DT = 0.05 s (1 s of prediction), re-solved every
  controller tick (100 Hz) and the first input applied for one tick. (A first
  interval of one tick, 0.01 s, made the law three times more sensitive to the
  measurement noise: the optimiser spends the short first input freely.)
- Weights: those of the LQR procedure (lqr.py) applied to the 12-state model
  without the integral state and with OSA's law-2a altitude poles -(1 +- j)/0.5,
  so that near hover the NMPC has the bandwidths of OSA and the LQR: Q = that
  design's state weight, Rw = A' R A (R on U mapped to w), P = the Riccati
  solution of that LQR problem (terminal cost = the infinite-horizon tail).
  The altitude block's Q and R are then both multiplied by 100 (BLOCK_PRIORITY):
  its poles do not change, but when the rotor limits couple the channels the
  optimiser gives up position before altitude (see BLOCK_PRIORITY for the
  sweep and its price).
- Solver: IPOPT (MUMPS), exact Hessian, warm-started from the previous solution
  (primal and dual), tol 1e-8, at most 200 iterations; a
  solve that does not converge still yields its last iterate, clipped to the
  constraints, and is counted in `failures`.
- Offset-free altitude: a disturbance observer on (v_z, d_z) fed by the measured
  v_z and the applied U1, continuous poles (-4, -4) rad/s (L = (8, 16)),
  integrated at the controller period; d_z absorbs the unknown payload weight
  (-L/M) and the vertical wind. Near the ground (measured z < GROUND_Z = 0.1 m)
  while the model predicts a downward acceleration, d_z is held: the ground's
  reaction, not a disturbance, is what stops the fall (else the observer learns
  the ground and the vehicle never takes off again).
- The input cost is on w - w_ss, w_ss the hover rotor speeds with the estimated
  disturbance (U1 = M (g - d_z)): offset-free tracking of z.
- References: the scenario's second-order filters (model.md §2d), as OSA; over the
  horizon the filter is propagated with the current setpoint held.

solve_times (seconds, one per tick) are recorded by the controller itself;
the benchmark's compute time is measured around the whole callback.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import _native as nat
from ..reference_filters import RefFilter, References
from . import lqr

# NMPC state index i is lqr.py's state index TO_LQR_ORDER[i]
TO_LQR_ORDER = (0, 1, 2, 6, 7, 8, 3, 4, 5, 9, 10, 11)

_SOLVERS: dict = {}  # solvers built in this process, by model and horizon

N_HORIZON = 20
DT = 0.05
OBSERVER_POLE = 4.0  # rad/s, double pole
# Weight scale per block (see weights()): altitude first when the rotors saturate.
# 100 chosen on the feasible mission from {1, 10, 30, 100, 300, 1000}: RMSE z 2.0 / 1.2 / 0.45 /
# 0.13 / 0.10 / 0.09 m, RMSE x 0.30 / 0.24 / 0.26 / 0.38 / 0.65 / 0.87 m (below 100 the
# noise-driven attitude torques take the thrust at the rotor limits and the vehicle touches the
# ground). The price: with altitude this dear, right after a payload drop the optimiser tilts
# the vehicle (up to 0.6 rad) to shed lift while its disturbance estimate catches up, which
# shows as x/y error in the drop scenarios (payload-drop RMSE x 0.14 m at 100, 0.003 m at 30).
BLOCK_PRIORITY = {"x-theta": 1.0, "y-phi": 1.0, "z": 100.0, "psi": 1.0}
GROUND_Z = 0.1       # m: below this measured altitude the observer knows of the ground
# logged status bit of a tick whose solve did not converge: OSA's NUMERIC bit
STATUS_NOT_CONVERGED = nat.lib.OSA_STATUS_NUMERIC


def weights(m) -> dict:
    """Q (12), R (4, on U), P (12 x 12) of the LQR procedure without the integral state."""
    import control  # noqa: PLC0415
    A13, B13 = lqr.linear_model(m)
    A, B = A13[:12, :12], B13[:12, :]
    q0, r0 = lqr.bryson(m)
    q0 = q0[:12]
    targets = lqr.target_poles()
    targets["z"] = lqr.osa_pair(lqr.H_ALT)
    blocks = {"x-theta": ((0, 4, 6, 10), 2), "y-phi": ((1, 3, 7, 9), 1),
              "z": ((2, 8), 0), "psi": ((5, 11), 3)}
    q = np.zeros(12)
    for name, (idx, j) in blocks.items():
        qb, _ = lqr._block_fit(A, B, q0, r0, idx, j, targets[name])
        q[list(idx)] = np.where(qb < lqr.SNAP * q0[list(idx)], 0.0, qb)
    # Block priorities: scaling a block's state and input weights together keeps its poles
    # but sets what the optimiser gives up first when the rotor limits couple the blocks.
    for name, (idx, j) in blocks.items():
        q[list(idx)] *= BLOCK_PRIORITY[name]
        r0[j] *= BLOCK_PRIORITY[name]
    Q, R = np.diag(q), np.diag(r0)
    K, P, E = control.lqr(A, B, Q, R)
    # lqr.py orders the state (x, y, z, angles, velocities, rates); the NMPC (x, y, z,
    # velocities, angles, rates), as the simulator's state
    perm = list(TO_LQR_ORDER)
    P = np.asarray(P)[np.ix_(perm, perm)]
    return {"Q": q[perm], "R": r0, "P": P, "K": np.asarray(K)[:, perm], "poles": np.asarray(E)}


def _mixer(sc) -> tuple[np.ndarray, np.ndarray]:
    """(coefficients (alpha, alpha, alpha, beta), unit rows N) of the controller model's rotor
    table: U = diag(coefficients) N w, from the C core (mixer.h)."""
    from .. import _native as nat  # noqa: PLC0415
    from ..params import osa_params  # noqa: PLC0415
    params = osa_params(sc)  # held: a field of a cdata does not keep its owner alive
    alpha, beta = sc.model_value("thrust_factor"), sc.model_value("drag_factor")
    return np.array([alpha, alpha, alpha, beta]), nat.mixer_unit_rows(params.model)


def _build(m, coef, Nrows, Q, Rw, P, w_hover, N, dt0, dt):
    import casadi as ca  # noqa: PLC0415
    M, g = m.mass, m.gravity
    Ix, Iy, Iz = m.inertia
    l = m.arm_length
    x = ca.SX.sym("x", 12)
    w = ca.SX.sym("w", 4)
    dz = ca.SX.sym("dz")
    # U_k = coef_k sum_j N_kj w_j over the rotors that act on U_k (for the plus table
    # alpha (w4 - w2) and so on, as written in the paper).
    U1, U2, U3, U4 = (float(coef[k]) * sum(float(Nrows[k, j]) * w[j] for j in range(4)
                                           if Nrows[k, j] != 0.0)
                      for k in range(4))
    phi, th, psi = x[6], x[7], x[8]
    dphi, dth, dpsi = x[9], x[10], x[11]
    cf, sf, ct, st, cp, sp = ca.cos(phi), ca.sin(phi), ca.cos(th), ca.sin(th), ca.cos(psi), ca.sin(psi)
    xdot = ca.vertcat(
        x[3], x[4], x[5],
        (cf * st * cp + sf * sp) * U1 / M,
        (cf * st * sp - sf * cp) * U1 / M,
        cf * ct * U1 / M - g + dz,
        dphi, dth, dpsi,
        dth * dpsi * (Iy - Iz) / Ix + (l / Ix) * U2,
        dphi * dpsi * (Iz - Ix) / Iy + (l / Iy) * U3,
        dphi * dth * (Ix - Iy) / Iz + U4 / Iz)
    f = ca.Function("f", [x, w, dz], [xdot])
    h = ca.SX.sym("h")
    k1 = f(x, w, dz)
    k2 = f(x + 0.5 * h * k1, w, dz)
    k3 = f(x + 0.5 * h * k2, w, dz)
    k4 = f(x + h * k3, w, dz)
    F = ca.Function("F", [x, w, dz, h], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])

    X = ca.SX.sym("X", 12, N + 1)
    # decision variables: rotor w in units of the nominal hover w (O(1), for IPOPT's scaling)
    ws = float(w_hover[0])
    Wn = ca.SX.sym("Wn", 4, N)
    W = ws * Wn
    x0 = ca.SX.sym("x0", 12)
    Xr = ca.SX.sym("Xr", 12, N + 1)
    d = ca.SX.sym("d")
    Qm, Rm = ca.DM(np.diag(Q)), ca.DM(Rw)
    # offset-free target: the hover rotor speeds with the estimated disturbance, U1 = M (g - d)
    w_ss = w_hover * (g - d) / g
    J = 0
    gs = [X[:, 0] - x0]
    for k in range(N):
        e = X[:, k] - Xr[:, k]
        dw = W[:, k] - w_ss
        hk = dt0 if k == 0 else dt
        J += hk / dt * (ca.mtimes([e.T, Qm, e]) + ca.mtimes([dw.T, Rm, dw]))
        gs.append(X[:, k + 1] - F(X[:, k], W[:, k], d, hk))
    eN = X[:, N] - Xr[:, N]
    J += ca.mtimes([eN.T, ca.DM(P), eN]) / dt
    A = coef[:, None] * Nrows
    for k in range(N):
        gs.append(ca.mtimes(ca.DM(A), W[:, k]))
    z = ca.vertcat(ca.reshape(X, -1, 1), ca.reshape(Wn, -1, 1))
    p = ca.vertcat(x0, ca.reshape(Xr, -1, 1), d)
    nlp = {"x": z, "f": J, "g": ca.vertcat(*gs), "p": p}
    opts = {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes",
            "ipopt.tol": 1e-8, "ipopt.max_iter": 200,
            "ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-6,
            "ipopt.warm_start_mult_bound_push": 1e-6, "ipopt.mu_init": 1e-4}
    solver = ca.nlpsol("nmpc", "ipopt", nlp, opts)
    return solver, A


class NmpcController:
    """NMPC of the module docstring, for the Python-controller interface of
    osampc.controllers (the registry's "nmpc")."""

    name = "nmpc"

    def __init__(self, N: int = N_HORIZON, dt: float = DT, first: float | None = DT):
        self.N, self.dt, self.first = N, dt, first
        self._cache = _SOLVERS

    def reset(self, sc) -> None:
        m = lqr.nominal(sc)
        self.m = m
        coef, Nrows = _mixer(sc)
        alpha = self.alpha = float(coef[0])
        om_max = sc.vehicle.omega_max if sc.controller.omega_max is None else sc.controller.omega_max
        om_min = sc.vehicle.omega_min if sc.controller.omega_min is None else sc.controller.omega_min
        self.w_lo, self.w_hi = om_min ** 2, om_max ** 2
        self.U_min, self.U_max = np.array(sc.controller.U_min), np.array(sc.controller.U_max)
        dt0 = sc.simulation.dt_control if self.first is None else self.first
        key = (m, tuple(coef), Nrows.tobytes(), dt0, self.N, self.dt)
        if key not in self._cache:
            wt = weights(m)
            A = coef[:, None] * Nrows
            Rw = A.T @ np.diag(wt["R"]) @ A
            w_h = np.full(4, m.mass * m.gravity / (4 * alpha))
            solver, A = _build(m, coef, Nrows, wt["Q"], Rw, wt["P"], w_h, self.N, dt0, self.dt)
            self._cache[key] = (solver, A, w_h, wt)
        self.solver, self.A, self.w_h, self.wt = self._cache[key]
        self.Ainv = np.linalg.inv(self.A)
        N = self.N
        nz = 12 * (N + 1) + 4 * N
        self.lbx = np.full(nz, -np.inf)
        self.ubx = np.full(nz, np.inf)
        self.ws = float(self.w_h[0])
        self.lbx[12 * (N + 1):] = self.w_lo / self.ws
        self.ubx[12 * (N + 1):] = self.w_hi / self.ws
        ng = 12 * (N + 1) + 4 * N
        self.lbg = np.zeros(ng)
        self.ubg = np.zeros(ng)
        self.lbg[12 * (N + 1):] = np.tile(self.U_min, N)
        self.ubg[12 * (N + 1):] = np.tile(self.U_max, N)
        self.refs = References(sc)
        self.z_init = None
        self.lam_x = self.lam_g = None
        self.v_hat, self.d_hat = 0.0, 0.0
        self.U_last = np.zeros(4)
        self.solve_times: list[float] = []
        self.failures = 0
        self.dt0 = dt0
        self.tick_dt = sc.simulation.dt_control
        self._first = True

    def _ref_horizon(self, sp) -> np.ndarray:
        """Xref (12 x N+1): the reference filters propagated with the setpoint held."""
        fs = [RefFilter(f.zeta, f.omega, f.value) for f in self.refs.f]
        for f, g in zip(fs, self.refs.f):
            f.rate = g.rate
        Xr = np.zeros((12, self.N + 1))
        for k in range(self.N + 1):
            Xr[0:3, k] = [f.value for f in fs[:3]]
            Xr[3:6, k] = [f.rate for f in fs[:3]]
            Xr[8, k] = fs[3].value
            Xr[11, k] = fs[3].rate
            if k < self.N:
                h = self.dt0 if k == 0 else self.dt
                for f, s in zip(fs, sp):
                    f.step(s, h)
        return Xr

    def _observe(self, m, dt) -> None:
        """Disturbance observer on (v_z, d_z) with the last applied U1."""
        if self._first:
            self.v_hat, self._first = float(m[5]), False
            return
        a = math.cos(m[6]) * math.cos(m[7]) * self.U_last[0] / self.m.mass - self.m.gravity
        if m[2] < GROUND_Z and a + self.d_hat < 0.0:
            # resting on the ground: the ground's reaction explains the missing acceleration,
            # not a disturbance; hold d_z (else it would learn the ground and never take off)
            self.v_hat = float(m[5])
            return
        eps = m[5] - self.v_hat
        l1, l2 = 2 * OBSERVER_POLE, OBSERVER_POLE ** 2
        self.v_hat += dt * (a + self.d_hat + l1 * eps)
        self.d_hat += dt * l2 * eps

    def update(self, t, m, sp, dt):
        self._observe(m, dt)
        N = self.N
        Xr = self._ref_horizon(sp)
        x0 = np.asarray(m[0:12], dtype=np.float64)
        if self.z_init is None:
            X = np.repeat(x0[:, None], N + 1, axis=1)
            Wv = np.ones((4, N))
            self.z_init = np.concatenate([X.T.ravel(), Wv.T.ravel()])
        p = np.concatenate([x0, Xr.T.ravel(), [self.d_hat]])
        args = dict(x0=self.z_init, p=p, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        if self.lam_x is not None:
            args.update(lam_x0=self.lam_x, lam_g0=self.lam_g)
        t0 = time.perf_counter()
        sol = self.solver(**args)
        self.solve_times.append(time.perf_counter() - t0)
        ok = self.solver.stats()["success"]
        if not ok:
            self.failures += 1
        z = np.asarray(sol["x"]).ravel()
        w0 = self.ws * z[12 * (N + 1):12 * (N + 1) + 4]
        w0 = np.clip(w0, self.w_lo, self.w_hi)
        U = self.A @ w0
        if np.any(U < self.U_min - 1e-9) or np.any(U > self.U_max + 1e-9):
            # an unconverged iterate outside the U box: the nearest U in the box
            U = np.clip(U, self.U_min, self.U_max)
        # warm start for the next tick
        Xs = z[:12 * (N + 1)].reshape(N + 1, 12)
        Ws = z[12 * (N + 1):].reshape(N, 4)
        if self.tick_dt >= self.dt0 - 1e-12:    # a whole interval has passed: shift
            Xn, Wn = np.vstack([Xs[1:], Xs[-1:]]), np.vstack([Ws[1:], Ws[-1:]])
        else:                                    # less than an interval: reuse as it is
            Xn, Wn = Xs, Ws
        self.z_init = np.concatenate([Xn.ravel(), Wn.ravel()])
        self.lam_x = np.asarray(sol["lam_x"]).ravel()
        self.lam_g = np.asarray(sol["lam_g"]).ravel()
        self.U_last = U
        self.refs.step(sp, dt)
        # attitude "references": the first predicted attitude after this tick's command
        ref = (Xr[0, 0], Xr[1, 0], Xr[2, 0], float(Xs[1, 6]), float(Xs[1, 7]), Xr[8, 0])
        return U, ref, {"U_free": U, "e_z0": self.d_hat, "status": 0 if ok else STATUS_NOT_CONVERGED}
