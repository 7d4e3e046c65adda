"""A run's fault: why it failed, in one format for every output.

`osampc compare` writes it as a run's status ("failed: " + text) and its plot's legend (the
label), a campaign row as its `fault` column, and the campaign report and summary.json count
the labels. The checks run in one order (a run has one fault, the first that applies):

    stopped     the simulator stopped the vehicle (sim.h's envelope; campaigns only, where
                the C loop reports it; compare's run raises instead, an "error")
    non-finite  a state became NaN or infinite
    rolled over the thrust axis pointed below the horizon (metrics.rolled_over_at)
    diverged    the position error exceeded DIVERGED_M
    error       the controller or the simulation raised (its exception's line)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

DIVERGED_M = 20.0  # m: a position error above this is a failed run
TEXT_CHARS = 200   # a fault's text is one line of at most this many characters

# the kinds whose text starts with their own words, in the order they are checked
_WORDED = ("stopped", "non-finite state", "rolled over", "diverged")


@dataclass(frozen=True)
class Fault:
    kind: str    # "stopped", "non-finite state", "rolled over", "diverged" or "error"
    detail: str  # the stop's cause ("speed") or the exception's type ("ValueError"); else ""
    text: str    # the whole line, with its numbers

    @property
    def label(self) -> str:
        """What a table counts and a legend shows: the kind, and the detail where it has one."""
        return f"{self.kind}: {self.detail}" if self.detail else self.kind


def flight_fault(*, non_finite: bool, rolled_over_at: float | None, max_pos_err: float,
                 stopped: dict | None = None) -> Fault | None:
    """The fault of a run that flew to its end (or was stopped), None for none. stopped: the
    simulator's record of the stop ({"time_s", "kind"}), if it stopped the vehicle."""
    if stopped is not None:
        return Fault("stopped", stopped["kind"],
                     f"stopped at t = {stopped['time_s']:.3f} s: {stopped['kind']}")
    if non_finite:
        return Fault("non-finite state", "", "non-finite state")
    if rolled_over_at is not None and not math.isnan(rolled_over_at):
        return Fault("rolled over", "", f"rolled over at t = {rolled_over_at:.3f} s")
    if max_pos_err > DIVERGED_M:
        return Fault("diverged", "", f"diverged (position error {max_pos_err:.3g} m)")
    return None


def error_fault(exc: BaseException) -> Fault:
    """The fault of a run that raised: the exception's first line, as Python prints it."""
    text = f"{type(exc).__name__}: {exc}".splitlines()[0][:TEXT_CHARS]
    return Fault("error", type(exc).__name__, text)


def label_of(text: str) -> str:
    """The label of a fault's text as stored (a campaign's `fault` column); "" for none.
    Campaigns written before this module prefixed an exception's line with "error: "."""
    if not text:
        return ""
    if text.startswith("stopped at"):
        return "stopped: " + text.rsplit(": ", 1)[-1]
    for kind in _WORDED[1:]:
        if text.startswith(kind):
            return kind
    return "error: " + text.removeprefix("error: ").split(": ")[0]
