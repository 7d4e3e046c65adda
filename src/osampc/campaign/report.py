"""summary.json, report.html and worst/ of a campaign directory, from the
dataset alone (DIR/runs/ and DIR/campaign.json): `osampc campaign-report DIR`.

  DIR/summary.json   per controller and metric: mean and p5/p50/p95/p99 with
                     bootstrap 95 % intervals; the paired comparison against the
                     reference controller; the success rate with Wilson's interval;
                     the worst runs
  DIR/report.html    the same as tables, ECDF and violin plots (self-contained)
  DIR/worst/         the 10 worst runs of each controller as scenario files, each
                     with the `osampc run` command that replays it

Statistics: stats.py. Every file is written under a temporary name and renamed
into place, so an interrupted report leaves the previous one whole.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import math
import shlex
from pathlib import Path

import numpy as np

from .. import _native as nat
from ..faults import label_of
from ..outputs import write_atomic
from . import stats

# The metric that decides delivery (|z - z_target| at the release) and ranks the
# worst runs; where a campaign has no release, RANK_FALLBACK ranks them.
DELIVERY_ERROR = "metric.release_error"
RANK_FALLBACK = "metric.rmse_z"
N_WORST = 10
# Metrics with no "smaller is better": a count of ticks, a flag, the time of a roll-over
# (an earlier one is no win). Their distributions are shown, not paired comparisons.
NOT_RANKED = ("metric.ticks", "metric.non_finite", "metric.rolled_over_at")
# the metrics plotted (those of them present in the dataset)
PLOTTED = ("metric.release_error", "metric.rmse_z", "metric.drop_dev", "metric.rotor_viol")


class CampaignReportError(RuntimeError):
    """The directory is not a campaign's (no dataset, no campaign.json)."""


# --- reading -----------------------------------------------------------------------

def load_dataset(out: Path) -> dict[str, np.ndarray]:
    """DIR/runs/*.parquet as numpy columns, rows sorted by (run, controller)."""
    import pyarrow.dataset as ds  # noqa: PLC0415

    runs = Path(out) / "runs"
    files = sorted(p for p in runs.glob("*.parquet")) if runs.is_dir() else []
    if not files:
        raise CampaignReportError(f"{out}: no dataset (expected Parquet files in {runs})")
    table = ds.dataset([str(p) for p in files], format="parquet").to_table()
    cols = {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}
    order = np.lexsort((cols["controller"].astype(str), cols["run"]))
    return {k: v[order] for k, v in cols.items()}


def load_campaign(out: Path) -> dict:
    path = Path(out) / "campaign.json"
    if not path.is_file():
        raise CampaignReportError(f"{out}: no campaign.json")
    return json.loads(path.read_text())


def metric_names(cols: dict) -> list[str]:
    return sorted(k for k in cols if k.startswith("metric."))


def _per_controller(cols: dict, controller: str, name: str, runs: np.ndarray) -> np.ndarray:
    """Values of a metric for the controller, aligned on the given run indices (NaN if absent)."""
    sel = cols["controller"].astype(str) == controller
    by_run = dict(zip(cols["run"][sel].tolist(), cols[name][sel].astype(np.float64).tolist()))
    return np.array([by_run.get(int(r), math.nan) for r in runs], dtype=np.float64)


# --- summary -----------------------------------------------------------------------

def _rng(campaign: dict, salt: str) -> np.random.Generator:
    """A bootstrap generator of its own per (campaign seed, salt): the summary is
    the same whatever order it is computed in."""
    digest = hashlib.sha256(f"{campaign.get('seed', 0)}/{salt}".encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def rank_metric(cols: dict) -> str:
    if DELIVERY_ERROR in cols and np.any(np.isfinite(cols[DELIVERY_ERROR].astype(np.float64))):
        return DELIVERY_ERROR
    return RANK_FALLBACK


def summarize(cols: dict, campaign: dict, n_resamples: int = stats.N_RESAMPLES) -> dict:
    controllers = list(dict.fromkeys(campaign.get("controllers") or sorted(set(cols["controller"].astype(str)))))
    reference = campaign.get("reference") or controllers[0]
    runs = np.unique(cols["run"])
    names = metric_names(cols)
    values = {c: {m: _per_controller(cols, c, m, runs) for m in names} for c in controllers}
    out: dict = {
        "campaign": {"sha256": campaign.get("campaign_sha256"), "version": campaign.get("osampc_version"),
                     **{k: campaign.get(k) for k in ("seed", "draws", "controllers", "reference")}},
        "n_runs": int(runs.size),
        "controllers": controllers,
        "reference": reference,
        "definitions": stats.__doc__.split("Definitions", 1)[-1].strip(),
        "metrics": {}, "paired": {}, "success": {}, "delivery": {}, "worst": {},
        "faults": _faults(cols, controllers),
        # who flies on the estimate; None: a campaign.json before stop 30, or one that draws
        # estimator.enabled (runner.manifest)
        "on_estimate": (None if campaign.get("flown_on") is None else
                        [c for c in controllers if campaign["flown_on"].get(c) == "estimate"]),
    }
    # one set of resamples of the runs serves every controller and metric: the
    # bootstrap of a paired difference resamples pairs
    resamples = stats.Resamples(runs.size, _rng(campaign, "bootstrap"), n_resamples)
    for c in controllers:
        out["metrics"][c] = {m: stats.distribution(values[c][m], resamples) for m in names}
        if c != reference:
            out["paired"][c] = {m: stats.paired(values[c][m], values[reference][m], resamples)
                                for m in names if m not in NOT_RANKED}
        if DELIVERY_ERROR in cols and np.any(np.isfinite(cols[DELIVERY_ERROR].astype(np.float64))):
            # every run counts: one that failed before its release did not deliver
            out["success"][c] = stats.success(_delivered(cols, c, runs))
            # the delivery error's size |z - z_target|, the quantity the paired rows rank
            out["delivery"][c] = stats.distribution(np.abs(values[c][DELIVERY_ERROR]), resamples)
    return out


def _faults(cols: dict, controllers: list[str]) -> dict:
    """{controller: {fault kind: runs}} of the controllers with a faulted run."""
    if "fault" not in cols:
        return {}
    out: dict = {}
    for c, fault in zip(cols["controller"].astype(str), cols["fault"].astype(str)):
        if fault and c in controllers:
            kinds = out.setdefault(c, {})
            kind = label_of(fault)
            kinds[kind] = kinds.get(kind, 0) + 1
    return {c: out[c] for c in controllers if c in out}


def _delivered(cols: dict, controller: str, runs: np.ndarray) -> np.ndarray:
    sel = cols["controller"].astype(str) == controller
    by_run = dict(zip(cols["run"][sel].tolist(), cols["delivered"][sel].astype(bool).tolist()))
    return np.array([by_run.get(int(r), False) for r in runs], dtype=bool)


# --- worst runs ----------------------------------------------------------------------

def worst_runs(cols: dict, campaign: dict, out: Path, n: int = N_WORST) -> dict:
    """The n worst runs of each controller by |rank metric|, written as scenario
    files under out/worst/<controller>/ with the command that replays each."""
    from .parameters import scenario_with  # noqa: PLC0415

    import tomllib  # noqa: PLC0415
    import tomli_w  # noqa: PLC0415

    metric = rank_metric(cols)
    base = tomllib.loads(campaign["base_text"])
    params = [k for k in cols if k.startswith("param.")]
    result = {}
    for c in dict.fromkeys(cols["controller"].astype(str)):
        sel = np.flatnonzero(cols["controller"].astype(str) == c)
        score = np.abs(cols[metric][sel].astype(np.float64))
        score = np.where(np.isfinite(score), score, np.inf)  # a failed run is worst
        picked = sel[np.argsort(-score, kind="stable")[:n]]
        entries = []
        for row in picked:
            run = int(cols["run"][row])
            drawn = {p[len("param."):]: _python(cols[p][row]) for p in params}
            doc = scenario_with(base, drawn)
            doc.setdefault("simulation", {})["seed"] = int(cols["seed"][row])
            path = Path(out) / "worst" / c / f"run{run:06d}.toml"
            write_atomic(path, tomli_w.dumps(doc).encode())
            entries.append({
                "run": run, "metric": metric, "value": _python(cols[metric][row]),
                "fault": str(cols["fault"][row]) if "fault" in cols else "",
                "scenario": str(path.relative_to(out)),
                "command": f"osampc run {shlex.quote(str(path))} --controller {shlex.quote(c)}",
            })
        result[c] = entries
    return result


def _python(x):
    if isinstance(x, np.generic):
        x = x.item()
    return x


# --- figures -------------------------------------------------------------------------

def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return base64.b64encode(buf.getvalue()).decode()


def figures(cols: dict, controllers: list[str]) -> list[dict]:
    """ECDF and violin plot of each plotted metric, as embedded PNGs."""
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    runs = np.unique(cols["run"])
    out = []
    for m in PLOTTED:
        if m not in cols:
            continue
        data = [np.abs(_per_controller(cols, c, m, runs)) if m == DELIVERY_ERROR else
                _per_controller(cols, c, m, runs) for c in controllers]
        data = [d[np.isfinite(d)] for d in data]
        if not any(d.size for d in data):
            continue
        label = _metric_label(m, absolute=m == DELIVERY_ERROR)
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
        for c, d in zip(controllers, data):
            if d.size:
                xs = np.sort(d)
                a1.step(xs, np.arange(1, xs.size + 1) / xs.size, where="post", label=c)
        a1.set_xlabel(label)
        a1.set_ylabel("fraction of runs ≤ x")
        a1.set_title(f"ECDF of {label}")
        a1.grid(alpha=0.3)
        a1.legend(fontsize=8)
        shown = [(c, d) for c, d in zip(controllers, data) if d.size]
        a2.violinplot([d for _, d in shown], showmedians=True)
        a2.set_xticks(range(1, len(shown) + 1), [c for c, _ in shown], rotation=30, ha="right")
        a2.set_ylabel(label)
        a2.set_title(f"{label} per controller")
        a2.grid(alpha=0.3, axis="y")
        out.append({"metric": m, "title": label, "png": _png(fig)})
        plt.close(fig)
    return out


# --- writing -------------------------------------------------------------------------

def _json_safe(obj):
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_report(out: Path, n_resamples: int = stats.N_RESAMPLES) -> Path:
    """Rebuilds summary.json, worst/ and report.html of the campaign directory out."""
    from jinja2 import Environment, PackageLoader, select_autoescape  # noqa: PLC0415

    out = Path(out)
    cols = load_dataset(out)
    campaign = load_campaign(out)
    summary = summarize(cols, campaign, n_resamples)
    summary["worst"] = worst_runs(cols, campaign, out)
    write_atomic(out / "summary.json", json.dumps(_json_safe(summary), indent=2).encode())
    env = Environment(loader=PackageLoader("osampc", "templates"), autoescape=select_autoescape(["html"]))
    env.filters["num"] = _num
    html = env.get_template("campaign_report.html.j2").render(
        s=summary, figures=figures(cols, summary["controllers"]), metric_label=_metric_label)
    write_atomic(out / "report.html", html.encode())
    return out / "report.html"


def _metric_label(name: str, absolute: bool = False) -> str:
    """"drop_dev [m]" of "metric.drop_dev": the name C gives the metric and its unit
    (run_metrics.c's table); "|release_error| [m]" with absolute."""
    bare = name.removeprefix("metric.")
    unit = nat.RUN_METRIC_UNITS.get(bare, "")
    shown = f"|{bare}|" if absolute else bare
    return f"{shown} [{unit}]" if unit else shown


def _num(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
        return str(x)
    return f"{x:.{digits}g}"
