"""Dotted paths into a scenario's TOML tables."""

from __future__ import annotations

import copy


def scenario_with(base: dict, params: dict[str, object]) -> dict:
    """The base scenario's TOML dict with each dotted path set to its value."""
    doc = copy.deepcopy(base)
    for path, value in params.items():
        *tables, key = path.split(".")
        node = doc
        for t in tables:
            node = node.setdefault(t, {})
        node[key] = value
    return doc
