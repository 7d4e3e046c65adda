"""ns per solve of the exact box QP (core/src/box_qp4.c), beside references in the same run.

Problem sets, each of box problems (U-space, diagonal and coupled weights) and
rotor problems (w = omega^2 in [omega_min^2, omega_max^2], Hw = A'HA, gw = A'g):
  random     the generators of bench/bench_qp.c (random weights, demands, limits);
  flight     the OSA law of model.md §2a/2b/2e at random plausible flight states with
             the paper's gains (attitude h = 0.1, Q = 1e2, R = 1e-2; altitude
             h = 0.5, q_z = 1e2 on the integral, r_z = 1e-2), OS4 parameters,
             omega_max = 346 rad/s; a fraction are aggressive (large errors,
             heavy payload held by the integral) so that some saturate.
The same problems go through:
  C          bench/bench_qp.c compiled here with cc -O2 (per problem, repeated);
  daqp       daqp.solve per problem from Python;
  quadprog   quadprog.solve_qp per problem from Python;
  batch      osa_box_qp4_solve_batch through the package's cffi binding, one call
             for all problems of a set (ns per problem).
Every figure is also printed as a ratio to the reference, a plain 4x4 Cholesky
solve of H x = -g in C, timed in the same run on the same problems.

Run: .venv/bin/python bench/bench_qp.py [--count 2000]
The vehicle, the U box and the mixer are the C core's defaults, read through the
binding (osa_params_default, osa_mixer_init).
"""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]

from osampc import _native as nat  # noqa: E402

_DEFAULTS = nat.params_default()
_V = _DEFAULTS.model
MASS, ARM, GRAV = _V.mass, _V.arm_length, _V.gravity
IX, IY, IZ = _V.inertia
_MX = nat.new("osa_mixer")
nat.lib.osa_mixer_init(_MX, nat.ffi.addressof(_DEFAULTS, "model"))
MIXER = nat.as_numpy(_MX.A)          # U = A w
U_MIN, U_MAX = nat.as_numpy(_DEFAULTS.U_min), nat.as_numpy(_DEFAULTS.U_max)
OMEGA_MAX = 346.0


# ------------------------------------------------------------------ problem sets

def _to_rotor(HU, gU, wmin, wmax):
    Hw = np.einsum("ki,...kl,lj->...ij", MIXER, HU, MIXER)
    Hw = 0.5 * (Hw + np.swapaxes(Hw, -1, -2))
    gw = np.einsum("ki,...k->...i", MIXER, gU)
    K = gw.shape[0]
    lo = np.repeat((np.asarray(wmin) ** 2).reshape(-1, 1), 4, axis=1) * np.ones((K, 4))
    hi = np.repeat((np.asarray(wmax) ** 2).reshape(-1, 1), 4, axis=1) * np.ones((K, 4))
    return Hw, gw, lo, hi


def random_weights(rng, K, coupled):
    """H_U as in bench_qp.c: OSA-like diagonal scale D, times a random correlation if coupled."""
    G = np.array([1 / MASS, ARM / IX, ARM / IX, 1 / IZ])
    h = np.column_stack([rng.uniform(0.2, 1.0, K)] + [rng.uniform(0.05, 0.2, K) for _ in range(3)])
    D = np.sqrt(h ** 4 / 4 * G ** 2 * np.exp(rng.uniform(0, np.log(1e3), (K, 4)))
                + np.exp(rng.uniform(np.log(1e-3), np.log(1e-1), (K, 4))))
    Mx = np.eye(4) + (rng.uniform(-0.4, 0.4, (K, 4, 4)) if coupled else 0.0)
    C = np.einsum("kai,kaj->kij", Mx, Mx) if coupled else np.broadcast_to(np.eye(4), (K, 4, 4))
    return C * D[:, :, None] * D[:, None, :]


def random_sets(rng, K):
    sets = {}
    for name, coupled in (("box diagonal", False), ("box coupled", True)):
        HU = random_weights(rng, K, coupled)
        Ud = np.column_stack([rng.uniform(0, 20, K), rng.uniform(-5, 5, K), rng.uniform(-5, 5, K),
                              rng.uniform(-0.3, 0.3, K)])
        sets[name] = (HU, -np.einsum("kij,kj->ki", HU, Ud), np.tile(U_MIN, (K, 1)), np.tile(U_MAX, (K, 1)))
    HU = random_weights(rng, K, coupled=False)
    # half coupled, as in bench_qp.c
    half = rng.uniform(size=K) < 0.5
    HU[half] = random_weights(rng, int(half.sum()), coupled=True)
    Ud = np.column_stack([rng.uniform(0, 20, K), rng.uniform(-4, 4, K), rng.uniform(-4, 4, K),
                          rng.uniform(-0.3, 0.3, K)])
    sets["rotor"] = _to_rotor(HU, -np.einsum("kij,kj->ki", HU, Ud), rng.uniform(0, 100, K),
                              rng.uniform(300, 400, K))
    return sets


def flight_sets(rng, K, aggressive=0.25, coupling=0.2):
    """H_U, g_U of the OSA step (model.md §2a/2b/2e, as core/src/osa.c builds them) at random
    flight states. Nominal: hover or cruise with small errors. Aggressive (a fraction):
    large altitude/attitude errors (steps of metres, roll demands to 0.5 rad), fast rates,
    payload up to 8 N held by the integral state."""
    hz, ha, qz, qa, r = 0.5, 0.1, 1e2, 1e2, 1e-2
    agg = rng.uniform(size=K) < aggressive
    sc = np.where(agg, 1.0, 0.0)
    phi = rng.normal(0, 0.05 + 0.25 * sc)
    theta = rng.normal(0, 0.05 + 0.25 * sc)
    cc = np.cos(phi) * np.cos(theta)
    payload = np.where(agg & (rng.uniform(size=K) < 0.6), rng.uniform(0, 8, K), 0.0)
    e_z = rng.normal(0, 0.1 + 2.0 * sc)
    de_z = rng.normal(0, 0.2 + 1.5 * sc)
    Gz = cc / MASS
    k_int = 6 * hz ** 3 * qz * cc * MASS / (qz * hz ** 6 * cc ** 2 + 36 * MASS ** 2 * r)
    # integral state that holds weight + payload in steady hover (law 2b), plus a transient
    e_z0 = GRAV * hz ** 3 / 6 - (MASS * GRAV + payload) / (cc * k_int) + rng.normal(0, 0.02 + 0.2 * sc)
    e_att = np.column_stack([rng.normal(0, 0.02 + 0.3 * sc) for _ in range(2)] + [rng.normal(0, 0.01 + 0.1 * sc)])
    rates = np.column_stack([rng.normal(0, 0.1 + 1.5 * sc) for _ in range(3)])
    a1, a2, a3 = (IY - IZ) / IX, (IZ - IX) / IY, (IX - IY) / IZ
    f = np.column_stack([rates[:, 1] * rates[:, 2] * a1, rates[:, 0] * rates[:, 2] * a2,
                         rates[:, 0] * rates[:, 1] * a3])
    Gatt = np.array([ARM / IX, ARM / IY, 1 / IZ])
    # e_bar = (e_z0, e_z, e_phi, e_theta, e_psi) = cbar + B U
    B = np.zeros((K, 5, 4))
    cbar = np.zeros((K, 5))
    cbar[:, 0] = e_z0 + hz * e_z + hz ** 2 / 2 * de_z + hz ** 3 / 6 * (-GRAV)
    cbar[:, 1] = e_z + hz * de_z + hz ** 2 / 2 * (-GRAV)
    B[:, 0, 0] = hz ** 3 / 6 * Gz
    B[:, 1, 0] = hz ** 2 / 2 * Gz
    for i in range(3):
        cbar[:, 2 + i] = e_att[:, i] + ha * rates[:, i] + ha ** 2 / 2 * f[:, i]
        B[:, 2 + i, 1 + i] = ha ** 2 / 2 * Gatt[i]
    Qbar = np.diag([qz, 0.0, qa, qa, qa])
    R = r * np.eye(4)
    sets = {}
    variants = [("box diagonal", Qbar[None].repeat(K, 0))]
    # coupled: the same weights with a random correlation between the tracked errors
    Mx = np.eye(5) + rng.uniform(-coupling, coupling, (K, 5, 5))
    Cq = np.einsum("kai,kaj->kij", Mx, Mx)
    dq = np.sqrt(np.diag(Qbar) + 1e-12)
    variants.append(("box coupled", Cq * dq[None, :, None] * dq[None, None, :]))
    HUd = gUd = None
    for name, Qb in variants:
        HU = np.einsum("kai,kab,kbj->kij", B, Qb, B) + R
        HU = 0.5 * (HU + np.swapaxes(HU, 1, 2))
        gU = np.einsum("kai,kab,kb->ki", B, Qb, cbar)
        sets[name] = (HU, gU, np.tile(U_MIN, (K, 1)), np.tile(U_MAX, (K, 1)))
        if HUd is None:
            HUd, gUd = HU, gU
    sets["rotor"] = _to_rotor(HUd, gUd, np.zeros(K), np.full(K, OMEGA_MAX))
    return sets, float(np.mean(agg))


# ------------------------------------------------------------------ runners

def build_c_bench(tmp: pathlib.Path) -> pathlib.Path:
    exe = tmp / "bench_qp"
    core = sorted(str(p) for p in (ROOT / "core" / "src").glob("*.c"))
    subprocess.run(["cc", "-std=c99", "-O2", "-I", str(ROOT / "core" / "include"),
                    str(ROOT / "bench" / "bench_qp.c"), *core, "-lm", "-o", str(exe)], check=True)
    return exe


def write_problems(path: pathlib.Path, H, g, lo, hi):
    K = g.shape[0]
    rows = np.concatenate([H.reshape(K, 16), g, lo, hi], axis=1).astype("<f8")
    with open(path, "wb") as fh:
        fh.write(np.int32(K).astype("<i4").tobytes())
        fh.write(rows.tobytes())


def c_figures(exe, files):
    out = subprocess.run([str(exe), *map(str, files)], check=True, capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        f, mean, worst, sets, smax, enum, rmean, rworst = line.split()
        res[f] = dict(mean=float(mean), worst=float(worst), sets=float(sets), sets_max=int(smax),
                      enum=float(enum), ref=float(rmean), ref_worst=float(rworst))
    return res


def scaled(H, g, lo, hi):
    """Box-centred, Jacobi-scaled problem (exact change of variables) for the references."""
    s = 1.0 / np.sqrt(np.diagonal(H, axis1=1, axis2=2))
    c = 0.5 * (lo + hi)
    b = 0.5 * (hi - lo) / s
    Hy = H * s[:, :, None] * s[:, None, :]
    gy = s * (g + np.einsum("kij,kj->ki", H, c))
    return Hy, gy, b, s, c


def time_daqp(H, g, lo, hi):
    import daqp
    Hy, gy, b, s, c = scaled(H, g, lo, hi)
    K, n = g.shape
    A0, sense = np.zeros((0, n)), np.zeros(n, dtype=np.int32)
    Hy, gy, bu, bl = (np.ascontiguousarray(a) for a in (Hy, gy, b, -b))
    x = np.empty((K, n))
    t0 = time.perf_counter()
    for k in range(K):
        x[k] = daqp.solve(Hy[k], gy[k], A0, bu[k], bl[k], sense)[0]
    t = (time.perf_counter() - t0) / K * 1e9
    return t, np.clip(c + s * x, lo, hi)


def time_quadprog(H, g, lo, hi):
    import quadprog
    Hy, gy, b, s, c = scaled(H, g, lo, hi)
    K, n = g.shape
    C = np.hstack([np.eye(n), -np.eye(n)])
    bb = -np.concatenate([b, b], axis=1)
    Hy, mgy = np.ascontiguousarray(Hy), np.ascontiguousarray(-gy)
    x = np.empty((K, n))
    failed = 0
    t0 = time.perf_counter()
    for k in range(K):
        try:
            x[k] = quadprog.solve_qp(Hy[k], mgy[k], C, bb[k], 0)[0]
        except ValueError:
            failed += 1
            x[k] = 0.0
    t = (time.perf_counter() - t0) / K * 1e9
    return t, np.clip(c + s * x, lo, hi), failed


def time_batch(H, g, lo, hi, reps=20):
    K, n = g.shape
    H, g, lo, hi = (np.ascontiguousarray(a, dtype=np.float64) for a in (H, g, lo, hi))
    x = np.empty((K, n))
    st = np.empty(K, np.int32)
    it = np.empty(K, np.int32)
    ptr = [nat.double_ptr(a) for a in (H, g, lo, hi, x)]
    ptr += [nat.ffi.from_buffer("int[]", a) for a in (st, it)]
    best = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        bad = nat.lib.osa_box_qp4_solve_batch(K, n, *ptr)
        best = min(best, time.perf_counter() - t0)
    assert bad == 0, f"batch: {bad} problems not OK"
    return best / K * 1e9, x, it


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=2000, help="problems per family (<= 4000)")
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    K = min(args.count, 4000)
    rng = np.random.default_rng(args.seed)
    fam = {"random": random_sets(rng, K)}
    fam["flight"], agg = flight_sets(rng, K)
    try:
        import daqp  # noqa: F401
        import quadprog  # noqa: F401
        have_refs = True
    except ImportError:
        have_refs = False
        print("(daqp/quadprog not installed: their figures are skipped)")

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        exe = build_c_bench(tmp)
        files = {}
        for set_name, sets in fam.items():
            for name, prob in sets.items():
                path = tmp / f"{set_name}_{name.replace(' ', '_')}.bin"
                write_problems(path, *prob)
                files[(set_name, name)] = path
        cres = c_figures(exe, files.values())

    print(f"box QP n = 4, double, {K} problems per family; this machine, this run")
    print(f"flight set: {agg:.0%} aggressive states (large errors / payload up to 8 N), omega_max = {OMEGA_MAX}")
    ref_all = np.mean([c["ref"] for c in cres.values()])
    print(f"reference: plain 4x4 Cholesky solve in C, {ref_all:.1f} ns (mean over the sets); "
          "ratios below are to the reference of the same set\n")
    hdr = (f"{'set':7s} {'family':13s} {'active':>7s} | {'C mean':>8s} {'(xref)':>6s} {'C worst':>8s} {'(xref)':>6s}"
           f" {'sets':>5s} {'max':>3s} {'enum':>5s} | {'batch':>7s} {'(xref)':>6s} | {'daqp':>8s} {'(xref)':>7s}"
           f" | {'quadprog':>8s} {'(xref)':>7s} | dev vs refs")
    print(hdr)
    print("-" * len(hdr))
    for (set_name, name), path in files.items():
        H, g, lo, hi = fam[set_name][name]
        c = cres[str(path)]
        ref = c["ref"]
        line = (f"{set_name:7s} {name:13s} ")
        tb, xb, it = time_batch(H, g, lo, hi)
        active = np.mean(np.any((xb <= lo) | (xb >= hi), axis=1))
        line += f"{active:7.1%} | "
        line += (f"{c['mean']:6.1f}ns {c['mean'] / ref:5.2f}x {c['worst']:6.1f}ns {c['worst'] / ref:5.1f}x"
                 f" {c['sets']:5.2f} {c['sets_max']:3d} {c['enum']:4.1f}% | ")
        line += f"{tb:5.1f}ns {tb / ref:5.2f}x | "
        if have_refs:
            td, xd = time_daqp(H, g, lo, hi)
            tq, xq, qfail = time_quadprog(H, g, lo, hi)
            line += f"{td:6.0f}ns {td / ref:6.0f}x | {tq:6.0f}ns {tq / ref:6.0f}x | "
            rngw = hi - lo
            dd = np.max(np.abs(xb - xd) / rngw)
            dq = np.max(np.abs(xb - xq) / rngw)
            line += f"daqp {dd:.0e} quadprog {dq:.0e}" + (f" (quadprog gave up {qfail})" if qfail else "")
        print(line)
    print("\nactive: fraction of problems with a bound active at the solution; sets: mean work "
          "(info.iterations), enum: share decided by the exhaustive enumeration; C worst: slowest "
          "problem (fastest of 5 repeated batches); daqp/quadprog: per problem from Python, on the "
          "box-centred Jacobi-scaled problem; dev: max |x - x_ref| / range.")


if __name__ == "__main__":
    main()
