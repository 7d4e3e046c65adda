"""Dotted paths into a scenario: checking them against the Scenario schema and
setting drawn values into a scenario's TOML dict.

A path names one numeric (float) field: tables by name, tuple elements and
list items by [index]: ``payload.weight_N``, ``vehicle.inertia[2]``,
``wind.turbulence_sigma[0]``, ``setpoints[1].z``.

Drawing the true vehicle does not tell the controller: where the controller's
belief defaults to the true vehicle ([model] fields, controller.omega_min/max)
and the base scenario leaves it to that default, scenario_with pins it to the
base vehicle's value. A drawn mass is then a mass the controller does not know
(docs/decisions.md, "Campaigns: the controller keeps the nominal model").
"""

from __future__ import annotations

import re
import types
import typing
from dataclasses import dataclass

from pydantic import BaseModel

from ..scenario import Controller, Scenario, Vehicle, VehicleModel

_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")

# Controller-side fields that default to the [vehicle] field of the same name.
FOLLOWS_VEHICLE = {
    "model": tuple(VehicleModel.model_fields),
    "controller": tuple(f for f in Controller.model_fields if f in Vehicle.model_fields),
}

# Paths that only reach params.osa_sim_vehicle (the true plant, the payload, the wind
# scale) or the per-run metrics (payload.delivery_tolerance): they may differ between
# the vehicles of one C call. Every other path lives in the simulator config or the
# controller and forces a chunk of its own per distinct value.
PER_VEHICLE_PREFIXES = ("vehicle.", "payload.", "wind.scale")


class PathError(ValueError):
    """A dotted path that names no numeric scenario field."""


@dataclass(frozen=True)
class Step:
    name: str
    index: int | None


def parse_path(path: str) -> list[Step]:
    steps = []
    for seg in path.split("."):
        m = _SEGMENT.match(seg)
        if not m:
            raise PathError(f"{path!r}: {seg!r} is not a field name or name[index]")
        steps.append(Step(m.group(1), None if m.group(2) is None else int(m.group(2))))
    return steps


def _strip_optional(ann):
    """X | None -> X; Annotated[X, ...] -> X."""
    while True:
        origin = typing.get_origin(ann)
        if origin is typing.Annotated:
            ann = typing.get_args(ann)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(ann) if a is not type(None)]
            if len(args) != 1:
                return ann
            ann = args[0]
        else:
            return ann


def check_path(path: str) -> None:
    """Raises PathError unless path names a float field of the Scenario schema."""
    model: typing.Any = Scenario
    steps = parse_path(path)
    for k, step in enumerate(steps):
        where = ".".join(s.name for s in steps[:k]) or "the scenario"
        if not (isinstance(model, type) and issubclass(model, BaseModel)):
            raise PathError(f"{path!r}: {where} has no fields")
        if step.name not in model.model_fields:
            raise PathError(f"{path!r}: {where} has no field {step.name!r} "
                            f"(fields: {', '.join(model.model_fields)})")
        ann = _strip_optional(model.model_fields[step.name].annotation)
        origin = typing.get_origin(ann)
        if origin in (tuple, list):
            if step.index is None:
                raise PathError(f"{path!r}: {step.name} is a list; name one element, "
                                f"{step.name}[index]")
            args = typing.get_args(ann)
            if origin is tuple and step.index >= len(args):
                raise PathError(f"{path!r}: {step.name} has {len(args)} elements")
            ann = _strip_optional(args[0] if origin is list else args[step.index])
        elif step.index is not None:
            raise PathError(f"{path!r}: {step.name} is not a list")
        model = ann
    if model is not float:
        raise PathError(f"{path!r}: not a numeric (float) field")


def is_per_vehicle(path: str) -> bool:
    return any(path == p or path.startswith(p) for p in PER_VEHICLE_PREFIXES)


def _default_of(model: type[BaseModel], name: str):
    """The schema default of model.name as TOML would hold it (tuples as lists)."""
    value = model.model_fields[name].default
    return list(value) if isinstance(value, tuple) else value


def _model_at(steps: list[Step]) -> typing.Any:
    model: typing.Any = Scenario
    for step in steps:
        ann = _strip_optional(model.model_fields[step.name].annotation)
        if typing.get_origin(ann) in (tuple, list):
            args = typing.get_args(ann)
            ann = _strip_optional(args[0] if typing.get_origin(ann) is list else args[step.index])
        model = ann
    return model


def _set(data: dict, path: str, value) -> None:
    steps = parse_path(path)
    node = data
    for k, step in enumerate(steps):
        last = k == len(steps) - 1
        holder = _model_at(steps[:k])
        if step.index is None:
            if last:
                node[step.name] = value
            else:
                node = node.setdefault(step.name, {})
            continue
        if step.name not in node:
            default = _default_of(holder, step.name)
            if default is None:
                raise PathError(f"{path!r}: {step.name} is not set in the base scenario; "
                                "set it there to draw one of its elements")
            node[step.name] = default
        seq = node[step.name]
        if step.index >= len(seq):
            raise PathError(f"{path!r}: the base scenario's {step.name} has {len(seq)} items")
        if last:
            seq[step.index] = value
        else:
            node = seq[step.index]


def _vehicle_value(base: dict, name: str):
    value = base.get("vehicle", {}).get(name)
    return _default_of(Vehicle, name) if value is None else _copy_toml(value)


def _copy_toml(value):
    """A copy of TOML data (tables, arrays, immutable scalars): copy.deepcopy's result at a
    fifth of its cost, which every drawn run pays twice (chunks.py)."""
    if isinstance(value, dict):
        return {k: _copy_toml(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy_toml(v) for v in value]
    return value


def scenario_with(base: dict, params: dict[str, object]) -> dict:
    """The base scenario's TOML dict with each params[path] set (a new dict; base is
    not changed). Controller fields that default to a drawn [vehicle] field are pinned
    to the base vehicle's value (module docstring)."""
    data = _copy_toml(base)
    for path, value in params.items():
        steps = parse_path(path)
        if steps[0].name == "vehicle" and len(steps) >= 2:
            field = steps[1].name
            for table, fields in FOLLOWS_VEHICLE.items():
                if field in fields and data.get(table, {}).get(field) is None:
                    data.setdefault(table, {})[field] = _vehicle_value(base, field)
        _set(data, path, value)
    return data
