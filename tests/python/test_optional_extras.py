"""What needs an optional part of the package says so in one line, naming the packages and
the extra that brings them, without an internal error: the NMPC baseline (CasADi and
python-control, the test extra), `osampc campaign` and `campaign-report` (pyarrow and tomli-w;
Dask with a Dask scheduler: the campaign extra). Each run blocks the package as if it were not
installed."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "flight" / "thrust-saturating.toml"
CAMPAIGN = ROOT / "campaigns" / "flight-thrust-saturating.toml"


def _osampc_without(missing: str, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    code = f"import sys; sys.modules[{missing!r}] = None; from osampc.cli import main; " \
           "sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("missing", ["casadi", "control"])
def test_nmpc_without_its_packages_says_so(tmp_path, missing):
    run = _osampc_without(missing, tmp_path, "run", str(SCENARIO), "--controller", "nmpc",
                          "--out", str(tmp_path / "out"))
    assert run.returncode == 1
    assert "nmpc needs CasADi and python-control" in run.stderr, run.stderr
    assert "internal error" not in run.stderr


def test_compare_prints_the_unavailable_controller_as_text(tmp_path):
    """The n/a line keeps "osampc[test]" (it is text, not rich markup), and a scenario where
    nothing flew gets no plot."""
    run = _osampc_without("casadi", tmp_path, "compare", "--scenarios", str(SCENARIO),
                          "--controllers", "nmpc", "--out", str(tmp_path / "cmp"))
    assert run.returncode == 1
    assert "n/a: nmpc needs CasADi" in run.stdout and "pip install 'osampc[test]'" in run.stdout, \
        run.stdout
    # nothing flew: no empty overlay plot (and no matplotlib warning about its legend)
    assert not list((tmp_path / "cmp").glob("*.png"))
    assert "Warning" not in run.stderr, run.stderr


@pytest.mark.parametrize("missing, args", [
    ("pyarrow", ()),
    ("tomli_w", ()),  # the report's worst runs: it failed after the whole campaign had run
    ("distributed", ("--scheduler", "local")),
])
def test_campaign_without_the_campaign_extra_says_so(tmp_path, missing, args):
    out = tmp_path / "camp"
    run = _osampc_without(missing, tmp_path, "campaign", str(CAMPAIGN), "--out", str(out),
                          "--runs", "2", *args)
    assert run.returncode == 1
    assert "osampc campaign needs" in run.stderr and missing in run.stderr, run.stderr
    assert "pip install 'osampc[campaign]'" in run.stderr
    assert "internal error" not in run.stderr
    assert not out.exists()  # nothing started


@pytest.mark.parametrize("missing", ["pyarrow", "tomli_w"])
def test_campaign_report_without_the_campaign_extra_says_so(tmp_path, missing):
    run = _osampc_without(missing, tmp_path, "campaign-report", str(tmp_path))
    assert run.returncode == 1
    assert "osampc campaign-report needs" in run.stderr and missing in run.stderr, run.stderr
    assert "pip install 'osampc[campaign]'" in run.stderr
    assert "internal error" not in run.stderr
