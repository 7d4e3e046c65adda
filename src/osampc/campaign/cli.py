"""`osampc campaign CAMPAIGN.toml --out DIR [--runs N] [--scheduler local|tcp://HOST:PORT]
[--workers K] [--resume]`: runs a campaign with a progress bar, then writes its
report (osampc.campaign.report.write_report). `osampc campaign-report DIR`
rebuilds the report from the dataset alone.

Exit codes: 0 done; 2 invalid campaign file, or DIR refuses this campaign (one
line says why); 130 stopped by Ctrl-C (the chunks written are kept: --resume)."""

from __future__ import annotations

import time

from ..errors import require_extra

EXIT_OK, EXIT_INVALID, EXIT_INTERRUPTED = 0, 2, 130


def add_commands(subparsers) -> None:
    """Adds `campaign` to osampc's subcommands (cli.build_parser)."""
    p = subparsers.add_parser(
        "campaign", help="Monte Carlo campaign: every controller on the same random draws of "
        "a scenario's parameters, per-run metrics to DIR/runs/ (Parquet)")
    p.add_argument("campaign", metavar="CAMPAIGN.toml", help="campaign file (campaigns/*.toml)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--runs", type=int, metavar="N", help="number of draws (default: the file's)")
    p.add_argument("--scheduler", metavar="local|tcp://HOST:PORT",
                   help="default: a local process pool; local: a Dask LocalCluster; "
                        "tcp://HOST:PORT: an existing Dask cluster")
    p.add_argument("--workers", type=int, metavar="K", help="worker processes (default: cores)")
    p.add_argument("--resume", action="store_true",
                   help="continue DIR: skip the chunks already written")
    p.set_defaults(func=cmd_campaign)
    r = subparsers.add_parser(
        "campaign-report", help="rebuild DIR/summary.json, DIR/report.html and DIR/worst/ from "
        "a campaign's dataset alone")
    r.add_argument("out", metavar="DIR", help="a campaign's output directory")
    r.set_defaults(func=cmd_campaign_report)


def cmd_campaign_report(args, console) -> int:
    require_extra("osampc campaign-report", "campaign", "pyarrow", "tomli_w")
    from .report import CampaignReportError, write_report  # noqa: PLC0415 (pyarrow on demand)
    try:
        path = write_report(args.out)
    except CampaignReportError as exc:
        console.print(f"[bold red]error[/bold red]: {exc}", highlight=False)
        return EXIT_INVALID
    console.print(f"Report: {path}, {args.out}/summary.json, {args.out}/worst/", highlight=False)
    return EXIT_OK


def _progress(console):
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn,  # noqa: PLC0415
                               TextColumn, TimeElapsedColumn, TimeRemainingColumn)
    from rich.text import Text  # noqa: PLC0415

    class RunsPerSecond(ProgressColumn):
        def render(self, task):
            speed = task.finished_speed or task.speed
            return Text("—  runs/s" if speed is None else f"{speed:,.0f} runs/s")

    return Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                    RunsPerSecond(), TimeElapsedColumn(), TextColumn("ETA"),
                    TimeRemainingColumn(), console=console)


def cmd_campaign(args, console) -> int:
    # the Parquet dataset and the report's worst runs always; Dask only on a Dask scheduler
    # (the default is a process pool)
    require_extra("osampc campaign", "campaign", "pyarrow", "tomli_w",
                  *(("distributed",) if args.scheduler else ()))
    from .runner import ResumeError, run_campaign  # noqa: PLC0415 (pyarrow on demand)
    from .spec import CampaignError, load_campaign  # noqa: PLC0415
    # a CampaignError goes to cli.main's one error path (one line on stderr, exit 2)
    campaign = load_campaign(args.campaign)
    if args.runs is not None:
        campaign = campaign.with_draws(args.runs)
    s = campaign.spec
    where = args.scheduler or f"local process pool ({args.workers or 'all'} workers)"
    console.print(f"Campaign {args.campaign}: {s.draws} draws x {len(s.controllers)} controllers "
                  f"({', '.join(s.controllers)}), seed {s.seed}, chunks of {s.chunk}, on {where}",
                  highlight=False)
    start = time.perf_counter()
    with _progress(console) as bar:
        task = bar.add_task("runs", total=None)

        def on_start(total, done):
            bar.update(task, total=total, completed=done)

        try:
            outcome = run_campaign(campaign, args.out, args.scheduler, args.workers, args.resume,
                                   on_chunk=lambda rows: bar.advance(task, rows),
                                   on_start=on_start)
        except (ResumeError, CampaignError, ValueError) as exc:
            bar.stop()
            console.print(f"[bold red]error[/bold red]: {str(exc).splitlines()[0]}", markup=True)
            return EXIT_INVALID
        except KeyboardInterrupt:  # before the first chunk (while drawing and checking)
            bar.stop()
            console.print("Stopped before any chunk was written.")
            return EXIT_INTERRUPTED
    wall = time.perf_counter() - start
    written = f"{outcome.written} chunks written, {outcome.skipped} already there"
    if outcome.interrupted:
        console.print(f"Stopped: {written}, of {outcome.chunks}. Continue with --resume.")
        return EXIT_INTERRUPTED
    console.print(f"Done in {wall:.1f} s: {written}; dataset {args.out}/runs/ (Parquet), "
                  f"{args.out}/campaign.json", highlight=False)
    from . import report  # noqa: PLC0415 (the statistics and report.html)
    report.write_report(args.out)
    console.print(f"Report: {args.out}/report.html, {args.out}/summary.json", highlight=False)
    return EXIT_OK
