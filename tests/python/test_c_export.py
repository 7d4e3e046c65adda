"""`osampc tune --header` (c_export): the C header fills the same structs, byte for byte, as
the simulator flies (osa-flight's osa_params and its estimator's parameters), compiles
warning-free in the double and the float build, and a bad request writes nothing."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from osampc import _native as nat
from osampc import controllers
from osampc.cli import main
from osampc.params import osa_estimator_params
from osampc.scenario import load_scenario
from osampc.simulate import Simulator

ROOT = Path(__file__).resolve().parents[2]
CFLAGS = ["-std=c99", "-I", str(ROOT / "core" / "include")]
STRICT = [*CFLAGS, "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Werror"]
CORE = [str(p) for p in sorted((ROOT / "core" / "src").glob("*.c"))]

DUMP = """
#include <stdio.h>
#include <string.h>
#include "%s"
int main(void)
{
    %s
    return 0;
}
"""


def _dump(header: Path, structs: list[tuple[str, str]], tmp: Path, single: bool = False) -> bytes:
    """Compile a program that fills each (ctype, function) of header and writes its bytes."""
    body = []
    for k, (ctype, function) in enumerate(structs):
        body += [f"static {ctype} s{k};", f"memset(&s{k}, 0, sizeof s{k});", f"{function}(&s{k});",
                 f"fwrite(&s{k}, sizeof s{k}, 1, stdout);"]
    src = tmp / "dump.c"
    src.write_text(DUMP % (header.name, "\n    ".join(body)), encoding="utf-8")
    exe = tmp / ("dump_float" if single else "dump")
    real = ["-DOSA_SINGLE"] if single else []
    # the header under strict flags; the core as its own build compiles it
    subprocess.run(["cc", *STRICT, *real, "-I", str(tmp), "-c", str(src), "-o", f"{exe}.o"],
                   check=True, capture_output=True)
    subprocess.run(["cc", *CFLAGS, *real, f"{exe}.o", *CORE, "-lm", "-o", str(exe)], check=True,
                   capture_output=True)
    return subprocess.run([str(exe)], check=True, capture_output=True).stdout


@pytest.mark.parametrize("scenario", ["bench/thrust-saturating.toml", "flight/mission-tight.toml"])
def test_the_flight_header_is_what_the_simulator_flies(tmp_path, scenario):
    path = ROOT / "scenarios" / scenario
    header = tmp_path / "flight_params.h"
    assert main(["tune", str(path), "--flight", "--header", str(header)]) == 0
    text = header.read_text(encoding="utf-8")
    assert "static inline void osampc_flight_params(osa_params *p)" in text
    got = _dump(header, [("osa_params", "osampc_flight_params"),
                         ("osa_estimator_params", "osampc_flight_estimator_params")], tmp_path)
    # what the simulator holds when it flies osa-flight on this scenario
    flown, ctl = controllers.build("osa-flight", load_scenario(path))
    sim = Simulator(flown, 1, controller=ctl)
    ctl.install(sim)
    p = nat.ffi.buffer(nat.ffi.addressof(sim.controllers[0], "p"))[:]
    bundle = osa_estimator_params(flown)  # held: its field .paper does not keep it alive
    e = nat.ffi.buffer(nat.ffi.addressof(bundle.paper))[:]
    assert got == p + e
    # and the float build takes it as it is
    _dump(header, [("osa_params", "osampc_flight_params")], tmp_path, single=True)


def test_the_tuned_header_carries_the_weights_tune_prints(tmp_path, capsys):
    path = ROOT / "scenarios" / "paper-mission-feasible.toml"
    header = tmp_path / "tuned.h"
    assert main(["tune", str(path), "--poles", "yaw=-8+8j,-8-8j", "--header", str(header)]) == 0
    out = capsys.readouterr().out
    from osampc.params import osa_params
    from osampc.tune import parse_poles, tune
    sc = load_scenario(path)
    p = osa_params(sc)
    tune(sc, parse_poles(["yaw=-8+8j,-8-8j"])).apply(p)
    got = _dump(header, [("osa_params", "osampc_tuned_params")], tmp_path)
    assert got == nat.ffi.buffer(p)[:]
    assert f"{p.Qbar[4][4]:.6g}   (phi, theta, psi)" in out   # the yaw weight, as printed


def test_flight_with_poles_is_refused_and_writes_nothing(tmp_path, capsys):
    header = tmp_path / "never.h"
    rc = main(["tune", str(ROOT / "scenarios" / "paper-mission-feasible.toml"), "--flight",
               "--poles", "yaw=-8+8j,-8-8j", "--header", str(header)])
    assert rc != 0 and not header.exists()
    assert "--flight: osa-flight's poles are the LQR baseline's" in capsys.readouterr().err


def test_on_imu_and_position_the_header_carries_both_filters(tmp_path):
    """The sensing "imu+position" flies an attitude and a position filter (model.md §5b, §5c):
    the header has their parameters instead of the paper estimator's, as the simulator
    builds them."""
    base = ROOT / "scenarios" / "bench" / "payload-drop.toml"
    path = tmp_path / "imu.toml"
    # the plant steps at 1 ms here so that the IMU's 500 Hz default is a whole multiple
    text = base.read_text(encoding="utf-8")
    text = text.replace("[simulation]", "[simulation]\ndt_plant = 0.001", 1)
    path.write_text(text + '\n[sensing]\nmodel = "imu+position"\n', encoding="utf-8")
    header = tmp_path / "imu_flight.h"
    assert main(["tune", str(path), "--flight", "--header", str(header)]) == 0
    text = header.read_text(encoding="utf-8")
    assert "osampc_flight_estimator_params" not in text
    got = _dump(header, [("osa_att_params", "osampc_flight_attitude_filter_params"),
                         ("osa_posfilter_params", "osampc_flight_position_filter_params")],
                tmp_path)
    flown, _ = controllers.build("osa-flight", load_scenario(path))
    est = osa_estimator_params(flown)
    assert got == (nat.ffi.buffer(nat.ffi.addressof(est, "att"))[:]
                   + nat.ffi.buffer(nat.ffi.addressof(est, "position"))[:])


def test_the_crazyflie_header_is_current(tmp_path, monkeypatch):
    """firmware/crazyflie/src/osa_flight_params.h is committed (the firmware builds without
    Python) and is what `osampc tune --flight --header` makes of the scenario that states the
    Crazyflie: regenerate it when this fails (the command is in its first lines)."""
    committed = ROOT / "firmware" / "crazyflie" / "src" / "osa_flight_params.h"
    monkeypatch.chdir(ROOT)
    fresh = tmp_path / committed.name
    assert main(["tune", "scenarios/crazyflie-payload.toml", "--flight", "--header",
                 str(fresh)]) == 0
    assert fresh.read_text(encoding="utf-8") == committed.read_text(encoding="utf-8")
