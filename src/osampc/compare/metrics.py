"""The numbers of the benchmark: one run's metrics, and the comparisons the doc words.

Metrics (all against the same reference: the scenario's setpoints through the filters of
[controller.reference], computed here for every controller):
  rmse_x/y/z [m], rmse_psi [rad]        metrics.rmse of state - reference
  iae_z [m s], iae_xy [m s]             bench_metrics.iae of e_z and of |(e_x, e_y)|
  drop_dev [m]                          max |z - z_ref| from the release to RECOVERY_WINDOW s later
                                        (or the next setpoint change)
  recovery_s [s]                        bench_metrics.recovery_time of z to the setpoint, band 2 %
                                        of the setpoint altitude, same window; None = not recovered
  delivered_err [m]                     z - z_setpoint at the release (metrics.summarize's)
  effort_U1, effort_U234 [N^2 s]        metrics.effort: integral of U1^2, and of U2^2 + U3^2 + U4^2
  at_bound [%]                          ticks with some U_i at its box bound
  rotor_viol [%]                        metrics.rotor_limit_violations: ticks whose U needs a
                                        rotor speed outside [omega_min, omega_max]
  t_med_us, t_max_us [us]               controller compute time per tick, measured in the run
"""

from __future__ import annotations

import math

import numpy as np

from .. import bench_metrics as bm
from .. import metrics as mt
from ..controllers import OSA_FAMILY
from ..reference_filters import References

RECOVERY_WINDOW = 10.0     # s after a release
DELIVERED_M = 0.05         # |z - setpoint| at the release for "delivered" (as the scenarios')
TIE_RELATIVE = 0.05        # two values within 5 % of the larger are a tie
NEGLIGIBLE = 1e-6          # below this both values are zero for a comparison

# (key, label, unit) of table.csv / table.md, in order.
COLUMNS = (
    ("scenario", "scenario", ""), ("controller", "controller", ""), ("status", "status", ""),
    ("rmse_x", "RMSE x", "m"), ("rmse_y", "RMSE y", "m"), ("rmse_z", "RMSE z", "m"),
    ("rmse_psi", "RMSE ψ", "rad"), ("iae_xy", "IAE xy", "m s"), ("iae_z", "IAE z", "m s"),
    ("drop_dev", "max dev after drop", "m"), ("recovery_s", "recovery 2 %", "s"),
    ("delivered_err", "delivered z err", "m"), ("effort_U1", "∫U1²", "N² s"),
    ("effort_U234", "∫U2²+U3²+U4²", "N² s"), ("at_bound", "at bounds", "%"),
    ("rotor_viol", "rotor-limit viol.", "%"), ("t_med_us", "compute median", "µs"),
    ("t_max_us", "compute max", "µs"),
)
METRIC_KEYS = tuple(k for k, _, _ in COLUMNS[3:])


def reference(sc, t: np.ndarray) -> np.ndarray:
    """(n, 4): x, y, z, yaw references of the scenario (the reference filters), one per tick."""
    refs = References(sc)
    sp_t = np.array([p.t for p in sc.setpoints])
    sp_v = np.array([[p.x, p.y, p.z, p.yaw] for p in sc.setpoints])
    out = np.empty((t.size, 4))
    dt = sc.simulation.dt_control
    for k, tk in enumerate(t):
        sp = sp_v[max(0, int(np.searchsorted(sp_t, tk + 1e-12, side="right")) - 1)]
        out[k] = [f.value for f in refs.f]
        refs.step(sp, dt)
    return out


def compute_metrics(sc, cols: dict, compute_s: np.ndarray | None) -> dict:
    """The metrics of the module docstring from one run's log columns."""
    t = cols["t"]
    dt = sc.simulation.dt_control
    ref = reference(sc, t)
    e = {a: cols[a] - ref[:, k] for k, a in enumerate(("x", "y", "z"))}
    e["psi"] = np.angle(np.exp(1j * (cols["psi"] - ref[:, 3])))
    m = {f"rmse_{a}": mt.rmse(e[a]) for a in ("x", "y", "z", "psi")}
    m["iae_z"] = bm.iae(e["z"], dt)
    m["iae_xy"] = bm.iae(np.hypot(e["x"], e["y"]), dt)
    m["drop_dev"] = m["recovery_s"] = m["delivered_err"] = None
    rt = sc.payload.release_time
    if sc.payload_weight > 0 and rt is not None and rt <= t[-1] + 1e-9:
        changes = [s.t for s in sc.setpoints if s.t > rt + 1e-9]
        t1 = min([rt + RECOVERY_WINDOW] + changes)
        target = sc.setpoint_at(rt).z
        m["drop_dev"] = bm.max_deviation_after(t, e["z"], rt, t1)
        m["recovery_s"] = bm.recovery_time(t, cols["z"], target, rt, t1, 0.02 * abs(target))
        k = min(int(np.searchsorted(t, rt - 1e-9)), t.size - 1)
        m["delivered_err"] = float(cols["z"][k] - target)
    U = np.stack([cols[f"U{i}"] for i in range(1, 5)], axis=1)
    m["effort_U1"] = mt.effort(U[:, 0], dt)
    m["effort_U234"] = mt.effort(U[:, 1:], dt)
    m["at_bound"] = 100.0 * bm.fraction_any_at_bound(U, sc.controller.U_min, sc.controller.U_max)
    m["rotor_viol"] = 100.0 * float(np.mean(mt.rotor_limit_violations(
        cols["rotor_excess"], sc.vehicle.omega_max)))
    if compute_s is not None and compute_s.size:
        m["t_med_us"] = float(np.median(compute_s) * 1e6)
        m["t_max_us"] = float(np.max(compute_s) * 1e6)
    else:
        m["t_med_us"] = m["t_max_us"] = None
    return m


# --- comparisons ----------------------------------------------------------------------

def compared(a: float, b: float) -> str:
    """"lower", "higher" or "tie" for a against b (TIE_RELATIVE, NEGLIGIBLE)."""
    if max(abs(a), abs(b)) < NEGLIGIBLE or abs(a - b) <= TIE_RELATIVE * max(abs(a), abs(b)):
        return "tie"
    return "lower" if a < b else "higher"


# headline metrics of the verdicts: (key, words); lower is better for each
VERDICT_METRICS = (
    ("rmse_z", "altitude RMSE"), ("rmse_xy", "position RMSE (x, y)"),
    ("drop_dev", "deviation after the drop"), ("recovery_s", "recovery after the drop"),
    ("delivered_err", "altitude error at delivery"), ("rotor_viol", "rotor-limit violations"),
    ("t_med_us", "median compute time"),
)


def headline(row: dict, key: str) -> float | None:
    """A row's value of a headline metric: |value|, and rmse_xy = hypot(rmse_x, rmse_y)."""
    if key == "rmse_xy":
        if row["rmse_x"] is None or row["rmse_y"] is None:
            return None
        return math.hypot(row["rmse_x"], row["rmse_y"])
    v = row[key]
    return None if v is None else abs(v)


def delivered(row: dict) -> bool:
    return row["delivered_err"] is not None and abs(row["delivered_err"]) <= DELIVERED_M


def verdicts(rows: list[dict]) -> list[dict]:
    """Per scenario and headline metric: the best OSA variant against the best baseline.

    [{"scenario", "items": [{"metric", "words", "osa", "osa_value", "base", "base_value",
    "outcome"}]}], outcome = compared(osa_value, base_value): "lower" = OSA better. The drop's
    deviation and recovery count only for the controllers that delivered (DELIVERED_M)."""
    out = []
    for s in dict.fromkeys(r["scenario"] for r in rows):
        ok = [r for r in rows if r["scenario"] == s and r["status"] == "ok"]
        osa = [r for r in ok if r["controller"] in OSA_FAMILY]
        base = [r for r in ok if r["controller"] not in OSA_FAMILY]
        if not osa or not base:
            continue
        items = []
        for key, words in VERDICT_METRICS:
            def usable(r):
                if headline(r, key) is None:
                    return False
                return key not in ("drop_dev", "recovery_s") or delivered(r)
            o = [(headline(r, key), r["controller"]) for r in osa if usable(r)]
            b = [(headline(r, key), r["controller"]) for r in base if usable(r)]
            if not o or not b:
                continue
            (ov, oc), (bv, bc) = min(o), min(b)
            items.append({"metric": key, "words": words, "osa": oc, "osa_value": ov,
                          "base": bc, "base_value": bv, "outcome": compared(ov, bv)})
        out.append({"scenario": s, "items": items})
    return out


def value(rows: list[dict], scenario: str, controller: str, key: str) -> float | None:
    for r in rows:
        if r["scenario"] == scenario and r["controller"] == controller and r["status"] == "ok":
            return headline(r, key)
    return None


def ratios(rows: list[dict], a: str, b: str, key: str, scenarios=None) -> list[float]:
    """value(a) / value(b) of headline metric key, per scenario where both exist (and b > 0)."""
    out = []
    for s in scenarios if scenarios is not None else dict.fromkeys(r["scenario"] for r in rows):
        va, vb = value(rows, s, a, key), value(rows, s, b, key)
        if va is not None and vb is not None and vb > NEGLIGIBLE:
            out.append(va / vb)
    return out


def relation(rs: list[float]) -> str:
    """Of ratios a/b: "lower" (some below 1 beyond a tie, none above), "higher" (the
    reverse), "tie" (all within TIE_RELATIVE of 1), "mixed", or "none" (no ratio)."""
    if not rs:
        return "none"
    lower = any(r < 1 - TIE_RELATIVE for r in rs)
    higher = any(r > 1 + TIE_RELATIVE for r in rs)
    if lower and higher:
        return "mixed"
    return "lower" if lower else "higher" if higher else "tie"


def comparison(rows, a: str, b: str, key: str, scenarios=None) -> dict:
    """a against b on headline metric key: the ratios a/b, their relation, and how many
    scenarios a is lower / higher in."""
    rs = ratios(rows, a, b, key, scenarios)
    return {"a": a, "b": b, "key": key, "ratios": rs, "relation": relation(rs),
            "n": len(rs), "n_lower": sum(r < 1 - TIE_RELATIVE for r in rs),
            "n_higher": sum(r > 1 + TIE_RELATIVE for r in rs)}


def findings(rows: list[dict], period_s: float) -> dict:
    """The numbers the prose of docs/benchmarks.md states (templates/benchmarks.md.j2)."""
    ok = [r for r in rows if r["status"] == "ok"]
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    names = list(dict.fromkeys(r["controller"] for r in rows))
    drop = [s for s in scenarios if any(r["scenario"] == s and r["delivered_err"] is not None
                                        for r in ok)]

    def rows_of(c, among=None):
        return [r for r in ok if r["controller"] == c and (among is None or r["scenario"] in among)]

    # delivery: who delivers in every drop scenario, who in none
    never = [c for c in names if rows_of(c, drop) and not any(delivered(r) for r in rows_of(c, drop))]
    always = [c for c in names if rows_of(c, drop) and all(delivered(r) for r in rows_of(c, drop))]
    delivery = {
        "scenarios": drop, "never": never, "always": always,
        "never_err": [r["delivered_err"] for c in never for r in rows_of(c, drop)],
        "always_max_abs": max((abs(r["delivered_err"]) for c in always for r in rows_of(c, drop)),
                              default=None),
    }
    # OSA with integral action against the classic cascades, where both deliver
    cascades = []
    for b in ("pid", "se3-integral"):
        both = [s for s in drop if any(delivered(r) for r in rows_of("osa-integral", [s]))
                and any(delivered(r) for r in rows_of(b, [s]))]
        cascades.append({"base": b, "scenarios": both,
                         "rmse_z": comparison(ok, "osa-integral", b, "rmse_z", both),
                         "drop_dev": comparison(ok, "osa-integral", b, "drop_dev", both),
                         "recovery_s": comparison(ok, "osa-integral", b, "recovery_s", both)})
    pid_xy = [s for s in scenarios
              if comparison(ok, "pid", "osa-integral", "rmse_xy", [s])["n_lower"]]
    pid_z = [s for s in scenarios
             if comparison(ok, "pid", "osa-integral", "rmse_z", [s])["n_lower"]]
    # the LQR tuned to the same poles
    lqr = {k: comparison(ok, "lqr", "osa-integral", k) for k in ("rmse_z", "drop_dev", "recovery_s")}
    # rotor limits
    viol = {c: max(r["rotor_viol"] for r in rows_of(c)) for c in names
            if rows_of(c) and all(r["rotor_viol"] is not None for r in rows_of(c))}
    violating = [c for c in names if viol.get(c, 0) > 0]
    clean = [c for c in names if c in viol and viol[c] == 0]
    noisy = [s for s in scenarios if any(r["rotor_viol"] > 0 for r in rows_of("osa-integral", [s]))]
    rotor = {"violating": violating, "max": viol, "clean": clean, "scenarios": noisy,
             "max_share": max((r["rotor_viol"] for c in violating for r in rows_of(c, noisy)),
                              default=None),
             "min_share": min((r["rotor_viol"] for c in violating for r in rows_of(c, noisy)
                               if r["rotor_viol"] > 0), default=None),
             "osa_rotor_z": comparison(ok, "osa-rotor", "osa-integral", "rmse_z", noisy),
             "nmpc_xy": comparison(ok, "nmpc", "lqr", "rmse_xy", noisy)}
    # cost: median compute time per tick, and the worst tick against the control period
    med = {c: [r["t_med_us"] for r in rows_of(c) if r["t_med_us"] is not None] for c in names}
    to_osa = {c: comparison(ok, c, "osa", "t_med_us") for c in names if c != "osa"}
    cheapest = min((c for c in names if med[c]), key=lambda c: float(np.median(med[c])),
                   default=None)
    worst = {c: max((r["t_max_us"] for r in rows_of(c) if r["t_max_us"] is not None), default=None)
             for c in names}
    cost = {"median_us": med, "to_osa": to_osa, "cheapest": cheapest, "worst_us": worst,
            "period_us": period_s * 1e6,
            "over_period": [c for c in names if worst[c] is not None and worst[c] > period_s * 1e6]}
    return {"delivery": delivery, "cascades": cascades, "pid_xy": pid_xy, "pid_z": pid_z,
            "lqr": lqr, "rotor": rotor, "cost": cost}
