"""The LQR gains of the installed package outside the source tree (no baselines/gains/ to
read): the C library's K, which is the gains file's, so lqr, lqr-flight, osa-flight (its
tuning targets the LQR's poles) and `osampc tune` fly the same numbers from any working
directory, and need neither the design's fits nor python-control (a test dependency only)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from osampc.baselines import lqr

ROOT = Path(__file__).resolve().parents[2]
GAINS = ROOT / "baselines" / "gains" / "lqr.toml"
SCENARIO = ROOT / "scenarios" / "flight" / "mission-tight.toml"

# python-control made unimportable, as in an install without the test extra
NO_CONTROL = "import sys; sys.modules['control'] = None; from osampc.cli import main; " \
             "sys.exit(main(sys.argv[1:]))"


def test_library_gains_are_the_gains_file():
    """baselines/src/lqr_gains.h (compiled in) holds the gains file's K bit for bit."""
    from_file = lqr.load_gains(GAINS)["K"]
    from_library = lqr.load_gains(ROOT / "no-such-dir" / "lqr.toml")["K"]
    assert from_library.shape == (4, 13)
    assert np.array_equal(from_library, from_file)


def _osampc(cwd: Path, *args: str, block_control: bool = False) -> subprocess.CompletedProcess:
    code = NO_CONTROL if block_control else "import sys; from osampc.cli import main; " \
                                             "sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("controller", ["lqr", "osa-flight"])
def test_outside_the_tree_the_same_run_without_python_control(tmp_path, controller):
    """From a directory without baselines/gains/ and without python-control, the run is the
    one from the source tree, byte for byte (it was not: the fallback redesigned K, which
    takes seconds, needs python-control and moves K by 6e-9)."""
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    outside = _osampc(elsewhere, "run", str(SCENARIO), "--controller", controller, "--out",
                      str(tmp_path / "outside"), block_control=True)
    assert outside.returncode == 0, outside.stderr
    inside = _osampc(ROOT, "run", str(SCENARIO), "--controller", controller, "--out",
                     str(tmp_path / "inside"))
    assert inside.returncode == 0, inside.stderr
    assert (tmp_path / "outside" / "timeseries.csv").read_bytes() == \
        (tmp_path / "inside" / "timeseries.csv").read_bytes()


def test_tune_outside_the_tree_without_python_control(tmp_path):
    """`osampc tune` (default target: the LQR's poles) prints the same table from anywhere."""
    outside = _osampc(tmp_path, "tune", str(SCENARIO), block_control=True)
    inside = _osampc(ROOT, "tune", str(SCENARIO))
    assert outside.returncode == 0 and inside.returncode == 0, outside.stderr + inside.stderr
    assert outside.stdout == inside.stdout

