"""The binding generated from the C headers (issue 8): the names Python derives from the
headers come out complete and in order, fields set from Python are the fields C reads,
the float/double choice is reported, the scenario maps onto osa_params as documented,
wind agrees.

Layouts need no test of their own: cffi's API mode compiles the binding against the
headers, so sizeof and offsets are the compiler's by construction."""

import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pytest

from osampc import _native as nat
from osampc.params import SCENARIO_FIELDS, ParamsError, osa_params, osa_sim_config, osa_sim_vehicle
from osampc.scenario import load_scenario, parse_scenario
from osampc.simulate import Simulator

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
lib, ffi = nat.lib, nat.ffi


def test_log_columns_are_the_enum_in_order():
    assert len(nat.LOG_COLUMNS) == nat.LOG_NCOLS == lib.OSA_L_NCOLS
    assert len(set(nat.LOG_COLUMNS)) == nat.LOG_NCOLS
    # every OSA_L_* below OSA_L_NCOLS, by value, with no gap
    values = [v for v in nat.constants("OSA_L_").values() if v < lib.OSA_L_NCOLS]
    assert values == list(range(lib.OSA_L_NCOLS))
    for name, k in (("t", lib.OSA_L_T), ("phi_dot", lib.OSA_L_PHI_DOT), ("U1", lib.OSA_L_U1),
                    ("w4", lib.OSA_L_W4), ("Fx", lib.OSA_L_FX), ("U4_free", lib.OSA_L_U4_FREE),
                    ("e_z0", lib.OSA_L_E_Z0), ("status", lib.OSA_L_STATUS),
                    ("rotor_excess", lib.OSA_L_ROTOR_EXCESS)):
        assert nat.LOG_INDEX[name] == k, name


def test_log_columns_name_what_c_writes_there():
    sc = load_scenario(SCENARIOS / "paper-mission.toml")      # 6 N payload, paper wind
    r = Simulator(sc, 1).run(30)[:, 0, :]
    assert np.all(r[:, nat.LOG_INDEX["payload"]] == 6.0)
    assert r[:, nat.LOG_INDEX["t"]] == pytest.approx(0.01 * np.arange(30))
    x0, _, z0 = sc.vehicle.initial_position                     # the true state at tick 0
    assert r[0, nat.LOG_INDEX["x"]] == x0 and r[0, nat.LOG_INDEX["z"]] == z0
    assert r[:, nat.LOG_INDEX["U1"]] == pytest.approx(r[:, nat.LOG_INDEX["U1_free"]].clip(0, 12))


def test_status_bits_complete_and_in_order():
    bits = list(nat.STATUS_BITS.values())
    assert bits == [1 << k for k in range(len(bits))]
    assert list(nat.STATUS_BITS)[:2] == ["NONFINITE_INPUT", "NUMERIC"]
    assert nat.STATUS_BITS["BAD_PARAMS"] == lib.OSA_STATUS_BAD_PARAMS
    assert nat.SIM_NSTATE == lib.OSA_SIM_NSTATE == lib.OSA_S_W4 + 1


def test_named_enums_are_complete():
    assert ffi.typeof("osa_wind_kind").relements == {
        "OSA_WIND_NONE": 0, "OSA_WIND_PAPER": 1, "OSA_WIND_GUST": 2, "OSA_WIND_TURBULENCE": 3}
    faults = nat.enum_names("osa_params_fault")
    assert sorted(faults) == list(range(len(faults)))
    assert faults[0] == "OSA_PARAMS_OK"
    assert set(SCENARIO_FIELDS) == set(faults.values()) - {"OSA_PARAMS_OK"}


# Each field group of osa_params_fault, spoiled from Python at its LAST field where the
# group has several: C must report that group, so C reads what Python wrote, where it wrote it.
SPOIL = {
    "OSA_PARAMS_BAD_MODEL": lambda p: setattr(p.model, "gravity", -1.0),
    "OSA_PARAMS_BAD_HORIZON": lambda p: p.h.__setitem__(3, 0.0),
    "OSA_PARAMS_BAD_QBAR": lambda p: p.Qbar[4].__setitem__(4, -1.0),
    "OSA_PARAMS_BAD_R": lambda p: p.R[3].__setitem__(3, 0.0),
    "OSA_PARAMS_BAD_INTEGRAL_LIMIT": lambda p: setattr(p, "integral_limit", 0.0),
    "OSA_PARAMS_BAD_POSITION": lambda p: p.R_pos[1].__setitem__(1, 0.0),
    "OSA_PARAMS_BAD_MAX_TILT": lambda p: setattr(p, "max_tilt", 2.0),
    "OSA_PARAMS_BAD_REF_FILTER": lambda p: p.ref_zeta.__setitem__(3, 0.0),
    "OSA_PARAMS_BAD_U_BOX": lambda p: p.U_max.__setitem__(3, -1.0),
    "OSA_PARAMS_BAD_ROTOR_LIMITS": lambda p: setattr(p, "omega_max", -1.0),
    "OSA_PARAMS_BAD_CONSTRAINTS": lambda p: setattr(p, "constraints", 7),
}


@pytest.mark.parametrize("fault", sorted(SPOIL))
def test_a_field_set_from_python_is_read_by_c(fault):
    p = nat.params_default()
    assert nat.params_check(p) is None
    SPOIL[fault](p)
    assert nat.params_check(p) == fault
    c = nat.Controller(p)                          # osa_init copies p and flags it
    assert c.c.params_bad == getattr(lib, fault)
    status, _ = c.update((0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 1.0), 0.0, 0.01)
    assert status & nat.STATUS_BITS["BAD_PARAMS"]


def test_bad_scenario_names_the_field_group():
    data = {"controller": {"omega_min": 200.0, "omega_max": 100.0}, "setpoints": [{"t": 0.0}]}
    with pytest.raises(ParamsError, match=r"controller\.omega_min.*OSA_PARAMS_BAD_ROTOR_LIMITS"):
        osa_params(parse_scenario(data, "bad"))


def test_sim_vehicle_fields_reach_the_simulator():
    sc = parse_scenario({"vehicle": {"initial_position": [1.5, -2.0, 3.0], "initial_yaw": 0.5},
                         "setpoints": [{"t": 0.0, "x": 1.5, "y": -2.0, "z": 3.0, "yaw": 0.5}]}, "v")
    sim = Simulator(sc, 2)
    for i in range(2):
        assert [sim.state[k * 2 + i] for k in (lib.OSA_S_X, lib.OSA_S_Y, lib.OSA_S_Z)] == [1.5, -2.0, 3.0]
        assert sim.state[lib.OSA_S_A2 * 2 + i] == 0.5


def test_real_type_is_reported():
    assert nat.REAL_IS_DOUBLE                       # the Python build uses the double core
    assert ffi.sizeof("osa_real") == 8 and nat.REAL_DTYPE == np.float64


def _generator():
    spec = importlib.util.spec_from_file_location("generate_cffi", ROOT / "binding" / "generate_cffi.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
@pytest.mark.parametrize("single", [False, True])
def test_generated_cdef_follows_the_real_type(single):
    gen = _generator()
    includes = [ROOT / d for d in ("core/include", "sim/include", "baselines/include", "binding")]
    _, cdef = gen.build_ffi("cc", ROOT / "binding" / "osampc_api.h", includes,
                            ["OSA_SINGLE"] if single else [], [])
    real = "float" if single else "double"
    assert f"typedef {real} osa_real;" in cdef
    assert f"osa_setpoint *, {real}, osa_output *);" in cdef   # the extern "Python" entry point
    assert "#define OSA_STATUS_BAD_PARAMS ..." in cdef and "#define OSA_SIM_E_WIND ..." in cdef
    assert "sqrt" not in cdef and "OSA_REAL_MAX" not in cdef  # libm and non-integer macros stay out


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_generator_keeps_declarations_and_drops_inline_bodies(tmp_path):
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "thing.h").write_text(
        "#include <math.h>\n#define THING_N 3\n#define THING_SCALE 2.5\n"
        "typedef struct { double v[THING_N]; } thing;\n"
        "static inline double thing_sum(const thing *t) { int k; double s = 0;"
        " for (k = 0; k < THING_N; k++) { s += t->v[k]; } return s; }\n"
        "void thing_fill(thing *t, double x);\n")
    (tmp_path / "api.h").write_text('#include "thing.h"\n')
    _, cdef = _generator().build_ffi("cc", tmp_path / "api.h", [tmp_path / "inc"], [], [])
    assert "typedef struct { double v[3]; } thing;" in cdef
    assert "void thing_fill(thing *t, double x);" in cdef
    assert "thing_sum" not in cdef and "sqrt" not in cdef          # no body, no libm
    assert "#define THING_N ..." in cdef and "THING_SCALE" not in cdef


def _paper_wind(t: float) -> list[float]:
    """model.md §1c, written out here independently of sim/src/wind.c."""
    import math
    step = (1.0 if t >= 0.0 else 0.0) - (1.0 if t >= 4.0 else 0.0)
    return [0.5 * step + 0.01 * math.sin(math.pi * t / 10.0),
            0.5 * step + 0.1 * math.sin(4.0 * math.pi * t),
            0.1 * math.sin(4.0 * math.pi * t) + 2.0 * math.cos(math.pi * t / 10.0)]


def test_wind_matches_c():
    F = nat.new("double", 3)
    for t in np.linspace(0.0, 40.0, 97):
        lib.osa_sim_wind(lib.OSA_WIND_PAPER, t, F)
        assert list(F) == pytest.approx(_paper_wind(t), abs=1e-12)
    lib.osa_sim_wind(lib.OSA_WIND_NONE, 3.0, F)
    assert list(F) == [0.0, 0.0, 0.0]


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
    assert nat.params_check(mission) is None


def test_sim_structs_from_scenario():
    sc = load_scenario(SCENARIOS / "paper-mission.toml")
    v = osa_sim_vehicle(sc)
    assert v.mass == 0.65 and v.payload == 6.0 and v.payload_release_time == 20.0
    assert v.payload_kind == lib.OSA_PAYLOAD_WEIGHT
    cfg = osa_sim_config(sc)
    assert cfg.cfg.n_setpoints == 3 and cfg.cfg.plant_steps_per_tick == 1
    assert cfg.cfg.wind == lib.OSA_WIND_PAPER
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
    sim = Simulator(load_scenario(SCENARIOS / "paper-mission-feasible.toml"), n_vehicles=3)
    log = sim.run(50)
    assert log.shape == (50, 3, nat.LOG_NCOLS)
    z = log[:, :, nat.LOG_INDEX["U1"]]
    assert not np.array_equal(z[:, 0], z[:, 1])
    assert sim.t == pytest.approx(0.5)
