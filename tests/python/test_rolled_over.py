"""A vehicle whose thrust axis points below the horizon is lost, and every output says so.

In heavy-lateral (6.5 N payload, a 6 m step in y on the rigid plant) the LQR with its tilt
limit near 90 degrees (max_tilt = 1.55 rad) turns the vehicle over at the step and it comes
down on the ground; before the roll-over was a fault (stop 27; the LQR had no tilt limit
until stop 29), `osampc compare` listed the run as "ok" and a campaign row had no fault. The
reference here is the definition with cosines, cos(phi) cos(theta) < 0, on the log."""

from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc.campaign import chunks
from osampc.compare.run import run_scenario
from osampc.controllers import build
from osampc.metrics import rolled_over_at, summarize
from osampc.scenario import load_scenario
from osampc.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]
HEAVY_LATERAL = ROOT / "scenarios/heavy-lateral-box.toml"


def overturning():
    """heavy-lateral-box with a tilt limit of 1.55 rad: the LQR's roll passes 90 degrees."""
    sc = load_scenario(HEAVY_LATERAL)
    pos = sc.controller.position.model_copy(update={"max_tilt": 1.55})
    return sc.model_copy(update={"controller": sc.controller.model_copy(update={"position": pos})})


def first_down_by_cosines(cols) -> float | None:
    down = np.flatnonzero(np.cos(cols["phi"]) * np.cos(cols["theta"]) < 0.0)
    return float(cols["t"][down[0]]) if down.size else None


@pytest.fixture(scope="module")
def lqr_log():
    sc, ctl = build("lqr", overturning())
    return sc, simulate(sc, 1, None, controller=ctl, timed=False).columns(0)


def test_the_lqr_rolls_over_in_heavy_lateral(lqr_log):
    sc, cols = lqr_log
    t_down = first_down_by_cosines(cols)
    assert t_down is not None and 8.0 < t_down < 9.0       # at the step of t = 8 s
    assert rolled_over_at(cols) == t_down
    assert summarize(cols, sc)["rolled_over_at_s"] == t_down
    after = cols["t"] >= t_down
    assert np.all(cols["z"][after][-100:] <= 1e-9)          # and it ends on the ground


def test_compare_and_campaign_name_the_roll_over(lqr_log):
    sc, cols = lqr_log
    t_down = first_down_by_cosines(cols)
    run = run_scenario(overturning(), "lqr", name="heavy-lateral-box")
    assert run.status == f"failed: rolled over at t = {t_down:.3f} s"
    values = chunks.fly("lqr", [overturning()], [sc.simulation.seed])[0]
    assert values[nat.RUN_METRICS.index("rolled_over_at")] == t_down
    assert chunks._fault(values) == run.status.removeprefix("failed: ")  # one text for both


def test_an_upright_flight_is_not_a_roll_over():
    """The same scenario under osa-rotor, whose rotor-space QP keeps the thrust (its
    largest tilt is the position loop's 0.6 rad): ok, no fault."""
    run = run_scenario(load_scenario(HEAVY_LATERAL), "osa-rotor", name="heavy-lateral-box")
    assert run.status == "ok"
    cols = {k: run.arrays[k] for k in ("t", "phi", "theta")}
    assert first_down_by_cosines(cols) is None and rolled_over_at(cols) is None
    values = chunks.fly("osa-rotor", [load_scenario(HEAVY_LATERAL)], [1])[0]
    assert np.isnan(values[nat.RUN_METRICS.index("rolled_over_at")])
    assert chunks._fault(values) == ""


def test_the_plot_legend_names_what_failed():
    """compare's overlay plot labels a failed run with the status's words, not its numbers
    (a legend of full statuses squeezed the axes off the figure)."""
    from osampc.compare.render import _failure
    assert _failure("failed: rolled over at t = 8.27 s") == "rolled over"
    assert _failure("failed: diverged (position error 30.5 m)") == "diverged"
    assert _failure("failed: non-finite state") == "non-finite state"
    assert _failure("failed: ValueError: bad thing") == "error: ValueError"
