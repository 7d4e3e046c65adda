"""`osampc reproduce`: run every paper scenario (model.md §3), the windup pair and the
certificate, write OUT/runs/NAME/{timeseries.csv, summary.json}, OUT/certificate/NAME.json,
the closed-loop poles of the paper's controller (poles.py) to OUT/poles.json, then the figures
(figures.py) and the report (report.py).

Each summary.json holds what `osampc run` writes (osampc.metrics.summarize and the feasibility
check) plus a "reproduction" table computed here by the named functions of numbers.py and
certificate.py; the report reads its numbers from these files only.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..certificate import certificate, check_against_run
from ..feasibility import check_feasibility
from ..metrics import json_safe, summarize
from ..scenario import Scenario, load_scenario, parse_scenario
from ..simulate import run_to_csv
from . import numbers as N
from . import report as R
from .results import load_certificates, load_poles, load_summaries  # noqa: F401 (API)
from .poles import closed_loop_poles

# (run name, scenario file). paper-fig6-feasible is derived in code from paper-fig6 (below).
SCENARIO_FILES = (
    ("paper-fig2", "paper-fig2.toml"),
    ("paper-fig2-integral", "paper-fig2-integral.toml"),
    ("paper-mission", "paper-mission.toml"),
    ("paper-mission-feasible", "paper-mission-feasible.toml"),
    ("paper-fig6", "paper-fig6.toml"),
    ("windup-aw-off", "windup-aw-off.toml"),
    ("windup-aw-on", "windup-aw-on.toml"),
)

# Feasible variant of Fig. 6 (model.md §4 asks for one beside each infeasible run): the 8 N payload
# needs M g + L = 14.38 N, 16.48 N in the wind's worst case (F_z down to -2.1 N); U1_max = 17 N
# is the next round number above, omega_max = sqrt(17 / 4 / 3.13e-5) = 368.5 rad/s goes with it.
FIG6_FEASIBLE_U1_MAX = 17.0
FIG6_FEASIBLE_OMEGA_MAX = 368.5

# Runs whose loop the certificate is checked on, and the end of their transient [s]:
# take-off from the ground (U1 at its bound, the linear error model does not hold) is over
# by then in both runs.
CERTIFIED = {"paper-mission-feasible": 5.0, "paper-fig2": 5.0}

# The run whose [controller] (the paper's, as stated) is linearised about hover at its first
# setpoint for OUT/poles.json.
POLES_RUN = "paper-mission"


def find_scenario_dir(explicit: str | Path | None = None) -> Path:
    """--scenarios DIR, else ./scenarios, else the repository's scenarios/ beside src/."""
    cands = [Path(explicit)] if explicit else []
    cands += [Path.cwd() / "scenarios", Path(__file__).resolve().parents[3] / "scenarios"]
    for c in cands:
        if (c / "paper-fig2.toml").exists():
            return c
    raise FileNotFoundError("scenario directory with paper-fig2.toml not found; "
                            "pass --scenarios DIR (the repository's scenarios/)")


def fig6_feasible(sc6: Scenario) -> Scenario:
    d = sc6.model_dump()
    d["name"] = "paper-fig6-feasible"
    d["description"] = (f"Paper Fig. 6 set-up with U1_max = {FIG6_FEASIBLE_U1_MAX:g} N "
                        "(derived from paper-fig6 in osampc.reproduce.runner)")
    d["controller"]["U_max"] = [FIG6_FEASIBLE_U1_MAX, *d["controller"]["U_max"][1:]]
    d["vehicle"]["omega_max"] = FIG6_FEASIBLE_OMEGA_MAX
    return parse_scenario(d, "paper-fig6-feasible (derived)")


@dataclass
class Run:
    name: str
    source: str
    scenario: Scenario
    cols: dict
    summary: dict
    out_dir: Path


def reproduction_numbers(name: str, sc: Scenario, cols: dict) -> dict:
    """The "reproduction" table of one run's summary.json."""
    t, z, z_ref = cols["t"], cols["z"], cols["z_ref"]
    dt = sc.simulation.dt_control
    rep: dict = {"scenario_numbers": N.hover_thrust(sc)}
    rep["saturation"] = {f"U{i + 1}": N.saturation(t, cols[f"U{i + 1}"], sc.controller.U_min[i],
                                                   sc.controller.U_max[i], dt) for i in range(4)}
    rel = sc.payload.release_time
    if sc.payload_weight > 0 and rel is not None and rel < t[-1]:
        target = N.z_target_at(sc, rel)
        end = N.next_z_change(sc, rel)
        rep["loaded"] = N.loaded_hover(t, z, z_ref, target, 0.0, rel)
        rep["after_drop"] = N.after_drop(t, z, z_ref, rel, target, end)
        rep["steady_state_before_drop"] = N.steady_state_error(t, z, z_ref, rel - 1.0, rel)
        if not sc.controller.altitude.integral:
            ana = N.analytic_steady_state_error(sc)
            sim = rep["steady_state_before_drop"]["mean_m"]
            rep["analytic_steady_state"] = ana
            rep["steady_state_relative_difference"] = abs(sim - ana["e_ss_m"]) / abs(ana["e_ss_m"])
    rep["state_at_15s"] = N.state_at(cols, 15.0)
    if any(s > 0 for s in sc.noise.sigmas()):
        ana = N.noise_command_std(sc)
        t0, t1 = (10.0, rel) if rel is not None and rel > 11.0 else (t[0], t[-1])
        for i, k in enumerate(("U2", "U3", "U4")):
            ana[k]["measured_std_free"] = N.window_std(t, cols[f"{k}_free"], t0, t1)
        ana["window_s"] = [float(t0), float(t1)]
        rep["noise_command_std"] = ana
    return rep


def run_one(name: str, sc: Scenario, source: str, runs_dir: Path) -> Run:
    out = runs_dir / name
    report = check_feasibility(sc)
    start = time.perf_counter()
    result, _ = run_to_csv(sc, out)
    wall = time.perf_counter() - start
    cols = result.columns(0)
    summary = {"scenario": source, "name": sc.name or name, "osampc_version": __version__,
               "seed": result.seed, "wall_time_s": wall}
    summary.update(summarize(cols, sc, report.to_dict()))
    summary["reproduction"] = reproduction_numbers(name, sc, cols)
    if source.endswith("(derived)"):
        (out / "scenario.json").write_text(json.dumps(sc.model_dump(), indent=2) + "\n")
    return Run(name, source, sc, cols, summary, out)


def write_summary(run: Run) -> None:
    (run.out_dir / "summary.json").write_text(json.dumps(json_safe(run.summary), indent=2) + "\n",
                                              encoding="utf-8")


def run_all(out: Path, scenario_dir: Path | None = None) -> dict[str, Run]:
    out = Path(out)
    sdir = find_scenario_dir(scenario_dir)
    runs_dir = out / "runs"
    runs: dict[str, Run] = {}
    for name, fname in SCENARIO_FILES:
        path = sdir / fname
        runs[name] = run_one(name, load_scenario(path), str(path), runs_dir)
        if name == "paper-fig6":
            sc = fig6_feasible(runs[name].scenario)
            runs[sc.name] = run_one(sc.name, sc, f"{path} (derived)", runs_dir)
    cert_dir = out / "certificate"
    cert_dir.mkdir(parents=True, exist_ok=True)
    for name, t_tr in CERTIFIED.items():
        r = runs[name]
        cert = certificate(r.scenario, name=name)
        d = cert.to_dict()
        d["check"] = check_against_run(cert, r.cols, r.scenario, t_tr)
        (cert_dir / f"{name}.json").write_text(json.dumps(json_safe(d), indent=2) + "\n")
        r.summary["reproduction"]["certificate"] = d["check"]
    for r in runs.values():
        write_summary(r)
    r = runs[POLES_RUN]
    poles = closed_loop_poles(r.scenario, r.source)
    (out / "poles.json").write_text(json.dumps(json_safe(poles), indent=2) + "\n")
    return runs


def reproduce(out: str | Path = "results/reproduce", scenario_dir: str | Path | None = None,
              figures: bool = True, docs: str | Path | None = None) -> dict:
    """Everything of `osampc reproduce`; returns paths and timings."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    runs = run_all(out, scenario_dir)
    t1 = time.perf_counter()
    figs = {}
    if figures:
        from . import figures as F
        figs = F.all_figures(runs, out / "figures")
    t2 = time.perf_counter()
    timings = {"runs_s": t1 - t0, "figures_s": t2 - t1}
    paths = R.write_report(out, timings=timings, docs=docs)
    timings["report_s"] = time.perf_counter() - t2
    timings["total_s"] = time.perf_counter() - t0
    (out / "timings.json").write_text(json.dumps(timings, indent=2) + "\n")
    return {"out": out, "report_md": paths["md"], "report_html": paths["html"],
            "figures": figs, "timings": timings}

