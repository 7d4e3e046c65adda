"""ns per estimator step in C (osa_estimator_update, sensing model "paper"), as a
ratio to osa_update measured in the same run, and the whole tick (estimator,
then OSA on the estimate), the osa-flight tick's median/p99/max one tick at a time (its
three cases ticking in turn, so that the host's load falls on all three alike),
one IMU sample of the attitude filter, and of the
translational filter one IMU sample and the worst-case position call. Run: .venv/bin/python bench/bench_estimator.py
(double build; pass --float for the float build of the core). Built at -O3, the level of
the shipped build (CMake Release), as bench/bench_controller.py."""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]


def c_figures(n_calls: int, single: bool) -> dict[str, float]:
    sources = [str(p) for p in sorted((ROOT / "core" / "src").glob("*.c"))]
    with tempfile.TemporaryDirectory() as tmp:
        exe = pathlib.Path(tmp) / "estimator_step"
        subprocess.run(
            ["cc", "-std=c99", "-D_POSIX_C_SOURCE=199309L", "-O3", *(["-DOSA_SINGLE"] if single else []),
             "-I", str(ROOT / "core" / "include"), str(ROOT / "bench" / "estimator_step.c"), *sources,
             "-lm", "-o", str(exe)],
            check=True,
        )
        out = subprocess.run([str(exe), str(n_calls)], check=True, capture_output=True, text=True).stdout
    return {name: float(value) for name, value in (line.split() for line in out.splitlines())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--float", dest="single", action="store_true", help="float build (-DOSA_SINGLE)")
    parser.add_argument("--calls", type=int, default=400_000, help="calls per round (5 rounds, fastest kept)")
    args = parser.parse_args()
    c = c_figures(args.calls, args.single)
    osa = c["osa_update_box"]
    print(f"Estimator step, ns per call ({'float' if args.single else 'double'}, this machine, this run)")
    print(f"  C osa_estimator_update          {c['osa_estimator_update']:10.1f} ns   "
          f"= {c['osa_estimator_update'] / osa:5.2f} x osa_update")
    print(f"  whole tick: estimator + OSA     {c['tick_estimator_then_osa']:10.1f} ns   "
          f"= {c['tick_estimator_then_osa'] / osa:5.2f} x osa_update")
    print(f"  attitude filter, one IMU sample {c['attitude_filter_imu_sample']:10.1f} ns   "
          f"= {c['attitude_filter_imu_sample'] / osa:5.2f} x osa_update (predict + accelerometer)")
    print(f"  position filter, one IMU sample {c['position_filter_imu_sample']:10.1f} ns   "
          f"= {c['position_filter_imu_sample'] / osa:5.2f} x osa_update (predict + accelerometer)")
    print(f"  position filter, position, worst {c['position_filter_position_worst']:9.1f} ns   "
          f"= {c['position_filter_position_worst'] / osa:5.2f} x osa_update "
          f"(the whole ring re-propagated)")
    print(f"  reference: C osa_update (box)   {osa:10.1f} ns")
    print("osa-flight tick (estimator, then OSA in rotor mode, shared allocation, offset-free, "
          "altitude first), "
          "ns per tick, one at a time (target: median <= 1000 ns, issue 12)")
    for case, what in (("nominal", "U1_max 15 N, omega_max 346.2"),
                       ("tight", "U1_max 7 N, omega_max 236.5: the allocation binds"),
                       ("unconverged", "nominal, the estimator's covariance recursion at every "
                                       "tick: before its fixed point, model.md §5a")):
        f = {q: c[f"osa_flight_tick_{case}_{q}"] for q in ("median", "p99", "max")}
        print(f"  {case:11s} median {f['median']:7.1f}  p99 {f['p99']:7.1f}  max {f['max']:9.1f}   "
              f"median = {f['median'] / osa:5.2f} x osa_update   ({what})")


if __name__ == "__main__":
    main()
