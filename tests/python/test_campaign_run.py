"""Campaign runs: the dataset is the same bit for bit whatever the chunk size, the
worker count and the scheduler (local pool, Dask LocalCluster); a campaign killed
(SIGKILL) half-way and resumed ends with the dataset of an uninterrupted run; a
changed campaign file refuses to resume."""

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.compute as pc
import pytest
import tomli_w

from osampc import _native as nat
from osampc.campaign.chunks import run_chunk
from osampc.campaign.draws import draw
from osampc.campaign.runner import ResumeError, chunk_path, read_dataset, run_campaign
from osampc.campaign.spec import load_campaign

ROOT = Path(__file__).resolve().parents[2]


def write_campaign(tmp_path: Path, draws=10, chunk=3, extra="") -> Path:
    """A short payload drop (6 s, release at 4 s) as the base, two controllers."""
    base = tomllib.loads((ROOT / "scenarios/bench/payload-drop.toml").read_text(encoding="utf-8"))
    base["simulation"]["duration"] = 6.0
    base["payload"]["release_time"] = 4.0
    (tmp_path / "base.toml").write_text(tomli_w.dumps(base), encoding="utf-8")
    path = tmp_path / "campaign.toml"
    path.write_text(f'''base = "base.toml"
draws = {draws}
seed = 3
controllers = ["osa-integral", "pid"]
chunk = {chunk}

[[parameter]]
path = "payload.weight_N"
distribution = "uniform"
low = 4.0
high = 8.0

[[parameter]]
path = "vehicle.mass"
distribution = "uniform"
low = 0.55
high = 0.75

[[parameter]]
path = "noise.variance"
distribution = "choice"
values = [0.0, 1e-4]
{extra}''', encoding="utf-8")
    return path


def same_bits(a, b) -> bool:
    """Two tables equal bit for bit (NaN included, which Table.equals calls unequal)."""
    if not a.schema.equals(b.schema) or a.num_rows != b.num_rows:
        return False
    for x, y in zip(a.columns, b.columns):
        if x.type == "double":
            if x.to_numpy().tobytes() != y.to_numpy().tobytes():
                return False
        elif x.to_pylist() != y.to_pylist():
            return False
    return True


def with_chunk(c, chunk):
    from dataclasses import replace
    return replace(c, spec=c.spec.model_copy(update={"chunk": chunk}))


def test_rows_are_the_draws_flown_by_every_controller(tmp_path):
    c = load_campaign(write_campaign(tmp_path))
    out = run_campaign(c, tmp_path / "out", workers=1)
    assert (out.chunks, out.written, out.skipped, out.interrupted) == (out.chunks, out.chunks, 0,
                                                                       False)
    t = read_dataset(tmp_path / "out")
    assert t.num_rows == 10 * 2
    assert t.column("run").to_pylist() == [r for r in range(10) for _ in range(2)]
    assert t.column("controller").to_pylist() == ["osa-integral", "pid"] * 10
    for row in t.to_pylist():
        d = draw(c, row["run"])
        assert row["seed"] == d.seed
        assert all(row[f"param.{k}"] == v for k, v in d.params.items())
        assert row["delivered"] == (abs(row["metric.release_error"]) <= 0.05)
        assert row["fault"] == ""
        assert row["metric.ticks"] == 600
    assert set(t.column_names) >= {f"metric.{m}" for m in nat.RUN_METRICS}
    meta = json.loads((tmp_path / "out" / "campaign.json").read_text(encoding="utf-8"))
    assert meta["campaign_text"] == c.text and meta["base_text"] == c.base_text
    assert (meta["seed"], meta["draws"], meta["reference"]) == (3, 10, "osa-integral")
    # noise.variance is shared by a C call: each chunk holds one value of it
    assert set(t.column("param.noise.variance").to_pylist()) == {0.0, 1e-4}
    for k in range(out.chunks):
        import pyarrow.parquet as pq
        chunk = pq.read_table(chunk_path(tmp_path / "out", k))
        assert len(set(chunk.column("param.noise.variance").to_pylist())) == 1


def test_chunk_size_and_workers_do_not_change_the_dataset(tmp_path):
    c = load_campaign(write_campaign(tmp_path))
    run_campaign(with_chunk(c, 1), tmp_path / "a", workers=1)
    run_campaign(with_chunk(c, 4), tmp_path / "b", workers=2)
    a, b = read_dataset(tmp_path / "a"), read_dataset(tmp_path / "b")
    assert same_bits(a, b)
    # and a run alone in its chunk
    single = run_chunk(c, [draw(c, 7)])
    assert same_bits(single, a.filter(pc.equal(a.column("run"), 7)))
    # runs of different noise (a config field) cannot share a C call
    noise = {r: draw(c, r).params["noise.variance"] for r in range(c.draws)}
    mixed = [min(r for r in noise if noise[r] == 0.0), min(r for r in noise if noise[r] > 0.0)]
    with pytest.raises(ValueError, match="must share the drawn config"):
        run_chunk(c, [draw(c, r) for r in mixed])


def test_dask_local_cluster_gives_the_pool_dataset(tmp_path):
    c = load_campaign(write_campaign(tmp_path))
    run_campaign(c, tmp_path / "pool", workers=2)
    run_campaign(c, tmp_path / "dask", scheduler="local", workers=2)
    assert same_bits(read_dataset(tmp_path / "dask"), read_dataset(tmp_path / "pool"))


def _cli(*args):
    return [sys.executable, "-m", "osampc.cli", "campaign", *map(str, args)]


def test_kill_half_way_then_resume(tmp_path):
    path = write_campaign(tmp_path, draws=24, chunk=1)
    c = load_campaign(path)
    run_campaign(c, tmp_path / "whole", workers=1)
    n = len(list((tmp_path / "whole" / "runs").glob("chunk-*.parquet")))
    assert n == 24

    out = tmp_path / "killed"
    proc = subprocess.Popen(_cli(path, "--out", out, "--workers", "1"), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list((out / "runs").glob("chunk-*.parquet"))) >= n // 2:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)       # the CLI and its worker, mid-write possibly
    proc.wait()
    done = len(list((out / "runs").glob("chunk-*.parquet")))
    assert 0 < done < n, done

    res = subprocess.run(_cli(path, "--out", out, "--workers", "1", "--resume"),
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    assert f"{done} already there" in res.stdout
    assert same_bits(read_dataset(out), read_dataset(tmp_path / "whole"))
    assert not list((out / "runs").glob(".*.tmp"))


def test_changed_campaign_refuses_to_resume(tmp_path):
    path = write_campaign(tmp_path, draws=4)
    run_campaign(load_campaign(path), tmp_path / "out", workers=1)
    with pytest.raises(ResumeError, match="already holds a campaign"):
        run_campaign(load_campaign(path), tmp_path / "out", workers=1)
    with pytest.raises(ResumeError, match="started with 4 runs, not 5"):
        run_campaign(load_campaign(path).with_draws(5), tmp_path / "out", resume=True)
    path.write_text(path.read_text(encoding="utf-8") + "# a comment\n", encoding="utf-8")
    res = subprocess.run(_cli(path, "--out", tmp_path / "out", "--resume"),
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 2
    lines = [line for line in res.stdout.splitlines() if "error" in line]
    assert len(lines) == 1 and "the campaign file changed" in lines[0], res.stdout


def test_resume_of_a_complete_campaign_writes_nothing(tmp_path):
    c = load_campaign(write_campaign(tmp_path, draws=4))
    first = run_campaign(c, tmp_path / "out", workers=1)
    again = run_campaign(c, tmp_path / "out", workers=1, resume=True)
    assert (again.written, again.skipped) == (0, first.chunks)
    assert np.isfinite(read_dataset(tmp_path / "out").column("metric.rmse_z").to_numpy()).all()


def test_ctrl_c_stops_cleanly_and_keeps_the_chunks(tmp_path):
    path = write_campaign(tmp_path, draws=24, chunk=1)
    out = tmp_path / "out"
    proc = subprocess.Popen(_cli(path, "--out", out, "--workers", "1"), start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list((out / "runs").glob("chunk-*.parquet"))) >= 4:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)           # Ctrl-C reaches the CLI
    text, _ = proc.communicate(timeout=300)
    done = len(list((out / "runs").glob("chunk-*.parquet")))
    assert proc.returncode == 130, text
    assert "Continue with --resume" in text and 0 < done < 24, (done, text)
    res = subprocess.run(_cli(path, "--out", out, "--resume"), capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    run_campaign(load_campaign(path), tmp_path / "whole", workers=1)
    assert same_bits(read_dataset(out), read_dataset(tmp_path / "whole"))
