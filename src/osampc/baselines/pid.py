"""The cascaded PID baseline (baselines/src/pid.c) as a Controller for simulate()."""

from __future__ import annotations

from . import tuning
from ._common import CBaseline


class PidControl(CBaseline):
    """Cascaded PID with anti-windup, Bouabdallah structure (baselines/include/osampc/pid.h).

    gains: a dict shaped like baselines/gains/pid.toml; None = tuning.pid_gains()
    (OSA's bandwidths, identical to the file). Model, U box, reference filters and
    tilt limit are the scenario's (as OSA's)."""

    name = "pid"
    kind = "pid"

    def __init__(self, gains: dict | None = None, name: str | None = None):
        self.gains = gains if gains is not None else tuning.pid_gains()
        if name:
            self.name = name

    def params(self, sim):
        p = self.default_params(sim)
        g = self.gains
        pos, alt, att = g["position"], g["altitude"], g["attitude"]
        p.pos_kp = list(pos["kp"])
        p.pos_kd = list(pos["kd"])
        p.pos_ki = list(pos["ki"])
        p.pos_i_limit = pos["i_limit"]
        p.alt_kp, p.alt_kd, p.alt_ki, p.alt_i_limit = alt["kp"], alt["kd"], alt["ki"], alt["i_limit"]
        p.att_kp = list(att["kp"])
        p.att_kd = list(att["kd"])
        p.att_ki = list(att["ki"])
        p.att_i_limit = att["i_limit"]
        return p
