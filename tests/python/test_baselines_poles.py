"""Each baseline's closed loop, linearised about hover by finite differences
of the simulated loop (plant "paper", 1 kHz so that the zero-order hold does
not move the poles), has the poles the tuning placed.

Decoupled channels (altitude, yaw) must sit on the design poles of
tuning.py. Roll/pitch are closed inside the position loop: there the loop
has the roots of the cascade polynomial built from the same placed gains
(x'' = g theta, theta_ref = -(kp_x e_x + kd_x e_x')/g), which is exactly
OSA's situation (tests/python/test_closed_loop_poles.py::test_position_cascade:
the 10x time-scale separation shifts the slow pair by 13 %)."""

import numpy as np
import pytest

from osampc.baselines import tuning as T
from osampc.baselines.pid import PidControl
from osampc.baselines.se3 import Se3Control
from osampc.linearise import linearise
from osampc.scenario import parse_scenario

G = 9.81


def hover_scenario(dt: float = 0.001, z0: float = 2.0):
    return parse_scenario({
        "simulation": {"plant": "paper", "duration": 1.0, "dt_plant": dt, "dt_control": dt,
                       "ground": False},
        "vehicle": {"initial_position": [0.0, 0.0, z0]},
        "setpoints": [{"t": 0.0, "z": z0}],
    })


def closed_loop_poles(controller):
    """Every pole of the one-tick map: the plant's states and the baseline's integrators."""
    return linearise(hover_scenario(), controller).poles()


def _match_all(found, expected, rel):
    found = list(found)
    for e in expected:
        k = int(np.argmin([abs(f - e) for f in found]))
        assert abs(found[k] - e) <= rel * abs(e), f"pole {e:.4f}: nearest {found[k]:.4f}"
        found.pop(k)
    return found


def _pid_expected():
    g = T.pid_gains()
    kp_a, kd_a, ki_a = (g["attitude"][n][0] for n in ("kp", "kd", "ki"))
    kp_x, kd_x = g["position"]["kp"][0], g["position"]["kd"][0]
    # s^2 (s^3 + kd s^2 + kp s + ki) + (kp s + ki)(kd_x s + kp_x)
    cascade = np.polyadd(np.polymul([1, 0, 0], [1, kd_a, kp_a, ki_a]),
                         np.polymul([kp_a, ki_a], [kd_x, kp_x]))
    xy = list(np.roots(cascade)) * 2
    return xy, T.design_poles(0.5, 0.25) + T.design_poles(0.1, 0.25)


def _se3_expected(c=None):
    g = T.se3_gains()["se3"]
    kR, kW, kx, kv = g["kR"][0], g["kW"][0], g["kx"][0], g["kv"][0]
    cascade = np.polyadd(np.polymul([1, 0, 0], [1, kW, kR]), np.polymul([kR], [kv, kx]))
    xy = list(np.roots(cascade)) * 2
    return xy, T.design_poles(0.5, c) + T.design_poles(0.1)


@pytest.mark.parametrize("make,expected", [
    (PidControl, _pid_expected),
    (Se3Control, _se3_expected),
    (lambda: Se3Control("se3_integral"), lambda: _se3_expected(0.25)),
])
def test_linearised_poles(make, expected):
    poles = closed_loop_poles(make())
    cascade, decoupled = expected()
    rest = _match_all(poles, decoupled, 0.02)       # altitude, yaw: the design poles
    rest = _match_all(rest, cascade, 0.02)          # x-theta and y-phi: the cascade's roots
    assert rest == []
    # and the cascade's slow pair is OSA's position pair within the same 13-15 % as OSA's
    slow = min(cascade, key=abs)
    assert abs(abs(slow) / abs(-1 + 1j) - 1) < 0.2
