"""The reproduction's numbers: named functions of a run's arrays and its scenario.

runner.py stores their results in each run's summary.json under "reproduction"; report.py
reads them from there (never from here, never typed in).
"""

from __future__ import annotations

import math

import numpy as np

from ..scenario import Scenario

SAT_TOL = 1e-9  # "at a bound": within 1e-9 * max(1, |bound|), as osampc.metrics


def analytic_steady_state_error(sc: Scenario) -> dict:
    """Fig. 2 (law 2a, no integral): e_ss = -(h^2/(2k)) ((1 - k) g + L/M),
    k = q b^2 / (q b^2 + r), b = (h^2/2)/M (level attitude, constant reference).

    From the altitude row of eq. 8: U1 = -(k/b)(e + h de + (h^2/2)(-g - z_ref'')), so
    e'' = -(2k/h^2) e - (2k/h) de - (1 - k)(g + z_ref'') - L/M, whose equilibrium is e_ss."""
    alt = sc.controller.altitude
    h, q, r = alt.h, alt.q, alt.r
    M = sc.model_value("mass")
    g = sc.model_value("gravity")
    M_true = sc.vehicle.mass
    L = sc.payload_weight
    b = (h * h / 2.0) / M
    k = q * b * b / (q * b * b + r)
    # (1 - k) g with the model's g; L / M with the plant's mass (the weight acts on the plant).
    e = -(h * h / (2.0 * k)) * ((1.0 - k) * g + L / M_true)
    return {"h": h, "q": q, "r": r, "M": M, "g": g, "L": L, "b": b, "k": k, "e_ss_m": e,
            "formula": "-(h^2/(2k))((1-k)g + L/M), k = q b^2/(q b^2 + r), b = (h^2/2)/M"}


def steady_state_error(t: np.ndarray, z: np.ndarray, z_ref: np.ndarray,
                       t0: float, t1: float) -> dict:
    """Mean, min and max of z - z_ref over t0 <= t < t1, and its last sample."""
    sel = (t >= t0 - 1e-12) & (t < t1 - 1e-12)
    e = z[sel] - z_ref[sel]
    return {"window_s": [float(t0), float(t1)], "mean_m": float(np.mean(e)),
            "min_m": float(np.min(e)), "max_m": float(np.max(e)),
            "last_m": float(e[-1]), "spread_m": float(np.max(e) - np.min(e))}


def saturation(t: np.ndarray, U: np.ndarray, lo: float, hi: float, dt: float) -> dict:
    """Time at a bound [s] (ticks at lo or hi times dt), the longest contiguous interval
    there, and the same for the upper bound alone."""
    at_lo = U <= lo + SAT_TOL * max(1.0, abs(lo))
    at_hi = U >= hi - SAT_TOL * max(1.0, abs(hi))

    def longest(mask):
        best, start, cur_start = 0, None, None
        for i, m in enumerate(np.append(mask, False)):
            if m and cur_start is None:
                cur_start = i
            elif not m and cur_start is not None:
                if i - cur_start > best:
                    best, start = i - cur_start, cur_start
                cur_start = None
        if start is None:
            return 0.0, None
        return best * dt, [float(t[start]), float(t[start] + best * dt)]

    both = at_lo | at_hi
    L_both, iv_both = longest(both)
    L_hi, iv_hi = longest(at_hi)
    return {"time_at_bound_s": float(np.sum(both) * dt), "time_at_upper_s": float(np.sum(at_hi) * dt),
            "time_at_lower_s": float(np.sum(at_lo) * dt),
            "longest_at_bound_s": L_both, "longest_at_bound_interval_s": iv_both,
            "longest_at_upper_s": L_hi, "longest_at_upper_interval_s": iv_hi,
            "fraction": float(np.mean(both)), "bounds": [float(lo), float(hi)]}


def after_drop(t: np.ndarray, z: np.ndarray, z_ref: np.ndarray, t_drop: float, z_target: float,
               t_end: float) -> dict:
    """Peak of z and of |z - z_ref| over t_drop <= t < t_end (the hover after the release)."""
    sel = (t >= t_drop - 1e-12) & (t < t_end - 1e-12)
    e = z[sel] - z_ref[sel]
    k = int(np.argmax(np.abs(e)))
    kz = int(np.argmax(z[sel]))
    return {"window_s": [float(t_drop), float(t_end)],
            "peak_abs_error_m": float(abs(e[k])), "peak_error_m": float(e[k]),
            "t_peak_error_s": float(t[sel][k]),
            "z_max_m": float(z[sel][kz]), "t_z_max_s": float(t[sel][kz]),
            "overshoot_above_target_m": float(z[sel][kz] - z_target)}


def loaded_hover(t: np.ndarray, z: np.ndarray, z_ref: np.ndarray, z_target: float,
                 t0: float, t1: float) -> dict:
    """While the payload is carried (t0 <= t < t1): the deepest altitude deficit below the
    reference and below the target, and where it occurs."""
    sel = (t >= t0 - 1e-12) & (t < t1 - 1e-12)
    e = z[sel] - z_ref[sel]
    k = int(np.argmin(e))
    return {"window_s": [float(t0), float(t1)], "min_error_to_reference_m": float(e[k]),
            "t_min_error_s": float(t[sel][k]),
            "min_z_after_climb_m": float(np.min(z[sel][t[sel] >= t0 + 0.5 * (t1 - t0)]))
            if np.any(t[sel] >= t0 + 0.5 * (t1 - t0)) else math.nan,
            "z_target_m": float(z_target)}


def hover_thrust(sc: Scenario) -> dict:
    """The vertical force balance of the scenario (model.md §4), numbers only."""
    v = sc.vehicle
    Mg = v.mass * v.gravity
    L = sc.payload_weight
    return {"M": v.mass, "g": v.gravity, "Mg_N": Mg, "L_N": L, "hover_loaded_N": Mg + L,
            "U1_max_N": sc.controller.U_max[0], "U1_min_N": sc.controller.U_min[0],
            "U_min": list(sc.controller.U_min), "U_max": list(sc.controller.U_max),
            "margin_N": sc.controller.U_max[0] - (Mg + L),
            "release_time_s": sc.payload.release_time, "omega_max": v.omega_max,
            "noise_sigma": sc.noise.sigmas()}


def z_target_at(sc: Scenario, t: float) -> float:
    return sc.setpoint_at(t).z


def next_z_change(sc: Scenario, t: float) -> float:
    """The time of the next setpoint change of z after t, or the end of the run."""
    z_now = sc.setpoint_at(t).z
    for s in sc.setpoints:
        if s.t > t + 1e-12 and s.z != z_now:
            return s.t
    return sc.simulation.duration


def noise_command_std(sc: Scenario) -> dict:
    """Standard deviation of U2..U4 that the measurement noise alone causes at hover:
    U_c = -(k/b)(e + h de) per channel (law 2a rows of eq. 8), b = (h^2/2) G_c, so the noise
    of e (sigma) and of its rate (sigma_rate) gives std = (k/b) sqrt(sigma^2 + h^2 sigma_rate^2)."""
    att = sc.controller.attitude
    I = sc.model_value("inertia")
    l = sc.model_value("arm_length")
    sig = sc.noise.sigmas()
    out = {}
    for i, name in enumerate(("U2", "U3", "U4")):
        G = l / I[i] if i < 2 else 1.0 / I[2]
        h = att.h
        b = (h * h / 2.0) * G
        k = att.Q[i] * b * b / (att.Q[i] * b * b + att.R[i])
        std = (k / b) * math.sqrt(sig[6 + i] ** 2 + (h * sig[9 + i]) ** 2)
        out[name] = {"std": std, "bound": float(sc.controller.U_max[1 + i]),
                     "std_over_bound": std / float(sc.controller.U_max[1 + i])}
    return out


def window_std(t: np.ndarray, x: np.ndarray, t0: float, t1: float) -> float:
    sel = (t >= t0 - 1e-12) & (t < t1 - 1e-12)
    return float(np.std(x[sel]))


def state_at(cols: dict, t: float) -> dict:
    """Position [m] and attitude [rad] of the first log sample at or after t."""
    k = int(np.searchsorted(cols["t"], t - 1e-9))
    k = min(k, cols["t"].size - 1)
    return {name: float(cols[name][k]) for name in ("t", "x", "y", "z", "phi", "theta", "psi",
                                                     "payload")}
