"""Summary metrics of a run (issue 2, summary.json). Pure numpy; every
function takes plain arrays so that it can be tested on synthetic signals.

Conventions:
- Tracking errors are against the filtered reference the controller tracks
  (x - x_ref, ..., psi - psi_ref), one sample per controller tick.
- The command U is held over each tick (zero-order hold), so
  integral U_i^2 dt = sum_k U_i[k]^2 * dt_control exactly.
- "At a bound": within 1e-9 * max(1, |bound|) of U_min_i or U_max_i.
- Rolled over (rolled_over_at): the first tick whose attitude points the thrust axis below
  the horizon, cos(phi) cos(theta) < 0 (a tilt beyond 90 degrees): the vehicle is lost,
  whatever its other metrics say. The C run metrics (run_metrics.h) count the same.
- A rotor-limit violation (rotor_limit_violations): a tick whose command needs some rotor
  speed more than ROTOR_LIMIT_TOLERANCE * omega_max outside [omega_min, omega_max] of the
  true vehicle; the distance is the simulator's log column rotor_excess [rad/s]. The one
  definition for `osampc run`, `osampc compare` and the reproduction (docs/decisions.md).
"""

from __future__ import annotations

import math

import numpy as np

from . import _native as nat

AXES = ("x", "y", "z", "phi", "theta", "psi")

# Relative to omega_max. The C core counts a rotor command within 1e-6 omega_max^2 of the
# box as inside (osa.c, rotor check), 5e-7 omega_max in speed; the rotor QP's solutions land
# on the bound up to ~1.4e-8 omega_max of round-off (4.7e-6 rad/s at most in the benchmark).
ROTOR_LIMIT_TOLERANCE = 1e-6


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi], each unchanged where it is already there (the arithmetic
    of osa_wrap_angle, core/include/osampc/angle.h)."""
    a = np.array(a, dtype=np.float64)
    out = (a > math.pi) | (a <= -math.pi)
    if np.any(out):
        w = np.fmod(a[out] + math.pi, 2.0 * math.pi)
        w = np.where(w <= 0.0, w + 2.0 * math.pi, w)
        a[out] = w - math.pi
    return a


def rmse(err: np.ndarray) -> float:
    err = np.asarray(err, dtype=np.float64)
    return float(np.sqrt(np.mean(err * err))) if err.size else math.nan


def max_abs(err: np.ndarray) -> float:
    err = np.asarray(err, dtype=np.float64)
    return float(np.max(np.abs(err))) if err.size else math.nan


def effort(U: np.ndarray, dt: float) -> float:
    """integral of U^2 dt for a zero-order-held command sampled once per tick."""
    U = np.asarray(U, dtype=np.float64)
    return float(np.sum(U * U) * dt)


def fraction_at_bound(U: np.ndarray, lo: float, hi: float) -> float:
    U = np.asarray(U, dtype=np.float64)
    if not U.size:
        return math.nan
    at_lo = U <= lo + 1e-9 * max(1.0, abs(lo))
    at_hi = U >= hi - 1e-9 * max(1.0, abs(hi))
    return float(np.mean(at_lo | at_hi))


def rotor_limit_violations(rotor_excess: np.ndarray, omega_max: float) -> np.ndarray:
    """Per tick: True where the command needs a rotor speed outside the rotor range by more
    than ROTOR_LIMIT_TOLERANCE * omega_max (rotor_excess: the log column, rad/s)."""
    return np.asarray(rotor_excess, dtype=np.float64) > ROTOR_LIMIT_TOLERANCE * omega_max


def settling_time(t: np.ndarray, y: np.ndarray, target: float, start_value: float,
                  t_start: float, t_end: float = math.inf, band: float = 0.02) -> float | None:
    """2 % settling time of y after a step of its setpoint at t_start.

    Definition: the step is delta = target - start_value. Over the samples with
    t_start <= t < t_end (t_end = the next change of this setpoint, or the end
    of the run), the settling time is t_s - t_start, where t_s is the earliest
    sample time from which every later sample of the interval satisfies
    |y - target| <= band * |delta|. None if the last sample of the interval is
    outside the band (not settled) or delta = 0 (no step to settle from).
    The band is around the setpoint (the target), not the filtered reference,
    so the reference filter's own rise time is part of it.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    delta = target - start_value
    if delta == 0:
        return None
    sel = (t >= t_start - 1e-12) & (t < t_end - 1e-12)
    ts, ys = t[sel], y[sel]
    if not ts.size:
        return None
    inside = np.abs(ys - target) <= band * abs(delta)
    if not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    first = 0 if not outside.size else int(outside[-1]) + 1
    return float(ts[first] - t_start)


def z_legs(setpoints: list[tuple[float, float]], z0: float) -> list[tuple[float, float, float]]:
    """Legs of the z setpoint: (t_start, start_value, target) at each change of z.

    setpoints: (t, z) in time order; z0 the initial altitude."""
    legs = []
    previous = z0
    for t, z in setpoints:
        if z != previous:
            legs.append((t, previous, z))
            previous = z
    return legs


def z_settling(t, z, setpoints, z0, duration) -> list[dict]:
    """Per-leg 2 % settling time of z (see settling_time for the definition)."""
    legs = z_legs(setpoints, z0)
    out = []
    for k, (t0, start, target) in enumerate(legs):
        t_end = legs[k + 1][0] if k + 1 < len(legs) else math.inf
        ts = settling_time(t, z, target, start, t0, t_end)
        out.append({"t_start": t0, "from": start, "to": target,
                    "settling_time_s": ts, "settled": ts is not None})
    return out


def rolled_over_at(cols: dict[str, np.ndarray]) -> float | None:
    """The time of the first tick with cos(phi) cos(theta) < 0 (see the module docstring),
    None if the vehicle never rolled over."""
    # exactly one of roll and pitch, wrapped to (-pi, pi], beyond 90 degrees: the arithmetic
    # of run_metrics.c (without the cosines), the same ticks bit for bit
    over_phi = np.abs(wrap_angle(cols["phi"])) > math.pi / 2
    over_theta = np.abs(wrap_angle(cols["theta"])) > math.pi / 2
    down = np.flatnonzero(over_phi != over_theta)
    return float(cols["t"][down[0]]) if down.size else None


def _finite_or_none(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def summarize(cols: dict[str, np.ndarray], sc, feasibility: dict | None = None) -> dict:
    """summary.json's metrics from the log columns of one vehicle and its scenario."""
    t = cols["t"]
    dt = sc.simulation.dt_control
    out: dict = {"n_ticks": int(t.size), "duration_s": float(sc.simulation.duration)}

    errors = {}
    for axis in AXES:
        e = cols[axis] - cols[f"{axis}_ref"]
        if axis == "psi":
            e = wrap_angle(e)   # the yaw reference may leave (-pi, pi] (model.md §2d)
        errors[axis] = {"rmse": rmse(e), "max_abs": max_abs(e)}
    out["tracking_error"] = errors

    releases = []
    rt = sc.payload.release_time
    if sc.payload_weight > 0 and rt is not None and rt <= t[-1] + 1e-9:
        k = int(np.searchsorted(t, rt - 1e-9))
        k = min(k, t.size - 1)
        target = sc.setpoint_at(rt).z
        err_target = float(cols["z"][k] - target)
        releases.append({
            "time_s": float(rt),
            "sample_time_s": float(t[k]),
            "z": float(cols["z"][k]),
            "z_target": float(target),
            "z_ref": float(cols["z_ref"][k]),
            "error_to_target_m": err_target,
            "error_to_reference_m": float(cols["z"][k] - cols["z_ref"][k]),
            "tolerance_m": sc.payload.delivery_tolerance,
            "delivered": abs(err_target) <= sc.payload.delivery_tolerance,
        })
    out["payload_releases"] = releases

    legs = z_settling(t, cols["z"], [(s.t, s.z) for s in sc.setpoints],
                      sc.vehicle.initial_position[2], sc.simulation.duration)
    out["z_settling_legs"] = legs
    out["z_settling_time_s"] = legs[-1]["settling_time_s"] if legs else None
    out["z_settling_definition"] = (
        "per leg of the z setpoint: time from the setpoint change until z stays within "
        "2 % of the step around the new setpoint until the next change; "
        "z_settling_time_s is that of the last leg; null = not settled")

    U_min, U_max = sc.controller.U_min, sc.controller.U_max
    out["control_effort"] = {f"U{i + 1}": effort(cols[f"U{i + 1}"], dt) for i in range(4)}
    out["fraction_at_bound"] = {f"U{i + 1}": fraction_at_bound(cols[f"U{i + 1}"], U_min[i], U_max[i])
                                for i in range(4)}
    status = cols["status"].astype(np.int64)
    # osa.h status bits SAT_U1..U4 (consecutive): U held by a constraint (box or rotor).
    sat = [nat.STATUS_BITS[f"SAT_U{i + 1}"] for i in range(4)]
    out["fraction_constrained"] = {f"U{i + 1}": float(np.mean(status & sat[i] != 0))
                                   for i in range(4)}
    # Against the true vehicle, from the simulator's rotor_excess column, so that
    # every controller is counted alike.
    tolerance = ROTOR_LIMIT_TOLERANCE * sc.vehicle.omega_max
    infeasible = rotor_limit_violations(cols["rotor_excess"], sc.vehicle.omega_max)
    out["rotor_limit_violations"] = {
        "ticks": int(np.count_nonzero(infeasible)),
        "fraction": float(np.mean(infeasible)),
        "max_excess_rad_s": float(np.max(cols["rotor_excess"])),
        "tolerance_rad_s": tolerance,
        "definition": "controller ticks whose command needs some rotor speed more than "
                      "tolerance_rad_s outside [omega_min, omega_max] of the true vehicle "
                      "(the rotors, or the ESC, cannot give it)",
    }
    w = np.stack([cols[f"w{i + 1}"] for i in range(4)])
    out["rotor_speed"] = {"min": float(w.min()), "max": float(w.max()),
                          "per_rotor_min": [float(x) for x in w.min(axis=1)],
                          "per_rotor_max": [float(x) for x in w.max(axis=1)]}
    out["min_altitude_m"] = float(cols["z"].min())
    out["rolled_over_at_s"] = rolled_over_at(cols)
    out["final_position"] = [float(cols[a][-1]) for a in ("x", "y", "z")]
    if feasibility is not None:
        out["feasibility"] = feasibility
    return out


def json_safe(obj):
    """NaN/Inf -> None, recursively, so that summary.json is strict JSON."""
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, float):
        return _finite_or_none(obj)
    if isinstance(obj, (np.floating,)):
        return _finite_or_none(float(obj))
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj
