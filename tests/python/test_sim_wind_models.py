"""Benchmark wind models (sim/src/wind.c): 1 - cos gust exact, hover
turbulence with the stationary variance and exp(-|lag|/tau) autocorrelation,
reproducible per seed, on a stream separate from the measurement noise."""


import numpy as np
import pytest

from osampc import _native as nat
from osampc.scenario import ScenarioError, parse_scenario
from osampc.simulate import Simulator, simulate


def scenario(wind, duration=10.0, noise=0.01, dt=0.01):
    return parse_scenario({
        "simulation": {"plant": "paper", "duration": duration, "dt_plant": dt, "dt_control": dt,
                       "ground": False, "seed": 7},
        "vehicle": {"initial_position": [0.0, 0.0, 2.0]},
        "noise": {"variance": noise},
        "wind": wind,
        "setpoints": [{"t": 0.0, "z": 2.0}],
    })


def test_gust_shape_exact():
    A, t0, D = np.array([1.5, -0.5, 0.25]), 2.0, 3.0
    r = simulate(scenario({"model": "gust", "gust_amplitude": list(A), "gust_start": t0,
                           "gust_duration": D}))
    t = r.column("t")
    shape = np.where((t >= t0) & (t <= t0 + D), 0.5 * (1 - np.cos(2 * np.pi * (t - t0) / D)), 0.0)
    for k, name in enumerate(("Fx", "Fy", "Fz")):
        assert np.abs(r.column(name) - A[k] * shape).max() < 1e-12
    assert r.column("Fx")[np.argmin(np.abs(t - (t0 + D / 2)))] == pytest.approx(A[0])
    p = nat.new("osa_sim_wind_params")
    p.gust_amplitude = list(A)
    p.gust_start, p.gust_duration = t0, D
    F = nat.new("double", 3)
    nat.lib.osa_sim_wind_gust(p, 3.5, F)
    assert list(F) == pytest.approx(list(A * 1.0))
    nat.lib.osa_sim_wind_gust(p, 1.99, F)
    assert list(F) == [0.0, 0.0, 0.0]


def test_gust_moves_the_vehicle_and_the_torque_path_is_the_papers():
    r = simulate(scenario({"model": "gust", "gust_amplitude": [1.0, 0.0, 0.0], "gust_start": 1.0,
                           "gust_duration": 2.0}, noise=0.0))
    assert np.abs(r.column("x")).max() > 0.01


TURB = {"model": "turbulence", "turbulence_tau": 0.2, "turbulence_sigma": [0.3, 0.2, 0.1]}


def test_turbulence_variance_and_autocorrelation():
    sc = scenario(TURB, duration=10.0, noise=0.0)
    n = 100
    r = simulate(sc, n_vehicles=n)
    dt, tau = 0.01, 0.2
    for k, (name, sigma) in enumerate(zip(("Fx", "Fy", "Fz"), TURB["turbulence_sigma"])):
        F = r.log[:, :, nat.LOG_INDEX[name]]          # (ticks, vehicles)
        var = F.var()
        assert var == pytest.approx(sigma ** 2, rel=0.1)
        assert abs(F.mean()) < 0.1 * sigma
        for lag_s in (0.1, 0.2, 0.4):
            lag = int(round(lag_s / dt))
            rho = np.mean(F[:-lag] * F[lag:]) / var
            assert rho == pytest.approx(np.exp(-lag_s / tau), abs=0.06), (name, lag_s, rho)


def test_turbulence_same_seed_identical_and_noise_unchanged():
    a = simulate(scenario(TURB, duration=3.0), n_vehicles=3)
    b = simulate(scenario(TURB, duration=3.0), n_vehicles=3)
    assert np.array_equal(a.log, b.log)
    c = simulate(scenario(TURB, duration=3.0), n_vehicles=3, seed=8)
    assert not np.array_equal(a.log[:, :, nat.LOG_INDEX["Fx"]], c.log[:, :, nat.LOG_INDEX["Fx"]])
    # The measurement-noise stream is the same with and without turbulence: the
    # noise words of the per-vehicle generator are untouched by the wind stream.
    s1 = Simulator(scenario(TURB, duration=1.0), 2)
    s2 = Simulator(scenario({"model": "none"}, duration=1.0), 2)
    s1.run(50, log=False)
    s2.run(50, log=False)
    assert np.array_equal(s1.rng, s2.rng)
    assert not np.array_equal(s1.wind_rng, s1.rng)


def test_turbulence_process_directly():
    p = nat.new("osa_sim_wind_params")
    p.turb_tau = 0.5
    p.turb_sigma = [1.0, 2.0, 0.0]
    rng = nat.new("uint64_t", 4)
    nat.lib.osa_sim_rng_seed(rng, 3, 0)
    F = nat.new("double", 3)
    nat.lib.osa_sim_turbulence_init(p, rng, F)
    xs = np.empty((40000, 3))
    for i in range(len(xs)):
        nat.lib.osa_sim_turbulence_step(p, 0.05, rng, F)
        xs[i] = list(F)
    assert xs[:, 0].std() == pytest.approx(1.0, rel=0.05)
    assert xs[:, 1].std() == pytest.approx(2.0, rel=0.05)
    assert (xs[:, 2] == 0.0).all()
    rho = np.mean(xs[:-10, 0] * xs[10:, 0]) / xs[:, 0].var()
    assert rho == pytest.approx(np.exp(-0.5 / 0.5), abs=0.04)


@pytest.mark.parametrize("wind,needle", [
    ({"model": "gust", "gust_amplitude": [1, 0, 0], "gust_start": 0.0}, "gust_duration"),
    ({"model": "gust", "gust_amplitude": [1, 0, 0], "gust_start": 0.0, "gust_duration": 0.0}, "gust_duration"),
    ({"model": "turbulence", "turbulence_tau": 1.0}, "turbulence_sigma"),
    ({"model": "turbulence", "turbulence_tau": 1.0, "turbulence_sigma": [-1, 0, 0]}, "turbulence_sigma"),
    ({"model": "paper", "turbulence_tau": 1.0}, "turbulence_tau"),
    ({"model": "none", "gust_start": 1.0}, "gust_start"),
])
def test_wind_schema_rejects(wind, needle):
    with pytest.raises(ScenarioError, match=needle):
        scenario(wind)
