"""Issue 14, nothing half-written: `osampc run` writes its files in a temporary directory
inside --out and moves them under their final names only when the run is complete
(osampc.outputs). SIGINT and SIGTERM stop the run at a chunk boundary: exit 130 / 143, one
line on stderr, the previous results untouched, the partial log in OUT/interrupted/ with a
summary.json that says "interrupted". A run that fails half-way leaves --out as it was."""

from __future__ import annotations

import errno
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from osampc import simulate
from osampc.cli import EXIT_FAILURE, main
from osampc.outputs import INTERRUPTED_DIR, PARTIAL_PREFIX

SHORT = """
name = "short"
[simulation]
duration = 2.0
[[setpoints]]
t = 0.0
z = 1.0
"""
# 3,000,000 ticks: the full run takes a minute and about 1 GB; the tests stop it after
# a few chunks.
LONG = SHORT.replace('"short"', '"long"').replace("duration = 2.0", "duration = 15000.0")  # a log below the 1 GiB warning


def _files(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}


@pytest.fixture
def previous_results(tmp_path):
    """--out with the results of a complete short run, and the scenario files."""
    (tmp_path / "short.toml").write_text(SHORT)
    (tmp_path / "long.toml").write_text(LONG)
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "short.toml"), "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["status"] == "complete"
    return out, _files(out)


def _start_and_signal(scenario: Path, out: Path, signum: int) -> subprocess.CompletedProcess:
    """`osampc run` in a subprocess, signalled once its partial CSV holds some chunks."""
    proc = subprocess.Popen([sys.executable, "-m", "osampc.cli", "run", str(scenario),
                             "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        partial = list(out.glob(f"{PARTIAL_PREFIX}*/timeseries.csv"))
        if partial and partial[0].stat().st_size > 10 * simulate.CHUNK_TICKS * 100:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be signalled"
    proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=60)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_the_run_at_a_chunk_boundary(previous_results, signum, code):
    out, before = previous_results
    long = out.parent / "long.toml"
    done = _start_and_signal(long, out, signum)
    name = signal.Signals(signum).name

    assert done.returncode == code, done.stderr
    err = done.stderr.strip().splitlines()
    assert len(err) == 1 and f"interrupted by {name}" in err[0], err
    assert "Traceback" not in done.stderr
    # the final names still hold the previous complete run, byte for byte
    assert _files(out) == before
    assert not list(out.glob(f"{PARTIAL_PREFIX}*"))
    # what was done is kept, whole chunks, and says what it is
    kept = out / INTERRUPTED_DIR
    summary = json.loads((kept / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["signal"] == name
    assert summary["ticks_total"] == 1_500_000
    assert 0 < summary["ticks_done"] < summary["ticks_total"]
    assert summary["ticks_done"] % simulate.CHUNK_TICKS == 0
    rows = (kept / "timeseries.csv").read_text().splitlines()
    assert len(rows) == 1 + summary["ticks_done"]
    assert f"{summary['ticks_done']} of 1500000 ticks" in err[0]

    # a re-run into the same --out works and clears the interrupted one
    assert main(["run", str(out.parent / "short.toml"), "--out", str(out), "--seed", "3"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["seed"] == 3
    assert summary["ticks_done"] == summary["ticks_total"] == 200
    assert not kept.exists() and not list(out.glob(f"{PARTIAL_PREFIX}*"))


def _fail_on_third_call(original, exc: BaseException):
    calls = []

    def fail(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise exc
        return original(*args, **kwargs)

    return fail


@pytest.mark.parametrize("where, failure, message", [
    (simulate.CsvLog, OSError(errno.ENOSPC, "No space left on device"), "No space left"),
    (simulate.Simulator, simulate.SimulationError("osa_sim_run failed (code 1)"),
     "osa_sim_run failed"),
], ids=["disk-full", "simulator-error"])
def test_a_failure_mid_run_leaves_the_previous_results(previous_results, monkeypatch, capsys,
                                                        where, failure, message):
    out, before = previous_results
    capsys.readouterr()
    method = "write" if where is simulate.CsvLog else "run"
    monkeypatch.setattr(where, method, _fail_on_third_call(getattr(where, method), failure))
    assert main(["run", str(out.parent / "long.toml"), "--out", str(out)]) == EXIT_FAILURE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0], err
    assert _files(out) == before
    assert sorted(p.name for p in out.iterdir()) == ["summary.json", "timeseries.csv"]


ROOT = Path(__file__).resolve().parents[2]


def _signal_group_when_partial(args: list[str], out: Path, signum: int, settle: float):
    """The CLI in its own process group, signalled as a terminal's Ctrl-C would (the whole
    group: the parent and any worker it forked) once its partial directory exists."""
    import os  # noqa: PLC0415

    proc = subprocess.Popen([sys.executable, "-m", "osampc.cli", *args], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if list(out.glob(f"{PARTIAL_PREFIX}*")):
            break
        time.sleep(0.05)
    time.sleep(settle)
    assert proc.poll() is None, "the command ended before it could be signalled"
    os.killpg(proc.pid, signum)
    stdout, stderr = proc.communicate(timeout=120)
    return proc.returncode, stderr


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_reproduce_and_compare_stopped_by_a_signal_leave_the_previous_results(tmp_path, signum,
                                                                              code):
    """reproduce (the runs, figures, report) and compare (NMPC's whole mission on two
    forked workers) write into place only when complete; stopped, they leave --out as it was
    and say so in one line, no worker prints a traceback."""
    for out, args, settle in [
        (tmp_path / "repro", ["reproduce", "--scenarios", str(ROOT / "scenarios")], 1.0),
        (tmp_path / "cmp", ["compare", "--jobs", "2", "--controllers", "nmpc", "osa",
                            "--scenarios", str(ROOT / "scenarios/bench/mission-feasible.toml"),
                            str(ROOT / "scenarios/bench/gust.toml")], 3.0),
    ]:
        out.mkdir()
        (out / "table.md").write_text("previous\n")
        (out / "report.md").write_text("previous\n")
        rc, stderr = _signal_group_when_partial([*args, "--out", str(out)], out, signum, settle)
        assert rc == code, stderr
        err = stderr.strip().splitlines()
        assert len(err) == 1 and f"interrupted by {signal.Signals(signum).name}" in err[0], err
        assert sorted(p.name for p in out.iterdir()) == ["report.md", "table.md"]
        assert (out / "table.md").read_text() == (out / "report.md").read_text() == "previous\n"


def test_a_signal_during_an_import_is_raised_after_it():
    """A signal that arrives while a module initialises would leave it half made (an
    ImportError in place of the signal, and a C extension that can abort the interpreter at
    exit: seen once in `make test`). The guard tries it again every RETRY_S until the
    import system's frames are gone, then raises it."""
    from types import SimpleNamespace  # noqa: PLC0415

    from osampc.interrupt import Interrupted, SignalGuard  # noqa: PLC0415

    def frames(*names):
        frame = None
        for name in names:
            frame = SimpleNamespace(f_code=SimpleNamespace(co_filename=name), f_back=frame)
        return frame

    in_import = frames("cli.py", "<frozen importlib._bootstrap>", "pyplot.py")
    outside = frames("cli.py", "reproduce.py")
    with SignalGuard() as guard:
        assert guard._handle(signal.SIGINT, in_import) is None      # not raised inside
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 0            # but asked again soon
        assert guard._again(signal.SIGALRM, in_import) is None
        with pytest.raises(Interrupted) as stopped:
            guard._again(signal.SIGALRM, outside)
        assert stopped.value.exit_code == 130
    assert signal.getitimer(signal.ITIMER_REAL)[0] == 0              # disarmed on exit
