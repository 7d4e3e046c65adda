"""LQR baseline in the simulator (issue 5): it stabilises the nominal hover and the
feasible paper mission.

Thresholds: nominal hover (no disturbance): |position error| < 1 mm throughout.
Feasible mission (wind, noise, 6 N payload dropped at 20 s): position error below 1 m
throughout, RMSE z < 0.15 m, delivered altitude error below 0.1 m, and the last 5 s
within 0.3 m of the final setpoint (0, 0, 0.5)."""

from pathlib import Path

import numpy as np

from osampc import compare
from osampc.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def _run(name, controller="lqr"):
    sc = load_scenario(ROOT / "scenarios" / "bench" / f"{name}.toml")
    return sc, compare.run_scenario(sc, controller)


def _pos_error(sc, a):
    ref = compare.reference(sc, a["t"])
    return np.sqrt((a["x"] - ref[:, 0]) ** 2 + (a["y"] - ref[:, 1]) ** 2 + (a["z"] - ref[:, 2]) ** 2)


def test_lqr_holds_the_nominal_hover():
    sc, r = _run("hover-noise-0")
    assert r.status == "ok"
    assert np.max(_pos_error(sc, r.arrays)) < 1e-3


def test_lqr_flies_the_feasible_mission():
    sc, r = _run("mission-feasible")
    assert r.status == "ok", r.status
    a = r.arrays
    assert np.max(_pos_error(sc, a)) < 1.0
    assert r.metrics["rmse_z"] < 0.15
    assert abs(r.metrics["delivered_err"]) < 0.1
    last = a["t"] >= a["t"][-1] - 5.0
    final = np.sqrt(a["x"][last] ** 2 + a["y"][last] ** 2 + (a["z"][last] - 0.5) ** 2)
    assert np.max(final) < 0.3
