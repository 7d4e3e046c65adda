"""The constrained OSA step (model.md §2e, issue 4): box clipping against the
rotor-space QP, and anti-windup under saturated thrust."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from osampc import _native as nat
from osampc.scenario import load_scenario
from osampc.simulate import simulate

SCENARIOS = Path("scenarios")
ALPHA, BETA = 3.13e-5, 7.5e-7


def _with_constraints(sc, mode: str):
    return sc.model_copy(update={"controller": sc.controller.model_copy(update={"constraints": mode})})


def _commanded_rotor_speed_squares(result) -> np.ndarray:
    """w = A^-1 U of every logged command, from the rotor table of model.md §1."""
    U = np.stack([result.column(f"U{i}") for i in range(1, 5)])
    A = np.array([[ALPHA] * 4,
                  [0, -ALPHA, 0, ALPHA],
                  [-ALPHA, 0, ALPHA, 0],
                  [-BETA, BETA, -BETA, BETA]])
    return np.linalg.solve(A, U)


def _rotor_violations(result) -> int:
    return int(np.count_nonzero(result.column("status").astype(np.int64) & nat.lib.OSA_STATUS_ROTOR_LIMITED))


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.toml")), ids=lambda p: p.stem)
def test_rotor_mode_never_commands_an_impossible_rotor_speed(path):
    sc = _with_constraints(load_scenario(path), "rotor")
    r = simulate(sc)
    w = _commanded_rotor_speed_squares(r)
    lo, hi = sc.vehicle.omega_min**2, sc.vehicle.omega_max**2
    assert w.min() >= lo - 1e-7 * hi and w.max() <= hi * (1 + 1e-7)
    assert _rotor_violations(r) == 0


def test_heavy_lateral_step_box_clipping_asks_for_missing_rotor_speed_and_rotor_qp_does_not():
    box = simulate(load_scenario(SCENARIOS / "heavy-lateral-box.toml"))
    rotor = simulate(load_scenario(SCENARIOS / "heavy-lateral-rotor.toml"))
    n_box = _rotor_violations(box)
    print(f"rotor-limit violations: box {n_box} ticks, rotor {_rotor_violations(rotor)}")
    assert n_box > 50
    assert _rotor_violations(rotor) == 0
    w_box = _commanded_rotor_speed_squares(box)
    assert w_box.max() > 346.2**2 * 1.01 or w_box.min() < -1.0
    # The ESC clips what box mode asks, unseen by the controller: altitude is lost.
    # The rotor QP trades some lateral speed for altitude instead.
    ez_box = np.max(np.abs(box.column("z") - box.column("z_ref")))
    ez_rotor = np.max(np.abs(rotor.column("z") - rotor.column("z_ref")))
    assert ez_rotor < 0.5 * ez_box


def test_box_path_with_diagonal_weights_is_exactly_clipping():
    rng = np.random.default_rng(7)
    ctrl = nat.Controller()
    lo, hi = nat.as_numpy(ctrl.params.U_min), nat.as_numpy(ctrl.params.U_max)
    clipped = 0
    for _ in range(2000):
        _, out = ctrl.update(rng.normal(scale=3, size=3), rng.normal(size=3),
                             rng.normal(scale=0.5, size=3), rng.normal(scale=3, size=3),
                             rng.normal(scale=3, size=3), 0.0, 0.01)
        free, U = nat.as_numpy(out.U_free), nat.as_numpy(out.U)
        assert np.array_equal(U, np.clip(free, lo, hi))
        clipped += not np.array_equal(U, free)
    assert clipped > 100


def _post_drop_overshoot(name: str) -> tuple[float, object]:
    sc = load_scenario(SCENARIOS / f"{name}.toml")
    r = simulate(sc)
    after = r.column("t") >= sc.payload.release_time
    return float(np.max((r.column("z") - r.column("z_ref"))[after])), sc


def test_anti_windup_bounds_the_overshoot_after_a_drop_under_saturated_thrust():
    """With conditional integration the integral holds its loaded value while
    U1 is saturated, so after the drop the loop is the unsaturated linear one:
    e(s) = (dL/M) / P(s), P = s^3 + (3k/h) s^2 + (6k/h^2) s + 6k/h^3 (law 2b).
    Its peak (0.36 m for the 6 N drop) is the overshoot bound we achieve.
    Without anti-windup the paper's behaviour returns: thrown tens of metres up."""
    on, sc = _post_drop_overshoot("windup-aw-on")
    off, _ = _post_drop_overshoot("windup-aw-off")
    alt = sc.controller.altitude
    m = sc.vehicle.mass
    k = alt.q * alt.h**6 / (alt.q * alt.h**6 + 36 * m**2 * alt.r)
    P = [1, 3 * k / alt.h, 6 * k / alt.h**2, 6 * k / alt.h**3]
    _, y = scipy.signal.impulse(([sc.payload.weight_N / m], P), T=np.linspace(0, 10, 20001))
    linear_peak = y.max()
    assert linear_peak == pytest.approx(0.36, abs=0.01)
    assert on == pytest.approx(linear_peak, rel=0.05)
    assert off > 10.0
    assert off > 20 * on
