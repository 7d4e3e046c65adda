"""Running scenarios through the C simulator (sim.h): N vehicles, chunks of
controller ticks, numpy arrays out.

One log row per controller tick and vehicle, OSA_L_NCOLS columns (names in
_native.LOG_COLUMNS): the true state at the tick, before that tick's command
acts, plus references, command, rotor speeds, payload, wind. The CSV writer
appends each chunk to the file and flushes it as it goes, so a long run that
is killed keeps every tick simulated so far.
"""

from __future__ import annotations

import ctypes as C
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from . import _native as nat
from .params import osa_params, osa_sim_config, osa_sim_vehicle
from .scenario import Scenario

CHUNK_TICKS = 100  # 1 s at 100 Hz: the unit of work between CSV flushes

# CSV number format: fixed, so that one seed gives a byte-identical file.
CSV_FLOAT_FORMAT = "%.12g"


class SimulationError(RuntimeError):
    pass


class Simulator:
    """N copies of a scenario's vehicle in one osa_sim; vehicle i has its own
    noise stream seeded from (seed, i)."""

    def __init__(self, sc: Scenario, n_vehicles: int = 1, seed: int | None = None):
        if n_vehicles < 1:
            raise ValueError("n_vehicles must be >= 1")
        self.scenario = sc
        self.n = n_vehicles
        self.seed = sc.simulation.seed if seed is None else int(seed)
        self.params = osa_params(sc)
        one = osa_sim_vehicle(sc)
        self.vehicles = (nat.OsaSimVehicle * self.n)(*([one] * self.n))
        self.controllers = (nat.OsaController * self.n)()
        for i in range(self.n):
            nat.lib.osa_init(C.byref(self.controllers[i]), C.byref(self.params))
        self.config = osa_sim_config(sc)  # keeps the setpoint arrays alive
        self.state = np.zeros(nat.SIM_NSTATE * self.n, dtype=np.float64)
        self.u_hold = np.zeros(4 * self.n, dtype=np.float64)
        self.rng = np.zeros(4 * self.n, dtype=np.uint64)
        self.sim = nat.OsaSim()
        rc = nat.lib.osa_sim_init(
            C.byref(self.sim), C.byref(self.config.cfg), self.n, self.vehicles,
            self.controllers, _dptr(self.state), _dptr(self.u_hold),
            self.rng.ctypes.data_as(C.POINTER(C.c_uint64)), C.c_uint64(self.seed))
        if rc != 0:
            raise SimulationError(f"osa_sim_init rejected the scenario (code {rc}): "
                                  "check the [vehicle], [simulation] and [[setpoints]] tables")

    @property
    def t(self) -> float:
        return float(self.sim.t)

    def run(self, n_ticks: int, log: bool = True) -> np.ndarray | None:
        """n_ticks controller ticks; the log as (n_ticks, n, OSA_L_NCOLS) or None."""
        buf = np.empty((n_ticks, self.n, nat.LOG_NCOLS), dtype=np.float64) if log else None
        rc = nat.lib.osa_sim_run(C.byref(self.sim), int(n_ticks),
                                 _dptr(buf) if log else None)
        if rc != 0:
            raise SimulationError(f"osa_sim_run failed (code {rc})")
        return buf


def _dptr(a: np.ndarray):
    assert a.flags.c_contiguous and a.dtype == np.float64
    return a.ctypes.data_as(C.POINTER(C.c_double))


@dataclass
class RunResult:
    scenario: Scenario
    seed: int
    log: np.ndarray                   # (n_ticks, n_vehicles, OSA_L_NCOLS)
    wall_time_s: float
    columns_names: tuple = field(default=nat.LOG_COLUMNS)

    def column(self, name: str, vehicle: int = 0) -> np.ndarray:
        return self.log[:, vehicle, nat.LOG_INDEX[name]]

    def columns(self, vehicle: int = 0) -> dict[str, np.ndarray]:
        return {name: self.log[:, vehicle, k] for k, name in enumerate(nat.LOG_COLUMNS)}


def simulate(sc: Scenario, n_vehicles: int = 1, seed: int | None = None,
             chunk_ticks: int = CHUNK_TICKS,
             on_chunk: Callable[[np.ndarray], None] | None = None) -> RunResult:
    """Runs the whole scenario; on_chunk(log_chunk) is called after every chunk."""
    start = time.perf_counter()
    sim = Simulator(sc, n_vehicles, seed)
    total = sc.n_ticks
    log = np.empty((total, n_vehicles, nat.LOG_NCOLS), dtype=np.float64)
    done = 0
    while done < total:
        k = min(chunk_ticks, total - done)
        chunk = sim.run(k)
        log[done:done + k] = chunk
        done += k
        if on_chunk is not None:
            on_chunk(chunk)
    return RunResult(sc, sim.seed, log, time.perf_counter() - start)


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


def run_to_csv(sc: Scenario, out_dir: Path, seed: int | None = None) -> tuple[RunResult, Path]:
    """simulate() with DIR/timeseries.csv written as the run goes."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "timeseries.csv"
    with CsvLog(path) as csv:
        result = simulate(sc, 1, seed, on_chunk=csv.write)
    return result, path
