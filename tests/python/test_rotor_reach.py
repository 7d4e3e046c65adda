"""Issue 14: `check` warns when a box-mode U bound lies outside what the rotors can deliver.
The reachable ranges come from the C core (rotor_reach.rotor_range); here they are checked
against the closed form of each layout's mixer (model.md §1, mixer.h): with w = omega^2 in
[wl, wh] and dw = wh - wl,
  U1 in [4 alpha wl, 4 alpha wh];
  U2, U3 in +-alpha dw (plus: one rotor on each side of the axis, at l), +-sqrt(2) alpha dw
  (x: two rotors on each side, at l / sqrt(2));
  U4 in +-2 beta dw (two rotors spin each way)."""

from __future__ import annotations

import math

import pytest

from osampc.cli import main
from osampc.rotor_reach import box_warnings, rotor_range
from osampc.scenario import load_scenario, parse_scenario

REACH = "what the rotors can deliver"


@pytest.mark.parametrize("layout, lateral", [("plus", 1.0), ("x", math.sqrt(2.0))])
def test_the_ranges_are_the_mixer_s_closed_form(layout, lateral):
    omega_min, omega_max, alpha, beta = 50.0, 400.0, 2.9e-5, 8.1e-7
    sc = parse_scenario({
        "vehicle": {"layout": layout, "omega_min": omega_min, "omega_max": omega_max,
                    "thrust_factor": alpha, "drag_factor": beta, "arm_length": 0.17},
        # the controller's model differs: the range is the true vehicle's
        "model": {"thrust_factor": 2 * alpha, "layout": "plus"},
        "controller": {"omega_max": 300.0},
        "setpoints": [{"t": 0.0}]})
    wl, wh = omega_min**2, omega_max**2
    lo, hi = rotor_range(sc)
    expected_hi = [4 * alpha * wh, lateral * alpha * (wh - wl), lateral * alpha * (wh - wl),
                   2 * beta * (wh - wl)]
    expected_lo = [4 * alpha * wl] + [-x for x in expected_hi[1:]]
    assert hi == pytest.approx(expected_hi, rel=1e-12)
    assert lo == pytest.approx(expected_lo, rel=1e-12)


def test_check_warns_about_the_paper_mission_s_yaw_bound(capsys):
    """The paper's U4 bound, 0.15 N m, is above 2 beta omega_max^2 = 0.1438 N m."""
    main(["check", "scenarios/paper-mission.toml"])
    err = [line for line in capsys.readouterr().err.splitlines() if REACH in line]
    assert len(err) == 2, err
    assert err[0].startswith("warning: controller.U_max[3] = 0.15 is above")
    assert err[1].startswith("warning: controller.U_min[3] = -0.15 is below")
    sc = load_scenario("scenarios/paper-mission.toml")
    limit = 2 * sc.vehicle.drag_factor * sc.vehicle.omega_max**2
    assert f"U4 in [{-limit:.4g}, {limit:.4g}]" in err[0] and "0.1438" in err[0]


def test_check_warns_about_each_bound_of_an_unbounded_box():
    sc = load_scenario("scenarios/paper-fig2.toml")  # the paper's +-1000 box
    lines = box_warnings(sc)
    assert [line.split(" = ")[0] for line in lines] == [
        f"controller.U_{side}[{k}]" for k in range(4) for side in ("max", "min")]


@pytest.mark.parametrize("path", ["scenarios/paper-mission-feasible.toml",
                                  "scenarios/heavy-lateral-box.toml",
                                  "scenarios/heavy-lateral-rotor.toml"])
def test_no_warning_when_every_bound_is_within_reach(path, capsys):
    """paper-mission-feasible: U1 <= 15 N of 15.006 N, U2, U3 +-3 N of +-3.751 N, U4
    +-0.15 N m of +-0.18 N m. (Rotor mode never warns: the rotor box is the constraint.)"""
    main(["check", path])
    assert REACH not in capsys.readouterr().err
    assert box_warnings(load_scenario(path)) == []


def test_only_bounds_written_in_the_file_are_warned_about():
    """The defaults are the paper's, whose U4 bound its own rotors cannot reach."""
    base = {"setpoints": [{"t": 0.0}]}
    assert box_warnings(parse_scenario(base)) == []
    lines = box_warnings(parse_scenario({**base, "controller": {"U_max": [12, 3, 3, 0.15]}}))
    assert len(lines) == 1 and lines[0].startswith("controller.U_max[3] = 0.15 is above")
