"""Running a campaign: chunks to a scheduler, each finished chunk written to
DIR/runs/ atomically, DIR/campaign.json, resume.

Schedulers:
  None (default)       a local process pool on all cores (concurrent.futures, no server);
  "local"              a dask distributed.LocalCluster started here;
  "tcp://HOST:PORT"    an existing Dask cluster (its workers need osampc installed;
                       they return the rows, only this process writes files).

DIR/runs/chunk-<k>.parquet holds chunk k's rows; it is written under a temporary
name in the same directory and renamed (os.replace), so a file that exists is
complete. --resume skips the chunks whose file exists; campaign.json pins what
the directory was made from (the campaign file's sha256, the base scenario's
text, the number of runs), and a resume with anything else is refused.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pyarrow as pa
import pyarrow.parquet as pq

from .. import __version__
from ..scenario import parse_scenario
from .chunks import ROTOR_TOLERANCE, plan_chunks, run_chunk
from .controllers import flown_on
from .spec import Campaign

RUNS_DIR = "runs"
MANIFEST = "campaign.json"


class ResumeError(RuntimeError):
    """DIR cannot be (re)used for this campaign; the message is one line saying why."""


@dataclass
class Outcome:
    out: Path
    chunks: int          # chunks of the campaign
    written: int         # chunks written by this call
    skipped: int         # chunks found already written (resume)
    interrupted: bool
    wall_s: float


def chunk_path(out: Path, k: int) -> Path:
    return Path(out) / RUNS_DIR / f"chunk-{k:06d}.parquet"


def manifest(campaign: Campaign, n_chunks: int) -> dict:
    s = campaign.spec
    return {
        "campaign_path": campaign.source,
        "campaign_sha256": campaign.sha256,
        "campaign_text": campaign.text,
        "base_path": campaign.base_path,
        "base_text": campaign.base_text,
        "osampc_version": __version__,
        "seed": s.seed,
        "draws": s.draws,
        "controllers": list(s.controllers),
        "reference": s.reference_controller,
        "chunk": s.chunk,
        "chunks": n_chunks,
        "parameters": [p.path for p in s.parameter],
        # a campaign that draws estimator.enabled flies either, run by run
        "flown_on": (None if any(p.path == "estimator.enabled" for p in s.parameter)
                     else flown_on(list(s.controllers), parse_scenario(campaign.base,
                                                                       campaign.base_path))),
    }


def _check_resume(out: Path, campaign: Campaign, resume: bool) -> None:
    path = out / MANIFEST
    if not path.exists():
        return
    if not resume:
        raise ResumeError(f"{out} already holds a campaign: pass --resume to continue it, "
                          "or choose another --out")
    old = json.loads(path.read_text(encoding="utf-8"))
    if old.get("campaign_sha256") != campaign.sha256:
        raise ResumeError(f"cannot resume {out}: the campaign file changed (sha256 "
                          f"{old.get('campaign_sha256', '?')[:12]} in {MANIFEST}, "
                          f"{campaign.sha256[:12]} now)")
    if old.get("base_text") != campaign.base_text:
        raise ResumeError(f"cannot resume {out}: the base scenario {campaign.base_path} changed")
    if old.get("draws") != campaign.draws:
        raise ResumeError(f"cannot resume {out}: it was started with {old.get('draws')} runs, "
                          f"not {campaign.draws}")


def write_atomic(path: Path, table: pa.Table) -> None:
    """table to path as Parquet: a temporary file in the same directory, then rename."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_dataset(out: Path) -> pa.Table:
    """Every row of DIR/runs/, sorted by (run, controller order of the campaign)."""
    out = Path(out)
    files = sorted((out / RUNS_DIR).glob("chunk-*.parquet"))
    table = pa.concat_tables([pq.read_table(f) for f in files])
    order = json.loads((out / MANIFEST).read_text(encoding="utf-8"))["controllers"]
    rank = pa.array([order.index(c) for c in table.column("controller").to_pylist()],
                    type=pa.int64())
    table = table.append_column("_rank", rank).sort_by([("run", "ascending"),
                                                        ("_rank", "ascending")])
    return table.drop_columns(["_rank"])


def run_campaign(campaign: Campaign, out: Path, scheduler: str | None = None,
                 workers: int | None = None, resume: bool = False,
                 on_chunk: Callable[[int], None] | None = None,
                 on_start: Callable[[int, int], None] | None = None,
                 rotor_tolerance: float = ROTOR_TOLERANCE) -> Outcome:
    """Runs what DIR/runs/ lacks. on_start(total rows, rows already done) once, then
    on_chunk(rows) after each chunk written. KeyboardInterrupt stops cleanly: the
    chunks written stay; Outcome.interrupted says so."""
    start = time.perf_counter()
    out = Path(out)
    if scheduler not in (None, "local") and not str(scheduler).startswith("tcp://"):
        raise ValueError(f"--scheduler: 'local' or tcp://HOST:PORT, not {scheduler!r}")
    _check_resume(out, campaign, resume)
    chunks = plan_chunks(campaign)
    (out / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    for stale in (out / RUNS_DIR).glob(".chunk-*.tmp"):  # a write killed half-way
        stale.unlink()
    if not (out / MANIFEST).exists():
        (out / MANIFEST).write_text(json.dumps(manifest(campaign, len(chunks)), indent=1) + "\n",
                                    encoding="utf-8")
    n_ctl = len(campaign.spec.controllers)
    todo = [k for k in range(len(chunks)) if not chunk_path(out, k).exists()]
    if on_start:
        pending = set(todo)
        done_rows = sum(len(c) for k, c in enumerate(chunks) if k not in pending)
        on_start(campaign.draws * n_ctl, done_rows * n_ctl)
    tasks = [(k, chunks[k]) for k in todo]
    written = 0

    def store(k: int, table: pa.Table) -> None:
        nonlocal written
        write_atomic(chunk_path(out, k), table)
        written += 1
        if on_chunk:
            on_chunk(table.num_rows)

    run = _run_dask if scheduler else _run_pool
    interrupted = run(campaign, tasks, store, scheduler, workers, rotor_tolerance)
    return Outcome(out, len(chunks), written, len(chunks) - len(todo), interrupted,
                   time.perf_counter() - start)


def _run_pool(campaign, tasks, store, _scheduler, workers, rotor_tolerance) -> bool:
    import multiprocessing  # noqa: PLC0415
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait  # noqa: PLC0415
    if not tasks:
        return False
    workers = workers or os.cpu_count() or 1
    # spawn: fresh workers, no fork of a process running the progress bar's thread
    pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)),
                               mp_context=multiprocessing.get_context("spawn"))
    pending = {pool.submit(run_chunk, campaign, draws, rotor_tolerance): k for k, draws in tasks}
    try:
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                store(pending.pop(f), f.result())
        return False
    except KeyboardInterrupt:
        pool.shutdown(wait=True, cancel_futures=True)  # the running chunks end (or are interrupted)
        for f, k in pending.items():  # chunks that finished while stopping are kept
            if f.done() and not f.cancelled() and f.exception() is None:
                store(k, f.result())
        return True
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_dask(campaign, tasks, store, scheduler, workers, rotor_tolerance) -> bool:
    from distributed import Client, LocalCluster, as_completed  # noqa: PLC0415
    cluster = None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    futures = {}
    try:
        for k, draws in tasks:
            futures[client.submit(run_chunk, campaign, draws, rotor_tolerance, pure=False)] = k
        for f in as_completed(list(futures)):
            store(futures[f], f.result())
        return False
    except KeyboardInterrupt:
        client.cancel(list(futures))
        return True
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
