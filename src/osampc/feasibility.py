"""Feasibility of a scenario before any run (model.md §4, issue 2).

The paper's mission asks for a hover that its own bounds forbid: with the
6 N payload the weight is M g + L = 12.38 N but U1_max = 12 N. This module
says so in plain words from the scenario alone, without a simulation:

  1. hover thrust with the heaviest payload, M g + L, against U1_max;
  2. the same in the wind's worst case: M g + L(t) - F_z(t), maximised over the
     run with the payload carried until its release (F_z of model.md §1c, z up, so
     a negative F_z pushes the vehicle down and adds to the thrust needed);
  3. and 4. the rotor speed each of these thrusts needs at hover,
     omega = sqrt(U1 / (4 alpha)), against the plant's omega_max.

Only the vertical balance is checked: tilting to move sideways needs more
thrust still, so "feasible" here is necessary, not sufficient.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from . import wind
from .certificate import N_SIGMA  # also the turbulence's bound here
from .scenario import Scenario


@dataclass
class Check:
    name: str
    ok: bool
    needed: float
    available: float
    unit: str
    message: str


@dataclass
class FeasibilityReport:
    checks: list[Check] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        return all(c.ok for c in self.checks)

    @property
    def verdict(self) -> str:
        return "feasible" if self.feasible else "infeasible"

    def lines(self) -> list[str]:
        return [c.message for c in self.checks]

    def to_dict(self) -> dict:
        return {"feasible": self.feasible, "verdict": self.verdict,
                "checks": [asdict(c) for c in self.checks]}


def _worst_wind_load(sc: Scenario) -> tuple[float, float | None]:
    """Max over the run of L(t) - F_z(t) and the time where it occurs, with F_z the wind
    the simulator applies (wind.py: sampled every 1 ms, plus the release instant and a
    gust's peak). Turbulence has no maximum: its F_z is taken at -N_SIGMA sigma
    throughout, and the time is None."""
    t = wind.wind_times(sc)
    load = np.full_like(t, sc.payload_weight)
    if sc.payload.release_time is not None:
        load[t >= sc.payload.release_time] = 0.0
    if not wind.deterministic(sc):
        return float(np.max(load) + wind.turbulence_bound(sc, N_SIGMA)[2]), None
    total = load - wind.wind_force(sc, t)[:, 2]
    k = int(np.argmax(total))
    return float(total[k]), float(t[k])


def check_feasibility(sc: Scenario) -> FeasibilityReport:
    v = sc.vehicle
    U1_max = sc.controller.U_max[0]
    Mg = v.mass * v.gravity
    L = sc.payload_weight
    carried = L > 0 and (sc.payload.release_time is None
                         or sc.payload.release_time > 0)
    L_hover = L if carried else 0.0
    hover = Mg + L_hover
    what = f"with the {L_hover:.2f} N payload" if L_hover > 0 else "without payload"
    report = FeasibilityReport()

    ok = hover <= U1_max
    if ok:
        msg = (f"hover thrust {what}: M g + L = {hover:.2f} N <= U1_max = {U1_max:.2f} N: feasible")
    else:
        msg = (f"INFEASIBLE: hover {what} needs M g + L = {Mg:.2f} + {L_hover:.2f} = {hover:.2f} N "
               f"of thrust, but U1_max = {U1_max:.2f} N ({U1_max:.2f} N < {hover:.2f} N): the "
               "vehicle cannot hold its altitude while it carries the payload")
    report.checks.append(Check("hover_thrust", ok, hover, U1_max, "N", msg))

    extra, t_worst = _worst_wind_load(sc)
    worst = Mg + max(extra, L_hover)
    if sc.wind.model != "none":
        ok = worst <= U1_max
        when = (f"at t = {t_worst:.2f} s" if t_worst is not None
                else f"with the turbulence at {N_SIGMA:g} sigma pushing down")
        detail = f"worst case with the wind {when} (M g + L - F_z = {worst:.2f} N)"
        if ok:
            msg = f"{detail} <= U1_max = {U1_max:.2f} N: feasible"
        else:
            msg = (f"INFEASIBLE in the wind: {detail} exceeds U1_max = {U1_max:.2f} N "
                   f"({U1_max:.2f} N < {worst:.2f} N): the gusts push the vehicle down")
        report.checks.append(Check("wind_worst_thrust", ok, worst, U1_max, "N", msg))

    alpha = v.thrust_factor
    for name, thrust, label in (("hover_rotor_speed", hover, f"hover {what}"),
                                ("wind_worst_rotor_speed", worst, "the wind's worst case")):
        if name == "wind_worst_rotor_speed" and sc.wind.model == "none":
            continue
        omega = math.sqrt(thrust / (4.0 * alpha))
        ok = omega <= v.omega_max
        if ok:
            msg = (f"rotor speed for {label}: {omega:.1f} rad/s <= omega_max = "
                   f"{v.omega_max:.1f} rad/s: feasible")
        else:
            msg = (f"INFEASIBLE: {label} needs rotor speeds of {omega:.1f} rad/s "
                   f"(U1 = {thrust:.2f} N over 4 rotors), above omega_max = {v.omega_max:.1f} rad/s")
        report.checks.append(Check(name, ok, omega, v.omega_max, "rad/s", msg))
    return report
