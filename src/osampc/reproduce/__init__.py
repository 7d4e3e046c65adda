"""Reproduction of the paper (issue 3): runs (runner), figures, report, CLI commands.

`osampc reproduce [--out DIR]` runs every paper scenario and writes figures, report.md and a
self-contained report.html; `osampc bound SCENARIO` prints the stability certificate."""
