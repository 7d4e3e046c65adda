"""NMPC baseline (issue 5), short flights to keep the suite fast.

- nominal hover, 2 s: |position error| < 5 mm;
- feasible paper mission, first 4 s (take-off towards (-1, -1, 4) in the wind gust of
  model.md §1c with the 6 N payload and the paper's noise): position error below 2 m (the
  reference leaves while the loaded vehicle is still on the ground; about 1.6 m at 2 s), and
  back below 0.6 m by 4 s;
- the whole feasible mission (40 s of flight, 30 to 90 s of wall time), thresholds as
  test_compare_baselines.py's;
- rotor limits: in every tick of a 3 s take-off that drives the rotors to their limit
  (thrust-saturating scenario) the command's w = omega^2 (inverse mixer of the true
  vehicle) lies in [0, omega_max^2], and it does reach omega_max^2."""

from pathlib import Path

import numpy as np
import pytest

from osampc import bench_metrics as bm
from osampc import compare
from osampc.params import osa_sim_vehicle
from osampc.scenario import load_scenario

import casadi  # noqa: F401  (a test dependency: pyproject [test]; fail loudly if missing)

ROOT = Path(__file__).resolve().parents[2]


def _short(name, duration):
    sc = load_scenario(ROOT / "scenarios" / "bench" / f"{name}.toml")
    sim = sc.simulation.model_copy(update={"duration": duration})
    return sc.model_copy(update={"simulation": sim})


def _pos_error(sc, a):
    ref = compare.reference(sc, a["t"])
    return np.sqrt((a["x"] - ref[:, 0]) ** 2 + (a["y"] - ref[:, 1]) ** 2 + (a["z"] - ref[:, 2]) ** 2)


def test_nmpc_holds_the_nominal_hover():
    sc = _short("hover-noise-0", 2.0)
    r = compare.run_scenario(sc, "nmpc")
    assert r.status == "ok", r.status
    assert np.max(_pos_error(sc, r.arrays)) < 5e-3


def test_nmpc_starts_the_feasible_mission():
    sc = _short("mission-feasible", 4.0)
    r = compare.run_scenario(sc, "nmpc")
    assert r.status == "ok", r.status
    e = _pos_error(sc, r.arrays)
    assert np.max(e) < 2.0
    assert e[-1] < 0.6


def test_nmpc_flies_the_whole_feasible_mission():
    from test_compare_baselines import check_mission
    check_mission("nmpc")


def test_nmpc_respects_the_rotor_limits_in_every_step():
    sc = _short("thrust-saturating", 3.0)
    r = compare.run_scenario(sc, "nmpc")
    assert r.status == "ok", r.status
    a, v = r.arrays, sc.vehicle
    U = np.stack([a[f"U{i}"] for i in range(1, 5)], axis=1)
    w = bm.inverse_mixer(U, osa_sim_vehicle(sc))
    hi = v.omega_max ** 2
    assert np.all(w >= -1e-6 * hi)
    assert np.all(w <= hi * (1 + 1e-6))
    assert np.max(w) > 0.99 * hi            # the limit is reached, so the test means something
    assert r.metrics["rotor_viol"] == 0.0
