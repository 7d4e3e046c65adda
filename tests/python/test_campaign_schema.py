"""Campaign files: strict validation with errors that name the field; dotted paths
against the Scenario schema; scenario_with; draws from (seed, run) alone."""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from osampc.campaign.draws import draw, noise_seed, scenario_of
from osampc.campaign.parameters import PathError, check_path, scenario_with
from osampc.campaign.spec import CampaignError, load_campaign, parse_campaign
from osampc.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "scenarios" / "bench" / "payload-drop.toml"

HEAD = f'''base = "{BASE}"
draws = 50
seed = 7
controllers = ["osa-integral", "pid"]
'''


def campaign(text: str, tmp_path: Path):
    path = tmp_path / "c.toml"
    path.write_text(HEAD + text, encoding="utf-8")
    return load_campaign(path)


def problems(text: str, tmp_path: Path) -> list[str]:
    with pytest.raises(CampaignError) as exc:
        campaign(text, tmp_path)
    return exc.value.problems


def test_shipped_campaigns_load():
    for path in sorted((ROOT / "campaigns").glob("*.toml")):
        c = load_campaign(path)
        sc = scenario_of(c, draw(c, 0))
        # every shipped campaign draws something: a parameter, or only the noise seed
        # (then the base must have noise for the seed to change a run)
        assert c.spec.parameter or max(sc.noise.sigmas()) > 0, path


def test_defaults(tmp_path):
    c = campaign("", tmp_path)
    assert c.spec.reference_controller == "osa-integral"
    assert c.spec.chunk >= 1 and c.spec.parameter == []


@pytest.mark.parametrize("text,needle", [
    ('bogus = 1\n', "bogus: unknown key"),
    ('chunk = "10"\n', "chunk: Input should be a valid integer"),
    ('chunk = true\n', "chunk: Input should be a valid integer"),
    ('reference = "lqr"\n', "reference 'lqr' is not one of the controllers"),
    ('[[parameter]]\npath = "vehicle.mas"\ndistribution = "fixed"\nvalue = 1.0\n',
     "parameter[0].path: 'vehicle.mas': vehicle has no field 'mas'"),
    ('[[parameter]]\npath = "vehicle.inertia"\ndistribution = "fixed"\nvalue = 1.0\n',
     "inertia is a list; name one element"),
    ('[[parameter]]\npath = "vehicle.inertia[3]"\ndistribution = "fixed"\nvalue = 1.0\n',
     "inertia has 3 elements"),
    ('[[parameter]]\npath = "controller.altitude.integral"\ndistribution = "fixed"\nvalue = 1.0\n',
     "not a numeric (float) field"),
    ('[[parameter]]\npath = "payload.weight_N"\ndistribution = "uniform"\nlow = 5.0\nhigh = 4.0\n',
     "low (5.0) must be < high (4.0)"),
    ('[[parameter]]\npath = "payload.weight_N"\ndistribution = "uniform"\nlow = "4"\nhigh = 8.0\n',
     "parameter[0].low: Input should be a valid number"),
    ('[[parameter]]\npath = "payload.weight_N"\ndistribution = "uniform"\nlow = true\nhigh = 8.0\n',
     "parameter[0].low: Input should be a valid number"),
    ('[[parameter]]\npath = "payload.weight_N"\ndistribution = "normal"\nmean = 1.0\nstd = 0.0\n',
     "parameter[0].std: Input should be greater than 0"),
    ('[[parameter]]\npath = "payload.weight_N"\ndistribution = "gamma"\n', "parameter[0]"),
])
def test_errors_name_the_field(tmp_path, text, needle):
    lines = problems(text, tmp_path)
    assert any(needle in line for line in lines), lines


def test_unknown_controller(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(HEAD.replace('"pid"', '"nmpc"'), encoding="utf-8")
    with pytest.raises(CampaignError) as exc:
        load_campaign(path)
    assert "unknown controller(s) ['nmpc']" in exc.value.problems[0]


def test_a_draw_that_gives_an_invalid_scenario_names_the_run(tmp_path):
    c = campaign('[[parameter]]\npath = "vehicle.mass"\ndistribution = "normal"\n'
                 'mean = 0.1\nstd = 1.0\n', tmp_path)
    bad = next(r for r in range(c.draws) if draw(c, r).params["vehicle.mass"] <= 0)
    with pytest.raises(CampaignError) as exc:
        scenario_of(c, draw(c, bad))
    assert f"run {bad}" in exc.value.problems[0] and "vehicle.mass" in exc.value.problems[0]


def test_paths():
    for ok in ("payload.weight_N", "vehicle.inertia[2]", "wind.turbulence_sigma[0]",
               "setpoints[1].z", "controller.U_max[0]", "noise.sigma", "model.mass"):
        check_path(ok)
    for bad in ("payload", "payload.kind", "simulation.seed", "setpoints.z", "x..y", "vehicle.mass[0]"):
        with pytest.raises(PathError):
            check_path(bad)


def test_scenario_with_sets_and_pins_the_model():
    base = tomllib.loads(BASE.read_text(encoding="utf-8"))
    before = repr(base)
    data = scenario_with(base, {"vehicle.mass": 0.8, "vehicle.inertia[1]": 0.01,
                                "vehicle.omega_max": 300.0, "payload.weight_N": 5.0,
                                "setpoints[0].z": 3.0, "wind.scale": 1.5})
    assert repr(base) == before                      # the base is not changed
    sc = parse_scenario(data)
    assert sc.vehicle.mass == 0.8 and sc.vehicle.inertia == (7.5e-3, 0.01, 13.3e-3)
    assert sc.payload.weight_N == 5.0 and sc.setpoints[0].z == 3.0 and sc.wind.scale == 1.5
    # the controller keeps believing the base vehicle (payload-drop gives no [model])
    assert sc.model_value("mass") == 0.65 and sc.model_value("inertia") == (7.5e-3, 7.5e-3, 13.3e-3)
    assert sc.controller.omega_max == 346.2 and sc.vehicle.omega_max == 300.0
    with pytest.raises(PathError, match="setpoints has 1 items"):
        scenario_with(base, {"setpoints[1].z": 1.0})


def test_draws_depend_on_seed_and_run_only(tmp_path):
    text = ('[[parameter]]\npath = "payload.weight_N"\ndistribution = "truncated_normal"\n'
            'mean = 6.0\nstd = 2.0\nlow = 4.0\nhigh = 7.0\n'
            '[[parameter]]\npath = "vehicle.mass"\ndistribution = "choice"\nvalues = [0.6, 0.7]\n'
            '[[parameter]]\npath = "wind.scale"\ndistribution = "fixed"\nvalue = 0.5\n')
    c = campaign(text, tmp_path)
    more = c.with_draws(5000)
    draws = [draw(more, r) for r in range(5000)]
    assert [draw(c, r) for r in range(c.draws)] == draws[:c.draws]
    w = np.array([d.params["payload.weight_N"] for d in draws])
    assert w.min() >= 4.0 and w.max() <= 7.0
    # truncated normal on [4, 7] of N(6, 2): its mean, from scipy's closed form
    from scipy.stats import truncnorm
    assert w.mean() == pytest.approx(truncnorm.mean(-1.0, 0.5, loc=6.0, scale=2.0), abs=0.03)
    m = [d.params["vehicle.mass"] for d in draws]
    assert set(m) == {0.6, 0.7} and abs(m.count(0.6) / 5000 - 0.5) < 0.03
    assert {d.params["wind.scale"] for d in draws} == {0.5}
    seeds = [d.seed for d in draws]
    assert len(set(seeds)) == len(seeds) and seeds[3] == noise_seed(7, 3)
    other = parse_campaign(c.text.replace("seed = 7", "seed = 8"), c.source)
    assert draw(other, 0) != draw(c, 0)


def test_uniform_and_normal_statistics(tmp_path):
    c = campaign('[[parameter]]\npath = "payload.weight_N"\ndistribution = "uniform"\n'
                 'low = 4.0\nhigh = 8.0\n'
                 '[[parameter]]\npath = "vehicle.mass"\ndistribution = "normal"\n'
                 'mean = 0.65\nstd = 0.05\n', tmp_path).with_draws(4000)
    d = [draw(c, r) for r in range(c.draws)]
    u = np.array([x.params["payload.weight_N"] for x in d])
    n = np.array([x.params["vehicle.mass"] for x in d])
    assert u.min() >= 4.0 and u.max() < 8.0 and u.mean() == pytest.approx(6.0, abs=0.06)
    assert n.mean() == pytest.approx(0.65, abs=0.003) and n.std() == pytest.approx(0.05, rel=0.05)
    assert not any(math.isnan(x) for x in u)


def test_readme_lists_the_shipped_campaigns_as_they_are():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    begin, end = "<!-- campaigns: begin -->", "<!-- campaigns: end -->"
    block = readme[readme.index(begin) + len(begin):readme.index(end)].strip()
    from osampc.campaign.catalogue import markdown_table
    table = markdown_table(ROOT / "campaigns")
    assert block == table
    assert table.count("\n| `campaigns/") == len(list((ROOT / "campaigns").glob("*.toml")))
