"""Tuning of the C baselines (PID, SE(3)) to OSA's bandwidths (issue 5).

The procedure, as code: the one source of the baselines' gains. Its output is
written twice, as a record and as the C defaults: the gains files
baselines/gains/pid.toml and baselines/gains/se3.toml, and the header
baselines/src/tuned_gains.h that osa_pid_params_default / osa_se3_params_default
read; tests/python/test_baselines_tuning.py checks that all three equal what this
module computes (so the C defaults are these numbers bit for bit):

1. OSA's closed loop per channel, with R = 0, is e'' = -(2/h^2) e - (2/h) e'
   (model.md §2a): poles -(1 +- j)/h, i.e. omega_n = sqrt(2)/h, zeta = 1/sqrt(2).
   OSA's horizons (model.md §3): attitude h = 0.1 s (omega_n = 14.1 rad/s),
   altitude h = 0.5 s (2.83 rad/s), position h = 1 s (1.41 rad/s).
2. Every baseline loop is written in the acceleration domain about hover
   (the vehicle's M, I, l enter only in the law, U2 = Ix a_phi / l, ...), so
   each channel linearises to a double integrator e'' = a with
     PD:  a = -kp e - kd e'               -> s^2 + kd s + kp
     PID: a = -kp e - kd e' - ki int e    -> s^3 + kd s^2 + kp s + ki
3. PD: place both poles on OSA's:  kp = omega_n^2 = 2/h^2, kd = 2 zeta omega_n = 2/h.
   PID: OSA's pair plus a real integrator pole at -c omega_n, c = 0.25
   (INTEGRATOR_FRACTION): (s^2 + 2 zeta omega_n s + omega_n^2)(s + c omega_n), so
     kd = (2 zeta + c) omega_n, kp = (1 + 2 zeta c) omega_n^2, ki = c omega_n^3.
4. PID (Bouabdallah cascade): position PD (as OSA's position law, which has
   no integral), altitude PID, attitude PID (phi, theta, psi).
   Integrator clamps (last resort behind conditional integration): altitude
   |int e_z| <= g / ki_z (the integral can supply 1 g), attitude
   |int e| <= (l U2_max / Ix) / ki_att (it can supply the full roll torque),
   position 1 m s (unused: ki = 0).
5. SE(3) (Lee et al. 2010), linearised about hover: e_R = (d phi, d theta,
   d psi), e_W = rates, so k_R, k_W per body axis are the attitude PD pair;
   the position error obeys e'' = -k_x e - k_v e' per world axis, so
   (k_x, k_v) are the position PD pair on x, y and the altitude PD pair on z.
   [se3] is the published law (k_i = 0). [se3_integral] adds the altitude
   integral with the PID placement (k_x,z, k_v,z, k_i,z of step 3): not in the
   2010 paper, offered because the benchmark's payload is unknown to every
   controller. In Lee's units: k_x,Lee = M k_x [N/m], k_R,Lee = J k_R [N m/rad]
   (written alongside for reference).

Run `python -m osampc.baselines.tuning --write` to regenerate the files,
`--check` to compare. OSA's horizons, the vehicle and the U box are read from the C
core's defaults (osa_params_default) through the binding.
"""

from __future__ import annotations

import argparse
import math
import sys
import tomllib
from pathlib import Path

from .. import _native as nat

# OSA's horizons (model.md §3), the vehicle (model.md §1 table, OS4) and the paper's U box:
# the C core's defaults.
_OSA = nat.params_default()
H_ATTITUDE = _OSA.h[nat.lib.OSA_PHI]
H_ALTITUDE = _OSA.h[nat.lib.OSA_Z]
H_POSITION = _OSA.h_pos
INTEGRATOR_FRACTION = 0.25
ZETA = 1.0 / math.sqrt(2.0)

OS4 = {"mass": _OSA.model.mass, "inertia": tuple(_OSA.model.inertia),
       "arm_length": _OSA.model.arm_length, "gravity": _OSA.model.gravity}
U_MAX_PAPER = tuple(_OSA.U_max)

def _gains_dir() -> Path:
    """baselines/gains of the source tree: beside the package when run from the
    tree (PYTHONPATH=src), else under the current directory (the repo root)."""
    here = Path(__file__).resolve().parents[3] / "baselines" / "gains"
    return here if here.is_dir() else Path.cwd() / "baselines" / "gains"


GAINS_DIR = _gains_dir()


def omega_n(h: float) -> float:
    """Natural frequency of OSA's poles -(1 +- j)/h."""
    return math.sqrt(2.0) / h


def place_pd(h: float) -> tuple[float, float]:
    """(kp, kd) of s^2 + kd s + kp with roots -(1 +- j)/h."""
    w = omega_n(h)
    return w * w, 2.0 * ZETA * w


def place_pid(h: float, c: float = INTEGRATOR_FRACTION) -> tuple[float, float, float]:
    """(kp, kd, ki) of s^3 + kd s^2 + kp s + ki with roots -(1 +- j)/h and -c omega_n."""
    w = omega_n(h)
    return (1.0 + 2.0 * ZETA * c) * w * w, (2.0 * ZETA + c) * w, c * w ** 3


def design_poles(h: float, c: float | None = None) -> list[complex]:
    """The poles a channel was placed on (PD: 2, PID: 3)."""
    poles = [complex(-1.0, 1.0) / h, complex(-1.0, -1.0) / h]
    if c is not None:
        poles.append(complex(-c * omega_n(h), 0.0))
    return poles


def pid_gains(h_att: float = H_ATTITUDE, h_alt: float = H_ALTITUDE, h_pos: float = H_POSITION,
              c: float = INTEGRATOR_FRACTION, vehicle: dict = OS4,
              U_max: tuple = U_MAX_PAPER) -> dict:
    kp_p, kd_p = place_pd(h_pos)
    kp_z, kd_z, ki_z = place_pid(h_alt, c)
    kp_a, kd_a, ki_a = place_pid(h_att, c)
    return {
        "procedure": {
            "h_attitude": h_att, "h_altitude": h_alt, "h_position": h_pos,
            "integrator_fraction": c, "zeta": ZETA,
            "omega_n_attitude": omega_n(h_att), "omega_n_altitude": omega_n(h_alt),
            "omega_n_position": omega_n(h_pos),
        },
        "position": {"kp": [kp_p, kp_p], "kd": [kd_p, kd_p], "ki": [0.0, 0.0], "i_limit": 1.0},
        "altitude": {"kp": kp_z, "kd": kd_z, "ki": ki_z, "i_limit": vehicle["gravity"] / ki_z},
        "attitude": {"kp": [kp_a] * 3, "kd": [kd_a] * 3, "ki": [ki_a] * 3,
                     "i_limit": vehicle["arm_length"] * U_max[1] / vehicle["inertia"][0] / ki_a},
    }


def se3_gains(h_att: float = H_ATTITUDE, h_alt: float = H_ALTITUDE, h_pos: float = H_POSITION,
              c: float = INTEGRATOR_FRACTION, vehicle: dict = OS4) -> dict:
    kx_p, kv_p = place_pd(h_pos)
    kx_z, kv_z = place_pd(h_alt)
    kR, kW = place_pd(h_att)
    kx_zi, kv_zi, ki_zi = place_pid(h_alt, c)
    M, J = vehicle["mass"], vehicle["inertia"]

    def law(kx, kv, ki):
        return {"kx": kx, "kv": kv, "ki": ki, "i_limit": 1.0, "kR": [kR] * 3, "kW": [kW] * 3,
                "lee_kx_N_per_m": [M * k for k in kx], "lee_kv_Ns_per_m": [M * k for k in kv],
                "lee_kR_Nm_per_rad": [J[i] * kR for i in range(3)],
                "lee_kW_Nms_per_rad": [J[i] * kW for i in range(3)]}

    return {
        "procedure": {"h_attitude": h_att, "h_altitude": h_alt, "h_position": h_pos,
                      "integrator_fraction": c, "zeta": ZETA},
        "se3": law([kx_p, kx_p, kx_z], [kv_p, kv_p, kv_z], [0.0, 0.0, 0.0]),
        "se3_integral": {**law([kx_p, kx_p, kx_zi], [kv_p, kv_p, kv_zi], [0.0, 0.0, ki_zi]),
                         "i_limit": vehicle["gravity"] / ki_zi},
    }


# --- files -----------------------------------------------------------------------

def _value(v) -> str:
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(float(v))


def to_toml(gains: dict, title: str) -> str:
    lines = [f"# {title}",
             "# GENERATED by `python -m osampc.baselines.tuning --write` from the procedure in",
             "# src/osampc/baselines/tuning.py (do not edit; tests check the file equals it).",
             "# Acceleration-domain gains: kp [1/s^2], kd [1/s], ki [1/s^3]; limits [m s] or [rad s].",
             ""]
    for table, body in gains.items():
        lines.append(f"[{table}]")
        for k, v in body.items():
            lines.append(f"{k} = {_value(v)}")
        lines.append("")
    return "\n".join(lines)


FILES = {
    "pid.toml": (pid_gains, "Cascaded PID (Bouabdallah) tuned to OSA's bandwidths"),
    "se3.toml": (se3_gains, "Geometric SE(3) controller (Lee et al. 2010) tuned to OSA's bandwidths"),
}
# The C defaults: the gains the C controllers run with (baselines/src/pid.c, se3.c).
C_HEADER = GAINS_DIR.parent / "src" / "tuned_gains.h"
C_TABLES = {"PID": (pid_gains, ("position", "altitude", "attitude")), "SE3": (se3_gains, ("se3",))}


def _c_value(v) -> str:
    if isinstance(v, (list, tuple)):
        return "{ " + ", ".join(_c_value(x) for x in v) + " }"
    return f"OSA_R({float(v)!r})"


def to_c_header() -> str:
    """baselines/src/tuned_gains.h: every gain of C_TABLES as a #define (arrays as initializers)."""
    lines = ["/* The default gains of the C baselines, GENERATED by",
             " * `python -m osampc.baselines.tuning --write` from the procedure in",
             " * src/osampc/baselines/tuning.py (do not edit; tests check it equals the procedure). */",
             "/* clang-format off */",
             "#ifndef OSAMPC_TUNED_GAINS_H", "#define OSAMPC_TUNED_GAINS_H", "",
             '#include "osampc/real.h"', ""]
    for prefix, (fn, tables) in C_TABLES.items():
        gains = fn()
        for table in tables:
            for key, v in gains[table].items():
                if not key.startswith("lee_"):
                    lines.append(f"#define BL_{prefix}_{table.upper()}_{key.upper()} {_c_value(v)}")
        lines.append("")
    lines.append("#endif")
    lines.append("/* clang-format on */")
    return "\n".join(lines) + "\n"


def expected_files() -> dict[str, str]:
    """File name (in GAINS_DIR, or the C header's path) -> the text the procedure gives."""
    files = {name: to_toml(fn(), title) for name, (fn, title) in FILES.items()}
    files[str(C_HEADER)] = to_c_header()
    return files


def load_gains(name: str, directory: Path = GAINS_DIR) -> dict:
    return tomllib.loads((directory / name).read_text(encoding="utf-8"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m osampc.baselines.tuning", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", action="store_true", help="write baselines/gains/*.toml")
    ap.add_argument("--check", action="store_true", help="exit 1 if the files differ")
    ap.add_argument("--dir", type=Path, default=GAINS_DIR)
    args = ap.parse_args(argv)
    bad = 0
    for name, text in expected_files().items():
        path = args.dir / name
        if args.write:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
            print(f"wrote {path}")
        elif args.check:
            same = path.exists() and path.read_text(encoding="utf-8") == text
            print(f"{path}: {'ok' if same else 'DIFFERS'}")
            bad |= not same
        else:
            print(f"--- {name}\n{text}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
