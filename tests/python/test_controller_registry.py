"""The controller registry (osampc.controllers): one name, one controller, everywhere; the
lists in README.md and docs/benchmarks.md are the registry's."""

import re
from pathlib import Path

import pytest

from osampc import controllers
from osampc.scenario import load_scenario
from osampc.simulate import OsaControl, PythonController

ROOT = Path(__file__).resolve().parents[2]


def _between(text: str, begin: str, end: str) -> str:
    return text[text.index(begin) + len(begin):text.index(end)].strip()


def test_readme_lists_the_registry():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = _between(readme, "<!-- controllers: begin -->", "<!-- controllers: end -->")
    assert block == controllers.markdown_table()


def test_benchmarks_doc_lists_the_benchmark_set():
    doc = (ROOT / "docs" / "benchmarks.md").read_text(encoding="utf-8")
    assert controllers.markdown_table(controllers.BENCHMARK) in doc
    names = re.findall(r"^### (\S+)", doc, flags=re.M)  # scenarios of the table
    assert names
    for s in names:
        section = doc[doc.index(f"### {s}\n"):]
        section = section[:section.find("\n### ", 1)] if "\n### " in section[1:] else section
        rows = re.findall(r"^\| (\S+) \| (?:ok|failed|n/a)", section, flags=re.M)
        assert rows == list(controllers.BENCHMARK), s


def test_every_name_means_one_law():
    sc = load_scenario(ROOT / "scenarios" / "heavy-lateral-rotor.toml")  # law 2b, rotor mode
    assert sc.controller.constraints == "rotor" and sc.controller.altitude.integral
    expect = {"osa": (False, "box"), "osa-integral": (True, "box"), "osa-rotor": (True, "rotor")}
    for name, (integral, constraints) in expect.items():
        sc2, ctl = controllers.build(name, sc)
        assert isinstance(ctl, OsaControl)
        assert (sc2.controller.altitude.integral, sc2.controller.constraints) == (integral, constraints)
    own, ctl = controllers.build(controllers.SCENARIO, sc)
    assert own is sc and ctl is None  # simulate's default: the file's own controller
    for name in ("pid", "se3", "se3-integral", "lqr"):
        sc2, ctl = controllers.build(name, sc)
        assert sc2 is sc and ctl.name == name and controllers.spec(name).loop == controllers.C_LOOP
    _, nmpc = controllers.build("nmpc", sc)
    assert isinstance(nmpc, PythonController) and controllers.spec("nmpc").loop == controllers.PYTHON_LOOP


def test_benchmark_set_and_unknown_names():
    assert controllers.BENCHMARK == tuple(n for n in controllers.NAMES if n != "scenario")
    assert set(controllers.OSA_FAMILY) < set(controllers.BENCHMARK)
    with pytest.raises(controllers.UnknownControllerError, match="unknown controller 'mpc'"):
        controllers.spec("mpc")
