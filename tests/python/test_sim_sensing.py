"""Issue 11, the sensing model "imu+position" (sim/src/sensing.c) against physics and
statistics: the accelerometer reads the specific force (thrust, not gravity), the gyroscope
the body rates, each with the white noise and bias random walk of its stated density; the
position sensor samples at its rate and arrives a latency late; the paper's noise stream
is not touched."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from osampc import _native as nat
from osampc.scenario import load_scenario, parse_scenario
from osampc.simulate import PythonController, simulate

N = 200  # vehicles (noise realisations)


def scenario(**sensing):
    return parse_scenario({
        "simulation": {"plant": "rigid", "duration": 2.0},
        "vehicle": {"initial_position": [0.0, 0.0, 2.0]},
        "sensing": {"model": "imu+position", **sensing},
        "setpoints": [{"t": 0, "z": 2.0}],
    })


class Constant(PythonController):
    """U = (thrust_ratio M g, 0, 0, U4): hover (ratio 1) or a steady climb, and a yaw torque."""

    def __init__(self, M, g, thrust_ratio=1.0, U4=0.0):
        self.U = (thrust_ratio * M * g, 0.0, 0.0, U4)

    def update(self, vehicle, m, sp, dt, out):
        for k in range(4):
            out.U[k] = self.U[k]
        return 0


def run(sc, **kw):
    ctl = Constant(sc.vehicle.mass, sc.vehicle.gravity, **kw)
    return simulate(sc, n_vehicles=N, controller=ctl, timed=False)


def col(r, name):
    return r.log[:, :, nat.LOG_INDEX[name]]


def variance_ok(samples, expected_var, p=1e-3):
    """The sample variance of independent draws inside its chi^2 band (two-sided p)."""
    n = samples.size
    ratio = samples.var(ddof=1) / expected_var
    return chi2.ppf(p / 2, n - 1) / (n - 1) < ratio < chi2.ppf(1 - p / 2, n - 1) / (n - 1)


def test_hovering_imu_reads_gravity_up_and_its_noise():
    sc = scenario()
    s = sc.sensing
    r = run(sc)
    g = sc.vehicle.gravity
    assert np.allclose(col(r, "z"), 2.0) and np.allclose(col(r, "phi_dot"), 0.0)
    T = 1.0 / s.imu_rate
    for k in (10, 100, 199):  # ticks: 0.1, 1, 1.99 s
        t = col(r, "t")[k, 0]
        # at rest the accelerometer reads +g up (the rotors' thrust), no bias walk by default
        acc = col(r, "acc_z")[k] - g
        assert abs(acc.mean()) < 4 * s.accel_noise_density / np.sqrt(T) / np.sqrt(N)
        assert variance_ok(acc, s.accel_noise_density**2 / T)
        for axis in "xyz":
            # gyro: white noise plus a bias that has walked for t seconds
            gyro = col(r, f"gyro_{axis}")[k]
            assert variance_ok(gyro, s.gyro_noise_density**2 / T + s.gyro_bias_walk**2 * t)
        for axis in "xy":
            assert variance_ok(col(r, f"acc_{axis}")[k], s.accel_noise_density**2 / T)
    # position noise, 1 mm
    err = col(r, "x_meas")[5:] - col(r, "x")[5:]
    assert variance_ok(err[50], sc.sensing.position.values()[1] ** 2)


def test_accelerometer_reads_thrust_not_gravity():
    """Climbing at U1 = 1.2 M g: the specific force is U1 / M = 1.2 g, the world
    acceleration 0.2 g."""
    sc = scenario()
    r = run(sc, thrust_ratio=1.2)
    g = sc.vehicle.gravity
    acc = col(r, "acc_z")[20:]
    assert acc.mean() == pytest.approx(1.2 * g, abs=4 * 0.0877 / np.sqrt(acc.size))
    vz = col(r, "vz")[:, 0]
    assert np.diff(vz).mean() / sc.simulation.dt_control == pytest.approx(0.2 * g, rel=1e-6)


def test_gyroscope_reads_the_body_rates():
    sc = scenario()
    r = run(sc, U4=0.01)  # a yaw torque: the yaw rate ramps up
    rate = col(r, "psi_dot")[:, 0]
    assert rate[-1] > 0.5
    err = col(r, "gyro_z") - rate[:, None]
    t = col(r, "t")[:, 0]
    s = sc.sensing
    sd = np.sqrt(s.gyro_noise_density**2 * s.imu_rate + s.gyro_bias_walk**2 * t[-1])
    assert np.all(np.abs(err.mean(axis=1)) < 4.5 * sd / np.sqrt(N))


@pytest.mark.parametrize("preset", ["mocap", "gnss"])
def test_position_arrives_a_latency_late(preset):
    """Climbing: the position a tick shows is the sample taken at the last point of the
    sensor's grid that lies a latency or more in the past (the preset's rate and latency,
    sigma 1 mm so that a sample one tick off shows)."""
    sc = scenario(position={"preset": preset, "sigma": 1e-3})
    rate, sigma, latency, _ = sc.sensing.position.values()
    r = run(sc, thrust_ratio=1.2)
    t = col(r, "t")[:, 0]
    z = col(r, "z")
    dt = sc.simulation.dt_control
    start = int(round((latency + 1.0 / rate) / dt)) + 1
    for k in range(start, t.size, 7):
        taken = np.floor((t[k] - latency) * rate + 1e-9) / rate  # sample time on the grid
        j = int(round(taken / dt))                               # its tick
        err = col(r, "z_meas")[k] - z[j]
        assert abs(err.mean()) < 4.5 * sigma / np.sqrt(N), (k, err.mean())
        assert variance_ok(err, sigma**2)


def test_paper_sensing_has_no_imu_columns():
    sc = parse_scenario({"noise": {"variance": 0.01}, "setpoints": [{"t": 0, "z": 1}],
                         "simulation": {"duration": 1.0}})
    r = simulate(sc, timed=False)
    for name in ("gyro_x", "gyro_z", "acc_x", "acc_z"):
        assert not np.any(col(r, name))


def test_sensor_streams_are_per_vehicle_and_reseedable():
    from osampc.simulate import Simulator
    sc = scenario()
    a = Simulator(sc, 3, seed=5, controller=Constant(sc.vehicle.mass, sc.vehicle.gravity))
    b = Simulator(sc, 1, seed=9, controller=Constant(sc.vehicle.mass, sc.vehicle.gravity))
    a.seed_vehicle(2, 9)
    la, lb = a.run(50), b.run(50)
    cols = [nat.LOG_INDEX[c] for c in ("gyro_x", "acc_z", "x_meas", "psi_meas")]
    np.testing.assert_array_equal(la[:, 2, cols], lb[:, 0, cols])
    assert not np.array_equal(la[:, 0, cols], la[:, 1, cols])


def mocap_flight(path, n=1):
    """A paper scenario on "imu+position" with motion capture, the estimator on, the plant
    step 2 ms (the IMU's 500 Hz)."""
    d = load_scenario(path).model_dump(exclude_unset=True)
    d["simulation"]["dt_plant"] = 0.002
    d["sensing"] = {"model": "imu+position", "position": {"preset": "mocap"}}
    d["estimator"] = {"enabled": True}
    sc = parse_scenario(d)
    return sc, simulate(sc, n_vehicles=n, timed=False)


def test_imu_position_estimate_reads_the_payload_and_tracks_the_state():
    """fig2 with the integral (it reaches 4 m) on motion capture: Fz_hat within 5 % of
    -6 N from 2 s after lift-off to the drop and within 0.3 N of 0 from 2 s after it;
    attitude within 0.01 rad, position within 5 mm RMSE; 5 noise realisations."""
    sc, r = mocap_flight("scenarios/paper-fig2-integral.toml", n=5)
    drop = sc.payload.release_time
    assert not r.faults
    for v in range(5):
        c = r.columns(v)
        t = c["t"]
        up = float(t[np.argmax(c["z"] > 0.0)])
        carrying = (t >= up + 2.0) & (t < drop)
        assert np.all(np.abs(c["Fz_hat"][carrying] + 6.0) <= 0.3)
        assert np.all(np.abs(c["Fz_hat"][t >= drop + 2.0]) <= 0.3)
        flight = t >= up
        for s, bound in (("x", 5e-3), ("z", 5e-3), ("phi", 0.01), ("theta", 0.01),
                         ("psi", 0.01), ("vz", 0.05)):
            err = (c[f"{s}_hat"] - c[s])[flight]
            assert np.sqrt(np.mean(err**2)) < bound, (v, s)
        assert not np.any(c["est_status"])


def test_osa_flies_the_feasible_mission_on_imu_position():
    """With the estimate of the IMU and motion capture, OSA delivers at 4 m and keeps its
    rotor speeds inside omega_max nearly always."""
    from osampc.metrics import summarize  # noqa: PLC0415
    sc, r = mocap_flight("scenarios/paper-mission-feasible.toml")
    s = summarize(r.columns(), sc)
    assert s["payload_releases"][0]["delivered"]
    assert s["rotor_limit_violations"]["fraction"] < 0.05


@pytest.mark.parametrize("plant", ["paper", "rigid"])
def test_imu_position_vector_path_agrees_with_scalar_and_is_deterministic(plant):
    """The sensors sample and the filters run after every plant step in both paths (sim.c):
    the vector path within 1e-9 m of the scalar one, and vehicle i's run the same bit for bit
    whatever N and the thread count (9 vehicles: one block of 8 and a short one)."""
    d = load_scenario("scenarios/paper-fig2-integral.toml").model_dump(exclude_unset=True)
    d["simulation"].update({"dt_plant": 0.002, "plant": plant, "duration": 4.0})
    d["sensing"] = {"model": "imu+position", "position": {"preset": "mocap"}}
    d["estimator"] = {"enabled": True}
    sc = parse_scenario(d)
    scalar = simulate(sc, 9, path="scalar", timed=False, threads=1).log
    vector = simulate(sc, 9, path="vector", timed=False, threads=2).log
    pos = [nat.LOG_INDEX[c] for c in ("x", "y", "z", "x_hat", "z_hat", "Fz_hat")]
    assert np.abs(scalar[:, :, pos] - vector[:, :, pos]).max() <= 1e-9
    one = simulate(sc, 1, path="vector", timed=False, threads=1).log
    np.testing.assert_array_equal(one[:, 0], vector[:, 0])
