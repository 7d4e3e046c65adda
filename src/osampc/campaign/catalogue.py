"""The campaigns a checkout ships (campaigns/*.toml) as one table: README.md's list is this
table, so that a campaign added, renamed or given other controllers is listed as it is."""

from __future__ import annotations

from pathlib import Path

from .spec import load_campaign


def markdown_table(directory: str | Path) -> str:
    """| file | what it draws | draws | controllers (reference first) | of every campaign file."""
    lines = ["| campaign | what it draws | draws | controllers (the reference first) |",
             "|---|---|---:|---|"]
    for path in sorted(Path(directory).glob("*.toml")):
        spec = load_campaign(path).spec
        ref = spec.reference_controller
        names = [ref, *(n for n in spec.controllers if n != ref)]
        lines.append(f"| `{path.parent.name}/{path.name}` | {spec.description or ''} | "
                     f"{spec.draws:,} | {', '.join(names)} |")
    return "\n".join(lines)
