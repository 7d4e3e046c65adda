"""osa-flight and lqr-flight (issue 12) in the registry and the C loop: their parameters,
the estimator they fly on (turned on where the scenario leaves it off), and osa-flight's
rotor mode with prioritized allocation, so that no tick needs a rotor speed the true
vehicle lacks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc import controllers
from osampc.flight import OsaTunedControl
from osampc.metrics import rotor_limit_violations
from osampc.scenario import load_scenario
from osampc.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]


def _run(name, path):
    sc, ctl = controllers.build(name, load_scenario(path))
    return sc, simulate(sc, controller=ctl)


@pytest.mark.parametrize("scenario", ["bench/thrust-saturating.toml", "bench/mission-feasible.toml",
                                      "heavy-lateral-rotor.toml"])
def test_osa_flight_never_needs_an_impossible_rotor_speed(scenario):
    sc, r = _run("osa-flight", ROOT / "scenarios" / scenario)
    assert sc.controller.constraints == "rotor"
    excess = r.column("rotor_excess")
    assert not np.any(rotor_limit_violations(excess, sc.vehicle.omega_max)), np.max(excess)
    assert np.max(excess) < 1e-6 * sc.vehicle.omega_max   # rounding of sqrt(w) only


def test_osa_flight_installs_its_parameters():
    sc, ctl = controllers.build("osa-flight", load_scenario(ROOT / "scenarios" / "paper-fig2.toml"))
    assert isinstance(ctl, OsaTunedControl)
    from osampc.simulate import Simulator
    sim = Simulator(sc, 1, controller=ctl)
    p = sim.controllers[0].p
    assert p.offset_free == 1 and p.allocation == nat.lib.OSA_ALLOC_SHARED
    default = nat.ffi.new("osa_params *")
    nat.lib.osa_params_default(default)
    assert p.attitude_share == default.attitude_share and 0.0 < p.attitude_share < 1.0
    assert p.constraints == nat.lib.OSA_CONSTRAINTS_ROTOR and p.integral == 1
    assert p.Qbar[0][1] != 0.0 and p.Qbar[0][1] == p.Qbar[1][0]   # tune's cross term


def test_the_flight_controllers_bring_their_estimator(tmp_path):
    """Without an estimate the measurement's force is zero and lqr-flight would fly as lqr
    (docs/decisions.md, "The flight controllers bring their estimator"): on a scenario that
    leaves [estimator] off, both turn it on, as if the file had said so, and nothing else."""
    path = ROOT / "scenarios" / "bench" / "payload-drop.toml"
    base = load_scenario(path)
    assert not base.estimator.enabled
    for name in ("osa-flight", "lqr-flight"):
        sc, _ = controllers.build(name, base)
        assert sc.estimator.enabled
        assert sc.estimator.model_dump(exclude={"enabled"}) == base.estimator.model_dump(
            exclude={"enabled"})
        assert sc.model_dump(exclude={"estimator", "controller"}) == base.model_dump(
            exclude={"estimator", "controller"})
    written = tmp_path / "payload-drop-estimated.toml"
    written.write_text(path.read_text(encoding="utf-8") + "\n[estimator]\nenabled = true\n",
                       encoding="utf-8")
    _, a = _run("lqr-flight", path)
    _, b = _run("lqr-flight", written)
    assert np.array_equal(a.log, b.log)
    # and the estimate is there to be fed forward: before the release the filter holds the
    # 6 N payload (its force on the vehicle, -6 N along z up), after it nothing
    t, fz = a.column("t"), a.column("Fz_hat")
    W = base.payload.weight_N
    assert np.median(fz[(t > 10.0) & (t < base.payload.release_time)]) == pytest.approx(-W, rel=0.05)
    assert abs(np.median(fz[t > base.payload.release_time + 5.0])) < 0.05 * W
    _, plain = _run("lqr", path)
    assert not np.array_equal(plain.log, a.log)


def test_a_flight_controller_on_a_scenario_its_estimator_cannot_take_is_refused():
    from osampc.scenario import ScenarioError, parse_scenario
    data = load_scenario(ROOT / "scenarios" / "bench" / "payload-drop.toml").model_dump()
    data["sensing"] = {**data["sensing"], "model": "imu+position", "imu_rate": 100.0,
                       "gyro_noise_density": 0.0}
    sc = parse_scenario(data)   # valid without an estimator
    with pytest.raises(ScenarioError, match=r"sensing\.gyro_noise_density > 0"):
        controllers.build("lqr-flight", sc)


def test_flight_altitude_poles_no_slower_than_the_lqr():
    """osa-flight's altitude (model.md §2i): tune's nearest reachable pattern for the LQR's
    Butterworth triple has a pole inside the LQR's circle; flight_tuning scales the target
    once so that the slowest |p| is the LQR's. That works because the nearest reachable
    pattern of kappa * target is kappa * (that of target): time scaling keeps b'v. Checked
    here against tune itself, and in the simulated loop (linearised at 1 kHz, 2 %)."""
    from osampc.flight import flight_tuning
    from osampc.linearise import hover_scenario, linearise, relative_difference
    from osampc.tune import lqr_pattern, tune
    sc = load_scenario(ROOT / "scenarios" / "paper-mission.toml")
    lqr_z = lqr_pattern()["z"]
    plain, flight = tune(sc).channels["z"], flight_tuning(sc).channels["z"]
    assert np.min(np.abs(plain.achieved)) < 0.8 * np.min(np.abs(lqr_z))     # the slow pole
    kappa = np.min(np.abs(lqr_z)) / np.min(np.abs(plain.achieved))
    assert np.min(np.abs(flight.achieved)) == pytest.approx(np.min(np.abs(lqr_z)), rel=1e-6)
    assert relative_difference(flight.achieved, kappa * plain.achieved) < 1e-5
    assert flight.weights["h"] == pytest.approx(plain.weights["h"] / kappa, rel=1e-5)
    hov = hover_scenario(sc, 1e-3, 20.0)
    ctl = OsaTunedControl(lambda p, s: flight_tuning(s).apply(p), name="flight-tuned")
    lin = linearise(hov, ctl, settle_ticks=20000)
    assert relative_difference(lin.poles(["z", "vz", "e_z0"]), flight.achieved) < 0.02
