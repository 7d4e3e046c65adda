"""osa-flight and lqr-flight (issue 12) in the registry and the C loop.

Without the estimator (not in the simulator yet) the measurement's force_ext/torque_ext are
zero: lqr-flight then flies exactly as lqr, and osa-flight's offset-free prediction sees no
disturbance (its integral does the work). What holds already: osa-flight flies rotor mode
with prioritized allocation, so no tick needs a rotor speed the true vehicle lacks."""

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


def test_lqr_flight_is_lqr_without_an_estimate():
    path = ROOT / "scenarios" / "bench" / "mission-feasible.toml"
    _, a = _run("lqr", path)
    _, b = _run("lqr-flight", path)
    assert np.array_equal(a.log, b.log)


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
