"""Cross-check of the C box QP (core/src/box_qp4.c) against daqp and quadprog.

core/src/box_qp4.c is compiled on the spot with the system C compiler into a
shared library in a temporary directory, together with a small batch wrapper
written here (the repo core has no batch entry point), once in double and once
with -DOSA_SINGLE. 100,000 random feasible problems (general SPD n = 1..4,
badly scaled and ill-conditioned ones, and rotor-mode problems in
w = omega^2, model.md §1/§2e) are checked by their KKT conditions; a subset is
compared with daqp and quadprog.

References are given the problem in box-centred, range-scaled variables
(x = c + h y, |y| <= 1), an exact change of variables, so that their own
tolerances act on O(1) numbers; agreement is measured as |x - x_ref| / range.
"""

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

import daqp  # test dependencies (pyproject [test])
import quadprog
from sizes import scaled

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "core" / "src" / "box_qp4.c"
INC = ROOT / "core" / "include"

N_TOTAL = scaled(100_000, multiple=10)  # 10 families (make test-long: the full 100,000)
N_REF = scaled(2_000)  # per family, compared with daqp and quadprog

WRAPPER = r"""
#include "osampc/box_qp4.h"

/* count problems of size n, each stored as 4x4 H, 4-vectors g, lo, hi (double);
 * converted to osa_real, solved, x returned as double. */
void batch_solve(int count, int n, const double *H, const double *g, const double *lo,
                 const double *hi, double *x, int *status, int *sets)
{
    int k, i, j;
    for (k = 0; k < count; k++) {
        osa_real Hr[4][4], gr[4], lr[4], hr[4], xr[4];
        osa_qp_info info;
        for (i = 0; i < 4; i++) {
            for (j = 0; j < 4; j++) Hr[i][j] = (osa_real)H[16 * k + 4 * i + j];
            gr[i] = (osa_real)g[4 * k + i];
            lr[i] = (osa_real)lo[4 * k + i];
            hr[i] = (osa_real)hi[4 * k + i];
            xr[i] = 0;
        }
        status[k] = (int)osa_box_qp4_solve(n, (const osa_real(*)[4])Hr, gr, lr, hr, xr, &info);
        sets[k] = info.iterations;
        for (i = 0; i < 4; i++) x[4 * k + i] = (double)xr[i];
    }
}
"""


def _build(directory: Path, single: bool) -> ctypes.CDLL:
    """The wrapper and box_qp4.c as a shared library, compiled once for the whole session
    and every pytest-xdist worker: directory is shared, the file is named by the hash of
    its sources and flags and renamed into place when complete, so a worker either finds
    it or compiles its own copy (the same bytes) without a lock."""
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    assert cc is not None, "the cross-check compiles box_qp4.c: it needs a C compiler"
    flags = ["-std=c99", "-O2", "-shared", "-fPIC", "-Wall", "-Wextra", "-Werror"]
    if single:
        flags[0:0] = ["-DOSA_SINGLE", "-Wdouble-promotion"]
    sources = [SRC, *sorted(INC.rglob("*.h"))]
    key = hashlib.sha256("\0".join([cc, *flags, WRAPPER] + [p.read_text() for p in sources])
                         .encode()).hexdigest()[:16]
    lib = directory / f"libboxqp_{'f' if single else 'd'}_{key}.so"
    if not lib.exists():
        work = Path(tempfile.mkdtemp(dir=directory))
        wrapper = work / "wrapper.c"
        wrapper.write_text(WRAPPER)
        subprocess.run([cc, *flags, "-I", str(INC), str(SRC), str(wrapper), "-o",
                        str(work / lib.name), "-lm"], check=True, capture_output=True, text=True)
        os.replace(work / lib.name, lib)
        shutil.rmtree(work)
    dll = ctypes.CDLL(str(lib))
    dp = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
    ip = np.ctypeslib.ndpointer(np.int32, flags="C_CONTIGUOUS")
    dll.batch_solve.argtypes = [ctypes.c_int, ctypes.c_int, dp, dp, dp, dp, dp, ip, ip]
    dll.batch_solve.restype = None
    return dll


@pytest.fixture(scope="session")
def shared_dir(tmp_path_factory) -> Path:
    """A directory every xdist worker of this session sees (the parent of the workers'
    own base directories; pytest's base directory without xdist)."""
    base = tmp_path_factory.getbasetemp()
    shared = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "shared-libs"
    shared.mkdir(exist_ok=True)
    return shared


@pytest.fixture(scope="session")
def lib_double(shared_dir):
    return _build(shared_dir, single=False)


@pytest.fixture(scope="session")
def lib_single(shared_dir):
    return _build(shared_dir, single=True)


def solve(dll, n, H, g, lo, hi):
    """H (K,n,n), g/lo/hi (K,n) -> x (K,n), status, sets examined."""
    K = H.shape[0]
    H4 = np.zeros((K, 4, 4))
    H4[:, :n, :n] = H
    pad = lambda v: np.ascontiguousarray(np.pad(v, ((0, 0), (0, 4 - n))))
    x = np.zeros((K, 4))
    status = np.zeros(K, np.int32)
    sets = np.zeros(K, np.int32)
    dll.batch_solve(K, n, np.ascontiguousarray(H4), pad(g), pad(lo), pad(hi), x, status, sets)
    return x[:, :n], status, sets


# ---------------------------------------------------------------- generators

def random_orthogonal(rng, K, n):
    Q, R = np.linalg.qr(rng.standard_normal((K, n, n)))
    return Q * np.sign(np.diagonal(R, axis1=1, axis2=2))[:, None, :]


def g_from_target(rng, H, lo, hi, spread=3.0):
    c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = c + h * rng.uniform(-spread, spread, c.shape)
    return -np.einsum("kij,kj->ki", H, t)


def family_general(rng, K, n, ill, max_log_cond):
    if ill:
        Q = random_orthogonal(rng, K, n)
        lc = rng.uniform(0, max_log_cond, K)
        lam = 10.0 ** (-lc[:, None] * rng.uniform(0, 1, (K, n)))
        lam[:, 0] = 1.0
        if n > 1:
            lam[:, -1] = 10.0 ** -lc
        H = np.einsum("kai,ka,kaj->kij", Q, lam, Q)
    else:
        M = rng.uniform(-1, 1, (K, n, n))
        H = np.einsum("kai,kaj->kij", M, M) + 0.05 * np.eye(n)
    # Bad units: x_i in its own unit u_i, H scaled to match (u_i^-1 per index),
    # the box O(1) in those units. (Boxes unrelated to the units make x
    # undetermined by the data in places; the C test covers those by KKT.)
    u = np.exp(rng.uniform(np.log(1e-3), np.log(1e3), (K, n))) * \
        np.exp(rng.uniform(np.log(1e-2), np.log(1e2), K))[:, None]
    H = H / u[:, :, None] / u[:, None, :]
    H = 0.5 * (H + np.transpose(H, (0, 2, 1)))
    half = u * np.exp(rng.uniform(np.log(0.1), np.log(10), (K, n)))
    c = half * rng.uniform(-2, 2, (K, n))
    lo, hi = c - half, c + half
    return H, g_from_target(rng, H, lo, hi), lo, hi


ALPHA, BETA = 3.13e-5, 7.5e-7
MIXER = np.array([[ALPHA, ALPHA, ALPHA, ALPHA],
                  [0.0, -ALPHA, 0.0, ALPHA],
                  [-ALPHA, 0.0, ALPHA, 0.0],
                  [-BETA, BETA, -BETA, BETA]])


def family_rotor(rng, K, wide):
    """H_w = A' H_U A, g_w = A' g_U, w in [wmin^2, wmax^2]; H_U from random OSA
    weights (h, q, r per channel as in model.md §2a, coupled in half the cases)."""
    M, l, Ix, Iz = 0.65, 0.23, 7.5e-3, 13.3e-3
    G = np.stack([np.cos(rng.uniform(-0.3, 0.3, K)) / M, np.full(K, l / Ix),
                  np.full(K, l / Ix), np.full(K, 1 / Iz)], axis=1)
    if wide:   # weights spanning decades (double only: cond(DHD) up to ~1e7)
        hz, ha, q, r, cpl = (0.2, 1.0), (0.05, 0.2), (1.0, 1e3), (1e-3, 1e-1), 0.4
    else:      # within a few times the paper's weights (cond(DHD) <~ 1e5)
        hz, ha, q, r, cpl = (0.3, 0.7), (0.07, 0.15), (30.0, 300.0), (3e-3, 3e-2), 0.2
    h = np.concatenate([rng.uniform(*hz, (K, 1)), rng.uniform(*ha, (K, 3))], axis=1)
    logu = lambda a, b: np.exp(rng.uniform(np.log(a), np.log(b), (K, 4)))
    D = np.sqrt(h ** 4 / 4 * G ** 2 * logu(*q) + logu(*r))
    Mx = np.eye(4) + rng.uniform(-cpl, cpl, (K, 4, 4)) * (rng.uniform(size=K) < 0.5)[:, None, None]
    HU = np.einsum("kai,kaj->kij", Mx, Mx) * D[:, :, None] * D[:, None, :]
    Ud = np.stack([rng.uniform(0, 20, K), rng.uniform(-4, 4, K), rng.uniform(-4, 4, K),
                   rng.uniform(-0.3, 0.3, K)], axis=1)
    gU = -np.einsum("kij,kj->ki", HU, Ud)
    H = np.einsum("ai,kab,bj->kij", MIXER, HU, MIXER)
    H = 0.5 * (H + np.transpose(H, (0, 2, 1)))
    g = gU @ MIXER
    wmin, wmax = rng.uniform(0, 100, K), rng.uniform(300, 400, K)
    lo = np.repeat((wmin ** 2)[:, None], 4, axis=1)
    hi = np.repeat((wmax ** 2)[:, None], 4, axis=1)
    return H, g, lo, hi


def families(seed, single):
    """List of (name, n, H, g, lo, hi); 100,000 problems in all."""
    rng = np.random.default_rng(seed)
    out = []
    per = N_TOTAL // 10
    for n in range(1, 5):
        out.append((f"general n={n}", n, *family_general(rng, per, n, False, 0)))
    for n in (2, 3, 4):
        out.append((f"ill-conditioned n={n}", n,
                    *family_general(rng, per, n, True, 4.0 if single else 6.0)))
    out.append(("rotor, paper-like weights", 4, *family_rotor(rng, 2 * per, wide=False)))
    out.append(("rotor, wide weights" if not single else "rotor, paper-like weights (2)", 4,
                *family_rotor(rng, per, wide=not single)))
    assert sum(f[2].shape[0] for f in out) == N_TOTAL
    return out


# ---------------------------------------------------------------- checks

def kkt_residual(H, g, lo, hi, x, tol):
    """Worst KKT violation per problem: stationarity / multiplier sign relative to
    the size of the gradient's terms, feasibility exact (x must be in the box)."""
    rng_ = hi - lo
    r = np.einsum("kij,kj->ki", H, x) + g
    sc = np.abs(g) + np.einsum("kij,kj->ki", np.abs(H), np.maximum(np.abs(x), rng_))
    sc = np.where(sc == 0, 1.0, sc)
    d = tol * rng_
    at_lo, at_hi = x <= lo + d, x >= hi - d
    e = np.where(at_lo & at_hi, 0.0,
                 np.where(at_lo, -r / sc, np.where(at_hi, r / sc, np.abs(r) / sc)))
    e = np.max(e, axis=1)
    bad = ~np.all(np.isfinite(x) & (x >= lo) & (x <= hi), axis=1)
    return np.where(bad, np.inf, e)


def references(H, g, lo, hi):
    """daqp and quadprog on the box-centred, Jacobi-scaled problem
    x = c + s y, s = diag(H)^-1/2, |y| <= b: an exact change of variables that
    gives their tolerances O(1) numbers to work on."""
    K, n = g.shape
    xd, xq = np.empty((K, n)), np.empty((K, n))
    ok_d, ok_q = np.ones(K, bool), np.ones(K, bool)
    C = np.hstack([np.eye(n), -np.eye(n)])
    for k in range(K):
        c, s = 0.5 * (lo[k] + hi[k]), 1.0 / np.sqrt(np.diag(H[k]))
        b = 0.5 * (hi[k] - lo[k]) / s
        Hy = H[k] * s[:, None] * s[None, :]
        gy = s * (g[k] + H[k] @ c)
        y, _, flag, _ = daqp.solve(Hy, gy, np.zeros((0, n)), b, -b, np.zeros(n, dtype=np.int32),
                                   primal_tol=1e-12, dual_tol=1e-14)
        ok_d[k] = flag == 1
        xd[k] = np.clip(c + s * np.asarray(y), lo[k], hi[k])
        try:
            yq = quadprog.solve_qp(Hy, -gy, C, -np.concatenate([b, b]), 0)[0]
            xq[k] = np.clip(c + s * yq, lo[k], hi[k])
        except ValueError:  # quadprog gives up on some ill-conditioned problems
            ok_q[k] = False
            xq[k] = xd[k]
    return xd, xq, ok_d, ok_q


def sensitivity(H, g, lo, hi, x, tol):
    """Forward condition number of each problem at its solution, per unit of
    relative data error: max over free i of (|Hs_FF^-1| sigma)_i / b_i in the
    Jacobi-scaled variables, sigma_j = |gs_j| + sum_l |Hs_jl| b_l the size of the
    terms of gradient j. Data known to eps let x_i move by ~eps * sens of its
    half-range, whatever the solver: quadprog and this solver both meet KKT to
    1e-16 on the cases that need it, yet differ in x."""
    K, n = g.shape
    s = 1.0 / np.sqrt(np.diagonal(H, axis1=1, axis2=2))
    c = 0.5 * (lo + hi)
    b = 0.5 * (hi - lo) / s
    Hs = H * s[:, :, None] * s[:, None, :]
    gs = s * (g + np.einsum("kij,kj->ki", H, c))
    sigma = np.abs(gs) + np.einsum("kij,kj->ki", np.abs(Hs), b)
    d = tol * (hi - lo)
    free = (x > lo + d) & (x < hi - d)
    m = free[:, :, None] & free[:, None, :]
    Hf = np.where(m, Hs, np.eye(n))           # free block, identity elsewhere
    Hi = np.abs(np.linalg.inv(Hf)) * m
    amp = np.einsum("kij,kj->ki", Hi, sigma) / np.where(b > 0, b, 1.0)
    return np.max(np.where(free, amp, 0.0), axis=1)


def run_all(dll, single, seed):
    tol = 1e-4 if single else 1e-9
    eps = float(np.finfo(np.float32 if single else np.float64).eps)
    rows = []
    for name, n, H, g, lo, hi in families(seed, single):
        if single:  # the float solver sees float data; check it on those
            H, g, lo, hi = (a.astype(np.float32).astype(np.float64) for a in (H, g, lo, hi))
        x, status, sets = solve(dll, n, H, g, lo, hi)
        kkt = kkt_residual(H, g, lo, hi, x, tol)
        sub = slice(0, N_REF)
        xd, xq, ok_d, ok_q = references(H[sub], g[sub], lo[sub], hi[sub])
        rng_ = (hi - lo)[sub]
        dev_d = np.max(np.abs(x[sub] - xd) / rng_, axis=1)
        dev_q = np.max(np.abs(x[sub] - xq) / rng_, axis=1)
        # allowance for problems the data do not determine to tol (see sensitivity)
        sens = sensitivity(H[sub], g[sub], lo[sub], hi[sub], x[sub], tol)
        allow = np.maximum(tol, 16 * eps * sens)
        well = 16 * eps * sens <= tol
        rows.append(dict(name=name, count=len(g), status_bad=int(np.sum(status != 0)),
                         kkt_max=float(np.max(kkt)), kkt_fail=int(np.sum(kkt > tol)),
                         dev_daqp=float(np.max(dev_d[well], initial=0)),
                         dev_quadprog=float(np.max(dev_q[well], initial=0)),
                         n_sensitive=int(np.sum(~well)),
                         dev_sensitive=float(np.max(np.minimum(dev_d, dev_q)[~well], initial=0)),
                         fail_daqp=int(np.sum(dev_d > allow)), fail_quadprog=int(np.sum(dev_q > allow)),
                         fail_both=int(np.sum((dev_d > allow) & (dev_q > allow))),
                         daqp_not_ok=int(np.sum(~ok_d)), quadprog_not_ok=int(np.sum(~ok_q)),
                         sets_mean=float(np.mean(sets)), enumerated=float(np.mean(sets > 14))))
    print(f"\n{'float' if single else 'double'} (tol {tol:g} of range / of gradient scale)")
    for r in rows:
        print("  {name:30s} {count:6d}  status!=OK {status_bad}  KKT max {kkt_max:.1e} fail {kkt_fail}"
              " | max |dx|/range where well-posed: daqp {dev_daqp:.1e} quadprog {dev_quadprog:.1e};"
              " sensitive {n_sensitive} (dev {dev_sensitive:.1e}); beyond allowance daqp {fail_daqp}"
              " quadprog {fail_quadprog} both {fail_both}; daqp flag!=1 {daqp_not_ok}, quadprog gave"
              " up {quadprog_not_ok} | sets {sets_mean:.2f}, enumerated {enumerated:.2%}".format(**r))
    return rows, tol


def test_double_against_daqp_quadprog_and_kkt(lib_double):
    rows, tol = run_all(lib_double, single=False, seed=1)
    for r in rows:
        assert r["status_bad"] == 0, r
        assert r["kkt_fail"] == 0, r
        assert r["fail_both"] == 0, r


def test_single_against_daqp_quadprog_and_kkt(lib_single):
    rows, tol = run_all(lib_single, single=True, seed=2)
    for r in rows:
        assert r["status_bad"] == 0, r
        assert r["kkt_fail"] == 0, r
        assert r["fail_both"] == 0, r


def test_diagonal_is_exact_clipping(lib_double):
    rng = np.random.default_rng(3)
    K, n = 10_000, 4
    d = np.exp(rng.uniform(np.log(1e-6), np.log(1e6), (K, n)))
    H = np.einsum("ki,ij->kij", d, np.eye(n))
    g = rng.uniform(-1, 1, (K, n)) * np.exp(rng.uniform(np.log(1e-6), np.log(1e6), (K, n)))
    lo = rng.uniform(-3, 1, (K, n))
    hi = lo + rng.uniform(0, 2, (K, n))
    x, status, _ = solve(lib_double, n, H, g, lo, hi)
    assert np.all(status == 0)
    assert np.array_equal(x, np.clip(-g / d, lo, hi))
