"""A closed loop in Python for the benchmark (issue 5): the plant "paper" of
SPEC §1a, stepped exactly as sim/src/sim.c and sim/src/plant_paper.c do
(fixed-step RK4 at dt_plant, zero-order hold of U over plant_steps_per_tick
steps, the ground rule of plant_paper.c, wind SPEC §1c, payload L(t)), driven
by any controller object with the interface below.

Why it exists: it lets OSA (through the C core's osa_update, via ctypes) and
the Python baselines (LQR, NMPC) run in the same loop, with the same noise
draws, before the simulator's own controller-callback interface is there. It
is the benchmark's fallback loop, not a second simulator: it only knows the
"paper" plant and the wind models it is told about (`wind_force`).

Controller interface (duck-typed):

    reset(sc: Scenario) -> None
    update(t, meas, setpoint, dt) -> (U[4], ref[6])

meas = (x, y, z, vx, vy, vz, phi, theta, psi, phi_dot, theta_dot, psi_dot) with
noise; setpoint = (x, y, z, yaw) of the scenario at t; ref = the filtered
reference the controller tracks (x, y, z) and the attitude references it used
(phi, theta, psi), for the log. U is applied as returned (the controller
clamps it to its own box).

The log has the columns of _native.LOG_COLUMNS (U*_free = U, e_z0 = 0, status
= 0 unless the controller offers them) plus "compute_s": the wall time of each
controller update (time.perf_counter around the call).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .scenario import Scenario

LOG_COLUMNS = (
    "t",
    "x", "y", "z", "vx", "vy", "vz",
    "phi", "theta", "psi", "phi_dot", "theta_dot", "psi_dot",
    "x_ref", "y_ref", "z_ref", "phi_ref", "theta_ref", "psi_ref",
    "U1", "U2", "U3", "U4",
    "w1", "w2", "w3", "w4",
    "payload",
    "Fx", "Fy", "Fz",
    "U1_free", "U2_free", "U3_free", "U4_free",
    "e_z0",
    "status",
    "compute_s",
)
LOG_INDEX = {n: k for k, n in enumerate(LOG_COLUMNS)}


class RefFilter:
    """SPEC §2d: r'' = w^2 (target - r) - 2 zeta w r', one RK4 step per tick
    (the same arithmetic as core/src/ref_filter.c)."""

    def __init__(self, zeta: float, omega: float, value: float):
        self.zeta, self.omega = float(zeta), float(omega)
        self.value, self.rate = float(value), 0.0

    def _acc(self, target, r, v):
        return self.omega ** 2 * (target - r) - 2.0 * self.zeta * self.omega * v

    def accel(self, target: float) -> float:
        return self._acc(target, self.value, self.rate)

    def step(self, target: float, dt: float) -> None:
        r, v = self.value, self.rate
        h = 0.5 * dt
        k1r, k1v = v, self._acc(target, r, v)
        k2r, k2v = v + h * k1v, self._acc(target, r + h * k1r, v + h * k1v)
        k3r, k3v = v + h * k2v, self._acc(target, r + h * k2r, v + h * k2v)
        k4r, k4v = v + dt * k3v, self._acc(target, r + dt * k3r, v + dt * k3v)
        self.value = r + dt / 6.0 * (k1r + 2 * k2r + 2 * k3r + k4r)
        self.rate = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)


class References:
    """The four filters (x, y, z, yaw) of a scenario's [controller.reference]."""

    def __init__(self, sc: Scenario):
        ref = sc.controller.reference
        x0, y0, z0 = sc.vehicle.initial_position
        self.f = [RefFilter(ref.zeta_xy, ref.omega_xy, x0), RefFilter(ref.zeta_xy, ref.omega_xy, y0),
                  RefFilter(ref.zeta_z, ref.omega_z, z0),
                  RefFilter(ref.zeta_yaw, ref.omega_yaw, sc.vehicle.initial_yaw)]

    def read(self, sp) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pos/yaw, rate, acc) at this tick, each of 4 = (x, y, z, yaw)."""
        p = np.array([f.value for f in self.f])
        v = np.array([f.rate for f in self.f])
        a = np.array([f.accel(s) for f, s in zip(self.f, sp)])
        return p, v, a

    def step(self, sp, dt) -> None:
        for f, s in zip(self.f, sp):
            f.step(s, dt)


def mixer_matrix(alpha: float, beta: float) -> np.ndarray:
    """U = A w, w = omega^2 (SPEC §1): rotor 1 front, 2 right, 3 back, 4 left."""
    return np.array([[alpha, alpha, alpha, alpha],
                     [0.0, -alpha, 0.0, alpha],
                     [-alpha, 0.0, alpha, 0.0],
                     [-beta, beta, -beta, beta]])


def wind_paper(t: float) -> tuple[float, float, float]:
    """SPEC §1c (same as sim/src/wind.c)."""
    gust = 0.5 * ((1.0 if t >= 0.0 else 0.0) - (1.0 if t - 4.0 >= 0.0 else 0.0))
    s4 = 0.1 * math.sin(4.0 * math.pi * t)
    return (gust + 0.01 * math.sin(math.pi * t / 10.0), gust + s4,
            s4 + 2.0 * math.cos(math.pi * t / 10.0))


def wind_function(sc: Scenario):
    """The scenario's wind force F(t) (world frame [N], already scaled), for the
    models this loop knows; others raise NotImplementedError."""
    model = sc.wind.model
    scale = sc.wind.scale
    if model == "none":
        return lambda t: (0.0, 0.0, 0.0)
    if model == "paper":
        return lambda t: tuple(scale * f for f in wind_paper(t))
    raise NotImplementedError(f'the Python bench loop has no wind model "{model}"')


class PaperPlant:
    """SPEC §1a with the ground rule and payload of plant_paper.c; state layout of sim.h."""

    def __init__(self, sc: Scenario):
        if sc.simulation.plant != "paper":
            raise NotImplementedError("the Python bench loop only has the \"paper\" plant")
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
             duration: float | None = None, progress=None) -> LoopResult:
    """Closed loop of controller on the scenario's paper plant; one log row per tick.

    Noise: 12 independent N(0, sigma_k^2) per tick from numpy's default_rng(seed),
    drawn for every tick whatever the controller, so all controllers see the same
    noise sequence for a seed. progress(k) is called every 100 ticks."""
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
        if progress is not None and k % 100 == 99:
            progress(k + 1)
    return LoopResult(log, time.perf_counter() - start)
