"""Shared installation of a C baseline controller into a Simulator."""

from __future__ import annotations

import ctypes as C
from abc import abstractmethod

from .. import _native as nat
from ..simulate import Controller, Simulator


def copy_common(dst, sim: Simulator) -> None:
    """Nominal model, U box, reference filters, tilt limit (where the controller has one):
    the scenario's, as OSA gets them."""
    p = sim.params
    dst.model = p.model
    dst.ref_zeta[:] = list(p.ref_zeta)
    dst.ref_omega[:] = list(p.ref_omega)
    dst.U_min[:] = list(p.U_min)
    dst.U_max[:] = list(p.U_max)
    if any(name == "max_tilt" for name, *_ in dst._fields_):
        dst.max_tilt = p.max_tilt


class CBaseline(Controller):
    """A C controller (osa_<kind>_*) installed as osa_<kind>_sim_control over an array of n."""

    kind = ""            # "pid", "se3" or "lqr"
    params_type = None   # ctypes mirror
    controller_type = None
    fn_address = 0

    def default_params(self, sim: Simulator):
        """osa_<kind>_params_default with the scenario's model, U box, filters, tilt."""
        p = self.params_type()
        getattr(nat.lib, f"osa_{self.kind}_params_default")(C.byref(p))
        copy_common(p, sim)
        return p

    @abstractmethod
    def params(self, sim: Simulator):
        """This baseline's osa_<kind>_params for the scenario of sim (from default_params)."""

    def install(self, sim: Simulator) -> None:
        p = self.params(sim)
        bad = getattr(nat.lib, f"osa_{self.kind}_params_check")(C.byref(p))
        if bad:
            raise ValueError(f"{self.name}: osa_{self.kind}_params_check rejected the parameters "
                             f"(group {bad})")
        arr = sim.keep((self.controller_type * sim.n)())
        init = getattr(nat.lib, f"osa_{self.kind}_init")
        reset = getattr(nat.lib, f"osa_{self.kind}_reset")
        for i in range(sim.n):
            init(C.byref(arr[i]), C.byref(p))
            v = sim.vehicles[i]
            pos = (nat.real * 3)(*v.initial_pos)
            reset(C.byref(arr[i]), pos, nat.real(v.initial_yaw))
        self.controllers = arr
        sim.set_c_controller(self.fn_address, C.addressof(arr))
