"""The reference filters of model.md §2d in Python: the same arithmetic as
core/src/ref_filter.c, for the Python baselines (LQR, NMPC) and for the
reference every benchmark metric is computed against (osampc.compare)."""

from __future__ import annotations

import math

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .scenario import Scenario


class RefFilter:
    """model.md §2d: r'' = w^2 (target - r) - 2 zeta w r', advanced over each tick by
    its exact discretisation with the target held (the same arithmetic as
    core/src/ref_filter.c)."""

    def __init__(self, zeta: float, omega: float, value: float):
        self.zeta, self.omega = float(zeta), float(omega)
        self.value, self.rate = float(value), 0.0

    def accel(self, target: float) -> float:
        w = self.omega
        return w * w * (target - self.value) - 2.0 * self.zeta * w * self.rate

    def _decay_terms(self, dt: float) -> tuple[float, float]:
        z, w = self.zeta, self.omega
        if z < 1.0:
            nu = w * math.sqrt((1.0 - z) * (1.0 + z))
            y, E = nu * dt, math.exp(-z * w * dt)
            return E * math.cos(y), (E * math.sin(y) / nu if y > 0.0 else E * dt)
        if z > 1.0:
            root = math.sqrt((z - 1.0) * (z + 1.0))
            mu = w * root
            x = mu * dt
            if x <= 20.0:
                E = math.exp(-z * w * dt)
                ep, en = math.expm1(x), math.expm1(-x)
                return E * (1.0 + 0.5 * (ep + en)), (E * 0.5 * (ep - en) / mu if x > 0.0 else E * dt)
            a, b = math.exp(-w * dt / (z + root)), math.exp(-w * dt * (z + root))
            return 0.5 * (a + b), 0.5 * (a - b) / mu
        E = math.exp(-w * dt)
        return E, E * dt

    def step(self, target: float, dt: float) -> None:
        if self.omega <= 0.0:
            self.value, self.rate = float(target), 0.0
            return
        zw = self.zeta * self.omega
        e, v = self.value - target, self.rate
        Cs, Ss = self._decay_terms(dt)
        self.value = target + Cs * e + Ss * (zw * e + v)
        self.rate = Cs * v - Ss * (self.omega * self.omega * e + zw * v)


class References:
    """The four filters (x, y, z, yaw) of a scenario's [controller.reference]."""

    def __init__(self, sc: Scenario):
        ref = sc.controller.reference
        x0, y0, z0 = sc.vehicle.initial_position
        self.f = [RefFilter(ref.zeta_xy, ref.omega_xy, x0), RefFilter(ref.zeta_xy, ref.omega_xy, y0),
                  RefFilter(ref.zeta_z, ref.omega_z, z0),
                  RefFilter(ref.zeta_yaw, ref.omega_yaw, sc.vehicle.initial_yaw)]

    def targets(self, sp) -> list[float]:
        """The filters' targets for the set-point (x, y, z, yaw): the yaw the short
        way, the representative nearest the yaw filter (as osa_ref_targets)."""
        x, y, z, yaw = (float(s) for s in sp)
        turn = yaw - self.f[3].value
        if turn > math.pi or turn <= -math.pi:
            yaw = self.f[3].value + wrap_angle(turn)
        return [x, y, z, yaw]

    def read(self, sp) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pos/yaw, rate, acc) at this tick, each of 4 = (x, y, z, yaw)."""
        p = np.array([f.value for f in self.f])
        v = np.array([f.rate for f in self.f])
        a = np.array([f.accel(s) for f, s in zip(self.f, self.targets(sp))])
        return p, v, a

    def step(self, sp, dt) -> None:
        for f, s in zip(self.f, self.targets(sp)):
            f.step(s, dt)


def wrap_angle(a: float) -> float:
    """a to (-pi, pi], the arithmetic of osa_wrap_angle (core/include/osampc/angle.h)."""
    if a > math.pi or a <= -math.pi:
        a = math.fmod(a + math.pi, 2.0 * math.pi)
        if a <= 0.0:
            a += 2.0 * math.pi
        a -= math.pi
    return a
