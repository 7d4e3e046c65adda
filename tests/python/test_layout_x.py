"""An X-configured vehicle (Crazyflie rotor order, vehicle.layout = "x") flown on
both plants with the controller's model in X too (issue 8, item 3).

Checked against physics, not against our own outputs:
- the rotor table the scenario produces is the X geometry written here
  independently (hubs at l/sqrt(2) (+-1, +-1), M1 front-right, M2 back-right,
  M3 back-left, M4 front-left, M1 and M3 counter-clockwise);
- the torques of the logged rotor speeds, r x F of each rotor and its drag
  reaction, are the commanded l U2, l U3 and U4 (the definition of U for any
  layout), and their thrust is U1;
- hover and a 3-D step with yaw settle at the setpoint with the hover thrust
  M g and four equal rotor speeds sqrt(M g / (4 alpha)) (X symmetry);
- in rotor mode no command asks for a rotor speed outside the limits, while
  the limit is reached;
- the paper's feasible mission in X delivers its payload within tolerance.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from osampc.params import osa_params, osa_sim_vehicle
from osampc.scenario import Scenario, ScenarioError, load_scenario
from osampc.simulate import simulate

SCENARIOS = Path("scenarios")


def x_table(l: float):
    """(x, y, spin) of M1..M4 at distance l, 45 deg off the body axes."""
    a = l / math.sqrt(2.0)
    return [(a, -a, 1), (-a, -a, -1), (-a, a, 1), (a, a, -1)]


def step_scenario(plant: str, constraints: str = "box", **vehicle) -> Scenario:
    """Hover at 1 m, then at t = 3 s a step to (0.8, -0.6, 1.5) with 0.5 rad of yaw; no
    noise, no wind, no payload."""
    return Scenario.model_validate({
        "simulation": {"plant": plant, "duration": 30.0, "ground": False},
        "vehicle": {"layout": "x", "initial_position": (0.0, 0.0, 1.0), **vehicle},
        "controller": {"constraints": constraints},
        "setpoints": [{"t": 0.0, "z": 1.0},
                      {"t": 3.0, "x": 0.8, "y": -0.6, "z": 1.5, "yaw": 0.5}],
    })


def rotor_wrench(sc: Scenario, omega: np.ndarray) -> np.ndarray:
    """(thrust, tau_x, tau_y, tau_z) of rotor speeds omega (n, 4) on the X table of x_table."""
    v = sc.vehicle
    f = v.thrust_factor * omega ** 2
    out = np.zeros((omega.shape[0], 4))
    for i, (x, y, spin) in enumerate(x_table(v.arm_length)):
        out[:, 0] += f[:, i]
        out[:, 1] += y * f[:, i]          # (r x F)_x with F = f e_z
        out[:, 2] += -x * f[:, i]         # (r x F)_y
        out[:, 3] += -spin * v.drag_factor * omega[:, i] ** 2
    return out


def test_scenario_layout_gives_the_x_table_to_plant_and_controller():
    sc = step_scenario("rigid")
    plant, controller = osa_sim_vehicle(sc), osa_params(sc)  # held: fields do not keep them
    for rotors in (plant.rotor, controller.model.rotor):
        got = [(r.x, r.y, r.spin) for r in rotors]
        for (x, y, s), (gx, gy, gs) in zip(x_table(sc.vehicle.arm_length), got):
            assert gx == pytest.approx(x, rel=1e-15) and gy == pytest.approx(y, rel=1e-15)
            assert gs == s


def test_layout_is_validated_with_the_field_named(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[vehicle]\nlayout = "h"\n[[setpoints]]\nt = 0.0\n')
    with pytest.raises(ScenarioError, match=r"vehicle\.layout: .*'plus'.*'x'"):
        load_scenario(path)
    path.write_text('[model]\nlayout = "X"\n[[setpoints]]\nt = 0.0\n')
    with pytest.raises(ScenarioError, match=r"model\.layout"):
        load_scenario(path)


@pytest.mark.parametrize("plant", ["paper", "rigid"])
def test_x_vehicle_hovers_and_tracks_a_step(plant):
    sc = step_scenario(plant)
    c = simulate(sc).columns(0)
    t = c["t"]
    end = t >= t[-1] - 2.0
    # Settled at the setpoint, at rest.
    for k, target in (("x", 0.8), ("y", -0.6), ("z", 1.5), ("psi", 0.5)):
        err = np.max(np.abs(c[k][end] - target))
        print(f"{plant}: final |{k} - {target}| <= {err:.2e}")
        assert err < 1e-3, (k, err)
    for k in ("vx", "vy", "vz", "phi_dot", "theta_dot", "psi_dot"):
        assert np.max(np.abs(c[k][end])) < 1e-3, k
    # It moved: the step was tracked, not ignored (overshoot below 20 %).
    assert np.max(c["x"]) < 0.8 * 1.2 and np.max(c["x"]) > 0.79
    # Steady state: hover thrust M g, no torques, four equal rotor speeds.
    v = sc.vehicle
    Mg = v.mass * v.gravity
    assert np.max(np.abs(c["U1"][end] - Mg)) < 1e-2 * Mg
    w = np.stack([c[f"w{i}"] for i in range(1, 5)], axis=1)[end]
    w_hover = math.sqrt(Mg / (4 * v.thrust_factor))
    assert np.max(np.abs(w - w_hover)) < 1e-2 * w_hover


@pytest.mark.parametrize("plant", ["paper", "rigid"])
def test_x_rotor_speeds_produce_the_commanded_thrust_and_torques(plant):
    sc = step_scenario(plant)
    c = simulate(sc).columns(0)
    U = np.stack([c[f"U{i}"] for i in range(1, 5)], axis=1)
    omega = np.stack([c[f"w{i}"] for i in range(1, 5)], axis=1)
    # Row k logs the state before tick k's command acts: its rotor speeds are those of
    # command k - 1 (held; instantaneous motors, no rotor at its limit in this manoeuvre).
    wrench = rotor_wrench(sc, omega[1:])
    l = sc.vehicle.arm_length
    expected = np.column_stack([U[:-1, 0], l * U[:-1, 1], l * U[:-1, 2], U[:-1, 3]])
    scale = np.array([1.0, l, l, 0.1])
    err = np.max(np.abs(wrench - expected) / scale, axis=0)
    print(f"{plant}: max |wrench - (U1, l U2, l U3, U4)| / scale = {err}")
    assert np.all(err < 1e-9)
    assert np.max(np.abs(U[:, 1])) > 0.05 and np.max(np.abs(U[:, 2])) > 0.05  # torques were used
    # Not true of the plus table: the same speeds read as a plus vehicle give other torques.
    a = sc.vehicle.thrust_factor
    plus_tau_x = l * a * (omega[1:, 3] ** 2 - omega[1:, 1] ** 2)
    assert np.max(np.abs(plus_tau_x - expected[:, 1])) > 1e-3


def test_x_rotor_mode_keeps_every_rotor_inside_its_limits():
    sc = step_scenario("rigid", constraints="rotor", omega_max=250.0, motor_tau=0.02)
    c = simulate(sc).columns(0)
    U = np.stack([c[f"U{i}"] for i in range(1, 5)], axis=1)
    from osampc import bench_metrics as bm
    w_sq = bm.inverse_mixer(U, osa_sim_vehicle(sc))
    hi = 250.0 ** 2
    print(f"rotor mode: w^2 in [{w_sq.min():.1f}, {w_sq.max():.1f}], limit {hi:.1f}; "
          f"max rotor_excess {np.max(c['rotor_excess']):.2e} rad/s")
    assert w_sq.max() <= hi * (1 + 1e-7) and w_sq.min() >= -1e-7 * hi
    assert w_sq.max() > 0.99 * hi  # the limit is reached: the test means something
    assert np.max(c["rotor_excess"]) <= 1e-6 * 250.0
    end = c["t"] >= c["t"][-1] - 2.0
    assert np.max(np.abs(c["z"][end] - 1.5)) < 5e-3


def test_feasible_mission_in_x_delivers_the_payload():
    plus = load_scenario(SCENARIOS / "paper-mission-feasible.toml")
    sc = plus.model_copy(update={"vehicle": plus.vehicle.model_copy(update={"layout": "x"})})
    controller = osa_params(sc)  # held: its field .model does not keep it alive
    assert controller.model.rotor[0].y < 0  # the controller's model is X too
    c = simulate(sc).columns(0)
    rt = sc.payload.release_time
    k = int(np.searchsorted(c["t"], rt - 1e-9))
    target = sc.setpoint_at(rt).z
    print(f"mission in X: z at the release {c['z'][k]:.4f} m (target {target} m)")
    assert abs(c["z"][k] - target) <= sc.payload.delivery_tolerance
    assert np.all(np.isfinite(c["z"])) and np.max(np.abs(c["phi"])) < 0.5
