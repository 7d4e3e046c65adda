"""Tuning of the C baselines: the gains files equal the procedure, the C
defaults equal the files, and the placed polynomials have the design poles."""


import numpy as np
import pytest

from osampc import _native as nat
from pathlib import Path

from osampc.baselines import tuning as T

GAINS = Path(__file__).resolve().parents[2] / "baselines" / "gains"


def test_gain_files_equal_the_procedure():
    for name, text in T.expected_files().items():
        assert (GAINS / name).read_text(encoding="utf-8") == text, (
            f"{name} is stale: run `python -m osampc.baselines.tuning --write`")


@pytest.mark.parametrize("h,c", [(0.1, None), (0.5, None), (1.0, None), (0.1, 0.25), (0.5, 0.25)])
def test_placed_polynomials_have_the_design_poles(h, c):
    if c is None:
        kp, kd = T.place_pd(h)
        roots = np.roots([1, kd, kp])
    else:
        kp, kd, ki = T.place_pid(h, c)
        roots = np.roots([1, kd, kp, ki])
    assert np.sort_complex(roots) == pytest.approx(np.sort_complex(T.design_poles(h, c)), rel=1e-9)


def _close(a, b):
    return abs(a - b) <= 1e-6 * max(1.0, abs(b))  # float build: osa_real is float


def test_c_defaults_equal_the_files():
    pid = T.load_gains("pid.toml", GAINS)
    p = nat.new("osa_pid_params")
    nat.lib.osa_pid_params_default(p)
    for k in range(2):
        assert _close(p.pos_kp[k], pid["position"]["kp"][k]) and _close(p.pos_kd[k], pid["position"]["kd"][k])
        assert p.pos_ki[k] == 0.0
    for name in ("kp", "kd", "ki", "i_limit"):
        assert _close(getattr(p, f"alt_{name}"), pid["altitude"][name]), name
    for k in range(3):
        for name in ("kp", "kd", "ki"):
            assert _close(getattr(p, f"att_{name}")[k], pid["attitude"][name][k])
    assert _close(p.att_i_limit, pid["attitude"]["i_limit"])
    assert nat.lib.osa_pid_params_check(p) == 0

    se3 = T.load_gains("se3.toml", GAINS)["se3"]
    q = nat.new("osa_se3_params")
    nat.lib.osa_se3_params_default(q)
    for name in ("kx", "kv", "ki", "kR", "kW"):
        for k in range(3):
            assert _close(getattr(q, name)[k], se3[name][k]), name
    assert nat.lib.osa_se3_params_check(q) == 0


def test_bandwidths_are_osas():
    pid = T.load_gains("pid.toml", GAINS)["procedure"]
    assert pid["omega_n_attitude"] == pytest.approx(14.142, abs=1e-3)
    assert pid["omega_n_altitude"] == pytest.approx(2.828, abs=1e-3)
    assert pid["omega_n_position"] == pytest.approx(1.414, abs=1e-3)
