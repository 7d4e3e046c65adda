"""osampc reproduce (issue 3): numbers of the report come from the runs' summaries; fig2's
steady-state error against its analytic value; the mission's ||E|| inside the certificate."""

import json
import shutil
from pathlib import Path

import pytest

from osampc.reproduce import report as R
from osampc.reproduce.runner import load_summaries, reproduce, run_all

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    d = tmp_path_factory.mktemp("reproduce")
    reproduce(d, scenario_dir=SCENARIOS, figures=False)
    return d


def test_every_run_has_timeseries_and_summary(out):
    names = {"paper-fig2", "paper-fig2-integral", "paper-mission", "paper-mission-feasible",
             "paper-fig6", "paper-fig6-feasible", "windup-aw-off", "windup-aw-on"}
    assert set(load_summaries(out)) == names
    for n in names:
        assert (out / "runs" / n / "timeseries.csv").stat().st_size > 0
        s = json.loads((out / "runs" / n / "summary.json").read_text())
        assert "reproduction" in s and "tracking_error" in s and "feasibility" in s
    assert (out / "report.md").exists() and (out / "report.html").exists()


def test_fig2_steady_state_matches_analytic_within_2_percent(out):
    rep = load_summaries(out)["paper-fig2"]["reproduction"]
    sim = rep["steady_state_before_drop"]["mean_m"]
    ana = rep["analytic_steady_state"]["e_ss_m"]
    assert abs(sim - ana) <= 0.02 * abs(ana)
    assert rep["steady_state_relative_difference"] == pytest.approx(abs(sim - ana) / abs(ana))
    md = (out / "report.md").read_text()
    assert f"{ana:+.4f} m" in md and f"{sim:+.4f} m" in md


def test_mission_error_inside_the_ultimate_bound(out):
    cert = json.loads((out / "certificate" / "paper-mission-feasible.json").read_text())
    ck = cert["check"]
    assert ck["inside"]
    assert ck["max_norm_E_after_transient"] <= cert["ultimate_bound"]
    assert ck["max_norm_E_after_transient"] <= cert["l1_peak_bound_norm"]
    assert load_summaries(out)["paper-mission-feasible"]["reproduction"]["certificate"] == ck


def test_report_numbers_come_from_the_summaries(out, tmp_path):
    """Perturb values in the summaries and the certificate, regenerate: the report follows."""
    work = tmp_path / "copy"
    shutil.copytree(out, work)
    p = work / "runs" / "paper-fig2" / "summary.json"
    s = json.loads(p.read_text())
    s["reproduction"]["steady_state_before_drop"]["mean_m"] = -9.87654
    s["reproduction"]["analytic_steady_state"]["e_ss_m"] = -7.65432
    s["reproduction"]["steady_state_relative_difference"] = 0.4321
    p.write_text(json.dumps(s))
    p = work / "runs" / "windup-aw-off" / "summary.json"
    s = json.loads(p.read_text())
    s["reproduction"]["after_drop"]["z_max_m"] = 123.45
    p.write_text(json.dumps(s))
    p = work / "runs" / "paper-mission-feasible" / "summary.json"
    s = json.loads(p.read_text())
    s["payload_releases"][0]["error_to_target_m"] = 0.777
    p.write_text(json.dumps(s))
    p = work / "certificate" / "paper-mission-feasible.json"
    c = json.loads(p.read_text())
    c["ultimate_bound"] = 4242.0
    p.write_text(json.dumps(c))
    R.write_report(work)
    md = (work / "report.md").read_text()
    html = (work / "report.html").read_text()
    for text in ("-9.8765 m", "-7.6543 m", "43.210 %", "123.45 m", "+0.777 m", "4242"):
        assert text in md, text
        assert text in html, text
    orig = (out / "report.md").read_text()
    assert "-9.8765" not in orig and "4242" not in orig


def test_report_has_the_required_sections(out):
    md = (out / "report.md").read_text()
    for h in ("Fig. 2", "Fig. 3", "Fig. 5", "Fig. 6", "Fig. 7", "windup",
              "Stability certificate", "Where the paper cannot be right", "What we changed"):
        assert h in md, h
    assert "INFEASIBLE" in md  # the feasibility check's verdict for the paper's mission


def test_windup_pair_shows_the_effect(out):
    S = load_summaries(out)
    off, on = S["windup-aw-off"]["reproduction"], S["windup-aw-on"]["reproduction"]
    assert off["saturation"]["U1"]["longest_at_upper_s"] > 3.0  # saturated for several seconds
    assert off["after_drop"]["overshoot_above_target_m"] > 10 * on["after_drop"]["overshoot_above_target_m"]
    assert S["windup-aw-on"]["payload_releases"][0]["delivered"]


def test_figures_are_written(tmp_path):
    from osampc.reproduce import figures as F
    runs = run_all(tmp_path, SCENARIOS)
    F.all_figures(runs, tmp_path / "figures")
    for stem in R.FIGURES.values():
        png = tmp_path / "figures" / f"{stem}.png"
        assert png.stat().st_size > 10_000
        assert (tmp_path / "figures" / f"{stem}.svg").exists()
    R.write_report(tmp_path)
    assert (tmp_path / "report.html").read_text().count("data:image/png;base64,") == len(R.FIGURES)
