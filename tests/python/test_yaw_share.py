"""osa-flight's yaw share ([controller] yaw_share, model.md §2e′ "A yaw share"): with the
rotors saturated, the shared allocation's yaw comes last and the vehicle turns under any
disturbance torque; a share of the yaw demand served before the thrust holds the heading
and costs thrust. The C stages are checked against the rotor box's vertices in
tests/c/test_core_rotor_alloc.c; here the scenario field and the flight it changes."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc import controllers
from osampc.metrics import rotor_limit_violations
from osampc.scenario import ScenarioError, load_scenario, parse_scenario
from osampc.simulate import Simulator, simulate

ROOT = Path(__file__).resolve().parents[2]
HEAVY_LATERAL = ROOT / "scenarios" / "flight" / "heavy-lateral.toml"


def _with_yaw_share(value):
    data = tomllib.loads(HEAVY_LATERAL.read_text())
    data["controller"]["yaw_share"] = value
    return parse_scenario(data, "heavy-lateral.toml")


def _fly(sc):
    sc_run, ctl = controllers.build("osa-flight", sc)
    return sc_run, simulate(sc_run, controller=ctl)


def test_the_default_is_the_cores_and_reaches_the_controller():
    default = nat.params_default()
    assert default.yaw_share == 0.0 == load_scenario(HEAVY_LATERAL).controller.yaw_share
    sc, ctl = controllers.build("osa-flight", _with_yaw_share(0.05))
    sim = Simulator(sc, 1, controller=ctl)
    assert sim.controllers[0].p.yaw_share == pytest.approx(0.05, rel=0, abs=0)
    assert sim.controllers[0].p.allocation == nat.lib.OSA_ALLOC_SHARED


@pytest.mark.parametrize("value, words", [(1.5, "less than or equal to 1"),
                                          (-0.1, "greater than or equal to 0"),
                                          ("0.05", "valid number")])
def test_a_bad_yaw_share_is_refused_by_name(value, words):
    with pytest.raises(ScenarioError, match=r"controller\.yaw_share") as err:
        _with_yaw_share(value)
    assert words in str(err.value)


def test_the_yaw_share_holds_the_heading_through_the_lateral_dash():
    """heavy-lateral: a 6.5 N payload, a 6 m step in y on a rigid plant whose ESCs saturate.
    Yaw last, the roll at full thrust leaves a yaw torque the yaw loop cannot answer and the
    heading goes beyond 0.3 rad (0.61 rad; beyond 1 rad before osa-flight put its altitude
    before its tilt, docs/decisions.md "Altitude first"); with a share of 0.05 it stays
    within a milliradian, the
    rotors still within their limits and the payload still delivered, for less altitude
    tracking (the thrust the share takes)."""
    flown = {}
    for share in (0.0, 0.05):
        sc, r = _fly(_with_yaw_share(share))
        excess = r.column("rotor_excess")
        assert not np.any(rotor_limit_violations(excess, sc.vehicle.omega_max))
        t, z = r.column("t"), r.column("z")
        release = np.argmin(np.abs(t - sc.payload.release_time))
        z_target = [s.z for s in sc.setpoints if s.t <= sc.payload.release_time][-1]
        assert abs(z[release] - z_target) <= sc.payload.delivery_tolerance
        flown[share] = (np.max(np.abs(r.column("psi"))),
                        np.sqrt(np.mean((z - r.column("z_ref")) ** 2)))
    assert flown[0.0][0] > 0.3
    assert flown[0.05][0] < 1e-3
    assert flown[0.05][1] > flown[0.0][1]
