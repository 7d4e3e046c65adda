"""What the rotors can deliver, per command component (issue 14: `check` warns when the U box
is wider).

In box mode the controller clips U to [U_min, U_max] (the paper, eq. 22) and the simulator's
plant turns U into rotor speeds through the vehicle's mixer, clipped to [omega_min, omega_max].
A bound outside the range the rotors can produce is a promise the vehicle cannot keep. The
range of each U_k over w = omega^2 in [omega_min^2, omega_max^2]^4 is the C core's own
(osa_command_box in rotor mode, through the vehicle's mixer), for the true vehicle ([vehicle]:
its thrust and drag factors, arm, layout and rotor limits), not the controller's [model].

Each range is reached with the other components free; a box inside all four can still ask for
a combination the rotors cannot give (full thrust and full torque), which `run` reports as
rotor-limit violations.
"""

from __future__ import annotations

from . import _native as nat

# A bound may exceed the range by this fraction of it: the files round to 4-5 digits
# (the paper's U1_max = 12 N is 4 alpha omega_max^2 = 12.0006 N).
SLACK = 1e-3
NAMES = ("U1", "U2", "U3", "U4")


def rotor_range(sc) -> tuple[list[float], list[float]]:
    """(lo, hi): the range of each U_k the vehicle's rotors can produce."""
    from .params import osa_params  # noqa: PLC0415 (params imports scenario, which imports us)

    as_rotor_mode = sc.model_copy(update={
        "model": type(sc.model)(),  # the controller's model = the true vehicle
        "controller": sc.controller.model_copy(
            update={"constraints": "rotor", "omega_min": None, "omega_max": None})})
    c = nat.new("osa_controller")
    nat.lib.osa_init(c, osa_params(as_rotor_mode))
    lo, hi = nat.ffi.new("osa_real[4]"), nat.ffi.new("osa_real[4]")
    nat.lib.osa_command_box(c, lo, hi)
    return [float(x) for x in lo], [float(x) for x in hi]


def box_warnings(sc) -> list[str]:
    """One line for each U bound written in a box-mode scenario that lies outside what the
    rotors can deliver. Bounds left at the default are not warned about: they are the
    paper's (U4 = 0.15 N m against 2 beta omega_max^2 = 0.1438 N m for its own rotors,
    docs/decisions.md), not the file's."""
    ctl = sc.controller
    given = {"U_min", "U_max"} & ctl.model_fields_set
    if ctl.constraints != "box" or not given:
        return []  # rotor mode: the rotor box is the constraint set (Scenario validates it)
    lo, hi = rotor_range(sc)
    v = sc.vehicle
    out = []
    for k in range(4):
        reach = (f"omega in [{v.omega_min:g}, {v.omega_max:g}] rad/s gives {NAMES[k]} in "
                 f"[{lo[k]:.4g}, {hi[k]:.4g}]")
        slack = SLACK * (hi[k] - lo[k])
        if "U_max" in given and ctl.U_max[k] > hi[k] + slack:
            out.append(f"controller.U_max[{k}] = {ctl.U_max[k]:g} is above what the rotors can "
                       f"deliver: {reach}; the controller may command a bound the vehicle "
                       "cannot follow")
        if "U_min" in given and ctl.U_min[k] < lo[k] - slack:
            out.append(f"controller.U_min[{k}] = {ctl.U_min[k]:g} is below what the rotors can "
                       f"deliver: {reach}; the controller may command a bound the vehicle "
                       "cannot follow")
    return out
