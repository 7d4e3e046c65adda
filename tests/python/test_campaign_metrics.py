"""The per-run metrics accumulated in C (run_metrics.h) equal metrics.summarize and
compare's metric functions (bench_metrics) applied to the full log of the same run.

The log comes from a single-vehicle simulate(sc, seed=S); the C metrics from a
batch of vehicles in which one is reseeded with S (Simulator.seed_vehicle) and
the others fly other seeds and other payloads: so this also shows that a
vehicle's run does not depend on its place in the batch."""

import math
from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc import bench_metrics as bm
from osampc.compare.metrics import RECOVERY_WINDOW
from osampc.campaign import chunks
from osampc.campaign.controllers import controller_for
from osampc.metrics import summarize
from osampc.params import osa_sim_vehicle
from osampc.scenario import load_scenario
from osampc.simulate import Simulator, simulate

ROOT = Path(__file__).resolve().parents[2]
CASES = [
    ("scenarios/bench/payload-drop.toml", "osa-integral"),
    ("scenarios/bench/payload-drop.toml", "pid"),
    ("scenarios/bench/thrust-saturating.toml", "osa-rotor"),
    ("scenarios/bench/turbulence.toml", "lqr"),
    ("scenarios/bench/gust.toml", "se3"),
    ("scenarios/paper-mission-feasible.toml", "osa"),
    ("landing", "osa-integral"),
    ("overturning", "lqr"),   # rolls over in the 6 m step
]
SEED = 987654321


def load_case(path):
    """A shipped scenario; "landing": payload-drop, 40 s, with a last setpoint 0.5 m below
    the ground from t = 18 s (the vehicle sets down after the drop: ground after take-off);
    "overturning": heavy-lateral-box with a tilt limit of 1.55 rad, where the LQR's roll
    passes 90 degrees."""
    if path == "overturning":
        sc = load_scenario(ROOT / "scenarios/heavy-lateral-box.toml")
        pos = sc.controller.position.model_copy(update={"max_tilt": 1.55})
        return sc.model_copy(update={"controller": sc.controller.model_copy(update={"position": pos})})
    if path != "landing":
        return load_scenario(ROOT / path)
    sc = load_scenario(ROOT / "scenarios/bench/payload-drop.toml")
    land = sc.setpoints[0].model_copy(update={"t": 18.0, "z": -0.5})
    sim = sc.simulation.model_copy(update={"duration": 40.0})
    return sc.model_copy(update={"setpoints": [*sc.setpoints, land], "simulation": sim})


def expected(sc, cols) -> dict:
    """Every metric from the log, by the Python definitions."""
    s = summarize(cols, sc)
    out = {}
    for axis, e in s["tracking_error"].items():
        out[f"rmse_{axis}"] = e["rmse"]
        out[f"max_{axis}"] = e["max_abs"]
    t, z = cols["t"], cols["z"]
    out["release_error"] = out["drop_dev"] = out["recovery_s"] = math.nan
    if s["payload_releases"]:
        rel = s["payload_releases"][0]
        out["release_error"] = rel["error_to_target_m"]
        rt = sc.payload.release_time      # the window as compare.compute_metrics sets it
        changes = [p.t for p in sc.setpoints if p.t > rt + 1e-9]
        t1 = min([rt + RECOVERY_WINDOW] + changes)
        out["drop_dev"] = bm.max_deviation_after(t, z - cols["z_ref"], rt, t1)
        rec = bm.recovery_time(t, z, rel["z_target"], rt, t1, 0.02 * abs(rel["z_target"]))
        out["recovery_s"] = math.nan if rec is None else rec
    for i in range(1, 5):
        out[f"effort_U{i}"] = s["control_effort"][f"U{i}"]
        out[f"at_bound_U{i}"] = s["fraction_at_bound"][f"U{i}"]
    U = np.stack([cols[f"U{i}"] for i in range(1, 5)], axis=1)
    out["at_bound_any"] = bm.fraction_any_at_bound(U, sc.controller.U_min, sc.controller.U_max)
    excess = cols["rotor_excess"]
    out["rotor_viol"] = float(np.mean(excess > chunks.ROTOR_TOLERANCE * sc.vehicle.omega_max))
    out["max_rotor_excess"] = s["rotor_limit_violations"]["max_excess_rad_s"]
    out["min_altitude"] = s["min_altitude_m"]
    ground = z <= 0
    out["ground_ticks"] = float(np.count_nonzero(ground))
    up = np.flatnonzero(z > chunks.TAKEOFF_HEIGHT)
    out["ground_after_takeoff"] = float(np.count_nonzero(ground[up[0]:])) if up.size else 0.0
    err = np.stack([cols[a] - cols[f"{a}_ref"] for a in ("x", "y", "z")])
    out["max_pos_err"] = float(np.max(np.sqrt(np.sum(err * err, axis=0))))
    out["non_finite"] = 0.0
    rolled = s["rolled_over_at_s"]
    out["rolled_over_at"] = math.nan if rolled is None else rolled
    out["ticks"] = float(t.size)
    return out


@pytest.mark.parametrize("path,controller", CASES)
def test_c_metrics_equal_the_log_metrics(path, controller):
    base = load_case(path)
    sc, ctl = controller_for(controller, base)
    cols = simulate(sc, 1, SEED, controller=ctl, timed=False).columns(0)
    want = expected(sc, cols)

    # a batch of 3: our run in the middle, neighbours with other seeds and payloads
    heavier = base.model_copy(update={"payload": base.payload.model_copy(
        update={"weight_N": (base.payload.weight_N or 0.0) + 1.0})})
    values = chunks.fly(controller, [heavier, base, heavier], [1, SEED, 2])
    got = dict(zip(nat.RUN_METRICS, values[1]))
    assert set(got) == set(want)
    for name, w in want.items():
        g = got[name]
        if math.isnan(w):
            assert math.isnan(g), name
        else:
            assert g == pytest.approx(w, rel=1e-12, abs=1e-12), name
    assert values[0][nat.RUN_METRICS.index("ticks")] == sc.n_ticks


def test_cases_exercise_every_metric():
    """The cases above see a release, a recovery, bounds, rotor-limit violations, ground
    and a roll-over."""
    seen = {}
    for path, controller in CASES:
        sc, ctl = controller_for(controller, load_case(path))
        w = expected(sc, simulate(sc, 1, SEED, controller=ctl, timed=False).columns(0))
        for k, v in w.items():
            seen[k] = seen.get(k, False) or (not math.isnan(v) and v != 0.0)
    assert [k for k in seen if not seen[k]] == ["non_finite"]


@pytest.mark.parametrize("mass", [1e-300, 1e-320])
def test_a_runaway_vehicle_is_a_fault(mass):
    """A vehicle of absurdly small mass runs away: the simulator stops it at the tick it
    leaves the envelope of sim.h (no silent NaN, every state finite), and the campaign
    row names the fault."""
    base = load_scenario(ROOT / "scenarios/bench/gust.toml")
    v = osa_sim_vehicle(base)
    v.mass = mass
    sim = Simulator(base, 1, vehicles=[v])
    sim.enable_run_metrics(nat.new("osa_run_metrics_settings"))
    sim.run(200, log=False)
    values = sim.run_metrics()[0]
    (stopped,) = sim.faults()
    assert stopped["kind"] in ("speed", "position", "rate", "nonfinite") and stopped["time_s"] < 2.0
    assert chunks._fault(values, stopped).startswith("stopped at t = ")
    assert np.all(np.isfinite(sim.state))
    assert values[nat.RUN_METRICS.index("non_finite")] == 0.0