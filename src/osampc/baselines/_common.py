"""Shared installation of a C baseline controller into a Simulator."""

from __future__ import annotations

from abc import abstractmethod

from .. import _native as nat
from ..simulate import Controller, Simulator


def copy_common(dst, sim: Simulator) -> None:
    """Nominal model, U box, reference filters, tilt limit (where the controller has one):
    the scenario's, as OSA gets them."""
    p = sim.params
    dst.model = p.model
    dst.ref_zeta = list(p.ref_zeta)
    dst.ref_omega = list(p.ref_omega)
    dst.U_min = list(p.U_min)
    dst.U_max = list(p.U_max)
    if any(name == "max_tilt" for name, _ in nat.ffi.typeof(dst).item.fields):
        dst.max_tilt = p.max_tilt


class CBaseline(Controller):
    """A C controller (osa_<kind>_*) installed as osa_<kind>_sim_control over an array of n
    osa_<kind>_controller."""

    kind = ""            # "pid", "se3" or "lqr"

    def _c(self, name: str):
        return getattr(nat.lib, f"osa_{self.kind}_{name}")

    def default_params(self, sim: Simulator):
        """osa_<kind>_params_default with the scenario's model, U box, filters, tilt."""
        p = nat.new(f"osa_{self.kind}_params")
        self._c("params_default")(p)
        copy_common(p, sim)
        return p

    @abstractmethod
    def params(self, sim: Simulator):
        """This baseline's osa_<kind>_params for the scenario of sim (from default_params)."""

    def install(self, sim: Simulator) -> None:
        p = self.params(sim)
        bad = self._c("params_check")(p)
        if bad:
            raise ValueError(f"{self.name}: osa_{self.kind}_params_check rejected the parameters "
                             f"(group {bad})")
        arr = sim.keep(nat.new(f"osa_{self.kind}_controller", sim.n))
        for i in range(sim.n):
            self._c("init")(arr + i, p)
            v = sim.vehicles[i]
            self._c("reset")(arr + i, list(v.initial_pos), v.initial_yaw)
        self.controllers = arr
        sim.set_c_controller(self._c("sim_control"), arr)
