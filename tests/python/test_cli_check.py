"""`osampc check` (issue 2): feasibility in plain words, before any run."""

from pathlib import Path

import pytest

from osampc.cli import EXIT_INFEASIBLE, EXIT_INVALID, EXIT_OK, main
from osampc.feasibility import check_feasibility
from osampc.wind import turbulence_bound, wind_force
from osampc.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def run_check(capsys, name):
    rc = main(["check", str(SCENARIOS / f"{name}.toml")])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_paper_mission_is_infeasible_12_00_vs_12_38(capsys):
    rc, out, _ = run_check(capsys, "paper-mission")
    assert rc == EXIT_INFEASIBLE
    assert "12.00 N < 12.38 N" in out
    assert "INFEASIBLE" in out and "cannot hold its altitude" in out


def test_paper_mission_feasible_is_feasible(capsys):
    rc, out, _ = run_check(capsys, "paper-mission-feasible")
    assert rc == EXIT_OK
    assert "INFEASIBLE" not in out and "feasible" in out


def test_fig6_is_infeasible_11_80_vs_14_38(capsys):
    rc, out, _ = run_check(capsys, "paper-fig6")
    assert rc == EXIT_INFEASIBLE
    assert "11.80 N < 14.38 N" in out


@pytest.mark.parametrize("name", ["paper-fig2", "paper-fig2-integral"])
def test_fig2_unbounded_is_feasible(capsys, name):
    rc, _, _ = run_check(capsys, name)
    assert rc == EXIT_OK


def test_report_numbers():
    rep = check_feasibility(load_scenario(SCENARIOS / "paper-mission.toml"))
    hover = next(c for c in rep.checks if c.name == "hover_thrust")
    assert hover.needed == pytest.approx(0.65 * 9.81 + 6.0) and hover.available == 12.0
    assert not rep.feasible
    rotor = next(c for c in rep.checks if c.name == "hover_rotor_speed")
    assert rotor.needed == pytest.approx(((0.65 * 9.81 + 6.0) / (4 * 3.13e-5)) ** 0.5)
    assert not rotor.ok                      # 314.4 rad/s > 309.6 rad/s
    feas = check_feasibility(load_scenario(SCENARIOS / "paper-mission-feasible.toml"))
    wind = next(c for c in feas.checks if c.name == "wind_worst_thrust")
    # worst F_z while the payload is on is about -2.1 N (2 cos(pi t/10) + 0.1 sin(4 pi t) near t = 10)
    assert wind.needed == pytest.approx(0.65 * 9.81 + 6.0 + 2.0985, abs=0.01)
    assert feas.feasible


def test_wind_formula():
    """wind.wind_force is the simulator's wind (model.md §1c values worked by hand)."""
    sc = load_scenario(SCENARIOS / "paper-mission.toml")
    F = wind_force(sc, [0.0, 3.0, 5.0]) / sc.wind.scale
    assert F[1] == pytest.approx([0.5 + 0.01 * 0.80901699, 0.5, 2 * 0.58778525], rel=1e-6)
    assert F[2][:2] == pytest.approx([0.01 * 1.0, 0.0], abs=1e-12)   # step over after 4 s


def _with_wind(table: str, tmp_path):
    text = (SCENARIOS / "paper-mission-feasible.toml").read_text()
    start = text.index("[wind]")
    end = text.find("\n[", start + 1)
    path = tmp_path / "wind.toml"
    path.write_text(text[:start] + table + (text[end:] if end >= 0 else ""))
    return load_scenario(path)


def test_gust_enters_the_thrust_check(tmp_path):
    """A 4 N downward gust at t = 2..3 s (payload on): the worst case is its peak, 4 N over
    M g + L; the paper's wind formula would have given another number."""
    sc = _with_wind('[wind]\nmodel = "gust"\ngust_amplitude = [0.0, 0.0, -4.0]\n'
                    'gust_start = 2.0\ngust_duration = 1.0\n', tmp_path)
    peak = wind_force(sc, [2.5])[0]
    assert peak == pytest.approx([0.0, 0.0, -4.0 * sc.wind.scale], abs=1e-12)
    check = {c.name: c for c in check_feasibility(sc).checks}["wind_worst_thrust"]
    Mg_L = sc.vehicle.mass * sc.vehicle.gravity + sc.payload_weight
    assert check.needed == pytest.approx(Mg_L + 4.0 * sc.wind.scale, abs=1e-9)
    assert "t = 2.50 s" in check.message


def test_turbulence_is_bounded_at_3_sigma(tmp_path):
    sc = _with_wind('[wind]\nmodel = "turbulence"\nturbulence_tau = 0.5\n'
                    'turbulence_sigma = [0.3, 0.3, 0.5]\n', tmp_path)
    check = {c.name: c for c in check_feasibility(sc).checks}["wind_worst_thrust"]
    Mg_L = sc.vehicle.mass * sc.vehicle.gravity + sc.payload_weight
    assert check.needed == pytest.approx(Mg_L + 3.0 * 0.5 * sc.wind.scale, abs=1e-9)
    assert "3 sigma" in check.message
    assert turbulence_bound(sc, 3.0)[2] == pytest.approx(1.5 * sc.wind.scale)


def test_invalid_file_names_the_field(capsys, tmp_path):
    text = (SCENARIOS / "paper-mission.toml").read_text().replace(
        "[wind]\n", "[wind]\ngust = 3\n")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    rc = main(["check", str(bad)])
    err = capsys.readouterr().err
    assert rc == EXIT_INVALID
    assert "wind.gust: unknown key" in err


def test_out_of_range_exit_code(capsys, tmp_path):
    text = (SCENARIOS / "paper-mission.toml").read_text().replace(
        "duration = 40.0", "duration = -40.0")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["check", str(bad)]) == EXIT_INVALID
    assert "simulation.duration" in capsys.readouterr().err
