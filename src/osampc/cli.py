"""Command line `osampc` (issue 2).

  osampc check SCENARIO                 validate, report feasibility (no run)
  osampc run SCENARIO [--out DIR] [--seed N] [--controller NAME]
                                        DIR/timeseries.csv + DIR/summary.json
  osampc controllers                    the controller registry (osampc.controllers)
  osampc compare, reproduce, bound      see osampc.compare, osampc.reproduce
  osampc tune SCENARIO [--poles ...]    OSA weights from poles (osampc.tune)

Exit codes: 0 success (and, for check, feasible); 2 invalid scenario file or
usage; 3 check found the scenario infeasible; 1 any other failure (C library
missing, simulation error); 130 / 143 stopped by SIGINT (Ctrl-C) / SIGTERM. Every
error is one line on stderr; `osampc --debug` adds the traceback (cli.main,
cli.classify). `run` writes nothing under the final names until the run is complete
(outputs.RunOutputs, interrupt.SignalGuard).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
import traceback
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from . import __version__
from . import controllers as registry
from .campaign.spec import CampaignError
from .errors import (InputError, OsampcError, UnknownControllerError, check_out_dir,
                     load_native)
from .feasibility import FeasibilityReport, check_feasibility
from .interrupt import Interrupted, SignalGuard
from .outputs import RunOutputs
from .scenario import Scenario, ScenarioError, load_scenario

EXIT_OK, EXIT_FAILURE, EXIT_INVALID, EXIT_INFEASIBLE = 0, 1, 2, 3


def _print_feasibility(console: Console, report: FeasibilityReport) -> None:
    for line in report.lines():
        style = "bold red" if line.startswith("INFEASIBLE") else "green"
        console.print(f"  {line}", style=style, highlight=False)
    if report.feasible:
        console.print("Feasibility: [green]feasible[/green] (vertical force balance)")
    else:
        console.print("Feasibility: [bold red]INFEASIBLE[/bold red]: the run will show it; "
                      "see the lines above")


def _load(console: Console, path: str) -> Scenario:
    sc = load_scenario(path)
    console.print(f"Scenario [bold]{sc.name or Path(path).stem}[/bold] ({path}): valid",
                  highlight=False)
    err = Console(stderr=True, highlight=False, soft_wrap=True)
    for line in sc.warnings():
        err.print(f"[bold yellow]warning[/bold yellow]: {escape(line)}")
    return sc


def cmd_check(args, console: Console) -> int:
    sc = _load(console, args.scenario)
    report = check_feasibility(sc)
    _print_feasibility(console, report)
    return EXIT_OK if report.feasible else EXIT_INFEASIBLE


def cmd_run(args, console: Console) -> int:
    """The files appear under their final names only when the run is complete (RunOutputs);
    SIGINT/SIGTERM stop it at a chunk boundary, with what was done in OUT/interrupted/."""
    from .metrics import json_safe, summarize  # noqa: PLC0415 (keeps `check` free of numpy work)
    from .simulate import run_to_csv

    sc = _load(console, args.scenario)
    report = check_feasibility(sc)
    if not report.feasible:
        console.print("[bold red]Warning[/bold red]: this scenario is infeasible as stated:")
        _print_feasibility(console, report)
    out_dir = Path(args.out) if args.out else Path("results") / Path(args.scenario).stem
    check_out_dir(out_dir)
    sc_run, controller = registry.build(args.controller, sc)
    if sc_run.estimator.enabled and not sc.estimator.enabled:
        console.print(escape(f"{args.controller} flies on the estimate: [estimator] turned on "
                             "for it (docs/decisions.md, \"The flight controllers bring their "
                             "estimator\")"), highlight=False)
    with SignalGuard(defer=True) as signals, RunOutputs(out_dir) as outputs:
        start = time.perf_counter()
        result, _ = run_to_csv(sc_run, outputs.tmp, args.seed, controller=controller,
                               stop=signals.stop_requested)
        wall = time.perf_counter() - start
        summary = {
            "scenario": str(args.scenario),
            "name": sc.name,
            "controller": args.controller,
            # what the controller saw: the estimator's estimate or the sensors' readings
            "flown_on": "estimate" if sc_run.estimator.enabled else "measurement",
            "osampc_version": __version__,
            "seed": result.seed,
            "wall_time_s": wall,
            "status": "complete" if result.complete else "interrupted",
            "ticks_done": len(result.log),
            "ticks_total": result.ticks_total,
        }
        if not result.complete:
            return _keep_interrupted(outputs, summary, signals.pending, sc_run)
        summary.update(summarize(result.columns(0), sc_run, report.to_dict()))
        summary["faults"] = result.faults
        outputs.path("summary.json").write_text(json.dumps(json_safe(summary), indent=2) + "\n",
                                                encoding="utf-8")
        outputs.commit(last=("summary.json",))
        outputs.clear_interrupted()
    _print_summary(console, summary)
    console.print(f"Results: {outputs.final('timeseries.csv')} and "
                  f"{outputs.final('summary.json')}", highlight=False)
    if result.faults:
        from .simulate import describe_fault  # noqa: PLC0415
        err = Console(stderr=True, soft_wrap=True, highlight=False)
        err.print(f"[bold red]error[/bold red]: {describe_fault(result.faults[0])}")
        return EXIT_FAILURE
    return EXIT_OK


def _keep_interrupted(outputs: RunOutputs, summary: dict, signum: int, sc: Scenario):
    """A run stopped by a signal: its whole chunks and a summary saying so go to
    OUT/interrupted/; raises Interrupted with the one line main prints."""
    dt = sc.simulation.dt_control
    summary["signal"] = signal.Signals(signum).name
    summary["time_simulated_s"] = summary["ticks_done"] * dt
    outputs.path("summary.json").write_text(json.dumps(summary, indent=2) + "\n",
                                            encoding="utf-8")
    kept = outputs.keep_interrupted()
    raise Interrupted(signum, (
        f"interrupted by {summary['signal']} after {summary['ticks_done']} of "
        f"{summary['ticks_total']} ticks ({summary['time_simulated_s']:g} of "
        f"{sc.simulation.duration:g} s): the partial log is in {kept}/ (summary.json "
        f'status "interrupted"); {outputs.out_dir}/ keeps its previous results'))


def _fmt(x, spec=".4g", none="—"):
    return none if x is None else format(x, spec)


def _print_summary(console: Console, s: dict) -> None:
    table = Table(title="Tracking error (state - reference)", show_header=True)
    table.add_column("axis")
    table.add_column("RMSE", justify="right")
    table.add_column("max |e|", justify="right")
    for axis, e in s["tracking_error"].items():
        unit = "m" if axis in ("x", "y", "z") else "rad"
        table.add_row(axis, f"{_fmt(e['rmse'])} {unit}", f"{_fmt(e['max_abs'])} {unit}")
    console.print(table)
    for r in s["payload_releases"]:
        verdict = ("[green]delivered[/green]" if r["delivered"]
                   else "[bold red]NOT delivered[/bold red]")
        console.print(f"Payload release at t = {r['time_s']:g} s: z = {r['z']:.3f} m, "
                      f"target {r['z_target']:g} m, error {r['error_to_target_m']:+.3f} m: "
                      f"{verdict} (tolerance {r['tolerance_m']:g} m)")
    if s.get("rolled_over_at_s") is not None:
        console.print(f"[bold red]Rolled over[/bold red] at t = {s['rolled_over_at_s']:.2f} s: "
                      "the thrust axis pointed below the horizon (the vehicle is lost)",
                      highlight=False)
    ts = s["z_settling_time_s"]
    settling = "not settled" if ts is None else f"{ts:.2f} s"
    console.print(f"z 2 % settling time (last leg): {settling}; "
                  f"minimum altitude {s['min_altitude_m']:.3f} m; rotor speeds "
                  f"{s['rotor_speed']['min']:.1f}–{s['rotor_speed']['max']:.1f} rad/s",
                  highlight=False)
    bounds = ", ".join(f"{k} {100 * v:.1f} %" for k, v in s["fraction_at_bound"].items()
                       if v is not None)
    console.print(f"Time at a bound: {bounds}; wall time {s['wall_time_s']:.2f} s",
                  highlight=False)
    v = s["rotor_limit_violations"]
    console.print(f"Rotor-limit violations: {v['ticks']} ticks ({100 * v['fraction']:.1f} %; "
                  f"tolerance {v['tolerance_rad_s']:.2g} rad/s, largest excess "
                  f"{v['max_excess_rad_s']:.3g} rad/s)", highlight=False)


def cmd_controllers(args, console: Console) -> int:
    if args.markdown:
        console.print(registry.markdown_table(), markup=False, highlight=False)
        return EXIT_OK
    table = Table(title="Controllers (osampc run --controller, osampc compare --controllers)")
    for col in ("name", "loop", "description", "needs"):
        table.add_column(col)
    for c in registry.REGISTRY.values():
        table.add_row(*(escape(x) for x in (c.name, c.loop, c.description, c.needs)))
    console.print(table)
    console.print(f"compare --controllers all = {', '.join(registry.BENCHMARK)}")
    return EXIT_OK


class OneLineParser(argparse.ArgumentParser):
    """argparse with usage errors in one line on stderr (exit 2), not usage + message."""

    def error(self, message: str):
        self.exit(EXIT_INVALID, f"{self.prog}: error: {message}\n")


def seed_arg(text: str) -> int:
    """--seed N: an integer in [0, 2^64), never wrapped."""
    try:
        value = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not an integer (a seed is in [0, 2^64))") from None
    if not 0 <= value < 2**64:
        raise argparse.ArgumentTypeError(f"{text} is outside [0, 2^64)")
    return value


def positive_int_arg(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer (>= 1)") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text} is outside [1, inf)")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="osampc", description="One-step-ahead predictive control of a quadrotor "
        "delivering a payload: scenario checks, simulation runs, the paper's reproduction, "
        "comparisons with baseline controllers.")
    parser.add_argument("--version", action="version", version=f"osampc {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of a failure (default: one line)")
    sub = parser.add_subparsers(dest="command", required=True)
    p_check = sub.add_parser("check", help="validate a scenario and report its feasibility")
    p_check.add_argument("scenario", help="scenario TOML file")
    p_check.set_defaults(func=cmd_check)
    p_run = sub.add_parser("run", help="simulate a scenario, write timeseries.csv and summary.json")
    p_run.add_argument("scenario", help="scenario TOML file")
    p_run.add_argument("--out", metavar="DIR",
                       help="output directory (default: results/<scenario name>)")
    p_run.add_argument("--seed", type=seed_arg, metavar="N",
                       help="noise seed (default: simulation.seed of the scenario)")
    p_run.add_argument("--controller", default=registry.SCENARIO, choices=registry.NAMES,
                       metavar="NAME",
                       help=f"{registry.SCENARIO} (default): the scenario's own [controller]; or "
                            "any controller of `osampc controllers`, with the scenario's model, "
                            "bounds and references")
    p_run.set_defaults(func=cmd_run)
    p_ctl = sub.add_parser("controllers", help="list the controllers run and compare know")
    p_ctl.add_argument("--markdown", action="store_true", help="as a Markdown table")
    p_ctl.set_defaults(func=cmd_controllers)
    from .compare import add_commands as add_compare_commands
    from .reproduce.cli import add_commands as add_reproduce_commands

    add_reproduce_commands(sub)
    add_compare_commands(sub)
    from .campaign.cli import add_commands as add_campaign_commands  # issue 9: osampc campaign

    add_campaign_commands(sub)
    from .tune import add_commands as add_tune_commands  # issue 12: osampc tune

    add_tune_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """The one error path: every user error is one line on stderr (exit 2 for invalid input,
    3 for an infeasible check, 1 for any other failure); --debug adds the traceback."""
    err = Console(stderr=True, highlight=False, soft_wrap=True)
    args = build_parser().parse_args(argv)
    console = Console(highlight=False, soft_wrap=True)
    try:
        with SignalGuard():
            if args.command not in ("check", "controllers"):
                load_native()  # a missing or mismatched C library: one line, not a traceback
            return args.func(args, console)
    except Exception as exc:  # noqa: BLE001 (the point: no traceback for a user error)
        code, line = classify(exc)
        err.print(f"[bold red]error[/bold red]: {escape(line)}")
        if args.debug:
            traceback.print_exc()
        return code
    except KeyboardInterrupt as exc:  # Interrupted (SIGINT, SIGTERM) is one
        stopped = exc if isinstance(exc, Interrupted) else Interrupted(signal.SIGINT)
        err.print(f"[bold red]error[/bold red]: {escape(str(stopped))}")
        if args.debug:
            traceback.print_exc()
        return stopped.exit_code


def classify(exc: BaseException) -> tuple[int, str]:
    """(exit code, one-line message) of a failure."""
    if isinstance(exc, ScenarioError):
        return EXIT_INVALID, f"{exc.source}: " + "; ".join(exc.problems)
    if isinstance(exc, CampaignError):
        return EXIT_INVALID, f"{exc.source}: " + "; ".join(exc.problems)
    if isinstance(exc, (InputError, UnknownControllerError)):
        return EXIT_INVALID, _one_line(str(exc))
    if isinstance(exc, OsampcError):
        # the C library missing or mismatched, the C core rejecting the parameters, the
        # simulator failing
        return EXIT_FAILURE, _one_line(str(exc))
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        return EXIT_FAILURE, f"{where}{exc.strerror or exc}"
    if isinstance(exc, (ValueError, TypeError)):
        return EXIT_INVALID, _one_line(str(exc))
    return EXIT_FAILURE, (f"internal error {type(exc).__name__}: {_one_line(str(exc))} "
                          "(run with --debug for the traceback)")


def _one_line(text: str) -> str:
    return "; ".join(line.strip() for line in text.splitlines() if line.strip())


if __name__ == "__main__":
    sys.exit(main())
