"""LQR baseline with integral action on altitude (issue 5).

Model: the hover linearisation of plant "paper" (model.md §1a) at x = y = 0,
z = z0, level, psi = 0, U = U_h = (M g, 0, 0, 0), with the controller's
nominal model (no payload, no wind):

    state  s = (x, y, z, phi, theta, psi, x', y', z', phi', theta', psi', e_zi)
           e_zi = integral of (z - z_ref) dt                     (13 states)
    input  dU = U - U_h                                          (4 inputs)
    x'' = g theta,  y'' = -g phi,  z'' = dU1 / M,
    phi'' = (l/Ix) dU2,  theta'' = (l/Iy) dU3,  psi'' = dU4 / Iz,  e_zi' = z

Design procedure (the one `python -m osampc.baselines.lqr --write` runs):

1. Bryson's rule for the starting weights: Q_ii = 1 / s_i^2 with the largest
   acceptable deviations s = 0.1 m (x, y, z), 0.1 rad (angles), 0.5 m/s or
   rad/s (rates), 0.1 m s (e_zi); R_jj = 1 / u_j^2 with u = (M g, 3, 3, 0.15)
   (the hover thrust and the half-widths of the paper's U box, model.md §2e).
2. The linear model is block-decoupled: (x, theta, x', theta') with dU3,
   (y, phi, y', phi') with dU2, (z, z', e_zi) with dU1, (psi, psi') with dU4.
   Each block's state weights are multiplied by factors c_k = p_k^2 (p_k free,
   so a weight can go to 0) found by least squares (scipy least_squares) so
   that the block's closed-loop characteristic polynomial equals the one of
   OSA's poles (model.md §2a-2c, R -> 0):
     attitude h = 0.1: -(1 +- j)/0.1 = -10 +- 10j   (phi, theta, psi)
     position h = 1:   -(1 +- j)/1   = -1 +- 1j     (x, y: the slow pair of the
                       x-theta chain; its fast pair is the attitude pair)
     altitude h = 0.5 with integral (law 2b): roots of
                       (h^3/6) s^3 + (h^2/2) s^2 + h s + 1: -3.19, -1.40 +- 3.61j
   Only Q/R matters per block (one input each), so R stays at Bryson's value.
3. control.lqr(A, B, Q, R) on the full 13-state model gives K; the test checks
   that eig(A - B K) equals the target poles.

Control law (each tick, with the scenario's reference filters of model.md §2d, as
OSA has): e = s - s_ref with s_ref = filtered position, its rate, yaw
reference, and attitude feed-forward phi_ff, theta_ff from the reference
acceleration (x''_ref = g theta_ff, y''_ref = -g phi_ff, rotated by psi);
the x/y errors are rotated into the yaw frame. U = U_h + M z''_ref e_3 - K e,
clamped to the scenario's U box [U_min, U_max]. Anti-windup as OSA's
(docs/decisions.md): e_zi is not integrated on a tick where U1 sits at a
bound and the error would push it further in. Tilt limit as OSA's ([controller.position]
max_tilt; docs/decisions.md, "A tilt limit for the LQR"): the roll and pitch rows
fly to the tilt des = ff - Kt^-1 o (LqrController._limit_tilt); beyond max_tilt it
is scaled back, and the attitude references are des.

Another vehicle (a scenario whose controller model is not the design's): K is scaled to it
(gains_for), row j by b_j / b'_j and the x, y position and velocity gains by g / g', which
keeps A - B K and so the poles; the design's fits are not run again.

Where it runs: the benchmark ("lqr" of osampc.controllers) runs this law in C, in
the simulator's loop: baselines/src/lqr.c, installed by lqr_c.LqrControl with
this module's gains. LqrController below is the same law in Python, the
readable reference: tests/python/test_lqr_c.py checks that both give the same
trajectory (to 1e-9) on a scenario with noise, wind and a payload drop.
"""

from __future__ import annotations

import argparse
import math
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _native as nat
from ..reference_filters import References


def _gains_path() -> Path:
    """baselines/gains/lqr.toml of the source tree (beside pid.toml and se3.toml), found
    from the package when run from the tree, else from the working directory."""
    here = Path(__file__).resolve().parents[3] / "baselines" / "gains"
    return (here if here.is_dir() else Path.cwd() / "baselines" / "gains") / "lqr.toml"


GAINS_PATH = _gains_path()

STATES = ("x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz",
          "phi_dot", "theta_dot", "psi_dot", "e_zi")
INPUTS = ("dU1", "dU2", "dU3", "dU4")

# Bryson's rule (step 1): largest acceptable deviations.
BRYSON_STATE = (0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.1)
_OSA = nat.params_default()   # the OS4 model, the paper's U box and OSA's horizons (C core)
# OSA's horizons (model.md §3 gains).
H_ATT, H_ALT, H_POS = _OSA.h[nat.lib.OSA_PHI], _OSA.h[nat.lib.OSA_Z], _OSA.h_pos

# OSA_STATUS_* bits of core/include/osampc/osa.h that the law reports (SAT_U1..U4 consecutive).
STATUS_SAT_U1 = nat.lib.OSA_STATUS_SAT_U1
STATUS_INTEGRAL_HELD = nat.lib.OSA_STATUS_INTEGRAL_HELD
STATUS_TILT_LIMITED = nat.lib.OSA_STATUS_TILT_LIMITED

# A fitted weight below SNAP times Bryson's is set to exactly 0.
SNAP = 1e-8

# The decoupled blocks: (state indices, input index).
BLOCKS = {
    "x-theta": ((0, 4, 6, 10), 2),
    "y-phi": ((1, 3, 7, 9), 1),
    "z": ((2, 8, 12), 0),
    "psi": ((5, 11), 3),
}


@dataclass(frozen=True)
class Nominal:
    """The controller's nominal model (model.md §1 table; osa_vehicle_default)."""
    mass: float = _OSA.model.mass
    inertia: tuple[float, float, float] = tuple(_OSA.model.inertia)
    arm_length: float = _OSA.model.arm_length
    gravity: float = _OSA.model.gravity


def nominal(sc) -> Nominal:
    """The scenario's controller model ([model], else [vehicle]) as a Nominal."""
    return Nominal(mass=sc.model_value("mass"), inertia=tuple(sc.model_value("inertia")),
                   arm_length=sc.model_value("arm_length"), gravity=sc.model_value("gravity"))


def linear_model(m: Nominal = Nominal()) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the hover linearisation with the altitude integral (13 x 13, 13 x 4)."""
    A = np.zeros((13, 13))
    B = np.zeros((13, 4))
    for k in range(6):
        A[k, 6 + k] = 1.0
    A[6, 4] = m.gravity           # x'' = g theta
    A[7, 3] = -m.gravity          # y'' = -g phi
    A[12, 2] = 1.0                # e_zi' = z - z_ref
    Ix, Iy, Iz = m.inertia
    B[8, 0] = 1.0 / m.mass
    B[9, 1] = m.arm_length / Ix
    B[10, 2] = m.arm_length / Iy
    B[11, 3] = 1.0 / Iz
    return A, B


def osa_pair(h: float) -> np.ndarray:
    return np.array([-(1 + 1j) / h, -(1 - 1j) / h])


def osa_integral_poles(h: float) -> np.ndarray:
    """Poles of law 2b with r_z -> 0 (model.md §2b)."""
    return np.roots([h ** 3 / 6, h ** 2 / 2, h, 1.0])


def target_poles() -> dict[str, np.ndarray]:
    return {
        "x-theta": np.concatenate([osa_pair(H_POS), osa_pair(H_ATT)]),
        "y-phi": np.concatenate([osa_pair(H_POS), osa_pair(H_ATT)]),
        "z": osa_integral_poles(H_ALT),
        "psi": osa_pair(H_ATT),
    }


def bryson(m: Nominal = Nominal()) -> tuple[np.ndarray, np.ndarray]:
    q = 1.0 / np.square(BRYSON_STATE)
    r = 1.0 / np.square([m.mass * m.gravity, *_OSA.U_max[1:4]])
    return q, r


def _lqr(A, B, Q, R):
    import control  # noqa: PLC0415 (python-control: only needed for the design)
    K, _, _ = control.lqr(A, B, Q, R)
    return np.asarray(K)


def _block_fit(A, B, q0, r0, idx, j, poles):
    from scipy.optimize import least_squares  # noqa: PLC0415
    Ab, Bb = A[np.ix_(idx, idx)], B[np.ix_(idx, [j])]
    target = np.real(np.poly(poles))

    def weights(p):
        return q0[list(idx)] * p ** 2

    def resid(p):
        Qb = np.diag(weights(p) + 1e-300)
        K = _lqr(Ab, Bb, Qb, np.array([[r0[j]]]))
        c = np.real(np.poly(np.linalg.eigvals(Ab - Bb @ K)))
        return (c[1:] - target[1:]) / np.abs(target[1:])

    best = None
    for start in (1.0, 0.3, 3.0, 0.1, 10.0):
        sol = least_squares(resid, np.full(len(idx), start), xtol=1e-15, ftol=1e-15,
                            gtol=1e-15, max_nfev=20000)
        if best is None or sol.cost < best.cost:
            best = sol
        if best.cost < 1e-20:
            break
    return weights(best.x), float(np.max(np.abs(resid(best.x))))


def design(m: Nominal = Nominal()) -> dict:
    """Runs the procedure of the module docstring; returns Q, R, K, poles."""
    A, B = linear_model(m)
    q0, r0 = bryson(m)
    q = np.zeros(13)
    fit = {}
    targets = target_poles()
    for name, (idx, j) in BLOCKS.items():
        qb, err = _block_fit(A, B, q0, r0, idx, j, targets[name])
        # a factor the fit drove to (numerically) zero is zero
        qb = np.where(qb < SNAP * q0[list(idx)], 0.0, qb)
        q[list(idx)] = qb
        fit[name] = err
    # 10 significant digits: the weights as written to the gains file
    q = np.array([float(f"{v:.10g}") for v in q])
    Q, R = np.diag(q), np.diag(r0)
    K = _lqr(A, B, Q, R)
    # the model is block-decoupled, so K is exactly zero off the blocks: drop Riccati round-off
    K = np.where(np.abs(K) < 1e-9 * np.max(np.abs(K)), 0.0, K)
    poles = np.linalg.eigvals(A - B @ K)
    return {"A": A, "B": B, "Q": Q, "R": R, "K": K, "poles": poles,
            "bryson_q": q0, "targets": targets, "fit_error": fit, "model": m}


def _fmt(x: float) -> str:
    return repr(float(f"{x:.10g}"))


def gains_toml(d: dict) -> str:
    """The gains file's text (deterministic: 10 significant digits)."""
    m = d["model"]
    lines = [
        "# LQR gains of src/osampc/baselines/lqr.py, written by",
        "#   python -m osampc.baselines.lqr --write",
        "# Do not edit: tests/python/test_lqr_design.py checks that this file equals the",
        "# procedure's output. Procedure: Bryson's rule, then per decoupled block the state",
        "# weights scaled so that the closed-loop poles equal OSA's (lqr.py docstring).",
        "# u = U - U_hover = -K (s - s_ref); s = " + ", ".join(STATES),
        "",
        "[model]",
        f"mass = {_fmt(m.mass)}",
        f"inertia = [{', '.join(_fmt(v) for v in m.inertia)}]",
        f"arm_length = {_fmt(m.arm_length)}",
        f"gravity = {_fmt(m.gravity)}",
        "",
        "[weights]",
        f"states = [{', '.join(repr(s) for s in STATES)}]".replace("'", '"'),
        f"Q_diag = [{', '.join(_fmt(v) for v in np.diag(d['Q']))}]",
        f"R_diag = [{', '.join(_fmt(v) for v in np.diag(d['R']))}]",
        f"bryson_Q_diag = [{', '.join(_fmt(v) for v in d['bryson_q'])}]",
        "",
        "[gains]",
        "K = [",
    ]
    for row in d["K"]:
        lines.append("  [" + ", ".join(_fmt(v) for v in row) + "],")
    lines.append("]")
    lines.append("")
    lines.append("[poles]")
    poles = sorted(d["poles"], key=lambda p: (round(p.real, 6), round(p.imag, 6)))
    lines.append(f"real = [{', '.join(_fmt(p.real) for p in poles)}]")
    lines.append(f"imag = [{', '.join(_fmt(p.imag) for p in poles)}]")
    lines.append("")
    return "\n".join(lines)


# The C default K (osa_lqr_params_default): the same numbers as the gains file, generated.
C_HEADER = GAINS_PATH.parent.parent / "src" / "lqr_gains.h"


def gains_c_header(d: dict) -> str:
    """baselines/src/lqr_gains.h: K of the gains file as a C initializer."""
    rows = ",\n".join("    { " + ", ".join(f"OSA_R({_fmt(v)})" for v in row) + " }"
                      for row in d["K"])
    return ("/* The default K of the C LQR baseline, GENERATED by\n"
            " * `python -m osampc.baselines.lqr --write` (the K of baselines/gains/lqr.toml;\n"
            " * do not edit: tests/python/test_lqr_design.py checks it equals the procedure). */\n"
            "/* clang-format off */\n"
            "#ifndef OSAMPC_LQR_GAINS_H\n#define OSAMPC_LQR_GAINS_H\n\n"
            '#include "osampc/real.h"\n\n'
            f"#define BL_LQR_K {{ \\\n{rows.replace(chr(10), ' ' + chr(92) + chr(10))} \\\n}}\n\n#endif\n/* clang-format on */\n")


def library_gains() -> dict:
    """The K the C library was built with (osa_lqr_params_default: baselines/src/lqr_gains.h,
    generated from the gains file, which tests/python/test_lqr_design.py keeps equal to the
    procedure) and the model it was designed for, shaped like the gains file's tables."""
    p = nat.ffi.new("osa_lqr_params *")
    nat.lib.osa_lqr_params_default(p)
    m = p.model
    return {"model": {"mass": float(m.mass), "inertia": [float(v) for v in m.inertia],
                      "arm_length": float(m.arm_length), "gravity": float(m.gravity)},
            "gains": {"K": [[float(p.K[i][j]) for j in range(nat.lib.OSA_LQR_NX)]
                            for i in range(nat.lib.OSA_LQR_NU)]}}


def _input_gains(m: Nominal) -> np.ndarray:
    """b_j of the linear model: dU_j enters its block as b_j dU_j (1/M, l/Ix, l/Iy, 1/Iz)."""
    _, B = linear_model(m)
    return B[(8, 9, 10, 11), (0, 1, 2, 3)]


def gains_for(gains: dict, m: Nominal) -> np.ndarray:
    """K of the gains (designed for their [model]) for the controller model m, with the same
    closed loop A - B K. Each block has one input, entering as b_j dU_j, and x'' = g theta,
    y'' = -g phi couple x, y to the angles: row j times b_j / b'_j, and in the x-theta and
    y-phi rows the position and velocity columns also times g / g', leave every block's
    characteristic polynomial, so its poles, as designed. The OS4's own K comes back bit for
    bit (every factor is exactly 1)."""
    d = gains["model"]
    design = Nominal(mass=d["mass"], inertia=tuple(d["inertia"]), arm_length=d["arm_length"],
                     gravity=d["gravity"])
    K = np.array(gains["K"], dtype=np.float64) * (_input_gains(design) / _input_gains(m))[:, None]
    g = design.gravity / m.gravity
    for row, cols in ((2, (0, 6)), (1, (1, 7))):  # dU3: x, x'; dU2: y, y' (STATES)
        K[row, list(cols)] *= g
    return K


def load_gains(path: Path | None = None) -> dict:
    """The gains file; where there is none (an installed package run outside the source
    tree), the C library's K (library_gains): the same numbers, without the design's
    pole-placement fits (seconds) or python-control (a test dependency)."""
    path = GAINS_PATH if path is None else path
    if path.exists():
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    else:
        data = library_gains()
    data["K"] = np.array(data["gains"]["K"], dtype=np.float64)
    return data


class LqrController:
    """The LQR law of the module docstring in Python, for the Python-controller
    interface of osampc.controllers (run through controllers.python_callback). The reference
    for the C implementation (baselines/src/lqr.c, lqr_c.LqrControl), which is what
    the benchmark runs; status bits as the C one's."""

    name = "lqr"

    def __init__(self, gains: dict | None = None):
        self.gains = gains if gains is not None else load_gains()

    def reset(self, sc) -> None:
        self.sc = sc
        self.K = gains_for(self.gains, nominal(sc))
        self.M = sc.model_value("mass")
        self.g = sc.model_value("gravity")
        self.U_min = np.array(sc.controller.U_min)
        self.U_max = np.array(sc.controller.U_max)
        self.refs = References(sc)
        self.e_zi = 0.0
        self.anti_windup = sc.controller.altitude.anti_windup
        self.limit = sc.controller.altitude.integral_limit
        self.max_tilt = sc.controller.position.max_tilt

    def update(self, t, m, sp, dt):
        p, v, a = self.refs.read(sp)
        psi = m[8]
        c, s = math.cos(psi), math.sin(psi)
        # attitude feed-forward from the reference acceleration (x'' = g theta, y'' = -g phi)
        ax_b = c * a[0] + s * a[1]
        ay_b = -s * a[0] + c * a[1]
        theta_ff, phi_ff = ax_b / self.g, -ay_b / self.g
        ex, ey = m[0] - p[0], m[1] - p[1]
        evx, evy = m[3] - v[0], m[4] - v[1]
        e = np.array([
            c * ex + s * ey, -s * ex + c * ey, m[2] - p[2],
            m[6] - phi_ff, m[7] - theta_ff, _wrap(m[8] - p[3]),
            c * evx + s * evy, -s * evx + c * evy, m[5] - v[2],
            m[9], m[10], m[11] - v[3],
            self.e_zi,
        ])
        tilt, e_lat, limited = self._limit_tilt(e, (phi_ff, theta_ff))
        U_free = np.array([self.M * self.g + self.M * a[2], 0.0, 0.0, 0.0]) - self.K @ e
        U_free[1:3] = -self.K[1:3] @ e_lat
        U = np.clip(U_free, self.U_min, self.U_max)
        ez = e[2]
        held = False
        if self.anti_windup and U[0] != U_free[0]:
            # the integral pushes U1 by -K[0,12] e_zi: hold it when it would push further out
            push = -self.K[0, 12] * ez
            held = (U_free[0] > U[0] and push > 0) or (U_free[0] < U[0] and push < 0)
        if not held:
            self.e_zi = float(np.clip(self.e_zi + ez * dt, -self.limit, self.limit))
        self.refs.step(sp, dt)
        ref = (p[0], p[1], p[2], tilt[0], tilt[1], p[3])
        # OSA_STATUS_* bits: SAT_U1 << k at a bound, TILT_LIMITED, INTEGRAL_HELD
        status = (STATUS_INTEGRAL_HELD if held else 0) | (STATUS_TILT_LIMITED if limited else 0)
        for k in range(4):
            if ((U[k] >= self.U_max[k] and U_free[k] >= self.U_max[k])
                    or (U[k] <= self.U_min[k] and U_free[k] <= self.U_min[k])):
                status |= STATUS_SAT_U1 << k
        return U, ref, {"U_free": U_free, "e_z0": self.e_zi, "status": status}


    def _limit_tilt(self, e, ff):
        """The roll and pitch rows read -Kt (att - ff) - o - rest = -Kt (att - des) - rest,
        des = ff - Kt^-1 o (Kt their attitude block, o their x, y, x', y' terms): the tilt
        they fly to. Beyond max_tilt des is scaled back to it and those rows fly to it.
        Returns (des limited, the rows' error, whether it bound)."""
        K = self.K
        Kt = K[1:3, 3:5]
        if not np.linalg.det(Kt) > 0.0:
            return np.array(ff), e, False
        outer = [0, 1, 6, 7]
        o = K[1:3, outer] @ e[outer]
        des = np.array(ff) - np.linalg.solve(Kt, o)
        norm = math.hypot(des[0], des[1])
        if not norm > self.max_tilt:
            return des, e, False
        des = des / norm * self.max_tilt
        e_lat = e.copy()
        e_lat[outer] = 0.0
        e_lat[3:5] = e[3:5] + np.array(ff) - des
        return des, e_lat, True


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m osampc.baselines.lqr",
                                 description="LQR design of the benchmark (issue 5)")
    ap.add_argument("--write", action="store_true",
                    help=f"write the gains to {GAINS_PATH}")
    ap.add_argument("--out", type=Path, default=GAINS_PATH, help="gains file to write")
    args = ap.parse_args(argv)
    d = design()
    text = gains_toml(d)
    for name, err in d["fit_error"].items():
        print(f"block {name}: target poles {np.round(d['targets'][name], 4)}, "
              f"max relative coefficient error {err:.2e}")
    print("closed-loop poles:", np.round(np.sort_complex(d["poles"]), 4))
    if args.write:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text, encoding="utf-8")
        print(f"wrote {args.out}")
        C_HEADER.write_text(gains_c_header(d), encoding="utf-8")
        print(f"wrote {C_HEADER}")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
