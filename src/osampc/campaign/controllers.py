"""Controllers of a campaign, by name: the registry's (osampc.controllers) that
run in the C loop.

Campaigns run the controllers that live in the C loop (one C call flies N
vehicles); a Python controller (nmpc) keeps one state for all vehicles of a
call and costs milliseconds per tick, so it is not offered here."""

from __future__ import annotations

from .. import controllers as registry
from ..scenario import Scenario
from ..simulate import Controller, OsaControl

CAMPAIGN_CONTROLLERS = tuple(n for n in registry.BENCHMARK
                             if registry.spec(n).loop == registry.C_LOOP)


def controller_for(name: str, scenario: Scenario) -> tuple[Scenario, Controller]:
    """(the scenario this controller flies, the simulate.Controller to install), as
    `osampc run --controller name` flies it (the registry's build)."""
    if name not in CAMPAIGN_CONTROLLERS:
        raise ValueError(f"unknown campaign controller {name!r}; known: "
                         f"{', '.join(CAMPAIGN_CONTROLLERS)}")
    sc, ctl = registry.build(name, scenario)
    return sc, ctl if ctl is not None else OsaControl()


def flown_on(names: list[str], base: Scenario) -> dict[str, str]:
    """What each controller flies on in a campaign of base: "estimate" (the estimator's, the
    base's [estimator] on, or turned on by the controller: controllers.on_estimate) or
    "measurement" (the sensors' readings as the scenario makes them)."""
    return {n: "estimate" if controller_for(n, base)[0].estimator.enabled else "measurement"
            for n in names}
