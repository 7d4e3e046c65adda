"""osampc reproduce (issue 3): numbers of the report come from the runs' summaries; fig2's
steady-state error against its analytic value; the mission's ||E|| inside the certificate;
the closed-loop poles (OUT/poles.json) against the design, and the report's from that file."""

import json
import shutil
from pathlib import Path

import pytest

from osampc.reproduce import report as R
from osampc.reproduce.runner import load_poles, load_summaries, reproduce, run_all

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


def test_poles_of_the_simulated_loop_against_the_design(out):
    """At 1 kHz every channel is on the law's poles (as test_closed_loop_poles.py); at 100 Hz
    sampling moves the attitude ~10x more; the cascade's position pair is off -(1 +- j)/h_p."""
    P = load_poles(out)
    ch = {c["key"]: c for c in P["channels"]}
    assert set(ch) == {"roll", "pitch", "yaw", "altitude_2b", "altitude_2a", "position_x"}
    assert P["rates_hz"] == [100.0, 1000.0]
    for c in ch.values():
        slow_rate, fast_rate = c["simulated"]
        assert fast_rate["rel_diff_to_law"] < 0.02, c["key"]
        assert slow_rate["rel_diff_to_law"] > 3 * fast_rate["rel_diff_to_law"], c["key"]
        assert len(fast_rate["poles"]) == len(c["law_poles"]) == len(c["states"])
    by_rate = P["summary"]["attitude_rel_diff_by_rate"]
    assert 0.02 < by_rate[0]["max_rel_diff_to_law"] < 0.1
    assert by_rate[1]["max_rel_diff_to_law"] < 0.01
    spec_2b = [complex(*z) for z in ch["altitude_2b"]["spec_R0"]]  # model.md §2b: h = 0.5, r_z -> 0
    assert spec_2b == pytest.approx([-3.19, -1.40 - 3.61j, -1.40 + 3.61j], abs=0.01)
    assert 0.1 < P["summary"]["position_pair_offset_to_spec_R0"] < 0.2
    assert P["summary"]["time_scale_ratio"] == pytest.approx(10.0)


def test_report_poles_come_from_poles_json(out, tmp_path):
    """Perturb poles.json, regenerate: the section and the bullet follow."""
    work = tmp_path / "copy"
    shutil.copytree(out, work)
    p = work / "poles.json"
    P = json.loads(p.read_text())
    ch = {c["key"]: c for c in P["channels"]}
    ch["roll"]["simulated"][1]["poles"] = [[-12.345, -6.789], [-12.345, 6.789]]
    ch["roll"]["simulated"][1]["rel_diff_to_law"] = 0.1357
    ch["yaw"]["law_poles"] = [[-7.531, -8.642], [-7.531, 8.642]]
    ch["altitude_2b"]["spec_R0"] = [[-4.321, 0.0], [-2.468, -1.357], [-2.468, 1.357]]
    ch["altitude_2a"]["k"] = 0.54321
    ch["position_x"]["simulated"][0]["poles"] = [[-9.0, -9.0], [-9.0, 9.0],
                                                  [-2.222, -3.333], [-2.222, 3.333]]
    P["summary"]["attitude_rel_diff_by_rate"][0]["max_rel_diff_to_law"] = 0.9876
    P["summary"]["attitude_rel_diff_by_rate"][1]["max_rel_diff_to_law"] = 0.00123
    P["summary"]["position_slow_pair"] = [-5.555, 6.666]
    P["summary"]["position_pair_offset_to_spec_R0"] = 0.4444
    P["summary"]["time_scale_ratio"] = 77.0
    p.write_text(json.dumps(P))
    R.write_report(work)
    md = (work / "report.md").read_text()
    html = (work / "report.html").read_text()
    for text in ("-12.345 ± 6.789j", "13.57 %", "-7.531 ± 8.642j", "-4.321, -2.468 ± 1.357j",
                 "0.54321", "-2.222 ± 3.333j at 100 Hz", "98.76 %", "0.12 %",
                 "-5.555 ± 6.666j, 44.44 % off", "77×"):
        assert text in md, text
        assert text in html, text
    # the bullet of "Where the paper cannot be right" too
    bullet = md[md.index("Where the paper cannot be right"):]
    assert "77×" in bullet and "44.44 %" in bullet and "-2.222 ± 3.333j" in bullet
    orig = (out / "report.md").read_text()
    for text in ("-12.345", "98.76 %", "77×"):
        assert text not in orig


def test_report_has_the_required_sections(out):
    md = (out / "report.md").read_text()
    for h in ("Fig. 2", "Fig. 3", "Fig. 5", "Fig. 6", "Fig. 7", "windup",
              "Stability certificate", "Closed-loop poles: the design against the simulated loop",
              "Where the paper cannot be right", "What we changed"):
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


def test_report_comparison_words_follow_the_numbers(out, tmp_path):
    """The verdicts of the prose are decided from the files: flip the numbers, the words flip."""
    md = (out / "report.md").read_text()
    assert "**We get:** it cannot." in md and "the bound is very conservative" in md
    assert "The simulated error stays inside the bound" in md
    work = tmp_path / "copy"
    shutil.copytree(out, work)
    p = work / "runs" / "paper-fig6" / "summary.json"
    s = json.loads(p.read_text())
    s["reproduction"]["scenario_numbers"]["margin_N"] = 0.5
    p.write_text(json.dumps(s))
    p = work / "runs" / "paper-mission-feasible" / "summary.json"
    s = json.loads(p.read_text())
    s["payload_releases"][0]["delivered"] = False
    p.write_text(json.dumps(s))
    p = work / "certificate" / "paper-mission-feasible.json"
    c = json.loads(p.read_text())
    c["check"]["inside"] = False
    c["check"]["ratio_bound_over_max"] = 1.5
    p.write_text(json.dumps(c))
    R.write_report(work)
    md = (work / "report.md").read_text()
    assert "**We get:** it can." in md and "0.50 N less than U1_max" in md
    assert "The simulated error leaves the bound" in md
    assert "the bound is close to the simulated error" in md
    assert "blue) misses the target with" in md
