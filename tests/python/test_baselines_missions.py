"""Every C baseline stabilises the nominal hover and the feasible paper
mission; NaN in never gives NaN out; the controller interface keeps OSA's
log bit for bit and a Python callback gives the same trajectory as the same
law in C."""

import math
from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc.baselines.pid import PidControl
from osampc.baselines.se3 import Se3Control
from osampc.scenario import load_scenario, parse_scenario
from osampc.simulate import OsaControl, PythonController, simulate

ROOT = Path(__file__).resolve().parents[2]
FEASIBLE = ROOT / "scenarios" / "paper-mission-feasible.toml"
BASELINES = [PidControl, Se3Control, lambda: Se3Control("se3_integral")]


def hover(noise=0.0, plant="paper", duration=20.0):
    return parse_scenario({
        "simulation": {"plant": plant, "duration": duration, "ground": False},
        "vehicle": {"initial_position": [0.5, -0.3, 1.5]},
        "noise": {"variance": noise},
        "setpoints": [{"t": 0.0, "x": 0.0, "y": 0.0, "z": 2.0}],
    })


@pytest.mark.parametrize("make", BASELINES)
@pytest.mark.parametrize("plant", ["paper", "rigid"])
def test_nominal_hover(make, plant):
    """From 0.77 m off, the position converges to the setpoint: |error| < 1 cm after 20 s
    (no noise; the reference filters, omega_z = 0.5 rad/s, take most of that time)."""
    r = simulate(hover(plant=plant), controller=make())
    err = np.hypot(np.hypot(r.column("x"), r.column("y")), r.column("z") - 2.0)
    assert np.isfinite(r.log).all()
    assert err[-1] < 0.01, err[-1]
    assert err.max() <= err[0] + 0.01  # never further than the 0.77 m it starts at


@pytest.mark.parametrize("make", BASELINES)
def test_feasible_mission_bounded(make):
    """The feasible paper mission (wind, noise, 6 N payload dropped at 20 s).
    Thresholds: tracking error of the filtered reference |x - x_ref|, |y - y_ref|
    < 1 m over the run, |z - z_ref| < 2 m over the run (SE(3) without integral
    carries the unknown 6 N payload as a 1.15 m offset = L / (M k_x,z)), attitude
    < 0.5 rad, and the final altitude within 0.5 m of 0.5 m."""
    sc = load_scenario(FEASIBLE)
    r = simulate(sc, controller=make())
    assert np.isfinite(r.log).all()
    t = r.column("t")
    air = t > 2.0
    for ax in "xy":
        assert np.abs(r.column(ax) - r.column(ax + "_ref"))[air].max() < 1.0
    assert np.abs(r.column("z") - r.column("z_ref"))[air].max() < 2.0
    for a in ("phi", "theta"):
        assert np.abs(r.column(a)).max() < 0.5
    assert abs(r.column("z")[-1] - 0.5) < 0.5


@pytest.mark.parametrize("make", BASELINES)
def test_nonfinite_input_never_gives_nan(make):
    ctl = make()
    from osampc.simulate import Simulator
    sim = Simulator(hover(), 1, controller=ctl)
    c = ctl.controllers + 0
    update = getattr(nat.lib, f"osa_{ctl.kind}_update")
    rng = np.random.default_rng(1)
    out = nat.new("osa_output")
    bad = [math.nan, math.inf, -math.inf, 1e300, -1e300, 0.0]
    for trial in range(3000):
        vals = rng.normal(0, 3, 13)
        for k in rng.choice(13, size=rng.integers(0, 4), replace=False):
            vals[k] = bad[rng.integers(len(bad))]
        m = nat.ffi.new("osa_measurement *", [vals[0:3].tolist(), vals[3:6].tolist(),
                                              vals[6:9].tolist(), vals[9:12].tolist()])
        sp = nat.ffi.new("osa_setpoint *", [rng.normal(0, 3, 3).tolist(), vals[12]])
        dt = [0.01, math.nan, 0.0, -1.0][trial % 4] if trial % 7 == 0 else 0.01
        update(c, m, sp, dt, out)
        U = np.array(list(out.U))
        assert np.isfinite(U).all(), (trial, vals, U)
        assert (U >= np.array(list(sim.params.U_min)) - 1e-9).all()
        assert (U <= np.array(list(sim.params.U_max)) + 1e-9).all()


def test_osa_through_the_function_pointer_is_bit_identical():
    sc = load_scenario(FEASIBLE)
    a = simulate(sc, timed=False)
    b = simulate(sc, controller=OsaControl(via_fn=True))
    assert np.array_equal(a.log, b.log)
    assert b.control_ns.shape == (sc.n_ticks, 1) and (b.control_ns >= 0).all()


class PyHoverPD(PythonController):
    """The C PID baseline with position gains 0, integrators off and the
    reference filters passing the setpoint through (the reference jumps to the
    setpoint at the end of the tick, so it lags one tick), written by hand."""

    name = "py-hover-pd"

    def __init__(self, kp_z, kd_z, kp_a, kd_a, model, lo, hi):
        self.kp_z, self.kd_z, self.kp_a, self.kd_a = kp_z, kd_z, kp_a, kd_a
        self.M, self.I, self.l, self.g = model
        self.lo, self.hi = lo, hi

    def reset(self, sim):
        self.z_ref = sim.vehicles[0].initial_pos[2]
        self.yaw_ref = sim.vehicles[0].initial_yaw

    def update(self, i, m, sp, dt, out):
        ez = m.pos[2] - self.z_ref
        a_z = -self.kp_z * ez - self.kd_z * m.vel[2]
        cc = max(math.cos(m.euler[0]) * math.cos(m.euler[1]), 0.2)
        U = [self.M * (self.g + a_z) / cc]
        ref = [0.0, 0.0, self.yaw_ref]
        for k in range(3):
            e = m.euler[k] - ref[k]
            acc = -self.kp_a * e - self.kd_a * m.euler_rate[k]
            U.append(self.I[k] * acc / (self.l if k < 2 else 1.0))
        for k in range(4):
            out.U[k] = min(max(U[k], self.lo[k]), self.hi[k])
        self.z_ref, self.yaw_ref = sp.pos[2], sp.yaw
        return 0


def test_python_callback_matches_the_same_law_in_c():
    sc = hover(noise=1e-4, duration=5.0)
    kp_z, kd_z, kp_a, kd_a = 8.0, 4.0, 200.0, 20.0
    gains = {"position": {"kp": [0.0, 0.0], "kd": [0.0, 0.0], "ki": [0.0, 0.0], "i_limit": 1.0},
             "altitude": {"kp": kp_z, "kd": kd_z, "ki": 0.0, "i_limit": 1.0},
             "attitude": {"kp": [kp_a] * 3, "kd": [kd_a] * 3, "ki": [0.0] * 3, "i_limit": 1.0}}

    class PidPassThrough(PidControl):
        def params(self, sim):
            p = super().params(sim)
            p.ref_omega = [0.0] * 4  # <= 0: the filters pass the setpoint through
            return p

    c = simulate(sc, controller=PidPassThrough(gains))
    from osampc.params import osa_params
    p = osa_params(sc)
    py = PyHoverPD(kp_z, kd_z, kp_a, kd_a,
                   (p.model.mass, list(p.model.inertia), p.model.arm_length, p.model.gravity),
                   list(p.U_min), list(p.U_max))
    r = simulate(sc, controller=py)
    cols = [nat.LOG_INDEX[n] for n in ("x", "y", "z", "phi", "theta", "psi", "U1", "U2", "U3", "U4")]
    assert np.abs(r.log[:, 0, cols] - c.log[:, 0, cols]).max() < 1e-9
    assert abs(r.column("z")[-1] - 2.0) < 0.05  # and it does hover


def test_python_controller_exception_is_reraised():
    class Broken(PythonController):
        def update(self, i, m, sp, dt, out):
            raise ZeroDivisionError("boom")
    from osampc.simulate import SimulationError
    with pytest.raises(SimulationError, match="boom"):
        simulate(hover(duration=0.1), controller=Broken())
