"""The reference filters of SPEC §2d in Python: the same arithmetic as
core/src/ref_filter.c, for the Python baselines (LQR, NMPC) and for the
reference every benchmark metric is computed against (osampc.compare)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .scenario import Scenario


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
