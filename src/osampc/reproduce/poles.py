"""Closed-loop poles of the reproduction: the design of model.md §2a–2c against the simulated loop.

For the paper's controller (the [controller] of a paper scenario, model.md §3) and each channel:
  - model.md's R = 0 poles: -(1 ± j)/h (law 2a), the roots of
    (h³/6)s³ + (h²/2)s² + h s + 1 (law 2b, r_z -> 0), -(1 ± j)/h_p (position);
  - the poles the law implies with the paper's R: each law is the R = 0 law scaled by
    k = q b²/(q b² + r), b = (h²/2) G (2a), b = h³/(6 M) (2b); the position law closed around
    the attitude loop gives s⁴ + β s³ + α s² + g α κ h_p s + g α κ (α = 2k/h², β = 2k/h,
    κ = q_p b_p/(q_p b_p² + r_p), b_p = (h_p²/2) g: F/M = g at hover);
  - the poles of the simulated loop (osampc.linearise) at each controller rate of RATES_HZ,
    and their relative difference to the law's.
runner.py writes the result to OUT/poles.json; report.py reads it from there.
"""

from __future__ import annotations

import time

import numpy as np

from ..linearise import hover_scenario, linearise, relative_difference
from ..scenario import Scenario, parse_scenario

RATES_HZ = (100.0, 1000.0)   # the paper's rate, and one where sampling hardly matters
SETTLE_S = 30.0              # settle the loop (the integral e_z0) before linearising
EPS = 1e-6                   # central-difference step


def second_order(h: float, k: float = 1.0) -> np.ndarray:
    """e'' = -k (2/h²) e - k (2/h) e': -(1 ± j)/h for k = 1 (model.md §2a)."""
    return np.roots([1.0, 2.0 * k / h, 2.0 * k / h**2])


def integral_law(h: float, k: float = 1.0) -> np.ndarray:
    """Law 2b: s³ + (3k/h) s² + (6k/h²) s + 6k/h³; k = 1 is (h³/6)s³ + (h²/2)s² + h s + 1."""
    return np.roots([1.0, 3.0 * k / h, 6.0 * k / h**2, 6.0 * k / h**3])


def cascade(h: float, k: float, hp: float, kappa: float, g: float) -> np.ndarray:
    """x'' = g θ, θ'' = -α(θ - θ_ref) - β θ', θ_ref = -κ(e_x + h_p e_x')."""
    a, b = 2.0 * k / h**2, 2.0 * k / h
    return np.roots([1.0, b, a, g * a * kappa * hp, g * a * kappa])


def gain_k(q: float, r: float, b: float) -> float:
    return q * b * b / (q * b * b + r)


def _pairs(p) -> list[list[float]]:
    return [[float(z.real), float(z.imag)] for z in np.sort_complex(np.asarray(p, dtype=complex))]


def design(sc: Scenario) -> list[dict]:
    """The channels, their states in the linearisation and their design poles."""
    c = sc.controller
    att, alt, pos = c.attitude, c.altitude, c.position
    I = sc.model_value("inertia")
    l = sc.model_value("arm_length")
    M = sc.model_value("mass")
    g = sc.model_value("gravity")
    out = []
    for i, (key, name, states, G) in enumerate((
            ("roll", "roll φ", ["phi", "phi_dot"], l / I[0]),
            ("pitch", "pitch θ", ["theta", "theta_dot"], l / I[1]),
            ("yaw", "yaw ψ", ["psi", "psi_dot"], 1.0 / I[2]))):
        b = att.h**2 / 2.0 * G
        k = gain_k(att.Q[i], att.R[i], b)
        out.append({"key": key, "name": name, "law": "2a", "integral": True, "states": states,
                    "h": att.h, "q": att.Q[i], "r": att.R[i], "b": b, "k": k,
                    "spec_R0": second_order(att.h), "law_poles": second_order(att.h, k)})
    b = alt.h**3 / (6.0 * M)
    k = gain_k(alt.q, alt.r, b)
    out.append({"key": "altitude_2b", "name": "altitude, law 2b (integral)", "law": "2b",
                "integral": True, "states": ["z", "vz", "e_z0"], "h": alt.h, "q": alt.q,
                "r": alt.r, "b": b, "k": k, "spec_R0": integral_law(alt.h),
                "law_poles": integral_law(alt.h, k)})
    b = alt.h**2 / 2.0 / M
    k = gain_k(alt.q, alt.r, b)
    out.append({"key": "altitude_2a", "name": "altitude, law 2a", "law": "2a",
                "integral": False, "states": ["z", "vz"], "h": alt.h, "q": alt.q, "r": alt.r,
                "b": b, "k": k, "spec_R0": second_order(alt.h),
                "law_poles": second_order(alt.h, k)})
    pitch = out[1]
    bp = pos.h**2 / 2.0 * g
    kappa = pos.Q[0] * bp / (pos.Q[0] * bp * bp + pos.R[0])
    out.append({"key": "position_x", "name": "position x–θ (cascade)", "law": "2c",
                "integral": True, "states": ["x", "vx", "theta", "theta_dot"], "h": pos.h,
                "q": pos.Q[0], "r": pos.R[0], "b": bp, "kappa": kappa, "k": pitch["k"],
                "h_attitude": att.h, "spec_R0": second_order(pos.h),
                "law_poles": cascade(att.h, pitch["k"], pos.h, kappa, g)})
    return out


def _with_integral(sc: Scenario, on: bool) -> Scenario:
    d = sc.model_dump()
    d["controller"]["altitude"]["integral"] = on
    return parse_scenario(d, f"{sc.name or 'scenario'} (altitude integral {on})")


def closed_loop_poles(sc: Scenario, source: str = "") -> dict:
    """Everything OUT/poles.json holds (JSON-ready; complex poles as [re, im])."""
    start = time.perf_counter()
    channels = design(sc)
    sims = {}
    for hz in RATES_HZ:
        dt = 1.0 / hz
        for integral in (True, False):
            hov = hover_scenario(_with_integral(sc, integral), dt, SETTLE_S)
            sims[hz, integral] = linearise(hov, settle_ticks=round(SETTLE_S / dt), eps=EPS)
    by = {ch["key"]: ch for ch in channels}
    slow = min(by["position_x"]["law_poles"], key=abs)
    att_keys = ("roll", "pitch", "yaw")
    rows = []
    for ch in channels:
        sim = []
        for hz in RATES_HZ:
            lin = sims[hz, ch["integral"]]
            p = lin.poles(ch["states"])
            sim.append({"rate_hz": hz, "dt_s": lin.dt, "poles": _pairs(p),
                        "rel_diff_to_law": relative_difference(p, ch["law_poles"]),
                        "rel_diff_to_spec_R0": relative_difference(p, ch["spec_R0"])})
        row = {k: v for k, v in ch.items() if k not in ("spec_R0", "law_poles")}
        row.update(spec_R0=_pairs(ch["spec_R0"]), law_poles=_pairs(ch["law_poles"]),
                   law_rel_diff_to_spec_R0=relative_difference(ch["law_poles"], ch["spec_R0"]),
                   simulated=sim)
        rows.append(row)
    by = {r["key"]: r for r in rows}
    summary = {
        "attitude_rel_diff_by_rate": [
            {"rate_hz": hz, "max_rel_diff_to_law": max(by[k]["simulated"][i]["rel_diff_to_law"]
                                                       for k in att_keys)}
            for i, hz in enumerate(RATES_HZ)],
        "position_slow_pair": [float(slow.real), float(abs(slow.imag))],
        "position_pair_offset_to_spec_R0": by["position_x"]["law_rel_diff_to_spec_R0"],
        # |attitude poles| / |position poles| of the R = 0 design: h_p / h
        "time_scale_ratio": float(np.min(np.abs(second_order(sc.controller.attitude.h)))
                                  / np.min(np.abs(second_order(sc.controller.position.h)))),
    }
    return {"scenario": source or (sc.name or ""), "hover_position": list(
                (sc.setpoints[0].x, sc.setpoints[0].y, sc.setpoints[0].z)),
            "rates_hz": list(RATES_HZ), "settle_s": SETTLE_S, "eps": EPS,
            "states": list(sims[RATES_HZ[0], True].names),
            "channels": rows, "summary": summary, "wall_time_s": time.perf_counter() - start}
