"""Weights from poles: `osampc tune SCENARIO [--poles CHANNEL=p1,p2,...] [--flight]
[--header FILE]` (model.md §2i). --flight gives osa-flight's weights (flight.flight_tuning);
--header writes the parameters as a C header for firmware (c_export).

OSA's unconstrained step is linear in the error, so each channel's closed loop about hover is
a linear ODE whose characteristic polynomial follows from the weights (model.md §2a-2c, §2i):

  yaw (2 poles)    s² + (2k/h) s + 2k/h²,               k = q b²/(q b² + r), b = h² G/2
  xy  (4 poles)    x'' = g θ, θ'' = -α(θ - θ_ref) - β θ', θ_ref = -(κ/g)(e_x + h_p e_x'):
                   s⁴ + β s³ + α s² + α κ h_p s + α κ,  α = 2k_a/h_a², β = 2k_a/h_a,
                   κ = 2 k_p / h_p²  (the same for y–φ; roll and pitch get the same weights)
  z   (3 poles)    law 2b with the 2 x 2 block of Qbar over (e_z0, e_z) and its cross term:
                   z'' = -(G/ρ) w' [[1, h, h²/2], [0, 1, h]] (e_z0, e_z, e_z'),  w = Q b,
                   ρ = b'Q b + r, b = G (h³/6, h²/2):  s³ + k₂ s² + k₁ s + k₀.

Inverting these gives h and k (hence q for the scenario's r) in closed form for yaw and xy;
k < 1 is what r > 0 allows, so a target at k = 1 (the R = 0 limit, where the LQR pattern
of the baselines lies) is placed at k = K_MAX. For z, with v = w/ρ, the coefficients are
k₀ = G v₀, k₁ = G (h v₀ + v₁), k₂ = G (h²/2 v₀ + h v₁): h must solve h²k₀/2 - h k₁ + k₂ = 0,
and r > 0, Q ≥ 0 need 0 < b'v < 1. Targets outside that set (the LQR's Butterworth triple is
one: b'v = 4/3) get the nearest reachable polynomial (least squares on the relative
coefficients), and `tune` says so. The achieved poles are recomputed from the weights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .linearise import relative_difference
from .scenario import Scenario, load_scenario

CHANNELS = {"z": 3, "xy": 4, "yaw": 2}
K_MAX = 1.0 - 1e-4          # the largest k = q b²/(q b² + r) placed: r > 0 needs k < 1
THETA_MAX = 1.0 - 1e-4      # the same bound for the altitude's b'v


@dataclass
class ChannelDesign:
    name: str
    target: np.ndarray
    achieved: np.ndarray
    weights: dict
    exact: bool                 # the target is reachable (to K_MAX)
    note: str = ""


@dataclass
class Tuning:
    scenario: str
    channels: dict[str, ChannelDesign] = field(default_factory=dict)

    def apply(self, p) -> None:
        """Writes the weights into an osa_params (C struct), in place."""
        z, xy, yaw = (self.channels[k].weights for k in ("z", "xy", "yaw"))
        p.h[0] = z["h"]
        Q = z["Qbar_z"]
        p.Qbar[0][0], p.Qbar[0][1], p.Qbar[1][0], p.Qbar[1][1] = Q[0][0], Q[0][1], Q[1][0], Q[1][1]
        p.R[0][0] = z["r"]
        p.integral = 1
        for i in (1, 2):   # roll and pitch: the xy chains
            p.h[i] = xy["h_att"]
            p.Qbar[1 + i][1 + i] = xy["q_att"][i - 1]
        p.h_pos = xy["h_pos"]
        for i in range(2):
            p.Q_pos[i][i] = xy["q_pos"][i]
        p.h[3] = yaw["h"]
        p.Qbar[4][4] = yaw["q"]


def _monic(poles) -> np.ndarray:
    c = np.real(np.poly(np.asarray(poles, dtype=complex)))
    return c / c[0]


def _check_stable(name: str, poles) -> None:
    p = np.asarray(poles, dtype=complex)
    if len(p) != CHANNELS[name]:
        raise InputError(f"--poles {name}: {CHANNELS[name]} poles needed (got {len(p)})")
    if np.any(p.real >= 0):
        raise InputError(f"--poles {name}: every pole needs a negative real part (got "
                         f"{', '.join(_fmt(z) for z in p)})")
    for z in p:
        if abs(z.imag) > 0 and not np.any(np.isclose(p, np.conj(z))):
            raise InputError(f"--poles {name}: {_fmt(z)} needs its conjugate")


def q_for(k: float, r: float, b: float) -> float:
    """q with q b²/(q b² + r) = k."""
    return k * r / (b * b * (1.0 - k))


def k_of(q: float, r: float, b: float) -> float:
    return q * b * b / (q * b * b + r)


def _second_order(a1: float, a0: float) -> tuple[float, float]:
    """(h, k) of s² + (2k/h) s + 2k/h² = s² + a1 s + a0."""
    h = a1 / a0
    return h, a0 * h * h / 2.0


def yaw_poles(h: float, k: float) -> np.ndarray:
    return np.roots([1.0, 2.0 * k / h, 2.0 * k / h**2])


def cascade_poles(h_a: float, k_a: float, h_p: float, k_p: float) -> np.ndarray:
    alpha, beta, kappa = 2.0 * k_a / h_a**2, 2.0 * k_a / h_a, 2.0 * k_p / h_p**2
    return np.roots([1.0, beta, alpha, alpha * kappa * h_p, alpha * kappa])


def altitude_coefficients(h: float, G: float, Q: np.ndarray, r: float) -> np.ndarray:
    """(k₂, k₁, k₀) of law 2b's closed loop with Qbar block Q over (e_z0, e_z)."""
    b = G * np.array([h**3 / 6.0, h**2 / 2.0])
    v = Q @ b / (b @ Q @ b + r)
    Mc = np.array([[1.0, h, h * h / 2.0], [0.0, 1.0, h]])
    k0, k1, k2 = G * (v @ Mc)
    return np.array([k2, k1, k0])


def altitude_poles(h: float, G: float, Q: np.ndarray, r: float) -> np.ndarray:
    return np.roots([1.0, *altitude_coefficients(h, G, Q, r)])


def _altitude_from_hv(h: float, v: np.ndarray, G: float, r: float):
    """(Q, theta) with Q b / (b'Q b + r) = v: the rank-one Q = rho v v'/theta, rho = r/(1-theta)."""
    b = G * np.array([h**3 / 6.0, h**2 / 2.0])
    theta = float(b @ v)
    rho = r / (1.0 - theta)
    return rho * np.outer(v, v) / theta, theta


def _altitude_design(target: np.ndarray, G: float, r: float):
    """(h, Q, exact) for the monic cubic target = (1, k₂, k₁, k₀)."""
    _, k2, k1, k0 = target
    disc = k1 * k1 - 2.0 * k0 * k2
    if disc >= 0:
        for h in sorted(((k1 + s * math.sqrt(disc)) / k0 for s in (1.0, -1.0)), reverse=True):
            if h <= 0:
                continue
            v = np.array([k0 / G, (k1 - h * k0) / G])
            b = G * np.array([h**3 / 6.0, h**2 / 2.0])
            if 0.0 < b @ v <= THETA_MAX:
                Q, _ = _altitude_from_hv(h, v, G, r)
                return h, Q, True
    # nearest reachable: h > 0, theta in (0, THETA_MAX), v = theta b/|b|² + s b_perp
    from scipy.optimize import least_squares  # noqa: PLC0415

    def unpack(x):
        h = math.exp(x[0])
        theta = THETA_MAX / (1.0 + math.exp(-x[1]))
        b = G * np.array([h**3 / 6.0, h**2 / 2.0])
        perp = np.array([-b[1], b[0]]) / (b @ b)
        return h, theta * b / (b @ b) + x[2] * perp

    def resid(x):
        h, v = unpack(x)
        Q, _ = _altitude_from_hv(h, v, G, r)
        return (altitude_coefficients(h, G, Q, r) - target[1:]) / np.abs(target[1:])

    best = None
    h0 = k1 / k0
    for start in ((math.log(h0), 2.0, 0.0), (math.log(h0), 6.0, 0.0), (math.log(2 * h0), 4.0, 0.0)):
        sol = least_squares(resid, np.array(start), xtol=1e-14, ftol=1e-14, gtol=1e-14,
                            max_nfev=5000)
        if best is None or sol.cost < best.cost:
            best = sol
    h, v = unpack(best.x)
    Q, _ = _altitude_from_hv(h, v, G, r)
    return h, Q, False


def lqr_pattern() -> dict[str, np.ndarray]:
    """The closed-loop poles of the LQR baseline (baselines/gains/lqr.toml), per channel."""
    from .baselines.lqr import BLOCKS, linear_model, load_gains  # noqa: PLC0415
    K = load_gains()["K"]
    A, B = linear_model()
    out = {}
    for block, name in (("z", "z"), ("x-theta", "xy"), ("psi", "yaw")):
        idx, _ = BLOCKS[block]
        idx = list(idx)
        out[name] = np.linalg.eigvals(A[np.ix_(idx, idx)] - B[idx, :] @ K[:, idx])
    return out


def tune(sc: Scenario, poles: dict[str, np.ndarray] | None = None, name: str = "") -> Tuning:
    """OSA's weights placing each channel's poles (poles: channel -> poles; missing channels
    take the LQR pattern)."""
    targets = lqr_pattern()
    for ch, p in (poles or {}).items():
        if ch not in CHANNELS:
            raise InputError(f"--poles: unknown channel {ch!r} (channels: {', '.join(CHANNELS)})")
        _check_stable(ch, p)
        targets[ch] = np.asarray(p, dtype=complex)
    M, g = sc.model_value("mass"), sc.model_value("gravity")
    I, l = sc.model_value("inertia"), sc.model_value("arm_length")
    ctl = sc.controller
    out = Tuning(name or sc.name or "scenario")

    # yaw
    h, k = _second_order(*_monic(targets["yaw"])[1:])
    kk = min(k, K_MAX)
    q = q_for(kk, ctl.attitude.R[2], h * h / 2.0 / I[2])
    out.channels["yaw"] = ChannelDesign(
        "yaw", targets["yaw"], yaw_poles(h, k_of(q, ctl.attitude.R[2], h * h / 2.0 / I[2])),
        {"h": h, "q": q, "r": ctl.attitude.R[2]}, k < 1.0 + 1e-9,
        "" if k < 1.0 + 1e-9 else f"k = {k:.4g} > 1 asked: damping above 1/√2 is not reachable")

    # xy cascade: s⁴ + c3 s³ + c2 s² + c1 s + c0
    _, c3, c2, c1, c0 = _monic(targets["xy"])
    h_a, k_a = c3 / c2, c3 * c3 / (2.0 * c2)
    kappa = c0 / c2
    h_p = c1 / c0
    k_p = kappa * h_p * h_p / 2.0
    ok = k_a < 1.0 + 1e-9 and k_p < 1.0 + 1e-9 and min(h_a, h_p, kappa) > 0
    if min(h_a, h_p, kappa) <= 0:
        raise InputError("--poles xy: these poles need a negative horizon or gain; no OSA "
                         "cascade has them")
    ka, kp = min(k_a, K_MAX), min(k_p, K_MAX)
    q_att = [q_for(ka, ctl.attitude.R[i], h_a * h_a / 2.0 * l / I[i]) for i in (0, 1)]
    b_p = h_p * h_p / 2.0 * g
    q_pos = [q_for(kp, ctl.position.R[i], b_p) for i in (0, 1)]
    k_att = k_of(q_att[1], ctl.attitude.R[1], h_a * h_a / 2.0 * l / I[1])
    k_pos = k_of(q_pos[0], ctl.position.R[0], b_p)
    out.channels["xy"] = ChannelDesign(
        "xy", targets["xy"], cascade_poles(h_a, k_att, h_p, k_pos),
        {"h_att": h_a, "q_att": q_att, "r_att": list(ctl.attitude.R[:2]), "h_pos": h_p,
         "q_pos": q_pos, "r_pos": list(ctl.position.R)}, ok,
        "" if ok else f"k_att = {k_a:.4g}, k_pos = {k_p:.4g}: k > 1 is not reachable")

    # altitude, law 2b
    G = 1.0 / M
    h, Q, exact = _altitude_design(_monic(targets["z"]), G, ctl.altitude.r)
    out.channels["z"] = ChannelDesign(
        "z", targets["z"], altitude_poles(h, G, Q, ctl.altitude.r),
        {"h": h, "Qbar_z": Q.tolist(), "r": ctl.altitude.r}, exact,
        "" if exact else "not reachable by law 2b (model.md §2i): nearest reachable placed")
    return out


def _fmt(z: complex) -> str:
    z = complex(z)
    if abs(z.imag) < 1e-9 * max(1.0, abs(z.real)):
        return f"{z.real:.4g}"
    return f"{z.real:.4g}{z.imag:+.4g}j"


def parse_poles(items: list[str] | None) -> dict[str, np.ndarray]:
    """--poles CHANNEL=p1,p2,... (complex as -1.7+3j), repeatable."""
    out = {}
    for item in items or []:
        ch, sep, rest = item.partition("=")
        if not sep:
            raise InputError(f"--poles {item!r}: write CHANNEL=p1,p2,... (channels: "
                             f"{', '.join(CHANNELS)})")
        try:
            out[ch.strip()] = np.array([complex(t.strip().replace("i", "j"))
                                        for t in rest.split(",")])
        except ValueError:
            raise InputError(f"--poles {item!r}: not a list of numbers like -1.76+3.04j") \
                from None
    return out


def _header(args, sc: Scenario, t: Tuning) -> str:
    """The C header of --header: osa-flight's parameters and its estimator's with --flight,
    else the scenario's osa_params with t's weights."""
    import hashlib  # noqa: PLC0415
    from pathlib import Path  # noqa: PLC0415

    from . import __version__  # noqa: PLC0415
    from .c_export import Struct, guard_of, header  # noqa: PLC0415
    from .params import osa_params  # noqa: PLC0415
    usage: tuple[str, ...] = ()
    if args.flight:
        from .flight import flight_structs  # noqa: PLC0415
        structs, usage = flight_structs(sc)
    else:
        p = osa_params(sc)
        t.apply(p)
        structs = [Struct("osa_params", "osampc_tuned_params", "osa_params_default", p,
                          "the scenario's osa_params with the weights of `osampc tune`")]
    source = Path(args.scenario)
    command = " ".join(["osampc tune", str(source), *(f"--poles {p}" for p in args.poles or []),
                        *(["--flight"] if args.flight else []),
                        "--header", Path(args.header).name])
    digest = hashlib.sha256(source.read_bytes()).hexdigest()
    return header(structs, guard_of(Path(args.header).name),
                  [command, f"osampc {__version__}; {source.name} sha256 {digest[:16]}"], usage)


def cmd_tune(args, console) -> int:
    from rich.table import Table  # noqa: PLC0415
    sc = load_scenario(args.scenario)
    if args.flight and args.poles:
        raise InputError("--flight: osa-flight's poles are the LQR baseline's (flight.py, "
                         "flight_tuning); give --poles without --flight for others")
    if args.flight:
        from .flight import flight_tuning  # noqa: PLC0415
        t = flight_tuning(sc)
    else:
        t = tune(sc, parse_poles(args.poles), sc.name)
    if args.header:
        from .outputs import write_atomic  # noqa: PLC0415
        text = _header(args, sc, t)     # before any output: a failure writes nothing
    table = Table(title=f"OSA weights from poles: {t.scenario}"
                        + (" (osa-flight)" if args.flight else ""))
    for col in ("channel", "target poles", "achieved poles (model.md §2i)", "rel. error", "note"):
        table.add_column(col)
    for ch in t.channels.values():
        table.add_row(ch.name, ", ".join(_fmt(z) for z in np.sort_complex(ch.target)),
                      ", ".join(_fmt(z) for z in np.sort_complex(ch.achieved)),
                      f"{relative_difference(ch.achieved, ch.target):.2%}", ch.note)
    console.print(table)
    z, xy, yaw = (t.channels[k].weights for k in ("z", "xy", "yaw"))
    Q = z["Qbar_z"]
    console.print("osa_params (C core):", highlight=False)
    console.print(f"  h = [{z['h']:.6g}, {xy['h_att']:.6g}, {xy['h_att']:.6g}, {yaw['h']:.6g}]   "
                  f"h_pos = {xy['h_pos']:.6g}", highlight=False)
    console.print(f"  Qbar[0][0] = {Q[0][0]:.6g}, Qbar[0][1] = Qbar[1][0] = {Q[0][1]:.6g}, "
                  f"Qbar[1][1] = {Q[1][1]:.6g}   (e_z0, e_z)", highlight=False)
    console.print(f"  Qbar[2][2], Qbar[3][3], Qbar[4][4] = {xy['q_att'][0]:.6g}, "
                  f"{xy['q_att'][1]:.6g}, {yaw['q']:.6g}   (phi, theta, psi)", highlight=False)
    console.print(f"  Q_pos = diag({xy['q_pos'][0]:.6g}, {xy['q_pos'][1]:.6g})   "
                  f"R = diag({z['r']:.6g}, {xy['r_att'][0]:.6g}, {xy['r_att'][1]:.6g}, "
                  f"{yaw['r']:.6g}), R_pos = diag({xy['r_pos'][0]:.6g}, {xy['r_pos'][1]:.6g}) "
                  "(the scenario's)", highlight=False)
    if args.header:
        write_atomic(args.header, text.encode())
        console.print(f"C header: {args.header}", highlight=False)
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("tune", help="OSA weights (Qbar, R, h) that place each channel's poles")
    p.add_argument("scenario", help="scenario TOML file (model and R)")
    p.add_argument("--poles", action="append", metavar="CHANNEL=P1,P2,...",
                   help="target poles of a channel: z (3, law 2b), xy (4, position–attitude "
                        "cascade), yaw (2); default the LQR baseline's")
    p.add_argument("--flight", action="store_true",
                   help="osa-flight's weights (the LQR's poles, its altitude no slower than "
                        "the LQR's) and, with --header, its whole controller and estimator")
    p.add_argument("--header", metavar="FILE",
                   help="write the parameters as a C header (static inline functions that "
                        "fill osa_params, and with --flight the estimator's parameters)")
    p.set_defaults(func=cmd_tune)
