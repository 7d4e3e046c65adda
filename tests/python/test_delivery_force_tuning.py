"""The force state's tuning on a delivery (docs/model.md §5a, "A delivery's force"): a release
is a step of the payload's weight S at an unknown time; steps at rate lam have the second-order
statistics of a random walk of intensity q = lam S^2, so the Kalman filter with that q is the
best linear estimator of them. Checked on the z channel of §5a (p, v measured at 100 Hz with
sigma = 0.1, d a force on the 0.65 kg vehicle), with the filter's discretisation written here
from the continuous model (Van Loan), not taken from the C core:

- the error variance that the Lyapunov equation predicts for a random-walk truth is what a
  simulated train of random-sign steps gives (the steps are not Gaussian: only their second
  moments enter a linear filter's error);
- over q' in [q/30, 30 q], the filter tuned with q' = q has the smallest error variance;
- the shipped delivery scenarios carry q_force = S^2 / duration of their own payload and run,
  and the flight paper mission is the feasible mission with the estimator.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy import linalg, signal

from sizes import scaled

ROOT = Path(__file__).resolve().parents[2]
M, T, SIGMA = 0.65, 0.01, 0.1
S, DURATION = 6.0, 40.0              # the paper mission's payload and run
Q_STEPS = S**2 / DURATION            # lam S^2, lam = one release per run


def discrete(q_dist: float):
    """(F, Qd) of (p, v, d) with v' = d / M, d' = w, E[w w] = q_dist, by Van Loan."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0 / M], [0.0, 0.0, 0.0]])
    Gq = np.diag([0.0, 0.0, q_dist])
    E = linalg.expm(np.block([[-A, Gq], [np.zeros((3, 3)), A.T]]) * T)
    F = E[3:, 3:].T
    return F, F @ E[:3, 3:]


H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
R = SIGMA**2 * np.eye(2)


def steady_gain(q_dist: float) -> np.ndarray:
    F, Qd = discrete(q_dist)
    P = linalg.solve_discrete_are(F.T, H.T, Qd, R)
    return P @ H.T @ np.linalg.inv(H @ P @ H.T + R)


def error_cov(q_filter: float, q_true: float) -> np.ndarray:
    """Stationary covariance of the posterior error of the q_filter steady filter on a
    random-walk truth of intensity q_true: e_k = (I - K H)(F e_{k-1} - w_k) + K n_k, so
    P = A P A^T + (I - K H) Qd (I - K H)^T + K R K^T with A = (I - K H) F (Lyapunov)."""
    F, Qt = discrete(q_true)
    K = steady_gain(q_filter)
    A = (np.eye(3) - K @ H) @ F
    return linalg.solve_discrete_lyapunov(A, (np.eye(3) - K @ H) @ Qt @ (np.eye(3) - K @ H).T
                                         + K @ R @ K.T)


def test_random_sign_steps_have_the_random_walks_error_variance():
    rng = np.random.default_rng(12)
    n = scaled(4_000_000, 100_000)    # 40,000 s, 1000 steps at full size; 100 at 1/10
    steps = rng.random(n) < T / DURATION
    d = np.cumsum(np.where(steps, S * rng.choice([-1.0, 1.0], n), 0.0))
    F, _ = discrete(Q_STEPS)
    x = np.zeros((n, 3))
    x[:, 2] = d
    # p, v from d exactly as the discretisation propagates them (zero-order hold of d)
    v = np.concatenate([[0.0], np.cumsum(d[:-1]) * T / M])
    p = np.concatenate([[0.0], np.cumsum(v[:-1] * T + d[:-1] * T**2 / (2 * M))])
    x[:, 0], x[:, 1] = p, v
    y = x[:, :2] + SIGMA * rng.standard_normal((n, 2))
    K = steady_gain(Q_STEPS)
    A = (np.eye(3) - K @ H) @ F       # x+_k = A x+_{k-1} + K y_k
    # state: the posterior of the tick before; output A x + K y: this tick's posterior
    est = signal.dlsim(signal.StateSpace(A, K, A, K, dt=T), y,
                       x0=np.zeros(3))[1]
    # the initial transient (the filter starts at 0) is over within 10 s
    err = (est - x)[1000:]
    predicted = np.sqrt(np.diag(error_cov(Q_STEPS, Q_STEPS)))
    measured = err.std(axis=0)
    # the force error is a train of ~100 step responses (1000 at full size): 20 % covers their
    # sampling error; a process of twice the intensity would be 32 % off in the force
    np.testing.assert_allclose(measured, predicted, rtol=0.2)


@pytest.mark.parametrize("component", [0, 1, 2])
def test_the_matched_intensity_is_the_best_linear_tuning(component):
    best = error_cov(Q_STEPS, Q_STEPS)[component, component]
    for factor in (1 / 30, 1 / 10, 1 / 3, 3, 10, 30):
        other = error_cov(Q_STEPS * factor, Q_STEPS)[component, component]
        assert other > best, (factor, other, best)


@pytest.mark.parametrize("name", ["paper-mission", "mission-tight", "thrust-saturating",
                                  "heavy-lateral"])
def test_delivery_scenarios_match_their_release(name):
    sc = tomllib.loads((ROOT / "scenarios" / "flight" / f"{name}.toml").read_text())
    q = sc["payload"]["weight_N"] ** 2 / sc["simulation"]["duration"]
    assert sc["estimator"]["q_force"] == pytest.approx(q, rel=1e-12)


def test_flight_paper_mission_is_the_feasible_mission_on_the_estimate():
    """scenarios/flight/paper-mission.toml repeats scenarios/paper-mission-feasible.toml (the
    campaigns' bases are whole files): nothing but its name, the estimator and its tuning differ."""
    def table(path):
        sc = tomllib.loads(path.read_text())
        return {k: v for k, v in sc.items() if k not in ("name", "description", "estimator")}, sc
    flight, raw = table(ROOT / "scenarios" / "flight" / "paper-mission.toml")
    paper, _ = table(ROOT / "scenarios" / "paper-mission-feasible.toml")
    assert flight == paper
    assert raw["estimator"]["enabled"] is True
