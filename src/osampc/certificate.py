"""Stability certificate of the attitude/altitude loop (model.md §2f, paper section III.B).

Error dynamics of sub-system Pi1, one block per channel c in (z, phi, theta, psi), each with
its own horizon h_c:

    law 2a (no integral), state (e_c, de_c):
        d/dt [e; de] = [[0, 1], [-(2k/h^2), -(2k/h)]] [e; de] + [0; 1] w_c
    law 2b (altitude with integral), state (e_z0, e_z, de_z):
        d/dt e_z0 = e_z + delta_z          (the controller integrates the measured error)
        d/dt e_z  = de_z
        d/dt de_z = -(6k/h^3) (e_z0 + h e_z + (h^2/2) de_z) + w_z

k is the loop gain that the control weight R leaves: with R = 0 it is 1 and the 2a block is
model.md's Lambda(h) = [[0, I4], [-(2/h^2) I4, -(2/h) I4]] exactly (a test checks it). With the
paper's R = 1e-2 I the law is U = -(k/b)(...) with b the input gain of the one-step prediction:

    2a:  b = (h^2/2) G_c,      k = q b^2 / (q b^2 + r)
    2b:  b = h^3 / (6 M),      k = q_z b^2 / (q_z b^2 + r_z)      (level attitude, cos phi cos theta = 1)

The input enters the acceleration rows with gain 1 (model.md's B_h = [0; I4], not the paper's
[0; -(2/h^2) I4]); measurement noise delta on the error and delta_dot on its rate enter through
the law's own gains, so that per channel

    2a:  w_max = gamma_max + (2k/h^2) delta_max + (2k/h) delta_dot_max
    2b:  w_max = gamma_max + (6k/h^2) delta_max + (3k/h) delta_dot_max,  and delta_max into e_z0

(with k = 1 the 2a line is the brief's gamma_max + (2/h^2) delta_max + (2/h) delta_dot_max).
delta_max = 3 sigma of the scenario's noise: Gaussian noise is not bounded, 3 sigma is exceeded
by 0.27 % of the samples; the position/angle noise (delta) and the velocity/rate noise
(delta_dot) are separate measured signals, each with its own sigma.

gamma_max per channel (worst case over the run, [m/s^2] or [rad/s^2]):
  z:      payload L_max / M  +  wind max|F_z(t)| / M  +  (1 - k)(g + max|z_ref''|)  (the part of
          f - Z''_ref that R leaves uncompensated)  +  (U1_max / M) max|c - c_meas| (the law divides
          by cos(phi)cos(theta) measured with noisy angles; max over |phi|, |theta| <= max_tilt and
          errors up to delta_max of the angles).
  phi:    wind torque eps ||F_ext||_max / I_x (rho_F = (0, 0, -eps): tau = (eps F_y, -eps F_x, 0) in
          the body frame, |tau_x| <= eps ||F||);  likewise theta with I_y;  psi: 0 (tau_z = 0).
Not included (written in `notes`): the gyroscopic remainder (1 - k) f and the rate noise inside
f (below 1 rad/s^2 here), the jitter of phi_ref/theta_ref that the position loop passes down, and
any saturation of U: the certificate is for the unsaturated loop.

Lyapunov bound (model.md §2f): Lambda^T S + S Lambda = -T with T = I (our choice: the paper leaves T free;
I makes lambda_min(T) = 1 and is the textbook choice, not the best one; see `theta` and the
per-channel numbers for how conservative it is). With ||B u|| <= ||B|| gamma_max,

    ||E||_ult = sqrt(vartheta / (lambda_min(S) nu)),  nu = (1 - theta) lambda_min(T) / lambda_max(S),
    vartheta = lambda_max(S)^2 gamma_max^2 ||B||^2 / (theta lambda_min(T))

          = ||B|| gamma_max lambda_max(S)^(3/2) / (lambda_min(T) sqrt(lambda_min(S)) sqrt(theta (1 - theta)))

so theta enters only through 1 / sqrt(theta (1 - theta)), whose derivative vanishes where
1 - 2 theta = 0: theta = 1/2 minimises the bound (factor 2), for every Lambda, T and gamma_max.
gamma_max here is the Euclidean norm of the per-row input bounds u_max.

The simulated error E(t) of a run (error_signal) uses the state the plant logged and the
references the controller used: e = Z1 - Z1_ref, de = Z2 - dZ1_ref with dz_ref the derivative
of the (smooth) filtered reference and dphi_ref = dtheta_ref = 0 (the controller assumes them
zero, decisions.md), and e_z0 the controller's integral.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from . import wind
from .scenario import Scenario

CHANNELS = ("z", "phi", "theta", "psi")
N_SIGMA = 3.0  # delta_max = 3 sigma


# --- the linear algebra ----------------------------------------------------------------------

def channel_block(h: float, k: float = 1.0, integral: bool = False) -> np.ndarray:
    """Closed-loop error matrix of one channel (see the module docstring)."""
    if integral:
        a = 6.0 * k / h**3
        return np.array([[0.0, 1.0, 0.0],
                         [0.0, 0.0, 1.0],
                         [-a, -a * h, -a * h * h / 2.0]])
    return np.array([[0.0, 1.0], [-2.0 * k / h**2, -2.0 * k / h]])


def spec_lambda(h: float | list[float]) -> np.ndarray:
    """model.md §2f's Lambda(h) = [[0, I4], [-(2/h^2) I4, -(2/h) I4]], E = (e1; e2), h per channel."""
    hs = np.broadcast_to(np.asarray(h, dtype=np.float64), (4,))
    Z, I = np.zeros((4, 4)), np.eye(4)
    return np.block([[Z, I], [np.diag(-2.0 / hs**2), np.diag(-2.0 / hs)]])


def lyapunov_S(Lam: np.ndarray, T: np.ndarray | None = None) -> np.ndarray:
    """S > 0 with Lam^T S + S Lam = -T (scipy's Bartels-Stewart solver)."""
    T = np.eye(Lam.shape[0]) if T is None else T
    # solve_continuous_lyapunov(a, q) solves a X + X a^H = q: a = Lam^T, q = -T.
    S = scipy.linalg.solve_continuous_lyapunov(Lam.T, -T)
    return 0.5 * (S + S.T)


def bound_from_theta(theta: float, lam_min_S: float, lam_max_S: float, lam_min_T: float,
                     gamma_max: float, B_norm: float = 1.0) -> float:
    """sqrt(vartheta / (lambda_min(S) nu)) of model.md §2f for a given theta in (0, 1)."""
    nu = (1.0 - theta) * lam_min_T / lam_max_S
    vartheta = lam_max_S**2 * gamma_max**2 * B_norm**2 / (theta * lam_min_T)
    return math.sqrt(vartheta / (lam_min_S * nu))


def ultimate_bound(Lam: np.ndarray, B: np.ndarray, gamma_max: float,
                   T: np.ndarray | None = None, theta: float = 0.5) -> dict:
    """Every number of the model.md §2f bound for Edot = Lam E + B u, ||u|| <= gamma_max."""
    n = Lam.shape[0]
    T = np.eye(n) if T is None else np.asarray(T, dtype=np.float64)
    eig_L = np.linalg.eigvals(Lam)
    S = lyapunov_S(Lam, T)
    eS = np.linalg.eigvalsh(S)
    eT = np.linalg.eigvalsh(0.5 * (T + T.T))
    lam_min_S, lam_max_S, lam_min_T = float(eS[0]), float(eS[-1]), float(eT[0])
    B_norm = float(np.linalg.norm(B, 2))
    nu = (1.0 - theta) * lam_min_T / lam_max_S
    vartheta = lam_max_S**2 * gamma_max**2 * B_norm**2 / (theta * lam_min_T)
    residual = float(np.max(np.abs(Lam.T @ S + S @ Lam + T)))
    return {
        "n": n,
        "eigenvalues_Lambda": [[float(z.real), float(z.imag)] for z in eig_L],
        "hurwitz": bool(np.all(eig_L.real < 0)),
        "lambda_min_S": lam_min_S, "lambda_max_S": lam_max_S, "lambda_min_T": lam_min_T,
        "S_positive_definite": bool(lam_min_S > 0),
        "lyapunov_residual": residual,
        "B_norm": B_norm, "gamma_max": float(gamma_max),
        "theta": theta, "nu": nu, "vartheta": vartheta,
        "bound": math.sqrt(vartheta / (lam_min_S * nu)),
        "bound_over_gamma": math.sqrt(vartheta / (lam_min_S * nu)) / gamma_max
        if gamma_max > 0 else math.nan,
        "S": S.tolist(),
    }


def l1_peak_bound(A: np.ndarray, B: np.ndarray, u_max: np.ndarray, t_end: float | None = None,
                  n: int = 4000) -> np.ndarray:
    """Componentwise peak-to-peak bound: |E_i(t)| <= sum_j int_0^inf |(e^{A s} B)_ij| ds u_max_j
    as t -> inf, for |u_j| <= u_max_j. Exact worst case of the linear system (not Lyapunov);
    shown beside the model.md bound to say how conservative that is."""
    ev = np.linalg.eigvals(A)
    slow = float(np.min(-ev.real))
    t_end = t_end if t_end is not None else 30.0 / slow
    s = np.linspace(0.0, t_end, n)
    ds = s[1] - s[0]
    step = scipy.linalg.expm(A * ds)
    X = B.astype(np.float64).copy()
    acc = np.zeros_like(X)
    prev = np.abs(X)
    for _ in range(n - 1):       # trapezoid rule on |e^{A s} B|
        X = step @ X
        cur = np.abs(X)
        acc += 0.5 * (prev + cur) * ds
        prev = cur
    return acc @ np.asarray(u_max, dtype=np.float64)


# --- the scenario's disturbance bounds -------------------------------------------------------

def _reference_acc_max(sc: Scenario, axis: int = 2) -> float:
    """max |z_ref''| of the second-order reference filter over the setpoint sequence
    (exact discretisation of the filter at the controller period)."""
    ref = sc.controller.reference
    zeta, om = ref.zeta_z, ref.omega_z
    dt = sc.simulation.dt_control
    A = np.array([[0.0, 1.0], [-om * om, -2.0 * zeta * om]])
    Ad = scipy.linalg.expm(A * dt)
    Bd = np.linalg.solve(A, (Ad - np.eye(2)) @ np.array([0.0, om * om]))
    x = np.array([sc.vehicle.initial_position[axis], 0.0])
    times = [s.t for s in sc.setpoints]
    vals = [(s.x, s.y, s.z)[axis] for s in sc.setpoints]
    acc_max, j = 0.0, 0
    for i in range(sc.n_ticks):
        t = i * dt
        while j + 1 < len(times) and times[j + 1] <= t + 1e-12:
            j += 1
        r = vals[j]
        acc = om * om * (r - x[0]) - 2.0 * zeta * om * x[1]
        acc_max = max(acc_max, abs(acc))
        x = Ad @ x + Bd * r
    return float(acc_max)


def _wind_max(sc: Scenario, n_sigma: float) -> tuple[float, float, str | None]:
    """(max |F_z|, max ||F||) of the scenario's wind over the run [N], as the simulator
    applies it (wind.py), and a note when it is a bound rather than a maximum."""
    if wind.deterministic(sc):
        F = wind.wind_force(sc, wind.wind_times(sc))
        return float(np.max(np.abs(F[:, 2]))), float(np.max(np.linalg.norm(F, axis=1))), None
    b = wind.turbulence_bound(sc, n_sigma)
    return (float(b[2]), float(np.linalg.norm(b)),
            f"turbulence: its force is bounded at {n_sigma:g} sigma per axis (a Gauss-Markov "
            "process has no maximum)")


def _cos_mismatch_max(tilt: float, delta: float, n: int = 41) -> float:
    """max |cos(a)cos(b) - cos(a + da)cos(b + db)| over |a|, |b| <= tilt, |da|, |db| <= delta."""
    if delta <= 0:
        return 0.0
    a = np.linspace(-tilt, tilt, n)
    d = np.linspace(-delta, delta, 11)
    A, Bb, DA, DB = np.meshgrid(a, a, d, d, indexing="ij", sparse=True)
    return float(np.max(np.abs(np.cos(A) * np.cos(Bb) - np.cos(A + DA) * np.cos(Bb + DB))))


@dataclass
class ChannelBound:
    name: str
    h: float
    k: float
    integral: bool
    sigma: float            # noise std of the error signal (position z / angle)
    sigma_rate: float       # noise std of its rate (velocity vz / angle rate)
    delta_max: float
    delta_dot_max: float
    gamma: dict             # contributions to gamma_max, by name
    gamma_max: float
    noise_gain: tuple       # (gain on delta, gain on delta_dot) into the acceleration row
    w_max: float            # bound on the acceleration-row input
    u_max: list             # bounds on every input row of this block (e_z0 row first for 2b)
    lyapunov: dict = field(default_factory=dict)   # the model.md bound of this block alone
    l1_bound: list = field(default_factory=list)   # componentwise peak bound of this block

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        d["lyapunov"] = {k: v for k, v in self.lyapunov.items() if k != "S"}
        return d


@dataclass
class Certificate:
    scenario: str
    channels: list[ChannelBound]
    Lambda: np.ndarray
    B: np.ndarray
    u_max: np.ndarray
    result: dict            # ultimate_bound() of the whole block-diagonal system
    state_names: list[str]
    notes: list[str]

    @property
    def bound(self) -> float:
        return self.result["bound"]

    def to_dict(self) -> dict:
        res = {k: v for k, v in self.result.items() if k != "S"}
        per_channel = [c.lyapunov["bound"] for c in self.channels]
        return {
            "scenario": self.scenario,
            "state": self.state_names,
            "T": "identity",
            "theta": self.result["theta"],
            "theta_note": "bound ~ 1/sqrt(theta (1 - theta)), minimal at theta = 1/2",
            "gamma_max_norm": float(np.linalg.norm(self.u_max)),
            "u_max": [float(x) for x in self.u_max],
            "ultimate_bound": self.bound,
            "whole_system": res,
            "per_channel_bound_rss": float(math.sqrt(sum(b * b for b in per_channel))),
            "l1_peak_bound_norm": float(math.sqrt(sum(
                float(np.sum(np.square(c.l1_bound))) for c in self.channels))),
            "channels": [c.to_dict() for c in self.channels],
            "notes": self.notes,
        }


def _gain_k(q: float, r: float, b: float) -> float:
    return q * b * b / (q * b * b + r) if q > 0 else 0.0


def certificate(sc: Scenario, theta: float = 0.5, n_sigma: float = N_SIGMA,
                name: str | None = None) -> Certificate:
    """model.md §2f certificate of a scenario from its payload, wind and noise (module docstring)."""
    v, ctl = sc.vehicle, sc.controller
    att, alt = ctl.attitude, ctl.altitude
    M_model = sc.model_value("mass")
    I_model = sc.model_value("inertia")
    l_model = sc.model_value("arm_length")
    g = sc.model_value("gravity")
    sig = sc.noise.sigmas()  # pos(3), vel(3), euler(3), euler_rate(3)
    notes = []

    Fz_max, F_max, wind_note = _wind_max(sc, n_sigma)
    if wind_note:
        notes.append(wind_note)
    L_max = sc.payload_weight
    zacc = _reference_acc_max(sc)
    U1_max = ctl.U_max[0]

    channels = []
    # --- z ---
    h = alt.h
    if alt.integral:
        b = h**3 / (6.0 * M_model)
    else:
        b = (h * h / 2.0) / M_model
    k = _gain_k(alt.q, alt.r, b)
    dz, dvz = n_sigma * sig[2], n_sigma * sig[5]
    dang = n_sigma * max(sig[6], sig[7])
    gam = {
        "payload L/M": L_max / v.mass,
        "wind |F_z|/M": Fz_max / v.mass,
        "R bias (1-k)(g+|z_ref''|)": (1.0 - k) * (g + zacc),
        "cos(phi)cos(theta) from noisy angles": (U1_max / M_model)
        * _cos_mismatch_max(ctl.position.max_tilt, dang) if dang > 0 else 0.0,
    }
    gmax = sum(gam.values())
    if alt.integral:
        gains = (6.0 * k / h**2, 3.0 * k / h)
    else:
        gains = (2.0 * k / h**2, 2.0 * k / h)
    w = gmax + gains[0] * dz + gains[1] * dvz
    u = [dz, 0.0, w] if alt.integral else [0.0, w]
    channels.append(ChannelBound("z", h, k, alt.integral, sig[2], sig[5], dz, dvz, gam, gmax,
                                 gains, w, u))
    if U1_max > 100.0 * (v.mass * v.gravity + L_max) and dang > 0:
        notes.append("U1_max is far above the hover thrust: the cos-mismatch term, which scales "
                     "with U1_max, is very conservative")
    # --- attitude ---
    for i, cname in enumerate(("phi", "theta", "psi")):
        h = att.h
        G = l_model / I_model[i] if i < 2 else 1.0 / I_model[2]
        b = (h * h / 2.0) * G
        k = _gain_k(att.Q[i], att.R[i], b)
        d, dd = n_sigma * sig[6 + i], n_sigma * sig[9 + i]
        I_true = v.inertia[i]
        gam = {"wind torque eps||F||/I": (v.wind_arm * F_max / I_true) if i < 2 else 0.0}
        gmax = sum(gam.values())
        gains = (2.0 * k / h**2, 2.0 * k / h)
        w = gmax + gains[0] * d + gains[1] * dd
        channels.append(ChannelBound(cname, h, k, False, sig[6 + i], sig[9 + i], d, dd, gam,
                                     gmax, gains, w, [0.0, w]))

    # --- assemble: block diagonal, one input per row, B = identity on the input rows ---
    blocks = [channel_block(c.h, c.k, c.integral) for c in channels]
    Lam = scipy.linalg.block_diag(*blocks)
    u_max = np.concatenate([np.asarray(c.u_max, dtype=np.float64) for c in channels])
    B = np.eye(Lam.shape[0])
    names = []
    for c in channels:
        names += (["e_z0", "e_z", "de_z"] if c.integral else [f"e_{c.name}", f"de_{c.name}"])
    for c, blk in zip(channels, blocks):
        um = np.asarray(c.u_max, dtype=np.float64)
        c.lyapunov = ultimate_bound(blk, np.eye(blk.shape[0]), float(np.linalg.norm(um)),
                                    theta=theta)
        c.l1_bound = [float(x) for x in l1_peak_bound(blk, np.eye(blk.shape[0]), um)]
    result = ultimate_bound(Lam, B, float(np.linalg.norm(u_max)), theta=theta)
    if any(sc.model_value(n) != getattr(v, n) for n in ("mass", "inertia", "arm_length")):
        notes.append("the controller's model differs from the plant: the mismatch of G is not in "
                     "gamma_max")
    notes += [
        f"delta_max = {n_sigma:g} sigma of the scenario's noise (Gaussian noise is unbounded; "
        "3 sigma is exceeded by 0.27 % of the samples)",
        "T = I; theta = 1/2 (minimises the bound)",
        "valid for the unsaturated loop: while U is at a bound (or the vehicle is on the ground) "
        "the error system is not the linear one",
        "not in gamma_max: (1 - k) times the gyroscopic terms of f, rate noise inside f, the "
        "jitter of phi_ref/theta_ref from the position loop",
    ]
    return Certificate(name or sc.name or "scenario", channels, Lam, B, u_max, result, names,
                       notes)


# --- the simulated error ----------------------------------------------------------------------

def error_signal(cols: dict[str, np.ndarray], sc: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """E(t) of a run in the certificate's state order, and ||E(t)||; see the module docstring."""
    t = cols["t"]
    z_ref_dot = np.gradient(cols["z_ref"], t)
    psi_ref_dot = np.gradient(cols["psi_ref"], t)
    parts = []
    if sc.controller.altitude.integral:
        parts += [cols["e_z0"], cols["z"] - cols["z_ref"], cols["vz"] - z_ref_dot]
    else:
        parts += [cols["z"] - cols["z_ref"], cols["vz"] - z_ref_dot]
    parts += [cols["phi"] - cols["phi_ref"], cols["phi_dot"],
              cols["theta"] - cols["theta_ref"], cols["theta_dot"],
              cols["psi"] - cols["psi_ref"], cols["psi_dot"] - psi_ref_dot]
    E = np.stack(parts, axis=1)
    return E, np.linalg.norm(E, axis=1)


def check_against_run(cert: Certificate, cols: dict[str, np.ndarray], sc: Scenario,
                      t_transient: float) -> dict:
    """max ||E|| after t_transient against the bound (and where it occurs)."""
    t = cols["t"]
    _, nE = error_signal(cols, sc)
    sel = t >= t_transient
    k = int(np.argmax(np.where(sel, nE, -np.inf)))
    return {"t_transient_s": float(t_transient),
            "max_norm_E_after_transient": float(nE[k]), "t_of_max_s": float(t[k]),
            "max_norm_E_whole_run": float(np.max(nE)),
            "ultimate_bound": cert.bound,
            "per_channel_bound_rss": cert.to_dict()["per_channel_bound_rss"],
            "l1_peak_bound_norm": cert.to_dict()["l1_peak_bound_norm"],
            "inside": bool(nE[k] <= cert.bound),
            "ratio_bound_over_max": float(cert.bound / nE[k]) if nE[k] > 0 else math.inf}
