"""osampc tune (model.md §2i): the weights place the poles of the SIMULATED loop.

The tuned OSA is linearised on plant "paper" at 1 kHz (osampc.linearise: central
differences of the one-tick map of the whole simulation, about hover), and the continuous
poles log(eig)/dt of each channel's block must lie within 2 % of the poles tune reports as
achieved. Also: a reachable target is achieved exactly, the LQR's Butterworth altitude
triple is reported as unreachable, and bad --poles are one-line errors (exit 2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc.cli import main
from osampc.flight import OsaTunedControl
from osampc.linearise import hover_scenario, linearise
from osampc.scenario import load_scenario
from osampc.linearise import relative_difference as relative_error
from osampc.tune import altitude_poles, cascade_poles, lqr_pattern, tune, yaw_poles

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper-mission.toml"
DT = 1e-3
SETTLE_S = 20.0
BLOCKS = {"z": ["z", "vz", "e_z0"], "x": ["x", "vx", "theta", "theta_dot"],
          "y": ["y", "vy", "phi", "phi_dot"], "yaw": ["psi", "psi_dot"]}


def _tuned_only(p, sc, poles=None):
    tune(sc, poles).apply(p)


def _simulated_poles(poles=None):
    sc = load_scenario(SCENARIO)
    hov = hover_scenario(sc, DT, SETTLE_S)
    ctl = OsaTunedControl(lambda p, s: _tuned_only(p, s, poles), name="tuned")
    lin = linearise(hov, ctl, settle_ticks=round(SETTLE_S / DT))
    return tune(sc, poles), {k: lin.poles(v) for k, v in BLOCKS.items()}


def _reachable_poles():
    """Poles of known weights (the forward model of §2i): a reachable target per channel."""
    M = load_scenario(SCENARIO).model_value("mass")
    Q = np.array([[50.0, 12.0], [12.0, 8.0]])
    return {"z": altitude_poles(0.6, 1.0 / M, Q, 0.02),
            "xy": cascade_poles(0.12, 0.9, 1.3, 0.8),
            "yaw": yaw_poles(0.15, 0.7)}


@pytest.mark.parametrize("poles", [None, "reachable"], ids=["lqr-pattern", "user-poles"])
def test_simulated_loop_has_the_achieved_poles(poles):
    t, sim = _simulated_poles(_reachable_poles() if poles else None)
    want = {"z": t.channels["z"].achieved, "x": t.channels["xy"].achieved,
            "y": t.channels["xy"].achieved, "yaw": t.channels["yaw"].achieved}
    for k in BLOCKS:
        err = relative_error(sim[k], want[k])
        print(f"{k}: simulated {np.round(np.sort_complex(sim[k]), 4)}, achieved "
              f"{np.round(np.sort_complex(want[k]), 4)}, rel. {err:.3%}")
        assert err <= 0.02, (k, sim[k], want[k])


def test_reachable_targets_are_achieved_exactly():
    sc = load_scenario(SCENARIO)
    poles = _reachable_poles()
    t = tune(sc, poles)
    for ch, p in poles.items():
        assert t.channels[ch].exact
        assert relative_error(t.channels[ch].achieved, p) < 1e-9, ch


def test_lqr_pattern_attitude_exact_altitude_unreachable():
    t = tune(load_scenario(SCENARIO))
    lqr = lqr_pattern()
    # the LQR's attitude and position poles are OSA's R = 0 limit: placed to K_MAX
    assert relative_error(t.channels["xy"].achieved, lqr["xy"]) < 1e-3
    assert relative_error(t.channels["yaw"].achieved, lqr["yaw"]) < 1e-3
    # its Butterworth altitude triple is outside what law 2b reaches
    assert not t.channels["z"].exact
    assert np.all(np.real(t.channels["z"].achieved) < 0)


def test_damping_above_one_over_root_two_is_unreachable():
    """s² + (2k/h) s + 2k/h² has damping sqrt(k/2) <= 1/sqrt(2) for k <= 1."""
    t = tune(load_scenario(SCENARIO), {"yaw": [-8 + 6j, -8 - 6j]})   # damping 0.8
    assert not t.channels["yaw"].exact and "1/√2" in t.channels["yaw"].note


@pytest.mark.parametrize("arg, words", [
    ("z=-1,-2", "3 poles"), ("yaw=1,-2", "negative real part"), ("q=-1,-2", "unknown channel"),
    ("yaw=-1+2j,-3", "conjugate"), ("yaw", "CHANNEL="), ("yaw=a,b", "numbers")])
def test_bad_poles_are_one_line_errors(arg, words, capsys):
    assert main(["tune", str(SCENARIO), "--poles", arg]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1, err


def test_cli_prints_the_achieved_poles(capsys):
    assert main(["tune", str(SCENARIO)]) == 0
    out = capsys.readouterr().out
    assert "achieved" in out and "Qbar[0][1]" in out
    assert nat.lib.OSA_ALLOC_PRIORITIZED == 1
