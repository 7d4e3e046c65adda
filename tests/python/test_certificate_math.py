"""Stability certificate (model.md §2f, osampc.certificate) against mathematics."""

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import minimize_scalar

from osampc.certificate import (bound_from_theta, certificate, channel_block, l1_peak_bound,
                                lyapunov_S, spec_lambda, ultimate_bound)
from osampc.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _spec_order(h):
    """Block-diagonal (per channel, (e, de)) -> model.md's (e1; e2) ordering."""
    blocks = scipy.linalg.block_diag(*[channel_block(hi) for hi in h])
    P = np.zeros((8, 8))
    for c in range(4):
        P[c, 2 * c] = 1.0
        P[4 + c, 2 * c + 1] = 1.0
    return P @ blocks @ P.T


def test_k1_blocks_are_spec_lambda():
    h = [0.5, 0.1, 0.1, 0.1]
    assert np.allclose(_spec_order(h), spec_lambda(h))


@pytest.mark.parametrize("h", [0.01, 0.1, 0.5, 1.0, 5.0])
@pytest.mark.parametrize("k", [0.4, 0.91, 1.0])
def test_blocks_hurwitz_and_lyapunov_residual(h, k):
    for integral in (False, True):
        A = channel_block(h, k, integral)
        assert np.all(np.linalg.eigvals(A).real < 0)
        S = lyapunov_S(A)
        assert np.all(np.linalg.eigvalsh(S) > 0)
        assert np.max(np.abs(A.T @ S + S @ A + np.eye(A.shape[0]))) < 1e-9 * max(1, np.abs(S).max())


def test_integral_block_poles_match_spec():
    # model.md §2b: for h = 0.5 (r_z -> 0, k = 1) the poles are -3.19 and -1.40 +- 3.61j.
    ev = sorted(np.linalg.eigvals(channel_block(0.5, 1.0, True)), key=lambda z: z.imag)
    assert ev[1].real == pytest.approx(-3.19, abs=0.01) and abs(ev[1].imag) < 1e-9
    assert ev[0].real == pytest.approx(-1.40, abs=0.01)
    assert abs(ev[0].imag) == pytest.approx(3.61, abs=0.01)


def test_2x2_lyapunov_closed_form():
    # x'' + b x' + a x: S = [[b/(2a) + (a+1)/(2b), 1/(2a)], [1/(2a), (1 + 1/a)/(2b)]]
    h = 0.1
    a, b = 2 / h**2, 2 / h
    S = lyapunov_S(channel_block(h))
    assert S[0, 1] == pytest.approx(1 / (2 * a))
    assert S[1, 1] == pytest.approx((1 + 1 / a) / (2 * b))
    assert S[0, 0] == pytest.approx(b / (2 * a) + (a + 1) / (2 * b))


def test_theta_half_minimises_the_bound():
    Lam = spec_lambda([0.5, 0.1, 0.1, 0.1])
    r = ultimate_bound(Lam, np.vstack([np.zeros((4, 4)), np.eye(4)]), 3.0)
    fun = lambda th: bound_from_theta(th, r["lambda_min_S"], r["lambda_max_S"],  # noqa: E731
                                      r["lambda_min_T"], 3.0, r["B_norm"])
    best = minimize_scalar(fun, bounds=(1e-6, 1 - 1e-6), method="bounded")
    assert best.x == pytest.approx(0.5, abs=1e-4)
    assert fun(0.5) == pytest.approx(r["bound"])
    # and the closed form: gamma ||B|| lmax^1.5 / (lminT sqrt(lminS) sqrt(theta (1 - theta)))
    closed = 3.0 * r["lambda_max_S"] ** 1.5 / (r["lambda_min_T"] * math.sqrt(r["lambda_min_S"]) * 0.5)
    assert r["bound"] == pytest.approx(closed)


def test_bound_linear_in_gamma():
    Lam = spec_lambda([0.5, 0.1, 0.1, 0.1])
    B = np.vstack([np.zeros((4, 4)), np.eye(4)])
    b1 = ultimate_bound(Lam, B, 1.0)["bound"]
    for g in (0.1, 2.0, 37.5):
        assert ultimate_bound(Lam, B, g)["bound"] == pytest.approx(g * b1)


def test_scenario_bound_scales_with_disturbance():
    sc = load_scenario(SCENARIOS / "paper-fig2.toml")  # no noise, no wind: only the payload
    d = sc.model_dump()
    c1 = certificate(sc)
    d["payload"]["weight_N"] = 12.0
    from osampc.scenario import parse_scenario
    c2 = certificate(parse_scenario(d))
    g1, g2 = c1.channels[0].gamma_max, c2.channels[0].gamma_max
    assert g2 > g1
    assert c2.bound / c1.bound == pytest.approx(g2 / g1, rel=1e-9)


def _simulate_linear(A, u_of, E0, t_end, dt=1e-3):
    """RK4 of E' = A E + u(t, E)."""
    E = np.array(E0, dtype=float)
    out = [np.linalg.norm(E)]
    t = 0.0
    for _ in range(int(t_end / dt)):
        f = lambda tt, x: A @ x + u_of(tt, x)  # noqa: E731
        k1 = f(t, E)
        k2 = f(t + dt / 2, E + dt / 2 * k1)
        k3 = f(t + dt / 2, E + dt / 2 * k2)
        k4 = f(t + dt, E + dt * k3)
        E = E + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        out.append(np.linalg.norm(E))
    return np.array(out)


@pytest.mark.parametrize("integral", [False, True])
def test_linear_error_system_stays_inside_bound(integral):
    """Worst-case-like disturbances of norm gamma_max: the bang-bang u = gamma B^T S E / |.|
    that maximises dV/dt, a constant and a random one; after the transient ||E|| is inside
    both the Lyapunov bound and the l1 bound (the l1 bound is the exact worst case)."""
    A = scipy.linalg.block_diag(channel_block(0.5, 0.91, integral), channel_block(0.1, 0.996))
    n = A.shape[0]
    S = lyapunov_S(A)
    gamma = 5.0
    u_max = np.zeros(n)
    u_max[n // 2 - 1 if not integral else 2] = gamma / math.sqrt(2)
    u_max[-1] = gamma / math.sqrt(2)
    res = ultimate_bound(A, np.eye(n), float(np.linalg.norm(u_max)))
    l1 = np.linalg.norm(l1_peak_bound(A, np.eye(n), u_max))
    rng = np.random.default_rng(3)
    cases = {
        "bang": lambda t, E: u_max * np.sign(S @ E + 1e-300),
        "const": lambda t, E: u_max,
        "random": lambda t, E: u_max * rng.uniform(-1, 1, n),
    }
    for name, u in cases.items():
        nE = _simulate_linear(A, u, np.zeros(n), 20.0)
        tail = nE[len(nE) // 2:]
        assert tail.max() <= res["bound"], name
        assert tail.max() <= l1 * (1 + 1e-3), name
    assert res["bound"] > l1  # the Lyapunov bound is the conservative one


def test_certificate_numbers_of_the_mission():
    c = certificate(load_scenario(SCENARIOS / "paper-mission-feasible.toml"))
    d = c.to_dict()
    ws = d["whole_system"]
    assert ws["hurwitz"] and ws["S_positive_definite"] and ws["lyapunov_residual"] < 1e-9
    assert d["theta"] == 0.5
    z = d["channels"][0]
    assert z["integral"] and z["delta_max"] == pytest.approx(3 * 0.1)
    assert z["gamma"]["payload L/M"] == pytest.approx(6.0 / 0.65)
    # wind: max |F_z| = max |0.1 sin(4 pi t) + 2 cos(pi t / 10)| <= 2.1 N
    assert 2.0 <= z["gamma"]["wind |F_z|/M"] * 0.65 <= 2.1 + 1e-9
    phi = d["channels"][1]
    assert phi["w_max"] == pytest.approx(phi["gamma_max"] + phi["noise_gain"][0] * 0.3
                                         + phi["noise_gain"][1] * 0.3)
    assert d["per_channel_bound_rss"] <= d["ultimate_bound"]
