"""Chunks: which runs share a C call, and one chunk's runs flown by every controller.

All vehicles of one C call share the simulator config and the controller
parameters. A drawn path that lives there (noise sigma, gust time, turbulence
sigma, setpoints, controller gains: parameters.is_per_vehicle is False) forces
one group of runs per distinct drawn value; the paths of the true vehicle, the
payload and the wind scale differ freely between the vehicles of a call. Groups
are split into chunks of at most `chunk` runs. A run's row does not depend on
its chunk (draws.py, Simulator.seed_vehicle), so any chunk size gives the same
dataset.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from .. import _native as nat
from ..compare.metrics import RECOVERY_WINDOW
from ..faults import error_fault, flight_fault
from ..params import osa_sim_vehicle
from ..simulate import Simulator
from .controllers import controller_for
from .draws import Draw, draw, scenario_of
from .parameters import is_per_vehicle
from .spec import Campaign

# Rotor-limit violations: rotor_excess above this fraction of the true omega_max
# (bench_metrics.rotor_violations' 1e-6 relative tolerance, today's compare.py).
ROTOR_TOLERANCE = 1e-6
# 2 % band of the setpoint altitude for the recovery after a drop (compare.compute_metrics).
RECOVERY_BAND = 0.02
# Airborne once above this [m]: ground contact after take-off ignores the hops of a noisy lift-off.
TAKEOFF_HEIGHT = 0.1
METRICS = nat.RUN_METRICS
_INDEX = {name: k for k, name in enumerate(METRICS)}


def _shared_key(campaign: Campaign, d) -> tuple:
    """The drawn values a C call must share (config and controller paths)."""
    return tuple(d.params[p.path] for p in campaign.spec.parameter if not is_per_vehicle(p.path))


def plan_chunks(campaign: Campaign) -> list[list[Draw]]:
    """The draws of each chunk, in a fixed order (validates every drawn scenario). The
    workers get the draws, not run numbers: a draw costs 140 us to redo (the campaign's
    machinery, bench/bench_campaign.py)."""
    groups: dict[tuple, list[Draw]] = {}
    for run in range(campaign.draws):
        d = draw(campaign, run)
        scenario_of(campaign, d)
        groups.setdefault(_shared_key(campaign, d), []).append(d)
    size = campaign.spec.chunk
    return [runs[k:k + size] for runs in groups.values() for k in range(0, len(runs), size)]


def schema(campaign: Campaign) -> pa.Schema:
    fields = [pa.field("run", pa.int64()), pa.field("controller", pa.string()),
              pa.field("seed", pa.uint64())]
    fields += [pa.field(f"param.{p.path}", pa.float64()) for p in campaign.spec.parameter]
    fields += [pa.field(f"metric.{m}", pa.float64()) for m in METRICS]
    fields += [pa.field("delivered", pa.bool_()), pa.field("fault", pa.string())]
    return pa.schema(fields)


def _fault(values: np.ndarray, stopped: dict | None = None) -> str:
    """The text of the run's fault (faults.flight_fault) from its metrics; "" for none."""
    fault = flight_fault(non_finite=values[_INDEX["non_finite"]] != 0,
                         rolled_over_at=float(values[_INDEX["rolled_over_at"]]),
                         max_pos_err=float(values[_INDEX["max_pos_err"]]), stopped=stopped)
    return "" if fault is None else fault.text


def fly(controller: str, scenarios, seeds, rotor_tolerance: float = ROTOR_TOLERANCE,
        stopped: dict | None = None, vehicles=None) -> np.ndarray:
    """(n, len(METRICS)): each scenario's vehicle flown by controller in one C call, vehicle
    i with noise seed seeds[i]; the config and the controller are scenarios[0]'s. stopped,
    if given, receives {vehicle: fault} of the vehicles the simulator stopped. vehicles:
    the scenarios' osa_sim_vehicles, if already made (they do not depend on the controller)."""
    sc, ctl = controller_for(controller, scenarios[0])
    if vehicles is None:
        vehicles = [osa_sim_vehicle(s) for s in scenarios]
    # one thread: the campaign already runs one chunk per core (runner.py), and a run's
    # result does not depend on the thread count
    sim = Simulator(sc, len(scenarios), controller=ctl, vehicles=vehicles, threads=1)
    for i, seed in enumerate(seeds):
        sim.seed_vehicle(i, seed)
    settings = nat.new("osa_run_metrics_settings")
    settings.U_min = list(sc.controller.U_min)
    settings.U_max = list(sc.controller.U_max)
    settings.recovery_window = RECOVERY_WINDOW
    settings.recovery_band = RECOVERY_BAND
    settings.rotor_tolerance = rotor_tolerance
    settings.takeoff_height = TAKEOFF_HEIGHT
    sim.enable_run_metrics(settings)
    sim.run(sc.n_ticks, log=False)
    if stopped is not None:
        stopped.update({f["vehicle"]: f for f in sim.faults()})
    return sim.run_metrics()


def run_chunk(campaign: Campaign, draws: list[Draw],
              rotor_tolerance: float = ROTOR_TOLERANCE) -> pa.Table:
    """Rows (run, controller) of one chunk: every controller flies the same draws."""
    if len({_shared_key(campaign, d) for d in draws}) > 1:
        raise ValueError("runs of one chunk must share the drawn config and controller "
                         "fields (plan_chunks groups them)")
    runs = [d.run for d in draws]
    scenarios = [scenario_of(campaign, d) for d in draws]
    vehicles = [osa_sim_vehicle(s) for s in scenarios]
    seeds = [d.seed for d in draws]
    tolerance = np.array([s.payload.delivery_tolerance for s in scenarios])
    cols: dict[str, list] = {f.name: [] for f in schema(campaign)}
    for controller in campaign.spec.controllers:
        try:
            stopped: dict = {}
            values = fly(controller, scenarios, seeds, rotor_tolerance, stopped, vehicles)
            faults = [_fault(v, stopped.get(i)) for i, v in enumerate(values)]
        except Exception as exc:  # noqa: BLE001 - a failing controller is a fault, not a stop
            values = np.full((len(runs), len(METRICS)), np.nan)
            faults = [error_fault(exc).text] * len(runs)
        err = values[:, _INDEX["release_error"]]
        delivered = np.abs(err) <= tolerance          # NaN (no release) compares False
        cols["run"] += runs
        cols["controller"] += [controller] * len(runs)
        cols["seed"] += seeds
        for p in campaign.spec.parameter:
            cols[f"param.{p.path}"] += [d.params[p.path] for d in draws]
        for k, m in enumerate(METRICS):
            cols[f"metric.{m}"] += values[:, k].tolist()
        cols["delivered"] += delivered.tolist()
        cols["fault"] += faults
    return pa.table(cols, schema=schema(campaign))
