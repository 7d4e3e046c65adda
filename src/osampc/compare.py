"""`osampc compare`: every controller on every scenario, one table (issue 5).

  osampc compare --scenarios scenarios/bench/*.toml --controllers all [--out DIR] [--jobs N]
  python -m osampc.compare --write-doc [--results DIR] [--doc docs/benchmarks.md]

Each (scenario, controller) run uses the scenario's seed, so every controller
sees the same noise sequence. Writes DIR/table.csv and DIR/table.md (metrics
per controller and scenario), DIR/<scenario>.png (overlay plots) and
DIR/runs/<scenario>__<controller>.npz (the arrays each number comes from).
A controller that fails a scenario (exception, non-finite state, or a
position error above DIVERGED_M) is recorded as such and the rest goes on.

Every run is a run of the C simulator with its controller interface
(simulate.simulate(sc, controller=...), docs/controller-interface.md): OSA and
the C baselines (pid, se3, lqr) in the C loop, the Python controller (NMPC)
through the ctypes callback (_CallbackAdapter), with this interface (duck-typed):

    reset(sc: Scenario) -> None
    update(t, meas, setpoint, dt) -> (U[4], ref[6], extra)

meas = (x, y, z, vx, vy, vz, phi, theta, psi, phi_dot, theta_dot, psi_dot) with
noise; setpoint = (x, y, z, yaw) of the scenario at t; ref = the filtered
reference the controller tracks (x, y, z) and the attitude references it used
(phi, theta, psi), for the log; extra = {"U_free", "e_z0", "status"} for the
log (each optional). U is applied as returned (the controller clamps it to its
own box).

Metrics (all against the same reference: the scenario's setpoints through the
filters of SPEC §2d, [controller.reference], computed here for every controller):
  rmse_x/y/z [m], rmse_psi [rad]        metrics.rmse of state - reference
  iae_z [m s], iae_xy [m s]             bench_metrics.iae of e_z and of |(e_x, e_y)|
  drop_dev [m]                          max |z - z_ref| from the release to RECOVERY_WINDOW s later
                                        (or the next setpoint change)
  recovery_s [s]                        bench_metrics.recovery_time of z to the setpoint, band 2 %
                                        of the setpoint altitude, same window; "—" = not recovered
  delivered_err [m]                     z - z_setpoint at the release (metrics.summarize's)
  effort_U1, effort_U234 [N^2 s]        metrics.effort: integral of U1^2, and of U2^2 + U3^2 + U4^2
  at_bound [%]                          ticks with some U_i at its box bound
  rotor_viol [%]                        ticks whose U needs omega outside [omega_min, omega_max]
  t_med_us, t_max_us [us]               controller compute time per tick, measured in the run
"""

from __future__ import annotations

import argparse
import csv
import glob
import math
import os
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import bench_metrics as bm
from . import metrics as mt
from .reference_filters import References

CONTROLLERS = ("osa", "osa-integral", "osa-rotor", "pid", "se3", "se3-integral", "lqr", "nmpc")
OSA_FAMILY = ("osa", "osa-integral", "osa-rotor")
DIVERGED_M = 20.0          # a position error above this is a failed run
RECOVERY_WINDOW = 10.0     # s after a release
DELIVERED_M = 0.05         # |z - setpoint| at the release for "delivered" (as the scenarios')
DOC_PATH = Path("docs/benchmarks.md")

COLUMNS = (
    ("scenario", "scenario", ""), ("controller", "controller", ""), ("status", "status", ""),
    ("rmse_x", "RMSE x", "m"), ("rmse_y", "RMSE y", "m"), ("rmse_z", "RMSE z", "m"),
    ("rmse_psi", "RMSE ψ", "rad"), ("iae_xy", "IAE xy", "m s"), ("iae_z", "IAE z", "m s"),
    ("drop_dev", "max dev after drop", "m"), ("recovery_s", "recovery 2 %", "s"),
    ("delivered_err", "delivered z err", "m"), ("effort_U1", "∫U1²", "N² s"),
    ("effort_U234", "∫U2²+U3²+U4²", "N² s"), ("at_bound", "at bounds", "%"),
    ("rotor_viol", "rotor-limit viol.", "%"), ("t_med_us", "compute median", "µs"),
    ("t_max_us", "compute max", "µs"),
)


# --- controllers ------------------------------------------------------------------

def osa_scenario(sc, integral: bool, rotor: bool = False):
    """The scenario with OSA's law 2a (integral = False) or 2b, box or rotor constraints."""
    alt = sc.controller.altitude.model_copy(update={"integral": integral})
    upd = {"altitude": alt}
    if rotor:
        upd["constraints"] = "rotor"
    return sc.model_copy(update={"controller": sc.controller.model_copy(update=upd)})


def python_controller(name: str):
    """A Python controller (the interface of the module docstring)."""
    if name == "nmpc":
        from .baselines.nmpc import NmpcController  # noqa: PLC0415
        return NmpcController()
    raise NotAvailable(f"no controller {name!r}; known: {', '.join(CONTROLLERS)}")


class NotAvailable(RuntimeError):
    pass


def _sim_controller(name: str, sc):
    """A simulate.Controller for the C loop (OSA variants are handled by _run_sim)."""
    from . import simulate  # noqa: PLC0415
    if name == "pid":
        from .baselines.pid import PidControl  # noqa: PLC0415
        return PidControl()
    if name == "se3":
        from .baselines.se3 import Se3Control  # noqa: PLC0415
        return Se3Control()
    if name == "se3-integral":
        from .baselines.se3 import Se3Control  # noqa: PLC0415
        return Se3Control("se3_integral")
    if name == "lqr":
        from .baselines.lqr_c import LqrControl  # noqa: PLC0415
        return LqrControl()
    return _CallbackAdapter(python_controller(name), sc, simulate.PythonController)


def _CallbackAdapter(ctl, sc, base):
    """Wraps a Python controller (module docstring) as a simulate.PythonController."""

    class Adapter(base):
        name = getattr(ctl, "name", "python")

        def reset(self, sim):
            ctl.reset(sc)
            self.k = 0

        def update(self, vehicle, m, sp, dt, out):
            meas = np.array([*m.pos, *m.vel, *m.euler, *m.euler_rate], dtype=np.float64)
            spv = (sp.pos[0], sp.pos[1], sp.pos[2], sp.yaw)
            U, ref, extra = ctl.update(self.k * dt, meas, spv, dt)
            self.k += 1
            for i in range(4):
                out.U[i] = float(U[i])
                out.U_free[i] = float(extra.get("U_free", U)[i])
            for i in range(3):
                out.ref_pos[i] = float(ref[i])
                out.ref_euler[i] = float(ref[3 + i])
            out.e_z0 = float(extra.get("e_z0", 0.0))
            return int(extra.get("status", 0))

    return Adapter()


# --- one run ----------------------------------------------------------------------

@dataclass
class Run:
    scenario: str
    controller: str
    status: str
    metrics: dict
    arrays: dict | None
    wall_s: float


def reference(sc, t: np.ndarray) -> np.ndarray:
    """(n, 4): x, y, z, yaw references of the scenario (SPEC §2d filters), one per tick."""
    refs = References(sc)
    sp_t = np.array([p.t for p in sc.setpoints])
    sp_v = np.array([[p.x, p.y, p.z, p.yaw] for p in sc.setpoints])
    out = np.empty((t.size, 4))
    dt = sc.simulation.dt_control
    for k, tk in enumerate(t):
        sp = sp_v[max(0, int(np.searchsorted(sp_t, tk + 1e-12, side="right")) - 1)]
        out[k] = [f.value for f in refs.f]
        refs.step(sp, dt)
    return out


def compute_metrics(sc, cols: dict, compute_s: np.ndarray | None) -> dict:
    t = cols["t"]
    dt = sc.simulation.dt_control
    ref = reference(sc, t)
    e = {a: cols[a] - ref[:, k] for k, a in enumerate(("x", "y", "z"))}
    e["psi"] = np.angle(np.exp(1j * (cols["psi"] - ref[:, 3])))
    m = {f"rmse_{a}": mt.rmse(e[a]) for a in ("x", "y", "z", "psi")}
    m["iae_z"] = bm.iae(e["z"], dt)
    m["iae_xy"] = bm.iae(np.hypot(e["x"], e["y"]), dt)
    m["drop_dev"] = m["recovery_s"] = m["delivered_err"] = None
    rt = sc.payload.release_time
    if sc.payload_weight > 0 and rt is not None and rt <= t[-1] + 1e-9:
        changes = [s.t for s in sc.setpoints if s.t > rt + 1e-9]
        t1 = min([rt + RECOVERY_WINDOW] + changes)
        target = sc.setpoint_at(rt).z
        m["drop_dev"] = bm.max_deviation_after(t, e["z"], rt, t1)
        m["recovery_s"] = bm.recovery_time(t, cols["z"], target, rt, t1, 0.02 * abs(target))
        k = min(int(np.searchsorted(t, rt - 1e-9)), t.size - 1)
        m["delivered_err"] = float(cols["z"][k] - target)
    U = np.stack([cols[f"U{i}"] for i in range(1, 5)], axis=1)
    m["effort_U1"] = mt.effort(U[:, 0], dt)
    m["effort_U234"] = mt.effort(U[:, 1:], dt)
    m["at_bound"] = 100.0 * bm.fraction_any_at_bound(U, sc.controller.U_min, sc.controller.U_max)
    from .params import osa_sim_vehicle  # noqa: PLC0415
    m["rotor_viol"] = 100.0 * bm.rotor_violations(U, osa_sim_vehicle(sc))
    if compute_s is not None and compute_s.size:
        m["t_med_us"] = float(np.median(compute_s) * 1e6)
        m["t_max_us"] = float(np.max(compute_s) * 1e6)
    else:
        m["t_med_us"] = m["t_max_us"] = None
    return m


PLOT_COLUMNS = ("t", "x", "y", "z", "phi", "theta", "psi", "U1", "U2", "U3", "U4")


def run_one(path: str, controller: str, seed: int | None = None) -> Run:
    """One controller on one scenario file; never raises (a failure is a Run's status)."""
    from .scenario import load_scenario  # noqa: PLC0415
    start = time.perf_counter()
    try:
        sc = load_scenario(path)
    except Exception as exc:  # noqa: BLE001
        msg = f"failed: {type(exc).__name__}: {exc}".splitlines()[0][:200]
        return Run(Path(path).stem, controller, msg, {}, None, time.perf_counter() - start)
    return run_scenario(sc, controller, seed, name=Path(path).stem)


def run_scenario(sc, controller: str, seed: int | None = None, name: str | None = None) -> Run:
    """One controller on one Scenario: metrics, status and the arrays (PLOT_COLUMNS)."""
    start = time.perf_counter()
    name = name or sc.name or "scenario"
    try:
        cols, compute_s = _run_sim(sc, controller, seed)
        arrays = {k: np.asarray(cols[k]) for k in PLOT_COLUMNS}
        arrays["compute_s"] = np.asarray(compute_s if compute_s is not None else [])
        finite = all(np.all(np.isfinite(arrays[k])) for k in PLOT_COLUMNS)
        metrics = compute_metrics(sc, cols, compute_s) if finite else {}
        status = "ok"
        if not finite:
            status = "failed: non-finite state"
        else:
            ref = reference(sc, arrays["t"])
            err = np.max(np.hypot(np.hypot(arrays["x"] - ref[:, 0], arrays["y"] - ref[:, 1]),
                                  arrays["z"] - ref[:, 2]))
            if err > DIVERGED_M:
                status = f"failed: diverged (position error {err:.3g} m)"
        return Run(name, controller, status, metrics, arrays, time.perf_counter() - start)
    except NotAvailable as exc:
        return Run(name, controller, f"n/a: {exc}", {}, None, time.perf_counter() - start)
    except Exception as exc:  # noqa: BLE001 - a failing controller must not stop the table
        msg = f"failed: {type(exc).__name__}: {exc}".splitlines()[0][:200]
        if os.environ.get("OSAMPC_COMPARE_TRACEBACK"):
            traceback.print_exc()
        return Run(name, controller, msg, {}, None, time.perf_counter() - start)


def _run_sim(sc, controller: str, seed):
    from . import simulate  # noqa: PLC0415
    if controller in OSA_FAMILY:
        sc2 = osa_scenario(sc, controller != "osa", rotor=controller == "osa-rotor")
        res = simulate.simulate(sc2, 1, seed, controller=simulate.OsaControl(via_fn=True))
    else:
        res = simulate.simulate(sc, 1, seed, controller=_sim_controller(controller, sc))
    cols = res.columns(0)
    compute = getattr(res, "control_ns", None)
    compute_s = None if compute is None else np.asarray(compute).reshape(-1)[::1] * 1e-9
    return cols, compute_s


# --- table, plots -----------------------------------------------------------------

def _cell(v, key) -> str:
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


def rows_of(runs: list[Run]) -> list[dict]:
    rows = []
    for r in runs:
        row = {"scenario": r.scenario, "controller": r.controller, "status": r.status}
        for key, _, _ in COLUMNS[3:]:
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
                if k in ("scenario", "controller", "status"):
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
            cells = [r["controller"], r["status"]] + [_cell(r[k], k) for k, _, _ in COLUMNS[3:]]
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def plot_scenario(name: str, runs: list[Run], sc, path: Path) -> None:
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    ref = None
    for r in runs:
        if r.arrays is None:
            continue
        a = r.arrays
        if ref is None:
            ref = reference(sc, a["t"])
            for ax, k in zip(axes[:3], range(3)):
                ax.plot(a["t"], ref[:, k], "k--", lw=1, label="reference")
        for ax, key in zip(axes, ("x", "y", "z", "U1")):
            ax.plot(a["t"], a[key], lw=1, label=r.controller)
    for ax, lab in zip(axes, ("x [m]", "y [m]", "z [m]", "U1 thrust [N]")):
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[3].axhline(sc.controller.U_max[0], color="gray", lw=0.8, ls=":")
    axes[-1].set_xlabel("time t [s]")
    axes[0].legend(loc="best", fontsize=7, ncol=4)
    axes[0].set_title(f"{name}: {sc.description or ''}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# --- the command --------------------------------------------------------------------

def _job(args):
    path, ctl, seed = args
    return run_one(path, ctl, seed)


def compare(scenarios: list[str], controllers: list[str], out: Path,
            jobs: int | None = None, seed: int | None = None, console=None,
            plots: bool = True) -> list[Run]:
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,  # noqa: PLC0415
                               TimeElapsedColumn)
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    # NMPC first: the longest jobs start first and the pool ends together
    tasks = [(s, c, seed) for c in sorted(controllers, key=lambda c: c != "nmpc")
             for s in scenarios]
    jobs = jobs or min(len(tasks), os.cpu_count() or 1)
    runs: list[Run] = []
    with Progress(TextColumn("[bold]compare[/bold] {task.description}"), BarColumn(),
                  MofNCompleteColumn(), TimeElapsedColumn(), console=console,
                  transient=False) as prog:
        task = prog.add_task("runs", total=len(tasks))
        if jobs > 1:
            import multiprocessing as mp  # noqa: PLC0415
            with mp.get_context("fork").Pool(jobs) as pool:
                for r in pool.imap_unordered(_job, tasks):
                    runs.append(r)
                    prog.update(task, advance=1, description=f"{r.scenario} / {r.controller}: "
                                f"{r.status.split(':')[0]}")
        else:
            for t in tasks:
                r = _job(t)
                runs.append(r)
                prog.update(task, advance=1, description=f"{r.scenario} / {r.controller}: "
                            f"{r.status.split(':')[0]}")
    order = {c: k for k, c in enumerate(controllers)}
    sorder = {Path(s).stem: k for k, s in enumerate(scenarios)}
    runs.sort(key=lambda r: (sorder.get(r.scenario, 0), order.get(r.controller, 0)))
    for r in runs:
        if r.arrays is not None:
            np.savez_compressed(out / "runs" / f"{r.scenario}__{r.controller}.npz", **r.arrays)
    rows = rows_of(runs)
    import json  # noqa: PLC0415
    import platform  # noqa: PLC0415
    meta = {"scenarios": scenarios, "controllers": controllers, "jobs": jobs,
            "cpu_count": os.cpu_count(),
            "machine": platform.machine(), "python": platform.python_version(),
            "run_wall_s": {f"{r.scenario}/{r.controller}": round(r.wall_s, 3) for r in runs},
            "date_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())}
    (out / "meta.json").write_text(json.dumps(meta, indent=1) + "\n", encoding="utf-8")
    write_csv(rows, out / "table.csv")
    (out / "table.md").write_text(markdown_table(rows), encoding="utf-8")
    if plots:
        from .scenario import load_scenario  # noqa: PLC0415
        for s in scenarios:
            name = Path(s).stem
            try:
                sc = load_scenario(s)
            except Exception:  # noqa: BLE001
                continue
            plot_scenario(name, [r for r in runs if r.scenario == name], sc, out / f"{name}.png")
    return runs


def _expand(patterns: list[str]) -> list[str]:
    paths = []
    for p in patterns:
        hits = sorted(glob.glob(p))
        paths += hits if hits else [p]
    return list(dict.fromkeys(paths))


def cmd_compare(args, console=None) -> int:
    from rich.console import Console  # noqa: PLC0415
    console = console or Console(highlight=False, soft_wrap=True)
    ctls = list(CONTROLLERS) if args.controllers in (["all"], "all") else []
    if not ctls:
        for c in args.controllers:
            ctls += [x for x in c.split(",") if x]
    unknown = [c for c in ctls if c not in CONTROLLERS]
    if unknown:
        console.print(f"[bold red]error[/bold red]: unknown controller(s) {unknown}; "
                      f"known: {', '.join(CONTROLLERS)}, all")
        return 2
    scen = _expand(args.scenarios)
    start = time.perf_counter()
    runs = compare(scen, ctls, Path(args.out), args.jobs, args.seed, console)
    wall = time.perf_counter() - start
    bad = [r for r in runs if r.status != "ok"]
    console.print(f"{len(runs)} runs in {wall:.1f} s ({len(bad)} not ok); "
                  f"{args.out}/table.md, table.csv, *.png")
    for r in bad:
        console.print(f"  {r.scenario} / {r.controller}: {r.status}")
    return 0


def add_commands(subparsers) -> None:
    """Adds `compare` to osampc's subcommands (cli.build_parser)."""
    p = subparsers.add_parser("compare", help="run controllers on scenarios, write a metrics "
                              "table (Markdown, CSV) and overlay plots")
    p.add_argument("--scenarios", nargs="+", required=True, metavar="TOML",
                   help="scenario files (globs allowed)")
    p.add_argument("--controllers", nargs="+", default=["all"],
                   help=f"any of {', '.join(CONTROLLERS)} (space or comma separated), or all")
    p.add_argument("--out", default="results/bench", metavar="DIR")
    p.add_argument("--jobs", type=int, default=None, help="parallel runs (default: cores)")
    p.add_argument("--seed", type=int, default=None, help="noise seed (default: each scenario's)")
    p.set_defaults(func=cmd_compare)


# --- docs/benchmarks.md -------------------------------------------------------------

def write_doc(results: Path, doc: Path) -> None:
    rows = read_csv(Path(results) / "table.csv")
    doc.write_text(render_doc(rows, Path(results)), encoding="utf-8")


# headline metrics of the verdicts: (key, words, lower is better)
VERDICT_METRICS = (
    ("rmse_z", "altitude RMSE"), ("rmse_xy", "position RMSE (x, y)"),
    ("drop_dev", "deviation after the drop"), ("recovery_s", "recovery after the drop"),
    ("delivered_err", "altitude error at delivery"), ("rotor_viol", "rotor-limit violations"),
    ("t_med_us", "median compute time"),
)


def _metric(row, key):
    if key == "rmse_xy":
        if row["rmse_x"] is None or row["rmse_y"] is None:
            return None
        return math.hypot(row["rmse_x"], row["rmse_y"])
    v = row[key]
    return None if v is None else abs(v)


def verdicts(rows: list[dict]) -> list[str]:
    """Per scenario and headline metric: the best OSA variant against the best baseline."""
    lines = []
    for s in dict.fromkeys(r["scenario"] for r in rows):
        ok = [r for r in rows if r["scenario"] == s and r["status"] == "ok"]
        osa = [r for r in ok if r["controller"] in OSA_FAMILY]
        base = [r for r in ok if r["controller"] not in OSA_FAMILY]
        if not osa or not base:
            continue
        parts = []
        for key, words in VERDICT_METRICS:
            def usable(r):
                if _metric(r, key) is None:
                    return False
                # the drop's deviation and recovery count only for a controller that delivered
                return key not in ("drop_dev", "recovery_s") or abs(r["delivered_err"]) <= DELIVERED_M
            o = [(_metric(r, key), r["controller"]) for r in osa if usable(r)]
            b = [(_metric(r, key), r["controller"]) for r in base if usable(r)]
            if not o or not b:
                continue
            (ov, oc), (bv, bc) = min(o), min(b)
            if max(ov, bv) < 1e-6 or abs(ov - bv) <= 0.05 * max(ov, bv):
                parts.append(f"{words}: a tie ({oc} {ov:.3g}, {bc} {bv:.3g})")
            elif ov < bv:
                parts.append(f"{words}: **OSA wins** ({oc} {ov:.3g} vs {bc} {bv:.3g})")
            else:
                parts.append(f"{words}: **OSA loses** ({oc} {ov:.3g} vs {bc} {bv:.3g})")
        lines.append(f"- **{s}**: " + "; ".join(parts) + ".")
    return lines


def _scenario_lines(results: Path) -> list[str]:
    import json  # noqa: PLC0415
    from .scenario import load_scenario  # noqa: PLC0415
    meta_path = results / "meta.json"
    if not meta_path.exists():
        return []
    meta = json.loads(meta_path.read_text(encoding="utf-8"))
    out = []
    for p in meta["scenarios"]:
        try:
            sc = load_scenario(p)
            out.append(f"| `{p}` | {sc.description or ''} | {sc.simulation.duration:g} s |")
        except Exception:  # noqa: BLE001
            out.append(f"| `{p}` | (not loadable) | |")
    return out


def render_doc(rows: list[dict], results: Path) -> str:
    import json  # noqa: PLC0415
    meta = {}
    if (results / "meta.json").exists():
        meta = json.loads((results / "meta.json").read_text(encoding="utf-8"))
    total = sum(meta.get("run_wall_s", {}).values())
    n_bad = sum(1 for r in rows if r["status"] != "ok")
    L = [
        "# Benchmarks: OSA against baseline controllers (issue 5)",
        "",
        "<!-- generated by `python -m osampc.compare --write-doc` from "
        f"{results}/table.csv; do not edit by hand -->",
        "",
        "Regenerate (fresh clone included): `make bench-table`, i.e.",
        "",
        "    osampc compare --scenarios scenarios/bench/*.toml --controllers all --out results/bench",
        "    python -m osampc.compare --write-doc --results results/bench",
        "",
        f"Last run: {meta.get('date_utc', '?')} UTC, {len(rows)} runs "
        f"({n_bad} not ok) in the C simulator, "
        f"{meta.get('jobs', '?')} parallel jobs on {meta.get('cpu_count', '?')} cores; "
        f"sum of the runs' wall times {total:.0f} s. Plots: `{results}/<scenario>.png`; "
        f"the arrays behind every number: `{results}/runs/<scenario>__<controller>.npz`.",
        "",
        "## What runs",
        "",
        "Every controller flies every scenario in the same simulator (plant \"paper\", SPEC §1a, "
        "RK4 with zero-order hold at 100 Hz), with the scenario's seed, so all see the same "
        "measurement noise and the same turbulence. None knows the payload or the wind.",
        "",
        "| controller | what | tuning |",
        "|---|---|---|",
        "| osa | OSA closed form, law 2a (no integral), box constraints | paper gains, SPEC §3 |",
        "| osa-integral | OSA law 2b (altitude integral, anti-windup), box constraints | paper gains |",
        "| osa-rotor | law 2b with the exact rotor-space QP (0 ≤ ω² ≤ ω_max²) | paper gains |",
        "| pid | cascaded PID with anti-windup (C, in the C loop) | `baselines/gains/pid.toml` |",
        "| se3 | geometric SE(3), Lee et al. 2010 (C) | `baselines/gains/se3.toml` |",
        "| se3-integral | SE(3) with an altitude integral (C) | `baselines/gains/se3.toml` |",
        "| lqr | LQR with altitude integral on the hover linearisation (C) | "
        "`baselines/gains/lqr.toml`, procedure in `src/osampc/baselines/lqr.py` |",
        "| nmpc | CasADi multiple shooting, N = 20 × 0.05 s, RK4, IPOPT warm-started, rotor "
        "limits as constraints, disturbance observer on altitude (Python callback) | "
        "LQR weights, `src/osampc/baselines/nmpc.py` |",
        "",
        "All baselines are tuned to OSA's bandwidths (closed-loop poles −(1 ± j)/h: attitude "
        "h = 0.1, altitude h = 0.5, position h = 1) and use the same reference filters "
        "(SPEC §2d). Every metric is computed against the same reference: the scenario's "
        "setpoints through those filters.",
        "",
        "| scenario | what | length |",
        "|---|---|---|",
        *_scenario_lines(results),
        "",
        "## Metrics",
        "",
        "RMSE per axis of state − reference; IAE = ∫|e| dt (xy: of the horizontal distance); "
        "max dev after drop = max |z − z_ref| in the 10 s after the release; recovery 2 % = time "
        "from the release until z stays within 2 % of the setpoint altitude (— = never within "
        "that window); delivered z err = z − setpoint at the release; ∫U² of the held command; "
        "at bounds = ticks with some U_i on its box bound; rotor-limit viol. = ticks whose "
        "command needs some rotor speed outside [ω_min, ω_max] of the true vehicle (the paper "
        "plant applies it anyway, a real one could not); compute = wall time of the controller "
        "call per tick, measured in the run (C controllers: in the C loop; the Python "
        "NMPC: through the ctypes callback, so ~20 µs of it is the call itself; the "
        "maxima include scheduler hiccups of a shared 2-core machine).",
        "",
        "## Where OSA wins and where it loses",
        "",
        "Generated from the table: per scenario, the best OSA variant against the best "
        "baseline on each headline metric (within 5 % = a tie; the deviation and recovery "
        "after a drop only among the controllers that delivered within 5 cm).",
        "",
        *verdicts(rows),
        "",
        "In plain words (this machine, these seeds; the numbers are in the table):",
        "",
        "- **Integral action decides the delivery.** OSA's law 2a (`osa`) and the published "
        "SE(3) law have none: with the unknown 6 N payload they hover about a metre too low and "
        "deliver there (paper Fig. 2). Everything with an integral or a disturbance estimate "
        "delivers within 2 cm of the setpoint in the drop cases.",
        "- **Against the classic cascades, OSA with integral action wins on altitude.** In the "
        "payload drop, the mass ±30 % cases and the thrust-saturating take-off, osa-integral has "
        "a third to under half of PID's and SE(3)-with-integral's altitude RMSE, about half to "
        "two thirds of their deviation after the drop, and recovers to the 2 % band two to four "
        "times faster. PID is "
        "better on horizontal position in the wind of the mission and on altitude under 3× noise.",
        "- **Against an LQR tuned to the same poles, OSA loses, narrowly.** The LQR with an "
        "altitude integral is 10–25 % better on altitude RMSE and about 15 % better on the "
        "deviation after the drop in nearly every scenario, and recovers faster in most: its altitude poles (a Butterworth "
        "pattern, see lqr.py) are better damped than law 2b's (a pair at ζ ≈ 0.36). OSA's "
        "one-step prediction buys nothing over a linear state feedback on this plant.",
        "- **Rotor limits.** The box-constrained controllers (osa, osa-integral, pid, se3, lqr) "
        "command rotor speeds the rotors do not have in most ticks of the noisy cases: the "
        "paper's U box (|U4| ≤ 0.15 N m together with U2, U3) is wider than what four rotors "
        "can give at hover, and the paper plant applies the command anyway. Only osa-rotor and "
        "nmpc never do; osa-rotor pays with altitude error in the noisy mission, and the NMPC, "
        "whose altitude weight had to be raised to keep it off the ground there, pays with "
        "position error and a tilt transient after each drop.",
        "- **Cost.** OSA is a closed form: a few tenths of a microsecond per tick in C, as PID, "
        "SE(3) and the LQR (PID is a little cheaper; the LQR, one 4 × 13 matrix-vector product "
        "and one sin/cos pair, is the cheapest at ~0.1 µs, about half of OSA's; osa-rotor's "
        "exact QP about doubles OSA's time). The NMPC needs 3–20 ms per "
        "solve (median), 10⁴ times OSA, and its worst ticks exceed the 10 ms period: it could "
        "not run at 100 Hz on a flight controller.",
        "",
        "## The table",
        "",
        markdown_table(rows),
    ]
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m osampc.compare")
    sub = ap.add_subparsers(dest="command")
    add_commands(sub)
    ap.add_argument("--write-doc", action="store_true",
                    help="regenerate docs/benchmarks.md from DIR/table.csv")
    ap.add_argument("--results", default="results/bench", metavar="DIR")
    ap.add_argument("--doc", default=str(DOC_PATH))
    args = ap.parse_args(argv)
    if args.write_doc:
        write_doc(Path(args.results), Path(args.doc))
        print(f"wrote {args.doc}")
        return 0
    if getattr(args, "func", None):
        return args.func(args)
    ap.print_help()
    return 2


if __name__ == "__main__":
    sys.exit(main())
