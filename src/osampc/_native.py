"""ctypes binding of libosampc_c.so: struct mirrors, layout check, thin wrappers.

The library (built by CMake from core/ and sim/, installed beside this file)
exports the plain C API of core/include/osampc/*.h and sim/include/osampc/sim.h.
ctypes mirrors of the structs are only safe if they match the compiler's
layout exactly, so at load time every mirror's sizeof and every field's
offset and size are compared with the table that sim/src/python_abi.c
computes with sizeof/offsetof; any mismatch refuses to load, naming the
struct and field.

Set OSAMPC_LIBRARY=/path/to/libosampc_c.so to load another build (for
instance build/libosampc_c.so of a CMake tree) instead of the installed one.
"""

from __future__ import annotations

import ctypes as C
import math
import os
from pathlib import Path

import numpy as np

ABI_VERSION = 1  # must equal osa_abi_version() of python_abi.c


class NativeLibraryError(RuntimeError):
    """The C library is missing, or its layout differs from these mirrors."""


def _library_path() -> Path:
    override = os.environ.get("OSAMPC_LIBRARY")
    if override:
        return Path(override)
    here = Path(__file__).resolve().parent
    for name in ("libosampc_c.so", "libosampc_c.dylib", "osampc_c.dll"):
        if (here / name).exists():
            return here / name
    return here / "libosampc_c.so"


def _load() -> C.CDLL:
    path = _library_path()
    if not path.exists():
        raise NativeLibraryError(
            f"osampc C library not found at {path}. Install the package with "
            "`pip install .` (it builds the library with CMake), or point "
            "OSAMPC_LIBRARY at a built libosampc_c.so."
        )
    try:
        return C.CDLL(str(path))
    except OSError as exc:
        raise NativeLibraryError(f"cannot load {path}: {exc}") from exc


lib = _load()
LIBRARY_PATH = _library_path()

for _name, _res in (("osa_abi_version", C.c_int), ("osa_abi_real_size", C.c_int),
                    ("osa_abi_enum_size", C.c_int), ("osa_abi_sim_nstate", C.c_int),
                    ("osa_abi_log_ncols", C.c_int)):
    getattr(lib, _name).restype = _res
    getattr(lib, _name).argtypes = []

if lib.osa_abi_version() != ABI_VERSION:
    raise NativeLibraryError(
        f"{LIBRARY_PATH}: ABI table version {lib.osa_abi_version()}, binding expects {ABI_VERSION}"
    )

REAL_SIZE = lib.osa_abi_real_size()
if REAL_SIZE == 8:
    real = C.c_double
elif REAL_SIZE == 4:
    real = C.c_float
else:  # pragma: no cover - no such build exists
    raise NativeLibraryError(f"{LIBRARY_PATH}: sizeof(osa_real) = {REAL_SIZE}, expected 4 or 8")
REAL_IS_DOUBLE = REAL_SIZE == 8

if lib.osa_abi_enum_size() != C.sizeof(C.c_int):
    raise NativeLibraryError(
        f"{LIBRARY_PATH}: enums are {lib.osa_abi_enum_size()} bytes, mirrors use int"
    )
enum = C.c_int

# Mirrored constants (sim.h); checked against the library below.
SIM_NSTATE = 17
LOG_NCOLS = 38

# Log columns of sim.h (OSA_L_*), in order; CSV and numpy column names.
LOG_COLUMNS = (
    "t",
    "x", "y", "z", "vx", "vy", "vz",
    "phi", "theta", "psi", "phi_dot", "theta_dot", "psi_dot",
    "x_ref", "y_ref", "z_ref", "phi_ref", "theta_ref", "psi_ref",
    "U1", "U2", "U3", "U4",
    "w1", "w2", "w3", "w4",
    "payload",
    "Fx", "Fy", "Fz",
    "U1_free", "U2_free", "U3_free", "U4_free",
    "e_z0",
    "status",
    "rotor_excess",
)
LOG_INDEX = {name: k for k, name in enumerate(LOG_COLUMNS)}

# Enum values (osa.h, sim.h).
CONSTRAINTS_BOX, CONSTRAINTS_ROTOR = 0, 1
PLANT_PAPER, PLANT_RIGID = 0, 1
LAYOUTS = {"plus": 0, "x": 1}  # osa_layout (vehicle.h)
PAYLOAD_WEIGHT, PAYLOAD_MASS = 0, 1
WIND_NONE, WIND_PAPER, WIND_GUST, WIND_TURBULENCE = 0, 1, 2, 3

# Status bits of osa_update (osa.h).
STATUS_BITS = {
    "NONFINITE_INPUT": 1 << 0,
    "NUMERIC": 1 << 1,
    "SAT_U1": 1 << 2,
    "SAT_U2": 1 << 3,
    "SAT_U3": 1 << 4,
    "SAT_U4": 1 << 5,
    "TILT_LIMITED": 1 << 6,
    "NO_THRUST": 1 << 7,
    "INTEGRAL_HELD": 1 << 8,
    "ATTITUDE_LIMIT": 1 << 9,
    "ROTOR_LIMITED": 1 << 10,
    "BAD_PARAMS": 1 << 11,
}

QP_MAX_N = 4


def _arr(t, *dims):
    for d in reversed(dims):
        t = t * d
    return t


# --- struct mirrors (field order and types exactly as in the headers) -------

class OsaRotor(C.Structure):
    _fields_ = [("x", real), ("y", real), ("spin", C.c_int)]


class OsaVehicle(C.Structure):
    _fields_ = [
        ("mass", real), ("inertia", _arr(real, 3)), ("thrust_factor", real),
        ("drag_factor", real), ("rotor_inertia", real), ("arm_length", real),
        ("gravity", real), ("rotor", _arr(OsaRotor, 4)),
    ]


class OsaMixer(C.Structure):
    _fields_ = [("A", _arr(real, 4, 4)), ("A_inv", _arr(real, 4, 4))]


class OsaRefFilter(C.Structure):
    _fields_ = [("zeta", real), ("omega", real), ("value", real), ("rate", real)]


class OsaParams(C.Structure):
    _fields_ = [
        ("model", OsaVehicle),
        ("h", _arr(real, 4)),
        ("Qbar", _arr(real, 5, 5)),
        ("R", _arr(real, 4, 4)),
        ("integral", C.c_int),
        ("anti_windup", C.c_int),
        ("integral_limit", real),
        ("h_pos", real),
        ("Q_pos", _arr(real, 2, 2)),
        ("R_pos", _arr(real, 2, 2)),
        ("max_tilt", real),
        ("ref_zeta", _arr(real, 4)),
        ("ref_omega", _arr(real, 4)),
        ("constraints", enum),
        ("U_min", _arr(real, 4)),
        ("U_max", _arr(real, 4)),
        ("omega_min", real),
        ("omega_max", real),
    ]


class OsaMeasurement(C.Structure):
    _fields_ = [("pos", _arr(real, 3)), ("vel", _arr(real, 3)),
                ("euler", _arr(real, 3)), ("euler_rate", _arr(real, 3))]


class OsaSetpoint(C.Structure):
    _fields_ = [("pos", _arr(real, 3)), ("yaw", real)]


class OsaOutput(C.Structure):
    _fields_ = [
        ("U", _arr(real, 4)), ("U_free", _arr(real, 4)), ("omega", _arr(real, 4)),
        ("ref_pos", _arr(real, 3)), ("ref_vel", _arr(real, 3)), ("ref_acc", _arr(real, 3)),
        ("ref_euler", _arr(real, 3)), ("e_z0", real), ("status", C.c_uint),
    ]


class OsaController(C.Structure):
    _fields_ = [
        ("p", OsaParams), ("mixer", OsaMixer), ("ref", _arr(OsaRefFilter, 4)),
        ("e_z0", real), ("omega_last", _arr(real, 4)), ("U_last", _arr(real, 4)),
        ("params_bad", C.c_uint),
    ]


class OsaSimVehicle(C.Structure):
    _fields_ = [
        ("mass", C.c_double), ("inertia", _arr(C.c_double, 3)),
        ("thrust_factor", C.c_double), ("drag_factor", C.c_double),
        ("rotor_inertia", C.c_double), ("arm_length", C.c_double),
        ("gravity", C.c_double), ("wind_arm", C.c_double), ("payload_arm", C.c_double),
        ("motor_tau", C.c_double), ("omega_min", C.c_double), ("omega_max", C.c_double),
        ("payload_kind", enum), ("payload", C.c_double),
        ("payload_release_time", C.c_double), ("wind_scale", C.c_double),
        ("initial_pos", _arr(C.c_double, 3)), ("initial_yaw", C.c_double),
        ("rotor", _arr(OsaRotor, 4)),
    ]


class OsaSimWindParams(C.Structure):
    _fields_ = [
        ("gust_amplitude", _arr(C.c_double, 3)), ("gust_start", C.c_double),
        ("gust_duration", C.c_double), ("turb_tau", C.c_double),
        ("turb_sigma", _arr(C.c_double, 3)),
    ]


class OsaSimConfig(C.Structure):
    _fields_ = [
        ("plant", enum), ("ground", C.c_int), ("dt_plant", C.c_double),
        ("plant_steps_per_tick", C.c_int), ("wind", enum),
        ("noise_sigma", _arr(C.c_double, 12)), ("n_setpoints", C.c_int),
        ("setpoint_time", C.POINTER(C.c_double)),
        ("setpoint_value", C.POINTER(C.c_double)),
        ("wind_params", OsaSimWindParams),
    ]


# typedef unsigned (*osa_sim_control_fn)(void *ctx, size_t vehicle, const osa_measurement *m,
#                                        const osa_setpoint *sp, osa_real dt, osa_output *out);
CONTROL_FN = C.CFUNCTYPE(C.c_uint, C.c_void_p, C.c_size_t, C.POINTER(OsaMeasurement),
                         C.POINTER(OsaSetpoint), real, C.POINTER(OsaOutput))


class OsaSim(C.Structure):
    _fields_ = [
        ("cfg", OsaSimConfig), ("n", C.c_size_t), ("t", C.c_double), ("tick", C.c_long),
        ("veh", C.POINTER(OsaSimVehicle)), ("ctrl", C.POINTER(OsaController)),
        ("state", C.POINTER(C.c_double)), ("u_hold", C.POINTER(C.c_double)),
        ("rng", C.POINTER(C.c_uint64)),
        ("control", C.c_void_p), ("control_ctx", C.c_void_p), ("seed", C.c_uint64),
        ("wind_state", C.POINTER(C.c_double)), ("wind_rng", C.POINTER(C.c_uint64)),
        ("metrics", C.c_void_p),  # osa_run_metrics[n], opaque here (run_metrics.h)
        ("faults", C.c_void_p),
    ]


class OsaRunMetricsSettings(C.Structure):
    _fields_ = [
        ("U_min", _arr(C.c_double, 4)), ("U_max", _arr(C.c_double, 4)),
        ("recovery_window", C.c_double), ("recovery_band", C.c_double),
        ("rotor_tolerance", C.c_double), ("takeoff_height", C.c_double),
    ]


class OsaPidParams(C.Structure):
    _fields_ = [
        ("model", OsaVehicle),
        ("pos_kp", _arr(real, 2)), ("pos_kd", _arr(real, 2)), ("pos_ki", _arr(real, 2)),
        ("alt_kp", real), ("alt_kd", real), ("alt_ki", real),
        ("att_kp", _arr(real, 3)), ("att_kd", _arr(real, 3)), ("att_ki", _arr(real, 3)),
        ("pos_i_limit", real), ("alt_i_limit", real), ("att_i_limit", real),
        ("max_tilt", real), ("ref_zeta", _arr(real, 4)), ("ref_omega", _arr(real, 4)),
        ("U_min", _arr(real, 4)), ("U_max", _arr(real, 4)),
    ]


class OsaPidController(C.Structure):
    _fields_ = [
        ("p", OsaPidParams), ("ref", _arr(OsaRefFilter, 4)), ("i_pos", _arr(real, 2)),
        ("i_z", real), ("i_att", _arr(real, 3)), ("U_last", _arr(real, 4)),
        ("params_bad", C.c_uint),
    ]


class OsaSe3Params(C.Structure):
    _fields_ = [
        ("model", OsaVehicle),
        ("kx", _arr(real, 3)), ("kv", _arr(real, 3)), ("ki", _arr(real, 3)), ("i_limit", real),
        ("kR", _arr(real, 3)), ("kW", _arr(real, 3)), ("max_tilt", real),
        ("ref_zeta", _arr(real, 4)), ("ref_omega", _arr(real, 4)),
        ("U_min", _arr(real, 4)), ("U_max", _arr(real, 4)),
    ]


class OsaSe3Controller(C.Structure):
    _fields_ = [
        ("p", OsaSe3Params), ("ref", _arr(OsaRefFilter, 4)), ("i_pos", _arr(real, 3)),
        ("U_last", _arr(real, 4)), ("params_bad", C.c_uint),
    ]


class OsaLqrParams(C.Structure):
    _fields_ = [
        ("model", OsaVehicle), ("K", _arr(real, 4, 13)), ("U_hover", _arr(real, 4)),
        ("anti_windup", C.c_int), ("i_limit", real),
        ("ref_zeta", _arr(real, 4)), ("ref_omega", _arr(real, 4)),
        ("U_min", _arr(real, 4)), ("U_max", _arr(real, 4)),
    ]


class OsaLqrController(C.Structure):
    _fields_ = [
        ("p", OsaLqrParams), ("ref", _arr(OsaRefFilter, 4)), ("e_zi", real),
        ("U_last", _arr(real, 4)), ("params_bad", C.c_uint),
    ]


MIRRORS = {
    "osa_rotor": OsaRotor,
    "osa_vehicle": OsaVehicle, "osa_mixer": OsaMixer, "osa_ref_filter": OsaRefFilter,
    "osa_params": OsaParams, "osa_measurement": OsaMeasurement, "osa_setpoint": OsaSetpoint,
    "osa_output": OsaOutput, "osa_controller": OsaController,
    "osa_sim_vehicle": OsaSimVehicle, "osa_sim_wind_params": OsaSimWindParams,
    "osa_sim_config": OsaSimConfig, "osa_sim": OsaSim,
    "osa_run_metrics_settings": OsaRunMetricsSettings,
    "osa_pid_params": OsaPidParams, "osa_pid_controller": OsaPidController,
    "osa_se3_params": OsaSe3Params, "osa_se3_controller": OsaSe3Controller,
    "osa_lqr_params": OsaLqrParams, "osa_lqr_controller": OsaLqrController,
}



class _AbiEntry(C.Structure):
    _fields_ = [("type_name", C.c_char_p), ("field", C.c_char_p),
                ("offset", C.c_size_t), ("size", C.c_size_t)]


def abi_table() -> list[tuple[str, str, int, int]]:
    """The library's layout table: (type, field or '', offset, size)."""
    count = C.c_size_t(0)
    table = lib.osa_abi_table(C.byref(count))
    return [(table[k].type_name.decode(), table[k].field.decode(),
             int(table[k].offset), int(table[k].size)) for k in range(count.value)]


def abi_mismatches() -> list[str]:
    """Every difference between the mirrors and the library, as readable lines."""
    problems: list[str] = []
    if lib.osa_abi_sim_nstate() != SIM_NSTATE:
        problems.append(f"OSA_SIM_NSTATE: library {lib.osa_abi_sim_nstate()}, binding {SIM_NSTATE}")
    if lib.osa_abi_log_ncols() != LOG_NCOLS or len(LOG_COLUMNS) != LOG_NCOLS:
        problems.append(f"OSA_L_NCOLS: library {lib.osa_abi_log_ncols()}, binding {LOG_NCOLS} "
                        f"({len(LOG_COLUMNS)} column names)")
    seen_fields: dict[str, set[str]] = {name: set() for name in MIRRORS}
    for type_name, field, offset, size in abi_table():
        mirror = MIRRORS.get(type_name)
        if mirror is None:
            problems.append(f"{type_name}: in the library's table but not mirrored")
            continue
        if not field:
            if C.sizeof(mirror) != size:
                problems.append(f"sizeof({type_name}): library {size}, mirror {C.sizeof(mirror)}")
            continue
        seen_fields[type_name].add(field)
        desc = getattr(mirror, field, None)
        if desc is None:
            problems.append(f"{type_name}.{field}: missing from the mirror")
        elif desc.offset != offset or desc.size != size:
            problems.append(f"{type_name}.{field}: library offset {offset} size {size}, "
                            f"mirror offset {desc.offset} size {desc.size}")
    for type_name, mirror in MIRRORS.items():
        for name, *_ in mirror._fields_:
            if name not in seen_fields[type_name]:
                problems.append(f"{type_name}.{name}: mirrored but not in the library's table")
    return problems


lib.osa_abi_table.restype = C.POINTER(_AbiEntry)
lib.osa_abi_table.argtypes = [C.POINTER(C.c_size_t)]

_problems = abi_mismatches()
if _problems:
    raise NativeLibraryError(
        f"{LIBRARY_PATH}: the ctypes mirrors in {__file__} do not match the C headers "
        "(rebuild and reinstall the package; if the headers changed, update the mirrors):\n  "
        + "\n  ".join(_problems)
    )


# --- function prototypes -----------------------------------------------------

def _proto(name, restype, *argtypes):
    fn = getattr(lib, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn


_P = C.POINTER
_proto("osa_vehicle_default", None, _P(OsaVehicle))
_proto("osa_params_default", None, _P(OsaParams))
_proto("osa_params_check", C.c_int, _P(OsaParams))
_proto("osa_init", None, _P(OsaController), _P(OsaParams))
_proto("osa_reset", None, _P(OsaController), _P(real), real)
_proto("osa_update", C.c_uint, _P(OsaController), _P(OsaMeasurement), _P(OsaSetpoint),
       real, _P(OsaOutput))
_proto("osa_mixer_init", None, _P(OsaMixer), _P(OsaVehicle))
_proto("osa_mixer_forward", None, _P(OsaMixer), _P(real), _P(real))
_proto("osa_mixer_inverse", None, _P(OsaMixer), _P(real), _P(real))
_proto("osa_mixer_net_rotor_speed", real, _P(OsaRotor), _P(real))
_proto("osa_rotor_layout", None, enum, real, _P(OsaRotor))
_proto("osa_mixer_unit_rows", None, _P(OsaRotor), real, _P(_arr(real, 4)))
_proto("osa_vehicle_check", enum, _P(OsaVehicle))
_proto("osa_sim_mixer_inverse_n", None, _P(OsaSimVehicle), C.c_size_t, _P(C.c_double),
       _P(C.c_double))
_proto("osa_sim_init", C.c_int, _P(OsaSim), _P(OsaSimConfig), C.c_size_t, _P(OsaSimVehicle),
       _P(OsaController), _P(C.c_double), _P(C.c_double), _P(C.c_uint64), C.c_uint64)
_proto("osa_sim_run", C.c_int, _P(OsaSim), C.c_long, _P(C.c_double))
_proto("osa_sim_run_timed", C.c_int, _P(OsaSim), C.c_long, _P(C.c_double), _P(C.c_double))
_proto("osa_sim_set_controller", None, _P(OsaSim), C.c_void_p, C.c_void_p)
_proto("osa_sim_set_wind_buffers", C.c_int, _P(OsaSim), _P(C.c_double), _P(C.c_uint64))
_proto("osa_sim_wind", None, enum, C.c_double, _P(C.c_double))
_proto("osa_sim_wind_gust", None, _P(OsaSimWindParams), C.c_double, _P(C.c_double))
_proto("osa_sim_turbulence_init", None, _P(OsaSimWindParams), _P(C.c_uint64), _P(C.c_double))
_proto("osa_sim_turbulence_step", None, _P(OsaSimWindParams), C.c_double, _P(C.c_uint64),
       _P(C.c_double))
_proto("osa_sim_rotor_excess", C.c_double, _P(OsaSimVehicle), _P(C.c_double))
_proto("osa_sim_seed_vehicle", C.c_int, _P(OsaSim), C.c_size_t, C.c_uint64)
_proto("osa_sim_set_metrics", C.c_int, _P(OsaSim), C.c_void_p, _P(OsaRunMetricsSettings))
_proto("osa_run_metrics_values_n", None, C.c_void_p, C.c_size_t, _P(C.c_double))
_proto("osa_run_metrics_name", C.c_char_p, C.c_int)
_proto("osa_run_metrics_size", C.c_size_t)
_proto("osa_abi_run_metrics_count", C.c_int)
# Names of the per-run metrics, in the order of run_metrics.h's OSA_RM_* (from the library).
RUN_METRICS = tuple(lib.osa_run_metrics_name(k).decode()
                    for k in range(lib.osa_abi_run_metrics_count()))
for _b, _S, _Cc in (("pid", OsaPidParams, OsaPidController),
                    ("se3", OsaSe3Params, OsaSe3Controller),
                    ("lqr", OsaLqrParams, OsaLqrController)):
    _proto(f"osa_{_b}_params_default", None, _P(_S))
    _proto(f"osa_{_b}_params_check", C.c_int, _P(_S))
    _proto(f"osa_{_b}_init", None, _P(_Cc), _P(_S))
    _proto(f"osa_{_b}_reset", None, _P(_Cc), _P(real), real)
    _proto(f"osa_{_b}_update", C.c_uint, _P(_Cc), _P(OsaMeasurement), _P(OsaSetpoint), real,
           _P(OsaOutput))
OSA_PID_SIM_CONTROL = C.cast(lib.osa_pid_sim_control, C.c_void_p).value
OSA_SE3_SIM_CONTROL = C.cast(lib.osa_se3_sim_control, C.c_void_p).value
OSA_LQR_SIM_CONTROL = C.cast(lib.osa_lqr_sim_control, C.c_void_p).value
# Address of a C function, for OsaSim.control (a C controller runs in the C loop).
OSA_SIM_CONTROL_OSA = C.cast(lib.osa_sim_control_osa, C.c_void_p).value
# The QP solver (box_qp4.h) may land after the rest; bind it if present.
try:
    _proto("osa_box_qp4_solve", C.c_int, C.c_int, _P(_arr(real, QP_MAX_N)), _P(real),
           _P(real), _P(real), _P(real), C.c_void_p)
    HAVE_BOX_QP4 = True
except AttributeError:  # pragma: no cover
    HAVE_BOX_QP4 = False


# --- thin wrappers ------------------------------------------------------------

def _real_array(values, n: int):
    values = list(values)
    if len(values) != n:
        raise ValueError(f"expected {n} values, got {len(values)}")
    return _arr(real, n)(*values)


def as_numpy(c_array) -> np.ndarray:
    """Copy of a (possibly nested) ctypes array as float64 numpy."""
    return np.array(np.ctypeslib.as_array(c_array), dtype=np.float64)


def vehicle_default() -> OsaVehicle:
    v = OsaVehicle()
    lib.osa_vehicle_default(C.byref(v))
    return v


def params_default() -> OsaParams:
    """The paper's gains and bounds, law 2b, anti-windup on (osa_params_default)."""
    p = OsaParams()
    lib.osa_params_default(C.byref(p))
    return p


def params_check(p: OsaParams) -> int:
    """0 if usable, otherwise the 1-based index of the first bad field group (osa.c)."""
    return int(lib.osa_params_check(C.byref(p)))


class Controller:
    """One OSA controller (osa.h) for direct use: init / reset / update."""

    def __init__(self, params: OsaParams | None = None):
        self.params = params if params is not None else params_default()
        self.c = OsaController()
        lib.osa_init(C.byref(self.c), C.byref(self.params))
        self.out = OsaOutput()

    def reset(self, pos=(0.0, 0.0, 0.0), yaw: float = 0.0) -> None:
        lib.osa_reset(C.byref(self.c), _real_array(pos, 3), real(yaw))

    def update(self, pos, vel, euler, euler_rate, target_pos, target_yaw: float,
               dt: float) -> tuple[int, OsaOutput]:
        m = OsaMeasurement(_real_array(pos, 3), _real_array(vel, 3),
                           _real_array(euler, 3), _real_array(euler_rate, 3))
        sp = OsaSetpoint(_real_array(target_pos, 3), real(target_yaw))
        status = lib.osa_update(C.byref(self.c), C.byref(m), C.byref(sp), real(dt),
                                C.byref(self.out))
        return int(status), self.out

    @property
    def e_z0(self) -> float:
        return float(self.c.e_z0)


def mixer(vehicle: OsaVehicle | None = None) -> OsaMixer:
    mx = OsaMixer()
    v = vehicle if vehicle is not None else vehicle_default()
    lib.osa_mixer_init(C.byref(mx), C.byref(v))
    return mx


def mixer_forward(mx: OsaMixer, w_sq) -> np.ndarray:
    """U = A w with w = omega^2."""
    out = _arr(real, 4)()
    lib.osa_mixer_forward(C.byref(mx), _real_array(w_sq, 4), out)
    return as_numpy(out)


def mixer_inverse(mx: OsaMixer, U) -> np.ndarray:
    """w = A^-1 U (may be negative)."""
    out = _arr(real, 4)()
    lib.osa_mixer_inverse(C.byref(mx), _real_array(U, 4), out)
    return as_numpy(out)


def net_rotor_speed(vehicle: OsaVehicle, omega) -> float:
    return float(lib.osa_mixer_net_rotor_speed(vehicle.rotor, _real_array(omega, 4)))


def mixer_unit_rows(vehicle: OsaVehicle) -> np.ndarray:
    """N (4 x 4) of vehicle's rotor table, U = diag(alpha, alpha, alpha, beta) N w (mixer.h)."""
    out = _arr(real, 4, 4)()
    lib.osa_mixer_unit_rows(vehicle.rotor, vehicle.arm_length, out)
    return np.array([[float(out[i][j]) for j in range(4)] for i in range(4)]) + 0.0  # no -0.0


def set_layout(vehicle: OsaVehicle | OsaSimVehicle, layout: str) -> None:
    """vehicle.rotor = the rotor table of layout ("plus" or "x") at vehicle.arm_length."""
    lib.osa_rotor_layout(LAYOUTS[layout], vehicle.arm_length, vehicle.rotor)


def sim_mixer_inverse(vehicle: OsaSimVehicle, U) -> np.ndarray:
    """w = omega^2 (n, 4) that commands U (n, 4) need from vehicle's rotors, as the plants
    compute it (osa_sim_mixer_inverse_n); may be negative."""
    U = np.ascontiguousarray(np.atleast_2d(np.asarray(U, dtype=np.float64)))
    w = np.empty_like(U)
    dp = C.POINTER(C.c_double)
    lib.osa_sim_mixer_inverse_n(C.byref(vehicle), U.shape[0], U.ctypes.data_as(dp),
                                w.ctypes.data_as(dp))
    return w


def sim_wind(kind: int, t: float) -> np.ndarray:
    """Wind force of SPEC §1c at time t, world frame [N]."""
    F = (C.c_double * 3)()
    lib.osa_sim_wind(kind, float(t), F)
    return np.array(F[:], dtype=np.float64)


class _QpInfo(C.Structure):
    _fields_ = [("iterations", C.c_int), ("active", C.c_int * QP_MAX_N)]


def box_qp4_solve(H, g, lo, hi) -> tuple[int, np.ndarray, int, np.ndarray]:
    """min 1/2 x'Hx + g'x s.t. lo <= x <= hi, n = len(g) <= 4 (box_qp4.h).

    Returns (status, x, iterations, active) with active[i] in {-1, 0, +1}."""
    if not HAVE_BOX_QP4:
        raise NativeLibraryError("this library has no osa_box_qp4_solve")
    H = np.asarray(H, dtype=np.float64)
    n = len(g)
    if not 1 <= n <= QP_MAX_N or H.shape != (n, n):
        raise ValueError(f"need 1 <= n <= {QP_MAX_N} and H of shape (n, n); got n={n}, H {H.shape}")

    def pad(v):
        v = list(np.asarray(v, dtype=np.float64)) + [0.0] * (QP_MAX_N - n)
        return _real_array(v, QP_MAX_N)

    Hc = (_arr(real, QP_MAX_N) * QP_MAX_N)()
    for i in range(n):
        for j in range(n):
            Hc[i][j] = H[i, j]
    x = _arr(real, QP_MAX_N)()
    info = _QpInfo()
    status = lib.osa_box_qp4_solve(n, Hc, pad(g), pad(lo), pad(hi), x, C.byref(info))
    return int(status), as_numpy(x)[:n], int(info.iterations), np.array(info.active[:n])


INF = math.inf
