"""The rigid plant (model.md §1b) through the whole loop: an attached payload mass
is carried and released, and the thrust the integral finds is the weight the
plant really has, before and after the release."""

from __future__ import annotations

import numpy as np
import pytest

from osampc.scenario import parse_scenario
from osampc.simulate import simulate

G, M = 9.81, 0.65


def _hover_with_mass(payload_arm: float, motor_tau: float):
    return parse_scenario({
        "name": "rigid-mass-release",
        "description": "rigid plant, 0.3 kg attached mass released at 12 s",
        "simulation": {"plant": "rigid", "duration": 24.0, "dt_plant": 0.001, "dt_control": 0.01},
        "vehicle": {"omega_max": 400.0, "motor_tau": motor_tau, "payload_arm": payload_arm},
        "payload": {"kind": "mass", "mass_kg": 0.3, "release_time": 12.0},
        "wind": {"model": "none"},
        "noise": {"variance": 0.0},
        "controller": {"U_max": [20.0, 5.0, 5.0, 0.3], "U_min": [0.0, -5.0, -5.0, -0.3]},
        "setpoints": [{"t": 0.0, "x": 0.0, "y": 0.0, "z": 2.0}],
    }, "test")


@pytest.mark.parametrize("payload_arm,motor_tau", [(0.0, 0.0), (0.1, 0.02)])
def test_thrust_equals_the_true_weight_before_and_after_release(payload_arm, motor_tau):
    r = simulate(_hover_with_mass(payload_arm, motor_tau))
    t, U1, z = r.column("t"), r.column("U1"), r.column("z")
    loaded = (t > 9.0) & (t < 12.0)
    empty = t > 21.0
    assert np.mean(U1[loaded]) == pytest.approx((M + 0.3) * G, rel=2e-3)
    assert np.mean(U1[empty]) == pytest.approx(M * G, rel=2e-3)
    assert np.max(np.abs((z - r.column("z_ref"))[loaded | empty])) < 5e-3
    assert r.column("payload")[loaded].min() == pytest.approx(0.3 * G)
    assert r.column("payload")[empty].max() == 0.0
    # Level hover: a payload on the body z axis makes no torque.
    assert np.max(np.abs(r.column("phi")[t > 5])) < 1e-6
