"""A plain numpy statement of one OSA tick (model.md §2), independent of the C core.

It exists to check the C core on shared vectors (tests/python/test_osa_reference.py)
and as the reference the controller benchmark is measured against. It covers the
box-constrained cascade with diagonal weights (law 2a or 2b, anti-windup by
conditional integration), written from the equations, not from osa.c. Only its
default numbers (the paper's gains and bounds, the OS4 model) are the C core's,
read from osa_params_default: the law is checked, not the numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _native as nat

_C = nat.params_default()   # law 2b: q_z sits on e_z0, Qbar[0][0]
_L = nat.lib


@dataclass
class ReferenceGains:
    """The paper's gains and bounds (model.md §3) and the OS4 model (model.md §1)."""

    mass: float = _C.model.mass
    inertia: tuple[float, float, float] = tuple(_C.model.inertia)
    thrust_factor: float = _C.model.thrust_factor
    drag_factor: float = _C.model.drag_factor
    rotor_inertia: float = _C.model.rotor_inertia
    arm_length: float = _C.model.arm_length
    gravity: float = _C.model.gravity
    h: tuple[float, float, float, float] = tuple(_C.h)  # z, phi, theta, psi
    q: tuple[float, float, float, float] = tuple(
        _C.Qbar[k][k] for k in (_L.OSA_EBAR_ZI, _L.OSA_EBAR_PHI, _L.OSA_EBAR_THETA, _L.OSA_EBAR_PSI))
    r: tuple[float, float, float, float] = tuple(_C.R[k][k] for k in range(4))
    integral: bool = bool(_C.integral)
    anti_windup: bool = bool(_C.anti_windup)
    h_pos: float = _C.h_pos
    q_pos: float = _C.Q_pos[0][0]
    r_pos: float = _C.R_pos[0][0]
    max_tilt: float = _C.max_tilt
    u_min: tuple[float, float, float, float] = tuple(_C.U_min)
    u_max: tuple[float, float, float, float] = tuple(_C.U_max)


@dataclass
class ReferenceState:
    """What the controller remembers between ticks."""

    e_z0: float = 0.0
    omega_last: np.ndarray = field(default_factory=lambda: np.zeros(4))


def osa_tick(
    gains: ReferenceGains,
    state: ReferenceState,
    pos: np.ndarray,
    vel: np.ndarray,
    euler: np.ndarray,
    euler_rate: np.ndarray,
    ref_pos: np.ndarray,
    ref_vel: np.ndarray,
    ref_acc: np.ndarray,
    ref_yaw: tuple[float, float, float],
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One tick: returns (U, (phi_ref, theta_ref, psi_ref)) and updates state.e_z0.

    ref_* are the reference filter outputs at this tick; ref_yaw is (psi, dpsi, ddpsi).
    """
    g, mass = gains.gravity, gains.mass
    ix, iy, iz = gains.inertia
    phi, theta, psi = euler
    dphi, dtheta, dpsi = euler_rate
    cc = np.cos(phi) * np.cos(theta)
    u_min, u_max = np.asarray(gains.u_min), np.asarray(gains.u_max)

    # Altitude, law 2a (eq. 8) or 2b (eq. 19).
    hz, qz, rz = gains.h[0], gains.q[0], gains.r[0]
    e_z = pos[2] - ref_pos[2]
    de_z = vel[2] - ref_vel[2]
    if gains.integral:
        c_z = state.e_z0 + hz * e_z + hz**2 / 2 * de_z + hz**3 / 6 * (-g - ref_acc[2])
        thrust_free = (
            -(6 * hz**3 * qz * cc * mass) / (qz * hz**6 * cc**2 + 36 * mass**2 * rz) * c_z
        )
    else:
        b = hz**2 / 2 * cc / mass
        c_z = e_z + hz * de_z + hz**2 / 2 * (-g - ref_acc[2])
        thrust_free = -b * qz * c_z / (b**2 * qz + rz)
    thrust = float(np.clip(thrust_free, u_min[0], u_max[0]))

    # Position (eq. 17 with h^2/2 on the reference acceleration). Upsilon is
    # symmetric and orthogonal, so the 2x2 inverse is a scalar.
    v = np.zeros(2)
    if thrust > 0:
        hp = gains.h_pos
        b = hp**2 / 2 * thrust / mass
        upsilon = np.array([[np.cos(psi), np.sin(psi)], [np.sin(psi), -np.cos(psi)]])
        c_p = (pos[:2] - ref_pos[:2]) + hp * (vel[:2] - ref_vel[:2]) - hp**2 / 2 * ref_acc[:2]
        v = -b * gains.q_pos / (b**2 * gains.q_pos + gains.r_pos) * (upsilon @ c_p)
        v_max = np.sin(gains.max_tilt)
        norm = np.hypot(*v)
        if norm > v_max:
            v *= v_max / norm
    theta_ref, phi_ref = np.arcsin(v)
    psi_ref = ref_yaw[0]

    # Attitude (eq. 8), references from the position loop taken at rest.
    omega_r = state.omega_last @ np.array([1.0, -1.0, 1.0, -1.0])
    jr = gains.rotor_inertia
    f = np.array(
        [
            dtheta * dpsi * (iy - iz) / ix - jr / ix * dtheta * omega_r,
            dphi * dpsi * (iz - ix) / iy + jr / iy * dphi * omega_r,
            dphi * dtheta * (ix - iy) / iz,
        ]
    )
    e_psi = (psi - psi_ref + np.pi) % (2 * np.pi) - np.pi
    e = np.array([phi - phi_ref, theta - theta_ref, e_psi])
    de = np.array([dphi, dtheta, dpsi - ref_yaw[1]])
    dd_ref = np.array([0.0, 0.0, ref_yaw[2]])
    G = np.array([gains.arm_length / ix, gains.arm_length / iy, 1.0 / iz])
    h = np.asarray(gains.h[1:])
    q, r = np.asarray(gains.q[1:]), np.asarray(gains.r[1:])
    b = h**2 / 2 * G
    c = e + h * de + h**2 / 2 * (f - dd_ref)
    torques_free = -b * q * c / (b**2 * q + r)

    u_free = np.concatenate([[thrust_free], torques_free])
    u = np.clip(u_free, u_min, u_max)

    # Conditional integration (anti-windup).
    if gains.integral:
        held = gains.anti_windup and (
            (u[0] < u_free[0] and e_z < 0) or (u[0] > u_free[0] and e_z > 0)
        )
        if not held:
            state.e_z0 += e_z * dt
    return u, np.array([phi_ref, theta_ref, psi_ref])
