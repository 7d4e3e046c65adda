"""A closed loop in Python, test code: the plant "paper" of model.md §1a, stepped
exactly as sim/src/sim.c and sim/src/plant_paper.c do (fixed-step RK4 at
dt_plant, zero-order hold of U over plant_steps_per_tick steps, the ground rule
of plant_paper.c, wind model.md §1c, payload L(t)), driven by a controller with the
Python-controller interface of osampc.controllers' docstring.

Why it exists: an independent statement of the paper plant in Python, which
must match the C loop bit for bit (test_compare_baselines.py). It only knows
the "paper" plant and the wind models of `wind_function`.

The log has the columns of _native.LOG_COLUMNS but for the last, rotor_excess
(U*_free = U, e_z0 = 0, status = 0 unless the controller offers them), plus
"compute_s": the wall time of each controller update (time.perf_counter around
the call).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from osampc import _native as nat
from osampc.controllers import osa_scenario
from osampc.params import osa_params
from osampc.scenario import Scenario

LOG_COLUMNS = (*nat.LOG_COLUMNS[:nat.LOG_INDEX["rotor_excess"]], "compute_s")
LOG_INDEX = {n: k for k, n in enumerate(LOG_COLUMNS)}


class OsaTick:
    """OSA (C core, osa_update through the cffi binding) for this loop."""

    def __init__(self, integral: bool, rotor: bool = False):
        self.integral, self.rotor = integral, rotor

    def reset(self, sc) -> None:
        p = osa_params(osa_scenario(sc, self.integral, self.rotor))
        self.c = nat.Controller(p)
        self.c.reset(sc.vehicle.initial_position, sc.vehicle.initial_yaw)

    def update(self, t, m, sp, dt):
        st, o = self.c.update(m[0:3], m[3:6], m[6:9], m[9:12], sp[0:3], sp[3], dt)
        ref = (o.ref_pos[0], o.ref_pos[1], o.ref_pos[2], o.ref_euler[0], o.ref_euler[1],
               o.ref_euler[2])
        return list(o.U), ref, {"U_free": list(o.U_free), "e_z0": o.e_z0, "status": st}


def wind_paper(t: float) -> tuple[float, float, float]:
    """model.md §1c (same as sim/src/wind.c)."""
    gust = 0.5 * ((1.0 if t >= 0.0 else 0.0) - (1.0 if t - 4.0 >= 0.0 else 0.0))
    s4 = 0.1 * math.sin(4.0 * math.pi * t)
    return (gust + 0.01 * math.sin(math.pi * t / 10.0), gust + s4,
            s4 + 2.0 * math.cos(math.pi * t / 10.0))


def wind_function(sc: Scenario):
    """The scenario's wind force F(t) (world frame [N], already scaled), for the
    models this loop knows; others are a ValueError."""
    model = sc.wind.model
    scale = sc.wind.scale
    if model == "none":
        return lambda t: (0.0, 0.0, 0.0)
    if model == "paper":
        return lambda t: tuple(scale * f for f in wind_paper(t))
    raise ValueError(f'the Python reference loop has no wind model "{model}"')


class PaperPlant:
    """model.md §1a with the ground rule and payload of plant_paper.c; state layout of sim.h."""

    def __init__(self, sc: Scenario):
        if sc.simulation.plant != "paper":
            raise ValueError("the Python reference loop only has the \"paper\" plant")
        v = sc.vehicle
        self.M, self.g = v.mass, v.gravity
        self.Ix, self.Iy, self.Iz = v.inertia
        self.Jr, self.l = v.rotor_inertia, v.arm_length
        self.alpha, self.beta = v.thrust_factor, v.drag_factor
        self.eps = v.wind_arm
        self.ground = sc.simulation.ground
        self.payload = sc.payload_weight
        rt = sc.payload.release_time
        self.release = math.inf if rt is None else rt
        self.wind = wind_function(sc)
        self.x = np.zeros(17)
        self.x[0:3] = v.initial_position
        self.x[8] = v.initial_yaw
        self.u_hold = np.zeros(4)
        if not (self.ground and not v.initial_position[2] > 0.0):
            self.u_hold[0] = self.M * self.g + self.L(0.0)
            self.x[13:17] = self.rotors(self.u_hold)

    def L(self, t: float) -> float:
        return self.payload if t < self.release else 0.0

    def w_sq(self, U) -> tuple[float, float, float, float]:
        S, D = U[0] / self.alpha, U[3] / self.beta
        s13, s24 = 0.5 * (S - D), 0.5 * (S + D)
        d31, d42 = U[2] / self.alpha, U[1] / self.alpha
        return 0.5 * (s13 - d31), 0.5 * (s24 - d42), 0.5 * (s13 + d31), 0.5 * (s24 + d42)

    def rotors(self, U) -> np.ndarray:
        return np.array([math.sqrt(w) if w > 0.0 else 0.0 for w in self.w_sq(U)])

    def rhs(self, t, L, U, Om, x):
        phi, th, psi = x[6], x[7], x[8]
        dphi, dth, dpsi = x[9], x[10], x[11]
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
        cp, sp = math.cos(psi), math.sin(psi)
        F = self.wind(t)
        # body-frame wind force: R^T F, R = Rz Ry Rx
        R00, R01, R02 = cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf
        R10, R11, R12 = sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf
        R20, R21 = -st, ct * sf
        Fb0 = R00 * F[0] + R10 * F[1] + R20 * F[2]
        Fb1 = R01 * F[0] + R11 * F[1] + R21 * F[2]
        tau0, tau1 = self.eps * Fb1, -self.eps * Fb0
        M, Ix, Iy, Iz, Jr, l = self.M, self.Ix, self.Iy, self.Iz, self.Jr, self.l
        d = np.empty(17)
        d[0:3] = x[3:6]
        d[3] = (cf * st * cp + sf * sp) * U[0] / M + F[0] / M
        d[4] = (cf * st * sp - sf * cp) * U[0] / M + F[1] / M
        d[5] = cf * ct * U[0] / M - self.g - L / M + F[2] / M
        d[6], d[7], d[8] = dphi, dth, dpsi
        d[9] = dth * dpsi * (Iy - Iz) / Ix - (Jr / Ix) * dth * Om + (l / Ix) * U[1] + tau0 / Ix
        d[10] = dphi * dpsi * (Iz - Ix) / Iy + (Jr / Iy) * dphi * Om + (l / Iy) * U[2] + tau1 / Iy
        d[11] = dphi * dth * (Ix - Iy) / Iz + U[3] / Iz
        d[12:17] = 0.0
        return d

    def step(self, t: float, dt: float, U) -> None:
        x = self.x
        om = self.rotors(U)
        x[13:17] = om
        Om = om[0] - om[1] + om[2] - om[3]
        L = self.L(t)
        k1 = self.rhs(t, L, U, Om, x)
        if self.ground and x[2] <= 0.0 and x[5] <= 0.0 and k1[5] <= 0.0:
            x[2] = 0.0
            x[3:6] = 0.0
            x[9:12] = 0.0
            return
        k2 = self.rhs(t + 0.5 * dt, L, U, Om, x + 0.5 * dt * k1)
        k3 = self.rhs(t + 0.5 * dt, L, U, Om, x + 0.5 * dt * k2)
        k4 = self.rhs(t + dt, L, U, Om, x + dt * k3)
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if self.ground and x[2] < 0.0:
            x[2] = 0.0
            if x[5] < 0.0:
                x[5] = 0.0


@dataclass
class LoopResult:
    log: np.ndarray          # (n_ticks, len(LOG_COLUMNS))
    wall_time_s: float

    def column(self, name: str) -> np.ndarray:
        return self.log[:, LOG_INDEX[name]]

    def columns(self) -> dict[str, np.ndarray]:
        return {n: self.log[:, k] for k, n in enumerate(LOG_COLUMNS)}


def run_loop(sc: Scenario, controller, seed: int | None = None,
             duration: float | None = None) -> LoopResult:
    """Closed loop of controller on the scenario's paper plant; one log row per tick.

    Noise: 12 independent N(0, sigma_k^2) per tick from numpy's default_rng(seed),
    drawn for every tick whatever the controller, so all controllers see the same
    noise sequence for a seed."""
    start = time.perf_counter()
    s = sc.simulation
    dt_p, steps = s.plant_dt, s.plant_steps_per_tick
    period = steps * dt_p
    n = int(round((s.duration if duration is None else duration) / s.dt_control))
    plant = PaperPlant(sc)
    sigma = np.array(sc.noise.sigmas())
    rng = np.random.default_rng(s.seed if seed is None else seed)
    noise = rng.standard_normal((n, 12)) * sigma
    sp_t = np.array([p.t for p in sc.setpoints])
    sp_v = np.array([[p.x, p.y, p.z, p.yaw] for p in sc.setpoints])
    controller.reset(sc)
    log = np.zeros((n, len(LOG_COLUMNS)))
    for k in range(n):
        t = k * period
        x = plant.x
        sp = sp_v[max(0, int(np.searchsorted(sp_t, t + 1e-12, side="right")) - 1)]
        meas = np.concatenate([x[0:12]]) + noise[k]
        t0 = time.perf_counter()
        out = controller.update(t, meas, sp, period)
        dt_c = time.perf_counter() - t0
        U, ref = out[0], out[1]
        extra = out[2] if len(out) > 2 else {}
        U = np.asarray(U, dtype=np.float64)
        row = log[k]
        row[0] = t
        row[1:13] = x[0:12]
        row[13:19] = ref
        row[19:23] = U
        row[23:27] = x[13:17]
        row[27] = plant.L(t)
        row[28:31] = plant.wind(t)
        row[31:35] = extra.get("U_free", U)
        row[35] = extra.get("e_z0", 0.0)
        row[36] = extra.get("status", 0)
        row[37] = dt_c
        plant.u_hold = U
        for j in range(steps):
            plant.step(t + j * dt_p, dt_p, U)
    return LoopResult(log, time.perf_counter() - start)
