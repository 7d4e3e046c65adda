"""osa-flight (issue 12): OSA with offset-free prediction (model.md §2h), the shared rotor
allocation (§2e′: a share of the roll/pitch demand, then thrust, then the rest of it) and
the weights `osampc tune` gives for the LQR baseline's poles (§2i), as a Controller for
simulate(); the registry's "osa-flight" (osampc.controllers)."""

from __future__ import annotations

import numpy as np

from . import _native as nat
from .params import ParamsError
from .simulate import Controller, Simulator
from .tune import Tuning, tune


def _slowest(poles) -> float:
    """The smallest natural frequency |p| of a set of poles [rad/s]."""
    return float(np.min(np.abs(poles)))


def flight_tuning(sc) -> Tuning:
    """tune's weights for the LQR baseline's poles, with no altitude mode slower than the LQR's:
    law 2b cannot reach the LQR's Butterworth triple (all three at |p| = 3.51 rad/s, model.md
    §2i), and its nearest reachable pattern has a real pole inside that circle (-2.77 rad/s).
    Scaling a target by kappa scales the nearest reachable pattern by kappa (time scaling,
    h -> h / kappa, keeps b'v), so one re-tune with the target times slowest(LQR) /
    slowest(achieved) puts the achieved slowest |p| on the LQR's circle
    (docs/decisions.md, "osa-flight's altitude poles")."""
    t = tune(sc)
    z = t.channels["z"]
    kappa = _slowest(z.target) / _slowest(z.achieved)
    if z.exact or kappa <= 1.0:
        return t
    return tune(sc, {"z": z.target * kappa})


def flight_params(p, sc) -> None:
    """osa_params p (the scenario's, rotor mode) made osa-flight's, in place."""
    flight_tuning(sc).apply(p)
    p.offset_free = 1
    # attitude_share: the core's default (docs/decisions.md, "osa-flight shares the attitude");
    # yaw_share: the scenario's [controller] yaw_share (0 by default: yaw last; docs/decisions.md,
    # "Yaw where the rotors saturate")
    p.allocation = nat.lib.OSA_ALLOC_SHARED
    # altitude before the lateral tilt, with the scenario's [controller.position] lateral_margin
    # (docs/decisions.md, "Altitude first")
    p.altitude_priority = 1


class OsaTunedControl(Controller):
    """OSA with the scenario's osa_params changed by adjust(p, scenario), installed through
    the function-pointer path (osa_sim_control_osa) on the simulator's own controllers."""

    def __init__(self, adjust=flight_params, name: str = "osa-flight"):
        self.adjust = adjust
        self.name = name

    def install(self, sim: Simulator) -> None:
        p = sim.params
        self.adjust(p, sim.scenario)
        fault = nat.params_check(p)
        if fault is not None:
            raise ParamsError(f"{self.name}: the C core rejects the parameters ({fault})")
        for i in range(sim.n):
            v = sim.vehicles[i]
            nat.lib.osa_init(sim.controllers + i, p)
            nat.lib.osa_reset(sim.controllers + i, list(v.initial_pos), v.initial_yaw)
        self.controllers = sim.controllers
        nat.lib.osa_sim_set_osa_controllers(sim.sim, sim.controllers)


def flight_structs(sc):
    """osa-flight's parameters and its estimator's, as `osampc run --controller osa-flight`
    flies sc (the registry's build: law 2b, rotor mode, the [estimator] on), for the C header
    of `osampc tune --flight --header` (c_export); and the header's usage lines
    (FLIGHT_USAGE on the sensing "paper", none for the filters of "imu+position")."""
    from . import controllers  # noqa: PLC0415 (the registry imports this module)
    from .c_export import Struct  # noqa: PLC0415
    from .params import osa_estimator_params, osa_params  # noqa: PLC0415
    flown, ctl = controllers.build("osa-flight", sc)
    p = osa_params(flown)
    ctl.adjust(p, flown)
    est = osa_estimator_params(flown)
    vehicle = Struct("osa_vehicle", "osampc_flight_vehicle", "osa_vehicle_default", p.model,
                     "the vehicle, the controller's model (docs/model.md §1)", owner=p)
    shared = (("model", vehicle.function),)
    out = [vehicle,
           Struct("osa_params", "osampc_flight_params", "osa_params_default", p,
                  "osa-flight's osa_params (docs/model.md §2e', §2h, §2i, (2c.3a))",
                  filled_by=shared)]
    if flown.sensing.model == "paper":
        same = bytes(nat.ffi.buffer(nat.ffi.addressof(est.paper, "model"))) == bytes(
            nat.ffi.buffer(nat.ffi.addressof(p, "model")))
        out.append(Struct("osa_estimator_params", "osampc_flight_estimator_params",
                          "osa_estimator_params_default", est.paper,
                          "its estimator (docs/model.md §5a), on the same model",
                          "osampc/estimator.h", owner=est, filled_by=shared if same else ()))
    else:
        out += [Struct("osa_att_params", "osampc_flight_attitude_filter_params",
                       "osa_att_params_default", est.att,
                       "its attitude filter (docs/model.md §5b)", "osampc/attitude_filter.h",
                       owner=est),
                Struct("osa_posfilter_params", "osampc_flight_position_filter_params",
                       "osa_posfilter_params_default", est.position,
                       "its position filter (docs/model.md §5c)", "osampc/position_filter.h",
                       owner=est)]
    return out, FLIGHT_USAGE if flown.sensing.model == "paper" else ()


# How firmware flies the header of flight_structs on the sensing "paper" (a state measurement
# each tick, as a flight controller's own estimator gives it): its comment says so.
FLIGHT_USAGE = (
    "osa-flight as `osampc run --controller osa-flight` flies this scenario:",
    "  osa_params p; osa_controller c; osa_estimator_params ep; osa_estimator e;",
    "  osa_estimate est; osa_output out;",
    "  osampc_flight_params(&p); osa_init(&c, &p); osa_reset(&c, pos0, yaw0);",
    "  osampc_flight_estimator_params(&ep); osa_estimator_init(&e, &ep);",
    "  first tick: osa_estimator_reset(&e, &meas); osa_estimator_estimate(&e, &est);",
    "  after it:   osa_estimator_set_landed(&e, on_ground);  (a land detector's)",
    "              osa_estimator_update(&e, &meas, out.U, dt, &est);  (the last command)",
    "  each tick:  osa_update(&c, &est.state, &setpoint, dt, &out);  (out.U: the command)",
    "The estimate's force_ext and torque_ext are the disturbance the offset-free",
    "prediction reads (docs/model.md §2h); landed, the ground's reaction is not learned as",
    "one (§5a). firmware/crazyflie/src/osa_crazyflie.c flies it so.",
)
