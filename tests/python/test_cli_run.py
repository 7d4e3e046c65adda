"""`osampc run` (issue 2): timeseries.csv with the required columns, one row per
controller tick, summary.json with its fields, same seed -> identical CSV."""

import csv
import json
from pathlib import Path

import pytest

from osampc.cli import EXIT_OK, main

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

REQUIRED_COLUMNS = ("t,x,y,z,vx,vy,vz,phi,theta,psi,phi_dot,theta_dot,psi_dot,x_ref,y_ref,"
                    "z_ref,phi_ref,theta_ref,psi_ref,U1,U2,U3,U4,w1,w2,w3,w4,payload,"
                    "Fx,Fy,Fz").split(",")

SUMMARY_KEYS = ["tracking_error", "payload_releases", "z_settling_time_s", "control_effort",
                "fraction_at_bound", "rotor_speed", "min_altitude_m", "feasibility", "seed",
                "osampc_version", "wall_time_s"]


@pytest.fixture(scope="module")
def feasible_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("feasible")
    assert main(["run", str(SCENARIOS / "paper-mission-feasible.toml"), "--out", str(out)]) \
        == EXIT_OK
    return out


def test_csv_has_required_columns_and_one_row_per_tick(feasible_run):
    with open(feasible_run / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    for col in REQUIRED_COLUMNS:
        assert col in header, col
    assert len(rows) - 1 == 4000                      # 40 s at 100 Hz
    t = [float(r[0]) for r in rows[1:]]
    assert t[0] == 0.0 and t[1] == pytest.approx(0.01) and t[-1] == pytest.approx(39.99)
    payload = [float(r[header.index("payload")]) for r in rows[1:]]
    assert payload[0] == pytest.approx(6.0) and payload[-1] == 0.0


def test_summary_fields(feasible_run):
    s = json.loads((feasible_run / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in s, key
    assert set(s["tracking_error"]) == {"x", "y", "z", "phi", "theta", "psi"}
    assert set(s["control_effort"]) == {"U1", "U2", "U3", "U4"}
    assert s["feasibility"]["feasible"] is True
    (release,) = s["payload_releases"]
    assert release["time_s"] == 20.0 and release["z_target"] == 4.0
    assert release["tolerance_m"] == 0.05 and isinstance(release["delivered"], bool)
    assert s["seed"] == 1


def test_infeasible_run_warns_and_reports(tmp_path, capsys):
    assert main(["run", str(SCENARIOS / "paper-mission.toml"), "--out", str(tmp_path)]) == EXIT_OK
    out = capsys.readouterr().out
    assert "infeasible" in out.lower() and "12.00 N < 12.38 N" in out
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["feasibility"]["feasible"] is False


def test_same_seed_gives_identical_csv_and_other_seed_differs(tmp_path):
    scenario = str(SCENARIOS / "paper-mission-feasible.toml")
    for name, seed in (("a", 7), ("b", 7), ("c", 8)):
        assert main(["run", scenario, "--out", str(tmp_path / name), "--seed", str(seed)]) == 0
    a = (tmp_path / "a" / "timeseries.csv").read_bytes()
    b = (tmp_path / "b" / "timeseries.csv").read_bytes()
    c = (tmp_path / "c" / "timeseries.csv").read_bytes()
    assert a == b
    assert a != c                                    # the scenario has noise
    assert json.loads((tmp_path / "a" / "summary.json").read_text())["seed"] == 7


def test_csv_is_written_as_the_run_goes(tmp_path, monkeypatch):
    """Each chunk is on disk before the next one is simulated."""
    from osampc import simulate

    seen = []
    original = simulate.CsvLog.write

    def spy(self, chunk):
        original(self, chunk)
        seen.append(len(self.path.read_text().splitlines()) - 1)

    monkeypatch.setattr(simulate.CsvLog, "write", spy)
    assert main(["run", str(SCENARIOS / "paper-fig2.toml"), "--out", str(tmp_path)]) == 0
    assert seen == list(range(simulate.CHUNK_TICKS, 2000 + 1, simulate.CHUNK_TICKS))


def test_simulate_refuses_a_log_that_does_not_fit_before_running():
    from osampc.scenario import load_scenario
    from osampc.simulate import Simulator, simulate

    sc = load_scenario("scenarios/paper-mission-feasible.toml")
    with pytest.raises(ValueError, match="GiB"):
        simulate(sc, n_vehicles=10_000)
    # The same number of vehicles steps fine without a log.
    sim = Simulator(sc, 10_000)
    sim.run(10, log=False)
    assert sim.t == pytest.approx(0.1)


def test_run_with_a_baseline_controller(tmp_path):
    scenario = str(SCENARIOS / "heavy-lateral-box.toml")
    assert main(["run", scenario, "--out", str(tmp_path / "pid"), "--controller", "pid"]) == EXIT_OK
    s = json.loads((tmp_path / "pid" / "summary.json").read_text())
    assert s["controller"] == "pid"
    with open(tmp_path / "pid" / "timeseries.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    # Counted from the log's rotor_excess column, for any controller, above the tolerance.
    tol = s["rotor_limit_violations"]["tolerance_rad_s"]
    assert tol == pytest.approx(1e-6 * 346.2)
    assert s["rotor_limit_violations"]["ticks"] == sum(float(r["rotor_excess"]) > tol for r in rows)
    assert abs(float(rows[-1]["y"]) - 6.0) < 0.1  # the PID flies the lateral step too


def test_rotor_mode_does_not_count_round_off_at_the_bound_as_a_violation(tmp_path):
    """heavy-lateral-rotor: the rotor QP lands on omega_max up to round-off (a few 1e-6 rad/s
    in the log), which the tolerance of metrics.rotor_limit_violations absorbs; box clipping
    asks for rotor speeds that do not exist in many ticks."""
    counts = {}
    for name in ("heavy-lateral-rotor", "heavy-lateral-box"):
        assert main(["run", str(SCENARIOS / f"{name}.toml"), "--out", str(tmp_path / name)]) == EXIT_OK
        v = json.loads((tmp_path / name / "summary.json").read_text())["rotor_limit_violations"]
        counts[name] = v["ticks"]
        if name == "heavy-lateral-rotor":
            assert 0 < v["max_excess_rad_s"] < v["tolerance_rad_s"]
    assert counts["heavy-lateral-rotor"] == 0
    assert counts["heavy-lateral-box"] > 50


def test_run_controller_names_mean_what_compare_means(tmp_path):
    """`run --controller osa` is law 2a with box constraints, as in compare; without
    --controller the scenario's own (here law 2b) flies."""
    from osampc import compare
    from osampc.scenario import load_scenario
    path = SCENARIOS / "bench" / "payload-drop.toml"
    for name in ("osa", "scenario"):
        args = ["run", str(path), "--out", str(tmp_path / name)]
        assert main(args + (["--controller", name] if name != "scenario" else [])) == EXIT_OK
    with open(tmp_path / "osa" / "timeseries.csv", newline="") as f:
        z_osa = [float(r["z"]) for r in csv.DictReader(f)]
    with open(tmp_path / "scenario" / "timeseries.csv", newline="") as f:
        z_own = [float(r["z"]) for r in csv.DictReader(f)]
    ref = compare.run_scenario(load_scenario(path), "osa")
    assert z_osa == pytest.approx(list(ref.arrays["z"]), abs=1e-9)
    # law 2a hovers low with the payload (no integral); the scenario's law 2b does not
    k = int(15.0 / 0.01) - 1
    assert z_osa[k] < 3.5 < z_own[k]


def test_unknown_controller_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", str(SCENARIOS / "paper-fig2.toml"), "--controller", "osa2"])
    assert exc.value.code == 2
    assert main(["compare", "--scenarios", str(SCENARIOS / "paper-fig2.toml"),
                 "--controllers", "pid,osa2"]) == 2
    assert "unknown controller 'osa2'" in capsys.readouterr().err


def test_controllers_lists_the_registry(capsys):
    from osampc import controllers
    assert main(["controllers", "--markdown"]) == EXIT_OK
    out = capsys.readouterr().out
    for name, c in controllers.REGISTRY.items():
        assert f"| {name} | {c.loop} |" in out


def test_a_flight_controller_says_it_turned_the_estimator_on(tmp_path, capsys):
    scenario = str(SCENARIOS / "bench" / "payload-drop.toml")   # no [estimator]
    for name in ("lqr-flight", "lqr"):
        assert main(["run", scenario, "--controller", name, "--out", str(tmp_path / name)]) == 0
        out = " ".join(capsys.readouterr().out.split())
        s = json.loads((tmp_path / name / "summary.json").read_text())
        if name == "lqr-flight":
            assert "lqr-flight flies on the estimate: [estimator] turned on for it" in out
            assert s["flown_on"] == "estimate"
        else:
            assert "turned on" not in out and s["flown_on"] == "measurement"
