"""Issue 14, one error path: every user error of the command line is one line on stderr
naming the field (or argument) and the allowed range or the reason, with exit code 2 for
invalid input and 3 for an infeasible check, and never a traceback. The API checks its
arguments (seed, n_vehicles, chunk_ticks, memory) up front. Arbitrary bytes loaded as a
scenario or campaign file only ever give the validation error."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sizes import scaled

from osampc.campaign.spec import CampaignError, load_campaign
from osampc.cli import main
from osampc.scenario import ScenarioError, load_scenario, parse_scenario
from osampc.simulate import Simulator, simulate

SP = "\n[[setpoints]]\nt = 0\nz = 1\n"
FEASIBLE = "scenarios/paper-mission-feasible.toml"

# name -> TOML text of a scenario file that is invalid in one field
BAD_FILES = {
    "mass_string": '[vehicle]\nmass = "0.65"\n' + SP,
    "integral_string": '[controller.altitude]\nintegral = "yes"\n' + SP,
    "integral_int": "[controller.altitude]\nintegral = 1\n" + SP,
    "seed_string": '[simulation]\nseed = "7"\n' + SP,
    "seed_negative": "[simulation]\nseed = -1\n" + SP,
    "ground_int": "[simulation]\nground = 1\n" + SP,
    "name_int": "name = 3\n" + SP,
    "mass_negative": "[vehicle]\nmass = -1\n" + SP,
    "mass_nan": "[vehicle]\nmass = nan\n" + SP,
    "unknown_key": '[vehicle]\ncolour = "red"\n' + SP,
    "unknown_table": "[foo]\nx = 1\n" + SP,
    "no_setpoints": "[vehicle]\nmass = 1\n",
    "first_setpoint_late": "[[setpoints]]\nt = 1\n",
    "setpoints_decreasing": "[[setpoints]]\nt = 0\n[[setpoints]]\nt = 2\n[[setpoints]]\nt = 1\n",
    "yaw_out_of_range": "[[setpoints]]\nt = 0\nyaw = 4\n",
    "yaw_string": '[[setpoints]]\nt = 0\nyaw = "0"\n',
    "dt_not_multiple": "[simulation]\ndt_control = 0.015\ndt_plant = 0.01\n" + SP,
    "duration_zero": "[simulation]\nduration = 0\n" + SP,
    "plant_unknown": '[simulation]\nplant = "foo"\n' + SP,
    "inertia_short": "[vehicle]\ninertia = [1, 2]\n" + SP,
    "inertia_string": '[vehicle]\ninertia = "abc"\n' + SP,
    "u_min_above_max": "[controller]\nU_min = [5, -1, -1, -1]\nU_max = [4, 1, 1, 1]\n" + SP,
    "gust_missing": '[wind]\nmodel = "gust"\n' + SP,
    "noise_both": "[noise]\nvariance = 1\nsigma = 1\n" + SP,
    "mass_payload_paper": '[payload]\nkind = "mass"\nmass_kg = 0.1\n' + SP,
    "garbage": "garbage [[[\n",
}
BINARY = bytes(range(256))


@pytest.fixture
def files(tmp_path):
    paths = {}
    for name, text in BAD_FILES.items():
        paths[name] = tmp_path / f"{name}.toml"
        paths[name].write_text(text, encoding="utf-8")
    paths["binary"] = tmp_path / "binary.toml"
    paths["binary"].write_bytes(BINARY)
    paths["a_file"] = tmp_path / "a_file"
    paths["a_file"].write_text("x")
    paths["dir"] = tmp_path
    return paths


# (id, argv with {name} for a path of `files`, exit code, text the one stderr line contains)
CASES = [
    # the cases of issue 14
    ("binary_file", ["check", "{binary}"], 2, "not a UTF-8 text file"),
    ("out_is_file", ["run", FEASIBLE, "--out", "{a_file}"], 2, "--out"),
    ("out_read_only", ["run", FEASIBLE, "--out", "/proc/osampc-out"], 2, "--out"),
    ("out_under_file", ["run", FEASIBLE, "--out", "{a_file}/sub"], 2, "--out"),
    ("bound_theta_2", ["bound", FEASIBLE, "--theta", "2"], 2, "--theta"),
    ("reproduce_out_file", ["reproduce", "--out", "{a_file}"], 2, "--out"),
    ("check_garbage", ["check", "{garbage}"], 2, "not valid TOML"),
    ("compare_invalid", ["compare", "--scenarios", "{mass_string}"], 2, "vehicle.mass"),
    ("compare_missing", ["compare", "--scenarios", "/nonexistent.toml"], 2, "cannot read file"),
    ("reproduce_scenarios_missing", ["reproduce", "--scenarios", "/nonexistent"], 2,
     "--scenarios"),
    ("compare_controller_foo", ["compare", "--scenarios", FEASIBLE, "--controllers", "foo"], 2,
     "foo"),
    ("seed_2_70", ["run", FEASIBLE, "--seed", str(2**70)], 2, "--seed"),
    ("seed_minus_1", ["run", FEASIBLE, "--seed", "-1"], 2, "--seed"),
    ("mass_string", ["check", "{mass_string}"], 2, "vehicle.mass"),
    ("integral_string", ["check", "{integral_string}"], 2, "controller.altitude.integral"),
    ("integral_int", ["check", "{integral_int}"], 2, "controller.altitude.integral"),
    ("seed_string", ["check", "{seed_string}"], 2, "simulation.seed"),
    # our own
    ("seed_negative_file", ["check", "{seed_negative}"], 2, "simulation.seed"),
    ("ground_int", ["check", "{ground_int}"], 2, "simulation.ground"),
    ("name_int", ["check", "{name_int}"], 2, "name"),
    ("mass_negative", ["check", "{mass_negative}"], 2, "vehicle.mass"),
    ("mass_nan", ["check", "{mass_nan}"], 2, "vehicle.mass"),
    ("unknown_key", ["check", "{unknown_key}"], 2, "vehicle.colour"),
    ("unknown_table", ["check", "{unknown_table}"], 2, "foo"),
    ("no_setpoints", ["check", "{no_setpoints}"], 2, "setpoints"),
    ("first_setpoint_late", ["check", "{first_setpoint_late}"], 2, "setpoints"),
    ("setpoints_decreasing", ["check", "{setpoints_decreasing}"], 2, "setpoints"),
    ("yaw_out_of_range", ["check", "{yaw_out_of_range}"], 2, "setpoints[0].yaw"),
    ("yaw_string", ["check", "{yaw_string}"], 2, "setpoints[0].yaw"),
    ("dt_not_multiple", ["check", "{dt_not_multiple}"], 2, "dt_control"),
    ("duration_zero", ["check", "{duration_zero}"], 2, "simulation.duration"),
    ("plant_unknown", ["check", "{plant_unknown}"], 2, "simulation.plant"),
    ("inertia_short", ["check", "{inertia_short}"], 2, "vehicle.inertia"),
    ("inertia_string", ["check", "{inertia_string}"], 2, "vehicle.inertia"),
    ("u_min_above_max", ["check", "{u_min_above_max}"], 2, "U_min"),
    ("gust_missing", ["check", "{gust_missing}"], 2, "gust_amplitude"),
    ("noise_both", ["check", "{noise_both}"], 2, "variance"),
    ("mass_payload_paper", ["check", "{mass_payload_paper}"], 2, "payload.kind"),
    ("check_missing_file", ["check", "/nonexistent.toml"], 2, "cannot read file"),
    ("check_directory", ["check", "{dir}"], 2, "cannot read file"),
    ("run_binary", ["run", "{binary}"], 2, "not a UTF-8 text file"),
    ("bound_binary", ["bound", "{binary}"], 2, "not a UTF-8 text file"),
    ("seed_not_integer", ["run", FEASIBLE, "--seed", "abc"], 2, "--seed"),
    ("seed_2_64", ["run", FEASIBLE, "--seed", str(2**64)], 2, "--seed"),
    ("run_controller_foo", ["run", FEASIBLE, "--controller", "foo"], 2, "--controller"),
    ("compare_jobs_0", ["compare", "--scenarios", FEASIBLE, "--jobs", "0"], 2, "--jobs"),
    ("compare_seed_minus_1", ["compare", "--scenarios", FEASIBLE, "--seed", "-1"], 2, "--seed"),
    ("bound_theta_0", ["bound", FEASIBLE, "--theta", "0"], 2, "--theta"),
    ("bound_theta_text", ["bound", FEASIBLE, "--theta", "abc"], 2, "--theta"),
    ("campaign_binary", ["campaign", "{binary}", "--out", "{dir}/c"], 2, "not a UTF-8 text file"),
    ("campaign_runs_0_missing", ["campaign", "/nonexistent.toml", "--out", "{dir}/c"], 2,
     "cannot read file"),
    ("unknown_command", ["fly"], 2, "invalid choice"),
]


@pytest.mark.parametrize("argv, code, field", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_user_error_is_one_line(argv, code, field, files, capsys):
    argv = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == code, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert field in lines[0]
    assert "Traceback" not in err


def test_infeasible_check_exits_3(capsys):
    assert main(["check", "scenarios/paper-mission.toml"]) == 3
    assert "INFEASIBLE" in capsys.readouterr().out


def test_debug_shows_the_traceback(files, capsys):
    assert main(["--debug", "check", str(files["mass_string"])]) == 2
    err = capsys.readouterr().err
    assert "vehicle.mass" in err.splitlines()[0]
    assert "Traceback" in err


def test_suspicious_input_warns_but_runs(tmp_path, capsys):
    path = tmp_path / "late.toml"
    path.write_text("[simulation]\nduration = 5\n[payload]\nweight_N = 1.0\nrelease_time = 7\n"
                    "[[setpoints]]\nt = 0\nz = 1\n[[setpoints]]\nt = 6\nz = 2\n")
    assert main(["check", str(path)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2
    assert err[0].startswith("warning: payload.release_time = 7 s")
    assert err[1].startswith("warning: setpoints[1].t = 6 s")


def test_large_log_warns():
    sc = parse_scenario({"simulation": {"duration": 1e5, "dt_control": 0.01, "dt_plant": 0.01},
                         "setpoints": [{"t": 0}]})
    (line,) = sc.warnings()
    assert "simulation.duration" in line and "GiB" in line
    assert parse_scenario({"setpoints": [{"t": 0}]}).warnings() == []


def test_ints_are_floats_and_arrays_are_tuples():
    sc = parse_scenario({"vehicle": {"mass": 1, "inertia": [1, 2, 3]}, "setpoints": [{"t": 0}]})
    assert sc.vehicle.mass == 1.0 and sc.vehicle.inertia == (1, 2, 3)


@pytest.fixture(scope="module")
def short_scenario():
    return parse_scenario({"simulation": {"duration": 0.05}, "setpoints": [{"t": 0}]})


@pytest.mark.parametrize("kwargs, error, name", [
    ({"chunk_ticks": 0}, ValueError, "chunk_ticks"),
    ({"chunk_ticks": -1}, ValueError, "chunk_ticks"),
    ({"chunk_ticks": 2.5}, TypeError, "chunk_ticks"),
    ({"n_vehicles": 3.5}, TypeError, "n_vehicles"),
    ({"n_vehicles": "10"}, TypeError, "n_vehicles"),
    ({"n_vehicles": None}, TypeError, "n_vehicles"),
    ({"n_vehicles": 0}, ValueError, "n_vehicles"),
    ({"n_vehicles": True}, TypeError, "n_vehicles"),
    ({"seed": 2**70}, ValueError, "[0, 2^64)"),
    ({"seed": -1}, ValueError, "[0, 2^64)"),
    ({"seed": "7"}, TypeError, "seed"),
])
def test_simulate_checks_its_arguments(short_scenario, kwargs, error, name):
    with pytest.raises(error, match=name.replace("[", r"\[").replace(")", r"\)")
                       .replace("^", r"\^")):
        simulate(short_scenario, **kwargs)


def test_simulator_refuses_what_memory_cannot_hold(short_scenario):
    with pytest.raises(ValueError, match=r"n_vehicles = 10000000 would need [0-9.]+ GiB .*limit 4 GiB"):
        Simulator(short_scenario, 10**7)
    with pytest.raises(ValueError, match="seed"):
        Simulator(short_scenario, 1, seed=2**64)


@settings(max_examples=scaled(300), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400))
def test_arbitrary_bytes_give_only_the_validation_error(tmp_path, data):
    path = tmp_path / "fuzz.toml"
    path.write_bytes(data)
    try:
        load_scenario(path)
    except ScenarioError:
        pass
    try:
        load_campaign(path)
    except CampaignError:
        pass


@settings(max_examples=scaled(200), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(alphabet="[]=\"'.,0123456789 \nabtxyzsetpoins_", max_size=200))
def test_toml_like_text_gives_only_the_validation_error(tmp_path, text):
    path = tmp_path / "fuzz.toml"
    path.write_text(text, encoding="utf-8")
    try:
        load_scenario(path)
    except ScenarioError:
        pass
