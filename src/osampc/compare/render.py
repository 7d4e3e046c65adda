"""Presenting the benchmark: table.csv / table.md, the overlay plots, docs/benchmarks.md.

docs/benchmarks.md is templates/benchmarks.md.j2 filled from table.csv (and meta.json): the
numbers, and every comparison word through metrics.verdicts and metrics.findings.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from .. import controllers
from ..faults import label_of
from ..prose import render
from .metrics import COLUMNS, METRIC_KEYS, TIE_RELATIVE, findings, reference, verdicts
from .run import FAILED

DOC_PATH = Path("docs/benchmarks.md")
TEXT_KEYS = ("scenario", "controller", "status")


def cell(v, key) -> str:
    """A table cell: the number rounded for reading, "—" if missing."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if isinstance(v, str):
        return v
    if abs(v) < 1e-9:
        return "0"
    if key in ("t_med_us", "t_max_us"):
        return f"{v:.0f}" if v >= 10 else f"{v:.1f}"
    if key in ("at_bound", "rotor_viol"):
        return f"{v:.1f}"
    if key.startswith("effort"):
        return f"{v:.4g}"
    return f"{v:.3g}"


def rows_of(runs) -> list[dict]:
    rows = []
    for r in runs:
        row = {"scenario": r.scenario, "controller": r.controller, "status": r.status}
        for key in METRIC_KEYS:
            row[key] = r.metrics.get(key)
        rows.append(row)
    return rows


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow([k for k, _, _ in COLUMNS])
        for row in rows:
            w.writerow(["" if row[k] is None else (f"{row[k]:.9g}" if isinstance(row[k], float)
                                                   else row[k]) for k, _, _ in COLUMNS])


def read_csv(path: Path) -> list[dict]:
    rows = []
    with open(path, newline="", encoding="utf-8") as f:
        for rec in csv.DictReader(f):
            row = {}
            for k, _, _ in COLUMNS:
                v = rec.get(k, "")
                if k in TEXT_KEYS:
                    row[k] = v
                else:
                    row[k] = float(v) if v not in ("", None) else None
            rows.append(row)
    return rows


def markdown_table(rows: list[dict]) -> str:
    out = []
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    head = [f"{label} [{unit}]" if unit else label for k, label, unit in COLUMNS[1:]]
    for s in scenarios:
        out.append(f"### {s}\n")
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "|".join(["---"] * 2 + ["---:"] * (len(head) - 2)) + "|")
        for r in (r for r in rows if r["scenario"] == s):
            cells = [r["controller"], r["status"]] + [cell(r[k], k) for k in METRIC_KEYS]
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def _failure(status: str) -> str:
    """The label of a failed run's fault ("rolled over", "error: ValueError", faults.py)."""
    return label_of(status.removeprefix(FAILED))


def plot_scenario(name: str, runs, sc, path: Path) -> None:
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    # constrained layout: it makes room for a legend of every controller, where tight_layout
    # warned that it could not
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True, layout="constrained")
    ref = None
    for r in runs:
        if r.arrays is None:
            continue
        a = r.arrays
        if ref is None:
            ref = reference(sc, a["t"])
            for ax, k in zip(axes[:3], range(3)):
                ax.plot(a["t"], ref[:, k], "k--", lw=1, label="reference")
        # a failed run (rolled over, diverged) dotted, what failed in the legend (the
        # status's words before its numbers: the table has them)
        ok = r.status == "ok"
        label = r.controller if ok else f"{r.controller} ({_failure(r.status)})"
        for ax, key in zip(axes, ("x", "y", "z", "U1")):
            ax.plot(a["t"], a[key], lw=1, ls="-" if ok else ":", label=label)
    for ax, lab in zip(axes, ("x [m]", "y [m]", "z [m]", "U1 thrust [N]")):
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[3].axhline(sc.controller.U_max[0], color="gray", lw=0.8, ls=":")
    axes[-1].set_xlabel("time t [s]")
    axes[0].legend(loc="best", fontsize=7, ncol=4)
    axes[0].set_title(f"{name}: {sc.description or ''}", fontsize=9)
    fig.savefig(path, dpi=90)
    plt.close(fig)


# --- docs/benchmarks.md ----------------------------------------------------------------

def _scenarios(meta: dict) -> tuple[list[dict], float | None]:
    """The scenario table of the doc, and the shortest control period among them [s]."""
    from ..scenario import load_scenario  # noqa: PLC0415
    out, periods = [], []
    for p in meta.get("scenarios", []):
        try:
            sc = load_scenario(p)
        except Exception:  # noqa: BLE001 - the doc lists it as not loadable
            out.append({"path": p, "description": "(not loadable)", "duration": None})
            continue
        out.append({"path": p, "description": sc.description or "",
                    "duration": sc.simulation.duration})
        periods.append(sc.simulation.dt_control)
    return out, (min(periods) if periods else None)


def render_doc(rows: list[dict], results: Path) -> str:
    results = Path(results)
    meta = {}
    if (results / "meta.json").exists():
        meta = json.loads((results / "meta.json").read_text(encoding="utf-8"))
    scenarios, period = _scenarios(meta)
    from ..metrics import ROTOR_LIMIT_TOLERANCE  # noqa: PLC0415
    return render(
        "benchmarks.md.j2", results=str(results), meta=meta, rows=rows,
        n_bad=sum(1 for r in rows if r["status"] != "ok"),
        total_wall_s=sum(meta.get("run_wall_s", {}).values()),
        controller_table=controllers.markdown_table(controllers.BENCHMARK),
        scenarios=scenarios, verdicts=verdicts(rows),
        f=findings(rows, period if period is not None else math.nan),
        tie_percent=100 * TIE_RELATIVE, rotor_tolerance=ROTOR_LIMIT_TOLERANCE,
        table=markdown_table(rows))


def write_doc(results: Path, doc: Path) -> None:
    rows = read_csv(Path(results) / "table.csv")
    Path(doc).write_text(render_doc(rows, Path(results)), encoding="utf-8")
