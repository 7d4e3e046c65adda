"""Controllers of a campaign, by name. ONE lookup, controller_for(), built on
compare.py's today (the lead points it at the controller registry at merge).

Campaigns run the controllers that live in the C loop (one C call flies N
vehicles); a Python controller (nmpc) keeps one state for all vehicles of a
call and costs milliseconds per tick, so it is not offered here."""

from __future__ import annotations

from .. import compare
from ..scenario import Scenario
from ..simulate import Controller, OsaControl

PYTHON_CONTROLLERS = ("nmpc",)
CAMPAIGN_CONTROLLERS = tuple(c for c in compare.CONTROLLERS if c not in PYTHON_CONTROLLERS)


def controller_for(name: str, scenario: Scenario) -> tuple[Scenario, Controller]:
    """(the scenario this controller flies, the simulate.Controller to install).
    The OSA variants change the scenario's [controller] table (law 2a/2b, box or
    rotor constraints, as compare.py does); the baselines fly it as it is."""
    if name not in CAMPAIGN_CONTROLLERS:
        raise ValueError(f"unknown campaign controller {name!r}; known: "
                         f"{', '.join(CAMPAIGN_CONTROLLERS)}")
    if name in compare.OSA_FAMILY:
        sc = compare.osa_scenario(scenario, name != "osa", rotor=name == "osa-rotor")
        return sc, OsaControl(via_fn=True)
    return scenario, compare._sim_controller(name, scenario)
