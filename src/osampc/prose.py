"""The Jinja2 environment of the generated documents (docs/benchmarks.md, the reproduction
report): templates live in osampc/templates/ and are installed with the package.

The templates hold the prose; every number and every comparison word ("lower", "faster",
"wins", ...) comes from the context the caller computes from the tables, through the
filters below."""

from __future__ import annotations

import math

import jinja2


def num(x, spec: str = ".3g", unit: str = "") -> str:
    """A number formatted; missing/None/NaN as an em dash; booleans as yes/no."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    s = format(x, spec)
    return f"{s} {unit}".rstrip() if unit else s


def span(values, spec: str = ".2g") -> str:
    """"a–b" of the smallest and largest of values ("a" if they print alike)."""
    values = [v for v in values if v is not None]
    if not values:
        return "—"
    lo, hi = num(min(values), spec), num(max(values), spec)
    return lo if lo == hi else f"{lo}–{hi}"


def environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.PackageLoader("osampc", "templates"),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters["num"] = num
    env.filters["span"] = span
    return env


def render(name: str, filters: dict | None = None, **context) -> str:
    """Template `name` of osampc/templates filled with context (extra filters by name)."""
    env = environment()
    env.filters.update(filters or {})
    return env.get_template(name).render(**context)
