"""No silent NaN (issue 15): a run whose vehicle leaves the simulator's envelope
is stopped there; `osampc run` says so in one line naming the likely cause,
exits non-zero, records the fault in summary.json and logs only finite values."""

from __future__ import annotations

import json

import numpy as np

from osampc.cli import EXIT_FAILURE, main

# The paper plant stepped at 0.5 s: the attitude loop (poles near -10 +- 10j rad/s)
# is far too fast for RK4 at that step, so its rates diverge.
DIVERGING = """
name = "diverging"
[simulation]
plant = "paper"
duration = 20.0
dt_plant = 0.5
dt_control = 0.5
ground = false
[vehicle]
initial_position = [0.0, 0.0, 5.0]
[[setpoints]]
t = 0.0
x = 3.0
y = -2.0
z = 5.0
yaw = 1.0
"""


def test_a_diverging_run_is_stopped_and_reported(tmp_path, capsys):
    path = tmp_path / "diverging.toml"
    path.write_text(DIVERGING)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == EXIT_FAILURE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "stopped at t = " in err[0] and "dt_plant" in err[0], err
    faults = json.loads((out / "summary.json").read_text())["faults"]
    assert len(faults) == 1 and faults[0]["kind"] == "rate" and 0 < faults[0]["time_s"] < 20
    data = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    assert all(np.all(np.isfinite(data[name])) for name in data.dtype.names)


def test_a_sound_run_has_no_fault(tmp_path):
    path = tmp_path / "sound.toml"
    path.write_text(DIVERGING.replace("0.5", "0.01").replace('"diverging"', '"sound"'))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["faults"] == []
