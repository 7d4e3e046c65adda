"""OSA inside RotorPy 3.0.0 (`pip install osampc[rotorpy]`; docs/rotorpy.md).

  rotorpy_params(sc)      RotorPy's quad_params dict for a scenario's [vehicle]
  rotorpy_vehicle(sc)     a RotorPy Multirotor of that vehicle (aero off, no ground), stepping
                          like our rigid plant: one classic RK4 step per RotorPy step
  OSAController(sc)       RotorPy's controller interface, update(t, state, flat_output),
                          over our C core (osa_update through the cffi binding)
  SetpointTrajectory(sc)  a RotorPy trajectory of a scenario's [[setpoints]]

Conventions that make the two simulators agree (docs/decisions.md, "RotorPy"):
- Frames: both are world z up and body x forward, y left, z up; RotorPy's quaternion is
  [i, j, k, w] body->world, ours (w, x, y, z) body->world.
- Rotor order: RotorPy's r1..r4 are our rotors 1..4 (the rotor table of vehicle.h).
  RotorPy's yaw moment is +rotor_direction k_m w^2, ours -spin beta w^2 (spin +1 = CCW),
  so rotor_directions = -spin and k_m = beta (both N m s^2: a torque per w^2).
- RotorPy has no rotor inertia (no gyroscopic term), no payload and a fixed g: see
  rotorpy_params for what is refused and what is warned about.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.integrate import OdeSolver
from scipy.spatial.transform import Rotation

try:
    from rotorpy.vehicles.multirotor import Multirotor
except ImportError as exc:  # pragma: no cover - only without the extra
    raise ImportError(f"osampc.integrations.rotorpy needs RotorPy ({exc}): "
                      "pip install 'osampc[rotorpy]'") from exc

from .. import _native as nat
from ..params import osa_params, osa_sim_vehicle
from ..scenario import Scenario

# RotorPy divides by its motor time constant (rotor_accel = (cmd - w) / tau_m). A scenario
# without motor lag (motor_tau = 0) gets this placeholder in the params dict; the vehicle of
# rotorpy_vehicle() then sets the rotor speeds to the command before each step, so the lag
# term is exactly zero and the placeholder never acts.
INSTANT_MOTOR_TAU_PLACEHOLDER = 1.0e-3  # [s]

# Every key RotorPy's Environment (simulate.py, Plotter) reads from a controller's output.
CONTROL_KEYS = ("cmd_motor_speeds", "cmd_thrust", "cmd_moment", "cmd_q", "cmd_w", "cmd_v",
                "cmd_acc")


class RotorPyIntegrationError(ValueError):
    """A scenario that RotorPy cannot represent."""


def rotorpy_params(sc: Scenario) -> dict:
    """RotorPy's quad_params for sc's [vehicle] (the true plant), aerodynamics off.

    Rotor positions and spins come from our rotor table (vehicle.h through the binding),
    so the plus and X layouts keep their order 1..4. Refused: a payload (RotorPy has none).
    Warned: rotor_inertia > 0 (RotorPy has no rotor gyroscopic term, so the two plants differ
    by Omega x (0, 0, J_r Omega_r)). g is checked in rotorpy_vehicle (RotorPy fixes it)."""
    if _payload_amount(sc):
        raise RotorPyIntegrationError(
            "payload: RotorPy's Multirotor carries no payload; use a scenario without one")
    v = sc.vehicle
    if v.rotor_inertia > 0.0:
        warnings.warn(f"vehicle.rotor_inertia = {v.rotor_inertia}: RotorPy models no rotor "
                      "inertia, its vehicle omits the gyroscopic torque of the rotors",
                      stacklevel=2)
    vehicle = osa_sim_vehicle(sc)  # held: a field of a cdata does not keep its owner alive
    table = vehicle.rotor
    return {
        "mass": v.mass,
        "Ixx": v.inertia[0], "Iyy": v.inertia[1], "Izz": v.inertia[2],
        "Ixy": 0.0, "Iyz": 0.0, "Ixz": 0.0,  # our inertia is principal (diagonal)
        "num_rotors": nat.lib.OSA_N_ROTORS,
        "rotor_radius": 0.5 * v.arm_length,  # drawing only (RotorPy's animation)
        "rotor_pos": {f"r{i + 1}": np.array([table[i].x, table[i].y, 0.0])
                      for i in range(nat.lib.OSA_N_ROTORS)},
        "rotor_directions": np.array([-table[i].spin for i in range(nat.lib.OSA_N_ROTORS)]),
        "rI": np.zeros(3),
        # aerodynamics off: no parasitic drag, rotor drag, inflow, translational lift, flapping
        "c_Dx": 0.0, "c_Dy": 0.0, "c_Dz": 0.0,
        "k_d": 0.0, "k_z": 0.0, "k_h": 0.0, "k_flap": 0.0,
        "k_eta": v.thrust_factor,  # f = k_eta w^2        (our alpha)
        "k_m": v.drag_factor,      # yaw moment k_m w^2   (our beta)
        "tau_m": v.motor_tau if v.motor_tau > 0.0 else INSTANT_MOTOR_TAU_PLACEHOLDER,
        "rotor_speed_min": v.omega_min,
        "rotor_speed_max": v.omega_max,
        "motor_noise_std": 0.0,
    }


def _payload_amount(sc: Scenario) -> bool:
    pl = sc.payload
    return bool(pl.mass_kg) if pl.kind == "mass" else bool(pl.weight_N)


class ClassicRK4(OdeSolver):
    """One classic Runge-Kutta step over the whole interval, for scipy's solve_ivp: what our
    rigid plant does per plant step (sim/src/plant_rigid.c), so that a RotorPy step of
    1/sim_rate = dt_plant is the same scheme as ours. Pass as integrator_kwargs={"method":
    ClassicRK4} to a Multirotor; no dense output."""

    def __init__(self, fun, t0, y0, t_bound, vectorized=False, **_ignored):
        super().__init__(fun, t0, y0, t_bound, vectorized)

    def _step_impl(self):
        t, y, h = self.t, self.y, self.t_bound - self.t
        k1 = self.fun(t, y)
        k2 = self.fun(t + 0.5 * h, y + 0.5 * h * k1)
        k3 = self.fun(t + 0.5 * h, y + 0.5 * h * k2)
        k4 = self.fun(t + h, y + h * k3)
        self.y = y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        self.t = self.t_bound
        return True, None

    def _dense_output_impl(self):
        # solve_ivp asks for it only with dense_output=True, which RotorPy does not use
        raise RuntimeError("ClassicRK4 gives no dense output: call solve_ivp without "
                           "dense_output=True")


class InstantMotorMultirotor(Multirotor):
    """A Multirotor whose rotors reach the (clipped) commanded speed at once, as our plant's
    with motor_tau = 0: the rotor state is set to the command before each step, so RotorPy's
    (cmd - w) / tau_m is exactly zero over the step."""

    def _instant(self, state, control):
        cmd = np.clip(self.get_cmd_motor_speeds(state, control), self.rotor_speed_min,
                      self.rotor_speed_max)
        return {**state, "rotor_speeds": cmd}

    def step(self, state, control, t_step):
        return super().step(self._instant(state, control), control, t_step)

    def statedot(self, state, control, t_step):
        return super().statedot(self._instant(state, control), control, t_step)


def rotorpy_vehicle(sc: Scenario, integrator_kwargs: dict | None = None) -> Multirotor:
    """A RotorPy vehicle of sc's [vehicle] at its initial position and yaw, rotors at hover
    speed, commanded in motor speeds, aerodynamics and ground off.

    integrator_kwargs: None = one classic RK4 step per RotorPy step (our plant's scheme);
    else passed to scipy's solve_ivp as RotorPy does ({"method": "RK45"} is RotorPy's own
    default). motor_tau = 0 gives an InstantMotorMultirotor."""
    v = sc.vehicle
    sv = osa_sim_vehicle(sc)
    hover_w = nat.sim_mixer_inverse(sv, np.array([[v.mass * v.gravity, 0.0, 0.0, 0.0]]))[0]
    initial_state = {
        "x": np.array(v.initial_position, dtype=float),
        "v": np.zeros(3),
        "q": Rotation.from_euler("z", v.initial_yaw).as_quat(),  # [i, j, k, w]
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.sqrt(np.maximum(hover_w, 0.0)),
    }
    cls = InstantMotorMultirotor if v.motor_tau == 0.0 else Multirotor
    vehicle = cls(rotorpy_params(sc), initial_state=initial_state,
                  control_abstraction="cmd_motor_speeds", aero=False, enable_ground=False,
                  integrator_kwargs=({"method": ClassicRK4} if integrator_kwargs is None
                                     else integrator_kwargs))
    if vehicle.g != v.gravity:
        raise RotorPyIntegrationError(
            f"vehicle.gravity = {v.gravity}: RotorPy's Multirotor fixes g = {vehicle.g} m/s^2")
    return vehicle


def euler_zyx(q_ijkw: np.ndarray, body_rates: np.ndarray) -> tuple[list, list]:
    """RotorPy's attitude (quaternion [i, j, k, w] body->world, body rates p, q, r) -> our
    measurement: ZYX angles phi, theta, psi of R = Rz(psi) Ry(theta) Rx(phi) and their rates,
    d(phi, theta, psi)/dt = E(phi, theta)^-1 (p, q, r). The same equations as the simulator's
    measurement of its rigid plant (osa_plant_euler, sim/src/sim.c)."""
    qx, qy, qz, w = (float(c) for c in q_ijkw)
    p, q, r = (float(c) for c in body_rates)
    s = min(1.0, max(-1.0, 2.0 * (w * qy - qz * qx)))
    phi = math.atan2(2.0 * (w * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
    theta = math.asin(s)
    psi = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    cf, sf, ct = math.cos(phi), math.sin(phi), math.cos(theta)
    if abs(ct) < 1e-12:  # gimbal lock: keep the rates finite
        ct = -1e-12 if ct < 0.0 else 1e-12
    theta_dot = q * cf - r * sf
    psi_dot = (q * sf + r * cf) / ct
    phi_dot = p + psi_dot * math.sin(theta)
    return [phi, theta, psi], [phi_dot, theta_dot, psi_dot]


# The reference filters' dynamics while a trajectory drives them (see OSAController): any
# zeta, omega > 0 gives the same reference; omega = 10 rad/s keeps the yaw target within
# (yaw_ddot + 2 zeta omega yaw_dot) / omega^2 of the yaw, far from the +-pi wrap of the target.
_INJECT_ZETA, _INJECT_OMEGA = 1.0, 10.0


class OSAController:
    """OSA (our C core) behind RotorPy's controller interface.

    update(t, state, flat_output) runs one osa_update every control period
    (sc.simulation.dt_control) and holds that command in between (zero-order hold by time:
    a tick is due when t reaches k * period). It converts RotorPy's state (x, v, q as
    [i, j, k, w], w body rates) to our measurement (euler_zyx).

    reference:
      "trajectory" (default): when flat_output holds x, x_dot and x_ddot, they (and yaw,
          yaw_dot, yaw_ddot) are the reference, bypassing OSA's reference filter. osa_update
          takes only a setpoint that its own filters smooth (osa.h), so the closest honest
          option is used: before each tick the four filter states are set to (x, x_dot) and
          the target is chosen so that the filter's acceleration omega^2 (target - x) -
          2 zeta omega x_dot equals x_ddot; the laws then see exactly the trajectory's
          position, velocity and acceleration (out.ref_pos/ref_vel/ref_acc report them).
          Without the derivatives flat_output["x"] is a setpoint, as in "setpoint".
      "setpoint": flat_output["x"] and ["yaw"] are a set-point, smoothed by OSA's own filters
          (the scenario's [controller.reference]), as in our simulator.

    The returned dict has every key RotorPy's Environment reads (CONTROL_KEYS):
    cmd_motor_speeds = the core's rotor speeds of U (out.omega), cmd_thrust = U1,
    cmd_moment = (l U2, l U3, U4), cmd_q = the attitude reference (phi_ref, theta_ref, psi_ref)
    as [i, j, k, w], cmd_v = the velocity reference, cmd_acc = U1 / M along the reference
    attitude's z axis (RotorPy's "mass-normalised thrust vector"), cmd_w = zeros (OSA commands
    torques, not body rates). `last` is the latest osa_output, `status` its status bits."""

    def __init__(self, sc: Scenario, reference: str = "trajectory"):
        if reference not in ("trajectory", "setpoint"):
            raise ValueError(f"reference must be 'trajectory' or 'setpoint', not {reference!r}")
        self.reference = reference
        self.period = sc.simulation.dt_control
        self.params = osa_params(sc)
        self.controller = nat.Controller(self.params)
        self.controller.reset(sc.vehicle.initial_position, sc.vehicle.initial_yaw)
        self.ticks = 0  # osa_update calls so far; tick k is due at t = k * period
        self.command: dict | None = None
        self.status = 0
        self.last = None

    def update(self, t: float, state: dict, flat_output: dict) -> dict:
        tol = 1e-6 * self.period  # RotorPy's time is a running sum of its step
        due = self.ticks * self.period
        if t >= due - tol:
            if t >= due + self.period - tol and self.ticks > 0:
                raise ValueError(
                    f"OSAController: update at t = {t:.6g} s skipped the tick due at {due:.6g} s; "
                    f"call it at least once per control period ({self.period} s), e.g. RotorPy's "
                    "sim_rate >= 1 / dt_control")
            self.command = self._tick(state, flat_output)
            self.ticks += 1
        return {k: np.array(v, copy=True) if isinstance(v, np.ndarray) else v
                for k, v in self.command.items()}

    def _tick(self, state: dict, flat: dict) -> dict:
        euler, euler_rate = euler_zyx(state["q"], state["w"])
        target, yaw = self._reference(flat)
        self.status, out = self.controller.update(state["x"], state["v"], euler, euler_rate,
                                                  target, yaw, self.period)
        self.last = out
        return self._command_of(out)

    def _reference(self, flat: dict) -> tuple[list, float]:
        """The setpoint for osa_update; in trajectory mode also the filters' state."""
        pos = [float(c) for c in flat["x"]]
        yaw = float(flat.get("yaw", 0.0))
        ref = self.controller.c.ref
        p = self.params
        if self.reference == "trajectory" and "x_dot" in flat and "x_ddot" in flat:
            value = pos + [yaw]
            rate = [float(c) for c in flat["x_dot"]] + [float(flat.get("yaw_dot", 0.0))]
            acc = [float(c) for c in flat["x_ddot"]] + [float(flat.get("yaw_ddot", 0.0))]
            target = []
            for k in range(4):
                ref[k].zeta, ref[k].omega = _INJECT_ZETA, _INJECT_OMEGA
                ref[k].value, ref[k].rate = value[k], rate[k]
                target.append(value[k] + (acc[k] + 2.0 * _INJECT_ZETA * _INJECT_OMEGA * rate[k])
                              / _INJECT_OMEGA**2)
            return target[:3], target[3]
        for k in range(4):  # the scenario's filters (after a trajectory: from its last state)
            ref[k].zeta, ref[k].omega = p.ref_zeta[k], p.ref_omega[k]
        return pos, yaw

    def _command_of(self, out) -> dict:
        model = self.params.model
        U = nat.as_numpy(out.U)
        phi, theta, psi = nat.as_numpy(out.ref_euler)
        attitude = Rotation.from_euler("ZYX", [psi, theta, phi])
        return {
            "cmd_motor_speeds": nat.as_numpy(out.omega),
            "cmd_thrust": float(U[0]),
            "cmd_moment": np.array([model.arm_length * U[1], model.arm_length * U[2], U[3]]),
            "cmd_q": attitude.as_quat(),
            "cmd_w": np.zeros(3),
            "cmd_v": nat.as_numpy(out.ref_vel),
            "cmd_acc": U[0] / model.mass * attitude.as_matrix()[:, 2],
        }


class SetpointTrajectory:
    """A RotorPy trajectory of sc's [[setpoints]]: the set-point in force at t (the last one
    with t_k <= t, as our simulator reads them), derivatives zero. With
    OSAController(reference="setpoint") OSA flies it through its own reference filters, as in
    our simulator."""

    def __init__(self, sc: Scenario):
        self.setpoints = sorted(sc.setpoints, key=lambda sp: sp.t)

    def update(self, t: float) -> dict:
        sp = self.setpoints[0]
        for candidate in self.setpoints[1:]:
            if t >= candidate.t:
                sp = candidate
        zero = np.zeros(3)
        return {"x": np.array([sp.x, sp.y, sp.z]), "x_dot": zero, "x_ddot": zero,
                "x_dddot": zero, "x_ddddot": zero, "yaw": sp.yaw, "yaw_dot": 0.0,
                "yaw_ddot": 0.0}
