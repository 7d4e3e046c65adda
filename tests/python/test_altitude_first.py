"""Altitude first ([controller.position] altitude_priority, lateral_margin; model.md §2c,
(2c.3a)): at the thrust bound the tilt is limited so that the bound still holds the vertical
force. The tick's formula is checked by hand in tests/c/test_core_laws.c; here the scenario
fields, the batched path that must leave such a controller to osa_update, and the flight
of heavy-lateral (a 6 m step with a payload that leaves 16 % of thrust)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc import controllers
from osampc.scenario import ScenarioError, parse_scenario
from osampc.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]
HEAVY_LATERAL = ROOT / "scenarios" / "heavy-lateral-box.toml"


def _scenario(**position):
    data = tomllib.loads(HEAVY_LATERAL.read_text())
    data.setdefault("controller", {}).setdefault("position", {}).update(position)
    return parse_scenario(data, "heavy-lateral-box.toml")


def _lowest_in_step(result):
    cols = result.columns(0)
    during = (cols["t"] > 8.0) & (cols["t"] < 14.0)
    return float(cols["z"][during].min())


def test_defaults_are_the_cores_and_reach_the_controller():
    p = nat.params_default()
    sc = _scenario()
    assert sc.controller.position.altitude_priority is False and p.altitude_priority == 0
    assert sc.controller.position.lateral_margin == p.lateral_margin == pytest.approx(0.2)
    sc_run, _ = controllers.build("scenario", _scenario(altitude_priority=True, lateral_margin=0.3))
    from osampc.params import osa_params
    q = osa_params(sc_run)
    assert q.altitude_priority == 1 and q.lateral_margin == pytest.approx(0.3)


@pytest.mark.parametrize("field,value", [("altitude_priority", 1), ("lateral_margin", 1.5),
                                         ("lateral_margin", -0.1)])
def test_bad_values_are_named(field, value):
    with pytest.raises(ScenarioError, match=f"controller.position.{field}"):
        _scenario(**{field: value})


def test_the_vector_path_leaves_it_to_osa_update():
    """The batched box tick has no altitude priority: with it, the vector path flies
    osa_update, and agrees with the scalar path within the 1e-9 m of every scenario (the
    plants round differently), while the flight without the priority is centimetres away."""
    sc = _scenario(altitude_priority=True)
    n = 16  # enough vehicles for the batched tick (osa_batch.h: OSA_BATCH_MIN_LANES, 6)
    vec = simulate(sc, n, 7, timed=False, path="vector")
    sca = simulate(sc, n, 7, timed=False, path="scalar")
    pos = [nat.LOG_COLUMNS.index(k) for k in ("x", "y", "z")]
    assert np.abs(vec.log[:, :, pos] - sca.log[:, :, pos]).max() < 1e-9
    off = simulate(_scenario(), n, 7, timed=False, path="vector")
    assert np.abs(vec.log[:, :, pos] - off.log[:, :, pos]).max() > 1e-2


def test_heavy_lateral_keeps_its_height():
    """The paper's OSA in box mode on heavy-lateral: the 6 m step at 0.6 rad costs height
    without the priority; with it the lowest altitude during the step is higher, and the
    tilt reference obeys (2c.3a) whenever U1 sits at its bound."""
    off = simulate(_scenario(), timed=False)
    on = simulate(_scenario(altitude_priority=True), timed=False)
    low_off, low_on = _lowest_in_step(off), _lowest_in_step(on)
    assert low_on > low_off + 0.1, (low_off, low_on)
    cols = on.columns(0)
    sc = _scenario(altitude_priority=True)
    at_bound = (cols["U1_free"] >= sc.controller.U_max[0]) & (cols["t"] > 8.0) & (cols["t"] < 14.0)
    assert np.count_nonzero(at_bound) > 10
    tilt = np.hypot(np.sin(cols["phi_ref"]), np.sin(cols["theta_ref"]))
    pos = sc.controller.position
    # (2c.3a) from the log (no noise: the measurement is the state): the free thrust's
    # vertical share of the bound, the square root, the margin, max_tilt
    r = np.clip(cols["U1_free"] * np.cos(cols["phi"]) * np.cos(cols["theta"])
                / sc.controller.U_max[0], 0.0, 1.0)
    limit = np.minimum(np.sin(pos.max_tilt), np.maximum(pos.lateral_margin, np.sqrt(1 - r * r)))
    assert np.all(tilt <= limit * (1 + 1e-9) + 1e-12), float(np.max(tilt - limit))
    assert np.any(np.isclose(tilt[at_bound], pos.lateral_margin, rtol=1e-9))  # the margin binds
