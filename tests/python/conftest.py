"""pytest set-up shared by every test file.

Under pytest-xdist (`make test`: -n JOBS --dist loadfile) each file runs on one worker; the
slowest files are started first so that the workers end together instead of one worker
starting the NMPC's 40 s mission when the others are nearly done (the same reason
`osampc compare` starts the NMPC runs first). Only the order changes, never a test."""

from __future__ import annotations

# The files that take longest (pytest --durations, tests of the NMPC baseline first), longest first.
LONGEST_FIRST = ("test_nmpc_baseline.py", "test_campaign_run.py", "test_lqr_design.py",
                 "test_core_vs_reference.py", "test_rotorpy.py", "test_reproduce_report.py",
                 "test_certificate_math.py")


def pytest_collection_modifyitems(session, config, items):
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: file order kept
