"""The translational filter of imu+position (core/src/position_filter.c) against scipy.

- Its covariance converges to the periodic steady state of the Riccati
  recursion computed here from scipy's matrix exponential (Van Loan's
  discretisation, independent of the closed forms in the C core), for both
  position sensor presets.
- With the accelerometer alone the force variance is that of
  scipy.linalg.solve_discrete_are on the force subsystem (an upper bound of the
  full filter's, which also learns from the position).

`python tests/python/test_position_filter_riccati.py` prints the steady-state
table of docs/model.md §5c.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from osampc import _native as nat

lib, ffi = nat.lib, nat.ffi
IMU_DT = 0.002
PRESETS = {"mocap": (lib.OSA_PF_SENSOR_MOCAP, 5), "gnss": (lib.OSA_PF_SENSOR_GNSS, 50)}


def params(sensor):
    p = ffi.new("osa_posfilter_params *")
    lib.osa_posfilter_params_default(p)
    lib.osa_posfilter_params_sensor(p, sensor)
    return p


def discretise(b, qa, qd, T):
    """Phi and Qd of x' = A x + w, A = [[0,1,0],[0,0,b],[0,0,0]], E[w w'] = diag(0, qa, qd)."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, b], [0.0, 0.0, 0.0]])
    M = np.block([[-A, np.diag([0.0, qa, qd])], [np.zeros((3, 3)), A.T]]) * T
    E = sla.expm(M)
    Phi = E[3:, 3:].T
    return Phi, Phi @ E[:3, 3:]


def _update(P, h, r):
    S = h @ P @ h + r
    K = P @ h / S
    return P - np.outer(K, h @ P), K


def periodic_steady(p, every, max_cycles=100000):
    """Posterior after the position update of the periodic steady state, the
    covariance just before it, Phi, and the updates (K, h) of each IMU sample
    of one cycle (the position one after the last sample's accelerometer),
    by iterating the Riccati recursion to its fixed point."""
    b = 1.0 / p.mass
    Phi, Qd = discretise(b, p.q_accel, p.q_force, IMU_DT)
    h_acc, r_acc = np.array([0.0, 0.0, b]), p.accel_noise_density**2 / IMU_DT
    h_pos, r_pos = np.array([1.0, 0.0, 0.0]), p.sigma_pos[0] ** 2
    P = np.diag([p.sigma_pos[0] ** 2, p.sigma0_vel**2, p.sigma0_force[0] ** 2])
    for _ in range(max_cycles):
        P_last, updates = P, []
        for _ in range(every):
            P = Phi @ P @ Phi.T + Qd
            P, K = _update(P, h_acc, r_acc)
            updates.append([(K, h_acc)])
        P_pre = P
        P, K = _update(P, h_pos, r_pos)
        updates[-1].append((K, h_pos))
        if np.allclose(P, P_last, rtol=1e-14, atol=0.0):
            return P, P_pre, Phi, updates
    raise AssertionError("the Riccati recursion did not converge")


def step_time(p, every, step=6.0, within=0.05, horizon=10.0):
    """Time for the steady filter's force error after a force step to stay within 5 %."""
    _, _, Phi, updates = periodic_steady(p, every)
    e, last_out = np.array([0.0, 0.0, step]), 0.0
    for k in range(int(horizon / IMU_DT)):
        e = Phi @ e
        for K, h in updates[k % every]:
            e = e - K * (h @ e)
        if abs(e[2]) > within * step:
            last_out = (k + 1) * IMU_DT
    return last_out


def accel_only_sigma_force(p):
    """Force std of the accelerometer alone: scalar DARE of d' = w_d, z = d/M + n_a."""
    b = 1.0 / p.mass
    P = sla.solve_discrete_are(
        np.eye(1), np.array([[b]]), np.array([[p.q_force * IMU_DT]]), np.array([[p.accel_noise_density**2 / IMU_DT]])
    )
    post = P[0, 0] - (b * P[0, 0]) ** 2 / (b * b * P[0, 0] + p.accel_noise_density**2 / IMU_DT)
    return np.sqrt(post)


def c_covariance(p, every, seconds):
    """The C filter's axis-x covariance right after a position update, hovering."""
    f = ffi.new("osa_posfilter *")
    lib.osa_posfilter_init(f, p)
    lib.osa_posfilter_reset(f, [0.0, 0.0, 0.0])
    q, f_m, U1 = [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, p.gravity], p.mass * p.gravity
    x, P = ffi.new("osa_real[3]"), ffi.new("osa_real[3][3]")
    for k in range(1, int(seconds / IMU_DT) + 1):
        assert lib.osa_posfilter_imu(f, q, f_m, U1, IMU_DT) == 0
        if k % every == 0:
            assert lib.osa_posfilter_position(f, [0.0, 0.0, 0.0], 0.0) == 0
    assert k % every == 0
    lib.osa_posfilter_axis(f, 0, x, P)
    return np.array([[P[i][j] for j in range(3)] for i in range(3)])


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_c_covariance_is_the_riccati_steady_state(preset):
    sensor, every = PRESETS[preset]
    p = params(sensor)
    P_ref, _, _, _ = periodic_steady(p, every)
    P_c = c_covariance(p, every, seconds=30.0)
    sd = np.sqrt(np.diag(P_ref))
    rel = np.abs(P_c - P_ref) / np.outer(sd, sd)
    tol = 1e-3 if nat.ffi.sizeof("osa_real") == 4 else 1e-8
    assert rel.max() < tol, f"{preset}: C covariance off the Riccati fixed point by {rel.max():.2e}"


def test_force_tracks_a_step_and_the_accelerometer_bounds_it():
    for preset, (sensor, every) in PRESETS.items():
        p = params(sensor)
        P_post, _, _, _ = periodic_steady(p, every)
        assert np.sqrt(P_post[2, 2]) <= accel_only_sigma_force(p) * (1 + 1e-9), preset
        assert step_time(p, every) < 2.0, preset


def table():
    rows = ["| position sensor | σ(p) after / before a fix | σ(v) | σ(d) | σ(d), accelerometer alone (DARE) | 95 % of a force step in |",
            "|---|---|---|---|---|---|"]
    for preset, label in (("mocap", "motion capture, 100 Hz, σ 1 mm"), ("gnss", "GNSS, 10 Hz, σ 1 m")):
        sensor, every = PRESETS[preset]
        p = params(sensor)
        P_post, P_pre, _, _ = periodic_steady(p, every)
        rows.append(
            f"| {label} | {np.sqrt(P_post[0, 0]):.3g} / {np.sqrt(P_pre[0, 0]):.3g} m | "
            f"{np.sqrt(P_post[1, 1]):.3g} m/s | {np.sqrt(P_post[2, 2]):.3g} N | "
            f"{accel_only_sigma_force(p):.3g} N | {step_time(p, every):.3f} s |"
        )
    return "\n".join(rows)


if __name__ == "__main__":
    print(table())
