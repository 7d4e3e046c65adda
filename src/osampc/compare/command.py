"""`osampc compare` and `python -m osampc.compare --write-doc`: the batch, its files, the doc.

Writes DIR/table.csv and DIR/table.md (metrics per controller and scenario), DIR/<scenario>.png
(overlay plots), DIR/runs/<scenario>__<controller>.npz (the arrays each number comes from) and
DIR/meta.json (what ran, where, how long).
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import platform
import time
from pathlib import Path

import numpy as np
from rich.markup import escape

from .. import controllers
from .render import DOC_PATH, markdown_table, plot_scenario, rows_of, write_csv, write_doc
from .run import Run, run_all


def compare(scenarios: list[str], controller_names: list[str], out: Path,
            jobs: int | None = None, seed: int | None = None, console=None,
            plots: bool = True) -> list[Run]:
    """Every controller on every scenario file; writes the files of the module docstring."""
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    runs = run_all(scenarios, controller_names, jobs, seed, console)
    for r in runs:
        if r.arrays is not None:
            np.savez_compressed(out / "runs" / f"{r.scenario}__{r.controller}.npz", **r.arrays)
    rows = rows_of(runs)
    meta = {"scenarios": scenarios, "controllers": controller_names,
            "jobs": jobs or min(len(scenarios) * len(controller_names), os.cpu_count() or 1),
            "cpu_count": os.cpu_count(),
            "machine": platform.machine(), "python": platform.python_version(),
            "run_wall_s": {f"{r.scenario}/{r.controller}": round(r.wall_s, 3) for r in runs},
            "date_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())}
    (out / "meta.json").write_text(json.dumps(meta, indent=1) + "\n", encoding="utf-8")
    write_csv(rows, out / "table.csv")
    (out / "table.md").write_text(markdown_table(rows), encoding="utf-8")
    if plots:
        from ..scenario import load_scenario  # noqa: PLC0415
        for s in scenarios:
            name = Path(s).stem
            try:
                sc = load_scenario(s)
            except Exception:  # noqa: BLE001 - its runs are already recorded as failed
                continue
            flown = [r for r in runs if r.scenario == name]
            if any(r.arrays is not None for r in flown):  # else nothing to draw
                plot_scenario(name, flown, sc, out / f"{name}.png")
    return runs


def expand(patterns: list[str]) -> list[str]:
    """Scenario paths of globs (a pattern without a match is kept, and fails as a run)."""
    paths = []
    for p in patterns:
        hits = sorted(glob.glob(p))
        paths += hits if hits else [p]
    return list(dict.fromkeys(paths))


def controller_names(args: list[str] | str) -> list[str]:
    """--controllers: names of the registry, space or comma separated, or "all" (the
    benchmark set); UnknownControllerError names the first unknown one."""
    if args in (["all"], "all"):
        return list(controllers.BENCHMARK)
    names = [x for a in args for x in a.split(",") if x]
    for n in names:
        controllers.spec(n)
    return names


def cmd_compare(args, console=None) -> int:
    from rich.console import Console  # noqa: PLC0415
    console = console or Console(highlight=False, soft_wrap=True)
    from ..errors import check_out_dir  # noqa: PLC0415
    from ..scenario import load_scenario  # noqa: PLC0415

    ctls = controller_names(args.controllers)
    scenarios = expand(args.scenarios)
    for path in scenarios:  # every file valid before any run: ScenarioError names the field
        load_scenario(path)
    check_out_dir(args.out)
    from ..outputs import RunOutputs  # noqa: PLC0415

    start = time.perf_counter()
    with RunOutputs(Path(args.out)) as outputs:  # into place when complete, as `run` does
        runs = compare(scenarios, ctls, outputs.tmp, args.jobs, args.seed, console)
        outputs.commit(last=("table.md",))
    wall = time.perf_counter() - start
    bad = [r for r in runs if r.status != "ok"]
    console.print(f"{len(runs)} runs in {wall:.1f} s ({len(bad)} not ok); "
                  f"{args.out}/table.md, table.csv, *.png")
    for r in bad:  # a status is text, not markup ("pip install 'osampc[test]'")
        console.print(f"  {r.scenario} / {r.controller}: {escape(r.status)}")
    return 1 if bad else 0


def add_commands(subparsers) -> None:
    """Adds `compare` to osampc's subcommands (cli.build_parser)."""
    p = subparsers.add_parser("compare", help="run controllers on scenarios, write a metrics "
                              "table (Markdown, CSV) and overlay plots")
    p.add_argument("--scenarios", nargs="+", required=True, metavar="TOML",
                   help="scenario files (globs allowed)")
    p.add_argument("--controllers", nargs="+", default=["all"],
                   help=f"any of {', '.join(controllers.NAMES)} (space or comma separated), "
                        f"or all (= {', '.join(controllers.BENCHMARK)}); see `osampc controllers`")
    p.add_argument("--out", default="results/bench", metavar="DIR")
    from ..cli import positive_int_arg, seed_arg  # noqa: PLC0415 (cli imports this module)

    p.add_argument("--jobs", type=positive_int_arg, default=None,
                   help="parallel runs (default: cores)")
    p.add_argument("--seed", type=seed_arg, default=None,
                   help="noise seed in [0, 2^64) (default: each scenario's)")
    p.set_defaults(func=cmd_compare)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m osampc.compare")
    sub = ap.add_subparsers(dest="command")
    add_commands(sub)
    ap.add_argument("--write-doc", action="store_true",
                    help="regenerate docs/benchmarks.md from DIR/table.csv")
    ap.add_argument("--results", default="results/bench", metavar="DIR")
    ap.add_argument("--doc", default=str(DOC_PATH))
    args = ap.parse_args(argv)
    if args.write_doc:
        write_doc(Path(args.results), Path(args.doc))
        print(f"wrote {args.doc}")
        return 0
    if getattr(args, "func", None):
        return args.func(args)
    ap.print_help()
    return 2
