"""The ctypes binding (issue 2): mirrors match the C layout, the check catches a
mismatch, the scenario maps onto osa_params as documented, wind agrees."""

import ctypes as C
from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc.feasibility import wind_force_paper
from osampc.params import osa_params, osa_sim_config, osa_sim_vehicle
from osampc.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_layout_matches():
    assert nat.abi_mismatches() == []
    types = {t for t, *_ in nat.abi_table()}
    assert types == set(nat.MIRRORS)
    assert nat.REAL_IS_DOUBLE                       # the Python build uses the double core
    assert nat.lib.osa_abi_sim_nstate() == nat.SIM_NSTATE
    assert nat.lib.osa_abi_log_ncols() == len(nat.LOG_COLUMNS)


def test_a_wrong_mirror_is_reported(monkeypatch):
    class BadOutput(C.Structure):                   # status missing, e_z0 as float
        _fields_ = [(name, typ) for name, typ in nat.OsaOutput._fields_ if name != "status"]
        _fields_[-1] = ("e_z0", C.c_float)

    monkeypatch.setitem(nat.MIRRORS, "osa_output", BadOutput)
    problems = nat.abi_mismatches()
    assert any(p.startswith("sizeof(osa_output)") for p in problems)
    assert any(p.startswith("osa_output.status") for p in problems)
    assert any(p.startswith("osa_output.e_z0") for p in problems)


def test_wind_matches_c():
    for t in np.linspace(0.0, 40.0, 97):
        assert nat.sim_wind(nat.WIND_PAPER, t) == pytest.approx(wind_force_paper(t), abs=1e-12)
    assert list(nat.sim_wind(nat.WIND_NONE, 3.0)) == [0.0, 0.0, 0.0]


def test_params_law_2a_and_2b():
    fig2 = osa_params(load_scenario(SCENARIOS / "paper-fig2.toml"))
    Q = nat.as_numpy(fig2.Qbar)
    assert Q[1, 1] == 1e2 and Q[0, 0] == 0.0 and fig2.integral == 0     # law 2a
    mission = osa_params(load_scenario(SCENARIOS / "paper-mission.toml"))
    Q = nat.as_numpy(mission.Qbar)
    assert Q[0, 0] == 1e2 and Q[1, 1] == 0.0 and mission.integral == 1  # law 2b
    assert np.diag(Q)[2:] == pytest.approx([1e2] * 3)
    assert np.diag(nat.as_numpy(mission.R)) == pytest.approx([1e-2] * 4)
    assert list(mission.h) == pytest.approx([0.5, 0.1, 0.1, 0.1])
    assert mission.h_pos == 1.0
    assert list(mission.U_max) == pytest.approx([12.0, 3.0, 3.0, 0.15])
    assert list(mission.ref_omega) == pytest.approx([2.0, 2.0, 0.5, 2.0])
    assert nat.params_check(mission) == 0


def test_sim_structs_from_scenario():
    sc = load_scenario(SCENARIOS / "paper-mission.toml")
    v = osa_sim_vehicle(sc)
    assert v.mass == 0.65 and v.payload == 6.0 and v.payload_release_time == 20.0
    assert v.payload_kind == nat.PAYLOAD_WEIGHT
    cfg = osa_sim_config(sc)
    assert cfg.cfg.n_setpoints == 3 and cfg.cfg.plant_steps_per_tick == 1
    assert cfg.cfg.wind == nat.WIND_PAPER
    assert list(cfg.cfg.noise_sigma) == pytest.approx([0.1] * 12)
    assert cfg.setpoint_value[0].tolist() == [-1.0, -1.0, 4.0, 0.0]


def test_controller_wrapper_returns_bounded_command():
    c = nat.Controller()
    c.reset((0.0, 0.0, 0.0), 0.0)
    status, out = c.update((0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 1.0), 0.0, 0.01)
    U = nat.as_numpy(out.U)
    assert np.all(np.isfinite(U))
    assert np.all(U >= nat.as_numpy(c.params.U_min) - 1e-12)
    assert np.all(U <= nat.as_numpy(c.params.U_max) + 1e-12)
    status, out = c.update((np.nan, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 1.0), 0.0, 0.01)
    assert status & nat.STATUS_BITS["NONFINITE_INPUT"]
    assert np.all(np.isfinite(nat.as_numpy(out.U)))


def test_simulator_n_vehicles_have_independent_noise():
    from osampc.simulate import Simulator
    sim = Simulator(load_scenario(SCENARIOS / "paper-mission-feasible.toml"), n_vehicles=3)
    log = sim.run(50)
    assert log.shape == (50, 3, nat.LOG_NCOLS)
    z = log[:, :, nat.LOG_INDEX["U1"]]
    assert not np.array_equal(z[:, 0], z[:, 1])
    assert sim.t == pytest.approx(0.5)
