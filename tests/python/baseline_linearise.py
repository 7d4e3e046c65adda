"""Helpers of the baseline tests: finite-difference linearisation of the
simulated closed loop (plant "paper" + C baseline) about hover."""

from __future__ import annotations

import numpy as np

from osampc import _native as nat
from osampc.scenario import parse_scenario
from osampc.simulate import Simulator

PLANT_IDX = [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 11, 12]  # x..vz, phi, theta, psi, rates (not A3, rotors)


def hover_scenario(dt: float = 0.001, z0: float = 2.0):
    return parse_scenario({
        "simulation": {"plant": "paper", "duration": 1.0, "dt_plant": dt, "dt_control": dt,
                       "ground": False},
        "vehicle": {"initial_position": [0.0, 0.0, z0]},
        "setpoints": [{"t": 0.0, "z": z0}],
    })


def integrator_slots(ctrl):
    """(getter, setter) pairs of a baseline controller's integrator states."""
    slots = []
    if isinstance(ctrl, nat.OsaPidController):
        slots.append(("i_z", None))
        slots += [("i_att", k) for k in range(3)]
        slots += [("i_pos", k) for k in range(2) if ctrl.p.pos_ki[k] > 0]
    else:
        slots += [("i_pos", k) for k in range(3) if ctrl.p.ki[k] > 0]
    return slots


def _get(ctrl, slot):
    name, k = slot
    return float(getattr(ctrl, name)) if k is None else float(getattr(ctrl, name)[k])


def _set(ctrl, slot, v):
    name, k = slot
    if k is None:
        setattr(ctrl, name, v)
    else:
        getattr(ctrl, name)[k] = v


def closed_loop_poles(controller, dt: float = 0.001, eps: float = 1e-6) -> np.ndarray:
    """Continuous-time poles log(eig(Phi)) / dt of the one-tick closed-loop map."""
    sc = hover_scenario(dt)
    sim = Simulator(sc, 1, controller=controller)
    ctrl = controller.controllers[0]
    slots = integrator_slots(ctrl)
    x0 = sim.state.copy()
    n = len(PLANT_IDX) + len(slots)

    def step(dx):
        sim.state[:] = x0
        for j, k in enumerate(PLANT_IDX):
            sim.state[k] += dx[j]
        for j, s in enumerate(slots):
            _set(ctrl, s, dx[len(PLANT_IDX) + j])
        sim.run(1, log=False)
        out = np.array([sim.state[k] for k in PLANT_IDX] + [_get(ctrl, s) for s in slots])
        out[:len(PLANT_IDX)] -= x0[PLANT_IDX]
        return out

    Phi = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = eps
        Phi[:, j] = (step(e) - step(-e)) / (2 * eps)
    return np.log(np.linalg.eigvals(Phi).astype(complex)) / dt
