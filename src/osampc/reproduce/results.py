"""Reading the files `osampc reproduce` writes (runner.py writes them, report.py reads them):
OUT/runs/NAME/summary.json, OUT/poles.json, OUT/certificate/NAME.json."""

from __future__ import annotations

import json
from pathlib import Path


def load_summaries(out: str | Path) -> dict[str, dict]:
    """Every OUT/runs/NAME/summary.json, by NAME."""
    runs = {}
    for p in sorted((Path(out) / "runs").glob("*/summary.json")):
        runs[p.parent.name] = json.loads(p.read_text(encoding="utf-8"))
    return runs


def load_poles(out: str | Path) -> dict:
    """OUT/poles.json (closed-loop poles, poles.py)."""
    return json.loads((Path(out) / "poles.json").read_text(encoding="utf-8"))


def load_certificates(out: str | Path) -> dict[str, dict]:
    return {p.stem: json.loads(p.read_text(encoding="utf-8"))
            for p in sorted((Path(out) / "certificate").glob("*.json"))}
