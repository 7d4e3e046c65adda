"""The paper's scenarios end to end, checked against what the equations say
(model.md §2a/2b steady state, §3 scenarios, §4 infeasibility), not against our
own earlier outputs."""

from __future__ import annotations

import numpy as np
import pytest

from osampc.feasibility import check_feasibility
from osampc.scenario import load_scenario
from osampc.simulate import simulate

G, M = 9.81, 0.65


def _run(name: str, n_vehicles: int = 1, seed: int | None = None):
    sc = load_scenario(f"scenarios/{name}.toml")
    return sc, simulate(sc, n_vehicles=n_vehicles, seed=seed)


def _at(result, column: str, t: float, vehicle: int = 0) -> float:
    """Value at the first tick at or after t."""
    times = result.column("t")
    return float(result.column(column, vehicle)[np.searchsorted(times, t - 1e-9)])


def test_fig2_steady_state_error_before_the_drop_is_the_analytic_one():
    """Law 2a (eq. 8) at rest with payload L: e = -(h^2/(2k))((1 - k) g + L/M),
    k = q b^2/(q b^2 + r), b = (h^2/2)/M (model.md §2a with R > 0)."""
    sc, r = _run("paper-fig2")
    h, q, rz = sc.controller.altitude.h, sc.controller.altitude.q, sc.controller.altitude.r
    payload = sc.payload.weight_N
    b = h**2 / 2 / M
    k = q * b**2 / (q * b**2 + rz)
    analytic = -(h**2 / (2 * k)) * ((1 - k) * G + payload / M)
    assert analytic == pytest.approx(-1.16, abs=0.01)
    t = r.column("t")
    before = (t >= 7.0) & (t < 8.0)
    simulated = np.mean(r.column("z")[before] - r.column("z_ref")[before])
    assert simulated == pytest.approx(analytic, rel=0.02)
    # After the drop only the (1 - k) g part is left: a few mm, inside 5 mm.
    after = t >= 18.0
    residual = -(h**2 / (2 * k)) * (1 - k) * G
    err_after = r.column("z")[after] - r.column("z_ref")[after]
    assert np.max(np.abs(err_after)) < 5e-3
    assert np.mean(err_after) == pytest.approx(residual, rel=0.05)


def test_fig2_with_integral_action_tracks_within_1cm_while_loaded():
    _, r = _run("paper-fig2-integral")
    t = r.column("t")
    window = (t >= 6.0) & (t <= 8.0)
    assert r.column("payload")[window & (t < 8.0)].min() > 0, "the payload is on until the drop"
    err = r.column("z")[window] - r.column("z_ref")[window]
    assert np.max(np.abs(err)) < 0.01


def test_paper_mission_as_stated_is_infeasible_and_loses_altitude():
    sc = load_scenario("scenarios/paper-mission.toml")
    report = check_feasibility(sc)
    assert not report.feasible
    text = " ".join(c.message for c in report.checks)
    assert "12.00 N" in text and "12.38 N" in text
    _, r = _run("paper-mission")
    t, z, z_ref = r.column("t"), r.column("z"), r.column("z_ref")
    loaded = (t > 5.0) & (t < 20.0)
    # With U1 held at 12 N < M g + L the vehicle cannot follow its reference:
    # it sinks back while the wind's F_z is not helping.
    assert np.max(z_ref[loaded] - z[loaded]) > 1.0
    assert np.mean(r.column("U1")[loaded] >= 12.0 - 1e-9) > 0.5
    assert abs(_at(r, "z", 20.0) - 4.0) > 0.05


def test_feasible_mission_delivers_at_4m_under_wind_and_noise():
    sc, r = _run("paper-mission-feasible")
    assert check_feasibility(sc).feasible
    assert sc.noise.variance > 0 and sc.wind.model == "paper"
    assert abs(_at(r, "z", sc.payload.release_time) - 4.0) < 0.05
    # Not a lucky seed: over 200 noise realisations, 95 % deliver within 5 cm
    # and the mean error is far smaller than the noise's sigma (0.1 m).
    _, many = _run("paper-mission-feasible", n_vehicles=200, seed=11)
    i = np.searchsorted(many.column("t"), sc.payload.release_time - 1e-9)
    z = many.log[i, :, 3]
    assert np.mean(np.abs(z - 4.0) < 0.05) >= 0.95
    assert abs(np.mean(z - 4.0)) < 0.01


def test_fig6_thrust_below_weight_keeps_the_vehicle_on_the_ground():
    """8 N payload, U1_max = 11.8 N < M g + L = 14.38 N: no lift-off before the drop."""
    sc, r = _run("paper-fig6")
    assert not check_feasibility(sc).feasible
    t = r.column("t")
    loaded = t < sc.payload.release_time
    # The wind's F_z (at most 2.1 N upward) cannot make up 2.58 N.
    assert np.max(r.column("z")[loaded]) == 0.0
    assert np.max(r.column("z")[t > sc.payload.release_time + 2]) > 3.0
