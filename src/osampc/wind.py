"""The wind of a scenario as the simulator applies it, for the checks made before a run.

The force comes from the simulator's own functions (sim/src/wind.c: osa_sim_wind for
the paper's wind, model.md §1c, osa_sim_wind_gust for the gust), times the
scenario's wind scale, so `check` and `bound` see the wind the run will fly in.
Turbulence is a Gauss-Markov process and has no maximum: its bound is n_sigma of
its stationary standard deviation per axis, and the callers say so.
"""

from __future__ import annotations

import numpy as np

from . import _native as nat
from .params import osa_sim_config
from .scenario import Scenario

SAMPLE_S = 1e-3  # the paper's wind has periods of 0.5 s and 20 s; the gust lasts >= 1 tick


def deterministic(sc: Scenario) -> bool:
    """True if the wind is a known function of time (none, paper, gust)."""
    return sc.wind.model != "turbulence"


def wind_times(sc: Scenario) -> np.ndarray:
    """The sample times over the run [s]: every SAMPLE_S, the gust's peak and the release."""
    t = [np.arange(0.0, sc.simulation.duration + 1e-12, SAMPLE_S)]
    if sc.wind.model == "gust":
        t.append([sc.wind.gust_start + sc.wind.gust_duration / 2.0])
    if sc.payload.release_time is not None:
        t.append([sc.payload.release_time])
    t = np.concatenate(t)
    return np.unique(t[(t >= 0.0) & (t <= sc.simulation.duration)])


def wind_force(sc: Scenario, t) -> np.ndarray:
    """(len(t), 3): the world-frame wind force at times t [N], scale included.
    ValueError for turbulence (random: use turbulence_bound)."""
    if not deterministic(sc):
        raise ValueError("turbulence is random: it has a bound (turbulence_bound), "
                         "not a value at a time")
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    F = np.zeros((t.size, 3))
    if sc.wind.model == "none" or sc.wind.scale == 0:
        return F
    config = osa_sim_config(sc)  # held: the arrays cfg points to are its own
    cfg = config.cfg
    out = nat.new("double", 3)
    for k, tk in enumerate(t):
        if sc.wind.model == "gust":
            nat.lib.osa_sim_wind_gust(nat.ffi.addressof(cfg.wind_params), float(tk), out)
        else:
            nat.lib.osa_sim_wind(cfg.wind, float(tk), out)
        F[k] = out[0], out[1], out[2]
    return sc.wind.scale * F


def turbulence_bound(sc: Scenario, n_sigma: float) -> np.ndarray:
    """Per axis, n_sigma times the turbulence's stationary standard deviation [N], scaled."""
    return n_sigma * abs(sc.wind.scale) * np.asarray(sc.wind.turbulence_sigma, dtype=np.float64)
