"""ns per OSA cascade step in C, beside references measured in the same run.

osa_update alone, and per vehicle of the tick batched across 8 vehicles (osa_update_batch,
the same bits). References: (1) the floor any controller pays to turn U into rotor speeds
(inverse mixer + 4 sqrt, in C), (2) the same tick written in numpy
(osampc.osa_reference.osa_tick). C built at -O3, the level of the shipped build (CMake
Release), on which the batch's lane loops are vector code. Run:
.venv/bin/python bench/bench_controller.py
"""

from __future__ import annotations

import pathlib
import subprocess
import tempfile
import time

import numpy as np

from osampc.osa_reference import ReferenceGains, ReferenceState, osa_tick

ROOT = pathlib.Path(__file__).resolve().parents[1]


# core/CMakeLists.txt: the block of controllers is built with these (they change no value)
BATCH_FLAGS = ["-fno-math-errno", "-fno-trapping-math"]


def c_figures(n_calls: int) -> dict[str, float]:
    batch = ROOT / "core" / "src" / "osa_batch.c"
    sources = [str(p) for p in sorted((ROOT / "core" / "src").glob("*.c")) if p != batch]
    with tempfile.TemporaryDirectory() as tmp:
        exe = pathlib.Path(tmp) / "controller_step"
        flags = ["cc", "-std=c99", "-D_POSIX_C_SOURCE=199309L", "-O3",
                 "-I", str(ROOT / "core" / "include")]
        subprocess.run([*flags, *BATCH_FLAGS, "-c", str(batch), "-o", str(pathlib.Path(tmp) / "batch.o")],
                       check=True)
        subprocess.run(
            [*flags, str(ROOT / "bench" / "controller_step.c"), *sources,
             str(pathlib.Path(tmp) / "batch.o"), "-lm", "-o", str(exe)],
            check=True,
        )
        out = subprocess.run([str(exe), str(n_calls)], check=True, capture_output=True, text=True).stdout
    return {name: float(value) for name, value in (line.split() for line in out.splitlines())}


def numpy_ns_per_tick(n_calls: int) -> float:
    # the paper's box with U1_max = 15 N (scenarios/paper-mission-feasible.toml)
    gains, state = ReferenceGains(u_max=(15.0, *ReferenceGains().u_max[1:])), ReferenceState()
    rng = np.random.default_rng(0)
    inputs = rng.normal(scale=0.05, size=(256, 12))
    zeros3 = np.zeros(3)
    ref = np.array([-1.0, -1.0, 4.0])
    start = time.perf_counter()
    for k in range(n_calls):
        x = inputs[k & 255]
        osa_tick(gains, state, ref + x[0:3], x[3:6], x[6:9], x[9:12], ref, zeros3, zeros3, (0.0, 0.0, 0.0), 0.01)
    return 1e9 * (time.perf_counter() - start) / n_calls


def main() -> None:
    c = c_figures(2_000_000)
    py = numpy_ns_per_tick(20_000)
    floor = c["reference_mixer_inverse_sqrt"]
    print("OSA cascade step, ns per call (this machine, this run)")
    print(f"  C osa_update, box constraints   {c['osa_update_box']:10.1f} ns   "
          f"= {c['osa_update_box'] / floor:6.1f} x mixer floor, 1/{py / c['osa_update_box']:.0f} of numpy")
    print(f"  C osa_update_batch, box, a vehicle {c['osa_update_batch_box']:7.1f} ns   "
          f"= {c['osa_update_batch_box'] / floor:6.1f} x mixer floor, "
          f"{c['osa_update_batch_box'] / c['osa_update_box']:.2f} x osa_update")
    print(f"  C osa_block tick (a resident block), a vehicle {c['osa_block_update_box']:5.1f} ns"
          f"   = {c['osa_block_update_box'] / floor:6.1f} x mixer floor, "
          f"{c['osa_block_update_box'] / c['osa_update_box']:.2f} x osa_update")
    print(f"  C osa_update, rotor constraints {c['osa_update_rotor']:10.1f} ns   "
          f"= {c['osa_update_rotor'] / floor:6.1f} x mixer floor")
    print(f"  reference: C inverse mixer+sqrt {floor:10.1f} ns")
    print(f"  reference: numpy osa_tick       {py:10.1f} ns")


if __name__ == "__main__":
    main()
