"""campaign-report from a dataset alone: summary.json's numbers are the
statistics of the dataset's columns, the worst runs are the largest, each
written as a valid scenario with its drawn parameters and noise seed, and a
second build gives the same summary (the bootstrap is seeded)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from osampc.campaign import chunks, report
from osampc.scenario import load_scenario

BASE = Path(__file__).resolve().parents[2] / "scenarios" / "bench" / "payload-drop.toml"
CONTROLLERS = ("osa-integral", "lqr", "pid")
# faults.flight_fault's texts
FAULTS = {("pid", 5): "rolled over at t = 3.140 s", ("lqr", 7): "stopped at t = 1.250 s: speed",
          ("lqr", 8): "diverged (position error 25.3 m)", ("lqr", 9): "rolled over at t = 2.000 s"}


def _dataset(out: Path, n_runs: int = 240, chunk: int = 80) -> dict:
    rng = np.random.default_rng(11)
    weight = rng.uniform(4.0, 8.0, n_runs)
    seeds = rng.integers(0, 2**63, n_runs, dtype=np.uint64)
    shift = {"osa-integral": 0.0, "lqr": -0.004, "pid": 0.02}
    rows = []
    for c in CONTROLLERS:
        err = rng.normal(shift[c], 0.01, n_runs)
        err[5] = np.nan if c == "pid" else err[5]     # a failed run
        rows.append({"run": np.arange(n_runs, dtype=np.int64), "controller": np.array([c] * n_runs),
                     "seed": seeds, "param.payload.weight_N": weight,
                     "metric.release_error": err, "metric.rmse_z": np.abs(err) + rng.uniform(0, 0.05, n_runs),
                     "metric.drop_dev": 0.3 + 0.05 * weight + rng.normal(0, 0.01, n_runs),
                     "delivered": np.abs(err) <= 0.05, "fault": np.array([FAULTS.get((c, k), "")
                                                                          for k in range(n_runs)])})
    cols = {k: np.concatenate([r[k] for r in rows]) for k in rows[0]}
    (out / "runs").mkdir(parents=True)
    for start in range(0, n_runs, chunk):
        sel = (cols["run"] >= start) & (cols["run"] < start + chunk)
        pq.write_table(pa.table({k: v[sel] for k, v in cols.items()}), out / "runs" / f"chunk-{start:06d}.parquet")
    (out / "campaign.json").write_text(json.dumps({
        "campaign_sha256": "0" * 64, "osampc_version": "test", "seed": 5, "draws": n_runs,
        "controllers": list(CONTROLLERS), "reference": "osa-integral",
        "campaign_text": "", "base_text": BASE.read_text()}))
    return cols


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign")
    cols = _dataset(out)
    report.write_report(out, n_resamples=300)
    return out, cols, json.loads((out / "summary.json").read_text())


def test_summary_numbers_are_the_datasets(built):
    out, cols, s = built
    assert s["n_runs"] == 240 and s["controllers"] == list(CONTROLLERS)
    for c in CONTROLLERS:
        for m in ("metric.release_error", "metric.rmse_z", "metric.drop_dev"):
            v = cols[m][cols["controller"] == c]
            v = v[np.isfinite(v)]
            d = s["metrics"][c][m]
            assert d["n"] == v.size
            assert d["mean"]["value"] == pytest.approx(v.mean(), rel=1e-13)
            assert d["p99"]["value"] == pytest.approx(np.percentile(v, 99), rel=1e-13)
        sel = cols["controller"] == c
        size = np.abs(cols["metric.release_error"][sel])
        size = size[np.isfinite(size)]
        assert s["delivery"][c]["n"] == size.size
        assert s["delivery"][c]["p99"]["value"] == pytest.approx(np.percentile(size, 99), rel=1e-13)
        assert s["delivery"][c]["mean"]["value"] == pytest.approx(size.mean(), rel=1e-13)
        assert s["success"][c]["delivered"] == int(cols["delivered"][sel].sum())
        assert s["success"][c]["n"] == 240       # pid's failed run counts, as not delivered
    assert s["success"]["pid"]["delivered"] <= 239
    # paired on magnitudes: pid's delivery errors (centred at +2 cm) are larger than the
    # reference's (centred at 0) in most runs; lqr's (centred at -4 mm) in more than half
    assert s["paired"]["pid"]["metric.release_error"]["win_rate"]["ci95"][1] < 0.5
    sel_ref, sel_pid = cols["controller"] == "osa-integral", cols["controller"] == "pid"
    d = np.abs(cols["metric.release_error"][sel_pid]) - np.abs(cols["metric.release_error"][sel_ref])
    assert s["paired"]["pid"]["metric.release_error"]["median_difference"]["value"] == pytest.approx(
        np.nanmedian(d), rel=1e-13)
    assert "osa-integral" not in s["paired"]


def test_faults_are_counted_by_kind(built):
    out, _, s = built
    assert s["faults"] == {"lqr": {"stopped: speed": 1, "diverged": 1, "rolled over": 1},
                           "pid": {"rolled over": 1}}
    html = (out / "report.html").read_text()
    assert "<h2>Faults</h2>" in html and "stopped: speed: 1; diverged: 1; rolled over: 1" in html


def test_a_roll_over_time_is_not_ranked(tmp_path):
    """An earlier roll-over is no win: rolled_over_at (and the tick count, the non-finite
    flag) get their distribution but no paired comparison."""
    cols = _dataset(tmp_path)
    cols["metric.rolled_over_at"] = np.where(cols["controller"] == "pid", 3.0, np.nan)
    cols["metric.rolled_over_at"][cols["controller"] == "osa-integral"] = 5.0
    s = report.summarize(cols, {"controllers": list(CONTROLLERS), "reference": "osa-integral"},
                         n_resamples=50)
    assert s["metrics"]["pid"]["metric.rolled_over_at"]["mean"]["value"] == 3.0
    assert "metric.rolled_over_at" not in s["paired"]["pid"]
    assert "metric.release_error" in s["paired"]["pid"]


def test_worst_runs_are_replayable_scenarios(built):
    out, cols, s = built
    for c in CONTROLLERS:
        sel = cols["controller"] == c
        score = np.abs(cols["metric.release_error"][sel])
        score = np.where(np.isfinite(score), score, np.inf)
        expect = cols["run"][sel][np.argsort(-score, kind="stable")[:10]]
        worst = s["worst"][c]
        assert [w["run"] for w in worst] == expect.tolist()
        for w in worst:
            path = out / w["scenario"]
            sc = load_scenario(path)        # a valid scenario
            doc = tomllib.loads(path.read_text())
            k = int(np.flatnonzero(sel & (cols["run"] == w["run"]))[0])
            assert doc["payload"]["weight_N"] == cols["param.payload.weight_N"][k]
            assert sc.simulation.seed == int(cols["seed"][k])
            assert w["command"] == f"osampc run {path} --controller {c}"
    assert s["worst"]["pid"][0]["run"] == 5   # the failed run ranks worst


def test_report_html_and_rebuild(built):
    out, _, s = built
    html = (out / "report.html").read_text()
    for c in CONTROLLERS:
        assert c in html
    assert html.count("data:image/png;base64,") >= 3
    report.write_report(out, n_resamples=300)
    assert json.loads((out / "summary.json").read_text()) == s


def test_metrics_are_labelled_with_their_units(built):
    """Each metric's heading and axis says its unit, from C's table (run_metrics.c): a
    reader of "drop_dev" cannot know metres from centimetres."""
    from osampc import _native as nat
    out, _, _ = built
    html = (out / "report.html").read_text()
    for heading in ("release_error [m]", "rmse_z [m]", "drop_dev [m]"):
        assert f"<h3>{heading}</h3>" in html
    assert "Ranked by |release_error| [m];" in html
    assert set(nat.RUN_METRIC_UNITS) == set(nat.RUN_METRICS)
    assert nat.RUN_METRIC_UNITS["effort_U4"] == "N² m² s"
    assert nat.RUN_METRIC_UNITS["max_rotor_excess"] == "rad/s"
    assert [m for m, u in nat.RUN_METRIC_UNITS.items() if not u] == ["non_finite", "ticks"]
    assert report._metric_label("metric.rolled_over_at") == "rolled_over_at [s]"
    assert report._metric_label("metric.non_finite") == "non_finite"


def test_not_a_campaign_directory(tmp_path):
    with pytest.raises(report.CampaignReportError, match="no dataset"):
        report.write_report(tmp_path)


def test_the_report_says_who_flies_on_the_estimate(tmp_path):
    """A campaign whose controllers see different things (the flight pair on its estimator,
    the rest on the measured state: docs/decisions.md, "The flight controllers bring their
    estimator") says so above its tables; one from before the manifest recorded it says
    nothing rather than guess."""
    from osampc.campaign import runner
    from osampc.campaign.spec import load_campaign
    shipped = runner.manifest(load_campaign(BASE.parents[2] / "campaigns" / "payload-drop.toml"), 1)
    assert shipped["flown_on"] == {"osa-flight": "estimate", "lqr-flight": "estimate",
                                   "osa-integral": "measurement", "osa-rotor": "measurement",
                                   "pid": "measurement", "se3-integral": "measurement",
                                   "lqr": "measurement"}
    flight = runner.manifest(load_campaign(BASE.parents[2] / "campaigns" / "flight-gust.toml"), 1)
    assert set(flight["flown_on"].values()) == {"estimate"}
    texts = {}
    for name, flown in (("mixed", {"osa-integral": "measurement", "lqr": "estimate",
                                   "pid": "measurement"}),
                        ("old", None)):
        out = tmp_path / name
        out.mkdir()
        _dataset(out, n_runs=40, chunk=40)
        manifest = json.loads((out / "campaign.json").read_text())
        if flown is not None:
            manifest["flown_on"] = flown
        (out / "campaign.json").write_text(json.dumps(manifest))
        report.write_report(out, n_resamples=50)
        texts[name] = (out / "report.html").read_text(), json.loads((out / "summary.json").read_text())
    html, summary = texts["mixed"]
    assert summary["on_estimate"] == ["lqr"]
    assert "Sensing differs: lqr fly on the estimator" in " ".join(html.split())
    html, summary = texts["old"]
    assert summary["on_estimate"] is None and "Sensing differs" not in html
