"""Issue 14, the scenario-to-params path through the binding, fuzzed field by field: a
scenario whose fields hold random values of their own type (a float field any finite
float or int, often near its default or inside its range, a bool field a bool, a choice
one of its choices, a tuple field a list of its length) gives either a validation error
of one-line problems, or a Scenario whose osa_params (osampc.params, through _native)
osa_params_check accepts, or a one-line ParamsError naming the field group; and what
osa_params accepts, osa_sim_init accepts too (Simulator). Never another exception.

The fields are not listed by hand: they are found by walking the pydantic models (as in
test_nonfinite_fields.py), so a field added later is fuzzed too. The scenario is built
as the dict TOML gives (lists, ints, floats); arbitrary bytes as the file itself are
test_cli_errors.py's."""

from __future__ import annotations

import copy
import math
import tomllib
import types
import typing
from pathlib import Path

from hypothesis import event, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel
import pytest
from sizes import scaled
from toml_paths import set_at

from osampc import _native as nat
from osampc.errors import OsampcError
from osampc.params import ParamsError, osa_params
from osampc.scenario import Scenario, ScenarioError, parse_scenario
from osampc.simulate import Simulator

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
# Bases: the schema's defaults, the paper's plant in box mode, the rigid plant in rotor mode.
BASES = [{"setpoints": [{"t": 0.0}]}] + [
    tomllib.loads((SCENARIOS / name).read_text(encoding="utf-8"))
    for name in ("paper-mission-feasible.toml", "heavy-lateral-rotor.toml")]


def _bounds(meta) -> tuple[float | None, float | None, bool, bool]:
    """(low, high, low excluded, high excluded) from a field's annotated_types metadata."""
    lo = hi = None
    lo_open = hi_open = False
    for m in meta:
        for name, is_low, is_open in (("gt", True, True), ("ge", True, False),
                                      ("lt", False, True), ("le", False, False)):
            v = getattr(m, name, None)
            if v is None:
                continue
            if is_low:
                lo, lo_open = float(v), is_open
            else:
                hi, hi_open = float(v), is_open
    return lo, hi, lo_open, hi_open


def _float(meta, default) -> st.SearchStrategy:
    lo, hi, lo_open, hi_open = _bounds(meta)
    inside = st.floats(min_value=lo, max_value=hi, exclude_min=lo_open and lo is not None,
                       exclude_max=hi_open and hi is not None, allow_nan=False,
                       allow_infinity=False)
    near = [inside]
    if isinstance(default, (int, float)) and default and math.isfinite(default):
        # the default scaled by 2^k: realistic vehicles and gains, most of them accepted
        near.append(st.integers(-60, 60).map(lambda k: math.ldexp(float(default), k)))
    extremes = st.sampled_from([0.0, -0.0, 5e-324, 2.2250738585072014e-308, 1e-300, -1.0, 1.0,
                                1e300, -1e300, 1.7976931348623157e308])
    return st.one_of(*near, inside, extremes, st.floats(allow_nan=False, allow_infinity=False),
                     st.integers(-10, 10))


def _leaves(ann) -> list:
    """The non-None members of a field annotation (Optional unwrapped)."""
    if typing.get_origin(ann) in (typing.Union, types.UnionType):
        return [t for a in typing.get_args(ann) for t in _leaves(a)]
    return [] if ann is type(None) else [ann]


def _metadata(ann) -> tuple[object, list]:
    """(the bare type, its range metadata) of a possibly Annotated type."""
    if typing.get_origin(ann) is typing.Annotated:
        base, *extra = typing.get_args(ann)
        meta = []
        for m in extra:
            meta += list(getattr(m, "metadata", [m]))
        return base, meta
    return ann, []


def _value(ann, meta, default) -> st.SearchStrategy | None:
    ann, more = _metadata(ann)
    meta = meta + more
    origin = typing.get_origin(ann)
    if ann is float:
        return _float(meta, default)
    if ann is bool:
        return st.booleans()
    if ann is int:
        lo, hi, _, _ = _bounds(meta)
        return st.one_of(st.integers(int(lo) if lo is not None else -2**63,
                                     int(hi) if hi is not None else 2**63 - 1),
                         st.integers(-2**63, 2**63 - 1))
    if ann is str:
        return st.text(max_size=12)
    if origin is typing.Literal:
        return st.sampled_from(typing.get_args(ann))
    if origin is tuple:
        items = [_value(a, [], d) for a, d in
                 zip(typing.get_args(ann), default if isinstance(default, tuple)
                     else [None] * len(typing.get_args(ann)))]
        return st.tuples(*items).map(list)
    return None


def scenario_fields(model: type[BaseModel], path: tuple = ()):
    """(path, strategy) for every leaf field under model; 0 in a path is a list's element."""
    for name, info in model.model_fields.items():
        for leaf in _leaves(info.annotation):
            bare, meta = _metadata(leaf)
            origin = typing.get_origin(bare)
            if isinstance(bare, type) and issubclass(bare, BaseModel):
                yield from scenario_fields(bare, path + (name,))
            elif origin is list:
                (item,) = typing.get_args(bare)
                if isinstance(item, type) and issubclass(item, BaseModel):
                    yield from scenario_fields(item, path + (name, 0))
            else:
                strategy = _value(leaf, list(info.metadata) + meta, info.default)
                assert strategy is not None, f"no strategy for {path + (name,)}: {leaf}"
                yield path + (name,), strategy


FIELDS = list(scenario_fields(Scenario))


def test_the_walk_finds_every_kind_of_field():
    paths = {".".join(map(str, p)) for p, _ in FIELDS}
    for expected in ("vehicle.mass", "vehicle.inertia", "vehicle.layout", "controller.constraints",
                     "controller.U_max", "controller.altitude.integral", "simulation.seed",
                     "simulation.plant", "wind.model", "setpoints.0.t", "model.thrust_factor",
                     "sensing.position.preset", "estimator.enabled", "name"):
        assert expected in paths
    assert len(FIELDS) >= 90


@settings(max_examples=scaled(400), deadline=None)
@given(data=st.data())
def test_random_field_values_give_params_or_one_line_errors(data):
    base = data.draw(st.sampled_from(range(len(BASES))), label="base")
    scenario = copy.deepcopy(BASES[base])
    chosen = data.draw(st.lists(st.sampled_from(range(len(FIELDS))), min_size=1, max_size=6,
                                unique=True), label="fields")
    for k in chosen:
        path, strategy = FIELDS[k]
        set_at(scenario, path, data.draw(strategy, label=".".join(map(str, path))))

    try:
        sc = parse_scenario(scenario, "<fuzz>")
    except ScenarioError as exc:
        assert exc.problems, "a ScenarioError with no problem"
        for problem in exc.problems:
            assert problem and "\n" not in problem, repr(problem)
        event("validation error")
        return
    try:
        params = osa_params(sc)
    except ParamsError as exc:
        assert "\n" not in str(exc) and "osa_params_check returned" in str(exc), str(exc)
        event("osa_params_check refused")
        return
    assert nat.params_check(params) is None
    try:
        Simulator(sc, 1)
    except OsampcError as exc:  # pragma: no cover - a failure names what the schema missed
        raise AssertionError(f"validated scenario refused by the simulator: {exc}") from None
    event("accepted")


# Gaps this test found (scenario.py bounds them now, MAX_STEPS_PER_PERIOD): a subnormal
# dt_plant made dt_control / dt_plant infinite (OverflowError in the validator); 1.2e-38
# passed and overflowed the C int of plant steps in the Simulator; a subnormal imu_rate
# made rate * dt_plant zero (ZeroDivisionError).
@pytest.mark.parametrize("tables, field", [
    ({"simulation": {"dt_plant": 5e-324}}, "dt_plant"),
    ({"simulation": {"dt_plant": 1.175494351e-38}}, "dt_plant"),
    ({"sensing": {"model": "imu+position", "imu_rate": 5e-324}}, "sensing.imu_rate"),
], ids=["dt_plant-5e-324", "dt_plant-1.2e-38", "imu_rate-5e-324"])
def test_tiny_periods_are_validation_errors(tables, field):
    with pytest.raises(ScenarioError) as exc:
        parse_scenario({**tables, "setpoints": [{"t": 0.0}]}, "<tiny period>")
    (problem,) = exc.value.problems
    assert field in problem and "\n" not in problem, problem
