"""Simulator throughput in vehicle-steps per second (one plant step of one vehicle, with
its controller tick when one is due), every figure beside references measured in the
same run (issue 10):

- the paper plant + OSA (box) + the paper's noise, N = 1, 1000, 10,000, on the vector and
  the scalar path (sim.h osa_sim_path), on 1 and 2 threads;
- the paper plant's RK4 step alone, vectorised over the N vehicles in numpy (no
  controller, no noise, a fixed hover command): a lower bound on what the same loop
  costs in numpy;
- the rigid plant (1 ms step, OSA at 100 Hz, 20 ms motor lag, paper noise), N = 10,000;
- osa_update alone (box mode), the OSA tick batched across 8 vehicles (osa_update_batch:
  load, tick, store; ns a vehicle) and the tick of a resident osa_block (what the vector
  path runs: the controllers held over the ticks) against the
  inverse-mixer floor (bench/controller_step.c, targets 5x and 2x), and the whole
  vehicle-step of the vector path (1 / throughput on one thread) against them;
- the vector kernels alone (bench/sim_kernels.c): the paper plant's RK4 step and the 12
  normals of a tick for a block of 8 vehicles, beside the scalar step and draws, with their
  flop counts and the fraction of the core's peak they reach;
- RotorPy's BatchedMultirotor (torch) at N = 1000 and 10,000 against the vector path, when
  rotorpy, torch, torchdiffeq and roma are importable (the bench-rotorpy extra; `make
  bench-rotorpy` runs this bench in a venv that has it); otherwise the printout says so and
  the JSON has no rotorpy case.

Each case is timed `--repeat` times and the best kept (the machine may be shared: the load
average is printed with the figures). Run: .venv/bin/python bench/bench_sim.py [--json FILE]
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from osampc import _native as nat
from osampc.scenario import load_scenario
from osampc.simulate import Simulator

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_controller import c_figures  # noqa: E402  (the osa_update / mixer-floor harness)

ROOT = Path(__file__).resolve().parents[1]
# In flight from the first tick (hover at 4 m with the paper's noise), so that every N is
# timed on the same kind of ticks (none spent resting on the ground).
HOVER = ROOT / "scenarios" / "bench" / "hover-noise-paper.toml"

_V = nat.params_default().model   # the OS4 model of the C core (osa_vehicle_default)
M, G, L_ARM = _V.mass, _V.gravity, _V.arm_length
INERTIA = nat.as_numpy(_V.inertia)


def paper_plant_derivative(s: np.ndarray, U: np.ndarray) -> np.ndarray:
    """model.md §1a for state rows (x y z vx vy vz phi theta psi dphi dtheta dpsi) x N."""
    phi, theta, psi = s[6], s[7], s[8]
    dphi, dtheta, dpsi = s[9], s[10], s[11]
    ix, iy, iz = INERTIA
    a = U[0] / M
    d = np.empty_like(s)
    d[0:3] = s[3:6]
    d[3] = (np.cos(phi) * np.sin(theta) * np.cos(psi) + np.sin(phi) * np.sin(psi)) * a
    d[4] = (np.cos(phi) * np.sin(theta) * np.sin(psi) - np.sin(phi) * np.cos(psi)) * a
    d[5] = np.cos(phi) * np.cos(theta) * a - G
    d[6:9] = s[9:12]
    d[9] = dtheta * dpsi * (iy - iz) / ix + L_ARM / ix * U[1]
    d[10] = dphi * dpsi * (iz - ix) / iy + L_ARM / iy * U[2]
    d[11] = dphi * dtheta * (ix - iy) / iz + U[3] / iz
    return d


def numpy_steps_per_second(n: int, steps: int, dt: float = 0.01) -> float:
    s = np.zeros((12, n))
    s[2] = 4.0
    U = np.zeros((4, n))
    U[0] = M * G
    start = time.perf_counter()
    for _ in range(steps):
        k1 = paper_plant_derivative(s, U)
        k2 = paper_plant_derivative(s + dt / 2 * k1, U)
        k3 = paper_plant_derivative(s + dt / 2 * k2, U)
        k4 = paper_plant_derivative(s + dt * k3, U)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return n * steps / (time.perf_counter() - start)


def rigid_scenario(tmp: Path) -> Path:
    """The hover with the paper's noise on the rigid plant: 1 ms RK4 step, OSA at 100 Hz,
    a 20 ms motor lag."""
    text = HOVER.read_text().replace('plant = "paper"', 'plant = "rigid"\ndt_plant = 0.001')
    text = text.replace("[vehicle]\n", "[vehicle]\nmotor_tau = 0.02\n")
    path = tmp / "bench-rigid-hover-noise-paper.toml"
    path.write_text(text)
    return path


def c_steps_per_second(scenario: Path, n: int, ticks: int, path: str, threads: int,
                       repeat: int) -> tuple[float, float]:
    """(per wall-clock second, per CPU second of the process), each the best of repeat."""
    sc = load_scenario(scenario)
    best = best_cpu = 0.0
    for _ in range(repeat):
        sim = Simulator(sc, n, threads=threads, path=path)
        start, start_cpu = time.perf_counter(), time.process_time()
        sim.run(ticks, log=False)
        elapsed, cpu = time.perf_counter() - start, time.process_time() - start_cpu
        steps = n * ticks * sc.simulation.plant_steps_per_tick
        best = max(best, steps / elapsed)
        best_cpu = max(best_cpu, steps / max(cpu, 1e-9))
    return best, best_cpu


# Flops per vehicle, counted from the source (docs/benchmarks.md, "Simulator throughput"):
# one sin/cos pair of vmath.h is 63 (reduction 20, sin kernel 20, cos kernel 23), 43 when no
# lane of the block needs the reduction (a hovering vehicle's angles, osa_vm_sincos_lanes);
# the paper plant's RK4 step 4 x (3 pairs + 26 of the right-hand side) + 169 of the stage
# sums = 1030, 790 unreduced (the hover flown here); one normal pair 90 (two uniforms 8,
# log 29, sqrt and scale 3, sin/cos of 2 pi u reduced in u 48, 2), 6 pairs a tick = 540.
FLOPS_PAPER_STEP = 790
FLOPS_NOISE_TICK = 540
# One core's peak without FMA (the build has none) is measured by bench/sim_kernels.c in the
# same run (independent vector adds and multiplies at the width the kernels dispatch to), as
# is its clock: an assumed 16 flops a cycle at the nominal clock put the noise kernel at
# "120 %" of an EPYC that boosts to 4.5 GHz and has four 512-bit pipes (32 a cycle).


def kernel_figures(n_calls: int) -> dict[str, float]:
    """bench/sim_kernels.c, built with the simulator's flags (sim/CMakeLists.txt)."""
    sources = [str(p) for p in sorted((ROOT / "sim" / "src").glob("*.c"))]
    sources += [str(p) for p in sorted((ROOT / "core" / "src").glob("*.c"))]
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "sim_kernels"
        subprocess.run(["cc", "-std=c99", "-O3", "-ffp-contract=off", "-fno-math-errno",
                        "-I", str(ROOT / "sim" / "include"), "-I", str(ROOT / "core" / "include"),
                        str(ROOT / "bench" / "sim_kernels.c"), *sources, "-lm", "-lpthread",
                        "-o", str(exe)], check=True)
        out = subprocess.run([str(exe), str(n_calls)], check=True, capture_output=True,
                             text=True).stdout
    return {name: float(value) for name, value in (line.split() for line in out.splitlines())}


# RotorPy's BatchedMultirotor (issue 10), used as its simulate_batch steps it: every step the
# trajectory, the batched controller and the vehicle, all vehicles running (an index array,
# as simulate_batch passes it), without its IMU, safety checks and recorded history (our
# cases run without a log). Its crazyflie quadrotor (crazyflie_params) hovers at 4 m.
ROTORPY_DT = load_scenario(HOVER).simulation.plant_dt   # s: our paper plant's step (one a tick)
ROTORPY_STEP = ("BatchedHoverTraj + BatchedSE3Control (geometric SE(3), every step) + "
                "BatchedMultirotor.step: crazyflie_params, a rigid body in quaternions with a "
                "first-order motor lag (20 states), rotor drag (aero on, its default), torchdiffeq "
                f"RK4 (one step of {1000 * ROTORPY_DT:g} ms; its default is the adaptive dopri5), "
                "motor-speed noise drawn (std 0 in crazyflie_params), float64 on the CPU")
OURS_STEP = (f"the paper plant (12 states, Euler angles, model.md §1a) RK4 step of "
             f"{1000 * ROTORPY_DT:g} ms + OSA box tick + the paper's 12 normals")
ROTORPY_STEPS = {1000: 50, 10_000: 10}   # steps timed at each N (about 1e5 vehicle-steps/s)
ROTORPY_THREADS = 2             # torch.set_num_threads: the threads of our vector 2T figures
ROTORPY_MODULES = ("rotorpy", "torch", "torchdiffeq", "roma")   # what its batched path imports


def rotorpy_steps_per_second(n: int, steps: int, repeat: int) -> tuple[float, float]:
    """(per wall-clock second, per CPU second), each the best of repeat, of N RotorPy vehicles
    on ROTORPY_THREADS torch threads."""
    import torch
    from rotorpy.controllers.quadrotor_control import BatchedSE3Control
    from rotorpy.trajectories.hover_traj import BatchedHoverTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams

    torch.set_num_threads(ROTORPY_THREADS)
    cpu = torch.device("cpu")
    params = BatchedMultirotorParams([quad_params] * n, n, cpu)
    position = np.zeros((n, 3))
    position[:, 2] = 4.0
    hover = math.sqrt(quad_params["mass"] * params.g
                      / (quad_params["num_rotors"] * quad_params["k_eta"]))   # rad/s a rotor
    state = {"x": torch.from_numpy(position), "v": torch.zeros(n, 3, dtype=torch.double),
             "q": torch.tensor([0.0, 0.0, 0.0, 1.0], dtype=torch.double).repeat(n, 1),
             "w": torch.zeros(n, 3, dtype=torch.double),
             "wind": torch.zeros(n, 3, dtype=torch.double),
             "rotor_speeds": torch.full((n, 4), hover, dtype=torch.double)}
    vehicle = BatchedMultirotor(params, n, state, cpu, integrator="rk4")
    controller = BatchedSE3Control(params, n, cpu)
    trajectory = BatchedHoverTraj(n, x0=position)
    running = np.arange(n)
    t = 0.0

    def run(count):
        nonlocal state, t
        for _ in range(count):
            flat = trajectory.update(t)
            control = controller.update(t, state, flat, idxs=running)
            state = vehicle.step(state, control, ROTORPY_DT, idxs=running)
            t += ROTORPY_DT

    run(2)  # first calls (allocations) untimed
    best = best_cpu = 0.0
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        run(steps)
        elapsed, used = time.perf_counter() - start, time.process_time() - start_cpu
        best = max(best, n * steps / elapsed)
        best_cpu = max(best_cpu, n * steps / max(used, 1e-9))
    # The rate counts only if the vehicles hovered (wrong parameters would make them fall).
    drift = float(torch.linalg.norm(state["x"] - trajectory.update(t)["x"].double(), dim=1).max())
    if not drift < 1e-3:
        raise RuntimeError(f"RotorPy's hover left its set-point by {drift:.3g} m")
    return best, best_cpu


@dataclass
class RotorPyFigures:
    versions: str                            # of ROTORPY_MODULES
    rates: dict[int, tuple[float, float]]    # N: (per wall-clock second, per CPU second)


def rotorpy_figures(repeat: int) -> RotorPyFigures | str:
    """RotorPy's rates at each N of ROTORPY_STEPS, or why they were not measured."""
    try:
        for name in ROTORPY_MODULES:
            importlib.import_module(name)
    except ImportError as exc:
        return (f"not measured ({exc.name or name} is not importable here; the bench-rotorpy "
                f"extra has {', '.join(ROTORPY_MODULES)}: make bench-rotorpy)")
    return RotorPyFigures(", ".join(f"{name} {importlib.metadata.version(name)}"
                                    for name in ROTORPY_MODULES),
                          {n: rotorpy_steps_per_second(n, steps, repeat)
                           for n, steps in ROTORPY_STEPS.items()})


def rotorpy_report(figures: RotorPyFigures | str, ours: dict[int, float],
                   ours_rigid: float) -> tuple[list[str], list[dict]]:
    """The printout and the JSON cases of RotorPy. ours: our paper-plant vector 2T rate at each
    N of ROTORPY_STEPS; ours_rigid: our rigid plant's, vector 2T, N = 10,000."""
    if isinstance(figures, str):
        return [f"  RotorPy BatchedMultirotor: {figures}"], []
    lines = [f"  RotorPy BatchedMultirotor ({figures.versions}), {ROTORPY_THREADS} torch threads "
             f"(torch.set_num_threads, as our vector 2T), vehicle-steps/s:",
             f"    its step: {ROTORPY_STEP}",
             f"    ours (vector 2T): {OURS_STEP}",
             f"  {'N':>6} {'rotorpy':>11} {'per CPU s':>11} {'ours 2T':>11} {'ours/rotorpy':>12}"]
    cases = []
    for n, (wall, cpu) in figures.rates.items():
        lines.append(f"  {n:6d} {wall:11.3e} {cpu:11.3e} {ours[n]:11.3e} {ours[n] / wall:12.1f}")
        cases.append(case_record("rigid", n, "rotorpy", ROTORPY_THREADS, wall, cpu,
                                 step=ROTORPY_STEP))
    n = max(figures.rates)
    lines.append(f"    our rigid plant (the model class of RotorPy's vehicle, cross-validated in "
                 f"tests/python/test_rotorpy.py), vector 2T, N = {n:,}: {ours_rigid:.3e} "
                 f"plant-steps/s = {ours_rigid / figures.rates[n][0]:.1f} x RotorPy's rate "
                 f"(our 1 ms step with OSA at 100 Hz against its {1000 * ROTORPY_DT:g} ms step "
                 "with its controller every step)")
    return lines, cases


def case_record(plant: str, n: int, path: str, threads: int, wall: float, cpu: float | None,
                **extra) -> dict:
    """One case of --json (issue 10's schema; the extra keys describe it further)."""
    return {"plant": plant, "n": n, "path": path, "threads": threads,
            "vehicle_steps_per_s": wall, "vehicle_steps_per_cpu_s": cpu, **extra}


def core_peak(kern: dict[str, float]) -> tuple[float, float, int]:
    """(GFLOP/s of one core without FMA, GHz, lanes of the width), measured by
    bench/sim_kernels.c in this run; zeros where it could not measure them (not x86-64)."""
    return (kern.get("core_peak_flops", 0.0) / 1e9, kern.get("core_clock_hz", 0.0) / 1e9,
            int(kern.get("peak_lanes", 0)))


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="also write the cases to this file")
    ap.add_argument("--repeat", type=int, default=3, help="timings per case, best kept")
    args = ap.parse_args()
    cases: list[dict] = []

    def case(plant, n, path, threads, rates):
        """rates: (per wall-clock second, per CPU second) or a wall-clock figure alone."""
        wall, cpu = rates if isinstance(rates, tuple) else (rates, None)
        cases.append(case_record(plant, n, path, threads, wall, cpu))
        cpu_rates[plant, n, path, threads] = cpu
        return wall

    load_before = load()
    rates, cpu_rates = {}, {}
    for n, ticks in ((1, 20_000), (1000, 200), (10_000, 40)):
        for path in ("vector", "scalar"):
            for threads in (1, 2):
                rates[n, path, threads] = case(
                    "paper", n, path, threads,
                    c_steps_per_second(HOVER, n, ticks, path, threads, args.repeat))
        rates[n, "numpy", 1] = case("paper", n, "numpy", 1,
                                    numpy_steps_per_second(n, 2_000 if n == 1 else ticks))
    with tempfile.TemporaryDirectory() as tmp:
        rigid = rigid_scenario(Path(tmp))
        for path, threads in (("vector", 1), ("vector", 2), ("scalar", 1)):
            rates["rigid", path, threads] = case(
                "rigid", 10_000, path, threads,
                c_steps_per_second(rigid, 10_000, 10, path, threads, args.repeat))
    ctrl = c_figures(1_000_000)
    kern = kernel_figures(200_000)
    rotorpy_lines, rotorpy_cases = rotorpy_report(
        rotorpy_figures(args.repeat), {n: rates[n, "vector", 2] for n in ROTORPY_STEPS},
        rates["rigid", "vector", 2])
    cases += rotorpy_cases
    load_after = load()

    print("Simulator throughput, vehicle-steps per second (this machine, this run)")
    print(f"  {load_before} before, {load_after} after")
    print("  plant 'paper' (dt 10 ms) + OSA box + paper noise, hovering; numpy: the plant alone")
    print(f"  {'N':>6} {'vector 1T':>11} {'vector 2T':>11} {'scalar 1T':>11} {'scalar 2T':>11}"
          f" {'numpy':>11}  {'vec2T/scal1T':>12} {'vec2T/scal2T':>12} {'vec2T/numpy':>11}")
    for n in (1, 1000, 10_000):
        r = {k[1:]: v for k, v in rates.items() if k[0] == n}
        print(f"  {n:6d} {r['vector', 1]:11.3e} {r['vector', 2]:11.3e} {r['scalar', 1]:11.3e}"
              f" {r['scalar', 2]:11.3e} {r['numpy', 1]:11.3e}  {r['vector', 2] / r['scalar', 1]:12.2f}"
              f" {r['vector', 2] / r['scalar', 2]:12.2f} {r['vector', 2] / r['numpy', 1]:11.2f}")
    print("  per CPU second of the process (what one core does, whoever else runs on the machine):")
    for n in (1000, 10_000):
        r = {k[2:]: v for k, v in cpu_rates.items() if k[0] == "paper" and k[1] == n and v}
        print(f"  {n:6d} {r['vector', 1]:11.3e} {r['vector', 2]:11.3e} {r['scalar', 1]:11.3e}"
              f" {r['scalar', 2]:11.3e}   vector/scalar (1T) {r['vector', 1] / r['scalar', 1]:5.2f}"
              f"   2 cores at the 2T rate per CPU second: {2 * r['vector', 2]:.3e}")
    print("  plant 'rigid' (dt 1 ms, OSA at 100 Hz, motor lag 20 ms) + paper noise, N = 10,000:")
    print(f"    vector 1T {rates['rigid', 'vector', 1]:.3e}   vector 2T {rates['rigid', 'vector', 2]:.3e}"
          f"   scalar 1T {rates['rigid', 'scalar', 1]:.3e}  plant-steps/s")
    print(f"    per CPU second: vector 1T {cpu_rates['rigid', 10_000, 'vector', 1]:.3e}"
          f"   vector 2T {cpu_rates['rigid', 10_000, 'vector', 2]:.3e}"
          f"   scalar 1T {cpu_rates['rigid', 10_000, 'scalar', 1]:.3e}")
    floor = ctrl["reference_mixer_inverse_sqrt"]
    step_ns = 1e9 / cpu_rates["paper", 10_000, "vector", 1]  # per CPU second: robust to load
    ratios = {"osa_update_over_floor": ctrl["osa_update_box"] / floor,
              "batched_tick_over_floor": ctrl["osa_update_batch_box"] / floor,
              "batched_tick_over_osa_update": ctrl["osa_update_batch_box"] / ctrl["osa_update_box"],
              "block_tick_over_floor": ctrl["osa_block_update_box"] / floor,
              "vehicle_step_over_floor": step_ns / floor}
    print("  controller (ns of CPU time per vehicle, one thread, bench/controller_step.c at -O3):")
    print(f"    osa_update alone, box        {ctrl['osa_update_box']:8.1f} ns = "
          f"{ratios['osa_update_over_floor']:5.2f} x the inverse-mixer floor ({floor:.1f} ns);"
          " target <= 5")
    print(f"    osa_update_batch (8 vehicles, load + tick + store) {ctrl['osa_update_batch_box']:6.1f} ns = "
          f"{ratios['batched_tick_over_floor']:5.2f} x the floor"
          f" ({ratios['batched_tick_over_osa_update']:.2f} x osa_update alone)")
    print(f"    resident block tick (what the vector path runs) {ctrl['osa_block_update_box']:6.1f} ns = "
          f"{ratios['block_tick_over_floor']:5.2f} x the floor; target <= 2")
    print(f"    whole vehicle-step           {step_ns:8.1f} ns = {ratios['vehicle_step_over_floor']:5.2f}"
          " x the floor (vector path, N = 10,000, 1 thread, per CPU second: measurement, noise,"
          " batched OSA tick, plant)")
    lanes, (peak, ghz, peak_lanes) = kern["lanes"], core_peak(kern)
    plant_gflops = FLOPS_PAPER_STEP * lanes / kern["paper_block_step"]
    noise_gflops = FLOPS_NOISE_TICK * lanes / kern["noise_block_12"]
    print(f"  vector kernels (ns of CPU time per call, {int(lanes)} vehicles per block):")
    print(f"    paper RK4 step, block  {kern['paper_block_step']:7.1f} ns = "
          f"{kern['paper_block_step'] / lanes:5.1f} ns a vehicle, "
          f"{kern['paper_step_scalar'] * lanes / kern['paper_block_step']:4.1f} x the scalar step"
          f" ({kern['paper_step_scalar']:.1f} ns); {plant_gflops:5.1f} GFLOP/s")
    print(f"    12 normals, block      {kern['noise_block_12']:7.1f} ns = "
          f"{kern['noise_block_12'] / lanes:5.1f} ns a vehicle, "
          f"{kern['noise_scalar_12'] * lanes / kern['noise_block_12']:4.1f} x the scalar draws"
          f" ({kern['noise_scalar_12']:.1f} ns); {noise_gflops:5.1f} GFLOP/s")
    whole = (FLOPS_PAPER_STEP + FLOPS_NOISE_TICK) * cpu_rates["paper", 10_000, "vector", 1] / 1e9
    if peak > 0:
        print(f"    peak of one core, no FMA, measured in this run: {peak:.1f} GFLOP/s "
              f"({peak_lanes}-lane adds and multiplies, {peak / ghz:.1f} flops/cycle at the "
              f"{ghz:.2f} GHz measured): plant kernel {100 * plant_gflops / peak:.0f} %, noise "
              f"kernel {100 * noise_gflops / peak:.0f} %; the whole vector path (N = 10,000, "
              f"plant + noise flops only) {whole:.1f} GFLOP/s per CPU second = "
              f"{100 * whole / peak:.0f} %")
    else:
        print("    peak of one core: not measured on this machine (the bench measures it on x86-64)")
    print("\n".join(rotorpy_lines))
    if args.json:
        args.json.write_text(json.dumps({"cases": cases, "load_before": load_before,
                                         "load_after": load_after,
                                         "controller_ns": ctrl, "controller_ratios": ratios,
                                         "kernels_ns": kern},
                                        indent=2) + "\n")


if __name__ == "__main__":
    main()
