"""Campaign throughput (issue 9): campaigns/paper-mission.toml, N draws x every
controller of the file, through `osampc campaign`'s engine (local process pool),
against the bare C loop over the same vehicles without the campaign machinery.

  .venv/bin/python bench/bench_campaign.py [--runs 10000] [--workers K] [--json FILE] [--out DIR]

Campaign: run_campaign() into a temporary directory: drawing and validating every
run, grouping, the per-run C metrics, Parquet files written atomically.
Bare loop: the same chunks in a process pool of the same size, each task only
building the vehicles of its (pre-built) scenarios and calling osa_sim_run over
all ticks for each controller, without metrics, draws, validation or output.
The machinery's cost is the ratio of their CPU times (workers' + main process's;
wall times are printed too, but on a shared machine they follow the other load).
The CPU time inside osa_sim_run alone (summed over the bare tasks) is the floor.
Both are measured --repeat times, alternately, and the best of each kept: on a shared
host one measurement of either moved by 8 % between runs.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import resource
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "campaigns" / "paper-mission.toml"


def bare_chunk(scenarios, controllers) -> float:
    """The C loop over these vehicles, every controller; returns the CPU seconds inside
    osa_sim_run."""
    from osampc.campaign.controllers import controller_for
    from osampc.params import osa_sim_vehicle
    from osampc.simulate import Simulator
    vehicles = [osa_sim_vehicle(s) for s in scenarios]
    in_c = 0.0
    for name in controllers:
        sc, ctl = controller_for(name, scenarios[0])
        sim = Simulator(sc, len(vehicles), controller=ctl, vehicles=vehicles, threads=1)
        start = time.process_time()
        sim.run(sc.n_ticks, log=False)
        in_c += time.process_time() - start
    return in_c


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=None, help="draws (default: the file's, 10,000)")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--repeat", type=int, default=2, help="campaign and bare loop, alternately; "
                    "the best CPU time of each is compared (default 2)")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--out", metavar="DIR", help="keep the campaign's dataset there (default: "
                    "a temporary directory, deleted)")
    args = ap.parse_args(argv)

    from osampc.campaign.chunks import plan_chunks
    from osampc.campaign.draws import scenario_of
    from osampc.campaign.runner import run_campaign
    from osampc.campaign.spec import load_campaign

    c = load_campaign(CAMPAIGN)
    if args.runs:
        c = c.with_draws(args.runs)
    controllers = list(c.spec.controllers)
    rows = c.draws * len(controllers)
    print(f"{CAMPAIGN.relative_to(ROOT)}: {c.draws} draws x {len(controllers)} controllers "
          f"= {rows} runs, {args.workers} workers, {os.cpu_count()} cores")

    best: dict = {}
    tasks = None
    for rep in range(args.repeat):  # alternately, the best of each kept (a shared host)
        cpu0, main0 = children_cpu(), time.process_time()
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            outcome = run_campaign(c, Path(args.out or Path(tmp) / f"out{rep}"),
                                   workers=args.workers)
            campaign_wall = time.perf_counter() - start
        campaign_cpu = children_cpu() - cpu0 + time.process_time() - main0
        print(f"campaign:  {campaign_wall:8.1f} s wall, {rows / campaign_wall:8.1f} runs/s, "
              f"{outcome.chunks} chunks; CPU {campaign_cpu:.1f} s")
        if campaign_cpu < best.get("campaign_cpu", float("inf")):
            best.update(campaign_cpu=campaign_cpu, campaign_wall=campaign_wall)
        if tasks is None:  # the campaign's own peak memory, before the bare loop's inputs
            peak_main = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            peak_worker = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
            tasks = [[scenario_of(c, d) for d in draws] for draws in plan_chunks(c)]

        cpu0, main0 = children_cpu(), time.process_time()
        start = time.perf_counter()
        with ProcessPoolExecutor(max_workers=args.workers,
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            in_c = sum(pool.map(bare_chunk, tasks, [controllers] * len(tasks)))
        bare_wall = time.perf_counter() - start
        bare_cpu = children_cpu() - cpu0 + time.process_time() - main0
        print(f"bare loop: {bare_wall:8.1f} s wall, {rows / bare_wall:8.1f} runs/s; CPU "
              f"{bare_cpu:.1f} s, of which in osa_sim_run {in_c:.1f} s")
        if bare_cpu < best.get("bare_cpu", float("inf")):
            best.update(bare_cpu=bare_cpu, bare_wall=bare_wall, in_c=in_c)
    campaign_cpu, campaign_wall = best["campaign_cpu"], best["campaign_wall"]
    bare_cpu, bare_wall, in_c = best["bare_cpu"], best["bare_wall"], best["in_c"]
    print(f"best of {args.repeat}: campaign CPU {campaign_cpu:.1f} s, bare loop CPU "
          f"{bare_cpu:.1f} s; the campaign's peak RSS: main {peak_main:.0f} MiB, largest "
          f"worker {peak_worker:.0f} MiB")
    ratio_wall = campaign_wall / bare_wall
    ratio_cpu = campaign_cpu / bare_cpu
    print(f"machinery: campaign / bare loop = {ratio_cpu:.3f} in CPU time (target <= 1.10), "
          f"{campaign_cpu / in_c:.3f} against osa_sim_run alone, {ratio_wall:.3f} in wall time")
    if args.json:
        Path(args.json).write_text(json.dumps({
            "campaign": str(CAMPAIGN.relative_to(ROOT)), "draws": c.draws,
            "controllers": controllers, "runs": rows, "workers": args.workers,
            "cores": os.cpu_count(), "chunks": outcome.chunks,
            "repeat": args.repeat,
            "campaign_wall_s": campaign_wall, "campaign_runs_per_s": rows / campaign_wall,
            "campaign_cpu_s": campaign_cpu, "bare_cpu_s": bare_cpu,
            "peak_rss_main_mib": peak_main, "peak_rss_worker_mib": peak_worker,
            "bare_wall_s": bare_wall, "bare_runs_per_s": rows / bare_wall,
            "bare_in_osa_sim_run_cpu_s": in_c, "ratio_wall": ratio_wall, "ratio_cpu": ratio_cpu,
        }, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
