"""The C core through the binding (issue 2): whatever it is fed, the command is
finite and inside [U_min, U_max]."""

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from osampc import _native as nat

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, width=64)
WILD = st.one_of(ANY_FLOAT, st.floats(-1e3, 1e3), st.sampled_from(
    [0.0, math.pi / 2, -math.pi / 2, 1e300, -1e300, math.nan, math.inf, -math.inf]))
VEC3 = st.tuples(WILD, WILD, WILD)

CONTROLLER = nat.Controller()


@settings(max_examples=300, deadline=None)
@given(pos=VEC3, vel=VEC3, euler=VEC3, rate=VEC3, target=VEC3, yaw=WILD,
       dt=st.one_of(st.just(0.01), WILD), ticks=st.integers(1, 3))
def test_command_always_finite_and_bounded(pos, vel, euler, rate, target, yaw, dt, ticks):
    c = CONTROLLER
    c.reset((0.0, 0.0, 0.0), 0.0)
    lo, hi = nat.as_numpy(c.params.U_min), nat.as_numpy(c.params.U_max)
    for _ in range(ticks):
        status, out = c.update(pos, vel, euler, rate, target, yaw, dt)
        U = nat.as_numpy(out.U)
        assert np.all(np.isfinite(U)), (status, U)
        assert np.all(U >= lo) and np.all(U <= hi), (status, U)
        assert math.isfinite(c.e_z0)
