"""The LQR baseline in the C loop (baselines/src/lqr.c) as a Controller for simulate().

The design (weights, K) is lqr.py's; lqr.LqrController is the same law in Python, kept
as the readable reference that tests/python/test_lqr_c.py checks this one against."""

from __future__ import annotations

from ._common import CBaseline
from .lqr import gains_for, load_gains, nominal


class LqrControl(CBaseline):
    """Linear state feedback about hover with an altitude integral (baselines/include/osampc/lqr.h).

    gains: a dict shaped like lqr.load_gains()'s (key "K": 4 x 13); None = the gains file
    baselines/gains/lqr.toml. Model, U box, reference filters and the altitude integral's
    anti-windup switch and clamp are the scenario's (as OSA's, and as lqr.LqrController
    takes them). disturbance_ff: the measurement's disturbance estimate (force_ext,
    torque_ext) as feed-forward (lqr.h; lqr-flight)."""

    name = "lqr"
    kind = "lqr"

    def __init__(self, gains: dict | None = None, name: str | None = None,
                 disturbance_ff: bool = False):
        self.gains = gains if gains is not None else load_gains()
        self.disturbance_ff = disturbance_ff
        if name:
            self.name = name

    def params(self, sim):
        p = self.default_params(sim)
        K = self.gains["K"]
        if len(K) != 4 or any(len(row) != 13 for row in K):
            raise ValueError(f"{self.name}: K must be 4 x 13")
        K = gains_for(self.gains, nominal(sim.scenario))  # the scenario's vehicle (lqr.py)
        for i in range(4):
            p.K[i] = [float(v) for v in K[i]]
        m = sim.params.model
        p.U_hover = [m.mass * m.gravity, 0.0, 0.0, 0.0]
        p.anti_windup = int(sim.params.anti_windup)
        p.i_limit = sim.params.integral_limit
        p.disturbance_ff = int(self.disturbance_ff)
        return p
