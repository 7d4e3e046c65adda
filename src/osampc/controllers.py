"""The controller registry: every controller osampc can fly, by name, once.

`osampc run --controller NAME`, `osampc compare --controllers NAME ...`, `osampc controllers`
and the controller table of docs/benchmarks.md read this table; a name means the same
controller everywhere. Each entry says which loop the controller runs in:

- "C": a C controller the simulator calls directly (OSA and the C baselines).
- "Python": a Python object called back from the C loop every tick through a cffi callback
  (python_callback below; slower, and its compute time includes the call).

A Python controller implements (duck-typed):

    reset(sc: Scenario) -> None
    update(t, meas, setpoint, dt) -> (U[4], ref[6], extra)

meas = (x, y, z, vx, vy, vz, phi, theta, psi, phi_dot, theta_dot, psi_dot) with noise;
setpoint = (x, y, z, yaw) of the scenario at t; ref = the filtered reference the controller
tracks (x, y, z) and the attitude references it used (phi, theta, psi), for the log;
extra = {"U_free", "e_z0", "status"} for the log (each optional). U is applied as returned
(the controller clamps it to its own box). docs/controller-interface.md has the C side.

Every controller gets the scenario's nominal model, U box and reference filters; none knows
the payload or the wind.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import ControllerUnavailableError, UnknownControllerError

C_LOOP, PYTHON_LOOP = "C", "Python"

# `osampc run` without --controller: the controller the scenario file configures.
SCENARIO = "scenario"


@dataclass(frozen=True)
class ControllerSpec:
    name: str
    loop: str            # C_LOOP or PYTHON_LOOP
    description: str     # one line
    needs: str           # where its gains come from, optional packages
    build: Callable      # (scenario) -> (scenario to simulate, simulate.Controller or None)


def osa_scenario(sc, integral: bool, rotor: bool = False):
    """The scenario with OSA's law 2a (integral = False) or 2b, box or rotor constraints."""
    alt = sc.controller.altitude.model_copy(update={"integral": integral})
    upd = {"altitude": alt, "constraints": "rotor" if rotor else "box"}
    return sc.model_copy(update={"controller": sc.controller.model_copy(update=upd)})


def _osa(integral: bool, rotor: bool = False):
    def build(sc):
        from .simulate import OsaControl  # noqa: PLC0415 (the C library loads on demand)
        return osa_scenario(sc, integral, rotor), OsaControl(via_fn=True)
    return build


def _scenario_own(sc):
    return sc, None  # simulate's default: OSA with the scenario's [controller] as written


def _pid(sc):
    from .baselines.pid import PidControl  # noqa: PLC0415
    return sc, PidControl()


def _se3(variant: str, name: str):
    def build(sc):
        from .baselines.se3 import Se3Control  # noqa: PLC0415
        return sc, Se3Control(variant, name=name)
    return build


def _lqr(sc):
    from .baselines.lqr_c import LqrControl  # noqa: PLC0415
    return sc, LqrControl()


def on_estimate(sc):
    """sc with its [estimator] turned on (its tuning as the file gives it, else the core's
    defaults), for a controller whose law reads the disturbance estimate; a scenario that
    turns it on itself is returned as it is. Without it the estimate is zero and
    lqr-flight would fly as lqr (docs/decisions.md, "The flight controllers bring their
    estimator")."""
    if sc.estimator.enabled:
        return sc
    from .scenario import parse_scenario  # noqa: PLC0415
    data = sc.model_dump()
    data["estimator"] = {**data["estimator"], "enabled": True}
    # the checks an estimator adds (the IMU's noise, the position latency), by field name
    return parse_scenario(data, f"{sc.name or 'the scenario'} with [estimator] enabled = true "
                                "(osa-flight and lqr-flight fly on the estimate)")


def _osa_flight(sc):
    from .flight import OsaTunedControl  # noqa: PLC0415
    return osa_scenario(on_estimate(sc), True, rotor=True), OsaTunedControl()


def _lqr_flight(sc):
    from .baselines.lqr_c import LqrControl  # noqa: PLC0415
    return on_estimate(sc), LqrControl(name="lqr-flight", disturbance_ff=True)


def _nmpc(sc):
    try:  # nmpc.py imports both where it uses them: ask for them here, before the run
        import casadi  # noqa: F401, PLC0415 (the optimiser)
        import control  # noqa: F401, PLC0415 (its terminal cost: python-control's LQR)

        from .baselines.nmpc import NmpcController  # noqa: PLC0415
    except ImportError as exc:
        raise ControllerUnavailableError(f"nmpc needs CasADi and python-control ({exc}); "
                                         "pip install 'osampc[test]'") from exc
    from .simulate import PythonController  # noqa: PLC0415
    return sc, python_callback(NmpcController(), sc, PythonController)


REGISTRY: dict[str, ControllerSpec] = {s.name: s for s in (
    ControllerSpec(SCENARIO, C_LOOP, "OSA as the scenario's [controller] configures it "
                   "(law, constraints): `osampc run` without --controller",
                   "the scenario file", _scenario_own),
    ControllerSpec("osa", C_LOOP, "OSA closed form, law 2a (no integral), box constraints",
                   "the scenario's [controller] gains", _osa(False)),
    ControllerSpec("osa-integral", C_LOOP, "OSA law 2b (altitude integral, anti-windup), "
                   "box constraints", "the scenario's [controller] gains", _osa(True)),
    ControllerSpec("osa-rotor", C_LOOP, "OSA law 2b with the exact rotor-space QP "
                   "(omega_min² ≤ ω² ≤ omega_max²)", "the scenario's [controller] gains",
                   _osa(True, rotor=True)),
    ControllerSpec("pid", C_LOOP, "cascaded PID with anti-windup",
                   "`baselines/gains/pid.toml`", _pid),
    ControllerSpec("se3", C_LOOP, "geometric SE(3), Lee et al. 2010 (no integral)",
                   "`baselines/gains/se3.toml`", _se3("se3", "se3")),
    ControllerSpec("se3-integral", C_LOOP, "SE(3) with an altitude integral",
                   "`baselines/gains/se3.toml`", _se3("se3_integral", "se3-integral")),
    ControllerSpec("lqr", C_LOOP, "LQR with altitude integral on the hover linearisation "
                   "(tilt-limited as OSA: [controller.position] max_tilt)",
                   "`baselines/gains/lqr.toml`, procedure in `src/osampc/baselines/lqr.py`; "
                   "K scaled to the scenario's vehicle (the same poles); the integral's "
                   "anti-windup switch and clamp from the scenario's [controller.altitude], "
                   "as OSA's", _lqr),
    ControllerSpec("osa-flight", C_LOOP, "OSA law 2b, rotor mode with prioritized allocation "
                   "(a share of roll/pitch > thrust > roll/pitch > yaw; [controller] yaw_share "
                   "puts a share of yaw before the thrust), offset-free prediction "
                   "from the disturbance estimate (the scenario's [estimator], turned on if "
                   "the file leaves it off), altitude before the lateral tilt "
                   "([controller.position] lateral_margin)",
                   "`osampc tune` weights for the LQR's poles (model.md §2i)", _osa_flight),
    ControllerSpec("lqr-flight", C_LOOP, "the LQR with the disturbance estimate as "
                   "feed-forward (the [estimator] turned on as for osa-flight)",
                   "`baselines/gains/lqr.toml`, scaled as lqr's", _lqr_flight),
    ControllerSpec("nmpc", PYTHON_LOOP, "CasADi multiple shooting, N = 20 × 0.05 s, RK4, "
                   "IPOPT warm-started, rotor limits as constraints, disturbance observer on "
                   "altitude", "CasADi; LQR weights, `src/osampc/baselines/nmpc.py`", _nmpc),
)}

NAMES = tuple(REGISTRY)
# What `compare --controllers all` flies: every named law (the scenario's own is one of them).
BENCHMARK = tuple(n for n in NAMES if n != SCENARIO)
OSA_FAMILY = ("osa", "osa-integral", "osa-rotor", "osa-flight")


def spec(name: str) -> ControllerSpec:
    try:
        return REGISTRY[name]
    except KeyError:
        raise UnknownControllerError(f"unknown controller {name!r}; known: "
                                     f"{', '.join(NAMES)}") from None


def build(name: str, sc):
    """(scenario to simulate, simulate.Controller or None = the scenario's OSA) for name."""
    return spec(name).build(sc)


def python_callback(ctl, sc, base):
    """A Python controller (module docstring) as a simulate.PythonController (base)."""

    class Adapter(base):
        name = getattr(ctl, "name", "python")

        def reset(self, sim):
            ctl.reset(sc)
            self.k = 0

        def update(self, vehicle, m, sp, dt, out):
            meas = np.array([*m.pos, *m.vel, *m.euler, *m.euler_rate], dtype=np.float64)
            spv = (sp.pos[0], sp.pos[1], sp.pos[2], sp.yaw)
            U, ref, extra = ctl.update(self.k * dt, meas, spv, dt)
            self.k += 1
            for i in range(4):
                out.U[i] = float(U[i])
                out.U_free[i] = float(extra.get("U_free", U)[i])
            for i in range(3):
                out.ref_pos[i] = float(ref[i])
                out.ref_euler[i] = float(ref[3 + i])
            out.e_z0 = float(extra.get("e_z0", 0.0))
            return int(extra.get("status", 0))

    return Adapter()


def markdown_table(names=NAMES) -> str:
    """The controller table of README.md, docs/benchmarks.md, `osampc controllers --markdown`."""
    lines = ["| controller | loop | what | tuning |", "|---|---|---|---|"]
    lines += [f"| {s.name} | {s.loop} | {s.description} | {s.needs} |"
              for s in (REGISTRY[n] for n in names)]
    return "\n".join(lines)
