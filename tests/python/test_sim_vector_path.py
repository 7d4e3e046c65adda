"""The simulator's vector path (sim.h osa_sim_path, docs/design.md) against its scalar path,
and the determinism of both: vehicle i's trajectory is the same bit for bit whatever the
number of vehicles, the thread count and the chunking of the run (issue 10)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc.scenario import load_scenario
from osampc.simulate import Simulator, resolve_threads, simulate

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").rglob("*.toml"))
POSITION = [nat.LOG_INDEX[c] for c in ("x", "y", "z")]
ANGLES = [nat.LOG_INDEX[c] for c in ("phi", "theta", "psi")]


def test_every_scenario_is_covered():
    assert len(SCENARIOS) >= 15, SCENARIOS


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_vector_path_agrees_with_scalar_path(path):
    """Within 1e-9 m over the whole scenario: the two differ only in the last bits of sin,
    cos and log (vmath.h) and in the order of a few products; a drift beyond that would be
    a different model."""
    sc = load_scenario(path)
    # 9 vehicles: a full block, whose OSA controllers stay in an osa_block over the run, and
    # a one-vehicle block (osa_update)
    scalar = simulate(sc, 9, path="scalar", timed=False).log
    vector = simulate(sc, 9, path="vector", timed=False).log
    assert scalar.shape == vector.shape and scalar.shape[0] == sc.n_ticks
    gap = np.abs(scalar[:, :, POSITION] - vector[:, :, POSITION]).max()
    assert gap <= 1e-9, f"{path.name}: position differs by {gap:.3e} m"
    assert np.abs(scalar[:, :, ANGLES] - vector[:, :, ANGLES]).max() <= 1e-9
    # the same command stream up to rounding, and the same ticks in any saturation
    U = [nat.LOG_INDEX[c] for c in ("U1", "U2", "U3", "U4")]
    assert np.abs(scalar[:, :, U] - vector[:, :, U]).max() <= 1e-6


def test_the_paths_are_not_the_same_code():
    """The vector path really computes differently (own sin/cos/log), so the agreement
    above is a measurement and not an identity."""
    sc = load_scenario(ROOT / "scenarios" / "bench" / "hover-noise-paper.toml")
    scalar = simulate(sc, 1, path="scalar", timed=False).log
    vector = simulate(sc, 1, path="vector", timed=False).log
    assert not np.array_equal(scalar[:, :, POSITION], vector[:, :, POSITION])


def _run(sc, n, ticks, threads, path, chunk):
    sim = Simulator(sc, n, threads=threads, path=path)
    parts = []
    done = 0
    while done < ticks:
        k = min(chunk, ticks - done)
        parts.append(sim.run(k))
        done += k
    return np.concatenate(parts), sim


DETERMINISM = ["bench/hover-noise-paper.toml", "bench/turbulence.toml", "paper-mission.toml",
               "bench/gust.toml", "bench/payload-drop.toml"]


@pytest.mark.parametrize("name", DETERMINISM)
@pytest.mark.parametrize("path", ["vector", "scalar"])
def test_vehicle_trajectory_independent_of_n_threads_chunking(name, path):
    sc = load_scenario(ROOT / "scenarios" / name)
    ticks = min(sc.n_ticks, 700)
    # N = 1 (a one-lane block), 13 (a short tail block), 200 on 1 and 3 threads (slices
    # of 64-vehicle groups), each with another chunking of the ticks
    alone, _ = _run(sc, 1, ticks, 1, path, ticks)
    small, _ = _run(sc, 13, ticks, 1, path, 7)
    big1, s1 = _run(sc, 200, ticks, 1, path, ticks)
    big3, s3 = _run(sc, 200, ticks, 3, path, 150)
    assert np.array_equal(alone[:, 0], small[:, 0])
    assert np.array_equal(alone[:, 0], big1[:, 0])
    assert np.array_equal(small, big1[:, :13])
    assert np.array_equal(big1, big3)
    assert np.array_equal(s1.state, s3.state) and np.array_equal(s1.rng, s3.rng)
    if sc.noise.sigmas()[0] > 0:  # the vehicles do differ (own noise streams)
        assert not np.array_equal(big1[:, 0], big1[:, 1])


def test_threads_argument_and_environment(monkeypatch):
    monkeypatch.delenv("OSAMPC_THREADS", raising=False)
    assert resolve_threads(None) == 0          # 0 = every online core (sim.h)
    assert resolve_threads(3) == 3
    monkeypatch.setenv("OSAMPC_THREADS", "2")
    assert resolve_threads(None) == 2
    assert resolve_threads(1) == 1             # the argument wins
    for bad in ("zero", "0", "-1", "1.5"):
        monkeypatch.setenv("OSAMPC_THREADS", bad)
        with pytest.raises(ValueError, match="OSAMPC_THREADS"):
            resolve_threads(None)
    with pytest.raises(ValueError, match="threads"):
        resolve_threads(0)
    monkeypatch.delenv("OSAMPC_THREADS")
    with pytest.raises(ValueError, match="path"):
        Simulator(load_scenario(ROOT / "scenarios" / "paper-fig2.toml"), 1, path="simd")


def test_a_callback_controller_runs_tick_by_tick_over_the_batch():
    """An installed controller is called vehicle after vehicle within a tick, and reads the
    tick's time from the simulator (the batch is not split into groups or threads)."""
    from osampc.simulate import PythonController

    calls = []

    class Recorder(PythonController):
        def update(self, vehicle, m, sp, dt, out):
            calls.append((round(sim.t / dt), sim.sim.tick, vehicle))
            out.U = [6.38, 0.0, 0.0, 0.0]
            return 0

    sc = load_scenario(ROOT / "scenarios" / "bench" / "hover-noise-paper.toml")
    sim = Simulator(sc, 150, controller=Recorder(), threads=2)
    sim.run(2)
    sim.run(1)
    assert calls == [(k, k, i) for k in range(3) for i in range(150)]


@pytest.mark.parametrize("name", DETERMINISM + ["bench/mission-feasible.toml"])
def test_a_run_without_a_log_flies_the_same_bits(name):
    """Without a log the vector path ticks a resident block's vehicles in one pass
    (sim.c lean_control) instead of vehicle by vehicle: the run metrics, states, held
    commands, noise streams and controllers after the run are the same bits as with the
    log."""
    sc = load_scenario(ROOT / "scenarios" / name)
    ticks = min(sc.n_ticks, 700)
    runs = []
    for log in (True, False):
        sim = Simulator(sc, 21, threads=1)  # two full blocks and a short one
        settings = nat.new("osa_run_metrics_settings")  # the campaign's metrics, too
        settings.U_min = list(sc.controller.U_min)
        settings.U_max = list(sc.controller.U_max)
        settings.recovery_window, settings.recovery_band = 1.0, 0.02
        settings.rotor_tolerance, settings.takeoff_height = 1e-6, 0.1
        sim.enable_run_metrics(settings)
        for done in range(0, ticks, 250):
            sim.run(min(250, ticks - done), log=log)
        runs.append(sim)
    logged, bare = runs
    metrics = bare.run_metrics()
    assert np.array_equal(logged.run_metrics(), metrics, equal_nan=True)
    assert np.count_nonzero(np.isfinite(metrics) & (metrics != 0)) > 2 * len(metrics)
    assert np.array_equal(logged.state, bare.state)
    assert np.array_equal(logged.u_hold, bare.u_hold)
    assert np.array_equal(logged.rng, bare.rng)
    for i in range(21):
        assert bytes(nat.ffi.buffer(logged.controllers + i)) == \
            bytes(nat.ffi.buffer(bare.controllers + i)), i


def test_osa_through_the_function_pointer_is_batched():
    """OsaControl(via_fn=True), as the registry's OSA variants fly, installs the C library's
    own osa_sim_control_osa, which the loop batches (sim.c osa_controllers); cffi's pointer
    to it is a wrapper that the loop would tick vehicle by vehicle as a callback."""
    import ctypes

    from osampc import _osampc_cffi
    from osampc.simulate import OsaControl

    sim = Simulator(load_scenario(ROOT / "scenarios" / "bench" / "hover-noise-paper.toml"), 8,
                    controller=OsaControl(via_fn=True))
    real = ctypes.cast(ctypes.CDLL(_osampc_cffi.__file__).osa_sim_control_osa, ctypes.c_void_p)
    assert int(nat.ffi.cast("uintptr_t", sim.sim.control)) == real.value
