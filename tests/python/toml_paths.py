"""Setting a value at a field's path in scenario TOML data, for the tests that walk the
models (test_nonfinite_fields.py, test_scenario_params_fuzz.py)."""

from __future__ import annotations


def set_at(data: dict, path: tuple, value) -> None:
    """data[path[0]][path[1]]... = value in place; a path step that is an int indexes a
    list; missing tables and one-element lists of tables are created on the way."""
    node = data
    for key, nxt in zip(path, path[1:]):
        if isinstance(key, int):
            node = node[key]
            continue
        node = node.setdefault(key, [{}] if isinstance(nxt, int) else {})
        if isinstance(node, list) and not node:
            node.append({})
    node[path[-1]] = value
