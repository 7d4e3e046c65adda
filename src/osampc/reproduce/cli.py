"""`osampc reproduce [--out DIR]` and `osampc bound SCENARIO` (issue 3).

Wiring (in osampc/cli.py build_parser, after the other sub-commands):

    from .reproduce.cli import add_commands
    add_commands(sub)

Each command's func has the signature func(args, console) -> exit code, like cmd_run.
"""

from __future__ import annotations

import json
from pathlib import Path

EXIT_OK = 0


def theta_arg(text: str) -> float:
    """--theta: the certificate's theta in the open interval (0, 1) (model.md §2f)."""
    import argparse  # noqa: PLC0415

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number in (0, 1)") from None
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"{text} is outside (0, 1)")
    return value


def cmd_reproduce(args, console) -> int:
    """Everything is written in a temporary directory inside --out and moved into place when
    complete (outputs.RunOutputs): a failure or a signal leaves the previous reproduction."""
    from ..errors import check_in_dir, check_out_dir
    from ..outputs import RunOutputs
    from .runner import reproduce

    check_in_dir(args.scenarios, "--scenarios")
    check_out_dir(args.out)
    with RunOutputs(Path(args.out)) as outputs:
        res = reproduce(outputs.tmp, scenario_dir=args.scenarios, figures=not args.no_figures,
                        docs=args.docs)
        outputs.commit(last=("report.md", "report.html"))
    t = res["timings"]
    console.print(f"Runs {t['runs_s']:.2f} s, figures {t['figures_s']:.2f} s, "
                  f"report {t['report_s']:.2f} s (total {t['total_s']:.2f} s)", highlight=False)
    console.print(f"Report: {outputs.final('report.md')}", highlight=False)
    console.print(str(outputs.final("report.html").resolve()), highlight=False, soft_wrap=True)
    return EXIT_OK


def cmd_bound(args, console) -> int:
    from rich.table import Table

    from ..certificate import certificate
    from ..metrics import json_safe
    from ..scenario import load_scenario

    sc = load_scenario(args.scenario)
    cert = certificate(sc, theta=args.theta, name=sc.name or Path(args.scenario).stem)
    d = cert.to_dict()
    if args.json:
        console.print_json(json.dumps(json_safe(d)))
        return EXIT_OK
    table = Table(title=f"Disturbance bounds per channel ({d['scenario']})")
    for col in ("channel", "h [s]", "k", "law", "gamma_max", "delta_max", "delta_dot_max",
                "w_max", "block bound"):
        table.add_column(col, justify="right")
    for ch in d["channels"]:
        table.add_row(ch["name"], f"{ch['h']:g}", f"{ch['k']:.4f}", "2b" if ch["integral"] else "2a",
                      f"{ch['gamma_max']:.4g}", f"{ch['delta_max']:.3g}",
                      f"{ch['delta_dot_max']:.3g}", f"{ch['w_max']:.4g}",
                      f"{ch['lyapunov']['bound']:.4g}")
    console.print(table)
    ws = d["whole_system"]
    console.print(f"Lambda Hurwitz: {ws['hurwitz']}; T = I; lambda_min(S) = {ws['lambda_min_S']:.4g}, "
                  f"lambda_max(S) = {ws['lambda_max_S']:.4g}; Lyapunov residual "
                  f"{ws['lyapunov_residual']:.2e}", highlight=False)
    console.print(f"gamma_max = {d['gamma_max_norm']:.4g}, theta = {ws['theta']:g}, "
                  f"nu = {ws['nu']:.4g}, vartheta = {ws['vartheta']:.4g}", highlight=False)
    console.print(f"Ultimate bound ||E|| <= {d['ultimate_bound']:.4g}  (per channel, RSS: "
                  f"{d['per_channel_bound_rss']:.4g}; peak-to-peak bound of the same linear "
                  f"system: {d['l1_peak_bound_norm']:.4g})", highlight=False)
    for n in d["notes"]:
        console.print(f"  note: {n}", highlight=False)
    return EXIT_OK


def add_commands(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="run the paper's scenarios and write figures "
                              "and report.md/report.html")
    p.add_argument("--out", metavar="DIR", default="results/reproduce",
                   help="output directory (default: results/reproduce)")
    p.add_argument("--scenarios", metavar="DIR", default=None,
                   help="directory of the paper's scenario files (default: ./scenarios)")
    p.add_argument("--docs", metavar="FILE", default=None,
                   help="also write the report's narrative to FILE (e.g. docs/reproduction.md)")
    p.add_argument("--no-figures", action="store_true", help="runs and report only")
    p.set_defaults(func=cmd_reproduce)
    b = subparsers.add_parser("bound", help="stability certificate (model.md §2f) of a scenario")
    b.add_argument("scenario", help="scenario TOML file")
    b.add_argument("--theta", type=theta_arg, default=0.5,
                   help="theta in (0, 1) of the bound (default 1/2, the minimiser)")
    b.add_argument("--json", action="store_true", help="print every number as JSON")
    b.set_defaults(func=cmd_bound)
