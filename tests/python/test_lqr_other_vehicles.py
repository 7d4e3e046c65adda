"""The LQR baseline on a vehicle other than the one its gains were designed for (the OS4 of
baselines/gains/lqr.toml): K scaled to the scenario's controller model (lqr.gains_for) keeps
the linear closed loop A - B K, hence the design's poles. Before, the OS4's K
flew the 27 g Crazyflie with a 24 times too stiff altitude loop and 500 times too stiff
attitude loops, commanding rotor speeds it does not have in 40 % of the ticks."""

from pathlib import Path

import numpy as np
import pytest

from osampc.baselines import lqr
from osampc.scenario import load_scenario
from osampc.simulate import simulate
from osampc.baselines.lqr_c import LqrControl

ROOT = Path(__file__).resolve().parents[2]
GAINS = lqr.load_gains(ROOT / "baselines" / "gains" / "lqr.toml")
CRAZYFLIE = load_scenario(ROOT / "scenarios" / "crazyflie-payload.toml")


def _poles(m: lqr.Nominal, K: np.ndarray) -> np.ndarray:
    A, B = lqr.linear_model(m)
    p = np.linalg.eigvals(A - B @ K)
    return np.array(sorted(p, key=lambda z: (round(z.real, 6), round(z.imag, 6))))


def test_the_design_vehicle_gets_its_own_gains_bit_for_bit():
    assert np.array_equal(lqr.gains_for(GAINS, lqr.Nominal()), GAINS["K"])
    assert lqr.library_gains()["model"] == GAINS["model"]  # the fallback's model is the file's


@pytest.mark.parametrize("model", [
    lqr.nominal(CRAZYFLIE),
    lqr.Nominal(mass=2.4, inertia=(0.03, 0.05, 0.08), arm_length=0.4, gravity=9.81),
    lqr.Nominal(mass=1.1, inertia=(0.011, 0.012, 0.02), arm_length=0.2, gravity=3.71),  # Mars
], ids=["crazyflie", "heavy", "low-gravity"])
def test_scaled_gains_keep_the_design_poles(model):
    """eig(A' - B' K') on the other model equals eig(A - B K) of the design, the poles the
    gains file states."""
    K = lqr.gains_for(GAINS, model)
    if model.gravity == lqr.Nominal().gravity:  # then A' = A and B' K' = B K entry by entry
        (A, B), (A2, B2) = lqr.linear_model(lqr.Nominal()), lqr.linear_model(model)
        np.testing.assert_array_equal(A2, A)
        np.testing.assert_allclose(B2 @ K, B @ GAINS["K"], rtol=1e-14, atol=0)
    designed = _poles(lqr.Nominal(), GAINS["K"])
    scaled = _poles(model, K)
    # LAPACK's eigenvalues of two 13 x 13 matrices with the same poles, three times -10 +- 10j,
    # agree to about 1e-10 relative
    np.testing.assert_allclose(scaled, designed, rtol=1e-8)
    written = np.array(GAINS["poles"]["real"]) + 1j * np.array(GAINS["poles"]["imag"])
    np.testing.assert_allclose(scaled, written, rtol=1e-8)  # the gains file's [poles]
    # unscaled, the OS4's K does not place them (the test would not pass without the scaling)
    assert np.max(np.abs(_poles(model, GAINS["K"]) - designed)) > 1.0


def test_lqr_flies_the_crazyflie_within_its_rotors():
    """The C-loop LQR on the Crazyflie scenario: no rotor speed outside [omega_min, omega_max]
    of the true vehicle (unscaled: 39.7 % of the ticks, up to 2,110 rad/s beyond), and an
    altitude error of the size of OSA's with the rotor QP (13.5 mm RMSE), whose poles it
    shares."""
    run = simulate(CRAZYFLIE, controller=LqrControl())
    excess = run.column("rotor_excess")
    omega_max = CRAZYFLIE.vehicle.omega_max
    assert np.max(excess) <= 1e-6 * omega_max, np.max(excess)
    z_err = run.column("z") - run.column("z_ref")
    rmse = float(np.sqrt(np.mean(z_err ** 2)))
    assert rmse < 0.03, rmse


def test_the_python_reference_scales_as_the_c_law():
    """LqrController (the Python reference of the C law) flies the Crazyflie with the same K."""
    c = LqrControl()
    py = lqr.LqrController()
    py.reset(CRAZYFLIE)
    assert np.array_equal(py.K, lqr.gains_for(c.gains, lqr.nominal(CRAZYFLIE)))
