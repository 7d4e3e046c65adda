"""The geometric SE(3) baseline (baselines/src/se3.c) as a Controller for simulate()."""

from __future__ import annotations

from . import tuning
from ._common import CBaseline


class Se3Control(CBaseline):
    """Lee, Leok & McClamroch 2010 (baselines/include/osampc/se3.h).

    variant: "se3" (the published law, no integral) or "se3_integral" (altitude
    integral, see tuning.py). gains: a dict shaped like baselines/gains/se3.toml;
    None = tuning.se3_gains() (identical to the file)."""

    kind = "se3"

    def __init__(self, variant: str = "se3", gains: dict | None = None, name: str | None = None):
        if variant not in ("se3", "se3_integral"):
            raise ValueError('variant must be "se3" or "se3_integral"')
        self.variant = variant
        self.gains = gains if gains is not None else tuning.se3_gains()
        self.name = name or variant.replace("_", "-")  # the registry's names: se3, se3-integral

    def params(self, sim):
        p = self.default_params(sim)
        g = self.gains[self.variant]
        for name in ("kx", "kv", "ki", "kR", "kW"):
            setattr(p, name, list(g[name]))
        p.i_limit = g["i_limit"]
        return p
