"""The one constant that sizes the test sweeps (issue 14): OSAMPC_TEST_SCALE, read here only.

`make test` (and a bare pytest) run the sweeps at QUICK = 1/10 of their full size;
`make test-long` (and CI) set OSAMPC_TEST_SCALE=1 for the full sizes. Only sample counts
scale (random problems, hypothesis examples); every assertion and tolerance is the same
at every scale."""

from __future__ import annotations

import math
import os

QUICK = 0.1
SCALE = float(os.environ.get("OSAMPC_TEST_SCALE", QUICK))
if not 0 < SCALE <= 1:
    raise ValueError(f"OSAMPC_TEST_SCALE = {SCALE} is outside (0, 1]")


def scaled(full: int, multiple: int = 1) -> int:
    """full * SCALE, rounded up to a multiple of `multiple` (at least one multiple)."""
    return max(multiple, math.ceil(full * SCALE / multiple) * multiple)
