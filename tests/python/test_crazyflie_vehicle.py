"""The Crazyflie 2.1's constants are written once, in firmware/crazyflie/src/crazyflie21.h
(the firmware needs them compiled in); scenarios/crazyflie-payload.toml states them again for
the Python side. This test keeps the two equal, and checks the derived numbers of the scenario
(drag factor, rotor limit, U bounds of the X layout) against their definitions:
beta = THRUST2TORQUE alpha, alpha omega_max^2 = THRUST_MAX, U1 <= 4 THRUST_MAX,
|U2|, |U3| <= 2 THRUST_MAX / sqrt(2) (two rotors at 45 deg on each side), |U4| <= 2 beta omega_max^2.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from osampc.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
HEADER = ROOT / "firmware/crazyflie/src/crazyflie21.h"
SCENARIO = ROOT / "scenarios/crazyflie-payload.toml"


def header_constants() -> dict[str, float]:
    defines = re.findall(r"^#define OSA_CF_(\w+)\s+([-+0-9.eE]+)f\b", HEADER.read_text(), re.M)
    return {name: float(value) for name, value in defines}


def test_header_has_every_constant():
    assert set(header_constants()) == {
        "MASS", "IXX", "IYY", "IZZ", "ARM_LENGTH", "THRUST_FACTOR", "THRUST2TORQUE",
        "THRUST_MAX", "ROTOR_INERTIA", "GRAVITY"}


def test_scenario_vehicle_is_the_header():
    c = header_constants()
    v = load_scenario(SCENARIO).vehicle
    assert v.layout == "x"
    assert v.mass == c["MASS"]
    assert v.inertia == (c["IXX"], c["IYY"], c["IZZ"])
    assert v.arm_length == c["ARM_LENGTH"]
    assert v.thrust_factor == c["THRUST_FACTOR"]
    assert v.rotor_inertia == c["ROTOR_INERTIA"]
    assert v.gravity == c["GRAVITY"]
    assert v.drag_factor == pytest.approx(c["THRUST2TORQUE"] * c["THRUST_FACTOR"], rel=1e-12)
    assert v.omega_min == 0.0
    assert v.thrust_factor * v.omega_max**2 == pytest.approx(c["THRUST_MAX"], rel=1e-12)


def test_scenario_bounds_are_the_rotor_box_image():
    c = header_constants()
    sc = load_scenario(SCENARIO)
    f_max = c["THRUST_MAX"]
    yaw = 2 * sc.vehicle.drag_factor * sc.vehicle.omega_max**2
    expected_max = (4 * f_max, 2 * f_max / math.sqrt(2), 2 * f_max / math.sqrt(2), yaw)
    assert sc.controller.U_max == pytest.approx(expected_max, rel=1e-12)
    assert sc.controller.U_min == pytest.approx((0.0,) + tuple(-u for u in expected_max[1:]), rel=1e-12)
    assert sc.controller.constraints == "rotor"


def test_payload_is_liftable():
    sc = load_scenario(SCENARIO)
    c = header_constants()
    weight = (sc.vehicle.mass + sc.payload.mass_kg) * sc.vehicle.gravity
    assert 0.002 <= sc.payload.mass_kg <= 0.01            # "a few grams"
    assert weight < 0.75 * 4 * c["THRUST_MAX"]            # a quarter of the thrust left to steer
