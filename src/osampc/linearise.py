"""The linearisation of the simulated closed loop about hover.

The closed loop (plant "paper" + a controller, as osampc.simulate runs it) is a map from the
state at one controller tick to the state at the next. linearise() settles the loop onto its
hover equilibrium, then takes central differences of that one-tick map: before each perturbed
tick the WHOLE simulation is restored from a snapshot (plant state, held command, noise and wind
streams, clock, and the controller struct byte for byte with ffi.memmove), so nothing but the
perturbed entry differs between the two ticks of a difference.

The state is the plant's x y z vx vy vz phi theta psi and the three Euler rates (sim.h; not the
unused slot A3, not the rotor speeds, which the paper plant takes from the held command), then
the controller's integrator states:
  OSA:    e_z0 (when the altitude integral, law 2b, is on);
  PID:    i_z, i_att[0..2], and i_pos[k] for each k with pos_ki[k] > 0;
  SE(3):  i_pos[k] for each k with ki[k] > 0.

Linearisation.poles(names) gives the continuous poles log(eig) / dt of the sub-block of those
states (or of the whole map): the poles of the sampled loop, which approach the continuous
design as dt -> 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import _native as nat
from .scenario import Scenario, parse_scenario
from .simulate import Controller, OsaControl, Simulator

# Plant state slots (sim.h's OSA_S_*, paper plant) and their names (as the log columns).
_L = nat.lib
PLANT_STATES = (("x", _L.OSA_S_X), ("y", _L.OSA_S_Y), ("z", _L.OSA_S_Z),
                ("vx", _L.OSA_S_VX), ("vy", _L.OSA_S_VY), ("vz", _L.OSA_S_VZ),
                ("phi", _L.OSA_S_A0), ("theta", _L.OSA_S_A1), ("psi", _L.OSA_S_A2),
                ("phi_dot", _L.OSA_S_R0), ("theta_dot", _L.OSA_S_R1), ("psi_dot", _L.OSA_S_R2))


@dataclass(frozen=True)
class Linearisation:
    """One-tick map Phi of the simulated closed loop about hover: x(k+1) - x* = Phi (x(k) - x*),
    over the states `names`, with the controller period dt [s]."""

    names: tuple[str, ...]
    phi: np.ndarray
    dt: float

    def index(self, names: Sequence[str] | None = None) -> list[int]:
        if names is None:
            return list(range(len(self.names)))
        unknown = [n for n in names if n not in self.names]
        if unknown:
            raise KeyError(f"no state {unknown} in the linearisation (states: {self.names})")
        return [self.names.index(n) for n in names]

    def block(self, names: Sequence[str] | None = None) -> np.ndarray:
        """The sub-block of Phi on the states `names` (all of them if None)."""
        k = self.index(names)
        return self.phi[np.ix_(k, k)]

    def poles(self, names: Sequence[str] | None = None) -> np.ndarray:
        """Continuous poles log(eig) / dt of the sub-block on `names` (the whole map if None),
        sorted (np.sort_complex)."""
        lam = np.linalg.eigvals(self.block(names)).astype(complex)
        return np.sort_complex(np.log(lam) / self.dt)


def _controller_struct(sim: Simulator):
    """Pointer to vehicle 0's controller struct."""
    ctl = sim.controller
    if isinstance(ctl, OsaControl):
        return sim.controllers + 0
    arr = getattr(ctl, "controllers", None)
    if arr is None:
        raise TypeError(f"{ctl}: only OSA and the C baselines keep their state in a C "
                        "struct that can be linearised")
    return arr + 0


def integrator_entries(ctrl) -> list[tuple[str, str, int | None]]:
    """(state name, struct field, index or None) of a controller's integrator states."""
    kind = nat.ffi.typeof(ctrl).item.cname
    if kind == "osa_controller":
        return [("e_z0", "e_z0", None)] if ctrl.p.integral else []
    if kind == "osa_pid_controller":
        out = [("i_z", "i_z", None)] + [(f"i_att[{k}]", "i_att", k) for k in range(3)]
        return out + [(f"i_pos[{k}]", "i_pos", k) for k in range(2) if ctrl.p.pos_ki[k] > 0]
    if kind == "osa_se3_controller":
        return [(f"i_pos[{k}]", "i_pos", k) for k in range(3) if ctrl.p.ki[k] > 0]
    raise TypeError(f"no integrator states known for {kind}")


def _get(ctrl, field: str, k: int | None) -> float:
    v = getattr(ctrl, field)
    return float(v if k is None else v[k])


def _add(ctrl, field: str, k: int | None, d: float) -> None:
    if k is None:
        setattr(ctrl, field, getattr(ctrl, field) + d)
    else:
        getattr(ctrl, field)[k] += d


def linearise(sc: Scenario, controller: Controller | None = None, settle_ticks: int = 0,
              eps: float = 1e-6) -> Linearisation:
    """Linearise the closed loop of scenario sc (plant "paper"; a hover: no wind, no noise,
    a constant setpoint at the initial position) with `controller` (None = OSA with the
    scenario's [controller]; or a C baseline of osampc.baselines) about the state it reaches
    after settle_ticks ticks. eps: the central-difference step on every entry."""
    if sc.simulation.plant != "paper":
        raise ValueError('linearise needs plant "paper" (Euler-angle state)')
    sim = Simulator(sc, 1, controller=controller)
    if settle_ticks > 0:
        sim.run(int(settle_ticks), log=False)
    ctrl = _controller_struct(sim)
    size = nat.ffi.sizeof(nat.ffi.typeof(ctrl).item)
    ctrl0 = nat.ffi.new("char[]", size)
    nat.ffi.memmove(ctrl0, ctrl, size)
    arrays = (sim.state, sim.u_hold, sim.rng, sim.wind_state, sim.wind_rng)
    saved = [a.copy() for a in arrays]
    t0, tick0 = sim.sim.t, sim.sim.tick
    ints = integrator_entries(ctrl)
    names = tuple(n for n, _ in PLANT_STATES) + tuple(n for n, _, _ in ints)
    slots = [k for _, k in PLANT_STATES]
    n = len(names)

    def restore():
        nat.ffi.memmove(ctrl, ctrl0, size)
        for a, s in zip(arrays, saved):
            a[:] = s
        sim.sim.t, sim.sim.tick = t0, tick0

    def read() -> np.ndarray:
        return np.array([sim.state[k] for k in slots] + [_get(ctrl, f, k) for _, f, k in ints])

    def tick(j: int, d: float) -> np.ndarray:
        restore()
        if j < len(slots):
            sim.state[slots[j]] += d
        else:
            _, f, k = ints[j - len(slots)]
            _add(ctrl, f, k, d)
        sim.run(1, log=False)
        return read()

    phi = np.empty((n, n))
    for j in range(n):
        phi[:, j] = (tick(j, eps) - tick(j, -eps)) / (2.0 * eps)
    restore()
    return Linearisation(names, phi, float(sc.simulation.dt_control))


def hover_scenario(sc: Scenario, dt: float, settle_s: float = 30.0) -> Scenario:
    """sc's vehicle and [controller] hovering at its first setpoint: plant "paper", no ground,
    no payload, no wind, no noise, one setpoint, plant and controller both at period dt."""
    d = sc.model_dump()
    sp = sc.setpoints[0]
    pos = [sp.x, sp.y, sp.z]
    d["name"] = f"{sc.name or 'scenario'}-hover"
    d["description"] = f"hover of {sc.name or 'the scenario'} at {pos} for the linearisation"
    d["simulation"].update(plant="paper", dt_plant=dt, dt_control=dt, ground=False,
                           duration=max(settle_s, 1.0))
    d["vehicle"]["initial_position"] = pos
    d["vehicle"]["initial_yaw"] = sp.yaw
    d["payload"] = {}
    d["wind"] = {"model": "none"}
    d["noise"] = {"variance": 0.0}
    d["setpoints"] = [{"t": 0.0, "x": sp.x, "y": sp.y, "z": sp.z, "yaw": sp.yaw}]
    return parse_scenario(d, f"{d['name']} (derived)")


def relative_difference(found, reference) -> float:
    """max over the reference poles of |p - e| / |e|, each e matched to its nearest p (a pole
    matched once)."""
    found = [complex(p) for p in found]
    worst = 0.0
    for e in sorted((complex(x) for x in reference), key=abs):
        k = int(np.argmin([abs(p - e) for p in found]))
        worst = max(worst, abs(found.pop(k) - e) / abs(e))
    return worst
