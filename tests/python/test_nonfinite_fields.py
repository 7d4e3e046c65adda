"""Issue 14: TOML has nan and inf literals; every float field of a scenario and of a campaign
file rejects them in one line that names the field and says "must be finite" (not a range
that nan cannot fail honestly, such as "less than or equal to 100000").

The fields are not listed by hand: they are found by walking the pydantic models, so a float
field added later is tested too."""

from __future__ import annotations

import math
import typing
from pathlib import Path

import pytest
import tomli_w
from pydantic import BaseModel
from toml_paths import set_at

from osampc.campaign.spec import CampaignError, Choice, Fixed, Normal, TruncatedNormal, \
    Uniform, load_campaign
from osampc.scenario import Scenario, ScenarioError, load_scenario

NONFINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


def _leaves(ann) -> list:
    """The non-None types a field annotation can hold (Annotated and Optional unwrapped)."""
    if typing.get_origin(ann) is typing.Annotated:
        return _leaves(typing.get_args(ann)[0])
    if typing.get_origin(ann) in (typing.Union, getattr(__import__("types"), "UnionType")):
        return [t for a in typing.get_args(ann) for t in _leaves(a)]
    return [] if ann is type(None) else [ann]


def float_fields(model: type[BaseModel], path: tuple = ()):
    """(path, n): every float field under model, n = None for a scalar, else the length of
    the tuple whose element 0 is tested; path keys are names, and 0 for a list's element."""
    for name, info in model.model_fields.items():
        for leaf in _leaves(info.annotation):
            origin = typing.get_origin(leaf)
            if isinstance(leaf, type) and issubclass(leaf, BaseModel):
                yield from float_fields(leaf, path + (name,))
            elif origin is list and any(isinstance(a, type) and issubclass(a, BaseModel)
                                        for a in typing.get_args(leaf)):
                (item,) = typing.get_args(leaf)
                yield from float_fields(item, path + (name, 0))
            elif origin is tuple and float in [t for a in typing.get_args(leaf)
                                               for t in _leaves(a)]:
                yield path + (name,), len(typing.get_args(leaf))
            elif origin is list and float in [t for a in typing.get_args(leaf)
                                              for t in _leaves(a)]:
                yield path + (name,), 1
            elif leaf is float:
                yield path + (name,), None


def _shown(path: tuple, n) -> str:
    text = ".".join(f"[{k}]" if isinstance(k, int) else k for k in path).replace(".[", "[")
    return text + ("[0]" if n is not None else "")


def _with(data: dict, path: tuple, value) -> dict:
    """A deep copy of data with value at path (lists of one element created as needed)."""
    import copy  # noqa: PLC0415

    data = copy.deepcopy(data)
    set_at(data, path, value)
    return data


SCENARIO_FIELDS = list(dict.fromkeys(float_fields(Scenario)))
MINIMAL = {"setpoints": [{"t": 0.0}]}


def test_the_walk_finds_the_float_fields():
    shown = {_shown(p, n) for p, n in SCENARIO_FIELDS}
    for expected in ("simulation.duration", "vehicle.mass", "vehicle.inertia[0]",
                     "controller.U_max[0]", "controller.altitude.integral_limit",
                     "wind.gust_amplitude[0]", "noise.sigma", "setpoints[0].t",
                     "model.mass", "payload.weight_N"):
        assert expected in shown
    assert len(shown) >= 60


@pytest.mark.parametrize("literal", NONFINITE)
@pytest.mark.parametrize("path, n", SCENARIO_FIELDS, ids=[_shown(p, n) for p, n in SCENARIO_FIELDS])
def test_a_nonfinite_scenario_field_says_must_be_finite(tmp_path, path, n, literal):
    value = NONFINITE[literal]
    data = _with(MINIMAL, path, value if n is None else [value] + [1.0] * (n - 1))
    file = tmp_path / "s.toml"
    file.write_text(tomli_w.dumps(data))
    assert f"= {literal}" in file.read_text() or f"{literal}," in file.read_text()
    with pytest.raises(ScenarioError) as exc:
        load_scenario(file)
    assert exc.value.problems == [f"{_shown(path, n)}: must be finite (got {value!r})"]


# Campaign files: every float field of each distribution, in the file's first parameter.
VALID = {"low": 0.0, "high": 1.0}
CAMPAIGN_FIELDS = [(m, p, n) for m in (Fixed, Uniform, Normal, TruncatedNormal, Choice)
                   for p, n in float_fields(m)]


def _campaign_text(model, field: str, n, value) -> str:
    tag = typing.get_args(model.model_fields["distribution"].annotation)[0]
    parameter = {"path": "payload.weight_N", "distribution": tag}
    for name, fn in float_fields(model):
        parameter[name[0]] = VALID.get(name[0], 0.5) if fn is None else [0.5]
    parameter[field] = value if n is None else [value]
    base = (Path("scenarios") / "paper-mission-feasible.toml").resolve()
    return tomli_w.dumps({"base": str(base), "draws": 2, "seed": 1,
                          "controllers": ["osa"], "parameter": [parameter]})


@pytest.mark.parametrize("literal", NONFINITE)
@pytest.mark.parametrize("model, path, n", CAMPAIGN_FIELDS,
                         ids=[f"{m.__name__}.{_shown(p, n)}" for m, p, n in CAMPAIGN_FIELDS])
def test_a_nonfinite_campaign_field_says_must_be_finite(tmp_path, model, path, n, literal):
    value = NONFINITE[literal]
    file = tmp_path / "c.toml"
    file.write_text(_campaign_text(model, path[0], n, value))
    assert literal in file.read_text()
    with pytest.raises(CampaignError) as exc:
        load_campaign(file)
    shown = f"parameter[0].{path[0]}" + ("[0]" if n is not None else "")
    assert exc.value.problems == [f"{shown}: must be finite (got {value!r})"]


def test_the_campaign_walk_covers_every_distribution_parameter():
    names = {f"{m.__name__}.{p[0]}" for m, p, _ in CAMPAIGN_FIELDS}
    assert names == {"Fixed.value", "Uniform.low", "Uniform.high", "Normal.mean", "Normal.std",
                     "TruncatedNormal.mean", "TruncatedNormal.std", "TruncatedNormal.low",
                     "TruncatedNormal.high", "Choice.values"}
