"""OSA inside RotorPy 3.0.0 (osampc.integrations.rotorpy, docs/rotorpy.md), checked against
RotorPy's own Multirotor and Environment: an independent implementation of the same rigid
body (its wrench, quaternion kinematics and Euler equation are RotorPy's code, not ours)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rotorpy", reason="the rotorpy extra (pip install osampc[rotorpy])")

from rotorpy.environments import Environment  # noqa: E402
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402

from osampc import _native as nat  # noqa: E402
from osampc.params import osa_sim_vehicle  # noqa: E402
from osampc.scenario import parse_scenario  # noqa: E402
from osampc.simulate import PythonController, Simulator  # noqa: E402
from osampc.integrations.rotorpy import (  # noqa: E402
    CONTROL_KEYS, OSAController, RotorPyIntegrationError, SetpointTrajectory, euler_zyx,
    rotorpy_params, rotorpy_vehicle)

DT_PLANT, DT_CONTROL = 0.001, 0.01
STEPS = round(DT_CONTROL / DT_PLANT)
POS = [nat.LOG_INDEX[n] for n in ("x", "y", "z")]
EULER = [nat.LOG_INDEX[n] for n in ("phi", "theta", "psi")]


def scenario(layout="plus", initial_position=(0.0, 0.0, 1.0), initial_yaw=0.0, **extra):
    """Rigid plant, no ground, wind, noise or payload, no rotor inertia (RotorPy has none),
    instantaneous motors; hover at z = 1 m, then a step at 2.005 s (mid-tick, so that both
    simulators' running clocks switch at the same tick)."""
    data = {
        "name": "rotorpy-cross-validation",
        "simulation": {"plant": "rigid", "duration": 5.0, "dt_plant": DT_PLANT,
                       "dt_control": DT_CONTROL, "ground": False},
        "vehicle": {"rotor_inertia": 0.0, "layout": layout,
                    "initial_position": list(initial_position), "initial_yaw": initial_yaw},
        "payload": {"kind": "weight", "weight_N": 0.0},
        "wind": {"model": "none"},
        "noise": {"variance": 0.0},
        "setpoints": [{"t": 0.0, "z": 1.0},
                      {"t": 2.005, "x": 1.0, "y": -0.5, "z": 1.5, "yaw": 0.3}],
    }
    for table, values in extra.items():
        data.setdefault(table, {}).update(values)
    return parse_scenario(data)


def run_rotorpy(sc, controller, trajectory, t_final):
    env = Environment(vehicle=rotorpy_vehicle(sc), controller=controller, trajectory=trajectory,
                      sim_rate=round(1.0 / DT_PLANT))
    return env.run(t_final=t_final, terminate=False)


@pytest.mark.parametrize("layout", ["plus", "x"])
def test_open_loop_rigid_plant_matches_rotorpy_multirotor(layout):
    """Identical rotor speeds (a different sinusoid per rotor, held per 10 ms tick) for 3 s:
    our rigid plant and RotorPy's Multirotor.step, both one classic RK4 step per 1 ms."""
    sc = scenario(layout)
    sv = osa_sim_vehicle(sc)
    v = sc.vehicle
    to_U = np.array([v.thrust_factor] * 3 + [v.drag_factor])[:, None] * nat.mixer_unit_rows(sv)
    hover = np.sqrt(nat.sim_mixer_inverse(sv, np.array([[v.mass * v.gravity, 0, 0, 0]]))[0])

    def rotor_speeds(k):
        t = k * DT_CONTROL
        return hover * (1.0 + 1e-3 * np.array([np.sin(2 * t), np.cos(3 * t) - 1.0,
                                                0.5 * np.sin(5 * t + 1), 2.0 - np.sin(t)]))

    class FixedRotors(PythonController):
        def update(self, vehicle, m, sp, dt, out):
            out.U = list(to_U @ rotor_speeds(round(sim.t / DT_CONTROL)) ** 2)
            return 0

    ticks = 300
    sim = Simulator(sc, controller=FixedRotors())
    log = sim.run(ticks)[:, 0, :]

    vehicle = rotorpy_vehicle(sc)
    state, pos, euler = dict(vehicle.initial_state), [], []
    for k in range(ticks):
        pos.append(state["x"])
        euler.append(euler_zyx(state["q"], state["w"])[0])
        for _ in range(STEPS):
            state = vehicle.step(state, {"cmd_motor_speeds": rotor_speeds(k)}, DT_PLANT)

    # a real manoeuvre, not a hover: metres of travel, tens of degrees of attitude
    assert np.abs(log[-1, POS] - log[0, POS]).max() > 0.5
    assert np.abs(log[:, EULER]).max() > 0.2
    assert np.abs(np.array(pos) - log[:, POS]).max() < 1e-9
    assert np.abs(np.array(euler) - log[:, EULER]).max() < 1e-9


def test_rotorpy_vehicle_spins_and_moments_follow_our_rotor_table():
    """Physics through RotorPy's own wrench: one counter-clockwise rotor (our rotor 1, spin +1)
    yaws the body clockwise (negative z moment), and the front rotor pitches the nose up
    (negative moment about y, body y to the left)."""
    sc = scenario()
    vehicle = rotorpy_vehicle(sc)
    speeds = np.array([500.0, 0.0, 0.0, 0.0])
    force, moment = vehicle.compute_body_wrench(np.zeros(3), speeds, np.zeros(3))
    v = sc.vehicle
    f1 = v.thrust_factor * 500.0**2
    assert force == pytest.approx([0.0, 0.0, f1], abs=1e-15)
    assert moment == pytest.approx([0.0, -v.arm_length * f1, -v.drag_factor * 500.0**2],
                                   abs=1e-15)
    assert list(rotorpy_params(sc)["rotor_directions"]) == [-1, 1, -1, 1]


def test_closed_loop_hover_and_step_in_rotorpy_equals_our_rigid_plant():
    """OSA flown inside RotorPy's Environment (controller at 100 Hz, held by time, plant at
    1 kHz) against our simulator's run of the same scenario."""
    sc = scenario()
    t_final, ticks = 4.0, 400
    ours = Simulator(sc).run(ticks)[:, 0, :][:, POS]
    result = run_rotorpy(sc, OSAController(sc, reference="setpoint"), SetpointTrajectory(sc),
                         t_final)
    theirs = result["state"]["x"][: ticks * STEPS : STEPS]

    hover = theirs[: round(2.0 / DT_CONTROL)]
    assert np.abs(hover - [0.0, 0.0, 1.0]).max() < 0.05          # it hovers (start-up sag
    assert np.abs(hover[-1] - [0.0, 0.0, 1.0]).max() < 2e-3      # of the altitude integral)
    assert theirs[-1][0] > 0.7 and theirs[-1][1] < -0.35         # and follows the step
    assert theirs[-1][2] > 1.1                                   # (omega_z = 0.5 rad/s: slow)
    assert np.abs(theirs - ours).max() < 1e-9


def test_trajectory_reference_bypasses_osa_filter():
    """A RotorPy trajectory's x, x_dot, x_ddot and yaw are what the core's laws see (its
    reported reference), and OSA tracks the circle to within centimetres."""
    traj = ThreeDCircularTraj(center=np.array([0.0, 0.0, 1.0]), radius=np.array([0.5, 0.5, 0.2]),
                              freq=np.array([0.1, 0.1, 0.1]))
    start = traj.update(0.0)
    sc = scenario(initial_position=tuple(start["x"]), initial_yaw=float(start["yaw"]))
    seen = []

    class Recording(OSAController):
        def _tick(self, state, flat):
            command = super()._tick(state, flat)
            o = self.last
            seen.append(np.concatenate([flat["x"], flat["x_dot"], flat["x_ddot"], [flat["yaw"]],
                                        nat.as_numpy(o.ref_pos), nat.as_numpy(o.ref_vel),
                                        nat.as_numpy(o.ref_acc), [o.ref_euler[2]]]))
            return command

    result = run_rotorpy(sc, Recording(sc), traj, t_final=5.0)
    seen = np.array(seen)
    assert len(seen) == 501
    assert np.abs(seen[:, :10] - seen[:, 10:]).max() < 1e-12
    error = np.linalg.norm(result["state"]["x"] - result["flat"]["x"], axis=1)
    assert error[round(3.0 / DT_PLANT):].max() < 0.02


def test_controller_holds_its_command_by_time():
    sc = scenario()
    ctl = OSAController(sc, reference="setpoint")
    state = dict(rotorpy_vehicle(sc).initial_state)
    flat = SetpointTrajectory(sc).update(0.0)
    flat = {**flat, "x": np.array([0.5, 0.0, 1.0])}
    first = ctl.update(0.0, state, flat)
    assert set(CONTROL_KEYS) <= set(first)
    for t in (0.001, 0.0042, 0.0099):  # irregular calls inside the first period: held
        held = ctl.update(t, state, flat)
        assert ctl.ticks == 1
        assert np.array_equal(held["cmd_motor_speeds"], first["cmd_motor_speeds"])
    ctl.update(0.01 - 1e-12, state, flat)  # the running clock just below the tick time
    assert ctl.ticks == 2
    with pytest.raises(ValueError, match="skipped the tick"):
        ctl.update(0.035, state, flat)


def test_scenarios_rotorpy_cannot_represent_are_refused():
    with pytest.raises(RotorPyIntegrationError, match="payload"):
        rotorpy_params(scenario(payload={"weight_N": 2.0}))
    with pytest.raises(RotorPyIntegrationError, match="vehicle.gravity"):
        rotorpy_vehicle(scenario(vehicle={"gravity": 9.80665}))
    with pytest.warns(UserWarning, match="rotor_inertia"):
        rotorpy_params(scenario(vehicle={"rotor_inertia": 6e-5}))
    assert isinstance(rotorpy_vehicle(scenario(vehicle={"motor_tau": 0.02})), Multirotor)
