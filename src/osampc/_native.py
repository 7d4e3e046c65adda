"""The C binding: osampc._osampc_cffi, generated from the headers at build time.

binding/generate_cffi.py gives cffi (API mode) the preprocessed declarations of
core/include, sim/include and baselines/include; the extension is compiled by
CMake against the same headers. So every struct layout, enum value and integer
constant seen here is the compiler's, and this module only derives Python
names from them and adds a few thin helpers:

  ffi, lib        cffi's: ffi.new("osa_params *"), lib.osa_update(...), lib.OSA_STATUS_SAT_U1
  REAL_IS_DOUBLE  whether the core was built with osa_real = double
  LOG_COLUMNS     the log's column names, from the OSA_L_* enum of sim.h
  STATUS_BITS     the OSA_STATUS_* bits of osa.h, by name without the prefix
  LAYOUTS         the rotor layouts of vehicle.h (osa_layout), by lower-case name
  RUN_METRICS     the per-run metrics of run_metrics.h, by the names C gives them
  RUN_METRIC_UNITS  their units, name -> unit ("" for a flag or a count), from C's table
  SIM_FAULTS      the simulator's fault kinds (osa_sim_fault_kind), value -> name
"""

from __future__ import annotations

import numpy as np



class NativeLibraryError(ImportError):
    """The C extension is not built (a source tree without `pip install .`)."""


try:
    from ._osampc_cffi import ffi, lib
except ImportError as exc:  # pragma: no cover - only an unbuilt source tree
    raise NativeLibraryError(
        f"the osampc C extension is not built ({exc}); install the package with "
        "`pip install .` (or `make venv`), which generates and compiles it with CMake"
    ) from exc

REAL_IS_DOUBLE = ffi.sizeof("osa_real") == ffi.sizeof("double")
REAL_DTYPE = np.float64 if REAL_IS_DOUBLE else np.float32


def constants(prefix: str) -> dict[str, int]:
    """lib's integer constants (enum members and #defines) named prefix*, by value."""
    found = {name: getattr(lib, name) for name in dir(lib) if name.startswith(prefix)}
    found = {n: v for n, v in found.items() if isinstance(v, int)}
    return dict(sorted(found.items(), key=lambda item: item[1]))


def enum_names(ctype: str) -> dict[int, str]:
    """value -> member name of a named C enum type."""
    return dict(ffi.typeof(ctype).elements)


def _log_column_name(enum_name: str) -> str:
    """OSA_L_PHI_DOT -> phi_dot; the command U and the force F keep their capital
    (OSA_L_U1_FREE -> U1_free, OSA_L_FX -> Fx)."""
    name = enum_name.removeprefix("OSA_L_").lower()
    return name[0].upper() + name[1:] if name[0] in "uf" and name[1] in "1234xyz" else name


SIM_NSTATE = lib.OSA_SIM_NSTATE
LOG_NCOLS = lib.OSA_L_NCOLS
LOG_COLUMNS = tuple(_log_column_name(n) for n, v in constants("OSA_L_").items() if v < LOG_NCOLS)
LOG_INDEX = {name: k for k, name in enumerate(LOG_COLUMNS)}
STATUS_BITS = {n.removeprefix("OSA_STATUS_"): v for n, v in constants("OSA_STATUS_").items()}
LAYOUTS = {name.removeprefix("OSA_LAYOUT_").lower(): v for v, name in enum_names("osa_layout").items()}
RUN_METRICS = tuple(ffi.string(lib.osa_run_metrics_name(k)).decode() for k in range(lib.OSA_RM_COUNT))
RUN_METRIC_UNITS = {name: ffi.string(lib.osa_run_metrics_unit(k)).decode("utf-8")
                    for k, name in enumerate(RUN_METRICS)}
SIM_FAULTS = {v: name.removeprefix("OSA_SIM_FAULT_").lower()
              for v, name in enum_names("osa_sim_fault_kind").items()}


def new(ctype: str, n: int | None = None):
    """A zeroed C object (ctype *) or array (ctype[n]), owned by Python."""
    return ffi.new(f"{ctype} *") if n is None else ffi.new(f"{ctype}[]", n)


def as_numpy(c_array) -> np.ndarray:
    """Copy of a (possibly nested) C array of osa_real or double as float64 numpy."""
    t, shape = ffi.typeof(c_array), []
    while t.kind == "array":
        shape.append(t.length)
        t = t.item
    dtype = np.float64 if ffi.sizeof(t) == 8 else np.float32
    return np.frombuffer(ffi.buffer(c_array), dtype=dtype).reshape(shape).astype(np.float64)


def double_ptr(a: np.ndarray):
    """double * into a C-contiguous float64 array (valid while a lives)."""
    assert a.flags.c_contiguous and a.dtype == np.float64
    return ffi.from_buffer("double[]", a)


def uint64_ptr(a: np.ndarray):
    assert a.flags.c_contiguous and a.dtype == np.uint64
    return ffi.from_buffer("uint64_t[]", a)


def params_default():
    """The paper's gains and bounds, law 2b, anti-windup on (osa_params_default)."""
    p = new("osa_params")
    lib.osa_params_default(p)
    return p


def params_check(p) -> str | None:
    """None if usable, else the osa_params_fault name of the first bad field group."""
    fault = lib.osa_params_check(p)
    return None if fault == lib.OSA_PARAMS_OK else enum_names("osa_params_fault")[fault]


class Controller:
    """One OSA controller (osa.h) for direct use: init / reset / update."""

    def __init__(self, params=None):
        self.params = params if params is not None else params_default()
        self.c = new("osa_controller")
        lib.osa_init(self.c, self.params)
        self.out = new("osa_output")

    def reset(self, pos=(0.0, 0.0, 0.0), yaw: float = 0.0) -> None:
        lib.osa_reset(self.c, [float(v) for v in pos], float(yaw))

    def update(self, pos, vel, euler, euler_rate, target_pos, target_yaw: float,
               dt: float) -> tuple[int, object]:
        m = ffi.new("osa_measurement *", {"pos": _floats(pos, 3), "vel": _floats(vel, 3),
                                          "euler": _floats(euler, 3),
                                          "euler_rate": _floats(euler_rate, 3)})
        sp = ffi.new("osa_setpoint *", {"pos": _floats(target_pos, 3), "yaw": float(target_yaw)})
        status = lib.osa_update(self.c, m, sp, float(dt), self.out)
        return int(status), self.out

    @property
    def e_z0(self) -> float:
        return float(self.c.e_z0)


def set_layout(vehicle, layout: str) -> None:
    """vehicle.rotor = the rotor table of layout ("plus" or "x") at vehicle.arm_length
    (osa_rotor_layout); vehicle an osa_vehicle * or osa_sim_vehicle *."""
    lib.osa_rotor_layout(LAYOUTS[layout], vehicle.arm_length, vehicle.rotor)


def mixer_unit_rows(vehicle) -> np.ndarray:
    """N (4 x 4) of vehicle's rotor table, U = diag(alpha, alpha, alpha, beta) N w (mixer.h)."""
    out = ffi.new("osa_real[4][4]")
    lib.osa_mixer_unit_rows(vehicle.rotor, vehicle.arm_length, out)
    return as_numpy(out) + 0.0  # no -0.0


def sim_mixer_inverse(vehicle, U) -> np.ndarray:
    """w = omega^2 (n, 4) that commands U (n, 4) need from vehicle's rotors, as the plants
    compute it (osa_sim_mixer_inverse_n); may be negative."""
    U = np.ascontiguousarray(np.atleast_2d(np.asarray(U, dtype=np.float64)))
    w = np.empty_like(U)
    lib.osa_sim_mixer_inverse_n(vehicle, U.shape[0], double_ptr(U), double_ptr(w))
    return w


def _floats(values, n: int) -> list[float]:
    values = [float(v) for v in values]
    if len(values) != n:
        raise ValueError(f"expected {n} values, got {len(values)}")
    return values
