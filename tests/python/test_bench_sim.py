"""bench/bench_sim.py's RotorPy case (issue 10) without torch: what the bench prints and writes
to --json when RotorPy's batched path cannot be imported, and the cases and ratios it makes of
RotorPy's rates (given here, not measured)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ISSUE_KEYS = {"plant", "n", "path", "threads", "vehicle_steps_per_s"}   # issue 10's schema


def bench_sim():
    spec = importlib.util.spec_from_file_location("bench_sim", ROOT / "bench" / "bench_sim.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module   # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


def test_without_torch_the_bench_says_so_and_writes_no_rotorpy_case(monkeypatch):
    bench = bench_sim()
    monkeypatch.setitem(sys.modules, "torch", None)   # import torch raises ImportError
    figures = bench.rotorpy_figures(repeat=1)
    assert isinstance(figures, str) and "not measured" in figures
    lines, cases = bench.rotorpy_report(figures, {1000: 7e6, 10_000: 7e6}, 1.6e7)
    assert cases == []
    assert lines == [f"  RotorPy BatchedMultirotor: {figures}"]


def test_rotorpy_cases_keep_the_schema_and_the_ratio_is_ours_over_rotorpy():
    bench = bench_sim()
    figures = bench.RotorPyFigures("rotorpy 3.0.0", {1000: (2e4, 1e4), 10_000: (5e4, 2.5e4)})
    lines, cases = bench.rotorpy_report(figures, {1000: 4e6, 10_000: 6e6}, 1.5e7)
    cases = json.loads(json.dumps({"cases": cases}))["cases"]   # as --json writes them
    assert [(c["n"], c["path"], c["threads"], c["vehicle_steps_per_s"]) for c in cases] == [
        (1000, "rotorpy", bench.ROTORPY_THREADS, 2e4), (10_000, "rotorpy", bench.ROTORPY_THREADS, 5e4)]
    assert all(ISSUE_KEYS <= set(c) and c["plant"] in ("paper", "rigid") for c in cases)
    rows = [line.split() for line in lines if line.split()[0] in ("1000", "10000")]
    assert [float(row[-1]) for row in rows] == [200.0, 120.0]   # ours / rotorpy
    assert "= 300.0 x RotorPy's rate" in lines[-1]              # rigid 1.5e7 / 5e4
    assert bench.ROTORPY_STEP in "\n".join(lines) and bench.OURS_STEP in "\n".join(lines)
