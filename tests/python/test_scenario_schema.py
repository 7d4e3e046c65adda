"""Scenario files: validation errors name the field and the allowed range; the
shipped scenarios are valid (issue 2)."""

import copy
import tomllib
from pathlib import Path

import pytest

from osampc.scenario import ScenarioError, load_scenario, parse_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SHIPPED = ["paper-fig2", "paper-fig2-integral", "paper-mission", "paper-mission-feasible",
           "paper-fig6"]


def mission() -> dict:
    with open(SCENARIOS / "paper-mission.toml", "rb") as f:
        return tomllib.load(f)


def problems(data: dict) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, "test.toml")
    return info.value.problems


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_validate(name):
    sc = load_scenario(SCENARIOS / f"{name}.toml")
    assert sc.name == name
    assert sc.n_ticks == round(sc.simulation.duration / sc.simulation.dt_control)


def test_every_toml_in_scenarios_is_shipped_and_valid():
    found = sorted(p.stem for p in SCENARIOS.glob("*.toml"))
    assert set(SHIPPED) <= set(found)
    for p in SCENARIOS.glob("*.toml"):
        load_scenario(p)


def test_paper_mission_numbers_as_stated():
    sc = load_scenario(SCENARIOS / "paper-mission.toml")
    assert sc.controller.U_min == (0.0, -3.0, -3.0, -0.15)
    assert sc.controller.U_max == (12.0, 3.0, 3.0, 0.15)
    assert sc.payload.weight_N == 6.0 and sc.payload.release_time == 20.0
    assert sc.wind.model == "paper"
    assert sc.noise.sigmas() == pytest.approx([0.1] * 12)
    assert sc.controller.altitude.integral
    assert sc.simulation.duration == 40.0
    feasible = load_scenario(SCENARIOS / "paper-mission-feasible.toml")
    assert feasible.controller.U_max[0] == 15.0


def test_fig2_has_no_integral_and_integral_variant_has():
    assert not load_scenario(SCENARIOS / "paper-fig2.toml").controller.altitude.integral
    assert load_scenario(SCENARIOS / "paper-fig2-integral.toml").controller.altitude.integral


def test_unknown_key_is_named_with_its_path():
    data = mission()
    data["controller"]["altitude"]["gain"] = 3.0
    (line,) = problems(data)
    assert line.startswith("controller.altitude.gain: unknown key")
    assert "integral" in line  # lists the allowed keys


def test_unknown_top_level_table():
    data = mission()
    data["wnd"] = {"model": "paper"}
    (line,) = problems(data)
    assert line.startswith("wnd: unknown key")


def test_out_of_range_names_field_and_range():
    data = mission()
    data["controller"]["altitude"]["h"] = -0.5
    (line,) = problems(data)
    assert line.startswith("controller.altitude.h:")
    assert "(0, 10]" in line and "-0.5" in line


def test_out_of_range_tuple_element():
    data = mission()
    data["controller"]["attitude"]["R"] = [1e-2, 0.0, 1e-2]
    (line,) = problems(data)
    assert line.startswith("controller.attitude.R[1]:")
    assert "(0, inf)" in line


def test_a_number_where_an_array_belongs_says_how_many():
    data = mission()
    data["controller"]["U_min"] = 0.0
    (line,) = problems(data)
    assert line.startswith("controller.U_min: must be an array of 4 numbers") and "(got 0.0)" in line


def test_several_errors_are_all_reported():
    data = mission()
    data["simulation"]["duration"] = 0
    data["payload"]["weight_N"] = -1
    lines = problems(data)
    assert any(l.startswith("simulation.duration:") for l in lines)
    assert any(l.startswith("payload.weight_N:") for l in lines)


def test_wrong_type_and_literal():
    data = mission()
    data["simulation"]["plant"] = "flat"
    (line,) = problems(data)
    assert line.startswith("simulation.plant:") and "'paper' or 'rigid'" in line


def test_constraints_mode_is_box_or_rotor():
    data = mission()
    data["controller"]["constraints"] = "rotor"
    assert parse_scenario(data, "test.toml").controller.constraints == "rotor"
    data["controller"]["constraints"] = "qp"
    (line,) = problems(data)
    assert line.startswith("controller.constraints:") and "'box' or 'rotor'" in line


def test_bounds_must_be_ordered():
    data = mission()
    data["controller"]["U_min"] = [13.0, -3.0, -3.0, -0.15]
    (line,) = problems(data)
    assert line.startswith("controller:") and "U_min[0]" in line


def test_setpoints_must_start_at_zero_and_increase():
    data = mission()
    data["setpoints"][0]["t"] = 1.0
    assert any("t = 0" in l for l in problems(data))
    data = mission()
    data["setpoints"][2]["t"] = 5.0
    assert any("increase" in l for l in problems(data))


def test_missing_setpoints():
    data = mission()
    del data["setpoints"]
    (line,) = problems(data)
    assert line.startswith("setpoints: required")


def test_dt_control_multiple_of_dt_plant():
    data = mission()
    data["simulation"]["dt_control"] = 0.015
    (line,) = problems(data)
    assert line.startswith("simulation:") and "whole multiple" in line


def test_mass_payload_needs_rigid_plant():
    data = mission()
    data["payload"] = {"kind": "mass", "mass_kg": 0.6, "release_time": 20.0}
    assert any("rigid" in l for l in problems(data))
    data["simulation"]["plant"] = "rigid"
    data["simulation"]["dt_plant"] = 0.001
    sc = parse_scenario(copy.deepcopy(data))
    assert sc.payload_weight == pytest.approx(0.6 * 9.81)


def test_defaults_are_the_papers():
    sc = parse_scenario({"setpoints": [{"t": 0, "z": 1}]})
    assert sc.vehicle.mass == 0.65 and sc.vehicle.inertia == (7.5e-3, 7.5e-3, 13.3e-3)
    assert sc.controller.attitude.h == 0.1 and sc.controller.altitude.h == 0.5
    assert sc.controller.position.h == 1.0
    assert sc.controller.reference.omega_z == 0.5 and sc.controller.reference.omega_xy == 2.0
    assert sc.simulation.plant_dt == 0.01
    assert sc.model_value("mass") == 0.65


def test_noise_variance_or_sigma():
    assert parse_scenario({"noise": {"sigma": 0.2}, "setpoints": [{"t": 0}]}).noise.sigmas() \
        == pytest.approx([0.2] * 12)
    with pytest.raises(ScenarioError):
        parse_scenario({"noise": {"sigma": 0.2, "variance": 0.04}, "setpoints": [{"t": 0}]})


def test_bad_toml_and_missing_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation\nplant = 1\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "absent.toml")
