"""`osampc compare` (issue 5): the table's numbers come from the runs, a failing
controller is recorded and the rest goes on, the files are written."""

import csv
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from osampc import compare, controllers, metrics
from osampc.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCEN = [str(ROOT / "scenarios" / "bench" / f) for f in ("hover-noise-0.toml", "payload-drop.toml")]


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    runs = compare.compare(SCEN, ["osa-integral", "pid", "lqr"], out, jobs=1)
    return out, runs


def _rows(out):
    with open(out / "table.csv", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_files_are_written(table):
    out, runs = table
    assert len(runs) == 6
    assert (out / "table.md").read_text(encoding="utf-8").count("| lqr |") == 2
    for name in ("hover-noise-0", "payload-drop"):
        assert (out / f"{name}.png").stat().st_size > 1000
        for c in ("osa-integral", "pid", "lqr"):
            assert (out / "runs" / f"{name}__{c}.npz").exists()
    assert all(r["status"] == "ok" for r in _rows(out))


def test_cells_are_recomputed_from_the_run_arrays(table):
    out, _ = table
    row = next(r for r in _rows(out) if r["scenario"] == "payload-drop" and r["controller"] == "lqr")
    a = np.load(out / "runs" / "payload-drop__lqr.npz")
    sc = load_scenario(SCEN[1])
    ref = compare.reference(sc, a["t"])
    assert float(row["rmse_z"]) == pytest.approx(metrics.rmse(a["z"] - ref[:, 2]), rel=1e-8)
    # delivered altitude error: z at the release (t = 15 s) minus the setpoint (4 m)
    k = int(np.searchsorted(a["t"], 15.0 - 1e-9))
    assert float(row["delivered_err"]) == pytest.approx(a["z"][k] - 4.0, rel=1e-8, abs=1e-12)
    assert float(row["effort_U1"]) == pytest.approx(np.sum(a["U1"] ** 2) * 0.01, rel=1e-8)
    assert float(row["t_max_us"]) == pytest.approx(np.max(a["compute_s"]) * 1e6, rel=1e-8)
    assert float(row["t_med_us"]) == pytest.approx(np.median(a["compute_s"]) * 1e6, rel=1e-8)


def test_a_failing_controller_is_recorded_and_the_rest_goes_on(tmp_path, monkeypatch):
    def broken(sc):
        raise RuntimeError("boom")
    lqr = dataclasses.replace(controllers.REGISTRY["lqr"], build=broken)
    monkeypatch.setitem(controllers.REGISTRY, "lqr", lqr)
    runs = compare.compare(SCEN[:1], ["lqr", "osa-integral"], tmp_path, jobs=1, plots=False)
    by = {r.controller: r for r in runs}
    assert by["lqr"].status.startswith("failed: RuntimeError: boom")
    assert by["osa-integral"].status == "ok"
    rows = _rows(tmp_path)
    assert {r["controller"]: r["status"][:6] for r in rows} == {"lqr": "failed", "osa-integral": "ok"}


def test_cli_command(tmp_path):
    import argparse
    ap = argparse.ArgumentParser()
    compare.add_commands(ap.add_subparsers(dest="command"))
    args = ap.parse_args(["compare", "--scenarios", SCEN[0], "--controllers", "osa,lqr",
                          "--out", str(tmp_path), "--jobs", "1"])
    assert args.func(args) == 0
    assert len(_rows(tmp_path)) == 2


def test_every_benchmarked_controller_is_drawn_apart_and_alike_in_every_figure():
    from osampc.compare.render import line_style
    styles = [line_style(name, i) for i, name in enumerate(controllers.BENCHMARK)]
    assert len({(s["color"], s["ls"]) for s in styles}) == len(controllers.BENCHMARK)
    # a controller's colour is its own, not its place among those flown in one comparison
    assert line_style("osa-flight", 0) == line_style("osa-flight", 5)
    assert {n for n, s in zip(controllers.BENCHMARK, styles) if s["ls"] == "-"} == \
        set(controllers.OSA_FAMILY)


def test_the_thrust_panel_mean_is_a_centred_moving_average():
    from osampc.compare.render import moving_mean
    rng = np.random.default_rng(3)
    u = rng.normal(size=200)
    m = moving_mean(u, 5)
    assert np.allclose(m[2:-2], np.convolve(u, np.ones(5) / 5, mode="valid"))
    assert np.array_equal(moving_mean(u, 1), u)
    # a plateau (saturation) stays at its level
    assert np.allclose(moving_mean(np.full(50, 15.0), 9), 15.0)
