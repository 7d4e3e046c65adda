"""Running the benchmark: one controller of the registry on one scenario, and the batch.

Each (scenario, controller) run uses the scenario's seed, so every controller sees the same
noise sequence. A controller that fails a scenario (exception, non-finite state, a roll-over
or a divergence: faults.py) is recorded as such ("failed: " + the fault's text) and the
rest goes on.
"""

from __future__ import annotations

import os
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import controllers
from ..errors import ControllerUnavailableError
from ..faults import error_fault, flight_fault
from ..metrics import rolled_over_at
from .metrics import compute_metrics, reference

PLOT_COLUMNS = ("t", "x", "y", "z", "phi", "theta", "psi", "U1", "U2", "U3", "U4")


@dataclass
class Run:
    scenario: str
    controller: str
    status: str
    metrics: dict
    arrays: dict | None
    wall_s: float


FAILED = "failed: "  # a failed run's status: this, then its fault's text


def _failed(exc: Exception) -> str:
    return FAILED + error_fault(exc).text


def run_one(path: str, controller: str, seed: int | None = None) -> Run:
    """One controller on one scenario file; never raises (a failure is a Run's status)."""
    from ..scenario import load_scenario  # noqa: PLC0415
    start = time.perf_counter()
    try:
        sc = load_scenario(path)
    except Exception as exc:  # noqa: BLE001
        return Run(Path(path).stem, controller, _failed(exc), {}, None, time.perf_counter() - start)
    return run_scenario(sc, controller, seed, name=Path(path).stem)


def run_scenario(sc, controller: str, seed: int | None = None, name: str | None = None) -> Run:
    """One controller on one Scenario: metrics, status and the arrays (PLOT_COLUMNS)."""
    start = time.perf_counter()
    name = name or sc.name or "scenario"
    try:
        cols, compute_s = simulate_with(sc, controller, seed)
        arrays = {k: np.asarray(cols[k]) for k in PLOT_COLUMNS}
        arrays["compute_s"] = np.asarray(compute_s if compute_s is not None else [])
        finite = all(np.all(np.isfinite(arrays[k])) for k in PLOT_COLUMNS)
        metrics = compute_metrics(sc, cols, compute_s) if finite else {}
        if finite:
            ref = reference(sc, arrays["t"])
            err = np.max(np.hypot(np.hypot(arrays["x"] - ref[:, 0], arrays["y"] - ref[:, 1]),
                                  arrays["z"] - ref[:, 2]))
            fault = flight_fault(non_finite=False, rolled_over_at=rolled_over_at(arrays),
                                 max_pos_err=float(err))
        else:
            fault = flight_fault(non_finite=True, rolled_over_at=None, max_pos_err=0.0)
        status = "ok" if fault is None else FAILED + fault.text
        return Run(name, controller, status, metrics, arrays, time.perf_counter() - start)
    except ControllerUnavailableError as exc:
        return Run(name, controller, f"n/a: {exc}", {}, None, time.perf_counter() - start)
    except Exception as exc:  # noqa: BLE001 - a failing controller must not stop the table
        if os.environ.get("OSAMPC_COMPARE_TRACEBACK"):
            traceback.print_exc()
        return Run(name, controller, _failed(exc), {}, None, time.perf_counter() - start)


def simulate_with(sc, controller: str, seed):
    """The log columns of vehicle 0 and the controller's compute time per tick [s]."""
    from .. import simulate  # noqa: PLC0415
    sc_run, ctl = controllers.build(controller, sc)
    res = simulate.simulate(sc_run, 1, seed, controller=ctl)
    compute = res.control_ns
    compute_s = None if compute is None else np.asarray(compute).reshape(-1) * 1e-9
    return res.columns(0), compute_s


def _job(args):
    path, ctl, seed = args
    return run_one(path, ctl, seed)


def run_all(scenarios: list[str], controller_names: list[str], jobs: int | None = None,
            seed: int | None = None, console=None) -> list[Run]:
    """Every controller on every scenario file, in `jobs` processes, with a progress bar;
    sorted by scenario, then controller, in the order given."""
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,  # noqa: PLC0415
                               TimeElapsedColumn)
    # NMPC first: the longest jobs start first and the pool ends together
    tasks = [(s, c, seed) for c in sorted(controller_names, key=lambda c: c != "nmpc")
             for s in scenarios]
    jobs = jobs or min(len(tasks), os.cpu_count() or 1)
    runs: list[Run] = []
    with Progress(TextColumn("[bold]compare[/bold] {task.description}"), BarColumn(),
                  MofNCompleteColumn(), TimeElapsedColumn(), console=console,
                  transient=False) as prog:
        task = prog.add_task("runs", total=len(tasks))

        def done(r: Run) -> None:
            runs.append(r)
            prog.update(task, advance=1, description=f"{r.scenario} / {r.controller}: "
                        f"{r.status.split(':')[0]}")

        if jobs > 1:
            import multiprocessing as mp  # noqa: PLC0415
            from ..interrupt import worker_signals  # noqa: PLC0415
            with mp.get_context("fork").Pool(jobs, initializer=worker_signals) as pool:
                for r in pool.imap_unordered(_job, tasks):
                    done(r)
        else:
            for t in tasks:
                done(_job(t))
    order = {c: k for k, c in enumerate(controller_names)}
    sorder = {Path(s).stem: k for k, s in enumerate(scenarios)}
    runs.sort(key=lambda r: (sorder.get(r.scenario, 0), order.get(r.controller, 0)))
    return runs
