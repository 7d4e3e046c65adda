"""Scenario -> C structs: osa_params (controller), osa_sim_vehicle (true plant),
osa_sim_config (simulator). Defaults are the paper's (model.md §1, §3) through
the scenario models; here only the mapping lives.

Controller weights (model.md §2a/2b/2e): Qbar is 5x5 over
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


# Where each field group of osa_params_check (the osa_params_fault enum of osa.h)
# comes from in a scenario file; tests/python/test_binding.py checks every fault has one.
SCENARIO_FIELDS = {
    "OSA_PARAMS_BAD_MODEL": "[model] / [vehicle]: mass, inertia, thrust/drag factors, arm, gravity",
    "OSA_PARAMS_BAD_HORIZON": "controller.altitude.h, controller.attitude.h",
    "OSA_PARAMS_BAD_QBAR": "controller.altitude.q, controller.attitude.Q",
    "OSA_PARAMS_BAD_R": "controller.altitude.r, controller.attitude.R",
    "OSA_PARAMS_BAD_INTEGRAL_LIMIT": "controller.altitude.integral_limit",
    "OSA_PARAMS_BAD_POSITION": "controller.position.h, .Q, .R",
    "OSA_PARAMS_BAD_MAX_TILT": "controller.position.max_tilt, .altitude_priority, .lateral_margin",
    "OSA_PARAMS_BAD_REF_FILTER": "controller.reference",
    "OSA_PARAMS_BAD_U_BOX": "controller.U_min, controller.U_max",
    "OSA_PARAMS_BAD_ROTOR_LIMITS": "controller.omega_min, controller.omega_max",
    "OSA_PARAMS_BAD_CONSTRAINTS": "controller.constraints, controller.yaw_share",
}


def osa_params(sc: Scenario):
    """The controller's parameters, starting from osa_params_default."""
    p = nat.params_default()
    m = p.model
    m.mass = sc.model_value("mass")
    m.inertia = list(sc.model_value("inertia"))
    m.thrust_factor = sc.model_value("thrust_factor")
    m.drag_factor = sc.model_value("drag_factor")
    m.rotor_inertia = sc.model_value("rotor_inertia")
    m.arm_length = sc.model_value("arm_length")
    m.gravity = sc.model_value("gravity")
    nat.set_layout(m, sc.model_value("layout"))

    ctl = sc.controller
    att, alt, pos, ref = ctl.attitude, ctl.altitude, ctl.position, ctl.reference
    p.h = [alt.h, att.h, att.h, att.h]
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
    p.altitude_priority = int(pos.altitude_priority)
    p.lateral_margin = pos.lateral_margin

    # Filter order in osa_params: x, y, z, psi.
    p.ref_zeta = [ref.zeta_xy, ref.zeta_xy, ref.zeta_z, ref.zeta_yaw]
    p.ref_omega = [ref.omega_xy, ref.omega_xy, ref.omega_z, ref.omega_yaw]

    p.constraints = getattr(nat.lib, f"OSA_CONSTRAINTS_{ctl.constraints.upper()}")
    p.U_min = list(ctl.U_min)
    p.U_max = list(ctl.U_max)
    p.omega_min = sc.vehicle.omega_min if ctl.omega_min is None else ctl.omega_min
    p.omega_max = sc.vehicle.omega_max if ctl.omega_max is None else ctl.omega_max
    p.yaw_share = ctl.yaw_share

    fault = nat.params_check(p)
    if fault is not None:
        raise ParamsError(f"the C core rejects the controller parameters: "
                          f"{SCENARIO_FIELDS.get(fault, fault)} (osa_params_check returned {fault})")
    return p


def osa_estimator_params(sc: Scenario):
    """The estimator's parameters (estimation.h, model.md §5): the controller's model; for
    sensing "paper" the sensors' sigmas of [noise] and the [estimator] tuning; for
    "imu+position" the [sensing] sensors' noise, the attitude and translational filters'
    defaults otherwise, [estimator] q_force and sigma0_force for the force state."""
    bundle = nat.new("osa_sim_estimator_params")
    controller = osa_params(sc)  # held: a field of a cdata does not keep its owner alive
    model = controller.model
    est = sc.estimator
    p = bundle.paper
    nat.lib.osa_estimator_params_default(nat.ffi.addressof(p))
    p.model = model
    # A noise-free signal is trusted to sigma_floor: the Kalman gain stays finite (R > 0)
    sig = [max(s, est.sigma_floor) for s in sc.noise.sigmas()]
    p.sigma_pos, p.sigma_vel = sig[0:3], sig[3:6]
    p.sigma_euler, p.sigma_euler_rate = sig[6:9], sig[9:12]
    for name in ("q_accel_trans", "q_accel_rot", "q_force", "q_torque", "sigma0_force",
                 "sigma0_torque"):
        setattr(p, name, getattr(est, name))

    sens = sc.sensing
    _, pos_sigma, _, yaw_sigma = sens.position.values()
    att = bundle.att
    nat.lib.osa_att_params_default(nat.ffi.addressof(att))
    att.sigma_gyro = sens.gyro_noise_density
    att.sigma_bias_walk = sens.gyro_bias_walk
    att.sigma_accel = sens.accel_noise_density * math.sqrt(sens.imu_rate)  # per sample
    att.sigma_yaw = yaw_sigma
    att.gravity = model.gravity
    pf = bundle.position
    nat.lib.osa_posfilter_params_default(nat.ffi.addressof(pf))
    pf.mass, pf.gravity = model.mass, model.gravity
    pf.accel_noise_density = sens.accel_noise_density
    pf.sigma_pos = [pos_sigma] * 3
    pf.q_force, pf.sigma0_force = est.q_force, list(est.sigma0_force)
    return bundle


def osa_sim_vehicle(sc: Scenario):
    """The true plant (model.md §1), the payload and the wind scale of one vehicle."""
    v = sc.vehicle
    sv = nat.new("osa_sim_vehicle")
    sv.mass = v.mass
    sv.inertia = list(v.inertia)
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
        sv.payload_kind = nat.lib.OSA_PAYLOAD_MASS
        sv.payload = float(pl.mass_kg)
    else:
        sv.payload_kind = nat.lib.OSA_PAYLOAD_WEIGHT
        sv.payload = float(pl.weight_N or 0.0)
    sv.payload_release_time = math.inf if pl.release_time is None else pl.release_time
    sv.wind_scale = sc.wind.scale
    sv.initial_pos = list(v.initial_position)
    sv.initial_yaw = v.initial_yaw
    return sv


@dataclass
class SimConfig:
    """osa_sim_config plus the arrays its pointers refer to (kept alive here)."""
    cfg: object                # osa_sim_config *
    setpoint_time: np.ndarray
    setpoint_value: np.ndarray


def osa_sim_config(sc: Scenario) -> SimConfig:
    s = sc.simulation
    cfg = nat.new("osa_sim_config")
    cfg.plant = nat.lib.OSA_PLANT_PAPER if s.plant == "paper" else nat.lib.OSA_PLANT_RIGID
    cfg.ground = int(s.ground)
    cfg.dt_plant = s.plant_dt
    cfg.plant_steps_per_tick = s.plant_steps_per_tick
    w = sc.wind
    cfg.wind = getattr(nat.lib, f"OSA_WIND_{w.model.upper()}")
    wp = cfg.wind_params
    if w.model == "gust":
        wp.gust_amplitude = list(w.gust_amplitude)
        wp.gust_start = w.gust_start
        wp.gust_duration = w.gust_duration
    elif w.model == "turbulence":
        wp.turb_tau = w.turbulence_tau
        wp.turb_sigma = list(w.turbulence_sigma)
    cfg.noise_sigma = sc.noise.sigmas()
    sens = sc.sensing
    cfg.sensing = (nat.lib.OSA_SENSING_PAPER if sens.model == "paper"
                   else nat.lib.OSA_SENSING_IMU_POSITION)
    sp = cfg.sensing_params
    nat.lib.osa_sim_sensing_params_default(nat.ffi.addressof(sp))
    for name in ("imu_rate", "gyro_noise_density", "gyro_bias_walk", "accel_noise_density",
                 "accel_bias_walk"):
        setattr(sp, name, getattr(sens, name))
    sp.position_rate, sp.position_sigma, sp.position_latency, sp.yaw_sigma = \
        sens.position.values()
    times = np.ascontiguousarray([sp.t for sp in sc.setpoints], dtype=np.float64)
    values = np.ascontiguousarray([[sp.x, sp.y, sp.z, sp.yaw] for sp in sc.setpoints],
                                  dtype=np.float64)
    cfg.n_setpoints = len(times)
    cfg.setpoint_time = nat.double_ptr(times)
    cfg.setpoint_value = nat.double_ptr(values)
    return SimConfig(cfg, times, values)
