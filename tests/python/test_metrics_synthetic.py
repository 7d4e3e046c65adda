"""Metrics on synthetic signals with known answers (issue 2, summary.json)."""

import math

import numpy as np
import pytest

from osampc.metrics import (effort, fraction_at_bound, json_safe, max_abs, rmse,
                            settling_time, z_legs, z_settling)


def test_rmse_and_max_of_a_sine():
    t = np.arange(0.0, 10.0, 1e-3)          # 10 whole periods of 1 Hz
    e = 3.0 * np.sin(2 * np.pi * t)
    assert rmse(e) == pytest.approx(3.0 / math.sqrt(2), rel=1e-9)
    assert max_abs(e) == pytest.approx(3.0, rel=1e-6)


def test_effort_of_a_constant():
    dt = 0.01
    U = np.full(400, 2.5)                   # 4 s at 100 Hz
    assert effort(U, dt) == pytest.approx(2.5 ** 2 * 4.0, rel=1e-12)


def test_fraction_at_bound():
    U = np.array([0.0, 1.0, 5.0, 12.0, 12.0, 3.0, 0.0, 6.0])
    assert fraction_at_bound(U, 0.0, 12.0) == pytest.approx(4 / 8)
    assert fraction_at_bound(np.array([1.0, 2.0]), -10.0, 10.0) == 0.0


def test_settling_time_of_an_exponential():
    tau, dt = 2.0, 1e-3
    t = np.arange(0.0, 30.0, dt)
    y = 4.0 * (1.0 - np.exp(-t / tau))      # step 0 -> 4 at t = 0
    expected = tau * math.log(50.0)         # exp(-t/tau) = 0.02
    ts = settling_time(t, y, target=4.0, start_value=0.0, t_start=0.0)
    assert ts == pytest.approx(expected, abs=dt)


def test_settling_time_after_a_late_step_and_overshoot():
    dt = 1e-3
    t = np.arange(0.0, 20.0, dt)
    # step at t = 5 from 1 to 3: damped oscillation around 3 that leaves the band once
    s = np.clip(t - 5.0, 0.0, None)
    y = np.where(t < 5.0, 1.0, 3.0 - 2.0 * np.exp(-s) * np.cos(2 * s))
    ts = settling_time(t, y, 3.0, 1.0, 5.0)
    band = 0.02 * 2.0
    inside_from = t[(t >= 5.0)][np.flatnonzero(np.abs(y[t >= 5.0] - 3.0) > band)[-1] + 1]
    assert ts == pytest.approx(inside_from - 5.0, abs=1e-12)
    assert 1.0 < ts < 4.0


def test_not_settled_and_no_step():
    t = np.linspace(0.0, 1.0, 101)
    assert settling_time(t, t, 4.0, 0.0, 0.0) is None       # still rising at the end
    assert settling_time(t, t, 0.0, 0.0, 0.0) is None       # no step


def test_legs_follow_changes_of_z_only():
    sp = [(0.0, 4.0), (10.0, 4.0), (25.0, 0.5)]             # the mission's z setpoints
    assert z_legs(sp, 0.0) == [(0.0, 0.0, 4.0), (25.0, 4.0, 0.5)]
    t = np.arange(0.0, 40.0, 0.01)
    z = np.where(t < 25.0, 4.0 * (1 - np.exp(-t)), 0.5 + 3.5 * np.exp(-(t - 25.0)))
    legs = z_settling(t, z, sp, 0.0, 40.0)
    assert legs[0]["settling_time_s"] == pytest.approx(math.log(50.0), abs=0.01)
    assert legs[1]["settling_time_s"] == pytest.approx(math.log(50.0), abs=0.01)


def test_json_safe():
    out = json_safe({"a": math.nan, "b": [np.float64(1.5), np.inf], "c": np.int64(3),
                     "d": np.bool_(True)})
    assert out == {"a": None, "b": [1.5, None], "c": 3, "d": True}
