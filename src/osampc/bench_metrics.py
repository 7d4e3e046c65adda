"""Metrics of the controller benchmark (issue 5) that metrics.py does not have.
Numpy on plain arrays (the rotor speeds from the C inverse mixer), tested on
synthetic signals with known answers (tests/python/test_compare_metrics.py).

Definitions (one sample per controller tick, period dt):
- iae(e, dt)                 integral of |e| dt (rectangle rule, as the held command).
- drop_window(t, t_drop, t_end)
                             the samples with t_drop <= t < t_end.
- max_deviation_after(t, e, t0, t1)
                             max |e| over t0 <= t < t1.
- recovery_time(t, y, target, t0, t1, band)
                             time from t0 until y stays within |y - target| <= band for every
                             later sample of [t0, t1); 0 if it never leaves the band; None if the
                             last sample of the window is outside (not recovered).
- fraction_any_at_bound(U, lo, hi)
                             fraction of ticks where some component of U is at its bound
                             (within 1e-9 * max(1, |bound|), as metrics.fraction_at_bound).
- inverse_mixer(U, vehicle)
                             w = omega^2 of the rotors that a command U needs, through the
                             inverse mixer of the vehicle's rotor table (the plants' own, via the
                             binding). The rotor-limit violation is
                             metrics.rotor_limit_violations (one definition).
"""

from __future__ import annotations

import math

import numpy as np


def iae(e: np.ndarray, dt: float) -> float:
    e = np.asarray(e, dtype=np.float64)
    return float(np.sum(np.abs(e)) * dt) if e.size else math.nan


def _window(t, t0, t1):
    t = np.asarray(t, dtype=np.float64)
    return (t >= t0 - 1e-9) & (t < t1 - 1e-9)


def max_deviation_after(t, e, t0: float, t1: float = math.inf) -> float:
    sel = _window(t, t0, t1)
    e = np.asarray(e, dtype=np.float64)[sel]
    return float(np.max(np.abs(e))) if e.size else math.nan


def recovery_time(t, y, target: float, t0: float, t1: float = math.inf,
                  band: float = 0.02) -> float | None:
    """band is absolute [same unit as y]; see the module docstring."""
    t = np.asarray(t, dtype=np.float64)
    sel = _window(t, t0, t1)
    ts, ys = t[sel], np.asarray(y, dtype=np.float64)[sel]
    if not ts.size:
        return None
    inside = np.abs(ys - target) <= band
    if not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    if not outside.size:
        return 0.0
    return float(ts[int(outside[-1]) + 1] - t0)


def fraction_any_at_bound(U: np.ndarray, lo, hi) -> float:
    U = np.asarray(U, dtype=np.float64)
    if not U.size:
        return math.nan
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    at = (U <= lo + 1e-9 * np.maximum(1.0, np.abs(lo))) | (U >= hi - 1e-9 * np.maximum(1.0, np.abs(hi)))
    return float(np.mean(np.any(at, axis=1)))


def inverse_mixer(U: np.ndarray, vehicle) -> np.ndarray:
    """w = omega^2 (n, 4) that commands U (n, 4) need from the rotors of vehicle
    (an osa_sim_vehicle, params.osa_sim_vehicle), as the plants compute it."""
    from . import _native as nat  # noqa: PLC0415 - the metrics above need no C library
    return nat.sim_mixer_inverse(vehicle, U)

