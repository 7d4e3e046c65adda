"""Running scenarios through the C simulator (sim.h): N vehicles, chunks of
controller ticks, numpy arrays out.

One log row per controller tick and vehicle, OSA_L_NCOLS columns (names in
_native.LOG_COLUMNS, from sim.h's OSA_L_* enum): the true state at the tick,
before that tick's command acts, plus references, command, rotor speeds,
payload, wind. The CSV writer
appends each chunk to the file and flushes it as it goes; simulate(stop=...)
ends a run early at a chunk boundary (osampc run on SIGINT/SIGTERM), so the
log always holds whole chunks.
"""

from __future__ import annotations

import os
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from . import _native as nat
from .errors import OsampcError
from .params import osa_estimator_params, osa_params, osa_sim_config, osa_sim_vehicle
from .scenario import Scenario

CHUNK_TICKS = 100  # 1 s at 100 Hz: the unit of work between CSV flushes
# simulate() keeps the whole log in memory; beyond this it refuses before running
# (a 40 s run of 10,000 vehicles would need 12 GiB). Simulator.run(k, log=False)
# steps any number of vehicles without a log.
LOG_BYTES_LIMIT = 4 * 2**30

# How the C loop computes (sim.h osa_sim_path): "vector" (the default) or "scalar".
PATHS = {"vector": "OSA_SIM_PATH_VECTOR", "scalar": "OSA_SIM_PATH_SCALAR"}
# The environment variable giving the thread count when threads= is not given.
THREADS_ENV = "OSAMPC_THREADS"

# CSV number format: fixed, so that one seed gives a byte-identical file.
CSV_FLOAT_FORMAT = "%.12g"


# Why the simulator stops a vehicle (sim.h), in words, and the likely cause.
FAULT_CAUSES = {
    "nonfinite": "its state became non-finite: most likely a plant step too large for the "
                 "dynamics (simulation.dt_plant) or a vehicle parameter out of scale",
    "speed": "its speed left the envelope (100 m/s): most likely a plant step too large for "
             "the dynamics (simulation.dt_plant), or a command the vehicle cannot take",
    "position": "its position left the envelope (10 km): the vehicle ran away",
    "rate": "its angular rate left the envelope (100 rad/s): most likely a plant step too "
            "large for the attitude dynamics (simulation.dt_plant), or a torque out of scale",
    "command": "the controller returned a non-finite command",
}


def describe_fault(fault: dict) -> str:
    """One line for a fault of Simulator.faults()."""
    cause = FAULT_CAUSES.get(fault["kind"], fault["kind"])
    return f"vehicle {fault['vehicle']} stopped at t = {fault['time_s']:.3f} s: {cause}"


class SimulationError(OsampcError, RuntimeError):
    pass


class Controller(ABC):
    """What simulate(sc, controller=...) accepts: an object that installs itself
    into a Simulator. install() is called once, after osa_sim_init and before
    the first tick; it may set sim.sim.control / control_ctx (through
    Simulator.set_c_controller or Simulator.set_python_controller) and must
    keep alive whatever the C side points at (store it on the Simulator with
    sim.keep(obj)).

    name is what tables and plots call it."""

    name = "controller"

    @abstractmethod
    def install(self, sim: "Simulator") -> None:
        """Put this controller into sim (see the class docstring)."""

    def __str__(self) -> str:
        return self.name


class OsaControl(Controller):
    """OSA with the scenario's [controller] parameters (the default). via_fn=True runs it
    through the function-pointer path (osa_sim_control_osa) instead of control = NULL:
    the same log bit for bit, which is what tests use to check the interface."""

    name = "osa"

    def __init__(self, via_fn: bool = False):
        self.via_fn = via_fn

    def install(self, sim: "Simulator") -> None:
        if self.via_fn:
            # not set_c_controller(lib.osa_sim_control_osa, ...): cffi's pointer is a wrapper,
            # which the loop would tick vehicle by vehicle as a callback (sim.h)
            nat.lib.osa_sim_set_osa_controllers(sim.sim, sim.controllers)


class PythonController(Controller):
    """A controller written in Python, called back from the C loop through cffi (slow path:
    some microseconds per call instead of tens of nanoseconds).

    Subclass and implement
      reset(sim)                       once at install (vehicle i starts at rest at
                                       sim.vehicles[i].initial_pos, yaw initial_yaw);
      update(vehicle, m, sp, dt, out)  each tick: m (osa_measurement *), sp (osa_setpoint *)
                                       are read-only views, out (osa_output *, zeroed) is
                                       written in place: out.U[0..3] at least; return
                                       status bits (int).
    An exception inside update stops nothing in C (the tick gets U = 0 and status
    NUMERIC); Simulator.run re-raises it after the chunk."""

    name = "python"

    def reset(self, sim: "Simulator") -> None:
        pass

    @abstractmethod
    def update(self, vehicle: int, m, sp, dt: float, out) -> int:
        """One tick of vehicle: fill out, return the status bits."""

    def install(self, sim: "Simulator") -> None:
        self.reset(sim)
        sim.set_python_controller(self.update)


SEED_RANGE = "[0, 2^64)"
# Simulator(sc, n) holds about this much per vehicle (state, command, RNG, wind and the
# C controller); above SIMULATOR_BYTES_LIMIT in total it refuses up front.
SIMULATOR_BYTES_LIMIT = 4 * 2**30


def check_seed(seed, name: str = "seed") -> int:
    """The seed as an int in [0, 2^64); ValueError naming it otherwise (never wrapped)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{name} must be an integer in {SEED_RANGE} (got {seed!r})")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"{name} = {seed} is outside {SEED_RANGE}")
    return int(seed)


def check_count(value, name: str, low: int = 1, high: int | None = None) -> int:
    """A whole count in [low, high]; ValueError/TypeError naming it otherwise."""
    allowed = f"[{low}, {high}]" if high is not None else f">= {low}"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer {allowed} (got {value!r})")
    if value < low or (high is not None and value > high):
        raise ValueError(f"{name} = {value} is outside {allowed}")
    return int(value)


def resolve_threads(threads: int | None) -> int:
    """The thread count of the C loop: threads if given, else $OSAMPC_THREADS, else 0
    (every online core); vehicle i's trajectory does not depend on it."""
    high = nat.lib.OSA_SIM_MAX_THREADS
    if threads is not None:
        return check_count(threads, "threads", 1, high)
    env = os.environ.get(THREADS_ENV)
    if env is None or env.strip() == "":
        return 0
    try:
        value = int(env)
    except ValueError:
        raise ValueError(f"{THREADS_ENV} = {env!r} is not a whole number in [1, {high}]") from None
    return check_count(value, THREADS_ENV, 1, high)


def check_path(path: str) -> str:
    if path not in PATHS:
        raise ValueError(f"path = {path!r} is not one of {sorted(PATHS)}")
    return path


class Simulator:
    """N copies of a scenario's vehicle in one osa_sim; vehicle i has its own
    noise stream seeded from (seed, i).

    controller: None or OsaControl() = OSA (s->ctrl, as always); any Controller
    installs itself (a C baseline from osampc.baselines, a PythonController)."""

    def __init__(self, sc: Scenario, n_vehicles: int = 1, seed: int | None = None,
                 controller: Controller | None = None, vehicles: list | None = None,
                 threads: int | None = None, path: str = "vector"):
        """vehicles: None = n copies of sc's vehicle; else one osa_sim_vehicle per vehicle
        (params.osa_sim_vehicle of each vehicle's own scenario; the config and the
        controller are sc's). threads: see resolve_threads; path: "vector" or "scalar"
        (sim.h osa_sim_path; they agree far below 1e-9 m)."""
        n_vehicles = check_count(n_vehicles, "n_vehicles", 1)
        threads = resolve_threads(threads)
        path = check_path(path)
        if seed is not None:
            seed = check_seed(seed)
        need = n_vehicles * _simulator_bytes_per_vehicle(sc)
        if need > SIMULATOR_BYTES_LIMIT:
            raise ValueError(
                f"n_vehicles = {n_vehicles} would need {need / 2**30:.1f} GiB for the simulator "
                f"state (limit {SIMULATOR_BYTES_LIMIT / 2**30:.0f} GiB): run fewer vehicles per "
                "Simulator")
        if vehicles is not None and len(vehicles) != n_vehicles:
            raise ValueError(f"{len(vehicles)} vehicles given for n_vehicles = {n_vehicles}")
        self.scenario = sc
        self.n = n_vehicles
        self.seed = sc.simulation.seed if seed is None else int(seed)
        self.params = osa_params(sc)
        if vehicles is None:
            vehicles = [osa_sim_vehicle(sc)] * self.n
        self.vehicles = nat.new("osa_sim_vehicle", self.n)
        self.controllers = nat.new("osa_controller", self.n)
        for i in range(self.n):
            self.vehicles[i] = vehicles[i][0]
            nat.lib.osa_init(self.controllers + i, self.params)
        self.config = osa_sim_config(sc)  # keeps the setpoint arrays alive
        self.config.cfg.threads = threads
        self.config.cfg.path = getattr(nat.lib, PATHS[path])
        self.state = np.zeros(nat.SIM_NSTATE * self.n, dtype=np.float64)
        self.u_hold = np.zeros(4 * self.n, dtype=np.float64)
        self.rng = np.zeros(4 * self.n, dtype=np.uint64)
        self.wind_state = np.zeros(3 * self.n, dtype=np.float64)
        self.wind_rng = np.zeros(4 * self.n, dtype=np.uint64)
        self.sim = nat.new("osa_sim")
        self._keepalive: list = []
        self._callback_error: BaseException | None = None
        rc = nat.lib.osa_sim_init(
            self.sim, self.config.cfg, self.n, self.vehicles, self.controllers,
            nat.double_ptr(self.state), nat.double_ptr(self.u_hold), nat.uint64_ptr(self.rng),
            self.seed)
        if rc != 0:
            raise SimulationError(f"osa_sim_init rejected the scenario (code {rc}): "
                                  "check the [vehicle], [simulation], [wind] and [[setpoints]] tables")
        rc = nat.lib.osa_sim_set_wind_buffers(
            self.sim, nat.double_ptr(self.wind_state), nat.uint64_ptr(self.wind_rng))
        if rc != 0:  # pragma: no cover - only NULL pointers fail
            raise SimulationError(f"osa_sim_set_wind_buffers failed (code {rc})")
        # a vehicle that leaves the envelope is stopped and reported, the others fly on
        self._faults = nat.new("osa_sim_fault", self.n)
        nat.lib.osa_sim_set_fault_buffer(self.sim, self._faults)
        self.estimation = self.sensors = self.position_filters = None
        imu = sc.sensing.model == "imu+position"
        if imu:
            # gyroscope, accelerometer and position sensor per vehicle (sensing.h)
            self.sensors = nat.new("osa_sim_sensors", self.n)
            nat.lib.osa_sim_set_sensor_buffers(self.sim, self.sensors)
        if sc.estimator.enabled:
            # every controller flies on the estimate (estimation.h); per-vehicle filter state
            self.estimation = nat.new("osa_sim_estimation", self.n)
            if imu:
                self.position_filters = nat.new("osa_posfilter", self.n)
            rc = nat.lib.osa_sim_set_estimation(
                self.sim, self.estimation,
                nat.ffi.NULL if self.position_filters is None else self.position_filters,
                osa_estimator_params(sc))
            if rc != 0:
                raise SimulationError(f"osa_sim_set_estimation rejected the [estimator], "
                                      f"[noise] and [sensing] tables (code {rc})")
        self.controller = controller if controller is not None else OsaControl()
        self.controller.install(self)

    # --- controller installation (used by Controller.install) ---

    def keep(self, obj):
        """Keeps obj alive as long as this Simulator (C points at it)."""
        self._keepalive.append(obj)
        return obj

    def set_c_controller(self, fn, ctx) -> None:
        """A C osa_sim_control_fn (e.g. lib.osa_pid_sim_control) with its ctx (a cdata
        pointer, e.g. the controller array): runs in the C loop."""
        nat.lib.osa_sim_set_controller(self.sim, fn, nat.ffi.NULL if ctx is None else ctx)

    def set_python_controller(self, update: Callable) -> None:
        """update(vehicle, m, sp, dt, out) -> status, called back from the C loop through
        the extern "Python" function osa_python_control; ctx is a handle to this Simulator."""
        self._python_update = update
        self.set_c_controller(nat.lib.osa_python_control, self.keep(nat.ffi.new_handle(self)))

    def _python_control(self, vehicle, m, sp, dt, out) -> int:
        try:
            return int(self._python_update(int(vehicle), m, sp, float(dt), out)) & 0xFFFFFFFF
        except BaseException as exc:  # noqa: BLE001 - re-raised by run()
            if self._callback_error is None:
                self._callback_error = exc
            out.U = [0.0] * 4
            return nat.STATUS_BITS["NUMERIC"]

    def seed_vehicle(self, vehicle: int, seed: int) -> None:
        """Vehicle's noise (and turbulence) from seed alone: it flies as vehicle 0 of
        Simulator(sc, seed=seed) does, wherever it sits in the batch. Before the first run."""
        rc = nat.lib.osa_sim_seed_vehicle(self.sim, int(vehicle), int(seed))
        if rc != 0:
            raise SimulationError(f"osa_sim_seed_vehicle failed (code {rc})")

    def enable_run_metrics(self, settings) -> None:
        """Per-run metrics accumulated in C at every later tick (run_metrics.h); settings an
        osa_run_metrics_settings * (nat.new); read them with run_metrics()."""
        self._metrics = nat.new("osa_run_metrics", int(nat.lib.osa_run_metrics_blocks(self.n)))
        self._metrics_settings = settings
        rc = nat.lib.osa_sim_set_metrics(self.sim, self._metrics, settings)
        if rc != 0:  # pragma: no cover - only NULL pointers fail
            raise SimulationError(f"osa_sim_set_metrics failed (code {rc})")

    def run_metrics(self) -> np.ndarray:
        """(n, len(_native.RUN_METRICS)): the metrics so far, columns named by RUN_METRICS."""
        out = np.empty((self.n, len(nat.RUN_METRICS)), dtype=np.float64)
        nat.lib.osa_run_metrics_values_n(self._metrics, self.n, nat.double_ptr(out))
        return out

    def faults(self) -> list[dict]:
        """The vehicles the simulator stopped (sim.h, osa_sim_set_fault_buffer): vehicle,
        kind (nat.SIM_FAULTS) and the time [s]."""
        return [{"vehicle": i, "kind": nat.SIM_FAULTS[self._faults[i].kind],
                 "time_s": float(self._faults[i].time)}
                for i in range(self.n) if self._faults[i].kind != nat.lib.OSA_SIM_FAULT_NONE]

    @property
    def t(self) -> float:
        return float(self.sim.t)

    def run(self, n_ticks: int, log: bool = True,
            control_ns: np.ndarray | None = None) -> np.ndarray | None:
        """n_ticks controller ticks; the log as (n_ticks, n, OSA_L_NCOLS) or None.
        control_ns, if given, a float64 array of n_ticks * n entries, receives the
        time of each controller call [ns] (entry [k, i] for tick k, vehicle i)."""
        buf = np.empty((n_ticks, self.n, nat.LOG_NCOLS), dtype=np.float64) if log else None
        if control_ns is not None:
            assert control_ns.size == n_ticks * self.n
            rc = nat.lib.osa_sim_run_timed(self.sim, int(n_ticks), _log_ptr(buf),
                                           nat.double_ptr(control_ns))
        else:
            rc = nat.lib.osa_sim_run(self.sim, int(n_ticks), _log_ptr(buf))
        if self._callback_error is not None:
            exc, self._callback_error = self._callback_error, None
            raise SimulationError(f"the Python controller raised: {exc!r}") from exc
        if rc != 0:
            raise SimulationError(f"osa_sim_run failed (code {rc})")
        return buf


def _simulator_bytes_per_vehicle(sc: Scenario) -> int:
    """Bytes one vehicle of a Simulator of sc holds: the C structs and the numpy buffers."""
    imu = sc.sensing.model == "imu+position"
    types = ["osa_sim_vehicle", "osa_controller", "osa_sim_fault"]
    types += ["osa_sim_sensors"] if imu else []
    types += ["osa_sim_estimation"] if sc.estimator.enabled else []
    if sc.estimator.enabled and imu:
        types.append("osa_posfilter")  # its latency ring buffer: ~40 kB in double
    structs = sum(nat.ffi.sizeof(t) for t in types)
    buffers = 8 * (nat.SIM_NSTATE + 4 + 4 + 3 + 4)  # state, u_hold, rng, wind_state, wind_rng
    return structs + buffers


def _log_ptr(buf: np.ndarray | None):
    return nat.ffi.NULL if buf is None else nat.double_ptr(buf)


@nat.ffi.def_extern()
def osa_python_control(ctx, vehicle, m, sp, dt, out):
    """The osa_sim_control_fn of every Python controller: ctx is its Simulator's handle."""
    return nat.ffi.from_handle(ctx)._python_control(vehicle, m, sp, dt, out)


@dataclass
class RunResult:
    scenario: Scenario
    seed: int
    log: np.ndarray                   # (n_ticks, n_vehicles, OSA_L_NCOLS)
    wall_time_s: float
    columns_names: tuple = field(default=nat.LOG_COLUMNS)
    control_ns: np.ndarray | None = None  # (n_ticks, n_vehicles): controller call time [ns]
    controller: str = "osa"
    faults: list = field(default_factory=list)  # the vehicles the simulator stopped (Simulator.faults)
    ticks_total: int | None = None  # the scenario's ticks; more than len(log) if stopped early

    @property
    def complete(self) -> bool:
        return self.ticks_total is None or len(self.log) == self.ticks_total

    def column(self, name: str, vehicle: int = 0) -> np.ndarray:
        return self.log[:, vehicle, nat.LOG_INDEX[name]]

    def columns(self, vehicle: int = 0) -> dict[str, np.ndarray]:
        return {name: self.log[:, vehicle, k] for k, name in enumerate(nat.LOG_COLUMNS)}


def simulate(sc: Scenario, n_vehicles: int = 1, seed: int | None = None,
             chunk_ticks: int = CHUNK_TICKS,
             on_chunk: Callable[[np.ndarray], None] | None = None,
             controller: Controller | None = None, timed: bool = True,
             threads: int | None = None, path: str = "vector",
             stop: Callable[[], bool] | None = None) -> RunResult:
    """Runs the whole scenario; on_chunk(log_chunk) is called after every chunk.
    controller: None = OSA; see Controller. timed: measure each controller call
    (RunResult.control_ns); the log does not depend on it. threads, path: as Simulator.
    stop() is asked after every chunk: True ends the run there (RunResult.complete is then
    False)."""
    n_vehicles = check_count(n_vehicles, "n_vehicles", 1)
    chunk_ticks = check_count(chunk_ticks, "chunk_ticks", 1)
    if seed is not None:
        seed = check_seed(seed)
    start = time.perf_counter()
    total = sc.n_ticks
    need = total * n_vehicles * nat.LOG_NCOLS * 8
    if need > LOG_BYTES_LIMIT:
        raise ValueError(
            f"the log of {n_vehicles} vehicles x {total} ticks would take {need / 2**30:.1f} GiB "
            f"(simulate() keeps it in memory; limit {LOG_BYTES_LIMIT / 2**30:.0f} GiB): run fewer "
            "vehicles per call, or step a Simulator with run(k, log=False)")
    sim = Simulator(sc, n_vehicles, seed, controller=controller, threads=threads, path=path)
    log = np.empty((total, n_vehicles, nat.LOG_NCOLS), dtype=np.float64)
    ns = np.empty((total, n_vehicles), dtype=np.float64) if timed else None
    done = 0
    while done < total:
        k = min(chunk_ticks, total - done)
        chunk_ns = np.empty(k * n_vehicles, dtype=np.float64) if timed else None
        chunk = sim.run(k, control_ns=chunk_ns)
        log[done:done + k] = chunk
        if timed:
            ns[done:done + k] = chunk_ns.reshape(k, n_vehicles)
        done += k
        if on_chunk is not None:
            on_chunk(chunk)
        if stop is not None and stop():
            break
    return RunResult(sc, sim.seed, log[:done], time.perf_counter() - start,
                     control_ns=None if ns is None else ns[:done],
                     controller=str(sim.controller), faults=sim.faults(), ticks_total=total)


class CsvLog:
    """timeseries.csv of one vehicle, written chunk by chunk and flushed each time."""

    def __init__(self, path: Path, vehicle: int = 0):
        self.path = Path(path)
        self.vehicle = vehicle
        self.file = open(self.path, "w", encoding="ascii", newline="\n")
        self.file.write(",".join(nat.LOG_COLUMNS) + "\n")
        self.file.flush()
        status = nat.LOG_INDEX["status"]
        self.formats = ["%d" if k == status else CSV_FLOAT_FORMAT
                        for k in range(nat.LOG_NCOLS)]

    def write(self, chunk: np.ndarray) -> None:
        rows = chunk[:, self.vehicle, :]
        np.savetxt(self.file, rows, fmt=self.formats, delimiter=",")
        self.file.flush()

    def close(self) -> None:
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def run_to_csv(sc: Scenario, out_dir: Path, seed: int | None = None,
               controller: Controller | None = None,
               stop: Callable[[], bool] | None = None) -> tuple[RunResult, Path]:
    """simulate() with DIR/timeseries.csv written as the run goes."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "timeseries.csv"
    with CsvLog(path) as csv:
        result = simulate(sc, 1, seed, on_chunk=csv.write, controller=controller, stop=stop)
    return result, path
