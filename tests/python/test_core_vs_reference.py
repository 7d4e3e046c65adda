"""The C core against an independent numpy statement of the law, on shared
vectors, and its guarantee under hypothesis: finite U inside the bounds
whatever it is fed (model.md §2, issue 2)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from sizes import scaled

from osampc import _native as nat
from osampc.osa_reference import ReferenceGains, ReferenceState, osa_tick


def _paper_controller(u_max1: float, integral: bool) -> nat.Controller:
    p = nat.params_default()
    p.U_max[0] = u_max1
    if not integral:
        p.integral = 0
        p.Qbar[0][0] = 0.0
        p.Qbar[1][1] = 1e2
    return nat.Controller(p)


def test_c_matches_numpy_reference_on_random_flight_states():
    """400 ticks of random states (saturating some of them), both laws. The
    position reference filters move (target away from the start); the yaw
    target is the reset yaw, so the yaw reference stays at rest at 0."""
    rng = np.random.default_rng(2024)
    for integral in (True, False):
        ctrl = _paper_controller(15.0, integral)
        ctrl.reset((0.0, 0.0, 0.0), 0.0)
        gains = ReferenceGains(u_max=(15.0, 3.0, 3.0, 0.15), integral=integral)
        state = ReferenceState(omega_last=np.array([ctrl.c.omega_last[i] for i in range(4)]))
        target = np.array([-1.0, -1.0, 4.0])
        saturated = 0
        for tick in range(400):
            pos = rng.normal(scale=[1.0, 1.0, 2.0]) + [0.0, 0.0, 2.0]
            vel = rng.normal(scale=0.5, size=3)
            euler = rng.normal(scale=[0.2, 0.2, 0.5])
            rates = rng.normal(scale=1.0, size=3)
            status, out = ctrl.update(pos, vel, euler, rates, target, 0.0, 0.01)
            u_py, refs_py = osa_tick(
                gains, state, pos, vel, euler, rates,
                nat.as_numpy(out.ref_pos), nat.as_numpy(out.ref_vel), nat.as_numpy(out.ref_acc),
                (0.0, 0.0, 0.0), 0.01,
            )
            np.testing.assert_allclose(nat.as_numpy(out.U), u_py, rtol=1e-9, atol=1e-12,
                                       err_msg=f"tick {tick}, integral={integral}")
            np.testing.assert_allclose(nat.as_numpy(out.ref_euler), refs_py, rtol=1e-9, atol=1e-12)
            assert math.isclose(out.e_z0, state.e_z0, rel_tol=1e-9, abs_tol=1e-12)
            state.omega_last = nat.as_numpy(out.omega)
            saturated += bool(status & 0b111100)
        assert saturated > 20, "the vectors should exercise the bounds too"


# Ordinary values, any float, and the nasty ones: NaN, Inf, huge, angles at +-90 deg.
_any_float = st.one_of(
    st.floats(-1e3, 1e3),
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, math.pi / 2, -math.pi / 2, 1e300, -1e300, math.nan, math.inf, -math.inf]),
)
_vec3 = st.tuples(_any_float, _any_float, _any_float)


@settings(max_examples=scaled(3000), deadline=None)
@given(pos=_vec3, vel=_vec3, euler=_vec3, rates=_vec3, target=_vec3, yaw=_any_float,
       dt=st.one_of(st.just(0.01), _any_float), integral=st.booleans(), ticks=st.integers(1, 3))
def test_any_input_gives_finite_command_inside_bounds(pos, vel, euler, rates, target, yaw, dt,
                                                      integral, ticks):
    ctrl = _paper_controller(12.0, integral)
    p = ctrl.params
    for _ in range(ticks):
        status, out = ctrl.update(pos, vel, euler, rates, target, yaw, dt)
        for i in range(4):
            assert math.isfinite(out.U[i]), (i, status)
            assert p.U_min[i] <= out.U[i] <= p.U_max[i]
            assert math.isfinite(out.omega[i]) and p.omega_min <= out.omega[i] <= p.omega_max * (1 + 1e-9)
        assert math.isfinite(ctrl.e_z0)
    inputs = [*pos, *vel, *euler, *rates, *target, yaw, dt]
    if not all(math.isfinite(x) for x in inputs):
        assert status & 1, "non-finite input must be reported (OSA_STATUS_NONFINITE_INPUT)"
