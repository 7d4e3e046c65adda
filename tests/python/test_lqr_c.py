"""The LQR baseline in C (baselines/src/lqr.c, issue 5): it is the law of lqr.py.

- The C controller and the Python reference law (lqr.LqrController through the
  cffi callback) give the same trajectory, command, references, integral and
  status bits to 1e-9 on the feasible mission (measurement noise, wind, 6 N payload
  dropped at 20 s), the thrust-saturating and turbulence benchmarks, and on the
  mission with U1_max lowered so that the anti-windup holds the integral.
- The C defaults are baselines/gains/lqr.toml; "lqr" of the controller registry runs the C one.
"""

from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc import controllers
from osampc.baselines import lqr
from osampc.baselines.lqr_c import LqrControl
from osampc.scenario import load_scenario
from osampc.simulate import PythonController, simulate

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "scenarios" / "bench"
HELD = nat.lib.OSA_STATUS_INTEGRAL_HELD
SAT_U1 = nat.lib.OSA_STATUS_SAT_U1


def _both(sc):
    c = simulate(sc, controller=LqrControl())
    py = simulate(sc, controller=controllers.python_callback(lqr.LqrController(), sc, PythonController))
    return c, py


@pytest.mark.parametrize("name", ["mission-feasible", "thrust-saturating", "turbulence"])
def test_c_equals_the_python_law(name):
    sc = load_scenario(BENCH / f"{name}.toml")
    c, py = _both(sc)
    assert c.controller == "lqr" and c.log.shape == py.log.shape
    diff = np.abs(c.log[:, 0, :] - py.log[:, 0, :])     # every column: state, U, refs, e_z0, status
    assert np.isfinite(c.log).all()
    assert diff.max() < 1e-9, {n: float(d) for n, d in zip(nat.LOG_COLUMNS, diff.max(axis=0)) if d >= 1e-9}
    status = c.column("status").astype(int)
    assert np.array_equal(status, py.column("status").astype(int))
    if name == "mission-feasible":
        assert sc.noise.variance > 0                        # the noise is on
        assert np.any(status & SAT_U1)                      # and the box is reached


def test_anti_windup_path_agrees():
    """U1_max below the thrust the take-off needs: U1 clamped, integral held, in both."""
    sc = load_scenario(BENCH / "mission-feasible.toml")
    ctl = sc.controller.model_copy(update={"U_max": [7.5, *sc.controller.U_max[1:]]})
    sc = sc.model_copy(update={"controller": ctl})
    c, py = _both(sc)
    status = c.column("status").astype(int)
    assert np.count_nonzero(status & HELD) > 10
    assert np.array_equal(status, py.column("status").astype(int))
    assert np.abs(c.log - py.log)[:, 0, :].max() < 1e-9


def test_c_defaults_equal_the_gains_file():
    p = nat.new("osa_lqr_params")
    nat.lib.osa_lqr_params_default(p)
    K = np.array([list(p.K[i]) for i in range(4)])
    np.testing.assert_allclose(K, lqr.load_gains()["K"], rtol=1e-6, atol=0)
    m = lqr.Nominal()
    assert p.U_hover[0] == pytest.approx(m.mass * m.gravity, rel=1e-6)
    assert p.anti_windup == 1
    assert nat.lib.osa_lqr_params_check(p) == 0


def test_c_header_is_the_gains_file():
    """baselines/src/lqr_gains.h (osa_lqr_params_default's K) is generated from the file."""
    assert lqr.C_HEADER.read_text(encoding="utf-8") == lqr.gains_c_header(lqr.load_gains()), (
        "stale: run `python -m osampc.baselines.lqr --write`")


def test_compare_runs_the_c_controller():
    sc = load_scenario(BENCH / "hover-noise-0.toml")
    assert isinstance(controllers.build("lqr", sc)[1], LqrControl)


def test_bad_gains_are_refused():
    bad = dict(lqr.load_gains())
    bad["K"] = np.where(np.arange(52).reshape(4, 13) == 7, np.nan, bad["K"])
    sc = load_scenario(BENCH / "hover-noise-0.toml")
    with pytest.raises(ValueError, match="osa_lqr_params_check"):
        simulate(sc, controller=LqrControl(bad))


def test_tilt_limit_agrees_and_keeps_heavy_lateral_upright():
    """heavy-lateral's 6 m step asks the LQR for more than max_tilt: the limit binds, in C
    and in the Python law alike, and the vehicle stays upright (without the
    limit it turned over at the step, tests/python/test_rolled_over.py)."""
    sc = load_scenario(ROOT / "scenarios" / "heavy-lateral-box.toml")
    c, py = _both(sc)
    status = c.column("status").astype(int)
    assert np.count_nonzero(status & nat.lib.OSA_STATUS_TILT_LIMITED) > 10
    assert np.array_equal(status, py.column("status").astype(int))
    assert np.abs(c.log - py.log)[:, 0, :].max() < 1e-9
    tilt = np.hypot(c.column("phi_ref"), c.column("theta_ref"))
    assert tilt.max() <= sc.controller.position.max_tilt * (1 + 1e-12)
    cols = c.columns(0)
    assert np.all(np.cos(cols["phi"]) * np.cos(cols["theta"]) > 0.5)   # never beyond 60 deg
