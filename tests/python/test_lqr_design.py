"""LQR baseline (issue 5): the gains file is the design procedure's output, and the
closed-loop poles on the linear model are the design's (python-control)."""

import tomllib
from pathlib import Path

import control
import numpy as np
import pytest

from osampc.baselines import lqr

GAINS = Path(__file__).resolve().parents[2] / "baselines" / "gains" / "lqr.toml"


@pytest.fixture(scope="module")
def design():
    return lqr.design()


def _sorted(p) -> np.ndarray:
    p = np.asarray(p)
    return np.array(sorted(p, key=lambda z: (round(z.real, 6), round(z.imag, 6))))


def _numbers(text: str) -> dict:
    return tomllib.loads(text)


def test_gains_file_equals_the_procedure(design):
    """baselines/gains/lqr.toml is what `python -m osampc.baselines.lqr --write` writes now."""
    written = _numbers(GAINS.read_text(encoding="utf-8"))
    fresh = _numbers(lqr.gains_toml(design))
    assert written["model"] == fresh["model"]
    assert written["weights"]["states"] == fresh["weights"]["states"]
    # The pole targets fix the weights to about 1e-8 relative only (the least squares is flat
    # along the integral weight): on another CPU's BLAS kernels q_zi moved by 1.2e-8 while K
    # moved by 6e-9 and the poles by 7e-9 (docs/decisions.md, "The LQR gains file across
    # machines"). The gains and poles, which the controller flies, are held tighter below.
    for key in ("Q_diag", "R_diag", "bryson_Q_diag"):
        np.testing.assert_allclose(written["weights"][key], fresh["weights"][key],
                                   rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(written["gains"]["K"], fresh["gains"]["K"], rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(written["poles"]["real"], fresh["poles"]["real"], rtol=1e-7, atol=1e-9)


def test_closed_loop_poles_are_the_design_targets(design):
    """eig(A - B K) of the written K, through python-control: OSA's attitude and position
    pairs exactly; the altitude block as documented (LQR cannot reach law 2b's poles)."""
    A, B = lqr.linear_model()
    K = lqr.load_gains(GAINS)["K"]
    sys_cl = control.ss(A - B @ K, B, np.eye(13), np.zeros((13, 4)))
    poles = _sorted(control.poles(sys_cl))
    want = _sorted(np.concatenate([
        lqr.osa_pair(0.1), lqr.osa_pair(0.1), lqr.osa_pair(0.1),   # phi, theta, psi: -10 +- 10j
        lqr.osa_pair(1.0), lqr.osa_pair(1.0),                      # x, y: -1 +- 1j
    ]))
    xy_att_psi = _sorted(np.array([p for p in poles if abs(abs(p) - 3.514) > 0.01]))
    np.testing.assert_allclose(xy_att_psi, want, atol=1e-6)
    # altitude with integral: the least-squares fit lands on a third-order Butterworth pattern
    # of radius 3.514 rad/s (OSA law 2b: -3.19, -1.40 +- 3.61j), documented in lqr.py
    z = np.array([p for p in poles if abs(abs(p) - 3.514) <= 0.01])
    assert z.size == 3
    np.testing.assert_allclose(np.abs(z), 3.514, atol=2e-3)
    assert np.all(z.real < 0)
    # the poles stated in the gains file are these
    g = lqr.load_gains(GAINS)["poles"]
    np.testing.assert_allclose(_sorted(np.array(g["real"]) + 1j * np.array(g["imag"])),
                               poles, atol=1e-7)


def test_gains_are_block_decoupled(design):
    K = design["K"]
    for name, (idx, j) in lqr.BLOCKS.items():
        others = [k for k in range(13) if k not in idx]
        assert np.all(K[j, others] == 0.0), name
