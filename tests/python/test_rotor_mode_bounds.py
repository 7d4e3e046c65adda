"""U bounds in rotor mode (issue 15): the core's constraint set there is the rotor
box alone (osa.h), so a scenario file that states a U box cutting the rotor box's
image is refused at validation with a one-line error naming the field, and a U
box that contains the image changes nothing."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from osampc import _native as nat
from osampc.params import osa_params
from osampc.scenario import ScenarioError, load_scenario
from osampc.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ROOT / "scenarios" / "heavy-lateral-rotor.toml"


def _variant(tmp_path: Path, **controller) -> Path:
    doc = tomllib.loads(HEAVY.read_text())
    doc["controller"].update(controller)
    doc["simulation"]["duration"] = 2.0
    path = tmp_path / "variant.toml"
    path.write_text(tomli_w.dumps(doc))
    return path


def test_a_u_box_inside_the_rotor_image_is_refused(tmp_path):
    with pytest.raises(ScenarioError) as err:
        load_scenario(_variant(tmp_path, U_max=[5.0, 3.7516, 3.7516, 0.1798]))
    assert "controller.U_max[0] = 5 cuts the rotor box" in str(err.value)
    with pytest.raises(ScenarioError, match=r"controller.U_min\[3\]"):
        load_scenario(_variant(tmp_path, U_min=[0.0, -3.7516, -3.7516, -0.05]))


def test_the_shipped_rotor_mode_scenarios_state_the_image():
    for path in ("heavy-lateral-rotor.toml", "crazyflie-payload.toml"):
        sc = load_scenario(ROOT / "scenarios" / path)
        assert sc.controller.constraints == "rotor"
        c = nat.new("osa_controller")
        nat.lib.osa_init(c, osa_params(sc))
        lo, hi = nat.ffi.new("osa_real[4]"), nat.ffi.new("osa_real[4]")
        nat.lib.osa_command_box(c, lo, hi)
        assert np.all(np.array(sc.controller.U_max) >= np.array(list(hi)) * (1 - 1e-3))


def test_a_u_box_around_the_image_changes_nothing(tmp_path):
    wide = load_scenario(_variant(tmp_path, U_min=[-100.0, -100.0, -100.0, -10.0],
                                  U_max=[100.0, 100.0, 100.0, 10.0]))
    stated = load_scenario(_variant(tmp_path))
    a, b = simulate(wide, timed=False).log, simulate(stated, timed=False).log
    U = [nat.LOG_INDEX[f"U{i}"] for i in range(1, 5)]
    np.testing.assert_array_equal(a[:, :, U], b[:, :, U])
