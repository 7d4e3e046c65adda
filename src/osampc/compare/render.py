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


# The thrust panel shows U1 averaged over this window: under the paper's noise U1 moves by
# several newtons from tick to tick and ten such traces hide one another; the mean keeps
# the saturation plateaus and the drop. The table has the tick-level figures.
THRUST_MEAN_WINDOW = 0.2  # [s]


# tab10 with red and grey swapped, so that osa-flight (the registry's eighth) is red
PALETTE = ("C0", "C1", "C2", "C7", "C4", "C5", "C6", "C3", "C9", "C8")


def line_style(name: str, index: int) -> dict:
    """How a controller is drawn in the overlays: the same colour in every figure (tab10, by
    its place in the registry; `index`, its place among those flown, for one outside it),
    solid for the OSA family and dashed for the baselines, and the pair the flight benchmark
    compares (osa-flight, lqr-flight) thicker."""
    flight = name.endswith("-flight")
    place = controllers.BENCHMARK.index(name) if name in controllers.BENCHMARK else index
    return {"color": PALETTE[place % len(PALETTE)],
            "ls": "-" if name in controllers.OSA_FAMILY else "--",
            "lw": 1.8 if flight else 1.0, "zorder": 3 if flight else 2}


def moving_mean(values, window: int):
    """values averaged over `window` samples centred on each one (shorter at the ends)."""
    import numpy as np  # noqa: PLC0415
    from scipy.ndimage import uniform_filter1d  # noqa: PLC0415
    values = np.asarray(values, dtype=float)
    return values if window <= 1 else uniform_filter1d(values, window, mode="nearest")


def plot_scenario(name: str, runs, sc, path: Path) -> None:
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    fig, axes = plt.subplots(4, 1, figsize=(11, 10), sharex=True, layout="constrained")
    ref = None
    window = 1
    for index, r in enumerate(runs):
        if r.arrays is None:
            continue
        a = r.arrays
        if ref is None:
            ref = reference(sc, a["t"])
            for ax, k in zip(axes[:3], range(3)):
                ax.plot(a["t"], ref[:, k], color="0.35", ls=(0, (1, 1.5)), lw=1.6,
                        label="reference", zorder=4)
            if len(a["t"]) > 1:
                window = max(1, round(THRUST_MEAN_WINDOW / float(a["t"][1] - a["t"][0])))
        # a failed run (rolled over, diverged) dotted, what failed in the legend (the
        # status's words before its numbers: the table has them)
        ok = r.status == "ok"
        label = r.controller if ok else f"{r.controller} ({_failure(r.status)})"
        style = line_style(r.controller, index)
        if not ok:
            style["ls"] = ":"
        for ax, key in zip(axes[:3], ("x", "y", "z")):
            ax.plot(a["t"], a[key], label=label, **style)
        axes[3].plot(a["t"], moving_mean(a["U1"], window), label=label, **style)
    thrust = (f"U1 thrust [N], {THRUST_MEAN_WINDOW:g} s mean" if window > 1 else "U1 thrust [N]")
    for ax, lab in zip(axes, ("x [m]", "y [m]", "z [m]", thrust)):
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[3].axhline(sc.controller.U_max[0], color="gray", lw=0.8, ls=":")
    axes[3].annotate("U1_max", (1.0, sc.controller.U_max[0]), xycoords=("axes fraction", "data"),
                     ha="right", va="top", fontsize=7, color="gray")
    axes[-1].set_xlabel("time t [s]")
    # one legend for the four panels, outside them: inside, it covered the x trace
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", fontsize=8, frameon=False,
               handlelength=3, title="solid: OSA family\ndashed: baselines",
               title_fontsize=7, alignment="left")
    fig.suptitle(f"{name}: {sc.description or ''}", fontsize=10)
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
