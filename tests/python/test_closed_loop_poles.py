"""Closed-loop poles of each OSA channel, found by linearising the simulated
closed loop (plant "paper" + the C controller) about hover (osampc.linearise),
against the poles the laws of model.md §2a/§2b/§2c imply.

The controller runs at 1 kHz here: the laws are continuous-time, and a
sampled loop's poles differ from them by O(|s| T) (5 % for the attitude at
100 Hz, 0.5 % at 1 kHz; see docs/decisions.md and the reproduction report).
"""

from __future__ import annotations

import numpy as np
import pytest

from osampc.linearise import linearise
from osampc.scenario import load_scenario

T = 0.001
G, M, L_ARM, IX, IZ = 9.81, 0.65, 0.23, 7.5e-3, 13.3e-3
# States of osampc.linearise (the plant's, then the controller's integral e_z0).
X, Y, Z, VX, VY, VZ = "x", "y", "z", "vx", "vy", "vz"
PHI, THETA, PSI, DPHI, DTHETA, DPSI, EZ0 = ("phi", "theta", "psi", "phi_dot", "theta_dot",
                                            "psi_dot", "e_z0")

HOVER_TOML = """
name = "hover-linearisation"
description = "hover at 4 m, 1 kHz, no disturbances, no bounds"
[simulation]
plant = "paper"
duration = 30.0
dt_plant = 0.001
dt_control = 0.001
ground = false
[vehicle]
omega_max = 2000.0
initial_position = [0.0, 0.0, 4.0]
[wind]
model = "none"
[noise]
variance = 0.0
[controller]
U_min = [-1000.0, -1000.0, -1000.0, -1000.0]
U_max = [1000.0, 1000.0, 1000.0, 1000.0]
[controller.altitude]
integral = {integral}
r = {r_z}
[[setpoints]]
t = 0.0
x = 0.0
y = 0.0
z = 4.0
"""


def _linearise(tmp_path, integral: bool, r_z: float = 1e-2):
    """Linearisation of the closed loop about its hover equilibrium, settled first
    (20 s: the integral onto its hover value)."""
    path = tmp_path / f"hover-{integral}-{r_z}.toml"
    path.write_text(HOVER_TOML.format(integral=str(integral).lower(), r_z=r_z))
    lin = linearise(load_scenario(path), settle_ticks=20000)
    assert lin.dt == T
    return lin


def _match(simulated, expected, rel):
    simulated = np.sort_complex(np.asarray(simulated))
    expected = np.sort_complex(np.asarray(expected, dtype=complex))
    scale = np.abs(expected)
    assert np.all(np.abs(simulated - expected) <= rel * scale), (simulated, expected)


def _k(h, gain, q=1e2, r=1e-2):
    """R > 0 scales the R = 0 law by k = q b^2 / (q b^2 + r), b = (h^2/2) G (model.md §2a)."""
    b = h**2 / 2 * gain
    return q * b**2 / (q * b**2 + r)


def _second_order(h, k):
    """e'' = -k (2/h^2) e - k (2/h) e': poles -(1 +- j)/h for k = 1."""
    return np.roots([1.0, 2 * k / h, 2 * k / h**2])


@pytest.fixture(scope="module")
def lin_integral(tmp_path_factory):
    return _linearise(tmp_path_factory.mktemp("poles"), integral=True)


def test_attitude_channels(lin_integral):
    h = 0.1
    _match(lin_integral.poles([PHI, DPHI]), _second_order(h, _k(h, L_ARM / IX)), 0.02)
    _match(lin_integral.poles([THETA, DTHETA]), _second_order(h, _k(h, L_ARM / IX)), 0.02)
    _match(lin_integral.poles([PSI, DPSI]), _second_order(h, _k(h, 1 / IZ)), 0.02)


def test_altitude_with_integral_action(lin_integral):
    """Law 2b: s^3 + (3k/h) s^2 + (6k/h^2) s + 6k/h^3, k = q h^6/(q h^6 + 36 M^2 r)."""
    h, q, r = 0.5, 1e2, 1e-2
    k = q * h**6 / (q * h**6 + 36 * M**2 * r)
    _match(lin_integral.poles([Z, VZ, EZ0]), np.roots([1, 3 * k / h, 6 * k / h**2, 6 * k / h**3]), 0.02)


def test_altitude_integral_poles_of_the_spec_as_r_goes_to_zero(tmp_path):
    """model.md §2b: for h = 0.5 and r_z -> 0 the poles are -3.19 and -1.40 +- 3.61j."""
    lin = _linearise(tmp_path, integral=True, r_z=1e-9)
    _match(lin.poles([Z, VZ, EZ0]), [-3.19, -1.40 + 3.61j, -1.40 - 3.61j], 0.02)


def test_altitude_without_integral(tmp_path):
    lin = _linearise(tmp_path, integral=False)
    h = 0.5
    _match(lin.poles([Z, VZ]), _second_order(h, _k(h, 1 / M)), 0.02)


def test_position_cascade(lin_integral):
    """Position law (model.md §2c) closed around the attitude loop: with
    x'' = g theta, theta'' = -a (theta - theta_ref) - b theta',
    theta_ref = -kappa (e_x + h_p e_x'), the characteristic polynomial is
    s^4 + b s^3 + a s^2 + g a kappa h_p s + g a kappa. Its slow pair is not
    -(1 +- j)/h_p: the attitude loop is only 10x faster, so the time-scale
    separation the paper assumes shifts it by 13 % (documented)."""
    h, hp = 0.1, 1.0
    k = _k(h, L_ARM / IX)
    a, b = 2 * k / h**2, 2 * k / h
    bp = hp**2 / 2 * G
    kappa = bp * 1e2 / (bp**2 * 1e2 + 1e-2)
    expected = np.roots([1, b, a, G * a * kappa * hp, G * a * kappa])
    _match(lin_integral.poles([X, VX, THETA, DTHETA]), expected, 0.02)
    _match(lin_integral.poles([Y, VY, PHI, DPHI]), expected, 0.02)
    slow = expected[np.argmin(np.abs(expected))]
    assert abs(abs(slow) / abs(-1 + 1j) - 1) > 0.1, "the cascade visibly shifts the ideal poles"
