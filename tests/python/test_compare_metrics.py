"""bench_metrics on synthetic signals with known answers (issue 5)."""

import math

import numpy as np
import pytest

from osampc import bench_metrics as bm
from osampc.metrics import ROTOR_LIMIT_TOLERANCE, rotor_limit_violations


def test_iae_of_a_constant_and_a_sine():
    dt = 0.01
    assert bm.iae(np.full(500, -0.2), dt) == pytest.approx(0.2 * 5.0, rel=1e-12)
    t = np.arange(0.0, 2.0, 1e-4)                 # two whole periods of 1 Hz
    # integral of |sin| over a period is 2/pi per unit amplitude
    assert bm.iae(np.sin(2 * np.pi * t), 1e-4) == pytest.approx(2 * 2 / np.pi, rel=1e-6)
    assert math.isnan(bm.iae(np.array([]), dt))


def test_max_deviation_after_a_time():
    t = np.arange(0.0, 10.0, 0.01)
    e = np.where(t < 5.0, 3.0, 0.0) + np.where((t >= 6.0) & (t < 6.5), -0.7, 0.0)
    assert bm.max_deviation_after(t, e, 5.0) == pytest.approx(0.7)
    assert bm.max_deviation_after(t, e, 0.0, 5.0) == pytest.approx(3.0)
    assert math.isnan(bm.max_deviation_after(t, e, 20.0))


def test_recovery_time_of_a_first_order_return():
    # y = 4 + 1.0 exp(-(t - 2)/tau) after t = 2: inside a band b from t = 2 + tau ln(1/b)
    dt, tau, band = 1e-3, 0.5, 0.08
    t = np.arange(0.0, 10.0, dt)
    y = np.where(t < 2.0, 4.0, 4.0 + np.exp(-(t - 2.0) / tau))
    expected = tau * math.log(1.0 / band)
    assert bm.recovery_time(t, y, 4.0, 2.0, 10.0, band) == pytest.approx(expected, abs=2 * dt)
    # never leaves the band: 0; still outside at the end of the window: None
    assert bm.recovery_time(t, np.full_like(t, 4.01), 4.0, 2.0, 10.0, band) == 0.0
    assert bm.recovery_time(t, y, 4.0, 2.0, 2.5, band) is None


def test_fraction_any_at_bound():
    lo, hi = [0.0, -3.0], [12.0, 3.0]
    U = np.array([[0.0, 0.0], [5.0, 3.0], [5.0, 1.0], [12.0, -3.0]])
    assert bm.fraction_any_at_bound(U, lo, hi) == pytest.approx(3 / 4)


def _paper_vehicle(omega_max):
    """The plants' OS4 (plus layout, the paper's alpha and beta) with rotor limits [0, omega_max]."""
    from osampc.params import osa_sim_vehicle
    from osampc.scenario import Scenario
    sc = Scenario(setpoints=[{"t": 0.0}], vehicle={"omega_min": 0.0, "omega_max": omega_max})
    return osa_sim_vehicle(sc)


def test_inverse_mixer_and_rotor_violations():
    alpha, beta = 3.13e-5, 7.5e-7
    vehicle = _paper_vehicle(346.2)
    assert (vehicle.thrust_factor, vehicle.drag_factor) == (alpha, beta)
    w = np.array([[1e5, 2e5, 3e5, 4e5]])
    A = np.array([[alpha] * 4, [0, -alpha, 0, alpha], [-alpha, 0, alpha, 0],
                  [-beta, beta, -beta, beta]])
    U = (A @ w.T).T
    np.testing.assert_allclose(bm.inverse_mixer(U, vehicle), w, rtol=1e-12)
    # hover thrust 6.3765 N with the paper's full yaw torque 0.15 N m leaves rotors 1 and 3 at
    # w = (S - D)/4 = 930 rad^2/s^2: a pitch "force" of 0.1 N (w3 - w1 = 3195) drives w1 below 0.
    # A thrust 1 % above 4 alpha omega_max^2 is out of range too.
    Uh = np.array([[6.3765, 0.0, 0.0, 0.0], [6.3765, 0.0, 0.1, 0.15],
                   [6.3765, 0.0, 0.0, 0.15], [4 * alpha * 346.2 ** 2 * 1.01, 0.0, 0.0, 0.0]])
    w = bm.inverse_mixer(Uh, vehicle)
    assert w[1, 0] < 0 < w[2, 0]
    # the distance of the signed rotor speed from [0, omega_max], as the log's rotor_excess
    omega = np.sign(w) * np.sqrt(np.abs(w))
    excess = np.max(np.maximum(np.maximum(omega - 346.2, 0.0 - omega), 0.0), axis=1)
    assert np.mean(rotor_limit_violations(excess, 346.2)) == pytest.approx(2 / 4)


def test_rotor_limit_violation_tolerance():
    """Round-off at the bound is not a violation: the tolerance is 1e-6 omega_max."""
    omega_max = 346.2
    tol = ROTOR_LIMIT_TOLERANCE * omega_max
    assert ROTOR_LIMIT_TOLERANCE == 1e-6
    excess = np.array([0.0, 2.7e-6, 0.999 * tol, 1.001 * tol, 1.0])
    np.testing.assert_array_equal(rotor_limit_violations(excess, omega_max),
                                  [False, False, False, True, True])
