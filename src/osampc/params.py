"""Scenario -> C structs: osa_params (controller), osa_sim_vehicle (true plant),
osa_sim_config (simulator). Defaults are the paper's (SPEC §1, §3) through
the scenario models; here only the mapping lives.

Controller weights (SPEC §2a/2b/2e): Qbar is 5x5 over
e_bar = (e_z0, e_z, e_phi, e_theta, e_psi).
  law 2a (integral off): Qbar[1][1] = q_z
  law 2b (integral on):  Qbar[0][0] = q_z, Qbar[1][1] = 0
  Qbar[2..4] = attitude Q; R = diag(r_z, R_phi, R_theta, R_psi).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _native as nat
from .errors import OsampcError
from .scenario import Scenario


class ParamsError(OsampcError, ValueError):
    """osa_params_check rejected the controller parameters."""


# Field groups of osa_params_check, by its 1-based return value. osa.c is the
# authority on the order; this is how the binding names them.
PARAM_GROUPS = {
    1: "controller model ([model] / [vehicle]: mass, inertia, thrust/drag factors, arm, gravity)",
    2: "horizons h (controller.altitude.h, controller.attitude.h)",
    3: "Qbar (controller.altitude.q, controller.attitude.Q)",
    4: "R (controller.altitude.r, controller.attitude.R)",
    5: "controller.altitude.integral_limit",
    6: "position loop (controller.position.h, .Q, .R)",
    7: "controller.position.max_tilt",
    8: "reference filters (controller.reference)",
    9: "bounds (controller.U_min, controller.U_max)",
    10: "rotor limits (controller.omega_min, controller.omega_max)",
    11: "controller.constraints",
}


def osa_params(sc: Scenario) -> nat.OsaParams:
    """The controller's parameters, starting from osa_params_default."""
    p = nat.params_default()
    m = p.model
    m.mass = sc.model_value("mass")
    m.inertia[:] = list(sc.model_value("inertia"))
    m.thrust_factor = sc.model_value("thrust_factor")
    m.drag_factor = sc.model_value("drag_factor")
    m.rotor_inertia = sc.model_value("rotor_inertia")
    m.arm_length = sc.model_value("arm_length")
    m.gravity = sc.model_value("gravity")
    nat.set_layout(m, sc.model_value("layout"))

    ctl = sc.controller
    att, alt, pos, ref = ctl.attitude, ctl.altitude, ctl.position, ctl.reference
    p.h[:] = [alt.h, att.h, att.h, att.h]
    for i in range(5):
        for j in range(5):
            p.Qbar[i][j] = 0.0
    if alt.integral:
        p.Qbar[0][0] = alt.q          # law 2b: the weight is on e_z0
    else:
        p.Qbar[1][1] = alt.q          # law 2a: the weight is on e_z
    for k in range(3):
        p.Qbar[2 + k][2 + k] = att.Q[k]
    R_diag = [alt.r, *att.R]
    for i in range(4):
        for j in range(4):
            p.R[i][j] = R_diag[i] if i == j else 0.0
    p.integral = int(alt.integral)
    p.anti_windup = int(alt.anti_windup)
    p.integral_limit = alt.integral_limit

    p.h_pos = pos.h
    for i in range(2):
        for j in range(2):
            p.Q_pos[i][j] = pos.Q[i] if i == j else 0.0
            p.R_pos[i][j] = pos.R[i] if i == j else 0.0
    p.max_tilt = pos.max_tilt

    # Filter order in osa_params: x, y, z, psi.
    p.ref_zeta[:] = [ref.zeta_xy, ref.zeta_xy, ref.zeta_z, ref.zeta_yaw]
    p.ref_omega[:] = [ref.omega_xy, ref.omega_xy, ref.omega_z, ref.omega_yaw]

    p.constraints = nat.CONSTRAINTS_ROTOR if ctl.constraints == "rotor" else nat.CONSTRAINTS_BOX
    p.U_min[:] = list(ctl.U_min)
    p.U_max[:] = list(ctl.U_max)
    p.omega_min = sc.vehicle.omega_min if ctl.omega_min is None else ctl.omega_min
    p.omega_max = sc.vehicle.omega_max if ctl.omega_max is None else ctl.omega_max

    bad = nat.params_check(p)
    if bad:
        group = PARAM_GROUPS.get(bad, f"field group {bad}")
        raise ParamsError(f"the C core rejects the controller parameters: {group} "
                          f"(osa_params_check returned {bad})")
    return p


def osa_sim_vehicle(sc: Scenario) -> nat.OsaSimVehicle:
    """The true plant (SPEC §1), the payload and the wind scale of one vehicle."""
    v = sc.vehicle
    sv = nat.OsaSimVehicle()
    sv.mass = v.mass
    sv.inertia[:] = list(v.inertia)
    sv.thrust_factor = v.thrust_factor
    sv.drag_factor = v.drag_factor
    sv.rotor_inertia = v.rotor_inertia
    sv.arm_length = v.arm_length
    sv.gravity = v.gravity
    nat.set_layout(sv, v.layout)
    sv.wind_arm = v.wind_arm
    sv.payload_arm = v.payload_arm
    sv.motor_tau = v.motor_tau
    sv.omega_min = v.omega_min
    sv.omega_max = v.omega_max
    pl = sc.payload
    if pl.kind == "mass":
        sv.payload_kind = nat.PAYLOAD_MASS
        sv.payload = float(pl.mass_kg)
    else:
        sv.payload_kind = nat.PAYLOAD_WEIGHT
        sv.payload = float(pl.weight_N or 0.0)
    sv.payload_release_time = math.inf if pl.release_time is None else pl.release_time
    sv.wind_scale = sc.wind.scale
    sv.initial_pos[:] = list(v.initial_position)
    sv.initial_yaw = v.initial_yaw
    return sv


@dataclass
class SimConfig:
    """osa_sim_config plus the arrays its pointers refer to (kept alive here)."""
    cfg: nat.OsaSimConfig
    setpoint_time: np.ndarray
    setpoint_value: np.ndarray


def osa_sim_config(sc: Scenario) -> SimConfig:
    s = sc.simulation
    cfg = nat.OsaSimConfig()
    cfg.plant = nat.PLANT_PAPER if s.plant == "paper" else nat.PLANT_RIGID
    cfg.ground = int(s.ground)
    cfg.dt_plant = s.plant_dt
    cfg.plant_steps_per_tick = s.plant_steps_per_tick
    w = sc.wind
    cfg.wind = {"none": nat.WIND_NONE, "paper": nat.WIND_PAPER, "gust": nat.WIND_GUST,
                "turbulence": nat.WIND_TURBULENCE}[w.model]
    wp = cfg.wind_params
    if w.model == "gust":
        wp.gust_amplitude[:] = list(w.gust_amplitude)
        wp.gust_start = w.gust_start
        wp.gust_duration = w.gust_duration
    elif w.model == "turbulence":
        wp.turb_tau = w.turbulence_tau
        wp.turb_sigma[:] = list(w.turbulence_sigma)
    cfg.noise_sigma[:] = sc.noise.sigmas()
    times = np.ascontiguousarray([sp.t for sp in sc.setpoints], dtype=np.float64)
    values = np.ascontiguousarray([[sp.x, sp.y, sp.z, sp.yaw] for sp in sc.setpoints],
                                  dtype=np.float64)
    cfg.n_setpoints = len(times)
    cfg.setpoint_time = times.ctypes.data_as(nat.C.POINTER(nat.C.c_double))
    cfg.setpoint_value = values.ctypes.data_as(nat.C.POINTER(nat.C.c_double))
    return SimConfig(cfg, times, values)
