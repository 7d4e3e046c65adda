"""Every baseline (and every OSA variant) stabilises the nominal hover and the feasible
paper mission (issue 5), run as `osampc compare` runs them.

Thresholds:
- nominal hover (scenarios/bench/hover-noise-0.toml: no payload, wind or noise), 20 s:
  |position error| < 5 cm throughout (OSA's law 2b with r_z = 1e-2 starts with 91 % of the
  hover thrust until its integral builds up: a 3.4 cm dip), < 1 mm over the last 5 s (but
  for law 2a, whose steady error with r_z = 1e-2 is 3 mm).
- feasible mission (scenarios/bench/mission-feasible.toml: wind and noise of model.md §1c, 6 N
  payload dropped at 20 s, U1 <= 15 N), 40 s: finite; position error (to the filtered
  reference) below 2 m throughout (the reference leaves while the loaded vehicle is still
  on the ground; law 2a and the published SE(3) law, which have no integral, sag about 1.5 m
  under the payload); in the last 5 s within 0.5 m of the final setpoint (0, 0, 0.5).
The NMPC's full mission is in test_nmpc_baseline.py (slow, opt-in)."""

from pathlib import Path

import numpy as np
import pytest

from osampc import compare
from osampc.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
FAST = ("osa", "osa-integral", "osa-rotor", "pid", "se3", "se3-integral", "lqr")


def _pos_error(sc, a):
    ref = compare.reference(sc, a["t"])
    return np.sqrt((a["x"] - ref[:, 0]) ** 2 + (a["y"] - ref[:, 1]) ** 2 + (a["z"] - ref[:, 2]) ** 2)


def check_mission(controller):
    sc = load_scenario(ROOT / "scenarios" / "bench" / "mission-feasible.toml")
    r = compare.run_scenario(sc, controller)
    assert r.status == "ok", r.status
    a = r.arrays
    assert np.max(_pos_error(sc, a)) < 2.0
    last = a["t"] >= a["t"][-1] - 5.0
    final = np.sqrt(a["x"][last] ** 2 + a["y"][last] ** 2 + (a["z"][last] - 0.5) ** 2)
    assert np.max(final) < 0.5


@pytest.mark.parametrize("controller", FAST)
def test_nominal_hover(controller):
    sc = load_scenario(ROOT / "scenarios" / "bench" / "hover-noise-0.toml")
    r = compare.run_scenario(sc, controller)
    assert r.status == "ok", r.status
    e = _pos_error(sc, r.arrays)
    assert np.max(e) < 5e-2
    assert np.max(e[r.arrays["t"] >= 15.0]) < 1e-3 or controller == "osa"


@pytest.mark.parametrize("controller", FAST)
def test_feasible_mission(controller):
    check_mission(controller)


def test_python_loop_equals_the_c_loop_for_osa():
    """paper_plant_reference (the plant in Python) steps it exactly as the C simulator's
    scalar path does (libm's sin/cos; the vector path is held to the scalar one within
    1e-9 m by test_sim_vector_path.py)."""
    from paper_plant_reference import OsaTick, run_loop
    from osampc.simulate import simulate
    sc = load_scenario(ROOT / "scenarios" / "bench" / "payload-drop.toml")
    py = run_loop(sc, OsaTick(integral=True)).columns()
    c = simulate(compare.osa_scenario(sc, True), path="scalar").columns(0)
    for k in ("x", "z", "phi", "U1", "U3", "w1"):
        np.testing.assert_array_equal(py[k], c[k])


def test_rotor_violation_metric_agrees_with_the_rotor_speeds_of_the_commands():
    """compare's rotor_viol (from the simulator's rotor_excess column) against the rotor
    speeds the logged commands need, solved here with numpy from the mixer of eq. 3."""
    from osampc.simulate import simulate
    sc = load_scenario(ROOT / "scenarios" / "bench" / "hover-noise-paper.toml")
    cols = simulate(sc).columns(0)
    v = sc.vehicle
    a, b = v.thrust_factor, v.drag_factor
    A = np.array([[a] * 4, [0, -a, 0, a], [-a, 0, a, 0], [-b, b, -b, b]])
    w = np.linalg.solve(A, np.stack([cols[f"U{i}"] for i in range(1, 5)]))
    omega = np.sign(w) * np.sqrt(np.abs(w))
    excess = np.max(np.maximum(np.maximum(omega - v.omega_max, v.omega_min - omega), 0.0), axis=0)
    mine = np.mean(excess > 1e-6 * v.omega_max)
    m = compare.compute_metrics(sc, cols, None)
    assert 0.3 < mine < 0.9  # the paper's box, its noise: most ticks are out of the rotor range
    assert m["rotor_viol"] == pytest.approx(100 * mine, abs=100 / excess.size)
