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
