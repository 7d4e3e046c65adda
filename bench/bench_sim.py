"""Simulator throughput in vehicle-steps per second (one RK4 plant step of one
vehicle, with its controller tick when one is due), for N = 1, 1000 and 10,000,
beside a reference measured in the same run: the paper plant's RK4 step
alone, vectorised over the N vehicles in numpy (no controller, no noise, a
fixed hover command) — a lower bound on what the same loop costs in numpy.

Run: .venv/bin/python bench/bench_sim.py
"""

from __future__ import annotations

import time

import numpy as np

from osampc import _native as nat
from osampc.scenario import load_scenario
from osampc.simulate import Simulator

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


def c_steps_per_second(scenario: str, n: int, ticks: int) -> float:
    sc = load_scenario(scenario)
    sim = Simulator(sc, n)
    start = time.perf_counter()
    sim.run(ticks, log=False)
    elapsed = time.perf_counter() - start
    return n * ticks * sc.simulation.plant_steps_per_tick / elapsed


def main() -> None:
    # In flight from the first tick (hover at 4 m with the paper's noise), so that
    # every N is timed on the same kind of ticks (none spent resting on the ground).
    hover = "scenarios/bench/hover-noise-paper.toml"
    rows = []
    for n, ticks in ((1, 40_000), (1000, 400), (10_000, 100)):
        c = c_steps_per_second(hover, n, ticks)
        ref = numpy_steps_per_second(n, 2_000 if n == 1 else ticks)
        rows.append((n, c, ref))
    print("Simulator throughput, vehicle-steps per second (this machine, this run)")
    print("  plant 'paper' (dt 10 ms) + OSA controller + noise, hovering, C loop; reference:")
    print("  numpy RK4 of the same plant, vectorised over N, no controller, no noise")
    for n, c, ref in rows:
        print(f"  N = {n:5d}: C {c:12.3e}   numpy plant-only {ref:12.3e}   ratio C/numpy = {c / ref:8.1f}")


if __name__ == "__main__":
    main()
