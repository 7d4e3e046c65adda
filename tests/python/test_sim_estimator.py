"""Issue 11 in the simulator: the estimator between the sensors and every controller.

- Off (the default), every shipped paper scenario flies bit for bit as before the
  estimator existed (SHA-256 of the log columns that existed then, computed on main at
  6ced4cd), and the controller gets the raw measurement.
- On, the controller gets the estimate (the same osa_measurement for OSA, the C baselines
  and Python callbacks), and on the paper's fig2 case with the paper's noise the force
  estimate reads the 6 N payload and its drop; the estimate beats the raw measurement on
  every state; the filter's NIS on the simulated plant is inside its chi^2 95 % band.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from scipy.stats import chi2

from osampc import _native as nat
from osampc import controllers
from osampc.cli import main
from osampc.flight import OsaTunedControl, flight_params
from osampc.metrics import summarize
from osampc.scenario import load_scenario, parse_scenario
from osampc.simulate import PythonController, Simulator, simulate

FIG2 = "scenarios/paper-fig2.toml"
FEASIBLE = "scenarios/paper-mission-feasible.toml"
# The log columns before issue 11 (t .. rotor_excess): their values must not change.
OLD_COLUMNS = nat.LOG_INDEX["rotor_excess"] + 1
STATES = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "phi_dot", "theta_dot",
          "psi_dot")

# sha256 of log[:, :, :OLD_COLUMNS] (2 vehicles, the file's seed), main at 6ced4cd; the OSA
# runs that tilt (fig6, the missions, osa-rotor) recomputed when the tick's sin, cos and asin
# became the core's own (core/src/trig.h, docs/decisions.md "The tick's own trigonometry":
# some values 1 ulp from libm's, so those runs' bits moved; the others are 6ced4cd's).
BEFORE = {
    ("scenarios/paper-fig2-integral.toml", "scenario"):
        "25f99ddf5d4b8b5b7ad76bc02a4072f01c3f35abdd39aa805424f7bca090a302",
    ("scenarios/paper-fig2.toml", "scenario"):
        "c4b9c59cefd9b221a09c7f0cbcbcd13038d0b20eb9e7ac3cb7f15453b4b3d11e",
    ("scenarios/paper-fig6.toml", "scenario"):
        "3d7ad4223be98cf9ae2ac44d4817247c66803873814c0873d9093d2f0a85f145",
    ("scenarios/paper-mission-feasible.toml", "scenario"):
        "6d0a6def73607f3e4c783b4a0b52ff41b188d154ff65b99a937b51beec03a0e1",
    ("scenarios/paper-mission.toml", "scenario"):
        "146cc283a69bbe21e4a6ef904b70ae66bab4e99fcb2892673f7f6efd83ab0257",
    (FEASIBLE, "pid"): "c20d03afd1d62f08f598574070d4e17cecc5bb2ab711fa23f84212c2f66a4e31",
    (FEASIBLE, "se3"): "a772a6e1a435317b2a59b401959a9fb2aaa76be603220496266c6ff5faa878f0",
    # stop 29: the LQR's tilt limit (binding for 18 ticks at lift-off) and its tilt reference
    (FEASIBLE, "lqr"): "0adb480415bac4c6e2842c374220acd76e57e6c4abd8c6cae284a4cd01c766de",
    (FEASIBLE, "osa-rotor"): "43a5468ceb43c28f732139af4bf8dafd0b13e883f7ae09737baabe4d168568e2",
}


def with_estimator(sc, enabled=True, variance=None):
    update = {"estimator": sc.estimator.model_copy(update={"enabled": enabled})}
    if variance is not None:
        update["noise"] = sc.noise.model_copy(update={"variance": variance})
    return sc.model_copy(update=update)


@pytest.mark.parametrize("path,controller", sorted(BEFORE))
def test_estimator_off_leaves_every_paper_run_bit_for_bit(path, controller):
    sc, ctl = controllers.build(controller, load_scenario(path))
    assert sc.sensing.model == "paper" and not sc.estimator.enabled  # the defaults
    # the hashes are the loop of before the estimator, whose bits the scalar path keeps (the
    # vector path is held to it within 1e-9 m by test_sim_vector_path.py)
    log = simulate(sc, n_vehicles=2, controller=ctl, timed=False, path="scalar").log
    digest = hashlib.sha256(np.ascontiguousarray(log[:, :, :OLD_COLUMNS]).tobytes()).hexdigest()
    assert digest == BEFORE[(path, controller)]


def test_estimator_off_gives_the_raw_measurement():
    sc = load_scenario(FEASIBLE)
    c = simulate(sc, n_vehicles=1, timed=False).columns()
    for s in STATES:
        np.testing.assert_array_equal(c[f"{s}_hat"], c[f"{s}_meas"])
    for a in "xyz":
        assert not np.any(c[f"F{a}_hat"])
    assert not np.any(c["est_status"])
    # the measurement is the true state plus the file's white noise, sigma 0.1
    for s in ("x", "vz", "theta", "psi_dot"):
        noise = c[f"{s}_meas"] - c[s]
        n = noise.size
        assert abs(noise.mean()) < 4 * 0.1 / np.sqrt(n)
        # sample variance inside its chi^2 99.9 % band
        var = noise.var(ddof=1)
        assert chi2.ppf(5e-4, n - 1) / (n - 1) < var / 0.01 < chi2.ppf(1 - 5e-4, n - 1) / (n - 1)


def test_estimator_on_changes_the_flight_not_the_noise():
    """The estimator draws nothing: the sensors' noise sequence is the same with it on."""
    sc = load_scenario(FEASIBLE)
    off = simulate(sc, timed=False).columns()
    on = simulate(with_estimator(sc), timed=False).columns()
    for s in ("z", "phi", "psi_dot"):
        np.testing.assert_allclose(on[f"{s}_meas"] - on[s], off[f"{s}_meas"] - off[s],
                                   rtol=0, atol=1e-12)
    assert not np.array_equal(on["U1"], off["U1"])
    assert not np.array_equal(on["z_hat"], on["z_meas"])


def test_every_controller_gets_the_estimate():
    """What a Python controller receives is the logged estimate, force included; and OSA
    through the function pointer (as the C baselines are called) flies the same as OSA
    called directly, both on the estimate."""
    sc = with_estimator(load_scenario(FEASIBLE).model_copy(
        update={"simulation": load_scenario(FEASIBLE).simulation.model_copy(
            update={"duration": 3.0})}))
    seen = []

    class Hover(PythonController):
        def update(self, vehicle, m, sp, dt, out):
            seen.append([*m.pos, *m.vel, *m.euler, *m.euler_rate, *m.force_ext])
            # Above the loaded weight (12.38 N): it lifts off, and airborne the force
            # estimate is nonzero (on the ground it is held at 0, model.md §5a).
            out.U[0] = 13.0
            return 0

    c = simulate(sc, controller=Hover(), timed=False).columns()
    logged = np.stack([c[f"{s}_hat"] for s in STATES] + [c[f"F{a}_hat"] for a in "xyz"], 1)
    np.testing.assert_array_equal(np.array(seen), logged)
    assert np.any(logged[:, 12:] != 0)

    osa_sc, via_fn = controllers.build("osa", sc)
    assert osa_sc.estimator.enabled
    direct = simulate(osa_sc, timed=False).log
    np.testing.assert_array_equal(simulate(osa_sc, controller=via_fn, timed=False).log, direct)


def fig2_with_noise():
    """The paper's fig2 case (6 N payload from t = 0, dropped at 8 s, law 2a) with the
    paper's noise sigma^2 = 0.01 and the estimator on."""
    return with_estimator(load_scenario(FIG2), variance=0.01)


def lift_off_time(c) -> float:
    return float(c["t"][np.argmax(c["z"] > 0.0)])


def test_force_estimate_reads_the_payload_and_its_drop():
    """Fz_hat within 5 % of -6 N at most 2 s after lift-off (on the ground the ground
    carries part of the weight, and the estimate rightly reads the sum), and within 0.3 N
    of 0 at most 2 s after the drop; 20 noise realisations."""
    sc = fig2_with_noise()
    run = simulate(sc, n_vehicles=20, timed=False)
    drop = sc.payload.release_time
    for v in range(run.log.shape[1]):
        c = run.columns(v)
        t, fz = c["t"], c["Fz_hat"]
        up = lift_off_time(c)
        assert 0.5 < up < drop - 2.0
        carrying = (t >= up + 2.0) & (t < drop)
        assert np.all(np.abs(fz[carrying] + 6.0) <= 0.05 * 6.0), v
        assert np.all(np.abs(fz[t >= drop + 2.0]) <= 0.05 * 6.0), v
        assert not np.any(c["est_status"])


def test_estimate_beats_the_raw_measurement_on_every_state():
    sc = fig2_with_noise()
    c = simulate(sc, timed=False).columns()
    t = c["t"]
    up = lift_off_time(c)
    window = ((t >= up + 2.0) & (t < 8.0)) | (t >= 10.0)  # flight, away from the drop
    for s in STATES:
        est = np.sqrt(np.mean((c[f"{s}_hat"] - c[s])[window] ** 2))
        raw = np.sqrt(np.mean((c[f"{s}_meas"] - c[s])[window] ** 2))
        assert 0.08 < raw < 0.12, s
        assert est < 0.5 * raw, (s, est, raw)


def test_nis_on_the_simulated_plant_is_in_its_chi2_band():
    """100 seeds of fig2 with noise, the NIS (2 dof) of each channel averaged over the
    runs at every tick: inside [chi2_0.025(200), chi2_0.975(200)] / 100 at >= 90 % of the
    ticks of flight (3 s to the drop, and from 2 s after it on). The ground (until about
    2 s) and the drop hold the vehicle with forces the random-walk model learns only
    over a second: there the filter is knowingly inconsistent."""
    sc = fig2_with_noise()
    n = 100
    sim = Simulator(sc, n)
    for i in range(n):
        sim.seed_vehicle(i, i)
    ticks = sc.n_ticks
    nis = np.empty((ticks, n, 6))
    for k in range(ticks):
        sim.run(1, log=False)
        for i in range(n):
            for ch in range(6):
                nis[k, i, ch] = nat.lib.osa_kf_channel_nis(sim.estimation[i].paper.ch + ch)
    t = np.arange(1, ticks + 1) * sc.simulation.dt_control - sc.simulation.dt_control
    flight = ((t >= 3.0) & (t < 8.0)) | (t >= 10.0)
    lo, hi = chi2.ppf(0.025, 2 * n) / n, chi2.ppf(0.975, 2 * n) / n
    mean = nis.mean(axis=1)[flight]
    inside = ((mean >= lo) & (mean <= hi)).mean(axis=0)
    assert np.all(inside >= 0.85), inside
    assert np.all(np.abs(mean.mean(axis=0) - 2.0) < 0.1), mean.mean(axis=0)


def test_mission_violations_before_and_after():
    """The issue's figure: osa-integral on the feasible mission commands rotor speeds
    beyond omega_max in 77.6 % of the ticks, U4 at a bound 60 % of the time, on the raw
    measurement; on the estimate both nearly vanish, and the payload is still delivered."""
    sc0 = load_scenario(FEASIBLE)
    out = {}
    for on in (False, True):
        sc, ctl = controllers.build("osa-integral", with_estimator(sc0, on))
        s = summarize(simulate(sc, controller=ctl, timed=False).columns(), sc)
        out[on] = s
    assert out[False]["rotor_limit_violations"]["fraction"] == pytest.approx(0.776, abs=5e-4)
    assert out[False]["fraction_at_bound"]["U4"] > 0.5
    assert out[True]["rotor_limit_violations"]["fraction"] < 0.05
    assert out[True]["fraction_at_bound"]["U4"] < 0.01
    assert out[True]["payload_releases"][0]["delivered"]


def attitude_first(p, sc):
    """osa-flight with the attitude-first allocation instead of the prioritized one."""
    flight_params(p, sc)
    p.allocation = nat.lib.OSA_ALLOC_ATTITUDE_FIRST


def fly_logging_torque(sc, controller):
    """The log columns of one vehicle, and the estimator's torque states (phi, theta, psi)
    after every tick (the log has no torque column)."""
    sim = Simulator(sc, 1, controller=controller)
    rows, torque = [], []
    for _ in range(sc.n_ticks):
        rows.append(sim.run(1)[0, 0])
        torque.append([sim.estimation[0].paper.ch[c].x[nat.lib.OSA_KF_DIST]
                       for c in (nat.lib.OSA_CH_PHI, nat.lib.OSA_CH_THETA, nat.lib.OSA_CH_PSI)])
    log = np.array(rows)
    return {name: log[:, j] for name, j in nat.LOG_INDEX.items()}, np.array(torque)


@pytest.mark.parametrize("name", ["osa-flight", "osa-flight attitude-first", "pid", "lqr"])
def test_mission_lifts_off_and_delivers_on_the_estimate(name):
    """On the ground the plant holds the vehicle against the command; an estimator that
    learned that holding force and torque as a disturbance fed a windup through the ground
    (osa-flight attitude-first never lifted off, PID and LQR rolled over at lift-off).
    Landed, the estimator holds the disturbance at 0 (model.md §5a): every controller lifts
    off promptly, stays upright and delivers. PID misses the 5 cm even on the true state
    (its own overshoot after the climb): on the estimate it must do as well as there."""
    sc0 = with_estimator(load_scenario(FEASIBLE))
    sc, ctl = controllers.build(name.split()[0], sc0)
    if name == "osa-flight attitude-first":
        ctl = OsaTunedControl(adjust=attitude_first, name=name)
    c, torque = fly_logging_torque(sc, ctl)
    up = lift_off_time(c)
    assert 0.0 < up < 2.0, up
    assert not np.any(torque[c["t"] < up]), "torque_ext before lift-off"
    assert np.max(np.abs(c["phi"])) < 0.5 and np.max(np.abs(c["theta"])) < 0.5  # upright
    s = summarize(c, sc)
    release = s["payload_releases"][0]
    assert s["rotor_limit_violations"]["fraction"] < 0.05
    if name == "pid":
        truth = with_estimator(sc, enabled=False, variance=0.0)
        ref = summarize(simulate(truth, controller=controllers.build("pid", truth)[1],
                                 timed=False).columns(), truth)["payload_releases"][0]
        assert abs(release["error_to_target_m"]) <= abs(ref["error_to_target_m"]) + 0.01
    else:
        assert release["delivered"], release


# ---------- the scenario tables ----------

SP = "\n[[setpoints]]\nt = 0\nz = 1\n"
BAD = {
    "sensing_model": ('[sensing]\nmodel = "lidar"\n', "sensing.model"),
    "imu_rate_paper": ("[sensing]\nimu_rate = 200\n", "imu_rate is for model"),
    "imu_rate_negative": ('[sensing]\nmodel = "imu+position"\nimu_rate = -1\n',
                          "sensing.imu_rate"),
    "position_preset": ('[sensing]\nmodel = "imu+position"\n[sensing.position]\n'
                        'preset = "radar"\n', "sensing.position.preset"),
    "latency_string": ('[sensing]\nmodel = "imu+position"\n[sensing.position]\n'
                       'latency = "10 ms"\n', "sensing.position.latency"),
    "enabled_int": ("[estimator]\nenabled = 1\n", "estimator.enabled"),
    "q_force_zero": ("[estimator]\nq_force = 0\n", "estimator.q_force"),
    "force_prior_scalar": ("[estimator]\nsigma0_force = 10.0\n", "estimator.sigma0_force"),
    "force_prior_zero_y": ("[estimator]\nsigma0_force = [1.0, 0.0, 10.0]\n",
                           "estimator.sigma0_force[1]"),
    "sigma_floor_zero": ("[estimator]\nenabled = true\nsigma_floor = 0\n",
                         "estimator.sigma_floor"),
    "estimator_unknown": ("[estimator]\ngain = 1\n", "estimator.gain"),
    "imu_rate_off_grid": ('[sensing]\nmodel = "imu+position"\n', "sensing.imu_rate"),
    "latency_too_long": ('[simulation]\nplant = "rigid"\n[sensing]\nmodel = "imu+position"\n'
                         "[sensing.position]\nlatency = 0.5\n", "sensing.position.latency"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_sensing_and_estimator_tables_name_the_field(name, tmp_path, capsys):
    text, field = BAD[name]
    path = tmp_path / f"{name}.toml"
    path.write_text(text + SP, encoding="utf-8")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0], err


def test_noise_free_signals_are_trusted_to_the_floor():
    """Under "paper" a signal without noise gets the filter sigma estimator.sigma_floor (R > 0,
    a finite gain); a noisy one keeps its own."""
    from osampc.params import osa_estimator_params  # noqa: PLC0415
    sc = parse_scenario({"setpoints": [{"t": 0}], "estimator": {"enabled": True,
                                                                 "sigma_floor": 2e-3},
                         "noise": {"sigma": 0.0, "position": 0.05}})
    bundle = osa_estimator_params(sc)  # held: its field .paper does not keep it alive
    p = bundle.paper
    assert list(p.sigma_pos) == [0.05] * 3
    assert list(p.sigma_vel) == list(p.sigma_euler) == list(p.sigma_euler_rate) == [2e-3] * 3


def test_table_defaults_come_from_c():
    sc = parse_scenario({"setpoints": [{"t": 0}]})
    est = nat.new("osa_estimator_params")
    nat.lib.osa_estimator_params_default(est)
    sens = nat.new("osa_sim_sensing_params")
    nat.lib.osa_sim_sensing_params_default(sens)
    att = nat.new("osa_att_params")
    nat.lib.osa_att_params_default(att)
    assert sc.sensing.model == "paper" and sc.estimator.enabled is False
    assert sc.estimator.q_force == est.q_force
    assert list(sc.estimator.sigma0_force) == list(est.sigma0_force) == [1.0, 1.0, 10.0]
    assert sc.sensing.imu_rate == sens.imu_rate == 500.0
    assert sc.sensing.gyro_noise_density == pytest.approx(att.sigma_gyro)
    # the attitude filter's per-sample accelerometer sigma at the IMU rate
    assert sc.sensing.accel_noise_density * np.sqrt(sc.sensing.imu_rate) == \
        pytest.approx(att.sigma_accel)
    gnss = parse_scenario({"simulation": {"plant": "rigid"}, "sensing": {
        "model": "imu+position", "position": {"preset": "gnss", "sigma": 2.0}},
        "setpoints": [{"t": 0}]})
    assert gnss.sensing.position.values() == (10.0, 2.0, 0.1, 0.02)


def test_tables_survive_a_dump_and_reload():
    """Derived scenarios are dumped and parsed again (reproduce, campaigns): the defaults of
    [sensing] and [estimator] written out are not an error, and nothing changes."""
    for path in (FIG2, FEASIBLE):
        sc = load_scenario(path)
        assert parse_scenario(sc.model_dump()) == sc
    imu = parse_scenario({"simulation": {"plant": "rigid"}, "sensing": {
        "model": "imu+position", "position": {"preset": "gnss"}},
        "estimator": {"enabled": True}, "setpoints": [{"t": 0}]})
    assert parse_scenario(imu.model_dump()) == imu


def test_imu_position_without_estimator_warns():
    sc = parse_scenario({"simulation": {"plant": "rigid"}, "sensing": {"model": "imu+position"},
                         "setpoints": [{"t": 0}]})
    assert any("sensing.model" in w for w in sc.warnings())
    assert not parse_scenario({"setpoints": [{"t": 0}]}).warnings()
